#![doc = include_str!("../README.md")]
//!
//! The `osc` crate is a facade: it re-exports [`osc_core`] (and later the simulator and other
//! member crates) so that applications depend on one crate.

pub use osc_core::*;
