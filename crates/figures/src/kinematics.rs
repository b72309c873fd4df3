//! Figures of `jawlink kinematics`: every series against frame (one file per series, one
//! line per strike, `trace-<series>.svg`) and output against input rotation of the four-bar
//! (`rotation-<kt link>-input.svg`, the KT link being the output or the
//! coupler), with the model KT of each strike's first frame as a dashed
//! line through the origin. At most [`MAX_STRIKES`] strikes are drawn, so that a large run
//! still gives readable files: when there are more, the strikes drawn are spread evenly across
//! the strikes' groups and within each group ([`evenly_across_groups`]), never the first
//! ones, and the subtitle says how many of how many are drawn.

use super::chart::{Axes, Swatch, extent, legend_rows, padded, slug, y_tick_width};
use super::style::{DASHES, SERIES_COLOURS, pick};
use super::subset::evenly_across_groups;
use super::svg::{SvgDoc, drawable, message_svg, plain};
use kinematics::StrikeKinematics;
use kinematics::scheme::Unit;

/// Strikes drawn per figure (more are subsampled evenly across groups).
pub const MAX_STRIKES: usize = 50;
/// Strikes named in a legend (more are drawn without names).
const LEGEND_STRIKES: usize = 8;
const SIZE: (f64, f64) = (720.0, 440.0);
const FONT_PX: f64 = 13.0;

/// The group of every strike (the input file, the individual, the species), by which a
/// figure with more than [`MAX_STRIKES`] strikes spreads the ones it draws.
#[derive(Debug, Clone, Copy, Default)]
pub struct Groups<'a> {
    /// One label per strike, in the strikes' order; empty (or of another length) when the
    /// strikes are not grouped: then they are one group.
    pub labels: &'a [&'a str],
    /// What the groups are, in the plural, for the subtitle ("input files").
    pub plural: &'a str,
}

impl Groups<'_> {
    /// The label of strike `i`, `""` when the strikes are not grouped.
    fn of(&self, i: usize, n: usize) -> &str {
        if self.labels.len() == n {
            self.labels[i]
        } else {
            ""
        }
    }
}

/// One line of a chart.
struct Line {
    label: String,
    /// Runs of consecutive drawable points (gaps where values are absent).
    runs: Vec<Vec<(f64, f64)>>,
    dashed: bool,
    colour: usize,
}

fn runs(points: impl Iterator<Item = Option<(f64, f64)>>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in points {
        match p.filter(|(x, y)| drawable(*x) && drawable(*y)) {
            Some(p) => out.last_mut().expect("never empty").push(p),
            None if out.last().is_some_and(|r| !r.is_empty()) => out.push(Vec::new()),
            None => {}
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// The strikes a figure draws (at most [`MAX_STRIKES`], spread across groups) and the
/// subtitle that says so: `"3 strikes"`, or `"traces: 50 of 181 strikes, spread evenly across
/// 12 input files"`.
fn drawn<'s>(
    strikes: &[&'s StrikeKinematics],
    labels: &[&str],
    plural: &str,
) -> (Vec<&'s StrikeKinematics>, String) {
    let n = strikes.len();
    let picked = evenly_across_groups(labels, MAX_STRIKES);
    let shown: Vec<&StrikeKinematics> = picked.iter().map(|&i| strikes[i]).collect();
    let noun = |k: usize| if k == 1 { "strike" } else { "strikes" };
    let subtitle = if shown.len() == n {
        format!("{n} {}", noun(n))
    } else {
        let mut groups: Vec<&str> = labels.to_vec();
        groups.sort_unstable();
        groups.dedup();
        let across = match (groups.len(), plural.trim()) {
            (0 | 1, _) => "spread evenly through them".to_owned(),
            (g, "") => format!("spread evenly across {g} groups"),
            (g, p) => format!("spread evenly across {g} {p}"),
        };
        format!("traces: {} of {n} {}, {across}", shown.len(), noun(n))
    };
    (shown, plain(&subtitle))
}

/// One SVG per series: its values against frames since each strike's first frame.
/// Returns `(file name, svg)` in the order of the first strike's series.
///
/// Every strike is drawn up to [`MAX_STRIKES`]; beyond, a subset spread evenly across
/// `groups` (see the module doc), and the subtitle says how many of how many.
pub fn trace_svgs(
    strikes: &[&StrikeKinematics],
    groups: &Groups<'_>,
    units: &str,
) -> Vec<(String, String)> {
    let Some(first) = strikes.first() else {
        return Vec::new();
    };
    let labels: Vec<&str> = (0..strikes.len())
        .map(|i| groups.of(i, strikes.len()))
        .collect();
    let (shown, subtitle) = drawn(strikes, &labels, groups.plural);
    let mut files: Vec<(String, String)> = Vec::new();
    for (i, s) in first.series.iter().enumerate() {
        let lines: Vec<Line> = shown
            .iter()
            .enumerate()
            .filter_map(|(k, strike)| {
                let series = strike.series.get(i).filter(|x| x.name == s.name)?;
                let start = *strike.frames.first()?;
                let angle = series.unit == Unit::Angle;
                let pts = strike.frames.iter().zip(&series.values).map(|(f, v)| {
                    v.map(|v| ((f - start) as f64, if angle { v.to_degrees() } else { v }))
                });
                Some(Line {
                    label: strike.id.clone(),
                    runs: runs(pts),
                    dashed: false,
                    colour: k,
                })
            })
            .collect();
        let unit = if s.unit == Unit::Angle { "deg" } else { units };
        let y_label = plain(&format!("{} ({unit})", s.name));
        let t = plain(&s.name);
        let svg = chart(
            (&t, &subtitle),
            "frames since the strike's first frame",
            &y_label,
            &lines,
        )
        .unwrap_or_else(|e| message_svg(&t, &e));
        let stem = format!("trace-{}", slug(&s.name));
        let mut name = format!("{stem}.svg");
        let mut n = 2;
        while files.iter().any(|(f, _)| *f == name) {
            name = format!("{stem}-{n}.svg");
            n += 1;
        }
        files.push((name, svg));
    }
    files
}

/// Output against input rotation (degrees) of every strike with a four-bar, and the model
/// KT of its first frame as a dashed line from the origin to the opening's input rotation.
/// `None` when no strike has rotations.
/// At most [`MAX_STRIKES`] strikes, spread across `groups` as in [`trace_svgs`].
pub fn rotation_svg(
    strikes: &[&StrikeKinematics],
    groups: &Groups<'_>,
) -> Option<(String, String)> {
    let (with, labels): (Vec<&StrikeKinematics>, Vec<&str>) = strikes
        .iter()
        .enumerate()
        .filter(|(_, s)| s.four_bar.is_some())
        .map(|(i, s)| (*s, groups.of(i, strikes.len())))
        .unzip();
    let (shown, subtitle) = drawn(&with, &labels, groups.plural);
    let mut lines = Vec::new();
    for (k, s) in shown.iter().enumerate() {
        let f = s.four_bar.as_ref().expect("filtered");
        let kt_series = format!("{}_rotation", f.kt_link.name());
        let (Some(input), Some(output)) = (s.series("input_rotation"), s.series(&kt_series)) else {
            continue;
        };
        let pts = input
            .values
            .iter()
            .zip(&output.values)
            .map(|(i, o)| i.zip(*o).map(|(i, o)| (i.to_degrees(), o.to_degrees())));
        lines.push(Line {
            label: s.id.clone(),
            runs: runs(pts),
            dashed: false,
            colour: k,
        });
        if let (Some(turn), Some(out)) = (f.opening_input_rotation, f.model_output_rotation) {
            lines.push(Line {
                label: format!("{} model", s.id),
                runs: vec![vec![(0.0, 0.0), (turn.to_degrees(), out.to_degrees())]],
                dashed: true,
                colour: k,
            });
        }
    }
    if lines.iter().all(|l| l.runs.is_empty()) {
        return None;
    }
    let link = with
        .first()
        .and_then(|s| s.four_bar.as_ref())
        .map_or("output", |f| f.kt_link.name());
    let t = plain(&format!("{link} against input rotation (dashed: model KT)"));
    let y = format!("{link} rotation (deg)");
    let svg = chart((&t, &subtitle), "input rotation (deg)", &y, &lines)
        .unwrap_or_else(|e| message_svg(&t, &e));
    Some((format!("rotation-{link}-input.svg"), svg))
}

fn chart(
    (title, subtitle): (&str, &str),
    x_label: &str,
    y_label: &str,
    lines: &[Line],
) -> Result<String, String> {
    let points = || lines.iter().flat_map(|l| l.runs.iter().flatten());
    let x = extent(points().map(|p| p.0)).ok_or("no values")?;
    let y = extent(points().map(|p| p.1)).ok_or("no values")?;
    let (x, y) = (padded(x.0, x.1), padded(y.0, y.1));
    let (w, h) = SIZE;
    let colour = |i: usize| pick(SERIES_COLOURS, i, "#000000");
    // Strikes take a colour each; a model line takes its strike's colour, dashed.
    let style = |l: &Line| Swatch::Line {
        colour: colour(l.colour),
        width: if l.dashed { 1.2 } else { 2.0 },
        dash: if l.dashed {
            pick(DASHES, 1, Some("6 4"))
        } else {
            None
        },
    };
    let entries: Vec<(Swatch, String)> = if lines.len() <= 2 * LEGEND_STRIKES {
        lines.iter().map(|l| (style(l), plain(&l.label))).collect()
    } else {
        Vec::new()
    };
    let mut doc = SvgDoc::new(w, h);
    doc.text(
        (w / 2.0, 24.0),
        title,
        &[
            ("text-anchor", "middle"),
            ("font-size", "16"),
            ("class", "title"),
        ],
    );
    doc.text(
        (w / 2.0, 42.0),
        subtitle,
        &[
            ("text-anchor", "middle"),
            ("font-size", "12"),
            ("fill", "#333"),
            ("class", "subtitle"),
        ],
    );
    let legend_at = (70.0, 52.0);
    let (_, legend_h) = legend_rows(None, &entries, legend_at, w - 90.0, FONT_PX * 0.9);
    legend_rows(Some(&mut doc), &entries, legend_at, w - 90.0, FONT_PX * 0.9);
    let top = legend_at.1 + legend_h + 10.0;
    let bottom = h - 3.2 * FONT_PX - 8.0;
    let left = 14.0 + 1.6 * FONT_PX + y_tick_width(y, bottom - top, FONT_PX * 0.9);
    let axes = Axes::new((left, top, w - 20.0, bottom), x, y);
    axes.draw(&mut doc, x_label, y_label, FONT_PX, true);
    for line in lines {
        let Swatch::Line {
            colour,
            width,
            dash,
        } = style(line)
        else {
            continue;
        };
        let width = super::svg::num(width);
        let mut attrs = vec![
            ("fill", "none"),
            ("stroke", colour),
            ("stroke-width", width.as_str()),
        ];
        if let Some(d) = dash {
            attrs.push(("stroke-dasharray", d));
        }
        if !line.dashed {
            attrs.push(("class", "strike"));
            attrs.push(("data-strike", line.label.as_str()));
        }
        for run in &line.runs {
            let px: Vec<(f64, f64)> = run.iter().map(|&p| axes.px(p)).collect();
            doc.polyline(&px, &attrs);
            if !line.dashed {
                for p in px {
                    doc.circle(p, 2.2, &[("fill", colour)]);
                }
            }
        }
    }
    Ok(doc.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{parse, texts};
    use kinematics::measure::Series;

    /// A strike of `frames` frames whose gape is `level` throughout.
    fn strike(id: &str, level: f64) -> StrikeKinematics {
        let frames: Vec<i64> = (0..5).collect();
        let values = frames.iter().map(|f| Some(level + *f as f64)).collect();
        StrikeKinematics {
            id: id.to_owned(),
            series: vec![Series::new("gape", Unit::Length, values, &frames)],
            frames,
            ratios: Vec::new(),
            four_bar: None,
            warnings: Vec::new(),
        }
    }

    fn drawn_strikes(svg: &str) -> Vec<String> {
        let doc = parse(svg);
        let mut ids: Vec<String> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("strike"))
            .filter_map(|n| n.attribute("data-strike").map(str::to_owned))
            .collect();
        ids.dedup();
        ids
    }

    /// 181 strikes, the first 150 from one file: the old figure drew the first 50 (all of
    /// the first file) and said "first 50"; now 25 of each file, and the subtitle says so.
    #[test]
    fn many_strikes_are_subsampled_across_groups_and_the_subtitle_says_so() {
        let owned: Vec<StrikeKinematics> = (0..181)
            .map(|i| strike(&format!("s{i}"), f64::from(i)))
            .collect();
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        let files: Vec<&str> = (0..181)
            .map(|i| if i < 150 { "a.csv" } else { "b.csv" })
            .collect();
        let groups = Groups {
            labels: &files,
            plural: "input files",
        };
        let svgs = trace_svgs(&strikes, &groups, "mm");
        assert_eq!(svgs.len(), 1);
        let svg = &svgs[0].1;
        let ids = drawn_strikes(svg);
        assert_eq!(ids.len(), MAX_STRIKES);
        let from_b = ids
            .iter()
            .filter(|id| id[1..].parse::<usize>().unwrap() >= 150)
            .count();
        assert_eq!(from_b, 25, "{ids:?}");
        // Spread within the first file, not its first 25 rows.
        assert!(ids.iter().any(|id| id[1..].parse::<usize>().unwrap() > 120));
        let texts = texts(&parse(svg));
        assert!(
            texts
                .iter()
                .any(|t| t == "traces: 50 of 181 strikes, spread evenly across 2 input files"),
            "{texts:?}"
        );
        assert!(!texts.iter().any(|t| t.contains("first 50")), "{texts:?}");
    }

    #[test]
    fn few_strikes_are_all_drawn_and_counted() {
        let owned = [strike("x", 1.0), strike("y", 2.0), strike("z", 3.0)];
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        let svgs = trace_svgs(&strikes, &Groups::default(), "mm");
        let svg = &svgs[0].1;
        assert_eq!(drawn_strikes(svg), ["x", "y", "z"]);
        assert!(texts(&parse(svg)).iter().any(|t| t == "3 strikes"));
        let one = trace_svgs(&strikes[..1], &Groups::default(), "mm");
        assert!(texts(&parse(&one[0].1)).iter().any(|t| t == "1 strike"));
        // Ungrouped and more than fit: spread through the strikes.
        let owned: Vec<StrikeKinematics> = (0..60).map(|i| strike(&format!("s{i}"), 0.0)).collect();
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        let svg = &trace_svgs(&strikes, &Groups::default(), "mm")[0].1;
        assert!(
            texts(&parse(svg))
                .iter()
                .any(|t| t == "traces: 50 of 60 strikes, spread evenly through them")
        );
        assert!(trace_svgs(&[], &Groups::default(), "mm").is_empty());
        assert!(rotation_svg(&strikes, &Groups::default()).is_none());
    }
}
