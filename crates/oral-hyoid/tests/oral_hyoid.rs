//! Integration tests of the oral-hyoid mechanisms: fixture snapshots, invariances, the
//! anatomical sign convention, link-length input and user declarations.

use std::collections::BTreeMap;

use jawlink_fixtures::oral_hyoid as fx;
use jawlink_fixtures::snapshot::sig6;
use linkage_core::geometry::{Point, angle_at};
use linkage_core::mechanism::{Mechanism, MechanismError, ParamValue, Specimen, SpecimenError};
use linkage_core::report::Report;
use oral_hyoid::{GenericFourBar, HYOID, JawLever, OPERCULAR, ORAL_JAW, UserFourBar};
use proptest::strategy::Strategy as _;

// ---------------------------------------------------------------- fixture reading (tests only)

fn param(v: &toml::Value) -> ParamValue {
    match v {
        toml::Value::Integer(i) => ParamValue::Number(*i as f64),
        toml::Value::Float(x) => ParamValue::Number(*x),
        toml::Value::String(s) => ParamValue::Text(s.clone()),
        toml::Value::Boolean(b) => ParamValue::Flag(*b),
        toml::Value::Array(items) => ParamValue::List(items.iter().map(param).collect()),
        other => panic!("unsupported value {other}"),
    }
}

fn table(v: Option<&toml::Value>) -> BTreeMap<String, ParamValue> {
    v.and_then(|v| v.as_table())
        .map(|t| t.iter().map(|(k, v)| (k.clone(), param(v))).collect())
        .unwrap_or_default()
}

/// A fixture set as the CLI would hand it over: the mechanism and its merged specimens.
struct Set {
    mechanism: &'static dyn Mechanism,
    specimens: Vec<Specimen>,
}

/// This crate's mechanisms: the generic four-bar, the jaw lever and every preset.
fn mechanisms() -> Vec<&'static dyn Mechanism> {
    let mut all: Vec<&'static dyn Mechanism> = vec![&GenericFourBar, &JawLever];
    all.extend(
        oral_hyoid::presets::PRESETS
            .iter()
            .map(|p| *p as &'static dyn Mechanism),
    );
    all
}

fn registered(id: &str) -> &'static dyn Mechanism {
    mechanisms()
        .into_iter()
        .find(|m| m.id() == id)
        .unwrap_or_else(|| panic!("unknown mechanism {id}"))
}

fn load(text: &str) -> Set {
    let doc: toml::Table = text.parse().expect("fixture parses");
    let id = doc["mechanism"].as_str().unwrap();
    let mechanism = match doc.get("linkage") {
        Some(decl) => &*Box::leak(
            registered(id)
                .declare(&table(Some(decl)))
                .expect("valid declaration")
                .expect("declarable"),
        ),
        None => registered(id),
    };
    let set_params = table(doc.get("parameters"));
    let specimens = doc["specimens"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let mut sp = Specimen::new(s["id"].as_str().unwrap());
            sp.parameters = set_params.clone().into_iter().collect();
            sp.parameters.extend(table(s.get("parameters")));
            for (k, v) in table(s.get("landmarks")) {
                let name = mechanism
                    .landmark_by_name(&k)
                    .or_else(|| k.parse().ok().and_then(|n| mechanism.landmark_by_number(n)))
                    .unwrap_or_else(|| panic!("unknown landmark {k}"))
                    .name
                    .to_string();
                let ParamValue::List(xy) = v else { panic!() };
                let c: Vec<f64> = xy.iter().map(|c| c.as_number().unwrap()).collect();
                sp.landmarks.insert(name, Point::new(c[0], c[1]));
            }
            sp
        })
        .collect();
    Set {
        mechanism,
        specimens,
    }
}

// ---------------------------------------------------------------- helpers

fn summary(r: &Report) -> BTreeMap<String, String> {
    let mut m: BTreeMap<String, String> = r
        .summary
        .iter()
        .map(|(k, v)| (k.to_string(), sig6(*v).to_string()))
        .collect();
    for (k, v) in &r.labels {
        m.insert(k.to_string(), v.to_string());
    }
    m
}

fn specimen(names: &[&str], joints: &[[f64; 2]]) -> Specimen {
    let mut s = Specimen::new("t");
    for (n, [x, y]) in names.iter().zip(joints) {
        s.landmarks.insert((*n).to_owned(), Point::new(*x, *y));
    }
    s
}

fn joint_names(m: &dyn Mechanism) -> Vec<&str> {
    m.landmarks()[..4].iter().map(|l| l.name.as_ref()).collect()
}

fn with(mut s: Specimen, key: &str, value: f64) -> Specimen {
    s.parameters
        .insert(key.to_string(), ParamValue::Number(value));
    s
}

fn value(r: &Report, key: &str) -> f64 {
    r.summary_value(key)
        .unwrap_or_else(|| panic!("`{key}` missing from {:?}", r.summary))
}

fn transform(joints: &[[f64; 2]], f: impl Fn(f64, f64) -> (f64, f64)) -> Vec<[f64; 2]> {
    joints
        .iter()
        .map(|[x, y]| {
            let (u, v) = f(*x, *y);
            [u, v]
        })
        .collect()
}

/// Every preset of the crate (`presets::PRESETS`) with the four joints of the first specimen
/// of its first bundled set in `fixtures/specimens` (by file name; sets of link lengths left
/// out): a new preset is walked by every test below, and one without a fixture fails here.
fn presets() -> Vec<(&'static dyn Mechanism, [[f64; 2]; 4])> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/specimens");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    let texts: Vec<String> = paths
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    oral_hyoid::presets::PRESETS
        .iter()
        .map(|p| {
            let names = joint_names(*p);
            let joints = texts
                .iter()
                .filter(|t| {
                    let doc: toml::Table = t.parse().unwrap();
                    doc["mechanism"].as_str() == Some(p.spec().id) && !doc.contains_key("linkage")
                })
                .find_map(|t| {
                    let s = load(t).specimens.into_iter().next()?;
                    let at = |n: &str| s.landmarks.get(n).map(|q| [q.x, q.y]);
                    Some([at(names[0])?, at(names[1])?, at(names[2])?, at(names[3])?])
                })
                .unwrap_or_else(|| {
                    panic!(
                        "preset `{}` has no landmark fixture in fixtures/specimens",
                        p.spec().id
                    )
                });
            (*p as &'static dyn Mechanism, joints)
        })
        .collect()
}

// ---------------------------------------------------------------- snapshots

/// Every specimen's rounded summary, by fixture file and specimen id.
type SetSummaries = BTreeMap<String, BTreeMap<String, BTreeMap<String, String>>>;

fn summaries(sets: &[(&str, &str)]) -> SetSummaries {
    let mut all = BTreeMap::new();
    for (file, text) in sets {
        let set = load(text);
        let mut per = BTreeMap::new();
        for s in &set.specimens {
            let r = set
                .mechanism
                .simulate(s)
                .unwrap_or_else(|e| panic!("{file} specimen {}: {e}", s.id));
            per.insert(s.id.clone(), summary(&r));
        }
        all.insert(file.to_string(), per);
    }
    all
}

#[test]
fn summarize_gives_the_summary_and_labels_of_simulate() {
    for (file, text) in fx::ALL {
        let set = load(text);
        for s in &set.specimens {
            for reactions in ["none", "ends"] {
                let mut s = s.clone();
                s.parameters.insert(
                    "joint_reactions",
                    linkage_core::mechanism::ParamValue::Text(reactions.into()),
                );
                let full = set.mechanism.simulate(&s).unwrap();
                let short = set.mechanism.summarize(&s).unwrap();
                assert_eq!(short.summary, full.summary, "{file} {}", s.id);
                assert_eq!(short.labels, full.labels, "{file} {}", s.id);
                assert!(short.steps.is_empty() && short.drawing.is_none());
            }
        }
    }
}

#[test]
fn fixture_sets_snapshot() {
    insta::assert_yaml_snapshot!(summaries(&fx::ALL));
}

#[test]
fn generic_steps_snapshot() {
    let set = load(fx::FOUR_BAR_CRANK_ROCKER);
    let r = set.mechanism.simulate(&set.specimens[0]).unwrap();
    let keys: Vec<String> = r.step_keys.iter().map(|k| k.to_string()).collect();
    let rows: Vec<Vec<Option<f64>>> = r
        .steps
        .iter()
        .step_by(5)
        .map(|row| row.iter().map(|c| c.map(sig6)).collect())
        .collect();
    insta::assert_yaml_snapshot!((keys, rows));
}

#[test]
fn quantities_snapshot() {
    let mut out = BTreeMap::new();
    for m in mechanisms().into_iter().filter(|m| m.id() != "jaw-lever") {
        let keys = |q: &[linkage_core::mechanism::Quantity]| {
            q.iter()
                .map(|q| format!("{} [{}]", q.key, q.unit))
                .collect::<Vec<_>>()
        };
        let landmarks: Vec<String> = m
            .landmarks()
            .iter()
            .map(|l| format!("{} {}", l.number, l.name))
            .collect();
        let params: Vec<String> = m
            .parameters()
            .iter()
            .map(|p| format!("{} = {}", p.key, p.default))
            .collect();
        out.insert(
            m.id().to_string(),
            (
                landmarks,
                params,
                keys(m.summary_quantities()),
                keys(m.step_quantities()),
            ),
        );
    }
    insta::assert_yaml_snapshot!(out);
}

// ---------------------------------------------------------------- the generic contract

#[test]
fn generic_four_bar_reports_the_contract_keys() {
    let s = specimen(&joint_names(&GenericFourBar), &fx::CRANK_ROCKER_JOINTS);
    let r = GenericFourBar.simulate(&s).unwrap();
    for key in [
        "kt",
        "input_rotation_deg",
        "output_rotation_deg",
        "coupler_rotation_deg",
        "kt_instantaneous_start",
    ] {
        assert!(r.summary_value(key).is_some(), "{key}");
    }
    assert_eq!(r.label("grashof_type"), Some("crank_rocker"));
    assert_eq!(r.step_keys[0], "input_rotation_deg");
    assert_eq!(r.steps.len(), 31);
    let kt = value(&r, "kt");
    let ratio = value(&r, "output_rotation_deg") / value(&r, "input_rotation_deg");
    assert!((kt - ratio).abs() < 1e-12);
    let drawing = r.drawing.as_ref().unwrap();
    assert_eq!(drawing.initial.points.len(), 4);
    // Counterclockwise positive: the input link direction turns by +30°.
    let dir = |f: &linkage_core::report::Frame| {
        let v = f.points[1].at - f.points[0].at;
        v.y.atan2(v.x).to_degrees()
    };
    assert!((dir(&drawing.last) - dir(&drawing.initial) - 30.0).abs() < 1e-9);
}

#[test]
fn generic_kt_is_signed_and_flips_with_a_mirror() {
    let s = specimen(&joint_names(&GenericFourBar), &fx::CRANK_ROCKER_JOINTS);
    let m = specimen(
        &joint_names(&GenericFourBar),
        &transform(&fx::CRANK_ROCKER_JOINTS, |x, y| (-x, y)),
    );
    let a = GenericFourBar.simulate(&s).unwrap();
    // The mirror turned counterclockwise is the original turned clockwise.
    let b = GenericFourBar.simulate(&m).unwrap();
    let c = GenericFourBar
        .simulate(&with(s, "input_rotation_deg", -30.0))
        .unwrap();
    assert!((value(&b, "kt") - value(&c, "kt")).abs() < 1e-12);
    assert!((value(&a, "kt") - value(&c, "kt")).abs() > 1e-6);
}

// ---------------------------------------------------------------- invariance

#[test]
fn presets_are_scale_rotation_translation_and_mirror_invariant() {
    for (m, joints) in presets() {
        let names = joint_names(m);
        let base = m.simulate(&specimen(&names, &joints)).unwrap();
        let (s, c) = 0.7f64.sin_cos();
        let variants = [
            (3.7, transform(&joints, |x, y| (3.7 * x, 3.7 * y))),
            (
                1.0,
                transform(&joints, |x, y| (c * x - s * y + 12.0, s * x + c * y - 4.0)),
            ),
            (1.0, transform(&joints, |x, y| (-x, y))),
            (1.0, transform(&joints, |x, y| (x, -y))),
        ];
        // Lengths (the links at rest, tracked displacements) scale with the specimen.
        let is_length = |key: &str| {
            m.summary_quantities()
                .iter()
                .any(|q| q.key == key && q.unit == "length")
        };
        for (scale, v) in variants {
            let r = m.simulate(&specimen(&names, &v)).unwrap();
            for (key, want) in &base.summary {
                let want = &if is_length(key) { want * scale } else { *want };
                let got = value(&r, key);
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                    "{}: {key} {got} vs {want}",
                    m.id()
                );
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    #[test]
    fn oral_kt_invariant_under_similarity(
        scale in 0.1f64..20.0,
        turn in -3.1f64..3.1,
        dx in -50.0f64..50.0,
        mirror: bool,
    ) {
        let joints = fx::SCIAENOPS_ORAL_JOINTS;
        let names = joint_names(&ORAL_JAW);
        let base = value(&ORAL_JAW.simulate(&specimen(&names, &joints)).unwrap(), "kt");
        let (s, c) = turn.sin_cos();
        let v = transform(&joints, |x, y| {
            let x = if mirror { -x } else { x };
            (scale * (c * x - s * y) + dx, scale * (s * x + c * y) - dx)
        });
        let kt = value(&ORAL_JAW.simulate(&specimen(&names, &v)).unwrap(), "kt");
        proptest::prop_assert!((kt - base).abs() < 1e-9);
    }
}

#[test]
fn finite_kt_tends_to_instantaneous_kt_at_small_rotations() {
    for (m, joints) in presets() {
        let s = specimen(&joint_names(m), &joints);
        let start = value(&m.simulate(&s).unwrap(), "kt_instantaneous_start");
        let mut last_err = f64::INFINITY;
        for rot in [4.0, 1.0, 0.25, 0.01] {
            let r = m
                .simulate(&with(s.clone(), "input_rotation_deg", rot))
                .unwrap();
            let err = (value(&r, "kt") - start).abs();
            assert!(err < last_err, "{}: error grows at {rot}°", m.id());
            last_err = err;
        }
        assert!(
            last_err < 1e-3 * start.abs().max(1.0),
            "{}: {last_err}",
            m.id()
        );
    }
}

// ---------------------------------------------------------------- sign convention

fn jaw_angle(r: &Report, last: bool, vertex: usize, ground: usize, link: usize) -> f64 {
    let d = r.drawing.as_ref().unwrap();
    let f = if last { &d.last } else { &d.initial };
    angle_at(f.points[ground].at, f.points[vertex].at, f.points[link].at).to_degrees()
}

#[test]
fn oral_opening_is_positive_facing_left_and_mirrored_right() {
    let names = joint_names(&ORAL_JAW);
    let left = fx::SCIAENOPS_ORAL_JOINTS;
    let right = transform(&left, |x, y| (-x + 5.0, y));
    for joints in [left.to_vec(), right] {
        let r = ORAL_JAW.simulate(&specimen(&names, &joints)).unwrap();
        // Depression widens the fixed-link–lower-jaw angle at the quadrate–articular joint.
        let opened = jaw_angle(&r, true, 0, 3, 1) - jaw_angle(&r, false, 0, 3, 1);
        assert!((opened - 30.0).abs() < 1e-9, "{opened}");
        assert!((value(&r, "input_rotation_deg") - 30.0).abs() < 1e-12);
        assert!(value(&r, "kt") > 0.0);
        assert_eq!(value(&r, "kt"), value(&r, "maxillary_kt"));
    }
}

#[test]
fn opercular_opening_depresses_the_lower_jaw_both_ways_round() {
    let names = joint_names(&OPERCULAR);
    let left = fx::SCIAENOPS_OPERCULAR_JOINTS;
    let right = transform(&left, |x, y| (-x, y));
    let mut kts = Vec::new();
    for joints in [left.to_vec(), right] {
        let r = OPERCULAR.simulate(&specimen(&names, &joints)).unwrap();
        // The retroarticular process swings toward the suspensorium at the jaw joint.
        let closed = jaw_angle(&r, false, 3, 0, 2) - jaw_angle(&r, true, 3, 0, 2);
        assert!(closed > 0.0, "{closed}");
        kts.push(value(&r, "opercular_kt"));
    }
    assert!((kts[0] - kts[1]).abs() < 1e-12);
    // The value itself is checked against the law of cosines in
    // `hand_computed_kt_of_each_preset`.
    let hand = hand::preset_kt(
        &fx::SCIAENOPS_OPERCULAR_JOINTS,
        5.0,
        hand::Opening::OutputTowardGround,
        hand::Measured::Output,
    );
    assert!((kts[0] - hand).abs() < 1e-9, "{} vs {hand}", kts[0]);
}

/// KT computed by hand, outside jawlink: the four-bar's output and coupler angles from the
/// link lengths by the law of cosines, written out.
mod hand {
    /// Which sense of input rotation opens (as the presets define it).
    #[derive(Clone, Copy)]
    pub enum Opening {
        /// The input turns away from the fixed link (widening the angle at the input pivot).
        InputAwayFromGround,
        /// The output turns toward the fixed link at the output pivot.
        OutputTowardGround,
    }

    /// Which rotation the KT reports.
    #[derive(Clone, Copy)]
    pub enum Measured {
        /// The output link against the fixed link.
        Output,
        /// The coupler against the fixed link.
        Coupler,
        /// The coupler against the input link.
        CouplerAgainstInput,
    }

    fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
    }

    /// The joints B (coupler-output) for input angle `theta` (from the fixed link, in a frame
    /// with the input pivot at the origin, the output pivot at (g, 0) and the digitized
    /// input-coupler joint above the x axis), on the branch `branch` (±1) of the digitized
    /// assembly. Returns (A, B).
    fn pose(g: f64, a: f64, b: f64, c: f64, theta: f64, branch: f64) -> ([f64; 2], [f64; 2]) {
        let joint_a = [a * theta.cos(), a * theta.sin()];
        // Diagonal A to the output pivot: d² = a² + g² − 2ag cos θ.
        let d = (a * a + g * g - 2.0 * a * g * theta.cos()).sqrt();
        // Angle at the output pivot between the fixed link (toward the input pivot) and the
        // diagonal: cos β = (g² + d² − a²) / (2 g d).
        let beta = ((g * g + d * d - a * a) / (2.0 * g * d)).acos();
        // Angle at the output pivot between the diagonal and the output link:
        // cos ψ = (d² + c² − b²) / (2 d c).
        let psi = ((d * d + c * c - b * b) / (2.0 * d * c)).acos();
        let diagonal = std::f64::consts::PI - beta; // direction of pivot → A (A above the axis)
        let phi = diagonal + branch * psi;
        (joint_a, [g + c * phi.cos(), c * phi.sin()])
    }

    fn direction(p: [f64; 2], q: [f64; 2]) -> f64 {
        (q[1] - p[1]).atan2(q[0] - p[0])
    }

    fn wrap(x: f64) -> f64 {
        let t = std::f64::consts::TAU;
        (x + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI
    }

    /// The finite KT (a magnitude) of a preset with digitized joints `j` (input pivot,
    /// input-coupler, coupler-output, output pivot) turned by `deg` in the opening sense.
    pub fn preset_kt(j: &[[f64; 2]; 4], deg: f64, opening: Opening, measured: Measured) -> f64 {
        let (g, a, b, c) = (
            dist(j[0], j[3]),
            dist(j[0], j[1]),
            dist(j[1], j[2]),
            dist(j[2], j[3]),
        );
        // The digitized input angle at the input pivot, between the fixed link and the input:
        // cos θ0 = (a² + g² − d0²) / (2 a g) with d0 the digitized diagonal A to the output pivot.
        let d0 = dist(j[1], j[3]);
        let theta0 = ((a * a + g * g - d0 * d0) / (2.0 * a * g)).acos();
        // The branch: which side of the diagonal the digitized B lies on, the side of A
        // counted positive (the frame puts A above the fixed link).
        let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
            (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
        };
        let side_a = cross(j[0], j[3], j[1]).signum();
        let branch = (cross(j[3], j[1], j[2]) * side_a).signum();
        let start = pose(g, a, b, c, theta0, branch);
        let turn = deg.to_radians();
        let opened = match opening {
            Opening::InputAwayFromGround => theta0 + turn,
            Opening::OutputTowardGround => {
                // The sense that shrinks the angle at the output pivot between the output
                // link and the fixed link (toward the input pivot, direction π).
                let angle_at_pivot =
                    |b: [f64; 2]| wrap(direction([g, 0.0], b) - std::f64::consts::PI).abs();
                let plus = pose(g, a, b, c, theta0 + turn, branch).1;
                if angle_at_pivot(plus) < angle_at_pivot(start.1) {
                    theta0 + turn
                } else {
                    theta0 - turn
                }
            }
        };
        let end = pose(g, a, b, c, opened, branch);
        let rotation = match measured {
            Measured::Output => wrap(direction([g, 0.0], end.1) - direction([g, 0.0], start.1)),
            Measured::Coupler => wrap(direction(end.0, end.1) - direction(start.0, start.1)),
            Measured::CouplerAgainstInput => {
                wrap(direction(end.0, end.1) - direction(start.0, start.1)) - (opened - theta0)
            }
        };
        (rotation / (opened - theta0)).abs()
    }
}

/// Each preset's KT against the hand computation of `hand` (law of cosines), on the red drum
/// fixtures: oral maxillary KT (coupler), opercular KT (output), hyoid KT in both frames.
#[test]
fn hand_computed_kt_of_each_preset() {
    use hand::{Measured, Opening, preset_kt};
    /// Mechanism, joints, input rotation (deg), opening sense, measured rotation, hyoid frame.
    type Case<'a> = (
        &'a dyn Mechanism,
        [[f64; 2]; 4],
        f64,
        Opening,
        Measured,
        Option<&'a str>,
    );
    let cases: [Case; 4] = [
        (
            &ORAL_JAW,
            fx::SCIAENOPS_ORAL_JOINTS,
            30.0,
            Opening::InputAwayFromGround,
            Measured::Coupler,
            None,
        ),
        (
            &OPERCULAR,
            fx::SCIAENOPS_OPERCULAR_JOINTS,
            5.0,
            Opening::OutputTowardGround,
            Measured::Output,
            None,
        ),
        (
            &HYOID,
            fx::SCIAENOPS_HYOID_JOINTS,
            10.0,
            Opening::InputAwayFromGround,
            Measured::CouplerAgainstInput,
            None,
        ),
        (
            &HYOID,
            fx::SCIAENOPS_HYOID_JOINTS,
            10.0,
            Opening::InputAwayFromGround,
            Measured::Coupler,
            Some("pectoral_girdle"),
        ),
    ];
    for (m, joints, deg, opening, measured, frame) in cases {
        let mut s = specimen(&joint_names(m), &joints);
        if let Some(f) = frame {
            s.parameters
                .insert("hyoid_kt_frame", ParamValue::Text(f.into()));
        }
        let r = m.simulate(&s).unwrap();
        let expected = preset_kt(&joints, deg, opening, measured);
        assert!(
            (value(&r, "kt") - expected).abs() < 1e-9,
            "{} {frame:?}: kt {} vs hand {expected}",
            m.id(),
            value(&r, "kt")
        );
        // The same for a mirror image and a right-facing specimen.
        let mirrored = transform(&joints, |x, y| (-x + 3.0, y));
        let mut s = specimen(&joint_names(m), &mirrored);
        if let Some(f) = frame {
            s.parameters
                .insert("hyoid_kt_frame", ParamValue::Text(f.into()));
        }
        assert!((value(&m.simulate(&s).unwrap(), "kt") - expected).abs() < 1e-9);
    }
    // The two hyoid frames differ by the neurocranial rotation itself: 1 in KT.
    let s = specimen(&joint_names(&HYOID), &fx::SCIAENOPS_HYOID_JOINTS);
    let neuro = value(&HYOID.simulate(&s).unwrap(), "hyoid_kt");
    let girdle = value(
        &HYOID
            .simulate(&with_text(s.clone(), "hyoid_kt_frame", "pectoral_girdle"))
            .unwrap(),
        "hyoid_kt",
    );
    assert!(
        ((neuro - girdle).abs() - 1.0).abs() < 1e-9,
        "{neuro} vs {girdle}"
    );
    let bad = HYOID
        .simulate(&with_text(s, "hyoid_kt_frame", "skull"))
        .unwrap_err();
    assert!(
        bad.to_string().contains("hyoid_kt_frame") && bad.to_string().contains("pectoral_girdle"),
        "{bad}"
    );
}

/// The published test example of the stickleback opercular KT code of Thompson et al. (2017,
/// Evolution 71:2738; Dryad doi:10.5061/dryad.5b1k0, `CalculateKTCode.R`): Fixed 7.309,
/// Coupler 6.91, In 4.7918, Out 0.895, Diagonal 7.2, a 5° rotation. They publish no KT for
/// it, so the test recomputes theirs by the method their code describes, written out here:
/// lengths divided by Fixed; the input angle from the diagonal by the law of cosines; the
/// output angle at the output pivot as θ₁ + θ₂ (fixed–diagonal plus diagonal–output, the
/// open four-bar); the input angle increased by 5°; KT = |Δθ_out| / 5°. jawlink's opercular
/// preset given the same lengths by their anatomical names must agree, which also pins its
/// opening sense (their +5° shrinks the output's angle to the fixed link, as ours does).
#[test]
fn stickleback_test_example_of_thompson_et_al_2017() {
    let (fixed, coupler, input, output, diagonal) = (7.309, 6.91, 4.7918, 0.895, 7.2);
    let (li, lc, lo, ld) = (
        input / fixed,
        coupler / fixed,
        output / fixed,
        diagonal / fixed,
    );
    let output_angle = |ld: f64| {
        let theta_1 = ((1.0 + ld * ld - li * li) / (2.0 * ld)).acos();
        let theta_2 = ((lo * lo + ld * ld - lc * lc) / (2.0 * lo * ld)).acos();
        theta_1 + theta_2
    };
    let rotation = 5f64.to_radians();
    let theta_in = ((li * li + 1.0 - ld * ld) / (2.0 * li)).acos();
    let ld_end = (1.0 + li * li - 2.0 * li * (theta_in + rotation).cos()).sqrt();
    let expected = (output_angle(ld_end) - output_angle(ld)).abs() / rotation;

    let mut s = Specimen::new("thompson-2017-test-example");
    for (key, v) in [
        ("suspensorium_length", fixed),
        ("interopercle_length", coupler),
        ("opercle_length", input),
        ("lower_jaw_length", output),
        ("diagonal", diagonal),
    ] {
        s = with(s, key, v);
    }
    let r = OPERCULAR.simulate(&s).unwrap();
    assert_eq!(value(&r, "input_rotation_deg"), 5.0);
    let kt = value(&r, "opercular_kt");
    assert!(
        (kt - expected).abs() < 1e-9 * expected,
        "jawlink {kt}, by their method {expected}"
    );
    // Their output angle shrinks: the opening sense is the same.
    assert!(output_angle(ld_end) < output_angle(ld));
}

fn with_text(mut s: Specimen, key: &str, value: &str) -> Specimen {
    s.parameters
        .insert(key.to_string(), ParamValue::Text(value.into()));
    s
}

#[test]
fn hyoid_elevation_widens_the_girdle_neurocranium_angle() {
    let names = joint_names(&HYOID);
    let r = HYOID
        .simulate(&specimen(&names, &fx::SCIAENOPS_HYOID_JOINTS))
        .unwrap();
    let elevated = jaw_angle(&r, true, 0, 3, 1) - jaw_angle(&r, false, 0, 3, 1);
    assert!((elevated - 10.0).abs() < 1e-9);
    assert!(value(&r, "hyoid_kt") > 0.0);
}

#[test]
fn hyoid_sternohyoideus_shortening_alone_rotates_the_hyoid_without_a_kt() {
    let names = joint_names(&HYOID);
    let s = specimen(&names, &fx::SCIAENOPS_HYOID_JOINTS);
    let s = with(
        with(s, "input_rotation_deg", 0.0),
        "sternohyoideus_shortening",
        0.1,
    );
    let r = HYOID.simulate(&s).unwrap();
    assert_eq!(r.step_keys[0], "sternohyoideus_shortening_percent");
    assert!(value(&r, "hyoid_rotation_deg").abs() > 1.0);
    assert_eq!(r.summary_value("kt"), None);
    assert!(r.summary.iter().all(|(_, v)| v.is_finite()));
    let last = r.steps.len() - 1;
    let len0 = r.step_value(0, "sternohyoideus_length").unwrap();
    let len1 = r.step_value(last, "sternohyoideus_length").unwrap();
    assert!((len1 / len0 - 0.9).abs() < 1e-12);
}

// ---------------------------------------------------------------- link-length input

#[test]
fn lengths_give_the_same_kt_as_landmarks() {
    let landmarks = load(fx::ORAL_CHEILINUS_CHLOROURUS);
    let lengths = load(fx::ORAL_CHEILINUS_CHLOROURUS_LENGTHS);
    let a = ORAL_JAW.simulate(&landmarks.specimens[0]).unwrap();
    let b = ORAL_JAW.simulate(&lengths.specimens[0]).unwrap();
    assert!(lengths.specimens[0].landmarks.is_empty());
    for key in [
        "kt",
        "nasal_kt",
        "kt_instantaneous_start",
        "transmission_angle_initial_deg",
    ] {
        // The table's lengths are rounded to 1e-4 cm: agreement to that rounding.
        let (x, y) = (value(&a, key), value(&b, key));
        assert!((x - y).abs() < 1e-3 * x.abs().max(1.0), "{key}: {x} vs {y}");
    }
}

fn lengths_specimen(g: f64, a: f64, b: f64, c: f64) -> Specimen {
    let mut s = Specimen::new("lengths");
    for (k, v) in [
        ("ground_length", g),
        ("input_length", a),
        ("coupler_length", b),
        ("output_length", c),
    ] {
        s.parameters.insert(k, ParamValue::Number(v));
    }
    s
}

#[test]
fn diagonal_and_input_angle_agree() {
    let s = lengths_specimen(4.0, 1.0, 3.5, 3.0);
    let by_angle = with(s.clone(), "input_angle_deg", 70.0);
    let cos = 70f64.to_radians().cos();
    let diagonal = (1.0 + 16.0 - 8.0 * cos).sqrt();
    let by_diagonal = with(s, "diagonal", diagonal);
    let a = GenericFourBar.simulate(&by_angle).unwrap();
    let b = GenericFourBar.simulate(&by_diagonal).unwrap();
    assert!((value(&a, "kt") - value(&b, "kt")).abs() < 1e-9);
    assert_eq!(a.label("grashof_type"), Some("crank_rocker"));
}

#[test]
fn lengths_that_cannot_close_name_the_failing_inequality() {
    let s = with(lengths_specimen(10.0, 1.0, 3.0, 3.0), "diagonal", 9.5);
    let e = ORAL_JAW.simulate(&s).unwrap_err();
    assert!(matches!(e, MechanismError::Linkage { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("the ground link (10) must be shorter than the sum of the other three (7)"),
        "{msg}"
    );
}

#[test]
fn lengths_need_a_starting_position_and_all_four_lengths() {
    let e = GenericFourBar
        .simulate(&lengths_specimen(4.0, 1.0, 3.5, 3.0))
        .unwrap_err();
    assert!(e.to_string().contains("diagonal"), "{e}");
    let mut s = with(lengths_specimen(4.0, 1.0, 3.5, 3.0), "diagonal", 4.0);
    s.parameters.remove("coupler_length");
    let e = GenericFourBar.simulate(&s).unwrap_err();
    assert!(e.to_string().contains("coupler_length"), "{e}");
    let both = with(
        with(lengths_specimen(4.0, 1.0, 3.5, 3.0), "diagonal", 4.0),
        "input_angle_deg",
        60.0,
    );
    assert!(GenericFourBar.simulate(&both).is_err());
}

#[test]
fn missing_landmark_is_named() {
    let mut s = specimen(&joint_names(&ORAL_JAW), &fx::SCIAENOPS_ORAL_JOINTS);
    s.landmarks.remove("maxilla_nasal");
    let e = ORAL_JAW.simulate(&s).unwrap_err();
    assert_eq!(
        e,
        MechanismError::Specimen(SpecimenError::MissingLandmark {
            landmark: "maxilla_nasal".into()
        })
    );
}

#[test]
fn motion_past_a_limit_position_is_an_error_not_a_nan() {
    let s = specimen(&joint_names(&OPERCULAR), &fx::SCIAENOPS_OPERCULAR_JOINTS);
    let e = OPERCULAR
        .simulate(&with(s, "input_rotation_deg", 60.0))
        .unwrap_err();
    assert!(e.to_string().contains("limit position"), "{e}");
}

// ---------------------------------------------------------------- declarations

#[test]
fn presets_are_their_own_declarations() {
    for (m, joints, decl) in [
        (
            &ORAL_JAW as &dyn Mechanism,
            fx::SCIAENOPS_ORAL_JOINTS,
            ORAL_JAW.declaration(),
        ),
        (
            &OPERCULAR,
            fx::SCIAENOPS_OPERCULAR_JOINTS,
            OPERCULAR.declaration(),
        ),
        (&HYOID, fx::SCIAENOPS_HYOID_JOINTS, HYOID.declaration()),
    ] {
        let user = GenericFourBar.declare(&decl).unwrap().unwrap();
        let s = specimen(&joint_names(m), &joints);
        // A declaration measures rotations against the fixed link: the hyoid preset does so
        // with hyoid_kt_frame = "pectoral_girdle" (its default frame is the neurocranium).
        let mut preset_s = s.clone();
        if m.id() == "hyoid" {
            preset_s
                .parameters
                .insert("hyoid_kt_frame", ParamValue::Text("pectoral_girdle".into()));
        }
        let mut preset = m.simulate(&preset_s).unwrap();
        preset.labels.retain(|(k, _)| k != "hyoid_kt_frame");
        assert_eq!(user.simulate(&s).unwrap().summary, preset.summary);
        assert_eq!(user.id(), "four-bar");
    }
}

#[test]
fn muscle_driven_declaration_opens_the_jaw() {
    let set = load(fx::USER_OPERCULAR_LEVATOR_SCIAENOPS);
    let r = set.mechanism.simulate(&set.specimens[0]).unwrap();
    assert_eq!(r.step_keys[0], "levator_operculi_shortening_percent");
    assert!(value(&r, "input_rotation_deg") > 0.0);
    assert!(value(&r, "opercular_kt") > 1.0);
    assert!(value(&r, "lower_jaw_tip_displacement") > 0.0);
    let last = r.steps.len() - 1;
    let l0 = r.step_value(0, "levator_operculi_length").unwrap();
    let l1 = r.step_value(last, "levator_operculi_length").unwrap();
    assert!((l1 / l0 - 0.95).abs() < 1e-9);
    let d = r.drawing.unwrap();
    assert!(
        d.initial
            .segments
            .iter()
            .any(|s| s.label == "levator_operculi")
    );
}

fn texts(xs: &[&str]) -> ParamValue {
    ParamValue::List(xs.iter().map(|s| ParamValue::Text((*s).into())).collect())
}

#[test]
fn declaration_errors_name_the_key() {
    let base = || {
        let mut d = BTreeMap::new();
        d.insert("joints".to_string(), texts(&["a", "b", "c", "d"]));
        d
    };
    assert!(UserFourBar::declare(&base()).is_ok());
    let cases: Vec<(&str, ParamValue, &str)> = vec![
        ("joints", texts(&["a", "b", "c"]), "expected 4 names"),
        ("joints", texts(&["a", "b", "c", "a"]), "named twice"),
        (
            "links",
            texts(&["jaw", "jaw", "nasal", "skull"]),
            "named twice",
        ),
        (
            "opening",
            ParamValue::Text("up".into()),
            "input_away_from_ground",
        ),
        (
            "driver",
            ParamValue::Text("spring".into()),
            "rotation, muscle",
        ),
        ("report", texts(&["jaw"]), "not a link"),
        ("report", texts(&["input"]), "fixed or input"),
        ("colour", ParamValue::Flag(true), "unknown [linkage] key"),
        ("points", texts(&["tip"]), "point_links"),
    ];
    for (key, v, want) in cases {
        let mut d = base();
        d.insert(key.to_string(), v);
        let e = UserFourBar::declare(&d).unwrap_err().to_string();
        assert!(e.contains(want), "{key}: {e}");
    }
    let mut d = base();
    d.insert("driver".into(), ParamValue::Text("muscle".into()));
    let e = UserFourBar::declare(&d).unwrap_err().to_string();
    assert!(e.contains("muscle_origin"), "{e}");
    assert!(GenericFourBar.declare(&BTreeMap::new()).is_err());
    assert!(ORAL_JAW.declare(&base()).unwrap().is_none());
}

#[test]
fn a_declaration_names_its_linkage_and_its_headline_aliases() {
    let mut d = BTreeMap::new();
    d.insert("joints".to_string(), texts(&["a", "b", "c", "d"]));
    // Without `id` a declared linkage keeps the generic id (existing sets).
    assert_eq!(UserFourBar::declare(&d).unwrap().id(), "four-bar");
    d.insert(
        "id".to_string(),
        ParamValue::Text("cranial-elevation".into()),
    );
    assert_eq!(UserFourBar::declare(&d).unwrap().id(), "cranial-elevation");
    for bad in ["cranial elevation", "", "2bar", "a/b"] {
        d.insert("id".to_string(), ParamValue::Text(bad.into()));
        let e = UserFourBar::declare(&d).unwrap_err().to_string();
        assert!(e.contains("cannot name a linkage"), "{bad}: {e}");
    }
    d.insert("id".to_string(), ParamValue::Number(3.0));
    assert!(UserFourBar::declare(&d).is_err());
    // The headline `kt` of a preset and of a declaration is an alias of its first link's KT.
    let alias_of = |m: &dyn Mechanism, alias: &str| {
        m.summary_aliases()
            .iter()
            .find(|a| a.alias == alias)
            .map(|a| a.key.to_string())
    };
    assert_eq!(alias_of(&OPERCULAR, "kt").as_deref(), Some("opercular_kt"));
    assert_eq!(
        alias_of(&ORAL_JAW, "kt_instantaneous_end").as_deref(),
        Some("maxillary_kt_instantaneous_end")
    );
    assert_eq!(alias_of(&HYOID, "kt").as_deref(), Some("hyoid_kt"));
    d.remove("id");
    assert_eq!(
        alias_of(&UserFourBar::declare(&d).unwrap(), "kt").as_deref(),
        Some("output_kt")
    );
    // The generic four-bar's `kt` is its own quantity (signed output KT), not an alias.
    assert!(GenericFourBar.summary_aliases().is_empty());
}

#[test]
fn no_nan_reaches_a_report() {
    for (_, text) in fx::ALL {
        let set = load(text);
        for s in &set.specimens {
            let r = set.mechanism.simulate(s).unwrap();
            assert!(r.summary.iter().all(|(_, v)| v.is_finite()));
            assert!(r.steps.iter().flatten().flatten().all(|v| v.is_finite()));
            assert!(r.steps.iter().all(|row| row.len() == r.step_keys.len()));
        }
    }
}

#[test]
fn closed_form_kt_does_not_depend_on_the_step_count() {
    for (m, joints) in presets() {
        let s = specimen(&joint_names(m), &joints);
        let fine = value(&m.simulate(&s).unwrap(), "kt");
        let coarse = value(&m.simulate(&with(s, "steps", 1.0)).unwrap(), "kt");
        assert!((fine - coarse).abs() < 1e-12, "{}", m.id());
    }
}

#[test]
fn hyoid_shortening_is_mirror_invariant() {
    let names = joint_names(&HYOID);
    let joints = fx::SCIAENOPS_HYOID_JOINTS;
    let run = |j: &[[f64; 2]]| {
        let s = with(specimen(&names, j), "sternohyoideus_shortening", 0.08);
        HYOID.simulate(&s).unwrap()
    };
    let a = run(&joints);
    let b = run(&transform(&joints, |x, y| (-x, y)));
    for (key, want) in &a.summary {
        assert!((value(&b, key) - want).abs() < 1e-9, "{key}");
    }
}

#[test]
fn a_signed_declaration_keeps_the_counter_rotation_of_the_maxilla() {
    let mut d = ORAL_JAW.declaration();
    d.insert("kt_sign".into(), ParamValue::Text("signed".into()));
    let signed = UserFourBar::declare(&d).unwrap();
    let s = specimen(&joint_names(&ORAL_JAW), &fx::SCIAENOPS_ORAL_JOINTS);
    let r = signed.simulate(&s).unwrap();
    let preset = ORAL_JAW.simulate(&s).unwrap();
    // The maxilla turns against the depressing lower jaw in this specimen.
    assert!(value(&r, "maxilla_rotation_deg") < 0.0);
    assert!((value(&r, "maxillary_kt") + value(&preset, "maxillary_kt")).abs() < 1e-12);
}

/// Every fixture specimen of every mechanism keeps the contract the CLI relies on.
#[test]
fn every_fixture_conforms_to_the_mechanism_contract() {
    for (name, text) in fx::ALL.iter().chain(&fx::JAW_LEVER) {
        let set = load(text);
        for sp in &set.specimens {
            let problems = linkage_core::mechanism::conformance_problems(set.mechanism, sp);
            assert!(
                problems.is_empty(),
                "{name} specimen {}: {problems:?}",
                sp.id
            );
        }
    }
}

// ---------------------------------------------------------------- the lower-jaw lever

const JAW: [&str; 5] = [
    "quadrate_articular",
    "coronoid_insertion",
    "retroarticular",
    "jaw_tip",
    "adductor_origin",
];

/// A red-drum-like jaw facing left: QA, coronoid, retroarticular, tip, adductor origin.
const DRUM_JAW: [[f64; 2]; 5] = [
    [6.0, 2.0],
    [5.15, 2.45],
    [6.3, 1.85],
    [2.6, 2.5],
    [6.4, 3.6],
];

#[test]
fn jaw_lever_fixture_sets_snapshot() {
    insta::assert_yaml_snapshot!(summaries(&fx::JAW_LEVER));
}

#[test]
fn jaw_lever_matches_a_hand_computed_lever() {
    // In-lever 1 along −x, adductor straight up from the insertion (insertion angle 90°),
    // out-lever 4: MA = EMA = 0.25 with the mouth closed.
    let joints = [
        [0.0, 0.0],
        [-1.0, 0.0],
        [0.5, 0.0],
        [-4.0, 0.0],
        [-1.0, 2.0],
    ];
    let r = JawLever
        .simulate(&with(specimen(&JAW, &joints), "adductor_force", 8.0))
        .unwrap();
    assert!((value(&r, "closing_ma") - 0.25).abs() < 1e-15);
    assert!((value(&r, "opening_ma") - 0.125).abs() < 1e-15);
    assert!((value(&r, "closing_velocity_ratio") - 4.0).abs() < 1e-15);
    assert!((value(&r, "adductor_insertion_angle_closed_deg") - 90.0).abs() < 1e-12);
    assert!((value(&r, "closing_ema_closed") - 0.25).abs() < 1e-15);
    assert!((value(&r, "bite_force_closed") - 2.0).abs() < 1e-14);
    assert!((value(&r, "adductor_length_closed") - 2.0).abs() < 1e-15);
    // Opening turns the insertion away from the origin (counterclockwise here: the adductor
    // pulls it clockwise): at 30° it sits at (−cos 30°, −sin 30°).
    let ins = Point::new(-(30f64.to_radians().cos()), -0.5);
    let origin = Point::new(-1.0, 2.0);
    let line = origin - ins;
    let arm = (ins.coords.x * line.y - ins.coords.y * line.x).abs() / line.norm();
    assert!((value(&r, "closing_ema_open") - arm / 4.0).abs() < 1e-12);
    assert!((value(&r, "adductor_shortening") - (line.norm() - 2.0)).abs() < 1e-12);
}

#[test]
fn jaw_lever_is_scale_rotation_translation_and_mirror_invariant() {
    let base = JawLever.simulate(&specimen(&JAW, &DRUM_JAW)).unwrap();
    let (c, s) = (0.8f64.cos(), 0.8f64.sin());
    for (k, joints) in [
        (1.0, transform(&DRUM_JAW, |x, y| (-x, y))),
        (
            1.0,
            transform(&DRUM_JAW, |x, y| (c * x - s * y + 3.0, s * x + c * y - 1.0)),
        ),
        (2.5, transform(&DRUM_JAW, |x, y| (2.5 * x, 2.5 * y))),
    ] {
        let r = JawLever.simulate(&specimen(&JAW, &joints)).unwrap();
        for q in JawLever.summary_quantities() {
            let scale = if q.unit == "length" { k } else { 1.0 };
            let (a, b) = (value(&base, &q.key) * scale, value(&r, &q.key));
            assert!(
                (a - b).abs() < 1e-9 * (1.0 + a.abs()),
                "{}: {a} vs {b}",
                q.key
            );
        }
    }
}

#[test]
fn jaw_lever_closing_shortens_the_adductor_and_bite_force_scales_with_it() {
    let s = specimen(&JAW, &DRUM_JAW);
    let r = JawLever.simulate(&s).unwrap();
    let lengths: Vec<f64> = r
        .step_column("adductor_length")
        .unwrap()
        .into_iter()
        .map(Option::unwrap)
        .collect();
    assert_eq!(lengths.len(), 31);
    // Opening stretches the adductor at every step (so closing shortens it).
    assert!(lengths.windows(2).all(|w| w[1] > w[0]), "{lengths:?}");
    assert_eq!(r.step_value(0, "gape_deg"), Some(0.0));
    assert_eq!(r.step_value(30, "gape_deg"), Some(30.0));
    assert_eq!(
        r.step_value(0, "adductor_length"),
        r.summary_value("adductor_length_closed")
    );
    let strong = JawLever
        .simulate(&with(s.clone(), "adductor_force", 20.0))
        .unwrap();
    for key in ["bite_force_open", "bite_force_closed"] {
        assert!((value(&strong, key) - 20.0 * value(&r, key)).abs() < 1e-12);
    }
    // The EMA never exceeds the MA, and a tiny gape leaves it where it was.
    assert!(value(&r, "closing_ema_open") <= value(&r, "closing_ma"));
    let tiny = JawLever.simulate(&with(s, "gape_deg", 1e-6)).unwrap();
    let (open, closed) = (
        value(&tiny, "closing_ema_open"),
        value(&tiny, "closing_ema_closed"),
    );
    assert!((open - closed).abs() < 1e-7);
}

#[test]
fn jaw_lever_errors_name_the_landmark_or_parameter() {
    let mut through_joint = DRUM_JAW;
    // The adductor origin on the line from the insertion through the joint.
    through_joint[4] = [6.85, 1.55];
    let err = JawLever
        .simulate(&specimen(&JAW, &through_joint))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("adductor") && err.contains("jaw joint"),
        "{err}"
    );
    let mut no_out_lever = DRUM_JAW;
    no_out_lever[3] = DRUM_JAW[0];
    let err = JawLever
        .simulate(&specimen(&JAW, &no_out_lever))
        .unwrap_err()
        .to_string();
    assert!(err.contains("jaw_tip"), "{err}");
    for gape in [0.0, 180.0, -5.0] {
        let err = JawLever
            .simulate(&with(specimen(&JAW, &DRUM_JAW), "gape_deg", gape))
            .unwrap_err();
        assert!(
            matches!(&err, MechanismError::Specimen(SpecimenError::BadParameter { parameter, .. }) if parameter == "gape_deg"),
            "{err}"
        );
    }
    let err = JawLever
        .simulate(&specimen(&JAW[..4], &DRUM_JAW[..4]))
        .unwrap_err();
    assert!(
        matches!(&err, MechanismError::Specimen(SpecimenError::MissingLandmark { landmark }) if landmark == "adductor_origin"),
        "{err}"
    );
}

/// Whether five random landmarks make a jaw at all: no two within 0.25 of each other (the
/// shrinker otherwise stacks them at the origin) and the adductor line at least 0.05 from
/// the jaw joint (a moment arm, so opening starts by stretching it measurably).
fn apart(xy: &[f64]) -> bool {
    let p: Vec<[f64; 2]> = xy.chunks(2).map(|c| [c[0], c[1]]).collect();
    let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let spread = (0..p.len()).all(|i| (i + 1..p.len()).all(|j| d(p[i], p[j]) >= 0.25));
    // The adductor runs from its origin (4) to the coronoid insertion (1); the joint is 0.
    let (o, c, q) = (p[4], p[1], p[0]);
    let arm = ((c[0] - o[0]) * (q[1] - o[1]) - (c[1] - o[1]) * (q[0] - o[0])).abs() / d(o, c);
    spread && arm >= 0.05
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

    /// Any five landmarks give a finite report or a typed error; the EMA never exceeds the
    /// MA, the bite force is the EMA times the force, and a mirror image agrees.
    #[test]
    fn jaw_lever_on_random_landmarks(
        xy in proptest::collection::vec(-5.0f64..5.0, 10).prop_filter(
            "landmarks apart and an adductor moment arm",
            |xy| apart(xy),
        ),
        gape in 1.0f64..120.0,
    ) {
        let joints: Vec<[f64; 2]> = xy.chunks(2).map(|c| [c[0], c[1]]).collect();
        let s = with(specimen(&JAW, &joints), "gape_deg", gape);
        let Ok(r) = JawLever.simulate(&s) else { return Ok(()) };
        proptest::prop_assert!(r.summary.iter().all(|(_, v)| v.is_finite()));
        proptest::prop_assert!(r.steps.iter().flatten().all(|v| v.is_some_and(f64::is_finite)));
        let ma = value(&r, "closing_ma");
        for ema in ["closing_ema_open", "closing_ema_closed"] {
            proptest::prop_assert!(value(&r, ema) <= ma * (1.0 + 1e-12));
        }
        proptest::prop_assert!((value(&r, "bite_force_open") - value(&r, "closing_ema_open")).abs() < 1e-15);
        // Opening starts by stretching the adductor (further on it may shorten again, once
        // the insertion has swung past the origin's side of the joint).
        let ajar = JawLever.simulate(&with(s.clone(), "gape_deg", 1e-3)).unwrap();
        proptest::prop_assert!(value(&ajar, "adductor_shortening") > 0.0);
        let mirrored = JawLever
            .simulate(&with(specimen(&JAW, &transform(&joints, |x, y| (-x, y))), "gape_deg", gape))
            .unwrap();
        for (k, v) in &r.summary {
            let m = value(&mirrored, k);
            proptest::prop_assert!((m - v).abs() < 1e-9 * (1.0 + v.abs()), "{k}: {v} vs {m}");
        }
    }
}

/// Joint reactions (`joint_reactions`) from the faer statics: by virtual work the balancing
/// input force times the input length equals |output KT| times the output length; every
/// step row carries them with "steps"; absent by default; mirror and scale invariant.
#[test]
fn joint_reactions_agree_with_virtual_work() {
    let dist = |p: [f64; 2], q: [f64; 2]| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
    for (m, joints, output_kt) in [
        (
            &OPERCULAR as &dyn Mechanism,
            fx::SCIAENOPS_OPERCULAR_JOINTS,
            "opercular_kt_instantaneous",
        ),
        (
            &ORAL_JAW,
            fx::SCIAENOPS_ORAL_JOINTS,
            "nasal_kt_instantaneous",
        ),
        (
            &GenericFourBar,
            fx::SCIAENOPS_ORAL_JOINTS,
            "kt_instantaneous",
        ),
    ] {
        let names = joint_names(m);
        let s = with_text(specimen(&names, &joints), "joint_reactions", "steps");
        let r = m.simulate(&s).unwrap();
        let (a, c) = (dist(joints[0], joints[1]), dist(joints[2], joints[3]));
        for (when, at) in [("initial", "start"), ("end", "end")] {
            let input = value(&r, &format!("input_force_{when}"));
            let kt = value(&r, &format!("{output_kt}_{at}")).abs();
            assert!(
                (input * a - kt * c).abs() < 1e-9,
                "{} {when}: {} vs {}",
                m.id(),
                input * a,
                kt * c
            );
        }
        let last = r.steps.len() - 1;
        for j in &names {
            let step = r.step_value(last, &format!("joint_force_{j}")).unwrap();
            let end = value(&r, &format!("joint_force_{j}_end"));
            assert!((step - end).abs() < 1e-12 && end > 0.0, "{} {j}", m.id());
        }
        // Default: absent. A mirrored (presets), scaled copy: the same ratios and directions.
        let plain = m.simulate(&specimen(&names, &joints)).unwrap();
        assert_eq!(plain.summary_value("input_force_initial"), None);
        // (The generic four-bar turns counterclockwise whatever the anatomy: scaled only.)
        let flip = if m.id() == "four-bar" { 1.0 } else { -1.0 };
        let mirrored = transform(&joints, |x, y| (flip * 2.5 * x + 1.0, 2.5 * y));
        let t = m
            .simulate(&with_text(
                specimen(&names, &mirrored),
                "joint_reactions",
                "ends",
            ))
            .unwrap();
        for (k, v) in r
            .summary
            .iter()
            .filter(|(k, _)| k.starts_with("joint_") || k.starts_with("input_force"))
        {
            let w = t.summary_value(k).unwrap();
            assert!(
                (v - w).abs() < 1e-9 * v.abs().max(1.0),
                "{} {k}: {v} vs {w}",
                m.id()
            );
        }
    }
    let bad = OPERCULAR
        .simulate(&with_text(
            specimen(&joint_names(&OPERCULAR), &fx::SCIAENOPS_OPERCULAR_JOINTS),
            "joint_reactions",
            "all",
        ))
        .unwrap_err()
        .to_string();
    assert!(
        bad.contains("joint_reactions") && bad.contains("steps"),
        "{bad}"
    );
}

// ---------------------------------------------------------------- the guide's coded example

#[path = "../examples/cranial_elevation.rs"]
mod cranial_elevation;

/// docs/extending.md: the coded cranial elevation preset (examples/cranial_elevation.rs) is
/// well declared, conforms, and reports exactly what the bundled declaration of the same
/// linkage (fixtures/linkages/cranial-elevation.toml) reports.
#[test]
fn the_guides_coded_preset_is_its_declared_linkage() {
    use cranial_elevation::{CRANIAL_ELEVATION, bluegill};
    assert_eq!(CRANIAL_ELEVATION.check(), Ok(()));
    let file: toml::Table = include_str!("../../../fixtures/linkages/cranial-elevation.toml")
        .parse()
        .unwrap();
    let decl = file["linkage"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"].as_str() == Some("cranial-elevation"))
        .unwrap();
    let declared = GenericFourBar.declare(&table(Some(decl))).unwrap().unwrap();
    assert_eq!(declared.id(), CRANIAL_ELEVATION.id());
    let s = bluegill();
    let problems = linkage_core::mechanism::conformance_problems(&CRANIAL_ELEVATION, &s);
    assert!(problems.is_empty(), "{problems:?}");
    let (coded, decl) = (
        CRANIAL_ELEVATION.simulate(&s).unwrap(),
        declared.simulate(&s).unwrap(),
    );
    assert_eq!(coded.summary, decl.summary);
    assert_eq!(coded.labels, decl.labels);
    assert_eq!(coded.step_keys, decl.step_keys);
    assert_eq!(coded.steps, decl.steps);
    let parameters = |m: &dyn Mechanism| {
        m.parameters()
            .iter()
            .map(|p| (p.key.to_string(), p.default.to_string()))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        parameters(&CRANIAL_ELEVATION),
        parameters(declared.as_ref())
    );
    // Same landmarks; the muscle's meanings as declared (`muscle_*_meaning`), not generated.
    let landmarks = |m: &dyn Mechanism| {
        m.landmarks()
            .iter()
            .map(|l| (l.number, l.name.to_string()))
            .collect::<Vec<_>>()
    };
    assert_eq!(landmarks(&CRANIAL_ELEVATION), landmarks(declared.as_ref()));
    for m in [&CRANIAL_ELEVATION as &dyn Mechanism, declared.as_ref()] {
        let crest = m.landmark_by_name("supraoccipital_crest").unwrap();
        assert_eq!(crest.number, 6);
        assert!(
            crest.meaning.starts_with("Supraoccipital crest:"),
            "{}",
            crest.meaning
        );
    }
    // Elevating the neurocranium depresses the hyoid: a KT below 1, as for centrarchids.
    let kt = value(&coded, "hyoid_kt");
    assert!((0.3..1.2).contains(&kt), "{kt}");
    assert!(value(&coded, "input_rotation_deg") > 0.0);
}

/// Issue 24, item 5: a mechanism lists only the parameters its driver uses, and one its
/// driver ignores is an error naming the driver, never silently dropped.
#[test]
fn a_driver_lists_only_the_parameters_it_uses() {
    let keys = |m: &dyn Mechanism| -> Vec<String> {
        m.parameters().iter().map(|p| p.key.to_string()).collect()
    };
    // Muscle-driven (with a tracked point): no input rotation, no link lengths.
    let muscle = load(fx::USER_OPERCULAR_LEVATOR_SCIAENOPS);
    let listed = keys(muscle.mechanism);
    for absent in ["input_rotation_deg", "ground_length", "diagonal", "crossed"] {
        assert!(!listed.iter().any(|k| k == absent), "{absent}: {listed:?}");
    }
    assert!(listed.iter().any(|k| k == "shortening"), "{listed:?}");
    assert!(muscle.mechanism.parameter_aliases().is_empty());
    let s = &muscle.specimens[0];
    for (key, driver) in [
        ("input_rotation_deg", "levator_operculi"),
        ("ground_length", "landmark coordinates"),
        ("opercle_length", "landmark coordinates"),
    ] {
        let e = muscle
            .mechanism
            .simulate(&with(s.clone(), key, 10.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && e.contains(driver), "{key}: {e}");
        assert!(e.contains("driver = \"muscle\""), "{key}: {e}");
        assert!(muscle.mechanism.inapplicable(key).is_some());
    }
    // Rotation-driven with tracked points: the rotation, but no lengths.
    let points = load(fx::USER_ORAL_GAPE_CHEILINUS);
    let listed = keys(points.mechanism);
    assert!(listed.iter().any(|k| k == "input_rotation_deg"));
    assert!(!listed.iter().any(|k| k == "ground_length"), "{listed:?}");
    let e = points
        .mechanism
        .simulate(&with(points.specimens[0].clone(), "ground_length", 2.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("tracked points (lower_jaw_tip, premaxilla_tip)"),
        "{e}"
    );
    // The presets use everything they list; nothing they list is inapplicable.
    for p in oral_hyoid::presets::PRESETS {
        let listed = keys(*p);
        assert!(listed.iter().any(|k| k == "input_rotation_deg"));
        assert!(listed.iter().any(|k| k == "ground_length"));
        assert!(listed.iter().all(|k| p.inapplicable(k).is_none()));
    }
    // A muscle declaration that also sets an input rotation is an error at declaration.
    let mut d = table(
        toml::from_str::<toml::Table>(fx::USER_OPERCULAR_LEVATOR_SCIAENOPS)
            .unwrap()
            .get("linkage"),
    );
    d.insert("input_rotation_deg".into(), ParamValue::Number(5.0));
    let e = UserFourBar::declare(&d).unwrap_err().to_string();
    assert!(
        e.contains("input_rotation_deg") && e.contains("muscle"),
        "{e}"
    );
}

// ---------------------------------------------------------------- prepared replicates

/// The values of `keys` in a report (NaN where absent), as Monte Carlo reads them.
fn values_of(r: &Report, keys: &[linkage_core::mechanism::Key]) -> Vec<u64> {
    keys.iter()
        .map(|k| r.summary_value(k).unwrap_or(f64::NAN).to_bits())
        .collect()
}

/// The length parameters Monte Carlo perturbs: those of a length unit the specimen gives as
/// a non-zero number.
fn perturbed_lengths<'a>(m: &'a dyn Mechanism, s: &Specimen) -> Vec<&'a str> {
    m.parameters()
        .iter()
        .filter(|d| linkage_core::mechanism::is_length_unit(&d.unit))
        .filter(|d| matches!(s.parameters.get(&d.key), Some(ParamValue::Number(x)) if *x != 0.0))
        .map(|d| d.key.as_ref())
        .collect()
}

/// Checks that the prepared replicates of `base` give, for every draw of perturbed
/// landmarks and lengths, exactly what `summarize_keys_into` gives the perturbed specimen
/// (values bit for bit, or the same error); returns how many draws failed.
fn prepared_equals_general(
    m: &dyn Mechanism,
    base: &Specimen,
    keys: &[linkage_core::mechanism::Key],
    spread: f64,
    draws: usize,
    what: &str,
) -> usize {
    let lengths = perturbed_lengths(m, base);
    let Some(mut prepared) = m.prepare_replicates(base, &lengths, keys) else {
        // Only a specimen whose parameters fail has none: every draw fails the general way.
        let mut r = Report::default();
        assert!(
            m.summarize_keys_into(base, &|_| true, &mut r).is_err(),
            "{what}: no prepared replicates for a specimen that simulates"
        );
        return draws;
    };
    let mut state = 0x9e37_79b9_7f4a_7c15_u64 ^ (keys.len() as u64);
    let mut jitter = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        spread * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
    };
    let mut failed = 0;
    let mut report = Report::default();
    for draw in 0..draws {
        let mut work = base.clone();
        for p in work.landmarks.values_mut() {
            *p = Point::new(p.x + jitter(), p.y + jitter());
        }
        let mut given = Vec::new();
        for k in &lengths {
            if let Some(ParamValue::Number(v)) = work.parameters.get_mut(k) {
                *v += jitter();
                given.push(*v);
            }
        }
        let positions: Vec<Point> = work.landmarks.values().copied().collect();
        let mut row = vec![0.0; keys.len()];
        let fast = prepared.evaluate(&positions, &given, &mut row);
        let general = m.summarize_keys_into(&work, &|k| keys.iter().any(|q| q == k), &mut report);
        match (fast, general) {
            (Ok(()), Ok(())) => assert_eq!(
                row.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                values_of(&report, keys),
                "{what}: draw {draw}"
            ),
            (Err(a), Err(b)) => {
                assert_eq!(a, b, "{what}: draw {draw}");
                assert!(row.iter().all(|v| v.is_nan()), "{what}: draw {draw}");
                failed += 1;
            }
            (a, b) => panic!("{what}: draw {draw}: prepared {a:?}, general {b:?}"),
        }
    }
    failed
}

/// `Mechanism::prepare_replicates` is a pure shortcut: on every bundled specimen of every
/// four-bar mechanism (presets, the generic four-bar, user-declared ones, link lengths),
/// with and without joint reactions, for the headline key alone, every key and every other
/// key, with small perturbations and large ones that make replicates fail, its values are
/// those of `summarize_keys_into` bit for bit and its errors the same.
#[test]
fn prepared_replicates_give_exactly_the_general_values_and_errors() {
    let (mut runs, mut failures) = (0, 0);
    for (file, text) in fx::ALL {
        let set = load(text);
        let m = set.mechanism;
        for s in &set.specimens {
            for reactions in ["none", "ends"] {
                let mut s = s.clone();
                s.parameters
                    .insert("joint_reactions", ParamValue::Text(reactions.into()));
                let all: Vec<linkage_core::mechanism::Key> = m
                    .summarize(&s)
                    .unwrap_or_else(|e| panic!("{file} {}: {e}", s.id))
                    .summary
                    .into_iter()
                    .map(|(k, _)| k)
                    .collect();
                let every_other: Vec<_> = all.iter().skip(1).step_by(2).cloned().collect();
                let headline = vec![all[0].clone()];
                for keys in [&headline, &all, &every_other] {
                    for spread in [0.01, 0.5, 3.0] {
                        let what =
                            format!("{file} {} {reactions} {} keys ±{spread}", s.id, keys.len());
                        failures += prepared_equals_general(m, &s, keys, spread, 15, &what);
                        runs += 15;
                    }
                }
            }
        }
    }
    // The large perturbations did make replicates fail (limit positions, degenerate links).
    assert!(failures > 0 && failures < runs, "{failures} of {runs}");
    // The hyoid's other frame, and its sternohyoideus shortening with no input rotation.
    let hyoid = load(fx::HYOID_SCIAENOPS_OCELLATUS);
    let all: Vec<linkage_core::mechanism::Key> = hyoid
        .mechanism
        .summary_quantities()
        .iter()
        .map(|q| q.key.clone())
        .collect();
    for s in &hyoid.specimens {
        let girdle = with_text(s.clone(), "hyoid_kt_frame", "pectoral_girdle");
        let shortening = with(s.clone(), "input_rotation_deg", 0.0);
        for (case, s) in [
            ("pectoral girdle", girdle),
            ("shortening alone", shortening),
        ] {
            for keys in [&all[..1], &all[..]] {
                let what = format!("hyoid {} {case} {} keys", s.id, keys.len());
                prepared_equals_general(hyoid.mechanism, &s, keys, 0.5, 15, &what);
            }
        }
    }
}

/// Parameters that fail, and a missing landmark: prepared replicates fail exactly as the
/// general path does (or leave it to the general path).
#[test]
fn prepared_replicates_fail_as_the_general_path_does() {
    let set = load(fx::OPERCULAR_SCIAENOPS_OCELLATUS);
    let m = set.mechanism;
    let keys: Vec<linkage_core::mechanism::Key> = vec!["kt".into(), "opercular_kt".into()];
    let base = set.specimens[0].clone();
    let mut missing = base.clone();
    let first = missing.landmarks.keys().next().unwrap().clone();
    missing.landmarks.remove(&first);
    let cases = [
        with(base.clone(), "input_rotation_deg", 400.0),
        with(base.clone(), "steps", 0.0),
        with_text(base.clone(), "joint_reactions", "sometimes"),
        missing,
    ];
    for (i, s) in cases.iter().enumerate() {
        let failed = prepared_equals_general(m, s, &keys, 0.01, 5, &format!("case {i}"));
        assert_eq!(failed, 5, "case {i}");
    }
    // A key asked for twice is left to the general path.
    assert!(
        m.prepare_replicates(&base, &[], &["kt".into(), "kt".into()])
            .is_none()
    );
}
