//! Lever helpers: moment arm, mechanical advantage and effective mechanical advantage.

use crate::geometry::{Point, Vector, cross};

/// Moment arm of a line of action about `pivot`: the perpendicular distance from the pivot
/// to the line through `on_line` with direction `direction`.
///
/// ```
/// use linkage_core::lever::moment_arm;
/// use linkage_core::geometry::{Point, Vector};
/// assert!((moment_arm(Point::origin(), Point::new(0.0, 2.0), Vector::x()) - 2.0).abs() < 1e-15);
/// ```
pub fn moment_arm(pivot: Point, on_line: Point, direction: Vector) -> f64 {
    let n = direction.norm();
    if n == 0.0 {
        return 0.0;
    }
    (cross(direction, pivot - on_line) / n).abs()
}

/// Mechanical advantage of a lever: in-lever length / out-lever length.
///
/// ```
/// use linkage_core::lever::mechanical_advantage;
/// assert_eq!(mechanical_advantage(1.0, 4.0), 0.25);
/// ```
pub fn mechanical_advantage(in_lever: f64, out_lever: f64) -> f64 {
    in_lever / out_lever
}

/// Effective mechanical advantage: MA × sin(insertion angle), the angle between the muscle's
/// line of action and the in-lever (radians).
///
/// ```
/// use linkage_core::lever::effective_mechanical_advantage;
/// let ema = effective_mechanical_advantage(0.5, std::f64::consts::FRAC_PI_2);
/// assert!((ema - 0.5).abs() < 1e-15);
/// ```
pub fn effective_mechanical_advantage(ma: f64, insertion_angle: f64) -> f64 {
    ma * insertion_angle.sin()
}
