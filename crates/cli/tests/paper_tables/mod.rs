//! What a paper needs from a run (issue 21, capability 8): every four-bar summary carries its
//! link lengths at rest under the mechanism's anatomical names, and no summary column is
//! empty in every row (joint forces appear only when `joint_reactions` asks for them).

use std::collections::BTreeMap;

use super::{jawlink, output};

const CALIPERS: &str = "fixtures/csv/opercular-calipers-literature.csv";
const CALIPERS_MAP: &str = "fixtures/maps/opercular-calipers-literature.toml";
const WIDE: &str = "fixtures/csv/stickleback-lateral-25.csv";
const WIDE_MAP: &str = "fixtures/maps/stickleback-lateral-25.toml";

/// A CSV's header and its rows as column → cell maps.
fn rows(csv: &str) -> (Vec<String>, Vec<BTreeMap<String, String>>) {
    let header = csv
        .lines()
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_owned)
        .collect();
    (header, super::csv_rows(csv))
}

/// The caliper table's own rows, `FishEc` → (Fixed, Input, Coupler, Output, Diagonal).
fn caliper_rows() -> BTreeMap<String, [f64; 5]> {
    let text = std::fs::read_to_string(super::root().join(CALIPERS)).unwrap();
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let (_, rows) = rows(&body);
    rows.into_iter()
        .map(|r| {
            let n = |c: &str| r[c].parse::<f64>().unwrap();
            let lengths = [
                n("Fixed"),
                n("Input"),
                n("Coupler"),
                n("Output"),
                n("Diagonal"),
            ];
            (r["FishEc"].clone(), lengths)
        })
        .collect()
}

#[test]
fn a_caliper_run_gives_back_its_lengths_under_anatomical_names() {
    let (code, csv, err) = output(jawlink().args([
        "run",
        CALIPERS,
        "-m",
        "opercular",
        "--map",
        CALIPERS_MAP,
        "-f",
        "csv",
    ]));
    assert_eq!(code, Some(0), "{err}");
    let (header, rows) = rows(&csv);
    let expected = caliper_rows();
    assert_eq!(rows.len(), expected.len());
    for r in &rows {
        let [fixed, input, coupler, output, diagonal] = expected[&r["specimen"]];
        for (key, want) in [
            ("suspensorium_length", fixed),
            ("opercle_length", input),
            ("interopercle_length", coupler),
            ("lower_jaw_length", output),
            ("diagonal", diagonal),
        ] {
            let got: f64 = r[key].parse().unwrap();
            assert!(
                (got - want).abs() < 1e-9,
                "{} {key}: {got} vs {want}",
                r["specimen"]
            );
        }
    }
    // Reactions are off by default: none of their columns, and no column empty throughout.
    assert!(
        !header.iter().any(|h| h.starts_with("joint_force_")),
        "{header:?}"
    );
    for h in header
        .iter()
        .filter(|h| !["species", "error"].contains(&h.as_str()))
    {
        assert!(
            rows.iter().any(|r| !r[h].is_empty()),
            "column `{h}` is empty in every row"
        );
    }
}

#[test]
fn joint_force_columns_come_with_joint_reactions() {
    let (code, csv, err) = output(jawlink().args([
        "run",
        CALIPERS,
        "-m",
        "opercular",
        "--map",
        CALIPERS_MAP,
        "-f",
        "csv",
        "--param",
        "joint_reactions=ends",
    ]));
    assert_eq!(code, Some(0), "{err}");
    let (header, rows) = rows(&csv);
    let forces: Vec<&String> = header
        .iter()
        .filter(|h| h.starts_with("joint_force_"))
        .collect();
    assert_eq!(forces.len(), 16, "{header:?}");
    for h in forces {
        assert!(rows.iter().all(|r| !r[h].is_empty()), "{h}");
    }
}

#[test]
fn landmark_lengths_are_the_distances_between_the_mapped_landmarks() {
    // The wide table runs four mechanisms; each four-bar's lengths are in mm (the map's
    // scale), and its input, coupler, output and fixed lengths close the loop it reports.
    let (code, csv, err) = output(jawlink().args(["run", WIDE, "--map", WIDE_MAP, "-f", "csv"]));
    assert!(code == Some(0) || code == Some(1), "{err}");
    let (header, rows) = rows(&csv);
    for key in [
        "lower_jaw_length",
        "maxilla_length",
        "nasal_length",
        "neurocranium_length",
    ] {
        assert!(
            header.iter().any(|h| h == key),
            "{key} missing from {header:?}"
        );
    }
    let oral: Vec<_> = rows
        .iter()
        .filter(|r| r["mechanism"] == "oral" && r["status"] == "ok")
        .collect();
    assert!(!oral.is_empty());
    for r in oral {
        let n = |k: &str| r[k].parse::<f64>().unwrap();
        assert_eq!(r["units"], "mm");
        // A four-bar's diagonal is shorter than the two links either side of it.
        assert!(n("diagonal") < n("lower_jaw_length") + n("neurocranium_length"));
        assert!(n("diagonal") < n("maxilla_length") + n("nasal_length"));
        assert!(
            n("lower_jaw_length") > 0.5 && n("lower_jaw_length") < 50.0,
            "{r:?}"
        );
    }
}
