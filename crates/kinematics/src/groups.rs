//! Summaries of strikes by group (species, individual, any value the strikes carry): for
//! every per-strike quantity, the number of strikes with a value, their mean and their
//! sample standard deviation.
//!
//! The per-strike quantities ([`strike_values`]) are each series' range (`<series>_range`:
//! the excursion of a gape or a rotation within the strike), each ratio of ranges by its
//! name (the in-vivo KT), and with a four-bar its `kt_range`, `kt_slope` and `model_kt`;
//! [`summarize_values`] takes any others (the CLI adds a modelling mechanism's KT).
//!
//! ```
//! use kinematics::groups::{summarize, GroupRow};
//! # use kinematics::{measure, scheme::*, strike::Strike};
//! # use linkage_core::geometry::Point;
//! # use std::sync::Arc;
//! # let gape = Measurement { name: "gape".into(),
//! #     kind: MeasurementKind::Distance { from: "a".into(), to: "b".into() } };
//! # let scheme = Scheme::new(vec![gape], vec![], None, DEFAULT_RIGIDITY_CV).unwrap();
//! # let strike = |open: f64| {
//! #     let mut s = Strike::new("s", Arc::from(vec!["a".into(), "b".into()]));
//! #     s.push_frame(0, [Some(Point::new(0.0, 0.0)), Some(Point::new(0.0, 1.0))]).unwrap();
//! #     s.push_frame(1, [Some(Point::new(0.0, 0.0)), Some(Point::new(0.0, 1.0 + open))]).unwrap();
//! #     measure(&scheme, &s).unwrap()
//! # };
//! let (a, b, c) = (strike(1.0), strike(3.0), strike(5.0));
//! let rows = summarize([(vec!["bass".to_owned()], &a), (vec!["bass".to_owned()], &b),
//!                       (vec!["pike".to_owned()], &c)]);
//! assert_eq!(rows[0].measurement, "gape_range");
//! assert_eq!((rows[0].n, rows[0].mean, rows[0].sd), (2, Some(2.0), Some(2f64.sqrt())));
//! assert_eq!((rows[1].group[0].as_str(), rows[1].n, rows[1].sd), ("pike", 1, None));
//! ```

use crate::StrikeKinematics;
use crate::scheme::Unit;

/// One group's summary of one per-strike quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupRow {
    /// The group's values, one per grouping (as given to [`summarize`]).
    pub group: Vec<String>,
    /// The quantity (`gape_range`, `kt_in_vivo`, `kt_range`, ...).
    pub measurement: String,
    /// Its unit: a series' unit, `None` for ratios and KTs (dimensionless).
    pub unit: Option<Unit>,
    /// Strikes of the group with a value.
    pub n: usize,
    /// Their mean (absent without a value).
    pub mean: Option<f64>,
    /// Their sample standard deviation (absent below two values).
    pub sd: Option<f64>,
}

/// The per-strike quantities summarized by group, in order: each series' range, each
/// ratio, the four-bar's KTs; with their units and values (absent when the strike has none).
pub fn strike_values(k: &StrikeKinematics) -> Vec<(String, Option<Unit>, Option<f64>)> {
    let mut out: Vec<(String, Option<Unit>, Option<f64>)> = k
        .series
        .iter()
        .map(|s| (format!("{}_range", s.name), Some(s.unit), s.summary.range))
        .collect();
    out.extend(k.ratios.iter().map(|r| (r.name.clone(), None, r.value)));
    if let Some(f) = &k.four_bar {
        for (name, v) in [
            ("kt_range", f.kt_range),
            ("kt_slope", f.kt_slope),
            ("model_kt", f.model_kt),
        ] {
            out.push((name.to_owned(), None, v));
        }
    }
    out
}

/// Summaries by group: groups in order of first appearance, then quantities in
/// [`strike_values`] order. Non-finite values are left out like absent ones.
pub fn summarize<'a>(
    strikes: impl IntoIterator<Item = (Vec<String>, &'a StrikeKinematics)>,
) -> Vec<GroupRow> {
    summarize_values(
        strikes
            .into_iter()
            .map(|(group, k)| (group, strike_values(k))),
    )
}

/// [`summarize`] of any per-strike quantities (name, unit, value), such as
/// [`strike_values`] with the KT of a mechanism that models the strikes: groups in order of
/// first appearance, quantities in order of first appearance within each.
///
/// ```
/// use kinematics::groups::summarize_values;
/// let rows = summarize_values([
///     (vec!["bass".to_owned()], vec![("mechanism_kt".to_owned(), None, Some(0.5))]),
///     (vec!["bass".to_owned()], vec![("mechanism_kt".to_owned(), None, Some(0.7))]),
/// ]);
/// assert_eq!((rows[0].n, rows[0].mean), (2, Some(0.6)));
/// ```
pub fn summarize_values(
    strikes: impl IntoIterator<Item = (Vec<String>, Vec<(String, Option<Unit>, Option<f64>)>)>,
) -> Vec<GroupRow> {
    // (group, quantities: (name, unit, values))
    type Quantities = Vec<(String, Option<Unit>, Vec<f64>)>;
    let mut groups: Vec<(Vec<String>, Quantities)> = Vec::new();
    for (group, values) in strikes {
        let i = match groups.iter().position(|(g, _)| *g == group) {
            Some(i) => i,
            None => {
                groups.push((group, Vec::new()));
                groups.len() - 1
            }
        };
        let quantities = &mut groups[i].1;
        for (name, unit, value) in values {
            let q = match quantities.iter().position(|(n, _, _)| *n == name) {
                Some(q) => q,
                None => {
                    quantities.push((name, unit, Vec::new()));
                    quantities.len() - 1
                }
            };
            quantities[q].2.extend(value.filter(|v| v.is_finite()));
        }
    }
    groups
        .into_iter()
        .flat_map(|(group, quantities)| {
            quantities.into_iter().map(move |(measurement, unit, v)| {
                let (mean, sd) = mean_sd(&v);
                GroupRow {
                    group: group.clone(),
                    measurement,
                    unit,
                    n: v.len(),
                    mean,
                    sd,
                }
            })
        })
        .collect()
}

/// Mean and sample standard deviation (`n - 1`), absent below one and two values.
fn mean_sd(v: &[f64]) -> (Option<f64>, Option<f64>) {
    if v.is_empty() {
        return (None, None);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.len() > 1)
        .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(mean), sd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sd_are_absent_without_enough_values() {
        assert_eq!(mean_sd(&[]), (None, None));
        assert_eq!(mean_sd(&[2.0]), (Some(2.0), None));
        let (m, s) = mean_sd(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, Some(2.5));
        assert!((s.unwrap() - 1.290_994_448_735_805_6).abs() < 1e-12);
    }
}
