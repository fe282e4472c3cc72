//! The mechanical state (t, q, q̇) of a simulated arm.

use nalgebra::DVector;

use crate::error::{Result, check_vector};

/// Time, joint positions q and joint velocities q̇ (in the model's q order).
///
/// Every joint of an `osc_core::Model` has one degree of freedom (revolute or prismatic), so q
/// lives in a vector space and is integrated component-wise.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Simulated time (s).
    pub t: f64,
    /// Joint positions (rad or m).
    pub q: DVector<f64>,
    /// Joint velocities (rad/s or m/s).
    pub qd: DVector<f64>,
}

impl State {
    /// The state at rest at q = 0, t = 0, for `dof` joints.
    pub fn zeros(dof: usize) -> Self {
        Self {
            t: 0.0,
            q: DVector::zeros(dof),
            qd: DVector::zeros(dof),
        }
    }

    /// A state from time, positions and velocities (checked: equal lengths, finite values).
    pub fn new(t: f64, q: &[f64], qd: &[f64]) -> Result<Self> {
        check_vector("t", &[t], 1)?;
        check_vector("q", q, q.len())?;
        check_vector("qd", qd, q.len())?;
        Ok(Self {
            t,
            q: DVector::from_column_slice(q),
            qd: DVector::from_column_slice(qd),
        })
    }

    /// Number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.q.len()
    }
}
