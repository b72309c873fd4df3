//! The tidy frame CSV: header `strike,frame,landmark,x,y` (any column order; `specimen` is
//! accepted for `strike`), one row per landmark per frame, a strike's rows consecutive, its
//! frames in any order (sorted by number); an empty `x` or `y`, or a landmark without a row
//! in a frame, is missing in that frame.

use std::collections::HashSet;
use std::sync::Arc;

use csv::{ByteRecord, ReaderBuilder};
use linkage_core::geometry::Point;

use super::split::{SeqFrame, build};
use super::{ReadStrike, Strikes};
use crate::error::{Failure, suggest};
use crate::set::{Loc, SourceFile};

/// Columns, in the order the reader keeps them.
const COLUMNS: [&str; 5] = ["strike", "frame", "landmark", "x", "y"];

/// One strike's rows being gathered.
struct Gather {
    id: String,
    landmarks: Vec<String>,
    /// Where to look for the next row's landmark first.
    hint: usize,
    /// (frame, landmark index, point, line).
    rows: Vec<(i64, usize, Option<Point>, usize)>,
    error: Option<Failure>,
}

/// Reads a tidy frame CSV. `Err` is a file-level failure (header, not UTF-8, unreadable).
pub fn read(source: &Arc<SourceFile>, input: &[u8]) -> Result<Strikes, Failure> {
    let mut reader = ReaderBuilder::new()
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(input);
    let header = reader
        .byte_headers()
        .map_err(|e| Failure::fatal(source, Loc::Line(1), format!("unreadable CSV: {e}")))?
        .clone();
    let mut columns = [usize::MAX; 5];
    for (i, h) in header.iter().enumerate() {
        let name = String::from_utf8_lossy(h).trim().to_ascii_lowercase();
        let name = if name == "specimen" {
            "strike".to_owned()
        } else {
            name
        };
        match COLUMNS.iter().position(|c| *c == name) {
            Some(k) => columns[k] = i,
            None => {
                return Err(Failure::fatal(
                    source,
                    Loc::Line(1),
                    format!("unknown column `{name}`"),
                )
                .with_help(suggest(&name, "column", &COLUMNS)));
            }
        }
    }
    if let Some(k) = columns.iter().position(|&c| c == usize::MAX) {
        return Err(Failure::fatal(
            source,
            Loc::Line(1),
            format!("missing column `{}`", COLUMNS[k]),
        )
        .with_help("the header must be `strike,frame,landmark,x,y`"));
    }
    let mut out: Strikes = Vec::new();
    let mut seen: HashSet<String> = HashSet::new();
    let mut shared: Option<Arc<[String]>> = None;
    let mut current: Option<Gather> = None;
    let mut record = ByteRecord::new();
    loop {
        let more = reader.read_byte_record(&mut record).map_err(|e| {
            let line = e
                .position()
                .map_or(Loc::Unknown, |p| Loc::Line(p.line() as usize));
            Failure::fatal(source, line, format!("unreadable CSV: {e}"))
        })?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |p| p.line() as usize);
        // Bytes first: only new names and the coordinates need UTF-8 (1.8 million rows).
        let field = |k: usize| trim(record.get(columns[k]).unwrap_or(b""));
        let not_utf8 = || Failure::fatal(source, Loc::Line(line), "CSV is not UTF-8");
        let id = field(0);
        if current.as_ref().is_none_or(|g| g.id.as_bytes() != id) {
            let id = std::str::from_utf8(id).map_err(|_| not_utf8())?;
            let rows = current.as_ref().map_or(0, |g| g.rows.len());
            out.extend(current.take().map(|g| finish(source, g, &mut shared)));
            let mut g = Gather {
                id: id.to_owned(),
                landmarks: Vec::new(),
                rows: Vec::with_capacity(rows),
                hint: 0,
                error: None,
            };
            if id.is_empty() {
                g.error = Some(Failure::new(source, Loc::Line(line), "empty `strike` cell"));
            } else if !seen.insert(id.to_owned()) {
                g.error = Some(Failure::new(
                    source,
                    Loc::Line(line),
                    "this strike's rows appear again after other strikes (a strike's rows must be consecutive)",
                ));
            }
            current = Some(g);
        }
        let g = current.as_mut().expect("set above");
        let at = |m: String| Failure::new(source, Loc::Line(line), m);
        let (frame, key) = (field(1), field(2));
        let Some(number) = whole(frame) else {
            let frame = String::from_utf8_lossy(frame);
            g.error.get_or_insert(at(format!(
                "`frame` must be a whole number, found `{frame}`"
            )));
            continue;
        };
        if key.is_empty() {
            g.error
                .get_or_insert(at(format!("frame {number}: empty `landmark` cell")));
            continue;
        }
        // Rows usually cycle through the landmarks in one order: try the next one first.
        let n = g.landmarks.len();
        let li = match (0..n)
            .map(|k| (g.hint + k) % n)
            .find(|&i| g.landmarks[i].as_bytes() == key)
        {
            Some(i) => i,
            None => {
                let key = std::str::from_utf8(key).map_err(|_| not_utf8())?;
                g.landmarks.push(key.to_owned());
                n
            }
        };
        g.hint = li + 1;
        let (Ok(x), Ok(y)) = (std::str::from_utf8(field(3)), std::str::from_utf8(field(4))) else {
            return Err(not_utf8());
        };
        let point = match parse_xy(x, y) {
            Ok(p) => p,
            Err(m) => {
                let key = &g.landmarks[li];
                g.error
                    .get_or_insert(at(format!("frame {number}, landmark `{key}`: {m}")));
                continue;
            }
        };
        g.rows.push((number, li, point, line));
    }
    out.extend(current.map(|g| finish(source, g, &mut shared)));
    Ok(out)
}

/// `bytes` without leading and trailing ASCII whitespace.
fn trim(bytes: &[u8]) -> &[u8] {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let end = bytes
        .iter()
        .rposition(|b| !b.is_ascii_whitespace())
        .map_or(start, |e| e + 1);
    &bytes[start..end]
}

/// A whole number written in decimal digits with an optional sign.
fn whole(bytes: &[u8]) -> Option<i64> {
    let (negative, digits) = match bytes.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, bytes),
    };
    if digits.is_empty() || digits.len() > 18 {
        return std::str::from_utf8(bytes).ok()?.parse().ok();
    }
    let mut v: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        v = v * 10 + i64::from(d - b'0');
    }
    Some(if negative { -v } else { v })
}

/// Empty cells are missing; anything else must be a finite number.
fn parse_xy(x: &str, y: &str) -> Result<Option<Point>, String> {
    crate::landmark_csv::parse_xy(x, y).map(|p| p.map(|[x, y]| Point::new(x, y)))
}

/// Sorts a strike's rows into frames; the first error wins.
fn finish(
    source: &Arc<SourceFile>,
    mut g: Gather,
    shared: &mut Option<Arc<[String]>>,
) -> Result<ReadStrike, Failure> {
    if let Some(e) = g.error {
        return Err(e.for_specimen(g.id));
    }
    // Strikes of one file usually share their landmarks: share the names too.
    let landmarks = match shared.as_ref() {
        Some(s)
            if s.len() == g.landmarks.len() && s.iter().zip(&g.landmarks).all(|(a, b)| a == b) =>
        {
            Arc::clone(s)
        }
        _ => {
            let names: Arc<[String]> = std::mem::take(&mut g.landmarks).into();
            *shared = Some(Arc::clone(&names));
            names
        }
    };
    g.rows.sort_by_key(|r| r.0);
    let n = landmarks.len();
    let mut frames: Vec<SeqFrame> = Vec::new();
    let mut given = vec![false; n];
    for (number, li, point, line) in g.rows {
        if frames.last().is_none_or(|f| f.number != number) {
            frames.push(SeqFrame {
                number,
                points: vec![None; n],
                loc: Loc::Line(line),
                error: None,
            });
            given.iter_mut().for_each(|g| *g = false);
        }
        let f = frames.last_mut().expect("pushed above");
        // A landmark's second row in the same frame is an error, even when empty.
        if std::mem::replace(&mut given[li], true) {
            return Err(Failure::new(
                source,
                Loc::Line(line),
                format!(
                    "frame {number}: landmark `{}` is given twice",
                    landmarks[li]
                ),
            )
            .for_specimen(g.id));
        }
        f.points[li] = point;
    }
    build(source, g.id, &landmarks, frames)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_text(text: &str) -> Result<Strikes, Failure> {
        read(&SourceFile::streamed("t.csv"), text.as_bytes())
    }

    #[test]
    fn numbers_and_trimming() {
        assert_eq!(whole(b"-12"), Some(-12));
        assert_eq!(whole(b"+3"), Some(3));
        assert_eq!(whole(b"1x"), None);
        assert_eq!(whole(b""), None);
        assert_eq!(whole(b"9223372036854775807"), Some(i64::MAX));
        assert_eq!(whole(b"99999999999999999999"), None);
        assert_eq!(trim(b"  a b \t"), b"a b");
        assert_eq!(trim(b"   "), b"");
    }

    #[test]
    fn groups_strikes_and_frames() {
        let s = read_text(
            "strike,frame,landmark,x,y\na,2,p,1,1\na,1,p,0,0\na,1,q,1,0\nb,0,p,,\nb,0,q,3,4\n",
        )
        .unwrap();
        let a = &s[0].as_ref().unwrap().strike;
        assert_eq!(a.frames(), [1, 2]);
        assert_eq!(a.point(1, 1), None); // q has no row in frame 2
        assert_eq!(a.point(0, 1), Some(Point::new(1.0, 0.0)));
        let b = &s[1].as_ref().unwrap().strike;
        assert_eq!(b.point(0, 0), None);
        assert!(Arc::ptr_eq(a.landmarks(), b.landmarks()));
    }

    #[test]
    fn errors_name_line_strike_frame_and_landmark() {
        let s =
            read_text("frame,strike,landmark,x,y\n1,a,p,1,q\n1,b,p,1,1\n1,b,p,2,2\n1,a,p,0,0\n")
                .unwrap();
        let e = s[0].as_ref().unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.csv:2: specimen `a`: frame 1, landmark `p`: `q` is not a finite number"
        );
        let e = s[1].as_ref().unwrap_err();
        assert!(
            e.to_string()
                .contains("t.csv:4: specimen `b`: frame 1: landmark `p` is given twice"),
            "{e}"
        );
        assert!(
            s[2].as_ref()
                .unwrap_err()
                .to_string()
                .contains("consecutive")
        );
        assert!(read_text("strike,frame,landmrk,x,y\n").is_err());
        assert!(read_text("strike,landmark,x,y\n").is_err());
    }
}
