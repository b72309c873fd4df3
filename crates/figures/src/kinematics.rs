//! Figures of `jawlink kinematics`: every series against frame (one file per series, one
//! line per strike, `trace-<series>.svg`) and output against input rotation of the four-bar
//! (`rotation-<kt link>-input.svg`, the KT link being the output or the
//! coupler), with the model KT of each strike's first frame as a dashed
//! line through the origin. At most [`MAX_STRIKES`] strikes are drawn (the first ones), so
//! that a large run still gives readable files.

use super::chart::{Axes, Swatch, extent, legend_rows, padded, slug, y_tick_width};
use super::style::{DASHES, SERIES_COLOURS, pick};
use super::svg::{SvgDoc, drawable, message_svg, plain};
use kinematics::StrikeKinematics;
use kinematics::scheme::Unit;

/// Strikes drawn per figure.
pub const MAX_STRIKES: usize = 50;
/// Strikes named in a legend (more are drawn without names).
const LEGEND_STRIKES: usize = 8;
const SIZE: (f64, f64) = (720.0, 440.0);
const FONT_PX: f64 = 13.0;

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

fn title(what: &str, total: usize) -> String {
    if total > MAX_STRIKES {
        plain(&format!("{what} (first {MAX_STRIKES} of {total} strikes)"))
    } else {
        plain(what)
    }
}

/// One SVG per series: its values against frames since each strike's first frame.
/// Returns `(file name, svg)` in the order of the first strike's series.
pub fn trace_svgs(strikes: &[&StrikeKinematics], units: &str) -> Vec<(String, String)> {
    let Some(first) = strikes.first() else {
        return Vec::new();
    };
    let shown = &strikes[..strikes.len().min(MAX_STRIKES)];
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
        let t = title(&s.name, strikes.len());
        let svg = chart(
            &t,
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
pub fn rotation_svg(strikes: &[&StrikeKinematics]) -> Option<(String, String)> {
    let with: Vec<&&StrikeKinematics> = strikes.iter().filter(|s| s.four_bar.is_some()).collect();
    let shown = &with[..with.len().min(MAX_STRIKES)];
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
    let t = title(
        &format!("{link} against input rotation (dashed: model KT)"),
        with.len(),
    );
    let y = format!("{link} rotation (deg)");
    let svg = chart(&t, "input rotation (deg)", &y, &lines).unwrap_or_else(|e| message_svg(&t, &e));
    Some((format!("rotation-{link}-input.svg"), svg))
}

fn chart(title: &str, x_label: &str, y_label: &str, lines: &[Line]) -> Result<String, String> {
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
    let legend_at = (70.0, 34.0);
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
