//! The generic four-bar (`four-bar`): four joints, no anatomy, counterclockwise positive.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::sync::LazyLock;

use linkage_core::fourbar::Link;
use linkage_core::mechanism::{
    Key, LandmarkDef, Mechanism, MechanismError, ParamValue, ParameterDef, Quantity,
    ReplicateEvaluator, Specimen, SpecimenError,
};
use linkage_core::report::Report;

use crate::model::{FourBarModel, Opening, ReportedLink};

/// Any planar four-bar given by its four joints (or link lengths): the input is turned by
/// `input_rotation_deg` counterclockwise from the digitized position in `steps` equal steps,
/// and the output and coupler rotations, finite and instantaneous KT (output rotation /
/// input rotation, both counterclockwise positive), transmission angle and Grashof type are
/// reported.
///
/// ```
/// use linkage_core::prelude::*;
/// use oral_hyoid::GenericFourBar;
/// let mut s = Specimen::new("1");
/// s.landmarks.insert("input_pivot".into(), Point::new(0.0, 0.0));
/// s.landmarks.insert("input_coupler".into(), Point::new(0.0, 1.0));
/// s.landmarks.insert("coupler_output".into(), Point::new(3.2, 2.4));
/// s.landmarks.insert("output_pivot".into(), Point::new(4.0, 0.0));
/// let r = GenericFourBar.simulate(&s).unwrap();
/// assert_eq!(r.summary_value("input_rotation_deg"), Some(30.0));
/// assert!(r.summary_value("kt").unwrap().abs() < 1.0);
/// assert_eq!(r.label("grashof_type"), Some("crank_rocker"));
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GenericFourBar;

/// Registry id of [`GenericFourBar`].
pub const GENERIC_ID: &str = "four-bar";

const DESCRIPTION: &str = "Generic planar four-bar. Landmarks in loop order: input pivot (1), \
input–coupler joint (2), coupler–output joint (3), output pivot (4); or, instead of landmarks, \
the parameters ground_length, input_length, coupler_length, output_length with diagonal or \
input_angle_deg (landmarks are then not needed). The input turns input_rotation_deg \
(counterclockwise positive) in `steps` steps; kt = output rotation / input rotation (signed, \
counterclockwise positive). A set-level [linkage] table declares a named four-bar with \
anatomical opening, muscle drivers and tracked points (docs/oral-hyoid.md).";

const LANDMARKS: [LandmarkDef; 4] = [
    LandmarkDef::new(1, "input_pivot", "Grounded pivot of the input link"),
    LandmarkDef::new(
        2,
        "input_coupler",
        "Joint between the input link and the coupler",
    ),
    LandmarkDef::new(
        3,
        "coupler_output",
        "Joint between the coupler and the output link",
    ),
    LandmarkDef::new(4, "output_pivot", "Grounded pivot of the output link"),
];

static MODEL: LazyLock<FourBarModel> = LazyLock::new(|| {
    let b = |s: &'static str| Cow::Borrowed(s);
    FourBarModel {
        joints: LANDMARKS.map(|l| l.name),
        links: [b("input"), b("coupler"), b("output"), b("ground")],
        landmarks: LANDMARKS.to_vec(),
        parameters: FourBarModel::base_parameters(
            30.0,
            "rotation of the input link from the digitized position, counterclockwise positive",
        ),
        summary: Vec::new(),
        steps: Vec::new(),
        opening: Opening::CounterClockwise,
        reported: vec![
            ReportedLink {
                link: Link::Output,
                name: b("output"),
                rotation: b("output_rotation_deg"),
                kt: b("kt"),
                kt_start: b("kt_instantaneous_start"),
                kt_end: b("kt_instantaneous_end"),
                kt_step: b("kt_instantaneous"),
            },
            ReportedLink {
                link: Link::Coupler,
                name: b("coupler"),
                rotation: b("coupler_rotation_deg"),
                kt: b("coupler_kt"),
                kt_start: b("coupler_kt_instantaneous_start"),
                kt_end: b("coupler_kt_instantaneous_end"),
                kt_step: b("coupler_kt_instantaneous"),
            },
        ],
        headline_alias: false,
        default_rotation_deg: 30.0,
        shortening: None,
        points: Vec::new(),
        kt_magnitude: false,
        frame: None,
        outputs: Vec::new(),
    }
    .with_quantities()
});

impl Mechanism for GenericFourBar {
    fn id(&self) -> &str {
        GENERIC_ID
    }

    fn description(&self) -> &str {
        DESCRIPTION
    }

    fn landmarks(&self) -> &[LandmarkDef] {
        &MODEL.landmarks
    }

    fn parameters(&self) -> &[ParameterDef] {
        &MODEL.parameters
    }

    fn summary_quantities(&self) -> &[Quantity] {
        &MODEL.summary
    }

    fn reported_quantities(&self, set: &Specimen) -> std::borrow::Cow<'_, [Quantity]> {
        MODEL.reported_quantities(set)
    }

    fn step_quantities(&self) -> &[Quantity] {
        &MODEL.steps
    }

    fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        MODEL.simulate(specimen).map_err(Into::into)
    }

    fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        MODEL.summarize(specimen).map_err(Into::into)
    }

    fn summarize_into(
        &self,
        specimen: &Specimen,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        MODEL.summarize_into(specimen, report).map_err(Into::into)
    }

    fn summarize_keys_into(
        &self,
        specimen: &Specimen,
        wanted: &dyn Fn(&str) -> bool,
        report: &mut Report,
    ) -> Result<(), MechanismError> {
        MODEL
            .summarize_keys_into(specimen, wanted, report)
            .map_err(Into::into)
    }

    fn prepare_replicates<'a>(
        &'a self,
        specimen: &'a Specimen,
        lengths: &[&str],
        keys: &[Key],
    ) -> Option<Box<dyn ReplicateEvaluator + 'a>> {
        let prepared = MODEL.prepare_replicates(Cow::Borrowed(specimen), lengths, keys)?;
        Some(Box::new(prepared))
    }

    fn declare(
        &self,
        declaration: &BTreeMap<String, ParamValue>,
    ) -> Result<Option<Box<dyn Mechanism>>, SpecimenError> {
        crate::user::UserFourBar::declare(declaration)
            .map(|m| Some(Box::new(m) as Box<dyn Mechanism>))
    }
}
