//! tpsDig `.tps` landmark files (Rohlf 2015, *The tps series of software*, Hystrix 26:9–12):
//! `LM=` (or `LM3=`) blocks with `IMAGE=`, `ID=`, `SCALE=`; `CURVES`/`POINTS` and `COMMENT`
//! skipped; keys case-insensitive; any line ending (LF, CRLF, CR, CR CR LF); a UTF-8
//! byte-order mark ignored.
//!
//! Read as geomorph's `readland.tps` reads them, with these rules (each a documented choice):
//! - **Specimen names** ([`SpecimenNames`], geomorph's `specID`): the `ID=` value by default,
//!   else the `IMAGE=` file stem, else `#<record>`; or every record by its image, or by its
//!   record number. A generated name never equals a name the file gives.
//! - **Repeated names are replicates.** Within one file a name given again is another
//!   digitization of the same specimen (replicate sessions, concatenated sessions, several
//!   digitizers): every record of a repeated name gets a [`RawSpecimen::replicate`] number,
//!   `1`, `2`, … in file order. No record is refused for its name.
//! - **Missing landmarks**: `NA`, `nan`, `NaN` (any case; geomorph's missing marker) in place
//!   of a coordinate mark the landmark missing. Negative coordinates are ordinary coordinates
//!   (centred or aligned files, y-down images), as in `readland.tps`;
//!   [`TpsOptions::negative_missing`] reads them as missing instead (its `negNA = TRUE`, for
//!   tpsDig's `-1 -1` marker).
//! - **Scale**: `SCALE=` multiplies a record's coordinates. Where only some records carry it,
//!   geomorph leaves the whole file unscaled with a warning; here the unscaled records are
//!   refused (mixing mm and pixels in one set would be silent), unless
//!   [`TpsOptions::ignore_scale`] asks for every record in its original units.
//! - **Before the first record**, lines that are not tpsDig (`#` comments, as R packages
//!   write) are skipped and counted in [`Parsed::notes`].
//!
//! Landmarks come out keyed by position (`"1"`, `"2"`, ...), the `i`-th point being the
//! mechanism's `i`-th landmark in numbering order (the caller maps them).

use std::ops::Range;
use std::sync::Arc;

use crate::error::Failure;
use crate::group_columns::REPLICATE;
use crate::set::{At, Loc, RawLandmark, RawSpecimen, SourceFile};

/// One specimen under construction.
struct Block {
    raw: RawSpecimen,
    /// The `ID=` value, when the record has one.
    id: Option<String>,
    /// 1-based position of the record in the file.
    record: usize,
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
    /// What names a specimen (geomorph's `specID`).
    pub names: SpecimenNames,
    /// Ignore every `SCALE=`: all records in their original units (what geomorph does when
    /// only some records are scaled). Off by default: a file whose records are scaled only in
    /// part has its unscaled records refused.
    pub ignore_scale: bool,
}

/// What names a tpsDig record's specimen: geomorph `readland.tps`'s `specID`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SpecimenNames {
    /// The `ID=` value, else the `IMAGE=` file stem, else `#<record>` (`specID = "ID"`).
    #[default]
    Id,
    /// The `IMAGE=` file stem, else `#<record>` (`specID = "imageID"`).
    Image,
    /// `#<record>`, the record's 1-based position in the file (`specID = "None"`).
    Record,
}

impl SpecimenNames {
    /// The option's values as the command line writes them (`id`, `image`, `record`).
    pub const VALUES: [(&'static str, Self); 3] = [
        ("id", Self::Id),
        ("image", Self::Image),
        ("record", Self::Record),
    ];

    /// The value written `name` (`id`, `image` or `record`).
    ///
    /// ```
    /// use formats::tps::SpecimenNames;
    /// assert_eq!(SpecimenNames::parse("image"), Some(SpecimenNames::Image));
    /// assert_eq!(SpecimenNames::parse("specimen"), None);
    /// ```
    pub fn parse(name: &str) -> Option<Self> {
        Self::VALUES
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, v)| *v)
    }
}

/// A parsed tpsDig file: its records in file order, and what the reading decided.
#[derive(Debug)]
pub struct Parsed {
    /// One entry per `LM=` record: the specimen, or why it cannot be read.
    pub records: Vec<Result<RawSpecimen, Failure>>,
    /// What a user should know about how the file was read (lines skipped, names repeated,
    /// scale applied in part), one sentence each.
    pub notes: Vec<String>,
    /// The grouping columns every record carries: [`IMAGE`] when some record names its
    /// image, and [`REPLICATE`] when some name repeats (so that every output row says which
    /// photograph and which digitization it is, as a landmark CSV's columns would).
    pub group_columns: Vec<String>,
}

/// Parses a tpsDig text. `Err` is a file-level failure (no `LM=`, a bad count, no specimen).
pub fn parse(source: &Arc<SourceFile>, opts: TpsOptions) -> Result<Parsed, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let bom = source.text.as_deref().unwrap_or("").len() - text.len();
    if text.trim().is_empty() {
        return Err(Failure::fatal(
            source,
            Loc::Unknown,
            "the tpsDig file is empty: no `LM=` block, so no specimen",
        ));
    }
    let mut out: Vec<Block> = Vec::new();
    let mut block: Option<Block> = None;
    let mut skip = 0usize; // curve points still to skip
    let mut preamble = 0usize; // non-tpsDig lines before the first record
    for (range, line) in lines(text) {
        let range = range.start + bom..range.end + bom;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let loc = Loc::Span(range.clone());
        if block.is_none() && out.is_empty() && line.starts_with('#') {
            preamble += 1;
            continue;
        }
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
                key: At::new(Arc::from(number.to_string()), loc),
                at,
            });
            continue;
        }
        if skip > 0 && coordinates(line, opts).is_some() {
            skip -= 1;
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            let help = if coordinates(line, opts).is_some() {
                "this looks like one more landmark than its record's `LM=` count"
            } else {
                "tpsDig files start each specimen with `LM=<number of landmarks>`"
            };
            return Err(Failure::fatal(
                source,
                loc,
                format!("expected a `KEY=value` line, found `{line}`"),
            )
            .with_help(help));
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
                out.extend(block.take());
                let expected = count()?;
                block = Some(Block {
                    raw: RawSpecimen {
                        loc,
                        ..RawSpecimen::default()
                    },
                    id: None,
                    record: out.len() + 1,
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
                    "ID" => b.id = Some(value.to_owned()),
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
    out.extend(block);
    let mut notes = Vec::new();
    if preamble > 0 {
        notes.push(format!(
            "{preamble} line{} before the first `LM=` record skipped (`#` comments)",
            if preamble == 1 { "" } else { "s" }
        ));
    }
    name_records(&mut out, opts.names, &mut notes);
    if !opts.negative_missing {
        notes.extend(missing_marker_note(&out));
    }
    let group_columns = record_columns(out.iter_mut().map(|b| &mut b.raw).collect());
    let scaled = out.iter().filter(|b| b.raw.scale.is_some()).count();
    let partial = !opts.ignore_scale && scaled > 0 && scaled < out.len();
    if opts.ignore_scale && scaled > 0 {
        notes.push(format!(
            "`SCALE=` of {scaled} record{} ignored: every record in its original units",
            if scaled == 1 { "" } else { "s" }
        ));
    } else if partial {
        notes.push(format!(
            "only {scaled} of {} records have `SCALE=`: the {} without it are refused",
            out.len(),
            out.len() - scaled
        ));
    }
    let records = out
        .into_iter()
        .map(|mut b| {
            if opts.ignore_scale {
                b.raw.scale = None;
            } else if partial && b.raw.scale.is_none() {
                let f = Failure::new(
                    source,
                    b.raw.loc.clone(),
                    format!(
                        "this record has no `SCALE=` where {scaled} others have one: its coordinates would stay in pixels beside scaled ones"
                    ),
                )
                .with_help("add its `SCALE=`, or read the whole file unscaled with `--ignore-scale`");
                b.error.get_or_insert(f);
            }
            finish(b)
        })
        .collect();
    Ok(Parsed {
        records,
        notes,
        group_columns,
    })
}

/// The grouping column that carries each record's `IMAGE=` value into the outputs.
pub const IMAGE: &str = "image";

/// Passes each specimen's image and replicate on as grouping columns, so that every output
/// row says which photograph and which digitization it is (as a landmark CSV's columns
/// would): appends their values to each specimen's groups and returns the columns' names
/// ([`IMAGE`] when some specimen names its image, [`REPLICATE`] when some has a replicate).
pub fn record_columns(mut specimens: Vec<&mut RawSpecimen>) -> Vec<String> {
    let imaged = specimens.iter().any(|r| r.image.is_some());
    let replicated = specimens.iter().any(|r| r.replicate.is_some());
    for r in &mut specimens {
        if imaged {
            r.groups.push(r.image.clone().unwrap_or_default());
        }
        if replicated {
            r.groups.push(r.replicate.clone().unwrap_or_default());
        }
    }
    [(imaged, IMAGE), (replicated, REPLICATE)]
        .into_iter()
        .filter(|(on, _)| *on)
        .map(|(_, name)| name.to_owned())
        .collect()
}

/// Names every record by `names` and numbers the records of a repeated name as replicates.
fn name_records(blocks: &mut [Block], names: SpecimenNames, notes: &mut Vec<String>) {
    let given = |b: &Block| -> Option<String> {
        let image = || {
            b.raw
                .image
                .as_deref()
                .map(image_stem)
                .filter(|s| !s.is_empty())
        };
        match names {
            SpecimenNames::Id => {
                b.id.clone()
                    .filter(|id| !id.is_empty())
                    .or_else(|| image().map(str::to_owned))
            }
            SpecimenNames::Image => image().map(str::to_owned),
            SpecimenNames::Record => None,
        }
    };
    let named: Vec<Option<String>> = blocks.iter().map(given).collect();
    let taken: std::collections::HashSet<&str> =
        named.iter().flatten().map(String::as_str).collect();
    let generated: Vec<String> = blocks
        .iter()
        .zip(&named)
        .filter(|(_, n)| n.is_none())
        .map(|(b, _)| record_name(b.record, &taken))
        .collect();
    let mut generated = generated.into_iter();
    for (b, n) in blocks.iter_mut().zip(named) {
        b.raw.id = match n {
            Some(n) => n,
            None => generated.next().unwrap_or_default(),
        };
    }
    let mut counts: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for b in blocks.iter() {
        *counts.entry(b.raw.id.as_str()).or_default() += 1;
    }
    let repeated = counts.values().filter(|&&c| c > 1).count();
    let records: usize = counts.values().filter(|&&c| c > 1).sum();
    let mut counts: std::collections::HashMap<String, (usize, usize)> = counts
        .into_iter()
        .filter(|&(_, c)| c > 1)
        .map(|(id, c)| (id.to_owned(), (0, c)))
        .collect();
    for b in blocks.iter_mut() {
        if let Some((k, _)) = counts.get_mut(&b.raw.id) {
            *k += 1;
            b.raw.replicate = Some(k.to_string());
        }
    }
    if repeated > 0 {
        notes.push(format!(
            "{repeated} specimen name{} given more than once ({records} records): read as replicate digitizations, numbered in file order",
            if repeated == 1 { " is" } else { "s are" }
        ));
    }
}

/// A note on landmarks at exactly (-1, -1), tpsDig's missing marker, read as data: which
/// specimens and landmarks (the first five), and the option that reads them as missing.
fn missing_marker_note(blocks: &[Block]) -> Option<String> {
    let at: Vec<String> = blocks
        .iter()
        .flat_map(|b| {
            b.raw
                .landmarks
                .iter()
                .filter(|l| l.at == Some([-1.0, -1.0]))
                .map(move |l| format!("specimen `{}` landmark {}", b.raw.id, l.key.value))
        })
        .collect();
    let first = at.first()?;
    let shown = if at.len() == 1 {
        first.clone()
    } else {
        let more = at.len().saturating_sub(5);
        let list = at.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
        if more > 0 {
            format!("{list} and {more} more")
        } else {
            list
        }
    };
    Some(format!(
        "{} landmark{} at exactly (-1, -1), tpsDig's missing marker, read as coordinates ({shown}); `--negative-missing` reads them as missing",
        at.len(),
        if at.len() == 1 { "" } else { "s" }
    ))
}

/// `#<record>`, or a longer form where the file itself gives that name.
fn record_name(record: usize, taken: &std::collections::HashSet<&str>) -> String {
    let short = format!("#{record}");
    if taken.contains(short.as_str()) {
        format!("#{record} (record {record})")
    } else {
        short
    }
}

/// An image path's file name without its extension (`C:\\films\\bass_0001.jpg` → `bass_0001`).
pub fn image_stem(image: &str) -> &str {
    let name = image.rsplit(['/', '\\']).next().unwrap_or(image);
    name.rsplit_once('.').map_or(name, |(stem, _)| stem)
}

/// `x y` (a third coordinate of `LM3` files is ignored); `None` inside means missing (`NA`
/// or `nan` for a coordinate, or a negative coordinate under
/// [`TpsOptions::negative_missing`]).
fn coordinates(line: &str, opts: TpsOptions) -> Option<Option<[f64; 2]>> {
    let parts: Vec<&str> = line.split_whitespace().take(4).collect();
    if !(2..=3).contains(&parts.len()) {
        return None;
    }
    let mut nums = [0.0; 3];
    let mut missing = false;
    for (n, p) in nums.iter_mut().zip(&parts) {
        if p.eq_ignore_ascii_case("na") || p.eq_ignore_ascii_case("nan") {
            missing = true;
            continue;
        }
        *n = p.parse::<f64>().ok().filter(|v| v.is_finite())?;
    }
    missing |= opts.negative_missing && (nums[0] < 0.0 || nums[1] < 0.0);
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
        parse(&SourceFile::with_text("t.tps", text), opts)
            .unwrap()
            .records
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
                ..TpsOptions::default()
            },
        );
        let a = s[0].as_ref().unwrap();
        assert!(a.landmarks.iter().all(|l| l.at.is_none()));
    }

    #[test]
    fn the_missing_marker_read_as_data_is_noted_with_specimen_and_landmark() {
        let text = "LM=2\n-1 -1\n3 4\nID=a\nLM=2\n1 1\n-1 -1\nID=b\n";
        let parsed = parse(&SourceFile::with_text("t.tps", text), TpsOptions::default()).unwrap();
        assert_eq!(
            parsed.notes,
            [
                "2 landmarks at exactly (-1, -1), tpsDig's missing marker, read as coordinates (specimen `a` landmark 1, specimen `b` landmark 2); `--negative-missing` reads them as missing"
            ]
        );
        let opts = TpsOptions {
            negative_missing: true,
            ..TpsOptions::default()
        };
        let parsed = parse(&SourceFile::with_text("t.tps", text), opts).unwrap();
        assert!(parsed.notes.is_empty());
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
            "lm=3\r\n1 2\r\n-1 -1\r\n\t3   4\r\nIMAGE=a.jpg\r\nID=fish1\r\nSCALE=0.5\r\nLM=1\r1 1\rSCALE=2\r",
            TpsOptions {
                negative_missing: true,
                ..TpsOptions::default()
            },
        );
        let a = s[0].as_ref().unwrap();
        assert_eq!(a.id, "fish1");
        assert_eq!(a.image.as_deref(), Some("a.jpg"));
        assert_eq!(a.landmarks[0].at, Some([0.5, 1.0]));
        assert_eq!(a.landmarks[1].at, None);
        assert_eq!(a.landmarks[2].at, Some([1.5, 2.0]));
        let b = s[1].as_ref().unwrap();
        assert_eq!((b.id.as_str(), b.landmarks[0].at), ("#2", Some([2.0, 2.0])));
    }

    fn ids(records: &[Result<RawSpecimen, Failure>]) -> Vec<(String, Option<String>)> {
        records
            .iter()
            .map(|r| {
                let r = r.as_ref().unwrap();
                (r.id.clone(), r.replicate.clone())
            })
            .collect()
    }

    fn pair(id: &str, replicate: Option<&str>) -> (String, Option<String>) {
        (id.to_owned(), replicate.map(str::to_owned))
    }

    #[test]
    fn a_repeated_id_is_a_replicate_never_a_refusal() {
        // Two sessions concatenated, IDs restarting: every record is read.
        let text = "LM=1\n1 1\nID=a\nLM=1\n2 2\nID=b\nLM=1\n3 3\nID=a\nLM=1\n4 4\nID=c\n";
        let parsed = parse(&SourceFile::with_text("t.tps", text), TpsOptions::default()).unwrap();
        assert_eq!(
            ids(&parsed.records),
            [
                pair("a", Some("1")),
                pair("b", None),
                pair("a", Some("2")),
                pair("c", None)
            ]
        );
        assert!(parsed.notes[0].contains("1 specimen name is given more than once (2 records)"));
    }

    #[test]
    fn generated_names_never_equal_a_given_one() {
        // The second record has no ID=; `#2` is taken by the third's.
        let text =
            "LM=1\n1 1\nID=#1\nLM=1\n2 2\nLM=1\n3 3\nID=#2\nLM=1\n4 4\nIMAGE=dir/fish.9.jpg\n";
        let s = parse_text(text);
        assert_eq!(
            ids(&s),
            [
                pair("#1", None),
                pair("#2 (record 2)", None),
                pair("#2", None),
                pair("fish.9", None)
            ]
        );
    }

    #[test]
    fn names_by_image_or_record_as_geomorph_spec_id() {
        let text =
            "LM=1\n1 1\nIMAGE=x/p1.jpg\nID=7\nLM=1\n2 2\nIMAGE=p1.JPG\nID=8\nLM=1\n3 3\nID=9\n";
        let by = |names| {
            ids(&parse_with(
                text,
                TpsOptions {
                    names,
                    ..TpsOptions::default()
                },
            ))
        };
        assert_eq!(
            by(SpecimenNames::Id),
            [pair("7", None), pair("8", None), pair("9", None)]
        );
        assert_eq!(
            by(SpecimenNames::Image),
            [
                pair("p1", Some("1")),
                pair("p1", Some("2")),
                pair("#3", None)
            ]
        );
        assert_eq!(
            by(SpecimenNames::Record),
            [pair("#1", None), pair("#2", None), pair("#3", None)]
        );
    }

    #[test]
    fn na_and_nan_mark_missing_landmarks() {
        let s = parse_text("LM=4\nNA NA\nnan nan\n1 NaN\n5 6\nID=t\n");
        let at: Vec<_> = s[0]
            .as_ref()
            .unwrap()
            .landmarks
            .iter()
            .map(|l| l.at)
            .collect();
        assert_eq!(at, [None, None, None, Some([5.0, 6.0])]);
        // Anything else that is not a number is still an error naming the landmark.
        let s = parse_text("LM=1\nN/A 3\nID=t\n");
        let e = s[0].as_ref().unwrap_err();
        assert!(
            e.message.contains("landmark 1: expected two numbers"),
            "{}",
            e.message
        );
    }

    #[test]
    fn partial_scale_refuses_the_unscaled_records_or_ignores_all_on_request() {
        let text = "LM=1\n10 10\nID=a\nSCALE=0.1\nLM=1\n10 10\nID=b\n";
        let parsed = parse(&SourceFile::with_text("t.tps", text), TpsOptions::default()).unwrap();
        assert_eq!(
            parsed.records[0].as_ref().unwrap().landmarks[0].at,
            Some([1.0, 1.0])
        );
        let e = parsed.records[1].as_ref().unwrap_err();
        assert_eq!(e.specimen.as_deref(), Some("b"));
        assert!(e.message.contains("no `SCALE=`"), "{}", e.message);
        assert!(parsed.notes[0].contains("only 1 of 2 records have `SCALE=`"));
        let opts = TpsOptions {
            ignore_scale: true,
            ..TpsOptions::default()
        };
        let parsed = parse(&SourceFile::with_text("t.tps", text), opts).unwrap();
        for r in &parsed.records {
            let r = r.as_ref().unwrap();
            assert_eq!((r.landmarks[0].at, r.scale), (Some([10.0, 10.0]), None));
        }
        assert!(parsed.notes[0].contains("ignored"));
    }

    #[test]
    fn comments_and_a_byte_order_mark_before_the_first_record_are_skipped() {
        let text = "\u{feff}# written by an R package\n# second line\nLM=1\n1 2\nID=a\nLM=1\nx y\n";
        let src = SourceFile::with_text("t.tps", text);
        let parsed = parse(&src, TpsOptions::default()).unwrap();
        assert_eq!(
            parsed.records[0].as_ref().unwrap().landmarks[0].at,
            Some([1.0, 2.0])
        );
        assert!(parsed.notes[0].starts_with("2 lines before the first"));
        // Positions still point into the file as written (the mark counted).
        let e = parsed.records[1].as_ref().unwrap_err();
        assert_eq!(e.line_col(), Some((7, Some(1))), "{e}");
        // A `#` line after the first record is not a comment.
        assert!(
            parse(
                &SourceFile::with_text("t.tps", "LM=1\n1 1\n# x\n"),
                TpsOptions::default()
            )
            .is_err()
        );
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
