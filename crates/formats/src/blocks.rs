//! A CSV body cut into blocks of whole records, so that the records of a one-row-per-specimen
//! table (a parameter table, a wide landmark table) can be turned into specimens on several
//! threads while one thread reads the file.
//!
//! The cutting thread only finds where records end. Without a `"` in the bytes every `\n`
//! ends a record, a blank line or a `#` comment, so a block ends at its
//! [`BLOCK_LINES`]-th `\n`; bytes holding a quote are scanned with the csv crate's own
//! state machine (`csv-core`, configured as [`crate::csv_reader`] is), so that a quoted
//! field's line breaks never split its record. Either way a block starts where the csv
//! reader would start a record, and a block read by a [`crate::csv_reader`] of its own gives
//! the records (and, offset by [`Block::lines_before`], the line numbers) that reading the
//! whole file gives. Where a block ends depends on the bytes only, so a file read twice is
//! cut the same way (a copy of a [`crate::tee`] that reads the file again skips blocks).
//!
//! ```
//! use std::io::Read;
//! let text = "specimen,x\n# a comment\na,1\n\"b\nc\",2\n";
//! let mut reader = formats::blocks::BlockReader::new(Box::new(text.as_bytes()));
//! assert_eq!(reader.header().unwrap(), b"specimen,x\n");
//! let blocks: Vec<_> = reader.collect::<Result<_, _>>().unwrap();
//! assert_eq!(blocks.len(), 1);
//! assert_eq!(blocks[0].lines_before(), 1);
//! ```

use std::io::{self, Read};
use std::sync::{Arc, OnceLock};

use csv::ByteRecord;

use crate::error::{Failure, Severity};
use crate::set::{RawSpecimen, SourceFile};

/// The lines a block holds (more when a quoted field's line breaks carry its last record
/// past them; fewer at the end of the file). 128 rows are a few kB of a caliper table and
/// some 50 kB of a 25-landmark wide table: enough work per block to be worth a hand-over,
/// small enough that a chunk of the pipeline spreads over every worker.
pub const BLOCK_LINES: usize = 128;

/// How much is read from the file at a time.
const READ: usize = 1 << 16;

/// Whole records of a CSV body, as [`BlockReader`] cut them.
#[derive(Debug)]
pub struct Block {
    /// The bytes, line endings made `\n` ([`crate::line_endings`]).
    bytes: Vec<u8>,
    /// The lines of the file before the block.
    lines_before: usize,
    /// The block's specimens once parsed for several readers of one stream
    /// ([`Block::specimens`]).
    parsed: OnceLock<Vec<Result<RawSpecimen, Failure>>>,
}

impl Block {
    /// The lines of the file before the block (its first line is this plus one).
    pub fn lines_before(&self) -> usize {
        self.lines_before
    }

    /// The bytes of the block's records.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The block's specimens as `parser` reads them ([`parse`]). A block with one holder is
    /// parsed for it; a block several copies of a stream hold ([`crate::tee`]) is parsed once,
    /// by the first to need it, and lent to each.
    pub fn parse_with(self: Arc<Self>, parser: &dyn RecordParser) -> Parsed {
        match Arc::try_unwrap(self) {
            Ok(mut block) => Parsed::Own(match block.parsed.take() {
                Some(parsed) => parsed,
                None => parse(parser, &block),
            }),
            Err(shared) => {
                shared.parsed.get_or_init(|| parse(parser, &shared));
                Parsed::Shared(shared)
            }
        }
    }

    /// [`Block::parse_with`], the specimens owned (cloned from a shared block).
    pub fn specimens(
        self: Arc<Self>,
        parser: &dyn RecordParser,
    ) -> Vec<Result<RawSpecimen, Failure>> {
        match self.parse_with(parser) {
            Parsed::Own(items) => items,
            Parsed::Shared(block) => block.items().to_vec(),
        }
    }

    /// The specimens parsed and kept for every holder (empty before [`Block::parse_with`]
    /// found the block shared).
    pub fn items(&self) -> &[Result<RawSpecimen, Failure>] {
        self.parsed.get().map_or(&[], Vec::as_slice)
    }
}

/// A block's specimens for one of its readers ([`Block::parse_with`]).
#[derive(Debug)]
pub enum Parsed {
    /// Its own: nobody else reads the block.
    Own(Vec<Result<RawSpecimen, Failure>>),
    /// Kept in the block for every copy of the stream that reads it ([`Block::items`]).
    Shared(Arc<Block>),
}

impl Parsed {
    /// The specimens, in file order.
    pub fn items(&self) -> &[Result<RawSpecimen, Failure>] {
        match self {
            Self::Own(items) => items,
            Self::Shared(block) => block.items(),
        }
    }
}

/// Turns one CSV record into a specimen: the part of a one-row-per-specimen reader that
/// depends on the record alone, shared by the threads that parse blocks.
pub trait RecordParser: Send + Sync {
    /// The file read.
    fn source(&self) -> &Arc<SourceFile>;

    /// The specimen of `record`, read at 1-based `line`; `None` when the row is not read
    /// (another mechanism's row of a table split by its `mechanism` column). A failure of
    /// [`Severity::Fatal`] ends the reading of the file.
    fn specimen(&self, record: &ByteRecord, line: usize) -> Option<Result<RawSpecimen, Failure>>;
}

/// The specimens of `block`'s records, in order, up to and including the first fatal
/// failure (the file is not read past it). Blank rows (`,,,`) are skipped as the serial
/// readers skip them.
pub fn parse(parser: &dyn RecordParser, block: &Block) -> Vec<Result<RawSpecimen, Failure>> {
    PARSING.with_borrow_mut(|parsing| {
        parsing.core.reset();
        let mut input = &block.bytes[..];
        let mut out = Vec::with_capacity(BLOCK_LINES);
        while let Some((record, at)) = parsing.next_record(&mut input) {
            if record.iter().all(|c| c.trim_ascii().is_empty()) {
                continue;
            }
            // As [`crate::record_line`]: the reader stands at the start of the next line.
            let line = (block.lines_before + at as usize).saturating_sub(1).max(1);
            let Some(item) = parser.specimen(record, line) else {
                continue;
            };
            let fatal = matches!(&item, Err(f) if f.severity == Severity::Fatal);
            out.push(item);
            if fatal {
                break;
            }
        }
        out
    })
}

thread_local! {
    /// Each thread's record reader: building a `csv-core` reader builds its state machine,
    /// which costs more than reading a block's records.
    static PARSING: std::cell::RefCell<Parsing> = std::cell::RefCell::new(Parsing {
        core: core_reader(),
        fields: vec![0; 1024],
        ends: vec![0; 64],
        record: ByteRecord::new(),
    });
}

/// A record reader over bytes in memory, reading as the csv crate's reader does.
struct Parsing {
    core: csv_core::Reader,
    /// The current record's field bytes and field ends, as `csv-core` writes them.
    fields: Vec<u8>,
    ends: Vec<usize>,
    record: ByteRecord,
}

impl Parsing {
    /// The next record of `input` (advanced past it) and the line the reader stands on
    /// after it (1-based, counted from the first of `input`), `None` at its end.
    fn next_record(&mut self, input: &mut &[u8]) -> Option<(&ByteRecord, u64)> {
        use csv_core::ReadRecordResult as R;
        let (mut outlen, mut endlen) = (0, 0);
        loop {
            let (result, nin, nout, nend) =
                self.core
                    .read_record(input, &mut self.fields[outlen..], &mut self.ends[endlen..]);
            *input = &input[nin..];
            outlen += nout;
            endlen += nend;
            match result {
                // All of `input` was read: read again with none, which ends a last record.
                R::InputEmpty => {}
                R::OutputFull => self.fields.resize(self.fields.len() * 2, 0),
                R::OutputEndsFull => self.ends.resize(self.ends.len() * 2, 0),
                R::Record => break,
                R::End => return None,
            }
        }
        self.record.clear();
        let mut start = 0;
        for &end in &self.ends[..endlen] {
            self.record.push_field(&self.fields[start..end]);
            start = end;
        }
        Some((&self.record, self.core.line()))
    }
}

/// Whether reading stops after `items` (their last is a fatal failure).
pub fn ends_reading(items: &[Result<RawSpecimen, Failure>]) -> bool {
    matches!(items.last(), Some(Err(f)) if f.severity == Severity::Fatal)
}

/// Cuts a CSV stream into its header and [`Block`]s of whole records.
pub struct BlockReader {
    input: crate::line_endings::Lf<Box<dyn Read + Send>>,
    /// Bytes read and not yet cut off; `pending[0]` starts a record.
    pending: Vec<u8>,
    /// The file's lines before `pending`.
    lines_before: usize,
    /// Of `pending`: bytes scanned by `core` for record ends, and the `\n`s among them.
    scanned: usize,
    scanned_lines: usize,
    /// Whether `pending` holds a quote before its cut (scanned by `core`).
    quoted: bool,
    /// The csv crate's record state machine, configured as [`crate::csv_reader`].
    core: csv_core::Reader,
    /// The input has ended.
    eof: bool,
    /// Reading failed: the error, given out after the records read before it.
    error: Option<io::Error>,
    /// The error was given out; nothing more is read.
    failed: bool,
}

impl std::fmt::Debug for BlockReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BlockReader")
            .field("lines_before", &self.lines_before)
            .finish_non_exhaustive()
    }
}

impl BlockReader {
    /// A reader of `input`, any line endings.
    pub fn new(input: Box<dyn Read + Send>) -> Self {
        Self {
            input: crate::line_endings::Lf::new(input),
            pending: Vec::new(),
            lines_before: 0,
            scanned: 0,
            scanned_lines: 0,
            quoted: false,
            core: core_reader(),
            eof: false,
            error: None,
            failed: false,
        }
    }

    /// The bytes up to the end of the first record (the header, with the blank and `#`
    /// lines before it); all of them when the input holds no record. Call once, first.
    pub fn header(&mut self) -> io::Result<Vec<u8>> {
        let end = loop {
            match self.scan(0)? {
                Some(end) => break end,
                None if self.eof => break self.pending.len(),
                None => self.fill()?,
            }
        };
        Ok(self.cut(end))
    }

    /// The rest of the input as bytes (for readers that read it as one stream: the long
    /// landmark layout).
    pub fn into_reader(self) -> impl Read + Send {
        io::Cursor::new(self.pending).chain(self.input)
    }

    /// Reads more of the input into `pending`.
    fn fill(&mut self) -> io::Result<()> {
        let len = self.pending.len();
        self.pending.resize(len + READ, 0);
        let n = loop {
            match self.input.read(&mut self.pending[len..]) {
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                other => break other,
            }
        };
        self.pending
            .truncate(len + n.as_ref().copied().unwrap_or(0));
        self.eof = n? == 0;
        Ok(())
    }

    /// Scans `pending` with `core` from where it stopped: the end of the first record that
    /// ends after at least `lines` lines of `pending`, when the bytes read hold one.
    fn scan(&mut self, lines: usize) -> io::Result<Option<usize>> {
        let (mut fields, mut ends) = ([0u8; 1024], [0usize; 64]);
        loop {
            let input = &self.pending[self.scanned..];
            let (result, nin, _, _) = self.core.read_record(input, &mut fields, &mut ends);
            self.scanned_lines += bytecount(&input[..nin]);
            self.scanned += nin;
            match result {
                csv_core::ReadRecordResult::Record => {
                    if self.scanned_lines >= lines {
                        return Ok(Some(self.scanned));
                    }
                }
                csv_core::ReadRecordResult::InputEmpty if self.eof && nin == 0 => {
                    // The end of the input ends a last record (the csv reader does so too).
                    let (result, _, _, _) = self.core.read_record(&[], &mut fields, &mut ends);
                    return Ok(match result {
                        csv_core::ReadRecordResult::Record => Some(self.scanned),
                        _ => None,
                    });
                }
                csv_core::ReadRecordResult::InputEmpty => return Ok(None),
                csv_core::ReadRecordResult::OutputFull
                | csv_core::ReadRecordResult::OutputEndsFull => {}
                csv_core::ReadRecordResult::End => return Ok(None),
            }
        }
    }

    /// Takes `pending[..end]` off, counting its lines.
    fn cut(&mut self, end: usize) -> Vec<u8> {
        let bytes = self.pending[..end].to_vec();
        self.pending.drain(..end);
        self.lines_before += bytecount(&bytes);
        self.scanned = 0;
        self.scanned_lines = 0;
        self.quoted = false;
        self.core.reset();
        bytes
    }

    /// The next block's end in `pending`, reading as needed; `None` at the end of input.
    fn next_end(&mut self) -> io::Result<Option<usize>> {
        loop {
            if !self.quoted {
                match nth_newline(&self.pending, BLOCK_LINES) {
                    Some(end) if !self.pending[..end].contains(&b'"') => return Ok(Some(end)),
                    Some(_) => self.quoted = true,
                    None if self.eof => {
                        if !self.pending.contains(&b'"') {
                            return Ok((!self.pending.is_empty()).then_some(self.pending.len()));
                        }
                        self.quoted = true;
                    }
                    None => {
                        self.fill()?;
                        continue;
                    }
                }
            }
            if let Some(end) = self.scan(BLOCK_LINES)? {
                return Ok(Some(end));
            }
            if self.eof {
                return Ok((!self.pending.is_empty()).then_some(self.pending.len()));
            }
            self.fill()?;
        }
    }
}

impl Iterator for BlockReader {
    type Item = io::Result<Block>;

    fn next(&mut self) -> Option<io::Result<Block>> {
        if self.failed {
            return None;
        }
        let lines_before = self.lines_before;
        if let Some(e) = self.error.take() {
            self.failed = true;
            return Some(Err(e));
        }
        match self.next_end() {
            Ok(Some(end)) => Some(Ok(Block {
                bytes: self.cut(end),
                lines_before,
                parsed: OnceLock::new(),
            })),
            Ok(None) => None,
            Err(e) => {
                // The records read whole before the error are given out first, as the csv
                // reader gives them.
                let mut end = None;
                while let Ok(Some(at)) = self.scan(0) {
                    end = Some(at);
                }
                match end {
                    Some(end) => {
                        self.error = Some(e);
                        Some(Ok(Block {
                            bytes: self.cut(end),
                            lines_before,
                            parsed: OnceLock::new(),
                        }))
                    }
                    None => {
                        self.failed = true;
                        Some(Err(e))
                    }
                }
            }
        }
    }
}

/// A `csv-core` reader as [`crate::csv_reader`] configures the csv crate's.
fn core_reader() -> csv_core::Reader {
    csv_core::ReaderBuilder::new().comment(Some(b'#')).build()
}

/// The number of `\n` bytes.
fn bytecount(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

/// The position just after the `n`-th `\n` of `bytes` (counted 64 bytes at a time, which
/// the compiler vectorizes, then found in the chunk that holds it).
fn nth_newline(bytes: &[u8], n: usize) -> Option<usize> {
    let mut seen = 0;
    for (c, chunk) in bytes.chunks(64).enumerate() {
        let here = bytecount(chunk);
        if seen + here < n {
            seen += here;
            continue;
        }
        let mut i = 0;
        while seen < n {
            i += chunk[i..].iter().position(|&b| b == b'\n')? + 1;
            seen += 1;
        }
        return Some(c * 64 + i);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keeps each record's cells (joined by `|`, as the id) and line.
    struct Capture(Arc<SourceFile>);

    impl RecordParser for Capture {
        fn source(&self) -> &Arc<SourceFile> {
            &self.0
        }

        fn specimen(
            &self,
            record: &ByteRecord,
            line: usize,
        ) -> Option<Result<RawSpecimen, Failure>> {
            let cells: Vec<String> = record
                .iter()
                .map(|c| String::from_utf8_lossy(c).into_owned())
                .collect();
            Some(Ok(RawSpecimen {
                id: cells.join("|"),
                loc: crate::set::Loc::Line(line),
                ..RawSpecimen::default()
            }))
        }
    }

    /// Every record of `text` that is not blank, with its line: as the csv crate reads the
    /// whole text, or as blocks parse it (the header as a record of its own).
    fn records(text: &[u8], blocks: bool) -> Vec<(String, crate::set::Loc)> {
        let source = SourceFile::streamed("t.csv");
        let parser = Capture(Arc::clone(&source));
        let pairs = |items: Vec<Result<RawSpecimen, Failure>>| {
            items.into_iter().map(|r| {
                let r = r.unwrap();
                (r.id, r.loc)
            })
        };
        if !blocks {
            let mut reader = crate::csv_reader(Box::new(text.to_vec().leak() as &[u8]));
            let header = reader.byte_headers().unwrap().clone();
            let mut items = Vec::new();
            if !header.iter().all(|c| c.trim_ascii().is_empty()) {
                items.extend(parser.specimen(&header, crate::csv_header_line(&reader)));
            }
            let mut record = ByteRecord::new();
            while crate::read_filled(&mut reader, &mut record).unwrap() {
                items.extend(parser.specimen(&record, crate::record_line(&reader)));
            }
            return pairs(items).collect();
        }
        let mut reader = BlockReader::new(Box::new(text.to_vec().leak() as &[u8]));
        let header = reader.header().unwrap();
        // The header as `open` reads it: by a csv reader of its own bytes.
        let mut before = bytecount(&header);
        let mut out = records(&header, false);
        for block in reader {
            let block = Arc::new(block.unwrap());
            assert_eq!(block.lines_before(), before);
            before += bytecount(block.bytes());
            out.extend(pairs(block.specimens(&parser)));
        }
        out
    }

    /// Every CSV file under `dir`.
    fn csv_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                csv_files(&path, out);
            } else if path.extension().is_some_and(|e| e == "csv") {
                out.push(path);
            }
        }
    }

    #[test]
    fn blocks_read_every_bundled_csv_as_the_csv_reader_does() {
        let mut files = Vec::new();
        csv_files(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures"),
            &mut files,
        );
        assert!(files.len() > 10, "{files:?}");
        for file in files {
            let text = std::fs::read(&file).unwrap();
            let whole = records(&text, false);
            assert!(!whole.is_empty(), "{}", file.display());
            assert_eq!(records(&text, true), whole, "{}", file.display());
        }
    }

    #[test]
    fn blocks_give_the_records_and_lines_of_the_whole_file() {
        let mut texts: Vec<Vec<u8>> = vec![
            b"".to_vec(),
            b"a,b".to_vec(),
            b"# only a comment\n".to_vec(),
            b"a,b\n1,2".to_vec(),
            b"\n\n# c \"quoted\n a,b\r\n1,\"x\r\ny\"\r\n\r\n2,3\r4,5".to_vec(),
        ];
        // Long files: quoted line breaks, comments with a lone quote, blank lines and
        // mid-field quotes, across many block ends.
        for variant in 0..4 {
            let mut t = String::from("# head\nspecimen,v\n");
            for i in 0..1000 {
                match (i + variant) % 7 {
                    0 => t.push_str(&format!("\"s{i}\nnext\",\"1\"\"{i}\"\n")),
                    1 => t.push_str("# a \"comment\n"),
                    2 => t.push('\n'),
                    3 => t.push_str(&format!("s{i},a\"b\n")),
                    4 if variant == 3 => t.push_str(&format!("s{i},{i}\r\n")),
                    _ => t.push_str(&format!("s{i},{i}\n")),
                }
            }
            texts.push(t.into_bytes());
        }
        let plain: String = (0..1000).map(|i| format!("s{i},{i}\n")).collect();
        texts.push(format!("specimen,v\n{plain}").into_bytes());
        for text in &texts {
            assert_eq!(
                records(text, true),
                records(text, false),
                "{}",
                String::from_utf8_lossy(text)
            );
        }
    }

    #[test]
    fn blocks_are_cut_the_same_whatever_the_reads() {
        /// A reader that gives one byte at a time.
        struct Trickle(Vec<u8>, usize);
        impl Read for Trickle {
            fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
                if self.1 == self.0.len() || buf.is_empty() {
                    return Ok(0);
                }
                buf[0] = self.0[self.1];
                self.1 += 1;
                Ok(1)
            }
        }
        let text: String = (0..700)
            .map(|i| match i % 5 {
                0 => format!("\"q{i}\n\",1\n"),
                _ => format!("s{i},{i}\n"),
            })
            .collect();
        let text = format!("specimen,v\n{text}");
        let cuts = |r: Box<dyn Read + Send>| {
            let mut r = BlockReader::new(r);
            r.header().unwrap();
            r.map(|b| b.unwrap().lines_before()).collect::<Vec<_>>()
        };
        let fast = cuts(Box::new(io::Cursor::new(text.clone().into_bytes())));
        assert!(fast.len() > 4, "{fast:?}");
        assert_eq!(cuts(Box::new(Trickle(text.into_bytes(), 0))), fast);
    }
}
