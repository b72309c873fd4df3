//! `--keys` computes only what the keys need (issue 21 capability 9): the mechanism
//! summarizes the wanted keys alone (`Mechanism::summarize_keys_into`), and every key of such
//! a run still reads exactly as in the full run.

use super::{csv_rows, fixtures, jawlink, output};

/// The summary key columns of a `run -f csv` header: those after `mechanism`, before the
/// run's own columns (`units`, `status`) and the inputs' grouping columns.
fn key_columns(csv: &str) -> Vec<String> {
    let header = csv.lines().next().unwrap_or_default();
    header
        .split(',')
        .skip_while(|c| *c != "mechanism")
        .skip(1)
        .take_while(|c| !matches!(*c, "units" | "status"))
        .map(str::to_owned)
        .collect()
}

#[test]
fn every_key_alone_reads_as_in_the_full_run_for_every_bundled_set() {
    let mut checked = 0;
    for set in fixtures("fixtures/specimens", ".toml") {
        // With the joint reactions too, where the mechanism computes them.
        for params in [&[][..], &["-p", "joint_reactions=ends"][..]] {
            let (code, full, _) = output(jawlink().args(["run", &set, "-f", "csv"]).args(params));
            if code != Some(0) {
                assert!(!params.is_empty(), "{set}: the full run fails");
                continue;
            }
            let full_rows = csv_rows(&full);
            let keys = key_columns(&full);
            assert!(!keys.is_empty(), "{set}: no key columns in {full}");
            for key in &keys {
                let (code, one, err) = output(
                    jawlink()
                        .args(["run", &set, "-f", "csv", "--keys", key])
                        .args(params),
                );
                assert_eq!(code, Some(0), "{set} --keys {key} {params:?}: {err}");
                assert_eq!(
                    key_columns(&one),
                    std::slice::from_ref(key),
                    "{set} --keys {key}"
                );
                let rows = csv_rows(&one);
                assert_eq!(rows.len(), full_rows.len(), "{set} --keys {key}");
                for (r, f) in rows.iter().zip(&full_rows) {
                    assert_eq!(r["specimen"], f["specimen"]);
                    // The same text: the same f64, to the last bit.
                    assert_eq!(
                        r[key], f[key],
                        "{set} {params:?}: `{key}` of specimen {}",
                        f["specimen"]
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000, "only {checked} values checked");
}

/// With `--digitization-error`, the summary CSV's error columns are those of the keys the
/// run reports: `--keys kt` gives `kt_sd,kt_q025,kt_q975` (the values of uncertainty.csv),
/// and without joint reactions no joint-force error columns (empty in every row).
#[test]
fn error_columns_follow_the_reported_keys() {
    let dir = tempfile::tempdir().unwrap();
    let set = "fixtures/specimens/opercular-sciaenops-ocellatus.toml";
    let errors = ["--digitization-error", "0.02", "--replicates", "200"];
    let (code, one, err) = output(
        jawlink()
            .args(["run", set, "-f", "csv", "--keys", "kt"])
            .args(errors)
            .arg("-o")
            .arg(dir.path()),
    );
    assert_eq!(code, Some(0), "{err}");
    let header = one.lines().next().unwrap();
    assert!(
        header.ends_with(",units,status,error,kt_sd,kt_q025,kt_q975"),
        "{header}"
    );
    let uncertainty = std::fs::read_to_string(dir.path().join("uncertainty.csv")).unwrap();
    let by_specimen: std::collections::BTreeMap<String, _> = csv_rows(&uncertainty)
        .into_iter()
        .filter(|r| r["key"] == "kt")
        .map(|r| (r["specimen"].clone(), r))
        .collect();
    let rows = csv_rows(&one);
    assert!(!rows.is_empty());
    for r in &rows {
        let u = &by_specimen[&r["specimen"]];
        assert!(!r["kt_sd"].is_empty(), "{r:?}");
        let (a, b): (f64, f64) = (r["kt_sd"].parse().unwrap(), u["sd"].parse().unwrap());
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    }
    let (code, full, err) = output(jawlink().args(["run", set, "-f", "csv"]).args(errors));
    assert_eq!(code, Some(0), "{err}");
    let header = full.lines().next().unwrap();
    assert!(header.contains(",opercular_kt_sd,"), "{header}");
    assert!(!header.contains("joint_force"), "{header}");
}
