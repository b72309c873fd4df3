//! Adjusted p values for a family of tests (one per species): Holm's (1979) step-down
//! adjustment, which controls the family-wise error rate, and Benjamini & Hochberg's (1995)
//! step-up adjustment, which controls the false discovery rate. Both as R's `p.adjust`.

/// The order of `p` from smallest to largest (ties in input order).
fn ascending(p: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    order
}

/// Holm's adjusted p values, in the order of `p`: with p₍₁₎ ≤ … ≤ p₍ₘ₎,
/// p̃₍ᵢ₎ = max over j ≤ i of min(1, (m − j + 1)·p₍ⱼ₎). Reject where p̃ ≤ α: the chance of any
/// false rejection among the m tests is at most α.
///
/// ```
/// use comparative::multiple::holm;
/// assert_eq!(holm(&[0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02]);
/// ```
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut out = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in ascending(p).iter().enumerate() {
        running = running.max(((m - rank) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

/// Benjamini–Hochberg adjusted p values (q values), in the order of `p`:
/// p̃₍ᵢ₎ = min over j ≥ i of min(1, m·p₍ⱼ₎/j). Reject where p̃ ≤ q: the expected share of false
/// rejections among the rejections is at most q (for independent or positively dependent
/// tests).
///
/// ```
/// use comparative::multiple::benjamini_hochberg;
/// assert_eq!(benjamini_hochberg(&[0.01, 0.04, 0.03, 0.005]), [0.02, 0.04, 0.04, 0.02]);
/// ```
pub fn benjamini_hochberg(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut out = vec![0.0; m];
    let mut running: f64 = 1.0;
    for (rank, &i) in ascending(p).iter().enumerate().rev() {
        running = running.min((m as f64 * p[i] / (rank + 1) as f64).min(1.0));
        // m·p/m can round one ulp below p; the adjusted value is never below the raw one.
        out[i] = running.max(p[i]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjustments_by_hand() {
        // Sorted 0.005, 0.01, 0.03, 0.04 (m = 4). Holm: 4·0.005 = 0.02, 3·0.01 = 0.03,
        // 2·0.03 = 0.06, 1·0.04 = 0.04 → running maximum 0.02, 0.03, 0.06, 0.06.
        // BH: 4·0.005/1 = 0.02, 4·0.01/2 = 0.02, 4·0.03/3 = 0.04, 4·0.04/4 = 0.04 → running
        // minimum from the top: the same.
        let p = [0.01, 0.04, 0.03, 0.005];
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15);
        assert!(
            close(&holm(&p), &[0.03, 0.06, 0.06, 0.02]),
            "{:?}",
            holm(&p)
        );
        assert!(close(&benjamini_hochberg(&p), &[0.02, 0.04, 0.04, 0.02]));
        // Capped at 1, and a single test is unadjusted.
        assert_eq!(holm(&[0.6, 0.7]), [1.0, 1.0]);
        assert_eq!(benjamini_hochberg(&[0.6, 0.7]), [0.7, 0.7]);
        assert_eq!(holm(&[0.2]), [0.2]);
        assert!(holm(&[]).is_empty());
        // 6·p/6 rounds below p for this p: the adjustment keeps p itself.
        let p = 0.121_135_160_731_700_58;
        assert!(6.0 * p / 6.0 < p);
        assert_eq!(benjamini_hochberg(&[p; 6]), [p; 6]);
        // BH never exceeds Holm; both are at least the raw p.
        let p = [0.001, 0.2, 0.013, 0.04, 0.5, 0.009];
        for ((h, b), raw) in holm(&p).iter().zip(benjamini_hochberg(&p)).zip(p) {
            assert!(b <= *h && raw <= b, "{h} {b} {raw}");
        }
    }
}
