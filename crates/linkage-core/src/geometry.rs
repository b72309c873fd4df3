//! Planar geometry on nalgebra's fixed-size types: the few operations every linkage needs.
//!
//! Conventions: y up (as tpsDig and the paper's figures), angles in radians, counterclockwise
//! positive.

use std::f64::consts::{PI, TAU};

/// A point in the specimen's coordinates.
pub type Point = nalgebra::Point2<f64>;
/// A displacement or direction in the specimen's coordinates.
pub type Vector = nalgebra::Vector2<f64>;

/// The z component of the cross product `a × b` (positive when `b` is counterclockwise of `a`).
///
/// ```
/// use linkage_core::geometry::{cross, Vector};
/// assert_eq!(cross(Vector::x(), Vector::y()), 1.0);
/// ```
#[inline]
pub fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `v` rotated by +90° (the velocity direction of a point at `v` on a link turning
/// counterclockwise).
///
/// ```
/// use linkage_core::geometry::{perp, Vector};
/// assert_eq!(perp(Vector::x()), Vector::y());
/// ```
#[inline]
pub fn perp(v: Vector) -> Vector {
    Vector::new(-v.y, v.x)
}

/// Direction angle of `v` from the +x axis, in (-π, π].
///
/// ```
/// use linkage_core::geometry::{direction, Vector};
/// assert!((direction(Vector::y()) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// ```
#[inline]
pub fn direction(v: Vector) -> f64 {
    v.y.atan2(v.x)
}

/// `angle` wrapped into (-π, π].
///
/// ```
/// use linkage_core::geometry::wrap_angle;
/// assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
/// ```
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI { a - TAU } else { a }
}

/// Signed angle that turns `from` onto `to`, in (-π, π] (counterclockwise positive).
///
/// ```
/// use linkage_core::geometry::{signed_angle, Vector};
/// assert!((signed_angle(Vector::y(), Vector::x()) + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// ```
#[inline]
pub fn signed_angle(from: Vector, to: Vector) -> f64 {
    cross(from, to).atan2(from.dot(&to))
}

/// [`signed_angle`] made cheap for the small turns of a motion step: within ±0.05 rad the
/// Taylor series of atan is exact to rounding after seven terms (the first omitted term,
/// z¹⁵/15, is below 1e-16·|z|) and much cheaper than `atan2`; larger turns use `atan2`.
///
/// ```
/// use linkage_core::geometry::{signed_angle, turn_angle, Vector};
/// let (a, b) = (Vector::new(1.0, 0.2), Vector::new(0.98, 0.25));
/// assert!((turn_angle(a, b) - signed_angle(a, b)).abs() < 1e-16);
/// ```
#[inline]
pub fn turn_angle(from: Vector, to: Vector) -> f64 {
    let (y, x) = (cross(from, to), from.dot(&to));
    if x > 0.0 && y.abs() <= 0.05 * x {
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

/// Unsigned angle at `vertex` between the rays to `a` and to `c`, in [0, π]: the paper's
/// "∠(a, vertex, c)".
///
/// ```
/// use linkage_core::geometry::{angle_at, Point};
/// let right = angle_at(Point::new(1.0, 0.0), Point::origin(), Point::new(0.0, 2.0));
/// assert!((right - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// ```
#[inline]
pub fn angle_at(a: Point, vertex: Point, c: Point) -> f64 {
    signed_angle(a - vertex, c - vertex).abs()
}

/// Perpendicular distance from `p` to the infinite line through `a` and `b`.
///
/// ```
/// use linkage_core::geometry::{distance_to_line, Point};
/// let d = distance_to_line(Point::new(0.5, 2.0), Point::origin(), Point::new(1.0, 0.0));
/// assert!((d - 2.0).abs() < 1e-15);
/// ```
#[inline]
pub fn distance_to_line(p: Point, a: Point, b: Point) -> f64 {
    let ab = b - a;
    (cross(ab, p - a) / ab.norm()).abs()
}

/// `p` rotated by `angle` about `center`.
///
/// ```
/// use linkage_core::geometry::{rotate_about, Point};
/// let q = rotate_about(Point::new(1.0, 0.0), Point::origin(), std::f64::consts::FRAC_PI_2);
/// assert!((q - Point::new(0.0, 1.0)).norm() < 1e-15);
/// ```
#[inline]
pub fn rotate_about(p: Point, center: Point, angle: f64) -> Point {
    let (s, c) = angle.sin_cos();
    let v = p - center;
    center + Vector::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Radians to degrees (outputs are in degrees at the edges).
#[inline]
pub fn deg(radians: f64) -> f64 {
    radians.to_degrees()
}

/// Degrees to radians.
#[inline]
pub fn rad(degrees: f64) -> f64 {
    degrees.to_radians()
}
