//! A typed preset builder: a four-bar preset as Rust values (joints, links, driver, opening
//! sense, reported links, tracked points, frame), built once per process into the engine a
//! user's `[linkage]` table configures ([`crate::UserFourBar`]). The oral, opercular and hyoid
//! presets are [`Preset`]s; so can be one in any crate depending on `oral-hyoid`
//! (`docs/extending.md`).
//!
//! Roles are [`Link`] values and senses are enums, so a misplaced role or an unknown driver
//! does not compile; what the types cannot say (a name given twice, a reported fixed link)
//! [`Preset::check`] finds, so every preset has a unit test calling it.
//!
//! ```
//! use linkage_core::fourbar::Link;
//! use linkage_core::mechanism::Mechanism;
//! use oral_hyoid::preset::{Driver, Joint, KtSign, Opening, Preset, PresetSpec, Reported};
//!
//! static LEVER: Preset = Preset::new(PresetSpec {
//!     id: "toy",
//!     name: "toy four-bar",
//!     description: "A toy four-bar: the input turns 20° away from the fixed link.",
//!     joints: [
//!         Joint::new("a", "input pivot"),
//!         Joint::new("b", "input–coupler joint"),
//!         Joint::new("c", "coupler–output joint"),
//!         Joint::new("d", "output pivot"),
//!     ],
//!     links: ["crank", "rod", "rocker", "frame"],
//!     opening: Opening::InputAwayFromGround,
//!     driver: Driver::Rotation { default_deg: 20.0 },
//!     report: &[Reported::new(Link::Output, "rocker")],
//!     points: &[],
//!     kt: KtSign::Magnitude,
//!     frame: None,
//! });
//! assert_eq!(LEVER.check(), Ok(()));
//! assert_eq!(LEVER.id(), "toy");
//! assert!(LEVER.summary_quantities().iter().any(|q| q.key == "rocker_kt"));
//! ```

use std::borrow::Cow::Borrowed;
use std::collections::BTreeMap;
use std::sync::OnceLock;

pub use linkage_core::fourbar::Link;
use linkage_core::mechanism::{
    Key, LandmarkDef, Mechanism, MechanismError, ParamValue, ParameterAlias, ParameterDef,
    Quantity, QuantityAlias, ReplicateEvaluator, Specimen, SpecimenError,
};
use linkage_core::report::Report;

use crate::error::bad_parameter;
use crate::model::FrameChoice;
pub use crate::model::Opening;
use crate::user::{UserFourBar, is_valid_id};

/// A joint landmark of the four-bar: its name (the landmark key) and meaning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Landmark name, snake_case (`"quadrate_articular"`).
    pub name: &'static str,
    /// What it is, in the field's words (listed by `jawlink mechanisms`); `""` on all four
    /// joints gives meanings from the link names.
    pub meaning: &'static str,
}

impl Joint {
    /// A joint landmark.
    pub const fn new(name: &'static str, meaning: &'static str) -> Self {
        Self { name, meaning }
    }
}

/// A muscle from a landmark on the fixed link to a landmark on a moving link, driving the
/// four-bar by shortening.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Muscle {
    /// Its name, snake_case (`"epaxialis"`): step keys `<name>_length`,
    /// `<name>_shortening_percent`.
    pub name: &'static str,
    /// Landmark of its origin (on the fixed link).
    pub origin: &'static str,
    /// What the origin is (`""`: generated from the muscle's and link's names).
    pub origin_meaning: &'static str,
    /// Landmark of its insertion.
    pub insertion: &'static str,
    /// What the insertion is (`""`: generated).
    pub insertion_meaning: &'static str,
    /// The moving link carrying the insertion.
    pub insertion_link: Link,
    /// Parameter key of the shortening fraction (`"shortening"`).
    pub parameter: &'static str,
    /// Default shortening fraction of its resting length.
    pub default: f64,
}

/// What moves the four-bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Driver {
    /// The input link turns by `input_rotation_deg` (opening positive).
    Rotation {
        /// Default rotation (deg).
        default_deg: f64,
    },
    /// The output link is a muscle and shortens by the fraction `parameter`, with any input
    /// rotation (the sternohyoideus of the hyoid four-bar).
    OutputLink {
        /// Parameter key of the shortening fraction.
        parameter: &'static str,
        /// Default shortening fraction.
        default: f64,
        /// Default input rotation (deg, opening positive).
        rotation_deg: f64,
    },
    /// A muscle between the fixed link and a moving link shortens; the input rotation
    /// follows from the geometry.
    Muscle(Muscle),
}

/// A reported moving link (coupler or output) and the prefix of its KT keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reported {
    /// Which link.
    pub link: Link,
    /// Prefix of its KT keys (`"maxillary"` → `maxillary_kt`).
    pub prefix: &'static str,
}

impl Reported {
    /// A reported link.
    pub const fn new(link: Link, prefix: &'static str) -> Self {
        Self { link, prefix }
    }
}

/// A landmark carried by a link and reported by its displacement (`<name>_displacement`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Carried {
    /// Landmark name.
    pub name: &'static str,
    /// What it is (`""` on every point: generated from the link's name).
    pub meaning: &'static str,
    /// The link carrying it.
    pub link: Link,
}

/// Whether KT values are signed ratios or magnitudes (the literature's presets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KtSign {
    /// Positive when the reported link turns with the input.
    Signed,
    /// Magnitudes, as published.
    Magnitude,
}

/// One choice of a [`Frame`]: its parameter text, the reference link and its words.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameOption {
    /// Parameter text (`"neurocranium"`).
    pub name: &'static str,
    /// The link the rotation is measured against.
    pub reference: Link,
    /// The frame in words.
    pub words: &'static str,
}

/// A parameter choosing the frame of one reported link's rotation and KT (the hyoid's
/// `hyoid_kt_frame`); the first option is the default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Parameter key.
    pub parameter: &'static str,
    /// The reported link whose rotation it measures.
    pub link: Link,
    /// The parameter's meaning.
    pub meaning: &'static str,
    /// The choices, the default first.
    pub options: &'static [FrameOption],
}

/// Everything a four-bar preset declares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetSpec {
    /// Registry id (`"oral"`): letters, digits, `-` and `_`, starting with a letter.
    pub id: &'static str,
    /// Short name (`"oral jaw four-bar"`).
    pub name: &'static str,
    /// One paragraph: what is modelled, after which source, its input and outputs.
    pub description: &'static str,
    /// Joint landmarks in loop order from the input pivot: input pivot, input–coupler,
    /// coupler–output, output pivot.
    pub joints: [Joint; 4],
    /// Link names in the order input, coupler, output, fixed (ground).
    pub links: [&'static str; 4],
    /// The sense of input rotation that opens.
    pub opening: Opening,
    /// What moves it.
    pub driver: Driver,
    /// Reported links, the headline (`kt`) first.
    pub report: &'static [Reported],
    /// Tracked landmarks.
    pub points: &'static [Carried],
    /// Signed or magnitude KT.
    pub kt: KtSign,
    /// A frame parameter, if any.
    pub frame: Option<Frame>,
}

impl PresetSpec {
    /// The name of a link role.
    fn link_name(&self, link: Link) -> &'static str {
        match link {
            Link::Input => self.links[0],
            Link::Coupler => self.links[1],
            Link::Output => self.links[2],
            Link::Ground => self.links[3],
        }
    }

    /// The `[linkage]` table this preset is (a user can start from it).
    pub fn declaration(&self) -> BTreeMap<String, ParamValue> {
        let text = |s: &str| ParamValue::Text(s.to_owned());
        let list = |items: Vec<&str>| ParamValue::List(items.into_iter().map(text).collect());
        let mut d = BTreeMap::new();
        let mut put = |k: &str, v: ParamValue| {
            d.insert(k.to_owned(), v);
        };
        put("name", text(self.name));
        put("joints", list(self.joints.iter().map(|j| j.name).collect()));
        // No meanings at all: the defaults from the link names.
        if self.joints.iter().any(|j| !j.meaning.is_empty()) {
            put(
                "joint_meanings",
                list(self.joints.iter().map(|j| j.meaning).collect()),
            );
        }
        put("links", list(self.links.to_vec()));
        put("opening", text(self.opening.name()));
        match self.driver {
            Driver::Rotation { default_deg } => {
                put("driver", text("rotation"));
                put("input_rotation_deg", ParamValue::Number(default_deg));
            }
            Driver::OutputLink {
                parameter,
                default,
                rotation_deg,
            } => {
                put("driver", text("output_link"));
                put("shortening_parameter", text(parameter));
                put("shortening", ParamValue::Number(default));
                put("input_rotation_deg", ParamValue::Number(rotation_deg));
            }
            Driver::Muscle(m) => {
                put("driver", text("muscle"));
                put("muscle", text(m.name));
                put("muscle_origin", text(m.origin));
                put("muscle_insertion", text(m.insertion));
                if !m.origin_meaning.is_empty() {
                    put("muscle_origin_meaning", text(m.origin_meaning));
                }
                if !m.insertion_meaning.is_empty() {
                    put("muscle_insertion_meaning", text(m.insertion_meaning));
                }
                put(
                    "muscle_insertion_link",
                    text(self.link_name(m.insertion_link)),
                );
                put("shortening_parameter", text(m.parameter));
                put("shortening", ParamValue::Number(m.default));
            }
        }
        if !self.points.is_empty() {
            put("points", list(self.points.iter().map(|p| p.name).collect()));
            put(
                "point_links",
                list(self.points.iter().map(|p| self.link_name(p.link)).collect()),
            );
            if self.points.iter().any(|p| !p.meaning.is_empty()) {
                put(
                    "point_meanings",
                    list(self.points.iter().map(|p| p.meaning).collect()),
                );
            }
        }
        put(
            "report",
            list(self.report.iter().map(|r| self.link_name(r.link)).collect()),
        );
        put(
            "report_as",
            list(self.report.iter().map(|r| r.prefix).collect()),
        );
        put(
            "kt_sign",
            text(match self.kt {
                KtSign::Signed => "signed",
                KtSign::Magnitude => "magnitude",
            }),
        );
        d
    }

    /// What the types cannot check: a valid id, a description, the frame's link reported
    /// and its options given. (The declaration itself is checked by
    /// [`UserFourBar::declare`].)
    fn problems(&self) -> Result<(), SpecimenError> {
        if !is_valid_id(self.id) {
            return Err(bad_parameter(
                "id",
                format!("`{}` cannot name a mechanism", self.id),
            ));
        }
        if self.description.trim().is_empty() {
            return Err(bad_parameter("description", "a preset needs a description"));
        }
        if let Some(f) = &self.frame {
            if !self.report.iter().any(|r| r.link == f.link) {
                return Err(bad_parameter(
                    f.parameter,
                    "the frame's link is not a reported link",
                ));
            }
            if f.options.is_empty() {
                return Err(bad_parameter(f.parameter, "a frame needs options"));
            }
        }
        Ok(())
    }

    /// The engine: the declaration built with a fixed id and description, and the frame.
    fn build(&self) -> Result<UserFourBar, SpecimenError> {
        self.problems()?;
        let engine = UserFourBar::preset(self.id, self.description, &self.declaration())?;
        Ok(match &self.frame {
            None => engine,
            Some(f) => engine.with_frame(
                FrameChoice {
                    parameter: Borrowed(f.parameter),
                    link: f.link,
                    options: f
                        .options
                        .iter()
                        .map(|o| (Borrowed(o.name), o.reference, Borrowed(o.words)))
                        .collect(),
                },
                f.meaning,
            ),
        })
    }
}

/// A four-bar preset: a [`PresetSpec`] and, built at first use, its engine. Declare it as a
/// `static` and list `&THE_STATIC` in the registry.
#[derive(Debug)]
pub struct Preset {
    spec: PresetSpec,
    engine: OnceLock<UserFourBar>,
}

impl Preset {
    /// The preset of `spec` (built at first use).
    pub const fn new(spec: PresetSpec) -> Self {
        Self {
            spec,
            engine: OnceLock::new(),
        }
    }

    /// What it declares.
    pub fn spec(&self) -> &PresetSpec {
        &self.spec
    }

    /// The `[linkage]` table this preset is (a user can start from it).
    pub fn declaration(&self) -> BTreeMap<String, ParamValue> {
        self.spec.declaration()
    }

    /// Whether the declaration builds: every preset's unit test calls this, so a
    /// misdeclaration fails a test naming the key at fault rather than a run.
    pub fn check(&self) -> Result<(), SpecimenError> {
        self.spec.build().map(|_| ())
    }

    /// The engine behind it.
    pub fn engine(&self) -> &UserFourBar {
        self.engine.get_or_init(|| {
            self.spec.build().unwrap_or_else(|e| {
                panic!(
                    "preset `{}` is misdeclared ({e}); Preset::check in a unit test finds this",
                    self.spec.id
                )
            })
        })
    }
}

impl Mechanism for Preset {
    fn id(&self) -> &str {
        self.spec.id
    }
    fn description(&self) -> &str {
        self.spec.description
    }
    fn landmarks(&self) -> &[LandmarkDef] {
        self.engine().landmarks()
    }
    fn parameters(&self) -> &[ParameterDef] {
        self.engine().parameters()
    }
    fn parameter_aliases(&self) -> &[ParameterAlias] {
        self.engine().parameter_aliases()
    }
    fn summary_aliases(&self) -> &[QuantityAlias] {
        self.engine().summary_aliases()
    }
    fn inapplicable(&self, key: &str) -> Option<String> {
        self.engine().inapplicable(key)
    }
    fn summary_quantities(&self) -> &[Quantity] {
        self.engine().summary_quantities()
    }
    fn reported_quantities(&self, set: &Specimen) -> std::borrow::Cow<'_, [Quantity]> {
        self.engine().reported_quantities(set)
    }
    fn step_quantities(&self) -> &[Quantity] {
        self.engine().step_quantities()
    }
    fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        self.engine().simulate(specimen)
    }
    fn rest(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        self.engine().rest(specimen)
    }
    fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        self.engine().summarize(specimen)
    }
    fn summarize_into(
        &self,
        specimen: &Specimen,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        self.engine().summarize_into(specimen, report)
    }
    fn summarize_keys_into(
        &self,
        specimen: &Specimen,
        wanted: &dyn Fn(&str) -> bool,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        self.engine().summarize_keys_into(specimen, wanted, report)
    }
    fn prepare_replicates<'a>(
        &'a self,
        specimen: &'a Specimen,
        lengths: &[&str],
        keys: &[Key],
    ) -> Option<Box<dyn ReplicateEvaluator + 'a>> {
        self.engine().prepare_replicates(specimen, lengths, keys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: PresetSpec = PresetSpec {
        id: "toy",
        name: "toy",
        description: "toy",
        joints: [
            Joint::new("a", ""),
            Joint::new("b", ""),
            Joint::new("c", ""),
            Joint::new("d", ""),
        ],
        links: ["input", "coupler", "output", "ground"],
        opening: Opening::CounterClockwise,
        driver: Driver::Rotation { default_deg: 10.0 },
        report: &[Reported::new(Link::Output, "output")],
        points: &[],
        kt: KtSign::Signed,
        frame: None,
    };

    const GROUND: &[Reported] = &[Reported::new(Link::Ground, "g")];

    #[test]
    fn misdeclarations_the_types_allow_are_found_by_check() {
        assert_eq!(Preset::new(SPEC).check(), Ok(()));
        let cases: [(PresetSpec, &str); 5] = [
            (
                PresetSpec {
                    id: "two words",
                    ..SPEC
                },
                "id",
            ),
            (
                PresetSpec {
                    joints: [
                        SPEC.joints[0],
                        SPEC.joints[1],
                        SPEC.joints[2],
                        SPEC.joints[0],
                    ],
                    ..SPEC
                },
                "named twice",
            ),
            (
                PresetSpec {
                    report: GROUND,
                    ..SPEC
                },
                "fixed or input",
            ),
            (
                PresetSpec {
                    driver: Driver::Muscle(Muscle {
                        name: "m",
                        origin: "o",
                        origin_meaning: "",
                        insertion: "i",
                        insertion_meaning: "",
                        insertion_link: Link::Ground,
                        parameter: "shortening",
                        default: 0.1,
                    }),
                    ..SPEC
                },
                "moving link",
            ),
            (
                PresetSpec {
                    frame: Some(Frame {
                        parameter: "f",
                        link: Link::Coupler,
                        meaning: "",
                        options: &[],
                    }),
                    ..SPEC
                },
                "not a reported link",
            ),
        ];
        for (spec, want) in cases {
            let e = Preset::new(spec).check().unwrap_err().to_string();
            assert!(e.contains(want), "{want}: {e}");
        }
    }
}
