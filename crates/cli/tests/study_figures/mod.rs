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
