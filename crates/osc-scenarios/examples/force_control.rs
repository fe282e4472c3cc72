//! Scenario 4 (§4.4.4): unified motion and force control of the Panda pressing on a plane
//! while sliding along a line; settled normal-force error and tangential tracking error.
//!
//! `cargo run --release -p osc-scenarios --example force_control [--rapier] [CSV path]`
//! (default `target/scenarios/force_control.csv`, or `force_control_rapier.csv` with
//! `--rapier`, which runs the plant on rapier's multibody with a tool ball on a half-space
//! instead of the ABA simulator's compliant contact). Prints the one-line metric on stdout.

use std::process::ExitCode;

use osc_scenarios::example_main;
use osc_scenarios::force_control::{ContactBackend, ForceControlConfig, run};

fn main() -> ExitCode {
    let rapier = std::env::args().any(|a| a == "--rapier");
    let config = ForceControlConfig {
        backend: if rapier {
            ContactBackend::Rapier {
                substeps: 4,
                ball_radius: 5e-3,
            }
        } else {
            ContactBackend::Compliant
        },
        ..ForceControlConfig::default()
    };
    let file = if rapier {
        "force_control_rapier"
    } else {
        "force_control"
    };
    example_main("force_control", file, || run(&config))
}
