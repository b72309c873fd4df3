//! End-to-end benchmarks of `jawlink run` on study-sized files (issue 21's speed goals), the
//! binary itself timed from process start to its last output byte:
//!
//! - `wide_table_4_mechanisms`: 100,000 specimens of the bundled 25-landmark wide table
//!   layout (the fixture's complete rows, repeated with their coordinates shifted by up to
//!   half a pixel) through the bundled map of four mechanisms, summary CSV to stdout. Goal:
//!   at most 1 s on a 2-core machine.
//! - `calipers_keys_kt`: 100,000 opercular caliper rows, `--keys kt`, CSV of id and KT to
//!   stdout. Its goal is relative, at least 10× faster than the vectorized R a lab writes:
//!   `scripts/bench-vs-r.sh` times both side by side.
//!
//! The files are made once, in a temporary directory, before timing.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const SPECIMENS: usize = 100_000;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A small deterministic generator (xorshift), so that every run times the same files.
struct Jitter(u64);

impl Jitter {
    /// A value in [-1, 1).
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The bundled wide table's complete rows, repeated to [`SPECIMENS`] with new ids, a lake
/// each (40 lakes) and every coordinate moved by up to half a pixel.
fn wide_table(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("fixtures/csv/stickleback-lateral-25.csv"))
        .expect("the bundled wide table");
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header = lines.next().expect("a header");
    let rows: Vec<Vec<&str>> = lines
        .filter(|l| !l.contains(",,"))
        .map(|l| l.split(',').collect())
        .collect();
    let coordinates = header.split(',').position(|c| c == "1_x").expect("1_x");
    let mut jitter = Jitter(0x2545_f491_4f6c_dd1d);
    let mut out = String::with_capacity(SPECIMENS * 400);
    out.push_str(header);
    out.push('\n');
    for i in 0..SPECIMENS {
        let row = &rows[i % rows.len()];
        let _ = write!(out, "F{i},Lake{}", i % 40);
        for (c, cell) in row.iter().enumerate().skip(2) {
            match cell.parse::<f64>() {
                Ok(x) if c >= coordinates => {
                    let _ = write!(out, ",{:.2}", x + 0.5 * jitter.next());
                }
                _ => {
                    let _ = write!(out, ",{cell}");
                }
            }
        }
        out.push('\n');
    }
    let path = dir.join("wide.csv");
    std::fs::write(&path, out).expect("written");
    path
}

/// [`SPECIMENS`] opercular four-bars measured with calipers: the published test example's
/// proportions (Thompson et al. 2017) at sizes from 0.5 to 2 times, each length within
/// 0.5 % of its proportion, so that every row assembles.
fn caliper_table(dir: &Path) -> PathBuf {
    let base = [7.309, 4.7918, 6.91, 0.895, 7.2];
    let mut jitter = Jitter(0x9e37_79b9_7f4a_7c15);
    let mut out = String::from(
        "specimen,suspensorium_length,opercle_length,interopercle_length,lower_jaw_length,diagonal\n",
    );
    for i in 0..SPECIMENS {
        let size = 1.25 + 0.75 * jitter.next();
        let _ = write!(out, "F{i}");
        for b in base {
            let _ = write!(out, ",{:.4}", b * size * (1.0 + 0.005 * jitter.next()));
        }
        out.push('\n');
    }
    let path = dir.join("calipers.csv");
    std::fs::write(&path, out).expect("written");
    path
}

fn jawlink(args: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_jawlink"))
        .current_dir(root())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .expect("jawlink runs");
    assert_eq!(status.code(), Some(0), "jawlink {args:?}");
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let wide = wide_table(dir.path());
    let calipers = caliper_table(dir.path());
    let wide = wide.to_str().expect("a UTF-8 path");
    let calipers = calipers.to_str().expect("a UTF-8 path");
    let mut g = c.benchmark_group("study_files");
    g.sample_size(10);
    g.throughput(Throughput::Elements(SPECIMENS as u64));
    g.bench_function("wide_table_4_mechanisms", |b| {
        b.iter(|| {
            jawlink(&[
                "run",
                wide,
                "--map",
                "fixtures/maps/stickleback-lateral-25.toml",
                "-f",
                "csv",
            ]);
        });
    });
    g.bench_function("calipers_keys_kt", |b| {
        b.iter(|| {
            jawlink(&[
                "run",
                calipers,
                "-m",
                "opercular",
                "--keys",
                "kt",
                "-f",
                "csv",
            ])
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
