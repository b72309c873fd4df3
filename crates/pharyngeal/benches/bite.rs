//! One specimen's full bite simulation (rest + 20 steps of 0.5% LP shortening), by default
//! and with the joint reactions of every step (`joint_reactions = "steps"`).
//!
//! With the allocator of the `jawlink` binary (mimalloc), so that the figures are those of
//! a run; `examples/bite_loop.rs` times the same call with the system allocator.

use criterion::{Criterion, criterion_group, criterion_main};
use jawlink_fixtures::pharyngeal::table3;
use linkage_core::prelude::*;
use pharyngeal::PharyngealJaw;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn fish_2() -> Specimen {
    let fish = table3()[1];
    let mut s = Specimen::new("fish-2");
    for (def, &(x, y)) in PharyngealJaw.landmarks().iter().zip(fish.landmarks.iter()) {
        s.landmarks.insert(def.name.to_string(), Point::new(x, y));
    }
    s
}

fn bench(c: &mut Criterion) {
    let s = fish_2();
    let lm = pharyngeal::Landmarks::from_specimen(&s).expect("landmarks");
    let params = pharyngeal::BiteParameters::default();
    c.bench_function("pharyngeal_motion_only", |b| {
        b.iter(|| pharyngeal::motion::solve(std::hint::black_box(&lm), &params).expect("solves"))
    });
    c.bench_function("pharyngeal_bite_without_report", |b| {
        b.iter(|| pharyngeal::simulate_bite(std::hint::black_box(&lm), &params).expect("solves"))
    });
    c.bench_function("pharyngeal_simulate_fish_2_21_steps", |b| {
        b.iter(|| {
            PharyngealJaw
                .simulate(std::hint::black_box(&s))
                .expect("simulates")
        })
    });
    // The joint reactions in every row: one faer statics solve per step.
    let mut per_step = s.clone();
    per_step
        .parameters
        .insert("joint_reactions", ParamValue::Text("steps".into()));
    c.bench_function("pharyngeal_simulate_fish_2_joint_reactions_steps", |b| {
        b.iter(|| {
            PharyngealJaw
                .simulate(std::hint::black_box(&per_step))
                .expect("simulates")
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
