//! The ends of a sweep without its steps, where the loop provably closes all the way.
//!
//! A sweep steps only to stay on its assembly branch, to stop at the first limit position
//! and to count the coupler's and output's whole turns. When the squared diagonal
//! d²(θ) = f² + a² − 2af cos(θ − φ) (input a, pivot distance f, diagonal direction φ) stays
//! strictly inside the closable band ((b − o)², (b + o)²) over the whole input range, none
//! of that needs the steps: the end pose is the closure at the end angle, and the turns
//! follow from the diagonal's direction, which sweeps less than a half turn when a < f and
//! turns with the input when a > f, plus the coupler's and output's angles to the diagonal,
//! which stay on one side of it. Anything closer to a limit than [`MARGIN`] is left to the
//! steps, so both paths agree on every sweep that either would finish.

use std::f64::consts::{PI, TAU};

use crate::fourbar::{AngularVelocities, Closure, FourBar, Pose};
use crate::geometry::Vector;

/// Relative distance from a limit (or from a = f, where the diagonal's turning changes
/// kind) under which the sweep is stepped instead.
const MARGIN: f64 = 1e-9;

/// The totals and end pose of a sweep of `total_rotation` in `steps` steps, without
/// stepping: `None` when the sweep comes within [`MARGIN`] of a limit position, turns a full
/// turn or more, or has a degenerate input or fixed link (the caller steps it then).
///
/// The numbers are those of the stepped sweep, bit for bit: the same end angle, closed in
/// the same way, and the same start-to-end angles plus whole turns.
pub(super) fn sweep_ends(
    fb: &FourBar,
    total_rotation: f64,
    steps: usize,
) -> Option<(AngularVelocities, Pose)> {
    if steps == 0 || !total_rotation.is_finite() || total_rotation.abs() >= TAU * (1.0 - MARGIN) {
        return None;
    }
    let lengths = fb.lengths();
    let pivots = fb.pivots();
    let fixed = pivots.1 - pivots.0;
    let (a, f) = (lengths.input, fixed.norm());
    let (b, o) = (lengths.coupler, lengths.output);
    if !(a > 0.0 && f > 0.0) {
        return None;
    }
    // The diagonal's direction winds with the input when the output pivot lies inside the
    // input's circle; otherwise it stays within ±asin(a/f) of the fixed link's.
    let winds = if a < f * (1.0 - MARGIN) {
        false
    } else if a > f * (1.0 + MARGIN) {
        true
    } else {
        return None;
    };
    let start = fb.start_pose();
    let theta0 = start.input_angle;
    // The stepped sweep's last input rotation and angle, to the bit.
    let input = total_rotation * (steps as f64 * (1.0 / steps as f64));
    let theta1 = theta0 + input;
    let close = |theta: f64| {
        let (s, c) = theta.sin_cos();
        Closure::solve(pivots, &lengths, fb.mode(), Vector::new(c, s))
    };
    let (first, last) = (close(theta0)?, close(theta1)?);

    // d² over the input range: its ends, and its extremes (θ = φ nearest, φ + π farthest)
    // where the range holds them.
    let (lo, hi) = if theta1 >= theta0 {
        (theta0, theta1)
    } else {
        (theta1, theta0)
    };
    let holds = |t: f64| (t - lo).rem_euclid(TAU) <= (hi - lo) + MARGIN;
    let phi = fixed.y.atan2(fixed.x);
    let mut d2_min = first.d2().min(last.d2());
    let mut d2_max = first.d2().max(last.d2());
    if holds(phi) {
        d2_min = (f - a) * (f - a);
    }
    if holds(phi + PI) {
        d2_max = (f + a) * (f + a);
    }
    let far = (b + o) * (b + o);
    if !(d2_min > (b - o) * (b - o) + MARGIN * far && d2_max < far * (1.0 - MARGIN)) {
        return None;
    }

    // The diagonal's rotation: the short way when it does not wind, else the way the input
    // turns (the direction to a point on a circle, seen from inside it, turns with it).
    let mut diagonal = Unwrapped::within_a_turn(first.diagonal(), last.diagonal());
    if winds {
        if input > 0.0 && diagonal <= 0.0 {
            diagonal += TAU;
        } else if input < 0.0 && diagonal > 0.0 {
            diagonal -= TAU;
        }
    }
    let [_, a0, b0, q] = start.joints;
    let (coupler_angle, output_angle) = (last.coupler_angle(), last.output_angle());
    let coupler = Unwrapped::with_turns_of(
        b0 - a0,
        last.coupler_scaled(),
        diagonal + coupler_angle - first.coupler_angle(),
    );
    let output = Unwrapped::with_turns_of(
        b0 - q,
        last.output_scaled(),
        diagonal + output_angle - first.output_angle(),
    );
    let end = Pose {
        input_angle: theta1,
        joints: [
            start.joints[0],
            last.input_coupler,
            last.coupler_output(),
            start.joints[3],
        ],
    };
    Some((
        AngularVelocities {
            input,
            coupler,
            output,
        },
        end,
    ))
}

/// Angles from a start direction to an end one, as the stepped sweep writes them.
struct Unwrapped;

impl Unwrapped {
    /// The angle from `start` to `end`, in (−π, π].
    fn within_a_turn(start: Vector, end: Vector) -> f64 {
        super::Unwrapping::within_a_turn(start, end)
    }

    /// The angle from `start` to `end` plus the whole turns that bring it nearest `lift`
    /// (the true rotation): `within + k·2π`, the form of the stepped totals.
    fn with_turns_of(start: Vector, end: Vector, lift: f64) -> f64 {
        let within = Self::within_a_turn(start, end);
        within + ((lift - within) / TAU).round() * TAU
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fourbar::{AssemblyMode, LinkLengths};

    fn crank_rocker() -> FourBar {
        let l = LinkLengths {
            ground: 4.0,
            input: 1.0,
            coupler: 3.5,
            output: 3.0,
        };
        FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap()
    }

    #[test]
    fn a_sweep_far_from_its_limits_skips_the_steps() {
        let fb = crank_rocker();
        for rotation in [0.5, -0.5, 3.0, -6.0] {
            let (total, end) = sweep_ends(&fb, rotation, 30).expect("closes all the way");
            let stepped = fb.sweep(rotation, 30).unwrap();
            assert_eq!(Some(total), stepped.rotations.last().copied());
            assert_eq!(end, stepped.poses[30]);
        }
    }

    #[test]
    fn the_diagonal_winds_when_the_input_is_longer_than_the_fixed_link() {
        // Output pivot inside the input's circle: a double crank whose every link turns.
        let l = LinkLengths {
            ground: 1.0,
            input: 3.0,
            coupler: 3.5,
            output: 4.0,
        };
        let fb = FourBar::from_lengths(l, 0.3, AssemblyMode::Left).unwrap();
        let rotation = 5.5;
        let (total, end) = sweep_ends(&fb, rotation, 400).expect("closes all the way");
        let stepped = fb.sweep(rotation, 400).unwrap();
        assert_eq!(Some(total), stepped.rotations.last().copied());
        assert_eq!(end, stepped.poses[400]);
        assert!(total.output.abs() > PI, "the output turns past half a turn");
    }

    #[test]
    fn a_sweep_near_or_past_a_limit_is_left_to_the_steps() {
        let l = LinkLengths {
            ground: 4.0,
            input: 3.0,
            coupler: 1.0,
            output: 3.5,
        };
        let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
        let (_, hi) = fb.input_limits();
        let to_limit = hi.unwrap() - fb.start_input_angle();
        assert!(sweep_ends(&fb, 0.5 * to_limit, 30).is_some());
        assert!(sweep_ends(&fb, to_limit, 30).is_none());
        assert!(sweep_ends(&fb, 1.5 * to_limit, 30).is_none());
        // A full turn or more, or no steps, is never shortcut.
        assert!(sweep_ends(&crank_rocker(), TAU, 30).is_none());
        assert!(sweep_ends(&crank_rocker(), 0.5, 0).is_none());
    }
}
