#![doc = include_str!("../README.md")]
//!
//! The `osc` crate is a facade: it re-exports [`osc_core`] at the top level and, with the
//! default feature `sim`, the simulator `osc_sim` as `sim` (its rapier backend with the
//! default feature `rapier`). `default-features = false` gives dynamics and control alone.

pub use osc_core::*;
#[cfg(feature = "sim")]
pub use osc_sim as sim;
