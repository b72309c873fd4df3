//! Readers of frame sequences for `jawlink kinematics`: each file becomes strikes (sequences
//! of frames of landmarks, [`kinematics::strike::Strike`]) with their locations.
//!
//! - [`tps_frames`]: tpsDig files where a strike is a run of consecutive records;
//! - [`dlc`]: DeepLabCut CSV (header rows `scorer`, \[`individuals`,\] `bodyparts`, `coords`);
//! - [`sleap`]: SLEAP analysis CSV (`track`, `frame_idx`, `<node>.x`, `<node>.y`,
//!   `<node>.score`);
//! - [`tidy`]: the tidy landmark CSV with a `frame` column;
//! - [`h5`]: DeepLabCut's `.h5` (the pandas table `analyze_videos` writes) and SLEAP's
//!   analysis `.h5`, read as their CSV exports.
//!
//! Points whose tracker score is below [`FrameOptions::min_score`] are missing in that frame:
//! never guessed or interpolated. How a file is cut into strikes is in [`split`].

pub mod dlc;
pub mod h5;
pub mod naming;
pub mod scheme;
pub mod sleap;
pub mod split;
pub mod tidy;
pub mod tps_frames;

use std::path::Path;
use std::sync::Arc;

use kinematics::strike::Strike;

use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// DeepLabCut's default `pcutoff`: points less likely than this are missing.
pub const DEFAULT_MIN_SCORE: f64 = 0.6;

/// How frame files are read and cut into strikes.
#[derive(Debug, Clone)]
pub struct FrameOptions {
    /// Points with a DeepLabCut likelihood or SLEAP node score below this are missing.
    pub min_score: f64,
    /// Cut each file's frames into strikes of this many frames, in file order.
    pub frames_per_strike: Option<usize>,
    /// A strike table: which frames of which file form which strike.
    pub strike_table: Option<Arc<split::StrikeTable>>,
    /// tpsDig: the pattern that gives a record's strike (and frame, and named groups such as
    /// `species`) from its IMAGE (or ID); `None`: the default rule of [`naming`].
    pub strike_pattern: Option<regex::Regex>,
    /// tpsDig: negative coordinates mark missing points (otherwise they are ordinary data).
    pub tps_negative_missing: bool,
    /// tpsDig: names of the points in order (the scheme's `landmarks`), else `1`, `2`, ...
    pub tps_landmarks: Option<Arc<[String]>>,
}

impl Default for FrameOptions {
    fn default() -> Self {
        Self {
            min_score: DEFAULT_MIN_SCORE,
            frames_per_strike: None,
            strike_table: None,
            strike_pattern: None,
            tps_negative_missing: false,
            tps_landmarks: None,
        }
    }
}

/// A strike as read, with where it starts (for error messages) and whose it is.
#[derive(Debug, Clone)]
pub struct ReadStrike {
    /// The strike.
    pub strike: Strike,
    /// Its first line or record.
    pub loc: Loc,
    /// The DeepLabCut individual or SLEAP track it follows, when the file has several (its
    /// id then ends in `:<individual>`).
    pub individual: Option<String>,
    /// Who made the points: DeepLabCut's `scorer` row (the network of an analysed video,
    /// the labeller of labelled data).
    pub scorer: Option<String>,
    /// Named values the strike carries (the groups of `--strike-pattern` other than
    /// `strike` and `frame`, the strike table's other columns, such as `species`), in order.
    pub groups: Vec<(String, String)>,
    /// Warnings about how the strike was read (frame names out of step), results still given.
    pub warnings: Vec<String>,
    /// The file scaled the coordinates already (a tpsDig `SCALE=`).
    pub scaled: bool,
}

impl ReadStrike {
    /// A strike with nothing but its first location.
    pub fn new(strike: Strike, loc: Loc) -> Self {
        Self {
            strike,
            loc,
            individual: None,
            scorer: None,
            groups: Vec::new(),
            warnings: Vec::new(),
            scaled: false,
        }
    }

    /// The value of the group `name` (a named group or table column; `individual` also the
    /// DeepLabCut individual or SLEAP track).
    pub fn group(&self, name: &str) -> Option<&str> {
        self.groups
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
            .or_else(|| {
                (name == "individual")
                    .then_some(self.individual.as_deref())
                    .flatten()
            })
    }
}

/// One frame file as read: its source (for later errors), its strikes and the notes about
/// how it was read (each once).
#[derive(Debug)]
pub struct FrameFile {
    /// The file.
    pub source: Arc<SourceFile>,
    /// Its strikes, in file order.
    pub strikes: Strikes,
    /// Notes (labelled images sorted, ...).
    pub notes: Vec<String>,
}

/// The strikes of one file, in file order; a bad strike is an `Err` beside the others.
pub type Strikes = Vec<Result<ReadStrike, Failure>>;

/// The kind of a frame file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameFormat {
    /// tpsDig `.tps`.
    Tps,
    /// DeepLabCut CSV.
    DeepLabCut,
    /// SLEAP analysis CSV.
    Sleap,
    /// Tidy landmark CSV with a `frame` column.
    Tidy,
    /// DeepLabCut or SLEAP HDF5 (`.h5`, `.hdf5`): which one is told by its contents.
    Hdf5,
}

impl FrameFormat {
    /// The format of a file from its extension and, for `.csv`, its first line: `scorer,...`
    /// is DeepLabCut, a header with `frame_idx` SLEAP, anything else the tidy CSV; `.h5` and
    /// `.hdf5` are HDF5.
    pub fn detect(path: &str, first_line: &str) -> Option<Self> {
        let ext = Path::new(path).extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "tps" => Some(Self::Tps),
            "h5" | "hdf5" => Some(Self::Hdf5),
            "csv" => {
                let first = first_line.trim_start_matches('\u{feff}');
                let cells: Vec<String> = first
                    .split(',')
                    .map(|c| c.trim().trim_matches('"').to_ascii_lowercase())
                    .collect();
                Some(if cells.first().is_some_and(|c| c == "scorer") {
                    Self::DeepLabCut
                } else if cells.iter().any(|c| c == "frame_idx") {
                    Self::Sleap
                } else {
                    Self::Tidy
                })
            }
            _ => None,
        }
    }
}

/// The file name without directories and extension (the default strike id of a video's
/// file).
pub fn stem(path: &str) -> String {
    crate::file_stem(path)
}

/// A coordinate or score cell: `None` when empty or NaN (a tracker's missing point), an error
/// for anything else that is not a finite number.
pub(crate) fn number_cell(record: &csv::StringRecord, i: usize) -> Result<Option<f64>, String> {
    let s = record.get(i).unwrap_or("").trim();
    if s.is_empty() {
        return Ok(None);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_nan() => Ok(None),
        Ok(v) if v.is_finite() => Ok(Some(v)),
        _ => Err(format!("`{s}` is not a finite number")),
    }
}

/// Reads one frame file: its source (for later errors), its strikes and notes. `Err` is a
/// file-level failure (exit 2): unreadable, unknown type, bad header, 3-D coordinates.
pub fn read(path: &str, opts: &FrameOptions) -> Result<FrameFile, Failure> {
    let bytes = std::fs::read(path).map_err(|e| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            format!("cannot read: {e}"),
        )
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let first_line = text.lines().next().unwrap_or("");
    let format = FrameFormat::detect(path, first_line).ok_or_else(|| {
        Failure::fatal(
            &SourceFile::streamed(path),
            Loc::Unknown,
            "unknown frame file type: expected a .tps, .csv or .h5 file",
        )
    })?;
    let source = match format {
        FrameFormat::Tps => SourceFile::with_text(path, text.as_ref()),
        _ => SourceFile::streamed(path),
    };
    // A strike table without frame columns cuts nothing: it only gives values by name.
    let table = opts.strike_table.clone();
    let cutting;
    let opts = match &table {
        Some(t) if !t.cuts() => {
            cutting = FrameOptions {
                strike_table: None,
                ..opts.clone()
            };
            &cutting
        }
        _ => opts,
    };
    let cut = match format {
        FrameFormat::Tps => tps_frames::read(&source, opts).map(|strikes| split::Cut {
            strikes,
            notes: Vec::new(),
        }),
        FrameFormat::Tidy => {
            if opts.frames_per_strike.is_some() || opts.strike_table.is_some() {
                return Err(Failure::fatal(
                    &SourceFile::streamed(path),
                    Loc::Unknown,
                    "a tidy frame CSV names its strikes in its `strike` column",
                )
                .with_help("drop `--frames-per-strike` and `--strike-table` for this file"));
            }
            tidy::read(&source, text.as_bytes()).map(|strikes| split::Cut {
                strikes,
                notes: Vec::new(),
            })
        }
        FrameFormat::DeepLabCut => dlc::read(&source, text.as_bytes(), opts),
        FrameFormat::Sleap => sleap::read(&source, text.as_bytes(), opts),
        FrameFormat::Hdf5 => h5::read(&source, opts),
    }?;
    let strikes = match &table {
        Some(t) => cut
            .strikes
            .into_iter()
            .map(|r| r.and_then(|s| with_table_values(&source, s, t, !t.cuts())))
            .collect(),
        None => cut.strikes,
    };
    Ok(FrameFile {
        source,
        strikes,
        notes: cut.notes,
    })
}

/// A strike with what the strike table gives it by name: its group values and its scale
/// (coordinates divided by pixels per unit). A strike the table does not name gets a
/// warning when the table only gives values (`by_name`); a table scale on coordinates the
/// file already scaled (tpsDig `SCALE=`) fails the strike.
fn with_table_values(
    source: &Arc<SourceFile>,
    mut read: ReadStrike,
    table: &split::StrikeTable,
    by_name: bool,
) -> Result<ReadStrike, Failure> {
    let Some(values) = table.values(&source.name, &read.strike.id) else {
        if by_name {
            read.warnings.push(format!(
                "the strike table has no row for strike `{}`: no scale or groups from it",
                read.strike.id
            ));
        }
        return Ok(read);
    };
    for (name, value) in values.groups {
        match read.groups.iter_mut().find(|(n, _)| n == name) {
            Some((_, v)) => v.clone_from(value),
            None => read.groups.push((name.clone(), value.clone())),
        }
    }
    let Some(scale) = values.scale else {
        return Ok(read);
    };
    if read.scaled {
        return Err(Failure::new(
            source,
            read.loc.clone(),
            format!(
                "the strike table gives a scale of {scale} pixels per unit, but the file's records already carry `SCALE=`"
            ),
        )
        .for_specimen(read.strike.id)
        .with_help("give the scale in one place: drop the table's `scale` or the records' `SCALE=`"));
    }
    let old = &read.strike;
    let mut scaled = Strike::new(old.id.clone(), Arc::clone(old.landmarks()));
    let n = old.landmarks().len();
    for (f, &number) in old.frames().iter().enumerate() {
        // The same frames in the same order: pushing them again cannot fail.
        let _ = scaled.push_frame(
            number,
            (0..n).map(|l| {
                old.point(f, l)
                    .map(|p| linkage_core::geometry::Point::new(p.x / scale, p.y / scale))
            }),
        );
    }
    read.strike = scaled;
    read.scaled = true;
    Ok(read)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_formats() {
        assert_eq!(FrameFormat::detect("a.TPS", ""), Some(FrameFormat::Tps));
        assert_eq!(
            FrameFormat::detect("a.csv", "scorer,DLC_resnet50,DLC_resnet50"),
            Some(FrameFormat::DeepLabCut)
        );
        assert_eq!(
            FrameFormat::detect("a.csv", "track,frame_idx,instance.score,A.x"),
            Some(FrameFormat::Sleap)
        );
        assert_eq!(
            FrameFormat::detect("a.csv", "strike,frame,landmark,x,y"),
            Some(FrameFormat::Tidy)
        );
        assert_eq!(FrameFormat::detect("a.txt", ""), None);
        assert_eq!(
            FrameFormat::detect("v.analysis.H5", ""),
            Some(FrameFormat::Hdf5)
        );
        assert_eq!(stem("dir/fish 1.strike.csv"), "fish 1.strike");
    }
}
