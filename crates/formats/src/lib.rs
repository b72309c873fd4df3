//! # formats: a lab's files read the way `jawlink` reads them
//!
//! Every input format of jawlink as a library: specimen-set TOML ([`toml_set`], with its
//! landmark maps), tpsDig ([`tps`]), tidy landmark CSV ([`landmark_csv`]), parameter
//! (caliper) tables ([`parameter_table`]) and the frame files of `jawlink kinematics`
//! ([`frames`]: DeepLabCut, SLEAP, tidy CSV, tpsDig). Each input becomes a [`SetHeader`] and
//! a stream of [`RawSpecimen`]s, before anything is checked against a mechanism; errors are
//! values ([`Failure`]) that name the file, line, column and specimen. Nothing here prints.
//!
//! The outputs are here too ([`write`]): the summary table, `summary.csv`, `steps.csv`,
//! `summary-long.csv`, the JSON document, `uncertainty.csv` and the kinematics tables, written
//! from [`Report`](linkage_core::report::Report)s exactly as `jawlink` writes them.
//!
//! ```
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/tps/grubich-westneat-2006.tps");
//! let opts = formats::ReadOptions {
//!     mechanism: Some("pharyngeal".into()),
//!     ..Default::default()
//! };
//! let input = formats::open(path, &opts).unwrap();
//! assert_eq!(input.header.mechanism.value, "pharyngeal");
//! let specimens: Vec<_> = input.specimens.collect::<Result<_, _>>().unwrap();
//! assert_eq!(specimens.len(), 6);
//! ```

pub mod blocks;
pub mod error;
pub mod frames;
pub mod group_columns;
pub mod input;
pub mod landmark_csv;
pub mod landmark_wide;
pub mod line_endings;
pub mod linkage_file;
pub mod parameter_table;
pub mod set;
pub mod stream;
pub mod tee;
pub mod toml_set;
pub mod tps;
pub mod write;

use std::path::Path;
use std::sync::Arc;

pub use crate::error::{Failure, Severity};
use crate::set::{At, Loc, RawSpecimen, SetHeader, SourceFile};

/// Options for inputs that carry no header of their own (tpsDig, landmark CSV).
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// `--mechanism`: required for tpsDig and CSV inputs.
    pub mechanism: Option<String>,
    /// `--species`.
    pub species: Option<String>,
    /// `--units`.
    pub units: Option<String>,
    /// How tpsDig files are read (`--negative-missing`, `--id`, `--ignore-scale`).
    pub tps: tps::TpsOptions,
    /// The mechanism's parameter keys and aliases: the columns a parameter table may have.
    pub parameter_keys: Vec<String>,
    /// The mechanism's (anatomical name, parameter key) pairs, for the help of a parameter
    /// table column named by a link's role (`Fixed`, `In`).
    pub parameter_aliases: Vec<(String, String)>,
    /// The map file's `[input]` table: how the file reads (its id, species and scale
    /// columns, scale, units, y axis and parameter columns; [`input`]).
    pub input: Option<std::sync::Arc<input::InputSpec>>,
    /// How a parameter table's `mechanism` column is read (every row as `mechanism`, or
    /// only the rows naming it; [`parameter_table::TableRows`]).
    pub table_rows: parameter_table::TableRows,
}

/// A CSV reader as every CSV input is read: `#` comments, ragged rows allowed (reported per
/// row), headers trimmed, any line ending (read as `\n`, so that line numbers are the file's:
/// [`line_endings`]).
pub fn csv_reader(
    input: Box<dyn std::io::Read + Send>,
) -> csv::Reader<Box<dyn std::io::Read + Send>> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::Headers)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(Box::new(line_endings::Lf::new(input)))
}

/// Reads the next record that is not blank into `record`; `Ok(false)` at the end. A row of
/// empty cells (a spreadsheet's `,,,`) is skipped like a blank line.
pub(crate) fn read_filled(
    reader: &mut csv::Reader<Box<dyn std::io::Read + Send>>,
    record: &mut csv::ByteRecord,
) -> csv::Result<bool> {
    loop {
        if !reader.read_byte_record(record)? {
            return Ok(false);
        }
        if !record.iter().all(|c| c.trim_ascii().is_empty()) {
            return Ok(true);
        }
    }
}

/// The header of a CSV input, each name trimmed.
pub fn csv_header(
    source: &std::sync::Arc<SourceFile>,
    reader: &mut csv::Reader<Box<dyn std::io::Read + Send>>,
) -> Result<Vec<String>, Failure> {
    let header = reader
        .byte_headers()
        .map_err(|e| Failure::fatal(source, Loc::Line(1), format!("unreadable CSV: {e}")))?;
    Ok(header
        .iter()
        .map(|h| String::from_utf8_lossy(h).trim().to_owned())
        .collect())
}

/// The 1-based line of a CSV's header, once [`csv_header`] has read it (after `#` comment
/// lines, it is not line 1; [`record_line`]).
pub fn csv_header_line(reader: &csv::Reader<Box<dyn std::io::Read + Send>>) -> usize {
    record_line(reader)
}

/// The 1-based line of the record a [`csv_reader`] has just read. The csv crate's own record
/// position is where its read began, before the blank and `#` lines it skipped; the reader
/// stands at the start of the line after the record instead, its line end consumed (the
/// [`line_endings`] wrapper makes every ending one `\n` and ends the last line).
pub fn record_line(reader: &csv::Reader<Box<dyn std::io::Read + Send>>) -> usize {
    (reader.position().line() as usize).saturating_sub(1).max(1)
}

/// `f` with the header's line in place of line 1 when it is about `source`'s header (the
/// readers say line 1 for their header).
fn at_header(mut f: Failure, source: &std::sync::Arc<SourceFile>, line: usize) -> Failure {
    if std::sync::Arc::ptr_eq(&f.source, source) && f.loc == Loc::Line(1) {
        f.loc = Loc::Line(line);
    }
    f
}

pub use crate::stream::SpecimenStream;

/// One opened input file.
pub struct Input {
    /// Mechanism, species, set parameters.
    pub header: SetHeader,
    /// The specimens, read lazily for CSV.
    pub specimens: SpecimenStream,
    /// What a user should know about how the file was read (lines skipped, names read as
    /// replicates, scale applied in part), one sentence each, without the file name.
    pub notes: Vec<String>,
    /// The file is a parameter table: its rows depend on the mechanism it was read for
    /// (its parameter columns), unlike a landmark file's, which every mechanism of a map
    /// can share ([`tee`]).
    pub parameter_table: bool,
}

impl std::fmt::Debug for Input {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Input")
            .field("header", &self.header)
            .finish_non_exhaustive()
    }
}

/// The kind of an input file, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A specimen-set TOML.
    Toml,
    /// A tpsDig file.
    Tps,
    /// A tidy landmark CSV.
    Csv,
}

impl Format {
    /// The format of `path`, from its extension (case-insensitive).
    pub fn of(path: &str) -> Option<Self> {
        let ext = Path::new(path).extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "toml" => Some(Self::Toml),
            "tps" => Some(Self::Tps),
            "csv" => Some(Self::Csv),
            _ => None,
        }
    }
}

/// The file name without directories and extension.
///
/// ```
/// assert_eq!(formats::file_stem("data/fish1.tps"), "fish1");
/// ```
pub fn file_stem(path: &str) -> String {
    Path::new(path)
        .file_stem()
        .map_or_else(|| path.to_owned(), |s| s.to_string_lossy().into_owned())
}

/// Reads a landmark-map file (`--map`) that must hold `[map.<mechanism>]` tables. `Err` is a
/// file-level failure (exit 2).
pub fn read_map(path: &str) -> Result<std::sync::Arc<crate::set::LandmarkMap>, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            format!("cannot read the landmark map: {e}"),
        )
    })?;
    let source = SourceFile::with_text(path, text);
    toml_set::parse_map(&source).map(std::sync::Arc::new)
}

/// Reads a map file (`--map`): its landmark map and its `[input]` table, either of which may
/// be absent. `Err` is a file-level failure (exit 2).
///
/// ```
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/maps/stickleback-lateral-25.toml");
/// let file = formats::read_map_file(path).unwrap();
/// let input = file.input.unwrap();
/// assert_eq!(input.specimen.unwrap().value, "FishEc");
/// assert!(file.map.is_some());
/// ```
pub fn read_map_file(path: &str) -> Result<toml_set::MapFile, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            format!("cannot read the landmark map: {e}"),
        )
    })?;
    let source = SourceFile::with_text(path, text);
    toml_set::parse_map_file(&source)
}

/// A specimen set's specimens with its own `[input]` table applied (coordinates scaled and
/// turned y-up) and `header.units` settled: the set's `units`, else its `[input]` `units`,
/// else `cli_units` (`--units`, for a set that names none), else `px` for unscaled y-down
/// coordinates. `Err` (exit 2) for a unit claimed for pixels, a `scale` without a unit.
fn declared_set(
    header: &mut SetHeader,
    specimens: Vec<Result<RawSpecimen, Failure>>,
    cli_units: Option<&str>,
) -> Result<SpecimenStream, Failure> {
    let Some(input) = header.input.clone() else {
        header.units = header.units.take().or_else(|| cli_units.map(str::to_owned));
        return Ok(SpecimenStream::serial(specimens.into_iter()));
    };
    // What the coordinates are claimed to be in once [input] has converted them.
    let claim = match (&input.units, &header.units) {
        (None, None) => cli_units,
        (_, set) => set.as_deref(),
    };
    input.check(claim, false)?;
    header.units = input.units(claim);
    if !input.transforms() {
        return Ok(SpecimenStream::serial(specimens.into_iter()));
    }
    let source = Arc::clone(&header.source);
    Ok(SpecimenStream::serial(input::Declared::new(
        specimens.into_iter(),
        &source,
        &input,
        &[],
        &[],
    )?))
}

/// Opens `path`. `Err` is a file-level failure (exit 2).
pub fn open(path: &str, opts: &ReadOptions) -> Result<Input, Failure> {
    let format = Format::of(path).ok_or_else(|| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            "unknown input type: expected a .toml, .tps or .csv file",
        )
    })?;
    let unreadable = |e: std::io::Error| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            format!("cannot read: {e}"),
        )
    };
    if format == Format::Toml {
        let text = std::fs::read_to_string(path).map_err(unreadable)?;
        let source = SourceFile::with_text(path, text);
        let (mut header, mut specimens) = toml_set::parse(&source)?;
        // After the set's own `[specimens.groups]` columns.
        let records = tps::record_columns(specimens.iter_mut().flatten().collect());
        header.group_columns.extend(records);
        header.species = header.species.or_else(|| opts.species.clone());
        let specimens = declared_set(&mut header, specimens, opts.units.as_deref())?;
        return Ok(Input {
            header,
            specimens,
            notes: Vec::new(),
            parameter_table: false,
        });
    }
    let Some(mechanism) = opts.mechanism.clone() else {
        return Err(Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            "tpsDig and CSV inputs need `--mechanism <ID>`",
        )
        .with_help("list the registered ids with `jawlink mechanisms`"));
    };
    let mut extra = group_columns::GroupColumns::default();
    let mut notes = Vec::new();
    let mut tps_groups = Vec::new();
    let mut header_names: Vec<String> = Vec::new();
    let mut header_line = 1;
    // A parameter table: lengths, which neither a scale nor the y axis changes.
    let mut table = false;
    let (source, specimens): (_, SpecimenStream) = match format {
        Format::Tps => {
            if let Some(c) = opts.input.as_ref().and_then(|i| i.scale_column()) {
                let input = opts.input.as_ref().expect("checked");
                let loc = input.scale.as_ref().map_or(Loc::Unknown, |s| s.loc.clone());
                return Err(input
                    .fatal(
                        &loc,
                        format!("[input] `scale = \"{c}\"` is a column, and a tpsDig file has none"),
                    )
                    .with_help(format!(
                        "{path}: give the scale as a number (`scale = 0.01` with `scale_is`), or tpsDig's own SCALE= lines"
                    )));
            }
            let bytes = std::fs::read(path).map_err(unreadable)?;
            let source = SourceFile::with_text(path, String::from_utf8_lossy(&bytes));
            let parsed = tps::parse(&source, opts.tps)?;
            notes = parsed.notes;
            tps_groups = parsed.group_columns;
            (source, SpecimenStream::serial(parsed.records.into_iter()))
        }
        _ => {
            let file = std::fs::File::open(path).map_err(unreadable)?;
            let source = SourceFile::streamed(path);
            // The header is read from its own bytes; the body is cut into blocks of
            // records (parsed in parallel by `jawlink run`), or read as one stream again
            // by the long layout's reader.
            let mut blocks = blocks::BlockReader::new(Box::new(file));
            let head = blocks.header().map_err(|e| {
                let e = csv::Error::from(e);
                Failure::fatal(&source, Loc::Line(1), format!("unreadable CSV: {e}"))
            })?;
            let mut reader = csv_reader(Box::new(std::io::Cursor::new(head.clone())));
            let header = csv_header(&source, &mut reader)?;
            header_line = csv_header_line(&reader);
            if let [only] = &header[..] {
                if only.contains(';') {
                    return Err(Failure::fatal(
                        &source,
                        Loc::Line(header_line),
                        format!("the columns are separated by `;`, not `,`: `{only}`"),
                    )
                    .with_help(
                        "a spreadsheet in a comma-decimal locale wrote it; save it as CSV with `,` between columns and `.` in numbers (LibreOffice: Save As, Text CSV, field delimiter `,`)",
                    ));
                }
            }
            let here = |f: Failure| at_header(f, &source, header_line);
            let names = opts
                .input
                .as_ref()
                .map(|i| i.column_names())
                .unwrap_or_default();
            let landmarks = ["landmark", "x", "y"]
                .iter()
                .any(|c| header.iter().any(|h| h.eq_ignore_ascii_case(c)));
            // Columns that are something else whatever their name: parameters and the
            // columns `[input]` declares.
            let skip: Vec<usize> = header
                .iter()
                .enumerate()
                .filter(|(_, h)| {
                    opts.parameter_keys
                        .iter()
                        .any(|k| k.eq_ignore_ascii_case(h))
                        || [&names.specimen, &names.species, &names.replicate]
                            .iter()
                            .any(|n| n.eq_ignore_ascii_case(h))
                        || opts.input.as_ref().is_some_and(|i| {
                            i.scale_column().is_some_and(|c| c.eq_ignore_ascii_case(h))
                                || i.columns
                                    .iter()
                                    .any(|(_, c)| c.value.eq_ignore_ascii_case(h))
                        })
                })
                .map(|(i, _)| i)
                .collect();
            let wide = if landmarks {
                None
            } else {
                landmark_wide::layout(&source, &header, &skip).map_err(here)?
            };
            if landmarks || wide.is_some() {
                names.check_declared(&source, &header).map_err(here)?;
            }
            let stream: SpecimenStream = if landmarks {
                // The long layout's specimens span rows: one reader reads the whole file.
                let mut reader = csv_reader(Box::new(std::io::Read::chain(
                    std::io::Cursor::new(head),
                    blocks.into_reader(),
                )));
                csv_header(&source, &mut reader)?;
                let stream =
                    landmark_csv::CsvSpecimens::new_named(&source, reader, &header, &names)
                        .map_err(here)?;
                extra = stream.extra().clone();
                SpecimenStream::serial(stream)
            } else if let Some(pairs) = wide {
                let stream =
                    landmark_wide::WideSpecimens::new(&source, reader, &header, pairs, &names)
                        .map_err(here)?;
                extra = stream.extra().clone();
                SpecimenStream::Records(stream::RecordStream::read(
                    blocks,
                    Arc::new(stream.into_records()),
                ))
            } else {
                if let Some((input, scale)) = opts
                    .input
                    .as_ref()
                    .and_then(|i| Some((i, i.scale.as_ref()?)))
                {
                    return Err(input
                        .fatal(
                            &scale.loc,
                            format!(
                                "{path} is a parameter table (lengths, no coordinates): [input] `scale` applies to landmark coordinates"
                            ),
                        )
                        .with_help("give the table's lengths in `units`, or use a map without `scale` for it"));
                }
                table = true;
                let stream = parameter_table::ParameterSpecimens::new_declared(
                    &source,
                    reader,
                    &header,
                    &opts.parameter_keys,
                    &opts.parameter_aliases,
                    opts.input.as_deref(),
                )
                .map_err(here)?
                .for_mechanism(&mechanism, opts.table_rows);
                extra = stream.extra().clone();
                SpecimenStream::Records(stream::RecordStream::read(
                    blocks,
                    Arc::new(stream.into_records()),
                ))
            };
            header_names = header;
            (source, stream)
        }
    };
    if let Some(input) = &opts.input {
        input.check(opts.units.as_deref(), table)?;
    }
    let specimens = match opts.input.as_ref().filter(|i| i.transforms() && !table) {
        Some(input) => {
            let declare = input::Declare::new(&source, input, extra.names(), &header_names)
                .map_err(|f| at_header(f, &source, header_line))?;
            match specimens {
                SpecimenStream::Records(records) => SpecimenStream::Records(
                    records
                        .map_parser(|inner| Arc::new(input::DeclaredRecords::new(inner, declare))),
                ),
                SpecimenStream::Serial(specimens) => {
                    SpecimenStream::serial(input::Declared::with(specimens, declare))
                }
            }
        }
        None => specimens,
    };
    let mut header = SetHeader::new(source, At::new(mechanism, Loc::Unknown));
    header.species = opts.species.clone();
    header.units = match &opts.input {
        Some(input) if !table => input.units(opts.units.as_deref()),
        Some(input) => input
            .units
            .as_ref()
            .map(|u| u.value.clone())
            .or_else(|| opts.units.clone()),
        None => opts.units.clone(),
    };
    header.positional = format == Format::Tps;
    header.group_columns = extra.names().to_vec();
    header.group_columns.extend(tps_groups);
    header.species_column = extra.has_species();
    Ok(Input {
        header,
        specimens,
        notes,
        parameter_table: table,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The specimens of set `text` as [`open`] reads them, and their units.
    fn read_set(
        text: &str,
        cli_units: Option<&str>,
    ) -> Result<(Option<String>, Vec<RawSpecimen>), Failure> {
        let source = SourceFile::with_text("s.toml", text);
        let (mut header, specimens) = toml_set::parse(&source)?;
        let stream = declared_set(&mut header, specimens, cli_units)?;
        let specimens = stream.collect::<Result<Vec<_>, _>>()?;
        Ok((header.units, specimens))
    }

    const SPECIMEN: &str =
        "[[specimens]]\nid = \"a\"\n[specimens.landmarks]\n1 = [20, 30]\n2 = [0, 5]\n";

    #[test]
    fn a_set_s_own_input_scales_and_mirrors_its_coordinates() {
        let (units, s) = read_set(
            &format!(
                "mechanism = \"m\"\n[input]\nscale = 10\nscale_is = \"pixels_per_unit\"\nunits = \"mm\"\ny = \"down\"\n{SPECIMEN}"
            ),
            Some("cm"),
        )
        .unwrap();
        assert_eq!(units.as_deref(), Some("mm"));
        assert_eq!(s[0].landmarks[0].at, Some([2.0, -3.0]));
        assert_eq!(s[0].landmarks[1].at, Some([0.0, -0.5]));
        assert_eq!(s[0].scale, Some(0.1));
        // The set's own `units` may say the unit instead of [input], and y alone mirrors.
        let (units, s) = read_set(
            &format!(
                "mechanism = \"m\"\nunits = \"cm\"\n[input]\nscale = 0.5\nscale_is = \"units_per_pixel\"\n{SPECIMEN}"
            ),
            None,
        )
        .unwrap();
        assert_eq!(units.as_deref(), Some("cm"));
        assert_eq!(s[0].landmarks[0].at, Some([10.0, 15.0]));
        let (units, s) = read_set(
            &format!("mechanism = \"m\"\n[input]\ny = \"down\"\n{SPECIMEN}"),
            None,
        )
        .unwrap();
        assert_eq!(units.as_deref(), Some("px"));
        assert_eq!(s[0].landmarks[0].at, Some([20.0, -30.0]));
        // Without [input] nothing changes, and --units names the unit of a set without one.
        let (units, s) = read_set(&format!("mechanism = \"m\"\n{SPECIMEN}"), Some("mm")).unwrap();
        assert_eq!(units.as_deref(), Some("mm"));
        assert_eq!(s[0].landmarks[0].at, Some([20.0, 30.0]));
    }

    #[test]
    fn a_set_s_input_refuses_columns_pixels_with_a_unit_and_two_units() {
        for (input, cli, wanted) in [
            (
                "[input]\nspecimen = \"FishEc\"\n",
                None,
                "`specimen` names a column: it applies to CSV files",
            ),
            (
                "[input]\nspecies = \"Taxon\"\n",
                None,
                "`species` names a column",
            ),
            (
                "[input]\nreplicate = \"Rep\"\n",
                None,
                "`replicate` names a column",
            ),
            (
                "[input.columns]\nfixed_length = \"Fixed\"\n",
                None,
                "`columns` names a column",
            ),
            (
                "[input]\nscale = \"V2\"\nscale_is = \"pixels_per_unit\"\nunits = \"mm\"\n",
                None,
                "is a column, and a specimen set has none",
            ),
            (
                "units = \"cm\"\n[input]\nunits = \"mm\"\n",
                None,
                "[input] says `units = \"mm\"` but the set says `units = \"cm\"`",
            ),
            (
                "[input]\ny = \"down\"\nunits = \"mm\"\n",
                None,
                "image pixels",
            ),
            (
                "units = \"mm\"\n[input]\ny = \"down\"\n",
                None,
                "image pixels",
            ),
            ("[input]\ny = \"down\"\n", Some("mm"), "image pixels"),
            (
                "[input]\nscale = 2\nscale_is = \"units_per_pixel\"\n",
                None,
                "no unit is given",
            ),
            (
                "[input]\nunit = \"mm\"\n",
                None,
                "unknown key `unit` in [input]",
            ),
        ] {
            let text = format!("mechanism = \"m\"\n{input}{SPECIMEN}");
            let e = read_set(&text, cli).unwrap_err();
            assert!(e.message.contains(wanted), "{input}: {}", e.message);
            assert_eq!(e.severity, Severity::Fatal, "{input}");
            assert!(matches!(e.loc, Loc::Span(_)), "{input}: {:?}", e.loc);
        }
        // A specimen already scaled by `jawlink import` is not scaled twice.
        let text = "mechanism = \"m\"\nunits = \"mm\"\n[input]\nscale = 2\nscale_is = \"units_per_pixel\"\n[[specimens]]\nid = \"a\"\ntps_scale = 0.1\n[specimens.landmarks]\n1 = [1, 1]\n";
        let e = read_set(text, None).unwrap_err();
        assert!(e.message.contains("`tps_scale`"), "{}", e.message);
        assert_eq!(e.specimen.as_deref(), Some("a"));
    }

    #[test]
    fn the_header_line_counts_comment_lines() {
        let mut reader = csv_reader(Box::new(&b"# one\n# two\nspecimen,x\na,1\n"[..]));
        let src = SourceFile::streamed("t.csv");
        let header = csv_header(&src, &mut reader).unwrap();
        assert_eq!(header, ["specimen", "x"]);
        assert_eq!(csv_header_line(&reader), 3);
        let mut reader = csv_reader(Box::new(&b"specimen,x\r\na,1\r\n"[..]));
        csv_header(&src, &mut reader).unwrap();
        assert_eq!(csv_header_line(&reader), 1);
    }
}
