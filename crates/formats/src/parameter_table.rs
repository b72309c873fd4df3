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

use super::group_columns::GroupColumns;
use crate::error::{Failure, Severity};
use crate::input::{ColumnNames, InputSpec};
use crate::set::{At, Loc, RawParam, RawSpecimen, SourceFile};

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
        for (i, name) in original.iter().enumerate() {
            if i == specimen {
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
            .collect();
        let extra = GroupColumns::from_header_named(source, original, &required, &column_names)?;
        Ok(Self {
            source: Arc::clone(source),
            reader,
            specimen,
            replicate: ColumnNames::find(original, &column_names.replicate),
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
        if self.done {
            return None;
        }
        match crate::read_filled(&mut self.reader, &mut self.record) {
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
                let line = crate::record_line(&self.reader);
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

    #[test]
    fn misspelt_parameter_column_is_an_error() {
        let e = read("specimen,coupler_lenght\na,1\n").unwrap_err();
        assert!(e.help.unwrap().contains("coupler_length"));
        assert!(read("ground_length\n1\n").is_err());
    }
}
