//! The survey figure: a summary value (KT) by group and mechanism, every specimen as an open
//! marker with the mean (bar) ± SD (whisker) beside it; within a group the mechanisms stand
//! side by side (oral beside pharyngeal where a species has both), each mechanism in its own
//! colour and marker shape, n printed under every cell.
//!
//! Groups are labelled by what they are: species (a genus and an epithet, in italics) first;
//! groups that are not a species (a test linkage, a set that names no species) after a dashed
//! line, labelled with their set names and the text the set gives. Whiskers follow the
//! profiles' rule: ± 1 SD unless that would cross zero while no value does, then the range.

use super::chart::{
    Axes, Swatch, TITLE_PITCH, draw_marker, extent, legend_rows, padded, y_tick_width,
};
use super::labels::Rect;
use super::stats::mean_sd;
use super::style::{
    FigureStyle, MARKERS, Marker, SERIES_COLOURS, is_taxon, pick, shorten_words, text_width, wrap,
    wrap_runs,
};
use super::svg::{SvgDoc, drawable, message_svg, num, plain};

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
}

const TITLE: &str = "Kinematic transmission (KT) by species and mechanism";

/// The figure's title: [`TITLE`] for KT keys, else the plotted quantity's name.
fn title(rows: &[&SurveyPoint]) -> String {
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
            format!("{} by species and mechanism", plain(&name))
        }
        _ => TITLE.to_owned(),
    }
}
/// Share of a group's slot that its mechanisms fill.
const CLUSTER: f64 = 0.7;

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

/// Draws the survey in the default style; see [`survey_svg_styled`].
pub fn survey_svg(rows: &[SurveyPoint]) -> String {
    survey_svg_styled(rows, &FigureStyle::default())
}

/// Draws the survey; rows with the same species, mechanism and key are pooled. Rows without
/// finite values are left out, and a survey with none at all gives a figure saying so.
pub fn survey_svg_styled(rows: &[SurveyPoint], style: &FigureStyle) -> String {
    let rows: Vec<&SurveyPoint> = rows
        .iter()
        .filter(|r| r.values.iter().any(|v| drawable(*v)))
        .collect();
    if rows.is_empty() {
        return message_svg(TITLE, "no values to plot");
    }
    render(&rows, style)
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

/// One cell: a series within a group, at its x position.
struct Cell {
    series: usize,
    x: f64,
    values: Vec<f64>,
}

fn render(rows: &[&SurveyPoint], style: &FigureStyle) -> String {
    let f = style.font_px();
    let groups = groups(rows);
    let series = first_seen(rows.iter().map(|r| Series {
        mechanism: r.mechanism.clone(),
        key: r.key.clone(),
    }));
    let keys = first_seen(series.iter().map(|s| s.key.as_str()));
    let y_label = match keys.as_slice() {
        [only] => rows
            .iter()
            .find_map(|r| r.axis_label.as_deref())
            .map_or_else(|| plain(only), plain),
        _ => "value".to_owned(),
    };

    // Each (group, series) cell with values, placed within its group's slot.
    let mut cells: Vec<Cell> = Vec::new();
    let mut most = 1;
    for (gi, g) in groups.iter().enumerate() {
        let present: Vec<usize> = (0..series.len())
            .filter(|&k| !values_of(rows, &g.name, &series[k]).is_empty())
            .collect();
        most = most.max(present.len());
        // A lone mechanism is as wide as one of a pair, centred on its group.
        let width = CLUSTER / present.len().max(2) as f64;
        let left = gi as f64 - width * present.len() as f64 / 2.0;
        for (slot, &k) in present.iter().enumerate() {
            cells.push(Cell {
                series: k,
                x: left + width * (slot as f64 + 0.5),
                values: values_of(rows, &g.name, &series[k]),
            });
        }
    }
    let cell_w = CLUSTER / most.max(2) as f64;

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
        c.values
            .iter()
            .copied()
            .chain(w.into_iter().flat_map(|(_, a, b)| [a, b]))
    });
    let (y0, y1) = padded_extent(spread);

    // Layout.
    let n = groups.len();
    let label_font = f;
    let longest = groups
        .iter()
        .flat_map(|g| std::iter::once(g.name.as_str()).chain(g.sets.iter().map(String::as_str)))
        .map(|s| text_width(s, label_font).min(label_font * 14.0))
        .fold(0.0, f64::max);
    let per_group = (longest + f * 1.5)
        .max(f * 2.2 * most as f64 + f * 2.0)
        .max(110.0);
    let natural_w = (per_group * n as f64 + f * 9.0).clamp(560.0, 8000.0);
    let width = style.width_px(natural_w);
    let margin = f * 0.9;
    let height = style.height_px(if style.width.is_some() {
        (width * 0.7).max(f * 26.0)
    } else {
        470.0
    });
    let entries: Vec<(Swatch, String)> = series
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
        .chain(std::iter::once((
            Swatch::Line {
                colour: "#222",
                width: 2.5,
                dash: None,
            },
            if crosses {
                "mean, whisker: range (see note)".to_owned()
            } else {
                "mean ± 1 SD".to_owned()
            },
        )))
        .collect();
    let title_text = title(rows);
    let title_lines = wrap_runs(
        &[(title_text.as_str(), false)],
        width - 2.0 * margin,
        f * 1.2,
    );
    let title_y = margin + f * 1.2;
    let legend_top = title_y + (title_lines.len() as f64 - 1.0) * f * TITLE_PITCH + f * 0.8;
    let (_, legend_h) = legend_rows(
        None,
        &entries,
        (margin, legend_top),
        width - 2.0 * margin,
        f,
    );
    let frame_top = legend_top + legend_h + f * 0.6;
    let note = crosses.then(|| {
        "Whiskers: range of the specimens (smallest to largest), because mean ± 1 SD would \
         cross zero, which no value does."
            .to_owned()
    });
    let note_font = f * 0.85;
    let note_lines = note
        .as_deref()
        .map(|n| wrap(n, width - 2.0 * margin, note_font))
        .unwrap_or_default();
    let slot_px_guess = (width - 2.0 * margin - f * 5.0) / n.max(1) as f64;
    let name_lines = groups
        .iter()
        .map(|g| group_lines(g, slot_px_guess, label_font).len())
        .max()
        .unwrap_or(1);
    let below = f * 0.9 * 1.6 + name_lines as f64 * label_font * 1.25 + f * 1.9;
    let notes_h = note_lines.len() as f64 * note_font * 1.3;
    let frame_bottom = (height - margin - notes_h - below).max(frame_top + f * 4.0);
    let height = height.max(frame_bottom + below + notes_h + margin);
    let y_ticks_w = y_tick_width((y0, y1), frame_bottom - frame_top, f * 0.9);
    let left = margin + f * 1.3 + y_ticks_w + 11.0;
    let frame: Rect = (left, frame_top, width - margin, frame_bottom);
    let axes = Axes::new(frame, (-0.5, n as f64 - 0.5), (y0, y1));
    let slot_px = (frame.2 - frame.0) / n.max(1) as f64;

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
    legend_rows(
        Some(&mut doc),
        &entries,
        (margin, legend_top),
        width - 2.0 * margin,
        f,
    );
    let x_title = if groups.iter().all(|g| g.taxon) {
        "species"
    } else if groups.iter().all(|g| !g.taxon) {
        "groups that are not species (by set)"
    } else {
        "species | after the dashed line: not species (by set)"
    };
    let x_title = super::chart::fit_label(x_title, frame.2 - frame.0, f);
    axes.draw(&mut doc, "", &y_label, f, false);
    // The axis title goes under the group names, not where the ticks would be.
    doc.text(
        ((frame.0 + frame.2) / 2.0, frame.3 + below - f * 0.5),
        &x_title,
        &[
            ("text-anchor", "middle"),
            ("font-size", &num(f)),
            ("class", "axis-label x"),
        ],
    );
    if let Some(first_other) = groups.iter().position(|g| !g.taxon).filter(|&i| i > 0) {
        let (px, _) = axes.px((first_other as f64 - 0.5, y0));
        doc.line(
            (px, frame.1),
            (px, frame.3 + below - f * 1.9),
            &[
                ("stroke", "#777"),
                ("stroke-dasharray", "4 3"),
                ("class", "group-divider"),
            ],
        );
    }

    // Specimens and mean ± whisker per cell.
    let r = f * 0.3;
    for c in &cells {
        let colour = pick(SERIES_COLOURS, c.series, "#0072B2");
        let marker = pick(MARKERS, c.series, Marker::Circle);
        let label = series_label(&series[c.series], &series);
        doc.open_group(&[("class", "cell"), ("data-series", &label)]);
        for (j, &y) in c.values.iter().enumerate() {
            // Deterministic jitter (golden-ratio sequence) keeps ties visible.
            let dx = ((j as f64 * 0.618_034).fract() - 0.5) * 0.2 * cell_w;
            let at = axes.px((c.x - 0.15 * cell_w + dx, y));
            draw_marker(&mut doc, marker, at, r, colour, &[("class", "specimen")]);
        }
        if let Some((mean, a, b)) = whisker(&c.values)
            .or_else(|| mean_sd(c.values.iter().copied()).map(|s| (s.mean, f64::NAN, f64::NAN)))
        {
            let cx = c.x + 0.2 * cell_w;
            let half = 0.16 * cell_w;
            let (l, m) = (axes.px((cx - half, mean)), axes.px((cx + half, mean)));
            doc.line(
                l,
                m,
                &[
                    ("stroke", colour),
                    ("stroke-width", "2.5"),
                    ("class", "mean-bar"),
                ],
            );
            if a.is_finite() && b.is_finite() {
                let cap = half * 0.5;
                let kind = if crosses { "range" } else { "sd" };
                let ends = [
                    ((cx, a), (cx, b)),
                    ((cx - cap, a), (cx + cap, a)),
                    ((cx - cap, b), (cx + cap, b)),
                ];
                for (p, q) in ends {
                    doc.line(
                        axes.px(p),
                        axes.px(q),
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
        doc.close_group();
    }

    // n under every cell, then the group names.
    let n_y = frame.3 + f * 0.9 * 1.3;
    doc.open_group(&[
        ("class", "n-row"),
        ("font-size", &num(f * 0.85)),
        ("fill", "#333"),
    ]);
    doc.text(
        (frame.0 - 7.0, n_y),
        "n",
        &[("text-anchor", "end"), ("font-style", "italic")],
    );
    for c in &cells {
        let (px, _) = axes.px((c.x, y0));
        let count = c.values.len().to_string();
        doc.text(
            (px, n_y),
            &count,
            &[
                ("text-anchor", "middle"),
                ("class", "n-label"),
                ("data-n", &count),
            ],
        );
    }
    doc.close_group();
    doc.open_group(&[
        ("class", "groups"),
        ("font-size", &num(label_font)),
        ("fill", "#111"),
    ]);
    for (i, g) in groups.iter().enumerate() {
        let (px, _) = axes.px((i as f64, y0));
        let mut y = n_y + label_font * 1.4;
        for (line, italic, grey) in group_lines(g, slot_px, label_font) {
            let mut attrs: Vec<(&str, &str)> =
                vec![("text-anchor", "middle"), ("class", "group-label")];
            if italic {
                attrs.push(("font-style", "italic"));
            }
            if grey {
                attrs.push(("fill", "#555"));
            }
            doc.text((px, y), &line, &attrs);
            y += label_font * 1.25;
        }
    }
    doc.close_group();
    let mut y = frame.3 + below + note_font * 1.05;
    for line in &note_lines {
        doc.text(
            (margin, y),
            line,
            &[
                ("class", "note"),
                ("font-size", &num(note_font)),
                ("fill", "#333"),
            ],
        );
        y += note_font * 1.3;
    }
    doc.finish()
}

/// The lines naming a group under the axis: a species in italics; another group by its
/// set names, then the text the set gives for species in grey. Names wrap at spaces and
/// after hyphens, two lines each at most.
fn group_lines(g: &Group, slot_px: f64, font: f64) -> Vec<(String, bool, bool)> {
    let width = slot_px * 0.95;
    let lines = |s: &str| -> Vec<String> {
        let mut out = wrap_hyphenated(s, width, font);
        if out.len() > 2 {
            let rest = out[1..].join(" ");
            out.truncate(1);
            let max_chars = ((width / (font * 0.6)) as usize).max(6);
            out.push(shorten_words(&rest, max_chars));
        }
        out
    };
    if g.taxon || g.sets.is_empty() {
        return lines(&g.name)
            .into_iter()
            .map(|l| (l, g.taxon, false))
            .collect();
    }
    let mut out: Vec<(String, bool, bool)> = g
        .sets
        .iter()
        .take(2)
        .flat_map(|s| lines(s))
        .map(|l| (l, false, false))
        .collect();
    if g.sets.len() > 2 {
        out.push((format!("and {} more sets", g.sets.len() - 2), false, true));
    }
    out.extend(lines(&g.name).into_iter().map(|l| (l, false, true)));
    out
}

/// [`wrap`] that may also break after a hyphen (set names such as
/// `four-bar-crank-rocker`).
fn wrap_hyphenated(text: &str, width_px: f64, font_px: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let mut pieces: Vec<String> = word.split_inclusive('-').map(str::to_owned).collect();
        if let Some(first) = pieces.first_mut() {
            if !line.is_empty() {
                first.insert(0, ' ');
            }
        }
        for piece in pieces {
            let trial = format!("{line}{piece}");
            if !line.is_empty() && text_width(trial.trim(), font_px) > width_px {
                lines.push(std::mem::take(&mut line));
                line = piece.trim_start().to_owned();
            } else {
                line = trial;
            }
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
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
            TITLE,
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
    fn oral_stands_beside_pharyngeal_within_a_species() {
        let svg = survey_svg(&rows());
        let doc = parse(&svg);
        let xs = |label: &str| -> Vec<f64> {
            series_of(&doc, label)
                .iter()
                .flat_map(|g| g.descendants())
                .filter(|n| n.attribute("class") == Some("specimen"))
                .map(|n| {
                    n.attribute("cx")
                        .map_or_else(|| attr(&n, "x"), |v| v.parse().unwrap())
                })
                .collect()
        };
        let (oral, pharyngeal) = (xs("oral"), xs("pharyngeal"));
        assert_eq!((oral.len(), pharyngeal.len()), (3, 3));
        let max_oral = oral.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            pharyngeal[..2]
                .iter()
                .all(|&x| x > max_oral && x < pharyngeal[2])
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
        // Species first, in italics; the test linkage last, by its set, upright.
        assert_eq!(labels[0], ("Aus bus".to_owned(), Some("italic")));
        assert_eq!(labels[1], ("Cus dus".to_owned(), Some("italic")));
        assert_eq!(labels[2], ("four-bar-crank-rocker".to_owned(), None));
        assert_eq!(labels[3].0, "none (test linkage)");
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
    fn set_names_wrap_after_hyphens() {
        let lines = wrap_hyphenated("four-bar-crank-rocker", 70.0, 12.0);
        assert!(lines.len() > 1, "{lines:?}");
        assert_eq!(lines.concat(), "four-bar-crank-rocker");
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
