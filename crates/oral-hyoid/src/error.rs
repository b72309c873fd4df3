//! The crate's errors, converted to [`MechanismError`] at the trait boundary.

use linkage_core::error::LinkageError;
use linkage_core::mechanism::{MechanismError, SpecimenError};

/// Why an oral, opercular, hyoid or user-declared four-bar could not be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OralHyoidError {
    /// The specimen's landmarks or parameters are unusable.
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    /// The linkage could not be built or moved.
    #[error("{context}: {source}")]
    Linkage {
        /// Where (`building the four-bar`, `sweep`).
        context: String,
        /// The engine's error.
        source: LinkageError,
    },
}

impl OralHyoidError {
    /// Wraps an engine error with where it happened.
    pub(crate) fn linkage(context: impl Into<String>, source: LinkageError) -> Self {
        Self::Linkage {
            context: context.into(),
            source,
        }
    }
}

impl From<OralHyoidError> for MechanismError {
    fn from(e: OralHyoidError) -> Self {
        match e {
            OralHyoidError::Specimen(s) => MechanismError::Specimen(s),
            OralHyoidError::Linkage { context, source } => {
                MechanismError::Linkage { context, source }
            }
        }
    }
}

/// A [`SpecimenError::BadParameter`] for `parameter`.
pub(crate) fn bad_parameter(parameter: &str, reason: impl Into<String>) -> SpecimenError {
    SpecimenError::BadParameter {
        parameter: parameter.to_owned(),
        reason: reason.into(),
    }
}
