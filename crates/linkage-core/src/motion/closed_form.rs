//! The ends of a sweep without its steps, where the loop provably closes all the way.
//!
//! A sweep steps only to stay on its assembly branch, to stop at the first limit position
//! and to count the coupler's and output's whole turns. When the squared diagonal
//! d²(θ) = f² + a² − 2af cos(θ − φ) (input a, pivot distance f, fixed link direction φ) stays
//! strictly inside the closable band ((b − o)², (b + o)²) over the whole input range, none
//! of that needs the steps: the end pose is the closure at the end angle, and the turns
//! follow from the diagonal's direction, which sweeps less than a half turn when a < f and
//! turns with the input when a > f, plus the coupler's and output's angles to the diagonal,
//! which stay on one side of it. Anything closer to a limit than [`MARGIN`] is left to the
//! steps, so both paths agree on every sweep that either would finish.

use std::f64::consts::{PI, TAU};

use super::{Unwrapping, exact_direction, pose_at};
use crate::fourbar::{AngularVelocities, Closure, FourBar, Pose};
use crate::geometry::{Vector, cross};

/// Relative distance from a limit (or from a = f, where the diagonal's turning changes
/// kind) under which the sweep is stepped instead.
const MARGIN: f64 = 1e-9;

/// The totals and end pose of a sweep of `total_rotation` in `steps` steps, without
/// stepping: `None` when the sweep comes within [`MARGIN`] of a limit position, turns a full
/// turn or more, or has a degenerate input or fixed link (the caller steps it then).
///
/// The numbers are those of the stepped sweep, bit for bit: the same end angle, closed in
/// the same way, and the same start-to-end angles plus whole turns.
/// `coupler: false` leaves the coupler's total out (NaN), for callers that do not read it.
pub(super) fn sweep_ends(
    fb: &FourBar,
    total_rotation: f64,
    steps: usize,
    coupler: bool,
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
    let (u0, u1) = (exact_direction(theta0), exact_direction(theta1));
    let close = |u: Vector| Closure::solve(pivots, &lengths, fb.mode(), u);
    let (first, last) = (close(u0)?, close(u1)?);

    // d² over the input range: its ends, and its extremes where the input lies along the
    // fixed link (nearest) or against it (farthest). A range under half a turn holds one
    // of them when cross(fixed, u) changes sign, the nearest when the ends lean toward the
    // fixed link on average; a longer range is taken to hold both.
    let (s0, s1) = (cross(fixed, u0), cross(fixed, u1));
    let (near, far_side) = if input.abs() >= PI {
        (true, true)
    } else if s0 * s1 > 0.0 {
        (false, false)
    } else {
        let toward = fixed.dot(&u0) + fixed.dot(&u1);
        (toward >= 0.0, toward <= 0.0)
    };
    let mut d2_min = first.d2().min(last.d2());
    let mut d2_max = first.d2().max(last.d2());
    if near {
        d2_min = (f - a) * (f - a);
    }
    if far_side {
        d2_max = (f + a) * (f + a);
    }
    let far = (b + o) * (b + o);
    if !(d2_min > (b - o) * (b - o) + MARGIN * far && d2_max < far * (1.0 - MARGIN)) {
        return None;
    }

    // The diagonal's rotation: the short way when it does not wind, else the way the input
    // turns (the direction to a point on a circle, seen from inside it, turns with it).
    let mut diagonal = Unwrapping::within_a_turn(first.diagonal(), last.diagonal());
    if winds {
        if input > 0.0 && diagonal <= 0.0 {
            diagonal += TAU;
        } else if input < 0.0 && diagonal > 0.0 {
            diagonal -= TAU;
        }
    }
    // The coupler's and output's angles to the diagonal keep their side of it, so each
    // changes by less than half a turn: one angle between the two ends' directions.
    let [_, a0, b0, q] = start.joints;
    let coupler = if coupler {
        Unwrapping::total_near(
            b0 - a0,
            last.coupler_scaled(),
            diagonal + Unwrapping::within_a_turn(first.coupler_local(), last.coupler_local()),
        )
    } else {
        f64::NAN
    };
    let output = Unwrapping::total_near(
        b0 - q,
        last.output_scaled(),
        diagonal + Unwrapping::within_a_turn(first.output_local(), last.output_local()),
    );
    let end = pose_at(&start, &last, theta1);
    Some((
        AngularVelocities {
            input,
            coupler,
            output,
        },
        end,
    ))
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

    fn close_at(fb: &FourBar, theta: f64) -> bool {
        Closure::solve(
            fb.pivots(),
            &fb.lengths(),
            fb.mode(),
            exact_direction(theta),
        )
        .is_some()
    }

    #[test]
    fn a_sweep_far_from_its_limits_skips_the_steps() {
        let fb = crank_rocker();
        for rotation in [0.5, -0.5, 3.0, -6.0] {
            let (total, end) = sweep_ends(&fb, rotation, 30, true).expect("closes all the way");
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
        let (total, end) = sweep_ends(&fb, rotation, 400, true).expect("closes all the way");
        let stepped = fb.sweep(rotation, 400).unwrap();
        assert_eq!(Some(total), stepped.rotations.last().copied());
        assert_eq!(end, stepped.poses[400]);
        assert!(total.output.abs() > PI, "the output turns past half a turn");
    }

    #[test]
    fn closed_form_ends_are_the_stepped_ends_across_many_linkages() {
        // A fixed pseudo-random sample (no proptest shrinking needed: any failure prints
        // its case), with steps fine enough for the stepped unwrapping to be unambiguous.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = |lo: f64, hi: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            lo + (hi - lo) * (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut shortcut, mut tried) = (0, 0);
        for _ in 0..2000 {
            let l = LinkLengths {
                ground: uniform(0.2, 5.0),
                input: uniform(0.2, 5.0),
                coupler: uniform(0.2, 5.0),
                output: uniform(0.2, 5.0),
            };
            let mode = if uniform(0.0, 1.0) < 0.5 {
                AssemblyMode::Left
            } else {
                AssemblyMode::Right
            };
            let Ok(fb) = FourBar::from_lengths(l, uniform(-PI, PI), mode) else {
                continue;
            };
            tried += 1;
            let rotation = uniform(-6.2, 6.2);
            let steps = 400;
            let Some((total, end)) = sweep_ends(&fb, rotation, steps, true) else {
                continue;
            };
            shortcut += 1;
            let stepped = fb.sweep(rotation, steps).unwrap_or_else(|e| {
                panic!("{l:?} {rotation}: closed form finished, the steps did not: {e}")
            });
            assert_eq!(
                Some(total),
                stepped.rotations.last().copied(),
                "{l:?} {rotation}"
            );
            assert_eq!(end, stepped.poses[steps], "{l:?} {rotation}");
            // Without the coupler: the same input, output and end pose, to the bit.
            let (some, same_end) =
                sweep_ends(&fb, rotation, steps, false).expect("closes without the coupler");
            assert_eq!(same_end, end, "{l:?} {rotation}");
            assert_eq!(
                (some.input.to_bits(), some.output.to_bits()),
                (total.input.to_bits(), total.output.to_bits()),
                "{l:?} {rotation}"
            );
            assert!(some.coupler.is_nan());
        }
        assert!(
            shortcut > tried / 4,
            "{shortcut} of {tried} sweeps in closed form"
        );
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
        assert!(sweep_ends(&fb, 0.5 * to_limit, 30, true).is_some());
        assert!(sweep_ends(&fb, to_limit, 30, true).is_none());
        assert!(sweep_ends(&fb, 1.5 * to_limit, 30, true).is_none());
        // Both ends close but the middle does not: the input passes along the fixed link,
        // where the diagonal (f − a = 1) is shorter than the coupler and output can span.
        let middle = FourBar::from_lengths(l, -1.2, AssemblyMode::Left).unwrap();
        assert!(close_at(&middle, -1.2) && close_at(&middle, 1.2) && !close_at(&middle, 0.0));
        assert!(sweep_ends(&middle, 2.4, 30, true).is_none());
        assert!(middle.sweep(2.4, 30).is_err());
        // A full turn or more, or no steps, is never shortcut.
        assert!(sweep_ends(&crank_rocker(), TAU, 30, true).is_none());
        assert!(sweep_ends(&crank_rocker(), 0.5, 0, true).is_none());
    }
}
