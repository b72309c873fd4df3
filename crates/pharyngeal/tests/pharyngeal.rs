//! Integration tests of PharyngoModel 2.0: reproduction of Tables 4 and 5 from Table 3,
//! a per-step snapshot, properties (zero motion, linear forces, mirror/rotation invariance,
//! virtual work) and errors.

use std::collections::{BTreeMap, BTreeSet};

use jawlink_fixtures::pharyngeal::{Table3Fish, published_results, table3};
use jawlink_fixtures::snapshot::sig6;
use linkage_core::prelude::*;
use pharyngeal::PharyngealJaw;

/// The studies the docs quote (`cargo run -p pharyngeal --example reproduction`), shared so
/// that this test checks the same band.
#[path = "../examples/evidence/mod.rs"]
mod evidence;

fn specimen(fish: &Table3Fish) -> Specimen {
    let mut s = Specimen::new(format!("fish-{}", fish.fish));
    for (n, &(x, y)) in fish.landmarks.iter().enumerate() {
        let def = PharyngealJaw
            .landmark_by_number(n as u32 + 1)
            .expect("landmark");
        s.landmarks.insert(def.name.to_string(), Point::new(x, y));
    }
    s
}

fn fish(n: u32) -> Table3Fish {
    table3()[(n - 1) as usize]
}

fn simulate(f: &Table3Fish) -> Report {
    PharyngealJaw.simulate(&specimen(f)).expect("simulates")
}

fn with_params(f: &Table3Fish, params: &[(&str, f64)]) -> Specimen {
    let mut s = specimen(f);
    for (k, v) in params {
        s.parameters.insert(k.to_string(), ParamValue::Number(*v));
    }
    s
}

/// Why a published cell is not reproduced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reason {
    /// Fish 1's published column does not come from its Table 3 coordinates (its LP
    /// contraction 0.28 implies |1-4| = 2.8 where Table 3 gives 2.51).
    Fish1,
    /// Only with `insertion_angles = "geometric"`: the cell depends on PharyngoModel 2.0's
    /// insertion-angle bookkeeping (rule R1: the initial LP angle read with the final LP
    /// length, LE and OP angles moved by the change of the LP angle; docs/pharyngeal-model.md).
    Drift,
    /// Within the effect of Table 3's rounding to 0.01 (checked below: the published value
    /// lies inside the band of model values over seeded Monte Carlo draws of all 24
    /// coordinates within ±0.005 of their printed values).
    Rounding,
}
use Reason::*;

/// Every published cell of fish 1-4 that the model (default `insertion_angles =
/// "pharyngomodel"`) does not reproduce within half the printed last digit: `(fish, key,
/// reason)`, with the published and model values.
const KNOWN_DEVIATIONS: &[(u32, &str, Reason)] = &[
    (1, "lp_contraction", Fish1),                   // 0.28 vs 0.251
    (1, "od_contraction", Fish1),                   // 0.31 vs 0.355
    (2, "od_contraction", Rounding),                // 0.42 vs 0.429
    (1, "od_percent", Fish1),                       // 0.15 vs 0.198
    (2, "od_percent", Rounding),                    // 0.2 vs 0.206
    (1, "le_contraction", Fish1),                   // 0.3 vs 0.395
    (3, "le_contraction", Rounding),                // 0.2 vs 0.195
    (1, "le_percent", Fish1),                       // 0.08 vs 0.104
    (1, "lp_ema_initial", Fish1),                   // 0.29 vs 0.439
    (4, "lp_ema_initial", Rounding),                // 0.46 vs 0.468
    (1, "lp_ema_end", Fish1),                       // 0.39 vs 0.532
    (1, "le_ema_initial", Fish1),                   // 0.06 vs 0.140
    (1, "le_ema_end", Fish1),                       // 0.11 vs 0.202
    (1, "op_ema_initial", Fish1),                   // 0.52 vs 0.550
    (4, "op_ema_initial", Rounding),                // 0.59 vs 0.599
    (1, "op_ema_end", Fish1),                       // 0.58 vs 0.607
    (2, "op_ema_end", Rounding),                    // 0.64 vs 0.645
    (1, "od_ema_initial", Fish1),                   // -0.06 vs -0.172
    (1, "od_ema_end", Fish1),                       // -0.18 vs -0.288
    (1, "gape_initial", Fish1),                     // 0.37 vs 0.152
    (4, "gape_initial", Rounding),                  // 0.45 vs 0.444
    (1, "gape_closed", Fish1),                      // 0.13 vs -0.084
    (2, "gape_closed", Rounding),                   // 0.43 vs 0.421
    (1, "bite_vector_distance", Fish1),             // 0.3 vs 0.324
    (2, "bite_vector_distance", Rounding),          // 0.46 vs 0.468
    (3, "bite_vector_distance", Rounding),          // 0.21 vs 0.204
    (1, "bite_vector_angle_deg", Fish1),            // 14.6 vs 22.19
    (2, "bite_vector_angle_deg", Rounding),         // 18.7 vs 18.91
    (3, "bite_vector_angle_deg", Rounding),         // 14 vs 13.73
    (4, "bite_vector_angle_deg", Rounding),         // 20.2 vs 20.68
    (1, "eb4_rotation_deg", Fish1),                 // 17.4 vs 20.45
    (2, "eb4_rotation_deg", Rounding),              // 22.6 vs 22.96
    (3, "eb4_rotation_deg", Rounding),              // 15.7 vs 15.61
    (1, "pb3_rotation_deg", Fish1),                 // 8 vs 8.69
    (2, "pb3_rotation_deg", Rounding),              // 12.3 vs 12.60
    (3, "pb3_rotation_deg", Rounding),              // 7 vs 6.93
    (1, "kt", Fish1),                               // 0.46 vs 0.425
    (2, "kt", Rounding),                            // 0.54 vs 0.549
    (3, "kt", Rounding),                            // 0.45 vs 0.444
    (1, "bite_force_lever", Fish1),                 // 0.13 vs -0.369
    (2, "bite_force_lever", Rounding),              // -0.08 vs -0.091
    (3, "bite_force_lever", Rounding),              // 0.05 vs 0.059
    (1, "bite_force_linkage", Fish1),               // 2.49 vs 2.242
    (1, "bite_force_total", Fish1),                 // 2.62 vs 1.873
    (2, "bite_force_total", Rounding),              // 2.25 vs 2.229
    (3, "bite_force_total", Rounding),              // 2.52 vs 2.525
    (1, "torque_lp_initial", Fish1),                // 0.46 vs 0.693
    (1, "torque_lp_end", Fish1),                    // 0.62 vs 0.840
    (1, "torque_le_initial", Fish1),                // 0.18 vs 0.444
    (4, "torque_le_initial", Rounding),             // 0.27 vs 0.284
    (1, "torque_le_end", Fish1),                    // 0.36 vs 0.638
    (2, "torque_le_end", Rounding),                 // 0.58 vs 0.585
    (1, "torque_od_initial", Fish1),                // 0.11 vs 0.318
    (3, "torque_od_initial", Rounding),             // 0.15 vs 0.159
    (4, "torque_od_initial", Rounding),             // 0.21 vs 0.215
    (1, "torque_od_end", Fish1),                    // 0.34 vs 0.532
    (2, "torque_od_end", Rounding),                 // 0.38 vs 0.387
    (3, "torque_od_end", Rounding),                 // 0.37 vs 0.377
    (1, "torque_op_initial", Fish1),                // 0.83 vs 0.869
    (2, "torque_op_initial", Rounding),             // 0.83 vs 0.823
    (3, "torque_op_initial", Rounding),             // 0.74 vs 0.746
    (1, "torque_op_end", Fish1),                    // 0.92 vs 0.959
    (2, "torque_op_end", Rounding),                 // 0.95 vs 0.945
    (1, "bite_force_lever_lp_initial", Fish1),      // 0.19 vs 0.142
    (2, "bite_force_lever_lp_initial", Rounding),   // 0.23 vs 0.224
    (1, "bite_force_lever_lp_end", Fish1),          // 0.11 vs -0.032
    (2, "bite_force_lever_lp_end", Rounding),       // 0.04 vs 0.032
    (1, "bite_force_lever_le_initial", Fish1),      // 0.04 vs 0.045
    (2, "bite_force_lever_le_initial", Rounding),   // 0.07 vs 0.064
    (1, "bite_force_lever_le_end", Fish1),          // 0.03 vs -0.012
    (1, "bite_force_lever_od_initial", Fish1),      // -0.06 vs -0.172
    (1, "bite_force_lever_od_end", Fish1),          // -0.18 vs -0.288
    (1, "bite_force_lever_op_initial", Fish1),      // 0.34 vs 0.178
    (2, "bite_force_lever_op_initial", Rounding),   // 0.31 vs 0.305
    (1, "bite_force_lever_op_end", Fish1),          // 0.17 vs -0.037
    (3, "bite_force_lever_op_end", Rounding),       // 0.15 vs 0.156
    (1, "bite_force_linkage_lp_initial", Fish1),    // 0.47 vs 0.463
    (2, "bite_force_linkage_lp_initial", Rounding), // 0.5 vs 0.495
    (1, "bite_force_linkage_lp_end", Fish1),        // 0.49 vs 0.320
    (1, "bite_force_linkage_le_initial", Fish1),    // 0.52 vs 0.575
    (1, "bite_force_linkage_le_end", Fish1),        // 0.58 vs 0.455
    (2, "bite_force_linkage_le_end", Rounding),     // 0.58 vs 0.573
    (4, "bite_force_linkage_le_end", Rounding),     // 0.48 vs 0.486
    (1, "bite_force_linkage_od_initial", Fish1),    // 0.67 vs 0.743
    (1, "bite_force_linkage_od_end", Fish1),        // 0.74 vs 0.681
    (1, "bite_force_linkage_op_initial", Fish1),    // 0.43 vs 0.591
    (4, "bite_force_linkage_op_initial", Rounding), // 0.61 vs 0.604
    (1, "bite_force_linkage_op_end", Fish1),        // 0.67 vs 0.786
];

/// Cells that only PharyngoModel 2.0's insertion-angle bookkeeping (rule R1, the default
/// `insertion_angles = "pharyngomodel"`) reproduces: with `"geometric"` they deviate (Drift).
const BOOKKEEPING_CELLS: &[(u32, &str)] = &[
    (2, "lp_ema_initial"),                // 0.41
    (3, "lp_ema_initial"),                // 0.31
    (2, "le_ema_end"),                    // 0.2
    (3, "le_ema_end"),                    // 0.08
    (4, "le_ema_end"),                    // 0.18
    (3, "op_ema_end"),                    // 0.64
    (4, "op_ema_end"),                    // 0.68
    (2, "bite_force_linkage"),            // 2.32
    (3, "bite_force_linkage"),            // 2.47
    (4, "bite_force_linkage"),            // 2.28
    (4, "bite_force_total"),              // 2.08
    (2, "torque_lp_initial"),             // 0.61
    (3, "torque_lp_initial"),             // 0.42
    (4, "torque_lp_initial"),             // 0.61
    (3, "torque_le_end"),                 // 0.21
    (4, "torque_le_end"),                 // 0.47
    (3, "torque_op_end"),                 // 0.85
    (4, "torque_op_end"),                 // 0.89
    (3, "bite_force_lever_lp_initial"),   // 0.18
    (4, "bite_force_lever_lp_initial"),   // 0.16
    (3, "bite_force_lever_le_end"),       // 0.02
    (2, "bite_force_lever_op_end"),       // 0.04
    (3, "bite_force_linkage_lp_initial"), // 0.44
    (4, "bite_force_linkage_lp_initial"), // 0.44
    (2, "bite_force_linkage_lp_end"),     // 0.43
    (3, "bite_force_linkage_lp_end"),     // 0.45
    (4, "bite_force_linkage_lp_end"),     // 0.36
    (2, "bite_force_linkage_op_end"),     // 0.66
    (3, "bite_force_linkage_op_end"),     // 0.73
    (4, "bite_force_linkage_op_end"),     // 0.79
];

/// Drift-dependent cells that R1 misses within Table 3 rounding (reason Rounding above) and
/// the geometric angles miss by the drift (reason Drift there).
const BOOKKEEPING_ROUNDED_CELLS: &[(u32, &str)] = &[
    (4, "lp_ema_initial"),
    (2, "op_ema_end"),
    (2, "bite_force_total"),
    (3, "bite_force_total"),
    (2, "torque_le_end"),
    (2, "torque_op_end"),
    (2, "bite_force_lever_lp_initial"),
    (2, "bite_force_linkage_lp_initial"),
    (2, "bite_force_linkage_le_end"),
    (4, "bite_force_linkage_le_end"),
];

/// Cells that the geometric angles reproduce and R1 misses (by rounding: 0.1565 vs 0.15).
const GEOMETRIC_ONLY_CELLS: &[(u32, &str)] = &[(3, "bite_force_lever_op_end")];

fn simulate_in(f: &Table3Fish, mode: &str) -> Report {
    let mut s = specimen(f);
    s.parameters
        .insert("insertion_angles", ParamValue::Text(mode.into()));
    PharyngealJaw.simulate(&s).expect("simulates")
}

/// Draws of the Monte Carlo rounding band in the test (the example uses 20000; with this
/// seed every cell of fish 2-4 that is inside the 20000-draw band is inside from 150 draws
/// on: `cargo run --release -p pharyngeal --example reproduction -- 150`).
const BAND_DRAWS: usize = 150;
/// The example's seed (`examples/reproduction.rs`), fish n drawing from `SEED + n`.
const BAND_SEED: u64 = 2006;

fn mode_of(mode: &str) -> pharyngeal::insertion::InsertionAngles {
    pharyngeal::insertion::InsertionAngles::parse(mode).expect("a mode")
}

/// Compares every published cell with the model in `mode`; every deviation must be in
/// `known` and every cell in `known` must deviate; a Rounding cell must lie inside the
/// Monte Carlo band of Table 3's rounding. Returns the reproduced count per fish and the
/// number of cells of each of fish 2-4 inside the band.
fn check_reproduction(
    mode: &str,
    known: &BTreeMap<(u32, &str), Reason>,
) -> (BTreeMap<u32, usize>, BTreeMap<u32, usize>) {
    let cells = published_results();
    assert_eq!(cells.len(), 220, "55 published cells for each of fish 1-4");
    let reports: BTreeMap<u32, Report> =
        (1..=4).map(|n| (n, simulate_in(&fish(n), mode))).collect();
    let mut failing = BTreeSet::new();
    let mut reproduced = BTreeMap::<u32, usize>::new();
    /// A fish's published cells and the rounding band of each.
    type Bands = (
        Vec<jawlink_fixtures::pharyngeal::PublishedCell>,
        Vec<(f64, f64)>,
    );
    let bands: BTreeMap<u32, Bands> = (2..=4)
        .map(|n| {
            let fish_cells = evidence::cells_of(n);
            let (band, drawn) = evidence::rounding_band(
                &fish(n),
                &fish_cells,
                mode_of(mode),
                BAND_DRAWS,
                BAND_SEED + n as u64,
            );
            assert_eq!(drawn, BAND_DRAWS, "every draw simulates");
            (n, (fish_cells, band))
        })
        .collect();
    let inside: BTreeMap<u32, usize> = bands
        .iter()
        .map(|(&n, (c, b))| {
            (
                n,
                c.iter()
                    .zip(b)
                    .filter(|(c, b)| evidence::inside(c, **b))
                    .count(),
            )
        })
        .collect();
    for c in &cells {
        let v = reports[&c.fish]
            .summary_value(c.key)
            .unwrap_or_else(|| panic!("fish {}: no summary value `{}`", c.fish, c.key));
        let gap = (v - c.value).abs();
        if gap <= c.tolerance() + 1e-9 {
            *reproduced.entry(c.fish).or_default() += 1;
        } else {
            failing.insert((c.fish, c.key));
            if known.get(&(c.fish, c.key)) == Some(&Rounding) {
                let (fish_cells, band) = &bands[&c.fish];
                let i = fish_cells
                    .iter()
                    .position(|f| f.key == c.key)
                    .expect("cell");
                let (lo, hi) = band[i];
                assert!(
                    evidence::inside(c, band[i]),
                    "fish {} {}: published {} outside the rounding band {lo} … {hi}",
                    c.fish,
                    c.key,
                    c.value
                );
            }
        }
    }
    let listed: BTreeSet<(u32, &str)> = known.keys().copied().collect();
    let newly_matching: Vec<_> = listed.difference(&failing).collect();
    let newly_broken: Vec<_> = failing.difference(&listed).collect();
    assert!(
        newly_matching.is_empty() && newly_broken.is_empty(),
        "{mode}: now reproduced, remove from the known deviations: {newly_matching:?}; \
         newly broken cells: {newly_broken:?}"
    );
    let total: usize = reproduced.values().sum();
    println!(
        "{mode}: reproduced {total} of {} published cells of fish 1-4 (per fish: {reproduced:?})",
        cells.len()
    );
    assert_eq!(total, cells.len() - known.len());
    println!("{mode}: published cells inside the rounding band (fish 2-4): {inside:?}");
    (reproduced, inside)
}

#[test]
fn reproduces_tables_4_and_5() {
    let known: BTreeMap<(u32, &str), Reason> = KNOWN_DEVIATIONS
        .iter()
        .map(|&(f, k, r)| ((f, k), r))
        .collect();
    assert_eq!(
        known.len(),
        KNOWN_DEVIATIONS.len(),
        "duplicate known deviation"
    );
    let (per_fish, inside) = check_reproduction("pharyngomodel", &known);
    assert_eq!(per_fish.values().sum::<usize>(), 132);
    // Every published cell of fish 2-4 lies inside the band of Table 3's rounding.
    assert_eq!(inside.values().copied().collect::<Vec<_>>(), [55, 55, 55]);
    // The default is the PharyngoModel bookkeeping.
    assert_eq!(
        simulate(&fish(2)).summary,
        simulate_in(&fish(2), "pharyngomodel").summary
    );
}

/// The geometric angles: the bookkeeping cells deviate (Drift), the geometric-only cells
/// are reproduced, everything else as in the default mode.
#[test]
fn reproduces_tables_4_and_5_with_geometric_angles() {
    let mut known: BTreeMap<(u32, &str), Reason> = KNOWN_DEVIATIONS
        .iter()
        .map(|&(f, k, r)| ((f, k), r))
        .collect();
    for cell in GEOMETRIC_ONLY_CELLS {
        assert!(known.remove(cell).is_some(), "{cell:?}");
    }
    for &cell in BOOKKEEPING_CELLS {
        assert!(known.insert(cell, Drift).is_none(), "{cell:?}");
    }
    for &cell in BOOKKEEPING_ROUNDED_CELLS {
        assert_eq!(known.insert(cell, Drift), Some(Rounding), "{cell:?}");
    }
    let (per_fish, inside) = check_reproduction("geometric", &known);
    assert_eq!(per_fish.values().sum::<usize>(), 103);
    // The 13 drift-dependent cells of each fish lie outside the band: the drift is no
    // rounding effect.
    assert_eq!(inside.values().copied().collect::<Vec<_>>(), [42, 42, 42]);
}

#[test]
fn summary_has_every_published_key() {
    let keys: BTreeSet<&str> = PharyngealJaw
        .summary_quantities()
        .iter()
        .map(|q| q.key.as_ref())
        .collect();
    for c in published_results() {
        assert!(
            keys.contains(c.key),
            "{} missing from summary_quantities",
            c.key
        );
    }
    let r = simulate(&fish(2));
    for (k, v) in &r.summary {
        assert!(v.is_finite(), "{k}");
        assert!(keys.contains(k.as_ref()), "{k} not described");
    }
    let steps: Vec<&str> = PharyngealJaw
        .step_quantities()
        .iter()
        .map(|q| q.key.as_ref())
        .collect();
    let report_keys: Vec<&str> = r.step_keys.iter().map(|k| k.as_ref()).collect();
    // The default rows: every declared column but the joint reactions of "steps" (last).
    assert_eq!(steps[..report_keys.len()], report_keys[..]);
    assert!(
        steps[report_keys.len()..]
            .iter()
            .all(|k| k.starts_with("joint_"))
    );
    assert_eq!(report_keys[0], "lp_shortening_percent");
    assert_eq!(r.steps.len(), 21);
    assert_eq!(PharyngealJaw.id(), "pharyngeal");
    assert_eq!(
        PharyngealJaw.landmark_by_number(7).unwrap().name,
        "pb3_canine_tip"
    );
}

#[test]
fn fish_2_steps_snapshot() {
    let r = simulate(&fish(2));
    let rows: Vec<BTreeMap<String, Option<f64>>> = r
        .steps
        .iter()
        .map(|row| {
            r.step_keys
                .iter()
                .zip(row)
                .map(|(k, v)| (k.to_string(), v.map(sig6)))
                .collect()
        })
        .collect();
    insta::assert_yaml_snapshot!("fish_2_steps", rows);
    let summary: BTreeMap<String, f64> = r
        .summary
        .iter()
        .map(|(k, v)| (k.to_string(), sig6(*v)))
        .collect();
    insta::assert_yaml_snapshot!("fish_2_summary", summary);
}

#[test]
fn zero_shortening_gives_zero_rotation() {
    for n in 1..=6 {
        let r = PharyngealJaw
            .simulate(&with_params(&fish(n), &[("lp_shortening", 0.0)]))
            .unwrap();
        assert_eq!(r.steps.len(), 1);
        for key in [
            "eb4_rotation_deg",
            "pb3_rotation_deg",
            "lp_rotation_deg",
            "gape_change",
            "bite_vector_distance",
        ] {
            assert_eq!(r.summary_value(key), Some(0.0), "fish {n} {key}");
        }
        assert_eq!(r.summary_value("kt"), None, "0/0 is absent, not NaN");
        assert_eq!(r.summary_value("bite_vector_angle_deg"), None);
    }
}

const FORCE_KEYS: [(&str, &str); 4] = [
    ("force_lp", "lp"),
    ("force_le", "le"),
    ("force_od", "od"),
    ("force_op", "op"),
];

#[test]
fn forces_scale_linearly_with_muscle_force() {
    let f = fish(3);
    let base = simulate(&f);
    for scale in [0.0, 0.5, 2.5] {
        for (param, m) in FORCE_KEYS {
            let r = PharyngealJaw
                .simulate(&with_params(&f, &[(param, scale)]))
                .unwrap();
            for stem in ["torque", "bite_force_lever", "bite_force_linkage"] {
                for end in ["initial", "end"] {
                    let key = format!("{stem}_{m}_{end}");
                    let (a, b) = (
                        base.summary_value(&key).unwrap(),
                        r.summary_value(&key).unwrap(),
                    );
                    assert!((b - scale * a).abs() <= 1e-12, "{key} at {scale}");
                }
            }
            let key = format!("bite_force_static_{m}");
            let (a, b) = (
                base.summary_value(&key).unwrap(),
                r.summary_value(&key).unwrap(),
            );
            assert!((b - scale * a).abs() <= 1e-12, "{key} at {scale}");
        }
        let all: Vec<(&str, f64)> = FORCE_KEYS.iter().map(|(p, _)| (*p, scale)).collect();
        let r = PharyngealJaw.simulate(&with_params(&f, &all)).unwrap();
        for key in [
            "force_in",
            "bite_force_lever",
            "bite_force_linkage",
            "bite_force_total",
            "bite_force_static_total",
        ] {
            let (a, b) = (
                base.summary_value(key).unwrap(),
                r.summary_value(key).unwrap(),
            );
            assert!((b - scale * a).abs() <= 1e-12, "{key} at {scale}");
        }
        // Kinematics do not depend on force.
        assert_eq!(r.summary_value("kt"), base.summary_value("kt"));
    }
}

fn transformed(f: &Table3Fish, mirror: bool, angle: f64, shift: (f64, f64)) -> Table3Fish {
    let mut g = *f;
    let (s, c) = angle.sin_cos();
    for p in g.landmarks.iter_mut() {
        let x = if mirror { -p.0 } else { p.0 };
        *p = (c * x - s * p.1 + shift.0, s * x + c * p.1 + shift.1);
    }
    g
}

#[test]
fn mirrored_and_rotated_landmarks_give_the_same_summary() {
    for n in 1..=6 {
        let f = fish(n);
        let base = simulate(&f);
        for (mirror, angle, shift) in [
            (true, 0.0, (0.0, 0.0)),
            (false, 2.0, (3.0, -7.0)),
            (true, -0.7, (-1.0, 4.0)),
        ] {
            let r = simulate(&transformed(&f, mirror, angle, shift));
            assert_eq!(r.summary.len(), base.summary.len());
            for ((k, a), (k2, b)) in base.summary.iter().zip(&r.summary) {
                assert_eq!(k, k2);
                assert!(
                    (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                    "fish {n} {k}: {a} vs {b} (mirror {mirror}, angle {angle})"
                );
            }
        }
    }
}

#[test]
fn unreachable_shortening_is_an_error_naming_the_step() {
    let f = fish(2);
    let err = PharyngealJaw
        .simulate(&with_params(
            &f,
            &[("lp_shortening", 0.9), ("lp_step", 0.01)],
        ))
        .unwrap_err();
    match &err {
        MechanismError::Linkage { context, .. } => {
            assert!(context.starts_with("step "), "{context}");
            assert!(context.contains("% LP shortening"), "{context}");
        }
        other => panic!("expected a linkage error, got {other:?}"),
    }
    // A shortening OP can take the LP past its shortest reachable length: fish 4 with 5% OP
    // shortening cannot shorten its LP by 8.5% (its shortest LP is then about 1.7490).
    let err = PharyngealJaw
        .simulate(&with_params(&fish(4), &[("op_shortening", 0.05)]))
        .unwrap_err();
    assert!(
        err.to_string().starts_with("step 17 (8.5% LP shortening)"),
        "{err}"
    );
    let msg = err.to_string();
    assert!(!msg.contains("NaN"), "{msg}");
    println!("{msg}");
}

#[test]
fn bad_input_is_reported() {
    let mut s = specimen(&fish(1));
    s.landmarks.remove("eb4_fulcrum");
    let err = PharyngealJaw.simulate(&s).unwrap_err();
    assert!(err.to_string().contains("eb4_fulcrum"), "{err}");
    let err = PharyngealJaw
        .simulate(&with_params(&fish(1), &[("lp_step", 0.0)]))
        .unwrap_err();
    assert!(err.to_string().contains("lp_step"), "{err}");
}

#[test]
fn op_shortening_rebuilds_the_linkage_each_step() {
    let f = fish(2);
    let r = PharyngealJaw
        .simulate(&with_params(&f, &[("op_shortening", 0.01)]))
        .unwrap();
    let op = r.step_column("op_length").unwrap();
    let rest = op[0].unwrap();
    for (k, len) in op.iter().enumerate() {
        let expected = rest * (1.0 - 0.01 * k as f64 / 20.0);
        assert!((len.unwrap() - expected).abs() < 1e-9, "step {k}");
    }
    let lp = r.step_column("lp_contraction").unwrap();
    assert!((lp[20].unwrap() - 0.1 * r.step_value(0, "lp_length").unwrap()).abs() < 1e-9);
    assert!((r.summary_value("op_contraction").unwrap() - 0.01 * rest).abs() < 1e-9);
    let isometric = simulate(&f);
    assert!(
        r.summary_value("pb3_rotation_deg").unwrap()
            != isometric.summary_value("pb3_rotation_deg").unwrap()
    );
}

/// The companion bite force obeys virtual work: over a tiny motion, bite force times the
/// tooth's closing displacement equals the work of the muscles (OP isometric does none).
#[test]
fn static_bite_force_is_virtual_work() {
    for n in 1..=6 {
        let s = with_params(
            &fish(n),
            &[
                ("lp_shortening", 2e-6),
                ("lp_step", 1e-6),
                ("force_le", 0.7),
                ("force_od", 1.3),
            ],
        );
        let r = PharyngealJaw.simulate(&s).unwrap();
        let v = |k| r.step_value(1, k).unwrap();
        let work =
            1.0 * v("lp_contraction") + 0.7 * v("le_length_change") + 1.3 * v("od_contraction");
        let predicted = work / v("gape_change");
        let f = 0.5
            * (r.step_value(0, "bite_force_static_total").unwrap() + v("bite_force_static_total"));
        assert!(
            (predicted - f).abs() < 1e-4 * f.abs().max(1.0),
            "fish {n}: {predicted} vs {f}"
        );
        assert!(r.step_value(0, "bite_force_static_op").unwrap().abs() < 1e-12);
    }
}

#[test]
fn drawing_has_both_frames() {
    let r = simulate(&fish(2));
    let d = r.drawing.as_ref().expect("drawing");
    for frame in [&d.initial, &d.last] {
        assert_eq!(
            frame.points.iter().filter(|p| p.number.is_some()).count(),
            12
        );
        assert!(frame.segments.iter().any(|s| s.label == "LP"));
        assert!(frame.segments.iter().any(|s| s.label == "EB4"));
    }
    let tooth =
        |f: &linkage_core::report::Frame| f.points.iter().find(|p| p.number == Some(7)).unwrap().at;
    assert!((tooth(&d.initial) - Point::new(3.64, 1.94)).norm() < 1e-12);
    let moved = (tooth(&d.last) - tooth(&d.initial)).norm();
    assert!((moved - r.summary_value("bite_vector_distance").unwrap()).abs() < 1e-12);
}

/// The model's predictions for the withheld fish 5 and 6 (Table 4/5 quantities), kept as a
/// snapshot so that any change to them is seen; printed as the Markdown table of the docs.
#[test]
fn predictions_for_fish_5_and_6() {
    let cells = published_results();
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for c in &cells {
        if !keys.iter().any(|(k, _)| *k == c.key) {
            keys.push((c.key, c.label));
        }
    }
    let r5 = simulate(&fish(5));
    let r6 = simulate(&fish(6));
    let mut predictions = BTreeMap::new();
    println!("| Table | label | key | fish 5 | fish 6 |\n|---|---|---|---|---|");
    for (key, label) in &keys {
        let table = cells.iter().find(|c| c.key == *key).unwrap().table;
        let digits = if key.ends_with("_deg") { 1 } else { 2 };
        let (a, b) = (
            r5.summary_value(key).unwrap(),
            r6.summary_value(key).unwrap(),
        );
        let (a, b) = (sig6(a), sig6(b));
        println!("| {table} | {label} | `{key}` | {a:.digits$} | {b:.digits$} |");
        predictions.insert(format!("{key}.fish_5"), sig6(a));
        predictions.insert(format!("{key}.fish_6"), sig6(b));
    }
    insta::assert_yaml_snapshot!("fish_5_6_predictions", predictions);
}

/// Every `*_initial` value is a property of the resting pose, except the four LP cells R1
/// reads with the final LP length (and their angle), which the resting-pose keys
/// `*_geometric_initial` stand beside; in geometric mode the two agree.
#[test]
fn initial_values_are_properties_of_the_resting_pose() {
    const R1_DEPENDENT: [&str; 5] = [
        "lp_ema_initial",
        "torque_lp_initial",
        "bite_force_lever_lp_initial",
        "bite_force_linkage_lp_initial",
        "lp_insertion_angle_initial_deg",
    ];
    for n in 1..=6 {
        for mode in ["pharyngomodel", "geometric"] {
            let run = |shortening: f64| {
                let mut s = with_params(&fish(n), &[("lp_shortening", shortening)]);
                s.parameters
                    .insert("insertion_angles", ParamValue::Text(mode.into()));
                PharyngealJaw.simulate(&s).expect("simulates")
            };
            let (short, long) = (run(0.05), run(0.10));
            assert_eq!(long.label("insertion_angles"), Some(mode));
            for (key, a) in &short.summary {
                if !(key.ends_with("_initial") || key.ends_with("_initial_deg")) {
                    continue;
                }
                let b = long.summary_value(key).unwrap();
                let moves = (a - b).abs() > 1e-12;
                let expected = mode == "pharyngomodel" && R1_DEPENDENT.contains(&key.as_ref());
                assert_eq!(moves, expected, "fish {n} {mode} {key}: {a} vs {b}");
            }
            for (paper, rest) in [
                ("lp_ema_initial", "lp_ema_geometric_initial"),
                ("torque_lp_initial", "torque_lp_geometric_initial"),
                (
                    "bite_force_lever_lp_initial",
                    "bite_force_lever_lp_geometric_initial",
                ),
                (
                    "bite_force_linkage_lp_initial",
                    "bite_force_linkage_lp_geometric_initial",
                ),
            ] {
                let (p, r) = (
                    long.summary_value(paper).unwrap(),
                    long.summary_value(rest).unwrap(),
                );
                assert_eq!(
                    (p - r).abs() < 1e-12,
                    mode == "geometric",
                    "fish {n} {mode} {paper}"
                );
            }
        }
    }
    // Issue 12's example: fish 2's lp_ema_initial moves with lp_shortening, its resting-pose
    // value does not.
    let r = |sh: f64| {
        PharyngealJaw
            .simulate(&with_params(&fish(2), &[("lp_shortening", sh)]))
            .unwrap()
    };
    let (a, b) = (r(0.05), r(0.10));
    assert!((a.summary_value("lp_ema_initial").unwrap() - 0.377).abs() < 5e-4);
    assert!((b.summary_value("lp_ema_initial").unwrap() - 0.413).abs() < 5e-4);
    assert_eq!(
        a.summary_value("lp_ema_geometric_initial"),
        b.summary_value("lp_ema_geometric_initial")
    );
}

/// Fish 1's Table 3 coordinates take the tooth past the CB5 line: the gape turns negative
/// and the report says where, rather than reporting an unsigned distance that reopens.
#[test]
fn occlusion_is_reported_with_a_signed_gape() {
    let r = simulate(&fish(1));
    assert_eq!(
        r.label("occlusion"),
        Some("the tooth 7 crosses the CB5 line 8-10 at step 14 (7.0% LP shortening)")
    );
    assert!(r.summary_value("gape_closed").unwrap() < 0.0);
    assert!(
        PharyngealJaw
            .summary_quantities()
            .iter()
            .any(|q| q.key == "occlusion")
    );
    for n in 2..=6 {
        assert_eq!(simulate(&fish(n)).label("occlusion"), None, "fish {n}");
    }
}

/// The PharyngoModel bookkeeping (rule R1) as a rule on the rows: the initial LP angle is
/// the law-of-cosines angle with the final LP length, later LP angles are measured, LE and
/// OP move by the drift and β_OP against it (α_OP + β_OP stays the rigid ∠(4,5,3)); the
/// geometric mode has no drift; without shortening both modes agree.
#[test]
fn insertion_angle_bookkeeping() {
    for n in 1..=6 {
        let f = fish(n);
        let r = simulate(&f);
        let g = simulate_in(&f, "geometric");
        let col = |r: &Report, k: &str| -> Vec<f64> {
            r.step_column(k)
                .unwrap()
                .into_iter()
                .map(|v| v.unwrap())
                .collect()
        };
        let (lp, le, op, bop, drift) = (
            col(&r, "lp_insertion_angle_deg"),
            col(&r, "le_insertion_angle_deg"),
            col(&r, "op_insertion_angle_deg"),
            col(&r, "op_outlever_angle_deg"),
            col(&r, "insertion_angle_drift_deg"),
        );
        let lp_geo = col(&r, "lp_eb4_angle_deg");
        assert!(
            lp[0] > lp_geo[0] + 3.0,
            "fish {n}: the initial LP angle is the stale one"
        );
        for k in 1..lp.len() {
            assert!((lp[k] - lp_geo[k]).abs() < 1e-9, "fish {n} step {k}");
            assert!((drift[k] - (lp[k] - lp[0])).abs() < 1e-9);
            assert!((le[k] - le[0] - drift[k]).abs() < 1e-9);
            assert!((op[k] - op[0] - drift[k]).abs() < 1e-9);
            assert!((bop[k] - bop[0] + drift[k]).abs() < 1e-9);
        }
        let s = |r: &Report, k: &str| r.summary_value(k).unwrap();
        assert_eq!(s(&r, "insertion_angle_drift_deg"), drift[drift.len() - 1]);
        assert_eq!(s(&r, "lp_insertion_angle_initial_deg"), lp[0]);
        assert_eq!(s(&g, "insertion_angle_drift_deg"), 0.0);
        assert_eq!(r.label("insertion_angles"), Some("pharyngomodel"));
        assert_eq!(g.label("insertion_angles"), Some("geometric"));
        for stem in [
            "lp_insertion_angle",
            "le_insertion_angle",
            "op_insertion_angle",
            "op_outlever_angle",
        ] {
            for end in ["initial", "end"] {
                let geo = format!("{stem}_geometric_{end}_deg");
                let used = format!("{stem}_{end}_deg");
                // Geometric keys do not depend on the mode; the geometric mode uses them.
                assert_eq!(s(&r, &geo), s(&g, &geo), "fish {n} {geo}");
                assert!((s(&g, &used) - s(&g, &geo)).abs() < 1e-9, "fish {n} {used}");
            }
        }
        // Kinematics and the OD rows do not depend on the mode.
        for key in [
            "kt",
            "eb4_rotation_deg",
            "torque_od_end",
            "bite_force_linkage_od_end",
            "bite_force_static_total",
        ] {
            assert_eq!(s(&r, key), s(&g, key), "fish {n} {key}");
        }
        // Without shortening the final LP length is the rest length: no stale angle.
        let mut z = specimen(&f);
        z.parameters
            .insert("lp_shortening", ParamValue::Number(0.0));
        let a = PharyngealJaw.simulate(&z).unwrap();
        z.parameters
            .insert("insertion_angles", ParamValue::Text("geometric".into()));
        let b = PharyngealJaw.simulate(&z).unwrap();
        for ((k, x), (_, y)) in a.summary.iter().zip(&b.summary) {
            assert!((x - y).abs() < 1e-9, "fish {n} {k}: {x} vs {y}");
        }
    }
    let err = PharyngealJaw
        .simulate(&{
            let mut s = specimen(&fish(2));
            s.parameters
                .insert("insertion_angles", ParamValue::Text("measured".into()));
            s
        })
        .unwrap_err();
    assert!(err.to_string().contains("insertion_angles"), "{err}");
}

#[test]
fn passes_the_mechanism_conformance_check() {
    for n in 1..=6 {
        for mode in ["pharyngomodel", "geometric"] {
            for reactions in ["none", "ends", "steps"] {
                let mut s = specimen(&fish(n));
                s.parameters
                    .insert("insertion_angles", ParamValue::Text(mode.into()));
                s.parameters
                    .insert("joint_reactions", ParamValue::Text(reactions.into()));
                let problems = linkage_core::mechanism::conformance_problems(&PharyngealJaw, &s);
                assert!(
                    problems.is_empty(),
                    "fish {n} {mode} {reactions}: {problems:?}"
                );
            }
        }
    }
}

/// The per-step angle tracking (small turns instead of `atan2`) gives the direct
/// kinematics to rounding.
#[test]
fn tracked_kinematics_equal_the_direct_ones() {
    use pharyngeal::kinematics::{KinematicsTracker, closing_sense, kinematics};
    for n in 1..=6 {
        let lm = pharyngeal::Landmarks::from_specimen(&specimen(&fish(n))).unwrap();
        let motion =
            pharyngeal::motion::solve(&lm, &pharyngeal::BiteParameters::default()).unwrap();
        let rest = &motion.steps[0];
        let sense = closing_sense(&rest.landmarks);
        let mut tracker = KinematicsTracker::new(rest, sense);
        for (k, c) in motion.steps.iter().enumerate() {
            let (a, b) = (tracker.step(c), kinematics(rest, c, sense));
            let pairs = [
                (a.lp_rotation, b.lp_rotation),
                (a.eb4_rotation, b.eb4_rotation),
                (a.eb4_absolute_rotation, b.eb4_absolute_rotation),
                (a.pb3_rotation, b.pb3_rotation),
                (a.gape, b.gape),
                (a.lp_eb4_angle, b.lp_eb4_angle),
                (a.eb4_pb3_angle, b.eb4_pb3_angle),
                (a.le_eb4_angle, b.le_eb4_angle),
                (a.op_eb4_angle, b.op_eb4_angle),
                (a.od_pb3_angle, b.od_pb3_angle),
                (a.op_outlever_angle, b.op_outlever_angle),
            ];
            for (i, (x, y)) in pairs.into_iter().enumerate() {
                assert!(
                    (x - y).abs() < 1e-13,
                    "fish {n} step {k} quantity {i}: {x} vs {y}"
                );
            }
            if k == 0 {
                assert!(a.bite_vector_angle.is_nan() && b.bite_vector_angle.is_nan());
            } else {
                assert!((a.bite_vector_angle - b.bite_vector_angle).abs() < 1e-13);
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(96))]

    /// Plausible specimens (a Table 3 fish with every landmark moved up to 0.15 cm): each
    /// step reaches its LP length, and a mirrored, turned copy gives the same summary.
    /// Unreachable shortening is a typed error, never NaN.
    #[test]
    fn plausible_specimens_reach_every_lp_length(
        n in 1u32..=6,
        jitter in proptest::collection::vec(-0.15f64..0.15, 24),
        angle in -3.0f64..3.0,
    ) {
        let mut f = fish(n);
        for (p, d) in f.landmarks.iter_mut().zip(jitter.chunks(2)) {
            *p = (p.0 + d[0], p.1 + d[1]);
        }
        let lm = pharyngeal::Landmarks::from_specimen(&specimen(&f)).expect("twelve landmarks");
        let r = match pharyngeal::bite_report(&lm, &pharyngeal::BiteParameters::default()) {
            Ok(r) => r,
            // The promised typed error: a step past a limit position (or an initial pose
            // that is no four-bar), never a parameter or landmark error, never NaN.
            Err(e) => {
                proptest::prop_assert!(
                    matches!(e, pharyngeal::PharyngealError::Step { .. } | pharyngeal::PharyngealError::Initial(_)),
                    "unexpected error {e:?}"
                );
                if let pharyngeal::PharyngealError::Step { step, percent, .. } = e {
                    proptest::prop_assert!((1..=20).contains(&step));
                    proptest::prop_assert!((percent - 0.5 * step as f64).abs() < 1e-9);
                }
                return Ok(());
            }
        };
        let lp: Vec<f64> = r.step_column("lp_length").unwrap().into_iter().map(Option::unwrap).collect();
        for (k, l) in lp.iter().enumerate() {
            let target = lp[0] * (1.0 - 0.005 * k as f64);
            proptest::prop_assert!((l - target).abs() <= 1e-9 * lp[0], "step {k}: {l} vs {target}");
        }
        proptest::prop_assert!(r.summary.iter().all(|(_, v)| v.is_finite()));
        let turned = PharyngealJaw.simulate(&specimen(&transformed(&f, true, angle, (1.0, -2.0)))).unwrap();
        for ((k, a), (_, b)) in r.summary.iter().zip(&turned.summary) {
            proptest::prop_assert!((a - b).abs() <= 1e-8 * a.abs().max(1.0), "{k}: {a} vs {b}");
        }
    }
}

/// Joint reactions (`joint_reactions = "ends"`) from the faer statics: the bite force they
/// balance equals the virtual-work bite force of LP, LE and OD; the OP is a two-force strut
/// (the force at 8 equals the force at 5); the keys are absent by
/// default and invariant under mirroring and turning.
#[test]
fn joint_reactions_balance_the_virtual_work_bite_force() {
    let with_reactions = |f: &Table3Fish| {
        let mut s = specimen(f);
        s.parameters
            .insert("joint_reactions", ParamValue::Text("ends".into()));
        PharyngealJaw.simulate(&s).expect("simulates")
    };
    for n in 1..=6 {
        let f = fish(n);
        let r = with_reactions(&f);
        let v = |k: &str| {
            r.summary_value(k)
                .unwrap_or_else(|| panic!("fish {n}: no {k}"))
        };
        let work =
            v("bite_force_static_lp") + v("bite_force_static_le") + v("bite_force_static_od");
        assert!(
            (v("joint_reaction_bite_force_end") - work).abs() < 1e-9 * work.abs().max(1.0),
            "fish {n}: statics {} vs virtual work {work}",
            v("joint_reaction_bite_force_end")
        );
        // The strut: the same force at 8 and at 5.
        for when in ["initial", "end"] {
            let (a, b) = (
                v(&format!("joint_force_op_origin_{when}")),
                v(&format!("joint_force_eb4_fulcrum_{when}")),
            );
            assert!(
                (a - b).abs() < 1e-9 * a.max(1.0),
                "fish {n} {when}: {a} vs {b}"
            );
            let (d8, d5) = (
                v(&format!("joint_force_op_origin_direction_{when}_deg")),
                v(&format!("joint_force_eb4_fulcrum_direction_{when}_deg")),
            );
            // The CB5's force on the OP at 8 is the OP's force on EB4 at 5 (the strut passes
            // it on unchanged).
            assert!((d8 - d5).abs() < 1e-6, "fish {n} {when}: {d8} vs {d5}");
        }
        // ... along the OP line 8-5 (at rest, from the Table 3 coordinates).
        let p = |i: usize| Point::new(f.landmarks[i - 1].0, f.landmarks[i - 1].1);
        let (fixed, op, tooth) = (p(2) - p(8), p(5) - p(8), p(7) - p(8));
        let cross = |a: Vector, b: Vector| a.x * b.y - a.y * b.x;
        let side = cross(fixed, tooth).signum();
        let line = (side * cross(fixed, op)).atan2(fixed.dot(&op)).to_degrees();
        let d8 = v("joint_force_op_origin_direction_initial_deg");
        let off = (d8 - line).rem_euclid(180.0);
        assert!(
            off.min(180.0 - off) < 1e-6,
            "fish {n}: {d8} vs the OP line {line}"
        );
        // Absent by default; mirror and turn invariant when asked for.
        assert_eq!(
            simulate(&f).summary_value("joint_force_op_origin_end"),
            None
        );
        let turned = with_reactions(&transformed(&f, true, 1.1, (2.0, -1.0)));
        for (k, a) in r.summary.iter().filter(|(k, _)| k.starts_with("joint_")) {
            let b = turned.summary_value(k).unwrap();
            assert!(
                (a - b).abs() < 1e-8 * a.abs().max(1.0),
                "fish {n} {k}: {a} vs {b}"
            );
        }
    }
    // At rest the statics equal the virtual work at rest.
    let r = with_reactions(&fish(2));
    let rest_work = r.step_value(0, "bite_force_static_lp").unwrap()
        + r.step_value(0, "bite_force_static_le").unwrap()
        + r.step_value(0, "bite_force_static_od").unwrap();
    let rest = r
        .summary_value("joint_reaction_bite_force_initial")
        .unwrap();
    assert!((rest - rest_work).abs() < 1e-9, "{rest} vs {rest_work}");
    let mut s = specimen(&fish(2));
    s.parameters
        .insert("joint_reactions", ParamValue::Text("every".into()));
    let e = PharyngealJaw.simulate(&s).unwrap_err().to_string();
    assert!(
        e.contains("joint_reactions") && e.contains("ends") && e.contains("steps"),
        "{e}"
    );
}

/// The joints of the per-step reaction columns, in column order.
const REACTION_JOINTS: [&str; 4] = [
    "op_origin",
    "eb4_fulcrum",
    "eb4_pb3_joint",
    "pb3_anterior_tip",
];

/// The report of `f` with `joint_reactions = mode`.
fn simulate_with_reactions(f: &Table3Fish, mode: &str) -> Report {
    let mut s = specimen(f);
    s.parameters
        .insert("joint_reactions", ParamValue::Text(mode.into()));
    PharyngealJaw.simulate(&s).expect("simulates")
}

/// `joint_reactions = "steps"`: the summary is that of `"ends"`; the first and last rows
/// carry the `"ends"` values; at every step the statics' bite force is that step's
/// virtual-work bite force, and the OP strut carries the same force at 8 and 5, along its
/// line; rows are mirror and turn invariant. By default the rows have no reaction cells.
#[test]
fn per_step_joint_reactions_match_the_ends_and_the_virtual_work() {
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0);
    for n in 1..=6 {
        let f = fish(n);
        let ends = simulate_with_reactions(&f, "ends");
        let steps = simulate_with_reactions(&f, "steps");
        assert_eq!(steps.summary, ends.summary, "fish {n}");
        assert_eq!(steps.steps.len(), 21);
        let cell = |k: usize, key: &str| {
            steps
                .step_value(k, key)
                .unwrap_or_else(|| panic!("fish {n} step {k}: no {key}"))
        };
        let summary = |key: &str| ends.summary_value(key).unwrap();
        // The default columns are those of the default report, unchanged.
        let default = simulate(&f);
        assert_eq!(
            &steps.step_keys[..default.step_keys.len()],
            &default.step_keys[..]
        );
        for (k, row) in default.steps.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert_eq!(steps.steps.row(k).get(c), v, "fish {n} step {k} column {c}");
            }
        }
        // The ends.
        for (k, when) in [(0, "initial"), (20, "end")] {
            for j in REACTION_JOINTS {
                for (row_key, summary_key) in [
                    (
                        format!("joint_force_{j}"),
                        format!("joint_force_{j}_{when}"),
                    ),
                    (
                        format!("joint_force_{j}_direction_deg"),
                        format!("joint_force_{j}_direction_{when}_deg"),
                    ),
                ] {
                    let (a, b) = (cell(k, &row_key), summary(&summary_key));
                    assert!(close(a, b, 1e-9), "fish {n} {row_key} step {k}: {a} vs {b}");
                }
            }
            let (a, b) = (
                cell(k, "joint_reaction_bite_force"),
                summary(&format!("joint_reaction_bite_force_{when}")),
            );
            assert!(close(a, b, 1e-9), "fish {n} bite step {k}: {a} vs {b}");
        }
        // Every step, against the geometry of that step.
        let lm = pharyngeal::Landmarks::from_specimen(&specimen(&f)).unwrap();
        let motion =
            pharyngeal::motion::solve(&lm, &pharyngeal::BiteParameters::default()).unwrap();
        use pharyngeal::landmarks::{EB4_FULCRUM, OP_ORIGIN, PB3_ANTERIOR_TIP, PB3_CANINE_TIP};
        let cross = |a: Vector, b: Vector| a.x * b.y - a.y * b.x;
        let rest = &motion.steps[0].landmarks;
        let fixed = rest.at(PB3_ANTERIOR_TIP) - rest.at(OP_ORIGIN);
        let side = cross(fixed, rest.at(PB3_CANINE_TIP) - rest.at(OP_ORIGIN)).signum();
        let mut previous_bite = None;
        for (k, c) in motion.steps.iter().enumerate() {
            let work = cell(k, "bite_force_static_lp")
                + cell(k, "bite_force_static_le")
                + cell(k, "bite_force_static_od");
            let bite = cell(k, "joint_reaction_bite_force");
            assert!(
                close(bite, work, 1e-9),
                "fish {n} step {k}: statics {bite} vs virtual work {work}"
            );
            assert_ne!(
                previous_bite,
                Some(bite),
                "fish {n} step {k}: the bite force did not change"
            );
            previous_bite = Some(bite);
            let (f8, f5) = (
                cell(k, "joint_force_op_origin"),
                cell(k, "joint_force_eb4_fulcrum"),
            );
            assert!(close(f8, f5, 1e-9), "fish {n} step {k}: {f8} vs {f5}");
            let (d8, d5) = (
                cell(k, "joint_force_op_origin_direction_deg"),
                cell(k, "joint_force_eb4_fulcrum_direction_deg"),
            );
            assert!((d8 - d5).abs() < 1e-6, "fish {n} step {k}: {d8} vs {d5}");
            // The tooth stays on its rest side of 8-2 (the sense of the directions).
            let tooth = c.landmarks.at(PB3_CANINE_TIP) - c.landmarks.at(OP_ORIGIN);
            assert_eq!(cross(fixed, tooth).signum(), side, "fish {n} step {k}");
            let op = c.landmarks.at(EB4_FULCRUM) - c.landmarks.at(OP_ORIGIN);
            let line = (side * cross(fixed, op)).atan2(fixed.dot(&op)).to_degrees();
            let off = (d8 - line).rem_euclid(180.0);
            assert!(
                off.min(180.0 - off) < 1e-6,
                "fish {n} step {k}: {d8} vs the OP line {line}"
            );
            for j in REACTION_JOINTS {
                let m = cell(k, &format!("joint_force_{j}"));
                assert!(m.is_finite() && m > 0.0, "fish {n} step {k} {j}: {m}");
            }
        }
        // Mirror and turn invariant, row by row.
        let mut turned = specimen(&transformed(&f, true, 1.1, (2.0, -1.0)));
        turned
            .parameters
            .insert("joint_reactions", ParamValue::Text("steps".into()));
        let turned = PharyngealJaw.simulate(&turned).unwrap();
        for k in 0..steps.steps.len() {
            for key in steps
                .step_keys
                .iter()
                .filter(|key| key.starts_with("joint_"))
            {
                let (a, b) = (cell(k, key), turned.step_value(k, key).unwrap());
                assert!(close(a, b, 1e-8), "fish {n} step {k} {key}: {a} vs {b}");
            }
        }
        // No reaction cells by default or with "ends".
        for r in [&default, &ends] {
            assert!(r.step_keys.iter().all(|key| !key.starts_with("joint_")));
            assert_eq!(r.step_value(0, "joint_force_op_origin"), None);
            assert_eq!(r.step_keys.len(), steps.step_keys.len() - 9);
        }
    }
    // Every reaction column is a declared step quantity with a unit.
    let declared: BTreeMap<&str, &str> = PharyngealJaw
        .step_quantities()
        .iter()
        .map(|q| (q.key.as_ref(), q.unit.as_ref()))
        .collect();
    let r = simulate_with_reactions(&fish(2), "steps");
    for key in r.step_keys.iter() {
        let unit = declared
            .get(key.as_ref())
            .unwrap_or_else(|| panic!("{key} undeclared"));
        if key.starts_with("joint_") {
            let expected = if key.ends_with("_deg") { "deg" } else { "N" };
            assert_eq!(*unit, expected, "{key}");
        }
    }
    assert_eq!(declared.len(), r.step_keys.len());
}

/// The link lengths at rest are the distances between Table 3's landmarks (the model's
/// four-bar 8-5-3-2, the LP 1-4, the diagonal 5-2), and the LP length is the one the
/// published 10 % shortening is a fraction of.
#[test]
fn link_lengths_at_rest_are_table_3_distances() {
    for f in table3() {
        let r = simulate(&f);
        let at = |n: usize| f.landmarks[n - 1];
        let d =
            |a: usize, b: usize| ((at(a).0 - at(b).0).powi(2) + (at(a).1 - at(b).1).powi(2)).sqrt();
        for (key, expected) in [
            ("lp_length", d(1, 4)),
            ("op_length", d(8, 5)),
            ("eb4_arm_length", d(5, 3)),
            ("pb3_length", d(3, 2)),
            ("fixed_length", d(2, 8)),
            ("diagonal", d(5, 2)),
        ] {
            let got = r.summary_value(key).expect(key);
            assert!(
                (got - expected).abs() < 1e-12,
                "fish {} {key}: {got} vs {expected}",
                f.fish
            );
        }
        let lp = r.summary_value("lp_length").unwrap();
        let shortening = r.summary_value("lp_contraction").unwrap();
        assert!((shortening / lp - r.summary_value("lp_percent").unwrap()).abs() < 1e-12);
    }
}
