//! Tidy landmark CSV: header `specimen,landmark,x,y` (any column order), one row per landmark,
//! a specimen's rows consecutive; landmark by name or number; an empty `x` or `y` marks the
//! landmark missing. An optional `species` column gives each specimen its species; an
//! optional `replicate` column labels repeated digitizations of one specimen (the rows of one
//! specimen and replicate are consecutive, and each pair is read as its own specimen; the
//! label is also passed through to the outputs like a grouping column); any other column is
//! a grouping column passed through to the outputs. Read as a stream: memory
//! does not grow with the number of rows.

use std::io::Read;
use std::sync::Arc;

use csv::ByteRecord;

use super::group_columns::GroupColumns;
use crate::error::{Failure, Severity};
use crate::input::ColumnNames;
use crate::set::{At, Loc, RawLandmark, RawSpecimen, SourceFile};

/// Required columns.
const COLUMNS: [&str; 4] = ["specimen", "landmark", "x", "y"];

/// One row: specimen id and replicate (both empty when the same as the previous row's), its
/// landmark (or the row's error), and its species and grouping cells when they open a new
/// specimen.
type Row = (String, String, Result<RawLandmark, Failure>, Cells);

/// A row's species and grouping cells, read only on a specimen's first row.
type Cells = Option<(Option<String>, Vec<String>)>;

/// Specimens of a landmark CSV, one per run of consecutive rows with the same `specimen`.
pub struct CsvSpecimens {
    source: Arc<SourceFile>,
    reader: csv::Reader<Box<dyn Read + Send>>,
    columns: [usize; 4],
    extra: GroupColumns,
    /// The `replicate` column, if any.
    replicate: Option<usize>,
    record: ByteRecord,
    /// The next specimen's first row, read ahead.
    pending: Option<Row>,
    done: bool,
}

impl std::fmt::Debug for CsvSpecimens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvSpecimens")
            .field("source", &self.source.name)
            .finish_non_exhaustive()
    }
}

impl CsvSpecimens {
    /// The species and grouping columns (beyond `specimen`, `landmark`, `x`, `y`).
    pub fn extra(&self) -> &GroupColumns {
        &self.extra
    }

    /// A row's species and grouping cells (`None` when the file has neither).
    fn cells(&self) -> Cells {
        (!self.extra.is_empty()).then(|| self.extra.read(&self.record))
    }

    /// A reader over `reader`, whose header `original` has been read. `Err` is a
    /// file-level failure (a missing or misspelt column).
    pub fn new(
        source: &Arc<SourceFile>,
        reader: csv::Reader<Box<dyn Read + Send>>,
        original: &[String],
    ) -> Result<Self, Failure> {
        Self::new_named(source, reader, original, &ColumnNames::default())
    }

    /// [`CsvSpecimens::new`] with the id, species and replicate columns named as the map's
    /// `[input]` says.
    pub fn new_named(
        source: &Arc<SourceFile>,
        reader: csv::Reader<Box<dyn Read + Send>>,
        original: &[String],
        column_names: &ColumnNames,
    ) -> Result<Self, Failure> {
        let names: Vec<String> = original.iter().map(|h| h.to_ascii_lowercase()).collect();
        let specimen = column_names.specimen.to_ascii_lowercase();
        let wanted = [specimen.as_str(), COLUMNS[1], COLUMNS[2], COLUMNS[3]];
        // `replicate` is also passed through as a grouping column, so that every output row
        // says which digitization it is.
        let extra = GroupColumns::from_header_named(source, original, &wanted, column_names)?;
        let mut columns = [0; 4];
        for (slot, want) in columns.iter_mut().zip(wanted) {
            *slot = names.iter().position(|n| n == want).ok_or_else(|| {
                Failure::fatal(source, Loc::Line(1), format!("missing column `{want}`")).with_help(
                    format!(
                        "the header must be `{},landmark,x,y`",
                        column_names.specimen
                    ),
                )
            })?;
        }
        let replicate = column_names.replicate.to_ascii_lowercase();
        Ok(Self {
            source: Arc::clone(source),
            reader,
            columns,
            extra,
            replicate: names.iter().position(|n| *n == replicate),
            record: ByteRecord::new(),
            pending: None,
            done: false,
        })
    }

    /// The next row, `None` at the end. The id and replicate are only allocated when they
    /// differ from `current`.
    fn row(&mut self, current: (&str, &str)) -> Option<Result<Row, Failure>> {
        match crate::read_filled(&mut self.reader, &mut self.record) {
            Ok(false) => None,
            Err(e) => {
                let line = e
                    .position()
                    .map_or(Loc::Unknown, |p| Loc::Line(p.line() as usize));
                let mut f = Failure::new(&self.source, line, format!("unreadable CSV: {e}"));
                f.severity = Severity::Fatal;
                Some(Err(f))
            }
            Ok(true) => {
                let line = crate::record_line(&self.reader);
                let loc = Loc::Line(line);
                // Fields are trimmed here: cheaper than the reader's record-rebuilding trim.
                let field = |i: usize| {
                    std::str::from_utf8(self.record.get(self.columns[i]).unwrap_or(b""))
                        .map(str::trim)
                };
                let replicate = match self.replicate {
                    Some(i) => {
                        std::str::from_utf8(self.record.get(i).unwrap_or(b"")).map(str::trim)
                    }
                    None => Ok(""),
                };
                let (Ok(id), Ok(key), Ok(x), Ok(y), Ok(replicate)) =
                    (field(0), field(1), field(2), field(3), replicate)
                else {
                    return Some(Err(Failure::fatal(&self.source, loc, "CSV is not UTF-8")));
                };
                if id.is_empty() {
                    return Some(Err(Failure::new(
                        &self.source,
                        loc,
                        "empty `specimen` cell",
                    )));
                }
                let landmark = parse_xy(x, y)
                    .map(|at| RawLandmark {
                        key: At::new(Arc::from(key), loc.clone()),
                        at,
                    })
                    .map_err(|m| Failure::new(&self.source, loc, format!("landmark `{key}`: {m}")));
                if (id, replicate) == current {
                    return Some(Ok((String::new(), String::new(), landmark, None)));
                }
                let (id, replicate) = (id.to_owned(), replicate.to_owned());
                Some(Ok((id, replicate, landmark, self.cells())))
            }
        }
    }
}

impl CsvSpecimens {
    /// An error when this row's species or grouping cells differ from its specimen's first
    /// row (one specimen, one species).
    fn disagreeing_cells(&self, raw: &RawSpecimen) -> Option<Failure> {
        let (species, groups) = self.cells()?;
        let line = crate::record_line(&self.reader);
        if species != raw.species {
            return Some(Failure::new(
                &self.source,
                Loc::Line(line),
                format!(
                    "species `{}` differs from the specimen's first row (`{}`)",
                    species.unwrap_or_default(),
                    raw.species.clone().unwrap_or_default()
                ),
            ));
        }
        let (i, name) = groups
            .iter()
            .zip(&raw.groups)
            .position(|(a, b)| a != b)
            .map(|i| (i, &self.extra.names()[i]))?;
        Some(Failure::new(
            &self.source,
            Loc::Line(line),
            format!(
                "`{name}` is `{}` here but `{}` on the specimen's first row",
                groups[i], raw.groups[i]
            ),
        ))
    }
}

/// An `x`, `y` cell pair: missing when either is empty; otherwise both must be finite
/// numbers.
pub(crate) fn parse_xy(x: &str, y: &str) -> Result<Option<[f64; 2]>, String> {
    if x.is_empty() || y.is_empty() {
        return Ok(None);
    }
    let num = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{s}` is not a finite number"))
    };
    Ok(Some([num(x)?, num(y)?]))
}

/// Adds a row's landmark, or keeps its error (the first one wins).
fn push(l: Result<RawLandmark, Failure>, raw: &mut RawSpecimen, error: &mut Option<Failure>) {
    match l {
        Ok(l) => raw.landmarks.push(l),
        Err(f) => {
            error.get_or_insert(f);
        }
    }
}

impl Iterator for CsvSpecimens {
    type Item = Result<RawSpecimen, Failure>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let (id, replicate, first, cells) = match self.pending.take() {
            Some(p) => p,
            None => match self.row(("", ""))? {
                Ok(p) => p,
                Err(f) => {
                    self.done = f.severity == Severity::Fatal;
                    return Some(Err(f));
                }
            },
        };
        let loc = match &first {
            Ok(l) => l.key.loc.clone(),
            Err(f) => f.loc.clone(),
        };
        let (species, groups) = cells.unwrap_or_default();
        let mut raw = RawSpecimen {
            id,
            loc,
            species,
            groups,
            replicate: (!replicate.is_empty()).then_some(replicate),
            ..RawSpecimen::default()
        };
        let mut error = None;
        push(first, &mut raw, &mut error);
        loop {
            let current = (raw.id.as_str(), raw.replicate.as_deref().unwrap_or(""));
            match self.row(current) {
                None => {
                    self.done = true;
                    break;
                }
                Some(Err(f)) => {
                    self.done = f.severity == Severity::Fatal;
                    if self.done {
                        return Some(Err(f));
                    }
                    error.get_or_insert(f);
                }
                Some(Ok((id, _, l, _))) if id.is_empty() => {
                    if let Some(f) = self.disagreeing_cells(&raw) {
                        error.get_or_insert(f);
                    }
                    push(l, &mut raw, &mut error)
                }
                Some(Ok(next)) => {
                    self.pending = Some(next);
                    break;
                }
            }
        }
        Some(match error {
            Some(f) => Err(f.for_specimen(raw.id)),
            None => Ok(raw),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &'static str) -> Result<Vec<Result<RawSpecimen, Failure>>, Failure> {
        let src = SourceFile::streamed("t.csv");
        let mut reader = super::super::csv_reader(Box::new(text.as_bytes()));
        let header = super::super::csv_header(&src, &mut reader)?;
        Ok(CsvSpecimens::new(&src, reader, &header)?.collect())
    }

    #[test]
    fn groups_consecutive_rows() {
        let s = read("specimen,landmark,x,y\na,1,0,0\na,2,1,0\nb,1,2,2\nb,2,,\n").unwrap();
        assert_eq!(s.len(), 2);
        let b = s[1].as_ref().unwrap();
        assert_eq!(b.id, "b");
        assert_eq!(b.landmarks[1].at, None);
    }

    #[test]
    fn a_replicate_column_splits_a_specimen_into_its_digitizations() {
        let s = read("specimen,replicate,landmark,x,y\na,1,1,0,0\na,1,2,1,0\na,2,1,0.1,0\na,2,2,1,0\nb,,1,2,2\n")
            .unwrap();
        let got: Vec<(&str, Option<&str>, usize)> = s
            .iter()
            .map(|r| {
                let r = r.as_ref().unwrap();
                (r.id.as_str(), r.replicate.as_deref(), r.landmarks.len())
            })
            .collect();
        assert_eq!(
            got,
            [("a", Some("1"), 2), ("a", Some("2"), 2), ("b", None, 1)]
        );
    }

    #[test]
    fn reports_bad_numbers_with_line() {
        let s = read("x,y,specimen,landmark\n1,2,a,1\nq,2,a,2\n").unwrap();
        let e = s[0].as_ref().unwrap_err();
        assert_eq!(e.loc, Loc::Line(3));
        assert!(read("specimen,landmrk,x,y\n").is_err());
    }
}
