//! Motions: sequences of poses reached by continuity, and finite kinematic transmission.

use crate::error::LinkageError;
use crate::fourbar::{AngularVelocities, FourBar, Link, Pose};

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
        if steps == 0 || !total_rotation.is_finite() {
            return Err(LinkageError::InvalidRequest(format!(
                "a sweep needs at least one step and a finite rotation (steps {steps}, rotation {total_rotation})"
            )));
        }
        let mut motion = Motion::starting_at(self.start_pose());
        motion.poses.reserve(steps);
        motion.rotations.reserve(steps);
        let theta0 = self.start_input_angle();
        for i in 1..=steps {
            let pose = self.assemble(theta0 + total_rotation * (i as f64 / steps as f64))?;
            motion.push(self, pose);
        }
        Ok(motion)
    }
}
