//! The survey figure: a summary value (KT) by group and mechanism, one row per group (ordered
//! by its mean) and a sub-row per mechanism: every specimen as an open marker, the mean as a
//! bar, ± SD between specimens as a whisker, ± the measurement SD as a grey band where it was
//! computed, each mechanism in its own colour and marker shape, n at the right of every
//! sub-row. The rows' height follows the font, not the width, so 2 to 60 groups read at 85 mm
//! as at 175 mm; the group column is headed by its own name (`species`, or a grouping column).
//!
//! Groups are labelled by what they are: species (a genus and an epithet, in italics) first;
//! groups that are not a species (a test linkage, a set that names no species) after a dashed
//! line, labelled with their set names and the text the set gives. Whiskers follow the
//! profiles' rule: ± 1 SD unless that would cross zero while no value does, then the range.

use super::chart::{
    Axes, Swatch, TITLE_PITCH, draw_marker, extent, fit_label, legend_rows, padded, step_with_ticks,
};
use super::labels::Rect;
use super::names::fit_names;
use super::stats::mean_sd;
use super::style::{
    FigureStyle, MARKERS, Marker, SERIES_COLOURS, is_taxon, pick, text_width, wrap, wrap_runs,
};
use super::svg::{SvgDoc, drawable, message_svg, num, plain};
use super::ticks::{on_step, tick_label, ticks};

/// One group of the survey: the values of `key` for the specimens of one species under one
/// mechanism (one value per specimen).
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyPoint {
    /// Species (or set) name: one position on the x axis.
    pub species: String,
    /// Mechanism id (`"oral"`, `"pharyngeal"`): one colour.
    pub mechanism: String,
    /// Summary key the values are (`"kt"`).
    pub key: String,
    /// The y-axis label for the key, in the field's words with its unit (`"KT"`,
    /// `"EB4 rotation (deg)"`); `None` labels the axis with the key itself.
    pub axis_label: Option<String>,
    /// One value per specimen; non-finite (and absurdly large) values are ignored.
    pub values: Vec<f64>,
    /// Labels of the sets the values come from (names a group that is not a species).
    pub sets: Vec<String>,
    /// The measurement SD of the group's values (digitization error propagated to `key`,
    /// `jawlink survey --digitization-error`), drawn as a band beside the between-specimen
    /// SD; `None` when it was not computed.
    pub measurement_sd: Option<f64>,
}

/// The figure's title: kinematic transmission for KT keys, else the plotted quantity's name,
/// by the group column (`group_title`, such as `species` or `Lake`) and mechanism.
fn title(rows: &[&SurveyPoint], group_title: &str) -> String {
    let by = plain(group_title);
    match rows.first() {
        Some(r) if !r.key.contains("kt") => {
            let name = r
                .axis_label
                .clone()
                .unwrap_or_else(|| r.key.replace('_', " "));
            // The axis label without its unit names the quantity.
            let name = match name.rsplit_once(" (") {
                Some((head, _)) if name.ends_with(')') && !head.is_empty() => head.to_owned(),
                _ => name,
            };
            format!("{} by {by} and mechanism", plain(&name))
        }
        _ => format!("Kinematic transmission (KT) by {by} and mechanism"),
    }
}

/// A series: one mechanism and key, one colour, marker and legend entry.
#[derive(Debug, Clone, PartialEq)]
struct Series {
    mechanism: String,
    key: String,
}

/// One group on the x axis.
#[derive(Debug, Clone, PartialEq)]
struct Group {
    name: String,
    taxon: bool,
    sets: Vec<String>,
}

/// Draws the survey of species in the default style; see [`survey_svg_styled`].
pub fn survey_svg(rows: &[SurveyPoint]) -> String {
    survey_svg_styled(rows, "species", &FigureStyle::default())
}

/// Draws the survey, one row per group (a [`SurveyPoint::species`]: a species, or the
/// value of whatever column groups the specimens, named `group_title`, such as `species` or
/// `lake`) and a sub-row per mechanism: every specimen as an open marker, the mean as a bar,
/// ± 1 SD between specimens as a whisker and, where it was computed, ± the measurement SD as
/// a grey band beside it; n at the right of every sub-row. Species come first, then groups
/// that are not species; within each the largest mean on top. The rows take their height
/// from the font, so 2 to 60 groups read at any width; the figure is as wide as the style
/// asks. Rows with the same group, mechanism and key are pooled; rows without finite values
/// are left out, and a survey with none at all gives a figure saying so.
pub fn survey_svg_styled(rows: &[SurveyPoint], group_title: &str, style: &FigureStyle) -> String {
    let rows: Vec<&SurveyPoint> = rows
        .iter()
        .filter(|r| r.values.iter().any(|v| drawable(*v)))
        .collect();
    if rows.is_empty() {
        return message_svg(&title(&[], group_title), "no values to plot");
    }
    render(&rows, group_title, style, SurveyOrder::Mean)
}

/// How the survey orders its groups (species always before groups that are not species).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SurveyOrder {
    /// The largest mean (of the first mechanism a group has) on top.
    #[default]
    Mean,
    /// In the order the groups first appear in the rows (the `--by` column's order in the
    /// files).
    FirstAppearance,
}

/// The survey with one panel per quantity key (facets), stacked in the order the keys first
/// appear, each with its own value axis, title and legend, the groups ordered by `order` in
/// every panel. A single key gives exactly [`survey_svg_styled`]'s figure (with `order`).
/// Panels take the style's width; a height asked for is shared among the panels in
/// proportion to the height each one's groups need (their rows spread to fill it), and a
/// height smaller than the panels need draws them at their own height, scaled to it as a
/// single panel is.
pub fn survey_svg_faceted(
    rows: &[SurveyPoint],
    group_title: &str,
    style: &FigureStyle,
    order: SurveyOrder,
) -> String {
    let rows: Vec<&SurveyPoint> = rows
        .iter()
        .filter(|r| r.values.iter().any(|v| drawable(*v)))
        .collect();
    if rows.is_empty() {
        return message_svg(&title(&[], group_title), "no values to plot");
    }
    let keys = first_seen(rows.iter().map(|r| r.key.as_str()));
    if keys.len() == 1 {
        return render(&rows, group_title, style, order);
    }
    let of_key =
        |k: &str| -> Vec<&SurveyPoint> { rows.iter().copied().filter(|r| r.key == k).collect() };
    let natural = FigureStyle {
        height: None,
        ..style.clone()
    };
    let mut panels: Vec<String> = keys
        .iter()
        .map(|k| render(&of_key(k), group_title, &natural, order))
        .collect();
    let heights: Vec<f64> = panels.iter().map(|p| view_size(p).1).collect();
    let needed: f64 = heights.iter().sum();
    if let Some(asked) = style
        .height
        .as_ref()
        .filter(|h| h.px > needed && needed > 0.0)
    {
        // Each panel its share of the height asked, so their rows spread alike.
        panels = keys
            .iter()
            .zip(&heights)
            .map(|(k, h)| {
                let px = asked.px * h / needed;
                let share = FigureStyle {
                    height: Some(super::style::Length { svg: num(px), px }),
                    ..style.clone()
                };
                render(&of_key(k), group_title, &share, order)
            })
            .collect();
    }
    stack(&panels, style)
}

/// The width and height of an SVG document's `viewBox`.
fn view_size(svg: &str) -> (f64, f64) {
    let view = svg
        .split_once("viewBox=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map(|(v, _)| {
            v.split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect::<Vec<f64>>()
        })
        .unwrap_or_default();
    match view.as_slice() {
        [_, _, w, h] => (*w, *h),
        _ => (0.0, 0.0),
    }
}

/// SVG documents stacked top to bottom in one, each moved down by the heights above it
/// (`<g class="facet" transform="translate(0 y)">`).
fn stack(panels: &[String], style: &FigureStyle) -> String {
    let size = view_size;
    let width = panels.iter().map(|p| size(p).0).fold(0.0, f64::max);
    let height: f64 = panels.iter().map(|p| size(p).1).sum();
    let (sw, sh) = style.size_attrs(width, height);
    let mut doc = SvgDoc::sized(width, height, (&sw, &sh));
    let mut y = 0.0;
    for (i, p) in panels.iter().enumerate() {
        let body = p
            .split_once('>')
            .map(|(_, rest)| rest)
            .and_then(|rest| rest.rsplit_once("</svg>"))
            .map_or("", |(body, _)| body);
        let at = format!("translate(0 {})", num(y));
        doc.open_group(&[
            ("class", "facet"),
            ("data-facet", &i.to_string()),
            ("transform", &at),
        ]);
        doc.raw(body);
        doc.close_group();
        y += size(p).1;
    }
    doc.finish()
}

fn first_seen<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}

fn series_label(series: &Series, all: &[Series]) -> String {
    // The key is only worth naming when one mechanism appears with several keys.
    if all
        .iter()
        .filter(|s| s.mechanism == series.mechanism)
        .count()
        > 1
    {
        format!("{} {}", series.mechanism, series.key)
    } else {
        series.mechanism.clone()
    }
}

/// The pooled finite values of one group and series.
fn values_of(rows: &[&SurveyPoint], group: &str, s: &Series) -> Vec<f64> {
    rows.iter()
        .filter(|r| plain(&r.species) == group && r.mechanism == s.mechanism && r.key == s.key)
        .flat_map(|r| r.values.iter().copied())
        .filter(|v| drawable(*v))
        .collect()
}

/// Species first (in order of appearance), then the groups that are not species.
fn groups(rows: &[&SurveyPoint]) -> Vec<Group> {
    let names = first_seen(rows.iter().map(|r| plain(&r.species)));
    let mut out: Vec<Group> = names
        .into_iter()
        .map(|name| {
            let sets = first_seen(
                rows.iter()
                    .filter(|r| plain(&r.species) == name)
                    .flat_map(|r| r.sets.iter().cloned()),
            );
            Group {
                taxon: is_taxon(&name),
                name,
                sets,
            }
        })
        .collect();
    out.sort_by_key(|g| !g.taxon);
    out
}

/// One cell: a series within a group, on its sub-row.
struct Cell {
    series: usize,
    /// Row of the group (0 at the top) and sub-row within it.
    row: usize,
    slot: usize,
    values: Vec<f64>,
    /// The measurement SD of the group and series, when it was computed.
    measurement_sd: Option<f64>,
}

/// Height of one sub-row (one mechanism of a group), in font sizes.
const SLOT_EM: f64 = 1.25;
/// Gap between groups, in font sizes.
const GROUP_GAP_EM: f64 = 0.5;
/// The group labels take at most this share of the width (longer names are cut, keeping
/// what tells them apart: [`fit_names`]).
const LABEL_SHARE: f64 = 0.4;

/// The label of a group in its row: a species by name; another group by its name (the text
/// the set gives, or the grouping column's value) and, after a dash, its sets (two at most,
/// then how many more).
fn group_label(g: &Group) -> String {
    if g.taxon || g.sets.is_empty() {
        return g.name.clone();
    }
    let mut sets = g
        .sets
        .iter()
        .take(2)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if g.sets.len() > 2 {
        sets.push_str(&format!(" and {} more sets", g.sets.len() - 2));
    }
    format!("{} — {sets}", g.name)
}

/// The mean of a group's values of the first series it has (to order the rows).
fn order_key(rows: &[&SurveyPoint], g: &Group, series: &[Series]) -> f64 {
    series
        .iter()
        .map(|s| values_of(rows, &g.name, s))
        .find(|v| !v.is_empty())
        .and_then(mean_sd)
        .map_or(f64::NEG_INFINITY, |m| m.mean)
}

fn render(
    rows: &[&SurveyPoint],
    group_title: &str,
    style: &FigureStyle,
    by: SurveyOrder,
) -> String {
    let f = style.font_px();
    let mut groups = groups(rows);
    let series = first_seen(rows.iter().map(|r| Series {
        mechanism: r.mechanism.clone(),
        key: r.key.clone(),
    }));
    // Species first, then the other groups; within each, the largest mean on top.
    let keys: Vec<f64> = groups.iter().map(|g| order_key(rows, g, &series)).collect();
    let mut order: Vec<usize> = (0..groups.len()).collect();
    // (First appearance: `groups` is already in that order, species first.)
    if by == SurveyOrder::Mean {
        order.sort_by(|&a, &b| {
            (!groups[a].taxon)
                .cmp(&!groups[b].taxon)
                .then(keys[b].total_cmp(&keys[a]))
        });
    }
    groups = order.iter().map(|&i| groups[i].clone()).collect();
    let value_keys = first_seen(series.iter().map(|s| s.key.as_str()));
    let x_label = match value_keys.as_slice() {
        [only] => rows
            .iter()
            .find_map(|r| r.axis_label.as_deref())
            .map_or_else(|| plain(only), plain),
        _ => "value".to_owned(),
    };

    // Each (group, series) cell with values, on its sub-row.
    let mut cells: Vec<Cell> = Vec::new();
    let mut slots = vec![0usize; groups.len()];
    for (gi, g) in groups.iter().enumerate() {
        for (k, s) in series.iter().enumerate() {
            let values = values_of(rows, &g.name, s);
            if values.is_empty() {
                continue;
            }
            let measurement_sd = rows
                .iter()
                .filter(|r| {
                    plain(&r.species) == g.name && r.mechanism == s.mechanism && r.key == s.key
                })
                .find_map(|r| r.measurement_sd)
                .filter(|m| drawable(*m) && *m >= 0.0);
            cells.push(Cell {
                series: k,
                row: gi,
                slot: slots[gi],
                values,
                measurement_sd,
            });
            slots[gi] += 1;
        }
    }
    let measured = cells.iter().any(|c| c.measurement_sd.is_some());

    // Whiskers: ± SD unless that crosses a bound no value crosses.
    let all_values = cells.iter().flat_map(|c| c.values.iter().copied());
    let (lo, hi) = extent(all_values).unwrap_or((0.0, 1.0));
    let slack = 1e-9 * lo.abs().max(hi.abs());
    let crosses = cells.iter().any(|c| {
        mean_sd(c.values.iter().copied()).is_some_and(|s| {
            s.sd.is_some_and(|sd| {
                (lo >= 0.0 && s.mean - sd < -slack) || (hi <= 0.0 && s.mean + sd > slack)
            })
        })
    });
    let whisker = |vals: &[f64]| -> Option<(f64, f64, f64)> {
        let s = mean_sd(vals.iter().copied())?;
        let (a, b) = if crosses {
            (s.n > 1).then_some((s.min, s.max))?
        } else {
            let sd = s.sd?;
            (s.mean - sd, s.mean + sd)
        };
        Some((s.mean, a, b))
    };
    let spread = cells.iter().flat_map(|c| {
        let w = whisker(&c.values);
        let m = mean_sd(c.values.iter().copied());
        let band = c
            .measurement_sd
            .zip(m)
            .map(|(sd, m)| [m.mean - sd, m.mean + sd])
            .into_iter()
            .flatten();
        c.values
            .iter()
            .copied()
            .chain(w.into_iter().flat_map(|(_, a, b)| [a, b]))
            .chain(band)
    });
    let (x0, x1) = padded_extent(spread);

    // Layout: title, legend, the rows with the group names on the left and n on the right,
    // the value axis under them, notes.
    let width = style.width_px(640.0);
    let margin = f * 0.9;
    let inner = width - 2.0 * margin;
    let mut entries: Vec<(Swatch, String)> = series
        .iter()
        .enumerate()
        .map(|(k, s)| {
            (
                Swatch::Marker {
                    marker: pick(MARKERS, k, Marker::Circle),
                    colour: pick(SERIES_COLOURS, k, "#0072B2"),
                },
                series_label(s, &series),
            )
        })
        .collect();
    entries.push((
        Swatch::Line {
            colour: "#222",
            width: 1.5,
            dash: None,
        },
        if crosses {
            "mean (bar), whisker: range (see note)".to_owned()
        } else {
            "mean (bar) ± 1 SD between specimens".to_owned()
        },
    ));
    if measured {
        entries.push((
            Swatch::Band {
                colour: MEASUREMENT_INK,
                opacity: 0.55,
            },
            // The long wording where it fits on the legend's row.
            if text_width("mean ± measurement SD (digitization error)", f) + f * 2.2 <= inner {
                "mean ± measurement SD (digitization error)".to_owned()
            } else {
                "mean ± measurement SD".to_owned()
            },
        ));
    }
    let title_text = title(rows, group_title);
    let title_lines = wrap_runs(&[(title_text.as_str(), false)], inner, f * 1.2);
    let title_y = margin + f * 1.2;
    let subtitle_y = title_y + title_lines.len() as f64 * f * TITLE_PITCH - f * 0.25;
    let n_groups = groups.len();
    let n_specimens: usize = cells.iter().map(|c| c.values.len()).sum();
    let subtitle = format!(
        "{n_groups} {}, {n_specimens} specimen values",
        if n_groups == 1 { "group" } else { "groups" }
    );
    let legend_top = subtitle_y + f * 0.6;
    let (_, legend_h) = legend_rows(None, &entries, (margin, legend_top), inner, f);
    let header_y = legend_top + legend_h + f * 1.1;
    let frame_top = header_y + f * 0.5;
    let label_font = f * 0.95;
    let n_font = f * 0.85;
    let label_room = inner * LABEL_SHARE;
    let full: Vec<String> = groups.iter().map(|g| plain(&group_label(g))).collect();
    let labels: Vec<String> = fit_names(&full, label_room, label_font)
        .into_iter()
        // A group's sets cut to nothing leave no dangling dash.
        .map(|l| match l.strip_suffix("—…") {
            Some(head) => head.trim_end().to_owned(),
            None => l,
        })
        .collect();
    let label_w = labels
        .iter()
        .map(|l| text_width(l, label_font))
        .fold(0.0, f64::max)
        // The column's heading may be cut, the labels are not (two would look alike).
        .max(text_width(group_title, f).min(label_room));
    let widest_n = cells
        .iter()
        .map(|c| text_width(&c.values.len().to_string(), n_font))
        .chain(std::iter::once(text_width("n", n_font)))
        .fold(0.0, f64::max);
    let left = margin + label_w + f * 0.6;
    let right = width - margin - widest_n - f * 0.5;
    let slot_h = f * SLOT_EM;
    let group_h: Vec<f64> = slots
        .iter()
        .map(|&k| k.max(1) as f64 * slot_h + f * GROUP_GAP_EM)
        .collect();
    let rows_h: f64 = group_h.iter().sum();
    let note_font = f * 0.85;
    let mut notes: Vec<String> = Vec::new();
    if crosses {
        notes.push(
            "Whiskers: range of the specimens (smallest to largest), because mean ± 1 SD \
             would cross zero, which no value does."
                .to_owned(),
        );
    }
    if measured {
        notes.push(
            "Grey band: mean ± the measurement SD (digitization error propagated by Monte \
             Carlo), beside the whisker of the SD between specimens."
                .to_owned(),
        );
    }
    if groups.iter().any(|g| !g.taxon) && groups.iter().any(|g| g.taxon) {
        notes.push(
            "After the dashed line: groups that are not species, with their sets.".to_owned(),
        );
    }
    let note_lines: Vec<String> = notes
        .iter()
        .flat_map(|n| wrap(n, inner, note_font))
        .collect();
    let below = 4.0 + f * 0.9 * 1.05 + f * 1.9;
    let notes_h = note_lines.len() as f64 * note_font * 1.3;
    let natural_h = frame_top + rows_h + below + notes_h + margin;
    let height = style.height_px(natural_h).max(natural_h);
    // A taller figure than needed spreads the rows.
    let stretch = (height - natural_h) / rows_h.max(1.0) + 1.0;
    let frame_bottom = frame_top + rows_h * stretch;
    let frame: Rect = (left, frame_top, right, frame_bottom);
    let step = step_with_ticks((x0, x1), (((right - left) / 75.0) as usize).clamp(3, 10));
    let axes = Axes::new(frame, (x0, x1), (0.0, 1.0));

    let (size_w, size_h) = style.size_attrs(width, height);
    let mut doc = SvgDoc::sized(width, height, (&size_w, &size_h));
    for (i, line) in title_lines.iter().enumerate() {
        let runs: Vec<(&str, bool)> = line.iter().map(|(t, it)| (t.as_str(), *it)).collect();
        doc.text_runs(
            (width / 2.0, title_y + i as f64 * f * TITLE_PITCH),
            &runs,
            &[
                ("text-anchor", "middle"),
                ("font-size", &num(f * 1.2)),
                ("class", "title"),
            ],
        );
    }
    doc.text(
        (width / 2.0, subtitle_y),
        &subtitle,
        &[
            ("text-anchor", "middle"),
            ("font-size", &num(f * 0.95)),
            ("fill", "#333"),
            ("class", "subtitle"),
        ],
    );
    legend_rows(Some(&mut doc), &entries, (margin, legend_top), inner, f);
    // The group column's name over the labels, n over its column.
    doc.text(
        (margin, header_y),
        &fit_label(&plain(group_title), label_w, f),
        &[("font-size", &num(f)), ("class", "group-title")],
    );
    doc.text(
        (width - margin, header_y),
        "n",
        &[
            ("text-anchor", "end"),
            ("font-size", &num(n_font)),
            ("font-style", "italic"),
        ],
    );
    // Value axis: grid, ticks and their labels, the frame, the axis label.
    let tick_font = f * 0.9;
    doc.open_group(&[
        ("class", "axes"),
        ("font-size", &num(tick_font)),
        ("fill", "#222"),
    ]);
    let tick_at = ticks(x0, x1, step);
    let labelled = label_step(&tick_at, step, &axes, tick_font);
    for x in &tick_at {
        let (px, _) = axes.px((*x, 0.0));
        doc.line((px, frame.1), (px, frame.3), &[("stroke", "#ebebeb")]);
        doc.line((px, frame.3), (px, frame.3 + 4.0), &[("stroke", "#222")]);
        if on_step(*x, labelled) {
            doc.text(
                (px, frame.3 + 4.0 + tick_font * 1.05),
                &tick_label(*x, step),
                &[("text-anchor", "middle"), ("class", "tick x")],
            );
        }
    }
    doc.rect(
        (frame.0, frame.1),
        (frame.2 - frame.0, frame.3 - frame.1),
        &[("fill", "none"), ("stroke", "#222")],
    );
    doc.text(
        (
            (frame.0 + frame.2) / 2.0,
            frame.3 + 4.0 + tick_font * 1.05 + f * 1.5,
        ),
        &fit_label(&x_label, frame.2 - frame.0, f),
        &[
            ("text-anchor", "middle"),
            ("font-size", &num(f)),
            ("class", "axis-label x"),
        ],
    );
    doc.close_group();

    // Rows: the group's name, then each cell's specimens, mean, whisker and measurement band.
    let mut tops = Vec::with_capacity(groups.len());
    let mut y = frame_top;
    for h in &group_h {
        tops.push(y);
        y += h * stretch;
    }
    let slot_y = |row: usize, slot: usize| {
        tops[row] + (f * GROUP_GAP_EM / 2.0 + (slot as f64 + 0.5) * slot_h) * stretch
    };
    if let Some(first_other) = groups.iter().position(|g| !g.taxon).filter(|&i| i > 0) {
        let py = tops[first_other];
        doc.line(
            (margin, py),
            (frame.2, py),
            &[
                ("stroke", "#777"),
                ("stroke-dasharray", "4 3"),
                ("class", "group-divider"),
            ],
        );
    }
    doc.open_group(&[
        ("class", "groups"),
        ("font-size", &num(label_font)),
        ("fill", "#111"),
    ]);
    for (i, g) in groups.iter().enumerate() {
        let k = slots[i].max(1);
        let centre = (slot_y(i, 0) + slot_y(i, k - 1)) / 2.0;
        let mut attrs: Vec<(&str, &str)> = vec![("class", "group-label")];
        if g.taxon {
            attrs.push(("font-style", "italic"));
        }
        doc.text((margin, centre + label_font * 0.35), &labels[i], &attrs);
        if i % 2 == 1 {
            // Every other group shaded lightly, so a row is easy to follow across.
            let h = group_h[i] * stretch;
            doc.rect(
                (frame.0 + 0.5, tops[i]),
                (frame.2 - frame.0 - 1.0, h),
                &[
                    ("fill", "#000"),
                    ("fill-opacity", "0.035"),
                    ("class", "row-shade"),
                ],
            );
        }
    }
    doc.close_group();
    let r = f * 0.3;
    for c in &cells {
        let colour = pick(SERIES_COLOURS, c.series, "#0072B2");
        let marker = pick(MARKERS, c.series, Marker::Circle);
        let label = series_label(&series[c.series], &series);
        let cy = slot_y(c.row, c.slot);
        let half = slot_h * stretch * 0.42;
        doc.open_group(&[
            ("class", "cell"),
            ("data-series", &label),
            ("data-group", &groups[c.row].name),
        ]);
        let stats = mean_sd(c.values.iter().copied());
        if let (Some(sd), Some(m)) = (c.measurement_sd, stats) {
            let (a, b) = (axes.px((m.mean - sd, 0.0)).0, axes.px((m.mean + sd, 0.0)).0);
            doc.rect(
                (a, cy + half * 0.2),
                ((b - a).max(1.0), half * 0.7),
                &[
                    ("fill", MEASUREMENT_INK),
                    ("fill-opacity", "0.55"),
                    ("class", "measurement-sd"),
                    ("data-sd", &num_sig(sd)),
                ],
            );
        }
        for (j, &v) in c.values.iter().enumerate() {
            // Deterministic jitter (golden-ratio sequence) keeps ties visible.
            let dy = ((j as f64 * 0.618_034).fract() - 0.5) * half * 0.9;
            let (px, _) = axes.px((v, 0.0));
            draw_marker(
                &mut doc,
                marker,
                (px, cy - half * 0.35 + dy * 0.5),
                r,
                colour,
                &[("class", "specimen")],
            );
        }
        if let Some((mean, a, b)) =
            whisker(&c.values).or_else(|| stats.map(|s| (s.mean, f64::NAN, f64::NAN)))
        {
            let (mx, _) = axes.px((mean, 0.0));
            doc.line(
                (mx, cy - half),
                (mx, cy + half),
                &[
                    ("stroke", colour),
                    ("stroke-width", "2.5"),
                    ("class", "mean-bar"),
                ],
            );
            if a.is_finite() && b.is_finite() {
                let kind = if crosses { "range" } else { "sd" };
                let (pa, pb) = (axes.px((a, 0.0)).0, axes.px((b, 0.0)).0);
                let cap = half * 0.5;
                for (p, q) in [
                    ((pa, cy), (pb, cy)),
                    ((pa, cy - cap), (pa, cy + cap)),
                    ((pb, cy - cap), (pb, cy + cap)),
                ] {
                    doc.line(
                        p,
                        q,
                        &[
                            ("stroke", colour),
                            ("stroke-width", "1.2"),
                            ("class", "whisker"),
                            ("data-whisker", kind),
                        ],
                    );
                }
            }
        }
        let count = c.values.len().to_string();
        doc.text(
            (width - margin, cy + n_font * 0.35),
            &count,
            &[
                ("text-anchor", "end"),
                ("font-size", &num(n_font)),
                ("fill", "#333"),
                ("class", "n-label"),
                ("data-n", &count),
            ],
        );
        doc.close_group();
    }
    let mut ny = frame.3 + below + note_font * 1.05;
    for line in &note_lines {
        doc.text(
            (margin, ny),
            line,
            &[
                ("class", "note"),
                ("font-size", &num(note_font)),
                ("fill", "#333"),
            ],
        );
        ny += note_font * 1.3;
    }
    doc.finish()
}

/// Ink of the measurement-SD band.
const MEASUREMENT_INK: &str = "#8c8c8c";

/// The step between labelled ticks so that their labels keep apart.
fn label_step(at: &[f64], step: f64, axes: &Axes, font: f64) -> f64 {
    let step_px = match at {
        [a, b, ..] => (axes.px((*b, 0.0)).0 - axes.px((*a, 0.0)).0).abs(),
        _ => return step,
    };
    let widest = at
        .iter()
        .map(|v| text_width(&tick_label(*v, step), font))
        .fold(0.0, f64::max);
    super::ticks::label_step(step, step_px, widest + font * 0.8, at)
}

/// A value with six significant digits, for `data-*` attributes.
fn num_sig(v: f64) -> String {
    format!("{v:.6e}")
        .parse::<f64>()
        .map_or_else(|_| "0".to_owned(), |x| x.to_string())
}

/// The padded extent of finite values (a unit range for none).
fn padded_extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = extent(values.filter(|v| v.is_finite())).unwrap_or((0.0, 1.0));
    padded(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{attr, elements, parse, texts};

    fn row(species: &str, mechanism: &str, key: &str, values: &[f64]) -> SurveyPoint {
        SurveyPoint {
            species: species.into(),
            mechanism: mechanism.into(),
            key: key.into(),
            axis_label: None,
            values: values.to_vec(),
            sets: vec![format!("{mechanism}-set")],
            measurement_sd: None,
        }
    }

    fn rows() -> Vec<SurveyPoint> {
        vec![
            row("Aus bus", "oral", "kt", &[0.6, 0.7, 0.65]),
            row("Aus bus", "pharyngeal", "kt", &[0.5, 0.52]),
            row("Cus dus", "pharyngeal", "kt", &[0.4]),
            row("Cus dus", "oral", "kt", &[f64::NAN]),
        ]
    }

    fn series_of<'a>(doc: &'a roxmltree::Document, label: &str) -> Vec<roxmltree::Node<'a, 'a>> {
        elements(doc, "g", |n| n.attribute("data-series") == Some(label))
    }

    #[test]
    fn every_specimen_is_a_point_with_mean_and_sd_per_group() {
        let svg = survey_svg(&rows());
        let doc = parse(&svg);
        let specimens = elements(&doc, "circle", |n| n.attribute("class") == Some("specimen"));
        let squares = elements(&doc, "rect", |n| n.attribute("class") == Some("specimen"));
        assert_eq!(specimens.len() + squares.len(), 6);
        let bars = elements(&doc, "line", |n| n.attribute("class") == Some("mean-bar"));
        assert_eq!(bars.len(), 3, "one mean bar per group with values");
        // Whiskers (stem and two caps) only where SD is defined: two groups, not Cus dus.
        let whiskers = elements(&doc, "line", |n| n.attribute("data-whisker") == Some("sd"));
        assert_eq!(whiskers.len(), 6);
        let t = texts(&doc);
        for label in [
            "Aus bus",
            "Cus dus",
            "oral",
            "pharyngeal",
            "kt",
            "species",
            "Kinematic transmission (KT) by species and mechanism",
        ] {
            assert!(t.contains(&label.to_owned()), "{label} missing in {t:?}");
        }
        // n under every cell.
        let n: Vec<f64> = elements(&doc, "text", |n| n.attribute("class") == Some("n-label"))
            .iter()
            .map(|n| attr(n, "data-n"))
            .collect();
        assert_eq!(n, [3.0, 2.0, 1.0]);
    }

    #[test]
    fn series_differ_in_colour_and_marker() {
        let svg = survey_svg(&rows());
        let doc = parse(&svg);
        let style = |label: &str| {
            let g = series_of(&doc, label)[0];
            let m = g
                .descendants()
                .find(|n| n.attribute("class") == Some("specimen"))
                .unwrap();
            (
                m.attribute("stroke").unwrap().to_owned(),
                m.attribute("data-marker").unwrap().to_owned(),
            )
        };
        let (a, b) = (style("oral"), style("pharyngeal"));
        assert_ne!(a.0, b.0);
        assert_ne!(a.1, b.1);
    }

    #[test]
    fn oral_and_pharyngeal_of_a_species_share_its_row() {
        let svg = survey_svg(&rows());
        let doc = parse(&svg);
        let ys = |label: &str| -> Vec<(String, f64)> {
            series_of(&doc, label)
                .iter()
                .map(|g| {
                    let bar = g
                        .descendants()
                        .find(|n| n.attribute("class") == Some("mean-bar"))
                        .unwrap();
                    let y = (attr(&bar, "y1") + attr(&bar, "y2")) / 2.0;
                    (g.attribute("data-group").unwrap().to_owned(), y)
                })
                .collect()
        };
        let (oral, pharyngeal) = (ys("oral"), ys("pharyngeal"));
        assert_eq!(oral.len(), 1);
        assert_eq!(pharyngeal.len(), 2);
        // Aus bus: pharyngeal just under oral; Cus dus (lower mean) in the row below.
        assert_eq!(oral[0].0, "Aus bus");
        assert_eq!(pharyngeal[0].0, "Aus bus");
        let gap = pharyngeal[0].1 - oral[0].1;
        assert!(gap > 0.0 && gap < 30.0, "{gap}");
        assert!(pharyngeal[1].1 > pharyngeal[0].1 + gap);
    }

    /// Issue 23 item 2: 2 to 60 groups at 85 and 175 mm: the figure is as wide as asked, no
    /// two texts overlap, none leaves the canvas, every group is named once, the group
    /// column has its own name, and a measurement SD is drawn where it was computed.
    #[test]
    fn many_groups_read_at_85_and_175_mm() {
        use crate::labels::overlap;
        use crate::test_support::{outside_canvas, text_boxes};
        for groups in [2, 16, 36, 60] {
            let rows: Vec<SurveyPoint> = (0..groups)
                .flat_map(|g| {
                    let name = format!("Lake {g} {}", ["north", "Loch Ness basin", "x"][g % 3]);
                    let v = |k: f64| [0.5 + 0.01 * g as f64 + k, 0.52 + k, 0.55 + k, 0.6 + k];
                    let mut oral = row(&name, "oral", "kt", &v(0.0));
                    oral.measurement_sd = Some(0.01);
                    [oral, row(&name, "pharyngeal", "kt", &v(0.2))]
                })
                .collect();
            for width in ["85mm", "175mm"] {
                let style = FigureStyle {
                    width: Some(crate::parse_length(width).unwrap()),
                    height: None,
                    font_pt: 7.0,
                };
                let svg = survey_svg_styled(&rows, "lake", &style);
                let doc = parse(&svg);
                let what = format!("{groups} groups at {width}");
                assert_eq!(doc.root_element().attribute("width"), Some(width), "{what}");
                let boxes = text_boxes(&doc);
                for (i, (ta, a)) in boxes.iter().enumerate() {
                    for (tb, b) in &boxes[i + 1..] {
                        assert_eq!(overlap(*a, *b), 0.0, "{what}: {ta:?} {a:?} on {tb:?} {b:?}");
                    }
                }
                assert!(
                    outside_canvas(&doc).is_empty(),
                    "{what}: {:?}",
                    outside_canvas(&doc)
                );
                let labels = elements(&doc, "text", |n| {
                    n.attribute("class") == Some("group-label")
                });
                assert_eq!(labels.len(), groups, "{what}");
                let t = texts(&doc);
                assert!(
                    t.contains(&"lake".to_owned()),
                    "{what}: group column unnamed"
                );
                assert!(
                    t.iter().any(|s| s.starts_with(&format!("{groups} groups"))),
                    "{what}"
                );
                let bands = elements(&doc, "rect", |n| {
                    n.attribute("class") == Some("measurement-sd")
                });
                assert_eq!(bands.len(), groups, "{what}: one band per oral cell");
                assert!(!svg.contains("NaN"));
            }
        }
        // Without measurement SDs, no band and no legend entry for one.
        let svg = survey_svg(&rows());
        assert!(!svg.contains("measurement-sd") && !svg.contains("measurement SD"));
    }

    /// Issue 23 item 2: several keys give one panel per key, stacked, each with its own
    /// axis; groups in order of first appearance when asked, else by mean; texts of the
    /// stacked panels never overlap or leave the canvas.
    #[test]
    fn one_panel_per_key_and_groups_in_first_appearance_order() {
        use crate::labels::overlap;
        use crate::test_support::{outside_canvas, text_boxes};
        let rows = vec![
            row("Lake b", "oral", "kt", &[0.5, 0.6]),
            row("Lake a", "oral", "kt", &[0.9, 1.0]),
            row("Lake b", "oral", "closing_ma", &[0.2, 0.25]),
            row("Lake a", "oral", "closing_ma", &[0.3]),
        ];
        for width in [None, Some("85mm"), Some("175mm")] {
            let style = FigureStyle {
                width: width.map(|w| crate::parse_length(w).unwrap()),
                ..FigureStyle::default()
            };
            for (order, first) in [
                (SurveyOrder::FirstAppearance, "Lake b"),
                (SurveyOrder::Mean, "Lake a"),
            ] {
                let svg = survey_svg_faceted(&rows, "lake", &style, order);
                let doc = parse(&svg);
                let facets = elements(&doc, "g", |n| n.attribute("class") == Some("facet"));
                assert_eq!(facets.len(), 2);
                let labels: Vec<&str> = elements(&doc, "text", |n| {
                    n.attribute("class") == Some("group-label")
                })
                .iter()
                .filter_map(|n| n.text())
                .collect();
                assert_eq!(labels.len(), 4);
                assert!(labels[0].starts_with(first), "{order:?} {labels:?}");
                assert!(labels[2].starts_with(first), "{order:?} {labels:?}");
                let t = texts(&doc);
                assert!(
                    t.contains(&"kt".to_owned()) && t.contains(&"closing_ma".to_owned()),
                    "{t:?}"
                );
                let boxes = text_boxes(&doc);
                for (i, (ta, a)) in boxes.iter().enumerate() {
                    for (tb, b) in &boxes[i + 1..] {
                        assert_eq!(overlap(*a, *b), 0.0, "{ta:?} on {tb:?}");
                    }
                }
                assert!(
                    outside_canvas(&doc).is_empty(),
                    "{:?}",
                    outside_canvas(&doc)
                );
                if let Some(w) = width {
                    assert_eq!(doc.root_element().attribute("width"), Some(w));
                }
            }
        }
        // A height asked for is shared by the panels: the figure is that tall, and the
        // stretched panels' texts still keep apart.
        let natural = view_size(&survey_svg_faceted(
            &rows,
            "lake",
            &FigureStyle::default(),
            SurveyOrder::Mean,
        ))
        .1;
        let tall = FigureStyle {
            width: Some(crate::parse_length("85mm").unwrap()),
            height: Some(crate::parse_length("120mm").unwrap()),
            ..FigureStyle::default()
        };
        let svg = survey_svg_faceted(&rows, "lake", &tall, SurveyOrder::Mean);
        let (w, h) = view_size(&svg);
        assert!(h > natural, "{h} {natural}");
        assert!((h / w - 120.0 / 85.0).abs() < 0.01, "{w} × {h}");
        let doc = parse(&svg);
        assert_eq!(doc.root_element().attribute("height"), Some("120mm"));
        let boxes = text_boxes(&doc);
        for (i, (ta, a)) in boxes.iter().enumerate() {
            for (tb, b) in &boxes[i + 1..] {
                assert_eq!(overlap(*a, *b), 0.0, "{ta:?} on {tb:?}");
            }
        }
        // One key: the plain figure.
        assert_eq!(
            survey_svg_faceted(
                &rows[..2],
                "lake",
                &FigureStyle::default(),
                SurveyOrder::Mean
            ),
            survey_svg_styled(&rows[..2], "lake", &FigureStyle::default())
        );
    }

    #[test]
    fn groups_that_are_not_species_are_labelled_by_their_sets() {
        let mut r = rows();
        let mut test = row("none (test linkage)", "four-bar", "kt", &[0.39, 0.39]);
        test.sets = vec!["four-bar-crank-rocker".into()];
        r.insert(0, test);
        let svg = survey_svg(&r);
        let doc = parse(&svg);
        let labels: Vec<(String, Option<&str>)> = elements(&doc, "text", |n| {
            n.attribute("class") == Some("group-label")
        })
        .iter()
        .map(|n| (n.text().unwrap_or("").to_owned(), n.attribute("font-style")))
        .collect();
        // Species first, in italics, the larger mean on top; the test linkage last, upright,
        // by its text and (where there is room) its set.
        assert_eq!(labels[0], ("Aus bus".to_owned(), Some("italic")));
        assert_eq!(labels[1], ("Cus dus".to_owned(), Some("italic")));
        assert_eq!(labels[2], ("none (test linkage)".to_owned(), None));
        let wide = FigureStyle {
            width: Some(crate::parse_length("300mm").unwrap()),
            ..FigureStyle::default()
        };
        let wide = survey_svg_styled(&r, "species", &wide);
        assert!(
            texts(&parse(&wide))
                .contains(&"none (test linkage) — four-bar-crank-rocker".to_owned()),
            "{wide}"
        );
        assert_eq!(
            elements(&doc, "line", |n| n.attribute("class")
                == Some("group-divider"))
            .len(),
            1
        );
    }

    #[test]
    fn whiskers_that_would_cross_zero_show_the_range() {
        let svg = survey_svg(&[row(
            "Aus bus",
            "jaw-lever",
            "bite_force",
            &[0.01, 0.02, 2.0],
        )]);
        let doc = parse(&svg);
        assert_eq!(
            elements(&doc, "line", |n| n.attribute("data-whisker")
                == Some("range"))
            .len(),
            3
        );
        assert!(texts(&doc).iter().any(|t| t.starts_with("Whiskers: range")));
    }

    #[test]
    fn groups_pool_and_several_keys_are_named() {
        let svg = survey_svg(&[
            row("A b", "oral", "kt", &[0.5]),
            row("A b", "oral", "kt", &[0.7]),
            row("A b", "oral", "kt_finite", &[0.6, 0.61]),
        ]);
        let doc = parse(&svg);
        let bars = elements(&doc, "line", |n| n.attribute("class") == Some("mean-bar"));
        assert_eq!(bars.len(), 2);
        let t = texts(&doc);
        for label in ["oral kt", "oral kt_finite", "value"] {
            assert!(t.contains(&label.to_owned()), "{label} missing in {t:?}");
        }
    }

    #[test]
    fn odd_names_stay_xml() {
        let svg = survey_svg(&[row("A & <B>\u{1}", "o\"ral", "k't", &[0.5])]);
        let t = texts(&parse(&svg));
        assert!(
            t.iter()
                .any(|s| s.contains("A & <B>") || s.contains("o\"ral-set")),
            "{t:?}"
        );
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let svg = survey_svg(&[
            row("A b", "oral", "kt", &[f64::MAX, -f64::MAX, 0.0]),
            row("B c", "oral", "kt", &[1e-300, 2e-300]),
        ]);
        parse(&svg);
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
    }

    #[test]
    fn nothing_to_plot_still_gives_a_figure() {
        for rows in [
            vec![],
            vec![row("A", "oral", "kt", &[f64::NAN, f64::INFINITY])],
        ] {
            let svg = survey_svg(&rows);
            let doc = parse(&svg);
            assert!(texts(&doc).contains(&"no values to plot".to_owned()));
        }
    }
}
