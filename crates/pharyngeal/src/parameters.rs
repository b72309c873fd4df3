//! The simulation's parameters (PharyngoModel 2.0 defaults: 10% LP shortening in 0.5% steps,
//! isometric OP, 1 N per muscle; insertion angles as PharyngoModel 2.0 kept them).

use std::borrow::Cow;
use std::sync::LazyLock;

use linkage_core::mechanism::{ParamValue, ParameterDef, Specimen, SpecimenError};

use crate::insertion::InsertionAngles;
use crate::reactions::JointReactions;

/// Parameters accepted by [`crate::PharyngealJaw`], with the paper's defaults.
pub static PARAMETERS: LazyLock<[ParameterDef; 9]> = LazyLock::new(|| {
    let [a, b, c, d, e, f, g] = NUMERIC_PARAMETERS;
    [
        a,
        b,
        c,
        d,
        e,
        f,
        g,
        ParameterDef {
            key: Cow::Borrowed("insertion_angles"),
            default: ParamValue::Text(InsertionAngles::default().name().to_owned()),
            unit: Cow::Borrowed(""),
            meaning: Cow::Borrowed(
                "Insertion angles of the paper-compatible forces: \"pharyngomodel\" (PharyngoModel 2.0's \
                 bookkeeping as reconstructed: the initial LP angle read with the final LP length, LE and OP \
                 angles moved by the change of the LP angle) or \"geometric\" (every angle measured on the \
                 linkage at every step)",
            ),
        },
        ParameterDef {
            key: Cow::Borrowed("joint_reactions"),
            default: ParamValue::Text(JointReactions::default().name().to_owned()),
            unit: Cow::Borrowed(""),
            meaning: Cow::Borrowed(
                "Joint reaction forces from the statics (faer): \"none\" (default), \"ends\" (magnitude and \
                 direction at joints 8, 5, 3 and 2 at rest and at the end: summary keys joint_force_*; each \
                 of the two statics solves costs about a quarter of a whole bite) or \"steps\" (as \"ends\", \
                 and in every step row: step keys joint_force_<joint>, joint_force_<joint>_direction_deg and \
                 joint_reaction_bite_force; one solve per step, about ten times the instructions of a bite)",
            ),
        },
    ]
});

const NUMERIC_PARAMETERS: [ParameterDef; 7] = [
    ParameterDef::number(
        "lp_shortening",
        0.10,
        "fraction",
        "Total LP shortening, as a fraction of its resting length |1-4| (paper: 10%)",
    ),
    ParameterDef::number(
        "lp_step",
        0.005,
        "fraction",
        "LP shortening per step, as a fraction of resting length, not compounded (paper: 0.5%)",
    ),
    ParameterDef::number(
        "op_shortening",
        0.0,
        "fraction",
        "Total OP shortening over the bite, as a fraction of its resting length |8-5|, in proportion to the LP (paper: 0, isometric)",
    ),
    ParameterDef::number(
        "force_lp",
        1.0,
        "N",
        "Contraction force of the levator posterior (LP)",
    ),
    ParameterDef::number(
        "force_le",
        1.0,
        "N",
        "Contraction force of the levator externus 3/4 (LE)",
    ),
    ParameterDef::number(
        "force_od",
        1.0,
        "N",
        "Contraction force of the obliquus dorsalis 3 (OD)",
    ),
    ParameterDef::number(
        "force_op",
        1.0,
        "N",
        "Contraction force of the obliquus posterior (OP)",
    ),
];

/// Muscle contraction forces (newtons).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleForces {
    /// Levator posterior.
    pub lp: f64,
    /// Levator externus 3/4.
    pub le: f64,
    /// Obliquus dorsalis 3.
    pub od: f64,
    /// Obliquus posterior.
    pub op: f64,
}

impl MuscleForces {
    /// Total input force (Table 5 "ForceIn").
    pub fn total(&self) -> f64 {
        self.lp + self.le + self.od + self.op
    }
}

/// The validated parameters of one simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiteParameters {
    /// Total LP shortening (fraction of rest length).
    pub lp_shortening: f64,
    /// LP shortening per step (fraction of rest length).
    pub lp_step: f64,
    /// Total OP shortening (fraction of rest length).
    pub op_shortening: f64,
    /// Muscle forces.
    pub forces: MuscleForces,
    /// Insertion angles of the paper-compatible forces.
    pub insertion_angles: InsertionAngles,
    /// Which outputs carry joint reaction forces.
    pub joint_reactions: JointReactions,
}

impl Default for BiteParameters {
    fn default() -> Self {
        Self {
            lp_shortening: 0.10,
            lp_step: 0.005,
            op_shortening: 0.0,
            forces: MuscleForces {
                lp: 1.0,
                le: 1.0,
                od: 1.0,
                op: 1.0,
            },
            insertion_angles: InsertionAngles::default(),
            joint_reactions: JointReactions::default(),
        }
    }
}

fn bad(parameter: &str, reason: &str) -> SpecimenError {
    SpecimenError::BadParameter {
        parameter: parameter.to_owned(),
        reason: reason.to_owned(),
    }
}

impl BiteParameters {
    /// Reads and checks the parameters of a specimen, defaults for absent ones.
    pub fn from_specimen(s: &Specimen) -> Result<Self, SpecimenError> {
        if s.parameters.is_empty() {
            // The defaults, which pass every check below (tested): no lookups to do.
            return Ok(Self::default());
        }
        let d = Self::default();
        let p = Self {
            lp_shortening: s.number_or("lp_shortening", d.lp_shortening)?,
            lp_step: s.number_or("lp_step", d.lp_step)?,
            op_shortening: s.number_or("op_shortening", d.op_shortening)?,
            forces: MuscleForces {
                lp: s.number_or("force_lp", d.forces.lp)?,
                le: s.number_or("force_le", d.forces.le)?,
                od: s.number_or("force_od", d.forces.od)?,
                op: s.number_or("force_op", d.forces.op)?,
            },
            insertion_angles: InsertionAngles::parse(
                s.text_or("insertion_angles", d.insertion_angles.name())?,
            )?,
            joint_reactions: JointReactions::parse(
                s.text_or("joint_reactions", d.joint_reactions.name())?,
            )?,
        };
        if !(0.0..1.0).contains(&p.lp_shortening) {
            return Err(bad(
                "lp_shortening",
                "must be at least 0 and below 1 (a fraction of rest length)",
            ));
        }
        if !(p.lp_step > 0.0 && p.lp_step < 1.0) {
            return Err(bad(
                "lp_step",
                "must be above 0 and below 1 (a fraction of rest length)",
            ));
        }
        if p.step_count() > 100_000 {
            return Err(bad("lp_step", "too small: more than 100000 steps"));
        }
        if !(0.0..1.0).contains(&p.op_shortening) {
            return Err(bad(
                "op_shortening",
                "must be at least 0 and below 1 (a fraction of rest length)",
            ));
        }
        let f = p.forces;
        for (key, v) in [
            ("force_lp", f.lp),
            ("force_le", f.le),
            ("force_od", f.od),
            ("force_op", f.op),
        ] {
            if v < 0.0 {
                return Err(bad(
                    key,
                    "a muscle force must be at least 0 N (muscles pull)",
                ));
            }
        }
        Ok(p)
    }

    /// Number of shortening steps after the rest position: whole steps of `lp_step`, and one
    /// shorter last step when `lp_shortening` is not a multiple of it.
    pub fn step_count(&self) -> usize {
        let ratio = self.lp_shortening / self.lp_step;
        let whole = (ratio + 1e-9).floor();
        let extra = if ratio - whole > 1e-9 { 1.0 } else { 0.0 };
        (whole + extra) as usize
    }

    /// LP shortening (fraction of rest length) at step `k` (0 = rest).
    pub fn lp_fraction(&self, k: usize) -> f64 {
        (k as f64 * self.lp_step).min(self.lp_shortening)
    }

    /// OP shortening (fraction of rest length) at step `k`: in proportion to the LP.
    pub fn op_fraction(&self, k: usize) -> f64 {
        if self.lp_shortening > 0.0 {
            self.op_shortening * self.lp_fraction(k) / self.lp_shortening
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_twenty_steps() {
        let p = BiteParameters::default();
        assert_eq!(p.step_count(), 20);
        assert!((p.lp_fraction(20) - 0.1).abs() < 1e-15);
        let odd = BiteParameters {
            lp_shortening: 0.012,
            ..p
        };
        assert_eq!(odd.step_count(), 3);
        assert!((odd.lp_fraction(3) - 0.012).abs() < 1e-15);
    }

    #[test]
    fn defaults_pass_the_checks() {
        let d = BiteParameters::default();
        let mut s = Specimen::new("x");
        for (key, v) in [
            ("lp_shortening", d.lp_shortening),
            ("lp_step", d.lp_step),
            ("op_shortening", d.op_shortening),
            ("force_lp", d.forces.lp),
            ("force_le", d.forces.le),
            ("force_od", d.forces.od),
            ("force_op", d.forces.op),
        ] {
            s.parameters.insert(key, ParamValue::Number(v));
        }
        assert_eq!(BiteParameters::from_specimen(&s), Ok(d));
        assert_eq!(BiteParameters::from_specimen(&Specimen::new("y")), Ok(d));
    }

    #[test]
    fn insertion_angles_parameter() {
        let mut s = Specimen::new("x");
        let p = BiteParameters::from_specimen(&s).unwrap();
        assert_eq!(p.insertion_angles, InsertionAngles::PharyngoModel);
        s.parameters
            .insert("insertion_angles", ParamValue::Text("geometric".into()));
        let p = BiteParameters::from_specimen(&s).unwrap();
        assert_eq!(p.insertion_angles, InsertionAngles::Geometric);
        s.parameters
            .insert("insertion_angles", ParamValue::Text("measured".into()));
        let e = BiteParameters::from_specimen(&s).unwrap_err();
        assert!(e.to_string().contains("pharyngomodel"), "{e}");
        assert_eq!(
            PARAMETERS[7].default,
            ParamValue::Text("pharyngomodel".into())
        );
    }
}
