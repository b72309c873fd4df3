//! The decoupling figures: species mean of one quantity against the other with ± SD bars
//! and the line of equality, and the per-species difference against a covariate with its
//! confidence interval and the fitted OLS and PGLS lines.
//!
//! Both are hand-drawn on [`Axes`] in the figures' style, for a handful of species or a
//! thousand: every species is a point, and the species a reader looks for are named
//! (`species_labels`: the extremes, the largest residuals and those asked for; all of a
//! dozen or fewer), each at the nearest spot that covers no marker, bar, line or other name;
//! a note says how many are named and why. Taxa are set in italics.

use super::chart::{
    Axes, Swatch, TITLE_PITCH, draw_headings, draw_marker, extent, legend_rows, padded,
    y_tick_width,
};
use super::labels::{Line, Rect};
use super::species_labels::{
    Drawn, LABEL_EM, Label, Why, choose, draw_labels, naming_note, place_labels,
};
use super::style::{DASHES, FigureStyle, Marker, SERIES_COLOURS, lower_first, pick, wrap_runs};
use super::svg::{SvgDoc, drawable, message_svg, num, plain};

/// A reference line (the line of equality, of no difference) in the reference ink, dashed.
fn reference_line(doc: &mut SvgDoc, (p, q): ((f64, f64), (f64, f64)), dash: &str, class: &str) {
    doc.line(
        p,
        q,
        &[
            ("stroke", REFERENCE_INK),
            ("stroke-width", "1.2"),
            ("stroke-dasharray", dash),
            ("class", class),
        ],
    );
}

/// One species' means (and SDs) of the two quantities.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeciesMeans {
    /// Species name, written beside its point.
    pub species: String,
    /// Mean of quantity a (x axis).
    pub a_mean: f64,
    /// SD of quantity a, when defined.
    pub a_sd: Option<f64>,
    /// Mean of quantity b (y axis).
    pub b_mean: f64,
    /// SD of quantity b, when defined.
    pub b_sd: Option<f64>,
}

/// One species' difference (y) against a covariate (x).
#[derive(Debug, Clone, PartialEq)]
pub struct DifferencePoint {
    /// Species name.
    pub species: String,
    /// Covariate value.
    pub x: f64,
    /// Difference a − b.
    pub y: f64,
    /// Confidence interval of the difference (low, high), when there is one.
    pub ci: Option<(f64, f64)>,
}

/// A fitted straight line y = intercept + slope · x, drawn across the data's x range.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedLine {
    /// Legend label (`OLS`, `PGLS (BM)`).
    pub label: String,
    /// Intercept.
    pub intercept: f64,
    /// Slope.
    pub slope: f64,
}

const MEANS_TITLE: &str = "Species means of the two quantities";
/// Natural width in pixels when no size is asked for.
const NATURAL_WIDTH: f64 = 640.0;
/// Outer margin in font sizes.
const MARGIN_EM: f64 = 0.9;
/// Reference lines (equality, zero): grey, dashed unlike any fitted line.
const REFERENCE_INK: &str = "#555555";
const EQUALITY_DASH: &str = "6 4";
const ZERO_DASH: &str = "2 3";
/// Ink of the difference figure's points and intervals (the fitted lines take the palette).
const POINT_INK: &str = "#222222";
/// The two axes share one range (and the frame is square) when the union of their ranges is
/// at most this many times the wider of them: the quantities are then on one scale and the
/// line of equality is the diagonal.
const SHARED_RANGE: f64 = 3.0;

/// Text runs `(text, italic)` of one note line.
type Runs = Vec<(String, bool)>;

/// What a figure shows around its frame.
struct Page<'a> {
    title: String,
    subtitle: String,
    entries: Vec<(Swatch<'a>, String)>,
    /// Notes under the figure, each as runs (species in italics).
    notes: Vec<Runs>,
    x_label: String,
    y_label: String,
    x: (f64, f64),
    y: (f64, f64),
    /// A square frame when the height follows from the width (shared ranges).
    square: bool,
    /// Room for at least this many note lines (kept while the species labels settle).
    min_note_lines: usize,
}

/// Where everything of a [`Page`] goes.
struct Layout {
    font: f64,
    width: f64,
    height: f64,
    margin: f64,
    title_lines: Vec<Runs>,
    subtitle_lines: Vec<Runs>,
    title_y: f64,
    subtitle_y: f64,
    legend_top: f64,
    note_lines: Vec<Runs>,
    notes_top: f64,
    axes: Axes,
}

fn layout(page: &Page, style: &FigureStyle) -> Layout {
    let f = style.font_px();
    let width = style.width_px(NATURAL_WIDTH);
    let margin = f * MARGIN_EM;
    let inner = width - 2.0 * margin;
    let title_lines = wrap_runs(&[(page.title.as_str(), false)], inner, f * 1.2);
    let subtitle_lines = wrap_runs(&[(page.subtitle.as_str(), false)], inner, f * 0.95);
    let title_y = margin + f * 1.2;
    let subtitle_y = title_y + title_lines.len() as f64 * f * TITLE_PITCH;
    let legend_top = subtitle_y + (subtitle_lines.len().max(1) as f64 - 1.0) * f * 1.2 + f * 0.6;
    let (_, legend_h) = legend_rows(None, &page.entries, (margin, legend_top), inner, f);
    let frame_top = legend_top + legend_h + f * 0.5;
    let note_font = f * 0.85;
    let note_lines: Vec<Runs> = page
        .notes
        .iter()
        .flat_map(|runs| {
            let r: Vec<(&str, bool)> = runs.iter().map(|(t, i)| (t.as_str(), *i)).collect();
            wrap_runs(&r, inner, note_font)
        })
        .collect();
    let notes_h = note_lines.len().max(page.min_note_lines) as f64 * note_font * 1.3;
    let below_axis = 4.0 + f * 0.9 * 1.05 + f * 1.9;
    // The left margin holds the y ticks, whose number depends on the frame's height.
    let left_for = |h: f64| margin + f * 1.3 + y_tick_width(page.y, h, f * 0.9) + 11.0;
    let guess_h = (width - left_for(300.0) - margin) * 0.75;
    let left = left_for(guess_h);
    let frame_w = (width - margin - left).max(f * 4.0);
    let natural_frame_h = if page.square { frame_w } else { frame_w * 0.72 };
    let natural_h = frame_top + natural_frame_h + below_axis + notes_h + margin;
    let height = style.height_px(natural_h);
    let frame_bottom = (height - margin - notes_h - below_axis).max(frame_top + f * 4.0);
    let height = height.max(frame_bottom + below_axis + notes_h + margin);
    let left = left_for(frame_bottom - frame_top);
    let frame: Rect = (left, frame_top, width - margin, frame_bottom);
    Layout {
        font: f,
        width,
        height,
        margin,
        title_lines,
        subtitle_lines,
        title_y,
        subtitle_y,
        legend_top,
        note_lines,
        notes_top: frame_bottom + below_axis,
        axes: Axes::new(frame, page.x, page.y),
    }
}

/// Draws the title, subtitle, legend, axes and notes of a page.
fn draw_page(lay: &Layout, page: &Page, style: &FigureStyle) -> SvgDoc {
    let f = lay.font;
    let (size_w, size_h) = style.size_attrs(lay.width, lay.height);
    let mut doc = SvgDoc::sized(lay.width, lay.height, (&size_w, &size_h));
    draw_headings(
        &mut doc,
        lay.width / 2.0,
        f,
        (&lay.title_lines, lay.title_y),
        (&lay.subtitle_lines, lay.subtitle_y),
    );
    legend_rows(
        Some(&mut doc),
        &page.entries,
        (lay.margin, lay.legend_top),
        lay.width - 2.0 * lay.margin,
        f,
    );
    lay.axes
        .draw(&mut doc, &page.x_label, &page.y_label, f, true);
    let note_font = f * 0.85;
    doc.open_group(&[
        ("class", "notes"),
        ("font-size", &num(note_font)),
        ("fill", "#333"),
    ]);
    let mut y = lay.notes_top + note_font * 1.05;
    for line in &lay.note_lines {
        let runs: Vec<(&str, bool)> = line.iter().map(|(t, i)| (t.as_str(), *i)).collect();
        doc.text_runs((lay.margin, y), &runs, &[("class", "note")]);
        y += note_font * 1.3;
    }
    doc.close_group();
    doc
}

/// How a figure chooses the species it names: the residual of every point (its distance
/// from the figure's reference line), the words for them, and the species asked for.
struct Naming<'n> {
    residuals: Vec<f64>,
    what: &'n str,
    asked: &'n [String],
}

/// Names the chosen species on the page ([`choose`], [`place_labels`]) and adds the note
/// saying which are named; lays the page out again until the note's room holds it, so that
/// the labels stand on the frame that is drawn (the note names at most a few species, so
/// this settles in a pass or two).
fn labelled<'a>(
    mut page: Page<'a>,
    style: &FigureStyle,
    points: &[(f64, f64)],
    names: &[&str],
    naming: &Naming,
    lines: impl Fn(&Axes) -> Drawn,
) -> (Page<'a>, Layout, Vec<Label>) {
    let chosen = choose(points, names, &naming.residuals, naming.asked);
    let asked = chosen.iter().any(|(_, w)| *w == Why::Asked);
    let base = page.notes.len();
    // Room for the note as it reads when every chosen name finds a spot (most often so).
    let whys: Vec<Why> = chosen.iter().map(|(_, w)| *w).collect();
    if let Some(note) = naming_note(&whys, &[], names.len(), asked, naming.what) {
        page.notes.push(vec![(note, false)]);
        page.min_note_lines = layout(&page, style).note_lines.len();
        page.notes.truncate(base);
    }
    loop {
        let lay = layout(&page, style);
        let pts: Vec<(&str, (f64, f64))> = names
            .iter()
            .zip(points)
            .map(|(n, p)| (*n, lay.axes.px(*p)))
            .collect();
        let (font, r) = (lay.font * LABEL_EM, marker_radius(lay.font));
        let drawn = lines(&lay.axes);
        let named = place_labels(lay.axes.frame, &pts, &chosen, r, &drawn, font);
        page.notes.truncate(base);
        page.notes.extend(
            naming_note(
                &named.whys(),
                &named.no_room,
                names.len(),
                asked,
                naming.what,
            )
            .map(|n| vec![(n, false)]),
        );
        let room = lay.note_lines.len().max(page.min_note_lines);
        let needed = layout(&page, style).note_lines.len();
        if needed <= room {
            // The frame is the one the labels were placed on.
            page.min_note_lines = room;
            let lay = layout(&page, style);
            return (page, lay, named.labels);
        }
        // The room only grows and the note is bounded (it names a few species at most).
        page.min_note_lines = needed;
    }
}

/// The residuals y − (intercept + slope · x) from the given line, else from the OLS line of
/// y on x (the mean of y when x does not vary).
fn line_residuals(points: &[(f64, f64)], line: Option<(f64, f64)>) -> Vec<f64> {
    let (intercept, slope) = line.unwrap_or_else(|| {
        let n = points.len().max(1) as f64;
        let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
        let my = points.iter().map(|p| p.1).sum::<f64>() / n;
        let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let slope = if sxx > 0.0 && (sxy / sxx).is_finite() {
            sxy / sxx
        } else {
            0.0
        };
        (my - slope * mx, slope)
    });
    points
        .iter()
        .map(|(x, y)| y - (intercept + slope * x))
        .collect()
}

fn marker_radius(font: f64) -> f64 {
    font * 0.32
}

fn sd(v: Option<f64>) -> Option<f64> {
    v.filter(|s| drawable(*s) && *s > 0.0)
}

/// `n species`, in words for one.
/// A species the analysis of a figure left out, and why (from `excluded.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct LeftOut {
    /// Species.
    pub species: String,
    /// Why, in a few words.
    pub reason: String,
}

/// The figure's note naming the species left out (the first few, then how many more).
fn left_out_note(left_out: &[LeftOut]) -> Option<String> {
    const SHOWN: usize = 4;
    if left_out.is_empty() {
        return None;
    }
    let named: Vec<String> = left_out
        .iter()
        .take(SHOWN)
        .map(|l| format!("{} ({})", l.species, l.reason))
        .collect();
    let more = match left_out.len().saturating_sub(SHOWN) {
        0 => String::new(),
        n => format!(" and {} more (excluded.csv)", species_count(n)),
    };
    Some(format!("Left out: {}{more}.", named.join("; ")))
}

fn species_count(n: usize) -> String {
    match n {
        1 => "1 species".to_owned(),
        n => format!("{n} species"),
    }
}

/// An error bar from `from` to `to` (data) with caps `cap` pixels long each side, as pixel
/// segments (bar first).
fn bar(axes: &Axes, from: (f64, f64), to: (f64, f64), cap: f64) -> Vec<Line> {
    let (p, q) = (axes.px(from), axes.px(to));
    let vertical = (p.0 - q.0).abs() < (p.1 - q.1).abs();
    let end = |(x, y): (f64, f64)| -> Line {
        if vertical {
            ((x - cap, y), (x + cap, y))
        } else {
            ((x, y - cap), (x, y + cap))
        }
    };
    vec![(p, q), end(p), end(q)]
}

/// The species means of quantity a (x) against b (y) with ± SD bars on both axes and the
/// dashed line of equality; species without finite means are left out. When the two
/// quantities are on one scale both axes share a range on a square frame, so that the line
/// of equality is the diagonal.
///
/// Every species is a point; at most a dozen are named without being asked for (all of
/// them when there are no more): the smallest and largest on each axis and those furthest
/// from the line of equality (from a straight line fitted to the means when the axes do not
/// share a scale), and every species in `label` (as [`SpeciesMeans::species`] spells it)
/// that finds a clear spot. A note says how many are named and why.
pub fn species_means_svg(
    points: &[SpeciesMeans],
    a_label: &str,
    b_label: &str,
    label: &[String],
    style: &FigureStyle,
) -> String {
    let pts: Vec<&SpeciesMeans> = points
        .iter()
        .filter(|p| drawable(p.a_mean) && drawable(p.b_mean))
        .collect();
    if pts.is_empty() {
        return message_svg(MEANS_TITLE, "no values to plot");
    }
    let (a_label, b_label) = (plain(a_label), plain(b_label));
    let spread = |mean: f64, s: Option<f64>| {
        let s = sd(s).unwrap_or(0.0);
        [mean - s, mean, mean + s]
    };
    let xr = extent(pts.iter().flat_map(|p| spread(p.a_mean, p.a_sd))).unwrap_or((0.0, 1.0));
    let yr = extent(pts.iter().flat_map(|p| spread(p.b_mean, p.b_sd))).unwrap_or((0.0, 1.0));
    let union = (xr.0.min(yr.0), xr.1.max(yr.1));
    let widest = (xr.1 - xr.0).max(yr.1 - yr.0);
    let shared = union.1 - union.0 <= SHARED_RANGE * widest && widest > 0.0;
    let (x, y) = if shared {
        let r = padded(union.0, union.1);
        (r, r)
    } else {
        (padded(xr.0, xr.1), padded(yr.0, yr.1))
    };
    // The line of equality across the square where both ranges hold.
    let (eq_lo, eq_hi) = (x.0.max(y.0), x.1.min(y.1));
    let equality = eq_lo < eq_hi;
    let ink = SERIES_COLOURS[0];
    let mut entries = vec![(
        Swatch::Marker {
            marker: Marker::Circle,
            colour: ink,
        },
        "species mean ± 1 SD of its specimens".to_owned(),
    )];
    if equality {
        entries.push((
            Swatch::Line {
                colour: REFERENCE_INK,
                width: 1.2,
                dash: Some(EQUALITY_DASH),
            },
            "line of equality (y = x)".to_owned(),
        ));
    }
    let mut notes: Vec<Runs> = Vec::new();
    if !equality {
        notes.push(vec![(
            "The line of equality (y = x) lies outside the plotted ranges.".to_owned(),
            false,
        )]);
    }
    if pts
        .iter()
        .any(|p| sd(p.a_sd).is_none() || sd(p.b_sd).is_none())
    {
        notes.push(vec![(
            "No bar where a species has a single value of the quantity (or all equal).".to_owned(),
            false,
        )]);
    }
    let page = Page {
        title: format!("Species means: {b_label} against {}", lower_first(&a_label)),
        subtitle: species_count(pts.len()),
        entries,
        notes,
        x_label: a_label,
        y_label: b_label,
        x,
        y,
        square: shared,
        min_note_lines: 0,
    };
    let centres: Vec<(f64, f64)> = pts.iter().map(|p| (p.a_mean, p.b_mean)).collect();
    let names: Vec<&str> = pts.iter().map(|p| p.species.as_str()).collect();
    let naming = if shared {
        Naming {
            residuals: centres.iter().map(|(a, b)| b - a).collect(),
            what: "distances from the line of equality",
            asked: label,
        }
    } else {
        Naming {
            residuals: line_residuals(&centres, None),
            what: "residuals from a straight line fitted to the means",
            asked: label,
        }
    };
    let bars_of = |axes: &Axes, cap: f64| -> Vec<(usize, char, Vec<Line>)> {
        let mut out = Vec::new();
        for (i, p) in pts.iter().enumerate() {
            if let Some(s) = sd(p.a_sd) {
                let from = (p.a_mean - s, p.b_mean);
                let to = (p.a_mean + s, p.b_mean);
                out.push((i, 'x', bar(axes, from, to, cap)));
            }
            if let Some(s) = sd(p.b_sd) {
                let from = (p.a_mean, p.b_mean - s);
                let to = (p.a_mean, p.b_mean + s);
                out.push((i, 'y', bar(axes, from, to, cap)));
            }
        }
        out
    };
    let equality_px = |axes: &Axes| (axes.px((eq_lo, eq_lo)), axes.px((eq_hi, eq_hi)));
    let cap = marker_radius(style.font_px());
    let obstacles = |axes: &Axes| Drawn {
        bars: bars_of(axes, cap)
            .into_iter()
            .flat_map(|(_, _, l)| l)
            .collect(),
        lines: equality.then(|| equality_px(axes)).into_iter().collect(),
    };
    let (page, lay, labels) = labelled(page, style, &centres, &names, &naming, obstacles);
    let mut doc = draw_page(&lay, &page, style);
    let axes = &lay.axes;
    if equality {
        reference_line(&mut doc, equality_px(axes), EQUALITY_DASH, "equality");
    }
    let mut bars: Vec<Vec<(char, Vec<Line>)>> = vec![Vec::new(); pts.len()];
    for (i, axis, lines) in bars_of(axes, cap) {
        bars[i].push((axis, lines));
    }
    let r = marker_radius(lay.font);
    for (i, p) in pts.iter().enumerate() {
        let name = plain(&p.species);
        doc.open_group(&[("class", "species"), ("data-species", &name)]);
        for (axis, lines) in &bars[i] {
            let kind = if *axis == 'x' { "sd x" } else { "sd y" };
            for (from, to) in lines {
                doc.line(
                    *from,
                    *to,
                    &[
                        ("stroke", ink),
                        ("stroke-width", "1.2"),
                        ("class", "bar"),
                        ("data-bar", kind),
                    ],
                );
            }
        }
        draw_marker(
            &mut doc,
            Marker::Circle,
            axes.px(centres[i]),
            r,
            ink,
            &[("class", "species-mean")],
        );
        doc.close_group();
    }
    draw_labels(&mut doc, &labels, lay.font * LABEL_EM, r + 0.9);
    doc.finish()
}

/// The difference (a − b) of each species against a covariate, with confidence intervals
/// (at a level such as 0.95, made by a method such as "Welch t") as vertical bars, the fitted
/// lines (each its own colour and dash) and the line of no difference; species without
/// finite values are left out.
///
/// Species are named as in [`species_means_svg`]: all of a dozen or fewer, else the
/// smallest and largest on each axis, the largest residuals from the first fitted line (from
/// the mean difference when there is none) and the species in `label`.
#[allow(clippy::too_many_arguments)]
pub fn difference_svg(
    points: &[DifferencePoint],
    x_label: &str,
    y_label: &str,
    lines: &[FittedLine],
    (ci_level, ci_method): (f64, &str),
    left_out: &[LeftOut],
    label: &[String],
    style: &FigureStyle,
) -> String {
    let (x_label, y_label) = (plain(x_label), plain(y_label));
    let title = format!(
        "Species differences: {y_label} against {}",
        lower_first(&x_label)
    );
    let pts: Vec<&DifferencePoint> = points
        .iter()
        .filter(|p| drawable(p.x) && drawable(p.y))
        .collect();
    if pts.is_empty() {
        return message_svg(&title, "no values to plot");
    }
    let ci = |p: &DifferencePoint| p.ci.filter(|c| drawable(c.0) && drawable(c.1));
    let (x0, x1) = extent(pts.iter().map(|p| p.x)).unwrap_or((0.0, 1.0));
    let fits: Vec<&FittedLine> = lines
        .iter()
        .filter(|l| {
            let at = |x: f64| l.intercept + l.slope * x;
            drawable(at(x0)) && drawable(at(x1))
        })
        .collect();
    let ys = pts
        .iter()
        .flat_map(|p| {
            let (lo, hi) = ci(p).unwrap_or((p.y, p.y));
            [p.y, lo, hi]
        })
        .chain(
            fits.iter()
                .flat_map(|l| [x0, x1].map(|x| l.intercept + l.slope * x)),
        );
    let (y0, y1) = extent(ys).unwrap_or((0.0, 1.0));
    let (x, y) = (padded(x0, x1), padded(y0, y1));
    let zero = y.0 < 0.0 && 0.0 < y.1;
    let level = if ci_level.is_finite() && ci_level > 0.0 && ci_level < 1.0 {
        format!("{} % {ci_method} CI", num(ci_level * 100.0))
    } else {
        format!("{ci_method} CI")
    };
    let mut entries = vec![(
        Swatch::Marker {
            marker: Marker::Circle,
            colour: POINT_INK,
        },
        format!("species difference, {level}"),
    )];
    let styles: Vec<(&str, Option<&str>)> = (0..fits.len())
        .map(|k| (pick(SERIES_COLOURS, k, "#0072B2"), pick(DASHES, k, None)))
        .collect();
    for (l, (colour, dash)) in fits.iter().zip(&styles) {
        entries.push((
            Swatch::Line {
                colour,
                width: 2.0,
                dash: *dash,
            },
            plain(&l.label),
        ));
    }
    if zero {
        entries.push((
            Swatch::Line {
                colour: REFERENCE_INK,
                width: 1.2,
                dash: Some(ZERO_DASH),
            },
            "no difference (y = 0)".to_owned(),
        ));
    }
    let without = pts.iter().filter(|p| ci(p).is_none()).count();
    let mut notes: Vec<Runs> = Vec::new();
    if let Some(note) = left_out_note(left_out) {
        notes.push(vec![(note, false)]);
    }
    if without > 0 {
        notes.push(vec![(
            format!(
                "No interval for {}: an interval needs two values of each quantity.",
                species_count(without)
            ),
            false,
        )]);
    }
    let page = Page {
        title,
        subtitle: species_count(pts.len()),
        entries,
        notes,
        x_label,
        y_label,
        x,
        y,
        square: false,
        min_note_lines: 0,
    };
    let centres: Vec<(f64, f64)> = pts.iter().map(|p| (p.x, p.y)).collect();
    let names: Vec<&str> = pts.iter().map(|p| p.species.as_str()).collect();
    let what = fits
        .first()
        .map_or("distances from the mean difference".to_owned(), |l| {
            format!("residuals from the {} line", plain(&l.label))
        });
    let naming = Naming {
        residuals: line_residuals(&centres, fits.first().map(|l| (l.intercept, l.slope))),
        what: &what,
        asked: label,
    };
    let ci_bars = |axes: &Axes| -> Vec<(usize, Vec<Line>)> {
        let cap = marker_radius(style.font_px());
        pts.iter()
            .enumerate()
            .filter_map(|(i, p)| {
                let (lo, hi) = ci(p)?;
                Some((i, bar(axes, (p.x, lo), (p.x, hi), cap)))
            })
            .collect()
    };
    let fit_px = |axes: &Axes, l: &FittedLine| -> Line {
        let at = |x: f64| axes.px((x, l.intercept + l.slope * x));
        (at(x0), at(x1))
    };
    let zero_px = |axes: &Axes| (axes.px((x.0, 0.0)), axes.px((x.1, 0.0)));
    let obstacles = |axes: &Axes| Drawn {
        bars: ci_bars(axes).into_iter().flat_map(|(_, l)| l).collect(),
        lines: fits
            .iter()
            .map(|l| fit_px(axes, l))
            .chain(zero.then(|| zero_px(axes)))
            .collect(),
    };
    let (page, lay, labels) = labelled(page, style, &centres, &names, &naming, obstacles);
    let mut doc = draw_page(&lay, &page, style);
    let axes = &lay.axes;
    if zero {
        reference_line(&mut doc, zero_px(axes), ZERO_DASH, "zero");
    }
    doc.open_group(&[("class", "fits")]);
    for (l, (colour, dash)) in fits.iter().zip(&styles) {
        let (p, q) = fit_px(axes, l);
        let (label, slope, intercept) = (plain(&l.label), num_sig(l.slope), num_sig(l.intercept));
        let mut attrs = vec![
            ("stroke", *colour),
            ("stroke-width", "2"),
            ("class", "fit"),
            ("data-label", label.as_str()),
            ("data-slope", slope.as_str()),
            ("data-intercept", intercept.as_str()),
        ];
        if let Some(d) = dash {
            attrs.push(("stroke-dasharray", d));
        }
        doc.line(p, q, &attrs);
    }
    doc.close_group();
    let mut bars: Vec<Option<Vec<Line>>> = vec![None; pts.len()];
    for (i, lines) in ci_bars(axes) {
        bars[i] = Some(lines);
    }
    let r = marker_radius(lay.font);
    for (i, p) in pts.iter().enumerate() {
        let name = plain(&p.species);
        doc.open_group(&[("class", "species"), ("data-species", &name)]);
        if let (Some(lines), Some((lo, hi))) = (&bars[i], ci(p)) {
            let (lo, hi) = (num_sig(lo), num_sig(hi));
            for (from, to) in lines {
                doc.line(
                    *from,
                    *to,
                    &[
                        ("stroke", POINT_INK),
                        ("stroke-width", "1.2"),
                        ("class", "bar"),
                        ("data-bar", "ci"),
                        ("data-low", &lo),
                        ("data-high", &hi),
                    ],
                );
            }
        }
        draw_marker(
            &mut doc,
            Marker::Circle,
            axes.px(centres[i]),
            r,
            POINT_INK,
            &[("class", "species-mean")],
        );
        doc.close_group();
    }
    draw_labels(&mut doc, &labels, lay.font * LABEL_EM, r + 0.9);
    doc.finish()
}

/// A value with six significant digits, for `data-*` attributes.
fn num_sig(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6e}")
            .parse::<f64>()
            .map_or_else(|_| "0".to_owned(), |x| x.to_string())
    } else {
        "0".to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::labels::overlap;
    use crate::species_labels::MAX_NAMED;
    use crate::test_support::{attr, elements, label_boxes, parse, texts};

    fn means() -> Vec<SpeciesMeans> {
        let m =
            |species: &str, a: f64, a_sd: Option<f64>, b: f64, b_sd: Option<f64>| SpeciesMeans {
                species: species.into(),
                a_mean: a,
                a_sd,
                b_mean: b,
                b_sd,
            };
        vec![
            m("Aus bus", 0.9, Some(0.05), 0.45, Some(0.04)),
            m("Cus <dus>", 0.5, None, 0.5, Some(0.02)),
            m("Eus fus", 0.7, Some(0.03), 0.55, Some(0.05)),
            m("nan", f64::NAN, None, 0.5, None),
        ]
    }

    fn differences() -> Vec<DifferencePoint> {
        let d = |species: &str, x: f64, y: f64, ci: Option<(f64, f64)>| DifferencePoint {
            species: species.into(),
            x,
            y,
            ci,
        };
        vec![
            d("Aus bus", 0.1, 0.2, Some((0.1, 0.3))),
            d("Bus cus", 0.5, 0.4, None),
            d("Cus dus", 0.9, 0.5, Some((0.4, 0.6))),
        ]
    }

    fn lines() -> Vec<FittedLine> {
        vec![
            FittedLine {
                label: "OLS".into(),
                intercept: 0.2,
                slope: 0.4,
            },
            FittedLine {
                label: "PGLS (BM)".into(),
                intercept: 0.1,
                slope: 0.5,
            },
        ]
    }

    /// Label boxes overlap no other label and no marker.
    fn labels_keep_clear(doc: &roxmltree::Document) {
        let boxes = label_boxes(doc);
        let markers: Vec<Rect> = elements(doc, "circle", |n| {
            n.attribute("class") == Some("species-mean")
        })
        .iter()
        .map(|n| {
            let (x, y, r) = (attr(n, "cx"), attr(n, "cy"), attr(n, "r"));
            (x - r, y - r, x + r, y + r)
        })
        .collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert_eq!(overlap(*a, *b), 0.0, "labels {a:?} and {b:?}");
            }
            for m in &markers {
                assert_eq!(overlap(*a, *m), 0.0, "label {a:?} on marker {m:?}");
            }
        }
    }

    #[test]
    fn means_have_a_point_bars_and_a_clear_name_per_species() {
        let svg = species_means_svg(
            &means(),
            "Oral maxillary KT",
            "Pharyngeal KT",
            &[],
            &FigureStyle::default(),
        );
        let doc = parse(&svg);
        let points = elements(&doc, "circle", |n| {
            n.attribute("class") == Some("species-mean")
        });
        assert_eq!(points.len(), 3);
        // Bar and two caps on both axes for two species, on y only for Cus dus.
        let bars = elements(&doc, "line", |n| n.attribute("class") == Some("bar"));
        assert_eq!(bars.len(), 3 * 5);
        assert_eq!(
            elements(&doc, "line", |n| n.attribute("class") == Some("equality")).len(),
            1
        );
        let t = texts(&doc);
        for label in [
            "Aus bus",
            "Cus <dus>",
            "Oral maxillary KT",
            "Pharyngeal KT",
            "line of equality (y = x)",
            "3 species",
        ] {
            assert!(t.iter().any(|s| s == label), "{label} missing in {t:?}");
        }
        assert!(!t.iter().any(|s| s == "nan"));
        let italic: Vec<&str> = elements(&doc, "text", |n| n.attribute("data-name").is_some())
            .iter()
            .filter(|n| n.attribute("font-style") == Some("italic"))
            .filter_map(|n| n.text())
            .collect();
        assert_eq!(italic, ["Aus bus", "Eus fus"], "Cus <dus> is no taxon");
        labels_keep_clear(&doc);
    }

    #[test]
    fn quantities_on_one_scale_share_a_square_frame() {
        let svg = species_means_svg(&means(), "a", "b", &[], &FigureStyle::default());
        let doc = parse(&svg);
        let frame = elements(&doc, "rect", |n| {
            n.attribute("stroke") == Some("#222") && n.attribute("fill") == Some("none")
        })[0];
        assert!((attr(&frame, "width") - attr(&frame, "height")).abs() < 1.0);
        let eq = elements(&doc, "line", |n| n.attribute("class") == Some("equality"))[0];
        // The diagonal from corner to corner.
        assert!((attr(&eq, "x1") - attr(&frame, "x")).abs() < 0.1);
        assert!((attr(&eq, "x2") - attr(&frame, "x") - attr(&frame, "width")).abs() < 0.1);
        // Far apart: own ranges, no equality line, a note saying so.
        let far = vec![SpeciesMeans {
            species: "A b".into(),
            a_mean: 100.0,
            a_sd: Some(1.0),
            b_mean: 0.5,
            b_sd: Some(0.1),
        }];
        let doc2 = species_means_svg(&far, "a", "b", &[], &FigureStyle::default());
        let doc2 = parse(&doc2);
        assert!(elements(&doc2, "line", |n| n.attribute("class") == Some("equality")).is_empty());
        assert!(
            texts(&doc2)
                .iter()
                .any(|t| t.contains("outside the plotted"))
        );
    }

    /// `n` species spread like a real comparison (a deterministic generator, some clumped).
    fn many(n: usize) -> (Vec<SpeciesMeans>, Vec<DifferencePoint>) {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut u = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut means = Vec::new();
        let mut diffs = Vec::new();
        for i in 0..n {
            let species = format!("Genus{:03} species{i:04}", i / 7);
            let a = 0.6 + 0.3 * u();
            let b = 0.45 + 0.2 * u() + 0.1 * (a - 0.6);
            means.push(SpeciesMeans {
                species: species.clone(),
                a_mean: a,
                a_sd: Some(0.02 + 0.02 * u()),
                b_mean: b,
                b_sd: (i % 9 != 0).then(|| 0.02 + 0.02 * u()),
            });
            let y = a - b;
            diffs.push(DifferencePoint {
                species,
                x: u(),
                y,
                ci: (i % 11 != 0).then(|| (y - 0.05 * u(), y + 0.05 * u())),
            });
        }
        (means, diffs)
    }

    /// Issue 23 item 3 at 150 and 1,000 species, at the default size and at 85 mm: no two
    /// texts overlap and none leaves the canvas, a bounded number of species is named and
    /// every one asked for is, labels keep off markers, and the legend and notes together
    /// are shorter than the plot.
    #[test]
    fn many_species_name_a_few_clearly_and_say_so() {
        use crate::test_support::{outside_canvas, text_boxes};
        let narrow = FigureStyle {
            width: Some(crate::parse_length("85mm").unwrap()),
            height: None,
            font_pt: 7.0,
        };
        for n in [150, 1000] {
            let (means, diffs) = many(n);
            let asked: Vec<String> = [3, n / 2, n - 1]
                .iter()
                .map(|i| means[*i].species.clone())
                .collect();
            for style in [FigureStyle::default(), narrow.clone()] {
                let svgs = [
                    species_means_svg(&means, "Oral KT", "Pharyngeal KT", &asked, &style),
                    difference_svg(
                        &diffs,
                        "Diet breadth",
                        "Oral KT − pharyngeal KT",
                        &lines(),
                        (0.95, "Welch t"),
                        &[],
                        &asked,
                        &style,
                    ),
                ];
                for svg in &svgs {
                    let doc = parse(svg);
                    let what = format!("{n} species, {:?}", style.width);
                    let named: Vec<&str> = elements(&doc, "text", |n| {
                        n.attribute("class") == Some("species-label")
                    })
                    .iter()
                    .filter_map(|n| n.attribute("data-name"))
                    .collect();
                    assert!(
                        named.len() <= MAX_NAMED + asked.len(),
                        "{what}: {}",
                        named.len()
                    );
                    assert!(named.len() >= 4, "{what}: {named:?}");
                    for a in &asked {
                        assert!(named.contains(&a.as_str()), "{what}: {a} not named");
                    }
                    let points = elements(&doc, "circle", |n| {
                        n.attribute("class") == Some("species-mean")
                    });
                    assert_eq!(points.len(), n, "{what}: every species drawn");
                    let t = texts(&doc).join(" ");
                    assert!(t.contains(&format!("{n} species")), "{what}");
                    assert!(
                        t.contains(&format!("Named: {} of {n} species", named.len())),
                        "{what}: {t}"
                    );
                    let boxes = text_boxes(&doc);
                    for (i, (ta, a)) in boxes.iter().enumerate() {
                        for (tb, b) in &boxes[i + 1..] {
                            assert_eq!(
                                overlap(*a, *b),
                                0.0,
                                "{what}: {ta:?} {a:?} on {tb:?} {b:?}"
                            );
                        }
                    }
                    assert!(
                        outside_canvas(&doc).is_empty(),
                        "{what}: {:?}",
                        outside_canvas(&doc)
                    );
                    labels_keep_clear(&doc);
                    // Legend and notes (the key) together are shorter than the plot.
                    let frame = elements(&doc, "rect", |n| {
                        n.attribute("stroke") == Some("#222") && n.attribute("fill") == Some("none")
                    })[0];
                    let height_of = |class: &str| -> f64 {
                        let ys: Vec<(f64, f64)> = boxes_in(&doc, class);
                        ys.iter().map(|b| b.1).fold(0.0, f64::max)
                            - ys.iter().map(|b| b.0).fold(f64::INFINITY, f64::min)
                    };
                    let key = height_of("legend").max(0.0) + height_of("notes").max(0.0);
                    assert!(key <= attr(&frame, "height"), "{what}: key {key} px");
                }
            }
        }
    }

    /// The vertical extents (top, bottom) of the texts inside the groups of `class`.
    fn boxes_in(doc: &roxmltree::Document, class: &str) -> Vec<(f64, f64)> {
        elements(doc, "g", |n| n.attribute("class") == Some(class))
            .iter()
            .flat_map(|g| g.descendants().filter(|d| d.has_tag_name("text")))
            .map(|t| {
                let font: f64 = t
                    .ancestors()
                    .find_map(|a| a.attribute("font-size"))
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(16.0);
                let y = attr(&t, "y");
                (y - font, y + font * 0.25)
            })
            .collect()
    }

    #[test]
    fn difference_lines_differ_and_intervals_are_drawn() {
        let left_out = [LeftOut {
            species: "Dus eus".into(),
            reason: "no diet breadth".into(),
        }];
        let svg = difference_svg(
            &differences(),
            "Diet breadth",
            "Oral KT − pharyngeal KT",
            &lines(),
            (0.95, "Welch t"),
            &left_out,
            &[],
            &FigureStyle::default(),
        );
        let doc = parse(&svg);
        let fits = elements(&doc, "line", |n| n.attribute("class") == Some("fit"));
        assert_eq!(fits.len(), 2);
        let style = |n: &roxmltree::Node| {
            (
                n.attribute("stroke").unwrap().to_owned(),
                n.attribute("stroke-dasharray")
                    .unwrap_or("solid")
                    .to_owned(),
            )
        };
        let (a, b) = (style(&fits[0]), style(&fits[1]));
        assert!(a.0 != b.0 && a.1 != b.1, "{a:?} {b:?}");
        assert_eq!(attr(&fits[1], "data-slope"), 0.5);
        // Two species with an interval (bar and two caps), one without and a note.
        let ci = elements(&doc, "line", |n| n.attribute("data-bar") == Some("ci"));
        assert_eq!(ci.len(), 6);
        assert_eq!(attr(&ci[0], "data-low"), 0.1);
        let t = texts(&doc);
        for label in [
            "OLS",
            "PGLS (BM)",
            "Aus bus",
            "Bus cus",
            "Cus dus",
            "Diet breadth",
            "species difference, 95 % Welch t CI",
        ] {
            assert!(t.iter().any(|s| s == label), "{label} missing in {t:?}");
        }
        assert!(t.iter().any(|s| s.starts_with("No interval for 1 species")));
        assert!(
            t.iter()
                .any(|s| s.contains("Left out: Dus eus (no diet breadth).")),
            "{t:?}"
        );
        labels_keep_clear(&doc);
        let empty = difference_svg(
            &[],
            "x",
            "y",
            &[],
            (0.95, "t"),
            &[],
            &[],
            &FigureStyle::default(),
        );
        assert!(texts(&parse(&empty)).contains(&"no values to plot".to_owned()));
    }

    #[test]
    fn labels_keep_off_bars_and_lines() {
        let svg = difference_svg(
            &differences(),
            "x",
            "y",
            &lines(),
            (0.95, "t"),
            &[],
            &[],
            &FigureStyle::default(),
        );
        let doc = parse(&svg);
        let segments: Vec<Line> = elements(&doc, "line", |n| {
            matches!(
                n.attribute("class"),
                Some("fit" | "bar" | "zero" | "leader")
            )
        })
        .iter()
        .map(|n| {
            (
                (attr(n, "x1"), attr(n, "y1")),
                (attr(n, "x2"), attr(n, "y2")),
            )
        })
        .collect();
        for b in label_boxes(&doc) {
            let inner = (b.0 + 0.5, b.1 + 0.5, b.2 - 0.5, b.3 - 0.5);
            for s in &segments {
                assert!(!crate::labels::crosses(*s, inner), "{b:?} {s:?}");
            }
        }
    }

    #[test]
    fn size_and_font_follow_the_style() {
        let style = FigureStyle {
            width: Some(crate::parse_length("85mm").unwrap()),
            height: None,
            font_pt: 7.0,
        };
        for svg in [
            species_means_svg(&means(), "a", "b", &[], &style),
            difference_svg(
                &differences(),
                "x",
                "y",
                &lines(),
                (0.95, "t"),
                &[],
                &[],
                &style,
            ),
        ] {
            let doc = parse(&svg);
            assert_eq!(doc.root_element().attribute("width"), Some("85mm"));
            labels_keep_clear(&doc);
        }
    }

    #[test]
    fn odd_values_never_panic() {
        let odd = vec![
            SpeciesMeans {
                species: "A b".into(),
                a_mean: f64::MAX,
                a_sd: Some(f64::INFINITY),
                b_mean: -f64::MAX,
                b_sd: None,
            },
            SpeciesMeans {
                species: "C d".into(),
                a_mean: 1.0,
                a_sd: Some(f64::NAN),
                b_mean: 1.0,
                b_sd: Some(0.0),
            },
        ];
        let svg = species_means_svg(&odd, "a", "b", &[], &FigureStyle::default());
        parse(&svg);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let one = vec![DifferencePoint {
            species: "A b".into(),
            x: 1.0,
            y: 1.0,
            ci: Some((f64::NAN, 2.0)),
        }];
        let steep = vec![FittedLine {
            label: "OLS".into(),
            intercept: f64::MAX,
            slope: f64::MAX,
        }];
        let svg = difference_svg(
            &one,
            "x",
            "y",
            &steep,
            (f64::NAN, "t"),
            &[],
            &[],
            &FigureStyle::default(),
        );
        parse(&svg);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let empty = species_means_svg(&[], "a", "b", &[], &FigureStyle::default());
        assert!(texts(&parse(&empty)).contains(&"no values to plot".to_owned()));
    }
}
