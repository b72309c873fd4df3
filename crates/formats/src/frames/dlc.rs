//! DeepLabCut CSV: three header rows `scorer`, `bodyparts`, `coords` (each body part's `x`,
//! `y` and, for analysed videos, `likelihood` columns), then one row per frame whose first
//! column(s) are the index: the frame number for an analysed video, or the image path of
//! labelled data (one column, or three: `labeled-data`, video, image), whose trailing digits
//! are then the frame number.
//!
//! A file is one video: one strike named after the file (unless a strike table or
//! `--frames-per-strike` cuts it). Multi-animal files (a fourth header row, `individuals`,
//! after `scorer`) give one strike per individual, named `<file>:<individual>`; the
//! individual-less body parts (DeepLabCut's `single`, its unique body parts) are added to
//! every individual's landmarks. A point is missing in a frame when its `x` or `y` is empty
//! or NaN, or its likelihood is below the threshold (or NaN).

use std::sync::Arc;

use csv::{ReaderBuilder, StringRecord};
use linkage_core::geometry::Point;

use super::split::{SeqFrame, Sequence, split};
use super::{FrameOptions, Strikes, stem};
use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// Columns of one landmark: x, y and the optional likelihood.
#[derive(Debug, Clone, Copy)]
struct Columns {
    x: usize,
    y: usize,
    likelihood: Option<usize>,
}

/// Reads a DeepLabCut CSV. `Err` is a file-level failure (bad header rows).
pub fn read(
    source: &Arc<SourceFile>,
    input: &[u8],
    opts: &FrameOptions,
) -> Result<Strikes, Failure> {
    let mut reader = ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(input);
    let fatal = |line: usize, m: String| Failure::fatal(source, Loc::Line(line), m);
    let mut records = reader.records();
    let mut header = Vec::new();
    for line in 1..=4 {
        let r = records
            .next()
            .ok_or_else(|| {
                fatal(
                    line,
                    "the file ends inside the DeepLabCut header rows".into(),
                )
            })?
            .map_err(|e| fatal(line, format!("unreadable CSV: {e}")))?;
        let first = r.get(0).unwrap_or("").trim().to_ascii_lowercase();
        header.push(r);
        if first == "coords" {
            break;
        }
    }
    let kind = |r: &StringRecord| r.get(0).unwrap_or("").trim().to_ascii_lowercase();
    let labels: Vec<String> = header.iter().map(kind).collect();
    let (individuals, bodyparts, coords) = match labels
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()[..]
    {
        ["scorer", "bodyparts", "coords"] => (None, &header[1], &header[2]),
        ["scorer", "individuals", "bodyparts", "coords"] => {
            (Some(&header[1]), &header[2], &header[3])
        }
        _ => {
            return Err(fatal(
                1,
                format!(
                    "expected DeepLabCut header rows `scorer`, `bodyparts`, `coords` (or `scorer`, `individuals`, `bodyparts`, `coords`), found `{}`",
                    labels.join("`, `")
                ),
            ));
        }
    };
    let coord_line = header.len();
    let cell = |r: &StringRecord, i: usize| r.get(i).unwrap_or("").trim().to_owned();
    let index_columns = (0..coords.len())
        .position(|i| matches!(cell(coords, i).as_str(), "x" | "y" | "likelihood"))
        .ok_or_else(|| {
            fatal(
                coord_line,
                "the `coords` row names no `x`, `y` or `likelihood` column".into(),
            )
        })?;
    // (individual, body part) -> columns, in column order.
    let mut points: Vec<((String, String), Columns)> = Vec::new();
    for i in index_columns..coords.len() {
        let who = individuals.map_or_else(String::new, |r| cell(r, i));
        let part = cell(bodyparts, i);
        let slot = match points.iter().position(|(k, _)| k.0 == who && k.1 == part) {
            Some(p) => p,
            None => {
                points.push((
                    (who.clone(), part.clone()),
                    Columns {
                        x: usize::MAX,
                        y: usize::MAX,
                        likelihood: None,
                    },
                ));
                points.len() - 1
            }
        };
        let c = &mut points[slot].1;
        match cell(coords, i).as_str() {
            "x" => c.x = i,
            "y" => c.y = i,
            "likelihood" => c.likelihood = Some(i),
            other => {
                return Err(fatal(
                    coord_line,
                    format!(
                        "unknown coordinate `{other}` for body part `{part}` (expected x, y, likelihood)"
                    ),
                ));
            }
        }
    }
    if let Some(((_, part), _)) = points
        .iter()
        .find(|(_, c)| c.x == usize::MAX || c.y == usize::MAX)
    {
        return Err(fatal(
            coord_line,
            format!("body part `{part}` lacks an `x` or a `y` column"),
        ));
    }
    // One sequence per individual; `single` (unique body parts) is shared by all.
    let mut animals: Vec<String> = Vec::new();
    for ((who, _), _) in &points {
        if who != "single" && !animals.contains(who) {
            animals.push(who.clone());
        }
    }
    if animals.is_empty() {
        animals.push("single".into());
    }
    let base = stem(&source.name);
    let mut sequences: Vec<(Sequence, Vec<Columns>)> = animals
        .iter()
        .map(|who| {
            let mine: Vec<&((String, String), Columns)> = points
                .iter()
                .filter(|((w, _), _)| w == who || (w == "single" && who != "single"))
                .collect();
            let id = if individuals.is_some() {
                format!("{base}:{who}")
            } else {
                base.clone()
            };
            let names: Arc<[String]> = mine.iter().map(|((_, p), _)| p.clone()).collect();
            (
                Sequence {
                    id,
                    landmarks: names,
                    frames: Vec::new(),
                },
                mine.iter().map(|(_, c)| *c).collect(),
            )
        })
        .collect();
    for (row, record) in records.enumerate() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line() as usize);
            fatal(line, format!("unreadable CSV: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let loc = Loc::Line(line);
        let index: Vec<&str> = (0..index_columns)
            .map(|i| record.get(i).unwrap_or("").trim())
            .collect();
        let number = frame_number(&index).unwrap_or(row as i64);
        for (seq, columns) in &mut sequences {
            let mut error = None;
            let pts = columns
                .iter()
                .zip(seq.landmarks.iter())
                .map(|(c, name)| match point(&record, *c, opts.min_score) {
                    Ok(p) => p,
                    Err(m) => {
                        error.get_or_insert_with(|| {
                            Failure::new(
                                source,
                                loc.clone(),
                                format!("frame {number}, landmark `{name}`: {m}"),
                            )
                        });
                        None
                    }
                })
                .collect();
            seq.frames.push(SeqFrame {
                number,
                points: pts,
                loc: loc.clone(),
                error,
            });
        }
    }
    Ok(sequences
        .into_iter()
        .flat_map(|(seq, _)| {
            split(
                source,
                seq,
                opts.strike_table.as_deref(),
                opts.frames_per_strike,
            )
        })
        .collect())
}

/// The frame number of an index: a whole number, or the trailing digits of the image name
/// (`labeled-data/strike1/img0042.png` is frame 42); `None` uses the row's position.
fn frame_number(index: &[&str]) -> Option<i64> {
    let last = index.last()?;
    if let Ok(n) = last.parse::<i64>() {
        return Some(n);
    }
    let name = std::path::Path::new(last).file_stem()?.to_str()?;
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    name[name.len() - digits..].parse().ok()
}

/// A point from its cells: missing when empty or NaN, or less likely than `min_score`.
fn point(record: &StringRecord, c: Columns, min_score: f64) -> Result<Option<Point>, String> {
    let num = |i: usize| super::number_cell(record, i);
    let (x, y) = (num(c.x)?, num(c.y)?);
    if let Some(l) = c.likelihood {
        match num(l)? {
            Some(p) if p >= min_score => {}
            _ => return Ok(None),
        }
    }
    Ok(x.zip(y).map(|(x, y)| Point::new(x, y)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SINGLE: &str = "scorer,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50\n\
bodyparts,snout,snout,snout,jaw,jaw,jaw\n\
coords,x,y,likelihood,x,y,likelihood\n\
0,10.5,20.0,0.99,11,21,0.2\n\
1,10.6,20.1,0.98,,,0.99\n";

    #[test]
    fn reads_single_animal_with_likelihood() {
        let s = read(
            &SourceFile::streamed("v/strike1.csv"),
            SINGLE.as_bytes(),
            &FrameOptions::default(),
        )
        .unwrap();
        let s = &s[0].as_ref().unwrap().strike;
        assert_eq!(s.id, "strike1");
        assert_eq!(&s.landmarks()[..], ["snout", "jaw"]);
        assert_eq!(s.frames(), [0, 1]);
        assert_eq!(s.point(0, 0), Some(Point::new(10.5, 20.0)));
        assert_eq!(s.point(0, 1), None); // likelihood 0.2 < 0.6
        assert_eq!(s.point(1, 1), None); // empty
    }

    #[test]
    fn reads_multi_animal_and_labelled_data() {
        let text = "scorer,s,s,s,s,s,s\nindividuals,f1,f1,f2,f2,single,single\nbodyparts,a,a,a,a,rod,rod\ncoords,x,y,x,y,x,y\n\
labeled-data/v/img007.png,1,2,3,4,5,6\n";
        let s = read(
            &SourceFile::streamed("m.csv"),
            text.as_bytes(),
            &FrameOptions::default(),
        )
        .unwrap();
        assert_eq!(s.len(), 2);
        let f2 = &s[1].as_ref().unwrap().strike;
        assert_eq!(f2.id, "m:f2");
        assert_eq!(&f2.landmarks()[..], ["a", "rod"]);
        assert_eq!(f2.frames(), [7]);
        assert_eq!(f2.point(0, 1), Some(Point::new(5.0, 6.0)));
    }

    #[test]
    fn bad_cells_name_line_frame_and_landmark() {
        let text = SINGLE.replace("10.6", "ten");
        let s = read(
            &SourceFile::streamed("s.csv"),
            text.as_bytes(),
            &FrameOptions::default(),
        )
        .unwrap();
        let e = s[0].as_ref().unwrap_err().to_string();
        assert_eq!(
            e,
            "s.csv:5: specimen `s`: frame 1, landmark `snout`: `ten` is not a finite number"
        );
        assert!(
            read(
                &SourceFile::streamed("s.csv"),
                b"scorer,a\nfoo,b\n",
                &FrameOptions::default()
            )
            .is_err()
        );
    }
}
