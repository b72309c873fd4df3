//! `jawlink import`: a tpsDig or landmark CSV file (or a set) written as the equivalent
//! specimen-set TOML, landmarks by name in the mechanism's numbering order.

use std::fmt::Write as _;
use std::io::Write;

use linkage_core::mechanism::ParamValue;

use super::{Context, Status};
use crate::cli::ImportArgs;
use crate::validation::{self, PreparedSet};
use formats::set::RawParam;

/// A TOML key, quoted unless bare-safe.
fn key(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_owned()
    } else {
        string(k)
    }
}

/// A TOML basic string.
fn string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

/// A float that reads back as the same number.
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:?}")
    }
}

/// A parameter value as TOML.
fn value(v: &ParamValue) -> String {
    match v {
        ParamValue::Number(x) => float(*x),
        ParamValue::Text(s) => string(s),
        ParamValue::Flag(b) => b.to_string(),
        ParamValue::List(items) => {
            let items: Vec<String> = items.iter().map(value).collect();
            format!("[{}]", items.join(", "))
        }
    }
}

fn params(s: &mut String, table: &str, ps: &[(String, ParamValue)]) {
    if ps.is_empty() {
        return;
    }
    let _ = writeln!(s, "[{table}]");
    for (k, v) in ps {
        let _ = writeln!(s, "{} = {}", key(k), value(v));
    }
}

/// A specimen's grouping cells as `[specimens.groups]`, but for the image and replicate,
/// which are specimen keys of their own (and come back as groups from them).
fn groups(s: &mut String, columns: &[String], cells: &[String]) {
    let record = [formats::tps::IMAGE, formats::group_columns::REPLICATE];
    let named: Vec<(&String, &String)> = columns
        .iter()
        .zip(cells)
        .filter(|(c, _)| !record.contains(&c.as_str()))
        .collect();
    if named.is_empty() {
        return;
    }
    let _ = writeln!(s, "[specimens.groups]");
    for (c, v) in named {
        let _ = writeln!(s, "{} = {}", key(c), string(v));
    }
}

fn raw_params(ps: &[RawParam]) -> Vec<(String, ParamValue)> {
    ps.iter()
        .map(|p| (p.key.value.to_string(), p.value.clone()))
        .collect()
}

/// The set header as TOML. A linkage declared for the run (`--linkage`) goes into the set's
/// own `[linkage]`, so the set runs without the file.
fn header(
    set: &PreparedSet,
    args: &ImportArgs,
    declared: Option<&std::collections::BTreeMap<String, ParamValue>>,
) -> String {
    let h = &set.header;
    let mut s = format!("# Imported by `jawlink import` from {}\n", h.source.name);
    let _ = writeln!(s, "mechanism = {}", string(set.mechanism().id()));
    for (k, v) in [
        ("species", &h.species),
        ("units", &h.units),
        (
            "source",
            &args.source.clone().or_else(|| h.citation.clone()),
        ),
    ] {
        if let Some(v) = v {
            let _ = writeln!(s, "{k} = {}", string(v));
        }
    }
    let mut set_params = raw_params(&h.parameters);
    for o in &args.input.params {
        set_params.retain(|(k, _)| *k != o.key);
        set_params.push((o.key.clone(), o.value.clone()));
    }
    if !set_params.is_empty() {
        s.push('\n');
    }
    params(&mut s, "parameters", &set_params);
    if let Some(decl) = h.linkage.as_ref().map(|d| &d.value).or(declared) {
        let decl: Vec<(String, ParamValue)> =
            decl.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
        s.push('\n');
        params(&mut s, "linkage", &decl);
    }
    s
}

/// Runs `jawlink import`: one input to stdout or `--out`, or several inputs into
/// `--out-dir`, one `<stem>.toml` each (a failed input does not stop the others).
pub fn run(ctx: &mut Context, args: &ImportArgs) -> Status {
    let several = args.input.files.len() > 1;
    if several && args.out_dir.is_none() {
        say!(
            "error: `jawlink import` of several files writes one set per file: give `--out-dir DIR`"
        );
        ctx.status.fatal = true;
        return ctx.status;
    }
    if args.out.is_some() && args.out_dir.is_some() {
        say!("error: give `--out FILE` (one input) or `--out-dir DIR`, not both");
        ctx.status.fatal = true;
        return ctx.status;
    }
    if let Some(dir) = &args.out_dir {
        if let Err(e) = std::fs::create_dir_all(dir) {
            ctx.output_error("creating the output directory", &e);
            return ctx.status;
        }
    }
    let loaded = ctx.load(&args.input);
    if loaded.len() > 1 && args.out_dir.is_none() {
        say!(
            "error: the landmark map makes {} sets of this input: give `--out-dir DIR`",
            loaded.len()
        );
        ctx.status.fatal = true;
        return ctx.status;
    }
    let stems = match crate::naming::set_stems(loaded.iter().map(|(s, _)| s)) {
        Ok(s) => s,
        Err(e) => {
            say!("error: --out-dir: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
    };
    for ((set, stream), stem) in loaded.into_iter().zip(stems) {
        let text = set_text(ctx, &set, stream, args);
        let result = match (&args.out_dir, &args.out) {
            (Some(dir), _) => {
                crate::atomic::write(dir.join(format!("{stem}.toml")), text.as_bytes())
            }
            (None, Some(path)) => crate::atomic::write(path, text.as_bytes()),
            (None, None) => std::io::stdout().lock().write_all(text.as_bytes()),
        };
        if let Err(e) = result {
            ctx.output_error("writing the set", &e);
        }
    }
    ctx.status
}

/// One input's set as TOML; specimens that fail are reported and left out.
fn set_text(
    ctx: &mut Context,
    set: &PreparedSet,
    stream: formats::SpecimenStream,
    args: &ImportArgs,
) -> String {
    let declared = ctx.declarations.table(set.mechanism().id());
    let mut text = header(set, args, declared);
    let mut seen = std::collections::HashSet::new();
    let m = set.mechanism();
    for raw in stream {
        let raw = match raw {
            Ok(r) => r,
            Err(f) => {
                ctx.fail(&f);
                continue;
            }
        };
        if !seen.insert((raw.id.clone(), raw.replicate.clone())) {
            let f = formats::Failure::new(
                &set.header.source,
                raw.loc.clone(),
                format!("duplicate specimen id `{}`", raw.id),
            )
            .for_specimen(&raw.id);
            ctx.fail(&f);
            continue;
        }
        let specimen = match validation::specimen(set, &raw) {
            Ok(s) => s,
            Err(f) => {
                ctx.fail(&f);
                continue;
            }
        };
        let _ = writeln!(text, "\n[[specimens]]\nid = {}", string(&raw.id));
        if let Some(species) = &raw.species {
            let _ = writeln!(text, "species = {}", string(species));
        }
        if let Some(replicate) = &raw.replicate {
            let _ = writeln!(text, "replicate = {}", string(replicate));
        }
        if let Some(image) = &raw.image {
            let _ = writeln!(text, "image = {}", string(image));
        }
        if let Some(scale) = raw.scale {
            let _ = writeln!(
                text,
                "tps_scale = {}  # already applied to the coordinates",
                float(scale)
            );
        }
        params(
            &mut text,
            "specimens.parameters",
            &raw_params(&raw.parameters),
        );
        groups(&mut text, &set.header.group_columns, &raw.groups);
        let _ = writeln!(text, "[specimens.landmarks]");
        let mut defs: Vec<_> = m.landmarks().iter().collect();
        defs.sort_by_key(|l| l.number);
        let mut missing = Vec::new();
        for l in defs {
            match specimen.landmarks.get(l.name.as_ref()) {
                Some(p) => {
                    let _ = writeln!(text, "{} = [{}, {}]", key(&l.name), float(p.x), float(p.y));
                }
                None => missing.push(l.name.as_ref()),
            }
        }
        if !missing.is_empty() {
            let _ = writeln!(text, "# missing: {}", missing.join(", "));
            // Said on stderr too: a landmark the file marked missing is not silently dropped.
            say!(
                "warning: {}: specimen `{}`: missing landmark{} {}",
                set.label(),
                raw.id,
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", ")
            );
        }
    }
    text
}
