//! Writers: readable table, CSV and JSON. They read only [`Report`]s and set labels, never a
//! particular mechanism.
//!
//! [`Report`]: linkage_core::report::Report

pub mod csv;
pub mod json;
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
