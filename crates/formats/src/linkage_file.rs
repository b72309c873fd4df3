//! Linkage declaration files (`jawlink … --linkage FILE`): one or more `[[linkage]]` tables,
//! each a four-bar declared the way a specimen set's `[linkage]` table declares one (its keys
//! are in `docs/oral-hyoid.md`), with a required `id` that names it for the run. A declared
//! linkage is then a mechanism like a registered one: `-m <id>` for tpsDig files, landmark CSVs
//! and parameter tables, `[map.<id>]` in landmark maps.
//!
//! ```toml
//! source = "Carroll et al. 2004"      # optional citation
//!
//! [[linkage]]
//! id = "cranial-elevation"            # required: letters, digits, `-`, `_`
//! joints = ["a", "b", "c", "d"]
//! # … any other `[linkage]` key
//! ```
//!
//! This reader checks the file's structure (TOML syntax, known top-level keys, a string `id`
//! in every table, no id twice); the declaration's own keys are the mechanism's to check
//! ([`LinkageDeclaration::loc_of`] points an error at the key it names).

use std::collections::BTreeMap;
use std::sync::Arc;

use linkage_core::mechanism::ParamValue;
use toml::de::{DeTable, DeValue};

use crate::error::{Failure, suggest};
use crate::set::{At, Loc, SourceFile};
use crate::toml_set::{Cx, param_value, syntax};

/// Top-level keys of a linkage declaration file.
const FILE_KEYS: &[&str] = &["linkage", "source"];

/// One `[[linkage]]` table of a declaration file.
#[derive(Debug, Clone)]
pub struct LinkageDeclaration {
    /// The file it was read from.
    pub source: Arc<SourceFile>,
    /// Its `id`, where written.
    pub id: At<String>,
    /// The whole table (including `id`) as the mechanism's `declare` takes it, located at
    /// the table.
    pub table: At<BTreeMap<String, ParamValue>>,
    /// Where each of the table's keys is written.
    pub keys: BTreeMap<String, Loc>,
    /// The file's `source` (citation), if any.
    pub citation: Option<String>,
}

impl LinkageDeclaration {
    /// Where `key` is written in the table, else the table itself.
    pub fn loc_of(&self, key: &str) -> Loc {
        self.keys
            .get(key)
            .cloned()
            .unwrap_or_else(|| self.table.loc.clone())
    }
}

/// Reads a declaration file. `Err` is a file-level failure (exit 2).
pub fn read(path: &str) -> Result<Vec<LinkageDeclaration>, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            format!("cannot read the linkage declarations: {e}"),
        )
    })?;
    parse(&SourceFile::with_text(path, text))
}

/// Parses a declaration file's text (see the module documentation).
///
/// ```
/// use formats::set::SourceFile;
/// let src = SourceFile::with_text("l.toml", "[[linkage]]\nid = \"x\"\njoints = [\"a\", \"b\", \"c\", \"d\"]\n");
/// let decls = formats::linkage_file::parse(&src).unwrap();
/// assert_eq!(decls[0].id.value, "x");
/// assert!(decls[0].table.value.contains_key("joints"));
/// ```
pub fn parse(source: &Arc<SourceFile>) -> Result<Vec<LinkageDeclaration>, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    let doc = DeTable::parse(text).map_err(|e| syntax(source, &e))?;
    let cx = Cx { source, offset: 0 };
    let doc = doc.get_ref();
    let fatal = |loc: Loc, msg: String| Failure::fatal(source, loc, msg);
    for (key, _) in doc.iter() {
        if !FILE_KEYS.contains(&key.get_ref().as_ref()) {
            return Err(fatal(
                cx.span(key),
                format!(
                    "unknown key `{}` in a linkage declaration file",
                    key.get_ref()
                ),
            )
            .with_help(suggest(key.get_ref(), "key", FILE_KEYS)));
        }
    }
    let citation = match doc.get("source") {
        None => None,
        Some(v) => match v.get_ref() {
            DeValue::String(s) => Some(s.to_string()),
            other => {
                return Err(fatal(
                    cx.span(v),
                    format!("`source` must be a string, found {}", other.type_str()),
                ));
            }
        },
    };
    let tables = match doc.get("linkage").map(|v| (v, v.get_ref())) {
        Some((_, DeValue::Array(items))) if !items.is_empty() => items,
        Some((v, DeValue::Table(_))) => {
            return Err(fatal(
                cx.span(v),
                "a linkage declaration file holds `[[linkage]]` tables (an array, two brackets), found `[linkage]`".into(),
            ));
        }
        Some((v, other)) => {
            return Err(fatal(
                cx.span(v),
                format!(
                    "`linkage` must be an array of tables (`[[linkage]]`), found {}",
                    other.type_str()
                ),
            ));
        }
        None => {
            return Err(fatal(
                Loc::Unknown,
                "a linkage declaration file needs at least one `[[linkage]]` table".into(),
            )
            .with_help("each with its `id` and the keys of docs/oral-hyoid.md"));
        }
    };
    let mut out: Vec<LinkageDeclaration> = Vec::with_capacity(tables.len());
    for (i, item) in tables.iter().enumerate() {
        let DeValue::Table(table) = item.get_ref() else {
            return Err(fatal(
                cx.span(item),
                format!(
                    "`[[linkage]]` number {} must be a table, found {}",
                    i + 1,
                    item.get_ref().type_str()
                ),
            ));
        };
        let mut decl = BTreeMap::new();
        let mut keys = BTreeMap::new();
        for (k, v) in table.iter() {
            decl.insert(
                k.get_ref().to_string(),
                param_value(&cx, v).map_err(fatal_of)?,
            );
            keys.insert(k.get_ref().to_string(), cx.span(k));
        }
        let id = match table.get("id").map(|v| (v, v.get_ref())) {
            Some((v, DeValue::String(s))) => At::new(s.to_string(), cx.span(v)),
            Some((v, other)) => {
                return Err(fatal(
                    cx.span(v),
                    format!("`id` must be a string, found {}", other.type_str()),
                ));
            }
            None => {
                return Err(fatal(
                    cx.span(item),
                    format!("`[[linkage]]` number {} has no `id`", i + 1),
                )
                .with_help(
                    "name it for the run, e.g. `id = \"cranial-elevation\"`; `-m <id>` and `[map.<id>]` then use it",
                ));
            }
        };
        if let Some(first) = out.iter().find(|d| d.id.value == id.value) {
            let line = match &first.id.loc {
                Loc::Span(r) => source.line_col(r.start).map_or(0, |(l, _)| l),
                _ => 0,
            };
            return Err(fatal(
                id.loc.clone(),
                format!(
                    "linkage `{}` is declared twice in this file (first at line {line})",
                    id.value
                ),
            ));
        }
        out.push(LinkageDeclaration {
            source: Arc::clone(source),
            id,
            table: At::new(decl, cx.span(item)),
            keys,
            citation: citation.clone(),
        });
    }
    Ok(out)
}

fn fatal_of(mut f: Failure) -> Failure {
    f.severity = crate::error::Severity::Fatal;
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str) -> Result<Vec<LinkageDeclaration>, Failure> {
        parse(&SourceFile::with_text("l.toml", text))
    }

    #[test]
    fn reads_several_tables_with_key_locations() {
        let text = "source = \"x\"\n[[linkage]]\nid = \"a\"\nopening = \"counterclockwise\"\n\n[[linkage]]\nid = \"b\"\n";
        let d = parse_text(text).unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(d[1].id.value, "b");
        assert_eq!(d[0].citation.as_deref(), Some("x"));
        let Loc::Span(r) = d[0].loc_of("opening") else {
            panic!("no span")
        };
        assert_eq!(&text[r], "opening");
    }

    #[test]
    fn structural_errors_name_the_place() {
        let e = parse_text("[[linkage]]\njoints = []\n").unwrap_err();
        assert!(e.message.contains("number 1 has no `id`"), "{}", e.message);
        let e = parse_text("[linkage]\nid = \"a\"\n").unwrap_err();
        assert!(e.message.contains("two brackets"), "{}", e.message);
        let e = parse_text("[[linkage]]\nid = \"a\"\n[[linkage]]\nid = \"a\"\n").unwrap_err();
        assert!(
            e.message.contains("twice in this file (first at line 2)"),
            "{}",
            e.message
        );
        let e = parse_text("linkages = 1\n").unwrap_err();
        assert!(
            e.message.contains("unknown key `linkages`"),
            "{}",
            e.message
        );
        let e = parse_text("[[linkage]]\nid = 3\n").unwrap_err();
        assert!(e.message.contains("`id` must be a string"), "{}", e.message);
        assert!(parse_text("").is_err());
    }
}
