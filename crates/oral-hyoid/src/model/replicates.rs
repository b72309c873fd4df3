//! Monte Carlo replicates of one specimen with what does not change between them resolved
//! once ([`linkage_core::mechanism::Mechanism::prepare_replicates`]): the settings its
//! parameters ask for, where each joint is among its landmarks, which summary values are
//! wanted and where each goes. A replicate then runs the same [`FourBarModel::run`] and
//! [`FourBarModel::summary_with`] as [`FourBarModel::summarize_keys_into`], so its values
//! are those, bit for bit, and so are its errors.

use std::borrow::Cow;

use linkage_core::geometry::Point;
use linkage_core::mechanism::{Key, MechanismError, ParamValue, ReplicateEvaluator, Specimen};

use super::FourBarModel;
use super::outputs::RowSink;
use super::run::{Input, Settings};
use crate::construct;

/// One specimen's replicates, prepared ([`FourBarModel::prepare_replicates`]).
pub struct PreparedReplicates<'a> {
    model: &'a FourBarModel,
    settings: Settings<'a>,
    /// The specimen as the engine reads it; its perturbed length parameters are set to
    /// each replicate's.
    specimen: Cow<'a, Specimen>,
    /// The perturbed length parameters, in the caller's order.
    length_keys: Vec<String>,
    /// Whether the four-bar is built from link lengths, when no perturbed length can change
    /// that (`None`: decided per replicate, as the specimen's lengths are).
    from_lengths: Option<bool>,
    /// Where each landmark the run reads ([`FourBarModel::reads`]) is among the
    /// specimen's.
    reads: Vec<Option<usize>>,
    /// Where the value at each position of [`FourBarModel::outputs`] goes in a row.
    slots: Vec<Option<usize>>,
    /// The positions that have a slot, ascending.
    positions: Vec<usize>,
}

impl FourBarModel {
    /// The replicates of `specimen` (as the engine reads it: aliases resolved) perturbing
    /// its landmarks and the length parameters `lengths`, giving the values of `keys`.
    /// `None` when its parameters fail (every replicate then fails as
    /// [`FourBarModel::summarize_keys_into`] does, so the caller runs that) or when `keys`
    /// repeats a key.
    pub fn prepare_replicates<'a>(
        &'a self,
        specimen: Cow<'a, Specimen>,
        lengths: &[&str],
        keys: &[Key],
    ) -> Option<PreparedReplicates<'a>> {
        let mut settings = self.settings(&specimen).ok()?;
        if keys.iter().enumerate().any(|(i, k)| keys[..i].contains(k)) {
            return None;
        }
        let mut taken = vec![false; keys.len()];
        let mut slots = Vec::with_capacity(self.outputs.len());
        for &(_, q) in &self.outputs {
            let key = &self.summary[q].key;
            let slot = keys.iter().position(|k| k == key);
            if let Some(i) = slot {
                // A key reported twice (a declaration may name two outputs alike) is read
                // from the report's first: leave that to the general path.
                if std::mem::replace(&mut taken[i], true) {
                    return None;
                }
            }
            slots.push(slot);
        }
        let positions: Vec<usize> = (0..slots.len()).filter(|&at| slots[at].is_some()).collect();
        settings.coupler = positions
            .iter()
            .any(|&at| self.reads_coupler(self.outputs[at].0, settings.frame));
        let reads = self
            .reads()
            .map(|name| specimen.landmarks.keys().position(|k| k == name))
            .collect();
        let from_lengths = (!lengths.iter().any(|k| construct::LENGTH_KEYS.contains(k)))
            .then(|| construct::has_lengths(&specimen));
        Some(PreparedReplicates {
            model: self,
            settings,
            specimen,
            length_keys: lengths.iter().map(|k| (*k).to_owned()).collect(),
            from_lengths,
            reads,
            slots,
            positions,
        })
    }
}

impl ReplicateEvaluator for PreparedReplicates<'_> {
    fn evaluate(
        &mut self,
        landmarks: &[Point],
        lengths: &[f64],
        values: &mut [f64],
    ) -> Result<(), MechanismError> {
        values.fill(f64::NAN);
        if !self.length_keys.is_empty() {
            let parameters = &mut self.specimen.to_mut().parameters;
            for (key, value) in self.length_keys.iter().zip(lengths) {
                if let Some(ParamValue::Number(v)) = parameters.get_mut(key) {
                    *v = *value;
                }
            }
        }
        let input = Input {
            specimen: &self.specimen,
            lengths: self
                .from_lengths
                .unwrap_or_else(|| construct::has_lengths(&self.specimen)),
            placed: Some((landmarks, &self.reads)),
        };
        // Read in place: a run is a few hundred bytes, and moving it out costs a copy.
        let result = self.model.run(&self.settings, &input, false);
        let run = match &result {
            Ok(run) => run,
            Err(e) => return Err(e.clone().into()),
        };
        self.model.summary_with(
            run,
            &mut RowSink {
                slots: &self.slots,
                row: values,
            },
            None,
            Some(&self.positions),
        );
        Ok(())
    }
}
