//! Scenario 4 (§4.4.4): unified motion and force control of the Panda pressing on a plane
//! while sliding along a line; settled normal-force error and tangential tracking error.
//!
//! `cargo run --release -p osc-sim --example force_control [--rapier] [CSV path]`
//! (default `target/scenarios/force_control.csv`, or `force_control_rapier.csv` with
//! `--rapier`, which runs the plant on rapier's multibody with a tool ball on a half-space
//! instead of the ABA simulator's compliant contact). Prints the one-line metric on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use osc_sim::scenarios::ScenarioReport;
use osc_sim::scenarios::force_control::{ContactBackend, ForceControlConfig, run};

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let rapier = args.iter().any(|a| a == "--rapier");
    args.retain(|a| a != "--rapier");
    let default_path = if rapier {
        "target/scenarios/force_control_rapier.csv"
    } else {
        "target/scenarios/force_control.csv"
    };
    let path = PathBuf::from(args.first().map_or(default_path, String::as_str));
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
    let start = std::time::Instant::now();
    let result = run(&config).and_then(|report| {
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
