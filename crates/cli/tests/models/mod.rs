//! `decouple --model` (issue 22, capability 8): models of several predictors, and the
//! intercept-only test that the mean difference across species is 0, reported by default.

use super::{fixtures, jawlink, output};

fn run(extra: &[&str]) -> (Option<i32>, String, String) {
    output(
        jawlink()
            .arg("decouple")
            .args(fixtures("fixtures/decoupling", ".toml"))
            .args([
                "--tree",
                "fixtures/decoupling/tree.nwk",
                "--covariates",
                "fixtures/decoupling/covariates.csv",
                "--permutations",
                "9",
                "--lambda",
            ])
            .args(extra),
    )
}

fn model<'a>(v: &'a serde_json::Value, formula: &str, method: &str) -> &'a serde_json::Value {
    v["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["model"] == formula && m["method"] == method)
        .unwrap_or_else(|| panic!("{formula} {method}"))
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn models_of_several_predictors_and_the_mean_difference() {
    let (code, stdout, stderr) = run(&[
        "--model",
        "difference ~ diet_breadth + body_length_cm",
        "--model",
        "difference ~ diet_breadth",
        "--format",
        "json",
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // difference ~ 1 by OLS: the mean of the species' differences, SE sd/√n (by hand).
    let d: Vec<f64> = v["species"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["difference"].as_f64())
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let ols = model(&v, "difference ~ 1", "ols");
    let c = &ols["coefficients"][0];
    assert_eq!(c["term"], "(intercept)");
    assert!((num(&c["estimate"]) - mean).abs() < 1e-12);
    assert!((num(&c["se"]) - sd / n.sqrt()).abs() < 1e-12);
    assert_eq!(ols["df"], 5);
    // By PGLS-BM: the intercept-only likelihood is the signal's ℓ(λ = 1) of the difference.
    let bm = model(&v, "difference ~ 1", "pgls_bm");
    let signal = v["signal"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["quantity"] == "difference")
        .unwrap();
    assert!(
        (num(&bm["log_likelihood"]) - num(&signal["lambda"]["log_likelihood_lambda_1"])).abs()
            < 1e-9
    );
    // One predictor: the regression's numbers.
    let reg = v["regressions"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| {
            r["response"] == "difference"
                && r["predictor"] == "diet_breadth"
                && r["method"] == "pgls_bm"
        })
        .unwrap();
    let one = model(&v, "difference ~ diet_breadth", "pgls_bm");
    assert!((num(&one["coefficients"][1]["estimate"]) - num(&reg["slope"])).abs() < 1e-12);
    assert!((num(&one["coefficients"][1]["se"]) - num(&reg["slope_se"])).abs() < 1e-12);
    // Two predictors: five species have a body length; PIC has no intercept and equals PGLS-BM.
    let two = "difference ~ diet_breadth + body_length_cm";
    let (pic, bm2) = (model(&v, two, "pic"), model(&v, two, "pgls_bm"));
    assert_eq!(pic["n"], 5);
    assert_eq!(pic["coefficients"].as_array().unwrap().len(), 2);
    assert_eq!(bm2["coefficients"].as_array().unwrap().len(), 3);
    for k in 0..2 {
        let (a, b) = (&pic["coefficients"][k], &bm2["coefficients"][k + 1]);
        assert!((num(&a["estimate"]) - num(&b["estimate"])).abs() < 1e-10);
        assert!((num(&a["se"]) - num(&b["se"])).abs() < 1e-10);
    }
    assert!(model(&v, two, "pgls_lambda")["lambda_interval"]["low"].is_number());
}

#[test]
fn the_mean_difference_line_and_models_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stdout, stderr) = output(
        jawlink()
            .arg("decouple")
            .args(fixtures("fixtures/decoupling", ".toml"))
            .arg("--out")
            .arg(dir.path()),
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stdout.contains("  difference ~ 1 ols (n 6): (intercept) "),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.path().join("models.csv")).unwrap();
    assert!(csv.starts_with("model,response,method,n,term,estimate,se,t,df,p,log_likelihood,aic,r_squared,sigma2,lambda,lambda_ci_low,lambda_ci_high,note\n"));
    assert_eq!(csv.lines().count(), 2, "{csv}");
    assert!(csv.lines().all(|l| l.split(',').count() == 18));
    // A name that is nothing known: exit 2, the names it could be.
    let (code, _, stderr) = run(&["--model", "difference ~ gape"]);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("`gape` is none of difference, oral:maxillary_kt, pharyngeal:kt, diet_breadth, body_length_cm"), "{stderr}");
}

/// Issue 22, capability 9: beside each plain PGLS-BM of a species mean, the fit with each
/// species' SE² of its mean as a known variance (`pgls_bm_me`); with the same SE² entered
/// by hand the comparative crate's fit is tested against R.
#[test]
fn known_variance_fits_sit_beside_the_plain_ones() {
    let (code, stdout, stderr) = run(&["--format", "json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = v["regressions"].as_array().unwrap();
    let plain: Vec<_> = rows.iter().filter(|r| r["method"] == "pgls_bm").collect();
    let me: Vec<_> = rows
        .iter()
        .filter(|r| r["method"] == "pgls_bm_me")
        .collect();
    // Every response here is a species mean (a, b or the difference): one each.
    assert_eq!(plain.len(), me.len());
    for (p, m) in plain.iter().zip(&me) {
        assert_eq!(
            (&p["response"], &p["predictor"], &p["n"]),
            (&m["response"], &m["predictor"], &m["n"])
        );
        for k in ["slope", "slope_se", "log_likelihood", "sigma2"] {
            assert!(m[k].as_f64().is_some_and(f64::is_finite), "{k}: {m}");
        }
        // The sampling variance is modelled: the fit is not the plain one.
        assert_ne!(p["slope"], m["slope"]);
    }
}
