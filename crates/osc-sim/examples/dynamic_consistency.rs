//! Scenario 1 (§5.1.4, Fig. 5.1/5.2): end-effector drift of the planar 3R arm under a
//! null-space oscillation, projected with the pseudo-inverse and with J̄.
//!
//! `cargo run --release -p osc-sim --example dynamic_consistency [CSV path]`
//! (default `target/scenarios/dynamic_consistency.csv`).

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::dynamic_consistency::{DynamicConsistencyConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/dynamic_consistency.csv"));
    let result = run(&DynamicConsistencyConfig::default()).and_then(|report| {
        println!("{}", report.summary());
        report.write_csv(&path)
    });
    match result {
        Ok(()) => {
            eprintln!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("dynamic_consistency: {e}");
            ExitCode::FAILURE
        }
    }
}
