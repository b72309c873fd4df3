//! `jawlink decouple --tree FILE` with several trees in FILE (a posterior sample, as Newick
//! trees one after another or a Nexus `TREES` block; issue 22, capability 10): the tables
//! are on the first tree; every across-species fit that uses the tree (those of each
//! analysis, the known-variance PGLS and every `--model`) is run again on each tree, and the distribution of each estimate over the trees (mean, SD, 2.5 and 97.5 %
//! quantiles) goes to `trees.csv`, the JSON `trees` array and one table line per fit.

use std::fmt::Write as _;
use std::io::Write as _;

use comparative::regression::Fit;
use comparative::tree::Tree;
use comparative::uncertainty::Summary;
use serde_json::{Value, json};

use comparative::model::ModelFit;

use super::decouple::{Decoupling, RegressionRow, fit_all, known_variance_row};
use super::models::{self, Formula, ModelRow};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// One estimate of one fit over the trees.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeEstimate {
    /// Response.
    pub response: String,
    /// Predictor; for a `--model`, its right-hand side (`1`, `x1 + x2`); empty for a signal.
    pub predictor: String,
    /// Method key.
    pub method: &'static str,
    /// Estimate: `slope`, `slope_se`, `p`, `intercept`, `r_squared`, `aic` or `lambda` of
    /// a fit; `k`, its permutation `p`, or `lambda` of the signal; for a `--model`, `<term>`, `<term>_se` and
    /// `<term>_p` of each coefficient (`(intercept)` among them), `r_squared`, `aic` and
    /// `lambda`.
    pub estimate: String,
    /// Trees in the file.
    pub trees: usize,
    /// Trees on which the fit gave the estimate.
    pub fitted: usize,
    /// Its distribution over those trees.
    pub summary: Summary,
    /// Whether the table shows it: a slope, a signal, a model's coefficient.
    pub shown: bool,
}

/// The estimates of a fit, by name.
fn estimates(f: &Fit) -> [(&'static str, Option<f64>); 7] {
    [
        ("slope", Some(f.slope)),
        ("slope_se", Some(f.se)),
        ("p", f.p()),
        ("intercept", f.intercept),
        ("r_squared", f.r_squared),
        ("aic", f.aic()),
        (
            "lambda",
            f.lambda.filter(|_| f.method.key() == "pgls_lambda"),
        ),
    ]
}

/// The estimates of a model fit, by name: each coefficient's estimate, SE and p, then the
/// fit's R², AIC and (PGLS-λ) λ; `true` for the coefficients' estimates.
fn model_estimates(r: &ModelRow, f: &ModelFit) -> Vec<(String, bool, Option<f64>)> {
    let mut out = Vec::new();
    let intercept = f.intercept.map(|c| ("(intercept)", c));
    let slopes = r
        .formula
        .terms
        .iter()
        .map(String::as_str)
        .zip(f.slopes.iter().copied());
    for (term, c) in intercept.into_iter().chain(slopes) {
        out.push((term.to_owned(), true, Some(c.estimate)));
        out.push((format!("{term}_se"), false, Some(c.se)));
        out.push((format!("{term}_p"), false, c.p(f.df)));
    }
    out.push(("r_squared".into(), false, f.r_squared));
    out.push(("aic".into(), false, f.aic()));
    out.push((
        "lambda".into(),
        false,
        f.lambda.filter(|_| r.method == "pgls_lambda"),
    ));
    out
}

/// What names an estimate over the trees: (response, predictor, method, estimate).
type EstimateKey = (String, String, &'static str, String);

/// Every fit of `d` that uses the tree (all but OLS: those of each analysis, the
/// known-variance PGLS and every `--model`), and the signal of each quantity (Blomberg's K
/// and its p from `permutations` shuffles seeded by `seed`;
/// Pagel's λ with `lambda`; predictor empty, methods `blomberg_k` and `pagel_lambda`), run
/// on each of `trees`, summarized.
pub fn across_trees(
    d: &Decoupling,
    trees: &[Tree],
    (permutations, seed): (usize, u64),
    lambda: bool,
) -> Vec<TreeEstimate> {
    // (response, predictor, method, estimate) -> values, in the order first met.
    let mut order: Vec<(EstimateKey, bool)> = Vec::new();
    let mut values: Vec<Vec<f64>> = Vec::new();
    let analyses: Vec<&RegressionRow> =
        d.regressions.iter().filter(|r| r.method == "ols").collect();
    let known: Vec<&RegressionRow> = d
        .regressions
        .iter()
        .filter(|r| r.known_variances.is_some())
        .collect();
    // The models' formulas, each once, in the order fitted.
    let mut formulas: Vec<Formula> = Vec::new();
    for m in &d.models {
        if !formulas.contains(&m.formula) {
            formulas.push(m.formula.clone());
        }
    }
    // An estimate of one tree; absent and non-finite ones are left out.
    let mut push = |key: EstimateKey, shown: bool, v: Option<f64>| {
        let Some(v) = v.filter(|v| v.is_finite()) else {
            return;
        };
        let i = match order.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => {
                order.push((key, shown));
                values.push(Vec::new());
                order.len() - 1
            }
        };
        values[i].push(v);
    };
    let push_fit = |row: &RegressionRow, push: &mut dyn FnMut(_, bool, Option<f64>)| {
        let Ok(f) = &row.fit else { return };
        for (name, v) in estimates(f) {
            let key = (
                row.response.clone(),
                row.predictor.clone(),
                row.method,
                name.to_owned(),
            );
            push(key, name == "slope", v);
        }
    };
    for tree in trees {
        // The signal of each quantity: K with its permutation p, and λ.
        for r in super::signal_output::signal_all(d, tree, permutations, seed, lambda) {
            if let Ok(k) = &r.k {
                push(
                    (r.quantity.clone(), String::new(), "blomberg_k", "k".into()),
                    true,
                    Some(k.k),
                );
                push(
                    (r.quantity.clone(), String::new(), "blomberg_k", "p".into()),
                    false,
                    Some(k.p),
                );
            }
            if let Some(Ok(l)) = &r.lambda {
                push(
                    (
                        r.quantity.clone(),
                        String::new(),
                        "pagel_lambda",
                        "lambda".into(),
                    ),
                    true,
                    Some(l.lambda),
                );
            }
        }
        for a in &analyses {
            for row in fit_all(&a.response, &a.predictor, &a.points, Some(tree), lambda) {
                if row.method != "ols" {
                    push_fit(&row, &mut push);
                }
            }
        }
        for k in &known {
            let se2 = k.known_variances.as_deref().unwrap_or_default();
            let row = known_variance_row(&k.response, &k.predictor, &k.points, se2, tree);
            push_fit(&row, &mut push);
        }
        let (models, _) = models::fit_models(d, &formulas, Some(tree), lambda);
        for m in models.iter().filter(|m| m.method != "ols") {
            let Ok(f) = &m.fit else { continue };
            for (name, coefficient, v) in model_estimates(m, f) {
                let key = (
                    m.formula.response.clone(),
                    m.formula.right_hand_side(),
                    m.method,
                    name,
                );
                push(key, coefficient, v);
            }
        }
    }
    order
        .into_iter()
        .zip(values)
        .map(
            |(((response, predictor, method, estimate), shown), mut v)| TreeEstimate {
                response,
                predictor,
                method,
                estimate,
                trees: trees.len(),
                fitted: v.len(),
                summary: Summary::of(&mut v),
                shown,
            },
        )
        .collect()
}

/// Columns of `trees.csv`.
pub const TREES_HEADER: &str =
    "response,predictor,method,estimate,trees,fitted,mean,sd,q025,q975\n";

fn cell(out: &mut Vec<u8>, v: Option<f64>) {
    out.push(b',');
    if let Some(v) = v.filter(|v| v.is_finite()) {
        number(out, v);
    }
}

/// `trees.csv`: one row per fit and estimate.
pub fn trees_csv(rows: &[TreeEstimate]) -> Vec<u8> {
    let mut out = TREES_HEADER.as_bytes().to_vec();
    for r in rows {
        csv_field(&mut out, &r.response);
        out.push(b',');
        csv_field(&mut out, &r.predictor);
        let _ = write!(out, ",{},{},{},{}", r.method, r.estimate, r.trees, r.fitted);
        let s = r.summary;
        for v in [s.mean, s.sd, s.q025, s.q975] {
            cell(&mut out, v);
        }
        out.push(b'\n');
    }
    out
}

/// The JSON `trees` array: per fit and estimate `response, predictor, method, estimate,
/// trees, fitted, mean, sd, q025, q975`.
pub fn trees_json(rows: &[TreeEstimate]) -> Value {
    Value::Array(
        rows.iter()
            .map(|r| {
                json!({
                    "response": r.response, "predictor": r.predictor, "method": r.method,
                    "estimate": r.estimate, "trees": r.trees, "fitted": r.fitted,
                    "mean": r.summary.mean, "sd": r.summary.sd,
                    "q025": r.summary.q025, "q975": r.summary.q975,
                })
            })
            .collect(),
    )
}

fn opt(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or_else(|| "-".to_owned(), format_value)
}

/// The table's block: the slope of each fit over the trees (empty for one tree).
pub fn trees_block(rows: &[TreeEstimate]) -> String {
    let mut s = String::new();
    let Some(first) = rows.first() else {
        return s;
    };
    let _ = writeln!(
        s,
        "\nover the {} trees of the tree file (the tables above are on the first): slope of each fit, the signal (K; λ with --lambda) and each model's coefficients, mean, SD and 2.5-97.5% quantiles over the trees it fitted on (trees.csv has every estimate)",
        first.trees
    );
    for r in rows.iter().filter(|r| r.shown) {
        let what = if r.predictor.is_empty() {
            format!("{} {}", r.response, r.estimate)
        } else if r.estimate == "slope" {
            format!("{} ~ {} {}", r.response, r.predictor, r.method)
        } else {
            format!(
                "{} ~ {} {} {}",
                r.response, r.predictor, r.method, r.estimate
            )
        };
        let _ = writeln!(
            s,
            "  {what}: {} ± {} [{}, {}] ({} of {} trees)",
            opt(r.summary.mean),
            opt(r.summary.sd),
            opt(r.summary.q025),
            opt(r.summary.q975),
            r.fitted,
            r.trees
        );
    }
    s
}
