//! Integration tests of the `jawlink` binary and its readers: snapshots of every command on
//! the bundled fixtures (errors rendered without colour), the README's run command, the
//! JSON contract, exit codes, and fuzzing of the readers (proptest plus a kept corpus).

use std::path::{Path, PathBuf};
use std::process::Command;

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use jawlink_fixtures::snapshot::sig6;
use proptest::prelude::*;

mod extending;
mod grouping;
mod kinematic_models;
mod lab_data;
mod linkages;
mod mechanism_tables;
mod models;
mod paper_tables;
mod selected_keys;
mod set_input;
mod study_figures;
mod tired_files;
mod tps_records;
mod tree_files;
mod wide_tables;

/// The workspace root (fixture paths in outputs are relative to it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A command's exit code and output with every decimal number rounded to six significant
/// digits (and |x| < 1e-12 written 0), so that full-precision CSV and JSON are held as
/// snapshots stable across platforms and last-bit changes of the arithmetic.
fn rounded_output(cmd: &mut Command) -> String {
    let out = cmd.output().expect("jawlink runs");
    let number = regex::Regex::new(r"-?\d+\.\d+(?:[eE][-+]?\d+)?").expect("valid regex");
    let round = |text: &[u8]| {
        let text = String::from_utf8_lossy(text);
        number
            .replace_all(&text, |c: &regex::Captures<'_>| {
                let x: f64 = c[0].parse().expect("a number");
                format!("{}", sig6(x))
            })
            .into_owned()
    };
    format!(
        "exit_code: {:?}\n----- stdout -----\n{}----- stderr -----\n{}",
        out.status.code(),
        round(&out.stdout),
        round(&out.stderr)
    )
}

/// `jawlink` run from the workspace root, without colour, with a fixed terminal width.
fn jawlink() -> Command {
    let mut c = Command::new(get_cargo_bin("jawlink"));
    c.current_dir(root())
        .env("NO_COLOR", "1")
        .env("COLUMNS", "100")
        .env_remove("CLICOLOR_FORCE");
    c
}

/// Exit code, stdout and stderr of a command (shared by the test modules).
fn output(cmd: &mut Command) -> (Option<i32>, String, String) {
    let out = cmd.output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A CSV (a summary table) as one map per row, column name to cell (shared by the test
/// modules).
fn csv_rows(csv: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    reader
        .records()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(str::to_owned))
                .collect()
        })
        .collect()
}

/// Files of a fixtures directory with this extension, sorted, relative to the root.
fn fixtures(dir: &str, ext: &str) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.ends_with(ext).then(|| format!("{dir}/{name}"))
        })
        .collect();
    out.sort();
    out
}

#[test]
fn readme_run_command_succeeds_on_all_bundled_sets() {
    let out = jawlink()
        .arg("run")
        .args(fixtures("fixtures/specimens", ".toml"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

/// `jawlink mechanisms` is every registered mechanism's listing, in registry order; each
/// listing is its own snapshot (`cli__mechanism@<id>.snap`) and the ids one sorted snapshot,
/// so a new mechanism adds its own snapshot file and one line.
#[test]
fn mechanisms_lists_the_registry() {
    use jawlink::commands::mechanisms::describe;
    use jawlink::registry::MECHANISMS;
    let (code, stdout, stderr) = output(jawlink().arg("mechanisms"));
    assert_eq!(code, Some(0), "{stderr}");
    let each: Vec<String> = MECHANISMS.iter().map(|m| describe(*m)).collect();
    assert_eq!(stdout, each.join("\n"));
    for m in MECHANISMS {
        insta::with_settings!({ snapshot_suffix => m.id() }, {
            insta::assert_snapshot!("mechanism", describe(*m));
        });
    }
    let mut ids: Vec<&str> = MECHANISMS.iter().map(|m| m.id()).collect();
    ids.sort_unstable();
    insta::assert_snapshot!("registered_ids", ids.join("\n"));
}

#[test]
fn run_table_on_grubich_westneat() {
    assert_cmd_snapshot!(jawlink().args(["run", "fixtures/specimens/grubich-westneat-2006.toml"]));
}

#[test]
fn run_csv_input_as_csv() {
    insta::assert_snapshot!(rounded_output(jawlink().args([
        "run",
        "fixtures/csv/grubich-westneat-2006.csv",
        "--mechanism",
        "pharyngeal",
        "--species",
        "Sciaenops ocellatus",
        "--format",
        "csv"
    ])));
}

#[test]
fn run_four_bar_as_json() {
    insta::assert_snapshot!(rounded_output(jawlink().args([
        "run",
        "fixtures/specimens/four-bar-crank-rocker.toml",
        "--param",
        "steps=3",
        "--format",
        "json"
    ])));
}

#[test]
fn check_prints_initial_segments() {
    assert_cmd_snapshot!(
        jawlink().args(["check", "fixtures/specimens/grubich-westneat-2006.toml"])
    );
}

/// The survey of every bundled set as CSV (one row per species, mechanism and key, sorted;
/// no column widths): a new bundled set adds its own rows and changes no other line. The
/// table holds the same rows and the decoupling summary.
#[test]
fn survey_of_all_bundled_sets() {
    let sets = fixtures("fixtures/specimens", ".toml");
    insta::assert_snapshot!(rounded_output(
        jawlink()
            .arg("survey")
            .args(&sets)
            .args(["--format", "csv"])
    ));
    let (code, table, stderr) = output(jawlink().arg("survey").args(&sets));
    assert_eq!(code, Some(0), "{stderr}");
    let (_, csv, _) = output(
        jawlink()
            .arg("survey")
            .args(&sets)
            .args(["--format", "csv"]),
    );
    let rows = table.lines().skip(1).take_while(|l| !l.is_empty()).count();
    assert_eq!(rows, csv.lines().count() - 1, "{table}");
    assert!(table.contains("functional decoupling"), "{table}");
}

#[test]
fn survey_of_chosen_keys() {
    let out = jawlink()
        .arg("survey")
        .args(fixtures("fixtures/specimens", ".toml"))
        .args(["--key", "closing_ma", "--format", "csv"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let csv = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    assert!(
        rows.iter().all(|r| r.contains(",jaw-lever,closing_ma,3,")),
        "{csv}"
    );
    let typo = jawlink()
        .arg("survey")
        .args(fixtures("fixtures/specimens", ".toml"))
        .args(["--key", "closing_mA"])
        .output()
        .unwrap();
    assert_eq!(typo.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&typo.stderr).contains("did you mean `closing_ma`?"));
}

/// `run --keys` reports only the keys asked for, with the values of the full run; an
/// unknown key is a usage error naming the closest one.
#[test]
fn run_keys_limits_every_output_to_those_keys() {
    let input = "fixtures/csv/oral-cheilinus-chlorourus-lengths.csv";
    let run = |extra: &[&str]| {
        let out = jawlink()
            .args(["run", input, "-m", "oral", "-f", "csv"])
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let full = run(&[]);
    let only = run(&["--keys", "kt,grashof_type"]);
    let header = only.lines().next().unwrap();
    assert!(
        header.ends_with(",mechanism,kt,grashof_type,units,status,error"),
        "{header}"
    );
    let col = |text: &str, key: &str| -> Vec<String> {
        let mut lines = text.lines();
        let h: Vec<&str> = lines.next().unwrap().split(',').collect();
        let i = h.iter().position(|c| *c == key).unwrap();
        lines
            .map(|l| l.split(',').nth(i).unwrap().to_owned())
            .collect()
    };
    assert_eq!(col(&only, "kt"), col(&full, "kt"));
    assert_eq!(col(&only, "grashof_type"), col(&full, "grashof_type"));
    assert!(only.len() * 3 < full.len());
    // JSON and uncertainty.csv carry only the key too.
    let dir = tempfile::tempdir().unwrap();
    let out = jawlink()
        .args([
            "run",
            input,
            "-m",
            "oral",
            "--keys",
            "kt",
            "--digitization-error",
            "0.01",
        ])
        .args(["--replicates", "20", "--no-steps", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap())
            .unwrap();
    for s in json["specimens"].as_array().unwrap() {
        let keys: Vec<&String> = s["summary"].as_object().unwrap().keys().collect();
        assert_eq!(keys, ["kt"]);
    }
    let u = std::fs::read_to_string(dir.path().join("uncertainty.csv")).unwrap();
    assert!(
        u.lines().skip(1).all(|l| l.split(',').nth(4) == Some("kt")),
        "{u}"
    );
    let out = jawlink()
        .args(["run", input, "-m", "oral", "--keys", "ktt"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`--keys ktt`"));
}

#[test]
fn import_tps() {
    assert_cmd_snapshot!(jawlink().args([
        "import",
        "fixtures/tps/grubich-westneat-2006.tps",
        "--mechanism",
        "pharyngeal",
        "--species",
        "Sciaenops ocellatus",
        "--units",
        "cm"
    ]));
}

#[test]
fn bad_inputs_report_file_line_and_key() {
    for file in fixtures("fixtures/bad", "") {
        let mut cmd = jawlink();
        cmd.args(["run", &file]);
        if !file.ends_with(".toml") {
            cmd.args(["--mechanism", "four-bar"]);
        }
        let name = Path::new(&file)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        insta::with_settings!({snapshot_suffix => name}, {
            assert_cmd_snapshot!("bad", cmd);
        });
    }
}

/// `jawlink run … --out DIR 2>&1 | head`: a closed pipe on stdout and stderr stops the
/// printing, never the run (no panic, exit 0) nor the files of `--out`.
#[test]
fn a_closed_pipe_stops_the_printing_never_the_writing() {
    use std::process::Stdio;
    for command in ["run", "survey", "check"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut child = jawlink()
            .arg(command)
            .args(fixtures("fixtures/specimens", ".toml"))
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader goes away before reading anything, as `head` does after its lines.
        drop(child.stdout.take());
        drop(child.stderr.take());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(0), "{command}");
        let written: &[&str] = match command {
            "run" => &[
                "summary.csv",
                "summary-long.csv",
                "steps.csv",
                "results.json",
            ],
            "survey" => &["survey.csv", "survey.svg"],
            _ => &["check-oral-sciaenops-ocellatus-1.svg"],
        };
        for f in written {
            let text = std::fs::read_to_string(out.join(f)).unwrap();
            assert!(text.len() > 100, "{command}: {f}");
        }
        if command == "run" {
            assert!(out.join("figures").is_dir(), "run: no figures");
        }
    }
}

#[test]
fn usage_and_unreadable_files_exit_2() {
    let code = |args: &[&str]| jawlink().args(args).output().unwrap().status.code();
    assert_eq!(code(&["run"]), Some(2));
    assert_eq!(code(&["run", "--format", "xml", "a.toml"]), Some(2));
    assert_eq!(code(&["run", "no-such-file.toml"]), Some(2));
    assert_eq!(
        code(&["run", "fixtures/csv/grubich-westneat-2006.csv"]),
        Some(2)
    );
    assert_eq!(code(&["run", "README.md"]), Some(2));
    assert_eq!(code(&["run", "--param", "nokey", "a.toml"]), Some(2));
}

#[test]
fn failed_specimens_exit_1_and_others_are_still_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = jawlink()
        .args([
            "run",
            "fixtures/bad/missing-landmark.toml",
            "--format",
            "json",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["specimens"].as_array().unwrap().len(), 1);
    assert_eq!(json["errors"][0]["specimen"], "2");
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("results.json")).unwrap()).unwrap();
    assert_eq!(file, json);
    // The failed specimen keeps its row, with its status and error.
    let summary = std::fs::read_to_string(dir.path().join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().collect();
    assert_eq!(rows.len(), 3);
    assert!(rows[0].ends_with(",units,status,error"), "{}", rows[0]);
    assert!(rows[1].contains(",ok,"), "{}", rows[1]);
    assert!(
        rows[2].contains(",2,") && rows[2].contains(",failed,") && rows[2].contains("missing"),
        "{}",
        rows[2]
    );
}

#[test]
fn run_out_writes_tables_json_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let status = jawlink()
        .args(["run", "fixtures/specimens/grubich-westneat-2006.toml"])
        .args(["fixtures/specimens/four-bar-crank-rocker.toml", "--out"])
        .arg(dir.path())
        .output()
        .unwrap()
        .status;
    assert!(status.success());
    let summary = std::fs::read_to_string(dir.path().join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 6 + 3);
    assert!(summary.starts_with("set,specimen,species,mechanism,"));
    let steps = std::fs::read_to_string(dir.path().join("steps.csv")).unwrap();
    assert!(steps.starts_with("set,specimen,species,mechanism,step,"));
    assert!(steps.lines().count() > 6 * 20);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("results.json")).unwrap()).unwrap();
    let specimens = json["specimens"].as_array().unwrap();
    assert_eq!(specimens.len(), 9);
    for s in specimens {
        for key in [
            "set",
            "id",
            "species",
            "mechanism",
            "summary",
            "labels",
            "steps",
        ] {
            assert!(s.get(key).is_some(), "{key} missing in {s}");
        }
        assert!(
            s["summary"]
                .as_object()
                .unwrap()
                .values()
                .all(|v| v.is_f64())
        );
        assert!(
            s["labels"]
                .as_object()
                .unwrap()
                .values()
                .all(|v| v.is_string())
        );
    }
    assert_eq!(json["errors"], serde_json::json!([]));
    let figures: Vec<_> = std::fs::read_dir(dir.path().join("figures"))
        .unwrap()
        .collect();
    assert!(!figures.is_empty());
    for f in figures {
        let text = std::fs::read_to_string(f.unwrap().path()).unwrap();
        roxmltree::Document::parse(&text).unwrap();
    }
    let leftovers = std::fs::read_dir(dir.path())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".tmp")
        })
        .count();
    assert_eq!(leftovers, 0);
}

/// `--param joint_reactions=steps` on the Table 3 set: every row of steps.csv has the
/// pharyngeal joint reactions of its step, and the statics' bite force is the virtual-work
/// one of that row.
#[test]
fn pharyngeal_joint_reactions_fill_steps_csv() {
    let dir = tempfile::tempdir().unwrap();
    let status = jawlink()
        .args(["run", "fixtures/specimens/grubich-westneat-2006.toml"])
        .args(["--param", "joint_reactions=steps", "--out"])
        .arg(dir.path())
        .output()
        .unwrap()
        .status;
    assert!(status.success());
    let steps = std::fs::read_to_string(dir.path().join("steps.csv")).unwrap();
    let mut lines = steps.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |key: &str| {
        header
            .iter()
            .position(|h| *h == key)
            .unwrap_or_else(|| panic!("no column {key}"))
    };
    let reactions: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("joint_"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(reactions.len(), 9, "{header:?}");
    let work = ["lp", "le", "od"].map(|m| column(&format!("bite_force_static_{m}")));
    let bite = column("joint_reaction_bite_force");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6 * 21);
    for row in &rows {
        let value = |i: usize| -> f64 {
            row[i]
                .parse()
                .unwrap_or_else(|_| panic!("{}: `{}` in {row:?}", header[i], row[i]))
        };
        assert!(reactions.iter().all(|&i| value(i).is_finite()));
        let w: f64 = work.iter().map(|&i| value(i)).sum();
        assert!((value(bite) - w).abs() < 1e-6 * w.abs().max(1.0), "{row:?}");
    }
}

#[test]
fn check_and_survey_write_svgs() {
    let dir = tempfile::tempdir().unwrap();
    let ok = jawlink()
        .args([
            "check",
            "fixtures/specimens/grubich-westneat-2006.toml",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap()
        .status
        .success();
    assert!(ok);
    let svgs = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(svgs, 6);
    let sdir = dir.path().join("survey");
    let ok = jawlink()
        .arg("survey")
        .args(fixtures("fixtures/specimens", ".toml"))
        .arg("--out")
        .arg(&sdir)
        .output()
        .unwrap()
        .status
        .success();
    assert!(ok);
    let svg = std::fs::read_to_string(sdir.join("survey.svg")).unwrap();
    // The y axis is labelled with the quantity's table label and unit.
    assert!(svg_texts(&svg).iter().any(|t| t == "KT"), "no KT label");
    let csv = std::fs::read_to_string(sdir.join("survey.csv")).unwrap();
    assert!(csv.starts_with("species,mechanism,key,n,mean,sd,alias\n"));
    let dec = std::fs::read_to_string(sdir.join("decoupling.csv")).unwrap();
    assert!(dec.contains("Sciaenops ocellatus"));
}

/// The texts of an SVG document (which must parse).
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect()
}

#[test]
fn survey_figure_axis_names_the_key_and_its_unit() {
    let dir = tempfile::tempdir().unwrap();
    let ok = jawlink()
        .args([
            "survey",
            "fixtures/specimens/grubich-westneat-2006.toml",
            "--key",
            "eb4_rotation_deg",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap()
        .status
        .success();
    assert!(ok);
    let svg = std::fs::read_to_string(dir.path().join("survey.svg")).unwrap();
    let texts = svg_texts(&svg);
    assert!(texts.iter().any(|t| t == "EB4 rotation (°)"), "{texts:?}");
    assert!(
        texts
            .iter()
            .any(|t| t == "EB4 rotation by species and mechanism"),
        "{texts:?}"
    );
}

/// The figure tests: every SVG that `run --out` and `survey --out` write for the bundled
/// sets, parsed and checked against the rules of docs/cli.md ("Figures").
mod figures {
    use super::*;
    use roxmltree::{Document, Node};

    type Rect = (f64, f64, f64, f64);

    fn num(n: &Node, name: &str) -> f64 {
        n.attribute(name)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name} on {n:?}"))
    }

    /// Text of an element with its runs joined.
    fn text_of(n: &Node) -> String {
        n.descendants()
            .filter(|d| d.is_text())
            .filter_map(|d| d.text())
            .collect::<String>()
            .trim()
            .to_owned()
    }

    /// Every figure of `run --out` on all bundled sets (plus `extra` arguments).
    fn run_figures(extra: &[&str]) -> Vec<(String, String)> {
        run_figures_of(&fixtures("fixtures/specimens", ".toml"), extra)
    }

    fn run_figures_of(inputs: &[String], extra: &[&str]) -> Vec<(String, String)> {
        let dir = tempfile::tempdir().unwrap();
        let status = jawlink()
            .arg("run")
            .args(inputs)
            .args(extra)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap()
            .status;
        assert!(status.success());
        let mut out: Vec<(String, String)> = std::fs::read_dir(dir.path().join("figures"))
            .unwrap()
            .map(|e| {
                let p = e.unwrap().path();
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read_to_string(&p).unwrap())
            })
            .collect();
        out.sort();
        out
    }

    /// A point label's box, sized as the layout sizes it.
    fn label_box(n: &Node) -> Rect {
        let font: f64 = n
            .ancestors()
            .find_map(|a| a.attribute("font-size"))
            .and_then(|v| v.parse().ok())
            .unwrap();
        let w = ::figures::text_width(&text_of(n), font);
        let (x, y) = (num(n, "x"), num(n, "y"));
        let left = match n.attribute("text-anchor") {
            Some("end") => x - w,
            Some("middle") => x - w / 2.0,
            _ => x,
        };
        (left, y - font, left + w, y + font * 0.25)
    }

    fn overlap(a: Rect, b: Rect) -> bool {
        a.0.max(b.0) < a.2.min(b.2) && a.1.max(b.1) < a.3.min(b.3)
    }

    /// Whether a segment crosses a box (sampled finely: the boxes are a few pixels).
    fn crosses(((x0, y0), (x1, y1)): ((f64, f64), (f64, f64)), b: Rect) -> bool {
        let steps = 400;
        (0..=steps).any(|i| {
            let t = i as f64 / steps as f64;
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            x > b.0 + 0.5 && x < b.2 - 0.5 && y > b.1 + 0.5 && y < b.3 - 0.5
        })
    }

    #[test]
    fn linkage_drawings_give_every_series_its_own_style_and_labels_keep_clear() {
        let figures = run_figures(&[]);
        let drawings: Vec<&(String, String)> = figures
            .iter()
            .filter(|(n, _)| n.starts_with("linkage-"))
            .collect();
        assert!(drawings.len() >= 30, "{}", drawings.len());
        for (name, svg) in drawings {
            let doc = Document::parse(svg).unwrap();
            let swatches: Vec<Node> = doc
                .descendants()
                .filter(|n| n.attribute("class") == Some("legend-swatch"))
                .collect();
            let styles: Vec<(&str, &str)> = swatches
                .iter()
                .map(|n| {
                    (
                        n.attribute("stroke").unwrap(),
                        n.attribute("stroke-dasharray").unwrap_or("solid"),
                    )
                })
                .collect();
            for (i, a) in styles.iter().enumerate() {
                for b in &styles[i + 1..] {
                    assert!(a.0 != b.0 && a.1 != b.1, "{name}: {a:?} and {b:?} alike");
                }
            }
            let boxes: Vec<Rect> = doc
                .descendants()
                .filter(|n| n.has_tag_name("text") && n.attribute("data-name").is_some())
                .map(|n| label_box(&n))
                .collect();
            let lines: Vec<((f64, f64), (f64, f64))> = doc
                .descendants()
                .filter(|n| n.has_tag_name("line") && n.attribute("data-kind").is_some())
                .map(|n| {
                    (
                        (num(&n, "x1"), num(&n, "y1")),
                        (num(&n, "x2"), num(&n, "y2")),
                    )
                })
                .collect();
            for (i, a) in boxes.iter().enumerate() {
                for b in &boxes[i + 1..] {
                    assert!(!overlap(*a, *b), "{name}: labels {a:?} and {b:?} overlap");
                }
                for l in &lines {
                    assert!(!crosses(*l, *a), "{name}: label {a:?} on line {l:?}");
                }
            }
        }
    }

    #[test]
    fn profile_labels_come_from_meanings_and_titles_name_species_and_set() {
        let figures = run_figures(&[]);
        let profiles: Vec<&(String, String)> = figures
            .iter()
            .filter(|(n, _)| n.starts_with("profiles-"))
            .collect();
        assert!(profiles.len() > 60);
        for (name, svg) in profiles {
            let doc = Document::parse(svg).unwrap();
            let class_text = |class: &str| -> Vec<String> {
                doc.descendants()
                    .filter(|n| n.attribute("class").is_some_and(|c| c.starts_with(class)))
                    .map(|n| text_of(&n))
                    .collect()
            };
            for t in class_text("axis-label").iter().chain(&class_text("title")) {
                assert!(!t.contains('_'), "{name}: raw key in {t:?}");
            }
            // Decimals follow the tick step: an axis whose every tick ends in ".0" has a
            // spurious one.
            for axis in ["tick x", "tick y"] {
                let ticks = class_text(axis);
                assert!(
                    ticks.len() < 2 || !ticks.iter().all(|t| t.ends_with(".0")),
                    "{name}: {axis} {ticks:?}"
                );
            }
            let subtitle = class_text("subtitle").join(" ");
            assert!(subtitle.contains("set "), "{name}: {subtitle}");
            if name.contains("grubich") {
                assert!(
                    subtitle.contains("Sciaenops ocellatus"),
                    "{name}: {subtitle}"
                );
            }
        }
        let find = |n: &str| {
            &figures
                .iter()
                .find(|(f, _)| f == n)
                .unwrap_or_else(|| panic!("{n}"))
                .1
        };
        let texts = svg_texts(find("profiles-grubich-westneat-2006-bite_force_total.svg"));
        for want in [
            "BFTotal (N)",
            "LP shortening (%)",
            "Lever plus linkage bite force (BFTotal)",
        ] {
            assert!(
                texts.iter().any(|t| t == want),
                "{want} missing in {texts:?}"
            );
        }
    }

    fn bookkeeping_marks(svg: &str) -> usize {
        Document::parse(svg)
            .unwrap()
            .descendants()
            .filter(|n| n.attribute("class") == Some("bookkeeping"))
            .count()
    }

    #[test]
    fn the_pharyngomodel_bookkeeping_kink_is_marked_only_where_it_is() {
        let figures = run_figures(&[]);
        let get = |key: &str| {
            let name = format!("profiles-grubich-westneat-2006-{key}.svg");
            figures.iter().find(|(n, _)| *n == name).unwrap().1.clone()
        };
        for key in [
            "bite_force_total",
            "bite_force_lever_lp",
            "le_ema",
            "torque_op",
        ] {
            assert_eq!(bookkeeping_marks(&get(key)), 1, "{key}");
            assert!(
                svg_texts(&get(key)).iter().any(|t| t.contains("rule R1")),
                "{key}"
            );
        }
        for key in [
            "gape",
            "kt",
            "bite_force_static_total",
            "bite_force_lever_od",
            "od_ema",
        ] {
            assert_eq!(bookkeeping_marks(&get(key)), 0, "{key}");
        }
        // No other mechanism, and not the geometric mode.
        assert!(
            figures
                .iter()
                .all(|(n, s)| n.contains("grubich") || bookkeeping_marks(s) == 0)
        );
        let fish = ["fixtures/specimens/grubich-westneat-2006.toml".to_owned()];
        let geometric = run_figures_of(&fish, &["--param", "insertion_angles=geometric"]);
        assert!(geometric.len() > 60);
        assert!(geometric.iter().all(|(_, s)| bookkeeping_marks(s) == 0));
    }

    /// Issue 11 item 3: two specimens of one set driven 30° in 10 steps and 12° in 12 steps.
    /// Paired by step index (the old figures) step 10 averaged 30° with 10° and said n = 2;
    /// on the driver's value n is 2 up to 12° and 1 beyond, where no band is drawn.
    #[test]
    fn profiles_average_like_with_like() {
        let dir = tempfile::tempdir().unwrap();
        let set = dir.path().join("mixed.toml");
        std::fs::write(
            &set,
            r#"mechanism = "four-bar"
species = "Aus bus"
units = "cm"

[[specimens]]
id = "long"
[specimens.parameters]
input_rotation_deg = 30
steps = 10
[specimens.landmarks]
input_pivot = [0.000, 0.000]
input_coupler = [0.000, 1.000]
coupler_output = [3.200, 2.400]
output_pivot = [4.000, 0.000]

[[specimens]]
id = "short"
[specimens.parameters]
input_rotation_deg = 12
steps = 12
[specimens.landmarks]
input_pivot = [0.000, 0.000]
input_coupler = [0.000, 1.000]
coupler_output = [3.200, 2.400]
output_pivot = [4.000, 0.000]
"#,
        )
        .unwrap();
        let out = dir.path().join("out");
        let ok = jawlink()
            .arg("run")
            .arg(&set)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
            .status
            .success();
        assert!(ok);
        let svg =
            std::fs::read_to_string(out.join("figures/profiles-mixed-output_rotation_deg.svg"))
                .unwrap();
        let doc = Document::parse(&svg).unwrap();
        let points: Vec<(f64, f64)> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("mean-point"))
            .map(|n| (num(&n, "data-x"), num(&n, "data-n")))
            .collect();
        // 0..12 every degree (13 values; 3, 6, 9, 12 shared) and 15, 18, ..., 30.
        assert_eq!(points.len(), 13 + 6, "{points:?}");
        for (x, n) in &points {
            assert_eq!(*n, if *x <= 12.0 + 1e-9 { 2.0 } else { 1.0 }, "n at {x}");
        }
        let n_labels: Vec<String> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("n-label"))
            .map(|n| text_of(&n))
            .collect();
        assert_eq!(n_labels, ["n = 2", "n = 1"]);
        let legend: Vec<String> = svg_texts(&svg);
        assert!(
            legend.iter().any(|t| t.starts_with("mean (n = 1–2")),
            "{legend:?}"
        );
        // The same linkage: the mean is each specimen's own value, so the two specimens'
        // common driver values give one mean with (almost) no spread.
        let bands = doc
            .descendants()
            .filter(|n| n.attribute("data-band").is_some())
            .count();
        assert_eq!(bands, 1);
    }

    /// Issue 23 item 1: 700 fish from three lakes, 600 of the first lake first. The old
    /// figures kept the first 50 specimens: a mean over one lake and drawings of one lake.
    /// Now the profile's mean at every driver value is the mean of all 700 (as steps.csv
    /// gives it), and the 50 linkage drawings come from every lake, spread through each.
    #[test]
    fn profiles_summarize_every_specimen_and_drawings_span_every_lake() {
        let dir = tempfile::tempdir().unwrap();
        let mut table = String::from(
            "specimen,species,lake,fixed_length,lower_jaw_length,maxilla_length,nasal_length,input_angle_deg\n",
        );
        for i in 0..700 {
            let (lake, base) = match i {
                0..600 => ("Apo", [1.2355, 1.2238, 0.6000, 1.1819, 49.635]),
                600..680 => ("Bato", [1.1120, 1.0950, 0.7491, 1.0279, 44.525]),
                _ => ("Cua", [1.3537, 1.3790, 0.6371, 1.3112, 50.411]),
            };
            let j = f64::from((i * 37) % 11 - 5) / 500.0;
            let cells: Vec<String> = base
                .iter()
                .enumerate()
                .map(|(k, b)| {
                    let v = if k < 4 { b * (1.0 + j) } else { b + 50.0 * j };
                    format!("{v:.4}")
                })
                .collect();
            table.push_str(&format!(
                "f{i},Cheilinus chlorourus,{lake},{}\n",
                cells.join(",")
            ));
        }
        let input = dir.path().join("lakes.csv");
        std::fs::write(&input, table).unwrap();
        let out = dir.path().join("out");
        let ok = jawlink()
            .arg("run")
            .arg(&input)
            .args(["-m", "oral", "--units", "cm", "--out"])
            .arg(&out)
            .output()
            .unwrap()
            .status
            .success();
        assert!(ok);
        // Every specimen's value at step 0 (input rotation 0) from steps.csv.
        let steps = std::fs::read_to_string(out.join("steps.csv")).unwrap();
        let mut lines = steps.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (step, kt) = (col("step"), col("maxillary_kt_instantaneous"));
        let first: Vec<f64> = lines
            .map(|l| l.split(',').collect::<Vec<&str>>())
            .filter(|c| c[step] == "0")
            .map(|c| c[kt].parse().unwrap())
            .collect();
        assert_eq!(first.len(), 700);
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (all, first_50) = (mean(&first), mean(&first[..50]));
        assert!((all - first_50).abs() > 0.01, "{all} {first_50}");

        let svg = std::fs::read_to_string(
            out.join("figures/profiles-lakes-maxillary_kt_instantaneous.svg"),
        )
        .unwrap();
        let doc = Document::parse(&svg).unwrap();
        let at_zero = doc
            .descendants()
            .find(|n| n.attribute("class") == Some("mean-point") && num(n, "data-x") == 0.0)
            .unwrap();
        assert_eq!(num(&at_zero, "data-n"), 700.0);
        let drawn = num(&at_zero, "data-mean");
        assert!((drawn - all).abs() <= 1e-5 * all.abs(), "{drawn} {all}");
        let texts = svg_texts(&svg);
        assert!(texts.iter().any(|t| t == "mean (n = 700)"), "{texts:?}");
        assert!(
            texts.iter().any(|t| t.ends_with("700 specimens")),
            "{texts:?}"
        );

        let drawings: Vec<usize> = std::fs::read_dir(out.join("figures"))
            .unwrap()
            .filter_map(|e| {
                let name = e.unwrap().file_name().into_string().unwrap();
                name.strip_prefix("linkage-lakes-f")?
                    .strip_suffix(".svg")?
                    .parse()
                    .ok()
            })
            .collect();
        assert_eq!(drawings.len(), 50);
        let lake = |i: usize| match i {
            0..600 => 0,
            600..680 => 1,
            _ => 2,
        };
        let mut per_lake = [0; 3];
        for i in &drawings {
            per_lake[lake(*i)] += 1;
        }
        assert!(per_lake.iter().all(|&n| n >= 16), "{per_lake:?}");
        // Spread through the first lake, not its first rows.
        assert!(drawings.iter().any(|&i| i > 500), "{drawings:?}");
    }

    /// Issue 23 item 5: one casing rule for every figure file name (lower case, other
    /// characters `-`): profiles were lower-cased while linkage drawings kept the input's
    /// case. Ids that differ only in case still get files of their own.
    #[test]
    fn every_figure_file_name_is_lower_case_and_ids_differing_in_case_stay_apart() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("Lakes Mixed.csv");
        std::fs::write(
            &input,
            "specimen,species,fixed_length,lower_jaw_length,maxilla_length,nasal_length,input_angle_deg\n\
             L1,Cheilinus chlorourus,1.2355,1.2238,0.6000,1.1819,49.635\n\
             l1,Cheilinus chlorourus,1.3537,1.3790,0.6371,1.3112,50.411\n\
             F.2,Cheilinus chlorourus,1.1120,1.0950,0.5491,1.0279,48.525\n",
        )
        .unwrap();
        let mut names = Vec::new();
        for command in ["run", "check"] {
            let out = dir.path().join(command);
            let ok = jawlink()
                .arg(command)
                .arg(&input)
                .args(["-m", "oral", "--units", "cm", "--out"])
                .arg(&out)
                .output()
                .unwrap()
                .status
                .success();
            assert!(ok, "{command}");
            for d in [out.clone(), out.join("figures")] {
                let Ok(entries) = std::fs::read_dir(&d) else {
                    continue;
                };
                for e in entries {
                    let name = e.unwrap().file_name().into_string().unwrap();
                    if name.ends_with(".svg") {
                        names.push(name);
                    }
                }
            }
        }
        names.sort();
        for want in [
            "linkage-lakes_mixed-l1.svg",
            "linkage-lakes_mixed-l1-2.svg",
            "linkage-lakes_mixed-f-2.svg",
            "check-lakes_mixed-l1.svg",
            "check-lakes_mixed-l1-2.svg",
            "profiles-lakes_mixed-maxillary_kt_instantaneous.svg",
        ] {
            assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
        }
        for n in &names {
            assert_eq!(*n, n.to_lowercase(), "{names:?}");
            assert!(
                n.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || "-_.".contains(c)),
                "{n}"
            );
        }
    }

    /// Every `<text>` box of a figure, sized as the layout sizes text (the element's or its
    /// nearest ancestor's font size, `text_width`, the anchor; rotated -90° on its end).
    fn text_boxes(doc: &Document) -> Vec<(String, Rect)> {
        doc.descendants()
            .filter(|n| n.has_tag_name("text") && n.attribute("x").is_some())
            .map(|n| {
                let font: f64 = n
                    .ancestors()
                    .find_map(|a| a.attribute("font-size"))
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(16.0);
                let text = text_of(&n);
                let w = ::figures::text_width(&text, font);
                let (x, y) = (num(&n, "x"), num(&n, "y"));
                let anchor = n.attribute("text-anchor").unwrap_or("start");
                let b = if n
                    .attribute("transform")
                    .is_some_and(|t| t.contains("rotate(-90"))
                {
                    let (lo, hi) = match anchor {
                        "end" => (y, y + w),
                        "middle" => (y - w / 2.0, y + w / 2.0),
                        _ => (y - w, y),
                    };
                    (x - font, lo, x + font * 0.25, hi)
                } else {
                    let left = match anchor {
                        "end" => x - w,
                        "middle" => x - w / 2.0,
                        _ => x,
                    };
                    (left, y - font, left + w, y + font * 0.25)
                };
                (text, b)
            })
            .collect()
    }

    /// Every figure the commands write on the bundled data with `extra` arguments.
    fn every_figure(extra: &[&str]) -> Vec<(String, String)> {
        let dir = tempfile::tempdir().unwrap();
        let decoupling = fixtures("fixtures/decoupling", ".toml");
        let specimens = fixtures("fixtures/specimens", ".toml");
        let runs: Vec<Vec<&str>> = vec![
            [vec!["run"], specimens.iter().map(String::as_str).collect()].concat(),
            [
                vec!["survey"],
                specimens.iter().map(String::as_str).collect(),
            ]
            .concat(),
            [
                vec!["decouple"],
                decoupling.iter().map(String::as_str).collect(),
                vec![
                    "--tree",
                    "fixtures/decoupling/tree.nwk",
                    "--covariates",
                    "fixtures/decoupling/covariates.csv",
                ],
            ]
            .concat(),
        ];
        let mut out = Vec::new();
        for (i, args) in runs.iter().enumerate() {
            let to = dir.path().join(i.to_string());
            let ok = jawlink()
                .args(args)
                .args(extra)
                .arg("--out")
                .arg(&to)
                .output()
                .unwrap()
                .status
                .success();
            assert!(ok, "{args:?}");
            for d in [to.clone(), to.join("figures")] {
                let Ok(entries) = std::fs::read_dir(&d) else {
                    continue;
                };
                for e in entries {
                    let p = e.unwrap().path();
                    if p.extension().is_some_and(|x| x == "svg") {
                        let name = p.file_name().unwrap().to_string_lossy().into_owned();
                        out.push((name, std::fs::read_to_string(&p).unwrap()));
                    }
                }
            }
        }
        out
    }

    /// Issue 23 item 5: no text leaves the canvas (nothing is clipped) in any figure of
    /// run, survey and decouple, and every linkage axis has three labelled ticks, at the
    /// default size, 175 mm and 85 mm (at 85 mm the drawings used to get two).
    #[test]
    fn no_figure_text_leaves_the_canvas_and_linkage_axes_have_three_ticks() {
        for extra in [
            &[][..],
            &["--figure-width", "175mm"][..],
            &["--figure-width", "85mm", "--font-size", "7"][..],
        ] {
            let figures = every_figure(extra);
            assert!(figures.len() > 100, "{}", figures.len());
            let kinds = [
                "linkage-",
                "profiles-",
                "survey",
                "species-means",
                "difference-vs-",
            ];
            for kind in kinds {
                assert!(figures.iter().any(|(n, _)| n.starts_with(kind)), "{kind}");
            }
            let mut clipped = Vec::new();
            for (name, svg) in &figures {
                let doc = Document::parse(svg).unwrap();
                let v: Vec<f64> = doc
                    .root_element()
                    .attribute("viewBox")
                    .unwrap()
                    .split_whitespace()
                    .map(|s| s.parse().unwrap())
                    .collect();
                if name.starts_with("linkage-") {
                    for axis in ["tick x", "tick y"] {
                        let n = doc
                            .descendants()
                            .filter(|n| n.attribute("class") == Some(axis))
                            .count();
                        if n < 3 {
                            clipped.push(format!("{extra:?} {name}: {n} labelled {axis}"));
                        }
                    }
                }
                for (text, b) in text_boxes(&doc) {
                    let inside = b.0 >= v[0] - 0.5
                        && b.1 >= v[1] - 0.5
                        && b.2 <= v[0] + v[2] + 0.5
                        && b.3 <= v[1] + v[3] + 0.5;
                    if !inside {
                        clipped.push(format!("{extra:?} {name}: {text:?} {b:?} in {v:?}"));
                    }
                }
            }
            assert!(clipped.is_empty(), "{}", clipped.join("\n"));
        }
    }

    #[test]
    fn survey_labels_groups_by_what_they_are_with_n() {
        let dir = tempfile::tempdir().unwrap();
        let ok = jawlink()
            .arg("survey")
            .args(fixtures("fixtures/specimens", ".toml"))
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap()
            .status
            .success();
        assert!(ok);
        let svg = std::fs::read_to_string(dir.path().join("survey.svg")).unwrap();
        let doc = Document::parse(&svg).unwrap();
        let groups: Vec<(String, Option<&str>)> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("group-label"))
            .map(|n| (text_of(&n), n.attribute("font-style")))
            .collect();
        let species: Vec<&str> = groups
            .iter()
            .filter(|(_, s)| *s == Some("italic"))
            .map(|(t, _)| t.as_str())
            .collect();
        let mut sorted = species.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, ["Cheilinus chlorourus", "Sciaenops ocellatus"]);
        // The test linkage is named by its text (and sets where there is room), after the
        // species, upright.
        let last = groups.last().unwrap();
        assert!(last.0.starts_with("none (test linkage)"), "{last:?}");
        assert_eq!(last.1, None);
        // The group column carries its own name.
        assert!(svg_texts(&svg).iter().any(|t| t == "species"));
        let n: Vec<String> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("n-label"))
            .map(|n| text_of(&n))
            .collect();
        assert!(n.len() >= 10 && n.contains(&"6".to_owned()), "{n:?}");
    }

    /// Issue 23 item 2 through the command: `survey --out` with 16 and 36 species (the
    /// bundled oral and opercular red drum sets copied under new names) at 85 and 175 mm:
    /// the figure is as wide as asked, no text overlaps another or leaves the canvas, and
    /// with `--digitization-error` the measurement SD is drawn (and without it, not).
    #[test]
    fn survey_figures_read_with_many_groups_and_show_measurement_error() {
        let dir = tempfile::tempdir().unwrap();
        for groups in [16, 36] {
            let mut inputs = Vec::new();
            for g in 0..groups {
                for set in ["oral-sciaenops-ocellatus", "opercular-sciaenops-ocellatus"] {
                    let text = std::fs::read_to_string(
                        root().join(format!("fixtures/specimens/{set}.toml")),
                    )
                    .unwrap();
                    let text: String = text
                        .lines()
                        .map(|l| {
                            if l.starts_with("species = ") {
                                format!("species = \"Genus{g:02} species{g:02}\"")
                            } else {
                                l.to_owned()
                            }
                        })
                        .collect::<Vec<_>>()
                        .join("\n");
                    let path = dir.path().join(format!("{set}-{groups}-{g}.toml"));
                    std::fs::write(&path, text).unwrap();
                    inputs.push(path);
                }
            }
            for width in ["85mm", "175mm"] {
                for error in [false, true] {
                    let out = dir.path().join(format!("out-{groups}-{width}-{error}"));
                    let mut cmd = jawlink();
                    cmd.arg("survey")
                        .args(&inputs)
                        .args(["--figure-width", width]);
                    if width == "85mm" {
                        cmd.args(["--font-size", "7"]);
                    }
                    if error {
                        cmd.args(["--digitization-error", "0.02", "--replicates", "30"]);
                    }
                    let ok = cmd
                        .arg("--out")
                        .arg(&out)
                        .output()
                        .unwrap()
                        .status
                        .success();
                    assert!(ok);
                    let svg = std::fs::read_to_string(out.join("survey.svg")).unwrap();
                    let doc = Document::parse(&svg).unwrap();
                    let what = format!("{groups} groups, {width}, error {error}");
                    assert_eq!(doc.root_element().attribute("width"), Some(width), "{what}");
                    let v: Vec<f64> = doc
                        .root_element()
                        .attribute("viewBox")
                        .unwrap()
                        .split_whitespace()
                        .map(|s| s.parse().unwrap())
                        .collect();
                    let boxes = text_boxes(&doc);
                    for (i, (ta, a)) in boxes.iter().enumerate() {
                        assert!(
                            a.0 >= -0.5 && a.1 >= -0.5 && a.2 <= v[2] + 0.5 && a.3 <= v[3] + 0.5,
                            "{what}: {ta:?} off the canvas"
                        );
                        for (tb, b) in &boxes[i + 1..] {
                            assert!(!overlap(*a, *b), "{what}: {ta:?} on {tb:?}");
                        }
                    }
                    let labels = doc
                        .descendants()
                        .filter(|n| n.attribute("class") == Some("group-label"))
                        .count();
                    assert_eq!(labels, groups, "{what}");
                    let bands = doc
                        .descendants()
                        .filter(|n| n.attribute("class") == Some("measurement-sd"))
                        .count();
                    // One band per species and mechanism when measured, none otherwise.
                    assert_eq!(bands, if error { 2 * groups } else { 0 }, "{what}");
                }
            }
        }
    }

    /// The figures of `decouple --out` on the bundled decoupling fixture (and its JSON).
    fn decouple_figures(extra: &[&str]) -> (Vec<(String, String)>, serde_json::Value) {
        let dir = tempfile::tempdir().unwrap();
        let out = jawlink()
            .arg("decouple")
            .args(fixtures("fixtures/decoupling", ".toml"))
            .args(["--tree", "fixtures/decoupling/tree.nwk"])
            .args(["--covariates", "fixtures/decoupling/covariates.csv"])
            .args(extra)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json = std::fs::read(dir.path().join("decouple.json")).unwrap();
        let mut svgs: Vec<(String, String)> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "svg"))
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read_to_string(&p).unwrap())
            })
            .collect();
        svgs.sort();
        (svgs, serde_json::from_slice(&json).unwrap())
    }

    fn segment(n: &Node) -> ((f64, f64), (f64, f64)) {
        ((num(n, "x1"), num(n, "y1")), (num(n, "x2"), num(n, "y2")))
    }

    /// Species names (or their numbers) overlap no other name, no marker and no drawn bar or
    /// line; a leader crosses no other name; names of taxa are in italics.
    fn species_labels_keep_clear(name: &str, doc: &Document) {
        let labels: Vec<Node> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("species-label"))
            .collect();
        let species: Vec<Node> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("species"))
            .collect();
        assert_eq!(labels.len(), species.len(), "{name}: one label per species");
        let boxes: Vec<Rect> = labels.iter().map(label_box).collect();
        let markers: Vec<Rect> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("species-mean"))
            .map(|n| {
                let (x, y, r) = (num(&n, "cx"), num(&n, "cy"), num(&n, "r"));
                (x - r, y - r, x + r, y + r)
            })
            .collect();
        // Every species of a small set is named; where no spot is clear (the t intervals of
        // three fish are long), a name may lie across an interval bar on its white halo, but
        // never across a fitted line, the line of equality or no difference, or a leader.
        let lines: Vec<((f64, f64), (f64, f64))> = doc
            .descendants()
            .filter(|n| {
                n.has_tag_name("line")
                    && matches!(
                        n.attribute("class"),
                        Some("fit" | "equality" | "zero" | "leader")
                    )
            })
            .map(|n| segment(&n))
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert!(!overlap(*a, *b), "{name}: labels {a:?} and {b:?} overlap");
            }
            for m in &markers {
                assert!(!overlap(*a, *m), "{name}: label {a:?} on marker {m:?}");
            }
            for l in &lines {
                assert!(!crosses(*l, *a), "{name}: label {a:?} on line {l:?}");
            }
        }
        for l in &labels {
            let text = text_of(l);
            let italic = l.attribute("font-style") == Some("italic");
            assert!(italic, "{name}: taxon {text} upright");
        }
    }

    #[test]
    fn decoupling_figures_name_species_clear_and_tell_their_lines_apart() {
        let (svgs, json) = decouple_figures(&[]);
        let names: Vec<&str> = svgs.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "contrasts.svg",
                "difference-vs-body_length_cm.svg",
                "difference-vs-diet_breadth.svg",
                "residuals.svg",
                "species-means.svg"
            ]
        );
        // The species figures (the fit diagnostics are tested in `study_figures`).
        let svgs: Vec<&(String, String)> = svgs
            .iter()
            .filter(|(n, _)| n != "contrasts.svg" && n != "residuals.svg")
            .collect();
        for (name, svg) in svgs.iter().copied() {
            let doc = Document::parse(svg).unwrap();
            species_labels_keep_clear(name, &doc);
            let class_text = |class: &str| -> Vec<String> {
                doc.descendants()
                    .filter(|n| n.attribute("class").is_some_and(|c| c.starts_with(class)))
                    .map(|n| text_of(&n))
                    .collect()
            };
            // Words, not keys: no `oral:maxillary_kt`, no `diet_breadth`.
            for t in class_text("axis-label") {
                assert!(
                    !t.contains('_') && !t.contains(':'),
                    "{name}: raw key in {t:?}"
                );
            }
            for t in class_text("title") {
                assert!(!t.contains('_'), "{name}: raw key in {t:?}");
            }
            let subtitle = class_text("subtitle").join(" ");
            let n = if name.contains("body_length") { 5 } else { 6 };
            assert_eq!(subtitle, format!("{n} species"), "{name}");
        }
        let get = |n: &str| Document::parse(&svgs.iter().find(|(f, _)| f == n).unwrap().1).unwrap();

        let means = get("species-means.svg");
        let axis = |doc: &Document, class: &str| {
            doc.descendants()
                .find(|n| n.attribute("class") == Some(class))
                .map(|n| text_of(&n))
                .unwrap()
        };
        assert_eq!(axis(&means, "axis-label y"), "Pharyngeal KT");
        assert!(axis(&means, "axis-label x").starts_with("Oral "));
        let equality: Vec<Node> = means
            .descendants()
            .filter(|n| n.attribute("class") == Some("equality"))
            .collect();
        assert_eq!(equality.len(), 1);
        assert!(equality[0].attribute("stroke-dasharray").is_some());
        // ± SD bars on both axes for every species of the fixture (4 or 5 specimens each).
        let sd_bars = |axis: &str| {
            means
                .descendants()
                .filter(|n| n.attribute("data-bar") == Some(axis))
                .count()
        };
        assert_eq!((sd_bars("sd x"), sd_bars("sd y")), (18, 18));

        let diff = get("difference-vs-diet_breadth.svg");
        let fits: Vec<(String, (&str, &str))> = diff
            .descendants()
            .filter(|n| n.attribute("class") == Some("fit"))
            .map(|n| {
                (
                    n.attribute("data-label").unwrap().to_owned(),
                    (
                        n.attribute("stroke").unwrap(),
                        n.attribute("stroke-dasharray").unwrap_or("solid"),
                    ),
                )
            })
            .collect();
        let labels: Vec<&str> = fits.iter().map(|(l, _)| l.as_str()).collect();
        assert_eq!(labels, ["OLS", "PGLS (Brownian motion)"]);
        let (a, b) = (fits[0].1, fits[1].1);
        assert!(a.0 != b.0 && a.1 != b.1, "{a:?} {b:?} alike");
        // Each fitted line is the fit decouple.json reports.
        for (label, method) in [("OLS", "ols"), ("PGLS (Brownian motion)", "pgls_bm")] {
            let fit = json["regressions"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| {
                    r["response"] == "difference"
                        && r["predictor"] == "diet_breadth"
                        && r["method"] == method
                })
                .unwrap();
            let line = diff
                .descendants()
                .find(|n| n.attribute("data-label") == Some(label))
                .unwrap();
            let slope = fit["slope"].as_f64().unwrap();
            assert!(
                (num(&line, "data-slope") - slope).abs() <= 1e-5 * slope.abs(),
                "{label}"
            );
        }
        let texts = svg_texts(
            svgs.iter()
                .find(|(f, _)| f.contains("diet"))
                .unwrap()
                .1
                .as_str(),
        );
        assert!(
            texts
                .iter()
                .any(|t| t == "species difference, 95 % Welch t CI"),
            "{texts:?}"
        );
        // Every species' CI bar spans the interval decouple.json gives.
        for s in json["species"].as_array().unwrap() {
            let species = s["species"].as_str().unwrap();
            let group = diff
                .descendants()
                .find(|n| n.attribute("data-species") == Some(species))
                .unwrap_or_else(|| panic!("{species} not drawn"));
            let bar = group
                .descendants()
                .find(|n| n.attribute("data-bar") == Some("ci"))
                .unwrap_or_else(|| panic!("{species} has no CI bar"));
            for (attr, key) in [
                ("data-low", "difference_ci_low"),
                ("data-high", "difference_ci_high"),
            ] {
                let want = s[key].as_f64().unwrap();
                assert!(
                    (num(&bar, attr) - want).abs() <= 1e-5 * want.abs().max(1e-3),
                    "{species} {key}"
                );
            }
        }

        let (narrow, _) = decouple_figures(&["--figure-width", "85mm", "--font-size", "7"]);
        for (name, svg) in &narrow {
            let doc = Document::parse(svg).unwrap();
            assert_eq!(
                doc.root_element().attribute("width"),
                Some("85mm"),
                "{name}"
            );
            species_labels_keep_clear(name, &doc);
        }
    }

    /// `decouple --out` on `n` species made of the bundled fixture's six (each set copied
    /// under new names, so species share positions exactly) with a spread covariate.
    fn many_species_figures(n: usize, extra: &[&str]) -> (Vec<(String, String)>, String) {
        let dir = tempfile::tempdir().unwrap();
        let mut inputs = Vec::new();
        let mut covariates = String::from("species,diet_breadth\n");
        for i in 0..n {
            let species = format!("Genus{:02} species{i:03}", i / 5);
            let stem = [
                "cheilinus-chlorourus",
                "cichla-ocellaris",
                "haemulon-sciurus",
                "lutjanus-griseus",
                "micropogonias-undulatus",
                "sciaenops-ocellatus",
            ][i % 6];
            for mech in ["oral", "pharyngeal"] {
                let path = root().join(format!("fixtures/decoupling/{mech}-{stem}.toml"));
                let text = std::fs::read_to_string(path).unwrap();
                let text: String = text
                    .lines()
                    .map(|l| {
                        if l.starts_with("species = ") {
                            format!("species = \"{species}\"")
                        } else {
                            l.to_owned()
                        }
                    })
                    .collect::<Vec<_>>()
                    .join("\n");
                let path = dir.path().join(format!("{mech}-{i}.toml"));
                std::fs::write(&path, text).unwrap();
                inputs.push(path);
            }
            covariates.push_str(&format!("{species},{}\n", (i as f64 * 0.618_034).fract()));
        }
        let cov = dir.path().join("covariates.csv");
        std::fs::write(&cov, covariates).unwrap();
        let out_dir = dir.path().join("out");
        let out = jawlink()
            .arg("decouple")
            .args(&inputs)
            .arg("--covariates")
            .arg(&cov)
            .args(["--bootstrap", "200"])
            .args(extra)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut svgs: Vec<(String, String)> = std::fs::read_dir(&out_dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "svg"))
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read_to_string(&p).unwrap())
            })
            // The species figures (the fit diagnostics name no species by rule).
            .filter(|(name, _)| name != "contrasts.svg" && name != "residuals.svg")
            .collect();
        svgs.sort();
        (svgs, String::from_utf8_lossy(&out.stderr).into_owned())
    }

    /// Issue 23 item 3 through the command: at 150 species (25 at each of six positions) a
    /// dozen species are named and every `--label` one, no two texts overlap, none leaves
    /// the canvas, the notes and legend are shorter than the plot; an unknown `--label` name
    /// is a warning naming the closest species.
    #[test]
    fn decouple_names_the_species_asked_for_among_many() {
        let asked = [
            "Genus03 species017",
            "Genus20_species100",
            "Genus29 species149",
        ];
        let label = format!("{},Nomen nudum", asked.join(","));
        for width in [None, Some("85mm")] {
            let mut extra = vec!["--label", label.as_str()];
            if let Some(w) = width {
                extra.extend(["--figure-width", w, "--font-size", "7"]);
            }
            let (svgs, stderr) = many_species_figures(150, &extra);
            assert!(
                stderr.contains("warning: --label `Nomen nudum`: no species of that name"),
                "{stderr}"
            );
            assert_eq!(svgs.len(), 2);
            for (name, svg) in &svgs {
                let doc = Document::parse(svg).unwrap();
                let named: Vec<(String, &str)> = doc
                    .descendants()
                    .filter(|n| n.attribute("class") == Some("species-label"))
                    .map(|n| (text_of(&n), n.attribute("data-why").unwrap_or("")))
                    .collect();
                assert!(named.len() <= 12 + asked.len(), "{name}: {named:?}");
                for a in asked {
                    let a = a.replace('_', " ");
                    assert!(
                        named.iter().any(|(t, why)| *t == a && *why == "asked"),
                        "{name} {width:?}: {a} not named in {named:?}"
                    );
                }
                let boxes = text_boxes(&doc);
                for (i, (ta, a)) in boxes.iter().enumerate() {
                    for (tb, b) in &boxes[i + 1..] {
                        assert!(!overlap(*a, *b), "{name} {width:?}: {ta:?} on {tb:?}");
                    }
                }
                let v: Vec<f64> = doc
                    .root_element()
                    .attribute("viewBox")
                    .unwrap()
                    .split_whitespace()
                    .map(|s| s.parse().unwrap())
                    .collect();
                for (t, b) in &boxes {
                    assert!(
                        b.0 >= -0.5 && b.1 >= -0.5 && b.2 <= v[2] + 0.5 && b.3 <= v[3] + 0.5,
                        "{name} {width:?}: {t:?} off the canvas"
                    );
                }
                let frame_h = doc
                    .descendants()
                    .find(|n| {
                        n.has_tag_name("rect")
                            && n.attribute("stroke") == Some("#222")
                            && n.attribute("fill") == Some("none")
                    })
                    .map(|n| num(&n, "height"))
                    .unwrap();
                let under: Vec<&Rect> = boxes
                    .iter()
                    .filter(|(t, _)| t.starts_with("Named:") || t.starts_with("No "))
                    .map(|(_, b)| b)
                    .collect();
                let notes_h: f64 = under.iter().map(|b| b.3 - b.1).sum();
                assert!(
                    !under.is_empty() && notes_h <= frame_h,
                    "{name}: notes {notes_h}"
                );
                assert!(
                    svg_texts(svg).iter().any(|t| t.contains("of 150 species")),
                    "{name}"
                );
            }
        }
    }

    #[test]
    fn figure_size_and_font_options_reach_every_figure() {
        let dir = tempfile::tempdir().unwrap();
        let ok = jawlink()
            .args(["run", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .args(["--figure-width", "85mm", "--font-size", "7", "--out"])
            .arg(dir.path())
            .output()
            .unwrap()
            .status
            .success();
        assert!(ok);
        for e in std::fs::read_dir(dir.path().join("figures")).unwrap() {
            let svg = std::fs::read_to_string(e.unwrap().path()).unwrap();
            let doc = Document::parse(&svg).unwrap();
            assert_eq!(doc.root_element().attribute("width"), Some("85mm"));
        }
        let bad = jawlink()
            .args(["run", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .args(["--figure-width", "85 furlongs"])
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(2));
    }
}

#[test]
fn param_overrides_every_input() {
    let out = jawlink()
        .args([
            "run",
            "fixtures/tps/grubich-westneat-2006.tps",
            "-m",
            "pharyngeal",
        ])
        .args(["--param", "lp_shortening=0.05", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for s in json["specimens"].as_array().unwrap() {
        let p = s["summary"]["lp_percent"].as_f64().unwrap();
        assert!((p - 0.05).abs() < 1e-9, "{p}");
    }
    let bad = jawlink()
        .args([
            "run",
            "fixtures/specimens/four-bar-crank-rocker.toml",
            "-p",
            "stepz=3",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("did you mean `steps`?"));
}

#[test]
fn tps_csv_and_toml_give_the_same_summary() {
    let summary = |args: &[&str]| {
        let out = jawlink()
            .args(args)
            .args(["--format", "json"])
            .output()
            .unwrap();
        assert!(out.status.success());
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        json["specimens"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["summary"]["kt"].as_f64().unwrap())
            .collect::<Vec<_>>()
    };
    let toml = summary(&["run", "fixtures/specimens/grubich-westneat-2006.toml"]);
    let csv = summary(&[
        "run",
        "fixtures/csv/grubich-westneat-2006.csv",
        "-m",
        "pharyngeal",
    ]);
    let tps = summary(&[
        "run",
        "fixtures/tps/grubich-westneat-2006.tps",
        "-m",
        "pharyngeal",
    ]);
    for ((a, b), c) in toml.iter().zip(&csv).zip(&tps) {
        assert!((a - b).abs() < 1e-9 && (a - c).abs() < 1e-6, "{a} {b} {c}");
    }
    assert_eq!(toml.len(), 6);
}

#[test]
fn import_of_several_files_writes_one_set_each() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sets");
    let args = [
        "import",
        "fixtures/tps/grubich-westneat-2006.tps",
        "fixtures/csv/grubich-westneat-2006.csv",
        "-m",
        "pharyngeal",
    ];
    // Several inputs need a directory: a usage error, nothing written.
    let refused = jawlink().args(args).output().unwrap();
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--out-dir"));
    // Both inputs have the stem `grubich-westneat-2006`: their folders tell them apart.
    let clash = jawlink()
        .args(args)
        .arg("--out-dir")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        clash.status.success(),
        "{}",
        String::from_utf8_lossy(&clash.stderr)
    );
    let tps = std::fs::read_to_string(out.join("tps-grubich-westneat-2006.toml")).unwrap();
    assert_eq!(tps.matches("[[specimens]]").count(), 6);
    assert!(tps.contains("from fixtures/tps/grubich-westneat-2006.tps"));
    let csv = std::fs::read_to_string(out.join("csv-grubich-westneat-2006.toml")).unwrap();
    assert!(csv.contains("from fixtures/csv/grubich-westneat-2006.csv"));
    // The same input twice cannot be told apart: a usage error.
    let twice = jawlink()
        .args(["import", "fixtures/tps/grubich-westneat-2006.tps"])
        .args([
            "fixtures/tps/grubich-westneat-2006.tps",
            "-m",
            "pharyngeal",
            "--out-dir",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(twice.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&twice.stderr).contains("give each input once"));
    // Distinct stems: one set per input.
    let renamed = dir.path().join("drum.csv");
    std::fs::copy(
        root().join("fixtures/csv/grubich-westneat-2006.csv"),
        &renamed,
    )
    .unwrap();
    let both = jawlink()
        .args(["import", "fixtures/tps/grubich-westneat-2006.tps"])
        .arg(&renamed)
        .args(["-m", "pharyngeal", "--out-dir"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        both.status.success(),
        "{}",
        String::from_utf8_lossy(&both.stderr)
    );
    let drum = std::fs::read_to_string(out.join("drum.toml")).unwrap();
    assert_eq!(drum.matches("[[specimens]]").count(), 6);
}

#[test]
fn imported_set_runs_like_its_source() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("imported.toml");
    let ok = jawlink()
        .args([
            "import",
            "fixtures/tps/grubich-westneat-2006.tps",
            "-m",
            "pharyngeal",
            "--out",
        ])
        .arg(&set)
        .output()
        .unwrap()
        .status
        .success();
    assert!(ok);
    let a = jawlink()
        .arg("run")
        .arg(&set)
        .args(["--format", "csv"])
        .output()
        .unwrap();
    let b = jawlink()
        .args([
            "run",
            "fixtures/tps/grubich-westneat-2006.tps",
            "-m",
            "pharyngeal",
            "--format",
            "csv",
        ])
        .output()
        .unwrap();
    assert!(a.status.success() && b.status.success());
    let strip = |out: &[u8]| {
        String::from_utf8_lossy(out)
            .lines()
            .map(|l| l.split_once(',').map_or(l, |(_, rest)| rest).to_owned())
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&a.stdout), strip(&b.stdout));
}

#[test]
fn import_keeps_each_row_s_species_and_groups() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("calipers.csv");
    std::fs::write(
        &table,
        "specimen,species,site,quality,suspensorium_length,opercle_length,interopercle_length,lower_jaw_length,diagonal\n\
         f1,Gasterosteus aculeatus,Myvatn,good,7.309,4.7918,6.91,0.895,7.2\n\
         f2,Gasterosteus aculeatus,,poor,7.4,4.8,6.95,0.9,7.25\n\
         f3,Pungitius pungitius,Thingvallavatn,good,7.2,4.75,6.9,0.89,7.15\n",
    )
    .unwrap();
    let set = dir.path().join("imported.toml");
    let (code, _, stderr) = output(
        jawlink()
            .arg("import")
            .arg(&table)
            .args(["-m", "opercular", "--out"])
            .arg(&set),
    );
    assert_eq!(code, Some(0), "{stderr}");
    let text = std::fs::read_to_string(&set).unwrap();
    assert!(text.contains("species = \"Pungitius pungitius\""), "{text}");
    assert!(
        text.contains("[specimens.groups]\nsite = \"Myvatn\"\nquality = \"good\""),
        "{text}"
    );
    let run = |path: &std::path::Path| {
        let (code, stdout, stderr) =
            output(
                jawlink()
                    .arg("run")
                    .arg(path)
                    .args(["-m", "opercular", "-f", "csv"]),
            );
        assert_eq!(code, Some(0), "{stderr}");
        // Every column but the set's name.
        stdout
            .lines()
            .map(|l| l.split_once(',').map_or(l, |(_, rest)| rest).to_owned())
            .collect::<Vec<_>>()
    };
    let (imported, source) = (run(&set), run(&table));
    assert_eq!(imported, source);
    assert!(source[0].contains(",site,quality"), "{}", source[0]);
    assert!(source[3].contains("Pungitius pungitius"), "{}", source[3]);
}

/// Reads `text` as `name` through every reader and, for readable sets, validates and
/// simulates its specimens: must never panic.
fn read_anything(name: &str, text: &[u8]) {
    use formats::ReadOptions;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    let opts = ReadOptions {
        mechanism: Some("four-bar".into()),
        ..ReadOptions::default()
    };
    let Ok(input) = formats::open(path.to_str().unwrap(), &opts) else {
        return;
    };
    let registry = jawlink::registry::MECHANISMS;
    let Ok(set) = jawlink::validation::prepare(registry, input.header, &[]) else {
        return;
    };
    for raw in input.specimens.take(50).flatten() {
        if let Ok(s) = jawlink::validation::specimen(&set, &raw) {
            let _ = set.mechanism().simulate(&s);
        }
    }
}

#[test]
fn corpus_of_odd_inputs_never_panics() {
    for kind in ["toml", "tps", "csv"] {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/corpus")
            .join(kind);
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            read_anything(&format!("input.{kind}"), &bytes);
        }
    }
    for file in fixtures("fixtures/bad", "") {
        let bytes = std::fs::read(root().join(&file)).unwrap();
        read_anything(
            Path::new(&file).file_name().unwrap().to_str().unwrap(),
            &bytes,
        );
    }
}

/// Lines drawn from each format's vocabulary, to reach deeper than random bytes.
fn format_lines(kind: &'static str) -> impl Strategy<Value = String> {
    let words: Vec<&'static str> = match kind {
        "toml" => vec![
            "mechanism = \"four-bar\"\n",
            "mechanism = \"pharyngeal\"\n",
            "mechanism = 3\n",
            "[parameters]\n",
            "steps = 0\n",
            "steps = -5\n",
            "input_rotation_deg = 1e308\n",
            "[[specimens]]\n",
            "id = \"1\"\n",
            "id = 1\n",
            "[specimens.landmarks]\n",
            "input_pivot = [0, 0]\n",
            "input_coupler = [0.0, 1.0]\n",
            "coupler_output = [3.2, 2.4]\n",
            "output_pivot = [4, 0]\n",
            "1 = [nan, inf]\n",
            "2 = [1e308, -1e308]\n",
            "3 = []\n",
            "[linkage]\n",
            "joints = [1, \"a\"]\n",
            "[specimens.parameters]\n",
        ],
        "tps" => vec![
            "LM=4\n",
            "LM=-1\n",
            "lm=99999999999\n",
            "0 0\n",
            "0 1\n",
            "3.2 2.4\r\n",
            "4 0\r",
            "-1 -1\n",
            "nan nan\n",
            "ID=a\n",
            "SCALE=0\n",
            "SCALE=1e-300\n",
            "CURVES=1\n",
            "POINTS=2\n",
            "COMMENT=x\n",
            "IMAGE=\n",
            "\t  \n",
        ],
        _ => vec![
            "specimen,landmark,x,y\n",
            "a,1,0,0\n",
            "a,2,0,1\n",
            "a,3,3.2,2.4\n",
            "a,4,4,0\n",
            "b,input_pivot,,\n",
            "a,9,1,1\n",
            "\"q,1\",1,2,3\n",
            "c,1,nan,1\n",
            "c,1\n",
            "x,y,landmark,specimen\n",
            "\u{0}\u{ff}\n",
        ],
    };
    proptest::collection::vec(proptest::sample::select(words), 0..40).prop_map(|v| v.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn toml_reader_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        read_anything("x.toml", &bytes);
    }

    #[test]
    fn tps_reader_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        read_anything("x.tps", &bytes);
    }

    #[test]
    fn csv_reader_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        read_anything("x.csv", &bytes);
    }

    #[test]
    fn structured_toml_never_panics(text in format_lines("toml")) {
        read_anything("x.toml", text.as_bytes());
    }

    #[test]
    fn structured_tps_never_panics(text in format_lines("tps")) {
        read_anything("x.tps", text.as_bytes());
    }

    #[test]
    fn structured_csv_never_panics(text in format_lines("csv")) {
        read_anything("x.csv", text.as_bytes());
    }
}

mod decouple {
    use super::*;

    const TREE: &str = "fixtures/decoupling/tree.nwk";
    const COVARIATES: &str = "fixtures/decoupling/covariates.csv";

    fn sets() -> Vec<String> {
        fixtures("fixtures/decoupling", ".toml")
    }

    fn decouple() -> Command {
        let mut c = jawlink();
        c.arg("decouple").args(sets());
        c
    }

    fn json(cmd: &mut Command) -> serde_json::Value {
        let out = cmd.args(["--format", "json"]).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    }

    /// The fit of `response ~ predictor` by `method`.
    fn fit<'a>(
        v: &'a serde_json::Value,
        response: &str,
        predictor: &str,
        method: &str,
    ) -> &'a serde_json::Value {
        v["regressions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| {
                r["response"] == response && r["predictor"] == predictor && r["method"] == method
            })
            .unwrap_or_else(|| panic!("no {response} ~ {predictor} by {method}"))
    }

    #[test]
    fn table_of_the_bundled_fixture() {
        assert_cmd_snapshot!(decouple().args([
            "--tree",
            TREE,
            "--covariates",
            COVARIATES,
            "--lambda"
        ]));
    }

    /// A tree with polytomies adds the hard-polytomy row (same slope, df one per internal
    /// node); the bifurcating fixture tree does not.
    #[test]
    fn polytomies_add_the_bounded_degrees_of_freedom() {
        let dir = tempfile::tempdir().unwrap();
        let tree = dir.path().join("polytomies.nwk");
        std::fs::write(
            &tree,
            "((Sciaenops_ocellatus:65,Micropogonias_undulatus:65,Cheilinus_chlorourus:65):15,\
             (Haemulon_sciurus:40,Lutjanus_griseus:40):40,Cichla_ocellaris:80);",
        )
        .unwrap();
        let v = json(
            decouple()
                .arg("--tree")
                .arg(&tree)
                .args(["--covariates", COVARIATES]),
        );
        let soft = fit(&v, "difference", "diet_breadth", "pic");
        let hard = fit(&v, "difference", "diet_breadth", "pic_hard_polytomies");
        assert_eq!(
            (soft["df"].as_u64(), hard["df"].as_u64()),
            (Some(4), Some(2))
        );
        assert_eq!(soft["slope"], hard["slope"]);
        assert!(hard["p"].as_f64().unwrap() > soft["p"].as_f64().unwrap());
        let bifurcating = json(decouple().args(["--tree", TREE, "--covariates", COVARIATES]));
        assert!(
            bifurcating["regressions"]
                .as_array()
                .unwrap()
                .iter()
                .all(|r| r["method"] != "pic_hard_polytomies")
        );
    }

    #[test]
    fn fixture_results_hold_together() {
        let v = json(decouple().args(["--tree", TREE, "--covariates", COVARIATES]));
        let species = v["species"].as_array().unwrap();
        assert_eq!(species.len(), 6);
        for s in species {
            // Specimen ids are shared between the two sets: paired differences exist.
            assert!(s["paired"]["n"].as_u64().unwrap() >= 3, "{s}");
            let (lo, hi) = (
                s["difference_ci_low"].as_f64().unwrap(),
                s["difference_ci_high"].as_f64().unwrap(),
            );
            let d = s["difference"].as_f64().unwrap();
            assert!(lo < d && d < hi, "{s}");
            let a = s["a"]["mean"].as_f64().unwrap() - s["b"]["mean"].as_f64().unwrap();
            assert!((a - d).abs() < 1e-12);
        }
        // Contrasts through the origin and PGLS under Brownian motion agree on any
        // bifurcating tree (the identity the library's property test checks).
        for (response, predictor) in [
            ("pharyngeal:kt", "oral:maxillary_kt"),
            ("difference", "diet_breadth"),
            ("difference", "body_length_cm"),
        ] {
            let p = fit(&v, response, predictor, "pic");
            let g = fit(&v, response, predictor, "pgls_bm");
            for k in ["slope", "slope_se", "p"] {
                let (a, b) = (p[k].as_f64().unwrap(), g[k].as_f64().unwrap());
                assert!(
                    (a - b).abs() < 1e-9 * a.abs().max(1e-3),
                    "{response} ~ {predictor} {k}: {a} {b}"
                );
            }
        }
        assert_eq!(fit(&v, "difference", "body_length_cm", "ols")["n"], 5);
        assert_eq!(
            v["pruned_tips"],
            serde_json::json!(["Oreochromis niloticus"])
        );
        let excluded = v["excluded"].as_array().unwrap();
        assert_eq!(excluded.len(), 3);
        assert!(excluded.iter().all(|e| e["species"] == "Cichla ocellaris"
            && e["reason"] == "covariate `body_length_cm` is empty"));
        // Without a tree only OLS is fitted.
        let v = json(decouple().args(["--covariates", COVARIATES]));
        assert!(
            v["regressions"]
                .as_array()
                .unwrap()
                .iter()
                .all(|r| r["method"] == "ols")
        );
    }

    #[test]
    fn pgls_on_the_fixture_matches_r() {
        let v = json(decouple().args(["--tree", TREE, "--covariates", COVARIATES]));
        let species = v["species"].as_array().unwrap();
        let mean = |name: &str| {
            species
                .iter()
                .find(|s| s["species"] == name)
                .map(|s| s["difference"].as_f64().unwrap())
                .unwrap()
        };
        // The species mean differences this cross-check was made from (sig6): if the
        // mechanisms change, recompute the expected values below in R.
        for (name, d) in R_INPUT {
            assert_eq!(sig6(mean(name)), *d, "{name}");
        }
        // R 4.2, ape 5.7-1, from R_INPUT (six significant digits, hence the tolerance):
        // X <- cbind(1, diet); V <- vcv(keep.tip(tree, species));
        // b <- solve(t(X) %*% solve(V) %*% X, t(X) %*% solve(V) %*% d), s² = RSS_V / (n − 2),
        // p <- 2 * pt(-|t|, n − 2); lm(d ~ diet) for OLS.
        let g = fit(&v, "difference", "diet_breadth", "pgls_bm");
        let o = fit(&v, "difference", "diet_breadth", "ols");
        for (got, want) in [
            (g["slope"].as_f64().unwrap(), R_PGLS.0),
            (g["slope_se"].as_f64().unwrap(), R_PGLS.1),
            (g["p"].as_f64().unwrap(), R_PGLS.2),
            (o["slope"].as_f64().unwrap(), R_OLS.0),
            (o["slope_se"].as_f64().unwrap(), R_OLS.1),
            (o["p"].as_f64().unwrap(), R_OLS.2),
        ] {
            assert!((got - want).abs() < 5e-5 * want.abs(), "{got} {want}");
        }
    }

    /// Issue 22, model output of `difference ~ diet_breadth` on the fixture against R 4.2.2
    /// (ape 5.7-1) from the rounded [`R_INPUT`] (hence the tolerance):
    ///
    /// ```r
    /// t6 <- keep.tip(tree, sp); m <- lm(d ~ diet); s <- summary(m)
    /// s$r.squared; logLik(m); AIC(m); coef(s)[1, 2]; sum(resid(m)^2) / 6
    /// V <- vcv(t6)[sp, sp]; X <- cbind(1, diet); Vi <- solve(V)
    /// b <- solve(t(X) %*% Vi %*% X, t(X) %*% Vi %*% d); r <- d - X %*% b
    /// rss <- as.numeric(t(r) %*% Vi %*% r); mu <- sum(Vi %*% d) / sum(Vi)
    /// rss0 <- as.numeric(t(d - mu) %*% Vi %*% (d - mu))
    /// ll <- -0.5 * (6 * log(2 * pi * rss / 6) + 6 + as.numeric(determinant(V)$modulus))
    /// 1 - rss / rss0; ll; -2 * ll + 6; sqrt((rss / 4 * solve(t(X) %*% Vi %*% X))[1, 1]); rss / 6
    /// for (v in list(diet, d)) { pc <- pic(v, t6, var.contrasts = TRUE)
    ///   print(cor.test(abs(pc[, 1]), sqrt(pc[, 2]))) }
    /// ```
    #[test]
    fn model_output_on_the_fixture_matches_r() {
        let dir = tempfile::tempdir().unwrap();
        let out = decouple()
            .args(["--tree", TREE, "--covariates", COVARIATES, "--lambda"])
            .args(["--format", "json", "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let num = |f: &serde_json::Value, k: &str| {
            f[k].as_f64().unwrap_or_else(|| panic!("no `{k}` in {f}"))
        };
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got - want).abs() < 5e-5 * want.abs(),
                "{what}: {got} {want}"
            );
        };
        let o = fit(&v, "difference", "diet_breadth", "ols");
        for (k, want) in [
            ("r_squared", 0.762_153_977_33),
            ("log_likelihood", 6.963_863_120_44),
            ("aic", -7.927_726_240_87),
            ("intercept_se", 0.127_259_808_769),
            ("sigma2", 0.005_746_497_310_26),
        ] {
            close(num(o, k), want, k);
        }
        let g = fit(&v, "difference", "diet_breadth", "pgls_bm");
        for (k, want) in [
            ("r_squared", 0.538_170_023_772),
            ("log_likelihood", 5.237_439_145_68),
            ("aic", -4.474_878_291_35),
            ("intercept_se", 0.146_432_589_056),
            ("sigma2", 0.000_159_291_963_192),
        ] {
            close(num(g, k), want, k);
        }
        // Residuals per species, R's r (in R_INPUT's order, which is the species order).
        let residuals = [
            -0.059_409_83,
            -0.078_432_91,
            -0.032_233_72,
            0.140_103_9,
            0.129_932_5,
            0.024_320_39,
        ];
        let fitted = g["fitted"].as_array().unwrap();
        assert_eq!(fitted.len(), 6);
        for ((row, (name, _)), want) in fitted.iter().zip(R_INPUT).zip(residuals) {
            assert_eq!(row["species"], *name);
            close(num(row, "residual"), want, name);
            let sum = num(row, "fitted") + num(row, "residual");
            assert!((sum - num(row, "y")).abs() < 1e-12);
        }
        // Contrasts: R² as PGLS-BM's, the diagnostic as R's cor.test.
        let p = fit(&v, "difference", "diet_breadth", "pic");
        assert!((num(p, "r_squared") - num(g, "r_squared")).abs() < 1e-9);
        assert_eq!(p["contrasts"].as_array().unwrap().len(), 5);
        let check = &p["contrast_check"];
        close(num(&check["x"], "r"), -0.500_748_534_817, "r_x");
        close(num(&check["x"], "p"), 0.390_177_047_286, "p_x");
        close(num(&check["y"], "r"), 0.757_405_558_952, "r_y");
        close(num(&check["y"], "p"), 0.138_096_771_243, "p_y");
        for k in ["aic", "log_likelihood", "sigma2", "intercept_se", "fitted"] {
            assert!(p.get(k).is_none(), "pic has no {k}");
        }
        // λ fitted at 0 on an ultrametric tree: the OLS likelihood, AIC two more (λ counted).
        let l = fit(&v, "difference", "diet_breadth", "pgls_lambda");
        assert!(num(l, "lambda") < 1e-3);
        close(
            num(l, "log_likelihood"),
            num(o, "log_likelihood"),
            "log L at λ = 0",
        );
        assert!((num(l, "aic") - num(o, "aic") - 2.0).abs() < 1e-3);
        // Its profile interval spans [0, 1]: ℓ(1), PGLS-BM's, is within χ²₁(0.95)/2 of the top.
        assert!(2.0 * (num(l, "log_likelihood") - num(g, "log_likelihood")) < 3.8415);
        let interval = &l["lambda_interval"];
        assert_eq!(
            (interval["low"].as_f64(), interval["high"].as_f64()),
            (Some(0.0), Some(1.0))
        );
        assert_eq!(interval["low_clipped"], true);
        assert_eq!(interval["high_clipped"], true);
        // The files: the earlier columns in their places, the new ones after `note`.
        let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
        let regressions = read("regressions.csv");
        assert!(regressions.starts_with(
            "response,predictor,method,n,slope,slope_se,t,df,p,intercept,lambda,log_likelihood,note,intercept_se,r_squared,aic,sigma2,contrast_x_r,contrast_x_slope,contrast_x_p,contrast_y_r,contrast_y_slope,contrast_y_p,lambda_ci_low,lambda_ci_high\n"
        ));
        let width = 25;
        assert!(
            regressions.lines().all(|l| l.split(',').count() == width),
            "{regressions}"
        );
        let fitted = read("fitted.csv");
        assert!(fitted.starts_with("response,predictor,method,species,x,y,fitted,residual\n"));
        // 7 analyses × (OLS, PGLS-BM, PGLS-BM with known variances, PGLS-λ); six species,
        // five with a body length.
        assert_eq!(fitted.lines().count(), 1 + 4 * (4 * 6 + 3 * 5));
        let contrasts = read("contrasts.csv");
        assert!(contrasts.starts_with(
            "response,predictor,method,between_a,between_b,x_contrast,y_contrast,sd\n"
        ));
        assert_eq!(contrasts.lines().count(), 1 + 4 * 5 + 3 * 4);
        assert!(contrasts.contains(",pic,Sciaenops ocellatus,Micropogonias undulatus,"));
        for text in [&regressions, &fitted, &contrasts] {
            assert!(!text.contains("NaN") && !text.contains("inf"));
        }
    }

    /// Issue 22, capability 6: the signal of the species' mean differences against R 4.2.2
    /// (phytools 1.5-1) from the rounded [`R_INPUT`]:
    ///
    /// ```r
    /// phylosig(t6, d, method = "K")  # 1.15711829014481
    /// C <- vcv(t6)[sp, sp]
    /// ll <- function(lam, y) { Cl <- lam * C; diag(Cl) <- diag(C); iC <- solve(Cl)
    ///   n <- length(y); a <- sum(iC %*% y) / sum(iC); r <- y - a
    ///   rss <- as.numeric(t(r) %*% iC %*% r)
    ///   -0.5 * (n * log(2 * pi * rss / n) + n + as.numeric(determinant(Cl)$modulus)) }
    /// # the tree is ultrametric: λ runs to max(C) / max(C[upper.tri(C)]) = 80 / 60 = 4/3
    /// maxl <- max(C) / max(C[upper.tri(C)])
    /// o <- optimize(ll, c(0, maxl), y = d, maximum = TRUE)  # λ 1.26503445465604,
    ///                                                       # ℓ 3.14882850731083
    /// phylosig(t6, d, method = "lambda", test = TRUE)  # the same λ and ℓ, P 0.320545004739056
    /// ll(0, d); ll(1, d)                        # 2.65546778567426, 2.9197637283058
    /// pchisq(2 * (o$objective - ll(1, d)), 1, lower.tail = FALSE)  # 0.49849942647228
    /// # the 95 % profile interval: ℓ(0) is within χ²₁(0.95)/2 of the top (clipped at 0); above
    /// f <- function(l) 2 * (o$objective - ll(l, d)) - qchisq(0.95, 1)
    /// uniroot(f, c(o$maximum, maxl * (1 - 1e-9)), tol = 1e-12)$root  # 1.32846066294943
    /// ```
    #[test]
    fn signal_on_the_fixture_matches_r() {
        let dir = tempfile::tempdir().unwrap();
        let run = |seed: &str, dir: &std::path::Path| {
            let out = decouple()
                .args([
                    "--tree",
                    TREE,
                    "--lambda",
                    "--seed",
                    seed,
                    "--permutations",
                    "199",
                ])
                .args(["--format", "json", "--out"])
                .arg(dir)
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(0));
            serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
        };
        let v = run("1", dir.path());
        let signal = v["signal"].as_array().unwrap();
        let names: Vec<&str> = signal
            .iter()
            .map(|r| r["quantity"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["oral:maxillary_kt", "pharyngeal:kt", "difference"]);
        let d = &signal[2];
        assert_eq!(d["n"], 6);
        let close = |got: &serde_json::Value, want: f64| {
            let got = got.as_f64().unwrap();
            assert!((got - want).abs() < 5e-5 * want.abs(), "{got} {want}");
        };
        close(&d["k"]["k"], 1.157_118_290_144_81);
        assert_eq!(d["k"]["permutations"], 199);
        let p = d["k"]["p"].as_f64().unwrap();
        // (1 + count) / 200.
        assert!(
            (p * 200.0 - (p * 200.0).round()).abs() < 1e-9 && p >= 0.005,
            "{p}"
        );
        close(&d["lambda"]["lambda"], 1.265_034_454_656_04);
        close(&d["lambda"]["log_likelihood"], 3.148_828_507_310_83);
        close(
            &d["lambda"]["log_likelihood_lambda_0"],
            2.655_467_785_674_26,
        );
        close(&d["lambda"]["log_likelihood_lambda_1"], 2.919_763_728_305_8);
        close(&d["lambda"]["p_lambda_0"], 0.320_545_004_739_056);
        close(&d["lambda"]["p_lambda_1"], 0.498_499_426_472_28);
        let interval = &d["lambda"]["interval"];
        assert_eq!(interval["low"], 0.0);
        assert_eq!(interval["low_clipped"], true);
        close(&interval["high"], 1.328_460_662_949_43);
        assert_eq!(interval["high_clipped"], false);
        close(&interval["upper_bound"], 4.0 / 3.0);
        // Another seed, other permutations: K is the same.
        let other = tempfile::tempdir().unwrap();
        let w = run("2", other.path());
        assert_eq!(w["signal"][2]["k"]["k"], d["k"]["k"]);
        let csv = std::fs::read_to_string(dir.path().join("signal.csv")).unwrap();
        assert!(csv.starts_with("quantity,n,k,k_p,permutations,lambda,log_likelihood,log_likelihood_lambda_0,log_likelihood_lambda_1,p_lambda_0,p_lambda_1,note,lambda_ci_low,lambda_ci_high,lambda_max\n"));
        assert_eq!(csv.lines().count(), 4);
        assert!(
            csv.lines()
                .skip(1)
                .all(|l| l.split(',').count() == 15 && l.contains(",199,"))
        );
        // Without a tree there is no signal (and no signal.csv).
        let none = tempfile::tempdir().unwrap();
        let out = decouple().arg("--out").arg(none.path()).output().unwrap();
        assert_eq!(out.status.code(), Some(0));
        assert!(!none.path().join("signal.csv").exists());
        let out = decouple()
            .args(["--tree", TREE, "--permutations", "0"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
    }

    const R_INPUT: &[(&str, f64)] = &[
        ("Cheilinus chlorourus", 0.221953),
        ("Cichla ocellaris", 0.0992569),
        ("Haemulon sciurus", 0.339843),
        ("Lutjanus griseus", 0.551058),
        ("Micropogonias undulatus", 0.430734),
        ("Sciaenops ocellatus", 0.487111),
    ];
    /// Slope, SE and p of `difference ~ diet_breadth` from R on the rounded [`R_INPUT`]
    /// (PGLS and, identical, summary(lm(pic(d, t) ~ pic(diet, t) - 1))).
    const R_PGLS: (f64, f64, f64) = (0.647_956_357_6, 0.300_121_471_5, 0.096_999_872_26);
    const R_OLS: (f64, f64, f64) = (0.942_095_735_7, 0.263_142_883_2, 0.023_164_204_53);

    #[test]
    fn out_writes_tables_json_and_figures() {
        let dir = tempfile::tempdir().unwrap();
        let out = decouple()
            .args(["--tree", TREE, "--covariates", COVARIATES, "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        for name in [
            "species.csv",
            "regressions.csv",
            "excluded.csv",
            "decouple.json",
            "species-means.svg",
            "difference-vs-diet_breadth.svg",
            "difference-vs-body_length_cm.svg",
        ] {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            assert!(!text.contains("NaN"), "{name}");
            if name.ends_with(".svg") {
                let svg = roxmltree::Document::parse(&text).unwrap();
                let texts: Vec<String> = svg
                    .descendants()
                    .filter_map(|n| n.text().map(|t| t.trim().to_owned()))
                    .collect();
                assert!(texts.iter().any(|t| t == "Lutjanus griseus"), "{name}");
            }
        }
        let svg =
            std::fs::read_to_string(dir.path().join("difference-vs-diet_breadth.svg")).unwrap();
        let texts = svg_texts(&svg);
        for want in ["OLS", "PGLS (Brownian motion)"] {
            assert!(
                texts.iter().any(|t| t == want),
                "{want} missing in {texts:?}"
            );
        }
        let csv = std::fs::read_to_string(dir.path().join("species.csv")).unwrap();
        assert_eq!(csv.lines().count(), 7);
        assert!(csv.starts_with(
            "species,a,b,a_n,a_mean,a_sd,b_n,b_mean,b_sd,difference,difference_ci_low,difference_ci_high,hedges_g,overlap,superiority,paired_n,paired_mean,paired_sd,paired_ci_low,paired_ci_high,interval_method,t,df,p_value,p_holm,p_bh,paired_interval_method,paired_t,paired_df,paired_p_value,paired_p_holm,paired_p_bh\n"
        ));
        assert!(
            csv.lines()
                .skip(1)
                .all(|l| l.contains(",welch_t,") && l.contains(",paired_t,"))
        );
    }

    #[test]
    fn the_seed_decides_the_bootstrap_intervals_only() {
        let ci = |args: &[&str]| {
            let v = json(decouple().args(args));
            v["species"][0]["difference_ci_low"].as_f64().unwrap()
        };
        let boot = |seed| ci(&["--interval", "bootstrap", "--seed", seed]);
        assert_eq!(boot("7"), boot("7"));
        assert_ne!(boot("7"), boot("8"));
        // The default t interval has no randomness.
        assert_eq!(ci(&["--seed", "7"]), ci(&["--seed", "8"]));
        assert_ne!(ci(&["--seed", "7"]), boot("7"));
    }

    /// The default intervals are Welch's and the paired t's, said in the output, and each
    /// species' p values agree with its interval and are Holm- and BH-adjusted together.
    #[test]
    fn intervals_are_t_with_tests_adjusted_across_species() {
        let v = json(decouple().args(["--covariates", COVARIATES]));
        assert_eq!(
            (v["interval_method"].as_str(), v["level"].as_f64()),
            (Some("t"), Some(0.95))
        );
        let species = v["species"].as_array().unwrap();
        let f = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k} {s}"));
        for (family, pick) in [("welch_t", None), ("paired_t", Some("paired"))] {
            let rows: Vec<&serde_json::Value> =
                species.iter().map(|s| pick.map_or(s, |k| &s[k])).collect();
            let (lo, hi) = match pick {
                None => ("difference_ci_low", "difference_ci_high"),
                Some(_) => ("ci_low", "ci_high"),
            };
            let p: Vec<f64> = rows.iter().map(|s| f(s, "p_value")).collect();
            let m = p.len() as f64;
            let mut order: Vec<usize> = (0..p.len()).collect();
            order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
            // Holm by hand: running maximum of (m − rank)·p over the sorted p values.
            let mut running: f64 = 0.0;
            for (rank, &i) in order.iter().enumerate() {
                running = running.max(((m - rank as f64) * p[i]).min(1.0));
                assert!((f(rows[i], "p_holm") - running).abs() < 1e-12, "{family}");
            }
            for s in &rows {
                assert_eq!(s["interval_method"], family);
                // p < 0.05 exactly where the 95 % interval leaves out 0.
                let excludes = f(s, lo) > 0.0 || f(s, hi) < 0.0;
                assert_eq!(f(s, "p_value") < 0.05, excludes, "{family} {s}");
                assert!(f(s, "p_value") <= f(s, "p_bh") && f(s, "p_bh") <= f(s, "p_holm"));
            }
        }
        // The paired t: df n − 1 and t = mean/(sd/√n) from the species' own numbers.
        for s in species {
            let pr = &s["paired"];
            let n = f(pr, "n");
            assert_eq!(f(pr, "df"), n - 1.0);
            let t = f(pr, "mean") / (f(pr, "sd") / n.sqrt());
            assert!((f(pr, "t") - t).abs() < 1e-9 * t.abs(), "{s}");
        }
        // The table says which intervals and tests it shows.
        let out = decouple().output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.starts_with(
            "functional decoupling: a = oral:maxillary_kt, b = pharyngeal:kt; difference a − b with its 95% Welch t CI (paired: paired t CI)\n"
        ), "{text}");
        assert!(text.contains("p_holm: Holm-adjusted over the 6 species tested"));
    }

    /// Stderr and the exit code of `decouple` with a tree (and covariates) written here.
    fn failing(
        tree: Option<&str>,
        covariates: Option<&str>,
        extra: &[&str],
    ) -> (Option<i32>, String) {
        let dir = tempfile::tempdir().unwrap();
        let mut c = decouple();
        if let Some(t) = tree {
            std::fs::write(dir.path().join("t.nwk"), t).unwrap();
            c.arg("--tree").arg(dir.path().join("t.nwk"));
        }
        if let Some(t) = covariates {
            std::fs::write(dir.path().join("c.csv"), t).unwrap();
            c.arg("--covariates").arg(dir.path().join("c.csv"));
        }
        let out = c.args(extra).output().unwrap();
        (
            out.status.code(),
            flat(&String::from_utf8_lossy(&out.stderr)),
        )
    }

    /// Stderr with miette's line wrapping undone.
    fn flat(s: &str) -> String {
        regex::Regex::new(r"\s*\n\s*\|?\s*")
            .unwrap()
            .replace_all(s, " ")
            .into_owned()
    }

    const SIX: &str = "Sciaenops_ocellatus,Micropogonias_undulatus,Haemulon_sciurus,Lutjanus_griseus,Cheilinus_chlorourus";

    #[test]
    fn species_missing_from_the_tree_are_all_listed() {
        let tree = format!(
            "({}:1,Cichla_ocelaris:1,Oreochromis:1);",
            SIX.replace(',', ":1,")
        );
        let (code, err) = failing(Some(&tree), None, &[]);
        assert_eq!(code, Some(2), "{err}");
        assert!(
            err.contains(
                "species not in the tree: `Cichla ocellaris` (closest: `Cichla ocelaris`)"
            ),
            "{err}"
        );
        let tree = "((Sciaenops_ocellatus:1,Haemulon_sciurus:1):1,Lutjanus_griseus:1);";
        let (code, err) = failing(Some(tree), None, &[]);
        assert_eq!(code, Some(2));
        for name in [
            "Cichla ocellaris",
            "Cheilinus chlorourus",
            "Micropogonias undulatus",
        ] {
            assert!(err.contains(&format!("`{name}`")), "{name}: {err}");
        }
    }

    #[test]
    fn species_missing_from_the_covariates_are_listed() {
        let csv = "species,diet\nSciaenops ocellatus,1\nHaemulon sciurus,2\n";
        let (code, err) = failing(None, Some(csv), &[]);
        assert_eq!(code, Some(2));
        assert!(err.contains("species not in the covariates:"), "{err}");
        assert!(
            err.contains("`Lutjanus griseus`") && err.contains("`Cichla ocellaris`"),
            "{err}"
        );
        // With a tree missing species too, both files' lists are given.
        let (code, err) = failing(Some("((Cichla_ocellaris:1,A:1):1,B:1);"), Some(csv), &[]);
        assert_eq!(code, Some(2));
        assert!(err.contains("species not in the covariates:"), "{err}");
        assert!(err.contains("species not in the tree:"), "{err}");
        let (code, err) = failing(None, Some("species,diet\nA,x\n"), &[]);
        assert_eq!(code, Some(2));
        assert!(
            err.contains(":2") && err.contains("`x` is not a number"),
            "{err}"
        );
    }

    #[test]
    fn bad_trees_are_named() {
        let all = format!("{SIX},Cichla_ocellaris");
        let lengths = |l: &str| {
            format!(
                "({});",
                all.replace(',', &format!(":{l},")) + &format!(":{l}")
            )
        };
        for (tree, message) in [
            (format!("({all});"), "no branch lengths"),
            // A star of zero-length tips: every species at the root, variance 0.
            (
                lengths("0"),
                "zero-length tip branch(es) make the covariance singular: Sciaenops ocellatus, Micropogonias undulatus,",
            ),
            (
                lengths("-1"),
                "has length -1: branch lengths must not be negative",
            ),
            (
                format!("({}:1,Lutjanus_griseus:2);", all.replace(',', ":1,")),
                "duplicated tip label(s): Lutjanus griseus",
            ),
            ("((A:1,B:1);".to_owned(), "Newick syntax"),
        ] {
            let (code, err) = failing(Some(&tree), None, &[]);
            assert_eq!(code, Some(2), "{tree}: {err}");
            assert!(err.contains(message), "{tree}: {err}");
        }
    }

    #[test]
    fn usage_errors_exit_2() {
        let code_err = |args: &[&str]| {
            let out = jawlink().arg("decouple").args(args).output().unwrap();
            (
                out.status.code(),
                flat(&String::from_utf8_lossy(&out.stderr)),
            )
        };
        let two = [
            "fixtures/decoupling/oral-cichla-ocellaris.toml",
            "fixtures/decoupling/pharyngeal-cichla-ocellaris.toml",
            "fixtures/decoupling/oral-haemulon-sciurus.toml",
            "fixtures/decoupling/pharyngeal-haemulon-sciurus.toml",
            "fixtures/decoupling/oral-lutjanus-griseus.toml",
        ];
        let (code, err) = code_err(&two);
        assert_eq!(code, Some(2));
        assert!(
            err.contains("fewer than three species have both `oral:maxillary_kt` and `pharyngeal:kt` (Cichla ocellaris, Haemulon sciurus)"),
            "{err}"
        );
        let (code, err) = code_err(&[two[0], "--a", "oral:maxilary_kt"]);
        assert_eq!(code, Some(2));
        assert!(err.contains("did you mean `maxillary_kt`?"), "{err}");
        let (code, err) = code_err(&[two[0], "--lambda"]);
        assert_eq!(code, Some(2));
        assert!(err.contains("--lambda needs --tree"), "{err}");
        let (code, err) = code_err(&[two[0], "--b", "hyoid:kt"]);
        assert_eq!(code, Some(2));
        assert!(
            err.contains("no input set is of mechanism `hyoid`"),
            "{err}"
        );
    }
}

/// Measurement error: `run --digitization-error`, `repeatability`, `survey` with error.
mod uncertainty {
    use super::*;

    fn run_out(threads: &str, extra: &[&str]) -> (tempfile::TempDir, std::process::Output) {
        let dir = tempfile::tempdir().unwrap();
        let out = jawlink()
            .env("RAYON_NUM_THREADS", threads)
            .args(["run", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .args(["fixtures/specimens/grubich-westneat-2006.toml"])
            .args(["fixtures/specimens/oral-cheilinus-chlorourus-lengths.toml"])
            .args(extra)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        (dir, out)
    }

    fn read(dir: &tempfile::TempDir, name: &str) -> String {
        std::fs::read_to_string(dir.path().join(name)).unwrap()
    }

    #[test]
    fn seeded_output_is_bit_identical_with_one_and_two_threads() {
        let args = ["--digitization-error", "0.01", "--replicates", "300"];
        let seeded = [&args[..], &["--seed", "7"]].concat();
        let (one, out1) = run_out("1", &seeded);
        let (two, out2) = run_out("2", &seeded);
        assert!(out1.status.success() && out2.status.success());
        let (u1, u2) = (read(&one, "uncertainty.csv"), read(&two, "uncertainty.csv"));
        assert_eq!(u1, u2);
        assert_eq!(read(&one, "results.json"), read(&two, "results.json"));
        let (other, _) = run_out("2", &[&args[..], &["--seed", "8"]].concat());
        assert_ne!(u1, read(&other, "uncertainty.csv"));
        assert!(u1.starts_with(
            "set,specimen,species,mechanism,key,estimate,mean,sd,q025,q975,n_ok,n_failed\n"
        ));
        // Every summary value of every specimen has a row, its estimate the summary's value.
        let json: serde_json::Value = serde_json::from_str(&read(&one, "results.json")).unwrap();
        let specimens = json["specimens"].as_array().unwrap();
        assert_eq!(specimens.len(), 3 + 6 + 3);
        let mut rows = 0;
        for s in specimens {
            let summary = s["summary"].as_object().unwrap();
            let block = &s["uncertainty"];
            assert_eq!(block["replicates"], 300);
            for (key, value) in summary {
                let u = &block["summary"][key];
                assert_eq!(&u["estimate"], value, "{key}");
                let (ok, failed) = (u["n_ok"].as_u64().unwrap(), u["n_failed"].as_u64().unwrap());
                assert!(ok + failed <= 300);
                if ok >= 2 {
                    assert!(u["sd"].as_f64().unwrap() >= 0.0);
                    assert!(u["q025"].as_f64().unwrap() <= u["q975"].as_f64().unwrap());
                }
                rows += 1;
            }
        }
        assert_eq!(u1.lines().count(), 1 + rows);
    }

    #[test]
    fn zero_sd_gives_the_estimate_everywhere() {
        let (dir, out) = run_out("2", &["--digitization-error", "0", "--replicates", "20"]);
        assert!(out.status.success());
        let csv = read(&dir, "uncertainty.csv");
        for line in csv.lines().skip(1) {
            let cells: Vec<&str> = line.split(',').collect();
            let n = cells.len();
            let [estimate, mean, sd, q025, q975, n_ok, n_failed] = [
                cells[n - 7],
                cells[n - 6],
                cells[n - 5],
                cells[n - 4],
                cells[n - 3],
                cells[n - 2],
                cells[n - 1],
            ];
            assert_eq!((mean, q025, q975), (estimate, estimate, estimate), "{line}");
            assert_eq!(
                estimate.parse::<f64>().unwrap().to_bits(),
                mean.parse::<f64>().unwrap().to_bits()
            );
            assert_eq!(sd.parse::<f64>().unwrap(), 0.0, "{line}");
            assert_eq!((n_ok, n_failed), ("20", "0"), "{line}");
        }
    }

    #[test]
    fn per_landmark_tables_and_bad_options() {
        let dir = tempfile::tempdir().unwrap();
        let table = dir.path().join("sd.csv");
        std::fs::write(
            &table,
            "landmark,sd\n# the jaw joint is sharp\n1,0.001\n*,0.02\n",
        )
        .unwrap();
        let out = jawlink()
            .args([
                "run",
                "fixtures/specimens/oral-sciaenops-ocellatus.toml",
                "-f",
                "json",
            ])
            .arg("--digitization-error")
            .arg(&table)
            .args(["--replicates", "50"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(
            json["specimens"][0]["uncertainty"]["summary"]["kt"]["sd"]
                .as_f64()
                .unwrap()
                > 0.0
        );
        // A table without a row for some landmark, and no `*`: that specimen fails (exit 1).
        std::fs::write(&table, "landmark,sd\n1,0.01\n").unwrap();
        let out = jawlink()
            .args(["run", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .arg("--digitization-error")
            .arg(&table)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("digitization error: no"), "{stderr}");
        assert!(
            stderr.contains("`lower_jaw_maxilla`: add a row"),
            "{stderr}"
        );
        // A bad SD names the file and line (exit 2).
        std::fs::write(&table, "landmark,sd\n1,0.01\n2,-3\n").unwrap();
        let out = jawlink()
            .args(["run", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .arg("--digitization-error")
            .arg(&table)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("sd.csv:3: landmark `2`"), "{stderr}");
        for bad in [&["--replicates", "10"][..], &["--digitization-error", "-1"]] {
            let out = jawlink()
                .args(["run", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
                .args(bad)
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(2), "{bad:?}");
        }
    }

    /// The `uncertainty.csv` rows of `run FILES --digitization-error … --out`, by (set file
    /// name, specimen, key): the statistics cells, parsed.
    fn uncertainty_rows(
        files: &[&std::path::Path],
        extra: &[&str],
    ) -> std::collections::BTreeMap<(String, String, String), Vec<Option<f64>>> {
        let dir = tempfile::tempdir().unwrap();
        let out = jawlink()
            .arg("run")
            .args(files)
            .args(extra)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        read(&dir, "uncertainty.csv")
            .lines()
            .skip(1)
            .map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                let set = std::path::Path::new(c[0]).file_name().unwrap();
                (
                    (
                        set.to_string_lossy().into_owned(),
                        c[1].to_owned(),
                        c[4].to_owned(),
                    ),
                    c[5..10].iter().map(|v| v.parse().ok()).collect(),
                )
            })
            .collect()
    }

    /// Issue 22: two files that number their fish alike (every bundled set does) gave each
    /// fish 1 the same errors, since the streams were seeded by the id alone.
    #[test]
    fn specimens_with_the_same_id_in_two_sets_get_independent_errors() {
        let dir = tempfile::tempdir().unwrap();
        let text = std::fs::read_to_string(
            root().join("fixtures/specimens/oral-sciaenops-ocellatus.toml"),
        )
        .unwrap();
        let (a, b) = (
            dir.path().join("site-a.toml"),
            dir.path().join("site-b.toml"),
        );
        std::fs::write(&a, &text).unwrap();
        std::fs::write(&b, &text).unwrap();
        let rows = uncertainty_rows(
            &[&a, &b],
            &["--digitization-error", "0.02", "--replicates", "40"],
        );
        let mut compared = 0;
        for ((set, id, key), v) in &rows {
            if set != "site-a.toml" {
                continue;
            }
            let other = &rows[&("site-b.toml".to_owned(), id.clone(), key.clone())];
            // The same estimate, other replicates: the means differ.
            assert_eq!(v[0], other[0], "{id} {key}");
            if key == "kt" {
                assert_ne!(v[1], other[1], "{id}: mean of the replicates");
                compared += 1;
            }
        }
        assert_eq!(compared, 3);
    }

    /// Issue 22: `--length-sd landmarks` reads the SD as the per-coordinate SD of a caliper
    /// length's two end landmarks, so the length takes √2·SD: on the same streams the run
    /// equals one with the SD √2·0.01 given as the lengths' own.
    #[test]
    fn caliper_lengths_take_the_sd_implied_by_landmarks() {
        let set = root().join("fixtures/specimens/oral-cheilinus-chlorourus-lengths.toml");
        let base = ["--replicates", "200", "--seed", "3", "--digitization-error"];
        let implied = uncertainty_rows(
            &[&set],
            &[&base[..], &["0.01", "--length-sd", "landmarks"]].concat(),
        );
        let scaled = uncertainty_rows(&[&set], &[&base[..], &["0.0141421356237309505"]].concat());
        let given = uncertainty_rows(&[&set], &[&base[..], &["0.01"]].concat());
        assert!(!implied.is_empty());
        let mut larger = 0;
        for (k, v) in &implied {
            let (w, g) = (&scaled[k], &given[k]);
            assert_eq!(v.len(), w.len(), "{k:?}");
            for (x, y) in v.iter().zip(w) {
                match (x, y) {
                    (Some(x), Some(y)) => {
                        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{k:?}: {x} {y}")
                    }
                    _ => assert_eq!(x, y, "{k:?}"),
                }
            }
            if let (Some(a), Some(b)) = (v[2], g[2]) {
                if a > b * 1.3 {
                    larger += 1;
                }
            }
        }
        assert!(larger > 0, "some SD grows by about √2");
    }

    /// Issue 22: a digitization whose linkage cannot be simulated (here its input link has
    /// zero length) still measured its landmarks: it counts in the per-landmark SD. By hand:
    /// `input_coupler` at (0, 1) and (0, 0) in fish a, twice at (0, 1) in fish b: SS_y =
    /// 0.5 over df 2, so sd_y = 0.5, sd_x = 0 and the isotropic sd √(0.5/4) = 0.353553.
    #[test]
    fn digitizations_that_fail_to_simulate_keep_their_coordinates() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("reps.csv");
        let mut csv = String::from("specimen,replicate,landmark,x,y\n");
        let joints = jawlink_fixtures::oral_hyoid::CRANK_ROCKER_JOINTS;
        for (fish, rep) in [("a", 1), ("a", 2), ("b", 1), ("b", 2)] {
            for (l, [x, y]) in joints.iter().enumerate() {
                let (x, y) = if (fish, rep, l) == ("a", 2, 1) {
                    (0.0, 0.0)
                } else {
                    (*x, *y)
                };
                csv += &format!("{fish},{rep},{},{x},{y}\n", l + 1);
            }
        }
        std::fs::write(&input, csv).unwrap();
        let out_dir = dir.path().join("out");
        let out = jawlink()
            .arg("repeatability")
            .arg(&input)
            .args(["-m", "four-bar", "--out"])
            .arg(&out_dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        // The failed digitization is reported (exit 1), the others analysed.
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("`a`"), "{stderr}");
        let sds = std::fs::read_to_string(out_dir.join("digitization-error.csv")).unwrap();
        let row: Vec<&str> = sds
            .lines()
            .find(|l| l.starts_with("four-bar,input_coupler,"))
            .unwrap()
            .split(',')
            .collect();
        let num = |i: usize| row[i].parse::<f64>().unwrap();
        assert!((num(2) - 0.125f64.sqrt()).abs() < 1e-12, "{row:?}");
        assert_eq!((num(3), num(4)), (0.0, 0.5), "{row:?}");
        assert_eq!((row[5], row[6]), ("2", "2"), "{row:?}");
        let pivot = sds
            .lines()
            .find(|l| l.starts_with("four-bar,input_pivot,"))
            .unwrap();
        assert!(pivot.ends_with(",2,2"), "{pivot}");
    }

    /// Table 3 digitized `k` times with deterministic pseudo-random jitter of `amplitude`
    /// (zero: identical replicates), as a landmark CSV with a `replicate` column.
    fn replicate_csv(k: usize, amplitude: f64) -> String {
        replicate_csv_of(k, amplitude, &[(None, |f| f)], 0x2545_f491_4f6c_dd1d)
    }

    /// A species (or none) and which Table 3 fish each of its fish 1-6 looks like.
    type Entry<'a> = (Option<&'a str>, fn(usize) -> usize);

    /// `k` jittered digitizations of fish 1-6 for each (species, geometry) entry: specimen
    /// `f` takes the landmarks of Table 3 fish `geometry(f)`, and a `species` column is
    /// written when the species is given; `seed` starts the jitter.
    fn replicate_csv_of(k: usize, amplitude: f64, sets: &[Entry<'_>], seed: u64) -> String {
        let species = sets.iter().any(|(s, _)| s.is_some());
        let mut out = String::from(if species {
            "specimen,replicate,landmark,x,y,species\n"
        } else {
            "specimen,replicate,landmark,x,y\n"
        });
        let rows: Vec<Vec<String>> = jawlink_fixtures::GRUBICH_WESTNEAT_2006_LANDMARKS
            .lines()
            .skip(1)
            .map(|l| l.trim().split(',').map(str::to_owned).collect())
            .filter(|c: &Vec<String>| c.len() == 4)
            .collect();
        let mut state: u64 = seed;
        let mut jitter = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            amplitude * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        for (name, geometry) in sets {
            let tail = name.map_or_else(String::new, |n| format!(",{n}"));
            for fish in 1..=6 {
                for r in 1..=k {
                    let g = geometry(fish).to_string();
                    for c in rows.iter().filter(|c| c[0] == g) {
                        let (x, y): (f64, f64) = (c[2].parse().unwrap(), c[3].parse().unwrap());
                        out += &format!(
                            "{fish},{r},{},{},{}{tail}\n",
                            c[1],
                            x + jitter(),
                            y + jitter()
                        );
                    }
                }
            }
        }
        out
    }

    /// The `pharyngeal,kt` rows of `repeatability -f csv` on `files` (with `extra`), each
    /// split into cells, and stderr.
    fn kt_rows(files: &[&std::path::Path], extra: &[&str]) -> (Vec<Vec<String>>, String) {
        let out = jawlink()
            .arg("repeatability")
            .args(files)
            .args(["-m", "pharyngeal", "-f", "csv"])
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows = String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter(|l| l.starts_with("pharyngeal,kt,"))
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect();
        (rows, String::from_utf8_lossy(&out.stderr).into_owned())
    }

    /// Issue 22: fish numbered 1-6 in two species (or two files) are 12 fish, not 6 digitized
    /// twice as often; R is reported pooled and per species, each species' R that of its
    /// fish alone.
    #[test]
    fn repeatability_keys_specimens_by_species_and_file() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: String| {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            path
        };
        // Species B's fish 1 has Table 3 fish 6's geometry, and so on: pooled by id, each
        // "specimen" would mix two fish and R would collapse.
        let reversed: fn(usize) -> usize = |f| 7 - f;
        let same: fn(usize) -> usize = |f| f;
        let both = write(
            "both.csv",
            replicate_csv_of(
                2,
                0.02,
                &[(Some("Aus bus"), same), (Some("Bus cus"), reversed)],
                7,
            ),
        );
        let (rows, _) = kt_rows(&[&both], &[]);
        // Pooled first (species empty), then one row per species.
        assert_eq!(rows.len(), 3, "{rows:?}");
        let cells = |r: &Vec<String>| (r[2].clone(), r[3].clone(), r[10].clone());
        assert_eq!(cells(&rows[0]), ("12".into(), "2.0".into(), String::new()));
        assert_eq!(
            cells(&rows[1]),
            ("6".into(), "2.0".into(), "Aus bus".into())
        );
        assert_eq!(
            cells(&rows[2]),
            ("6".into(), "2.0".into(), "Bus cus".into())
        );
        // Each species' R is that of a file with its rows alone.
        let a_alone = write(
            "a.csv",
            replicate_csv_of(
                2,
                0.02,
                &[(Some("Aus bus"), same), (Some("Bus cus"), reversed)],
                7,
            )
            .lines()
            .filter(|l| !l.ends_with(",Bus cus"))
            .map(|l| format!("{l}\n"))
            .collect(),
        );
        let (alone, _) = kt_rows(&[&a_alone], &[]);
        assert_eq!(alone.len(), 1, "one species: the pooled row only");
        assert_eq!(alone[0][..10], rows[1][..10]);
        let r: f64 = rows[1][4].parse().unwrap();
        assert!(
            r > 0.9,
            "R of six fish digitized twice with small jitter: {r}"
        );

        // Two species' files, each numbering its fish 1-6: 12 fish, R per species.
        let (aus, bus) = (
            write(
                "aus.csv",
                replicate_csv_of(2, 0.02, &[(Some("Aus bus"), same)], 7),
            ),
            write(
                "bus.csv",
                replicate_csv_of(2, 0.02, &[(Some("Bus cus"), reversed)], 9),
            ),
        );
        let (two, stderr) = kt_rows(&[&aus, &bus], &[]);
        assert_eq!(two.len(), 3, "{two:?}");
        assert_eq!(cells(&two[0]), ("12".into(), "2.0".into(), String::new()));
        assert_eq!(two[1][..10], alone[0][..10]);
        assert_eq!(cells(&two[2]), ("6".into(), "2.0".into(), "Bus cus".into()));
        assert!(!stderr.contains("recur"), "different species: {stderr}");

        // Two files without species: ids are per file, 12 fish again, with a note.
        let first = write("first.csv", replicate_csv_of(2, 0.02, &[(None, same)], 7));
        let second = write(
            "second.csv",
            replicate_csv_of(2, 0.02, &[(None, reversed)], 9),
        );
        let (rows, stderr) = kt_rows(&[&first, &second], &[]);
        assert_eq!(rows.len(), 1);
        assert_eq!((rows[0][2].as_str(), rows[0][3].as_str()), ("12", "2.0"));
        assert!(
            stderr.contains("6 specimen id(s) recur in several files")
                && stderr.contains("--files-are-sessions"),
            "{stderr}"
        );
        // Read as sessions of the same fish, the ids match across the files: 6 specimens of
        // 4 digitizations, each mixing two fish here, so R drops.
        let (sessions, stderr) = kt_rows(&[&first, &second], &["--files-are-sessions"]);
        assert_eq!(
            (sessions[0][2].as_str(), sessions[0][3].as_str()),
            ("6", "4.0")
        );
        assert!(!stderr.contains("recur"), "{stderr}");
        let pooled: f64 = sessions[0][4].parse().unwrap();
        assert!(pooled < r - 0.3, "{pooled} against {r}");
    }

    /// Repeated digitizations are one specimen each in a survey (n counts fish, not
    /// photographs; the species mean is the mean of the fish's means), and `run` names the
    /// digitization of every row in a `replicate` column.
    #[test]
    fn replicate_digitizations_are_one_specimen_in_a_survey_and_named_in_run() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("reps.csv");
        std::fs::write(&input, replicate_csv(3, 0.06)).unwrap();
        let csv_of = |command: &str| {
            let out = jawlink()
                .arg(command)
                .arg(&input)
                .args(["-m", "pharyngeal", "--species", "Sciaenops ocellatus"])
                .args(["--format", "csv"])
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(0), "{command}");
            String::from_utf8(out.stdout).unwrap()
        };
        let text = csv_of("run");
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let (kt, replicate) = (
            header.iter().position(|c| *c == "kt").unwrap(),
            header.iter().position(|c| *c == "replicate").unwrap(),
        );
        // The replicate column sits with the grouping columns, before units,status,error.
        assert_eq!(
            &header[header.len() - 4..],
            ["replicate", "units", "status", "error"]
        );
        let rows: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert_eq!(rows.len(), 18);
        assert_eq!(
            rows.iter()
                .take(3)
                .map(|r| r[replicate])
                .collect::<Vec<_>>(),
            ["1", "2", "3"]
        );
        // The mean over each fish's three digitizations, then over the six fish.
        let kts: Vec<f64> = rows.iter().map(|r| r[kt].parse().unwrap()).collect();
        let fish_means: Vec<f64> = kts.chunks(3).map(|c| c.iter().sum::<f64>() / 3.0).collect();
        let mean = fish_means.iter().sum::<f64>() / 6.0;
        let sd = (fish_means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / 5.0).sqrt();

        let text = csv_of("survey");
        let line = text
            .lines()
            .find(|l| l.starts_with("Sciaenops ocellatus,pharyngeal,kt,"))
            .unwrap();
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[3], "6", "{line}");
        let (m, s): (f64, f64) = (cells[4].parse().unwrap(), cells[5].parse().unwrap());
        assert!(
            (m - mean).abs() < 1e-9 && (s - sd).abs() < 1e-9,
            "{line}: {mean} {sd}"
        );
    }

    /// Issue 22: a fish digitized k times is measured with the SD of a mean of k errors,
    /// √(Σσᵢ²)/k, not with its first digitization's σ₁; the species' measurement_sd is the
    /// root mean square of those over its fish, and its mean's SD that over √n.
    #[test]
    fn averaged_digitizations_carry_the_error_of_their_mean() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("reps.csv");
        std::fs::write(&input, replicate_csv(3, 0.06)).unwrap();
        let error = [
            "--digitization-error",
            "0.02",
            "--replicates",
            "200",
            "--seed",
            "5",
        ];
        let common = ["-m", "pharyngeal", "--species", "Sciaenops ocellatus"];
        // Each digitization's propagated SD of kt, from `run`.
        let run_dir = dir.path().join("run");
        let out = jawlink()
            .arg("run")
            .arg(&input)
            .args(common)
            .args(error)
            .arg("--out")
            .arg(&run_dir)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(run_dir.join("uncertainty.csv")).unwrap();
        let sds: Vec<f64> = text
            .lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|c| c[4] == "kt")
            .map(|c| c[7].parse().unwrap())
            .collect();
        assert_eq!(sds.len(), 18);
        let fish: Vec<f64> = sds
            .chunks(3)
            .map(|c| c.iter().map(|s| s * s).sum::<f64>().sqrt() / 3.0)
            .collect();
        let rms = |v: &[f64]| (v.iter().map(|s| s * s).sum::<f64>() / v.len() as f64).sqrt();
        let want = rms(&fish);
        let first_only = rms(&sds.iter().step_by(3).copied().collect::<Vec<_>>());
        // The mean of three is about √3 times more precise than one digitization.
        assert!(want < 0.7 * first_only, "{want} {first_only}");

        let out_dir = dir.path().join("survey");
        let out = jawlink()
            .arg("survey")
            .arg(&input)
            .args(common)
            .args(error)
            .args(["-k", "kt", "--out"])
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let groups = std::fs::read_to_string(out_dir.join("measurement-error.csv")).unwrap();
        assert!(groups.starts_with(
            "species,mechanism,key,n,mean,between_sd,measurement_sd,n_measured,mean_measurement_sd\n"
        ));
        let row: Vec<&str> = groups.lines().nth(1).unwrap().split(',').collect();
        assert_eq!((row[0], row[3], row[7]), ("Sciaenops ocellatus", "6", "6"));
        let (m, mean_sd): (f64, f64) = (row[6].parse().unwrap(), row[8].parse().unwrap());
        assert!((m - want).abs() < 1e-12 * want, "{m} against {want}");
        assert!((mean_sd - want / 6f64.sqrt()).abs() < 1e-12 * want);
    }

    /// Species differences compare the means with the error of the means; stdout prints the
    /// count and the closest few, the CSV every pair.
    #[test]
    fn species_differences_weigh_means_against_the_error_of_means() {
        let dir = tempfile::tempdir().unwrap();
        let out = jawlink()
            .args(["survey", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .args([
                "fixtures/specimens/oral-cheilinus-chlorourus.toml",
                "-k",
                "kt",
            ])
            .args([
                "--digitization-error",
                "0.05",
                "--replicates",
                "200",
                "--out",
            ])
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        let groups = read(&dir, "measurement-error.csv");
        let mean_sd: Vec<(String, f64, f64)> = groups
            .lines()
            .skip(1)
            .map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                (
                    c[0].to_owned(),
                    c[3].parse::<f64>().unwrap(),
                    c[6].parse().unwrap(),
                )
            })
            .collect();
        let pairs = read(&dir, "species-differences.csv");
        assert!(pairs.starts_with(
            "mechanism,key,species_a,species_b,difference,measurement_sd,within_measurement_error,n_a,n_b,mean_measurement_sd\n"
        ));
        assert_eq!(pairs.lines().count(), 2);
        let row: Vec<&str> = pairs.lines().nth(1).unwrap().split(',').collect();
        let (d, single, of_means): (f64, f64, f64) = (
            row[4].parse().unwrap(),
            row[5].parse().unwrap(),
            row[9].parse().unwrap(),
        );
        // √(m_a²/n_a + m_b²/n_b) from the groups' own rows.
        let want = mean_sd
            .iter()
            .map(|(_, n, m)| m * m / n)
            .sum::<f64>()
            .sqrt();
        assert!((of_means - want).abs() < 1e-12 * want);
        assert!(of_means < single);
        assert_eq!(row[6], (d.abs() < of_means).to_string());
        let stdout = String::from_utf8_lossy(&out.stdout);
        let within = usize::from(d.abs() < of_means);
        assert!(
            stdout.contains(&format!(": {within} of 1 pairs; all 1 pairs in ")),
            "{stdout}"
        );
    }

    #[test]
    fn repeatability_of_replicate_digitizations_feeds_back_as_the_error() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("reps.csv");
        std::fs::write(&input, replicate_csv(3, 0.06)).unwrap();
        let out_dir = dir.path().join("out");
        let out = jawlink()
            .arg("repeatability")
            .arg(&input)
            .args(["-m", "pharyngeal", "--out"])
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let keys = std::fs::read_to_string(out_dir.join("repeatability.csv")).unwrap();
        assert!(keys.starts_with(
            "mechanism,key,n_specimens,replicates,r,r_se,me_percent,within_sd,among_sd,note,species,var_among,alias\n"
        ));
        let kt: Vec<&str> = keys
            .lines()
            .find(|l| l.starts_with("pharyngeal,kt,"))
            .unwrap()
            .split(',')
            .collect();
        assert_eq!((kt[2], kt[3]), ("6", "3.0"));
        let r: f64 = kt[4].parse().unwrap();
        let me: f64 = kt[6].parse().unwrap();
        assert!((0.0..1.0).contains(&r));
        assert!((me - 100.0 * (1.0 - r)).abs() < 1e-9);
        // Uniform jitter of width 0.06 has SD 0.06/√12 ≈ 0.0173 per coordinate.
        let sds = std::fs::read_to_string(out_dir.join("digitization-error.csv")).unwrap();
        assert!(sds.starts_with("mechanism,landmark,sd,sd_x,sd_y,n_specimens,df\n"));
        assert_eq!(sds.lines().count(), 1 + 12);
        let pooled: f64 = sds
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap().powi(2))
            .sum::<f64>()
            / 12.0;
        assert!(
            (pooled.sqrt() / (0.06 / 12f64.sqrt()) - 1.0).abs() < 0.2,
            "{pooled}"
        );
        // The table drives `run` (each replicate is a specimen of the run).
        let out = jawlink()
            .arg("run")
            .arg(&input)
            .args(["-m", "pharyngeal", "--format", "csv", "--replicates", "20"])
            .arg("--digitization-error")
            .arg(out_dir.join("digitization-error.csv"))
            .output()
            .unwrap();
        assert!(
            out.status.code() == Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1 + 18);
    }

    #[test]
    fn identical_replicates_give_r_one_from_csv_and_from_repeated_tps_ids() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("same.csv");
        std::fs::write(&input, replicate_csv(2, 0.0)).unwrap();
        let tps =
            std::fs::read_to_string(root().join("fixtures/tps/grubich-westneat-2006.tps")).unwrap();
        let twice = dir.path().join("twice.tps");
        std::fs::write(&twice, format!("{tps}\n{tps}")).unwrap();
        for file in [&input, &twice] {
            let out = jawlink()
                .arg("repeatability")
                .arg(file)
                .args(["-m", "pharyngeal", "-f", "csv"])
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(0));
            let text = String::from_utf8_lossy(&out.stdout).into_owned();
            let kt: Vec<&str> = text
                .lines()
                .find(|l| l.starts_with("pharyngeal,kt,"))
                .unwrap()
                .split(',')
                .collect();
            assert_eq!(
                &kt[2..8],
                ["6", "2.0", "1.0", "0.0", "0.0", "0.0"],
                "{file:?}"
            );
        }
        // One digitization each: nothing to estimate (exit 1, said why).
        let out = jawlink()
            .args([
                "repeatability",
                "fixtures/specimens/grubich-westneat-2006.toml",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&out.stderr).contains("no specimen was digitized twice"));
        // In `run`, a repeated specimen and replicate pair is a duplicate.
        let dup = dir.path().join("dup.csv");
        std::fs::write(
            &dup,
            "specimen,replicate,landmark,x,y\na,1,1,0,0\nb,1,1,0,0\na,1,1,0,0\n",
        )
        .unwrap();
        let out = jawlink()
            .arg("run")
            .arg(&dup)
            .args(["-m", "four-bar"])
            .output()
            .unwrap();
        assert!(
            String::from_utf8_lossy(&out.stderr)
                .contains("duplicate specimen id `a` replicate `1`")
        );
    }

    #[test]
    fn survey_sets_measurement_error_beside_the_spread() {
        let dir = tempfile::tempdir().unwrap();
        let out = jawlink()
            .args(["survey", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .args([
                "fixtures/specimens/oral-cheilinus-chlorourus.toml",
                "-k",
                "kt",
            ])
            .args([
                "--digitization-error",
                "0.02",
                "--replicates",
                "200",
                "--out",
            ])
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("measurement_sd"), "{stdout}");
        let groups = read(&dir, "measurement-error.csv");
        assert!(groups.starts_with(
            "species,mechanism,key,n,mean,between_sd,measurement_sd,n_measured,mean_measurement_sd\n"
        ));
        assert_eq!(groups.lines().count(), 3);
        let pairs = read(&dir, "species-differences.csv");
        let row: Vec<&str> = pairs.lines().nth(1).unwrap().split(',').collect();
        let (d, m): (f64, f64) = (row[4].parse().unwrap(), row[9].parse().unwrap());
        assert_eq!(row[6], (d.abs() < m).to_string());
        // Without the option, survey's outputs are as before.
        let plain = jawlink()
            .args(["survey", "fixtures/specimens/oral-sciaenops-ocellatus.toml"])
            .output()
            .unwrap();
        assert!(!String::from_utf8_lossy(&plain.stdout).contains("measurement_sd"));
    }
}

/// `jawlink kinematics` on the bundled illustrative frame files (fixtures/kinematics).
mod kinematics {
    use super::*;

    const SCHEME: &str = "fixtures/kinematics/oral-jaw.toml";

    fn json_of(files: &[&str], extra: &[&str]) -> (Option<i32>, serde_json::Value, String) {
        let out = jawlink()
            .arg("kinematics")
            .args(files)
            .args(["--scheme", SCHEME, "--format", "json"])
            .args(extra)
            .output()
            .unwrap();
        let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
        (
            out.status.code(),
            json,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    fn strike<'a>(json: &'a serde_json::Value, id: &str) -> &'a serde_json::Value {
        json["strikes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["strike"] == id)
            .unwrap_or_else(|| panic!("no strike {id} in {json}"))
    }

    #[test]
    fn every_format_is_read_with_its_strike_and_frame_identity() {
        let (code, tps, _) = json_of(&["fixtures/kinematics/fish1.tps"], &[]);
        assert_eq!(code, Some(0));
        let (_, tidy, _) = json_of(&["fixtures/kinematics/fish1-strikes.csv"], &[]);
        let (_, dlc, _) = json_of(&["fixtures/kinematics/fish1-s1-dlc.csv"], &[]);
        let (_, sleap, _) = json_of(&["fixtures/kinematics/fish1-s2.analysis.csv"], &[]);
        assert_eq!(tps["strikes"].as_array().unwrap().len(), 2);
        assert_eq!(
            strike(&tps, "fish1_s1")["frames"].as_array().unwrap().len(),
            11
        );
        assert_eq!(strike(&tps, "fish1_s2")["frames"][8], 8);
        // DeepLabCut's likelihood threshold: the premaxilla (0.31) is missing in frame 3.
        let d = strike(&dlc, "fish1-s1-dlc");
        assert_eq!(d["series"]["gape"]["values"][3], serde_json::Value::Null);
        assert_eq!(d["series"]["gape"]["frames"], 10);
        // SLEAP's `nan` node: the jaw tip is missing in frame 5.
        // SLEAP's `.analysis` suffix is not part of the video's name.
        let s = strike(&sleap, "fish1-s2");
        assert_eq!(s["series"]["gape"]["values"][5], serde_json::Value::Null);
        // The same digitized strike in four files (tpsDig scaled to cm, DeepLabCut and SLEAP
        // in image coordinates, y down): the same angles and KTs.
        let fb = |s: &serde_json::Value, k: &str| s["four_bar"][k].as_f64().unwrap();
        for (a, b, same_ratio) in [
            (strike(&tps, "fish1_s1"), strike(&tidy, "fish1_s1"), true),
            (strike(&tidy, "fish1_s1"), d, true),
            // The jaw tip lost at the peak changes the lower-jaw angle's range, not the
            // four-bar (whose joints are all there).
            (strike(&tidy, "fish1_s2"), s, false),
        ] {
            for k in [
                "kt_range",
                "kt_slope",
                "model_kt",
                "opening_input_rotation_deg",
            ] {
                assert!(
                    (fb(a, k) - fb(b, k)).abs() < 1e-9,
                    "{k}: {} vs {}",
                    fb(a, k),
                    fb(b, k)
                );
            }
            let ratio = |s: &serde_json::Value| s["ratios"]["kt_in_vivo"].as_f64().unwrap();
            assert_eq!((ratio(a) - ratio(b)).abs() < 1e-9, same_ratio);
        }
        // Issue 22: with the jaw tip lost at frame 5 (the peak), the ratio takes both ranges
        // over the frames both angles have, as the tidy strike's angles without frame 5
        // give, and says so.
        let tidy2 = strike(&tidy, "fish1_s2");
        let range_without_5 = |name: &str| {
            let v: Vec<f64> = tidy2["series"][name]["values"]
                .as_array()
                .unwrap()
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != 5)
                .map(|(_, v)| v.as_f64().unwrap())
                .collect();
            v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
        };
        let want = range_without_5("maxilla_angle") / range_without_5("lower_jaw_angle");
        let got = s["ratios"]["kt_in_vivo"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-9 * want, "{got} {want}");
        assert_eq!(
            s["warnings"],
            serde_json::json!([
                "`kt_in_vivo` is taken over the frames where both `maxilla_angle` and `lower_jaw_angle` exist: frame(s) 5 have only one of them and are left out of both ranges"
            ])
        );
        assert_eq!(tidy2["warnings"], serde_json::json!([]));
        // tpsDig SCALE (cm per pixel) applies: lengths are a hundredth of the tidy pixels.
        let g = |s: &serde_json::Value| {
            s["four_bar"]["links"]["ground"]["length_mean"]
                .as_f64()
                .unwrap()
        };
        assert!((g(strike(&tps, "fish1_s1")) * 100.0 - g(strike(&tidy, "fish1_s1"))).abs() < 1e-6);
    }

    #[test]
    fn table_of_the_tidy_fixture() {
        assert_cmd_snapshot!(
            "kinematics_table",
            jawlink().args([
                "kinematics",
                "fixtures/kinematics/fish1-strikes.csv",
                "--scheme",
                SCHEME,
                "--units",
                "px"
            ])
        );
    }

    #[test]
    fn out_writes_tables_json_and_figures() {
        let dir = tempfile::tempdir().unwrap();
        let status = jawlink()
            .args([
                "kinematics",
                "fixtures/kinematics/fish1-strikes.csv",
                "--scheme",
                SCHEME,
                "--out",
            ])
            .arg(dir.path())
            .output()
            .unwrap()
            .status;
        assert_eq!(status.code(), Some(0));
        let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
        let frames = read("frames.csv");
        // 20 frames × (4 measurements + 3 rotations + 4 lengths), and the header.
        assert_eq!(frames.lines().count(), 20 * 11 + 1);
        // 2 strikes × (11 series + the ratio + kt_range, kt_slope, model_kt), and the header.
        let summary = read("summary.csv");
        assert_eq!(summary.lines().count(), 2 * (11 + 4) + 1);
        assert!(summary.starts_with(
            "file,strike,measurement,unit,first,min,max,range,peak_frame,frames,value\n"
        ));
        let strikes = read("strikes.csv");
        assert!(
            strikes.starts_with("file,strike,frames,first_frame,last_frame,kt_in_vivo,kt_range,")
        );
        assert_eq!(strikes.lines().count(), 3);
        let json: serde_json::Value = serde_json::from_str(&read("kinematics.json")).unwrap();
        assert_eq!(json["scheme"]["four_bar"]["kt_link"], "coupler");
        let figures: Vec<String> = std::fs::read_dir(dir.path().join("figures"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(figures.len(), 12, "{figures:?}");
        for f in &figures {
            let svg = std::fs::read_to_string(dir.path().join("figures").join(f)).unwrap();
            roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{f}: {e}"));
        }
        assert!(figures.contains(&"rotation-coupler-input.svg".to_owned()));
        assert!(
            !std::fs::read_dir(dir.path()).unwrap().any(|e| e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".tmp"))
        );
    }

    #[test]
    fn a_bad_strike_or_file_never_loses_the_others() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("bad.csv");
        let good =
            std::fs::read_to_string(root().join("fixtures/kinematics/fish1-strikes.csv")).unwrap();
        // Strike 2 loses its jaw tip entirely (a misspelt landmark); strike 1 stays.
        let bad_path = bad.to_str().unwrap();
        let renamed: String = good
            .lines()
            .map(|l| {
                if l.starts_with("fish1_s2") {
                    l.replace("lower_jaw_tip", "lower_jaw_tp")
                } else {
                    l.to_owned()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        std::fs::write(&bad, renamed).unwrap();
        let (code, json, stderr) = json_of(&[bad_path, "no-such-file.csv"], &[]);
        assert_eq!(code, Some(2), "{stderr}");
        assert_eq!(json["strikes"].as_array().unwrap().len(), 1);
        assert_eq!(json["strikes"][0]["strike"], "fish1_s1");
        assert!(
            stderr.contains("bad.csv:80: specimen `fish1_s2`"),
            "{stderr}"
        );
        assert!(stderr.contains("no landmark `lower_jaw_tip`"), "{stderr}");
        assert!(stderr.contains("did you mean `lower_jaw_tp`?"), "{stderr}");
        assert!(stderr.contains("no-such-file.csv"), "{stderr}");
        let (code, json, _) = json_of(&[bad_path], &[]);
        assert_eq!(code, Some(1));
        assert_eq!(json["errors"][0]["strike"], "fish1_s2");
        // A bad scheme is a usage error.
        let out = jawlink()
            .args([
                "kinematics",
                "fixtures/kinematics/fish1.tps",
                "--scheme",
                "fixtures/kinematics/fish1.tps",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
    }

    #[test]
    fn frames_per_strike_and_strike_tables_cut_files() {
        let dir = tempfile::tempdir().unwrap();
        let table = dir.path().join("strikes.csv");
        std::fs::write(
            &table,
            "file,strike,first_frame,last_frame\nfish1-s1-dlc.csv,opening,0,6\n",
        )
        .unwrap();
        let (code, json, _) = json_of(
            &["fixtures/kinematics/fish1-s1-dlc.csv"],
            &["--strike-table", table.to_str().unwrap()],
        );
        assert_eq!(code, Some(0));
        assert_eq!(json["strikes"][0]["strike"], "opening");
        assert_eq!(json["strikes"][0]["frames"].as_array().unwrap().len(), 7);
        let (_, json, _) = json_of(
            &["fixtures/kinematics/fish1.tps"],
            &["--frames-per-strike", "10"],
        );
        let ids: Vec<&str> = json["strikes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["strike"].as_str().unwrap())
            .collect();
        assert_eq!(ids, ["fish1-1", "fish1-2"]);
        assert_eq!(json["strikes"][1]["frames"][0], 11); // record numbers
        let (code, _, stderr) = json_of(
            &["fixtures/kinematics/fish1-strikes.csv"],
            &["--frames-per-strike", "3"],
        );
        assert_eq!(code, Some(2), "{stderr}");
    }

    const LABELLED: &str = "fixtures/kinematics/labeled-data/fish1_s1/CollectedData_jd.csv";
    const TANK: &str = "fixtures/kinematics/tank1DLC_resnet50_jawsDec17shuffle1_100000_el.csv";

    fn ids(json: &serde_json::Value) -> Vec<String> {
        json["strikes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["strike"].as_str().unwrap().to_owned())
            .collect()
    }

    #[test]
    fn deeplabcut_labelled_data_is_read_as_deeplabcut_writes_it() {
        // DeepLabCut >= 2.3: three index columns, pandas' index-name row, images shuffled.
        let (code, json, stderr) = json_of(&[LABELLED], &[]);
        assert_eq!(code, Some(0), "{stderr}");
        // Named after the video folder, the labeller kept as the scorer.
        assert_eq!(ids(&json), ["fish1_s1"]);
        let l = strike(&json, "fish1_s1");
        assert_eq!(l["scorer"], "jd");
        // No phantom frame: frame 0 is the first image, with every point.
        let frames: Vec<i64> = l["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_i64().unwrap())
            .collect();
        assert_eq!(frames, (0..=10).collect::<Vec<_>>());
        assert!(l["series"]["gape"]["values"][0].is_f64());
        assert_eq!(l["series"]["gape"]["frames"], 11);
        // Sorted, with one note (stderr and JSON).
        assert_eq!(stderr.matches("note: ").count(), 1, "{stderr}");
        assert!(
            stderr
                .contains("labelled images sorted by frame: frame 3 (line 10) came after frame 8"),
            "{stderr}"
        );
        assert_eq!(json["notes"][0]["file"], LABELLED);
        // The same points as the video analysis of the same strike: the same four-bar.
        let (_, dlc, _) = json_of(&["fixtures/kinematics/fish1-s1-dlc.csv"], &[]);
        let d = strike(&dlc, "fish1-s1-dlc");
        for k in ["kt_range", "kt_slope", "model_kt"] {
            let (a, b) = (
                l["four_bar"][k].as_f64().unwrap(),
                d["four_bar"][k].as_f64().unwrap(),
            );
            assert!((a - b).abs() < 1e-9, "{k}: {a} vs {b}");
        }
    }

    /// DeepLabCut's and SLEAP's `.h5` give exactly what their CSV export of the same data
    /// gives: the same JSON (strikes, frames, points, scores, every value), stderr and exit
    /// code, but for the file name.
    #[test]
    fn h5_exports_give_exactly_what_their_csv_gives() {
        for stem in [
            "fish1-s1-dlc",
            "tank1DLC_resnet50_jawsDec17shuffle1_100000_el",
            "fish1-s2.analysis",
            "tank2.analysis",
        ] {
            let csv = format!("fixtures/kinematics/{stem}.csv");
            let h5 = format!("fixtures/kinematics/{stem}.h5");
            let (code_csv, from_csv, err_csv) = json_of(&[&csv], &[]);
            let (code_h5, from_h5, err_h5) = json_of(&[&h5], &[]);
            assert_eq!(code_csv, Some(0), "{err_csv}");
            assert_eq!(code_h5, code_csv, "{stem}: {err_h5}");
            assert!(!from_csv["strikes"].as_array().unwrap().is_empty());
            let renamed = from_h5.to_string().replace(&h5, &csv);
            assert_eq!(renamed, from_csv.to_string(), "{stem}");
            assert_eq!(err_h5.replace(&h5, &csv), err_csv, "{stem}");
        }
        // The two tracks of the SLEAP file stay apart, the gap in `fish_b`'s occupancy is
        // two frames fewer.
        let (_, tank, _) = json_of(&["fixtures/kinematics/tank2.analysis.h5"], &[]);
        assert_eq!(ids(&tank), ["tank2:fish_a", "tank2:fish_b"]);
        let frames = |id: &str| strike(&tank, id)["frames"].as_array().unwrap().len();
        assert_eq!((frames("tank2:fish_a"), frames("tank2:fish_b")), (9, 7));
        // An h5 that is neither says how to export a CSV, naming the file.
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("video.h5");
        std::fs::write(&bad, b"not an HDF5 file").unwrap();
        let (code, _, stderr) = json_of(&[bad.to_str().unwrap()], &[]);
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains("video.h5"), "{stderr}");
        assert!(stderr.contains("save_as_csv=True"), "{stderr}");
        assert!(stderr.contains("sleap-convert --format"), "{stderr}");
    }

    #[test]
    fn multi_animal_files_keep_individuals_apart_with_short_names() {
        let (code, json, stderr) = json_of(&[TANK], &[]);
        assert_eq!(code, Some(0), "{stderr}");
        assert_eq!(ids(&json), ["tank1:fish_a", "tank1:fish_b"]);
        let b = strike(&json, "tank1:fish_b");
        assert_eq!(b["individual"], "fish_b");
        assert_eq!(b["scorer"], "DLC_resnet50_jawsDec17shuffle1_100000");
        // fish_b is fish_a moved: the same KT.
        let a = strike(&json, "tank1:fish_a");
        let kt = |s: &serde_json::Value| s["four_bar"]["kt_range"].as_f64().unwrap();
        assert!((kt(a) - kt(b)).abs() < 1e-9);
        // A strike table cuts every individual: `<strike>:<individual>`.
        let dir = tempfile::tempdir().unwrap();
        let table = dir.path().join("t.csv");
        std::fs::write(
            &table,
            "strike,first_frame,last_frame\nopening,0,5\nclosing,6,10\n",
        )
        .unwrap();
        let t = table.to_str().unwrap();
        let (code, json, _) = json_of(&[TANK], &["--strike-table", t]);
        assert_eq!(code, Some(0));
        assert_eq!(
            ids(&json),
            [
                "opening:fish_a",
                "closing:fish_a",
                "opening:fish_b",
                "closing:fish_b"
            ]
        );
        // strikes.csv keeps the individual and the scorer in columns of their own.
        let out = dir.path().join("out");
        let status = jawlink()
            .args([
                "kinematics",
                TANK,
                "--scheme",
                SCHEME,
                "--strike-table",
                t,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
            .status;
        assert_eq!(status.code(), Some(0));
        let strikes = std::fs::read_to_string(out.join("strikes.csv")).unwrap();
        let mut lines = strikes.lines();
        assert!(
            lines
                .next()
                .unwrap()
                .ends_with(",warnings,individual,scorer")
        );
        let row = lines.nth(2).unwrap();
        assert!(row.contains(",opening:fish_b,"), "{row}");
        assert!(
            row.ends_with(",fish_b,DLC_resnet50_jawsDec17shuffle1_100000"),
            "{row}"
        );
    }

    #[test]
    fn file_level_errors_are_reported_once() {
        let dir = tempfile::tempdir().unwrap();
        let table = dir.path().join("t.csv");
        std::fs::write(
            &table,
            "file,strike,first_frame,last_frame\nother.csv,s,0,5\n",
        )
        .unwrap();
        let (code, json, stderr) = json_of(&[TANK], &["--strike-table", table.to_str().unwrap()]);
        assert_eq!(code, Some(1), "{stderr}");
        // One diagnostic (miette draws each with `x`), one JSON error.
        assert_eq!(stderr.matches("  x ").count(), 1, "{stderr}");
        assert!(stderr.contains("no row of the strike"), "{stderr}");
        assert_eq!(json["errors"].as_array().unwrap().len(), 1);
        // A landmark the file's header lacks is a scheme error checked once against the
        // file (issue 21): one error for the file, exit 2, not one per individual.
        let text = std::fs::read_to_string(root().join(TANK)).unwrap();
        let renamed = dir
            .path()
            .join("tank2DLC_resnet50_jawsDec17shuffle1_100000.csv");
        std::fs::write(&renamed, text.replace("lower_jaw_tip", "lower_jaw_tp")).unwrap();
        let (code, json, stderr) = json_of(&[renamed.to_str().unwrap()], &[]);
        assert_eq!(code, Some(2), "{stderr}");
        assert_eq!(stderr.matches("  x ").count(), 1, "{stderr}");
        assert!(stderr.contains("did you mean `lower_jaw_tp`?"), "{stderr}");
        let errors = json["errors"].as_array().unwrap();
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0]["strike"], serde_json::Value::Null);
        assert_eq!(
            errors[0]["message"],
            "the scheme names landmark `lower_jaw_tip` (needed by `gape`) that no strike of this file has"
        );
        assert_eq!(errors[0]["line"], 5);
    }

    #[test]
    fn a_3d_file_is_refused_as_3d() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fish1DLC_3D.csv");
        std::fs::write(
            &path,
            "scorer,DLC_3D,DLC_3D,DLC_3D\nbodyparts,lower_jaw_tip,lower_jaw_tip,lower_jaw_tip\ncoords,x,y,z\n0,1.5,2.5,3.5\n",
        )
        .unwrap();
        let (code, _, stderr) = json_of(&[path.to_str().unwrap()], &[]);
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains("fish1DLC_3D.csv:3"), "{stderr}");
        assert!(stderr.contains("3-D is out of scope"), "{stderr}");
    }

    #[test]
    fn strike_windows_cut_a_recording_and_feed_back_as_a_strike_table() {
        // A continuous recording: strike 1 twice, frames 0-10 and 11-21.
        let dir = tempfile::tempdir().unwrap();
        let text =
            std::fs::read_to_string(root().join("fixtures/kinematics/fish1-s1-dlc.csv")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let mut rec = lines[..3].join("\n") + "\n";
        for (i, row) in lines[3..].iter().chain(&lines[3..]).enumerate() {
            let (_, rest) = row.split_once(',').unwrap();
            rec.push_str(&format!("{i},{rest}\n"));
        }
        let path = dir.path().join("fish1-rec.csv");
        std::fs::write(&path, rec).unwrap();
        let p = path.to_str().unwrap();
        let out = dir.path().join("out");
        let o = jawlink()
            .args(["kinematics", p, "--scheme", SCHEME, "--format", "json"])
            .args(["--windows-by", "gape", "--window-onset", "0.2", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(ids(&json), ["fish1-rec-1", "fish1-rec-2"]);
        let windows = std::fs::read_to_string(out.join("windows.csv")).unwrap();
        let rows: Vec<&str> = windows.lines().collect();
        assert_eq!(rows[0], "file,strike,first_frame,last_frame,individual");
        assert_eq!(rows.len(), 3, "{windows}");
        // Each window starts after its cycle's first (closed) frame and ends before the next.
        let cells: Vec<Vec<&str>> = rows[1..].iter().map(|r| r.split(',').collect()).collect();
        let frame = |r: usize, c: usize| cells[r][c].parse::<i64>().unwrap();
        assert!(frame(0, 2) > 0 && frame(0, 3) < 11, "{windows}");
        assert!(frame(1, 2) > 11 && frame(1, 3) <= 21, "{windows}");
        assert_eq!(frame(1, 2) - frame(0, 2), 11); // the same cycle, one recording later
        let w1 = &json["strikes"][0];
        assert_eq!(w1["frames"][0].as_i64(), Some(frame(0, 2)));
        // windows.csv is a strike table: fed back, the same strikes.
        let (code, again, _) = json_of(
            &[p],
            &["--strike-table", out.join("windows.csv").to_str().unwrap()],
        );
        assert_eq!(code, Some(0));
        assert_eq!(ids(&again), ids(&json));
        assert_eq!(again["strikes"][1]["frames"], json["strikes"][1]["frames"]);
        assert_eq!(
            again["strikes"][1]["four_bar"]["kt_range"],
            json["strikes"][1]["four_bar"]["kt_range"]
        );
        // An unknown measurement or a bad fraction is a usage error.
        let (code, _, stderr) = json_of(&[p], &["--windows-by", "gap"]);
        assert_eq!(code, Some(2));
        assert!(stderr.contains("did you mean `gape`?"), "{stderr}");
        let (code, _, _) = json_of(&[p], &["--windows-by", "gape", "--window-onset", "1.5"]);
        assert_eq!(code, Some(2));
    }

    #[test]
    fn strike_windows_keep_individuals_apart() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let o = jawlink()
            .args([
                "kinematics",
                TANK,
                "--scheme",
                SCHEME,
                "--windows-by",
                "input_rotation",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let windows = std::fs::read_to_string(out.join("windows.csv")).unwrap();
        let rows: Vec<&str> = windows.lines().skip(1).collect();
        assert_eq!(rows.len(), 2, "{windows}");
        assert!(
            rows[0].starts_with(&format!("{TANK},tank1-1,")),
            "{windows}"
        );
        assert!(
            rows[0].ends_with(",fish_a") && rows[1].ends_with(",fish_b"),
            "{windows}"
        );
        let strikes = std::fs::read_to_string(out.join("strikes.csv")).unwrap();
        assert!(strikes.contains(",tank1-1:fish_b,"), "{strikes}");
    }

    const LAB: &str = "fixtures/kinematics/lab-strikes.tps";
    const LAB_TABLE: &str = "fixtures/kinematics/lab-strikes-table.csv";
    const SPECIES: &str = r"^(?P<species>[A-Z][a-z]+_[a-z]+)_(?P<strike>.+)_[^_]*$";

    fn run_in(dir: &Path, args: &[&str]) -> std::process::Output {
        jawlink()
            .arg("kinematics")
            .args(args)
            .args(["--scheme", SCHEME, "--out"])
            .arg(dir)
            .output()
            .unwrap()
    }

    /// Issue 21: records `<strike>_1` ... `_9`, `_99` with a typo'd name in one strike group
    /// into strikes of ten frames numbered by record order, with warnings, never a split.
    #[test]
    fn strike_files_group_as_labs_name_them() {
        let (code, json, stderr) = json_of(&[LAB], &[]);
        assert_eq!(code, Some(0), "{stderr}");
        assert_eq!(
            ids(&json),
            [
                "Lepomis_gibbosus_LG01_12",
                "Lepomis_gibbosus_LG01_13",
                "Lepomis_macrochirus_LM02_23",
                "Lepomis_macrochirus_LM02_24"
            ]
        );
        for s in json["strikes"].as_array().unwrap() {
            assert_eq!(
                s["frames"],
                serde_json::json!([1, 2, 3, 4, 5, 6, 7, 8, 9, 10])
            );
            let w = s["warnings"][0].as_str().unwrap();
            assert!(w.contains("`99` (frame 10)"), "{w}");
        }
        let typo = strike(&json, "Lepomis_macrochirus_LM02_23");
        assert!(
            typo["warnings"][0]
                .as_str()
                .unwrap()
                .contains("`12tif` (frame 2)"),
            "{typo}"
        );
        assert!(typo["series"]["gape"]["range"].as_f64().unwrap() > 10.0);
        assert!(
            stderr.contains("warning: fixtures/kinematics/lab-strikes.tps: strike `Lepomis_macrochirus_LM02_23`: frame names out of step"),
            "{stderr}"
        );
        // The existing strike file keeps its frames 0 to 10 and needs no warning.
        let (_, tps, _) = json_of(&["fixtures/kinematics/fish1.tps"], &[]);
        let s1 = strike(&tps, "fish1_s1");
        assert_eq!(s1["frames"][0], 0);
        assert_eq!(s1["frames"][10], 10);
        assert_eq!(s1["warnings"], serde_json::json!([]));
    }

    /// A study's every strike has the gap: stderr says the first few, the outputs all.
    #[test]
    fn reading_warnings_of_a_study_are_said_a_few_times() {
        let dir = tempfile::tempdir().unwrap();
        let text = std::fs::read_to_string(root().join(LAB)).unwrap();
        let study = dir.path().join("study.tps");
        std::fs::write(
            &study,
            format!(
                "{text}{}",
                text.replace("_LG01_", "_LG09_").replace("_LM02_", "_LM08_")
            ),
        )
        .unwrap();
        let (code, json, stderr) = json_of(&[study.to_str().unwrap()], &[]);
        assert_eq!(code, Some(0), "{stderr}");
        assert_eq!(json["strikes"].as_array().unwrap().len(), 8);
        assert_eq!(
            stderr.matches("frame names out of step").count(),
            3,
            "{stderr}"
        );
        assert!(
            stderr.contains(": 5 more strikes with such warnings"),
            "{stderr}"
        );
        assert!(
            json["strikes"]
                .as_array()
                .unwrap()
                .iter()
                .all(|s| s["warnings"][0].as_str().unwrap().contains("out of step"))
        );
    }

    /// A pattern's `species` group is a column of every output; `--by species` summarizes.
    #[test]
    fn pattern_groups_are_columns_and_by_summarizes_them() {
        let dir = tempfile::tempdir().unwrap();
        let out = run_in(
            dir.path(),
            &[
                LAB,
                "--strike-pattern",
                SPECIES,
                "--by",
                "species",
                "-f",
                "csv",
            ],
        );
        assert_eq!(out.status.code(), Some(0));
        let stdout = String::from_utf8(out.stdout).unwrap();
        let mut lines = stdout.lines();
        assert_eq!(lines.next(), Some("species,measurement,n,mean,sd"));
        let read = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap();
        assert_eq!(read("groups.csv"), stdout);
        let row = |species: &str, m: &str| -> Vec<String> {
            stdout
                .lines()
                .find(|l| l.starts_with(&format!("{species},{m},")))
                .unwrap_or_else(|| panic!("no {species} {m} in {stdout}"))
                .split(',')
                .map(str::to_owned)
                .collect()
        };
        // Two strikes each; the mean is the strikes' own values' mean.
        let json: serde_json::Value = serde_json::from_str(&read("kinematics.json")).unwrap();
        let kt = |id: &str| strike(&json, id)["ratios"]["kt_in_vivo"].as_f64().unwrap();
        let r = row("Lepomis_macrochirus", "kt_in_vivo");
        assert_eq!(r[2], "2");
        let mean: f64 = r[3].parse().unwrap();
        assert!(
            (mean - (kt("LM02_23") + kt("LM02_24")) / 2.0).abs() < 1e-12,
            "{r:?}"
        );
        let sd: f64 = r[4].parse().unwrap();
        assert!((sd - (kt("LM02_23") - kt("LM02_24")).abs() / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(row("Lepomis_gibbosus", "lower_jaw_angle_range")[2], "2");
        assert_eq!(strike(&json, "LG01_12")["species"], "Lepomis_gibbosus");
        assert_eq!(json["by"], serde_json::json!(["species"]));
        assert_eq!(
            json["groups"].as_array().unwrap().len(),
            stdout.lines().count() - 1
        );
        // The column in every table.
        for (name, header_end) in [
            ("frames.csv", ",value,species"),
            ("summary.csv", ",frames,value,species"),
            ("strikes.csv", ",individual,scorer,species"),
        ] {
            let t = read(name);
            let header = t.lines().next().unwrap();
            assert!(header.ends_with(header_end), "{name}: {header}");
            assert!(
                t.lines().nth(1).unwrap().ends_with(",Lepomis_gibbosus"),
                "{name}"
            );
        }
        // An `individual` group fills the `individual` column.
        let (_, json, _) = json_of(
            &[LAB],
            &[
                "--strike-pattern",
                r"^(?P<species>[A-Z][a-z]+_[a-z]+)_(?P<individual>[^_]+)_(?P<strike>[^_]+)_[^_]*$",
            ],
        );
        assert_eq!(strike(&json, "23")["individual"], "LM02");
        assert_eq!(strike(&json, "23")["species"], "Lepomis_macrochirus");
        // Groups by table: text with the group's own name.
        let out = jawlink()
            .args([
                "kinematics",
                LAB,
                "--scheme",
                SCHEME,
                "--strike-pattern",
                SPECIES,
                "--by",
                "species",
            ])
            .output()
            .unwrap();
        let table = String::from_utf8(out.stdout).unwrap();
        assert!(table.starts_with("species  "), "{table}");
        assert!(table.contains("kt_in_vivo"), "{table}");
    }

    /// The docs' example: the bundled lab strike file by species from its strike table.
    #[test]
    fn groups_table_of_the_lab_strikes() {
        insta::assert_snapshot!(
            "kinematics_lab_strikes_by_species",
            rounded_output(jawlink().args([
                "kinematics",
                LAB,
                "--scheme",
                SCHEME,
                "--strike-table",
                LAB_TABLE,
                "--by",
                "species",
                "--units",
                "cm",
                "-f",
                "csv",
            ]))
        );
    }

    #[test]
    fn groups_and_by_are_checked_before_reading() {
        for (extra, says) in [
            (
                vec!["--by", "species"],
                "`species` is not a group of the strikes",
            ),
            (
                vec!["--strike-pattern", SPECIES, "--by", "specie"],
                "did you mean `species`?",
            ),
            (
                vec!["--strike-pattern", r"^(?P<unit>x)?(?P<strike>.*)_\d+$"],
                "the group `unit` would take the name of an output column",
            ),
            (
                vec![
                    "--strike-pattern",
                    r"^(?P<kt_in_vivo>x)?(?P<strike>.*)_\d+$",
                ],
                "the group `kt_in_vivo`",
            ),
        ] {
            let (code, _, stderr) = json_of(&[LAB], &extra);
            assert_eq!(code, Some(2), "{extra:?}: {stderr}");
            assert!(stderr.contains(says), "{extra:?}: {stderr}");
        }
    }

    /// A strike table gives each strike its species and scale (pixels per unit) by name.
    #[test]
    fn a_strike_table_gives_species_and_scale_by_strike_name() {
        let (code, plain, _) = json_of(&[LAB], &[]);
        assert_eq!(code, Some(0));
        let (code, json, stderr) =
            json_of(&[LAB], &["--strike-table", LAB_TABLE, "--by", "species"]);
        assert_eq!(code, Some(0), "{stderr}");
        let id = "Lepomis_gibbosus_LG01_12";
        let gape =
            |j: &serde_json::Value| strike(j, id)["series"]["gape"]["range"].as_f64().unwrap();
        assert!((gape(&plain) / 100.0 - gape(&json)).abs() < 1e-12);
        let angle = |j: &serde_json::Value| {
            strike(j, id)["series"]["lower_jaw_angle"]["range"]
                .as_f64()
                .unwrap()
        };
        assert!((angle(&plain) - angle(&json)).abs() < 1e-9);
        assert_eq!(strike(&json, id)["species"], "Lepomis gibbosus");
        assert_eq!(json["groups"][0]["species"], "Lepomis gibbosus");
        assert_eq!(json["groups"][0]["measurement"], "gape_range");
        // A strike the table does not name is said; a scale on SCALE= data fails the strike.
        let dir = tempfile::tempdir().unwrap();
        let table = dir.path().join("t.csv");
        std::fs::write(&table, "strike,species,scale\nLepomis_gibbosus_LG01_12,Lepomis gibbosus,100\nfish1_s1,Cheilinus,100\n").unwrap();
        let (_, json, _) = json_of(&[LAB], &["--strike-table", table.to_str().unwrap()]);
        let w = &strike(&json, "Lepomis_gibbosus_LG01_13")["warnings"];
        assert!(
            w.to_string()
                .contains("the strike table has no row for strike"),
            "{w}"
        );
        let (code, json, stderr) = json_of(
            &["fixtures/kinematics/fish1.tps"],
            &["--strike-table", table.to_str().unwrap()],
        );
        assert_eq!(code, Some(1), "{stderr}");
        assert!(stderr.contains("already carry `SCALE=`"), "{stderr}");
        assert_eq!(json["errors"][0]["strike"], "fish1_s1");
        assert_eq!(strike(&json, "fish1_s2")["frames"][0], 0);
    }

    /// A scheme error met by every strike is one error for the file (exit 2).
    #[test]
    fn a_scheme_error_is_one_error_for_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let scheme = std::fs::read_to_string(root().join(SCHEME)).unwrap();
        let typo = dir.path().join("typo.toml");
        std::fs::write(
            &typo,
            scheme.replace("premaxilla_tip\", \"lower", "premaxila_tip\", \"lower"),
        )
        .unwrap();
        let extra = dir.path().join("extra.toml");
        std::fs::write(
            &extra,
            scheme.replace(
                "\"neurocranium_dorsal\",\n]",
                "\"neurocranium_dorsal\",\n    \"eye\",\n]",
            ),
        )
        .unwrap();
        for (path, says) in [
            (
                &typo,
                "the scheme names landmark `premaxila_tip` (needed by `gape`) that no strike of this file has",
            ),
            (
                &extra,
                "the scheme's `landmarks` names 8 points, but every record has 7 points",
            ),
        ] {
            let out = jawlink()
                .args(["kinematics", LAB, "--scheme"])
                .arg(path)
                .args(["-f", "json"])
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{stderr}");
            assert_eq!(stderr.matches("  x ").count(), 1, "{stderr}");
            assert!(stderr.contains("lab-strikes.tps:1"), "{stderr}");
            let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(json["errors"].as_array().unwrap().len(), 1);
            assert_eq!(json["errors"][0]["message"], says);
        }
    }

    /// `-f csv` carries the ratios (in-vivo KT) and the four-bar's KTs.
    #[test]
    fn csv_output_includes_the_ratios() {
        let (_, json, _) = json_of(&["fixtures/kinematics/fish1.tps"], &[]);
        let out = jawlink()
            .args([
                "kinematics",
                "fixtures/kinematics/fish1.tps",
                "--scheme",
                SCHEME,
                "-f",
                "csv",
            ])
            .output()
            .unwrap();
        let csv = String::from_utf8(out.stdout).unwrap();
        for (key, want) in [
            (
                "kt_in_vivo",
                strike(&json, "fish1_s1")["ratios"]["kt_in_vivo"].as_f64(),
            ),
            (
                "kt_range",
                strike(&json, "fish1_s1")["four_bar"]["kt_range"].as_f64(),
            ),
            (
                "model_kt",
                strike(&json, "fish1_s1")["four_bar"]["model_kt"].as_f64(),
            ),
        ] {
            let row = csv
                .lines()
                .find(|l| l.contains(&format!(",fish1_s1,{key},")))
                .unwrap_or_else(|| panic!("no {key} in {csv}"));
            let cells: Vec<&str> = row.split(',').collect();
            assert_eq!(cells[3], "ratio", "{row}");
            let got: f64 = cells[10].parse().unwrap();
            assert!((got - want.unwrap()).abs() < 1e-12, "{row}");
        }
    }

    /// Reads any bytes as a frame file and measures what comes out: must never panic.
    fn frames_anything(name: &str, text: &[u8]) {
        use formats::frames::{self, FrameOptions, scheme};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let src = std::fs::read_to_string(root().join(SCHEME)).unwrap();
        let input = scheme::parse(&formats::set::SourceFile::with_text("s.toml", src)).unwrap();
        let opts = FrameOptions {
            tps_landmarks: input.tps_landmarks.clone(),
            ..FrameOptions::default()
        };
        if let Ok(file) = frames::read(path.to_str().unwrap(), &opts) {
            for s in file.strikes.into_iter().flatten() {
                let _ = ::kinematics::measure(&input.scheme, &s.strike);
            }
        }
    }

    fn frame_lines(kind: &'static str) -> impl Strategy<Value = String> {
        let words: Vec<&'static str> = match kind {
            "dlc" => vec![
                "scorer,n,n,n,n,n,n\n",
                "individuals,a,a,b,b,single,single\n",
                "bodyparts,quadrate_articular,quadrate_articular,lower_jaw_tip,lower_jaw_tip,x,x\n",
                "coords,x,y,likelihood,x,y,likelihood\n",
                "coords,x,y\n",
                "0,1,2,0.9,3,4,0.1\n",
                "labeled-data/v/img01.png,1,2,nan,,4,1\n",
                "7,-1e308,1e308,0.99,inf,2,0.7\n",
                ",,,\n",
            ],
            "sleap" => vec![
                "track,frame_idx,instance.score,lower_jaw_tip.x,lower_jaw_tip.y,lower_jaw_tip.score,premaxilla_tip.x\n",
                "frame_idx,premaxilla_tip.x,premaxilla_tip.y\n",
                ",0,nan,1,2,,3\n",
                "t,1,0.5,nan,nan,0.1,2\n",
                "t,1,0.5,1,1,9,2\n",
                ",x,1,1\n",
            ],
            "tidy" => vec![
                "strike,frame,landmark,x,y\n",
                "a,0,lower_jaw_tip,1,2\n",
                "a,1,premaxilla_tip,1e308,-1e308\n",
                "a,1,premaxilla_tip,,\n",
                "b,0,quadrate_articular,0,0\n",
                "a,-3,lower_jaw_tip,0,0\n",
                "b,x,q,1,1\n",
            ],
            _ => vec![
                "LM=7\n",
                "LM=2\n",
                "1 2\n",
                "-3 4\n",
                "1e308 1e308\n",
                "IMAGE=f_s1_0001.jpg\n",
                "IMAGE=f_s1_0002.jpg\n",
                "IMAGE=x\n",
                "ID=3\n",
                "SCALE=0.5\n",
                "SCALE=0\n",
                "CURVES=1\n",
                "POINTS=2\n",
            ],
        };
        proptest::collection::vec(proptest::sample::select(words), 0..40).prop_map(|v| v.concat())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 100, ..ProptestConfig::default() })]

        #[test]
        fn frame_readers_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            frames_anything("x.csv", &bytes);
            frames_anything("x.tps", &bytes);
        }

        #[test]
        fn structured_frame_files_never_panic(
            dlc in frame_lines("dlc"), sleap in frame_lines("sleap"),
            tidy in frame_lines("tidy"), tps in frame_lines("tps"),
        ) {
            frames_anything("d.csv", dlc.as_bytes());
            frames_anything("s.csv", sleap.as_bytes());
            frames_anything("t.csv", tidy.as_bytes());
            frames_anything("f.tps", tps.as_bytes());
        }
    }
}

#[test]
fn a_caliper_table_longer_than_several_chunks_keeps_its_order_and_duplicates() {
    // The pipeline reads and simulates 1,024 specimens at a time: rows stay in input order
    // across chunks, and an id repeated in a later chunk is still caught.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("calipers.csv");
    let mut csv = String::from(
        "specimen,suspensorium_length,opercle_length,interopercle_length,lower_jaw_length,input_angle_deg\n",
    );
    let n = 2_500;
    for i in 1..=n {
        // The last row repeats the first id, two chunks later.
        let id = if i == n { 1 } else { i };
        let opercle = 0.9 + 0.0001 * f64::from(i % 97);
        csv.push_str(&format!("{id},1.76,{opercle:.4},1.17,0.21,43.4\n"));
    }
    std::fs::write(&path, csv).unwrap();
    let out = jawlink()
        .args(["run", "-m", "opercular", "--format", "csv"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "the duplicate fails the run");
    let stdout = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<&str>> = stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), n as usize);
    for (i, row) in rows.iter().enumerate().take(n as usize - 1) {
        assert_eq!(row[1], (i + 1).to_string(), "row {i} out of order");
        assert!(row.contains(&"ok"), "{row:?}");
    }
    let last = &rows[n as usize - 1];
    assert_eq!(last[1], "1");
    assert!(last.contains(&"failed"), "{last:?}");
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("duplicate specimen id `1`"), "{stderr}");
    assert!(
        stderr.contains(&format!("calipers.csv:{}", n + 1)),
        "{stderr}"
    );
}

#[test]
fn a_tables_later_rows_resolve_their_columns_as_its_first_does() {
    // Rows after the first reuse the header's resolution (anatomical aliases, engineering
    // names, a set parameter given per row): each must give what it gives alone.
    let dir = tempfile::tempdir().unwrap();
    let header = "specimen,suspensorium_length,opercle_length,coupler_length,lower_jaw_length,input_angle_deg,input_rotation_deg\n";
    let rows = [
        "a,1.76,0.91,1.17,0.21,43.4,5\n",
        "b,1.70,0.95,1.20,0.22,41.0,8\n",
        "c,1.78,0.90,1.15,0.21,43.0,3\n",
    ];
    let run = |name: &str, body: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, format!("{header}{body}")).unwrap();
        let out = jawlink()
            .args(["run", "-m", "opercular", "--format", "csv"])
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8(out.stdout).unwrap();
        // Without the set column, which names the file.
        stdout
            .lines()
            .skip(1)
            .map(|l| l.split_once(',').unwrap().1.to_owned())
            .collect::<Vec<_>>()
    };
    let together = run("all.csv", &rows.concat());
    assert_eq!(together.len(), 3);
    for (i, row) in rows.iter().enumerate() {
        let alone = run(&format!("row{i}.csv"), row);
        assert_eq!(alone, [together[i].clone()], "row {i}");
    }
    assert_ne!(together[0], together[1]);
}
