//! `jawlink decouple`: the oral-pharyngeal functional decoupling test across species. Two
//! summary quantities (`MECHANISM:KEY`, default oral `maxillary_kt` against pharyngeal `kt`)
//! are compared within each species (difference with a Welch t test and interval, Hedges' g,
//! overlap, paired difference with a paired t test; p values adjusted across species), then across species against each other and against species
//! covariates by OLS, independent contrasts and PGLS on a phylogeny. The statistics are in
//! the `comparative` crate; this module reads the covariates and tree and writes the results.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;
use std::sync::Arc;

use comparative::decoupling::{
    Bootstrap, Comparison, IntervalMethod, Test, adjust_across_species, compare,
    squared_standard_errors,
};
use comparative::regression::{self, Fit, Method};
use comparative::three_point::PhyloCovariance;
use comparative::tree::{Tree, TreeError, match_name};
use serde_json::json;

use super::model_output::{self, ContrastTable};
use super::models::{self, ModelRow};
use super::signal_output::{self, SignalRow};
use super::survey::{simulate_each, species_of, strip_nulls};
use super::tree_sample::{self, TreeEstimate};
use super::{Context, Status};
use crate::cli::DecoupleArgs;
use crate::cli::OutputFormat;
use figures::{
    DifferencePoint, FigureStyle, FittedLine, LeftOut, SpeciesMeans, difference_svg, lower_first,
    quantity_axis_label, species_means_svg,
};
use formats::Failure;
use formats::error::{closest, suggest};
use formats::set::{Loc, SourceFile};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// The name of the per-species difference a − b as a response.
pub const DIFFERENCE: &str = "difference";

/// A summary quantity of one mechanism: `MECHANISM:KEY`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QuantityRef {
    /// Mechanism id.
    pub mechanism: String,
    /// Summary key.
    pub key: String,
}

impl std::fmt::Display for QuantityRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.mechanism, self.key)
    }
}

/// Reads `MECHANISM:KEY` and checks both against the registry; the error names the closest
/// known mechanism or key.
pub fn quantity(
    registry: &[&dyn linkage_core::mechanism::Mechanism],
    option: &str,
    text: &str,
) -> Result<QuantityRef, String> {
    let Some((mechanism, key)) = text.trim().split_once(':') else {
        return Err(format!(
            "`{option} {text}`: expected MECHANISM:KEY, such as `oral:maxillary_kt`"
        ));
    };
    let (mechanism, key) = (mechanism.trim(), key.trim());
    let Some(m) = registry.iter().find(|m| m.id() == mechanism) else {
        let ids: Vec<&str> = registry.iter().map(|m| m.id()).collect();
        return Err(format!(
            "`{option} {text}`: unknown mechanism `{mechanism}`; {}",
            suggest(mechanism, "mechanism", &ids)
        ));
    };
    let keys: Vec<&str> = m
        .summary_quantities()
        .iter()
        .map(|q| q.key.as_ref())
        .collect();
    if !keys.contains(&key) {
        return Err(format!(
            "`{option} {text}`: mechanism `{mechanism}` reports no summary key `{key}`; {}",
            suggest(key, "summary key", &keys)
        ));
    }
    Ok(QuantityRef {
        mechanism: mechanism.to_owned(),
        key: key.to_owned(),
    })
}

/// The axis label of a quantity in the reader's words: its mechanism, then its label from the
/// mechanism's description (`quantity_axis_label`: the source's label or the name from the
/// meaning, with its unit), so that the two jaws are told apart ("Pharyngeal KT"); `MECH:KEY`
/// when the registry does not describe it.
pub fn quantity_label(
    registry: &[&dyn linkage_core::mechanism::Mechanism],
    q: &QuantityRef,
) -> String {
    let Some(quantity) = registry
        .iter()
        .find(|m| m.id() == q.mechanism)
        .and_then(|m| m.summary_quantities().iter().find(|s| s.key == q.key))
    else {
        return q.to_string();
    };
    let label = quantity_axis_label(quantity, "");
    let mechanism = words(&q.mechanism);
    if label.to_lowercase().starts_with(&mechanism.to_lowercase()) {
        return label;
    }
    format!("{} {}", capitalised(&mechanism), lower_first(&label))
}

/// A covariate's column name in words, a trailing unit in parentheses: `diet_breadth` →
/// "Diet breadth", `body_length_cm` → "Body length (cm)".
pub fn covariate_label(name: &str) -> String {
    const UNITS: &[(&str, &str)] = &[
        ("mm", "mm"),
        ("cm", "cm"),
        ("m", "m"),
        ("mg", "mg"),
        ("g", "g"),
        ("kg", "kg"),
        ("deg", "°"),
        ("percent", "%"),
        ("pct", "%"),
        ("s", "s"),
        ("ms", "ms"),
    ];
    let text = words(name.trim());
    let unit = text.rsplit_once(' ').and_then(|(head, last)| {
        UNITS
            .iter()
            .find(|(suffix, _)| *suffix == last)
            .map(|(_, unit)| (head.to_owned(), *unit))
    });
    match unit {
        Some((head, unit)) => format!("{} ({unit})", capitalised(&head)),
        None => capitalised(&text),
    }
}

/// `snake_case` or `kebab-case` in words.
fn words(name: &str) -> String {
    name.replace(['_', '-'], " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

fn capitalised(text: &str) -> String {
    let mut c = text.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// Species covariates read from CSV: column names and each species' values (absent where
/// the cell is empty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Covariates {
    /// The numeric columns after `species`.
    pub names: Vec<String>,
    /// Species (as written) and one value per column, by [`match_name`].
    pub rows: BTreeMap<String, (String, Vec<Option<f64>>)>,
}

fn fatal(source: &Arc<SourceFile>, loc: Loc, message: impl Into<String>) -> Failure {
    Failure::fatal(source, loc, message)
}

fn read_text(path: &Path) -> Result<(Arc<SourceFile>, String), Failure> {
    let name = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((SourceFile::with_text(name, text.as_str()), text)),
        Err(e) => Err(fatal(
            &SourceFile::streamed(name),
            Loc::Unknown,
            format!("cannot read the file: {e}"),
        )),
    }
}

/// Parses a covariates CSV: a header whose first column is `species`, then numeric
/// columns; `#` lines are comments; an empty cell is a missing value.
pub fn parse_covariates(source: &Arc<SourceFile>, text: &str) -> Result<Covariates, Failure> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let csv_err = |e: csv::Error| {
        let line = e
            .position()
            .map_or(Loc::Unknown, |p| Loc::Line(p.line() as usize));
        fatal(source, line, format!("covariates: {e}"))
    };
    let header = reader.headers().map_err(csv_err)?.clone();
    let header_line = reader.position().line() as usize;
    if !header
        .get(0)
        .is_some_and(|h| h.eq_ignore_ascii_case("species"))
    {
        return Err(fatal(
            source,
            Loc::Line(header_line.max(1)),
            "covariates: the first column must be `species`",
        )
        .with_help("write a header such as `species,diet_breadth`"));
    }
    let names: Vec<String> = header.iter().skip(1).map(str::to_owned).collect();
    for (i, n) in names.iter().enumerate() {
        if n.is_empty() || names[..i].contains(n) {
            return Err(fatal(
                source,
                Loc::Line(header_line.max(1)),
                format!(
                    "covariates: column {} has an empty or repeated name `{n}`",
                    i + 2
                ),
            ));
        }
    }
    let mut rows: BTreeMap<String, (String, Vec<Option<f64>>)> = BTreeMap::new();
    let mut lines: BTreeMap<String, usize> = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(csv_err)?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let species = record.get(0).unwrap_or("").to_owned();
        if species.is_empty() {
            return Err(fatal(
                source,
                Loc::Line(line),
                "covariates: a row without a species",
            ));
        }
        let mut values = Vec::with_capacity(names.len());
        for (i, name) in names.iter().enumerate() {
            let cell = record.get(i + 1).unwrap_or("");
            if cell.is_empty() {
                values.push(None);
                continue;
            }
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(Some(v)),
                _ => {
                    return Err(fatal(
                        source,
                        Loc::Line(line),
                        format!(
                            "covariates: species `{species}`, column `{name}`: `{cell}` is not a number"
                        ),
                    ));
                }
            }
        }
        let key = match_name(&species);
        if let Some(first) = lines.insert(key.clone(), line) {
            return Err(fatal(
                source,
                Loc::Line(line),
                format!("covariates: species `{species}` again (first on line {first})"),
            ));
        }
        rows.insert(key, (species, values));
    }
    Ok(Covariates { names, rows })
}

/// Parses a tree file (one or more Newick trees, or Nexus), turning [`TreeError`]s into
/// failures pointing into the file.
pub fn parse_tree(source: &Arc<SourceFile>, text: &str) -> Result<Vec<Tree>, Failure> {
    Tree::parse_all(text).map_err(|e| {
        let loc = match &e {
            TreeError::Syntax { offset, .. } => Loc::Span(*offset..(*offset + 1).min(text.len())),
            _ => Loc::Unknown,
        };
        let f = fatal(source, loc, format!("tree: {e}"));
        match e {
            TreeError::NoBranchLengths { .. } => {
                f.with_help("PIC and PGLS need branch lengths: write them as `(A:1.5,B:1.5):2`")
            }
            _ => f,
        }
    })
}

/// One species' values: (specimen id, value) of each quantity.
#[derive(Debug, Clone, Default)]
struct SpeciesData {
    name: String,
    a: Vec<(String, f64)>,
    b: Vec<(String, f64)>,
}

impl SpeciesData {
    fn values(v: &[(String, f64)]) -> Vec<f64> {
        v.iter().map(|(_, x)| *x).collect()
    }

    /// (a, b) of specimens with the same id in both.
    fn pairs(&self) -> Vec<(f64, f64)> {
        self.a
            .iter()
            .filter_map(|(id, x)| self.b.iter().find(|(j, _)| j == id).map(|(_, y)| (*x, *y)))
            .collect()
    }
}

/// One species' comparison.
#[derive(Debug, Clone)]
pub struct SpeciesResult {
    /// Species as named by its first set.
    pub species: String,
    /// The statistics.
    pub comparison: Comparison,
    /// Its covariates, in the order of [`Decoupling::covariates`] (absent where empty).
    pub covariates: Vec<Option<f64>>,
}

/// One fitted (or unfittable) regression.
#[derive(Debug, Clone)]
pub struct RegressionRow {
    /// Response (y): [`DIFFERENCE`], a quantity or a covariate.
    pub response: String,
    /// Predictor (x).
    pub predictor: String,
    /// Method key (`ols`, `pic`, `pgls_bm`, `pgls_lambda`).
    pub method: &'static str,
    /// Species used.
    pub n: usize,
    /// The fit, or why there is none.
    pub fit: Result<Fit, String>,
    /// The species' (name, predictor, response), in the fit's order.
    pub points: Vec<(String, f64, f64)>,
    /// The standardized contrasts and their diagnostic (independent contrasts only).
    pub contrasts: Option<ContrastTable>,
    /// Each species' known sampling variance of the response, in the fit's order
    /// (`pgls_bm_me` only): kept so that the fit can be run again on other trees.
    pub known_variances: Option<Vec<f64>>,
}

/// A species left out of one analysis, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Excluded {
    /// `response ~ predictor`.
    pub analysis: String,
    /// Species.
    pub species: String,
    /// Why.
    pub reason: String,
}

/// Everything `decouple` found.
#[derive(Debug, Clone)]
pub struct Decoupling {
    /// Quantity a.
    pub a: QuantityRef,
    /// Quantity b.
    pub b: QuantityRef,
    /// How the per-species intervals were made.
    pub method: IntervalMethod,
    /// Bootstrap settings (the level applies to the t intervals too).
    pub bootstrap: Bootstrap,
    /// Per species, in name order.
    pub species: Vec<SpeciesResult>,
    /// Across species.
    pub regressions: Vec<RegressionRow>,
    /// Species left out of analyses.
    pub excluded: Vec<Excluded>,
    /// Tree tips without data (pruned).
    pub pruned_tips: Vec<String>,
    /// Covariate names (for the figures).
    pub covariates: Vec<String>,
    /// Whether a tree was given.
    pub has_tree: bool,
    /// Phylogenetic signal of a, b and the difference (with a tree).
    pub signal: Vec<SignalRow>,
    /// Each estimate's distribution over the trees of a file with several.
    pub across_trees: Vec<TreeEstimate>,
    /// The linear models (`--model`, and `difference ~ 1`).
    pub models: Vec<ModelRow>,
}

/// Fits OLS (and with a tree PIC, PGLS-BM and optionally PGLS-λ) of `y` on `x`.
pub(super) fn fit_all(
    response: &str,
    predictor: &str,
    points: &[(String, f64, f64)],
    tree: Option<&Tree>,
    lambda: bool,
) -> Vec<RegressionRow> {
    let n = points.len();
    let row = |method: Method, fit: Result<Fit, String>| RegressionRow {
        response: response.to_owned(),
        predictor: predictor.to_owned(),
        method: method.key(),
        n,
        fit,
        points: points.to_vec(),
        contrasts: None,
        known_variances: None,
    };
    let x: Vec<f64> = points.iter().map(|p| p.1).collect();
    let y: Vec<f64> = points.iter().map(|p| p.2).collect();
    let mut out = vec![row(
        Method::Ols,
        regression::ols(&x, &y).map_err(|e| e.to_string()),
    )];
    let Some(tree) = tree else { return out };
    let names: Vec<&str> = points.iter().map(|p| p.0.as_str()).collect();
    let phylo = tree
        .match_species(&names)
        .and_then(|tips| tree.pruned(&tips))
        .and_then(|p| p.match_species(&names).map(|t| (p, t)));
    match phylo {
        Err(e) => {
            for m in [Method::Pic, Method::PglsBrownian] {
                out.push(row(m, Err(e.to_string())));
            }
        }
        Ok((pruned, tips)) => {
            let mut pic = row(
                Method::Pic,
                regression::pic(&pruned, &tips, &x, &y).map_err(|e| e.to_string()),
            );
            if pic.fit.is_ok() {
                pic.contrasts = model_output::contrast_table(&pruned, &tips, &x, &y).ok();
            }
            out.push(pic);
            // Polytomies resolved (soft) above; read as hard, the df's lower bound.
            if pruned.has_polytomies() {
                out.push(row(
                    Method::PicHardPolytomies,
                    regression::pic_hard_polytomies(&pruned, &tips, &x, &y)
                        .map_err(|e| e.to_string()),
                ));
            }
            // The covariance kept as the tree: every likelihood in linear time.
            let pc = PhyloCovariance::new(&pruned, &tips);
            out.push(row(
                Method::PglsBrownian,
                pc.as_ref()
                    .map_err(|e| e.to_string())
                    .and_then(|pc| regression::pgls_tree(pc, &x, &y).map_err(|e| e.to_string())),
            ));
            if lambda {
                out.push(row(
                    Method::PglsLambda,
                    pc.as_ref().map_err(|e| e.to_string()).and_then(|pc| {
                        regression::pgls_lambda_tree(pc, &x, &y).map_err(|e| e.to_string())
                    }),
                ));
            }
        }
    }
    out
}

/// PGLS-BM of `points` with each species' known sampling variance `se2` of its response
/// (Ives, Midford & Garland 2007).
pub(super) fn known_variance_row(
    response: &str,
    predictor: &str,
    points: &[(String, f64, f64)],
    se2: &[f64],
    tree: &Tree,
) -> RegressionRow {
    let names: Vec<&str> = points.iter().map(|p| p.0.as_str()).collect();
    let x: Vec<f64> = points.iter().map(|p| p.1).collect();
    let y: Vec<f64> = points.iter().map(|p| p.2).collect();
    let fit = tree
        .match_species(&names)
        .and_then(|tips| tree.pruned(&tips))
        .map_err(|e| e.to_string())
        .and_then(|p| {
            let tips = p.match_species(&names).map_err(|e| e.to_string())?;
            PhyloCovariance::new(&p, &tips)
                .and_then(|pc| regression::pgls_known_variance(&pc, &x, &y, se2))
                .map_err(|e| e.to_string())
        });
    RegressionRow {
        response: response.to_owned(),
        predictor: predictor.to_owned(),
        method: Method::PglsKnownVariance.key(),
        n: points.len(),
        fit,
        points: points.to_vec(),
        contrasts: None,
        known_variances: Some(se2.to_vec()),
    }
}

/// Runs the analysis on collected data (no I/O).
fn analyse(
    a: QuantityRef,
    b: QuantityRef,
    data: &BTreeMap<String, SpeciesData>,
    covariates: Option<&Covariates>,
    tree: Option<&Tree>,
    lambda: bool,
    (method, bootstrap): (IntervalMethod, Bootstrap),
) -> Decoupling {
    let names = covariates.map(|c| c.names.clone()).unwrap_or_default();
    let mut comparisons: Vec<Comparison> = data
        .values()
        .map(|d| {
            compare(
                &d.name,
                &SpeciesData::values(&d.a),
                &SpeciesData::values(&d.b),
                &d.pairs(),
                method,
                &bootstrap,
            )
        })
        .collect();
    // The species are one family of tests: their p values are adjusted together.
    adjust_across_species(&mut comparisons);
    let species: Vec<SpeciesResult> = data
        .iter()
        .zip(comparisons)
        .map(|((key, d), comparison)| SpeciesResult {
            species: d.name.clone(),
            covariates: covariates
                .and_then(|c| c.rows.get(key))
                .map_or_else(|| vec![None; names.len()], |(_, v)| v.clone()),
            comparison,
        })
        .collect();
    let (a_name, b_name) = (a.to_string(), b.to_string());
    let mut regressions = Vec::new();
    let mut excluded = Vec::new();
    // Response and predictor of each species: its means, difference and covariates.
    let value = |s: &SpeciesResult, what: &str| -> Result<f64, String> {
        let c = &s.comparison;
        let missing = |q: &str| format!("no {q} values");
        if what == a_name {
            return c.a.mean.ok_or_else(|| missing(&a_name));
        }
        if what == b_name {
            return c.b.mean.ok_or_else(|| missing(&b_name));
        }
        if what == DIFFERENCE {
            c.a.mean.ok_or_else(|| missing(&a_name))?;
            return c.difference.ok_or_else(|| missing(&b_name));
        }
        names
            .iter()
            .position(|n| n == what)
            .and_then(|i| s.covariates.get(i).copied().flatten())
            .ok_or_else(|| format!("covariate `{what}` is empty"))
    };
    let mut analyses: Vec<(String, String)> = vec![(b_name.clone(), a_name.clone())];
    for c in names.clone() {
        for response in [DIFFERENCE, a_name.as_str(), b_name.as_str()] {
            analyses.push((response.to_owned(), c.clone()));
        }
    }
    // Each species' SE² of its mean of a, of b, and of the difference (their sum: the two
    // means come from separate samples), pooled within-species variance where n = 1.
    let se2_of = |pick: fn(&Comparison) -> &comparative::decoupling::Summary| {
        let summaries: Vec<_> = species.iter().map(|s| *pick(&s.comparison)).collect();
        squared_standard_errors(&summaries)
    };
    let (se2_a, se2_b) = (se2_of(|c| &c.a), se2_of(|c| &c.b));
    let known_variances = |response: &str, points: &[(String, f64, f64)]| -> Option<Vec<f64>> {
        let at = |name: &str| species.iter().position(|s| s.species == name);
        points
            .iter()
            .map(|(name, _, _)| {
                let i = at(name)?;
                if response == a_name {
                    se2_a[i]
                } else if response == b_name {
                    se2_b[i]
                } else if response == DIFFERENCE {
                    Some(se2_a[i]? + se2_b[i]?)
                } else {
                    None
                }
            })
            .collect()
    };
    for (response, predictor) in analyses {
        let label = format!("{response} ~ {predictor}");
        let mut points = Vec::new();
        for s in &species {
            match value(s, &predictor).and_then(|x| Ok((x, value(s, &response)?))) {
                Ok((x, y)) => points.push((s.species.clone(), x, y)),
                Err(reason) => excluded.push(Excluded {
                    analysis: label.clone(),
                    species: s.species.clone(),
                    reason,
                }),
            }
        }
        regressions.extend(fit_all(&response, &predictor, &points, tree, lambda));
        // A species mean as the response: its sampling error as a known variance.
        let known = tree.and_then(|t| Some((t, known_variances(&response, &points)?)));
        if let Some((tree, se2)) = known {
            regressions.push(known_variance_row(
                &response, &predictor, &points, &se2, tree,
            ));
        }
    }
    let species_names: Vec<&str> = species.iter().map(|s| s.species.as_str()).collect();
    let pruned_tips = tree
        .map(|t| t.unused_tips(&species_names))
        .unwrap_or_default();
    Decoupling {
        a,
        b,
        method,
        bootstrap,
        species,
        regressions,
        excluded,
        pruned_tips,
        covariates: names,
        has_tree: tree.is_some(),
        signal: Vec::new(),
        across_trees: Vec::new(),
        models: Vec::new(),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_owned(), format_value)
}

/// The results as readable tables.
pub fn table(d: &Decoupling) -> String {
    let mut s = String::new();
    let level = (d.bootstrap.level * 100.0).round();
    let interval = match d.method {
        IntervalMethod::T => format!("{level}% Welch t CI (paired: paired t CI)"),
        IntervalMethod::Bootstrap => format!(
            "{level}% percentile bootstrap CI ({} resamples, seed {})",
            d.bootstrap.replicates, d.bootstrap.seed
        ),
    };
    let tested = d
        .species
        .iter()
        .filter(|r| r.comparison.test.is_some())
        .count();
    let _ = writeln!(
        s,
        "functional decoupling: a = {}, b = {}; difference a − b with its {interval}",
        d.a, d.b
    );
    let _ = writeln!(
        s,
        "p: two-sided Welch t test of a zero difference (paired_p: paired t test); p_holm: Holm-adjusted over the {tested} species tested (BH in the CSV and JSON)"
    );
    let sw = d
        .species
        .iter()
        .map(|r| r.species.chars().count())
        .max()
        .unwrap_or(0)
        .max(7);
    let _ = writeln!(
        s,
        "{:<sw$}  {:>3} {:>8} {:>8}  {:>3} {:>8} {:>8}  {:>10} {:>19} {:>9} {:>9}  {:>8} {:>8} {:>7}  {:>7} {:>10} {:>19} {:>9} {:>9}",
        "species",
        "n_a",
        "mean_a",
        "sd_a",
        "n_b",
        "mean_b",
        "sd_b",
        "difference",
        "ci",
        "p",
        "p_holm",
        "hedges_g",
        "overlap",
        "P(a>b)",
        "n_pairs",
        "paired",
        "paired_ci",
        "paired_p",
        "paired_p_holm"
    );
    let ci = |i: Option<comparative::decoupling::Interval>| {
        i.map_or_else(
            || "-".to_owned(),
            |i| format!("[{}, {}]", format_value(i.low), format_value(i.high)),
        )
    };
    for r in &d.species {
        let c = &r.comparison;
        let p = c.paired.as_ref();
        let _ = writeln!(
            s,
            "{:<sw$}  {:>3} {:>8} {:>8}  {:>3} {:>8} {:>8}  {:>10} {:>19} {:>9} {:>9}  {:>8} {:>8} {:>7}  {:>7} {:>10} {:>19} {:>9} {:>9}",
            r.species,
            c.a.n,
            opt(c.a.mean),
            opt(c.a.sd),
            c.b.n,
            opt(c.b.mean),
            opt(c.b.sd),
            opt(c.difference),
            ci(c.interval),
            opt(c.test.map(|t| t.p)),
            opt(c.test.and_then(|t| t.p_holm)),
            opt(c.hedges_g),
            opt(c.overlap),
            opt(c.superiority),
            p.map_or(0, |p| p.summary.n),
            opt(p.and_then(|p| p.summary.mean)),
            ci(p.and_then(|p| p.interval)),
            opt(p.and_then(|p| p.test).map(|t| t.p)),
            opt(p.and_then(|p| p.test).and_then(|t| t.p_holm)),
        );
    }
    let _ = writeln!(
        s,
        "\nacross species (species means; {}): slope, SE, t, df, two-sided p; intercept and its SE, R², ML log-likelihood, AIC, σ² (ML residual variance; PGLS: the Brownian rate); fitted values and residuals in fitted.csv",
        if d.has_tree {
            "OLS, independent contrasts, PGLS on the tree"
        } else {
            "OLS; give --tree for PIC and PGLS"
        }
    );
    let rw = d
        .regressions
        .iter()
        .map(|r| r.response.len())
        .max()
        .unwrap_or(0)
        .max(8);
    let pw = d
        .regressions
        .iter()
        .map(|r| r.predictor.len())
        .max()
        .unwrap_or(0)
        .max(9);
    let _ = writeln!(
        s,
        "{:<rw$}  {:<pw$}  {:<11}  {:>3}  {:>10}  {:>10}  {:>8}  {:>3}  {:>10}  {:>6}  {:>10}  {:>10}  {:>6}  {:>9}  {:>9}  {:>10}",
        "response",
        "predictor",
        "method",
        "n",
        "slope",
        "se",
        "t",
        "df",
        "p",
        "lambda",
        "intercept",
        "int_se",
        "r2",
        "logLik",
        "AIC",
        "sigma2"
    );
    for r in &d.regressions {
        match &r.fit {
            Ok(f) => {
                let [intercept, int_se, r2, ll, aic, sigma2] = model_output::fit_cells(f);
                let _ = writeln!(
                    s,
                    "{:<rw$}  {:<pw$}  {:<11}  {:>3}  {:>10}  {:>10}  {:>8}  {:>3}  {:>10}  {:>6}  {:>10}  {:>10}  {:>6}  {:>9}  {:>9}  {:>10}",
                    r.response,
                    r.predictor,
                    r.method,
                    r.n,
                    format_value(f.slope),
                    format_value(f.se),
                    opt(f.t()),
                    f.df,
                    opt(f.p()),
                    f.lambda
                        .filter(|_| f.method == Method::PglsLambda)
                        .map_or_else(|| "-".to_owned(), |l| format!("{l:.3}")),
                    intercept,
                    int_se,
                    r2,
                    ll,
                    aic,
                    sigma2,
                );
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    "{:<rw$}  {:<pw$}  {:<11}  {:>3}  not fitted: {e}",
                    r.response, r.predictor, r.method, r.n
                );
            }
        }
    }
    s.push_str(&model_output::lambda_block(d));
    s.push_str(&models::models_block(&d.models));
    s.push_str(&model_output::contrast_block(d));
    s.push_str(&signal_output::signal_block(d));
    s.push_str(&tree_sample::trees_block(&d.across_trees));
    if !d.excluded.is_empty() {
        let _ = writeln!(s, "\nleft out:");
        for e in &d.excluded {
            let _ = writeln!(s, "  {}: {} ({})", e.analysis, e.species, e.reason);
        }
    }
    if !d.pruned_tips.is_empty() {
        let _ = writeln!(
            s,
            "\ntree tips without data (pruned): {}",
            d.pruned_tips.join(", ")
        );
    }
    s
}

fn cell(out: &mut Vec<u8>, v: Option<f64>) {
    out.push(b',');
    if let Some(v) = v {
        number(out, v);
    }
}

/// t, df, p, Holm and BH cells of a test (empty when there is none).
fn test_cells(out: &mut Vec<u8>, t: Option<Test>) {
    cell(out, t.map(|t| t.t));
    cell(out, t.map(|t| t.df));
    cell(out, t.map(|t| t.p));
    cell(out, t.and_then(|t| t.p_holm));
    cell(out, t.and_then(|t| t.p_bh));
}

/// `species.csv`: one row per species.
pub fn species_csv(d: &Decoupling) -> Vec<u8> {
    let mut out = b"species,a,b,a_n,a_mean,a_sd,b_n,b_mean,b_sd,difference,difference_ci_low,difference_ci_high,hedges_g,overlap,superiority,paired_n,paired_mean,paired_sd,paired_ci_low,paired_ci_high,interval_method,t,df,p_value,p_holm,p_bh,paired_interval_method,paired_t,paired_df,paired_p_value,paired_p_holm,paired_p_bh\n".to_vec();
    let (a, b) = (d.a.to_string(), d.b.to_string());
    for r in &d.species {
        let c = &r.comparison;
        csv_field(&mut out, &r.species);
        out.push(b',');
        csv_field(&mut out, &a);
        out.push(b',');
        csv_field(&mut out, &b);
        let _ = write!(out, ",{}", c.a.n);
        cell(&mut out, c.a.mean);
        cell(&mut out, c.a.sd);
        let _ = write!(out, ",{}", c.b.n);
        cell(&mut out, c.b.mean);
        cell(&mut out, c.b.sd);
        cell(&mut out, c.difference);
        cell(&mut out, c.interval.map(|i| i.low));
        cell(&mut out, c.interval.map(|i| i.high));
        cell(&mut out, c.hedges_g);
        cell(&mut out, c.overlap);
        cell(&mut out, c.superiority);
        let p = c.paired.as_ref();
        let _ = write!(out, ",{}", p.map_or(0, |p| p.summary.n));
        cell(&mut out, p.and_then(|p| p.summary.mean));
        cell(&mut out, p.and_then(|p| p.summary.sd));
        cell(&mut out, p.and_then(|p| p.interval.map(|i| i.low)));
        cell(&mut out, p.and_then(|p| p.interval.map(|i| i.high)));
        // The new columns go last, so that the earlier ones keep their places.
        let method = |has: bool, key: &'static str| if has { key } else { "" };
        let _ = write!(
            out,
            ",{}",
            method(c.interval.is_some(), d.method.difference_key())
        );
        test_cells(&mut out, c.test);
        let _ = write!(
            out,
            ",{}",
            method(
                p.is_some_and(|p| p.interval.is_some()),
                d.method.paired_key()
            )
        );
        test_cells(&mut out, p.and_then(|p| p.test));
        out.push(b'\n');
    }
    out
}

/// `regressions.csv`: one row per response, predictor and method.
pub fn regressions_csv(d: &Decoupling) -> Vec<u8> {
    // The columns after `note` came later (issue 22): the earlier ones keep their places.
    let mut out = format!(
        "response,predictor,method,n,slope,slope_se,t,df,p,intercept,lambda,log_likelihood,note,{}\n",
        model_output::REGRESSION_COLUMNS
    )
    .into_bytes();
    for r in &d.regressions {
        csv_field(&mut out, &r.response);
        out.push(b',');
        csv_field(&mut out, &r.predictor);
        let _ = write!(out, ",{},{}", r.method, r.n);
        match &r.fit {
            Ok(f) => {
                cell(&mut out, Some(f.slope));
                cell(&mut out, Some(f.se));
                cell(&mut out, f.t());
                let _ = write!(out, ",{}", f.df);
                cell(&mut out, f.p());
                cell(&mut out, f.intercept);
                cell(&mut out, f.lambda);
                cell(&mut out, f.log_likelihood);
                out.push(b',');
            }
            Err(e) => {
                out.extend_from_slice(b",,,,,,,,,");
                csv_field(&mut out, e);
            }
        }
        model_output::regression_cells(&mut out, r);
        out.push(b'\n');
    }
    out
}

/// `excluded.csv`: species left out of an analysis and why.
pub fn excluded_csv(d: &Decoupling) -> Vec<u8> {
    let mut out = b"analysis,species,reason\n".to_vec();
    for e in &d.excluded {
        csv_field(&mut out, &e.analysis);
        out.push(b',');
        csv_field(&mut out, &e.species);
        out.push(b',');
        csv_field(&mut out, &e.reason);
        out.push(b'\n');
    }
    for t in &d.pruned_tips {
        out.extend_from_slice(b"tree,");
        csv_field(&mut out, t);
        out.extend_from_slice(b",tree tip without data (pruned)\n");
    }
    out
}

/// The results as JSON (`a`, `b`, `interval_method`, `level`, `bootstrap`, `species`, `regressions`, `excluded`,
/// `pruned_tips`, `errors`); absent values are left out.
pub fn to_json(d: &Decoupling, errors: &[serde_json::Value]) -> serde_json::Value {
    let summary =
        |s: &comparative::decoupling::Summary| json!({"n": s.n, "mean": s.mean, "sd": s.sd});
    let test = |t: Option<Test>| {
        json!({
            "t": t.map(|t| t.t), "df": t.map(|t| t.df), "p_value": t.map(|t| t.p),
            "p_holm": t.and_then(|t| t.p_holm), "p_bh": t.and_then(|t| t.p_bh),
        })
    };
    // A test's keys sit beside the interval's in the same object.
    let with_test = |mut v: serde_json::Value, t: Option<Test>| {
        if let (Some(o), serde_json::Value::Object(t)) = (v.as_object_mut(), test(t)) {
            o.extend(t);
        }
        v
    };
    let species: Vec<_> = d
        .species
        .iter()
        .map(|r| {
            let c = &r.comparison;
            let species = json!({
                "species": r.species,
                "a": summary(&c.a),
                "b": summary(&c.b),
                "difference": c.difference,
                "difference_ci_low": c.interval.map(|i| i.low),
                "difference_ci_high": c.interval.map(|i| i.high),
                "interval_method": c.interval.map(|_| d.method.difference_key()),
                "hedges_g": c.hedges_g,
                "overlap": c.overlap,
                "superiority": c.superiority,
                "paired": c.paired.as_ref().map(|p| with_test(json!({
                    "n": p.summary.n, "mean": p.summary.mean, "sd": p.summary.sd,
                    "ci_low": p.interval.map(|i| i.low), "ci_high": p.interval.map(|i| i.high),
                    "interval_method": p.interval.map(|_| d.method.paired_key()),
                }), p.test)),
            });
            with_test(species, c.test)
        })
        .collect();
    let regressions: Vec<_> = d
        .regressions
        .iter()
        .map(|r| {
            let mut v = match &r.fit {
                Ok(f) => json!({
                    "response": r.response, "predictor": r.predictor, "method": r.method, "n": r.n,
                    "slope": f.slope, "slope_se": f.se, "t": f.t(), "df": f.df, "p": f.p(),
                    "intercept": f.intercept, "lambda": f.lambda, "log_likelihood": f.log_likelihood,
                }),
                Err(e) => json!({
                    "response": r.response, "predictor": r.predictor, "method": r.method, "n": r.n,
                    "note": e,
                }),
            };
            if let Some(o) = v.as_object_mut() {
                o.extend(model_output::regression_json(r));
            }
            v
        })
        .collect();
    let excluded: Vec<_> = d
        .excluded
        .iter()
        .map(|e| json!({"analysis": e.analysis, "species": e.species, "reason": e.reason}))
        .collect();
    let mut v = json!({
        "a": {"mechanism": d.a.mechanism, "key": d.a.key},
        "b": {"mechanism": d.b.mechanism, "key": d.b.key},
        "interval_method": match d.method {
            IntervalMethod::T => "t",
            IntervalMethod::Bootstrap => "bootstrap",
        },
        "level": d.bootstrap.level,
        "bootstrap": {"replicates": d.bootstrap.replicates, "seed": d.bootstrap.seed, "level": d.bootstrap.level},
        "species": species,
        "regressions": regressions,
        "excluded": excluded,
        "pruned_tips": d.pruned_tips,
        "errors": errors,
        "signal": signal_output::signal_json(d),
        "trees": (!d.across_trees.is_empty()).then(|| tree_sample::trees_json(&d.across_trees)),
        "models": models::models_json(&d.models),
    });
    strip_nulls(&mut v);
    v
}

/// A file-name-safe form of a covariate name.
fn slug(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let t = out.trim_matches('-');
    if t.is_empty() {
        "covariate".to_owned()
    } else {
        t.to_owned()
    }
}

/// The figures: `species-means.svg` and `difference-vs-<covariate>.svg` for each covariate;
/// `labels` are the axis labels of a and b ([`quantity_label`]), `named` the species to name
/// in every figure (as the analysis spells them).
pub fn figures(
    d: &Decoupling,
    (a, b): (&str, &str),
    named: &[String],
    style: &FigureStyle,
) -> Vec<(String, String)> {
    let means: Vec<SpeciesMeans> = d
        .species
        .iter()
        .filter_map(|r| {
            let c = &r.comparison;
            Some(SpeciesMeans {
                species: r.species.clone(),
                a_mean: c.a.mean?,
                a_sd: c.a.sd,
                b_mean: c.b.mean?,
                b_sd: c.b.sd,
            })
        })
        .collect();
    let mut out = vec![(
        "species-means.svg".to_owned(),
        species_means_svg(&means, a, b, named, style),
    )];
    let difference = format!("{a} − {}", lower_first(b));
    for (ci, c) in d.covariates.iter().enumerate() {
        let analysis = format!("{DIFFERENCE} ~ {c}");
        let excluded: Vec<LeftOut> = d
            .excluded
            .iter()
            .filter(|e| e.analysis == analysis)
            .map(|e| LeftOut {
                species: e.species.clone(),
                reason: e.reason.clone(),
            })
            .collect();
        let left_out: std::collections::HashSet<&str> =
            excluded.iter().map(|e| e.species.as_str()).collect();
        let points: Vec<DifferencePoint> = d
            .species
            .iter()
            .filter(|r| !left_out.contains(r.species.as_str()))
            .filter_map(|r| {
                Some(DifferencePoint {
                    species: r.species.clone(),
                    x: r.covariates.get(ci).copied().flatten()?,
                    y: r.comparison.difference?,
                    ci: r.comparison.interval.map(|i| (i.low, i.high)),
                })
            })
            .collect();
        let lines: Vec<FittedLine> = d
            .regressions
            .iter()
            .filter(|r| r.response == DIFFERENCE && &r.predictor == c)
            .filter(|r| r.method == "ols" || r.method == "pgls_bm")
            .filter_map(|r| {
                let f = r.fit.as_ref().ok()?;
                Some(FittedLine {
                    label: if r.method == "ols" {
                        "OLS"
                    } else {
                        "PGLS (Brownian motion)"
                    }
                    .to_owned(),
                    intercept: f.intercept?,
                    slope: f.slope,
                })
            })
            .collect();
        out.push((
            format!("difference-vs-{}.svg", slug(c)),
            difference_svg(
                &points,
                &covariate_label(c),
                &difference,
                &lines,
                (
                    d.bootstrap.level,
                    match d.method {
                        IntervalMethod::T => "Welch t",
                        IntervalMethod::Bootstrap => "percentile bootstrap",
                    },
                ),
                &excluded,
                named,
                style,
            ),
        ));
    }
    out
}

fn write_out(
    dir: &Path,
    d: &Decoupling,
    json: &[u8],
    labels: (&str, &str),
    named: &[String],
    style: &FigureStyle,
) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    crate::atomic::write(dir.join("species.csv"), &species_csv(d))?;
    crate::atomic::write(dir.join("regressions.csv"), &regressions_csv(d))?;
    crate::atomic::write(dir.join("excluded.csv"), &excluded_csv(d))?;
    crate::atomic::write(dir.join("fitted.csv"), &model_output::fitted_csv(d))?;
    crate::atomic::write(dir.join("contrasts.csv"), &model_output::contrasts_csv(d))?;
    if d.has_tree {
        crate::atomic::write(dir.join("signal.csv"), &signal_output::signal_csv(d))?;
    }
    crate::atomic::write(dir.join("models.csv"), &models::models_csv(&d.models))?;
    if !d.across_trees.is_empty() {
        crate::atomic::write(
            dir.join("trees.csv"),
            &tree_sample::trees_csv(&d.across_trees),
        )?;
    }
    crate::atomic::write(dir.join("decouple.json"), json)?;
    for (name, svg) in figures(d, labels, named, style) {
        crate::atomic::write(dir.join(name), svg.as_bytes())?;
    }
    for (name, svg) in super::fit_figures::fit_figures(d, named, style) {
        crate::atomic::write(dir.join(name), svg.as_bytes())?;
    }
    Ok(())
}

/// Species (as written) not in `known` (by [`match_name`]), each with the closest known name.
fn unmatched<'a>(species: impl Iterator<Item = &'a str>, known: &[String]) -> Vec<String> {
    species
        .filter(|s| !known.contains(&match_name(s)))
        .map(
            |s| match closest(&match_name(s), known.iter().map(String::as_str)) {
                Some(k) => format!("`{s}` (closest: `{k}`)"),
                None => format!("`{s}`"),
            },
        )
        .collect()
}

/// The `--label` species as the analysis spells them (matched as tree tips: trimmed, `_` as
/// a space); a name that matches no species is left out with a warning naming the closest.
fn label_species(asked: &[String], data: &BTreeMap<String, SpeciesData>) -> Vec<String> {
    let mut out = Vec::new();
    for name in asked.iter().filter(|n| !n.trim().is_empty()) {
        match data.get(&match_name(name)) {
            Some(d) => out.push(d.name.clone()),
            None => {
                let known: Vec<&str> = data.values().map(|d| d.name.as_str()).collect();
                let hint = closest(name, known.iter().copied())
                    .map(|k| format!(" (closest: `{k}`)"))
                    .unwrap_or_default();
                say!("warning: --label `{name}`: no species of that name{hint}");
            }
        }
    }
    out
}

/// Runs `jawlink decouple`.
pub fn run(ctx: &mut Context, args: &DecoupleArgs) -> Status {
    let usage = |ctx: &mut Context, message: String| {
        say!("error: {message}");
        ctx.status.fatal = true;
        ctx.status
    };
    let (a, b) = match (
        quantity(ctx.registry, "--a", &args.a),
        quantity(ctx.registry, "--b", &args.b),
    ) {
        (Ok(a), Ok(b)) if a == b => {
            return usage(
                ctx,
                format!("--a and --b are both `{a}`: compare two quantities"),
            );
        }
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return usage(ctx, e),
    };
    if args.permutations == 0 {
        return usage(ctx, "`--permutations` must be at least 1".to_owned());
    }
    if args.lambda && args.tree.is_none() {
        return usage(ctx, "--lambda needs --tree".to_owned());
    }
    // Covariates and tree first: a bad file stops before any simulation.
    let covariates = match args.covariates.as_deref().map(|p| {
        read_text(p).and_then(|(src, text)| parse_covariates(&src, &text).map(|c| (src, c)))
    }) {
        None => None,
        Some(Ok(c)) => Some(c),
        Some(Err(f)) => {
            ctx.fail(&f);
            return ctx.status;
        }
    };
    let tree = match args
        .tree
        .as_deref()
        .map(|p| read_text(p).and_then(|(src, text)| parse_tree(&src, &text).map(|t| (src, t))))
    {
        None => None,
        Some(Ok(t)) => Some(t),
        Some(Err(f)) => {
            ctx.fail(&f);
            return ctx.status;
        }
    };
    // The tables are on the first tree; the others give each estimate's distribution.
    let (tree, other_trees) = match tree {
        None => (None, Vec::new()),
        Some((src, mut trees)) => {
            let first = trees.remove(0);
            let collapsed = first.collapsed_branches();
            if collapsed > 0 {
                say!(
                    "note: tree: {collapsed} zero-length internal branch(es) read as polytomies (their nodes merged into their parents)"
                );
            }
            if !trees.is_empty() {
                say!(
                    "note: tree: the file holds {} trees; the tables are on the first, trees.csv has each estimate's distribution over all of them",
                    trees.len() + 1
                );
            }
            (Some((src, first)), trees)
        }
    };

    // The models: `difference ~ 1` first, then those asked for (names checked before any
    // specimen is simulated).
    let mut known = vec![DIFFERENCE.to_owned(), a.to_string(), b.to_string()];
    if let Some((_, c)) = &covariates {
        known.extend(c.names.iter().cloned());
    }
    let mut formulas = vec![models::Formula {
        response: DIFFERENCE.to_owned(),
        terms: Vec::new(),
    }];
    for text in &args.model {
        match models::parse(text, &known) {
            Ok(f) if formulas.contains(&f) => {}
            Ok(f) => formulas.push(f),
            Err(e) => return usage(ctx, e),
        }
    }

    let loaded = ctx.load(&args.input);
    let mut errors: Vec<Failure> = ctx.load_failures.clone();
    let mut data: BTreeMap<String, SpeciesData> = BTreeMap::new();
    // Species names that differ only in case are one species (the first spelling's), with a
    // warning: lower-cased name -> the key of `data`, and the (kept, other) spellings met.
    let mut folded: BTreeMap<String, String> = BTreeMap::new();
    let mut case_variants: std::collections::BTreeSet<(String, String)> = Default::default();
    let mut used = [false, false];
    errors.extend(simulate_each(
        ctx,
        loaded,
        Default::default(),
        |set, outcome, report| {
            let mechanism = set.mechanism().id();
            for (slot, q) in [&a, &b].into_iter().enumerate() {
                if q.mechanism != mechanism {
                    continue;
                }
                used[slot] = true;
                let Some(v) = report
                    .summary
                    .iter()
                    .find(|(k, _)| k.as_ref() == q.key)
                    .map(|(_, v)| *v)
                    .filter(|v| v.is_finite())
                else {
                    continue;
                };
                let name = species_of(set, outcome);
                let matched = match_name(&name);
                let key = folded
                    .entry(matched.to_lowercase())
                    .or_insert_with(|| matched.clone())
                    .clone();
                if key != matched {
                    case_variants.insert((key.clone(), matched));
                }
                let entry = data.entry(key).or_insert_with(|| SpeciesData {
                    name,
                    ..SpeciesData::default()
                });
                let list = if slot == 0 {
                    &mut entry.a
                } else {
                    &mut entry.b
                };
                list.push((outcome.id.clone(), v));
            }
        },
    ));
    for (kept, other) in &case_variants {
        say!(
            "warning: species `{kept}` and `{other}` differ only in case: analysed as one species, `{kept}`; write one name"
        );
    }
    // An unreadable input was reported (exit 2); the others are still analysed, as in `survey`.
    for (slot, q) in [&a, &b].into_iter().enumerate() {
        if !used[slot] {
            return usage(
                ctx,
                format!("no input set is of mechanism `{}` (for `{q}`)", q.mechanism),
            );
        }
    }
    let both: Vec<&str> = data
        .values()
        .filter(|d| !d.a.is_empty() && !d.b.is_empty())
        .map(|d| d.name.as_str())
        .collect();
    if both.len() < 3 {
        return usage(
            ctx,
            format!(
                "fewer than three species have both `{a}` and `{b}` ({}): an across-species test needs three at least",
                if both.is_empty() {
                    "none".to_owned()
                } else {
                    both.join(", ")
                }
            ),
        );
    }
    let mut unmatched_species = false;
    if let Some((src, cov)) = &covariates {
        let known: Vec<String> = cov.rows.keys().cloned().collect();
        let missing = unmatched(data.values().map(|d| d.name.as_str()), &known);
        if !missing.is_empty() {
            let f = fatal(
                src,
                Loc::Unknown,
                format!("species not in the covariates: {}", missing.join(", ")),
            )
            .with_help("add a row for each (names are matched trimmed, with `_` as a space)");
            ctx.fail(&f);
            unmatched_species = true;
        }
    }
    if let Some((src, tree)) = &tree {
        let known: Vec<String> = tree.tips().into_iter().map(|t| tree.tip_name(t)).collect();
        let missing = unmatched(data.values().map(|d| d.name.as_str()), &known);
        if !missing.is_empty() {
            let f = fatal(
                src,
                Loc::Unknown,
                format!("tree: species not in the tree: {}", missing.join(", ")),
            )
            .with_help("tip labels are matched trimmed, with `_` as a space");
            ctx.fail(&f);
            unmatched_species = true;
        }
    }
    // Both files' unmatched species are reported before stopping.
    if unmatched_species {
        return ctx.status;
    }
    // Zero-length tips that leave the covariance of the species analysed singular.
    if let Some((src, t)) = &tree {
        let names: Vec<&str> = data.values().map(|d| d.name.as_str()).collect();
        if let Err(e @ TreeError::SingularTips { .. }) =
            t.match_species(&names).and_then(|tips| t.pruned(&tips))
        {
            ctx.fail(&fatal(src, Loc::Unknown, format!("tree: {e}")));
            return ctx.status;
        }
    }

    let labels = (
        quantity_label(ctx.registry, &a),
        quantity_label(ctx.registry, &b),
    );
    let named = label_species(&args.label, &data);
    let mut result = analyse(
        a,
        b,
        &data,
        covariates.as_ref().map(|(_, c)| c),
        tree.as_ref().map(|(_, t)| t),
        args.lambda,
        (
            args.interval.into(),
            Bootstrap {
                replicates: args.bootstrap,
                seed: args.seed,
                ..Bootstrap::default()
            },
        ),
    );
    let (fitted_models, left_out) = models::fit_models(
        &result,
        &formulas,
        tree.as_ref().map(|(_, t)| t),
        args.lambda,
    );
    result.models = fitted_models;
    result.excluded.extend(left_out);
    if let Some((_, t)) = &tree {
        result.signal =
            signal_output::signal_all(&result, t, args.permutations, args.seed, args.lambda);
        if !other_trees.is_empty() {
            let mut all = vec![t.clone()];
            all.extend(other_trees);
            result.across_trees = tree_sample::across_trees(
                &result,
                &all,
                (args.permutations, args.seed),
                args.lambda,
            );
        }
    }
    let errs: Vec<_> = errors
        .iter()
        .map(formats::write::json::error_json)
        .collect();
    let mut json = serde_json::to_vec_pretty(&to_json(&result, &errs)).unwrap_or_default();
    json.push(b'\n');
    let text = match args.format {
        OutputFormat::Table => table(&result).into_bytes(),
        OutputFormat::Csv => regressions_csv(&result),
        OutputFormat::Json => json.clone(),
    };
    if let Err(e) = io::stdout().lock().write_all(&text) {
        ctx.output_error("writing stdout", &e);
    }
    if let Some(dir) = &args.out {
        let labels = (labels.0.as_str(), labels.1.as_str());
        if let Err(e) = write_out(dir, &result, &json, labels, &named, &args.figure.style()) {
            ctx.output_error("writing the output directory", &e);
        }
    }
    ctx.status
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(text: &str) -> Arc<SourceFile> {
        SourceFile::with_text("c.csv", text)
    }

    #[test]
    fn covariates_parse_and_name_bad_cells() {
        let t = "# note\nspecies,diet,size\nAus_bus, 0.5 ,\nCus dus,1,2\n";
        let c = parse_covariates(&src(t), t).unwrap();
        assert_eq!(c.names, ["diet", "size"]);
        assert_eq!(c.rows["Aus bus"].1, [Some(0.5), None]);
        let bad = "species,diet\nA,x\n";
        let e = parse_covariates(&src(bad), bad).unwrap_err();
        assert!(e.message.contains("`x` is not a number"), "{}", e.message);
        assert_eq!(e.loc, Loc::Line(2));
        let dup = "species,diet\nA,1\nA_,2\n";
        let e = parse_covariates(&src(dup), dup).unwrap_err();
        assert!(e.message.contains("first on line 2"), "{}", e.message);
        let head = "name,diet\nA,1\n";
        assert!(parse_covariates(&src(head), head).is_err());
    }

    #[test]
    fn labels_are_words_not_keys() {
        let r = crate::registry::MECHANISMS;
        let q = |text: &str| quantity_label(r, &quantity(r, "--a", text).unwrap());
        assert_eq!(q("pharyngeal:kt"), "Pharyngeal KT");
        let oral = q("oral:maxillary_kt");
        assert!(
            oral.starts_with("Oral ") && oral.ends_with("KT") && !oral.contains('_'),
            "{oral}"
        );
        assert_eq!(covariate_label("diet_breadth"), "Diet breadth");
        assert_eq!(covariate_label("body_length_cm"), "Body length (cm)");
        assert_eq!(covariate_label("gape_deg"), "Gape (°)");
        assert_eq!(covariate_label("cm"), "Cm");
    }

    #[test]
    fn quantities_are_checked_against_the_registry() {
        let r = crate::registry::MECHANISMS;
        assert_eq!(
            quantity(r, "--a", "oral:maxillary_kt").unwrap().to_string(),
            "oral:maxillary_kt"
        );
        let e = quantity(r, "--a", "oral:maxilary_kt").unwrap_err();
        assert!(e.contains("did you mean `maxillary_kt`"), "{e}");
        assert!(
            quantity(r, "--b", "pharyngel:kt")
                .unwrap_err()
                .contains("pharyngeal")
        );
        assert!(
            quantity(r, "--b", "kt")
                .unwrap_err()
                .contains("MECHANISM:KEY")
        );
    }
}
