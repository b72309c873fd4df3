//! Bite forces: the paper's lever/linkage decomposition (Table 5, force items 1-5 of the
//! Methods) and a physically consistent companion by virtual work.
//!
//! Angles: "∠(a,b,c)" is the unsigned angle at b between b→a and b→c; numbers are Table 2
//! landmarks and M is the modelled LE insertion (midpoint of 4 and 5).

use linkage_core::fourbar::Pose;
use linkage_core::geometry::{Point, Vector, cross, perp};

use crate::insertion::InsertionSet;
use crate::landmarks::*;
use crate::motion::Linkage;
use crate::parameters::MuscleForces;

/// Mechanical advantages (Table 4 "MA"); constant over the bite because EB4 and PB3 are rigid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanicalAdvantages {
    /// LP: inlever |4-5| over outlever |5-3| (fulcrum 5).
    pub lp: f64,
    /// LE: |M-5| / |5-3|.
    pub le: f64,
    /// OP: the paper's OP MA equals its LP MA in every column; reproduced as |4-5| / |5-3|.
    pub op: f64,
    /// OD: PB3 lever about 2, |2-6| / |2-3|.
    pub od: f64,
}

impl MechanicalAdvantages {
    /// From the rest landmarks and the LE insertion M.
    pub fn of(lm: &Landmarks, m: Point) -> Self {
        let d = |a: Point, b: Point| (a - b).norm();
        let outlever = d(lm.at(EB4_FULCRUM), lm.at(EB4_PB3_JOINT));
        let lp = d(lm.at(LP_INSERTION), lm.at(EB4_FULCRUM)) / outlever;
        Self {
            lp,
            le: d(m, lm.at(EB4_FULCRUM)) / outlever,
            op: lp,
            od: d(lm.at(PB3_ANTERIOR_TIP), lm.at(OD_INSERTION))
                / d(lm.at(PB3_ANTERIOR_TIP), lm.at(EB4_PB3_JOINT)),
        }
    }
}

/// The four muscles' values of one quantity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerMuscle {
    /// Levator posterior.
    pub lp: f64,
    /// Levator externus 3/4.
    pub le: f64,
    /// Obliquus dorsalis 3.
    pub od: f64,
    /// Obliquus posterior.
    pub op: f64,
}

impl PerMuscle {
    /// Sum over the four muscles.
    pub fn total(&self) -> f64 {
        self.lp + self.le + self.od + self.op
    }
}

/// The paper's force bookkeeping at one position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperForces {
    /// EMA = MA·sin α (OD negative: its lever lifts PB3). Insertion angles α: LP ∠(1,4,5),
    /// LE ∠(12,M,5), OP ∠(8,5,4), OD ∠(2,6,5).
    pub ema: PerMuscle,
    /// "Tq": F·|sin α| (the published torques are dimensionless: Tq·MA = EMA at 1 N).
    pub torque: PerMuscle,
    /// Lever bite force: F·EMA·(−cos θ3) for LP, LE, OP (θ3 = ∠(5,3,2)); F·EMA for OD.
    pub lever: PerMuscle,
    /// Linkage bite force: LP, LE F·|cos α|·sin α_OP·sin β_OP·sin θ3; OD F·|cos ∠(6,5,3)|·sin θ3;
    /// OP F·|cos β_OP|·sin θ3 with β_OP = ∠(8,5,3).
    pub linkage: PerMuscle,
}

/// Sine (≥ 0) and cosine of the unsigned angle ∠(a,v,c), without an angle in between,
/// given `inv` = 1/(|a − v|·|c − v|).
#[inline]
fn sin_cos_at(a: Point, v: Point, c: Point, inv: f64) -> (f64, f64) {
    let (u, w) = (a - v, c - v);
    (cross(u, w).abs() * inv, u.dot(&w) * inv)
}

/// The four muscle lengths at one position: LP |1-4|, LE |12-M|, OD |6-5|, OP |8-5|
/// (computed once, for the kinematics, the paper's angles and the pulls of the static
/// forces).
pub fn muscle_lengths(lm: &Landmarks, m: Point) -> PerMuscle {
    let d = |a: Point, b: Point| (a - b).norm();
    PerMuscle {
        lp: d(lm.at(LP_ORIGIN), lm.at(LP_INSERTION)),
        le: d(lm.at(LE_ORIGIN), m),
        od: d(lm.at(OD_INSERTION), lm.at(EB4_FULCRUM)),
        op: d(lm.at(OP_ORIGIN), lm.at(EB4_FULCRUM)),
    }
}

/// Inverse lengths of the sides of the paper's angles that are rigid (EB4 and PB3 do not
/// deform, and OP shortening leaves them alone): they are those of the rest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidSides {
    /// 1/(|5-3|·|2-3|), the sides of θ3 = ∠(5,3,2).
    pub eb4_pb3: f64,
    /// 1/|5-3|, the outlever.
    pub eb4: f64,
    /// 1/|2-6|, the OD lever on PB3.
    pub pb3_od: f64,
    /// 1/|4-5|, the LP inlever.
    pub inlever: f64,
}

impl RigidSides {
    /// From the rest landmarks.
    pub fn of(lm: &Landmarks) -> Self {
        let d = |a: usize, b: usize| (lm.at(a) - lm.at(b)).norm();
        let (eb4, pb3) = (
            d(EB4_FULCRUM, EB4_PB3_JOINT),
            d(PB3_ANTERIOR_TIP, EB4_PB3_JOINT),
        );
        Self {
            eb4_pb3: 1.0 / (eb4 * pb3),
            eb4: 1.0 / eb4,
            pb3_od: 1.0 / d(PB3_ANTERIOR_TIP, OD_INSERTION),
            inlever: 1.0 / d(LP_INSERTION, EB4_FULCRUM),
        }
    }
}

/// The paper's decomposition at one position (`lm` current landmarks) with the LP, LE and
/// OP insertion angles and β_OP of `angles` (geometric, or as the program kept them: see
/// [`crate::insertion`]). The OD angles and θ3 are always measured on `lm`, their sides'
/// lengths from `rigid` and the OD length `od_length`.
pub fn paper_forces(
    lm: &Landmarks,
    angles: &InsertionSet,
    ma: &MechanicalAdvantages,
    f: &MuscleForces,
    rigid: &RigidSides,
    od_length: f64,
) -> PaperForces {
    let p = |n| lm.at(n);
    let (lp, le, op, beta_op) = (angles.lp, angles.le, angles.op, angles.op_outlever);
    let inv_od = 1.0 / od_length;
    let od = sin_cos_at(
        p(PB3_ANTERIOR_TIP),
        p(OD_INSERTION),
        p(EB4_FULCRUM),
        rigid.pb3_od * inv_od,
    );
    let theta3 = sin_cos_at(
        p(EB4_FULCRUM),
        p(EB4_PB3_JOINT),
        p(PB3_ANTERIOR_TIP),
        rigid.eb4_pb3,
    );
    let (lever_factor, link_factor) = (-theta3.1, theta3.0);
    let beta_od = sin_cos_at(
        p(OD_INSERTION),
        p(EB4_FULCRUM),
        p(EB4_PB3_JOINT),
        rigid.eb4 * inv_od,
    );
    let ema = PerMuscle {
        lp: ma.lp * lp.sin,
        le: ma.le * le.sin,
        op: ma.op * op.sin,
        od: -ma.od * od.0,
    };
    let across_op = op.sin * beta_op.sin * link_factor;
    PaperForces {
        ema,
        torque: PerMuscle {
            lp: f.lp * lp.sin.abs(),
            le: f.le * le.sin.abs(),
            op: f.op * op.sin.abs(),
            od: f.od * od.0,
        },
        lever: PerMuscle {
            lp: f.lp * ema.lp * lever_factor,
            le: f.le * ema.le * lever_factor,
            op: f.op * ema.op * lever_factor,
            od: f.od * ema.od,
        },
        linkage: PerMuscle {
            lp: f.lp * lp.cos.abs() * across_op,
            le: f.le * le.cos.abs() * across_op,
            op: f.op * beta_op.cos.abs() * link_factor,
            od: f.od * beta_od.1.abs() * link_factor,
        },
    }
}

/// Bite force at the canine tip 7 along the gape-closing direction (perpendicular to the
/// CB5 line 8-10, toward it from the tooth's rest side), by virtual work through the one-degree-of-freedom linkage:
/// f = Σ F·∂p/∂θ / (n·∂p₇/∂θ). OP is a strut of fixed length in each step, so its tension
/// does no virtual work.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticBiteForces(pub PerMuscle);

/// Unit normal from the tooth toward the line 8-10 (the gape-closing direction), for the
/// rest configuration `lm`.
pub fn closing_direction(lm: &Landmarks) -> Vector {
    let (a, b, t) = (
        lm.at(OP_ORIGIN),
        lm.at(CB5_ANTERIOR_TIP),
        lm.at(PB3_CANINE_TIP),
    );
    let n = perp(b - a).normalize();
    if n.dot(&(a - t)) >= 0.0 { n } else { -n }
}

/// A muscle of tension `tension` and length `n` = |toward − at| pulling from `at` toward
/// `toward`.
#[inline]
fn pull(at: Point, toward: Point, tension: f64, n: f64) -> Vector {
    let d = toward - at;
    if n > 0.0 { d * (tension / n) } else { d }
}

/// What `FourBar::output_force` gives for each muscle, with one velocity solution per pose
/// (the point velocities per unit OP angular velocity from the joints: a coupler point p
/// moves at perp(5 − 8) + ω_c·perp(p − 5), a PB3 point at ω_o·perp(p − 2)). NaN at a
/// toggle or where the tooth cannot move along `dir`. `lengths`: the muscle lengths of `lm`
/// (see [`muscle_lengths`]).
pub(crate) fn static_bite_forces(
    linkage: &Linkage,
    pose: &Pose,
    lm: &Landmarks,
    m: Point,
    lengths: &PerMuscle,
    f: &MuscleForces,
    dir: Vector,
) -> StaticBiteForces {
    const NAN: StaticBiteForces = StaticBiteForces(PerMuscle {
        lp: f64::NAN,
        le: f64::NAN,
        od: f64::NAN,
        op: f64::NAN,
    });
    let Ok(w) = linkage.fb.angular_velocities(pose) else {
        return NAN;
    };
    let [p8, p5, _, p2] = pose.joints;
    let v5 = perp(p5 - p8);
    let on_coupler = |p: Point| v5 + w.coupler * perp(p - p5);
    let on_output = |p: Point| w.output * perp(p - p2);
    let transmission = dir.dot(&on_output(lm.at(PB3_CANINE_TIP)));
    let scale = linkage
        .fb
        .lengths()
        .as_array()
        .iter()
        .fold(0.0f64, |m, l| m.max(*l));
    if transmission.abs() <= 1e-12 * scale {
        return NAN;
    }
    let inv = 1.0 / transmission;
    let (p4, p6) = (lm.at(LP_INSERTION), lm.at(OD_INSERTION));
    StaticBiteForces(PerMuscle {
        lp: pull(p4, lm.at(LP_ORIGIN), f.lp, lengths.lp).dot(&on_coupler(p4)) * inv,
        le: pull(m, lm.at(LE_ORIGIN), f.le, lengths.le).dot(&on_coupler(m)) * inv,
        od: pull(p6, p5, f.od, lengths.od).dot(&(on_output(p6) - v5)) * inv,
        op: pull(p5, lm.at(OP_ORIGIN), f.op, lengths.op).dot(&v5) * inv,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::force::PointForce;
    use linkage_core::fourbar::{FourBar, Link, PointId};

    /// The one-velocity-solution forces equal `FourBar::output_force` with the pulls as loads.
    #[test]
    fn static_forces_match_output_force() {
        let p = |x: f64, y: f64| Point::new(x, y);
        let lm = crate::landmarks::table3_fish2();
        let mut fb =
            FourBar::from_joints(lm.at(8), lm.at(5), lm.at(3), lm.at(2)).expect("four-bar");
        let m = p(
            0.5 * (lm.at(4).x + lm.at(5).x),
            0.5 * (lm.at(4).y + lm.at(5).y),
        );
        let ids = [
            fb.attach("4", Link::Coupler, lm.at(4)),
            fb.attach("m", Link::Coupler, m),
            fb.attach("6", Link::Output, lm.at(6)),
            fb.attach("7", Link::Output, lm.at(7)),
        ];
        let linkage = Linkage::for_test(fb.clone());
        let forces = MuscleForces {
            lp: 1.0,
            le: 0.7,
            od: 1.3,
            op: 0.9,
        };
        let dir = closing_direction(&lm);
        let pose = fb.start_pose();
        let lengths = muscle_lengths(&lm, m);
        let got = static_bite_forces(&linkage, &pose, &lm, m, &lengths, &forces, dir).0;
        let five = PointId::INPUT_COUPLER;
        let bite = |loads: &[PointForce]| fb.output_force(&pose, loads, &[], ids[3], dir).unwrap();
        let want = PerMuscle {
            lp: bite(&[PointForce::pull(ids[0], lm.at(4), lm.at(1), 1.0)]),
            le: bite(&[PointForce::pull(ids[1], m, lm.at(12), 0.7)]),
            od: bite(&[
                PointForce::pull(ids[2], lm.at(6), lm.at(5), 1.3),
                PointForce::pull(five, lm.at(5), lm.at(6), 1.3),
            ]),
            op: bite(&[PointForce::pull(five, lm.at(5), lm.at(8), 0.9)]),
        };
        for (a, b) in [
            (got.lp, want.lp),
            (got.le, want.le),
            (got.od, want.od),
            (got.op, want.op),
        ] {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
