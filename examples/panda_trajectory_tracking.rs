//! Trajectory tracking on the Franka Panda (§4.3.4, §4.4.5 of the notes): the flange follows a
//! horizontal circle (radius 0.1 m, period 2 s) with fixed orientation,
//!
//! 𝓕* = ẍ_d − k_p(x − x_d) − k_v(ẋ − ẋ_d),  𝓜* = ω̇_d − k_p δΦ − k_v(ω − ω_d),
//! F = Λ̂F* + μ̂ + p̂,  Γ = JᵀF + NᵀΓ0,
//!
//! with the posture torque Γ0 = −Â(k(q − q0) + k_v q̇) in the dynamically consistent null space
//! (the arm has one redundant degree of freedom; `osc::redundancy::PostureTask`). Runs with exact
//! estimates and with estimates from a model whose link masses are 10 % too large, and prints
//! the RMS position and orientation errors. The plant is `osc::sim::Simulator` (RK4 on the
//! articulated-body algorithm at 1 kHz, Γ held over each step), the controller in its loop with
//! the circle as a time-varying reference (`osc::sim::ControlLoop`).
//!
//! Run: `cargo run --release --example panda_trajectory_tracking`

use nalgebra::{Matrix3, Vector3};
use osc::kinematics::frame_pose;
use osc::operational::controllers::{
    DynamicDecoupling, OrientationErrorKind, ServoGains, TrajectoryTracking,
};
use osc::operational::orientation_error::orientation_error;
use osc::operational::reference::PoseReference;
use osc::operational::{Task, TaskSelection};
use osc::redundancy::PostureTask;
use osc::sim::actuation::Actuation;
use osc::sim::{ControlLoop, Recorder, Simulator, SimulatorConfig};
use osc::{Model, OscError};

const READY: [f64; 7] = [
    0.0,
    -std::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

/// The circle through x0 (centre x0 − r x̂) at rate ω reached smoothly,
/// φ(t) = ω(t − T(1 − e^(−t/T))), so that the reference starts at rest.
fn circle(x0: &Vector3<f64>, r_d: &Matrix3<f64>, t: f64) -> Result<PoseReference, OscError> {
    let (radius, omega, ramp) = (0.1, std::f64::consts::PI, 0.3);
    let e = (-t / ramp).exp();
    let phi = omega * (t - ramp * (1.0 - e));
    let (dphi, ddphi) = (omega * (1.0 - e), omega / ramp * e);
    let (s, c) = phi.sin_cos();
    let radial = Vector3::new(c, s, 0.0);
    let tangent = Vector3::new(-s, c, 0.0);
    PoseReference::new(
        x0 + radius * (radial - Vector3::x()),
        radius * dphi * tangent,
        radius * ddphi * tangent - radius * dphi * dphi * radial,
        *r_d,
        Vector3::zeros(),
        Vector3::zeros(),
    )
}

/// Tracks the circle for 4 s; returns (RMS position error, max position error, RMS
/// orientation error, final |q − q0|∞).
fn run(
    model: &Model,
    estimate_scale: f64,
) -> Result<(f64, f64, f64, f64), Box<dyn std::error::Error>> {
    let frame = model.frame_id("flange")?;
    let mut data = model.create_data();
    let start = frame_pose(model, &mut data, &READY, frame)?;
    let task = Task::new(model, "flange", TaskSelection::Pose)?;
    let posture = PostureTask::uniform(&READY, 25.0, 10.0)?;
    let mut decoupling = DynamicDecoupling::new(model, task)?.with_posture(posture)?;
    if estimate_scale != 1.0 {
        let estimate = model.map_inertias(|_, i| {
            let mut j = *i;
            j.mass *= estimate_scale;
            j.first_moment *= estimate_scale;
            j.inertia_origin *= estimate_scale;
            j
        });
        decoupling = decoupling.with_estimate_model(model, estimate)?;
    }
    let gains = ServoGains::critically_damped(20.0)?;
    let controller = TrajectoryTracking::new(decoupling, gains, gains)
        .with_orientation_error(OrientationErrorKind::EulerParameters);

    let (x0, r0) = (start.translation, start.rotation);
    let reference = move |t: f64, r: &mut PoseReference| -> osc::sim::Result<()> {
        *r = circle(&x0, &r0, t)?;
        Ok(())
    };
    let mut control =
        ControlLoop::new(controller, model.clone(), circle(&x0, &r0, 0.0)?, reference);
    let mut sim = Simulator::new(model.clone(), SimulatorConfig::default())?;
    sim.set_actuation(Actuation::ideal(model))?;
    sim.set_state(0.0, &READY, &[0.0; 7])?;
    let mut recorder = Recorder::new(7);
    sim.run(4.0, &mut control, Some(&mut recorder))?;

    let (mut sum_p, mut sum_r, mut max_p): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for k in 1..recorder.len() {
        let row = recorder.row(k).unwrap_or_default();
        let reference = circle(&x0, &r0, row[0])?;
        let pose = frame_pose(model, &mut data, &row[1..8], frame)?;
        let ep = (pose.translation - reference.position).norm();
        let er = orientation_error(&pose.rotation, &reference.orientation)?.norm();
        sum_p += ep * ep;
        sum_r += er * er;
        max_p = max_p.max(ep);
    }
    let samples = (recorder.len() - 1) as f64;
    let posture = sim
        .state()
        .q
        .iter()
        .zip(READY)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Ok((
        (sum_p / samples).sqrt(),
        max_p,
        (sum_r / samples).sqrt(),
        posture,
    ))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = osc::sim::models::panda()?;
    println!(
        "Panda flange: circle r = 0.1 m, period 2 s, fixed orientation, 4 s at 1 kHz; \
         k_p = 400, k_v = 40; posture in the null space"
    );
    for (name, scale) in [("exact estimates", 1.0), ("link masses +10 %", 1.1)] {
        let (rms_p, max_p, rms_r, posture) = run(&model, scale)?;
        println!(
            "{name:>18}: RMS position error {rms_p:.3e} m (max {max_p:.3e} m), RMS orientation \
             error {rms_r:.3e} rad, final |q − q0|∞ {posture:.3} rad"
        );
    }
    Ok(())
}
