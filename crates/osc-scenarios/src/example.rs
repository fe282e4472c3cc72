//! The body of the scenario examples: run, print the one-line metric, write the CSV.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::Result;

use crate::ScenarioReport;

/// Runs `run`, prints its [`ScenarioReport::summary`] on stdout and writes its CSV to the path
/// of the first command-line argument that is not a flag (default
/// `target/scenarios/<file>.csv`); reports the wall time or the error (named `name`) on stderr.
pub fn example_main<R: ScenarioReport>(
    name: &str,
    file: &str,
    run: impl FnOnce() -> Result<R>,
) -> ExitCode {
    let path = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(format!("target/scenarios/{file}.csv")));
    let start = std::time::Instant::now();
    let result = run().and_then(|report| {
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
            eprintln!("{name}: {e}");
            ExitCode::FAILURE
        }
    }
}
