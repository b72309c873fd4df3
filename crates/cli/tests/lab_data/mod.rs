//! Lab data in, nothing lost (issue 11): tpsDig as labs write it, landmark maps, parameter
//! tables, anatomical names, species and groups, tidy outputs, errors a user can act on.

use super::{jawlink, root};

/// stdout and stderr of a command that must succeed (exit 0).
fn ok(cmd: &mut std::process::Command) -> (String, String) {
    let out = cmd.output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(
        out.status.success(),
        "exit {:?}: {stderr}",
        out.status.code()
    );
    (stdout, stderr)
}

/// stderr with miette's line wrapping undone (`\n  | ` continuation prefixes joined).
fn flat(stderr: &[u8]) -> String {
    let text = String::from_utf8_lossy(stderr);
    let joined = regex::Regex::new(r"\n\s*\|\s?")
        .unwrap()
        .replace_all(&text, " ");
    joined.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// CSV text as rows of cells (no quoted commas in these tests).
fn rows(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

/// The value of column `key` in every data row of a CSV.
fn column(csv: &str, key: &str) -> Vec<String> {
    let rows = rows(csv);
    let i = rows[0]
        .iter()
        .position(|c| c == key)
        .unwrap_or_else(|| panic!("no column {key}"));
    rows[1..].iter().map(|r| r[i].clone()).collect()
}

fn numbers(cells: &[String]) -> Vec<f64> {
    cells.iter().map(|c| c.parse().unwrap()).collect()
}

fn assert_close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol * (1.0 + y.abs()), "{x} vs {y}");
    }
}

/// The Table 3 tpsDig file with every coordinate moved by (dx, dy).
fn shifted_tps(dx: f64, dy: f64) -> String {
    let text =
        std::fs::read_to_string(root().join("fixtures/tps/grubich-westneat-2006.tps")).unwrap();
    text.lines()
        .map(|l| {
            let parts: Vec<&str> = l.split_whitespace().collect();
            match parts[..] {
                [x, y] if x.parse::<f64>().is_ok() => {
                    // SCALE=0.01 applies afterwards: shift in file units.
                    let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                    format!("{} {}", x + dx, y + dy)
                }
                _ => l.to_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn kt_of(args: &[&str]) -> Vec<f64> {
    let (csv, _) = ok(jawlink().args(args).args(["--format", "csv"]));
    numbers(&column(&csv, "kt"))
}

#[test]
fn negative_tps_coordinates_are_data_by_default() {
    let dir = tempfile::tempdir().unwrap();
    // Centred coordinates (as geomorph writes them): most are negative.
    let centred = dir.path().join("centred.tps");
    std::fs::write(&centred, shifted_tps(-500.0, -450.0)).unwrap();
    let original = kt_of(&[
        "run",
        "fixtures/tps/grubich-westneat-2006.tps",
        "-m",
        "pharyngeal",
    ]);
    let moved = kt_of(&["run", centred.to_str().unwrap(), "-m", "pharyngeal"]);
    assert_eq!(moved.len(), 6, "every fish runs");
    assert_close(&moved, &original, 1e-9);
    // import keeps every landmark: nothing missing, nothing on stderr.
    let (set, stderr) =
        ok(jawlink().args(["import", centred.to_str().unwrap(), "-m", "pharyngeal"]));
    assert!(!set.contains("# missing"), "{set}");
    assert!(
        set.matches("= [-").count() > 6,
        "negative coordinates kept: {set}"
    );
    assert!(stderr.is_empty(), "{stderr}");
    // geomorph's negNA: asked for, negative values are missing, and every one is named.
    let out = jawlink()
        .args([
            "import",
            centred.to_str().unwrap(),
            "-m",
            "pharyngeal",
            "--negative-missing",
        ])
        .output()
        .unwrap();
    let stderr = flat(&out.stderr);
    assert!(
        stderr.contains("specimen `fish-1`: missing landmarks lp_origin"),
        "{stderr}"
    );
}

#[test]
fn an_empty_tps_file_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.tps");
    std::fs::write(&empty, "\n").unwrap();
    let out = jawlink()
        .args(["run", empty.to_str().unwrap(), "-m", "oral"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(flat(&out.stderr).contains("empty"));
}

#[test]
fn inputs_with_the_same_name_write_their_own_figures() {
    let dir = tempfile::tempdir().unwrap();
    for species in ["sciaenops", "cheilinus"] {
        std::fs::create_dir_all(dir.path().join(species)).unwrap();
    }
    let a = dir.path().join("sciaenops/oral.toml");
    let b = dir.path().join("cheilinus/oral.toml");
    std::fs::copy(
        root().join("fixtures/specimens/oral-sciaenops-ocellatus.toml"),
        &a,
    )
    .unwrap();
    std::fs::copy(
        root().join("fixtures/specimens/oral-cheilinus-chlorourus.toml"),
        &b,
    )
    .unwrap();
    let out = dir.path().join("out");
    ok(jawlink().arg("run").arg(&a).arg(&b).arg("--out").arg(&out));
    let figures: Vec<String> = std::fs::read_dir(out.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    for species in ["sciaenops", "cheilinus"] {
        assert!(
            figures
                .iter()
                .any(|f| f == &format!("linkage-{species}-oral-1.svg")),
            "{figures:?}"
        );
        assert!(
            figures
                .iter()
                .any(|f| f.starts_with(&format!("profiles-{species}-oral")))
        );
    }
    // The same input twice cannot be told apart: refused before anything is written.
    let again = jawlink()
        .arg("run")
        .arg(&a)
        .arg(&a)
        .arg("--out")
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert!(!dir.path().join("x/summary.csv").exists());
}

#[test]
fn tps_ids_repeated_across_files_do_not_collide() {
    // tpsDig numbers IDs from 0 in every file: two photo folders of one scheme.
    let dir = tempfile::tempdir().unwrap();
    let scheme = root().join("fixtures/tps/labrid-head-18.tps");
    for site in ["reef", "lagoon"] {
        std::fs::create_dir_all(dir.path().join(site)).unwrap();
        std::fs::copy(&scheme, dir.path().join(site).join("photos.tps")).unwrap();
    }
    let out = dir.path().join("out");
    ok(jawlink()
        .arg("run")
        .arg(dir.path().join("reef/photos.tps"))
        .arg(dir.path().join("lagoon/photos.tps"))
        .args(["--map", "fixtures/maps/labrid-head-18.toml", "--out"])
        .arg(&out));
    for site in ["reef", "lagoon"] {
        for m in ["oral", "opercular", "hyoid", "jaw-lever"] {
            let name = format!("linkage-{site}-photos-{m}-0.svg");
            assert!(out.join("figures").join(&name).exists(), "{name}");
        }
    }
}

#[test]
fn one_digitization_runs_every_mapped_mechanism() {
    let (csv, _) = ok(jawlink().args([
        "run",
        "fixtures/tps/labrid-head-18.tps",
        "--map",
        "fixtures/maps/labrid-head-18.toml",
        "--units",
        "cm",
        "--format",
        "csv",
    ]));
    let mechanisms = column(&csv, "mechanism");
    for m in ["oral", "opercular", "hyoid", "jaw-lever"] {
        assert_eq!(mechanisms.iter().filter(|x| *x == m).count(), 3, "{m}");
    }
    // The scheme's first two fish are the bundled per-mechanism sets moved into one frame:
    // the same KT and MA.
    let kt = |mech: &str, csv: &str, key: &str| -> Vec<f64> {
        let rows = rows(csv);
        let (mi, ki) = (
            rows[0].iter().position(|c| c == "mechanism").unwrap(),
            rows[0].iter().position(|c| c == key).unwrap(),
        );
        rows[1..]
            .iter()
            .filter(|r| r[mi] == mech)
            .map(|r| r[ki].parse().unwrap())
            .collect()
    };
    for (mech, set, key) in [
        ("oral", "oral-cheilinus-chlorourus.toml", "kt"),
        ("opercular", "opercular-cheilinus-chlorourus.toml", "kt"),
        (
            "jaw-lever",
            "jaw-lever-cheilinus-chlorourus.toml",
            "closing_ma",
        ),
    ] {
        let (single, _) = ok(jawlink().args([
            "run",
            &format!("fixtures/specimens/{set}"),
            "--format",
            "csv",
        ]));
        let mapped = kt(mech, &csv, key);
        let alone = kt(mech, &single, key);
        assert_close(&mapped[..2], &alone[..2], 1e-3);
    }
}

#[test]
fn a_map_naming_a_landmark_the_file_lacks_names_both() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.toml");
    std::fs::write(
        &map,
        "[map.opercular]\nopercle_hyomandibula = 9\nopercle_interopercle = 10\ninteropercle_retroarticular = 11\nquadrate_articular = 25\n",
    )
    .unwrap();
    let out = jawlink()
        .args(["run", "fixtures/tps/labrid-head-18.tps", "--map"])
        .arg(&map)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = flat(&out.stderr);
    assert!(stderr.contains("map.toml:5"), "{stderr}");
    assert!(
        stderr.contains("`quadrate_articular` is landmark 25"),
        "{stderr}"
    );
    assert!(stderr.contains("it has 18 landmarks"), "{stderr}");
    // A key that is not the mechanism's landmark: an error at the map's line.
    std::fs::write(&map, "[map.oral]\nquadrate_articulr = 5\n").unwrap();
    let out = jawlink()
        .args(["run", "fixtures/tps/labrid-head-18.tps", "--map"])
        .arg(&map)
        .output()
        .unwrap();
    let stderr = flat(&out.stderr);
    assert!(
        stderr.contains("did you mean `quadrate_articular`"),
        "{stderr}"
    );
}

#[test]
fn maps_read_landmark_names_of_a_csv_and_live_inside_sets() {
    let dir = tempfile::tempdir().unwrap();
    // A lab's own names for the oral four-bar joints, two fish of two species, a site column.
    let csv = dir.path().join("lab.csv");
    std::fs::write(
        &csv,
        "specimen,species,site,landmark,x,y\n\
         f1,Cheilinus chlorourus,reef,jaw joint,5.8,2.4\nf1,Cheilinus chlorourus,reef,coronoid,4.6,2.64\n\
         f1,Cheilinus chlorourus,reef,maxilla head,4.12,3.0\nf1,Cheilinus chlorourus,reef,nasal base,5.2,3.48\n\
         f1,Cheilinus chlorourus,reef,eye,4.0,4.0\n\
         f2, Labrus bergylta ,lagoon,jaw joint,5.8,2.4\nf2, Labrus bergylta ,lagoon,coronoid,4.6,2.64\n\
         f2, Labrus bergylta ,lagoon,maxilla head,4.12,3.0\nf2, Labrus bergylta ,lagoon,nasal base,5.2,3.48\n",
    )
    .unwrap();
    let map = dir.path().join("names.toml");
    std::fs::write(
        &map,
        "[map.oral]\nquadrate_articular = \"jaw joint\"\nlower_jaw_maxilla = \"coronoid\"\nmaxilla_nasal = \"maxilla head\"\nnasal_neurocranium = \"nasal base\"\n",
    )
    .unwrap();
    let (out, _) = ok(jawlink()
        .arg("run")
        .arg(&csv)
        .arg("--map")
        .arg(&map)
        .args(["--format", "csv"]));
    assert_eq!(
        column(&out, "species"),
        ["Cheilinus chlorourus", "Labrus bergylta"]
    );
    assert_eq!(column(&out, "site"), ["reef", "lagoon"]);
    let kt = numbers(&column(&out, "kt"));
    assert!(
        (kt[0] - 1.12402).abs() < 1e-4 && (kt[1] - kt[0]).abs() < 1e-12,
        "{kt:?}"
    );
    // The same map inside a specimen set: `[map]` instead of `mechanism`.
    let set = dir.path().join("set.toml");
    std::fs::write(
        &set,
        format!(
            "species = \"Cheilinus chlorourus\"\n{}\n[[specimens]]\nid = \"f1\"\n[specimens.landmarks]\n\"jaw joint\" = [5.8, 2.4]\ncoronoid = [4.6, 2.64]\n\"maxilla head\" = [4.12, 3.0]\n\"nasal base\" = [5.2, 3.48]\n",
            std::fs::read_to_string(&map).unwrap()
        ),
    )
    .unwrap();
    let (out, _) = ok(jawlink().arg("run").arg(&set).args(["--format", "csv"]));
    assert!((numbers(&column(&out, "kt"))[0] - kt[0]).abs() < 1e-12);
}

/// A joint's coordinates in a specimen-set fixture.
fn joints(set: &str, names: &[&str]) -> Vec<[[f64; 2]; 4]> {
    let doc: toml::Table = std::fs::read_to_string(root().join(set))
        .unwrap()
        .parse()
        .unwrap();
    doc["specimens"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let l = s["landmarks"].as_table().unwrap();
            let p = |n: &str| {
                let a = l[n].as_array().unwrap();
                [a[0].as_float().unwrap(), a[1].as_float().unwrap()]
            };
            [p(names[0]), p(names[1]), p(names[2]), p(names[3])]
        })
        .collect()
}

#[test]
fn caliper_tables_with_anatomical_names_match_the_landmark_runs() {
    // Each preset, its fixture's joints measured by hand (law of cosines inputs: distances
    // and the starting angle between the fixed link and the input link) into a caliper CSV.
    let cases = [
        (
            "oral",
            "fixtures/specimens/oral-cheilinus-chlorourus.toml",
            [
                "quadrate_articular",
                "lower_jaw_maxilla",
                "maxilla_nasal",
                "nasal_neurocranium",
            ],
            [
                "fixed_length",
                "lower_jaw_length",
                "maxilla_length",
                "nasal_length",
            ],
        ),
        (
            "opercular",
            "fixtures/specimens/opercular-cheilinus-chlorourus.toml",
            [
                "opercle_hyomandibula",
                "opercle_interopercle",
                "interopercle_retroarticular",
                "quadrate_articular",
            ],
            [
                "suspensorium_length",
                "opercle_length",
                "interopercle_length",
                "lower_jaw_length",
            ],
        ),
        (
            "hyoid",
            "fixtures/specimens/hyoid-cheilinus-chlorourus.toml",
            [
                "craniovertebral",
                "interhyal",
                "hyoid_sternohyoideus",
                "sternohyoideus_cleithrum",
            ],
            [
                "pectoral_girdle_length",
                "neurocranium_length",
                "hyoid_length",
                "sternohyoideus_length",
            ],
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (mechanism, set, names, columns) in cases {
        let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let mut csv = format!("specimen,{},input_angle_deg\n", columns.join(","));
        for (i, [p0, a, b, p1]) in joints(set, &names).into_iter().enumerate() {
            // Angle from the fixed link (p0 → p1) to the input link (p0 → a), counterclockwise.
            let ground = (p1[1] - p0[1]).atan2(p1[0] - p0[0]);
            let input = (a[1] - p0[1]).atan2(a[0] - p0[0]);
            let mut angle = (input - ground).to_degrees();
            if angle > 180.0 {
                angle -= 360.0;
            } else if angle <= -180.0 {
                angle += 360.0;
            }
            csv += &format!(
                "{},{},{},{},{},{angle}\n",
                i + 1,
                dist(p0, p1),
                dist(p0, a),
                dist(a, b),
                dist(b, p1)
            );
        }
        let path = dir.path().join(format!("{mechanism}.csv"));
        std::fs::write(&path, &csv).unwrap();
        let doc: toml::Table = std::fs::read_to_string(root().join(set))
            .unwrap()
            .parse()
            .unwrap();
        let mut args = vec![
            "run".to_owned(),
            path.to_str().unwrap().to_owned(),
            "-m".into(),
            mechanism.into(),
        ];
        for (k, v) in doc
            .get("parameters")
            .and_then(|p| p.as_table())
            .into_iter()
            .flatten()
        {
            args.push("-p".into());
            args.push(format!("{k}={v}"));
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let from_lengths = kt_of(&args);
        let from_landmarks = kt_of(&["run", set]);
        // Mirrored (right-facing) specimens are built from lengths in the left-facing frame:
        // KT magnitudes agree.
        assert_close(&from_lengths, &from_landmarks, 1e-9);
    }
}

#[test]
fn a_role_name_is_never_a_silent_swap() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("westneat.csv");
    // A published table copied with the literature's roles (nasal = coupler): warned.
    std::fs::write(
        &csv,
        "specimen,ground_length,input_length,coupler_length,output_length,input_angle_deg\nL1,1.2355,1.2238,1.1819,0.6,49.635\n",
    )
    .unwrap();
    let out = jawlink()
        .arg("run")
        .arg(&csv)
        .args(["-m", "oral", "--format", "csv"])
        .output()
        .unwrap();
    let stderr = flat(&out.stderr);
    assert!(
        stderr.contains("engineering roles in mechanism `oral`"),
        "{stderr}"
    );
    assert!(
        stderr.contains("`coupler_length` is the maxilla, `output_length` is the nasal"),
        "{stderr}"
    );
    // Both names of one link: an error, not a choice.
    std::fs::write(
        &csv,
        "specimen,fixed_length,lower_jaw_length,maxilla_length,coupler_length,nasal_length,input_angle_deg\nL1,1.2355,1.2238,0.6,0.6,1.1819,49.635\n",
    )
    .unwrap();
    let out = jawlink()
        .arg("run")
        .arg(&csv)
        .args(["-m", "oral"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(flat(&out.stderr).contains("are the same parameter"));
}

#[test]
fn tidy_outputs_long_per_mechanism_and_without_steps() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = jawlink()
        .args([
            "run",
            "fixtures/tps/labrid-head-18.tps",
            "fixtures/bad/missing-landmark.toml",
        ])
        .args([
            "--map",
            "fixtures/maps/labrid-head-18.toml",
            "--units",
            "cm",
            "--no-steps",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        run.status.code(),
        Some(1),
        "one specimen of the bad set fails"
    );
    let read = |name: &str| std::fs::read_to_string(out.join(name)).unwrap();
    assert!(!out.join("steps.csv").exists());
    let json: serde_json::Value = serde_json::from_str(&read("results.json")).unwrap();
    assert!(json["specimens"][0].get("steps").is_none());
    // Long: one row per specimen and numeric key, with its unit.
    let long = read("summary-long.csv");
    // The tpsDig `IMAGE=` names reach every tidy output as an `image` column.
    assert!(long.starts_with("set,specimen,species,mechanism,key,value,unit,image\n"));
    assert!(long.contains(",cheilinus-chlorourus-01.jpg\n"));
    assert!(
        long.lines()
            .any(|l| l.contains(",jaw-lever,out_lever,") && l.contains(",cm,cheilinus-"))
    );
    // One summary per mechanism, each with only its own columns.
    let oral = read("summary-oral.csv");
    assert!(
        oral.lines().count() == 4 && !oral.contains("closing_ma"),
        "{oral}"
    );
    assert!(read("summary-jaw-lever.csv").contains("closing_ma"));
    // The wide summary keeps the failed specimen.
    let summary = read("summary.csv");
    assert_eq!(
        column(&summary, "status")
            .iter()
            .filter(|s| *s == "failed")
            .count(),
        1
    );
    assert!(column(&summary, "units").iter().any(|u| u == "cm"));
}

#[test]
fn errors_say_how_far_the_motion_got_and_check_still_shows_the_geometry() {
    let set = "fixtures/specimens/oral-cheilinus-chlorourus.toml";
    let out = jawlink()
        .args(["run", set, "-p", "input_rotation_deg=120"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = flat(&out.stderr);
    assert!(
        stderr.contains(
            "the lower jaw reaches a limit position after 43.2° of the 120° of rotation asked"
        ),
        "{stderr}"
    );
    let out = jawlink()
        .args(["check", set, "-p", "input_rotation_deg=120"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("Grashof type double_rocker): motion failed"),
        "{stdout}"
    );
    assert!(stdout.contains("maxilla       bone"), "{stdout}");
    // A full turn or more is refused, naming the parameter.
    let out = jawlink()
        .args(["run", set, "-p", "input_rotation_deg=-360"])
        .output()
        .unwrap();
    assert!(flat(&out.stderr).contains("less than a full turn"));
}

#[test]
fn a_misspelt_linkage_key_names_the_closest() {
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(root().join("fixtures/specimens/user-oral-gape-cheilinus.toml"))
            .unwrap()
            .replace("\nopening =", "\nopenin =");
    let set = dir.path().join("typo.toml");
    std::fs::write(&set, text).unwrap();
    let out = jawlink().arg("run").arg(&set).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(flat(&out.stderr).contains("did you mean `opening`?"));
}

#[test]
fn species_are_trimmed_and_case_only_differences_warned() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("survey.csv");
    let mut text = String::from("specimen,species,landmark,x,y\n");
    for (id, species) in [
        ("a", "Cheilinus chlorourus "),
        ("b", " Cheilinus chlorourus"),
        ("c", "cheilinus chlorourus"),
    ] {
        for (l, x, y) in [
            (1, 5.8, 2.4),
            (2, 4.6, 2.64),
            (3, 4.12, 3.0),
            (4, 5.2, 3.48),
        ] {
            text += &format!("{id},{species},{l},{x},{y}\n");
        }
    }
    std::fs::write(&csv, text).unwrap();
    let (out, stderr) = ok(jawlink()
        .arg("survey")
        .arg(&csv)
        .args(["-m", "oral", "--format", "csv"]));
    assert!(stderr.contains("differ only in case"), "{stderr}");
    let n: Vec<String> = out
        .lines()
        // The oral headline KT: `maxillary_kt`, with its alias `kt` in the last column.
        .filter(|l| l.ends_with(",kt"))
        .map(|l| l.split(',').nth(3).unwrap().to_owned())
        .collect();
    assert_eq!(n, ["2", "1"], "{out}");
}

/// A caliper table may measure a specimen more than once (a `replicate` column, as in the
/// landmark CSV): each row runs and says which measurement it is, a survey counts the
/// specimen once (the mean of its measurements), and `repeatability` groups them.
#[test]
fn repeated_caliper_measurements_are_replicates_not_duplicates() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("calipers.csv");
    std::fs::write(
        &table,
        "specimen,replicate,suspensorium_length,interopercle_length,opercle_length,lower_jaw_length,diagonal\n\
         t,1,7.309,6.91,4.7918,0.895,7.2\n\
         t,2,7.31,6.9,4.79,0.9,7.2\n\
         u,1,7.0,6.5,4.5,0.85,6.9\n\
         u,2,7.02,6.49,4.52,0.86,6.9\n",
    )
    .unwrap();
    let run = |command: &str| {
        ok(jawlink()
            .arg(command)
            .arg(&table)
            .args(["-m", "opercular", "--species", "Gasterosteus aculeatus"])
            .args(["--format", "csv"]))
        .0
    };
    let summary = run("run");
    assert_eq!(column(&summary, "replicate"), ["1", "2", "1", "2"]);
    assert_eq!(column(&summary, "status"), ["ok"; 4]);
    let kt = numbers(&column(&summary, "kt"));
    let survey = run("survey");
    let line = rows(&survey)
        .into_iter()
        .find(|r| r[2] == "opercular_kt" && r[6] == "kt")
        .expect("the opercular_kt row, alias kt");
    assert_eq!(line[3], "2", "two specimens, not four rows: {line:?}");
    let mean = ((kt[0] + kt[1]) / 2.0 + (kt[2] + kt[3]) / 2.0) / 2.0;
    assert_close(&[line[4].parse().unwrap()], &[mean], 1e-12);
    let (text, _) = ok(jawlink()
        .arg("repeatability")
        .arg(&table)
        .args(["-m", "opercular"]));
    assert!(
        text.contains("2 specimens, 2 digitized more than once"),
        "{text}"
    );
}

/// The bundled published test example (Thompson et al. 2017's KT code,
/// `fixtures/csv/thompson-2017-test-example.csv`) runs from its caliper table and gives the
/// opercular preset's KT for those lengths; the preset's agreement with the authors' method
/// is `oral-hyoid`'s `stickleback_test_example_of_thompson_et_al_2017`.
#[test]
fn the_bundled_stickleback_test_example_runs_from_its_table() {
    use linkage_core::mechanism::{Mechanism, ParamValue, Specimen};
    let (summary, _) = ok(jawlink()
        .args(["run", "fixtures/csv/thompson-2017-test-example.csv"])
        .args(["-m", "opercular", "--format", "csv"]));
    let kt = numbers(&column(&summary, "opercular_kt"));
    let mut s = Specimen::new("t");
    for (k, v) in [
        ("suspensorium_length", 7.309),
        ("opercle_length", 4.7918),
        ("interopercle_length", 6.91),
        ("lower_jaw_length", 0.895),
        ("diagonal", 7.2),
    ] {
        s.parameters.insert(k, ParamValue::Number(v));
    }
    let preset = oral_hyoid::OPERCULAR.simulate(&s).unwrap();
    assert_close(&kt, &[preset.summary_value("opercular_kt").unwrap()], 1e-15);
}
