//! The lean rotation sweep behind every rotation-driven simulation: linkage-core's
//! closed-form assembly at each step, with the link rotations accumulated from the small
//! turn of each moving link per step (linkage-core's `FourBar::sweep` takes two `atan2` per
//! link and step, and the generic four-bar runs 100,000-specimen surveys).

use linkage_core::error::LinkageError;
use linkage_core::fourbar::{AngularVelocities, FourBar, Pose, close_loop};
use linkage_core::geometry::{Vector, cross};
use linkage_core::motion::Motion;

#[inline]
fn coupler_and_output(pose: &Pose) -> (Vector, Vector) {
    let [_, a, b, p1] = pose.joints;
    (b - a, b - p1)
}

/// Signed angle from `from` to `to` (radians, in (-π, π]).
///
/// A sweep step turns a link by a degree or so, where the Taylor series of atan is exact to
/// rounding after a few terms and much cheaper than `atan2`.
#[inline]
fn turn(from: Vector, to: Vector) -> f64 {
    let (y, x) = (cross(from, to), from.dot(&to));
    if x > 0.0 && y.abs() <= 0.05 * x {
        // |z| ≤ 0.05: the first omitted term, z¹⁵/15, is below 1e-16·|z|.
        let z = y / x;
        let z2 = z * z;
        let poly = 1.0
            + z2 * (-1.0 / 3.0
                + z2 * (1.0 / 5.0
                    + z2 * (-1.0 / 7.0
                        + z2 * (1.0 / 9.0 + z2 * (-1.0 / 11.0 + z2 * (1.0 / 13.0))))));
        z * poly
    } else {
        y.atan2(x)
    }
}

/// Turns the input by `rotation` (radians, counterclockwise) from the starting configuration
/// in `steps` equal steps; the same motion as `FourBar::sweep` (to rounding), with the input
/// rotation exact (as requested) and the coupler and output rotations unwrapped step by step.
///
/// ```
/// use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths};
/// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
/// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
/// let lean = oral_hyoid::sweep::sweep(&fb, 0.5, 30).unwrap();
/// let core = fb.sweep(0.5, 30).unwrap();
/// let d = lean.total_rotation(Link::Output) - core.total_rotation(Link::Output);
/// assert!(d.abs() < 1e-12);
/// ```
pub fn sweep(fb: &FourBar, rotation: f64, steps: usize) -> Result<Motion, LinkageError> {
    let mut motion = Motion {
        poses: Vec::with_capacity(steps + 1),
        rotations: Vec::with_capacity(steps + 1),
    };
    each_step(fb, rotation, steps, |pose, rotations| {
        motion.poses.push(*pose);
        motion.rotations.push(rotations);
    })?;
    Ok(motion)
}

/// The rotations of the input, coupler and output over the same sweep as [`sweep`], without
/// storing the poses: the finite-KT kernel of large surveys.
///
/// ```
/// use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
/// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
/// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
/// let total = oral_hyoid::sweep::total_rotations(&fb, 0.5, 30).unwrap();
/// let kt = total.output / total.input;
/// assert!(kt > 0.0 && kt < 1.0);
/// ```
pub fn total_rotations(
    fb: &FourBar,
    rotation: f64,
    steps: usize,
) -> Result<AngularVelocities, LinkageError> {
    let mut last = AngularVelocities {
        input: 0.0,
        coupler: 0.0,
        output: 0.0,
    };
    each_step(fb, rotation, steps, |_, rotations| last = rotations)?;
    Ok(last)
}

/// Calls `visit` with every pose of the sweep (the start included) and the cumulative
/// rotations reaching it.
#[inline]
fn each_step(
    fb: &FourBar,
    rotation: f64,
    steps: usize,
    mut visit: impl FnMut(&Pose, AngularVelocities),
) -> Result<(), LinkageError> {
    if steps == 0 || !rotation.is_finite() {
        return Err(LinkageError::InvalidRequest(format!(
            "a sweep needs at least one step and a finite rotation (steps {steps}, rotation {rotation})"
        )));
    }
    let start = fb.start_pose();
    visit(
        &start,
        AngularVelocities {
            input: 0.0,
            coupler: 0.0,
            output: 0.0,
        },
    );
    let (mut coupler, mut output) = coupler_and_output(&start);
    let (mut coupler_rot, mut output_rot) = (0.0, 0.0);
    let theta0 = start.input_angle;
    let inv = 1.0 / steps as f64;
    let pivots = (start.joints[0], start.joints[3]);
    let lengths = fb.lengths();
    let mode = fb.mode();
    // The input direction turns by a fixed step: a complex multiplication per step, with an
    // exact `sin_cos` every 32 steps to bound the rounding drift.
    let (step_sin, step_cos) = (rotation * inv).sin_cos();
    let mut direction = Vector::zeros();
    for i in 1..=steps {
        let input = rotation * (i as f64 * inv);
        let angle = theta0 + input;
        direction = if i % 32 == 1 {
            let (s, c) = angle.sin_cos();
            Vector::new(c, s)
        } else {
            Vector::new(
                step_cos * direction.x - step_sin * direction.y,
                step_sin * direction.x + step_cos * direction.y,
            )
        };
        let pose = close_loop(pivots, &lengths, mode, direction, angle).ok_or(
            LinkageError::CannotClose {
                input_angle_deg: angle.to_degrees(),
            },
        )?;
        let (c, o) = coupler_and_output(&pose);
        coupler_rot += turn(coupler, c);
        output_rot += turn(output, o);
        (coupler, output) = (c, o);
        visit(
            &pose,
            AngularVelocities {
                input,
                coupler: coupler_rot,
                output: output_rot,
            },
        );
    }
    Ok(())
}

/// The transmission angle (radians, in [0, π]) of a pose reached by `rotations` from
/// `start`, from the link rotations instead of another `atan2`.
#[inline]
pub fn transmission_angle(start_difference: f64, rotations: &AngularVelocities) -> f64 {
    linkage_core::geometry::wrap_angle(start_difference + rotations.coupler - rotations.output)
        .abs()
}

/// The coupler direction minus the output direction at `pose` (radians): the start value
/// for [`transmission_angle`].
pub fn coupler_output_difference(pose: &Pose) -> f64 {
    let (c, o) = coupler_and_output(pose);
    turn(o, c)
}

/// Angular velocities of the coupler and output per unit input angular velocity, as
/// linkage-core's `FourBar::angular_velocities` computes them (the same loop-equation
/// solution), with the toggle test on squared lengths (no square roots in the per-step
/// loop). `None` at a toggle.
#[inline]
pub fn rates(pose: &Pose) -> Option<AngularVelocities> {
    let [p0, a, b, p1] = pose.joints;
    let (r_in, r_cp, r_out) = (a - p0, b - a, b - p1);
    let det = cross(r_cp, r_out);
    if det * det <= 1e-24 * r_cp.norm_squared() * r_out.norm_squared() {
        return None;
    }
    let inv = 1.0 / det;
    Some(AngularVelocities {
        input: 1.0,
        coupler: -cross(r_in, r_out) * inv,
        output: -cross(r_in, r_cp) * inv,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::fourbar::{AssemblyMode, LinkLengths};

    #[test]
    fn small_turns_match_atan2_to_rounding() {
        for k in -1000..=1000 {
            let a = k as f64 * 0.06 / 1000.0;
            let from = Vector::new(0.3, -1.2);
            let (s, c) = a.sin_cos();
            let to = 2.5 * Vector::new(c * from.x - s * from.y, s * from.x + c * from.y);
            let want = cross(from, to).atan2(from.dot(&to));
            assert!(
                (turn(from, to) - want).abs() <= 4e-16 * want.abs().max(1e-300),
                "{a}"
            );
        }
    }

    #[test]
    fn matches_the_engine_sweep_and_transmission_angle() {
        let l = LinkLengths {
            ground: 4.0,
            input: 1.0,
            coupler: 3.5,
            output: 3.0,
        };
        let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
        // A full crank turn: the rotations must unwrap.
        let lean = sweep(&fb, 6.0, 120).unwrap();
        let core = fb.sweep(6.0, 120).unwrap();
        let d0 = coupler_output_difference(&lean.poses[0]);
        for (i, (a, b)) in lean.rotations.iter().zip(&core.rotations).enumerate() {
            assert!((a.coupler - b.coupler).abs() < 1e-9, "step {i}");
            assert!((a.output - b.output).abs() < 1e-9, "step {i}");
            let mu = transmission_angle(d0, a);
            let w = rates(&lean.poses[i]).unwrap();
            let v = fb.angular_velocities(&lean.poses[i]).unwrap();
            assert!((w.coupler - v.coupler).abs() < 1e-12 && (w.output - v.output).abs() < 1e-12);
            assert!(
                (mu - lean.poses[i].transmission_angle()).abs() < 1e-9,
                "step {i}"
            );
        }
    }
}
