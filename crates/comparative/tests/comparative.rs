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

    /// Issue 22, model output. Reference values from R 4.2.2 (ape 5.7-1, nlme 3.1-162) on
    /// `small()`:
    ///
    /// ```r
    /// t <- read.tree(text = "((A:1,B:2):0.5,(C:1,D:3):1);")
    /// x <- c(A = 1, B = 3, C = 4, D = 8); y <- c(A = 2, B = 3, C = 7, D = 9)
    /// m <- lm(y ~ x); s <- summary(m)
    /// s$r.squared; logLik(m); AIC(m); coef(s)[1, 2]; sum(resid(m)^2) / 4; fitted(m)
    /// V <- vcv(t)[names(x), names(x)]; X <- cbind(1, x); Vi <- solve(V)
    /// b <- solve(t(X) %*% Vi %*% X, t(X) %*% Vi %*% y); r <- y - X %*% b
    /// rss <- as.numeric(t(r) %*% Vi %*% r); n <- 4
    /// mu <- sum(Vi %*% y) / sum(Vi); r0 <- y - mu; rss0 <- as.numeric(t(r0) %*% Vi %*% r0)
    /// ll <- -0.5 * (n * log(2 * pi * rss / n) + n + as.numeric(determinant(V)$modulus))
    /// 1 - rss / rss0; ll; -2 * ll + 6; sqrt((rss / (n - 2) * solve(t(X) %*% Vi %*% X))[1, 1])
    /// rss / n; as.numeric(r)
    /// # the same log-likelihood and AIC from nlme:
    /// g <- gls(y ~ x, correlation = corSymm(cov2cor(V)[lower.tri(V)], fixed = TRUE),
    ///          weights = varFixed(~ v), data = data.frame(x, y, v = diag(V)), method = "ML")
    /// logLik(g); AIC(g)
    /// summary(lm(pic(y, t) ~ pic(x, t) - 1))$r.squared
    /// ```
    #[test]
    fn model_output_matches_r() {
        let (tree, tips, x, y) = small();
        let o = ols(&x, &y).unwrap();
        assert_relative_eq!(o.r_squared.unwrap(), 0.856_136_230_182_032, epsilon = 1e-12);
        assert_relative_eq!(
            o.log_likelihood.unwrap(),
            -6.003_194_394_505_51,
            epsilon = 1e-12
        );
        assert_relative_eq!(o.aic().unwrap(), 18.006_388_789_011, epsilon = 1e-11);
        assert_relative_eq!(
            o.intercept_se.unwrap(),
            1.427_811_769_703_61,
            epsilon = 1e-12
        );
        assert_relative_eq!(o.sigma2.unwrap(), 1.177_884_615_384_62, epsilon = 1e-12);
        let fitted = [
            2.134_615_384_615_38,
            4.211_538_461_538_46,
            5.25,
            9.403_846_153_846_15,
        ];
        for (xi, f) in x.iter().zip(fitted) {
            assert_relative_eq!(o.fitted(*xi).unwrap(), f, epsilon = 1e-12);
        }
        let g = pgls(&tree.covariance(&tips), &x, &y).unwrap();
        assert_relative_eq!(g.r_squared.unwrap(), 0.766_348_773_841_962, epsilon = 1e-12);
        assert_relative_eq!(
            g.log_likelihood.unwrap(),
            -6.294_678_018_467_52,
            epsilon = 1e-12
        );
        assert_relative_eq!(g.aic().unwrap(), 18.589_356_036_935, epsilon = 1e-11);
        assert_relative_eq!(
            g.intercept_se.unwrap(),
            1.436_439_826_445_93,
            epsilon = 1e-12
        );
        assert_relative_eq!(g.sigma2.unwrap(), 0.6125, epsilon = 1e-12);
        let residuals = [-0.525, -1.4, 1.6625, -0.0875];
        for ((xi, yi), r) in x.iter().zip(&y).zip(residuals) {
            assert_relative_eq!(yi - g.fitted(*xi).unwrap(), r, epsilon = 1e-12);
        }
        // Contrasts: R² through the origin, the same as PGLS-BM's; no likelihood here.
        let p = pic(&tree, &tips, &x, &y).unwrap();
        assert_relative_eq!(p.r_squared.unwrap(), 0.766_348_773_841_962, epsilon = 1e-12);
        assert_eq!(
            (p.log_likelihood, p.aic(), p.intercept_se, p.sigma2),
            (None, None, None, None)
        );
        assert_eq!(p.fitted(1.0), None);
    }

    /// Issue 22: R² and the intercept SE at a fixed λ, and AIC counting λ when it is fitted.
    ///
    /// ```r
    /// t5 <- read.tree(text = "(((A:1,B:1):1,C:2):1,(D:2,E:2):1);")
    /// x5 <- c(A = 1, B = 2, C = 3, D = 4, E = 5); y5 <- c(A = 2, B = 1, C = 4, D = 3, E = 6)
    /// V5 <- vcv(t5)[names(x5), names(x5)]; V5l <- 0.5 * V5; diag(V5l) <- diag(V5)
    /// X5 <- cbind(1, x5); Vi5 <- solve(V5l)
    /// b5 <- solve(t(X5) %*% Vi5 %*% X5, t(X5) %*% Vi5 %*% y5); r5 <- y5 - X5 %*% b5
    /// rss5 <- as.numeric(t(r5) %*% Vi5 %*% r5); mu5 <- sum(Vi5 %*% y5) / sum(Vi5)
    /// 1 - rss5 / as.numeric(t(y5 - mu5) %*% Vi5 %*% (y5 - mu5))  # 0.576704137882402
    /// sqrt((rss5 / 3 * solve(t(X5) %*% Vi5 %*% X5))[1, 1])        # 1.72533158651743
    /// ```
    #[test]
    fn lambda_model_output() {
        let tree = Tree::parse("(((A:1,B:1):1,C:2):1,(D:2,E:2):1);").unwrap();
        let tips = tree.match_species(&["A", "B", "C", "D", "E"]).unwrap();
        let v = tree.covariance(&tips);
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [2.0, 1.0, 4.0, 3.0, 6.0];
        let half = pgls(&lambda_transform(&v, 0.5), &x, &y).unwrap();
        assert_relative_eq!(
            half.r_squared.unwrap(),
            0.576_704_137_882_402,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            half.intercept_se.unwrap(),
            1.725_331_586_517_43,
            epsilon = 1e-12
        );
        let f = pgls_lambda(&v, &x, &y).unwrap();
        // λ is a fourth parameter: AIC = −2 log L + 8.
        assert_relative_eq!(
            f.aic().unwrap(),
            -2.0 * f.log_likelihood.unwrap() + 8.0,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            half.aic().unwrap(),
            -2.0 * (-7.571_145) + 6.0,
            epsilon = 1e-5
        );
    }

    /// Issue 22: the Garland, Harvey & Ives (1992) diagnostic against R on eight species.
    ///
    /// ```r
    /// t8 <- read.tree(text = "(((a:1,b:3):2,(c:0.5,d:1.5):1):1,((e:2,f:1):0.5,(g:4,h:0.2):3):2);")
    /// x8 <- c(a = 1.2, b = 3.4, c = 2.2, d = 2.9, e = 5.1, f = 4.0, g = 7.5, h = 3.3)
    /// pc <- pic(x8, t8, var.contrasts = TRUE); a <- abs(pc[, 1]); s <- sqrt(pc[, 2])
    /// cor.test(a, s)   # r 0.288536700450236, p 0.530297889412137
    /// coef(lm(a ~ s))  # slope 0.651070294150069
    /// # and y8 <- c(a = 0.4, b = 1.9, c = 1.0, d = 1.7, e = 2.2, f = 2.6, g = 3.9, h = 1.1):
    /// # r 0.257920495390955, p 0.576557926849229, slope 0.381691731394622
    /// ```
    #[test]
    fn contrast_diagnostic_matches_r() {
        use comparative::contrast_check::check;
        let tree =
            Tree::parse("(((a:1,b:3):2,(c:0.5,d:1.5):1):1,((e:2,f:1):0.5,(g:4,h:0.2):3):2);")
                .unwrap();
        let names = ["a", "b", "c", "d", "e", "f", "g", "h"];
        let tips = tree.match_species(&names).unwrap();
        let x = [1.2, 3.4, 2.2, 2.9, 5.1, 4.0, 7.5, 3.3];
        let y = [0.4, 1.9, 1.0, 1.7, 2.2, 2.6, 3.9, 1.1];
        let c = contrasts(&tree, &tips, &x, &y).unwrap();
        assert_eq!(c.between.len(), 7);
        let cx = check(&c.x, &c.variance).unwrap();
        assert_eq!(cx.n, 7);
        assert_relative_eq!(cx.r, 0.288_536_700_450_236, epsilon = 1e-12);
        assert_relative_eq!(cx.p, 0.530_297_889_412_137, epsilon = 1e-10);
        assert_relative_eq!(cx.slope, 0.651_070_294_150_069, epsilon = 1e-12);
        let cy = check(&c.y, &c.variance).unwrap();
        assert_relative_eq!(cy.r, 0.257_920_495_390_955, epsilon = 1e-12);
        assert_relative_eq!(cy.p, 0.576_557_926_849_229, epsilon = 1e-10);
        assert_relative_eq!(cy.slope, 0.381_691_731_394_622, epsilon = 1e-12);
        let named: Vec<(String, String)> = c
            .between
            .iter()
            .map(|&(p, q)| (tree.tip_name(p), tree.tip_name(q)))
            .collect();
        // Each node by the first tip of its two clades; the root compares a's with e's.
        let pairs = [
            ("a", "b"),
            ("c", "d"),
            ("a", "c"),
            ("e", "f"),
            ("g", "h"),
            ("e", "g"),
        ];
        for pair in pairs.into_iter().chain([("a", "e")]) {
            assert!(
                named.contains(&(pair.0.to_owned(), pair.1.to_owned())),
                "{pair:?} in {named:?}"
            );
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

/// Issue 22, capability 6: phylogenetic signal against phytools.
mod signal {
    use approx::assert_relative_eq;
    use comparative::signal::{blomberg_k, pagel_lambda};
    use comparative::tree::Tree;

    const T8: &str = "(((a:1,b:3):2,(c:0.5,d:1.5):1):1,((e:2,f:1):0.5,(g:4,h:0.2):3):2);";
    const NAMES: [&str; 8] = ["a", "b", "c", "d", "e", "f", "g", "h"];

    fn cov(text: &str, names: &[&str]) -> faer::Mat<f64> {
        let t = Tree::parse(text).unwrap();
        t.covariance(&t.match_species(names).unwrap())
    }

    /// R 4.2.2, phytools 1.5-1:
    ///
    /// ```r
    /// t8 <- read.tree(text = "(((a:1,b:3):2,(c:0.5,d:1.5):1):1,((e:2,f:1):0.5,(g:4,h:0.2):3):2);")
    /// x8 <- c(a = 1.2, b = 3.4, c = 2.2, d = 2.9, e = 5.1, f = 4.0, g = 7.5, h = 3.3)
    /// phylosig(t8, x8, method = "K")                    # 1.02358063893633
    /// phylosig(t8, x8, method = "lambda", test = TRUE)  # lambda 0.421041424723143,
    ///   # logL -14.5920883527581, logL0 -14.9837533208388, P 0.376124657809596
    /// # ℓ(1) from the intercept-only GLS likelihood at λ = 1: -15.4957170507344, and
    /// pchisq(2 * (-14.5920883527581 + 15.4957170507344), 1, lower.tail = FALSE)  # 0.17883758153101
    /// ```
    #[test]
    fn k_and_lambda_match_phytools() {
        let v = cov(T8, &NAMES);
        let x = [1.2, 3.4, 2.2, 2.9, 5.1, 4.0, 7.5, 3.3];
        let k = blomberg_k(&v, &x, 199, 1).unwrap();
        assert_relative_eq!(k.k, 1.023_580_638_936_33, epsilon = 1e-12);
        assert_eq!(k.permutations, 199);
        assert!(k.p >= 1.0 / 200.0 && k.p <= 1.0);
        let l = pagel_lambda(&v, &x).unwrap();
        assert!(
            (l.lambda - 0.421_041_424_723_143).abs() < 1e-4,
            "{}",
            l.lambda
        );
        assert_relative_eq!(l.log_likelihood, -14.592_088_352_758_1, epsilon = 1e-9);
        assert_relative_eq!(l.log_likelihood_0, -14.983_753_320_838_8, epsilon = 1e-12);
        assert_relative_eq!(l.log_likelihood_1, -15.495_717_050_734_4, epsilon = 1e-12);
        assert_relative_eq!(l.p_0, 0.376_124_657_809_596, epsilon = 1e-8);
        assert_relative_eq!(l.p_1, 0.178_837_581_531_01, epsilon = 1e-8);
    }

    /// A trait that splits the two clades of eight species has K > 1 and a small permutation
    /// p; on a star tree with equal branches every permutation gives K = 1 again, so p = 1.
    /// The same seed gives the same p.
    #[test]
    fn permutation_p_of_k() {
        let v = cov(T8, &NAMES);
        let clades = [1.0, 1.1, 0.9, 1.05, 10.0, 10.2, 9.9, 10.1];
        let k = blomberg_k(&v, &clades, 999, 7).unwrap();
        assert!(k.k > 1.0, "{}", k.k);
        // 8 tips split 4 | 4 at the root: 2·4!·4!/8! = 1/35 of the shuffles keep the split.
        assert!(k.p < 0.06, "{}", k.p);
        assert_eq!(blomberg_k(&v, &clades, 999, 7).unwrap(), k);
        let star = cov("(a:1,b:1,c:1,d:1,e:1);", &NAMES[..5]);
        let s = blomberg_k(&star, &[1.0, 4.0, 2.0, 8.0, 3.0], 99, 3).unwrap();
        assert_relative_eq!(s.k, 1.0, epsilon = 1e-12);
        assert_eq!(s.p, 1.0);
        let l = pagel_lambda(&star, &[1.0, 4.0, 2.0, 8.0, 3.0]).unwrap();
        // On a star λ changes nothing: every test has p = 1.
        assert_relative_eq!(l.p_0, 1.0, epsilon = 1e-9);
        assert_relative_eq!(l.p_1, 1.0, epsilon = 1e-9);
    }
}

/// Issue 22, speed: the three-point algorithm gives the dense Cholesky fit's numbers.
mod three_point {
    use comparative::regression::{
        lambda_transform, pgls, pgls_lambda, pgls_lambda_tree, pgls_tree,
    };
    use comparative::signal::{
        blomberg_k, blomberg_k_tree, intercept_log_likelihood, lambda_max, pagel_lambda,
        pagel_lambda_tree,
    };
    use comparative::three_point::{PhyloCovariance, dense_gram};
    use comparative::tree::Tree;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random rooted tree of `n` tips `t0…`: clades joined two at a time (three at a time
    /// one join in five when `polytomies`), ultrametric (heights) or with random lengths.
    pub fn random_tree(
        n: usize,
        ultrametric: bool,
        polytomies: bool,
        rng: &mut ChaCha8Rng,
    ) -> String {
        let mut clades: Vec<(String, f64)> = (0..n).map(|i| (format!("t{i}"), 0.0)).collect();
        while clades.len() > 1 {
            let k = if polytomies && clades.len() > 2 && rng.random_range(0..5) == 0 {
                3
            } else {
                2
            };
            let mut picked = Vec::new();
            for _ in 0..k {
                let i = rng.random_range(0..clades.len());
                picked.push(clades.swap_remove(i));
            }
            let h = picked.iter().map(|c| c.1).fold(0.0, f64::max) + rng.random_range(0.05..2.0);
            let parts: Vec<String> = picked
                .iter()
                .map(|(s, ch)| {
                    let len = if ultrametric {
                        h - ch
                    } else {
                        rng.random_range(0.05..3.0)
                    };
                    format!("{s}:{len}")
                })
                .collect();
            clades.push((format!("({})", parts.join(",")), h));
        }
        format!("{};", clades[0].0)
    }

    fn setup(seed: u64, ultrametric: bool) -> (Tree, Vec<usize>, Vec<f64>, Vec<f64>, ChaCha8Rng) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(3..40);
        let tree = Tree::parse(&random_tree(n, ultrametric, seed % 3 == 0, &mut rng)).unwrap();
        let names: Vec<String> = (0..n).map(|i| format!("t{i}")).collect();
        let tips = tree.match_species(&names).unwrap();
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(-5.0..5.0)).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| 0.3 * v + rng.random_range(-2.0..2.0))
            .collect();
        (tree, tips, x, y, rng)
    }

    fn close(a: f64, b: f64, what: &str) {
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
            "{what}: {a} vs {b}"
        );
    }

    #[test]
    fn gram_and_log_det_equal_the_cholesky_ones() {
        for seed in 0..60 {
            let (tree, tips, x, y, mut rng) = setup(seed, seed % 2 == 0);
            let pc = PhyloCovariance::new(&tree, &tips).unwrap();
            let n = x.len();
            let one = vec![1.0; n];
            let lambda = rng.random_range(0.0..1.0);
            let extra: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..0.5)).collect();
            for extra in [None, Some(extra.as_slice())] {
                let g = pc.gram(lambda, extra, &[&one, &x, &y]).unwrap();
                let d = dense_gram(&pc.dense(lambda, extra), &[&one, &x, &y]).unwrap();
                close(g.log_det, d.log_det, "log det");
                for (a, b) in g.m.iter().zip(&d.m) {
                    close(*a, *b, "gram");
                }
            }
            // The dense λ transform of the matrix is the tree's.
            let v = lambda_transform(&tree.covariance(&tips), lambda);
            let w = pc.dense(lambda, None);
            for i in 0..n {
                for j in 0..n {
                    close(v[(i, j)], w[(i, j)], "transform");
                }
            }
        }
    }

    #[test]
    fn pgls_fits_equal_the_dense_ones() {
        for seed in 0..40 {
            let (tree, tips, x, y, _) = setup(seed, seed % 2 == 1);
            let v = tree.covariance(&tips);
            let pc = PhyloCovariance::new(&tree, &tips).unwrap();
            let (a, b) = (pgls_tree(&pc, &x, &y).unwrap(), pgls(&v, &x, &y).unwrap());
            close(a.slope, b.slope, "slope");
            close(a.se, b.se, "se");
            close(
                a.log_likelihood.unwrap(),
                b.log_likelihood.unwrap(),
                "logLik",
            );
            let (a, b) = (
                pgls_lambda_tree(&pc, &x, &y).unwrap(),
                pgls_lambda(&v, &x, &y).unwrap(),
            );
            close(a.lambda.unwrap(), b.lambda.unwrap(), "lambda");
            for (p, q) in [
                (a.slope, b.slope),
                (a.se, b.se),
                (a.intercept.unwrap(), b.intercept.unwrap()),
                (a.log_likelihood.unwrap(), b.log_likelihood.unwrap()),
                (a.sigma2.unwrap(), b.sigma2.unwrap()),
            ] {
                close(p, q, "lambda fit");
            }
        }
    }

    #[test]
    fn pagel_lambda_equals_the_dense_search_and_may_pass_1_on_ultrametric_trees() {
        let mut above_one = 0;
        for seed in 0..40 {
            let (tree, tips, _, y, _) = setup(seed, seed % 2 == 0);
            let v = tree.covariance(&tips);
            let pc = PhyloCovariance::new(&tree, &tips).unwrap();
            close(pc.lambda_max(), lambda_max(&v), "lambda max");
            assert_eq!(pc.lambda_max() > 1.0, seed % 2 == 0 && pc.is_ultrametric());
            let (a, b) = (
                pagel_lambda_tree(&pc, &y).unwrap(),
                pagel_lambda(&v, &y).unwrap(),
            );
            close(a.lambda, b.lambda, "lambda");
            close(a.log_likelihood, b.log_likelihood, "logLik");
            close(a.log_likelihood_0, b.log_likelihood_0, "logLik 0");
            close(a.log_likelihood_1, b.log_likelihood_1, "logLik 1");
            close(a.interval.low, b.interval.low, "low");
            close(a.interval.high, b.interval.high, "high");
            assert!(a.lambda <= a.interval.upper_bound);
            above_one += usize::from(a.interval.high > 1.0);
        }
        assert!(above_one > 0, "no interval passes 1");
    }

    /// Blomberg's K from the tree in linear time equals the dense one on random trees
    /// (polytomies, ultrametric or not), with the same permutation p for the same seed; a
    /// trait and its permutations' quadratic forms equal the dense Gram's entries.
    #[test]
    fn blomberg_k_from_the_tree_equals_the_dense_one() {
        let mut ps = Vec::new();
        for seed in 0..40 {
            let (tree, tips, x, y, _) = setup(seed, seed % 2 == 0);
            let v = tree.covariance(&tips);
            let pc = PhyloCovariance::new(&tree, &tips).unwrap();
            let one = vec![1.0; x.len()];
            let forms = pc.intercept_forms(&[&x, &y]).unwrap().unwrap();
            let g = dense_gram(&v, &[&one, &x, &y]).unwrap();
            close(forms.one, g.at(0, 0), "1'V⁻¹1");
            for (j, c) in [1, 2].into_iter().enumerate() {
                close(forms.one_z[j], g.at(0, c), "1'V⁻¹z");
                close(forms.z_z[j], g.at(c, c), "z'V⁻¹z");
            }
            close(pc.trace(), (0..x.len()).map(|i| v[(i, i)]).sum(), "trace");
            let (a, b) = (
                blomberg_k_tree(&pc, &y, 199, seed).unwrap(),
                blomberg_k(&v, &y, 199, seed).unwrap(),
            );
            close(a.k, b.k, "K");
            assert_eq!((a.p, a.permutations), (b.p, b.permutations), "seed {seed}");
            ps.push(a.p);
        }
        // The p values are not all the same (the permutations are drawn and counted).
        assert!(ps.iter().any(|p| *p != ps[0]), "{ps:?}");
    }

    /// A zero-length tip beside a sister (capability 10): the contrasts, the tree algorithm
    /// (dense where the tip's branch is 0) and the dense fit agree.
    #[test]
    fn a_zero_length_tip_fits_as_the_dense_covariance() {
        let tree = Tree::parse("((A:1,B:0):1,(C:1,D:2):0.5,E:2,F:1.5);").unwrap();
        let names = ["A", "B", "C", "D", "E", "F"];
        let tips = tree.match_species(&names).unwrap();
        let tree = tree.pruned(&tips).unwrap();
        let tips = tree.match_species(&names).unwrap();
        let x = [1.0, 2.0, 0.5, 3.0, 2.5, 1.5];
        let y = [0.8, 2.9, 1.0, 2.0, 3.5, 1.0];
        let v = tree.covariance(&tips);
        let pc = PhyloCovariance::new(&tree, &tips).unwrap();
        let dense = pgls(&v, &x, &y).unwrap();
        let fast = pgls_tree(&pc, &x, &y).unwrap();
        let pic = comparative::regression::pic(&tree, &tips, &x, &y).unwrap();
        for (a, b) in [
            (fast.slope, dense.slope),
            (fast.se, dense.se),
            (pic.slope, dense.slope),
            (pic.se, dense.se),
        ] {
            close(a, b, "zero tip");
        }
        let (a, b) = (
            pgls_lambda_tree(&pc, &x, &y).unwrap(),
            pgls_lambda(&v, &x, &y).unwrap(),
        );
        close(a.lambda.unwrap(), b.lambda.unwrap(), "lambda");
        close(a.slope, b.slope, "lambda slope");
        // K falls back to the dense covariance there.
        assert!(pc.intercept_forms(&[&y]).unwrap().is_none());
        let (a, b) = (
            blomberg_k_tree(&pc, &y, 99, 5).unwrap(),
            blomberg_k(&v, &y, 99, 5).unwrap(),
        );
        assert_eq!(a, b);
    }

    /// The ends of the profile interval, checked with the dense likelihood: where the
    /// interval does not stop at a bound, 2(ℓ(λ̂) − ℓ(end)) = χ²₁(0.95) = 3.841459.
    #[test]
    fn profile_interval_ends_are_where_the_likelihood_falls_by_the_chi_square_quantile() {
        let mut crossings = 0;
        for seed in 0..30 {
            let (tree, tips, _, y, _) = setup(seed, false);
            let v = tree.covariance(&tips);
            let l = pagel_lambda(&v, &y).unwrap();
            let ll =
                |lambda: f64| intercept_log_likelihood(&lambda_transform(&v, lambda), &y).unwrap();
            let i = l.interval;
            assert!(
                i.low <= l.lambda && l.lambda <= i.high,
                "{i:?} {}",
                l.lambda
            );
            for (end, clipped, bound) in [
                (i.low, i.low_clipped, 0.0),
                (i.high, i.high_clipped, i.upper_bound),
            ] {
                if clipped {
                    assert_eq!(end, bound);
                    assert!(2.0 * (l.log_likelihood - ll(end)) <= 3.841_458_820_694_124 + 1e-9);
                } else {
                    crossings += 1;
                    assert!(
                        (2.0 * (l.log_likelihood - ll(end)) - 3.841_458_820_694_124).abs() < 1e-6
                    );
                }
            }
        }
        assert!(crossings > 5, "{crossings}");
    }
}

/// Issue 22, capability 8: models of several predictors, and the intercept-only test.
mod model {
    use approx::assert_relative_eq;
    use comparative::model;
    use comparative::regression;
    use comparative::three_point::PhyloCovariance;
    use comparative::tree::Tree;

    const T8: &str = "(((a:1,b:3):2,(c:0.5,d:1.5):1):1,((e:2,f:1):0.5,(g:4,h:0.2):3):2);";
    const X1: [f64; 8] = [1.2, 3.4, 2.2, 2.9, 5.1, 4.0, 7.5, 3.3];
    const X2: [f64; 8] = [0.5, 0.1, 0.9, 0.3, 0.8, 0.2, 0.6, 0.7];
    const Y: [f64; 8] = [0.4, 1.9, 1.0, 1.7, 2.2, 2.6, 3.9, 1.1];

    fn tree() -> (Tree, Vec<usize>, PhyloCovariance) {
        let t = Tree::parse(T8).unwrap();
        let tips = t
            .match_species(&["a", "b", "c", "d", "e", "f", "g", "h"])
            .unwrap();
        let pc = PhyloCovariance::new(&t, &tips).unwrap();
        (t, tips, pc)
    }

    /// R 4.2.2, ape 5.7:
    ///
    /// ```r
    /// t8 <- read.tree(text = "(((a:1,b:3):2,(c:0.5,d:1.5):1):1,((e:2,f:1):0.5,(g:4,h:0.2):3):2);")
    /// x1 <- c(a = 1.2, b = 3.4, c = 2.2, d = 2.9, e = 5.1, f = 4.0, g = 7.5, h = 3.3)
    /// x2 <- c(a = 0.5, b = 0.1, c = 0.9, d = 0.3, e = 0.8, f = 0.2, g = 0.6, h = 0.7)
    /// y <- c(a = 0.4, b = 1.9, c = 1.0, d = 1.7, e = 2.2, f = 2.6, g = 3.9, h = 1.1)
    /// s <- summary(lm(y ~ x1 + x2)); coef(s); s$r.squared; AIC(lm(y ~ x1 + x2))
    /// #   0.324099532717996 (0.2846736971953387), 0.545091062199693 (0.0553485747956125),
    /// #  -0.957924805574360 (0.3669637104343375); p(x2) 0.047646334619238645;
    /// #   R² 0.952540706889112, AIC 6.61446493622324
    /// coef(summary(lm(y ~ 1)))  # 1.85 (0.384986085091768), p 0.00195414156543612
    /// V <- vcv(t8)[names(y), names(y)]
    /// gls_fit <- function(X, y, V) { Vi <- solve(V); b <- solve(t(X) %*% Vi %*% X, t(X) %*% Vi %*% y)
    ///   r <- y - X %*% b; rss <- as.numeric(t(r) %*% Vi %*% r); n <- length(y); df <- n - ncol(X)
    ///   se <- sqrt(diag(rss / df * solve(t(X) %*% Vi %*% X)))
    ///   ll <- -0.5 * (n * log(2 * pi * rss / n) + n + as.numeric(determinant(V)$modulus))
    ///   list(b = as.numeric(b), se = se, ll = ll) }
    /// gls_fit(cbind(1, x1, x2), y, V)
    /// #   b 0.308224372659708 0.577962441673563 -0.938013599463888
    /// #   se 0.4095260304244873 0.0809241838987677 0.3430886699709613; ll -1.61109237067648
    /// gls_fit(matrix(1, 8, 1), y, V)  # 1.48147370430467 (0.742619516512193), ll -12.4900751344943
    /// summary(lm(pic(y, t8) ~ pic(x1, t8) + pic(x2, t8) - 1))$coefficients
    /// #   0.577962441673563 (0.0809241838987678), -0.938013599463887 (0.3430886699709614)
    /// ```
    #[test]
    fn two_predictors_and_the_mean_match_r() {
        let (t, tips, pc) = tree();
        let xs: [&[f64]; 2] = [&X1, &X2];
        let o = model::ols(&xs, &Y).unwrap();
        let i = o.intercept.unwrap();
        assert_relative_eq!(i.estimate, 0.324_099_532_717_996, epsilon = 1e-12);
        assert_relative_eq!(i.se, 0.284_673_697_195_338_7, epsilon = 1e-12);
        assert_relative_eq!(o.slopes[0].estimate, 0.545_091_062_199_693, epsilon = 1e-12);
        assert_relative_eq!(o.slopes[0].se, 0.055_348_574_795_612_5, epsilon = 1e-12);
        assert_relative_eq!(o.slopes[1].estimate, -0.957_924_805_574_36, epsilon = 1e-12);
        assert_relative_eq!(o.slopes[1].se, 0.366_963_710_434_337_5, epsilon = 1e-12);
        assert_relative_eq!(
            o.slopes[1].p(o.df).unwrap(),
            0.047_646_334_619_238_645,
            epsilon = 1e-10
        );
        assert_relative_eq!(o.r_squared.unwrap(), 0.952_540_706_889_112, epsilon = 1e-12);
        assert_relative_eq!(o.aic().unwrap(), 6.614_464_936_223_24, epsilon = 1e-10);
        let mean = model::ols(&[], &Y).unwrap();
        let m = mean.intercept.unwrap();
        assert_relative_eq!(m.estimate, 1.85, epsilon = 1e-12);
        assert_relative_eq!(m.se, 0.384_986_085_091_768, epsilon = 1e-12);
        assert_relative_eq!(
            m.p(mean.df).unwrap(),
            0.001_954_141_565_436_12,
            epsilon = 1e-10
        );
        assert_eq!((mean.df, mean.r_squared), (7, None));
        let g = model::pgls(&pc, &xs, &Y).unwrap();
        let want = [
            (0.308_224_372_659_708, 0.409_526_030_424_487_3),
            (0.577_962_441_673_563, 0.080_924_183_898_767_7),
            (-0.938_013_599_463_888, 0.343_088_669_970_961_3),
        ];
        let got: Vec<_> = std::iter::once(g.intercept.unwrap())
            .chain(g.slopes.iter().copied())
            .collect();
        for (c, (b, se)) in got.iter().zip(want) {
            assert_relative_eq!(c.estimate, b, epsilon = 1e-12);
            assert_relative_eq!(c.se, se, epsilon = 1e-12);
        }
        assert_relative_eq!(
            g.log_likelihood.unwrap(),
            -1.611_092_370_676_48,
            epsilon = 1e-10
        );
        let gm = model::pgls(&pc, &[], &Y).unwrap();
        assert_relative_eq!(
            gm.intercept.unwrap().estimate,
            1.481_473_704_304_67,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            gm.intercept.unwrap().se,
            0.742_619_516_512_193,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            gm.log_likelihood.unwrap(),
            -12.490_075_134_494_3,
            epsilon = 1e-10
        );
        let p = model::pic(&t, &tips, &xs, &Y).unwrap();
        assert_relative_eq!(p.slopes[0].estimate, 0.577_962_441_673_563, epsilon = 1e-12);
        assert_relative_eq!(p.slopes[0].se, 0.080_924_183_898_767_8, epsilon = 1e-12);
        assert_relative_eq!(
            p.slopes[1].estimate,
            -0.938_013_599_463_887,
            epsilon = 1e-12
        );
        assert_relative_eq!(p.slopes[1].se, 0.343_088_669_970_961_4, epsilon = 1e-12);
        assert_eq!(p.df, 5);
        // Collinear predictors have no separate slopes.
        let twice: Vec<f64> = X1.iter().map(|v| 2.0 * v).collect();
        assert!(model::ols(&[&X1, &twice], &Y).is_err());
    }

    /// With one predictor the models are the single-slope fits.
    #[test]
    fn one_predictor_is_the_simple_regression() {
        let (t, tips, pc) = tree();
        let pairs = [
            (
                model::ols(&[&X1], &Y).unwrap(),
                regression::ols(&X1, &Y).unwrap(),
            ),
            (
                model::pgls(&pc, &[&X1], &Y).unwrap(),
                regression::pgls_tree(&pc, &X1, &Y).unwrap(),
            ),
            (
                model::pgls_lambda(&pc, &[&X1], &Y).unwrap(),
                regression::pgls_lambda_tree(&pc, &X1, &Y).unwrap(),
            ),
            (
                model::pic(&t, &tips, &[&X1], &Y).unwrap(),
                regression::pic(&t, &tips, &X1, &Y).unwrap(),
            ),
        ];
        for (m, f) in pairs {
            assert_relative_eq!(m.slopes[0].estimate, f.slope, epsilon = 1e-10);
            assert_relative_eq!(m.slopes[0].se, f.se, epsilon = 1e-10);
            assert_eq!(m.df, f.df);
            assert_eq!(
                m.intercept.map(|c| c.estimate).is_some(),
                f.intercept.is_some()
            );
            if let (Some(a), Some(b)) = (m.log_likelihood, f.log_likelihood) {
                assert_relative_eq!(a, b, epsilon = 1e-10);
                assert_relative_eq!(m.aic().unwrap(), f.aic().unwrap(), epsilon = 1e-10);
            }
            assert_eq!(
                m.lambda,
                f.lambda.filter(|_| f.method != regression::Method::Ols)
            );
            assert_relative_eq!(m.r_squared.unwrap(), f.r_squared.unwrap(), epsilon = 1e-10);
        }
    }

    /// Issue 22, capability 9: PGLS with known sampling variances, R 4.2.2 (ape 5.7):
    ///
    /// ```r
    /// m <- c(0.05, 0.1, 0.02, 0.2, 0.08, 0.03, 0.15, 0.01)
    /// C <- vcv(t8)[names(y), names(y)]; X <- cbind(1, x1)
    /// fit <- function(ls2) { V <- exp(ls2) * C + diag(m); Vi <- solve(V)
    ///   b <- solve(t(X) %*% Vi %*% X, t(X) %*% Vi %*% y); r <- y - X %*% b
    ///   list(b = b, cov = solve(t(X) %*% Vi %*% X),
    ///        ll = -0.5 * (8 * log(2 * pi) + as.numeric(determinant(V)$modulus) + as.numeric(t(r) %*% Vi %*% r))) }
    /// o <- optimize(function(l) fit(l)$ll, c(-20, 5), maximum = TRUE, tol = 1e-12)
    /// f <- fit(o$maximum); exp(o$maximum)  # σ² 0.0398946286344199
    /// as.numeric(f$b)      # -0.390830800563382 0.625428290073709
    /// sqrt(diag(f$cov))    #  0.374538794209060 0.101105002394562
    /// f$ll                 # -5.14761077187675
    /// ```
    #[test]
    fn known_variance_pgls_matches_r() {
        let (_, _, pc) = tree();
        let m = [0.05, 0.1, 0.02, 0.2, 0.08, 0.03, 0.15, 0.01];
        let f = regression::pgls_known_variance(&pc, &X1, &Y, &m).unwrap();
        assert_relative_eq!(f.sigma2.unwrap(), 0.039_894_628_634_419_9, epsilon = 1e-7);
        assert_relative_eq!(f.intercept.unwrap(), -0.390_830_800_563_382, epsilon = 1e-7);
        assert_relative_eq!(f.slope, 0.625_428_290_073_709, epsilon = 1e-7);
        assert_relative_eq!(
            f.intercept_se.unwrap(),
            0.374_538_794_209_06,
            epsilon = 1e-7
        );
        assert_relative_eq!(f.se, 0.101_105_002_394_562, epsilon = 1e-7);
        assert_relative_eq!(
            f.log_likelihood.unwrap(),
            -5.147_610_771_876_75,
            epsilon = 1e-9
        );
        // No sampling error: the plain PGLS-BM slope and likelihood; the SE from the ML σ²
        // (RSS/n, not RSS/(n − 2)) is the plain one times √((n − 2)/n).
        let plain = regression::pgls_tree(&pc, &X1, &Y).unwrap();
        let zero = regression::pgls_known_variance(&pc, &X1, &Y, &[0.0; 8]).unwrap();
        assert_relative_eq!(zero.slope, plain.slope, epsilon = 1e-9);
        assert_relative_eq!(
            zero.log_likelihood.unwrap(),
            plain.log_likelihood.unwrap(),
            epsilon = 1e-9
        );
        assert_relative_eq!(zero.se, plain.se * (6.0f64 / 8.0).sqrt(), epsilon = 1e-7);
    }
}
