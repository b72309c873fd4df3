//! Regressions of one species trait on another: ordinary least squares, phylogenetically
//! independent contrasts through the origin (Felsenstein 1985; Garland et al. 1992), and
//! generalized least squares under Brownian motion with the tree's covariance (PGLS;
//! Grafen 1989), optionally with Pagel's (1999) λ fitted by maximum likelihood. Each fit
//! carries what is reported beside a slope: the intercept and its SE, R², the maximized
//! log-likelihood and AIC, and the ML residual variance (under PGLS the Brownian rate σ²).
//! Formulas: `docs/decoupling.md`.

use faer::Mat;
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

use crate::three_point::{Gram, PhyloCovariance, dense_gram};
use crate::tree::Tree;

/// Why a regression cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RegressionError {
    /// Fewer than three species (one residual degree of freedom needs three points).
    #[error("{n} species; a regression needs at least three")]
    TooFewSpecies {
        /// Species given.
        n: usize,
    },
    /// `x` and `y` differ in length, or the covariance matrix does not match them.
    #[error("{what}: {got} values where {want} were expected")]
    Mismatch {
        /// What did not match.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The expected length.
        want: usize,
    },
    /// A value is not finite.
    #[error("a value is not finite")]
    NotFinite,
    /// The predictor does not vary (after the phylogenetic transformation): no slope.
    #[error("the predictor does not vary, so it has no slope")]
    ConstantPredictor,
    /// Read with hard polytomies, the tree has too few internal nodes to leave a degree of
    /// freedom: resolve the polytomies (soft) or add species.
    #[error("with hard polytomies the tree's {internal} internal nodes leave no degree of freedom")]
    TooFewNodes {
        /// Internal nodes of the tree.
        internal: usize,
    },
    /// The covariance matrix is not positive definite (a tree with zero-length tips, or
    /// identical tips).
    #[error("the phylogenetic covariance matrix is not positive definite")]
    NotPositiveDefinite,
}

/// Which estimator gave a [`Fit`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Ordinary least squares with an intercept.
    Ols,
    /// Independent contrasts, regression through the origin.
    Pic,
    /// The same contrasts with the degrees of freedom of hard polytomies: one per internal
    /// node of the tree (Purvis & Garland 1993's lower bound).
    PicHardPolytomies,
    /// GLS under Brownian motion (λ = 1).
    PglsBrownian,
    /// GLS with Pagel's λ fitted by maximum likelihood.
    PglsLambda,
    /// GLS under Brownian motion with each species' known sampling variance of its mean
    /// added (Ives, Midford & Garland 2007), σ² by maximum likelihood.
    PglsKnownVariance,
}

impl Method {
    /// Estimated parameters counted by AIC: intercept, slope and σ² (and λ for
    /// [`Method::PglsLambda`]), as R's `AIC` counts them for `lm` and `nlme::gls`; `None` for
    /// contrasts, which have no likelihood here.
    pub fn parameters(self) -> Option<usize> {
        match self {
            Method::Ols | Method::PglsBrownian => Some(3),
            Method::PglsLambda => Some(4),
            Method::PglsKnownVariance => Some(3),
            Method::Pic | Method::PicHardPolytomies => None,
        }
    }

    /// The method's key in outputs (`ols`, `pic`, `pic_hard_polytomies`, `pgls_bm`,
    /// `pgls_lambda`).
    pub fn key(self) -> &'static str {
        match self {
            Method::Ols => "ols",
            Method::Pic => "pic",
            Method::PicHardPolytomies => "pic_hard_polytomies",
            Method::PglsBrownian => "pgls_bm",
            Method::PglsLambda => "pgls_lambda",
            Method::PglsKnownVariance => "pgls_bm_me",
        }
    }
}

/// A fitted slope with its test against zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// How it was fitted.
    pub method: Method,
    /// Species used.
    pub n: usize,
    /// Slope.
    pub slope: f64,
    /// Intercept (none for contrasts, whose regression goes through the origin).
    pub intercept: Option<f64>,
    /// Standard error of the slope; zero for a perfect fit.
    pub se: f64,
    /// Residual degrees of freedom, n − 2 for every method.
    pub df: usize,
    /// Pagel's λ used (1 for Brownian motion, fitted for [`Method::PglsLambda`]).
    pub lambda: Option<f64>,
    /// Maximized (ML, not REML) log-likelihood of OLS and PGLS; absent for contrasts and for a
    /// perfect fit (unbounded).
    pub log_likelihood: Option<f64>,
    /// SE of the intercept, from the same s² = RSS/(n − 2) as the slope's (none for
    /// contrasts).
    pub intercept_se: Option<f64>,
    /// R² = 1 − RSS/RSS₀, RSS₀ that of the intercept-only model with the same covariance
    /// (OLS: the total sum of squares; PGLS: the GLS residual sum of squares about the GLS
    /// mean, as `caper::pgls`; contrasts: Σc_y², which equals PGLS-BM's RSS₀). Absent when
    /// RSS₀ is 0.
    pub r_squared: Option<f64>,
    /// ML residual variance RSS/n: for PGLS the Brownian rate σ² per unit branch length (of
    /// the λ-transformed tree for PGLS-λ); for OLS the residual variance; absent for
    /// contrasts.
    pub sigma2: Option<f64>,
    /// For [`Method::PglsLambda`], the 95 % profile-likelihood interval of λ.
    pub lambda_interval: Option<ProfileInterval>,
}

/// A 95 % profile-likelihood interval of λ: the λ on each side of λ̂ where
/// 2(ℓ(λ̂) − ℓ(λ)) reaches χ²₁(0.95) = 3.8415, or the end of the search range where the
/// likelihood does not fall that far inside it (`*_clipped`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileInterval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
    /// The lower end is the search range's lower end (0), not a crossing.
    pub low_clipped: bool,
    /// The upper end is the search range's upper end, not a crossing.
    pub high_clipped: bool,
    /// The search range's upper end.
    pub upper_bound: f64,
}

impl Fit {
    /// AIC = −2 log L + 2k with k [`Method::parameters`]; absent where the log-likelihood is.
    pub fn aic(&self) -> Option<f64> {
        let k = self.method.parameters()? as f64;
        Some(-2.0 * self.log_likelihood? + 2.0 * k)
    }

    /// The fitted value at predictor `x`, intercept + slope·x (absent for contrasts).
    pub fn fitted(&self, x: f64) -> Option<f64> {
        Some(self.intercept? + self.slope * x)
    }

    /// slope / SE; `None` for a perfect fit (SE zero).
    pub fn t(&self) -> Option<f64> {
        let t = self.slope / self.se;
        (self.se > 0.0 && t.is_finite()).then_some(t)
    }

    /// Two-sided p of the slope against zero under Student's t with [`Fit::df`]; `None`
    /// when t is.
    pub fn p(&self) -> Option<f64> {
        let t = self.t()?;
        let dist = StudentsT::new(0.0, 1.0, self.df as f64).ok()?;
        let p = 2.0 * dist.cdf(-t.abs());
        p.is_finite().then_some(p.clamp(0.0, 1.0))
    }
}

fn check(x: &[f64], y: &[f64]) -> Result<usize, RegressionError> {
    if x.len() != y.len() {
        return Err(RegressionError::Mismatch {
            what: "y",
            got: y.len(),
            want: x.len(),
        });
    }
    if x.len() < 3 {
        return Err(RegressionError::TooFewSpecies { n: x.len() });
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(RegressionError::NotFinite);
    }
    Ok(x.len())
}

/// Ordinary least squares of `y` on `x` with an intercept: slope Sxy / Sxx, SE
/// √(s² / Sxx) with s² = RSS / (n − 2).
pub fn ols(x: &[f64], y: &[f64]) -> Result<Fit, RegressionError> {
    let n = check(x, y)?;
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx <= f64::EPSILON * x.iter().map(|v| v * v).sum::<f64>() {
        return Err(RegressionError::ConstantPredictor);
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let rss: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let df = n - 2;
    let nf = n as f64;
    let s2 = rss / df as f64;
    let tss: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    Ok(Fit {
        method: Method::Ols,
        n,
        slope,
        intercept: Some(intercept),
        se: (s2 / sxx).sqrt(),
        df,
        lambda: None,
        log_likelihood: normal_log_likelihood(nf, rss, 0.0),
        intercept_se: Some((s2 * (1.0 / nf + mx * mx / sxx)).sqrt()),
        r_squared: r_squared(rss, tss),
        sigma2: Some(rss / nf),
        lambda_interval: None,
    })
}

/// The maximized Gaussian log-likelihood of n residuals with whitened residual sum of
/// squares `rss` and covariance log-determinant `log_det`:
/// −½[n(ln(2π·RSS/n) + 1) + ln|V|]; absent for a perfect fit (unbounded).
fn normal_log_likelihood(n: f64, rss: f64, log_det: f64) -> Option<f64> {
    let sigma2 = rss / n;
    (sigma2 > 0.0)
        .then(|| -0.5 * (n * ((2.0 * std::f64::consts::PI * sigma2).ln() + 1.0) + log_det))
}

/// 1 − RSS/RSS₀, absent when RSS₀ is 0.
fn r_squared(rss: f64, rss0: f64) -> Option<f64> {
    (rss0 > 0.0).then(|| 1.0 - rss / rss0)
}

/// Felsenstein's (1985) standardized contrasts of two traits, one per internal node (a
/// polytomy is resolved into a ladder of zero-length branches, which changes no covariance).
#[derive(Debug, Clone, PartialEq)]
pub struct Contrasts {
    /// Standardized contrasts of x: (x₁ − x₂) / √(v₁ + v₂).
    pub x: Vec<f64>,
    /// Standardized contrasts of y, same nodes and signs.
    pub y: Vec<f64>,
    /// Each contrast's variance v₁ + v₂ (branch lengths, extended below the tips).
    pub variance: Vec<f64>,
    /// The node of each contrast, named by one tip on each side (node indices of the tree):
    /// the first tip written in each of the two clades it compares.
    pub between: Vec<(usize, usize)>,
}

/// Independent contrasts of `x` and `y` on `tree`, whose tips `tips[i]` carry `x[i]`,
/// `y[i]`: every tip of `tree` must be among `tips` (prune first).
///
/// At a node with daughters 1 and 2 (values x₁, x₂, branch lengths v₁, v₂), the contrast is
/// (x₁ − x₂) / √(v₁ + v₂); the node takes the value (x₁/v₁ + x₂/v₂) / (1/v₁ + 1/v₂) and its
/// branch is lengthened by v₁v₂ / (v₁ + v₂).
pub fn contrasts(
    tree: &Tree,
    tips: &[usize],
    x: &[f64],
    y: &[f64],
) -> Result<Contrasts, RegressionError> {
    check(x, y)?;
    let nodes = tree.nodes();
    let tree_tips = tree.tips().len();
    if tips.len() != x.len() || tree_tips != x.len() {
        return Err(RegressionError::Mismatch {
            what: "tree tips",
            got: tree_tips,
            want: x.len(),
        });
    }
    // (x, y, extra branch length) of each node once its clade is reduced.
    let mut value: Vec<Option<(f64, f64, f64)>> = vec![None; nodes.len()];
    for (i, &t) in tips.iter().enumerate() {
        value[t] = Some((x[i], y[i], 0.0));
    }
    let mut out = Contrasts {
        x: Vec::with_capacity(x.len()),
        y: Vec::with_capacity(x.len()),
        variance: Vec::with_capacity(x.len()),
        between: Vec::with_capacity(x.len()),
    };
    // One tip of each node's clade (its first written), to name the contrasts.
    let mut first_tip: Vec<usize> = (0..nodes.len()).collect();
    for i in (0..nodes.len()).rev() {
        let children = &nodes[i].children;
        if children.is_empty() {
            continue;
        }
        let mut acc: Option<(f64, f64, f64)> = None;
        first_tip[i] = first_tip[children[0]];
        for &c in children {
            let Some((cx, cy, extra)) = value[c] else {
                return Err(RegressionError::Mismatch {
                    what: "tree tips with values",
                    got: tips.len(),
                    want: tree_tips,
                });
            };
            let v = nodes[c].length + extra;
            acc = Some(match acc {
                None => (cx, cy, v),
                Some((ax, ay, av)) => {
                    let var = av + v;
                    let s = var.sqrt();
                    out.x.push((ax - cx) / s);
                    out.y.push((ay - cy) / s);
                    out.variance.push(var);
                    out.between.push((first_tip[i], first_tip[c]));
                    if av == 0.0 || v == 0.0 {
                        // A zero-length tip: the node's value is the tip's (the limit of the
                        // weighted mean), with no length added.
                        let (zx, zy) = if av == 0.0 { (ax, ay) } else { (cx, cy) };
                        (zx, zy, 0.0)
                    } else {
                        let (wa, wc) = (1.0 / av, 1.0 / v);
                        (
                            (ax * wa + cx * wc) / (wa + wc),
                            (ay * wa + cy * wc) / (wa + wc),
                            av * v / var,
                        )
                    }
                }
            });
        }
        // acc holds the branch length below the node; the node's own adds in its parent.
        value[i] = acc;
    }
    Ok(out)
}

/// Regression of y contrasts on x contrasts through the origin: slope Σcₓc_y / Σcₓ²,
/// SE √(s² / Σcₓ²) with s² = Σ(c_y − b cₓ)² / (m − 1) for m = n − 1 contrasts.
pub fn pic(tree: &Tree, tips: &[usize], x: &[f64], y: &[f64]) -> Result<Fit, RegressionError> {
    let c = contrasts(tree, tips, x, y)?;
    let m = c.x.len();
    let sxx: f64 = c.x.iter().map(|v| v * v).sum();
    if sxx <= 0.0 || m < 2 {
        return Err(RegressionError::ConstantPredictor);
    }
    let sxy: f64 = c.x.iter().zip(&c.y).map(|(a, b)| a * b).sum();
    let slope = sxy / sxx;
    let rss: f64 =
        c.x.iter()
            .zip(&c.y)
            .map(|(a, b)| (b - slope * a).powi(2))
            .sum();
    let df = m - 1;
    let syy: f64 = c.y.iter().map(|v| v * v).sum();
    Ok(Fit {
        method: Method::Pic,
        n: x.len(),
        slope,
        intercept: None,
        se: (rss / df as f64 / sxx).sqrt(),
        df,
        lambda: None,
        log_likelihood: None,
        intercept_se: None,
        r_squared: r_squared(rss, syy),
        sigma2: None,
        lambda_interval: None,
    })
}

/// [`pic`] on a tree with polytomies, read as hard (simultaneous splits): the contrasts that
/// resolve a polytomy are not all independent, so the degrees of freedom are bounded below
/// by one per internal node, df = (internal nodes) − 1, instead of n − 2 (Purvis & Garland
/// 1993; Garland & Díaz-Uriarte 1999). The slope is [`pic`]'s; s² and the SE use the
/// bounded df, so t and p are conservative. On a fully bifurcating tree it equals [`pic`].
///
/// ```
/// use comparative::regression::{pic, pic_hard_polytomies};
/// use comparative::tree::Tree;
/// let tree = Tree::parse("((a:1,b:1,c:1):1,(d:1,e:1):1);").unwrap();
/// let tips = tree.match_species(&["a", "b", "c", "d", "e"]).unwrap();
/// let (x, y) = ([1.0, 2.0, 4.0, 3.0, 6.0], [1.5, 2.0, 5.0, 2.5, 7.0]);
/// let soft = pic(&tree, &tips, &x, &y).unwrap();
/// let hard = pic_hard_polytomies(&tree, &tips, &x, &y).unwrap();
/// assert_eq!((soft.df, hard.df), (3, 2));
/// assert_eq!(soft.slope, hard.slope);
/// assert!(hard.se > soft.se);
/// ```
pub fn pic_hard_polytomies(
    tree: &Tree,
    tips: &[usize],
    x: &[f64],
    y: &[f64],
) -> Result<Fit, RegressionError> {
    let soft = pic(tree, tips, x, y)?;
    let internal = tree
        .nodes()
        .iter()
        .filter(|n| n.children.len() >= 2)
        .count();
    let df = internal.saturating_sub(1);
    if df == 0 {
        return Err(RegressionError::TooFewNodes { internal });
    }
    Ok(Fit {
        method: Method::PicHardPolytomies,
        // s² = RSS / df: the SE scales with √(soft df / df).
        se: soft.se * (soft.df as f64 / df as f64).sqrt(),
        df,
        ..soft
    })
}

/// GLS of `y` on `x` (with an intercept) given the residual covariance `v`:
/// β = (XᵀV⁻¹X)⁻¹XᵀV⁻¹y, solved by whitening with the Cholesky factor V = LLᵀ (faer);
/// SE from s² = RSS / (n − 2), RSS = (y − Xβ)ᵀV⁻¹(y − Xβ), as in `nlme::gls`.
fn gls(v: &Mat<f64>, x: &[f64], y: &[f64]) -> Result<Gls, RegressionError> {
    let n = check(x, y)?;
    if v.nrows() != n || v.ncols() != n {
        return Err(RegressionError::Mismatch {
            what: "covariance rows",
            got: v.nrows(),
            want: n,
        });
    }
    let one = vec![1.0; n];
    gls_from_gram(n, &dense_gram(v, &[&one, x, y])?)
}

/// [`gls`] with the covariance of a tree, after Pagel's λ transform and with known tip
/// variances `extra`, in linear time (the three-point algorithm).
fn tree_gls(
    pc: &PhyloCovariance,
    lambda: f64,
    extra: Option<&[f64]>,
    x: &[f64],
    y: &[f64],
) -> Result<Gls, RegressionError> {
    let n = check(x, y)?;
    let one = vec![1.0; n];
    gls_from_gram(n, &pc.gram(lambda, extra, &[&one, x, y])?)
}

/// The GLS numbers from the Gram matrix of the whitened columns (1, x, y) -> (u, w, z) and
/// ln det V.
fn gls_from_gram(n: usize, g: &Gram) -> Result<Gls, RegressionError> {
    let (uu, uw, ww) = (g.at(0, 0), g.at(0, 1), g.at(1, 1));
    let (uz, wz, zz) = (g.at(0, 2), g.at(1, 2), g.at(2, 2));
    let det = uu * ww - uw * uw;
    if det <= f64::EPSILON * uu * ww || !det.is_finite() {
        return Err(RegressionError::ConstantPredictor);
    }
    let intercept = (ww * uz - uw * wz) / det;
    let slope = (uu * wz - uw * uz) / det;
    let rss = (zz - intercept * uz - slope * wz).max(0.0);
    let log_likelihood = normal_log_likelihood(n as f64, rss, g.log_det).unwrap_or(f64::INFINITY);
    let df = n - 2;
    let s2 = rss / df as f64;
    // The intercept-only model's RSS about the GLS mean uz/uu.
    let rss0 = (zz - uz * uz / uu).max(0.0);
    Ok(Gls {
        slope,
        intercept,
        se: (s2 * uu / det).sqrt(),
        intercept_se: (s2 * ww / det).sqrt(),
        log_likelihood,
        r_squared: r_squared(rss, rss0),
        sigma2: rss / n as f64,
    })
}

/// A GLS fit's numbers (log-likelihood +∞ for a perfect fit).
struct Gls {
    slope: f64,
    intercept: f64,
    se: f64,
    intercept_se: f64,
    log_likelihood: f64,
    r_squared: Option<f64>,
    sigma2: f64,
}

impl Gls {
    /// The [`Fit`] of `method` at `lambda` on `n` species.
    fn fit(self, method: Method, n: usize, lambda: f64) -> Fit {
        Fit {
            method,
            n,
            slope: self.slope,
            intercept: Some(self.intercept),
            se: self.se,
            df: n - 2,
            lambda: Some(lambda),
            log_likelihood: self
                .log_likelihood
                .is_finite()
                .then_some(self.log_likelihood),
            intercept_se: Some(self.intercept_se),
            r_squared: self.r_squared,
            sigma2: Some(self.sigma2),
            lambda_interval: None,
        }
    }
}

/// PGLS under Brownian motion: GLS with `v` the tree's covariance ([`Tree::covariance`]).
pub fn pgls(v: &Mat<f64>, x: &[f64], y: &[f64]) -> Result<Fit, RegressionError> {
    Ok(gls(v, x, y)?.fit(Method::PglsBrownian, x.len(), 1.0))
}

/// Pagel's λ transform: off-diagonal covariances times λ, variances kept.
pub fn lambda_transform(v: &Mat<f64>, lambda: f64) -> Mat<f64> {
    Mat::from_fn(v.nrows(), v.ncols(), |i, j| {
        if i == j {
            v[(i, j)]
        } else {
            lambda * v[(i, j)]
        }
    })
}

/// PGLS with Pagel's λ in [0, 1] chosen by maximum likelihood (profile likelihood over λ
/// with σ² and β at their ML values: a grid of 21 values, then golden-section search to
/// 10⁻⁵ around the best), the slope and SE then as in [`pgls`] at that λ.
pub fn pgls_lambda(v: &Mat<f64>, x: &[f64], y: &[f64]) -> Result<Fit, RegressionError> {
    let eval = |lambda: f64| -> Result<f64, RegressionError> {
        Ok(gls(&lambda_transform(v, lambda), x, y)?.log_likelihood)
    };
    let (lambda, _) = maximize_on_unit(eval)?;
    Ok(gls(&lambda_transform(v, lambda), x, y)?.fit(Method::PglsLambda, x.len(), lambda))
}

/// [`pgls`] on the covariance of a tree (pruned to the species, `pc`), in linear time by the
/// three-point algorithm ([`crate::three_point`]); equal to the dense fit.
pub fn pgls_tree(pc: &PhyloCovariance, x: &[f64], y: &[f64]) -> Result<Fit, RegressionError> {
    Ok(tree_gls(pc, 1.0, None, x, y)?.fit(Method::PglsBrownian, x.len(), 1.0))
}

/// [`pgls_lambda`] on the covariance of a tree, each likelihood in linear time by the
/// three-point algorithm, with λ in [0, 1] (the range of `caper::pgls` and `phylolm`) and
/// its 95 % profile-likelihood interval ([`ProfileInterval`]); the same λ̂ and fit as the
/// dense search.
pub fn pgls_lambda_tree(
    pc: &PhyloCovariance,
    x: &[f64],
    y: &[f64],
) -> Result<Fit, RegressionError> {
    check(x, y)?;
    let eval = |lambda: f64| -> Result<f64, RegressionError> {
        Ok(tree_gls(pc, lambda, None, x, y)?.log_likelihood)
    };
    let (lambda, top) = maximize_on_unit(eval)?;
    let mut fit = tree_gls(pc, lambda, None, x, y)?.fit(Method::PglsLambda, x.len(), lambda);
    fit.lambda_interval = Some(profile_interval(eval, lambda, top, 1.0)?);
    Ok(fit)
}

/// PGLS under Brownian motion with known sampling variances (Ives, Midford & Garland 2007,
/// Syst. Biol. 56:252–270): y = Xβ + e, e ~ N(0, σ²C + M), M = diag(`known`), each species'
/// squared standard error of its mean. σ² is found by maximum likelihood (golden-section
/// search on ln σ² over 10⁻⁸ to 10² times the plain PGLS-BM σ², to 10⁻⁸), β̂ is the GLS
/// estimate at σ̂², and Cov(β̂) = (XᵀV̂⁻¹X)⁻¹ with V̂ = σ̂²C + M (the variance is modelled,
/// not rescaled by RSS / df). Only the response's error is modelled: a predictor measured
/// with error still attenuates the slope. With every known variance 0 it is [`pgls_tree`].
pub fn pgls_known_variance(
    pc: &PhyloCovariance,
    x: &[f64],
    y: &[f64],
    known: &[f64],
) -> Result<Fit, RegressionError> {
    let n = check(x, y)?;
    if known.len() != n {
        return Err(RegressionError::Mismatch {
            what: "known variances",
            got: known.len(),
            want: n,
        });
    }
    if known.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err(RegressionError::NotFinite);
    }
    let one = vec![1.0; n];
    let nf = n as f64;
    // V = σ²(C + M/σ²): the Gram matrix and ln det of C + M/σ².
    let at = |sigma2: f64| -> Result<(Gram, f64), RegressionError> {
        let extra: Vec<f64> = known.iter().map(|m| m / sigma2).collect();
        let g = pc.gram(1.0, Some(&extra), &[&one, x, y])?;
        let log_det = g.log_det + nf * sigma2.ln();
        Ok((g, log_det))
    };
    // β̂ and RSS_W (of C + M/σ²) from the Gram matrix of (1, x, y).
    let solve = |g: &Gram| -> Result<(f64, f64, f64, f64), RegressionError> {
        let (uu, uw, ww) = (g.at(0, 0), g.at(0, 1), g.at(1, 1));
        let (uz, wz, zz) = (g.at(0, 2), g.at(1, 2), g.at(2, 2));
        let det = uu * ww - uw * uw;
        if det <= f64::EPSILON * uu * ww || !det.is_finite() {
            return Err(RegressionError::ConstantPredictor);
        }
        let intercept = (ww * uz - uw * wz) / det;
        let slope = (uu * wz - uw * uz) / det;
        Ok((
            intercept,
            slope,
            (zz - intercept * uz - slope * wz).max(0.0),
            det,
        ))
    };
    let ll = |t: f64| -> Result<f64, RegressionError> {
        let sigma2 = t.exp();
        let (g, log_det) = at(sigma2)?;
        let (_, _, rss, _) = solve(&g)?;
        Ok(-0.5 * (nf * (2.0 * std::f64::consts::PI).ln() + log_det + rss / sigma2))
    };
    let start = tree_gls(pc, 1.0, None, x, y)?.sigma2;
    if start.is_nan() || start <= 0.0 {
        return Err(RegressionError::ConstantPredictor);
    }
    let (lo, hi) = (
        start.ln() - 8.0 * std::f64::consts::LN_10,
        start.ln() + 2.0 * std::f64::consts::LN_10,
    );
    // A grid of 41 on ln σ², then golden-section search around the best.
    let (t, log_likelihood) = maximize_between(ll, lo, hi, 40, 1e-8)?;
    let sigma2 = t.exp();
    let (g, _) = at(sigma2)?;
    let (intercept, slope, rss, det) = solve(&g)?;
    // Gram entries are of (C + M/σ²)⁻¹ = σ²V⁻¹: (XᵀV⁻¹X)⁻¹ = σ²(XᵀW⁻¹X)⁻¹.
    let (uu, ww) = (g.at(0, 0), g.at(1, 1));
    let rss0 = (g.at(2, 2) - g.at(0, 2).powi(2) / uu).max(0.0);
    Ok(Fit {
        method: Method::PglsKnownVariance,
        n,
        slope,
        intercept: Some(intercept),
        se: (sigma2 * uu / det).sqrt(),
        df: n - 2,
        lambda: Some(1.0),
        log_likelihood: Some(log_likelihood),
        intercept_se: Some((sigma2 * ww / det).sqrt()),
        r_squared: r_squared(rss, rss0),
        sigma2: Some(sigma2),
        lambda_interval: None,
    })
}

/// χ²₁(0.95) / 2: how far the log-likelihood falls at the ends of a 95 % profile interval.
pub(crate) fn half_chi2_95() -> f64 {
    ChiSquared::new(1.0).map_or(1.920_729_410_347_062, |c| c.inverse_cdf(0.95) / 2.0)
}

/// The 95 % profile-likelihood interval of a parameter in [0, `hi`] with maximum `top` at
/// `best`: on each side, the end of the range if ℓ stays above `top` − χ²₁(0.95)/2 there,
/// else the crossing nearest the end found by bisection to 10⁻¹⁰ between `best` and it.
pub(crate) fn profile_interval<E>(
    eval: impl Fn(f64) -> Result<f64, E>,
    best: f64,
    top: f64,
    hi: f64,
) -> Result<ProfileInterval, E> {
    let target = top - half_chi2_95();
    let side = |end: f64| -> Result<(f64, bool), E> {
        let at_end = eval(end)?;
        // A bound where the covariance is singular (λ_max above 1) has no likelihood of its
        // own (−∞): the likelihood just inside it decides.
        let at_end = if at_end == f64::NEG_INFINITY && end > 1.0 {
            eval(end * (1.0 - 1e-9))?
        } else {
            at_end
        };
        if at_end >= target {
            return Ok((end, true));
        }
        // ℓ(inside) ≥ target > ℓ(outside).
        let (mut inside, mut outside) = (best, end);
        while (outside - inside).abs() > 1e-10 {
            let mid = 0.5 * (inside + outside);
            if eval(mid)? >= target {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        Ok((0.5 * (inside + outside), false))
    };
    let (low, low_clipped) = side(0.0)?;
    let (high, high_clipped) = side(hi)?;
    Ok(ProfileInterval {
        low,
        high,
        low_clipped,
        high_clipped,
        upper_bound: hi,
    })
}

/// The maximum of `eval` over [0, 1] as (argument, value): a grid of 21 values, then
/// golden-section search to 10⁻⁵ around the best of them (the grid value if the search ends
/// lower). Used for Pagel's λ.
pub(crate) fn maximize_on_unit<E>(eval: impl Fn(f64) -> Result<f64, E>) -> Result<(f64, f64), E> {
    maximize_on(eval, 1.0)
}

/// [`maximize_on_unit`] over [0, `hi`]: the grid of 21 values spans [0, `hi`].
pub(crate) fn maximize_on<E>(
    eval: impl Fn(f64) -> Result<f64, E>,
    hi: f64,
) -> Result<(f64, f64), E> {
    maximize_between(eval, 0.0, hi, 20, 1e-5)
}

/// The maximum of `eval` over [`lo`, `hi`] as (argument, value): a grid of `steps` + 1
/// values, then golden-section search to `tolerance` between the neighbours of the best
/// (the grid value if the search ends lower).
fn maximize_between<E>(
    eval: impl Fn(f64) -> Result<f64, E>,
    lo: f64,
    hi: f64,
    steps: usize,
    tolerance: f64,
) -> Result<(f64, f64), E> {
    let grid: Vec<f64> = (0..=steps)
        .map(|i| lo + (hi - lo) * i as f64 / steps as f64)
        .collect();
    let mut best = (0usize, f64::NEG_INFINITY);
    for (i, &l) in grid.iter().enumerate() {
        let ll = eval(l)?;
        if ll > best.1 {
            best = (i, ll);
        }
    }
    let (mut a, mut b) = (
        grid[best.0.saturating_sub(1)],
        grid[(best.0 + 1).min(grid.len() - 1)],
    );
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (eval(c)?, eval(d)?);
    while b - a > tolerance {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = eval(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + phi * (b - a);
            fd = eval(d)?;
        }
    }
    let lambda = (a + b) / 2.0;
    let at = eval(lambda)?;
    Ok(if best.1 >= at {
        (grid[best.0], best.1)
    } else {
        (lambda, at)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ols_by_hand() {
        // y = 1 + 2x + (0, 0.5, -0.5, 0): Sxx = 5, Sxy = 9.5, slope 1.9.
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 3.5, 4.5, 7.0];
        let f = ols(&x, &y).unwrap();
        assert_relative_eq!(f.slope, 1.9, epsilon = 1e-12);
        assert_relative_eq!(f.intercept.unwrap(), 1.15, epsilon = 1e-12);
        // Residuals -0.15, 0.45, -0.45, 0.15: RSS 0.45, s² 0.225, SE √(0.225/5).
        assert_relative_eq!(f.se, (0.045f64).sqrt(), epsilon = 1e-12);
        assert_eq!(f.df, 2);
        assert!(f.p().unwrap() < 0.05);
        assert_eq!(
            ols(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]),
            Err(RegressionError::ConstantPredictor)
        );
        assert_eq!(
            ols(&[1.0, 2.0], &[1.0, 2.0]),
            Err(RegressionError::TooFewSpecies { n: 2 })
        );
    }

    #[test]
    fn perfect_fit_has_no_t() {
        let f = ols(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]).unwrap();
        assert_relative_eq!(f.slope, 2.0, epsilon = 1e-12);
        assert!(f.se < 1e-12);
        assert_eq!(f.t().filter(|t| t.abs() < 1e12), None);
    }

    #[test]
    fn lambda_zero_on_unstructured_data_and_bounded() {
        let tree = Tree::parse("(((A:1,B:1):1,C:2):1,(D:2,E:2):1);").unwrap();
        let names = ["A", "B", "C", "D", "E"];
        let tips = tree.match_species(&names).unwrap();
        let v = tree.covariance(&tips);
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [2.0, 1.0, 4.0, 3.0, 6.0];
        let f = pgls_lambda(&v, &x, &y).unwrap();
        let l = f.lambda.unwrap();
        assert!((0.0..=1.0).contains(&l));
        // No λ on the grid beats the optimum.
        for i in 0..=100 {
            let g = gls(&lambda_transform(&v, i as f64 / 100.0), &x, &y).unwrap();
            assert!(g.log_likelihood <= f.log_likelihood.unwrap() + 1e-9);
        }
    }
}
