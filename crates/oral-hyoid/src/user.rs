//! User-declared four-bars: a set-level `[linkage]` table names the joints and links, the
//! opening sense, the driver, tracked points and the outputs (format in `docs/oral-hyoid.md`).

use std::borrow::Cow;
use std::collections::BTreeMap;

use linkage_core::fourbar::Link;
use linkage_core::mechanism::{
    Key, LandmarkDef, Mechanism, MechanismError, ParamValue, ParameterAlias, ParameterDef,
    Quantity, QuantityAlias, ReplicateEvaluator, Specimen, SpecimenError,
};
use linkage_core::report::Report;

use crate::construct::LENGTH_KEYS;
use crate::error::bad_parameter;
use crate::generic::GENERIC_ID;
use crate::model::{
    FourBarModel, Opening, ReportedLink, Shortening, ShorteningDriver, TrackedPoint,
};

/// Every key a `[linkage]` table may hold.
pub const DECLARATION_KEYS: [&str; 23] = [
    "id",
    "name",
    "description",
    "joints",
    "joint_meanings",
    "links",
    "opening",
    "driver",
    "input_rotation_deg",
    "muscle",
    "muscle_origin",
    "muscle_insertion",
    "muscle_insertion_link",
    "shortening",
    "shortening_parameter",
    "points",
    "point_links",
    "report",
    "report_as",
    "kt_sign",
    "muscle_origin_meaning",
    "muscle_insertion_meaning",
    "point_meanings",
];

/// A four-bar declared in a specimen file's `[linkage]` table: named joints (landmarks 1–4
/// in loop order from the input pivot), named links, an anatomical opening sense, a
/// rotation or muscle driver, tracked points and chosen outputs. Built by
/// [`crate::GenericFourBar`]'s [`Mechanism::declare`]; the oral, opercular and hyoid presets
/// are the same engine with fixed declarations.
#[derive(Debug, Clone, PartialEq)]
pub struct UserFourBar {
    id: String,
    description: String,
    model: FourBarModel,
    aliases: Vec<ParameterAlias>,
    /// The headline keys (`kt`, …) and the reported link's keys they repeat.
    summary_aliases: Vec<QuantityAlias>,
    /// Parameters of a four-bar that this one's driver does not use (the input rotation of a
    /// muscle-driven one; link lengths where landmarks are needed): an error when given.
    inapplicable: Vec<Key>,
    /// Why they do not apply: the driver, in words.
    driver_words: String,
}

/// Whether `id` can name a declared linkage: ASCII letters, digits, `-` and `_`, starting
/// with a letter (it becomes an output column value, a `[map.<id>]` table name and part of
/// file names).
///
/// ```
/// assert!(oral_hyoid::user::is_valid_id("cranial-elevation"));
/// assert!(!oral_hyoid::user::is_valid_id("cranial elevation"));
/// assert!(!oral_hyoid::user::is_valid_id("2-bar"));
/// ```
pub fn is_valid_id(id: &str) -> bool {
    id.starts_with(|c: char| c.is_ascii_alphabetic())
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// The headline aliases of a model that has them: `kt`, `kt_instantaneous_start` and
/// `kt_instantaneous_end` repeat the first reported link's keys.
fn headline_aliases(model: &FourBarModel) -> Vec<QuantityAlias> {
    if !model.headline_alias {
        return Vec::new();
    }
    let h = &model.reported[0];
    [
        ("kt", &h.kt),
        ("kt_instantaneous_start", &h.kt_start),
        ("kt_instantaneous_end", &h.kt_end),
    ]
    .into_iter()
    .map(|(alias, key)| QuantityAlias {
        alias: Key::Borrowed(alias),
        key: key.clone(),
    })
    .collect()
}

impl UserFourBar {
    /// The specimen with lengths given by anatomical name read under the engine's keys
    /// (borrowed as it is when it uses none); one length under both names is an error, and
    /// so is a parameter its driver does not use.
    fn canonical<'a>(&self, specimen: &'a Specimen) -> Result<Cow<'a, Specimen>, MechanismError> {
        if !self.inapplicable.is_empty() {
            if let Some(key) = specimen
                .parameters
                .keys()
                .find(|k| self.inapplicable.iter().any(|i| i.as_ref() == *k))
            {
                let reason = self.inapplicable(key).unwrap_or_default();
                return Err(bad_parameter(key, reason).into());
            }
        }
        if !self.uses_an_alias(specimen) {
            return Ok(Cow::Borrowed(specimen));
        }
        let aliased = |a: &ParameterAlias| specimen.parameters.contains_key(a.alias.as_ref());
        let mut canonical = specimen.clone();
        for a in self.aliases.iter().filter(|a| aliased(a)) {
            if canonical.parameters.contains_key(a.key.as_ref()) {
                return Err(bad_parameter(
                    &a.alias,
                    format!(
                        "`{}` and `{}` are the same length: give it once",
                        a.alias, a.key
                    ),
                )
                .into());
            }
            if let Some(v) = canonical.parameters.remove(a.alias.as_ref()) {
                canonical.parameters.insert(a.key.clone(), v);
            }
        }
        Ok(Cow::Owned(canonical))
    }

    /// Whether the specimen gives a parameter by an alias. Both lists are short, and
    /// comparing lengths first leaves few byte comparisons.
    fn uses_an_alias(&self, specimen: &Specimen) -> bool {
        specimen.parameters.keys().any(|k| {
            self.aliases
                .iter()
                .any(|a| a.alias.len() == k.len() && a.alias.as_bytes() == k.as_bytes())
        })
    }
}

/// The anatomical length names of a four-bar's links: `<link>_length` for every link whose
/// name is not its role (`maxilla_length` → `coupler_length`), and the literature's
/// `fixed_length` for the fixed link.
fn length_aliases(links: &[String]) -> Vec<ParameterAlias> {
    let roles = ["input", "coupler", "output", "ground"];
    // LENGTH_KEYS is in the order ground, input, coupler, output.
    let key_of = |role: usize| LENGTH_KEYS[(role + 1) % 4];
    let mut out: Vec<ParameterAlias> = links
        .iter()
        .zip(roles)
        .enumerate()
        .filter(|(_, (name, role))| name.as_str() != *role)
        .map(|(i, (name, _))| ParameterAlias {
            alias: Key::Owned(format!("{name}_length")),
            key: Key::Borrowed(key_of(i)),
        })
        .collect();
    if !out.iter().any(|a| a.alias == "fixed_length") {
        out.push(ParameterAlias {
            alias: Key::Borrowed("fixed_length"),
            key: Key::Borrowed(LENGTH_KEYS[0]),
        });
    }
    out
}

impl UserFourBar {
    /// Builds the mechanism from a `[linkage]` table (see `docs/oral-hyoid.md`).
    ///
    /// Errors with [`SpecimenError::BadParameter`] naming the declaration key at fault.
    ///
    /// ```
    /// use std::collections::BTreeMap;
    /// use linkage_core::mechanism::{Mechanism, ParamValue};
    /// use oral_hyoid::UserFourBar;
    /// let list = |xs: &[&str]| ParamValue::List(xs.iter().map(|s| ParamValue::Text(s.to_string())).collect());
    /// let mut d = BTreeMap::new();
    /// d.insert("joints".to_string(), list(&["quadrate_articular", "lower_jaw_maxilla", "maxilla_nasal", "nasal_neurocranium"]));
    /// d.insert("links".to_string(), list(&["lower_jaw", "maxilla", "nasal", "neurocranium"]));
    /// d.insert("opening".to_string(), ParamValue::Text("input_away_from_ground".into()));
    /// let m = UserFourBar::declare(&d).unwrap();
    /// assert_eq!(m.landmarks()[1].name, "lower_jaw_maxilla");
    /// assert!(m.summary_quantities().iter().any(|q| q.key == "nasal_kt"));
    /// ```
    pub fn declare(declaration: &BTreeMap<String, ParamValue>) -> Result<Self, SpecimenError> {
        let d = Declaration(declaration);
        for key in declaration.keys() {
            if !DECLARATION_KEYS.contains(&key.as_str()) {
                let closest = DECLARATION_KEYS
                    .iter()
                    .map(|k| (strsim::jaro_winkler(key, k), k))
                    .filter(|(score, _)| *score > 0.7)
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                let hint = match closest {
                    Some((_, k)) => format!("did you mean `{k}`?"),
                    None => format!("known keys: {}", DECLARATION_KEYS.join(", ")),
                };
                return Err(bad_parameter(key, format!("unknown [linkage] key; {hint}")));
            }
        }
        let id = match d.text("id")? {
            None => GENERIC_ID.to_owned(),
            Some(id) if is_valid_id(id) => id.to_owned(),
            Some(id) => {
                return Err(bad_parameter(
                    "id",
                    format!(
                        "`{id}` cannot name a linkage: use letters, digits, `-` and `_`, starting with a letter (e.g. \"cranial-elevation\")"
                    ),
                ));
            }
        };
        let joints = d.names("joints", None, 4)?;
        let links = d.names("links", Some(&["input", "coupler", "output", "ground"]), 4)?;
        for (key, names) in [("joints", &joints), ("links", &links)] {
            let mut seen = std::collections::BTreeSet::new();
            if let Some(twice) = names.iter().find(|n| !seen.insert(n.as_str())) {
                return Err(bad_parameter(key, format!("`{twice}` is named twice")));
            }
        }
        let meanings = match declaration.get("joint_meanings") {
            None => vec![String::new(); 4],
            Some(_) => d.names("joint_meanings", None, 4)?,
        };
        let link_of = |key: &str, name: &str| -> Result<Link, SpecimenError> {
            let roles = [Link::Input, Link::Coupler, Link::Output, Link::Ground];
            links
                .iter()
                .zip(roles)
                .find(|(l, _)| *l == name)
                .map(|(_, r)| r)
                .or_else(|| roles.into_iter().find(|r| r.name() == name))
                .ok_or_else(|| {
                    bad_parameter(
                        key,
                        format!("`{name}` is not a link; links are {}", links.join(", ")),
                    )
                })
        };
        let opening = match d.text("opening")? {
            None => Opening::CounterClockwise,
            Some(o) => Opening::from_name(o).ok_or_else(|| {
                bad_parameter(
                    "opening",
                    format!("expected counterclockwise, input_away_from_ground or output_toward_ground, found `{o}`"),
                )
            })?,
        };
        let rotation = d.number("input_rotation_deg")?;
        let kt_magnitude = match d.text("kt_sign")?.unwrap_or("signed") {
            "signed" => false,
            "magnitude" => true,
            other => {
                return Err(bad_parameter(
                    "kt_sign",
                    format!("expected signed or magnitude, found `{other}`"),
                ));
            }
        };
        let mut landmarks: Vec<LandmarkDef> = joints
            .iter()
            .zip(&meanings)
            .enumerate()
            .map(|(i, (j, m))| {
                let meaning = if m.is_empty() {
                    default_joint_meaning(i, &links)
                } else {
                    m.clone()
                };
                LandmarkDef {
                    number: i as u32 + 1,
                    name: Cow::Owned(j.clone()),
                    meaning: Cow::Owned(meaning),
                }
            })
            .collect();
        let mut add_landmark = |name: &str, meaning: String| {
            if !landmarks.iter().any(|l| l.name == name) {
                let number = landmarks.len() as u32 + 1;
                landmarks.push(LandmarkDef {
                    number,
                    name: Cow::Owned(name.to_owned()),
                    meaning: Cow::Owned(meaning),
                });
            }
        };
        let driver = d.text("driver")?.unwrap_or("rotation");
        let muscle_name = d.text("muscle")?.unwrap_or("muscle").to_owned();
        let shortening_parameter = d
            .text("shortening_parameter")?
            .unwrap_or("shortening")
            .to_owned();
        let shortening_default = d.number("shortening")?;
        let shortening = match driver {
            "rotation" => None,
            "muscle" => {
                let origin = d.required_text("muscle_origin", "driver = \"muscle\"")?;
                let insertion = d.required_text("muscle_insertion", "driver = \"muscle\"")?;
                let link_name = d.required_text("muscle_insertion_link", "driver = \"muscle\"")?;
                let insertion_link = link_of("muscle_insertion_link", link_name)?;
                if insertion_link == Link::Ground {
                    return Err(bad_parameter(
                        "muscle_insertion_link",
                        "the insertion must be on a moving link (the origin is on the fixed link)",
                    ));
                }
                let meaning = |key: &str, generated: String| -> Result<String, SpecimenError> {
                    Ok(match d.text(key)? {
                        Some(m) if !m.trim().is_empty() => m.to_owned(),
                        _ => generated,
                    })
                };
                add_landmark(
                    origin,
                    meaning(
                        "muscle_origin_meaning",
                        format!("Origin of the {muscle_name} (on the {})", links[3]),
                    )?,
                );
                add_landmark(
                    insertion,
                    meaning(
                        "muscle_insertion_meaning",
                        format!("Insertion of the {muscle_name} (on the {link_name})"),
                    )?,
                );
                Some(ShorteningDriver {
                    kind: Shortening::Muscle {
                        origin: Cow::Owned(origin.to_owned()),
                        insertion: Cow::Owned(insertion.to_owned()),
                        insertion_link,
                    },
                    parameter: Cow::Owned(shortening_parameter.clone()),
                    default: shortening_default.unwrap_or(0.1),
                    percent_key: Cow::Owned(format!("{muscle_name}_shortening_percent")),
                    length_key: Cow::Owned(format!("{muscle_name}_length")),
                    label: Cow::Owned(muscle_name.clone()),
                })
            }
            "output_link" => Some(ShorteningDriver {
                kind: Shortening::OutputLink,
                parameter: Cow::Owned(shortening_parameter.clone()),
                default: shortening_default.unwrap_or(0.0),
                percent_key: Cow::Owned(format!("{}_shortening_percent", links[2])),
                length_key: Cow::Owned(format!("{}_length", links[2])),
                label: Cow::Owned(links[2].clone()),
            }),
            other => {
                return Err(bad_parameter(
                    "driver",
                    format!("expected rotation, muscle or output_link, found `{other}`"),
                ));
            }
        };
        let default_rotation = rotation.unwrap_or(match driver {
            "rotation" => 30.0,
            _ => 0.0,
        });

        let point_names = match declaration.get("points") {
            None => Vec::new(),
            Some(ParamValue::List(items)) => d.names("points", None, items.len())?,
            Some(other) => {
                return Err(bad_parameter(
                    "points",
                    format!("expected a list of landmark names, found {other}"),
                ));
            }
        };
        let point_links = match declaration.get("point_links") {
            None if point_names.is_empty() => Vec::new(),
            None => {
                return Err(bad_parameter(
                    "point_links",
                    "`points` needs `point_links`, the link carrying each point",
                ));
            }
            Some(_) => d.names("point_links", None, point_names.len())?,
        };
        let point_meanings = match declaration.get("point_meanings") {
            None => vec![String::new(); point_names.len()],
            Some(_) => d.names("point_meanings", None, point_names.len())?,
        };
        let mut points = Vec::with_capacity(point_names.len());
        for ((name, link_name), meaning) in point_names.iter().zip(&point_links).zip(point_meanings)
        {
            let link = link_of("point_links", link_name)?;
            let meaning = if meaning.is_empty() {
                format!("Point on the {link_name}")
            } else {
                meaning
            };
            add_landmark(name, meaning);
            points.push(TrackedPoint {
                name: Cow::Owned(name.clone()),
                link,
                displacement: Cow::Owned(format!("{name}_displacement")),
            });
        }

        let report_links = d.names("report", Some(&["output", "coupler"]), 0)?;
        if report_links.is_empty() {
            return Err(bad_parameter("report", "name at least one link to report"));
        }
        let report_as = match declaration.get("report_as") {
            None => None,
            Some(_) => Some(d.names("report_as", None, report_links.len())?),
        };
        let mut reported = Vec::with_capacity(report_links.len());
        for (i, name) in report_links.iter().enumerate() {
            let link = link_of("report", name)?;
            if matches!(link, Link::Ground | Link::Input) {
                return Err(bad_parameter(
                    "report",
                    format!("`{name}` is the fixed or input link; report the coupler or output"),
                ));
            }
            let role_name = links[match link {
                Link::Coupler => 1,
                _ => 2,
            }]
            .clone();
            let prefix = report_as
                .as_ref()
                .map_or(role_name.as_str(), |r| r[i].as_str());
            reported.push(ReportedLink::derived(link, &role_name, prefix));
            if reported[..i].iter().any(|r| r.link == link) {
                return Err(bad_parameter(
                    "report",
                    format!("`{name}` is reported twice"),
                ));
            }
        }

        // A muscle sets the input rotation; a muscle or tracked points need landmarks.
        let uses_rotation = driver != "muscle";
        let uses_lengths = uses_rotation && point_names.is_empty();
        if !uses_rotation && rotation.is_some() {
            return Err(bad_parameter(
                "input_rotation_deg",
                format!(
                    "does not apply to driver = \"muscle\": the {muscle_name}'s shortening sets the rotation; set `shortening`"
                ),
            ));
        }
        let mut parameters = FourBarModel::parameters_for(
            uses_rotation.then_some((
                default_rotation,
                "rotation of the input link from the digitized position, opening positive",
            )),
            uses_lengths,
        );
        if let Some(s) = &shortening {
            parameters.push(ParameterDef {
                key: s.parameter.clone(),
                default: ParamValue::Number(s.default),
                unit: Cow::Borrowed("fraction"),
                meaning: Cow::Owned(format!(
                    "shortening of the {} as a fraction of its resting length",
                    s.label
                )),
            });
        }
        let model = FourBarModel {
            joints: joints.clone().map_owned(),
            links: links.clone().map_owned(),
            landmarks,
            parameters,
            summary: Vec::new(),
            steps: Vec::new(),
            opening,
            reported,
            headline_alias: true,
            default_rotation_deg: default_rotation,
            shortening,
            points,
            kt_magnitude,
            frame: None,
            outputs: Vec::new(),
        }
        .with_quantities();
        let name = d.text("name")?.unwrap_or("user-declared four-bar");
        let description = match d.text("description")? {
            Some(text) => format!("{name}: {text}"),
            None => format!(
                "{name}: joints {} in loop order; input {}, coupler {}, output {}, fixed link {}; opening {}; driver {driver}. Declared in a [linkage] table, a set's or a --linkage file's (docs/oral-hyoid.md).",
                joints.join(", "),
                links[0],
                links[1],
                links[2],
                links[3],
                opening.name(),
            ),
        };
        let mut aliases = length_aliases(&links);
        let mut inapplicable: Vec<Key> = Vec::new();
        if !uses_rotation {
            inapplicable.push(Cow::Borrowed(crate::model::ROTATION_KEY));
        }
        if !uses_lengths {
            inapplicable.extend(crate::construct::LENGTH_INPUT_KEYS.map(Cow::Borrowed));
            inapplicable.extend(aliases.drain(..).map(|a| a.alias));
        }
        let driver_words = if uses_rotation {
            format!(
                "its tracked points ({}) are landmarks, so its four-bar is built from landmark coordinates, not link lengths",
                point_names.join(", ")
            )
        } else {
            format!(
                "its driver is the {muscle_name} (driver = \"muscle\"), between two landmarks: the muscle's shortening (`{shortening_parameter}`) sets the rotation, and the four-bar is built from landmark coordinates, not link lengths"
            )
        };
        let summary_aliases = headline_aliases(&model);
        Ok(Self {
            id,
            description,
            model,
            aliases,
            summary_aliases,
            inapplicable,
            driver_words,
        })
    }

    /// A preset's mechanism: its declaration with a fixed id and description, and its keys
    /// made static (built once per process, so the hot path clones no strings).
    pub(crate) fn preset(
        id: &'static str,
        description: &'static str,
        declaration: &BTreeMap<String, ParamValue>,
    ) -> Result<Self, SpecimenError> {
        let mut m = Self::declare(declaration)?;
        m.id = id.to_owned();
        m.description = description.to_owned();
        m.model.make_static();
        m.summary_aliases = headline_aliases(&m.model);
        for a in &mut m.aliases {
            if let Cow::Owned(s) = &mut a.alias {
                a.alias = Cow::Borrowed(Box::leak(std::mem::take(s).into_boxed_str()));
            }
        }
        Ok(m)
    }

    /// The preset with a parameter choosing the frame of one reported link's rotation
    /// (the hyoid's `hyoid_kt_frame`): its parameter and label are added and the quantity
    /// meanings say the frame.
    pub(crate) fn with_frame(
        mut self,
        frame: crate::model::FrameChoice,
        meaning: &'static str,
    ) -> Self {
        self.model
            .parameters
            .push(linkage_core::mechanism::ParameterDef {
                key: frame.parameter.clone(),
                default: ParamValue::Text(frame.options[0].0.to_string()),
                unit: std::borrow::Cow::Borrowed(""),
                meaning: std::borrow::Cow::Borrowed(meaning),
            });
        self.model.frame = Some(frame);
        self.model = self.model.clone().with_quantities();
        self.model.make_static();
        self
    }

    /// The engine behind it.
    pub fn model(&self) -> &FourBarModel {
        &self.model
    }
}

fn default_joint_meaning(i: usize, links: &[String]) -> String {
    let links: Vec<String> = links.iter().map(|l| l.replace('_', " ")).collect();
    match i {
        0 => format!(
            "Pivot of the {} on the {} (input pivot)",
            links[0], links[3]
        ),
        1 => format!("Joint between the {} and the {}", links[0], links[1]),
        2 => format!("Joint between the {} and the {}", links[1], links[2]),
        _ => format!(
            "Pivot of the {} on the {} (output pivot)",
            links[2], links[3]
        ),
    }
}

trait MapOwned {
    fn map_owned(self) -> [Key; 4];
}

impl MapOwned for Vec<String> {
    fn map_owned(self) -> [Key; 4] {
        let mut it = self.into_iter().map(Cow::Owned);
        std::array::from_fn(|_| it.next().unwrap_or_default())
    }
}

/// Typed access to a `[linkage]` table.
struct Declaration<'a>(&'a BTreeMap<String, ParamValue>);

impl Declaration<'_> {
    fn text(&self, key: &str) -> Result<Option<&str>, SpecimenError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(ParamValue::Text(s)) => Ok(Some(s)),
            Some(other) => Err(bad_parameter(key, format!("expected text, found {other}"))),
        }
    }

    fn required_text(&self, key: &str, because: &str) -> Result<&str, SpecimenError> {
        self.text(key)?
            .ok_or_else(|| bad_parameter(key, format!("required by {because}")))
    }

    fn number(&self, key: &str) -> Result<Option<f64>, SpecimenError> {
        match self.0.get(key) {
            None => Ok(None),
            Some(ParamValue::Number(x)) if x.is_finite() => Ok(Some(*x)),
            Some(other) => Err(bad_parameter(
                key,
                format!("expected a number, found {other}"),
            )),
        }
    }

    /// A list of texts of length `len` (any length when 0), or `default` when absent.
    fn names(
        &self,
        key: &str,
        default: Option<&[&str]>,
        len: usize,
    ) -> Result<Vec<String>, SpecimenError> {
        let items = match (self.0.get(key), default) {
            (None, Some(d)) => return Ok(d.iter().map(|s| s.to_string()).collect()),
            (None, None) => return Err(bad_parameter(key, "required")),
            (Some(ParamValue::List(items)), _) => items,
            (Some(other), _) => {
                return Err(bad_parameter(
                    key,
                    format!("expected a list of names, found {other}"),
                ));
            }
        };
        if len > 0 && items.len() != len {
            return Err(bad_parameter(
                key,
                format!("expected {len} names, found {}", items.len()),
            ));
        }
        items
            .iter()
            .map(|v| match v {
                ParamValue::Text(s) if !s.is_empty() => Ok(s.clone()),
                other => Err(bad_parameter(
                    key,
                    format!("expected a name, found {other}"),
                )),
            })
            .collect()
    }
}

impl Mechanism for UserFourBar {
    fn id(&self) -> &str {
        &self.id
    }

    fn description(&self) -> &str {
        &self.description
    }

    fn landmarks(&self) -> &[LandmarkDef] {
        &self.model.landmarks
    }

    fn parameters(&self) -> &[ParameterDef] {
        &self.model.parameters
    }

    fn parameter_aliases(&self) -> &[ParameterAlias] {
        &self.aliases
    }

    fn summary_aliases(&self) -> &[QuantityAlias] {
        &self.summary_aliases
    }

    fn inapplicable(&self, key: &str) -> Option<String> {
        self.inapplicable
            .iter()
            .any(|k| k == key)
            .then(|| format!("does not apply to `{}`: {}", self.id, self.driver_words))
    }

    fn rest(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        let mut still = specimen.clone();
        if !self
            .inapplicable
            .iter()
            .any(|k| k == crate::model::ROTATION_KEY)
        {
            still.parameters.insert(
                crate::model::ROTATION_KEY.to_owned(),
                ParamValue::Number(0.0),
            );
        }
        if let Some(s) = &self.model.shortening {
            still
                .parameters
                .insert(s.parameter.to_string(), ParamValue::Number(0.0));
        }
        self.simulate(&still)
    }

    fn summary_quantities(&self) -> &[Quantity] {
        &self.model.summary
    }

    fn reported_quantities(&self, set: &Specimen) -> std::borrow::Cow<'_, [Quantity]> {
        self.model.reported_quantities(set)
    }

    fn step_quantities(&self) -> &[Quantity] {
        &self.model.steps
    }

    fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        let specimen = self.canonical(specimen)?;
        self.model.simulate(&specimen).map_err(Into::into)
    }

    fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        let specimen = self.canonical(specimen)?;
        self.model.summarize(&specimen).map_err(Into::into)
    }

    fn summarize_into(
        &self,
        specimen: &Specimen,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        let specimen = self.canonical(specimen)?;
        self.model
            .summarize_into(&specimen, report)
            .map_err(Into::into)
    }

    fn summarize_keys_into(
        &self,
        specimen: &Specimen,
        wanted: &dyn Fn(&str) -> bool,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        let specimen = self.canonical(specimen)?;
        self.model
            .summarize_keys_into(&specimen, wanted, report)
            .map_err(Into::into)
    }

    fn prepare_replicates<'a>(
        &'a self,
        specimen: &'a Specimen,
        lengths: &[&str],
        keys: &[Key],
    ) -> Option<Box<dyn ReplicateEvaluator + 'a>> {
        // A specimen the aliases or driver reject fails every replicate the general way.
        let specimen = self.canonical(specimen).ok()?;
        let prepared = self.model.prepare_replicates(specimen, lengths, keys)?;
        Some(Box::new(prepared))
    }
}
