//! Bite forces: the paper's lever/linkage decomposition (Table 5, force items 1-5 of the
//! Methods) and a physically consistent companion by virtual work.
//!
//! Angles: "∠(a,b,c)" is the unsigned angle at b between b→a and b→c; numbers are Table 2
//! landmarks and M is the modelled LE insertion (midpoint of 4 and 5).

use linkage_core::force::PointForce;
use linkage_core::fourbar::{PointId, Pose};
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

/// Sine (≥ 0) and cosine of the unsigned angle ∠(a,v,c), without an angle in between.
#[inline]
fn sin_cos_at(a: Point, v: Point, c: Point) -> (f64, f64) {
    let (u, w) = (a - v, c - v);
    let n = u.norm() * w.norm();
    (cross(u, w).abs() / n, u.dot(&w) / n)
}

/// The paper's decomposition at one position (`lm` current landmarks) with the LP, LE and
/// OP insertion angles and β_OP of `angles` (geometric, or as the program kept them: see
/// [`crate::insertion`]). The OD angles and θ3 are always measured on `lm`.
pub fn paper_forces(
    lm: &Landmarks,
    angles: &InsertionSet,
    ma: &MechanicalAdvantages,
    f: &MuscleForces,
) -> PaperForces {
    let p = |n| lm.at(n);
    let (lp, le, op, beta_op) = (angles.lp, angles.le, angles.op, angles.op_outlever);
    let od = sin_cos_at(p(PB3_ANTERIOR_TIP), p(OD_INSERTION), p(EB4_FULCRUM));
    let theta3 = sin_cos_at(p(EB4_FULCRUM), p(EB4_PB3_JOINT), p(PB3_ANTERIOR_TIP));
    let (lever_factor, link_factor) = (-theta3.1, theta3.0);
    let beta_od = sin_cos_at(p(OD_INSERTION), p(EB4_FULCRUM), p(EB4_PB3_JOINT));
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

pub(crate) fn static_bite_forces(
    linkage: &Linkage,
    pose: &Pose,
    lm: &Landmarks,
    m: Point,
    f: &MuscleForces,
    dir: Vector,
) -> StaticBiteForces {
    let p5 = lm.at(EB4_FULCRUM);
    let bite = |loads: &[PointForce]| {
        linkage
            .fb
            .output_force(pose, loads, &[], linkage.canine_tip, dir)
            .unwrap_or(f64::NAN)
    };
    let five = PointId::INPUT_COUPLER;
    StaticBiteForces(PerMuscle {
        lp: bite(&[PointForce::pull(
            linkage.lp_insertion,
            lm.at(LP_INSERTION),
            lm.at(LP_ORIGIN),
            f.lp,
        )]),
        le: bite(&[PointForce::pull(linkage.le_mid, m, lm.at(LE_ORIGIN), f.le)]),
        od: bite(&[
            PointForce::pull(linkage.od_insertion, lm.at(OD_INSERTION), p5, f.od),
            PointForce::pull(five, p5, lm.at(OD_INSERTION), f.od),
        ]),
        op: bite(&[PointForce::pull(five, p5, lm.at(OP_ORIGIN), f.op)]),
    })
}
