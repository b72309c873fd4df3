//! The readable summary table, one block per set.
//!
//! Mechanisms with few summary keys get one row per specimen; those with many (the
//! pharyngeal jaw has dozens) get one row per key with up to [`SPECIMENS_PER_BLOCK`] specimen
//! columns (as many as fit a terminal's width, when stdout is one), so that the table stays
//! readable. Column widths are fixed: nothing is buffered. In that layout a key that no
//! specimen of a block reports is left out.

use std::fmt::Write as _;
use std::io::{self, Write};

use linkage_core::report::Report;

use rayon::prelude::*;

use super::{Outcome, Sink, WrittenSet};

/// Mechanisms with more summary keys than this are printed one key per row.
pub const WIDE_KEYS: usize = 8;
/// Specimen columns per block in the one-key-per-row layout (when the output is not a
/// terminal, so that scripted output does not depend on a window).
pub const SPECIMENS_PER_BLOCK: usize = 6;
/// At most this many specimen columns per block on a wide terminal.
const MAX_SPECIMENS_PER_BLOCK: usize = 16;
/// Width of a value column.
const CELL: usize = 12;

/// Streams aligned tables.
pub struct TableSink<W: Write> {
    out: W,
    columns: Vec<(String, String)>,
    first_set: bool,
    /// The terminal's width in characters, `None` when the output is not a terminal.
    terminal_width: Option<usize>,
    /// Specimen columns per block for the current set.
    per_block: usize,
}

impl<W: Write> std::fmt::Debug for TableSink<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableSink").finish_non_exhaustive()
    }
}

impl<W: Write> TableSink<W> {
    /// A table writer on `out`, [`SPECIMENS_PER_BLOCK`] specimens per block.
    pub fn new(out: W) -> Self {
        Self {
            out,
            columns: Vec::new(),
            first_set: true,
            terminal_width: None,
            per_block: SPECIMENS_PER_BLOCK,
        }
    }

    /// A table writer on a terminal `width` characters wide: as many specimens per block
    /// as fit (at least one).
    pub fn for_terminal(out: W, width: usize) -> Self {
        Self {
            terminal_width: Some(width),
            ..Self::new(out)
        }
    }
}

/// Width of the key column of the one-key-per-row layout.
fn key_width(columns: &[(String, String)]) -> usize {
    columns
        .iter()
        .map(|(k, _)| k.len())
        .max()
        .unwrap_or(3)
        .max(8)
}

/// Specimen columns that fit `width` characters beside keys `key_w` wide.
///
/// ```
/// # use formats::write::table::specimens_fitting;
/// assert_eq!(specimens_fitting(80, 30), 3);
/// assert_eq!(specimens_fitting(20, 30), 1);
/// assert_eq!(specimens_fitting(1000, 30), 16);
/// ```
pub fn specimens_fitting(width: usize, key_w: usize) -> usize {
    let fixed = key_w + 2 + 6;
    (width.saturating_sub(fixed) / (CELL + 2)).clamp(1, MAX_SPECIMENS_PER_BLOCK)
}

/// With `--digitization-error`: every specimen's numeric summary keys with their estimate,
/// propagated SD and 95 % interval (2.5 % and 97.5 % quantiles of the replicates), one row
/// per specimen and key; a headline alias (`kt`) is left out (its key stands for it). Empty
/// when no outcome carries a propagation.
fn digitization_errors(set: &dyn WrittenSet, outcomes: &[Outcome]) -> String {
    let aliases = set.mechanism().summary_aliases();
    let propagated: Vec<(&str, &comparative::uncertainty::SpecimenUncertainty)> = outcomes
        .iter()
        .filter_map(|o| match o.uncertainty.as_deref() {
            Some(Ok(u)) => Some((o.id.as_str(), u)),
            _ => None,
        })
        .collect();
    let Some((_, first)) = propagated.first() else {
        return String::new();
    };
    let is_alias = |k: &str| aliases.iter().any(|a| a.alias == k);
    let label = |k: &str| match aliases.iter().find(|a| a.key == k) {
        Some(a) => format!("{k} ({})", a.alias),
        None => k.to_owned(),
    };
    let kw = propagated
        .iter()
        .flat_map(|(_, u)| u.keys.iter().map(|k| label(&k.key).len()))
        .max()
        .unwrap_or(3)
        .max(3);
    let iw = propagated
        .iter()
        .map(|(id, _)| id.len())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut s = format!(
        "\ndigitization error ({} replicates): estimate, SD and 95 % interval\n",
        first.replicates
    );
    let _ = writeln!(
        s,
        "{:<iw$}  {:<kw$}  {:>CELL$}  {:>CELL$}  {:>CELL$}  {:>CELL$}",
        "specimen", "key", "estimate", "sd", "q025", "q975"
    );
    let opt = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), format_value);
    for (id, u) in &propagated {
        for k in u.keys.iter().filter(|k| !is_alias(&k.key)) {
            let _ = writeln!(
                s,
                "{id:<iw$}  {:<kw$}  {:>CELL$}  {:>CELL$}  {:>CELL$}  {:>CELL$}",
                label(&k.key),
                format_value(k.estimate),
                opt(k.sd),
                opt(k.q025),
                opt(k.q975),
            );
        }
    }
    s
}

/// One row per specimen.
fn by_specimen(columns: &[(String, String)], outcomes: &[Outcome]) -> String {
    let mut s = String::new();
    let mut buf = String::new();
    for o in outcomes {
        let _ = write!(s, "{:<CELL$}", o.id);
        match &o.result {
            Ok(r) => {
                for (key, _) in columns {
                    s.push_str("  ");
                    push_right(&mut s, cell(&mut buf, r, key), key.len().max(CELL));
                }
            }
            Err(_) => s.push_str("  failed (error on stderr)"),
        }
        s.push('\n');
    }
    s
}

/// One row per key, specimens in columns, `per_block` specimens per block.
fn by_key(columns: &[(String, String)], outcomes: &[Outcome], per_block: usize) -> String {
    let key_w = key_width(columns);
    let mut s = String::new();
    let mut buf = String::new();
    for block in outcomes.chunks(per_block) {
        let _ = write!(s, "\n{:<key_w$}  {:<6}", "specimen", "unit");
        for o in block {
            let _ = write!(s, "  {:>CELL$}", o.id);
        }
        s.push('\n');
        // A key no specimen of the block reports (an output switched off by a parameter,
        // such as the joint reactions) is left out rather than printed as a row of `-`.
        let reported = |key: &str| {
            block.iter().any(|o| match &o.result {
                Ok(r) => r.summary_value(key).is_some() || r.label(key).is_some(),
                Err(_) => true,
            })
        };
        for (key, unit) in columns.iter().filter(|(k, _)| reported(k)) {
            let _ = write!(s, "{key:<key_w$}  {unit:<6}");
            for o in block {
                let text = match &o.result {
                    Ok(r) => cell(&mut buf, r, key),
                    Err(_) => "failed",
                };
                s.push_str("  ");
                push_right(&mut s, text, CELL);
            }
            s.push('\n');
        }
    }
    s
}

/// A summary value or label as text into `buf`, `-` when absent.
fn cell<'a>(buf: &'a mut String, report: &Report, key: &str) -> &'a str {
    buf.clear();
    match (report.summary_value(key), report.label(key)) {
        (Some(v), _) => write_value(buf, v),
        (None, Some(l)) => buf.push_str(l),
        (None, None) => buf.push('-'),
    }
    buf
}

/// Appends `text` right-aligned in `width`.
fn push_right(s: &mut String, text: &str, width: usize) {
    let n = text.chars().count();
    s.extend(std::iter::repeat_n(' ', width.saturating_sub(n)));
    s.push_str(text);
}

/// Four decimals; scientific notation for very large or small magnitudes; rounding noise
/// (below 5e-13) as zero.
///
/// ```
/// use formats::write::table::format_value;
/// assert_eq!(format_value(0.54321), "0.5432");
/// assert_eq!(format_value(2.2e-16), "0.0000");
/// assert_eq!(format_value(3.0e-4), "3.000e-4");
/// ```
pub fn format_value(v: f64) -> String {
    let mut s = String::new();
    write_value(&mut s, v);
    s
}

/// [`format_value`] appended to `out`.
pub fn write_value(out: &mut String, v: f64) {
    if v.abs() < 5e-13 {
        out.push_str("0.0000");
    } else if v.abs() >= 1e6 || v.abs() < 1e-3 {
        let _ = write!(out, "{v:.3e}");
    } else {
        // Integer arithmetic: much faster than `{:.4}` (which may take the exact slow path).
        let scaled = (v.abs() * 1e4).round() as u64;
        let sign = if v < 0.0 { "-" } else { "" };
        let _ = write!(out, "{sign}{}.{:04}", scaled / 10_000, scaled % 10_000);
    }
}

impl<W: Write> Sink for TableSink<W> {
    fn begin_set(&mut self, set: &dyn WrittenSet) -> io::Result<()> {
        self.columns = set
            .summary_quantities()
            .iter()
            .map(|q| {
                let unit = super::csv::output_unit(&q.unit, set).to_owned();
                (q.key.to_string(), unit)
            })
            .collect();
        self.per_block = self.terminal_width.map_or(SPECIMENS_PER_BLOCK, |w| {
            specimens_fitting(w, key_width(&self.columns))
        });
        if !self.first_set {
            writeln!(self.out)?;
        }
        self.first_set = false;
        let species = match (&set.header().species, set.header().species_column) {
            (_, true) => "species per specimen: see the CSV or JSON output",
            (Some(s), false) => s.as_str(),
            (None, false) => "species not given",
        };
        let units = set
            .header()
            .units
            .as_deref()
            .map(|u| format!(", lengths in {u}"))
            .unwrap_or_default();
        writeln!(
            self.out,
            "{}: {} ({species}{units})",
            set.label(),
            set.mechanism().id()
        )?;
        if self.columns.len() <= WIDE_KEYS {
            let mut head = format!("{:<CELL$}", "specimen");
            for (c, _) in &self.columns {
                let w = c.len().max(CELL);
                let _ = write!(head, "  {c:>w$}");
            }
            writeln!(self.out, "{head}")?;
        }
        Ok(())
    }

    fn chunk(&mut self, set: &dyn WrittenSet, outcomes: &[Outcome]) -> io::Result<()> {
        let wide = self.columns.len() <= WIDE_KEYS;
        let (columns, per_block) = (&self.columns, self.per_block);
        let blocks: Vec<String> = outcomes
            .par_chunks(per_block * 16)
            .map(|b| {
                if wide {
                    by_specimen(columns, b)
                } else {
                    by_key(columns, b, per_block)
                }
            })
            .collect();
        for b in blocks {
            self.out.write_all(b.as_bytes())?;
        }
        let errors = digitization_errors(set, outcomes);
        self.out.write_all(errors.as_bytes())
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blocks sized for a terminal fit it: every line of the one-key-per-row layout is
    /// within the width, and every specimen is printed once.
    #[test]
    fn blocks_fit_the_terminal_width() {
        let columns: Vec<(String, String)> = (0..12)
            .map(|i| (format!("bite_force_linkage_key_{i}"), "N".to_owned()))
            .collect();
        let outcomes: Vec<Outcome> = (0..10)
            .map(|i| {
                let mut r = Report::default();
                for (k, _) in &columns {
                    r.push_summary(k.clone(), -1234.5678 * f64::from(i));
                }
                Outcome {
                    id: format!("specimen-{i}"),
                    image: None,
                    species: None,
                    groups: Vec::new(),
                    replicate: None,
                    rest: None,
                    result: Ok(r),
                    uncertainty: None,
                }
            })
            .collect();
        for width in [60, 80, 132, 400] {
            let per_block = specimens_fitting(width, key_width(&columns));
            let text = by_key(&columns, &outcomes, per_block);
            if per_block > 1 {
                for line in text.lines() {
                    assert!(line.chars().count() <= width, "{width}: {line:?}");
                }
            }
            let headers = text.lines().filter(|l| l.starts_with("specimen ")).count();
            assert_eq!(headers, outcomes.len().div_ceil(per_block), "{width}");
            for o in &outcomes {
                assert_eq!(text.matches(o.id.as_str()).count(), 1, "{}", o.id);
            }
        }
    }
}
