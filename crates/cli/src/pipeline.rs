//! Runs a set's specimens: chunks read in order, resolved and simulated in parallel, handed
//! on in input order, so memory is bounded by the chunk size.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use linkage_core::mechanism::{MechanismError, SpecimenError};
use rayon::prelude::*;

use crate::validation::{self, PreparedSet};
use comparative::uncertainty::Propagated;
use formats::blocks::Parsed;
use formats::set::{Loc, RawSpecimen};
use formats::write::Outcome;
use formats::{Failure, SpecimenStream};
use linkage_core::report::Report;

/// Specimens per chunk: simulated in parallel, then written in order.
///
/// The chunks in flight are a run's working memory. 4,096 doubled the resident size of a
/// 100,000-row caliper table (to 60 MB) and made it slower, the fresh pages' zeroing
/// outweighing the fewer hand-overs; 1,024 still gives every worker hundreds of specimens.
pub const CHUNK: usize = 1024;

/// A progress counter on stderr, hidden when stderr is not a terminal: a bar with an ETA
/// when the number of specimens is known up front (TOML and tpsDig inputs), a running count
/// otherwise (streamed CSV).
pub fn progress<'a, I>(streams: impl IntoIterator<Item = &'a I>) -> ProgressBar
where
    I: Iterator + ?Sized + 'a,
{
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let total = known_total(streams);
    let bar = ProgressBar::with_draw_target(total, ProgressDrawTarget::stderr());
    let template = match total {
        Some(_) => "{bar:30} {human_pos}/{human_len} specimens ({rate}, {eta} left)",
        None => "{spinner} {human_pos} specimens ({rate})",
    };
    if let Ok(style) = ProgressStyle::with_template(template) {
        // A whole number of specimens per second (indicatif's `per_sec` shows four decimals).
        bar.set_style(style.with_key(
            "rate",
            |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.0}/s", state.per_sec());
            },
        ));
    }
    bar
}

/// The number of specimens in all `streams`, when every one knows its exact length.
pub fn known_total<'a, I>(streams: impl IntoIterator<Item = &'a I>) -> Option<u64>
where
    I: Iterator + ?Sized + 'a,
{
    streams
        .into_iter()
        .try_fold(0u64, |sum, s| match s.size_hint() {
            (lo, Some(hi)) if lo == hi => Some(sum + hi as u64),
            _ => None,
        })
}

/// A chunk of raw specimens with the 1-based position of its first one.
type Chunk = (usize, Vec<Result<RawSpecimen, Failure>>);

/// Blocks of records handed from the reading thread to the workers at a time: about
/// [`CHUNK`] specimens.
const CHUNK_BLOCKS: usize = CHUNK.div_ceil(formats::blocks::BLOCK_LINES);

/// Simulates every specimen of `set`, calling `sink` with each chunk's outcomes in order.
///
/// A reader thread reads (and checks for duplicate ids) the next chunk while this one is
/// simulated.
pub fn process<E>(
    set: &PreparedSet,
    specimens: SpecimenStream,
    bar: &ProgressBar,
    sink: impl FnMut(&[Outcome]) -> Result<(), E>,
) -> Result<(), E> {
    process_with(set, specimens, bar, Extras::default(), sink)
}

/// What [`process_with`] computes beyond each specimen's report.
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras<'a> {
    /// Fill in [`Outcome::rest`] when a simulation fails (`check`).
    pub rest: bool,
    /// Only the summary and labels are read: reports may leave out step rows and drawing
    /// ([`linkage_core::mechanism::Mechanism::summarize`]).
    pub summary_only: bool,
    /// Propagate this digitization error through every specimen that ran (its result in
    /// [`Outcome::uncertainty`]).
    pub errors: Option<&'a crate::uncertainty::Propagation>,
}

/// [`process`], with the [`Extras`] asked for.
///
/// A stream of record blocks (a parameter table, a wide landmark table) is parsed on the
/// workers: the reader thread only cuts the file into blocks, each chunk's blocks are
/// parsed in parallel, checked for duplicate ids in order, then simulated in parallel.
/// Other streams are read (and checked) on the reader thread.
pub fn process_with<E>(
    set: &PreparedSet,
    specimens_in: SpecimenStream,
    bar: &ProgressBar,
    extras: Extras<'_>,
    mut sink: impl FnMut(&[Outcome]) -> Result<(), E>,
) -> Result<(), E> {
    // The chunk's specimens and outcomes: vectors kept from chunk to chunk (a fresh one of
    // some hundred kB per chunk costs its pages' zeroing every time).
    let mut outcomes: Vec<Outcome> = Vec::new();
    let mut run = |first: usize, specimens: &mut Vec<Read>, lent: &[Parsed]| {
        outcomes.par_extend(
            specimens
                .par_drain(..)
                .enumerate()
                .map(|(i, r)| run_one(set, r, lent, first + i, extras)),
        );
        bar.inc(outcomes.len() as u64);
        sink(&outcomes)?;
        // Free the reports on the worker threads (cheaper than one thread freeing all).
        outcomes.par_drain(..).for_each(drop);
        Ok(())
    };
    let mut specimens: Vec<Read> = Vec::new();
    match specimens_in {
        SpecimenStream::Records(records) => std::thread::scope(|scope| {
            let (blocks, parser) = records.into_parts();
            let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<_>>(1);
            scope.spawn(move || {
                let mut blocks = blocks;
                loop {
                    let chunk: Vec<_> = blocks.by_ref().take(CHUNK_BLOCKS).collect();
                    if chunk.is_empty() || tx.send(chunk).is_err() {
                        return;
                    }
                }
            });
            let mut seen = SeenIds::default();
            let hasher = seen.hasher.clone();
            let mut next = 1usize;
            for chunk in rx {
                // Parsed, and each specimen's id hashed for the duplicate check, in parallel.
                let mut parsed: Vec<(Parsed, Vec<u64>)> = chunk
                    .into_par_iter()
                    .map(|block| {
                        let parsed = match block {
                            Ok(block) => block.parse_with(parser.as_ref()),
                            Err(f) => Parsed::Own(vec![Err(f)]),
                        };
                        let hashes = parsed
                            .items()
                            .iter()
                            .map(|r| r.as_ref().map_or(0, |raw| SeenIds::hash(&hasher, raw)))
                            .collect();
                        (parsed, hashes)
                    })
                    .collect();
                // In file order, up to the fatal failure that ends the reading (as
                // iterating the stream gives them); a shared block's specimens are lent.
                let mut ended = false;
                for (b, (p, hashes)) in parsed.iter_mut().enumerate() {
                    ended = formats::blocks::ends_reading(p.items());
                    match p {
                        Parsed::Own(items) => {
                            specimens.extend(items.drain(..).zip(hashes.iter()).map(|(r, &h)| {
                                Read::Owned(r.and_then(|raw| match seen.duplicate(set, &raw, h) {
                                    Some(f) => Err(f),
                                    None => Ok(raw),
                                }))
                            }));
                        }
                        Parsed::Shared(block) => {
                            let items = block.items().iter().zip(hashes.iter()).enumerate();
                            specimens.extend(items.map(|(i, (r, &h))| {
                                match r.as_ref().ok().and_then(|raw| seen.duplicate(set, raw, h)) {
                                    Some(f) => Read::Owned(Err(f)),
                                    None => Read::Lent(b, i),
                                }
                            }));
                        }
                    }
                    if ended {
                        break;
                    }
                }
                let lent: Vec<Parsed> = parsed.into_iter().map(|(p, _)| p).collect();
                let len = specimens.len();
                run(next, &mut specimens, &lent)?;
                next += len;
                if ended {
                    break;
                }
            }
            Ok(())
        }),
        serial => std::thread::scope(|scope| {
            let (tx, rx) = std::sync::mpsc::sync_channel::<Chunk>(1);
            scope.spawn(move || read_chunks(set, serial, |c| tx.send(c).is_ok()));
            for (first, chunk) in rx {
                specimens.extend(chunk.into_iter().map(Read::Owned));
                run(first, &mut specimens, &[])?;
            }
            Ok(())
        }),
    }
}

/// Reads chunks of [`CHUNK`] specimens, turning repeated ids into failures, until `send`
/// refuses one or the input ends.
fn read_chunks(
    set: &PreparedSet,
    specimens: impl Iterator<Item = Result<RawSpecimen, Failure>>,
    mut send: impl FnMut(Chunk) -> bool,
) {
    let mut seen = SeenIds::default();
    let mut specimens = specimens.peekable();
    let mut next = 1usize;
    while specimens.peek().is_some() {
        // Sized up front: a growing vector would move its (large) items at every doubling.
        let mut chunk = Vec::with_capacity(CHUNK);
        chunk.extend(specimens.by_ref().take(CHUNK).map(|r| seen.check(set, r)));
        let len = chunk.len();
        if !send((next, chunk)) {
            return;
        }
        next += len;
    }
}

/// The (id, replicate) pairs read so far, for the duplicate check: the keys' bytes in an
/// arena and a table of their places, so that a run of a million specimens keeps no string
/// per id (its memory is the ids' bytes and 24 bytes a pair).
#[derive(Default)]
struct SeenIds {
    /// Every pair's key: the id's bytes, then 0xFF and the replicate's when it has one (0xFF
    /// never occurs in UTF-8, so no two pairs share a key). Segments of [`SEGMENT`] bytes,
    /// never grown: a growing vector would copy every id at each doubling, into fresh pages
    /// the kernel zeroes (7 % of a 100,000-row caliper run, all of it on one thread).
    segments: Vec<Vec<u8>>,
    /// Each key's hash ([`SeenIds::hash`]), segment and (start, end) in it: growing the
    /// table rehashes no key, and a probe compares bytes only when the hashes agree.
    spans: hashbrown::HashTable<(u64, u32, u32, u32)>,
    /// foldhash: a run hashes every id once, and SipHash's DoS resistance buys nothing here.
    hasher: foldhash::fast::RandomState,
}

/// The bytes of one arena segment of [`SeenIds`] (a longer key gets a segment of its own).
const SEGMENT: usize = 1 << 16;

impl SeenIds {
    /// `raw`, or the failure of its id (and replicate) read before.
    fn check(
        &mut self,
        set: &PreparedSet,
        raw: Result<RawSpecimen, Failure>,
    ) -> Result<RawSpecimen, Failure> {
        let raw = raw?;
        let hash = Self::hash(&self.hasher, &raw);
        match self.duplicate(set, &raw, hash) {
            Some(f) => Err(f),
            None => Ok(raw),
        }
    }

    /// The hash of `raw`'s (id, replicate) pair, by `hasher` (the table's; computed on any
    /// thread, ahead of [`SeenIds::duplicate`]).
    fn hash(hasher: &foldhash::fast::RandomState, raw: &RawSpecimen) -> u64 {
        Self::hash_pair(hasher, &raw.id, raw.replicate.as_deref())
    }

    fn hash_pair(hasher: &foldhash::fast::RandomState, id: &str, replicate: Option<&str>) -> u64 {
        use std::hash::{BuildHasher, Hasher};
        let mut h = hasher.build_hasher();
        h.write(id.as_bytes());
        if let Some(r) = replicate {
            h.write_u8(0xFF);
            h.write(r.as_bytes());
        }
        h.finish()
    }

    /// The failure of `raw` when its id (and replicate) was read before; `hash` is
    /// [`SeenIds::hash`] of it. A specimen digitized several times (a `replicate` column)
    /// repeats its id, not the pair.
    fn duplicate(&mut self, set: &PreparedSet, raw: &RawSpecimen, hash: u64) -> Option<Failure> {
        if self.insert_hashed(&raw.id, raw.replicate.as_deref(), hash) {
            return None;
        }
        let what = match &raw.replicate {
            Some(r) => format!("duplicate specimen id `{}` replicate `{r}`", raw.id),
            None => format!("duplicate specimen id `{}`", raw.id),
        };
        let f = Failure::new(&set.header.source, raw.loc.clone(), what).for_specimen(&raw.id);
        Some(if set.header.source.text.is_none() {
            f.with_help("a specimen's CSV rows must be consecutive; a specimen measured or digitized more than once needs a `replicate` column")
        } else {
            f
        })
    }

    /// Records the pair; `false` when it was recorded before.
    #[cfg(test)]
    fn insert(&mut self, id: &str, replicate: Option<&str>) -> bool {
        let hash = Self::hash_pair(&self.hasher, id, replicate);
        self.insert_hashed(id, replicate, hash)
    }

    /// Records the pair of hash `hash`; `false` when it was recorded before.
    fn insert_hashed(&mut self, id: &str, replicate: Option<&str>, hash: u64) -> bool {
        // The key is appended first and taken back when it is a repeat: no buffer per id.
        let len = id.len() + replicate.map_or(0, |r| 1 + r.len());
        if self
            .segments
            .last()
            .is_none_or(|s| s.capacity() - s.len() < len)
        {
            self.segments.push(Vec::with_capacity(SEGMENT.max(len)));
        }
        let at = self.segments.len() - 1;
        let segment = &mut self.segments[at];
        let start = segment.len();
        segment.extend_from_slice(id.as_bytes());
        if let Some(r) = replicate {
            segment.push(0xFF);
            segment.extend_from_slice(r.as_bytes());
        }
        let end = segment.len();
        let segments = &self.segments;
        let key = &segments[at][start..end];
        let same = |&(h, g, s, e): &(u64, u32, u32, u32)| {
            h == hash && &segments[g as usize][s as usize..e as usize] == key
        };
        if self.spans.find(hash, same).is_some() {
            self.segments[at].truncate(start);
            return false;
        }
        // Offsets within a segment fit in u32: a segment holds 64 kB, or one key.
        let place = (hash, at as u32, start as u32, end as u32);
        self.spans.insert_unique(hash, place, |&(h, ..)| h);
        true
    }
}

/// A specimen as read: the chunk's own, or lent by a block that several copies of a stream
/// share ([`formats::blocks::Parsed::Shared`]): the chunk's block and the specimen's place
/// in it.
enum Read {
    Owned(Result<RawSpecimen, Failure>),
    Lent(usize, usize),
}

fn run_one(
    set: &PreparedSet,
    raw: Read,
    lent: &[Parsed],
    ordinal: usize,
    extras: Extras<'_>,
) -> Outcome {
    let read = match &raw {
        Read::Owned(r) => r.as_ref(),
        Read::Lent(b, i) => lent[*b].items()[*i].as_ref(),
    };
    let Ok(specimen) = read else {
        let f = match raw {
            Read::Owned(Err(f)) => f,
            Read::Lent(b, i) => match &lent[b].items()[i] {
                Err(f) => f.clone(),
                Ok(_) => unreachable!("matched as a failure"),
            },
            Read::Owned(Ok(_)) => unreachable!("matched as a failure"),
        };
        return Outcome {
            id: f.specimen.clone().unwrap_or_else(|| format!("#{ordinal}")),
            image: None,
            species: None,
            groups: Vec::new(),
            replicate: None,
            rest: None,
            result: Err(f),
            uncertainty: None,
        };
    };
    let (rest, result, uncertainty) = simulate(set, specimen, extras);
    // The specimen's labels move into the outcome when the chunk owns it.
    let (id, image, species, groups, replicate) = match raw {
        Read::Owned(Ok(r)) => (r.id, r.image, r.species, r.groups, r.replicate),
        _ => (
            specimen.id.clone(),
            specimen.image.clone(),
            specimen.species.clone(),
            specimen.groups.clone(),
            specimen.replicate.clone(),
        ),
    };
    Outcome {
        id,
        image,
        species,
        groups,
        replicate,
        rest,
        result,
        uncertainty,
    }
}

/// What a specimen gives: its report (or why there is none), its resting report when that
/// is asked for and the simulation failed, and its propagated error when asked for.
fn simulate(
    set: &PreparedSet,
    raw: &RawSpecimen,
    extras: Extras<'_>,
) -> (
    Option<Report>,
    Result<Report, Failure>,
    Option<Box<Propagated>>,
) {
    let (mut rest, mut uncertainty) = (None, None);
    let result = validation::specimen(set, raw).and_then(|s| {
        let m = set.mechanism();
        let report = if extras.summary_only {
            // Only the keys the set reports (`--keys`) are computed.
            let mut report = Report::default();
            m.summarize_keys_into(&s, &|k| set.reports(k), &mut report)
                .map(|()| report)
        } else {
            m.simulate(&s)
        };
        let report = report.map_err(|e| {
            if extras.rest {
                rest = set.mechanism().rest(&s).ok();
            }
            Failure::new(&set.header.source, error_loc(set, raw, &e), e.to_string())
                .for_specimen(&raw.id)
        })?;
        uncertainty = extras.errors.map(|p| {
            let mut u = p.propagate(set, &s, raw.replicate.as_deref(), &report);
            if let Ok(u) = u.as_mut() {
                u.keys.retain(|k| set.reports(&k.key));
            }
            Box::new(u)
        });
        let mut report = report;
        set.keep_selected(&mut report);
        Ok(report)
    });
    (rest, result, uncertainty)
}

/// Where a mechanism's error points: the parameter it names (specimen, then set) or the
/// landmark it names (by name or number), else the specimen.
fn error_loc(set: &PreparedSet, raw: &RawSpecimen, e: &MechanismError) -> Loc {
    let named = match e {
        MechanismError::Specimen(SpecimenError::BadParameter { parameter, .. }) => raw
            .parameters
            .iter()
            .chain(&set.header.parameters)
            .find(|p| *p.key.value == **parameter)
            .map(|p| p.key.loc.clone()),
        MechanismError::Specimen(SpecimenError::BadLandmark { landmark, .. }) => raw
            .landmarks
            .iter()
            .find(|l| {
                validation::resolve_landmark(set.mechanism(), &l.key.value).as_deref()
                    == Some(landmark.as_str())
            })
            .map(|l| l.key.loc.clone()),
        _ => None,
    };
    named.unwrap_or_else(|| raw.loc.clone())
}

#[cfg(test)]
mod tests {
    use super::{SeenIds, known_total};

    #[test]
    fn a_pair_is_seen_once_and_replicates_are_told_apart() {
        let mut seen = SeenIds::default();
        assert!(seen.insert("F1", None));
        assert!(!seen.insert("F1", None));
        assert!(seen.insert("F1", Some("1")));
        assert!(seen.insert("F1", Some("2")));
        assert!(!seen.insert("F1", Some("1")));
        // An empty replicate is a replicate; an id that merely starts like another is not it.
        assert!(seen.insert("F1", Some("")));
        assert!(seen.insert("F", Some("1")));
        assert!(seen.insert("F11", None));
        for i in 0..10_000 {
            assert!(seen.insert(&i.to_string(), None));
        }
        assert!(!seen.insert("9999", None));
        assert!(!seen.insert("F11", None));
        // Across the arena's segments, and a key longer than one.
        let long = "x".repeat(3 * super::SEGMENT / 2);
        assert!(seen.insert(&long, None));
        for i in 0..30_000 {
            assert!(seen.insert(&format!("id-{i:08}"), Some("r")));
        }
        assert!(seen.segments.len() > 4, "{}", seen.segments.len());
        assert!(!seen.insert(&long, None));
        assert!(!seen.insert("id-00000007", Some("r")));
        assert!(!seen.insert("F1", Some("")));
        assert!(seen.insert("id-00000007", None));
    }

    #[test]
    fn total_is_known_only_when_every_input_knows_its_length() {
        let (a, b) = (vec![1, 2, 3].into_iter(), vec![4].into_iter());
        assert_eq!(known_total([&a, &b]), Some(4));
        let mut n = 0;
        let streamed = std::iter::from_fn(move || {
            n += 1;
            (n < 3).then_some(n)
        });
        let streamed: Box<dyn Iterator<Item = i32>> = Box::new(streamed);
        let known: Box<dyn Iterator<Item = i32>> = Box::new(vec![1].into_iter());
        assert_eq!(known_total([known.as_ref(), streamed.as_ref()]), None);
        assert_eq!(known_total::<std::vec::IntoIter<i32>>([]), Some(0));
    }
}
