//! Colours and axis-label wording shared by every figure.

/// Bones, one colour per link (input, coupler, output, ...), blues and greens first.
pub(crate) const BONE_COLOURS: &[&str] = &["#1f5fbf", "#2a9d8f", "#e07b00", "#0b3d91", "#6a994e"];
/// Muscles: purples, always dashed, so they never read as bone.
pub(crate) const MUSCLE_COLOURS: &[&str] = &["#8e44ad", "#c0399b", "#5b2c83"];
/// Fixed (grounded) links: greys, darkest first.
pub(crate) const FIXED_COLOURS: &[&str] = &["#3a3a3a", "#6b6b6b", "#949494"];
/// Series colours of the charts as RGB (mechanisms in the survey).
pub(crate) const SERIES_RGB: &[(u8, u8, u8)] = &[
    (31, 95, 191),
    (224, 123, 0),
    (42, 157, 143),
    (142, 68, 173),
    (192, 57, 43),
    (85, 85, 85),
];

/// The `i`-th entry of a palette, cycling (never panics on an empty palette).
pub(crate) fn pick<T: Copy>(palette: &[T], i: usize, fallback: T) -> T {
    if palette.is_empty() {
        fallback
    } else {
        palette[i % palette.len()]
    }
}

/// The unit shown on an axis: `"length"` is the specimen's unit, `"1"` and `""` show none.
pub(crate) fn display_unit(unit: &str, specimen_units: &str) -> Option<String> {
    match unit {
        "" | "1" => None,
        "length" if specimen_units.trim().is_empty() => None,
        "length" => Some(specimen_units.trim().to_owned()),
        other => Some(other.to_owned()),
    }
}

/// `name (unit)`, or `name` alone when there is no unit to show.
pub(crate) fn axis_label(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) => format!("{name} ({u})"),
        None => name.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_specimen() {
        assert_eq!(display_unit("length", "mm").as_deref(), Some("mm"));
        assert_eq!(display_unit("length", " "), None);
        assert_eq!(display_unit("1", "mm"), None);
        assert_eq!(display_unit("deg", "mm").as_deref(), Some("deg"));
        assert_eq!(axis_label("gape", Some("mm")), "gape (mm)");
        assert_eq!(axis_label("kt", None), "kt");
    }

    #[test]
    fn palettes_cycle() {
        assert_eq!(pick(BONE_COLOURS, BONE_COLOURS.len(), "x"), BONE_COLOURS[0]);
        assert_eq!(pick::<&str>(&[], 3, "x"), "x");
    }
}
