//! # kinematics
//!
//! In-vivo kinematics from digitized video frames, beside the models: a strike (a filmed
//! feeding event) is a sequence of frames of landmarks; a [`scheme::Scheme`] declares what to
//! measure in each frame (angles at a vertex, link angles against a reference link,
//! distances such as gape), ratios of their ranges (in-vivo KT, Corn et al. 2021), and
//! optionally a four-bar followed in vivo: link lengths with a rigidity check, input and
//! output rotations from the first frame, in-vivo KT as a ratio of ranges and as a slope over
//! the opening phase, and the model KT of the first frame's geometry for the same input
//! rotation (linkage_core's four-bar; Westneat 1990). A [`model::MechanismModel`] sets any
//! rotation-driven mechanism (`&dyn Mechanism`, registered or declared) beside them: the
//! first frame as its specimen, turned by the strike's opening rotation.
//!
//! No file I/O and no printing: the `jawlink kinematics` command reads the files.
//!
//! ```
//! use std::sync::Arc;
//! use kinematics::{measure, scheme::*, strike::Strike};
//! use linkage_core::geometry::Point;
//! let gape = Measurement {
//!     name: "gape".into(),
//!     kind: MeasurementKind::Distance { from: "upper".into(), to: "lower".into() },
//! };
//! let scheme = Scheme::new(vec![gape], vec![], None, DEFAULT_RIGIDITY_CV).unwrap();
//! let mut strike = Strike::new("fish1-strike1", Arc::from(vec!["upper".into(), "lower".into()]));
//! for (frame, opening) in [0.0, 1.0, 3.0, 2.0].into_iter().enumerate() {
//!     strike.push_frame(frame as i64, [Some(Point::new(0.0, 0.0)), Some(Point::new(0.0, -opening))]).unwrap();
//! }
//! let k = measure(&scheme, &strike).unwrap();
//! assert_eq!(k.series[0].summary.max, Some(3.0));
//! assert_eq!(k.series[0].summary.peak_frame, Some(2));
//! ```

pub mod error;
pub mod groups;
pub mod in_vivo;
pub mod measure;
pub mod model;
pub mod scheme;
pub mod strike;
pub mod summary;
pub mod windows;

use std::fmt;

use linkage_core::fourbar::Link;

pub use crate::error::KinematicsError;
use crate::in_vivo::InVivoFourBar;
use crate::measure::Series;
use crate::scheme::Scheme;
use crate::strike::Strike;

/// Something worth telling about a strike that still gave results.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// A link's length varies across frames by more than the scheme's threshold
    /// (coefficient of variation): the bones may not move as a rigid planar four-bar
    /// (out-of-plane motion, digitizing error, a wrong landmark), so the four-bar's numbers
    /// are doubtful (compare Olsen et al. 2017).
    NotRigid {
        /// The link.
        link: Link,
        /// Its coefficient of variation.
        cv: f64,
        /// The threshold exceeded.
        threshold: f64,
    },
    /// The first frame lacks four-bar joints: the rotations (counted from the first frame)
    /// and the model KT are absent.
    FirstFrameIncomplete {
        /// The joints missing in the first frame.
        landmarks: Vec<String>,
    },
    /// The input link never turns from the first frame: no opening phase, no KT.
    NoOpening,
    /// The first frame's linkage could not be built or turned by the in-vivo input rotation
    /// (a degenerate link, or past a limit position): the model KT is absent.
    Model {
        /// Why.
        reason: String,
    },
    /// The mechanism modelling the strike (a scheme's `[four_bar] model`) gave no KT for
    /// its first frame (a landmark missing there, a linkage that cannot turn so far).
    Mechanism {
        /// The mechanism's id.
        mechanism: String,
        /// Why.
        reason: String,
    },
    /// A ratio of ranges was taken over the frames where both its series exist; these
    /// frames have only one of them (a landmark missing there) and were left out of both
    /// ranges.
    UnmatchedFrames {
        /// The ratio (a scheme ratio's name, or the four-bar's `kt_range`).
        ratio: String,
        /// Its numerator series.
        numerator: String,
        /// Its denominator series.
        denominator: String,
        /// Frame numbers left out.
        frames: Vec<i64>,
    },
    /// Something the reader of the strike's file noticed (frame names out of step with the
    /// record order, no row in the strike table): the results are still given.
    Input {
        /// What, in a sentence.
        message: String,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotRigid {
                link,
                cv,
                threshold,
            } => write!(
                f,
                "the {} link is not rigid: its length varies by {:.1} % (coefficient of variation) across frames, above the {:.1} % threshold",
                link.name(),
                cv * 100.0,
                threshold * 100.0
            ),
            Self::FirstFrameIncomplete { landmarks } => write!(
                f,
                "the first frame lacks four-bar joint(s) {}: rotations and model KT are absent",
                landmarks.join(", ")
            ),
            Self::NoOpening => write!(f, "the input link never turns: no opening phase"),
            Self::Model { reason } => write!(f, "no model KT: {reason}"),
            Self::Mechanism { mechanism, reason } => {
                write!(f, "no `{mechanism}` KT: {reason}")
            }
            Self::UnmatchedFrames {
                ratio,
                numerator,
                denominator,
                frames,
            } => {
                let list: Vec<String> = frames.iter().map(i64::to_string).collect();
                write!(
                    f,
                    "`{ratio}` is taken over the frames where both `{numerator}` and `{denominator}` exist: frame(s) {} have only one of them and are left out of both ranges",
                    list.join(", ")
                )
            }
            Self::Input { message } => f.write_str(message),
        }
    }
}

/// A ratio of ranges with its value.
#[derive(Debug, Clone, PartialEq)]
pub struct RatioValue {
    /// The ratio's name.
    pub name: String,
    /// `range(numerator) / range(denominator)`, both over the frames where both series exist
    /// ([`summary::matched_range_ratio`]; a [`Warning::UnmatchedFrames`] names the frames
    /// left out); `None` when either range is absent or the denominator's is zero.
    pub value: Option<f64>,
}

/// Everything measured on one strike.
#[derive(Debug, Clone, PartialEq)]
pub struct StrikeKinematics {
    /// The strike's identifier.
    pub id: String,
    /// Frame numbers, in time order.
    pub frames: Vec<i64>,
    /// The scheme's measurements in declaration order, then the four-bar's series
    /// ([`in_vivo::FOUR_BAR_SERIES`]) when the scheme names one.
    pub series: Vec<Series>,
    /// The scheme's ratios of ranges.
    pub ratios: Vec<RatioValue>,
    /// The four-bar in vivo and modelled.
    pub four_bar: Option<InVivoFourBar>,
    /// Warnings (results are still given).
    pub warnings: Vec<Warning>,
}

impl StrikeKinematics {
    /// The series called `name`.
    pub fn series(&self, name: &str) -> Option<&Series> {
        self.series.iter().find(|s| s.name == name)
    }
}

/// Measures one strike with a scheme.
///
/// Errors when the strike has no frames or lacks a landmark the scheme names
/// ([`KinematicsError::UnknownLandmark`]); a landmark missing in some frames only leaves those
/// frames' values absent.
pub fn measure(scheme: &Scheme, strike: &Strike) -> Result<StrikeKinematics, KinematicsError> {
    if strike.frame_count() == 0 {
        return Err(KinematicsError::NoFrames {
            strike: strike.id.clone(),
        });
    }
    let frames = strike.frames();
    let mut series = Vec::with_capacity(scheme.measurements().len() + 6);
    for m in scheme.measurements() {
        let values = measure::values(strike, &m.name, &m.kind)?;
        series.push(Series::new(m.name.clone(), m.kind.unit(), values, frames));
    }
    let mut warnings = Vec::new();
    let four_bar = scheme
        .four_bar()
        .map(|j| in_vivo::four_bar(strike, j, scheme.rigidity_cv(), &mut series, &mut warnings))
        .transpose()?;
    let values = |name: &str| series.iter().find(|s| s.name == name).map(|s| &s.values);
    let ratios = scheme
        .ratios()
        .iter()
        .map(|r| {
            let value = values(&r.numerator)
                .zip(values(&r.denominator))
                .and_then(|(n, d)| {
                    let (value, left_out) = summary::matched_range_ratio(n, d, frames);
                    if !left_out.is_empty() {
                        warnings.push(Warning::UnmatchedFrames {
                            ratio: r.name.clone(),
                            numerator: r.numerator.clone(),
                            denominator: r.denominator.clone(),
                            frames: left_out,
                        });
                    }
                    value
                });
            RatioValue {
                name: r.name.clone(),
                value,
            }
        })
        .collect();
    Ok(StrikeKinematics {
        id: strike.id.clone(),
        frames: frames.to_vec(),
        series,
        ratios,
        four_bar,
        warnings,
    })
}
