//! Goal-position control of the PUMA 560 flange with a speed limit (§4.3.3 of the notes,
//! eq. 4.29–4.33): dynamic decoupling F = ΛF* + μ + p with F* = −k_v(ẋ − ν ẋ_d),
//! ẋ_d = (k_p/k_v)(x_g − x), ν = sat(V_max/|ẋ_d|), orientation held by the same law on δΦ.
//!
//! The arm is simulated with RK4 on the articulated-body algorithm at 1 kHz, the torque held
//! over each step. Prints the speed profile, the largest distance of the path from the straight
//! line to the goal, the peak speed against V_max and the final error.
//!
//! Run: `cargo run --release --example puma_goal_position`

use nalgebra::{DVector, Vector3};
use osc::dynamics::forward_dynamics;
use osc::kinematics::{frame_jacobian, frame_pose};
use osc::operational::controllers::{DynamicDecoupling, GoalPositionController, ServoGains};
use osc::operational::orientation_error::orientation_error;
use osc::operational::reference::PoseReference;
use osc::operational::{Task, TaskSelection};
use osc::{Data, Model, OscError};

const DT: f64 = 1e-3;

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

fn main() -> Result<(), OscError> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/puma560_akb.urdf");
    let model = Model::from_urdf_file(path)?;
    let frame = model.frame_id("flange")?;
    let mut data = model.create_data();
    let mut sim = model.create_data();

    let mut q = vec![0.0, -0.6, 1.2, 0.3, 0.8, -0.4];
    let mut qd = vec![0.0; 6];
    let start = frame_pose(&model, &mut data, &q, frame)?;
    let x_goal = start.translation + Vector3::new(-0.2, 0.25, -0.2);
    let goal = PoseReference::stationary(x_goal, start.rotation)?;
    let direction = (x_goal - start.translation).normalize();

    let v_max = 0.5;
    let omega_max = 1.0;
    let task = Task::new(&model, "flange", TaskSelection::Pose)?;
    let gains = ServoGains::new(100.0, 20.0)?;
    let mut controller = GoalPositionController::new(
        DynamicDecoupling::new(&model, task)?,
        gains,
        v_max,
        gains,
        omega_max,
    )?;

    println!(
        "PUMA 560 goal position: {:.3} m from {:.3?} to {:.3?}, V_max = {v_max} m/s, \
         k_p = {}, k_v = {}",
        (x_goal - start.translation).norm(),
        start.translation.as_slice(),
        x_goal.as_slice(),
        gains.kp(),
        gains.kv()
    );
    println!("   t (s)   |ẋ| (m/s)   distance to goal (m)   distance from the line (m)");
    let mut tau = vec![0.0; 6];
    let (mut max_deviation, mut peak_speed): (f64, f64) = (0.0, 0.0);
    for k in 1..=2500 {
        controller.compute(&model, &mut data, &q, &qd, &goal, &mut tau)?;
        rk4_step(&model, &mut sim, &mut q, &mut qd, &tau)?;
        let p = frame_pose(&model, &mut sim, &q, frame)?.translation;
        let j = frame_jacobian(&model, &mut sim, &q, frame)?;
        let v = j * DVector::from_column_slice(&qd);
        let speed = v.rows(0, 3).norm();
        let r = p - start.translation;
        let deviation = (r - r.dot(&direction) * direction).norm();
        max_deviation = max_deviation.max(deviation);
        peak_speed = peak_speed.max(speed);
        if k % 250 == 0 {
            println!(
                "{:8.3} {:11.4} {:22.3e} {:28.2e}",
                k as f64 * DT,
                speed,
                (x_goal - p).norm(),
                deviation
            );
        }
    }
    let pose = frame_pose(&model, &mut sim, &q, frame)?;
    println!(
        "max deviation from the straight line: {max_deviation:.2e} m \
         (O(dt) effect of holding Γ over the 1 ms step)"
    );
    println!(
        "peak speed: {peak_speed:.4} m/s = {:.2} % of V_max",
        100.0 * peak_speed / v_max
    );
    println!(
        "final position error: {:.2e} m, final orientation error: {:.2e} rad",
        (pose.translation - x_goal).norm(),
        orientation_error(&pose.rotation, &start.rotation)?.norm()
    );
    Ok(())
}
