//! Scenario 5 (§4.3.1 vs §4.3.2): passive control against dynamic decoupling on the same
//! PUMA 560 goal; settling times and path deviations.
//!
//! `cargo run --release -p osc-sim --example passive_vs_decoupling [CSV path]`
//! (default `target/scenarios/passive_vs_decoupling.csv`). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::passive_vs_decoupling::{PassiveVsDecouplingConfig, run};

fn main() -> ExitCode {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/scenarios/passive_vs_decoupling.csv"));
    let start = std::time::Instant::now();
    let result = run(&PassiveVsDecouplingConfig::default()).and_then(|report| {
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
            eprintln!("passive_vs_decoupling: {e}");
            ExitCode::FAILURE
        }
    }
}
