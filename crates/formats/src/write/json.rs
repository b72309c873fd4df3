//! The JSON document: `{"specimens": [...], "errors": [...]}`, streamed one specimen per
//! line. Numbers are finite; absent values are left out.

use std::io::{self, Write};

use linkage_core::report::{Report, StepRow};
use rayon::prelude::*;
use serde::ser::{Serialize, SerializeMap, SerializeSeq, Serializer};

use super::{Outcome, Sink, WrittenSet};
use crate::Failure;

/// Streams the JSON document.
pub struct JsonSink<W: Write> {
    out: W,
    steps: bool,
    wrote_specimen: bool,
    errors: Vec<Failure>,
}

impl<W: Write> std::fmt::Debug for JsonSink<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JsonSink").finish_non_exhaustive()
    }
}

impl<W: Write> JsonSink<W> {
    /// Starts the document; `steps: false` leaves out every specimen's `steps`.
    pub fn new(mut out: W, steps: bool) -> io::Result<Self> {
        out.write_all(b"{\"specimens\": [")?;
        Ok(Self {
            out,
            steps,
            wrote_specimen: false,
            errors: Vec::new(),
        })
    }

    /// The underlying writer.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// One specimen's JSON object.
struct SpecimenJson<'a> {
    set: &'a dyn WrittenSet,
    outcome: &'a Outcome,
    report: &'a Report,
    steps: bool,
    uncertainty: Option<&'a comparative::uncertainty::Propagated>,
}

impl Serialize for SpecimenJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let h = self.set.header();
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("set", self.set.label())?;
        m.serialize_entry("id", &self.outcome.id)?;
        m.serialize_entry("species", &self.outcome.species(self.set))?;
        m.serialize_entry("mechanism", self.set.mechanism().id())?;
        if let Some(u) = &h.units {
            m.serialize_entry("units", u)?;
        }
        if !h.group_columns.is_empty() {
            let groups: serde_json::Map<String, serde_json::Value> = h
                .group_columns
                .iter()
                .zip(&self.outcome.groups)
                .map(|(k, v)| (k.clone(), v.as_str().into()))
                .collect();
            m.serialize_entry("groups", &groups)?;
        }
        m.serialize_entry("summary", &Pairs(&self.report.summary))?;
        m.serialize_entry("labels", &Pairs(&self.report.labels))?;
        if self.steps {
            m.serialize_entry("steps", &Steps(self.report))?;
        }
        if let Some(u) = self.uncertainty {
            m.serialize_entry("uncertainty", &super::uncertainty::json_block(u))?;
        }
        m.end()
    }
}

/// Key-value pairs as a JSON object.
struct Pairs<'a, V>(&'a [(linkage_core::mechanism::Key, V)]);

impl<V: Serialize> Serialize for Pairs<'_, V> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            m.serialize_entry(k.as_ref(), v)?;
        }
        m.end()
    }
}

/// Step rows as objects, absent cells left out.
struct Steps<'a>(&'a Report);

impl Serialize for Steps<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.steps.len()))?;
        for row in &self.0.steps {
            seq.serialize_element(&Row(&self.0.step_keys, row))?;
        }
        seq.end()
    }
}

struct Row<'a>(&'a [linkage_core::mechanism::Key], StepRow<'a>);

impl Serialize for Row<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        for (k, v) in self.0.iter().zip(self.1.iter()) {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                m.serialize_entry(k.as_ref(), &v)?;
            }
        }
        m.end()
    }
}

/// One entry of the JSON `errors` list.
pub fn error_json(f: &Failure) -> serde_json::Value {
    let mut v = serde_json::json!({
        "set": f.source.name,
        "specimen": f.specimen,
        "message": f.detail(),
    });
    if let Some((line, col)) = f.line_col() {
        v["line"] = line.into();
        if let Some(c) = col {
            v["column"] = c.into();
        }
    }
    v
}

impl<W: Write> Sink for JsonSink<W> {
    fn begin_set(&mut self, _set: &dyn WrittenSet) -> io::Result<()> {
        Ok(())
    }

    fn chunk(&mut self, set: &dyn WrittenSet, outcomes: &[Outcome]) -> io::Result<()> {
        let blocks: Vec<Option<Vec<u8>>> = outcomes
            .par_iter()
            .map(|o| {
                let r = o.result.as_ref().ok()?;
                serde_json::to_vec(&SpecimenJson {
                    set,
                    outcome: o,
                    report: r,
                    steps: self.steps,
                    uncertainty: o.uncertainty.as_deref(),
                })
                .ok()
            })
            .collect();
        for (o, b) in outcomes.iter().zip(blocks) {
            match (b, &o.result) {
                (Some(b), _) => {
                    let sep: &[u8] = if self.wrote_specimen { b",\n" } else { b"\n" };
                    self.out.write_all(sep)?;
                    self.out.write_all(&b)?;
                    self.wrote_specimen = true;
                }
                (None, Err(f)) => self.errors.push(f.clone()),
                (None, Ok(_)) => {}
            }
        }
        Ok(())
    }

    fn set_failure(&mut self, failure: &Failure) -> io::Result<()> {
        self.errors.push(failure.clone());
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        let errors: Vec<serde_json::Value> = self.errors.iter().map(error_json).collect();
        let errors = serde_json::to_string(&errors).map_err(io::Error::other)?;
        write!(self.out, "\n], \"errors\": {errors}}}\n")?;
        self.out.flush()
    }
}
