//! `jawlink run`: simulate every specimen; a table (or CSV, JSON) on stdout; with `--out`,
//! `summary.csv`, `steps.csv`, `results.json` and figures.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use linkage_core::report::Report;
use rayon::prelude::*;

use super::{Context, Status};
use crate::atomic::AtomicFile;
use crate::cli::OutputFormat;
use crate::cli::RunArgs;
use crate::naming::{UniqueNames, set_stems, slug};
use crate::pipeline;
use crate::validation::PreparedSet;
use formats::write::Outcome;
use formats::write::csv::{CsvKind, CsvSink};
use formats::write::json::JsonSink;
use formats::write::table::TableSink;
use formats::write::{Sink, WrittenSet};

/// Linkage drawings per set: at most this many specimens, spread evenly across the set's
/// groups (species and grouping columns), get one; the profiles summarize every specimen.
pub const FIGURE_SPECIMENS: usize = 50;

/// Reports kept for the figures of one set: every simulated specimen's (the profiles
/// summarize all of them; [`FIGURE_SPECIMENS`] of them get a linkage drawing).
#[derive(Debug)]
pub struct FigureSet {
    /// Set label.
    pub label: String,
    /// Index of the set in the loaded order.
    pub set: usize,
    /// The set's name stem in file names, unique within the run.
    pub stem: String,
    /// Every simulated specimen's id and report, in input order.
    pub reports: Vec<(String, Report)>,
    /// Each report's group: its species and grouping-column values.
    pub groups: Vec<String>,
}

/// The files of `--out DIR`.
struct OutDir {
    dir: PathBuf,
    /// `summary.csv`, `summary-long.csv`, one `summary-<mechanism>.csv` per mechanism when
    /// there are several, and `steps.csv` unless `--no-steps`.
    tables: Vec<CsvSink<AtomicFile>>,
    json: JsonSink<AtomicFile>,
    figures: Vec<FigureSet>,
    stems: Vec<String>,
    style: figures::FigureStyle,
    uncertainty: Option<formats::write::uncertainty::UncertaintyCsv<AtomicFile>>,
}

/// What `--out DIR` writes besides its tables.
struct OutOptions {
    /// The sets' name stems ([`set_stems`]).
    stems: Vec<String>,
    /// `steps.csv` and the JSON steps (not `--no-steps`).
    steps: bool,
    /// The figures' size and font.
    style: figures::FigureStyle,
    /// `uncertainty.csv` (with `--digitization-error`).
    uncertainty: bool,
}

impl OutDir {
    fn create(dir: &Path, sets: &[PreparedSet], opts: OutOptions) -> io::Result<Self> {
        let OutOptions {
            stems,
            steps,
            style,
            uncertainty,
        } = opts;
        std::fs::create_dir_all(dir)?;
        let table = |name: String, kind: CsvKind, only: Option<&str>| {
            CsvSink::new(AtomicFile::create(dir.join(name))?, kind, sets, only)
        };
        let mut tables = vec![
            table("summary.csv".into(), CsvKind::Summary, None)?,
            table("summary-long.csv".into(), CsvKind::Long, None)?,
        ];
        let mut mechanisms: Vec<&str> = sets.iter().map(|s| s.mechanism().id()).collect();
        mechanisms.sort_unstable();
        mechanisms.dedup();
        if mechanisms.len() > 1 {
            for m in mechanisms {
                let name = format!("summary-{}.csv", slug(m));
                tables.push(table(name, CsvKind::Summary, Some(m))?);
            }
        }
        if steps {
            tables.push(table("steps.csv".into(), CsvKind::Steps, None)?);
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            tables,
            json: JsonSink::new(AtomicFile::create(dir.join("results.json"))?, steps)?,
            figures: Vec::new(),
            stems,
            style,
            uncertainty: uncertainty
                .then(|| AtomicFile::create(dir.join("uncertainty.csv")))
                .transpose()?
                .map(|f| formats::write::uncertainty::UncertaintyCsv::new(f, sets))
                .transpose()?,
        })
    }

    fn commit(mut self, sets: &[PreparedSet]) -> io::Result<()> {
        for t in &mut self.tables {
            t.finish()?;
        }
        self.json.finish()?;
        for t in self.tables {
            t.into_inner().commit()?;
        }
        self.json.into_inner().commit()?;
        if let Some(mut u) = self.uncertainty {
            u.finish()?;
            u.into_inner().commit()?;
        }
        let dir = self.dir.join("figures");
        crate::commands::run::write_figures(&dir, sets, &self.figures, &self.style)
    }
}

impl Sink for OutDir {
    fn begin_set(&mut self, set: &dyn WrittenSet) -> io::Result<()> {
        let index = self.figures.len();
        self.figures.push(FigureSet {
            label: set.label().to_owned(),
            set: index,
            stem: self.stems.get(index).cloned().unwrap_or_default(),
            reports: Vec::new(),
            groups: Vec::new(),
        });
        for t in &mut self.tables {
            t.begin_set(set)?;
        }
        self.json.begin_set(set)
    }

    fn chunk(&mut self, set: &dyn WrittenSet, outcomes: &[Outcome]) -> io::Result<()> {
        if let Some(fig) = self.figures.last_mut() {
            for o in outcomes {
                if let Ok(r) = &o.result {
                    fig.reports.push((o.id.clone(), r.clone()));
                    let mut group = o.species(set).unwrap_or("").to_owned();
                    for g in &o.groups {
                        group.push('\u{1f}');
                        group.push_str(g);
                    }
                    fig.groups.push(group);
                }
            }
        }
        for t in &mut self.tables {
            t.chunk(set, outcomes)?;
        }
        if let Some(u) = self.uncertainty.as_mut() {
            u.chunk(set, outcomes)?;
        }
        self.json.chunk(set, outcomes)
    }

    fn set_failure(&mut self, failure: &formats::Failure) -> io::Result<()> {
        for t in &mut self.tables {
            t.set_failure(failure)?;
        }
        self.json.set_failure(failure)
    }

    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Writes the figures of `--out DIR` (profiles per set from all its specimens, a linkage
/// drawing for [`FIGURE_SPECIMENS`] of them spread across its groups), each under a name no
/// other figure of the run has.
pub fn write_figures(
    dir: &Path,
    sets: &[PreparedSet],
    figures: &[FigureSet],
    style: &figures::FigureStyle,
) -> io::Result<()> {
    if figures.iter().all(|f| f.reports.is_empty()) {
        return Ok(());
    }
    std::fs::create_dir_all(dir)?;
    let mut names = UniqueNames::default();
    for fig in figures {
        let Some(set) = sets.get(fig.set) else {
            continue;
        };
        let stem = &fig.stem;
        let units = set.header.units.as_deref().unwrap_or("");
        let reports: Vec<&Report> = fig.reports.iter().map(|(_, r)| r).collect();
        let species = set.header.species.as_deref();
        let drawn = figures::evenly_across_groups(&fig.groups, FIGURE_SPECIMENS);
        let landmarks = file_landmarks(set);
        // The figures are independent: drawn in parallel, then named and written in order.
        let (profiles, linkages) = rayon::join(
            || figures::profile_svgs(stem, species, set.mechanism(), &reports, units, style),
            || {
                drawn
                    .par_iter()
                    .filter_map(|&i| fig.reports.get(i))
                    .map(|(id, report)| {
                        let title = format!("specimen {id}, set {stem} ({})", set.mechanism().id());
                        let svg = figures::linkage_svg_mapped(
                            report,
                            (&title, species),
                            units,
                            style,
                            &landmarks,
                        );
                        (id, svg)
                    })
                    .collect::<Vec<_>>()
            },
        );
        for (name, svg) in profiles {
            let name = names.claim(name.trim_end_matches(".svg"), ".svg");
            crate::atomic::write(dir.join(name), svg.as_bytes())?;
        }
        for (id, svg) in linkages {
            if let Some(svg) = svg {
                let name = figures::file_slug(&format!("linkage-{stem}-{id}"), "linkage");
                let name = names.claim(&name, ".svg");
                crate::atomic::write(dir.join(name), svg.as_bytes())?;
            }
        }
    }
    Ok(())
}

/// The file's landmark of each mapped landmark of the set's mechanism (`(mechanism landmark,
/// file landmark)`, as the map writes them), for the linkage drawings; empty without a map.
pub fn file_landmarks(set: &PreparedSet) -> Vec<(String, String)> {
    let Some(map) = &set.header.map else {
        return Vec::new();
    };
    let id = set.mechanism().id();
    map.mechanisms
        .iter()
        .filter(|m| m.mechanism.value == id)
        .flat_map(|m| &m.entries)
        .map(|e| {
            let file = match &e.file.value {
                formats::set::FileLandmark::Number(n) => n.to_string(),
                formats::set::FileLandmark::Name(name) => name.clone(),
            };
            (e.landmark.value.clone(), file)
        })
        .collect()
}

/// The width of the terminal stdout writes to, `None` when it is not a terminal.
fn terminal_width() -> Option<usize> {
    console::Term::stdout()
        .size_checked()
        .map(|(_, cols)| usize::from(cols))
}

/// Runs `jawlink run`.
pub fn run(ctx: &mut Context, args: &RunArgs) -> Status {
    let propagation = match crate::uncertainty::Propagation::from_args(&args.error) {
        Ok(p) => p,
        Err(e) => {
            say!("error: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    let loaded = ctx.load(&args.input);
    let (mut sets, streams): (Vec<PreparedSet>, Vec<_>) = loaded.into_iter().unzip();
    if !args.keys.is_empty() {
        if let Some(unknown) = super::survey::unknown_key(&args.keys, sets.iter(), "--keys") {
            say!("error: {unknown}");
            ctx.status.fatal = true;
            return ctx.status;
        }
        for set in &mut sets {
            set.select_keys(&args.keys);
        }
    }
    let stdout = BufWriter::with_capacity(1 << 16, io::stdout().lock());
    let mut sink: Box<dyn Sink> = match args.format {
        OutputFormat::Table => match terminal_width() {
            Some(width) => Box::new(TableSink::for_terminal(stdout, width)),
            None => Box::new(TableSink::new(stdout)),
        },
        OutputFormat::Csv => match match propagation {
            Some(_) => CsvSink::with_uncertainty(stdout, &sets),
            None => CsvSink::new(stdout, CsvKind::Summary, &sets, None),
        } {
            Ok(s) => Box::new(s),
            Err(e) => {
                ctx.output_error("writing stdout", &e);
                return ctx.status;
            }
        },
        OutputFormat::Json => match JsonSink::new(stdout, !args.no_steps) {
            Ok(s) => Box::new(s),
            Err(e) => {
                ctx.output_error("writing stdout", &e);
                return ctx.status;
            }
        },
    };
    let stems = match args.out.as_ref().map(|_| set_stems(&sets)).transpose() {
        Ok(s) => s.unwrap_or_default(),
        Err(e) => {
            say!("error: --out: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    let mut out_dir = match args
        .out
        .as_deref()
        .map(|d| {
            let opts = OutOptions {
                stems,
                steps: !args.no_steps,
                style: args.figure.style(),
                uncertainty: propagation.is_some(),
            };
            OutDir::create(d, &sets, opts)
        })
        .transpose()
    {
        Ok(o) => o,
        Err(e) => {
            ctx.output_error("creating the output directory", &e);
            return ctx.status;
        }
    };
    for f in &ctx.load_failures {
        let _ = sink.set_failure(f);
        if let Some(o) = out_dir.as_mut() {
            let _ = o.set_failure(f);
        }
    }
    let bar = pipeline::progress(streams.iter());
    let mut stdout_ok = true;
    for (set, stream) in sets.iter().zip(streams) {
        stdout_ok = stdout_ok && sink.begin_set(set).is_ok();
        if let Some(o) = out_dir.as_mut() {
            if let Err(e) = o.begin_set(set) {
                ctx.output_error("writing the output directory", &e);
                return ctx.status;
            }
        }
        let extras = pipeline::Extras {
            errors: propagation.as_ref(),
            // Steps and drawings feed only the JSON steps and the figures of --out.
            summary_only: args.out.is_none()
                && (args.format != OutputFormat::Json || args.no_steps),
            ..pipeline::Extras::default()
        };
        let result = pipeline::process_with(set, stream, &bar, extras, |outcomes| {
            for o in outcomes {
                if let Err(f) = &o.result {
                    ctx.fail(f);
                }
            }
            crate::uncertainty::report_problems(ctx, set, outcomes);
            if stdout_ok {
                if let Err(e) = sink.chunk(set, outcomes) {
                    stdout_ok = false;
                    ctx.output_error("writing stdout", &e);
                }
            }
            match out_dir.as_mut() {
                Some(o) => o.chunk(set, outcomes),
                None => Ok(()),
            }
        });
        if let Err(e) = result {
            ctx.output_error("writing the output directory", &e);
            return ctx.status;
        }
    }
    bar.finish_and_clear();
    if stdout_ok {
        if let Err(e) = sink.finish() {
            ctx.output_error("writing stdout", &e);
        }
    }
    if let Some(o) = out_dir {
        if let Err(e) = o.commit(&sets) {
            ctx.output_error("writing the output directory", &e);
        }
    }
    let _ = io::stderr().flush();
    ctx.status
}
