//! Scenario 3 (§4.3.4, §4.4.5): the Panda tracks a circle with a fixed orientation and a
//! null-space posture task, single-rate and two-rate; RMS position and orientation errors.
//!
//! `cargo run --release -p osc-scenarios --example trajectory_tracking [CSV path]`
//! (default `target/scenarios/trajectory_tracking.csv`). Prints the one-line metric on stdout.

use std::process::ExitCode;

use osc_scenarios::example_main;
use osc_scenarios::trajectory_tracking::{TrajectoryTrackingConfig, run};

fn main() -> ExitCode {
    example_main("trajectory_tracking", "trajectory_tracking", || {
        run(&TrajectoryTrackingConfig::default())
    })
}
