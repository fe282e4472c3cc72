//! Chapter 8 scenarios on osc-sim's closed-chain integrator (RK4, 1 ms, projection):
//! (a) two PUMA 560s carry a 2 kg box around a 0.15 m circle in 3 s with a commanded internal
//! tension (5 N, 15 N from 1.5 s); (b) three PUMAs move a plate 0.1 m along a line and turn it 0.2 rad, the
//! internal forces at 0 and then at 5 N; (c) two Pandas lift a box while their null-space
//! postures swing. Prints the metrics and writes one CSV per run (t, x, x_d, |δΦ|, commanded and
//! measured internal forces).
//!
//! `cargo run --release -p osc-scenarios --example multi_arm [output dir]`
//! (default `target/scenarios`).

use std::path::PathBuf;
use std::process::ExitCode;

use osc_scenarios::multi_arm::{RigRun, box_circle, pandas_posture, plate_line};

fn write(dir: &PathBuf, name: &str, run: &RigRun) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("multi_arm_{name}.csv"));
    std::fs::write(&path, run.to_csv())?;
    println!("  wrote {}", path.display());
    Ok(())
}

fn main() -> ExitCode {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/scenarios".into()),
    );
    let result = (|| -> Result<(), Box<dyn std::error::Error>> {
        let a = box_circle()?;
        let s = &a.with_tension_step;
        println!("(a) two PUMA 560s, 2 kg box, 0.15 m circle in 3 s");
        println!(
            "  circle error after 1 s: {:.3e} m (max)",
            s.max_position_error_after(1.0)
        );
        println!(
            "  internal tension error (measured from the grasp wrenches): {:.3e} N",
            s.max_internal_force_error()
        );
        println!(
            "  path change from the tension step 5 → 15 N: {:.3e} m",
            s.max_path_difference(&a.with_constant_tension)
        );
        println!("  loop closure: {:.3e}", s.max_closure_error);
        write(&dir, "a_tension_step", s)?;
        write(&dir, "a_constant_tension", &a.with_constant_tension)?;
        let b = plate_line()?;
        println!("(b) three PUMA 560s, plate: 0.1 m line + 0.2 rad turn in 2 s");
        println!(
            "  position error: {:.3e} m, orientation error: {:.3e} rad (max)",
            b.max_position_error_after(0.0),
            b.orientation_error.iter().fold(0.0_f64, |m, v| m.max(*v))
        );
        println!(
            "  internal force error: {:.3e} N",
            b.max_internal_force_error()
        );
        write(&dir, "b_plate", &b)?;
        let c = pandas_posture()?;
        println!("(c) two Pandas lift a box 0.1 m, null-space postures swinging");
        println!(
            "  joint 1 of arm 0 moves {:.3} rad; object path change: {:.3e} m",
            c.moving_postures.joint_excursion(0),
            c.moving_postures.max_path_difference(&c.fixed_postures)
        );
        println!(
            "  position error: {:.3e} m",
            c.moving_postures.max_position_error_after(0.0)
        );
        write(&dir, "c_postures_moving", &c.moving_postures)?;
        write(&dir, "c_postures_fixed", &c.fixed_postures)?;
        Ok(())
    })();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
