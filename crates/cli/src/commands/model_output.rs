//! What `jawlink decouple` reports beside each across-species slope (issue 22): fitted values
//! and residuals per species (`fitted.csv`), the standardized contrasts of each
//! independent-contrasts fit with the Garland, Harvey & Ives (1992) diagnostic
//! (`contrasts.csv`), their JSON and their table. The statistics are
//! `comparative::regression` and `comparative::contrast_check`; formulas in
//! `docs/decoupling.md`.

use std::fmt::Write as _;

use comparative::contrast_check::{self, ContrastCheck};
use comparative::regression::{self, Fit, ProfileInterval, RegressionError};
use comparative::tree::Tree;
use serde_json::{Value, json};

use super::decouple::{Decoupling, RegressionRow};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// One standardized contrast of an independent-contrasts fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ContrastRow {
    /// One tip of each clade the node compares (the first written in each).
    pub between: (String, String),
    /// Standardized contrast of the predictor.
    pub x: f64,
    /// Standardized contrast of the response.
    pub y: f64,
    /// Its SD, √(v₁ + v₂) with the branch lengths extended below the tips.
    pub sd: f64,
}

/// The contrasts of one fit with the diagnostic of each trait.
#[derive(Debug, Clone, PartialEq)]
pub struct ContrastTable {
    /// One row per internal node (polytomies resolved).
    pub rows: Vec<ContrastRow>,
    /// |contrast| of the predictor against its SD.
    pub x_check: Option<ContrastCheck>,
    /// |contrast| of the response against its SD.
    pub y_check: Option<ContrastCheck>,
}

/// The contrasts of `x` and `y` on `tree` (pruned to `tips`, which carry the values).
pub fn contrast_table(
    tree: &Tree,
    tips: &[usize],
    x: &[f64],
    y: &[f64],
) -> Result<ContrastTable, RegressionError> {
    let c = regression::contrasts(tree, tips, x, y)?;
    let rows = (0..c.x.len())
        .map(|i| ContrastRow {
            between: (tree.tip_name(c.between[i].0), tree.tip_name(c.between[i].1)),
            x: c.x[i],
            y: c.y[i],
            sd: c.variance[i].sqrt(),
        })
        .collect();
    Ok(ContrastTable {
        rows,
        x_check: contrast_check::check(&c.x, &c.variance),
        y_check: contrast_check::check(&c.y, &c.variance),
    })
}

/// Columns of `fitted.csv`.
pub const FITTED_HEADER: &str = "response,predictor,method,species,x,y,fitted,residual\n";

/// Columns of `contrasts.csv`.
pub const CONTRASTS_HEADER: &str =
    "response,predictor,method,between_a,between_b,x_contrast,y_contrast,sd\n";

/// The fitted values of a row's fit, per species: (species, x, y, fitted, residual); empty
/// for contrasts (no intercept) and unfitted rows.
pub fn fitted(r: &RegressionRow) -> Vec<(&str, f64, f64, f64, f64)> {
    let Ok(f) = &r.fit else { return Vec::new() };
    r.points
        .iter()
        .filter_map(|(s, x, y)| {
            let v = f.fitted(*x)?;
            Some((s.as_str(), *x, *y, v, y - v))
        })
        .collect()
}

/// `fitted.csv`: one row per fit with an intercept (OLS, PGLS) and species.
pub fn fitted_csv(d: &Decoupling) -> Vec<u8> {
    let mut out = FITTED_HEADER.as_bytes().to_vec();
    for r in &d.regressions {
        for (species, x, y, v, e) in fitted(r) {
            lead(&mut out, r);
            out.push(b',');
            csv_field(&mut out, species);
            for value in [x, y, v, e] {
                out.push(b',');
                number(&mut out, value);
            }
            out.push(b'\n');
        }
    }
    out
}

/// `contrasts.csv`: one row per independent-contrasts fit and node.
pub fn contrasts_csv(d: &Decoupling) -> Vec<u8> {
    let mut out = CONTRASTS_HEADER.as_bytes().to_vec();
    for r in &d.regressions {
        let Some(t) = &r.contrasts else { continue };
        for c in &t.rows {
            lead(&mut out, r);
            out.push(b',');
            csv_field(&mut out, &c.between.0);
            out.push(b',');
            csv_field(&mut out, &c.between.1);
            for value in [c.x, c.y, c.sd] {
                out.push(b',');
                number(&mut out, value);
            }
            out.push(b'\n');
        }
    }
    out
}

fn lead(out: &mut Vec<u8>, r: &RegressionRow) {
    csv_field(out, &r.response);
    out.push(b',');
    csv_field(out, &r.predictor);
    out.push(b',');
    out.extend_from_slice(r.method.as_bytes());
}

fn cell(out: &mut Vec<u8>, v: Option<f64>) {
    out.push(b',');
    if let Some(v) = v.filter(|v| v.is_finite()) {
        number(out, v);
    }
}

/// The columns `regressions.csv` gained (after `note`).
pub const REGRESSION_COLUMNS: &str = "intercept_se,r_squared,aic,sigma2,contrast_x_r,contrast_x_slope,contrast_x_p,contrast_y_r,contrast_y_slope,contrast_y_p,lambda_ci_low,lambda_ci_high";

/// The cells of [`REGRESSION_COLUMNS`] for one row (each led by a comma; empty where absent).
pub fn regression_cells(out: &mut Vec<u8>, r: &RegressionRow) {
    let f = r.fit.as_ref().ok();
    cell(out, f.and_then(|f| f.intercept_se));
    cell(out, f.and_then(|f| f.r_squared));
    cell(out, f.and_then(Fit::aic));
    cell(out, f.and_then(|f| f.sigma2));
    let t = r.contrasts.as_ref();
    for check in [t.and_then(|t| t.x_check), t.and_then(|t| t.y_check)] {
        cell(out, check.map(|c| c.r));
        cell(out, check.map(|c| c.slope));
        cell(out, check.map(|c| c.p));
    }
    let interval = f.and_then(|f| f.lambda_interval);
    cell(out, interval.map(|i| i.low));
    cell(out, interval.map(|i| i.high));
}

/// The JSON keys a regression object gained: `intercept_se`, `r_squared`, `aic`, `sigma2`,
/// `lambda_interval` (PGLS-λ: [`interval_json`]),
/// `fitted` (per species: `species, x, y, fitted, residual`) and, for contrasts,
/// `contrasts` (per node: `between, x, y, sd`) and `contrast_check` (`x`, `y`: `n, r, slope,
/// p`). Nulls are stripped by the caller.
pub fn regression_json(r: &RegressionRow) -> serde_json::Map<String, Value> {
    let mut o = serde_json::Map::new();
    if let Ok(f) = &r.fit {
        o.insert("intercept_se".into(), json!(f.intercept_se));
        o.insert("r_squared".into(), json!(f.r_squared));
        o.insert("aic".into(), json!(f.aic()));
        o.insert("sigma2".into(), json!(f.sigma2));
        if let Some(i) = f.lambda_interval {
            o.insert("lambda_interval".into(), interval_json(&i));
        }
    }
    let fitted: Vec<Value> = fitted(r)
        .into_iter()
        .map(|(s, x, y, v, e)| json!({"species": s, "x": x, "y": y, "fitted": v, "residual": e}))
        .collect();
    if !fitted.is_empty() {
        o.insert("fitted".into(), Value::Array(fitted));
    }
    if let Some(t) = &r.contrasts {
        let rows: Vec<Value> = t
            .rows
            .iter()
            .map(|c| json!({"between": [c.between.0, c.between.1], "x": c.x, "y": c.y, "sd": c.sd}))
            .collect();
        o.insert("contrasts".into(), Value::Array(rows));
        let check = |c: Option<ContrastCheck>| {
            c.map(|c| json!({"n": c.n, "r": c.r, "slope": c.slope, "p": c.p}))
        };
        o.insert(
            "contrast_check".into(),
            json!({"x": check(t.x_check), "y": check(t.y_check)}),
        );
    }
    o
}

/// A λ profile interval as JSON: `low, high, low_clipped, high_clipped, upper_bound`.
pub fn interval_json(i: &ProfileInterval) -> Value {
    json!({
        "low": i.low, "high": i.high, "low_clipped": i.low_clipped,
        "high_clipped": i.high_clipped, "upper_bound": i.upper_bound,
    })
}

/// A λ profile interval in the table: `[low, high]`, an end at the search bound marked `|`
/// (`[0|, 0.84]`: the likelihood never fell far enough before λ = 0).
pub fn interval_text(i: &ProfileInterval) -> String {
    format!(
        "[{:.2}{}, {:.2}{}]",
        i.low,
        if i.low_clipped { "|" } else { "" },
        i.high,
        if i.high_clipped { "|" } else { "" }
    )
}

fn opt(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or_else(|| "-".to_owned(), format_value)
}

/// The table's cells of the model fit: intercept, its SE, R², log-likelihood, AIC, σ².
pub fn fit_cells(f: &Fit) -> [String; 6] {
    [
        opt(f.intercept),
        opt(f.intercept_se),
        f.r_squared
            .map_or_else(|| "-".to_owned(), |r| format!("{r:.3}")),
        opt(f.log_likelihood),
        opt(f.aic()),
        opt(f.sigma2),
    ]
}

/// The readable table's lines of the λ profile intervals: one per PGLS-λ fit (none without
/// `--lambda`).
pub fn lambda_block(d: &Decoupling) -> String {
    let mut s = String::new();
    let rows: Vec<(&RegressionRow, ProfileInterval)> = d
        .regressions
        .iter()
        .filter_map(|r| Some((r, r.fit.as_ref().ok()?.lambda_interval?)))
        .collect();
    if rows.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "
PGLS-λ: 95% profile-likelihood interval of λ (where 2·(logLik max − logLik) = 3.84; an end marked | is the search bound, λ in [0, 1], not a crossing)"
    );
    for (r, i) in rows {
        let _ = writeln!(
            s,
            "  {} ~ {}: λ = {:.3} {}",
            r.response,
            r.predictor,
            r.fit
                .as_ref()
                .ok()
                .and_then(|f| f.lambda)
                .unwrap_or(f64::NAN),
            interval_text(&i)
        );
    }
    s
}

/// The diagnostic block of the readable table: one line per independent-contrasts fit.
pub fn contrast_block(d: &Decoupling) -> String {
    let mut s = String::new();
    let rows: Vec<&RegressionRow> = d
        .regressions
        .iter()
        .filter(|r| r.contrasts.is_some())
        .collect();
    if rows.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "\nindependent contrasts: |standardized contrast| against its SD (Garland, Harvey & Ives 1992): Pearson r and p of each trait; a correlation says the branch lengths do not fit it (contrasts.csv has every contrast)"
    );
    let rw = rows
        .iter()
        .map(|r| r.response.len())
        .max()
        .unwrap_or(0)
        .max(8);
    let pw = rows
        .iter()
        .map(|r| r.predictor.len())
        .max()
        .unwrap_or(0)
        .max(9);
    let _ = writeln!(
        s,
        "{:<rw$}  {:<pw$}  {:>3}  {:>8}  {:>8}  {:>8}  {:>8}",
        "response", "predictor", "m", "r_x", "p_x", "r_y", "p_y"
    );
    for r in rows {
        let Some(t) = &r.contrasts else { continue };
        let r_of =
            |c: Option<ContrastCheck>| c.map_or_else(|| "-".to_owned(), |c| format!("{:.3}", c.r));
        let p_of = |c: Option<ContrastCheck>| opt(c.map(|c| c.p));
        let _ = writeln!(
            s,
            "{:<rw$}  {:<pw$}  {:>3}  {:>8}  {:>8}  {:>8}  {:>8}",
            r.response,
            r.predictor,
            t.rows.len(),
            r_of(t.x_check),
            p_of(t.x_check),
            r_of(t.y_check),
            p_of(t.y_check),
        );
    }
    s
}
