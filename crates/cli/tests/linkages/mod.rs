//! Declared linkages as first-class mechanisms (issue 24): their own ids, declarations from
//! `--linkage FILE` for every input and command, one id naming one linkage in a run.

use super::{jawlink, root};

/// The bundled declaration file.
const LINKAGES: &str = "fixtures/linkages/cranial-elevation.toml";

/// Exit code, stdout and stderr of a command.
fn output(cmd: &mut std::process::Command) -> (Option<i32>, String, String) {
    let out = cmd.output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// stdout of a command that must succeed with nothing on stderr.
fn clean(cmd: &mut std::process::Command) -> String {
    let (code, stdout, stderr) = output(cmd);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    stdout
}

/// `(specimen, mechanism, kt)` of each row of a `run --format csv` summary.
fn kts(csv: &str) -> Vec<(String, String, String)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (s, m, kt) = (col("specimen"), col("mechanism"), col("kt"));
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (
                cells[s].to_owned(),
                cells[m].to_owned(),
                cells[kt].to_owned(),
            )
        })
        .collect()
}

#[test]
fn a_declared_linkage_runs_from_tps_csv_and_a_map() {
    let run = |args: &[&str]| {
        kts(&clean(
            jawlink()
                .args([
                    "run",
                    "--format",
                    "csv",
                    "--units",
                    "cm",
                    "--linkage",
                    LINKAGES,
                ])
                .args(args),
        ))
    };
    let tps = run(&[
        "fixtures/tps/lepomis-cranial-6.tps",
        "-m",
        "cranial-elevation",
    ]);
    let csv = run(&[
        "fixtures/csv/lepomis-cranial-elevation.csv",
        "-m",
        "cranial-elevation",
    ]);
    let mapped = run(&[
        "fixtures/tps/lepomis-cranial-6.tps",
        "--map",
        "fixtures/maps/lepomis-cranial-6.toml",
    ]);
    assert_eq!(tps.len(), 3);
    assert!(
        tps.iter().all(|(_, m, _)| m == "cranial-elevation"),
        "{tps:?}"
    );
    let kt: f64 = tps[0].2.parse().unwrap();
    assert!((0.3..1.2).contains(&kt), "cranial elevation KT {kt}");
    assert_eq!(csv, tps);
    // The map runs the declared linkage beside the registered hyoid preset.
    let declared: Vec<_> = mapped
        .iter()
        .filter(|(_, m, _)| m == "cranial-elevation")
        .cloned()
        .collect();
    assert_eq!(declared, tps);
    assert_eq!(mapped.iter().filter(|(_, m, _)| m == "hyoid").count(), 3);
}

#[test]
fn without_the_declaration_the_id_is_unknown_and_the_help_says_linkage() {
    let (code, _, stderr) = output(jawlink().args([
        "run",
        "fixtures/tps/lepomis-cranial-6.tps",
        "-m",
        "cranial-elevation",
    ]));
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("unknown mechanism `cranial-elevation`"),
        "{stderr}"
    );
    assert!(stderr.contains("--linkage FILE"), "{stderr}");
}

#[test]
fn a_survey_of_two_declarations_gives_two_groups() {
    let out = clean(jawlink().args([
        "survey",
        "fixtures/specimens/user-opercular-levator-sciaenops.toml",
        "fixtures/tps/lepomis-cranial-6.tps",
        "-m",
        "cranial-elevation",
        "--species",
        "Lepomis macrochirus",
        "--linkage",
        LINKAGES,
        "--key",
        "kt",
        "--format",
        "csv",
    ]));
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert!(
        rows[0].contains("cranial-elevation") && rows[0].contains(",3,"),
        "{out}"
    );
    assert!(
        rows[1].contains("opercular-levator") && rows[1].contains(",3,"),
        "{out}"
    );
    // The two bundled sets that declare their own linkages no longer pool as `four-bar`.
    let out = clean(jawlink().args([
        "survey",
        "fixtures/specimens/user-opercular-levator-sciaenops.toml",
        "fixtures/specimens/user-oral-gape-cheilinus.toml",
        "--key",
        "kt",
    ]));
    assert!(!out.contains("four-bar"), "{out}");
    assert!(
        out.contains("opercular-levator") && out.contains("oral-gape"),
        "{out}"
    );
}

#[test]
fn one_id_names_one_linkage_in_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("other.toml");
    std::fs::write(
        &other,
        "[[linkage]]\nid = \"opercular-levator\"\njoints = [\"a\", \"b\", \"c\", \"d\"]\n",
    )
    .unwrap();
    let (code, _, stderr) = output(jawlink().args([
        "run",
        "fixtures/specimens/user-opercular-levator-sciaenops.toml",
        "--linkage",
        other.to_str().unwrap(),
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("other.toml:2")
            && stderr.contains("user-opercular-levator-sciaenops.toml:11"),
        "{stderr}"
    );
    // The same declaration from the set and from the file is one linkage.
    clean(jawlink().args([
        "run",
        "fixtures/specimens/user-opercular-levator-sciaenops.toml",
        "--linkage",
        LINKAGES,
    ]));
}

#[test]
fn a_declaration_without_id_warns_runs_as_four_bar_and_never_pools() {
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(root().join("fixtures/specimens/user-oral-gape-cheilinus.toml"))
            .unwrap()
            .replace("id = \"oral-gape\"\n", "");
    let legacy = dir.path().join("legacy.toml");
    std::fs::write(&legacy, &text).unwrap();
    let legacy = legacy.to_str().unwrap();
    let (code, stdout, stderr) = output(jawlink().args(["run", legacy, "--format", "csv"]));
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("legacy.toml:10: [linkage] has no `id`"),
        "{stderr}"
    );
    assert!(kts(&stdout).iter().all(|(_, m, _)| m == "four-bar"));
    // Beside the generic four-bar, or another declaration without id: an error, not a pool.
    for other in [
        "fixtures/specimens/four-bar-crank-rocker.toml".to_owned(),
        {
            let second = dir.path().join("legacy-opercular.toml");
            let text = std::fs::read_to_string(
                root().join("fixtures/specimens/user-opercular-levator-sciaenops.toml"),
            )
            .unwrap()
            .replace("id = \"opercular-levator\"\n", "");
            std::fs::write(&second, text).unwrap();
            second.to_str().unwrap().to_owned()
        },
    ] {
        let (code, _, stderr) = output(jawlink().args(["survey", legacy, &other]));
        assert_eq!(code, Some(2), "{stderr}");
        assert!(
            stderr.contains("linkage `four-bar` names two different linkages"),
            "{stderr}"
        );
    }
}

#[test]
fn declaration_errors_name_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let cases = [
        (
            write(
                "opening.toml",
                "[[linkage]]\nid = \"x\"\njoints = [\"a\", \"b\", \"c\", \"d\"]\nopening = \"sideways\"\n",
            ),
            "opening.toml:4:1",
            "`opening`",
        ),
        (
            write(
                "oral.toml",
                "[[linkage]]\nid = \"oral\"\njoints = [\"a\", \"b\", \"c\", \"d\"]\n",
            ),
            "oral.toml:2:6",
            "registered mechanism's id",
        ),
        (
            write(
                "bad-id.toml",
                "[[linkage]]\nid = \"cranial elevation\"\njoints = [\"a\", \"b\", \"c\", \"d\"]\n",
            ),
            "bad-id.toml:2:1",
            "cannot name a linkage",
        ),
        (
            write(
                "no-id.toml",
                "[[linkage]]\njoints = [\"a\", \"b\", \"c\", \"d\"]\n",
            ),
            "no-id.toml",
            "has no `id`",
        ),
        (
            write(
                "misspelt.toml",
                "[[linkage]]\nid = \"x\"\njoints = [\"a\", \"b\", \"c\", \"d\"]\nreprot = [\"output\"]\n",
            ),
            "misspelt.toml:4:1",
            "did you mean `report`?",
        ),
    ];
    for (file, place, message) in cases {
        let (code, _, stderr) = output(jawlink().args(["mechanisms", "--linkage", &file]));
        assert_eq!(code, Some(2), "{stderr}");
        assert!(
            stderr.contains(place) && stderr.contains(message),
            "{place} {message}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn mechanisms_lists_declared_linkages() {
    let out = clean(jawlink().args(["mechanisms", "--linkage", LINKAGES]));
    assert!(out.contains("\ncranial-elevation\n"), "{out}");
    assert!(out.contains("supraoccipital_crest"), "{out}");
    assert!(out.contains("\nopercular-levator\n"), "{out}");
    let plain = clean(jawlink().arg("mechanisms"));
    assert!(!plain.contains("cranial-elevation"));
}

#[test]
fn every_command_takes_a_declared_linkage() {
    let dir = tempfile::tempdir().unwrap();
    // Each bluegill digitized twice (a second session 0.01 cm off): repeatability.
    let tps = std::fs::read_to_string(root().join("fixtures/tps/lepomis-cranial-6.tps")).unwrap();
    let shifted: String = tps
        .lines()
        .map(|l| match l.split_once(' ') {
            Some((x, y)) if x.parse::<f64>().is_ok() => {
                let x: f64 = x.parse().unwrap();
                format!("{:.3} {y}\n", x + 0.01)
            }
            _ => format!("{l}\n"),
        })
        .collect();
    let twice = dir.path().join("twice.tps");
    std::fs::write(&twice, format!("{tps}{shifted}")).unwrap();
    let twice = twice.to_str().unwrap();
    let (code, out, stderr) = output(jawlink().args([
        "repeatability",
        twice,
        "-m",
        "cranial-elevation",
        "--linkage",
        LINKAGES,
        "--format",
        "csv",
    ]));
    assert_eq!(code, Some(0), "{stderr}");
    assert!(out.contains("cranial-elevation"), "{out}");
    assert!(out.lines().any(|l| l.contains(",hyoid_kt,")), "{out}");
    // Monte Carlo digitization error through the declared linkage.
    let (code, _, stderr) = output(jawlink().args([
        "run",
        "fixtures/tps/lepomis-cranial-6.tps",
        "-m",
        "cranial-elevation",
        "--linkage",
        LINKAGES,
        "--digitization-error",
        "0.02",
        "--replicates",
        "50",
        "--out",
        dir.path().join("mc").to_str().unwrap(),
    ]));
    assert_eq!(code, Some(0), "{stderr}");
    let unc = std::fs::read_to_string(dir.path().join("mc/uncertainty.csv")).unwrap();
    assert!(unc.contains("cranial-elevation"), "{unc}");
    // decouple names the declared linkage as one side (too few species to test here, but
    // the id is known: the error is about species, not the mechanism).
    let (code, _, stderr) = output(jawlink().args([
        "decouple",
        "fixtures/tps/lepomis-cranial-6.tps",
        "--map",
        "fixtures/maps/lepomis-cranial-6.toml",
        "--linkage",
        LINKAGES,
        "--a",
        "cranial-elevation:kt",
        "--b",
        "hyoid:kt",
        "--species",
        "Lepomis macrochirus",
    ]));
    assert_eq!(code, Some(2));
    assert!(
        stderr.contains("fewer than three species have both `cranial-elevation:kt`"),
        "{stderr}"
    );
    // import writes a set that runs without the file: its declaration goes with it.
    let set = dir.path().join("imported.toml");
    clean(jawlink().args([
        "import",
        "fixtures/tps/lepomis-cranial-6.tps",
        "-m",
        "cranial-elevation",
        "--linkage",
        LINKAGES,
        "--units",
        "cm",
        "-o",
        set.to_str().unwrap(),
    ]));
    let again = kts(&clean(jawlink().args([
        "run",
        set.to_str().unwrap(),
        "--format",
        "csv",
    ])));
    assert_eq!(again.len(), 3);
    assert!(
        again.iter().all(|(_, m, _)| m == "cranial-elevation"),
        "{again:?}"
    );
}
