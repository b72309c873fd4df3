//! DeepLabCut CSV, as DeepLabCut and pandas write it.
//!
//! **Header rows.** `scorer`, \[`individuals`,\] `bodyparts`, `coords`: pandas'
//! `DataFrame.to_csv` writes one row per level of DeepLabCut's column MultiIndex, the level's
//! name in the first cell (`pandas/io/formats/csvs.py`, `_generate_multiindex_header_rows`).
//! DeepLabCut's analysed videos (`create_df_from_prediction` in
//! `deeplabcut/pose_estimation_pytorch/apis/videos.py`) have levels `scorer` (the network,
//! `DLC_resnet50_<project><date>shuffle1_100000`), `bodyparts`, `coords` (`x`, `y`,
//! `likelihood`), with `individuals` after `scorer` in multi-animal projects and the unique
//! body parts under the individual `single`; the index is the frame number (`range` over the
//! video's frames). Labelled data (`labeled-data/<video>/CollectedData_<labeller>.csv`) has
//! `coords` `x`, `y` only and the image path as its index: one column
//! (`labeled-data/<video>/img001.png`, older files and `guarantee_multiindex_rows` in
//! `deeplabcut/utils/conversioncode.py`) or, since DeepLabCut 2.3, three
//! (`labeled-data,<video>,img001.png`; `convertcsv2h5` there reads `index_col=[0, 1, 2]` when
//! the first data row starts with `labeled-data`), the header rows then padded with empty
//! cells over the index columns (`scorer,,,<labeller>,...`).
//!
//! **The index-name row.** When the row index has a name, pandas writes one more header row
//! after the column levels: the index names, then an empty cell per column (`image,,,,`).
//! The row directly after the header rows whose coordinate cells are all empty and whose
//! index names no frame (neither a whole number nor an image with trailing digits) is that
//! row: a header, never a frame. (An empty frame of a video, `10,,,,`, names its frame and
//! stays a frame with every point missing.)
//!
//! **Frames.** A frame's number is its index: the whole number of an analysed video, or the
//! trailing digits of the image name for labelled data (`img0042.png` is frame 42); failing
//! both, its position among the data rows. Labelled images are a set (DeepLabCut appends
//! the frames `extract_outlier_frames` adds; pandas and spreadsheets reorder them): they are
//! sorted by frame number, with a note. An analysed video's frames must increase.
//!
//! **Strikes.** A file is one video: one strike named after the video, unless a strike
//! table or `--frames-per-strike` cuts it. For an analysed video the name is the file stem
//! without the scorer DeepLabCut appends (`<video><scorer>[_el][_filtered].csv`, the scorer
//! being the `scorer` row: `fish1DLC_resnet50_jawsDec17shuffle1_100000_filtered` ->
//! `fish1`); for labelled data it is the video folder of the index (`labeled-data/fish1/...`
//! -> `fish1`; several video folders in one file give one strike each). The scorer is kept
//! beside the strike ([`super::ReadStrike::scorer`]). Multi-animal files give one strike per
//! individual, `<video>:<individual>`; the individual-less body parts (`single`, DeepLabCut's
//! unique body parts) are added to every individual's landmarks.
//!
//! **Points.** A point is missing in a frame when its `x` or `y` is empty or NaN, or its
//! likelihood is below the threshold (or NaN).
//!
//! **3-D.** DeepLabCut's triangulated files (`deeplabcut/pose_estimation_3d/triangulation.py`:
//! `coords` `x`, `y`, `z`) are refused: `jawlink kinematics` measures planar frames.

use std::sync::Arc;

use csv::{ReaderBuilder, StringRecord};
use linkage_core::geometry::Point;

use super::split::{Cut, SeqFrame, Sequence, split_all};
use super::{FrameOptions, stem};
use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// Columns of one landmark: x, y and the optional likelihood.
#[derive(Debug, Clone, Copy)]
struct Columns {
    x: usize,
    y: usize,
    likelihood: Option<usize>,
}

/// Reads a DeepLabCut CSV. `Err` is a file-level failure (bad header rows, 3-D coordinates).
pub fn read(source: &Arc<SourceFile>, input: &[u8], opts: &FrameOptions) -> Result<Cut, Failure> {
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
        .position(|i| matches!(cell(coords, i).as_str(), "x" | "y" | "z" | "likelihood"))
        .ok_or_else(|| {
            fatal(
                coord_line,
                "the `coords` row names no `x`, `y` or `likelihood` column".into(),
            )
        })?;
    if (index_columns..coords.len()).any(|i| cell(coords, i) == "z") {
        return Err(fatal(
            coord_line,
            "3-D coordinates (`x`, `y`, `z`, as DeepLabCut's triangulation writes): `jawlink kinematics` measures planar (2-D) frames, 3-D is out of scope".into(),
        )
        .with_help("measure one camera's 2-D file (its `analyze_videos` CSV)"));
    }
    let scorer = Some(cell(&header[0], index_columns)).filter(|s| !s.is_empty());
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
    // Each animal's columns and landmark names.
    let mine: Vec<(Arc<[String]>, Vec<Columns>)> = animals
        .iter()
        .map(|who| {
            let mine: Vec<&((String, String), Columns)> = points
                .iter()
                .filter(|((w, _), _)| w == who || (w == "single" && who != "single"))
                .collect();
            (
                mine.iter().map(|((_, p), _)| p.clone()).collect(),
                mine.iter().map(|(_, c)| *c).collect(),
            )
        })
        .collect();
    // Frames per video folder (labelled data may hold several), then per animal.
    let mut videos: Vec<(Option<String>, Vec<Vec<SeqFrame>>)> = Vec::new();
    let mut labelled = false;
    let mut position = 0i64;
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
        let number = frame_number(&index);
        if row == 0
            && number.is_none()
            && (index_columns..record.len()).all(|i| record.get(i).unwrap_or("").trim().is_empty())
        {
            continue; // pandas' index-name row
        }
        let image = index.last().is_some_and(|l| l.parse::<i64>().is_err());
        labelled |= image;
        let video = if image { video_folder(&index) } else { None };
        let number = number.unwrap_or(position);
        position += 1;
        let slot = match videos.iter().position(|(v, _)| *v == video) {
            Some(i) => i,
            None => {
                videos.push((video, vec![Vec::new(); animals.len()]));
                videos.len() - 1
            }
        };
        for ((names, columns), frames) in mine.iter().zip(videos[slot].1.iter_mut()) {
            let mut error = None;
            let pts = columns
                .iter()
                .zip(names.iter())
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
            frames.push(SeqFrame {
                number,
                points: pts,
                loc: loc.clone(),
                error,
            });
        }
    }
    let file_video = video_stem(&stem(&source.name), scorer.as_deref());
    let several = videos.len() > 1;
    let mut sequences = Vec::new();
    if videos.is_empty() {
        videos.push((None, vec![Vec::new(); animals.len()]));
    }
    for (video, per_animal) in videos {
        for ((who, (names, _)), frames) in animals.iter().zip(&mine).zip(per_animal) {
            let base = video.clone().unwrap_or_else(|| file_video.clone());
            let part = match (several, individuals.is_some()) {
                (false, false) => None,
                (false, true) => Some(who.clone()),
                (true, false) => Some(base.clone()),
                (true, true) => Some(format!("{base}:{who}")),
            };
            let id = if individuals.is_some() {
                format!("{base}:{who}")
            } else {
                base
            };
            sequences.push(Sequence {
                id,
                part,
                scorer: scorer.clone(),
                labelled,
                landmarks: Arc::clone(names),
                frames,
            });
        }
    }
    Ok(split_all(
        source,
        sequences,
        opts.strike_table.as_deref(),
        opts.frames_per_strike,
    ))
}

/// The video name of a DeepLabCut output file's stem: the stem up to the scorer DeepLabCut
/// appends (`<video><scorer>...`), else the whole stem.
pub fn video_stem(stem: &str, scorer: Option<&str>) -> String {
    match scorer.and_then(|s| stem.find(s)) {
        Some(i) if i > 0 => stem[..i].to_owned(),
        _ => stem.to_owned(),
    }
}

/// The video folder of a labelled image's index: the middle cell of a three-column index
/// (`labeled-data,<video>,img001.png`), or the directory holding the image of a path
/// (`labeled-data/<video>/img001.png`, or with `\` separators).
fn video_folder(index: &[&str]) -> Option<String> {
    let folder = if index.len() >= 2 {
        index[index.len() - 2]
    } else {
        let path = index.last()?;
        let mut parts = path.rsplit(['/', '\\']);
        parts.next()?;
        parts.next()?
    };
    Some(folder.to_owned()).filter(|f| !f.is_empty())
}

/// The frame number of an index: a whole number, or the trailing digits of the image name
/// (`labeled-data/strike1/img0042.png` is frame 42); `None` uses the row's position.
fn frame_number(index: &[&str]) -> Option<i64> {
    let last = index.last()?;
    if let Ok(n) = last.parse::<i64>() {
        return Some(n);
    }
    let name = last.rsplit(['/', '\\']).next()?;
    let name = std::path::Path::new(name).file_stem()?.to_str()?;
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
        .unwrap()
        .strikes;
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
        .unwrap()
        .strikes;
        assert_eq!(s.len(), 2);
        let f2 = &s[1].as_ref().unwrap().strike;
        // Labelled data: the strike is the video folder of the index, not `CollectedData_*`.
        assert_eq!(f2.id, "v:f2");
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
        .unwrap()
        .strikes;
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

    fn read_text(name: &str, text: &str) -> Result<Cut, Failure> {
        read(
            &SourceFile::streamed(name),
            text.as_bytes(),
            &FrameOptions::default(),
        )
    }

    #[test]
    fn the_index_name_row_is_a_header_not_a_frame() {
        // One index column (a named pandas index) and three (DeepLabCut >= 2.3).
        for text in [
            "scorer,jd,jd,jd,jd\nbodyparts,a,a,b,b\ncoords,x,y,x,y\nimage,,,,\n\
labeled-data/v/img003.png,1,2,3,4\nlabeled-data/v/img004.png,1,2,3,4\n",
            "scorer,,,jd,jd,jd,jd\nbodyparts,,,a,a,b,b\ncoords,,,x,y,x,y\nimage,,,,,,\n\
labeled-data,v,img003.png,1,2,3,4\nlabeled-data,v,img004.png,1,2,3,4\n",
        ] {
            let cut = read_text("CollectedData_jd.csv", text).unwrap();
            let s = cut.strikes[0].as_ref().unwrap();
            assert_eq!(s.strike.frames(), [3, 4], "{text}");
            assert_eq!(s.strike.id, "v");
            assert_eq!(s.scorer.as_deref(), Some("jd"));
            assert_eq!(s.strike.point(0, 1), Some(Point::new(3.0, 4.0)));
        }
        // A video's empty frame names its frame: it stays a frame, every point missing.
        let text = "scorer,n,n\nbodyparts,a,a\ncoords,x,y\n10,,\n11,1,2\n";
        let cut = read_text("v.csv", text).unwrap();
        let s = &cut.strikes[0].as_ref().unwrap().strike;
        assert_eq!(s.frames(), [10, 11]);
        assert_eq!(s.point(0, 0), None);
    }

    #[test]
    fn labelled_images_in_any_order_are_sorted_video_frames_are_not() {
        let labelled = "scorer,,,jd,jd\nbodyparts,,,a,a\ncoords,,,x,y\n\
labeled-data,v,img026.png,1,2\nlabeled-data,v,img011.png,3,4\nlabeled-data,v,img030.png,5,6\n";
        let cut = read_text("CollectedData_jd.csv", labelled).unwrap();
        let s = &cut.strikes[0].as_ref().unwrap().strike;
        assert_eq!(s.frames(), [11, 26, 30]);
        assert_eq!(s.point(0, 0), Some(Point::new(3.0, 4.0)));
        assert_eq!(cut.notes.len(), 1);
        assert!(
            cut.notes[0].contains("frame 11 (line 5) came after frame 26"),
            "{:?}",
            cut.notes
        );
        let video = "scorer,n,n\nbodyparts,a,a\ncoords,x,y\n26,1,2\n11,3,4\n";
        let cut = read_text("v.csv", video).unwrap();
        let e = cut.strikes[0].as_ref().unwrap_err().to_string();
        assert!(e.contains("frame 11 follows frame 26"), "{e}");
        // Several video folders in one file (a merged training set): one strike each.
        let merged = "scorer,,,jd,jd\nbodyparts,,,a,a\ncoords,,,x,y\n\
labeled-data,v1,img002.png,1,2\nlabeled-data,v2,img001.png,3,4\nlabeled-data,v1,img001.png,5,6\n";
        let cut = read_text("CollectedData_jd.csv", merged).unwrap();
        let ids: Vec<&str> = cut
            .strikes
            .iter()
            .map(|s| s.as_ref().unwrap().strike.id.as_str())
            .collect();
        assert_eq!(ids, ["v1", "v2"]);
        assert_eq!(cut.strikes[0].as_ref().unwrap().strike.frames(), [1, 2]);
        assert_eq!(
            cut.strikes[1].as_ref().unwrap().individual.as_deref(),
            Some("v2")
        );
    }

    #[test]
    fn strike_names_drop_the_scorer_which_is_kept_beside() {
        let scorer = "DLC_effnet_b0_multi_mouseApr12shuffle1_5";
        let text = format!(
            "scorer,{scorer},{scorer},{scorer},{scorer}\nindividuals,m1,m1,m2,m2\n\
bodyparts,a,a,a,a\ncoords,x,y,x,y\n0,1,2,3,4\n"
        );
        let cut = read_text(&format!("videos/cage3{scorer}_el_filtered.csv"), &text).unwrap();
        let s = cut.strikes[1].as_ref().unwrap();
        assert_eq!(s.strike.id, "cage3:m2");
        assert_eq!(s.individual.as_deref(), Some("m2"));
        assert_eq!(s.scorer.as_deref(), Some(scorer));
        // A renamed file keeps its stem.
        assert_eq!(video_stem("strike1", Some(scorer)), "strike1");
        assert_eq!(video_stem(scorer, Some(scorer)), scorer);
    }

    #[test]
    fn a_bad_shared_cell_is_reported_once() {
        let text = "scorer,s,s,s,s,s,s\nindividuals,f1,f1,f2,f2,single,single\n\
bodyparts,a,a,a,a,rod,rod\ncoords,x,y,x,y,x,y\n0,1,2,3,4,5,six\n";
        let cut = read_text("v.csv", text).unwrap();
        assert_eq!(cut.strikes.len(), 1);
        assert_eq!(
            cut.strikes[0].as_ref().unwrap_err().to_string(),
            "v.csv:5: specimen `v`: frame 0, landmark `rod`: `six` is not a finite number (the same for `f1`, `f2`)"
        );
    }

    #[test]
    fn a_3d_file_is_refused_as_3d() {
        let text = "scorer,t,t,t,t,t,t\nbodyparts,a,a,a,b,b,b\ncoords,x,y,z,x,y,z\n0,1,2,3,4,5,6\n";
        let e = read_text("v_3D.csv", text).unwrap_err();
        assert_eq!(e.loc, Loc::Line(3));
        assert!(e.message.contains("3-D is out of scope"), "{}", e.message);
    }
}
