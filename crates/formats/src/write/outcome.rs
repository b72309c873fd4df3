//! What the writers read of a run: a set ([`WrittenSet`]: its header, mechanism and the
//! summary quantities reported) and, per specimen, an [`Outcome`] (its report or failure,
//! grouping cells and propagated error).

use comparative::uncertainty::Propagated;
use linkage_core::mechanism::{Mechanism, Quantity};
use linkage_core::report::Report;

use crate::Failure;
use crate::set::SetHeader;

/// A set as the writers see it. The cli's prepared set implements it; a script implements it
/// for a header and a mechanism of its own.
pub trait WrittenSet: Sync {
    /// The set's header as read (source, species, units, grouping columns).
    fn header(&self) -> &SetHeader;
    /// The mechanism the set runs.
    fn mechanism(&self) -> &dyn Mechanism;
    /// The summary quantities reported for the set, in the mechanism's order (the summary
    /// columns); by default all of the mechanism's.
    fn summary_quantities(&self) -> &[Quantity] {
        self.mechanism().summary_quantities()
    }
    /// The set's label in every output: its file as given.
    fn label(&self) -> &str {
        &self.header().source.name
    }
}

/// The result for one specimen.
#[derive(Debug)]
pub struct Outcome {
    /// Specimen id (`#n` when the file gave none).
    pub id: String,
    /// The tpsDig image, if any.
    pub image: Option<String>,
    /// The specimen's own species (a CSV `species` cell), when it has one.
    pub species: Option<String>,
    /// Its grouping cells, in the order of the set's `group_columns`.
    pub groups: Vec<String>,
    /// Which digitization of the specimen this is (the landmark CSV's `replicate` column).
    pub replicate: Option<String>,
    /// When the simulation failed and the caller asked for it (the cli's `Extras::rest`):
    /// the specimen at rest ([`linkage_core::mechanism::Mechanism::rest`]).
    pub rest: Option<Report>,
    /// The report, or why there is none.
    pub result: Result<Report, Failure>,
    /// The propagated digitization error (`--digitization-error`), or why there is none.
    pub uncertainty: Option<Box<Propagated>>,
}

impl Outcome {
    /// The specimen's species: its own, else its set's.
    pub fn species<'a>(&'a self, set: &'a (impl WrittenSet + ?Sized)) -> Option<&'a str> {
        self.species.as_deref().or(set.header().species.as_deref())
    }
}
