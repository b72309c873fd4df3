//! Every record of a real tpsDig file read (issue 25): repeated `ID=` as replicate
//! digitizations, `NA` markers, generated names that never collide, partial `SCALE=`, `#`
//! comments, and a hint at `--map` for records with more landmarks than the mechanism.

use super::{jawlink, output, root};

/// The Table 3 tpsDig file.
fn table3() -> String {
    std::fs::read_to_string(root().join("fixtures/tps/grubich-westneat-2006.tps")).unwrap()
}

/// The 18-landmark labrid file and its map.
fn labrid() -> (String, String) {
    let map = root().join("fixtures/maps/labrid-head-18.toml");
    let tps = std::fs::read_to_string(root().join("fixtures/tps/labrid-head-18.tps")).unwrap();
    (tps, map.to_str().unwrap().to_owned())
}

/// `text` with every coordinate line's x moved by `dx` (a second digitizing session).
fn redigitized(text: &str, dx: f64) -> String {
    text.lines()
        .map(|l| {
            let parts: Vec<&str> = l.split_whitespace().collect();
            match parts[..] {
                [x, y] if x.parse::<f64>().is_ok() => {
                    format!("{} {y}", x.parse::<f64>().unwrap() + dx)
                }
                _ => l.to_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// Runs `jawlink <args> <file>` on `text` written as `name`: exit code, stdout, stderr.
fn run_on(name: &str, text: &str, args: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    output(jawlink().arg(args[0]).arg(&path).args(&args[1..]))
}

/// The cells of column `key` in a CSV.
fn column(csv: &str, key: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|c| *c == key).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap_or("").to_owned())
        .collect()
}

/// Two sessions concatenated, IDs restarting: all 12 records are read, each fish's two as
/// its replicates 1 and 2; `survey` counts six fish; `repeatability` finds six specimens
/// digitized twice.
#[test]
fn repeated_ids_are_replicate_digitizations() {
    let text = table3() + &redigitized(&table3(), 0.4);
    let pharyngeal = ["-m", "pharyngeal", "--species", "Sciaenops ocellatus"];
    let (code, out, err) = run_on(
        "two-sessions.tps",
        &text,
        &[&["run", "-f", "csv"][..], &pharyngeal].concat(),
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("6 specimen names are given more than once (12 records)"),
        "{err}"
    );
    assert_eq!(column(&out, "status"), vec!["ok"; 12]);
    let replicates = column(&out, "replicate");
    assert_eq!(&replicates[..7], ["1", "1", "1", "1", "1", "1", "2"]);
    assert_eq!(column(&out, "specimen")[6], "fish-1");

    let (code, out, err) = run_on(
        "two-sessions.tps",
        &text,
        &[&["survey", "-f", "csv"][..], &pharyngeal].concat(),
    );
    assert_eq!(code, Some(0), "{err}");
    let kt = out
        .lines()
        .find(|l| l.starts_with("Sciaenops ocellatus,pharyngeal,kt,"))
        .unwrap();
    assert_eq!(kt.split(',').nth(3), Some("6"), "{kt}");

    let (code, out, err) = run_on(
        "two-sessions.tps",
        &text,
        &[&["repeatability", "-f", "csv"][..], &pharyngeal].concat(),
    );
    assert_eq!(code, Some(0), "{err}");
    let kt: Vec<&str> = out
        .lines()
        .find(|l| l.starts_with("pharyngeal,kt,"))
        .unwrap_or_else(|| panic!("{out}"))
        .split(',')
        .collect();
    assert_eq!((kt[2], kt[3]), ("6", "2.0"), "{out}");
}

/// `import` keeps replicates apart (`replicate = "2"` in the set), and the set runs as
/// the file does.
#[test]
fn imported_replicates_run_like_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let tps = dir.path().join("two.tps");
    std::fs::write(&tps, table3() + &redigitized(&table3(), 0.4)).unwrap();
    let set = dir.path().join("two.toml");
    let out = jawlink()
        .arg("import")
        .arg(&tps)
        .args(["-m", "pharyngeal", "-o"])
        .arg(&set)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&set).unwrap();
    assert_eq!(text.matches("replicate = \"2\"").count(), 6);
    let csv = |path: &std::path::Path, extra: &[&str]| {
        let out = jawlink()
            .arg("run")
            .arg(path)
            .args(["-f", "csv"])
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        let text = String::from_utf8(out.stdout).unwrap();
        // The set column names the file; everything else must agree.
        text.lines()
            .map(|l| l.split_once(',').unwrap().1.to_owned())
            .collect::<Vec<_>>()
    };
    assert_eq!(csv(&set, &[]), csv(&tps, &["-m", "pharyngeal"]));
}

/// `--id image` names records by their images; `--id record` by position.
#[test]
fn id_option_chooses_what_names_a_specimen() {
    let args = |rule| ["run", "-f", "csv", "-m", "pharyngeal", "--id", rule];
    let (code, out, err) = run_on("t3.tps", &table3(), &args("image"));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(column(&out, "specimen")[0], "red-drum-1");
    let (code, out, err) = run_on("t3.tps", &table3(), &args("record"));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(column(&out, "specimen")[..2], ["#1", "#2"]);
    let (code, _, err) = run_on("t3.tps", &table3(), &args("name"));
    assert_eq!(code, Some(2));
    assert!(err.contains("expected one of id, image, record"), "{err}");
}

/// `NA NA` on a landmark no mechanism maps costs nothing; on a mapped one, that mechanism's
/// specimen names it missing while the others run.
#[test]
fn na_landmarks_are_missing_and_cost_only_who_needs_them() {
    let (tps, map) = labrid();
    // Landmark 18 (pectoral fin, unmapped) of the first record, then landmark 2 (oral).
    let lines: Vec<&str> = tps.lines().collect();
    let mut unmapped = lines.clone();
    unmapped[18] = "NA NA";
    let (code, out, err) = run_on(
        "na.tps",
        &(unmapped.join("\n") + "\n"),
        &["run", "-f", "csv", "--map", &map, "--units", "cm"],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(column(&out, "status").iter().all(|s| s == "ok"), "{out}");

    let mut mapped = lines.clone();
    mapped[2] = "nan nan";
    let (code, out, err) = run_on(
        "na.tps",
        &(mapped.join("\n") + "\n"),
        &["run", "-f", "csv", "--map", &map, "--units", "cm"],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("lower_jaw_maxilla"), "{err}");
    let failed: Vec<String> = out
        .lines()
        .filter(|l| l.contains(",failed,"))
        .map(str::to_owned)
        .collect();
    assert_eq!(
        failed.len(),
        1,
        "only the oral jaw of the first fish fails: {out}"
    );
}

/// Where only some records have `SCALE=`, the others are refused with a reason and the run
/// says so; `--ignore-scale` reads them all in pixels.
#[test]
fn partial_scale_never_mixes_units_silently() {
    let (tps, map) = labrid();
    let records = tps.matches("SCALE=").count();
    assert!(records >= 2);
    let partial = tps.replacen("SCALE=0.01\n", "", 1);
    let run = ["run", "-f", "csv", "--map", &map, "-m", "oral"];
    let (code, out, err) = run_on("partial.tps", &partial, &run);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(&format!(
            "only {} of {records} records have `SCALE=`",
            records - 1
        )),
        "{err}"
    );
    assert!(err.contains("--ignore-scale"), "{err}");
    assert_eq!(column(&out, "status")[0], "failed");
    let (code, out, err) = run_on(
        "partial.tps",
        &partial,
        &[&run[..], &["--ignore-scale"]].concat(),
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(column(&out, "status").iter().all(|s| s == "ok"));
}

/// A `#` comment above the first record is skipped with a note; a record with more
/// landmarks than the mechanism points at `--map`.
#[test]
fn comments_are_skipped_and_extra_landmarks_point_at_a_map() {
    let text = format!("# exported by an R script\n{}", table3());
    let (code, _, err) = run_on("c.tps", &text, &["run", "-m", "pharyngeal"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("1 line before the first `LM=` record skipped"),
        "{err}"
    );
    let (tps, _) = labrid();
    let (code, _, err) = run_on("labrid.tps", &tps, &["run", "-m", "oral"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("(`--map`)"), "{err}");
}
