//! The specimen-set TOML format (`docs/specimen-sets.md`), read with spans so that every error
//! points at the offending key or value.

use std::collections::BTreeMap;
use std::sync::Arc;

use linkage_core::mechanism::ParamValue;
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

use crate::diagnostics::{Failure, suggest};
use crate::set::{At, Loc, RawLandmark, RawParam, RawSpecimen, SetHeader, SourceFile};

/// Top-level keys of a set.
const SET_KEYS: &[&str] = &[
    "mechanism",
    "species",
    "units",
    "source",
    "parameters",
    "linkage",
    "specimens",
];
/// Keys of one `[[specimens]]` entry.
const SPECIMEN_KEYS: &[&str] = &["id", "landmarks", "parameters", "image", "tps_scale"];

/// A parsed set: the header and each specimen (or why it could not be read).
pub type ParsedSet = (SetHeader, Vec<Result<RawSpecimen, Failure>>);

/// Parses a specimen-set TOML text. `Err` is a file-level failure (syntax, structure).
pub fn parse(source: &Arc<SourceFile>) -> Result<ParsedSet, Failure> {
    let text = source.text.as_deref().unwrap_or("");
    let doc = DeTable::parse(text).map_err(|e| {
        let loc = e.span().map_or(Loc::Unknown, Loc::Span);
        Failure::fatal(source, loc, format!("invalid TOML: {}", e.message().trim()))
    })?;
    let doc = doc.get_ref();
    let fatal = |loc: Loc, msg: String| Failure::fatal(source, loc, msg);

    for (key, _) in doc.iter() {
        if !SET_KEYS.contains(&key.get_ref().as_ref()) {
            return Err(fatal(span(key), format!("unknown key `{}`", key.get_ref()))
                .with_help(suggest(key.get_ref(), "set key", SET_KEYS)));
        }
    }
    let mechanism = match doc.get("mechanism") {
        Some(v) => match v.get_ref() {
            DeValue::String(s) => At::new(s.to_string(), span(v)),
            other => {
                return Err(fatal(
                    span(v),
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
    header.species = text_field(source, doc, "species")?;
    header.units = text_field(source, doc, "units")?;
    header.citation = text_field(source, doc, "source")?;
    if let Some(v) = doc.get("parameters") {
        header.parameters = params(source, v).map_err(fatalize)?;
    }
    if let Some(v) = doc.get("linkage") {
        let table = table_of(source, v, "linkage").map_err(fatalize)?;
        let mut decl = BTreeMap::new();
        for (k, v) in table.iter() {
            decl.insert(
                k.get_ref().to_string(),
                param_value(source, v).map_err(fatalize)?,
            );
        }
        header.linkage = Some(At::new(decl, span(v)));
    }
    let specimens = match doc.get("specimens") {
        None => Vec::new(),
        Some(v) => match v.get_ref() {
            DeValue::Array(items) => specimens(source, items),
            other => {
                return Err(fatal(
                    span(v),
                    format!(
                        "`specimens` must be an array of tables (`[[specimens]]`), found {}",
                        other.type_str()
                    ),
                ));
            }
        },
    };
    Ok((header, specimens))
}

fn fatalize(mut f: Failure) -> Failure {
    f.severity = crate::diagnostics::Severity::Fatal;
    f
}

fn span<T>(s: &Spanned<T>) -> Loc {
    Loc::Span(s.span())
}

fn text_field(
    source: &Arc<SourceFile>,
    doc: &DeTable<'_>,
    key: &str,
) -> Result<Option<String>, Failure> {
    match doc.get(key) {
        None => Ok(None),
        Some(v) => match v.get_ref() {
            DeValue::String(s) => Ok(Some(s.to_string())),
            other => Err(Failure::fatal(
                source,
                span(v),
                format!("`{key}` must be a string, found {}", other.type_str()),
            )),
        },
    }
}

fn table_of<'a, 'i>(
    source: &Arc<SourceFile>,
    v: &'a Spanned<DeValue<'i>>,
    what: &str,
) -> Result<&'a DeTable<'i>, Failure> {
    match v.get_ref() {
        DeValue::Table(t) => Ok(t),
        other => Err(Failure::new(
            source,
            span(v),
            format!("`{what}` must be a table, found {}", other.type_str()),
        )),
    }
}

fn specimens(source: &Arc<SourceFile>, items: &DeArray<'_>) -> Vec<Result<RawSpecimen, Failure>> {
    items
        .iter()
        .enumerate()
        .map(|(i, item)| specimen(source, i, item))
        .collect()
}

fn specimen(
    source: &Arc<SourceFile>,
    index: usize,
    item: &Spanned<DeValue<'_>>,
) -> Result<RawSpecimen, Failure> {
    let ordinal = format!("#{}", index + 1);
    let table = table_of(source, item, "specimens").map_err(|f| f.for_specimen(&ordinal))?;
    let id_value = table.get("id").ok_or_else(|| {
        Failure::new(source, span(item), "specimen has no `id`").for_specimen(&ordinal)
    })?;
    let id = match id_value.get_ref() {
        DeValue::String(s) if !s.trim().is_empty() => s.to_string(),
        DeValue::Integer(i) => i.to_string(),
        other => {
            return Err(Failure::new(
                source,
                span(id_value),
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
        loc: span(id_value),
        ..RawSpecimen::default()
    };
    let err = |f: Failure| f.for_specimen(&id);
    for (key, value) in table.iter() {
        let k: &str = key.get_ref();
        match k {
            "id" => {}
            "landmarks" => raw.landmarks = landmarks(source, value).map_err(err)?,
            "parameters" => raw.parameters = params(source, value).map_err(err)?,
            "image" => match value.get_ref() {
                DeValue::String(s) => raw.image = Some(s.to_string()),
                other => {
                    return Err(err(Failure::new(
                        source,
                        span(value),
                        format!("`image` must be a string, found {}", other.type_str()),
                    )));
                }
            },
            "tps_scale" => raw.scale = Some(number(source, value, "tps_scale").map_err(err)?),
            _ => {
                return Err(err(Failure::new(
                    source,
                    span(key),
                    format!("unknown specimen key `{k}`"),
                )
                .with_help(suggest(k, "specimen key", SPECIMEN_KEYS))));
            }
        }
    }
    Ok(raw)
}

fn landmarks(
    source: &Arc<SourceFile>,
    v: &Spanned<DeValue<'_>>,
) -> Result<Vec<RawLandmark>, Failure> {
    let table = table_of(source, v, "landmarks")?;
    let mut out = Vec::with_capacity(table.len());
    for (key, value) in table.iter() {
        let bad = || {
            Failure::new(
                source,
                span(value),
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
            key: At::new(key.get_ref().to_string(), span(key)),
            at: Some(at),
        });
    }
    Ok(out)
}

fn params(source: &Arc<SourceFile>, v: &Spanned<DeValue<'_>>) -> Result<Vec<RawParam>, Failure> {
    let table = table_of(source, v, "parameters")?;
    table
        .iter()
        .map(|(key, value)| {
            Ok(RawParam {
                key: At::new(key.get_ref().to_string(), span(key)),
                value: param_value(source, value)?,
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

fn number(source: &Arc<SourceFile>, v: &Spanned<DeValue<'_>>, key: &str) -> Result<f64, Failure> {
    as_number(v.get_ref()).ok_or_else(|| {
        Failure::new(
            source,
            span(v),
            format!("`{key}` must be a number, found {}", v.get_ref().type_str()),
        )
    })
}

/// A TOML value as a mechanism parameter.
fn param_value(source: &Arc<SourceFile>, v: &Spanned<DeValue<'_>>) -> Result<ParamValue, Failure> {
    Ok(match v.get_ref() {
        DeValue::String(s) => ParamValue::Text(s.to_string()),
        DeValue::Boolean(b) => ParamValue::Flag(*b),
        DeValue::Integer(_) | DeValue::Float(_) => ParamValue::Number(number(source, v, "value")?),
        DeValue::Array(items) => ParamValue::List(
            items
                .iter()
                .map(|i| param_value(source, i))
                .collect::<Result<_, _>>()?,
        ),
        other => {
            return Err(Failure::new(
                source,
                span(v),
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
    fn syntax_error_is_fatal_with_span() {
        let f = parse_text("mechanism = \n").err().unwrap();
        assert_eq!(f.severity, crate::diagnostics::Severity::Fatal);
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
}
