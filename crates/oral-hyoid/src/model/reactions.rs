//! Joint reaction forces of a four-bar (`joint_reactions`): the force in each joint when the
//! output link is held by 1 N across it at the coupler–output joint, resisting the motion,
//! and the input balances it by a torque; solved with faer (`FourBar::solve_statics`).
//!
//! Magnitudes are in N per N of that load (unitless ratios, so they do not change with the
//! specimen's scale); directions are degrees from the fixed link (input pivot → output pivot),
//! positive in the input's opening sense; `input_force` is the balancing torque over the
//! input link's length (the force across the input at the input–coupler joint, N per N). By
//! virtual work `input_force`·|input| = |output KT|·|output| (tested).

use linkage_core::fourbar::{AngularVelocities, FourBar, Link, Pose};
use linkage_core::geometry::cross;
use linkage_core::mechanism::{Quantity, Specimen};
use linkage_core::statics::Balance;

use super::JOINT_REACTIONS_KEY;
use crate::error::{OralHyoidError, bad_parameter};

/// Which outputs carry joint reactions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointReactions {
    /// None (the default).
    None,
    /// At the start and the end (summary).
    Ends,
    /// At the start and the end and at every step.
    Steps,
}

impl JointReactions {
    /// From the specimen's parameter.
    pub fn of(specimen: &Specimen) -> Result<Self, OralHyoidError> {
        match specimen.text_or(JOINT_REACTIONS_KEY, "none")? {
            "none" => Ok(Self::None),
            "ends" => Ok(Self::Ends),
            "steps" => Ok(Self::Steps),
            other => Err(bad_parameter(
                JOINT_REACTIONS_KEY,
                format!("expected \"none\", \"ends\" or \"steps\", found \"{other}\""),
            )
            .into()),
        }
    }
}

impl super::FourBarModel {
    /// [`linkage_core::mechanism::Mechanism::reported_quantities`]: without joint reactions
    /// (`joint_reactions = "none"`, the default), none of their keys.
    pub fn reported_quantities(&self, set: &Specimen) -> std::borrow::Cow<'_, [Quantity]> {
        match JointReactions::of(set) {
            Ok(JointReactions::None) => self
                .summary
                .iter()
                .filter(|q| !is_reaction_key(&q.key))
                .cloned()
                .collect(),
            _ => std::borrow::Cow::Borrowed(&self.summary),
        }
    }
}

/// Whether summary key `key` is a joint reaction output (`joint_force_*`, `input_force_*`),
/// reported only with `joint_reactions` other than `"none"`.
pub(crate) fn is_reaction_key(key: &str) -> bool {
    key.starts_with("joint_force_") || key.starts_with("input_force_")
}

/// Joint forces at one pose: magnitudes and directions (deg) at the input pivot, the
/// input–coupler joint, the coupler–output joint and the output pivot, and the input force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reactions {
    /// Magnitudes (N per N of output load).
    pub magnitude: [f64; 4],
    /// Directions from the fixed link, opening sense positive (deg).
    pub direction_deg: [f64; 4],
    /// Balancing input torque over the input length (N per N).
    pub input_force: f64,
}

impl Reactions {
    /// All absent (a toggle, or no velocity solution).
    pub const ABSENT: Self = Self {
        magnitude: [f64::NAN; 4],
        direction_deg: [f64::NAN; 4],
        input_force: f64::NAN,
    };
}

/// The reactions at `pose` with angular velocities `w` (the output's sense of motion) and
/// world-frame opening sign `sense`; absent at a toggle.
pub fn at(fb: &FourBar, pose: &Pose, w: Option<AngularVelocities>, sense: f64) -> Reactions {
    let Some(w) = w else {
        return Reactions::ABSENT;
    };
    let lengths = fb.lengths();
    // 1 N across the output at the coupler–output joint, against the output's motion
    // (`w` is per unit counterclockwise input rate; the opening input turns by `sense`).
    let resist = -(sense * w.output).signum() * lengths.output;
    let Ok(s) = fb.solve_statics(pose, &[], &[(Link::Output, resist)], Balance::InputTorque) else {
        return Reactions::ABSENT;
    };
    let fixed = pose.joints[3] - pose.joints[0];
    let forces = [
        s.ground_on_input,
        s.input_on_coupler,
        s.coupler_on_output,
        s.ground_on_output,
    ];
    Reactions {
        magnitude: forces.map(|v| v.norm()),
        direction_deg: forces.map(|v| (sense * cross(fixed, v)).atan2(fixed.dot(&v)).to_degrees()),
        input_force: s.balance.abs() / lengths.input,
    }
}
