//! The bite motion: the closed chain 8-5-3-2 (OP input link, EB4 arm coupler, PB3 output,
//! skull and CB5 ground) as a linkage-core four-bar, positioned at each step by the LP
//! length |1-4| (a [`LengthDriver`]).
//!
//! Everything is solved in a local frame with landmark 8 at the origin and landmark 2 on
//! the +x axis, the frame of [`FourBar::from_lengths`]; that lets a shortening OP rebuild the
//! four-bar with a new input length at every step and keep the same coordinates.

use linkage_core::driver::LengthDriver;
use linkage_core::error::LinkageError;
use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths, Pose, close_loop};
use linkage_core::geometry::{Point, Vector, cross, perp};

use crate::error::PharyngealError;
use crate::forces::{
    PerMuscle, StaticBiteForces, closing_direction, muscle_lengths, static_bite_forces,
};
use crate::landmarks::*;
use crate::parameters::BiteParameters;

/// A rigid transform from the specimen's axes to the local frame (8 at the origin, 2 on +x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: Point,
    cos: f64,
    sin: f64,
}

impl LocalFrame {
    /// The frame of a specimen.
    pub fn of(lm: &Landmarks) -> Self {
        let d = lm.at(PB3_ANTERIOR_TIP) - lm.at(OP_ORIGIN);
        let n = d.norm();
        let (cos, sin) = if n > 0.0 {
            (d.x / n, d.y / n)
        } else {
            (1.0, 0.0)
        };
        Self {
            origin: lm.at(OP_ORIGIN),
            cos,
            sin,
        }
    }

    /// Specimen axes to local.
    #[inline]
    pub fn to_local(&self, p: Point) -> Point {
        let v = p - self.origin;
        Point::new(
            self.cos * v.x + self.sin * v.y,
            -self.sin * v.x + self.cos * v.y,
        )
    }

    /// Local to specimen axes.
    #[inline]
    pub fn to_world(&self, q: Point) -> Point {
        self.origin
            + Vector::new(
                self.cos * q.x - self.sin * q.y,
                self.sin * q.x + self.cos * q.y,
            )
    }
}

/// Coordinates of `p` in the frame at `origin` with x toward `toward`, in units of the
/// vector `toward − origin` (a rigid link: placing the point needs no normalization).
fn body_coords(p: Point, origin: Point, toward: Point) -> Vector {
    let u = toward - origin;
    let v = p - origin;
    Vector::new(u.dot(&v), cross(u, v)) / u.norm_squared()
}

/// The point with body coordinates `local` (from [`body_coords`]) in the frame at `origin`
/// with x toward `toward`.
#[inline]
fn body_point(local: Vector, origin: Point, toward: Point) -> Point {
    let u = toward - origin;
    origin + local.x * u + local.y * perp(u)
}

/// Points carried by EB4 (frame at 5, x toward 3) and PB3 (frame at 2, x toward 3).
#[derive(Debug, Clone, Copy)]
struct Bodies {
    lp_insertion: Vector,
    le_insertion: Vector,
    le_mid: Vector,
    od_insertion: Vector,
    canine_tip: Vector,
}

/// The four-bar with the muscle insertions and the tooth carried by its links (as body
/// coordinates: none is attached to the four-bar, see [`Linkage::with_lp_driver`]).
#[derive(Debug, Clone)]
pub(crate) struct Linkage {
    pub fb: FourBar,
    bodies: Bodies,
}

impl Linkage {
    fn attach(fb: FourBar, b: &Bodies) -> Self {
        Self { fb, bodies: *b }
    }

    /// A copy of the four-bar with the LP insertion attached, and the LP's driver from
    /// `origin`: what [`FourBar::solve_length`] needs. Only the bracketing fallback uses it,
    /// so a bite does not make the attachment (two allocations) up front.
    #[cold]
    #[inline(never)]
    fn with_lp_driver(&self, origin: Point) -> (FourBar, LengthDriver) {
        let mut fb = self.fb.clone();
        let [_, p5, p3, _] = fb.start_pose().joints;
        let insertion = fb.attach(
            "lp_insertion",
            Link::Coupler,
            body_point(self.bodies.lp_insertion, p5, p3),
        );
        (fb, LengthDriver { origin, insertion })
    }

    /// The linkage with link lengths `lengths` at input angle `angle` in mode `mode`,
    /// carrying the body points `b` (a shortening OP). Out of line: an isometric OP never needs
    /// it, and the solve's loop stays small.
    #[cold]
    #[inline(never)]
    fn rebuilt(
        lengths: LinkLengths,
        angle: f64,
        mode: AssemblyMode,
        b: &Bodies,
    ) -> Result<Self, LinkageError> {
        Ok(Self::attach(
            FourBar::from_lengths(lengths, angle, mode)?,
            b,
        ))
    }

    /// A linkage without body points (for tests).
    #[cfg(test)]
    pub(crate) fn for_test(fb: FourBar) -> Self {
        let zero = Vector::zeros();
        Self {
            fb,
            bodies: Bodies {
                lp_insertion: zero,
                le_insertion: zero,
                le_mid: zero,
                od_insertion: zero,
                canine_tip: zero,
            },
        }
    }

    /// Moves `c` to `pose`, step `k` of `params`: the joints 5 and 3 and the points carried
    /// by EB4 and PB3 (from their body coordinates: the same points `FourBar::position`
    /// gives, without its trigonometry), the LE insertion M, the muscle lengths and the
    /// static forces (`forces`, closing direction `closing`). The grounded landmarks of `c`
    /// are left as they are: they never move.
    #[inline]
    fn configure(
        &self,
        c: &mut Configuration,
        pose: &Pose,
        k: usize,
        params: &BiteParameters,
        closing: Vector,
    ) {
        let [_, p5, p3, p2] = pose.joints;
        let b = &self.bodies;
        let lm = &mut c.landmarks;
        lm.set(EB4_FULCRUM, p5);
        lm.set(EB4_PB3_JOINT, p3);
        lm.set(LP_INSERTION, body_point(b.lp_insertion, p5, p3));
        lm.set(LE_INSERTION, body_point(b.le_insertion, p5, p3));
        lm.set(OD_INSERTION, body_point(b.od_insertion, p2, p3));
        lm.set(PB3_CANINE_TIP, body_point(b.canine_tip, p2, p3));
        let m = body_point(b.le_mid, p5, p3);
        // The OP is the input link, of known length.
        let lengths = PerMuscle {
            op: self.fb.lengths().input,
            ..muscle_lengths(lm, m)
        };
        c.static_forces = static_bite_forces(
            self,
            pose,
            &c.landmarks,
            m,
            &lengths,
            &params.forces,
            closing,
        );
        c.le_insertion = m;
        c.muscle_lengths = lengths;
        c.lp_fraction = params.lp_fraction(k);
        c.op_fraction = params.op_fraction(k);
        c.input_angle = pose.input_angle;
    }
}

/// One position of the bite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Configuration {
    /// LP shortening, fraction of rest length.
    pub lp_fraction: f64,
    /// OP shortening, fraction of rest length.
    pub op_fraction: f64,
    /// The twelve landmarks, local frame.
    pub landmarks: Landmarks,
    /// LE insertion as modelled: the midpoint M of landmarks 4 and 5 (local frame).
    pub le_insertion: Point,
    /// The muscle lengths LP |1-4|, LE |12-M|, OD |6-5| and OP |8-5|.
    pub muscle_lengths: PerMuscle,
    /// Bite force at 7 by virtual work (the physical companion of the paper's numbers).
    pub static_forces: StaticBiteForces,
    /// Direction angle of the OP line 8→5 (local frame, radians), the solved input angle:
    /// its change since rest is the OP's rotation.
    pub input_angle: f64,
}

/// The solved bite: one configuration per step, step 0 at rest.
#[derive(Debug, Clone, PartialEq)]
pub struct BiteMotion {
    /// The transform back to the specimen's axes.
    pub frame: LocalFrame,
    /// Configurations, the first as digitized.
    pub steps: Vec<Configuration>,
}

fn midpoint(a: Point, b: Point) -> Point {
    Point::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y))
}

/// Solves the bite for one specimen.
pub fn solve(world: &Landmarks, params: &BiteParameters) -> Result<BiteMotion, PharyngealError> {
    let mut steps = Vec::with_capacity(params.step_count() + 1);
    let frame = solve_streaming(world, params, |_, c| steps.push(*c))?;
    Ok(BiteMotion { frame, steps })
}

/// [`solve`] without keeping the configurations: each is handed to `visit` with its step
/// number, in step order, and dropped; returns the frame. Step k − 1 is visited once step
/// k is solved, so when a step cannot be solved the steps before it have been visited
/// and the error is returned.
pub fn solve_streaming(
    world: &Landmarks,
    params: &BiteParameters,
    mut visit: impl FnMut(usize, &Configuration),
) -> Result<LocalFrame, PharyngealError> {
    let frame = LocalFrame::of(world);
    let mut lm = *world;
    for p in lm.0.iter_mut() {
        *p = frame.to_local(*p);
    }
    let (p2, p3, p5, p8) = (
        lm.at(PB3_ANTERIOR_TIP),
        lm.at(EB4_PB3_JOINT),
        lm.at(EB4_FULCRUM),
        lm.at(OP_ORIGIN),
    );
    let base = FourBar::from_joints(p8, p5, p3, p2).map_err(PharyngealError::Initial)?;
    let mode: AssemblyMode = base.mode();
    let rest: LinkLengths = base.lengths();
    let bodies = Bodies {
        lp_insertion: body_coords(lm.at(LP_INSERTION), p5, p3),
        le_insertion: body_coords(lm.at(LE_INSERTION), p5, p3),
        le_mid: body_coords(midpoint(lm.at(LP_INSERTION), p5), p5, p3),
        od_insertion: body_coords(lm.at(OD_INSERTION), p2, p3),
        canine_tip: body_coords(lm.at(PB3_CANINE_TIP), p2, p3),
    };
    let mut linkage = Linkage::attach(base, &bodies);
    let lp_origin = lm.at(LP_ORIGIN);
    let lp_rest = (linkage.lp_insertion_at(&linkage.fb.start_pose()) - lp_origin).norm();
    let closing = closing_direction(&lm);
    let n = params.step_count();
    // One configuration moved from step to step (the grounded landmarks set once, no copy
    // of the whole struct per step).
    let mut c = Configuration {
        lp_fraction: 0.0,
        op_fraction: 0.0,
        landmarks: lm,
        le_insertion: Point::origin(),
        muscle_lengths: PerMuscle::default(),
        static_forces: StaticBiteForces(PerMuscle::default()),
        input_angle: 0.0,
    };
    let mut pose = linkage.fb.start_pose();
    // The unit direction of the OP at `pose`, carried from solve to solve: the next solve
    // starts from it without waiting for the joints of `pose`.
    let mut dir = input_direction(&pose, rest.input);
    // The input angles of the last steps (for the starting guess) and what the solves
    // learnt about their convergence.
    let mut history = AngleHistory::at(pose.input_angle);
    let mut convergence = Convergence::default();
    for k in 1..=n {
        let step_err = |source: LinkageError| PharyngealError::Step {
            step: k,
            percent: 100.0 * params.lp_fraction(k),
            source,
        };
        let previous = pose;
        let mut near = pose;
        // For a shortening OP, the four-bar that closed the previous step when this step
        // rebuilds it.
        let mut replaced: Option<Linkage> = None;
        if params.op_shortening != 0.0 && params.op_fraction(k) != params.op_fraction(k - 1) {
            // A shortening OP changes the input link: rebuild the four-bar at the last input
            // angle with the new OP length and re-attach the insertions.
            let lengths = LinkLengths {
                input: rest.input * (1.0 - params.op_fraction(k)),
                ..rest
            };
            let next =
                Linkage::rebuilt(lengths, previous.input_angle, mode, &bodies).map_err(step_err)?;
            near = next.fb.start_pose();
            replaced = Some(std::mem::replace(&mut linkage, next));
        }
        let target = lp_rest * (1.0 - params.lp_fraction(k));
        let guess = history.extrapolated();
        (pose, dir) = solve_lp(
            &linkage,
            lp_origin,
            target,
            &near,
            dir,
            guess,
            &mut convergence,
        )
        .map_err(step_err)?;
        history.push(pose.input_angle);
        // The previous step's configuration after this step's solve: it does not depend
        // on it, so the processor works on it while the solve's chain of dependent square
        // roots and divisions waits (software pipelining).
        replaced
            .as_ref()
            .unwrap_or(&linkage)
            .configure(&mut c, &previous, k - 1, params, closing);
        visit(k - 1, &c);
    }
    linkage.configure(&mut c, &pose, n, params, closing);
    visit(n, &c);
    Ok(frame)
}

impl Linkage {
    /// The LP insertion 4 in `pose` (from the joints and its body coordinates).
    #[inline]
    fn lp_insertion_at(&self, pose: &Pose) -> Point {
        let [_, p5, p3, _] = pose.joints;
        body_point(self.bodies.lp_insertion, p5, p3)
    }

    /// The derivative of |1-4|² with respect to the OP angle at `pose`, with `p4` the
    /// insertion there and `d` = 4 − 1; `None` at a toggle.
    #[cfg(test)]
    fn lp_square_rate(&self, pose: &Pose, p4: Point, d: Vector) -> Option<f64> {
        let [p8, p5, _, _] = pose.joints;
        self.fb.angular_velocities(pose).ok().map(|w| {
            let v4 = perp(p5 - p8) + w.coupler * perp(p4 - p5);
            2.0 * d.dot(&v4)
        })
    }

    /// The step of the input angle that zeroes the squared-length gap `gap` at `pose`
    /// (`p4` the insertion there, `d` = 4 − 1), by Chebyshev's third-order method
    /// s = −g/g′ − g″·g²/(2g′³): from a guess extrapolated from the previous steps one step
    /// usually lands within the tolerance, where Newton needs two. Plain Newton when the
    /// curvature term is not small against the Newton step (far from the root). `None` at
    /// a toggle or when the step is not finite.
    ///
    /// g′ and g″ come from the velocity and acceleration solutions of the loop (θ̇ = 1,
    /// θ̈ = 0), every quantity multiplied by powers of det = r_cp × r_out so that the only
    /// division is 1/(det·g′): with W_c = ω_c·det, W_o = ω_o·det and q = 4 − 5,
    /// det·v₄ = det·perp(r_in) + W_c·perp(q), det³·a₄ = −det³·r_in + A·perp(q) − det·W_c²·q,
    /// A = α_c·det³ = det²·(r_in·r_out) + W_c²·(r_cp·r_out) − W_o²·|r_out|²,
    /// g′ = 2d·v₄ and g″ = 2(|v₄|² + d·a₄).
    #[inline]
    fn length_step(&self, pose: &Pose, p4: Point, d: Vector, gap: f64) -> Option<f64> {
        let [p8, p5, p3, p2] = pose.joints;
        let (r_in, r_cp, r_out, q) = (p5 - p8, p3 - p5, p3 - p2, p4 - p5);
        let det = cross(r_cp, r_out);
        // The toggle test of `angular_velocities`: |sin| of the transmission angle below
        // 1e-12, on squares.
        if det * det <= 1e-24 * r_cp.norm_squared() * r_out.norm_squared() {
            return None;
        }
        let (w_c, w_o) = (-cross(r_in, r_out), -cross(r_in, r_cp));
        let v4 = det * perp(r_in) + w_c * perp(q);
        let det2 = det * det;
        let alpha = det2 * r_in.dot(&r_out) + w_c * w_c * r_cp.dot(&r_out)
            - w_o * w_o * r_out.norm_squared();
        let a4 = -(det2 * det) * r_in + alpha * perp(q) - (det * w_c * w_c) * q;
        let g1 = 2.0 * d.dot(&v4);
        let g2 = 2.0 * (det * v4.norm_squared() + d.dot(&a4));
        let inv = 1.0 / g1;
        // g/g′ = u·det and g″g²/(2g′³) = ½·g2·u²/g1, with u = g/g1.
        let u = gap * inv;
        let newton = u * det;
        let curvature = 0.5 * g2 * u * u * inv;
        let step = if curvature.abs() <= 0.25 * newton.abs() {
            -(newton + curvature)
        } else {
            -newton
        };
        Some(step).filter(|s| s.is_finite())
    }

    /// What [`LengthDriver::length_and_rate`] gives for the LP, squared, from the joints
    /// and the body coordinates of 4 (no trigonometry, no square root): |1-4|² and its
    /// derivative with respect to the OP angle, `None` at a toggle.
    #[cfg(test)]
    fn lp_square_and_rate(&self, origin: Point, pose: &Pose) -> (f64, Option<f64>) {
        let p4 = self.lp_insertion_at(pose);
        let d = p4 - origin;
        (d.norm_squared(), self.lp_square_rate(pose, p4, d))
    }
}

/// The input angles of the last (up to) five solved steps, for the starting guess of the
/// next solve.
#[derive(Debug, Clone, Copy)]
struct AngleHistory {
    /// The angles, the most recent first.
    angles: [f64; 5],
    len: usize,
}

impl AngleHistory {
    /// Extrapolation weights of the polynomial through the last n angles (row n − 1, the
    /// most recent angle first): the signed binomial coefficients (−1)^(j+1)·C(n, j).
    const WEIGHTS: [[f64; 5]; 5] = [
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [2.0, -1.0, 0.0, 0.0, 0.0],
        [3.0, -3.0, 1.0, 0.0, 0.0],
        [4.0, -6.0, 4.0, -1.0, 0.0],
        [5.0, -10.0, 10.0, -5.0, 1.0],
    ];

    /// The history at rest (one angle).
    fn at(rest: f64) -> Self {
        Self {
            angles: [rest; 5],
            len: 1,
        }
    }

    /// Records the angle of the step just solved.
    fn push(&mut self, angle: f64) {
        self.angles.rotate_right(1);
        self.angles[0] = angle;
        self.len = (self.len + 1).min(5);
    }

    /// The next angle extrapolated by the polynomial through the last (up to five) angles.
    /// The LP length steps evenly, but toward the end of the bite the angle bends toward
    /// the length's limit: there a quartic guess is within about 2e-4 rad where a linear
    /// one is off by 3e-3 (fish 2), and in mid-bite within 1e-6.
    fn extrapolated(&self) -> f64 {
        let w = &Self::WEIGHTS[self.len - 1];
        w.iter().zip(&self.angles).map(|(w, a)| w * a).sum()
    }
}

/// What the solves of a bite learnt about their convergence: the largest constant c
/// measured in gap' ≈ c·|gap|³ (the gaps before and after a third-order step), kept to
/// predict whether the next step lands within the tolerance.
#[derive(Debug, Clone, Copy, Default)]
struct Convergence {
    c: Option<f64>,
}

impl Convergence {
    /// Records the gaps `g0` then `g1` of two successive steps.
    #[inline]
    fn measure(&mut self, g0: f64, g1: f64) {
        let c = g1.abs() / (g0 * g0 * g0).abs();
        if c.is_finite() {
            self.c = Some(self.c.map_or(c, |m| m.max(c)));
        }
    }

    /// Whether a step from `gap` is predicted to land within `gap_tol`, so the pose it
    /// reaches needs no check. c grows along the bite (tenfold over fish 2's, toward the
    /// length's limit) and is measured only where a step fell short, so the prediction
    /// keeps a factor 100 to spare.
    #[inline]
    fn lands_within(&self, gap: f64, gap_tol: f64) -> bool {
        self.c
            .is_some_and(|c| 100.0 * c * (gap * gap * gap).abs() <= gap_tol)
    }
}

/// The pose at which the LP has length `target`, by continuity from `near`: third-order
/// steps on the input angle with the analytic length rate and curvature (usually one
/// evaluation for a 0.5% step), falling back to the bracketing [`FourBar::solve_length`]
/// when a step is large, leaves the assembly range or does not converge.
///
/// The steps start at `guess` (an input angle extrapolated from the previous steps) and
/// turn the OP direction by complex multiplication (a short Taylor series for the small
/// turns), so no `sin_cos` is needed. The steps converge cubically: once `convergence`
/// predicts that a step lands within the tolerance, the pose it reaches is returned
/// without evaluating it.
fn solve_lp(
    linkage: &Linkage,
    origin: Point,
    target: f64,
    near: &Pose,
    near_dir: Vector,
    guess: f64,
    convergence: &mut Convergence,
) -> Result<(Pose, Vector), LinkageError> {
    let fb = &linkage.fb;
    // Beyond this total turn of the OP from `near` the fast path hands over (continuity).
    const MAX_TURN: f64 = 0.2;
    let tol = 1e-13 * target.max(1.0);
    // |len − target| ≤ tol is |len² − target²| ≤ tol·(len + target) ≈ 2·target·tol: Newton
    // runs on the squared length (same root, no square root).
    let gap_tol = 2.0 * target * tol;
    let (lengths, mode, pivots) = (fb.lengths(), fb.mode(), fb.pivots());
    let mut theta = near.input_angle;
    let mut dir = near_dir;
    let mut turn = guess - theta;
    let mut converged = false;
    let mut last_gap: Option<f64> = None;
    if !turn.is_finite() || turn.abs() > MAX_TURN {
        turn = 0.0;
    }
    for _ in 0..12 {
        theta += turn;
        dir = rotate(dir, turn);
        if (theta - near.input_angle).abs() > MAX_TURN {
            break;
        }
        let Some(pose) = close_loop(pivots, &lengths, mode, dir, theta) else {
            break;
        };
        if converged {
            return Ok((pose, dir));
        }
        let p4 = linkage.lp_insertion_at(&pose);
        let d = p4 - origin;
        let gap = d.norm_squared() - target * target;
        if gap.abs() <= gap_tol {
            return Ok((pose, dir));
        }
        // The rate only when a Newton step is taken (the converged pose needs none).
        let Some(step) = linkage.length_step(&pose, p4, d, gap) else {
            break;
        };
        turn = step;
        if let Some(g0) = last_gap {
            convergence.measure(g0, gap);
        }
        converged = convergence.lands_within(gap, gap_tol);
        last_gap = Some(gap);
    }
    let (fb, driver) = linkage.with_lp_driver(origin);
    let pose = fb.solve_length(&driver, target, near)?;
    Ok((pose, input_direction(&pose, lengths.input)))
}

/// The unit direction of the input link 8→5 in `pose` (input length `input`).
fn input_direction(pose: &Pose, input: f64) -> Vector {
    let [p0, a, _, _] = pose.joints;
    (a - p0) / input
}

/// `v` turned by `angle`; a Taylor series within ±0.05 rad (exact to rounding: the first
/// omitted terms are below 1e-22), a shorter one within ±1e-3 rad (the last Newton steps;
/// omitted terms below 1e-17), `sin_cos` beyond.
#[inline]
fn rotate(v: Vector, angle: f64) -> Vector {
    let a2 = angle * angle;
    let (s, c) = if angle.abs() <= 1e-3 {
        (
            angle * (1.0 + a2 * (-1.0 / 6.0)),
            1.0 + a2 * (-0.5 + a2 * (1.0 / 24.0)),
        )
    } else if angle.abs() <= 0.05 {
        let s = angle
            * (1.0
                + a2 * (-1.0 / 6.0
                    + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0 + a2 * (1.0 / 362_880.0)))));
        let c = 1.0
            + a2 * (-0.5
                + a2 * (1.0 / 24.0
                    + a2 * (-1.0 / 720.0 + a2 * (1.0 / 40_320.0 + a2 * (-1.0 / 3_628_800.0)))));
        (s, c)
    } else {
        angle.sin_cos()
    };
    Vector::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_coordinates_round_trip() {
        let (o, t, p) = (
            Point::new(1.0, 2.0),
            Point::new(3.0, 1.0),
            Point::new(-0.5, 4.0),
        );
        let back = body_point(body_coords(p, o, t), o, t);
        assert!((back - p).norm() < 1e-14);
    }

    #[test]
    fn lp_rate_matches_the_length_driver() {
        let p = |x: f64, y: f64| Point::new(x, y);
        let fb = FourBar::from_joints(p(1.93, 1.98), p(2.80, 3.53), p(3.52, 2.49), p(5.68, 2.56));
        let (p5, p3) = (p(2.80, 3.53), p(3.52, 2.49));
        let b = Bodies {
            lp_insertion: body_coords(p(1.94, 3.45), p5, p3),
            le_insertion: body_coords(p(2.45, 3.50), p5, p3),
            le_mid: body_coords(p(2.37, 3.49), p5, p3),
            od_insertion: body_coords(p(4.74, 2.78), p(5.68, 2.56), p3),
            canine_tip: body_coords(p(3.64, 1.94), p(5.68, 2.56), p3),
        };
        let linkage = Linkage::attach(fb.unwrap(), &b);
        let (fb_lp, driver) = linkage.with_lp_driver(p(4.33, 5.13));
        for turn in [0.0, -0.05, -0.2, 0.1] {
            let pose = linkage.fb.rotate_input(turn).unwrap();
            let (l1, r1) = driver.length_and_rate(&fb_lp, &pose);
            let (l2, r2) = linkage.lp_square_and_rate(driver.origin, &pose);
            assert!((l1 * l1 - l2).abs() < 1e-12);
            assert!((2.0 * l1 * r1.unwrap() - r2.unwrap()).abs() < 1e-12);
        }
    }

    /// The step to a length reached by a known turn δ is δ to third order: off by about
    /// 2.2·δ³ (Newton alone would be off by O(δ²)).
    #[test]
    fn length_step_is_third_order() {
        let lm = crate::landmarks::table3_fish2();
        let (p2, p3, p5, p8) = (lm.at(2), lm.at(3), lm.at(5), lm.at(8));
        let fb = FourBar::from_joints(p8, p5, p3, p2).unwrap();
        let b = Bodies {
            lp_insertion: body_coords(lm.at(4), p5, p3),
            le_insertion: body_coords(lm.at(11), p5, p3),
            le_mid: body_coords(lm.at(4), p5, p3),
            od_insertion: body_coords(lm.at(6), p2, p3),
            canine_tip: body_coords(lm.at(7), p2, p3),
        };
        let linkage = Linkage::attach(fb, &b);
        let origin = lm.at(1);
        let pose = linkage.fb.start_pose();
        let p4 = linkage.lp_insertion_at(&pose);
        for delta in [-1e-3, 2.5e-4, 2e-3] {
            let there = linkage.fb.rotate_input(delta).unwrap();
            let target2 = (linkage.lp_insertion_at(&there) - origin).norm_squared();
            let d = p4 - origin;
            let step = linkage
                .length_step(&pose, p4, d, d.norm_squared() - target2)
                .unwrap();
            assert!(
                (step - delta).abs() < 4.0 * delta.abs().powi(3),
                "{step} vs {delta}"
            );
        }
    }

    #[test]
    fn frame_round_trip() {
        let mut lm = Landmarks([Point::new(1.0, 1.0); 12]);
        lm.set(OP_ORIGIN, Point::new(2.0, 3.0));
        lm.set(PB3_ANTERIOR_TIP, Point::new(5.0, 7.0));
        let f = LocalFrame::of(&lm);
        let q = f.to_local(lm.at(PB3_ANTERIOR_TIP));
        assert!((q - Point::new(5.0, 0.0)).norm() < 1e-14);
        assert!((f.to_world(q) - Point::new(5.0, 7.0)).norm() < 1e-14);
    }
}
