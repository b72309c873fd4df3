//! Line endings made `\n` before a CSV parser sees them: the csv crate counts lines only at
//! `\n` bytes it consumes, and with CRLF (Windows spreadsheets) it consumes a record's `\n`
//! only when it reads the next, so its line numbers run behind the file's
//! (BurntSushi/rust-csv#395); CR-only files would have one line. Errors must name the line a
//! user opens ([`crate::record_line`]).

use std::io::{self, Read};

/// Reads `inner` with every `\r\n` and lone `\r` turned into `\n`, and a last line ended.
///
/// ```
/// use std::io::Read;
/// let mut out = String::new();
/// formats::line_endings::Lf::new(&b"a,b\r\n\r\nc\rd\n"[..]).read_to_string(&mut out).unwrap();
/// assert_eq!(out, "a,b\n\nc\nd\n");
/// let mut out = String::new();
/// formats::line_endings::Lf::new(&b"a\nb"[..]).read_to_string(&mut out).unwrap();
/// assert_eq!(out, "a\nb\n");
/// ```
#[derive(Debug)]
pub struct Lf<R> {
    inner: R,
    /// The last byte read was a `\r` (already given out as `\n`): a `\n` next is dropped.
    after_cr: bool,
    /// The last byte given out, if any (a last line without its end gets one).
    last: Option<u8>,
    /// Bytes read from `inner` that hold a `\r`, kept while they are converted.
    raw: Vec<u8>,
    /// Bytes ready to give out, from `at` on.
    ready: Vec<u8>,
    at: usize,
}

impl<R: Read> Lf<R> {
    /// A reader of `inner` with `\n` line endings.
    pub fn new(inner: R) -> Self {
        Self {
            inner,
            after_cr: false,
            last: None,
            raw: Vec::new(),
            ready: Vec::with_capacity(1 << 16),
            at: 0,
        }
    }
}

impl<R: Read> Read for Lf<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() {
            return Ok(0);
        }
        while self.at == self.ready.len() {
            // The common LF file: read straight into `buf`, with no copy, when the bytes hold
            // no `\r` (and the last one read was none).
            let n = self.inner.read(buf)?;
            if n > 0 && !self.after_cr && !buf[..n].contains(&b'\r') {
                self.last = Some(buf[n - 1]);
                return Ok(n);
            }
            if self.raw.len() < n {
                self.raw.resize(n, 0);
            }
            self.raw[..n].copy_from_slice(&buf[..n]);
            self.ready.clear();
            self.at = 0;
            if n == 0 {
                match self.last {
                    Some(b) if b != b'\n' => self.ready.push(b'\n'),
                    _ => return Ok(0),
                }
            }
            for &b in &self.raw[..n] {
                if b == b'\n' && std::mem::take(&mut self.after_cr) {
                    continue;
                }
                self.after_cr = b == b'\r';
                let b = if self.after_cr { b'\n' } else { b };
                self.ready.push(b);
            }
            self.last = self.ready.last().copied().or(self.last);
        }
        let n = buf.len().min(self.ready.len() - self.at);
        buf[..n].copy_from_slice(&self.ready[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One byte at a time, so that every `\r\n` is split across reads.
    struct Trickle<'a>(&'a [u8]);

    impl Read for Trickle<'_> {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            let Some((first, rest)) = self.0.split_first() else {
                return Ok(0);
            };
            buf[0] = *first;
            self.0 = rest;
            Ok(1)
        }
    }

    #[test]
    fn every_ending_becomes_one_newline_even_split_across_reads() {
        let text = b"h\r\n1\r\r\n2\r3\n\r\n";
        let mut whole = String::new();
        Lf::new(&text[..]).read_to_string(&mut whole).unwrap();
        assert_eq!(whole, "h\n1\n\n2\n3\n\n");
        let mut trickled = String::new();
        Lf::new(Trickle(text))
            .read_to_string(&mut trickled)
            .unwrap();
        assert_eq!(trickled, whole);
    }
}
