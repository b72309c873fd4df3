//! The survey figure: a summary value (KT) by species and mechanism, every specimen as an
//! open circle with the mean (bar) ± SD (whisker) beside it; within a species the mechanisms
//! stand side by side (oral beside pharyngeal where a species has both).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{colour, err, extent, padded, with_legend_room};
use super::stats::mean_sd;
use super::svg::{drawable, message_svg, plain};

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
}

const TITLE: &str = "Kinematic transmission by species and mechanism";

/// The figure's title: [`TITLE`] for KT keys, else the plotted key's name.
fn title(rows: &[&SurveyPoint]) -> String {
    match rows.first() {
        Some(r) if !r.key.contains("kt") => format!("{} by species and mechanism", plain(&r.key)),
        _ => TITLE.to_owned(),
    }
}
/// Share of a species' slot that its mechanisms fill.
const CLUSTER: f64 = 0.7;

/// A series: one mechanism and key, one colour and legend entry.
#[derive(Debug, Clone, PartialEq)]
struct Series {
    mechanism: String,
    key: String,
}

/// Draws the survey; rows with the same species, mechanism and key are pooled. Rows without
/// finite values are left out, and a survey with none at all gives a figure saying so.
pub fn survey_svg(rows: &[SurveyPoint]) -> String {
    let rows: Vec<&SurveyPoint> = rows
        .iter()
        .filter(|r| r.values.iter().any(|v| drawable(*v)))
        .collect();
    if rows.is_empty() {
        return message_svg(TITLE, "no values to plot");
    }
    render(&rows).unwrap_or_else(|e| message_svg(&title(&rows), &e))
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

/// The pooled finite values of one species and series.
fn values_of<'a>(rows: &'a [&SurveyPoint], species: &'a str, s: &'a Series) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.species == species && r.mechanism == s.mechanism && r.key == s.key)
        .flat_map(|r| r.values.iter().copied())
        .filter(|v| drawable(*v))
        .collect()
}

fn render(rows: &[&SurveyPoint]) -> Result<String, String> {
    let species = first_seen(rows.iter().map(|r| r.species.as_str()));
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

    // Each (species, series) cell with values, placed within its species' slot.
    let mut cells: Vec<(usize, f64, Vec<f64>)> = Vec::new();
    for (si, sp) in species.iter().enumerate() {
        let present: Vec<usize> = (0..series.len())
            .filter(|&k| !values_of(rows, sp, &series[k]).is_empty())
            .collect();
        // A lone mechanism is as wide as one of a pair, centred on its species.
        let width = CLUSTER / present.len().max(2) as f64;
        let left = si as f64 - width * present.len() as f64 / 2.0;
        for (slot, &k) in present.iter().enumerate() {
            let x = left + width * (slot as f64 + 0.5);
            cells.push((k, x, values_of(rows, sp, &series[k])));
        }
    }
    let slot_width = cells_width(&species, &cells);

    let spread = cells.iter().flat_map(|(_, _, v)| {
        let sd = mean_sd(v.iter().copied()).and_then(|s| s.sd.map(|sd| (s.mean, sd)));
        v.iter()
            .copied()
            .chain(sd.into_iter().flat_map(|(m, sd)| [m - sd, m + sd]))
    });
    let (y0, y1) = extent(spread).ok_or("no values")?;
    let (y0, y1) = padded(y0, y1);
    let (y0, y1) = with_legend_room(y0, y1, 0.25);
    let n = species.len();
    // Each species gets room for its name (about 7 px a character at 13 px).
    let longest = species.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    let per_species = (longest.saturating_mul(7).saturating_add(24)).max(130);
    let width = per_species
        .saturating_mul(n)
        .saturating_add(160)
        .clamp(640, 8000) as u32;

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title(rows), ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            // Species names are drawn below, one per slot, not at plotters' numeric ticks.
            .x_labels(0)
            .x_desc("species")
            .y_desc(&y_label)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .bold_line_style(RGBColor(225, 225, 225))
            .light_line_style(RGBColor(247, 247, 247))
            .draw()
            .map_err(err)?;

        for (k, s) in series.iter().enumerate() {
            let ink = colour(k);
            let mine: Vec<&(usize, f64, Vec<f64>)> = cells.iter().filter(|c| c.0 == k).collect();
            let dots = mine.iter().flat_map(|(_, x, v)| {
                v.iter().enumerate().map(move |(j, &y)| {
                    // Deterministic jitter (golden-ratio sequence) keeps ties visible.
                    let dx = ((j as f64 * 0.618_034).fract() - 0.5) * 0.2 * slot_width;
                    Circle::new((x - 0.15 * slot_width + dx, y), 3, ink.stroke_width(1))
                })
            });
            chart
                .draw_series(dots)
                .map_err(err)?
                .label(series_label(s, &series))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], ink.mix(0.8).filled())
                });
            for (_, x, v) in &mine {
                let Some(stat) = mean_sd(v.iter().copied()) else {
                    continue;
                };
                let cx = x + 0.2 * slot_width;
                let half = 0.16 * slot_width;
                let bar = PathElement::new(
                    vec![(cx - half, stat.mean), (cx + half, stat.mean)],
                    ink.stroke_width(3),
                );
                chart.draw_series(std::iter::once(bar)).map_err(err)?;
                if let Some(sd) = stat.sd {
                    let cap = half * 0.5;
                    let (lo, hi) = (stat.mean - sd, stat.mean + sd);
                    let whisker = [
                        vec![(cx, lo), (cx, hi)],
                        vec![(cx - cap, lo), (cx + cap, lo)],
                        vec![(cx - cap, hi), (cx + cap, hi)],
                    ];
                    chart
                        .draw_series(whisker.map(|p| PathElement::new(p, ink.stroke_width(1))))
                        .map_err(err)?;
                }
            }
        }
        let name_style = ("sans-serif", 13)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        for (i, name) in species.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(i as f64, y0));
            root.draw(&Text::new(plain(name), (px, py + 8), name_style.clone()))
                .map_err(err)?;
        }
        super::chart::draw_legend(&mut chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Width of one mechanism's place within a species slot (the narrowest in the figure).
fn cells_width(species: &[&str], cells: &[(usize, f64, Vec<f64>)]) -> f64 {
    let per_species = (0..species.len())
        .map(|si| {
            cells
                .iter()
                .filter(|(_, x, _)| (x - si as f64).abs() <= 0.5)
                .count()
        })
        .max()
        .unwrap_or(1)
        .max(2);
    CLUSTER / per_species as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::test_support::{attr, elements, parse, points, texts};

    fn row(species: &str, mechanism: &str, key: &str, values: &[f64]) -> SurveyPoint {
        SurveyPoint {
            species: species.into(),
            mechanism: mechanism.into(),
            key: key.into(),
            axis_label: None,
            values: values.to_vec(),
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

    fn stroke_is(colour_index: usize) -> impl Fn(&roxmltree::Node) -> bool {
        let c = colour(colour_index);
        let hex = format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
        move |n| n.attribute("stroke") == Some(hex.as_str())
    }

    #[test]
    fn every_specimen_is_a_point_with_mean_and_sd_per_group() {
        let svg = survey_svg(&rows());
        let doc = parse(&svg);
        assert_eq!(elements(&doc, "circle", |_| true).len(), 6);
        let bars = elements(&doc, "polyline", |n| {
            n.attribute("stroke-width") == Some("3")
        });
        assert_eq!(bars.len(), 3, "one mean bar per group with values");
        // Whiskers (stem and two caps) only where SD is defined: two groups, not Cus dus.
        let whiskers = elements(&doc, "polyline", |n| {
            n.attribute("stroke-width") == Some("1") && n.attribute("stroke") != Some("#000000")
        });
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
    }

    #[test]
    fn oral_stands_beside_pharyngeal_within_a_species() {
        let svg = survey_svg(&rows());
        let doc = parse(&svg);
        let xs = |k: usize| -> Vec<f64> {
            elements(&doc, "circle", stroke_is(k))
                .iter()
                .map(|n| attr(n, "cx"))
                .collect()
        };
        let (oral, pharyngeal) = (xs(0), xs(1));
        assert_eq!((oral.len(), pharyngeal.len()), (3, 3));
        let aus_pharyngeal = &pharyngeal[..2];
        let cus = pharyngeal[2];
        let max_oral = oral.iter().cloned().fold(f64::MIN, f64::max);
        assert!(aus_pharyngeal.iter().all(|&x| x > max_oral && x < cus));
        // Cus dus has one mechanism only: it stands centred, not in an oral gap.
        let bars = elements(&doc, "polyline", |n| {
            n.attribute("stroke-width") == Some("3")
        });
        let centre = |n: &roxmltree::Node| {
            let p = points(n);
            (p[0].0 + p[1].0) / 2.0
        };
        let aus_mid = (centre(&bars[0]) + centre(&bars[2])) / 2.0;
        assert!(cus - aus_mid > 0.0);
    }

    #[test]
    fn groups_pool_and_several_keys_are_named() {
        let svg = survey_svg(&[
            row("A", "oral", "kt", &[0.5]),
            row("A", "oral", "kt", &[0.7]),
            row("A", "oral", "kt_finite", &[0.6, 0.61]),
        ]);
        let doc = parse(&svg);
        let bars = elements(&doc, "polyline", |n| {
            n.attribute("stroke-width") == Some("3")
        });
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
        assert!(t.contains(&"A & <B>".to_owned()), "{t:?}");
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let svg = survey_svg(&[
            row("A", "oral", "kt", &[f64::MAX, -f64::MAX, 0.0]),
            row("B", "oral", "kt", &[1e-300, 2e-300]),
        ]);
        parse(&svg);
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
