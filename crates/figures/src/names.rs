//! Labels for a list of names that must fit a column and stay apart: a name too wide is cut
//! in the middle, keeping its first words and the tail that tells it from the others
//! ("Lake Little…site 12" and "Lake Little…site 13", not "Lake Little…" twice), and two
//! different names never get the same label.

use super::style::{shorten_words, text_width};

/// One label per name, each at most `max_px` wide at `font` where that can keep it apart
/// from the others. Names that fit are kept; a name that differs from the others early is
/// cut at its end (at a word); one that shares a long beginning with another keeps the
/// part where they differ, after an ellipsis. Distinct names that would still share a
/// label keep their whole names (wider than `max_px`): a column a little too wide reads
/// better than two rows that look the same.
pub(crate) fn fit_names(names: &[String], max_px: f64, font: f64) -> Vec<String> {
    let mut sorted: Vec<&str> = names.iter().map(String::as_str).collect();
    sorted.sort_unstable();
    sorted.dedup();
    let mut labels: Vec<String> = names
        .iter()
        .map(|n| {
            if text_width(n, font) <= max_px {
                return n.clone();
            }
            // The most similar other name shares the longest prefix; in sorted order it
            // is a neighbour, so this is n log n over all names.
            let at = sorted.binary_search(&n.as_str()).unwrap_or(0);
            let shared = [at.checked_sub(1), Some(at + 1)]
                .into_iter()
                .flatten()
                .filter_map(|i| sorted.get(i))
                .map(|o| common_prefix(n, o))
                .max()
                .unwrap_or(0);
            cut(n, shared, max_px, font)
        })
        .collect();
    // Whatever still collides keeps its name whole.
    let mut by_label: std::collections::HashMap<&str, Vec<usize>> = Default::default();
    for (i, l) in labels.iter().enumerate() {
        by_label.entry(l.as_str()).or_default().push(i);
    }
    let clash: Vec<usize> = by_label
        .values()
        .filter(|ix| ix.iter().any(|&i| names[i] != names[ix[0]]))
        .flatten()
        .copied()
        .collect();
    for i in clash {
        labels[i] = names[i].clone();
    }
    labels
}

/// How many leading characters `a` and `b` share.
fn common_prefix(a: &str, b: &str) -> usize {
    a.chars().zip(b.chars()).take_while(|(x, y)| x == y).count()
}

/// `name` cut to `max_px`, keeping its character `shared` (where it first differs from the
/// most similar other name) in view.
fn cut(name: &str, shared: usize, max_px: f64, font: f64) -> String {
    let chars: Vec<char> = name.chars().collect();
    let at_end = end_cut(name, max_px, font);
    // The end cut keeps the differing character: the usual cut reads best.
    if at_end.trim_end_matches('…').chars().count() > shared {
        return at_end;
    }
    // The tail from the start of the word holding the difference (or the difference
    // itself when that word is too long), after the first words that still fit.
    let word_start = chars[..shared.min(chars.len())]
        .iter()
        .rposition(|c| c.is_whitespace())
        .map_or(0, |i| i + 1);
    let tail_from = |from: usize| chars[from..].iter().collect::<String>();
    let mut tail = tail_from(word_start);
    if text_width(&tail, font) + text_width("…", font) > max_px * 0.75 {
        tail = tail_from(shared.min(chars.len()));
    }
    let tail_w = text_width(&tail, font) + text_width("…", font);
    if tail_w > max_px {
        // Even the tail is too wide: its beginning, which holds the difference.
        return format!("…{}", end_cut(&tail, max_px - text_width("…", font), font));
    }
    // A longer tail, from an earlier word, where the first word still fits before it:
    // "Lake…Quarry site 12" reads better than "Lake Little…12".
    let first_end = chars
        .iter()
        .position(|c| c.is_whitespace())
        .unwrap_or(chars.len());
    let first: String = chars[..first_end].iter().collect();
    let ellipsis = text_width("…", font);
    if tail.chars().count() == chars.len() - word_start {
        if let Some(from) = (first_end + 1..word_start)
            .filter(|&i| chars[i - 1].is_whitespace())
            .find(|&i| {
                text_width(&first, font) + ellipsis + text_width(&tail_from(i), font) <= max_px
            })
        {
            tail = tail_from(from);
        }
    }
    let tail_w = text_width(&tail, font) + ellipsis;
    let head_room = max_px - tail_w;
    let head: String = chars[..chars.len() - tail.chars().count()].iter().collect();
    let head = fit_head(head.trim_end(), head_room, font);
    format!("{head}…{tail}")
}

/// `name` cut at its end (at a word, with an ellipsis) to fit `max_px`.
fn end_cut(name: &str, max_px: f64, font: f64) -> String {
    let mut chars = name.chars().count();
    let mut cut = name.to_owned();
    while chars > 2 && text_width(&cut, font) > max_px {
        chars -= 1;
        cut = shorten_words(name, chars);
    }
    cut
}

/// The first words of `head` that fit `room` (whole words where any fit, else characters).
fn fit_head(head: &str, room: f64, font: f64) -> String {
    let mut out = String::new();
    for word in head.split_inclusive(' ') {
        if text_width(&(out.clone() + word), font) > room {
            break;
        }
        out.push_str(word);
    }
    if out.is_empty() {
        for c in head.chars() {
            if text_width(&format!("{out}{c}"), font) > room {
                break;
            }
            out.push(c);
        }
    }
    out.trim_end().to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn names_that_fit_are_kept() {
        let n = names(&["a", "Lake B"]);
        assert_eq!(fit_names(&n, 200.0, 10.0), n);
    }

    #[test]
    fn sites_of_one_lake_keep_their_numbers_and_fit() {
        let n: Vec<String> = (1..=36)
            .map(|i| format!("Lake Little Quarry site {i}"))
            .collect();
        let max = 80.0;
        let labels = fit_names(&n, max, 10.0);
        let mut seen = std::collections::HashSet::new();
        for (l, name) in labels.iter().zip(&n) {
            assert!(text_width(l, 10.0) <= max, "{l}");
            assert!(
                l.ends_with(name.rsplit(' ').next().unwrap()),
                "{l} for {name}"
            );
            assert!(seen.insert(l.clone()), "two groups read {l}");
        }
    }

    #[test]
    fn names_that_differ_early_are_cut_at_the_end() {
        let n = names(&[
            "Amatitlania nigrofasciata from the lake",
            "Cichlasoma urophthalmus from the lake",
        ]);
        let labels = fit_names(&n, 100.0, 10.0);
        assert!(labels[0].starts_with("Amatitlania"), "{labels:?}");
        assert!(labels[0].ends_with('…'), "{labels:?}");
        assert_ne!(labels[0], labels[1]);
    }

    #[test]
    fn distinct_names_never_share_a_label() {
        // Differing only deep inside a long word: no cut keeps them apart in 30 px.
        let n = names(&[
            "Xaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa1aaaaaaaaaaaaaaaaaaaa",
            "Xaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa2aaaaaaaaaaaaaaaaaaaa",
            "same",
            "same",
        ]);
        let labels = fit_names(&n, 30.0, 10.0);
        assert_ne!(labels[0], labels[1]);
        assert_eq!(labels[2], labels[3]);
    }
}
