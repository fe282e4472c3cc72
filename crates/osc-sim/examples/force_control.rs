//! Scenario 4 (§4.4.4): unified motion and force control of the Panda pressing on a plane
//! while sliding along a line; settled normal-force error and tangential tracking error.
//!
//! `cargo run --release -p osc-sim --example force_control [CSV path]`
//! (default `target/scenarios/force_control.csv`). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::force_control::{ForceControlConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/force_control.csv"));
    let start = std::time::Instant::now();
    let result = run(&ForceControlConfig::default()).and_then(|report| {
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
            eprintln!("force_control: {e}");
            ExitCode::FAILURE
        }
    }
}
