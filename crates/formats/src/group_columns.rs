//! The columns a tidy CSV may carry beside its own: `species`, and grouping columns (site,
//! sex, collection, ...) passed through to every output. Shared by the landmark CSV and the
//! parameter table.

use std::sync::Arc;

use csv::ByteRecord;

use crate::error::Failure;
use crate::input::ColumnNames;
use crate::set::{Loc, SourceFile};

/// The words the literature names a four-bar's links by (Westneat 1990, the opercular KT code
/// of Thompson et al. 2017: `Fixed, In, Coupler, Out, Diagonal`). A column named so is a
/// length, never a grouping column: which parameter it is must be said
/// (`[input.columns]`), because the roles are not jawlink's in every mechanism.
pub const ROLE_WORDS: &[&str] = &[
    "fixed", "input", "in", "coupler", "output", "out", "diagonal",
];
/// The optional column labelling repeated digitizations or measurements of one specimen
/// (landmark CSV and parameter tables).
pub const REPLICATE: &str = "replicate";
/// Columns a reader also interprets that are passed through like grouping columns (and
/// checked for misspellings like the required ones).
const PASSED_THROUGH: [&str; 1] = [REPLICATE];

/// Where a file's species and grouping columns are.
#[derive(Debug, Clone, Default)]
pub struct GroupColumns {
    species: Option<usize>,
    /// (column index, name as written).
    groups: Vec<(usize, String)>,
    names: Vec<String>,
}

impl GroupColumns {
    /// The columns of a header beyond `required` (lower-case names): `species`, and every
    /// other as a grouping column, except that one within two letters of a known column
    /// (`speceis`, `landmrk`) or without a name is an error.
    pub fn from_header(
        source: &Arc<SourceFile>,
        original: &[String],
        required: &[&str],
    ) -> Result<Self, Failure> {
        Self::from_header_named(source, original, required, &ColumnNames::default())
    }

    /// [`GroupColumns::from_header`] with the species and replicate columns named as the
    /// map's `[input]` says. A column named like a link of the literature
    /// ([`ROLE_WORDS`]) or like a landmark coordinate (`7_x`, `LM3_y`) is an error saying how
    /// to map it, not a grouping column.
    pub fn from_header_named(
        source: &Arc<SourceFile>,
        original: &[String],
        required: &[&str],
        names: &ColumnNames,
    ) -> Result<Self, Failure> {
        let mut out = Self::default();
        let species = names.species.to_ascii_lowercase();
        let replicate = names.replicate.to_ascii_lowercase();
        for (i, written) in original.iter().enumerate() {
            let name = written.to_ascii_lowercase();
            if required.contains(&name.as_str()) {
                continue;
            }
            if name == species {
                out.species = Some(i);
                continue;
            }
            if ROLE_WORDS.contains(&name.as_str()) {
                return Err(Failure::fatal(
                    source,
                    Loc::Line(1),
                    format!(
                        "column `{written}` names a link as the literature does (fixed, input, coupler, output, diagonal), which is not a parameter of this mechanism by that name"
                    ),
                )
                .with_help(format!(
                    "say which parameter it is, by its anatomical name (`jawlink mechanisms`), in the `[input.columns]` table of a map file given with `--map FILE`:\n  [input.columns]\n  suspensorium_length = \"{written}\"\n(link roles differ between papers and mechanisms, so jawlink does not guess)"
                )));
            }
            if let Some((landmark, _)) = crate::landmark_wide::coordinate(written) {
                return Err(Failure::fatal(
                    source,
                    Loc::Line(1),
                    format!(
                        "column `{written}` looks like a coordinate of landmark {landmark}, but this file is not read as a wide landmark table"
                    ),
                )
                .with_help(
                    "a wide table has an id column and only coordinate columns in pairs (`1_x`, `1_y`, ...) besides grouping columns; a long table has `specimen,landmark,x,y`. Rename the column if it is a grouping column",
                ));
            }
            let known = required
                .iter()
                .copied()
                .chain([species.as_str()])
                .chain(PASSED_THROUGH)
                .chain([replicate.as_str()]);
            if let Some(k) = known
                .filter(|k| *k != name)
                .filter(|k| k.len() >= 5)
                .find(|k| strsim::levenshtein(&name, k) <= 2)
            {
                return Err(Failure::fatal(
                    source,
                    Loc::Line(1),
                    format!("column `{written}` looks like a misspelling of `{k}`"),
                )
                .with_help(format!(
                    "name it `{k}`; columns other than {} and `{species}` are grouping columns passed through to the outputs",
                    required.join(", ")
                )));
            }
            if name.is_empty() {
                return Err(Failure::fatal(
                    source,
                    Loc::Line(1),
                    format!("column {} has no name", i + 1),
                ));
            }
            out.groups.push((i, written.clone()));
            out.names.push(written.clone());
        }
        Ok(out)
    }

    /// The grouping columns' names, in file order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Whether the file has a `species` column.
    pub fn has_species(&self) -> bool {
        self.species.is_some()
    }

    /// Whether the file has neither a species nor a grouping column.
    pub fn is_empty(&self) -> bool {
        self.species.is_none() && self.groups.is_empty()
    }

    /// A record's species (`None` when empty or absent) and grouping cells, trimmed.
    pub fn read(&self, record: &ByteRecord) -> (Option<String>, Vec<String>) {
        let text = |i: usize| {
            String::from_utf8_lossy(record.get(i).unwrap_or(b""))
                .trim()
                .to_owned()
        };
        let species = self.species.map(text).filter(|s| !s.is_empty());
        (species, self.groups.iter().map(|(i, _)| text(*i)).collect())
    }
}
