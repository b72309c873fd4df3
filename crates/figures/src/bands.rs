//! Strikes of different lengths on one frame axis, and their mean ± 1 SD at each point of
//! it (data layer of the kinematics figures).
//!
//! Every strike is placed on the axis by its frame numbers (so the axis follows frame order,
//! gaps in the numbering included) and read at the axis' grid points: its own value where a
//! frame falls on the point, else the linear interpolation between its two neighbouring
//! frames, never beyond its first or last frame and never across an absent value. The mean
//! and sample SD at a grid point are over every strike read there.

use super::stats::{MeanSd, mean_sd};

/// The frame axis of the kinematics figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameAxis {
    /// Time normalized per strike: 0 at its first frame, 1 at its last (by frame number), so
    /// strikes of different durations are compared phase by phase (51 grid points).
    #[default]
    Normalized,
    /// Frames since each strike's first frame: strikes aligned at their start, so the number
    /// of strikes falls where shorter strikes end.
    Frames,
}

/// Grid points of the normalized axis.
const NORMALIZED_POINTS: usize = 51;

impl FrameAxis {
    /// Where a strike's frames fall on this axis.
    pub(crate) fn positions(self, frames: &[i64]) -> Vec<f64> {
        let (Some(&first), Some(&last)) = (frames.first(), frames.last()) else {
            return Vec::new();
        };
        let span = (last - first) as f64;
        frames
            .iter()
            .map(|&f| {
                let d = (f - first) as f64;
                match self {
                    Self::Frames => d,
                    Self::Normalized if span > 0.0 => d / span,
                    Self::Normalized => 0.0,
                }
            })
            .collect()
    }

    /// The axis' grid for strikes whose frames are `frames`: 51 points from 0 to 1, or every
    /// frame offset from 0 to the longest strike's.
    pub(crate) fn grid<'a>(self, frames: impl Iterator<Item = &'a [i64]>) -> Vec<f64> {
        match self {
            Self::Normalized => (0..NORMALIZED_POINTS)
                .map(|i| i as f64 / (NORMALIZED_POINTS - 1) as f64)
                .collect(),
            Self::Frames => {
                let longest = frames
                    .filter_map(|f| Some(f.last()? - f.first()?))
                    .max()
                    .unwrap_or(0)
                    .clamp(0, 100_000);
                (0..=longest).map(|d| d as f64).collect()
            }
        }
    }

    /// The axis label: candidates from the longest, `|`-separated (the first that fits).
    pub(crate) fn label(self) -> &'static str {
        match self {
            Self::Normalized => {
                "normalized time (0 first frame, 1 last frame of each strike)|normalized time (0 first, 1 last frame)|normalized time"
            }
            Self::Frames => "frames since the strike's first frame",
        }
    }
}

/// A strike's values (at `positions`, ascending) read at the grid points `at` (ascending).
pub(crate) fn sample(positions: &[f64], values: &[Option<f64>], at: &[f64]) -> Vec<Option<f64>> {
    let n = positions.len().min(values.len());
    let mut out = Vec::with_capacity(at.len());
    let mut j = 0;
    for &a in at {
        while j + 1 < n && positions[j + 1] <= a {
            j += 1;
        }
        let v = if n == 0 || a < positions[0] - 1e-12 {
            None
        } else if (positions[j] - a).abs() <= 1e-12 {
            values[j]
        } else if j + 1 < n {
            match (values[j], values[j + 1]) {
                (Some(y0), Some(y1)) => {
                    let w = (a - positions[j]) / (positions[j + 1] - positions[j]);
                    Some(y0 + w * (y1 - y0))
                }
                _ => None,
            }
        } else {
            None
        };
        out.push(v.filter(|v| v.is_finite()));
    }
    out
}

/// Mean, SD and n across the strikes' samples at each grid point (`None` where none has a
/// value).
pub(crate) fn across(samples: &[Vec<Option<f64>>], points: usize) -> Vec<Option<MeanSd>> {
    (0..points)
        .map(|i| mean_sd(samples.iter().filter_map(|s| s.get(i).copied().flatten())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strikes_are_read_on_the_grid_without_extrapolating_or_bridging_gaps() {
        let axis = FrameAxis::Normalized;
        let pos = axis.positions(&[10, 11, 12, 14]);
        assert_eq!(pos, [0.0, 0.25, 0.5, 1.0]);
        let v = [Some(0.0), Some(1.0), None, Some(4.0)];
        let s = sample(&pos, &v, &[0.0, 0.125, 0.25, 0.4, 0.5, 0.75, 1.0]);
        assert_eq!(
            s,
            [Some(0.0), Some(0.5), Some(1.0), None, None, None, Some(4.0)]
        );
        let frames = FrameAxis::Frames;
        let pos = frames.positions(&[3, 4, 6]);
        assert_eq!(pos, [0.0, 1.0, 3.0]);
        let s = sample(
            &pos,
            &[Some(1.0), Some(2.0), Some(5.0)],
            &[0.0, 2.0, 3.0, 4.0],
        );
        assert_eq!(s, [Some(1.0), Some(3.5), Some(5.0), None]);
        let grid = frames.grid([&[3i64, 4, 6][..], &[0, 9][..]].into_iter());
        assert_eq!(grid.len(), 10);
        assert_eq!(axis.grid(std::iter::empty()).len(), 51);
        // One frame: read at 0 only.
        assert_eq!(
            sample(&axis.positions(&[5]), &[Some(2.0)], &[0.0, 0.5]),
            [Some(2.0), None]
        );
        assert!(sample(&[], &[], &[0.0]).iter().all(Option::is_none));
    }

    /// Two strikes of different durations, 1 and 3 everywhere: the mean is 2 and the SD √2
    /// at every point on the normalized axis; on the frame axis the longer strike is alone
    /// (n = 1, no SD) past the shorter one's end.
    #[test]
    fn mean_and_sd_across_strikes_at_each_point() {
        let a = (vec![0i64, 1, 2], vec![Some(1.0); 3]);
        let b = (vec![0i64, 2, 4, 6], vec![Some(3.0); 4]);
        for axis in [FrameAxis::Normalized, FrameAxis::Frames] {
            let grid = axis.grid([&a.0[..], &b.0[..]].into_iter());
            let samples: Vec<Vec<Option<f64>>> = [&a, &b]
                .iter()
                .map(|(f, v)| sample(&axis.positions(f), v, &grid))
                .collect();
            let stats = across(&samples, grid.len());
            let first = stats[0].unwrap();
            assert_eq!((first.n, first.mean), (2, 2.0));
            assert!((first.sd.unwrap() - 2f64.sqrt()).abs() < 1e-12);
            let last = stats.last().unwrap().unwrap();
            match axis {
                FrameAxis::Normalized => assert_eq!((last.n, last.mean), (2, 2.0)),
                FrameAxis::Frames => assert_eq!((last.n, last.mean, last.sd), (1, 3.0, None)),
            }
        }
    }
}
