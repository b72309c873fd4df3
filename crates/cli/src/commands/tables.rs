//! Parameter tables of several mechanisms in one run: a table's `mechanism` column (each row
//! run with its own mechanism) and the check that `--mechanism` fits the tables it is given
//! (`docs/specimen-sets.md#parameter-tables-caliper-csv`).

use linkage_core::mechanism::Mechanism;

use formats::Failure;
use formats::parameter_table::TableMechanisms;
use formats::set::{Loc, SourceFile};

/// The registered (or declared) mechanism ids the `mechanism` column of `path` names, in
/// first-seen order; `Err` (exit 2) names the line of an id that is no mechanism.
pub fn column_ids(
    registry: &[&dyn Mechanism],
    path: &str,
    shape: &TableMechanisms,
) -> Result<Vec<String>, Failure> {
    let Some(named) = &shape.mechanisms else {
        return Ok(Vec::new());
    };
    let source = SourceFile::streamed(path);
    named
        .iter()
        .map(|id| {
            match registry
                .iter()
                .find(|m| m.id().eq_ignore_ascii_case(&id.value))
            {
                Some(m) => Ok(m.id().to_owned()),
                None => {
                    let ids: Vec<&str> = registry.iter().map(|m| m.id()).collect();
                    Err(Failure::fatal(
                        &source,
                        id.loc.clone(),
                        format!(
                            "the `mechanism` column names `{}`, which is not a mechanism",
                            id.value
                        ),
                    )
                    .with_help(formats::error::suggest(
                        &id.value,
                        "mechanism",
                        &ids,
                    )))
                }
            }
        })
        .collect()
}

/// The names a mechanism's parameters are given by (keys and anatomical names), lower case.
fn parameter_names(m: &dyn Mechanism) -> Vec<String> {
    m.parameters()
        .iter()
        .map(|p| p.key.to_ascii_lowercase())
        .chain(
            m.parameter_aliases()
                .iter()
                .map(|a| a.alias.to_ascii_lowercase()),
        )
        .collect()
}

/// The columns of `header` that are parameters of `m` by key or anatomical name (any case).
fn columns_of<'h>(m: &dyn Mechanism, header: &'h [String]) -> Vec<&'h str> {
    let names = parameter_names(m);
    header
        .iter()
        .filter(|h| names.contains(&h.trim().to_ascii_lowercase()))
        .map(String::as_str)
        .collect()
}

/// The error for `--mechanism ID` given parameter tables (without a `mechanism` column) of
/// which some are another mechanism's by their columns: more of their columns are another
/// mechanism's parameters than `ID`'s. It says which mechanism each table was read as and
/// what to do. `tables` are (path, header) of the run's parameter tables; `declared` are the
/// columns an `[input.columns]` table declares (read as `ID`'s).
pub fn mismatched(
    registry: &[&dyn Mechanism],
    id: &str,
    tables: &[(&str, &[String])],
    declared: &[String],
) -> Option<Failure> {
    let given = registry.iter().find(|m| m.id() == id)?;
    let mut lines = Vec::new();
    let mut wrong: Vec<(&str, &str)> = Vec::new();
    for (path, header) in tables {
        let header: Vec<String> = header
            .iter()
            .filter(|h| !declared.iter().any(|d| d.eq_ignore_ascii_case(h)))
            .cloned()
            .collect();
        let mine = columns_of(*given, &header);
        let own = mine.len();
        let best = registry
            .iter()
            .filter(|m| m.id() != id)
            .map(|m| (m, columns_of(*m, &header)))
            .filter(|(_, c)| c.len() > own)
            .max_by_key(|(_, c)| c.len());
        match best {
            None => lines.push(format!(
                "  {path}: read as `{id}` ({own} of its columns are `{id}` parameters)"
            )),
            Some((m, columns)) => {
                let theirs: Vec<String> = columns
                    .iter()
                    .filter(|c| !mine.contains(c))
                    .map(|c| format!("`{c}`"))
                    .collect();
                lines.push(format!(
                    "  {path}: read as `{id}`, but its columns {} are parameters of `{}`, not `{id}`",
                    theirs.join(", "),
                    m.id()
                ));
                wrong.push((path, m.id()));
            }
        }
    }
    let (first, _) = wrong.first()?;
    let separately: Vec<String> = wrong
        .iter()
        .map(|(p, m)| format!("{p} with `-m {m}`"))
        .collect();
    Some(
        Failure::fatal(
            &SourceFile::streamed(*first),
            Loc::Unknown,
            format!(
                "--mechanism `{id}` reads every parameter table as `{id}`, and not every table is `{id}`'s:\n{}",
                lines.join("\n")
            ),
        )
        .with_help(format!(
            "add a `mechanism` column to the tables (each row's mechanism id) and leave out --mechanism, or run the tables separately, each with its own mechanism ({})",
            separately.join(", ")
        )),
    )
}
