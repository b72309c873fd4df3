//! The hot path of a large survey: a 30° oral-jaw KT sweep of 30 steps per specimen (and the
//! full reports of the oral, generic four-bar and lower-jaw lever mechanisms).

use criterion::{Criterion, criterion_group, criterion_main};
use linkage_core::prelude::*;
use oral_hyoid::{GenericFourBar, JawLever, ORAL_JAW};
use std::hint::black_box;

fn specimen(names: [&str; 4], joints: [[f64; 2]; 4]) -> Specimen {
    let mut s = Specimen::new("bench");
    for (n, [x, y]) in names.iter().zip(joints) {
        s.landmarks.insert((*n).to_owned(), Point::new(x, y));
    }
    s
}

fn bench(c: &mut Criterion) {
    let joints = jawlink_fixtures::oral_hyoid::SCIAENOPS_ORAL_JOINTS;
    let oral = specimen(
        [
            "quadrate_articular",
            "lower_jaw_maxilla",
            "maxilla_nasal",
            "nasal_neurocranium",
        ],
        joints,
    );
    let generic = specimen(
        [
            "input_pivot",
            "input_coupler",
            "coupler_output",
            "output_pivot",
        ],
        joints,
    );
    c.bench_function("oral_kt_sweep_30deg_30steps_kernel", |b| {
        let p = |i: usize| Point::new(joints[i][0], joints[i][1]);
        b.iter(|| {
            let fb = FourBar::from_joints(p(0), p(1), p(2), p(3)).unwrap();
            let total = fb.sweep_total_rotations(black_box(rad(30.0)), 30).unwrap();
            black_box(total.coupler / total.input)
        })
    });
    c.bench_function("oral_motion_30deg_30steps_stored_poses", |b| {
        let p = |i: usize| Point::new(joints[i][0], joints[i][1]);
        b.iter(|| {
            let fb = FourBar::from_joints(p(0), p(1), p(2), p(3)).unwrap();
            let m = fb.sweep(black_box(rad(30.0)), 30).unwrap();
            black_box(m.finite_kt(Link::Coupler, Link::Input))
        })
    });
    c.bench_function("oral_simulate_30deg_30steps_full_report", |b| {
        b.iter(|| black_box(ORAL_JAW.simulate(black_box(&oral)).unwrap()))
    });
    c.bench_function("four_bar_simulate_30deg_30steps_full_report", |b| {
        b.iter(|| black_box(GenericFourBar.simulate(black_box(&generic)).unwrap()))
    });
    let lever = {
        let mut s = Specimen::new("bench");
        for (def, [x, y]) in JawLever.landmarks().iter().zip([
            [6.0, 2.0],
            [5.15, 2.45],
            [6.3, 1.85],
            [2.6, 2.5],
            [6.4, 3.6],
        ]) {
            s.landmarks.insert(def.name.to_string(), Point::new(x, y));
        }
        s
    };
    c.bench_function("jaw_lever_simulate_30deg_30steps_full_report", |b| {
        b.iter(|| black_box(JawLever.simulate(black_box(&lever)).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
