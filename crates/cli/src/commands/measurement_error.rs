//! `jawlink survey --digitization-error`: the propagated measurement SD beside the
//! between-specimen SD of every species, mechanism and key, and the pairs of species whose
//! difference of means is smaller than the measurement error of those means (definitions in
//! docs/uncertainty.md).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use comparative::mean_error::sd_of_group_mean;
use comparative::uncertainty::SpecimenUncertainty;
use serde_json::{Value, json};

use super::survey::{Group, Survey, group_cells, group_header, group_json};
use formats::write::table::format_value;
use formats::write::{csv_field, number};

/// The propagated measurement variances of a survey's specimens, by species, mechanism and
/// key.
#[derive(Debug, Default)]
pub struct MeasurementErrors {
    /// (species, mechanism, key) -> (Σ sd², specimens).
    variances: BTreeMap<(String, String, String), (f64, usize)>,
}

impl MeasurementErrors {
    /// Adds one specimen's propagated SDs of the keys `wanted`.
    pub fn add(
        &mut self,
        species: &str,
        mechanism: &str,
        u: &SpecimenUncertainty,
        wanted: impl Fn(&str) -> bool,
    ) {
        for k in u.keys.iter().filter(|k| wanted(&k.key)) {
            if let Some(sd) = k.sd {
                let e = self
                    .variances
                    .entry((species.to_owned(), mechanism.to_owned(), k.key.to_string()))
                    .or_default();
                e.0 += sd * sd;
                e.1 += 1;
            }
        }
    }

    /// The measurement SD of a group, √(mean of its specimens' propagated variances), and
    /// the number of specimens it comes from.
    pub fn of(&self, g: &Group) -> Option<(f64, usize)> {
        let (sum, n) =
            self.variances
                .get(&(g.species.clone(), g.mechanism.clone(), g.key.clone()))?;
        (*n > 0).then(|| ((sum / *n as f64).sqrt(), *n))
    }

    /// The measurement SD of the group's mean over its specimens, m/√n
    /// ([`sd_of_group_mean`]).
    pub fn of_mean(&self, g: &Group) -> Option<f64> {
        let (m, _) = self.of(g)?;
        sd_of_group_mean(m * m, g.values.len())
    }
}

/// Two species compared on one mechanism and key.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// Mechanism id.
    pub mechanism: String,
    /// Summary key.
    pub key: String,
    /// First species (in the survey's order).
    pub species_a: String,
    /// Second species.
    pub species_b: String,
    /// Mean of a minus mean of b.
    pub difference: f64,
    /// √(m_a² + m_b²): the measurement SD of the difference between one specimen of each.
    pub measurement_sd: f64,
    /// Specimens of a.
    pub n_a: usize,
    /// Specimens of b.
    pub n_b: usize,
    /// √(m_a²/n_a + m_b²/n_b): the measurement SD of the difference of the two means.
    pub mean_measurement_sd: f64,
}

impl Difference {
    /// Whether |difference| < the measurement SD of the difference of the means: the species'
    /// means differ by less than the error with which those means are measured.
    pub fn within_measurement_error(&self) -> bool {
        self.difference.abs() < self.mean_measurement_sd
    }

    /// |difference| in units of its measurement SD (the smallest are the closest calls).
    fn ratio(&self) -> f64 {
        self.difference.abs() / self.mean_measurement_sd
    }
}

/// How many pairs within measurement error the table prints; the CSV has them all.
pub const PRINTED_PAIRS: usize = 10;

/// Every pair of species with the same mechanism and key, both with a mean and a
/// measurement SD.
pub fn differences(survey: &Survey, errors: &MeasurementErrors) -> Vec<Difference> {
    let groups = survey.groups();
    let mut out = Vec::new();
    for (i, a) in groups.iter().enumerate() {
        for b in &groups[i + 1..] {
            if a.mechanism != b.mechanism || a.key != b.key || a.species == b.species {
                continue;
            }
            let (Some(ma), Some(mb), Some((ea, _)), Some((eb, _)), Some(sa), Some(sb)) = (
                a.mean(),
                b.mean(),
                errors.of(a),
                errors.of(b),
                errors.of_mean(a),
                errors.of_mean(b),
            ) else {
                continue;
            };
            out.push(Difference {
                mechanism: a.mechanism.clone(),
                key: a.key.clone(),
                species_a: a.species.clone(),
                species_b: b.species.clone(),
                difference: ma - mb,
                measurement_sd: (ea * ea + eb * eb).sqrt(),
                n_a: a.values.len(),
                n_b: b.values.len(),
                mean_measurement_sd: (sa * sa + sb * sb).sqrt(),
            });
        }
    }
    out
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_owned(), format_value)
}

/// The readable tables: SDs per group, then how many pairs of species are within the
/// measurement error of their means and the [`PRINTED_PAIRS`] closest of them; `out` is the
/// directory `species-differences.csv` (every pair) is written to, if any.
pub fn table(survey: &Survey, errors: &MeasurementErrors, out: Option<&Path>) -> String {
    let groups = survey.groups();
    let w = |f: fn(&Group) -> usize, min: usize| {
        groups.iter().map(|g| f(g)).max().unwrap_or(0).max(min)
    };
    let column = survey.column_label();
    let (sw, mw, kw) = (
        w(|g| g.species.chars().count(), 7).max(column.chars().count()),
        w(|g| g.mechanism.len(), 9),
        groups
            .iter()
            .map(|g| survey.key_label(g).len())
            .max()
            .unwrap_or(0)
            .max(3),
    );
    let mut s = String::from(
        "\nmeasurement error: between-specimen SD beside the propagated measurement SD\n",
    );
    let _ = writeln!(
        s,
        "{:<sw$}  {:<mw$}  {:<kw$}  {:>6}  {:>10}  {:>14}  {:>19}",
        column, "mechanism", "key", "n", "between_sd", "measurement_sd", "mean_measurement_sd"
    );
    for g in &groups {
        let _ = writeln!(
            s,
            "{:<sw$}  {:<mw$}  {:<kw$}  {:>6}  {:>10}  {:>14}  {:>19}",
            g.species,
            g.mechanism,
            survey.key_label(g),
            g.values.len(),
            opt(g.sd()),
            opt(errors.of(g).map(|(m, _)| m)),
            opt(errors.of_mean(g)),
        );
    }
    let all = differences(survey, errors);
    let mut within: Vec<&Difference> = all
        .iter()
        .filter(|d| d.within_measurement_error())
        .collect();
    // The closest calls first: the smallest difference relative to its error.
    within.sort_by(|a, b| a.ratio().total_cmp(&b.ratio()));
    if all.is_empty() {
        return s;
    }
    let where_all = match out {
        Some(dir) => format!(
            "all {} pairs in {}",
            all.len(),
            dir.join("species-differences.csv").display()
        ),
        None => format!(
            "--out DIR writes all {} pairs to species-differences.csv",
            all.len()
        ),
    };
    let _ = writeln!(
        s,
        "\n{column} groups whose means differ by less than the measurement error of the difference of means (|mean_a − mean_b| < √(m_a²/n_a + m_b²/n_b)): {} of {} pairs{}; {where_all}",
        within.len(),
        all.len(),
        if within.len() > PRINTED_PAIRS {
            format!(", the {PRINTED_PAIRS} closest")
        } else {
            String::new()
        },
    );
    for d in within.iter().take(PRINTED_PAIRS) {
        let _ = writeln!(
            s,
            "{} {}: {} − {} = {} (measurement SD of the difference of means {})",
            d.mechanism,
            d.key,
            d.species_a,
            d.species_b,
            format_value(d.difference),
            format_value(d.mean_measurement_sd)
        );
    }
    s
}

/// The names of a pair's two groups: `species_a`, `species_b`, or the `--by` columns'
/// (`Lake_a`, `Lake_b`; several columns joined by `_`).
fn pair_columns(survey: &Survey) -> (String, String) {
    let name = survey.columns().join("_");
    (format!("{name}_a"), format!("{name}_b"))
}

/// `measurement-error.csv`: one row per group (species, or the `--by` columns), mechanism
/// and key.
pub fn groups_csv(survey: &Survey, errors: &MeasurementErrors) -> Vec<u8> {
    let mut out = Vec::new();
    group_header(&mut out, survey);
    out.extend_from_slice(
        b"mechanism,key,n,mean,between_sd,measurement_sd,n_measured,mean_measurement_sd\n",
    );
    for g in survey.groups() {
        group_cells(&mut out, survey, &g.species);
        csv_field(&mut out, &g.mechanism);
        out.push(b',');
        csv_field(&mut out, &g.key);
        let _ = write!(out, ",{}", g.values.len());
        let m = errors.of(g);
        for v in [g.mean(), g.sd(), m.map(|(m, _)| m)] {
            out.push(b',');
            if let Some(v) = v {
                number(&mut out, v);
            }
        }
        let _ = write!(out, ",{},", m.map_or(0, |(_, n)| n));
        if let Some(v) = errors.of_mean(g) {
            number(&mut out, v);
        }
        out.push(b'\n');
    }
    out
}

/// `species-differences.csv`: every pair of species on one mechanism and key.
pub fn differences_csv(survey: &Survey, errors: &MeasurementErrors) -> Vec<u8> {
    let (a, b) = pair_columns(survey);
    let mut out = format!(
        "mechanism,key,{a},{b},difference,measurement_sd,within_measurement_error,n_a,n_b,mean_measurement_sd\n"
    )
    .into_bytes();
    for d in differences(survey, errors) {
        for f in [&d.mechanism, &d.key, &d.species_a, &d.species_b] {
            csv_field(&mut out, f);
            out.push(b',');
        }
        number(&mut out, d.difference);
        out.push(b',');
        number(&mut out, d.measurement_sd);
        let _ = write!(
            out,
            ",{},{},{},",
            d.within_measurement_error(),
            d.n_a,
            d.n_b
        );
        number(&mut out, d.mean_measurement_sd);
        out.push(b'\n');
    }
    out
}

/// The JSON members `measurement_error` and `species_differences`.
pub fn json_members(survey: &Survey, errors: &MeasurementErrors) -> (Value, Value) {
    let groups: Vec<Value> = survey
        .groups()
        .into_iter()
        .map(|g| {
            let mut v = Value::Object(group_json(survey, &g.species));
            v["mechanism"] = json!(g.mechanism);
            v["key"] = json!(g.key);
            v["n"] = json!(g.values.len());
            if let Some(sd) = g.sd() {
                v["between_sd"] = json!(sd);
            }
            if let Some((m, n)) = errors.of(g) {
                v["measurement_sd"] = json!(m);
                v["n_measured"] = json!(n);
            }
            if let Some(m) = errors.of_mean(g) {
                v["mean_measurement_sd"] = json!(m);
            }
            v
        })
        .collect();
    let (a, b) = pair_columns(survey);
    let pairs: Vec<Value> = differences(survey, errors)
        .iter()
        .map(|d| {
            let mut v = json!({"mechanism": d.mechanism, "key": d.key,
                "difference": d.difference,
                "measurement_sd": d.measurement_sd, "n_a": d.n_a, "n_b": d.n_b,
                "mean_measurement_sd": d.mean_measurement_sd,
                "within_measurement_error": d.within_measurement_error()});
            v[a.as_str()] = json!(d.species_a);
            v[b.as_str()] = json!(d.species_b);
            v
        })
        .collect();
    (Value::Array(groups), Value::Array(pairs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use comparative::uncertainty::KeyUncertainty;

    fn measured(sd: f64) -> SpecimenUncertainty {
        SpecimenUncertainty {
            replicates: 10,
            seed: 1,
            stream: 0,
            keys: vec![KeyUncertainty {
                key: "kt".into(),
                estimate: 1.0,
                mean: Some(1.0),
                sd: Some(sd),
                q025: None,
                q975: None,
                n_ok: 10,
                n_failed: 0,
            }],
            failures: Vec::new(),
            n_failed: 0,
        }
    }

    /// Many species: the table prints the closest few of the pairs within error and says
    /// how many there are; the CSV has every pair.
    #[test]
    fn prints_the_closest_pairs_and_counts_the_rest() {
        let mut survey = Survey::default();
        let mut errors = MeasurementErrors::default();
        for i in 0..20 {
            let species = format!("S{i:02}");
            // Means 1 + 0.0001·i², measured with SD 0.1: every pair is within error, and
            // S00 and S01 are the closest.
            let kt = 1.0 + 0.0001 * (i * i) as f64;
            survey.add(&species, "oral", &[("kt".into(), kt)]);
            errors.add(&species, "oral", &measured(0.1), |k| k == "kt");
        }
        let t = table(&survey, &errors, Some(Path::new("res")));
        assert!(
            t.contains(": 190 of 190 pairs, the 10 closest; all 190 pairs in res"),
            "{t}"
        );
        assert_eq!(t.matches("oral kt: ").count(), PRINTED_PAIRS);
        let first = t.lines().find(|l| l.starts_with("oral kt: ")).unwrap();
        assert!(first.starts_with("oral kt: S00 − S01 = "), "{t}");
        let csv = String::from_utf8(differences_csv(&survey, &errors)).unwrap();
        assert_eq!(csv.lines().count(), 1 + 190);
    }

    #[test]
    fn flags_a_difference_smaller_than_the_measurement_error() {
        let mut survey = Survey::default();
        let mut errors = MeasurementErrors::default();
        for (species, kt, sd) in [
            ("A", 1.0, 0.3),
            ("A", 1.2, 0.4),
            ("B", 1.5, 0.1),
            ("C", 1.15, 0.2),
        ] {
            survey.add(species, "oral", &[("kt".into(), kt)]);
            errors.add(species, "oral", &measured(sd), |k| k == "kt");
        }
        let a = survey.groups()[0].clone();
        let (m, n) = errors.of(&a).unwrap();
        assert_eq!(n, 2);
        assert!((m - (0.125f64).sqrt()).abs() < 1e-12);
        // A's mean of 2 specimens is measured with SD √(0.125/2) = 0.25.
        assert!((errors.of_mean(&a).unwrap() - 0.25).abs() < 1e-12);
        let d = differences(&survey, &errors);
        assert_eq!(d.len(), 3);
        // A − B = 1.1 − 1.5 = −0.4 against the means' √(0.125/2 + 0.01) ≈ 0.269: the means
        // differ (one specimen of each, √(0.125 + 0.01) ≈ 0.367, would not tell either).
        assert!((d[0].mean_measurement_sd - (0.0625f64 + 0.01).sqrt()).abs() < 1e-12);
        assert!((d[0].measurement_sd - (0.135f64).sqrt()).abs() < 1e-12);
        assert!(!d[0].within_measurement_error());
        // A − C = −0.05 against √(0.0625 + 0.04) ≈ 0.32: within the error.
        assert!(d[1].within_measurement_error());
        // B − C = 0.35 against √(0.01 + 0.04) ≈ 0.224: the means differ, although one
        // specimen of each (the same SD here, n = 1) could not tell them apart any better.
        assert!(!d[2].within_measurement_error());
        let csv = String::from_utf8(differences_csv(&survey, &errors)).unwrap();
        assert!(csv.contains("oral,kt,A,C,"));
        let t = table(&survey, &errors, None);
        assert!(
            t.contains(": 1 of 3 pairs; --out DIR writes all 3 pairs"),
            "{t}"
        );
        assert!(t.contains("oral kt: A − C = "), "{t}");
        assert!(!t.contains("A − B"), "{t}");
    }
}
