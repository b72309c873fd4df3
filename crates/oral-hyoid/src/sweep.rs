//! Helpers of the rotation-driven simulations: the transmission angle from link rotations
//! (no further `atan2` per step). The sweep itself is linkage-core's `FourBar::sweep`.

use linkage_core::fourbar::{AngularVelocities, Pose};
use linkage_core::geometry::turn_angle;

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
    let [_, a, b, p1] = pose.joints;
    turn_angle(b - p1, b - a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};

    #[test]
    fn transmission_angle_from_rotations_matches_the_geometry() {
        let l = LinkLengths {
            ground: 4.0,
            input: 1.0,
            coupler: 3.5,
            output: 3.0,
        };
        let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
        // A full crank turn: the rotations must unwrap.
        let motion = fb.sweep(6.0, 120).unwrap();
        let d0 = coupler_output_difference(&motion.poses[0]);
        for (i, rot) in motion.rotations.iter().enumerate() {
            let mu = transmission_angle(d0, rot);
            assert!(
                (mu - motion.poses[i].transmission_angle()).abs() < 1e-9,
                "step {i}"
            );
        }
    }
}
