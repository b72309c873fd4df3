//! A specimen's propagated digitization error (`--digitization-error`) as written: the JSON
//! `uncertainty` block of `run --format json` ([`json_block`]: `replicates`, `seed`,
//! `n_failed`, `near_limit_position`, `failures`, `summary` by key with `estimate`, `mean`,
//! `sd`, `q025`, `q975`, `n_ok`, `n_failed`) and `uncertainty.csv` ([`UncertaintyCsv`]: the
//! columns of [`CSV_HEADER`], then the inputs' grouping columns). The columns and keys are a
//! contract (`docs/uncertainty.md`).

use std::io::{self, Write};

use comparative::uncertainty::Propagated;
use serde_json::{Map, Value, json};

use super::{Outcome, Sink, WrittenSet, csv_field, number};

/// The JSON `uncertainty` block of one specimen.
pub fn json_block(p: &Propagated) -> Value {
    let u = match p {
        Ok(u) => u,
        Err(e) => return json!({ "error": e }),
    };
    let mut summary = Map::new();
    for k in &u.keys {
        let mut entry = Map::new();
        let mut put = |name: &str, v: Option<f64>| {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                entry.insert(name.into(), json!(v));
            }
        };
        put("estimate", Some(k.estimate));
        put("mean", k.mean);
        put("sd", k.sd);
        put("q025", k.q025);
        put("q975", k.q975);
        entry.insert("n_ok".into(), json!(k.n_ok));
        entry.insert("n_failed".into(), json!(k.n_failed));
        summary.insert(k.key.to_string(), Value::Object(entry));
    }
    let failures: Vec<Value> = u
        .failures
        .iter()
        .map(|f| json!({"reason": f.reason, "count": f.count, "example": f.example}))
        .collect();
    json!({
        "replicates": u.replicates,
        "seed": u.seed,
        "n_failed": u.n_failed,
        "near_limit_position": u.near_limit_position(),
        "failures": failures,
        "summary": summary,
    })
}

/// Columns of `uncertainty.csv`, before the inputs' grouping columns.
pub const CSV_HEADER: &str =
    "set,specimen,species,mechanism,key,estimate,mean,sd,q025,q975,n_ok,n_failed";

/// Streams `uncertainty.csv`: one row per specimen and summary key, with the specimen's
/// species and grouping columns (as `summary.csv`).
#[derive(Debug)]
pub struct UncertaintyCsv<W: Write> {
    out: W,
    /// Every set's grouping columns, in first-seen order.
    groups: Vec<String>,
}

impl<W: Write> UncertaintyCsv<W> {
    /// Writes the header: [`CSV_HEADER`], then the grouping columns of `sets`.
    pub fn new<S: WrittenSet>(mut out: W, sets: &[S]) -> io::Result<Self> {
        let groups = super::union_keys(sets.iter().map(|s| {
            s.header()
                .group_columns
                .iter()
                .map(String::as_str)
                .collect()
        }));
        let mut head = CSV_HEADER.as_bytes().to_vec();
        for g in &groups {
            head.push(b',');
            csv_field(&mut head, g);
        }
        head.push(b'\n');
        out.write_all(&head)?;
        Ok(Self { out, groups })
    }

    /// The underlying writer.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> Sink for UncertaintyCsv<W> {
    fn begin_set(&mut self, _set: &dyn WrittenSet) -> io::Result<()> {
        Ok(())
    }

    fn chunk(&mut self, set: &dyn WrittenSet, outcomes: &[Outcome]) -> io::Result<()> {
        let mut lead = Vec::new();
        let mut tail = Vec::new();
        let mut buf = Vec::new();
        for o in outcomes {
            let Some(Ok(u)) = o.uncertainty.as_deref() else {
                continue;
            };
            lead.clear();
            csv_field(&mut lead, set.label());
            lead.push(b',');
            csv_field(&mut lead, &o.id);
            lead.push(b',');
            csv_field(&mut lead, o.species(set).unwrap_or(""));
            lead.push(b',');
            csv_field(&mut lead, set.mechanism().id());
            tail.clear();
            let own = &set.header().group_columns;
            super::grouping_cells(&mut tail, &self.groups, own, &o.groups);
            for k in &u.keys {
                buf.extend_from_slice(&lead);
                buf.push(b',');
                csv_field(&mut buf, &k.key);
                for v in [Some(k.estimate), k.mean, k.sd, k.q025, k.q975] {
                    buf.push(b',');
                    if let Some(v) = v {
                        number(&mut buf, v);
                    }
                }
                let _ = write!(buf, ",{},{}", k.n_ok, k.n_failed);
                buf.extend_from_slice(&tail);
                buf.push(b'\n');
            }
        }
        self.out.write_all(&buf)
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
