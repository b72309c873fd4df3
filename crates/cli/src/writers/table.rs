//! The readable summary table: one block per set, one row per specimen.

use std::io::{self, Write};

use linkage_core::report::Report;

use super::Sink;
use crate::pipeline::Outcome;
use crate::validation::PreparedSet;

/// Streams aligned tables (fixed column widths, so nothing is buffered).
pub struct TableSink<W: Write> {
    out: W,
    columns: Vec<String>,
    widths: Vec<usize>,
    first_set: bool,
}

impl<W: Write> std::fmt::Debug for TableSink<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableSink").finish_non_exhaustive()
    }
}

/// Width of the id column.
const ID_WIDTH: usize = 12;

impl<W: Write> TableSink<W> {
    /// A table writer on `out`.
    pub fn new(out: W) -> Self {
        Self {
            out,
            columns: Vec::new(),
            widths: Vec::new(),
            first_set: true,
        }
    }

    fn row(&self, id: &str, report: &Report) -> String {
        let mut line = format!("{id:<ID_WIDTH$}");
        for (c, w) in self.columns.iter().zip(&self.widths) {
            let cell = match (report.summary_value(c), report.label(c)) {
                (Some(v), _) => format_value(v),
                (None, Some(l)) => l.to_owned(),
                (None, None) => "-".to_owned(),
            };
            line.push_str(&format!("  {cell:>w$}"));
        }
        line.push('\n');
        line
    }
}

/// Four decimals, or scientific notation for very large or small magnitudes.
pub fn format_value(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

impl<W: Write> Sink for TableSink<W> {
    fn begin_set(&mut self, set: &PreparedSet) -> io::Result<()> {
        let m = set.mechanism();
        self.columns = m
            .summary_quantities()
            .iter()
            .map(|q| q.key.to_string())
            .collect();
        self.widths = self.columns.iter().map(|c| c.len().max(10)).collect();
        if !self.first_set {
            writeln!(self.out)?;
        }
        self.first_set = false;
        let species = set.header.species.as_deref().unwrap_or("species not given");
        let units = set
            .header
            .units
            .as_deref()
            .map(|u| format!(", lengths in {u}"))
            .unwrap_or_default();
        writeln!(self.out, "{}: {} ({species}{units})", set.label(), m.id())?;
        let mut head = format!("{:<ID_WIDTH$}", "specimen");
        for (c, w) in self.columns.iter().zip(&self.widths) {
            head.push_str(&format!("  {c:>w$}"));
        }
        writeln!(self.out, "{head}")
    }

    fn chunk(&mut self, _set: &PreparedSet, outcomes: &[Outcome]) -> io::Result<()> {
        let mut block = String::new();
        for o in outcomes {
            match &o.result {
                Ok(r) => block.push_str(&self.row(&o.id, r)),
                Err(_) => {
                    block.push_str(&format!("{:<ID_WIDTH$}  failed (error on stderr)\n", o.id))
                }
            }
        }
        self.out.write_all(block.as_bytes())
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
