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

/// [`lakes_csv`] digitized twice: a `replicate` column, the second digitization's
/// coordinates moved by a small deterministic offset per fish and landmark; only the fish
/// of lake `only` when given.
fn lakes_replicates_csv(only: Option<&str>) -> String {
    let mut out = String::from("specimen,Lake,Sex,replicate,landmark,x,y\n");
    let lines: Vec<String> = lakes_csv().lines().skip(1).map(str::to_owned).collect();
    for replicate in 1..=2 {
        for (i, line) in lines.iter().enumerate() {
            let c: Vec<&str> = line.split(',').collect();
            if only.is_some_and(|l| l != c[1]) {
                continue;
            }
            let (x, y): (f64, f64) = (c[4].parse().unwrap(), c[5].parse().unwrap());
            let d = if replicate == 1 {
                0.0
            } else {
                0.01 * (((i * 7919) % 13) as f64 - 6.0) / 6.0
            };
            out += &format!(
                "{},{},{},{replicate},{},{},{}\n",
                c[0],
                c[1],
                c[2],
                c[3],
                x + d,
                y - 0.5 * d
            );
        }
    }
    // A specimen's rows of one replicate must be consecutive: sort by fish, then replicate.
    let mut rows: Vec<&str> = out.lines().skip(1).collect();
    rows.sort_by_key(|l| {
        let c: Vec<&str> = l.split(',').collect();
        (c[0].parse::<u32>().unwrap(), c[3].to_owned())
    });
    format!(
        "specimen,Lake,Sex,replicate,landmark,x,y\n{}\n",
        rows.join("\n")
    )
}

/// `repeatability` of a replicate table `csv` with `args`.
fn repeatability(csv: &str, args: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("replicates.csv");
    std::fs::write(&path, csv).unwrap();
    super::output(
        jawlink()
            .arg("repeatability")
            .arg(&path)
            .args(["-m", "pharyngeal"])
            .args(args),
    )
}

/// The `pharyngeal,kt` rows of a `repeatability.csv`, as cells.
fn kt_rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .filter(|l| l.starts_with("pharyngeal,kt,"))
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

#[test]
fn repeatability_by_a_column_reports_r_per_group_named_by_it() {
    let all = lakes_replicates_csv(None);
    let (code, csv, err) = repeatability(&all, &["--by", "lake", "-f", "csv"]);
    assert_eq!(code, Some(0), "{err}");
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "mechanism,key,n_specimens,replicates,r,r_se,me_percent,within_sd,among_sd,note,species,var_among,alias,Lake"
    );
    let rows = kt_rows(&csv);
    assert_eq!(rows.len(), 3, "{csv}");
    // Pooled first (no lake), then each lake, its R that of its fish alone.
    assert_eq!((rows[0][13].as_str(), rows[0][2].as_str()), ("", "6"));
    for (row, lake) in rows[1..].iter().zip(["Crystal", "Paxton"]) {
        assert_eq!(row[13], lake);
        assert_eq!(row[10], "", "grouped by lake, not species");
        assert_eq!(row[2], "3");
        let (code, alone, err) = repeatability(&lakes_replicates_csv(Some(lake)), &["-f", "csv"]);
        assert_eq!(code, Some(0), "{err}");
        let alone = &kt_rows(&alone)[0];
        for i in [4, 5, 6, 7] {
            let (a, b): (f64, f64) = (row[i].parse().unwrap(), alone[i].parse().unwrap());
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                "{lake} column {i}: {a} vs {b}"
            );
        }
    }
    assert_ne!(rows[1][4], rows[2][4], "the two lakes' R differ");
    // The table and JSON name the group by the column.
    let (_, table, _) = repeatability(&all, &["--by", "Lake"]);
    assert!(
        table.contains("pharyngeal, 2 groups of Lake pooled: 6 specimens"),
        "{table}"
    );
    assert!(
        table.contains("\npharyngeal, Lake = Crystal: 3 specimens"),
        "{table}"
    );
    let (_, json, _) = repeatability(&all, &["--by", "Lake", "-f", "json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let kt: Vec<&serde_json::Value> = v["repeatability"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["key"] == "kt")
        .collect();
    assert_eq!(kt.len(), 3);
    assert!(kt[0].get("Lake").is_none());
    assert_eq!(
        (kt[1]["Lake"].as_str(), kt[2]["Lake"].as_str()),
        (Some("Crystal"), Some("Paxton"))
    );
    // Two columns: a group per (lake, sex); species among them fills `species`.
    let (code, csv, _) = repeatability(&all, &["--by", "Lake", "--by", "Sex", "-f", "csv"]);
    assert_eq!(code, Some(0));
    assert!(
        csv.lines().next().unwrap().ends_with(",alias,Lake,Sex"),
        "{csv}"
    );
    assert_eq!(kt_rows(&csv).len(), 5, "{csv}");
    // Without --by the groups are species: one here, so only the pooled rows.
    let (_, csv, _) = repeatability(&all, &["-f", "csv"]);
    assert!(csv.lines().next().unwrap().ends_with(",alias"), "{csv}");
    assert_eq!(kt_rows(&csv).len(), 1, "{csv}");
}

#[test]
fn repeatability_by_a_column_the_input_lacks_lists_what_it_has() {
    let (code, _, err) = repeatability(&lakes_replicates_csv(None), &["--by", "site"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("has no column `site`"), "{err}");
    assert!(err.contains("Lake, Sex, replicate, and species"), "{err}");
    // A column whose value changes between a fish's digitizations groups it by its first.
    let (code, _, err) = repeatability(&lakes_replicates_csv(None), &["--by", "replicate"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning: 6 specimen(s) have digitizations that differ in replicate"),
        "{err}"
    );
}
