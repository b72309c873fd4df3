//! SLEAP analysis CSV (SLEAP's "Export Analysis CSV"): header
//! `track,frame_idx,instance.score,<node>.x,<node>.y,<node>.score,...`, one row per
//! instance per frame.
//!
//! Each track is one strike named `<file>` (an empty `track`, as for untracked
//! single-animal files) or `<file>:<track>` (unless a strike table or `--frames-per-strike`
//! cuts it); `frame_idx` is the frame number. A node is missing in a frame when its `x` or `y`
//! is empty or `nan`, or its score is below the threshold; an empty or `nan` node score
//! (user-labelled instances carry none) leaves the point present. `instance.score` is not
//! used.

use std::sync::Arc;

use csv::{ReaderBuilder, StringRecord};
use linkage_core::geometry::Point;

use super::split::{SeqFrame, Sequence, split};
use super::{FrameOptions, Strikes, stem};
use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// Columns of one node.
#[derive(Debug, Clone, Copy)]
struct Node {
    x: usize,
    y: usize,
    score: Option<usize>,
}

/// Reads a SLEAP analysis CSV. `Err` is a file-level failure (header).
pub fn read(
    source: &Arc<SourceFile>,
    input: &[u8],
    opts: &FrameOptions,
) -> Result<Strikes, Failure> {
    let mut reader = ReaderBuilder::new().flexible(true).from_reader(input);
    let fatal = |line: usize, m: String| Failure::fatal(source, Loc::Line(line), m);
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| fatal(1, format!("unreadable CSV: {e}")))?
        .iter()
        .map(|h| h.trim().trim_start_matches('\u{feff}').to_owned())
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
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
    let base = stem(&source.name);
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
                tracks.push((
                    track.to_owned(),
                    Sequence {
                        id,
                        landmarks: Arc::clone(&landmarks),
                        frames: Vec::new(),
                    },
                ));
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
    Ok(tracks
        .into_iter()
        .flat_map(|(_, seq)| {
            split(
                source,
                seq,
                opts.strike_table.as_deref(),
                opts.frames_per_strike,
            )
        })
        .collect())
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
        .unwrap();
        let s = &s[0].as_ref().unwrap().strike;
        assert_eq!(s.id, "v.analysis");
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
        .unwrap();
        assert_eq!(s.len(), 2);
        let e = s[0].as_ref().unwrap_err().to_string();
        assert_eq!(
            e,
            "v.csv:4: specimen `v:t1`: frame 1, node `A`: `x` is not a finite number"
        );
        assert_eq!(s[1].as_ref().unwrap().strike.id, "v:t2");
    }
}
