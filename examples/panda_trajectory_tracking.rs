//! Trajectory tracking on the Franka Panda (§4.3.4, §4.4.5 of the notes): the flange follows a
//! horizontal circle (radius 0.1 m, period 2 s) with fixed orientation,
//!
//! 𝓕* = ẍ_d − k_p(x − x_d) − k_v(ẋ − ẋ_d),  𝓜* = ω̇_d − k_p δΦ − k_v(ω − ω_d),
//! F = Λ̂F* + μ̂ + p̂,  Γ = JᵀF + NᵀΓ0,
//!
//! with the posture torque Γ0 = −Â(k(q − q0) + k_v q̇) in the dynamically consistent null space
//! (the arm has one redundant degree of freedom). Runs with exact estimates and with estimates
//! from a model whose link masses are 10 % too large, and prints the RMS position and
//! orientation errors. RK4 on the articulated-body algorithm at 1 kHz, Γ held over each step.
//!
//! Run: `cargo run --release --example panda_trajectory_tracking`

use nalgebra::{Matrix3, Vector3};
use osc::dynamics::forward_dynamics;
use osc::kinematics::frame_pose;
use osc::operational::controllers::{
    DynamicDecoupling, OrientationErrorKind, ServoGains, TrajectoryTracking,
};
use osc::operational::orientation_error::orientation_error;
use osc::operational::reference::PoseReference;
use osc::operational::{Task, TaskSelection};
use osc::{Data, Model, OscError};

const DT: f64 = 1e-3;
const READY: [f64; 7] = [
    0.0,
    -std::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

/// One RK4 step of q̈ = ABA(q, q̇, Γ) with Γ held over the step.
fn rk4_step(
    model: &Model,
    data: &mut Data,
    q: &mut [f64],
    qd: &mut [f64],
    tau: &[f64],
) -> Result<(), OscError> {
    let n = q.len();
    let mut acc = |q: &[f64], qd: &[f64]| -> Result<Vec<f64>, OscError> {
        Ok(forward_dynamics(model, data, q, qd, tau)?
            .as_slice()
            .to_vec())
    };
    let shift = |x: &[f64], k: &[f64], h: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + h * b).collect()
    };
    let (q1, v1) = (q.to_vec(), qd.to_vec());
    let a1 = acc(&q1, &v1)?;
    let (q2, v2) = (shift(&q1, &v1, DT / 2.0), shift(&v1, &a1, DT / 2.0));
    let a2 = acc(&q2, &v2)?;
    let (q3, v3) = (shift(&q1, &v2, DT / 2.0), shift(&v1, &a2, DT / 2.0));
    let a3 = acc(&q3, &v3)?;
    let (q4, v4) = (shift(&q1, &v3, DT), shift(&v1, &a3, DT));
    let a4 = acc(&q4, &v4)?;
    for i in 0..n {
        q[i] = q1[i] + DT / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        qd[i] = v1[i] + DT / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
    Ok(())
}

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
fn run(model: &Model, estimate_scale: f64) -> Result<(f64, f64, f64, f64), OscError> {
    let frame = model.frame_id("flange")?;
    let mut data = model.create_data();
    let mut sim = model.create_data();
    let start = frame_pose(model, &mut data, &READY, frame)?;
    let task = Task::new(model, "flange", TaskSelection::Pose)?;
    let mut decoupling = DynamicDecoupling::new(model, task)?;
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
    let mut controller = TrajectoryTracking::new(decoupling, gains, gains)
        .with_orientation_error(OrientationErrorKind::EulerParameters);
    let (k_posture, kv_posture) = (25.0, 10.0);

    let (mut q, mut qd) = (READY.to_vec(), vec![0.0; 7]);
    let mut tau = vec![0.0; 7];
    let mut qdd0 = vec![0.0; 7];
    let steps = 4000;
    let (mut sum_p, mut sum_r, mut max_p): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for k in 0..steps {
        for i in 0..7 {
            qdd0[i] = -k_posture * (q[i] - READY[i]) - kv_posture * qd[i];
        }
        controller
            .decoupling_mut()
            .set_null_space_acceleration(&qdd0)?;
        let reference = circle(&start.translation, &start.rotation, k as f64 * DT)?;
        controller.compute(model, &mut data, &q, &qd, &reference, &mut tau)?;
        rk4_step(model, &mut sim, &mut q, &mut qd, &tau)?;
        let reference = circle(&start.translation, &start.rotation, (k + 1) as f64 * DT)?;
        let pose = frame_pose(model, &mut sim, &q, frame)?;
        let ep = (pose.translation - reference.position).norm();
        let er = orientation_error(&pose.rotation, &reference.orientation)?.norm();
        sum_p += ep * ep;
        sum_r += er * er;
        max_p = max_p.max(ep);
    }
    let posture = q
        .iter()
        .zip(READY)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    Ok((
        (sum_p / steps as f64).sqrt(),
        max_p,
        (sum_r / steps as f64).sqrt(),
        posture,
    ))
}

fn main() -> Result<(), OscError> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/panda.urdf");
    let model = Model::from_urdf_file(path)?;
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
