//! Scenario 2 (§4.3.3): PUMA 560 goal-position motion with velocity saturation; deviation
//! from the straight line and peak speed against V_max.
//!
//! `cargo run --release -p osc-scenarios --example goal_position [CSV path]`
//! (default `target/scenarios/goal_position.csv`). Prints the one-line metric on stdout.

use std::process::ExitCode;

use osc_scenarios::example_main;
use osc_scenarios::goal_position::{GoalPositionConfig, run};

fn main() -> ExitCode {
    example_main("goal_position", "goal_position", || {
        run(&GoalPositionConfig::default())
    })
}
