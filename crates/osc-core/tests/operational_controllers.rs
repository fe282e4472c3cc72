//! The operational-space controllers of chapter 4 (§4.3, §4.4), checked against the
//! articulated-body algorithm: one-step identities (ẍ = F* under exact decoupling, eq. 4.22
//! under perturbed estimates) and closed-loop simulations (RK4 on ABA, 1 ms, zero-order hold of
//! the torque over each step).

#[allow(dead_code)]
#[path = "support/control.rs"]
mod control;
#[allow(dead_code)]
#[path = "support/counting_allocator.rs"]
mod counting_allocator;

use control::{Compute, wrench_at_frame};
use counting_allocator::{CountingAllocator, allocations_after_warm_up};
use nalgebra::{DVector, Matrix3, Rotation3, Unit, Vector3, Vector6};
use osc_core::dynamics::forward_dynamics;
use osc_core::kinematics::{frame_jacobian, frame_jacobian_dot_qdot, frame_pose};
use osc_core::operational::controllers::{
    DynamicDecoupling, ForceDamping, ForceGains, GoalPositionController, MotionForceReference,
    OrientationErrorKind, PassiveController, ServoGains, TaskCommand, TrajectoryTracking,
    TwoRateController, UnifiedMotionForce,
};
use osc_core::operational::orientation_error::orientation_error;
use osc_core::operational::reference::{PoseReference, PoseSetPoint};
use osc_core::operational::selection::{TaskFrameAttachment, TaskFrameSelection};
use osc_core::operational::{Task, TaskDynamics, TaskSelection};
use osc_core::{ControlInput, Controller};
use osc_core::{Data, FrameId, Model, OscError};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Control and integration period (s).
const DT: f64 = 1e-3;

/// PUMA 560 (AKB): a general configuration and one with the flange pointing straight down.
const PUMA_Q: [f64; 6] = [0.0, -0.6, 1.2, 0.3, 0.8, -0.4];
const PUMA_DOWN: [f64; 6] = [0.0, -0.7, 2.4, 0.0, 1.442, 0.0];
/// Panda "ready" configuration (flange pointing down).
const PANDA_READY: [f64; 7] = [
    0.0,
    -std::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

fn load(name: &str) -> Model {
    let path = format!("{}/../../models/{name}", env!("CARGO_MANIFEST_DIR"));
    Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn puma() -> Model {
    load("puma560_akb.urdf")
}

fn panda() -> Model {
    load("panda.urdf")
}

/// The model with every link's mass, first moment and rotational inertia scaled by `s`
/// (same COM and shape, density × s); rotor inertias unchanged.
fn scaled(model: &Model, s: f64) -> Model {
    model.map_inertias(|_, i| {
        let mut j = *i;
        j.mass *= s;
        j.first_moment *= s;
        j.inertia_origin *= s;
        j
    })
}

fn gains(kp: f64, kv: f64) -> ServoGains {
    ServoGains::new(kp, kv).unwrap()
}

fn pose_task(model: &Model) -> Task {
    Task::new(model, "flange", TaskSelection::Pose).unwrap()
}

/// Deterministic pseudo-random numbers in [−1, 1) (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A horizontal spring wall below the flange: surface z = `height`, normal +z. With the
/// penetration d = max(0, height − z) of the flange origin, the robot pushes on the wall with
/// F_contact = (0, 0, −k d) and the wall pushes back with −F_contact.
struct Wall {
    frame: FrameId,
    height: f64,
    stiffness: f64,
}

impl Wall {
    /// F_contact (force and moment at the flange origin, applied by the robot to the wall).
    fn contact_force(&self, model: &Model, data: &mut Data, q: &[f64]) -> Vector6<f64> {
        let z = frame_pose(model, data, q, self.frame)
            .unwrap()
            .translation
            .z;
        let mut f = Vector6::zeros();
        f[2] = -self.stiffness * (self.height - z).max(0.0);
        f
    }

    /// Adds the wall's reaction −J0ᵀ F_contact to the joint torques.
    fn add_reaction(&self, model: &Model, data: &mut Data, q: &[f64], tau: &mut [f64]) {
        let f = self.contact_force(model, data, q);
        let j = frame_jacobian(model, data, q, self.frame).unwrap();
        for (c, t) in tau.iter_mut().enumerate() {
            *t -= (0..6).map(|r| j[(r, c)] * f[r]).sum::<f64>();
        }
    }
}

/// A robot integrated by RK4 on ABA with the torque held over the step.
struct Plant {
    model: Model,
    data: Data,
    q: Vec<f64>,
    qd: Vec<f64>,
}

impl Plant {
    fn new(model: Model, q: &[f64]) -> Self {
        let data = model.create_data();
        let n = model.dof();
        assert_eq!(q.len(), n);
        Self {
            model,
            data,
            q: q.to_vec(),
            qd: vec![0.0; n],
        }
    }

    fn acceleration(
        &mut self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        wall: Option<&Wall>,
    ) -> Vec<f64> {
        let mut t = tau.to_vec();
        if let Some(w) = wall {
            w.add_reaction(&self.model, &mut self.data, q, &mut t);
        }
        forward_dynamics(&self.model, &mut self.data, q, qd, &t)
            .unwrap()
            .as_slice()
            .to_vec()
    }

    fn step(&mut self, tau: &[f64], wall: Option<&Wall>) {
        let n = self.q.len();
        let (q0, v0) = (self.q.clone(), self.qd.clone());
        let add = |x: &[f64], k: &[f64], h: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(a, b)| a + h * b).collect()
        };
        let a1 = self.acceleration(&q0, &v0, tau, wall);
        let (q2, v2) = (add(&q0, &v0, DT / 2.0), add(&v0, &a1, DT / 2.0));
        let a2 = self.acceleration(&q2, &v2, tau, wall);
        let (q3, v3) = (add(&q0, &v2, DT / 2.0), add(&v0, &a2, DT / 2.0));
        let a3 = self.acceleration(&q3, &v3, tau, wall);
        let (q4, v4) = (add(&q0, &v3, DT), add(&v0, &a3, DT));
        let a4 = self.acceleration(&q4, &v4, tau, wall);
        for i in 0..n {
            self.q[i] = q0[i] + DT / 6.0 * (v0[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            self.qd[i] = v0[i] + DT / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }

    /// Pose (p, R) and velocity ϑ = J0 q̇ of `frame` at the current state.
    fn frame_state(&mut self, frame: FrameId) -> (Vector3<f64>, Matrix3<f64>, Vector6<f64>) {
        let pose = frame_pose(&self.model, &mut self.data, &self.q, frame).unwrap();
        let j = frame_jacobian(&self.model, &mut self.data, &self.q, frame).unwrap();
        let v = j * DVector::from_column_slice(&self.qd);
        (
            pose.translation,
            pose.rotation,
            Vector6::from_column_slice(v.as_slice()),
        )
    }
}

/// ẍ0 = J0 q̈ + J̇0 q̇ of `frame` for the joint acceleration `qdd` (linear and angular).
fn operational_acceleration(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    frame: FrameId,
) -> Vector6<f64> {
    let mut data = model.create_data();
    let j = frame_jacobian(model, &mut data, q, frame).unwrap().clone();
    let h = frame_jacobian_dot_qdot(model, &mut data, q, qd, frame).unwrap();
    let a = j * DVector::from_column_slice(qdd);
    Vector6::from_column_slice(a.as_slice()) + h
}

/// A circle of `radius` in the horizontal plane through the start position x0 (centre
/// x0 − radius·x̂), at angular rate `omega` reached smoothly: φ(t) = ω(t − T(1 − e^(−t/T))),
/// so that ẋ_d(0) = 0. Fixed orientation.
struct Circle {
    center: Vector3<f64>,
    radius: f64,
    omega: f64,
    ramp: f64,
    orientation: Matrix3<f64>,
}

impl Circle {
    fn through(x0: Vector3<f64>, orientation: Matrix3<f64>, radius: f64, omega: f64) -> Self {
        Self {
            center: x0 - radius * Vector3::x(),
            radius,
            omega,
            ramp: 0.3,
            orientation,
        }
    }

    fn at(&self, t: f64) -> PoseReference {
        let e = (-t / self.ramp).exp();
        let phi = self.omega * (t - self.ramp * (1.0 - e));
        let dphi = self.omega * (1.0 - e);
        let ddphi = self.omega / self.ramp * e;
        let (s, c) = phi.sin_cos();
        let r = self.radius;
        let radial = Vector3::new(c, s, 0.0);
        let tangent = Vector3::new(-s, c, 0.0);
        PoseReference::new(
            self.center + r * radial,
            r * dphi * tangent,
            r * ddphi * tangent - r * dphi * dphi * radial,
            self.orientation,
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap()
    }
}

// ---------------------------------------------------------------------------------------------
// §4.3.1 passive control
// ---------------------------------------------------------------------------------------------

/// Simulates passive control of the PUMA flange to the pose at PUMA_DOWN from PUMA_Q for
/// `seconds`; returns the final position and orientation errors.
fn run_passive(gravity_compensation: bool, seconds: f64) -> (f64, f64) {
    let model = puma();
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let goal_pose = frame_pose(&model, &mut data, &PUMA_DOWN, frame).unwrap();
    let goal = PoseSetPoint::new(goal_pose.translation, goal_pose.rotation).unwrap();
    let mut controller = PassiveController::new(
        &model,
        pose_task(&model),
        gains(2000.0, 300.0),
        gains(60.0, 8.0),
    )
    .unwrap()
    .with_gravity_compensation(gravity_compensation);
    let mut plant = Plant::new(model.clone(), &PUMA_Q);
    let (p0, r0, _) = plant.frame_state(frame);
    println!(
        "passive: start {:.3} m and {:.3} rad from the goal",
        (p0 - goal_pose.translation).norm(),
        orientation_error(&r0, &goal_pose.rotation).unwrap().norm()
    );
    let mut tau = vec![0.0; 6];
    for _ in 0..(seconds / DT).round() as usize {
        controller
            .compute(&model, &mut data, &plant.q, &plant.qd, &goal, &mut tau)
            .unwrap();
        plant.step(&tau, None);
    }
    let (p, r, _) = plant.frame_state(frame);
    let dphi = orientation_error(&r, &goal_pose.rotation).unwrap();
    ((p - goal_pose.translation).norm(), dphi.norm())
}

#[test]
fn passive_control_converges_with_gravity_compensation() {
    let (position, orientation) = run_passive(true, 6.0);
    println!("passive, ĝ on:  final |x − x_goal| = {position:.3e} m, |δΦ| = {orientation:.3e} rad");
    assert!(position < 1e-3, "position error {position}");
    assert!(orientation < 1e-3, "orientation error {orientation}");
}

#[test]
fn passive_control_without_gravity_compensation_misses_the_goal() {
    let (position, orientation) = run_passive(false, 6.0);
    println!("passive, ĝ off: final |x − x_goal| = {position:.3e} m, |δΦ| = {orientation:.3e} rad");
    // The potential balances gravity away from the goal: p / k_p ~ centimetres.
    assert!(position > 1e-2, "position error {position}");
}

// ---------------------------------------------------------------------------------------------
// §4.3.2 dynamic decoupling
// ---------------------------------------------------------------------------------------------

#[test]
fn exact_decoupling_gives_unit_mass_behaviour() {
    // With Λ̂ = Λ, μ̂ = μ, p̂ = p the end effector obeys ẍ = F* (eq. 4.27), checked against
    // ABA at random states, for pose and position tasks, with and without a null-space torque
    // on the redundant Panda (Nᵀ is dynamically consistent: it does not disturb ẍ).
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut worst: f64 = 0.0;
    for (model, q_ref) in [(puma(), PUMA_Q.to_vec()), (panda(), PANDA_READY.to_vec())] {
        let n = model.dof();
        let frame = model.frame_id("flange").unwrap();
        for selection in [TaskSelection::Pose, TaskSelection::Position] {
            let task = Task::new(&model, "flange", selection).unwrap();
            let m = task.dim();
            for trial in 0..5 {
                let q: Vec<f64> = q_ref
                    .iter()
                    .zip(rng.vec(n, 0.3))
                    .map(|(a, b)| a + b)
                    .collect();
                let qd = rng.vec(n, 1.0);
                let f_star = rng.vec(m, 2.0);
                let mut decoupling = DynamicDecoupling::new(&model, task).unwrap();
                if trial % 2 == 1 {
                    // Exact estimates from a second copy of the model give the same result.
                    decoupling = decoupling
                        .with_estimate_model(&model, model.clone())
                        .unwrap();
                }
                match trial % 3 {
                    1 => decoupling.set_null_space_torque(&rng.vec(n, 20.0)).unwrap(),
                    2 => decoupling
                        .set_null_space_acceleration(&rng.vec(n, 5.0))
                        .unwrap(),
                    _ => {}
                }
                let mut data = model.create_data();
                let mut tau = vec![0.0; n];
                decoupling
                    .compute(
                        &model,
                        &mut data,
                        &q,
                        &qd,
                        &TaskCommand::new(&f_star).unwrap(),
                        &mut tau,
                    )
                    .unwrap();
                let mut sim = model.create_data();
                let qdd = forward_dynamics(&model, &mut sim, &q, &qd, &tau)
                    .unwrap()
                    .as_slice()
                    .to_vec();
                let xdd6 = operational_acceleration(&model, &q, &qd, &qdd, frame);
                let xdd: Vec<f64> = match selection {
                    TaskSelection::Pose => xdd6.as_slice().to_vec(),
                    _ => xdd6.as_slice()[..3].to_vec(),
                };
                let err = max_abs_diff(&xdd, &f_star);
                worst = worst.max(err);
                assert!(
                    err < 1e-8,
                    "{} {selection:?}: |ẍ − F*| = {err}",
                    model.name()
                );
            }
        }
    }
    println!("exact decoupling: max |ẍ − F*| = {worst:.2e}");
}

/// ẍ under decoupling with Λ̂, μ̂, p̂ from the PUMA scaled by `s`, at a fixed state.
fn perturbed_acceleration(s: f64, coriolis: bool) -> (Vec<f64>, Vec<f64>) {
    let model = puma();
    let frame = model.frame_id("flange").unwrap();
    let q = PUMA_Q;
    let qd = [0.8, -0.6, 1.0, 1.5, -1.2, 2.0];
    let f_star = [0.5, -1.0, 2.0, 3.0, -2.0, 1.0];
    let mut decoupling = DynamicDecoupling::new(&model, pose_task(&model))
        .unwrap()
        .with_estimate_model(&model, scaled(&model, s))
        .unwrap()
        .with_coriolis_compensation(coriolis);
    let mut data = model.create_data();
    let mut tau = vec![0.0; 6];
    decoupling
        .compute(
            &model,
            &mut data,
            &q,
            &qd,
            &TaskCommand::new(&f_star).unwrap(),
            &mut tau,
        )
        .unwrap();
    let mut sim = model.create_data();
    let qdd = forward_dynamics(&model, &mut sim, &q, &qd, &tau)
        .unwrap()
        .as_slice()
        .to_vec();
    let xdd = operational_acceleration(&model, &q, &qd, &qdd, frame);

    // Eq. 4.22-4.26: ẍ = Λ⁻¹(Λ̂F* + μ̂ + p̂ − μ − p) = G F* + η with the robot's Λ, μ, p.
    let mut plant = TaskDynamics::new(&model, pose_task(&model)).unwrap();
    let mut pdata = model.create_data();
    osc_core::dynamics::update_joint_space_model(&model, &mut pdata, &q, &qd).unwrap();
    plant.update(&model, &pdata).unwrap();
    let f = DVector::from_column_slice(decoupling.force());
    let predicted =
        plant.inertia_inverse() * (f - plant.coriolis_centrifugal_force() - plant.gravity_force());
    let gap = max_abs_diff(predicted.as_slice(), xdd.as_slice());
    assert!(gap < 1e-8, "eq. 4.22 vs ABA: {gap}");
    (xdd.as_slice().to_vec(), f_star.to_vec())
}

#[test]
fn perturbed_estimates_leave_an_error_that_grows_with_the_perturbation() {
    for coriolis in [true, false] {
        let (exact, f_star) = perturbed_acceleration(1.0, coriolis);
        let base = max_abs_diff(&exact, &f_star);
        if coriolis {
            assert!(base < 1e-9, "exact estimates: {base}");
        } else {
            // Without μ̂ the exact model leaves ẍ − F* = −Λ⁻¹μ ≠ 0 at q̇ ≠ 0.
            assert!(base > 1e-2, "μ̂ off: {base}");
        }
        let mut line = format!(
            "μ̂ {}: |ẍ − F*| at s = 1: {base:.3e};",
            if coriolis { "on " } else { "off" }
        );
        for side in [-1.0, 1.0] {
            let mut previous: f64 = 0.0;
            for size in [0.025, 0.05, 0.1] {
                let (xdd, _) = perturbed_acceleration(1.0 + side * size, coriolis);
                // The error caused by the perturbation alone (relative to the s = 1 run).
                let err = max_abs_diff(&xdd, &exact);
                line += &format!(" s = {:.3}: {err:.3e}", 1.0 + side * size);
                assert!(err > 1e-3, "s = {}: {err}", 1.0 + side * size);
                assert!(err > 1.5 * previous, "not growing: {err} after {previous}");
                // For the non-redundant PUMA, Λ̂ = J⁻ᵀÂJ⁻¹, μ̂ and p̂ are affine in s (Â is),
                // so the error is exactly proportional to |s − 1|: it doubles with the size.
                if previous > 0.0 {
                    assert!((err / previous - 2.0).abs() < 1e-6, "{err} / {previous}");
                }
                previous = err;
                if coriolis {
                    assert!(max_abs_diff(&xdd, &f_star) > 1e-3);
                }
            }
        }
        println!("{line}");
    }
}

// ---------------------------------------------------------------------------------------------
// §4.3.3 goal position
// ---------------------------------------------------------------------------------------------

#[test]
fn goal_position_moves_on_a_straight_line_at_v_max() {
    let model = puma();
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let start = frame_pose(&model, &mut data, &PUMA_Q, frame).unwrap();
    let x_goal = start.translation + Vector3::new(-0.2, 0.25, -0.2);
    let goal = PoseSetPoint::new(x_goal, start.rotation).unwrap();
    let v_max = 0.5;
    let decoupling = DynamicDecoupling::new(&model, pose_task(&model)).unwrap();
    let mut controller = GoalPositionController::new(
        decoupling,
        gains(100.0, 20.0),
        v_max,
        gains(100.0, 20.0),
        1.0,
    )
    .unwrap();
    let mut plant = Plant::new(model.clone(), &PUMA_Q);
    let mut tau = vec![0.0; 6];
    let direction = (x_goal - start.translation).normalize();
    let (mut max_deviation, mut peak_speed): (f64, f64) = (0.0, 0.0);
    let mut speeds = Vec::new();
    for _ in 0..2500 {
        controller
            .compute(&model, &mut data, &plant.q, &plant.qd, &goal, &mut tau)
            .unwrap();
        plant.step(&tau, None);
        let (p, _, v) = plant.frame_state(frame);
        let r = p - start.translation;
        max_deviation = max_deviation.max((r - r.dot(&direction) * direction).norm());
        let speed = v.fixed_rows::<3>(0).norm();
        peak_speed = peak_speed.max(speed);
        speeds.push(speed);
    }
    let (p, r, _) = plant.frame_state(frame);
    let cruise = speeds[400..600]
        .iter()
        .fold(f64::INFINITY, |a, &b| a.min(b));
    println!(
        "goal position: distance {:.3} m, max deviation from the line {max_deviation:.2e} m, \
         peak speed {peak_speed:.4} m/s (V_max {v_max}), min speed on 0.4-0.6 s {cruise:.4}, \
         final error {:.2e} m",
        (x_goal - start.translation).norm(),
        (p - x_goal).norm()
    );
    // Under exact decoupling the path is the straight line up to the zero-order hold of Γ over
    // each step, an O(dt) effect: 3.0e-5 m at dt = 1 ms, 7.5e-6 m at 0.25 ms.
    assert!(max_deviation < 1e-4, "deviation {max_deviation}");
    assert!(
        (peak_speed - v_max).abs() < 0.03 * v_max,
        "peak speed {peak_speed}"
    );
    assert!(
        (cruise - v_max).abs() < 0.03 * v_max,
        "cruise speed {cruise}"
    );
    assert!((p - x_goal).norm() < 1e-4);
    assert!(orientation_error(&r, &start.rotation).unwrap().norm() < 1e-4);
}

#[test]
fn orientation_goal_converges_about_a_fixed_axis() {
    let model = puma();
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let start = frame_pose(&model, &mut data, &PUMA_Q, frame).unwrap();
    let axis = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
    let angle = 60f64.to_radians();
    let r_goal = Rotation3::from_axis_angle(&axis, angle).into_inner() * start.rotation;
    let goal = PoseSetPoint::new(start.translation, r_goal).unwrap();
    let omega_max = 1.0;
    for kind in [
        OrientationErrorKind::DirectionCosines,
        OrientationErrorKind::EulerParameters,
        OrientationErrorKind::Exact,
    ] {
        let decoupling = DynamicDecoupling::new(&model, pose_task(&model)).unwrap();
        let mut controller = GoalPositionController::new(
            decoupling,
            gains(100.0, 20.0),
            0.5,
            gains(100.0, 20.0),
            omega_max,
        )
        .unwrap()
        .with_orientation_error(kind);
        let mut plant = Plant::new(model.clone(), &PUMA_Q);
        let mut tau = vec![0.0; 6];
        // The rotation still to go, log(R R_gᵀ), stays on the initial axis: the angular analogue
        // of the straight line (its distance from the axis, in rad).
        let (mut peak_rate, mut axis_drift): (f64, f64) = (0.0, 0.0);
        for _ in 0..3000 {
            controller
                .compute(&model, &mut data, &plant.q, &plant.qd, &goal, &mut tau)
                .unwrap();
            plant.step(&tau, None);
            let (_, r, v) = plant.frame_state(frame);
            peak_rate = peak_rate.max(v.fixed_rows::<3>(3).norm());
            let e = orientation_error(&r, &r_goal).unwrap();
            let a = axis.into_inner();
            axis_drift = axis_drift.max((e - e.dot(&a) * a).norm());
        }
        let (p, r, _) = plant.frame_state(frame);
        let final_error = orientation_error(&r, &r_goal).unwrap().norm();
        println!(
            "orientation goal ({kind:?}): final |δΦ| {final_error:.2e} rad, peak |ω| \
             {peak_rate:.4} rad/s (limit {omega_max}), max distance from the axis {axis_drift:.2e} \
             rad, position \
             drift {:.2e} m",
            (p - start.translation).norm()
        );
        assert!(final_error < 1e-4, "{kind:?}: {final_error}");
        assert!(
            (peak_rate - omega_max).abs() < 0.03 * omega_max,
            "{kind:?}: {peak_rate}"
        );
        // O(dt) from the zero-order hold, as for the straight line: 1.4e-4 rad at 1 ms,
        // 3.4e-5 rad at 0.25 ms.
        assert!(axis_drift < 5e-4, "{kind:?}: {axis_drift}");
        assert!((p - start.translation).norm() < 1e-5);
    }
}

// ---------------------------------------------------------------------------------------------
// §4.3.4 / §4.4.5 trajectory tracking
// ---------------------------------------------------------------------------------------------

/// Posture gains of the null-space acceleration q̈0 = −k(q − q0) − k_v q̇ (Γ0 = Â q̈0, §5.1.3).
const POSTURE_KP: f64 = 25.0;
const POSTURE_KV: f64 = 10.0;

fn posture_acceleration(q: &[f64], qd: &[f64], q0: &[f64]) -> Vec<f64> {
    (0..q.len())
        .map(|i| -POSTURE_KP * (q[i] - q0[i]) - POSTURE_KV * qd[i])
        .collect()
}

struct TrackingRun {
    rms_position: f64,
    rms_orientation: f64,
    max_position: f64,
    final_posture_error: f64,
    trajectory: Vec<Vec<f64>>,
}

/// The Panda flange tracks a circle (r = 0.1 m, 2 s period) with fixed orientation for 4 s,
/// posture in the null space. `refresh_every`: None for single-rate [`TrajectoryTracking`],
/// Some(k) for the two-rate controller refreshed every k steps.
fn run_panda_circle(
    kind: OrientationErrorKind,
    estimate_scale: f64,
    refresh_every: Option<usize>,
) -> TrackingRun {
    let model = panda();
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let start = frame_pose(&model, &mut data, &PANDA_READY, frame).unwrap();
    let circle = Circle::through(start.translation, start.rotation, 0.1, std::f64::consts::PI);
    let mut decoupling = DynamicDecoupling::new(&model, pose_task(&model)).unwrap();
    if estimate_scale != 1.0 {
        decoupling = decoupling
            .with_estimate_model(&model, scaled(&model, estimate_scale))
            .unwrap();
    }
    let (kp, kv) = (gains(400.0, 40.0), gains(400.0, 40.0));
    let mut single =
        TrajectoryTracking::new(decoupling.clone(), kp, kv).with_orientation_error(kind);
    let mut two_rate = TwoRateController::new(&model, decoupling, kp, kv)
        .unwrap()
        .with_orientation_error(kind);
    let mut plant = Plant::new(model.clone(), &PANDA_READY);
    let mut tau = vec![0.0; 7];
    let steps = 4000;
    let (mut sum_p, mut sum_r, mut max_p): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut trajectory = Vec::new();
    for k in 0..steps {
        let reference = circle.at(k as f64 * DT);
        let qdd0 = posture_acceleration(&plant.q, &plant.qd, &PANDA_READY);
        match refresh_every {
            None => {
                single
                    .decoupling_mut()
                    .set_null_space_acceleration(&qdd0)
                    .unwrap();
                single
                    .compute(&model, &mut data, &plant.q, &plant.qd, &reference, &mut tau)
                    .unwrap();
            }
            Some(every) => {
                if k % every == 0 {
                    two_rate
                        .refresh_coefficients(&model, &mut data, &plant.q)
                        .unwrap();
                }
                two_rate
                    .decoupling_mut()
                    .set_null_space_acceleration(&qdd0)
                    .unwrap();
                two_rate
                    .compute(&model, &mut data, &plant.q, &plant.qd, &reference, &mut tau)
                    .unwrap();
            }
        }
        plant.step(&tau, None);
        let reference = circle.at((k + 1) as f64 * DT);
        let (p, r, _) = plant.frame_state(frame);
        let ep = (p - reference.position).norm();
        let er = orientation_error(&r, &reference.orientation)
            .unwrap()
            .norm();
        sum_p += ep * ep;
        sum_r += er * er;
        max_p = max_p.max(ep);
        trajectory.push(plant.q.clone());
    }
    TrackingRun {
        rms_position: (sum_p / steps as f64).sqrt(),
        rms_orientation: (sum_r / steps as f64).sqrt(),
        max_position: max_p,
        final_posture_error: max_abs_diff(&plant.q, &PANDA_READY),
        trajectory,
    }
}

#[test]
fn panda_tracks_a_circle_with_posture_in_the_null_space() {
    let exact = run_panda_circle(OrientationErrorKind::EulerParameters, 1.0, None);
    let cosines = run_panda_circle(OrientationErrorKind::DirectionCosines, 1.0, None);
    let perturbed = run_panda_circle(OrientationErrorKind::EulerParameters, 1.1, None);
    let gap = exact
        .trajectory
        .iter()
        .zip(&cosines.trajectory)
        .map(|(a, b)| max_abs_diff(a, b))
        .fold(0.0, f64::max);
    for (name, run) in [
        ("exact, eq. 4.61", &exact),
        ("exact, eq. 4.60", &cosines),
        ("+10% masses", &perturbed),
    ] {
        println!(
            "Panda circle ({name}): RMS position {:.3e} m (max {:.3e}), RMS orientation {:.3e} \
             rad, posture |q − q0|∞ at the end {:.3}",
            run.rms_position, run.max_position, run.rms_orientation, run.final_posture_error
        );
    }
    println!("max |q_EP − q_DC| over the run: {gap:.2e} rad");
    // With exact estimates the residual error comes from the zero-order hold of Γ over the 1 ms
    // step (decoupling is exact only at the sampling instants): O(dt), ~1e-5 here.
    assert!(exact.rms_position < 5e-5, "{}", exact.rms_position);
    assert!(exact.rms_orientation < 2e-4, "{}", exact.rms_orientation);
    assert!(cosines.rms_position < 5e-5);
    // δΦ stays ~1e-5 rad, where eq. 4.60 and 4.61 differ by O(θ³): the runs coincide.
    assert!(gap < 1e-8, "Euler parameters vs direction cosines: {gap}");
    assert!(perturbed.rms_position < 5e-3, "{}", perturbed.rms_position);
    assert!(perturbed.rms_position > 10.0 * exact.rms_position);
    // The posture task keeps the internal motion bounded.
    assert!(
        exact.final_posture_error < 0.5,
        "{}",
        exact.final_posture_error
    );
}

// ---------------------------------------------------------------------------------------------
// §4.4.4 unified motion and force control
// ---------------------------------------------------------------------------------------------

struct ForceRun {
    settling_time: f64,
    mean_force: f64,
    force_spread: f64,
    rms_tangential: f64,
    rms_orientation: f64,
}

/// The PUMA flange (pointing down) pushes on a spring wall (k = 10⁴ N/m) with F_d = 10 N while
/// its origin tracks a circle (r = 5 cm, 2 s period) in the wall plane, for 3 s.
fn run_unified(damping: ForceDamping, force_gains: ForceGains, supply_rate: bool) -> ForceRun {
    let model = puma();
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let start = frame_pose(&model, &mut data, &PUMA_DOWN, frame).unwrap();
    let stiffness = 1e4;
    // The flange starts 0.5 mm inside the wall (5 N).
    let wall = Wall {
        frame,
        height: start.translation.z + 5e-4,
        stiffness,
    };
    let circle = Circle::through(
        start.translation,
        start.rotation,
        0.05,
        std::f64::consts::PI,
    );
    // Force control along z0, motion along x0, y0 and about every axis.
    let selection = TaskFrameSelection::with_common_frame(
        TaskFrameAttachment::Base,
        &Matrix3::identity(),
        [true, true, false],
        [true, true, true],
    )
    .unwrap();
    let decoupling = DynamicDecoupling::new(&model, pose_task(&model)).unwrap();
    let mut controller = UnifiedMotionForce::new(
        decoupling,
        selection,
        gains(400.0, 40.0),
        gains(400.0, 40.0),
        force_gains,
        ForceGains::zero(),
        damping,
    )
    .unwrap();
    let desired_force = Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0);
    let mut plant = Plant::new(model.clone(), &PUMA_DOWN);
    let mut tau = vec![0.0; 6];
    let steps = 3000;
    let mut forces = Vec::new();
    let (mut sum_t, mut sum_r) = (0.0, 0.0);
    for k in 0..steps {
        let sensed = wall.contact_force(&plant.model, &mut plant.data, &plant.q);
        let (_, _, v) = plant.frame_state(frame);
        // Exact Ḟ_s = −k ż while in contact.
        let rate = supply_rate.then(|| {
            let mut r = Vector6::zeros();
            if sensed[2] < 0.0 {
                r[2] = stiffness * v[2];
            }
            r
        });
        let reference = MotionForceReference {
            motion: circle.at(k as f64 * DT),
            desired_force,
        };
        // The wrench is sensed at the flange, the operational point.
        let (_, r_flange, _) = plant.frame_state(frame);
        let wrench = [wrench_at_frame(frame, &r_flange, &sensed, rate.as_ref())];
        let input = ControlInput::new(&plant.q, &plant.qd).with_wrenches(&wrench);
        controller
            .torque(&model, &mut data, &input, &reference, &mut tau)
            .unwrap();
        plant.step(&tau, Some(&wall));
        let (p, r, _) = plant.frame_state(frame);
        let reference = circle.at((k + 1) as f64 * DT);
        let e = p - reference.position;
        sum_t += e.x * e.x + e.y * e.y;
        sum_r += orientation_error(&r, &reference.orientation)
            .unwrap()
            .norm_squared();
        forces.push(-wall.contact_force(&plant.model, &mut plant.data, &plant.q)[2]);
    }
    // The last time the normal force was more than 3 % away from F_d.
    let settling = forces
        .iter()
        .rposition(|f| (f - 10.0).abs() > 0.3)
        .map_or(0.0, |k| (k + 1) as f64 * DT);
    let tail = &forces[steps - 500..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let spread = tail.iter().map(|f| (f - mean).abs()).fold(0.0, f64::max);
    ForceRun {
        settling_time: settling,
        mean_force: mean,
        force_spread: spread,
        rms_tangential: (sum_t / steps as f64).sqrt(),
        rms_orientation: (sum_r / steps as f64).sqrt(),
    }
}

#[test]
fn unified_control_regulates_the_contact_force_and_tracks_the_tangential_motion() {
    let k_s = 1e4;
    let omega_f: f64 = 30.0;
    let rate_gains = ForceGains::new(omega_f * omega_f / k_s, 2.0 * omega_f / k_s).unwrap();
    // k_vf of the velocity form = k_s × k_vf of the rate form: in contact (ḟ_s = k_s ż) the two
    // are the same closed loop, f̈ + 2ω_f ḟ + ω_f²(f − f_d) = 0, so the runs must agree.
    let velocity_gains = ForceGains::new(omega_f * omega_f / k_s, 2.0 * omega_f).unwrap();
    let runs = [
        (
            "Ḟ_s estimated",
            run_unified(
                ForceDamping::ForceRate { sample_period: DT },
                rate_gains,
                false,
            ),
        ),
        (
            "Ḟ_s supplied",
            run_unified(
                ForceDamping::ForceRate { sample_period: DT },
                rate_gains,
                true,
            ),
        ),
        (
            "velocity damping",
            run_unified(ForceDamping::Velocity, velocity_gains, false),
        ),
    ];
    for (name, run) in &runs {
        println!(
            "unified ({name}): within 3 % of F_d after {:.3} s; normal force over the last 0.5 s \
             {:.4} N ± {:.2e} (F_d = 10 N), RMS tangential error {:.3e} m, RMS orientation error \
             {:.3e} rad",
            run.settling_time,
            run.mean_force,
            run.force_spread,
            run.rms_tangential,
            run.rms_orientation
        );
        assert!(run.settling_time < 0.5, "{name}: {}", run.settling_time);
        assert!(
            (run.mean_force - 10.0).abs() < 0.2,
            "{name}: {}",
            run.mean_force
        );
        assert!(run.force_spread < 0.2, "{name}: {}", run.force_spread);
        assert!(run.rms_tangential < 1e-4, "{name}: {}", run.rms_tangential);
        assert!(
            run.rms_orientation < 1e-4,
            "{name}: {}",
            run.rms_orientation
        );
    }
}

// ---------------------------------------------------------------------------------------------
// §4.4.5 two-rate implementation
// ---------------------------------------------------------------------------------------------

#[test]
fn two_rate_refreshed_every_step_equals_single_rate() {
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    let mut worst: f64 = 0.0;
    for (model, q_ref) in [(puma(), PUMA_Q.to_vec()), (panda(), PANDA_READY.to_vec())] {
        let n = model.dof();
        let frame = model.frame_id("flange").unwrap();
        let mut data = model.create_data();
        let start = frame_pose(&model, &mut data, &q_ref, frame).unwrap();
        let circle = Circle::through(start.translation, start.rotation, 0.1, 2.0);
        let (kp, kv) = (gains(400.0, 40.0), gains(300.0, 35.0));
        let decoupling = DynamicDecoupling::new(&model, pose_task(&model))
            .unwrap()
            .with_estimate_model(&model, scaled(&model, 1.07))
            .unwrap();
        let mut single = TrajectoryTracking::new(decoupling.clone(), kp, kv);
        let mut direct = decoupling.clone();
        let mut two_rate = TwoRateController::new(&model, decoupling, kp, kv).unwrap();
        for trial in 0..6 {
            let q: Vec<f64> = q_ref
                .iter()
                .zip(rng.vec(n, 0.3))
                .map(|(a, b)| a + b)
                .collect();
            let qd = rng.vec(n, 1.5);
            let qdd0 = rng.vec(n, 3.0);
            let reference = circle.at(0.37 * trial as f64);
            let (mut t1, mut t2) = (vec![0.0; n], vec![0.0; n]);
            single
                .decoupling_mut()
                .set_null_space_acceleration(&qdd0)
                .unwrap();
            single
                .compute(&model, &mut data, &q, &qd, &reference, &mut t1)
                .unwrap();
            two_rate
                .refresh_coefficients(&model, &mut data, &q)
                .unwrap();
            two_rate
                .decoupling_mut()
                .set_null_space_acceleration(&qdd0)
                .unwrap();
            two_rate
                .compute(&model, &mut data, &q, &qd, &reference, &mut t2)
                .unwrap();
            let rel = max_abs_diff(&t1, &t2) / (1.0 + norm(&t1));
            worst = worst.max(rel);
            assert!(
                rel < 1e-9,
                "{}: tracking law, relative gap {rel}",
                model.name()
            );
            // With a given F*, against the single-rate DynamicDecoupling.
            let f_star = rng.vec(6, 3.0);
            direct.set_null_space_acceleration(&qdd0).unwrap();
            direct
                .compute(
                    &model,
                    &mut data,
                    &q,
                    &qd,
                    &TaskCommand::new(&f_star).unwrap(),
                    &mut t1,
                )
                .unwrap();
            two_rate
                .command_with_acceleration(
                    &model,
                    &mut data,
                    &ControlInput::new(&q, &qd),
                    &f_star,
                    &mut t2,
                )
                .unwrap();
            let rel = max_abs_diff(&t1, &t2) / (1.0 + norm(&t1));
            worst = worst.max(rel);
            assert!(rel < 1e-9, "{}: given F*, relative gap {rel}", model.name());
        }
    }
    println!("two-rate (refresh every step) vs single rate: max relative torque gap {worst:.2e}");
}

#[test]
fn two_rate_refreshed_every_ten_steps_still_tracks() {
    let single = run_panda_circle(OrientationErrorKind::EulerParameters, 1.0, None);
    let every_step = run_panda_circle(OrientationErrorKind::EulerParameters, 1.0, Some(1));
    let every_ten = run_panda_circle(OrientationErrorKind::EulerParameters, 1.0, Some(10));
    let gap = single
        .trajectory
        .iter()
        .zip(&every_step.trajectory)
        .map(|(a, b)| max_abs_diff(a, b))
        .fold(0.0, f64::max);
    println!(
        "Panda circle: single rate RMS {:.3e} m; two-rate every step RMS {:.3e} m (max |Δq| vs \
         single {gap:.1e}); every 10 steps RMS {:.3e} m (max {:.3e}), RMS orientation {:.3e} rad",
        single.rms_position,
        every_step.rms_position,
        every_ten.rms_position,
        every_ten.max_position,
        every_ten.rms_orientation
    );
    assert!(gap < 1e-9, "{gap}");
    assert!(every_ten.rms_position < 1e-3, "{}", every_ten.rms_position);
    assert!(
        every_ten.rms_orientation < 1e-2,
        "{}",
        every_ten.rms_orientation
    );
    // Stale coefficients cost accuracy: the test would not notice a refresh that did nothing.
    assert!(every_ten.rms_position > every_step.rms_position);
}

// ---------------------------------------------------------------------------------------------
// Arguments and allocation
// ---------------------------------------------------------------------------------------------

fn is_invalid<T>(r: Result<T, OscError>) -> bool {
    matches!(r, Err(OscError::InvalidArgument { .. }))
}

#[test]
fn bad_arguments_are_rejected() {
    let model = puma();
    let task = pose_task(&model);
    assert!(is_invalid(ServoGains::new(-1.0, 1.0)));
    assert!(is_invalid(ServoGains::new(1.0, -1.0)));
    assert!(matches!(
        ServoGains::new(f64::NAN, 1.0),
        Err(OscError::NonFinite { .. })
    ));
    assert!(is_invalid(ForceGains::new(-0.1, 0.0)));
    let decoupling = DynamicDecoupling::new(&model, task).unwrap();
    let g = gains(1.0, 1.0);
    assert!(is_invalid(GoalPositionController::new(
        decoupling.clone(),
        g,
        -0.5,
        g,
        1.0
    )));
    assert!(is_invalid(GoalPositionController::new(
        decoupling.clone(),
        g,
        0.5,
        g,
        -1.0
    )));
    let position = Task::new(&model, "flange", TaskSelection::Position).unwrap();
    let selection = TaskFrameSelection::free_motion();
    assert!(is_invalid(UnifiedMotionForce::new(
        DynamicDecoupling::new(&model, position).unwrap(),
        selection,
        g,
        g,
        ForceGains::zero(),
        ForceGains::zero(),
        ForceDamping::Velocity,
    )));
    assert!(is_invalid(UnifiedMotionForce::new(
        decoupling.clone(),
        selection,
        g,
        g,
        ForceGains::zero(),
        ForceGains::zero(),
        ForceDamping::ForceRate { sample_period: 0.0 },
    )));
    // An estimate model with other kinematics.
    assert!(is_invalid(
        decoupling.clone().with_estimate_model(&model, panda())
    ));
    assert!(is_invalid(
        decoupling
            .clone()
            .with_estimate_model(&model, load("puma560_corke.urdf"))
    ));
    // Torques before any update; the two-rate command before any refresh.
    let mut fresh = decoupling.clone();
    let mut tau = vec![0.0; 6];
    assert!(is_invalid(
        fresh.decoupled_torque(&[0.0; 6], None, &mut tau)
    ));
    let mut two_rate = TwoRateController::new(&model, decoupling.clone(), g, g).unwrap();
    let mut data = model.create_data();
    let reference = PoseReference::stationary(Vector3::zeros(), Matrix3::identity()).unwrap();
    assert!(is_invalid(two_rate.compute(
        &model, &mut data, &PUMA_Q, &[0.0; 6], &reference, &mut tau
    )));
    // Wrong sizes.
    let mut d = decoupling.clone();
    assert!(matches!(
        d.decoupled_torque(&[0.0; 3], None, &mut tau),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        TaskCommand::new(&[0.0; 7]),
        Err(OscError::DimensionMismatch { .. })
    ));
    let zero = TaskCommand::default();
    assert!(matches!(
        d.compute(&model, &mut data, &PUMA_Q, &[0.0; 5], &zero, &mut tau),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        d.compute(&model, &mut data, &PUMA_Q, &[0.0; 6], &zero, &mut tau[..5]),
        Err(OscError::DimensionMismatch { .. })
    ));
    // A sensed wrench at a frame the model does not have.
    let mut unified = UnifiedMotionForce::new(
        decoupling.clone(),
        selection,
        g,
        g,
        ForceGains::zero(),
        ForceGains::zero(),
        ForceDamping::Velocity,
    )
    .unwrap();
    let bogus = [wrench_at_frame(
        FrameId(999),
        &Matrix3::identity(),
        &Vector6::zeros(),
        None,
    )];
    let input = ControlInput::new(&PUMA_Q, &[0.0; 6]).with_wrenches(&bogus);
    let force_reference = MotionForceReference {
        motion: reference,
        desired_force: Vector6::zeros(),
    };
    assert!(matches!(
        unified.torque(&model, &mut data, &input, &force_reference, &mut tau),
        Err(OscError::IndexOutOfRange { .. })
    ));
}

#[test]
fn per_cycle_calls_do_not_allocate() {
    let model = panda();
    let n = model.dof();
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let q = PANDA_READY;
    let qd = [0.3, -0.2, 0.1, 0.4, -0.3, 0.2, 0.5];
    let start = frame_pose(&model, &mut data, &q, frame).unwrap();
    let reference = Circle::through(start.translation, start.rotation, 0.1, 2.0).at(0.5);
    let task = pose_task(&model);
    let decoupling = DynamicDecoupling::new(&model, task)
        .unwrap()
        .with_estimate_model(&model, scaled(&model, 1.05))
        .unwrap();
    let g = gains(100.0, 20.0);
    let mut tau = vec![0.0; n];
    let qdd0 = vec![0.1; n];

    let mut passive = PassiveController::new(&model, task, g, g).unwrap();
    let mut direct = decoupling.clone();
    let mut goal = GoalPositionController::new(decoupling.clone(), g, 0.5, g, 1.0).unwrap();
    let mut tracking = TrajectoryTracking::new(decoupling.clone(), g, g);
    let mut unified = UnifiedMotionForce::new(
        decoupling.clone(),
        TaskFrameSelection::with_common_frame(
            TaskFrameAttachment::EndEffector,
            &Matrix3::identity(),
            [true, true, false],
            [true, true, true],
        )
        .unwrap(),
        g,
        g,
        ForceGains::new(0.01, 0.001).unwrap(),
        ForceGains::zero(),
        ForceDamping::ForceRate { sample_period: DT },
    )
    .unwrap();
    let mut two_rate = TwoRateController::new(&model, decoupling, g, g).unwrap();
    two_rate
        .refresh_coefficients(&model, &mut data, &q)
        .unwrap();
    let force_reference = MotionForceReference {
        motion: reference,
        desired_force: Vector6::new(0.0, 0.0, -5.0, 0.0, 0.0, 0.0),
    };
    let sensed = [wrench_at_frame(
        frame,
        &start.rotation,
        &Vector6::new(0.0, 0.0, -4.0, 0.0, 0.0, 0.0),
        None,
    )];
    let force_input = ControlInput::new(&q, &qd).with_wrenches(&sensed);
    let goal_set_point = PoseSetPoint::new(reference.position, reference.orientation).unwrap();
    let command = TaskCommand::new(&[0.1; 6]).unwrap();
    let counts = [
        allocations_after_warm_up(|| {
            passive
                .compute(&model, &mut data, &q, &qd, &goal_set_point, &mut tau)
                .unwrap()
        }),
        allocations_after_warm_up(|| {
            direct.set_null_space_acceleration(&qdd0).unwrap();
            direct
                .compute(&model, &mut data, &q, &qd, &command, &mut tau)
                .unwrap()
        }),
        allocations_after_warm_up(|| {
            goal.compute(&model, &mut data, &q, &qd, &goal_set_point, &mut tau)
                .unwrap()
        }),
        allocations_after_warm_up(|| {
            tracking
                .compute(&model, &mut data, &q, &qd, &reference, &mut tau)
                .unwrap()
        }),
        allocations_after_warm_up(|| {
            unified
                .torque(&model, &mut data, &force_input, &force_reference, &mut tau)
                .unwrap()
        }),
        allocations_after_warm_up(|| {
            two_rate
                .compute(&model, &mut data, &q, &qd, &reference, &mut tau)
                .unwrap()
        }),
    ];
    assert_eq!(
        counts, [0; 6],
        "passive, decoupling, goal, tracking, unified, two-rate"
    );
}
