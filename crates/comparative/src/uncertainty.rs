//! Monte Carlo propagation of digitization (measurement) error through any mechanism.
//!
//! Each specimen is simulated again `replicates` times with independent Gaussian error added
//! to every landmark coordinate (isotropic: the same SD in x and y, independent between
//! landmarks) and to every link length given as a parameter (a parameter whose unit is a
//! length: `"length"`, the specimen's unit, or one named outright such as `"mm"`:
//! [`linkage_core::mechanism::is_length_unit`]; its SD is the coordinates'). For every
//! summary key of the unperturbed report (the estimate) the replicates give a mean, an SD
//! and the 2.5 % and 97.5 % quantiles; replicates that fail to assemble are counted by
//! reason. Method and formulas: `docs/uncertainty.md`.
//!
//! Results are reproducible: the replicate errors of a specimen come from one ChaCha8
//! stream chosen by the seed and the specimen's set and id ([`stream_in_set`]; ids repeat
//! between sets, and two fish numbered 1 in two files must not share their errors), drawn in
//! a fixed order before the replicates are simulated in parallel, so the thread count never
//! changes them.

use std::collections::BTreeMap;

use linkage_core::error::LinkageError;
use linkage_core::geometry::Point;
use linkage_core::mechanism::{
    Key, Mechanism, MechanismError, ParamValue, ReplicateEvaluator, Specimen, SpecimenError,
};
use linkage_core::report::Report;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

/// The unit of parameters that are lengths (link-length input), as mechanisms declare it.
pub const LENGTH_UNIT: &str = "length";

/// What can be wrong with a request for Monte Carlo error propagation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UncertaintyError {
    /// An SD is negative or not finite. Give SDs as non-negative numbers in the
    /// coordinates' units.
    #[error("digitization SD of `{name}` is {sd}: it must be a finite number ≥ 0")]
    BadSd {
        /// Landmark or parameter name (`*` for the default).
        name: String,
        /// The value given.
        sd: f64,
    },
    /// A per-landmark table gives no SD for a landmark (or length) the specimen has, and no
    /// default. Add a row for it, or a `*` row for every landmark not listed.
    #[error("no digitization SD for `{name}`: add a row for it or a `*` row")]
    MissingSd {
        /// Landmark or length parameter name.
        name: String,
    },
    /// No replicates were asked for. Ask for at least one (1000 is usual).
    #[error("the number of replicates must be at least 1")]
    NoReplicates,
}

/// The digitization error: one SD for everything, or an SD per landmark (by canonical name;
/// length parameters by key) with an optional default.
///
/// ```
/// use comparative::uncertainty::ErrorModel;
/// let m = ErrorModel::isotropic(0.02).unwrap();
/// assert_eq!(m.sd_of("lp_origin"), Ok(0.02));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ErrorModel {
    /// SD of every coordinate not listed in `by_name` (and of every length not listed).
    pub default_sd: Option<f64>,
    /// SD per landmark name or length parameter key.
    pub by_name: BTreeMap<String, f64>,
    /// How the SD that applies to a length parameter is read: as the SD of the length
    /// itself ([`LengthSd::Given`], the default), or as the per-coordinate SD of the two
    /// landmarks that bound it ([`LengthSd::FromLandmarks`]: the length takes √2·σ).
    pub lengths: LengthSd,
}

/// How a length parameter's SD relates to the SD the [`ErrorModel`] gives for it.
///
/// A length measured between two landmarks, each coordinate digitized with independent
/// error of SD σ, has SD √2·σ to first order: δL = u·(δB − δA) for the unit vector u from A
/// to B, and u·δA, u·δB are independent N(0, σ²). So a survey that mixes digitized
/// photographs (σ per coordinate) with caliper lengths gets comparable errors from one σ with
/// [`LengthSd::FromLandmarks`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum LengthSd {
    /// The SD is the length's own SD.
    #[default]
    Given,
    /// The SD is the per-coordinate SD of the two end landmarks: the length takes √2·σ.
    FromLandmarks,
}

impl LengthSd {
    /// The factor from the model's SD to the SD of a length: 1 or √2.
    pub fn factor(self) -> f64 {
        match self {
            LengthSd::Given => 1.0,
            LengthSd::FromLandmarks => std::f64::consts::SQRT_2,
        }
    }
}

impl ErrorModel {
    /// The same SD for every coordinate and length.
    pub fn isotropic(sd: f64) -> Result<Self, UncertaintyError> {
        check_sd("*", sd)?;
        Ok(Self {
            default_sd: Some(sd),
            by_name: BTreeMap::new(),
            lengths: LengthSd::Given,
        })
    }

    /// An SD per name, with an optional default for the names not listed.
    pub fn per_landmark(
        by_name: BTreeMap<String, f64>,
        default_sd: Option<f64>,
    ) -> Result<Self, UncertaintyError> {
        if let Some(sd) = default_sd {
            check_sd("*", sd)?;
        }
        for (name, sd) in &by_name {
            check_sd(name, *sd)?;
        }
        Ok(Self {
            default_sd,
            by_name,
            lengths: LengthSd::Given,
        })
    }

    /// The same model with lengths read as [`LengthSd`] says.
    pub fn with_lengths(self, lengths: LengthSd) -> Self {
        Self { lengths, ..self }
    }

    /// The SD of a length parameter `key`: [`ErrorModel::sd_of`] times
    /// [`LengthSd::factor`].
    pub fn length_sd_of(&self, key: &str) -> Result<f64, UncertaintyError> {
        Ok(self.sd_of(key)? * self.lengths.factor())
    }

    /// The SD of landmark (or length) `name`.
    pub fn sd_of(&self, name: &str) -> Result<f64, UncertaintyError> {
        self.by_name
            .get(name)
            .copied()
            .or(self.default_sd)
            .ok_or_else(|| UncertaintyError::MissingSd {
                name: name.to_owned(),
            })
    }
}

fn check_sd(name: &str, sd: f64) -> Result<(), UncertaintyError> {
    if sd.is_finite() && sd >= 0.0 {
        Ok(())
    } else {
        Err(UncertaintyError::BadSd {
            name: name.to_owned(),
            sd,
        })
    }
}

/// How many replicates, from which seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MonteCarlo {
    /// Number of perturbed re-simulations per specimen.
    pub replicates: usize,
    /// Seed of the random streams (one stream per specimen).
    pub seed: u64,
}

/// The random stream of a specimen: the 64-bit FNV-1a hash of its id, so that a specimen's
/// replicates do not depend on which other specimens are run, nor in which order.
///
/// ```
/// use comparative::uncertainty::stream_of;
/// assert_eq!(stream_of(""), 0xcbf2_9ce4_8422_2325);
/// assert_ne!(stream_of("fish-1"), stream_of("fish-2"));
/// ```
pub fn stream_of(id: &str) -> u64 {
    id.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The random stream of specimen `id` of set `set` (for a repeated digitization, of its
/// `replicate` label too): [`stream_of`] the parts joined by U+001F (the unit separator,
/// which no name contains). Ids are unique only within a set (every bundled set numbers its
/// fish 1, 2, 3), so the set must enter the stream: two fish with the same id in two files
/// get independent errors.
///
/// ```
/// use comparative::uncertainty::{stream_in_set, stream_of};
/// assert_eq!(stream_in_set("a.toml", "1", None), stream_of("a.toml\u{1f}1"));
/// assert_eq!(stream_in_set("a.toml", "1", Some("2")), stream_of("a.toml\u{1f}1\u{1f}2"));
/// assert_ne!(stream_in_set("a.toml", "1", None), stream_in_set("b.toml", "1", None));
/// ```
pub fn stream_in_set(set: &str, id: &str, replicate: Option<&str>) -> u64 {
    let mut key = format!("{set}\u{1f}{id}");
    if let Some(r) = replicate {
        key.push('\u{1f}');
        key.push_str(r);
    }
    stream_of(&key)
}

/// What one error draws perturb.
#[derive(Debug, Clone, PartialEq)]
pub enum Perturbed {
    /// A landmark (both coordinates, each with this SD).
    Landmark {
        /// Canonical name.
        name: String,
        /// SD per coordinate.
        sd: f64,
    },
    /// A length parameter.
    Length {
        /// Parameter key.
        key: String,
        /// SD of the length.
        sd: f64,
    },
}

/// What a specimen's replicates perturb: every landmark it has, in the specimen's order, then
/// every length parameter (a length unit: [`LENGTH_UNIT`] or a named one) it gives as a non-zero number (0 means "not
/// given"), with the SD [`ErrorModel::length_sd_of`].
pub fn perturbed(
    mechanism: &dyn Mechanism,
    specimen: &Specimen,
    model: &ErrorModel,
) -> Result<Vec<Perturbed>, UncertaintyError> {
    let mut out = Vec::new();
    for name in specimen.landmarks.keys() {
        out.push(Perturbed::Landmark {
            name: name.clone(),
            sd: model.sd_of(name)?,
        });
    }
    for def in mechanism.parameters() {
        if !linkage_core::mechanism::is_length_unit(&def.unit) {
            continue;
        }
        if let Some(ParamValue::Number(x)) = specimen.parameters.get(def.key.as_ref()) {
            if *x != 0.0 {
                out.push(Perturbed::Length {
                    key: def.key.to_string(),
                    sd: model.length_sd_of(&def.key)?,
                });
            }
        }
    }
    Ok(out)
}

/// Why replicates failed, grouped.
#[derive(Debug, Clone, PartialEq)]
pub struct FailureCount {
    /// A short, number-free reason (`cannot close past a limit position`).
    pub reason: String,
    /// How many replicates failed so.
    pub count: usize,
    /// The first such replicate's full message.
    pub example: String,
    /// Whether the reason is a limit position (toggle, unreachable length).
    pub limit_position: bool,
}

/// The short reason of a failed replicate and whether it is a limit position.
pub fn reason_of(e: &MechanismError) -> (String, bool) {
    match e {
        MechanismError::Specimen(SpecimenError::MissingLandmark { landmark }) => {
            (format!("landmark `{landmark}` missing"), false)
        }
        MechanismError::Specimen(SpecimenError::BadLandmark { landmark, .. }) => {
            (format!("landmark `{landmark}` unusable"), false)
        }
        MechanismError::Specimen(SpecimenError::BadParameter { parameter, .. }) => {
            (format!("parameter `{parameter}` invalid"), false)
        }
        MechanismError::Linkage { source, .. } => match source {
            LinkageError::Degenerate { link, .. } => (format!("degenerate {link} link"), false),
            LinkageError::InvalidLengths { .. } => {
                ("link lengths cannot form a closed four-bar".into(), true)
            }
            LinkageError::CannotClose { .. } => ("cannot close past a limit position".into(), true),
            LinkageError::Toggle { .. } => ("toggle position".into(), true),
            LinkageError::LengthUnreachable { .. } => (
                "muscle length unreachable before a limit position".into(),
                true,
            ),
            LinkageError::NoTransmission => ("no force transmission".into(), false),
            LinkageError::InvalidRequest(_) => ("invalid request".into(), false),
        },
    }
}

/// The raw replicates of one specimen: one column of values per summary key of the
/// estimate (NaN inside where a replicate lacks the key; never returned as a number).
#[derive(Debug, Clone, PartialEq)]
pub struct Replicates {
    /// The estimate's summary keys, in its order.
    pub keys: Vec<Key>,
    /// `values[k][r]`: key `k` in replicate `r` (NaN when the replicate failed or lacks it).
    values: Vec<Vec<f64>>,
    /// Replicates that failed to simulate, by reason (most frequent first).
    pub failures: Vec<FailureCount>,
    /// Number of replicates drawn.
    pub replicates: usize,
}

impl Replicates {
    /// The values of key `k` over the replicates that gave it, in replicate order.
    pub fn values(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        self.values[k].iter().copied().filter(|v| !v.is_nan())
    }

    /// Number of replicates that failed to simulate.
    pub fn n_failed(&self) -> usize {
        self.failures.iter().map(|f| f.count).sum()
    }
}

/// Simulates `specimen` `mc.replicates` times with perturbed landmarks and lengths, drawing
/// the errors from stream `stream` of `mc.seed`. Replicates run in parallel; the result does
/// not depend on the number of threads.
pub fn simulate_replicates(
    mechanism: &dyn Mechanism,
    specimen: &Specimen,
    estimate: &Report,
    model: &ErrorModel,
    mc: MonteCarlo,
    stream: u64,
) -> Result<Replicates, UncertaintyError> {
    if mc.replicates == 0 {
        return Err(UncertaintyError::NoReplicates);
    }
    let targets = perturbed(mechanism, specimen, model)?;
    debug_assert!(
        targets
            .iter()
            .filter_map(|t| match t {
                Perturbed::Landmark { name, .. } => Some(name),
                Perturbed::Length { .. } => None,
            })
            .eq(specimen.landmarks.keys()),
        "`perturb` walks the landmarks in the specimen's order"
    );
    let width: usize = targets
        .iter()
        .map(|t| match t {
            Perturbed::Landmark { .. } => 2,
            Perturbed::Length { .. } => 1,
        })
        .sum();
    // Every error drawn up front, in replicate then target order.
    let mut rng = ChaCha8Rng::seed_from_u64(mc.seed);
    rng.set_stream(stream);
    let noise: Vec<f64> = (0..mc.replicates * width)
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    let keys: Vec<Key> = estimate.summary.iter().map(|(k, _)| k.clone()).collect();
    let length_keys: Vec<&str> = targets
        .iter()
        .filter_map(|t| match t {
            Perturbed::Length { key, .. } => Some(key.as_str()),
            Perturbed::Landmark { .. } => None,
        })
        .collect();
    let base = Base::of(specimen, &targets);
    // One row of values per replicate, written in place (NaN where absent). Each worker
    // prepares the specimen's replicates once when the mechanism offers it (its values are
    // those of `summarize_keys_into`, bit for bit), else reuses a perturbed specimen and a
    // report.
    let stride = keys.len().max(1);
    let mut rows = vec![f64::NAN; mc.replicates * stride];
    // The failures only, in replicate order (rayon's collect keeps it).
    let errors: Vec<MechanismError> = rows
        .par_chunks_mut(stride)
        .enumerate()
        .map_init(
            || match mechanism.prepare_replicates(specimen, &length_keys, &keys) {
                Some(evaluator) => Worker::Prepared {
                    evaluator,
                    landmarks: base.points.clone(),
                    lengths: base.lengths.clone(),
                },
                None => Worker::General {
                    work: Box::new((specimen.clone(), Report::default())),
                },
            },
            |worker, (r, row)| {
                let z = &noise[r * width..(r + 1) * width];
                let result = match worker {
                    Worker::Prepared {
                        evaluator,
                        landmarks,
                        lengths,
                    } => {
                        base.perturbed(z, landmarks, lengths);
                        evaluator.evaluate(landmarks, lengths, &mut row[..keys.len()])
                    }
                    Worker::General { work } => {
                        let (work, report) = &mut **work;
                        perturb(work, specimen, &targets, z);
                        mechanism
                            .summarize_keys_into(work, &|k| keys.iter().any(|q| q == k), report)
                            .map(|()| aligned_values(&keys, report, row))
                    }
                };
                result.err()
            },
        )
        .flatten()
        .collect();
    let values: Vec<Vec<f64>> = if keys.len() == 1 {
        vec![rows]
    } else {
        (0..keys.len())
            .map(|k| rows.iter().skip(k).step_by(stride).copied().collect())
            .collect()
    };
    let mut failures: Vec<FailureCount> = Vec::new();
    for e in errors {
        let (reason, limit_position) = reason_of(&e);
        match failures.iter_mut().find(|f| f.reason == reason) {
            Some(f) => f.count += 1,
            None => failures.push(FailureCount {
                reason,
                count: 1,
                example: e.to_string(),
                limit_position,
            }),
        }
    }
    // Most frequent first; ties in the order met (a stable sort).
    failures.sort_by_key(|f| std::cmp::Reverse(f.count));
    Ok(Replicates {
        keys,
        values,
        failures,
        replicates: mc.replicates,
    })
}

/// What one worker of [`simulate_replicates`] evaluates replicates with.
enum Worker<'a> {
    /// The mechanism's prepared replicates, and the perturbed landmark positions (in the
    /// specimen's order) and lengths it reads.
    Prepared {
        evaluator: Box<dyn ReplicateEvaluator + 'a>,
        landmarks: Vec<Point>,
        lengths: Vec<f64>,
    },
    /// A perturbed copy of the specimen and a report, for `summarize_keys_into`.
    General { work: Box<(Specimen, Report)> },
}

/// What a specimen's replicates perturb, as numbers: its landmark positions (in its order)
/// and length values (in the targets' order), each with its SD.
struct Base {
    points: Vec<Point>,
    point_sds: Vec<f64>,
    lengths: Vec<f64>,
    length_sds: Vec<f64>,
}

impl Base {
    /// The base values of `targets` ([`perturbed`]'s for `specimen`).
    fn of(specimen: &Specimen, targets: &[Perturbed]) -> Self {
        let mut base = Base {
            points: specimen.landmarks.values().copied().collect(),
            point_sds: Vec::with_capacity(specimen.landmarks.len()),
            lengths: Vec::new(),
            length_sds: Vec::new(),
        };
        for t in targets {
            match t {
                Perturbed::Landmark { sd, .. } => base.point_sds.push(*sd),
                Perturbed::Length { key, sd } => {
                    base.lengths
                        .push(specimen.number_or(key, 0.0).unwrap_or(0.0));
                    base.length_sds.push(*sd);
                }
            }
        }
        base
    }

    /// The base values plus `sd · z`, into `points` and `lengths`, as [`perturb`] sets them
    /// in a specimen: `z` holds two draws per landmark, then one per length.
    fn perturbed(&self, z: &[f64], points: &mut [Point], lengths: &mut [f64]) {
        let (at_points, at_lengths) = z.split_at(2 * self.points.len());
        for (((p, b), sd), z) in points
            .iter_mut()
            .zip(&self.points)
            .zip(&self.point_sds)
            .zip(at_points.chunks_exact(2))
        {
            let (dx, dy) = (sd * z[0], sd * z[1]);
            *p = Point::new(b.x + dx, b.y + dy);
        }
        for (((v, b), sd), z) in lengths
            .iter_mut()
            .zip(&self.lengths)
            .zip(&self.length_sds)
            .zip(at_lengths)
        {
            let dl = sd * z;
            *v = b + dl;
        }
    }
}

/// Sets the working specimen to the base specimen plus `sd · z` for each target.
///
/// `work` is a clone of `base` and `targets` are [`perturbed`]'s for it: every landmark in
/// the specimen's order, then the lengths. So the landmarks are walked side by side instead
/// of looked up by name.
fn perturb(work: &mut Specimen, base: &Specimen, targets: &[Perturbed], z: &[f64]) {
    let mut z = z.iter();
    let mut next = || z.next().copied().unwrap_or(0.0);
    let mut landmarks = work.landmarks.values_mut().zip(base.landmarks.values());
    for t in targets {
        match t {
            Perturbed::Landmark { sd, .. } => {
                let (dx, dy) = (sd * next(), sd * next());
                if let Some((p, b)) = landmarks.next() {
                    *p = Point::new(b.x + dx, b.y + dy);
                }
            }
            Perturbed::Length { key, sd } => {
                let dl = sd * next();
                if let (Some(ParamValue::Number(v)), Some(ParamValue::Number(b))) =
                    (work.parameters.get_mut(key), base.parameters.get(key))
                {
                    *v = b + dl;
                }
            }
        }
    }
}

/// Writes the report's values of `keys` into `row` (NaN where absent); a report in the same
/// key order as the estimate (the usual case) is read in one pass.
fn aligned_values(keys: &[Key], report: &Report, row: &mut [f64]) {
    for ((i, k), cell) in keys.iter().enumerate().zip(row) {
        *cell = match report.summary.get(i) {
            Some((rk, v)) if rk == k => *v,
            _ => report.summary_value(k).unwrap_or(f64::NAN),
        };
    }
}

/// The propagated error of one summary key.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyUncertainty {
    /// Summary key.
    pub key: Key,
    /// The unperturbed value.
    pub estimate: f64,
    /// Mean over the replicates that gave the key (absent when none did).
    pub mean: Option<f64>,
    /// Sample SD (n − 1 divisor; absent with fewer than two values).
    pub sd: Option<f64>,
    /// 2.5 % quantile (Hyndman & Fan 1996 type 7, R's default).
    pub q025: Option<f64>,
    /// 97.5 % quantile.
    pub q975: Option<f64>,
    /// Replicates that gave the key.
    pub n_ok: usize,
    /// Replicates that failed to simulate (the same for every key of a specimen).
    pub n_failed: usize,
}

/// A specimen's propagated error, or why it could not be propagated (the mechanism's
/// error, as text).
pub type Propagated = Result<SpecimenUncertainty, String>;

/// The propagated error of one specimen's summary.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecimenUncertainty {
    /// Replicates drawn.
    pub replicates: usize,
    /// Seed.
    pub seed: u64,
    /// Stream of the seed used (see [`stream_of`]).
    pub stream: u64,
    /// One entry per summary key of the estimate, in its order.
    pub keys: Vec<KeyUncertainty>,
    /// Failed replicates by reason.
    pub failures: Vec<FailureCount>,
    /// Replicates that failed to simulate.
    pub n_failed: usize,
}

impl SpecimenUncertainty {
    /// Whether some replicates failed at a limit position: the specimen sits close to one,
    /// and its intervals describe only the replicates that assembled.
    pub fn near_limit_position(&self) -> bool {
        self.failures.iter().any(|f| f.limit_position)
    }

    /// The entry of summary key `key`.
    pub fn key(&self, key: &str) -> Option<&KeyUncertainty> {
        self.keys.iter().find(|k| k.key == key)
    }
}

/// Summarizes replicates against the estimate.
pub fn summarize(
    replicates: &Replicates,
    estimate: &Report,
    mc: MonteCarlo,
    stream: u64,
) -> SpecimenUncertainty {
    let n_failed = replicates.n_failed();
    let keys = replicates
        .keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let mut v: Vec<f64> = replicates.values(k).collect();
            let stats = Summary::of(&mut v);
            KeyUncertainty {
                key: key.clone(),
                estimate: estimate.summary_value(key).unwrap_or(f64::NAN),
                mean: stats.mean,
                sd: stats.sd,
                q025: stats.q025,
                q975: stats.q975,
                n_ok: v.len(),
                n_failed,
            }
        })
        .collect();
    SpecimenUncertainty {
        replicates: replicates.replicates,
        seed: mc.seed,
        stream,
        keys,
        failures: replicates.failures.clone(),
        n_failed,
    }
}

/// Propagates the digitization error of one specimen: [`simulate_replicates`] then
/// [`summarize`], on stream [`stream_of`]`(specimen.id)`. For specimens of several sets,
/// whose ids may repeat, call those two with [`stream_in_set`] instead (as the CLI does).
///
/// ```
/// use comparative::uncertainty::{ErrorModel, MonteCarlo, propagate};
/// use linkage_core::mechanism::*;
/// use linkage_core::report::Report;
/// struct Sum;
/// impl Mechanism for Sum {
///     fn id(&self) -> &str { "sum" }
///     fn description(&self) -> &str { "x of landmark a" }
///     fn landmarks(&self) -> &[LandmarkDef] { &[] }
///     fn parameters(&self) -> &[ParameterDef] { &[] }
///     fn summary_quantities(&self) -> &[Quantity] { &[] }
///     fn step_quantities(&self) -> &[Quantity] { &[] }
///     fn simulate(&self, s: &Specimen) -> Result<Report, MechanismError> {
///         let mut r = Report::default();
///         r.push_summary("x", s.landmark("a")?.x);
///         Ok(r)
///     }
/// }
/// let mut s = Specimen::new("1");
/// s.landmarks.insert("a".into(), linkage_core::geometry::Point::new(1.0, 0.0));
/// let est = Sum.simulate(&s).unwrap();
/// let mc = MonteCarlo { replicates: 4000, seed: 7 };
/// let u = propagate(&Sum, &s, &est, &ErrorModel::isotropic(0.1).unwrap(), mc).unwrap();
/// let x = u.key("x").unwrap();
/// assert!((x.sd.unwrap() - 0.1).abs() < 0.01);
/// assert_eq!((x.n_ok, x.n_failed), (4000, 0));
/// ```
pub fn propagate(
    mechanism: &dyn Mechanism,
    specimen: &Specimen,
    estimate: &Report,
    model: &ErrorModel,
    mc: MonteCarlo,
) -> Result<SpecimenUncertainty, UncertaintyError> {
    let stream = stream_of(&specimen.id);
    let reps = simulate_replicates(mechanism, specimen, estimate, model, mc, stream)?;
    Ok(summarize(&reps, estimate, mc, stream))
}

/// Mean, SD and 2.5/97.5 % quantiles of a sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Summary {
    /// Mean (absent for an empty sample).
    pub mean: Option<f64>,
    /// Sample SD, n − 1 divisor (absent below two values).
    pub sd: Option<f64>,
    /// 2.5 % quantile, type 7.
    pub q025: Option<f64>,
    /// 97.5 % quantile, type 7.
    pub q975: Option<f64>,
}

impl Summary {
    /// The summary of `values` (reordered in place).
    ///
    /// ```
    /// use comparative::uncertainty::Summary;
    /// let s = Summary::of(&mut [3.0, 1.0, 2.0]);
    /// assert_eq!(s.mean, Some(2.0));
    /// assert_eq!(s.sd, Some(1.0));
    /// assert_eq!(s.q025, Some(1.05));
    /// ```
    pub fn of(values: &mut [f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        // Sums about the first value: exact for a constant sample, stable for a tight one.
        let n = values.len() as f64;
        let shift = values[0];
        let offset = values.iter().map(|v| v - shift).sum::<f64>() / n;
        // (−0 + 0 would be +0: a constant sample keeps its value bit for bit.)
        let mean = if offset == 0.0 { shift } else { shift + offset };
        let sd = (values.len() > 1)
            .then(|| (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
        Self {
            mean: Some(mean),
            sd,
            q025: Some(quantile(values, 0.025)),
            q975: Some(quantile(values, 0.975)),
        }
    }
}

/// The `p` quantile of sorted, non-empty `x` by linear interpolation between order
/// statistics (Hyndman & Fan 1996, type 7).
pub fn quantile_sorted(x: &[f64], p: f64) -> f64 {
    type7(x.len(), p, |i| x[i])
}

/// [`quantile_sorted`] of unsorted finite values, found by selection (two order statistics,
/// linear time) instead of a sort; `values` is reordered. The same number as sorting first.
///
/// ```
/// use comparative::uncertainty::{quantile, quantile_sorted};
/// let mut x = [5.0, 1.0, 4.0, 2.0, 3.0];
/// assert_eq!(quantile(&mut x, 0.975), quantile_sorted(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.975));
/// ```
pub fn quantile(values: &mut [f64], p: f64) -> f64 {
    let n = values.len();
    let lo = ((n - 1) as f64 * p).floor() as usize;
    let (_, &mut at_lo, above) = values.select_nth_unstable_by(lo, f64::total_cmp);
    // The next order statistic is the least of those above.
    let next = above
        .iter()
        .copied()
        .min_by(f64::total_cmp)
        .unwrap_or(at_lo);
    type7(n, p, |i| if i == lo { at_lo } else { next })
}

/// Hyndman & Fan's type 7 from the order statistics `x(i)` of a sample of `n`.
fn type7(n: usize, p: f64, x: impl Fn(usize) -> f64) -> f64 {
    let h = (n - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let (x_lo, x_hi) = (x(lo), x(hi));
    if x_hi == x_lo {
        return x_lo;
    }
    x_lo + (h - lo as f64) * (x_hi - x_lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::mechanism::{Mechanism, ParameterDef};
    use oral_hyoid::GenericFourBar;

    const NAMES: [&str; 4] = [
        "input_pivot",
        "input_coupler",
        "coupler_output",
        "output_pivot",
    ];

    fn crank_rocker() -> Specimen {
        let mut s = Specimen::new("crank-rocker");
        for (n, [x, y]) in NAMES
            .iter()
            .zip(jawlink_fixtures::oral_hyoid::CRANK_ROCKER_JOINTS)
        {
            s.landmarks.insert((*n).to_owned(), Point::new(x, y));
        }
        s
    }

    fn cross(u: [f64; 2], v: [f64; 2]) -> f64 {
        u[0] * v[1] - u[1] * v[0]
    }

    /// Instantaneous KT (output / input angular velocity) at the digitized position and
    /// its analytic gradient in the eight coordinates: ω_out/ω_in = (a × c)/(o × c) with
    /// a = A − P0, c = B − A, o = B − P1 (from the velocity loop ω_in a⊥ + ω_c c⊥ = ω_o o⊥
    /// dotted with c).
    fn kt_and_gradient(p: [[f64; 2]; 4]) -> (f64, [[f64; 2]; 4]) {
        let sub = |u: [f64; 2], v: [f64; 2]| [u[0] - v[0], u[1] - v[1]];
        let (a, c, o) = (sub(p[1], p[0]), sub(p[2], p[1]), sub(p[2], p[3]));
        let (n, d) = (cross(a, c), cross(o, c));
        // ∂(u × v)/∂u = (v_y, −v_x), ∂(u × v)/∂v = (−u_y, u_x).
        let dn_da = [c[1], -c[0]];
        let dn_dc = [-a[1], a[0]];
        let dd_do = [c[1], -c[0]];
        let dd_dc = [-o[1], o[0]];
        let g = |gn: [f64; 2], gd: [f64; 2]| {
            [
                (gn[0] * d - n * gd[0]) / (d * d),
                (gn[1] * d - n * gd[1]) / (d * d),
            ]
        };
        let neg = |u: [f64; 2]| [-u[0], -u[1]];
        let add = |u: [f64; 2], v: [f64; 2]| [u[0] + v[0], u[1] + v[1]];
        let grad = [
            g(neg(dn_da), [0.0, 0.0]),
            g(sub(dn_da, dn_dc), neg(dd_dc)),
            g(dn_dc, add(dd_dc, dd_do)),
            g([0.0, 0.0], neg(dd_do)),
        ];
        (n / d, grad)
    }

    #[test]
    fn small_sd_monte_carlo_matches_the_delta_method() {
        let s = crank_rocker();
        let est = GenericFourBar.simulate(&s).unwrap();
        let joints = jawlink_fixtures::oral_hyoid::CRANK_ROCKER_JOINTS;
        let (kt0, grad) = kt_and_gradient(joints);
        let key = "kt_instantaneous_start";
        // The formula is the mechanism's quantity.
        assert!((est.summary_value(key).unwrap() - kt0).abs() < 1e-9);
        let sigma = 0.002;
        let delta_sd = sigma * grad.iter().flatten().map(|g| g * g).sum::<f64>().sqrt();
        let n = 4000;
        let mc = MonteCarlo {
            replicates: n,
            seed: 2024,
        };
        let model = ErrorModel::isotropic(sigma).unwrap();
        let u = propagate(&GenericFourBar, &s, &est, &model, mc).unwrap();
        let k = u.key(key).unwrap();
        let sd = k.sd.unwrap();
        // The SE of a sample SD is about sd / √(2(n − 1)); allow four of them.
        let se = delta_sd / (2.0 * (n as f64 - 1.0)).sqrt();
        assert!(
            (sd - delta_sd).abs() < 4.0 * se,
            "MC sd {sd}, delta method {delta_sd}, se {se}"
        );
        assert!((k.mean.unwrap() - kt0).abs() < 4.0 * delta_sd / (n as f64).sqrt());
        assert_eq!((k.n_ok, k.n_failed), (n, 0));
        assert!(k.q025.unwrap() < kt0 && kt0 < k.q975.unwrap());
    }

    #[test]
    fn zero_sd_gives_every_replicate_equal_to_the_estimate() {
        let s = crank_rocker();
        let est = GenericFourBar.simulate(&s).unwrap();
        let mc = MonteCarlo {
            replicates: 50,
            seed: 1,
        };
        let model = ErrorModel::isotropic(0.0).unwrap();
        let reps = simulate_replicates(&GenericFourBar, &s, &est, &model, mc, 3).unwrap();
        assert_eq!(reps.keys.len(), est.summary.len());
        for (k, (key, value)) in est.summary.iter().enumerate() {
            let v: Vec<f64> = reps.values(k).collect();
            assert_eq!(v.len(), 50, "{key}");
            assert!(v.iter().all(|x| x.to_bits() == value.to_bits()), "{key}");
        }
        let u = summarize(&reps, &est, mc, 3);
        assert!(u.keys.iter().all(|k| k.sd == Some(0.0)));
    }

    #[test]
    fn same_seed_same_result_whatever_the_thread_count() {
        let s = crank_rocker();
        let est = GenericFourBar.simulate(&s).unwrap();
        let mc = MonteCarlo {
            replicates: 300,
            seed: 99,
        };
        let model = ErrorModel::isotropic(0.05).unwrap();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| propagate(&GenericFourBar, &s, &est, &model, mc).unwrap())
        };
        let (one, two) = (run(1), run(2));
        let bits = |u: &SpecimenUncertainty| -> Vec<u64> {
            u.keys
                .iter()
                .flat_map(|k| [k.mean, k.sd, k.q025, k.q975])
                .map(|v| v.unwrap_or(f64::NAN).to_bits())
                .collect()
        };
        assert_eq!(bits(&one), bits(&two));
        // Another seed differs.
        let other = propagate(
            &GenericFourBar,
            &s,
            &est,
            &model,
            MonteCarlo { seed: 100, ..mc },
        )
        .unwrap();
        assert_ne!(bits(&one), bits(&other));
    }

    #[test]
    fn failures_near_a_limit_position_are_counted_by_reason() {
        // Started 4.4° short of its limit position and turned 3°: large errors carry many
        // replicates past it.
        let ([g, i, c, o], angle) = jawlink_fixtures::four_bars::NEAR_TOGGLE;
        let mut s = Specimen::new("near-toggle");
        for (k, v) in [
            ("ground_length", g),
            ("input_length", i),
            ("coupler_length", c),
            ("output_length", o),
            ("input_angle_deg", angle.to_degrees()),
            ("input_rotation_deg", 4.0),
        ] {
            s.parameters.insert(k, ParamValue::Number(v));
        }
        let est = GenericFourBar.simulate(&s).unwrap();
        let targets = perturbed(&GenericFourBar, &s, &ErrorModel::isotropic(0.1).unwrap()).unwrap();
        // The four lengths only: the angle is not a length.
        assert_eq!(targets.len(), 4);
        let mc = MonteCarlo {
            replicates: 400,
            seed: 5,
        };
        let u = propagate(
            &GenericFourBar,
            &s,
            &est,
            &ErrorModel::isotropic(0.1).unwrap(),
            mc,
        )
        .unwrap();
        assert!(u.n_failed > 0 && u.n_failed < 400, "{}", u.n_failed);
        assert!(u.near_limit_position());
        let kt = u.key("kt").unwrap();
        assert_eq!(kt.n_ok + kt.n_failed, 400);
        assert_eq!(
            u.failures.iter().map(|f| f.count).sum::<usize>(),
            u.n_failed
        );
    }

    /// A mechanism that reports landmark `a`'s x and its length parameter `span`.
    struct Caliper;

    static SPAN: [ParameterDef; 1] = [ParameterDef::number("span", 0.0, LENGTH_UNIT, "a length")];

    impl Mechanism for Caliper {
        fn id(&self) -> &str {
            "caliper"
        }
        fn description(&self) -> &str {
            "x of a and the span"
        }
        fn landmarks(&self) -> &[linkage_core::mechanism::LandmarkDef] {
            &[]
        }
        fn parameters(&self) -> &[ParameterDef] {
            &SPAN
        }
        fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
            &[]
        }
        fn step_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
            &[]
        }
        fn simulate(&self, s: &Specimen) -> Result<Report, MechanismError> {
            let mut r = Report::default();
            r.push_summary("x", s.landmark("a")?.x);
            r.push_summary("span", s.number_or("span", 0.0)?);
            Ok(r)
        }
    }

    /// A length declared in a named unit (`"mm"`): perturbed as a length, like `"length"`.
    struct MmCaliper;

    static SPAN_MM: [ParameterDef; 2] = [
        ParameterDef::number("span", 0.0, "mm", "a length in mm"),
        ParameterDef::number("angle", 0.0, "deg", "not a length"),
    ];

    impl Mechanism for MmCaliper {
        fn id(&self) -> &str {
            "mm-caliper"
        }
        fn description(&self) -> &str {
            "the span, in mm"
        }
        fn landmarks(&self) -> &[linkage_core::mechanism::LandmarkDef] {
            &[]
        }
        fn parameters(&self) -> &[ParameterDef] {
            &SPAN_MM
        }
        fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
            &[]
        }
        fn step_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
            &[]
        }
        fn simulate(&self, s: &Specimen) -> Result<Report, MechanismError> {
            Caliper.simulate(s)
        }
    }

    #[test]
    fn a_length_declared_in_mm_is_perturbed_as_a_length() {
        let mut s = caliper();
        s.parameters.insert("angle", ParamValue::Number(20.0));
        let model = ErrorModel::isotropic(0.1).unwrap();
        let p = perturbed(&MmCaliper, &s, &model).unwrap();
        assert_eq!(
            p.iter()
                .filter(|p| matches!(p, Perturbed::Length { key, .. } if key == "span"))
                .count(),
            1,
            "{p:?}"
        );
        assert!(
            !p.iter()
                .any(|p| matches!(p, Perturbed::Length { key, .. } if key == "angle"))
        );
    }

    fn caliper() -> Specimen {
        let mut s = Specimen::new("1");
        s.landmarks.insert("a".into(), Point::new(1.0, 0.0));
        s.parameters.insert("span", ParamValue::Number(3.0));
        s
    }

    /// Issue 22: a length read as the distance between two landmarks with per-coordinate SD
    /// σ takes √2·σ; the landmarks keep σ. By hand: with σ = 0.1 the span's SD is
    /// 0.141421…, and on the same stream every replicate's deviation is √2 times the one with
    /// the SD given as the length's own.
    #[test]
    fn lengths_from_landmarks_take_root_two_sigma() {
        let s = caliper();
        let given = ErrorModel::isotropic(0.1).unwrap();
        let implied = given.clone().with_lengths(LengthSd::FromLandmarks);
        assert_eq!(
            perturbed(&Caliper, &s, &implied).unwrap(),
            [
                Perturbed::Landmark {
                    name: "a".into(),
                    sd: 0.1
                },
                Perturbed::Length {
                    key: "span".into(),
                    sd: 0.1 * std::f64::consts::SQRT_2
                },
            ]
        );
        let est = Caliper.simulate(&s).unwrap();
        let mc = MonteCarlo {
            replicates: 20_000,
            seed: 4,
        };
        let (g, i) = (
            simulate_replicates(&Caliper, &s, &est, &given, mc, 9).unwrap(),
            simulate_replicates(&Caliper, &s, &est, &implied, mc, 9).unwrap(),
        );
        let span = g.keys.iter().position(|k| k == "span").unwrap();
        for (a, b) in g.values(span).zip(i.values(span)) {
            let want = (a - 3.0) * std::f64::consts::SQRT_2;
            assert!(((b - 3.0) - want).abs() < 1e-12, "{a} {b}");
        }
        // x is a landmark coordinate: the same either way.
        assert!(g.values(0).eq(i.values(0)));
        let u = summarize(&i, &est, mc, 9);
        // SE of an SD from 20,000 draws: 0.1414/√40,000 ≈ 0.0007.
        let sd = u.key("span").unwrap().sd.unwrap();
        assert!((sd - 0.141_421).abs() < 0.003, "{sd}");
    }

    /// Issue 22: ids repeat between sets; the stream depends on the set too.
    #[test]
    fn the_same_id_in_two_sets_gets_other_errors() {
        let s = caliper();
        let est = Caliper.simulate(&s).unwrap();
        let model = ErrorModel::isotropic(0.1).unwrap();
        let mc = MonteCarlo {
            replicates: 10,
            seed: 1,
        };
        let run = |set: &str| {
            let stream = stream_in_set(set, &s.id, None);
            simulate_replicates(&Caliper, &s, &est, &model, mc, stream)
                .unwrap()
                .values(0)
                .collect::<Vec<f64>>()
        };
        assert_ne!(run("a.toml"), run("b.toml"));
        assert_eq!(run("a.toml"), run("a.toml"));
        assert_ne!(
            stream_in_set("a.toml", "1", Some("1")),
            stream_in_set("a.toml", "1", None)
        );
    }

    /// A mechanism as it is, but without prepared replicates: every replicate through
    /// `summarize_keys_into`.
    struct Unprepared<'a>(&'a dyn Mechanism);

    impl Mechanism for Unprepared<'_> {
        fn id(&self) -> &str {
            self.0.id()
        }
        fn description(&self) -> &str {
            self.0.description()
        }
        fn landmarks(&self) -> &[linkage_core::mechanism::LandmarkDef] {
            self.0.landmarks()
        }
        fn parameters(&self) -> &[ParameterDef] {
            self.0.parameters()
        }
        fn summary_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
            self.0.summary_quantities()
        }
        fn step_quantities(&self) -> &[linkage_core::mechanism::Quantity] {
            self.0.step_quantities()
        }
        fn simulate(&self, s: &Specimen) -> Result<Report, MechanismError> {
            self.0.simulate(s)
        }
        fn summarize_keys_into(
            &self,
            s: &Specimen,
            wanted: &dyn Fn(&str) -> bool,
            report: &mut Report,
        ) -> Result<(), MechanismError> {
            self.0.summarize_keys_into(s, wanted, report)
        }
    }

    fn bits(r: &Replicates) -> Vec<Vec<u64>> {
        r.values
            .iter()
            .map(|v| v.iter().map(|x| x.to_bits()).collect())
            .collect()
    }

    /// The replicates a mechanism prepares are those of the general path: the same values
    /// bit for bit and the same failures, for every preset on its fixture joints, link
    /// lengths near a limit position (many failures) and a key subset.
    #[test]
    fn prepared_replicates_are_the_general_replicates() {
        use jawlink_fixtures::oral_hyoid as fx;
        let named = |m: &dyn Mechanism, joints: [[f64; 2]; 4]| {
            let mut s = Specimen::new("1");
            for (l, [x, y]) in m.landmarks().iter().zip(joints) {
                s.landmarks.insert(l.name.to_string(), Point::new(x, y));
            }
            s
        };
        let mut cases: Vec<(&dyn Mechanism, Specimen)> = vec![
            (
                &oral_hyoid::ORAL_JAW,
                named(&oral_hyoid::ORAL_JAW, fx::SCIAENOPS_ORAL_JOINTS),
            ),
            (
                &oral_hyoid::OPERCULAR,
                named(&oral_hyoid::OPERCULAR, fx::SCIAENOPS_OPERCULAR_JOINTS),
            ),
            (
                &oral_hyoid::HYOID,
                named(&oral_hyoid::HYOID, fx::SCIAENOPS_HYOID_JOINTS),
            ),
            (&GenericFourBar, crank_rocker()),
        ];
        let ([g, i, c, o], angle) = jawlink_fixtures::four_bars::NEAR_TOGGLE;
        let mut lengths = Specimen::new("near-toggle");
        for (k, v) in [
            ("ground_length", g),
            ("input_length", i),
            ("coupler_length", c),
            ("output_length", o),
            ("input_angle_deg", angle.to_degrees()),
            ("input_rotation_deg", 4.0),
        ] {
            lengths.parameters.insert(k, ParamValue::Number(v));
        }
        cases.push((&GenericFourBar, lengths));
        let mc = MonteCarlo {
            replicates: 300,
            seed: 22,
        };
        let mut failed = 0;
        for (m, s) in &cases {
            assert!(
                m.prepare_replicates(s, &[], &["kt".into()]).is_some(),
                "{}",
                m.id()
            );
            let full = m.simulate(s).unwrap();
            let headline = Report {
                summary: full.summary[..1].to_vec(),
                ..Report::default()
            };
            for (estimate, sd) in [(&full, 0.05), (&headline, 0.3)] {
                let model = ErrorModel::isotropic(sd).unwrap();
                let fast = simulate_replicates(*m, s, estimate, &model, mc, 7).unwrap();
                let general =
                    simulate_replicates(&Unprepared(*m), s, estimate, &model, mc, 7).unwrap();
                assert_eq!(fast.keys, general.keys, "{}", m.id());
                assert_eq!(bits(&fast), bits(&general), "{} sd {sd}", m.id());
                assert_eq!(fast.failures, general.failures, "{} sd {sd}", m.id());
                failed += fast.n_failed();
            }
        }
        assert!(failed > 0, "some replicates fail");
    }

    #[test]
    fn per_landmark_table_needs_every_landmark() {
        let s = crank_rocker();
        let model = ErrorModel::per_landmark(
            [("input_pivot".to_owned(), 0.1)].into_iter().collect(),
            None,
        )
        .unwrap();
        assert!(matches!(
            perturbed(&GenericFourBar, &s, &model),
            Err(UncertaintyError::MissingSd { .. })
        ));
        assert!(ErrorModel::isotropic(-1.0).is_err());
        assert!(ErrorModel::isotropic(f64::NAN).is_err());
    }

    #[test]
    fn type_7_quantiles() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&x, 0.0), 1.0);
        assert_eq!(quantile_sorted(&x, 1.0), 5.0);
        assert_eq!(quantile_sorted(&x, 0.5), 3.0);
        assert!((quantile_sorted(&x, 0.975) - 4.9).abs() < 1e-12);
        assert_eq!(quantile_sorted(&[7.0], 0.025), 7.0);
        assert_eq!(quantile(&mut [7.0], 0.975), 7.0);
    }

    #[test]
    fn quantiles_by_selection_equal_those_of_the_sorted_sample() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n in [1, 2, 3, 39, 40, 41, 1000] {
            // Ties and signed zeros included.
            let x: Vec<f64> = (0..n)
                .map(|i| match i % 7 {
                    0 => 0.0,
                    1 => -0.0,
                    2 => 1.5,
                    _ => StandardNormal.sample(&mut rng),
                })
                .collect();
            let mut sorted = x.clone();
            sorted.sort_by(f64::total_cmp);
            for p in [0.0, 0.025, 0.5, 0.975, 1.0] {
                let mut work = x.clone();
                let (a, b) = (quantile(&mut work, p), quantile_sorted(&sorted, p));
                assert_eq!(a.to_bits(), b.to_bits(), "n {n} p {p}");
            }
        }
    }
}
