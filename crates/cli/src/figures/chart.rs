//! Small helpers shared by the plotters charts (profiles and survey).

use plotters::backend::SVGBackend;
use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::{Cartesian2d, Color, WHITE};
use plotters::style::RGBColor;

use super::style::{SERIES_RGB, pick};

/// Plotters errors carry the backend type; the figures only need the message.
pub(crate) fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A chart of two f64 axes on the SVG backend (what both kinds of chart draw on).
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the series legend in the figures' common style (upper right, light box).
pub(crate) fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 12))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .draw()
        .map_err(err)
}

/// The `i`-th series colour.
pub(crate) fn colour(i: usize) -> RGBColor {
    let (r, g, b) = pick(SERIES_RGB, i, (31, 95, 191));
    RGBColor(r, g, b)
}

/// `[lo, hi]` widened by 6 % each side, and opened up when it is a single value.
pub(crate) fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || hi < lo {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * lo.abs().max(1.0) {
        let half = (lo.abs() * 0.1).max(0.5);
        return (lo - half, hi + half);
    }
    let (a, b) = (lo - 0.06 * span, hi + 0.06 * span);
    // Values near f64::MAX overflow the padding; their unpadded range is still drawable.
    if a.is_finite() && b.is_finite() && span.is_finite() {
        (a, b)
    } else if span.is_finite() {
        (lo, hi)
    } else {
        (lo / 2.0, hi / 2.0)
    }
}

/// `(lo, hi)` with room added on top for the legend box in the upper right corner.
pub(crate) fn with_legend_room(lo: f64, hi: f64, share: f64) -> (f64, f64) {
    let top = hi + (hi - lo) * share;
    (lo, if top.is_finite() { top } else { hi })
}

/// The smallest and largest of finite values (`None` for none).
pub(crate) fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| {
            let (lo, hi) = acc.unwrap_or((v, v));
            Some((lo.min(v), hi.max(v)))
        })
}

/// A file-name-safe form of a label: lower-case ASCII letters, digits, `-` and `_`.
pub(crate) fn slug(label: &str) -> String {
    let mut out = String::new();
    for c in label.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let trimmed = out.trim_matches('-');
    if trimmed.is_empty() {
        "set".to_owned()
    } else {
        trimmed.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_never_collapse() {
        assert_eq!(padded(1.0, 1.0), (0.5, 1.5));
        assert_eq!(padded(0.0, 10.0), (-0.6, 10.6));
        assert_eq!(padded(f64::NAN, 1.0), (0.0, 1.0));
        let (a, b) = padded(-f64::MAX, f64::MAX);
        assert!(a.is_finite() && b.is_finite() && a < b);
        assert_eq!(extent([3.0, f64::NAN, -1.0]), Some((-1.0, 3.0)));
        assert_eq!(extent([f64::NAN]), None);
        assert_eq!(with_legend_room(0.0, 1.0, 0.25), (0.0, 1.25));
    }

    #[test]
    fn slugs_are_file_safe() {
        assert_eq!(slug("Cichla ocellaris / set 2"), "cichla-ocellaris-set-2");
        assert_eq!(slug("eb4_rotation_deg"), "eb4_rotation_deg");
        assert_eq!(slug("../"), "set");
    }
}
