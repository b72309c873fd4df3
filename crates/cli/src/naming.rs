//! Output file names unique within a run: figure and set names derive from each input's
//! file stem, with its folders (`sciaenops-oral`) where stems clash and its mechanism where
//! one input runs several; a clash that remains (the same input twice) is an error.

use std::collections::{HashMap, HashSet};
use std::path::{Component, Path};

/// The name stems of inputs, unique within a run: each input is `(path, mechanism id)`.
///
/// A stem is the file stem, prefixed by as many parent folders as it takes to tell it from
/// every other input's, and suffixed by `-<mechanism>` when the same path runs several
/// mechanisms (a landmark map). `Err` names two inputs that no name can tell apart.
///
/// ```
/// use jawlink::naming::input_stems;
/// let stems = input_stems(&[
///     ("data/sciaenops/oral.toml", "oral"),
///     ("data/cheilinus/oral.toml", "oral"),
///     ("photos.tps", "oral"),
///     ("photos.tps", "hyoid"),
/// ])
/// .unwrap();
/// assert_eq!(stems, ["sciaenops-oral", "cheilinus-oral", "photos-oral", "photos-hyoid"]);
/// assert!(input_stems(&[("a.toml", "oral"), ("./a.toml", "oral")]).is_err());
/// ```
pub fn input_stems(inputs: &[(&str, &str)]) -> Result<Vec<String>, String> {
    let mut mechanisms: HashMap<Vec<String>, HashSet<&str>> = HashMap::new();
    let parts: Vec<Vec<String>> = inputs.iter().map(|(p, _)| components(p)).collect();
    for (p, (_, m)) in parts.iter().zip(inputs) {
        mechanisms.entry(p.clone()).or_default().insert(m);
    }
    let suffix = |i: usize| -> String {
        let several = mechanisms.get(&parts[i]).is_some_and(|m| m.len() > 1);
        if several {
            format!("-{}", inputs[i].1)
        } else {
            String::new()
        }
    };
    let mut depth = vec![1usize; inputs.len()];
    loop {
        let names: Vec<String> = (0..inputs.len())
            .map(|i| {
                let p = &parts[i];
                let from = p.len().saturating_sub(depth[i]);
                format!("{}{}", p[from..].join("-"), suffix(i))
            })
            .collect();
        let mut by_name: HashMap<&str, Vec<usize>> = HashMap::new();
        for (i, n) in names.iter().enumerate() {
            by_name.entry(n).or_default().push(i);
        }
        let mut clashes: Vec<Vec<usize>> = by_name.into_values().filter(|v| v.len() > 1).collect();
        if clashes.is_empty() {
            return Ok(names);
        }
        clashes.sort();
        for group in clashes {
            let growing: Vec<usize> = group
                .iter()
                .copied()
                .filter(|&i| depth[i] < parts[i].len())
                .collect();
            if growing.is_empty() {
                // Every folder is already in the name: these inputs are the same path.
                let (a, b) = (group[0], group[1]);
                return Err(format!(
                    "`{}` and `{}` ({}) would write the same output files: give each input once",
                    inputs[a].0, inputs[b].0, inputs[a].1
                ));
            }
            for i in growing {
                depth[i] += 1;
            }
        }
    }
}

/// Output name stems of loaded sets, unique within the run ([`input_stems`] of each set's
/// file and mechanism).
pub fn set_stems<'a>(
    sets: impl IntoIterator<Item = &'a crate::validation::PreparedSet>,
) -> Result<Vec<String>, String> {
    let sets: Vec<&crate::validation::PreparedSet> = sets.into_iter().collect();
    let inputs: Vec<(&str, &str)> = sets
        .iter()
        .map(|s| (s.label(), s.mechanism().id()))
        .collect();
    input_stems(&inputs)
}

/// The path's named parts, the last without its extension, made file-name safe.
fn components(path: &str) -> Vec<String> {
    let p = Path::new(path);
    let mut parts: Vec<String> = p
        .parent()
        .map(|d| {
            d.components()
                .filter_map(|c| match c {
                    Component::Normal(s) => Some(slug(&s.to_string_lossy())),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default();
    parts.push(slug(&formats::file_stem(path)));
    parts
}

/// A file-name-safe form of `text`: ASCII letters, digits, `_`, `-` and `.` kept, anything
/// else `_`, no leading dot.
///
/// ```
/// assert_eq!(jawlink::naming::slug("fish 1/a"), "fish_1_a");
/// assert_eq!(jawlink::naming::slug(".."), "_");
/// ```
pub fn slug(text: &str) -> String {
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let s = s.trim_start_matches('.');
    if s.is_empty() {
        "_".into()
    } else {
        s.to_owned()
    }
}

/// Hands out file names, never the same one twice: a name already taken gets `-2`, `-3`, …
/// before its extension (specimen ids that slug alike, such as `a b` and `a_b`).
#[derive(Debug, Default)]
pub struct UniqueNames {
    taken: HashSet<String>,
}

impl UniqueNames {
    /// A free name for `stem` + `ext` (`ext` with its dot, as `".svg"`).
    ///
    /// ```
    /// let mut names = jawlink::naming::UniqueNames::default();
    /// assert_eq!(names.claim("linkage-a_b", ".svg"), "linkage-a_b.svg");
    /// assert_eq!(names.claim("linkage-a_b", ".svg"), "linkage-a_b-2.svg");
    /// ```
    pub fn claim(&mut self, stem: &str, ext: &str) -> String {
        let mut name = format!("{stem}{ext}");
        let mut n = 2;
        while self.taken.contains(&name) {
            name = format!("{stem}-{n}{ext}");
            n += 1;
        }
        self.taken.insert(name.clone());
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_take_as_many_folders_as_needed() {
        let s = input_stems(&[
            ("a/x/set.toml", "oral"),
            ("b/x/set.toml", "oral"),
            ("c/set.toml", "oral"),
            ("other.toml", "oral"),
        ])
        .unwrap();
        assert_eq!(s, ["a-x-set", "b-x-set", "c-set", "other"]);
    }

    #[test]
    fn same_input_twice_is_an_error() {
        let e = input_stems(&[("x/a.toml", "oral"), ("x/a.toml", "oral")]).unwrap_err();
        assert!(e.contains("x/a.toml"), "{e}");
        // The same file under two mechanisms is not a clash.
        assert!(input_stems(&[("a.tps", "oral"), ("a.tps", "hyoid")]).is_ok());
    }
}
