//! The bite kinematics of the Methods (items 1-11), from two configurations: the rest
//! position and the current step.

use std::f64::consts::PI;

use linkage_core::geometry::{
    Point, Vector, angle_at, cross, distance_to_line, perp, signed_angle, turn_angle,
};

use crate::landmarks::*;
use crate::motion::Configuration;

/// The sense that makes a counterclockwise rotation count as positive: +1 when PB3 turning
/// counterclockwise about 2 moves the tooth 7 toward the CB5 line 8-10 (closing), −1 in
/// the mirror image. Every signed rotation is reported in this closing sense, so mirrored
/// specimens give the same numbers.
pub fn closing_sense(rest: &Landmarks) -> f64 {
    let r = rest.at(PB3_CANINE_TIP) - rest.at(PB3_ANTERIOR_TIP);
    let toward = crate::forces::closing_direction(rest);
    if perp(r).dot(&toward) >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Kinematic variables at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// LP length |1-4|.
    pub lp_length: f64,
    /// Rotation of the LP line 1→4 about 1 since rest (radians, closing sense).
    pub lp_rotation: f64,
    /// The paper's EB4 rotation: change of the LP–EB4 angle ∠(1,4,5) since rest (radians).
    pub eb4_rotation: f64,
    /// Rotation of the EB4 body (line 5→3) since rest (radians, closing sense).
    pub eb4_absolute_rotation: f64,
    /// Rotation of PB3 (line 2→3) about 2 since rest (radians, closing sense).
    pub pb3_rotation: f64,
    /// Gape: distance from 7 to the line 8-10, negative once the tooth has crossed that line
    /// (the jaws would interpenetrate).
    pub gape: f64,
    /// Distance travelled by the tooth 7 since rest.
    pub bite_vector_distance: f64,
    /// Angle of the tooth's chord from "down" (perpendicular to 1→12, toward the tooth),
    /// positive toward PB3's fixed tip 2 (mediad); radians, NaN at rest.
    pub bite_vector_angle: f64,
    /// LE length |12-M|.
    pub le_length: f64,
    /// Distance the LE insertion M travelled since rest.
    pub le_insertion_travel: f64,
    /// OD length |6-5|.
    pub od_length: f64,
    /// OP length |8-5|.
    pub op_length: f64,
    /// ∠(1,4,5), the LP–EB4 linkage angle (radians).
    pub lp_eb4_angle: f64,
    /// ∠(5,3,2), the EB4–PB3 joint angle (radians; the four-bar's transmission angle).
    pub eb4_pb3_angle: f64,
    /// ∠(12,M,5), LE insertion angle (radians).
    pub le_eb4_angle: f64,
    /// ∠(8,5,4), OP insertion angle (radians).
    pub op_eb4_angle: f64,
    /// ∠(2,6,5), OD insertion angle on PB3 (radians).
    pub od_pb3_angle: f64,
    /// ∠(8,5,3), the OP–outlever angle β_OP (radians).
    pub op_outlever_angle: f64,
}

/// Distance from 7 to the line 8-10, positive on the tooth's side at rest.
fn signed_gape(rest: &Landmarks, now: &Landmarks) -> f64 {
    let line = now.at(CB5_ANTERIOR_TIP) - now.at(OP_ORIGIN);
    let side = |lm: &Landmarks| cross(line, lm.at(PB3_CANINE_TIP) - lm.at(OP_ORIGIN));
    let d = distance_to_line(
        now.at(PB3_CANINE_TIP),
        now.at(OP_ORIGIN),
        now.at(CB5_ANTERIOR_TIP),
    );
    if side(now) * side(rest) < 0.0 { -d } else { d }
}

fn rotation(from: Vector, to: Vector, sense: f64) -> f64 {
    sense * signed_angle(from, to)
}

/// The axes the bite vector angle is measured in, from the rest landmarks `r`: "down", the
/// unit normal of the skull line 1→12 on the tooth's side, and the sign (±1) that makes
/// angles toward PB3's fixed tip 2 (mediad) positive.
fn bite_vector_axes(r: &Landmarks) -> (Vector, f64) {
    let skull = r.at(LE_ORIGIN) - r.at(LP_ORIGIN);
    let mut down = perp(skull).normalize();
    if down.dot(&(r.at(PB3_CANINE_TIP) - r.at(LP_ORIGIN))) < 0.0 {
        down = -down;
    }
    let mediad = cross(down, r.at(PB3_ANTERIOR_TIP) - r.at(PB3_CANINE_TIP)).signum();
    (down, mediad)
}

/// The kinematics of `now` relative to `rest`.
pub fn kinematics(rest: &Configuration, now: &Configuration, sense: f64) -> Kinematics {
    let (r, c) = (&rest.landmarks, &now.landmarks);
    let d = |a: Point, b: Point| (a - b).norm();
    let lp_eb4 =
        |lm: &Landmarks| angle_at(lm.at(LP_ORIGIN), lm.at(LP_INSERTION), lm.at(EB4_FULCRUM));
    let line = |lm: &Landmarks, a, b| lm.at(b) - lm.at(a);
    let chord = c.at(PB3_CANINE_TIP) - r.at(PB3_CANINE_TIP);
    let (down, mediad) = bite_vector_axes(r);
    let bite_vector_angle = if chord.norm() > 0.0 {
        mediad * signed_angle(down, chord)
    } else {
        f64::NAN
    };
    Kinematics {
        lp_length: d(c.at(LP_ORIGIN), c.at(LP_INSERTION)),
        lp_rotation: rotation(
            line(r, LP_ORIGIN, LP_INSERTION),
            line(c, LP_ORIGIN, LP_INSERTION),
            sense,
        ),
        eb4_rotation: lp_eb4(c) - lp_eb4(r),
        eb4_absolute_rotation: rotation(
            line(r, EB4_FULCRUM, EB4_PB3_JOINT),
            line(c, EB4_FULCRUM, EB4_PB3_JOINT),
            sense,
        ),
        pb3_rotation: rotation(
            line(r, PB3_ANTERIOR_TIP, EB4_PB3_JOINT),
            line(c, PB3_ANTERIOR_TIP, EB4_PB3_JOINT),
            sense,
        ),
        gape: signed_gape(r, c),
        bite_vector_distance: chord.norm(),
        bite_vector_angle,
        le_length: d(c.at(LE_ORIGIN), now.le_insertion),
        le_insertion_travel: d(now.le_insertion, rest.le_insertion),
        od_length: d(c.at(OD_INSERTION), c.at(EB4_FULCRUM)),
        op_length: d(c.at(OP_ORIGIN), c.at(EB4_FULCRUM)),
        lp_eb4_angle: lp_eb4(c),
        eb4_pb3_angle: angle_at(
            c.at(EB4_FULCRUM),
            c.at(EB4_PB3_JOINT),
            c.at(PB3_ANTERIOR_TIP),
        ),
        le_eb4_angle: angle_at(c.at(LE_ORIGIN), now.le_insertion, c.at(EB4_FULCRUM)),
        op_eb4_angle: angle_at(c.at(OP_ORIGIN), c.at(EB4_FULCRUM), c.at(LP_INSERTION)),
        od_pb3_angle: angle_at(
            c.at(PB3_ANTERIOR_TIP),
            c.at(OD_INSERTION),
            c.at(EB4_FULCRUM),
        ),
        op_outlever_angle: angle_at(c.at(OP_ORIGIN), c.at(EB4_FULCRUM), c.at(EB4_PB3_JOINT)),
    }
}

/// The atan series of [`step_turn`] (five terms) at z = y/x.
#[inline(always)]
fn small_atan(y: f64, x: f64) -> f64 {
    let z = y / x;
    let z2 = z * z;
    z * (1.0 + z2 * (-1.0 / 3.0 + z2 * (1.0 / 5.0 + z2 * (-1.0 / 7.0 + z2 * (1.0 / 9.0)))))
}

/// Whether the turn of dot `x` and cross `y` is within the range of [`small_atan`].
#[inline(always)]
fn is_small_turn(y: f64, x: f64) -> bool {
    x > 0.0 && y.abs() <= 0.02 * x
}

/// [`is_small_turn`] as one comparison (false on its boundary |y| = 0.02·x, which then
/// takes the fallback, the same series): vectorizes over the lanes.
#[inline(always)]
fn is_inside_small_turn(y: f64, x: f64) -> bool {
    y.abs() < 0.02 * x
}

/// [`turn_angle`] with the atan series cut to five terms within ±0.02 rad, the size of
/// most per-step turns of a 0.5% step (the first omitted term, z¹¹/11, is below 1e-18·z
/// there, under rounding); [`turn_angle`] beyond.
#[inline]
fn step_turn(from: Vector, to: Vector) -> f64 {
    let (y, x) = (cross(from, to), from.dot(&to));
    if is_small_turn(y, x) {
        small_atan(y, x)
    } else {
        turn_angle(from, to)
    }
}

/// `v` wrapped from (−3π, 3π) into (−π, π] (a select, no branch).
#[inline(always)]
fn wrap(v: f64) -> f64 {
    // Two selects in a row (the second cannot fire after the first): vectorizes.
    let v = if v > PI { v - 2.0 * PI } else { v };
    if v <= -PI { v + 2.0 * PI } else { v }
}

/// The angles the tracker follows by their small per-step turns, one lane each.
const LANES: usize = 6;
/// Lane of the LP line 1→4 (rotation since rest).
const LP: usize = 0;
/// Lane of the EB4 body, line 5→3 (rotation since rest).
const EB4: usize = 1;
/// Lane of the PB3 body, line 2→3 (rotation since rest).
const PB3: usize = 2;
/// Lane of the LE insertion corner (12, M, 5) (the signed angle).
const LE_EB4: usize = 3;
/// Lane of the OD insertion corner (2, 6, 5) (the signed angle).
const OD_PB3: usize = 4;
/// Lane of the tooth's chord from "down" (the signed angle; NaN at rest).
const BITE_VECTOR: usize = 5;

/// Angles followed through the bite by their small per-step changes: the change between
/// two steps is a small turn (the Taylor series of atan, no `atan2`), added to the value of
/// the previous step. Each angle is given as an unnormalized complex number (a vector whose
/// direction is the angle). The lanes are arrays so that the turns of all of them compile
/// to a few vector instructions, with one range check for all and the per-lane
/// [`step_turn`] as the rare fallback (the same values).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tracks {
    value: [f64; LANES],
    prev_x: [f64; LANES],
    prev_y: [f64; LANES],
}

impl Tracks {
    /// Moves every lane to the direction (`x`, `y`); the values stay in (−π, π].
    #[inline]
    fn to(&mut self, x: [f64; LANES], y: [f64; LANES]) -> [f64; LANES] {
        let (px, py) = (&self.prev_x, &self.prev_y);
        // Cross and dot of the previous and the new direction, lane by lane.
        let cross: [f64; LANES] = std::array::from_fn(|i| px[i] * y[i] - py[i] * x[i]);
        let dot: [f64; LANES] = std::array::from_fn(|i| px[i] * x[i] + py[i] * y[i]);
        // `&` over the lanes, not `&&`: one branch for all.
        let all_small = (0..LANES).fold(true, |ok, i| ok & is_inside_small_turn(cross[i], dot[i]));
        let turn: [f64; LANES] = if all_small {
            std::array::from_fn(|i| small_atan(cross[i], dot[i]))
        } else {
            std::array::from_fn(|i| step_turn(Vector::new(px[i], py[i]), Vector::new(x[i], y[i])))
        };
        self.value = std::array::from_fn(|i| wrap(self.value[i] + turn[i]));
        self.prev_x = x;
        self.prev_y = y;
        self.value
    }
}

/// The angle at `v` from the ray to `a` to the ray to `c` as a complex number (dot, cross).
#[inline]
fn corner(a: Point, v: Point, c: Point) -> Vector {
    let (u, w) = (a - v, c - v);
    Vector::new(u.dot(&w), cross(u, w))
}

/// [`kinematics`] for a sequence of steps, without `atan2` after the rest position: every
/// angle follows its per-step change (equal to the direct computation to rounding). Steps
/// must be given in order, the first being the rest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicsTracker {
    rest_canine_tip: Point,
    rest_le_insertion: Point,
    /// The OP direction angle at rest: the OP rotation is the solved input angle minus it.
    rest_input_angle: f64,
    sense: f64,
    down: Vector,
    mediad: f64,
    rest_gape_side: f64,
    /// |8-10|: the CB5 line is grounded, so its length is that of the rest position.
    cb5_length: f64,
    tracks: Tracks,
    /// Whether the chord of the tooth is tracked (it has no direction at rest).
    bite_vector_started: bool,
    /// The kinematics of the rest position, the answer to the first step.
    rest: Kinematics,
    /// Whether the next step is the first (the rest position).
    first: bool,
    lp_eb4: RigidCorner,
    lp_eb4_rest: f64,
    eb4_pb3: RigidCorner,
    op_eb4: RigidCorner,
    op_outlever: RigidCorner,
}

/// A linkage angle whose two sides each turn with a tracked rotation (a rigid body or a
/// line): the signed angle is its rest value plus the rotation of the second side minus
/// that of the first, so it needs no angle of its own at each step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RigidCorner {
    /// The signed angle at rest, from the first side to the second.
    rest: f64,
}

impl RigidCorner {
    /// The corner `corner(a, v, c)` (from v→a to v→c) at rest.
    fn at_rest(a: Point, v: Point, c: Point) -> Self {
        let z = corner(a, v, c);
        Self {
            rest: z.y.atan2(z.x),
        }
    }

    /// The unsigned angle once the first side turned by `first` and the second by
    /// `second` since rest (counterclockwise radians).
    #[inline]
    fn unsigned(&self, first: f64, second: f64) -> f64 {
        wrap(self.rest + (second - first)).abs()
    }
}

fn gape_side(lm: &Landmarks) -> f64 {
    cross(
        lm.at(CB5_ANTERIOR_TIP) - lm.at(OP_ORIGIN),
        lm.at(PB3_CANINE_TIP) - lm.at(OP_ORIGIN),
    )
}

impl KinematicsTracker {
    /// A tracker at the rest position `rest`, rotations in the sense `sense`.
    pub fn new(rest: &Configuration, sense: f64) -> Self {
        let r = &rest.landmarks;
        let line = |a, b| r.at(b) - r.at(a);
        let (down, mediad) = bite_vector_axes(r);
        let lp_eb4 = RigidCorner::at_rest(r.at(LP_ORIGIN), r.at(LP_INSERTION), r.at(EB4_FULCRUM));
        let eb4_pb3 = RigidCorner::at_rest(
            r.at(EB4_FULCRUM),
            r.at(EB4_PB3_JOINT),
            r.at(PB3_ANTERIOR_TIP),
        );
        let op_eb4 = RigidCorner::at_rest(r.at(OP_ORIGIN), r.at(EB4_FULCRUM), r.at(LP_INSERTION));
        let op_outlever =
            RigidCorner::at_rest(r.at(OP_ORIGIN), r.at(EB4_FULCRUM), r.at(EB4_PB3_JOINT));
        let le_eb4 = corner(r.at(LE_ORIGIN), rest.le_insertion, r.at(EB4_FULCRUM));
        let od_pb3 = corner(
            r.at(PB3_ANTERIOR_TIP),
            r.at(OD_INSERTION),
            r.at(EB4_FULCRUM),
        );
        // The starting directions; the rotations start at zero, the corners at their angle
        // and the chord (none at rest) at its first step.
        let start = [
            line(LP_ORIGIN, LP_INSERTION),
            line(EB4_FULCRUM, EB4_PB3_JOINT),
            line(PB3_ANTERIOR_TIP, EB4_PB3_JOINT),
            le_eb4,
            od_pb3,
            Vector::x(),
        ];
        let mut value = [0.0; LANES];
        value[LE_EB4] = le_eb4.y.atan2(le_eb4.x);
        value[OD_PB3] = od_pb3.y.atan2(od_pb3.x);
        let rest_gape_side = gape_side(r);
        let cb5_length = (r.at(CB5_ANTERIOR_TIP) - r.at(OP_ORIGIN)).norm();
        let lengths = &rest.muscle_lengths;
        // What a step to the rest position itself gives: no turn, no travel.
        let lp_eb4_angle = lp_eb4.unsigned(0.0, 0.0);
        let rest_kinematics = Kinematics {
            lp_length: lengths.lp,
            lp_rotation: sense * 0.0,
            eb4_rotation: lp_eb4_angle - lp_eb4.rest.abs(),
            eb4_absolute_rotation: sense * 0.0,
            pb3_rotation: sense * 0.0,
            gape: (rest_gape_side / cb5_length).abs(),
            bite_vector_distance: 0.0,
            bite_vector_angle: f64::NAN,
            le_length: lengths.le,
            le_insertion_travel: 0.0,
            od_length: lengths.od,
            op_length: lengths.op,
            lp_eb4_angle,
            eb4_pb3_angle: eb4_pb3.unsigned(0.0, 0.0),
            le_eb4_angle: wrap(value[LE_EB4]).abs(),
            op_eb4_angle: op_eb4.unsigned(0.0, 0.0),
            od_pb3_angle: wrap(value[OD_PB3]).abs(),
            op_outlever_angle: op_outlever.unsigned(0.0, 0.0),
        };
        Self {
            rest_canine_tip: r.at(PB3_CANINE_TIP),
            rest_le_insertion: rest.le_insertion,
            rest_input_angle: rest.input_angle,
            sense,
            down,
            mediad,
            rest_gape_side,
            cb5_length,
            tracks: Tracks {
                value,
                prev_x: start.map(|v| v.x),
                prev_y: start.map(|v| v.y),
            },
            bite_vector_started: false,
            rest: rest_kinematics,
            first: true,
            lp_eb4_rest: lp_eb4.rest.abs(),
            lp_eb4,
            eb4_pb3,
            op_eb4,
            op_outlever,
        }
    }

    /// The kinematics of the rest position (what the first [`KinematicsTracker::step`]
    /// returns).
    pub fn rest(&self) -> Kinematics {
        self.rest
    }

    /// The kinematics of the next step `now` (the first: the rest position).
    pub fn step(&mut self, now: &Configuration) -> Kinematics {
        if self.first {
            self.first = false;
            return self.rest;
        }
        let c = &now.landmarks;
        let line = |a, b| c.at(b) - c.at(a);
        let chord = c.at(PB3_CANINE_TIP) - self.rest_canine_tip;
        let chord_moved = chord.norm_squared() > 0.0;
        let mut bite_vector = Vector::new(self.down.dot(&chord), cross(self.down, chord));
        if !chord_moved {
            // No direction: the lane turns by zero and starts again at the next move.
            self.bite_vector_started = false;
            bite_vector = Vector::new(
                self.tracks.prev_x[BITE_VECTOR],
                self.tracks.prev_y[BITE_VECTOR],
            );
        } else if !self.bite_vector_started {
            // The first move of the tooth: its direction once (one `atan2`), then turns.
            self.bite_vector_started = true;
            self.tracks.value[BITE_VECTOR] = bite_vector.y.atan2(bite_vector.x);
            self.tracks.prev_x[BITE_VECTOR] = bite_vector.x;
            self.tracks.prev_y[BITE_VECTOR] = bite_vector.y;
        }
        // The two moving bodies' and the LP's rotations since rest, the two corners with a
        // muscle side and the chord; the OP's rotation is that of the solved input angle.
        // The linkage angles between them follow (their sides are rigid on EB4 (4→5, 3→5,
        // M→5), PB3 (3→2, 6→2) or lie along the LP (4→1) and the OP (5→8)).
        let directions = [
            line(LP_ORIGIN, LP_INSERTION),
            line(EB4_FULCRUM, EB4_PB3_JOINT),
            line(PB3_ANTERIOR_TIP, EB4_PB3_JOINT),
            corner(c.at(LE_ORIGIN), now.le_insertion, c.at(EB4_FULCRUM)),
            corner(
                c.at(PB3_ANTERIOR_TIP),
                c.at(OD_INSERTION),
                c.at(EB4_FULCRUM),
            ),
            bite_vector,
        ];
        let angles = self
            .tracks
            .to(directions.map(|v| v.x), directions.map(|v| v.y));
        let (lp, eb4, pb3) = (angles[LP], angles[EB4], angles[PB3]);
        let op = now.input_angle - self.rest_input_angle;
        let lp_eb4 = self.lp_eb4.unsigned(lp, eb4);
        // The distance to the CB5 line and the side of it from one cross product (what
        // `distance_to_line` and `gape_side` compute, with the line's rest length).
        let side = gape_side(c);
        let gape_abs = (side / self.cb5_length).abs();
        let d = |a: Point, b: Point| (a - b).norm();
        Kinematics {
            lp_length: now.muscle_lengths.lp,
            lp_rotation: self.sense * lp,
            eb4_rotation: lp_eb4 - self.lp_eb4_rest,
            eb4_absolute_rotation: self.sense * eb4,
            pb3_rotation: self.sense * pb3,
            gape: if side * self.rest_gape_side < 0.0 {
                -gape_abs
            } else {
                gape_abs
            },
            bite_vector_distance: chord.norm(),
            bite_vector_angle: if chord_moved {
                self.mediad * angles[BITE_VECTOR]
            } else {
                f64::NAN
            },
            le_length: now.muscle_lengths.le,
            le_insertion_travel: d(now.le_insertion, self.rest_le_insertion),
            od_length: now.muscle_lengths.od,
            op_length: now.muscle_lengths.op,
            lp_eb4_angle: lp_eb4,
            eb4_pb3_angle: self.eb4_pb3.unsigned(eb4, pb3),
            le_eb4_angle: angles[LE_EB4].abs(),
            op_eb4_angle: self.op_eb4.unsigned(op, eb4),
            od_pb3_angle: angles[OD_PB3].abs(),
            op_outlever_angle: self.op_outlever.unsigned(op, eb4),
        }
    }
}
