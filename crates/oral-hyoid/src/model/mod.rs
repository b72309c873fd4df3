//! The one engine behind every mechanism of this crate: a four-bar described by names
//! (joints, links, reported outputs), an anatomical opening sense and a driver. The generic
//! four-bar, the oral, opercular and hyoid presets and user-declared four-bars are all
//! [`FourBarModel`]s.

use std::borrow::Cow;

use linkage_core::fourbar::Link;
use linkage_core::mechanism::{Key, LandmarkDef, ParameterDef, Quantity, Specimen};
use linkage_core::report::Report;

use crate::construct;
use crate::error::OralHyoidError;

mod layout;
mod outputs;
mod quantities;
pub(crate) mod reactions;
mod replicates;
mod run;

pub(crate) use outputs::RunView;
pub use replicates::PreparedReplicates;
pub(crate) use run::steps_of;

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
    /// (linkage-core's [`LengthDriver`](linkage_core::driver::LengthDriver)).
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

/// The frame in which one reported link's rotation and KT are measured, chosen per specimen
/// by a text parameter: the rotation of the link relative to a reference link (the fixed
/// link, or a moving one such as the neurocranium of the hyoid four-bar).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameChoice {
    /// Parameter key (`hyoid_kt_frame`).
    pub parameter: Key,
    /// The reported link whose rotation it measures.
    pub link: Link,
    /// The choices: parameter text, reference link, and the words of the frame; the first
    /// is the default.
    pub options: Vec<(Key, Link, Key)>,
}

impl FrameChoice {
    /// The option named `name`, if any.
    pub fn option(&self, name: &str) -> Option<&(Key, Link, Key)> {
        self.options.iter().find(|(n, _, _)| n == name)
    }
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
    /// The frame of one reported link's rotation, when a parameter chooses it (the hyoid).
    pub frame: Option<FrameChoice>,
    /// The summary values in report order, each with its quantity's index in `summary`
    /// (made with them by [`FourBarModel::with_quantities`]).
    pub(crate) outputs: Vec<(layout::Output, usize)>,
}

/// Parameter key of the input rotation.
pub const ROTATION_KEY: &str = "input_rotation_deg";
/// Parameter key of the joint reactions choice.
pub const JOINT_REACTIONS_KEY: &str = "joint_reactions";
/// Parameter key of the number of steps.
pub const STEPS_KEY: &str = "steps";
/// Step and summary key stem of the transmission angle.
pub(crate) const TRANSMISSION: &str = "transmission_angle_deg";

impl FourBarModel {
    /// The standard parameters: input rotation, steps, and the link-length input.
    pub fn base_parameters(
        default_rotation_deg: f64,
        rotation_meaning: &'static str,
    ) -> Vec<ParameterDef> {
        Self::parameters_for(Some((default_rotation_deg, rotation_meaning)), true)
    }

    /// The parameters a driver uses: the input rotation when it turns the input (`None`: a
    /// muscle sets the rotation), `steps`, the link-length input when the model can run
    /// without landmarks (`lengths`), and the joint reactions choice.
    pub fn parameters_for(
        rotation: Option<(f64, &'static str)>,
        lengths: bool,
    ) -> Vec<ParameterDef> {
        let mut p = Vec::new();
        if let Some((default_rotation_deg, rotation_meaning)) = rotation {
            p.push(ParameterDef::number(
                ROTATION_KEY,
                default_rotation_deg,
                "deg",
                rotation_meaning,
            ));
        }
        p.push(ParameterDef::number(
            STEPS_KEY,
            30.0,
            "",
            "number of equal steps of the motion",
        ));
        if lengths {
            p.extend(construct::length_parameters());
        }
        p.push(ParameterDef {
            key: std::borrow::Cow::Borrowed(JOINT_REACTIONS_KEY),
            default: linkage_core::mechanism::ParamValue::Text("none".into()),
            unit: std::borrow::Cow::Borrowed(""),
            meaning: std::borrow::Cow::Borrowed(
                "Joint reaction forces from the statics (faer) with the output link held by 1 N across it at \
                 the coupler-output joint, resisting the motion: \"none\" (default), \"ends\" (summary keys \
                 joint_force_* at the start and end) or \"steps\" (also every step row); one statics solve costs about twice a whole 30-step KT report",
            ),
        });
        p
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
        // Reports take their summary keys from the quantities.
        for q in &mut self.summary {
            fix(&mut q.key);
        }
    }

    /// Runs the model on one specimen.
    pub fn simulate(&self, specimen: &Specimen) -> Result<Report, OralHyoidError> {
        let settings = self.settings(specimen)?;
        let run = self.run(&settings, &run::Input::named(specimen), true)?;
        Ok(self.report(&run))
    }

    /// [`FourBarModel::simulate`] without step rows and drawing: the same summary and labels.
    pub fn summarize(&self, specimen: &Specimen) -> Result<Report, OralHyoidError> {
        let mut report = Report::default();
        self.summarize_into(specimen, &mut report)?;
        Ok(report)
    }

    /// [`FourBarModel::summarize`] into `report`, reusing its storage.
    pub fn summarize_into(
        &self,
        specimen: &Specimen,
        report: &mut Report,
    ) -> Result<(), OralHyoidError> {
        self.summarize_keys_into(specimen, &|_| true, report)
    }

    /// [`FourBarModel::summarize_into`] of the summary keys for which `wanted` is true (and
    /// every label), leaving out the work only the others need (the angular-velocity solves
    /// of the instantaneous KTs, the reactions).
    pub fn summarize_keys_into(
        &self,
        specimen: &Specimen,
        wanted: &dyn Fn(&str) -> bool,
        report: &mut Report,
    ) -> Result<(), OralHyoidError> {
        let settings = self.settings(specimen)?;
        let run = self.run(&settings, &run::Input::named(specimen), false)?;
        report.clear();
        self.summary_into(&run, report, wanted);
        Ok(())
    }
}
