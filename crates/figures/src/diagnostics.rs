//! Diagnostic figures of `jawlink decouple`'s fits, from the statistics it already computes
//! (`contrasts.csv`, `fitted.csv`):
//!
//! - [`contrasts_svg`]: for each trait of an independent-contrasts fit, |standardized
//!   contrast| against its SD √(v₁ + v₂), the diagnostic of Garland, Harvey & Ives (1992,
//!   Syst. Biol. 41:18–32): with branch lengths that fit the trait's evolution there is no
//!   trend; the OLS line of |c| on SD is drawn and its r, p and m stated (the `contrast_x_r`,
//!   `contrast_x_p`, ... of `regressions.csv`).
//! - [`residuals_svg`]: for each OLS or PGLS fit, residual against fitted value, with the
//!   zero line; the species with the largest |residual| (and any asked for) are named.
//!
//! One panel per trait or fit, in a grid as wide as the style asks (one column below about
//! 100 mm, two above); every point of every fit is drawn (1,000 species included).

use super::chart::{Axes, TITLE_PITCH, draw_marker, extent, fit_label, padded};
use super::labels::{Obstacles, Rect, place, place_clear};
use super::style::{FigureStyle, Marker, SERIES_COLOURS, text_width, wrap, wrap_runs};
use super::svg::{SvgDoc, drawable, message_svg, num, plain, value};

/// The |contrast| against SD of one trait of an independent-contrasts fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ContrastTrait {
    /// The trait, in the field's words (an axis label).
    pub label: String,
    /// Which fit the contrasts come from (`difference ~ body_length`).
    pub fit: String,
    /// Per internal node: the standardized contrast and its SD.
    pub contrasts: Vec<(f64, f64)>,
    /// Pearson's r of |c| with the SD, the OLS slope of |c| on SD, its two-sided p
    /// (`comparative::contrast_check`); `None` below three contrasts.
    pub check: Option<(f64, f64, f64)>,
}

/// Residuals of one fit with an intercept.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualFit {
    /// The fit (`difference ~ body_length, OLS`).
    pub fit: String,
    /// Per species: name, fitted value, residual.
    pub points: Vec<(String, f64, f64)>,
}

/// Species named per residual panel without being asked.
const NAMED_RESIDUALS: usize = 3;
/// Narrowest panel, in body font sizes.
const PANEL_MIN_EM: f64 = 24.0;

/// One scatter panel.
struct Panel {
    title: String,
    note: String,
    x_label: String,
    y_label: String,
    points: Vec<(String, f64, f64)>,
    /// `(intercept, slope)` of a line to draw across the panel, and whether it is the zero
    /// reference (grey, dashed) rather than a fit.
    line: Option<((f64, f64), bool)>,
    /// Names to write beside their points.
    named: Vec<String>,
}

/// |standardized contrast| against its SD, one panel per trait; a figure saying so when no
/// trait has contrasts.
pub fn contrasts_svg(traits: &[ContrastTrait], style: &FigureStyle) -> String {
    let title = "Independent contrasts: |standardized contrast| against its SD";
    let panels: Vec<Panel> = traits
        .iter()
        .filter(|t| {
            t.contrasts
                .iter()
                .any(|(c, sd)| drawable(*c) && drawable(*sd))
        })
        .map(|t| {
            let points: Vec<(String, f64, f64)> = t
                .contrasts
                .iter()
                .filter(|(c, sd)| drawable(*c) && drawable(*sd))
                .map(|(c, sd)| (String::new(), *sd, c.abs()))
                .collect();
            let m = points.len();
            let (note, line) = match t.check {
                Some((r, slope, p)) => {
                    let ma = points.iter().map(|p| p.2).sum::<f64>() / m as f64;
                    let ms = points.iter().map(|p| p.1).sum::<f64>() / m as f64;
                    (
                        format!("r = {}, p {}, m = {m} contrasts", value_3(r), p_text(p)),
                        Some(((ma - slope * ms, slope), false)),
                    )
                }
                None => (format!("m = {m} contrasts (too few for r)"), None),
            };
            Panel {
                title: format!("{} ({})", plain(&t.label), plain(&t.fit)),
                note,
                x_label: "SD of the contrast, √(v₁ + v₂)".to_owned(),
                y_label: "|standardized contrast|".to_owned(),
                points,
                line,
                named: Vec::new(),
            }
        })
        .collect();
    if panels.is_empty() {
        return message_svg(title, "no contrasts to plot");
    }
    let subtitle = "No trend with the SD when the branch lengths fit the trait (Garland, Harvey & Ives 1992); line: OLS of |contrast| on SD";
    render(title, subtitle, &panels, style)
}

/// Residual against fitted value, one panel per fit, the zero line dashed; the species with
/// the largest |residual| and those of `label` named beside their points.
pub fn residuals_svg(fits: &[ResidualFit], label: &[String], style: &FigureStyle) -> String {
    let title = "Residuals of the across-species fits";
    let panels: Vec<Panel> = fits
        .iter()
        .filter(|f| f.points.iter().any(|p| drawable(p.1) && drawable(p.2)))
        .map(|f| {
            let points: Vec<(String, f64, f64)> = f
                .points
                .iter()
                .filter(|p| drawable(p.1) && drawable(p.2))
                .map(|(s, x, y)| (plain(s), *x, *y))
                .collect();
            let mut by_size: Vec<&(String, f64, f64)> = points.iter().collect();
            by_size.sort_by(|a, b| b.2.abs().total_cmp(&a.2.abs()).then(a.0.cmp(&b.0)));
            let mut named: Vec<String> = by_size
                .iter()
                .take(NAMED_RESIDUALS)
                .map(|p| p.0.clone())
                .collect();
            for l in label {
                let l = plain(l);
                if points.iter().any(|p| p.0 == l) && !named.contains(&l) {
                    named.push(l);
                }
            }
            Panel {
                title: plain(&f.fit),
                note: format!("n = {} species", points.len()),
                x_label: "fitted value".to_owned(),
                y_label: "residual".to_owned(),
                points,
                line: Some(((0.0, 0.0), true)),
                named,
            }
        })
        .collect();
    if panels.is_empty() {
        return message_svg(title, "no fits to plot");
    }
    let subtitle = format!(
        "Named: the {NAMED_RESIDUALS} largest |residuals| of each fit{}",
        if label.is_empty() {
            ""
        } else {
            " and the species asked for"
        }
    );
    render(title, &subtitle, &panels, style)
}

/// A p value: "= 0.040", or "< 0.001".
fn p_text(p: f64) -> String {
    if p < 0.001 {
        "< 0.001".to_owned()
    } else {
        format!("= {}", value_3(p))
    }
}

/// r or p with three decimals.
fn value_3(v: f64) -> String {
    let s = format!("{v:.3}");
    if s == "-0.000" { "0".to_owned() } else { s }
}

fn render(title: &str, subtitle: &str, panels: &[Panel], style: &FigureStyle) -> String {
    let f = style.font_px();
    let width = style.width_px(720.0);
    let margin = f * 0.9;
    let inner = width - 2.0 * margin;
    let heading = wrap_runs(&[(title, false)], inner, f * 1.2);
    let title_y = margin + f * 1.2;
    let subtitle_y = title_y + heading.len() as f64 * f * TITLE_PITCH - f * 0.25;
    let sub = wrap(subtitle, inner, f * 0.95);
    let top = subtitle_y + sub.len() as f64 * f * 1.2 + f * 0.4;
    let gap = f * 1.5;
    let cols = (((inner + gap) / (PANEL_MIN_EM * f + gap)).floor() as usize).clamp(1, panels.len());
    let rows = panels.len().div_ceil(cols);
    let cell_w = (inner - gap * (cols - 1) as f64) / cols as f64;
    let panel_font = f * 0.95;
    let heads: Vec<Vec<String>> = panels
        .iter()
        .map(|p| {
            let mut l = wrap(&p.title, cell_w, panel_font);
            l.extend(wrap(&p.note, cell_w, f * 0.85));
            l
        })
        .collect();
    let head_h = heads.iter().map(Vec::len).max().unwrap_or(1) as f64 * f * 1.2 + f * 0.3;
    let frame_h = (cell_w * 0.62).max(8.0 * f);
    let below = 4.0 + f * 0.9 * 1.05 + f * 1.9;
    let cell_h = head_h + frame_h + below + f * 0.6;
    let natural = top + rows as f64 * cell_h + margin;
    let height = style.height_px(natural).max(natural);
    let (sw, sh) = style.size_attrs(width, height);
    let mut doc = SvgDoc::sized(width, height, (&sw, &sh));
    let sub_runs: Vec<Vec<(String, bool)>> = sub.iter().map(|l| vec![(l.clone(), false)]).collect();
    super::chart::draw_headings(
        &mut doc,
        width / 2.0,
        f,
        (&heading, title_y),
        (&sub_runs, subtitle_y),
    );
    for (k, p) in panels.iter().enumerate() {
        let (r, c) = (k / cols, k % cols);
        let l = margin + c as f64 * (cell_w + gap);
        let t = top + r as f64 * cell_h;
        doc.open_group(&[("class", "panel")]);
        for (i, line) in heads[k].iter().enumerate() {
            let is_title = i < wrap(&p.title, cell_w, panel_font).len();
            let size = if is_title { panel_font } else { f * 0.85 };
            doc.text(
                (l + cell_w / 2.0, t + (i as f64 + 1.0) * f * 1.2),
                line,
                &[
                    ("text-anchor", "middle"),
                    ("font-size", &num(size)),
                    ("fill", if is_title { "#111" } else { "#333" }),
                    (
                        "class",
                        if is_title {
                            "panel-title"
                        } else {
                            "panel-note"
                        },
                    ),
                ],
            );
        }
        draw_panel(&mut doc, p, (l, t + head_h, cell_w, frame_h), f);
        doc.close_group();
    }
    doc.finish()
}

/// Axes, line, points and names of one panel in the cell `(left, top, width, frame height)`.
fn draw_panel(doc: &mut SvgDoc, p: &Panel, (l, t, w, h): (f64, f64, f64, f64), f: f64) {
    let x = extent(p.points.iter().map(|q| q.1)).unwrap_or((0.0, 1.0));
    let mut ys: Vec<f64> = p.points.iter().map(|q| q.2).collect();
    if matches!(p.line, Some((_, true))) {
        ys.push(0.0);
    }
    let y = extent(ys).unwrap_or((0.0, 1.0));
    let (x, y) = (padded(x.0, x.1), padded(y.0, y.1));
    let ytw = super::chart::y_tick_width(y, h, f * 0.9);
    let left = l + f * 1.6 + ytw + 10.0;
    let axes = Axes::new((left, t, l + w - f * 0.5, t + h), x, y);
    let x_label = fit_label(&p.x_label, w - (left - l), f);
    axes.draw(doc, &x_label, &p.y_label, f, true);
    let frame: Rect = axes.frame;
    let mut lines = Vec::new();
    if let Some(((a, b), zero)) = p.line {
        let ends = [(x.0, a + b * x.0), (x.1, a + b * x.1)];
        // Clip to the frame's y range.
        let (p0, p1) = (
            axes.px(clip(ends[0], ends[1], y)),
            axes.px(clip(ends[1], ends[0], y)),
        );
        let attrs: Vec<(&str, &str)> = if zero {
            vec![
                ("stroke", "#777"),
                ("stroke-dasharray", "5 4"),
                ("class", "zero-line"),
            ]
        } else {
            vec![
                ("stroke", SERIES_COLOURS[1]),
                ("stroke-width", "1.5"),
                ("class", "fit-line"),
            ]
        };
        doc.line(p0, p1, &attrs);
        lines.push((p0, p1));
    }
    let r = f * 0.25;
    let mut boxes = Vec::with_capacity(p.points.len());
    doc.open_group(&[("class", "points")]);
    for (name, a, b) in &p.points {
        let at = axes.px((*a, *b));
        let (vx, vy) = (value(*a), value(*b));
        let mut extra: Vec<(&str, &str)> =
            vec![("class", "point"), ("data-x", &vx), ("data-y", &vy)];
        if !name.is_empty() {
            extra.push(("data-species", name));
        }
        draw_marker(doc, Marker::Circle, at, r, SERIES_COLOURS[0], &extra);
        boxes.push((at.0 - r, at.1 - r, at.0 + r, at.1 + r));
    }
    doc.close_group();
    if p.named.is_empty() {
        return;
    }
    let font = f * 0.85;
    let mut obstacles = Obstacles::new(boxes, lines);
    let mut placed: Vec<Rect> = Vec::new();
    doc.open_group(&[
        ("class", "names"),
        ("font-size", &num(font)),
        ("fill", "#111"),
    ]);
    for name in &p.named {
        let Some((_, a, b)) = p.points.iter().find(|q| q.0 == *name) else {
            continue;
        };
        let size = (text_width(name, font), font);
        // A clear spot, else the least covered one, on a white halo over the markers.
        let anchor = axes.px((*a, *b));
        let (at, bx) = place_clear(anchor, size, frame, &obstacles).unwrap_or_else(|| {
            let (at, bx, _) = place(anchor, size, frame, &obstacles);
            (at, bx)
        });
        // Never on another name, never outside the frame.
        let off = bx.0 < frame.0 || bx.2 > frame.2 || bx.1 < frame.1 || bx.3 > frame.3;
        if off || placed.iter().any(|b| crate::labels::overlap(*b, bx) > 0.0) {
            continue;
        }
        placed.push(bx);
        obstacles.push_box(bx);
        doc.text(
            (at.x, at.y),
            name,
            &[
                ("text-anchor", at.anchor),
                ("data-name", name),
                ("stroke", "white"),
                ("stroke-width", "3"),
                ("paint-order", "stroke"),
            ],
        );
    }
    doc.close_group();
}

/// The point of the segment `from`-`to` where it enters the y range, `from` when inside.
fn clip(from: (f64, f64), to: (f64, f64), (lo, hi): (f64, f64)) -> (f64, f64) {
    let y = from.1.clamp(lo, hi);
    if (y - from.1).abs() < f64::EPSILON || (to.1 - from.1).abs() < f64::EPSILON {
        return (from.0, y);
    }
    let s = (y - from.1) / (to.1 - from.1);
    (from.0 + s * (to.0 - from.0), y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{elements, parse, texts};

    fn traits(m: usize) -> Vec<ContrastTrait> {
        let contrasts: Vec<(f64, f64)> = (0..m)
            .map(|i| ((i as f64 * 0.37).sin(), 0.2 + (i % 7) as f64 * 0.1))
            .collect();
        vec![ContrastTrait {
            label: "KT difference".into(),
            fit: "difference ~ body_length".into(),
            contrasts: contrasts.clone(),
            check: Some((0.12, 0.3, 0.04)),
        }]
    }

    fn fits(n: usize) -> Vec<ResidualFit> {
        let points: Vec<(String, f64, f64)> = (0..n)
            .map(|i| {
                (
                    format!("Genus{i} species"),
                    i as f64 * 0.01,
                    ((i * 7919) % 101) as f64 / 100.0 - 0.5,
                )
            })
            .collect();
        vec![
            ResidualFit {
                fit: "difference ~ body_length, OLS".into(),
                points: points.clone(),
            },
            ResidualFit {
                fit: "difference ~ body_length, PGLS (Brownian motion)".into(),
                points,
            },
        ]
    }

    #[test]
    fn every_contrast_is_a_point_with_the_check_stated() {
        let svg = contrasts_svg(&traits(149), &FigureStyle::default());
        let doc = parse(&svg);
        let pts = elements(&doc, "circle", |n| n.attribute("class") == Some("point"));
        assert_eq!(pts.len(), 149);
        // y is |c|: never negative.
        assert!(
            pts.iter()
                .all(|p| p.attribute("data-y").unwrap().parse::<f64>().unwrap() >= 0.0)
        );
        let t = texts(&doc);
        assert!(
            t.iter()
                .any(|s| s == "r = 0.120, p = 0.040, m = 149 contrasts"),
            "{t:?}"
        );
        assert_eq!(
            elements(&doc, "line", |n| n.attribute("class") == Some("fit-line")).len(),
            1
        );
        assert!(contrasts_svg(&[], &FigureStyle::default()).contains("no contrasts to plot"));
    }

    #[test]
    fn residuals_name_the_largest_and_those_asked_for() {
        let svg = residuals_svg(
            &fits(150),
            &["Genus7 species".into()],
            &FigureStyle::default(),
        );
        let doc = parse(&svg);
        assert_eq!(
            elements(&doc, "g", |n| n.attribute("class") == Some("panel")).len(),
            2
        );
        let names: Vec<&str> = elements(&doc, "text", |n| n.attribute("data-name").is_some())
            .iter()
            .filter_map(|n| n.attribute("data-name"))
            .collect();
        assert!(names.contains(&"Genus7 species"), "{names:?}");
        assert!(names.len() <= 2 * (NAMED_RESIDUALS + 1));
        assert_eq!(
            elements(&doc, "line", |n| n.attribute("class") == Some("zero-line")).len(),
            2
        );
    }
}
