//! Phylogenetic signal of one trait over species: Blomberg's K with its permutation p
//! (Blomberg, Garland & Ives 2003, Evolution 57:717–745) and Pagel's (1999) λ by maximum
//! likelihood with likelihood-ratio tests against λ = 0 (no signal) and λ = 1 (Brownian
//! motion), as `phytools::phylosig` computes them. Formulas: `docs/decoupling.md`.

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::regression::{
    ProfileInterval, RegressionError, lambda_transform, maximize_on, profile_interval,
};
use crate::three_point::{Gram, PhyloCovariance, dense_gram};

/// Blomberg's K of a trait with its permutation test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlombergK {
    /// K: the observed ratio of the mean squared error about the phylogenetic mean to that of
    /// the GLS residuals, over its expectation under Brownian motion. 1 under Brownian motion;
    /// below 1 less, above 1 more resemblance among relatives than it predicts.
    pub k: f64,
    /// One-sided permutation p of K (tips shuffled): (1 + #{K_perm ≥ K}) / (1 + permutations).
    pub p: f64,
    /// Permutations drawn.
    pub permutations: usize,
}

/// Pagel's λ of a trait with its likelihood-ratio tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PagelLambda {
    /// λ̂ in [0, λ_max] by maximum likelihood (intercept-only GLS with V_λ).
    pub lambda: f64,
    /// The maximized log-likelihood ℓ(λ̂).
    pub log_likelihood: f64,
    /// ℓ(0): no phylogenetic signal.
    pub log_likelihood_0: f64,
    /// ℓ(1): Brownian motion.
    pub log_likelihood_1: f64,
    /// p of 2(ℓ(λ̂) − ℓ(0)) against χ² with 1 df.
    pub p_0: f64,
    /// p of 2(ℓ(λ̂) − ℓ(1)) against χ² with 1 df.
    pub p_1: f64,
    /// The 95 % profile-likelihood interval of λ, within the search range [0,
    /// [`ProfileInterval::upper_bound`]].
    pub interval: ProfileInterval,
}

/// The whitened intercept column u = L⁻¹1 and the Cholesky factor of `v`.
fn whiten(v: &Mat<f64>, n: usize) -> Result<(Mat<f64>, Vec<f64>), RegressionError> {
    if v.nrows() != n || v.ncols() != n {
        return Err(RegressionError::Mismatch {
            what: "covariance rows",
            got: v.nrows(),
            want: n,
        });
    }
    let llt = v
        .llt(Side::Lower)
        .map_err(|_| RegressionError::NotPositiveDefinite)?;
    let l = llt.L().to_owned();
    let mut one = Mat::<f64>::from_fn(n, 1, |_, _| 1.0);
    solve_lower_triangular_in_place(l.as_ref(), one.as_mut(), Par::Seq);
    let u = (0..n).map(|i| one[(i, 0)]).collect();
    Ok((l, u))
}

fn check(y: &[f64]) -> Result<usize, RegressionError> {
    if y.len() < 3 {
        return Err(RegressionError::TooFewSpecies { n: y.len() });
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(RegressionError::NotFinite);
    }
    Ok(y.len())
}

/// Blomberg's K of `y` on the tree covariance `v`, with `permutations` shuffles of the tips
/// drawn from ChaCha8 seeded with `seed`:
///
/// K = [(y − â)ᵀ(y − â) / (y − â)ᵀV⁻¹(y − â)] / [(tr V − n/(1ᵀV⁻¹1)) / (n − 1)],
/// â = 1ᵀV⁻¹y / 1ᵀV⁻¹1 (phytools' `phylosig(method = "K")`). Dense: O(n³) and n² memory;
/// [`blomberg_k_tree`] gives the same from the tree in linear time.
///
/// ```
/// use comparative::signal::blomberg_k;
/// use comparative::tree::Tree;
/// // On a star tree with equal branches K = 1 for any trait (V = 2I).
/// let t = Tree::parse("(a:2,b:2,c:2,d:2);").unwrap();
/// let v = t.covariance(&t.match_species(&["a", "b", "c", "d"]).unwrap());
/// let k = blomberg_k(&v, &[1.0, 3.0, 2.0, 7.0], 99, 1).unwrap();
/// assert!((k.k - 1.0).abs() < 1e-12);
/// ```
pub fn blomberg_k(
    v: &Mat<f64>,
    y: &[f64],
    permutations: usize,
    seed: u64,
) -> Result<BlombergK, RegressionError> {
    let n = check(y)?;
    let (l, u) = whiten(v, n)?;
    let uu: f64 = u.iter().map(|a| a * a).sum();
    let trace: f64 = (0..n).map(|i| v[(i, i)]).sum();
    let expected = (trace - n as f64 / uu) / (n as f64 - 1.0);
    // K of each column of `ys` (n values a column, one after another), whitened in one
    // triangular solve.
    let k_of = |ys: &[f64]| -> Result<Vec<f64>, RegressionError> {
        let m = ys.len() / n;
        let mut z = Mat::from_fn(n, m, |i, j| ys[j * n + i]);
        solve_lower_triangular_in_place(l.as_ref(), z.as_mut(), Par::Seq);
        Ok((0..m)
            .map(|j| {
                let uz: f64 = (0..n).map(|i| u[i] * z[(i, j)]).sum();
                let zz: f64 = (0..n).map(|i| z[(i, j)] * z[(i, j)]).sum();
                k_from(&ys[j * n..(j + 1) * n], uu, uz, zz, expected)
            })
            .collect())
    };
    with_permutations(y, permutations, seed, k_of)
}

/// [`blomberg_k`] with the covariance kept as the tree: 1ᵀV⁻¹y and yᵀV⁻¹y of the trait and
/// of every permutation by [`PhyloCovariance::intercept_forms`], so time O(n · permutations)
/// and memory O(n), where the dense K needs the n × n covariance (800 MB at 10,000
/// species). Equal to [`blomberg_k`] to rounding, with the same permutations for the same
/// seed; the dense computation where a tip branch is 0.
///
/// ```
/// use comparative::signal::{blomberg_k, blomberg_k_tree};
/// use comparative::three_point::PhyloCovariance;
/// use comparative::tree::Tree;
/// let t = Tree::parse("((a:1,b:3):2,(c:0.5,d:1.5):1);").unwrap();
/// let tips = t.match_species(&["a", "b", "c", "d"]).unwrap();
/// let y = [1.2, 3.4, 2.2, 2.9];
/// let tree = blomberg_k_tree(&PhyloCovariance::new(&t, &tips).unwrap(), &y, 99, 1).unwrap();
/// let dense = blomberg_k(&t.covariance(&tips), &y, 99, 1).unwrap();
/// assert!((tree.k - dense.k).abs() < 1e-12 && tree.p == dense.p);
/// ```
pub fn blomberg_k_tree(
    pc: &PhyloCovariance,
    y: &[f64],
    permutations: usize,
    seed: u64,
) -> Result<BlombergK, RegressionError> {
    let n = check(y)?;
    if pc.len() != n {
        return Err(RegressionError::Mismatch {
            what: "values",
            got: n,
            want: pc.len(),
        });
    }
    let Some(first) = pc.intercept_forms(&[y])? else {
        return blomberg_k(&pc.dense(1.0, None), y, permutations, seed);
    };
    let uu = first.one;
    let expected = (pc.trace() - n as f64 / uu) / (n as f64 - 1.0);
    let k_of = |ys: &[f64]| -> Result<Vec<f64>, RegressionError> {
        let cols: Vec<&[f64]> = ys.chunks(n).collect();
        let f = pc
            .intercept_forms(&cols)?
            .ok_or(RegressionError::NotPositiveDefinite)?;
        Ok(cols
            .iter()
            .zip(f.one_z.iter().zip(&f.z_z))
            .map(|(c, (&uz, &zz))| k_from(c, uu, uz, zz, expected))
            .collect())
    };
    with_permutations(y, permutations, seed, k_of)
}

/// K of one column `y` from 1ᵀV⁻¹1 = `uu`, 1ᵀV⁻¹y = `uz`, yᵀV⁻¹y = `zz` and the expected
/// ratio under Brownian motion.
fn k_from(y: &[f64], uu: f64, uz: f64, zz: f64, expected: f64) -> f64 {
    let a = uz / uu;
    let raw: f64 = y.iter().map(|v| (v - a).powi(2)).sum();
    let gls = zz - uz * uz / uu;
    raw / gls / expected
}

/// K of `y` and its permutation p: `k_of` gives K of each of a batch of columns (n values a
/// column, one after another); the shuffles are Fisher–Yates from ChaCha8 seeded with
/// `seed`, in batches of 256.
fn with_permutations(
    y: &[f64],
    permutations: usize,
    seed: u64,
    k_of: impl Fn(&[f64]) -> Result<Vec<f64>, RegressionError>,
) -> Result<BlombergK, RegressionError> {
    let n = y.len();
    let k = k_of(y)?[0];
    if !k.is_finite() {
        return Err(RegressionError::ConstantPredictor);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut work = y.to_vec();
    let mut at_least = 0usize;
    let mut left = permutations;
    let mut cols = Vec::with_capacity(n * permutations.min(256));
    while left > 0 {
        let m = left.min(256);
        cols.clear();
        for _ in 0..m {
            for i in (1..n).rev() {
                let r = rng.random_range(0..=i);
                work.swap(i, r);
            }
            cols.extend_from_slice(&work);
        }
        // A tie at K's own value counts (an exact permutation of y gives K again).
        let tol = 1e-12 * k.abs();
        at_least += k_of(&cols)?.into_iter().filter(|s| *s >= k - tol).count();
        left -= m;
    }
    Ok(BlombergK {
        k,
        p: (1 + at_least) as f64 / (1 + permutations) as f64,
        permutations,
    })
}

/// The log-likelihood of the intercept-only GLS of `y` with covariance `v`:
/// −½[n(ln(2π·RSS/n) + 1) + ln det V], RSS about the GLS mean.
pub fn intercept_log_likelihood(v: &Mat<f64>, y: &[f64]) -> Result<f64, RegressionError> {
    let n = check(y)?;
    if v.nrows() != n || v.ncols() != n {
        return Err(RegressionError::Mismatch {
            what: "covariance rows",
            got: v.nrows(),
            want: n,
        });
    }
    let one = vec![1.0; n];
    intercept_from_gram(n, &dense_gram(v, &[&one, y])?)
}

/// [`intercept_log_likelihood`] on a tree's covariance after Pagel's `lambda` transform, in
/// linear time ([`crate::three_point`]).
pub fn intercept_log_likelihood_tree(
    pc: &PhyloCovariance,
    lambda: f64,
    y: &[f64],
) -> Result<f64, RegressionError> {
    let n = check(y)?;
    let one = vec![1.0; n];
    intercept_from_gram(n, &pc.gram(lambda, None, &[&one, y])?)
}

/// The intercept-only log-likelihood from the Gram matrix of (1, y).
fn intercept_from_gram(n: usize, g: &Gram) -> Result<f64, RegressionError> {
    let (uu, uz, zz) = (g.at(0, 0), g.at(0, 1), g.at(1, 1));
    let rss = zz - uz * uz / uu;
    let nf = n as f64;
    if rss <= 0.0 {
        return Err(RegressionError::ConstantPredictor);
    }
    Ok(-0.5 * (nf * ((2.0 * std::f64::consts::PI * rss / nf).ln() + 1.0) + g.log_det))
}

/// The largest admissible λ for the covariance `v`, as `phytools::phylosig` bounds it: on an
/// ultrametric tree (equal variances within √ε) the largest variance over the largest
/// covariance (beyond it a tip branch would be negative), else 1.
pub fn lambda_max(v: &Mat<f64>) -> f64 {
    let n = v.nrows();
    let diag = (0..n).map(|i| v[(i, i)]);
    let (lo, hi) = diag.fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    if !(hi > 0.0 && (hi - lo) / hi < 1.49e-8) {
        return 1.0;
    }
    let mut off = 0.0f64;
    for j in 0..n {
        for i in j + 1..n {
            off = off.max(v[(i, j)]);
        }
    }
    if off > 0.0 { (hi / off).max(1.0) } else { 1.0 }
}

/// Pagel's λ of `y` on the tree covariance `v` by maximum likelihood over [0, λ_max]
/// ([`lambda_max`]: 1, or more on an ultrametric tree, as `phytools::phylosig`), with the
/// likelihood-ratio tests against 0 and 1 and the 95 % profile-likelihood interval (χ² with 1 df; `phytools::phylosig(method =
/// "lambda", test = TRUE)` gives the one against 0).
///
/// ```
/// use comparative::signal::pagel_lambda;
/// use comparative::tree::Tree;
/// let t = Tree::parse("(((a:1,b:1):2,c:3):1,(d:2,e:2):2);").unwrap();
/// let v = t.covariance(&t.match_species(&["a", "b", "c", "d", "e"]).unwrap());
/// let l = pagel_lambda(&v, &[1.0, 1.2, 2.0, 5.0, 5.5]).unwrap();
/// // Ultrametric (every tip at depth 4), the deepest internal node at depth 3: λ ≤ 4/3.
/// assert!((l.interval.upper_bound - 4.0 / 3.0).abs() < 1e-12);
/// assert!((0.0..=4.0 / 3.0).contains(&l.lambda));
/// assert!(l.log_likelihood >= l.log_likelihood_0 && l.log_likelihood >= l.log_likelihood_1);
/// assert!(l.interval.low <= l.lambda && l.lambda <= l.interval.high);
/// ```
pub fn pagel_lambda(v: &Mat<f64>, y: &[f64]) -> Result<PagelLambda, RegressionError> {
    let eval = |lambda: f64| intercept_log_likelihood(&lambda_transform(v, lambda), y);
    pagel_search(eval, lambda_max(v))
}

/// [`pagel_lambda`] on the covariance of a tree (pruned to the species), each likelihood in
/// linear time ([`crate::three_point`]); λ up to [`PhyloCovariance::lambda_max`].
pub fn pagel_lambda_tree(pc: &PhyloCovariance, y: &[f64]) -> Result<PagelLambda, RegressionError> {
    check(y)?;
    let eval = |lambda: f64| intercept_log_likelihood_tree(pc, lambda, y);
    pagel_search(eval, pc.lambda_max())
}

/// λ̂ over [0, `hi`] with its tests and profile interval, from the log-likelihood `eval`.
/// Beyond 1 a covariance that is no longer positive definite (λ at `hi`, where the deepest
/// tips meet) has likelihood 0.
fn pagel_search(
    eval: impl Fn(f64) -> Result<f64, RegressionError>,
    hi: f64,
) -> Result<PagelLambda, RegressionError> {
    let eval = |lambda: f64| match eval(lambda) {
        Err(RegressionError::NotPositiveDefinite) if lambda > 1.0 => Ok(f64::NEG_INFINITY),
        other => other,
    };
    let (found, best) = maximize_on(eval, hi)?;
    let (l0, l1) = (eval(0.0)?, eval(1.0)?);
    // The search is to 10⁻⁵: an end can be a hair higher than the optimum found.
    let (lambda, top) = [(found, best), (0.0, l0), (1.0, l1)]
        .into_iter()
        .fold((found, best), |acc, c| if c.1 > acc.1 { c } else { acc });
    let chi = ChiSquared::new(1.0).map_err(|_| RegressionError::NotFinite)?;
    let p = |ll: f64| {
        let lr = (2.0 * (top - ll)).max(0.0);
        (1.0 - chi.cdf(lr)).clamp(0.0, 1.0)
    };
    let interval = profile_interval(eval, lambda, top, hi)?;
    Ok(PagelLambda {
        lambda,
        log_likelihood: top,
        log_likelihood_0: l0,
        log_likelihood_1: l1,
        p_0: p(l0),
        p_1: p(l1),
        interval,
    })
}
