//! Integration tests of the kinematics library: synthetic strikes made by moving a known
//! four-bar (linkage_core) give back its KT with zero rigidity error, and within the expected
//! error under Gaussian digitizing noise; per-frame invariance to mirroring, scaling,
//! translation and rigid motion of the whole head; missing points per frame.

use std::sync::Arc;

use kinematics::in_vivo::InVivoFourBar;
use kinematics::scheme::{
    DEFAULT_RIGIDITY_CV, FourBarJoints, KtLink, Measurement, MeasurementKind, RangeRatio, Scheme,
};
use kinematics::strike::Strike;
use kinematics::{KinematicsError, StrikeKinematics, Warning, measure};
use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths};
use linkage_core::geometry::{Point, Vector, rotate_about};

const NAMES: [&str; 5] = ["p0", "a", "b", "q", "tip"];

/// An oral-jaw-like four-bar turned by `total` radians in `steps` steps: the known truth.
fn known_four_bar() -> FourBar {
    let l = LinkLengths {
        ground: 4.0,
        input: 1.0,
        coupler: 3.5,
        output: 3.0,
    };
    FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap()
}

/// The strike of that motion: joints plus a point `tip` on the output link, each frame
/// moved rigidly as a swimming head moves in the video (turned and shifted a little).
fn synthetic_strike(total: f64, steps: usize) -> (Strike, f64) {
    let mut fb = known_four_bar();
    let b0 = fb.start_pose().joints[2];
    let q = fb.start_pose().joints[3];
    let tip = fb.attach("tip", Link::Output, b0 + (b0 - q) * 0.3);
    let motion = fb.sweep(total, steps).unwrap();
    let names: Arc<[String]> = NAMES.iter().map(|s| s.to_string()).collect();
    let mut s = Strike::new("synthetic", names);
    for (f, pose) in motion.poses.iter().enumerate() {
        let head = |p: Point| {
            let t = f as f64;
            rotate_about(p, Point::origin(), 0.01 * t) + Vector::new(0.3 * t, -0.1 * t)
        };
        let mut pts: Vec<Option<Point>> = pose.joints.iter().map(|&p| Some(head(p))).collect();
        pts.push(Some(head(fb.position(pose, tip))));
        s.push_frame(100 + f as i64, pts).unwrap();
    }
    (s, motion.finite_kt(Link::Output, Link::Input).unwrap())
}

fn scheme() -> Scheme {
    let m = |name: &str, kind| Measurement {
        name: name.into(),
        kind,
    };
    let s = |x: &str| x.to_owned();
    Scheme::new(
        vec![
            m(
                "input_angle",
                MeasurementKind::LinkAngle {
                    link: [s("p0"), s("a")],
                    reference: [s("p0"), s("q")],
                },
            ),
            m(
                "output_angle",
                MeasurementKind::LinkAngle {
                    link: [s("q"), s("b")],
                    reference: [s("p0"), s("q")],
                },
            ),
            m(
                "coupler_angle",
                MeasurementKind::Angle {
                    from: s("a"),
                    vertex: s("b"),
                    to: s("q"),
                },
            ),
            m(
                "gape",
                MeasurementKind::Distance {
                    from: s("a"),
                    to: s("tip"),
                },
            ),
        ],
        vec![RangeRatio {
            name: "kt_in_vivo".into(),
            numerator: "output_angle".into(),
            denominator: "input_angle".into(),
        }],
        Some(FourBarJoints {
            input_pivot: s("p0"),
            input_coupler: s("a"),
            coupler_output: s("b"),
            output_pivot: s("q"),
            kt_link: KtLink::Output,
        }),
        DEFAULT_RIGIDITY_CV,
    )
    .unwrap()
}

fn fb(k: &StrikeKinematics) -> &InVivoFourBar {
    k.four_bar.as_ref().unwrap()
}

#[test]
fn a_known_four_bar_gives_back_its_kt_and_no_rigidity_error() {
    let (strike, kt) = synthetic_strike(30f64.to_radians(), 10);
    let k = measure(&scheme(), &strike).unwrap();
    let f = fb(&k);
    assert!(k.warnings.is_empty(), "{:?}", k.warnings);
    assert!(
        (f.kt_range.unwrap() - kt).abs() < 1e-9,
        "{:?} vs {kt}",
        f.kt_range
    );
    assert!(
        (f.model_kt.unwrap() - kt).abs() < 1e-9,
        "{:?} vs {kt}",
        f.model_kt
    );
    assert!((k.ratios[0].value.unwrap() - kt).abs() < 1e-9);
    for r in &f.rigidity {
        assert!(r.cv.unwrap() < 1e-12, "{r:?}");
        assert_eq!(r.frames, 11);
    }
    let lengths = known_four_bar().lengths().as_array();
    for (r, l) in f.rigidity.iter().zip(lengths) {
        assert!((r.mean.unwrap() - l).abs() < 1e-12);
    }
    // The input turns 30°, monotonically: the opening phase is the whole strike.
    assert!((f.opening_input_rotation.unwrap() - 30f64.to_radians()).abs() < 1e-9);
    assert_eq!((f.opening_end_frame, f.opening_frames), (Some(110), 11));
    // The output of this linkage turns almost linearly with the input over 30°, so the slope
    // over the opening phase is the finite KT within a few percent.
    let slope = f.kt_slope.unwrap();
    assert!((slope - kt).abs() < 0.05 * kt, "{slope} vs {kt}");
    let input = k.series("input_rotation").unwrap();
    assert_eq!(input.summary.first, Some(0.0));
    assert_eq!(input.summary.peak_frame, Some(110));
}

#[test]
fn the_coupler_can_be_the_kt_link_as_the_oral_jaw_maxilla() {
    let motion = known_four_bar().sweep(30f64.to_radians(), 10).unwrap();
    let coupler_kt = motion.finite_kt(Link::Coupler, Link::Input).unwrap();
    let (strike, _) = synthetic_strike(30f64.to_radians(), 10);
    let base = scheme();
    let joints = FourBarJoints {
        kt_link: KtLink::Coupler,
        ..base.four_bar().unwrap().clone()
    };
    let s = Scheme::new(
        base.measurements().to_vec(),
        vec![],
        Some(joints),
        DEFAULT_RIGIDITY_CV,
    )
    .unwrap();
    let k = measure(&s, &strike).unwrap();
    let f = fb(&k);
    assert_eq!(f.kt_link, KtLink::Coupler);
    assert!(
        (f.kt_range.unwrap() - coupler_kt.abs()).abs() < 1e-9,
        "{:?} {coupler_kt}",
        f.kt_range
    );
    assert!((f.model_kt.unwrap() - coupler_kt).abs() < 1e-9);
    let coupler = k.series("coupler_rotation").unwrap();
    assert!((coupler.values[10].unwrap() - motion.total_rotation(Link::Coupler)).abs() < 1e-9);
}

/// A seeded normal generator (splitmix64 and Box–Muller): no dependency for one test.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn sample(&mut self, sd: f64) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        sd * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[test]
fn noisy_digitizing_gives_kt_within_the_expected_error() {
    let (strike, kt) = synthetic_strike(30f64.to_radians(), 10);
    let sigma = 0.005; // per coordinate, in link units (the input link is 1)
    let [ground, input, _, output] = known_four_bar().lengths().as_array();
    // A link direction from two points with independent errors σ has SD √2·σ/L; a rotation
    // relative to the ground and from the first frame differences four such directions.
    let rot_sd = |l: f64| {
        (2.0 * (2.0 * sigma * sigma / (l * l) + 2.0 * sigma * sigma / (ground * ground))).sqrt()
    };
    let total_in = 30f64.to_radians();
    let total_out = kt * total_in;
    // The range picks extremes of noisy values: allow two rotation SDs per range.
    let rel_sd = ((2.0 * rot_sd(input) / total_in).powi(2)
        + (2.0 * rot_sd(output) / total_out).powi(2))
    .sqrt();
    let bound = 4.0 * rel_sd * kt;
    let mut errors = Vec::new();
    for seed in 0..40u64 {
        let mut rng = Normal(seed);
        let noisy = strike.map_points(|p| p + Vector::new(rng.sample(sigma), rng.sample(sigma)));
        let k = measure(&scheme(), &noisy).unwrap();
        let f = fb(&k);
        let e = f.kt_range.unwrap() - kt;
        assert!(e.abs() < bound, "seed {seed}: error {e} beyond {bound}");
        assert!((f.kt_slope.unwrap() - kt).abs() < bound + 0.05 * kt);
        for r in &f.rigidity {
            assert!(r.cv.unwrap() > 0.0 && r.cv.unwrap() < 0.05);
        }
        errors.push(e);
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(mean.abs() < bound / 2.0, "mean error {mean}");
    assert!(
        errors.iter().any(|e| e.abs() > 1e-6),
        "noise must change the KT"
    );
}

#[test]
fn measurements_are_invariant_to_mirror_scale_translation_and_head_motion() {
    let (strike, _) = synthetic_strike(25f64.to_radians(), 8);
    let base = measure(&scheme(), &strike).unwrap();
    let scale = 2.5;
    let mirrored = strike.map_points(|p| Point::new(-p.x * scale + 40.0, p.y * scale - 7.0));
    let m = measure(&scheme(), &mirrored).unwrap();
    assert_eq!(fb(&m).mode, Some(AssemblyMode::Right));
    for (a, b) in base.series.iter().zip(&m.series) {
        let factor = match a.unit {
            kinematics::scheme::Unit::Length => scale,
            kinematics::scheme::Unit::Angle => 1.0,
        };
        for (x, y) in a.values.iter().zip(&b.values) {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!(
                (x * factor - y).abs() < 1e-9 * (1.0 + y.abs()),
                "{}: {x} vs {y}",
                a.name
            );
        }
    }
    for (a, b) in [
        (fb(&base).kt_range, fb(&m).kt_range),
        (fb(&base).kt_slope, fb(&m).kt_slope),
        (fb(&base).model_kt, fb(&m).model_kt),
        (base.ratios[0].value, m.ratios[0].value),
    ] {
        assert!((a.unwrap() - b.unwrap()).abs() < 1e-9);
    }
    // A different rigid motion in every frame (the fish swims) changes no angle and no KT.
    let frames: Vec<i64> = strike.frames().to_vec();
    let mut moved = Strike::new("moved", strike.landmarks().clone());
    for (f, &n) in frames.iter().enumerate() {
        let turn = 0.3 * (f as f64).sin();
        let pts = (0..NAMES.len()).map(|l| {
            strike
                .point(f, l)
                .map(|p| rotate_about(p, Point::new(1.0, 2.0), turn) + Vector::new(f as f64, 0.5))
        });
        moved.push_frame(n, pts).unwrap();
    }
    let w = measure(&scheme(), &moved).unwrap();
    for (a, b) in base.series.iter().zip(&w.series) {
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!((x.unwrap() - y.unwrap()).abs() < 1e-9, "{}", a.name);
        }
    }
    assert!((fb(&base).kt_range.unwrap() - fb(&w).kt_range.unwrap()).abs() < 1e-9);
}

/// `strike` with landmark `name` missing in frame index `frame`.
fn without(strike: &Strike, name: &str, frame: usize) -> Strike {
    let li = strike.landmark_index(name).unwrap();
    let mut out = Strike::new(strike.id.clone(), strike.landmarks().clone());
    for (f, &n) in strike.frames().iter().enumerate() {
        let pts = (0..strike.landmarks().len()).map(|l| {
            if f == frame && l == li {
                None
            } else {
                strike.point(f, l)
            }
        });
        out.push_frame(n, pts).unwrap();
    }
    out
}

#[test]
fn missing_points_leave_only_their_frames_absent() {
    let (strike, kt) = synthetic_strike(30f64.to_radians(), 10);
    let k = measure(&scheme(), &without(&strike, "tip", 4)).unwrap();
    let gape = k.series("gape").unwrap();
    assert_eq!(gape.values[4], None);
    assert_eq!(gape.summary.frames, 10);
    assert!(
        k.series("input_angle")
            .unwrap()
            .values
            .iter()
            .all(Option::is_some)
    );
    assert!((fb(&k).kt_range.unwrap() - kt).abs() < 1e-9);

    // A joint missing mid-strike: that frame's rotations and lengths are absent, the KT stays.
    let k = measure(&scheme(), &without(&strike, "b", 5)).unwrap();
    assert_eq!(k.series("output_rotation").unwrap().values[5], None);
    assert_eq!(k.series("coupler_length").unwrap().values[5], None);
    assert!(k.series("ground_length").unwrap().values[5].is_some());
    assert!((fb(&k).kt_range.unwrap() - kt).abs() < 1e-9);
    assert_eq!(fb(&k).opening_frames, 10);

    // Missing in the first frame: no rotations are counted from a guessed start.
    let k = measure(&scheme(), &without(&strike, "a", 0)).unwrap();
    assert!(
        matches!(&k.warnings[0], Warning::FirstFrameIncomplete { landmarks } if landmarks == &["a"])
    );
    assert!(
        k.series("input_rotation")
            .unwrap()
            .values
            .iter()
            .all(Option::is_none)
    );
    assert_eq!((fb(&k).kt_range, fb(&k).model_kt), (None, None));
    assert_eq!(k.series("input_angle").unwrap().summary.first, None);
}

#[test]
fn a_non_rigid_link_is_flagged_and_unknown_landmarks_are_errors() {
    let (strike, _) = synthetic_strike(30f64.to_radians(), 10);
    let ai = strike.landmark_index("a").unwrap();
    let mut stretched = Strike::new("s", strike.landmarks().clone());
    for (f, &n) in strike.frames().iter().enumerate() {
        let stretch = 1.0 + 0.03 * f as f64; // the coupler end of the input drifts outwards
        let pts = (0..NAMES.len()).map(|l| {
            let p = strike.point(f, l)?;
            Some(if l == ai {
                let p0 = strike.point(f, 0)?;
                p0 + (p - p0) * stretch
            } else {
                p
            })
        });
        stretched.push_frame(n, pts).unwrap();
    }
    let k = measure(&scheme(), &stretched).unwrap();
    assert!(k.warnings.iter().any(|w| matches!(
        w,
        Warning::NotRigid {
            link: Link::Input,
            ..
        }
    )));
    assert!(
        k.warnings
            .iter()
            .any(|w| w.to_string().contains("input link is not rigid"))
    );

    let names: Arc<[String]> = vec!["p0".to_owned()].into();
    let mut lone = Strike::new("lone", names);
    lone.push_frame(0, [None]).unwrap();
    let e = measure(&scheme(), &lone).unwrap_err();
    assert!(
        matches!(e, KinematicsError::UnknownLandmark { ref landmark, .. } if landmark == "a"),
        "{e}"
    );
    let empty = Strike::new("empty", strike.landmarks().clone());
    assert!(matches!(
        measure(&scheme(), &empty),
        Err(KinematicsError::NoFrames { .. })
    ));
}

/// A rotation-driven probe mechanism: its `kt` is the rotation it was given (degrees) over
/// 10, and it reports where its `hinge` landmark was, so a test sees what it was handed.
struct Probe {
    rotation: bool,
}

static PROBE_LANDMARKS: [linkage_core::mechanism::LandmarkDef; 2] = [
    linkage_core::mechanism::LandmarkDef::new(1, "hinge", "the input pivot"),
    linkage_core::mechanism::LandmarkDef::new(2, "far", "the input-coupler joint"),
];

impl linkage_core::mechanism::Mechanism for Probe {
    fn id(&self) -> &str {
        if self.rotation {
            "probe"
        } else {
            "probe-muscle"
        }
    }
    fn description(&self) -> &str {
        "a test probe"
    }
    fn landmarks(&self) -> &[linkage_core::mechanism::LandmarkDef] {
        &PROBE_LANDMARKS
    }
    fn parameters(&self) -> &[linkage_core::mechanism::ParameterDef] {
        static ROTATION: std::sync::LazyLock<[linkage_core::mechanism::ParameterDef; 1]> =
            std::sync::LazyLock::new(|| {
                [linkage_core::mechanism::ParameterDef {
                    key: "input_rotation_deg".into(),
                    default: linkage_core::mechanism::ParamValue::Number(10.0),
                    unit: "deg".into(),
                    meaning: "rotation".into(),
                }]
            });
        if self.rotation { &ROTATION[..] } else { &[] }
    }
    fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
        &[]
    }
    fn step_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
        &[]
    }
    fn inapplicable(&self, key: &str) -> Option<String> {
        (!self.rotation && key == "input_rotation_deg")
            .then(|| "its driver is a muscle (driver = \"muscle\")".to_owned())
    }
    fn simulate(
        &self,
        s: &linkage_core::mechanism::Specimen,
    ) -> Result<linkage_core::report::Report, linkage_core::mechanism::MechanismError> {
        let hinge = s.landmark("hinge")?;
        s.landmark("far")?;
        let mut r = linkage_core::report::Report::default();
        r.push_summary("kt", s.number_or("input_rotation_deg", 10.0)? / 10.0);
        r.push_summary("hinge_x", hinge.x);
        Ok(r)
    }
}

/// The strike mirrored (x negated): the same fish facing the other way.
fn mirrored(strike: &Strike) -> Strike {
    let mut m = Strike::new(strike.id.clone(), Arc::clone(strike.landmarks()));
    for (f, &number) in strike.frames().iter().enumerate() {
        let pts = (0..strike.landmarks().len())
            .map(|l| strike.point(f, l).map(|p| Point::new(-p.x, p.y)));
        m.push_frame(number, pts).unwrap();
    }
    m
}

#[test]
fn a_mechanism_models_the_first_frame_turned_by_the_opening_rotation() {
    use kinematics::model::{MechanismModel, ModelError, RotationSense};
    let (strike, _) = synthetic_strike(30f64.to_radians(), 10);
    let map = [
        ("hinge".to_owned(), "p0".to_owned()),
        ("far".to_owned(), "a".to_owned()),
    ];
    let probe = Probe { rotation: true };
    for (s, sense, kt) in [
        (strike.clone(), RotationSense::Opening, 3.0),
        (mirrored(&strike), RotationSense::Opening, 3.0),
        (strike.clone(), RotationSense::CounterClockwise, 3.0),
        // The mirrored strike turns clockwise in the file's coordinates.
        (mirrored(&strike), RotationSense::CounterClockwise, -3.0),
    ] {
        let model = MechanismModel::new(&probe, &map, sense).unwrap();
        let k = measure(&scheme(), &s).unwrap();
        let (out, why) = model.compare(&s, &k);
        assert_eq!(why, None);
        assert_eq!(out.mechanism, "probe");
        assert!((out.kt.unwrap() - kt).abs() < 1e-9, "{sense:?}: {out:?}");
        // The first frame's input pivot, through the map.
        let specimen = model.specimen(&s, 30.0);
        assert_eq!(specimen.landmarks["hinge"], s.point(0, 0).unwrap());
        assert_eq!(specimen.id, s.id);
    }
    // A landmark of the mechanism (not a four-bar joint) missing in the first frame: no KT,
    // and why; the in-vivo four-bar is unaffected.
    let lost = without(&strike, "tip", 0);
    let to_tip = [
        ("hinge".to_owned(), "p0".to_owned()),
        ("far".to_owned(), "tip".to_owned()),
    ];
    let model = MechanismModel::new(&probe, &to_tip, RotationSense::Opening).unwrap();
    let k = measure(&scheme(), &lost).unwrap();
    let (out, why) = model.compare(&lost, &k);
    assert_eq!(out.kt, None);
    assert!(why.unwrap().contains("`far`"));
    assert!(k.four_bar.unwrap().model_kt.is_some());
    // Not rotation-driven, or a map naming a landmark it lacks: refused.
    let muscle = Probe { rotation: false };
    let e = MechanismModel::new(&muscle, &map, RotationSense::Opening).unwrap_err();
    assert!(matches!(&e, ModelError::NotRotationDriven { .. }));
    assert!(e.to_string().contains("driver = \"muscle\""), "{e}");
    let bad = [("hinj".to_owned(), "p0".to_owned())];
    assert!(matches!(
        MechanismModel::new(&probe, &bad, RotationSense::Opening),
        Err(ModelError::UnknownLandmark { landmark, .. }) if landmark == "hinj"
    ));
}
