//! `jawlink repeatability`: repeatability R, ME % and within-specimen SD of every summary key,
//! and the digitization SD of every landmark, from specimens digitized more than once (the
//! statistics are `comparative::repeatability`; docs/uncertainty.md).
//!
//! Digitizations of one specimen are the inputs' specimens with the same mechanism, species,
//! file and id: rows with a `replicate` column in a landmark CSV, repeated `ID=` lines in a
//! tpsDig file, or ids split by `--replicate-pattern`. Ids are per file (every bundled set
//! numbers its fish 1, 2, 3), so the same id in two files is two fish unless
//! `--files-are-sessions` says the files are digitizing sessions of the same fish. R is
//! reported pooled over the species and, where there are several, per species.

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

use super::survey::NO_SPECIES;
use super::{Context, Status};
use crate::cli::InputArgs;
use crate::validation;
use crate::writers::table::format_value;
use crate::writers::{OutputFormat, csv_field, number};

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
}

/// One digitization of a specimen: its coordinates, and its report when it ran. A
/// digitization whose linkage fails to assemble still measures its landmarks: coordinates do
/// not depend on the mechanism, so it counts in the per-landmark SD.
#[derive(Debug)]
struct Digitization {
    landmarks: BTreeMap<String, Point>,
    report: Option<Report>,
}

/// Which specimen a digitization is of: ids are unique only within a species and a file.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct SpecimenKey {
    /// Species (the specimen's, else its set's, else [`NO_SPECIES`]).
    species: String,
    /// The file, unless the files are sessions of the same specimens.
    file: Option<String>,
    /// Specimen id (after `--replicate-pattern`).
    id: String,
}

/// One mechanism's specimens (key and digitizations), in first-seen order.
type Specimens = Vec<(SpecimenKey, Vec<Digitization>)>;

/// The repeatability of a group of specimens (a mechanism's, or one species' of them).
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
    /// Every specimen of the mechanism, all species pooled: its among-specimen variance
    /// includes the differences between species.
    pub pooled: GroupRepeatability,
    /// Per species (name order), when the specimens are of two species or more.
    pub species: Vec<(String, GroupRepeatability)>,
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
    // mechanism -> specimen -> digitizations, both in first-seen order.
    let mut groups: Vec<(String, Specimens)> = Vec::new();
    let mut aliases: BTreeMap<String, Vec<QuantityAlias>> = BTreeMap::new();
    for (set, stream) in loaded {
        aliases
            .entry(set.mechanism().id().to_owned())
            .or_insert_with(|| set.mechanism().summary_aliases().to_vec());
        let file = (!args.files_are_sessions).then(|| set.header.source.name.clone());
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
                let species = raw
                    .species
                    .as_deref()
                    .or(set.header.species.as_deref())
                    .map_or(NO_SPECIES, str::trim)
                    .to_owned();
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
            let mut names: Vec<&str> = specimens.iter().map(|(k, _)| k.species.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            let species = if names.len() < 2 {
                Vec::new()
            } else {
                names
                    .iter()
                    .map(|n| {
                        let of = specimens.iter().filter(|(k, _)| k.species == *n);
                        ((*n).to_owned(), GroupRepeatability::of(of, &aliases))
                    })
                    .collect()
            };
            MechanismRepeatability {
                mechanism: mechanism.clone(),
                pooled: GroupRepeatability::of(specimens.iter(), &aliases),
                species,
                landmarks: repeatability::landmark_sd(&coordinates),
                aliases,
            }
        })
        .collect();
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
        OutputFormat::Table => table(&results).into_bytes(),
        OutputFormat::Csv => keys_csv(&results),
        OutputFormat::Json => {
            let mut t = serde_json::to_vec_pretty(&to_json(&results)).unwrap_or_default();
            t.push(b'\n');
            t
        }
    };
    if let Err(e) = io::stdout().lock().write_all(&text) {
        ctx.output_error("writing stdout", &e);
    }
    if let Some(dir) = &args.out {
        let written = std::fs::create_dir_all(dir)
            .and_then(|()| crate::atomic::write(dir.join("repeatability.csv"), &keys_csv(&results)))
            .and_then(|()| {
                crate::atomic::write(dir.join("digitization-error.csv"), &landmarks_csv(&results))
            });
        if let Err(e) = written {
            ctx.output_error("writing the output directory", &e);
        }
    }
    ctx.status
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
            let label = if k.species == NO_SPECIES {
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
/// reported as (`kt` for `opercular_kt`).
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

/// The groups of a mechanism: the pooled one (no species), then each species'.
fn groups_of(
    m: &MechanismRepeatability,
) -> impl Iterator<Item = (Option<&str>, &GroupRepeatability)> {
    std::iter::once((None, &m.pooled)).chain(m.species.iter().map(|(s, g)| (Some(s.as_str()), g)))
}

/// `repeatability.csv`: one row per mechanism and summary key pooled over the species, then
/// per species and key when there are several species.
pub fn keys_csv(results: &[MechanismRepeatability]) -> Vec<u8> {
    let mut out = KEYS_HEADER.as_bytes().to_vec();
    for m in results {
        for (species, g) in groups_of(m) {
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
                csv_field(&mut out, species.unwrap_or(""));
                out.push(b',');
                if let Ok(a) = &k.anova {
                    number(&mut out, a.var_among);
                }
                out.push(b',');
                csv_field(&mut out, alias_of(&m.aliases, &k.key).unwrap_or(""));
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

fn to_json(results: &[MechanismRepeatability]) -> serde_json::Value {
    let keys: Vec<_> = results
        .iter()
        .flat_map(|m| {
            groups_of(m).flat_map(move |(species, g)| {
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
                    if let (Some(s), Some(o)) = (species, v.as_object_mut()) {
                        o.insert("species".into(), s.into());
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

/// The readable tables: per mechanism, the keys pooled over species, then per species (when
/// there are several), then the landmarks.
pub fn table(results: &[MechanismRepeatability]) -> String {
    let mut s = String::new();
    for m in results {
        for (species, g) in groups_of(m) {
            let title = match species {
                None if m.species.is_empty() => format!(
                    "{}: {} specimens, {} digitized more than once",
                    m.mechanism, g.specimens, g.replicated
                ),
                None => format!(
                    "{}, {} species pooled: {} specimens, {} digitized more than once (R includes the differences between species)",
                    m.mechanism,
                    m.species.len(),
                    g.specimens,
                    g.replicated
                ),
                Some(sp) => format!(
                    "\n{}, {sp}: {} specimens, {} digitized more than once",
                    m.mechanism, g.specimens, g.replicated
                ),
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
