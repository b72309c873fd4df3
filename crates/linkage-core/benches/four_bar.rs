//! Benchmarks of the four-bar engine: closed-form assembly throughput, a 30° finite-KT sweep
//! of 30 steps, and one muscle-driven (length) solve.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use linkage_core::driver::LengthDriver;
use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths, close_loop};
use linkage_core::geometry::{Point, Vector};

fn crank_rocker() -> FourBar {
    let ([ground, input, coupler, output], angle) = jawlink_fixtures::four_bars::CRANK_ROCKER;
    let l = LinkLengths {
        ground,
        input,
        coupler,
        output,
    };
    FourBar::from_lengths(l, angle, AssemblyMode::Left).expect("a valid crank-rocker")
}

fn assembly(c: &mut Criterion) {
    let fb = crank_rocker();
    const N: usize = 1024;
    let angles: Vec<f64> = (0..N)
        .map(|i| i as f64 * (std::f64::consts::TAU / N as f64))
        .collect();
    let mut g = c.benchmark_group("assembly");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("closed_form_1024", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &t in &angles {
                if let Ok(p) = fb.assemble(black_box(t)) {
                    acc += p.joints[2].x;
                }
            }
            acc
        })
    });
    // The closed form alone, the input given as a unit direction (as sweeps do).
    let directions: Vec<Vector> = angles
        .iter()
        .map(|t| Vector::new(t.cos(), t.sin()))
        .collect();
    let (pivots, lengths, mode) = (fb.pivots(), fb.lengths(), fb.mode());
    g.bench_function("closed_form_from_direction_1024", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (d, &t) in directions.iter().zip(&angles) {
                if let Some(p) = close_loop(pivots, &lengths, mode, black_box(*d), t) {
                    acc += p.joints[2].x;
                }
            }
            acc
        })
    });
    // The floor under any assembly from an angle: its sine and cosine.
    g.bench_function("sin_cos_only_1024", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &t in &angles {
                let (s, c) = black_box(t).sin_cos();
                acc += s + c;
            }
            acc
        })
    });
    g.finish();
}

fn sweep(c: &mut Criterion) {
    let fb = crank_rocker();
    c.bench_function("finite_kt_sweep_30deg_30_steps", |b| {
        b.iter(|| {
            let m = black_box(&fb).sweep(30f64.to_radians(), 30).ok()?;
            m.finite_kt(Link::Output, Link::Input)
        })
    });
}

fn muscle(c: &mut Criterion) {
    let mut fb = crank_rocker();
    let start = fb.start_pose();
    let tip = fb.attach("tip", Link::Output, start.joints[2]);
    let driver = LengthDriver {
        origin: Point::new(6.0, 3.0),
        insertion: tip,
    };
    let rest = driver.length(&fb, &start);
    c.bench_function("muscle_length_solve_1pct", |b| {
        b.iter(|| {
            fb.solve_length(&driver, black_box(0.99 * rest), &start)
                .ok()
        })
    });
}

criterion_group!(benches, assembly, sweep, muscle);
criterion_main!(benches);
