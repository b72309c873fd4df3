//! Strike windows: cutting a continuous recording into strikes from one measured series.
//!
//! A window opens at the first frame whose value rises above `min + onset × range` (the
//! series' minimum and range over the whole recording) and closes at the last frame before
//! the value falls below `min + end × range`; frames where the value is absent neither open
//! nor close a window (a window still open at the end of the recording closes at its last
//! present value). Windows separated by fewer than `min_gap` frames (counted between the
//! last frame of one and the first of the next) are joined; windows of fewer than
//! `min_frames` frames are dropped. The fractions are of the range, so a series that never
//! changes gives no window.

/// How windows are found (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowOptions {
    /// Onset: the fraction of the range the value must rise above (0 to 1).
    pub onset: f64,
    /// End: the fraction of the range the value falls below to close the window (0 to 1,
    /// at most `onset`).
    pub end: f64,
    /// Windows with fewer frames are dropped.
    pub min_frames: usize,
    /// Windows closer than this many frames are joined.
    pub min_gap: usize,
}

impl Default for WindowOptions {
    fn default() -> Self {
        Self {
            onset: 0.2,
            end: 0.2,
            min_frames: 3,
            min_gap: 1,
        }
    }
}

/// One window: indices into the recording's frames, first and last included.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// Index of the first frame.
    pub first: usize,
    /// Index of the last frame.
    pub last: usize,
}

/// The windows of a series (one value per frame, `None` where absent), in frame order.
pub fn find(values: &[Option<f64>], opts: &WindowOptions) -> Vec<Window> {
    let present = || values.iter().flatten().copied().filter(|v| v.is_finite());
    let (Some(min), Some(max)) = (
        present().min_by(f64::total_cmp),
        present().max_by(f64::total_cmp),
    ) else {
        return Vec::new();
    };
    let range = max - min;
    if range <= 0.0 {
        return Vec::new();
    }
    let (on, off) = (min + opts.onset * range, min + opts.end * range);
    let mut raw: Vec<Window> = Vec::new();
    let mut open: Option<(usize, usize)> = None; // (first, last present inside)
    for (i, v) in values.iter().enumerate() {
        let Some(v) = v.filter(|v| v.is_finite()) else {
            continue;
        };
        open = match open {
            None if v > on => Some((i, i)),
            None => None,
            Some((first, last)) if v < off => {
                raw.push(Window { first, last });
                None
            }
            Some((first, _)) => Some((first, i)),
        };
    }
    if let Some((first, last)) = open {
        raw.push(Window { first, last });
    }
    let mut joined: Vec<Window> = Vec::new();
    for w in raw {
        match joined.last_mut() {
            Some(prev) if w.first - prev.last - 1 < opts.min_gap => prev.last = w.last,
            _ => joined.push(w),
        }
    }
    joined.retain(|w| w.last - w.first + 1 >= opts.min_frames);
    joined
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(v: &[f64]) -> Vec<Option<f64>> {
        v.iter().map(|&x| (!x.is_nan()).then_some(x)).collect()
    }

    #[test]
    fn finds_rises_and_falls() {
        // Two gape cycles in a continuous recording; min 0, max 10: onset above 2.
        let v = series(&[0., 1., 3., 8., 10., 6., 1., 0., 0., 2.5, 9., 4., 1.5, 0.]);
        let w = find(&v, &WindowOptions::default());
        assert_eq!(
            w,
            [Window { first: 2, last: 5 }, Window { first: 9, last: 11 }]
        );
        // Hysteresis: end below 5 % closes later.
        let o = WindowOptions {
            end: 0.05,
            ..WindowOptions::default()
        };
        assert_eq!(find(&v, &o)[0], Window { first: 2, last: 6 });
        // Minimum length drops the short cycle; a large gap joins them.
        let o = WindowOptions {
            min_frames: 4,
            ..WindowOptions::default()
        };
        assert_eq!(find(&v, &o), [Window { first: 2, last: 5 }]);
        let o = WindowOptions {
            min_gap: 4,
            ..WindowOptions::default()
        };
        assert_eq!(find(&v, &o), [Window { first: 2, last: 11 }]);
    }

    #[test]
    fn absent_values_neither_open_nor_close_and_flat_series_give_none() {
        let v = series(&[0., 5., f64::NAN, 9., 10., f64::NAN]);
        assert_eq!(
            find(&v, &WindowOptions::default()),
            [Window { first: 1, last: 4 }]
        );
        assert!(find(&series(&[3., 3., 3.]), &WindowOptions::default()).is_empty());
        assert!(find(&[None, None], &WindowOptions::default()).is_empty());
    }
}
