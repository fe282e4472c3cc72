//! # osc-scenarios
//!
//! The scenarios of the CS327A notes, run on the osc-sim simulator with the osc-core
//! controllers in the loop: the examples and the test harness of the framework (the simulator
//! itself is `osc-sim`).
//!
//! | scenario | module | notes | metric |
//! |---|---|---|---|
//! | dynamic consistency | [`dynamic_consistency`] | §5.1.4, Fig. 5.1/5.2 | end-effector drift with J⁺ and with J̄ |
//! | goal position | [`goal_position`] | §4.3.3, eq. 4.29–4.33 | deviation from the line, peak speed vs V_max |
//! | trajectory tracking | [`trajectory_tracking`] | §4.3.4, §4.4.5 | RMS position and orientation error |
//! | force control | [`force_control`] | §4.4.3–4.4.4, eq. 4.48–4.53 | settled force error, tangential error |
//! | passive vs decoupling | [`passive_vs_decoupling`] | §4.3.1 vs §4.3.2 | settling times, path deviations |
//! | robustness | [`robustness`] | §4.3.2, eq. 4.22–4.26 | tracking errors with perturbed estimates, with/without μ̂ |
//! | macro/mini coordination | [`macro_mini`] | §7.3, eq. 7.19–7.21 | rise time, circle error, mini joint excursion for three strategies |
//!
//! Every scenario is a function `run(&Config) -> Result<Report>`. Each configuration holds a
//! [`ScenarioSetup`] — the robot (a model bundled with osc by default, so that no file is read),
//! the operational frame, the duration, plant step, servo period, integrator, actuation and
//! recording decimation — and the scenario's own parameters; [`Default`] values reproduce the
//! documented numbers. The report holds the metrics as numbers and the recorded time series
//! ([`ScenarioRun`], written as one CSV by [`ScenarioReport::write_csv`]).
//!
//! Each scenario runs an osc-core controller through [`osc_sim::ControlLoop`] (the one
//! controller interface, [`osc_core::Controller`]). The metrics come from the recording: the
//! true plant state (frame positions, contact forces, velocities recomputed from the recorded q
//! and q̇) or the task errors of a [`PoseErrorProbe`], which measures them with its own forward
//! kinematics from the ideal encoders (which read the true state), never from the controller's
//! internal estimate.
//!
//! The examples `cargo run --release -p osc-scenarios --example <scenario>` print
//! [`ScenarioReport::summary`] and write the CSV.

pub mod dynamic_consistency;
pub mod example;
pub mod force_control;
pub mod goal_position;
pub mod macro_mini;
pub mod metrics;
pub mod multi_arm;
pub mod passive_vs_decoupling;
pub mod probe;
pub mod profiles;
pub mod report;
pub mod robustness;
pub mod setup;
pub mod singularities;
pub mod singularity_stress;
pub mod trajectory_tracking;

pub use example::example_main;
pub use metrics::{
    distance_from_segment, recorded_linear_velocities, recorded_pose_errors, recorded_positions,
    rms, settling_time,
};
pub use probe::{POSE_ERROR_COLUMNS, PoseErrorProbe, pose_at};
pub use profiles::{minimum_jerk, smooth_start_phase};
pub use report::{ScenarioReport, ScenarioRun, runs_to_csv};
pub use setup::{ModelSource, PlantActuation, ScenarioSetup};
