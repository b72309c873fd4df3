//! The report of one simulation: step rows, summary, labels and drawing.

use std::borrow::Cow;

use linkage_core::driver::LengthDriver;
use linkage_core::fourbar::{AngularVelocities, FourBar, Link, PointId};
use linkage_core::mechanism::Key;
use linkage_core::report::Report;

use super::quantities;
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
        self.summary_with(run, &mut report, Some((first_w, last_w)), &|_| true);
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
        self.summary_with(run, report, None, wanted);
    }

    /// Adds the wanted summary keys and every label of a run to `report`, from the angular
    /// velocities at the first and last poses when already solved (`w`), else solving them
    /// only when a wanted key needs them.
    fn summary_with(
        &self,
        run: &Run,
        report: &mut Report,
        w: Option<(Option<AngularVelocities>, Option<AngularVelocities>)>,
        wanted: &dyn Fn(&str) -> bool,
    ) {
        let Run {
            fb, motion, sense, ..
        } = run;
        let sense = *sense;
        let n = motion.poses.len();
        let start_difference = sweep::coupler_output_difference(&motion.poses[0]);
        let total = |l: Link| {
            sense * (motion.total_rotation(l) - motion.total_rotation(reference_of(run.frame, l)))
        };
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
        let kt_at = |w: Option<AngularVelocities>, l: Link| {
            self.kt_value(kt_of(w, l, reference_of(run.frame, l)))
        };
        let first = &motion.poses[0];
        let last = &motion.poses[n - 1];
        // The reaction keys (run-time strings) only when the run computes reactions.
        let reaction_keys: Vec<[String; 2]> = if run.reactions == JointReactions::None {
            Vec::new()
        } else {
            let mut keys = Vec::with_capacity(2 * self.joints.len() + 2);
            for when in ["initial", "end"] {
                for j in &self.joints {
                    keys.push([
                        format!("joint_force_{j}_{when}"),
                        format!("joint_force_{j}_direction_{when}_deg"),
                    ]);
                }
                keys.push([format!("input_force_{when}"), String::new()]);
            }
            keys
        };
        let reactions_wanted = reaction_keys.iter().flatten().any(|k| wanted(k));
        let headline = self.headline_alias.then(|| self.reported[0].link);
        let headline_instantaneous = headline.is_some()
            && (wanted("kt_instantaneous_start") || wanted("kt_instantaneous_end"));
        // The angular-velocity solves only when an instantaneous KT or a reaction is wanted.
        let (first_w, last_w) = match w {
            Some(w) => w,
            None if reactions_wanted
                || headline_instantaneous
                || self
                    .reported
                    .iter()
                    .any(|r| wanted(&r.kt_start) || wanted(&r.kt_end)) =>
            {
                let w = |pose| fb.angular_velocities(pose).ok();
                (w(first), w(last))
            }
            None => (None, None),
        };
        let mut push = |key: Key, value: &dyn Fn() -> f64| {
            if wanted(&key) {
                report.push_summary(key, value());
            }
        };
        if let Some(h) = headline {
            push(Cow::Borrowed("kt"), &|| kt(h));
            push(Cow::Borrowed("kt_instantaneous_start"), &|| {
                kt_at(first_w, h)
            });
            push(Cow::Borrowed("kt_instantaneous_end"), &|| kt_at(last_w, h));
        }
        push(Cow::Borrowed(ROTATION_KEY), &|| {
            run.requested_deg.unwrap_or(input.to_degrees())
        });
        for r in &self.reported {
            push(r.rotation.clone(), &|| total(r.link).to_degrees());
            push(r.kt.clone(), &|| kt(r.link));
            push(r.kt_start.clone(), &|| kt_at(first_w, r.link));
            push(r.kt_end.clone(), &|| kt_at(last_w, r.link));
        }
        push(Cow::Borrowed("transmission_angle_initial_deg"), &|| {
            sweep::transmission_angle(start_difference, &motion.rotations[0]).to_degrees()
        });
        push(Cow::Borrowed("transmission_angle_end_deg"), &|| {
            sweep::transmission_angle(start_difference, &motion.rotations[n - 1]).to_degrees()
        });
        if reactions_wanted {
            let mut keys = reaction_keys.into_iter();
            for (pose, w) in [(first, first_w), (last, last_w)] {
                let r = reactions::at(fb, pose, w, sense);
                for (m, d) in r.magnitude.iter().zip(&r.direction_deg) {
                    let [mk, dk] = keys.next().unwrap_or_default();
                    push(Cow::Owned(mk), &|| *m);
                    push(Cow::Owned(dk), &|| *d);
                }
                let [fk, _] = keys.next().unwrap_or_default();
                push(Cow::Owned(fk), &|| r.input_force);
            }
        }
        for (p, id) in self.points.iter().zip(&run.tracked) {
            push(p.displacement.clone(), &|| {
                (fb.position(last, *id) - fb.position(first, *id)).norm()
            });
        }
        let lengths = fb.lengths();
        let at_rest = [
            lengths.input,
            lengths.coupler,
            lengths.output,
            lengths.ground,
        ];
        for (q, length) in quantities::link_length_keys(&self.summary)
            .unwrap_or_default()
            .iter()
            .zip(at_rest)
        {
            push(q.key.clone(), &|| length);
        }
        push(Cow::Borrowed(quantities::DIAGONAL_KEY), &|| {
            (first.joints[1] - first.joints[3]).norm()
        });
        report.push_label("grashof_type", lengths.grashof_type().label());
        if let (Some(f), Some((_, _, i))) = (&self.frame, run.frame) {
            report.push_label(f.parameter.clone(), f.options[i].0.clone());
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
