//! The quantities a GLS fit on a phylogeny needs, in time linear in the number of species:
//! the three-point algorithm of Ho & Ané (2014, Syst. Biol. 63:397–408). For columns
//! z₁ … z_k (intercept, predictors, response) it gives the Gram matrix zⱼᵀV⁻¹z_l and
//! ln det V of the tree's Brownian covariance V, after Pagel's λ transform and with a known
//! variance added at each tip (Ives, Midford & Garland 2007), without forming V.
//!
//! Derivation (ours, from the paper's idea): the covariance of the tips below a node, branch
//! above it of length t included, is V = W + t·11ᵀ with W block-diagonal over the node's
//! children. By Sherman–Morrison, with P = 1ᵀW⁻¹1, qⱼ = 1ᵀW⁻¹zⱼ and Rⱼₗ = zⱼᵀW⁻¹zₗ summed over
//! the children, the node passes up
//!
//! ln det V = Σ ln det + ln(1 + tP),  1ᵀV⁻¹1 = P/(1 + tP),  1ᵀV⁻¹zⱼ = qⱼ/(1 + tP),
//! zⱼᵀV⁻¹zₗ = Rⱼₗ − t·qⱼqₗ/(1 + tP);
//!
//! a tip with branch t passes up ln t, 1/t, zⱼ/t and zⱼzₗ/t. At the root (t = 0) the sums are
//! the answer. The λ transform multiplies internal branches by λ and gives tip i the length
//! dᵢ − λ·(dᵢ − tᵢ) (dᵢ its depth), which keeps every variance and scales every covariance by
//! λ, as [`crate::regression::lambda_transform`] does to the matrix.
//!
//! A tip whose branch is 0 (a zero-length tip, or λ at the upper end of its range) has no
//! inverse to pass up; there the dense Cholesky factorization is used instead.

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};

use crate::regression::RegressionError;
use crate::tree::Tree;

/// Relative spread of tip depths below which a tree is read as ultrametric
/// (√ε, `ape::is.ultrametric`'s tolerance).
const ULTRAMETRIC_TOLERANCE: f64 = 1.49e-8;

/// A phylogeny's Brownian covariance over the species of a fit, kept as the tree.
#[derive(Debug, Clone)]
pub struct PhyloCovariance {
    tree: Tree,
    tips: Vec<usize>,
    /// Parent of each node (`usize::MAX` for the root).
    parent: Vec<usize>,
    /// Branch length above each node (0 for the root).
    length: Vec<f64>,
    /// Depth of each node.
    depth: Vec<f64>,
    /// The data row of each tip (`usize::MAX` for internal nodes).
    row: Vec<usize>,
}

/// zⱼᵀV⁻¹zₗ of k columns and ln det V.
#[derive(Debug, Clone, PartialEq)]
pub struct Gram {
    /// Columns.
    pub k: usize,
    /// ln det V.
    pub log_det: f64,
    /// The k × k matrix, row-major.
    pub m: Vec<f64>,
}

impl Gram {
    /// Entry (i, j).
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.m[i * self.k + j]
    }
}

/// The Gram matrix of `cols` under the dense covariance `v` by Cholesky whitening (faer):
/// the reference the tree algorithm is tested against, and its fallback.
pub fn dense_gram(v: &Mat<f64>, cols: &[&[f64]]) -> Result<Gram, RegressionError> {
    let n = v.nrows();
    if v.ncols() != n {
        return Err(RegressionError::Mismatch {
            what: "covariance columns",
            got: v.ncols(),
            want: n,
        });
    }
    if let Some(c) = cols.iter().find(|c| c.len() != n) {
        return Err(RegressionError::Mismatch {
            what: "covariance rows",
            got: n,
            want: c.len(),
        });
    }
    let llt = v
        .llt(Side::Lower)
        .map_err(|_| RegressionError::NotPositiveDefinite)?;
    let l = llt.L();
    let k = cols.len();
    let mut z = Mat::<f64>::from_fn(n, k, |i, j| cols[j][i]);
    solve_lower_triangular_in_place(l, z.as_mut(), Par::Seq);
    let mut m = vec![0.0; k * k];
    for a in 0..k {
        for b in a..k {
            let s: f64 = (0..n).map(|i| z[(i, a)] * z[(i, b)]).sum();
            m[a * k + b] = s;
            m[b * k + a] = s;
        }
    }
    let log_det = (0..n).map(|i| l[(i, i)].ln()).sum::<f64>() * 2.0;
    Ok(Gram { k, log_det, m })
}

impl PhyloCovariance {
    /// The covariance of `tips` (indices of `tree`, row i the species of `tips[i]`): every
    /// tip of `tree` must be among them (prune first).
    pub fn new(tree: &Tree, tips: &[usize]) -> Result<Self, RegressionError> {
        let nodes = tree.nodes();
        let tree_tips = tree.tips().len();
        let mut row = vec![usize::MAX; nodes.len()];
        for (r, &t) in tips.iter().enumerate() {
            if t >= nodes.len() || !nodes[t].children.is_empty() || row[t] != usize::MAX {
                return Err(RegressionError::Mismatch {
                    what: "distinct tree tips",
                    got: tips.len(),
                    want: tree_tips,
                });
            }
            row[t] = r;
        }
        if tips.len() != tree_tips {
            return Err(RegressionError::Mismatch {
                what: "tree tips",
                got: tree_tips,
                want: tips.len(),
            });
        }
        let depth = tree.depths();
        Ok(Self {
            tree: tree.clone(),
            tips: tips.to_vec(),
            parent: nodes
                .iter()
                .map(|n| n.parent.unwrap_or(usize::MAX))
                .collect(),
            length: nodes
                .iter()
                .map(|n| if n.parent.is_some() { n.length } else { 0.0 })
                .collect(),
            depth,
            row,
        })
    }

    /// The number of rows, when every column has one value a row.
    fn check_rows(&self, cols: &[&[f64]]) -> Result<usize, RegressionError> {
        let n = self.len();
        match cols.iter().find(|c| c.len() != n) {
            Some(c) => Err(RegressionError::Mismatch {
                what: "values",
                got: c.len(),
                want: n,
            }),
            None => Ok(n),
        }
    }

    /// Species (rows).
    pub fn len(&self) -> usize {
        self.tips.len()
    }

    /// Whether there are no species.
    pub fn is_empty(&self) -> bool {
        self.tips.is_empty()
    }

    /// Whether every tip is at the same depth (relative spread below √ε, as
    /// `ape::is.ultrametric`).
    pub fn is_ultrametric(&self) -> bool {
        let depths = self.tips.iter().map(|&t| self.depth[t]);
        let (lo, hi) = depths.fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
        hi > 0.0 && (hi - lo) / hi < ULTRAMETRIC_TOLERANCE
    }

    /// The largest λ whose transformed tree has no negative branch: on an ultrametric tree
    /// the root-to-tip depth T over the deepest internal node's depth (λ beyond 1 lengthens
    /// the internal branches at the tips' expense, until the shortest tip reaches 0); 1 on
    /// any other tree, where λ > 1 has no tree behind it (the bound of
    /// `phytools::phylosig`).
    pub fn lambda_max(&self) -> f64 {
        if !self.is_ultrametric() {
            return 1.0;
        }
        let height = self.tips.iter().map(|&t| self.depth[t]).fold(0.0, f64::max);
        let deepest = self
            .tips
            .iter()
            .map(|&t| self.depth[self.parent[t]])
            .fold(0.0, f64::max);
        if deepest > 0.0 {
            (height / deepest).max(1.0)
        } else {
            1.0
        }
    }

    /// The dense covariance after the λ transform, with `extra[i]` added to variance i.
    pub fn dense(&self, lambda: f64, extra: Option<&[f64]>) -> Mat<f64> {
        let v = self.tree.covariance(&self.tips);
        Mat::from_fn(v.nrows(), v.ncols(), |i, j| {
            if i == j {
                v[(i, j)] + extra.map_or(0.0, |e| e[i])
            } else {
                lambda * v[(i, j)]
            }
        })
    }

    /// The Gram matrix of `cols` (each one value per row) and ln det V for V the tree's
    /// covariance after Pagel's `lambda` transform, with `extra[i]` (a known variance, ≥ 0)
    /// added to the variance of row i: linear in the number of species (see the module
    /// doc); by dense Cholesky where a transformed tip branch is 0.
    pub fn gram(
        &self,
        lambda: f64,
        extra: Option<&[f64]>,
        cols: &[&[f64]],
    ) -> Result<Gram, RegressionError> {
        let n = self.check_rows(cols)?;
        if let Some(e) = extra.filter(|e| e.len() != n) {
            return Err(RegressionError::Mismatch {
                what: "known variances",
                got: e.len(),
                want: n,
            });
        }
        let k = cols.len();
        let nodes = self.parent.len();
        // Per node, the sums over its children: P, q (k), R (k × k), ln det.
        let mut p = vec![0.0; nodes];
        let mut q = vec![0.0; nodes * k];
        let mut r = vec![0.0; nodes * k * k];
        let mut ld = vec![0.0; nodes];
        let mut zs = vec![0.0; k];
        // Parents come before children: a reverse sweep is a post-order.
        for i in (0..nodes).rev() {
            let up = self.parent[i];
            let (pi, li);
            if self.row[i] != usize::MAX {
                let row = self.row[i];
                let t = self.depth[i] - lambda * (self.depth[i] - self.length[i])
                    + extra.map_or(0.0, |e| e[row]);
                if !(t > 0.0 && t.is_finite()) {
                    return dense_gram(&self.dense(lambda, extra), cols);
                }
                for (j, c) in cols.iter().enumerate() {
                    zs[j] = c[row];
                }
                pi = 1.0 / t;
                li = t.ln();
                for a in 0..k {
                    q[i * k + a] = zs[a] / t;
                    for b in 0..k {
                        r[(i * k + a) * k + b] = zs[a] * zs[b] / t;
                    }
                }
            } else {
                let t = if up == usize::MAX {
                    0.0
                } else {
                    lambda * self.length[i]
                };
                let den = 1.0 + t * p[i];
                if !(den > 0.0 && den.is_finite()) {
                    return dense_gram(&self.dense(lambda, extra), cols);
                }
                pi = p[i] / den;
                li = ld[i] + den.ln();
                for a in 0..k {
                    for b in 0..k {
                        r[(i * k + a) * k + b] -= t * q[i * k + a] * q[i * k + b] / den;
                    }
                }
                for a in 0..k {
                    q[i * k + a] /= den;
                }
            }
            if up == usize::MAX {
                let m = r[i * k * k..(i + 1) * k * k].to_vec();
                return Ok(Gram { k, log_det: li, m });
            }
            p[up] += pi;
            ld[up] += li;
            for a in 0..k {
                q[up * k + a] += q[i * k + a];
                for b in 0..k {
                    r[(up * k + a) * k + b] += r[(i * k + a) * k + b];
                }
            }
        }
        Err(RegressionError::TooFewSpecies { n })
    }
}

/// The quadratic forms of an intercept-only GLS of many columns (Blomberg's K of a trait
/// and its permutations): 1ᵀV⁻¹1 and, per column zⱼ, 1ᵀV⁻¹zⱼ and zⱼᵀV⁻¹zⱼ.
#[derive(Debug, Clone, PartialEq)]
pub struct InterceptForms {
    /// 1ᵀV⁻¹1.
    pub one: f64,
    /// 1ᵀV⁻¹zⱼ per column.
    pub one_z: Vec<f64>,
    /// zⱼᵀV⁻¹zⱼ per column.
    pub z_z: Vec<f64>,
}

impl PhyloCovariance {
    /// The trace of V: the sum of the tips' depths (each species' variance).
    pub fn trace(&self) -> f64 {
        self.tips.iter().map(|&t| self.depth[t]).sum()
    }

    /// [`InterceptForms`] of `cols` under the tree's Brownian covariance (λ = 1, nothing
    /// added): the intercept row and the diagonal of [`PhyloCovariance::gram`] of
    /// [1, z₁, …, z_m] without its cross terms zⱼᵀV⁻¹zₗ, so in time O(n·m) rather than
    /// O(n·m²). The recursion of the module doc keeps these entries closed: a node's
    /// zⱼᵀV⁻¹zⱼ needs only its own 1ᵀW⁻¹zⱼ. `None` where a tip branch is 0 (no inverse to
    /// pass up): use the dense covariance then.
    ///
    /// ```
    /// use comparative::three_point::PhyloCovariance;
    /// use comparative::tree::Tree;
    /// let tree = Tree::parse("((A:1,B:1):1,C:2);").unwrap();
    /// let pc = PhyloCovariance::new(&tree, &tree.match_species(&["A", "B", "C"]).unwrap()).unwrap();
    /// let y = [1.0, 2.0, 4.0];
    /// let f = pc.intercept_forms(&[&y]).unwrap().unwrap();
    /// let g = pc.gram(1.0, None, &[&[1.0; 3], &y]).unwrap();
    /// assert!((f.one - g.at(0, 0)).abs() < 1e-14 && (f.one_z[0] - g.at(0, 1)).abs() < 1e-14);
    /// assert!((f.z_z[0] - g.at(1, 1)).abs() < 1e-14);
    /// ```
    pub fn intercept_forms(
        &self,
        cols: &[&[f64]],
    ) -> Result<Option<InterceptForms>, RegressionError> {
        let n = self.check_rows(cols)?;
        if n == 0 {
            return Err(RegressionError::TooFewSpecies { n });
        }
        let nodes = self.parent.len();
        // The column-free part of the sweep, once: each node's branch t and 1 + tP (a tip's
        // t is its branch, its 1 + tP unused).
        let mut p = vec![0.0; nodes];
        let mut t = vec![0.0; nodes];
        let mut den = vec![1.0; nodes];
        let mut one = None;
        for i in (0..nodes).rev() {
            let up = self.parent[i];
            let pi = if self.row[i] != usize::MAX {
                t[i] = self.length[i];
                if !(t[i] > 0.0 && t[i].is_finite()) {
                    return Ok(None);
                }
                1.0 / t[i]
            } else {
                t[i] = if up == usize::MAX {
                    0.0
                } else {
                    self.length[i]
                };
                den[i] = 1.0 + t[i] * p[i];
                if !(den[i] > 0.0 && den[i].is_finite()) {
                    return Ok(None);
                }
                p[i] / den[i]
            };
            if up == usize::MAX {
                one = Some(pi);
                break;
            }
            p[up] += pi;
        }
        let Some(one) = one else {
            return Err(RegressionError::TooFewSpecies { n });
        };
        // Then one sweep per column, carrying 1ᵀW⁻¹z and zᵀW⁻¹z only.
        let mut q = vec![0.0; nodes];
        let mut r = vec![0.0; nodes];
        let mut one_z = Vec::with_capacity(cols.len());
        let mut z_z = Vec::with_capacity(cols.len());
        for c in cols {
            q.fill(0.0);
            r.fill(0.0);
            for i in (0..nodes).rev() {
                let up = self.parent[i];
                if self.row[i] != usize::MAX {
                    let z = c[self.row[i]];
                    q[i] = z / t[i];
                    r[i] = z * z / t[i];
                } else {
                    r[i] -= t[i] * q[i] * q[i] / den[i];
                    q[i] /= den[i];
                }
                if up == usize::MAX {
                    one_z.push(q[i]);
                    z_z.push(r[i]);
                    break;
                }
                q[up] += q[i];
                r[up] += r[i];
            }
        }
        Ok(Some(InterceptForms { one, one_z, z_z }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cherry_by_hand() {
        // ((A:1,B:1):1,C:2): V = [[2,1,0],[1,2,0],[0,0,2]], det 6, 1ᵀV⁻¹1 = 2/3 + 1/2.
        let tree = Tree::parse("((A:1,B:1):1,C:2);").unwrap();
        let tips = tree.match_species(&["A", "B", "C"]).unwrap();
        let pc = PhyloCovariance::new(&tree, &tips).unwrap();
        let one = [1.0; 3];
        let g = pc.gram(1.0, None, &[&one]).unwrap();
        assert!((g.log_det - 6f64.ln()).abs() < 1e-14);
        assert!((g.at(0, 0) - (2.0 / 3.0 + 0.5)).abs() < 1e-14);
        assert!(pc.is_ultrametric());
        // Depth 2 over the deepest internal node's depth 1.
        assert_eq!(pc.lambda_max(), 2.0);
    }
}
