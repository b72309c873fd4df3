//! The planar four-bar: construction from joints or link lengths, closed-form assembly,
//! attached points and the analytic velocity solution.
//!
//! Joints, in loop order: the input pivot (grounded), the input–coupler joint, the
//! coupler–output joint, the output pivot (grounded). The ground link joins the two pivots.

use crate::error::LinkageError;
use crate::geometry::{Point, Vector, cross, direction, perp, turn_angle};

/// One of the four links.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Link {
    /// The fixed link between the two pivots.
    Ground,
    /// The driven link, turning about the input pivot.
    Input,
    /// The floating link between the input and output links.
    Coupler,
    /// The link turning about the output pivot.
    Output,
}

impl Link {
    /// The three moving links, in loop order.
    pub const MOVING: [Link; 3] = [Link::Input, Link::Coupler, Link::Output];

    /// Lower-case name (`"coupler"`).
    pub fn name(self) -> &'static str {
        match self {
            Link::Ground => "ground",
            Link::Input => "input",
            Link::Coupler => "coupler",
            Link::Output => "output",
        }
    }
}

/// Which of the two mirror-image closures the linkage is in: the side of the line from the
/// input–coupler joint to the output pivot on which the coupler–output joint lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AssemblyMode {
    /// The coupler–output joint is to the left of (counterclockwise from) that line.
    Left,
    /// The coupler–output joint is to the right of that line.
    Right,
}

impl AssemblyMode {
    #[inline]
    fn sign(self) -> f64 {
        match self {
            AssemblyMode::Left => 1.0,
            AssemblyMode::Right => -1.0,
        }
    }

    /// The other mode (what mirroring a linkage does).
    pub fn flipped(self) -> Self {
        match self {
            AssemblyMode::Left => AssemblyMode::Right,
            AssemblyMode::Right => AssemblyMode::Left,
        }
    }
}

/// Lengths of the four links, as caliper datasets and published tables give them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkLengths {
    /// Fixed link (pivot to pivot).
    pub ground: f64,
    /// Input link.
    pub input: f64,
    /// Coupler link.
    pub coupler: f64,
    /// Output link.
    pub output: f64,
}

impl LinkLengths {
    /// Checks that the four lengths can form a closed loop: all positive and finite, and the
    /// longest shorter than the sum of the other three.
    ///
    /// ```
    /// use linkage_core::fourbar::LinkLengths;
    /// let ok = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.0, output: 3.0 };
    /// assert!(ok.validate().is_ok());
    /// let bad = LinkLengths { ground: 10.0, input: 1.0, coupler: 3.0, output: 3.0 };
    /// assert!(bad.validate().unwrap_err().to_string().contains("ground"));
    /// ```
    pub fn validate(&self) -> Result<(), LinkageError> {
        let named = [
            ("ground", self.ground),
            ("input", self.input),
            ("coupler", self.coupler),
            ("output", self.output),
        ];
        for (name, len) in named {
            if !(len.is_finite() && len > 0.0) {
                return Err(LinkageError::InvalidLengths {
                    inequality: format!("the {name} length must be positive, found {len}"),
                });
            }
        }
        let total: f64 = named.iter().map(|(_, l)| l).sum();
        for (name, len) in named {
            let others = total - len;
            if len >= others {
                return Err(LinkageError::InvalidLengths {
                    inequality: format!(
                        "the {name} link ({len}) must be shorter than the sum of the other three ({others})"
                    ),
                });
            }
        }
        Ok(())
    }

    /// The lengths as `[ground, input, coupler, output]`.
    pub fn as_array(&self) -> [f64; 4] {
        [self.ground, self.input, self.coupler, self.output]
    }
}

/// Handle to a point of a four-bar: one of its joints or an attached point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PointId(pub(crate) usize);

impl PointId {
    /// The input pivot (grounded).
    pub const INPUT_PIVOT: PointId = PointId(0);
    /// The input–coupler joint.
    pub const INPUT_COUPLER: PointId = PointId(1);
    /// The coupler–output joint.
    pub const COUPLER_OUTPUT: PointId = PointId(2);
    /// The output pivot (grounded).
    pub const OUTPUT_PIVOT: PointId = PointId(3);
}

/// A point rigidly attached to one link (a muscle insertion, a tooth tip, a landmark),
/// stored in that link's own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct AttachedPoint {
    /// Name given when attached.
    pub name: String,
    /// The link that carries it.
    pub link: Link,
    /// Coordinates in the link frame: origin at the link's first joint (input pivot, input–
    /// coupler joint, output pivot), x axis the vector to its second joint (so in units of
    /// the link length), y axis that vector turned +90°. World coordinates for
    /// [`Link::Ground`].
    local: Vector,
}

/// A planar four-bar linkage in a chosen assembly mode, with any number of attached points.
///
/// ```
/// use linkage_core::fourbar::{FourBar, Link, PointId};
/// use linkage_core::geometry::Point;
/// // A crank-rocker: ground 4, crank 1, coupler 3.5, rocker 3.
/// let fb = FourBar::from_joints(
///     Point::new(0.0, 0.0), Point::new(0.0, 1.0), Point::new(3.2, 2.4), Point::new(4.0, 0.0),
/// ).unwrap();
/// let pose = fb.assemble(fb.start_input_angle() + 0.1).unwrap();
/// let b = pose.joint(PointId::COUPLER_OUTPUT);
/// assert!(((b - pose.joint(PointId::OUTPUT_PIVOT)).norm() - fb.lengths().output).abs() < 1e-12);
/// let kt = fb.instantaneous_kt(&pose, Link::Output).unwrap();
/// assert!(kt.is_finite());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FourBar {
    input_pivot: Point,
    output_pivot: Point,
    lengths: LinkLengths,
    mode: AssemblyMode,
    start_input_angle: f64,
    start_pose: Pose,
    points: Vec<AttachedPoint>,
}

/// One closed configuration of a four-bar: the positions of its four joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Input link direction angle (radians, counterclockwise from +x), as requested.
    pub input_angle: f64,
    /// Joints in loop order: input pivot, input–coupler, coupler–output, output pivot.
    pub joints: [Point; 4],
}

impl Pose {
    /// Position of joint `id` (one of the four joint ids).
    ///
    /// For attached points use [`FourBar::position`].
    #[inline]
    pub fn joint(&self, id: PointId) -> Point {
        self.joints[id.0.min(3)]
    }

    /// Direction angle (radians, in (-π, π]) of a link, from its first joint to its second.
    pub fn link_angle(&self, link: Link) -> f64 {
        let [p0, a, b, p1] = self.joints;
        match link {
            Link::Ground => direction(p1 - p0),
            Link::Input => direction(a - p0),
            Link::Coupler => direction(b - a),
            Link::Output => direction(b - p1),
        }
    }

    /// Transmission angle: the unsigned angle between the coupler and the output link at
    /// the coupler–output joint, in [0, π]. Force transmission is best near 90° and fails at
    /// 0° and 180° (toggle).
    pub fn transmission_angle(&self) -> f64 {
        let [_, a, b, p1] = self.joints;
        crate::geometry::angle_at(a, b, p1)
    }
}

/// Angular velocities of the three moving links per unit angular velocity of the input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngularVelocities {
    /// Input (always 1).
    pub input: f64,
    /// Coupler.
    pub coupler: f64,
    /// Output.
    pub output: f64,
}

impl AngularVelocities {
    /// The rate of `link` (zero for the ground).
    #[inline]
    pub fn of(&self, link: Link) -> f64 {
        match link {
            Link::Ground => 0.0,
            Link::Input => self.input,
            Link::Coupler => self.coupler,
            Link::Output => self.output,
        }
    }
}

fn check_point(p: Point, link: &'static str) -> Result<(), LinkageError> {
    if p.x.is_finite() && p.y.is_finite() {
        Ok(())
    } else {
        Err(LinkageError::Degenerate {
            link,
            reason: format!("a joint has a non-finite coordinate ({}, {})", p.x, p.y),
        })
    }
}

fn check_length(len: f64, link: &'static str) -> Result<(), LinkageError> {
    if len > 1e-12 {
        Ok(())
    } else {
        Err(LinkageError::Degenerate {
            link,
            reason: "its two joints coincide".into(),
        })
    }
}

impl FourBar {
    /// Builds a four-bar from its four joints in loop order, in the assembly mode the joints
    /// show.
    ///
    /// Errors with [`LinkageError::Degenerate`] when a coordinate is not finite, two joints
    /// of a link coincide, or the coupler and output are exactly aligned (the mode is then
    /// undefined).
    pub fn from_joints(
        input_pivot: Point,
        input_coupler: Point,
        coupler_output: Point,
        output_pivot: Point,
    ) -> Result<Self, LinkageError> {
        check_point(input_pivot, "input")?;
        check_point(input_coupler, "input")?;
        check_point(coupler_output, "coupler")?;
        check_point(output_pivot, "output")?;
        let lengths = LinkLengths {
            ground: (output_pivot - input_pivot).norm(),
            input: (input_coupler - input_pivot).norm(),
            coupler: (coupler_output - input_coupler).norm(),
            output: (coupler_output - output_pivot).norm(),
        };
        check_length(lengths.ground, "ground")?;
        check_length(lengths.input, "input")?;
        check_length(lengths.coupler, "coupler")?;
        check_length(lengths.output, "output")?;
        let side = cross(output_pivot - input_coupler, coupler_output - input_coupler);
        let scale = lengths.coupler * (output_pivot - input_coupler).norm();
        if side.abs() <= 1e-12 * scale {
            return Err(LinkageError::Degenerate {
                link: "coupler",
                reason:
                    "the coupler and output are aligned (toggle): the assembly mode is undefined"
                        .into(),
            });
        }
        let mode = if side > 0.0 {
            AssemblyMode::Left
        } else {
            AssemblyMode::Right
        };
        let start_input_angle = direction(input_coupler - input_pivot);
        Ok(Self {
            input_pivot,
            output_pivot,
            lengths,
            mode,
            start_input_angle,
            start_pose: Pose {
                input_angle: start_input_angle,
                joints: [input_pivot, input_coupler, coupler_output, output_pivot],
            },
            points: Vec::new(),
        })
    }

    /// Builds a four-bar from link lengths, with the ground along +x from the origin, the
    /// input at `input_angle` (radians from the ground line) and the given assembly mode.
    ///
    /// Errors with [`LinkageError::InvalidLengths`] naming the failed inequality, or
    /// [`LinkageError::CannotClose`] when the loop cannot close at that input angle.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
    /// let lengths = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(lengths, 1.2, AssemblyMode::Left).unwrap();
    /// assert!((fb.lengths().coupler - 3.5).abs() < 1e-12);
    /// ```
    pub fn from_lengths(
        lengths: LinkLengths,
        input_angle: f64,
        mode: AssemblyMode,
    ) -> Result<Self, LinkageError> {
        lengths.validate()?;
        if !input_angle.is_finite() {
            return Err(LinkageError::InvalidRequest(format!(
                "input angle must be finite, found {input_angle}"
            )));
        }
        let input_pivot = Point::origin();
        let output_pivot = Point::new(lengths.ground, 0.0);
        let (sin, cos) = input_angle.sin_cos();
        let joints = close_loop(
            (input_pivot, output_pivot),
            &lengths,
            mode,
            Vector::new(cos, sin),
            input_angle,
        )
        .ok_or(LinkageError::CannotClose {
            input_angle_deg: input_angle.to_degrees(),
        })?
        .joints;
        let mut fb = Self::from_joints(joints[0], joints[1], joints[2], joints[3])?;
        // Keep the exact lengths and mode asked for (the rebuilt ones differ by rounding).
        fb.lengths = lengths;
        fb.mode = mode;
        Ok(fb)
    }

    /// Builds a four-bar from link lengths and the starting diagonal: the distance from the
    /// input–coupler joint to the output pivot, as published tables often give it.
    ///
    /// Errors when the diagonal cannot form the two triangles of the loop.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
    /// let lengths = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths_and_diagonal(lengths, 4.1, AssemblyMode::Left).unwrap();
    /// let pose = fb.start_pose();
    /// let d = (pose.joints[1] - pose.joints[3]).norm();
    /// assert!((d - 4.1).abs() < 1e-12);
    /// ```
    pub fn from_lengths_and_diagonal(
        lengths: LinkLengths,
        diagonal: f64,
        mode: AssemblyMode,
    ) -> Result<Self, LinkageError> {
        lengths.validate()?;
        let LinkLengths {
            ground: g,
            input: a,
            coupler: b,
            output: c,
        } = lengths;
        let fail = |what: &str, lo: f64, hi: f64| LinkageError::InvalidLengths {
            inequality: format!(
                "the diagonal ({diagonal}) must lie between {lo} and {hi} to close the {what} triangle"
            ),
        };
        if !(diagonal > (g - a).abs() && diagonal < g + a) {
            return Err(fail("ground–input", (g - a).abs(), g + a));
        }
        if !(diagonal > (b - c).abs() && diagonal < b + c) {
            return Err(fail("coupler–output", (b - c).abs(), b + c));
        }
        let cos_in = (a * a + g * g - diagonal * diagonal) / (2.0 * a * g);
        Self::from_lengths(lengths, cos_in.clamp(-1.0, 1.0).acos(), mode)
    }

    /// Attaches a named point to `link`, given its position in the starting configuration.
    /// Returns the handle used to query its position and velocity.
    pub fn attach(&mut self, name: impl Into<String>, link: Link, at: Point) -> PointId {
        let (origin, axis) = self.link_frame(&self.start_pose, link);
        let v = at - origin;
        let inv = 1.0 / axis.norm_squared();
        let local = Vector::new(axis.dot(&v) * inv, cross(axis, v) * inv);
        self.points.push(AttachedPoint {
            name: name.into(),
            link,
            local,
        });
        PointId(4 + self.points.len() - 1)
    }

    /// The attached point with this handle (`None` for joints).
    pub fn attached(&self, id: PointId) -> Option<&AttachedPoint> {
        id.0.checked_sub(4).and_then(|i| self.points.get(i))
    }

    /// The handle of the attached point called `name`.
    pub fn point_id(&self, name: &str) -> Option<PointId> {
        self.points
            .iter()
            .position(|p| p.name == name)
            .map(|i| PointId(4 + i))
    }

    /// The link that carries a point (joints belong to the link they start: the
    /// input–coupler joint to the coupler, the coupler–output joint to the output).
    pub fn link_of(&self, id: PointId) -> Link {
        match id.0 {
            0 | 3 => Link::Ground,
            1 => Link::Coupler,
            2 => Link::Output,
            _ => self.attached(id).map_or(Link::Ground, |p| p.link),
        }
    }

    /// The two grounded pivots: (input pivot, output pivot).
    pub fn pivots(&self) -> (Point, Point) {
        (self.input_pivot, self.output_pivot)
    }

    /// Link lengths.
    pub fn lengths(&self) -> LinkLengths {
        self.lengths
    }

    /// Assembly mode, kept along every motion.
    pub fn mode(&self) -> AssemblyMode {
        self.mode
    }

    /// Input direction angle of the starting configuration (radians).
    pub fn start_input_angle(&self) -> f64 {
        self.start_input_angle
    }

    /// The starting configuration (as built).
    pub fn start_pose(&self) -> Pose {
        self.start_pose
    }

    /// Assembles the linkage in closed form with the input at direction angle `input_angle`
    /// (radians, absolute), in this linkage's assembly mode.
    ///
    /// Errors with [`LinkageError::CannotClose`] past a limit position of the input.
    #[inline]
    pub fn assemble(&self, input_angle: f64) -> Result<Pose, LinkageError> {
        let (sin, cos) = input_angle.sin_cos();
        close_loop(
            (self.input_pivot, self.output_pivot),
            &self.lengths,
            self.mode,
            Vector::new(cos, sin),
            input_angle,
        )
        .ok_or(LinkageError::CannotClose {
            input_angle_deg: input_angle.to_degrees(),
        })
    }

    /// Assembles with the input turned by `rotation` (radians, counterclockwise) from the
    /// starting configuration.
    pub fn rotate_input(&self, rotation: f64) -> Result<Pose, LinkageError> {
        self.assemble(self.start_input_angle + rotation)
    }

    /// Position of any point (joint or attached) in `pose`.
    #[inline]
    pub fn position(&self, pose: &Pose, id: PointId) -> Point {
        if id.0 < 4 {
            return pose.joints[id.0];
        }
        let p = &self.points[id.0 - 4];
        let (origin, axis) = self.link_frame(pose, p.link);
        origin + p.local.x * axis + p.local.y * perp(axis)
    }

    /// A link's frame: its first joint and the vector to its second joint (trig-free; the
    /// attached points' local coordinates are in units of that vector).
    #[inline]
    fn link_frame(&self, pose: &Pose, link: Link) -> (Point, Vector) {
        let [p0, a, b, p1] = pose.joints;
        match link {
            Link::Ground => (Point::origin(), Vector::x()),
            Link::Input => (p0, a - p0),
            Link::Coupler => (a, b - a),
            Link::Output => (p1, b - p1),
        }
    }

    /// Angular velocities of the moving links per unit input angular velocity, from the
    /// analytic velocity solution of the loop equation.
    ///
    /// Errors with [`LinkageError::Toggle`] when the coupler and output are aligned.
    #[inline]
    pub fn angular_velocities(&self, pose: &Pose) -> Result<AngularVelocities, LinkageError> {
        let [p0, a, b, p1] = pose.joints;
        let r_in = a - p0;
        let r_cp = b - a;
        let r_out = b - p1;
        // ω_c·perp(r_cp) − ω_o·perp(r_out) = −perp(r_in); dotting with r_out and r_cp
        // removes one unknown each (perp(u)·v = u×v).
        let det = cross(r_cp, r_out);
        // |sin| of the transmission angle below 1e-12, tested on squares (no square roots).
        if det * det <= 1e-24 * r_cp.norm_squared() * r_out.norm_squared() {
            return Err(LinkageError::Toggle {
                input_angle_deg: pose.input_angle.to_degrees(),
            });
        }
        let inv = 1.0 / det;
        let coupler = -cross(r_in, r_out) * inv;
        let output = -cross(r_in, r_cp) * inv;
        Ok(AngularVelocities {
            input: 1.0,
            coupler,
            output,
        })
    }

    /// Instantaneous kinematic transmission of `link` relative to the input: its angular
    /// velocity per unit input angular velocity (signed; counterclockwise positive).
    pub fn instantaneous_kt(&self, pose: &Pose, link: Link) -> Result<f64, LinkageError> {
        Ok(self.angular_velocities(pose)?.of(link))
    }

    /// Velocity of a point per unit input angular velocity (∂position/∂input angle).
    #[inline]
    pub fn velocity(&self, pose: &Pose, omega: &AngularVelocities, id: PointId) -> Vector {
        let link = self.link_of(id);
        let (origin, origin_velocity) = match link {
            Link::Ground => return Vector::zeros(),
            Link::Input => (pose.joints[0], Vector::zeros()),
            Link::Coupler => (pose.joints[1], perp(pose.joints[1] - pose.joints[0])),
            Link::Output => (pose.joints[3], Vector::zeros()),
        };
        let p = self.position(pose, id);
        origin_velocity + omega.of(link) * perp(p - origin)
    }

    /// The input angle range reachable from the starting configuration without passing a
    /// limit position: `(lower, upper)` absolute input angles, each `None` when the input can
    /// turn fully in that direction (a crank).
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, LinkLengths};
    /// let rocker = LinkLengths { ground: 4.0, input: 3.0, coupler: 1.0, output: 3.5 };
    /// let fb = FourBar::from_lengths(rocker, 1.0, AssemblyMode::Left).unwrap();
    /// let (lo, hi) = fb.input_limits();
    /// assert!(lo.unwrap() < 1.0 && hi.unwrap() > 1.0);
    /// ```
    pub fn input_limits(&self) -> (Option<f64>, Option<f64>) {
        let LinkLengths {
            ground: g,
            input: a,
            coupler: b,
            output: c,
        } = self.lengths;
        let ground_dir = direction(self.output_pivot - self.input_pivot);
        let theta0 = self.start_input_angle;
        let mut ccw: Option<f64> = None;
        let mut cw: Option<f64> = None;
        for d in [b + c, (b - c).abs()] {
            let cos_rel = (a * a + g * g - d * d) / (2.0 * a * g);
            if cos_rel.abs() > 1.0 {
                continue;
            }
            let rel = cos_rel.acos();
            for boundary in [ground_dir + rel, ground_dir - rel] {
                let offset = (boundary - theta0).rem_euclid(std::f64::consts::TAU);
                let back = std::f64::consts::TAU - offset;
                if offset > 1e-15 {
                    ccw = Some(ccw.map_or(offset, |o| o.min(offset)));
                }
                if back > 1e-15 {
                    cw = Some(cw.map_or(back, |o| o.min(back)));
                }
            }
        }
        (cw.map(|o| theta0 - o), ccw.map(|o| theta0 + o))
    }

    /// Rotations (radians) of the three moving links from `from` to `to`, wrapped to
    /// (-π, π] each.
    pub fn rotations_between(&self, from: &Pose, to: &Pose) -> AngularVelocities {
        // The signed angle between the link's two directions (cheap for small turns).
        let [p0, a0, b0, q0] = from.joints;
        let [p1, a1, b1, q1] = to.joints;
        AngularVelocities {
            input: turn_angle(a0 - p0, a1 - p1),
            coupler: turn_angle(b0 - a0, b1 - a1),
            output: turn_angle(b0 - q0, b1 - q1),
        }
    }

    /// Builds the same linkage with a different assembly mode (the mirror closure at the
    /// same input angle), keeping the attached points on their links.
    pub fn with_mode(&self, mode: AssemblyMode) -> Result<Self, LinkageError> {
        let mut other = self.clone();
        other.mode = mode;
        let pose = other.assemble(self.start_input_angle)?;
        other.start_pose = pose;
        Ok(other)
    }
}

/// The closed-form loop closure: the circle of the coupler about the input–coupler joint
/// meets the circle of the output about the output pivot, on the side `mode` names.
///
/// The input is given by its unit direction (so a sweep can turn it without a `sin_cos` per
/// step) and its angle (recorded in the pose); `lengths.ground` is not used (the pivots fix
/// it), which lets drivers that change a link's length close the loop directly. `None` past
/// a limit position.
///
/// ```
/// use linkage_core::fourbar::{close_loop, AssemblyMode, LinkLengths};
/// use linkage_core::geometry::{Point, Vector};
/// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
/// let pose = close_loop((Point::origin(), Point::new(4.0, 0.0)), &l, AssemblyMode::Left,
///     Vector::y(), std::f64::consts::FRAC_PI_2).unwrap();
/// assert!(((pose.joints[2] - pose.joints[1]).norm() - 3.5).abs() < 1e-12);
/// ```
#[inline]
pub fn close_loop(
    pivots: (Point, Point),
    lengths: &LinkLengths,
    mode: AssemblyMode,
    input_direction: Vector,
    input_angle: f64,
) -> Option<Pose> {
    let closure = Closure::solve(pivots, lengths, mode, input_direction)?;
    Some(Pose {
        input_angle,
        joints: [
            pivots.0,
            closure.input_coupler,
            closure.coupler_output(),
            pivots.1,
        ],
    })
}

/// The loop closure kept unnormalized: the coupler and output directions scaled by d², the
/// squared diagonal, so a kernel that needs only their turning skips the division.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Closure {
    /// The input–coupler joint A.
    pub input_coupler: Point,
    /// The diagonal e = output pivot − A.
    diagonal: Vector,
    /// d² = |e|².
    d2: f64,
    /// x·d, with x the distance from A along e to the chord of the two circles.
    x_d: f64,
    /// ±h·d, with h the half-chord, signed by the assembly mode.
    h_d: f64,
}

impl Closure {
    /// Closes the loop with the input along `input_direction` (unit); `None` past a limit.
    #[inline]
    pub fn solve(
        (p0, p1): (Point, Point),
        lengths: &LinkLengths,
        mode: AssemblyMode,
        input_direction: Vector,
    ) -> Option<Self> {
        let a = p0 + lengths.input * input_direction;
        let e = p1 - a;
        let d2 = e.norm_squared();
        let (b, o) = (lengths.coupler, lengths.output);
        // x = (b² − o² + d²) / (2d) and h² = b² − x², kept multiplied by d (no square root
        // of d).
        let x_d = 0.5 * (b * b - o * o + d2);
        let h2_d2 = b * b * d2 - x_d * x_d;
        // NaN-safe: a NaN d2 or h2_d2 fails a test below and returns None.
        if d2.is_nan() || d2 <= 0.0 || !h2_d2.is_finite() || h2_d2 < -1e-12 * b * b * d2 {
            return None;
        }
        Some(Self {
            input_coupler: a,
            diagonal: e,
            d2,
            x_d,
            h_d: mode.sign() * h2_d2.max(0.0).sqrt(),
        })
    }

    /// The diagonal e = output pivot − A.
    #[inline]
    pub fn diagonal(&self) -> Vector {
        self.diagonal
    }

    /// d² = |e|², the squared diagonal.
    #[inline]
    pub fn d2(&self) -> f64 {
        self.d2
    }

    /// The coupler's direction in the diagonal's frame, scaled by d²: (x·d, ±h·d), on the
    /// assembly mode's side of the diagonal.
    #[inline]
    pub fn coupler_local(&self) -> Vector {
        Vector::new(self.x_d, self.h_d)
    }

    /// The output's direction in the diagonal's frame, scaled as
    /// [`Closure::coupler_local`].
    #[inline]
    pub fn output_local(&self) -> Vector {
        Vector::new(self.x_d - self.d2, self.h_d)
    }

    /// d² (B − A): the coupler's direction, scaled.
    #[inline]
    pub fn coupler_scaled(&self) -> Vector {
        self.x_d * self.diagonal + self.h_d * perp(self.diagonal)
    }

    /// d² (B − output pivot): the output's direction, scaled.
    #[inline]
    pub fn output_scaled(&self) -> Vector {
        (self.x_d - self.d2) * self.diagonal + self.h_d * perp(self.diagonal)
    }

    /// The coupler–output joint B.
    #[inline]
    pub fn coupler_output(&self) -> Point {
        let inv_d2 = 1.0 / self.d2;
        self.input_coupler
            + (self.x_d * inv_d2) * self.diagonal
            + (self.h_d * inv_d2) * perp(self.diagonal)
    }
}
