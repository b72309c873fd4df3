//! `jawlink decouple --tree FILE` with several trees in FILE (a posterior sample, as Newick
//! trees one after another or a Nexus `TREES` block; issue 22, capability 10): the tables
//! are on the first tree; every across-species fit that uses the tree is run again on each
//! tree, and the distribution of each estimate over the trees (mean, SD, 2.5 and 97.5 %
//! quantiles) goes to `trees.csv`, the JSON `trees` array and one table line per fit.

use std::fmt::Write as _;
use std::io::Write as _;

use comparative::regression::Fit;
use comparative::tree::Tree;
use comparative::uncertainty::Summary;
use serde_json::{Value, json};

use super::decouple::{Decoupling, fit_all};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// One estimate of one fit over the trees.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeEstimate {
    /// Response.
    pub response: String,
    /// Predictor.
    pub predictor: String,
    /// Method key.
    pub method: &'static str,
    /// Estimate: `slope`, `slope_se`, `p`, `intercept`, `r_squared`, `aic` or `lambda` of
    /// a fit; `k` or `lambda` of the signal.
    pub estimate: &'static str,
    /// Trees in the file.
    pub trees: usize,
    /// Trees on which the fit gave the estimate.
    pub fitted: usize,
    /// Its distribution over those trees.
    pub summary: Summary,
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

/// Every fit of `d` that uses the tree (all but OLS), and the signal of each quantity
/// (Blomberg's K; Pagel's λ with `lambda`; predictor empty, methods `blomberg_k` and
/// `pagel_lambda`), run on each of `trees`, summarized.
pub fn across_trees(d: &Decoupling, trees: &[Tree], lambda: bool) -> Vec<TreeEstimate> {
    // (response, predictor, method, estimate) -> values, in the order first met.
    let mut order: Vec<(String, String, &'static str, &'static str)> = Vec::new();
    let mut values: Vec<Vec<f64>> = Vec::new();
    let analyses: Vec<&super::decouple::RegressionRow> =
        d.regressions.iter().filter(|r| r.method == "ols").collect();
    let mut push = |key: (String, String, &'static str, &'static str), v: f64| {
        let i = match order.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                order.push(key);
                values.push(Vec::new());
                order.len() - 1
            }
        };
        values[i].push(v);
    };
    for tree in trees {
        // The signal of each quantity: K (its permutation p is the first tree's) and λ.
        for r in super::signal_output::signal_all(d, tree, 1, 0, lambda) {
            if let Ok(k) = &r.k {
                push((r.quantity.clone(), String::new(), "blomberg_k", "k"), k.k);
            }
            if let Some(Ok(l)) = &r.lambda {
                push(
                    (r.quantity.clone(), String::new(), "pagel_lambda", "lambda"),
                    l.lambda,
                );
            }
        }
        for a in &analyses {
            for row in fit_all(&a.response, &a.predictor, &a.points, Some(tree), lambda) {
                if row.method == "ols" {
                    continue;
                }
                let Ok(f) = &row.fit else { continue };
                for (name, v) in estimates(f) {
                    let Some(v) = v.filter(|v| v.is_finite()) else {
                        continue;
                    };
                    push(
                        (
                            row.response.clone(),
                            row.predictor.clone(),
                            row.method,
                            name,
                        ),
                        v,
                    );
                }
            }
        }
    }
    order
        .into_iter()
        .zip(values)
        .map(
            |((response, predictor, method, estimate), mut v)| TreeEstimate {
                response,
                predictor,
                method,
                estimate,
                trees: trees.len(),
                fitted: v.len(),
                summary: Summary::of(&mut v),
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
        "\nover the {} trees of the tree file (the tables above are on the first): slope of each fit and the signal (K; λ with --lambda), mean, SD and 2.5-97.5% quantiles over the trees it fitted on (trees.csv has every estimate)",
        first.trees
    );
    for r in rows
        .iter()
        .filter(|r| r.estimate == "slope" || r.predictor.is_empty())
    {
        let what = if r.predictor.is_empty() {
            format!("{} {}", r.response, r.estimate)
        } else {
            format!("{} ~ {} {}", r.response, r.predictor, r.method)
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
