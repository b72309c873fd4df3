//! The cost of Monte Carlo digitization error per replicate, for instruction counts that do
//! not depend on the machine's load:
//!
//! ```sh
//! cargo build --release -p comparative --example replicate_cost
//! valgrind --tool=callgrind target/release/examples/replicate_cost 50 1000
//! ```
//!
//! Propagates an isotropic 0.01 cm error through `replicates` (default 1,000) replicates of
//! each of `n` (default 50) red drum oral four-bars, through `&dyn Mechanism` exactly as
//! `jawlink run --digitization-error` does, and prints the number of replicates that failed.
//! Divide the instruction count by n × replicates (the set-up is a few simulations).

use comparative::uncertainty::{ErrorModel, MonteCarlo, propagate};
use linkage_core::prelude::*;
use oral_hyoid::ORAL_JAW;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let arg = |i: usize, default: usize| {
        std::env::args()
            .nth(i)
            .map_or(default, |a| a.parse().expect("a whole number"))
    };
    let (n, replicates) = (arg(1, 50), arg(2, 1000));
    let model = ErrorModel::isotropic(0.01).expect("valid SD");
    let mc = MonteCarlo {
        replicates,
        seed: 1,
    };
    let mut failed = 0;
    for (i, joints) in jawlink_fixtures::oral_hyoid::jittered_sciaenops_oral_joints(n)
        .into_iter()
        .enumerate()
    {
        let mut s = Specimen::new(format!("oral-{i}"));
        // The first four landmarks of the oral jaw are its joints, in loop order.
        for (joint, [x, y]) in ORAL_JAW.landmarks().iter().zip(joints) {
            s.landmarks.insert(joint.name.to_string(), Point::new(x, y));
        }
        let estimate = ORAL_JAW.summarize(&s).expect("simulates");
        failed += propagate(&ORAL_JAW, &s, &estimate, &model, mc)
            .expect("propagates")
            .n_failed;
    }
    println!("{n} specimens × {replicates} replicates: {failed} failed");
}
