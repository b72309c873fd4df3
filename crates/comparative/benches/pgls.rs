//! PGLS under Brownian motion for 1,000 species (goal ≤ 0.5 s): the covariance matrix of a
//! pseudo-random binary tree (not ultrametric), then the Cholesky solve. PGLS with Pagel's λ
//! by maximum likelihood on the tree itself, every likelihood in linear time by the
//! three-point algorithm (issue 22: 1,000 species ≤ 0.1 s, 10,000 ≤ 2 s), its profile
//! interval included; Pagel's λ of one trait (the signal) the same way; and Blomberg's K
//! with 999 permutations from the tree (linear time per permutation).

use comparative::regression::{pgls, pgls_lambda_tree};
use comparative::signal::{blomberg_k_tree, pagel_lambda_tree};
use comparative::three_point::PhyloCovariance;
use comparative::tree::Tree;
use criterion::{Criterion, criterion_group, criterion_main};

/// A Newick tree of `n` tips joined in a fixed pseudo-random order, lengths from an LCG.
fn tree_text(n: usize) -> String {
    let mut state = 12345u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        0.1 + (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut clades: Vec<String> = (0..n).map(|i| format!("s{i}:{:.4}", next())).collect();
    let mut k = 0usize;
    while clades.len() > 1 {
        let i = k % (clades.len() - 1);
        let b = clades.remove(i + 1);
        let a = clades.remove(i);
        clades.insert(i, format!("({a},{b}):{:.4}", next()));
        k = k.wrapping_mul(31).wrapping_add(7);
    }
    format!("{};", clades[0])
}

/// (tree, tips, x, y) of `n` species.
fn data(n: usize) -> (Tree, Vec<usize>, Vec<f64>, Vec<f64>) {
    let tree = Tree::parse(&tree_text(n)).unwrap();
    let names: Vec<String> = (0..n).map(|i| format!("s{i}")).collect();
    let tips = tree.match_species(&names).unwrap();
    let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
    let y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, v)| 0.5 * v + (i as f64).cos())
        .collect();
    (tree, tips, x, y)
}

fn lambda(c: &mut Criterion) {
    for n in [1000, 10_000] {
        let (tree, tips, x, y) = data(n);
        c.bench_function(&format!("pgls_lambda_ml_{n}_species_three_point"), |b| {
            b.iter(|| {
                let pc = PhyloCovariance::new(&tree, &tips).unwrap();
                pgls_lambda_tree(&pc, &x, &y).unwrap()
            })
        });
        c.bench_function(
            &format!("pagel_lambda_signal_{n}_species_three_point"),
            |b| {
                b.iter(|| {
                    let pc = PhyloCovariance::new(&tree, &tips).unwrap();
                    pagel_lambda_tree(&pc, &y).unwrap()
                })
            },
        );
        c.bench_function(
            &format!("blomberg_k_999_permutations_{n}_species_three_point"),
            |b| {
                b.iter(|| {
                    let pc = PhyloCovariance::new(&tree, &tips).unwrap();
                    blomberg_k_tree(&pc, &y, 999, 1).unwrap()
                })
            },
        );
    }
}

fn bench(c: &mut Criterion) {
    let (tree, tips, x, y) = data(1000);
    c.bench_function("pgls_bm_1000_species_with_covariance", |b| {
        b.iter(|| {
            let v = tree.covariance(&tips);
            pgls(&v, &x, &y).unwrap()
        })
    });
}

criterion_group!(benches, bench, lambda);
criterion_main!(benches);
