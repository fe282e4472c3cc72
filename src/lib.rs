pub use osc_core::*;
