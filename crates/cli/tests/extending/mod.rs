//! docs/extending.md runs: every command line of its declared example, exactly as written,
//! and its coded example (crates/oral-hyoid/examples/cranial_elevation.rs) through a registry
//! that lists it on one more line, giving the declared linkage's numbers.

use super::{jawlink, output, root};

#[path = "../../../oral-hyoid/examples/cranial_elevation.rs"]
mod cranial_elevation;

/// The `$ jawlink ...` lines of the guide's console blocks.
fn guide_commands() -> Vec<Vec<String>> {
    let guide = std::fs::read_to_string(root().join("docs/extending.md")).unwrap();
    guide
        .lines()
        .filter_map(|l| l.strip_prefix("$ jawlink "))
        .map(|l| l.split_whitespace().map(str::to_owned).collect())
        .collect()
}

#[test]
fn the_guides_declared_example_runs_as_written() {
    let commands = guide_commands();
    assert!(commands.len() >= 4, "{commands:?}");
    for args in commands {
        let (code, stdout, stderr) = output(jawlink().args(&args));
        assert_eq!(code, Some(0), "jawlink {}: {stderr}", args.join(" "));
        assert!(
            !stderr.contains("error"),
            "jawlink {}: {stderr}",
            args.join(" ")
        );
        assert!(
            stdout.contains("cranial-elevation"),
            "jawlink {}: {stdout}",
            args.join(" ")
        );
    }
}

/// `(specimen, hyoid_kt)` of a `run --format csv` summary.
fn hyoid_kts(csv: &str) -> Vec<(String, f64)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (s, kt) = (col("specimen"), col("hyoid_kt"));
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (cells[s].to_owned(), cells[kt].parse().unwrap())
        })
        .collect()
}

#[test]
fn the_guides_coded_preset_runs_from_one_registry_line() {
    use cranial_elevation::CRANIAL_ELEVATION;
    use linkage_core::mechanism::Mechanism;
    // The registry with the coded preset on one more line.
    let registry: &'static [&'static dyn Mechanism] = Box::leak(
        jawlink::registry::MECHANISMS
            .iter()
            .copied()
            .chain([&CRANIAL_ELEVATION as &dyn Mechanism])
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    );
    let path = root().join("fixtures/csv/lepomis-cranial-elevation.csv");
    let opts = formats::ReadOptions {
        mechanism: Some("cranial-elevation".into()),
        units: Some("cm".into()),
        ..Default::default()
    };
    let input = formats::open(path.to_str().unwrap(), &opts).unwrap();
    let set = jawlink::validation::prepare(registry, input.header, &[]).unwrap();
    let coded: Vec<(String, f64)> = input
        .specimens
        .map(|raw| {
            let s = jawlink::validation::specimen(&set, &raw.unwrap()).unwrap();
            let r = set.mechanism.get().simulate(&s).unwrap();
            (s.id.clone(), r.summary_value("hyoid_kt").unwrap())
        })
        .collect();
    // The declared linkage, run by the binary on the same file.
    let (code, stdout, stderr) = output(jawlink().args([
        "run",
        "fixtures/csv/lepomis-cranial-elevation.csv",
        "--linkage",
        "fixtures/linkages/cranial-elevation.toml",
        "-m",
        "cranial-elevation",
        "--units",
        "cm",
        "--format",
        "csv",
    ]));
    assert_eq!(code, Some(0), "{stderr}");
    let declared = hyoid_kts(&stdout);
    assert_eq!(coded.len(), 3);
    assert_eq!(coded.len(), declared.len());
    for ((a, x), (b, y)) in coded.iter().zip(&declared) {
        assert_eq!(a, b);
        assert!((x - y).abs() <= 1e-9 * (1.0 + x.abs()), "{a}: {x} vs {y}");
    }
}
