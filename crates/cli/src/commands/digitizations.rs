//! A specimen digitized several times (the landmark CSV's `replicate` column) is one
//! specimen in a comparison: `survey` and `decouple` average its digitizations into one
//! report, so that species statistics count specimens, not photographs, and its propagated
//! error becomes that of the mean (`comparative::mean_error`).

use std::collections::HashMap;

use comparative::mean_error;
use comparative::uncertainty::SpecimenUncertainty;
use linkage_core::mechanism::Key;
use linkage_core::report::Report;

use comparative::uncertainty::Propagated;
use formats::write::Outcome;

/// The digitizations of a set's specimens, gathered by species and specimen id (a file with
/// a `species` column may number each species' fish from 1) in first-seen order.
#[derive(Debug, Default)]
pub struct Digitizations {
    specimens: Vec<Digitized>,
    /// Where each (species, specimen id) is in `specimens`.
    index: HashMap<(Option<String>, String), usize>,
}

#[derive(Debug)]
struct Digitized {
    /// The first digitization's outcome, without its report.
    first: Outcome,
    /// Per summary key (first-seen order): the sum of its values and how many gave it.
    sums: Vec<(Key, f64, usize)>,
    /// The first digitization's labels.
    labels: Vec<(Key, Key)>,
    /// Each digitization's propagated error, when errors are propagated.
    errors: Vec<Option<Propagated>>,
}

impl Digitizations {
    /// Adds one digitization of `outcome.id` with its report.
    pub fn add(&mut self, outcome: &Outcome, report: &Report) {
        let key = (outcome.species.clone(), outcome.id.clone());
        let i = match self.index.get(&key) {
            Some(&i) => i,
            None => {
                self.index.insert(key, self.specimens.len());
                self.specimens.push(Digitized {
                    first: Outcome {
                        id: outcome.id.clone(),
                        image: outcome.image.clone(),
                        species: outcome.species.clone(),
                        groups: outcome.groups.clone(),
                        replicate: None,
                        rest: None,
                        result: Ok(Report::default()),
                        uncertainty: None,
                    },
                    sums: Vec::new(),
                    labels: report.labels.clone(),
                    errors: Vec::new(),
                });
                self.specimens.len() - 1
            }
        };
        self.specimens[i]
            .errors
            .push(outcome.uncertainty.as_deref().cloned());
        let sums = &mut self.specimens[i].sums;
        for (key, value) in &report.summary {
            match sums.iter_mut().find(|(k, _, _)| k == key) {
                Some((_, sum, n)) => {
                    *sum += value;
                    *n += 1;
                }
                None => sums.push((key.clone(), *value, 1)),
            }
        }
    }

    /// One outcome per specimen, in first-seen order: the first digitization's id, species
    /// and groups, with a report whose summary holds each key's mean over the digitizations
    /// that gave it, and the propagated error of that mean ([`mean_error::of_mean`]; the
    /// first failure's message when a digitization's propagation failed).
    pub fn means(self) -> impl Iterator<Item = Outcome> {
        self.specimens.into_iter().map(|mut d| {
            d.first.uncertainty = error_of_mean(&d.errors).map(Box::new);
            let mut report = Report {
                labels: d.labels,
                ..Report::default()
            };
            for (key, sum, n) in d.sums {
                report.push_summary(key, sum / n as f64);
            }
            Outcome {
                result: Ok(report),
                ..d.first
            }
        })
    }
}

/// The propagated error of a mean of digitizations: absent without propagation, the first
/// failure when one failed, else [`mean_error::of_mean`].
fn error_of_mean(errors: &[Option<Propagated>]) -> Option<Propagated> {
    let mut parts: Vec<&SpecimenUncertainty> = Vec::new();
    for e in errors {
        match e {
            None => return None,
            Some(Err(message)) => return Some(Err(message.clone())),
            Some(Ok(u)) => parts.push(u),
        }
    }
    mean_error::of_mean(&parts).map(Ok)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(id: &str, replicate: &str) -> Outcome {
        Outcome {
            id: id.into(),
            image: None,
            species: Some("Sp".into()),
            groups: vec![replicate.into()],
            replicate: Some(replicate.into()),
            rest: None,
            result: Ok(Report::default()),
            uncertainty: None,
        }
    }

    fn report(values: &[(&'static str, f64)]) -> Report {
        let mut r = Report::default();
        for (k, v) in values {
            r.push_summary(*k, *v);
        }
        r
    }

    #[test]
    fn digitizations_of_a_specimen_average_into_one() {
        let mut d = Digitizations::default();
        d.add(&outcome("a", "1"), &report(&[("kt", 1.0), ("ma", 4.0)]));
        d.add(&outcome("b", "1"), &report(&[("kt", 5.0)]));
        d.add(&outcome("a", "2"), &report(&[("kt", 2.0)]));
        let means: Vec<Outcome> = d.means().collect();
        assert_eq!(means.len(), 2);
        let a = means[0].result.as_ref().unwrap();
        assert_eq!(means[0].id, "a");
        assert_eq!(a.summary_value("kt"), Some(1.5));
        // Only one digitization gave `ma`: its value.
        assert_eq!(a.summary_value("ma"), Some(4.0));
        assert_eq!(
            means[1].result.as_ref().unwrap().summary_value("kt"),
            Some(5.0)
        );
        assert_eq!(means[0].replicate, None);
    }

    fn propagated(sd: f64) -> Option<Box<Propagated>> {
        use comparative::uncertainty::KeyUncertainty;
        Some(Box::new(Ok(SpecimenUncertainty {
            replicates: 50,
            seed: 1,
            stream: 3,
            keys: vec![KeyUncertainty {
                key: "kt".into(),
                estimate: 1.0,
                mean: Some(1.0),
                sd: Some(sd),
                q025: None,
                q975: None,
                n_ok: 50,
                n_failed: 0,
            }],
            failures: Vec::new(),
            n_failed: 0,
        })))
    }

    /// Issue 22: the mean of two digitizations with propagated SDs 0.3 and 0.4 is measured
    /// with SD √(0.09 + 0.16)/2 = 0.25, not the first's 0.3; and two species' fish `a` are
    /// two specimens.
    #[test]
    fn the_mean_carries_the_error_of_a_mean_and_species_keep_fish_apart() {
        let mut d = Digitizations::default();
        let with = |sd, replicate, species: &str| Outcome {
            uncertainty: propagated(sd),
            species: Some(species.into()),
            ..outcome("a", replicate)
        };
        d.add(&with(0.3, "1", "Sp"), &report(&[("kt", 1.0)]));
        d.add(&with(0.4, "2", "Sp"), &report(&[("kt", 2.0)]));
        d.add(&with(0.2, "1", "Other"), &report(&[("kt", 7.0)]));
        let means: Vec<Outcome> = d.means().collect();
        assert_eq!(means.len(), 2);
        let u = means[0].uncertainty.as_deref().unwrap().as_ref().unwrap();
        assert!((u.key("kt").unwrap().sd.unwrap() - 0.25).abs() < 1e-15);
        assert_eq!(
            means[0].result.as_ref().unwrap().summary_value("kt"),
            Some(1.5)
        );
        let other = means[1].uncertainty.as_deref().unwrap().as_ref().unwrap();
        assert_eq!(other.key("kt").unwrap().sd, Some(0.2));
        assert_eq!(means[1].species.as_deref(), Some("Other"));
        // A failed propagation of one digitization is the mean's failure.
        let mut d = Digitizations::default();
        d.add(&with(0.3, "1", "Sp"), &report(&[("kt", 1.0)]));
        let mut failed = with(0.3, "2", "Sp");
        failed.uncertainty = Some(Box::new(Err("no".into())));
        d.add(&failed, &report(&[("kt", 1.0)]));
        let m = d.means().next().unwrap();
        assert_eq!(m.uncertainty.as_deref(), Some(&Err("no".to_owned())));
    }
}
