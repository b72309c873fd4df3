//! The raw specimens of one input, in file order ([`SpecimenStream`]): read one after
//! another, or, for a one-row-per-specimen CSV, as [`Block`]s of records with the parser
//! that turns them into specimens, so that a caller may parse blocks on several threads.
//! Iterating a stream of blocks parses them in order on the calling thread: both ways give
//! the same specimens and failures, in the same order, ending after the same fatal failure.

use std::sync::Arc;

use crate::blocks::{Block, BlockReader, RecordParser};
use crate::error::Failure;
use crate::set::{Loc, RawSpecimen, SourceFile};

/// Blocks of records, each already cut (or the failure that ended the reading).
pub type Blocks = Box<dyn Iterator<Item = Result<Arc<Block>, Failure>> + Send>;

/// The raw specimens of one input, in file order.
pub enum SpecimenStream {
    /// Specimens read one after another (TOML sets, tpsDig files, long landmark CSVs).
    Serial(Box<dyn Iterator<Item = Result<RawSpecimen, Failure>> + Send>),
    /// Blocks of CSV records and their parser (parameter tables, wide landmark tables).
    Records(RecordStream),
}

impl std::fmt::Debug for SpecimenStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Serial(_) => f.write_str("SpecimenStream::Serial"),
            Self::Records(_) => f.write_str("SpecimenStream::Records"),
        }
    }
}

impl SpecimenStream {
    /// The specimens of `iter`, read one after another.
    pub fn serial(
        iter: impl Iterator<Item = Result<RawSpecimen, Failure>> + Send + 'static,
    ) -> Self {
        Self::Serial(Box::new(iter))
    }

    /// A stream of no specimens.
    pub fn empty() -> Self {
        Self::serial(std::iter::empty())
    }

    /// `copies` streams of this one's specimens, the file read (and each block parsed) once
    /// ([`crate::tee::tee_bounded`]): at most about `cap` specimens are held for the copies
    /// that lag, and one that falls further behind reads `reopen()` on its own.
    pub fn tee(
        self,
        copies: usize,
        cap: usize,
        reopen: Box<dyn Fn() -> SpecimenStream + Send>,
    ) -> Vec<SpecimenStream> {
        match self {
            Self::Serial(iter) => {
                let reopen = move || match reopen() {
                    Self::Serial(iter) => iter,
                    records @ Self::Records(_) => Box::new(records),
                };
                crate::tee::tee_bounded(iter, copies, cap, Box::new(reopen))
                    .into_iter()
                    .map(Self::serial)
                    .collect()
            }
            Self::Records(records) => {
                let (blocks, parser) = records.into_parts();
                let source = Arc::clone(parser.source());
                let reopen = move || -> Blocks {
                    match reopen() {
                        Self::Records(r) => r.into_parts().0,
                        // The same file opened again reads the same way; were it to change
                        // under the run, its specimens are not these.
                        Self::Serial(_) => Box::new(std::iter::once(Err(Failure::fatal(
                            &source,
                            Loc::Unknown,
                            "the file changed while it was read",
                        )))),
                    }
                };
                let cap = cap.div_ceil(crate::blocks::BLOCK_LINES);
                crate::tee::tee_bounded(blocks, copies, cap, Box::new(reopen))
                    .into_iter()
                    .map(|copy| {
                        Self::Records(RecordStream::new(Box::new(copy), Arc::clone(&parser)))
                    })
                    .collect()
            }
        }
    }
}

impl Iterator for SpecimenStream {
    type Item = Result<RawSpecimen, Failure>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::Serial(iter) => iter.next(),
            Self::Records(records) => records.next(),
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        match self {
            Self::Serial(iter) => iter.size_hint(),
            Self::Records(_) => (0, None),
        }
    }
}

/// The blocks of a one-row-per-specimen CSV body and the parser of their records.
pub struct RecordStream {
    blocks: Blocks,
    parser: Arc<dyn RecordParser>,
    /// When iterated: the specimens of the current block not yet given out.
    current: std::vec::IntoIter<Result<RawSpecimen, Failure>>,
    /// When iterated: a fatal failure was given out; nothing more is read.
    ended: bool,
}

impl RecordStream {
    /// The records of `blocks`, parsed by `parser`.
    pub fn new(blocks: Blocks, parser: Arc<dyn RecordParser>) -> Self {
        Self {
            blocks,
            parser,
            current: Vec::new().into_iter(),
            ended: false,
        }
    }

    /// The body that `reader` (its header read) cuts into blocks, parsed by `parser`.
    pub fn read(reader: BlockReader, parser: Arc<dyn RecordParser>) -> Self {
        let source: Arc<SourceFile> = Arc::clone(parser.source());
        let blocks = reader.map(move |b| {
            b.map(Arc::new).map_err(|e| {
                // As the csv reader says it (an I/O error has no position).
                let e = csv::Error::from(e);
                Failure::fatal(&source, Loc::Unknown, format!("unreadable CSV: {e}"))
            })
        });
        Self::new(Box::new(blocks), parser)
    }

    /// The blocks and the parser, for a caller that parses the blocks itself (call before
    /// iterating).
    pub fn into_parts(self) -> (Blocks, Arc<dyn RecordParser>) {
        (self.blocks, self.parser)
    }

    /// `parser` in place of this stream's, given the old one (an `[input]` table applied
    /// to each record's specimen).
    pub fn map_parser(
        self,
        f: impl FnOnce(Arc<dyn RecordParser>) -> Arc<dyn RecordParser>,
    ) -> Self {
        Self::new(self.blocks, f(self.parser))
    }
}

impl Iterator for RecordStream {
    type Item = Result<RawSpecimen, Failure>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(item) = self.current.next() {
                return Some(item);
            }
            if self.ended {
                return None;
            }
            let block = match self.blocks.next()? {
                Ok(block) => block,
                Err(f) => {
                    self.ended = true;
                    return Some(Err(f));
                }
            };
            let items = block.specimens(self.parser.as_ref());
            self.ended = crate::blocks::ends_reading(&items);
            self.current = items.into_iter();
        }
    }
}
