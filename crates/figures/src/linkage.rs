//! The linkage drawing (the paper's Figures 3B and 4): links, muscles, joints and numbered
//! landmarks at the start of the motion, with the end of the motion overlaid faded, on
//! equal-aspect axes in the specimen's units.
//!
//! Every link and muscle has its own colour (Okabe-Ito, fixed links in greys) and its own dash
//! pattern, so they stay apart in greyscale print and for colour-blind readers; bones are
//! thick, muscles thin. Point labels keep clear of each other, of the markers and of every
//! drawn line; when that is not possible with "number name" labels, every point is labelled
//! by its number alone and the legend keys the numbers to names.
//!
//! Hand-written SVG rather than plotters: dash patterns, opacity and per-element metadata
//! (`data-*` attributes that the tests read) are direct here, and the layout needs the same
//! scale on both axes.

use linkage_core::geometry::Point;
use linkage_core::report::{Drawing, DrawnPoint, Frame, Report, Segment, SegmentKind};

use super::chart::TITLE_PITCH;
use super::labels::{Line, Obstacles, Placement, Rect, place};
use super::style::{
    DASHES, FIXED_COLOURS, FigureStyle, SERIES_COLOURS, pick, text_width, wrap_runs,
};
use super::svg::{SvgDoc, drawable, num};
use super::ticks::{finer, label_step, nice_step, on_step, tick_label, ticks};

/// Longest side of the data, in pixels, at the natural size.
const DATA_PX: f64 = 560.0;
/// Final-position labels closer than this to the initial one are left out (fixed joints).
const SAME_PLACE_PX: f64 = 6.0;
/// Opacity of the end-of-motion frame.
const END_OPACITY: &str = "0.4";

/// Draws the report's linkage at the start and the end of its motion.
///
/// `title` heads the figure after the `species` (in italics when it is a taxon name), and
/// `units` (`"mm"`, `"px"`) labels the axes; `style` sets the
/// width (the height follows from the equal aspect unless given too) and the font. Returns
/// `None` when the report has no drawing; a drawing with nothing finite in it still gives an
/// (empty) figure. Non-finite coordinates are skipped, never drawn.
pub fn linkage_svg(
    report: &Report,
    title: &str,
    species: Option<&str>,
    units: &str,
    style: &FigureStyle,
) -> Option<String> {
    linkage_svg_mapped(report, (title, species), units, style, &[])
}

/// [`linkage_svg`] of a specimen read through a landmark map: `file_landmarks` pairs each
/// mechanism landmark (its name, or its number in the mechanism's table, as the map writes
/// it) with the file's landmark (its number, or its own name). Each mapped point is labelled
/// by the file's landmark with jawlink's role beside it ("12 (quadrate_articular)",
/// "LJtip (lower_jaw_tip)"), so the drawing reads against the lab's own scheme; where the
/// labels fall back to short ones, the file's numbers ("12", "12'"), keyed to the same text.
pub fn linkage_svg_mapped(
    report: &Report,
    (title, species): (&str, Option<&str>),
    units: &str,
    style: &FigureStyle,
    file_landmarks: &[(String, String)],
) -> Option<String> {
    let drawing = report.drawing.as_ref()?;
    if file_landmarks.is_empty() {
        return Some(draw(drawing, (title, species), units, style));
    }
    let mut mapped = drawing.clone();
    for p in mapped
        .initial
        .points
        .iter_mut()
        .chain(mapped.last.points.iter_mut())
    {
        relabel(p, file_landmarks);
    }
    Some(draw(&mapped, (title, species), units, style))
}

/// A point labelled by the file's landmark: a number becomes the point's number and the
/// role its name in parentheses; a name goes first, the role after it.
fn relabel(p: &mut DrawnPoint, file_landmarks: &[(String, String)]) {
    let own = p.number.map(|n| n.to_string());
    let Some((_, file)) = file_landmarks.iter().find(|(mechanism, _)| {
        let m = mechanism.trim();
        m == p.name.as_ref() || own.as_deref() == Some(m)
    }) else {
        return;
    };
    let file = file.trim();
    let role = p.name.to_string();
    match file.parse::<u32>() {
        Ok(n) => {
            p.number = Some(n);
            p.name = format!("({role})").into();
        }
        Err(_) => {
            p.number = None;
            p.name = format!("{file} ({role})").into();
        }
    }
}

/// One link or muscle as the legend and the lines draw it.
#[derive(Debug, Clone)]
struct Entry {
    kind: SegmentKind,
    label: String,
    colour: &'static str,
    dash: Option<&'static str>,
}

/// The least frame height in tick-label heights: three labels at most twice their least
/// spacing (1.3 label heights) apart fit in any window this tall.
const MIN_FRAME_TICK_ROWS: f64 = 8.0;

/// Pixel layout: where the data goes and how big everything is.
struct Layout {
    scale: f64,
    x_min: f64,
    y_max: f64,
    frame: (f64, f64, f64, f64),
    width: f64,
    height: f64,
    font: f64,
    /// Space between the data and the axes frame, left and right.
    pad: f64,
    /// Space between the data and the axes frame, top and bottom: `pad`, or more for a flat
    /// linkage, so that the y axis has room for three tick labels.
    pad_y: f64,
    /// Top left of the legend, and whether it stands under the frame (a narrow figure).
    legend_at: (f64, f64),
    legend_below: bool,
}

/// What the layout needs to know besides the drawing.
struct Needs<'a> {
    /// The legend's blocks.
    legend: &'a [Vec<Item>],
    /// Label room right of the data (the longest label).
    label_px: f64,
    /// Lines of the title.
    title_lines: usize,
}

impl Layout {
    fn new(drawing: &Drawing, style: &FigureStyle, needs: &Needs) -> Self {
        let f = style.font_px();
        let pad = (f * 1.6).max(12.0);
        let (x_min, x_max, y_min, y_max) = bounds(drawing).unwrap_or((0.0, 1.0, 0.0, 1.0));
        let (w, h) = (x_max - x_min, y_max - y_min);
        // A single point or a straight line still gets a visible extent.
        let longest = w.max(h);
        // Subnormal extents would make the scale infinite.
        let longest = if longest.is_normal() { longest } else { 1.0 };
        let (w, h) = (w.max(longest * 0.05), h.max(longest * 0.05));
        let label_px = needs.label_px;
        let margin = f * 0.9;
        let left = margin + f * 1.3 + f * 0.9 * 3.0 + 11.0;
        let top = margin + f * 1.2 + needs.title_lines as f64 * f * TITLE_PITCH;
        let bottom = 4.0 + f * 0.9 * 1.05 + f * 1.9 + margin;
        let (legend_w, legend_h) = legend_size(needs.legend, f, None);
        let beside_w = left + 2.0 * pad + label_px + f * 1.5 + legend_w + margin;
        let natural = DATA_PX / longest;
        let by_width = style.width.as_ref().map(|wd| (wd.px - beside_w) / w);
        // Too narrow for a legend beside the frame: put it under the frame, in columns.
        let below = by_width.is_some_and(|s| s * w < legend_w * 1.2);
        let (legend_w, legend_h, by_width) = if below {
            let avail = style.width.as_ref().map_or(0.0, |wd| wd.px) - left - margin;
            let (lw, lh) = legend_size(needs.legend, f, Some(avail));
            let data_w = avail - 2.0 * pad - label_px;
            (lw, lh, Some(data_w / w))
        } else {
            (legend_w, legend_h, by_width)
        };
        let extra_h = if below { legend_h + f } else { 0.0 };
        let by_height = style
            .height
            .as_ref()
            .map(|ht| (ht.px - top - bottom - 2.0 * pad - extra_h) / h);
        let scale = match (by_width, by_height) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => natural,
        };
        let scale = if scale.is_finite() && scale > 0.0 {
            scale.max(natural * 0.05)
        } else {
            natural
        };
        let frame_w = (x_max - x_min).max(0.0) * scale + 2.0 * pad + label_px;
        // A flat linkage still gets a frame tall enough for three y tick labels.
        let data_h = (y_max - y_min).max(0.0) * scale;
        let frame_h = (data_h + 2.0 * pad).max(MIN_FRAME_TICK_ROWS * f * 0.9);
        let pad_y = (frame_h - data_h) / 2.0;
        let frame = (left, top, frame_w, frame_h);
        let (legend_at, width, height) = if below {
            let at = (left, top + frame_h + bottom);
            let width = (left + frame_w + margin).max(left + legend_w + margin);
            (at, width, at.1 + legend_h + margin)
        } else {
            let at = (left + frame_w + f * 1.5, top);
            let width = at.0 + legend_w + margin;
            (
                at,
                width,
                (top + frame_h + bottom).max(top + legend_h + margin),
            )
        };
        let width = style.width.as_ref().map_or(width, |wd| wd.px.max(width));
        let height = style.height.as_ref().map_or(height, |ht| ht.px.max(height));
        Self {
            scale,
            x_min,
            y_max,
            frame,
            width,
            height,
            font: f,
            pad,
            pad_y,
            legend_at,
            legend_below: below,
        }
    }

    /// Specimen coordinates (y up) to pixels (y down).
    fn px(&self, p: Point) -> (f64, f64) {
        let (fx, fy, _, _) = self.frame;
        (
            fx + self.pad + (p.x - self.x_min) * self.scale,
            fy + self.pad_y + (self.y_max - p.y) * self.scale,
        )
    }

    /// The specimen-coordinate rectangle the frame covers: `(x_lo, x_hi, y_lo, y_hi)`.
    fn data_window(&self) -> (f64, f64, f64, f64) {
        let (_, _, fw, fh) = self.frame;
        let x_lo = self.x_min - self.pad / self.scale;
        let y_hi = self.y_max + self.pad_y / self.scale;
        (x_lo, x_lo + fw / self.scale, y_hi - fh / self.scale, y_hi)
    }
}

fn finite(p: &Point) -> bool {
    drawable(p.x) && drawable(p.y)
}

/// Every finite coordinate of both frames.
fn all_points(drawing: &Drawing) -> impl Iterator<Item = Point> + '_ {
    [&drawing.initial, &drawing.last].into_iter().flat_map(|f| {
        f.segments
            .iter()
            .flat_map(|s| [s.from, s.to])
            .chain(f.points.iter().map(|p| p.at))
            .filter(finite)
    })
}

fn bounds(drawing: &Drawing) -> Option<(f64, f64, f64, f64)> {
    all_points(drawing).fold(None, |acc, p| {
        let (a, b, c, d) = acc.unwrap_or((p.x, p.x, p.y, p.y));
        Some((a.min(p.x), b.max(p.x), c.min(p.y), d.max(p.y)))
    })
}

fn point_label(p: &DrawnPoint) -> String {
    match p.number {
        Some(n) => format!("{n} {}", p.name),
        None => p.name.to_string(),
    }
}

/// The short label of a point: its number, else a letter from `letters` (the key's tags for
/// unnumbered points such as the LE insertion midpoint), else its name.
fn point_number(p: &DrawnPoint, letters: &[(String, String)]) -> String {
    match p.number {
        Some(n) => n.to_string(),
        None => letters
            .iter()
            .find(|(_, name)| name == p.name.as_ref())
            .map_or_else(|| p.name.to_string(), |(tag, _)| tag.clone()),
    }
}

/// The widest point label, full ("3 eb4_pb3_joint") or short ("12'").
fn longest_label(drawing: &Drawing, font: f64, key: Option<&[(String, String)]>) -> f64 {
    drawing
        .initial
        .points
        .iter()
        .chain(&drawing.last.points)
        .map(|p| match key {
            None => text_width(&point_label(p), font),
            Some(k) => text_width(&format!("{}'", point_number(p, k)), font),
        })
        .fold(0.0, f64::max)
}

/// One legend entry per distinct (kind, label), in drawing order, each with its own colour
/// and dash pattern: bones first take the solid and long-dash patterns, then muscles, then
/// the fixed links, so no two entries share either.
fn legend_entries(drawing: &Drawing) -> Vec<Entry> {
    let mut seen: Vec<(SegmentKind, String)> = Vec::new();
    for s in drawing
        .initial
        .segments
        .iter()
        .chain(&drawing.last.segments)
    {
        if !seen.iter().any(|(k, l)| *k == s.kind && *l == s.label) {
            seen.push((s.kind, s.label.to_string()));
        }
    }
    let rank = |k: SegmentKind| match k {
        SegmentKind::Bone => 0,
        SegmentKind::Muscle => 1,
        SegmentKind::Fixed => 2,
    };
    let mut order: Vec<usize> = (0..seen.len()).collect();
    order.sort_by_key(|&i| rank(seen[i].0));
    let mut style: Vec<(&'static str, Option<&'static str>)> = vec![("#000000", None); seen.len()];
    let (mut fixed, mut coloured) = (0, 0);
    for (dash_index, &i) in order.iter().enumerate() {
        let colour = if seen[i].0 == SegmentKind::Fixed {
            fixed += 1;
            pick(FIXED_COLOURS, fixed - 1, "#000000")
        } else {
            coloured += 1;
            pick(SERIES_COLOURS, coloured - 1, "#0072B2")
        };
        style[i] = (colour, pick(DASHES, dash_index, None));
    }
    seen.into_iter()
        .zip(style)
        .map(|((kind, label), (colour, dash))| Entry {
            kind,
            label,
            colour,
            dash,
        })
        .collect()
}

fn kind_name(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Fixed => "fixed",
        SegmentKind::Bone => "bone",
        SegmentKind::Muscle => "muscle",
    }
}

/// Stroke width of a segment kind: fixed links thickest, muscles thin.
fn stroke_width(kind: SegmentKind) -> f64 {
    match kind {
        SegmentKind::Fixed => 4.0,
        SegmentKind::Bone => 3.0,
        SegmentKind::Muscle => 1.8,
    }
}

fn draw(
    drawing: &Drawing,
    (title, species): (&str, Option<&str>),
    units: &str,
    style: &FigureStyle,
) -> String {
    let legend = legend_entries(drawing);
    let f = style.font_px();
    let shown = Shown::of(drawing);
    let species = species.map(str::trim).filter(|s| !s.is_empty());
    let species_run = species.map(|sp| format!("{sp}:"));
    let mut runs: Vec<(&str, bool)> = Vec::new();
    if let (Some(sp), Some(run)) = (species, species_run.as_deref()) {
        runs.push((run, super::style::is_taxon(sp)));
    }
    runs.push((title, false));
    // Full labels first; numbers and a key when they do not all fit clear.
    let layout_for = |key: Option<&[(String, String)]>, title_lines: usize| {
        let blocks = legend_items(&legend, shown, key.unwrap_or(&[]));
        let needs = Needs {
            legend: &blocks,
            label_px: longest_label(drawing, f * 0.9, key) + 12.0,
            title_lines,
        };
        Layout::new(drawing, style, &needs)
    };
    let fitted = |key: Option<&[(String, String)]>| {
        let first = layout_for(key, 1);
        let lines = wrap_runs(&runs, first.width - 2.0 * f * 0.9, f * 1.2);
        if lines.len() > 1 {
            (layout_for(key, lines.len()), lines)
        } else {
            (first, lines)
        }
    };
    let (layout, title_lines) = fitted(None);
    let (labels, clear) = place_labels(&layout, drawing, None);
    let key = if clear {
        Vec::new()
    } else {
        number_key(drawing)
    };
    let (layout, title_lines, labels) = if clear {
        (layout, title_lines, labels)
    } else {
        let (layout, title_lines) = fitted(Some(&key));
        let (labels, _) = place_labels(&layout, drawing, Some(&key));
        (layout, title_lines, labels)
    };
    let (initial_labels, last_labels): (Vec<Label>, Vec<Label>) =
        labels.into_iter().partition(|l| !l.last);
    let (size_w, size_h) = style.size_attrs(layout.width, layout.height);
    let mut doc = SvgDoc::sized(layout.width, layout.height, (&size_w, &size_h));
    let mut y = f * 0.9 + f * 1.2;
    for line in &title_lines {
        let line_runs: Vec<(&str, bool)> = line.iter().map(|(t, i)| (t.as_str(), *i)).collect();
        doc.text_runs(
            (layout.width / 2.0, y),
            &line_runs,
            &[
                ("text-anchor", "middle"),
                ("font-size", &num(f * 1.2)),
                ("class", "title"),
            ],
        );
        y += f * TITLE_PITCH;
    }
    draw_axes(&mut doc, &layout, units);
    draw_frame(&mut doc, &layout, &legend, &drawing.last, true);
    draw_frame(&mut doc, &layout, &legend, &drawing.initial, false);
    // Labels go over both frames, so the end-of-motion ones are not hidden under bones.
    draw_labels(&mut doc, &last_labels, "labels last", "#6a6a6a", f * 0.9);
    draw_labels(&mut doc, &initial_labels, "labels initial", "#111", f * 0.9);
    let blocks = legend_items(&legend, shown, &key);
    draw_legend(&mut doc, &layout, &blocks);
    doc.finish()
}

/// A placed point label: its text, the point's name, where it goes and its box.
struct Label {
    text: String,
    name: String,
    at: Placement,
    last: bool,
}

fn label_size(text: &str, font: f64) -> (f64, f64) {
    (text_width(text, font), font)
}

/// `number → name` for every numbered point, then `letter → name` for the unnumbered ones,
/// for the key of number-only labels.
fn number_key(drawing: &Drawing) -> Vec<(String, String)> {
    let points = || drawing.initial.points.iter().chain(&drawing.last.points);
    let mut key: Vec<(u32, String)> = points()
        .filter_map(|p| Some((p.number?, p.name.to_string())))
        .collect();
    key.sort();
    key.dedup();
    let mut out: Vec<(String, String)> = key
        .into_iter()
        .map(|(n, name)| (n.to_string(), name))
        .collect();
    let mut unnumbered: Vec<String> = Vec::new();
    for p in points().filter(|p| p.number.is_none()) {
        if !unnumbered.iter().any(|n| n == p.name.as_ref()) {
            unnumbered.push(p.name.to_string());
        }
    }
    for (i, name) in unnumbered.into_iter().enumerate() {
        let letter = char::from(b'a' + (i % 26) as u8);
        out.push((letter.to_string(), name));
    }
    out
}

/// Places the labels of both frames together, initial ones first, clear of markers, lines
/// and each other; `numbers` labels by number only. Returns the labels and whether every
/// one found a clear spot.
fn place_labels(
    layout: &Layout,
    drawing: &Drawing,
    key: Option<&[(String, String)]>,
) -> (Vec<Label>, bool) {
    let (fx, fy, fw, fh) = layout.frame;
    let bounds = (fx, fy, fx + fw, fy + fh);
    let font = layout.font * 0.9;
    let finite_points = |f: &'_ Frame| -> Vec<DrawnPoint> {
        f.points.iter().filter(|p| finite(&p.at)).cloned().collect()
    };
    let (first, last) = (
        finite_points(&drawing.initial),
        finite_points(&drawing.last),
    );
    let lines: Vec<Line> = [&drawing.initial, &drawing.last]
        .into_iter()
        .flat_map(|f| &f.segments)
        .filter(|s| finite(&s.from) && finite(&s.to))
        .map(|s| (layout.px(s.from), layout.px(s.to)))
        .collect();
    // Markers are obstacles too: a label never covers a joint.
    let boxes: Vec<Rect> = first
        .iter()
        .chain(&last)
        .map(|p| {
            let (x, y) = layout.px(p.at);
            (x - 5.0, y - 5.0, x + 5.0, y + 5.0)
        })
        .collect();
    let mut obstacles = Obstacles::new(boxes, lines);
    let mut all_clear = true;
    let mut put = |p: &DrawnPoint, text: String, last: bool| {
        let (at, b, clear) = place(layout.px(p.at), label_size(&text, font), bounds, &obstacles);
        obstacles.push_box(b);
        all_clear &= clear;
        Label {
            text,
            name: p.name.to_string(),
            at,
            last,
        }
    };
    let mut labels: Vec<Label> = first
        .iter()
        .map(|p| {
            let text = match key {
                Some(k) => point_number(p, k),
                None => point_label(p),
            };
            put(p, text, false)
        })
        .collect();
    for p in last.iter().filter(|p| !stayed(layout, &drawing.initial, p)) {
        // Primed numbers, as for the displaced points in the paper's figures.
        let text = match (p.number, key) {
            (Some(n), _) => format!("{n}'"),
            (None, Some(k)) => format!("{}'", point_number(p, k)),
            (None, None) => format!("{}'", p.name),
        };
        labels.push(put(p, text, true));
    }
    (labels, all_clear)
}

fn draw_axes(doc: &mut SvgDoc, layout: &Layout, units: &str) {
    let (fx, fy, fw, fh) = layout.frame;
    let f = layout.font;
    let (x_lo, x_hi, y_lo, y_hi) = layout.data_window();
    // One step for both axes keeps the grid square, which shows the equal aspect.
    let target = ((fw.max(fh)) / 90.0).clamp(3.0, 8.0) as usize;
    let mut step = nice_step((x_hi - x_lo).max(y_hi - y_lo), target);
    // ... made finer until the shorter axis has three ticks (never past 200 on the longer).
    let count = |s: f64| {
        let (nx, ny) = (ticks(x_lo, x_hi, s).len(), ticks(y_lo, y_hi, s).len());
        (nx.min(ny), nx.max(ny))
    };
    for _ in 0..40 {
        let next = finer(step);
        if count(step).0 >= 3 || count(next).1 >= 200 {
            break;
        }
        step = next;
    }
    let tick_font = f * 0.9;
    // Where ticks are too close for their labels, only every 2nd, 5th, 10th... is labelled.
    let step_px = (layout.px(Point::new(step, 0.0)).0 - layout.px(Point::new(0.0, 0.0)).0).abs();
    let (x_ticks, y_ticks) = (ticks(x_lo, x_hi, step), ticks(y_lo, y_hi, step));
    let widest = x_ticks
        .iter()
        .map(|v| text_width(&tick_label(*v, step), tick_font))
        .fold(0.0, f64::max);
    let x_label_step = label_step(step, step_px, widest + tick_font * 0.8, &x_ticks);
    let y_label_step = label_step(step, step_px, tick_font * 1.3, &y_ticks);
    doc.open_group(&[
        ("class", "axes"),
        ("font-size", &num(tick_font)),
        ("fill", "#222"),
    ]);
    for x in x_ticks {
        let (px, _) = layout.px(Point::new(x, 0.0));
        doc.line((px, fy), (px, fy + fh), &[("stroke", "#ebebeb")]);
        doc.line((px, fy + fh), (px, fy + fh + 4.0), &[("stroke", "#222")]);
        if on_step(x, x_label_step) {
            doc.text(
                (px, fy + fh + 4.0 + tick_font * 1.05),
                &tick_label(x, step),
                &[("text-anchor", "middle"), ("class", "tick x")],
            );
        }
    }
    for y in y_ticks {
        let (_, py) = layout.px(Point::new(0.0, y));
        doc.line((fx, py), (fx + fw, py), &[("stroke", "#ebebeb")]);
        doc.line((fx - 4.0, py), (fx, py), &[("stroke", "#222")]);
        if on_step(y, y_label_step) {
            doc.text(
                (fx - 7.0, py + tick_font * 0.35),
                &tick_label(y, step),
                &[("text-anchor", "end"), ("class", "tick y")],
            );
        }
    }
    doc.rect(
        (fx, fy),
        (fw, fh),
        &[("fill", "none"), ("stroke", "#222"), ("class", "frame")],
    );
    let unit = units.trim();
    let (x_label, y_label) = if unit.is_empty() {
        ("x".to_owned(), "y".to_owned())
    } else {
        (format!("x ({unit})"), format!("y ({unit})"))
    };
    doc.text(
        (fx + fw / 2.0, fy + fh + 4.0 + tick_font * 1.05 + f * 1.5),
        &x_label,
        &[
            ("text-anchor", "middle"),
            ("font-size", &num(f)),
            ("class", "axis-label"),
        ],
    );
    let (lx, ly) = (fx - 7.0 - tick_font * 0.6 * 3.0 - f * 0.7, fy + fh / 2.0);
    let rotate = format!("rotate(-90 {} {})", num(lx), num(ly));
    doc.text(
        (lx, ly),
        &y_label,
        &[
            ("text-anchor", "middle"),
            ("font-size", &num(f)),
            ("transform", &rotate),
            ("class", "axis-label"),
        ],
    );
    doc.close_group();
}

fn entry_of<'a>(legend: &'a [Entry], s: &Segment) -> Option<&'a Entry> {
    legend
        .iter()
        .find(|e| e.kind == s.kind && e.label == s.label)
}

/// Draws one configuration; the end of the motion (`is_last`) is drawn faded.
fn draw_frame(doc: &mut SvgDoc, layout: &Layout, legend: &[Entry], frame: &Frame, is_last: bool) {
    let (class, opacity) = if is_last {
        ("frame last", END_OPACITY)
    } else {
        ("frame initial", "1")
    };
    doc.open_group(&[("class", class), ("opacity", opacity)]);

    doc.open_group(&[("class", "segments"), ("stroke-linecap", "butt")]);
    for s in frame
        .segments
        .iter()
        .filter(|s| finite(&s.from) && finite(&s.to))
    {
        let (colour, dash) = entry_of(legend, s).map_or(("#000000", None), |e| (e.colour, e.dash));
        let width = num(stroke_width(s.kind));
        let mut attrs = vec![
            ("stroke", colour),
            ("stroke-width", width.as_str()),
            ("data-kind", kind_name(s.kind)),
            ("data-label", s.label.as_ref()),
        ];
        if let Some(d) = dash {
            attrs.push(("stroke-dasharray", d));
        }
        doc.line(layout.px(s.from), layout.px(s.to), &attrs);
    }
    doc.close_group();

    let (ink, paper) = if is_last {
        ("#555", "#f4f4f4")
    } else {
        ("#111", "white")
    };
    doc.open_group(&[("class", "points")]);
    for p in frame.points.iter().filter(|p| finite(&p.at)) {
        let at = layout.px(p.at);
        let name = p.name.as_ref();
        if p.is_joint {
            let attrs = [
                ("fill", paper),
                ("stroke", ink),
                ("stroke-width", "1.5"),
                ("class", "joint"),
                ("data-name", name),
            ];
            doc.circle(at, 4.5, &attrs);
        } else {
            let attrs = [("fill", ink), ("class", "landmark"), ("data-name", name)];
            doc.rect((at.0 - 2.5, at.1 - 2.5), (5.0, 5.0), &attrs);
        }
    }
    doc.close_group();

    doc.close_group();
}

fn draw_labels(doc: &mut SvgDoc, labels: &[Label], class: &str, ink: &str, font: f64) {
    // A white halo keeps labels readable next to lines.
    let size = num(font);
    let halo = [
        ("class", class),
        ("font-size", size.as_str()),
        ("fill", ink),
        ("stroke", "white"),
        ("stroke-width", "3"),
        ("stroke-linejoin", "round"),
        ("paint-order", "stroke"),
    ];
    doc.open_group(&halo);
    for l in labels {
        let attrs = [("data-name", l.name.as_str()), ("text-anchor", l.at.anchor)];
        doc.text((l.at.x, l.at.y), &l.text, &attrs);
    }
    doc.close_group();
}

/// Whether `p` (end of motion) is drawn where the same-named initial point is.
fn stayed(layout: &Layout, initial: &Frame, p: &DrawnPoint) -> bool {
    let at = layout.px(p.at);
    initial
        .points
        .iter()
        .filter(|q| q.name == p.name && finite(&q.at))
        .any(|q| {
            let twin = layout.px(q.at);
            (twin.0 - at.0).hypot(twin.1 - at.1) < SAME_PLACE_PX
        })
}

/// Which style entries the legend needs: only what the drawing shows (`jawlink check`
/// draws the start alone; a bare four-bar has joints only).
#[derive(Debug, Clone, Copy)]
struct Shown {
    end: bool,
    joints: bool,
    landmarks: bool,
}

impl Shown {
    fn of(drawing: &Drawing) -> Self {
        let points = || drawing.initial.points.iter().chain(&drawing.last.points);
        Self {
            end: !(drawing.last.segments.is_empty() && drawing.last.points.is_empty()),
            joints: points().any(|p| p.is_joint),
            landmarks: points().any(|p| !p.is_joint),
        }
    }
}

/// A legend line's text: the label and what it is ("EB4 (bone)").
fn legend_text(kind: SegmentKind, label: &str) -> String {
    let kind = kind_name(kind);
    // "skull-CB5 (fixed link)" already says what it is.
    if label.to_lowercase().contains(kind) {
        label.to_owned()
    } else {
        format!("{label} ({kind})")
    }
}

/// One line of the legend.
#[derive(Debug, Clone)]
enum Item {
    /// A link or muscle.
    Series(Entry),
    Start,
    End,
    Joint,
    Landmark,
    /// The heading of the point key.
    Heading,
    /// `number  name` of the point key.
    Key(String),
}

impl Item {
    fn text(&self) -> String {
        match self {
            Item::Series(e) => legend_text(e.kind, &e.label),
            Item::Start => "start of motion".to_owned(),
            Item::End => "end of motion (faded)".to_owned(),
            Item::Joint => "joint".to_owned(),
            Item::Landmark => "landmark".to_owned(),
            Item::Heading => "points".to_owned(),
            Item::Key(t) => t.clone(),
        }
    }

    /// Width of the swatch column before the text, in font sizes (none for the key).
    fn swatch_em(&self) -> f64 {
        match self {
            Item::Heading | Item::Key(_) => 0.0,
            _ => 3.0,
        }
    }
}

/// The legend in blocks: the links and muscles, the styles in use, and the key of the point
/// numbers when the labels are numbers only.
fn legend_items(legend: &[Entry], shown: Shown, key: &[(String, String)]) -> Vec<Vec<Item>> {
    let mut blocks = vec![legend.iter().cloned().map(Item::Series).collect::<Vec<_>>()];
    let mut styles = vec![Item::Start];
    if shown.end {
        styles.push(Item::End);
    }
    if shown.joints {
        styles.push(Item::Joint);
    }
    if shown.landmarks {
        styles.push(Item::Landmark);
    }
    blocks.push(styles);
    if !key.is_empty() {
        let mut k = vec![Item::Heading];
        k.extend(
            key.iter()
                .map(|(n, name)| Item::Key(format!("{n}  {name}"))),
        );
        blocks.push(k);
    }
    blocks.retain(|b| !b.is_empty());
    blocks
}

/// A legend item and the middle of its row, relative to the legend's top left.
type Placed = (Item, (f64, f64));

/// Where every legend item goes, relative to the legend's top left: one column, or (within
/// `columns_within` pixels) as many columns per block as fit. Returns the positions (the
/// middle of each row) and the size.
fn legend_layout(
    blocks: &[Vec<Item>],
    f: f64,
    columns_within: Option<f64>,
) -> (Vec<Placed>, (f64, f64)) {
    let row = f * 1.5;
    let gap = f * 0.7;
    let mut out = Vec::new();
    let (mut y, mut width) = (0.0_f64, 0.0_f64);
    for block in blocks {
        let item_w = |i: &Item| i.swatch_em() * f + text_width(&i.text(), f);
        let col_w = block.iter().map(item_w).fold(0.0, f64::max) + f * 0.8;
        let cols = columns_within
            .map_or(1, |avail| ((avail / col_w).floor() as usize).max(1))
            .min(block.len().max(1));
        let rows = block.len().div_ceil(cols);
        for (i, item) in block.iter().enumerate() {
            let (c, r) = (i / rows, i % rows);
            out.push((
                item.clone(),
                (c as f64 * col_w, y + r as f64 * row + row / 2.0),
            ));
        }
        width = width.max(cols as f64 * col_w);
        y += rows as f64 * row + gap;
    }
    (out, (width, (y - gap).max(0.0)))
}

/// Width and height of the legend.
fn legend_size(blocks: &[Vec<Item>], f: f64, columns_within: Option<f64>) -> (f64, f64) {
    legend_layout(blocks, f, columns_within).1
}

/// Draws the legend at the layout's place.
fn draw_legend(doc: &mut SvgDoc, layout: &Layout, blocks: &[Vec<Item>]) {
    let f = layout.font;
    let within = layout
        .legend_below
        .then_some(layout.width - layout.legend_at.0 - f * 0.9);
    let (items, _) = legend_layout(blocks, f, within);
    let (ox, oy) = layout.legend_at;
    let swatch = f * 2.3;
    let entry = [("class", "legend-entry")];
    doc.open_group(&[
        ("class", "legend"),
        ("font-size", &num(f)),
        ("fill", "#222"),
    ]);
    for (item, (dx, dy)) in &items {
        let (x, y) = (ox + dx, oy + dy);
        let text_x = x + item.swatch_em() * f;
        let base = y + f * 0.35;
        match item {
            Item::Series(e) => {
                let width = num(stroke_width(e.kind));
                let mut attrs = vec![
                    ("stroke", e.colour),
                    ("stroke-width", width.as_str()),
                    ("class", "legend-swatch"),
                ];
                if let Some(d) = e.dash {
                    attrs.push(("stroke-dasharray", d));
                }
                doc.line((x, y), (x + swatch, y), &attrs);
                doc.text((text_x, base), &item.text(), &entry);
            }
            Item::Start | Item::End => {
                let mut attrs = vec![("stroke", "#222"), ("stroke-width", "3")];
                if matches!(item, Item::End) {
                    attrs.push(("opacity", END_OPACITY));
                }
                doc.line((x, y), (x + swatch, y), &attrs);
                doc.text((text_x, base), &item.text(), &entry);
            }
            Item::Joint => {
                let joint = [
                    ("fill", "white"),
                    ("stroke", "#222"),
                    ("stroke-width", "1.5"),
                ];
                doc.circle((x + swatch / 2.0, y), 4.5, &joint);
                doc.text((text_x, base), &item.text(), &entry);
            }
            Item::Landmark => {
                doc.rect(
                    (x + swatch / 2.0 - 2.5, y - 2.5),
                    (5.0, 5.0),
                    &[("fill", "#222")],
                );
                doc.text((text_x, base), &item.text(), &entry);
            }
            Item::Heading => {
                let attrs = [("class", "legend-heading"), ("font-weight", "bold")];
                doc.text((x, base), &item.text(), &attrs);
            }
            Item::Key(t) => doc.text((x, base), t, &[("class", "point-key")]),
        }
    }
    doc.close_group();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{attr, elements, label_boxes, parse, texts, view_box};

    fn linkage(report: &Report, title: &str, units: &str) -> Option<String> {
        linkage_svg(report, title, None, units, &FigureStyle::default())
    }

    fn seg(kind: SegmentKind, label: &'static str, a: (f64, f64), b: (f64, f64)) -> Segment {
        Segment {
            kind,
            label: label.into(),
            from: Point::new(a.0, a.1),
            to: Point::new(b.0, b.1),
        }
    }

    fn pt(number: u32, name: &'static str, at: (f64, f64), is_joint: bool) -> DrawnPoint {
        DrawnPoint {
            number: Some(number),
            name: name.into(),
            at: Point::new(at.0, at.1),
            is_joint,
        }
    }

    /// A four-bar: fixed 1-2, input 1-3, coupler 3-4, output 2-4, a muscle 5-3; the end of
    /// the motion moves 3 and 4 only.
    fn frame(lift: f64) -> Frame {
        let (p1, p2, p3, p4, p5) = (
            (0.0, 0.0),
            (4.0, 0.0),
            (0.5, 1.0 + lift),
            (3.5, 3.0 + lift),
            (-1.0, 2.0),
        );
        Frame {
            segments: vec![
                seg(SegmentKind::Fixed, "ground", p1, p2),
                seg(SegmentKind::Bone, "input", p1, p3),
                seg(SegmentKind::Bone, "coupler", p3, p4),
                seg(SegmentKind::Bone, "output", p2, p4),
                seg(SegmentKind::Muscle, "AM", p5, p3),
            ],
            points: vec![
                pt(1, "a", p1, true),
                pt(2, "b", p2, true),
                pt(3, "c", p3, true),
                pt(4, "d", p4, true),
                pt(5, "muscle_origin", p5, false),
            ],
        }
    }

    fn report() -> Report {
        Report {
            drawing: Some(Drawing {
                initial: frame(0.0),
                last: frame(0.8),
            }),
            ..Report::default()
        }
    }

    /// Issue 23 item 5: through a landmark map, points carry the file's numbers or names with
    /// jawlink's role beside them; unmapped points keep jawlink's; at 85 mm the legend keeps
    /// off the drawing's frame.
    #[test]
    fn mapped_points_are_labelled_by_the_files_landmarks() {
        let map = [
            ("a".to_owned(), "12".to_owned()),
            ("2".to_owned(), "7".to_owned()),
            ("c".to_owned(), "LJtip".to_owned()),
        ];
        for width in [None, Some("175mm"), Some("85mm")] {
            let style = FigureStyle {
                width: width.map(|w| crate::parse_length(w).unwrap()),
                ..FigureStyle::default()
            };
            let svg =
                linkage_svg_mapped(&report(), ("Four-bar", None), "mm", &style, &map).unwrap();
            let doc = parse(&svg);
            let t: Vec<String> = texts(&doc)
                .iter()
                .map(|s| s.split_whitespace().collect::<Vec<_>>().join(" "))
                .collect();
            let has = |want: &str| t.iter().any(|s| s == want);
            // Full labels, or numbers keyed in the legend to the same text.
            assert!(
                has("12 (a)") || (has("12") && t.iter().any(|s| s.contains("12 (a)"))),
                "{t:?}"
            );
            assert!(t.iter().any(|s| s.contains("7 (b)")), "{t:?}");
            assert!(t.iter().any(|s| s.contains("LJtip (c)")), "{t:?}");
            assert!(t.iter().any(|s| s.contains("4 d")) || has("4"), "{t:?}");
            assert!(!t.iter().any(|s| s == "1 a"), "{t:?}");
            let frame = elements(&doc, "rect", |n| n.attribute("class") == Some("frame"));
            if let (Some(frame), Some(_)) = (frame.first(), width) {
                let (l, top) = (attr(frame, "x"), attr(frame, "y"));
                let r = (
                    l,
                    top,
                    l + attr(frame, "width"),
                    top + attr(frame, "height"),
                );
                for (text, b) in crate::test_support::text_boxes(&doc) {
                    let legend = elements(&doc, "text", |n| {
                        n.attribute("class") == Some("legend-entry")
                    });
                    if legend.iter().any(|n| n.text() == Some(text.as_str())) {
                        assert_eq!(crate::labels::overlap(b, r), 0.0, "{text} on the frame");
                    }
                }
            }
        }
    }

    #[test]
    fn no_drawing_gives_none() {
        assert_eq!(linkage(&Report::default(), "t", "mm"), None);
    }

    #[test]
    fn both_frames_are_drawn_with_their_segments_and_joints() {
        let svg = linkage(&report(), "Four-bar", "mm").unwrap();
        let doc = parse(&svg);
        for class in ["frame initial", "frame last"] {
            let group = elements(&doc, "g", |n| n.attribute("class") == Some(class));
            assert_eq!(group.len(), 1, "{class}");
            let g = group[0];
            let lines = g.descendants().filter(|n| n.has_tag_name("line")).count();
            let joints = g
                .descendants()
                .filter(|n| n.attribute("class") == Some("joint"))
                .count();
            let landmarks = g
                .descendants()
                .filter(|n| n.attribute("class") == Some("landmark"))
                .count();
            assert_eq!((lines, joints, landmarks), (5, 4, 1), "{class}");
        }
        let muscles = elements(&doc, "line", |n| n.attribute("data-kind") == Some("muscle"));
        assert!(
            muscles
                .iter()
                .all(|m| m.attribute("stroke-dasharray").is_some())
        );
        let bones = elements(&doc, "line", |n| n.attribute("data-kind") == Some("bone"));
        assert_ne!(bones[0].attribute("stroke"), muscles[0].attribute("stroke"));
    }

    #[test]
    fn every_link_and_muscle_has_its_own_colour_and_dash() {
        let svg = linkage(&report(), "Four-bar", "mm").unwrap();
        let doc = parse(&svg);
        let swatches = elements(&doc, "line", |n| {
            n.attribute("class") == Some("legend-swatch")
        });
        assert_eq!(swatches.len(), 5);
        let mut colours: Vec<&str> = swatches
            .iter()
            .map(|n| n.attribute("stroke").unwrap())
            .collect();
        let mut dashes: Vec<&str> = swatches
            .iter()
            .map(|n| n.attribute("stroke-dasharray").unwrap_or("solid"))
            .collect();
        colours.sort_unstable();
        colours.dedup();
        dashes.sort_unstable();
        dashes.dedup();
        assert_eq!((colours.len(), dashes.len()), (5, 5));
        // The lines use their legend entry's style in both frames.
        for line in elements(&doc, "line", |n| n.attribute("data-label") == Some("AM")) {
            assert_eq!(
                line.attribute("stroke-dasharray"),
                swatches[4].attribute("stroke-dasharray")
            );
        }
    }

    #[test]
    fn labels_overlap_neither_each_other_nor_lines() {
        let svg = linkage(&report(), "Four-bar", "mm").unwrap();
        let doc = parse(&svg);
        let boxes = label_boxes(&doc);
        assert!(boxes.len() >= 7);
        let lines: Vec<Line> = elements(&doc, "line", |n| n.attribute("data-kind").is_some())
            .iter()
            .map(|n| {
                (
                    (attr(n, "x1"), attr(n, "y1")),
                    (attr(n, "x2"), attr(n, "y2")),
                )
            })
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert_eq!(crate::labels::overlap(*a, *b), 0.0, "{a:?} {b:?}");
            }
            let inner = (a.0 + 0.5, a.1 + 0.5, a.2 - 0.5, a.3 - 0.5);
            assert!(
                !lines.iter().any(|l| crate::labels::crosses(*l, inner)),
                "{a:?}"
            );
        }
    }

    #[test]
    fn crowded_points_fall_back_to_numbers_with_a_key() {
        // Ten points on a short line: "number name" labels cannot all sit clear.
        let mut f = Frame::default();
        for i in 0..10 {
            let at = (i as f64 * 0.02, 0.0);
            f.points
                .push(pt(i + 1, "a_rather_long_landmark_name", at, false));
        }
        f.segments
            .push(seg(SegmentKind::Bone, "bar", (0.0, 0.0), (0.18, 0.0)));
        f.points.push(DrawnPoint {
            number: None,
            name: "midpoint".into(),
            at: Point::new(0.09, 1.0),
            is_joint: false,
        });
        f.segments
            .push(seg(SegmentKind::Fixed, "far", (0.0, 1.0), (0.18, 1.0)));
        let r = Report {
            drawing: Some(Drawing {
                initial: f,
                last: Frame::default(),
            }),
            ..Report::default()
        };
        let doc_text = linkage(&r, "crowded", "mm").unwrap();
        let doc = parse(&doc_text);
        let t = texts(&doc);
        assert!(
            t.contains(&"3".to_owned()) && t.contains(&"a".to_owned()),
            "{t:?}"
        );
        assert!(
            t.contains(&"3  a_rather_long_landmark_name".to_owned()),
            "{t:?}"
        );
        assert!(t.contains(&"a  midpoint".to_owned()), "{t:?}");
    }

    #[test]
    fn a_journal_column_keeps_its_width_and_font() {
        let style = FigureStyle {
            width: Some(crate::parse_length("85mm").unwrap()),
            height: None,
            font_pt: 7.0,
        };
        let svg = linkage_svg(&report(), "Four-bar", Some("Aus bus"), "mm", &style).unwrap();
        let doc = parse(&svg);
        assert_eq!(doc.root_element().attribute("width"), Some("85mm"));
        let (_, _, w, _) = view_box(&doc);
        assert!((w - 85.0 * 96.0 / 25.4).abs() < 1.0, "{w}");
        let title = elements(&doc, "text", |n| n.attribute("class") == Some("title"))[0];
        let italic = title.children().find(|n| n.has_tag_name("tspan")).unwrap();
        assert_eq!(italic.text(), Some("Aus bus:"));
        for b in label_boxes(&doc) {
            assert!(b.2 <= w, "{b:?} outside {w}");
        }
    }

    #[test]
    fn landmarks_are_labelled_by_number_and_name_and_moved_ones_again_at_the_end() {
        let svg = linkage(&report(), "Four-bar", "mm").unwrap();
        let doc = parse(&svg);
        let t = texts(&doc);
        for label in ["1 a", "2 b", "3 c", "4 d", "5 muscle_origin", "3'", "4'"] {
            assert!(t.contains(&label.to_owned()), "{label} missing in {t:?}");
        }
        // Points 1, 2 and 5 did not move: no second label for them.
        assert!(!t.contains(&"1'".to_owned()) && !t.contains(&"5'".to_owned()));
        assert!(t.contains(&"Four-bar".to_owned()));
        assert!(t.contains(&"x (mm)".to_owned()) && t.contains(&"y (mm)".to_owned()));
        // One legend line per distinct segment label, plus the four keys to styles.
        let legend = elements(&doc, "text", |n| {
            n.attribute("class") == Some("legend-entry")
        });
        assert_eq!(legend.len(), 5 + 4);
    }

    #[test]
    fn view_box_encloses_every_landmark_and_its_label() {
        let svg = linkage(&report(), "Four-bar", "mm").unwrap();
        let doc = parse(&svg);
        let (x0, y0, w, h) = view_box(&doc);
        let marks = elements(&doc, "circle", |n| n.attribute("data-name").is_some());
        assert_eq!(marks.len(), 8);
        for m in marks {
            let (cx, cy) = (attr(&m, "cx"), attr(&m, "cy"));
            assert!(
                cx > x0 && cx < x0 + w && cy > y0 && cy < y0 + h,
                "{cx},{cy}"
            );
        }
        for b in label_boxes(&doc) {
            assert!(
                b.0 > x0 && b.2 < x0 + w && b.1 > y0 && b.3 < y0 + h,
                "{b:?}"
            );
        }
    }

    #[test]
    fn axes_have_equal_scale_and_y_up() {
        let svg = linkage(&report(), "Four-bar", "mm").unwrap();
        let doc = parse(&svg);
        let joint = |name: &str| {
            let n = elements(&doc, "circle", |n| {
                n.attribute("data-name") == Some(name)
                    && n.ancestors()
                        .any(|a| a.attribute("class") == Some("frame initial"))
            })[0];
            (attr(&n, "cx"), attr(&n, "cy"))
        };
        let (a, b, d) = (joint("a"), joint("b"), joint("d"));
        // a→b is 4 units along x; b→d is 3 units up (and 0.5 back).
        let x_scale = (b.0 - a.0) / 4.0;
        let y_scale = (b.1 - d.1) / 3.0;
        assert!(
            x_scale > 0.0 && (x_scale - y_scale).abs() < 0.05,
            "{x_scale} {y_scale}"
        );
    }

    #[test]
    fn a_start_only_drawing_has_no_end_of_motion_entry() {
        let mut r = report();
        if let Some(d) = r.drawing.as_mut() {
            d.last = Frame::default();
        }
        let svg = linkage(&r, "start", "mm").unwrap();
        let doc = parse(&svg);
        let legend = elements(&doc, "text", |n| {
            n.attribute("class") == Some("legend-entry")
        });
        assert_eq!(legend.len(), 5 + 3);
        assert!(!texts(&doc).contains(&"end of motion".to_owned()));
        // Joints only: no landmark entry either.
        if let Some(d) = r.drawing.as_mut() {
            d.initial.points.retain(|p| p.is_joint);
        }
        let svg = linkage(&r, "joints", "mm").unwrap();
        let t = texts(&parse(&svg));
        assert!(t.contains(&"joint".to_owned()) && !t.contains(&"landmark".to_owned()));
        assert!(!texts(&doc).iter().any(|t| t.ends_with('\'')));
    }

    /// The report's drawing with x scaled by `sx` and y by `sy`.
    fn stretched(sx: f64, sy: f64) -> Report {
        let scale = |f: Frame| Frame {
            segments: f
                .segments
                .into_iter()
                .map(|s| Segment {
                    from: Point::new(s.from.x * sx, s.from.y * sy),
                    to: Point::new(s.to.x * sx, s.to.y * sy),
                    ..s
                })
                .collect(),
            points: f
                .points
                .into_iter()
                .map(|p| DrawnPoint {
                    at: Point::new(p.at.x * sx, p.at.y * sy),
                    ..p
                })
                .collect(),
        };
        Report {
            drawing: Some(Drawing {
                initial: scale(frame(0.0)),
                last: scale(frame(0.8)),
            }),
            ..Report::default()
        }
    }

    /// Issue 23 item 5: every axis gets at least three labelled ticks, tick labels of an
    /// axis never overlap and no text leaves the canvas, whatever the linkage's shape, at
    /// the natural width, 175 mm and 85 mm. (At 85 mm an axis used to get two ticks.)
    #[test]
    fn every_axis_has_three_ticks_and_tick_labels_keep_apart() {
        let widths = [None, Some("175mm"), Some("85mm")];
        for (sx, sy) in [
            (1.0, 1.0),
            (1.0, 0.12),
            (1.0, 0.05),
            (0.1, 1.0),
            (40.0, 3.0),
        ] {
            for width in widths {
                let style = FigureStyle {
                    width: width.map(|w| crate::parse_length(w).unwrap()),
                    height: None,
                    font_pt: 7.0,
                };
                let svg = linkage_svg(&stretched(sx, sy), "shape", None, "mm", &style).unwrap();
                let doc = parse(&svg);
                let out = crate::test_support::outside_canvas(&doc);
                assert!(out.is_empty(), "{sx}×{sy} {width:?}: clipped {out:?}");
                for axis in ["tick x", "tick y"] {
                    let ticks = elements(&doc, "text", |n| n.attribute("class") == Some(axis));
                    assert!(
                        ticks.len() >= 3,
                        "{sx}×{sy} {width:?} {axis}: {}",
                        ticks.len()
                    );
                    let font: f64 = ticks[0]
                        .ancestors()
                        .find_map(|a| a.attribute("font-size"))
                        .and_then(|v| v.parse().ok())
                        .unwrap();
                    let boxes: Vec<Rect> = ticks
                        .iter()
                        .map(|n| {
                            let anchor = n.attribute("text-anchor").unwrap_or("start");
                            let w = text_width(n.text().unwrap_or(""), font);
                            crate::labels::text_box(attr(n, "x"), attr(n, "y"), anchor, w, font)
                        })
                        .collect();
                    for (i, a) in boxes.iter().enumerate() {
                        for b in &boxes[i + 1..] {
                            assert_eq!(
                                crate::labels::overlap(*a, *b),
                                0.0,
                                "{sx}×{sy} {width:?} {axis}: {a:?} {b:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn extreme_coordinates_do_not_panic() {
        for (a, b) in [
            ((-f64::MAX, 0.0), (f64::MAX, 1.0)),
            ((0.0, 0.0), (1e-300, 1e-300)),
        ] {
            let f = Frame {
                segments: vec![seg(SegmentKind::Bone, "x", a, b)],
                points: vec![pt(1, "a", a, true), pt(2, "b", b, false)],
            };
            let r = Report {
                drawing: Some(Drawing {
                    initial: f.clone(),
                    last: f,
                }),
                ..Report::default()
            };
            parse(&linkage(&r, "extreme", "mm").unwrap());
        }
    }

    #[test]
    fn odd_drawings_still_give_xml() {
        let empty = Report {
            drawing: Some(Drawing::default()),
            ..Report::default()
        };
        parse(&linkage(&empty, "empty <&>", "").unwrap());

        let mut single = frame(0.0);
        single.segments.clear();
        single.points.truncate(1);
        single.points.push(pt(9, "nowhere", (f64::NAN, 1.0), true));
        single.segments.push(seg(
            SegmentKind::Bone,
            "broken",
            (0.0, 0.0),
            (f64::INFINITY, 0.0),
        ));
        let odd = Report {
            drawing: Some(Drawing {
                initial: single,
                last: Frame::default(),
            }),
            ..Report::default()
        };
        let svg = linkage(&odd, "one point", "px").unwrap();
        let doc = parse(&svg);
        assert_eq!(
            elements(&doc, "circle", |n| n.attribute("data-name").is_some()).len(),
            1
        );
        assert!(elements(&doc, "line", |n| n.attribute("data-kind").is_some()).is_empty());
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }
}
