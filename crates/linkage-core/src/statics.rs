//! Joint statics: the force in every joint of a loaded four-bar, from the equilibrium of its
//! three moving links (nine equations: two forces and a moment each), solved with faer.
//!
//! Virtual work ([`FourBar::output_force`]) gives the balancing force alone and fast; this
//! solve also gives the joint reactions (what the bones and ligaments carry) and serves as an
//! independent check of the virtual-work result.

use faer::Mat;
use faer::linalg::solvers::Solve;

use crate::error::LinkageError;
use crate::force::PointForce;
use crate::fourbar::{FourBar, Link, PointId, Pose};
use crate::geometry::{Point, Vector, cross};

/// What holds the linkage in equilibrium against the applied loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Balance {
    /// A torque on the input link about the input pivot (the actuator).
    InputTorque,
    /// A reaction at a point along a direction: the linkage pushes on its surroundings with
    /// force `λ·direction` there (a bite on a prey item).
    OutputForce {
        /// Where the linkage pushes.
        at: PointId,
        /// Unit direction of the push.
        direction: Vector,
    },
}

/// Joint forces of an equilibrium, each the force the first-named body exerts on the second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Statics {
    /// Ground on input, at the input pivot.
    pub ground_on_input: Vector,
    /// Input on coupler, at the input–coupler joint.
    pub input_on_coupler: Vector,
    /// Coupler on output, at the coupler–output joint.
    pub coupler_on_output: Vector,
    /// Ground on output, at the output pivot.
    pub ground_on_output: Vector,
    /// The balancing torque or force magnitude (`λ`) of the chosen [`Balance`].
    pub balance: f64,
}

fn link_row(link: Link) -> Option<usize> {
    match link {
        Link::Ground => None,
        Link::Input => Some(0),
        Link::Coupler => Some(3),
        Link::Output => Some(6),
    }
}

impl FourBar {
    /// Solves the statics of `pose` under `loads` and link `torques`, balanced as asked.
    ///
    /// Errors with [`LinkageError::Toggle`] when the equilibrium equations are singular
    /// (coupler and output aligned, or an output direction that cannot balance the loads).
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths, PointId};
    /// use linkage_core::force::PointForce;
    /// use linkage_core::statics::Balance;
    /// use linkage_core::geometry::Vector;
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
    /// let pose = fb.start_pose();
    /// let load = [PointForce { at: PointId::COUPLER_OUTPUT, force: Vector::new(-1.0, 0.0) }];
    /// let s = fb.solve_statics(&pose, &load, &[], Balance::InputTorque).unwrap();
    /// // Virtual work: the actuator torque cancels the load's generalized force.
    /// let w = fb.angular_velocities(&pose).unwrap();
    /// let q = fb.generalized_force(&pose, &w, &load, &[]);
    /// assert!((s.balance + q).abs() < 1e-9);
    /// ```
    pub fn solve_statics(
        &self,
        pose: &Pose,
        loads: &[PointForce],
        torques: &[(Link, f64)],
        balance: Balance,
    ) -> Result<Statics, LinkageError> {
        let [p0, a, b, p1] = pose.joints;
        let origins = [p0, a, p1];
        // Unknowns: R0 (0,1), R1 (2,3), R2 (4,5), R3 (6,7), λ (8).
        let mut m = Mat::<f64>::zeros(9, 9);
        let mut rhs = Mat::<f64>::zeros(9, 1);
        // Adds force f (given per unknown column `col` as unit x/y) acting at `at` on the
        // link whose equations start at `row`.
        let mut put = |row: usize, origin: Point, at: Point, col: usize, sign: f64| {
            let r = at - origin;
            m[(row, col)] += sign;
            m[(row + 1, col + 1)] += sign;
            // moment of (sign, 0) and (0, sign) at r
            m[(row + 2, col)] += -r.y * sign;
            m[(row + 2, col + 1)] += r.x * sign;
        };
        put(0, p0, p0, 0, 1.0); // R0 on input
        put(0, p0, a, 2, -1.0); // −R1 on input
        put(3, a, a, 2, 1.0); // R1 on coupler
        put(3, a, b, 4, -1.0); // −R2 on coupler
        put(6, p1, b, 4, 1.0); // R2 on output
        put(6, p1, p1, 6, 1.0); // R3 on output

        // Known loads go to the right-hand side with a minus sign.
        for load in loads {
            if let Some(row) = link_row(self.link_of(load.at)) {
                let at = self.position(pose, load.at);
                let r = at - origins[row / 3];
                rhs[(row, 0)] -= load.force.x;
                rhs[(row + 1, 0)] -= load.force.y;
                rhs[(row + 2, 0)] -= cross(r, load.force);
            }
        }
        for (link, t) in torques {
            if let Some(row) = link_row(*link) {
                rhs[(row + 2, 0)] -= t;
            }
        }
        match balance {
            Balance::InputTorque => m[(2, 8)] = 1.0,
            Balance::OutputForce { at, direction } => {
                let row = link_row(self.link_of(at)).ok_or_else(|| {
                    LinkageError::InvalidRequest("the output point is on the ground".into())
                })?;
                let u = direction
                    .try_normalize(0.0)
                    .ok_or_else(|| LinkageError::InvalidRequest("zero output direction".into()))?;
                let r = self.position(pose, at) - origins[row / 3];
                // The surroundings push back with −λu on the link.
                m[(row, 8)] = -u.x;
                m[(row + 1, 8)] = -u.y;
                m[(row + 2, 8)] = -cross(r, u);
            }
        }

        let x = m.partial_piv_lu().solve(&rhs);
        let scale = self
            .lengths()
            .as_array()
            .iter()
            .fold(1.0f64, |s, l| s.max(*l));
        let residual = (&m * &x - &rhs).norm_max();
        let size = rhs.norm_max().max(1.0) * scale;
        let v = |i: usize| Vector::new(x[(i, 0)], x[(i + 1, 0)]);
        let finite = (0..9).all(|i| x[(i, 0)].is_finite());
        if !finite || residual > 1e-8 * size {
            return Err(LinkageError::Toggle {
                input_angle_deg: pose.input_angle.to_degrees(),
            });
        }
        Ok(Statics {
            ground_on_input: v(0),
            input_on_coupler: v(2),
            coupler_on_output: v(4),
            ground_on_output: v(6),
            balance: x[(8, 0)],
        })
    }
}
