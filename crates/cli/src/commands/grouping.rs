//! Grouping specimens by any column of their inputs (`--by COLUMN`, repeatable; species by
//! default), shared by `survey` (and its `--digitization-error` tables) and `repeatability`:
//! where each column is in a set, a specimen's values of them, and the error for a column
//! a set lacks.

use crate::validation::PreparedSet;
use formats::write::Outcome;

/// Species label used when a set names none.
pub const NO_SPECIES: &str = "(species not given)";

/// Joins the values of several `--by` columns into one group label (`Lake A / female`).
pub const GROUP_SEPARATOR: &str = " / ";

/// How `--by` finds a group's values in a set: species, or a grouping column's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByColumn {
    /// The specimen's species ([`species_of`]).
    Species,
    /// The grouping column at this index of the set's `group_columns`.
    Group(usize),
}

/// The `--by` columns as one set resolves them: where each is, and its name there.
pub type ByColumns = Vec<(ByColumn, String)>;

/// Each `--by` column of `set` (case-insensitive), with its name as the set writes it; `Err`
/// names the first column the set lacks and the columns it has.
pub fn by_columns(set: &PreparedSet, by: &[String]) -> Result<ByColumns, String> {
    by.iter()
        .map(|want| {
            if want.eq_ignore_ascii_case("species") {
                return Ok((ByColumn::Species, "species".to_owned()));
            }
            let columns = &set.header.group_columns;
            match columns.iter().position(|c| c.eq_ignore_ascii_case(want)) {
                Some(i) => Ok((ByColumn::Group(i), columns[i].clone())),
                None => Err(format!(
                    "`--by {want}`: {} has no column `{want}` (its grouping columns: {})",
                    set.label(),
                    if columns.is_empty() {
                        "none, only species".to_owned()
                    } else {
                        format!("{}, and species", columns.join(", "))
                    }
                )),
            }
        })
        .collect()
}

/// The names of the `--by` columns as the first set writes them, once every set has been
/// checked to have every one (`Err`: [`by_columns`]' message for the first set lacking one).
/// Empty without `--by`.
pub fn column_names<'a>(
    sets: impl IntoIterator<Item = &'a PreparedSet>,
    by: &[String],
) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    for set in sets {
        let b = by_columns(set, by)?;
        if names.is_empty() {
            names = b.into_iter().map(|(_, n)| n).collect();
        }
    }
    Ok(names)
}

/// A specimen's values of the `--by` columns (an empty cell is `(no <column>)`), from its
/// own species (else its set's) and its grouping cells.
pub fn values_of(
    set: &PreparedSet,
    species: Option<&str>,
    groups: &[String],
    by: &[(ByColumn, String)],
) -> Vec<String> {
    by.iter()
        .map(|(c, name)| match c {
            ByColumn::Species => species_name(set, species),
            ByColumn::Group(i) => match groups.get(*i).map(|v| v.trim()) {
                Some(v) if !v.is_empty() => v.to_owned(),
                _ => format!("(no {name})"),
            },
        })
        .collect()
}

/// A specimen's values of the `--by` columns ([`values_of`] of its outcome).
pub fn group_of(set: &PreparedSet, outcome: &Outcome, by: &[(ByColumn, String)]) -> Vec<String> {
    values_of(set, outcome.species.as_deref(), &outcome.groups, by)
}

/// A specimen's species (its own, else its set's), trimmed, or [`NO_SPECIES`].
pub fn species_of(set: &PreparedSet, outcome: &Outcome) -> String {
    species_name(set, outcome.species.as_deref())
}

/// The species of a specimen whose own is `own` (else its set's), trimmed, or
/// [`NO_SPECIES`].
pub fn species_name(set: &PreparedSet, own: Option<&str>) -> String {
    own.or(set.header.species.as_deref())
        .map_or(NO_SPECIES, str::trim)
        .to_owned()
}

/// The `--by` columns of the sets met in turn, resolved again only when a set's grouping
/// columns differ from the last one's.
#[derive(Debug, Default)]
pub struct Resolver {
    last: Option<(Vec<String>, ByColumns)>,
}

impl Resolver {
    /// A specimen's group values in `set`: its `by` columns' values, else (no `--by`) its
    /// species alone.
    pub fn values(
        &mut self,
        set: &PreparedSet,
        by: &[String],
        species: Option<&str>,
        groups: &[String],
    ) -> Vec<String> {
        let columns = &set.header.group_columns;
        if self.last.as_ref().is_none_or(|(c, _)| c != columns) {
            let b = by_columns(set, by).unwrap_or_default();
            self.last = Some((columns.clone(), b));
        }
        match self.last.as_ref() {
            Some((_, b)) if !b.is_empty() => values_of(set, species, groups, b),
            _ => vec![species_name(set, species)],
        }
    }
}
