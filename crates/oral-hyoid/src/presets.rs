//! The oral jaw, opercular and hyoid four-bars of the literature: [`Preset`]s, typed
//! declarations of the same engine a user's `[linkage]` table configures
//! ([`crate::UserFourBar`]).

use crate::preset::{
    Driver, Frame, FrameOption, Joint, KtSign, Link, Opening, Preset, PresetSpec, Reported,
};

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
pub static ORAL_JAW: Preset = Preset::new(PresetSpec {
    id: "oral",
    name: "oral jaw four-bar",
    description: "Oral jaw four-bar (Westneat 1990 J Morphol 205:269; Westneat 1994; Wainwright et al. 2004): \
lower jaw (input, about the quadrate–articular joint), maxilla (coupler), nasal (output, about the \
nasal–neurocranium joint), neurocranium (fixed). input_rotation_deg = lower-jaw depression from the \
closed mouth (the rotation widening the fixed-link–lower-jaw angle, so left- and right-facing \
specimens agree). kt = maxillary_kt = |maxilla rotation / lower-jaw rotation| (a magnitude, as published; \
maxilla_rotation_deg keeps the sign: negative when the maxilla turns against the jaw); nasal_kt likewise. Landmarks optional when ground/input/coupler/output_length and \
diagonal or input_angle_deg are given.",
    joints: [
        Joint::new(
            "quadrate_articular",
            "Quadrate–articular joint, the jaw joint (input pivot)",
        ),
        Joint::new(
            "lower_jaw_maxilla",
            "Lower jaw–maxilla connection at the coronoid process / premaxilla junction",
        ),
        Joint::new("maxilla_nasal", "Maxilla–nasal joint"),
        Joint::new(
            "nasal_neurocranium",
            "Nasal–neurocranium joint, the base of the nasal (output pivot)",
        ),
    ],
    links: ["lower_jaw", "maxilla", "nasal", "neurocranium"],
    opening: Opening::InputAwayFromGround,
    driver: Driver::Rotation { default_deg: 30.0 },
    report: &[
        Reported::new(Link::Coupler, "maxillary"),
        Reported::new(Link::Output, "nasal"),
    ],
    points: &[],
    kt: KtSign::Magnitude,
    frame: None,
});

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
pub static OPERCULAR: Preset = Preset::new(PresetSpec {
    id: "opercular",
    name: "opercular four-bar",
    description: "Opercular four-bar (Anker 1974; Westneat 1990): opercle (input, about the \
opercle–hyomandibula joint), interopercle and interoperculo-mandibular ligament (coupler), lower jaw \
(output, about the quadrate–articular joint, via the retroarticular process), suspensorium (fixed). \
input_rotation_deg = opercular rotation, default 5° (10° also in use), in the sense that depresses \
the lower jaw. kt = opercular_kt = |lower-jaw rotation / opercle rotation| (a magnitude, as published). Landmarks optional when link \
lengths are given.",
    joints: [
        Joint::new(
            "opercle_hyomandibula",
            "Opercle–hyomandibula articulation (input pivot)",
        ),
        Joint::new("opercle_interopercle", "Opercle–interopercle connection"),
        Joint::new(
            "interopercle_retroarticular",
            "Interopercle–retroarticular connection (interoperculo-mandibular ligament)",
        ),
        Joint::new(
            "quadrate_articular",
            "Quadrate–articular joint (output pivot)",
        ),
    ],
    links: ["opercle", "interopercle", "lower_jaw", "suspensorium"],
    opening: Opening::OutputTowardGround,
    driver: Driver::Rotation { default_deg: 5.0 },
    report: &[Reported::new(Link::Output, "opercular")],
    points: &[],
    kt: KtSign::Magnitude,
    frame: None,
});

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
pub static HYOID: Preset = Preset::new(PresetSpec {
    id: "hyoid",
    name: "hyoid four-bar",
    description: "Hyoid four-bar (Muller 1987; Westneat 1990): neurocranium (input, about the craniovertebral \
joint), hyoid (coupler, from the interhyal to the sternohyoideus insertion), sternohyoideus (output, \
about its origin on the cleithrum), pectoral girdle (fixed). Drivers: input_rotation_deg = neurocranial \
elevation (default 10°, the sense widening the girdle–neurocranium angle) and/or \
sternohyoideus_shortening (fraction, default 0; the muscle's length changes over the motion). \
kt = hyoid_kt = |hyoid rotation / neurocranial rotation| (a magnitude; absent without neurocranial rotation), \
the hyoid rotation measured relative to the neurocranium and suspensorium by default (hyoid_kt_frame = \
\"pectoral_girdle\": relative to the fixed girdle). Landmarks optional when link lengths are given.",
    joints: [
        Joint::new(
            "craniovertebral",
            "Craniovertebral joint, where the neurocranium rotates on the body (input pivot)",
        ),
        Joint::new("interhyal", "Interhyal: hyoid–suspensorium articulation"),
        Joint::new(
            "hyoid_sternohyoideus",
            "Insertion of the sternohyoideus on the hyoid (urohyal)",
        ),
        Joint::new(
            "sternohyoideus_cleithrum",
            "Origin of the sternohyoideus on the cleithrum (output pivot)",
        ),
    ],
    links: ["neurocranium", "hyoid", "sternohyoideus", "pectoral_girdle"],
    opening: Opening::InputAwayFromGround,
    driver: Driver::OutputLink {
        parameter: "sternohyoideus_shortening",
        default: 0.0,
        rotation_deg: 10.0,
    },
    report: &[
        Reported::new(Link::Coupler, "hyoid"),
        Reported::new(Link::Output, "sternohyoideus"),
    ],
    points: &[],
    kt: KtSign::Magnitude,
    frame: Some(Frame {
        parameter: HYOID_KT_FRAME,
        link: Link::Coupler,
        meaning: HYOID_FRAME_MEANING,
        options: &[
            FrameOption {
                name: "neurocranium",
                reference: Link::Input,
                words: "neurocranium and suspensorium (the input link)",
            },
            FrameOption {
                name: "pectoral_girdle",
                reference: Link::Ground,
                words: "pectoral girdle (the fixed link)",
            },
        ],
    }),
});

/// Every preset of this crate, for tests and tools that walk them (the CLI's registry lists
/// each on its own line).
pub static PRESETS: &[&Preset] = &[&ORAL_JAW, &OPERCULAR, &HYOID];

/// Parameter key of the hyoid KT frame.
pub const HYOID_KT_FRAME: &str = "hyoid_kt_frame";

const HYOID_FRAME_MEANING: &str = "Frame of the hyoid rotation and hyoid KT: \"neurocranium\" (default: the \
hyoid's rotation relative to the neurocranium and suspensorium, from which it hangs at the interhyal: \
the depression of the mouth floor against the head, Muller 1987; the frame whose magnitudes match \
the labrid hyoid KTs of 2 to over 3, Westneat 1994) or \"pectoral_girdle\" (relative to the fixed \
pectoral girdle of the four-bar; smaller by about 1)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_presets_are_well_declared() {
        for p in PRESETS {
            assert_eq!(p.check(), Ok(()), "{}", p.spec().id);
        }
    }
}
