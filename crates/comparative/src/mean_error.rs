//! The measurement error of a mean. A specimen digitized k times and averaged carries the
//! errors e₁…e_k of its digitizations, each propagated through the model with SD σᵢ. They are
//! independent (each digitization places the landmarks anew), so
//! Var((e₁ + … + e_k)/k) = (σ₁² + … + σ_k²)/k² and the SD of the mean is √(Σσᵢ²)/k, σ/√k when
//! the σᵢ are equal: a mean of k digitizations is measured √k times more precisely than one.
//! The same holds for the mean of a group of specimens (docs/uncertainty.md).

use crate::uncertainty::{FailureCount, KeyUncertainty, SpecimenUncertainty};

/// √(Σσᵢ²)/k: the SD of the mean of k independent errors with SDs `sds`; `None` when empty.
///
/// ```
/// use comparative::mean_error::sd_of_mean;
/// assert_eq!(sd_of_mean(&[0.3, 0.4]), Some(0.25));
/// assert_eq!(sd_of_mean(&[]), None);
/// ```
pub fn sd_of_mean(sds: &[f64]) -> Option<f64> {
    let k = sds.len();
    (k > 0).then(|| sds.iter().map(|s| s * s).sum::<f64>().sqrt() / k as f64)
}

/// The measurement SD of the mean of a group of `n` specimens whose measurement variances
/// average `mean_variance` (m², the square of a group's typical one-specimen SD):
/// √(Σσᵢ²)/n = √(n·m²)/n = m/√n. Specimens without a propagated SD count with the mean
/// variance of the others. `None` for an empty group.
///
/// ```
/// use comparative::mean_error::sd_of_group_mean;
/// assert_eq!(sd_of_group_mean(0.04, 4), Some(0.1));
/// ```
pub fn sd_of_group_mean(mean_variance: f64, n: usize) -> Option<f64> {
    (n > 0).then(|| (mean_variance / n as f64).sqrt())
}

/// The propagated error of the mean of several digitizations of one specimen, key by key
/// (keys in first-met order), from each digitization's own propagation: `estimate` and
/// `mean` the means of theirs; `sd` = [`sd_of_mean`] of their SDs (absent when one of the
/// digitizations that gave the key has none); no quantiles (those of a mean do not follow
/// from the digitizations' quantiles); replicates, `n_ok`, `n_failed` and failure counts
/// summed; seed and stream the first's. `None` when `parts` is empty.
pub fn of_mean(parts: &[&SpecimenUncertainty]) -> Option<SpecimenUncertainty> {
    let first = parts.first()?;
    let mut keys: Vec<KeyUncertainty> = Vec::new();
    for p in parts {
        for k in &p.keys {
            if keys.iter().any(|m| m.key == k.key) {
                continue;
            }
            let of: Vec<&KeyUncertainty> = parts.iter().filter_map(|p| p.key(&k.key)).collect();
            let n = of.len() as f64;
            let sds: Option<Vec<f64>> = of.iter().map(|k| k.sd).collect();
            let means: Option<Vec<f64>> = of.iter().map(|k| k.mean).collect();
            keys.push(KeyUncertainty {
                key: k.key.clone(),
                estimate: of.iter().map(|k| k.estimate).sum::<f64>() / n,
                mean: means.map(|m| m.iter().sum::<f64>() / n),
                sd: sds.and_then(|s| sd_of_mean(&s)),
                q025: None,
                q975: None,
                n_ok: of.iter().map(|k| k.n_ok).sum(),
                n_failed: of.iter().map(|k| k.n_failed).sum(),
            });
        }
    }
    let mut failures: Vec<FailureCount> = Vec::new();
    for f in parts.iter().flat_map(|p| &p.failures) {
        match failures.iter_mut().find(|g| g.reason == f.reason) {
            Some(g) => g.count += f.count,
            None => failures.push(f.clone()),
        }
    }
    Some(SpecimenUncertainty {
        replicates: parts.iter().map(|p| p.replicates).sum(),
        seed: first.seed,
        stream: first.stream,
        keys,
        failures,
        n_failed: parts.iter().map(|p| p.n_failed).sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(kt_sd: Option<f64>, ma: Option<f64>) -> SpecimenUncertainty {
        let key = |key: &str, estimate, sd| KeyUncertainty {
            key: key.to_owned().into(),
            estimate,
            mean: Some(estimate),
            sd,
            q025: Some(estimate - 0.1),
            q975: Some(estimate + 0.1),
            n_ok: 100,
            n_failed: 0,
        };
        let mut keys = vec![key("kt", 1.0, kt_sd)];
        if let Some(sd) = ma {
            keys.push(key("ma", 2.0, Some(sd)));
        }
        SpecimenUncertainty {
            replicates: 100,
            seed: 1,
            stream: 9,
            keys,
            failures: Vec::new(),
            n_failed: 0,
        }
    }

    #[test]
    fn the_mean_of_k_digitizations_has_the_sd_of_a_mean() {
        // Three equal σ = 0.3: σ/√3. Unequal 0.3 and 0.4: √(0.09 + 0.16)/2 = 0.25.
        let (a, b, c) = (
            part(Some(0.3), Some(0.4)),
            part(Some(0.3), None),
            part(Some(0.3), None),
        );
        let m = of_mean(&[&a, &b, &c]).unwrap();
        let kt = m.key("kt").unwrap();
        assert!((kt.sd.unwrap() - 0.3 / 3f64.sqrt()).abs() < 1e-15);
        assert_eq!((kt.q025, kt.q975, kt.n_ok), (None, None, 300));
        // `ma` came from one digitization only: its own SD.
        assert_eq!(m.key("ma").unwrap().sd, Some(0.4));
        assert_eq!((m.replicates, m.stream), (300, 9));
        let two = of_mean(&[&part(Some(0.3), None), &part(Some(0.4), None)]).unwrap();
        assert!((two.key("kt").unwrap().sd.unwrap() - 0.25).abs() < 1e-15);
        // A digitization without an SD leaves the mean's SD unknown, not the others'.
        let gap = of_mean(&[&part(Some(0.3), None), &part(None, None)]).unwrap();
        assert_eq!(gap.key("kt").unwrap().sd, None);
        assert!(of_mean(&[]).is_none());
    }
}
