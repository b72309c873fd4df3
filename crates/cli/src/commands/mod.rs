//! The subcommands. Each returns a [`Status`] that becomes the exit code.

pub mod check;
pub mod decouple;
pub mod digitizations;
pub mod fit_figures;
pub mod grouping;
pub mod import;
pub mod kinematics;
pub mod measurement_error;
pub mod mechanisms;
pub mod model_output;
pub mod models;
pub mod repeatability;
pub mod run;
pub mod signal_output;
pub mod survey;
pub mod tables;
pub mod tree_sample;

use std::io;
use std::process::ExitCode;
use std::sync::Arc;

use linkage_core::mechanism::Mechanism;

use crate::cli::InputArgs;
use crate::diagnostics::Renderer;
use crate::validation::{self, PreparedSet};
use formats::{Failure, Severity};
use formats::{ReadOptions, SpecimenStream};

/// How a command went: decides the exit code (0 all ran, 1 some failed, 2 usage or file).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Status {
    /// Some specimen or set failed.
    pub failed: bool,
    /// Some file was unreadable or unparsable, or named an unknown mechanism.
    pub fatal: bool,
}

impl Status {
    /// Records a failure's severity.
    pub fn note(&mut self, f: &Failure) {
        match f.severity {
            Severity::Specimen => self.failed = true,
            Severity::Fatal => self.fatal = true,
        }
    }

    /// The exit code.
    pub fn code(self) -> u8 {
        if self.fatal {
            2
        } else if self.failed {
            1
        } else {
            0
        }
    }
}

impl From<Status> for ExitCode {
    fn from(s: Status) -> Self {
        ExitCode::from(s.code())
    }
}

/// Shared state of a command: the registry, the error renderer, the status.
pub struct Context {
    /// The mechanisms available: the registered ones and those declared for the run
    /// (`--linkage`).
    pub registry: &'static [&'static dyn Mechanism],
    /// The registered mechanisms alone.
    pub base: &'static [&'static dyn Mechanism],
    /// The linkage ids claimed in the run, by `--linkage` and by sets' own `[linkage]`
    /// tables: one id names one linkage.
    pub declarations: crate::registry::Declarations,
    /// Renders failures on stderr.
    pub renderer: Renderer,
    /// Exit status so far.
    pub status: Status,
    /// Failures met while loading inputs (writers that list errors take them).
    pub load_failures: Vec<Failure>,
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("status", &self.status)
            .finish_non_exhaustive()
    }
}

impl Context {
    /// A context over `registry`, rendering for the current stderr.
    pub fn new(registry: &'static [&'static dyn Mechanism]) -> Self {
        Self {
            registry,
            base: registry,
            declarations: crate::registry::Declarations::default(),
            renderer: Renderer::for_stderr(),
            status: Status::default(),
            load_failures: Vec::new(),
        }
    }

    /// Registers the linkages declared in `files` (`--linkage`) for the run. `Err` is a
    /// file-level failure (exit 2).
    pub fn register_linkages(&mut self, files: &[String]) -> Result<(), Failure> {
        let (registry, declarations) = crate::registry::with_linkages(self.base, files)?;
        self.registry = registry;
        self.declarations = declarations;
        Ok(())
    }

    /// Prints a failure and records it.
    pub fn fail(&mut self, f: &Failure) {
        self.renderer.eprint(f);
        self.status.note(f);
    }

    /// Reports an output error (exit 2). A closed pipe (`jawlink run … | head`) is neither
    /// reported nor an error: the reader had what it wanted, and the files are still written.
    pub fn output_error(&mut self, what: &str, e: &io::Error) {
        if e.kind() == io::ErrorKind::BrokenPipe {
            return;
        }
        say!("error: {what}: {e}");
        self.status.fatal = true;
    }

    /// Opens and prepares every input; failures are printed and the rest kept. A mapped
    /// input (`--map`, or a set's `[map]`) becomes one set per mapped mechanism.
    pub fn load(&mut self, args: &InputArgs) -> Vec<(PreparedSet, SpecimenStream)> {
        let opts = ReadOptions {
            mechanism: args.mechanism.clone(),
            species: args.species.clone(),
            units: args.units.clone(),
            tps: formats::tps::TpsOptions {
                negative_missing: args.negative_missing,
                names: args.id,
                ignore_scale: args.ignore_scale,
            },
            parameter_keys: Vec::new(),
            parameter_aliases: Vec::new(),
            input: None,
            table_rows: formats::parameter_table::TableRows::All,
        };
        let (map, input) = match args.map.as_deref().map(formats::read_map_file).transpose() {
            Ok(Some(file)) => (file.map.map(Arc::new), file.input.map(Arc::new)),
            Ok(None) => (None, None),
            Err(f) => {
                self.fail(&f);
                self.load_failures.push(f);
                return Vec::new();
            }
        };
        let opts = ReadOptions { input, ..opts };
        // Parameter tables (not under a landmark map): their headers and `mechanism` columns.
        let shapes: Vec<Option<formats::parameter_table::TableMechanisms>> = args
            .files
            .iter()
            .map(|path| {
                (map.is_none() && formats::Format::of(path) == Some(formats::Format::Csv))
                    .then(|| formats::parameter_table::mechanisms_of(path))
                    .filter(|shape| shape.table)
            })
            .collect();
        if let Some(id) = args.mechanism.as_deref() {
            let tables: Vec<(&str, &[String])> = args
                .files
                .iter()
                .zip(&shapes)
                .filter_map(|(path, shape)| {
                    let shape = shape.as_ref().filter(|s| s.mechanisms.is_none())?;
                    Some((path.as_str(), &shape.header[..]))
                })
                .collect();
            let declared: Vec<String> = opts
                .input
                .iter()
                .flat_map(|i| i.columns.iter().map(|(_, c)| c.value.clone()))
                .collect();
            if let Some(f) = tables::mismatched(self.registry, id, &tables, &declared) {
                self.fail(&f);
                self.load_failures.push(f);
                return Vec::new();
            }
        }
        let mut out = Vec::new();
        for (path, shape) in args.files.iter().zip(&shapes) {
            if let Some(shape) = shape.as_ref().filter(|s| s.mechanisms.is_some()) {
                self.load_table(path, shape, args, &opts, &mut out);
                continue;
            }
            let file_map = map
                .as_ref()
                .filter(|_| formats::Format::of(path) != Some(formats::Format::Toml));
            let first = match file_map {
                Some(m) => match mapped_ids(m, args.mechanism.as_deref()) {
                    Ok(ids) => ids.into_iter().next(),
                    Err(f) => {
                        self.fail(&f);
                        self.load_failures.push(f);
                        return Vec::new();
                    }
                },
                None => args.mechanism.clone(),
            };
            let (parameter_keys, parameter_aliases) = self.parameter_keys(first.as_deref());
            let read = ReadOptions {
                mechanism: first,
                parameter_keys,
                parameter_aliases,
                ..opts.clone()
            };
            let mut input = match formats::open(path, &read) {
                Ok(i) => i,
                Err(f) => {
                    self.fail(&f);
                    self.load_failures.push(f);
                    continue;
                }
            };
            for note in &input.notes {
                say!("note: {path}: {note}");
            }
            let (map, ids) = match (file_map, &input.header.map) {
                (Some(m), _) => (
                    Arc::clone(m),
                    mapped_ids(m, args.mechanism.as_deref()).unwrap_or_default(),
                ),
                (None, Some(m)) => (
                    Arc::clone(m),
                    m.mechanisms
                        .iter()
                        .map(|t| t.mechanism.value.clone())
                        .collect(),
                ),
                (None, None) => {
                    self.prepare(input, &args.params, &mut out);
                    continue;
                }
            };
            let embedded = file_map.is_none();
            // A landmark file's specimens serve every mechanism of its map: read it once
            // (a parameter table's rows depend on the mechanism's columns: re-read).
            let mut copies = if input.parameter_table || ids.len() < 2 {
                Vec::new()
            } else {
                // At most TEE_CAP specimens are held for the later mechanisms; past that a
                // mechanism reads the file again (the memory of a study, not of every row).
                let path = path.clone();
                let reopen = move || -> formats::SpecimenStream {
                    match formats::open(&path, &read) {
                        Ok(i) => i.specimens,
                        Err(f) => formats::SpecimenStream::serial(std::iter::once(Err(f))),
                    }
                };
                std::mem::replace(&mut input.specimens, formats::SpecimenStream::empty()).tee(
                    ids.len(),
                    TEE_CAP,
                    Box::new(reopen),
                )
            }
            .into_iter();
            let header = input.header.clone();
            let mut input = Some(input);
            for id in ids {
                let copy = copies.next();
                let mut input = match (input.take(), copy) {
                    (Some(mut i), Some(copy)) => {
                        i.specimens = copy;
                        i
                    }
                    (Some(i), None) => i,
                    (None, Some(copy)) => formats::Input {
                        header: header.clone(),
                        specimens: copy,
                        notes: Vec::new(),
                        parameter_table: false,
                    },
                    (None, None) => match formats::open(path, &{
                        let (parameter_keys, parameter_aliases) = self.parameter_keys(Some(&id));
                        ReadOptions {
                            mechanism: Some(id.clone()),
                            parameter_keys,
                            parameter_aliases,
                            ..opts.clone()
                        }
                    }) {
                        Ok(i) => i,
                        Err(f) => {
                            self.fail(&f);
                            self.load_failures.push(f);
                            break;
                        }
                    },
                };
                let loc = match map.mechanisms.iter().find(|t| t.mechanism.value == id) {
                    Some(t) if embedded => t.mechanism.loc.clone(),
                    _ => formats::set::Loc::Unknown,
                };
                input.header.mechanism = formats::set::At::new(id, loc);
                input.header.map = Some(Arc::clone(&map));
                self.prepare(input, &args.params, &mut out);
            }
        }
        out
    }

    /// Opens a parameter table with a `mechanism` column: with `--mechanism`, every row as
    /// that mechanism (a row naming another fails); without, once per mechanism the column
    /// names, each reading only its rows. Every reading knows the parameters of all the
    /// table's mechanisms, so that one mechanism's columns are not another's grouping
    /// columns (a row's cell of another mechanism's parameter fails that row).
    fn load_table(
        &mut self,
        path: &str,
        shape: &formats::parameter_table::TableMechanisms,
        args: &InputArgs,
        opts: &ReadOptions,
        out: &mut Vec<(PreparedSet, SpecimenStream)>,
    ) {
        use formats::parameter_table::TableRows;
        let named = match tables::column_ids(self.registry, path, shape) {
            Ok(ids) => ids,
            Err(f) => {
                self.fail(&f);
                self.load_failures.push(f);
                return;
            }
        };
        let runs: Vec<(String, TableRows)> = match &args.mechanism {
            Some(id) => vec![(id.clone(), TableRows::All)],
            None => named
                .iter()
                .enumerate()
                .map(|(i, id)| {
                    (
                        id.clone(),
                        TableRows::Only {
                            report_empty: i == 0,
                        },
                    )
                })
                .collect(),
        };
        if runs.is_empty() {
            let f = Failure::fatal(
                &formats::set::SourceFile::streamed(path),
                formats::set::Loc::Unknown,
                "the `mechanism` column is empty in every row",
            )
            .with_help(
                "write each row's mechanism id (`jawlink mechanisms`), or give --mechanism ID",
            );
            self.fail(&f);
            self.load_failures.push(f);
            return;
        }
        let mut keys: Vec<String> = Vec::new();
        for id in runs.iter().map(|(id, _)| id).chain(&named) {
            for k in self.parameter_keys(Some(id)).0 {
                if !keys.contains(&k) {
                    keys.push(k);
                }
            }
        }
        let ids: Vec<String> = runs.iter().map(|(id, _)| id.clone()).collect();
        for (id, rows) in runs {
            let (own, parameter_aliases) = self.parameter_keys(Some(&id));
            // A `--param` of another of the table's mechanisms is theirs, as for a map; one
            // that none of them has is still an error.
            let params: Vec<crate::params::Override> = args
                .params
                .iter()
                .filter(|o| {
                    own.contains(&o.key)
                        || !ids
                            .iter()
                            .any(|other| self.parameter_keys(Some(other)).0.contains(&o.key))
                })
                .cloned()
                .collect();
            let read = ReadOptions {
                mechanism: Some(id),
                parameter_keys: keys.clone(),
                parameter_aliases,
                table_rows: rows,
                ..opts.clone()
            };
            match formats::open(path, &read) {
                Ok(input) => {
                    for note in &input.notes {
                        say!("note: {path}: {note}");
                    }
                    self.prepare(input, &params, out);
                }
                Err(f) => {
                    self.fail(&f);
                    self.load_failures.push(f);
                    return;
                }
            }
        }
    }

    /// The parameter keys and aliases of mechanism `id` (the columns of a parameter table),
    /// and its (alias, key) pairs.
    fn parameter_keys(&self, id: Option<&str>) -> (Vec<String>, Vec<(String, String)>) {
        let Some(m) = id.and_then(|id| crate::registry::find(self.registry, id)) else {
            return (Vec::new(), Vec::new());
        };
        let keys = m
            .parameters()
            .iter()
            .map(|p| p.key.to_string())
            .chain(m.parameter_aliases().iter().map(|a| a.alias.to_string()))
            .collect();
        let aliases = m
            .parameter_aliases()
            .iter()
            .map(|a| (a.alias.to_string(), a.key.to_string()))
            .collect();
        (keys, aliases)
    }

    /// Prepares one opened input, or records why it cannot run.
    fn prepare(
        &mut self,
        input: formats::Input,
        params: &[crate::params::Override],
        out: &mut Vec<(PreparedSet, SpecimenStream)>,
    ) {
        match validation::prepare(self.registry, input.header, params)
            .and_then(|set| self.claim(&set).map(|()| set))
        {
            Ok(set) => out.push((set, input.specimens)),
            Err(f) => {
                self.fail(&f);
                self.load_failures.push(f);
            }
        }
    }
}

impl Context {
    /// Claims the id of a set's declared linkage (or of the registered generic four-bar it
    /// runs) for the run: a second, different linkage under one id is an error naming both,
    /// never pooled. A declaration without `id` runs as `four-bar`, with a warning.
    fn claim(&mut self, set: &PreparedSet) -> Result<(), Failure> {
        use crate::registry::{DECLARING_ID, MechanismRef, origin};
        let h = &set.header;
        let id = set.mechanism().id();
        let (table, loc) = match (&set.mechanism, &h.linkage) {
            (MechanismRef::Declared(_), Some(decl)) => (Some(&decl.value), decl.loc.clone()),
            (MechanismRef::Registered(_), _) if id == DECLARING_ID => {
                (None, formats::set::Loc::Unknown)
            }
            _ => return Ok(()),
        };
        let here = origin(&h.source, &loc);
        if let Some(t) = table {
            if !t.contains_key("id") {
                say!(
                    "warning: {here}: [linkage] has no `id`: it runs as `{DECLARING_ID}`, which every other linkage without an id shares; add `id = \"...\"` (docs/oral-hyoid.md)"
                );
            } else if crate::registry::find(self.base, id).is_some() {
                return Err(Failure::fatal(
                    &h.source,
                    loc,
                    format!(
                        "[linkage]: `{id}` is a registered mechanism's id: a declared linkage needs its own"
                    ),
                ));
            }
        }
        self.declarations.claim(id, &here, table).map_err(|msg| {
            Failure::fatal(&h.source, loc, msg)
                .with_help("give each declaration its own `id` in its [linkage] table")
        })
    }
}

/// The most specimens of a mapped landmark file held in memory for its later mechanisms
/// ([`formats::tee::tee_bounded`]): about 2 kB each at 25 landmarks, so some 250 MB; a study
/// of 100,000 photos is read once, a larger file once per mechanism.
const TEE_CAP: usize = 131_072;

/// The mechanisms of `--map` to run: all it names, or only `--mechanism` (which must be one
/// of them).
fn mapped_ids(map: &formats::set::LandmarkMap, only: Option<&str>) -> Result<Vec<String>, Failure> {
    let ids: Vec<String> = map
        .mechanisms
        .iter()
        .map(|t| t.mechanism.value.clone())
        .collect();
    match only {
        None => Ok(ids),
        Some(id) if ids.iter().any(|i| i == id) => Ok(vec![id.to_owned()]),
        Some(id) => Err(Failure::fatal(
            &map.source,
            formats::set::Loc::Unknown,
            format!("--mechanism `{id}` is not in the landmark map"),
        )
        .with_help(format!("the map names {}", ids.join(", ")))),
    }
}
