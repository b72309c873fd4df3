//! Declared linkages as first-class mechanisms (issue 24): their own ids, declarations from
//! `--linkage FILE` for every input and command, one id naming one linkage in a run.

use super::{jawlink, output, root};

/// The bundled declaration file.
const LINKAGES: &str = "fixtures/linkages/cranial-elevation.toml";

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

/// Item 5: a parameter the driver ignores is an error naming the driver, from `--param`
/// and from a set, never dropped; `mechanisms` does not list it.
#[test]
fn a_parameter_the_driver_ignores_is_an_error_naming_it() {
    let (code, _, stderr) = output(jawlink().args([
        "run",
        "fixtures/tps/lepomis-cranial-6.tps",
        "-m",
        "cranial-elevation",
        "--linkage",
        LINKAGES,
        "--param",
        "input_rotation_deg=10",
    ]));
    assert_eq!(code, Some(1), "{stderr}");
    // The message as one line (miette wraps it).
    let flat = |t: &str| {
        t.split_whitespace()
            .filter(|w| *w != "|")
            .collect::<Vec<_>>()
            .join(" ")
    };
    let stderr = flat(&stderr);
    assert!(
        stderr.contains("input_rotation_deg")
            && stderr.contains("epaxialis")
            && stderr.contains("driver = \"muscle\""),
        "{stderr}"
    );
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        root().join("fixtures/specimens/user-opercular-levator-sciaenops.toml"),
    )
    .unwrap()
    .replacen("[parameters]\n", "[parameters]\nground_length = 2.0\n", 1);
    let set = dir.path().join("lengths.toml");
    std::fs::write(&set, text).unwrap();
    let (code, _, stderr) = output(jawlink().arg("run").arg(&set));
    assert!(matches!(code, Some(1 | 2)), "{stderr}");
    let stderr = flat(&stderr);
    assert!(
        stderr.contains("ground_length") && stderr.contains("landmark coordinates"),
        "{stderr}"
    );
    let listing = clean(jawlink().args(["mechanisms", "--linkage", LINKAGES]));
    let (_, declared) = listing.split_once("\ncranial-elevation\n").unwrap();
    let parameters = declared
        .split("\n  summary keys")
        .next()
        .unwrap()
        .split("parameters (")
        .nth(1)
        .unwrap();
    assert!(!parameters.contains("input_rotation_deg"), "{parameters}");
    assert!(!parameters.contains("ground_length"), "{parameters}");
    assert!(parameters.contains("shortening"), "{parameters}");
}

/// Item 6: a headline alias is one quantity.
mod one_row_per_quantity {
    use super::{clean, jawlink, output};

    #[test]
    fn survey_shows_an_aliased_kt_once_under_its_name() {
        let csv = clean(jawlink().args([
            "survey",
            "fixtures/specimens/oral-sciaenops-ocellatus.toml",
            "fixtures/specimens/opercular-sciaenops-ocellatus.toml",
            "fixtures/specimens/grubich-westneat-2006.toml",
            "--format",
            "csv",
        ]));
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "species,mechanism,key,n,mean,sd,alias");
        let oral: Vec<&str> = lines
            .iter()
            .copied()
            .filter(|l| l.contains(",oral,"))
            .collect();
        assert!(!oral.iter().any(|l| l.contains(",oral,kt,")), "{csv}");
        assert!(
            oral.iter()
                .any(|l| l.contains(",oral,maxillary_kt,3,") && l.ends_with(",kt")),
            "{csv}"
        );
        // The pharyngeal `kt` is its own quantity (no alias), and decoupling still pairs them.
        assert!(
            lines
                .iter()
                .any(|l| l.contains(",pharyngeal,kt,6,") && l.ends_with(',')),
            "{csv}"
        );
        // Asked for by the alias, every mechanism answers once.
        let table = clean(jawlink().args([
            "survey",
            "fixtures/specimens/oral-sciaenops-ocellatus.toml",
            "fixtures/specimens/opercular-sciaenops-ocellatus.toml",
            "fixtures/specimens/grubich-westneat-2006.toml",
            "--key",
            "kt",
        ]));
        let rows: Vec<&str> = table
            .lines()
            .take_while(|l| !l.is_empty())
            .skip(1)
            .collect();
        assert_eq!(rows.len(), 3, "{table}");
        assert!(
            rows.iter().any(|l| l.contains("maxillary_kt (kt)")),
            "{table}"
        );
        assert!(
            rows.iter().any(|l| l.contains("opercular_kt (kt)")),
            "{table}"
        );
        assert!(table.contains("functional decoupling"), "{table}");
    }

    #[test]
    fn repeatability_shows_an_aliased_kt_once() {
        let dir = tempfile::tempdir().unwrap();
        let csv = "specimen,replicate,landmark,x,y\n\
                   a,1,1,0,0\na,1,2,-1.8,0.2\na,1,3,-2.8,1.2\na,1,4,-1,2.4\n\
                   a,2,1,0.01,0\na,2,2,-1.8,0.21\na,2,3,-2.8,1.2\na,2,4,-1,2.4\n\
                   b,1,1,0,0\nb,1,2,-1.9,0.3\nb,1,3,-2.9,1.3\nb,1,4,-1.1,2.5\n\
                   b,2,1,0,0.01\nb,2,2,-1.9,0.3\nb,2,3,-2.91,1.3\nb,2,4,-1.1,2.5\n";
        let input = dir.path().join("reps.csv");
        std::fs::write(&input, csv).unwrap();
        let (code, out, stderr) = output(
            jawlink()
                .args(["repeatability", "-m", "oral", "--format", "csv"])
                .arg(&input),
        );
        assert_eq!(code, Some(0), "{stderr}");
        assert!(
            out.lines()
                .next()
                .unwrap()
                .ends_with(",species,var_among,alias"),
            "{out}"
        );
        assert!(!out.lines().any(|l| l.starts_with("oral,kt,")), "{out}");
        assert!(
            out.lines()
                .any(|l| l.starts_with("oral,maxillary_kt,") && l.ends_with(",kt")),
            "{out}"
        );
    }

    #[test]
    fn digitization_error_is_in_the_table_on_stdout() {
        let out = clean(jawlink().args([
            "run",
            "fixtures/specimens/oral-sciaenops-ocellatus.toml",
            "--digitization-error",
            "0.02",
            "--replicates",
            "50",
        ]));
        let (_, errors) = out
            .split_once("digitization error (50 replicates)")
            .expect(&out);
        let row = errors
            .lines()
            .find(|l| l.starts_with("1 ") && l.contains("maxillary_kt (kt) "))
            .expect(errors);
        let cells: Vec<f64> = row
            .split_whitespace()
            .skip(3)
            .map(|c| c.parse().unwrap())
            .collect();
        let (estimate, sd, lo, hi) = (cells[0], cells[1], cells[2], cells[3]);
        assert!(sd > 0.0 && lo < estimate && estimate < hi, "{row}");
        assert!(!errors.lines().any(|l| l.contains(" kt ")), "{errors}");
        // The CSV on stdout ends its rows with each key's SD and interval.
        let csv = clean(jawlink().args([
            "run",
            "fixtures/specimens/oral-sciaenops-ocellatus.toml",
            "--digitization-error",
            "0.02",
            "--replicates",
            "20",
            "--format",
            "csv",
        ]));
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let error = header.iter().position(|h| *h == "error").unwrap();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        assert!(
            !header.contains(&"kt_sd"),
            "the alias has no columns of its own"
        );
        let first: Vec<&str> = lines.next().unwrap().split(',').collect();
        let sd: f64 = first[col("maxillary_kt_sd")].parse().unwrap();
        let lo: f64 = first[col("maxillary_kt_q025")].parse().unwrap();
        let hi: f64 = first[col("maxillary_kt_q975")].parse().unwrap();
        let kt: f64 = first[col("maxillary_kt")].parse().unwrap();
        assert!(sd > 0.0 && lo < kt && kt < hi, "{sd} {lo} {kt} {hi}");
        assert!(
            col("maxillary_kt_sd") > error,
            "uncertainty columns come after `error`"
        );
    }
}

/// Item 4: the whole registry, walked. Every registered mechanism has a bundled example set
/// (`fixtures/specimens/*.toml` with its `mechanism`: its fixture), and its first specimen
/// conforms (`conformance_problems`: documented keys, finite values, `summarize` =
/// `simulate`), reproduces its estimate through Monte Carlo with no error, keeps its unitless
/// and angular outputs when scaled (and moved), and their magnitudes when mirrored; every
/// parameter it lists applies (given at its default it changes nothing) and reads back from a
/// parameter table as written.
mod registry_conformance {
    use super::root;
    use comparative::uncertainty::{ErrorModel, MonteCarlo, propagate};
    use jawlink::registry::MECHANISMS;
    use linkage_core::geometry::Point;
    use linkage_core::mechanism::{
        Mechanism, ParamValue, Specimen, conformance_problems, is_length_unit,
    };

    /// The first specimen of the first bundled set of mechanism `id` (sets that declare
    /// their own linkage or map several mechanisms left out).
    fn example(m: &'static dyn Mechanism) -> Option<Specimen> {
        let mut paths: Vec<_> = std::fs::read_dir(root().join("fixtures/specimens"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        paths.sort();
        for path in paths {
            let path = path.to_str().unwrap().to_owned();
            let input = formats::open(&path, &formats::ReadOptions::default()).unwrap();
            if input.header.mechanism.value != m.id() || input.header.linkage.is_some() {
                continue;
            }
            let set = jawlink::validation::prepare(MECHANISMS, input.header, &[]).unwrap();
            let mut specimens = input.specimens;
            let raw = specimens.next()?.unwrap();
            return Some(jawlink::validation::specimen(&set, &raw).unwrap());
        }
        None
    }

    /// The specimen with every coordinate transformed and every length parameter scaled.
    fn transformed(m: &dyn Mechanism, s: &Specimen, sx: f64, sy: f64) -> Specimen {
        let mut t = s.clone();
        for p in t.landmarks.values_mut() {
            *p = Point::new(p.x * sx + 3.0, p.y * sy - 1.0);
        }
        for def in m.parameters().iter().filter(|d| is_length_unit(&d.unit)) {
            if let Some(ParamValue::Number(v)) = t.parameters.get_mut(def.key.as_ref()) {
                *v *= sx.abs();
            }
        }
        t
    }

    /// The summary values whose unit does not change with size: ratios and angles.
    fn shape_values(m: &dyn Mechanism, s: &Specimen) -> Vec<(String, f64)> {
        let r = m.simulate(s).unwrap();
        let unit_of = |k: &str| {
            m.summary_quantities()
                .iter()
                .find(|q| q.key == k)
                .map(|q| q.unit.to_string())
        };
        r.summary
            .iter()
            .filter(|(k, _)| matches!(unit_of(k).as_deref(), Some("1" | "deg" | "percent")))
            .map(|(k, v)| (k.to_string(), *v))
            .collect()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-6 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn every_registered_mechanism_has_an_example_that_conforms() {
        for &m in MECHANISMS {
            let s = example(m).unwrap_or_else(|| {
                panic!(
                    "mechanism `{}` has no bundled example set in fixtures/specimens",
                    m.id()
                )
            });
            let problems = conformance_problems(m, &s);
            assert!(problems.is_empty(), "{}: {problems:?}", m.id());
            // Monte Carlo with no error reproduces the estimate, key by key.
            let estimate = m.simulate(&s).unwrap();
            let none = ErrorModel::isotropic(0.0).unwrap();
            let mc = MonteCarlo {
                replicates: 8,
                seed: 1,
            };
            let u = propagate(m, &s, &estimate, &none, mc).unwrap();
            assert_eq!(u.n_failed, 0, "{}", m.id());
            for (k, v) in &estimate.summary {
                let ku = u
                    .key(k)
                    .unwrap_or_else(|| panic!("{}: {k} not propagated", m.id()));
                assert_eq!(ku.estimate, *v, "{} {k}", m.id());
                for q in [ku.mean, ku.q025, ku.q975] {
                    assert!(close(q.unwrap(), *v), "{} {k}: {q:?} vs {v}", m.id());
                }
                assert!(ku.sd.unwrap() <= 1e-9 * (1.0 + v.abs()), "{} {k}", m.id());
            }
            let base = shape_values(m, &s);
            assert!(!base.is_empty(), "{}: no ratio or angle to compare", m.id());
            let scaled = shape_values(m, &transformed(m, &s, 2.5, 2.5));
            let mut mirror = transformed(m, &s, -1.0, 1.0);
            // The generic four-bar has no anatomy: its input turns counterclockwise, so its
            // mirror image moves the opposite way (docs/oral-hyoid.md, "Opening sense").
            if m.id() == jawlink::registry::DECLARING_ID {
                let rotation = s
                    .parameters
                    .get("input_rotation_deg")
                    .and_then(ParamValue::as_number)
                    .unwrap_or(30.0);
                mirror
                    .parameters
                    .insert("input_rotation_deg", ParamValue::Number(-rotation));
            }
            let mirrored = shape_values(m, &mirror);
            for (what, other, magnitude) in
                [("scaled", &scaled, false), ("mirrored", &mirrored, true)]
            {
                assert_eq!(base.len(), other.len(), "{} {what}: keys differ", m.id());
                for ((k, a), (k2, b)) in base.iter().zip(other.iter()) {
                    assert_eq!(k, k2);
                    let (a, b) = if magnitude {
                        (a.abs(), b.abs())
                    } else {
                        (*a, *b)
                    };
                    assert!(close(a, b), "{} {what}: {k} {a} vs {b}", m.id());
                }
            }
        }
    }

    /// A parameter table (`specimen,<key>,...`) holding every parameter a mechanism lists,
    /// each at the example's value or its default, read back as the CLI reads it.
    fn table_round_trip(m: &'static dyn Mechanism, s: &Specimen, dir: &std::path::Path) {
        let value_of = |key: &str, default: &ParamValue| {
            s.parameters
                .get(key)
                .cloned()
                .unwrap_or_else(|| default.clone())
        };
        let cell = |v: &ParamValue| match v {
            ParamValue::Text(t) => t.clone(),
            other => other.to_string(),
        };
        let defs = m.parameters();
        let header: Vec<&str> = defs.iter().map(|d| d.key.as_ref()).collect();
        let row: Vec<String> = defs
            .iter()
            .map(|d| cell(&value_of(&d.key, &d.default)))
            .collect();
        let path = dir.join(format!("{}-parameters.csv", m.id()));
        std::fs::write(
            &path,
            format!("specimen,{}\nt1,{}\n", header.join(","), row.join(",")),
        )
        .unwrap();
        let opts = formats::ReadOptions {
            mechanism: Some(m.id().to_owned()),
            parameter_keys: header.iter().map(|k| k.to_string()).collect(),
            ..Default::default()
        };
        let input = formats::open(path.to_str().unwrap(), &opts)
            .unwrap_or_else(|e| panic!("{}: {e:?}", m.id()));
        let set = jawlink::validation::prepare(MECHANISMS, input.header, &[])
            .unwrap_or_else(|e| panic!("{}: {e:?}", m.id()));
        let mut specimens = input.specimens;
        let raw = specimens.next().unwrap().unwrap();
        let read = jawlink::validation::specimen(&set, &raw)
            .unwrap_or_else(|e| panic!("{}: {e:?}", m.id()));
        for d in defs {
            let want = value_of(&d.key, &d.default);
            let got = read.parameters.get(d.key.as_ref());
            let same = match (got, &want) {
                (Some(ParamValue::Number(a)), ParamValue::Number(b)) => a == b,
                (Some(a), b) => a == b,
                (None, _) => false,
            };
            assert!(same, "{} `{}`: wrote {want}, read {got:?}", m.id(), d.key);
        }
    }

    #[test]
    fn every_listed_parameter_applies_and_round_trips_through_a_parameter_table() {
        let dir = tempfile::tempdir().unwrap();
        for &m in MECHANISMS {
            let s = example(m).unwrap();
            let base = m.simulate(&s).unwrap();
            let mut full = s.clone();
            for d in m.parameters() {
                assert!(
                    m.inapplicable(&d.key).is_none(),
                    "{} lists {}",
                    m.id(),
                    d.key
                );
                if full.parameters.get(d.key.as_ref()).is_none() {
                    full.parameters.insert(d.key.to_string(), d.default.clone());
                }
            }
            let defaults = m.simulate(&full).unwrap();
            assert_eq!(base.summary, defaults.summary, "{}", m.id());
            assert_eq!(base.labels, defaults.labels, "{}", m.id());
            table_round_trip(m, &s, dir.path());
        }
    }
}
