//! Scenario 1 (§5.1.4, Fig. 5.1/5.2): end-effector drift of the planar 3R arm under a
//! null-space oscillation, projected with the pseudo-inverse and with J̄.
//!
//! `cargo run --release -p osc-sim --example dynamic_consistency [CSV path]`
//! (default `target/scenarios/dynamic_consistency.csv`). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::dynamic_consistency::{DynamicConsistencyConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/dynamic_consistency.csv"));
    let start = std::time::Instant::now();
    let result = run(&DynamicConsistencyConfig::default()).and_then(|report| {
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
            eprintln!("dynamic_consistency: {e}");
            ExitCode::FAILURE
        }
    }
}
