//! Cutting a file's frames into strikes.
//!
//! In order of precedence:
//! 1. a strike table (`--strike-table FILE.csv`, columns `strike,first_frame,last_frame` and
//!    optionally `file` and `individual`): each row makes the frames numbered
//!    `first_frame..=last_frame` of the files it applies to (every file when `file` is empty
//!    or absent, else the file whose path as given or whose file name equals it) one strike
//!    named `strike`, or `<strike>:<individual>` for each individual (DeepLabCut) or track
//!    (SLEAP) of a file that has several (only the one named in `individual` when that cell
//!    is not empty); frames in no row are left out;
//! 2. `--frames-per-strike N`: the file's frames in order, N at a time, strikes named
//!    `<id>-1`, `<id>-2`, ... (a shorter last strike is kept);
//! 3. otherwise the file's own rule: one strike per video file (DeepLabCut), per track
//!    (SLEAP), per run of records with the same strike name (tpsDig), the `strike` column
//!    (tidy CSV).
//!
//! Labelled images (DeepLabCut's `CollectedData_*`, [`Sequence::labelled`]) are a set, not a
//! video: they are sorted by frame number first, with a note. Video frames must already be
//! in order. An error that concerns the whole file (no table row applies to it) or that
//! every individual meets in the same cell is reported once ([`merge_repeated`]).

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
    /// The strike id when the sequence is one strike (the video stem, `stem:track`).
    pub id: String,
    /// What tells this sequence from the file's others (a DeepLabCut individual, a SLEAP
    /// track): strike-table strikes are named `<strike>:<part>`. `None` for a file's only
    /// sequence.
    pub part: Option<String>,
    /// Who made the points (DeepLabCut's `scorer` row: the network or the labeller).
    pub scorer: Option<String>,
    /// The frames are labelled images (a set in any order, sorted before cutting) rather
    /// than a video's frames (which must be in order).
    pub labelled: bool,
    /// Landmark names, in point order.
    pub landmarks: Arc<[String]>,
    /// Frames in file order.
    pub frames: Vec<SeqFrame>,
}

impl Sequence {
    /// A video's only sequence: no part, no scorer, frames in order.
    pub fn new(id: String, landmarks: Arc<[String]>) -> Self {
        Self {
            id,
            part: None,
            scorer: None,
            labelled: false,
            landmarks,
            frames: Vec::new(),
        }
    }
}

/// A file cut into strikes, with notes about how it was read (one each, however many
/// strikes they concern).
#[derive(Debug, Default)]
pub struct Cut {
    /// The strikes, in file order; a bad one is an `Err` beside the others.
    pub strikes: Strikes,
    /// Notes (labelled images sorted, ...), each once.
    pub notes: Vec<String>,
}

/// One row of a strike table.
#[derive(Debug, Clone, PartialEq)]
struct TableRow {
    file: Option<String>,
    individual: Option<String>,
    strike: String,
    /// `first_frame..=last_frame`, when the table cuts strikes.
    frames: Option<(i64, i64)>,
    /// Pixels per unit.
    scale: Option<f64>,
    /// Values of the table's group columns (empty cells left out).
    groups: Vec<(String, String)>,
}

/// A strike table: which frames of which file form which strike (columns `first_frame`,
/// `last_frame`), and what each strike carries by its name: a `scale` in pixels per unit
/// and any other column (`species`, `lake`, ...) as a group. A table without the frame
/// columns cuts nothing: strikes are cut as without it and take its values by name.
#[derive(Debug, Clone, PartialEq)]
pub struct StrikeTable {
    rows: Vec<TableRow>,
    cuts: bool,
    groups: Vec<String>,
}

/// The columns of a strike table that are not groups.
const TABLE_ROLES: [&str; 6] = [
    "file",
    "strike",
    "first_frame",
    "last_frame",
    "individual",
    "scale",
];

/// What a strike table gives one strike: its scale (pixels per unit) and group values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrikeValues<'a> {
    /// Pixels per unit (coordinates are divided by it).
    pub scale: Option<f64>,
    /// Group values (`species`, ...), in the table's column order.
    pub groups: &'a [(String, String)],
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
        let needs = "a strike table needs the column `strike`, and `first_frame`, `last_frame` to cut strikes (optionally `file`, `individual`, `scale` and group columns such as `species`)";
        let Some(s) = col("strike") else {
            return Err(bad(1, needs.into()));
        };
        let frame_cols = match (col("first_frame"), col("last_frame")) {
            (Some(f), Some(l)) => Some((f, l)),
            (None, None) => None,
            _ => return Err(bad(1, needs.into())),
        };
        let file = col("file");
        let individual = col("individual");
        let scale = col("scale");
        let group_cols: Vec<usize> = (0..header.len())
            .filter(|&i| !header[i].is_empty() && !TABLE_ROLES.contains(&header[i].as_str()))
            .collect();
        if frame_cols.is_none() && scale.is_none() && group_cols.is_empty() {
            return Err(bad(1, needs.into()));
        }
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| bad(0, format!("unreadable CSV: {e}")))?;
            let line = record.position().map_or(0, |p| p.line() as usize);
            let cell = |i: usize| record.get(i).unwrap_or("");
            if record.iter().all(str::is_empty) {
                continue;
            }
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
            let frames = match frame_cols {
                Some((f, l)) => {
                    let (first, last) = (frame(f)?, frame(l)?);
                    if last < first {
                        return Err(bad(
                            line,
                            format!("last_frame {last} is before first_frame {first}"),
                        ));
                    }
                    Some((first, last))
                }
                None => None,
            };
            if cell(s).is_empty() {
                return Err(bad(line, "empty `strike` cell".into()));
            }
            let scale = match scale.map(cell).filter(|c| !c.is_empty()) {
                None => None,
                Some(c) => match c.parse::<f64>() {
                    Ok(v) if v.is_finite() && v > 0.0 => Some(v),
                    _ => {
                        return Err(bad(
                            line,
                            format!(
                                "strike `{}`: `scale` must be a positive number of pixels per unit, found `{c}`",
                                cell(s)
                            ),
                        ));
                    }
                },
            };
            rows.push(TableRow {
                file: file.map(cell).filter(|c| !c.is_empty()).map(str::to_owned),
                individual: individual
                    .map(cell)
                    .filter(|c| !c.is_empty())
                    .map(str::to_owned),
                strike: cell(s).to_owned(),
                frames,
                scale,
                groups: group_cols
                    .iter()
                    .filter(|&&i| !cell(i).is_empty())
                    .map(|&i| (header[i].clone(), cell(i).to_owned()))
                    .collect(),
            });
        }
        Ok(Self {
            rows,
            cuts: frame_cols.is_some(),
            groups: group_cols.iter().map(|&i| header[i].clone()).collect(),
        })
    }

    /// Whether the table cuts strikes (it has `first_frame` and `last_frame`).
    pub fn cuts(&self) -> bool {
        self.cuts
    }

    /// The table's group columns (`species`, ...), lower-cased, in column order.
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    /// What the table gives the strike `id` of the file at `path`: the row naming the
    /// strike (or, for `<strike>:<individual>`, its strike and individual, or its strike).
    pub fn values(&self, path: &str, id: &str) -> Option<StrikeValues<'_>> {
        let split = id.rsplit_once(':');
        let row = self
            .rows
            .iter()
            .filter(|r| Self::applies(r, path))
            .find(|r| r.strike == id)
            .or_else(|| {
                let (base, part) = split?;
                self.rows
                    .iter()
                    .filter(|r| Self::applies(r, path) && r.strike == base)
                    .find(|r| r.individual.is_none() || r.individual.as_deref() == Some(part))
            })?;
        Some(StrikeValues {
            scale: row.scale,
            groups: &row.groups,
        })
    }

    /// Whether any row applies to the file at `path`.
    pub fn applies_to(&self, path: &str) -> bool {
        self.rows.iter().any(|r| Self::applies(r, path))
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
    Ok(ReadStrike::new(strike, loc))
}

/// Cuts every sequence of a file into strikes (see the module documentation): the file-level
/// check of the strike table once, labelled images sorted (with a note), and errors repeated
/// across the file's individuals merged into one.
pub fn split_all(
    source: &Arc<SourceFile>,
    sequences: Vec<Sequence>,
    table: Option<&StrikeTable>,
    frames_per_strike: Option<usize>,
) -> Cut {
    let mut cut = Cut::default();
    if let Some(table) = table {
        if !table.applies_to(&source.name) {
            cut.strikes.push(Err(Failure::new(
                source,
                Loc::Unknown,
                "no row of the strike table applies to this file",
            )
            .with_help("add rows with this file's name in the table's `file` column")));
            return cut;
        }
    }
    for mut seq in sequences {
        if seq.labelled {
            if let Some(note) = sort_frames(&mut seq.frames) {
                if !cut.notes.contains(&note) {
                    cut.notes.push(note);
                }
            }
        }
        cut.strikes
            .extend(split(source, seq, table, frames_per_strike));
    }
    cut.strikes = merge_repeated(std::mem::take(&mut cut.strikes), |f| {
        Some((f.loc.clone(), f.message.clone(), f.help.clone()))
    });
    cut
}

/// Sorts labelled images by frame number (stably: equal numbers stay in file order and
/// are then refused as repeated frames); the note says so when the file's order was not
/// already the frames' order.
fn sort_frames(frames: &mut [SeqFrame]) -> Option<String> {
    let i = frames.windows(2).position(|w| w[1].number < w[0].number)?;
    let (later, earlier) = (&frames[i + 1], &frames[i]);
    let line = match &later.loc {
        Loc::Line(l) => format!(" (line {l})"),
        _ => String::new(),
    };
    let note = format!(
        "labelled images sorted by frame: frame {}{line} came after frame {} in the file (labelled data is a set of images, not a video)",
        later.number, earlier.number
    );
    frames.sort_by_key(|f| f.number);
    Some(note)
}

/// Merges failures with the same `key` (`None`: never merged) into the first of them, so an
/// error that concerns the whole file, or a cell every individual shares, is reported
/// once. The merged failure names the strike without its part (`video` for `video:f1`,
/// `video:f2`) and lists the parts, or the first strike and lists the others.
pub fn merge_repeated<T, K: PartialEq>(
    items: Vec<Result<T, Failure>>,
    key: impl Fn(&Failure) -> Option<K>,
) -> Vec<Result<T, Failure>> {
    let mut out: Vec<Result<T, Failure>> = Vec::with_capacity(items.len());
    // (key, index into out, the strikes merged into it)
    let mut seen: Vec<(K, usize, Vec<String>)> = Vec::new();
    for item in items {
        let Err(f) = item else {
            out.push(item);
            continue;
        };
        let Some(k) = key(&f) else {
            out.push(Err(f));
            continue;
        };
        match seen.iter_mut().find(|(sk, _, _)| *sk == k) {
            Some((_, _, ids)) => ids.extend(f.specimen),
            None => {
                let ids = f.specimen.iter().cloned().collect();
                seen.push((k, out.len(), ids));
                out.push(Err(f));
            }
        }
    }
    for (_, i, ids) in seen {
        if ids.len() < 2 {
            continue;
        }
        let Some(Err(f)) = out.get_mut(i) else {
            continue;
        };
        let split: Vec<Option<(&str, &str)>> = ids.iter().map(|id| id.rsplit_once(':')).collect();
        let base = split[0].map(|(b, _)| b);
        if base.is_some() && split.iter().all(|s| s.map(|(b, _)| b) == base) {
            let parts: Vec<String> = split
                .iter()
                .flatten()
                .map(|(_, p)| format!("`{p}`"))
                .collect();
            f.specimen = base.map(str::to_owned);
            f.message = format!("{} (the same for {})", f.message, parts.join(", "));
        } else {
            let others: Vec<String> = ids[1..].iter().map(|id| format!("`{id}`")).collect();
            f.message = format!("{} (the same for strikes {})", f.message, others.join(", "));
        }
    }
    out
}

/// The strike name a table row gives a sequence: `<strike>` or `<strike>:<part>`.
fn table_name(row: &TableRow, part: Option<&str>) -> String {
    match part {
        Some(p) => format!("{}:{p}", row.strike),
        None => row.strike.clone(),
    }
}

/// Cuts a sequence into strikes by the strike table, `frames_per_strike`, or as one strike.
/// (A table none of whose rows applies to the file gives no strikes here: [`split_all`]
/// reports that once for the file.)
pub fn split(
    source: &Arc<SourceFile>,
    seq: Sequence,
    table: Option<&StrikeTable>,
    frames_per_strike: Option<usize>,
) -> Strikes {
    let (part, scorer) = (seq.part.clone(), seq.scorer.clone());
    let label = |r: Result<ReadStrike, Failure>| {
        r.map(|mut s| {
            s.individual.clone_from(&part);
            s.scorer.clone_from(&scorer);
            s
        })
    };
    if let Some(table) = table {
        let part = part.as_deref();
        return table
            .rows
            .iter()
            .filter(|r| StrikeTable::applies(r, &source.name))
            .filter(|r| r.individual.is_none() || r.individual.as_deref() == part)
            .map(|r| {
                let frames = seq
                    .frames
                    .iter()
                    .filter(|f| r.frames.is_some_and(|(a, b)| (a..=b).contains(&f.number)))
                    .cloned();
                let built =
                    build(source, table_name(r, part), &seq.landmarks, frames).map_err(|f| {
                        if f.loc == Loc::Unknown {
                            Failure {
                                message: match r.frames {
                                    Some((a, b)) => {
                                        format!("no frames numbered {a} to {b} in this file")
                                    }
                                    None => "no frames in this file".into(),
                                },
                                ..f
                            }
                        } else {
                            f
                        }
                    });
                label(built)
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
                out.push(label(build(
                    source,
                    format!("{}-{k}", seq.id),
                    &seq.landmarks,
                    chunk,
                )));
                k += 1;
            }
            out
        }
        None => vec![label(build(source, seq.id, &seq.landmarks, seq.frames))],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(n: i64) -> Sequence {
        let mut s = Sequence::new("v".into(), vec!["a".to_owned()].into());
        s.frames = (0..n)
            .map(|i| SeqFrame {
                number: i,
                points: vec![Some(Point::new(i as f64, 0.0))],
                loc: Loc::Line(i as usize + 2),
                error: None,
            })
            .collect();
        s
    }

    /// Two individuals of one video, as DeepLabCut's multi-animal files give them.
    fn pair(n: i64) -> Vec<Sequence> {
        ["f1", "f2"]
            .into_iter()
            .map(|who| {
                let mut s = seq(n);
                s.id = format!("v:{who}");
                s.part = Some(who.into());
                s.scorer = Some("DLC_r50".into());
                s
            })
            .collect()
    }

    fn table(text: &str) -> StrikeTable {
        StrikeTable::parse(&SourceFile::streamed("t.csv"), text).unwrap()
    }

    fn ids(s: &Strikes) -> Vec<String> {
        s.iter()
            .map(|s| match s {
                Ok(s) => s.strike.id.clone(),
                Err(e) => format!("error: {e}"),
            })
            .collect()
    }

    #[test]
    fn strike_tables_keep_individuals_apart() {
        let src = SourceFile::streamed("dir/v.csv");
        let t = table("strike,first_frame,last_frame\nopen,0,2\nclose,3,4\n");
        let cut = split_all(&src, pair(5), Some(&t), None);
        assert_eq!(
            ids(&cut.strikes),
            ["open:f1", "close:f1", "open:f2", "close:f2"]
        );
        let s = cut.strikes[2].as_ref().unwrap();
        assert_eq!(s.individual.as_deref(), Some("f2"));
        assert_eq!(s.scorer.as_deref(), Some("DLC_r50"));
        // An `individual` column gives a row to one individual only.
        let t = table("strike,first_frame,last_frame,individual\nopen,0,2,f2\nclose,3,4,\n");
        let cut = split_all(&src, pair(5), Some(&t), None);
        assert_eq!(ids(&cut.strikes), ["close:f1", "open:f2", "close:f2"]);
    }

    #[test]
    fn file_level_errors_are_reported_once() {
        let src = SourceFile::streamed("dir/v.csv");
        let t = table("file,strike,first_frame,last_frame\nw.csv,open,0,2\n");
        let cut = split_all(&src, pair(5), Some(&t), None);
        assert_eq!(cut.strikes.len(), 1);
        let e = cut.strikes[0].as_ref().unwrap_err();
        assert_eq!(e.specimen, None);
        assert_eq!(
            e.to_string(),
            "dir/v.csv: no row of the strike table applies to this file"
        );
        // A row without frames concerns every individual of the video: once.
        let t = table("strike,first_frame,last_frame\nopen,0,2\nlate,7,8\n");
        let cut = split_all(&src, pair(5), Some(&t), None);
        assert_eq!(
            ids(&cut.strikes),
            [
                "open:f1",
                "error: dir/v.csv: specimen `late`: no frames numbered 7 to 8 in this file (the same for `f1`, `f2`)",
                "open:f2"
            ]
        );
    }

    #[test]
    fn labelled_images_are_sorted_with_a_note_and_videos_are_not() {
        let src = SourceFile::streamed("v.csv");
        let mut s = seq(4);
        s.frames.swap(1, 3); // frames 0, 3, 2, 1
        let mut video = s.clone();
        s.labelled = true;
        let cut = split_all(&src, vec![s], None, None);
        assert_eq!(
            cut.strikes[0].as_ref().unwrap().strike.frames(),
            [0, 1, 2, 3]
        );
        assert_eq!(
            cut.notes,
            [
                "labelled images sorted by frame: frame 2 (line 4) came after frame 3 in the file (labelled data is a set of images, not a video)"
            ]
        );
        video.labelled = false;
        let cut = split_all(&src, vec![video], None, None);
        let e = cut.strikes[0].as_ref().unwrap_err().to_string();
        assert!(e.contains("frame 2 follows frame 3"), "{e}");
        assert!(cut.notes.is_empty());
    }

    #[test]
    fn cuts_by_count_and_by_table() {
        let src = SourceFile::streamed("dir/v.csv");
        let s = split_all(&src, vec![seq(5)], None, Some(2)).strikes;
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
        let s = split_all(&src, vec![seq(5)], Some(&table), None).strikes;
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

    #[test]
    fn a_table_without_frames_gives_values_by_strike_name() {
        let t = table(
            "strike,Species,scale,lake\ns1,Lepomis gibbosus,20,\n\ns2,Lepomis macrochirus,,Erie\nv,Lp,,\n",
        );
        assert!(!t.cuts());
        assert_eq!(t.groups(), ["species", "lake"]);
        let v = t.values("a.tps", "s1").unwrap();
        assert_eq!(v.scale, Some(20.0));
        assert_eq!(
            v.groups,
            [("species".to_owned(), "Lepomis gibbosus".to_owned())]
        );
        assert_eq!(t.values("a.tps", "s2").unwrap().groups.len(), 2);
        // `<video>:<individual>` takes the video's row.
        assert_eq!(t.values("a.csv", "v:f1").unwrap().groups[0].1, "Lp");
        assert_eq!(t.values("a.tps", "s3"), None);
        let bad = StrikeTable::parse(
            &SourceFile::streamed("t.csv"),
            "strike,scale\ns1,20\ns2,-3\n",
        )
        .unwrap_err();
        assert_eq!(bad.loc, Loc::Line(3));
        assert!(bad.message.contains("strike `s2`: `scale`"), "{bad}");
        let only = StrikeTable::parse(&SourceFile::streamed("t.csv"), "strike,first_frame\n");
        assert!(only.unwrap_err().message.contains("needs the column"));
    }
}
