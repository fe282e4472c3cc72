//! The reference of the joint-space controllers: a joint trajectory sample.

use nalgebra::DVector;

use crate::Result;
use crate::error::check_vector;

/// A joint-space reference at one instant: desired positions q_d, velocities q̇_d and
/// accelerations q̈_d (n each). A set-point has q̇_d = q̈_d = 0 ([`Self::set_point`]). The
/// reference of [`super::ComputedTorque`] (all three) and [`super::JointPid`] (q_d and q̇_d).
#[derive(Debug, Clone, PartialEq)]
pub struct JointReference {
    /// q_d.
    pub q: DVector<f64>,
    /// q̇_d.
    pub qd: DVector<f64>,
    /// q̈_d.
    pub qdd: DVector<f64>,
}

impl JointReference {
    /// The reference (q_d, q̇_d, q̈_d), all of the same length and finite.
    ///
    /// Errors: [`crate::OscError::DimensionMismatch`], [`crate::OscError::NonFinite`].
    pub fn new(q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Self> {
        let n = q.len();
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        check_vector("qdd", qdd, n)?;
        Ok(Self {
            q: DVector::from_column_slice(q),
            qd: DVector::from_column_slice(qd),
            qdd: DVector::from_column_slice(qdd),
        })
    }

    /// The set-point q_d held at rest (q̇_d = q̈_d = 0).
    ///
    /// Errors: [`crate::OscError::NonFinite`].
    pub fn set_point(q: &[f64]) -> Result<Self> {
        let zeros = vec![0.0; q.len()];
        Self::new(q, &zeros, &zeros)
    }

    /// The zero reference for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            qdd: DVector::zeros(n),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// Checks that every part has `n` finite entries.
    pub(crate) fn check(&self, n: usize) -> Result<()> {
        check_vector("reference.q", self.q.as_slice(), n)?;
        check_vector("reference.qd", self.qd.as_slice(), n)?;
        check_vector("reference.qdd", self.qdd.as_slice(), n)
    }
}
