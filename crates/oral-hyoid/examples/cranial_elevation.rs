//! The epaxial-driven cranial elevation four-bar of Carroll et al. (2004) as a coded preset:
//! the worked example of `docs/extending.md`, the same linkage as the declaration in
//! `fixtures/linkages/cranial-elevation.toml`. The crate's tests build it and check that it
//! reports exactly what the declaration does.
//!
//! ```text
//! cargo run -p oral-hyoid --example cranial_elevation
//! ```

use linkage_core::geometry::Point;
use linkage_core::mechanism::{Mechanism, Specimen};
use oral_hyoid::preset::{
    Driver, Joint, KtSign, Link, Muscle, Opening, Preset, PresetSpec, Reported,
};

/// Cranial elevation in suction feeding (Carroll et al. 2004, J. Exp. Biol. 207:3873–3881):
/// the epaxialis, from a fixed origin on the body to the supraoccipital crest, shortens and
/// rotates the neurocranium (input) dorsally about the craniovertebral joint; through the
/// hyoid four-bar (Muller 1987) the elevation depresses the hyoid (coupler). The
/// sternohyoideus (output) is held at its length; the pectoral girdle is the fixed link.
pub static CRANIAL_ELEVATION: Preset = Preset::new(PresetSpec {
    id: "cranial-elevation",
    name: "cranial elevation four-bar driven by the epaxialis",
    description: "Cranial elevation four-bar (Carroll et al. 2004; Muller 1987): neurocranium \
(input, about the craniovertebral joint), hyoid (coupler), sternohyoideus (output, about its origin \
on the cleithrum), pectoral girdle (fixed), driven by the epaxialis shortening (`shortening`, \
default 5 %) from its origin on the body to the supraoccipital crest; its moment arm about the \
craniovertebral joint is the epaxial in-lever. kt = hyoid_kt = |hyoid rotation / neurocranial \
rotation| (a magnitude).",
    joints: [
        Joint::new("craniovertebral", "Craniovertebral joint (input pivot)"),
        Joint::new("interhyal", "Interhyal: hyoid–suspensorium articulation"),
        Joint::new(
            "hyoid_sternohyoideus",
            "Sternohyoideus insertion on the hyoid",
        ),
        Joint::new(
            "sternohyoideus_cleithrum",
            "Sternohyoideus origin (output pivot)",
        ),
    ],
    links: ["neurocranium", "hyoid", "sternohyoideus", "pectoral_girdle"],
    opening: Opening::InputAwayFromGround,
    driver: Driver::Muscle(Muscle {
        name: "epaxialis",
        origin: "epaxial_origin",
        origin_meaning: "Origin of the epaxialis on the body, behind the head (fixed)",
        insertion: "supraoccipital_crest",
        insertion_meaning: "Supraoccipital crest: the epaxialis insertion on the neurocranium",
        insertion_link: Link::Input,
        parameter: "shortening",
        default: 0.05,
    }),
    report: &[
        Reported::new(Link::Coupler, "hyoid"),
        Reported::new(Link::Output, "sternohyoideus"),
    ],
    points: &[],
    kt: KtSign::Magnitude,
    frame: None,
});

/// The first bluegill of `fixtures/csv/lepomis-cranial-elevation.csv` (cm).
pub fn bluegill() -> Specimen {
    let mut s = Specimen::new("lm1");
    for (name, x, y) in [
        ("craniovertebral", 4.5, 3.6),
        ("interhyal", 2.5, 2.6),
        ("hyoid_sternohyoideus", 1.3, 1.2),
        ("sternohyoideus_cleithrum", 4.0, 1.0),
        ("epaxial_origin", 6.8, 4.4),
        ("supraoccipital_crest", 4.2, 4.6),
    ] {
        s.landmarks.insert(name.into(), Point::new(x, y));
    }
    s
}

// The tests include this file as a module and call its items, not `main`.
#[allow(dead_code)]
fn main() {
    let report = CRANIAL_ELEVATION.simulate(&bluegill()).expect("simulates");
    for key in ["input_rotation_deg", "hyoid_rotation_deg", "hyoid_kt"] {
        match report.summary_value(key) {
            Some(v) => println!("{key} = {v:.3}"),
            None => println!("{key}: absent"),
        }
    }
}
