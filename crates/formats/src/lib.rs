//! # formats: a lab's files read the way `jawlink` reads them
//!
//! Every input format of jawlink as a library: specimen-set TOML ([`toml_set`], with its
//! landmark maps), tpsDig ([`tps`]), tidy landmark CSV ([`landmark_csv`]), parameter
//! (caliper) tables ([`parameter_table`]) and the frame files of `jawlink kinematics`
//! ([`frames`]: DeepLabCut, SLEAP, tidy CSV, tpsDig). Each input becomes a [`SetHeader`] and
//! a stream of [`RawSpecimen`]s, before anything is checked against a mechanism; errors are
//! values ([`Failure`]) that name the file, line, column and specimen. Nothing here prints.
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

pub mod error;
pub mod frames;
pub mod group_columns;
pub mod landmark_csv;
pub mod linkage_file;
pub mod parameter_table;
pub mod set;
pub mod toml_set;
pub mod tps;

use std::path::Path;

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
}

/// A CSV reader as every CSV input is read: `#` comments, ragged rows allowed (reported per
/// row), headers trimmed.
pub fn csv_reader(
    input: Box<dyn std::io::Read + Send>,
) -> csv::Reader<Box<dyn std::io::Read + Send>> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::Headers)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(input)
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

/// The raw specimens of one input, in file order.
pub type SpecimenStream = Box<dyn Iterator<Item = Result<RawSpecimen, Failure>> + Send>;

/// One opened input file.
pub struct Input {
    /// Mechanism, species, set parameters.
    pub header: SetHeader,
    /// The specimens, read lazily for CSV.
    pub specimens: SpecimenStream,
    /// What a user should know about how the file was read (lines skipped, names read as
    /// replicates, scale applied in part), one sentence each, without the file name.
    pub notes: Vec<String>,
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

/// Reads a landmark-map file (`--map`). `Err` is a file-level failure (exit 2).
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
        // Replicates say which digitization every output row is, as a `replicate` column.
        let replicated = specimens.iter().flatten().any(|r| r.replicate.is_some());
        if replicated {
            header.group_columns = vec![group_columns::REPLICATE.to_owned()];
            for raw in specimens.iter_mut().flatten() {
                raw.groups = vec![raw.replicate.clone().unwrap_or_default()];
            }
        }
        header.species = header.species.or_else(|| opts.species.clone());
        header.units = header.units.or_else(|| opts.units.clone());
        return Ok(Input {
            header,
            specimens: Box::new(specimens.into_iter()),
            notes: Vec::new(),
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
    let (source, specimens): (_, SpecimenStream) = match format {
        Format::Tps => {
            let bytes = std::fs::read(path).map_err(unreadable)?;
            let source = SourceFile::with_text(path, String::from_utf8_lossy(&bytes));
            let parsed = tps::parse(&source, opts.tps)?;
            notes = parsed.notes;
            tps_groups = parsed.group_columns;
            (source, Box::new(parsed.records.into_iter()))
        }
        _ => {
            let file = std::fs::File::open(path).map_err(unreadable)?;
            let source = SourceFile::streamed(path);
            let mut reader = csv_reader(Box::new(std::io::BufReader::with_capacity(1 << 16, file)));
            let header = csv_header(&source, &mut reader)?;
            let landmarks = ["landmark", "x", "y"]
                .iter()
                .any(|c| header.iter().any(|h| h.eq_ignore_ascii_case(c)));
            if landmarks {
                let stream = landmark_csv::CsvSpecimens::new(&source, reader, &header)?;
                extra = stream.extra().clone();
                (source, Box::new(stream) as SpecimenStream)
            } else {
                let stream = parameter_table::ParameterSpecimens::new(
                    &source,
                    reader,
                    &header,
                    &opts.parameter_keys,
                )?;
                extra = stream.extra().clone();
                (source, Box::new(stream) as SpecimenStream)
            }
        }
    };
    let mut header = SetHeader::new(source, At::new(mechanism, Loc::Unknown));
    header.species = opts.species.clone();
    header.units = opts.units.clone();
    header.positional = format == Format::Tps;
    header.group_columns = extra.names().to_vec();
    header.group_columns.extend(tps_groups);
    header.species_column = extra.has_species();
    Ok(Input {
        header,
        specimens,
        notes,
    })
}
