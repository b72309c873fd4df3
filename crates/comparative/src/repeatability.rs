//! Repeatability of measurements from repeated digitizations of the same specimens.
//!
//! One-way ANOVA with specimens as groups (Lessells & Boag 1987, Auk 104:116): the
//! among-specimen variance component s²_A = (MS_A − MS_W)/n₀ (negative when the
//! specimens differ less than their digitizations: reported as it is, not set to 0), the
//! within-specimen (measurement) component s²_W = MS_W, repeatability R = s²_A/(s²_A + s²_W)
//! with Smith's (1956) standard error as in ICCest (Wolak et al. 2012), and the
//! percentage measurement error ME % = 100·s²_W/(s²_A + s²_W) = 100·(1 − R) (Yezerinac et al.
//! 1992, Syst. Biol. 41:471; Arnqvist & Mårtensson 1998, Acta Zool. Acad. Sci. Hung.
//! 44:73). Per landmark, the pooled within-specimen SD of the raw coordinates estimates the
//! digitization SD. Formulas: `docs/uncertainty.md`.

use std::collections::BTreeMap;

use linkage_core::geometry::Point;
use linkage_core::mechanism::Key;
use linkage_core::report::Report;

/// Why a repeatability cannot be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RepeatabilityError {
    /// Fewer than two specimens have a value. Digitize more specimens.
    #[error("needs at least two specimens, found {groups}")]
    TooFewSpecimens {
        /// Specimens with at least one value.
        groups: usize,
    },
    /// No specimen has two or more replicates, so the within-specimen variance is unknown.
    /// Digitize some specimens at least twice.
    #[error("no specimen has two or more replicates")]
    NoReplicates,
    /// Every value is the same (to 10 significant digits): R is undefined (0/0).
    #[error("every value is the same: repeatability is undefined")]
    NoVariation,
}

/// A one-way ANOVA of replicate measurements grouped by specimen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anova {
    /// Specimens (groups) with at least one value, a.
    pub specimens: usize,
    /// Values in all, N.
    pub values: usize,
    /// Replicates per specimen, n₀ = (N − Σnᵢ²/N)/(a − 1) (equal to k when balanced).
    pub n0: f64,
    /// Mean square among specimens, df a − 1.
    pub ms_among: f64,
    /// Mean square within specimens, df N − a.
    pub ms_within: f64,
    /// Among-specimen variance component s²_A = (MS_A − MS_W)/n₀; negative when MS_A < MS_W
    /// (reported, not clamped: R is then negative, ME % above 100).
    pub var_among: f64,
    /// Within-specimen (measurement) variance s²_W = MS_W.
    pub var_within: f64,
    /// Repeatability R = s²_A/(s²_A + s²_W).
    pub r: f64,
    /// Standard error of R for unbalanced data (Smith 1956, Ann. Hum. Genet. 21:363), as
    /// `ICC::ICCest(CI.type = "Smith")` computes it (Wolak, Fairbairn & Paulsen 2012, Methods
    /// Ecol. Evol. 3:129); see [`smith_se`].
    pub r_se: f64,
}

impl Anova {
    /// Percentage measurement error, 100·(1 − R).
    pub fn me_percent(&self) -> f64 {
        100.0 * (1.0 - self.r)
    }

    /// Within-specimen SD, √MS_W (the measurement SD in the value's unit).
    pub fn within_sd(&self) -> f64 {
        self.var_within.sqrt()
    }

    /// Among-specimen SD, √s²_A; absent when s²_A is negative.
    pub fn among_sd(&self) -> Option<f64> {
        (self.var_among >= 0.0).then(|| self.var_among.sqrt())
    }
}

/// The one-way ANOVA of `groups` (one slice of replicate values per specimen; empty slices
/// are skipped).
///
/// ```
/// use comparative::repeatability::one_way;
/// let a = one_way(&[&[1.0, 1.0], &[2.0, 2.0], &[4.0, 4.0]]).unwrap();
/// assert_eq!(a.r, 1.0);
/// assert_eq!(a.me_percent(), 0.0);
/// ```
pub fn one_way(groups: &[&[f64]]) -> Result<Anova, RepeatabilityError> {
    let groups: Vec<&[f64]> = groups.iter().copied().filter(|g| !g.is_empty()).collect();
    let a = groups.len();
    if a < 2 {
        return Err(RepeatabilityError::TooFewSpecimens { groups: a });
    }
    let n: usize = groups.iter().map(|g| g.len()).sum();
    if n == a {
        return Err(RepeatabilityError::NoReplicates);
    }
    let nf = n as f64;
    let grand = groups.iter().flat_map(|g| g.iter()).sum::<f64>() / nf;
    let (mut ss_among, mut ss_within) = (0.0, 0.0);
    for g in &groups {
        let m = g.iter().sum::<f64>() / g.len() as f64;
        ss_among += g.len() as f64 * (m - grand).powi(2);
        ss_within += g.iter().map(|v| (v - m).powi(2)).sum::<f64>();
    }
    let af = a as f64;
    let ms_among = ss_among / (af - 1.0);
    let ms_within = ss_within / (nf - af);
    let n0 = (nf - groups.iter().map(|g| (g.len() as f64).powi(2)).sum::<f64>() / nf) / (af - 1.0);
    let var_among = (ms_among - ms_within) / n0;
    let total = var_among + ms_within;
    // A spread at the rounding level of the values (a constant computed along different
    // paths) is no variation either.
    let rounding = 1e-10 * grand.abs();
    if total <= rounding * rounding || !total.is_finite() {
        return Err(RepeatabilityError::NoVariation);
    }
    let r = var_among / total;
    let sizes: Vec<usize> = groups.iter().map(|g| g.len()).collect();
    let r_se = smith_se(r, &sizes);
    Ok(Anova {
        specimens: a,
        values: n,
        n0,
        ms_among,
        ms_within,
        var_among,
        var_within: ms_within,
        r,
        r_se,
    })
}

/// Smith's (1956) large-sample standard error of an intraclass correlation `r` from groups
/// of sizes `n` (a groups, N values, n₀ = (N − Σnᵢ²/N)/(a − 1)), in the form of
/// `ICC::ICCest` (Wolak et al. 2012):
///
/// SE² = 2(1 − r)²/n₀² · [ (1 + r(n₀ − 1))²/(N − a)
///        + ((a − 1)(1 − r)(1 + r(2n₀ − 1)) + r²(Σnᵢ² − 2Σnᵢ³/N + (Σnᵢ²)²/N²)) / (a − 1)² ].
///
/// Balanced (every nᵢ = k) it is 2(1 − r)²(1 + (k − 1)r)²/k² · (1/(a(k − 1)) + 1/(a − 1)).
///
/// ```
/// use comparative::repeatability::smith_se;
/// // r = 10/13 from groups of 2 and 3: SE² = 6075/57122 (worked in the tests).
/// assert!((smith_se(10.0 / 13.0, &[2, 3]).powi(2) - 6075.0 / 57122.0).abs() < 1e-15);
/// ```
pub fn smith_se(r: f64, n: &[usize]) -> f64 {
    let a = n.len() as f64;
    let big_n: f64 = n.iter().map(|&k| k as f64).sum();
    let s2: f64 = n.iter().map(|&k| (k as f64).powi(2)).sum();
    let s3: f64 = n.iter().map(|&k| (k as f64).powi(3)).sum();
    let k = (big_n - s2 / big_n) / (a - 1.0);
    let within = (1.0 + r * (k - 1.0)).powi(2) / (big_n - a);
    let among = ((a - 1.0) * (1.0 - r) * (1.0 + r * (2.0 * k - 1.0))
        + r * r * (s2 - 2.0 * s3 / big_n + s2 * s2 / (big_n * big_n)))
        / (a - 1.0).powi(2);
    (2.0 * (1.0 - r).powi(2) / (k * k) * (within + among))
        .max(0.0)
        .sqrt()
}

/// The repeatability of one summary key.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyRepeatability {
    /// Summary key.
    pub key: Key,
    /// The ANOVA, or why there is none.
    pub anova: Result<Anova, RepeatabilityError>,
}

/// The repeatability of every summary key, from the reports of each specimen's replicates
/// (`specimens[i]` holds the reports of specimen `i`). Keys in the order first met.
pub fn by_key(specimens: &[Vec<&Report>]) -> Vec<KeyRepeatability> {
    let mut keys: Vec<Key> = Vec::new();
    for reports in specimens {
        for r in reports {
            for (k, _) in &r.summary {
                if !keys.contains(k) {
                    keys.push(k.clone());
                }
            }
        }
    }
    keys.into_iter()
        .map(|key| {
            let groups: Vec<Vec<f64>> = specimens
                .iter()
                .map(|reports| {
                    reports
                        .iter()
                        .filter_map(|r| r.summary_value(&key))
                        .collect()
                })
                .collect();
            let slices: Vec<&[f64]> = groups.iter().map(Vec::as_slice).collect();
            KeyRepeatability {
                anova: one_way(&slices),
                key,
            }
        })
        .collect()
}

/// The digitization SD of one landmark from repeated digitizations.
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkSd {
    /// Canonical landmark name.
    pub landmark: String,
    /// Pooled within-specimen SD of x.
    pub sd_x: f64,
    /// Pooled within-specimen SD of y.
    pub sd_y: f64,
    /// Isotropic SD per coordinate, √((SS_x + SS_y)/(2·df)): what `--digitization-error`
    /// takes.
    pub sd: f64,
    /// Specimens digitized at least twice with this landmark.
    pub specimens: usize,
    /// Degrees of freedom per coordinate, Σ(kᵢ − 1).
    pub df: usize,
}

/// The pooled within-specimen SD of each landmark's raw coordinates: `specimens[i]` holds
/// the landmarks of each replicate of specimen `i`. Only meaningful when the images were
/// not moved or rescaled between digitizations (the coordinates share one frame).
/// Landmarks without two replicates of any specimen are left out.
///
/// ```
/// use comparative::repeatability::landmark_sd;
/// use linkage_core::geometry::Point;
/// let rep = |x: f64| [("a".to_owned(), Point::new(x, 0.0))].into_iter().collect();
/// let sds = landmark_sd(&[vec![rep(0.0), rep(2.0)], vec![rep(5.0), rep(5.0)]]);
/// // SS_x = 2 over 2 specimens with 1 df each.
/// assert_eq!(sds[0].sd_x, 1.0);
/// assert_eq!(sds[0].sd_y, 0.0);
/// ```
pub fn landmark_sd(specimens: &[Vec<BTreeMap<String, Point>>]) -> Vec<LandmarkSd> {
    // landmark -> (SS_x, SS_y, df, specimens)
    let mut acc: BTreeMap<&str, (f64, f64, usize, usize)> = BTreeMap::new();
    for replicates in specimens {
        let mut names: Vec<&str> = replicates
            .iter()
            .flat_map(|r| r.keys().map(String::as_str))
            .collect();
        names.sort_unstable();
        names.dedup();
        for name in names {
            let pts: Vec<Point> = replicates
                .iter()
                .filter_map(|r| r.get(name))
                .copied()
                .collect();
            if pts.len() < 2 {
                continue;
            }
            let k = pts.len() as f64;
            let (mx, my) = (
                pts.iter().map(|p| p.x).sum::<f64>() / k,
                pts.iter().map(|p| p.y).sum::<f64>() / k,
            );
            let e = acc.entry(name).or_default();
            e.0 += pts.iter().map(|p| (p.x - mx).powi(2)).sum::<f64>();
            e.1 += pts.iter().map(|p| (p.y - my).powi(2)).sum::<f64>();
            e.2 += pts.len() - 1;
            e.3 += 1;
        }
    }
    acc.into_iter()
        .map(|(name, (ssx, ssy, df, n))| {
            let d = df as f64;
            LandmarkSd {
                landmark: name.to_owned(),
                sd_x: (ssx / d).sqrt(),
                sd_y: (ssy / d).sqrt(),
                sd: ((ssx + ssy) / (2.0 * d)).sqrt(),
                specimens: n,
                df,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uncertainty::{ErrorModel, MonteCarlo, propagate};
    use linkage_core::mechanism::{Mechanism, Specimen};
    use pharyngeal::PharyngealJaw;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal, StandardNormal};

    #[test]
    fn two_identical_replicates_give_r_one() {
        let a = one_way(&[&[0.5, 0.5], &[0.7, 0.7], &[0.4, 0.4]]).unwrap();
        assert_eq!(a.r, 1.0);
        assert_eq!(a.within_sd(), 0.0);
        assert_eq!(a.r_se, 0.0);
        assert_eq!(
            one_way(&[&[1.0, 1.0], &[1.0, 1.0]]),
            Err(RepeatabilityError::NoVariation)
        );
        assert_eq!(
            one_way(&[&[1.0], &[2.0]]),
            Err(RepeatabilityError::NoReplicates)
        );
        assert!(one_way(&[&[1.0, 2.0]]).is_err());
        let rounding = [0.1, 0.1 + 1e-15, 0.1 - 2e-15];
        assert_eq!(
            one_way(&[&rounding, &rounding[..2]]),
            Err(RepeatabilityError::NoVariation)
        );
    }

    #[test]
    fn matches_a_hand_computed_anova() {
        // Groups {1,3}, {5,7,9}: grand mean 5, SS_A = 2·9 + 3·4 = 30 (df 1),
        // SS_W = 2 + 8 = 10 (df 3), n₀ = (5 − 13/5)/1 = 2.4.
        let a = one_way(&[&[1.0, 3.0], &[5.0, 7.0, 9.0]]).unwrap();
        assert!((a.ms_among - 30.0).abs() < 1e-12);
        assert!((a.ms_within - 10.0 / 3.0).abs() < 1e-12);
        assert!((a.n0 - 2.4).abs() < 1e-12);
        let s2a = (30.0 - 10.0 / 3.0) / 2.4;
        assert!((a.r - s2a / (s2a + 10.0 / 3.0)).abs() < 1e-12);
        assert!((a.me_percent() - 100.0 * (1.0 - a.r)).abs() < 1e-12);
    }

    /// Issue 22: Smith's SE by hand. Groups {1, 3}, {5, 7, 9}: a = 2, N = 5, n₀ = 12/5,
    /// MS_A = 30, MS_W = 10/3, s²_A = 100/9, R = 10/13. Then 2(1 − R)²/n₀² = 25/1352; the
    /// within term (1 + R(n₀ − 1))²/(N − a) = (27/13)²/3 = 243/169; the among term
    /// (1 − R)(1 + R(2n₀ − 1)) + R²(Σn² − 2Σn³/N + (Σn²)²/N²) = 153/169 + (100/169)·5.76
    /// = 729/169; SE² = 25/1352 · 972/169 = 6075/57122. ICCest's code:
    ///
    /// ```r
    /// st.error <- sqrt((2*(1-r)^2/k^2) * ((1+r*(k-1))^2/(N-a) + ((a-1)*(1-r)*(1+r*(2*k-1)) +
    ///   r^2*(sum(tmp.outj^2)-2*(1/N)*sum(tmp.outj^3)+(1/N^2)*sum(tmp.outj^2)^2))/(a-1)^2))
    /// ```
    #[test]
    fn smith_standard_error_by_hand() {
        let a = one_way(&[&[1.0, 3.0], &[5.0, 7.0, 9.0]]).unwrap();
        assert!((a.r - 10.0 / 13.0).abs() < 1e-15);
        assert!(
            (a.r_se.powi(2) - 6075.0 / 57122.0).abs() < 1e-14,
            "{}",
            a.r_se
        );
        // Balanced, the closed form: k = 2, a = 3, R = 29/33 (groups {1,2}, {3,4}, {6,8}:
        // MS_A = 31/2, MS_W = 1).
        let b = one_way(&[&[1.0, 2.0], &[3.0, 4.0], &[6.0, 8.0]]).unwrap();
        let r = 29.0 / 33.0;
        assert!((b.r - r).abs() < 1e-14);
        let closed: f64 =
            2.0 * (1.0f64 - r).powi(2) * (1.0 + r).powi(2) / 4.0 * (1.0 / 3.0 + 1.0 / 2.0);
        assert!((b.r_se.powi(2) - closed).abs() < 1e-15);
        assert!((b.r_se.powi(2) - 76880.0 / 3557763.0).abs() < 1e-15);
    }

    /// Issue 22: specimens that differ less than their digitizations give a negative
    /// among-specimen component, reported as it is. Groups {1, 3}, {2, 3}, {2.5, 1.5}:
    /// means 2, 2.5, 2; MS_A = 1/6, MS_W = 1, n₀ = 2, s²_A = (1/6 − 1)/2 = −5/12,
    /// R = (−5/12)/(7/12) = −5/7, ME % = 1200/7, SE² = 2(12/7)²(2/7)²/4 · (1/3 + 1/2) =
    /// 240/2401.
    #[test]
    fn a_negative_variance_component_is_reported_not_clamped() {
        let a = one_way(&[&[1.0, 3.0], &[2.0, 3.0], &[2.5, 1.5]]).unwrap();
        assert!((a.ms_among - 1.0 / 6.0).abs() < 1e-15);
        assert!((a.var_among + 5.0 / 12.0).abs() < 1e-15);
        assert!((a.r + 5.0 / 7.0).abs() < 1e-15);
        assert!((a.me_percent() - 1200.0 / 7.0).abs() < 1e-12);
        assert_eq!(a.among_sd(), None);
        assert!((a.r_se.powi(2) - 240.0 / 2401.0).abs() < 1e-15);
    }

    #[test]
    fn recovers_r_of_a_simulated_random_effects_model() {
        // 200 specimens × 3 replicates, σ_A = 2, σ_W = 1: R = 4/5.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let among = Normal::new(10.0, 2.0).unwrap();
        let groups: Vec<Vec<f64>> = (0..200)
            .map(|_| {
                let m: f64 = among.sample(&mut rng);
                (0..3)
                    .map(|_| {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        m + z
                    })
                    .collect()
            })
            .collect();
        let slices: Vec<&[f64]> = groups.iter().map(Vec::as_slice).collect();
        let a = one_way(&slices).unwrap();
        assert!((a.r - 0.8).abs() < 3.0 * a.r_se, "R {} ± {}", a.r, a.r_se);
        assert!((a.within_sd() - 1.0).abs() < 0.1);
        assert_eq!(a.n0, 3.0);
    }

    fn fish(n: usize) -> Specimen {
        let f = jawlink_fixtures::pharyngeal::table3()[n];
        let mut s = Specimen::new(format!("fish-{}", f.fish));
        for (def, &(x, y)) in PharyngealJaw.landmarks().iter().zip(f.landmarks.iter()) {
            s.landmarks.insert(def.name.to_string(), Point::new(x, y));
        }
        s
    }

    /// Replicate digitizations of the six Table 3 fish with a known digitization SD: R of
    /// KT agrees with the R implied by the fish's spread and the propagated measurement
    /// variance, and the per-landmark SD recovers the SD put in.
    #[test]
    fn recovers_known_r_from_replicate_digitizations_of_table_3() {
        let sigma = 0.02;
        let k = 8;
        let model = ErrorModel::isotropic(sigma).unwrap();
        let fishes: Vec<Specimen> = (0..6).map(fish).collect();
        let estimates: Vec<Report> = fishes
            .iter()
            .map(|s| PharyngealJaw.simulate(s).unwrap())
            .collect();
        // The truth: spread of the fish's KT (a − 1 divisor) and the mean measurement
        // variance of KT from a long Monte Carlo run.
        let kts: Vec<f64> = estimates
            .iter()
            .map(|r| r.summary_value("kt").unwrap())
            .collect();
        let mean_kt = kts.iter().sum::<f64>() / 6.0;
        let s2a = kts.iter().map(|v| (v - mean_kt).powi(2)).sum::<f64>() / 5.0;
        let mc = MonteCarlo {
            replicates: 500,
            seed: 3,
        };
        let s2w = fishes
            .iter()
            .zip(&estimates)
            .map(|(s, e)| {
                propagate(&PharyngealJaw, s, e, &model, mc)
                    .unwrap()
                    .key("kt")
                    .unwrap()
                    .sd
                    .unwrap()
                    .powi(2)
            })
            .sum::<f64>()
            / 6.0;
        let r_true = s2a / (s2a + s2w);
        assert!((0.2..0.98).contains(&r_true), "informative R: {r_true}");
        // k independent digitizations of each fish (another seed).
        let mut rng = ChaCha8Rng::seed_from_u64(2026);
        let mut reports: Vec<Vec<Report>> = Vec::new();
        let mut coordinates: Vec<Vec<BTreeMap<String, Point>>> = Vec::new();
        for s in &fishes {
            let (mut reps, mut coords) = (Vec::new(), Vec::new());
            for _ in 0..k {
                let mut d = s.clone();
                for p in d.landmarks.values_mut() {
                    let dx: f64 = StandardNormal.sample(&mut rng);
                    let dy: f64 = StandardNormal.sample(&mut rng);
                    *p = Point::new(p.x + sigma * dx, p.y + sigma * dy);
                }
                reps.push(PharyngealJaw.simulate(&d).unwrap());
                coords.push(d.landmarks);
            }
            reports.push(reps);
            coordinates.push(coords);
        }
        let refs: Vec<Vec<&Report>> = reports.iter().map(|r| r.iter().collect()).collect();
        let kt = by_key(&refs).into_iter().find(|k| k.key == "kt").unwrap();
        let a = kt.anova.unwrap();
        assert_eq!((a.specimens, a.values), (6, 6 * k));
        assert!(
            (a.r - r_true).abs() < 3.0 * a.r_se,
            "R {} ± {}, truth {r_true}",
            a.r,
            a.r_se
        );
        // Within-specimen SD against the propagated one (df 6(k − 1) = 42: ~11 % SE).
        assert!((a.within_sd() / s2w.sqrt() - 1.0).abs() < 0.35);
        // Per landmark: 42 df per coordinate, pooled over x and y 84: SE ≈ 8 %.
        let sds = landmark_sd(&coordinates);
        assert_eq!(sds.len(), 12);
        for l in &sds {
            assert_eq!((l.specimens, l.df), (6, 6 * (k - 1)));
            assert!((l.sd / sigma - 1.0).abs() < 0.3, "{}: {}", l.landmark, l.sd);
        }
        let pooled = (sds.iter().map(|l| l.sd * l.sd).sum::<f64>() / 12.0).sqrt();
        assert!((pooled / sigma - 1.0).abs() < 0.08, "pooled {pooled}");
    }
}
