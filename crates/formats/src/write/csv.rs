//! `summary.csv` (one row per specimen, failed ones included), `steps.csv` (tidy: one row
//! per specimen and step) and `summary-long.csv` (one row per specimen and summary key).

use std::io::{self, Write};

use linkage_core::report::Report;
use rayon::prelude::*;

use super::{Outcome, Sink, WrittenSet};
use super::{csv_field, number};
use crate::Failure;

/// Which table a [`CsvSink`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsvKind {
    /// One row per specimen: summary values and labels, then the grouping columns, the
    /// length unit, `status` (`ok` or `failed`) and `error`.
    Summary,
    /// One row per specimen and step.
    Steps,
    /// One row per specimen and numeric summary key: `key`, `value`, `unit`.
    Long,
}

/// Streams a summary, steps or long CSV.
pub struct CsvSink<W: Write> {
    out: W,
    layout: Layout,
    /// Only sets of this mechanism are written (the per-mechanism summaries).
    only: Option<String>,
}

/// The columns of a table.
#[derive(Debug)]
struct Layout {
    kind: CsvKind,
    /// Value columns (summary or step keys).
    columns: Vec<String>,
    /// Grouping columns of the inputs.
    groups: Vec<String>,
    /// Summary columns whose propagated SD and 95 % interval follow the status columns
    /// (`<key>_sd`, `<key>_q025`, `<key>_q975`; [`CsvSink::with_uncertainty`]).
    uncertainty: Vec<String>,
}

impl<W: Write> std::fmt::Debug for CsvSink<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvSink")
            .field("kind", &self.layout.kind)
            .finish_non_exhaustive()
    }
}

/// Rows formatted into one buffer by one task.
const ROWS_PER_BLOCK: usize = 64;

/// Suffixes of the uncertainty columns of a key ([`CsvSink::with_uncertainty`]).
const UNCERTAINTY_SUFFIXES: [&str; 3] = ["_sd", "_q025", "_q975"];

/// Leading columns of every table.
const ID_COLUMNS: &str = "set,specimen,species,mechanism";
/// Trailing columns of the summary, after the grouping columns.
const STATUS_COLUMNS: [&str; 3] = ["units", "status", "error"];

impl<W: Write> CsvSink<W> {
    /// A writer of `kind` for `sets` (or only those of mechanism `only`); writes the header
    /// now.
    pub fn new<S: WrittenSet>(
        out: W,
        kind: CsvKind,
        sets: &[S],
        only: Option<&str>,
    ) -> io::Result<Self> {
        Self::create(out, kind, sets, only, Vec::new())
    }

    /// [`CsvSink::new`] with the uncertainty columns of `uncertainty` keys.
    fn create<S: WrittenSet>(
        mut out: W,
        kind: CsvKind,
        sets: &[S],
        only: Option<&str>,
        uncertainty: Vec<String>,
    ) -> io::Result<Self> {
        let sets: Vec<&dyn WrittenSet> = sets
            .iter()
            .map(|s| s as &dyn WrittenSet)
            .filter(|s| only.is_none_or(|m| s.mechanism().id() == m))
            .collect();
        let columns = match kind {
            CsvKind::Summary => summary_columns(&sets),
            CsvKind::Steps => step_columns(&sets),
            CsvKind::Long => Vec::new(),
        };
        let groups = super::union_keys(sets.iter().map(|s| {
            s.header()
                .group_columns
                .iter()
                .map(String::as_str)
                .collect()
        }));
        let mut head = ID_COLUMNS.as_bytes().to_vec();
        let tail: &[&str] = match kind {
            CsvKind::Summary => &STATUS_COLUMNS,
            CsvKind::Steps => {
                head.extend_from_slice(b",step");
                &[]
            }
            CsvKind::Long => {
                head.extend_from_slice(b",key,value,unit");
                &[]
            }
        };
        for c in columns
            .iter()
            .chain(&groups)
            .map(String::as_str)
            .chain(tail.iter().copied())
        {
            head.push(b',');
            csv_field(&mut head, c);
        }
        for k in &uncertainty {
            for suffix in UNCERTAINTY_SUFFIXES {
                head.push(b',');
                csv_field(&mut head, &format!("{k}{suffix}"));
            }
        }
        head.push(b'\n');
        out.write_all(&head)?;
        Ok(Self {
            out,
            layout: Layout {
                kind,
                columns,
                groups,
                uncertainty,
            },
            only: only.map(str::to_owned),
        })
    }

    /// A summary writer (as [`CsvSink::new`]) whose rows end with the propagated error of
    /// every numeric summary key the sets report ([`WrittenSet::summary_quantities`]:
    /// `--keys`, joint reactions) (`--digitization-error`): `<key>_sd`, `<key>_q025`,
    /// `<key>_q975` after the `units,status,error` columns, so every other column keeps its
    /// place. A headline alias (`kt` of a preset) is left out when the key it repeats is
    /// reported too: that key carries it.
    pub fn with_uncertainty<S: WrittenSet>(out: W, sets: &[S]) -> io::Result<Self> {
        let keys = super::union_keys(sets.iter().map(|s| {
            let m = s.mechanism();
            let reported = s.summary_quantities();
            let carried = |key: &str| {
                m.summary_aliases()
                    .iter()
                    .any(|a| a.alias == key && reported.iter().any(|q| q.key == a.key))
            };
            reported
                .iter()
                .filter(|q| !q.unit.is_empty() && q.unit != "label")
                .filter(|q| !carried(&q.key))
                .map(|q| q.key.as_ref())
                .collect()
        }));
        Self::create(out, CsvKind::Summary, sets, None, keys)
    }

    /// The underlying writer.
    pub fn into_inner(self) -> W {
        self.out
    }

    fn writes(&self, set: &dyn WrittenSet) -> bool {
        self.only
            .as_deref()
            .is_none_or(|m| set.mechanism().id() == m)
    }
}

/// The summary columns for these sets: summary and label keys of their mechanisms.
fn summary_columns(sets: &[&dyn WrittenSet]) -> Vec<String> {
    super::union_keys(sets.iter().map(|s| {
        s.summary_quantities()
            .iter()
            .map(|q| q.key.as_ref())
            .collect()
    }))
}

/// The step columns for these sets.
fn step_columns(sets: &[&dyn WrittenSet]) -> Vec<String> {
    super::union_keys(sets.iter().map(|s| {
        s.mechanism()
            .step_quantities()
            .iter()
            .map(|q| q.key.as_ref())
            .collect()
    }))
}

/// The unit of a quantity as written in the outputs: `"length"` is the set's length unit.
pub fn output_unit<'a>(unit: &'a str, set: &'a dyn WrittenSet) -> &'a str {
    match (unit, set.header().units.as_deref()) {
        ("length", Some(u)) => u,
        (u, _) => u,
    }
}

/// Where a row is written from: the set, and the specimen's id, species and groups.
struct RowOf<'a> {
    set: &'a dyn WrittenSet,
    id: &'a str,
    species: Option<&'a str>,
    groups: &'a [String],
}

impl RowOf<'_> {
    /// The leading `set,specimen,species,mechanism` cells.
    fn prefix(&self, out: &mut Vec<u8>) {
        csv_field(out, self.set.label());
        out.push(b',');
        csv_field(out, self.id);
        out.push(b',');
        csv_field(out, self.species.unwrap_or(""));
        out.push(b',');
        csv_field(out, self.set.mechanism().id());
    }

    /// The grouping cells in the table's group-column order, each after a comma.
    fn groups(&self, table_groups: &[String], out: &mut Vec<u8>) {
        super::grouping_cells(
            out,
            table_groups,
            &self.set.header().group_columns,
            self.groups,
        );
    }
}

/// One summary cell of a report, found by its place among the mechanism's quantities.
#[derive(Debug, Clone, Copy)]
enum Cell<'a> {
    Empty,
    Number(f64),
    Label(&'a str),
}

/// Where a chunk's summary cells come from: for every column of the table, the index of its
/// key among the set's summary quantities, and a scratch row of cells in quantity order.
struct SummarySlots<'a> {
    quantities: &'a [linkage_core::mechanism::Quantity],
    of_column: Vec<Option<usize>>,
    cells: Vec<Cell<'a>>,
}

impl<'a> SummarySlots<'a> {
    fn new(columns: &[String], set: &'a dyn WrittenSet) -> Self {
        let quantities = set.summary_quantities();
        let of_column = columns
            .iter()
            .map(|c| quantities.iter().position(|q| q.key == c.as_str()))
            .collect();
        Self {
            quantities,
            of_column,
            cells: vec![Cell::Empty; quantities.len()],
        }
    }

    /// Places a report's values and labels: reports list them in the quantities' order, so
    /// a cursor finds each with a comparison or two.
    fn fill(&mut self, report: &'a Report) {
        self.cells.fill(Cell::Empty);
        let (quantities, cells) = (self.quantities, &mut self.cells);
        let mut place = |key: &str, cell: Cell<'a>, cursor: &mut usize| {
            let found = quantities[*cursor..]
                .iter()
                .position(|q| q.key == key)
                .map(|i| i + *cursor)
                .or_else(|| quantities.iter().position(|q| q.key == key));
            if let Some(i) = found {
                cells[i] = cell;
                *cursor = i + 1;
            }
        };
        let mut cursor = 0;
        for (k, v) in &report.summary {
            place(k, Cell::Number(*v), &mut cursor);
        }
        let mut cursor = 0;
        for (k, l) in &report.labels {
            place(k, Cell::Label(l), &mut cursor);
        }
    }
}

impl Layout {
    fn rows<'a>(
        &self,
        row: &RowOf<'_>,
        result: &'a Result<Report, Failure>,
        uncertainty: Option<&comparative::uncertainty::Propagated>,
        slots: &mut SummarySlots<'a>,
        out: &mut Vec<u8>,
    ) {
        match (self.kind, result) {
            (CsvKind::Summary, _) => {
                row.prefix(out);
                match result {
                    Ok(report) => slots.fill(report),
                    Err(_) => slots.cells.fill(Cell::Empty),
                }
                for c in &slots.of_column {
                    out.push(b',');
                    match c.map_or(Cell::Empty, |i| slots.cells[i]) {
                        Cell::Number(v) => number(out, v),
                        Cell::Label(l) => csv_field(out, l),
                        Cell::Empty => {}
                    }
                }
                row.groups(&self.groups, out);
                status_cells(
                    out,
                    row.set.header().units.as_deref(),
                    result.as_ref().err(),
                );
                if !self.uncertainty.is_empty() {
                    out.pop();
                    let u = uncertainty.and_then(|u| u.as_ref().ok());
                    for k in &self.uncertainty {
                        let ku = u.and_then(|u| u.key(k));
                        for v in [
                            ku.and_then(|k| k.sd),
                            ku.and_then(|k| k.q025),
                            ku.and_then(|k| k.q975),
                        ] {
                            out.push(b',');
                            if let Some(v) = v.filter(|v| v.is_finite()) {
                                number(out, v);
                            }
                        }
                    }
                    out.push(b'\n');
                }
            }
            (CsvKind::Steps, Ok(report)) => {
                let mut prefix = Vec::with_capacity(64);
                row.prefix(&mut prefix);
                let cols: Vec<Option<usize>> = self
                    .columns
                    .iter()
                    .map(|c| report.step_keys.iter().position(|k| k == c))
                    .collect();
                let mut groups = Vec::new();
                row.groups(&self.groups, &mut groups);
                for (i, step) in report.steps.iter().enumerate() {
                    out.extend_from_slice(&prefix);
                    let _ = write!(out, ",{i}");
                    for c in &cols {
                        out.push(b',');
                        if let Some(v) = c.and_then(|c| step.get(c)) {
                            number(out, v);
                        }
                    }
                    out.extend_from_slice(&groups);
                    out.push(b'\n');
                }
            }
            (CsvKind::Long, Ok(report)) => {
                let mut prefix = Vec::with_capacity(64);
                row.prefix(&mut prefix);
                let mut groups = Vec::new();
                row.groups(&self.groups, &mut groups);
                let quantities = row.set.summary_quantities();
                for (key, v) in report.summary.iter().filter(|(_, v)| v.is_finite()) {
                    let unit = quantities
                        .iter()
                        .find(|q| q.key == *key)
                        .map_or("", |q| output_unit(&q.unit, row.set));
                    out.extend_from_slice(&prefix);
                    out.push(b',');
                    csv_field(out, key);
                    out.push(b',');
                    number(out, *v);
                    out.push(b',');
                    csv_field(out, unit);
                    out.extend_from_slice(&groups);
                    out.push(b'\n');
                }
            }
            (CsvKind::Steps | CsvKind::Long, Err(_)) => {}
        }
    }
}

/// The `units,status,error` cells and the line end.
fn status_cells(out: &mut Vec<u8>, units: Option<&str>, error: Option<&Failure>) {
    out.push(b',');
    csv_field(out, units.unwrap_or(""));
    match error {
        None => out.extend_from_slice(b",ok,"),
        Some(f) => {
            out.extend_from_slice(b",failed,");
            csv_field(out, &error_cell(f));
        }
    }
    out.push(b'\n');
}

/// A failure as one cell: where in its file, what, and the help (the specimen has its own
/// column).
fn error_cell(f: &Failure) -> String {
    let mut cell = match f.line_col() {
        Some((l, Some(c))) => format!("line {l}, column {c}: {}", f.message),
        Some((l, None)) => format!("line {l}: {}", f.message),
        None => f.message.clone(),
    };
    if let Some(help) = &f.help {
        cell.push_str(" (");
        cell.push_str(help);
        cell.push(')');
    }
    cell
}

impl<W: Write> Sink for CsvSink<W> {
    fn begin_set(&mut self, _set: &dyn WrittenSet) -> io::Result<()> {
        Ok(())
    }

    fn chunk(&mut self, set: &dyn WrittenSet, outcomes: &[Outcome]) -> io::Result<()> {
        if !self.writes(set) {
            return Ok(());
        }
        let layout = &self.layout;
        // A summary row's bytes, about (numbers print in up to some 20 characters): a buffer
        // sized for its rows is not grown and copied row by row.
        let row = match layout.kind {
            CsvKind::Summary => 20 * (layout.columns.len() + layout.groups.len() + 8),
            CsvKind::Steps | CsvKind::Long => 256,
        };
        // A block of rows per task: one buffer for many rows.
        let blocks: Vec<Vec<u8>> = outcomes
            .par_chunks(ROWS_PER_BLOCK)
            .map(|block| {
                let mut slots = SummarySlots::new(&layout.columns, set);
                let mut out = Vec::with_capacity(row * block.len());
                for o in block {
                    let row = RowOf {
                        set,
                        id: &o.id,
                        species: o.species(set),
                        groups: &o.groups,
                    };
                    let u = o.uncertainty.as_deref();
                    layout.rows(&row, &o.result, u, &mut slots, &mut out);
                }
                out
            })
            .collect();
        for b in blocks {
            self.out.write_all(&b)?;
        }
        Ok(())
    }

    fn set_failure(&mut self, failure: &Failure) -> io::Result<()> {
        // A whole input that could not run still gets its row in the summary.
        if self.layout.kind != CsvKind::Summary || self.only.is_some() {
            return Ok(());
        }
        let mut out = Vec::new();
        csv_field(&mut out, &failure.source.name);
        out.extend_from_slice(b",");
        csv_field(&mut out, failure.specimen.as_deref().unwrap_or(""));
        out.extend_from_slice(b",,");
        let empty = self.layout.columns.len() + self.layout.groups.len();
        out.extend(std::iter::repeat_n(b',', empty));
        status_cells(&mut out, None, Some(failure));
        if !self.layout.uncertainty.is_empty() {
            out.pop();
            out.extend(std::iter::repeat_n(b',', 3 * self.layout.uncertainty.len()));
            out.push(b'\n');
        }
        self.out.write_all(&out)
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
