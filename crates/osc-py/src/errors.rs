//! The Python exception `osc.OscError` and the conversions of Rust errors into it.
//!
//! Every error that osc reports to Python is an `osc.OscError`, a subclass of `ValueError`, so
//! `except ValueError` catches it too: wrong shapes, wrong dtypes, NaN/inf, unknown frames,
//! singular matrices, bad URDF files. The message is the `Display` text of the Rust
//! [`osc_core::OscError`] (which names the argument, the expected and the given value) or, for
//! the checks done in the bindings themselves, a message of the same style.

use osc_sim::SimError;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::{PyErr, PyResult};

create_exception!(
    osc,
    OscError,
    PyValueError,
    "Error raised by osc: bad input (shape, dtype, NaN/inf, unknown frame name, invalid \
     argument), a singular configuration or matrix, or a model that cannot be built. A \
     subclass of ValueError; the message names the offending argument."
);

/// The Python exception for an osc-core error (its `Display` text).
pub(crate) fn core_error(error: osc_core::OscError) -> PyErr {
    OscError::new_err(error.to_string())
}

/// An `osc.OscError` with the message `message`.
pub(crate) fn osc_error(message: impl Into<String>) -> PyErr {
    OscError::new_err(message.into())
}

/// `Result<T, osc_core::OscError>` → `PyResult<T>`.
pub(crate) trait IntoPyResult<T> {
    /// Converts the error into an `osc.OscError`.
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPyResult<T> for osc_core::Result<T> {
    #[inline]
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(core_error)
    }
}

/// An osc-sim error as `osc.OscError` (its `Display` text).
pub(crate) fn sim_error(error: SimError) -> PyErr {
    osc_error(error.to_string())
}

/// `Result<T, SimError>` → `PyResult<T>`.
pub(crate) trait IntoSimResult<T> {
    fn sim(self) -> PyResult<T>;
}

impl<T> IntoSimResult<T> for osc_sim::Result<T> {
    fn sim(self) -> PyResult<T> {
        self.map_err(sim_error)
    }
}
