//! A study as the lab keeps it (issue 21, capabilities 1-3): wide landmark tables, the map's
//! `[input]` table, parameter tables with the literature's headers.

use std::collections::BTreeMap;

use super::csv_rows as table;
use super::{jawlink, root};

const WIDE: &str = "fixtures/csv/stickleback-lateral-25.csv";
const WIDE_MAP: &str = "fixtures/maps/stickleback-lateral-25.toml";
const CALIPERS: &str = "fixtures/csv/opercular-calipers-literature.csv";
const CALIPERS_MAP: &str = "fixtures/maps/opercular-calipers-literature.toml";

/// Exit code, stdout and stderr (miette's wrapping undone) of a command.
fn run(cmd: &mut std::process::Command) -> (Option<i32>, String, String) {
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let joined = regex::Regex::new(r"\n\s*\|\s?")
        .unwrap()
        .replace_all(&stderr, " ");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        joined.split_whitespace().collect::<Vec<_>>().join(" "),
    )
}

/// The row of `specimen` and `mechanism`.
fn row<'a>(
    rows: &'a [BTreeMap<String, String>],
    specimen: &str,
    mechanism: &str,
) -> &'a BTreeMap<String, String> {
    rows.iter()
        .find(|r| r["specimen"] == specimen && r["mechanism"] == mechanism)
        .unwrap_or_else(|| panic!("no row {specimen} {mechanism}"))
}

fn number(r: &BTreeMap<String, String>, key: &str) -> f64 {
    r[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = `{}`", r[key]))
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn the_bundled_wide_table_runs_every_mapped_mechanism_in_mm_with_its_lakes() {
    let (code, stdout, stderr) =
        run(jawlink().args(["run", WIDE, "--map", WIDE_MAP, "--format", "csv"]));
    // FE-0209's landmark 10 is not digitized: its opercular four-bar alone fails.
    assert_eq!(code, Some(1), "{stderr}");
    let rows = table(&stdout);
    assert_eq!(rows.len(), 8 * 4);
    let failed: Vec<(&str, &str)> = rows
        .iter()
        .filter(|r| r["status"] != "ok")
        .map(|r| (r["specimen"].as_str(), r["mechanism"].as_str()))
        .collect();
    assert_eq!(failed, [("FE-0209", "opercular")]);
    assert!(
        stderr.contains("specimen `FE-0209`") && stderr.contains("opercle_interopercle"),
        "{stderr}"
    );
    for r in &rows {
        assert_eq!(r["units"], "mm");
        assert!(["Mývatn", "Thingvallavatn", "Hredavatn"].contains(&r["Lake"].as_str()));
        assert!(r.contains_key("Quality") && r.contains_key("V2"));
    }
    // Lengths in mm: the jaw's out-lever of a fish of ~10 px/mm is tens of mm, not hundreds
    // of pixels.
    let oral = row(&rows, "FE-0101", "oral");
    let kt = number(oral, "kt");
    assert!((0.9..1.4).contains(&kt), "{kt}");
    let opercular = row(&rows, "FE-0101", "opercular");
    assert!((4.0..7.0).contains(&number(opercular, "kt")));
}

#[test]
fn the_bundled_wide_table_table_output() {
    insta::with_settings!({snapshot_path => "../snapshots"}, {
        insta::assert_snapshot!(super::rounded_output(jawlink().args([
            "run", WIDE, "--map", WIDE_MAP, "-m", "oral"
        ])));
    });
}

/// The wide fixture rewritten as a tpsDig file of the same photos: y up (the photo's height
/// minus the row), `SCALE=` in mm per pixel, the map without `[input]`.
fn same_photos_as_tps(dir: &tempfile::TempDir) -> (String, String) {
    let text = std::fs::read_to_string(root().join(WIDE)).unwrap();
    let rows = table(
        &text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n"),
    );
    let mut tps = String::new();
    for r in &rows {
        tps.push_str("LM=25\n");
        for n in 1..=25 {
            let (x, y) = (&r[&format!("{n}_x")], &r[&format!("{n}_y")]);
            if x.is_empty() {
                // Far from the head: a mechanism mapping it fails as in the wide table.
                tps.push_str("-1 -1\n");
            } else {
                let y: f64 = y.parse().unwrap();
                tps.push_str(&format!("{x} {}\n", 1200.0 - y));
            }
        }
        let ppmm: f64 = r["V2"].parse().unwrap();
        tps.push_str(&format!("ID={}\nSCALE={}\n", r["FishEc"], 1.0 / ppmm));
    }
    let map = std::fs::read_to_string(root().join(WIDE_MAP)).unwrap();
    let map = regex::Regex::new(r"(?ms)^\[input\].*?\n\n")
        .unwrap()
        .replace(&map, "");
    (write(dir, "photos.tps", &tps), write(dir, "map.toml", &map))
}

#[test]
fn a_y_down_table_gives_the_signed_angles_and_kt_of_the_same_photos_in_y_up() {
    let dir = tempfile::tempdir().unwrap();
    let (tps, map) = same_photos_as_tps(&dir);
    let (_, wide, e1) = run(jawlink().args(["run", WIDE, "--map", WIDE_MAP, "-f", "csv"]));
    let (_, up, e2) = run(jawlink().args([
        "run",
        &tps,
        "--map",
        &map,
        "--units",
        "mm",
        "--negative-missing",
        "-f",
        "csv",
    ]));
    let (wide, up) = (table(&wide), table(&up));
    assert_eq!(wide.len(), up.len(), "{e1}\n{e2}");
    let mut compared = 0;
    for (a, b) in wide.iter().zip(&up) {
        assert_eq!(a["specimen"], b["specimen"]);
        assert_eq!(a["status"], b["status"]);
        for (key, va) in a {
            let (Ok(x), Some(Ok(y))) = (va.parse::<f64>(), b.get(key).map(|v| v.parse::<f64>()))
            else {
                continue;
            };
            if ["V1", "V2"].contains(&key.as_str()) {
                continue;
            }
            assert!(
                (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                "{} {} {key}: {x} (y down) vs {y} (y up)",
                a["specimen"],
                a["mechanism"]
            );
            compared += 1;
        }
    }
    assert!(compared > 300, "{compared}");
    // The mechanisms measure rotations in each linkage's opening sense, so a mirror image
    // has the same summary; the orientation of every link is what y = "down" must get
    // right: `check`'s link angles (counterclockwise from +x) are those of the tpsDig file.
    let links = |args: &[&str]| -> Vec<String> {
        let (_, out, err) = run(jawlink().arg("check").args(args));
        let rows: Vec<String> = out
            .lines()
            .filter(|l| l.starts_with("  ") && !l.contains("angle_deg"))
            .map(str::to_owned)
            .collect();
        assert!(rows.len() > 100, "{err}");
        rows
    };
    let down = links(&[WIDE, "--map", WIDE_MAP]);
    let tpsdig = links(&[&tps, "--map", &map, "--units", "mm", "--negative-missing"]);
    assert_eq!(down, tpsdig);
    // Read as y up, the same file is the mirror image: every link angle changes sign.
    let up_map = std::fs::read_to_string(root().join(WIDE_MAP))
        .unwrap()
        .replace("y = \"down\"", "y = \"up\"");
    let up_map = write(&dir, "up.toml", &up_map);
    let mirrored = links(&[WIDE, "--map", &up_map]);
    assert_eq!(mirrored.len(), down.len());
    assert_ne!(mirrored, down);
    let angle = |row: &str| -> f64 { row.split_whitespace().last().unwrap().parse().unwrap() };
    for (a, b) in down.iter().zip(&mirrored) {
        let (a, b) = (angle(a), angle(b));
        assert!(
            (a + b).abs() < 0.011 || (a.abs() - 180.0).abs() < 0.011,
            "{a} {b}"
        );
    }
}

#[test]
fn every_wide_layout_reads_without_a_map_by_the_mechanism_s_numbers() {
    // The four oral landmarks of fixtures/specimens/oral-cheilinus-chlorourus.toml's first
    // fish, in several layouts.
    let pts = [[5.8, 2.4], [4.6, 2.64], [4.12, 3.0], [5.2, 3.48]];
    let dir = tempfile::tempdir().unwrap();
    let mut kts = Vec::new();
    for layout in ["{n}_x", "x{n}", "X{n}", "LM{n}_x", "{n}.X"] {
        let name = |n: usize, axis: &str| {
            let upper = layout.contains('X');
            let a = if upper {
                axis.to_uppercase()
            } else {
                axis.to_owned()
            };
            layout
                .replace("{n}", &n.to_string())
                .replace(['x', 'X'], &a)
        };
        let mut header = vec!["specimen".to_owned(), "site".to_owned()];
        let mut cells = vec!["f1".to_owned(), "reef".to_owned()];
        for (i, [x, y]) in pts.iter().enumerate() {
            header.push(name(i + 1, "x"));
            header.push(name(i + 1, "y"));
            cells.push(x.to_string());
            cells.push(y.to_string());
        }
        let path = write(
            &dir,
            &format!("w{}.csv", kts.len()),
            &format!("{}\n{}\n", header.join(","), cells.join(",")),
        );
        let (code, out, err) = run(jawlink().args(["run", &path, "-m", "oral", "-f", "csv"]));
        assert_eq!(code, Some(0), "{layout}: {err}");
        let rows = table(&out);
        assert_eq!(rows[0]["site"], "reef");
        kts.push(number(&rows[0], "kt"));
    }
    assert!(kts.iter().all(|k| *k == kts[0] && *k > 0.1), "{kts:?}");
}

#[test]
fn a_half_pair_a_gap_or_an_ambiguous_header_is_one_error_naming_the_columns() {
    let dir = tempfile::tempdir().unwrap();
    for (header, wanted) in [
        (
            "specimen,1_x,1_y,2_x,2_y,3_x,4_x,4_y",
            "`3_x` (no y column for landmark 3)",
        ),
        (
            "specimen,1_x,1_y,2_x,2_y,4_x,4_y,5_x,5_y",
            "jump from 2 (`2_x`, `2_y`) to 4 (`4_x`, `4_y`): landmark 3 has no columns",
        ),
        (
            "specimen,1_x,1_y,X1,Y1",
            "columns `1_x` and `X1` are both the x of landmark 1",
        ),
    ] {
        let cells = vec!["1"; header.split(',').count()].join(",");
        let path = write(&dir, "t.csv", &format!("{header}\n{cells}\n{cells}\n"));
        let (code, _, err) = run(jawlink().args(["run", &path, "-m", "oral"]));
        assert_eq!(code, Some(2), "{header}: {err}");
        assert!(err.contains(wanted), "{header}: {err}");
        assert_eq!(err.matches("t.csv").count(), 1, "one error: {err}");
    }
}

#[test]
fn a_wide_table_without_its_id_column_says_how_to_declare_it() {
    let (code, _, err) = run(jawlink().args(["run", WIDE, "-m", "oral"]));
    assert_eq!(code, Some(2));
    assert!(
        err.contains("no `specimen` column") && err.contains("specimen = \"FishEc\""),
        "{err}"
    );
}

#[test]
fn input_errors_name_the_map_and_what_to_write() {
    let dir = tempfile::tempdir().unwrap();
    let map = std::fs::read_to_string(root().join(WIDE_MAP)).unwrap();
    let cases = [
        (
            map.replace("scale = \"V2\"", "scale = \"V3\""),
            "says `scale` is column `V3`, which this file lacks",
            "The header has `FishEc`, `Lake`, `Quality`, `V1`, `V2` and 50 coordinate columns",
        ),
        (
            map.replace("scale = \"V2\"", "")
                .replace("scale_is = \"pixels_per_unit\"", ""),
            "the coordinates are image pixels (`y = \"down\"`) and no `scale` converts them to `mm`",
            "drop the unit",
        ),
        (
            map.replace("scale_is = \"pixels_per_unit\"", ""),
            "[input] `scale` needs `scale_is`",
            "units_per_pixel",
        ),
        (
            map.replace("y = \"down\"", "y = \"downwards\""),
            "[input] `y` is `downwards`",
            "image rows",
        ),
        (
            map.replace("units = \"mm\"", "unit = \"mm\""),
            "unknown key `unit` in [input]",
            "did you mean `units`?",
        ),
    ];
    for (text, message, help) in cases {
        let path = write(&dir, "map.toml", &text);
        let (code, out, err) = run(jawlink().args(["run", WIDE, "--map", &path]));
        assert_eq!(code, Some(2), "{message}: {err}");
        assert!(out.is_empty());
        assert!(err.contains(message), "{message}: {err}");
        assert!(err.contains(help), "{help}: {err}");
        assert!(err.contains("map.toml"), "{err}");
    }
}

#[test]
fn a_bad_scale_cell_fails_its_specimen_only() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join(WIDE))
        .unwrap()
        .replacen(",95.8,9.577,", ",95.8,,", 1)
        .replacen(",121.1,12.106,", ",121.1,-3,", 1);
    let path = write(&dir, "wide.csv", &text);
    let (code, out, err) =
        run(jawlink().args(["run", &path, "--map", WIDE_MAP, "-m", "oral", "-f", "csv"]));
    assert_eq!(code, Some(1));
    assert!(
        err.contains("wide.csv:7: specimen `FE-0101`: the scale column `V2` is empty"),
        "{err}"
    );
    assert!(
        err.contains(
            "specimen `FE-0102`: the scale column `V2` is -3: a scale must be a positive number"
        ),
        "{err}"
    );
    let rows = table(&out);
    let ok = rows.iter().filter(|r| r["status"] == "ok").count();
    assert_eq!((rows.len(), ok), (8, 6));
}

#[test]
fn the_literature_s_caliper_header_runs_through_its_map() {
    let (code, stdout, stderr) = run(jawlink().args([
        "run",
        CALIPERS,
        "-m",
        "opercular",
        "--map",
        CALIPERS_MAP,
        "-f",
        "csv",
    ]));
    assert_eq!(code, Some(0), "{stderr}");
    let rows = table(&stdout);
    assert_eq!(rows.len(), 5);
    let t = row(&rows, "T17-test", "opercular");
    // Thompson et al. 2017's test example: KT 6.15.
    assert!((number(t, "kt") - 6.1512).abs() < 5e-5, "{}", t["kt"]);
    assert_eq!(t["Site"], "Thompson 2017");
    assert_eq!(t["units"], "mm");
    // No role-name warning: the map gives anatomical names.
    assert!(!stderr.contains("engineering roles"), "{stderr}");
}

#[test]
fn role_word_columns_stop_the_run_with_the_input_columns_to_write() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join(CALIPERS))
        .unwrap()
        .replace("FishEc,Site", "specimen,Site");
    let path = write(&dir, "calipers.csv", &text);
    let (code, out, err) = run(jawlink().args(["run", &path, "-m", "opercular"]));
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty());
    // At the header's line, after the file's five comment lines.
    assert!(
        err.contains(
            "calipers.csv:6: columns `Fixed`, `Input`, `Coupler`, `Output` name links by role"
        ),
        "{err}"
    );
    for line in [
        "suspensorium_length = \"Fixed\"",
        "opercle_length = \"Input\"",
        "interopercle_length = \"Coupler\"",
        "lower_jaw_length = \"Output\"",
    ] {
        assert!(err.contains(line), "{line}: {err}");
    }
    assert!(!err.contains("missing"), "no per-specimen errors: {err}");
    // The oral jaw's roles are other links.
    let (_, _, err) = run(jawlink().args(["run", &path, "-m", "oral"]));
    assert!(err.contains("lower_jaw_length = \"Input\""), "{err}");
}

#[test]
fn parameter_columns_match_their_key_or_anatomical_name_in_any_case() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        &dir,
        "c.csv",
        "Specimen,Suspensorium_Length,OPERCLE_LENGTH,Interopercle_Length,lower_jaw_length,Diagonal\n\
         t,7.309,4.7918,6.91,0.895,7.2\n",
    );
    let (code, out, err) = run(jawlink().args(["run", &path, "-m", "opercular", "-f", "csv"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("did you mean"), "{err}");
    let rows = table(&out);
    assert!((number(&rows[0], "kt") - 6.1512).abs() < 5e-5);
}

#[test]
fn a_map_with_only_input_declares_the_columns_of_a_parameter_table() {
    let dir = tempfile::tempdir().unwrap();
    let map = write(
        &dir,
        "m.toml",
        "[input]\nspecimen = \"FishEc\"\nspecies = \"Taxon\"\n[input.columns]\nsuspensorium_length = \"Fixed\"\nopercle_length = \"In\"\ninteropercle_length = \"Coupler\"\nlower_jaw_length = \"Out\"\n",
    );
    let table_path = write(
        &dir,
        "c.csv",
        "FishEc,Taxon,Fixed,In,Coupler,Out,Diagonal\nt,Gasterosteus aculeatus,7.309,4.7918,6.91,0.895,7.2\n",
    );
    let (code, out, err) = run(jawlink().args([
        "run",
        &table_path,
        "-m",
        "opercular",
        "--map",
        &map,
        "-f",
        "csv",
    ]));
    assert_eq!(code, Some(0), "{err}");
    let rows = table(&out);
    assert_eq!(rows[0]["species"], "Gasterosteus aculeatus");
    assert!((number(&rows[0], "kt") - 6.1512).abs() < 5e-5);
    // A declared column the file lacks, and a parameter the mechanism lacks.
    let bad = write(
        &dir,
        "bad.toml",
        "[input]\nspecimen = \"FishEc\"\n[input.columns]\nsuspensorium_length = \"Fix\"\n",
    );
    let (code, _, err) =
        run(jawlink().args(["run", &table_path, "-m", "opercular", "--map", &bad]));
    assert_eq!(code, Some(2));
    assert!(
        err.contains(
            "bad.toml) says `columns.suspensorium_length` is column `Fix`, which this file lacks"
        ),
        "{err}"
    );
    let bad = write(
        &dir,
        "bad2.toml",
        "[input]\nspecimen = \"FishEc\"\n[input.columns]\nsuspensorium_lenght = \"Fixed\"\n",
    );
    let (code, _, err) =
        run(jawlink().args(["run", &table_path, "-m", "opercular", "--map", &bad]));
    assert_eq!(code, Some(2));
    assert!(
        err.contains("[input.columns] `suspensorium_lenght` is not a parameter")
            && err.contains("did you mean `suspensorium_length`?"),
        "{err}"
    );
}

#[test]
fn a_coordinate_looking_grouping_column_of_a_long_table_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        &dir,
        "long.csv",
        "specimen,landmark,x,y,LM5_x\na,1,0,0,3\na,2,1,0,3\n",
    );
    let (code, _, err) = run(jawlink().args(["run", &path, "-m", "oral"]));
    assert_eq!(code, Some(2));
    assert!(
        err.contains("column `LM5_x` looks like a coordinate of landmark 5"),
        "{err}"
    );
}

#[test]
fn each_command_s_help_points_at_the_doc_of_its_own_outputs() {
    for (command, doc, heading) in [
        (
            "run",
            "docs/cli.md#jawlink-run-file",
            "## `jawlink run FILE...`",
        ),
        (
            "check",
            "docs/cli.md#jawlink-check-file",
            "## `jawlink check FILE...`",
        ),
        (
            "survey",
            "docs/cli.md#jawlink-survey-file",
            "## `jawlink survey FILE...`",
        ),
        (
            "import",
            "docs/specimen-sets.md#specimen-sets-toml",
            "## Specimen sets (TOML)",
        ),
        ("decouple", "docs/decoupling.md#outputs", "## Outputs"),
        ("repeatability", "docs/uncertainty.md#output", "### Output"),
        ("kinematics", "docs/kinematics.md#outputs", "## Outputs"),
    ] {
        let (_, help, _) = run(jawlink().args([command, "--help"]));
        assert!(help.contains(doc), "{command}: {help}");
        let file = doc.split('#').next().unwrap();
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        assert!(text.lines().any(|l| l == heading), "{file}: {heading}");
    }
}

#[test]
fn decouple_reads_species_differing_only_in_case_as_one_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let mut paths = Vec::new();
    for entry in std::fs::read_dir(root().join("fixtures/decoupling")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let name = path.file_name().unwrap().to_str().unwrap().to_owned();
            let mut text = std::fs::read_to_string(&path).unwrap();
            if name == "pharyngeal-cichla-ocellaris.toml" {
                text = text.replace(
                    "species = \"Cichla ocellaris\"",
                    "species = \"cichla Ocellaris\"",
                );
            }
            paths.push(write(&dir, &name, &text));
        }
    }
    paths.sort();
    let species = |stdout: &str| -> Vec<(String, u64, u64)> {
        let v: serde_json::Value = serde_json::from_str(stdout).unwrap();
        v["species"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                (
                    s["species"].as_str().unwrap().to_owned(),
                    s["a"]["n"].as_u64().unwrap_or(0),
                    s["b"]["n"].as_u64().unwrap_or(0),
                )
            })
            .collect()
    };
    let (code, stdout, stderr) = run(jawlink().arg("decouple").args(&paths).args(["-f", "json"]));
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains(
            "warning: species `Cichla ocellaris` and `cichla Ocellaris` differ only in case: analysed as one species"
        ),
        "{stderr}"
    );
    let (_, original, _) = run(jawlink()
        .arg("decouple")
        .args(fixtures_of("fixtures/decoupling"))
        .args(["-f", "json"]));
    assert_eq!(species(&stdout), species(&original));
    assert!(
        species(&stdout)
            .iter()
            .any(|(s, a, b)| s == "Cichla ocellaris" && *a > 0 && *b > 0)
    );
}

fn fixtures_of(dir: &str) -> Vec<String> {
    super::fixtures(dir, ".toml")
}
