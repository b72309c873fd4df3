//! One read of a file, several consumers: the specimens of a mapped landmark file are read
//! (and parsed) once, and every mechanism of the map replays them.
//!
//! A landmark file's [`RawSpecimen`](crate::set::RawSpecimen)s do not depend on the
//! mechanism they will be resolved against (the map is applied when a specimen is checked
//! against its mechanism), so the streams of a map's mechanisms are copies of one stream.
//! Items are pulled from the source by whichever copy first needs them and kept until every
//! copy has passed them: copies consumed one after another (as `jawlink run` does, set by
//! set) hold the file's specimens in memory, copies consumed together hold only the
//! distance between the fastest and the slowest. [`tee_bounded`] caps what is held: a copy
//! that falls further behind than the cap reads the file again on its own (a re-read costs
//! the parse, not the memory of a whole study).
//!
//! ```
//! let source = vec![1, 2, 3].into_iter();
//! let mut copies = formats::tee::tee(source, 2);
//! let second = copies.pop().unwrap();
//! let first = copies.pop().unwrap();
//! assert_eq!(first.collect::<Vec<_>>(), [1, 2, 3]);
//! assert_eq!(second.collect::<Vec<_>>(), [1, 2, 3]);
//! ```

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

/// How a copy that fell too far behind gets its own stream: the source opened afresh.
type Reopen<I> = Box<dyn Fn() -> I + Send>;

/// The state shared by the copies of one stream.
struct Shared<I: Iterator> {
    source: I,
    /// Items not yet passed by every attached copy; `buffer[0]` is item number `offset`.
    buffer: VecDeque<I::Item>,
    offset: usize,
    /// How far each copy has read (`usize::MAX` once it is dropped or detached: it no longer
    /// holds items back).
    positions: Vec<usize>,
    /// Copies that read their own, reopened source.
    detached: Vec<bool>,
    /// The most items held; with no `reopen`, unbounded.
    cap: usize,
    reopen: Option<Reopen<I>>,
}

impl<I: Iterator> Shared<I>
where
    I::Item: Clone,
{
    /// Item `at` for copy `copy`, pulling from the source as needed and dropping what every
    /// copy has passed.
    fn next_for(&mut self, copy: usize, at: usize) -> Option<I::Item> {
        while self.offset + self.buffer.len() <= at {
            let item = self.source.next()?;
            self.buffer.push_back(item);
            self.detach_laggards(copy);
        }
        self.positions[copy] = at + 1;
        // The last copy to need an item takes it rather than a clone.
        if at == self.offset && self.positions.iter().all(|&p| p > at) {
            self.offset += 1;
            return self.buffer.pop_front();
        }
        let item = self.buffer.get(at - self.offset).cloned();
        self.trim();
        item
    }
}

impl<I: Iterator> Shared<I> {
    /// Drops the items every copy has passed.
    fn trim(&mut self) {
        let slowest = self.positions.iter().copied().min().unwrap_or(usize::MAX);
        while self.offset < slowest && self.buffer.pop_front().is_some() {
            self.offset += 1;
        }
    }

    /// Over the cap, the slowest copies other than `reader` are sent to read on their own.
    fn detach_laggards(&mut self, reader: usize) {
        while self.reopen.is_some() && self.buffer.len() > self.cap {
            let slowest = (0..self.positions.len())
                .filter(|&c| c != reader && !self.detached[c] && self.positions[c] != usize::MAX)
                .min_by_key(|&c| self.positions[c]);
            let Some(c) = slowest else { break };
            self.detached[c] = true;
            self.positions[c] = usize::MAX;
            self.trim();
        }
    }
}

/// One copy of a teed stream ([`tee`], [`tee_bounded`]).
pub struct Tee<I: Iterator> {
    shared: Arc<Mutex<Shared<I>>>,
    copy: usize,
    at: usize,
    /// The copy's own source once it was detached.
    own: Option<I>,
}

/// `copies` streams, each yielding every item of `source` in order, reading `source` once.
///
/// With `copies` = 0 the result is empty and `source` is never read.
pub fn tee<I>(source: I, copies: usize) -> Vec<Tee<I>>
where
    I: Iterator,
    I::Item: Clone,
{
    make(source, copies, usize::MAX, None)
}

/// [`tee`], holding at most `cap` items: a copy that falls further behind reads from
/// `reopen()`, the source opened again, skipping what it had read.
///
/// ```
/// let mut copies = formats::tee::tee_bounded(0..10, 2, 3, Box::new(|| 0..10));
/// let late = copies.pop().unwrap();
/// let first = copies.pop().unwrap();
/// assert_eq!(first.collect::<Vec<_>>(), (0..10).collect::<Vec<_>>());
/// assert_eq!(late.collect::<Vec<_>>(), (0..10).collect::<Vec<_>>());
/// ```
pub fn tee_bounded<I>(source: I, copies: usize, cap: usize, reopen: Reopen<I>) -> Vec<Tee<I>>
where
    I: Iterator,
    I::Item: Clone,
{
    make(source, copies, cap.max(1), Some(reopen))
}

fn make<I>(source: I, copies: usize, cap: usize, reopen: Option<Reopen<I>>) -> Vec<Tee<I>>
where
    I: Iterator,
    I::Item: Clone,
{
    let shared = Arc::new(Mutex::new(Shared {
        source,
        buffer: VecDeque::new(),
        offset: 0,
        positions: vec![0; copies],
        detached: vec![false; copies],
        cap,
        reopen,
    }));
    (0..copies)
        .map(|copy| Tee {
            shared: Arc::clone(&shared),
            copy,
            at: 0,
            own: None,
        })
        .collect()
}

impl<I> Iterator for Tee<I>
where
    I: Iterator,
    I::Item: Clone,
{
    type Item = I::Item;

    fn next(&mut self) -> Option<I::Item> {
        if let Some(own) = self.own.as_mut() {
            return own.next();
        }
        let mut shared = self.shared.lock().unwrap_or_else(PoisonError::into_inner);
        if shared.detached[self.copy] {
            let mut own = (shared.reopen.as_ref().expect("detached only with reopen"))();
            drop(shared);
            own.by_ref().take(self.at).for_each(drop);
            self.own = Some(own);
            return self.own.as_mut().and_then(Iterator::next);
        }
        let item = shared.next_for(self.copy, self.at)?;
        self.at += 1;
        Some(item)
    }
}

impl<I: Iterator> Drop for Tee<I> {
    fn drop(&mut self) {
        let mut shared = self.shared.lock().unwrap_or_else(PoisonError::into_inner);
        shared.positions[self.copy] = usize::MAX;
        shared.trim();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn every_copy_sees_every_item_and_the_source_is_read_once() {
        let reads = Cell::new(0);
        let source = (0..100).inspect(|_| reads.set(reads.get() + 1));
        let copies = tee(source, 3);
        let all: Vec<Vec<i32>> = copies.into_iter().map(Iterator::collect).collect();
        assert_eq!(reads.get(), 100);
        for c in &all {
            assert_eq!(c, &(0..100).collect::<Vec<_>>());
        }
    }

    #[test]
    fn interleaved_copies_hold_only_the_lag() {
        let mut copies = tee(0..1000, 2);
        let mut b = copies.pop().unwrap();
        let mut a = copies.pop().unwrap();
        for i in 0..1000 {
            assert_eq!(a.next(), Some(i));
            assert_eq!(b.next(), Some(i));
            assert!(a.shared.lock().unwrap().buffer.len() <= 1);
        }
        assert_eq!(a.next(), None);
        assert_eq!(b.next(), None);
    }

    #[test]
    fn a_copy_too_far_behind_reads_on_its_own_and_the_buffer_stays_under_the_cap() {
        let reopened = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let counter = Arc::clone(&reopened);
        let mut copies = tee_bounded(
            0..100,
            3,
            10,
            Box::new(move || {
                counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                0..100
            }),
        );
        let c = copies.pop().unwrap();
        let mut b = copies.pop().unwrap();
        let mut a = copies.pop().unwrap();
        // `b` reads a little, then waits while `a` runs ahead; `c` has not started.
        assert_eq!(b.by_ref().take(3).collect::<Vec<_>>(), [0, 1, 2]);
        for i in 0..100 {
            assert_eq!(a.next(), Some(i));
            assert!(a.shared.lock().unwrap().buffer.len() <= 10);
        }
        assert_eq!(b.collect::<Vec<_>>(), (3..100).collect::<Vec<_>>());
        assert_eq!(c.collect::<Vec<_>>(), (0..100).collect::<Vec<_>>());
        assert_eq!(reopened.load(std::sync::atomic::Ordering::Relaxed), 2);
    }

    #[test]
    fn a_dropped_copy_frees_what_it_held_back() {
        let mut copies = tee(0..10, 2);
        let b = copies.pop().unwrap();
        let mut a = copies.pop().unwrap();
        assert_eq!(a.by_ref().take(5).count(), 5);
        assert_eq!(a.shared.lock().unwrap().buffer.len(), 5);
        drop(b);
        assert_eq!(a.shared.lock().unwrap().buffer.len(), 0);
        assert_eq!(a.collect::<Vec<_>>(), [5, 6, 7, 8, 9]);
    }
}
