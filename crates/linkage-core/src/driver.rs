//! The length driver: a muscle (or any two-point distance) between a ground point and a
//! point on a moving link, solved by bracketed root finding on the one degree of freedom.

use std::f64::consts::TAU;

use crate::error::LinkageError;
use crate::fourbar::{FourBar, PointId, Pose};
use crate::geometry::Point;
use crate::motion::Motion;

/// A distance between a grounded point (a muscle origin on the skull) and a point carried
/// by a moving link (its insertion).
///
/// ```
/// use linkage_core::driver::LengthDriver;
/// use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths};
/// use linkage_core::geometry::Point;
/// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
/// let mut fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
/// let start = fb.start_pose();
/// let tip = fb.attach("tip", Link::Output, start.joints[2]);
/// let muscle = LengthDriver { origin: Point::new(6.0, 3.0), insertion: tip };
/// let rest = muscle.length(&fb, &start);
/// let pose = fb.solve_length(&muscle, 0.99 * rest, &start).unwrap();
/// assert!((muscle.length(&fb, &pose) - 0.99 * rest).abs() < 1e-10);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthDriver {
    /// Grounded end.
    pub origin: Point,
    /// End on a moving link.
    pub insertion: PointId,
}

impl LengthDriver {
    /// Current length.
    #[inline]
    pub fn length(&self, fb: &FourBar, pose: &Pose) -> f64 {
        (fb.position(pose, self.insertion) - self.origin).norm()
    }

    /// Length and its derivative with respect to the input angle (from the analytic
    /// velocity); the derivative is `None` at a toggle.
    #[inline]
    pub fn length_and_rate(&self, fb: &FourBar, pose: &Pose) -> (f64, Option<f64>) {
        let d = fb.position(pose, self.insertion) - self.origin;
        let len = d.norm();
        let rate = fb
            .angular_velocities(pose)
            .ok()
            .map(|w| d.dot(&fb.velocity(pose, &w, self.insertion)) / len);
        (len, rate)
    }
}

/// How a length target is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LengthChange {
    /// Shorten by this fraction of the resting length (0.1 = 10% shortening; negative
    /// lengthens).
    Fraction(f64),
    /// Shorten by this length (in the specimen's units; negative lengthens).
    Length(f64),
}

impl FourBar {
    /// The pose, reached by continuity from `near`, at which `driver` has length `target`.
    ///
    /// The root is bracketed on the input angle, starting from a Newton estimate and
    /// widening within the input's limit positions, then refined by safeguarded Newton
    /// steps. Errors with [`LinkageError::LengthUnreachable`] when no length-`target`
    /// configuration lies between `near` and the limit positions.
    pub fn solve_length(
        &self,
        driver: &LengthDriver,
        target: f64,
        near: &Pose,
    ) -> Result<Pose, LinkageError> {
        if !(target.is_finite() && target > 0.0) {
            return Err(LinkageError::InvalidRequest(format!(
                "a muscle length must be positive, found {target}"
            )));
        }
        let tol = 1e-13 * target.max(1.0);
        let theta0 = near.input_angle;
        let (lo_lim, hi_lim) = self.input_limits();
        let margin = 1e-12;
        let lo = lo_lim.map_or(theta0 - TAU, |l| l + margin);
        let hi = hi_lim.map_or(theta0 + TAU, |h| h - margin);

        let eval = |theta: f64| -> Option<(Pose, f64, Option<f64>)> {
            let pose = self.assemble(theta).ok()?;
            let (len, rate) = driver.length_and_rate(self, &pose);
            Some((pose, len - target, rate))
        };
        let (pose0, g0, rate0) = eval(theta0).ok_or(LinkageError::CannotClose {
            input_angle_deg: theta0.to_degrees(),
        })?;
        if g0.abs() <= tol {
            return Ok(pose0);
        }
        let (mut min_len, mut max_len) = (g0 + target, g0 + target);

        // Bracket: first guess from Newton, then doubling steps, forward then backward.
        let newton = rate0
            .map(|r| -g0 / r)
            .filter(|d| d.is_finite() && *d != 0.0);
        let first_dir = newton.map_or(1.0, f64::signum);
        let first_step = newton.map_or(1e-3, |d| (1.2 * d.abs()).clamp(1e-9, 0.5));
        let mut bracket = None;
        'search: for dir in [first_dir, -first_dir] {
            let limit = if dir > 0.0 { hi } else { lo };
            let mut a = (theta0, g0);
            let mut step = first_step;
            loop {
                let mut t = a.0 + dir * step;
                let at_limit = (dir > 0.0 && t >= limit) || (dir < 0.0 && t <= limit);
                if at_limit {
                    t = limit;
                }
                match eval(t) {
                    Some((_, g, _)) => {
                        min_len = min_len.min(g + target);
                        max_len = max_len.max(g + target);
                        if g == 0.0 || g.signum() != a.1.signum() {
                            bracket = Some((a, (t, g)));
                            break 'search;
                        }
                        a = (t, g);
                    }
                    None => break,
                }
                if at_limit {
                    break;
                }
                step *= 2.0;
            }
        }
        let ((mut ta, mut ga), (mut tb, _)) = bracket.ok_or(LinkageError::LengthUnreachable {
            target,
            reachable_min: min_len,
            reachable_max: max_len,
        })?;

        // Refine: Newton (from the first estimate when it lies in the bracket) while it
        // stays inside the bracket, bisection otherwise.
        let inside = |x: f64, ta: f64, tb: f64| x > ta.min(tb) && x < ta.max(tb);
        let mut t = match newton {
            Some(d) if inside(theta0 + d, ta, tb) => theta0 + d,
            _ => 0.5 * (ta + tb),
        };
        for _ in 0..200 {
            let (pose, g, rate) = eval(t).ok_or(LinkageError::CannotClose {
                input_angle_deg: t.to_degrees(),
            })?;
            if g.abs() <= tol || (tb - ta).abs() <= 1e-15 * t.abs().max(1.0) {
                return Ok(pose);
            }
            if g.signum() == ga.signum() {
                ta = t;
                ga = g;
            } else {
                tb = t;
            }
            let next = rate.map(|r| t - g / r);
            t = match next {
                Some(x) if x.is_finite() && inside(x, ta, tb) => x,
                _ => 0.5 * (ta + tb),
            };
        }
        eval(t).map(|(p, _, _)| p).ok_or(LinkageError::CannotClose {
            input_angle_deg: t.to_degrees(),
        })
    }

    /// Drives the linkage through the given driver lengths, one pose per target, each
    /// reached by continuity from the previous one; the motion starts at the starting
    /// configuration.
    ///
    /// Errors at the first unreachable target; the error's index is the 1-based step.
    pub fn drive_lengths(
        &self,
        driver: &LengthDriver,
        targets: impl IntoIterator<Item = f64>,
    ) -> Result<Motion, (usize, LinkageError)> {
        let mut motion = Motion::starting_at(self.start_pose());
        let mut current = self.start_pose();
        for (i, target) in targets.into_iter().enumerate() {
            current = self
                .solve_length(driver, target, &current)
                .map_err(|e| (i + 1, e))?;
            motion.push(self, current);
        }
        Ok(motion)
    }
}

impl LengthChange {
    /// The target length for a driver of resting length `rest`.
    pub fn target(self, rest: f64) -> f64 {
        match self {
            LengthChange::Fraction(f) => rest * (1.0 - f),
            LengthChange::Length(l) => rest - l,
        }
    }
}
