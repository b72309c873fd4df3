//! Benchmark of `jawlink kinematics` from a tidy frame CSV: 10,000 strikes of 10 frames with
//! 18 landmarks (1.8 million rows, made here from a four-bar turned through a strike), parsed
//! and measured as the command does (parse, then every strike measured in parallel), and the
//! two halves alone. Goal: the whole in at most 1 s.

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use formats::frames::tidy;
use formats::set::SourceFile;
use kinematics::scheme::{
    DEFAULT_RIGIDITY_CV, FourBarJoints, KtLink, Measurement, MeasurementKind, RangeRatio, Scheme,
};
use kinematics::{measure, strike::Strike};
use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
use linkage_core::geometry::{Point, Vector, rotate_about};
use rayon::prelude::*;

// The binary's allocator, so that the figures are the command's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

const STRIKES: usize = 10_000;
const FRAMES: usize = 10;
const LANDMARKS: usize = 18;

/// The CSV text: four joints of a turning four-bar and 14 points fixed to the head.
fn csv() -> String {
    let l = LinkLengths {
        ground: 4.0,
        input: 1.0,
        coupler: 3.5,
        output: 3.0,
    };
    let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).expect("valid");
    let motion = fb.sweep(30f64.to_radians(), FRAMES - 1).expect("turns");
    let mut out = String::from("strike,frame,landmark,x,y\n");
    for s in 0..STRIKES {
        let shift = Vector::new(s as f64 * 0.001, 0.0);
        for (f, pose) in motion.poses.iter().enumerate() {
            for k in 0..LANDMARKS {
                let p = if k < 4 {
                    pose.joints[k]
                } else {
                    rotate_about(Point::new(5.0, 1.0), Point::origin(), k as f64 * 0.3)
                } + shift;
                let _ = writeln!(out, "s{s},{f},lm{k},{:.4},{:.4}", p.x * 100.0, p.y * 100.0);
            }
        }
    }
    out
}

fn scheme() -> Scheme {
    let s = |x: &str| x.to_owned();
    let m = |name: &str, kind| Measurement {
        name: name.into(),
        kind,
    };
    Scheme::new(
        vec![
            m(
                "gape",
                MeasurementKind::Distance {
                    from: s("lm1"),
                    to: s("lm5"),
                },
            ),
            m(
                "input_angle",
                MeasurementKind::LinkAngle {
                    link: [s("lm0"), s("lm1")],
                    reference: [s("lm0"), s("lm3")],
                },
            ),
            m(
                "output_angle",
                MeasurementKind::LinkAngle {
                    link: [s("lm3"), s("lm2")],
                    reference: [s("lm0"), s("lm3")],
                },
            ),
            m(
                "opening",
                MeasurementKind::Angle {
                    from: s("lm1"),
                    vertex: s("lm0"),
                    to: s("lm6"),
                },
            ),
        ],
        vec![RangeRatio {
            name: "kt".into(),
            numerator: "output_angle".into(),
            denominator: "input_angle".into(),
        }],
        Some(FourBarJoints {
            input_pivot: s("lm0"),
            input_coupler: s("lm1"),
            coupler_output: s("lm2"),
            output_pivot: s("lm3"),
            kt_link: KtLink::Output,
        }),
        DEFAULT_RIGIDITY_CV,
    )
    .expect("valid scheme")
}

fn parse(text: &str) -> Vec<Strike> {
    let src = SourceFile::streamed("bench.csv");
    tidy::read(&src, text.as_bytes())
        .expect("parses")
        .into_iter()
        .map(|r| r.expect("valid strike").strike)
        .collect()
}

fn bench(c: &mut Criterion) {
    let text = csv();
    let scheme = scheme();
    let strikes = parse(&text);
    assert_eq!(strikes.len(), STRIKES);
    let mut g = c.benchmark_group("kinematics_tidy_csv");
    g.sample_size(10);
    g.throughput(Throughput::Elements(STRIKES as u64));
    g.bench_function("parse_and_measure_10000_strikes", |b| {
        b.iter(|| {
            let src = SourceFile::streamed("bench.csv");
            let read = tidy::read(&src, black_box(text.as_bytes())).expect("parses");
            let measured: Vec<_> = read
                .into_par_iter()
                .map(|r| measure(&scheme, &r.expect("valid").strike).expect("measures"))
                .collect();
            black_box(measured)
        })
    });
    g.bench_function("parse_10000_strikes", |b| {
        b.iter(|| black_box(parse(black_box(&text))))
    });
    g.bench_function("measure_10000_strikes_one_thread", |b| {
        b.iter(|| {
            let measured: Vec<_> = strikes
                .iter()
                .map(|s| measure(&scheme, s).expect("measures"))
                .collect();
            black_box(measured)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
