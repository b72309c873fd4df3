//! `jawlink decouple --model "RESPONSE ~ X1 + X2"` (issue 22, capability 8): linear models of
//! a species trait on several predictors by OLS and, with `--tree`, independent contrasts
//! through the origin, PGLS-BM and (with `--lambda`) PGLS-λ; and, always, `difference ~ 1`:
//! whether the mean difference across species is 0 (OLS: the one-sample t test of the species
//! means; PGLS: the phylogenetic mean, as the root state). The statistics are
//! `comparative::model`; this module parses the formulas, picks the species and writes
//! `models.csv`, the JSON `models` array and the table's block.

use std::fmt::Write as _;
use std::io::Write as _;

use comparative::model::{self, Coefficient, ModelFit};
use comparative::regression::Method;
use comparative::three_point::PhyloCovariance;
use comparative::tree::Tree;
use serde_json::{Value, json};

use super::decouple::{DIFFERENCE, Decoupling, Excluded, SpeciesResult};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// A model formula: the response and its predictors (none for `~ 1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    /// The response.
    pub response: String,
    /// The predictors, in the order written.
    pub terms: Vec<String>,
}

impl Formula {
    /// The right-hand side as written: `1` for the mean alone, else `x1 + x2`.
    pub fn right_hand_side(&self) -> String {
        if self.terms.is_empty() {
            "1".into()
        } else {
            self.terms.join(" + ")
        }
    }
}

impl std::fmt::Display for Formula {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ~ {}", self.response, self.right_hand_side())
    }
}

/// Parses `RESPONSE ~ X1 + X2 + …` (`~ 1` for the mean alone; a `1` among terms is the
/// intercept every model has), checking each name against `known`.
pub fn parse(text: &str, known: &[String]) -> Result<Formula, String> {
    let Some((lhs, rhs)) = text.split_once('~') else {
        return Err(format!(
            "--model `{text}`: write RESPONSE ~ PREDICTOR + PREDICTOR (or RESPONSE ~ 1)"
        ));
    };
    let response = lhs.trim().to_owned();
    let terms: Vec<String> = rhs
        .split('+')
        .map(|t| t.trim().to_owned())
        .filter(|t| t != "1")
        .collect();
    for name in std::iter::once(&response).chain(&terms) {
        if name.is_empty() {
            return Err(format!("--model `{text}`: an empty term"));
        }
        if !known.contains(name) {
            return Err(format!(
                "--model `{text}`: `{name}` is none of {}",
                known.join(", ")
            ));
        }
    }
    if terms.contains(&response) {
        return Err(format!(
            "--model `{text}`: the response is also a predictor"
        ));
    }
    Ok(Formula { response, terms })
}

/// One model fitted by one method.
#[derive(Debug, Clone)]
pub struct ModelRow {
    /// The formula.
    pub formula: Formula,
    /// Method key.
    pub method: &'static str,
    /// Species used.
    pub n: usize,
    /// The fit, or why there is none.
    pub fit: Result<ModelFit, String>,
}

/// The value of `what` for species `s`: a quantity's mean, the difference or a covariate.
fn value(d: &Decoupling, s: &SpeciesResult, what: &str) -> Result<f64, String> {
    let (a, b) = (d.a.to_string(), d.b.to_string());
    let c = &s.comparison;
    let missing = |q: &str| format!("no {q} values");
    if what == a {
        return c.a.mean.ok_or_else(|| missing(&a));
    }
    if what == b {
        return c.b.mean.ok_or_else(|| missing(&b));
    }
    if what == DIFFERENCE {
        c.a.mean.ok_or_else(|| missing(&a))?;
        return c.difference.ok_or_else(|| missing(&b));
    }
    d.covariates
        .iter()
        .position(|n| n == what)
        .and_then(|i| s.covariates.get(i).copied().flatten())
        .ok_or_else(|| format!("covariate `{what}` is empty"))
}

/// Fits each of `formulas` by OLS and, with `tree`, PIC (with predictors), PGLS-BM and with
/// `lambda` PGLS-λ, over the species with every value; the others are returned as excluded.
pub fn fit_models(
    d: &Decoupling,
    formulas: &[Formula],
    tree: Option<&Tree>,
    lambda: bool,
) -> (Vec<ModelRow>, Vec<Excluded>) {
    let mut rows = Vec::new();
    let mut excluded = Vec::new();
    for f in formulas {
        let mut names = Vec::new();
        let mut xs: Vec<Vec<f64>> = vec![Vec::new(); f.terms.len()];
        let mut y = Vec::new();
        for s in &d.species {
            let got = value(d, s, &f.response).and_then(|v| {
                let t: Result<Vec<f64>, String> = f.terms.iter().map(|t| value(d, s, t)).collect();
                Ok((v, t?))
            });
            match got {
                Ok((v, t)) => {
                    names.push(s.species.as_str());
                    y.push(v);
                    for (col, x) in xs.iter_mut().zip(t) {
                        col.push(x);
                    }
                }
                Err(reason) => excluded.push(Excluded {
                    analysis: f.to_string(),
                    species: s.species.clone(),
                    reason,
                }),
            }
        }
        let cols: Vec<&[f64]> = xs.iter().map(Vec::as_slice).collect();
        let n = y.len();
        let row = |method: Method, fit: Result<ModelFit, String>| ModelRow {
            formula: f.clone(),
            method: method.key(),
            n,
            fit,
        };
        let err = |e: comparative::regression::RegressionError| e.to_string();
        rows.push(row(Method::Ols, model::ols(&cols, &y).map_err(err)));
        let Some(tree) = tree else { continue };
        let phylo = tree
            .match_species(&names)
            .and_then(|tips| tree.pruned(&tips))
            .and_then(|p| p.match_species(&names).map(|t| (p, t)))
            .map_err(|e| e.to_string());
        let pc = phylo
            .clone()
            .and_then(|(p, t)| PhyloCovariance::new(&p, &t).map_err(err));
        if !f.terms.is_empty() {
            rows.push(row(
                Method::Pic,
                phylo
                    .as_ref()
                    .map_err(Clone::clone)
                    .and_then(|(p, t)| model::pic(p, t, &cols, &y).map_err(err)),
            ));
        }
        rows.push(row(
            Method::PglsBrownian,
            pc.as_ref()
                .map_err(Clone::clone)
                .and_then(|pc| model::pgls(pc, &cols, &y).map_err(err)),
        ));
        if lambda {
            rows.push(row(
                Method::PglsLambda,
                pc.as_ref()
                    .map_err(Clone::clone)
                    .and_then(|pc| model::pgls_lambda(pc, &cols, &y).map_err(err)),
            ));
        }
    }
    (rows, excluded)
}

/// (term, coefficient) of a fit: `(intercept)` first where there is one.
fn terms<'a>(r: &'a ModelRow, f: &'a ModelFit) -> Vec<(&'a str, Coefficient)> {
    let mut out = Vec::new();
    if let Some(i) = f.intercept {
        out.push(("(intercept)", i));
    }
    for (t, c) in r.formula.terms.iter().zip(&f.slopes) {
        out.push((t.as_str(), *c));
    }
    out
}

/// Columns of `models.csv`.
pub const MODELS_HEADER: &str = "model,response,method,n,term,estimate,se,t,df,p,log_likelihood,aic,r_squared,sigma2,lambda,lambda_ci_low,lambda_ci_high,note\n";

fn cell(out: &mut Vec<u8>, v: Option<f64>) {
    out.push(b',');
    if let Some(v) = v.filter(|v| v.is_finite()) {
        number(out, v);
    }
}

/// `models.csv`: one row per model, method and term (one row with the reason for a model
/// that could not be fitted).
pub fn models_csv(rows: &[ModelRow]) -> Vec<u8> {
    let mut out = MODELS_HEADER.as_bytes().to_vec();
    for r in rows {
        let lead = |out: &mut Vec<u8>| {
            csv_field(out, &r.formula.to_string());
            out.push(b',');
            csv_field(out, &r.formula.response);
            let _ = write!(out, ",{},{}", r.method, r.n);
        };
        match &r.fit {
            Ok(f) => {
                for (term, c) in terms(r, f) {
                    lead(&mut out);
                    out.push(b',');
                    csv_field(&mut out, term);
                    cell(&mut out, Some(c.estimate));
                    cell(&mut out, Some(c.se));
                    cell(&mut out, c.t());
                    let _ = write!(out, ",{}", f.df);
                    cell(&mut out, c.p(f.df));
                    cell(&mut out, f.log_likelihood);
                    cell(&mut out, f.aic());
                    cell(&mut out, f.r_squared);
                    cell(&mut out, f.sigma2);
                    cell(&mut out, f.lambda.filter(|_| r.method == "pgls_lambda"));
                    cell(&mut out, f.lambda_interval.map(|i| i.low));
                    cell(&mut out, f.lambda_interval.map(|i| i.high));
                    out.extend_from_slice(b",\n");
                }
            }
            Err(e) => {
                lead(&mut out);
                out.extend_from_slice(b",,,,,,,,,,,,,");
                csv_field(&mut out, e);
                out.push(b'\n');
            }
        }
    }
    out
}

/// The JSON `models` array: per model and method `model, response, method, n, df,
/// log_likelihood, aic, r_squared, sigma2, lambda, lambda_interval, coefficients: [{term,
/// estimate, se, t, p}]`, or `error`.
pub fn models_json(rows: &[ModelRow]) -> Value {
    Value::Array(
        rows.iter()
            .map(|r| {
                let mut o = json!({
                    "model": r.formula.to_string(), "response": r.formula.response,
                    "method": r.method, "n": r.n,
                });
                match &r.fit {
                    Ok(f) => {
                        let coefficients: Vec<Value> = terms(r, f)
                            .into_iter()
                            .map(|(t, c)| {
                                json!({"term": t, "estimate": c.estimate, "se": c.se,
                                    "t": c.t(), "p": c.p(f.df)})
                            })
                            .collect();
                        o["df"] = json!(f.df);
                        o["log_likelihood"] = json!(f.log_likelihood);
                        o["aic"] = json!(f.aic());
                        o["r_squared"] = json!(f.r_squared);
                        o["sigma2"] = json!(f.sigma2);
                        o["lambda"] = json!(f.lambda.filter(|_| r.method == "pgls_lambda"));
                        o["lambda_interval"] = json!(
                            f.lambda_interval
                                .map(|i| super::model_output::interval_json(&i))
                        );
                        o["coefficients"] = Value::Array(coefficients);
                    }
                    Err(e) => o["error"] = json!(e),
                }
                o
            })
            .collect(),
    )
}

fn opt(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or_else(|| "-".to_owned(), format_value)
}

/// The table's block: each model and method on one line, `term estimate (SE, p)` per
/// coefficient.
pub fn models_block(rows: &[ModelRow]) -> String {
    let mut s = String::new();
    if rows.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "\nlinear models (difference ~ 1 always: is the mean difference across species 0? OLS: the one-sample t test of the species means; PGLS: the phylogenetic mean): each coefficient's estimate (SE, two-sided p); models.csv has the fit statistics"
    );
    for r in rows {
        let _ = write!(s, "  {} {} (n {}):", r.formula, r.method, r.n);
        match &r.fit {
            Ok(f) => {
                for (t, c) in terms(r, f) {
                    let _ = write!(
                        s,
                        " {t} {} ({}, p {})",
                        format_value(c.estimate),
                        format_value(c.se),
                        opt(c.p(f.df))
                    );
                }
                if let Some(l) = f.lambda.filter(|_| r.method == "pgls_lambda") {
                    let _ = write!(s, "; λ {l:.3}");
                }
                s.push('\n');
            }
            Err(e) => {
                let _ = writeln!(s, " not fitted: {e}");
            }
        }
    }
    s
}
