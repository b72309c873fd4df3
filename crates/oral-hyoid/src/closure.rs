//! Closed-form loop closure (linkage-core's, duplicated) for what `FourBar::assemble` does
//! not offer: a changed output length, for drivers that shorten the output link itself (the
//! sternohyoideus of the hyoid four-bar), and an input given by its direction vector, for
//! the lean sweep.

use linkage_core::fourbar::{AssemblyMode, LinkLengths, Pose};
use linkage_core::geometry::{Point, Vector, perp};

/// The pose with the input at direction angle `input_angle` and the given lengths, pivots
/// and assembly mode; `None` past a limit position.
pub fn close(
    pivots: (Point, Point),
    lengths: &LinkLengths,
    mode: AssemblyMode,
    input_angle: f64,
) -> Option<Pose> {
    let (s, c) = input_angle.sin_cos();
    close_along(pivots, lengths, mode, Vector::new(c, s), input_angle)
}

/// [`close`] with the input's unit direction given, so that a sweep can turn it by
/// complex multiplication instead of a `sin_cos` per step.
#[inline]
pub fn close_along(
    pivots: (Point, Point),
    lengths: &LinkLengths,
    mode: AssemblyMode,
    input_direction: Vector,
    input_angle: f64,
) -> Option<Pose> {
    let (p0, p1) = pivots;
    let a = p0 + lengths.input * input_direction;
    let e = p1 - a;
    let d2 = e.norm_squared();
    let (b, o) = (lengths.coupler, lengths.output);
    let x_d = 0.5 * (b * b - o * o + d2);
    let h2_d2 = b * b * d2 - x_d * x_d;
    if d2 <= 0.0 || d2.is_nan() || !h2_d2.is_finite() || h2_d2 < -1e-12 * b * b * d2 {
        return None;
    }
    let sign = match mode {
        AssemblyMode::Left => 1.0,
        AssemblyMode::Right => -1.0,
    };
    let h_d = sign * h2_d2.max(0.0).sqrt();
    let joint = a + (x_d / d2) * e + (h_d / d2) * perp(e);
    Some(Pose {
        input_angle,
        joints: [p0, a, joint, p1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::fourbar::FourBar;

    #[test]
    fn agrees_with_the_engine_at_fixed_lengths() {
        let l = LinkLengths {
            ground: 4.0,
            input: 1.0,
            coupler: 3.5,
            output: 3.0,
        };
        let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
        let p = fb.assemble(1.3).unwrap();
        let q = close((p.joints[0], p.joints[3]), &l, AssemblyMode::Left, 1.3).unwrap();
        assert!((p.joints[2] - q.joints[2]).norm() < 1e-12);
    }
}
