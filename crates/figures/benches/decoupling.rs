//! The decoupling figures of 1,000 species (issue 23: `decouple --out` at 1,000 species may
//! add at most 20 % to the run, some 1.1 s of a 5.5 s run): species means with ± SD bars on
//! both axes, and the difference against a covariate with intervals and two fitted lines,
//! each with three species asked for by name; the contrasts diagnostic (four traits, n − 1
//! contrasts each) and the residuals of four fits. Also 150 species, to see how the cost
//! grows.

use criterion::{Criterion, criterion_group, criterion_main};
use figures::species_means_svg;
use figures::{ContrastTrait, ResidualFit, contrasts_svg, parse_length, residuals_svg};
use figures::{DifferencePoint, FigureStyle, FittedLine, SpeciesMeans, difference_svg};

/// `n` species from a fixed xorshift generator, as a comparison of that size spreads.
fn species(n: usize) -> (Vec<SpeciesMeans>, Vec<DifferencePoint>) {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut u = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut means = Vec::new();
    let mut diffs = Vec::new();
    for i in 0..n {
        let name = format!("Genus{:03} species{i:04}", i / 7);
        let a = 0.6 + 0.3 * u();
        let b = 0.45 + 0.2 * u() + 0.1 * (a - 0.6);
        means.push(SpeciesMeans {
            species: name.clone(),
            a_mean: a,
            a_sd: Some(0.02 + 0.02 * u()),
            b_mean: b,
            b_sd: Some(0.02 + 0.02 * u()),
        });
        diffs.push(DifferencePoint {
            species: name,
            x: u(),
            y: a - b,
            ci: Some((a - b - 0.05 * u(), a - b + 0.05 * u())),
        });
    }
    (means, diffs)
}

fn bench(c: &mut Criterion) {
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
    let narrow = FigureStyle {
        width: parse_length("85mm").ok(),
        height: None,
        font_pt: 7.0,
    };
    for n in [150, 1000] {
        let (means, diffs) = species(n);
        let asked: Vec<String> = [3, n / 2, n - 1]
            .iter()
            .map(|&i| means[i].species.clone())
            .collect();
        // Four traits' contrasts (|standardized contrast|, its SD) and four fits' residuals.
        let traits: Vec<ContrastTrait> = ["oral:kt", "pharyngeal:kt", "difference", "sum"]
            .iter()
            .enumerate()
            .map(|(t, label)| ContrastTrait {
                label: (*label).into(),
                fit: format!("{label} ~ body_length"),
                contrasts: (0..n - 1)
                    .map(|i| {
                        let x = ((i * (t + 3)) as f64 * 0.37).sin();
                        (x, 0.2 + (i % 11) as f64 * 0.13)
                    })
                    .collect(),
                check: Some((-0.2, -0.1, 0.01)),
            })
            .collect();
        let fits: Vec<ResidualFit> = ["OLS", "PGLS (Brownian motion)", "PGLS (λ)", "PGLS (OU)"]
            .iter()
            .map(|model| ResidualFit {
                fit: format!("difference ~ body_length, {model}"),
                points: diffs
                    .iter()
                    .map(|d| (d.species.clone(), d.y, d.y - 0.2 - 0.05 * d.x))
                    .collect(),
            })
            .collect();
        for (size, style) in [
            ("default", FigureStyle::default()),
            ("85mm", narrow.clone()),
        ] {
            c.bench_function(&format!("contrasts_{n}_species_{size}"), |b| {
                b.iter(|| contrasts_svg(&traits, &style))
            });
            c.bench_function(&format!("residuals_{n}_species_{size}"), |b| {
                b.iter(|| residuals_svg(&fits, &asked, &style))
            });
            c.bench_function(&format!("species_means_{n}_species_{size}"), |b| {
                b.iter(|| species_means_svg(&means, "Oral KT", "Pharyngeal KT", &asked, &style))
            });
            c.bench_function(&format!("difference_{n}_species_{size}"), |b| {
                b.iter(|| {
                    difference_svg(
                        &diffs,
                        "Diet breadth",
                        "Oral KT − pharyngeal KT",
                        &lines,
                        (0.95, "Welch t"),
                        &[],
                        &asked,
                        &style,
                    )
                })
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
