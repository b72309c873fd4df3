//! The lean rotation sweep behind every rotation-driven simulation: linkage-core's
//! closed-form assembly at each step, with the link rotations accumulated from one `atan2`
//! per moving link and step (linkage-core's `FourBar::sweep` takes two per link, and the
//! generic four-bar runs 100,000-specimen surveys).

use linkage_core::error::LinkageError;
use linkage_core::fourbar::{AngularVelocities, FourBar, Pose};
use linkage_core::geometry::{Vector, cross};
use linkage_core::motion::Motion;

#[inline]
fn coupler_and_output(pose: &Pose) -> (Vector, Vector) {
    let [_, a, b, p1] = pose.joints;
    (b - a, b - p1)
}

/// Signed angle from `from` to `to` (radians, in (-π, π]).
#[inline]
fn turn(from: Vector, to: Vector) -> f64 {
    cross(from, to).atan2(from.dot(&to))
}

/// Turns the input by `rotation` (radians, counterclockwise) from the starting configuration
/// in `steps` equal steps; the same motion as `FourBar::sweep`, with the input rotation
/// exact (as requested) and the coupler and output rotations unwrapped step by step.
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
    if steps == 0 || !rotation.is_finite() {
        return Err(LinkageError::InvalidRequest(format!(
            "a sweep needs at least one step and a finite rotation (steps {steps}, rotation {rotation})"
        )));
    }
    let start = fb.start_pose();
    let mut motion = Motion {
        poses: Vec::with_capacity(steps + 1),
        rotations: Vec::with_capacity(steps + 1),
    };
    motion.poses.push(start);
    motion.rotations.push(AngularVelocities {
        input: 0.0,
        coupler: 0.0,
        output: 0.0,
    });
    let (mut coupler, mut output) = coupler_and_output(&start);
    let (mut coupler_rot, mut output_rot) = (0.0, 0.0);
    let theta0 = start.input_angle;
    let inv = 1.0 / steps as f64;
    for i in 1..=steps {
        let input = rotation * (i as f64 * inv);
        let pose = fb.assemble(theta0 + input)?;
        let (c, o) = coupler_and_output(&pose);
        coupler_rot += turn(coupler, c);
        output_rot += turn(output, o);
        (coupler, output) = (c, o);
        motion.poses.push(pose);
        motion.rotations.push(AngularVelocities {
            input,
            coupler: coupler_rot,
            output: output_rot,
        });
    }
    Ok(motion)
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

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::fourbar::{AssemblyMode, LinkLengths};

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
            assert!(
                (mu - lean.poses[i].transmission_angle()).abs() < 1e-9,
                "step {i}"
            );
        }
    }
}
