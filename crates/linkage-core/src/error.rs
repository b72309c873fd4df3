//! The engine's errors: each variant says when it occurs and what to do about it.

/// Why a four-bar could not be built, assembled, driven or loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkageError {
    /// Two joints of one link coincide (a link of zero length), or a coordinate is not a
    /// finite number. Check the digitized landmarks of that link.
    #[error("the {link} link is degenerate: {reason}")]
    Degenerate {
        /// Which link (`"input"`, `"coupler"`, `"output"`, `"ground"`).
        link: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Link lengths that can never form a closed loop. The message names the inequality
    /// that fails; re-measure the links.
    #[error("these link lengths cannot form a closed four-bar: {inequality}")]
    InvalidLengths {
        /// The failed condition, with numbers.
        inequality: String,
    },
    /// The coupler and output cannot meet at this input angle: the motion went past a limit
    /// position (toggle) of the input. Ask for a smaller motion.
    #[error(
        "the linkage cannot close at input angle {input_angle_deg:.4}° (past a limit position)"
    )]
    CannotClose {
        /// Input link direction angle, degrees, counterclockwise from +x.
        input_angle_deg: f64,
    },
    /// The coupler and output are aligned (transmission angle 0° or 180°): velocities and
    /// forces are undefined at this toggle position.
    #[error("toggle position at input angle {input_angle_deg:.4}°: coupler and output are aligned")]
    Toggle {
        /// Input link direction angle, degrees.
        input_angle_deg: f64,
    },
    /// A muscle (distance) driver asked for a length the linkage cannot reach before a limit
    /// position. Ask for less shortening; the reachable range is given.
    #[error(
        "length {target:.6} cannot be reached: lengths between {reachable_min:.6} and {reachable_max:.6} are reachable from the current position"
    )]
    LengthUnreachable {
        /// Requested length.
        target: f64,
        /// Shortest length reached while searching.
        reachable_min: f64,
        /// Longest length reached while searching.
        reachable_max: f64,
    },
    /// A force asked at a point that cannot move along the requested direction (the
    /// transmission is zero there): the output force is unbounded. Choose another direction.
    #[error("the point cannot move along the requested direction: no force transmission")]
    NoTransmission,
    /// A parameter of the request is out of range (a negative step count, a NaN angle).
    #[error("invalid request: {0}")]
    InvalidRequest(String),
}
