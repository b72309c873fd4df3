//! Cutting a file's frames into strikes.
//!
//! In order of precedence:
//! 1. a strike table (`--strike-table FILE.csv`, columns `strike,first_frame,last_frame` and
//!    optionally `file`): each row makes the frames numbered `first_frame..=last_frame` of
//!    the files it applies to (every file when `file` is empty or absent, else the file whose
//!    path as given or whose file name equals it) one strike named `strike`; frames in no row
//!    are left out;
//! 2. `--frames-per-strike N`: the file's frames in order, N at a time, strikes named
//!    `<id>-1`, `<id>-2`, ... (a shorter last strike is kept);
//! 3. otherwise the file's own rule: one strike per video file (DeepLabCut), per track
//!    (SLEAP), per run of records with the same strike name (tpsDig), the `strike` column
//!    (tidy CSV).

use std::sync::Arc;

use csv::{ReaderBuilder, Trim};
use kinematics::strike::Strike;
use linkage_core::geometry::Point;

use super::{ReadStrike, Strikes};
use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// One frame as read: its number, one entry per landmark, where it is in the file.
#[derive(Debug, Clone)]
pub struct SeqFrame {
    /// Frame number as the file labels it.
    pub number: i64,
    /// Points in landmark order (`None` = missing).
    pub points: Vec<Option<Point>>,
    /// Its line or record.
    pub loc: Loc,
    /// Why the frame could not be read (a bad number): its strike fails, the others not.
    pub error: Option<Failure>,
}

/// A file's (or a track's) frames before they are cut into strikes.
#[derive(Debug, Clone)]
pub struct Sequence {
    /// The strike id when the sequence is one strike (the file stem, `stem:track`).
    pub id: String,
    /// Landmark names, in point order.
    pub landmarks: Arc<[String]>,
    /// Frames in file order.
    pub frames: Vec<SeqFrame>,
}

/// One row of a strike table.
#[derive(Debug, Clone, PartialEq)]
struct TableRow {
    file: Option<String>,
    strike: String,
    first: i64,
    last: i64,
}

/// A strike table: which frames of which file form which strike.
#[derive(Debug, Clone, PartialEq)]
pub struct StrikeTable {
    rows: Vec<TableRow>,
}

impl StrikeTable {
    /// Parses a strike table. `Err` names the line of a bad row (exit 2).
    pub fn parse(source: &Arc<SourceFile>, text: &str) -> Result<Self, Failure> {
        let mut reader = ReaderBuilder::new()
            .trim(Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let bad = |line: usize, m: String| Failure::fatal(source, Loc::Line(line), m);
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| bad(1, format!("unreadable CSV: {e}")))?
            .iter()
            .map(str::to_ascii_lowercase)
            .collect();
        let col = |name: &str| header.iter().position(|h| h == name);
        let (Some(s), Some(f), Some(l)) = (col("strike"), col("first_frame"), col("last_frame"))
        else {
            return Err(bad(1, "a strike table needs the columns `strike`, `first_frame`, `last_frame` (and optionally `file`)".into()));
        };
        let file = col("file");
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| bad(0, format!("unreadable CSV: {e}")))?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            let cell = |i: usize| record.get(i).unwrap_or("");
            let frame = |i: usize| {
                cell(i).parse::<i64>().map_err(|_| {
                    bad(
                        line,
                        format!(
                            "`{}` must be a whole frame number, found `{}`",
                            header[i],
                            cell(i)
                        ),
                    )
                })
            };
            let (first, last) = (frame(f)?, frame(l)?);
            if cell(s).is_empty() {
                return Err(bad(line, "empty `strike` cell".into()));
            }
            if last < first {
                return Err(bad(
                    line,
                    format!("last_frame {last} is before first_frame {first}"),
                ));
            }
            rows.push(TableRow {
                file: file.map(cell).filter(|c| !c.is_empty()).map(str::to_owned),
                strike: cell(s).to_owned(),
                first,
                last,
            });
        }
        Ok(Self { rows })
    }

    fn applies(row: &TableRow, path: &str) -> bool {
        row.file.as_deref().is_none_or(|f| {
            f == path
                || std::path::Path::new(path)
                    .file_name()
                    .and_then(|n| n.to_str())
                    == Some(f)
        })
    }
}

/// Builds one strike from frames, or the failure naming the strike and the frame.
pub fn build(
    source: &Arc<SourceFile>,
    id: String,
    landmarks: &Arc<[String]>,
    frames: impl IntoIterator<Item = SeqFrame>,
) -> Result<ReadStrike, Failure> {
    let mut strike = Strike::new(id, Arc::clone(landmarks));
    let mut loc = None;
    for f in frames {
        loc.get_or_insert_with(|| f.loc.clone());
        if let Some(e) = f.error {
            return Err(e.for_specimen(strike.id));
        }
        let frame_loc = f.loc.clone();
        strike.push_frame(f.number, f.points).map_err(|e| {
            Failure::new(source, frame_loc, e.to_string()).for_specimen(strike.id.clone())
        })?;
    }
    let Some(loc) = loc else {
        return Err(Failure::new(source, Loc::Unknown, "no frames").for_specimen(strike.id));
    };
    Ok(ReadStrike { strike, loc })
}

/// Cuts a sequence into strikes by the strike table, `frames_per_strike`, or as one strike.
pub fn split(
    source: &Arc<SourceFile>,
    seq: Sequence,
    table: Option<&StrikeTable>,
    frames_per_strike: Option<usize>,
) -> Strikes {
    if let Some(table) = table {
        let rows: Vec<&TableRow> = table
            .rows
            .iter()
            .filter(|r| StrikeTable::applies(r, &source.name))
            .collect();
        if rows.is_empty() {
            return vec![Err(Failure::new(
                source,
                Loc::Unknown,
                "no row of the strike table applies to this file",
            )
            .for_specimen(seq.id)
            .with_help(
                "add rows with this file's name in the table's `file` column",
            ))];
        }
        return rows
            .into_iter()
            .map(|r| {
                let frames = seq
                    .frames
                    .iter()
                    .filter(|f| (r.first..=r.last).contains(&f.number))
                    .cloned();
                build(source, r.strike.clone(), &seq.landmarks, frames).map_err(|f| {
                    if f.loc == Loc::Unknown {
                        Failure {
                            message: format!(
                                "no frames numbered {} to {} in this file",
                                r.first, r.last
                            ),
                            ..f
                        }
                    } else {
                        f
                    }
                })
            })
            .collect();
    }
    match frames_per_strike {
        Some(n) => {
            let n = n.max(1);
            let mut out = Vec::new();
            let mut frames = seq.frames.into_iter().peekable();
            let mut k = 1;
            while frames.peek().is_some() {
                let chunk: Vec<SeqFrame> = frames.by_ref().take(n).collect();
                out.push(build(
                    source,
                    format!("{}-{k}", seq.id),
                    &seq.landmarks,
                    chunk,
                ));
                k += 1;
            }
            out
        }
        None => vec![build(source, seq.id, &seq.landmarks, seq.frames)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(n: i64) -> Sequence {
        Sequence {
            id: "v".into(),
            landmarks: vec!["a".to_owned()].into(),
            frames: (0..n)
                .map(|i| SeqFrame {
                    number: i,
                    points: vec![Some(Point::new(i as f64, 0.0))],
                    loc: Loc::Line(i as usize + 2),
                    error: None,
                })
                .collect(),
        }
    }

    #[test]
    fn cuts_by_count_and_by_table() {
        let src = SourceFile::streamed("dir/v.csv");
        let s = split(&src, seq(5), None, Some(2));
        let ids: Vec<String> = s
            .iter()
            .map(|s| s.as_ref().unwrap().strike.id.clone())
            .collect();
        assert_eq!(ids, ["v-1", "v-2", "v-3"]);
        let table = StrikeTable::parse(
            &SourceFile::streamed("t.csv"),
            "strike,first_frame,last_frame,file\ns1,1,2,\ns2,3,9,v.csv\nother,0,1,w.csv\ns3,7,8,\n",
        )
        .unwrap();
        let s = split(&src, seq(5), Some(&table), None);
        assert_eq!(s.len(), 3);
        assert_eq!(s[0].as_ref().unwrap().strike.frames(), [1, 2]);
        assert_eq!(s[1].as_ref().unwrap().strike.frames(), [3, 4]);
        let e = s[2].as_ref().unwrap_err();
        assert!(e.to_string().contains("no frames numbered 7 to 8"), "{e}");
        let bad = StrikeTable::parse(
            &SourceFile::streamed("t.csv"),
            "strike,first_frame,last_frame\ns,4,x\n",
        );
        assert_eq!(bad.unwrap_err().loc, Loc::Line(2));
    }
}
