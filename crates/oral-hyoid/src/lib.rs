//! # oral-hyoid
//!
//! The four-bar linkages of the fish head other than the pharyngeal jaws, on
//! [`linkage_core`], all configurations of one engine ([`model::FourBarModel`]):
//!
//! - [`GenericFourBar`] (`four-bar`): any four joints, counterclockwise positive, signed KT;
//!   its [`Mechanism::declare`](linkage_core::mechanism::Mechanism::declare) builds a
//!   [`UserFourBar`] from a specimen set's `[linkage]` table.
//! - [`ORAL_JAW`] (`oral`): lower jaw, maxilla, nasal (Westneat 1990, 1994).
//! - [`OPERCULAR`] (`opercular`): opercle, interopercle, lower jaw (Anker 1974; Westneat 1990).
//! - [`HYOID`] (`hyoid`): neurocranium, hyoid, sternohyoideus (Muller 1987; Westneat 1990).
//! - [`JawLever`] (`jaw-lever`): the lower jaw as a lever, closing and opening MA, adductor
//!   EMA and static bite force through jaw closing (not a four-bar; Westneat 2003).
//!
//! The presets are [`preset::Preset`]s, typed declarations a preset in any crate can use
//! too (`docs/extending.md`).
//!
//! The presets derive the opening direction from the anatomy, so a positive
//! `input_rotation_deg` always opens the mouth and a mirror-image specimen gives the same KT.
//! Every mechanism accepts either the four joint landmarks or, instead, link lengths
//! (`ground_length`, `input_length`, `coupler_length`, `output_length` with `diagonal` or
//! `input_angle_deg`); landmarks are then not needed. Format and conventions:
//! `docs/oral-hyoid.md`.
//!
//! ```
//! use linkage_core::prelude::*;
//! use oral_hyoid::ORAL_JAW;
//! let mut s = Specimen::new("red drum 1");
//! for (name, x, y) in [
//!     ("quadrate_articular", 0.0, 0.0),
//!     ("lower_jaw_maxilla", -1.8, 0.2),
//!     ("maxilla_nasal", -2.8, 1.2),
//!     ("nasal_neurocranium", -1.0, 2.4),
//! ] {
//!     s.landmarks.insert(name.into(), Point::new(x, y));
//! }
//! let r = ORAL_JAW.simulate(&s).unwrap();
//! let kt = r.summary_value("maxillary_kt").unwrap();
//! assert!((0.5..1.5).contains(&kt));
//! assert_eq!(r.summary_value("kt"), Some(kt));
//! ```

pub mod construct;
mod draw;
pub mod error;
pub mod generic;
pub mod jaw_lever;
pub mod model;
pub mod preset;
pub mod presets;
pub mod sweep;
pub mod user;

pub use error::OralHyoidError;
pub use generic::{GENERIC_ID, GenericFourBar};
pub use jaw_lever::{JAW_LEVER_ID, JawLever};
pub use presets::{HYOID, OPERCULAR, ORAL_JAW};
pub use user::UserFourBar;
