//! SLEAP analysis CSV (SLEAP's "Export Analysis CSV"): header
//! `track,frame_idx,instance.score,<node>.x,<node>.y,<node>.score,...`, one row per
//! instance per frame.
//!
//! SLEAP writes it with `sleap.info.write_tracking_h5.main(..., csv=True)` (the CSV adaptor
//! `sleap/io/format/csv.py`), one file per video, by default named
//! `<labels>.<video index, 3 digits>_<video stem>.analysis.csv` (as the analysis HDF5 files,
//! `default_analysis_filename` in `sleap/io/convert.py`).
//!
//! Each track is one strike named after the video, `<video>` (an empty `track`, as for
//! untracked single-animal files) or `<video>:<track>` (unless a strike table or
//! `--frames-per-strike` cuts it; a table's strikes are then `<strike>:<track>`), where the
//! video is the file stem without SLEAP's `.analysis` suffix and `<labels>.NNN_` prefix
//! ([`video_stem`]); `frame_idx` is the frame number. A node is missing in a frame when its
//! `x` or `y` is empty or `nan`, or its score is below the threshold; an empty or `nan` node
//! score (user-labelled instances carry none) leaves the point present. `instance.score` is
//! not used. A file with `<node>.z` columns (3-D points, as triangulating tools add) is
//! refused: `jawlink kinematics` measures planar frames.

use std::sync::Arc;

use csv::{ReaderBuilder, StringRecord};
use linkage_core::geometry::Point;

use super::split::{Cut, SeqFrame, Sequence, split_all};
use super::{FrameOptions, stem};
use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// Columns of one node.
#[derive(Debug, Clone, Copy)]
struct Node {
    x: usize,
    y: usize,
    score: Option<usize>,
}

/// The video stem of a SLEAP analysis file's stem: without the `.analysis` suffix and the
/// `<labels>.NNN_` prefix SLEAP's default name carries
/// (`labels.v001.000_fish1.analysis` -> `fish1`).
pub fn video_stem(stem: &str) -> String {
    let stem = stem.strip_suffix(".analysis").unwrap_or(stem);
    let b = stem.as_bytes();
    let prefix = (0..b.len().saturating_sub(5)).find(|&i| {
        i > 0 && b[i] == b'.' && b[i + 1..i + 4].iter().all(u8::is_ascii_digit) && b[i + 4] == b'_'
    });
    match prefix {
        Some(i) if i + 5 < b.len() => stem[i + 5..].to_owned(),
        _ => stem.to_owned(),
    }
}

/// Reads a SLEAP analysis CSV. `Err` is a file-level failure (header, 3-D coordinates).
pub fn read(source: &Arc<SourceFile>, input: &[u8], opts: &FrameOptions) -> Result<Cut, Failure> {
    let mut reader = ReaderBuilder::new().flexible(true).from_reader(input);
    let fatal = |line: usize, m: String| Failure::fatal(source, Loc::Line(line), m);
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| fatal(1, format!("unreadable CSV: {e}")))?
        .iter()
        .map(|h| h.trim().trim_start_matches('\u{feff}').to_owned())
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    if let Some(z) = header.iter().find(|h| h.ends_with(".z")) {
        return Err(fatal(
            1,
            format!("3-D coordinates (column `{z}`): `jawlink kinematics` measures planar (2-D) frames, 3-D is out of scope"),
        )
        .with_help("export one camera's 2-D analysis CSV from SLEAP"));
    }
    let frame_col =
        col("frame_idx").ok_or_else(|| fatal(1, "missing column `frame_idx`".into()))?;
    let track_col = col("track");
    let mut names: Vec<String> = Vec::new();
    let mut nodes: Vec<Node> = Vec::new();
    for h in &header {
        let Some(node) = h.strip_suffix(".x") else {
            continue;
        };
        let y = col(&format!("{node}.y")).ok_or_else(|| {
            fatal(
                1,
                format!("node `{node}` has an `.x` column but no `{node}.y`"),
            )
        })?;
        names.push(node.to_owned());
        nodes.push(Node {
            x: col(h).expect("found above"),
            y,
            score: col(&format!("{node}.score")),
        });
    }
    if nodes.is_empty() {
        return Err(fatal(1, "no `<node>.x` columns".into()));
    }
    let landmarks: Arc<[String]> = names.into();
    let base = video_stem(&stem(&source.name));
    let mut tracks: Vec<(String, Sequence)> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            fatal(line, format!("unreadable CSV: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let loc = Loc::Line(line);
        let track = track_col.and_then(|c| record.get(c)).unwrap_or("").trim();
        let slot = match tracks.iter().position(|(t, _)| t == track) {
            Some(i) => i,
            None => {
                let id = if track.is_empty() {
                    base.clone()
                } else {
                    format!("{base}:{track}")
                };
                let mut seq = Sequence::new(id, Arc::clone(&landmarks));
                seq.part = Some(track.to_owned()).filter(|t| !t.is_empty());
                tracks.push((track.to_owned(), seq));
                tracks.len() - 1
            }
        };
        let seq = &mut tracks[slot].1;
        let frame_cell = record.get(frame_col).unwrap_or("").trim();
        let Ok(number) = frame_cell.parse::<i64>() else {
            let error = Failure::new(
                source,
                loc.clone(),
                format!("`frame_idx` must be a whole number, found `{frame_cell}`"),
            );
            seq.frames.push(SeqFrame {
                number: 0,
                points: Vec::new(),
                loc,
                error: Some(error),
            });
            continue;
        };
        let mut error = None;
        let points = nodes
            .iter()
            .zip(landmarks.iter())
            .map(|(n, name)| match point(&record, *n, opts.min_score) {
                Ok(p) => p,
                Err(m) => {
                    error.get_or_insert_with(|| {
                        Failure::new(
                            source,
                            loc.clone(),
                            format!("frame {number}, node `{name}`: {m}"),
                        )
                    });
                    None
                }
            })
            .collect();
        seq.frames.push(SeqFrame {
            number,
            points,
            loc,
            error,
        });
    }
    Ok(split_all(
        source,
        tracks.into_iter().map(|(_, seq)| seq).collect(),
        opts.strike_table.as_deref(),
        opts.frames_per_strike,
    ))
}

/// A node's point: missing when `x` or `y` is empty or NaN or the score is below `min_score`.
fn point(record: &StringRecord, n: Node, min_score: f64) -> Result<Option<Point>, String> {
    let num = |i: usize| super::number_cell(record, i);
    let (x, y) = (num(n.x)?, num(n.y)?);
    if let Some(s) = n.score {
        if num(s)?.is_some_and(|s| s < min_score) {
            return Ok(None);
        }
    }
    Ok(x.zip(y).map(|(x, y)| Point::new(x, y)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_tracks_scores_and_user_instances() {
        let text = "track,frame_idx,instance.score,A.x,A.y,A.score,B.x,B.y,B.score\n\
,0,nan,205.9,187.8,,278.6,203.3,\n\
,1,0.9,206.0,188.0,0.95,nan,nan,0.1\n\
,2,0.9,206.5,188.5,0.30,279.0,204.0,0.8\n";
        let s = read(
            &SourceFile::streamed("a/v.analysis.csv"),
            text.as_bytes(),
            &FrameOptions::default(),
        )
        .unwrap()
        .strikes;
        let s = &s[0].as_ref().unwrap().strike;
        assert_eq!(s.id, "v"); // the video stem, without `.analysis`
        assert_eq!(&s.landmarks()[..], ["A", "B"]);
        assert_eq!(s.point(0, 0), Some(Point::new(205.9, 187.8)));
        assert_eq!(s.point(1, 1), None);
        assert_eq!(s.point(2, 0), None); // score 0.30 < 0.6
        let two = "track,frame_idx,A.x,A.y\nt1,0,1,1\nt2,0,2,2\nt1,1,x,1\n";
        let s = read(
            &SourceFile::streamed("v.csv"),
            two.as_bytes(),
            &FrameOptions::default(),
        )
        .unwrap()
        .strikes;
        assert_eq!(s.len(), 2);
        let e = s[0].as_ref().unwrap_err().to_string();
        assert_eq!(
            e,
            "v.csv:4: specimen `v:t1`: frame 1, node `A`: `x` is not a finite number"
        );
        assert_eq!(s[1].as_ref().unwrap().strike.id, "v:t2");
    }

    #[test]
    fn names_are_the_video_stem_and_3d_is_refused() {
        assert_eq!(video_stem("labels.v001.000_fish1.analysis"), "fish1");
        assert_eq!(video_stem("fish1-s2.analysis"), "fish1-s2");
        assert_eq!(video_stem("fish.001"), "fish.001");
        let text = "track,frame_idx,A.x,A.y\nt1,0,1,1\n";
        let cut = read(
            &SourceFile::streamed("labels.v002.003_tank 2.analysis.csv"),
            text.as_bytes(),
            &FrameOptions::default(),
        )
        .unwrap();
        let s = cut.strikes[0].as_ref().unwrap();
        assert_eq!(s.strike.id, "tank 2:t1");
        assert_eq!(s.individual.as_deref(), Some("t1"));
        let e = read(
            &SourceFile::streamed("p.csv"),
            b"track,frame_idx,A.x,A.y,A.z\n,0,1,2,3\n",
            &FrameOptions::default(),
        )
        .unwrap_err();
        assert!(e.message.contains("3-D is out of scope"), "{}", e.message);
    }
}
