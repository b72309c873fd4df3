//! The bite kinematics of the Methods (items 1-11), from two configurations: the rest
//! position and the current step.

use linkage_core::geometry::{
    Point, Vector, angle_at, cross, distance_to_line, perp, signed_angle,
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

/// The kinematics of `now` relative to `rest`.
pub fn kinematics(rest: &Configuration, now: &Configuration, sense: f64) -> Kinematics {
    let (r, c) = (&rest.landmarks, &now.landmarks);
    let d = |a: Point, b: Point| (a - b).norm();
    let lp_eb4 =
        |lm: &Landmarks| angle_at(lm.at(LP_ORIGIN), lm.at(LP_INSERTION), lm.at(EB4_FULCRUM));
    let line = |lm: &Landmarks, a, b| lm.at(b) - lm.at(a);
    let chord = c.at(PB3_CANINE_TIP) - r.at(PB3_CANINE_TIP);
    let skull = r.at(LE_ORIGIN) - r.at(LP_ORIGIN);
    let mut down = perp(skull).normalize();
    if down.dot(&(r.at(PB3_CANINE_TIP) - r.at(LP_ORIGIN))) < 0.0 {
        down = -down;
    }
    let mediad = cross(down, r.at(PB3_ANTERIOR_TIP) - r.at(PB3_CANINE_TIP)).signum();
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
    }
}
