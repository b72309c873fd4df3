//! `jawlink survey`: KT-like summary keys (`kt` and keys containing `kt`), or the keys asked
//! for with `--key`, compared across species and mechanisms (n, mean, SD), and oral beside
//! pharyngeal `kt` for species with both (functional decoupling).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{self, Write};

use linkage_core::mechanism::Quantity;
use serde_json::json;

use linkage_core::report::Report;

use super::digitizations::Digitizations;
pub use super::grouping::{
    ByColumn, ByColumns, GROUP_SEPARATOR, NO_SPECIES, by_columns, group_of, species_of,
};
use super::{Context, Status};
use crate::cli::OutputFormat;
use crate::cli::SurveyArgs;
use crate::pipeline;
use crate::validation::PreparedSet;
use figures::{FigureStyle, SurveyOrder, SurveyPoint, survey_svg_faceted};
use formats::Failure;
use formats::SpecimenStream;
use formats::write::Outcome;
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// Whether a summary key is KT-like.
pub fn is_kt_key(key: &str) -> bool {
    key.contains("kt")
}

/// The values of one key for one species and mechanism.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Species.
    pub species: String,
    /// Mechanism id.
    pub mechanism: String,
    /// Summary key.
    pub key: String,
    /// One value per specimen.
    pub values: Vec<f64>,
}

impl Group {
    /// Mean, `None` when empty.
    pub fn mean(&self) -> Option<f64> {
        (!self.values.is_empty())
            .then(|| self.values.iter().sum::<f64>() / self.values.len() as f64)
    }

    /// Sample standard deviation, `None` below two values.
    pub fn sd(&self) -> Option<f64> {
        let n = self.values.len();
        let m = self.mean()?;
        (n >= 2).then(|| {
            (self.values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        })
    }
}

/// Oral and pharyngeal `kt` of one species.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoupling {
    /// Species.
    pub species: String,
    /// Oral `kt` group.
    pub oral: Group,
    /// Pharyngeal `kt` group.
    pub pharyngeal: Group,
}

impl Decoupling {
    /// Mean oral `kt` minus mean pharyngeal `kt`.
    pub fn difference(&self) -> Option<f64> {
        Some(self.oral.mean()? - self.pharyngeal.mean()?)
    }
}

/// Collects groups in order of first appearance, sorted by group (species, or the `--by`
/// columns' values) then mechanism. A [`Group`]'s `species` is its group's label: the
/// species, or the `--by` values joined by [`GROUP_SEPARATOR`].
#[derive(Debug, Default)]
pub struct Survey {
    groups: BTreeMap<(String, String), Vec<Group>>,
    /// The keys surveyed; empty for every KT-like key.
    keys: Vec<String>,
    /// The labels of the sets each species' values come from.
    sets: BTreeMap<String, Vec<String>>,
    /// The grouping columns (`--by`), as the first file writes them; empty for species.
    by: Vec<String>,
    /// Each group label's values, one per `by` column.
    parts: BTreeMap<String, Vec<String>>,
    /// Each mechanism's headline aliases ([`Survey::note_aliases`]): key → alias.
    aliases: BTreeMap<String, BTreeMap<String, String>>,
    /// Group labels in the order they first appear in the inputs.
    seen: Vec<String>,
    /// Index of each label in `seen`.
    seen_at: BTreeMap<String, usize>,
}

impl Survey {
    /// A survey of exactly these summary keys (every KT-like key when empty).
    pub fn of_keys(keys: Vec<String>) -> Self {
        Self {
            keys,
            ..Self::default()
        }
    }

    /// Records a mechanism's headline aliases ([`Mechanism::summary_aliases`]): an alias
    /// (`kt`) and its key (`opercular_kt`) are then one quantity, surveyed once under the
    /// key with the alias noted, and asked for by either name.
    ///
    /// [`Mechanism::summary_aliases`]: linkage_core::mechanism::Mechanism::summary_aliases
    ///
    /// ```
    /// use std::borrow::Cow;
    /// use jawlink::commands::survey::Survey;
    /// use linkage_core::mechanism::QuantityAlias;
    /// let mut s = Survey::of_keys(vec!["kt".into()]);
    /// s.note_aliases("opercular", &[QuantityAlias { alias: Cow::Borrowed("kt"), key: Cow::Borrowed("opercular_kt") }]);
    /// s.add("A", "opercular", &[("kt".into(), 3.0), ("opercular_kt".into(), 3.0)]);
    /// let g = s.groups();
    /// assert_eq!(g.len(), 1);
    /// assert_eq!((g[0].key.as_str(), s.alias_of(g[0])), ("opercular_kt", Some("kt")));
    /// ```
    pub fn note_aliases(
        &mut self,
        mechanism: &str,
        aliases: &[linkage_core::mechanism::QuantityAlias],
    ) {
        if aliases.is_empty() || self.aliases.contains_key(mechanism) {
            return;
        }
        let map = aliases
            .iter()
            .map(|a| (a.key.to_string(), a.alias.to_string()))
            .collect();
        self.aliases.insert(mechanism.to_owned(), map);
    }

    /// The alias a group's key is shown with (`kt` for `opercular_kt`), if any.
    pub fn alias_of(&self, g: &Group) -> Option<&str> {
        self.alias(&g.mechanism, &g.key)
    }

    fn alias(&self, mechanism: &str, key: &str) -> Option<&str> {
        self.aliases.get(mechanism)?.get(key).map(String::as_str)
    }

    /// Whether `key` of `mechanism` is an alias (surveyed under the key it repeats).
    fn is_alias(&self, mechanism: &str, key: &str) -> bool {
        self.aliases
            .get(mechanism)
            .is_some_and(|m| m.values().any(|a| a == key))
    }

    /// Whether `key` of `mechanism` is surveyed: wanted by its name or its alias's, and
    /// not itself an alias.
    pub fn takes(&self, mechanism: &str, key: &str) -> bool {
        !self.is_alias(mechanism, key)
            && (self.wants(key) || self.alias(mechanism, key).is_some_and(|a| self.wants(a)))
    }

    /// Whether a group is of `key`, by its name or its alias.
    pub fn is_of(&self, g: &Group, key: &str) -> bool {
        g.key == key || self.alias_of(g) == Some(key)
    }

    /// The group's key as tables show it: `opercular_kt (kt)` for an aliased one.
    pub fn key_label(&self, g: &Group) -> String {
        match self.alias_of(g) {
            Some(a) => format!("{} ({a})", g.key),
            None => g.key.clone(),
        }
    }

    /// The same survey grouped by these columns (`--by`) instead of species.
    pub fn grouped_by(self, by: Vec<String>) -> Self {
        Self { by, ..self }
    }

    /// The names of the group's columns: the `--by` columns, else `species`.
    ///
    /// ```
    /// use jawlink::commands::survey::Survey;
    /// assert_eq!(Survey::default().columns(), ["species"]);
    /// let s = Survey::default().grouped_by(vec!["Lake".into(), "Sex".into()]);
    /// assert_eq!(s.columns(), ["Lake", "Sex"]);
    /// assert_eq!(s.column_label(), "Lake / Sex");
    /// ```
    pub fn columns(&self) -> Vec<&str> {
        if self.by.is_empty() {
            vec!["species"]
        } else {
            self.by.iter().map(String::as_str).collect()
        }
    }

    /// Whether the groups are species (no `--by`, or `--by species` alone).
    pub fn is_by_species(&self) -> bool {
        self.columns() == ["species"]
    }

    /// The group columns' names as one label (a table header, a figure's axis).
    pub fn column_label(&self) -> String {
        self.columns().join(GROUP_SEPARATOR)
    }

    /// The values of group `label`, one per column of [`Self::columns`].
    pub fn group_values<'a>(&'a self, label: &'a str) -> Vec<&'a str> {
        match self.parts.get(label) {
            Some(parts) => parts.iter().map(String::as_str).collect(),
            None => vec![label],
        }
    }

    /// Adds one specimen's surveyed values to the group of these column values (one per
    /// `--by` column), returning the group's label.
    pub fn add_to(
        &mut self,
        values: Vec<String>,
        mechanism: &str,
        summary: &[(linkage_core::mechanism::Key, f64)],
    ) -> String {
        let label = values.join(GROUP_SEPARATOR);
        self.add(&label, mechanism, summary);
        self.parts.entry(label.clone()).or_insert(values);
        label
    }

    /// Records that `set` contributes to `species` (the figure names groups that are not
    /// species by their sets).
    pub fn note_set(&mut self, species: &str, set: &str) {
        let list = self.sets.entry(species.to_owned()).or_default();
        if !list.iter().any(|s| s == set) {
            list.push(set.to_owned());
        }
    }

    /// The sets recorded for `species`, in order of appearance.
    pub fn sets_of(&self, species: &str) -> &[String] {
        self.sets.get(species).map_or(&[], Vec::as_slice)
    }

    /// Whether `key` is surveyed.
    pub fn wants(&self, key: &str) -> bool {
        if self.keys.is_empty() {
            is_kt_key(key)
        } else {
            self.keys.iter().any(|k| k == key)
        }
    }

    /// The key the figure plots: the first asked for, else `kt`.
    pub fn plotted_key(&self) -> &str {
        self.keys.first().map_or("kt", String::as_str)
    }

    /// The keys the figure plots, one panel each: every key asked for, else `kt`.
    pub fn plotted_keys(&self) -> Vec<&str> {
        if self.keys.is_empty() {
            vec!["kt"]
        } else {
            self.keys.iter().map(String::as_str).collect()
        }
    }

    /// Where group `label` first appeared among the inputs (`usize::MAX` for none).
    pub fn first_appearance(&self, label: &str) -> usize {
        self.seen_at.get(label).copied().unwrap_or(usize::MAX)
    }

    /// Records that group `label` appears here in the inputs (a specimen that failed still
    /// places its group: `--order first` follows the files, not the successes).
    pub fn note_seen(&mut self, label: &str) {
        if !self.seen_at.contains_key(label) {
            self.seen_at.insert(label.to_owned(), self.seen.len());
            self.seen.push(label.to_owned());
        }
    }

    /// Adds one specimen's surveyed values.
    pub fn add(
        &mut self,
        species: &str,
        mechanism: &str,
        summary: &[(linkage_core::mechanism::Key, f64)],
    ) {
        self.note_seen(species);
        let wanted: Vec<_> = summary
            .iter()
            .filter(|(k, _)| self.takes(mechanism, k))
            .collect();
        let list = self
            .groups
            .entry((species.to_owned(), mechanism.to_owned()))
            .or_default();
        for (k, v) in wanted {
            match list.iter_mut().find(|g| g.key == *k) {
                Some(g) => g.values.push(*v),
                None => list.push(Group {
                    species: species.to_owned(),
                    mechanism: mechanism.to_owned(),
                    key: k.to_string(),
                    values: vec![*v],
                }),
            }
        }
    }

    /// Pairs of surveyed species names that differ only in case (`Sciaenops ocellatus` and
    /// `sciaenops ocellatus`): grouped apart, probably by mistake.
    ///
    /// ```
    /// use jawlink::commands::survey::Survey;
    /// let mut s = Survey::default();
    /// s.add("Sciaenops ocellatus", "oral", &[]);
    /// s.add("sciaenops ocellatus", "oral", &[]);
    /// s.add("Cheilinus", "oral", &[]);
    /// assert_eq!(s.species_differing_in_case().len(), 1);
    /// ```
    pub fn species_differing_in_case(&self) -> Vec<(&str, &str)> {
        let mut species: Vec<&str> = self.groups.keys().map(|(s, _)| s.as_str()).collect();
        species.dedup();
        let mut out = Vec::new();
        for (i, a) in species.iter().enumerate() {
            for b in &species[i + 1..] {
                if a.to_lowercase() == b.to_lowercase() {
                    out.push((*a, *b));
                }
            }
        }
        out
    }

    /// Every group.
    pub fn groups(&self) -> Vec<&Group> {
        self.groups.values().flatten().collect()
    }

    /// Species with both oral and pharyngeal `kt`.
    pub fn decoupling(&self) -> Vec<Decoupling> {
        let kt = |species: &str, mechanism: &str| {
            self.groups
                .get(&(species.to_owned(), mechanism.to_owned()))?
                .iter()
                .find(|g| self.is_of(g, "kt"))
                .cloned()
        };
        let mut species: Vec<&str> = self.groups.keys().map(|(s, _)| s.as_str()).collect();
        species.dedup();
        species
            .into_iter()
            .filter_map(|s| {
                Some(Decoupling {
                    species: s.to_owned(),
                    oral: kt(s, "oral")?,
                    pharyngeal: kt(s, "pharyngeal")?,
                })
            })
            .collect()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_owned(), format_value)
}

/// The survey as readable tables.
pub fn table(survey: &Survey) -> String {
    let groups = survey.groups();
    let sw = groups
        .iter()
        .map(|g| g.species.len())
        .max()
        .unwrap_or(0)
        .max(7);
    let mw = groups
        .iter()
        .map(|g| g.mechanism.len())
        .max()
        .unwrap_or(0)
        .max(9);
    let labels: Vec<String> = groups.iter().map(|g| survey.key_label(g)).collect();
    let kw = labels.iter().map(|k| k.len()).max().unwrap_or(0).max(3);
    let mut s = String::new();
    let column = survey.column_label();
    let sw = sw.max(column.chars().count());
    let _ = writeln!(
        s,
        "{:<sw$}  {:<mw$}  {:<kw$}  {:>6}  {:>10}  {:>10}",
        column, "mechanism", "key", "n", "mean", "sd"
    );
    for (g, key) in groups.iter().zip(&labels) {
        let _ = writeln!(
            s,
            "{:<sw$}  {:<mw$}  {:<kw$}  {:>6}  {:>10}  {:>10}",
            g.species,
            g.mechanism,
            key,
            g.values.len(),
            opt(g.mean()),
            opt(g.sd())
        );
    }
    let dec = survey.decoupling();
    if !dec.is_empty() {
        let _ = writeln!(
            s,
            "\nfunctional decoupling: mean oral and pharyngeal kt by {column} (difference: oral minus pharyngeal)"
        );
        let _ = writeln!(
            s,
            "{:<sw$}  {:>6}  {:>10}  {:>12}  {:>13}  {:>13}",
            column, "n_oral", "oral_kt", "n_pharyngeal", "pharyngeal_kt", "kt_difference"
        );
        for d in &dec {
            let _ = writeln!(
                s,
                "{:<sw$}  {:>6}  {:>10}  {:>12}  {:>13}  {:>13}",
                d.species,
                d.oral.values.len(),
                opt(d.oral.mean()),
                d.pharyngeal.values.len(),
                opt(d.pharyngeal.mean()),
                opt(d.difference())
            );
        }
    }
    s
}

fn cell(out: &mut Vec<u8>, v: Option<f64>) {
    out.push(b',');
    if let Some(v) = v {
        number(out, v);
    }
}

/// The group columns of a CSV header, each followed by a comma.
pub fn group_header(out: &mut Vec<u8>, survey: &Survey) {
    for c in survey.columns() {
        csv_field(out, c);
        out.push(b',');
    }
}

/// The values of group `label`, each followed by a comma.
pub fn group_cells(out: &mut Vec<u8>, survey: &Survey, label: &str) {
    for v in survey.group_values(label) {
        csv_field(out, v);
        out.push(b',');
    }
}

/// The group's members of a JSON object: each column's name and the group's value.
pub fn group_json(survey: &Survey, label: &str) -> serde_json::Map<String, serde_json::Value> {
    survey
        .columns()
        .into_iter()
        .zip(survey.group_values(label))
        .map(|(c, v)| (c.to_owned(), serde_json::Value::from(v)))
        .collect()
}

/// `survey.csv`: one row per group (species, or the `--by` columns), mechanism and key;
/// `alias` is the headline alias the key is also reported as (`kt` for `opercular_kt`), empty
/// for none.
pub fn groups_csv(survey: &Survey) -> Vec<u8> {
    let mut out = Vec::new();
    group_header(&mut out, survey);
    out.extend_from_slice(b"mechanism,key,n,mean,sd,alias\n");
    for g in survey.groups() {
        group_cells(&mut out, survey, &g.species);
        csv_field(&mut out, &g.mechanism);
        out.push(b',');
        csv_field(&mut out, &g.key);
        let _ = write!(out, ",{}", g.values.len());
        cell(&mut out, g.mean());
        cell(&mut out, g.sd());
        out.push(b',');
        csv_field(&mut out, survey.alias_of(g).unwrap_or(""));
        out.push(b'\n');
    }
    out
}

/// `decoupling.csv`: oral and pharyngeal `kt` side by side.
pub fn decoupling_csv(survey: &Survey) -> Vec<u8> {
    let mut out = Vec::new();
    group_header(&mut out, survey);
    out.extend_from_slice(
        b"oral_n,oral_kt_mean,oral_kt_sd,pharyngeal_n,pharyngeal_kt_mean,pharyngeal_kt_sd,kt_difference\n",
    );
    for d in survey.decoupling() {
        group_cells(&mut out, survey, &d.species);
        let _ = write!(out, "{}", d.oral.values.len());
        cell(&mut out, d.oral.mean());
        cell(&mut out, d.oral.sd());
        let _ = write!(out, ",{}", d.pharyngeal.values.len());
        cell(&mut out, d.pharyngeal.mean());
        cell(&mut out, d.pharyngeal.sd());
        cell(&mut out, d.difference());
        out.push(b'\n');
    }
    out
}

/// The survey as JSON (`groups`, `decoupling`, `errors`).
pub fn to_json(survey: &Survey, errors: &[serde_json::Value]) -> serde_json::Value {
    let with_group = |label: &str, rest: serde_json::Value| {
        let mut m = group_json(survey, label);
        if let serde_json::Value::Object(rest) = rest {
            m.extend(rest);
        }
        serde_json::Value::Object(m)
    };
    let group = |g: &Group| {
        with_group(
            &g.species,
            json!({"mechanism": g.mechanism, "key": g.key, "alias": survey.alias_of(g), "n": g.values.len(), "mean": g.mean(), "sd": g.sd()}),
        )
    };
    let groups: Vec<_> = survey.groups().into_iter().map(group).collect();
    let dec: Vec<_> = survey
        .decoupling()
        .iter()
        .map(|d| with_group(&d.species, json!({"oral": group(&d.oral), "pharyngeal": group(&d.pharyngeal), "kt_difference": d.difference()})))
        .collect();
    let mut v = json!({"groups": groups, "decoupling": dec, "errors": errors});
    strip_nulls(&mut v);
    v
}

/// Removes `null` members (absent values are left out, never null or NaN).
pub(crate) fn strip_nulls(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, x| !x.is_null() || k == "specimen");
            m.values_mut().for_each(strip_nulls);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_nulls),
        _ => {}
    }
}

/// The y-axis label of summary `key`: its table label (or its name from the meaning) and its
/// unit, unless the unit is a ratio's `"1"`.
///
/// ```
/// # use linkage_core::mechanism::Quantity;
/// # use jawlink::commands::survey::axis_label;
/// assert_eq!(axis_label(&Quantity::new("kt", "1", "KT", Some("KT"))), "KT");
/// assert_eq!(axis_label(&Quantity::new("gape_deg", "deg", "gape angle", None)), "Gape angle (°)");
/// ```
pub fn axis_label(q: &Quantity) -> String {
    figures::quantity_axis_label(q, "")
}

fn write_out(
    dir: &std::path::Path,
    survey: &Survey,
    axes: &[(String, Option<String>)],
    measured: Option<&super::measurement_error::MeasurementErrors>,
    (style, order): (&FigureStyle, SurveyOrder),
) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    crate::atomic::write(dir.join("survey.csv"), &groups_csv(survey))?;
    crate::atomic::write(dir.join("decoupling.csv"), &decoupling_csv(survey))?;
    // Groups in the order they first appear (the figure orders them by mean unless asked
    // for that order), one panel per plotted key.
    let mut groups = survey.groups();
    groups.sort_by_key(|g| survey.first_appearance(&g.species));
    let points: Vec<SurveyPoint> = axes
        .iter()
        .flat_map(|(key, axis)| {
            groups
                .iter()
                .filter(|g| survey.is_of(g, key))
                .map(|g| SurveyPoint {
                    species: g.species.clone(),
                    mechanism: g.mechanism.clone(),
                    key: key.clone(),
                    axis_label: axis.clone(),
                    values: g.values.clone(),
                    // A `--by` group is its column's value; species groups name their sets.
                    sets: if survey.is_by_species() {
                        survey.sets_of(&g.species).to_vec()
                    } else {
                        Vec::new()
                    },
                    measurement_sd: measured.and_then(|m| m.of(g)).map(|(sd, _)| sd),
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let svg = survey_svg_faceted(&points, &survey.column_label(), style, order);
    crate::atomic::write(dir.join("survey.svg"), svg.as_bytes())
}

/// The first of `keys` (the values of option `option`) that no loaded mechanism reports, as
/// an error message with the closest known key.
pub fn unknown_key<'a>(
    keys: &[String],
    sets: impl Iterator<Item = &'a crate::validation::PreparedSet> + Clone,
    option: &str,
) -> Option<String> {
    let known = || {
        sets.clone()
            .flat_map(|set| set.mechanism().summary_quantities())
            .map(|q| q.key.as_ref())
    };
    let unknown = keys.iter().find(|k| !known().any(|q| q == k.as_str()))?;
    let mut names: Vec<&str> = known().collect();
    names.sort_unstable();
    names.dedup();
    Some(format!(
        "`{option} {unknown}`: no mechanism of these inputs reports it; {}",
        formats::error::suggest(unknown, "summary key", &names)
    ))
}

/// Simulates every loaded set in order, handing each specimen's report to `each` with its
/// set and outcome; failures are printed, recorded in `ctx` and returned (the others still
/// reach `each`). A specimen digitized several times reaches `each` once, at the end of its
/// set, with the mean of its digitizations ([`Digitizations`]). Shared by `survey` and
/// `decouple`.
pub fn simulate_each(
    ctx: &mut Context,
    loaded: Vec<(PreparedSet, SpecimenStream)>,
    extras: pipeline::Extras<'_>,
    mut each: impl FnMut(&PreparedSet, &Outcome, &Report),
) -> Vec<Failure> {
    simulate_seeing_each(ctx, loaded, extras, |set, o, r| {
        if let Some(r) = r {
            each(set, o, r);
        }
    })
}

/// As [`simulate_each`], but `each` also sees, in file order and with no report (`None`),
/// every specimen as it is read: the failed ones and each digitization of a specimen
/// digitized several times, so a caller can note where a group first appears even when
/// its first rows fail.
pub fn simulate_seeing_each(
    ctx: &mut Context,
    loaded: Vec<(PreparedSet, SpecimenStream)>,
    extras: pipeline::Extras<'_>,
    mut each: impl FnMut(&PreparedSet, &Outcome, Option<&Report>),
) -> Vec<Failure> {
    let mut errors = Vec::new();
    let bar = pipeline::progress(loaded.iter().map(|(_, s)| s));
    for (set, stream) in loaded {
        let mut digitized = Digitizations::default();
        let _ = pipeline::process_with(&set, stream, &bar, extras, |outcomes| -> Result<(), ()> {
            crate::uncertainty::report_problems(ctx, &set, outcomes);
            for o in outcomes {
                match &o.result {
                    Ok(r) if o.replicate.is_some() => {
                        each(&set, o, None);
                        digitized.add(o, r);
                    }
                    Ok(r) => each(&set, o, Some(r)),
                    Err(f) => {
                        each(&set, o, None);
                        ctx.fail(f);
                        errors.push(f.clone());
                    }
                }
            }
            Ok(())
        });
        for o in digitized.means() {
            if let Ok(r) = &o.result {
                each(&set, &o, Some(r));
            }
        }
    }
    bar.finish_and_clear();
    errors
}

/// Runs `jawlink survey`.
pub fn run(ctx: &mut Context, args: &SurveyArgs) -> Status {
    let propagation = match crate::uncertainty::Propagation::from_args(&args.error) {
        Ok(p) => p,
        Err(e) => {
            say!("error: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    let mut measured = super::measurement_error::MeasurementErrors::default();
    let loaded = ctx.load(&args.input);
    let mut errors: Vec<formats::Failure> = ctx.load_failures.clone();
    if let Some(unknown) = unknown_key(&args.keys, loaded.iter().map(|(set, _)| set), "--key") {
        say!("error: {unknown}");
        ctx.status.fatal = true;
        return ctx.status;
    }
    // Every set must have every `--by` column; the first file's spelling names it.
    let names = match super::grouping::column_names(loaded.iter().map(|(set, _)| set), &args.by) {
        Ok(names) => names,
        Err(e) => {
            say!("error: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    let mut survey = Survey::of_keys(args.keys.clone()).grouped_by(names);
    // Each plotted key's quantity: the first that has a table label, else the first.
    let axes: Vec<(String, Option<String>)> = survey
        .plotted_keys()
        .into_iter()
        .map(|key| {
            let quantities: Vec<&Quantity> = loaded
                .iter()
                .filter_map(|(set, _)| {
                    set.mechanism()
                        .summary_quantities()
                        .iter()
                        .find(|q| q.key == key)
                })
                .collect();
            let axis = quantities
                .iter()
                .find(|q| q.paper_label.is_some())
                .or(quantities.first())
                .map(|q| axis_label(q));
            (key.to_owned(), axis)
        })
        .collect();
    let extras = pipeline::Extras {
        errors: propagation.as_ref(),
        summary_only: true,
        ..pipeline::Extras::default()
    };
    // Where each `--by` column is, resolved again only when a set's columns differ.
    let mut resolver = super::grouping::Resolver::default();
    errors.extend(simulate_seeing_each(ctx, loaded, extras, |set, o, r| {
        let values = resolver.values(set, &args.by, o.species.as_deref(), &o.groups);
        let Some(r) = r else {
            // A failed specimen still places its group in the order of first appearance.
            survey.note_seen(&values.join(GROUP_SEPARATOR));
            return;
        };
        let m = set.mechanism();
        survey.note_aliases(m.id(), m.summary_aliases());
        let label = survey.add_to(values, m.id(), &r.summary);
        survey.note_set(&label, &formats::file_stem(set.label()));
        if let Some(Ok(u)) = o.uncertainty.as_deref() {
            measured.add(&label, m.id(), u, |k| survey.takes(m.id(), k));
        }
    }));
    let column = survey.column_label();
    for (a, b) in survey.species_differing_in_case() {
        say!(
            "warning: {column} `{a}` and `{b}` differ only in case: they are surveyed apart; write one name"
        );
    }
    let on = propagation.is_some();
    let text = match args.format {
        OutputFormat::Table if on => (table(&survey)
            + &super::measurement_error::table(&survey, &measured, args.out.as_deref()))
            .into_bytes(),
        OutputFormat::Table => table(&survey).into_bytes(),
        OutputFormat::Csv => groups_csv(&survey),
        OutputFormat::Json => {
            let errs: Vec<_> = errors
                .iter()
                .map(formats::write::json::error_json)
                .collect();
            let mut v = to_json(&survey, &errs);
            if on {
                let (groups, pairs) = super::measurement_error::json_members(&survey, &measured);
                v["measurement_error"] = groups;
                v["species_differences"] = pairs;
            }
            let mut t = serde_json::to_vec_pretty(&v).unwrap_or_default();
            t.push(b'\n');
            t
        }
    };
    if let Err(e) = io::stdout().lock().write_all(&text) {
        ctx.output_error("writing stdout", &e);
    }
    if let Some(dir) = &args.out {
        let errors = on.then_some(&measured);
        let order = match args.order {
            crate::cli::SurveyOrderArg::Mean => SurveyOrder::Mean,
            crate::cli::SurveyOrderArg::First => SurveyOrder::FirstAppearance,
        };
        let style = args.figure.style();
        if let Err(e) = write_out(dir, &survey, &axes, errors, (&style, order)) {
            ctx.output_error("writing the output directory", &e);
        }
        if on {
            use super::measurement_error::{differences_csv, groups_csv};
            let written = crate::atomic::write(
                dir.join("measurement-error.csv"),
                &groups_csv(&survey, &measured),
            )
            .and_then(|()| {
                crate::atomic::write(
                    dir.join("species-differences.csv"),
                    &differences_csv(&survey, &measured),
                )
            });
            if let Err(e) = written {
                ctx.output_error("writing the output directory", &e);
            }
        }
    }
    ctx.status
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_sd_and_decoupling() {
        let mut s = Survey::default();
        s.add("A", "oral", &[("kt".into(), 1.0), ("ma".into(), 5.0)]);
        s.add("A", "oral", &[("kt".into(), 3.0)]);
        s.add(
            "A",
            "pharyngeal",
            &[("kt".into(), 0.5), ("kt_pb3_lp".into(), 2.0)],
        );
        s.add("B", "oral", &[("kt".into(), 1.0)]);
        let g = s.groups();
        assert_eq!(g.len(), 4);
        assert_eq!(g[0].mean(), Some(2.0));
        assert!((g[0].sd().unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(g[3].sd(), None);
        let d = s.decoupling();
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].difference(), Some(1.5));
    }

    #[test]
    fn chosen_keys_replace_the_kt_like_ones() {
        let mut s = Survey::of_keys(vec!["closing_ma".into()]);
        s.add(
            "A",
            "jaw-lever",
            &[("closing_ma".into(), 0.3), ("kt".into(), 1.0)],
        );
        let g = s.groups();
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].key, "closing_ma");
        assert_eq!(s.plotted_key(), "closing_ma");
        assert_eq!(Survey::default().plotted_key(), "kt");
    }
}
