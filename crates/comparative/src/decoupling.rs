//! Per-species comparison of two quantities (oral against pharyngeal KT): sample summaries,
//! the difference of means with its Welch t test and interval (or a seeded percentile
//! bootstrap interval on request), Hedges' (1981) g, the normal overlapping coefficient
//! (Inman & Bradley 1989) and the probability of superiority (Vargha & Delaney 2000), the
//! paired difference with its paired t test where specimens carry both, and the tests'
//! p values adjusted across species (Holm; Benjamini & Hochberg).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::multiple::{benjamini_hochberg, holm};
use crate::ttest::{self, TTest};
use crate::uncertainty::quantile;
use statrs::distribution::{ContinuousCDF, Normal};
use statrs::function::gamma::ln_gamma;

/// n, mean and sample SD of the finite values of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    /// Mean (`None` when empty).
    pub mean: Option<f64>,
    /// Sample SD, n − 1 in the denominator (`None` below two values).
    pub sd: Option<f64>,
}

impl Summary {
    /// Summarises `values` (all finite: the caller drops others).
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        let mean = (n > 0).then(|| values.iter().sum::<f64>() / n as f64);
        let sd = mean
            .filter(|_| n > 1)
            .map(|m| (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
        Self { n, mean, sd }
    }
}

/// A confidence interval (t or percentile bootstrap, [`IntervalMethod`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

/// How the per-species intervals are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IntervalMethod {
    /// Welch's t interval of the difference and the paired t interval of the paired
    /// difference ([`ttest`]): nominal coverage for normal data at any n.
    #[default]
    T,
    /// Percentile bootstrap intervals ([`Bootstrap`]): they cover too little below about
    /// 20 values a sample (78 % for a nominal 95 % at n = 3), kept for comparison.
    Bootstrap,
}

impl IntervalMethod {
    /// The key of the difference's interval: `welch_t` or `percentile_bootstrap`.
    pub fn difference_key(self) -> &'static str {
        match self {
            Self::T => "welch_t",
            Self::Bootstrap => "percentile_bootstrap",
        }
    }

    /// The key of the paired difference's interval: `paired_t` or `percentile_bootstrap`.
    pub fn paired_key(self) -> &'static str {
        match self {
            Self::T => "paired_t",
            Self::Bootstrap => "percentile_bootstrap",
        }
    }
}

/// A t test of one species' difference, with its p value adjusted across species.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test {
    /// t statistic.
    pub t: f64,
    /// Degrees of freedom (Welch–Satterthwaite's for the unpaired difference).
    pub df: f64,
    /// Two-sided p value of a zero difference.
    pub p: f64,
    /// Holm's adjustment of `p` over the species tested ([`adjust_across_species`]).
    pub p_holm: Option<f64>,
    /// Benjamini–Hochberg's adjustment of `p` over the species tested.
    pub p_bh: Option<f64>,
}

impl From<&TTest> for Test {
    fn from(t: &TTest) -> Self {
        Self {
            t: t.t,
            df: t.df,
            p: t.p,
            p_holm: None,
            p_bh: None,
        }
    }
}

/// Settings of the bootstrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Resamples.
    pub replicates: usize,
    /// Seed; each species' stream is derived from it and the species name, so a species'
    /// interval does not depend on which other species are analysed.
    pub seed: u64,
    /// Coverage of the interval (0.95), for the t intervals as well.
    pub level: f64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Self {
            replicates: 2000,
            seed: 1,
            level: 0.95,
        }
    }
}

impl Bootstrap {
    fn rng(&self, species: &str, stream: u64) -> ChaCha8Rng {
        // FNV-1a of the name: stable across platforms and Rust versions.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in species.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        ChaCha8Rng::seed_from_u64(self.seed ^ h ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15))
    }

    /// The percentile interval of `stat` over resamples drawn by `draw`.
    fn interval(&self, mut draw: impl FnMut() -> f64) -> Option<Interval> {
        if self.replicates < 2 {
            return None;
        }
        let mut stats: Vec<f64> = (0..self.replicates).map(|_| draw()).collect();
        let alpha = (1.0 - self.level) / 2.0;
        Some(Interval {
            low: quantile(&mut stats, alpha.clamp(0.0, 1.0)),
            high: quantile(&mut stats, (1.0 - alpha).clamp(0.0, 1.0)),
        })
    }
}

fn resampled_mean(values: &[f64], rng: &mut ChaCha8Rng) -> f64 {
    let n = values.len();
    (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64
}

/// Hedges' g: J × (mean_a − mean_b) / s_pooled, with s²_pooled = ((n_a − 1)s²_a +
/// (n_b − 1)s²_b) / df, df = n_a + n_b − 2, and the exact small-sample correction
/// J = Γ(df/2) / (√(df/2) Γ((df − 1)/2)) ≈ 1 − 3 / (4 df − 1) (Hedges 1981). `None` when
/// df < 2 (where J is 0) or the pooled SD is zero.
pub fn hedges_g(a: &Summary, b: &Summary) -> Option<f64> {
    let df = (a.n + b.n).checked_sub(2).filter(|&d| d >= 2)? as f64;
    let ss = a.sd.unwrap_or(0.0).powi(2) * (a.n as f64 - 1.0)
        + b.sd.unwrap_or(0.0).powi(2) * (b.n as f64 - 1.0);
    let pooled = (ss / df).sqrt();
    if pooled <= 0.0 || !pooled.is_finite() {
        return None;
    }
    let j = (ln_gamma(df / 2.0) - ln_gamma((df - 1.0) / 2.0)).exp() / (df / 2.0).sqrt();
    let g = (a.mean? - b.mean?) / pooled * j;
    g.is_finite().then_some(g)
}

/// The overlapping coefficient of two normal distributions with a common SD that lie
/// |δ| SDs apart: OVL = 2Φ(−|δ|/2) (Inman & Bradley 1989), 1 for identical distributions,
/// towards 0 for separate ones.
pub fn normal_overlap(delta: f64) -> f64 {
    let phi = Normal::standard();
    2.0 * phi.cdf(-delta.abs() / 2.0)
}

/// The probability of superiority A = P(a > b) + ½P(a = b) over all pairs of one value from
/// each sample (Vargha & Delaney 2000; McGraw & Wong 1992): 0.5 when neither tends to be
/// larger, 0 or 1 when the samples do not overlap at all.
pub fn superiority(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let mut wins = 0.0;
    for x in a {
        for y in b {
            wins += match x.total_cmp(y) {
                std::cmp::Ordering::Greater => 1.0,
                std::cmp::Ordering::Equal => 0.5,
                std::cmp::Ordering::Less => 0.0,
            };
        }
    }
    Some(wins / (a.len() * b.len()) as f64)
}

/// The paired difference a − b over specimens that carry both.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// n, mean and SD of the differences.
    pub summary: Summary,
    /// Interval of the mean difference, from two pairs: paired t, or a bootstrap with the
    /// pairs resampled.
    pub interval: Option<Interval>,
    /// Paired t test (from two pairs whose differences vary).
    pub test: Option<Test>,
}

/// One species' comparison of quantity a against quantity b.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Quantity a.
    pub a: Summary,
    /// Quantity b.
    pub b: Summary,
    /// mean a − mean b.
    pub difference: Option<f64>,
    /// How the intervals were made.
    pub method: IntervalMethod,
    /// Interval of the difference, when both samples have two values or more: Welch's t,
    /// or a bootstrap with each sample resampled on its own.
    pub interval: Option<Interval>,
    /// Welch's t test of the difference.
    pub test: Option<Test>,
    /// Hedges' g ([`hedges_g`]).
    pub hedges_g: Option<f64>,
    /// Overlap of the two distributions: [`normal_overlap`] of Hedges' g.
    pub overlap: Option<f64>,
    /// Probability that a exceeds b ([`superiority`]).
    pub superiority: Option<f64>,
    /// Paired difference, when some specimens carry both quantities.
    pub paired: Option<Paired>,
}

/// Compares samples `a` and `b` of one species; `pairs` are (a, b) of the specimens that
/// carry both. The tests' p values are adjusted later, over all species
/// ([`adjust_across_species`]).
pub fn compare(
    species: &str,
    a: &[f64],
    b: &[f64],
    pairs: &[(f64, f64)],
    method: IntervalMethod,
    boot: &Bootstrap,
) -> Comparison {
    let (sa, sb) = (Summary::of(a), Summary::of(b));
    let difference = sa.mean.zip(sb.mean).map(|(x, y)| x - y);
    let welch = ttest::welch(&sa, &sb, boot.level);
    let interval = match method {
        IntervalMethod::T => welch.map(|t| Interval {
            low: t.low,
            high: t.high,
        }),
        IntervalMethod::Bootstrap => (a.len() >= 2 && b.len() >= 2)
            .then(|| {
                let mut rng = boot.rng(species, 0);
                boot.interval(|| resampled_mean(a, &mut rng) - resampled_mean(b, &mut rng))
            })
            .flatten(),
    };
    let g = hedges_g(&sa, &sb);
    let paired = (!pairs.is_empty()).then(|| {
        let d: Vec<f64> = pairs.iter().map(|(x, y)| x - y).collect();
        let summary = Summary::of(&d);
        let test = ttest::paired(&summary, boot.level);
        let interval = match method {
            IntervalMethod::T => test.map(|t| Interval {
                low: t.low,
                high: t.high,
            }),
            IntervalMethod::Bootstrap => (d.len() >= 2)
                .then(|| {
                    let mut rng = boot.rng(species, 1);
                    boot.interval(|| resampled_mean(&d, &mut rng))
                })
                .flatten(),
        };
        Paired {
            summary,
            interval,
            test: test.as_ref().map(Test::from),
        }
    });
    Comparison {
        a: sa,
        b: sb,
        difference,
        method,
        interval,
        test: welch.as_ref().map(Test::from),
        hedges_g: g,
        overlap: g.map(normal_overlap),
        superiority: superiority(a, b),
        paired,
    }
}

/// Fills the Holm and Benjamini–Hochberg adjustments of every species' tests: the family is
/// the species with a Welch test (for [`Comparison::test`]) and, apart, the species with a
/// paired test (for [`Paired::test`]).
pub fn adjust_across_species(comparisons: &mut [Comparison]) {
    fn adjust(tests: Vec<&mut Test>) {
        let p: Vec<f64> = tests.iter().map(|t| t.p).collect();
        let (h, b) = (holm(&p), benjamini_hochberg(&p));
        for ((t, h), b) in tests.into_iter().zip(h).zip(b) {
            t.p_holm = Some(h);
            t.p_bh = Some(b);
        }
    }
    adjust(
        comparisons
            .iter_mut()
            .filter_map(|c| c.test.as_mut())
            .collect(),
    );
    adjust(
        comparisons
            .iter_mut()
            .filter_map(|c| c.paired.as_mut().and_then(|p| p.test.as_mut()))
            .collect(),
    );
}

/// Each species' squared standard error of its mean, sd²/n, from the species' summaries of
/// one quantity; a species of one specimen takes the pooled within-species variance
/// Σ(nᵢ − 1)sᵢ² / Σ(nᵢ − 1) of the species with two or more (its SE² is that over 1).
/// `None` for a species without values, or when no species has two values.
///
/// ```
/// use comparative::decoupling::{Summary, squared_standard_errors};
/// let s = [Summary::of(&[1.0, 3.0]), Summary::of(&[2.0, 3.0, 4.0]), Summary::of(&[5.0])];
/// // Variances 2 and 1 with 1 and 2 df: pooled (2 + 2) / 3.
/// let se2: Vec<f64> = squared_standard_errors(&s).into_iter().flatten().collect();
/// for (got, want) in se2.iter().zip([1.0, 1.0 / 3.0, 4.0 / 3.0]) {
///     assert!((got - want).abs() < 1e-12);
/// }
/// ```
pub fn squared_standard_errors(summaries: &[Summary]) -> Vec<Option<f64>> {
    let (ss, df) = summaries
        .iter()
        .filter_map(|s| Some((s.sd?.powi(2) * (s.n - 1) as f64, (s.n - 1) as f64)))
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let pooled = (df > 0.0).then(|| ss / df);
    summaries
        .iter()
        .map(|s| match (s.n, s.sd) {
            (0, _) => None,
            (n, Some(sd)) if n >= 2 => Some(sd * sd / n as f64),
            _ => pooled,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn hedges_g_by_hand() {
        // a: mean 2, SD 1 (n 3); b: mean 1, SD 1 (n 3); pooled SD 1, d = 1, df 4,
        // J = Γ(2) / (√2 Γ(1.5)) = 2 / (√2 √π) = 0.7978846 (the approximation
        // 1 − 3/15 gives 0.8).
        let a = Summary::of(&[1.0, 2.0, 3.0]);
        let b = Summary::of(&[0.0, 1.0, 2.0]);
        let j = 2.0 / (2f64.sqrt() * std::f64::consts::PI.sqrt());
        assert_relative_eq!(hedges_g(&a, &b).unwrap(), j, epsilon = 1e-12);
        assert_relative_eq!(j, 0.797_884_6, epsilon = 1e-7);
        // Large samples: J tends to 1 − 3/(4 df − 1).
        let big = |mean| Summary {
            n: 200,
            mean: Some(mean),
            sd: Some(1.0),
        };
        let g = hedges_g(&big(1.0), &big(0.0)).unwrap();
        assert_relative_eq!(g, 1.0 - 3.0 / (4.0 * 398.0 - 1.0), epsilon = 1e-6);
        assert_eq!(hedges_g(&Summary::of(&[1.0]), &Summary::of(&[2.0])), None);
        // df 1: J is 0, g undefined.
        assert_eq!(
            hedges_g(&Summary::of(&[1.0, 1.5]), &Summary::of(&[2.0])),
            None
        );
        assert_eq!(
            hedges_g(&Summary::of(&[1.0, 1.0]), &Summary::of(&[2.0, 2.0])),
            None
        );
    }

    #[test]
    fn overlap_and_superiority() {
        assert_relative_eq!(normal_overlap(0.0), 1.0, epsilon = 1e-12);
        // 2Φ(−1) = 0.3173105…
        assert_relative_eq!(normal_overlap(2.0), 0.317_310_507_862_914, epsilon = 1e-9);
        assert_eq!(superiority(&[3.0, 4.0], &[1.0, 2.0]), Some(1.0));
        assert_eq!(superiority(&[1.0, 2.0], &[2.0, 3.0]), Some(0.125));
    }

    #[test]
    fn bootstrap_is_seeded_and_brackets_the_difference() {
        let a = [0.9, 1.0, 1.1, 1.2, 0.95];
        let b = [0.5, 0.55, 0.45, 0.6];
        let boot = Bootstrap::default();
        let pairs = [(0.9, 0.5), (1.0, 0.55)];
        let by = IntervalMethod::Bootstrap;
        let c = compare("Aus bus", &a, &b, &pairs, by, &boot);
        let again = compare("Aus bus", &a, &b, &pairs, by, &boot);
        assert_eq!(c, again);
        let i = c.interval.unwrap();
        let d = c.difference.unwrap();
        assert!(i.low < d && d < i.high, "{i:?} {d}");
        let other = compare("Aus bus", &a, &b, &[], by, &Bootstrap { seed: 2, ..boot });
        assert_ne!(other.interval, c.interval);
        let p = c.paired.unwrap();
        assert_eq!(p.summary.n, 2);
        assert_relative_eq!(p.summary.mean.unwrap(), 0.425, epsilon = 1e-12);
        assert!(
            compare("x", &[1.0], &[2.0, 3.0], &[], by, &boot)
                .interval
                .is_none()
        );
        // The test is Welch's whichever interval is asked for.
        let t = compare("Aus bus", &a, &b, &pairs, IntervalMethod::T, &boot);
        assert_eq!(t.test, c.test);
        assert_ne!(t.interval, c.interval);
    }

    #[test]
    fn t_intervals_are_the_t_tests() {
        let a = [0.9, 1.0, 1.1, 1.2, 0.95];
        let b = [0.5, 0.55, 0.45, 0.6];
        let pairs = [(0.9, 0.5), (1.0, 0.55), (1.1, 0.45)];
        let c = compare(
            "Aus bus",
            &a,
            &b,
            &pairs,
            IntervalMethod::T,
            &Bootstrap::default(),
        );
        let w = ttest::welch(&Summary::of(&a), &Summary::of(&b), 0.95).unwrap();
        assert_eq!(
            c.interval,
            Some(Interval {
                low: w.low,
                high: w.high
            })
        );
        assert_eq!((c.test.unwrap().t, c.test.unwrap().p), (w.t, w.p));
        let p = c.paired.as_ref().unwrap();
        let diffs: Vec<f64> = pairs.iter().map(|(x, y)| x - y).collect();
        let d = ttest::paired(&Summary::of(&diffs), 0.95).unwrap();
        assert_eq!(
            p.interval,
            Some(Interval {
                low: d.low,
                high: d.high
            })
        );
        assert_eq!(p.test.unwrap().df, 2.0);
        // A bootstrap level changes the t interval too.
        let wide = compare(
            "Aus bus",
            &a,
            &b,
            &pairs,
            IntervalMethod::T,
            &Bootstrap {
                level: 0.99,
                ..Bootstrap::default()
            },
        );
        assert!(wide.interval.unwrap().low < w.low);
        // Adjustment fills Holm and BH per family (two species: Holm doubles the smaller p).
        let other = compare(
            "Cus dus",
            &b,
            &a,
            &[],
            IntervalMethod::T,
            &Bootstrap::default(),
        );
        let mut all = vec![c, other];
        adjust_across_species(&mut all);
        let (p0, p1) = (all[0].test.unwrap().p, all[1].test.unwrap().p);
        assert_relative_eq!(
            all[0].test.unwrap().p_holm.unwrap(),
            (2.0 * p0.min(p1)).min(1.0)
        );
        assert_eq!(all[1].test.unwrap().p_holm, all[0].test.unwrap().p_holm);
        // One species has pairs: its paired test is a family of one, unadjusted.
        let pt = all[0].paired.as_ref().unwrap().test.unwrap();
        assert_eq!((pt.p_holm, pt.p_bh), (Some(pt.p), Some(pt.p)));
        assert!(all[1].paired.is_none());
    }
}
