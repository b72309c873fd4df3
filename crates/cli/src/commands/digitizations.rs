//! A specimen digitized several times (the landmark CSV's `replicate` column) is one
//! specimen in a comparison: `survey` and `decouple` average its digitizations into one
//! report, so that species statistics count specimens, not photographs.

use std::collections::HashMap;

use linkage_core::mechanism::Key;
use linkage_core::report::Report;

use crate::pipeline::Outcome;

/// The digitizations of a set's specimens, gathered by specimen id in first-seen order.
#[derive(Debug, Default)]
pub struct Digitizations {
    specimens: Vec<Digitized>,
    /// Where each specimen id is in `specimens`.
    index: HashMap<String, usize>,
}

#[derive(Debug)]
struct Digitized {
    /// The first digitization's outcome, without its report.
    first: Outcome,
    /// Per summary key (first-seen order): the sum of its values and how many gave it.
    sums: Vec<(Key, f64, usize)>,
    /// The first digitization's labels.
    labels: Vec<(Key, Key)>,
}

impl Digitizations {
    /// Adds one digitization of `outcome.id` with its report.
    pub fn add(&mut self, outcome: &Outcome, report: &Report) {
        let i = match self.index.get(&outcome.id) {
            Some(&i) => i,
            None => {
                self.index.insert(outcome.id.clone(), self.specimens.len());
                self.specimens.push(Digitized {
                    first: Outcome {
                        id: outcome.id.clone(),
                        image: outcome.image.clone(),
                        species: outcome.species.clone(),
                        groups: outcome.groups.clone(),
                        replicate: None,
                        rest: None,
                        result: Ok(Report::default()),
                        uncertainty: outcome.uncertainty.clone(),
                    },
                    sums: Vec::new(),
                    labels: report.labels.clone(),
                });
                self.specimens.len() - 1
            }
        };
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
    /// and groups (and propagated error, an upper bound for the mean's), with a report whose
    /// summary holds each key's mean over the digitizations that gave it.
    pub fn means(self) -> impl Iterator<Item = Outcome> {
        self.specimens.into_iter().map(|d| {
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
}
