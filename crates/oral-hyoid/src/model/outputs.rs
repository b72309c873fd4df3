//! The report of one simulation: step rows, summary, labels and drawing.

use std::borrow::Cow;

use linkage_core::driver::LengthDriver;
use linkage_core::fourbar::{AngularVelocities, FourBar, Link, PointId};
use linkage_core::mechanism::Key;
use linkage_core::report::Report;

use super::layout::Output;
use super::reactions::{self, JointReactions};
use super::run::Run;
use super::{FourBarModel, ROTATION_KEY, TRANSMISSION};
use crate::{draw, sweep};

impl FourBarModel {
    /// Step columns: the driver first, then the links, the transmission angle and the
    /// shortening driver's length.
    fn step_keys(&self, shortening: bool, reactions: bool) -> Vec<Key> {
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
        if reactions {
            for j in &self.joints {
                keys.push(Cow::Owned(format!("joint_force_{j}")));
                keys.push(Cow::Owned(format!("joint_force_{j}_direction_deg")));
            }
        }
        keys
    }

    /// The full report of a run: step rows, summary, labels and drawing (a summary alone is
    /// [`FourBarModel::summary_into`]).
    pub(super) fn report(&self, run: &Run) -> Report {
        let Run {
            fb, motion, sense, ..
        } = run;
        let sense = *sense;
        let n = motion.poses.len();
        let start_difference = sweep::coupler_output_difference(&motion.poses[0]);
        let per_step = run.reactions == JointReactions::Steps;
        let mut report = Report::with_step_keys(self.step_keys(run.shortening.is_some(), per_step));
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
                let reference = reference_of(run.frame, r.link);
                row.push((sense * (rot.of(r.link) - rot.of(reference))).to_degrees());
                row.push(self.kt_value(kt_of(w, r.link, reference)));
            }
            row.push(sweep::transmission_angle(start_difference, rot).to_degrees());
            if let Some((rest, fraction)) = run.shortening {
                row.push(match run.muscle {
                    Some(m) => m.length(fb, pose),
                    None => rest * (1.0 - fraction * i as f64 / (n - 1) as f64),
                });
            }
            if per_step {
                let r = reactions::at(fb, pose, w, sense);
                for (m, d) in r.magnitude.iter().zip(&r.direction_deg) {
                    row.push(*m);
                    row.push(*d);
                }
            }
            report.push_step(row.iter().copied());
        }
        self.summary_with(
            run,
            &mut ReportSink {
                report: &mut report,
                wanted: &|_| true,
            },
            Some((first_w, last_w)),
            None,
        );
        self.push_labels(run, &mut report);
        report.drawing = Some(draw::drawing(
            self,
            run_view(run),
            &motion.poses[0],
            &motion.poses[n - 1],
        ));
        report
    }

    /// Adds the summary and labels of a run to `report`: the summary keys for which `wanted`
    /// is true (all of them for `|_| true`), computing only what those need.
    pub(super) fn summary_into(
        &self,
        run: &Run,
        report: &mut Report,
        wanted: &dyn Fn(&str) -> bool,
    ) {
        self.summary_with(run, &mut ReportSink { report, wanted }, None, None);
        self.push_labels(run, report);
    }

    /// Gives `sink` the summary values it wants of a run, in [`FourBarModel::outputs`]
    /// order, from the angular velocities at the first and last poses when already solved
    /// (`w`), else solving them only when a wanted value needs them. `positions` lists the
    /// only positions of `outputs` the sink may want (ascending), when it knows them.
    pub(super) fn summary_with(
        &self,
        run: &Run,
        sink: &mut impl SummarySink,
        w: Option<(Option<AngularVelocities>, Option<AngularVelocities>)>,
        positions: Option<&[usize]>,
    ) {
        let Run { fb, ends, .. } = run;
        let first = &ends.first;
        let last = &ends.last;
        // Joint reactions only when the run computes them.
        let active = |o: Output| run.reactions != JointReactions::None || !o.is_reaction();
        // The positions `sink` may want: the listed ones, else all.
        let n = self.outputs.len();
        // The angular-velocity solves only when an instantaneous KT or a reaction is wanted.
        let needs_velocities = |at: usize| {
            let (o, q) = self.outputs[at];
            o.needs_velocities() && active(o) && sink.wants(at, &self.summary[q].key)
        };
        let solve = || match positions {
            Some(p) => p.iter().any(|&at| needs_velocities(at)),
            None => (0..n).any(needs_velocities),
        };
        let (first_w, last_w) = match w {
            Some(w) => w,
            None if solve() => {
                let w = |pose| fb.angular_velocities(pose).ok();
                (w(first), w(last))
            }
            None => (None, None),
        };
        let mut values = Values {
            run,
            first_w,
            last_w,
            reactions: [None, None],
        };
        let mut emit = |at: usize| {
            let (o, q) = self.outputs[at];
            if active(o) && sink.wants(at, &self.summary[q].key) {
                let value = self.value(o, &mut values);
                sink.put(at, &self.summary[q].key, value);
            }
        };
        match positions {
            Some(p) => p.iter().for_each(|&at| emit(at)),
            None => (0..n).for_each(emit),
        }
    }

    /// The value of output `o` of a run. Kept out of the loop over the wanted outputs on
    /// purpose: inlined there, the compiler computes every output's arithmetic (pure, so it
    /// may) for every run, wanted or not.
    #[inline(never)]
    fn value(&self, o: Output, values: &mut Values<'_>) -> f64 {
        let Values {
            run,
            first_w,
            last_w,
            reactions,
        } = values;
        let (run, first_w, last_w) = (*run, *first_w, *last_w);
        let Run {
            fb, ends, sense, ..
        } = run;
        let sense = *sense;
        let (first, last) = (&ends.first, &ends.last);
        let total =
            |l: Link| sense * (ends.total.of(l) - ends.total.of(reference_of(run.frame, l)));
        let input = || {
            run.requested_deg
                .map_or_else(|| total(Link::Input), f64::to_radians)
        };
        let kt = |l: Link| {
            let input = input();
            self.kt_value(if input.abs() > 1e-12 {
                total(l) / input
            } else {
                f64::NAN
            })
        };
        let kt_at = |w: Option<AngularVelocities>, l: Link| {
            self.kt_value(kt_of(w, l, reference_of(run.frame, l)))
        };
        let transmission = |rotations: &AngularVelocities| {
            let start_difference = sweep::coupler_output_difference(first);
            sweep::transmission_angle(start_difference, rotations).to_degrees()
        };
        let headline = || self.reported[0].link;
        // The reactions at each end, solved at the first value that needs them.
        let mut reaction = |end: bool| {
            *reactions[usize::from(end)].get_or_insert_with(|| {
                let (pose, w) = if end {
                    (last, last_w)
                } else {
                    (first, first_w)
                };
                reactions::at(fb, pose, w, sense)
            })
        };
        match o {
            Output::HeadlineKt => kt(headline()),
            Output::HeadlineKtStart => kt_at(first_w, headline()),
            Output::HeadlineKtEnd => kt_at(last_w, headline()),
            Output::InputRotation => run.requested_deg.unwrap_or(input().to_degrees()),
            Output::Rotation(i) => total(self.reported[i].link).to_degrees(),
            Output::Kt(i) => kt(self.reported[i].link),
            Output::KtStart(i) => kt_at(first_w, self.reported[i].link),
            Output::KtEnd(i) => kt_at(last_w, self.reported[i].link),
            Output::TransmissionInitial => transmission(&ends.start),
            Output::TransmissionEnd => transmission(&ends.total),
            Output::JointForce { end, joint } => reaction(end).magnitude[joint],
            Output::JointForceDirection { end, joint } => reaction(end).direction_deg[joint],
            Output::InputForce { end } => reaction(end).input_force,
            Output::Displacement(i) => {
                let id = run.tracked[i];
                (fb.position(last, id) - fb.position(first, id)).norm()
            }
            Output::LinkLength(i) => {
                let l = fb.lengths();
                [l.input, l.coupler, l.output, l.ground][i]
            }
            Output::Diagonal => (first.joints[1] - first.joints[3]).norm(),
        }
    }

    /// Whether output `o` reads the coupler's rotation over a motion whose frame is `frame`
    /// (its rotation, finite KT or transmission angle; the input rotation and every KT where
    /// a muscle drives the input and it is measured).
    pub(super) fn reads_coupler(&self, o: Output, frame: Option<(Link, Link, usize)>) -> bool {
        let turns = |l: Link| l == Link::Coupler || reference_of(frame, l) == Link::Coupler;
        match o {
            Output::HeadlineKt => turns(self.reported[0].link) || turns(Link::Input),
            Output::Rotation(i) => turns(self.reported[i].link),
            Output::Kt(i) => turns(self.reported[i].link) || turns(Link::Input),
            Output::InputRotation => turns(Link::Input),
            Output::TransmissionInitial | Output::TransmissionEnd => true,
            _ => false,
        }
    }

    /// Adds a run's labels to `report`: the Grashof type, and the frame chosen.
    fn push_labels(&self, run: &Run, report: &mut Report) {
        report.push_label("grashof_type", run.fb.lengths().grashof_type().label());
        if let (Some(f), Some((_, _, i))) = (&self.frame, run.frame) {
            report.push_label(f.parameter.clone(), f.options[i].0.clone());
        }
    }
}

/// What the values of one run are computed from: the run, the angular velocities at its
/// ends (when solved) and its joint reactions at each end (solved at the first value that
/// needs them).
struct Values<'r> {
    run: &'r Run,
    first_w: Option<AngularVelocities>,
    last_w: Option<AngularVelocities>,
    reactions: [Option<reactions::Reactions>; 2],
}

/// Where a run's summary values go: a report, or a replicate's row of values.
pub(super) trait SummarySink {
    /// Whether it wants the value at position `at` of [`FourBarModel::outputs`], of key
    /// `key`.
    fn wants(&self, at: usize, key: &Key) -> bool;
    /// Takes that value (non-finite: absent).
    fn put(&mut self, at: usize, key: &Key, value: f64);
}

/// A report's summary, of the keys `wanted` is true for.
pub(super) struct ReportSink<'a> {
    /// The report.
    pub report: &'a mut Report,
    /// Which keys.
    pub wanted: &'a dyn Fn(&str) -> bool,
}

impl SummarySink for ReportSink<'_> {
    #[inline]
    fn wants(&self, _: usize, key: &Key) -> bool {
        (self.wanted)(key)
    }

    #[inline]
    fn put(&mut self, _: usize, key: &Key, value: f64) {
        self.report.push_summary(key.clone(), value);
    }
}

/// A row of values, one per key a caller asked for: `slots[at]` is where the value at
/// position `at` of [`FourBarModel::outputs`] goes, if wanted. The row is NaN where no
/// value came.
pub(super) struct RowSink<'a> {
    /// Where each output goes.
    pub slots: &'a [Option<usize>],
    /// The row.
    pub row: &'a mut [f64],
}

impl SummarySink for RowSink<'_> {
    #[inline]
    fn wants(&self, at: usize, _: &Key) -> bool {
        self.slots.get(at).is_some_and(Option::is_some)
    }

    #[inline]
    fn put(&mut self, at: usize, _: &Key, value: f64) {
        // As a report stores it: a non-finite value is absent.
        if let (Some(Some(i)), true) = (self.slots.get(at), value.is_finite()) {
            self.row[*i] = value;
        }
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

/// The instantaneous KT of `link` relative to `reference` (the ground: its plain KT).
fn kt_of(w: Option<AngularVelocities>, link: Link, reference: Link) -> f64 {
    w.map_or(f64::NAN, |w| (w.of(link) - w.of(reference)) / w.input)
}

/// The link a reported link's rotation is measured against: the chosen frame's reference
/// for the frame's link, else the ground.
fn reference_of(frame: Option<(Link, Link, usize)>, link: Link) -> Link {
    match frame {
        Some((l, reference, _)) if l == link => reference,
        _ => Link::Ground,
    }
}
