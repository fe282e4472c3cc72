//! Scenario 2 (§4.3.3): PUMA 560 goal-position motion with velocity saturation; deviation
//! from the straight line and peak speed against V_max.
//!
//! `cargo run --release -p osc-sim --example goal_position [CSV path]`
//! (default `target/scenarios/goal_position.csv`). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::goal_position::{GoalPositionConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/goal_position.csv"));
    let start = std::time::Instant::now();
    let result = run(&GoalPositionConfig::default()).and_then(|report| {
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
            eprintln!("goal_position: {e}");
            ExitCode::FAILURE
        }
    }
}
