//! Student t tests of a mean difference, with their two-sided p values and confidence
//! intervals: Welch's (1947) unequal-variance test of two independent samples and the paired
//! (one-sample) t test of differences. These hold their nominal coverage at any sample size
//! for normal data, where a percentile bootstrap of 3–10 values does not (docs/decoupling.md).

use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::decoupling::Summary;

/// A t test of a mean difference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TTest {
    /// The estimated difference.
    pub estimate: f64,
    /// Its standard error.
    pub se: f64,
    /// Degrees of freedom (Welch–Satterthwaite's, fractional, for two samples).
    pub df: f64,
    /// t = estimate / se.
    pub t: f64,
    /// Two-sided p value of H₀: difference 0, 2·P(T_df > |t|).
    pub p: f64,
    /// Lower bound of the confidence interval estimate − t_{df, 1−α/2}·se.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

/// The test and interval of `estimate` with standard error `se` on `df` degrees of freedom;
/// `None` when the SE is 0 (no spread: t is undefined) or anything is not finite.
fn t_test(estimate: f64, se: f64, df: f64, level: f64) -> Option<TTest> {
    if !(se > 0.0 && se.is_finite() && estimate.is_finite() && df > 0.0) {
        return None;
    }
    if !(level > 0.0 && level < 1.0) {
        return None;
    }
    let dist = StudentsT::new(0.0, 1.0, df).ok()?;
    let t = estimate / se;
    let p = (2.0 * dist.cdf(-t.abs())).min(1.0);
    let q = dist.inverse_cdf(1.0 - (1.0 - level) / 2.0);
    let test = TTest {
        estimate,
        se,
        df,
        t,
        p,
        low: estimate - q * se,
        high: estimate + q * se,
    };
    [test.t, test.p, test.low, test.high]
        .iter()
        .all(|v| v.is_finite())
        .then_some(test)
}

/// Welch's t test of mean(a) − mean(b): SE² = s_a²/n_a + s_b²/n_b and the
/// Welch–Satterthwaite df = SE⁴ / [(s_a²/n_a)²/(n_a − 1) + (s_b²/n_b)²/(n_b − 1)], as R's
/// `t.test(a, b)`. `None` below two values in either sample or when both SDs are 0.
///
/// ```
/// use comparative::decoupling::Summary;
/// use comparative::ttest::welch;
/// let t = welch(&Summary::of(&[1.0, 2.0, 3.0]), &Summary::of(&[0.0, 1.0, 2.0]), 0.95).unwrap();
/// // Equal sizes and SDs: df = 2(n − 1).
/// assert!((t.estimate - 1.0).abs() < 1e-12 && (t.df - 4.0).abs() < 1e-9);
/// ```
pub fn welch(a: &Summary, b: &Summary, level: f64) -> Option<TTest> {
    if a.n < 2 || b.n < 2 {
        return None;
    }
    let (va, vb) = (a.sd?.powi(2) / a.n as f64, b.sd?.powi(2) / b.n as f64);
    let se2 = va + vb;
    let df = se2 * se2 / (va * va / (a.n as f64 - 1.0) + vb * vb / (b.n as f64 - 1.0));
    t_test(a.mean? - b.mean?, se2.sqrt(), df, level)
}

/// The paired t test of the differences dᵢ = aᵢ − bᵢ summarised by `d`: SE = s_d/√n,
/// df = n − 1, as R's `t.test(a, b, paired = TRUE)`. `None` below two pairs or when every
/// difference is the same.
pub fn paired(d: &Summary, level: f64) -> Option<TTest> {
    if d.n < 2 {
        return None;
    }
    t_test(
        d.mean?,
        d.sd? / (d.n as f64).sqrt(),
        d.n as f64 - 1.0,
        level,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Welch's test against values computed apart from statrs: the SE and df by hand, p and
    /// the t quantile by Simpson integration of the t density in Python (the script:
    /// `upper(t, v)` = ∫ₜ^∞ Γ((v+1)/2)/(√(vπ)Γ(v/2)) (1 + x²/v)^(−(v+1)/2) dx after
    /// x = tan u, 200,000 intervals; the quantile by bisection on it), which reproduces the
    /// closed form of the t CDF at 4 df, F = ½ + ¾x − ¼x³ with x = t/√(4 + t²), to 1e-14.
    #[test]
    fn welch_matches_an_independent_computation() {
        let a = Summary::of(&[0.9, 1.0, 1.1, 1.2, 0.95]);
        let b = Summary::of(&[0.5, 0.55, 0.45, 0.6]);
        let w = welch(&a, &b, 0.95).unwrap();
        // Means 1.03 and 0.525; s_a² = 0.058/4, s_b² = 0.0125/3.
        let (va, vb) = (0.058 / 4.0 / 5.0, 0.0125 / 3.0 / 4.0);
        let se = f64::sqrt(va + vb);
        let df = (va + vb) * (va + vb) / (va * va / 4.0 + vb * vb / 3.0);
        assert_relative_eq!(w.estimate, 0.505, epsilon = 1e-12);
        assert_relative_eq!(w.se, se, epsilon = 1e-12);
        assert_relative_eq!(w.df, df, epsilon = 1e-9);
        assert_relative_eq!(w.df, 6.305_007_843_837, epsilon = 1e-9);
        assert_relative_eq!(w.t, 8.043_617_879_009, epsilon = 1e-9);
        assert_relative_eq!(w.p, 1.530_998_0e-4, max_relative = 1e-6);
        assert_relative_eq!(w.low, 0.353_159_870_6, epsilon = 1e-7);
        assert_relative_eq!(w.high, 0.656_840_129_4, epsilon = 1e-7);
        // Equal n and SDs: df = 2(n − 1) = 4, and p from the closed form at 4 df.
        let w = welch(
            &Summary::of(&[1.0, 2.0, 3.0]),
            &Summary::of(&[0.0, 1.0, 2.0]),
            0.95,
        )
        .unwrap();
        assert_relative_eq!(w.df, 4.0, epsilon = 1e-9);
        let x = w.t / (4.0 + w.t * w.t).sqrt();
        assert_relative_eq!(
            w.p,
            2.0 * (0.5 - 0.75 * x + 0.25 * x.powi(3)),
            epsilon = 1e-12
        );
    }

    #[test]
    fn paired_by_hand() {
        // Differences 1, 2, 3: mean 2, SD 1, SE 1/√3, df 2, t = 2√3. At 2 df
        // F(t) = ½ + t/(2√(2 + t²)): t_{2, 0.975} solves t/√(2 + t²) = 0.95, t² = 1.805/0.0975
        // (4.3027), and p = 1 − t/√(2 + t²) = 1 − √(6/7).
        let d = Summary::of(&[1.0, 2.0, 3.0]);
        let p = paired(&d, 0.95).unwrap();
        assert_relative_eq!(p.t, 2.0 * 3f64.sqrt(), epsilon = 1e-12);
        assert_eq!(p.df, 2.0);
        let half = (1.805f64 / 0.0975).sqrt() / 3f64.sqrt();
        assert_relative_eq!(p.low, 2.0 - half, epsilon = 1e-8);
        assert_relative_eq!(p.high, 2.0 + half, epsilon = 1e-8);
        assert_relative_eq!(p.p, 1.0 - (6.0f64 / 7.0).sqrt(), epsilon = 1e-12);
        assert_eq!(paired(&Summary::of(&[1.0, 1.0, 1.0]), 0.95), None);
        assert_eq!(paired(&Summary::of(&[1.0]), 0.95), None);
        assert_eq!(
            welch(&Summary::of(&[1.0, 1.0]), &Summary::of(&[2.0, 2.0]), 0.95),
            None
        );
        assert_eq!(
            welch(&Summary::of(&[1.0]), &Summary::of(&[2.0, 3.0]), 0.95),
            None
        );
    }
}
