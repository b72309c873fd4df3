//! Writers: readable table, CSV and JSON. They read only [`Report`]s and set labels, never a
//! particular mechanism.
//!
//! [`Report`]: linkage_core::report::Report

pub mod csv;
pub mod json;
pub mod kinematics;
pub mod table;

use std::io;

use crate::pipeline::Outcome;
use crate::validation::PreparedSet;

/// Output format of `run` and `survey` on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutputFormat {
    /// Aligned, readable columns.
    Table,
    /// Comma-separated values (the `summary.csv` layout).
    Csv,
    /// The JSON document described in `docs/specimen-sets.md`.
    Json,
}

/// Something that receives a run's results set by set, chunk by chunk.
pub trait Sink {
    /// A new set starts.
    fn begin_set(&mut self, set: &PreparedSet) -> io::Result<()>;
    /// Outcomes of the current set, in input order.
    fn chunk(&mut self, set: &PreparedSet, outcomes: &[Outcome]) -> io::Result<()>;
    /// A failure that concerns a set as a whole (no outcome carries it).
    fn set_failure(&mut self, failure: &formats::Failure) -> io::Result<()> {
        let _ = failure;
        Ok(())
    }
    /// The run is over.
    fn finish(&mut self) -> io::Result<()>;
}

/// Keys in first-seen order without repeats.
pub fn union_keys<'a>(lists: impl IntoIterator<Item = Vec<&'a str>>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for list in lists {
        for k in list {
            if !out.iter().any(|o| o == k) {
                out.push(k.to_owned());
            }
        }
    }
    out
}

/// A row's grouping cells in a table's column order (`table`), each after a comma: the value
/// of each column the row's set has (`own`, whose values are `values`), else empty.
pub fn grouping_cells(out: &mut Vec<u8>, table: &[String], own: &[String], values: &[String]) {
    for g in table {
        out.push(b',');
        if let Some(v) = own.iter().position(|c| c == g).and_then(|i| values.get(i)) {
            csv_field(out, v);
        }
    }
}

/// A number for CSV: the shortest form that reads back to the same `f64` (zmij), with a
/// positive exponent written without its `+` (`1e16`, as ryu and Rust's `{}` write it);
/// nothing for a non-finite value.
///
/// ```
/// let mut out = Vec::new();
/// jawlink::writers::number(&mut out, 0.1);
/// out.push(b' ');
/// jawlink::writers::number(&mut out, 2.5e16);
/// out.push(b' ');
/// jawlink::writers::number(&mut out, f64::NAN);
/// assert_eq!(out, b"0.1 2.5e16 ");
/// ```
pub fn number(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        let mut buffer = zmij::Buffer::new();
        let text = buffer.format_finite(v).as_bytes();
        // Only numbers from 1e16 up are written with a positive exponent.
        let plus = (v.abs() >= 1e15)
            .then(|| text.iter().position(|&b| b == b'+'))
            .flatten();
        match plus {
            None => out.extend_from_slice(text),
            Some(plus) => {
                out.extend_from_slice(&text[..plus]);
                out.extend_from_slice(&text[plus + 1..]);
            }
        }
    }
}

/// A CSV field, quoted when needed.
pub fn csv_field(out: &mut Vec<u8>, s: &str) {
    let special = |b: &u8| matches!(b, b',' | b'"' | b'\n' | b'\r');
    if s.as_bytes().iter().any(special) || s.starts_with(' ') || s.ends_with(' ') {
        out.push(b'"');
        out.extend_from_slice(s.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(s.as_bytes());
    }
}
