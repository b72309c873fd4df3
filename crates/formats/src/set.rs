//! The reader-neutral specimen set: what every reader (TOML, tpsDig, landmark CSV) produces
//! before the set is checked against its mechanism.

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::Arc;

use linkage_core::mechanism::ParamValue;

/// A file being read: its name as given and, when small enough to keep, its text (for error
/// snippets).
#[derive(Debug)]
pub struct SourceFile {
    /// The path as given on the command line.
    pub name: String,
    /// The whole text, kept for TOML and tpsDig inputs.
    pub text: Option<Arc<str>>,
}

impl SourceFile {
    /// A source whose text is kept.
    pub fn with_text(name: impl Into<String>, text: impl Into<Arc<str>>) -> Arc<Self> {
        Arc::new(Self {
            name: name.into(),
            text: Some(text.into()),
        })
    }

    /// A source read as a stream (no text kept).
    pub fn streamed(name: impl Into<String>) -> Arc<Self> {
        Arc::new(Self {
            name: name.into(),
            text: None,
        })
    }

    /// The 1-based line and column of byte `offset`, when the text is kept.
    pub fn line_col(&self, offset: usize) -> Option<(usize, usize)> {
        let text = self.text.as_deref()?;
        let offset = offset.min(text.len());
        let before = text.get(..offset)?;
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Some((line, before[line_start..].chars().count() + 1))
    }
}

/// Where something is in its file.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Loc {
    /// A byte range of the kept text.
    Span(Range<usize>),
    /// A 1-based line (streamed inputs).
    Line(usize),
    /// Not known (command-line values, the file as a whole).
    #[default]
    Unknown,
}

/// A value with its location.
#[derive(Debug, Clone, PartialEq)]
pub struct At<T> {
    /// The value.
    pub value: T,
    /// Where it was written.
    pub loc: Loc,
}

impl<T> At<T> {
    /// `value` written at `loc`.
    pub fn new(value: T, loc: Loc) -> Self {
        Self { value, loc }
    }
}

/// A landmark as written: key (name or number, unresolved) and position (`None` when marked
/// missing: an empty CSV cell, or a negative tpsDig coordinate under `--negative-missing`).
#[derive(Debug, Clone, PartialEq)]
pub struct RawLandmark {
    /// The key as written (`"lp_origin"` or `"1"`), shared by every row of a file whose
    /// header wrote it once (a wide table), so that copying a specimen copies no string.
    pub key: At<Arc<str>>,
    /// Coordinates, or `None` when marked missing.
    pub at: Option<[f64; 2]>,
}

/// A parameter as written.
#[derive(Debug, Clone, PartialEq)]
pub struct RawParam {
    /// Parameter key as written (shared by every row of a table, whose header wrote it once).
    pub key: At<Arc<str>>,
    /// Its value.
    pub value: ParamValue,
}

/// One specimen as read, before resolution against the mechanism.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawSpecimen {
    /// Identifier with its location.
    pub id: String,
    /// Location of the specimen (its id, or its first line).
    pub loc: Loc,
    /// Landmarks in file order.
    pub landmarks: Vec<RawLandmark>,
    /// Specimen parameters overriding the set's.
    pub parameters: Vec<RawParam>,
    /// The image file named by a tpsDig `IMAGE=` line.
    pub image: Option<String>,
    /// The tpsDig `SCALE=` factor, already applied to the coordinates.
    pub scale: Option<f64>,
    /// The specimen's own species (a CSV `species` column), overriding the set's.
    pub species: Option<String>,
    /// Values of the file's grouping columns ([`SetHeader::group_columns`]), in their order.
    pub groups: Vec<String>,
    /// Which digitization of the specimen this is, when it was digitized more than once
    /// (the landmark CSV's `replicate` column); `None` for a single digitization.
    pub replicate: Option<String>,
}

/// Everything in a set except its specimens.
#[derive(Debug, Clone)]
pub struct SetHeader {
    /// The file the set came from.
    pub source: Arc<SourceFile>,
    /// Mechanism id with its location.
    pub mechanism: At<String>,
    /// Species name.
    pub species: Option<String>,
    /// Length unit of the coordinates.
    pub units: Option<String>,
    /// Citation of the data.
    pub citation: Option<String>,
    /// Set-wide parameters.
    pub parameters: Vec<RawParam>,
    /// A `[linkage]` declaration for user-defined mechanisms.
    pub linkage: Option<At<BTreeMap<String, ParamValue>>>,
    /// Landmark keys are positions (tpsDig): the `i`-th is the mechanism's `i`-th landmark.
    pub positional: bool,
    /// The file gives each specimen its own species (a CSV `species` column).
    pub species_column: bool,
    /// Grouping columns of the file (CSV columns beyond the required ones and `species`),
    /// passed through to the outputs.
    pub group_columns: Vec<String>,
    /// A landmark map: the file's landmarks are the map's, not the mechanism's; the set runs
    /// once per mapped mechanism (`mechanism` is then the one this copy runs).
    pub map: Option<Arc<LandmarkMap>>,
    /// A specimen set's own `[input]` table (scale, units, y axis of the coordinates it
    /// holds), applied on reading ([`crate::input::Declared`]); `None` for other inputs.
    pub input: Option<Arc<crate::input::InputSpec>>,
}

impl SetHeader {
    /// A header with only a source and a mechanism id.
    pub fn new(source: Arc<SourceFile>, mechanism: At<String>) -> Self {
        Self {
            source,
            mechanism,
            species: None,
            units: None,
            citation: None,
            parameters: Vec::new(),
            linkage: None,
            positional: false,
            species_column: false,
            group_columns: Vec::new(),
            map: None,
            input: None,
        }
    }
}

/// A landmark of the input file as a landmark map names it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileLandmark {
    /// Its number: the position in a tpsDig record, or a numeric CSV or TOML key.
    Number(u32),
    /// Its own name in the file (a CSV `landmark` cell, a TOML landmark key).
    Name(String),
}

impl FileLandmark {
    /// Whether the key `written` in the file is this landmark (numbers compare as numbers, so
    /// `7` and `07` agree; names exactly, after trimming).
    pub fn matches(&self, written: &str) -> bool {
        let written = written.trim();
        match self {
            Self::Number(n) => written.parse::<u32>().ok() == Some(*n),
            Self::Name(name) => name == written,
        }
    }
}

impl std::fmt::Display for FileLandmark {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Number(n) => write!(f, "{n}"),
            Self::Name(name) => write!(f, "`{name}`"),
        }
    }
}

/// One line of a mechanism's map: the mechanism's landmark (name or number, as written) is
/// the file's landmark `file`.
#[derive(Debug, Clone, PartialEq)]
pub struct MapEntry {
    /// The mechanism's landmark as written in the map.
    pub landmark: At<String>,
    /// The file's landmark it is.
    pub file: At<FileLandmark>,
}

/// The map of one mechanism: a `[map.<mechanism>]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct MechanismMap {
    /// Mechanism id, at the table's key.
    pub mechanism: At<String>,
    /// The landmark lines in file order.
    pub entries: Vec<MapEntry>,
}

/// A landmark map: which of a digitization scheme's landmarks is each landmark of each
/// mechanism (`docs/specimen-sets.md#landmark-maps`).
#[derive(Debug, Clone)]
pub struct LandmarkMap {
    /// The file the map was read from (a map file, or the specimen set that holds it).
    pub source: Arc<SourceFile>,
    /// The scheme's name, when given.
    pub name: Option<String>,
    /// One entry per mapped mechanism, in file order.
    pub mechanisms: Vec<MechanismMap>,
}
