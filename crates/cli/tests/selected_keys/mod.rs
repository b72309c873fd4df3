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
