//! Scenario 1 (§5.1.4, Fig. 5.1/5.2): end-effector drift of the planar 3R arm under a
//! null-space oscillation, projected with the pseudo-inverse and with J̄.
//!
//! `cargo run --release -p osc-scenarios --example dynamic_consistency [CSV path]`
//! (default `target/scenarios/dynamic_consistency.csv`). Prints the one-line metric on stdout.

use std::process::ExitCode;

use osc_scenarios::dynamic_consistency::{DynamicConsistencyConfig, run};
use osc_scenarios::example_main;

fn main() -> ExitCode {
    example_main("dynamic_consistency", "dynamic_consistency", || {
        run(&DynamicConsistencyConfig::default())
    })
}
