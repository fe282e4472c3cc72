//! The one error type of osc-core.
//!
//! Every fallible function returns [`Result<T>`]; nothing on a public path panics on bad input.
//! The messages are written for the person reading them (they are also what the Python
//! bindings raise), so they name the argument, the expected value and what was given.

use thiserror::Error;

/// Errors reported by osc-core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OscError {
    /// An input vector or matrix has the wrong length or shape.
    #[error("`{argument}` has length {actual}, expected {expected}")]
    DimensionMismatch {
        argument: &'static str,
        expected: usize,
        actual: usize,
    },

    /// An input holds NaN or ±inf.
    #[error("`{argument}` holds a non-finite value at index {index}")]
    NonFinite {
        argument: &'static str,
        index: usize,
    },

    /// A frame name that the model does not have.
    #[error("unknown frame `{0}`")]
    UnknownFrame(String),

    /// A frame or body index out of range.
    #[error("{kind} index {index} is out of range (the model has {len})")]
    IndexOutOfRange {
        kind: &'static str,
        index: usize,
        len: usize,
    },

    /// A `Data` workspace used with a model it was not created for.
    #[error("workspace was created for a model with {data_dof} dof, but the model has {model_dof}")]
    WorkspaceMismatch { model_dof: usize, data_dof: usize },

    /// A model description that cannot be built (bad inertia, zero axis, bad tree, ...).
    #[error("invalid model: {0}")]
    InvalidModel(String),

    /// A URDF file that cannot be read or that osc does not support.
    #[error("URDF {source_name}: {message}")]
    Urdf {
        source_name: String,
        message: String,
    },

    /// An orientation or position representation evaluated at its singularity
    /// (e.g. ZXZ Euler angles at s33 = ±1, cylindrical coordinates at ρ = 0).
    #[error("{representation} is singular here: {detail}")]
    SingularRepresentation {
        representation: &'static str,
        detail: String,
    },

    /// A matrix that must be invertible (positive definite) is not, to working precision.
    #[error("{what} is singular or not positive definite")]
    SingularMatrix { what: &'static str },

    /// An iterative algorithm (inverse kinematics, SVD) stopped before meeting its tolerance.
    #[error("{what} did not converge in {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        what: &'static str,
        iterations: usize,
        residual: f64,
    },

    /// A parameter outside its admissible range (negative gain, zero time step, ...).
    #[error("invalid argument `{argument}`: {reason}")]
    InvalidArgument {
        argument: &'static str,
        reason: String,
    },
}

/// Result alias used throughout osc-core.
pub type Result<T> = std::result::Result<T, OscError>;

/// A number for a message: plain for magnitudes in [1e-4, 1e9) (and 0), scientific otherwise,
/// so that 1e300 is not printed as a 301-digit integer.
pub(crate) fn number(v: f64) -> String {
    if v == 0.0 || (1e-4..1e9).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Checks that `values` has `expected` entries, all finite.
#[inline]
pub(crate) fn check_vector(argument: &'static str, values: &[f64], expected: usize) -> Result<()> {
    check_len(argument, values, expected)?;
    check_finite(argument, values)
}

/// Checks that the caller-provided output slice `out` (or any slice whose values are not read)
/// has `expected` entries.
#[inline]
pub(crate) fn check_len(argument: &'static str, out: &[f64], expected: usize) -> Result<()> {
    if out.len() != expected {
        return Err(OscError::DimensionMismatch {
            argument,
            expected,
            actual: out.len(),
        });
    }
    Ok(())
}

/// Checks that the caller-provided output slice `out` has at least `expected` entries (the
/// outputs sized for the largest case, e.g. of any representation).
#[inline]
pub(crate) fn check_len_at_least(
    argument: &'static str,
    out: &[f64],
    expected: usize,
) -> Result<()> {
    if out.len() < expected {
        return Err(OscError::DimensionMismatch {
            argument,
            expected,
            actual: out.len(),
        });
    }
    Ok(())
}

/// Checks that every entry of `values` is finite.
#[inline]
pub(crate) fn check_finite(argument: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OscError::NonFinite { argument, index }),
        None => Ok(()),
    }
}

/// Checks that the caller-provided output matrix `out` is `rows` × `cols`.
pub(crate) fn check_output_shape(
    out: &nalgebra::DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<()> {
    if out.nrows() != rows {
        return Err(OscError::DimensionMismatch {
            argument: "out (rows)",
            expected: rows,
            actual: out.nrows(),
        });
    }
    if out.ncols() != cols {
        return Err(OscError::DimensionMismatch {
            argument: "out (columns)",
            expected: cols,
            actual: out.ncols(),
        });
    }
    Ok(())
}
