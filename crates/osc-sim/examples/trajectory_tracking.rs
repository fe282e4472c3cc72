//! Scenario 3 (§4.3.4, §4.4.5): the Panda tracks a circle with a fixed orientation and a
//! null-space posture task, single-rate and two-rate; RMS position and orientation errors.
//!
//! `cargo run --release -p osc-sim --example trajectory_tracking [CSV path]`
//! (default `target/scenarios/trajectory_tracking.csv`). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::trajectory_tracking::{TrajectoryTrackingConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/trajectory_tracking.csv"));
    let start = std::time::Instant::now();
    let result = run(&TrajectoryTrackingConfig::default()).and_then(|report| {
        println!("{}", report.summary());
        report.write_csv(&path)
    });
    match result {
        Ok(()) => {
            eprintln!(
                "wrote {} ({:.2} s wall)",
                path.display(),
                start.elapsed().as_secs_f64()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("trajectory_tracking: {e}");
            ExitCode::FAILURE
        }
    }
}
