//! Several mechanisms' parameter tables in one run (issue 21, capability 5): a `mechanism`
//! column runs each row with its own mechanism, and `-m` with tables of different mechanisms
//! says which mechanism each was read as.

use std::collections::BTreeMap;

use super::{jawlink, output};

/// Oral rows (the bundled Cheilinus lengths), opercular rows (Thompson et al. 2017's test
/// example and two illustrative fish) and hyoid rows, each table by anatomical names.
/// `neurocranium_length` is the oral jaw's fixed link and the hyoid's input link: each row
/// reads it as its own mechanism's.
const ORAL: &str = "specimen,species,fixed_length,lower_jaw_length,maxilla_length,nasal_length,input_angle_deg\n\
    L1,Cheilinus chlorourus,1.2355,1.2238,0.6000,1.1819,49.635\n\
    L2,Cheilinus chlorourus,1.3537,1.3790,0.6366,1.3112,50.411\n\
    L3,Cheilinus chlorourus,1.1120,1.0950,0.5491,1.0279,48.525\n";
const OPERCULAR: &str = "specimen,species,suspensorium_length,opercle_length,interopercle_length,lower_jaw_length,diagonal\n\
    T17-test,Thompson 2017,7.309,4.7918,6.91,0.895,7.2\n\
    L1,Cheilinus chlorourus,7.12,4.65,6.80,0.91,7.05\n\
    L2,Cheilinus chlorourus,7.40,4.90,7.02,0.88,7.31\n";
const HYOID: &str = "specimen,species,pectoral_girdle_length,neurocranium_length,hyoid_length,sternohyoideus_length,input_angle_deg\n\
    H1,Cheilinus chlorourus,1.0,1.2,1.5,0.8,60\n\
    H2,Cheilinus chlorourus,1.1,1.25,1.45,0.85,65\n";

/// The three tables as one, rows interleaved, with a `mechanism` column (in any case).
fn mixed() -> String {
    let columns = [
        "specimen",
        "Mechanism",
        "species",
        "fixed_length",
        "lower_jaw_length",
        "maxilla_length",
        "nasal_length",
        "input_angle_deg",
        "suspensorium_length",
        "opercle_length",
        "interopercle_length",
        "diagonal",
        "pectoral_girdle_length",
        "neurocranium_length",
        "hyoid_length",
        "sternohyoideus_length",
    ];
    let mut rows: Vec<(usize, String)> = Vec::new();
    for (mechanism, table) in [("oral", ORAL), ("Opercular", OPERCULAR), ("hyoid", HYOID)] {
        let mut lines = table.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        for (i, line) in lines.enumerate() {
            let cells: BTreeMap<&str, &str> = header.iter().copied().zip(line.split(',')).collect();
            let row: Vec<&str> = columns
                .iter()
                .map(|c| match *c {
                    "Mechanism" => mechanism,
                    c => cells.get(c).copied().unwrap_or(""),
                })
                .collect();
            rows.push((i, row.join(",")));
        }
    }
    rows.sort_by_key(|(i, _)| *i);
    let body: Vec<String> = rows.into_iter().map(|(_, r)| r).collect();
    format!("{}\n{}\n", columns.join(","), body.join("\n"))
}

/// A CSV as rows of column name to cell, keyed by (mechanism, specimen).
fn by_specimen(csv: &str) -> BTreeMap<(String, String), BTreeMap<String, String>> {
    super::csv_rows(csv)
        .into_iter()
        .map(|row| ((row["mechanism"].clone(), row["specimen"].clone()), row))
        .collect()
}

/// stderr with miette's wrapping undone.
fn flat(stderr: &str) -> String {
    stderr
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace(" | ", " ")
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn a_mixed_caliper_table_gives_the_numbers_of_separate_runs() {
    let dir = tempfile::tempdir().unwrap();
    let table = write(&dir, "mixed.csv", &mixed());
    let (code, together, err) = output(jawlink().args(["run", &table, "-f", "csv", "--no-steps"]));
    assert_eq!(code, Some(0), "{err}");
    let together = by_specimen(&together);
    assert_eq!(together.len(), 8);
    let mut compared = 0;
    for (mechanism, text) in [("oral", ORAL), ("opercular", OPERCULAR), ("hyoid", HYOID)] {
        let alone = write(&dir, &format!("{mechanism}.csv"), text);
        let (code, csv, err) =
            output(jawlink().args(["run", &alone, "-m", mechanism, "-f", "csv", "--no-steps"]));
        assert_eq!(code, Some(0), "{err}");
        for (key, row) in by_specimen(&csv) {
            let mixed = &together[&key];
            for (column, cell) in &row {
                if column != "set" {
                    assert_eq!(mixed.get(column), Some(cell), "{key:?} {column}");
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 8 * 20, "{compared}");
    // The test example's KT, as its code gives it.
    let kt: f64 = together[&("opercular".to_owned(), "T17-test".to_owned())]["kt"]
        .parse()
        .unwrap();
    assert!((kt - 6.15).abs() < 0.01, "{kt}");
    // `--param` reaches the mechanisms that have it (only the hyoid's muscle shortens).
    let (code, csv, err) = output(jawlink().args([
        "run",
        &table,
        "-f",
        "csv",
        "--no-steps",
        "--param",
        "sternohyoideus_shortening=0.1",
    ]));
    assert_eq!(code, Some(0), "{err}");
    let shortened = by_specimen(&csv);
    let key = |m: &str, s: &str| (m.to_owned(), s.to_owned());
    assert_eq!(
        shortened[&key("oral", "L1")]["kt"],
        together[&key("oral", "L1")]["kt"]
    );
    assert_ne!(
        shortened[&key("hyoid", "H1")]["sternohyoideus_kt"],
        together[&key("hyoid", "H1")]["sternohyoideus_kt"]
    );
    let (code, _, err) = output(jawlink().args(["run", &table, "--param", "no_such_key=1"]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("unknown parameter `no_such_key`"), "{err}");
    // `--out` writes one summary per mechanism, as for a map.
    let out = dir.path().join("out");
    let (code, _, err) = output(
        jawlink()
            .args(["run", &table, "--no-steps", "--out"])
            .arg(&out),
    );
    assert_eq!(code, Some(0), "{err}");
    for m in ["oral", "opercular", "hyoid"] {
        assert!(out.join(format!("summary-{m}.csv")).exists(), "{m}");
    }
}

#[test]
fn with_m_a_row_of_another_mechanism_fails_naming_file_line_and_specimen() {
    let dir = tempfile::tempdir().unwrap();
    let table = write(&dir, "mixed.csv", &mixed());
    let (code, csv, err) = output(jawlink().args(["run", &table, "-m", "oral", "-f", "csv"]));
    assert_eq!(code, Some(1), "{err}");
    let err = flat(&err);
    assert!(
        err.contains("mixed.csv:3: specimen `T17-test`: the row's mechanism is `Opercular`, but --mechanism says `oral`"),
        "{err}"
    );
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let status = reader
        .headers()
        .unwrap()
        .iter()
        .position(|c| c == "status")
        .unwrap();
    let statuses: Vec<String> = reader
        .records()
        .map(|r| r.unwrap()[status].to_owned())
        .collect();
    assert_eq!(statuses.len(), 8, "{csv}");
    assert_eq!(
        statuses.iter().filter(|s| *s == "ok").count(),
        3,
        "the oral rows still run"
    );
}

#[test]
fn m_with_tables_of_different_mechanisms_says_what_each_was_read_as() {
    let dir = tempfile::tempdir().unwrap();
    let oral = write(&dir, "oral.csv", ORAL);
    let opercular = write(&dir, "opercular.csv", OPERCULAR);
    let (code, out, err) = output(jawlink().args(["run", &oral, &opercular, "-m", "oral"]));
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty(), "{out}");
    let flat = flat(&err);
    assert!(
        flat.contains("oral.csv: read as `oral` (5 of its columns"),
        "{flat}"
    );
    assert!(
        flat.contains("opercular.csv: read as `oral`, but its columns `suspensorium_length`, `opercle_length`, `interopercle_length` are parameters of `opercular`"),
        "{flat}"
    );
    assert!(flat.contains("add a `mechanism` column"), "{flat}");
    assert!(flat.contains("opercular.csv with `-m opercular`"), "{flat}");
    // Each with its own -m, or the tables' engineering names (every four-bar's), still run.
    let (code, _, err) = output(jawlink().args(["run", &opercular, "-m", "opercular"]));
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn a_mechanism_column_naming_no_mechanism_or_empty_cells_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let text = mixed().replace(",hyoid,", ",hyiod,");
    let table = write(&dir, "typo.csv", &text);
    let (code, _, err) = output(jawlink().args(["run", &table]));
    assert_eq!(code, Some(2), "{err}");
    let err = flat(&err);
    assert!(
        err.contains("the `mechanism` column names `hyiod`, which is not a mechanism"),
        "{err}"
    );
    assert!(err.contains("did you mean `hyoid`"), "{err}");
    // A row naming none fails alone (reported once), the others run.
    let text = mixed().replacen(",hyoid,", ",,", 1);
    let table = write(&dir, "empty.csv", &text);
    let (code, csv, err) = output(jawlink().args(["run", &table, "-f", "csv"]));
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.matches("empty `mechanism` cell").count(), 1, "{err}");
    let ok = by_specimen(&csv)
        .values()
        .filter(|r| r["status"] == "ok")
        .count();
    assert_eq!(ok, 7, "{csv}");
    // An oral row giving an opercular length fails: parameters are checked per row.
    let text = mixed().replacen(
        "L1,oral,Cheilinus chlorourus,1.2355,1.2238,0.6000,1.1819,49.635,",
        "L1,oral,Cheilinus chlorourus,1.2355,1.2238,0.6000,1.1819,49.635,7.0",
        1,
    );
    let table = write(&dir, "extra.csv", &text);
    let (code, _, err) = output(jawlink().args(["run", &table, "-f", "csv"]));
    assert_eq!(code, Some(1), "{err}");
    let err = flat(&err);
    assert!(
        err.contains("specimen `L1`: unknown parameter `suspensorium_length`"),
        "{err}"
    );
}
