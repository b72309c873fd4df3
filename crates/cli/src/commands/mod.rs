//! The subcommands. Each returns a [`Status`] that becomes the exit code.

pub mod check;
pub mod decouple;
pub mod digitizations;
pub mod import;
pub mod kinematics;
pub mod measurement_error;
pub mod mechanisms;
pub mod model_output;
pub mod repeatability;
pub mod run;
pub mod signal_output;
pub mod survey;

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
    /// The mechanisms available.
    pub registry: &'static [&'static dyn Mechanism],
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
            renderer: Renderer::for_stderr(),
            status: Status::default(),
            load_failures: Vec::new(),
        }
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
        let mut out = Vec::new();
        for path in &args.files {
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
            let input = match formats::open(
                path,
                &ReadOptions {
                    mechanism: first,
                    parameter_keys,
                    parameter_aliases,
                    ..opts.clone()
                },
            ) {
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
            let mut input = Some(input);
            for id in ids {
                let mut input = match input.take() {
                    Some(i) => i,
                    None => match formats::open(path, &{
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
        match validation::prepare(self.registry, input.header, params) {
            Ok(set) => out.push((set, input.specimens)),
            Err(f) => {
                self.fail(&f);
                self.load_failures.push(f);
            }
        }
    }
}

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
