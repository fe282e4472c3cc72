//! The former error type of the rapier backend, kept only so that the conversion
//! `From<RapierError> for SimError` in `crate::error` keeps compiling. The backend itself
//! returns [`crate::SimError`] everywhere (backend failures as `SimError::Backend`); this
//! type and that conversion can be deleted together.

use osc_core::OscError;
use thiserror::Error;

/// Errors of the rapier backend (superseded by [`crate::SimError`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RapierError {
    /// An input rejected with one of osc-core's variants.
    #[error(transparent)]
    Core(#[from] OscError),

    /// A rapier call that failed.
    #[error("rapier backend: {0}")]
    Rapier(String),
}
