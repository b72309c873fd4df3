//! One simulation's motion: the four-bar built from the specimen, the opening sense and the
//! driven sequence of poses.

use linkage_core::driver::LengthDriver;
use linkage_core::fourbar::{
    AngularVelocities, FourBar, Link, LinkLengths, PointId, Pose, close_loop,
};
use linkage_core::geometry::cross;
use linkage_core::mechanism::Specimen;
use linkage_core::motion::Motion;

use linkage_core::geometry::Point;
use linkage_core::mechanism::SpecimenError;

use super::reactions::JointReactions;
use super::{FourBarModel, Opening, ROTATION_KEY, STEPS_KEY, Shortening, ShorteningDriver};

use crate::construct::{self, Geometry};
use crate::error::{OralHyoidError, bad_parameter};

pub(crate) fn steps_of(specimen: &Specimen) -> Result<usize, OralHyoidError> {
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

/// The first and last poses of a run's motion and the cumulative rotations reaching them:
/// all that its summary reads.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ends {
    /// The first pose.
    pub first: Pose,
    /// The last pose.
    pub last: Pose,
    /// The rotations at the first pose.
    pub start: AngularVelocities,
    /// The rotations at the last pose: the motion's totals.
    pub total: AngularVelocities,
}

impl Ends {
    /// The ends of `motion` (which has a pose).
    fn of(motion: &Motion) -> Self {
        let n = motion.poses.len();
        Self {
            first: motion.poses[0],
            last: motion.poses[n - 1],
            start: motion.rotations[0],
            total: motion.rotations[n - 1],
        }
    }
}

/// The motion of one simulation, with the resting length of a shortening driver.
pub(super) struct Run {
    pub fb: FourBar,
    /// Every pose of the motion; empty where only its ends were computed (`full: false`
    /// of a rotation).
    pub motion: Motion,
    /// Its ends.
    pub ends: Ends,
    /// World-frame sign of an opening input rotation.
    pub sense: f64,
    /// Resting length and shortening fraction of the shortening driver, if any.
    pub shortening: Option<(f64, f64)>,
    /// The muscle driver, for lengths and drawings.
    pub muscle: Option<LengthDriver>,
    pub tracked: Vec<PointId>,
    /// The requested input rotation (deg, opening positive) of a rotation-driven motion,
    /// reported exactly rather than as measured.
    pub requested_deg: Option<f64>,
    /// The chosen frame of [`FourBarModel::frame`]: the measured link, its reference link
    /// and the option's index.
    pub frame: Option<(Link, Link, usize)>,
    /// Which outputs carry joint reactions.
    pub reactions: super::reactions::JointReactions,
}

/// What a specimen's parameters ask of a run, read once: the Monte Carlo replicates of a
/// specimen share them. The input rotation and the shortening are kept as read, error
/// included, because a run reports them only after the four-bar is built (a specimen whose
/// joints fail and whose rotation is bad reports the joints).
pub(super) struct Settings<'m> {
    /// Number of steps of the motion.
    pub steps: usize,
    /// The chosen frame of [`FourBarModel::frame`]: the measured link, its reference link
    /// and the option's index.
    pub frame: Option<(Link, Link, usize)>,
    /// Which outputs carry joint reactions.
    pub reactions: JointReactions,
    /// Whether the summary reads the coupler's rotation (when not, a rotation's sweep
    /// skips it: [`FourBar::sweep_end`]). True unless the caller knows the outputs it
    /// wants ([`FourBarModel::reads_coupler`]).
    pub coupler: bool,
    /// The input rotation (deg, opening positive), checked.
    rotation_deg: Result<f64, OralHyoidError>,
    /// The shortening driver and its fraction, when the motion shortens it.
    shortening: Result<Option<(&'m ShorteningDriver, f64)>, OralHyoidError>,
}

impl FourBarModel {
    /// The settings of `specimen`: its steps, frame and joint reactions (their errors
    /// first, in that order), its input rotation and shortening.
    pub(super) fn settings(&self, specimen: &Specimen) -> Result<Settings<'_>, OralHyoidError> {
        let steps = steps_of(specimen)?;
        let frame = self.frame_of(specimen)?;
        let reactions = JointReactions::of(specimen)?;
        let rotation_deg = specimen
            .number_or(ROTATION_KEY, self.default_rotation_deg)
            .map_err(OralHyoidError::from)
            .and_then(|deg| {
                if !deg.is_finite() || deg.abs() >= 360.0 {
                    Err(bad_parameter(
                        ROTATION_KEY,
                        format!(
                            "the input rotation must be less than a full turn (±360°), found {deg}°"
                        ),
                    )
                    .into())
                } else {
                    Ok(deg)
                }
            });
        // A zero shortening of the output link itself is a plain rotation (a muscle
        // driver still tracks its length, so it keeps its own path).
        let shortening = match &self.shortening {
            Some(driver) => specimen
                .number_or(&driver.parameter, driver.default)
                .map_err(OralHyoidError::from)
                .and_then(|fraction| {
                    if fraction.is_nan() || fraction >= 1.0 {
                        Err(bad_parameter(
                            &driver.parameter,
                            format!("a shortening fraction must be below 1, found {fraction}"),
                        )
                        .into())
                    } else {
                        Ok((fraction != 0.0 || driver.kind != Shortening::OutputLink)
                            .then_some((driver, fraction)))
                    }
                }),
            None => Ok(None),
        };
        Ok(Settings {
            steps,
            frame,
            reactions,
            coupler: true,
            rotation_deg,
            shortening,
        })
    }

    /// The landmarks a run reads, in the order of [`Input::landmark`]'s `read`: the four
    /// joints, the tracked points, then a muscle driver's origin and insertion.
    pub(super) fn reads(&self) -> impl Iterator<Item = &str> {
        let muscle = match self.shortening.as_ref().map(|s| &s.kind) {
            Some(Shortening::Muscle {
                origin, insertion, ..
            }) => [Some(origin.as_ref()), Some(insertion.as_ref())],
            _ => [None, None],
        };
        self.joints
            .iter()
            .map(|j| j.as_ref())
            .chain(self.points.iter().map(|p| p.name.as_ref()))
            .chain(muscle.into_iter().flatten())
    }

    /// The frame a specimen asks for (its parameter, else the default).
    fn frame_of(&self, specimen: &Specimen) -> Result<Option<(Link, Link, usize)>, OralHyoidError> {
        let Some(f) = &self.frame else {
            return Ok(None);
        };
        let name = specimen.text_or(&f.parameter, &f.options[0].0)?;
        match f.options.iter().position(|(n, _, _)| n == name) {
            Some(i) => Ok(Some((f.link, f.options[i].1, i))),
            None => Err(bad_parameter(
                &f.parameter,
                format!(
                    "expected {}, found \"{name}\"",
                    f.options
                        .iter()
                        .map(|(n, _, _)| format!("\"{n}\""))
                        .collect::<Vec<_>>()
                        .join(" or ")
                ),
            )
            .into()),
        }
    }

    /// The motion of the specimen `input` reads, with its `settings`; `full: false` keeps
    /// only its first and last poses where the driver allows (a rotation:
    /// [`FourBar::sweep_ends`]).
    pub(super) fn run(
        &self,
        settings: &Settings<'_>,
        input: &Input<'_>,
        full: bool,
    ) -> Result<Run, OralHyoidError> {
        let Settings {
            steps,
            frame,
            reactions,
            ..
        } = *settings;
        let (mut fb, geometry) = construct::four_bar_from(input.specimen, input.lengths, |i| {
            input.landmark(i, &self.joints[i])
        })?;
        let start = fb.start_pose();
        let sense = self.opening_sense(&fb, &start)?;
        let rotation_deg = settings.rotation_deg.clone()?;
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
        for (i, p) in self.points.iter().enumerate() {
            needs_landmarks(&format!("tracked point `{}`", p.name))?;
            let at = input.landmark(4 + i, &p.name)?;
            tracked.push(fb.attach(p.name.clone().into_owned(), p.link, at));
        }
        let Some((driver, fraction)) = settings.shortening.clone()? else {
            let motion = if full {
                fb.sweep(sense * rotation, steps).map(|m| (Ends::of(&m), m))
            } else {
                fb.sweep_end(sense * rotation, steps, settings.coupler)
                    .map(|(total, last)| {
                        let still = AngularVelocities {
                            input: 0.0,
                            coupler: 0.0,
                            output: 0.0,
                        };
                        let ends = Ends {
                            first: start,
                            last,
                            start: still,
                            total,
                        };
                        (
                            ends,
                            Motion {
                                poses: Vec::new(),
                                rotations: Vec::new(),
                            },
                        )
                    })
            };
            let (ends, motion) = motion.map_err(|e| {
                let reached = self.reachable_deg(&fb, sense * rotation);
                let context = match reached {
                    Some(r) => format!(
                        "the {} reaches a limit position after {}° of the {rotation_deg}° of rotation asked",
                        self.links[0].replace('_', " "),
                        short_of(r, rotation_deg)
                    ),
                    None => format!("{rotation_deg}° input rotation"),
                };
                OralHyoidError::linkage(context, e)
            })?;
            return Ok(Run {
                fb,
                motion,
                ends,
                sense,
                shortening: None,
                muscle: None,
                tracked,
                requested_deg: Some(rotation_deg),
                frame,
                reactions,
            });
        };
        match &driver.kind {
            Shortening::Muscle {
                origin,
                insertion,
                insertion_link,
            } => {
                needs_landmarks(&format!("the muscle driver `{}`", driver.label))?;
                let muscle_at = 4 + self.points.len();
                let origin = input.landmark(muscle_at, origin)?;
                let at = input.landmark(muscle_at + 1, insertion)?;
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
                    ends: Ends::of(&motion),
                    motion,
                    sense,
                    shortening: Some((rest, fraction)),
                    muscle: Some(muscle),
                    tracked,
                    requested_deg: None,
                    frame,
                    reactions,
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
                    let (sin, cos) = angle.sin_cos();
                    let direction = linkage_core::geometry::Vector::new(cos, sin);
                    let pose = close_loop(pivots, &lengths, fb.mode(), direction, angle)
                        .ok_or_else(|| {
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
                    ends: Ends::of(&motion),
                    motion,
                    sense,
                    shortening: Some((rest, fraction)),
                    muscle: None,
                    tracked,
                    requested_deg: Some(rotation_deg),
                    frame,
                    reactions,
                })
            }
        }
    }

    /// How far (degrees, magnitude) the input can turn from the start in the sense of
    /// `rotation` before the limit position that stops it, when one does.
    fn reachable_deg(&self, fb: &FourBar, rotation: f64) -> Option<f64> {
        let (cw, ccw) = fb.input_limits();
        let start = fb.start_input_angle();
        let reach = if rotation >= 0.0 {
            ccw? - start
        } else {
            start - cw?
        };
        (reach < rotation.abs()).then_some(reach.to_degrees())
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
}

/// Where a run reads its specimen: the parameters (of a four-bar given by lengths) and the
/// landmarks, by name, or at positions already placed (a Monte Carlo replicate's).
pub(super) struct Input<'a> {
    /// The specimen's parameters, and its landmarks unless `placed`.
    pub specimen: &'a Specimen,
    /// Whether the four-bar is built from link lengths ([`construct::has_lengths`]).
    pub lengths: bool,
    /// The landmark positions, in the specimen's order, and the position of each landmark
    /// the run reads ([`FourBarModel::reads`]; `None`: the specimen lacks it).
    pub placed: Option<(&'a [Point], &'a [Option<usize>])>,
}

impl<'a> Input<'a> {
    /// The specimen as it is: landmarks by name.
    pub fn named(specimen: &'a Specimen) -> Self {
        Self {
            specimen,
            lengths: construct::has_lengths(specimen),
            placed: None,
        }
    }

    /// The landmark `name`, the run's `read`-th.
    #[inline]
    pub fn landmark(&self, read: usize, name: &str) -> Result<Point, SpecimenError> {
        match self.placed {
            None => self.specimen.landmark(name),
            Some((positions, slots)) => slots
                .get(read)
                .copied()
                .flatten()
                .and_then(|i| positions.get(i).copied())
                .ok_or_else(|| SpecimenError::MissingLandmark {
                    landmark: name.to_owned(),
                }),
        }
    }
}

/// `reached` (degrees) to one decimal, or to as many as show it short of `asked`: a limit at
/// 4.96° of 5° reads "4.96", not "5.0".
fn short_of(reached: f64, asked: f64) -> String {
    (1..=6)
        .map(|decimals| format!("{reached:.decimals$}"))
        .find(|s| s.parse::<f64>().is_ok_and(|v| v < asked.abs()))
        .unwrap_or_else(|| reached.to_string())
}

#[cfg(test)]
mod tests {
    use super::short_of;

    #[test]
    fn a_limit_short_of_the_request_never_reads_as_the_request() {
        assert_eq!(short_of(43.2157, 120.0), "43.2");
        assert_eq!(short_of(4.9612, 5.0), "4.96");
        assert_eq!(short_of(4.99996, 5.0), "4.99996");
        assert_eq!(short_of(12.34, -20.0), "12.3");
    }
}
