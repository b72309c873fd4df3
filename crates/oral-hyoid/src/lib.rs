//! # oral-hyoid
//!
//! The four-bar linkages of the fish head other than the pharyngeal jaws, on
//! [`linkage_core`]: the generic four-bar the CLI runs on any four joints
//! ([`GenericFourBar`], id `four-bar`), and the presets built on the same engine.
//!
//! Every mechanism here accepts either the four joint landmarks or, instead, link lengths
//! (`ground_length`, `input_length`, `coupler_length`, `output_length` with `diagonal` or
//! `input_angle_deg`); landmarks are then not needed. See `docs/oral-hyoid.md`.

mod closure;
pub mod construct;
mod draw;
pub mod error;
pub mod generic;
pub mod model;
pub mod presets;
pub mod user;

pub use error::OralHyoidError;
pub use generic::{GENERIC_ID, GenericFourBar};
pub use presets::{Hyoid, Opercular, OralJaw};
pub use user::UserFourBar;
