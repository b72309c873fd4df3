//! Mean and standard deviation of the finite values in a sample.

/// Mean and sample standard deviation of the finite values of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MeanSd {
    /// Number of finite values.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Sample SD (n − 1); `None` for a single value, where it is undefined.
    pub sd: Option<f64>,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

/// Summarises the finite values; `None` when there are none.
pub(crate) fn mean_sd(values: impl IntoIterator<Item = f64>) -> Option<MeanSd> {
    let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let sd = (n > 1).then(|| {
        let ss: f64 = v.iter().map(|x| (x - mean).powi(2)).sum();
        (ss / (n - 1) as f64).sqrt()
    });
    // Sums of huge values can overflow to infinity: report nothing rather than a non-finite.
    if !mean.is_finite() {
        return None;
    }
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some(MeanSd {
        n,
        mean,
        sd: sd.filter(|s| s.is_finite()),
        min,
        max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_sd_and_single_values() {
        let s = mean_sd([1.0, 2.0, 3.0, f64::NAN]).unwrap();
        assert_eq!((s.n, s.mean, s.sd), (3, 2.0, Some(1.0)));
        assert_eq!((s.min, s.max), (1.0, 3.0));
        let one = mean_sd([4.0]).unwrap();
        assert_eq!((one.n, one.mean, one.sd), (1, 4.0, None));
        assert_eq!(mean_sd([f64::INFINITY]), None);
        assert_eq!(mean_sd(std::iter::empty()), None);
    }
}
