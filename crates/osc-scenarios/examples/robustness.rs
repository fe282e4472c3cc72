//! Scenario 6 (§4.3.2): decoupling with estimates from a ±10 % mass-perturbed model, with
//! and without μ̂; tracking errors of the PUMA 560 on a fast circle.
//!
//! `cargo run --release -p osc-scenarios --example robustness [CSV path]`
//! (default `target/scenarios/robustness.csv`). Prints the one-line metric on stdout.

use std::process::ExitCode;

use osc_scenarios::example_main;
use osc_scenarios::robustness::{RobustnessConfig, run};

fn main() -> ExitCode {
    example_main("robustness", "robustness", || {
        run(&RobustnessConfig::default())
    })
}
