//! Which items a figure draws one by one when drawing every one would clutter it (data
//! layer): a subset spread evenly across groups and, within a group, evenly across its
//! items, never the input's first rows. Means and bands are still computed from every item;
//! the subset only decides which traces or drawings are shown individually.

use std::collections::HashMap;
use std::hash::Hash;

/// Indices (ascending) of at most `k` of the items whose groups are `groups`, spread as
/// evenly as possible across the groups and within each group.
///
/// Every group gets the same number of items, or one more, unless it has fewer items than
/// that (then all of them, and the others share what it leaves). When there are more groups
/// than `k`, `k` groups spread across the groups' order (of first appearance) get one item
/// each. Within a group of `m` items with a quota of `q`, the items taken are those at
/// positions `⌊(j + ½)·m/q⌋`, `j = 0..q`: evenly spaced, the first and last near the ends.
/// All items when there are at most `k`; none when `k` is 0. Deterministic.
///
/// ```
/// use figures::evenly_across_groups;
/// // 8 items of lake A, then 2 of lake B; 4 of them are drawn, 2 of each lake.
/// let lakes = ["A", "A", "A", "A", "A", "A", "A", "A", "B", "B"];
/// assert_eq!(evenly_across_groups(&lakes, 4), vec![2, 6, 8, 9]);
/// ```
pub fn evenly_across_groups<G: Eq + Hash>(groups: &[G], k: usize) -> Vec<usize> {
    if groups.len() <= k {
        return (0..groups.len()).collect();
    }
    // Items of each group, groups in order of first appearance.
    let mut index: HashMap<&G, usize> = HashMap::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        let slot = *index.entry(g).or_insert_with(|| {
            members.push(Vec::new());
            members.len() - 1
        });
        members[slot].push(i);
    }
    let quotas = quotas(&members.iter().map(Vec::len).collect::<Vec<_>>(), k);
    let mut picked: Vec<usize> = members
        .iter()
        .zip(&quotas)
        .flat_map(|(items, &q)| spread(items.len(), q).map(move |p| items[p]))
        .collect();
    picked.sort_unstable();
    picked
}

/// How many items each group of `sizes` gives to a subset of `k` (at most the sum of the
/// sizes): equal shares, one more for some, never more than a group has; a last share
/// smaller than the number of open groups goes to groups spread across their order.
fn quotas(sizes: &[usize], k: usize) -> Vec<usize> {
    let mut quota = vec![0; sizes.len()];
    let mut left = k.min(sizes.iter().sum());
    while left > 0 {
        let open: Vec<usize> = (0..sizes.len()).filter(|&g| quota[g] < sizes[g]).collect();
        if open.is_empty() {
            break;
        }
        if left >= open.len() {
            // One round: every open group gets as many more as the smallest open one can
            // take, at most an equal share of what is left.
            let room = open.iter().map(|&g| sizes[g] - quota[g]).min().unwrap_or(0);
            let each = (left / open.len()).min(room).max(1);
            for &g in &open {
                quota[g] += each;
            }
            left -= each * open.len();
        } else {
            for p in spread(open.len(), left) {
                quota[open[p]] += 1;
            }
            left = 0;
        }
    }
    quota
}

/// `q` positions spread evenly over `0..m` (`q <= m`): `⌊(j + ½)·m/q⌋` for `j = 0..q`.
fn spread(m: usize, q: usize) -> impl Iterator<Item = usize> {
    let q = q.min(m);
    (0..q).map(move |j| ((2 * j + 1) * m) / (2 * q))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count_by_group(groups: &[usize], picked: &[usize], n_groups: usize) -> Vec<usize> {
        let mut c = vec![0; n_groups];
        for &i in picked {
            c[groups[i]] += 1;
        }
        c
    }

    /// 650 items of one group first, then 50 of another: the first 50 rows would all be of
    /// the first group; the subset takes 25 of each, spread across each group's rows.
    #[test]
    fn a_large_first_group_does_not_crowd_out_the_others() {
        let groups: Vec<usize> = (0..700).map(|i| usize::from(i >= 650)).collect();
        let picked = evenly_across_groups(&groups, 50);
        assert_eq!(picked.len(), 50);
        assert_eq!(count_by_group(&groups, &picked, 2), vec![25, 25]);
        // Spread within the first group: from its first 26 rows to its last 26.
        let first: Vec<usize> = picked.iter().copied().filter(|&i| i < 650).collect();
        assert!(
            first[0] < 26 && *first.last().unwrap() >= 650 - 26,
            "{first:?}"
        );
    }

    #[test]
    fn small_groups_give_all_they_have_and_the_rest_share_the_remainder() {
        // Sizes 1, 3, 100, 100: quota 1 and 3 for the small ones, 23 each for the others.
        let mut groups = vec![0];
        groups.extend([1; 3]);
        groups.extend([2; 100]);
        groups.extend([3; 100]);
        let picked = evenly_across_groups(&groups, 50);
        assert_eq!(count_by_group(&groups, &picked, 4), vec![1, 3, 23, 23]);
    }

    #[test]
    fn shares_differ_by_at_most_one_and_more_groups_than_k_spread_over_the_groups() {
        // 7 groups of 10 interleaved, 20 drawn: 3 or 2 each.
        let groups: Vec<usize> = (0..70).map(|i| i % 7).collect();
        let c = count_by_group(&groups, &evenly_across_groups(&groups, 20), 7);
        assert_eq!(c.iter().sum::<usize>(), 20);
        assert!(c.iter().all(|&n| n == 2 || n == 3), "{c:?}");
        // 60 groups of 2, 10 drawn: 10 different groups, spread over the 60.
        let groups: Vec<usize> = (0..120).map(|i| i / 2).collect();
        let picked = evenly_across_groups(&groups, 10);
        let drawn: Vec<usize> = picked.iter().map(|&i| groups[i]).collect();
        let mut distinct = drawn.clone();
        distinct.dedup();
        assert_eq!(distinct.len(), 10, "{drawn:?}");
        assert!(drawn[0] < 6 && drawn[9] >= 54, "{drawn:?}");
    }

    #[test]
    fn odd_sizes_never_panic_and_give_distinct_ascending_indices() {
        assert!(evenly_across_groups::<u8>(&[], 5).is_empty());
        assert!(evenly_across_groups(&[1, 2, 3], 0).is_empty());
        assert_eq!(evenly_across_groups(&["a", "b"], 5), vec![0, 1]);
        for n in [1, 2, 3, 7, 49, 50, 51, 99, 181, 705] {
            for g in [1, 2, 3, 16, 44, 60] {
                for k in [1, 2, 10, 50] {
                    let groups: Vec<usize> = (0..n).map(|i| (i * 7919) % g).collect();
                    let picked = evenly_across_groups(&groups, k);
                    assert_eq!(picked.len(), k.min(n), "n {n} g {g} k {k}");
                    assert!(picked.windows(2).all(|w| w[0] < w[1]));
                    assert!(picked.iter().all(|&i| i < n));
                    let present = groups.iter().collect::<std::collections::HashSet<_>>();
                    let drawn = picked
                        .iter()
                        .map(|&i| &groups[i])
                        .collect::<std::collections::HashSet<_>>();
                    assert_eq!(drawn.len(), present.len().min(k), "n {n} g {g} k {k}");
                }
            }
        }
    }
}
