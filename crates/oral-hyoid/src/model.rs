//! The one engine behind every mechanism of this crate: a four-bar described by names
//! (joints, links, reported outputs), an anatomical opening sense and a driver. The generic
//! four-bar, the oral, opercular and hyoid presets and user-declared four-bars are all
//! [`FourBarModel`]s.

use std::borrow::Cow;

use linkage_core::driver::LengthDriver;
use linkage_core::fourbar::{AngularVelocities, FourBar, Link, LinkLengths, PointId, Pose};
use linkage_core::geometry::cross;
use linkage_core::mechanism::{Key, LandmarkDef, ParameterDef, Quantity, Specimen};
use linkage_core::motion::Motion;
use linkage_core::report::Report;

use crate::closure;
use crate::construct::{self, Geometry};
use crate::draw;
use crate::error::{OralHyoidError, bad_parameter};

/// Which sense of input rotation opens the mouth, so that a positive `input_rotation_deg`
/// is an opening motion whichever way the specimen faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Opening {
    /// Counterclockwise in the file's coordinates (the generic four-bar: no anatomy).
    CounterClockwise,
    /// The input turns away from the fixed link, widening the angle between them at the
    /// input pivot (lower-jaw depression; neurocranial elevation).
    InputAwayFromGround,
    /// The output turns toward the fixed link at the output pivot (the opercular four-bar:
    /// the retroarticular process swings up toward the suspensorium as the jaw depresses).
    OutputTowardGround,
}

impl Opening {
    /// The snake-case name used in `[linkage]` declarations.
    pub fn name(self) -> &'static str {
        match self {
            Opening::CounterClockwise => "counterclockwise",
            Opening::InputAwayFromGround => "input_away_from_ground",
            Opening::OutputTowardGround => "output_toward_ground",
        }
    }

    /// The opening sense with this declaration name.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Opening::CounterClockwise,
            Opening::InputAwayFromGround,
            Opening::OutputTowardGround,
        ]
        .into_iter()
        .find(|o| o.name() == name)
    }
}

/// Output keys of one reported moving link.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportedLink {
    /// Which link.
    pub link: Link,
    /// Its name in the field's words (`"maxilla"`).
    pub name: Key,
    /// Summary key of its total rotation and step key of its cumulative rotation (deg).
    pub rotation: Key,
    /// Summary key of its finite KT (its rotation / input rotation).
    pub kt: Key,
    /// Summary key of its instantaneous KT at the start.
    pub kt_start: Key,
    /// Summary key of its instantaneous KT at the end.
    pub kt_end: Key,
    /// Step key of its instantaneous KT.
    pub kt_step: Key,
}

impl ReportedLink {
    /// Keys derived from the link's name and a KT prefix: `{name}_rotation_deg`, `{p}_kt`,
    /// `{p}_kt_instantaneous_start`, `{p}_kt_instantaneous_end`, `{p}_kt_instantaneous`.
    pub fn derived(link: Link, name: &str, prefix: &str) -> Self {
        Self {
            link,
            name: Cow::Owned(name.to_owned()),
            rotation: Cow::Owned(format!("{name}_rotation_deg")),
            kt: Cow::Owned(format!("{prefix}_kt")),
            kt_start: Cow::Owned(format!("{prefix}_kt_instantaneous_start")),
            kt_end: Cow::Owned(format!("{prefix}_kt_instantaneous_end")),
            kt_step: Cow::Owned(format!("{prefix}_kt_instantaneous")),
        }
    }
}

/// A muscle (or ligament) driving the linkage by shortening.
#[derive(Debug, Clone, PartialEq)]
pub enum Shortening {
    /// A muscle between a grounded landmark and a landmark on a moving link
    /// (linkage-core's [`LengthDriver`]).
    Muscle {
        /// Landmark of its origin (on the fixed link).
        origin: Key,
        /// Landmark of its insertion.
        insertion: Key,
        /// Link carrying the insertion.
        insertion_link: Link,
    },
    /// The output link itself is the muscle (the sternohyoideus of the hyoid four-bar):
    /// its length shortens during the motion, together with any input rotation.
    OutputLink,
}

/// A shortening driver: what shortens, its name and parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ShorteningDriver {
    /// What shortens.
    pub kind: Shortening,
    /// Parameter key of the shortening fraction (`shortening`, `sternohyoideus_shortening`).
    pub parameter: Key,
    /// Default fraction.
    pub default: f64,
    /// Step key of the shortening, percent of the resting length.
    pub percent_key: Key,
    /// Step key of the current length.
    pub length_key: Key,
    /// Drawing label.
    pub label: Key,
}

/// A landmark carried by a link, reported by its displacement.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedPoint {
    /// Landmark name.
    pub name: Key,
    /// Carrying link.
    pub link: Link,
    /// Summary key of its displacement over the motion (specimen length units).
    pub displacement: Key,
}

/// A fully described four-bar mechanism.
#[derive(Debug, Clone, PartialEq)]
pub struct FourBarModel {
    /// Landmark names of the four joints in loop order from the input pivot.
    pub joints: [Key; 4],
    /// Link names: input, coupler, output, ground (drawing labels).
    pub links: [Key; 4],
    /// Landmarks (joints 1–4, then muscle ends and tracked points).
    pub landmarks: Vec<LandmarkDef>,
    /// Parameters with defaults.
    pub parameters: Vec<ParameterDef>,
    /// Summary quantities.
    pub summary: Vec<Quantity>,
    /// Step quantities.
    pub steps: Vec<Quantity>,
    /// Sense of opening.
    pub opening: Opening,
    /// Reported links; the first is the headline (`kt`).
    pub reported: Vec<ReportedLink>,
    /// Whether to add `kt`, `kt_instantaneous_start` and `kt_instantaneous_end` as aliases
    /// of the headline link's keys (false when they are already its keys).
    pub headline_alias: bool,
    /// Default input rotation (deg, opening positive).
    pub default_rotation_deg: f64,
    /// Shortening driver, if any (rotation alone otherwise).
    pub shortening: Option<ShorteningDriver>,
    /// Tracked landmarks.
    pub points: Vec<TrackedPoint>,
    /// Whether KT values are magnitudes (the literature's convention for the presets)
    /// rather than signed ratios (positive when the link turns with the input).
    pub kt_magnitude: bool,
}

/// Parameter key of the input rotation.
pub const ROTATION_KEY: &str = "input_rotation_deg";
/// Parameter key of the number of steps.
pub const STEPS_KEY: &str = "steps";
/// Step and summary key stem of the transmission angle.
const TRANSMISSION: &str = "transmission_angle_deg";

fn steps_of(specimen: &Specimen) -> Result<usize, OralHyoidError> {
    let n = specimen.number_or(STEPS_KEY, 30.0)?;
    if (1.0..=100_000.0).contains(&n) && n.fract() == 0.0 {
        Ok(n as usize)
    } else {
        Err(bad_parameter(
            STEPS_KEY,
            format!("expected a whole number from 1 to 100000, found {n}"),
        )
        .into())
    }
}

/// The motion of one simulation, with the resting length of a shortening driver.
struct Run {
    fb: FourBar,
    motion: Motion,
    /// World-frame sign of an opening input rotation.
    sense: f64,
    /// Resting length and shortening fraction of the shortening driver, if any.
    shortening: Option<(f64, f64)>,
    /// The muscle driver, for lengths and drawings.
    muscle: Option<LengthDriver>,
    tracked: Vec<PointId>,
    /// The requested input rotation (deg, opening positive) of a rotation-driven motion,
    /// reported exactly rather than as measured.
    requested_deg: Option<f64>,
}

impl FourBarModel {
    /// The standard parameters: input rotation, steps, and the link-length input.
    pub fn base_parameters(
        default_rotation_deg: f64,
        rotation_meaning: &'static str,
    ) -> Vec<ParameterDef> {
        let mut p = vec![
            ParameterDef::number(ROTATION_KEY, default_rotation_deg, "deg", rotation_meaning),
            ParameterDef::number(STEPS_KEY, 30.0, "", "number of equal steps of the motion"),
        ];
        p.extend(construct::length_parameters());
        p
    }

    /// Fills `summary` and `steps` from the reported links, driver and points.
    pub fn with_quantities(mut self) -> Self {
        let mut summary = Vec::new();
        let headline = &self.reported[0];
        if self.headline_alias {
            summary.push(q(
                "kt",
                "1",
                format!(
                    "headline KT: finite KT of the {} ({})",
                    headline.name, headline.kt
                ),
            ));
            summary.push(q(
                "kt_instantaneous_start",
                "1",
                format!("instantaneous KT of the {} at the start", headline.name),
            ));
            summary.push(q(
                "kt_instantaneous_end",
                "1",
                format!("instantaneous KT of the {} at the end", headline.name),
            ));
        }
        summary.push(q(
            ROTATION_KEY,
            "deg",
            format!(
                "rotation of the {} (input), opening positive",
                self.links[0]
            ),
        ));
        let mut steps = Vec::new();
        match &self.shortening {
            None => steps.push(q(
                ROTATION_KEY,
                "deg",
                format!("rotation of the {} (driver)", self.links[0]),
            )),
            Some(s) => {
                steps.push(q(
                    s.percent_key.clone(),
                    "percent",
                    format!(
                        "shortening of the {} (driver), percent of its resting length",
                        s.label
                    ),
                ));
                steps.push(q(
                    ROTATION_KEY,
                    "deg",
                    format!("rotation of the {} (input)", self.links[0]),
                ));
            }
        }
        for r in &self.reported {
            summary.push(q(
                r.rotation.clone(),
                "deg",
                format!("rotation of the {}, in the input's opening sense", r.name),
            ));
            summary.push(q(
                r.kt.clone(),
                "1",
                format!(
                    "finite KT: rotation of the {} / rotation of the {}",
                    r.name, self.links[0]
                ),
            ));
            summary.push(q(
                r.kt_start.clone(),
                "1",
                format!("instantaneous KT of the {} at the start", r.name),
            ));
            summary.push(q(
                r.kt_end.clone(),
                "1",
                format!("instantaneous KT of the {} at the end", r.name),
            ));
            steps.push(q(
                r.rotation.clone(),
                "deg",
                format!("cumulative rotation of the {}", r.name),
            ));
            steps.push(q(
                r.kt_step.clone(),
                "1",
                format!("instantaneous KT of the {}", r.name),
            ));
        }
        summary.push(q(
            "transmission_angle_initial_deg",
            "deg",
            "angle between coupler and output at the start".into(),
        ));
        summary.push(q(
            "transmission_angle_end_deg",
            "deg",
            "angle between coupler and output at the end".into(),
        ));
        steps.push(q(
            TRANSMISSION,
            "deg",
            "angle between coupler and output (90° best, 0°/180° toggle)".into(),
        ));
        if let Some(s) = &self.shortening {
            steps.push(q(
                s.length_key.clone(),
                "length",
                format!("length of the {}", s.label),
            ));
        }
        for p in &self.points {
            summary.push(q(
                p.displacement.clone(),
                "length",
                format!("displacement of {} over the motion", p.name),
            ));
        }
        summary.push(Quantity {
            key: Cow::Borrowed("grashof_type"),
            unit: Cow::Borrowed(""),
            meaning: Cow::Borrowed("Grashof class of the link lengths (label)"),
            paper_label: None,
        });
        self.summary = summary;
        self.steps = steps;
        self
    }

    /// Turns every run-time key into a `'static` one, so that reports clone no strings.
    /// For models built once per process (the presets): the strings are leaked.
    pub(crate) fn make_static(&mut self) {
        fn fix(k: &mut Key) {
            if let Cow::Owned(s) = k {
                *k = Cow::Borrowed(Box::leak(std::mem::take(s).into_boxed_str()));
            }
        }
        self.joints
            .iter_mut()
            .chain(self.links.iter_mut())
            .for_each(fix);
        for l in &mut self.landmarks {
            fix(&mut l.name);
        }
        for r in &mut self.reported {
            for k in [
                &mut r.name,
                &mut r.rotation,
                &mut r.kt,
                &mut r.kt_start,
                &mut r.kt_end,
                &mut r.kt_step,
            ] {
                fix(k);
            }
        }
        if let Some(s) = &mut self.shortening {
            for k in [
                &mut s.parameter,
                &mut s.percent_key,
                &mut s.length_key,
                &mut s.label,
            ] {
                fix(k);
            }
            if let Shortening::Muscle {
                origin, insertion, ..
            } = &mut s.kind
            {
                fix(origin);
                fix(insertion);
            }
        }
        for p in &mut self.points {
            fix(&mut p.name);
            fix(&mut p.displacement);
        }
    }

    /// Runs the model on one specimen.
    pub fn simulate(&self, specimen: &Specimen) -> Result<Report, OralHyoidError> {
        let steps = steps_of(specimen)?;
        let run = self.run(specimen, steps)?;
        Ok(self.report(&run))
    }

    fn run(&self, specimen: &Specimen, steps: usize) -> Result<Run, OralHyoidError> {
        let (mut fb, geometry) = construct::four_bar(&self.joints, specimen)?;
        let start = fb.start_pose();
        let sense = self.opening_sense(&fb, &start)?;
        let rotation_deg = specimen.number_or(ROTATION_KEY, self.default_rotation_deg)?;
        let rotation = rotation_deg.to_radians();
        let needs_landmarks = |what: &str| -> Result<(), OralHyoidError> {
            if geometry == Geometry::Lengths {
                Err(bad_parameter(
                    construct::LENGTH_KEYS[0],
                    format!(
                        "{what} needs landmark coordinates; a four-bar given by lengths has none"
                    ),
                )
                .into())
            } else {
                Ok(())
            }
        };
        let mut tracked = Vec::with_capacity(self.points.len());
        for p in &self.points {
            needs_landmarks(&format!("tracked point `{}`", p.name))?;
            let at = specimen.landmark(&p.name)?;
            tracked.push(fb.attach(p.name.clone().into_owned(), p.link, at));
        }
        let Some(driver) = &self.shortening else {
            let motion = fb.sweep(sense * rotation, steps).map_err(|e| {
                OralHyoidError::linkage(format!("{rotation_deg}° input rotation"), e)
            })?;
            return Ok(Run {
                fb,
                motion,
                sense,
                shortening: None,
                muscle: None,
                tracked,
                requested_deg: Some(rotation_deg),
            });
        };
        let fraction = specimen.number_or(&driver.parameter, driver.default)?;
        if fraction.is_nan() || fraction >= 1.0 {
            return Err(bad_parameter(
                &driver.parameter,
                format!("a shortening fraction must be below 1, found {fraction}"),
            )
            .into());
        }
        if fraction == 0.0 && driver.kind == Shortening::OutputLink {
            let motion = fb.sweep(sense * rotation, steps).map_err(|e| {
                OralHyoidError::linkage(format!("{rotation_deg}° input rotation"), e)
            })?;
            return Ok(Run {
                fb,
                motion,
                sense,
                shortening: None,
                muscle: None,
                tracked,
                requested_deg: Some(rotation_deg),
            });
        }
        match &driver.kind {
            Shortening::Muscle {
                origin,
                insertion,
                insertion_link,
            } => {
                needs_landmarks(&format!("the muscle driver `{}`", driver.label))?;
                let origin = specimen.landmark(origin)?;
                let at = specimen.landmark(insertion)?;
                let id = fb.attach(insertion.clone().into_owned(), *insertion_link, at);
                let muscle = LengthDriver {
                    origin,
                    insertion: id,
                };
                let rest = muscle.length(&fb, &start);
                let targets =
                    (1..=steps).map(|i| rest * (1.0 - fraction * i as f64 / steps as f64));
                let motion = fb.drive_lengths(&muscle, targets).map_err(|(i, e)| {
                    OralHyoidError::linkage(
                        format!(
                            "step {i} ({:.1}% {} shortening)",
                            100.0 * fraction * i as f64 / steps as f64,
                            driver.label
                        ),
                        e,
                    )
                })?;
                Ok(Run {
                    fb,
                    motion,
                    sense,
                    shortening: Some((rest, fraction)),
                    muscle: Some(muscle),
                    tracked,
                    requested_deg: None,
                })
            }
            Shortening::OutputLink => {
                let rest = fb.lengths().output;
                let pivots = (start.joints[0], start.joints[3]);
                let mut motion = Motion::starting_at(start);
                for i in 1..=steps {
                    let t = i as f64 / steps as f64;
                    let lengths = LinkLengths {
                        output: rest * (1.0 - fraction * t),
                        ..fb.lengths()
                    };
                    let angle = start.input_angle + sense * rotation * t;
                    let pose =
                        closure::close(pivots, &lengths, fb.mode(), angle).ok_or_else(|| {
                            OralHyoidError::linkage(
                                format!(
                                    "step {i} ({:.1}% {} shortening)",
                                    100.0 * fraction * t,
                                    driver.label
                                ),
                                linkage_core::error::LinkageError::CannotClose {
                                    input_angle_deg: angle.to_degrees(),
                                },
                            )
                        })?;
                    motion.push(&fb, pose);
                }
                Ok(Run {
                    fb,
                    motion,
                    sense,
                    shortening: Some((rest, fraction)),
                    muscle: None,
                    tracked,
                    requested_deg: Some(rotation_deg),
                })
            }
        }
    }

    /// World-frame sign of the opening rotation of the input.
    fn opening_sense(&self, fb: &FourBar, start: &Pose) -> Result<f64, OralHyoidError> {
        let [p0, a, b, p1] = start.joints;
        let side = match self.opening {
            Opening::CounterClockwise => return Ok(1.0),
            Opening::InputAwayFromGround => cross(p1 - p0, a - p0),
            Opening::OutputTowardGround => {
                let toward = cross(b - p1, p0 - p1);
                let rate = fb
                    .angular_velocities(start)
                    .map_err(|e| OralHyoidError::linkage("finding the opening direction", e))?
                    .output;
                toward * rate
            }
        };
        if side.abs() <= 1e-12 * (p1 - p0).norm_squared() || !side.is_finite() {
            return Err(bad_parameter(
                ROTATION_KEY,
                format!(
                    "the opening direction is undefined: the {} lies along the {} at the start",
                    if self.opening == Opening::InputAwayFromGround {
                        &self.links[0]
                    } else {
                        &self.links[2]
                    },
                    self.links[3]
                ),
            )
            .into());
        }
        Ok(side.signum())
    }

    /// Step columns: the driver first, then the links, the transmission angle and the
    /// shortening driver's length.
    fn step_keys(&self, shortening: bool) -> Vec<Key> {
        let mut keys = Vec::with_capacity(3 + 2 * self.reported.len());
        let driver = self.shortening.as_ref().filter(|_| shortening);
        if let Some(d) = driver {
            keys.push(d.percent_key.clone());
        }
        keys.push(Cow::Borrowed(ROTATION_KEY));
        for r in &self.reported {
            keys.push(r.rotation.clone());
            keys.push(r.kt_step.clone());
        }
        keys.push(Cow::Borrowed(TRANSMISSION));
        if let Some(d) = driver {
            keys.push(d.length_key.clone());
        }
        keys
    }

    fn report(&self, run: &Run) -> Report {
        let Run {
            fb, motion, sense, ..
        } = run;
        let sense = *sense;
        let n = motion.poses.len();
        let mut report = Report::with_step_keys(self.step_keys(run.shortening.is_some()));
        report.steps.reserve(n);
        let mut first_w = None;
        let mut last_w = None;
        let mut row: Vec<f64> = Vec::with_capacity(report.step_keys.len());
        for (i, pose) in motion.poses.iter().enumerate() {
            let w = fb.angular_velocities(pose).ok();
            if i == 0 {
                first_w = w;
            }
            if i + 1 == n {
                last_w = w;
            }
            row.clear();
            let rot = &motion.rotations[i];
            if let Some((_, fraction)) = run.shortening {
                row.push(100.0 * fraction * i as f64 / (n - 1) as f64);
            }
            row.push(match run.requested_deg {
                Some(r) => r * i as f64 / (n - 1) as f64,
                None => (sense * rot.input).to_degrees(),
            });
            for r in &self.reported {
                row.push((sense * rot.of(r.link)).to_degrees());
                row.push(self.kt_value(kt_of(w, r.link)));
            }
            row.push(pose.transmission_angle().to_degrees());
            if let Some((rest, fraction)) = run.shortening {
                row.push(match run.muscle {
                    Some(m) => m.length(fb, pose),
                    None => rest * (1.0 - fraction * i as f64 / (n - 1) as f64),
                });
            }
            report.push_step(row.iter().copied());
        }
        let total = |l: Link| sense * motion.total_rotation(l);
        let input = run
            .requested_deg
            .map_or_else(|| total(Link::Input), f64::to_radians);
        let kt = |l: Link| {
            self.kt_value(if input.abs() > 1e-12 {
                total(l) / input
            } else {
                f64::NAN
            })
        };
        let kt_at = |w: Option<AngularVelocities>, l: Link| self.kt_value(kt_of(w, l));
        let first = &motion.poses[0];
        let last = &motion.poses[n - 1];
        report.summary.reserve(self.summary.len());
        if self.headline_alias {
            let h = self.reported[0].link;
            report.push_summary("kt", kt(h));
            report.push_summary("kt_instantaneous_start", kt_at(first_w, h));
            report.push_summary("kt_instantaneous_end", kt_at(last_w, h));
        }
        report.push_summary(
            ROTATION_KEY,
            run.requested_deg.unwrap_or(input.to_degrees()),
        );
        for r in &self.reported {
            report.push_summary(r.rotation.clone(), total(r.link).to_degrees());
            report.push_summary(r.kt.clone(), kt(r.link));
            report.push_summary(r.kt_start.clone(), kt_at(first_w, r.link));
            report.push_summary(r.kt_end.clone(), kt_at(last_w, r.link));
        }
        report.push_summary(
            "transmission_angle_initial_deg",
            first.transmission_angle().to_degrees(),
        );
        report.push_summary(
            "transmission_angle_end_deg",
            last.transmission_angle().to_degrees(),
        );
        for (p, id) in self.points.iter().zip(&run.tracked) {
            let d = fb.position(last, *id) - fb.position(first, *id);
            report.push_summary(p.displacement.clone(), d.norm());
        }
        report.push_label("grashof_type", fb.lengths().grashof_type().label());
        report.drawing = Some(draw::drawing(self, run_view(run), first, last));
        report
    }
}

/// What the drawing needs from a run.
pub(crate) struct RunView<'a> {
    /// The linkage.
    pub fb: &'a FourBar,
    /// The muscle driver and its origin.
    pub muscle: Option<LengthDriver>,
    /// Tracked points.
    pub tracked: &'a [PointId],
}

fn run_view(run: &Run) -> RunView<'_> {
    RunView {
        fb: &run.fb,
        muscle: run.muscle,
        tracked: &run.tracked,
    }
}

impl FourBarModel {
    #[inline]
    fn kt_value(&self, kt: f64) -> f64 {
        if self.kt_magnitude { kt.abs() } else { kt }
    }
}

fn kt_of(w: Option<AngularVelocities>, link: Link) -> f64 {
    w.map_or(f64::NAN, |w| w.of(link))
}

fn q(key: impl Into<Key>, unit: &'static str, meaning: String) -> Quantity {
    Quantity {
        key: key.into(),
        unit: Cow::Borrowed(unit),
        meaning: Cow::Owned(meaning),
        paper_label: None,
    }
}
