//! Figures of `jawlink kinematics`: every series against a frame axis that follows frame
//! order (one file per series, `trace-<series>.svg`) and the KT link's rotation against the
//! input's (`rotation-<kt link>-input.svg`, the KT link being the output or the coupler).
//!
//! Each summarizes **all** strikes: per group (species, or any `kinematics --by` group; all
//! strikes when ungrouped) the mean at each point of the frame axis ([`FrameAxis`]:
//! normalized time by default, or frames since each strike's first frame) as a line, and
//! mean ± 1 sample SD across the group's strikes as a band (no band where one strike is
//! read). n strikes is given per group. Up to four groups share one panel, each its colour
//! and dash pattern; more groups get a panel each (small multiples on shared scales, as many
//! columns as the width holds, the mean of all strikes in grey in every panel for
//! reference). Strikes asked for by name (`kinematics --strikes a,b,c`) are drawn one by
//! one on top, thin, each with its own dash pattern and legend entry; no other strike is
//! drawn individually, so 181 strikes never make a tangle.
//!
//! The rotation figure draws, per group, the mean KT-link rotation against the mean input
//! rotation at each point of the frame axis (no band: the curve turns back as the jaw
//! closes), and the model KT as a dashed line from the origin to the group's mean opening input rotation
//! and mean model output rotation.

use super::bands::{FrameAxis, across, sample};
use super::chart::{
    Swatch, TITLE_PITCH, extent, fit_label, legend_rows, padded, slug, step_with_ticks,
};
use super::names::fit_names;
use super::stats::MeanSd;
use super::style::{
    DASHES, FigureStyle, SERIES_COLOURS, is_taxon, pick, text_width, wrap, wrap_runs,
};
use super::svg::{SvgDoc, drawable, message_svg, num, plain, points_text, value};
use super::ticks::{label_step, on_step, tick_label, ticks};
use kinematics::StrikeKinematics;
use kinematics::scheme::Unit;

/// Groups drawn in one panel; more get a panel each.
pub const OVERLAY_GROUPS: usize = 4;
/// Narrowest panel of the small multiples, in body font sizes.
const PANEL_MIN_EM: f64 = 7.5;
/// Narrowest panel when a narrow figure would otherwise have fewer than three columns.
const PANEL_SMALL_EM: f64 = 5.0;
/// Ink of the all-strikes reference mean in the small multiples.
const REFERENCE_INK: &str = "#9a9a9a";
/// Ink of the strikes drawn one by one.
const STRIKE_INK: &str = "#222222";

/// What the kinematics figures show beside the strikes themselves.
#[derive(Debug, Clone, Copy, Default)]
pub struct KinematicsFigure<'a> {
    /// One group label per strike, in the strikes' order; empty (or of another length) when
    /// the strikes are not grouped: then they are one group, "all strikes".
    pub groups: &'a [&'a str],
    /// The grouping's name (`species`, `lake / sex`), for the subtitle; `""` when ungrouped.
    pub group_title: &'a str,
    /// Indices of the strikes drawn one by one (`--strikes`), on top of the groups' bands.
    pub strikes: &'a [usize],
    /// The frame axis of the traces.
    pub axis: FrameAxis,
    /// The coordinates' length unit, for length series.
    pub units: &'a str,
    /// At most this many group panels a figure (`kinematics --panels-per-figure`): more
    /// groups are drawn on several pages (`trace-gape-page-1.svg`, `-page-2` ...), on the
    /// same scales, so a figure of 44 species fits a journal page. `0`: every panel in one
    /// figure.
    pub panels_per_figure: usize,
}

impl KinematicsFigure<'_> {
    /// The group of strike `i` of `n`.
    fn group_of(&self, i: usize, n: usize) -> &str {
        if self.groups.len() == n {
            self.groups[i]
        } else {
            ""
        }
    }
}

/// One point of a curve: x, y, and the SD of y where a band is drawn.
type Point = Option<(f64, f64, Option<f64>)>;

/// What a curve is, for its style and the attributes tests read.
#[derive(Debug, Clone, PartialEq)]
enum Role {
    /// A group's mean, with its number of strikes.
    Mean { group: String, n: usize },
    /// The mean of every strike, in grey behind a panel's group.
    Reference,
    /// One strike drawn on request.
    Strike { id: String },
    /// A model KT line.
    Model,
}

struct Curve {
    points: Vec<Point>,
    role: Role,
    colour: &'static str,
    dash: Option<&'static str>,
}

struct Panel {
    /// The group's name and n, `None` in a single shared panel.
    title: Option<(String, usize)>,
    curves: Vec<Curve>,
}

struct Chart {
    title: String,
    subtitle: String,
    x_label: String,
    y_label: String,
    panels: Vec<Panel>,
    legend: Vec<(Swatch<'static>, String)>,
    /// The x and y ranges when they are shared with other pages (else from the panels).
    ranges: Option<((f64, f64), (f64, f64))>,
}

/// The padded x and y ranges over every point and band of `panels`.
fn ranges(panels: &[Panel]) -> ((f64, f64), (f64, f64)) {
    let all = || {
        panels
            .iter()
            .flat_map(|p| &p.curves)
            .flat_map(|c| c.points.iter().flatten())
    };
    let x = padded_or_unit(extent(all().map(|p| p.0)));
    let y = padded_or_unit(extent(all().flat_map(|p| {
        let sd = p.2.unwrap_or(0.0);
        [p.1 - sd, p.1 + sd]
    })));
    (x, y)
}

/// The chart drawn as `stem.svg`, or, when it has more group panels than `per` (and `per`
/// is not 0), as pages `stem-page-1.svg` ... of at most `per` panels each, on the scales
/// of the whole and each saying which groups it holds.
fn pages(chart: Chart, per: usize, style: &FigureStyle, stem: &str) -> Vec<(String, String)> {
    let titled = chart.panels.iter().all(|p| p.title.is_some());
    if per == 0 || !titled || chart.panels.len() <= per {
        return vec![(format!("{stem}.svg"), render(&chart, style))];
    }
    let shared = ranges(&chart.panels);
    let total = chart.panels.len();
    let count = total.div_ceil(per);
    let Chart {
        title,
        subtitle,
        x_label,
        y_label,
        panels,
        legend,
        ..
    } = chart;
    let mut panels = panels.into_iter();
    (0..count)
        .map(|k| {
            let page: Vec<Panel> = panels.by_ref().take(per).collect();
            let first = k * per + 1;
            let last = first + page.len() - 1;
            let page_chart = Chart {
                title: title.clone(),
                subtitle: format!(
                    "{subtitle}; page {} of {count}: groups {first}-{last} of {total}, \
                     on the scales of all",
                    k + 1
                ),
                x_label: x_label.clone(),
                y_label: y_label.clone(),
                legend: legend.clone(),
                panels: page,
                ranges: Some(shared),
            };
            (
                format!("{stem}-page-{}.svg", k + 1),
                render(&page_chart, style),
            )
        })
        .collect()
}

/// The strikes' groups in order of first appearance, each with its strikes' indices.
fn grouped(
    fig: &KinematicsFigure<'_>,
    n: usize,
    keep: impl Fn(usize) -> bool,
) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for i in (0..n).filter(|&i| keep(i)) {
        let g = plain(fig.group_of(i, n));
        match out.iter_mut().find(|(name, _)| *name == g) {
            Some((_, members)) => members.push(i),
            None => out.push((g, vec![i])),
        }
    }
    out
}

/// The label of a group in a legend or panel title.
fn group_name(name: &str, fig: &KinematicsFigure<'_>) -> String {
    match (name.trim(), fig.group_title.trim()) {
        ("", "") => "all strikes".to_owned(),
        ("", t) => format!("no {}", plain(t)),
        (g, _) => g.to_owned(),
    }
}

/// The subtitle: how many strikes of how many groups, what line and band are, which strikes
/// are drawn one by one.
fn subtitle(
    n: usize,
    groups: usize,
    fig: &KinematicsFigure<'_>,
    drawn: &[String],
    what: &str,
) -> String {
    let strikes = if n == 1 { "strike" } else { "strikes" };
    let of = match (groups, fig.group_title.trim()) {
        (_, "") => String::new(),
        (g, "species") => format!(" of {g} species"),
        (1, t) => format!(" in 1 group by {}", plain(t)),
        (g, t) => format!(" in {g} groups by {}", plain(t)),
    };
    let at = match fig.axis {
        FrameAxis::Normalized => "at each normalized time",
        FrameAxis::Frames => "at each frame since the strike's first",
    };
    let band = if what.is_empty() {
        ", band: ± 1 SD across strikes,"
    } else {
        ""
    };
    let mut s = format!("{n} {strikes}{of}; line: mean{what}{band} {at}");
    match drawn.len() {
        0 => {}
        1 => s.push_str("; 1 strike drawn alone"),
        k => s.push_str(&format!("; {k} strikes drawn one by one")),
    }
    s
}

/// Panels (shared or one per group) from one curve-maker per set of strikes.
fn panels(
    groups: &[(String, Vec<usize>)],
    fig: &KinematicsFigure<'_>,
    mean: impl Fn(&[usize]) -> Vec<Point>,
    extra: impl Fn(&[usize], &'static str) -> Vec<Curve>,
    strike: impl Fn(usize) -> Vec<Point>,
    ids: &[String],
    n: usize,
) -> Vec<Panel> {
    let shared = groups.len() <= OVERLAY_GROUPS;
    let everyone: Vec<usize> = groups.iter().flat_map(|(_, m)| m.iter().copied()).collect();
    let reference = (!shared).then(|| mean(&everyone));
    let mut out: Vec<Panel> = Vec::new();
    for (k, (name, members)) in groups.iter().enumerate() {
        let (colour, dash) = if shared {
            (pick(SERIES_COLOURS, k, "#0072B2"), pick(DASHES, k, None))
        } else {
            (SERIES_COLOURS[0], None)
        };
        let mut curves = Vec::new();
        if let Some(r) = &reference {
            curves.push(Curve {
                points: r.clone(),
                role: Role::Reference,
                colour: REFERENCE_INK,
                dash: None,
            });
        }
        curves.push(Curve {
            points: mean(members),
            role: Role::Mean {
                group: group_name(name, fig),
                n: members.len(),
            },
            colour,
            dash,
        });
        curves.extend(extra(members, colour));
        for (j, &s) in fig.strikes.iter().enumerate() {
            if s < n && members.contains(&s) {
                curves.push(Curve {
                    points: strike(s),
                    role: Role::Strike { id: ids[s].clone() },
                    colour: STRIKE_INK,
                    dash: pick(&DASHES[1..], j, None),
                });
            }
        }
        if shared && k > 0 {
            out[0].curves.extend(curves);
        } else {
            out.push(Panel {
                title: (!shared).then(|| (group_name(name, fig), members.len())),
                curves,
            });
        }
    }
    out
}

/// Legend entries: the groups' means (shared panel) or what mean and reference are, the
/// band, the strikes drawn one by one, the model line.
fn legend(panels: &[Panel], model: bool) -> Vec<(Swatch<'static>, String)> {
    let mut out = Vec::new();
    let shared = panels.len() == 1 && panels[0].title.is_none();
    let mut strikes = Vec::new();
    for c in panels.iter().flat_map(|p| &p.curves) {
        let line = Swatch::Line {
            colour: c.colour,
            width: line_width(&c.role),
            dash: c.dash,
        };
        match &c.role {
            Role::Mean { group, n } if shared => out.push((line, format!("{group} (n = {n})"))),
            Role::Strike { id } => strikes.push((line, format!("strike {}", plain(id)))),
            _ => {}
        }
    }
    if !shared {
        out.insert(
            0,
            (
                Swatch::Line {
                    colour: SERIES_COLOURS[0],
                    width: 2.0,
                    dash: None,
                },
                "group mean".to_owned(),
            ),
        );
        out.insert(
            1,
            (
                Swatch::Line {
                    colour: REFERENCE_INK,
                    width: 1.2,
                    dash: None,
                },
                "mean of all strikes".to_owned(),
            ),
        );
    }
    if !model {
        out.push((
            Swatch::Band {
                colour: "#777777",
                opacity: 0.3,
            },
            "± 1 SD across strikes".to_owned(),
        ));
    }
    out.extend(strikes);
    if model {
        out.push((
            Swatch::Line {
                colour: "#555555",
                width: 1.2,
                dash: Some("6 4"),
            },
            "model KT (group means)".to_owned(),
        ));
    }
    out
}

fn line_width(role: &Role) -> f64 {
    match role {
        Role::Mean { .. } => 2.0,
        Role::Reference | Role::Model => 1.2,
        Role::Strike { .. } => 1.1,
    }
}

/// One SVG per series: per group, the mean and ± 1 SD across strikes against the frame axis;
/// the strikes asked for one by one. Returns `(file name, svg)` in the order of the first
/// strike's series; `trace-<series>.svg` (a name already taken gets `-2`, `-3`).
pub fn trace_svgs(
    strikes: &[&StrikeKinematics],
    fig: &KinematicsFigure<'_>,
    style: &FigureStyle,
) -> Vec<(String, String)> {
    let Some(first) = strikes.first() else {
        return Vec::new();
    };
    let n = strikes.len();
    let ids: Vec<String> = strikes.iter().map(|s| s.id.clone()).collect();
    let grid = fig.axis.grid(strikes.iter().map(|s| s.frames.as_slice()));
    let mut files: Vec<(String, String)> = Vec::new();
    for (i, s) in first.series.iter().enumerate() {
        let angle = s.unit == Unit::Angle;
        let series_of = |k: usize| strikes[k].series.get(i).filter(|x| x.name == s.name);
        // A strike's values read on the grid (degrees for angles).
        let read = |k: usize| -> Vec<Option<f64>> {
            let Some(series) = series_of(k) else {
                return vec![None; grid.len()];
            };
            let values: Vec<Option<f64>> = series
                .values
                .iter()
                .map(|v| v.map(|v| if angle { v.to_degrees() } else { v }))
                .collect();
            sample(&fig.axis.positions(&strikes[k].frames), &values, &grid)
        };
        let groups = grouped(fig, n, |k| {
            series_of(k).is_some_and(|x| x.values.iter().any(Option::is_some))
        });
        let mean = |members: &[usize]| -> Vec<Point> {
            let samples: Vec<Vec<Option<f64>>> = members.iter().map(|&k| read(k)).collect();
            let stats = across(&samples, grid.len());
            grid.iter()
                .zip(stats)
                .map(|(&x, m)| m.map(|m: MeanSd| (x, m.mean, m.sd)))
                .collect()
        };
        let strike = |k: usize| -> Vec<Point> {
            grid.iter()
                .zip(read(k))
                .map(|(&x, v)| v.map(|v| (x, v, None)))
                .collect()
        };
        let panels = panels(&groups, fig, mean, |_, _| Vec::new(), strike, &ids, n);
        let drawn: Vec<String> = drawn_ids(&panels);
        let with: usize = groups.iter().map(|(_, m)| m.len()).sum();
        let unit = if angle { "deg" } else { fig.units };
        let t = plain(&s.name);
        let chart = Chart {
            title: t.clone(),
            subtitle: subtitle(with, groups.len(), fig, &drawn, ""),
            x_label: fig.axis.label().to_owned(),
            y_label: plain(&format!("{} ({unit})", s.name)),
            legend: legend(&panels, false),
            panels,
            ranges: None,
        };
        let base = format!("trace-{}", slug(&s.name));
        let mut stem = base.clone();
        let mut k = 2;
        while files.iter().any(|(f, _)| {
            f.strip_suffix(".svg")
                .is_some_and(|f| f == stem || f.starts_with(&format!("{stem}-page-")))
        }) {
            stem = format!("{base}-{k}");
            k += 1;
        }
        if with == 0 {
            files.push((format!("{stem}.svg"), message_svg(&t, "no values to plot")));
        } else {
            files.extend(pages(chart, fig.panels_per_figure, style, &stem));
        }
    }
    files
}

fn drawn_ids(panels: &[Panel]) -> Vec<String> {
    panels
        .iter()
        .flat_map(|p| &p.curves)
        .filter_map(|c| match &c.role {
            Role::Strike { id } => Some(plain(id)),
            _ => None,
        })
        .collect()
}

/// The KT link's rotation against the input rotation (degrees): per group the means at each
/// point of the frame axis (no band: the curve turns back as the jaw closes), and the model
/// KT as a dashed line from the origin to the group's mean opening input rotation and mean model
/// output rotation; strikes asked for one by one. Returns `(file name, svg)`:
/// `rotation-<link>-input.svg`, or its pages ([`KinematicsFigure::panels_per_figure`]);
/// none when no strike has rotations.
pub fn rotation_svg(
    strikes: &[&StrikeKinematics],
    fig: &KinematicsFigure<'_>,
    style: &FigureStyle,
) -> Vec<(String, String)> {
    rotation_chart(strikes, fig)
        .map(|(stem, chart)| pages(chart, fig.panels_per_figure, style, &stem))
        .unwrap_or_default()
}

/// The rotation figure's chart and file stem; `None` when no strike has rotations.
fn rotation_chart(
    strikes: &[&StrikeKinematics],
    fig: &KinematicsFigure<'_>,
) -> Option<(String, Chart)> {
    let n = strikes.len();
    let link = strikes
        .iter()
        .find_map(|s| s.four_bar.as_ref())
        .map(|f| f.kt_link.name())?;
    let ids: Vec<String> = strikes.iter().map(|s| s.id.clone()).collect();
    let grid = fig.axis.grid(strikes.iter().map(|s| s.frames.as_slice()));
    let kt_series = format!("{link}_rotation");
    // A strike's (input, output) rotations in degrees on the grid.
    let read = |k: usize| -> Vec<Option<(f64, f64)>> {
        let s = strikes[k];
        let (Some(_), Some(input), Some(output)) = (
            s.four_bar.as_ref(),
            s.series("input_rotation"),
            s.series(&kt_series),
        ) else {
            return vec![None; grid.len()];
        };
        let pos = fig.axis.positions(&s.frames);
        let deg = |v: &[Option<f64>]| v.iter().map(|x| x.map(f64::to_degrees)).collect::<Vec<_>>();
        let a = sample(&pos, &deg(&input.values), &grid);
        let b = sample(&pos, &deg(&output.values), &grid);
        a.into_iter().zip(b).map(|(a, b)| a.zip(b)).collect()
    };
    let has = |k: usize| read(k).iter().any(Option::is_some);
    let groups = grouped(fig, n, has);
    if groups.is_empty() {
        return None;
    }
    let mean = |members: &[usize]| -> Vec<Point> {
        let samples: Vec<Vec<Option<(f64, f64)>>> = members.iter().map(|&k| read(k)).collect();
        (0..grid.len())
            .map(|i| {
                let pairs: Vec<(f64, f64)> = samples.iter().filter_map(|s| s[i]).collect();
                let x = super::stats::mean_sd(pairs.iter().map(|p| p.0))?;
                let y = super::stats::mean_sd(pairs.iter().map(|p| p.1))?;
                // No band: the curve turns back as the jaw closes, where a band of the
                // KT link's SD would fold over itself.
                Some((x.mean, y.mean, None))
            })
            .collect()
    };
    let model = |members: &[usize], colour: &'static str| -> Vec<Curve> {
        let ends: Vec<(f64, f64)> = members
            .iter()
            .filter_map(|&k| {
                let f = strikes[k].four_bar.as_ref()?;
                Some((
                    f.opening_input_rotation?.to_degrees(),
                    f.model_output_rotation?.to_degrees(),
                ))
            })
            .filter(|(a, b)| drawable(*a) && drawable(*b))
            .collect();
        if ends.is_empty() {
            return Vec::new();
        }
        let m = ends.len() as f64;
        let (a, b) = ends
            .iter()
            .fold((0.0, 0.0), |(x, y), e| (x + e.0 / m, y + e.1 / m));
        vec![Curve {
            points: vec![Some((0.0, 0.0, None)), Some((a, b, None))],
            role: Role::Model,
            colour,
            dash: Some("6 4"),
        }]
    };
    let strike = |k: usize| -> Vec<Point> {
        read(k)
            .into_iter()
            .map(|p| p.map(|(x, y)| (x, y, None)))
            .collect()
    };
    let panels = panels(&groups, fig, mean, model, strike, &ids, n);
    let drawn = drawn_ids(&panels);
    let with: usize = groups.iter().map(|(_, m)| m.len()).sum();
    let has_model = panels
        .iter()
        .flat_map(|p| &p.curves)
        .any(|c| c.role == Role::Model);
    let chart = Chart {
        title: format!("{link} against input rotation"),
        subtitle: subtitle(with, groups.len(), fig, &drawn, " of both rotations"),
        x_label: "input rotation (deg)".to_owned(),
        y_label: format!("{link} rotation (deg)"),
        legend: legend(&panels, has_model),
        panels,
        ranges: None,
    };
    Some((format!("rotation-{link}-input"), chart))
}

/// Draws the chart: title, subtitle, legend, the panels in a grid on shared scales (y tick
/// labels on the left column, x tick labels under the bottom panel of each column), the axis
/// labels once.
fn render(chart: &Chart, style: &FigureStyle) -> String {
    let f = style.font_px();
    let width = style.width_px(720.0);
    let margin = f * 0.9;
    let inner = width - 2.0 * margin;
    let tick_font = f * 0.9;
    let heading = wrap_runs(&[(chart.title.as_str(), false)], inner, f * 1.2);
    let title_y = margin + f * 1.2;
    let subtitle_y = title_y + heading.len() as f64 * f * TITLE_PITCH - f * 0.25;
    let subtitle_lines = wrap(&chart.subtitle, inner, f * 0.95);
    let legend_top = subtitle_y + (subtitle_lines.len() as f64 - 0.4) * f * 1.2;
    let (_, legend_h) = legend_rows(None, &chart.legend, (margin, legend_top), inner, f);
    let top = legend_top + legend_h + f * 0.6;

    // Shared ranges over every point and band (of every page).
    let (x, y) = chart.ranges.unwrap_or_else(|| ranges(&chart.panels));

    // Grid of panels: as many columns as panels of PANEL_MIN_EM fit.
    let count = chart.panels.len().max(1);
    let titled = chart.panels.iter().any(|p| p.title.is_some());
    let y_step_guess = step_with_ticks(y, 4);
    let y_tick_w = ticks(y.0, y.1, y_step_guess)
        .iter()
        .map(|v| text_width(&tick_label(*v, y_step_guess), tick_font))
        .fold(0.0, f64::max);
    let left = margin + f * 1.6 + y_tick_w + 7.0;
    // Panels keep apart by a tick label, so the last label of one and the first of the
    // next never touch.
    let x_step_guess = step_with_ticks(x, 4);
    let x_tick_w = ticks(x.0, x.1, x_step_guess)
        .iter()
        .map(|v| text_width(&tick_label(*v, x_step_guess), tick_font))
        .fold(0.0, f64::max);
    let gap = (x_tick_w + f * 0.5).max(f * 0.9);
    let room = width - left - margin;
    let fit = |em: f64| ((room + gap) / (em * f + gap)).floor().max(1.0) as usize;
    // Panels of PANEL_MIN_EM; in a narrow figure, down to PANEL_SMALL_EM to have three
    // columns (44 species in 15 rows rather than 22 at 85 mm).
    let cols = match fit(PANEL_MIN_EM) {
        c if c >= 3 => c,
        c => fit(PANEL_SMALL_EM).min(3).max(c),
    };
    let cols = cols.min(count);
    let rows = count.div_ceil(cols);
    let panel_w = (room - gap * (cols - 1) as f64) / cols as f64;
    let title_font = f * 0.85;
    let names: Vec<&str> = chart
        .panels
        .iter()
        .filter_map(|p| p.title.as_ref().map(|(n, _)| n.as_str()))
        .collect();
    // "L. insidiator" unless another group abbreviates alike; a name too wide for its
    // panel cut so that no two panels read alike ("Lake Little…site 12").
    let shorts: Vec<String> = names.iter().map(|n| distinct_short(n, &names)).collect();
    let fitted = fit_names(&shorts, panel_w, title_font);
    let mut fitted_of = names.iter().zip(shorts.iter().zip(&fitted));
    let titles: Vec<Vec<Vec<(String, bool)>>> = chart
        .panels
        .iter()
        .map(|p| {
            p.title
                .as_ref()
                .and_then(|(name, n)| {
                    let (_, (short, fit)) = fitted_of.next()?;
                    Some(title_lines(name, short, fit, *n, panel_w, title_font))
                })
                .unwrap_or_default()
        })
        .collect();
    let title_rows = titles.iter().map(Vec::len).max().unwrap_or(0);
    let title_h = if titled {
        title_rows as f64 * title_font * 1.3 + f * 0.35
    } else {
        0.0
    };
    let under = 4.0 + tick_font * 1.35;
    let x_label_h = f * 1.7;
    let panel_h = if count == 1 {
        let natural = width * 0.61;
        let fixed = top + under + x_label_h + margin;
        // With no height asked, the frame keeps a readable shape under a tall legend.
        let least = if style.height.is_none() {
            room * 0.55
        } else {
            6.0 * f
        };
        (style.height_px(natural) - fixed).max(least)
    } else {
        (panel_w * 0.62).max(5.2 * f)
    };
    // Rows are `pitch` apart; x tick labels only under a panel with none below it, in the
    // room the next row's title would take (`row_gap + title_h` ≥ `under`).
    let row_gap = (under - title_h).max(f * 0.5);
    let pitch = title_h + panel_h + row_gap;
    let grid_bottom = top + (rows - 1) as f64 * pitch + title_h + panel_h + under;
    let height = grid_bottom + x_label_h + margin;

    let (size_w, size_h) = style.size_attrs(width, height);
    let mut doc = SvgDoc::sized(width, height, (&size_w, &size_h));
    super::chart::draw_headings(
        &mut doc,
        width / 2.0,
        f,
        (&heading, title_y),
        (
            &subtitle_lines
                .iter()
                .map(|l| vec![(l.clone(), false)])
                .collect::<Vec<_>>(),
            subtitle_y,
        ),
    );
    legend_rows(
        Some(&mut doc),
        &chart.legend,
        (margin, legend_top),
        inner,
        f,
    );

    let x_target = ((panel_w / 60.0) as usize).clamp(3, 10);
    // About one y tick per 40 px, and never closer than a tick label's height.
    let y_target = ((panel_h / 40.0) as usize)
        .min((panel_h / (tick_font * 1.4)) as usize)
        .clamp(3, 8);
    let (x_step, y_step) = (step_with_ticks(x, x_target), step_with_ticks(y, y_target));
    for (k, panel) in chart.panels.iter().enumerate() {
        let (r, c) = (k / cols, k % cols);
        let l = left + c as f64 * (panel_w + gap);
        let t = top + r as f64 * pitch + title_h;
        let frame = (l, t, l + panel_w, t + panel_h);
        let px = |(a, b): (f64, f64)| {
            (
                l + (a - x.0) / (x.1 - x.0) * panel_w,
                t + panel_h - (b - y.0) / (y.1 - y.0) * panel_h,
            )
        };
        doc.open_group(&[("class", "panel")]);
        if let Some((_, n)) = &panel.title {
            panel_title(
                &mut doc,
                (l + panel_w / 2.0, t - f * 0.35),
                &titles[k],
                *n,
                title_font,
            );
        }
        draw_axes(
            &mut doc,
            frame,
            (x, x_step),
            (y, y_step),
            (k + cols >= count, c == 0),
            tick_font,
            px,
        );
        for curve in &panel.curves {
            draw_curve(&mut doc, curve, px);
        }
        doc.close_group();
    }
    // Axis labels, once for the grid.
    let label_font = num(f);
    doc.text(
        (left + room / 2.0, grid_bottom + f * 1.2),
        &fit_label(
            chart
                .x_label
                .split('|')
                .find(|l| text_width(l, f) <= room)
                .unwrap_or_else(|| chart.x_label.rsplit('|').next().unwrap_or("")),
            room,
            f,
        ),
        &[
            ("text-anchor", "middle"),
            ("font-size", &label_font),
            ("class", "axis-label x"),
        ],
    );
    let (lx, ly) = (margin + f * 0.9, (top + grid_bottom - under) / 2.0);
    let rotate = format!("rotate(-90 {} {})", num(lx), num(ly));
    doc.text(
        (lx, ly),
        &fit_label(&chart.y_label, grid_bottom - under - top, f),
        &[
            ("text-anchor", "middle"),
            ("font-size", &label_font),
            ("transform", &rotate),
            ("class", "axis-label y"),
        ],
    );
    doc.finish()
}

fn padded_or_unit(e: Option<(f64, f64)>) -> (f64, f64) {
    e.map_or((0.0, 1.0), |(a, b)| padded(a, b))
}

/// A group's name shortened for a panel: a species' genus to its first `k` letters
/// ("T. bergylta", "Th. digramma").
fn short_name(name: &str, k: usize) -> String {
    match name.split_once(' ') {
        Some((genus, rest)) if is_taxon(name) && genus.chars().count() > k => {
            let initial: String = genus.chars().take(k).collect();
            format!("{initial}. {rest}")
        }
        _ => name.to_owned(),
    }
}

/// `name` shortened as little as keeps it apart from every other of `names`: the genus's
/// initial, else its first two, three ... letters, else the whole name.
fn distinct_short(name: &str, names: &[&str]) -> String {
    (1..=name.chars().count())
        .map(|k| (k, short_name(name, k)))
        .find(|(k, s)| !names.iter().any(|o| *o != name && short_name(o, *k) == *s))
        .map_or_else(|| name.to_owned(), |(_, s)| s)
}

/// The lines of a panel's title at `font` in `w`: "name (n = k)" on one line when it fits
/// (else as `short`, the genus abbreviated), else `fitted` (`short` cut to the width and
/// kept apart from the other panels' names) over "n = k". Each line is runs of
/// `(text, italic)`.
fn title_lines(
    name: &str,
    short: &str,
    fitted: &str,
    n: usize,
    w: f64,
    font: f64,
) -> Vec<Vec<(String, bool)>> {
    let italic = is_taxon(name);
    let count = format!("n = {n}");
    let short = short.to_owned();
    for candidate in [name.to_owned(), short.clone()] {
        if text_width(&format!("{candidate} ({count})"), font) <= w {
            return vec![vec![(candidate, italic), (format!(" ({count})"), false)]];
        }
    }
    let named = if text_width(&short, font) <= w {
        short
    } else {
        fitted.to_owned()
    };
    vec![vec![(named, italic)], vec![(count, false)]]
}

/// Draws a panel's title lines, the last one's baseline at `bottom`.
fn panel_title(
    doc: &mut SvgDoc,
    (x, bottom): (f64, f64),
    lines: &[Vec<(String, bool)>],
    n: usize,
    font: f64,
) {
    let k = lines.len();
    for (i, line) in lines.iter().enumerate() {
        let y = bottom - (k - 1 - i) as f64 * font * 1.3;
        let runs: Vec<(&str, bool)> = line.iter().map(|(t, it)| (t.as_str(), *it)).collect();
        doc.text_runs(
            (x, y),
            &runs,
            &[
                ("text-anchor", "middle"),
                ("font-size", &num(font)),
                ("class", "panel-title"),
                ("data-n", &n.to_string()),
            ],
        );
    }
}

/// Grid, ticks and the frame of one panel; tick labels under it when no panel is below, and
/// on its left when it is in the first column; labels thinned where they would touch.
fn draw_axes(
    doc: &mut SvgDoc,
    (l, t, r, b): (f64, f64, f64, f64),
    (x, x_step): ((f64, f64), f64),
    (y, y_step): ((f64, f64), f64),
    (x_labels, y_labels): (bool, bool),
    font: f64,
    px: impl Fn((f64, f64)) -> (f64, f64),
) {
    doc.open_group(&[
        ("class", "axes"),
        ("font-size", &num(font)),
        ("fill", "#222"),
    ]);
    let xs = ticks(x.0, x.1, x_step);
    let ys = ticks(y.0, y.1, y_step);
    let spacing = |a: &[f64], along: &dyn Fn(f64) -> f64| match a {
        [p, q, ..] => (along(*q) - along(*p)).abs(),
        _ => f64::INFINITY,
    };
    let widest = xs
        .iter()
        .map(|v| text_width(&tick_label(*v, x_step), font))
        .fold(0.0, f64::max);
    let x_every = label_step(
        x_step,
        spacing(&xs, &|v| px((v, y.0)).0),
        widest + font * 0.8,
        &xs,
    );
    let y_every = label_step(y_step, spacing(&ys, &|v| px((x.0, v)).1), font * 1.3, &ys);
    for v in &xs {
        let (p, _) = px((*v, y.0));
        doc.line((p, t), (p, b), &[("stroke", "#ebebeb")]);
        doc.line((p, b), (p, b + 4.0), &[("stroke", "#222")]);
        if x_labels && on_step(*v, x_every) {
            doc.text(
                (p, b + 4.0 + font * 1.05),
                &tick_label(*v, x_step),
                &[("text-anchor", "middle"), ("class", "tick x")],
            );
        }
    }
    for v in &ys {
        let (_, p) = px((x.0, *v));
        doc.line((l, p), (r, p), &[("stroke", "#ebebeb")]);
        doc.line((l - 4.0, p), (l, p), &[("stroke", "#222")]);
        if y_labels && on_step(*v, y_every) {
            doc.text(
                (l - 7.0, p + font * 0.35),
                &tick_label(*v, y_step),
                &[("text-anchor", "end"), ("class", "tick y")],
            );
        }
    }
    doc.rect(
        (l, t),
        (r - l, b - t),
        &[("fill", "none"), ("stroke", "#222")],
    );
    doc.close_group();
}

/// A curve: its band (where it has SDs) under its line, in runs between absent points.
fn draw_curve(doc: &mut SvgDoc, curve: &Curve, px: impl Fn((f64, f64)) -> (f64, f64)) {
    let runs = curve
        .points
        .split(Option::is_none)
        .filter(|r| !r.is_empty());
    let (class, data): (&str, Vec<(&str, String)>) = match &curve.role {
        Role::Mean { group, n } => (
            "mean",
            vec![("data-group", group.clone()), ("data-n", n.to_string())],
        ),
        Role::Reference => ("reference", Vec::new()),
        Role::Strike { id } => ("strike", vec![("data-strike", plain(id))]),
        Role::Model => ("model", Vec::new()),
    };
    for run in runs {
        let pts: Vec<(f64, f64, Option<f64>)> = run.iter().flatten().copied().collect();
        if matches!(curve.role, Role::Mean { .. }) {
            for band in pts.split(|p| p.2.is_none()).filter(|b| b.len() > 1) {
                let upper = band
                    .iter()
                    .map(|&(a, b, sd)| px((a, b + sd.unwrap_or(0.0))));
                let lower = band
                    .iter()
                    .rev()
                    .map(|&(a, b, sd)| px((a, b - sd.unwrap_or(0.0))));
                let poly: Vec<(f64, f64)> = upper.chain(lower).collect();
                doc.polygon(
                    &points_text(&poly),
                    &[
                        ("fill", curve.colour),
                        ("fill-opacity", "0.2"),
                        ("stroke", "none"),
                        ("class", "band"),
                    ],
                );
            }
        }
        let line: Vec<(f64, f64)> = pts.iter().map(|&(a, b, _)| px((a, b))).collect();
        let width = num(line_width(&curve.role));
        let means: String = pts.iter().map(|p| value(p.1)).collect::<Vec<_>>().join(" ");
        let mut attrs: Vec<(&str, &str)> = vec![
            ("fill", "none"),
            ("stroke", curve.colour),
            ("stroke-width", &width),
            ("class", class),
            ("data-values", &means),
        ];
        if let Some(d) = curve.dash {
            attrs.push(("stroke-dasharray", d));
        }
        for (k, v) in &data {
            attrs.push((k, v.as_str()));
        }
        if line.len() == 1 {
            doc.circle(line[0], 2.0, &[("fill", curve.colour), ("class", class)]);
        } else {
            doc.polyline(&line, &attrs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{elements, parse, texts};
    use kinematics::measure::Series;

    /// A strike of `frames` frames whose gape is `level + frame` (a little more each frame).
    pub(crate) fn strike(id: &str, level: f64, frames: i64) -> StrikeKinematics {
        let frames: Vec<i64> = (0..frames).collect();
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

    fn fig<'a>(groups: &'a [&'a str], strikes: &'a [usize]) -> KinematicsFigure<'a> {
        KinematicsFigure {
            groups,
            group_title: "species",
            strikes,
            axis: FrameAxis::Normalized,
            units: "mm",
            panels_per_figure: 0,
        }
    }

    /// 181 strikes of two groups: two mean lines with n 150 and 31, each over all its
    /// strikes (the mean of levels 0..150 is 74.5 at the first frame), no strike drawn one
    /// by one unless asked, and the subtitle counts them.
    #[test]
    fn every_strike_is_summarized_and_none_drawn_unless_asked() {
        let owned: Vec<StrikeKinematics> = (0..181)
            .map(|i| strike(&format!("s{i}"), f64::from(i), 5 + i64::from(i % 3)))
            .collect();
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        let labels: Vec<&str> = (0..181)
            .map(|i| if i < 150 { "Aus bus" } else { "Cus dus" })
            .collect();
        let svgs = trace_svgs(&strikes, &fig(&labels, &[]), &FigureStyle::default());
        assert_eq!(svgs.len(), 1);
        assert_eq!(svgs[0].0, "trace-gape.svg");
        let doc = parse(&svgs[0].1);
        let means = elements(&doc, "polyline", |n| n.attribute("class") == Some("mean"));
        let found: Vec<(&str, &str)> = means
            .iter()
            .map(|m| {
                (
                    m.attribute("data-group").unwrap(),
                    m.attribute("data-n").unwrap(),
                )
            })
            .collect();
        assert_eq!(found, [("Aus bus", "150"), ("Cus dus", "31")]);
        let first: f64 = means[0]
            .attribute("data-values")
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(first, 74.5);
        assert_eq!(
            elements(&doc, "polygon", |n| n.attribute("class") == Some("band")).len(),
            2
        );
        assert!(elements(&doc, "polyline", |n| n.attribute("class") == Some("strike")).is_empty());
        let t = texts(&doc);
        assert!(
            t.iter()
                .any(|s| s.starts_with("181 strikes of 2 species; line: mean")),
            "{t:?}"
        );
        assert!(t.contains(&"Aus bus (n = 150)".to_owned()), "{t:?}");
        // Asked for: drawn one by one, named in the legend and the subtitle.
        let svgs = trace_svgs(&strikes, &fig(&labels, &[3, 160]), &FigureStyle::default());
        let doc = parse(&svgs[0].1);
        let drawn: Vec<&str> =
            elements(&doc, "polyline", |n| n.attribute("class") == Some("strike"))
                .iter()
                .map(|n| n.attribute("data-strike").unwrap())
                .collect();
        assert_eq!(drawn, ["s3", "s160"]);
        assert!(texts(&doc).contains(&"strike s160".to_owned()));
    }

    /// More groups than share a panel: a panel per group, each titled with its n.
    #[test]
    fn many_groups_get_a_panel_each() {
        let owned: Vec<StrikeKinematics> = (0..44 * 4)
            .map(|i| strike(&format!("s{i}"), f64::from(i % 7), 6))
            .collect();
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        let names: Vec<String> = (0..44).map(|g| format!("Genus{g} species")).collect();
        let labels: Vec<&str> = (0..44 * 4).map(|i| names[i / 4].as_str()).collect();
        let svg = &trace_svgs(&strikes, &fig(&labels, &[]), &FigureStyle::default())[0].1;
        let doc = parse(svg);
        let titles = elements(&doc, "text", |n| {
            n.attribute("class") == Some("panel-title")
        });
        // One or two title lines a panel (name, then n where they do not fit on one).
        assert_eq!(
            elements(&doc, "g", |n| n.attribute("class") == Some("panel")).len(),
            44
        );
        assert!(titles.len() >= 44);
        assert!(titles.iter().all(|t| t.attribute("data-n") == Some("4")));
        assert_eq!(
            elements(&doc, "polyline", |n| n.attribute("class")
                == Some("reference"))
            .len(),
            44
        );
        // Ungrouped: one mean of all strikes.
        let svg = &trace_svgs(
            &strikes,
            &KinematicsFigure::default(),
            &FigureStyle::default(),
        )[0]
        .1;
        let doc = parse(svg);
        let means = elements(&doc, "polyline", |n| n.attribute("class") == Some("mean"));
        assert_eq!(means.len(), 1);
        assert_eq!(means[0].attribute("data-group"), Some("all strikes"));
        assert!(trace_svgs(&[], &KinematicsFigure::default(), &FigureStyle::default()).is_empty());
        assert!(
            rotation_svg(
                &strikes,
                &KinematicsFigure::default(),
                &FigureStyle::default()
            )
            .is_empty()
        );
    }

    #[test]
    fn species_are_abbreviated_only_as_far_as_they_stay_apart() {
        let names = [
            "Thalassoma digramma",
            "Tautoga digramma",
            "Lepomis gibbosus",
            "lake 1",
        ];
        assert_eq!(distinct_short(names[0], &names), "Th. digramma");
        assert_eq!(distinct_short(names[1], &names), "Ta. digramma");
        assert_eq!(distinct_short(names[2], &names), "L. gibbosus");
        assert_eq!(distinct_short(names[3], &names), "lake 1");
    }

    /// The figures are as wide as asked (they ignored `--figure-width` before).
    #[test]
    fn the_width_is_the_one_asked_for() {
        let owned = [strike("x", 1.0, 5), strike("y", 2.0, 7)];
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        for w in ["85mm", "175mm"] {
            let style = FigureStyle {
                width: Some(crate::parse_length(w).unwrap()),
                ..FigureStyle::default()
            };
            let svg = &trace_svgs(&strikes, &KinematicsFigure::default(), &style)[0].1;
            assert_eq!(parse(svg).root_element().attribute("width"), Some(w));
        }
    }
}
