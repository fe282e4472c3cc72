//! Scenario 5 (§4.3.1 vs §4.3.2): passive control against dynamic decoupling on the same
//! PUMA 560 goal; settling times and path deviations.
//!
//! `cargo run --release -p osc-scenarios --example passive_vs_decoupling [CSV path]`
//! (default `target/scenarios/passive_vs_decoupling.csv`). Prints the one-line metric on stdout.

use std::process::ExitCode;

use osc_scenarios::example_main;
use osc_scenarios::passive_vs_decoupling::{PassiveVsDecouplingConfig, run};

fn main() -> ExitCode {
    example_main("passive_vs_decoupling", "passive_vs_decoupling", || {
        run(&PassiveVsDecouplingConfig::default())
    })
}
