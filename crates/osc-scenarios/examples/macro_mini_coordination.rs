//! Dextrous dynamic coordination (§7.3, eq. 7.19–7.21): a PUMA 560 on a heavy 2-axis gantry
//! makes a step and a 2 Hz circle with its end effector, moved (i) by the gantry alone, (ii) by
//! whole-system operational-space control without the mid-range potential, (iii) with it.
//! Prints, per strategy, the step's rise time and final error, the circle's peak error and the
//! mini's joint excursion (1 = the edge of its working range); writes t, q, q̇, Γ, the flange
//! position and its error for the six runs.
//!
//! `cargo run --release -p osc-scenarios --example macro_mini_coordination [CSV path]`
//! (default `target/scenarios/macro_mini_coordination.csv`).

use std::process::ExitCode;

use osc_scenarios::example_main;
use osc_scenarios::macro_mini::{MacroMiniConfig, run};

fn main() -> ExitCode {
    example_main("macro_mini_coordination", "macro_mini_coordination", || {
        run(&MacroMiniConfig::default())
    })
}
