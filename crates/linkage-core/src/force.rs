//! Force transmission by virtual work: a one-degree-of-freedom linkage in equilibrium does no
//! net virtual work, so loads map to the one generalized force and back to any output point.

use crate::error::LinkageError;
use crate::fourbar::{AngularVelocities, FourBar, Link, PointId, Pose};
use crate::geometry::{Point, Vector};

/// A force applied at a point of the linkage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// Where it acts.
    pub at: PointId,
    /// The force vector (newtons, in the specimen's axes).
    pub force: Vector,
}

impl PointForce {
    /// A muscle of tension `tension` pulling the point `insertion` (at `insertion_at`)
    /// toward `toward` (its origin, or the other end of a muscle).
    ///
    /// ```
    /// use linkage_core::force::PointForce;
    /// use linkage_core::fourbar::PointId;
    /// use linkage_core::geometry::Point;
    /// let f = PointForce::pull(PointId::INPUT_COUPLER, Point::origin(), Point::new(0.0, 2.0), 1.0);
    /// assert!((f.force.y - 1.0).abs() < 1e-15);
    /// ```
    pub fn pull(insertion: PointId, insertion_at: Point, toward: Point, tension: f64) -> Self {
        let d = toward - insertion_at;
        let n = d.norm();
        let force = if n > 0.0 { d * (tension / n) } else { d };
        Self {
            at: insertion,
            force,
        }
    }
}

impl FourBar {
    /// Generalized force on the one degree of freedom (the input angle): the virtual power
    /// of the loads and link torques per unit input angular velocity,
    /// Q = Σ F·∂p/∂θ + Σ τ·∂φ/∂θ.
    pub fn generalized_force(
        &self,
        pose: &Pose,
        omega: &AngularVelocities,
        loads: &[PointForce],
        torques: &[(Link, f64)],
    ) -> f64 {
        let from_forces: f64 = loads
            .iter()
            .map(|l| l.force.dot(&self.velocity(pose, omega, l.at)))
            .sum();
        let from_torques: f64 = torques.iter().map(|(link, t)| t * omega.of(*link)).sum();
        from_forces + from_torques
    }

    /// The force the linkage exerts at point `at` along the unit `direction` (a bite at a
    /// tooth along the closing direction) when it is held in equilibrium against the
    /// `loads`: f = Q / (direction · ∂p/∂θ).
    ///
    /// Errors with [`LinkageError::Toggle`] at a toggle, and
    /// [`LinkageError::NoTransmission`] where the point cannot move along `direction`.
    ///
    /// ```
    /// use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths, PointId};
    /// use linkage_core::force::PointForce;
    /// use linkage_core::geometry::Vector;
    /// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
    /// let fb = FourBar::from_lengths(l, 1.0, AssemblyMode::Left).unwrap();
    /// let pose = fb.start_pose();
    /// let push = [PointForce { at: PointId::INPUT_COUPLER, force: Vector::new(0.0, -1.0) }];
    /// let f = fb.output_force(&pose, &push, &[], PointId::COUPLER_OUTPUT, Vector::x()).unwrap();
    /// assert!(f.is_finite());
    /// ```
    pub fn output_force(
        &self,
        pose: &Pose,
        loads: &[PointForce],
        torques: &[(Link, f64)],
        at: PointId,
        direction: Vector,
    ) -> Result<f64, LinkageError> {
        let omega = self.angular_velocities(pose)?;
        let u = direction
            .try_normalize(0.0)
            .ok_or_else(|| LinkageError::InvalidRequest("zero output direction".into()))?;
        let transmission = u.dot(&self.velocity(pose, &omega, at));
        let scale = self
            .lengths()
            .as_array()
            .iter()
            .fold(0.0f64, |m, l| m.max(*l));
        if transmission.abs() <= 1e-12 * scale {
            return Err(LinkageError::NoTransmission);
        }
        Ok(self.generalized_force(pose, &omega, loads, torques) / transmission)
    }
}
