//! Hand-drawn Cartesian charts shared by the profiles and the survey: a frame with "nice"
//! ticks, grid and axis labels, legend rows above it, markers, and the range helpers.
//!
//! Drawn with [`SvgDoc`] rather than a plotting library, so that sizes, fonts, dash patterns
//! and the `class`/`data-*` attributes the structural tests read are all under one control.

use super::labels::Rect;
use super::style::{Marker, text_width};
use super::svg::{SvgDoc, num};
use super::ticks::{nice_step, tick_label, ticks};

/// The plotting area and its data ranges.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axes {
    /// `(left, top, right, bottom)` in pixels.
    pub frame: Rect,
    /// Data range on x.
    pub x: (f64, f64),
    /// Data range on y.
    pub y: (f64, f64),
    x_step: f64,
    y_step: f64,
}

/// Tick spacing: about one x tick per 75 px and one y tick per 45 px, 3 to 10 of them.
fn tick_targets(frame: Rect) -> (usize, usize) {
    let (w, h) = (frame.2 - frame.0, frame.3 - frame.1);
    (
        ((w / 75.0) as usize).clamp(3, 10),
        ((h / 45.0) as usize).clamp(3, 8),
    )
}

/// The widest y tick label for a range drawn `height_px` tall (to size the left margin).
pub(crate) fn y_tick_width(y: (f64, f64), height_px: f64, font_px: f64) -> f64 {
    let (_, ty) = tick_targets((0.0, 0.0, 300.0, height_px));
    let step = step_with_ticks(y, ty);
    ticks(y.0, y.1, step)
        .iter()
        .map(|v| text_width(&tick_label(*v, step), font_px))
        .fold(0.0, f64::max)
}

/// A tick step for `range` near `target` ticks, refined until at least three ticks fall
/// inside (a short axis with a single number cannot be read).
pub(crate) fn step_with_ticks(range: (f64, f64), target: usize) -> f64 {
    let mut step = nice_step(range.1 - range.0, target);
    for more in 1..4 {
        if ticks(range.0, range.1, step).len() >= 3 {
            break;
        }
        step = nice_step(range.1 - range.0, target + 2 * more);
    }
    step
}

/// `label` made to fit `max_px` at `font_px`: a long name is cut at a word, its unit kept
/// ("Adductor force × closing… (N)").
pub(crate) fn fit_label(label: &str, max_px: f64, font_px: f64) -> String {
    if text_width(label, font_px) <= max_px {
        return label.to_owned();
    }
    let (name, unit) = match label.rsplit_once(" (") {
        Some((n, u)) if label.ends_with(')') => (n, format!(" ({u}")),
        _ => (label, String::new()),
    };
    let room = max_px - text_width(&unit, font_px);
    let mut chars = name.chars().count();
    while chars > 4 {
        chars -= 1;
        let cut = super::style::shorten_words(name, chars);
        if text_width(&cut, font_px) <= room {
            return format!("{cut}{unit}");
        }
    }
    format!("{}{unit}", super::style::shorten_words(name, 4))
}

impl Axes {
    /// Axes on `frame` for the data ranges `x` and `y` (widen them with [`padded`] first).
    pub(crate) fn new(frame: Rect, x: (f64, f64), y: (f64, f64)) -> Self {
        let (tx, ty) = tick_targets(frame);
        Self {
            frame,
            x,
            y,
            x_step: step_with_ticks(x, tx),
            y_step: step_with_ticks(y, ty),
        }
    }

    /// Data coordinates to pixels (y up in the data, down on the page).
    pub(crate) fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        let (l, t, r, b) = self.frame;
        let sx = (r - l) / (self.x.1 - self.x.0);
        let sy = (b - t) / (self.y.1 - self.y.0);
        (l + (x - self.x.0) * sx, b - (y - self.y.0) * sy)
    }

    /// Draws grid, ticks, tick labels, the frame and the axis labels; `x_ticks` false leaves
    /// the x axis without numbers (the survey names its groups instead).
    pub(crate) fn draw(
        &self,
        doc: &mut SvgDoc,
        x_label: &str,
        y_label: &str,
        font_px: f64,
        x_ticks: bool,
    ) {
        let (l, t, r, b) = self.frame;
        let tick_font = font_px * 0.9;
        let fs = num(tick_font);
        doc.open_group(&[("class", "axes"), ("font-size", &fs), ("fill", "#222")]);
        // Where ticks stand closer than their labels need, only every 2nd, 5th or 10th is
        // labelled (a short frame at 85 mm).
        let spacing = |at: &[f64], px: &dyn Fn(f64) -> f64| match at {
            [a, b, ..] => (px(*b) - px(*a)).abs(),
            _ => f64::INFINITY,
        };
        if x_ticks {
            let at = ticks(self.x.0, self.x.1, self.x_step);
            let widest = at
                .iter()
                .map(|v| text_width(&tick_label(*v, self.x_step), tick_font))
                .fold(0.0, f64::max);
            let step_px = spacing(&at, &|v| self.px((v, self.y.0)).0);
            let labelled =
                super::ticks::label_step(self.x_step, step_px, widest + tick_font * 0.8, &at);
            for x in at {
                let (px, _) = self.px((x, self.y.0));
                doc.line((px, t), (px, b), &[("stroke", "#ebebeb")]);
                doc.line((px, b), (px, b + 4.0), &[("stroke", "#222")]);
                if super::ticks::on_step(x, labelled) {
                    doc.text(
                        (px, b + 4.0 + tick_font * 1.05),
                        &tick_label(x, self.x_step),
                        &[("text-anchor", "middle"), ("class", "tick x")],
                    );
                }
            }
        }
        let at = ticks(self.y.0, self.y.1, self.y_step);
        let step_px = spacing(&at, &|v| self.px((self.x.0, v)).1);
        let labelled = super::ticks::label_step(self.y_step, step_px, tick_font * 1.4, &at);
        for y in at {
            let (_, py) = self.px((self.x.0, y));
            doc.line((l, py), (r, py), &[("stroke", "#ebebeb")]);
            doc.line((l - 4.0, py), (l, py), &[("stroke", "#222")]);
            if super::ticks::on_step(y, labelled) {
                doc.text(
                    (l - 7.0, py + tick_font * 0.35),
                    &tick_label(y, self.y_step),
                    &[("text-anchor", "end"), ("class", "tick y")],
                );
            }
        }
        doc.rect(
            (l, t),
            (r - l, b - t),
            &[("fill", "none"), ("stroke", "#222")],
        );
        let label_font = num(font_px);
        let x_label = fit_label(x_label, r - l, font_px);
        let y_label = fit_label(y_label, b - t, font_px);
        if !x_label.is_empty() {
            doc.text(
                ((l + r) / 2.0, b + 4.0 + tick_font * 1.05 + font_px * 1.5),
                &x_label,
                &[
                    ("text-anchor", "middle"),
                    ("font-size", &label_font),
                    ("class", "axis-label x"),
                ],
            );
        }
        let y_width = ticks(self.y.0, self.y.1, self.y_step)
            .iter()
            .map(|v| text_width(&tick_label(*v, self.y_step), tick_font))
            .fold(0.0, f64::max);
        let (lx, ly) = (l - 7.0 - y_width - font_px * 0.7, (t + b) / 2.0);
        let rotate = format!("rotate(-90 {} {})", num(lx), num(ly));
        doc.text(
            (lx, ly),
            &y_label,
            &[
                ("text-anchor", "middle"),
                ("font-size", &label_font),
                ("transform", &rotate),
                ("class", "axis-label y"),
            ],
        );
        doc.close_group();
    }
}

/// What a legend entry shows beside its text.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch<'a> {
    /// A line in a colour, width and dash pattern.
    Line {
        colour: &'a str,
        width: f64,
        dash: Option<&'a str>,
    },
    /// A filled band.
    Band { colour: &'a str, opacity: f64 },
    /// A hatched band (a marked region).
    Hatch,
    /// A marker.
    Marker { marker: Marker, colour: &'a str },
}

/// Width of a legend swatch and the gap after it, in font sizes.
const SWATCH_EM: f64 = 2.2;

/// Lays legend entries out in rows from `(x, y)` (top left) within `max_width`; returns the
/// boxes of the entries (swatch and text) and the height used. With `draw` false it only
/// measures.
pub(crate) fn legend_rows(
    doc: Option<&mut SvgDoc>,
    entries: &[(Swatch, String)],
    (x, y): (f64, f64),
    max_width: f64,
    font_px: f64,
) -> (Vec<Rect>, f64) {
    let row_h = font_px * 1.5;
    let gap = font_px * 1.2;
    let mut boxes = Vec::new();
    let (mut cx, mut cy) = (x, y);
    for (_, text) in entries {
        let w = font_px * SWATCH_EM + text_width(text, font_px);
        if cx > x && cx + w > x + max_width {
            cx = x;
            cy += row_h;
        }
        boxes.push((cx, cy, cx + w, cy + row_h * 0.85));
        cx += w + gap;
    }
    if let Some(doc) = doc {
        doc.open_group(&[
            ("class", "legend"),
            ("font-size", &num(font_px)),
            ("fill", "#222"),
        ]);
        for ((swatch, text), b) in entries.iter().zip(&boxes) {
            let mid = b.1 + row_h * 0.42;
            let sw = font_px * (SWATCH_EM - 0.5);
            draw_swatch(doc, *swatch, (b.0, mid), sw, font_px);
            doc.text(
                (b.0 + font_px * SWATCH_EM, mid + font_px * 0.35),
                text,
                &[("class", "legend-entry")],
            );
        }
        doc.close_group();
    }
    let height = if entries.is_empty() {
        0.0
    } else {
        cy + row_h - y
    };
    (boxes, height)
}

fn draw_swatch(doc: &mut SvgDoc, swatch: Swatch, (x, mid): (f64, f64), sw: f64, font_px: f64) {
    match swatch {
        Swatch::Line {
            colour,
            width,
            dash,
        } => {
            let w = num(width);
            let mut attrs = vec![("stroke", colour), ("stroke-width", w.as_str())];
            if let Some(d) = dash {
                attrs.push(("stroke-dasharray", d));
            }
            doc.line((x, mid), (x + sw, mid), &attrs);
        }
        Swatch::Band { colour, opacity } => {
            let o = num(opacity);
            doc.rect(
                (x, mid - font_px * 0.4),
                (sw, font_px * 0.8),
                &[("fill", colour), ("fill-opacity", &o)],
            );
        }
        Swatch::Hatch => {
            doc.rect(
                (x, mid - font_px * 0.4),
                (sw, font_px * 0.8),
                &[
                    ("fill", "url(#hatch)"),
                    ("stroke", "#777"),
                    ("stroke-width", "0.5"),
                ],
            );
        }
        Swatch::Marker { marker, colour } => {
            draw_marker(
                doc,
                marker,
                (x + sw / 2.0, mid),
                font_px * 0.33,
                colour,
                &[],
            );
        }
    }
}

/// Distance between the baselines of title lines, in body font sizes: the title is set at
/// 1.2× and its text box (descenders included) is 1.25 of its font high.
pub(crate) const TITLE_PITCH: f64 = 1.55;

/// The SVG pattern used by [`Swatch::Hatch`] and the marked regions (`fill="url(#hatch)"`).
/// Draws wrapped title lines from `title_y` and subtitle lines from `subtitle_y`, centred on
/// `x`, at the sizes every chart uses (titles 1.2×, subtitles 0.95× the body font `f`).
pub(crate) fn draw_headings(
    doc: &mut SvgDoc,
    x: f64,
    f: f64,
    (title, title_y): (&[Vec<(String, bool)>], f64),
    (subtitle, subtitle_y): (&[Vec<(String, bool)>], f64),
) {
    let lines = title
        .iter()
        .enumerate()
        .map(|(i, l)| (l, title_y + i as f64 * f * TITLE_PITCH, f * 1.2, "title"))
        .chain(
            subtitle
                .iter()
                .enumerate()
                .map(|(i, l)| (l, subtitle_y + i as f64 * f * 1.2, f * 0.95, "subtitle")),
        );
    for (line, y, size, class) in lines {
        let runs: Vec<(&str, bool)> = line.iter().map(|(t, i)| (t.as_str(), *i)).collect();
        let fill = if class == "title" { "#000" } else { "#333" };
        doc.text_runs(
            (x, y),
            &runs,
            &[
                ("text-anchor", "middle"),
                ("font-size", &num(size)),
                ("fill", fill),
                ("class", class),
            ],
        );
    }
}

pub(crate) fn hatch_pattern(doc: &mut SvgDoc) {
    doc.raw(
        r##"<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#f2f2f2"/><line x1="0" y1="0" x2="0" y2="6" stroke="#9a9a9a" stroke-width="1.6"/></pattern></defs>"##,
    );
}

/// Draws a marker of radius `r` centred at `at`, open (white fill, coloured outline) so that
/// overlapping specimens stay visible.
pub(crate) fn draw_marker(
    doc: &mut SvgDoc,
    marker: Marker,
    (x, y): (f64, f64),
    r: f64,
    colour: &str,
    extra: &[(&str, &str)],
) {
    let mut attrs: Vec<(&str, &str)> = vec![
        ("fill", "white"),
        ("stroke", colour),
        ("stroke-width", "1.3"),
        ("data-marker", marker.name()),
    ];
    attrs.extend_from_slice(extra);
    let poly = |pts: &[(f64, f64)]| -> String {
        pts.iter()
            .map(|(a, b)| format!("{},{}", num(x + a * r), num(y + b * r)))
            .collect::<Vec<_>>()
            .join(" ")
    };
    match marker {
        Marker::Circle => doc.circle((x, y), r, &attrs),
        Marker::Square => doc.rect((x - r * 0.9, y - r * 0.9), (r * 1.8, r * 1.8), &attrs),
        Marker::Triangle => doc.polygon(&poly(&[(0.0, -1.2), (1.1, 0.8), (-1.1, 0.8)]), &attrs),
        Marker::TriangleDown => {
            doc.polygon(&poly(&[(0.0, 1.2), (1.1, -0.8), (-1.1, -0.8)]), &attrs)
        }
        Marker::Diamond => doc.polygon(
            &poly(&[(0.0, -1.25), (1.0, 0.0), (0.0, 1.25), (-1.0, 0.0)]),
            &attrs,
        ),
        Marker::Cross => doc.path(
            &format!(
                "M{} L{} M{} L{}",
                poly(&[(-1.0, -1.0)]),
                poly(&[(1.0, 1.0)]),
                poly(&[(-1.0, 1.0)]),
                poly(&[(1.0, -1.0)])
            )
            .replace(',', " "),
            &attrs,
        ),
        Marker::Plus => doc.path(
            &format!(
                "M{} L{} M{} L{}",
                poly(&[(-1.2, 0.0)]),
                poly(&[(1.2, 0.0)]),
                poly(&[(0.0, -1.2)]),
                poly(&[(0.0, 1.2)])
            )
            .replace(',', " "),
            &attrs,
        ),
    }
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

/// A figure's file name part from any text, by the one rule for every figure file name:
/// ASCII letters lower-cased, digits and `_` kept, every run of other characters one `-`,
/// no `-` at either end; `empty` when nothing is left. Lower case everywhere, so that names
/// differing only in case (`L1`, `l1`) are told apart by the writer's numbering on every file
/// system, including the case-insensitive ones of macOS and Windows.
///
/// ```
/// use figures::file_slug;
/// assert_eq!(file_slug("linkage-Lakes-F1.2", "x"), "linkage-lakes-f1-2");
/// assert_eq!(file_slug("Cichla ocellaris / set 2", "x"), "cichla-ocellaris-set-2");
/// assert_eq!(file_slug("../", "set"), "set");
/// ```
pub fn file_slug(text: &str, empty: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    let trimmed = out.trim_matches('-');
    if trimmed.is_empty() {
        empty.to_owned()
    } else {
        trimmed.to_owned()
    }
}

/// [`file_slug`] of a set label or key (`set` when nothing is left).
pub(crate) fn slug(label: &str) -> String {
    file_slug(label, "set")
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
    }

    #[test]
    fn slugs_are_file_safe() {
        assert_eq!(slug("Cichla ocellaris / set 2"), "cichla-ocellaris-set-2");
        assert_eq!(slug("eb4_rotation_deg"), "eb4_rotation_deg");
        assert_eq!(slug("../"), "set");
    }

    #[test]
    fn axes_map_data_to_the_frame() {
        let a = Axes::new((10.0, 20.0, 110.0, 220.0), (0.0, 10.0), (0.0, 1.0));
        assert_eq!(a.px((0.0, 0.0)), (10.0, 220.0));
        assert_eq!(a.px((10.0, 1.0)), (110.0, 20.0));
    }

    #[test]
    fn long_labels_are_cut_but_keep_their_unit() {
        let fitted = fit_label("Adductor force times closing EMA (N)", 120.0, 12.0);
        assert!(
            fitted.ends_with("… (N)") && text_width(&fitted, 12.0) <= 120.0,
            "{fitted}"
        );
        assert_eq!(fit_label("KT", 100.0, 12.0), "KT");
    }

    #[test]
    fn short_axes_still_get_three_ticks() {
        assert!(ticks(0.55, 2.6, step_with_ticks((0.55, 2.6), 3)).len() >= 3);
    }

    #[test]
    fn legend_rows_wrap_and_never_overlap() {
        let entries: Vec<(Swatch, String)> = (0..6)
            .map(|i| (Swatch::Hatch, format!("entry number {i}")))
            .collect();
        let (boxes, h) = legend_rows(None, &entries, (0.0, 0.0), 300.0, 12.0);
        assert!(h > 12.0 * 1.5, "wrapped onto several rows");
        for (i, a) in boxes.iter().enumerate() {
            assert!(a.2 <= 300.0 + 1e-9 || a.0 == 0.0);
            for b in &boxes[i + 1..] {
                assert!(a.2 <= b.0 || b.2 <= a.0 || a.3 <= b.1 || b.3 <= a.1);
            }
        }
    }
}
