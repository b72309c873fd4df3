//! Wide landmark CSV: one row per specimen, two columns per landmark, as morphometrics
//! spreadsheets and tools write them. The coordinate columns are recognised by name, in any
//! case and any order:
//!
//! | layout | columns | landmark key |
//! |---|---|---|
//! | numbered pairs | `1_x`, `1_y` (also `1.X`, `1.Y`: geomorph's `two.d.array` with `sep = "."`) | `1` |
//! | prefixed | `x1`, `y1`, `X1`, `Y1` (geomorph's interleaved `x1,y1,x2,y2,…` order included) | `1` |
//! | `LM` numbered | `LM1_x`, `LM1_y` | `1` |
//! | named | `jaw_tip_x`, `jaw_tip_y` | `jaw_tip` |
//!
//! A landmark map's numbers refer to the `n` of the columns (`LM7_x` is landmark 7); a named
//! pair is the landmark of its name. A half pair (`3_x` without `3_y`), a gap in the numbers
//! (`6_x … 8_x` with no 7) or two columns for one coordinate (`1_x` and `X1`) is an error that
//! names the columns. The id column (`specimen`, or the map's `[input] specimen`) is
//! required; `species`, `replicate` and every other column are read as in the long layout
//! ([`crate::landmark_csv`]). An empty cell marks the landmark missing. Read as a stream: one
//! record at a time. A row whose cells are all empty is skipped.
//!
//! ```
//! let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
//! let map = formats::read_map_file(&format!("{root}/maps/stickleback-lateral-25.toml")).unwrap();
//! let opts = formats::ReadOptions {
//!     mechanism: Some("oral".into()),
//!     input: map.input.map(std::sync::Arc::new),
//!     ..Default::default()
//! };
//! let input = formats::open(&format!("{root}/csv/stickleback-lateral-25.csv"), &opts).unwrap();
//! assert_eq!(input.header.units.as_deref(), Some("mm"));
//! assert_eq!(input.header.group_columns, ["Lake", "Quality", "V1", "V2"]);
//! let fish: Vec<_> = input.specimens.collect::<Result<_, _>>().unwrap();
//! assert_eq!(fish.len(), 8);
//! assert_eq!((fish[0].id.as_str(), fish[0].landmarks.len()), ("FE-0101", 25));
//! // Pixels from the top of the photo, 9.577 px/mm: mm, y up.
//! let [x, y] = fish[0].landmarks[0].at.unwrap();
//! assert!((x - 424.8 / 9.577).abs() < 1e-9 && (y + 914.8 / 9.577).abs() < 1e-9);
//! ```

use std::io::Read;
use std::sync::Arc;

use csv::ByteRecord;

use crate::error::{Failure, Severity};
use crate::group_columns::GroupColumns;
use crate::input::ColumnNames;
use crate::landmark_csv::parse_xy;
use crate::set::{At, FileLandmark, Loc, RawLandmark, RawSpecimen, SourceFile};

/// Which coordinate a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// The x coordinate.
    X,
    /// The y coordinate.
    Y,
}

/// The landmark and coordinate a wide column holds, from its name (see the module docs), or
/// `None` for any other column.
///
/// ```
/// use formats::landmark_wide::{Axis, coordinate};
/// use formats::set::FileLandmark;
/// assert_eq!(coordinate("1_X"), Some((FileLandmark::Number(1), Axis::X)));
/// assert_eq!(coordinate("y12"), Some((FileLandmark::Number(12), Axis::Y)));
/// assert_eq!(coordinate("LM3_y"), Some((FileLandmark::Number(3), Axis::Y)));
/// assert_eq!(coordinate("jaw_tip_x"), Some((FileLandmark::Name("jaw_tip".into()), Axis::X)));
/// assert_eq!(coordinate("V2"), None);
/// assert_eq!(coordinate("Lake"), None);
/// ```
pub fn coordinate(column: &str) -> Option<(FileLandmark, Axis)> {
    let written = column.trim();
    let lower = written.to_ascii_lowercase();
    let axis = |c: u8| match c {
        b'x' => Some(Axis::X),
        b'y' => Some(Axis::Y),
        _ => None,
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let number = |s: &str| s.parse::<u32>().ok().map(FileLandmark::Number);
    let bytes = lower.as_bytes();
    if bytes.len() >= 3 && matches!(bytes[bytes.len() - 2], b'_' | b'.') {
        if let Some(axis) = axis(bytes[bytes.len() - 1]) {
            let stem = &written[..written.len() - 2];
            let lower_stem = &lower[..lower.len() - 2];
            if digits(lower_stem) {
                return number(lower_stem).map(|n| (n, axis));
            }
            if let Some(rest) = lower_stem.strip_prefix("lm").filter(|r| digits(r)) {
                return number(rest).map(|n| (n, axis));
            }
            if stem.bytes().any(|b| b.is_ascii_alphabetic()) {
                return Some((FileLandmark::Name(stem.to_owned()), axis));
            }
            return None;
        }
    }
    let (first, rest) = lower.split_at_checked(1)?;
    let axis = axis(first.as_bytes()[0])?;
    if digits(rest) {
        return number(rest).map(|n| (n, axis));
    }
    None
}

/// One landmark's columns in a wide header: the landmark, its x column, its y column.
pub type Pair = (FileLandmark, usize, usize);

/// The coordinate columns of a header: one `(landmark, x column, y column)` per landmark,
/// numbered landmarks first in number order, then named ones in file order. `Ok(None)` when
/// the header has no coordinate column (not a wide table); `skip` are columns that are
/// something else whatever their name (parameters, declared columns).
pub fn layout(
    source: &Arc<SourceFile>,
    header: &[String],
    skip: &[usize],
) -> Result<Option<Vec<Pair>>, Failure> {
    let fatal = |msg: String| Failure::fatal(source, Loc::Line(1), msg);
    // (landmark, x, y) as found.
    let mut found: Vec<(FileLandmark, Option<usize>, Option<usize>)> = Vec::new();
    for (i, name) in header.iter().enumerate() {
        if skip.contains(&i) {
            continue;
        }
        let Some((landmark, axis)) = coordinate(name) else {
            continue;
        };
        let slot = found.iter_mut().find(|(l, _, _)| same(l, &landmark));
        let entry = match slot {
            Some(e) => e,
            None => {
                found.push((landmark, None, None));
                found.last_mut().expect("just pushed")
            }
        };
        let cell = match axis {
            Axis::X => &mut entry.1,
            Axis::Y => &mut entry.2,
        };
        if let Some(before) = *cell {
            return Err(fatal(format!(
                "columns `{}` and `{name}` are both the {} of landmark {}: the header is ambiguous",
                header[before],
                if axis == Axis::X { "x" } else { "y" },
                entry.0
            ))
            .with_help("keep one column per coordinate (rename or drop the other)"));
        }
        *cell = Some(i);
    }
    if found.is_empty() {
        return Ok(None);
    }
    let halves: Vec<String> = found
        .iter()
        .filter_map(|(l, x, y)| match (x, y) {
            (Some(x), None) => Some(format!("`{}` (no y column for landmark {l})", header[*x])),
            (None, Some(y)) => Some(format!("`{}` (no x column for landmark {l})", header[*y])),
            _ => None,
        })
        .collect();
    if !halves.is_empty() {
        let shown: Vec<&str> = halves.iter().take(6).map(String::as_str).collect();
        return Err(fatal(format!(
            "half a landmark: {}{}",
            shown.join(", "),
            if halves.len() > 6 {
                format!(" and {} more", halves.len() - 6)
            } else {
                String::new()
            }
        ))
        .with_help(
            "a wide table has two columns per landmark (`1_x`, `1_y`; `x1`, `y1`; `LM1_x`, `LM1_y`; `name_x`, `name_y`)",
        ));
    }
    let mut pairs: Vec<Pair> = found
        .into_iter()
        .map(|(l, x, y)| (l, x.unwrap_or(0), y.unwrap_or(0)))
        .collect();
    // Numbers first, in order; names keep their file order (a stable sort).
    pairs.sort_by_key(|(l, _, _)| match l {
        FileLandmark::Number(n) => (0, *n),
        FileLandmark::Name(_) => (1, 0),
    });
    let numbers: Vec<&Pair> = pairs
        .iter()
        .filter(|(l, _, _)| matches!(l, FileLandmark::Number(_)))
        .collect();
    for w in numbers.windows(2) {
        let (FileLandmark::Number(a), FileLandmark::Number(b)) = (&w[0].0, &w[1].0) else {
            continue;
        };
        if b - a > 1 {
            let missing = if b - a == 2 {
                format!("landmark {} has", a + 1)
            } else {
                format!("landmarks {} to {} have", a + 1, b - 1)
            };
            return Err(fatal(format!(
                "the landmark numbers jump from {a} (`{}`, `{}`) to {b} (`{}`, `{}`): {missing} no columns",
                header[w[0].1], header[w[0].2], header[w[1].1], header[w[1].2]
            ))
            .with_help(
                "number the coordinate columns without gaps (a landmark map's numbers refer to them); an undigitized landmark is an empty cell",
            ));
        }
    }
    Ok(Some(pairs))
}

/// Whether two landmarks are the same: numbers as numbers, names case-insensitively.
fn same(a: &FileLandmark, b: &FileLandmark) -> bool {
    match (a, b) {
        (FileLandmark::Number(a), FileLandmark::Number(b)) => a == b,
        (FileLandmark::Name(a), FileLandmark::Name(b)) => a.eq_ignore_ascii_case(b),
        _ => false,
    }
}

/// Specimens of a wide landmark CSV, one per row.
pub struct WideSpecimens {
    records: WideRecords,
    reader: csv::Reader<Box<dyn Read + Send>>,
    record: ByteRecord,
    done: bool,
}

/// How a wide table's records read: the part of [`WideSpecimens`] that turns one record
/// into a specimen ([`crate::blocks::RecordParser`], for records parsed in blocks).
#[derive(Debug)]
pub struct WideRecords {
    source: Arc<SourceFile>,
    specimen: usize,
    replicate: Option<usize>,
    /// (landmark key as the specimens carry it, x column, y column).
    pairs: Vec<(Arc<str>, usize, usize)>,
    /// The header's column names, for errors.
    header: Vec<String>,
    extra: GroupColumns,
}

impl std::fmt::Debug for WideSpecimens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WideSpecimens")
            .field("source", &self.records.source.name)
            .field("landmarks", &self.records.pairs.len())
            .finish_non_exhaustive()
    }
}

impl WideSpecimens {
    /// A reader over `reader`, whose header `original` has been read and whose coordinate
    /// columns are `pairs` ([`layout`]). `Err` is a file-level failure (no id column, a
    /// misspelt or role-word grouping column).
    pub fn new(
        source: &Arc<SourceFile>,
        reader: csv::Reader<Box<dyn Read + Send>>,
        original: &[String],
        pairs: Vec<Pair>,
        names: &ColumnNames,
    ) -> Result<Self, Failure> {
        let specimen = ColumnNames::find(original, &names.specimen).ok_or_else(|| {
            Failure::fatal(
                source,
                Loc::Line(1),
                format!(
                    "a wide landmark table needs an id column: this one has no `{}` column",
                    names.specimen
                ),
            )
            .with_help(
                "name the id column in the map's [input] (`specimen = \"FishEc\"`, with `--map FILE`), or call it `specimen`",
            )
        })?;
        let mut required: Vec<String> = vec![original[specimen].to_ascii_lowercase()];
        for (_, x, y) in &pairs {
            required.push(original[*x].to_ascii_lowercase());
            required.push(original[*y].to_ascii_lowercase());
        }
        let required: Vec<&str> = required.iter().map(String::as_str).collect();
        let extra = GroupColumns::from_header_named(source, original, &required, names)?;
        let pairs = pairs
            .into_iter()
            .map(|(l, x, y)| {
                let key = match l {
                    FileLandmark::Number(n) => n.to_string(),
                    FileLandmark::Name(name) => name,
                };
                (Arc::from(key), x, y)
            })
            .collect();
        Ok(Self {
            records: WideRecords {
                source: Arc::clone(source),
                specimen,
                replicate: ColumnNames::find(original, &names.replicate),
                pairs,
                header: original.to_vec(),
                extra,
            },
            reader,
            record: ByteRecord::new(),
            done: false,
        })
    }

    /// The species and grouping columns.
    pub fn extra(&self) -> &GroupColumns {
        &self.records.extra
    }

    /// The number of landmarks (coordinate pairs) of each row.
    pub fn landmarks(&self) -> usize {
        self.records.pairs.len()
    }

    /// How the records read, for a body read in blocks instead of through this reader's
    /// own CSV reader ([`crate::stream::RecordStream`]).
    pub fn into_records(self) -> WideRecords {
        self.records
    }
}

impl crate::blocks::RecordParser for WideRecords {
    fn source(&self) -> &Arc<SourceFile> {
        &self.source
    }

    fn specimen(&self, record: &ByteRecord, line: usize) -> Option<Result<RawSpecimen, Failure>> {
        Some(self.read(record, line))
    }
}

impl WideRecords {
    /// The specimen of the row in `record`, read at `line`.
    pub fn read(&self, record: &ByteRecord, line: usize) -> Result<RawSpecimen, Failure> {
        let loc = Loc::Line(line);
        let text = |i: usize| -> Result<&str, Failure> {
            std::str::from_utf8(record.get(i).unwrap_or(b""))
                .map(str::trim)
                .map_err(|_| Failure::fatal(&self.source, loc.clone(), "CSV is not UTF-8"))
        };
        let id = text(self.specimen)?;
        if id.is_empty() {
            return Err(Failure::new(
                &self.source,
                loc,
                format!("empty `{}` cell", self.header[self.specimen]),
            ));
        }
        if record.len() != self.header.len() {
            return Err(Failure::new(
                &self.source,
                loc,
                format!(
                    "the row has {} cells and the header {} columns",
                    record.len(),
                    self.header.len()
                ),
            )
            .for_specimen(id));
        }
        let (species, groups) = self.extra.read(record);
        let replicate = match self.replicate {
            Some(i) => Some(text(i)?).filter(|r| !r.is_empty()).map(str::to_owned),
            None => None,
        };
        let mut landmarks = Vec::with_capacity(self.pairs.len());
        for (key, xi, yi) in &self.pairs {
            let at = parse_xy(text(*xi)?, text(*yi)?).map_err(|m| {
                Failure::new(
                    &self.source,
                    loc.clone(),
                    format!(
                        "landmark {key} (`{}`, `{}`): {m}",
                        self.header[*xi], self.header[*yi]
                    ),
                )
                .for_specimen(id)
            })?;
            landmarks.push(RawLandmark {
                key: At::new(Arc::clone(key), loc.clone()),
                at,
            });
        }
        Ok(RawSpecimen {
            id: id.to_owned(),
            loc,
            landmarks,
            species,
            groups,
            replicate,
            ..RawSpecimen::default()
        })
    }
}

impl Iterator for WideSpecimens {
    type Item = Result<RawSpecimen, Failure>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.done {
            match crate::read_filled(&mut self.reader, &mut self.record) {
                Ok(false) => self.done = true,
                Err(e) => {
                    let line = e
                        .position()
                        .map_or(Loc::Unknown, |p| Loc::Line(p.line() as usize));
                    self.done = true;
                    return Some(Err(Failure::fatal(
                        &self.records.source,
                        line,
                        format!("unreadable CSV: {e}"),
                    )));
                }
                Ok(true) => {
                    let line = crate::record_line(&self.reader);
                    let r = self.records.read(&self.record, line);
                    if let Err(f) = &r {
                        self.done = f.severity == Severity::Fatal;
                    }
                    return Some(r);
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &'static str) -> Result<Vec<Result<RawSpecimen, Failure>>, Failure> {
        let src = SourceFile::streamed("t.csv");
        let mut reader = crate::csv_reader(Box::new(text.as_bytes()));
        let header = crate::csv_header(&src, &mut reader)?;
        let pairs = layout(&src, &header, &[])?.expect("a wide table");
        Ok(WideSpecimens::new(&src, reader, &header, pairs, &ColumnNames::default())?.collect())
    }

    fn keys(r: &RawSpecimen) -> Vec<(&str, Option<[f64; 2]>)> {
        r.landmarks.iter().map(|l| (&*l.key.value, l.at)).collect()
    }

    #[test]
    fn every_layout_reads_the_same_landmarks() {
        let want = [("1", Some([1.0, 2.0])), ("2", Some([3.0, 4.0]))];
        for text in [
            "specimen,1_x,2_x,1_y,2_y\na,1,3,2,4\n",
            "specimen,1_X,1_Y,2_X,2_Y\na,1,2,3,4\n",
            "specimen,x1,y1,x2,y2\na,1,2,3,4\n",
            "specimen,X1,X2,Y1,Y2\na,1,3,2,4\n",
            "specimen,LM1_x,LM1_y,LM2_x,LM2_y\na,1,2,3,4\n",
            "specimen,lm2_x,lm2_y,lm1_x,lm1_y\na,3,4,1,2\n",
            "specimen,1.X,1.Y,2.X,2.Y\na,1,2,3,4\n",
        ] {
            let s = read(text).unwrap_or_else(|e| panic!("{text}: {e}"));
            assert_eq!(keys(s[0].as_ref().unwrap()), want, "{text}");
        }
        let s = read("specimen,jaw_tip_x,jaw_tip_y\na,1,2\n").unwrap();
        assert_eq!(
            keys(s[0].as_ref().unwrap()),
            [("jaw_tip", Some([1.0, 2.0]))]
        );
    }

    #[test]
    fn other_columns_are_species_and_groups_and_empty_cells_are_missing() {
        let s = read("specimen,Lake,species,1_x,1_y,2_x,2_y\na,Mývatn,G. aculeatus,1,2,,\n\n,,,,,,\nb,Thingvallavatn,,5,6,7,8\n")
            .unwrap();
        assert_eq!(s.len(), 2);
        let a = s[0].as_ref().unwrap();
        assert_eq!(a.groups, ["Mývatn"]);
        assert_eq!(a.species.as_deref(), Some("G. aculeatus"));
        assert_eq!(a.landmarks[1].at, None);
        assert_eq!(s[1].as_ref().unwrap().id, "b");
    }

    #[test]
    fn a_bad_cell_fails_its_specimen_only_naming_line_and_columns() {
        let s = read("specimen,1_x,1_y\na,q,2\nb,1,2\n").unwrap();
        let e = s[0].as_ref().unwrap_err();
        assert_eq!(e.loc, Loc::Line(2));
        assert_eq!(e.specimen.as_deref(), Some("a"));
        assert!(e.message.contains("`1_x`, `1_y`"), "{}", e.message);
        assert!(s[1].is_ok());
        let s = read("specimen,1_x,1_y\na,1\n").unwrap();
        assert!(s[0].as_ref().unwrap_err().message.contains("2 cells"));
    }

    #[test]
    fn half_pairs_gaps_and_ambiguous_headers_name_the_columns() {
        let e = read("specimen,1_x,1_y,2_x\n").unwrap_err();
        assert!(
            e.message.contains("`2_x` (no y column for landmark 2)"),
            "{}",
            e.message
        );
        let e = read("specimen,1_x,1_y,2_x,2_y,4_x,4_y\n").unwrap_err();
        assert!(
            e.message
                .contains("jump from 2 (`2_x`, `2_y`) to 4 (`4_x`, `4_y`)"),
            "{}",
            e.message
        );
        assert!(
            e.message.contains("landmark 3 has no columns"),
            "{}",
            e.message
        );
        let e = read("specimen,1_x,1_y,X1\n").unwrap_err();
        assert!(e.message.contains("`1_x` and `X1`"), "{}", e.message);
        let e = read("1_x,1_y\n1,2\n").unwrap_err();
        assert!(e.message.contains("no `specimen` column"), "{}", e.message);
    }

    #[test]
    fn coordinate_ignores_other_columns() {
        for c in [
            "V1", "V2", "Quality", "FishEc", "x", "y", "_x", "1x", "xy1", "x1a",
        ] {
            assert_eq!(coordinate(c), None, "{c}");
        }
    }
}
