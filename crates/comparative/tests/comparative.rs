//! The comparative statistics against values computed by hand and the identities they obey.

mod regression {
    use approx::assert_relative_eq;
    use comparative::regression::{contrasts, lambda_transform, ols, pgls, pgls_lambda, pic};
    use comparative::tree::Tree;
    use proptest::prelude::*;

    /// ((A:1,B:2):0.5,(C:1,D:3):1); with x = (1, 3, 4, 8), y = (2, 3, 7, 9).
    fn small() -> (Tree, Vec<usize>, [f64; 4], [f64; 4]) {
        let tree = Tree::parse("((A:1,B:2):0.5,(C:1,D:3):1);").unwrap();
        let tips = tree.match_species(&["A", "B", "C", "D"]).unwrap();
        (tree, tips, [1.0, 3.0, 4.0, 8.0], [2.0, 3.0, 7.0, 9.0])
    }

    #[test]
    fn contrasts_by_hand() {
        let (tree, tips, x, y) = small();
        let c = contrasts(&tree, &tips, &x, &y).unwrap();
        // Node AB: v = 1 + 2 = 3, contrasts (1 − 3)/√3 and (2 − 3)/√3; the node takes
        // x = (1/1 + 3/2)/(1 + 1/2) = 5/3, y = 7/3, its branch 0.5 + 1·2/3 = 7/6.
        // Node CD: v = 1 + 3 = 4, contrasts (4 − 8)/2, (7 − 9)/2; x = 5, y = 7.5,
        // branch 1 + 1·3/4 = 7/4. Root: v = 7/6 + 7/4 = 35/12.
        let root = (35.0f64 / 12.0).sqrt();
        let want_x = [-2.0 / 3f64.sqrt(), -2.0, (5.0 / 3.0 - 5.0) / root];
        let want_y = [-1.0 / 3f64.sqrt(), -1.0, (7.0 / 3.0 - 7.5) / root];
        let want_v = [3.0, 4.0, 35.0 / 12.0];
        // The post-order visits CD before AB: compare as sets of (v, cx, cy).
        let mut got: Vec<(f64, f64, f64)> =
            (0..3).map(|i| (c.variance[i], c.x[i], c.y[i])).collect();
        got.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut want: Vec<(f64, f64, f64)> =
            (0..3).map(|i| (want_v[i], want_x[i], want_y[i])).collect();
        want.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (g, w) in got.iter().zip(&want) {
            assert_relative_eq!(g.0, w.0, epsilon = 1e-12);
            assert_relative_eq!(g.1, w.1, epsilon = 1e-12);
            assert_relative_eq!(g.2, w.2, epsilon = 1e-12);
        }
        // Σcₓc_y = 2/3 + 2 + 124/21 = 60/7, Σcₓ² = 4/3 + 4 + 80/21 = 64/7: slope 15/16.
        // Σc_y² = 1/3 + 1 + 961/105 = 1101/105; RSS = 1101/105 − (15/16)(60/7) = 2.45,
        // s² = 2.45 / 2, SE = √(s² / (64/7)).
        let f = pic(&tree, &tips, &x, &y).unwrap();
        assert_relative_eq!(f.slope, 0.9375, epsilon = 1e-12);
        assert_relative_eq!(f.se, (1.225f64 * 7.0 / 64.0).sqrt(), epsilon = 1e-12);
        assert_eq!(f.df, 2);
        // R 4.2, ape 5.7-1: summary(lm(pic(y, t) ~ pic(x, t) - 1)) gives estimate 0.9375,
        // SE 0.3660388, t 2.561204, p 0.1245865.
        assert_relative_eq!(f.se, 0.366_038_8, epsilon = 1e-7);
        assert_relative_eq!(f.t().unwrap(), 2.561_204, epsilon = 1e-6);
        assert_relative_eq!(f.p().unwrap(), 0.124_586_5, epsilon = 1e-6);
    }

    #[test]
    fn pgls_by_hand_matches_the_contrasts() {
        let (tree, tips, x, y) = small();
        let v = tree.covariance(&tips);
        // V = [[1.5, 0.5, 0, 0], [0.5, 2.5, 0, 0], [0, 0, 2, 1], [0, 0, 1, 4]].
        let want = [
            [1.5, 0.5, 0.0, 0.0],
            [0.5, 2.5, 0.0, 0.0],
            [0.0, 0.0, 2.0, 1.0],
            [0.0, 0.0, 1.0, 4.0],
        ];
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(v[(i, j)], want[i][j]);
            }
        }
        let f = pgls(&v, &x, &y).unwrap();
        // R 4.2: solve(t(X) %*% solve(vcv(t)) %*% X, t(X) %*% solve(vcv(t)) %*% y) gives
        // intercept 1.5875, slope 0.9375, slope SE 0.3660388 (nlme's gls with corBrownian
        // gives 0.892 here: it uses the correlation matrix, wrong for a non-ultrametric tree).
        assert_relative_eq!(f.slope, 0.9375, epsilon = 1e-12);
        assert_relative_eq!(f.intercept.unwrap(), 1.5875, epsilon = 1e-12);
        assert_relative_eq!(f.se, 0.366_038_8, epsilon = 1e-7);
        assert_eq!(f.df, 2);
    }

    #[test]
    fn star_tree_with_equal_branches_is_ols() {
        let tree = Tree::parse("(A:2,B:2,C:2,D:2,E:2);").unwrap();
        let names = ["A", "B", "C", "D", "E"];
        let tips = tree.match_species(&names).unwrap();
        let x = [0.3, 1.2, 2.2, 2.9, 4.4];
        let y = [1.0, 0.4, 2.5, 2.0, 4.1];
        let g = pgls(&tree.covariance(&tips), &x, &y).unwrap();
        let o = ols(&x, &y).unwrap();
        assert_relative_eq!(g.slope, o.slope, epsilon = 1e-12);
        assert_relative_eq!(g.intercept.unwrap(), o.intercept.unwrap(), epsilon = 1e-12);
        assert_relative_eq!(g.se, o.se, epsilon = 1e-12);
        assert_relative_eq!(g.p().unwrap(), o.p().unwrap(), epsilon = 1e-12);
        // A polytomy is resolved with zero-length branches: contrasts still give the slope.
        let p = pic(&tree, &tips, &x, &y).unwrap();
        assert_relative_eq!(p.slope, o.slope, epsilon = 1e-12);
        assert_relative_eq!(p.se, o.se, epsilon = 1e-12);
    }

    #[test]
    fn lambda_by_maximum_likelihood() {
        let tree = Tree::parse("(((A:1,B:1):1,C:2):1,(D:2,E:2):1);").unwrap();
        let tips = tree.match_species(&["A", "B", "C", "D", "E"]).unwrap();
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [2.0, 1.0, 4.0, 3.0, 6.0];
        let f = pgls_lambda(&tree.covariance(&tips), &x, &y).unwrap();
        // R 4.2, nlme 3.1: logLik(gls(y ~ x, correlation = corPagel(l, t, fixed = TRUE),
        // method = "ML")) is −6.992638 at l = 0 (the maximum: optimize() over [0, 1] stops
        // at 6.6e-5), −7.571145 at 0.5, −8.373639 at 1; at λ = 0 slope 1, SE 0.4.
        assert!(f.lambda.unwrap() < 1e-3, "{:?}", f.lambda);
        assert_relative_eq!(f.log_likelihood.unwrap(), -6.992_638, epsilon = 1e-6);
        assert_relative_eq!(f.slope, 1.0, epsilon = 1e-4);
        assert_relative_eq!(f.se, 0.4, epsilon = 1e-4);
        let v = tree.covariance(&tips);
        for (lambda, ll) in [(0.5, -7.571_145), (1.0, -8.373_639)] {
            let g = pgls(&lambda_transform(&v, lambda), &x, &y).unwrap();
            assert_relative_eq!(g.log_likelihood.unwrap(), ll, epsilon = 1e-6);
        }
    }

    /// A random rooted binary tree of `lengths.len() / 2 + 1` tips as Newick: clades joined
    /// pairwise at `picks`, branch lengths from `lengths`.
    fn newick(n: usize, picks: &[usize], lengths: &[f64]) -> String {
        let mut len = lengths.iter().cycle();
        let mut clades: Vec<String> = (0..n)
            .map(|i| format!("t{i}:{}", len.next().unwrap()))
            .collect();
        let mut k = 0;
        while clades.len() > 1 {
            let i = picks[k % picks.len()] % clades.len();
            let a = clades.remove(i);
            let j = picks[(k + 1) % picks.len()] % clades.len();
            let b = clades.remove(j);
            clades.push(format!("({a},{b}):{}", len.next().unwrap()));
            k += 2;
        }
        format!("{};", clades[0])
    }

    proptest! {
        #[test]
        fn pic_through_the_origin_is_pgls_under_brownian_motion(
            n in 3usize..40,
            picks in prop::collection::vec(0usize..1000, 2..80),
            lengths in prop::collection::vec(0.01f64..5.0, 1..80),
            values in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0), 40),
        ) {
            let tree = Tree::parse(&newick(n, &picks, &lengths)).unwrap();
            prop_assert!(!tree.has_polytomies());
            let names: Vec<String> = (0..n).map(|i| format!("t{i}")).collect();
            let tips = tree.match_species(&names).unwrap();
            let x: Vec<f64> = values[..n].iter().map(|v| v.0).collect();
            let y: Vec<f64> = values[..n].iter().map(|v| v.1).collect();
            let p = pic(&tree, &tips, &x, &y).unwrap();
            let g = pgls(&tree.covariance(&tips), &x, &y).unwrap();
            let scale = p.slope.abs().max(1.0);
            prop_assert!((p.slope - g.slope).abs() < 1e-7 * scale, "{} {}", p.slope, g.slope);
            prop_assert!((p.se - g.se).abs() < 1e-7 * p.se.max(1e-3), "{} {}", p.se, g.se);
            prop_assert_eq!(p.df, g.df);
            // Without polytomies, reading them as hard changes nothing.
            let hard = comparative::regression::pic_hard_polytomies(&tree, &tips, &x, &y).unwrap();
            prop_assert_eq!((hard.df, hard.se, hard.slope), (p.df, p.se, p.slope));
        }
    }

    /// A star of five: one hard polytomy leaves df = 1 internal node − 1 = 0 (an error
    /// naming the nodes); a four-way polytomy beside a cherry leaves df 3 − 1 = 2 of the soft
    /// n − 2 = 4, and the SE grows by √(4 / 2) with the same slope.
    #[test]
    fn hard_polytomies_bound_the_degrees_of_freedom() {
        use comparative::regression::{RegressionError, pic_hard_polytomies};
        let star = Tree::parse("(a:1,b:1,c:1,d:1,e:1);").unwrap();
        let names = ["a", "b", "c", "d", "e"];
        let tips = star.match_species(&names).unwrap();
        let (x, y) = ([1.0, 2.0, 4.0, 3.0, 6.0], [1.5, 2.0, 5.0, 2.5, 7.0]);
        assert_eq!(
            pic_hard_polytomies(&star, &tips, &x, &y),
            Err(RegressionError::TooFewNodes { internal: 1 })
        );
        let tree = Tree::parse("((a:1,b:1,c:1,d:1):1,(e:1,f:2):1);").unwrap();
        let names = ["a", "b", "c", "d", "e", "f"];
        let tips = tree.match_species(&names).unwrap();
        let (x, y) = (
            [1.0, 2.0, 4.0, 3.0, 6.0, 5.0],
            [1.5, 2.0, 5.0, 2.5, 7.0, 4.0],
        );
        let soft = pic(&tree, &tips, &x, &y).unwrap();
        let hard = pic_hard_polytomies(&tree, &tips, &x, &y).unwrap();
        assert_eq!((soft.df, hard.df), (4, 2));
        assert_eq!(hard.slope, soft.slope);
        assert_relative_eq!(hard.se, soft.se * 2f64.sqrt(), epsilon = 1e-12);
        assert!(hard.p().unwrap() > soft.p().unwrap());
    }
}

mod tree {
    use comparative::tree::{Tree, TreeError};

    #[test]
    fn pruned_covariance_is_the_submatrix() {
        let tree = Tree::parse("((A:1,(B:0.5,X:2):0.7):0.4,((C:1,D:3):1,Y:1):0.2);").unwrap();
        let keep = tree.match_species(&["D", "A", "B", "C"]).unwrap();
        let full = tree.covariance(&keep);
        let pruned = tree.pruned(&keep).unwrap();
        let tips = pruned.match_species(&["D", "A", "B", "C"]).unwrap();
        let v = pruned.covariance(&tips);
        for i in 0..4 {
            for j in 0..4 {
                assert!((v[(i, j)] - full[(i, j)]).abs() < 1e-12);
            }
        }
        assert_eq!(tree.unused_tips(&["A", "B", "C", "D"]), ["X", "Y"]);
        assert!(matches!(
            Tree::parse("(A:1,B:1);").unwrap().pruned(&[1, 2]),
            Err(TreeError::TooFewTips { tips: 2 })
        ));
    }
}

/// The per-species intervals of `decouple` hold their coverage at the sample sizes of real
/// surveys (issue 22): normal data with no true difference, a seeded simulation.
mod coverage {
    use comparative::decoupling::{
        Bootstrap, Comparison, IntervalMethod, adjust_across_species, compare,
    };
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// Simulated species with no true difference: independent samples a ~ N(10, 1) and
    /// b ~ N(10, 1.5) of n specimens each (for the unpaired interval, which assumes
    /// independent samples), and n other specimens carrying both, a = u + e_a and
    /// b = u + e_b with u ~ N(10, 1), e_a ~ N(0, 0.5), e_b ~ N(0, 1) (correlated pairs, for
    /// the paired interval).
    fn species(n: usize, count: usize, method: IntervalMethod, seed: u64) -> Vec<Comparison> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = |mean, sd| Normal::new(mean, sd).unwrap();
        let (a, b) = (normal(10.0, 1.0), normal(10.0, 1.5));
        let (u, ea, eb) = (normal(10.0, 1.0), normal(0.0, 0.5), normal(0.0, 1.0));
        let boot = Bootstrap {
            replicates: 1000,
            ..Bootstrap::default()
        };
        (0..count)
            .map(|i| {
                let xs: Vec<f64> = (0..n).map(|_| a.sample(&mut rng)).collect();
                let ys: Vec<f64> = (0..n).map(|_| b.sample(&mut rng)).collect();
                let pairs: Vec<(f64, f64)> = (0..n)
                    .map(|_| {
                        let s: f64 = u.sample(&mut rng);
                        (s + ea.sample(&mut rng), s + eb.sample(&mut rng))
                    })
                    .collect();
                compare(&format!("sp{i}"), &xs, &ys, &pairs, method, &boot)
            })
            .collect()
    }

    /// Share of intervals that contain the true difference 0: (unpaired, paired).
    fn coverage(species: &[Comparison]) -> (f64, f64) {
        let share = |hits: usize| hits as f64 / species.len() as f64;
        let unpaired = species
            .iter()
            .filter(|c| c.interval.is_some_and(|i| i.low <= 0.0 && 0.0 <= i.high))
            .count();
        let paired = species
            .iter()
            .filter_map(|c| c.paired.as_ref()?.interval)
            .filter(|i| i.low <= 0.0 && 0.0 <= i.high)
            .count();
        (share(unpaired), share(paired))
    }

    /// The default intervals (Welch t and paired t) cover 95 ± 2 %; the percentile bootstrap
    /// they replaced gave 79-92 % (unpaired) and 76-88 % (paired) on these simulations.
    #[test]
    fn default_intervals_cover_95_percent_at_3_5_and_10_specimens() {
        assert_eq!(IntervalMethod::default(), IntervalMethod::T);
        for (n, seed) in [(3, 3), (5, 5), (10, 10)] {
            let sims = species(n, 2000, IntervalMethod::default(), seed);
            assert!(sims.iter().all(|c| c.interval.is_some()));
            let (unpaired, paired) = coverage(&sims);
            for (what, c) in [("welch", unpaired), ("paired", paired)] {
                assert!(
                    (c - 0.95).abs() <= 0.02,
                    "n = {n}: {what} interval covers {:.1} %",
                    100.0 * c
                );
            }
            // The test agrees with its interval: p < 0.05 exactly where 0 is outside.
            for c in &sims {
                let (i, t) = (c.interval.unwrap(), c.test.unwrap());
                assert_eq!(t.p < 0.05, !(i.low <= 0.0 && 0.0 <= i.high), "{c:?}");
            }
        }
    }

    /// What the t intervals replaced: at 3 specimens the percentile bootstrap covers far
    /// less than 95 % (issue 22 measured 78 % and 74 %).
    #[test]
    fn percentile_bootstrap_under_covers_at_3_specimens() {
        let (unpaired, paired) = coverage(&species(3, 1000, IntervalMethod::Bootstrap, 3));
        assert!(unpaired < 0.88, "{unpaired}");
        assert!(paired < 0.88, "{paired}");
    }

    /// With no true difference anywhere, Holm keeps the chance of any rejection among 200
    /// species near 5 % at most, where raw p values reject about 10 species.
    #[test]
    fn adjustment_controls_false_rejections_across_species() {
        let mut sims = species(5, 200, IntervalMethod::T, 42);
        adjust_across_species(&mut sims);
        let raw = sims.iter().filter(|c| c.test.unwrap().p < 0.05).count();
        assert!((3..=20).contains(&raw), "{raw}");
        let holm = sims
            .iter()
            .filter(|c| c.test.unwrap().p_holm.unwrap() < 0.05)
            .count();
        let bh = sims
            .iter()
            .filter(|c| c.test.unwrap().p_bh.unwrap() < 0.05)
            .count();
        assert!(holm <= bh && bh < raw, "holm {holm} bh {bh} raw {raw}");
        for c in &sims {
            let t = c.test.unwrap();
            assert!(t.p <= t.p_bh.unwrap() && t.p_bh.unwrap() <= t.p_holm.unwrap());
            let p = c.paired.as_ref().unwrap().test.unwrap();
            assert!(p.p_holm.unwrap() >= p.p);
        }
    }
}
