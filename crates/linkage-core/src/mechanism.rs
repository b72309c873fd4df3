//! The mechanism abstraction: what every linkage model (pharyngeal, oral, opercular, hyoid,
//! user-declared) offers to the readers, writers and commands of the `jawlink` CLI.
//!
//! A [`Mechanism`] describes itself (landmarks, parameters, output quantities) and turns a
//! [`Specimen`] into a [`Report`]. It never reads files or prints.

use std::borrow::Cow;
use std::collections::BTreeMap;

use crate::geometry::Point;
use crate::report::Report;

pub use crate::parameters::Parameters;

/// A text key or label that is usually a `'static` literal but may be built at run time
/// (user-declared mechanisms name their own landmarks and outputs).
pub type Key = Cow<'static, str>;

/// One landmark (joint, muscle attachment, tooth tip) a mechanism reads.
///
/// ```
/// use linkage_core::mechanism::LandmarkDef;
/// const LP_ORIGIN: LandmarkDef = LandmarkDef::new(1, "lp_origin", "Origin of LP on endocranium");
/// assert_eq!(LP_ORIGIN.number, 1);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LandmarkDef {
    /// Number in the mechanism's landmark table (tpsDig files list landmarks in this order).
    pub number: u32,
    /// Snake-case name used in specimen files and outputs.
    pub name: Key,
    /// Anatomical meaning, with the source's wording.
    pub meaning: Key,
}

impl LandmarkDef {
    /// A landmark with static name and meaning (for `const` tables).
    pub const fn new(number: u32, name: &'static str, meaning: &'static str) -> Self {
        Self {
            number,
            name: Cow::Borrowed(name),
            meaning: Cow::Borrowed(meaning),
        }
    }
}

/// A parameter value as written in a specimen file.
///
/// ```
/// use linkage_core::mechanism::ParamValue;
/// assert_eq!(ParamValue::Number(0.1).as_number(), Some(0.1));
/// assert_eq!(ParamValue::Text("a".into()).as_number(), None);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A number (TOML integer or float).
    Number(f64),
    /// A string (a link name, a mode).
    Text(String),
    /// A boolean switch.
    Flag(bool),
    /// A list (joint names in loop order, keys to report).
    List(Vec<ParamValue>),
}

impl ParamValue {
    /// The number, if this is one.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Self::Number(x) => Some(*x),
            _ => None,
        }
    }

    /// The text, if this is text.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            Self::Text(s) => Some(s),
            _ => None,
        }
    }

    /// The flag, if this is a boolean.
    pub fn as_flag(&self) -> Option<bool> {
        match self {
            Self::Flag(b) => Some(*b),
            _ => None,
        }
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Number(x) => write!(f, "{x}"),
            Self::Text(s) => write!(f, "\"{s}\""),
            Self::Flag(b) => write!(f, "{b}"),
            Self::List(items) => {
                write!(f, "[")?;
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{item}")?;
                }
                write!(f, "]")
            }
        }
    }
}

/// One parameter a mechanism accepts, with its default.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterDef {
    /// Snake-case key in `[parameters]`.
    pub key: Key,
    /// Value used when the specimen file omits the key.
    pub default: ParamValue,
    /// Unit (`"fraction"`, `"deg"`, `"N"`, `""` for counts and labels).
    pub unit: Key,
    /// What it does.
    pub meaning: Key,
}

/// A second name for a parameter: the name the field uses for a link, where the
/// mechanism's own key is an engineering role (`maxilla_length` for an oral four-bar's
/// `coupler_length`). Specimen files may give either, never both; readers turn the alias into
/// the key, and say so when a file gives the role name the alias disambiguates.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterAlias {
    /// The field's name, e.g. `maxilla_length`.
    pub alias: Key,
    /// The parameter it stands for, e.g. `coupler_length`.
    pub key: Key,
}

/// A summary key that repeats another summary key's value under a shorter name shared across
/// mechanisms: a four-bar's headline `kt` is its first reported link's KT (`opercular_kt`).
/// Tables of quantities (survey, repeatability, decoupling) show the pair as one quantity,
/// under `key`, with `alias` noted; a report still holds both keys.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QuantityAlias {
    /// The shared name, e.g. `kt`.
    pub alias: Key,
    /// The quantity it repeats, e.g. `opercular_kt`.
    pub key: Key,
}

impl ParameterDef {
    /// A numeric parameter with static texts (for `const` tables).
    pub const fn number(
        key: &'static str,
        default: f64,
        unit: &'static str,
        meaning: &'static str,
    ) -> Self {
        Self {
            key: Cow::Borrowed(key),
            default: ParamValue::Number(default),
            unit: Cow::Borrowed(unit),
            meaning: Cow::Borrowed(meaning),
        }
    }
}

/// An output quantity: a summary value or a per-step column.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// Stable snake-case key (`kt`, `eb4_rotation_deg`).
    pub key: Key,
    /// Unit: `"deg"`, `"N"`, `"1"` for ratios, `"length"` for the specimen's length unit.
    pub unit: Key,
    /// What it is, in the field's words.
    pub meaning: Key,
    /// The source's label for it (a table row, such as `"Tq LP1"`), if any.
    pub paper_label: Option<Key>,
}

impl Quantity {
    /// A quantity with static texts (for `const` tables).
    pub const fn new(
        key: &'static str,
        unit: &'static str,
        meaning: &'static str,
        paper_label: Option<&'static str>,
    ) -> Self {
        Self {
            key: Cow::Borrowed(key),
            unit: Cow::Borrowed(unit),
            meaning: Cow::Borrowed(meaning),
            paper_label: match paper_label {
                Some(l) => Some(Cow::Borrowed(l)),
                None => None,
            },
        }
    }
}

/// One specimen ready to simulate: landmarks by their canonical name, parameters already
/// merged (set, then specimen, then command-line overrides; defaults are the mechanism's job).
///
/// ```
/// use linkage_core::mechanism::{Specimen, ParamValue};
/// use linkage_core::geometry::Point;
/// let mut s = Specimen::new("fish-1");
/// s.landmarks.insert("lp_origin".into(), Point::new(4.35, 6.09));
/// s.parameters.insert("lp_shortening", ParamValue::Number(0.1));
/// assert_eq!(s.number_or("lp_shortening", 0.2), Ok(0.1));
/// assert_eq!(s.number_or("steps", 20.0), Ok(20.0));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Specimen {
    /// Identifier, unique within its set.
    pub id: String,
    /// Landmark coordinates by canonical landmark name.
    pub landmarks: BTreeMap<String, Point>,
    /// Parameters by key.
    pub parameters: Parameters,
}

impl Specimen {
    /// An empty specimen with this id.
    pub fn new(id: impl Into<String>) -> Self {
        Self {
            id: id.into(),
            ..Self::default()
        }
    }

    /// The landmark `name`, or [`SpecimenError::MissingLandmark`].
    pub fn landmark(&self, name: &str) -> Result<Point, SpecimenError> {
        self.landmarks
            .get(name)
            .copied()
            .ok_or_else(|| SpecimenError::MissingLandmark {
                landmark: name.to_owned(),
            })
    }

    /// The numeric parameter `key`, or `default` when absent.
    ///
    /// Errors with [`SpecimenError::BadParameter`] when present but not a finite number.
    pub fn number_or(&self, key: &str, default: f64) -> Result<f64, SpecimenError> {
        match self.parameters.get(key) {
            None => Ok(default),
            Some(ParamValue::Number(x)) if x.is_finite() => Ok(*x),
            Some(other) => Err(SpecimenError::BadParameter {
                parameter: key.to_owned(),
                reason: format!("expected a finite number, found {other}"),
            }),
        }
    }

    /// The text parameter `key`, or `default` when absent.
    pub fn text_or<'a>(&'a self, key: &str, default: &'a str) -> Result<&'a str, SpecimenError> {
        match self.parameters.get(key) {
            None => Ok(default),
            Some(ParamValue::Text(s)) => Ok(s),
            Some(other) => Err(SpecimenError::BadParameter {
                parameter: key.to_owned(),
                reason: format!("expected text, found {other}"),
            }),
        }
    }
}

/// What can be wrong with a specimen before any mechanics is done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecimenError {
    /// A landmark the mechanism needs is not in the specimen (or was marked missing, as a
    /// negative tpsDig coordinate). Digitize it, or check its name with `jawlink mechanisms`.
    #[error("landmark `{landmark}` is missing")]
    MissingLandmark {
        /// Canonical landmark name.
        landmark: String,
    },
    /// A landmark is where the mechanism cannot work with it (on top of the joint it turns
    /// about, on a line it must stay off). Check its coordinates, or its name and number
    /// with `jawlink mechanisms` (a swapped pair of landmarks often shows this way).
    #[error("landmark `{landmark}`: {reason}")]
    BadLandmark {
        /// Canonical landmark name.
        landmark: String,
        /// What is wrong with where it is.
        reason: String,
    },
    /// A parameter has the wrong type or an impossible value. The reason says which values
    /// are accepted.
    #[error("parameter `{parameter}`: {reason}")]
    BadParameter {
        /// Parameter key.
        parameter: String,
        /// What is wrong and what is accepted.
        reason: String,
    },
}

/// Why a mechanism could not simulate a specimen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanismError {
    /// The specimen's landmarks or parameters are unusable.
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    /// The linkage built from the landmarks cannot perform the requested motion.
    #[error("{context}: {source}")]
    Linkage {
        /// Where in the simulation (for example `step 14 (7.0% LP shortening)`).
        context: String,
        /// The engine's error.
        source: crate::error::LinkageError,
    },
}

/// A linkage model that the CLI can run: it describes itself and simulates specimens.
///
/// Implementations live in the mechanism crates and are listed once in the CLI's registry.
///
/// ```
/// use linkage_core::mechanism::*;
/// use linkage_core::report::Report;
/// struct Null;
/// impl Mechanism for Null {
///     fn id(&self) -> &str { "null" }
///     fn description(&self) -> &str { "does nothing" }
///     fn landmarks(&self) -> &[LandmarkDef] { &[] }
///     fn parameters(&self) -> &[ParameterDef] { &[] }
///     fn summary_quantities(&self) -> &[Quantity] { &[] }
///     fn step_quantities(&self) -> &[Quantity] { &[] }
///     fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> { Ok(Report::default()) }
/// }
/// assert_eq!(Null.landmark_by_number(1), None);
/// ```
pub trait Mechanism: Send + Sync {
    /// Registry id used in specimen files (`mechanism = "pharyngeal"`).
    fn id(&self) -> &str;
    /// One paragraph: what is modelled, after which source.
    fn description(&self) -> &str;
    /// Landmarks read, in the source's numbering.
    fn landmarks(&self) -> &[LandmarkDef];
    /// Parameters accepted, with defaults.
    fn parameters(&self) -> &[ParameterDef];
    /// Keys of [`Report::summary`] and [`Report::labels`].
    fn summary_quantities(&self) -> &[Quantity];
    /// Keys of the per-step rows of [`Report::steps`].
    fn step_quantities(&self) -> &[Quantity];
    /// Runs the model on one specimen.
    fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError>;

    /// The summary quantities a set whose specimens take the parameters of `set` (a specimen
    /// without landmarks) can report: [`Mechanism::summary_quantities`] less those these
    /// parameters switch off (joint forces when `joint_reactions` is `"none"`), so that no
    /// table carries a column empty in every row. By default all of them.
    ///
    /// ```
    /// # use linkage_core::mechanism::*;
    /// # use linkage_core::report::Report;
    /// struct Null;
    /// impl Mechanism for Null {
    ///     fn id(&self) -> &str { "null" }
    ///     fn description(&self) -> &str { "does nothing" }
    ///     fn landmarks(&self) -> &[LandmarkDef] { &[] }
    ///     fn parameters(&self) -> &[ParameterDef] { &[] }
    ///     fn summary_quantities(&self) -> &[Quantity] { &[] }
    ///     fn step_quantities(&self) -> &[Quantity] { &[] }
    ///     fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> { Ok(Report::default()) }
    /// }
    /// assert!(Null.reported_quantities(&Specimen::new("set")).is_empty());
    /// ```
    fn reported_quantities(&self, set: &Specimen) -> Cow<'_, [Quantity]> {
        let _ = set;
        Cow::Borrowed(self.summary_quantities())
    }

    /// For mechanisms declared in the specimen file (the user-defined four-bar): builds the
    /// configured mechanism from the set's `[linkage]` table. Others return `Ok(None)` and the
    /// CLI rejects a `[linkage]` table for them.
    fn declare(
        &self,
        _declaration: &BTreeMap<String, ParamValue>,
    ) -> Result<Option<Box<dyn Mechanism>>, SpecimenError> {
        Ok(None)
    }

    /// [`Mechanism::simulate`] for callers that read only the summary and labels (a table of
    /// summaries, Monte Carlo replicates): the report may leave out its step rows and
    /// drawing, and must agree with `simulate` on every summary value and label. By default
    /// the full simulation.
    fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        self.simulate(specimen)
    }

    /// [`Mechanism::summarize`] into `report`, reusing its storage: for loops over many
    /// simulations (Monte Carlo replicates), where a fresh report per simulation would cost
    /// as much as the mechanics. On success `report` holds exactly what `summarize` returns;
    /// after an error its content is unspecified. By default `summarize`.
    fn summarize_into(
        &self,
        specimen: &Specimen,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        *report = self.summarize(specimen)?;
        Ok(())
    }

    /// [`Mechanism::summarize_into`] for a caller that reads only the summary keys for which
    /// `wanted` is true (`jawlink run --keys`, Monte Carlo replicates of those keys): the
    /// mechanism may leave out the others and the work only they need. On success `report`
    /// holds every wanted key `summarize` gives, with the same value, and every label; other
    /// summary keys may or may not be there. Errors are those of `summarize`. By default
    /// `summarize_into`.
    ///
    /// ```
    /// # use linkage_core::mechanism::*;
    /// # use linkage_core::report::Report;
    /// struct One;
    /// impl Mechanism for One {
    ///     fn id(&self) -> &str { "one" }
    ///     fn description(&self) -> &str { "reports one" }
    ///     fn landmarks(&self) -> &[LandmarkDef] { &[] }
    ///     fn parameters(&self) -> &[ParameterDef] { &[] }
    ///     fn summary_quantities(&self) -> &[Quantity] { &[] }
    ///     fn step_quantities(&self) -> &[Quantity] { &[] }
    ///     fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> {
    ///         let mut r = Report::default();
    ///         r.push_summary("one", 1.0);
    ///         r.push_summary("two", 2.0);
    ///         Ok(r)
    ///     }
    /// }
    /// let mut r = Report::default();
    /// One.summarize_keys_into(&Specimen::new("s"), &|k| k == "two", &mut r).unwrap();
    /// assert_eq!(r.summary_value("two"), Some(2.0));
    /// ```
    fn summarize_keys_into(
        &self,
        specimen: &Specimen,
        wanted: &dyn Fn(&str) -> bool,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        let _ = wanted;
        self.summarize_into(specimen, report)
    }

    /// The Monte Carlo replicates of `specimen` (digitization error: its landmarks and the
    /// length parameters `lengths` perturbed) with everything that does not change between
    /// replicates resolved once: the parameters, which landmark is which joint, which of the
    /// summary keys `keys` are wanted. Each replicate then costs only its mechanics
    /// ([`ReplicateEvaluator::evaluate`]), where [`Mechanism::summarize_keys_into`] would
    /// re-read the specimen by name. `None` (the default) when the mechanism offers no such
    /// shortcut, or not for this specimen: the caller then runs `summarize_keys_into` on
    /// each perturbed specimen.
    ///
    /// ```
    /// # use linkage_core::mechanism::*;
    /// # use linkage_core::report::Report;
    /// struct Null;
    /// impl Mechanism for Null {
    ///     fn id(&self) -> &str { "null" }
    ///     fn description(&self) -> &str { "does nothing" }
    ///     fn landmarks(&self) -> &[LandmarkDef] { &[] }
    ///     fn parameters(&self) -> &[ParameterDef] { &[] }
    ///     fn summary_quantities(&self) -> &[Quantity] { &[] }
    ///     fn step_quantities(&self) -> &[Quantity] { &[] }
    ///     fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> { Ok(Report::default()) }
    /// }
    /// assert!(Null.prepare_replicates(&Specimen::new("1"), &[], &["kt".into()]).is_none());
    /// ```
    fn prepare_replicates<'a>(
        &'a self,
        specimen: &'a Specimen,
        lengths: &[&str],
        keys: &[Key],
    ) -> Option<Box<dyn ReplicateEvaluator + 'a>> {
        let _ = (specimen, lengths, keys);
        None
    }

    /// The specimen at rest, without its motion: a report whose drawing shows the resting
    /// configuration and whose summary and labels hold what the resting pose alone
    /// determines (link lengths, Grashof type). `jawlink check` shows it when
    /// [`Mechanism::simulate`] fails, so the geometry can still be inspected. By default the
    /// full simulation.
    fn rest(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        self.simulate(specimen)
    }

    /// Anatomical names for some parameters ([`ParameterAlias`]); none by default.
    fn parameter_aliases(&self) -> &[ParameterAlias] {
        &[]
    }

    /// Summary keys that repeat another summary key ([`QuantityAlias`]: the headline `kt`
    /// of a four-bar preset is its `<link>_kt`); none by default. Both keys are in
    /// [`Mechanism::summary_quantities`] and every report, always with the same value.
    fn summary_aliases(&self) -> &[QuantityAlias] {
        &[]
    }

    /// Why `key`, a parameter this mechanism does not list, does not apply to it, when it is
    /// one its kind of mechanism takes under another driver (`input_rotation_deg` for a
    /// muscle-driven four-bar): the error message for a specimen that gives it, naming the
    /// driver. `None` (the default) for keys it knows nothing of.
    fn inapplicable(&self, _key: &str) -> Option<String> {
        None
    }

    /// The landmark with this table number.
    fn landmark_by_number(&self, number: u32) -> Option<&LandmarkDef> {
        self.landmarks().iter().find(|l| l.number == number)
    }

    /// The landmark with this canonical name.
    fn landmark_by_name(&self, name: &str) -> Option<&LandmarkDef> {
        self.landmarks().iter().find(|l| l.name == name)
    }
}

/// One specimen's Monte Carlo replicates, prepared by [`Mechanism::prepare_replicates`]:
/// each call evaluates one perturbed copy of the specimen.
///
/// The contract that keeps it a pure shortcut: [`ReplicateEvaluator::evaluate`] gives, bit
/// for bit, the values [`Mechanism::summarize_keys_into`] gives the specimen with those
/// landmark positions and lengths (the wanted keys being `keys`), and the same error when
/// that fails. Mechanism crates test this on every bundled specimen;
/// [`conformance_problems`] checks it on the unperturbed specimen.
pub trait ReplicateEvaluator: Send {
    /// The summary values of one replicate: the specimen with every landmark at
    /// `landmarks` (all of the specimen's landmarks, in its order: that of
    /// [`Specimen::landmarks`]) and the length parameters named at preparation set to
    /// `lengths` (in that order). Writes the value of each key asked for at preparation into
    /// `values` (same order and length), NaN where the replicate gives no value; after an
    /// error `values` is all NaN.
    fn evaluate(
        &mut self,
        landmarks: &[Point],
        lengths: &[f64],
        values: &mut [f64],
    ) -> Result<(), MechanismError>;
}

/// Whether `unit` is a length: the specimen's length unit `"length"`, or a length unit named
/// outright (`"mm"`, `"cm"`, `"m"`, `"µm"`, `"in"`, …), so that a parameter is recognized as a
/// length by its dimension whatever unit it is declared in (Monte Carlo perturbs it as one).
///
/// ```
/// use linkage_core::mechanism::is_length_unit;
/// assert!(is_length_unit("length") && is_length_unit("cm") && is_length_unit("mm"));
/// assert!(!is_length_unit("deg") && !is_length_unit("N") && !is_length_unit(""));
/// ```
pub fn is_length_unit(unit: &str) -> bool {
    matches!(
        unit.trim(),
        "length"
            | "m"
            | "dm"
            | "cm"
            | "mm"
            | "um"
            | "µm"
            | "μm"
            | "nm"
            | "in"
            | "inch"
            | "inches"
            | "ft"
            | "px"
            | "pixel"
            | "pixels"
    )
}

/// Checks that a mechanism keeps the promises the CLI and writers rely on, on one specimen it
/// can simulate: unique landmark numbers and names, unique parameter keys, every summary,
/// label and step key described by a [`Quantity`], step rows aligned with their keys, the
/// first step column being the driver, and [`Mechanism::summarize`] and
/// [`Mechanism::summarize_into`] (into a report already used) giving `simulate`'s summary and
/// labels exactly. Returns the problems found (empty when it conforms).
///
/// Every mechanism crate runs this on its fixtures, and the CLI on every registry entry.
///
/// ```
/// use linkage_core::mechanism::*;
/// use linkage_core::report::Report;
/// struct Null;
/// impl Mechanism for Null {
///     fn id(&self) -> &str { "null" }
///     fn description(&self) -> &str { "reports an undocumented key" }
///     fn landmarks(&self) -> &[LandmarkDef] { &[] }
///     fn parameters(&self) -> &[ParameterDef] { &[] }
///     fn summary_quantities(&self) -> &[Quantity] { &[] }
///     fn step_quantities(&self) -> &[Quantity] { &[] }
///     fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> {
///         let mut r = Report::default();
///         r.push_summary("kt", 1.0);
///         Ok(r)
///     }
/// }
/// let problems = conformance_problems(&Null, &Specimen::new("1"));
/// assert!(problems.iter().any(|p| p.contains("`kt`")));
/// ```
pub fn conformance_problems(mechanism: &dyn Mechanism, specimen: &Specimen) -> Vec<String> {
    use std::collections::BTreeSet;
    let mut problems = Vec::new();
    let mut duplicates = |what: &str, items: Vec<String>| {
        let mut seen = BTreeSet::new();
        for item in items {
            if !seen.insert(item.clone()) {
                problems.push(format!("duplicate {what} {item}"));
            }
        }
    };
    duplicates(
        "landmark number",
        mechanism
            .landmarks()
            .iter()
            .map(|l| l.number.to_string())
            .collect(),
    );
    duplicates(
        "landmark name",
        mechanism
            .landmarks()
            .iter()
            .map(|l| l.name.to_string())
            .collect(),
    );
    duplicates(
        "parameter",
        mechanism
            .parameters()
            .iter()
            .map(|p| p.key.to_string())
            .collect(),
    );
    let report = match mechanism.simulate(specimen) {
        Ok(r) => r,
        Err(e) => {
            problems.push(format!("specimen {} does not simulate: {e}", specimen.id));
            return problems;
        }
    };
    let summary_keys: BTreeSet<&str> = mechanism
        .summary_quantities()
        .iter()
        .map(|q| q.key.as_ref())
        .collect();
    let step_keys: BTreeSet<&str> = mechanism
        .step_quantities()
        .iter()
        .map(|q| q.key.as_ref())
        .collect();
    for (key, value) in &report.summary {
        if !summary_keys.contains(key.as_ref()) {
            problems.push(format!("summary key `{key}` has no Quantity"));
        }
        if !value.is_finite() {
            problems.push(format!("summary `{key}` is not finite"));
        }
    }
    for a in mechanism.summary_aliases() {
        if !summary_keys.contains(a.alias.as_ref()) || !summary_keys.contains(a.key.as_ref()) {
            problems.push(format!(
                "alias `{}` of `{}`: both must be summary quantities",
                a.alias, a.key
            ));
        }
        let value = |k: &str| report.summary_value(k).map(f64::to_bits);
        if value(&a.alias) != value(&a.key) {
            problems.push(format!(
                "alias `{}` and `{}` differ in the report",
                a.alias, a.key
            ));
        }
    }
    for (key, _) in &report.labels {
        if !summary_keys.contains(key.as_ref()) {
            problems.push(format!("label `{key}` has no Quantity"));
        }
    }
    for key in report.step_keys.iter() {
        if !step_keys.contains(key.as_ref()) {
            problems.push(format!("step key `{key}` has no Quantity"));
        }
    }
    for (i, row) in report.steps.iter().enumerate() {
        if row.len() != report.step_keys.len() {
            problems.push(format!(
                "step {i} has {} cells for {} keys",
                row.len(),
                report.step_keys.len()
            ));
        }
        if row.iter().flatten().any(|v| !v.is_finite()) {
            problems.push(format!("step {i} holds a non-finite cell"));
        }
    }
    // The summary paths agree with `simulate`, `summarize_into` also into a used report.
    let mut reused = report.clone();
    let summaries = [
        ("summarize", mechanism.summarize(specimen)),
        (
            "summarize_into",
            mechanism
                .summarize_into(specimen, &mut reused)
                .map(|()| reused),
        ),
    ];
    for (how, result) in summaries {
        match result {
            Err(e) => problems.push(format!("{how} fails where simulate does not: {e}")),
            Ok(r) if r.summary != report.summary || r.labels != report.labels => {
                problems.push(format!("{how} differs from simulate's summary or labels"));
            }
            Ok(_) => {}
        }
    }
    // Each key alone, and every other key, through `summarize_keys_into` (into a used
    // report): the wanted values exactly, and every label.
    let keys: Vec<&str> = report.summary.iter().map(|(k, _)| k.as_ref()).collect();
    let mut reused = report.clone();
    let selections =
        keys.iter()
            .map(|k| vec![*k])
            .chain([keys.iter().step_by(2).copied().collect()]);
    for wanted in selections {
        let result = mechanism.summarize_keys_into(specimen, &|k| wanted.contains(&k), &mut reused);
        if let Err(e) = result {
            problems.push(format!(
                "summarize_keys_into fails where simulate does not: {e}"
            ));
            continue;
        }
        for k in &wanted {
            let bits = |r: &Report| r.summary_value(k).map(f64::to_bits);
            if bits(&reused) != bits(&report) {
                problems.push(format!(
                    "summarize_keys_into `{k}` differs from simulate's summary"
                ));
            }
        }
        if reused.labels != report.labels {
            problems.push("summarize_keys_into differs from simulate's labels".into());
        }
    }
    // Replicates prepared once, when offered, give the unperturbed specimen's values exactly.
    let positions: Vec<Point> = specimen.landmarks.values().copied().collect();
    let all: Vec<Key> = report.summary.iter().map(|(k, _)| k.clone()).collect();
    let selections = all
        .iter()
        .map(|k| vec![k.clone()])
        .chain([all.clone(), all.iter().step_by(2).cloned().collect()]);
    for keys in selections {
        let Some(mut prepared) = mechanism.prepare_replicates(specimen, &[], &keys) else {
            break;
        };
        let mut values = vec![0.0; keys.len()];
        if let Err(e) = prepared.evaluate(&positions, &[], &mut values) {
            problems.push(format!(
                "prepare_replicates fails where simulate does not: {e}"
            ));
            continue;
        }
        for (k, v) in keys.iter().zip(&values) {
            let want = report.summary_value(k).unwrap_or(f64::NAN);
            if v.to_bits() != want.to_bits() {
                problems.push(format!(
                    "prepare_replicates `{k}` gives {v}, simulate {want}"
                ));
            }
        }
    }
    problems
}
