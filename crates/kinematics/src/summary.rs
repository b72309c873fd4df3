//! Per-strike summaries of a series of per-frame values.

/// The summary of one series over a strike's frames (absent frames skipped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Value at the strike's first frame (`None` when missing there).
    pub first: Option<f64>,
    /// Smallest value.
    pub min: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
    /// `max - min`.
    pub range: Option<f64>,
    /// Frame number of the peak: the frame whose value is farthest from the first frame's
    /// (the first such frame on ties); when the first frame's value is missing, the frame
    /// of the largest value.
    pub peak_frame: Option<i64>,
    /// Index (into the strike's frames) of the peak.
    pub peak_index: Option<usize>,
    /// Number of frames with a value.
    pub frames: usize,
}

impl Summary {
    /// Summarises `values` (one per frame, `frames` their numbers).
    ///
    /// ```
    /// use kinematics::summary::Summary;
    /// let s = Summary::of(&[Some(1.0), Some(3.0), None, Some(-4.0)], &[10, 11, 12, 13]);
    /// assert_eq!((s.first, s.min, s.max, s.range), (Some(1.0), Some(-4.0), Some(3.0), Some(7.0)));
    /// assert_eq!(s.peak_frame, Some(13)); // |-4 - 1| > |3 - 1|
    /// assert_eq!(s.frames, 3);
    /// ```
    pub fn of(values: &[Option<f64>], frames: &[i64]) -> Self {
        let first = values.first().copied().flatten();
        let mut min: Option<f64> = None;
        let mut max: Option<f64> = None;
        let mut peak: Option<(usize, f64)> = None;
        let mut count = 0;
        for (i, v) in values.iter().enumerate() {
            let Some(v) = *v else { continue };
            count += 1;
            min = Some(min.map_or(v, |m| m.min(v)));
            max = Some(max.map_or(v, |m| m.max(v)));
            let score = match first {
                Some(f) => (v - f).abs(),
                None => v,
            };
            if peak.is_none_or(|(_, s)| score > s) {
                peak = Some((i, score));
            }
        }
        let peak_index = peak.map(|(i, _)| i);
        Self {
            first,
            min,
            max,
            range: min.zip(max).map(|(lo, hi)| hi - lo),
            peak_frame: peak_index.and_then(|i| frames.get(i).copied()),
            peak_index,
            frames: count,
        }
    }
}

/// range(numerator) / range(denominator), both ranges taken over the frames where both
/// series have a value, so that a landmark lost in one frame (often the peak) does not
/// shorten one range and not the other; with the frame numbers where only one of the two
/// has a value (left out). `None` when the denominator's range is 0 or there is no common
/// frame.
///
/// ```
/// use kinematics::summary::matched_range_ratio;
/// // The denominator is missing at its peak, frame 12: both ranges end at frame 11.
/// let (ratio, left_out) = matched_range_ratio(
///     &[Some(0.0), Some(1.0), Some(3.0)],
///     &[Some(0.0), Some(2.0), None],
///     &[10, 11, 12],
/// );
/// assert_eq!((ratio, left_out), (Some(0.5), vec![12]));
/// ```
pub fn matched_range_ratio(
    numerator: &[Option<f64>],
    denominator: &[Option<f64>],
    frames: &[i64],
) -> (Option<f64>, Vec<i64>) {
    let mut left_out = Vec::new();
    let (mut num, mut den): (Vec<Option<f64>>, Vec<Option<f64>>) = (Vec::new(), Vec::new());
    for (i, (n, d)) in numerator.iter().zip(denominator).enumerate() {
        match (n, d) {
            (Some(_), Some(_)) => {
                num.push(*n);
                den.push(*d);
            }
            (None, None) => {}
            _ => left_out.extend(frames.get(i)),
        }
    }
    let range = |v: &[Option<f64>]| Summary::of(v, &[]).range;
    let ratio = range(&num)
        .zip(range(&den))
        .and_then(|(n, d)| (d > 0.0).then(|| n / d))
        .filter(|v| v.is_finite());
    (ratio, left_out)
}

/// Mean and sample standard deviation (n − 1) of the present values; the SD needs two.
pub(crate) fn mean_sd(values: &[Option<f64>]) -> (Option<f64>, Option<f64>, usize) {
    let present = values.iter().flatten();
    let n = present.clone().count();
    if n == 0 {
        return (None, None, 0);
    }
    let mean = present.clone().sum::<f64>() / n as f64;
    let sd = (n > 1).then(|| {
        let ss: f64 = present.map(|v| (v - mean) * (v - mean)).sum();
        (ss / (n - 1) as f64).sqrt()
    });
    (Some(mean), sd, n)
}

/// Least-squares slope of `y` on `x` (with an intercept) over the pairs; `None` for fewer
/// than two pairs or no spread in `x`.
pub(crate) fn ols_slope(pairs: &[(f64, f64)]) -> Option<f64> {
    if pairs.len() < 2 {
        return None;
    }
    let n = pairs.len() as f64;
    let mx = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pairs.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pairs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let spread = pairs.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
    (sxx > (1e-12 * spread).powi(2) * n && sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_missing_first() {
        let s = Summary::of(&[None, None], &[0, 1]);
        assert_eq!(
            (s.first, s.range, s.peak_frame, s.frames),
            (None, None, None, 0)
        );
        let s = Summary::of(&[None, Some(2.0), Some(5.0), Some(1.0)], &[0, 1, 2, 3]);
        assert_eq!((s.first, s.peak_frame), (None, Some(2)));
    }

    #[test]
    fn ratios_use_the_frames_both_series_have() {
        let frames = [0, 1, 2, 3, 4];
        let num = [Some(0.0), Some(1.0), Some(2.0), Some(4.0), None];
        let den = [Some(0.0), None, Some(4.0), Some(8.0), None];
        // Frame 1 has only the numerator; frame 4 neither (not a mismatch).
        let (r, left_out) = matched_range_ratio(&num, &den, &frames);
        assert_eq!((r, left_out), (Some(0.5), vec![1]));
        // Unmatched at the numerator's peak: its range shrinks with the denominator's.
        let num = [Some(0.0), Some(1.0), Some(9.0)];
        let den = [Some(0.0), Some(2.0), None];
        assert_eq!(
            matched_range_ratio(&num, &den, &[0, 1, 2]),
            (Some(0.5), vec![2])
        );
        // No spread in the denominator, or no common frame: no ratio.
        let flat = [Some(1.0), Some(1.0), Some(1.0)];
        assert_eq!(matched_range_ratio(&num, &flat, &[0, 1, 2]).0, None);
        let (r, left_out) = matched_range_ratio(&[Some(1.0), None], &[None, Some(2.0)], &[7, 8]);
        assert_eq!((r, left_out), (None, vec![7, 8]));
    }

    #[test]
    fn statistics() {
        let (m, sd, n) = mean_sd(&[Some(1.0), None, Some(3.0)]);
        assert_eq!((m, n), (Some(2.0), 2));
        assert!((sd.unwrap() - 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(mean_sd(&[Some(1.0)]).1, None);
        let slope = ols_slope(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        assert!((slope - 2.0).abs() < 1e-15);
        assert_eq!(ols_slope(&[(1.0, 1.0), (1.0, 2.0)]), None);
    }
}
