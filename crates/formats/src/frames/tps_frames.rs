//! tpsDig files of video frames: every record (`LM=` block) is one frame, and a strike is a
//! run of consecutive records. The records are read by the `.tps` reader
//! ([`crate::tps::parse`]: `LM=`, `IMAGE=`, `ID=`, `SCALE=`, curves and comments).
//!
//! Strikes are delimited by (in order of precedence) a strike table, `--frames-per-strike`
//! (both on record numbers, 1-based, as frame numbers), or by each record's image name (the
//! `IMAGE=` file name without directories and extension, else the `ID=`):
//!
//! - by default as labs name frame grabs ([`super::naming`]): the strike is the name up to
//!   its last `_`, frames are numbered by record order within the strike (counted from the
//!   number the first record's name ends in), and names out of step (`_9` then `_99`) or
//!   without a number (`…_12tif`) are a warning of the strike, never a split;
//! - with `--strike-pattern`, a regular expression whose `strike` group names the strike and
//!   whose optional `frame` group gives the frame number (without one, frames are numbered as
//!   by default); every other named group (`species`, `individual`, ...) becomes a value of
//!   the strike ([`ReadStrike::groups`]). A name that does not match is an error for its
//!   record.
//!
//! An empty strike name means the file's name. Consecutive records with the same strike
//! form it; a strike whose records are not consecutive is an error. When the scheme names
//! the points (`landmarks`) and no record has that many, the file fails once (exit 2).
//!
//! Negative coordinates are ordinary data (frames digitized off the image corner, or with
//! the origin moved); `--tps-negative-missing` makes them mark a missing point, tpsDig's
//! older convention. Points are named by the scheme's `landmarks` list, else `1`, `2`, ...

use std::sync::Arc;

use linkage_core::geometry::Point;

use super::naming;
use super::split::{SeqFrame, Sequence, build, split_all};
use super::{FrameOptions, ReadStrike, Strikes, stem};
use crate::error::Failure;
use crate::set::{Loc, RawSpecimen, SourceFile};
use crate::tps;

/// A record as a frame with what its name says.
struct Named {
    /// The strike name (`None`: an unreadable record, which joins the strike before it).
    strike: Option<String>,
    /// The frame number its name gives by the pattern's `frame` group.
    number: Option<i64>,
    /// The frame part of its name, numbered by record order (no `frame` group).
    part: Option<String>,
    /// The pattern's other named groups.
    groups: Vec<(String, String)>,
    /// The record had a `SCALE=`.
    scaled: bool,
    frame: SeqFrame,
}

/// A run of consecutive records with one strike name.
struct Run {
    name: String,
    records: Vec<Named>,
}

/// Reads a tpsDig text as frames. `Err` is a file-level failure (not a tpsDig file, or no
/// record with as many points as the scheme's `landmarks`).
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
    if let Some(names) = &opts.tps_landmarks {
        check_count(source, &records, names.len())?;
    }
    let landmarks: Arc<[String]> = opts
        .tps_landmarks
        .clone()
        .unwrap_or_else(|| (1..=count).map(|i| i.to_string()).collect());
    let by_number = opts.strike_table.is_some() || opts.frames_per_strike.is_some();
    let named: Vec<Named> = records
        .into_iter()
        .enumerate()
        .map(|(i, r)| frame(source, r, i as i64 + 1, &landmarks, opts, by_number))
        .collect();
    if by_number {
        let scaled = named.iter().any(|n| n.scaled);
        let mut seq = Sequence::new(stem(&source.name), landmarks);
        seq.frames = named.into_iter().map(|n| n.frame).collect();
        let mut cut = split_all(
            source,
            vec![seq],
            opts.strike_table.as_deref(),
            opts.frames_per_strike,
        )
        .strikes;
        for s in cut.iter_mut().flatten() {
            s.scaled = scaled;
        }
        return Ok(cut);
    }
    let by_pattern_frame = opts
        .strike_pattern
        .as_ref()
        .is_some_and(|re| re.capture_names().flatten().any(|n| n == "frame"));
    let mut runs: Vec<Run> = Vec::new();
    for n in named {
        // An unreadable record has no strike name: it fails the strike it is in.
        match (runs.last_mut(), &n.strike) {
            (Some(run), None) => run.records.push(n),
            (Some(run), Some(name)) if run.name == *name => run.records.push(n),
            (_, name) => runs.push(Run {
                name: name.clone().unwrap_or_else(|| stem(&source.name)),
                records: vec![n],
            }),
        }
    }
    let mut out: Strikes = Vec::new();
    let mut seen: Vec<String> = Vec::new();
    for run in runs {
        if seen.contains(&run.name) {
            let loc = run.records[0].frame.loc.clone();
            out.push(Err(Failure::new(source, loc, "this strike's records appear again after other records (a strike is a run of consecutive records)")
                .for_specimen(run.name)));
            continue;
        }
        seen.push(run.name.clone());
        out.push(strike(source, run, &landmarks, by_pattern_frame));
    }
    Ok(out)
}

/// One error for the file when no record has as many points as the scheme names.
fn check_count(
    source: &Arc<SourceFile>,
    records: &[Result<RawSpecimen, Failure>],
    names: usize,
) -> Result<(), Failure> {
    let counts: Vec<(usize, &Loc)> = records
        .iter()
        .flatten()
        .map(|r| (r.landmarks.len(), &r.loc))
        .collect();
    let Some(&(first, loc)) = counts.first() else {
        return Ok(());
    };
    if counts.iter().any(|(c, _)| *c == names) {
        return Ok(());
    }
    let (lo, hi) = counts
        .iter()
        .fold((first, first), |(lo, hi), (c, _)| (lo.min(*c), hi.max(*c)));
    let has = if lo == hi {
        format!("every record has {lo} points")
    } else {
        format!("its records have {lo} to {hi} points")
    };
    Err(Failure::fatal(
        source,
        loc.clone(),
        format!("the scheme's `landmarks` names {names} points, but {has}"),
    )
    .with_help("name every point of a record, in order, in the scheme's `landmarks`"))
}

/// Builds a run of records into its strike: frames numbered by the pattern's `frame` group,
/// else by record order (with a warning for names out of step).
fn strike(
    source: &Arc<SourceFile>,
    run: Run,
    landmarks: &Arc<[String]>,
    by_pattern_frame: bool,
) -> Result<ReadStrike, Failure> {
    let groups = run.records[0].groups.clone();
    let scaled = run.records.iter().any(|r| r.scaled);
    let mut warning = None;
    let mut frames: Vec<SeqFrame> = Vec::with_capacity(run.records.len());
    if by_pattern_frame {
        frames.extend(run.records.into_iter().map(|n| {
            let mut f = n.frame;
            f.number = n.number.unwrap_or(f.number);
            f
        }));
    } else {
        let parts: Vec<Option<&str>> = run.records.iter().map(|n| n.part.as_deref()).collect();
        let (numbers, w) = naming::number_frames(&parts);
        warning = w;
        frames.extend(run.records.into_iter().zip(numbers).map(|(n, number)| {
            let mut f = n.frame;
            f.number = number;
            f
        }));
    }
    let mut read = build(source, run.name, landmarks, frames)?;
    read.individual = groups
        .iter()
        .find(|(n, _)| n == "individual")
        .map(|(_, v)| v.clone());
    read.groups = groups;
    read.warnings.extend(warning);
    read.scaled = scaled;
    Ok(read)
}

/// One record as a frame, with the strike name and what else its name gives (numbered by
/// its record number when `by_number`).
fn frame(
    source: &Arc<SourceFile>,
    record: Result<RawSpecimen, Failure>,
    number: i64,
    landmarks: &Arc<[String]>,
    opts: &FrameOptions,
    by_number: bool,
) -> Named {
    let mut named = Named {
        strike: None,
        number: None,
        part: None,
        groups: Vec::new(),
        scaled: false,
        frame: SeqFrame {
            number,
            points: Vec::new(),
            loc: Loc::Unknown,
            error: None,
        },
    };
    let failed = |mut named: Named, loc: Loc, error: Failure| {
        named.frame.loc = loc;
        named.frame.error = Some(error);
        named
    };
    let r = match record {
        Ok(r) => r,
        Err(e) => return failed(named, e.loc.clone(), e),
    };
    named.scaled = r.scale.is_some();
    let label = r.image.as_deref().map_or(r.id.as_str(), tps::image_stem);
    let file_name = || stem(&source.name);
    let or_file = |s: &str| {
        if s.is_empty() {
            file_name()
        } else {
            s.to_owned()
        }
    };
    if by_number {
        named.strike = Some(file_name());
    } else if let Some(re) = &opts.strike_pattern {
        let Some(c) = re.captures(label) else {
            let e = Failure::new(
                source,
                r.loc.clone(),
                format!(
                    "record {number}: `{label}` does not match the strike pattern `{}`",
                    re.as_str()
                ),
            )
            .with_help(
                "give another `--strike-pattern`, `--frames-per-strike` or `--strike-table`",
            );
            named.strike = Some(r.id.clone());
            return failed(named, r.loc.clone(), e);
        };
        named.strike = Some(or_file(c.name("strike").map_or("", |m| m.as_str())));
        named.number = c.name("frame").and_then(|m| m.as_str().parse::<i64>().ok());
        named.part = naming::split_name(label).1.map(str::to_owned);
        named.groups = re
            .capture_names()
            .flatten()
            .filter(|n| *n != "strike" && *n != "frame")
            .filter_map(|n| c.name(n).map(|m| (n.to_owned(), m.as_str().to_owned())))
            .collect();
    } else {
        let (strike, part) = naming::split_name(label);
        named.strike = Some(or_file(strike));
        named.part = part.map(str::to_owned);
    }
    if r.landmarks.len() != landmarks.len() {
        let e = Failure::new(
            source,
            r.loc.clone(),
            format!(
                "record {number} (`{label}`): {} points, but the strike has {} landmarks",
                r.landmarks.len(),
                landmarks.len()
            ),
        );
        return failed(named, r.loc.clone(), e);
    }
    // The `.tps` reader has applied `SCALE=` and its negative-coordinate rule.
    named.frame.points = r
        .landmarks
        .iter()
        .map(|l| l.at.map(|[x, y]| Point::new(x, y)))
        .collect();
    named.frame.loc = r.loc;
    named
}

#[cfg(test)]
mod tests {
    use super::*;
    use regex::Regex;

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
        // A name that does not match a given pattern is an error for its record.
        let opts = FrameOptions {
            strike_pattern: Some(Regex::new(r"^(?P<strike>.*)_(?P<frame>\d+)$").unwrap()),
            ..FrameOptions::default()
        };
        let bad = TEXT.replace("bass_s2_0010", "bass_s2_0001x");
        let s = read_text(&bad, &opts);
        assert!(
            s[1].as_ref()
                .unwrap_err()
                .to_string()
                .contains("does not match the strike pattern")
        );
    }

    /// `n` strikes of ten records named as the published strike file names them:
    /// `<strike>_1` ... `_9`, `_99`; record `typo` (0-based, over the file) is `_12tif`.
    fn published(n: usize, typo: Option<usize>) -> String {
        let mut text = String::new();
        for s in 0..n {
            for f in 0..10 {
                let frame = if f == 9 {
                    "99".to_owned()
                } else {
                    (f + 1).to_string()
                };
                let frame = if typo == Some(s * 10 + f) {
                    "12tif".to_owned()
                } else {
                    frame
                };
                let x = f as f64;
                text.push_str(&format!(
                    "LM=2\n{x} 0\n0 {x}\nIMAGE=D:\\films\\Lepomis_gibbosus_LG0{s}_{s}_{frame}.tif\nID={}\n",
                    s * 10 + f
                ));
            }
        }
        text
    }

    #[test]
    fn the_published_strike_layout_groups_into_strikes_of_ten_frames() {
        let s = read_text(&published(3, Some(11)), &FrameOptions::default());
        assert_eq!(s.len(), 3, "{s:?}");
        for (k, r) in s.iter().enumerate() {
            let r = r.as_ref().unwrap();
            assert_eq!(r.strike.id, format!("Lepomis_gibbosus_LG0{k}_{k}"));
            assert_eq!(r.strike.frames(), (1..=10).collect::<Vec<i64>>());
            assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
            assert!(
                r.warnings[0].contains("`99` (frame 10)"),
                "{:?}",
                r.warnings
            );
        }
        // The typo'd name is a warning of its strike, never a split.
        let w = &s[1].as_ref().unwrap().warnings[0];
        assert!(w.contains("`12tif` (frame 2)"), "{w}");
        assert!(!s[1].as_ref().unwrap().scaled);
    }

    #[test]
    fn a_patterns_other_groups_are_the_strikes_values() {
        let re = r"^(?P<species>[A-Z][a-z]+_[a-z]+)_(?P<individual>[^_]+)_(?P<strike>.+)_[^_]+$";
        let opts = FrameOptions {
            strike_pattern: Some(Regex::new(re).unwrap()),
            ..FrameOptions::default()
        };
        let s = read_text(&published(2, None), &opts);
        let r = s[1].as_ref().unwrap();
        assert_eq!(r.strike.id, "1");
        assert_eq!(
            r.groups,
            [
                ("species".to_owned(), "Lepomis_gibbosus".to_owned()),
                ("individual".to_owned(), "LG01".to_owned())
            ]
        );
        assert_eq!(r.individual.as_deref(), Some("LG01"));
        assert_eq!(r.group("species"), Some("Lepomis_gibbosus"));
        // Without a `frame` group, frames are numbered by record order, as by default.
        assert_eq!(r.strike.frames(), (1..=10).collect::<Vec<i64>>());
    }

    #[test]
    fn a_scheme_with_another_number_of_points_fails_the_file_once() {
        let opts = FrameOptions {
            tps_landmarks: Some(vec!["a".to_owned(), "b".to_owned(), "c".to_owned()].into()),
            ..FrameOptions::default()
        };
        let e = read(&SourceFile::with_text("f.tps", TEXT), &opts).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.tps:1:1: the scheme's `landmarks` names 3 points, but every record has 2 points"
        );
        assert_eq!(e.severity, crate::error::Severity::Fatal);
    }
}
