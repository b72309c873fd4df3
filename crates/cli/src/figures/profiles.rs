//! Motion profiles of a specimen set: for every step quantity, the mean across specimens at
//! each step with a ± 1 SD band, against the driver (the first step column).
//!
//! One SVG per quantity, named `profiles-<set>-<key>.svg` (both parts made file-safe by
//! [`super::chart::slug`]), so a quantity's figure keeps its name whatever else is plotted.

use linkage_core::mechanism::Mechanism;
use linkage_core::report::Report;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{colour, err, extent, padded, slug, with_legend_room};
use super::stats::mean_sd;
use super::style::{axis_label, display_unit};
use super::svg::{drawable, message_svg, plain};

/// Panel size in pixels.
const SIZE: (u32, u32) = (720, 440);
/// Height of the title block above the chart.
const HEADER_PX: u32 = 50;
/// Subtitles (the quantity's meaning) longer than this are cut.
const SUBTITLE_CHARS: usize = 105;

/// One step of a profile: driver value, and the quantity's mean, SD and sample size.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StepStat {
    x: f64,
    mean: f64,
    sd: Option<f64>,
}

/// Everything one panel shows.
struct Panel {
    title: String,
    subtitle: String,
    x_label: String,
    y_label: String,
    specimens: usize,
    /// One entry per step; `None` where the step has no driver value or no values.
    steps: Vec<Option<StepStat>>,
}

/// Draws mean ± SD profiles of every step quantity of a set, one SVG per quantity.
///
/// Returns `(file name, svg)` pairs in the order of the reports' step columns. The x axis is
/// the first step column (the driver); every other column with at least one value gets a
/// panel, labelled with the unit from `mechanism.step_quantities()` (`"length"` becomes
/// `units`). Specimens are aligned by step index; reports whose first column is not the first
/// report's driver are left out. With one specimen (SD undefined) only the mean is drawn. No
/// reports or no step columns give no files.
pub fn profile_svgs(
    set_label: &str,
    mechanism: &dyn Mechanism,
    reports: &[&Report],
    units: &str,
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
    let x_label = plain(&quantity_axis(mechanism, driver, units));
    let mut files: Vec<(String, String)> = keys
        .into_iter()
        .filter_map(|key| {
            let steps = step_stats(reports, driver, key);
            if steps.iter().all(Option::is_none) {
                return None;
            }
            let panel = Panel {
                title: plain(&format!("{set_label}: {key}")),
                subtitle: plain(&meaning(mechanism, key)),
                x_label: x_label.clone(),
                y_label: plain(&quantity_axis(mechanism, key, units)),
                specimens: reports.iter().filter(|r| has_values(r, key)).count(),
                steps,
            };
            let svg = render(&panel).unwrap_or_else(|e| message_svg(&panel.title, &e));
            Some((
                format!("profiles-{}-{}.svg", slug(set_label), slug(key)),
                svg,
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

fn has_values(report: &Report, key: &str) -> bool {
    report
        .step_column(key)
        .is_some_and(|c| c.iter().any(Option::is_some))
}

fn meaning(mechanism: &dyn Mechanism, key: &str) -> String {
    mechanism
        .step_quantities()
        .iter()
        .find(|q| q.key == key)
        .map_or_else(|| key.to_owned(), |q| q.meaning.to_string())
}

/// Axis label of a step column: the source's label for it (else its key) and its unit.
fn quantity_axis(mechanism: &dyn Mechanism, key: &str, units: &str) -> String {
    let q = mechanism.step_quantities().iter().find(|q| q.key == key);
    let unit = q.and_then(|q| display_unit(&q.unit, units));
    let name = q.and_then(|q| q.paper_label.as_deref()).unwrap_or(key);
    axis_label(name, unit.as_deref())
}

/// `text` cut to `max` characters with an ellipsis (meanings can be a sentence long).
fn shorten(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        text.to_owned()
    } else {
        let cut: String = text.chars().take(max.saturating_sub(1)).collect();
        format!("{}…", cut.trim_end())
    }
}

/// Mean ± SD of `key` at each step index, across the reports that have that step.
fn step_stats(reports: &[&Report], driver: &str, key: &str) -> Vec<Option<StepStat>> {
    let rows = reports.iter().map(|r| r.steps.len()).max().unwrap_or(0);
    (0..rows)
        .map(|i| {
            let value = |r: &&Report, k: &str| r.step_value(i, k).filter(|v| drawable(*v));
            let x = mean_sd(reports.iter().filter_map(|r| value(r, driver)))?;
            let y = mean_sd(reports.iter().filter_map(|r| value(r, key)))?;
            Some(StepStat {
                x: x.mean,
                mean: y.mean,
                sd: y.sd,
            })
        })
        .collect()
}

/// Maximal runs of consecutive steps for which `keep` holds (gaps break lines and bands).
fn runs(steps: &[Option<StepStat>], keep: impl Fn(&StepStat) -> bool) -> Vec<Vec<StepStat>> {
    let mut out: Vec<Vec<StepStat>> = Vec::new();
    let mut current = Vec::new();
    for s in steps {
        match s {
            Some(s) if keep(s) => current.push(*s),
            _ if !current.is_empty() => out.push(std::mem::take(&mut current)),
            _ => {}
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

fn render(panel: &Panel) -> Result<String, String> {
    let stats: Vec<StepStat> = panel.steps.iter().flatten().copied().collect();
    let (x0, x1) = extent(stats.iter().map(|s| s.x)).ok_or("no driver values")?;
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { padded(x0, x1) };
    let low_high = stats.iter().flat_map(|s| {
        let sd = s.sd.unwrap_or(0.0);
        [s.mean - sd, s.mean + sd]
    });
    let (y0, y1) = extent(low_high).ok_or("no values")?;
    let (y0, y1) = padded(y0, y1);
    let (y0, y1) = with_legend_room(y0, y1, 0.18);
    let ink = colour(0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (header, body) = root.split_vertically(HEADER_PX);
        let centre = |size: u32| {
            ("sans-serif", size)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top))
        };
        let mid = SIZE.0 as i32 / 2;
        header
            .draw(&Text::new(panel.title.clone(), (mid, 8), centre(18)))
            .map_err(err)?;
        let subtitle = shorten(&panel.subtitle, SUBTITLE_CHARS);
        header
            .draw(&Text::new(subtitle, (mid, 32), centre(11)))
            .map_err(err)?;
        let mut chart = ChartBuilder::on(&body)
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .light_line_style(RGBColor(247, 247, 247))
            .bold_line_style(RGBColor(220, 220, 220))
            .draw()
            .map_err(err)?;

        for (i, run) in runs(&panel.steps, |s| s.sd.is_some()).iter().enumerate() {
            let upper = run.iter().map(|s| (s.x, s.mean + s.sd.unwrap_or(0.0)));
            let lower = run
                .iter()
                .rev()
                .map(|s| (s.x, s.mean - s.sd.unwrap_or(0.0)));
            let band = Polygon::new(
                upper.chain(lower).collect::<Vec<_>>(),
                ink.mix(0.2).filled(),
            );
            let anno = chart.draw_series(std::iter::once(band)).map_err(err)?;
            if i == 0 {
                anno.label("± 1 SD").legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 22, y + 6)], ink.mix(0.2).filled())
                });
            }
        }
        let mean_label = format!("mean (n = {})", panel.specimens);
        for (i, run) in runs(&panel.steps, |_| true).iter().enumerate() {
            let line = LineSeries::new(run.iter().map(|s| (s.x, s.mean)), ink.stroke_width(2));
            let anno = chart.draw_series(line).map_err(err)?;
            if i == 0 {
                anno.label(mean_label.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], ink.stroke_width(2))
                });
            }
        }
        chart
            .draw_series(
                stats
                    .iter()
                    .map(|s| Circle::new((s.x, s.mean), 2, ink.filled())),
            )
            .map_err(err)?;
        super::chart::draw_legend(&mut chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::test_support::{elements, parse, points, texts};
    use linkage_core::mechanism::{LandmarkDef, MechanismError, ParameterDef, Quantity, Specimen};

    struct Stub;
    const STEPS: &[Quantity] = &[
        Quantity::new(
            "input_rotation_deg",
            "deg",
            "Input rotation since rest",
            Some("Input rotation"),
        ),
        Quantity::new("gape", "length", "Gape", None),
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
        let mut r = Report::with_step_keys(["input_rotation_deg", "gape", "kt", "never"]);
        for i in 0..STEP_COUNT {
            let x = i as f64 * 3.0;
            let gape = if gap && i == 5 {
                f64::NAN
            } else {
                1.0 + 0.1 * x * k
            };
            r.push_step([x, gape, 0.5 + 0.01 * x * k, f64::NAN]);
        }
        r
    }

    /// Polylines of the mean (2 px wide) with more than the legend sample's two points.
    fn mean_lines(svg: &str) -> usize {
        let doc = parse(svg);
        elements(&doc, "polyline", |n| {
            n.attribute("stroke-width") == Some("2") && points(n).len() > 2
        })
        .len()
    }

    #[test]
    fn one_file_per_quantity_with_values_named_by_set_and_key() {
        let reps = [report(1.0, false), report(1.2, false), report(0.8, false)];
        let refs: Vec<&Report> = reps.iter().collect();
        let files = profile_svgs("Cichla sp. A", &Stub, &refs, "mm");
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
    fn mean_points_sd_band_and_labels() {
        let reps = [report(1.0, false), report(1.2, false), report(0.8, false)];
        let refs: Vec<&Report> = reps.iter().collect();
        let files = profile_svgs("set", &Stub, &refs, "mm");
        let svg = &files[0].1;
        let doc = parse(svg);
        assert_eq!(elements(&doc, "circle", |_| true).len(), STEP_COUNT);
        assert_eq!(elements(&doc, "polygon", |_| true).len(), 1);
        assert_eq!(mean_lines(svg), 1);
        let t = texts(&doc);
        for label in [
            "set: gape",
            "Gape",
            "gape (mm)",
            "Input rotation (deg)",
            "mean (n = 3)",
            "± 1 SD",
        ] {
            assert!(t.contains(&label.to_owned()), "{label} missing in {t:?}");
        }
        // A ratio has no unit on its axis.
        let kt = parse(&files[1].1);
        assert!(texts(&kt).contains(&"KT".to_owned()));
    }

    #[test]
    fn a_single_specimen_draws_the_mean_only() {
        let one = report(1.0, false);
        let files = profile_svgs("one", &Stub, &[&one], "mm");
        let doc = parse(&files[0].1);
        assert!(elements(&doc, "polygon", |_| true).is_empty());
        assert_eq!(elements(&doc, "circle", |_| true).len(), STEP_COUNT);
        let t = texts(&doc);
        assert!(t.contains(&"mean (n = 1)".to_owned()) && !t.contains(&"± 1 SD".to_owned()));
    }

    #[test]
    fn absent_cells_break_the_line_and_band() {
        let reps = [report(1.0, true), report(1.1, true)];
        let refs: Vec<&Report> = reps.iter().collect();
        let files = profile_svgs("gaps", &Stub, &refs, "");
        let doc = parse(&files[0].1);
        assert_eq!(elements(&doc, "circle", |_| true).len(), STEP_COUNT - 1);
        assert_eq!(elements(&doc, "polygon", |_| true).len(), 2);
        assert_eq!(mean_lines(&files[0].1), 2);
    }

    #[test]
    fn odd_sets_give_no_files_or_small_ones() {
        assert!(profile_svgs("none", &Stub, &[], "mm").is_empty());
        let blank = Report::default();
        assert!(profile_svgs("blank", &Stub, &[&blank], "mm").is_empty());
        // Specimens of different lengths, and a flat profile (zero range).
        let mut short = Report::with_step_keys(["input_rotation_deg", "gape"]);
        short.push_step([0.0, 1.0]);
        let mut long = Report::with_step_keys(["input_rotation_deg", "gape"]);
        long.push_step([0.0, 1.0]);
        long.push_step([0.0, 1.0]);
        let files = profile_svgs("odd", &Stub, &[&short, &long], "mm");
        assert_eq!(files.len(), 1);
        parse(&files[0].1);
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let mut r = Report::with_step_keys(["input_rotation_deg", "gape", "kt"]);
        r.push_step([0.0, f64::MAX, 1e-300]);
        r.push_step([1e-300, -f64::MAX, 2e-300]);
        r.push_step([f64::MAX, 0.0, -1e-300]);
        let reps = [r.clone(), r];
        let refs: Vec<&Report> = reps.iter().collect();
        for (_, svg) in profile_svgs("huge", &Stub, &refs, "mm") {
            parse(&svg);
        }
    }

    #[test]
    fn reports_with_another_driver_are_left_out() {
        let mut other = Report::with_step_keys(["time", "gape"]);
        other.push_step([0.0, 100.0]);
        let reps = [report(1.0, false), other];
        let refs: Vec<&Report> = reps.iter().collect();
        let files = profile_svgs("mixed", &Stub, &refs, "mm");
        let t = texts(&parse(&files[0].1));
        assert!(t.contains(&"mean (n = 1)".to_owned()), "{t:?}");
    }

    #[test]
    fn file_names_never_repeat() {
        let mut r = Report::with_step_keys(["input_rotation_deg", "Gape", "gape", "GAPE"]);
        r.push_step([0.0, 1.0, 2.0, 3.0]);
        let names: Vec<String> = profile_svgs("s", &Stub, &[&r], "")
            .into_iter()
            .map(|(n, _)| n)
            .collect();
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
    fn long_meanings_are_shortened() {
        assert_eq!(shorten("abc", 5), "abc");
        assert_eq!(shorten("abcdef", 4), "abc…");
    }
}
