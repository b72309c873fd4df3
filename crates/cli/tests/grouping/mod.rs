//! Results by any column (issue 21, capability 4): `survey --by COLUMN` groups by a lake,
//! site or sex column and names the group by the column's own name.

use super::{jawlink, root};

/// The Table 3 landmarks as a landmark CSV with a `Lake` column (fish 1-3 in `Crystal`, 4-6
/// in `Paxton`) and a `Sex` column.
fn lakes_csv() -> String {
    let text = std::fs::read_to_string(
        root().join("fixtures/reference/grubich-westneat-2006-landmarks.csv"),
    )
    .unwrap();
    let mut out = String::from("specimen,Lake,Sex,landmark,x,y\n");
    for line in text.lines().skip(1).filter(|l| !l.starts_with('#')) {
        let c: Vec<&str> = line.trim().split(',').collect();
        if c.len() != 4 {
            continue;
        }
        let fish: u32 = c[0].parse().unwrap();
        let lake = if fish <= 3 { "Crystal" } else { "Paxton" };
        let sex = if fish % 2 == 0 { "F" } else { "M" };
        out += &format!("{},{lake},{sex},{},{},{}\n", c[0], c[1], c[2], c[3]);
    }
    out
}

fn output(args: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lakes.csv");
    std::fs::write(&path, lakes_csv()).unwrap();
    super::output(
        jawlink()
            .arg(args[0])
            .arg(&path)
            .args(["-m", "pharyngeal"])
            .args(&args[1..]),
    )
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn survey_by_a_column_names_the_group_by_it() {
    let (code, run, err) = output(&["run", "-f", "csv"]);
    assert_eq!(code, Some(0), "{err}");
    let header: Vec<&str> = run.lines().next().unwrap().split(',').collect();
    let (kt, lake) = (
        header.iter().position(|c| *c == "kt").unwrap(),
        header.iter().position(|c| *c == "Lake").unwrap(),
    );
    let by_lake = |name: &str| -> Vec<f64> {
        run.lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|c| c[lake] == name)
            .map(|c| c[kt].parse().unwrap())
            .collect()
    };
    let (crystal, paxton) = (by_lake("Crystal"), by_lake("Paxton"));
    assert_eq!((crystal.len(), paxton.len()), (3, 3));

    // `--by lake` finds the column whatever its case and names it as the file does.
    let (code, csv, err) = output(&["survey", "--by", "lake", "-f", "csv"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        csv.starts_with("Lake,mechanism,key,n,mean,sd,alias\n"),
        "{csv}"
    );
    for (name, values) in [("Crystal", &crystal), ("Paxton", &paxton)] {
        let row: Vec<&str> = csv
            .lines()
            .find(|l| l.starts_with(&format!("{name},pharyngeal,kt,")))
            .unwrap_or_else(|| panic!("{csv}"))
            .split(',')
            .collect();
        assert_eq!(row[3], "3");
        let m: f64 = row[4].parse().unwrap();
        assert!((m - mean(values)).abs() < 1e-12, "{name}: {m}");
    }
    // Two columns: one group per (lake, sex), each a column of its own.
    let (code, csv, _) = output(&["survey", "--by", "Lake", "--by", "Sex", "-f", "csv"]);
    assert_eq!(code, Some(0));
    assert!(
        csv.starts_with("Lake,Sex,mechanism,key,n,mean,sd,alias\n"),
        "{csv}"
    );
    let kt_rows = csv
        .lines()
        .filter(|l| l.contains(",pharyngeal,kt,"))
        .count();
    assert_eq!(kt_rows, 4, "{csv}");
    // The table and JSON name it too.
    let (_, table, _) = output(&["survey", "--by", "Lake"]);
    assert!(
        table.lines().next().unwrap().starts_with("Lake "),
        "{table}"
    );
    let (_, json, _) = output(&["survey", "--by", "Lake", "-f", "json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(
        v["groups"]
            .as_array()
            .unwrap()
            .iter()
            .all(|g| g["Lake"].is_string())
    );
}

#[test]
fn a_column_the_input_lacks_is_an_error_naming_what_it_has() {
    let (code, _, err) = output(&["survey", "--by", "site"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("has no column `site`"), "{err}");
    assert!(err.contains("Lake, Sex, and species"), "{err}");
}

#[test]
fn measurement_error_groups_the_same_way() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let (code, _, err) = output(&[
        "survey",
        "--by",
        "Lake",
        "--digitization-error",
        "0.02",
        "--replicates",
        "50",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let groups = std::fs::read_to_string(out_dir.join("measurement-error.csv")).unwrap();
    assert!(groups.starts_with("Lake,mechanism,key,n,"), "{groups}");
    let pairs = std::fs::read_to_string(out_dir.join("species-differences.csv")).unwrap();
    assert!(pairs.starts_with("mechanism,key,Lake_a,Lake_b,"), "{pairs}");
    assert!(pairs.contains(",Crystal,Paxton,"), "{pairs}");
}

/// `uncertainty.csv` carries each specimen's own species (a CSV `species` column) and its
/// grouping columns, as `summary.csv` does.
#[test]
fn uncertainty_csv_carries_species_and_groups() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lakes.csv");
    let text = lakes_csv().replacen("specimen,", "specimen,species,", 1);
    let text: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| match i {
            0 => l.to_owned(),
            _ => l.replacen(',', ",Sciaenops ocellatus,", 1),
        })
        .collect();
    std::fs::write(&path, text.join("\n") + "\n").unwrap();
    let out_dir = dir.path().join("out");
    let out = jawlink()
        .arg("run")
        .arg(&path)
        .args(["-m", "pharyngeal", "--digitization-error", "0.02"])
        .args(["--replicates", "20", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(out_dir.join("uncertainty.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "set,specimen,species,mechanism,key,estimate,mean,sd,q025,q975,n_ok,n_failed,Lake,Sex"
        )
    );
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(first[2], "Sciaenops ocellatus");
    assert_eq!(&first[first.len() - 2..], ["Crystal", "M"]);
}

/// The survey figure heads its group column with the `--by` column's name.
#[test]
fn the_survey_figure_names_the_group_column() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let (code, _, err) = output(&["survey", "--by", "Lake", "--out", out_dir.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let svg = std::fs::read_to_string(out_dir.join("survey.svg")).unwrap();
    assert!(svg.contains(">Lake<"), "no Lake heading");
    assert!(svg.contains(">Crystal<") && svg.contains(">Paxton<"));
}
