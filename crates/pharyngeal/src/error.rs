//! The crate's errors, converted into [`MechanismError`] for the CLI.

use linkage_core::error::LinkageError;
use linkage_core::mechanism::{MechanismError, SpecimenError};

/// Why a pharyngeal bite could not be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PharyngealError {
    /// Landmarks or parameters are unusable.
    #[error(transparent)]
    Specimen(#[from] SpecimenError),
    /// The digitized landmarks do not form a four-bar 8-5-3-2 (coincident joints, or OP,
    /// EB4 and PB3 aligned). Check landmarks 2, 3, 5 and 8.
    #[error("initial configuration: {0}")]
    Initial(LinkageError),
    /// The linkage cannot reach the LP length of this step (it went past a limit position):
    /// ask for less shortening.
    #[error("step {step} ({percent:.1}% LP shortening): {source}")]
    Step {
        /// 1-based step number.
        step: usize,
        /// LP shortening of that step, percent of rest length.
        percent: f64,
        /// The engine's error.
        source: LinkageError,
    },
}

impl From<PharyngealError> for MechanismError {
    fn from(e: PharyngealError) -> Self {
        match e {
            PharyngealError::Specimen(s) => MechanismError::Specimen(s),
            PharyngealError::Initial(source) => MechanismError::Linkage {
                context: "initial configuration".into(),
                source,
            },
            PharyngealError::Step {
                step,
                percent,
                source,
            } => MechanismError::Linkage {
                context: format!("step {step} ({percent:.1}% LP shortening)"),
                source,
            },
        }
    }
}
