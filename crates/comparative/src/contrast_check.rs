//! The diagnostic of Garland, Harvey & Ives (1992, Syst. Biol. 41:18–32) for independent
//! contrasts: standardized contrasts are independent of their standard deviations when the
//! branch lengths fit the trait's evolution (Brownian motion). A correlation between the
//! absolute standardized contrasts |cᵢ| and their SDs √(v₁ + v₂) says they do not: transform
//! the branch lengths (or the trait) before trusting the contrasts. Formulas:
//! `docs/decoupling.md`.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// |standardized contrast| against its SD for one trait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContrastCheck {
    /// Contrasts used, m.
    pub n: usize,
    /// Pearson's correlation of |cᵢ| with √vᵢ.
    pub r: f64,
    /// OLS slope of |cᵢ| on √vᵢ (with an intercept).
    pub slope: f64,
    /// Two-sided p of r against 0: t = r√(m − 2)/√(1 − r²) on m − 2 df (as R's `cor.test`).
    pub p: f64,
}

/// The check of the standardized contrasts `contrasts` whose variances are `variance`
/// ([`crate::regression::Contrasts`]' `x` or `y` with `variance`); absent below three
/// contrasts or when either side does not vary.
///
/// ```
/// use comparative::contrast_check::check;
/// // |c| = 1, 2, 3 against SD 1, 2, 3: r = 1, slope 1, p = 0.
/// let c = check(&[-1.0, 2.0, -3.0], &[1.0, 4.0, 9.0]).unwrap();
/// assert!((c.r - 1.0).abs() < 1e-12 && (c.slope - 1.0).abs() < 1e-12);
/// assert_eq!(c.p, 0.0);
/// ```
pub fn check(contrasts: &[f64], variance: &[f64]) -> Option<ContrastCheck> {
    let m = contrasts.len();
    if m < 3 || variance.len() != m {
        return None;
    }
    let a: Vec<f64> = contrasts.iter().map(|c| c.abs()).collect();
    let s: Vec<f64> = variance.iter().map(|v| v.sqrt()).collect();
    let mf = m as f64;
    let (ma, ms) = (a.iter().sum::<f64>() / mf, s.iter().sum::<f64>() / mf);
    let saa: f64 = a.iter().map(|v| (v - ma).powi(2)).sum();
    let sss: f64 = s.iter().map(|v| (v - ms).powi(2)).sum();
    let sas: f64 = a.iter().zip(&s).map(|(x, y)| (x - ma) * (y - ms)).sum();
    if saa <= 0.0 || sss <= 0.0 || !(saa * sss).is_finite() {
        return None;
    }
    let r = (sas / (saa * sss).sqrt()).clamp(-1.0, 1.0);
    let df = mf - 2.0;
    let p = if r.abs() >= 1.0 {
        0.0
    } else {
        let t = r * df.sqrt() / (1.0 - r * r).sqrt();
        let dist = StudentsT::new(0.0, 1.0, df).ok()?;
        (2.0 * dist.cdf(-t.abs())).clamp(0.0, 1.0)
    };
    Some(ContrastCheck {
        n: m,
        r,
        slope: sas / sss,
        p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_few_or_constant_contrasts_have_no_check() {
        assert_eq!(check(&[1.0, 2.0], &[1.0, 2.0]), None);
        assert_eq!(check(&[1.0, 2.0, 3.0], &[2.0, 2.0, 2.0]), None);
        assert_eq!(check(&[1.0, -1.0, 1.0], &[1.0, 2.0, 3.0]), None);
    }
}
