//! `jawlink repeatability`: repeatability R, ME % and within-specimen SD of every summary key,
//! and the digitization SD of every landmark, from specimens digitized more than once (the
//! statistics are `comparative::repeatability`; docs/uncertainty.md).
//!
//! Digitizations of one specimen are the inputs' specimens with the same mechanism, species,
//! file and id: rows with a `replicate` column in a landmark CSV, repeated `ID=` lines in a
//! tpsDig file, or ids split by `--replicate-pattern`. Ids are per file (every bundled set
//! numbers its fish 1, 2, 3), so the same id in two files is two fish unless
//! `--files-are-sessions` says the files are digitizing sessions of the same fish. R is
//! reported pooled and, where there are several groups, per group: per species, or per
//! value of the `--by` columns (lake, site), grouped as `survey --by` groups
//! ([`super::grouping`]).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::PathBuf;

use clap::Args;
use comparative::repeatability::{self, Anova, KeyRepeatability, LandmarkSd};
use linkage_core::geometry::Point;
use linkage_core::mechanism::QuantityAlias;
use linkage_core::report::Report;
use rayon::prelude::*;
use regex::Regex;
use serde_json::json;

use super::grouping::{self, GROUP_SEPARATOR};
use super::{Context, Status};
use crate::cli::InputArgs;
use crate::cli::OutputFormat;
use crate::validation;
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// `jawlink repeatability`.
#[derive(Debug, Args)]
pub struct RepeatabilityArgs {
    /// Inputs: every digitization of every specimen.
    #[command(flatten)]
    pub input: InputArgs,
    /// Format of stdout.
    #[arg(long, short, value_enum, default_value_t = OutputFormat::Table)]
    pub format: OutputFormat,
    /// Also write repeatability.csv and digitization-error.csv (usable as
    /// `--digitization-error`) into this directory.
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// A regular expression with the named groups `specimen` and `replicate` that splits
    /// specimen ids (`^(?P<specimen>.+)_r(?P<replicate>[0-9]+)$` reads `fish3_r2` as
    /// replicate 2 of `fish3`); ids it does not match are kept whole.
    #[arg(long, value_name = "REGEX")]
    pub replicate_pattern: Option<String>,
    /// The input files are digitizing sessions of the same specimens: the same species and
    /// id in several files is one specimen (by default ids are per file).
    #[arg(long)]
    pub files_are_sessions: bool,
    /// Report R per value of this column of the inputs instead of per species (repeatable:
    /// lake, site, population; `species` is one of them), as `survey --by`. Outputs name
    /// the group by the column's own name.
    #[arg(long = "by", value_name = "COLUMN")]
    pub by: Vec<String>,
}

/// One digitization of a specimen: its coordinates, and its report when it ran. A
/// digitization whose linkage fails to assemble still measures its landmarks: coordinates do
/// not depend on the mechanism, so it counts in the per-landmark SD.
#[derive(Debug)]
struct Digitization {
    landmarks: BTreeMap<String, Point>,
    report: Option<Report>,
    /// Its values of the grouping columns (`--by`, else its species).
    group: Vec<String>,
}

/// Which specimen a digitization is of: ids are unique only within a species and a file.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct SpecimenKey {
    /// Species (the specimen's, else its set's, else [`grouping::NO_SPECIES`]).
    species: String,
    /// The file, unless the files are sessions of the same specimens.
    file: Option<String>,
    /// Specimen id (after `--replicate-pattern`).
    id: String,
}

/// One mechanism's specimens (key and digitizations), in first-seen order.
type Specimens = Vec<(SpecimenKey, Vec<Digitization>)>;

/// The repeatability of a group of specimens (a mechanism's, or one group's of them).
#[derive(Debug)]
pub struct GroupRepeatability {
    /// Specimens (with at least one digitization that ran).
    pub specimens: usize,
    /// Specimens with at least two digitizations that ran.
    pub replicated: usize,
    /// Per summary key.
    pub keys: Vec<KeyRepeatability>,
}

impl GroupRepeatability {
    /// The group's repeatability per key; a headline alias (`kt`) is left out, its key
    /// (`opercular_kt`) standing for both ([`MechanismRepeatability::aliases`]).
    fn of<'a>(
        specimens: impl Iterator<Item = &'a (SpecimenKey, Vec<Digitization>)>,
        aliases: &[QuantityAlias],
    ) -> Self {
        let reports: Vec<Vec<&Report>> = specimens
            .map(|(_, ds)| {
                ds.iter()
                    .filter_map(|d| d.report.as_ref())
                    .collect::<Vec<_>>()
            })
            .filter(|r| !r.is_empty())
            .collect();
        Self {
            specimens: reports.len(),
            replicated: reports.iter().filter(|r| r.len() >= 2).count(),
            keys: {
                let mut keys = repeatability::by_key(&reports);
                keys.retain(|k| !aliases.iter().any(|a| a.alias == k.key));
                keys
            },
        }
    }
}

/// `key` as tables show it: `opercular_kt (kt)` when a headline alias repeats it.
fn key_label(aliases: &[QuantityAlias], key: &str) -> String {
    match alias_of(aliases, key) {
        Some(a) => format!("{key} ({a})"),
        None => key.to_owned(),
    }
}

/// The headline alias that repeats `key`, if any.
fn alias_of<'a>(aliases: &'a [QuantityAlias], key: &str) -> Option<&'a str> {
    aliases
        .iter()
        .find(|a| a.key == key)
        .map(|a| a.alias.as_ref())
}

/// The repeatability of one mechanism's specimens.
#[derive(Debug)]
pub struct MechanismRepeatability {
    /// Mechanism id.
    pub mechanism: String,
    /// Every specimen of the mechanism, all groups pooled: its among-specimen variance
    /// includes the differences between groups.
    pub pooled: GroupRepeatability,
    /// Per group (species, or the `--by` columns' values; label order), when the
    /// specimens are of two groups or more. A specimen is in the group of its first
    /// digitization.
    pub groups: Vec<(Vec<String>, GroupRepeatability)>,
    /// Per landmark, pooled over every specimen.
    pub landmarks: Vec<LandmarkSd>,
    /// The mechanism's headline aliases: each is one quantity with its key, shown under the
    /// key with the alias noted.
    pub aliases: Vec<QuantityAlias>,
}

/// Splits `id` into specimen and replicate with `pattern`, when it matches.
fn split_id(pattern: Option<&Regex>, id: &str) -> String {
    pattern
        .and_then(|re| re.captures(id))
        .and_then(|c| c.name("specimen"))
        .map_or_else(|| id.to_owned(), |m| m.as_str().to_owned())
}

/// Runs `jawlink repeatability`.
pub fn run(ctx: &mut Context, args: &RepeatabilityArgs) -> Status {
    let pattern = match args
        .replicate_pattern
        .as_deref()
        .map(Regex::new)
        .transpose()
    {
        Ok(Some(re))
            if !re.capture_names().any(|n| n == Some("specimen"))
                || !re.capture_names().any(|n| n == Some("replicate")) =>
        {
            say!(
                "error: `--replicate-pattern`: needs the named groups (?P<specimen>...) and (?P<replicate>...)"
            );
            ctx.status.fatal = true;
            return ctx.status;
        }
        Ok(p) => p,
        Err(e) => {
            say!("error: `--replicate-pattern`: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    let loaded = ctx.load(&args.input);
    // Every set must have every `--by` column; the first file's spelling names it.
    let columns = match grouping::column_names(loaded.iter().map(|(set, _)| set), &args.by) {
        Ok(names) if names.is_empty() => vec!["species".to_owned()],
        Ok(names) => names,
        Err(e) => {
            say!("error: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    // mechanism -> specimen -> digitizations, both in first-seen order.
    let mut groups: Vec<(String, Specimens)> = Vec::new();
    let mut aliases: BTreeMap<String, Vec<QuantityAlias>> = BTreeMap::new();
    for (set, stream) in loaded {
        aliases
            .entry(set.mechanism().id().to_owned())
            .or_insert_with(|| set.mechanism().summary_aliases().to_vec());
        let file = (!args.files_are_sessions).then(|| set.header.source.name.clone());
        let by = grouping::by_columns(&set, &args.by).unwrap_or_default();
        let raws: Vec<_> = stream.collect();
        let results: Vec<_> = raws
            .into_par_iter()
            .map(|raw| {
                let raw = raw?;
                let s = validation::specimen(&set, &raw)?;
                // A digitization that fails to simulate is reported, and its coordinates
                // still count.
                let (report, failure) = match set.mechanism().simulate(&s) {
                    Ok(r) => (Some(r), None),
                    Err(e) => (
                        None,
                        Some(
                            formats::Failure::new(
                                &set.header.source,
                                raw.loc.clone(),
                                e.to_string(),
                            )
                            .for_specimen(&raw.id),
                        ),
                    ),
                };
                let id = match raw.replicate {
                    Some(_) => raw.id.clone(),
                    None => split_id(pattern.as_ref(), &raw.id),
                };
                let species = grouping::species_name(&set, raw.species.as_deref());
                let group = if by.is_empty() {
                    vec![species.clone()]
                } else {
                    grouping::values_of(&set, raw.species.as_deref(), &raw.groups, &by)
                };
                let specimen = SpecimenKey {
                    species,
                    file: file.clone(),
                    id,
                };
                Ok((
                    specimen,
                    Digitization {
                        landmarks: s.landmarks,
                        report,
                        group,
                    },
                    failure,
                ))
            })
            .collect();
        let mechanism = set.mechanism().id().to_owned();
        let g = match groups.iter().position(|(m, _)| *m == mechanism) {
            Some(i) => &mut groups[i].1,
            None => {
                groups.push((mechanism, Vec::new()));
                &mut groups.last_mut().expect("just pushed").1
            }
        };
        for r in results {
            match r {
                Ok((id, d, failure)) => {
                    if let Some(f) = failure {
                        ctx.fail(&f);
                    }
                    match g.iter_mut().find(|(s, _)| *s == id) {
                        Some((_, list)) => list.push(d),
                        None => g.push((id, vec![d])),
                    }
                }
                Err(f) => ctx.fail(&f),
            }
        }
    }
    let results: Vec<MechanismRepeatability> = groups
        .iter()
        .map(|(mechanism, specimens)| {
            let aliases = aliases.get(mechanism).cloned().unwrap_or_default();
            let coordinates: Vec<Vec<BTreeMap<String, Point>>> = specimens
                .iter()
                .map(|(_, ds)| ds.iter().map(|d| d.landmarks.clone()).collect())
                .collect();
            // A specimen is in its first digitization's group.
            let group_of = |ds: &[Digitization]| ds.first().map(|d| d.group.clone());
            let mut labels: Vec<Vec<String>> = specimens
                .iter()
                .filter_map(|(_, ds)| group_of(ds))
                .collect();
            labels.sort_unstable();
            labels.dedup();
            let groups = if labels.len() < 2 {
                Vec::new()
            } else {
                labels
                    .into_iter()
                    .map(|label| {
                        let of = specimens
                            .iter()
                            .filter(|(_, ds)| group_of(ds).as_ref() == Some(&label));
                        let g = GroupRepeatability::of(of, &aliases);
                        (label, g)
                    })
                    .collect()
            };
            MechanismRepeatability {
                mechanism: mechanism.clone(),
                pooled: GroupRepeatability::of(specimens.iter(), &aliases),
                groups,
                landmarks: repeatability::landmark_sd(&coordinates),
                aliases,
            }
        })
        .collect();
    warn_split_groups(&groups, &columns);
    let recurring = ids_in_several_files(&groups);
    if !recurring.is_empty() {
        let shown: Vec<&str> = recurring.iter().take(5).map(String::as_str).collect();
        say!(
            "note: {} specimen id(s) recur in several files ({}{}): read as different specimens, since ids are per file; give --files-are-sessions if the files are digitizing sessions of the same specimens",
            recurring.len(),
            shown.join(", "),
            if recurring.len() > shown.len() {
                ", …"
            } else {
                ""
            }
        );
    }
    if results.iter().all(|r| r.pooled.replicated == 0) {
        say!(
            "error: no specimen was digitized twice: give a `replicate` column (CSV), repeated IDs (tpsDig), `--replicate-pattern`, or `--files-are-sessions` for the same ids in several files"
        );
        ctx.status.failed = true;
    }
    let text = match args.format {
        OutputFormat::Table => table(&results, &columns).into_bytes(),
        OutputFormat::Csv => keys_csv(&results, &columns),
        OutputFormat::Json => {
            let mut t = serde_json::to_vec_pretty(&to_json(&results, &columns)).unwrap_or_default();
            t.push(b'\n');
            t
        }
    };
    if let Err(e) = io::stdout().lock().write_all(&text) {
        ctx.output_error("writing stdout", &e);
    }
    if let Some(dir) = &args.out {
        let written = std::fs::create_dir_all(dir)
            .and_then(|()| {
                crate::atomic::write(dir.join("repeatability.csv"), &keys_csv(&results, &columns))
            })
            .and_then(|()| {
                crate::atomic::write(dir.join("digitization-error.csv"), &landmarks_csv(&results))
            });
        if let Err(e) = written {
            ctx.output_error("writing the output directory", &e);
        }
    }
    ctx.status
}

/// Warns (once, with the first few) where a specimen's digitizations differ in a `--by`
/// column: each specimen is in its first digitization's group.
fn warn_split_groups(groups: &[(String, Specimens)], columns: &[String]) {
    let split: Vec<String> = groups
        .iter()
        .flat_map(|(mechanism, specimens)| {
            specimens.iter().filter_map(move |(k, ds)| {
                let first = &ds.first()?.group;
                let other = ds.iter().map(|d| &d.group).find(|g| *g != first)?;
                Some(format!(
                    "{mechanism} `{}` ({} and {})",
                    k.id,
                    first.join(GROUP_SEPARATOR),
                    other.join(GROUP_SEPARATOR)
                ))
            })
        })
        .collect();
    if split.is_empty() {
        return;
    }
    let shown: Vec<&str> = split.iter().take(5).map(String::as_str).collect();
    say!(
        "warning: {} specimen(s) have digitizations that differ in {}: {}{}; each is grouped by its first digitization",
        split.len(),
        columns.join(GROUP_SEPARATOR),
        shown.join(", "),
        if split.len() > shown.len() {
            ", …"
        } else {
            ""
        }
    );
}

/// `mechanism: species id` of the specimens whose species and id recur in several files
/// (read apart, as ids are per file), in first-seen order.
fn ids_in_several_files(groups: &[(String, Specimens)]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (mechanism, specimens) in groups {
        for (i, (k, _)) in specimens.iter().enumerate() {
            let again = specimens[..i]
                .iter()
                .any(|(j, _)| j.species == k.species && j.id == k.id && j.file != k.file);
            let label = if k.species == grouping::NO_SPECIES {
                format!("{mechanism} `{}`", k.id)
            } else {
                format!("{mechanism} {} `{}`", k.species, k.id)
            };
            if again && !out.contains(&label) {
                out.push(label);
            }
        }
    }
    out
}

/// Columns of `repeatability.csv` (`species` after the first, so that they keep their
/// places; empty on the pooled rows), then `var_among`: the among-specimen variance
/// component s²_A, negative when the specimens differ less than their digitizations (then R
/// is negative and `among_sd` empty), then `alias`: the headline alias the key is also
/// reported as (`kt` for `opercular_kt`). With `--by`, each of its columns other than
/// `species` follows, named as the file writes it ([`keys_csv`]).
pub const KEYS_HEADER: &str = "mechanism,key,n_specimens,replicates,r,r_se,me_percent,within_sd,among_sd,note,species,var_among,alias\n";

/// Columns of `digitization-error.csv`.
pub const LANDMARKS_HEADER: &str = "mechanism,landmark,sd,sd_x,sd_y,n_specimens,df\n";

fn anova_cells(out: &mut Vec<u8>, a: &Anova) {
    let _ = write!(out, ",{}", a.specimens);
    for v in [a.n0, a.r, a.r_se, a.me_percent(), a.within_sd()] {
        out.push(b',');
        number(out, v);
    }
    out.push(b',');
    if let Some(v) = a.among_sd() {
        number(out, v);
    }
}

/// The groups of a mechanism: the pooled one (no group), then each group's (its values of
/// the grouping columns).
fn groups_of(
    m: &MechanismRepeatability,
) -> impl Iterator<Item = (Option<&[String]>, &GroupRepeatability)> {
    std::iter::once((None, &m.pooled)).chain(m.groups.iter().map(|(v, g)| (Some(&v[..]), g)))
}

/// Whether the groups are species alone (no `--by`, or `--by species`): the outputs are
/// those of a survey by species.
fn by_species(columns: &[String]) -> bool {
    columns == ["species"]
}

/// The value of column `name` in a group's `values` (one per `columns`).
fn value_of<'a>(columns: &[String], values: &'a [String], name: &str) -> Option<&'a str> {
    columns
        .iter()
        .position(|c| c == name)
        .and_then(|i| values.get(i))
        .map(String::as_str)
}

/// `repeatability.csv`: one row per mechanism and summary key pooled over the groups, then
/// per group and key when there are several groups. `columns` are the grouping columns
/// (`species`, or the `--by` columns): `species` fills the `species` column, every other
/// one a column of its own name at the end.
pub fn keys_csv(results: &[MechanismRepeatability], columns: &[String]) -> Vec<u8> {
    let extra: Vec<&String> = columns.iter().filter(|c| *c != "species").collect();
    let mut out = KEYS_HEADER.trim_end().as_bytes().to_vec();
    for c in &extra {
        out.push(b',');
        csv_field(&mut out, c);
    }
    out.push(b'\n');
    for m in results {
        for (values, g) in groups_of(m) {
            let cell = |name: &str| {
                values
                    .and_then(|v| value_of(columns, v, name))
                    .unwrap_or("")
            };
            for k in &g.keys {
                csv_field(&mut out, &m.mechanism);
                out.push(b',');
                csv_field(&mut out, &k.key);
                match &k.anova {
                    Ok(a) => {
                        anova_cells(&mut out, a);
                        out.push(b',');
                    }
                    Err(e) => {
                        // n_specimens, six empty cells, then the note.
                        let _ = write!(out, ",{},,,,,,,", g.specimens);
                        csv_field(&mut out, &e.to_string());
                    }
                }
                out.push(b',');
                csv_field(&mut out, cell("species"));
                out.push(b',');
                if let Ok(a) = &k.anova {
                    number(&mut out, a.var_among);
                }
                out.push(b',');
                csv_field(&mut out, alias_of(&m.aliases, &k.key).unwrap_or(""));
                for c in &extra {
                    out.push(b',');
                    csv_field(&mut out, cell(c));
                }
                out.push(b'\n');
            }
        }
    }
    out
}

/// `digitization-error.csv`: one row per mechanism and landmark.
pub fn landmarks_csv(results: &[MechanismRepeatability]) -> Vec<u8> {
    let mut out = LANDMARKS_HEADER.as_bytes().to_vec();
    for m in results {
        for l in &m.landmarks {
            csv_field(&mut out, &m.mechanism);
            out.push(b',');
            csv_field(&mut out, &l.landmark);
            for v in [l.sd, l.sd_x, l.sd_y] {
                out.push(b',');
                number(&mut out, v);
            }
            let _ = writeln!(out, ",{},{}", l.specimens, l.df);
        }
    }
    out
}

/// The repeatability as JSON: a group's rows carry each grouping column by its name
/// (`species`, `Lake`); the pooled rows none.
fn to_json(results: &[MechanismRepeatability], columns: &[String]) -> serde_json::Value {
    let keys: Vec<_> = results
        .iter()
        .flat_map(|m| {
            groups_of(m).flat_map(move |(values, g)| {
                g.keys.iter().map(move |k| {
                    let mut v = match &k.anova {
                        Ok(a) => json!({
                            "mechanism": m.mechanism, "key": k.key, "n_specimens": a.specimens,
                            "replicates": a.n0, "r": a.r, "r_se": a.r_se,
                            "me_percent": a.me_percent(), "within_sd": a.within_sd(),
                            "among_sd": a.among_sd(), "var_among": a.var_among,
                        }),
                        Err(e) => json!({
                            "mechanism": m.mechanism, "key": k.key, "n_specimens": g.specimens,
                            "note": e.to_string(),
                        }),
                    };
                    if let (Some(values), Some(o)) = (values, v.as_object_mut()) {
                        for (c, value) in columns.iter().zip(values) {
                            o.insert(c.clone(), value.clone().into());
                        }
                    }
                    if let (Some(a), Some(o)) = (alias_of(&m.aliases, &k.key), v.as_object_mut()) {
                        o.insert("alias".into(), a.into());
                    }
                    v
                })
            })
        })
        .collect();
    let landmarks: Vec<_> = results
        .iter()
        .flat_map(|m| {
            m.landmarks.iter().map(move |l| {
                json!({
                    "mechanism": m.mechanism, "landmark": l.landmark, "sd": l.sd,
                    "sd_x": l.sd_x, "sd_y": l.sd_y, "n_specimens": l.specimens, "df": l.df,
                })
            })
        })
        .collect();
    let mut v = json!({"repeatability": keys, "landmarks": landmarks});
    super::survey::strip_nulls(&mut v);
    v
}

/// One group's table of keys.
fn key_table(s: &mut String, g: &GroupRepeatability, aliases: &[QuantityAlias]) {
    let labels: Vec<String> = g.keys.iter().map(|k| key_label(aliases, &k.key)).collect();
    let kw = labels.iter().map(|k| k.len()).max().unwrap_or(3).max(3);
    let _ = writeln!(
        s,
        "{:<kw$}  {:>6}  {:>6}  {:>8}  {:>8}  {:>8}  {:>10}  {:>10}",
        "key", "n", "k", "R", "R_se", "ME%", "within_sd", "among_sd"
    );
    for (k, label) in g.keys.iter().zip(&labels) {
        match &k.anova {
            Ok(a) => {
                let _ = writeln!(
                    s,
                    "{:<kw$}  {:>6}  {:>6}  {:>8}  {:>8}  {:>8}  {:>10}  {:>10}",
                    label,
                    a.specimens,
                    format_value(a.n0),
                    format!("{:.3}", a.r),
                    format!("{:.3}", a.r_se),
                    format!("{:.1}", a.me_percent()),
                    format_value(a.within_sd()),
                    a.among_sd().map_or_else(|| "-".to_owned(), format_value),
                );
            }
            Err(e) => {
                let _ = writeln!(s, "{:<kw$}  {e}", label);
            }
        }
    }
}

/// The readable tables: per mechanism, the keys pooled over the groups, then per group
/// (species, or the `--by` columns' values; when there are several), then the landmarks.
pub fn table(results: &[MechanismRepeatability], columns: &[String]) -> String {
    let mut s = String::new();
    let species = by_species(columns);
    let label = columns.join(GROUP_SEPARATOR);
    for m in results {
        for (values, g) in groups_of(m) {
            let title = match values {
                None if m.groups.is_empty() => format!(
                    "{}: {} specimens, {} digitized more than once",
                    m.mechanism, g.specimens, g.replicated
                ),
                None if species => format!(
                    "{}, {} species pooled: {} specimens, {} digitized more than once (R includes the differences between species)",
                    m.mechanism,
                    m.groups.len(),
                    g.specimens,
                    g.replicated
                ),
                None => format!(
                    "{}, {} groups of {label} pooled: {} specimens, {} digitized more than once (R includes the differences between groups)",
                    m.mechanism,
                    m.groups.len(),
                    g.specimens,
                    g.replicated
                ),
                Some(v) => {
                    let group = if species {
                        v.join(GROUP_SEPARATOR)
                    } else {
                        columns
                            .iter()
                            .zip(v)
                            .map(|(c, v)| format!("{c} = {v}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    format!(
                        "\n{}, {group}: {} specimens, {} digitized more than once",
                        m.mechanism, g.specimens, g.replicated
                    )
                }
            };
            let _ = writeln!(s, "{title}");
            key_table(&mut s, g, &m.aliases);
        }
        if !m.landmarks.is_empty() {
            let lw = m
                .landmarks
                .iter()
                .map(|l| l.landmark.len())
                .max()
                .unwrap_or(8)
                .max(8);
            let _ = writeln!(
                s,
                "\n{:<lw$}  {:>10}  {:>10}  {:>10}  {:>6}  {:>6}",
                "landmark", "sd", "sd_x", "sd_y", "n", "df"
            );
            for l in &m.landmarks {
                let _ = writeln!(
                    s,
                    "{:<lw$}  {:>10}  {:>10}  {:>10}  {:>6}  {:>6}",
                    l.landmark,
                    format_value(l.sd),
                    format_value(l.sd_x),
                    format_value(l.sd_y),
                    l.specimens,
                    l.df
                );
            }
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pattern_splits_ids() {
        let re = Regex::new("^(?P<specimen>.+)_r(?P<replicate>[0-9]+)$").unwrap();
        assert_eq!(split_id(Some(&re), "fish3_r2"), "fish3");
        assert_eq!(split_id(Some(&re), "fish3"), "fish3");
        assert_eq!(split_id(None, "fish3_r2"), "fish3_r2");
    }
}
