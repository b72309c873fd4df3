//! `jawlink decouple --tree`: the phylogenetic signal of each quantity's species means and of
//! their difference (issue 22): Blomberg's K with its permutation p, and with `--lambda`
//! Pagel's λ with likelihood-ratio tests against 0 and 1. The statistics are
//! `comparative::signal`; this module picks the species, prunes the tree and writes
//! `signal.csv`, the JSON `signal` array and the table's block. Formulas in
//! `docs/decoupling.md`.

use std::fmt::Write as _;
use std::io::Write as _;

use comparative::signal::{self, BlombergK, PagelLambda};
use comparative::three_point::PhyloCovariance;
use comparative::tree::Tree;
use serde_json::{Value, json};

use super::decouple::{DIFFERENCE, Decoupling};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// The signal of one quantity over the species that have it.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalRow {
    /// The quantity (`MECHANISM:KEY`) or [`DIFFERENCE`].
    pub quantity: String,
    /// Species with a value.
    pub n: usize,
    /// Blomberg's K, or why there is none.
    pub k: Result<BlombergK, String>,
    /// Pagel's λ (with `--lambda`), or why there is none.
    pub lambda: Option<Result<PagelLambda, String>>,
}

/// The signal of a, b and their difference over the species means of `d` on `tree`;
/// `permutations` shuffles for K from `seed`, and λ when `lambda`.
pub fn signal_all(
    d: &Decoupling,
    tree: &Tree,
    permutations: usize,
    seed: u64,
    lambda: bool,
) -> Vec<SignalRow> {
    let (a, b) = (d.a.to_string(), d.b.to_string());
    let of = |quantity: &str, value: &dyn Fn(&super::decouple::SpeciesResult) -> Option<f64>| {
        let points: Vec<(&str, f64)> = d
            .species
            .iter()
            .filter_map(|s| Some((s.species.as_str(), value(s)?)))
            .collect();
        signal_of(quantity, &points, tree, permutations, seed, lambda)
    };
    vec![
        of(&a, &|s| s.comparison.a.mean),
        of(&b, &|s| s.comparison.b.mean),
        of(DIFFERENCE, &|s| {
            s.comparison.a.mean?;
            s.comparison.difference
        }),
    ]
}

/// The signal of `quantity` from (species, value) `points` on `tree` (pruned to them).
pub fn signal_of(
    quantity: &str,
    points: &[(&str, f64)],
    tree: &Tree,
    permutations: usize,
    seed: u64,
    lambda: bool,
) -> SignalRow {
    let names: Vec<&str> = points.iter().map(|p| p.0).collect();
    let y: Vec<f64> = points.iter().map(|p| p.1).collect();
    let pruned = tree
        .match_species(&names)
        .and_then(|tips| tree.pruned(&tips))
        .and_then(|p| p.match_species(&names).map(|t| (p, t)))
        .map_err(|e| e.to_string());
    // K and λ's likelihoods in linear time on the tree itself.
    let pc = pruned.and_then(|(p, t)| PhyloCovariance::new(&p, &t).map_err(|e| e.to_string()));
    let k = pc.as_ref().map_err(Clone::clone).and_then(|pc| {
        signal::blomberg_k_tree(pc, &y, permutations, seed).map_err(|e| e.to_string())
    });
    let lambda = lambda
        .then(|| pc.and_then(|pc| signal::pagel_lambda_tree(&pc, &y).map_err(|e| e.to_string())));
    SignalRow {
        quantity: quantity.to_owned(),
        n: points.len(),
        k,
        lambda,
    }
}

/// Columns of `signal.csv`.
pub const SIGNAL_HEADER: &str = "quantity,n,k,k_p,permutations,lambda,log_likelihood,log_likelihood_lambda_0,log_likelihood_lambda_1,p_lambda_0,p_lambda_1,note,lambda_ci_low,lambda_ci_high,lambda_max\n";

fn cell(out: &mut Vec<u8>, v: Option<f64>) {
    out.push(b',');
    if let Some(v) = v.filter(|v| v.is_finite()) {
        number(out, v);
    }
}

/// `signal.csv`: one row per quantity (empty without a tree).
pub fn signal_csv(d: &Decoupling) -> Vec<u8> {
    let mut out = SIGNAL_HEADER.as_bytes().to_vec();
    for r in &d.signal {
        csv_field(&mut out, &r.quantity);
        let _ = write!(out, ",{}", r.n);
        let k = r.k.as_ref().ok();
        cell(&mut out, k.map(|k| k.k));
        cell(&mut out, k.map(|k| k.p));
        out.push(b',');
        if let Some(k) = k {
            let _ = write!(out, "{}", k.permutations);
        }
        let l = r.lambda.as_ref().and_then(|l| l.as_ref().ok());
        cell(&mut out, l.map(|l| l.lambda));
        cell(&mut out, l.map(|l| l.log_likelihood));
        cell(&mut out, l.map(|l| l.log_likelihood_0));
        cell(&mut out, l.map(|l| l.log_likelihood_1));
        cell(&mut out, l.map(|l| l.p_0));
        cell(&mut out, l.map(|l| l.p_1));
        out.push(b',');
        csv_field(&mut out, &note(r));
        // Added with the profile interval (issue 22): after `note`.
        cell(&mut out, l.map(|l| l.interval.low));
        cell(&mut out, l.map(|l| l.interval.high));
        cell(&mut out, l.map(|l| l.interval.upper_bound));
        out.push(b'\n');
    }
    out
}

/// Why K or λ is missing (empty when both are there or not asked for).
fn note(r: &SignalRow) -> String {
    let mut notes = Vec::new();
    if let Err(e) = &r.k {
        notes.push(format!("K: {e}"));
    }
    if let Some(Err(e)) = &r.lambda {
        notes.push(format!("lambda: {e}"));
    }
    notes.join("; ")
}

/// The JSON `signal` array: per quantity `quantity, n`, `k` (`k, p, permutations`),
/// `lambda` (`lambda, log_likelihood, log_likelihood_lambda_0, log_likelihood_lambda_1,
/// p_lambda_0, p_lambda_1, interval`: the 95 % profile-likelihood interval, `low, high,
/// low_clipped, high_clipped, upper_bound`) and `note` where something is missing.
pub fn signal_json(d: &Decoupling) -> Value {
    let rows: Vec<Value> = d
        .signal
        .iter()
        .map(|r| {
            let k =
                r.k.as_ref()
                    .ok()
                    .map(|k| json!({"k": k.k, "p": k.p, "permutations": k.permutations}));
            let l = r.lambda.as_ref().and_then(|l| l.as_ref().ok()).map(|l| {
                json!({
                    "lambda": l.lambda, "log_likelihood": l.log_likelihood,
                    "log_likelihood_lambda_0": l.log_likelihood_0,
                    "log_likelihood_lambda_1": l.log_likelihood_1,
                    "p_lambda_0": l.p_0, "p_lambda_1": l.p_1,
                    "interval": super::model_output::interval_json(&l.interval),
                })
            });
            let note = note(r);
            json!({
                "quantity": r.quantity, "n": r.n, "k": k, "lambda": l,
                "note": (!note.is_empty()).then_some(note),
            })
        })
        .collect();
    Value::Array(rows)
}

fn opt(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or_else(|| "-".to_owned(), format_value)
}

/// The table's block (empty without a tree).
pub fn signal_block(d: &Decoupling) -> String {
    let mut s = String::new();
    let Some(first) = d.signal.first() else {
        return s;
    };
    let permutations = d
        .signal
        .iter()
        .find_map(|r| r.k.as_ref().ok().map(|k| k.permutations))
        .unwrap_or(0);
    let with_lambda = first.lambda.is_some();
    let _ = writeln!(
        s,
        "\nphylogenetic signal of the species means: Blomberg's K (1 under Brownian motion) with its permutation p ({permutations} shuffles of the tips){}",
        if with_lambda {
            "; Pagel's λ with likelihood-ratio p against λ = 0 (no signal) and λ = 1 (Brownian motion) and its 95% profile-likelihood interval (an end marked | is the search bound: 0, or λ_max = 1, above 1 on an ultrametric tree)"
        } else {
            "; --lambda adds Pagel's λ"
        }
    );
    let qw = d
        .signal
        .iter()
        .map(|r| r.quantity.len())
        .max()
        .unwrap_or(0)
        .max(8);
    let _ = write!(
        s,
        "{:<qw$}  {:>3}  {:>8}  {:>8}",
        "quantity", "n", "K", "p_K"
    );
    if with_lambda {
        let _ = write!(
            s,
            "  {:>6}  {:>9}  {:>9}  {:>16}",
            "lambda", "p_lambda0", "p_lambda1", "lambda_95ci"
        );
    }
    s.push('\n');
    for r in &d.signal {
        let k = r.k.as_ref().ok();
        let _ = write!(
            s,
            "{:<qw$}  {:>3}  {:>8}  {:>8}",
            r.quantity,
            r.n,
            opt(k.map(|k| k.k)),
            opt(k.map(|k| k.p)),
        );
        if let Some(l) = &r.lambda {
            let l = l.as_ref().ok();
            let _ = write!(
                s,
                "  {:>6}  {:>9}  {:>9}  {:>16}",
                l.map_or_else(|| "-".to_owned(), |l| format!("{:.3}", l.lambda)),
                opt(l.map(|l| l.p_0)),
                opt(l.map(|l| l.p_1)),
                l.map_or_else(
                    || "-".to_owned(),
                    |l| super::model_output::interval_text(&l.interval)
                ),
            );
        }
        let note = note(r);
        if !note.is_empty() {
            let _ = write!(s, "  ({note})");
        }
        s.push('\n');
    }
    s
}
