//! `summary.csv` (one row per specimen) and `steps.csv` (tidy: one row per specimen and step).

use std::io::{self, Write};

use linkage_core::report::Report;
use rayon::prelude::*;

use super::{OrderedLookup, Sink, csv_field, number};
use crate::pipeline::Outcome;
use crate::validation::PreparedSet;

/// Which table a [`CsvSink`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsvKind {
    /// One row per specimen: summary values and labels.
    Summary,
    /// One row per specimen and step.
    Steps,
}

/// Streams a summary or steps CSV.
pub struct CsvSink<W: Write> {
    out: W,
    kind: CsvKind,
    columns: Vec<String>,
}

impl<W: Write> std::fmt::Debug for CsvSink<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvSink")
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

/// Leading columns of both tables.
const ID_COLUMNS: &str = "set,specimen,species,mechanism";

impl<W: Write> CsvSink<W> {
    /// A writer with these value columns; writes the header now.
    pub fn new(mut out: W, kind: CsvKind, columns: Vec<String>) -> io::Result<Self> {
        let mut head = ID_COLUMNS.as_bytes().to_vec();
        if kind == CsvKind::Steps {
            head.extend_from_slice(b",step");
        }
        for c in &columns {
            head.push(b',');
            csv_field(&mut head, c);
        }
        head.push(b'\n');
        out.write_all(&head)?;
        Ok(Self { out, kind, columns })
    }

    /// The summary columns for these sets: summary and label keys of their mechanisms.
    pub fn summary_columns(sets: &[PreparedSet]) -> Vec<String> {
        super::union_keys(sets.iter().map(|s| {
            s.mechanism()
                .summary_quantities()
                .iter()
                .map(|q| q.key.as_ref())
                .collect()
        }))
    }

    /// The step columns for these sets.
    pub fn step_columns(sets: &[PreparedSet]) -> Vec<String> {
        super::union_keys(sets.iter().map(|s| {
            s.mechanism()
                .step_quantities()
                .iter()
                .map(|q| q.key.as_ref())
                .collect()
        }))
    }

    /// The underlying writer.
    pub fn into_inner(self) -> W {
        self.out
    }
}

fn rows(
    kind: CsvKind,
    columns: &[String],
    set: &PreparedSet,
    id: &str,
    report: &Report,
) -> Vec<u8> {
    let mut prefix = Vec::new();
    csv_field(&mut prefix, set.label());
    prefix.push(b',');
    csv_field(&mut prefix, id);
    prefix.push(b',');
    csv_field(&mut prefix, set.header.species.as_deref().unwrap_or(""));
    prefix.push(b',');
    csv_field(&mut prefix, set.mechanism().id());
    let mut out = Vec::with_capacity(256);
    match kind {
        CsvKind::Summary => {
            out.extend_from_slice(&prefix);
            let mut values = OrderedLookup::new(&report.summary);
            let mut labels = OrderedLookup::new(&report.labels);
            for c in columns {
                out.push(b',');
                if let Some(v) = values.get(c) {
                    number(&mut out, *v);
                } else if let Some(l) = labels.get(c) {
                    csv_field(&mut out, l);
                }
            }
            out.push(b'\n');
        }
        CsvKind::Steps => {
            let cols: Vec<Option<usize>> = columns
                .iter()
                .map(|c| report.step_keys.iter().position(|k| k == c))
                .collect();
            for (i, row) in report.steps.iter().enumerate() {
                out.extend_from_slice(&prefix);
                let _ = write!(out, ",{i}");
                for c in &cols {
                    out.push(b',');
                    if let Some(v) = c.and_then(|c| row.get(c)) {
                        number(&mut out, v);
                    }
                }
                out.push(b'\n');
            }
        }
    }
    out
}

impl<W: Write> Sink for CsvSink<W> {
    fn begin_set(&mut self, _set: &PreparedSet) -> io::Result<()> {
        Ok(())
    }

    fn chunk(&mut self, set: &PreparedSet, outcomes: &[Outcome]) -> io::Result<()> {
        let (kind, columns) = (self.kind, &self.columns);
        let blocks: Vec<Vec<u8>> = outcomes
            .par_iter()
            .map(|o| match &o.result {
                Ok(r) => rows(kind, columns, set, &o.id, r),
                Err(_) => Vec::new(),
            })
            .collect();
        for b in blocks {
            self.out.write_all(&b)?;
        }
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
