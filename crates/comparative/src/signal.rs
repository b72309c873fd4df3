//! Phylogenetic signal of one trait over species: Blomberg's K with its permutation p
//! (Blomberg, Garland & Ives 2003, Evolution 57:717–745) and Pagel's (1999) λ by maximum
//! likelihood with likelihood-ratio tests against λ = 0 (no signal) and λ = 1 (Brownian
//! motion), as `phytools::phylosig` computes them. Formulas: `docs/decoupling.md`.

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::regression::{RegressionError, lambda_transform, maximize_on_unit};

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
    /// λ̂ in [0, 1] by maximum likelihood (intercept-only GLS with V_λ).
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
/// â = 1ᵀV⁻¹y / 1ᵀV⁻¹1 (phytools' `phylosig(method = "K")`).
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
    // K of each column of `ys` (n × m), whitened in one triangular solve.
    let k_of = |ys: Mat<f64>| -> Vec<f64> {
        let mut z = ys.clone();
        solve_lower_triangular_in_place(l.as_ref(), z.as_mut(), Par::Seq);
        (0..ys.ncols())
            .map(|j| {
                let uz: f64 = (0..n).map(|i| u[i] * z[(i, j)]).sum();
                let zz: f64 = (0..n).map(|i| z[(i, j)] * z[(i, j)]).sum();
                let a = uz / uu;
                let raw: f64 = (0..n).map(|i| (ys[(i, j)] - a).powi(2)).sum();
                let gls = zz - uz * uz / uu;
                raw / gls / expected
            })
            .collect()
    };
    let k = k_of(Mat::from_fn(n, 1, |i, _| y[i]))[0];
    if !k.is_finite() {
        return Err(RegressionError::ConstantPredictor);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut work = y.to_vec();
    let mut at_least = 0usize;
    let mut left = permutations;
    while left > 0 {
        let m = left.min(256);
        let mut cols = Mat::<f64>::zeros(n, m);
        for j in 0..m {
            // Fisher–Yates.
            for i in (1..n).rev() {
                let r = rng.random_range(0..=i);
                work.swap(i, r);
            }
            for (i, w) in work.iter().enumerate() {
                cols[(i, j)] = *w;
            }
        }
        // A tie at K's own value counts (an exact permutation of y gives K again).
        let tol = 1e-12 * k.abs();
        at_least += k_of(cols).into_iter().filter(|s| *s >= k - tol).count();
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
    let (l, u) = whiten(v, n)?;
    let mut z = Mat::<f64>::from_fn(n, 1, |i, _| y[i]);
    solve_lower_triangular_in_place(l.as_ref(), z.as_mut(), Par::Seq);
    let uu: f64 = u.iter().map(|a| a * a).sum();
    let uz: f64 = (0..n).map(|i| u[i] * z[(i, 0)]).sum();
    let zz: f64 = (0..n).map(|i| z[(i, 0)].powi(2)).sum();
    let rss = zz - uz * uz / uu;
    let nf = n as f64;
    let log_det: f64 = (0..n).map(|i| l[(i, i)].ln()).sum::<f64>() * 2.0;
    if rss <= 0.0 {
        return Err(RegressionError::ConstantPredictor);
    }
    Ok(-0.5 * (nf * ((2.0 * std::f64::consts::PI * rss / nf).ln() + 1.0) + log_det))
}

/// Pagel's λ of `y` on the tree covariance `v` by maximum likelihood over [0, 1], with the
/// likelihood-ratio tests against 0 and 1 (χ² with 1 df; `phytools::phylosig(method =
/// "lambda", test = TRUE)` gives the one against 0).
///
/// ```
/// use comparative::signal::pagel_lambda;
/// use comparative::tree::Tree;
/// let t = Tree::parse("(((a:1,b:1):2,c:3):1,(d:2,e:2):2);").unwrap();
/// let v = t.covariance(&t.match_species(&["a", "b", "c", "d", "e"]).unwrap());
/// let l = pagel_lambda(&v, &[1.0, 1.2, 2.0, 5.0, 5.5]).unwrap();
/// assert!((0.0..=1.0).contains(&l.lambda));
/// assert!(l.log_likelihood >= l.log_likelihood_0 && l.log_likelihood >= l.log_likelihood_1);
/// ```
pub fn pagel_lambda(v: &Mat<f64>, y: &[f64]) -> Result<PagelLambda, RegressionError> {
    let eval = |lambda: f64| intercept_log_likelihood(&lambda_transform(v, lambda), y);
    let (found, best) = maximize_on_unit(eval)?;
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
    Ok(PagelLambda {
        lambda,
        log_likelihood: top,
        log_likelihood_0: l0,
        log_likelihood_1: l1,
        p_0: p(l0),
        p_1: p(l1),
    })
}
