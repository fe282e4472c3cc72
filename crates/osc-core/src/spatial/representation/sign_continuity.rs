//! Continuous Euler parameters along a trajectory: the algorithm of Lemma 1, eq. 1.27 and
//! Table 1.1 (§1.3).
//!
//! A rotation matrix fixes its Euler parameters only up to sign (eq. 1.25 is quadratic in λ).
//! Any fixed rule for picking the sign, such as λ0 ≥ 0 in eq. 1.26, must jump somewhere: along
//! a full turn λ goes continuously from λ to −λ, so a rule that returns the same λ at both ends
//! flips sign on the way. The tracker instead carries the sign of the previous step forward.

use nalgebra::Matrix3;

use super::euler_parameters::{radicands, table_1_1_column};
use super::{EULER_PARAMETERS_NORMALITY_TOLERANCE, EulerParameters};
use crate::error::check_finite;
use crate::{OscError, Result};

/// If the radicand 4λ_k² of the previously largest component k falls below this (|λ_k| < ¼,
/// after having been ≥ ½ one step earlier), the rotation changed faster than the algorithm
/// assumes; the update then falls back to the sign that keeps λ closest to the previous value.
const FALLBACK_RADICAND: f64 = 0.25;

/// Tracks Euler parameters continuously (without sign flips) along a sequence of rotation
/// matrices, following Lemma 1, eq. 1.27 and Table 1.1.
///
/// Lemma 1: by eq. 1.24 at least one |λ_k| ≥ ½. At each step the tracker takes the index k that
/// was largest in magnitude at the previous step and evaluates column k of Table 1.1 with
/// Δ_k = 2 sgn(λ_k(t_{i−1})) √(radicand_k) (eq. 1.27): λ_k keeps its sign, and the other three
/// follow from it. This is valid as long as consecutive rotations are close (the notes: the
/// servo rate must not be slower than half the rate of change of the rotation), which keeps λ_k
/// well away from zero.
///
/// Two additions to the algorithm of the notes, both documented on
/// [`EulerParameterTracker::update`]: the result is normalised (eq. 1.24) so that round-off in
/// the rotation matrices does not accumulate, and when the previously largest component has
/// collapsed below ¼ (the rate assumption is violated) the tracker falls back to the robust
/// [`EulerParameters::from_rotation`] with the sign that is closest to the previous λ.
///
/// No allocation; `update` costs a few dozen flops and one square root (two when normalising).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerParameterTracker {
    current: EulerParameters,
}

impl EulerParameterTracker {
    /// Starts from the known Euler parameters `initial` (the "known configuration" of the
    /// notes), which fix the sign for the whole trajectory. They are normalised.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if `initial` violates the
    /// normality condition (eq. 1.24) by more than [`EULER_PARAMETERS_NORMALITY_TOLERANCE`].
    pub fn new(initial: EulerParameters) -> Result<Self> {
        check_finite("initial", &initial.to_array())?;
        if !initial.is_normalized(EULER_PARAMETERS_NORMALITY_TOLERANCE) {
            return Err(OscError::InvalidArgument {
                argument: "initial",
                reason: format!(
                    "Euler parameters must satisfy λ0² + λ1² + λ2² + λ3² = 1 (eq. 1.24), got {}",
                    initial.norm_squared()
                ),
            });
        }
        Ok(Self {
            current: initial.normalized()?,
        })
    }

    /// Starts from the rotation matrix `r`, with the sign of [`EulerParameters::from_rotation`]
    /// (λ0 ≥ 0).
    ///
    /// Errors: [`OscError::NonFinite`].
    pub fn from_rotation(r: &Matrix3<f64>) -> Result<Self> {
        Ok(Self {
            current: EulerParameters::from_rotation(r)?,
        })
    }

    /// The Euler parameters of the last update (or the initial ones).
    #[inline]
    pub fn parameters(&self) -> EulerParameters {
        self.current
    }

    /// The index k ∈ {0, 1, 2, 3} of the component largest in magnitude now: the column of
    /// Table 1.1 that the next update uses.
    #[inline]
    pub fn largest_index(&self) -> usize {
        let l = self.current.to_array();
        let mut k = 0;
        for i in 1..4 {
            if l[i].abs() > l[k].abs() {
                k = i;
            }
        }
        k
    }

    /// Restarts from the known Euler parameters `lambda`; same checks as
    /// [`EulerParameterTracker::new`].
    pub fn reset(&mut self, lambda: EulerParameters) -> Result<()> {
        *self = Self::new(lambda)?;
        Ok(())
    }

    /// Advances to the rotation matrix `r` of the next instant t_i and returns λ(t_i).
    ///
    /// With k the index largest in magnitude at t_{i−1}, Δ_k = 2 sgn(λ_k(t_{i−1}))
    /// √(radicand_k(r)) (eq. 1.27) and λ(t_i) is column k of Table 1.1, normalised.
    ///
    /// If radicand_k(r) < ¼ (|λ_k| dropped from ≥ ½ to < ¼ in one step: the rotation moved
    /// faster than the algorithm allows), λ(t_i) is instead [`EulerParameters::from_rotation`]
    /// with the sign for which λ(t_i)·λ(t_{i−1}) ≥ 0.
    ///
    /// `r` is assumed to be a rotation matrix. A non-finite `r` is ignored: the state is kept
    /// and the previous λ is returned (use [`EulerParameterTracker::try_update`] to be told).
    /// Never panics, never allocates.
    pub fn update(&mut self, r: &Matrix3<f64>) -> EulerParameters {
        if r.iter().all(|v| v.is_finite()) {
            self.current = self.next(r);
        }
        self.current
    }

    /// [`EulerParameterTracker::update`], but reporting a non-finite `r` as
    /// [`OscError::NonFinite`] (the state is then unchanged).
    pub fn try_update(&mut self, r: &Matrix3<f64>) -> Result<EulerParameters> {
        check_finite("r", r.as_slice())?;
        self.current = self.next(r);
        Ok(self.current)
    }

    /// λ(t_i) for a finite `r`, from the state λ(t_{i−1}).
    fn next(&self, r: &Matrix3<f64>) -> EulerParameters {
        let previous = self.current;
        let k = self.largest_index();
        let radicand = radicands(r)[k];
        let lambda = if radicand >= FALLBACK_RADICAND {
            // |λ_k(t_{i−1})| ≥ ½ > 0, so the sign is never sgn(0).
            let sign = if previous.to_array()[k] < 0.0 {
                -1.0
            } else {
                1.0
            };
            let delta = 2.0 * sign * radicand.sqrt();
            let lambda = table_1_1_column(r, k, delta);
            lambda.scaled(1.0 / lambda.norm_squared().sqrt())
        } else {
            // Finite r: from_rotation cannot fail.
            match EulerParameters::from_rotation(r) {
                Ok(lambda) if lambda.dot(&previous) < 0.0 => -lambda,
                Ok(lambda) => lambda,
                Err(_) => previous,
            }
        };
        if lambda.to_array().iter().all(|v| v.is_finite()) {
            lambda
        } else {
            // Only reachable through overflow for absurdly large entries of r.
            previous
        }
    }
}
