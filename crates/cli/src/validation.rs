//! Checks a set against its mechanism and turns raw specimens into [`Specimen`]s: landmark
//! keys (names or numbers) resolved, unknown keys rejected with the closest name, parameters
//! merged (set, then specimen, then `--param`).

use std::collections::BTreeMap;
use std::sync::Arc;

use linkage_core::geometry::Point;
use linkage_core::mechanism::{Key, Mechanism, ParamValue, Parameters, Specimen};

use crate::params::Override;
use crate::registry::{self, MechanismRef};
use formats::Failure;
use formats::error::suggest;
use formats::set::{FileLandmark, Loc, RawLandmark, RawParam, RawSpecimen, SetHeader, SourceFile};

/// A set whose header has been checked: the mechanism to run and the merged set parameters.
#[derive(Debug, Clone)]
pub struct PreparedSet {
    /// The set's header as read.
    pub header: SetHeader,
    /// The mechanism (registered or declared).
    pub mechanism: MechanismRef,
    /// Landmark names in numbering order (tpsDig points map onto these by position).
    landmark_order: Vec<String>,
    /// Set parameters after `--param`, before specimen overrides.
    set_parameters: Parameters,
    /// `--param` overrides by the mechanism's keys (applied after specimen parameters).
    overrides: Vec<(Key, ParamValue)>,
    /// The landmark map of this set's mechanism, resolved against it.
    map: Option<ResolvedMap>,
    /// Whether the set was already warned about a role-named length ([`warn_role_names`]).
    role_warning: Arc<std::sync::atomic::AtomicBool>,
    /// Whether the set was already warned about a landmark at tpsDig's (-1, -1) marker.
    marker_warning: Arc<std::sync::atomic::AtomicBool>,
    /// The names the mechanism's parameters are given by, for one lookup per parameter.
    names: ParameterNames,
    /// A table's parameter columns as its first good row resolved them ([`TableColumns`]).
    columns: TableColumns,
    /// The summary quantities reported when not all are: those the set's parameters switch
    /// on ([`Mechanism::reported_quantities`]), narrowed by `--keys`
    /// ([`PreparedSet::select_keys`]).
    selected: Option<Arc<[linkage_core::mechanism::Quantity]>>,
}

/// A parameter table's columns resolved once, for the rows after the first: every row of a
/// table shares its header's keys (the same `Arc`s, kept alive here, so a row matches by
/// pointer), and the same keys resolve the same way. Rows whose keys are not the header's
/// (TOML specimens, another file) take the full [`merge_parameters`].
#[derive(Debug, Default)]
struct TableColumns(std::sync::OnceLock<ResolvedColumns>);

/// [`TableColumns`]' content: the keys as given and each one's mechanism key (`None` for
/// another mapped mechanism's parameter).
#[derive(Debug)]
struct ResolvedColumns {
    given: Vec<Arc<str>>,
    keys: Vec<Option<Key>>,
}

// A copy of a set (another mechanism's, say) resolves its columns afresh.
impl Clone for TableColumns {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl TableColumns {
    /// Inserts `given` into `out` when its keys are the remembered header's; `false` (and
    /// `out` untouched) otherwise.
    fn merge(&self, given: &[RawParam], out: &mut Parameters) -> bool {
        let Some(c) = self.0.get() else {
            return false;
        };
        let same = c.given.len() == given.len()
            && c.given
                .iter()
                .zip(given)
                .all(|(k, p)| Arc::ptr_eq(k, &p.key.value));
        if !same {
            return false;
        }
        out.reserve(given.len());
        for (key, p) in c.keys.iter().zip(given) {
            if let Some(key) = key {
                out.insert(key.clone(), p.value.clone());
            }
        }
        true
    }

    /// Remembers how `given`, which [`merge_parameters`] has just merged without error,
    /// resolves.
    fn remember(&self, given: &[RawParam], resolve: impl Fn(&str) -> Option<Key>) {
        if self.0.get().is_none() {
            let _ = self.0.set(ResolvedColumns {
                given: given.iter().map(|p| p.key.value.clone()).collect(),
                keys: given.iter().map(|p| resolve(&p.key.value)).collect(),
            });
        }
    }
}

/// Every name a mechanism's parameters can be given by (their keys and anatomical aliases),
/// with the key each stands for: a specimen's parameters are resolved by one hash lookup
/// each instead of a scan of the mechanism's tables.
#[derive(Debug, Clone)]
struct ParameterNames(foldhash::HashMap<String, ParameterName>);

/// What one name of a parameter stands for.
#[derive(Debug, Clone)]
struct ParameterName {
    key: Key,
    /// A length given by its engineering role where it has an anatomical name
    /// ([`warn_role_names`]).
    role_named: bool,
}

impl ParameterNames {
    fn of(m: &dyn Mechanism) -> Self {
        let aliases = m.parameter_aliases();
        let role_named = |key: &str| {
            aliases
                .iter()
                .any(|a| a.key == key && a.alias != "fixed_length")
        };
        let mut names = foldhash::HashMap::default();
        for p in m.parameters() {
            let name = ParameterName {
                key: p.key.clone(),
                role_named: role_named(&p.key),
            };
            names.insert(p.key.to_string(), name);
        }
        for a in aliases {
            // A key wins over an alias spelt the same.
            names
                .entry(a.alias.to_string())
                .or_insert_with(|| ParameterName {
                    key: a.key.clone(),
                    role_named: false,
                });
        }
        Self(names)
    }

    /// The parameter `name` names: itself, or the key an anatomical alias stands for
    /// (`maxilla_length` → `coupler_length`).
    fn find(&self, name: &str) -> Option<&ParameterName> {
        self.0.get(name)
    }

    /// [`ParameterNames::find`]; `Err` is the help for an unknown name (the closest known
    /// key or alias of `m`).
    fn get(&self, m: &dyn Mechanism, name: &str) -> Result<&ParameterName, String> {
        self.find(name)
            .ok_or_else(|| unknown_parameter_help(m, name))
    }
}

/// A mechanism's landmark map resolved against the mechanism: which file landmark is each
/// of its landmarks.
#[derive(Debug, Clone)]
struct ResolvedMap {
    /// The map's file (for errors).
    source: Arc<SourceFile>,
    /// The map file's name of the table, `[map.<id>]`.
    table: String,
    /// Mechanism landmark (canonical name) → file landmark, with the map line's location.
    entries: Vec<(String, FileLandmark, Loc)>,
    /// Parameters of the map's other mechanisms: a set or specimen parameter only they
    /// know is theirs, not an error here.
    others: std::collections::BTreeSet<String>,
    /// Where each entry's landmark sits among a file's, as its first good specimen had them.
    layout: KeyLayout,
}

/// The landmark keys of a file's first good specimen (every row of a wide table shares its
/// header's keys: the same `Arc`s) and the position of each map entry's landmark among
/// them, so that the rows after it take their landmarks by position, not by a search.
#[derive(Debug, Default)]
struct KeyLayout(std::sync::OnceLock<(Vec<Arc<str>>, Vec<usize>)>);

// A copy of a set (another mechanism's, say) finds its layout afresh.
impl Clone for KeyLayout {
    fn clone(&self) -> Self {
        Self::default()
    }
}

// What the writers read of a set.
impl formats::write::WrittenSet for PreparedSet {
    fn header(&self) -> &SetHeader {
        &self.header
    }

    fn mechanism(&self) -> &dyn Mechanism {
        PreparedSet::mechanism(self)
    }

    fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
        PreparedSet::summary_quantities(self)
    }

    fn label(&self) -> &str {
        PreparedSet::label(self)
    }
}

impl PreparedSet {
    /// The set's label in outputs: its file name.
    pub fn label(&self) -> &str {
        &self.header.source.name
    }

    /// The mechanism.
    pub fn mechanism(&self) -> &dyn Mechanism {
        self.mechanism.get()
    }

    /// The summary quantities this run reports for the set, in the mechanism's order: the
    /// mechanism's, less those the set's parameters switch off (joint forces without
    /// `joint_reactions`) and those `--keys` leaves out.
    pub fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
        match &self.selected {
            Some(q) => q,
            None => self.mechanism().summary_quantities(),
        }
    }

    /// Reports only these summary keys (`--keys`; keys the mechanism lacks are skipped).
    pub fn select_keys(&mut self, keys: &[String]) {
        let quantities = self.summary_quantities();
        let selected: Vec<_> = quantities
            .iter()
            .filter(|q| keys.iter().any(|k| q.key == k.as_str()))
            .cloned()
            .collect();
        self.selected = Some(selected.into());
    }

    /// Whether the set reports summary key `key` ([`Self::select_keys`]).
    pub fn reports(&self, key: &str) -> bool {
        self.selected
            .as_ref()
            .is_none_or(|q| q.iter().any(|q| q.key == key))
    }

    /// Drops from `report` the summary values and labels the set does not report
    /// ([`Self::select_keys`]); nothing without a selection.
    pub fn keep_selected(&self, report: &mut linkage_core::report::Report) {
        if self.selected.is_some() {
            report.summary.retain(|(k, _)| self.reports(k));
            report.labels.retain(|(k, _)| self.reports(k));
        }
    }
}

/// Looks up the mechanism and checks the set parameters and overrides.
///
/// An unknown mechanism is a fatal failure; a bad parameter fails the whole set.
pub fn prepare(
    registry: &'static [&'static dyn Mechanism],
    header: SetHeader,
    overrides: &[Override],
) -> Result<PreparedSet, Failure> {
    let src = Arc::clone(&header.source);
    let id = &header.mechanism;
    // A set may name its own declared linkage as its mechanism (`mechanism = "<its id>"`,
    // as `jawlink import` writes it): the declaring mechanism builds it.
    let declares_itself = header
        .linkage
        .as_ref()
        .is_some_and(|d| matches!(d.value.get("id"), Some(ParamValue::Text(t)) if *t == id.value));
    let lookup = if declares_itself {
        registry::DECLARING_ID
    } else {
        id.value.as_str()
    };
    let registered = registry::find(registry, lookup).ok_or_else(|| {
        let ids: Vec<&str> = registry.iter().map(|m| m.id()).collect();
        let hint = match formats::error::closest(&id.value, ids.iter().copied()) {
            Some(k) => format!(
                "did you mean `{k}`? known mechanisms: {}",
                registry::known_ids(registry)
            ),
            None => format!("known mechanisms: {}", registry::known_ids(registry)),
        };
        let hint = format!(
            "{hint}; a linkage declared in a file runs with `--linkage FILE` (docs/oral-hyoid.md)"
        );
        Failure::fatal(
            &src,
            id.loc.clone(),
            format!("unknown mechanism `{}`", id.value),
        )
        .with_help(hint)
    })?;
    let mechanism = match &header.linkage {
        None => MechanismRef::Registered(registered),
        Some(decl) => match registered.declare(&decl.value) {
            Ok(Some(m)) => MechanismRef::Declared(Arc::from(m)),
            Ok(None) => {
                return Err(Failure::new(
                    &src,
                    decl.loc.clone(),
                    format!("mechanism `{}` does not take a `[linkage]` table", id.value),
                )
                .with_help(format!(
                    "a set declares its own linkage with `mechanism = \"{}\"` (or its id)",
                    registry::DECLARING_ID
                )));
            }
            Err(e) => {
                return Err(Failure::new(
                    &src,
                    decl.loc.clone(),
                    format!("[linkage]: {e}"),
                ));
            }
        },
    };
    let m = mechanism.get();
    let map = match &header.map {
        Some(map) => Some(resolve_map(registry, m, map)?),
        None => None,
    };
    let mut order: Vec<_> = m.landmarks().iter().collect();
    order.sort_by_key(|l| l.number);
    let landmark_order = order.iter().map(|l| l.name.to_string()).collect();
    let names = ParameterNames::of(m);
    let theirs = |key: &str| another_mechanisms(map.as_ref(), &names, key);
    let role_warning = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let mut set_parameters = Parameters::new();
    merge_parameters(
        m,
        &names,
        &src,
        &header.parameters,
        &theirs,
        &role_warning,
        &mut set_parameters,
    )?;
    let mut checked = Vec::with_capacity(overrides.len());
    for o in overrides.iter().filter(|o| !theirs(&o.key)) {
        let key = names
            .get(m, &o.key)
            .map(|n| n.key.clone())
            .map_err(|help| match m.inapplicable(&o.key) {
                Some(why) => Failure::new(&src, Loc::Unknown, format!("--param `{}` {why}", o.key)),
                None => Failure::new(
                    &src,
                    Loc::Unknown,
                    format!(
                        "--param: unknown parameter `{}` for mechanism `{}`",
                        o.key,
                        m.id()
                    ),
                )
                .with_help(help),
            })?;
        warn_role_names(m, &src, &[o.key.as_str()], &role_warning);
        checked.push((key, o.value.clone()));
    }
    // The columns this set's parameters switch off (joint forces without reactions) are
    // not reported: no output carries a column empty in every row.
    let mut at_set_level = Specimen::new(String::new());
    at_set_level.parameters = set_parameters.clone();
    for (key, value) in &checked {
        at_set_level.parameters.insert(key.clone(), value.clone());
    }
    let selected = match mechanism.get().reported_quantities(&at_set_level) {
        std::borrow::Cow::Owned(q) => Some(q.into()),
        std::borrow::Cow::Borrowed(_) => None,
    };
    Ok(PreparedSet {
        header,
        mechanism,
        landmark_order,
        set_parameters,
        overrides: checked,
        map,
        role_warning,
        marker_warning: Arc::default(),
        names,
        columns: TableColumns::default(),
        selected,
    })
}

/// Resolves the map's table for `m` against `m`'s landmarks: every key must be one of its
/// landmarks (by name or number), each at most once.
fn resolve_map(
    registry: &'static [&'static dyn Mechanism],
    m: &dyn Mechanism,
    map: &formats::set::LandmarkMap,
) -> Result<ResolvedMap, Failure> {
    let src = &map.source;
    let table = map
        .mechanisms
        .iter()
        .find(|t| t.mechanism.value == m.id())
        .ok_or_else(|| {
            Failure::fatal(
                src,
                Loc::Unknown,
                format!("the landmark map has no `[map.{}]` table", m.id()),
            )
        })?;
    let names: Vec<&str> = m.landmarks().iter().map(|d| d.name.as_ref()).collect();
    let mut entries: Vec<(String, FileLandmark, Loc)> = Vec::with_capacity(table.entries.len());
    for e in &table.entries {
        let name = resolve_landmark(m, &e.landmark.value).ok_or_else(|| {
            Failure::fatal(
                src,
                e.landmark.loc.clone(),
                format!(
                    "[map.{}]: `{}` is not a landmark of mechanism `{}`",
                    m.id(),
                    e.landmark.value,
                    m.id()
                ),
            )
            .with_help(suggest(&e.landmark.value, "landmark", &names))
        })?;
        if entries.iter().any(|(n, _, _)| *n == name) {
            return Err(Failure::fatal(
                src,
                e.landmark.loc.clone(),
                format!("[map.{}]: landmark `{name}` is mapped twice", m.id()),
            ));
        }
        entries.push((name, e.file.value.clone(), e.file.loc.clone()));
    }
    let others = map
        .mechanisms
        .iter()
        .filter(|t| t.mechanism.value != m.id())
        .filter_map(|t| registry::find(registry, &t.mechanism.value))
        .flat_map(|o| o.parameters().iter().map(|p| p.key.to_string()))
        .collect();
    Ok(ResolvedMap {
        source: Arc::clone(src),
        table: format!("[map.{}]", m.id()),
        entries,
        others,
        layout: KeyLayout::default(),
    })
}

/// Whether `key` is a parameter only another mechanism of the landmark map knows: given to
/// the set for that mechanism, not an error here.
fn another_mechanisms(map: Option<&ResolvedMap>, names: &ParameterNames, key: &str) -> bool {
    map.is_some_and(|r| r.others.contains(key)) && names.find(key).is_none()
}

/// The help for a parameter `key` the mechanism does not know: its closest key or alias.
fn unknown_parameter_help(m: &dyn Mechanism, key: &str) -> String {
    let keys: Vec<&str> = m
        .parameters()
        .iter()
        .map(|p| p.key.as_ref())
        .chain(m.parameter_aliases().iter().map(|a| a.alias.as_ref()))
        .collect();
    suggest(key, "parameter", &keys)
}

/// Says once per set, on stderr, which lengths were given by engineering role where the
/// mechanism has anatomical names for them: published tables name the roles differently
/// (labrid papers call the oral jaw's nasal the coupler, jawlink the maxilla), so a copied
/// table could be silently swapped.
fn warn_role_names(
    m: &dyn Mechanism,
    src: &formats::set::SourceFile,
    keys: &[&str],
    warned: &std::sync::atomic::AtomicBool,
) {
    if warned.load(std::sync::atomic::Ordering::Relaxed) {
        return;
    }
    let named: Vec<String> = keys
        .iter()
        .filter_map(|key| {
            let a = m
                .parameter_aliases()
                .iter()
                .find(|a| a.key == *key && a.alias != "fixed_length")?;
            Some(format!(
                "`{key}` is the {}",
                a.alias.trim_end_matches("_length").replace('_', " ")
            ))
        })
        .collect();
    if named.is_empty() || warned.swap(true, std::sync::atomic::Ordering::Relaxed) {
        return;
    }
    say!(
        "warning: {}: lengths given by jawlink's engineering roles in mechanism `{}`: {}. \
         Published tables may name roles differently (labrid papers call the oral jaw's nasal the coupler \
         and its maxilla the output): give the anatomical names (`jawlink mechanisms`) to be sure",
        src.name,
        m.id(),
        named.join(", ")
    );
}

/// Adds the parameters given at one level (a set's or a specimen's) to `out`, checked and
/// keyed by the mechanism's keys; a parameter given under both its key and its alias is an
/// error.
fn merge_parameters<'n>(
    m: &dyn Mechanism,
    names: &'n ParameterNames,
    src: &Arc<formats::set::SourceFile>,
    given: &[RawParam],
    theirs: &dyn Fn(&str) -> bool,
    role_warning: &std::sync::atomic::AtomicBool,
    out: &mut Parameters,
) -> Result<(), Failure> {
    let mut written: Vec<(&'n str, &str)> = Vec::with_capacity(given.len());
    out.reserve(given.len());
    let mut role_named = false;
    for p in given.iter().filter(|p| !theirs(&p.key.value)) {
        let name =
            names
                .get(m, &p.key.value)
                .map_err(|help| match m.inapplicable(&p.key.value) {
                    Some(why) => Failure::new(
                        src,
                        p.key.loc.clone(),
                        format!("parameter `{}` {why}", p.key.value),
                    ),
                    None => Failure::new(
                        src,
                        p.key.loc.clone(),
                        format!("unknown parameter `{}`", p.key.value),
                    )
                    .with_help(help),
                })?;
        let key = name.key.as_ref();
        role_named |= name.role_named;
        if let Some((_, first)) = written.iter().find(|(k, _)| *k == key) {
            return Err(Failure::new(
                src,
                p.key.loc.clone(),
                format!(
                    "`{}` and `{first}` are the same parameter (`{key}`): give it once",
                    p.key.value
                ),
            ));
        }
        written.push((key, &p.key.value));
        out.insert(name.key.clone(), p.value.clone());
    }
    if role_named {
        let given: Vec<&str> = written.iter().map(|(_, g)| *g).collect();
        warn_role_names(m, src, &given, role_warning);
    }
    Ok(())
}

/// Resolves one specimen against its prepared set.
pub fn specimen(set: &PreparedSet, raw: &RawSpecimen) -> Result<Specimen, Failure> {
    let src = &set.header.source;
    let m = set.mechanism();
    let fail = |loc: &Loc, msg: String| Failure::new(src, loc.clone(), msg).for_specimen(&raw.id);
    let mut out = Specimen::new(raw.id.clone());
    if let Some(map) = &set.map {
        out.landmarks = mapped_landmarks(set, map, raw)?;
    }
    let mut seen = std::collections::BTreeSet::new();
    for l in raw.landmarks.iter().filter(|_| set.map.is_none()) {
        let key: &str = &l.key.value;
        let name = if set.header.positional {
            let i: usize = key.parse().unwrap_or(0);
            set.landmark_order
                .get(i.wrapping_sub(1))
                .cloned()
                .ok_or_else(|| {
                    fail(
                        &l.key.loc,
                        format!(
                            "landmark {i} is beyond the {} landmarks of mechanism `{}`",
                            set.landmark_order.len(),
                            m.id()
                        ),
                    )
                    .with_help(
                        "a digitization scheme with more landmarks than the mechanism needs a \
                         landmark map (`--map`) that says which of its landmarks are the \
                         mechanism's (docs/specimen-sets.md#landmark-maps)",
                    )
                })?
        } else {
            resolve_landmark(m, key).ok_or_else(|| {
                let names: Vec<&str> = m.landmarks().iter().map(|d| d.name.as_ref()).collect();
                fail(
                    &l.key.loc,
                    format!("unknown landmark `{key}` for mechanism `{}`", m.id()),
                )
                .with_help(suggest(key, "landmark", &names))
            })?
        };
        if !seen.insert(name.clone()) {
            return Err(fail(
                &l.key.loc,
                format!("landmark `{name}` is given twice"),
            ));
        }
        if let Some([x, y]) = l.at {
            out.landmarks.insert(name, Point::new(x, y));
        }
    }
    // A tpsDig file notes its own markers (`formats::tps`); other files are streamed, so the
    // first one is named here.
    if !set.header.positional {
        warn_missing_marker(set, &raw.id, &out.landmarks);
    }
    out.parameters = set.set_parameters.clone();
    if !set.columns.merge(&raw.parameters, &mut out.parameters) {
        let theirs = |key: &str| another_mechanisms(set.map.as_ref(), &set.names, key);
        merge_parameters(
            m,
            &set.names,
            src,
            &raw.parameters,
            &theirs,
            &set.role_warning,
            &mut out.parameters,
        )
        .map_err(|f| f.for_specimen(&raw.id))?;
        set.columns.remember(&raw.parameters, |key| {
            (!theirs(key))
                .then(|| set.names.find(key).map(|n| n.key.clone()))
                .flatten()
        });
    }
    for (key, value) in &set.overrides {
        out.parameters.insert(key.clone(), value.clone());
    }
    Ok(out)
}

/// Warns once per set when a landmark sits at exactly (-1, -1), tpsDig's missing-landmark
/// marker, which a converted file carries as a coordinate (a lake's KTs of 0.19 to 23.5 came
/// from such landmarks).
fn warn_missing_marker(set: &PreparedSet, id: &str, landmarks: &BTreeMap<String, Point>) {
    use std::sync::atomic::Ordering;
    let Some((name, _)) = landmarks.iter().find(|(_, p)| p.x == -1.0 && p.y == -1.0) else {
        return;
    };
    if set.marker_warning.swap(true, Ordering::Relaxed) {
        return;
    }
    say!(
        "warning: {}: specimen `{id}`: landmark `{name}` is at exactly (-1, -1), tpsDig's missing-landmark marker, and is read as a coordinate (further ones in this file are not listed); if it marks a missing landmark, leave its cells empty",
        set.label()
    );
}

/// The mechanism's landmarks of a mapped specimen: each map line's file landmark looked up
/// among the specimen's (a file landmark marked missing leaves the mechanism's missing; one
/// the file lacks, or gives twice, is an error naming both the map line and the specimen).
fn mapped_landmarks(
    set: &PreparedSet,
    map: &ResolvedMap,
    raw: &RawSpecimen,
) -> Result<BTreeMap<String, Point>, Failure> {
    let src = &set.header.source;
    let mut out = BTreeMap::new();
    if let Some((keys, at)) = map.layout.0.get() {
        let same = keys.len() == raw.landmarks.len()
            && keys
                .iter()
                .zip(&raw.landmarks)
                .all(|(k, l)| Arc::ptr_eq(k, &l.key.value));
        if same {
            for ((name, _, _), &i) in map.entries.iter().zip(at) {
                if let Some([x, y]) = raw.landmarks[i].at {
                    out.insert(name.clone(), Point::new(x, y));
                }
            }
            return Ok(out);
        }
    }
    let mut positions = Vec::with_capacity(map.entries.len());
    // Each key parsed once, not once per map line.
    let keys: Vec<(Option<u32>, &str)> = raw
        .landmarks
        .iter()
        .map(|l| {
            let k = l.key.value.trim();
            (k.parse().ok(), k)
        })
        .collect();
    for (name, file, map_loc) in &map.entries {
        let mut found = raw
            .landmarks
            .iter()
            .zip(&keys)
            .enumerate()
            .filter(|(_, (_, (number, key)))| match file {
                FileLandmark::Number(n) => *number == Some(*n),
                FileLandmark::Name(s) => s == key,
            })
            .map(|(i, (l, _))| (i, l));
        let Some((i, l)) = found.next() else {
            let (line, _) = match map_loc {
                Loc::Span(r) => map.source.line_col(r.start).unwrap_or((0, 0)),
                _ => (0, 0),
            };
            return Err(Failure::new(
                src,
                raw.loc.clone(),
                format!(
                    "the landmark map {}:{line} {} says `{name}` is landmark {file}, which this specimen lacks ({})",
                    map.source.name,
                    map.table,
                    file_landmarks(&raw.landmarks),
                ),
            )
            .for_specimen(&raw.id));
        };
        if let Some((_, again)) = found.next() {
            return Err(Failure::new(
                src,
                again.key.loc.clone(),
                format!("landmark {file} (mapped to `{name}`) is given twice"),
            )
            .for_specimen(&raw.id));
        }
        positions.push(i);
        if let Some([x, y]) = l.at {
            out.insert(name.clone(), Point::new(x, y));
        }
    }
    let keys = raw.landmarks.iter().map(|l| Arc::clone(&l.key.value));
    let _ = map.layout.0.set((keys.collect(), positions));
    Ok(out)
}

/// What landmarks a specimen has, for an error: a count when numbered, else their names.
fn file_landmarks(landmarks: &[RawLandmark]) -> String {
    if landmarks.iter().all(|l| l.key.value.parse::<u32>().is_ok()) {
        return format!("it has {} landmarks", landmarks.len());
    }
    let names: Vec<&str> = landmarks.iter().map(|l| &*l.key.value).collect();
    let shown = names
        .iter()
        .take(12)
        .copied()
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > 12 {
        format!("it has {}, … ({} in all)", shown, names.len())
    } else {
        format!("it has {shown}")
    }
}

/// The canonical name for a landmark key: a name, or a number of the mechanism's table.
pub fn resolve_landmark(m: &dyn Mechanism, key: &str) -> Option<String> {
    if let Some(l) = m.landmark_by_name(key) {
        return Some(l.name.to_string());
    }
    let n: u32 = key.trim().parse().ok()?;
    m.landmark_by_number(n).map(|l| l.name.to_string())
}
