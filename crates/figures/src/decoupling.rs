//! The decoupling figures: species mean of one quantity against the other with ± SD bars
//! and the line of equality, and the per-species difference against a covariate with its
//! confidence interval and the fitted OLS and PGLS lines.
//!
//! Both are hand-drawn on [`Axes`] in the figures' style. Species names stand beside their
//! points, each at the nearest spot that covers no marker, bar, line or other name
//! ([`place`]); when one name finds no such spot, every point is numbered instead and a key
//! under the figure names the species. Taxa are set in italics.

use super::chart::{
    Axes, Swatch, draw_headings, draw_marker, extent, legend_rows, padded, y_tick_width,
};
use super::labels::{Line, Obstacles, Placement, Rect, cost, crosses, place, text_box};
use super::style::{
    DASHES, FigureStyle, Marker, SERIES_COLOURS, is_taxon, lower_first, pick, text_width, wrap_runs,
};
use super::svg::{SvgDoc, drawable, message_svg, num, plain};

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
    let subtitle_y = title_y + title_lines.len() as f64 * f * 1.45;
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
    let notes_h = note_lines.len() as f64 * note_font * 1.3;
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

/// A species label: its text (the name, or its number when names do not fit), the species
/// and where it goes.
struct Label {
    text: String,
    species: String,
    at: Placement,
    /// A thin line from the point to a name set further off.
    leader: Option<Line>,
}

/// Leaders keep at least this angle (20°) from horizontal and vertical.
const LEADER_MIN_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Whether two segments cross (touching ends do not count).
fn segments_cross((p, q): Line, (a, b): Line) -> bool {
    let side = |o: (f64, f64), u: (f64, f64), v: (f64, f64)| {
        (u.0 - o.0) * (v.1 - o.1) - (u.1 - o.1) * (v.0 - o.0)
    };
    let (d1, d2) = (side(a, b, p), side(a, b, q));
    let (d3, d4) = (side(p, q, a), side(p, q, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Distances (px, scaled with the font) of the spots further off, reached by a leader.
const LEADER_RINGS: &[f64] = &[30.0, 42.0, 56.0, 72.0, 90.0, 112.0, 140.0];

/// A clear spot further from point `i` at `at` than [`place`] looks, in 16 directions, with
/// a leader from the marker's edge (radius `r`) to the box. The leader crosses no marker or
/// label, keeps off the horizontal and vertical (the point's own bars) and runs along no
/// drawn line; of the spots left the nearest with the fewest crossed lines wins.
fn place_far(
    i: usize,
    at: (f64, f64),
    (w, h): (f64, f64),
    r: f64,
    bounds: Rect,
    obstacles: &Obstacles,
) -> Option<(Placement, Rect, Line)> {
    let scale = h / 11.0;
    let mut best: Option<(f64, Placement, Rect, Line)> = None;
    for (ring_no, ring) in LEADER_RINGS.iter().enumerate() {
        for k in 0..16 {
            let a = k as f64 * std::f64::consts::PI / 8.0 + std::f64::consts::PI / 4.0;
            let (dx, dy) = (a.cos(), -a.sin());
            let cx = at.0 + dx * (ring * scale + w / 2.0);
            let cy = at.1 + dy * (ring * scale + h / 2.0);
            let (x, y) = (cx, cy + 0.375 * h);
            let b = text_box(x, y, "middle", w, h);
            if cost(b, bounds, obstacles) > 0.0 {
                continue;
            }
            // The leader points at the box's centre and ends on its edge.
            let centre = ((b.0 + b.2) / 2.0, (b.1 + b.3) / 2.0);
            let (gx, gy) = (centre.0 - at.0, centre.1 - at.1);
            let s = ((b.2 - b.0) / 2.0 / gx.abs()).min((b.3 - b.1) / 2.0 / gy.abs());
            let end = (centre.0 - gx * s, centre.1 - gy * s);
            let (ex, ey) = (end.0 - at.0, end.1 - at.1);
            let len = ex.hypot(ey);
            if len <= r + 2.0 {
                continue;
            }
            let off_axis = ey.atan2(ex).abs() % std::f64::consts::FRAC_PI_2;
            if !(LEADER_MIN_ANGLE..=std::f64::consts::FRAC_PI_2 - LEADER_MIN_ANGLE)
                .contains(&off_axis)
            {
                continue;
            }
            let leader = (
                (at.0 + ex / len * (r + 1.0), at.1 + ey / len * (r + 1.0)),
                end,
            );
            // Its own marker (box i) is where it starts.
            let on_box = obstacles.boxes.iter().enumerate().any(|(j, o)| {
                j != i && crosses(leader, (o.0 + 0.5, o.1 + 0.5, o.2 - 0.5, o.3 - 0.5))
            });
            if on_box || obstacles.lines.iter().any(|l| runs_along(leader, *l)) {
                continue;
            }
            let crossed = obstacles
                .lines
                .iter()
                .filter(|l| segments_cross(leader, **l))
                .count();
            let score = ring_no as f64 + 3.0 * crossed as f64;
            if best.as_ref().is_none_or(|(s, ..)| score < *s) {
                let placement = Placement {
                    x,
                    y,
                    anchor: "middle",
                };
                best = Some((score, placement, b, leader));
            }
        }
    }
    best.map(|(_, p, b, l)| (p, b, l))
}

/// Whether leader `a` runs along line `b`: within 15° of parallel and within 3 px of it.
fn runs_along(a: Line, b: Line) -> bool {
    let dir = |((x0, y0), (x1, y1)): Line| (y1 - y0).atan2(x1 - x0);
    let mut angle = (dir(a) - dir(b)).abs() % std::f64::consts::PI;
    angle = angle.min(std::f64::consts::PI - angle);
    angle < 15f64.to_radians() && segment_distance(a, b) < 3.0
}

/// The shortest distance between two segments.
fn segment_distance(a: Line, b: Line) -> f64 {
    if segments_cross(a, b) {
        return 0.0;
    }
    let to_segment = |p: (f64, f64), ((x0, y0), (x1, y1)): Line| {
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((p.0 - x0) * dx + (p.1 - y0) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p.0 - x0 - t * dx).hypot(p.1 - y0 - t * dy)
    };
    [
        to_segment(a.0, b),
        to_segment(a.1, b),
        to_segment(b.0, a),
        to_segment(b.1, a),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

/// Label font relative to the body text.
const LABEL_EM: f64 = 0.9;

/// Places a label beside every point (`(species, pixel)`), clear of the markers (radius `r`),
/// the `lines` and each other; numbers instead of names when `numbered`. Returns the labels
/// and whether each found a clear spot.
fn place_labels(
    axes: &Axes,
    points: &[(String, (f64, f64))],
    r: f64,
    lines: Vec<Line>,
    font: f64,
    numbered: bool,
) -> (Vec<Label>, bool) {
    let pad = r + 1.5;
    let boxes = points
        .iter()
        .map(|(_, (x, y))| (x - pad, y - pad, x + pad, y + pad))
        .collect();
    let mut obstacles = Obstacles { boxes, lines };
    let mut clear = true;
    let labels = points
        .iter()
        .enumerate()
        .map(|(i, (species, at))| {
            let text = if numbered {
                (i + 1).to_string()
            } else {
                plain(species)
            };
            let size = (text_width(&text, font), font);
            let (mut placement, mut b, ok) = place(*at, size, axes.frame, &obstacles);
            let mut leader = None;
            if !ok {
                match place_far(i, *at, size, r, axes.frame, &obstacles) {
                    Some((p, far, line)) => {
                        (placement, b, leader) = (p, far, Some(line));
                        obstacles.lines.push(line);
                    }
                    None => clear = false,
                }
            }
            obstacles.boxes.push(b);
            Label {
                text,
                species: plain(species),
                at: placement,
                leader,
            }
        })
        .collect();
    (labels, clear)
}

/// The key of numbered labels, "Species: 1 Aus bus · 2 Cus dus" (species in italics), as
/// lines of at most `width` px at `font` that never split a number from its name.
fn number_key(points: &[(String, (f64, f64))], width: f64, font: f64) -> Vec<Runs> {
    let mut lines: Vec<Runs> = Vec::new();
    let mut line: Runs = vec![("Species:".to_owned(), false)];
    let mut used = text_width("Species:", font);
    for (i, (species, _)) in points.iter().enumerate() {
        let name = plain(species);
        let w = text_width(&format!(" · {} {name}", i + 1), font);
        if used + w > width && line.len() > 1 {
            lines.push(std::mem::take(&mut line));
            used = 0.0;
        }
        // The separator ends a line's items, never starts a line.
        let number = match (i, line.is_empty()) {
            (0, _) | (_, true) => (i + 1).to_string(),
            _ => format!("· {}", i + 1),
        };
        let lead = if line.is_empty() { "" } else { " " };
        line.push((format!("{lead}{number} "), false));
        line.push((name.clone(), is_taxon(&name)));
        used += w;
    }
    lines.push(line);
    lines
}

fn draw_labels(doc: &mut SvgDoc, labels: &[Label], font: f64) {
    doc.open_group(&[
        ("class", "leaders"),
        ("stroke", "#888"),
        ("stroke-width", "0.8"),
    ]);
    for l in labels {
        if let Some((from, to)) = l.leader {
            doc.line(from, to, &[("class", "leader"), ("data-name", &l.species)]);
        }
    }
    doc.close_group();
    // A white halo keeps names readable over grid and bars.
    doc.open_group(&[
        ("class", "species-labels"),
        ("font-size", &num(font)),
        ("fill", "#111"),
        ("stroke", "white"),
        ("stroke-width", "3"),
        ("stroke-linejoin", "round"),
        ("paint-order", "stroke"),
    ]);
    for l in labels {
        let mut attrs = vec![
            ("data-name", l.species.as_str()),
            ("text-anchor", l.at.anchor),
            ("class", "species-label"),
        ];
        if l.text == l.species && is_taxon(&l.species) {
            attrs.push(("font-style", "italic"));
        }
        doc.text((l.at.x, l.at.y), &l.text, &attrs);
    }
    doc.close_group();
}

/// Places the labels on the page; when a name finds no clear spot, numbers the points,
/// adds the key to the notes and lays the page out again.
fn labelled<'a>(
    mut page: Page<'a>,
    style: &FigureStyle,
    points: &[(f64, f64)],
    names: &[&str],
    lines: impl Fn(&Axes) -> Vec<Line>,
) -> (Page<'a>, Layout, Vec<Label>) {
    let lay = layout(&page, style);
    let font = lay.font * LABEL_EM;
    let r = marker_radius(lay.font);
    let at = |axes: &Axes| -> Vec<(String, (f64, f64))> {
        names
            .iter()
            .zip(points)
            .map(|(n, p)| ((*n).to_owned(), axes.px(*p)))
            .collect()
    };
    let pts = at(&lay.axes);
    let (labels, clear) = place_labels(&lay.axes, &pts, r, lines(&lay.axes), font, false);
    if clear {
        return (page, lay, labels);
    }
    let width = style.width_px(NATURAL_WIDTH) - 2.0 * lay.margin;
    page.notes.extend(number_key(&pts, width, lay.font * 0.85));
    let lay = layout(&page, style);
    let pts = at(&lay.axes);
    let (labels, _) = place_labels(&lay.axes, &pts, r, lines(&lay.axes), font, true);
    (page, lay, labels)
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
pub fn species_means_svg(
    points: &[SpeciesMeans],
    a_label: &str,
    b_label: &str,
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
    };
    let centres: Vec<(f64, f64)> = pts.iter().map(|p| (p.a_mean, p.b_mean)).collect();
    let names: Vec<&str> = pts.iter().map(|p| p.species.as_str()).collect();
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
    let obstacles = |axes: &Axes| -> Vec<Line> {
        let mut lines: Vec<Line> = bars_of(axes, cap)
            .into_iter()
            .flat_map(|(_, _, l)| l)
            .collect();
        if equality {
            lines.push(equality_px(axes));
        }
        lines
    };
    let (page, lay, labels) = labelled(page, style, &centres, &names, obstacles);
    let mut doc = draw_page(&lay, &page, style);
    let axes = &lay.axes;
    if equality {
        let (p, q) = equality_px(axes);
        doc.line(
            p,
            q,
            &[
                ("stroke", REFERENCE_INK),
                ("stroke-width", "1.2"),
                ("stroke-dasharray", EQUALITY_DASH),
                ("class", "equality"),
            ],
        );
    }
    let bars = bars_of(axes, cap);
    let r = marker_radius(lay.font);
    for (i, p) in pts.iter().enumerate() {
        let name = plain(&p.species);
        doc.open_group(&[("class", "species"), ("data-species", &name)]);
        for (_, axis, lines) in bars.iter().filter(|(k, _, _)| *k == i) {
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
    draw_labels(&mut doc, &labels, lay.font * LABEL_EM);
    doc.finish()
}

/// The difference (a − b) of each species against a covariate, with confidence intervals
/// (at a level such as 0.95, made by a method such as "Welch t") as vertical bars, the fitted
/// lines (each its own colour and dash) and the line of no difference; species without
/// finite values are left out.
pub fn difference_svg(
    points: &[DifferencePoint],
    x_label: &str,
    y_label: &str,
    lines: &[FittedLine],
    (ci_level, ci_method): (f64, &str),
    left_out: &[LeftOut],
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
    };
    let centres: Vec<(f64, f64)> = pts.iter().map(|p| (p.x, p.y)).collect();
    let names: Vec<&str> = pts.iter().map(|p| p.species.as_str()).collect();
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
    let obstacles = |axes: &Axes| -> Vec<Line> {
        let mut out: Vec<Line> = ci_bars(axes).into_iter().flat_map(|(_, l)| l).collect();
        out.extend(fits.iter().map(|l| fit_px(axes, l)));
        if zero {
            out.push(zero_px(axes));
        }
        out
    };
    let (page, lay, labels) = labelled(page, style, &centres, &names, obstacles);
    let mut doc = draw_page(&lay, &page, style);
    let axes = &lay.axes;
    if zero {
        let (p, q) = zero_px(axes);
        doc.line(
            p,
            q,
            &[
                ("stroke", REFERENCE_INK),
                ("stroke-width", "1.2"),
                ("stroke-dasharray", ZERO_DASH),
                ("class", "zero"),
            ],
        );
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
    let bars = ci_bars(axes);
    let r = marker_radius(lay.font);
    for (i, p) in pts.iter().enumerate() {
        let name = plain(&p.species);
        doc.open_group(&[("class", "species"), ("data-species", &name)]);
        if let (Some((_, lines)), Some((lo, hi))) = (bars.iter().find(|(k, _)| *k == i), ci(p)) {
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
    draw_labels(&mut doc, &labels, lay.font * LABEL_EM);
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
        let svg = species_means_svg(&means(), "a", "b", &FigureStyle::default());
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
        let doc2 = species_means_svg(&far, "a", "b", &FigureStyle::default());
        let doc2 = parse(&doc2);
        assert!(elements(&doc2, "line", |n| n.attribute("class") == Some("equality")).is_empty());
        assert!(
            texts(&doc2)
                .iter()
                .any(|t| t.contains("outside the plotted"))
        );
    }

    #[test]
    fn crowded_names_fall_back_to_numbers_with_a_key() {
        let mut crowd: Vec<SpeciesMeans> = (0..30)
            .map(|i| SpeciesMeans {
                species: format!("Genus species{}", "x".repeat(i % 5)),
                a_mean: 0.5 + (i % 3) as f64 * 1e-4,
                a_sd: None,
                b_mean: 0.5 + (i / 3) as f64 * 1e-4,
                b_sd: None,
            })
            .collect();
        crowd.push(SpeciesMeans {
            species: "Far away".into(),
            a_mean: 1.0,
            a_sd: None,
            b_mean: 1.0,
            b_sd: None,
        });
        let svg = species_means_svg(&crowd, "a", "b", &FigureStyle::default());
        let doc = parse(&svg);
        let labels: Vec<&str> = elements(&doc, "text", |n| n.attribute("data-name").is_some())
            .iter()
            .filter_map(|n| n.text())
            .collect();
        assert_eq!(labels.len(), 31);
        assert!(
            labels.iter().all(|l| l.parse::<usize>().is_ok()),
            "{labels:?}"
        );
        let notes = texts(&doc).join(" ");
        assert!(
            notes.contains("Species: 1 Genus species · 2 Genus speciesx"),
            "{notes}"
        );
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
    fn segments_cross_only_when_they_do() {
        assert!(runs_along(
            ((0.0, 0.0), (10.0, 1.0)),
            ((0.0, 1.0), (10.0, 1.0))
        ));
        assert!(!runs_along(
            ((0.0, 0.0), (10.0, 10.0)),
            ((0.0, 5.0), (10.0, 5.0))
        ));
        assert!(!runs_along(
            ((0.0, 0.0), (10.0, 0.0)),
            ((0.0, 9.0), (10.0, 9.0))
        ));
        assert!(segments_cross(
            ((0.0, 0.0), (2.0, 2.0)),
            ((0.0, 2.0), (2.0, 0.0))
        ));
        assert!(!segments_cross(
            ((0.0, 0.0), (1.0, 1.0)),
            ((2.0, 0.0), (2.0, 2.0))
        ));
        assert!(!segments_cross(
            ((0.0, 0.0), (1.0, 0.0)),
            ((1.0, 0.0), (1.0, 1.0))
        ));
    }

    #[test]
    fn size_and_font_follow_the_style() {
        let style = FigureStyle {
            width: Some(crate::parse_length("85mm").unwrap()),
            height: None,
            font_pt: 7.0,
        };
        for svg in [
            species_means_svg(&means(), "a", "b", &style),
            difference_svg(&differences(), "x", "y", &lines(), (0.95, "t"), &[], &style),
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
        let svg = species_means_svg(&odd, "a", "b", &FigureStyle::default());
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
            &FigureStyle::default(),
        );
        parse(&svg);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let empty = species_means_svg(&[], "a", "b", &FigureStyle::default());
        assert!(texts(&parse(&empty)).contains(&"no values to plot".to_owned()));
    }
}
