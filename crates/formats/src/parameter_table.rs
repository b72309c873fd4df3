//! Tidy tables of specimen parameters, one row per specimen: caliper link lengths and the
//! starting angle or diagonal of a four-bar (`specimen,species,ground_length,...`), or any
//! other parameter of the mechanism. Columns are parameter keys or their anatomical names
//! (`maxilla_length`); `specimen` is required, `species` optional, and an optional
//! `replicate` column labels repeated measurements of one specimen (as in the landmark CSV);
//! any other column is a grouping column passed through to the outputs, unless it looks like
//! a misspelt parameter (an error). An empty cell leaves the parameter to the set or its default. Read as a
//! stream.
//!
//! A `mechanism` column (any case) says which mechanism each row is of, so that one table
//! holds several mechanisms' specimens ([`TableRows`], [`mechanisms_of`]); it is never a
//! parameter or a grouping column.

use std::io::Read;
use std::sync::Arc;

use csv::{ByteRecord, Reader};
use linkage_core::mechanism::ParamValue;

use super::group_columns::GroupColumns;
use crate::error::{Failure, Severity};
use crate::input::{ColumnNames, InputSpec};
use crate::set::{At, Loc, RawParam, RawSpecimen, SourceFile};

/// The name of a parameter table's column of mechanism ids (matched in any case).
pub const MECHANISM_COLUMN: &str = "mechanism";

/// How the rows of a table with a `mechanism` column are read as the table is read for one
/// mechanism ([`ParameterSpecimens::for_mechanism`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum TableRows {
    /// Every row is read as the mechanism (`--mechanism` given): a row naming another fails
    /// (file, line, specimen); a row with an empty cell is the mechanism's.
    #[default]
    All,
    /// The table is split by its `mechanism` column: only the rows naming the mechanism are
    /// read (the others are another mechanism's). A row with an empty cell fails when
    /// `report_empty` (in one mechanism's reading only, so it is reported once) and is
    /// skipped otherwise.
    Only {
        /// Report the rows that name no mechanism.
        report_empty: bool,
    },
}

/// What a CSV says of its mechanisms before it is read ([`mechanisms_of`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TableMechanisms {
    /// The header, each name trimmed (empty when the file cannot be read: reading it then
    /// says why).
    pub header: Vec<String>,
    /// Whether the file reads as a parameter table: no `landmark`, `x`, `y` or landmark
    /// coordinate columns.
    pub table: bool,
    /// For a parameter table with a `mechanism` column: the ids its rows name (trimmed,
    /// distinct in any case, empty cells left out), in first-seen order, each at the line
    /// that first names it. `None` without the column.
    pub mechanisms: Option<Vec<At<String>>>,
}

/// The header of the CSV at `path` and the mechanisms its `mechanism` column names: one
/// pass over that column (nothing else of a row is looked at), none without the column.
pub fn mechanisms_of(path: &str) -> TableMechanisms {
    let Ok(file) = std::fs::File::open(path) else {
        return TableMechanisms::default();
    };
    let source = SourceFile::streamed(path);
    let mut reader = crate::csv_reader(Box::new(std::io::BufReader::with_capacity(1 << 16, file)));
    let Ok(header) = crate::csv_header(&source, &mut reader) else {
        return TableMechanisms::default();
    };
    let table = !header.iter().any(|h| {
        ["landmark", "x", "y"]
            .iter()
            .any(|c| h.eq_ignore_ascii_case(c))
            || crate::landmark_wide::coordinate(h).is_some()
    });
    let column = ColumnNames::find(&header, MECHANISM_COLUMN).filter(|_| table);
    let mechanisms = column.map(|column| {
        let mut ids: Vec<At<String>> = Vec::new();
        let mut record = ByteRecord::new();
        while let Ok(true) = crate::read_filled(&mut reader, &mut record) {
            let cell = String::from_utf8_lossy(record.get(column).unwrap_or(b""));
            let cell = cell.trim();
            if !cell.is_empty() && !ids.iter().any(|i| i.value.eq_ignore_ascii_case(cell)) {
                let line = crate::record_line(&reader);
                ids.push(At::new(cell.to_owned(), Loc::Line(line)));
            }
        }
        ids
    });
    TableMechanisms {
        header,
        table,
        mechanisms,
    }
}

/// Specimens of a parameter table.
pub struct ParameterSpecimens {
    records: ParameterRecords,
    reader: Reader<Box<dyn Read + Send>>,
    record: ByteRecord,
    done: bool,
}

impl std::fmt::Debug for ParameterSpecimens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParameterSpecimens")
            .field("source", &self.records.source.name)
            .finish_non_exhaustive()
    }
}

/// How a parameter table's records read: the part of [`ParameterSpecimens`] that turns one
/// record into a specimen ([`crate::blocks::RecordParser`], for records parsed in blocks).
#[derive(Debug)]
pub struct ParameterRecords {
    source: Arc<SourceFile>,
    specimen: usize,
    /// The `replicate` column, if any: repeated measurements of one specimen (also passed
    /// through to the outputs like a grouping column).
    replicate: Option<usize>,
    /// (column, parameter key as written in the header).
    parameters: Vec<(usize, Arc<str>)>,
    extra: GroupColumns,
    /// The `mechanism` column, if any.
    mechanism_column: Option<usize>,
    /// The mechanism the table is read for, and how its rows are read; `None`: the
    /// `mechanism` column is not looked at.
    rows: Option<(String, TableRows)>,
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
        Self::new_declared(source, reader, original, known, &[], None)
    }

    /// [`ParameterSpecimens::new`] under a map's `[input]` table: its id, species and
    /// replicate columns, and its `[input.columns]` (parameter = the file's column). A
    /// column matches a parameter key or anatomical name case-insensitively
    /// (`Diagonal`, `Suspensorium_Length`). `aliases` are the mechanism's (anatomical name,
    /// key) pairs, for the help of a column named by a link's role (`Fixed`, `In`).
    pub fn new_declared(
        source: &Arc<SourceFile>,
        reader: Reader<Box<dyn Read + Send>>,
        original: &[String],
        known: &[String],
        aliases: &[(String, String)],
        input: Option<&InputSpec>,
    ) -> Result<Self, Failure> {
        let fatal = |msg: String| Failure::fatal(source, Loc::Line(1), msg);
        let column_names = input.map(InputSpec::column_names).unwrap_or_default();
        column_names.check_declared(source, original)?;
        let names: Vec<String> = original.iter().map(|h| h.to_ascii_lowercase()).collect();
        let specimen = ColumnNames::find(original, &column_names.specimen).ok_or_else(|| {
            fatal(format!("missing column `{}`", column_names.specimen)).with_help(
                "a parameter table has one row per specimen: `specimen`, optional `species`, then parameters such as `ground_length` (another id column: `[input] specimen = \"COLUMN\"` in a map file given with `--map`)",
            )
        })?;
        let known_key = |name: &str| known.iter().find(|k| k.eq_ignore_ascii_case(name.trim()));
        // `[input.columns]`: declared columns first.
        let mut declared: Vec<(usize, Arc<str>)> = Vec::new();
        if let Some(input) = input {
            for (param, column) in &input.columns {
                let Some(key) = known_key(&param.value) else {
                    let refs: Vec<&str> = known.iter().map(String::as_str).collect();
                    return Err(input
                        .fatal(
                            &param.loc,
                            format!(
                                "[input.columns] `{}` is not a parameter of the mechanism",
                                param.value
                            ),
                        )
                        .with_help(crate::error::suggest(&param.value, "parameter", &refs)));
                };
                let Some(i) = ColumnNames::find(original, &column.value) else {
                    return Err(crate::input::missing_column(
                        source,
                        &input.source.name,
                        &format!("columns.{}", param.value),
                        &column.value,
                        original,
                    ));
                };
                declared.push((i, Arc::from(key.as_str())));
            }
        }
        let mut parameters: Vec<(usize, Arc<str>)> = Vec::new();
        let mut others = Vec::new();
        let mechanism_column = ColumnNames::find(original, MECHANISM_COLUMN);
        for (i, name) in original.iter().enumerate() {
            if i == specimen || Some(i) == mechanism_column {
                continue;
            }
            let key = match declared.iter().find(|(c, _)| *c == i) {
                Some((_, key)) => Some(Arc::clone(key)),
                None => known_key(name).map(|k| Arc::from(k.as_str())),
            };
            if let Some(key) = key {
                if let Some((j, _)) = parameters.iter().find(|(_, k)| **k == *key) {
                    return Err(fatal(format!(
                        "columns `{}` and `{name}` are both parameter `{key}`",
                        original[*j]
                    ))
                    .with_help("give each parameter once"));
                }
                parameters.push((i, key));
            } else {
                others.push(names[i].clone());
            }
        }
        let known_refs: Vec<&str> = known.iter().map(String::as_str).collect();
        let roles: Vec<&str> = original
            .iter()
            .zip(&names)
            .filter(|(_, n)| others.contains(n))
            .filter(|(_, n)| crate::group_columns::ROLE_WORDS.contains(&n.as_str()))
            .map(|(w, _)| w.as_str())
            .collect();
        if !roles.is_empty() {
            return Err(role_columns(source, &roles, aliases));
        }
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
            .chain([names[specimen].as_str()])
            .chain(mechanism_column.map(|i| names[i].as_str()))
            .collect();
        let extra = GroupColumns::from_header_named(source, original, &required, &column_names)?;
        Ok(Self {
            records: ParameterRecords {
                source: Arc::clone(source),
                specimen,
                replicate: ColumnNames::find(original, &column_names.replicate),
                parameters,
                extra,
                mechanism_column,
                rows: None,
            },
            reader,
            record: ByteRecord::new(),
            done: false,
        })
    }

    /// The table read for `mechanism`: with a `mechanism` column, its rows are read as
    /// `rows` says. Without one, every row is the mechanism's.
    pub fn for_mechanism(mut self, mechanism: &str, rows: TableRows) -> Self {
        self.records.rows = Some((mechanism.to_owned(), rows));
        self
    }

    /// The species and grouping columns.
    pub fn extra(&self) -> &GroupColumns {
        &self.records.extra
    }

    /// How the records read, for a body read in blocks instead of through this reader's
    /// own CSV reader ([`crate::stream::RecordStream`]).
    pub fn into_records(self) -> ParameterRecords {
        self.records
    }
}

impl ParameterRecords {
    /// Whether the row in `record` is read (`Ok(false)`: another mechanism's, skipped), or
    /// why it fails.
    fn row_is_read(&self, record: &ByteRecord, line: usize) -> Result<bool, Failure> {
        let (Some(column), Some((mechanism, rows))) = (self.mechanism_column, &self.rows) else {
            return Ok(true);
        };
        let cell = String::from_utf8_lossy(record.get(column).unwrap_or(b""));
        let cell = cell.trim();
        let id = || {
            let id = record.get(self.specimen).unwrap_or(b"");
            String::from_utf8_lossy(id).trim().to_owned()
        };
        let loc = Loc::Line(line);
        match rows {
            _ if cell.eq_ignore_ascii_case(mechanism) => Ok(true),
            TableRows::All if cell.is_empty() => Ok(true),
            TableRows::All => Err(Failure::new(
                &self.source,
                loc,
                format!("the row's mechanism is `{cell}`, but --mechanism says `{mechanism}`"),
            )
            .for_specimen(id())
            .with_help(format!(
                "leave out --mechanism to run every row with the mechanism its `mechanism` cell names, or run the `{cell}` rows separately"
            ))),
            TableRows::Only { report_empty: true } if cell.is_empty() => Err(Failure::new(
                &self.source,
                loc,
                "empty `mechanism` cell: the row names no mechanism",
            )
            .for_specimen(id())
            .with_help("write the row's mechanism id (`jawlink mechanisms`), or give --mechanism ID for the rows that name none")),
            TableRows::Only { .. } => Ok(false),
        }
    }

    /// The specimen of the row in `record` at `line`, `None` when the row is another
    /// mechanism's.
    pub fn read(&self, record: &ByteRecord, line: usize) -> Option<Result<RawSpecimen, Failure>> {
        match self.row_is_read(record, line) {
            Ok(true) => Some(self.specimen(record, line)),
            Ok(false) => None,
            Err(f) => Some(Err(f)),
        }
    }

    fn specimen(&self, record: &ByteRecord, line: usize) -> Result<RawSpecimen, Failure> {
        let loc = Loc::Line(line);
        let text = |i: usize| -> Result<&str, Failure> {
            // Trimmed as bytes: ASCII blanks are what tables pad with, and only a cell that
            // starts or ends with a non-ASCII byte can have a Unicode blank left to trim.
            let cell = record.get(i).unwrap_or(b"").trim_ascii();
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
        let (species, groups) = self.extra.read(record);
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

impl crate::blocks::RecordParser for ParameterRecords {
    fn source(&self) -> &Arc<SourceFile> {
        &self.source
    }

    fn specimen(&self, record: &ByteRecord, line: usize) -> Option<Result<RawSpecimen, Failure>> {
        self.read(record, line)
    }
}

/// The error for columns named by a link's role in the literature (`Fixed`, `In`,
/// `Coupler`, `Out`, `Diagonal`) that are not parameters of the mechanism by those names: the
/// help gives the `[input.columns]` lines, naming each role's parameter in jawlink's terms by
/// its anatomical name.
fn role_columns(
    source: &Arc<SourceFile>,
    written: &[&str],
    aliases: &[(String, String)],
) -> Failure {
    let mut lines = Vec::new();
    for w in written {
        let key = match w.to_ascii_lowercase().as_str() {
            "fixed" => "ground_length",
            "input" | "in" => "input_length",
            "coupler" => "coupler_length",
            "output" | "out" => "output_length",
            _ => "diagonal",
        };
        let name = aliases
            .iter()
            .find(|(alias, k)| k == key && alias != "fixed_length")
            .map_or(key, |(alias, _)| alias.as_str());
        lines.push(format!("  {name} = \"{w}\""));
    }
    let quoted: Vec<String> = written.iter().map(|w| format!("`{w}`")).collect();
    let (columns, name) = if written.len() == 1 {
        (format!("column {}", quoted[0]), "names a link")
    } else {
        (format!("columns {}", quoted.join(", ")), "name links")
    };
    Failure::fatal(
        source,
        Loc::Line(1),
        format!(
            "{columns} {name} by role, as the literature does, not by parameters of the mechanism; as grouping columns they would leave every specimen without those lengths"
        ),
    )
    .with_help(format!(
        "say which length each is in the `[input.columns]` table of a map file given with `--map FILE`, for example\n  [input.columns]\n{}\nCheck these against the paper's figure: papers assign the roles differently (`jawlink mechanisms` lists the anatomical names)",
        lines.join("\n")
    ))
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
        // Rows of another mechanism are skipped in this loop (a table split by mechanism).
        loop {
            if self.done {
                return None;
            }
            match crate::read_filled(&mut self.reader, &mut self.record) {
                Ok(false) => {
                    self.done = true;
                    return None;
                }
                Err(e) => {
                    let line = e
                        .position()
                        .map_or(Loc::Unknown, |p| Loc::Line(p.line() as usize));
                    let mut f =
                        Failure::new(&self.records.source, line, format!("unreadable CSV: {e}"));
                    f.severity = Severity::Fatal;
                    self.done = true;
                    return Some(Err(f));
                }
                Ok(true) => {
                    let line = crate::record_line(&self.reader);
                    let Some(r) = self.records.read(&self.record, line) else {
                        continue;
                    };
                    if let Err(f) = &r {
                        self.done = f.severity == Severity::Fatal;
                    }
                    return Some(r);
                }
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
    fn columns_match_parameters_in_any_case_and_role_words_say_how_to_map_them() {
        let s = read("Specimen,Diagonal,Ground_Length\na,1,2\n").unwrap();
        let keys: Vec<&str> = s[0]
            .as_ref()
            .unwrap()
            .parameters
            .iter()
            .map(|p| &*p.key.value)
            .collect();
        assert_eq!(keys, ["diagonal", "ground_length"]);
        let e = read("specimen,Fixed,In,diagonal\na,1,2,3\n").unwrap_err();
        assert!(
            e.message
                .contains("columns `Fixed`, `In` name links by role"),
            "{}",
            e.message
        );
        let help = e.help.unwrap();
        assert!(
            help.contains("ground_length = \"Fixed\"") && help.contains("input_length = \"In\""),
            "{help}"
        );
    }

    #[test]
    fn input_columns_declare_the_id_and_parameter_columns() {
        let map = SourceFile::with_text(
            "m.toml",
            "[input]\nspecimen = \"FishEc\"\n[input.columns]\nmaxilla_length = \"Max\"\n",
        );
        let input = crate::toml_set::parse_map_file(&map)
            .unwrap()
            .input
            .unwrap();
        let src = SourceFile::streamed("t.csv");
        let read = |text: &'static str| {
            let mut reader = super::super::csv_reader(Box::new(text.as_bytes()));
            let header = super::super::csv_header(&src, &mut reader).unwrap();
            let known = ["maxilla_length", "diagonal"].map(String::from);
            ParameterSpecimens::new_declared(&src, reader, &header, &known, &[], Some(&input))
                .map(|s| s.collect::<Vec<_>>())
        };
        let s = read("FishEc,Max,Lake\nf1,0.6,Myvatn\n").unwrap();
        let f = s[0].as_ref().unwrap();
        assert_eq!(
            (f.id.as_str(), &*f.parameters[0].key.value),
            ("f1", "maxilla_length")
        );
        assert_eq!(f.groups, ["Myvatn"]);
        let e = read("FishEc,Maxilla\nf1,0.6\n").unwrap_err();
        assert!(
            e.message
                .contains("(m.toml) says `columns.maxilla_length` is column `Max`"),
            "{}",
            e.message
        );
        let e = read("specimen,Max\nf1,0.6\n").unwrap_err();
        assert!(
            e.message.contains("`specimen` is column `FishEc`"),
            "{}",
            e.message
        );
    }

    /// The rows of `text` read for `mechanism` as `rows` says.
    fn read_for(
        text: &'static str,
        mechanism: &str,
        rows: TableRows,
    ) -> Vec<Result<RawSpecimen, Failure>> {
        let src = SourceFile::streamed("t.csv");
        let mut reader = super::super::csv_reader(Box::new(text.as_bytes()));
        let header = super::super::csv_header(&src, &mut reader).unwrap();
        let known = ["ground_length", "opercle_length", "maxilla_length"].map(String::from);
        ParameterSpecimens::new(&src, reader, &header, &known)
            .unwrap()
            .for_mechanism(mechanism, rows)
            .collect()
    }

    const MIXED: &str = "specimen,Mechanism,site,ground_length,maxilla_length,opercle_length\n\
        a,oral,reef,1,0.5,\nb, Opercular ,reef,2,,0.7\nc,,lagoon,3,0.6,\nd,oral,lagoon,4,0.4,\n";

    #[test]
    fn a_mechanism_column_splits_the_table_and_is_no_group() {
        let ids = |rows: &[Result<RawSpecimen, Failure>]| -> Vec<String> {
            rows.iter()
                .map(|r| match r {
                    Ok(s) => s.id.clone(),
                    Err(f) => format!("error {}", f.specimen.as_deref().unwrap_or("")),
                })
                .collect()
        };
        // Only the rows naming the mechanism (any case); an empty cell reported once.
        let oral = read_for(MIXED, "oral", TableRows::Only { report_empty: true });
        assert_eq!(ids(&oral), ["a", "error c", "d"]);
        let a = oral[0].as_ref().unwrap();
        assert_eq!(
            a.groups,
            ["reef"],
            "the mechanism column is not a grouping column"
        );
        assert_eq!(
            a.parameters.len(),
            2,
            "empty cells of the other mechanism's columns are left out"
        );
        let e = oral[1].as_ref().unwrap_err();
        assert!(
            e.message.contains("empty `mechanism` cell"),
            "{}",
            e.message
        );
        assert_eq!(
            (e.loc.clone(), e.severity),
            (Loc::Line(4), Severity::Specimen)
        );
        let opercular = read_for(
            MIXED,
            "opercular",
            TableRows::Only {
                report_empty: false,
            },
        );
        assert_eq!(ids(&opercular), ["b"]);
        // `--mechanism` given: every row is read as it, a row naming another fails.
        let all = read_for(MIXED, "oral", TableRows::All);
        assert_eq!(ids(&all), ["a", "error b", "c", "d"]);
        let e = all[1].as_ref().unwrap_err();
        assert!(
            e.message
                .contains("the row's mechanism is `Opercular`, but --mechanism says `oral`"),
            "{}",
            e.message
        );
        assert_eq!(e.loc, Loc::Line(3));
    }

    #[test]
    fn mechanisms_of_names_each_mechanism_at_its_first_line() {
        let dir =
            std::env::temp_dir().join(format!("jawlink-mechanisms-of-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        std::fs::write(&path, format!("# a comment\n{MIXED}")).unwrap();
        let shape = mechanisms_of(path.to_str().unwrap());
        assert!(shape.table);
        let named: Vec<(String, Loc)> = shape
            .mechanisms
            .unwrap()
            .into_iter()
            .map(|m| (m.value, m.loc))
            .collect();
        assert_eq!(
            named,
            [
                ("oral".to_owned(), Loc::Line(3)),
                ("Opercular".to_owned(), Loc::Line(4))
            ]
        );
        std::fs::write(&path, "specimen,ground_length\na,1\n").unwrap();
        assert_eq!(mechanisms_of(path.to_str().unwrap()).mechanisms, None);
        // A landmark table's `mechanism` column is not looked at.
        std::fs::write(&path, "specimen,mechanism,landmark,x,y\na,oral,1,0,0\n").unwrap();
        let shape = mechanisms_of(path.to_str().unwrap());
        assert!(!shape.table && shape.mechanisms.is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn misspelt_parameter_column_is_an_error() {
        let e = read("specimen,coupler_lenght\na,1\n").unwrap_err();
        assert!(e.help.unwrap().contains("coupler_length"));
        assert!(read("ground_length\n1\n").is_err());
    }
}
