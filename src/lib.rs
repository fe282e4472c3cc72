#![doc = include_str!("../README.md")]
//!
//! The `osc` crate is a facade: it re-exports [`osc_core`] at the top level and the simulator
//! [`osc_sim`] as [`sim`], so that applications depend on one crate.

pub use osc_core::*;
pub use osc_sim as sim;
