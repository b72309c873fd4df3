//! A mechanism (registered or declared, through `&dyn Mechanism`) as the model of a strike:
//! the strike's first frame becomes the mechanism's specimen (its landmarks taken from the
//! frame's as a landmark map says), its input turned by the strike's opening input rotation,
//! and the mechanism's headline `kt` set beside the in-vivo KT.
//!
//! Only a rotation-driven mechanism (one that lists [`ROTATION_KEY`]) can be turned by the
//! strike's rotation; a muscle-driven one sets its own rotation from the muscle's shortening,
//! so it is refused ([`ModelError::NotRotationDriven`], naming its driver).

use linkage_core::mechanism::{Mechanism, ParamValue, Specimen};

use crate::StrikeKinematics;
use crate::in_vivo::sense;
use crate::strike::Strike;

/// The parameter of a rotation-driven mechanism that turns its input (degrees).
pub const ROTATION_KEY: &str = "input_rotation_deg";

/// The mechanism's summary key compared with the in-vivo KT (its headline KT).
pub const KT_KEY: &str = "kt";

/// How the mechanism counts its input rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RotationSense {
    /// Positive opens (every preset and declared linkage with an anatomical `opening`): it is
    /// given the magnitude of the strike's opening rotation.
    #[default]
    Opening,
    /// Counterclockwise in the file's coordinates (the generic four-bar): it is given the
    /// strike's signed counterclockwise rotation.
    CounterClockwise,
}

/// Why a mechanism cannot model strikes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The mechanism is not turned by an input rotation.
    #[error(
        "mechanism `{mechanism}` is not driven by an input rotation, so a strike's rotation cannot turn it: {reason}"
    )]
    NotRotationDriven {
        /// The mechanism's id.
        mechanism: String,
        /// Its driver, in its own words (`Mechanism::inapplicable`).
        reason: String,
    },
    /// The landmark map names a landmark the mechanism does not have.
    #[error("mechanism `{mechanism}` has no landmark `{landmark}`")]
    UnknownLandmark {
        /// The mechanism's id.
        mechanism: String,
        /// The landmark named.
        landmark: String,
    },
}

/// A mechanism with the landmark map from its landmarks to a strike's.
#[derive(Clone, Copy)]
pub struct MechanismModel<'a> {
    mechanism: &'a dyn Mechanism,
    landmarks: &'a [(String, String)],
    sense: RotationSense,
}

impl std::fmt::Debug for MechanismModel<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MechanismModel")
            .field("mechanism", &self.mechanism.id())
            .field("landmarks", &self.landmarks)
            .field("sense", &self.sense)
            .finish()
    }
}

/// The mechanism's KT for one strike.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismKt {
    /// The mechanism's id.
    pub mechanism: String,
    /// The input rotation given to it (radians, in its own sense: [`RotationSense`]).
    pub input_rotation: Option<f64>,
    /// Its headline `kt` for the first frame turned by that rotation.
    pub kt: Option<f64>,
}

impl<'a> MechanismModel<'a> {
    /// A model over `mechanism`; `landmarks` pairs each mechanism landmark with the frame
    /// file's landmark that gives it (`[map.<id>]`). Errors when the mechanism is not
    /// rotation-driven or the map names a landmark the mechanism lacks.
    pub fn new(
        mechanism: &'a dyn Mechanism,
        landmarks: &'a [(String, String)],
        sense: RotationSense,
    ) -> Result<Self, ModelError> {
        if !mechanism.parameters().iter().any(|p| p.key == ROTATION_KEY) {
            let reason = mechanism
                .inapplicable(ROTATION_KEY)
                .unwrap_or_else(|| format!("it takes no `{ROTATION_KEY}` parameter"));
            return Err(ModelError::NotRotationDriven {
                mechanism: mechanism.id().to_owned(),
                reason,
            });
        }
        if let Some((l, _)) = landmarks
            .iter()
            .find(|(l, _)| mechanism.landmark_by_name(l).is_none())
        {
            return Err(ModelError::UnknownLandmark {
                mechanism: mechanism.id().to_owned(),
                landmark: l.clone(),
            });
        }
        Ok(Self {
            mechanism,
            landmarks,
            sense,
        })
    }

    /// The mechanism.
    pub fn mechanism(&self) -> &'a dyn Mechanism {
        self.mechanism
    }

    /// The frame file's landmark that gives the mechanism's landmark `name` (the map's, else
    /// the same name).
    pub fn frame_landmark<'b>(&'b self, name: &'b str) -> &'b str {
        self.landmarks
            .iter()
            .find(|(l, _)| l == name)
            .map_or(name, |(_, f)| f.as_str())
    }

    /// The strike's first frame as the mechanism's specimen (id the strike's), its input
    /// turned by `rotation_deg`. A landmark missing in the first frame is left out (the
    /// mechanism then says which it needs).
    pub fn specimen(&self, strike: &Strike, rotation_deg: f64) -> Specimen {
        let mut s = Specimen::new(strike.id.clone());
        for l in self.mechanism.landmarks() {
            let frame = self.frame_landmark(&l.name);
            let point = strike
                .landmarks()
                .iter()
                .position(|n| n == frame)
                .and_then(|i| strike.point(0, i));
            if let Some(p) = point {
                s.landmarks.insert(l.name.to_string(), p);
            }
        }
        s.parameters
            .insert(ROTATION_KEY.to_owned(), ParamValue::Number(rotation_deg));
        s
    }

    /// The mechanism's KT for a measured strike, and why it is absent when it is (no
    /// opening to turn it by gives neither: the in-vivo four-bar says so).
    pub fn compare(
        &self,
        strike: &Strike,
        kinematics: &StrikeKinematics,
    ) -> (MechanismKt, Option<String>) {
        let mut out = MechanismKt {
            mechanism: self.mechanism.id().to_owned(),
            input_rotation: None,
            kt: None,
        };
        let Some(f) = &kinematics.four_bar else {
            return (out, None);
        };
        let Some(opening) = f.opening_input_rotation else {
            return (out, None);
        };
        let turn = match self.sense {
            RotationSense::Opening => opening.abs(),
            // Back to the file's counterclockwise sense from the linkage's own.
            RotationSense::CounterClockwise => sense(f.mode) * opening,
        };
        out.input_rotation = Some(turn);
        let specimen = self.specimen(strike, turn.to_degrees());
        match self.mechanism.summarize(&specimen) {
            Ok(report) => {
                out.kt = report.summary_value(KT_KEY).filter(|k| k.is_finite());
                let why = out
                    .kt
                    .is_none()
                    .then(|| format!("its report has no `{KT_KEY}`"));
                (out, why)
            }
            Err(e) => (out, Some(e.to_string())),
        }
    }
}
