//! The registered mechanisms, one line each, and look-up by id; the linkages declared for
//! one run (`--linkage FILE`) join them ([`with_linkages`]).

use std::collections::BTreeMap;
use std::sync::Arc;

use formats::Failure;
use formats::linkage_file::LinkageDeclaration;
use formats::set::{Loc, SourceFile};
use linkage_core::mechanism::{Mechanism, ParamValue, SpecimenError};

/// Every mechanism `jawlink` can run, in the order `jawlink mechanisms` lists them.
pub static MECHANISMS: &[&dyn Mechanism] = &[
    &oral_hyoid::GenericFourBar,
    &oral_hyoid::ORAL_JAW,
    &oral_hyoid::OPERCULAR,
    &oral_hyoid::HYOID,
    &oral_hyoid::JawLever,
    &pharyngeal::PharyngealJaw,
];

/// A mechanism to run: a registered one, or one declared by a set's `[linkage]` table.
#[derive(Clone)]
pub enum MechanismRef {
    /// An entry of the registry.
    Registered(&'static dyn Mechanism),
    /// Built by [`Mechanism::declare`] for one set.
    Declared(Arc<dyn Mechanism>),
}

impl MechanismRef {
    /// The mechanism.
    pub fn get(&self) -> &dyn Mechanism {
        match self {
            Self::Registered(m) => *m,
            Self::Declared(m) => m.as_ref(),
        }
    }
}

impl std::fmt::Debug for MechanismRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MechanismRef({})", self.get().id())
    }
}

/// The mechanism registered as `id` in `registry`.
pub fn find(
    registry: &'static [&'static dyn Mechanism],
    id: &str,
) -> Option<&'static dyn Mechanism> {
    registry.iter().copied().find(|m| m.id() == id)
}

/// The registered ids, comma-separated (for error messages).
pub fn known_ids(registry: &[&dyn Mechanism]) -> String {
    if registry.is_empty() {
        return "(none registered)".into();
    }
    registry
        .iter()
        .map(|m| m.id())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The id of the mechanism that builds declared linkages (the generic four-bar, whose
/// [`Mechanism::declare`] takes a `[linkage]` table).
pub const DECLARING_ID: &str = oral_hyoid::GENERIC_ID;

/// A linkage id in use in a run, and what it stands for: a declaration table, or (`None`) the
/// registered mechanism of that id. One id names one linkage in a run: a second, different
/// declaration under it is an error naming both ([`Declarations::claim`]).
#[derive(Debug, Clone)]
pub struct DeclaredId {
    /// The id.
    pub id: String,
    /// Where it was declared (`file:line`), or the file that ran the registered mechanism.
    pub origin: String,
    /// The declaration; `None` for the registered mechanism of this id.
    pub table: Option<BTreeMap<String, ParamValue>>,
}

/// The ids claimed so far in a run ([`DeclaredId`]).
#[derive(Debug, Clone, Default)]
pub struct Declarations(Vec<DeclaredId>);

impl Declarations {
    /// Claims `id` for `table` (`None`: the registered mechanism) declared at `origin`. `Ok`
    /// when the id is new or already names the same declaration; `Err` is the message naming
    /// both origins.
    pub fn claim(
        &mut self,
        id: &str,
        origin: &str,
        table: Option<&BTreeMap<String, ParamValue>>,
    ) -> Result<(), String> {
        let Some(first) = self.0.iter().find(|d| d.id == id) else {
            self.0.push(DeclaredId {
                id: id.to_owned(),
                origin: origin.to_owned(),
                table: table.cloned(),
            });
            return Ok(());
        };
        let same = match (&first.table, table) {
            (Some(a), Some(b)) => without_id(a) == without_id(b),
            (None, None) => true,
            _ => false,
        };
        if same {
            return Ok(());
        }
        let what = |t: Option<&BTreeMap<String, ParamValue>>, at: &str| match t {
            Some(_) => format!("declared in {at}"),
            None => format!("the registered mechanism `{id}` (run by {at})"),
        };
        Err(format!(
            "linkage `{id}` names two different linkages in one run: {} and {}; their results would be pooled under one id",
            what(first.table.as_ref(), &first.origin),
            what(table, origin),
        ))
    }

    /// The declaration table of `id`, when `id` was declared (not registered).
    pub fn table(&self, id: &str) -> Option<&BTreeMap<String, ParamValue>> {
        self.0
            .iter()
            .find(|d| d.id == id)
            .and_then(|d| d.table.as_ref())
    }
}

/// A declaration without its `id` (a legacy table and an id-carrying copy of it that a run
/// names alike are the same linkage).
fn without_id(t: &BTreeMap<String, ParamValue>) -> BTreeMap<&str, &ParamValue> {
    t.iter()
        .filter(|(k, _)| k.as_str() != "id")
        .map(|(k, v)| (k.as_str(), v))
        .collect()
}

/// `file:line` of a location in a source file (the file alone when the line is unknown).
pub fn origin(source: &SourceFile, loc: &Loc) -> String {
    let line = match loc {
        Loc::Span(r) => source.line_col(r.start).map(|(l, _)| l),
        Loc::Line(l) => Some(*l),
        Loc::Unknown => None,
    };
    match line {
        Some(l) => format!("{}:{l}", source.name),
        None => source.name.clone(),
    }
}

/// `base` with every linkage declared in `files` (`--linkage`, in order) appended, and the
/// ids they claim. Each declaration is built by `base`'s [`DECLARING_ID`] entry; an id that
/// is a registered mechanism's, or declared twice differently, is an error naming the file
/// and line. The declared mechanisms live for the rest of the process (a run declares a
/// handful), so every command takes them as it takes registered ones.
pub fn with_linkages(
    base: &'static [&'static dyn Mechanism],
    files: &[String],
) -> Result<(&'static [&'static dyn Mechanism], Declarations), Failure> {
    let mut claimed = Declarations::default();
    if files.is_empty() {
        return Ok((base, claimed));
    }
    let mut declared: Vec<&'static dyn Mechanism> = Vec::new();
    for path in files {
        for d in formats::linkage_file::read(path)? {
            let fail = |loc: Loc, msg: String| Failure::fatal(&d.source, loc, msg);
            if find(base, &d.id.value).is_some() {
                return Err(fail(
                    d.id.loc.clone(),
                    format!(
                        "`{}` is a registered mechanism's id: a declared linkage needs its own",
                        d.id.value
                    ),
                )
                .with_help(format!("registered: {}", known_ids(base))));
            }
            let here = origin(&d.source, &d.id.loc);
            claimed
                .claim(&d.id.value, &here, Some(&d.table.value))
                .map_err(|msg| fail(d.id.loc.clone(), msg))?;
            if declared.iter().any(|m| m.id() == d.id.value) {
                continue;
            }
            declared.push(Box::leak(declare(base, &d)?));
        }
    }
    let all: Vec<&'static dyn Mechanism> = base.iter().copied().chain(declared).collect();
    Ok((Box::leak(all.into_boxed_slice()), claimed))
}

/// Builds one declaration with `base`'s declaring mechanism; an error points at the key it
/// names.
fn declare(
    base: &'static [&'static dyn Mechanism],
    d: &LinkageDeclaration,
) -> Result<Box<dyn Mechanism>, Failure> {
    let declarer = find(base, DECLARING_ID).ok_or_else(|| {
        Failure::fatal(
            &d.source,
            d.table.loc.clone(),
            format!("no registered mechanism declares linkages (`{DECLARING_ID}` is missing)"),
        )
    })?;
    match declarer.declare(&d.table.value) {
        Ok(Some(m)) => Ok(m),
        Ok(None) => Err(Failure::fatal(
            &d.source,
            d.table.loc.clone(),
            format!("mechanism `{DECLARING_ID}` does not take a declaration"),
        )),
        Err(e) => {
            let loc = match &e {
                SpecimenError::BadParameter { parameter, .. } => d.loc_of(parameter),
                _ => d.table.loc.clone(),
            };
            Err(Failure::fatal(
                &d.source,
                loc,
                format!("[[linkage]] `{}`: {e}", d.id.value),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique() {
        let mut ids: Vec<&str> = MECHANISMS.iter().map(|m| m.id()).collect();
        ids.sort_unstable();
        let n = ids.len();
        ids.dedup();
        assert_eq!(ids.len(), n);
    }

    fn table(pairs: &[(&str, &str)]) -> BTreeMap<String, ParamValue> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), ParamValue::Text(v.to_string())))
            .collect()
    }

    #[test]
    fn one_id_names_one_linkage() {
        let mut d = Declarations::default();
        let a = table(&[("id", "x"), ("opening", "counterclockwise")]);
        let b = table(&[("id", "x"), ("opening", "input_away_from_ground")]);
        d.claim("x", "a.toml:1", Some(&a)).unwrap();
        // The same declaration again (another file) is the same linkage.
        d.claim("x", "c.toml:4", Some(&a)).unwrap();
        let e = d.claim("x", "b.toml:7", Some(&b)).unwrap_err();
        assert!(e.contains("a.toml:1") && e.contains("b.toml:7"), "{e}");
        // A legacy declaration (no id) against the registered generic four-bar.
        d.claim("four-bar", "g.toml", None).unwrap();
        let legacy = table(&[("opening", "counterclockwise")]);
        let e = d.claim("four-bar", "u.toml:3", Some(&legacy)).unwrap_err();
        assert!(
            e.contains("registered mechanism `four-bar` (run by g.toml)"),
            "{e}"
        );
        assert!(d.table("x").is_some() && d.table("four-bar").is_none());
    }
}
