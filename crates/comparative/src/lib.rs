//! Statistics over specimens and reports, for any mechanism: they see `&dyn Mechanism`,
//! `Specimen` and `Report` only, never a particular linkage, and do no I/O.

pub mod contrast_check;
pub mod decoupling;
pub mod mean_error;
pub mod model;
pub mod multiple;
pub mod regression;
pub mod repeatability;
pub mod sensitivity;
pub mod signal;
pub mod three_point;
pub mod tree;
pub mod ttest;
pub mod uncertainty;
