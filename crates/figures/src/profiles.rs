//! Motion profiles of a specimen set: for every step quantity, the mean across specimens at
//! each value of the driver (the first step column: rotation in degrees, shortening in
//! percent) with a band, n where it varies, and the model's own artefacts marked.
//!
//! One SVG per quantity, named `profiles-<set>-<key>.svg` (both parts made file-safe by
//! [`super::chart::slug`]), so a quantity's figure keeps its name whatever else is plotted.
//!
//! **Averaging on the driver.** Specimens are paired by the driver's value, never by step
//! index: the points of the figure are the union of every specimen's driver values, and each
//! specimen contributes at a point its own value there, or the linear interpolation between
//! its two neighbouring steps; never beyond its own range (a specimen driven 20° says nothing
//! at 25°) and never across an absent cell. n is the number of specimens contributing at a
//! point; where it varies it is printed above the frame; where n = 1 there is no band.
//!
//! **The band.** Mean ± 1 sample SD, unless that band would cross zero while no specimen's
//! value does (a force or length that is never negative drawn reaching below 0): then the
//! band is the range (smallest to largest specimen) instead, and the legend and a note say so.

use linkage_core::mechanism::{Mechanism, Quantity};
use linkage_core::report::Report;

use super::chart::{
    Axes, Swatch, TITLE_PITCH, draw_headings, extent, hatch_pattern, legend_rows, padded, slug,
    y_tick_width,
};
use super::labels::Rect;
use super::stats::{MeanSd, mean_sd};
use super::style::{
    FigureStyle, SERIES_COLOURS, axis_label, display_unit, is_taxon, quantity_axis_name,
    quantity_title, text_width, wrap, wrap_runs,
};
use super::svg::{SvgDoc, drawable, num};

/// Natural size in pixels when no size is asked for.
const NATURAL: (f64, f64) = (720.0, 480.0);
/// Outer margin in font sizes.
const MARGIN_EM: f64 = 0.9;
/// A kink ratio above this marks the bookkeeping step (smooth columns stay near 1, the
/// bookkeeping's 5 to 1000 on the bundled fish).
const KINK_RATIO: f64 = 3.0;

/// The mean, spread and n of one quantity at one driver value.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    x: f64,
    stat: MeanSd,
}

/// Which band a panel draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Band {
    /// Mean ± 1 SD.
    Sd,
    /// Smallest to largest specimen: ± 1 SD would cross a bound no specimen crosses.
    Range,
}

/// Everything one panel shows.
struct Panel {
    title: String,
    species: Option<String>,
    set: String,
    x_label: String,
    y_label: String,
    /// One entry per driver value, `None` where no specimen has a value.
    points: Vec<Option<Point>>,
    band: Band,
    /// Driver interval of the bookkeeping step, when the column has one.
    kink: Option<(f64, f64)>,
    driver_name: String,
    /// The driver's unit as shown (`"%"`, `"°"`), empty for none.
    driver_unit: String,
    /// Specimens with at least one value of the quantity.
    specimens: usize,
}

/// Draws mean ± SD profiles of every step quantity of a set, one SVG per quantity.
///
/// Returns `(file name, svg)` pairs in the order of the reports' step columns. The x axis is
/// the first step column (the driver); every other column with at least one value gets a
/// panel, labelled from `mechanism.step_quantities()` (name from the meaning or the source's
/// label, unit; `"length"` becomes `units`), titled with the quantity, `species` and the
/// set. Reports whose first column is not the first report's driver are left out. No
/// reports or no step columns give no files.
pub fn profile_svgs(
    set_label: &str,
    species: Option<&str>,
    mechanism: &dyn Mechanism,
    reports: &[&Report],
    units: &str,
    style: &FigureStyle,
) -> Vec<(String, String)> {
    let Some(driver) = reports.iter().find_map(|r| r.step_keys.first()) else {
        return Vec::new();
    };
    // A report driven by another column cannot share the x axis.
    let reports: Vec<&Report> = reports
        .iter()
        .copied()
        .filter(|r| r.step_keys.first() == Some(driver))
        .collect();
    let reports = reports.as_slice();
    let mut keys: Vec<&str> = Vec::new();
    for r in reports {
        for k in r.step_keys.iter().skip(1) {
            if k != driver && !keys.contains(&k.as_ref()) {
                keys.push(k);
            }
        }
    }
    let quantity = |key: &str| mechanism.step_quantities().iter().find(|q| q.key == key);
    let driver_q = quantity(driver);
    let x_label = axis_text(driver_q, driver, units);
    let driver_name = driver_q.map_or_else(|| humanise(driver), quantity_axis_name);
    let mut files: Vec<(String, String)> = keys
        .into_iter()
        .filter_map(|key| {
            let curves: Vec<Vec<(f64, Option<f64>)>> =
                reports.iter().map(|r| curve(r, driver, key)).collect();
            let points = driver_points(&curves);
            if points.iter().all(Option::is_none) {
                return None;
            }
            let q = quantity(key);
            let panel = Panel {
                title: q.map_or_else(|| humanise(key), quantity_title),
                species: species.map(str::to_owned).filter(|s| !s.trim().is_empty()),
                set: set_label.to_owned(),
                x_label: x_label.clone(),
                y_label: axis_text(q, key, units),
                band: band_kind(&curves, &points),
                kink: bookkeeping_kink(reports, driver, key),
                points,
                driver_name: driver_name.clone(),
                specimens: curves
                    .iter()
                    .filter(|c| c.iter().any(|(_, y)| y.is_some()))
                    .count(),
                driver_unit: driver_q
                    .and_then(|q| display_unit(&q.unit, units))
                    .unwrap_or_default(),
            };
            Some((
                format!("profiles-{}-{}.svg", slug(set_label), slug(key)),
                render(&panel, style),
            ))
        })
        .collect();
    unique_names(&mut files);
    files
}

/// Keys that differ only in case or punctuation slug alike: number the later ones.
fn unique_names(files: &mut [(String, String)]) {
    let mut seen: Vec<String> = Vec::new();
    for (name, _) in files.iter_mut() {
        let stem = name.trim_end_matches(".svg").to_owned();
        let mut candidate = name.clone();
        let mut n = 2;
        while seen.contains(&candidate) {
            candidate = format!("{stem}-{n}.svg");
            n += 1;
        }
        seen.push(candidate.clone());
        *name = candidate;
    }
}

/// A key in words when the mechanism does not describe it (`gape_change` → "Gape change").
fn humanise(key: &str) -> String {
    let words = key.replace('_', " ");
    let mut c = words.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// Axis label of a step column: its name and unit.
fn axis_text(q: Option<&Quantity>, key: &str, units: &str) -> String {
    match q {
        Some(q) => axis_label(
            &quantity_axis_name(q),
            display_unit(&q.unit, units).as_deref(),
        ),
        None => humanise(key),
    }
}

/// One specimen's `(driver, value)` pairs in step order (steps without a driver value left
/// out, absent values kept as gaps).
fn curve(report: &Report, driver: &str, key: &str) -> Vec<(f64, Option<f64>)> {
    let (Some(xs), Some(ys)) = (report.step_column(driver), report.step_column(key)) else {
        return Vec::new();
    };
    xs.into_iter()
        .zip(ys)
        .filter_map(|(x, y)| {
            let x = x.filter(|v| drawable(*v))?;
            Some((x, y.filter(|v| drawable(*v))))
        })
        .collect()
}

/// Driver values closer than this share a point (rounding in a driver's step arithmetic).
fn tolerance(curves: &[Vec<(f64, Option<f64>)>]) -> f64 {
    let scale = curves
        .iter()
        .flatten()
        .map(|(x, _)| x.abs())
        .fold(1.0, f64::max);
    1e-9 * scale
}

/// The specimen's value at driver value `x`: its own where it has a step there, else the
/// linear interpolation between the two steps around `x`; `None` outside its range or next
/// to an absent cell.
fn value_at(curve: &[(f64, Option<f64>)], x: f64, tol: f64) -> Option<f64> {
    if let Some((_, y)) = curve.iter().find(|(cx, _)| (cx - x).abs() <= tol) {
        return *y;
    }
    curve.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let inside = (x0 < x && x < x1) || (x1 < x && x < x0);
        if !inside {
            return None;
        }
        let (y0, y1) = (y0?, y1?);
        let t = (x - x0) / (x1 - x0);
        Some(y0 + t * (y1 - y0))
    })
}

/// Mean, SD, range and n at every specimen's driver values (sorted, near-equal merged).
fn driver_points(curves: &[Vec<(f64, Option<f64>)>]) -> Vec<Option<Point>> {
    let tol = tolerance(curves);
    let mut xs: Vec<f64> = curves.iter().flatten().map(|(x, _)| *x).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|b, a| (*b - *a).abs() <= tol);
    xs.into_iter()
        .map(|x| {
            let stat = mean_sd(curves.iter().filter_map(|c| value_at(c, x, tol)))?;
            Some(Point { x, stat })
        })
        .collect()
}

/// [`Band::Range`] when every specimen value is on one side of zero but mean ± SD is not.
fn band_kind(curves: &[Vec<(f64, Option<f64>)>], points: &[Option<Point>]) -> Band {
    let Some((lo, hi)) = extent(curves.iter().flatten().filter_map(|(_, y)| *y)) else {
        return Band::Sd;
    };
    let scale = lo.abs().max(hi.abs());
    let slack = 1e-9 * scale;
    let crosses = points.iter().flatten().any(|p| {
        let Some(sd) = p.stat.sd else { return false };
        (lo >= 0.0 && p.stat.mean - sd < -slack) || (hi <= 0.0 && p.stat.mean + sd > slack)
    });
    if crosses { Band::Range } else { Band::Sd }
}

/// The driver interval where PharyngoModel 2.0's insertion-angle bookkeeping (rule R1, the
/// report's `insertion_angles` label `"pharyngomodel"`) makes this column jump: the
/// bookkeeping's drift column changes between the first two steps, and the column's slope
/// changes there far more than anywhere later (`KINK_RATIO`). `None` for every other column,
/// mechanism and mode.
fn bookkeeping_kink(reports: &[&Report], driver: &str, key: &str) -> Option<(f64, f64)> {
    reports
        .iter()
        .filter(|r| r.label("insertion_angles") == Some("pharyngomodel"))
        .filter(|r| {
            let d = |i| r.step_value(i, "insertion_angle_drift_deg");
            matches!((d(0), d(1)), (Some(a), Some(b)) if (a - b).abs() > 1e-9)
        })
        .filter_map(|r| {
            let c = curve(r, driver, key);
            let pts: Vec<(f64, f64)> = c.iter().map_while(|(x, y)| Some((*x, (*y)?))).collect();
            if pts.len() < 4 {
                return None;
            }
            let slopes: Vec<f64> = pts
                .windows(2)
                .map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
                .collect();
            let bends: Vec<f64> = slopes.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
            let later = bends[1..].iter().copied().fold(0.0, f64::max);
            let scale = pts.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
            let first = bends[0];
            let kinked = first > 1e-9 * scale.max(1e-300) && first > KINK_RATIO * later;
            kinked.then_some((pts[0].0.min(pts[1].0), pts[0].0.max(pts[1].0)))
        })
        .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
}

/// Maximal runs of consecutive points for which `keep` holds (gaps break lines and bands).
fn runs(points: &[Option<Point>], keep: impl Fn(&Point) -> bool) -> Vec<Vec<Point>> {
    let mut out: Vec<Vec<Point>> = Vec::new();
    let mut current = Vec::new();
    for p in points {
        match p {
            Some(p) if keep(p) => current.push(*p),
            _ if !current.is_empty() => out.push(std::mem::take(&mut current)),
            _ => {}
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// The band's lower and upper edge at a point (`None` where it has none: n = 1).
fn band_at(p: &Point, band: Band) -> Option<(f64, f64)> {
    if p.stat.n < 2 {
        return None;
    }
    match band {
        Band::Sd => p.stat.sd.map(|sd| (p.stat.mean - sd, p.stat.mean + sd)),
        Band::Range => Some((p.stat.min, p.stat.max)),
    }
}

/// Where n changes: `(driver value, n)` at the first point of every run of equal n.
fn n_changes(points: &[Option<Point>]) -> Vec<(f64, usize)> {
    let mut out: Vec<(f64, usize)> = Vec::new();
    for p in points.iter().flatten() {
        if out.last().is_none_or(|(_, n)| *n != p.stat.n) {
            out.push((p.x, p.stat.n));
        }
    }
    out
}

fn render(panel: &Panel, style: &FigureStyle) -> String {
    let f = style.font_px();
    let width = style.width_px(NATURAL.0);
    let natural_h = if style.width.is_some() {
        (width * 0.72).max(f * 22.0)
    } else {
        NATURAL.1
    };
    let height = style.height_px(natural_h);
    let margin = f * MARGIN_EM;
    let ink = SERIES_COLOURS[0];
    let stats: Vec<Point> = panel.points.iter().flatten().copied().collect();
    let ns: Vec<usize> = stats.iter().map(|p| p.stat.n).collect();
    let (n_lo, n_hi) = (
        ns.iter().copied().min().unwrap_or(0),
        ns.iter().copied().max().unwrap_or(0),
    );
    let n_varies = n_lo != n_hi;
    let has_band = stats.iter().any(|p| band_at(p, panel.band).is_some());

    // Legend entries.
    let n_text = if n_varies {
        format!("mean (n = {n_lo}–{n_hi}, above the frame)")
    } else {
        format!("mean (n = {n_hi})")
    };
    let mut entries: Vec<(Swatch, String)> = vec![(
        Swatch::Line {
            colour: ink,
            width: 2.0,
            dash: None,
        },
        n_text,
    )];
    if has_band {
        let text = match panel.band {
            Band::Sd => "± 1 SD".to_owned(),
            Band::Range => "range (min–max), see note".to_owned(),
        };
        entries.push((
            Swatch::Band {
                colour: ink,
                opacity: 0.22,
            },
            text,
        ));
    }
    if panel.kink.is_some() {
        entries.push((Swatch::Hatch, "model bookkeeping step, see note".to_owned()));
    }

    // Notes under the figure.
    let mut notes: Vec<String> = Vec::new();
    if n_varies {
        notes.push(format!(
            "n: specimens with a value at each {} value (each specimen interpolated within its \
             own range); the mean changes where n does (dotted lines); no band where n = 1.",
            lower_first(&panel.driver_name)
        ));
    }
    if panel.band == Band::Range && has_band {
        notes.push(
            "Band: range of the specimens (smallest to largest), because mean ± 1 SD would \
             cross zero, which no specimen's value does."
                .to_owned(),
        );
    }
    if let Some((a, b)) = panel.kink {
        notes.push(format!(
            "Hatched ({}–{}{}): the jump comes from PharyngoModel 2.0's insertion-angle \
             bookkeeping (insertion_angles = \"pharyngomodel\", rule R1), not from the jaw; \
             \"geometric\" angles or the bite_force_static keys have none \
             (docs/pharyngeal-model.md).",
            short_number(a),
            short_number(b),
            match panel.driver_unit.as_str() {
                "" => String::new(),
                "°" => "°".to_owned(),
                u => format!(" {u}"),
            }
        ));
    }
    let note_font = f * 0.85;
    let note_lines: Vec<String> = notes
        .iter()
        .flat_map(|n| wrap(n, width - 2.0 * margin, note_font))
        .collect();
    let notes_h = note_lines.len() as f64 * note_font * 1.3;

    // Vertical layout from the top: the title and the subtitle wrap to the width.
    let title_lines = wrap_runs(
        &[(panel.title.as_str(), false)],
        width - 2.0 * margin,
        f * 1.2,
    );
    let mut sub_runs: Vec<(String, bool)> = Vec::new();
    if let Some(sp) = &panel.species {
        sub_runs.push((sp.clone(), is_taxon(sp)));
        sub_runs.push(("·".to_owned(), false));
    }
    let specimens = match panel.specimens {
        1 => "1 specimen".to_owned(),
        n => format!("{n} specimens"),
    };
    sub_runs.push((format!("set {}: {specimens}", panel.set), false));
    let sub_ref: Vec<(&str, bool)> = sub_runs.iter().map(|(t, i)| (t.as_str(), *i)).collect();
    let subtitle_lines = wrap_runs(&sub_ref, width - 2.0 * margin, f * 0.95);
    let title_y = margin + f * 1.2;
    let subtitle_y = title_y + title_lines.len() as f64 * f * TITLE_PITCH;
    let legend_top = subtitle_y + (subtitle_lines.len().max(1) as f64 - 1.0) * f * 1.2 + f * 0.6;
    let (_, legend_h) = legend_rows(
        None,
        &entries,
        (margin, legend_top),
        width - 2.0 * margin,
        f,
    );
    let strip_h = if n_varies { f * 1.6 } else { f * 0.4 };
    let frame_top = legend_top + legend_h + strip_h;
    let below_axis = 4.0 + f * 0.9 * 1.05 + f * 1.9;
    let frame_bottom = (height - margin - notes_h - below_axis).max(frame_top + f * 3.0);
    let height = height.max(frame_bottom + below_axis + notes_h + margin);

    // Ranges.
    let (x0, x1) = extent(stats.iter().map(|p| p.x)).unwrap_or((0.0, 1.0));
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { padded(x0, x1) };
    let spread = stats.iter().flat_map(|p| {
        let (lo, hi) = band_at(p, panel.band).unwrap_or((p.stat.mean, p.stat.mean));
        [lo, hi, p.stat.mean]
    });
    let (y0, y1) = extent(spread).unwrap_or((0.0, 1.0));
    let (y0, y1) = padded(y0, y1);
    let y_ticks_w = y_tick_width((y0, y1), frame_bottom - frame_top, f * 0.9);
    let left = margin + f * 1.3 + y_ticks_w + 11.0;
    let frame: Rect = (left, frame_top, width - margin, frame_bottom);
    let axes = Axes::new(frame, (x0, x1), (y0, y1));

    let (size_w, size_h) = style.size_attrs(width, height);
    let mut doc = SvgDoc::sized(width, height, (&size_w, &size_h));
    hatch_pattern(&mut doc);
    draw_headings(
        &mut doc,
        width / 2.0,
        f,
        (&title_lines, title_y),
        (&subtitle_lines, subtitle_y),
    );
    legend_rows(
        Some(&mut doc),
        &entries,
        (margin, legend_top),
        width - 2.0 * margin,
        f,
    );

    // The marked bookkeeping interval goes under the data.
    if let Some((a, b)) = panel.kink {
        let (pa, _) = axes.px((a.max(x0), y0));
        let (pb, _) = axes.px((b.min(x1), y0));
        doc.rect(
            (pa, frame.1),
            ((pb - pa).max(2.0), frame.3 - frame.1),
            &[
                ("fill", "url(#hatch)"),
                ("class", "bookkeeping"),
                ("data-from", &num(a)),
                ("data-to", &num(b)),
            ],
        );
    }
    axes.draw(&mut doc, &panel.x_label, &panel.y_label, f, true);

    doc.open_group(&[("class", "band")]);
    for run in runs(&panel.points, |p| band_at(p, panel.band).is_some()) {
        let edge = |p: &Point| band_at(p, panel.band).unwrap_or((p.stat.mean, p.stat.mean));
        let upper = run.iter().map(|p| axes.px((p.x, edge(p).1)));
        let lower = run.iter().rev().map(|p| axes.px((p.x, edge(p).0)));
        let pts: Vec<(f64, f64)> = upper.chain(lower).collect();
        let kind = match panel.band {
            Band::Sd => "sd",
            Band::Range => "range",
        };
        doc.polygon(
            &super::svg::points_text(&pts),
            &[("fill", ink), ("fill-opacity", "0.22"), ("data-band", kind)],
        );
    }
    doc.close_group();
    doc.open_group(&[("class", "mean")]);
    for run in runs(&panel.points, |_| true) {
        let pts: Vec<(f64, f64)> = run.iter().map(|p| axes.px((p.x, p.stat.mean))).collect();
        if pts.len() > 1 {
            doc.polyline(
                &pts,
                &[
                    ("fill", "none"),
                    ("stroke", ink),
                    ("stroke-width", "2"),
                    ("class", "mean-line"),
                ],
            );
        }
    }
    for p in &stats {
        let n = p.stat.n.to_string();
        let x = num(p.x);
        let mean = super::svg::value(p.stat.mean);
        doc.circle(
            axes.px((p.x, p.stat.mean)),
            f * 0.2,
            &[
                ("fill", ink),
                ("class", "mean-point"),
                ("data-n", &n),
                ("data-x", &x),
                ("data-mean", &mean),
            ],
        );
    }
    doc.close_group();

    if n_varies {
        draw_n_strip(&mut doc, &axes, &n_changes(&panel.points), f);
    }

    doc.open_group(&[
        ("class", "notes"),
        ("font-size", &num(note_font)),
        ("fill", "#333"),
    ]);
    let mut y = frame.3 + below_axis + note_font * 1.05;
    for line in &note_lines {
        doc.text((margin, y), line, &[("class", "note")]);
        y += note_font * 1.3;
    }
    doc.close_group();
    doc.finish()
}

/// n above the frame at each change, staggered onto a second row where two would touch.
fn draw_n_strip(doc: &mut SvgDoc, axes: &Axes, changes: &[(f64, usize)], f: f64) {
    let font = f * 0.8;
    let base = axes.frame.1 - f * 0.35;
    doc.open_group(&[
        ("class", "n-strip"),
        ("font-size", &num(font)),
        ("fill", "#333"),
    ]);
    // Where n changes the mean is over other specimens: a dotted line says where.
    for (x, _) in changes.iter().skip(1) {
        let (px, _) = axes.px((*x, axes.y.0));
        doc.line(
            (px, axes.frame.1),
            (px, axes.frame.3),
            &[
                ("stroke", "#888"),
                ("stroke-dasharray", "1.5 3"),
                ("class", "n-change"),
            ],
        );
    }
    let mut last_right = [f64::NEG_INFINITY; 2];
    for (x, n) in changes {
        let (px, _) = axes.px((*x, axes.y.0));
        let text = format!("n = {n}");
        let w = text_width(&text, font);
        // Centred on its change, but within the frame: not over the y tick labels, not off
        // the canvas.
        let left = (px - w / 2.0).min(axes.frame.2 - w).max(axes.frame.0);
        let row = if left > last_right[0] + 2.0 { 0 } else { 1 };
        last_right[row] = left + w;
        // Rows a text box apart (its height and descender), so they never touch.
        let y = base - row as f64 * font * 1.3;
        doc.line(
            (px, axes.frame.1),
            (px, axes.frame.1 + f * 0.4),
            &[("stroke", "#333")],
        );
        doc.text(
            (left, y),
            &text,
            &[("class", "n-label"), ("data-n", &n.to_string())],
        );
    }
    doc.close_group();
}

/// `text` with a lower-case first letter unless its first word is an acronym ("LP").
fn lower_first(text: &str) -> String {
    let first_word = text.split_whitespace().next().unwrap_or("");
    if first_word.chars().skip(1).any(char::is_uppercase) {
        return text.to_owned();
    }
    let mut c = text.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => String::new(),
    }
}

/// A driver value as printed in a note: at most three decimals, no trailing zeros.
fn short_number(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{attr, elements, parse, texts};
    use linkage_core::mechanism::{LandmarkDef, MechanismError, ParameterDef, Specimen};

    struct Stub;
    const STEPS: &[Quantity] = &[
        Quantity::new(
            "input_rotation_deg",
            "deg",
            "Input rotation since rest",
            Some("Input rotation"),
        ),
        Quantity::new("gape", "length", "Gape, tip to tip", None),
        Quantity::new("kt", "1", "Kinematic transmission", Some("KT")),
    ];
    impl Mechanism for Stub {
        fn id(&self) -> &str {
            "stub"
        }
        fn description(&self) -> &str {
            "test"
        }
        fn landmarks(&self) -> &[LandmarkDef] {
            &[]
        }
        fn parameters(&self) -> &[ParameterDef] {
            &[]
        }
        fn summary_quantities(&self) -> &[Quantity] {
            &[]
        }
        fn step_quantities(&self) -> &[Quantity] {
            STEPS
        }
        fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> {
            Ok(Report::default())
        }
    }

    const STEP_COUNT: usize = 11;

    /// Eleven steps of a driver 0..30 deg; `gap` leaves the gape out at step 5.
    fn report(k: f64, gap: bool) -> Report {
        driven(k, gap, 3.0, STEP_COUNT)
    }

    fn driven(k: f64, gap: bool, step_deg: f64, steps: usize) -> Report {
        let mut r = Report::with_step_keys(["input_rotation_deg", "gape", "kt", "never"]);
        for i in 0..steps {
            let x = i as f64 * step_deg;
            let gape = if gap && i == 5 {
                f64::NAN
            } else {
                1.0 + 0.1 * x * k
            };
            r.push_step([x, gape, 0.5 + 0.01 * x * k, f64::NAN]);
        }
        r
    }

    fn svgs(set: &str, reps: &[Report]) -> Vec<(String, String)> {
        let refs: Vec<&Report> = reps.iter().collect();
        profile_svgs(
            set,
            Some("Aus bus"),
            &Stub,
            &refs,
            "mm",
            &FigureStyle::default(),
        )
    }

    fn mean_points(doc: &roxmltree::Document) -> Vec<(f64, usize)> {
        elements(doc, "circle", |n| {
            n.attribute("class") == Some("mean-point")
        })
        .iter()
        .map(|n| (attr(n, "data-x"), attr(n, "data-n") as usize))
        .collect()
    }

    #[test]
    fn one_file_per_quantity_with_values_named_by_set_and_key() {
        let files = svgs(
            "Cichla sp. A",
            &[report(1.0, false), report(1.2, false), report(0.8, false)],
        );
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        // The driver is the x axis, and the all-absent column gets no file.
        assert_eq!(
            names,
            [
                "profiles-cichla-sp-a-gape.svg",
                "profiles-cichla-sp-a-kt.svg"
            ]
        );
    }

    #[test]
    fn mean_points_sd_band_and_labels_from_meanings() {
        let files = svgs(
            "set",
            &[report(1.0, false), report(1.2, false), report(0.8, false)],
        );
        let doc = parse(&files[0].1);
        assert_eq!(mean_points(&doc).len(), STEP_COUNT);
        assert!(mean_points(&doc).iter().all(|(_, n)| *n == 3));
        let bands = elements(&doc, "polygon", |n| n.attribute("data-band").is_some());
        assert_eq!(bands.len(), 1);
        assert_eq!(bands[0].attribute("data-band"), Some("sd"));
        let t = texts(&doc);
        for label in [
            "Gape",
            "Gape (mm)",
            "Input rotation (°)",
            "mean (n = 3)",
            "± 1 SD",
        ] {
            assert!(t.contains(&label.to_owned()), "{label} missing in {t:?}");
        }
        assert!(
            t.iter()
                .any(|s| s.contains("Aus bus") && s.contains("set set"))
        );
        // Never a raw key, never a spurious decimal on a tick of step 5 or 10.
        assert!(!t.iter().any(|s| s.contains("input_rotation_deg")), "{t:?}");
        assert!(!t.iter().any(|s| s.ends_with(".0")), "{t:?}");
        let kt = parse(&files[1].1);
        assert!(texts(&kt).contains(&"KT".to_owned()));
    }

    #[test]
    fn a_single_specimen_draws_the_mean_only() {
        let files = svgs("one", &[report(1.0, false)]);
        let doc = parse(&files[0].1);
        assert!(elements(&doc, "polygon", |n| n.attribute("data-band").is_some()).is_empty());
        assert_eq!(mean_points(&doc).len(), STEP_COUNT);
        let t = texts(&doc);
        assert!(t.contains(&"mean (n = 1)".to_owned()) && !t.contains(&"± 1 SD".to_owned()));
    }

    #[test]
    fn absent_cells_break_the_line_and_band() {
        let files = svgs("gaps", &[report(1.0, true), report(1.1, true)]);
        let doc = parse(&files[0].1);
        assert_eq!(mean_points(&doc).len(), STEP_COUNT - 1);
        assert_eq!(
            elements(&doc, "polygon", |n| n.attribute("data-band").is_some()).len(),
            2
        );
        assert_eq!(
            elements(&doc, "polyline", |n| n.attribute("class")
                == Some("mean-line"))
            .len(),
            2
        );
    }

    /// Issue 11 item 3: two specimens, one driven 0-30° in 3° steps, one 0-20° in 1° steps.
    /// By step index the old figure averaged 3° with 1° (and 30° with nothing said); on the
    /// driver each point pairs like with like, n drops to 1 past 20° with no band there.
    #[test]
    fn profiles_average_on_the_driver_value_not_the_step_index() {
        let a = driven(1.0, false, 3.0, 11); // 0, 3, ..., 30
        let b = driven(1.0, false, 1.0, 21); // 0, 1, ..., 20
        let files = svgs("mixed", &[a, b]);
        let doc = parse(&files[0].1);
        let points = mean_points(&doc);
        // The union of driver values: 0..20 every degree, then 21, 24, 27, 30.
        let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        assert_eq!(xs.len(), 21 + 4, "{xs:?}");
        for (x, n) in &points {
            let want = if *x <= 20.0 { 2 } else { 1 };
            assert_eq!(*n, want, "n at {x}");
        }
        // Same slope for both: the mean at any driver value is the value itself, so every
        // mean point lies on one straight line (step-index pairing would bend it).
        let circles = elements(&doc, "circle", |n| {
            n.attribute("class") == Some("mean-point")
        });
        let px: Vec<(f64, f64)> = circles
            .iter()
            .map(|c| (attr(c, "cx"), attr(c, "cy")))
            .collect();
        let (p0, p1) = (px[0], px[px.len() - 1]);
        for p in &px {
            let t = (p.0 - p0.0) / (p1.0 - p0.0);
            let y = p0.1 + t * (p1.1 - p0.1);
            assert!((p.1 - y).abs() < 0.05, "{p:?} off the line");
        }
        // n varies: printed at each change, and the legend says the range.
        let n_labels: Vec<String> =
            elements(&doc, "text", |n| n.attribute("class") == Some("n-label"))
                .iter()
                .map(|n| n.text().unwrap_or("").to_owned())
                .collect();
        assert_eq!(n_labels, ["n = 2", "n = 1"]);
        assert!(texts(&doc).iter().any(|t| t.starts_with("mean (n = 1–2")));
        let changes = elements(&doc, "line", |n| n.attribute("class") == Some("n-change"));
        assert_eq!(changes.len(), 1, "a dotted line where n drops");
        // No band where n = 1: the band's right edge stops at 20°.
        let band = elements(&doc, "polygon", |n| n.attribute("data-band").is_some());
        assert_eq!(band.len(), 1);
        let right = crate::test_support::points(&band[0])
            .iter()
            .map(|p| p.0)
            .fold(f64::MIN, f64::max);
        let at_20 = px[20].0;
        assert!((right - at_20).abs() < 0.05, "{right} vs {at_20}");
    }

    #[test]
    fn a_band_that_would_cross_zero_becomes_the_range() {
        // Forces that are never negative, with a spread larger than the mean at the start.
        let make = |scale: f64| {
            let mut r = Report::with_step_keys(["input_rotation_deg", "gape"]);
            for i in 0..5 {
                r.push_step([i as f64, scale * (0.05 + i as f64)]);
            }
            r
        };
        let files = svgs("bound", &[make(0.01), make(1.0), make(3.0)]);
        let doc = parse(&files[0].1);
        let band = elements(&doc, "polygon", |n| n.attribute("data-band").is_some());
        assert_eq!(band[0].attribute("data-band"), Some("range"));
        let t = texts(&doc);
        assert!(t.contains(&"range (min–max), see note".to_owned()), "{t:?}");
        assert!(t.iter().any(|s| s.starts_with("Band: range")), "{t:?}");
    }

    #[test]
    fn the_pharyngomodel_bookkeeping_step_is_marked() {
        let make = |mode: &str, jump: f64| {
            let mut r = Report::with_step_keys([
                "input_rotation_deg",
                "gape",
                "kt",
                "insertion_angle_drift_deg",
            ]);
            r.push_label("insertion_angles", mode.to_owned());
            for i in 0..8 {
                let x = i as f64 * 0.5;
                let kinked = if i == 0 { 2.0 } else { 2.0 - jump + 0.01 * x };
                let drift = if i == 0 { 0.0 } else { -6.0 + x };
                r.push_step([x, kinked, 0.5 + 0.01 * x, drift]);
            }
            r
        };
        let files = svgs(
            "fish",
            &[make("pharyngomodel", 0.3), make("pharyngomodel", 0.2)],
        );
        let gape = parse(&files[0].1);
        let marked = elements(&gape, "rect", |n| {
            n.attribute("class") == Some("bookkeeping")
        });
        assert_eq!(marked.len(), 1);
        assert_eq!(
            (attr(&marked[0], "data-from"), attr(&marked[0], "data-to")),
            (0.0, 0.5)
        );
        assert!(texts(&gape).iter().any(|t| t.contains("rule R1")));
        // A smooth column is not marked, and neither is the geometric mode.
        let kt = parse(&files[1].1);
        assert!(elements(&kt, "rect", |n| n.attribute("class") == Some("bookkeeping")).is_empty());
        let geometric = svgs("fish", &[make("geometric", 0.3)]);
        let g = parse(&geometric[0].1);
        assert!(elements(&g, "rect", |n| n.attribute("class") == Some("bookkeeping")).is_empty());
    }

    #[test]
    fn size_and_font_follow_the_style() {
        let reps = [report(1.0, false), report(1.2, false)];
        let refs: Vec<&Report> = reps.iter().collect();
        let style = FigureStyle {
            width: Some(crate::parse_length("85mm").unwrap()),
            height: None,
            font_pt: 7.0,
        };
        let files = profile_svgs("s", None, &Stub, &refs, "mm", &style);
        let doc = parse(&files[0].1);
        let root = doc.root_element();
        assert_eq!(root.attribute("width"), Some("85mm"));
        assert!(root.attribute("height").unwrap().ends_with("mm"));
        let title = elements(&doc, "text", |n| n.attribute("class") == Some("title"))[0];
        assert!((attr(&title, "font-size") - 7.0 * 96.0 / 72.0 * 1.2).abs() < 0.01);
    }

    #[test]
    fn odd_sets_give_no_files_or_small_ones() {
        assert!(svgs("none", &[]).is_empty());
        assert!(svgs("blank", &[Report::default()]).is_empty());
        // Specimens of different lengths, and a flat profile (zero range).
        let mut short = Report::with_step_keys(["input_rotation_deg", "gape"]);
        short.push_step([0.0, 1.0]);
        let mut long = Report::with_step_keys(["input_rotation_deg", "gape"]);
        long.push_step([0.0, 1.0]);
        long.push_step([0.0, 1.0]);
        let files = svgs("odd", &[short, long]);
        assert_eq!(files.len(), 1);
        parse(&files[0].1);
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let mut r = Report::with_step_keys(["input_rotation_deg", "gape", "kt"]);
        r.push_step([0.0, f64::MAX, 1e-300]);
        r.push_step([1e-300, -f64::MAX, 2e-300]);
        r.push_step([f64::MAX, 0.0, -1e-300]);
        for (_, svg) in svgs("huge", &[r.clone(), r]) {
            let doc = parse(&svg);
            assert!(!svg.contains("NaN") && !svg.contains("inf"));
            drop(doc);
        }
    }

    #[test]
    fn reports_with_another_driver_are_left_out() {
        let mut other = Report::with_step_keys(["time", "gape"]);
        other.push_step([0.0, 100.0]);
        let files = svgs("mixed", &[report(1.0, false), other]);
        let t = texts(&parse(&files[0].1));
        assert!(t.contains(&"mean (n = 1)".to_owned()), "{t:?}");
    }

    #[test]
    fn file_names_never_repeat() {
        let mut r = Report::with_step_keys(["input_rotation_deg", "Gape", "gape", "GAPE"]);
        r.push_step([0.0, 1.0, 2.0, 3.0]);
        let names: Vec<String> = svgs("s", &[r]).into_iter().map(|(n, _)| n).collect();
        assert_eq!(
            names,
            [
                "profiles-s-gape.svg",
                "profiles-s-gape-2.svg",
                "profiles-s-gape-3.svg"
            ]
        );
    }

    #[test]
    fn interpolation_stays_inside_a_specimen() {
        let c = vec![
            (0.0, Some(0.0)),
            (2.0, Some(2.0)),
            (4.0, None),
            (6.0, Some(6.0)),
        ];
        assert_eq!(value_at(&c, 1.0, 1e-9), Some(1.0));
        assert_eq!(value_at(&c, 2.0, 1e-9), Some(2.0));
        assert_eq!(value_at(&c, 3.0, 1e-9), None, "next to an absent cell");
        assert_eq!(value_at(&c, 7.0, 1e-9), None, "outside the range");
        assert_eq!(short_number(0.5), "0.5");
        assert_eq!(humanise("gape_change"), "Gape change");
        assert_eq!(
            lower_first("Rotation of the input"),
            "rotation of the input"
        );
        assert_eq!(lower_first("LP shortening"), "LP shortening");
    }
}
