//! Linear models of one species trait on several predictors (`y ~ x₁ + x₂ + …`, or `y ~ 1`
//! for the mean alone): OLS, PGLS under Brownian motion, PGLS with Pagel's λ by maximum
//! likelihood (each likelihood in linear time, [`crate::three_point`]) and independent
//! contrasts through the origin. β = (XᵀV⁻¹X)⁻¹XᵀV⁻¹y with X = (1, x₁, …, x_m) from the Gram
//! matrix of the columns, Cov(β) = s²(XᵀV⁻¹X)⁻¹, s² = RSS/(n − m − 1), as `nlme::gls` and
//! `lm`; the intercept-only PGLS is the phylogenetic test that the mean is 0.

use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::regression::{
    Method, ProfileInterval, RegressionError, contrasts, maximize_on_unit, profile_interval,
};
use crate::three_point::{Gram, PhyloCovariance};
use crate::tree::Tree;

/// One coefficient with its t test against 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficient {
    /// Estimate.
    pub estimate: f64,
    /// Standard error.
    pub se: f64,
}

impl Coefficient {
    /// estimate / SE (absent for SE 0).
    pub fn t(&self) -> Option<f64> {
        let t = self.estimate / self.se;
        (self.se > 0.0 && t.is_finite()).then_some(t)
    }

    /// Two-sided p under Student's t with `df`.
    pub fn p(&self, df: usize) -> Option<f64> {
        let t = self.t()?;
        let dist = StudentsT::new(0.0, 1.0, df as f64).ok()?;
        let p = 2.0 * dist.cdf(-t.abs());
        p.is_finite().then_some(p.clamp(0.0, 1.0))
    }
}

/// A fitted linear model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelFit {
    /// How it was fitted.
    pub method: Method,
    /// Species used.
    pub n: usize,
    /// The intercept (none for contrasts), then one coefficient per predictor.
    pub intercept: Option<Coefficient>,
    /// One per predictor, in the order given.
    pub slopes: Vec<Coefficient>,
    /// Residual degrees of freedom: n − m − 1 (contrasts: n − 1 − m).
    pub df: usize,
    /// λ used (PGLS).
    pub lambda: Option<f64>,
    /// 95 % profile-likelihood interval of λ (PGLS-λ).
    pub lambda_interval: Option<ProfileInterval>,
    /// ML log-likelihood (absent for contrasts and a perfect fit).
    pub log_likelihood: Option<f64>,
    /// 1 − RSS/RSS₀ against the intercept-only model (absent for it, and when RSS₀ is 0).
    pub r_squared: Option<f64>,
    /// RSS/n (absent for contrasts).
    pub sigma2: Option<f64>,
}

impl ModelFit {
    /// AIC = −2 log L + 2k, k the coefficients, σ² and (PGLS-λ) λ.
    pub fn aic(&self) -> Option<f64> {
        let k = self.slopes.len() + 2 + usize::from(self.method == Method::PglsLambda);
        Some(-2.0 * self.log_likelihood? + 2.0 * k as f64)
    }
}

fn check(xs: &[&[f64]], y: &[f64]) -> Result<usize, RegressionError> {
    let n = y.len();
    if let Some(x) = xs.iter().find(|x| x.len() != n) {
        return Err(RegressionError::Mismatch {
            what: "predictor",
            got: x.len(),
            want: n,
        });
    }
    if n < xs.len() + 2 {
        return Err(RegressionError::TooFewSpecies { n });
    }
    if xs
        .iter()
        .flat_map(|x| x.iter())
        .chain(y)
        .any(|v| !v.is_finite())
    {
        return Err(RegressionError::NotFinite);
    }
    Ok(n)
}

/// Solves the symmetric positive-definite `a` (p × p, row-major) for `b`, and gives a⁻¹ too,
/// by Cholesky; `None` when `a` is singular (a predictor constant, or a combination of
/// others).
fn solve_spd(a: &[f64], b: &[f64], p: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut l = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..=i {
            let s = a[i * p + j] - (0..j).map(|k| l[i * p + k] * l[j * p + k]).sum::<f64>();
            if i == j {
                // Relative to the column's own size: collinear columns leave ~ε of it.
                if s.is_nan() || s <= 1e-10 * a[i * p + i].abs() {
                    return None;
                }
                l[i * p + i] = s.sqrt();
            } else {
                l[i * p + j] = s / l[j * p + j];
            }
        }
    }
    let solve = |rhs: &[f64]| -> Vec<f64> {
        let mut z = rhs.to_vec();
        for i in 0..p {
            z[i] = (z[i] - (0..i).map(|k| l[i * p + k] * z[k]).sum::<f64>()) / l[i * p + i];
        }
        for i in (0..p).rev() {
            z[i] = (z[i] - (i + 1..p).map(|k| l[k * p + i] * z[k]).sum::<f64>()) / l[i * p + i];
        }
        z
    };
    let beta = solve(b);
    let mut inv = vec![0.0; p * p];
    for j in 0..p {
        let mut e = vec![0.0; p];
        e[j] = 1.0;
        for (i, v) in solve(&e).into_iter().enumerate() {
            inv[i * p + j] = v;
        }
    }
    Some((beta, inv))
}

/// The fit from the Gram matrix of (1, x₁, …, x_m, y).
fn from_gram(
    method: Method,
    n: usize,
    g: &Gram,
    lambda: Option<f64>,
) -> Result<ModelFit, RegressionError> {
    let p = g.k - 1;
    let a: Vec<f64> = (0..p)
        .flat_map(|i| (0..p).map(move |j| (i, j)))
        .map(|(i, j)| g.at(i, j))
        .collect();
    let b: Vec<f64> = (0..p).map(|i| g.at(i, p)).collect();
    let (beta, inv) = solve_spd(&a, &b, p).ok_or(RegressionError::ConstantPredictor)?;
    let zz = g.at(p, p);
    let rss = (zz - beta.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>()).max(0.0);
    let df = n - p;
    let s2 = rss / df as f64;
    let coef = |i: usize| Coefficient {
        estimate: beta[i],
        se: (s2 * inv[i * p + i]).max(0.0).sqrt(),
    };
    let nf = n as f64;
    let log_likelihood = (rss > 0.0)
        .then(|| -0.5 * (nf * ((2.0 * std::f64::consts::PI * rss / nf).ln() + 1.0) + g.log_det));
    let rss0 = (zz - g.at(0, p).powi(2) / g.at(0, 0)).max(0.0);
    Ok(ModelFit {
        method,
        n,
        intercept: Some(coef(0)),
        slopes: (1..p).map(coef).collect(),
        df,
        lambda,
        lambda_interval: None,
        log_likelihood,
        r_squared: (p > 1 && rss0 > 0.0).then(|| 1.0 - rss / rss0),
        sigma2: Some(rss / nf),
    })
}

/// The columns (1, x₁, …, x_m, y).
fn columns<'a>(one: &'a [f64], xs: &[&'a [f64]], y: &'a [f64]) -> Vec<&'a [f64]> {
    let mut cols = vec![one];
    cols.extend_from_slice(xs);
    cols.push(y);
    cols
}

/// OLS of `y` on the predictors `xs` (none: the mean and its one-sample t test).
///
/// ```
/// use comparative::model::ols;
/// // y = 1 + 2a − b exactly, plus (0.1, −0.1, 0, 0.1, −0.1).
/// let a = [0.0, 1.0, 2.0, 3.0, 4.0];
/// let b = [1.0, 0.0, 2.0, 1.0, 3.0];
/// let y = [0.1, 2.9, 3.0, 6.1, 5.9];
/// let f = ols(&[&a, &b], &y).unwrap();
/// assert!((f.slopes[0].estimate - 2.0).abs() < 0.1 && (f.slopes[1].estimate + 1.0).abs() < 0.1);
/// assert_eq!(f.df, 2);
/// ```
pub fn ols(xs: &[&[f64]], y: &[f64]) -> Result<ModelFit, RegressionError> {
    let n = check(xs, y)?;
    let one = vec![1.0; n];
    let cols = columns(&one, xs, y);
    let k = cols.len();
    let mut m = vec![0.0; k * k];
    for a in 0..k {
        for b in 0..k {
            m[a * k + b] = cols[a].iter().zip(cols[b]).map(|(u, v)| u * v).sum();
        }
    }
    from_gram(Method::Ols, n, &Gram { k, log_det: 0.0, m }, None)
}

/// PGLS under Brownian motion on the tree's covariance `pc`.
pub fn pgls(pc: &PhyloCovariance, xs: &[&[f64]], y: &[f64]) -> Result<ModelFit, RegressionError> {
    let n = check(xs, y)?;
    let one = vec![1.0; n];
    from_gram(
        Method::PglsBrownian,
        n,
        &pc.gram(1.0, None, &columns(&one, xs, y))?,
        Some(1.0),
    )
}

/// PGLS with Pagel's λ in [0, 1] by maximum likelihood (the search of
/// [`crate::regression::pgls_lambda`]) and its 95 % profile interval.
pub fn pgls_lambda(
    pc: &PhyloCovariance,
    xs: &[&[f64]],
    y: &[f64],
) -> Result<ModelFit, RegressionError> {
    let n = check(xs, y)?;
    let one = vec![1.0; n];
    let cols = columns(&one, xs, y);
    let fit_at = |lambda: f64| {
        from_gram(
            Method::PglsLambda,
            n,
            &pc.gram(lambda, None, &cols)?,
            Some(lambda),
        )
    };
    let eval = |lambda: f64| -> Result<f64, RegressionError> {
        Ok(fit_at(lambda)?.log_likelihood.unwrap_or(f64::INFINITY))
    };
    let (lambda, top) = maximize_on_unit(eval)?;
    let mut fit = fit_at(lambda)?;
    fit.lambda_interval = Some(profile_interval(eval, lambda, top, 1.0)?);
    Ok(fit)
}

/// Independent contrasts of `y` on those of each predictor, through the origin (every tip
/// of `tree` among `tips`); df = (n − 1) − m. Needs one predictor at least.
pub fn pic(
    tree: &Tree,
    tips: &[usize],
    xs: &[&[f64]],
    y: &[f64],
) -> Result<ModelFit, RegressionError> {
    let n = check(xs, y)?;
    if xs.is_empty() {
        return Err(RegressionError::ConstantPredictor);
    }
    let cs: Vec<_> = xs
        .iter()
        .map(|x| contrasts(tree, tips, x, y))
        .collect::<Result<_, _>>()?;
    let cy = &cs[0].y;
    let m = xs.len();
    let count = cy.len();
    if count <= m {
        return Err(RegressionError::TooFewSpecies { n });
    }
    let a: Vec<f64> = (0..m)
        .flat_map(|i| (0..m).map(move |j| (i, j)))
        .map(|(i, j)| cs[i].x.iter().zip(&cs[j].x).map(|(u, v)| u * v).sum())
        .collect();
    let b: Vec<f64> = (0..m)
        .map(|i| cs[i].x.iter().zip(cy).map(|(u, v)| u * v).sum())
        .collect();
    let (beta, inv) = solve_spd(&a, &b, m).ok_or(RegressionError::ConstantPredictor)?;
    let syy: f64 = cy.iter().map(|v| v * v).sum();
    let rss = (syy - beta.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>()).max(0.0);
    let df = count - m;
    let s2 = rss / df as f64;
    Ok(ModelFit {
        method: Method::Pic,
        n,
        intercept: None,
        slopes: (0..m)
            .map(|i| Coefficient {
                estimate: beta[i],
                se: (s2 * inv[i * m + i]).max(0.0).sqrt(),
            })
            .collect(),
        df,
        lambda: None,
        lambda_interval: None,
        log_likelihood: None,
        r_squared: (syy > 0.0).then(|| 1.0 - rss / syy),
        sigma2: None,
    })
}
