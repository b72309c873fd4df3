//! tpsDig files of video frames: every record (`LM=` block) is one frame, and a strike is a
//! run of consecutive records. The records are read by the `.tps` reader
//! ([`crate::tps::parse`]: `LM=`, `IMAGE=`, `ID=`, `SCALE=`, curves and comments).
//!
//! Strikes are delimited by (in order of precedence) a strike table, `--frames-per-strike`
//! (both on record numbers, 1-based, as frame numbers), or by default the strike pattern: a
//! regular expression matched against each record's image name (the `IMAGE=` file name
//! without directories and extension, else the `ID=`), whose `strike` group names the
//! strike and whose optional `frame` group gives the frame number (else the record number).
//! The default pattern, `^(?P<strike>.*?)[_\-. ]*(?P<frame>\d+)$`, reads
//! `bass03_strike2_0041.jpg` as strike `bass03_strike2`, frame 41; an empty strike group
//! means the file's name. Consecutive records with the same strike form it; a strike whose
//! records are not consecutive is an error.
//!
//! Negative coordinates are ordinary data (frames digitized off the image corner, or with
//! the origin moved); `--tps-negative-missing` makes them mark a missing point, tpsDig's
//! older convention. Points are named by the scheme's `landmarks` list, else `1`, `2`, ...

use std::sync::Arc;

use linkage_core::geometry::Point;
use regex::Regex;

use super::split::{SeqFrame, Sequence, build, split_all};
use super::{FrameOptions, Strikes, stem};
use crate::error::Failure;
use crate::set::{Loc, RawSpecimen, SourceFile};
use crate::tps;

/// The default strike pattern (see the module documentation).
pub fn default_pattern() -> Regex {
    Regex::new(r"^(?P<strike>.*?)[_\-. ]*(?P<frame>\d+)$").expect("a valid pattern")
}

/// Reads a tpsDig text as frames. `Err` is a file-level failure (not a tpsDig file).
pub fn read(source: &Arc<SourceFile>, opts: &FrameOptions) -> Result<Strikes, Failure> {
    let tps_opts = tps::TpsOptions {
        negative_missing: opts.tps_negative_missing,
        ..tps::TpsOptions::default()
    };
    let records = tps::parse(source, tps_opts)?.records;
    let count = records
        .iter()
        .flatten()
        .map(|r| r.landmarks.len())
        .next()
        .unwrap_or(0);
    let landmarks: Arc<[String]> = opts
        .tps_landmarks
        .clone()
        .unwrap_or_else(|| (1..=count).map(|i| i.to_string()).collect());
    let by_number = opts.strike_table.is_some() || opts.frames_per_strike.is_some();
    let frames: Vec<(Option<String>, SeqFrame)> = records
        .into_iter()
        .enumerate()
        .map(|(i, r)| frame(source, r, i as i64 + 1, &landmarks, opts, by_number))
        .collect();
    if by_number {
        let mut seq = Sequence::new(stem(&source.name), landmarks);
        seq.frames = frames.into_iter().map(|(_, f)| f).collect();
        return Ok(split_all(
            source,
            vec![seq],
            opts.strike_table.as_deref(),
            opts.frames_per_strike,
        )
        .strikes);
    }
    // Runs of consecutive records with the same strike name.
    let mut out: Strikes = Vec::new();
    let mut runs: Vec<(String, Vec<SeqFrame>)> = Vec::new();
    for (name, f) in frames {
        // An unreadable record has no strike name: it fails the strike it is in.
        match (runs.last_mut(), name) {
            (Some((_, fs)), None) => fs.push(f),
            (Some((last, fs)), Some(name)) if *last == name => fs.push(f),
            (_, name) => runs.push((name.unwrap_or_else(|| stem(&source.name)), vec![f])),
        }
    }
    let mut seen: Vec<&str> = Vec::new();
    for (name, fs) in &runs {
        if seen.contains(&name.as_str()) {
            let loc = fs[0].loc.clone();
            out.push(Err(Failure::new(source, loc, "this strike's records appear again after other records (a strike is a run of consecutive records)")
                .for_specimen(name.clone())));
            continue;
        }
        seen.push(name);
        out.push(build(source, name.clone(), &landmarks, fs.iter().cloned()));
    }
    Ok(out)
}

/// One record as a frame, with the strike name the pattern gives it (numbered by its
/// record number when `by_number`).
fn frame(
    source: &Arc<SourceFile>,
    record: Result<RawSpecimen, Failure>,
    number: i64,
    landmarks: &Arc<[String]>,
    opts: &FrameOptions,
    by_number: bool,
) -> (Option<String>, SeqFrame) {
    let failed = |loc: Loc, error: Failure, name: Option<String>| {
        (
            name,
            SeqFrame {
                number,
                points: Vec::new(),
                loc,
                error: Some(error),
            },
        )
    };
    let r = match record {
        Ok(r) => r,
        Err(e) => return failed(e.loc.clone(), e, None),
    };
    let label = r.image.as_deref().map_or(r.id.as_str(), tps::image_stem);
    let (strike, frame_number) = match opts.strike_pattern.captures(label) {
        _ if by_number => (stem(&source.name), number),
        Some(c) => {
            let strike = c.name("strike").map_or("", |m| m.as_str());
            let strike = if strike.is_empty() {
                stem(&source.name)
            } else {
                strike.to_owned()
            };
            let frame = c.name("frame").and_then(|m| m.as_str().parse::<i64>().ok());
            (strike, frame.unwrap_or(number))
        }
        None => {
            let e = Failure::new(
                source,
                r.loc.clone(),
                format!(
                    "record {number}: `{label}` does not match the strike pattern `{}`",
                    opts.strike_pattern.as_str()
                ),
            )
            .with_help("give `--strike-pattern`, `--frames-per-strike` or `--strike-table`");
            return failed(r.loc.clone(), e, Some(r.id));
        }
    };
    if r.landmarks.len() != landmarks.len() {
        let e = Failure::new(
            source,
            r.loc.clone(),
            format!(
                "frame {frame_number}: {} points, but the strike has {} landmarks",
                r.landmarks.len(),
                landmarks.len()
            ),
        );
        return failed(r.loc.clone(), e, Some(strike));
    }
    // The `.tps` reader has applied `SCALE=` and its negative-coordinate rule.
    let points = r
        .landmarks
        .iter()
        .map(|l| l.at.map(|[x, y]| Point::new(x, y)))
        .collect();
    (
        Some(strike),
        SeqFrame {
            number: frame_number,
            points,
            loc: r.loc,
            error: None,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "LM=2\n1 1\n-2 3\nIMAGE=films\\bass_s1_0001.jpg\nID=0\nSCALE=0.5\n\
LM=2\n1 2\n2 3\nIMAGE=bass_s1_0002.jpg\nID=1\nSCALE=0.5\n\
LM=2\n5 5\n6 6\nIMAGE=bass_s2_0010.jpg\nID=2\nSCALE=0.5\n";

    fn read_text(text: &str, opts: &FrameOptions) -> Strikes {
        read(&SourceFile::with_text("f.tps", text), opts).unwrap()
    }

    #[test]
    fn strikes_from_image_names_with_negative_coordinates_kept() {
        let s = read_text(TEXT, &FrameOptions::default());
        assert_eq!(s.len(), 2);
        let a = &s[0].as_ref().unwrap().strike;
        assert_eq!((a.id.as_str(), a.frames()), ("bass_s1", &[1, 2][..]));
        assert_eq!(a.point(0, 1), Some(Point::new(-1.0, 1.5)));
        assert_eq!(&a.landmarks()[..], ["1", "2"]);
        let b = &s[1].as_ref().unwrap().strike;
        assert_eq!((b.id.as_str(), b.frames()), ("bass_s2", &[10][..]));
        let opts = FrameOptions {
            tps_negative_missing: true,
            ..FrameOptions::default()
        };
        assert_eq!(
            read_text(TEXT, &opts)[0]
                .as_ref()
                .unwrap()
                .strike
                .point(0, 1),
            None
        );
    }

    #[test]
    fn strikes_by_count_and_errors() {
        let opts = FrameOptions {
            frames_per_strike: Some(2),
            ..FrameOptions::default()
        };
        let s = read_text(TEXT, &opts);
        assert_eq!(s[0].as_ref().unwrap().strike.id, "f-1");
        assert_eq!(s[1].as_ref().unwrap().strike.frames(), [3]);
        let again = format!("{TEXT}LM=2\n1 1\n2 2\nIMAGE=bass_s1_0003.jpg\nSCALE=0.5\n");
        let s = read_text(&again, &FrameOptions::default());
        let e = s[2].as_ref().unwrap_err().to_string();
        assert!(
            e.contains("f.tps:19:1: specimen `bass_s1`: this strike"),
            "{e}"
        );
        let bad = TEXT.replace("bass_s2_0010", "bass_s2_0001x");
        let s = read_text(&bad, &FrameOptions::default());
        assert!(
            s[1].as_ref()
                .unwrap_err()
                .to_string()
                .contains("does not match the strike pattern")
        );
    }
}
