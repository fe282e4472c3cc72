//! Goal-position control of the PUMA 560 flange with a speed limit (§4.3.3 of the notes,
//! eq. 4.29–4.33): dynamic decoupling F = ΛF* + μ + p with F* = −k_v(ẋ − ν ẋ_d),
//! ẋ_d = (k_p/k_v)(x_g − x), ν = sat(V_max/|ẋ_d|), orientation held by the same law on δΦ.
//!
//! The arm is simulated by `osc::sim::Simulator` (RK4 on the articulated-body algorithm at
//! 1 kHz, the torque held over each step) with the controller in its loop
//! (`osc::sim::ControlLoop`, the one controller interface `osc::Controller`). Prints the speed
//! profile, the largest distance of the path from the straight line to the goal, the peak speed
//! against V_max and the final error, all from the recorded plant state.
//!
//! Run: `cargo run --release --example puma_goal_position`

use nalgebra::{DVector, Vector3};
use osc::kinematics::{frame_jacobian, frame_pose};
use osc::operational::controllers::{DynamicDecoupling, GoalPositionController, ServoGains};
use osc::operational::orientation_error::orientation_error;
use osc::operational::reference::PoseSetPoint;
use osc::operational::{Task, TaskSelection};
use osc::sim::actuation::Actuation;
use osc::sim::{ControlLoop, Recorder, Simulator, SimulatorConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = osc::sim::models::puma560()?;
    let frame = model.frame_id("flange")?;
    let mut data = model.create_data();

    let q0 = [0.0, -0.6, 1.2, 0.3, 0.8, -0.4];
    let start = frame_pose(&model, &mut data, &q0, frame)?;
    let x_goal = start.translation + Vector3::new(-0.2, 0.25, -0.2);
    let goal = PoseSetPoint::new(x_goal, start.rotation)?;
    let direction = (x_goal - start.translation).normalize();

    let v_max = 0.5;
    let omega_max = 1.0;
    let task = Task::new(&model, "flange", TaskSelection::Pose)?;
    let gains = ServoGains::new(100.0, 20.0)?;
    let controller = GoalPositionController::new(
        DynamicDecoupling::new(&model, task)?,
        gains,
        v_max,
        gains,
        omega_max,
    )?;

    let mut sim = Simulator::new(model.clone(), SimulatorConfig::default())?;
    sim.set_actuation(Actuation::ideal(&model))?;
    sim.set_state(0.0, &q0, &[0.0; 6])?;
    let mut control = ControlLoop::fixed(controller, model.clone(), goal);
    let mut recorder = Recorder::new(6).with_frame(frame)?;
    sim.run(2.5, &mut control, Some(&mut recorder))?;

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
    let (mut max_deviation, mut peak_speed): (f64, f64) = (0.0, 0.0);
    for k in 0..recorder.len() {
        let row = recorder.row(k).unwrap_or_default();
        let (t, q, qd) = (row[0], &row[1..7], &row[7..13]);
        let p = frame_pose(&model, &mut data, q, frame)?.translation;
        let j = frame_jacobian(&model, &mut data, q, frame)?;
        let speed = (j * DVector::from_column_slice(qd)).rows(0, 3).norm();
        let r = p - start.translation;
        let deviation = (r - r.dot(&direction) * direction).norm();
        max_deviation = max_deviation.max(deviation);
        peak_speed = peak_speed.max(speed);
        if k > 0 && k % 250 == 0 {
            println!(
                "{t:8.3} {speed:11.4} {:22.3e} {deviation:28.2e}",
                (x_goal - p).norm()
            );
        }
    }
    let pose = frame_pose(&model, &mut data, sim.state().q.as_slice(), frame)?;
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
