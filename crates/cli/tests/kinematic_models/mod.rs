//! `jawlink kinematics` with a mechanism modelling the strikes (issue 24): a scheme's
//! `[four_bar] model` or `--model`, registered or declared with `--linkage FILE`, its
//! landmarks mapped by `[map.<id>]`, its KT beside the in-vivo KT.

use std::collections::BTreeMap;
use std::path::Path;

use super::{csv_rows, jawlink, output, root};

/// The bundled rotation-driven declaration and the scheme that models strikes with it.
const LINKAGE: &str = "fixtures/linkages/oral-jaw-rotation.toml";
const SCHEME: &str = "fixtures/kinematics/oral-jaw-model.toml";
/// A strike file (tidy frame CSV: strike, frame, landmark, x, y).
const STRIKES: &str = "fixtures/kinematics/fish1-strikes.csv";

/// The scheme's `[map.oral-jaw-rotation]`: mechanism landmark, frame landmark.
const MAP: [(&str, &str); 4] = [
    ("jaw_joint", "quadrate_articular"),
    ("jaw_maxilla", "lower_jaw_maxilla"),
    ("maxilla_nasal", "maxilla_nasal"),
    ("nasal_cranium", "nasal_neurocranium"),
];

/// A fresh scratch directory of the system's temporary directory.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("jawlink-kinematic-models-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// One frame's points: landmark -> (x, y).
type Frame = BTreeMap<String, (f64, f64)>;

/// The first frame of every strike of a tidy frame CSV, by strike.
fn first_frames(csv: &str) -> BTreeMap<String, Frame> {
    let mut first: BTreeMap<String, (String, Frame)> = BTreeMap::new();
    let body: String = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    for row in csv_rows(&body) {
        let entry = first
            .entry(row["strike"].clone())
            .or_insert_with(|| (row["frame"].clone(), BTreeMap::new()));
        if entry.0 == row["frame"] {
            entry.1.insert(
                row["landmark"].clone(),
                (row["x"].parse().unwrap(), row["y"].parse().unwrap()),
            );
        }
    }
    first.into_iter().map(|(k, (_, v))| (k, v)).collect()
}

/// `kinematics ... -o dir`; its strikes.csv rows by strike.
fn modelled(
    dir: &Path,
    files: &[&str],
    extra: &[&str],
) -> BTreeMap<String, BTreeMap<String, String>> {
    let (code, _, stderr) = output(
        jawlink()
            .arg("kinematics")
            .args(files)
            .args(["--scheme", SCHEME, "--linkage", LINKAGE, "-o"])
            .arg(dir)
            .args(extra),
    );
    assert_eq!(code, Some(0), "{stderr}");
    let strikes = std::fs::read_to_string(dir.join("strikes.csv")).unwrap();
    csv_rows(&strikes)
        .into_iter()
        .map(|r| (r["strike"].clone(), r))
        .collect()
}

/// `jawlink run` of a one-specimen set of `mechanism` built from these landmarks, turned by
/// `rotation_deg`: its `kt`.
fn run_kt(
    dir: &Path,
    mechanism: &str,
    landmarks: &[(String, (f64, f64))],
    rotation_deg: &str,
) -> f64 {
    let mut set = format!(
        "mechanism = \"{mechanism}\"\nspecies = \"test\"\n\n[[specimens]]\nid = \"first-frame\"\n[specimens.parameters]\ninput_rotation_deg = {rotation_deg}\n[specimens.landmarks]\n"
    );
    for (name, (x, y)) in landmarks {
        set.push_str(&format!("{name} = [{x}, {y}]\n"));
    }
    let path = dir.join(format!("{mechanism}-first-frame.toml"));
    std::fs::write(&path, set).unwrap();
    let (code, stdout, stderr) =
        output(
            jawlink()
                .arg("run")
                .arg(&path)
                .args(["--linkage", LINKAGE, "-f", "csv"]),
        );
    assert_eq!(code, Some(0), "{stderr}");
    let rows = csv_rows(&stdout);
    assert_eq!(rows.len(), 1, "{stdout}");
    rows[0]["kt"].parse().unwrap()
}

#[test]
fn a_declared_mechanism_models_each_strike_as_run_does() {
    let dir = scratch("as-run");
    let rows = modelled(&dir.join("out"), &[STRIKES], &[]);
    let frames = first_frames(&std::fs::read_to_string(root().join(STRIKES)).unwrap());
    assert_eq!(rows.len(), frames.len());
    for (strike, row) in &rows {
        assert_eq!(row["mechanism"], "oral-jaw-rotation");
        let kt: f64 = row["mechanism_kt"].parse().unwrap();
        let rotation = &row["mechanism_input_rotation_deg"];
        // The strike's opening input rotation, in the mechanism's opening sense.
        let opening: f64 = row["opening_input_rotation_deg"].parse().unwrap();
        assert!((rotation.parse::<f64>().unwrap() - opening.abs()).abs() < 1e-12);
        let first = &frames[strike];
        let landmarks: Vec<(String, (f64, f64))> = MAP
            .iter()
            .map(|(m, f)| ((*m).to_owned(), first[*f]))
            .collect();
        let expected = run_kt(&dir, "oral-jaw-rotation", &landmarks, rotation);
        assert!(
            (kt - expected).abs() <= 1e-9 * expected.abs(),
            "{strike}: kinematics {kt}, run {expected}"
        );
        // The same rigid geometry turned as far: the scheme's generic model agrees.
        let model: f64 = row["model_kt"].parse().unwrap();
        assert!((kt - model).abs() < 1e-6, "{strike}: {kt} vs {model}");
    }
    // The summary and the JSON carry it too.
    let summary = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    let mk: Vec<_> = csv_rows(&summary)
        .into_iter()
        .filter(|r| r["measurement"] == "mechanism_kt")
        .collect();
    assert_eq!(mk.len(), rows.len());
    for r in &mk {
        assert_eq!(r["value"], rows[&r["strike"]]["mechanism_kt"]);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/kinematics.json")).unwrap())
            .unwrap();
    for s in json["strikes"].as_array().unwrap() {
        let row = &rows[s["strike"].as_str().unwrap()];
        assert_eq!(s["four_bar"]["mechanism"], "oral-jaw-rotation");
        let kt = s["four_bar"]["mechanism_kt"].as_f64().unwrap();
        assert_eq!(kt, row["mechanism_kt"].parse::<f64>().unwrap());
    }
}

#[test]
fn groups_summarize_the_mechanism_kt_too() {
    let dir = scratch("groups");
    let rows = modelled(&dir.join("out"), &[STRIKES], &["--by", "file"]);
    let kts: Vec<f64> = rows
        .values()
        .map(|r| r["mechanism_kt"].parse().unwrap())
        .collect();
    let mean = kts.iter().sum::<f64>() / kts.len() as f64;
    let groups = std::fs::read_to_string(dir.join("out/groups.csv")).unwrap();
    let row = csv_rows(&groups)
        .into_iter()
        .find(|r| r["measurement"] == "mechanism_kt")
        .unwrap_or_else(|| panic!("no mechanism_kt in {groups}"));
    assert_eq!(row["n"], kts.len().to_string());
    let got: f64 = row["mean"].parse().unwrap();
    assert!((got - mean).abs() <= 1e-12 * mean.abs(), "{got} vs {mean}");
    // After the strike's own quantities.
    let measurements: Vec<String> = csv_rows(&groups)
        .into_iter()
        .map(|r| r["measurement"].clone())
        .collect();
    assert_eq!(
        measurements.last().map(String::as_str),
        Some("mechanism_kt")
    );
    assert!(
        measurements.iter().any(|m| m == "model_kt"),
        "{measurements:?}"
    );
}

#[test]
fn the_model_s_columns_are_in_the_header_when_no_strike_was_measured() {
    let dir = scratch("none-measured");
    let strikes = dir.join("one-landmark.csv");
    std::fs::write(
        &strikes,
        "strike,frame,landmark,x,y\ns1,1,quadrate_articular,0,0\n",
    )
    .unwrap();
    let (code, _, stderr) = output(
        jawlink()
            .arg("kinematics")
            .arg(&strikes)
            .args(["--scheme", SCHEME, "--linkage", LINKAGE, "-o"])
            .arg(dir.join("out")),
    );
    assert_eq!(code, Some(2), "{stderr}");
    let csv = std::fs::read_to_string(dir.join("out/strikes.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with(",mechanism,mechanism_kt,mechanism_input_rotation_deg"),
        "{header}"
    );
    assert_eq!(csv.lines().count(), 1, "{csv}");
}

/// The strike file mirrored (x negated): a left-facing fish filmed as a right-facing one.
fn mirrored(dir: &Path) -> String {
    let text = std::fs::read_to_string(root().join(STRIKES)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split(',').collect();
        match cells[..] {
            [s, f, l, x, y] if x.parse::<f64>().is_ok() => {
                let x: f64 = x.parse().unwrap();
                out.push_str(&format!("{s},{f},{l},{},{y}\n", -x));
            }
            _ => out.push_str(&format!("{line}\n")),
        }
    }
    let path = dir.join("mirrored-strikes.csv");
    std::fs::write(&path, out).unwrap();
    path.display().to_string()
}

#[test]
fn mirrored_strikes_give_the_same_mechanism_kt_for_either_rotation_sense() {
    let dir = scratch("mirror");
    let mirror = mirrored(&dir);
    // The declared linkage opens with a positive rotation; the generic four-bar counts
    // counterclockwise, so a mirrored strike turns it the other way.
    let generic_map = dir.join("generic.toml");
    let scheme = std::fs::read_to_string(root().join(SCHEME)).unwrap();
    std::fs::write(
        &generic_map,
        format!(
            "{}\n[map.four-bar]\ninput_pivot = \"quadrate_articular\"\ninput_coupler = \"lower_jaw_maxilla\"\ncoupler_output = \"maxilla_nasal\"\noutput_pivot = \"nasal_neurocranium\"\n",
            scheme.replace("kt_link = \"coupler\"", "kt_link = \"output\"")
        ),
    )
    .unwrap();
    for (scheme, model) in [
        (SCHEME.to_owned(), "oral-jaw-rotation"),
        (generic_map.display().to_string(), "four-bar"),
    ] {
        let kts = |file: &str, out: &str| -> Vec<(String, f64)> {
            let (code, _, stderr) = output(
                jawlink()
                    .args([
                        "kinematics",
                        file,
                        "--scheme",
                        &scheme,
                        "--linkage",
                        LINKAGE,
                    ])
                    .args(["--model", model, "-o"])
                    .arg(dir.join(out)),
            );
            assert_eq!(code, Some(0), "{model}: {stderr}");
            let strikes = std::fs::read_to_string(dir.join(out).join("strikes.csv")).unwrap();
            csv_rows(&strikes)
                .into_iter()
                .map(|r| {
                    assert_eq!(r["mechanism"], model);
                    let model_kt: f64 = r["model_kt"].parse().unwrap();
                    let kt: f64 = r["mechanism_kt"].parse().unwrap();
                    // Both are the first frame's rigid four-bar turned as far.
                    assert!((kt - model_kt).abs() < 1e-6, "{model}: {kt} vs {model_kt}");
                    (r["strike"].clone(), kt)
                })
                .collect()
        };
        let plain = kts(STRIKES, &format!("{model}-plain"));
        let flipped = kts(&mirror, &format!("{model}-mirrored"));
        assert_eq!(plain.len(), flipped.len());
        for ((s, a), (_, b)) in plain.iter().zip(&flipped) {
            assert!((a - b).abs() < 1e-9, "{model} {s}: {a} vs mirrored {b}");
        }
    }
}

#[test]
fn an_unknown_model_lists_the_known_ids() {
    // Named by --model: the registry with the run's declarations.
    let (code, _, stderr) = output(jawlink().args([
        "kinematics",
        STRIKES,
        "--scheme",
        SCHEME,
        "--linkage",
        LINKAGE,
        "--model",
        "oral-jaw-rotaton",
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("unknown mechanism `oral-jaw-rotaton`"),
        "{stderr}"
    );
    assert!(
        stderr.contains("did you mean `oral-jaw-rotation`?"),
        "{stderr}"
    );
    assert!(
        stderr.contains("known mechanisms: four-bar, oral"),
        "{stderr}"
    );
    // Named by the scheme without its --linkage: pointed at, with the way to declare it.
    let (code, _, stderr) = output(jawlink().args(["kinematics", STRIKES, "--scheme", SCHEME]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("unknown mechanism `oral-jaw-rotation`"),
        "{stderr}"
    );
    assert!(stderr.contains("oral-jaw-model.toml:"), "{stderr}");
    assert!(stderr.contains("--linkage FILE"), "{stderr}");
}

#[test]
fn a_muscle_driven_model_is_refused_naming_its_driver() {
    let (code, stdout, stderr) = output(jawlink().args([
        "kinematics",
        STRIKES,
        "--scheme",
        SCHEME,
        "--linkage",
        "fixtures/linkages/cranial-elevation.toml",
        "--model",
        "cranial-elevation",
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stdout.is_empty(), "{stdout}");
    assert!(
        stderr.contains("`cranial-elevation` is not driven by an input rotation"),
        "{stderr}"
    );
    assert!(stderr.contains("epaxialis"), "{stderr}");
    assert!(stderr.contains("driver = \"muscle\""), "{stderr}");
}

#[test]
fn an_unmapped_landmark_is_one_error_for_the_file() {
    let dir = scratch("unmapped");
    let scheme = std::fs::read_to_string(root().join(SCHEME)).unwrap();
    let path = dir.join("scheme.toml");
    std::fs::write(
        &path,
        scheme.replace("jaw_joint = \"quadrate_articular\"\n", ""),
    )
    .unwrap();
    let (code, _, stderr) = output(
        jawlink()
            .args(["kinematics", STRIKES, "--scheme"])
            .arg(&path)
            .args(["--linkage", LINKAGE]),
    );
    assert_eq!(code, Some(2), "{stderr}");
    // The message wraps at the terminal width.
    let one_line = stderr.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        one_line.contains(
            "mechanism `oral-jaw-rotation` needs landmark(s) | `jaw_joint` that no strike"
        ) || one_line
            .contains("mechanism `oral-jaw-rotation` needs landmark(s) `jaw_joint` that no strike"),
        "{stderr}"
    );
    assert_eq!(stderr.matches("needs landmark").count(), 1, "{stderr}");
    assert!(stderr.contains("[map.oral-jaw-rotation]"), "{stderr}");
}
