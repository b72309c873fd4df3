//! Builds the four-bar of one specimen: from its four joint landmarks, or from link lengths
//! (caliper data, published tables) when no coordinates were digitized.

use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
use linkage_core::geometry::{Point, wrap_angle};
use linkage_core::mechanism::{Key, ParamValue, ParameterDef, Specimen, SpecimenError};

use crate::error::{OralHyoidError, bad_parameter};

/// Parameter keys of the link-length input, in the order ground, input, coupler, output.
pub const LENGTH_KEYS: [&str; 4] = [
    "ground_length",
    "input_length",
    "coupler_length",
    "output_length",
];

/// Every parameter key of the link-length input.
pub const LENGTH_INPUT_KEYS: [&str; 7] = [
    "ground_length",
    "input_length",
    "coupler_length",
    "output_length",
    DIAGONAL_KEY,
    INPUT_ANGLE_KEY,
    CROSSED_KEY,
];

/// Distance from the input–coupler joint to the output pivot at the start.
pub const DIAGONAL_KEY: &str = "diagonal";
/// Starting angle from the ground line (input pivot toward output pivot) to the input link.
pub const INPUT_ANGLE_KEY: &str = "input_angle_deg";
/// Switch for the crossed (self-intersecting) closure of a length-built four-bar.
pub const CROSSED_KEY: &str = "crossed";

/// The optional link-length parameters every four-bar mechanism of this crate accepts.
/// Their default `0` means "not given": landmarks are used. (An input angle of exactly 0°
/// puts the input along the fixed link, a degenerate start, so 0 is free to mean absent.)
pub(crate) fn length_parameters() -> Vec<ParameterDef> {
    let mut defs: Vec<ParameterDef> = [
        (
            "ground_length",
            "fixed link length, pivot to pivot (instead of landmarks)",
        ),
        ("input_length", "input link length (instead of landmarks)"),
        (
            "coupler_length",
            "coupler link length (instead of landmarks)",
        ),
        ("output_length", "output link length (instead of landmarks)"),
        (
            DIAGONAL_KEY,
            "starting distance from the input–coupler joint to the output pivot (with lengths)",
        ),
    ]
    .into_iter()
    .map(|(key, meaning)| ParameterDef::number(key, 0.0, "length", meaning))
    .collect();
    defs.push(ParameterDef::number(
        INPUT_ANGLE_KEY,
        0.0,
        "deg",
        "starting angle between the fixed link and the input link (with lengths, instead of diagonal)",
    ));
    defs.push(ParameterDef {
        key: Key::Borrowed(CROSSED_KEY),
        default: ParamValue::Flag(false),
        unit: Key::Borrowed(""),
        meaning: Key::Borrowed(
            "with lengths: assemble the crossed closure instead of the open quadrilateral",
        ),
    });
    defs
}

/// How the four-bar was obtained (landmark-only features need coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometry {
    /// From the four joint landmarks.
    Landmarks,
    /// From link lengths (ground along +x from the origin).
    Lengths,
}

/// Whether `key` is given: present and not the default `0` (so that a caller filling in
/// every default does not switch a landmark specimen to lengths).
fn given(specimen: &Specimen, key: &str) -> bool {
    specimen
        .parameters
        .get(key)
        .is_some_and(|v| v.as_number() != Some(0.0))
}

/// Whether the specimen gives link lengths instead of joint coordinates: any of the four
/// length parameters present and non-zero.
pub fn has_lengths(specimen: &Specimen) -> bool {
    LENGTH_KEYS.iter().any(|k| given(specimen, k))
}

/// The specimen's four-bar, from link lengths when any length parameter is present, from
/// the joint landmarks `joints` (loop order from the input pivot) otherwise.
pub fn four_bar(
    joints: &[Key; 4],
    specimen: &Specimen,
) -> Result<(FourBar, Geometry), OralHyoidError> {
    four_bar_from(specimen, has_lengths(specimen), |i| {
        specimen.landmark(&joints[i])
    })
}

/// [`four_bar`] with the choice of link lengths made ([`has_lengths`] of `specimen`) and
/// the joints read by `joint` (0 to 3, loop order): by name, or at a Monte Carlo
/// replicate's positions.
pub(crate) fn four_bar_from(
    specimen: &Specimen,
    lengths: bool,
    joint: impl Fn(usize) -> Result<Point, SpecimenError>,
) -> Result<(FourBar, Geometry), OralHyoidError> {
    if lengths {
        return from_lengths(specimen).map(|fb| (fb, Geometry::Lengths));
    }
    let p = [joint(0)?, joint(1)?, joint(2)?, joint(3)?];
    FourBar::from_joints(p[0], p[1], p[2], p[3])
        .map(|fb| (fb, Geometry::Landmarks))
        .map_err(|e| OralHyoidError::linkage("building the four-bar from its joints", e))
}

fn required_length(specimen: &Specimen, key: &str) -> Result<f64, SpecimenError> {
    match specimen.parameters.get(key) {
        Some(ParamValue::Number(x)) => Ok(*x),
        Some(other) => Err(bad_parameter(
            key,
            format!("expected a length, found {other}"),
        )),
        None => Err(bad_parameter(
            key,
            format!(
                "missing: a four-bar given by lengths needs all of {}",
                LENGTH_KEYS.join(", ")
            ),
        )),
    }
}

/// The four-bar from `ground_length` … `output_length` and `diagonal` or `input_angle_deg`,
/// in the open closure unless `crossed = true`.
pub fn from_lengths(specimen: &Specimen) -> Result<FourBar, OralHyoidError> {
    let lengths = LinkLengths {
        ground: required_length(specimen, LENGTH_KEYS[0])?,
        input: required_length(specimen, LENGTH_KEYS[1])?,
        coupler: required_length(specimen, LENGTH_KEYS[2])?,
        output: required_length(specimen, LENGTH_KEYS[3])?,
    };
    let crossed = match specimen.parameters.get(CROSSED_KEY) {
        None => false,
        Some(ParamValue::Flag(b)) => *b,
        Some(other) => {
            return Err(bad_parameter(
                CROSSED_KEY,
                format!("expected true or false, found {other}"),
            )
            .into());
        }
    };
    let diagonal = given(specimen, DIAGONAL_KEY);
    let angle = given(specimen, INPUT_ANGLE_KEY);
    let context = "building the four-bar from link lengths";
    // The open quadrilateral has the coupler–output joint on the input's side of the
    // ground line, which is the Left mode when the input is counterclockwise of the ground.
    let open_mode = |input_ccw: bool| {
        let open = if input_ccw {
            AssemblyMode::Left
        } else {
            AssemblyMode::Right
        };
        if crossed { open.flipped() } else { open }
    };
    match (diagonal, angle) {
        (true, false) => {
            let d = specimen.number_or(DIAGONAL_KEY, 0.0)?;
            FourBar::from_lengths_and_diagonal(lengths, d, open_mode(true))
                .map_err(|e| OralHyoidError::linkage(context, e))
        }
        (false, true) => {
            let a = wrap_angle(specimen.number_or(INPUT_ANGLE_KEY, 0.0)?.to_radians());
            FourBar::from_lengths(lengths, a, open_mode(a > 0.0))
                .map_err(|e| OralHyoidError::linkage(context, e))
        }
        (true, true) => Err(bad_parameter(
            DIAGONAL_KEY,
            "give either `diagonal` or `input_angle_deg` to fix the starting position, not both",
        )
        .into()),
        (false, false) => Err(bad_parameter(
            DIAGONAL_KEY,
            "a four-bar given by lengths also needs `diagonal` or `input_angle_deg` (the starting position)",
        )
        .into()),
    }
}
