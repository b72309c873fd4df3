//! The per-specimen summary: the quantities of Tables 4 and 5 under the keys of the
//! reference table, and the virtual-work companion under its own keys.

use linkage_core::mechanism::Quantity;
use linkage_core::report::Report;

use crate::forces::{MechanicalAdvantages, PaperForces};
use crate::parameters::MuscleForces;
use crate::reactions::Reactions;
use crate::steps::StepValues;

/// Declares the summary struct and its quantity table from one list.
macro_rules! summary_keys {
    (
        $( $key:ident : $unit:literal, $label:expr, $meaning:literal; )*
        @labels $( $lkey:ident : $lmeaning:literal; )*
    ) => {
        /// The summary of one simulated bite.
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct Summary {
            $( #[doc = $meaning] pub $key: f64, )*
        }

        /// Keys, units, meanings and Table 4/5 labels of the summary values, in report order,
        /// then the categorical labels (unit `""`).
        pub const SUMMARY_QUANTITIES: &[Quantity] = &[
            $( Quantity::new(stringify!($key), $unit, $meaning, $label), )*
            $( Quantity::new(stringify!($lkey), "", $lmeaning, None), )*
        ];

        impl Summary {
            /// Every value zero.
            pub const ZERO: Summary = Summary { $( $key: 0.0, )* };

            /// Appends every finite value to `report` (absent, never NaN, otherwise).
            pub fn push_into(&self, report: &mut Report) {
                // A loop over the keys and values rather than one inlined push per key:
                // the same entries from a fraction of the code (the whole simulation's
                // code competes for the instruction cache).
                const KEYS: &[&str] = &[ $( stringify!($key), )* ];
                let values = [ $( self.$key, )* ];
                for (&key, value) in KEYS.iter().zip(values) {
                    report.push_summary(key, value);
                }
            }
        }
    };
}

summary_keys! {
    lp_contraction: "length", Some("LP contraction"), "LP shortening at the end, |1-4| at rest minus at the end";
    lp_percent: "fraction", Some("LP percent"), "LP shortening at the end over its resting length, a fraction (0.10 = 10%) despite the paper's row name";
    od_contraction: "length", Some("OD contraction"), "OD shortening |6-5| over the bite";
    od_percent: "fraction", Some("OD percent"), "OD shortening over its resting length, a fraction (0.20 = 20%) despite the paper's row name";
    le_contraction: "length", Some("LE contraction"), "Distance travelled by the LE insertion M (midpoint of 4 and 5) over the bite";
    le_percent: "fraction", Some("LE percent"), "LE contraction over the resting LE length |12-M|, a fraction (0.10 = 10%) despite the paper's row name";
    op_contraction: "length", Some("OP contraction"), "OP shortening |8-5| over the bite (0 when isometric)";
    lp_ma: "1", Some("LP MA"), "LP mechanical advantage |4-5|/|5-3|";
    lp_ema_initial: "1", Some("LP EMA initial"), "LP EMA at step 0 as the paper computes it, MA sin lp_insertion_angle_initial_deg: pharyngomodel mode R1's angle, read with the final LP length, so it depends on lp_shortening (the resting pose's value is lp_ema_geometric_initial); geometric mode MA sin angle(1,4,5) at rest";
    lp_ema_end: "1", Some("LP EMA end"), "LP EMA at the end";
    le_ma: "1", Some("LE MA"), "LE mechanical advantage |M-5|/|5-3|";
    le_ema_initial: "1", Some("LE EMA initial"), "LE EMA at rest, MA sin angle(12,M,5)";
    le_ema_end: "1", Some("LE EMA end"), "LE EMA at the end";
    op_ma: "1", Some("OP MA"), "OP mechanical advantage as published (the LP lever arms |4-5|/|5-3|)";
    op_ema_initial: "1", Some("OP EMA initial"), "OP EMA at rest, MA sin angle(8,5,4)";
    op_ema_end: "1", Some("OP EMA end"), "OP EMA at the end";
    od_ma: "1", Some("OD MA"), "OD mechanical advantage |2-6|/|2-3| (PB3 lever about 2)";
    od_ema_initial: "1", Some("OD EMA initial"), "OD EMA at rest, -MA sin angle(2,6,5)";
    od_ema_end: "1", Some("OD EMA end"), "OD EMA at the end";
    gape_initial: "length", Some("Gape Initial"), "Gape at rest: distance from 7 to the line 8-10";
    gape_closed: "length", Some("Gape Closed"), "Gape at the end";
    gape_change: "length", Some("Gape Change"), "Gape at rest minus at the end";
    bite_vector_distance: "length", Some("Bite Vector Distance"), "Distance travelled by the tooth 7";
    bite_vector_angle_deg: "deg", Some("Bite Vector Angle"), "Angle of the tooth's path from down (perpendicular to 1->12), positive mediad";
    eb4_rotation_deg: "deg", Some("EB4 rotation"), "Change of the LP-EB4 angle angle(1,4,5) over the bite";
    pb3_rotation_deg: "deg", Some("PB3 rotation"), "Rotation of PB3 (2->3) about 2 over the bite";
    kt: "1", Some("KT"), "PB3 rotation over EB4 rotation";
    force_in: "N", Some("ForceIn"), "Total muscle input force";
    bite_force_lever: "N", Some("BFLev"), "Lever bite force of the four muscles at the end";
    bite_force_linkage: "N", Some("BFLink"), "Linkage bite force of the four muscles at the end";
    bite_force_total: "N", Some("BFTotal"), "Lever plus linkage bite force at the end";
    torque_lp_initial: "N", Some("Tq LP1"), "Tq LP1 as published: F |sin alpha_LP| at step 0, the LP force component across the inlever 4-5, a force in N and not a moment (the moment about 5 is this times |4-5|); alpha_LP is lp_insertion_angle_initial_deg: pharyngomodel mode R1's angle (depends on lp_shortening, see torque_lp_geometric_initial), geometric mode angle(1,4,5) at rest";
    torque_lp_end: "N", Some("Tq LP2"), "Tq LP2: F |sin angle(1,4,5)| at the end, a force in N (not a moment)";
    torque_le_initial: "N", Some("Tq LE1"), "Tq LE1 as published: F |sin angle(12,M,5)| at rest, the LE force component across the inlever, a force in N (not a moment)";
    torque_le_end: "N", Some("Tq LE2"), "Tq LE2: F |sin alpha_LE| at the end (pharyngomodel: rest angle plus the drift; geometric: measured), a force in N";
    torque_od_initial: "N", Some("Tq OD1"), "Tq OD1 as published: F |sin angle(2,6,5)| at rest, the OD force component across the PB3 lever 2-6, a force in N (not a moment)";
    torque_od_end: "N", Some("Tq OD2"), "Tq OD2: F |sin angle(2,6,5)| at the end, a force in N";
    torque_op_initial: "N", Some("Tq OP1"), "Tq OP1 as published: F |sin angle(8,5,4)| at rest, a force in N (not a moment)";
    torque_op_end: "N", Some("Tq OP2"), "Tq OP2: F |sin alpha_OP| at the end (pharyngomodel: rest angle plus the drift; geometric: measured), a force in N";
    bite_force_lever_lp_initial: "N", Some("BFLevLP1"), "LP lever bite force at step 0 with the LP angle of lp_insertion_angle_initial_deg (pharyngomodel: R1's, depends on lp_shortening; see bite_force_lever_lp_geometric_initial)";
    bite_force_lever_lp_end: "N", Some("BFLevLP2"), "LP lever bite force at the end";
    bite_force_lever_le_initial: "N", Some("BFLevLE1"), "LE lever bite force at rest";
    bite_force_lever_le_end: "N", Some("BFLevLE2"), "LE lever bite force at the end";
    bite_force_lever_od_initial: "N", Some("BFLevOD1"), "OD lever bite force at rest";
    bite_force_lever_od_end: "N", Some("BFLevOD2"), "OD lever bite force at the end";
    bite_force_lever_op_initial: "N", Some("BFLevOP1"), "OP lever bite force at rest";
    bite_force_lever_op_end: "N", Some("BFLevOP2"), "OP lever bite force at the end";
    bite_force_linkage_lp_initial: "N", Some("BFLinkLP1"), "LP linkage bite force at step 0 with the LP angle of lp_insertion_angle_initial_deg (pharyngomodel: R1's, depends on lp_shortening; see bite_force_linkage_lp_geometric_initial)";
    bite_force_linkage_lp_end: "N", Some("BFLinkLP2"), "LP linkage bite force at the end";
    bite_force_linkage_le_initial: "N", Some("BFLinkLE1"), "LE linkage bite force at rest";
    bite_force_linkage_le_end: "N", Some("BFLinkLE2"), "LE linkage bite force at the end";
    bite_force_linkage_od_initial: "N", Some("BFLinkOD1"), "OD linkage bite force at rest";
    bite_force_linkage_od_end: "N", Some("BFLinkOD2"), "OD linkage bite force at the end";
    bite_force_linkage_op_initial: "N", Some("BFLinkOP1"), "OP linkage bite force at rest";
    bite_force_linkage_op_end: "N", Some("BFLinkOP2"), "OP linkage bite force at the end";
    lp_rotation_deg: "deg", Some("LP rotation"), "Rotation of the LP line 1->4 about 1 over the bite";
    eb4_absolute_rotation_deg: "deg", None, "Rotation of the EB4 body (5->3) over the bite";
    kt_pb3_lp: "1", Some("KT PB3/LP"), "PB3 rotation over LP rotation";
    le_length_change: "length", None, "True LE shortening |12-M| over the bite";
    bite_force_static_lp: "N", None, "Companion (not the paper's decomposition): LP bite force at 7 toward the CB5 line by virtual work, at the end";
    bite_force_static_le: "N", None, "Companion: LE bite force at 7 by virtual work, at the end";
    bite_force_static_od: "N", None, "Companion: OD bite force at 7 by virtual work, at the end";
    bite_force_static_op: "N", None, "Companion: OP bite force at 7 by virtual work, at the end (zero: a fixed-length strut)";
    bite_force_static_total: "N", None, "Companion: total bite force at 7 by virtual work, at the end";
    bite_force_static_total_initial: "N", None, "Companion: total bite force at 7 by virtual work, at rest";
    lp_insertion_angle_initial_deg: "deg", None, "LP insertion angle the forces use at step 0 (pharyngomodel: law of cosines in 1-4-3 with the final LP length, so it depends on lp_shortening; geometric: angle(1,4,5) at rest, = lp_insertion_angle_geometric_initial_deg)";
    lp_insertion_angle_end_deg: "deg", None, "LP insertion angle the forces use at the end (angle(1,4,5) in both modes)";
    le_insertion_angle_initial_deg: "deg", None, "LE insertion angle the forces use at rest (angle(12,M,5))";
    le_insertion_angle_end_deg: "deg", None, "LE insertion angle the forces use at the end (pharyngomodel: rest value plus the drift)";
    op_insertion_angle_initial_deg: "deg", None, "OP insertion angle the forces use at rest (angle(8,5,4))";
    op_insertion_angle_end_deg: "deg", None, "OP insertion angle the forces use at the end (pharyngomodel: rest value plus the drift)";
    op_outlever_angle_initial_deg: "deg", None, "OP-outlever angle beta_OP the forces use at rest (angle(8,5,3))";
    op_outlever_angle_end_deg: "deg", None, "OP-outlever angle beta_OP the forces use at the end (pharyngomodel: rest value minus the drift)";
    insertion_angle_drift_deg: "deg", None, "Drift D of the bookkeeping at the end: LP insertion angle at the end minus its initial (program) value; 0 when geometric";
    lp_insertion_angle_geometric_initial_deg: "deg", None, "LP insertion angle angle(1,4,5) measured at rest";
    lp_insertion_angle_geometric_end_deg: "deg", None, "LP insertion angle angle(1,4,5) measured at the end";
    le_insertion_angle_geometric_initial_deg: "deg", None, "LE insertion angle angle(12,M,5) measured at rest";
    le_insertion_angle_geometric_end_deg: "deg", None, "LE insertion angle angle(12,M,5) measured at the end";
    op_insertion_angle_geometric_initial_deg: "deg", None, "OP insertion angle angle(8,5,4) measured at rest";
    op_insertion_angle_geometric_end_deg: "deg", None, "OP insertion angle angle(8,5,4) measured at the end";
    op_outlever_angle_geometric_initial_deg: "deg", None, "OP-outlever angle beta_OP = angle(8,5,3) measured at rest";
    op_outlever_angle_geometric_end_deg: "deg", None, "OP-outlever angle beta_OP = angle(8,5,3) measured at the end";
    lp_ema_geometric_initial: "1", None, "LP EMA of the resting pose, MA sin angle(1,4,5) measured at rest, in both modes (lp_ema_initial in geometric mode; independent of lp_shortening)";
    torque_lp_geometric_initial: "N", None, "Tq LP of the resting pose: F |sin angle(1,4,5)| measured at rest, in both modes (a force in N, see torque_lp_initial)";
    bite_force_lever_lp_geometric_initial: "N", None, "LP lever bite force of the resting pose, with angle(1,4,5) measured at rest, in both modes";
    bite_force_linkage_lp_geometric_initial: "N", None, "LP linkage bite force of the resting pose, with angle(1,4,5) measured at rest, in both modes";
    joint_force_op_origin_initial: "N", None, "Joint reaction force at 8 (CB5 on OP, the OP origin), at rest, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_op_origin_direction_initial_deg: "deg", None, "Direction of the joint force at 8 (CB5 on OP, the OP origin), at rest: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_op_origin_end: "N", None, "Joint reaction force at 8 (CB5 on OP, the OP origin), at the end, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_op_origin_direction_end_deg: "deg", None, "Direction of the joint force at 8 (CB5 on OP, the OP origin), at the end: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_eb4_fulcrum_initial: "N", None, "Joint reaction force at 5 (OP on EB4, the fulcrum: the OP strut force), at rest, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_eb4_fulcrum_direction_initial_deg: "deg", None, "Direction of the joint force at 5 (OP on EB4, the fulcrum: the OP strut force), at rest: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_eb4_fulcrum_end: "N", None, "Joint reaction force at 5 (OP on EB4, the fulcrum: the OP strut force), at the end, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_eb4_fulcrum_direction_end_deg: "deg", None, "Direction of the joint force at 5 (OP on EB4, the fulcrum: the OP strut force), at the end: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_eb4_pb3_joint_initial: "N", None, "Joint reaction force at 3 (EB4 on PB3), at rest, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_eb4_pb3_joint_direction_initial_deg: "deg", None, "Direction of the joint force at 3 (EB4 on PB3), at rest: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_eb4_pb3_joint_end: "N", None, "Joint reaction force at 3 (EB4 on PB3), at the end, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_eb4_pb3_joint_direction_end_deg: "deg", None, "Direction of the joint force at 3 (EB4 on PB3), at the end: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_pb3_anterior_tip_initial: "N", None, "Joint reaction force at 2 (skull on PB3, its pivot), at rest, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_pb3_anterior_tip_direction_initial_deg: "deg", None, "Direction of the joint force at 2 (skull on PB3, its pivot), at rest: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_force_pb3_anterior_tip_end: "N", None, "Joint reaction force at 2 (skull on PB3, its pivot), at the end, magnitude (joint_reactions = ends or steps; by the statics of LP, LE and OD holding the linkage against the bite at 7)";
    joint_force_pb3_anterior_tip_direction_end_deg: "deg", None, "Direction of the joint force at 2 (skull on PB3, its pivot), at the end: degrees from the fixed line 8->2, positive toward the side of the tooth 7 at rest (joint_reactions = ends or steps)";
    joint_reaction_bite_force_initial: "N", None, "Bite force at 7 along the closing direction from the joint statics at rest (joint_reactions = ends or steps; equals bite_force_static_lp + _le + _od by virtual work)";
    joint_reaction_bite_force_end: "N", None, "Bite force at 7 from the joint statics at the end (joint_reactions = ends or steps; equals bite_force_static_lp + _le + _od)";
    lp_length: "length", None, "LP length |1-4| at rest: the muscle whose shortening drives the bite";
    op_length: "length", None, "OP length |8-5| at rest: the isometric strut, the link of the model's four-bar 8-5-3-2 from CB5 to the EB4 fulcrum";
    eb4_arm_length: "length", None, "EB4 arm |5-3| at rest: from the fulcrum 5 to the PB3 joint 3, the four-bar's coupler";
    pb3_length: "length", None, "PB3 link |3-2| at rest: from the EB4 joint 3 to the skull articulation 2, the four-bar's output";
    fixed_length: "length", None, "Fixed link |2-8| at rest: skull articulation 2 to the OP origin 8 on CB5, both held fixed";
    diagonal: "length", None, "Diagonal |5-2| of the four-bar at rest: the EB4 fulcrum to the PB3 pivot";
    @labels
    insertion_angles: "The insertion-angle bookkeeping of the paper-compatible forces: pharyngomodel or geometric (the parameter)";
    occlusion: "Present when the tooth 7 crosses the CB5 line 8-10 during the bite: the step where it does";
}

impl Summary {
    /// Every joint-reaction key absent (NaN), the other fields zero: the base of
    /// [`summarize`], which fills the rest.
    const ABSENT_REACTIONS: Summary = {
        let mut s = Summary::ZERO;
        s.joint_force_op_origin_initial = f64::NAN;
        s.joint_force_op_origin_direction_initial_deg = f64::NAN;
        s.joint_force_op_origin_end = f64::NAN;
        s.joint_force_op_origin_direction_end_deg = f64::NAN;
        s.joint_force_eb4_fulcrum_initial = f64::NAN;
        s.joint_force_eb4_fulcrum_direction_initial_deg = f64::NAN;
        s.joint_force_eb4_fulcrum_end = f64::NAN;
        s.joint_force_eb4_fulcrum_direction_end_deg = f64::NAN;
        s.joint_force_eb4_pb3_joint_initial = f64::NAN;
        s.joint_force_eb4_pb3_joint_direction_initial_deg = f64::NAN;
        s.joint_force_eb4_pb3_joint_end = f64::NAN;
        s.joint_force_eb4_pb3_joint_direction_end_deg = f64::NAN;
        s.joint_force_pb3_anterior_tip_initial = f64::NAN;
        s.joint_force_pb3_anterior_tip_direction_initial_deg = f64::NAN;
        s.joint_force_pb3_anterior_tip_end = f64::NAN;
        s.joint_force_pb3_anterior_tip_direction_end_deg = f64::NAN;
        s.joint_reaction_bite_force_initial = f64::NAN;
        s.joint_reaction_bite_force_end = f64::NAN;
        s
    };

    /// Sets the joint-reaction keys from the reactions at rest and at the end.
    pub fn set_reactions(&mut self, rest: Reactions, end: Reactions) {
        self.joint_force_op_origin_initial = rest.magnitude[0];
        self.joint_force_op_origin_direction_initial_deg = rest.direction_deg[0];
        self.joint_force_op_origin_end = end.magnitude[0];
        self.joint_force_op_origin_direction_end_deg = end.direction_deg[0];
        self.joint_force_eb4_fulcrum_initial = rest.magnitude[1];
        self.joint_force_eb4_fulcrum_direction_initial_deg = rest.direction_deg[1];
        self.joint_force_eb4_fulcrum_end = end.magnitude[1];
        self.joint_force_eb4_fulcrum_direction_end_deg = end.direction_deg[1];
        self.joint_force_eb4_pb3_joint_initial = rest.magnitude[2];
        self.joint_force_eb4_pb3_joint_direction_initial_deg = rest.direction_deg[2];
        self.joint_force_eb4_pb3_joint_end = end.magnitude[2];
        self.joint_force_eb4_pb3_joint_direction_end_deg = end.direction_deg[2];
        self.joint_force_pb3_anterior_tip_initial = rest.magnitude[3];
        self.joint_force_pb3_anterior_tip_direction_initial_deg = rest.direction_deg[3];
        self.joint_force_pb3_anterior_tip_end = end.magnitude[3];
        self.joint_force_pb3_anterior_tip_direction_end_deg = end.direction_deg[3];
        self.joint_reaction_bite_force_initial = rest.bite;
        self.joint_reaction_bite_force_end = end.bite;
    }
}

impl Summary {
    /// Sets the link lengths at rest from the resting landmarks (Table 2 numbering).
    fn set_link_lengths(&mut self, lm: &crate::landmarks::Landmarks) {
        use crate::landmarks::*;
        let d = |a, b| (lm.at(a) - lm.at(b)).norm();
        self.lp_length = d(LP_ORIGIN, LP_INSERTION);
        self.op_length = d(OP_ORIGIN, EB4_FULCRUM);
        self.eb4_arm_length = d(EB4_FULCRUM, EB4_PB3_JOINT);
        self.pb3_length = d(EB4_PB3_JOINT, PB3_ANTERIOR_TIP);
        self.fixed_length = d(PB3_ANTERIOR_TIP, OP_ORIGIN);
        self.diagonal = d(EB4_FULCRUM, PB3_ANTERIOR_TIP);
    }
}

/// The summary from the first (rest) and last step, with the link lengths of the resting
/// `landmarks`.
pub fn summarize(
    first: &StepValues,
    last: &StepValues,
    ma: &MechanicalAdvantages,
    forces: &MuscleForces,
    lp_rest: f64,
    rest_geometric: &PaperForces,
    landmarks: &crate::landmarks::Landmarks,
) -> Summary {
    let (s, e) = (first, last);
    let mut summary = Summary {
        lp_contraction: e.lp_contraction,
        lp_percent: e.lp_contraction / lp_rest,
        od_contraction: e.od_contraction,
        od_percent: e.od_percent,
        le_contraction: e.le_contraction,
        le_percent: e.le_percent,
        op_contraction: e.op_contraction,
        lp_ma: ma.lp,
        lp_ema_initial: s.lp_ema,
        lp_ema_end: e.lp_ema,
        le_ma: ma.le,
        le_ema_initial: s.le_ema,
        le_ema_end: e.le_ema,
        op_ma: ma.op,
        op_ema_initial: s.op_ema,
        op_ema_end: e.op_ema,
        od_ma: ma.od,
        od_ema_initial: s.od_ema,
        od_ema_end: e.od_ema,
        gape_initial: s.gape,
        gape_closed: e.gape,
        gape_change: e.gape_change,
        bite_vector_distance: e.bite_vector_distance,
        bite_vector_angle_deg: e.bite_vector_angle_deg,
        eb4_rotation_deg: e.eb4_rotation_deg,
        pb3_rotation_deg: e.pb3_rotation_deg,
        kt: e.kt,
        force_in: forces.total(),
        bite_force_lever: e.bite_force_lever,
        bite_force_linkage: e.bite_force_linkage,
        bite_force_total: e.bite_force_total,
        torque_lp_initial: s.torque_lp,
        torque_lp_end: e.torque_lp,
        torque_le_initial: s.torque_le,
        torque_le_end: e.torque_le,
        torque_od_initial: s.torque_od,
        torque_od_end: e.torque_od,
        torque_op_initial: s.torque_op,
        torque_op_end: e.torque_op,
        bite_force_lever_lp_initial: s.bite_force_lever_lp,
        bite_force_lever_lp_end: e.bite_force_lever_lp,
        bite_force_lever_le_initial: s.bite_force_lever_le,
        bite_force_lever_le_end: e.bite_force_lever_le,
        bite_force_lever_od_initial: s.bite_force_lever_od,
        bite_force_lever_od_end: e.bite_force_lever_od,
        bite_force_lever_op_initial: s.bite_force_lever_op,
        bite_force_lever_op_end: e.bite_force_lever_op,
        bite_force_linkage_lp_initial: s.bite_force_linkage_lp,
        bite_force_linkage_lp_end: e.bite_force_linkage_lp,
        bite_force_linkage_le_initial: s.bite_force_linkage_le,
        bite_force_linkage_le_end: e.bite_force_linkage_le,
        bite_force_linkage_od_initial: s.bite_force_linkage_od,
        bite_force_linkage_od_end: e.bite_force_linkage_od,
        bite_force_linkage_op_initial: s.bite_force_linkage_op,
        bite_force_linkage_op_end: e.bite_force_linkage_op,
        lp_rotation_deg: e.lp_rotation_deg,
        eb4_absolute_rotation_deg: e.eb4_absolute_rotation_deg,
        kt_pb3_lp: e.kt_pb3_lp,
        le_length_change: e.le_length_change,
        bite_force_static_lp: e.bite_force_static_lp,
        bite_force_static_le: e.bite_force_static_le,
        bite_force_static_od: e.bite_force_static_od,
        bite_force_static_op: e.bite_force_static_op,
        bite_force_static_total: e.bite_force_static_total,
        bite_force_static_total_initial: s.bite_force_static_total,
        lp_insertion_angle_initial_deg: s.lp_insertion_angle_deg,
        lp_insertion_angle_end_deg: e.lp_insertion_angle_deg,
        le_insertion_angle_initial_deg: s.le_insertion_angle_deg,
        le_insertion_angle_end_deg: e.le_insertion_angle_deg,
        op_insertion_angle_initial_deg: s.op_insertion_angle_deg,
        op_insertion_angle_end_deg: e.op_insertion_angle_deg,
        op_outlever_angle_initial_deg: s.op_outlever_angle_deg,
        op_outlever_angle_end_deg: e.op_outlever_angle_deg,
        insertion_angle_drift_deg: e.insertion_angle_drift_deg,
        lp_insertion_angle_geometric_initial_deg: s.lp_eb4_angle_deg,
        lp_insertion_angle_geometric_end_deg: e.lp_eb4_angle_deg,
        le_insertion_angle_geometric_initial_deg: s.le_eb4_angle_deg,
        le_insertion_angle_geometric_end_deg: e.le_eb4_angle_deg,
        op_insertion_angle_geometric_initial_deg: s.op_eb4_angle_deg,
        op_insertion_angle_geometric_end_deg: e.op_eb4_angle_deg,
        op_outlever_angle_geometric_initial_deg: s.op_outlever_angle_geometric_deg,
        op_outlever_angle_geometric_end_deg: e.op_outlever_angle_geometric_deg,
        lp_ema_geometric_initial: rest_geometric.ema.lp,
        torque_lp_geometric_initial: rest_geometric.torque.lp,
        bite_force_lever_lp_geometric_initial: rest_geometric.lever.lp,
        bite_force_linkage_lp_geometric_initial: rest_geometric.linkage.lp,
        ..Summary::ABSENT_REACTIONS
    };
    summary.set_link_lengths(landmarks);
    summary
}
