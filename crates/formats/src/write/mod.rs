//! Writers: what a run's results look like on disk and on stdout, as a library, so a script
//! writes them exactly as `jawlink` does. Each writer documents the columns or keys it
//! writes; those are a contract (new ones are added at the end, none is renamed). Writers
//! never print and never know which mechanism they write: they return `io::Result`s and
//! read [`Report`]s.
//!
//! - [`table`]: the readable summary of `run` on stdout, one block per set.
//! - [`csv`]: `summary.csv`, `steps.csv` and `summary-long.csv` (and `run --format csv`).
//! - [`json`]: the JSON document of `run --format json`.
//! - [`uncertainty`]: `uncertainty.csv` and the JSON `uncertainty` block.
//! - [`kinematics`]: the outputs of `jawlink kinematics` (frames, summary, strikes, groups,
//!   JSON).
//!
//! The specimen writers are [`Sink`]s: they receive a run set by set ([`WrittenSet`]) and
//! chunk by chunk ([`Outcome`]s in input order), and write as they go.
//!
//! A script writes a set's `summary.csv` from reports it holds, exactly as `jawlink run`
//! does (here a caliper set of a one-quantity mechanism: one specimen ran, one failed):
//!
//! ```
//! use std::sync::Arc;
//! use formats::set::{At, Loc, SetHeader, SourceFile};
//! use formats::write::csv::{CsvKind, CsvSink};
//! use formats::write::{Outcome, Sink, WrittenSet};
//! use formats::Failure;
//! use linkage_core::mechanism::*;
//! use linkage_core::report::Report;
//!
//! /// The opercular four-bar's KT, from calipers (the mechanism is the script's own).
//! struct Kt;
//! static KT: [Quantity; 1] = [Quantity::new("kt", "1", "kinematic transmission", None)];
//! impl Mechanism for Kt {
//!     fn id(&self) -> &str { "opercular-kt" }
//!     fn description(&self) -> &str { "KT of the opercular four-bar" }
//!     fn landmarks(&self) -> &[LandmarkDef] { &[] }
//!     fn parameters(&self) -> &[ParameterDef] { &[] }
//!     fn summary_quantities(&self) -> &[Quantity] { &KT }
//!     fn step_quantities(&self) -> &[Quantity] { &[] }
//!     fn simulate(&self, _: &Specimen) -> Result<Report, MechanismError> { Ok(Report::default()) }
//! }
//!
//! /// A set as the writers see it: a header and the mechanism.
//! struct Calipers(SetHeader);
//! impl WrittenSet for Calipers {
//!     fn header(&self) -> &SetHeader { &self.0 }
//!     fn mechanism(&self) -> &dyn Mechanism { &Kt }
//! }
//!
//! let source = SourceFile::streamed("calipers.csv");
//! let mut header = SetHeader::new(source.clone(), At::new("opercular-kt".into(), Loc::Unknown));
//! header.species = Some("Lepomis gibbosus".into());
//! header.units = Some("mm".into());
//! let sets = [Calipers(header)];
//! let set = &sets[0];
//!
//! let outcome = |id: &str, result| Outcome {
//!     id: id.into(),
//!     image: None,
//!     species: None,
//!     groups: Vec::new(),
//!     replicate: None,
//!     rest: None,
//!     result,
//!     uncertainty: None,
//! };
//! let mut report = Report::default();
//! report.summary.push(("kt".into(), 0.25));
//! let failed = Failure::new(&source, Loc::Unknown, "the linkage does not assemble").for_specimen("f2");
//! let outcomes = [outcome("f1", Ok(report)), outcome("f2", Err(failed))];
//!
//! let mut csv = CsvSink::new(Vec::new(), CsvKind::Summary, &sets, None).unwrap();
//! csv.begin_set(set).unwrap();
//! csv.chunk(set, &outcomes).unwrap();
//! csv.finish().unwrap();
//! let text = String::from_utf8(csv.into_inner()).unwrap();
//! assert_eq!(
//!     text,
//!     "set,specimen,species,mechanism,kt,units,status,error\n\
//!      calipers.csv,f1,Lepomis gibbosus,opercular-kt,0.25,mm,ok,\n\
//!      calipers.csv,f2,Lepomis gibbosus,opercular-kt,,mm,failed,the linkage does not assemble\n"
//! );
//! ```
//! - The helpers below: [`number`] and [`csv_field`], the CSV cells every writer uses.
//!
//! [`Report`]: linkage_core::report::Report

pub mod csv;
pub mod json;
pub mod kinematics;
mod outcome;
pub mod table;
pub mod uncertainty;

use std::io;

pub use outcome::{Outcome, WrittenSet};

/// Something that receives a run's results set by set, chunk by chunk.
pub trait Sink {
    /// A new set starts.
    fn begin_set(&mut self, set: &dyn WrittenSet) -> io::Result<()>;
    /// Outcomes of the current set, in input order.
    fn chunk(&mut self, set: &dyn WrittenSet, outcomes: &[Outcome]) -> io::Result<()>;
    /// A failure that concerns a set as a whole (no outcome carries it).
    fn set_failure(&mut self, failure: &crate::Failure) -> io::Result<()> {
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
/// formats::write::number(&mut out, 0.1);
/// out.push(b' ');
/// formats::write::number(&mut out, 2.5e16);
/// out.push(b' ');
/// formats::write::number(&mut out, f64::NAN);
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
