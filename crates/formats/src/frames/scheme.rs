//! The measurement scheme file (TOML) of `jawlink kinematics`:
//!
//! ```toml
//! landmarks = ["quadrate", "jaw_tip", ...]   # optional: names of tpsDig points 1, 2, ...
//!
//! [[measure]]
//! name = "gape"
//! distance = ["premaxilla_tip", "dentary_tip"]
//!
//! [[measure]]
//! name = "jaw_angle"
//! angle = ["dentary_tip", "quadrate", "preopercle"]   # vertex in the middle
//!
//! [[measure]]
//! name = "maxilla_angle"
//! link = ["maxilla_base", "maxilla_tip"]
//! reference = ["neurocranium_a", "neurocranium_b"]
//!
//! [[ratio]]
//! name = "kt_in_vivo"
//! numerator = "maxilla_angle"
//! denominator = "jaw_angle"
//!
//! [four_bar]
//! input_pivot = "quadrate"
//! input_coupler = "dentary_tip"
//! coupler_output = "maxilla_tip"
//! output_pivot = "maxilla_base"
//! rigidity_cv = 0.05          # optional
//! kt_link = "coupler"         # optional: "output" (default) or "coupler" (the maxilla)
//! model = "oral-jaw"          # optional: a mechanism modelling each strike's first frame
//!
//! [map.oral-jaw]              # optional: mechanism landmark = frame file's landmark
//! quadrate_articular = "quadrate"
//! ```
//!
//! Documented fully in `docs/kinematics.md`.

use std::sync::Arc;

use kinematics::KinematicsError;
use kinematics::scheme::{
    DEFAULT_RIGIDITY_CV, FourBarJoints, KtLink, Measurement, MeasurementKind, RangeRatio, Scheme,
};
use serde::Deserialize;
use toml::Spanned;

use crate::error::Failure;
use crate::set::{Loc, SourceFile};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SchemeFile {
    landmarks: Option<Vec<String>>,
    #[serde(default)]
    measure: Vec<Spanned<MeasureDef>>,
    #[serde(default)]
    ratio: Vec<Spanned<RatioDef>>,
    four_bar: Option<Spanned<FourBarDef>>,
    #[serde(default)]
    map: std::collections::BTreeMap<String, Spanned<std::collections::BTreeMap<String, String>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeasureDef {
    name: String,
    distance: Option<[String; 2]>,
    angle: Option<[String; 3]>,
    link: Option<[String; 2]>,
    reference: Option<[String; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RatioDef {
    name: String,
    numerator: String,
    denominator: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FourBarDef {
    input_pivot: String,
    input_coupler: String,
    coupler_output: String,
    output_pivot: String,
    rigidity_cv: Option<f64>,
    kt_link: Option<Spanned<String>>,
    model: Option<Spanned<String>>,
}

/// A scheme as read: the validated scheme and the names of tpsDig points, if given.
#[derive(Debug, Clone)]
pub struct SchemeInput {
    /// The measurement scheme.
    pub scheme: Scheme,
    /// `landmarks`: names of the points of tpsDig records, in order.
    pub tps_landmarks: Option<Arc<[String]>>,
    /// `[four_bar] model`: the id of a mechanism (registered or declared) that models every
    /// strike's first frame, with the span of its value.
    pub model: Option<(String, std::ops::Range<usize>)>,
    /// `[map.<id>]` tables: for each mechanism id, its landmarks paired with the frame
    /// files' landmarks that give them (`mechanism landmark = "frame landmark"`), with the
    /// table's span.
    pub maps: Vec<ModelMap>,
}

/// A `[map.<id>]` table of a scheme: which frame landmark gives each landmark of mechanism
/// `id`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelMap {
    /// The mechanism's id.
    pub id: String,
    /// `(mechanism landmark, frame landmark)`, in key order.
    pub landmarks: Vec<(String, String)>,
    /// The table's span in the scheme file.
    pub span: std::ops::Range<usize>,
}

impl SchemeInput {
    /// The landmark map of mechanism `id` (empty: its landmarks are named as the frame
    /// files name them).
    pub fn map_of(&self, id: &str) -> &[(String, String)] {
        self.maps
            .iter()
            .find(|m| m.id == id)
            .map_or(&[], |m| &m.landmarks[..])
    }
}

/// Parses a scheme file's text. Every error is file-level (exit 2) and points at the
/// offending table.
pub fn parse(source: &Arc<SourceFile>) -> Result<SchemeInput, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    let file: SchemeFile = toml::from_str(text).map_err(|e| {
        Failure::fatal(
            source,
            e.span().map_or(Loc::Unknown, Loc::Span),
            e.message().to_owned(),
        )
    })?;
    let at = |span: std::ops::Range<usize>, m: String| Failure::fatal(source, Loc::Span(span), m);
    let mut measurements = Vec::new();
    for m in &file.measure {
        let span = m.span();
        let d = m.get_ref();
        let kind = match (&d.distance, &d.angle, &d.link, &d.reference) {
            (Some([from, to]), None, None, None) => MeasurementKind::Distance {
                from: from.clone(),
                to: to.clone(),
            },
            (None, Some([from, vertex, to]), None, None) => MeasurementKind::Angle {
                from: from.clone(),
                vertex: vertex.clone(),
                to: to.clone(),
            },
            (None, None, Some(link), Some(reference)) => MeasurementKind::LinkAngle {
                link: link.clone(),
                reference: reference.clone(),
            },
            (None, None, Some(_), None) => {
                return Err(at(
                    span,
                    format!(
                        "measurement `{}`: a `link` needs a `reference` link",
                        d.name
                    ),
                ));
            }
            _ => {
                return Err(at(
                    span,
                    format!(
                        "measurement `{}` must have exactly one of `distance = [a, b]`, `angle = [a, vertex, b]`, or `link = [a, b]` with `reference = [c, d]`",
                        d.name
                    ),
                ));
            }
        };
        measurements.push(Measurement {
            name: d.name.clone(),
            kind,
        });
    }
    let ratios = file
        .ratio
        .iter()
        .map(|r| {
            let r = r.get_ref();
            RangeRatio {
                name: r.name.clone(),
                numerator: r.numerator.clone(),
                denominator: r.denominator.clone(),
            }
        })
        .collect();
    let four_bar = match file.four_bar.as_ref().map(Spanned::get_ref) {
        Some(f) => {
            let kt_link = match f.kt_link.as_ref().map(|k| (k.get_ref().as_str(), k.span())) {
                None | Some(("output", _)) => KtLink::Output,
                Some(("coupler", _)) => KtLink::Coupler,
                Some((other, span)) => {
                    return Err(at(
                        span,
                        format!("`kt_link` must be \"output\" or \"coupler\", found \"{other}\""),
                    ));
                }
            };
            Some(FourBarJoints {
                input_pivot: f.input_pivot.clone(),
                input_coupler: f.input_coupler.clone(),
                coupler_output: f.coupler_output.clone(),
                output_pivot: f.output_pivot.clone(),
                kt_link,
            })
        }
        None => None,
    };
    let cv = file
        .four_bar
        .as_ref()
        .and_then(|f| f.get_ref().rigidity_cv)
        .unwrap_or(DEFAULT_RIGIDITY_CV);
    let scheme = Scheme::new(measurements, ratios, four_bar, cv).map_err(|e| {
        // Point at the table the error is about.
        let named = |name: &str| {
            file.measure
                .iter()
                .find(|m| m.get_ref().name == name)
                .map(|m| m.span())
                .or_else(|| {
                    file.ratio
                        .iter()
                        .find(|r| r.get_ref().name == name)
                        .map(|r| r.span())
                })
        };
        let span = match &e {
            KinematicsError::DuplicateName { name } => file
                .measure
                .iter()
                .map(|m| (m.get_ref().name.as_str(), m.span()))
                .chain(
                    file.ratio
                        .iter()
                        .map(|r| (r.get_ref().name.as_str(), r.span())),
                )
                .filter(|(n, _)| n == name)
                .nth(1)
                .map(|(_, s)| s),
            KinematicsError::ReservedName { name } => named(name),
            KinematicsError::RepeatedLandmark { measurement, .. } => named(measurement),
            KinematicsError::UnknownRatioTerm { ratio, .. } => named(ratio),
            KinematicsError::BadThreshold { .. } => file.four_bar.as_ref().map(|f| f.span()),
            _ => None,
        };
        Failure::fatal(source, span.map_or(Loc::Unknown, Loc::Span), e.to_string())
    })?;
    let model = file
        .four_bar
        .as_ref()
        .and_then(|f| f.get_ref().model.as_ref())
        .map(|m| (m.get_ref().clone(), m.span()));
    let maps = file
        .map
        .iter()
        .map(|(id, t)| ModelMap {
            id: id.clone(),
            landmarks: t
                .get_ref()
                .iter()
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
            span: t.span(),
        })
        .collect();
    Ok(SchemeInput {
        scheme,
        tps_landmarks: file.landmarks.map(Into::into),
        model,
        maps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str) -> Result<SchemeInput, Failure> {
        parse(&SourceFile::with_text("s.toml", text))
    }

    #[test]
    fn reads_every_kind() {
        let s = parse_text(
            "landmarks = [\"a\", \"b\", \"c\", \"d\"]\n\
[[measure]]\nname = \"gape\"\ndistance = [\"a\", \"b\"]\n\
[[measure]]\nname = \"jaw\"\nangle = [\"a\", \"b\", \"c\"]\n\
[[measure]]\nname = \"max\"\nlink = [\"c\", \"d\"]\nreference = [\"a\", \"b\"]\n\
[[ratio]]\nname = \"kt\"\nnumerator = \"output_rotation\"\ndenominator = \"input_rotation\"\n\
[four_bar]\ninput_pivot = \"a\"\ninput_coupler = \"b\"\ncoupler_output = \"c\"\noutput_pivot = \"d\"\nrigidity_cv = 0.1\n",
        )
        .unwrap();
        assert_eq!(s.scheme.measurements().len(), 3);
        assert_eq!(s.scheme.rigidity_cv(), 0.1);
        assert_eq!(s.tps_landmarks.unwrap().len(), 4);
    }

    #[test]
    fn errors_point_at_the_table() {
        let e = parse_text("[[measure]]\nname = \"g\"\ndistance = [\"a\", \"b\"]\n[[measure]]\nname = \"g\"\ndistance = [\"a\", \"c\"]\n").unwrap_err();
        assert_eq!(e.line_col().unwrap().0, 4, "{e}"); // the second `[[measure]]`
        let e = parse_text(
            "[[measure]]\nname = \"g\"\ndistance = [\"a\", \"b\"]\nangle = [\"a\", \"b\", \"c\"]\n",
        )
        .unwrap_err();
        assert!(e.message.contains("exactly one of"), "{e}");
        let e = parse_text("[[measure]]\nname = \"g\"\ndistanse = [\"a\", \"b\"]\n").unwrap_err();
        assert!(e.message.contains("distanse"), "{e}");
        assert!(
            parse_text("")
                .unwrap_err()
                .message
                .contains("no measurement")
        );
    }
}
