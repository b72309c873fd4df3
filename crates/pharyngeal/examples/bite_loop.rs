//! Runs fish 2's full simulation many times and prints the CPU time per simulation, a
//! figure less sensitive to a shared machine's load than the criterion wall time:
//! `cargo run --release -p pharyngeal --example bite_loop [iterations] [joint_reactions]`
//! (or under `perf stat -e task-clock,instructions:u`, or `valgrind --tool=callgrind`:
//! the count of n simulations minus that of n/2, over n/2, is the count per simulation).
//! `joint_reactions` is the parameter's value (`none` when not given: the default path).

use jawlink_fixtures::pharyngeal::table3;
use linkage_core::prelude::*;
use pharyngeal::PharyngealJaw;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200_000);
    let fish = table3()[1];
    let mut s = Specimen::new("fish-2");
    for (def, &(x, y)) in PharyngealJaw.landmarks().iter().zip(fish.landmarks.iter()) {
        s.landmarks.insert(def.name.to_string(), Point::new(x, y));
    }
    if let Some(mode) = std::env::args().nth(2) {
        s.parameters
            .insert("joint_reactions", ParamValue::Text(mode));
    }
    let cpu = || {
        // Process CPU time (user + system) from /proc/self/stat, in clock ticks of 10 ms.
        let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
        let fields: Vec<&str> = stat
            .rsplit(')')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .collect();
        let tick = |i: usize| {
            fields
                .get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(0.0)
        };
        (tick(11) + tick(12)) * 0.01
    };
    let (t0, w0) = (cpu(), std::time::Instant::now());
    let mut kt = 0.0;
    for _ in 0..n {
        let r = PharyngealJaw
            .simulate(std::hint::black_box(&s))
            .expect("simulates");
        kt += r.summary_value("kt").unwrap_or(0.0);
    }
    let (cpu_s, wall_s) = (cpu() - t0, w0.elapsed().as_secs_f64());
    println!(
        "{n} simulations: {:.2} µs CPU, {:.2} µs wall per simulation (kt {:.4})",
        1e6 * cpu_s / n as f64,
        1e6 * wall_s / n as f64,
        kt / n as f64
    );
}
