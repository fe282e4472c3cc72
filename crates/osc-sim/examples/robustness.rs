//! Scenario 6 (§4.3.2): decoupling with estimates from a ±10 % mass-perturbed model, with
//! and without μ̂; tracking errors of the PUMA 560 on a fast circle.
//!
//! `cargo run --release -p osc-sim --example robustness [CSV path]`
//! (default `target/scenarios/robustness.csv`). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::robustness::{RobustnessConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/robustness.csv"));
    let start = std::time::Instant::now();
    let result = run(&RobustnessConfig::default()).and_then(|report| {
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
            eprintln!("robustness: {e}");
            ExitCode::FAILURE
        }
    }
}
