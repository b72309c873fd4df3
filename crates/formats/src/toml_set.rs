//! The specimen-set TOML format (`docs/specimen-sets.md`), read with spans so that every error
//! points at the offending key or value.

use std::collections::BTreeMap;
use std::sync::Arc;

use linkage_core::mechanism::ParamValue;
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

use crate::error::{Failure, suggest};
use crate::input::{INPUT_KEYS, InputSpec, Scale, ScaleIs, YAxis};
use crate::set::{
    At, FileLandmark, LandmarkMap, Loc, MapEntry, MechanismMap, RawLandmark, RawParam, RawSpecimen,
    SetHeader, SourceFile,
};

/// Top-level keys of a set.
const SET_KEYS: &[&str] = &[
    "mechanism",
    "species",
    "units",
    "source",
    "parameters",
    "linkage",
    "map",
    "input",
    "specimens",
];
/// Top-level keys of a landmark-map file.
const MAP_FILE_KEYS: &[&str] = &["name", "source", "input", "map"];
/// Keys of one `[[specimens]]` entry.
const SPECIMEN_KEYS: &[&str] = &[
    "id",
    "species",
    "replicate",
    "landmarks",
    "parameters",
    "groups",
    "image",
    "tps_scale",
];

/// A parsed set: the header and each specimen (or why it could not be read).
pub type ParsedSet = (SetHeader, Vec<Result<RawSpecimen, Failure>>);

/// Specimens per piece of the split parse.
const PIECE: usize = 512;

/// Parses a specimen-set TOML text. `Err` is a file-level failure (syntax, structure).
///
/// Large sets are split before `[[specimens]]` lines and the pieces parsed in parallel; the
/// whole text is parsed instead whenever a piece is not a plain run of specimens (or does not
/// parse), so results and error spans are those of parsing the whole text.
pub fn parse(source: &Arc<SourceFile>) -> Result<ParsedSet, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    let cuts = piece_starts(text);
    if cuts.len() > 1 {
        if let Some(parsed) = parse_pieces(source, text, &cuts) {
            return parsed;
        }
    }
    let doc = DeTable::parse(text).map_err(|e| syntax(source, &e))?;
    let cx = Cx { source, offset: 0 };
    let mut header = header(&cx, doc.get_ref())?;
    let specimens = match doc.get_ref().get("specimens") {
        None => Vec::new(),
        Some(v) => match v.get_ref() {
            DeValue::Array(items) => specimens(&cx, items, 0),
            other => {
                return Err(Failure::fatal(
                    source,
                    cx.span(v),
                    format!(
                        "`specimens` must be an array of tables (`[[specimens]]`), found {}",
                        other.type_str()
                    ),
                ));
            }
        },
    };
    let specimens = with_groups(&mut header, specimens);
    Ok((header, specimens))
}

/// A specimen as read, with its `[specimens.groups]` (name, value) in the file's order.
type Grouped = (RawSpecimen, Vec<(String, String)>);

/// The specimens with their groups aligned to the set's group columns: every name some
/// specimen's `[specimens.groups]` gives, in order of first appearance (empty where a
/// specimen lacks one); the species of a specimen that names its own marks the set's
/// species as per specimen.
fn with_groups(
    header: &mut SetHeader,
    specimens: Vec<Result<Grouped, Failure>>,
) -> Vec<Result<RawSpecimen, Failure>> {
    let mut names: Vec<String> = Vec::new();
    for (_, groups) in specimens.iter().flatten() {
        for (name, _) in groups {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    header.species_column |= specimens
        .iter()
        .flatten()
        .any(|(raw, _)| raw.species.is_some());
    header.group_columns.extend(names.iter().cloned());
    specimens
        .into_iter()
        .map(|r| {
            r.map(|(mut raw, groups)| {
                raw.groups = names
                    .iter()
                    .map(|n| {
                        groups
                            .iter()
                            .find(|(g, _)| g == n)
                            .map(|(_, v)| v.clone())
                            .unwrap_or_default()
                    })
                    .collect();
                raw
            })
        })
        .collect()
}

pub(crate) fn syntax(source: &Arc<SourceFile>, e: &toml::de::Error) -> Failure {
    let loc = e.span().map_or(Loc::Unknown, Loc::Span);
    Failure::fatal(source, loc, format!("invalid TOML: {}", e.message().trim()))
}

/// Byte offsets where pieces start: 0 (the header), then every [`PIECE`]-th line that is a
/// `[[specimens]]` header.
fn piece_starts(text: &str) -> Vec<usize> {
    let mut cuts = vec![0];
    let mut seen = 0usize;
    let mut at = 0usize;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if t.starts_with("[[specimens]]") {
            if seen % PIECE == 0 {
                cuts.push(at);
            }
            seen += 1;
        }
        at += line.len();
    }
    cuts
}

/// The split parse, or `None` when the whole text must be parsed instead.
fn parse_pieces(
    source: &Arc<SourceFile>,
    text: &str,
    cuts: &[usize],
) -> Option<Result<ParsedSet, Failure>> {
    use rayon::prelude::*;
    let ranges: Vec<(usize, usize)> = cuts
        .iter()
        .zip(cuts.iter().skip(1).chain(std::iter::once(&text.len())))
        .map(|(&a, &b)| (a, b))
        .collect();
    let docs: Vec<Option<Spanned<DeTable<'_>>>> = ranges
        .par_iter()
        .map(|&(a, b)| DeTable::parse(text.get(a..b)?).ok())
        .collect();
    let docs: Vec<Spanned<DeTable<'_>>> = docs.into_iter().collect::<Option<_>>()?;
    let (head, pieces) = docs.split_first()?;
    if head.get_ref().contains_key("specimens") {
        return None;
    }
    let mut items: Vec<(usize, &DeArray<'_>)> = Vec::with_capacity(pieces.len());
    for (doc, &(offset, _)) in pieces.iter().zip(&ranges[1..]) {
        let doc = doc.get_ref();
        match (doc.len(), doc.get("specimens").map(|v| v.get_ref())) {
            (1, Some(DeValue::Array(a))) => items.push((offset, a)),
            _ => return None,
        }
    }
    let mut header = match header(&Cx { source, offset: 0 }, head.get_ref()) {
        Ok(h) => h,
        Err(e) => return Some(Err(e)),
    };
    let mut bases = Vec::with_capacity(items.len());
    let mut n = 0;
    for (_, a) in &items {
        bases.push(n);
        n += a.len();
    }
    let specimens: Vec<Vec<Result<Grouped, Failure>>> = items
        .par_iter()
        .zip(bases)
        .map(|(&(offset, a), base)| specimens(&Cx { source, offset }, a, base))
        .collect();
    let specimens = with_groups(&mut header, specimens.into_iter().flatten().collect());
    Some(Ok((header, specimens)))
}

/// The set's header from the top-level table.
fn header(cx: &Cx<'_>, doc: &DeTable<'_>) -> Result<SetHeader, Failure> {
    let source = cx.source;
    let fatal = |loc: Loc, msg: String| Failure::fatal(source, loc, msg);
    for (key, _) in doc.iter() {
        if !SET_KEYS.contains(&key.get_ref().as_ref()) {
            return Err(
                fatal(cx.span(key), format!("unknown key `{}`", key.get_ref())).with_help(suggest(
                    key.get_ref(),
                    "set key",
                    SET_KEYS,
                )),
            );
        }
    }
    let map = match doc.get("map") {
        Some(v) => Some(Arc::new(map_table(cx, v, None)?)),
        None => None,
    };
    let mechanism = match doc.get("mechanism") {
        Some(v) if map.is_some() => {
            return Err(fatal(
                cx.span(v),
                "a set with a `[map]` runs every mechanism its map names: remove `mechanism`"
                    .into(),
            ));
        }
        None if map.is_some() => At::new(String::new(), Loc::Unknown),
        Some(v) => match v.get_ref() {
            DeValue::String(s) => At::new(s.to_string(), cx.span(v)),
            other => {
                return Err(fatal(
                    cx.span(v),
                    format!("`mechanism` must be a string, found {}", other.type_str()),
                ));
            }
        },
        None => {
            return Err(fatal(Loc::Unknown, "missing `mechanism = \"...\"`".into())
                .with_help("list the registered ids with `jawlink mechanisms`"));
        }
    };
    let mut header = SetHeader::new(Arc::clone(source), mechanism);
    header.map = map;
    header.species = text_field(cx, doc, "species")?;
    header.units = text_field(cx, doc, "units")?;
    header.citation = text_field(cx, doc, "source")?;
    if let Some(v) = doc.get("input") {
        header.input = Some(Arc::new(set_input(cx, v, header.units.as_deref())?));
    }
    if let Some(v) = doc.get("parameters") {
        header.parameters = params(cx, v).map_err(fatalize)?;
    }
    if let Some(v) = doc.get("linkage") {
        let table = table_of(cx, v, "linkage").map_err(fatalize)?;
        let mut decl = BTreeMap::new();
        for (k, v) in table.iter() {
            decl.insert(
                k.get_ref().to_string(),
                param_value(cx, v).map_err(fatalize)?,
            );
        }
        header.linkage = Some(At::new(decl, cx.span(v)));
    }
    Ok(header)
}

/// A set's own `[input]` table: the keys that describe coordinates written in the set
/// (`scale` as a number, `scale_is`, `units`, `y`). Column keys are an error (a set has no
/// columns), and so is a `units` other than the set's own `units`.
fn set_input(
    cx: &Cx<'_>,
    v: &Spanned<DeValue<'_>>,
    set_units: Option<&str>,
) -> Result<InputSpec, Failure> {
    let spec = input_table(cx, v)?;
    let csv_only = |loc: &Loc, key: &str| {
        Failure::fatal(
            cx.source,
            loc.clone(),
            format!("[input] `{key}` names a column: it applies to CSV files, and a specimen set has no columns"),
        )
        .with_help(
            "a set's [input] may hold `scale` (a number), `scale_is`, `units` and `y`; declare a CSV's columns in the map file given with `--map`",
        )
    };
    for (key, at) in [
        ("specimen", &spec.specimen),
        ("species", &spec.species),
        ("replicate", &spec.replicate),
    ] {
        if let Some(at) = at {
            return Err(csv_only(&at.loc, key));
        }
    }
    if let DeValue::Table(t) = v.get_ref() {
        if let Some((key, _)) = t.get_key_value("columns") {
            return Err(csv_only(&cx.span(key), "columns"));
        }
    }
    if let Some(c) = spec.scale_column() {
        let loc = spec.scale.as_ref().map_or(Loc::Unknown, |s| s.loc.clone());
        return Err(Failure::fatal(
            cx.source,
            loc,
            format!("[input] `scale = \"{c}\"` is a column, and a specimen set has none"),
        )
        .with_help("give the scale as a number (`scale = 0.01` with `scale_is`)"));
    }
    if let (Some(u), Some(set)) = (&spec.units, set_units) {
        if u.value != set {
            return Err(Failure::fatal(
                cx.source,
                u.loc.clone(),
                format!(
                    "[input] says `units = \"{}\"` but the set says `units = \"{set}\"`",
                    u.value
                ),
            )
            .with_help("give the unit once: the set's `units` or its [input] `units`"));
        }
    }
    Ok(spec)
}

/// A map file as read: its `[map.<mechanism>]` tables and its `[input]` table, either of
/// which may be absent (not both).
#[derive(Debug, Clone)]
pub struct MapFile {
    /// The landmark map, when the file has `[map.<mechanism>]` tables.
    pub map: Option<LandmarkMap>,
    /// How the lab's files read (`[input]`).
    pub input: Option<InputSpec>,
}

/// Parses a landmark-map file: `name`, `source` and the `[map.<mechanism>]` tables; an error
/// when it has none (use [`parse_map_file`] for a file that may hold only `[input]`).
pub fn parse_map(source: &Arc<SourceFile>) -> Result<LandmarkMap, Failure> {
    let file = parse_map_file(source)?;
    file.map.ok_or_else(|| no_map_tables(source))
}

fn no_map_tables(source: &Arc<SourceFile>) -> Failure {
    Failure::fatal(
        source,
        Loc::Unknown,
        "a landmark map needs `[map.<mechanism>]` tables",
    )
    .with_help(
        "for example `[map.opercular]` then `opercle_hyomandibula = 7`, one line per landmark",
    )
}

/// Parses a map file: `name`, `source`, `[input]` and the `[map.<mechanism>]` tables. A file
/// with neither `[input]` nor a map table is an error.
pub fn parse_map_file(source: &Arc<SourceFile>) -> Result<MapFile, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    let doc = DeTable::parse(text).map_err(|e| syntax(source, &e))?;
    let cx = Cx { source, offset: 0 };
    let doc = doc.get_ref();
    for (key, _) in doc.iter() {
        if !MAP_FILE_KEYS.contains(&key.get_ref().as_ref()) {
            return Err(Failure::fatal(
                source,
                cx.span(key),
                format!("unknown key `{}` in a landmark map", key.get_ref()),
            )
            .with_help(suggest(key.get_ref(), "map key", MAP_FILE_KEYS)));
        }
    }
    let input = match doc.get("input") {
        Some(v) => Some(input_table(&cx, v)?),
        None => None,
    };
    let map = match doc.get("map") {
        Some(tables) => Some(map_table(&cx, tables, text_field(&cx, doc, "name")?)?),
        None if input.is_some() => None,
        None => {
            return Err(no_map_tables(source).with_help(
                "for example `[map.opercular]` then `opercle_hyomandibula = 7`, one line per landmark; or an `[input]` table saying how the files read",
            ));
        }
    };
    Ok(MapFile { map, input })
}

/// The `[input]` table (`crate::input`).
fn input_table(cx: &Cx<'_>, v: &Spanned<DeValue<'_>>) -> Result<InputSpec, Failure> {
    let table = table_of(cx, v, "input").map_err(fatalize)?;
    let mut spec = InputSpec::new(cx.source, cx.span(v));
    let fatal = |loc: Loc, msg: String| Failure::fatal(cx.source, loc, msg);
    let string = |key: &str, v: &Spanned<DeValue<'_>>| -> Result<At<String>, Failure> {
        match v.get_ref() {
            DeValue::String(s) if !s.trim().is_empty() => {
                Ok(At::new(s.trim().to_owned(), cx.span(v)))
            }
            other => Err(fatal(
                cx.span(v),
                format!(
                    "[input] `{key}` must be a non-empty string, found {}",
                    other.type_str()
                ),
            )),
        }
    };
    for (key, value) in table.iter() {
        let k: &str = key.get_ref();
        match k {
            "specimen" => spec.specimen = Some(string(k, value)?),
            "species" => spec.species = Some(string(k, value)?),
            "replicate" => spec.replicate = Some(string(k, value)?),
            "units" => spec.units = Some(string(k, value)?),
            "scale" => {
                let scale = match value.get_ref() {
                    DeValue::String(_) => {
                        let s = string(k, value)?;
                        match s.value.parse::<f64>() {
                            Ok(x) => Scale::Value(x),
                            Err(_) => Scale::Column(s.value),
                        }
                    }
                    other => match as_number(other) {
                        Some(x) => Scale::Value(x),
                        None => {
                            return Err(fatal(
                                cx.span(value),
                                format!(
                                    "[input] `scale` must be a column name or a number, found {}",
                                    other.type_str()
                                ),
                            ));
                        }
                    },
                };
                if let Scale::Value(x) = scale {
                    if !(x.is_finite() && x > 0.0) {
                        return Err(fatal(
                            cx.span(value),
                            format!("[input] `scale` is {x}: a scale must be a positive number"),
                        ));
                    }
                }
                spec.scale = Some(At::new(scale, cx.span(value)));
            }
            "scale_is" => {
                let s = string(k, value)?;
                let how = match s.value.as_str() {
                    "pixels_per_unit" => ScaleIs::PixelsPerUnit,
                    "units_per_pixel" => ScaleIs::UnitsPerPixel,
                    other => {
                        return Err(fatal(
                            s.loc,
                            format!("[input] `scale_is` is `{other}`"),
                        )
                        .with_help(
                            "`pixels_per_unit` (a ruler photographed with the fish: pixels per mm) or `units_per_pixel` (tpsDig's SCALE=)",
                        ));
                    }
                };
                spec.scale_is = Some(At::new(how, s.loc));
            }
            "y" => {
                let s = string(k, value)?;
                let y = match s.value.as_str() {
                    "up" => YAxis::Up,
                    "down" => YAxis::Down,
                    other => {
                        return Err(fatal(s.loc, format!("[input] `y` is `{other}`")).with_help(
                            "`down` for image rows (pixel coordinates from the top of the photo), `up` as tpsDig (the default)",
                        ));
                    }
                };
                spec.y = At::new(y, s.loc);
            }
            "columns" => {
                let columns = table_of(cx, value, "input.columns").map_err(fatalize)?;
                for (param, column) in columns.iter() {
                    let column = string(&format!("columns.{}", param.get_ref()), column)?;
                    if let Some((p, _)) = spec
                        .columns
                        .iter()
                        .find(|(_, c)| c.value.eq_ignore_ascii_case(&column.value))
                    {
                        return Err(fatal(
                            column.loc,
                            format!(
                                "[input.columns] column `{}` is already `{}`",
                                column.value, p.value
                            ),
                        ));
                    }
                    spec.columns
                        .push((At::new(param.get_ref().to_string(), cx.span(param)), column));
                }
            }
            _ => {
                return Err(fatal(cx.span(key), format!("unknown key `{k}` in [input]"))
                    .with_help(suggest(k, "[input] key", INPUT_KEYS)));
            }
        }
    }
    Ok(spec)
}

/// The `map` table: one sub-table per mechanism, each line `mechanism landmark = file
/// landmark` (a number, or the file's own name as a string).
fn map_table(
    cx: &Cx<'_>,
    v: &Spanned<DeValue<'_>>,
    name: Option<String>,
) -> Result<LandmarkMap, Failure> {
    let tables = table_of(cx, v, "map").map_err(fatalize)?;
    let mut mechanisms = Vec::with_capacity(tables.len());
    for (mechanism, table) in tables.iter() {
        let what = format!("map.{}", mechanism.get_ref());
        let table = table_of(cx, table, &what).map_err(fatalize)?;
        let mut entries = Vec::with_capacity(table.len());
        for (landmark, file) in table.iter() {
            let bad = |found: &str| {
                Failure::fatal(
                    cx.source,
                    cx.span(file),
                    format!(
                        "[{what}] `{}`: expected the file's landmark number or its name in quotes, found {found}",
                        landmark.get_ref()
                    ),
                )
            };
            let key = match file.get_ref() {
                DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix())
                    .ok()
                    .and_then(|n| u32::try_from(n).ok())
                    .filter(|&n| n > 0)
                {
                    Some(n) => FileLandmark::Number(n),
                    None => return Err(bad(&format!("`{}` (numbers start at 1)", i.as_str()))),
                },
                DeValue::String(s) if !s.trim().is_empty() => match s.trim().parse::<u32>() {
                    Ok(n) if n > 0 => FileLandmark::Number(n),
                    _ => FileLandmark::Name(s.trim().to_owned()),
                },
                other => return Err(bad(other.type_str())),
            };
            entries.push(MapEntry {
                landmark: At::new(landmark.get_ref().to_string(), cx.span(landmark)),
                file: At::new(key, cx.span(file)),
            });
        }
        mechanisms.push(MechanismMap {
            mechanism: At::new(mechanism.get_ref().to_string(), cx.span(mechanism)),
            entries,
        });
    }
    if mechanisms.is_empty() {
        return Err(Failure::fatal(
            cx.source,
            cx.span(v),
            "the map names no mechanism: add a `[map.<mechanism>]` table",
        ));
    }
    Ok(LandmarkMap {
        source: Arc::clone(cx.source),
        name,
        mechanisms,
    })
}

/// Where a parsed piece sits in the file: its source and the byte offset of the piece.
pub(crate) struct Cx<'a> {
    pub(crate) source: &'a Arc<SourceFile>,
    pub(crate) offset: usize,
}

impl Cx<'_> {
    /// The file location of a spanned value of the piece.
    pub(crate) fn span<T>(&self, s: &Spanned<T>) -> Loc {
        let r = s.span();
        Loc::Span(r.start + self.offset..r.end + self.offset)
    }
}

fn fatalize(mut f: Failure) -> Failure {
    f.severity = crate::error::Severity::Fatal;
    f
}

fn text_field(cx: &Cx<'_>, doc: &DeTable<'_>, key: &str) -> Result<Option<String>, Failure> {
    match doc.get(key) {
        None => Ok(None),
        Some(v) => match v.get_ref() {
            DeValue::String(s) => Ok(Some(s.to_string())),
            other => Err(Failure::fatal(
                cx.source,
                cx.span(v),
                format!("`{key}` must be a string, found {}", other.type_str()),
            )),
        },
    }
}

fn table_of<'a, 'i>(
    cx: &Cx<'_>,
    v: &'a Spanned<DeValue<'i>>,
    what: &str,
) -> Result<&'a DeTable<'i>, Failure> {
    match v.get_ref() {
        DeValue::Table(t) => Ok(t),
        other => Err(Failure::new(
            cx.source,
            cx.span(v),
            format!("`{what}` must be a table, found {}", other.type_str()),
        )),
    }
}

fn specimens(cx: &Cx<'_>, items: &DeArray<'_>, base: usize) -> Vec<Result<Grouped, Failure>> {
    items
        .iter()
        .enumerate()
        .map(|(i, item)| specimen(cx, base + i, item))
        .collect()
}

fn specimen(cx: &Cx<'_>, index: usize, item: &Spanned<DeValue<'_>>) -> Result<Grouped, Failure> {
    let ordinal = format!("#{}", index + 1);
    let table = table_of(cx, item, "specimens").map_err(|f| f.for_specimen(&ordinal))?;
    let id_value = table.get("id").ok_or_else(|| {
        Failure::new(cx.source, cx.span(item), "specimen has no `id`").for_specimen(&ordinal)
    })?;
    let id = match id_value.get_ref() {
        DeValue::String(s) if !s.trim().is_empty() => s.to_string(),
        DeValue::Integer(i) => i.to_string(),
        other => {
            return Err(Failure::new(
                cx.source,
                cx.span(id_value),
                format!(
                    "`id` must be a non-empty string or an integer, found {}",
                    other.type_str()
                ),
            )
            .for_specimen(&ordinal));
        }
    };
    let mut raw = RawSpecimen {
        id: id.clone(),
        loc: cx.span(id_value),
        ..RawSpecimen::default()
    };
    let err = |f: Failure| f.for_specimen(&id);
    let mut groups = Vec::new();
    for (key, value) in table.iter() {
        let k: &str = key.get_ref();
        match k {
            "id" => {}
            "species" => match value.get_ref() {
                DeValue::String(s) if !s.trim().is_empty() => {
                    raw.species = Some(s.trim().to_owned());
                }
                other => {
                    return Err(err(Failure::new(
                        cx.source,
                        cx.span(value),
                        format!(
                            "`species` must be a non-empty string, found {}",
                            other.type_str()
                        ),
                    )));
                }
            },
            "groups" => groups = specimen_groups(cx, value).map_err(err)?,
            "landmarks" => raw.landmarks = landmarks(cx, value).map_err(err)?,
            "parameters" => raw.parameters = params(cx, value).map_err(err)?,
            "image" => match value.get_ref() {
                DeValue::String(s) => raw.image = Some(s.to_string()),
                other => {
                    return Err(err(Failure::new(
                        cx.source,
                        cx.span(value),
                        format!("`image` must be a string, found {}", other.type_str()),
                    )));
                }
            },
            "tps_scale" => raw.scale = Some(number(cx, value, "tps_scale").map_err(err)?),
            // Which digitization of the specimen this is (a repeated id needs one).
            "replicate" => match value.get_ref() {
                DeValue::String(s) => raw.replicate = Some(s.to_string()),
                DeValue::Integer(i) => raw.replicate = Some(i.to_string()),
                other => {
                    return Err(err(Failure::new(
                        cx.source,
                        cx.span(value),
                        format!(
                            "`replicate` must be a string or an integer, found {}",
                            other.type_str()
                        ),
                    )));
                }
            },
            _ => {
                return Err(err(Failure::new(
                    cx.source,
                    cx.span(key),
                    format!("unknown specimen key `{k}`"),
                )
                .with_help(suggest(k, "specimen key", SPECIMEN_KEYS))));
            }
        }
    }
    Ok((raw, groups))
}

/// A specimen's `[specimens.groups]`: the values of its grouping columns by name (strings,
/// numbers or booleans, passed through as written).
fn specimen_groups(
    cx: &Cx<'_>,
    v: &Spanned<DeValue<'_>>,
) -> Result<Vec<(String, String)>, Failure> {
    let table = table_of(cx, v, "groups")?;
    let mut out = Vec::with_capacity(table.len());
    // In the order written (the table iterates by name): the set's columns keep it.
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(key, _)| key.span().start);
    for (key, value) in entries {
        let text = match value.get_ref() {
            DeValue::String(s) => s.trim().to_owned(),
            DeValue::Integer(i) => i.to_string(),
            DeValue::Float(f) => f.to_string(),
            DeValue::Boolean(b) => b.to_string(),
            other => {
                return Err(Failure::new(
                    cx.source,
                    cx.span(value),
                    format!(
                        "group `{}` must be a string or a number, found {}",
                        key.get_ref(),
                        other.type_str()
                    ),
                ));
            }
        };
        out.push((key.get_ref().to_string(), text));
    }
    Ok(out)
}

fn landmarks(cx: &Cx<'_>, v: &Spanned<DeValue<'_>>) -> Result<Vec<RawLandmark>, Failure> {
    let table = table_of(cx, v, "landmarks")?;
    let mut out = Vec::with_capacity(table.len());
    for (key, value) in table.iter() {
        let bad = || {
            Failure::new(
                cx.source,
                cx.span(value),
                format!(
                    "landmark `{}` must be a pair of finite numbers `[x, y]`",
                    key.get_ref()
                ),
            )
        };
        let DeValue::Array(pair) = value.get_ref() else {
            return Err(bad());
        };
        let coords: Vec<Option<f64>> = pair.iter().map(|c| as_number(c.get_ref())).collect();
        let at = match coords[..] {
            [Some(x), Some(y)] if x.is_finite() && y.is_finite() => [x, y],
            _ => return Err(bad()),
        };
        out.push(RawLandmark {
            key: At::new(Arc::from(key.get_ref().as_ref()), cx.span(key)),
            at: Some(at),
        });
    }
    Ok(out)
}

fn params(cx: &Cx<'_>, v: &Spanned<DeValue<'_>>) -> Result<Vec<RawParam>, Failure> {
    let table = table_of(cx, v, "parameters")?;
    table
        .iter()
        .map(|(key, value)| {
            Ok(RawParam {
                key: At::new(Arc::from(key.get_ref().as_ref()), cx.span(key)),
                value: param_value(cx, value)?,
            })
        })
        .collect()
}

fn as_number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
            .ok()
            .map(|i| i as f64),
        DeValue::Float(f) => f.as_str().parse().ok(),
        _ => None,
    }
}

fn number(cx: &Cx<'_>, v: &Spanned<DeValue<'_>>, key: &str) -> Result<f64, Failure> {
    as_number(v.get_ref()).ok_or_else(|| {
        Failure::new(
            cx.source,
            cx.span(v),
            format!("`{key}` must be a number, found {}", v.get_ref().type_str()),
        )
    })
}

/// A TOML value as a mechanism parameter.
pub(crate) fn param_value(cx: &Cx<'_>, v: &Spanned<DeValue<'_>>) -> Result<ParamValue, Failure> {
    Ok(match v.get_ref() {
        DeValue::String(s) => ParamValue::Text(s.to_string()),
        DeValue::Boolean(b) => ParamValue::Flag(*b),
        DeValue::Integer(_) | DeValue::Float(_) => ParamValue::Number(number(cx, v, "value")?),
        DeValue::Array(items) => ParamValue::List(
            items
                .iter()
                .map(|i| param_value(cx, i))
                .collect::<Result<_, _>>()?,
        ),
        other => {
            return Err(Failure::new(
                cx.source,
                cx.span(v),
                format!(
                    "a parameter must be a number, string, boolean or array, found {}",
                    other.type_str()
                ),
            ));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str) -> Result<ParsedSet, Failure> {
        parse(&SourceFile::with_text("t.toml", text))
    }

    #[test]
    fn reads_the_contract_example() {
        let (h, s) = parse_text(
            "mechanism = \"pharyngeal\"\nspecies = \"S\"\nunits = \"cm\"\n[parameters]\nlp_shortening = 0.1\n\
             [[specimens]]\nid = \"1\"\n[specimens.landmarks]\n1 = [4.35, 6.09]\nlp_insertion = [6, 3.5]\n",
        )
        .unwrap();
        assert_eq!(h.mechanism.value, "pharyngeal");
        assert_eq!(h.parameters[0].value, ParamValue::Number(0.1));
        let s = s[0].as_ref().unwrap();
        assert_eq!(s.id, "1");
        assert_eq!(s.landmarks.len(), 2);
        assert_eq!(s.landmarks[1].at, Some([6.0, 3.5]));
    }

    #[test]
    fn specimens_may_name_their_species_and_groups() {
        let (header, specimens) = parse_text(
            "mechanism = \"m\"\nspecies = \"S\"\n\
             [[specimens]]\nid = \"a\"\n[specimens.groups]\nsite = \"reef\"\nyear = 2024\n\
             [[specimens]]\nid = \"b\"\nspecies = \" T \"\n[specimens.groups]\nsex = \"f\"\nsite = \"lagoon\"\n\
             [[specimens]]\nid = \"c\"\n[specimens.groups]\nsite = [1]\n",
        )
        .unwrap();
        assert_eq!(header.group_columns, ["site", "year", "sex"]);
        assert!(header.species_column);
        let a = specimens[0].as_ref().unwrap();
        assert_eq!(
            (a.species.as_deref(), &a.groups[..]),
            (None, &["reef", "2024", ""].map(String::from)[..])
        );
        let b = specimens[1].as_ref().unwrap();
        assert_eq!(
            (b.species.as_deref(), &b.groups[..]),
            (Some("T"), &["lagoon", "", "f"].map(String::from)[..])
        );
        let c = specimens[2].as_ref().unwrap_err();
        assert!(
            c.message
                .contains("group `site` must be a string or a number"),
            "{}",
            c.message
        );
        assert_eq!(c.specimen.as_deref(), Some("c"));
    }

    #[test]
    fn syntax_error_is_fatal_with_span() {
        let f = parse_text("mechanism = \n").err().unwrap();
        assert_eq!(f.severity, crate::error::Severity::Fatal);
        assert!(matches!(f.loc, Loc::Span(_)));
    }

    #[test]
    fn bad_landmark_fails_only_its_specimen() {
        let (_, s) = parse_text(
            "mechanism = \"m\"\n[[specimens]]\nid = 1\nlandmarks = { a = [1] }\n[[specimens]]\nid = 2\n",
        )
        .unwrap();
        assert!(s[0].is_err());
        assert!(s[1].is_ok());
    }

    fn map_file(text: &str) -> Result<MapFile, Failure> {
        parse_map_file(&SourceFile::with_text("m.toml", text))
    }

    #[test]
    fn a_map_file_may_hold_only_an_input_table() {
        let f = map_file(
            "[input]\nspecimen = \"FishEc\"\nscale = \"V2\"\nscale_is = \"pixels_per_unit\"\nunits = \"mm\"\ny = \"down\"\n",
        )
        .unwrap();
        assert!(f.map.is_none());
        let i = f.input.unwrap();
        assert_eq!(i.scale.unwrap().value, Scale::Column("V2".into()));
        assert_eq!(i.scale_is.unwrap().value, ScaleIs::PixelsPerUnit);
        assert_eq!(i.y.value, YAxis::Down);
        assert_eq!(
            map_file("[input]\nscale = 0.01\n")
                .unwrap()
                .input
                .unwrap()
                .scale
                .unwrap()
                .value,
            Scale::Value(0.01)
        );
        // `parse_map` still wants map tables; an empty file is an error either way.
        assert!(parse_map(&SourceFile::with_text("m.toml", "[input]\n")).is_err());
        assert!(map_file("name = \"x\"\n").is_err());
    }

    #[test]
    fn input_errors_point_at_the_key() {
        for (text, wanted) in [
            ("[input]\nunit = \"mm\"\n", "unknown key `unit` in [input]"),
            ("[input]\ny = \"upwards\"\n", "[input] `y` is `upwards`"),
            ("[input]\nscale_is = \"px\"\n", "[input] `scale_is` is `px`"),
            ("[input]\nscale = -2\n", "a scale must be a positive number"),
            ("[input]\nscale = true\n", "a column name or a number"),
            (
                "[input]\nspecimen = 3\n",
                "`specimen` must be a non-empty string",
            ),
            (
                "[input.columns]\na = \"X\"\nb = \"x\"\n",
                "column `x` is already `a`",
            ),
        ] {
            let e = map_file(text).unwrap_err();
            assert!(e.message.contains(wanted), "{text}: {}", e.message);
            assert!(matches!(e.loc, Loc::Span(_)), "{text}");
        }
    }

    fn big_set(n: usize, tail: &str) -> String {
        let mut t = String::from("mechanism = \"m\"\n");
        for i in 0..n {
            t.push_str(&format!(
                "[[specimens]]\nid = \"{i}\"\nlandmarks = {{ a = [{i}, 1] }}\n"
            ));
        }
        t + tail
    }

    #[test]
    fn split_parse_matches_whole_parse_with_spans() {
        let text = big_set(
            1500,
            "[[specimens]]\nid = \"bad\"\nlandmarks = { a = [1] }\n",
        );
        let src = SourceFile::with_text("t.toml", text.as_str());
        assert!(piece_starts(&text).len() > 2);
        let (_, split) = parse(&src).unwrap();
        assert_eq!(split.len(), 1501);
        assert_eq!(
            split[1499].as_ref().unwrap().landmarks[0].at,
            Some([1499.0, 1.0])
        );
        let err = split[1500].as_ref().unwrap_err();
        assert_eq!(err.line_col(), Some((1 + 3 * 1500 + 3, Some(19))));
        let whole = DeTable::parse(&text).unwrap();
        let DeValue::Array(items) = whole.get_ref().get("specimens").unwrap().get_ref() else {
            panic!()
        };
        let expected = specimens(
            &Cx {
                source: &src,
                offset: 0,
            },
            items,
            0,
        );
        let expected: Vec<_> = expected
            .into_iter()
            .map(|r| r.map(|(raw, _)| raw))
            .collect();
        assert_eq!(format!("{split:?}"), format!("{expected:?}"));
    }

    #[test]
    fn split_parse_falls_back_for_tables_after_specimens() {
        let (h, s) = parse_text(&big_set(600, "[parameters]\nsteps = 3\n")).unwrap();
        assert_eq!(h.parameters.len(), 1);
        assert_eq!(s.len(), 600);
        let f = parse_text(&big_set(600, "[[specimens]]\nid = \n"))
            .err()
            .unwrap();
        assert_eq!(f.line_col().map(|l| l.0), Some(1 + 3 * 600 + 2));
    }
}
