//! Issue 23 item 6 for the figure kinds added with it (kinematics traces and rotations per
//! group, the faceted survey, the contrasts diagnostic and the residuals): at 85 mm, 175 mm
//! and the default width, with 1, 6 and 60 groups, every figure parses, no two text boxes
//! (from the font size and string length) overlap, none leaves the canvas, none crosses a
//! plotted line (means, strikes, model and fit lines, whiskers), and nothing is NaN.

use crate::labels::{Rect, crosses, overlap};
use crate::test_support::{outside_canvas, parse, text_boxes, translation};
use crate::{
    ContrastTrait, DifferencePoint, FigureStyle, FittedLine, FrameAxis, KinematicsFigure,
    ResidualFit, SpeciesMeans, SurveyOrder, SurveyPoint, contrasts_svg, difference_svg,
    residuals_svg, rotation_svg, species_means_svg, survey_svg_faceted, trace_svgs,
};
use kinematics::StrikeKinematics;
use kinematics::in_vivo::{InVivoFourBar, LinkRigidity};
use kinematics::measure::Series;
use kinematics::scheme::{KtLink, Unit};
use linkage_core::fourbar::Link;

/// Classes of the plotted lines text must not cross.
const PLOTTED: &[&str] = &[
    "mean",
    "strike",
    "reference",
    "model",
    "fit-line",
    "zero-line",
    "whisker",
    "mean-bar",
    "fit",
];
// Not the decoupling figures' error bars (`bar`): where no clear spot is left, a name may
// lie across bars on its white halo (docs/decoupling.md), never across a marker or a line.

/// Every legibility rule on one figure; `what` names it in failures.
fn check(svg: &str, what: &str) {
    assert!(!svg.contains("NaN") && !svg.contains("inf"), "{what}: NaN");
    let doc = parse(svg);
    let boxes = text_boxes(&doc);
    for (i, (ta, a)) in boxes.iter().enumerate() {
        for (tb, b) in &boxes[i + 1..] {
            assert_eq!(overlap(*a, *b), 0.0, "{what}: {ta:?} {a:?} on {tb:?} {b:?}");
        }
    }
    let out = outside_canvas(&doc);
    assert!(out.is_empty(), "{what}: outside the canvas: {out:?}");
    // Plotted lines as segments, in the canvas' coordinates.
    let mut segments: Vec<((f64, f64), (f64, f64))> = Vec::new();
    for n in doc
        .descendants()
        .filter(|n| n.attribute("class").is_some_and(|c| PLOTTED.contains(&c)))
    {
        let (dx, dy) = translation(&n);
        let shift = |(x, y): (f64, f64)| (x + dx, y + dy);
        if n.has_tag_name("polyline") {
            let p = crate::test_support::points(&n);
            segments.extend(p.windows(2).map(|w| (shift(w[0]), shift(w[1]))));
        } else if n.has_tag_name("line") {
            let v = |k: &str| crate::test_support::attr(&n, k);
            segments.push((shift((v("x1"), v("y1"))), shift((v("x2"), v("y2")))));
        }
    }
    for (text, b) in &boxes {
        // The box shrunk a little: a line that grazes a descender's allowance is no crossing.
        let inner: Rect = (b.0 + 0.5, b.1 + 0.5, b.2 - 0.5, b.3 - 0.5);
        if let Some(s) = segments.iter().find(|s| crosses(**s, inner)) {
            panic!("{what}: {text:?} {b:?} crosses a plotted line {s:?}");
        }
    }
}

fn styles() -> Vec<(&'static str, FigureStyle)> {
    let at = |w: &str| FigureStyle {
        width: Some(crate::parse_length(w).unwrap()),
        ..FigureStyle::default()
    };
    vec![
        ("default", FigureStyle::default()),
        ("175mm", at("175mm")),
        ("85mm", at("85mm")),
    ]
}

/// A strike of `frames` frames with a gape and both rotations of a four-bar.
fn strike(id: &str, k: usize, frames: i64) -> StrikeKinematics {
    let f: Vec<i64> = (0..frames).collect();
    let phase = |i: i64| (i as f64 / (frames - 1) as f64 * std::f64::consts::PI).sin();
    let scale = 1.0 + (k % 9) as f64 * 0.05;
    let gape: Vec<Option<f64>> = f
        .iter()
        .map(|&i| Some(20.0 + 40.0 * scale * phase(i)))
        .collect();
    let input: Vec<Option<f64>> = f.iter().map(|&i| Some(0.4 * scale * phase(i))).collect();
    let output: Vec<Option<f64>> = input.iter().map(|v| v.map(|v| -0.8 * v)).collect();
    let rigid = |link| LinkRigidity {
        link,
        mean: Some(1.0),
        cv: Some(0.01),
        frames: frames as usize,
    };
    StrikeKinematics {
        id: id.to_owned(),
        series: vec![
            Series::new("gape", Unit::Length, gape, &f),
            Series::new("input_rotation", Unit::Angle, input, &f),
            Series::new("coupler_rotation", Unit::Angle, output, &f),
        ],
        frames: f,
        ratios: Vec::new(),
        four_bar: Some(InVivoFourBar {
            mode: None,
            kt_link: KtLink::Coupler,
            rigidity: [Link::Ground, Link::Input, Link::Coupler, Link::Output].map(rigid),
            kt_range: Some(0.8),
            kt_slope: Some(0.8),
            opening_end_frame: Some(frames / 2),
            opening_frames: (frames / 2) as usize,
            opening_input_rotation: Some(0.4 * scale),
            model_output_rotation: Some(-0.3 * scale),
            model_kt: Some(0.75),
        }),
        warnings: Vec::new(),
    }
}

#[test]
fn kinematics_figures_read_at_every_width_and_group_count() {
    for groups in [1usize, 6, 60] {
        let per = 3;
        let owned: Vec<StrikeKinematics> = (0..groups * per)
            .map(|i| strike(&format!("strike_{i}"), i, 8 + (i % 4) as i64))
            .collect();
        let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
        let names: Vec<String> = (0..groups)
            .map(|g| {
                [
                    "Lepomis gibbosus",
                    "Oxycheilinus digramma",
                    "Lake Little Quarry site 4",
                ][g % 3]
                    .to_owned()
                    + &format!(" {g}")
            })
            .collect();
        let labels: Vec<&str> = (0..groups * per).map(|i| names[i / per].as_str()).collect();
        let drawn = [0, groups * per - 1];
        for axis in [FrameAxis::Normalized, FrameAxis::Frames] {
            let fig = KinematicsFigure {
                groups: &labels,
                group_title: "species",
                strikes: &drawn,
                axis,
                units: "mm",
                panels_per_figure: 0,
            };
            for (w, style) in styles() {
                let what = format!("{groups} groups, {axis:?}, {w}");
                for (name, svg) in trace_svgs(&strikes, &fig, &style) {
                    check(&svg, &format!("{name}: {what}"));
                }
                let rotations = rotation_svg(&strikes, &fig, &style);
                assert_eq!(rotations.len(), 1, "{what}");
                for (name, svg) in rotations {
                    check(&svg, &format!("{name}: {what}"));
                }
            }
        }
    }
}

#[test]
fn faceted_surveys_read_at_every_width_and_group_count() {
    for groups in [1usize, 6, 60] {
        let rows: Vec<SurveyPoint> = (0..groups)
            .flat_map(|g| {
                ["kt", "closing_ma"].map(|key| SurveyPoint {
                    species: format!("Lake {g} {}", ["north", "Loch Ness basin", "x"][g % 3]),
                    mechanism: "oral".into(),
                    key: key.into(),
                    axis_label: None,
                    values: vec![0.5 + 0.01 * g as f64, 0.55, 0.6],
                    sets: Vec::new(),
                    measurement_sd: Some(0.01),
                })
            })
            .collect();
        for (w, style) in styles() {
            for order in [SurveyOrder::Mean, SurveyOrder::FirstAppearance] {
                let svg = survey_svg_faceted(&rows, "lake", &style, order);
                let what = format!("survey: {groups} groups, {w}, {order:?}");
                check(&svg, &what);
                distinct_labels(&svg, "group-label", &what);
            }
        }
    }
}

/// Every row of a panel is its own group, so no two rows of one panel read alike.
fn distinct_labels(svg: &str, class: &str, what: &str) {
    let doc = parse(svg);
    let panels: Vec<roxmltree::Node> = {
        let facets: Vec<_> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("facet"))
            .collect();
        if facets.is_empty() {
            vec![doc.root_element()]
        } else {
            facets
        }
    };
    for p in panels {
        let labels: Vec<String> = p
            .descendants()
            .filter(|n| n.attribute("class") == Some(class))
            .map(|n| n.descendants().filter_map(|t| t.text()).collect::<String>())
            // A title's second line, "n = 3", is the same in many panels.
            .filter(|l| !l.starts_with("n = "))
            .collect();
        let mut seen = std::collections::HashSet::new();
        for l in &labels {
            assert!(seen.insert(l), "{what}: two groups read {l:?}: {labels:?}");
        }
    }
}

/// Sites of one lake (names alike up to their last word) keep apart in the survey's rows
/// and the kinematics panels, at every width.
#[test]
fn groups_alike_but_for_their_ends_keep_apart() {
    let names: Vec<String> = (1..=36)
        .map(|i| format!("Lake Little Quarry north shore site {i}"))
        .collect();
    let rows: Vec<SurveyPoint> = names
        .iter()
        .enumerate()
        .map(|(g, name)| SurveyPoint {
            species: name.clone(),
            mechanism: "oral".into(),
            key: "kt".into(),
            axis_label: None,
            values: vec![0.5 + 0.01 * g as f64, 0.55, 0.6],
            sets: Vec::new(),
            measurement_sd: None,
        })
        .collect();
    let owned: Vec<StrikeKinematics> = (0..names.len() * 2)
        .map(|i| strike(&format!("strike_{i}"), i, 8))
        .collect();
    let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
    let labels: Vec<&str> = (0..owned.len()).map(|i| names[i / 2].as_str()).collect();
    let fig = KinematicsFigure {
        groups: &labels,
        group_title: "site",
        units: "mm",
        ..KinematicsFigure::default()
    };
    for (w, style) in styles() {
        let what = format!("sites, {w}");
        let svg = survey_svg_faceted(&rows, "site", &style, SurveyOrder::FirstAppearance);
        check(&svg, &what);
        distinct_labels(&svg, "group-label", &what);
        for (name, svg) in trace_svgs(&strikes, &fig, &style) {
            check(&svg, &format!("{name}: {what}"));
            distinct_labels(&svg, "panel-title", &format!("{name}: {what}"));
        }
    }
}

/// `panels_per_figure` pages 44 groups into figures of at most 12 panels, each of them
/// legible, on the same scales, together drawing every group once.
#[test]
fn many_groups_page_onto_figures_that_fit_a_journal_page() {
    let owned: Vec<StrikeKinematics> = (0..44 * 4)
        .map(|i| strike(&format!("strike_{i}"), i, 10))
        .collect();
    let strikes: Vec<&StrikeKinematics> = owned.iter().collect();
    let names: Vec<String> = (0..44).map(|g| format!("Genus{g} species")).collect();
    let labels: Vec<&str> = (0..owned.len()).map(|i| names[i / 4].as_str()).collect();
    let fig = KinematicsFigure {
        groups: &labels,
        group_title: "species",
        units: "mm",
        panels_per_figure: 12,
        ..KinematicsFigure::default()
    };
    for (w, style) in styles() {
        let files = trace_svgs(&strikes, &fig, &style);
        let gape: Vec<&(String, String)> = files
            .iter()
            .filter(|(n, _)| n.starts_with("trace-gape"))
            .collect();
        let names: Vec<&str> = gape.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "trace-gape-page-1.svg",
                "trace-gape-page-2.svg",
                "trace-gape-page-3.svg",
                "trace-gape-page-4.svg"
            ]
        );
        let mut groups = 0;
        let mut y_ticks = Vec::new();
        for (name, svg) in &gape {
            check(svg, &format!("{name}, {w}"));
            let doc = parse(svg);
            let means = doc
                .descendants()
                .filter(|n| n.attribute("class") == Some("mean"))
                .count();
            assert!(means <= 12, "{name}: {means} panels");
            groups += means;
            // Each row of panels repeats the y ticks; a page of fewer rows has fewer.
            let mut ticks: Vec<String> = doc
                .descendants()
                .filter(|n| n.attribute("class") == Some("tick y"))
                .filter_map(|n| n.text().map(str::to_owned))
                .collect();
            ticks.sort();
            ticks.dedup();
            y_ticks.push(ticks);
            if w == "85mm" {
                let (_, _, vw, vh) = crate::test_support::view_box(&doc);
                // A journal page: at most about 23 cm tall at 85 mm wide.
                assert!(
                    vh / vw * 85.0 <= 230.0,
                    "{name}: {} mm tall",
                    vh / vw * 85.0
                );
            }
        }
        assert_eq!(groups, 44, "{w}");
        assert!(y_ticks.windows(2).all(|p| p[0] == p[1]), "{y_ticks:?}");
        let rotations = rotation_svg(&strikes, &fig, &style);
        assert_eq!(rotations.len(), 4, "{w}");
    }
}

/// The fit diagnostics at 6, 150 and 1,000 species (species play the groups' part).
#[test]
fn fit_diagnostics_read_at_every_width_and_size() {
    for n in [6usize, 150, 1000] {
        let contrasts: Vec<(f64, f64)> = (0..n - 1)
            .map(|i| ((i as f64 * 0.37).sin(), 0.2 + (i % 11) as f64 * 0.13))
            .collect();
        let traits = vec![
            ContrastTrait {
                label: "oral:kt".into(),
                fit: "pharyngeal:kt ~ oral:kt".into(),
                contrasts: contrasts.clone(),
                check: Some((-0.2, -0.1, 0.01)),
            },
            ContrastTrait {
                label: "difference".into(),
                fit: "difference ~ body_length".into(),
                contrasts,
                check: None,
            },
        ];
        let points: Vec<(String, f64, f64)> = (0..n)
            .map(|i| {
                (
                    format!("Genus{:03} species{i:04}", i % 97),
                    0.3 + i as f64 * 1e-4,
                    ((i * 7919) % 101) as f64 / 100.0 - 0.5,
                )
            })
            .collect();
        let fits = vec![
            ResidualFit {
                fit: "difference ~ body_length, OLS".into(),
                points: points.clone(),
            },
            ResidualFit {
                fit: "difference ~ body_length, PGLS (Brownian motion)".into(),
                points,
            },
        ];
        let asked = ["Genus005 species0005".to_owned()];
        for (w, style) in styles() {
            check(
                &contrasts_svg(&traits, &style),
                &format!("contrasts: {n}, {w}"),
            );
            check(
                &residuals_svg(&fits, &asked, &style),
                &format!("residuals: {n}, {w}"),
            );
        }
    }
}

/// The decoupling figures (species means, differences against a covariate) at 6, 150 and
/// 1,000 species, with species asked for by name.
#[test]
fn decoupling_figures_read_at_every_width_and_size() {
    for n in [6usize, 150, 1000] {
        let u = |i: usize, k: usize| ((i * 7919 + k * 104_729) % 1009) as f64 / 1009.0;
        let means: Vec<SpeciesMeans> = (0..n)
            .map(|i| SpeciesMeans {
                species: format!("Genus{:03} species{i:04}", i / 7),
                a_mean: 0.6 + 0.3 * u(i, 1),
                a_sd: Some(0.02 + 0.02 * u(i, 2)),
                b_mean: 0.45 + 0.2 * u(i, 3),
                b_sd: Some(0.02 + 0.02 * u(i, 4)),
            })
            .collect();
        let diffs: Vec<DifferencePoint> = means
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let y = m.a_mean - m.b_mean;
                DifferencePoint {
                    species: m.species.clone(),
                    x: u(i, 5),
                    y,
                    ci: Some((y - 0.05 * u(i, 6), y + 0.05 * u(i, 7))),
                }
            })
            .collect();
        let lines = [
            FittedLine {
                label: "OLS".into(),
                intercept: 0.2,
                slope: 0.05,
            },
            FittedLine {
                label: "PGLS (Brownian motion)".into(),
                intercept: 0.18,
                slope: 0.08,
            },
        ];
        let asked: Vec<String> = [0, n / 2, n - 1]
            .iter()
            .map(|&i| means[i].species.clone())
            .collect();
        for (w, style) in styles() {
            let what = format!("{n} species, {w}");
            let svg = species_means_svg(&means, "Oral KT", "Pharyngeal KT", &asked, &style);
            check(&svg, &format!("species means: {what}"));
            let svg = difference_svg(
                &diffs,
                "Diet breadth",
                "Oral KT − pharyngeal KT",
                &lines,
                (0.95, "Welch t"),
                &[],
                &asked,
                &style,
            );
            check(&svg, &format!("differences: {what}"));
        }
    }
}

/// A mechanism of two step quantities driven by a rotation, for the profiles.
struct ProfileStub;

const PROFILE_STEPS: &[linkage_core::mechanism::Quantity] = &[
    linkage_core::mechanism::Quantity::new(
        "input_rotation_deg",
        "deg",
        "Input rotation since rest",
        Some("Input rotation"),
    ),
    linkage_core::mechanism::Quantity::new("gape", "length", "Gape, tip to tip", None),
    linkage_core::mechanism::Quantity::new("kt", "1", "Kinematic transmission", Some("KT")),
];

impl linkage_core::mechanism::Mechanism for ProfileStub {
    fn id(&self) -> &str {
        "stub"
    }
    fn description(&self) -> &str {
        "test"
    }
    fn landmarks(&self) -> &[linkage_core::mechanism::LandmarkDef] {
        &[]
    }
    fn parameters(&self) -> &[linkage_core::mechanism::ParameterDef] {
        &[]
    }
    fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
        &[]
    }
    fn step_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
        PROFILE_STEPS
    }
    fn simulate(
        &self,
        _: &linkage_core::mechanism::Specimen,
    ) -> Result<linkage_core::report::Report, linkage_core::mechanism::MechanismError> {
        Ok(linkage_core::report::Report::default())
    }
}

/// The profiles of 1, 6 and 60 specimens (of different driven ranges, so n varies along
/// the driver) at every width.
#[test]
fn profiles_read_at_every_width_and_specimen_count() {
    for n in [1usize, 6, 60] {
        let reports: Vec<linkage_core::report::Report> = (0..n)
            .map(|k| {
                let mut r = linkage_core::report::Report::with_step_keys([
                    "input_rotation_deg",
                    "gape",
                    "kt",
                ]);
                let steps = 8 + k % 4;
                for i in 0..steps {
                    let x = i as f64 * 3.0;
                    let s = 1.0 + 0.01 * k as f64;
                    r.push_step([x, 1.0 + 0.1 * x * s, 0.5 + 0.01 * x * s]);
                }
                r
            })
            .collect();
        let refs: Vec<&linkage_core::report::Report> = reports.iter().collect();
        for (w, style) in styles() {
            let files = crate::profile_svgs(
                "Lake Little Quarry site 1",
                Some("Oxycheilinus digramma"),
                &ProfileStub,
                &refs,
                "mm",
                &style,
            );
            assert_eq!(files.len(), 2, "{n} specimens, {w}");
            for (name, svg) in files {
                check(&svg, &format!("{name}: {n} specimens, {w}"));
            }
        }
    }
}
