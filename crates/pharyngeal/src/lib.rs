//! # pharyngeal
//!
//! PharyngoModel 2.0 (Grubich & Westneat 2006, *J. Anat.* 209:79-92): the upper pharyngeal
//! jaw bite of the red drum *Sciaenops ocellatus* as a four-bar linkage, on `linkage-core`.
//!
//! Mechanism: skull and lower jaw (CB5) are fixed (landmarks 1, 2, 8, 9, 10, 12). The closed
//! chain 8-5-3-2 is a four-bar with OP (8→5) as input link, the medial arm of EB4 (5→3) as
//! coupler and PB3 (3→2, pivoting on 2) as output. LP (1→4, 4 rigid on EB4) is shortened from
//! rest in 0.5% steps to 10%; its length picks the position at every step. OP is isometric
//! (or shortened by `op_shortening`); LE and OD follow the linkage.
//!
//! The report holds every Methods variable per step, the Table 4/5 quantities under the keys
//! of the published reference table, and a virtual-work bite force (`bite_force_static_*`)
//! beside the paper's lever/linkage decomposition. See `docs/pharyngeal-model.md`.
//!
//! ```
//! use linkage_core::prelude::*;
//! use pharyngeal::PharyngealJaw;
//! // Fish 2 of Table 3.
//! let xy = [(4.33, 5.13), (5.68, 2.56), (3.52, 2.49), (1.94, 3.45), (2.80, 3.53), (4.74, 2.78),
//!           (3.64, 1.94), (1.93, 1.98), (2.59, 0.63), (4.45, 0.73), (2.45, 3.50), (6.06, 5.26)];
//! let mut fish = Specimen::new("fish-2");
//! for (def, (x, y)) in PharyngealJaw.landmarks().iter().zip(xy) {
//!     fish.landmarks.insert(def.name.to_string(), Point::new(x, y));
//! }
//! let report = PharyngealJaw.simulate(&fish).unwrap();
//! assert_eq!(report.steps.len(), 21);
//! let kt = report.summary_value("kt").unwrap();
//! assert!((kt - 0.54).abs() < 0.02);
//! ```

pub mod drawing;
pub mod error;
pub mod forces;
pub mod insertion;
pub mod kinematics;
pub mod landmarks;
pub mod motion;
pub mod parameters;
pub mod reactions;
pub mod steps;
pub mod summary;

use linkage_core::mechanism::{
    LandmarkDef, Mechanism, MechanismError, ParameterDef, Quantity, Specimen,
};
use linkage_core::report::{Drawing, Report, StepTable};

pub use error::PharyngealError;
pub use landmarks::{LANDMARKS, Landmarks};
pub use parameters::{BiteParameters, MuscleForces, PARAMETERS};
pub use steps::{STEP_QUANTITIES, StepValues};
pub use summary::{SUMMARY_QUANTITIES, Summary};

/// The PharyngoModel 2.0 mechanism (registry id `"pharyngeal"`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PharyngealJaw;

/// A simulated bite with its typed summary and rows (what [`PharyngealJaw::simulate`] turns
/// into a [`Report`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Bite {
    /// The solved positions.
    pub motion: motion::BiteMotion,
    /// One row per step, the first at rest.
    pub steps: Vec<StepValues>,
    /// The summary.
    pub summary: Summary,
    /// The insertion-angle bookkeeping used.
    pub insertion_angles: insertion::InsertionAngles,
    /// The joint reactions of every step (`joint_reactions = "steps"`), aligned with
    /// `steps`; empty in the other modes.
    pub step_reactions: Vec<reactions::Reactions>,
}

/// Simulates the bite of one specimen given its landmarks (typed entry point).
pub fn simulate_bite(lm: &Landmarks, params: &BiteParameters) -> Result<Bite, PharyngealError> {
    simulate_bite_with(lm, params, None)
}

/// [`simulate_bite`], `program_lp_fraction` as in [`bite_report_with_program_lp_length`].
fn simulate_bite_with(
    lm: &Landmarks,
    params: &BiteParameters,
    program_lp_fraction: Option<f64>,
) -> Result<Bite, PharyngealError> {
    let n = params.step_count();
    let per_step = params.joint_reactions == reactions::JointReactions::Steps;
    let mut configurations = Vec::with_capacity(n + 1);
    let mut rows: Vec<StepValues> = Vec::with_capacity(n + 1);
    let mut step_reactions = Vec::with_capacity(if per_step { n + 1 } else { 0 });
    let mut statics = StepStatics::default();
    let mut maker: Option<RowMaker> = None;
    let frame = motion::solve_streaming(lm, params, |k, c| {
        let m = maker.get_or_insert_with(|| RowMaker::at_rest(c, params, program_lp_fraction));
        rows.push(m.row(c, k == 0));
        if per_step {
            step_reactions.push(statics.at(c, k, params));
        }
        configurations.push(*c);
    })?;
    statics.checked()?;
    let maker = maker.expect("the rest position is visited");
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let mut summary = summary::summarize(
        first,
        last,
        &maker.ctx.ma,
        &params.forces,
        first.lp_length,
        &maker.rest_geometric,
        lm,
    );
    if per_step {
        summary.set_reactions(step_reactions[0], step_reactions[step_reactions.len() - 1]);
    } else {
        add_reactions(
            &mut summary,
            params,
            [
                &configurations[0],
                &configurations[configurations.len() - 1],
            ],
        )?;
    }
    Ok(Bite {
        motion: motion::BiteMotion {
            frame,
            steps: configurations,
        },
        steps: rows,
        summary,
        insertion_angles: params.insertion_angles,
        step_reactions,
    })
}

/// [`simulate_bite`] followed by [`Bite::to_report`], the same report, without keeping
/// the steps: each row goes into the report as it is computed (less memory written and
/// read back, no per-step vectors).
pub fn bite_report(lm: &Landmarks, params: &BiteParameters) -> Result<Report, PharyngealError> {
    bite_report_with(lm, params, None, Rows::Kept)
}

/// [`bite_report`] without its step rows and drawing: the same summary and labels, for
/// callers that read only those (tables of summaries, Monte Carlo replicates). The steps are
/// still all computed (the summary needs the rest and end rows, and every step's gape for
/// the occlusion label), only not stored.
///
/// ```
/// use linkage_core::geometry::Point;
/// use pharyngeal::{BiteParameters, Landmarks, bite_report, bite_summary};
/// let fish = &jawlink_fixtures::pharyngeal::table3()[1];
/// let lm = Landmarks(fish.landmarks.map(|(x, y)| Point::new(x, y)));
/// let params = BiteParameters::default();
/// let (full, short) = (bite_report(&lm, &params).unwrap(), bite_summary(&lm, &params).unwrap());
/// assert_eq!((short.summary, short.labels), (full.summary, full.labels));
/// assert!(short.steps.is_empty() && short.drawing.is_none());
/// ```
pub fn bite_summary(lm: &Landmarks, params: &BiteParameters) -> Result<Report, PharyngealError> {
    bite_report_with(lm, params, None, Rows::Dropped)
}

/// Whether a report keeps its step rows and drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rows {
    Kept,
    Dropped,
}

/// [`bite_report`] with R1's initial LP angle read at the LP length
/// `program_lp_fraction`·|1-4| instead of the final length (1 − `lp_shortening`)·|1-4|
/// (`insertion_angles = "pharyngomodel"` only; the geometric mode ignores it).
///
/// Not a model option: it exists for the evidence of `docs/pharyngeal-model.md`, which scans
/// this fraction (`cargo run -p pharyngeal --example r1_evidence`) to show that the
/// simulation's own end length, 0.9, is where the published cells are reproduced.
pub fn bite_report_with_program_lp_length(
    lm: &Landmarks,
    params: &BiteParameters,
    program_lp_fraction: f64,
) -> Result<Report, PharyngealError> {
    bite_report_with(lm, params, Some(program_lp_fraction), Rows::Kept)
}

fn bite_report_with(
    lm: &Landmarks,
    params: &BiteParameters,
    program_lp_fraction: Option<f64>,
    rows: Rows,
) -> Result<Report, PharyngealError> {
    if params.joint_reactions == reactions::JointReactions::Steps {
        // Every row needs the statics of its configuration: the typed bite keeps them (the
        // streamed loop below stays the default's, without reactions).
        let mut report = simulate_bite_with(lm, params, program_lp_fraction)?.to_report();
        if rows == Rows::Dropped {
            report.steps = StepTable::default();
            report.step_keys = std::borrow::Cow::Borrowed(&[]);
            report.drawing = None;
        }
        return Ok(report);
    }
    let n = params.step_count();
    let mut report = match rows {
        Rows::Kept => empty_report(&steps::STEP_KEYS, n + 1),
        Rows::Dropped => empty_report(&[], 0),
    };
    let mut maker: Option<RowMaker> = None;
    // The configurations and rows of the rest position and the last step.
    let mut ends: Option<(motion::Configuration, StepValues)> = None;
    let mut last: Option<(motion::Configuration, StepValues)> = None;
    let mut occlusion = None;
    let frame = motion::solve_streaming(lm, params, |k, c| {
        let m = maker.get_or_insert_with(|| RowMaker::at_rest(c, params, program_lp_fraction));
        let row = m.row(c, k == 0);
        if rows == Rows::Kept {
            report.push_step_array(row.to_array());
        }
        if occlusion.is_none() && row.gape < 0.0 {
            occlusion = Some((k, row.lp_shortening_percent));
        }
        if k == 0 {
            ends = Some((*c, row));
        }
        if k == n {
            last = Some((*c, row));
        }
    })?;
    let maker = maker.expect("the rest position is visited");
    let (rest, rest_row) = ends.expect("the rest position is visited");
    let (end, end_row) = last.expect("the last step is visited");
    let mut summary = summary::summarize(
        &rest_row,
        &end_row,
        &maker.ctx.ma,
        &params.forces,
        rest_row.lp_length,
        &maker.rest_geometric,
        lm,
    );
    add_reactions(&mut summary, params, [&rest, &end])?;
    finish_report(
        &mut report,
        &summary,
        params.insertion_angles,
        occlusion,
        [&rest, &end],
        &frame,
    );
    if rows == Rows::Dropped {
        report.drawing = None;
    }
    Ok(report)
}

/// The joint reactions at rest and at the end into `summary`, when the parameters ask.
fn add_reactions(
    summary: &mut Summary,
    params: &BiteParameters,
    ends: [&motion::Configuration; 2],
) -> Result<(), PharyngealError> {
    if params.joint_reactions == reactions::JointReactions::None {
        return Ok(());
    }
    let frame = reactions::ReactionFrame::at_rest(ends[0]);
    summary.set_reactions(
        reactions_at(ends[0], 0, params, &frame)?,
        reactions_at(ends[1], params.step_count(), params, &frame)?,
    );
    Ok(())
}

/// The joint reactions of configuration `c` (step `step`), the error naming the step.
fn reactions_at(
    c: &motion::Configuration,
    step: usize,
    params: &BiteParameters,
    frame: &reactions::ReactionFrame,
) -> Result<reactions::Reactions, PharyngealError> {
    reactions::joint_reactions(c, &params.forces, frame).map_err(|source| PharyngealError::Step {
        step,
        percent: 100.0 * c.lp_fraction,
        source,
    })
}

/// The joint reactions of every step (`joint_reactions = "steps"`), given the steps in
/// order from rest: the frame of the rest position and the first error.
#[derive(Default)]
struct StepStatics {
    frame: Option<reactions::ReactionFrame>,
    failure: Option<PharyngealError>,
}

impl StepStatics {
    /// The reactions of step `k`, absent (and the error kept) where the statics fail.
    fn at(
        &mut self,
        c: &motion::Configuration,
        k: usize,
        params: &BiteParameters,
    ) -> reactions::Reactions {
        let frame = *self
            .frame
            .get_or_insert_with(|| reactions::ReactionFrame::at_rest(c));
        reactions_at(c, k, params, &frame).unwrap_or_else(|e| {
            self.failure.get_or_insert(e);
            reactions::Reactions::ABSENT
        })
    }

    /// The first error of the steps, if any.
    fn checked(self) -> Result<(), PharyngealError> {
        self.failure.map_or(Ok(()), Err)
    }
}

/// The row computations of one bite: the per-specimen constants and the kinematics
/// tracker, set up at the rest position.
struct RowMaker {
    ctx: steps::StepContext,
    tracker: kinematics::KinematicsTracker,
    /// The paper's forces at rest with the angles measured on the resting pose (whatever
    /// the mode): the `*_geometric_initial` summary keys.
    rest_geometric: forces::PaperForces,
}

impl RowMaker {
    /// Set up at the rest position `rest` (step 0, which the rows then start with);
    /// `program_lp_fraction` overrides the LP length of R1's initial angle (a study hook).
    fn at_rest(
        rest: &motion::Configuration,
        params: &BiteParameters,
        program_lp_fraction: Option<f64>,
    ) -> Self {
        let ma = forces::MechanicalAdvantages::of(&rest.landmarks, rest.le_insertion);
        let sense = kinematics::closing_sense(&rest.landmarks);
        let tracker = kinematics::KinematicsTracker::new(rest, sense);
        let rest_kinematics = tracker.rest();
        let rest_angles = insertion::InsertionSet::geometric(&rest.landmarks, rest.le_insertion);
        let rigid = forces::RigidSides::of(&rest.landmarks);
        let rest_geometric = forces::paper_forces(
            &rest.landmarks,
            &rest_angles,
            &ma,
            &params.forces,
            &rigid,
            rest.muscle_lengths.od,
        );
        let book = insertion::AngleBook::new(
            params.insertion_angles,
            &rest.landmarks,
            &rest_angles,
            &steps::insertion_radians(&rest_kinematics),
            rest_kinematics.lp_length
                * program_lp_fraction
                    .unwrap_or_else(|| 1.0 - params.lp_fraction(params.step_count())),
        );
        let ctx = steps::StepContext {
            sense,
            ma,
            forces: params.forces,
            rest: rest_kinematics,
            book,
            rigid,
        };
        Self {
            ctx,
            tracker,
            rest_geometric,
        }
    }

    /// The row of the next configuration (`at_rest` for step 0).
    #[inline]
    fn row(&mut self, c: &motion::Configuration, at_rest: bool) -> StepValues {
        steps::step(c, &self.ctx, &mut self.tracker, at_rest).values
    }
}

/// A report with the step columns `keys` and room for `rows` rows, the summary and the
/// labels (one allocation each).
fn empty_report(keys: &'static [linkage_core::mechanism::Key], rows: usize) -> Report {
    // What `Report::with_step_keys` builds, the keys borrowed from a static array.
    let mut report = Report {
        step_keys: std::borrow::Cow::Borrowed(keys),
        steps: StepTable::with_width(keys.len()),
        ..Report::default()
    };
    report.summary.reserve_exact(SUMMARY_QUANTITIES.len());
    report.labels.reserve_exact(2);
    report.steps.reserve_exact(rows);
    report
}

/// Completes a report whose rows are in: the summary, the labels (`occlusion`: the first
/// step with a negative gape and its LP shortening) and the drawing of the rest and last
/// configurations `frames`.
fn finish_report(
    report: &mut Report,
    summary: &Summary,
    insertion_angles: insertion::InsertionAngles,
    occlusion: Option<(usize, f64)>,
    frames: [&motion::Configuration; 2],
    to_world: &motion::LocalFrame,
) {
    summary.push_into(report);
    report.push_label("insertion_angles", insertion_angles.name());
    if let Some((k, percent)) = occlusion {
        report.push_label(
            "occlusion",
            format!(
                "the tooth 7 crosses the CB5 line 8-10 at step {k} ({percent:.1}% LP shortening)"
            ),
        );
    }
    report.drawing = Some(Drawing {
        initial: drawing::frame(frames[0], to_world),
        last: drawing::frame(frames[1], to_world),
    });
}

impl Bite {
    /// The bite as a [`Report`] (summary, step rows, drawing of the first and last frame).
    pub fn to_report(&self) -> Report {
        let mut report = if self.step_reactions.is_empty() {
            empty_report(&steps::STEP_KEYS, self.steps.len())
        } else {
            empty_report(&steps::STEP_KEYS_WITH_REACTIONS, self.steps.len())
        };
        if self.step_reactions.is_empty() {
            for row in &self.steps {
                report.push_step_array(row.to_array());
            }
        } else {
            for (row, r) in self.steps.iter().zip(&self.step_reactions) {
                report.push_step_array(row.to_array_with(&r.into()));
            }
        }
        let occlusion = self
            .steps
            .iter()
            .enumerate()
            .find(|(_, r)| r.gape < 0.0)
            .map(|(k, r)| (k, r.lp_shortening_percent));
        let steps = &self.motion.steps;
        finish_report(
            &mut report,
            &self.summary,
            self.insertion_angles,
            occlusion,
            [&steps[0], &steps[steps.len() - 1]],
            &self.motion.frame,
        );
        report
    }
}

impl Mechanism for PharyngealJaw {
    fn id(&self) -> &str {
        "pharyngeal"
    }

    fn description(&self) -> &str {
        "PharyngoModel 2.0 (Grubich & Westneat 2006): upper pharyngeal jaw bite of Sciaenops \
         ocellatus as a four-bar (skull-CB5 fixed, OP input, EB4 coupler, PB3 output) driven \
         by 10% LP shortening in 0.5% steps; lever and linkage bite forces as published, and a \
         virtual-work bite force at the PB3 canine tooth."
    }

    fn landmarks(&self) -> &[LandmarkDef] {
        LANDMARKS
    }

    fn parameters(&self) -> &[ParameterDef] {
        &PARAMETERS[..]
    }

    fn summary_quantities(&self) -> &[Quantity] {
        SUMMARY_QUANTITIES
    }

    fn reported_quantities(&self, set: &Specimen) -> std::borrow::Cow<'_, [Quantity]> {
        let reactions = set
            .text_or(
                "joint_reactions",
                reactions::JointReactions::default().name(),
            )
            .ok()
            .and_then(|t| reactions::JointReactions::parse(t).ok());
        match reactions {
            Some(reactions::JointReactions::None) => SUMMARY_QUANTITIES
                .iter()
                .filter(|q| {
                    !q.key.starts_with("joint_force_")
                        && !q.key.starts_with("joint_reaction_bite_force_")
                })
                .cloned()
                .collect(),
            _ => std::borrow::Cow::Borrowed(SUMMARY_QUANTITIES),
        }
    }

    fn step_quantities(&self) -> &[Quantity] {
        STEP_QUANTITIES
    }

    fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        let lm = Landmarks::from_specimen(specimen).map_err(PharyngealError::from)?;
        let params = BiteParameters::from_specimen(specimen).map_err(PharyngealError::from)?;
        Ok(bite_report(&lm, &params)?)
    }

    fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        let lm = Landmarks::from_specimen(specimen).map_err(PharyngealError::from)?;
        let params = BiteParameters::from_specimen(specimen).map_err(PharyngealError::from)?;
        Ok(bite_summary(&lm, &params)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The streamed report is the typed bite's report, in every mode (insertion angles and
    /// joint reactions), with a shortening OP (which rebuilds the linkage at every step),
    /// and the same error when a step is out of reach.
    #[test]
    fn bite_report_equals_the_typed_bites_report() {
        let lm = landmarks::table3_fish2();
        for insertion_angles in [
            insertion::InsertionAngles::PharyngoModel,
            insertion::InsertionAngles::Geometric,
        ] {
            for joint_reactions in [
                reactions::JointReactions::None,
                reactions::JointReactions::Ends,
                reactions::JointReactions::Steps,
            ] {
                for (op_shortening, lp_shortening) in [
                    (0.0, 0.1),
                    (0.01, 0.1),
                    (0.05, 0.1),
                    (0.0, 0.0),
                    (0.0, 0.012),
                ] {
                    let params = BiteParameters {
                        insertion_angles,
                        joint_reactions,
                        op_shortening,
                        lp_shortening,
                        ..BiteParameters::default()
                    };
                    let typed = simulate_bite(&lm, &params).map(|b| b.to_report());
                    assert_eq!(bite_report(&lm, &params), typed);
                }
            }
        }
    }
}
