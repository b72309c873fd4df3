//! The summary values of a model in the order a report holds them, each with what computes
//! it: one table per model, made with its quantities, that drives both a report's summary
//! and a Monte Carlo replicate's row of values, so that the two cannot drift apart.

use linkage_core::mechanism::Quantity;

use super::quantities::{DIAGONAL_KEY, link_lengths_at};
use super::{FourBarModel, ROTATION_KEY};

/// One summary value of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// `kt`: the headline link's finite KT.
    HeadlineKt,
    /// `kt_instantaneous_start`.
    HeadlineKtStart,
    /// `kt_instantaneous_end`.
    HeadlineKtEnd,
    /// The input rotation (deg).
    InputRotation,
    /// The total rotation of reported link `i` (deg).
    Rotation(usize),
    /// The finite KT of reported link `i`.
    Kt(usize),
    /// The instantaneous KT of reported link `i` at the start.
    KtStart(usize),
    /// The instantaneous KT of reported link `i` at the end.
    KtEnd(usize),
    /// The transmission angle at the start (deg).
    TransmissionInitial,
    /// The transmission angle at the end (deg).
    TransmissionEnd,
    /// The force in joint `joint` at the start (`end: false`) or the end.
    JointForce {
        /// At the end of the motion.
        end: bool,
        /// Joint, loop order.
        joint: usize,
    },
    /// The direction of that force (deg).
    JointForceDirection {
        /// At the end of the motion.
        end: bool,
        /// Joint, loop order.
        joint: usize,
    },
    /// The balancing input force.
    InputForce {
        /// At the end of the motion.
        end: bool,
    },
    /// The displacement of tracked point `i`.
    Displacement(usize),
    /// The resting length of link `i` (input, coupler, output, fixed).
    LinkLength(usize),
    /// The resting diagonal.
    Diagonal,
}

impl Output {
    /// Whether it is a joint reaction output (reported only with `joint_reactions`).
    pub fn is_reaction(self) -> bool {
        matches!(
            self,
            Output::JointForce { .. }
                | Output::JointForceDirection { .. }
                | Output::InputForce { .. }
        )
    }

    /// Whether it needs the angular velocities at the first and last poses.
    pub fn needs_velocities(self) -> bool {
        self.is_reaction()
            || matches!(
                self,
                Output::HeadlineKtStart
                    | Output::HeadlineKtEnd
                    | Output::KtStart(_)
                    | Output::KtEnd(_)
            )
    }
}

/// The summary values of `model` in report order, each with the index of its quantity in
/// `summary` (the model's [`FourBarModel::summary`], being made).
pub(super) fn layout(model: &FourBarModel, summary: &[Quantity]) -> Vec<(Output, usize)> {
    let mut out = Vec::with_capacity(summary.len());
    let mut add = |o: Output, key: &str| {
        if let Some(i) = summary.iter().position(|q| q.key == key) {
            out.push((o, i));
        }
    };
    if model.headline_alias {
        add(Output::HeadlineKt, "kt");
        add(Output::HeadlineKtStart, "kt_instantaneous_start");
        add(Output::HeadlineKtEnd, "kt_instantaneous_end");
    }
    add(Output::InputRotation, ROTATION_KEY);
    for (i, r) in model.reported.iter().enumerate() {
        add(Output::Rotation(i), &r.rotation);
        add(Output::Kt(i), &r.kt);
        add(Output::KtStart(i), &r.kt_start);
        add(Output::KtEnd(i), &r.kt_end);
    }
    add(
        Output::TransmissionInitial,
        "transmission_angle_initial_deg",
    );
    add(Output::TransmissionEnd, "transmission_angle_end_deg");
    for (end, when) in [(false, "initial"), (true, "end")] {
        for (joint, j) in model.joints.iter().enumerate() {
            add(
                Output::JointForce { end, joint },
                &format!("joint_force_{j}_{when}"),
            );
            add(
                Output::JointForceDirection { end, joint },
                &format!("joint_force_{j}_direction_{when}_deg"),
            );
        }
        add(Output::InputForce { end }, &format!("input_force_{when}"));
    }
    for (i, p) in model.points.iter().enumerate() {
        add(Output::Displacement(i), &p.displacement);
    }
    // The four quantities before the diagonal, as the report has always taken them.
    add(Output::Diagonal, DIAGONAL_KEY);
    if let Some(first) = link_lengths_at(summary) {
        let diagonal = out.len() - 1;
        for i in 0..4 {
            out.insert(diagonal + i, (Output::LinkLength(i), first + i));
        }
    }
    out
}
