//! The `[input]` table of a landmark map: how a lab's files read, declared once for every
//! session of a study (`docs/specimen-sets.md#declaring-the-files-input`).
//!
//! ```toml
//! [input]
//! specimen = "FishEc"          # id column (default `specimen`)
//! species = "Taxon"            # species column (default `species`)
//! replicate = "Rep"            # replicate column (default `replicate`)
//! scale = "V2"                 # a column, or a number
//! scale_is = "pixels_per_unit" # or "units_per_pixel" (tpsDig's SCALE=)
//! units = "mm"
//! y = "down"                   # image rows (default "up", as tpsDig)
//! [input.columns]              # parameter tables: parameter = the file's column
//! suspensorium_length = "Fixed"
//! ```
//!
//! The column keys (`specimen`, `species`, `replicate`, a `scale` column and
//! `[input.columns]`) apply to CSV inputs; `scale` (a number), `scale_is`, `units` and `y`
//! apply to tpsDig and CSV landmark inputs. [`Declared`] applies them to a stream of raw
//! specimens: coordinates are converted to `units` and to y-up.

use std::sync::Arc;

use crate::error::Failure;
use crate::set::{At, Loc, RawSpecimen, SourceFile};

/// The keys an `[input]` table may hold.
pub const INPUT_KEYS: &[&str] = &[
    "specimen",
    "species",
    "replicate",
    "scale",
    "scale_is",
    "units",
    "y",
    "columns",
];

/// Where a file's scale comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Scale {
    /// One factor for every specimen.
    Value(f64),
    /// A column of the file, one factor per specimen (row).
    Column(String),
}

/// How a scale factor reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleIs {
    /// Pixels per unit (a ruler photographed with the fish: `V2` = pixels per mm): the
    /// coordinates are divided by it.
    PixelsPerUnit,
    /// Units per pixel (tpsDig's `SCALE=`): the coordinates are multiplied by it.
    UnitsPerPixel,
}

impl ScaleIs {
    /// The units per pixel of a factor read this way.
    pub fn units_per_pixel(self, factor: f64) -> f64 {
        match self {
            Self::PixelsPerUnit => 1.0 / factor,
            Self::UnitsPerPixel => factor,
        }
    }
}

/// The direction of the file's y axis.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum YAxis {
    /// y grows upwards (tpsDig, the paper's figures): read as is.
    #[default]
    Up,
    /// y grows downwards (image rows, pixel coordinates): negated on reading, so that every
    /// output is in y-up coordinates with counterclockwise-positive angles.
    Down,
}

/// An `[input]` table as read, each value with its place in the map file.
#[derive(Debug, Clone)]
pub struct InputSpec {
    /// The map file (for errors).
    pub source: Arc<SourceFile>,
    /// The `[input]` table.
    pub loc: Loc,
    /// The id column (`specimen` when not given).
    pub specimen: Option<At<String>>,
    /// The species column (`species` when not given).
    pub species: Option<At<String>>,
    /// The replicate column (`replicate` when not given).
    pub replicate: Option<At<String>>,
    /// The scale: a number or a column.
    pub scale: Option<At<Scale>>,
    /// How the scale reads.
    pub scale_is: Option<At<ScaleIs>>,
    /// The unit of the lengths after scaling.
    pub units: Option<At<String>>,
    /// The file's y axis.
    pub y: At<YAxis>,
    /// `[input.columns]`: (parameter key, the file's column), in map order.
    pub columns: Vec<(At<String>, At<String>)>,
}

impl InputSpec {
    /// An empty table of `source` (every default).
    pub fn new(source: &Arc<SourceFile>, loc: Loc) -> Self {
        Self {
            source: Arc::clone(source),
            loc,
            specimen: None,
            species: None,
            replicate: None,
            scale: None,
            scale_is: None,
            units: None,
            y: At::new(YAxis::Up, Loc::Unknown),
            columns: Vec::new(),
        }
    }

    /// The column names the CSV readers look for.
    pub fn column_names(&self) -> ColumnNames {
        let name = |v: &Option<At<String>>, default: &str| {
            v.as_ref()
                .map_or_else(|| default.to_owned(), |a| a.value.clone())
        };
        ColumnNames {
            specimen: name(&self.specimen, "specimen"),
            species: name(&self.species, "species"),
            replicate: name(&self.replicate, "replicate"),
            declared_specimen: self.specimen.is_some(),
            declared_species: self.species.is_some(),
            declared_replicate: self.replicate.is_some(),
            map: self.source.name.clone(),
        }
    }

    /// The scale column, when the scale is one.
    pub fn scale_column(&self) -> Option<&str> {
        match self.scale.as_ref().map(|s| &s.value) {
            Some(Scale::Column(c)) => Some(c),
            _ => None,
        }
    }

    /// A failure at `loc` of the map file (exit 2).
    pub fn fatal(&self, loc: &Loc, message: impl Into<String>) -> Failure {
        Failure::fatal(&self.source, loc.clone(), message)
    }

    /// Checks the keys against each other: a scale needs `scale_is` and a unit, `scale_is`
    /// needs a scale, and a unit claimed for y-down image coordinates needs a scale.
    /// `cli_units` is `--units`; `table` says the file is a parameter table (lengths, which
    /// the y axis does not change).
    pub fn check(&self, cli_units: Option<&str>, table: bool) -> Result<(), Failure> {
        match (&self.scale, &self.scale_is) {
            (Some(s), None) => {
                return Err(self
                    .fatal(&s.loc, "[input] `scale` needs `scale_is`")
                    .with_help(
                        "`scale_is = \"pixels_per_unit\"` (a ruler: pixels per mm) or `scale_is = \"units_per_pixel\"` (tpsDig's SCALE=)",
                    ));
            }
            (None, Some(s)) => {
                return Err(self
                    .fatal(&s.loc, "[input] `scale_is` without a `scale`")
                    .with_help("give `scale = \"COLUMN\"` or `scale = NUMBER`"));
            }
            _ => {}
        }
        let units = self.units.as_ref().map(|u| u.value.as_str());
        if let (Some(u), Some(cli)) = (&self.units, cli_units) {
            if u.value != cli {
                return Err(self
                    .fatal(
                        &u.loc,
                        format!(
                            "[input] says `units = \"{}\"` but --units says `{cli}`",
                            u.value
                        ),
                    )
                    .with_help("give the unit once: in the map's [input] or with --units"));
            }
        }
        if let Some(s) = &self.scale {
            if units.or(cli_units).is_none() {
                return Err(self
                    .fatal(
                        &s.loc,
                        "[input] `scale` converts pixels to a unit, but no unit is given",
                    )
                    .with_help("add `units = \"mm\"` (the unit of the scale) to [input]"));
            }
        }
        if self.scale.is_none() && self.y.value == YAxis::Down && !table {
            if let Some(u) = units.or(cli_units) {
                let loc = self.units.as_ref().map_or(&self.y.loc, |u| &u.loc);
                return Err(self
                    .fatal(
                        loc,
                        format!(
                            "the coordinates are image pixels (`y = \"down\"`) and no `scale` converts them to `{u}`"
                        ),
                    )
                    .with_help(
                        "add `scale = \"COLUMN\"` or `scale = NUMBER` with `scale_is` to [input], or drop the unit (lengths are then in pixels, `px`)",
                    ));
            }
        }
        Ok(())
    }

    /// The unit of the lengths read under this table: `units`, else `--units`, else `px`
    /// for unscaled y-down image coordinates.
    pub fn units(&self, cli_units: Option<&str>) -> Option<String> {
        self.units
            .as_ref()
            .map(|u| u.value.clone())
            .or_else(|| cli_units.map(str::to_owned))
            .or_else(|| {
                (self.scale.is_none() && self.y.value == YAxis::Down).then(|| "px".to_owned())
            })
    }

    /// Whether the table changes coordinates at all.
    pub fn transforms(&self) -> bool {
        self.scale.is_some() || self.y.value == YAxis::Down
    }
}

/// The names of the columns a CSV reader interprets beyond its own (lower-cased when
/// compared: headers are matched case-insensitively).
#[derive(Debug, Clone)]
pub struct ColumnNames {
    /// The id column.
    pub specimen: String,
    /// The species column.
    pub species: String,
    /// The replicate column.
    pub replicate: String,
    /// `specimen` was declared in `[input]` (so a file without it is an error naming the
    /// declaration).
    pub declared_specimen: bool,
    /// `species` was declared in `[input]` (a file without it is an error).
    pub declared_species: bool,
    /// `replicate` was declared in `[input]` (a file without it is an error).
    pub declared_replicate: bool,
    /// The map file that declared them (empty when none did).
    pub map: String,
}

impl Default for ColumnNames {
    fn default() -> Self {
        Self {
            specimen: "specimen".into(),
            species: "species".into(),
            replicate: "replicate".into(),
            declared_specimen: false,
            declared_species: false,
            declared_replicate: false,
            map: String::new(),
        }
    }
}

impl ColumnNames {
    /// The header position of column `name` (case-insensitive, trimmed).
    pub fn find(header: &[String], name: &str) -> Option<usize> {
        header
            .iter()
            .position(|h| h.trim().eq_ignore_ascii_case(name.trim()))
    }

    /// Checks that every column `[input]` declared is in `header`.
    pub fn check_declared(
        &self,
        source: &Arc<SourceFile>,
        header: &[String],
    ) -> Result<(), Failure> {
        for (declared, key, name) in [
            (self.declared_specimen, "specimen", &self.specimen),
            (self.declared_species, "species", &self.species),
            (self.declared_replicate, "replicate", &self.replicate),
        ] {
            if declared && Self::find(header, name).is_none() {
                return Err(missing_column(source, &self.map, key, name, header));
            }
        }
        Ok(())
    }
}

/// The error for a column `[input]` names that the file's header lacks.
pub fn missing_column(
    source: &Arc<SourceFile>,
    map: &str,
    key: &str,
    name: &str,
    header: &[String],
) -> Failure {
    // Coordinate columns are counted, not listed: the other columns are the candidates.
    let known: Vec<&str> = header
        .iter()
        .map(String::as_str)
        .filter(|h| crate::landmark_wide::coordinate(h).is_none())
        .collect();
    let coordinates = header.len() - known.len();
    let listed = match coordinates {
        0 => list(&known),
        n => format!("{} and {n} coordinate columns", list(&known)),
    };
    let lower = name.to_ascii_lowercase();
    let near = known
        .iter()
        .copied()
        .find(|k| strsim::levenshtein(&k.to_ascii_lowercase(), &lower) <= 1)
        .or_else(|| crate::error::closest(name, known.iter().copied()));
    let help = match near {
        Some(k) => format!("did you mean `{k}`? The header has {listed}"),
        None => format!("the header has {listed}"),
    };
    Failure::fatal(
        source,
        Loc::Line(1),
        format!("the map's [input] ({map}) says `{key}` is column `{name}`, which this file lacks"),
    )
    .with_help(help)
}

/// Column names for a message: the first twelve, then a count.
fn list(names: &[&str]) -> String {
    let shown: Vec<String> = names.iter().take(12).map(|n| format!("`{n}`")).collect();
    if names.len() > 12 {
        format!("{}, … ({} columns)", shown.join(", "), names.len())
    } else {
        shown.join(", ")
    }
}

/// A stream of raw specimens with an `[input]` table's scale and y axis applied: every
/// coordinate in `units` and y-up. A specimen whose scale cell is empty, not a number or not
/// positive fails alone, naming its column.
pub struct Declared<I> {
    inner: I,
    declare: Declare,
}

impl<I> std::fmt::Debug for Declared<I> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Declared")
            .field("source", &self.declare.source.name)
            .finish_non_exhaustive()
    }
}

/// What [`Declared`] does to each specimen: an `[input]` table's scale and y axis.
#[derive(Debug, Clone)]
pub struct Declare {
    source: Arc<SourceFile>,
    spec: Arc<InputSpec>,
    /// The scale column's position among the grouping cells.
    scale_group: Option<usize>,
}

/// A record parser with an `[input]` table applied to each specimen it reads (the
/// [`Declared`] of a CSV body read in blocks).
pub struct DeclaredRecords {
    inner: Arc<dyn crate::blocks::RecordParser>,
    declare: Declare,
}

impl DeclaredRecords {
    /// `inner`'s specimens with `declare` applied.
    pub fn new(inner: Arc<dyn crate::blocks::RecordParser>, declare: Declare) -> Self {
        Self { inner, declare }
    }
}

impl crate::blocks::RecordParser for DeclaredRecords {
    fn source(&self) -> &Arc<SourceFile> {
        self.inner.source()
    }

    fn specimen(
        &self,
        record: &csv::ByteRecord,
        line: usize,
    ) -> Option<Result<RawSpecimen, Failure>> {
        Some(
            self.inner
                .specimen(record, line)?
                .and_then(|raw| self.declare.apply(raw)),
        )
    }
}

impl<I> Declared<I> {
    /// `inner` with `spec` applied; `groups` are the file's grouping columns (one of which
    /// is the scale column, when the scale is a column). `Err` when the file lacks the scale
    /// column.
    pub fn new(
        inner: I,
        source: &Arc<SourceFile>,
        spec: &Arc<InputSpec>,
        groups: &[String],
        header: &[String],
    ) -> Result<Self, Failure> {
        Ok(Self {
            inner,
            declare: Declare::new(source, spec, groups, header)?,
        })
    }
}

impl<I> Declared<I> {
    /// `inner` with `declare` applied.
    pub fn with(inner: I, declare: Declare) -> Self {
        Self { inner, declare }
    }
}

impl Declare {
    /// `spec` for a file whose grouping columns are `groups` (one of which is the scale
    /// column, when the scale is a column). `Err` when the file lacks the scale column.
    pub fn new(
        source: &Arc<SourceFile>,
        spec: &Arc<InputSpec>,
        groups: &[String],
        header: &[String],
    ) -> Result<Self, Failure> {
        let scale_group = match spec.scale_column() {
            None => None,
            Some(c) => Some(
                groups
                    .iter()
                    .position(|g| g.eq_ignore_ascii_case(c))
                    .ok_or_else(|| missing_column(source, &spec.source.name, "scale", c, header))?,
            ),
        };
        Ok(Self {
            source: Arc::clone(source),
            spec: Arc::clone(spec),
            scale_group,
        })
    }

    /// The units per pixel of one specimen (1 without a scale).
    fn factor(&self, raw: &RawSpecimen) -> Result<Option<f64>, Failure> {
        let Some(scale) = &self.spec.scale else {
            return Ok(None);
        };
        let how = self
            .spec
            .scale_is
            .as_ref()
            .map_or(ScaleIs::UnitsPerPixel, |s| s.value);
        let (value, what) = match (&scale.value, self.scale_group) {
            (Scale::Value(v), _) => (*v, "[input] `scale`".to_owned()),
            (Scale::Column(c), Some(i)) => {
                let cell = raw.groups.get(i).map_or("", String::as_str);
                let what = format!("scale column `{c}`");
                match cell.parse::<f64>() {
                    Ok(v) => (v, what),
                    Err(_) if cell.is_empty() => {
                        return Err(Failure::new(
                            &self.source,
                            raw.loc.clone(),
                            format!("the {what} is empty: the coordinates cannot be scaled"),
                        ));
                    }
                    Err(_) => {
                        return Err(Failure::new(
                            &self.source,
                            raw.loc.clone(),
                            format!("the {what} is `{cell}`, not a number"),
                        ));
                    }
                }
            }
            (Scale::Column(_), None) => return Ok(None),
        };
        if !(value.is_finite() && value > 0.0) {
            return Err(Failure::new(
                &self.source,
                raw.loc.clone(),
                format!("the {what} is {value}: a scale must be a positive number"),
            ));
        }
        Ok(Some(how.units_per_pixel(value)))
    }

    /// `raw` scaled and turned y-up, or why its scale cell cannot scale it.
    pub fn apply(&self, mut raw: RawSpecimen) -> Result<RawSpecimen, Failure> {
        let factor = self.factor(&raw).map_err(|f| f.for_specimen(&raw.id))?;
        if let Some(f) = factor {
            if raw.scale.is_some() {
                // A set's own [input] meets the `tps_scale` `jawlink import` wrote.
                let message = if Arc::ptr_eq(&self.source, &self.spec.source) {
                    "the specimen's `tps_scale` says its coordinates are already scaled, and the set's [input] `scale` scales them again: give one"
                } else {
                    "the record has its own SCALE= and the map's [input] gives another: give one"
                };
                return Err(
                    Failure::new(&self.source, raw.loc.clone(), message).for_specimen(&raw.id)
                );
            }
            raw.scale = Some(f);
        }
        let sx = factor.unwrap_or(1.0);
        let sy = if self.spec.y.value == YAxis::Down {
            -sx
        } else {
            sx
        };
        for l in &mut raw.landmarks {
            if let Some([x, y]) = &mut l.at {
                // `+ 0.0` keeps a flipped 0 from printing as -0.
                *x = *x * sx + 0.0;
                *y = *y * sy + 0.0;
            }
        }
        Ok(raw)
    }
}

impl<I: Iterator<Item = Result<RawSpecimen, Failure>>> Iterator for Declared<I> {
    type Item = Result<RawSpecimen, Failure>;

    fn next(&mut self) -> Option<Self::Item> {
        Some(self.inner.next()?.and_then(|raw| self.declare.apply(raw)))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.inner.size_hint()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::set::RawLandmark;

    fn spec(text: &str) -> Arc<InputSpec> {
        let src = SourceFile::with_text("m.toml", text);
        Arc::new(
            crate::toml_set::parse_map_file(&src)
                .unwrap()
                .input
                .unwrap(),
        )
    }

    fn specimen(id: &str, scale: &str, at: Option<[f64; 2]>) -> Result<RawSpecimen, Failure> {
        Ok(RawSpecimen {
            id: id.into(),
            groups: vec![scale.into()],
            landmarks: vec![RawLandmark {
                key: At::new(Arc::from("1"), Loc::Unknown),
                at,
            }],
            ..RawSpecimen::default()
        })
    }

    #[test]
    fn scale_and_y_down_give_units_in_y_up_and_a_bad_cell_fails_alone() {
        let s = spec(
            "[input]\nscale = \"V2\"\nscale_is = \"pixels_per_unit\"\nunits = \"mm\"\ny = \"down\"\n",
        );
        s.check(None, false).unwrap();
        let src = SourceFile::streamed("t.csv");
        let header = ["specimen".to_owned(), "v2".to_owned()];
        let inner = vec![
            specimen("a", "10", Some([20.0, 30.0])),
            specimen("b", "x", Some([1.0, 1.0])),
            specimen("c", "4", None),
            specimen("d", "2", Some([4.0, 0.0])),
        ];
        let out: Vec<_> = Declared::new(inner.into_iter(), &src, &s, &["V2".into()], &header)
            .unwrap()
            .collect();
        let a = out[0].as_ref().unwrap();
        assert_eq!(a.landmarks[0].at, Some([2.0, -3.0]));
        assert_eq!(a.scale, Some(0.1));
        let e = out[1].as_ref().unwrap_err();
        assert_eq!(e.specimen.as_deref(), Some("b"));
        assert!(
            e.message.contains("scale column `V2` is `x`"),
            "{}",
            e.message
        );
        assert_eq!(out[2].as_ref().unwrap().landmarks[0].at, None);
        let d = out[3].as_ref().unwrap().landmarks[0].at.unwrap();
        assert!(d[1].is_sign_positive(), "no -0");
        assert!(
            Declared::new(
                std::iter::empty::<Result<RawSpecimen, Failure>>(),
                &src,
                &s,
                &[],
                &header
            )
            .is_err()
        );
    }

    #[test]
    fn units_and_scale_must_agree() {
        let units_per_pixel =
            spec("[input]\nscale = 0.1\nscale_is = \"units_per_pixel\"\nunits = \"cm\"\n");
        units_per_pixel.check(None, false).unwrap();
        assert!(units_per_pixel.check(Some("mm"), false).is_err());
        assert_eq!(units_per_pixel.units(None).as_deref(), Some("cm"));
        assert!(
            spec("[input]\nscale = 0.1\n")
                .check(Some("mm"), false)
                .is_err()
        );
        assert!(
            spec("[input]\nscale = 0.1\nscale_is = \"units_per_pixel\"\n")
                .check(None, false)
                .is_err()
        );
        let pixels = spec("[input]\ny = \"down\"\nunits = \"mm\"\n");
        let e = pixels.check(None, false).unwrap_err();
        assert!(e.message.contains("image pixels"), "{}", e.message);
        // A parameter table's lengths are not pixels.
        pixels.check(None, true).unwrap();
        assert_eq!(
            spec("[input]\ny = \"down\"\n").units(None).as_deref(),
            Some("px")
        );
    }
}
