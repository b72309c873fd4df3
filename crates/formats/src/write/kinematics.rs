//! Outputs of `jawlink kinematics`: the table on stdout, `frames.csv` (tidy: one row per
//! strike, frame and series), `summary.csv` (one row per strike and series), `strikes.csv`
//! (one row per strike: ratios and the four-bar), `kinematics.json` and, with `--by`,
//! `groups.csv` (per-group summaries). The strikes' group values (`species`, ...) are the last
//! columns of every table and keys of every JSON strike. Angles in degrees; an absent value is
//! an empty cell, an omitted JSON key or a `null` in a per-frame array.

use std::fmt::Write as _;

use kinematics::groups::{self, GroupRow};
use kinematics::measure::Series;
use kinematics::scheme::{MeasurementKind, Scheme, Unit};
use kinematics::{StrikeKinematics, Warning};
use linkage_core::fourbar::AssemblyMode;
use serde_json::{Map, Value, json};

use super::{csv_field, number};
use crate::Failure;

/// One measured strike and the file it came from.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The input file, as given.
    pub file: String,
    /// The DeepLabCut individual or SLEAP track, when the file has several.
    pub individual: Option<String>,
    /// DeepLabCut's scorer (the network, or the labeller of labelled data).
    pub scorer: Option<String>,
    /// Named values (`--strike-pattern` groups, strike-table columns such as `species`).
    pub groups: Vec<(String, String)>,
    /// The results.
    pub kinematics: StrikeKinematics,
    /// The KT of the mechanism modelling the strike (`[four_bar] model`, `--model`).
    pub mechanism: Option<kinematics::model::MechanismKt>,
}

impl Measured {
    /// The strike's value of a group: a named value, else `individual` or `file`.
    pub fn group(&self, name: &str) -> Option<&str> {
        self.groups
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
            .or(match name {
                "individual" => self.individual.as_deref(),
                "file" => Some(self.file.as_str()),
                _ => None,
            })
    }
}

/// The group columns of a run: every named value of any strike, in order of first
/// appearance.
pub fn group_names(strikes: &[Measured]) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for m in strikes {
        for (n, _) in &m.groups {
            if !out.contains(&n.as_str()) {
                out.push(n);
            }
        }
    }
    out
}

/// `,name...` for a header.
fn group_header(out: &mut Vec<u8>, names: &[&str]) {
    for n in names {
        out.push(b',');
        csv_field(out, n);
    }
}

/// `,value...` of a strike's groups (empty where it has none).
fn group_cells(out: &mut Vec<u8>, m: &Measured, names: &[&str]) {
    for n in names {
        out.push(b',');
        csv_field(out, m.group(n).unwrap_or(""));
    }
}

/// A series value at the edge: degrees for angles.
pub fn edge(series: &Series, v: f64) -> f64 {
    match series.unit {
        Unit::Angle => v.to_degrees(),
        Unit::Length => v,
    }
}

/// The unit label of a series: `deg`, or the length unit (`length` when none was given).
pub fn unit_label<'a>(series: &Series, units: &'a str) -> &'a str {
    match series.unit {
        Unit::Angle => "deg",
        Unit::Length => units,
    }
}

fn opt(out: &mut Vec<u8>, v: Option<f64>) {
    if let Some(v) = v {
        number(out, v);
    }
}

fn int(out: &mut Vec<u8>, v: Option<i64>) {
    if let Some(v) = v {
        out.extend_from_slice(v.to_string().as_bytes());
    }
}

/// `frames.csv`: `file,strike,frame,measurement,unit,value`.
pub fn frames_csv(strikes: &[Measured], units: &str) -> Vec<u8> {
    let names = group_names(strikes);
    let mut out = b"file,strike,frame,measurement,unit,value".to_vec();
    group_header(&mut out, &names);
    out.push(b'\n');
    for m in strikes {
        let k = &m.kinematics;
        for (f, frame) in k.frames.iter().enumerate() {
            for s in &k.series {
                csv_field(&mut out, &m.file);
                out.push(b',');
                csv_field(&mut out, &k.id);
                out.push(b',');
                int(&mut out, Some(*frame));
                out.push(b',');
                csv_field(&mut out, &s.name);
                out.push(b',');
                csv_field(&mut out, unit_label(s, units));
                out.push(b',');
                opt(&mut out, s.values[f].map(|v| edge(s, v)));
                group_cells(&mut out, m, &names);
                out.push(b'\n');
            }
        }
    }
    out
}

/// `summary.csv`: `file,strike,measurement,unit,first,min,max,range,peak_frame,frames,value`
/// and the group columns: one row per strike and series, then one per ratio and (with a
/// four-bar) for `kt_range`, `kt_slope`, `model_kt`, whose value is in `value` (unit
/// `ratio`).
pub fn summary_csv(strikes: &[Measured], units: &str) -> Vec<u8> {
    let names = group_names(strikes);
    let mut out =
        b"file,strike,measurement,unit,first,min,max,range,peak_frame,frames,value".to_vec();
    group_header(&mut out, &names);
    out.push(b'\n');
    let start = |out: &mut Vec<u8>, m: &Measured, name: &str, unit: &str| {
        csv_field(out, &m.file);
        out.push(b',');
        csv_field(out, &m.kinematics.id);
        out.push(b',');
        csv_field(out, name);
        out.push(b',');
        csv_field(out, unit);
    };
    for m in strikes {
        for s in &m.kinematics.series {
            let e = |v: Option<f64>| v.map(|v| edge(s, v));
            start(&mut out, m, &s.name, unit_label(s, units));
            for v in [
                s.summary.first,
                s.summary.min,
                s.summary.max,
                s.summary.range,
            ] {
                out.push(b',');
                opt(&mut out, e(v));
            }
            out.push(b',');
            int(&mut out, s.summary.peak_frame);
            out.push(b',');
            int(&mut out, Some(s.summary.frames as i64));
            out.push(b',');
            group_cells(&mut out, m, &names);
            out.push(b'\n');
        }
        let k = &m.kinematics;
        let mut ratios: Vec<(&str, Option<f64>)> = k
            .ratios
            .iter()
            .map(|r| (r.name.as_str(), r.value))
            .collect();
        if let Some(f) = &k.four_bar {
            ratios.extend([
                ("kt_range", f.kt_range),
                ("kt_slope", f.kt_slope),
                ("model_kt", f.model_kt),
            ]);
        }
        if let Some(mk) = &m.mechanism {
            ratios.push(("mechanism_kt", mk.kt));
        }
        for (name, value) in ratios {
            start(&mut out, m, name, "ratio");
            out.extend_from_slice(b",,,,,,,");
            opt(&mut out, value.filter(|v| v.is_finite()));
            group_cells(&mut out, m, &names);
            out.push(b'\n');
        }
    }
    out
}

/// Columns of `strikes.csv` after `file,strike,frames,first_frame,last_frame`.
pub fn strike_columns(scheme: &Scheme) -> Vec<String> {
    let mut cols: Vec<String> = scheme.ratios().iter().map(|r| r.name.clone()).collect();
    if scheme.four_bar().is_some() {
        cols.extend(FOUR_BAR_COLUMNS.iter().map(|c| c.to_string()));
        for link in ["ground", "input", "coupler", "output"] {
            cols.push(format!("{link}_length_mean"));
            cols.push(format!("{link}_length_cv"));
        }
        cols.push("rigid".into());
    }
    cols.push("warnings".into());
    cols.push("individual".into());
    cols.push("scorer".into());
    cols
}

const FOUR_BAR_COLUMNS: [&str; 8] = [
    "kt_range",
    "kt_slope",
    "model_kt",
    "opening_end_frame",
    "opening_frames",
    "opening_input_rotation_deg",
    "model_output_rotation_deg",
    "assembly",
];

fn assembly(mode: Option<AssemblyMode>) -> Option<&'static str> {
    mode.map(|m| match m {
        AssemblyMode::Left => "left",
        AssemblyMode::Right => "right",
    })
}

fn warnings(k: &StrikeKinematics) -> String {
    k.warnings
        .iter()
        .map(Warning::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Whether every link's coefficient of variation is within the threshold.
fn rigid(k: &StrikeKinematics) -> bool {
    !k.warnings
        .iter()
        .any(|w| matches!(w, Warning::NotRigid { .. }))
}

/// `strikes.csv`: one row per strike; `modelled` when a mechanism models the strikes (its
/// columns are then in the header even when no strike could be measured).
pub fn strikes_csv(strikes: &[Measured], scheme: &Scheme, modelled: bool) -> Vec<u8> {
    // `individual` has its column already.
    let names: Vec<&str> = group_names(strikes)
        .into_iter()
        .filter(|n| *n != "individual")
        .collect();
    let mut out = b"file,strike,frames,first_frame,last_frame".to_vec();
    for c in strike_columns(scheme) {
        out.push(b',');
        csv_field(&mut out, &c);
    }
    // A model's columns follow the fixed ones: every strike has them when one is set.
    let model = modelled || strikes.iter().any(|m| m.mechanism.is_some());
    if model {
        group_header(&mut out, &MECHANISM_COLUMNS);
    }
    group_header(&mut out, &names);
    out.push(b'\n');
    for m in strikes {
        let k = &m.kinematics;
        csv_field(&mut out, &m.file);
        out.push(b',');
        csv_field(&mut out, &k.id);
        out.push(b',');
        int(&mut out, Some(k.frames.len() as i64));
        out.push(b',');
        int(&mut out, k.frames.first().copied());
        out.push(b',');
        int(&mut out, k.frames.last().copied());
        for r in &k.ratios {
            out.push(b',');
            opt(&mut out, r.value);
        }
        if let Some(f) = &k.four_bar {
            for v in [f.kt_range, f.kt_slope, f.model_kt] {
                out.push(b',');
                opt(&mut out, v);
            }
            out.push(b',');
            int(&mut out, f.opening_end_frame);
            out.push(b',');
            int(&mut out, Some(f.opening_frames as i64));
            for v in [f.opening_input_rotation, f.model_output_rotation] {
                out.push(b',');
                opt(&mut out, v.map(f64::to_degrees));
            }
            out.push(b',');
            csv_field(&mut out, assembly(f.mode).unwrap_or(""));
            for r in &f.rigidity {
                out.push(b',');
                opt(&mut out, r.mean);
                out.push(b',');
                opt(&mut out, r.cv);
            }
            out.push(b',');
            out.extend_from_slice(if rigid(k) { b"true" } else { b"false" });
        }
        out.push(b',');
        csv_field(&mut out, &warnings(k));
        out.push(b',');
        csv_field(&mut out, m.individual.as_deref().unwrap_or(""));
        out.push(b',');
        csv_field(&mut out, m.scorer.as_deref().unwrap_or(""));
        if model {
            let mk = m.mechanism.as_ref();
            out.push(b',');
            csv_field(&mut out, mk.map_or("", |mk| mk.mechanism.as_str()));
            out.push(b',');
            opt(&mut out, mk.and_then(|mk| mk.kt));
            out.push(b',');
            opt(
                &mut out,
                mk.and_then(|mk| mk.input_rotation).map(f64::to_degrees),
            );
        }
        group_cells(&mut out, m, &names);
        out.push(b'\n');
    }
    out
}

/// Columns of `strikes.csv` after `scorer` when a mechanism models the strikes.
pub const MECHANISM_COLUMNS: [&str; 3] =
    ["mechanism", "mechanism_kt", "mechanism_input_rotation_deg"];

fn put(map: &mut Map<String, Value>, key: &str, v: Option<f64>) {
    if let Some(v) = v.filter(|v| v.is_finite()) {
        map.insert(key.into(), json!(v));
    }
}

fn scheme_json(scheme: &Scheme) -> Value {
    let measurements: Vec<Value> = scheme
        .measurements()
        .iter()
        .map(|m| {
            let kind = match &m.kind {
                MeasurementKind::Angle { .. } => "angle",
                MeasurementKind::LinkAngle { .. } => "link_angle",
                MeasurementKind::Distance { .. } => "distance",
            };
            json!({"name": m.name, "kind": kind, "landmarks": m.kind.landmarks()})
        })
        .collect();
    let ratios: Vec<Value> = scheme
        .ratios()
        .iter()
        .map(|r| json!({"name": r.name, "numerator": r.numerator, "denominator": r.denominator}))
        .collect();
    let mut out = json!({"measurements": measurements, "ratios": ratios, "rigidity_cv": scheme.rigidity_cv()});
    if let Some(f) = scheme.four_bar() {
        out["four_bar"] = json!({
            "input_pivot": f.input_pivot, "input_coupler": f.input_coupler,
            "coupler_output": f.coupler_output, "output_pivot": f.output_pivot,
            "kt_link": f.kt_link.name(),
        });
    }
    out
}

fn strike_json(m: &Measured, units: &str) -> Value {
    let k = &m.kinematics;
    let mut series = Map::new();
    for s in &k.series {
        let mut o = Map::new();
        o.insert("unit".into(), json!(unit_label(s, units)));
        let values: Vec<Value> = s
            .values
            .iter()
            .map(|v| v.map_or(Value::Null, |v| json!(edge(s, v))))
            .collect();
        o.insert("values".into(), Value::Array(values));
        let e = |v: Option<f64>| v.map(|v| edge(s, v));
        put(&mut o, "first", e(s.summary.first));
        put(&mut o, "min", e(s.summary.min));
        put(&mut o, "max", e(s.summary.max));
        put(&mut o, "range", e(s.summary.range));
        if let Some(p) = s.summary.peak_frame {
            o.insert("peak_frame".into(), json!(p));
        }
        o.insert("frames".into(), json!(s.summary.frames));
        series.insert(s.name.clone(), Value::Object(o));
    }
    let mut ratios = Map::new();
    for r in &k.ratios {
        put(&mut ratios, &r.name, r.value);
    }
    let mut out = json!({
        "file": m.file, "strike": k.id, "frames": k.frames,
        "series": series, "ratios": ratios,
        "warnings": k.warnings.iter().map(Warning::to_string).collect::<Vec<_>>(),
    });
    if let Some(i) = &m.individual {
        out["individual"] = json!(i);
    }
    if let Some(s) = &m.scorer {
        out["scorer"] = json!(s);
    }
    for (name, value) in &m.groups {
        out[name.as_str()] = json!(value);
    }
    if let Some(f) = &k.four_bar {
        let mut o = Map::new();
        put(&mut o, "kt_range", f.kt_range);
        put(&mut o, "kt_slope", f.kt_slope);
        put(&mut o, "model_kt", f.model_kt);
        if let Some(e) = f.opening_end_frame {
            o.insert("opening_end_frame".into(), json!(e));
        }
        o.insert("opening_frames".into(), json!(f.opening_frames));
        put(
            &mut o,
            "opening_input_rotation_deg",
            f.opening_input_rotation.map(f64::to_degrees),
        );
        put(
            &mut o,
            "model_output_rotation_deg",
            f.model_output_rotation.map(f64::to_degrees),
        );
        if let Some(a) = assembly(f.mode) {
            o.insert("assembly".into(), json!(a));
        }
        let mut links = Map::new();
        for r in &f.rigidity {
            let mut l = Map::new();
            put(&mut l, "length_mean", r.mean);
            put(&mut l, "length_cv", r.cv);
            l.insert("frames".into(), json!(r.frames));
            links.insert(r.link.name().into(), Value::Object(l));
        }
        o.insert("links".into(), Value::Object(links));
        o.insert("rigid".into(), json!(rigid(k)));
        if let Some(mk) = &m.mechanism {
            o.insert("mechanism".into(), json!(mk.mechanism));
            put(&mut o, "mechanism_kt", mk.kt);
            put(
                &mut o,
                "mechanism_input_rotation_deg",
                mk.input_rotation.map(f64::to_degrees),
            );
        }
        out["four_bar"] = Value::Object(o);
    }
    out
}

/// `kinematics.json`: the scheme, every strike, the errors met and the notes about how the
/// files were read (`(file, note)`).
pub fn json_document(
    strikes: &[Measured],
    scheme: &Scheme,
    units: &str,
    errors: &[Failure],
    notes: &[(String, String)],
    by: Option<(&[String], &[GroupRow])>,
) -> Vec<u8> {
    let errors: Vec<Value> = errors
        .iter()
        .map(|f| {
            let mut e = json!({"file": f.source.name, "message": f.message});
            if let Some((line, _)) = f.line_col() {
                e["line"] = json!(line);
            }
            if let Some(s) = &f.specimen {
                e["strike"] = json!(s);
            }
            e
        })
        .collect();
    let mut doc = json!({
        "scheme": scheme_json(scheme),
        "units": units,
        "strikes": strikes.iter().map(|m| strike_json(m, units)).collect::<Vec<_>>(),
        "errors": errors,
        "notes": notes.iter().map(|(file, note)| json!({"file": file, "note": note})).collect::<Vec<_>>(),
    });
    if let Some((names, rows)) = by {
        doc["by"] = json!(names);
        doc["groups"] = Value::Array(rows.iter().map(|r| group_json(names, r, units)).collect());
    }
    let mut out = serde_json::to_vec_pretty(&doc).unwrap_or_default();
    out.push(b'\n');
    out
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_owned(), |v| format!("{v:.4}"))
}

/// The readable table: one block per strike.
pub fn table(strikes: &[Measured], units: &str) -> String {
    let mut out = String::new();
    for m in strikes {
        let k = &m.kinematics;
        let (first, last) = (
            k.frames.first().copied().unwrap_or(0),
            k.frames.last().copied().unwrap_or(0),
        );
        let groups: String = m.groups.iter().map(|(n, v)| format!("; {n} {v}")).collect();
        let _ = writeln!(
            out,
            "strike {} ({}: {} frames, {first} to {last}{groups})",
            k.id,
            m.file,
            k.frames.len()
        );
        let width = k
            .series
            .iter()
            .map(|s| s.name.chars().count())
            .max()
            .unwrap_or(0)
            .max(11);
        let _ = writeln!(
            out,
            "  {:<width$}  {:<6}  {:>11}  {:>11}  {:>11}  {:>11}  {:>6}",
            "measurement", "unit", "first", "min", "max", "range", "peak"
        );
        for s in &k.series {
            let e = |v: Option<f64>| cell(v.map(|v| edge(s, v)));
            let _ = writeln!(
                out,
                "  {:<width$}  {:<6}  {:>11}  {:>11}  {:>11}  {:>11}  {:>6}",
                s.name,
                unit_label(s, units),
                e(s.summary.first),
                e(s.summary.min),
                e(s.summary.max),
                e(s.summary.range),
                s.summary
                    .peak_frame
                    .map_or_else(|| "-".into(), |p| p.to_string()),
            );
        }
        for r in &k.ratios {
            let _ = writeln!(out, "  ratio {} = {}", r.name, cell(r.value));
        }
        if let Some(f) = &k.four_bar {
            let _ = writeln!(
                out,
                "  four-bar: kt_range {}  kt_slope {}  model_kt {}  (opening to frame {}, {} frames, input {} deg)",
                cell(f.kt_range),
                cell(f.kt_slope),
                cell(f.model_kt),
                f.opening_end_frame
                    .map_or_else(|| "-".into(), |e| e.to_string()),
                f.opening_frames,
                cell(f.opening_input_rotation.map(f64::to_degrees)),
            );
            if let Some(mk) = &m.mechanism {
                let _ = writeln!(
                    out,
                    "  mechanism {}: kt {}  (input {} deg)",
                    mk.mechanism,
                    cell(mk.kt),
                    cell(mk.input_rotation.map(f64::to_degrees)),
                );
            }
            let links: Vec<String> = f
                .rigidity
                .iter()
                .map(|r| {
                    format!(
                        "{} {} ({} %)",
                        r.link.name(),
                        cell(r.mean),
                        r.cv.map_or_else(|| "-".into(), |c| format!("{:.2}", c * 100.0))
                    )
                })
                .collect();
            let _ = writeln!(out, "  link lengths, mean (CV): {}", links.join(", "));
        }
        for w in &k.warnings {
            let _ = writeln!(out, "  warning: {w}");
        }
        out.push('\n');
    }
    out
}

/// Per-group summaries of the strikes by the groups `by` (see [`kinematics::groups`]), with
/// a modelling mechanism's `mechanism_kt` after the strike's own quantities: a strike
/// without a value for a group counts under an empty one.
pub fn by_groups(strikes: &[Measured], by: &[String]) -> Vec<GroupRow> {
    groups::summarize_values(strikes.iter().map(|m| {
        let key = by
            .iter()
            .map(|b| m.group(b).unwrap_or("").to_owned())
            .collect();
        let mut values = groups::strike_values(&m.kinematics);
        if let Some(mk) = &m.mechanism {
            values.push(("mechanism_kt".to_owned(), None, mk.kt));
        }
        (key, values)
    }))
}

/// A group row's mean and SD at the edge (degrees for angles) and its unit label.
fn group_edge(row: &GroupRow, units: &str) -> (Option<f64>, Option<f64>, String) {
    let to = |v: Option<f64>| match row.unit {
        Some(Unit::Angle) => v.map(f64::to_degrees),
        _ => v,
    };
    let unit = match row.unit {
        Some(Unit::Angle) => "deg",
        Some(Unit::Length) => units,
        None => "ratio",
    };
    (to(row.mean), to(row.sd), unit.to_owned())
}

/// `groups.csv`: a column per group of `by` (named by it, such as `species`), then
/// `measurement,n,mean,sd`: strikes with a value, their mean and sample SD.
pub fn groups_csv(by: &[String], rows: &[GroupRow], units: &str) -> Vec<u8> {
    let mut out = Vec::new();
    for b in by {
        csv_field(&mut out, b);
        out.push(b',');
    }
    out.extend_from_slice(b"measurement,n,mean,sd\n");
    for r in rows {
        for g in &r.group {
            csv_field(&mut out, g);
            out.push(b',');
        }
        csv_field(&mut out, &r.measurement);
        out.extend_from_slice(format!(",{},", r.n).as_bytes());
        let (mean, sd, _) = group_edge(r, units);
        opt(&mut out, mean);
        out.push(b',');
        opt(&mut out, sd);
        out.push(b'\n');
    }
    out
}

fn group_json(by: &[String], r: &GroupRow, units: &str) -> Value {
    let mut o = Map::new();
    for (b, g) in by.iter().zip(&r.group) {
        o.insert(b.clone(), json!(g));
    }
    let (mean, sd, unit) = group_edge(r, units);
    o.insert("measurement".into(), json!(r.measurement));
    o.insert("unit".into(), json!(unit));
    o.insert("n".into(), json!(r.n));
    put(&mut o, "mean", mean);
    put(&mut o, "sd", sd);
    Value::Object(o)
}

/// The readable per-group table: the groups, then measurement, unit, n, mean and SD.
pub fn groups_table(by: &[String], rows: &[GroupRow], units: &str) -> String {
    let mut widths: Vec<usize> = by.iter().map(|b| b.chars().count()).collect();
    let mut mw = "measurement".len();
    for r in rows {
        for (w, g) in widths.iter_mut().zip(&r.group) {
            *w = (*w).max(g.chars().count());
        }
        mw = mw.max(r.measurement.chars().count());
    }
    let mut out = String::new();
    let line = |out: &mut String, groups: &[&str], cells: [&str; 5]| {
        for (g, w) in groups.iter().zip(&widths) {
            let _ = write!(out, "{g:<w$}  ");
        }
        let _ = writeln!(
            out,
            "{:<mw$}  {:<6}  {:>4}  {:>11}  {:>11}",
            cells[0], cells[1], cells[2], cells[3], cells[4]
        );
    };
    let header: Vec<&str> = by.iter().map(String::as_str).collect();
    line(
        &mut out,
        &header,
        ["measurement", "unit", "n", "mean", "sd"],
    );
    for r in rows {
        let (mean, sd, unit) = group_edge(r, units);
        let groups: Vec<&str> = r.group.iter().map(String::as_str).collect();
        line(
            &mut out,
            &groups,
            [
                &r.measurement,
                &unit,
                &r.n.to_string(),
                &cell(mean),
                &cell(sd),
            ],
        );
    }
    out
}
