//! Trees as published (issue 22, capability 10): a file of several trees (Newick one after
//! another, or Nexus with TRANSLATE) runs every fit on each tree; zero-length internal
//! branches are polytomies; zero-length tips that leave the covariance singular are an error
//! naming them.

use super::{fixtures, jawlink, output};

const TREE: &str = "(((Sciaenops_ocellatus:20,Micropogonias_undulatus:20):45,((Haemulon_sciurus:40,Lutjanus_griseus:40):15,Cheilinus_chlorourus:55):10):15,(Cichla_ocellaris:50,Oreochromis_niloticus:50):30);";

/// Three trees: the fixture's and two with other branch lengths and one other topology.
fn three() -> [String; 3] {
    [
        TREE.to_owned(),
        TREE.replace(":45,", ":35,").replace("_undulatus:20", "_undulatus:30").replace("_ocellatus:20", "_ocellatus:30"),
        "(((Sciaenops_ocellatus:20,Micropogonias_undulatus:20):40,(Haemulon_sciurus:40,(Lutjanus_griseus:30,Cheilinus_chlorourus:30):10):20):20,(Cichla_ocellaris:50,Oreochromis_niloticus:50):30);".to_owned(),
    ]
}

/// `decouple` of the bundled sets on the tree file `text` (with the covariates), `--out`
/// into a temporary directory: (exit code, stdout, stderr, the directory).
fn decouple(text: &str, extra: &[&str]) -> (Option<i32>, String, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trees.tre");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = output(
        jawlink()
            .arg("decouple")
            .args(fixtures("fixtures/decoupling", ".toml"))
            .arg("--tree")
            .arg(&path)
            .args([
                "--covariates",
                "fixtures/decoupling/covariates.csv",
                "--permutations",
                "9",
            ])
            .args(extra)
            .arg("--out")
            .arg(&out),
    );
    (code, stdout, stderr, dir)
}

/// The `pgls_bm` slope of `difference ~ diet_breadth` in a run's regressions.csv.
fn slope(dir: &tempfile::TempDir) -> f64 {
    let csv = std::fs::read_to_string(dir.path().join("out/regressions.csv")).unwrap();
    let row = csv
        .lines()
        .find(|l| l.starts_with("difference,diet_breadth,pgls_bm,"))
        .unwrap();
    row.split(',').nth(4).unwrap().parse().unwrap()
}

#[test]
fn several_trees_give_each_estimate_s_distribution() {
    let trees = three();
    // Each tree alone, for the numbers by hand.
    let single: Vec<f64> = trees
        .iter()
        .map(|t| {
            let (code, _, stderr, dir) = decouple(t, &[]);
            assert_eq!(code, Some(0), "{stderr}");
            slope(&dir)
        })
        .collect();
    let mean = single.iter().sum::<f64>() / 3.0;
    let sd = (single.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let (code, stdout, stderr, dir) = decouple(&trees.join("\n"), &["--lambda"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("the file holds 3 trees"), "{stderr}");
    assert!(
        stdout.contains("over the 3 trees of the tree file"),
        "{stdout}"
    );
    // The tables are on the first tree.
    assert_eq!(slope(&dir), single[0]);
    let csv = std::fs::read_to_string(dir.path().join("out/trees.csv")).unwrap();
    assert!(csv.starts_with("response,predictor,method,estimate,trees,fitted,mean,sd,q025,q975\n"));
    let row: Vec<&str> = csv
        .lines()
        .find(|l| l.starts_with("difference,diet_breadth,pgls_bm,slope,"))
        .unwrap()
        .split(',')
        .collect();
    assert_eq!((row[4], row[5]), ("3", "3"));
    let num = |i: usize| row[i].parse::<f64>().unwrap();
    assert!(
        (num(6) - mean).abs() < 1e-12 * mean.abs().max(1.0),
        "{row:?} {mean}"
    );
    assert!((num(7) - sd).abs() < 1e-12, "{row:?} {sd}");
    // Type-7 quantiles of three values lie between the smallest two and the largest two.
    let mut sorted = single.clone();
    sorted.sort_by(f64::total_cmp);
    assert!(num(8) >= sorted[0] && num(8) <= sorted[1]);
    assert!(num(9) >= sorted[1] && num(9) <= sorted[2]);
    // λ of the PGLS-λ fits and the contrasts are summarized too; OLS, which no tree changes, is not.
    assert!(csv.contains(",pgls_lambda,lambda,3,"));
    assert!(csv.contains(",pic,slope,3,"));
    assert!(!csv.contains(",ols,"));
    // And the signal of each quantity (no predictor).
    assert!(csv.contains("\ndifference,,blomberg_k,k,3,3,"), "{csv}");
    assert!(csv.contains("\ndifference,,blomberg_k,p,3,3,"), "{csv}");
    assert!(
        csv.contains("\ndifference,,pagel_lambda,lambda,3,3,"),
        "{csv}"
    );
    assert!(stdout.contains("  difference k: "), "{stdout}");
    // Nexus with a TRANSLATE table: the same trees, the same file.
    let names = [
        "Sciaenops_ocellatus",
        "Micropogonias_undulatus",
        "Haemulon_sciurus",
        "Lutjanus_griseus",
        "Cheilinus_chlorourus",
        "Cichla_ocellaris",
        "Oreochromis_niloticus",
    ];
    let mut nexus = String::from("#NEXUS\n[a posterior sample]\nBEGIN TREES;\n  TRANSLATE\n");
    let table: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(i, n)| format!("    {} {n}", i + 1))
        .collect();
    nexus.push_str(&table.join(",\n"));
    nexus.push_str(";\n");
    for (k, t) in trees.iter().enumerate() {
        let mut t = t.clone();
        for (i, n) in names.iter().enumerate() {
            t = t.replace(n, &(i + 1).to_string());
        }
        nexus.push_str(&format!("  TREE STATE_{k} = [&R] {t}\n"));
    }
    nexus.push_str("END;\n");
    let (code, _, stderr, nexus_dir) = decouple(&nexus, &["--lambda"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(nexus_dir.path().join("out/trees.csv")).unwrap(),
        csv
    );
}

/// The value in column `at` of the first row of `file` in a run's `--out` that starts with
/// `start`.
fn cell(dir: &tempfile::TempDir, file: &str, start: &str, at: usize) -> f64 {
    let csv = std::fs::read_to_string(dir.path().join("out").join(file)).unwrap();
    let row = csv
        .lines()
        .find(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("{start} in {csv}"));
    row.split(',').nth(at).unwrap().parse().unwrap()
}

/// The PGLS-BM estimate of `term` in `model` in a run's models.csv
/// (`model,response,method,n,term,estimate,...`).
fn coefficient(dir: &tempfile::TempDir, model: &str, term: &str) -> f64 {
    let csv = std::fs::read_to_string(dir.path().join("out/models.csv")).unwrap();
    let row: Vec<&str> = csv
        .lines()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|r| r[0] == model && r[2] == "pgls_bm" && r[4] == term)
        .unwrap_or_else(|| panic!("{model} {term} in {csv}"));
    row[5].parse().unwrap()
}

#[test]
fn known_variance_fits_and_models_are_run_on_every_tree() {
    let trees = three();
    let model = ["--model", "difference ~ diet_breadth + body_length_cm"];
    // Each tree alone: the known-variance slope (regressions.csv) and the PGLS-BM
    // coefficients of the models (models.csv: model,response,method,n,term,estimate,...).
    let mut single: Vec<[f64; 3]> = Vec::new();
    for t in &trees {
        let (code, _, stderr, dir) = decouple(t, &model);
        assert_eq!(code, Some(0), "{stderr}");
        single.push([
            cell(
                &dir,
                "regressions.csv",
                "difference,diet_breadth,pgls_bm_me,",
                4,
            ),
            coefficient(&dir, "difference ~ 1", "(intercept)"),
            coefficient(
                &dir,
                "difference ~ diet_breadth + body_length_cm",
                "body_length_cm",
            ),
        ]);
    }
    let (code, stdout, stderr, dir) = decouple(&trees.join("\n"), &model);
    assert_eq!(code, Some(0), "{stderr}");
    let rows = [
        "difference,diet_breadth,pgls_bm_me,slope,3,3,",
        "difference,1,pgls_bm,(intercept),3,3,",
        "difference,diet_breadth + body_length_cm,pgls_bm,body_length_cm,3,3,",
    ];
    for (i, start) in rows.iter().enumerate() {
        let mean = single.iter().map(|s| s[i]).sum::<f64>() / 3.0;
        let got = cell(&dir, "trees.csv", start, 6);
        assert!(
            (got - mean).abs() <= 1e-12 * mean.abs().max(1.0),
            "{start}: {got} vs {mean}"
        );
        // The three trees give three different values: the refit is not the first tree's.
        assert!(
            single[0][i] != single[1][i] && single[1][i] != single[2][i],
            "{single:?}"
        );
    }
    // The SE and p of every coefficient, and the fit's AIC, are there too.
    let csv = std::fs::read_to_string(dir.path().join("out/trees.csv")).unwrap();
    for start in [
        "difference,1,pgls_bm,(intercept)_se,3,3,",
        "difference,1,pgls_bm,(intercept)_p,3,3,",
        "difference,diet_breadth + body_length_cm,pic,diet_breadth,3,3,",
        "difference,diet_breadth + body_length_cm,pgls_bm,aic,3,3,",
        "difference,diet_breadth,pgls_bm_me,p,3,3,",
    ] {
        assert!(csv.contains(&format!("\n{start}")), "{start} in {csv}");
    }
    assert!(!csv.contains(",ols,"), "{csv}");
    // The table shows the models' coefficients over the trees.
    assert!(
        stdout.contains("  difference ~ 1 pgls_bm (intercept): "),
        "{stdout}"
    );
}

#[test]
fn zero_length_branches_as_published() {
    // A zero-length internal branch: the same fits as the polytomy it stands for.
    let zero = TREE.replace(
        "((Haemulon_sciurus:40,Lutjanus_griseus:40):15,Cheilinus_chlorourus:55):10",
        "(((Haemulon_sciurus:40,Lutjanus_griseus:40):0,Cheilinus_chlorourus:40):15):10",
    );
    let polytomy = TREE.replace(
        "((Haemulon_sciurus:40,Lutjanus_griseus:40):15,Cheilinus_chlorourus:55):10",
        "((Haemulon_sciurus:40,Lutjanus_griseus:40,Cheilinus_chlorourus:40):15):10",
    );
    let (code, _, stderr, a) = decouple(&zero, &[]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("1 zero-length internal branch(es) read as polytomies"),
        "{stderr}"
    );
    let (_, _, _, b) = decouple(&polytomy, &[]);
    assert_eq!(slope(&a), slope(&b));
    assert!(!a.path().join("out/trees.csv").exists());
    // Two zero-length sister tips: identical species, named.
    let singular = TREE.replace(
        "Sciaenops_ocellatus:20,Micropogonias_undulatus:20",
        "Sciaenops_ocellatus:0,Micropogonias_undulatus:0",
    );
    let (code, _, stderr, _) = decouple(&singular, &[]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("Sciaenops ocellatus, Micropogonias undulatus"),
        "{stderr}"
    );
    assert!(stderr.contains("singular"), "{stderr}");
    // One zero-length tip beside a sister is a tree like any other.
    let one = TREE.replace("Sciaenops_ocellatus:20", "Sciaenops_ocellatus:0");
    let (code, _, stderr, _) = decouple(&one, &["--lambda"]);
    assert_eq!(code, Some(0), "{stderr}");
}
