//! Monte Carlo digitization error at survey scale: 1,000 replicates of 1,000 oral four-bars
//! (10⁶ KT sweeps of 30 steps) and 1,000 replicates of the six Table 3 fish, through
//! `&dyn Mechanism` exactly as `jawlink run --digitization-error` does, with the binary's
//! allocator. And issue 22's side-by-side workload: 1,000 replicates of 700 opercular
//! four-bars for their KT alone (`--keys kt`), each specimen's replicates prepared once
//! (`Mechanism::prepare_replicates`).

use comparative::uncertainty::{
    ErrorModel, MonteCarlo, propagate, simulate_replicates, stream_of, summarize,
};
use criterion::{Criterion, criterion_group, criterion_main};
use linkage_core::prelude::*;
use oral_hyoid::{OPERCULAR, ORAL_JAW};
use pharyngeal::PharyngealJaw;
use rayon::prelude::*;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// 1,000 red drum oral four-bars
/// ([`jawlink_fixtures::oral_hyoid::jittered_sciaenops_oral_joints`]).
fn oral_specimens() -> Vec<(Specimen, Report)> {
    jawlink_fixtures::oral_hyoid::jittered_sciaenops_oral_joints(1000)
        .into_iter()
        .enumerate()
        .map(|(i, joints)| {
            let mut s = Specimen::new(format!("oral-{i}"));
            for (joint, [x, y]) in ORAL_JAW.landmarks().iter().zip(joints) {
                s.landmarks.insert(joint.name.to_string(), Point::new(x, y));
            }
            let r = ORAL_JAW.simulate(&s).expect("simulates");
            (s, r)
        })
        .collect()
}

/// 700 red drum opercular four-bars, each joint moved by up to ±1 % of the fixture's
/// span, with their estimates of `kt` alone (what `--keys kt` hands the replicates).
fn opercular_specimens() -> Vec<(Specimen, Report)> {
    let joints = jawlink_fixtures::oral_hyoid::SCIAENOPS_OPERCULAR_JOINTS;
    let span =
        ((joints[0][0] - joints[3][0]).powi(2) + (joints[0][1] - joints[3][1]).powi(2)).sqrt();
    let mut state = 0x853c_49e6_748f_ea9b_u64;
    let mut jitter = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        0.02 * span * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
    };
    (0..700)
        .map(|i| {
            let mut s = Specimen::new(format!("operculum-{i}"));
            for (joint, [x, y]) in OPERCULAR.landmarks().iter().zip(joints) {
                s.landmarks.insert(
                    joint.name.to_string(),
                    Point::new(x + jitter(), y + jitter()),
                );
            }
            let full = OPERCULAR.simulate(&s).expect("simulates");
            let kt = Report {
                summary: full
                    .summary
                    .into_iter()
                    .filter(|(k, _)| k == "kt")
                    .collect(),
                ..Report::default()
            };
            (s, kt)
        })
        .collect()
}

fn table3() -> Vec<(Specimen, Report)> {
    jawlink_fixtures::pharyngeal::table3()
        .iter()
        .map(|f| {
            let mut s = Specimen::new(format!("fish-{}", f.fish));
            for (def, &(x, y)) in PharyngealJaw.landmarks().iter().zip(f.landmarks.iter()) {
                s.landmarks.insert(def.name.to_string(), Point::new(x, y));
            }
            let r = PharyngealJaw.simulate(&s).expect("simulates");
            (s, r)
        })
        .collect()
}

fn propagate_all(mechanism: &dyn Mechanism, specimens: &[(Specimen, Report)], sd: f64) -> usize {
    let model = ErrorModel::isotropic(sd).expect("valid SD");
    let mc = MonteCarlo {
        replicates: 1000,
        seed: 1,
    };
    specimens
        .par_iter()
        .map(|(s, r)| {
            propagate(mechanism, s, r, &model, mc)
                .expect("propagates")
                .n_failed
        })
        .sum()
}

fn bench(c: &mut Criterion) {
    let oral = oral_specimens();
    let fish = table3();
    let mut g = c.benchmark_group("uncertainty");
    g.sample_size(10);
    g.bench_function("1000_replicates_of_1000_oral_four_bars", |b| {
        b.iter(|| black_box(propagate_all(&ORAL_JAW, black_box(&oral), 0.01)))
    });
    // The mechanism's share: the same 10⁶ simulations, unperturbed, without the Monte Carlo
    // layer (error draws, value extraction, statistics).
    g.bench_function(
        "baseline_1000_plain_simulations_of_1000_oral_four_bars",
        |b| {
            b.iter(|| {
                oral.par_iter()
                    .map(|(s, _)| {
                        (0..1000)
                            .map(|_| {
                                ORAL_JAW
                                    .simulate(black_box(s))
                                    .map_or(0, |r| r.summary.len())
                            })
                            .sum::<usize>()
                    })
                    .sum::<usize>()
            })
        },
    );
    let opercular = opercular_specimens();
    g.bench_function("1000_replicates_of_700_opercular_four_bars_kt_only", |b| {
        let model = ErrorModel::isotropic(0.02).expect("valid SD");
        let mc = MonteCarlo {
            replicates: 1000,
            seed: 1,
        };
        b.iter(|| {
            opercular
                .par_iter()
                .map(|(s, kt)| {
                    let stream = stream_of(&s.id);
                    let reps = simulate_replicates(&OPERCULAR, s, kt, &model, mc, stream)
                        .expect("propagates");
                    summarize(&reps, kt, mc, stream).n_failed
                })
                .sum::<usize>()
        })
    });
    g.bench_function("1000_replicates_of_the_six_table_3_fish", |b| {
        b.iter(|| black_box(propagate_all(&PharyngealJaw, black_box(&fish), 0.01)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
