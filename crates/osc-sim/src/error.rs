//! The one error type of osc-sim.
//!
//! Every fallible function of the crate returns [`Result<T>`]; nothing on a public path panics
//! on bad input. Errors of the dynamics core ([`OscError`]: wrong lengths, non-finite inputs,
//! unknown frames, a singular mass matrix) are wrapped unchanged.

use osc_core::OscError;
use thiserror::Error;

/// Errors reported by osc-sim.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// An error of the dynamics core (bad vector length, NaN input, unknown frame, …).
    #[error(transparent)]
    Core(#[from] OscError),

    /// A simulation parameter outside its admissible range (zero or negative time step, a
    /// servo period that is not a multiple of the step, a negative stiffness, …).
    #[error("invalid simulation parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },

    /// The state, or a stage value of the integrator, became non-finite (NaN or ±∞) during a
    /// step: the integration diverged (typically a stiffness too high for the step size). The
    /// plant keeps the state from before the step.
    #[error("the simulation diverged at t = {time} s: `{quantity}` of joint {joint} is not finite")]
    Diverged {
        /// Simulated time at the start of the failing step.
        time: f64,
        /// `"q"`, `"qd"` (the state or an integrator stage) or `"tau"` (a stage torque).
        quantity: &'static str,
        /// The joint index.
        joint: usize,
    },

    /// The fixed-point iteration of an implicit step (the symplectic Euler step in the momenta)
    /// did not converge: the step is too long for the speed of the motion. The plant keeps the
    /// state from before the step.
    #[error(
        "the implicit step did not converge: `{quantity}` still changed by {residual:.1e} \
         (relative) after {iterations} iterations; use a shorter step"
    )]
    NotConverged {
        /// The iterated quantity (`"qd"`).
        quantity: &'static str,
        /// Iterations done.
        iterations: usize,
        /// The last relative change of the iterate.
        residual: f64,
    },

    /// An error of a simulation backend other than osc-core (e.g. rapier), with its message.
    #[error("{backend} backend: {message}")]
    Backend {
        /// The backend.
        backend: &'static str,
        /// Its message.
        message: String,
    },

    /// A recording or CSV output error (file system).
    #[error("cannot write `{path}`: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating-system message.
        message: String,
    },
}

/// Result alias used throughout osc-sim.
pub type Result<T> = std::result::Result<T, SimError>;

/// `Err(InvalidParameter)` unless `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name,
            reason: format!("must be finite and > 0, got {value}"),
        })
    }
}

/// `Err(InvalidParameter)` unless `value` is finite and ≥ 0.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name,
            reason: format!("must be finite and ≥ 0, got {value}"),
        })
    }
}

/// `Err(Core(DimensionMismatch | NonFinite))` unless `values` has `expected` finite entries.
pub(crate) fn check_vector(argument: &'static str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() != expected {
        return Err(OscError::DimensionMismatch {
            argument,
            expected,
            actual: values.len(),
        }
        .into());
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OscError::NonFinite { argument, index }.into()),
        None => Ok(()),
    }
}

/// `Err(Core(DimensionMismatch))` unless `len == expected`.
pub(crate) fn check_length(argument: &'static str, len: usize, expected: usize) -> Result<()> {
    if len == expected {
        Ok(())
    } else {
        Err(OscError::DimensionMismatch {
            argument,
            expected,
            actual: len,
        }
        .into())
    }
}
