//! Files of several trees: Newick trees one after another, and the Nexus `TREES` block
//! (Maddison, Swofford & Maddison 1997, Syst. Biol. 46:590–621) as MrBayes, BEAST and
//! `ape::write.nexus` write it: `BEGIN TREES;`, an optional `TRANSLATE` table of
//! `token label` pairs separated by commas, `TREE name = [&R] newick;` statements, `END;`.
//! Other blocks (TAXA, DATA) are skipped; comments `[…]` and quoted labels may hold `;`.

use std::collections::BTreeMap;

use super::{Tree, TreeError};

/// The `;`-separated statements of `text` (without their `;`) with their byte offsets; a
/// `;` inside a `[comment]` or a `'quoted label'` separates nothing.
pub(super) fn statements(text: &str) -> Vec<(usize, &str)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let (mut start, mut i) = (0usize, 0usize);
    let (mut comment, mut quoted) = (false, false);
    while i < bytes.len() {
        match bytes[i] {
            b'[' if !quoted => comment = true,
            b']' if !quoted => comment = false,
            b'\'' if !comment => quoted = !quoted,
            b';' if !comment && !quoted => {
                out.push((start, &text[start..i]));
                start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    if start < text.len() {
        out.push((start, &text[start..]));
    }
    out
}

/// Whether `piece` holds nothing but white space and `[comments]`.
pub(super) fn only_comments(piece: &str) -> bool {
    let mut depth = 0usize;
    piece.chars().all(|c| match c {
        '[' => {
            depth += 1;
            true
        }
        ']' => {
            depth = depth.saturating_sub(1);
            true
        }
        c => depth > 0 || c.is_whitespace(),
    })
}

/// `piece` without leading white space and `[comments]`, with the bytes skipped.
fn strip_lead(piece: &str) -> (usize, &str) {
    let mut rest = piece;
    loop {
        let t = rest.trim_start();
        if let Some(after) = t.strip_prefix('[') {
            match after.find(']') {
                Some(end) => rest = &after[end + 1..],
                None => return (piece.len() - t.len(), t),
            }
        } else {
            return (piece.len() - t.len(), t);
        }
    }
}

/// The first word of `s`, lower-cased.
fn keyword(s: &str) -> String {
    s.split(|c: char| c.is_whitespace() || c == '=')
        .next()
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// A `TRANSLATE` table: `token label, token label, …` (labels may be quoted).
fn translate_table(body: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    let mut entry = String::new();
    let mut quoted = false;
    let mut entries = Vec::new();
    for c in body.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                entry.push(c);
            }
            ',' if !quoted => entries.push(std::mem::take(&mut entry)),
            c => entry.push(c),
        }
    }
    entries.push(entry);
    for e in entries {
        let e = e.trim();
        let Some(split) = e.find(char::is_whitespace) else {
            continue;
        };
        let (token, label) = (e[..split].trim(), e[split..].trim());
        let label = label
            .strip_prefix('\'')
            .and_then(|l| l.strip_suffix('\''))
            .map_or_else(|| label.to_owned(), |l| l.replace("''", "'"));
        map.insert(token.to_owned(), label);
    }
    map
}

/// The trees of a Nexus file's TREES block(s), labels translated.
pub(super) fn parse(text: &str) -> Result<Vec<Tree>, TreeError> {
    let mut in_trees = false;
    let mut translate = BTreeMap::new();
    let mut out = Vec::new();
    for (offset, piece) in statements(text) {
        let (lead, mut body) = strip_lead(piece);
        let mut at = offset + lead;
        if body.len() >= 6 && body[..6].eq_ignore_ascii_case("#nexus") {
            let (more, rest) = strip_lead(&body[6..]);
            at += 6 + more;
            body = rest;
        }
        let word = keyword(body);
        match word.as_str() {
            "begin" => {
                in_trees = body[5..].trim().eq_ignore_ascii_case("trees");
            }
            "end" | "endblock" => in_trees = false,
            "translate" if in_trees => translate = translate_table(&body[9..]),
            "tree" | "utree" if in_trees => {
                let Some(eq) = body.find('=') else {
                    return Err(TreeError::Syntax {
                        offset: at,
                        message: "a TREE statement without `=`".into(),
                    });
                };
                let newick = format!("{};", &body[eq + 1..]);
                let tree = Tree::parse(&newick).map_err(|e| e.shifted(at + eq + 1))?;
                out.push(if translate.is_empty() {
                    tree
                } else {
                    tree.translated(&translate)?
                });
            }
            _ => {}
        }
    }
    if out.is_empty() {
        return Err(TreeError::NoNexusTrees);
    }
    Ok(out)
}
