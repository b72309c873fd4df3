//! tpsDig `.tps` landmark files: `LM=` blocks with `IMAGE=`, `ID=`, `SCALE=`; `CURVES`/`POINTS`
//! and `COMMENT` skipped; keys case-insensitive; any line ending. Negative coordinates are
//! ordinary coordinates (centred or aligned files, y-down images), as in geomorph's
//! `readland.tps`; [`TpsOptions::negative_missing`] reads them as missing instead (its
//! `negNA = TRUE`, for tpsDig's `-1 -1` marker).
//!
//! Landmarks come out keyed by position (`"1"`, `"2"`, ...), the `i`-th point being the
//! mechanism's `i`-th landmark in numbering order (the caller maps them).

use std::ops::Range;
use std::sync::Arc;

use crate::error::Failure;
use crate::set::{At, Loc, RawLandmark, RawSpecimen, SourceFile};

/// One specimen under construction.
struct Block {
    raw: RawSpecimen,
    expected: usize,
    error: Option<Failure>,
}

/// Splits `text` into trimmed lines with their byte ranges, for any line ending.
fn lines(text: &str) -> impl Iterator<Item = (Range<usize>, &str)> {
    let bytes = text.as_bytes();
    let mut start = 0;
    std::iter::from_fn(move || {
        if start >= bytes.len() {
            return None;
        }
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'\n' || b == b'\r')
            .map_or(bytes.len(), |p| start + p);
        let line = &text[start..end];
        let range = start..end;
        start = end + 1;
        if bytes.get(end) == Some(&b'\r') && bytes.get(end + 1) == Some(&b'\n') {
            start += 1;
        }
        Some((range, line))
    })
}

/// How to read a tpsDig file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TpsOptions {
    /// A landmark with a negative coordinate is missing (tpsDig's `-1 -1` marker; geomorph's
    /// `negNA = TRUE`). Off by default: negative values are coordinates.
    pub negative_missing: bool,
}

/// Parses a tpsDig text. `Err` is a file-level failure (no `LM=`, a bad count, no specimen).
pub fn parse(
    source: &Arc<SourceFile>,
    opts: TpsOptions,
) -> Result<Vec<Result<RawSpecimen, Failure>>, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    if text.trim().is_empty() {
        return Err(Failure::fatal(
            source,
            Loc::Unknown,
            "the tpsDig file is empty: no `LM=` block, so no specimen",
        ));
    }
    let mut out = Vec::new();
    let mut block: Option<Block> = None;
    let mut skip = 0usize; // curve points still to skip
    for (range, line) in lines(text) {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let loc = Loc::Span(range.clone());
        if let Some(b) = block
            .as_mut()
            .filter(|b| b.raw.landmarks.len() < b.expected)
        {
            let number = b.raw.landmarks.len() + 1;
            let at = coordinates(line, opts).ok_or_else(|| {
                Failure::new(
                    source,
                    loc.clone(),
                    format!("landmark {number}: expected two numbers `x y`, found `{line}`"),
                )
            });
            let at = match at {
                Ok(at) => at,
                Err(e) => {
                    b.error.get_or_insert(e);
                    None
                }
            };
            b.raw.landmarks.push(RawLandmark {
                key: At::new(number.to_string(), loc),
                at,
            });
            continue;
        }
        if skip > 0 && coordinates(line, opts).is_some() {
            skip -= 1;
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            return Err(Failure::fatal(
                source,
                loc,
                format!("expected a `KEY=value` line, found `{line}`"),
            )
            .with_help("tpsDig files start each specimen with `LM=<number of landmarks>`"));
        };
        let (key, value) = (key.trim().to_ascii_uppercase(), value.trim());
        let count = || {
            value.parse::<usize>().map_err(|_| {
                Failure::fatal(
                    source,
                    loc.clone(),
                    format!("`{key}=` needs a count, found `{value}`"),
                )
            })
        };
        match key.as_str() {
            "LM" | "LM3" => {
                out.extend(block.take().map(finish));
                let expected = count()?;
                block = Some(Block {
                    raw: RawSpecimen {
                        id: (out.len() + 1).to_string(),
                        loc,
                        ..RawSpecimen::default()
                    },
                    expected,
                    error: None,
                });
                skip = 0;
            }
            "POINTS" => skip = count()?,
            "CURVES" | "COMMENT" | "VARIABLES" => {}
            _ => {
                let Some(b) = block.as_mut() else {
                    return Err(Failure::fatal(
                        source,
                        loc,
                        format!("`{key}=` before the first `LM=` line"),
                    ));
                };
                match key.as_str() {
                    "ID" => b.raw.id = value.to_owned(),
                    "IMAGE" => b.raw.image = Some(value.to_owned()),
                    "SCALE" => match value.parse::<f64>() {
                        Ok(s) if s.is_finite() && s > 0.0 => b.raw.scale = Some(s),
                        _ => {
                            b.error.get_or_insert(Failure::new(
                                source,
                                loc,
                                format!("`SCALE=` must be a positive number, found `{value}`"),
                            ));
                        }
                    },
                    _ => {} // other tpsDig keys carry nothing we use
                }
            }
        }
    }
    if let Some(b) = block.as_mut() {
        let (n, expected) = (b.raw.landmarks.len(), b.expected);
        if n < expected {
            b.error.get_or_insert(Failure::new(
                source,
                b.raw.loc.clone(),
                format!("`LM={expected}` but the file ends after {n} landmarks"),
            ));
        }
    }
    out.extend(block.map(finish));
    Ok(out)
}

/// `x y` (a third coordinate of `LM3` files is ignored); `None` inside means missing (a
/// negative coordinate, only under [`TpsOptions::negative_missing`]).
fn coordinates(line: &str, opts: TpsOptions) -> Option<Option<[f64; 2]>> {
    let parts: Vec<&str> = line.split_whitespace().take(4).collect();
    if !(2..=3).contains(&parts.len()) {
        return None;
    }
    let nums = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<f64>>>()?;
    let missing = opts.negative_missing && (nums[0] < 0.0 || nums[1] < 0.0);
    Some((!missing).then_some([nums[0], nums[1]]))
}

/// Applies the scale and turns a block into a specimen or its first error.
fn finish(b: Block) -> Result<RawSpecimen, Failure> {
    let mut raw = b.raw;
    if let Some(e) = b.error {
        return Err(e.for_specimen(raw.id));
    }
    if let Some(s) = raw.scale {
        for l in &mut raw.landmarks {
            if let Some([x, y]) = l.at.as_mut() {
                *x *= s;
                *y *= s;
            }
        }
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str) -> Vec<Result<RawSpecimen, Failure>> {
        parse_with(text, TpsOptions::default())
    }

    fn parse_with(text: &str, opts: TpsOptions) -> Vec<Result<RawSpecimen, Failure>> {
        parse(&SourceFile::with_text("t.tps", text), opts).unwrap()
    }

    #[test]
    fn negative_coordinates_are_data_unless_asked() {
        let text = "LM=3\n-1 -1\n-12.5 3\n4 -0.25\n";
        let s = parse_text(text);
        let a = s[0].as_ref().unwrap();
        let at: Vec<_> = a.landmarks.iter().map(|l| l.at).collect();
        assert_eq!(
            at,
            [Some([-1.0, -1.0]), Some([-12.5, 3.0]), Some([4.0, -0.25])]
        );
        let s = parse_with(
            text,
            TpsOptions {
                negative_missing: true,
            },
        );
        let a = s[0].as_ref().unwrap();
        assert!(a.landmarks.iter().all(|l| l.at.is_none()));
    }

    #[test]
    fn empty_file_is_an_error() {
        for text in ["", "\n  \r\n"] {
            let e =
                parse(&SourceFile::with_text("t.tps", text), TpsOptions::default()).unwrap_err();
            assert!(e.message.contains("empty"), "{}", e.message);
        }
    }

    #[test]
    fn reads_blocks_with_scale_and_missing() {
        let s = parse_with(
            "lm=3\r\n1 2\r\n-1 -1\r\n\t3   4\r\nIMAGE=a.jpg\r\nID=fish1\r\nSCALE=0.5\r\nLM=1\r1 1\r",
            TpsOptions {
                negative_missing: true,
            },
        );
        let a = s[0].as_ref().unwrap();
        assert_eq!(a.id, "fish1");
        assert_eq!(a.image.as_deref(), Some("a.jpg"));
        assert_eq!(a.landmarks[0].at, Some([0.5, 1.0]));
        assert_eq!(a.landmarks[1].at, None);
        assert_eq!(a.landmarks[2].at, Some([1.5, 2.0]));
        assert_eq!(s[1].as_ref().unwrap().id, "2");
    }

    #[test]
    fn skips_curves_and_comments() {
        let s = parse_text("LM=1\n1 1\nCURVES=1\nPOINTS=2\n5 5\n6 6\nCOMMENT=x = y\nID=a\n");
        let a = s[0].as_ref().unwrap();
        assert_eq!(a.id, "a");
        assert_eq!(a.landmarks.len(), 1);
    }

    #[test]
    fn short_block_is_an_error() {
        let s = parse_text("LM=3\n1 1\n");
        assert!(s[0].is_err());
        assert!(
            parse(
                &SourceFile::with_text("t.tps", "hello\n"),
                TpsOptions::default()
            )
            .is_err()
        );
    }
}
