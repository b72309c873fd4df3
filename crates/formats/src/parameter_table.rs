//! Tidy tables of specimen parameters, one row per specimen: caliper link lengths and the
//! starting angle or diagonal of a four-bar (`specimen,species,ground_length,...`), or any
//! other parameter of the mechanism. Columns are parameter keys or their anatomical names
//! (`maxilla_length`); `specimen` is required, `species` optional, and an optional
//! `replicate` column labels repeated measurements of one specimen (as in the landmark CSV);
//! any other column is a grouping column passed through to the outputs, unless it looks like
//! a misspelt parameter (an error). An empty cell leaves the parameter to the set or its default. Read as a
//! stream.

use std::io::Read;
use std::sync::Arc;

use csv::{ByteRecord, Reader};
use linkage_core::mechanism::ParamValue;

use super::group_columns::{GroupColumns, REPLICATE};
use crate::error::{Failure, Severity};
use crate::set::{At, Loc, RawParam, RawSpecimen, SourceFile};

/// The column naming the specimen.
const SPECIMEN: &str = "specimen";

/// Specimens of a parameter table.
pub struct ParameterSpecimens {
    source: Arc<SourceFile>,
    reader: Reader<Box<dyn Read + Send>>,
    specimen: usize,
    /// The `replicate` column, if any: repeated measurements of one specimen (also passed
    /// through to the outputs like a grouping column).
    replicate: Option<usize>,
    /// (column, parameter key as written in the header).
    parameters: Vec<(usize, Arc<str>)>,
    extra: GroupColumns,
    record: ByteRecord,
    done: bool,
}

impl std::fmt::Debug for ParameterSpecimens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParameterSpecimens")
            .field("source", &self.source.name)
            .finish_non_exhaustive()
    }
}

impl ParameterSpecimens {
    /// A reader over `reader`, whose header `original` has been read; `known` are the
    /// mechanism's parameter keys and aliases. `Err` is a file-level failure.
    pub fn new(
        source: &Arc<SourceFile>,
        reader: Reader<Box<dyn Read + Send>>,
        original: &[String],
        known: &[String],
    ) -> Result<Self, Failure> {
        let fatal = |msg: String| Failure::fatal(source, Loc::Line(1), msg);
        let names: Vec<String> = original.iter().map(|h| h.to_ascii_lowercase()).collect();
        let specimen = names.iter().position(|n| n == SPECIMEN).ok_or_else(|| {
            fatal("missing column `specimen`".into()).with_help(
                "a parameter table has one row per specimen: `specimen`, optional `species`, then parameters such as `ground_length`",
            )
        })?;
        let mut parameters = Vec::new();
        let mut others = Vec::new();
        for (i, name) in original.iter().enumerate() {
            if i == specimen {
                continue;
            }
            if known.iter().any(|k| k == name) {
                if parameters
                    .iter()
                    .any(|(_, k): &(usize, Arc<str>)| **k == **name)
                {
                    return Err(fatal(format!("column `{name}` is given twice")));
                }
                parameters.push((i, Arc::from(name.as_str())));
            } else {
                others.push(names[i].clone());
            }
        }
        let known_refs: Vec<&str> = known.iter().map(String::as_str).collect();
        for other in &others {
            if let Some(k) = known_refs.iter().find(|k| looks_like(other, k)) {
                return Err(fatal(format!(
                    "column `{other}` is not a parameter of the mechanism"
                ))
                .with_help(format!(
                    "did you mean `{k}`? Columns that are not parameters are grouping columns, passed through to the outputs"
                )));
            }
        }
        let required: Vec<&str> = parameters
            .iter()
            .map(|(i, _)| names[*i].as_str())
            .chain([SPECIMEN])
            .collect();
        let extra = GroupColumns::from_header(source, original, &required)?;
        Ok(Self {
            source: Arc::clone(source),
            reader,
            specimen,
            replicate: names.iter().position(|n| n == REPLICATE),
            parameters,
            extra,
            record: ByteRecord::new(),
            done: false,
        })
    }

    /// The species and grouping columns.
    pub fn extra(&self) -> &GroupColumns {
        &self.extra
    }

    fn specimen(&self, line: usize) -> Result<RawSpecimen, Failure> {
        let loc = Loc::Line(line);
        let text = |i: usize| -> Result<&str, Failure> {
            // Trimmed as bytes: ASCII blanks are what tables pad with, and only a cell that
            // starts or ends with a non-ASCII byte can have a Unicode blank left to trim.
            let cell = self.record.get(i).unwrap_or(b"").trim_ascii();
            let unicode_ends = |c: &[u8]| {
                !c.first().is_none_or(u8::is_ascii) || !c.last().is_none_or(u8::is_ascii)
            };
            std::str::from_utf8(cell)
                .map(|t| if unicode_ends(cell) { t.trim() } else { t })
                .map_err(|_| Failure::fatal(&self.source, loc.clone(), "CSV is not UTF-8"))
        };
        let id = text(self.specimen)?;
        if id.is_empty() {
            return Err(Failure::new(&self.source, loc, "empty `specimen` cell"));
        }
        let (species, groups) = self.extra.read(&self.record);
        let replicate = match self.replicate {
            Some(i) => Some(text(i)?).filter(|r| !r.is_empty()).map(str::to_owned),
            None => None,
        };
        let mut raw = RawSpecimen {
            id: id.to_owned(),
            loc: loc.clone(),
            species,
            groups,
            replicate,
            parameters: Vec::with_capacity(self.parameters.len()),
            ..RawSpecimen::default()
        };
        for (i, key) in &self.parameters {
            let cell = text(*i)?;
            if cell.is_empty() {
                continue;
            }
            raw.parameters.push(RawParam {
                key: At::new(Arc::clone(key), loc.clone()),
                value: cell_value(cell),
            });
        }
        Ok(raw)
    }
}

/// Whether `column` looks like a misspelling of parameter `key` (`coupler` for
/// `coupler_length`, `diagonl` for `diagonal`).
fn looks_like(column: &str, key: &str) -> bool {
    strsim::levenshtein(column, key) <= 2 || strsim::jaro_winkler(column, key) > 0.9
}

/// A cell as a parameter value: a number, `true`/`false`, or text.
fn cell_value(cell: &str) -> ParamValue {
    if let Ok(x) = cell.parse::<f64>() {
        return ParamValue::Number(x);
    }
    match cell.to_ascii_lowercase().as_str() {
        "true" => ParamValue::Flag(true),
        "false" => ParamValue::Flag(false),
        _ => ParamValue::Text(cell.to_owned()),
    }
}

impl Iterator for ParameterSpecimens {
    type Item = Result<RawSpecimen, Failure>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.reader.read_byte_record(&mut self.record) {
            Ok(false) => {
                self.done = true;
                None
            }
            Err(e) => {
                let line = e
                    .position()
                    .map_or(Loc::Unknown, |p| Loc::Line(p.line() as usize));
                let mut f = Failure::new(&self.source, line, format!("unreadable CSV: {e}"));
                f.severity = Severity::Fatal;
                self.done = true;
                Some(Err(f))
            }
            Ok(true) => {
                let line = self.record.position().map_or(0, |p| p.line() as usize);
                let r = self.specimen(line);
                if let Err(f) = &r {
                    self.done = f.severity == Severity::Fatal;
                }
                Some(r)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &'static str) -> Result<Vec<Result<RawSpecimen, Failure>>, Failure> {
        let src = SourceFile::streamed("t.csv");
        let mut reader = super::super::csv_reader(Box::new(text.as_bytes()));
        let header = super::super::csv_header(&src, &mut reader)?;
        let known = [
            "ground_length",
            "coupler_length",
            "maxilla_length",
            "diagonal",
        ]
        .map(String::from);
        Ok(ParameterSpecimens::new(&src, reader, &header, &known)?.collect())
    }

    #[test]
    fn reads_rows_species_groups_and_empty_cells() {
        let s = read("specimen,species,site,maxilla_length,diagonal\na, Labrus ,reef,1.5,\nb,,lagoon,2,0.5\n")
            .unwrap();
        let a = s[0].as_ref().unwrap();
        assert_eq!(a.species.as_deref(), Some("Labrus"));
        assert_eq!(a.groups, ["reef"]);
        assert_eq!(a.parameters.len(), 1);
        assert_eq!(a.parameters[0].value, ParamValue::Number(1.5));
        let b = s[1].as_ref().unwrap();
        assert_eq!(b.species, None);
        assert_eq!(b.parameters.len(), 2);
    }

    #[test]
    fn cells_are_trimmed_of_ascii_and_unicode_blanks() {
        let s = read("specimen,ground_length,diagonal\n a ,\u{2003}2.5\u{a0} , 1\t\n").unwrap();
        let a = s[0].as_ref().unwrap();
        assert_eq!(a.id, "a");
        assert_eq!(a.parameters[0].value, ParamValue::Number(2.5));
        assert_eq!(a.parameters[1].value, ParamValue::Number(1.0));
    }

    #[test]
    fn misspelt_parameter_column_is_an_error() {
        let e = read("specimen,coupler_lenght\na,1\n").unwrap_err();
        assert!(e.help.unwrap().contains("coupler_length"));
        assert!(read("ground_length\n1\n").is_err());
    }
}
