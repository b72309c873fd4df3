//! `--digitization-error`, `--replicates`, `--seed`: Monte Carlo propagation of measurement
//! error through each specimen's mechanism (the statistics are `comparative::uncertainty`),
//! its JSON block, `uncertainty.csv` and its warnings. Method and formats:
//! `docs/uncertainty.md`.

use std::collections::BTreeMap;

use clap::Args;
use comparative::uncertainty::{
    ErrorModel, LengthSd, MonteCarlo, Propagated, SpecimenUncertainty, simulate_replicates,
    stream_in_set, summarize,
};
use linkage_core::mechanism::Specimen;
use linkage_core::report::Report;

use crate::commands::Context;
use crate::validation::{self, PreparedSet};
use formats::Failure;
use formats::set::Loc;
use formats::write::Outcome;

/// Default number of replicates.
pub const DEFAULT_REPLICATES: usize = 1000;

/// The options that switch error propagation on.
#[derive(Debug, Clone, Args)]
pub struct ErrorArgs {
    /// Digitization error: an SD in the coordinates' units for every landmark coordinate
    /// (and every link length given as a parameter), or a CSV table of SDs per landmark
    /// (columns `landmark,sd`, optional `mechanism`; `*` for the rest), such as the
    /// `digitization-error.csv` of `jawlink repeatability`.
    #[arg(long, value_name = "SD|FILE")]
    pub digitization_error: Option<String>,
    /// Perturbed re-simulations per specimen.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_REPLICATES, requires = "digitization_error")]
    pub replicates: usize,
    /// Seed of the random errors: the same seed gives the same results whatever the number
    /// of threads.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1,
        requires = "digitization_error"
    )]
    pub seed: u64,
    /// How the SD applies to link lengths given as parameters (calipers): `given`, the SD of
    /// the length itself; `landmarks`, the per-coordinate SD of its two end landmarks, so the
    /// length takes √2·SD (comparable with digitized photographs in one survey).
    #[arg(
        long,
        value_enum,
        value_name = "HOW",
        default_value_t = LengthSdArg::Given,
        requires = "digitization_error"
    )]
    pub length_sd: LengthSdArg,
}

/// `--length-sd`: how the digitization SD applies to caliper lengths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LengthSdArg {
    /// The SD is the length's own SD.
    Given,
    /// The SD is the per-coordinate SD of the length's end landmarks: the length takes √2·SD.
    Landmarks,
}

impl From<LengthSdArg> for LengthSd {
    fn from(a: LengthSdArg) -> Self {
        match a {
            LengthSdArg::Given => LengthSd::Given,
            LengthSdArg::Landmarks => LengthSd::FromLandmarks,
        }
    }
}

/// One row of a per-landmark SD table.
#[derive(Debug, Clone, PartialEq)]
struct SdRow {
    /// The mechanism it is for (`None`: every mechanism).
    mechanism: Option<String>,
    /// Landmark name or number, length parameter key, or `*`.
    key: String,
    sd: f64,
}

/// Where the SDs come from.
#[derive(Debug, Clone, PartialEq)]
enum Sds {
    /// One SD for everything.
    Isotropic(f64),
    /// A table.
    Table(Vec<SdRow>),
}

/// The error model and Monte Carlo settings of a command.
#[derive(Debug, Clone, PartialEq)]
pub struct Propagation {
    sds: Sds,
    /// How lengths take the SD.
    lengths: LengthSd,
    /// Replicates and seed.
    pub mc: MonteCarlo,
}

impl Propagation {
    /// The propagation the options ask for (`None` without `--digitization-error`), or an
    /// error message naming the table file and line.
    pub fn from_args(args: &ErrorArgs) -> Result<Option<Self>, String> {
        let Some(given) = &args.digitization_error else {
            return Ok(None);
        };
        if args.replicates == 0 {
            return Err("`--replicates` must be at least 1".into());
        }
        let sds = match given.trim().parse::<f64>() {
            Ok(sd) if sd.is_finite() && sd >= 0.0 => Sds::Isotropic(sd),
            Ok(sd) => {
                return Err(format!(
                    "`--digitization-error {sd}`: an SD must be a finite number ≥ 0"
                ));
            }
            Err(_) => Sds::Table(read_table(given)?),
        };
        Ok(Some(Self {
            sds,
            lengths: args.length_sd.into(),
            mc: MonteCarlo {
                replicates: args.replicates,
                seed: args.seed,
            },
        }))
    }

    /// The error model for the specimens of `set`: table rows for its mechanism (or for
    /// every mechanism), landmark numbers resolved to names.
    pub fn model_for(&self, set: &PreparedSet) -> ErrorModel {
        match &self.sds {
            Sds::Isotropic(sd) => ErrorModel {
                default_sd: Some(*sd),
                by_name: BTreeMap::new(),
                lengths: self.lengths,
            },
            Sds::Table(rows) => {
                let m = set.mechanism();
                let mut model = ErrorModel::default().with_lengths(self.lengths);
                for r in rows {
                    if r.mechanism.as_deref().is_some_and(|id| id != m.id()) {
                        continue;
                    }
                    if r.key == "*" {
                        model.default_sd = Some(r.sd);
                    } else {
                        let name = validation::resolve_landmark(m, &r.key)
                            .unwrap_or_else(|| r.key.clone());
                        model.by_name.insert(name, r.sd);
                    }
                }
                model
            }
        }
    }

    /// Propagates the error of one specimen of `set` (its unperturbed `report` is the
    /// estimate). The random stream is [`stream_in_set`] of the set's label (its path as
    /// given), the id and, for a repeated digitization, the replicate label: ids repeat
    /// between files.
    pub fn propagate(
        &self,
        set: &PreparedSet,
        specimen: &Specimen,
        replicate: Option<&str>,
        report: &Report,
    ) -> Propagated {
        let stream = stream_in_set(set.label(), &specimen.id, replicate);
        let model = self.model_for(set);
        // Replicates compute only the keys the set reports (`--keys`).
        let estimate = Report {
            summary: report
                .summary
                .iter()
                .filter(|(k, _)| set.reports(k))
                .cloned()
                .collect(),
            labels: report.labels.clone(),
            ..Report::default()
        };
        let reps = simulate_replicates(
            set.mechanism(),
            specimen,
            &estimate,
            &model,
            self.mc,
            stream,
        )
        .map_err(|e| e.to_string())?;
        Ok(summarize(&reps, &estimate, self.mc, stream))
    }
}

/// Reads a per-landmark SD table: CSV with columns `landmark` and `sd` (any order; an
/// optional `mechanism`; other columns ignored), `#` comments.
fn read_table(path: &str) -> Result<Vec<SdRow>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        format!("`--digitization-error {path}`: not a number, and the file cannot be read: {e}")
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| format!("{path}:1: unreadable CSV: {e}"))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h.eq_ignore_ascii_case(name));
    let (Some(landmark), Some(sd)) = (col("landmark"), col("sd")) else {
        return Err(format!(
            "{path}:1: a digitization-error table needs the columns `landmark` and `sd`"
        ));
    };
    let mechanism = col("mechanism");
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| format!("{path}: unreadable CSV: {e}"))?;
        let line = record.position().map_or(0, |p| p.line());
        let key = record.get(landmark).unwrap_or("").to_owned();
        if key.is_empty() {
            return Err(format!("{path}:{line}: empty `landmark` cell"));
        }
        let cell = record.get(sd).unwrap_or("");
        let value: f64 = cell
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                format!("{path}:{line}: landmark `{key}`: sd `{cell}` is not a finite number ≥ 0")
            })?;
        rows.push(SdRow {
            mechanism: mechanism
                .and_then(|i| record.get(i))
                .filter(|m| !m.is_empty())
                .map(str::to_owned),
            key,
            sd: value,
        });
    }
    if rows.is_empty() {
        return Err(format!("{path}: the digitization-error table has no rows"));
    }
    Ok(rows)
}

/// Reports on stderr what went wrong with the propagation of `outcomes`: a specimen whose
/// error could not be propagated fails (exit 1); one whose replicates partly failed gets a
/// warning naming the reasons (near a limit position: its intervals describe only the
/// replicates that assembled).
pub fn report_problems(ctx: &mut Context, set: &PreparedSet, outcomes: &[Outcome]) {
    for o in outcomes {
        match o.uncertainty.as_deref() {
            Some(Err(e)) => {
                let f = Failure::new(
                    &set.header.source,
                    Loc::Unknown,
                    format!("digitization error: {e}"),
                )
                .for_specimen(&o.id);
                ctx.fail(&f);
            }
            Some(Ok(u)) if u.n_failed > 0 => say!("{}", warning(set.label(), &o.id, u)),
            _ => {}
        }
    }
}

/// The warning for a specimen some of whose replicates failed.
pub fn warning(set: &str, id: &str, u: &SpecimenUncertainty) -> String {
    let reasons: Vec<String> = u
        .failures
        .iter()
        .map(|f| format!("{}: {}", f.reason, f.count))
        .collect();
    let near = if u.near_limit_position() {
        "; the specimen is close to a limit position"
    } else {
        ""
    };
    format!(
        "warning: {set}: specimen `{id}`: {} of {} replicates failed ({}){near}; its intervals come from the {} that ran",
        u.n_failed,
        u.replicates,
        reasons.join(", "),
        u.replicates - u.n_failed
    )
}
