//! Motions: sequences of poses reached by continuity, and finite kinematic transmission.

use crate::error::LinkageError;
use crate::fourbar::{AngularVelocities, Closure, FourBar, Link, Pose};
use crate::geometry::{Vector, cross, turn_angle};

mod closed_form;

/// A sequence of poses from the starting configuration, with the cumulative rotation of
/// every moving link (unwrapped step by step, so rotations beyond ±180° are kept).
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Poses, the first being the start.
    pub poses: Vec<Pose>,
    /// Cumulative rotations (radians, counterclockwise) from the first pose, per pose.
    pub rotations: Vec<AngularVelocities>,
}

impl Motion {
    /// Starts a motion at `pose`.
    pub fn starting_at(pose: Pose) -> Self {
        Self {
            poses: vec![pose],
            rotations: vec![AngularVelocities {
                input: 0.0,
                coupler: 0.0,
                output: 0.0,
            }],
        }
    }

    /// Appends the next pose, accumulating rotations from the previous one.
    pub fn push(&mut self, fb: &FourBar, pose: Pose) {
        let (prev_pose, prev_rot) = match (self.poses.last(), self.rotations.last()) {
            (Some(p), Some(r)) => (*p, *r),
            _ => {
                *self = Self::starting_at(pose);
                return;
            }
        };
        let step = fb.rotations_between(&prev_pose, &pose);
        self.rotations.push(AngularVelocities {
            input: prev_rot.input + step.input,
            coupler: prev_rot.coupler + step.coupler,
            output: prev_rot.output + step.output,
        });
        self.poses.push(pose);
    }

    /// Cumulative rotation of `link` at pose `step` (radians).
    pub fn rotation(&self, step: usize, link: Link) -> f64 {
        self.rotations[step].of(link)
    }

    /// Rotation of `link` over the whole motion (radians).
    pub fn total_rotation(&self, link: Link) -> f64 {
        self.rotations.last().map_or(0.0, |r| r.of(link))
    }

    /// Finite kinematic transmission over the whole motion: rotation of `link` divided by
    /// rotation of the `driver` link (NaN-free: `None` when the driver did not turn).
    pub fn finite_kt(&self, link: Link, driver: Link) -> Option<f64> {
        let d = self.total_rotation(driver);
        (d.abs() > 1e-300).then(|| self.total_rotation(link) / d)
    }
}

impl FourBar {
    /// Turns the input by `total_rotation` (radians, counterclockwise positive) from the
    /// starting configuration in `steps` equal steps; `steps + 1` poses.
    ///
    /// Errors with [`LinkageError::CannotClose`] at the first input angle past a limit
    /// position, or [`LinkageError::InvalidRequest`] for zero steps or a non-finite rotation.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths};
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
    /// let m = fb.sweep(30f64.to_radians(), 30).unwrap();
    /// assert_eq!(m.poses.len(), 31);
    /// let kt = m.finite_kt(Link::Output, Link::Input).unwrap();
    /// assert!(kt.abs() < 1.0);
    /// ```
    pub fn sweep(&self, total_rotation: f64, steps: usize) -> Result<Motion, LinkageError> {
        let mut motion = Motion {
            poses: Vec::with_capacity(steps + 1),
            rotations: Vec::with_capacity(steps + 1),
        };
        self.sweep_each(total_rotation, steps, |pose, rotations| {
            motion.poses.push(*pose);
            motion.rotations.push(rotations);
        })?;
        Ok(motion)
    }

    /// The cumulative rotations at the end of the same sweep as [`FourBar::sweep`], without
    /// storing poses: the finite-KT kernel of large surveys.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
    /// let total = fb.sweep_total_rotations(0.5, 30).unwrap();
    /// let kt = total.output / total.input;
    /// assert!(kt > 0.0 && kt < 1.0);
    /// ```
    pub fn sweep_total_rotations(
        &self,
        total_rotation: f64,
        steps: usize,
    ) -> Result<AngularVelocities, LinkageError> {
        self.sweep_kernel(total_rotation, steps, true)
            .map(|(total, _)| total)
    }

    /// The start and end of the same sweep as [`FourBar::sweep`], without the poses
    /// between: a two-pose [`Motion`] whose last rotations are the sweep's totals (the same
    /// numbers as [`FourBar::sweep`]'s last ones). For summaries that read only the ends of
    /// a motion.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths};
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
    /// let (full, ends) = (fb.sweep(0.5, 30).unwrap(), fb.sweep_ends(0.5, 30).unwrap());
    /// assert_eq!(ends.poses.len(), 2);
    /// assert_eq!(ends.poses[1], full.poses[30]);
    /// assert_eq!(ends.rotations[1], full.rotations[30]);
    /// assert_eq!(ends.total_rotation(Link::Output), fb.sweep_total_rotations(0.5, 30).unwrap().output);
    /// ```
    pub fn sweep_ends(&self, total_rotation: f64, steps: usize) -> Result<Motion, LinkageError> {
        let (total, end) = self.sweep_end(total_rotation, steps, true)?;
        let still = AngularVelocities {
            input: 0.0,
            coupler: 0.0,
            output: 0.0,
        };
        Ok(Motion {
            poses: vec![self.start_pose(), end],
            rotations: vec![still, total],
        })
    }

    /// The totals and the last pose of [`FourBar::sweep_ends`], without a [`Motion`] (no
    /// allocation: for loops over many sweeps, Monte Carlo replicates). With `coupler: false`
    /// the caller does not read the coupler's rotation: the closed form then skips its
    /// unwrapping, two `atan2`, and the coupler's total may be NaN; every other number is
    /// `sweep_ends`'s, bit for bit.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
    /// let ends = fb.sweep_ends(0.5, 30).unwrap();
    /// let (total, end) = fb.sweep_end(0.5, 30, false).unwrap();
    /// assert_eq!(end, ends.poses[1]);
    /// assert_eq!(total.output.to_bits(), ends.rotations[1].output.to_bits());
    /// ```
    #[inline]
    pub fn sweep_end(
        &self,
        total_rotation: f64,
        steps: usize,
        coupler: bool,
    ) -> Result<(AngularVelocities, Pose), LinkageError> {
        self.sweep_kernel(total_rotation, steps, coupler)
    }

    /// The kernel of [`FourBar::sweep_total_rotations`] and [`FourBar::sweep_ends`]: the
    /// total rotations and the last pose. In closed form where the loop provably closes all
    /// the way ([`closed_form`]); otherwise the coupler and output are followed by their
    /// directions scaled by d² (no division per step), unwrapped by counting half-turns.
    #[inline]
    fn sweep_kernel(
        &self,
        total_rotation: f64,
        steps: usize,
        coupler: bool,
    ) -> Result<(AngularVelocities, Pose), LinkageError> {
        if let Some(ends) = closed_form::sweep_ends(self, total_rotation, steps, coupler) {
            return Ok(ends);
        }
        let mut sweep = Sweep::new(self, total_rotation, steps)?;
        let (c0, o0) = sweep.start_directions();
        let (mut coupler, mut output) = (Unwrapping::new(c0), Unwrapping::new(o0));
        while let Some(closure) = sweep.advance(self)? {
            coupler.advance(closure.coupler_scaled());
            output.advance(closure.output_scaled());
        }
        let totals = AngularVelocities {
            input: sweep.turned,
            coupler: coupler.total(),
            output: output.total(),
        };
        Ok((totals, sweep.pose()))
    }

    /// Calls `visit` with every pose of the sweep (the start included) and the cumulative
    /// rotations reaching it. The input rotation is exact as requested; the coupler and
    /// output rotations are the step turns added up, and the last ones are counted from the
    /// ends as [`FourBar::sweep_total_rotations`] counts them, so that every sweep function
    /// ends on the same numbers.
    pub fn sweep_each(
        &self,
        total_rotation: f64,
        steps: usize,
        mut visit: impl FnMut(&Pose, AngularVelocities),
    ) -> Result<(), LinkageError> {
        let mut sweep = Sweep::new(self, total_rotation, steps)?;
        let start = sweep.start_directions();
        let mut previous = start;
        let mut added = AngularVelocities {
            input: 0.0,
            coupler: 0.0,
            output: 0.0,
        };
        visit(&self.start_pose(), added);
        while let Some(closure) = sweep.advance(self)? {
            let now = (closure.coupler_scaled(), closure.output_scaled());
            // A polynomial per small step, no atan2.
            added = AngularVelocities {
                input: sweep.turned,
                coupler: added.coupler + turn_angle(previous.0, now.0),
                output: added.output + turn_angle(previous.1, now.1),
            };
            previous = now;
            let rotations = if sweep.is_done() {
                AngularVelocities {
                    input: sweep.turned,
                    coupler: Unwrapping::total_near(start.0, now.0, added.coupler),
                    output: Unwrapping::total_near(start.1, now.1, added.output),
                }
            } else {
                added
            };
            visit(&sweep.pose(), rotations);
        }
        Ok(())
    }
}

/// The input steps of a sweep and the last loop closure.
struct Sweep {
    inputs: InputSteps,
    /// The input rotation from the start.
    turned: f64,
    /// The last closure, with its input angle.
    last: Option<(Closure, f64)>,
    start: Pose,
}

impl Sweep {
    fn new(fb: &FourBar, total_rotation: f64, steps: usize) -> Result<Self, LinkageError> {
        Ok(Self {
            inputs: InputSteps::new(fb, total_rotation, steps)?,
            turned: 0.0,
            last: None,
            start: fb.start_pose(),
        })
    }

    /// The coupler's and output's directions at the start (B − A, B − output pivot).
    fn start_directions(&self) -> (Vector, Vector) {
        let [_, a0, b0, q] = self.start.joints;
        (b0 - a0, b0 - q)
    }

    /// Takes the next step: its closure, `None` when the sweep is over.
    // Always inlined: called in the hot loops, whose state then stays in registers.
    #[inline(always)]
    fn advance(&mut self, fb: &FourBar) -> Result<Option<&Closure>, LinkageError> {
        let Some((input, angle, direction)) = self.inputs.next() else {
            return Ok(None);
        };
        let closure =
            Closure::solve(fb.pivots(), &fb.lengths(), fb.mode(), direction).ok_or_else(|| {
                LinkageError::CannotClose {
                    input_angle_deg: angle.to_degrees(),
                }
            })?;
        self.turned = input;
        Ok(Some(&self.last.insert((closure, angle)).0))
    }

    /// Whether the last step has been taken.
    #[inline]
    fn is_done(&self) -> bool {
        self.inputs.step == self.inputs.steps
    }

    /// The current pose.
    #[inline]
    fn pose(&self) -> Pose {
        match &self.last {
            Some((closure, angle)) => pose_at(&self.start, closure, *angle),
            None => self.start,
        }
    }
}

/// The pose `closure` closes at input `angle`, on `start`'s pivots: its joints exactly as
/// [`close_loop`](crate::fourbar::close_loop) builds them.
#[inline]
fn pose_at(start: &Pose, closure: &Closure, angle: f64) -> Pose {
    Pose {
        input_angle: angle,
        joints: [
            start.joints[0],
            closure.input_coupler,
            closure.coupler_output(),
            start.joints[3],
        ],
    }
}

/// The input's unit direction at `angle`, computed exactly (no stepping drift): the stepped
/// and the closed-form sweeps end on the same bits only because both take it from here.
#[inline]
fn exact_direction(angle: f64) -> Vector {
    let (s, c) = angle.sin_cos();
    Vector::new(c, s)
}

/// The input steps of a sweep: the input turned by `total_rotation / steps` at a time.
///
/// The direction turns by a complex multiplication per step, with an exact `sin_cos` every
/// 32 steps to bound the rounding drift and on the last step.
struct InputSteps {
    start_angle: f64,
    total_rotation: f64,
    inv_steps: f64,
    steps: usize,
    step: usize,
    step_sin: f64,
    step_cos: f64,
    direction: Vector,
}

impl InputSteps {
    /// Checks the request: at least one step, a finite rotation.
    fn new(fb: &FourBar, total_rotation: f64, steps: usize) -> Result<Self, LinkageError> {
        if steps == 0 || !total_rotation.is_finite() {
            return Err(LinkageError::InvalidRequest(format!(
                "a sweep needs at least one step and a finite rotation (steps {steps}, rotation {total_rotation})"
            )));
        }
        let inv_steps = 1.0 / steps as f64;
        let (step_sin, step_cos) = (total_rotation * inv_steps).sin_cos();
        Ok(Self {
            start_angle: fb.start_pose().input_angle,
            total_rotation,
            inv_steps,
            steps,
            step: 0,
            step_sin,
            step_cos,
            direction: Vector::zeros(),
        })
    }
}

impl Iterator for InputSteps {
    /// The step's input rotation from the start, absolute input angle and unit direction.
    type Item = (f64, f64, Vector);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        if self.step == self.steps {
            return None;
        }
        self.step += 1;
        let input = self.total_rotation * (self.step as f64 * self.inv_steps);
        let angle = self.start_angle + input;
        let d = self.direction;
        // Exact on the last step too, so that every sweep ends on the pose of its end angle.
        self.direction = if self.step % 32 == 1 || self.step == self.steps {
            exact_direction(angle)
        } else {
            Vector::new(
                self.step_cos * d.x - self.step_sin * d.y,
                self.step_sin * d.x + self.step_cos * d.y,
            )
        };
        Some((input, angle, self.direction))
    }
}

/// The cumulative rotation of a vector followed through small steps, without an angle per
/// step: the angle from the start direction at the end, plus a full turn for every crossing
/// of the ray opposite the start. Equal to the sum of the step angles while every step
/// turns less than half a turn (what step-by-step unwrapping assumes too).
struct Unwrapping {
    start: Vector,
    previous: Vector,
    /// cross(start, previous) ≥ 0: previous lies in the closed upper half-plane of start.
    upper: bool,
    turns: i32,
}

impl Unwrapping {
    fn new(start: Vector) -> Self {
        Self {
            start,
            previous: start,
            upper: true,
            turns: 0,
        }
    }

    /// Follows the vector to `next` (any positive scale of the direction).
    #[inline]
    fn advance(&mut self, next: Vector) {
        let upper = cross(self.start, next) >= 0.0;
        if upper != self.upper {
            // Changing half-plane counterclockwise from upper to lower (or clockwise back)
            // passes the opposite ray; otherwise the start ray.
            let ccw = cross(self.previous, next) > 0.0;
            if self.upper && ccw {
                self.turns += 1;
            } else if !self.upper && !ccw {
                self.turns -= 1;
            }
            self.upper = upper;
        }
        self.previous = next;
    }

    /// The cumulative rotation (radians, counterclockwise).
    fn total(&self) -> f64 {
        Self::within_a_turn(self.start, self.previous)
            + f64::from(self.turns) * std::f64::consts::TAU
    }

    /// The rotation from `start` to `end` with the number of full turns that brings it
    /// nearest `approx` (a sum of step turns, or the closed form's exact rotation): the
    /// same number as [`Unwrapping::total`] when both count the same turns.
    fn total_near(start: Vector, end: Vector, approx: f64) -> f64 {
        use std::f64::consts::TAU;
        let within = Self::within_a_turn(start, end);
        within + ((approx - within) / TAU).round() * TAU
    }

    /// The angle from `start` to `end`, in (−π, π].
    #[inline]
    fn within_a_turn(start: Vector, end: Vector) -> f64 {
        cross(start, end).atan2(start.dot(&end))
    }
}
