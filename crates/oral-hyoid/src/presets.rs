//! The oral jaw, opercular and hyoid four-bars of the literature: fixed declarations of the
//! same engine a user's `[linkage]` table configures ([`crate::UserFourBar`]).

use std::collections::BTreeMap;
use std::sync::LazyLock;

use linkage_core::mechanism::{
    LandmarkDef, Mechanism, MechanismError, ParamValue, ParameterAlias, ParameterDef, Quantity,
    QuantityAlias, Specimen,
};
use linkage_core::report::Report;

use crate::user::UserFourBar;

/// A declaration table from `(key, value)` pairs; lists are given as `|`-separated text.
fn declaration(entries: &[(&str, &str)]) -> BTreeMap<String, ParamValue> {
    entries
        .iter()
        .map(|(k, v)| {
            let value = if let Some(items) = v.strip_prefix('[') {
                ParamValue::List(
                    items
                        .split('|')
                        .map(|s| ParamValue::Text(s.trim().to_owned()))
                        .collect(),
                )
            } else if let Ok(x) = v.parse::<f64>() {
                ParamValue::Number(x)
            } else {
                ParamValue::Text((*v).to_owned())
            };
            ((*k).to_owned(), value)
        })
        .collect()
}

macro_rules! preset {
    ($(#[$doc:meta])* $name:ident, $id:literal, $description:expr, $entries:expr) => {
        preset!($(#[$doc])* $name, $id, $description, $entries, |e| e);
    };
    ($(#[$doc:meta])* $name:ident, $id:literal, $description:expr, $entries:expr, $finish:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct $name;

        impl $name {
            /// Registry id.
            pub const ID: &'static str = $id;

            fn engine(&self) -> &'static UserFourBar {
                static ENGINE: LazyLock<UserFourBar> = LazyLock::new(|| {
                    let finish: fn(UserFourBar) -> UserFourBar = $finish;
                    finish(UserFourBar::preset($id, $description, &declaration($entries)))
                });
                &ENGINE
            }

            /// The `[linkage]` table this preset is (a user can start from it).
            pub fn declaration() -> BTreeMap<String, ParamValue> {
                declaration($entries)
            }
        }

        impl Mechanism for $name {
            fn id(&self) -> &str {
                $id
            }
            fn description(&self) -> &str {
                $description
            }
            fn landmarks(&self) -> &[LandmarkDef] {
                self.engine().landmarks()
            }
            fn parameters(&self) -> &[ParameterDef] {
                self.engine().parameters()
            }
            fn parameter_aliases(&self) -> &[ParameterAlias] {
                self.engine().parameter_aliases()
            }
            fn summary_aliases(&self) -> &[QuantityAlias] {
                self.engine().summary_aliases()
            }
            fn summary_quantities(&self) -> &[Quantity] {
                self.engine().summary_quantities()
            }
            fn reported_quantities(&self, set: &Specimen) -> std::borrow::Cow<'_, [Quantity]> {
                self.engine().reported_quantities(set)
            }
            fn step_quantities(&self) -> &[Quantity] {
                self.engine().step_quantities()
            }
            fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
                self.engine().simulate(specimen)
            }
            fn rest(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
                self.engine().rest(specimen)
            }
            fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
                self.engine().summarize(specimen)
            }
            fn summarize_into(
                &self,
                specimen: &Specimen,
                report: &mut Report,
            ) -> Result<(), MechanismError> {
                self.engine().summarize_into(specimen, report)
            }
        }
    };
}

const ORAL: &[(&str, &str)] = &[
    ("name", "oral jaw four-bar"),
    (
        "joints",
        "[quadrate_articular|lower_jaw_maxilla|maxilla_nasal|nasal_neurocranium",
    ),
    (
        "joint_meanings",
        "[Quadrate–articular joint, the jaw joint (input pivot)\
         |Lower jaw–maxilla connection at the coronoid process / premaxilla junction\
         |Maxilla–nasal joint\
         |Nasal–neurocranium joint, the base of the nasal (output pivot)",
    ),
    ("links", "[lower_jaw|maxilla|nasal|neurocranium"),
    ("opening", "input_away_from_ground"),
    ("driver", "rotation"),
    ("input_rotation_deg", "30"),
    ("report", "[maxilla|nasal"),
    ("kt_sign", "magnitude"),
    ("report_as", "[maxillary|nasal"),
];

preset!(
    /// The oral jaw four-bar of Westneat (1990, J. Morphol. 205:269–295; 1994, Zoomorphology
    /// 114:103–118) as used in comparative studies of labrids (Wainwright et al. 2004,
    /// Biol. J. Linn. Soc. 82:1–25). The lower jaw is the input, grounded at the
    /// quadrate–articular joint; the nasal is grounded at its base on the neurocranium; the
    /// maxilla is the floating link; the neurocranium/suspensorium is the fixed link.
    ///
    /// Input: `input_rotation_deg` (default 30°) of lower-jaw depression from the closed
    /// mouth, i.e. the rotation that widens the angle between the fixed link and the lower
    /// jaw at the quadrate–articular joint, whichever way the fish faces. Outputs: maxillary
    /// KT (`kt`, `maxillary_kt`: maxillary rotation / lower-jaw rotation) and nasal KT
    /// (`nasal_kt`), finite over the motion and instantaneous at its start and end. KT values
    /// are magnitudes, as published; the signed rotations (`maxilla_rotation_deg`,
    /// `nasal_rotation_deg`, positive in the sense of jaw depression) keep the direction.
    OralJaw,
    "oral",
    "Oral jaw four-bar (Westneat 1990 J Morphol 205:269; Westneat 1994; Wainwright et al. 2004): \
lower jaw (input, about the quadrate–articular joint), maxilla (coupler), nasal (output, about the \
nasal–neurocranium joint), neurocranium (fixed). input_rotation_deg = lower-jaw depression from the \
closed mouth (the rotation widening the fixed-link–lower-jaw angle, so left- and right-facing \
specimens agree). kt = maxillary_kt = |maxilla rotation / lower-jaw rotation| (a magnitude, as published; \
maxilla_rotation_deg keeps the sign: negative when the maxilla turns against the jaw); nasal_kt likewise. Landmarks optional when ground/input/coupler/output_length and \
diagonal or input_angle_deg are given.",
    ORAL
);

const OPERCULAR: &[(&str, &str)] = &[
    ("name", "opercular four-bar"),
    (
        "joints",
        "[opercle_hyomandibula|opercle_interopercle|interopercle_retroarticular|quadrate_articular",
    ),
    (
        "joint_meanings",
        "[Opercle–hyomandibula articulation (input pivot)\
         |Opercle–interopercle connection\
         |Interopercle–retroarticular connection (interoperculo-mandibular ligament)\
         |Quadrate–articular joint (output pivot)",
    ),
    ("links", "[opercle|interopercle|lower_jaw|suspensorium"),
    ("opening", "output_toward_ground"),
    ("driver", "rotation"),
    ("input_rotation_deg", "5"),
    ("report", "[lower_jaw"),
    ("kt_sign", "magnitude"),
    ("report_as", "[opercular"),
];

preset!(
    /// The opercular four-bar (Anker 1974, Trans. Zool. Soc. Lond. 32:311–416; Westneat
    /// 1990): the opercle (input) rotates about its articulation with the hyomandibula and,
    /// through the interopercle and the interoperculo-mandibular ligament (coupler), pulls the
    /// retroarticular process of the lower jaw (output) about the quadrate–articular joint;
    /// the suspensorium is the fixed link.
    ///
    /// Input: `input_rotation_deg` of opercular rotation, default 5° (a convention, no source found;
    /// 10° is also common: set it). Its sense is the one that depresses the lower jaw (the
    /// retroarticular process swings toward the suspensorium). Output: opercular KT (`kt`,
    /// `opercular_kt`: lower-jaw rotation / opercle rotation, a magnitude).
    Opercular,
    "opercular",
    "Opercular four-bar (Anker 1974; Westneat 1990): opercle (input, about the \
opercle–hyomandibula joint), interopercle and interoperculo-mandibular ligament (coupler), lower jaw \
(output, about the quadrate–articular joint, via the retroarticular process), suspensorium (fixed). \
input_rotation_deg = opercular rotation, default 5° (10° also in use), in the sense that depresses \
the lower jaw. kt = opercular_kt = |lower-jaw rotation / opercle rotation| (a magnitude, as published). Landmarks optional when link \
lengths are given.",
    OPERCULAR
);

const HYOID: &[(&str, &str)] = &[
    ("name", "hyoid four-bar"),
    (
        "joints",
        "[craniovertebral|interhyal|hyoid_sternohyoideus|sternohyoideus_cleithrum",
    ),
    (
        "joint_meanings",
        "[Craniovertebral joint, where the neurocranium rotates on the body (input pivot)\
         |Interhyal: hyoid–suspensorium articulation\
         |Insertion of the sternohyoideus on the hyoid (urohyal)\
         |Origin of the sternohyoideus on the cleithrum (output pivot)",
    ),
    (
        "links",
        "[neurocranium|hyoid|sternohyoideus|pectoral_girdle",
    ),
    ("opening", "input_away_from_ground"),
    ("driver", "output_link"),
    ("shortening_parameter", "sternohyoideus_shortening"),
    ("shortening", "0"),
    ("input_rotation_deg", "10"),
    ("report", "[hyoid|sternohyoideus"),
    ("kt_sign", "magnitude"),
    ("report_as", "[hyoid|sternohyoideus"),
];

preset!(
    /// The hyoid four-bar (Muller 1987, J. Theor. Biol. 126:343–368; Westneat 1990): the
    /// neurocranium with the suspensorium (input) rotates about the craniovertebral joint; the
    /// hyoid (coupler) hangs from the suspensorium at the interhyal; the sternohyoideus
    /// (output) runs from the hyoid to its origin on the cleithrum; the pectoral girdle is the
    /// fixed link.
    ///
    /// Drivers: neurocranial elevation (`input_rotation_deg`, default 10°, in the sense that
    /// widens the angle between the pectoral girdle and the neurocranial link) and/or
    /// sternohyoideus shortening (`sternohyoideus_shortening`, a fraction of its resting
    /// length, default 0: the muscle is then a rigid link). Outputs: hyoid rotation
    /// (`hyoid_rotation_deg`) and hyoid KT (`kt`, `hyoid_kt`: hyoid rotation / neurocranial
    /// rotation, a magnitude; absent when the neurocranium does not rotate). The hyoid
    /// rotation is measured relative to the neurocranium and suspensorium by default
    /// (`hyoid_kt_frame = "neurocranium"`), or relative to the fixed pectoral girdle
    /// (`"pectoral_girdle"`); see `docs/oral-hyoid.md` for the sources.
    Hyoid,
    "hyoid",
    "Hyoid four-bar (Muller 1987; Westneat 1990): neurocranium (input, about the craniovertebral \
joint), hyoid (coupler, from the interhyal to the sternohyoideus insertion), sternohyoideus (output, \
about its origin on the cleithrum), pectoral girdle (fixed). Drivers: input_rotation_deg = neurocranial \
elevation (default 10°, the sense widening the girdle–neurocranium angle) and/or \
sternohyoideus_shortening (fraction, default 0; the muscle's length changes over the motion). \
kt = hyoid_kt = |hyoid rotation / neurocranial rotation| (a magnitude; absent without neurocranial rotation), \
the hyoid rotation measured relative to the neurocranium and suspensorium by default (hyoid_kt_frame = \
\"pectoral_girdle\": relative to the fixed girdle). Landmarks optional when link lengths are given.",
    HYOID,
    |e| e.with_frame(hyoid_frame(), HYOID_FRAME_MEANING)
);

/// Parameter key of the hyoid KT frame.
pub const HYOID_KT_FRAME: &str = "hyoid_kt_frame";

const HYOID_FRAME_MEANING: &str = "Frame of the hyoid rotation and hyoid KT: \"neurocranium\" (default: the \
hyoid's rotation relative to the neurocranium and suspensorium, from which it hangs at the interhyal: \
the depression of the mouth floor against the head, Muller 1987; the frame whose magnitudes match \
the labrid hyoid KTs of 2 to over 3, Westneat 1994) or \"pectoral_girdle\" (relative to the fixed \
pectoral girdle of the four-bar; smaller by about 1)";

fn hyoid_frame() -> crate::model::FrameChoice {
    use linkage_core::fourbar::Link;
    use std::borrow::Cow::Borrowed;
    crate::model::FrameChoice {
        parameter: Borrowed(HYOID_KT_FRAME),
        link: Link::Coupler,
        options: vec![
            (
                Borrowed("neurocranium"),
                Link::Input,
                Borrowed("neurocranium and suspensorium (the input link)"),
            ),
            (
                Borrowed("pectoral_girdle"),
                Link::Ground,
                Borrowed("pectoral girdle (the fixed link)"),
            ),
        ],
    }
}
