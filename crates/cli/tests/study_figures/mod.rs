//! Figures of study-sized runs (issue 23): `kinematics --by`, `--strikes`, `--figure-width`.

use super::{jawlink, output};

const SCHEME: &str = "fixtures/kinematics/oral-jaw.toml";
const STRIKES: &str = "fixtures/kinematics/lab-strikes.tps";
const TABLE: &str = "fixtures/kinematics/lab-strikes-table.csv";

/// The figures honour `--figure-width`, summarize each species with its n and draw the
/// strikes asked for one by one.
#[test]
fn kinematics_figures_are_per_group_and_as_wide_as_asked() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, err) = output(jawlink().args([
        "kinematics",
        STRIKES,
        "--scheme",
        SCHEME,
        "--strike-table",
        TABLE,
        "--by",
        "species",
        "--figure-width",
        "85",
        "--strikes",
        "Lepomis_gibbosus_LG01_12",
        "-o",
        dir.path().to_str().unwrap(),
    ]));
    assert_eq!(code, Some(0), "{err}");
    let svg = std::fs::read_to_string(dir.path().join("figures/trace-gape.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert_eq!(doc.root_element().attribute("width"), Some("85mm"));
    let means: Vec<(&str, &str)> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("mean"))
        .map(|n| {
            (
                n.attribute("data-group").unwrap(),
                n.attribute("data-n").unwrap(),
            )
        })
        .collect();
    assert_eq!(
        means,
        [("Lepomis gibbosus", "2"), ("Lepomis macrochirus", "2")],
        "{svg}"
    );
    let drawn: Vec<&str> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("strike"))
        .filter_map(|n| n.attribute("data-strike"))
        .collect();
    assert_eq!(drawn, ["Lepomis_gibbosus_LG01_12"]);
}

/// An unknown `--strikes` name is a usage error (exit 2) listing the close names.
#[test]
fn an_unknown_strike_lists_close_names() {
    let (code, _, err) = output(jawlink().args([
        "kinematics",
        STRIKES,
        "--scheme",
        SCHEME,
        "--strike-table",
        TABLE,
        "--strikes",
        "Lepomis_gibbosus_LG01_1",
    ]));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("no strike `Lepomis_gibbosus_LG01_1` was measured"),
        "{err}"
    );
    assert!(
        err.contains("close names: Lepomis_gibbosus_LG01_1"),
        "{err}"
    );
}

/// `survey --key a --key b` draws one panel per key; `--order first` is accepted.
#[test]
fn survey_figure_has_a_panel_per_key() {
    let dir = tempfile::tempdir().unwrap();
    // The Table 3 landmarks with a `specimen` header, fish 1-3 and 4-6 in two lakes.
    let text = std::fs::read_to_string(
        super::root().join("fixtures/reference/grubich-westneat-2006-landmarks.csv"),
    )
    .unwrap();
    let mut csv = String::from("specimen,Lake,landmark,x,y\n");
    for line in text
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (fish, rest) = line.split_once(',').unwrap();
        let lake = if fish.parse::<u32>().unwrap() <= 3 {
            "b"
        } else {
            "a"
        };
        csv += &format!("{fish},{lake},{rest}\n");
    }
    let path = dir.path().join("lakes.csv");
    std::fs::write(&path, csv).unwrap();
    let out = dir.path().join("out");
    let (code, _, err) = output(jawlink().args([
        "survey",
        path.to_str().unwrap(),
        "--by",
        "Lake",
        "-m",
        "pharyngeal",
        "--key",
        "kt",
        "--key",
        "eb4_rotation_deg",
        "--order",
        "first",
        "--figure-width",
        "85",
        "-o",
        out.to_str().unwrap(),
    ]));
    assert_eq!(code, Some(0), "{err}");
    let svg = std::fs::read_to_string(out.join("survey.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let facets = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("facet"))
        .count();
    assert_eq!(facets, 2, "{svg}");
    assert_eq!(doc.root_element().attribute("width"), Some("85mm"));
    // First appearance: lake b (fish 1-3) before lake a in both panels.
    let labels: Vec<&str> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("group-label"))
        .filter_map(|n| n.text())
        .collect();
    assert_eq!(labels, ["b", "a", "b", "a"]);
}

/// `decouple --out` with a tree adds the contrasts diagnostic and the residuals plot, one
/// point per contrast and per species.
#[test]
fn decouple_writes_the_contrast_diagnostic_and_the_residuals() {
    let dir = tempfile::tempdir().unwrap();
    let sets: Vec<String> = std::fs::read_dir(super::root().join("fixtures/decoupling"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.to_str().unwrap().to_owned())
        .collect();
    let (code, _, err) = output(jawlink().arg("decouple").args(&sets).args([
        "--covariates",
        "fixtures/decoupling/covariates.csv",
        "--tree",
        "fixtures/decoupling/tree.nwk",
        "--out",
        dir.path().to_str().unwrap(),
    ]));
    assert_eq!(code, Some(0), "{err}");
    let points = |name: &str| {
        let svg = std::fs::read_to_string(dir.path().join(name)).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let panels = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("panel"))
            .count();
        let points = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("point"))
            .count();
        (panels, points)
    };
    // Six species: five contrasts per trait; residuals of at most six species per fit (a
    // species without a covariate value is left out of its fits).
    let (panels, n) = points("contrasts.svg");
    assert!(
        panels >= 2 && n <= 5 * panels && n >= 3 * panels,
        "{panels} {n}"
    );
    let (panels, n) = points("residuals.svg");
    assert!(
        panels >= 2 && n <= 6 * panels && n >= 4 * panels,
        "{panels} {n}"
    );
}

/// `survey --order first` places a group where its first row is, even when that specimen
/// failed: fish 1 (lake a, its landmarks all at one point) fails, so lake a comes before
/// lake b (fish 2-3) although its first success (fish 4) comes after.
#[test]
fn survey_first_order_counts_failed_rows() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        super::root().join("fixtures/reference/grubich-westneat-2006-landmarks.csv"),
    )
    .unwrap();
    let mut csv = String::from("specimen,Lake,landmark,x,y\n");
    for line in text
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (fish, rest) = line.split_once(',').unwrap();
        let n = fish.parse::<u32>().unwrap();
        let lake = if (2..=3).contains(&n) { "b" } else { "a" };
        let rest = if n == 1 {
            let landmark = rest.split(',').next().unwrap();
            format!("{landmark},1.0,1.0")
        } else {
            rest.to_owned()
        };
        csv += &format!("{fish},{lake},{rest}\n");
    }
    let path = dir.path().join("lakes.csv");
    std::fs::write(&path, csv).unwrap();
    let out = dir.path().join("out");
    let (code, _, err) = output(jawlink().args([
        "survey",
        path.to_str().unwrap(),
        "--by",
        "Lake",
        "-m",
        "pharyngeal",
        "--order",
        "first",
        "-o",
        out.to_str().unwrap(),
    ]));
    assert_eq!(code, Some(1), "fish 1 fails: {err}");
    let svg = std::fs::read_to_string(out.join("survey.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let labels: Vec<&str> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("group-label"))
        .filter_map(|n| n.text())
        .collect();
    assert_eq!(labels, ["a", "b"], "{err}");
}
