//! # linkage-core
//!
//! The planar four-bar engine under every jawlink mechanism: closed-form assembly in either
//! assembly mode, rotation and muscle-length drivers, the analytic velocity solution
//! (instantaneous kinematic transmission), finite KT over a motion, Grashof classification,
//! force transmission by virtual work and by joint statics, lever helpers, and the
//! [`mechanism::Mechanism`] abstraction the CLI runs.
//!
//! ```
//! use linkage_core::prelude::*;
//! let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
//! let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
//! let motion = fb.sweep(rad(30.0), 30).unwrap();
//! let kt = motion.finite_kt(Link::Output, Link::Input).unwrap();
//! let kt0 = fb.instantaneous_kt(&fb.start_pose(), Link::Output).unwrap();
//! assert!((kt - kt0).abs() < 0.5);
//! ```

pub mod classify;
pub mod driver;
pub mod error;
pub mod force;
pub mod fourbar;
pub mod geometry;
pub mod lever;
pub mod mechanism;
pub mod motion;
pub mod parameters;
pub mod report;
pub mod statics;

/// The types most users need, in one import.
pub mod prelude {
    pub use crate::classify::GrashofType;
    pub use crate::driver::{LengthChange, LengthDriver};
    pub use crate::error::LinkageError;
    pub use crate::force::PointForce;
    pub use crate::fourbar::{
        AngularVelocities, AssemblyMode, FourBar, Link, LinkLengths, PointId, Pose,
    };
    pub use crate::geometry::{Point, Vector, angle_at, deg, rad};
    pub use crate::mechanism::{
        LandmarkDef, Mechanism, MechanismError, ParamValue, ParameterDef, Parameters, Quantity,
        Specimen, SpecimenError,
    };
    pub use crate::motion::Motion;
    pub use crate::report::Report;
}
