//! Tests of `osc_core::control`: independent-joint PID (§3.1.3) and computed torque (§3.3,
//! eq. 3.23).
//!
//! References: the articulated body algorithm (q̈ of the plant), the composite rigid body
//! algorithm with separate b and g (the literal Â Γ* + b̂ + ĝ), closed-form responses of a
//! 1-dof plant under PID and of the decoupled error dynamics ë + k_v ė + k_p e = 0, and closed
//! loops integrated by RK4 in this file.

mod support;

use approx::assert_relative_eq;
use nalgebra::{DVector, Matrix3, Vector3};
use osc_core::control::{ComputedTorque, JointPid, JointReference};
use osc_core::dynamics::{coriolis_centrifugal, forward_dynamics, gravity_torques, mass_matrix};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{ControlInput, Controller, Model, OscError};
use support::bodies::rod;
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::random_robot::{
    ALL_PARAMS, Joints, RobotSpec, Topology, random_joint_params, random_robot,
};
use support::rng::{SplitMix64, UniformSource};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// A random serial chain of n joints (`support::random_robot`): random joint kinds, general or
/// coordinate axes, placements, valid inertias and rotor inertias.
fn random_chain(rng: &mut SplitMix64, n: usize) -> Model {
    let spec = RobotSpec {
        topology: Topology::Chain,
        joints: Joints::Random,
        frames: false,
        armature: true,
    };
    random_robot(&random_joint_params(rng, n, ALL_PARAMS), spec).model
}

/// A 3-dof arm working against gravity (−z): base yaw about z, then shoulder and elbow about y
/// with 0.5 m and 0.4 m links along x.
fn arm_3dof() -> Model {
    let mut b = ModelBuilder::new("arm3");
    let yaw = b
        .add_joint(
            "yaw",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::z(),
            SpatialInertia::from_com(
                2.0,
                Vector3::zeros(),
                Matrix3::from_diagonal(&Vector3::new(0.02, 0.02, 0.01)),
            )
            .unwrap(),
        )
        .unwrap();
    let shoulder = b
        .add_joint(
            "shoulder",
            JointKind::Revolute,
            Some(yaw),
            Transform::from_translation(Vector3::new(0.0, 0.0, 0.3)),
            Vector3::y(),
            rod(0.5, 2.0),
        )
        .unwrap();
    b.add_joint(
        "elbow",
        JointKind::Revolute,
        Some(shoulder),
        Transform::from_translation(Vector3::new(0.5, 0.0, 0.0)),
        Vector3::y(),
        rod(0.4, 1.0),
    )
    .unwrap();
    b.build().unwrap()
}

// ---------------------------------------------------------------------------------------------
// Computed torque with exact estimates
// ---------------------------------------------------------------------------------------------

#[test]
fn exact_computed_torque_decouples_the_random_chain() {
    // With Â = A, b̂ = b, ĝ = g, the plant's forward dynamics under Γ is q̈ = Γ*.
    let mut rng = SplitMix64(31);
    let mut worst: f64 = 0.0;
    for trial in 0..20 {
        let n = 3 + trial % 5;
        let model = random_chain(&mut rng, n);
        let kp: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 100.0)).collect();
        let kv: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 20.0)).collect();
        let mut controller = ComputedTorque::new(&model, &kp, &kv).unwrap();
        let mut plant = model.create_data();
        let mut data = model.create_data();
        for _ in 0..5 {
            let q = rng.vector(n, 2.0);
            let qd = rng.vector(n, 2.0);
            let (q_d, qd_d, qdd_d) = (rng.vector(n, 2.0), rng.vector(n, 2.0), rng.vector(n, 2.0));
            let reference = JointReference::new(&q_d, &qd_d, &qdd_d).unwrap();
            let mut tau = vec![0.0; n];
            let input = ControlInput::new(&q, &qd);
            controller
                .torque(&model, &mut data, &input, &reference, &mut tau)
                .unwrap();
            // Γ* by hand.
            let command: Vec<f64> = (0..n)
                .map(|i| qdd_d[i] + kv[i] * (qd_d[i] - qd[i]) + kp[i] * (q_d[i] - q[i]))
                .collect();
            for (ours, expected) in controller.command().iter().zip(&command) {
                assert_relative_eq!(ours, expected, epsilon = 1e-12);
            }
            let qdd = forward_dynamics(&model, &mut plant, &q, &qd, &tau).unwrap();
            let scale = 1.0 + command.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                let err = (qdd[i] - command[i]).abs();
                worst = worst.max(err / scale);
                assert!(
                    err <= 1e-9 * scale,
                    "joint {i}: q̈ = {} vs Γ* = {}",
                    qdd[i],
                    command[i]
                );
            }
        }
    }
    eprintln!("worst |q̈ − Γ*| / (1 + |Γ*|) = {worst:e}");
}

#[test]
fn rnea_form_equals_the_literal_eq_3_23() {
    // Γ = RNEA(q, q̇, Γ*) versus Â Γ* + b̂ + ĝ, with Â from CRBA, b̂ from RNEA without gravity
    // and ĝ from the composite-COM gravity algorithm (three other algorithms), and versus
    // compute_explicit.
    let mut rng = SplitMix64(32);
    let mut worst: f64 = 0.0;
    for trial in 0..20 {
        let n = 2 + trial % 6;
        let model = random_chain(&mut rng, n);
        let kp: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 100.0)).collect();
        let kv: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 20.0)).collect();
        let mut controller = ComputedTorque::new(&model, &kp, &kv).unwrap();
        let mut data = model.create_data();
        let q = rng.vector(n, 2.0);
        let qd = rng.vector(n, 2.0);
        let (q_d, qd_d, qdd_d) = (rng.vector(n, 2.0), rng.vector(n, 2.0), rng.vector(n, 2.0));
        let reference = JointReference::new(&q_d, &qd_d, &qdd_d).unwrap();
        let mut tau_rnea = vec![0.0; n];
        let mut tau_explicit = vec![0.0; n];
        let input = ControlInput::new(&q, &qd);
        controller
            .torque(&model, &mut data, &input, &reference, &mut tau_rnea)
            .unwrap();
        let command = DVector::from_column_slice(controller.command());
        controller
            .torque_explicit(&model, &mut data, &input, &reference, &mut tau_explicit)
            .unwrap();

        let a = mass_matrix(&model, &mut data, &q).unwrap().clone();
        let b = coriolis_centrifugal(&model, &mut data, &q, &qd)
            .unwrap()
            .clone();
        let g = gravity_torques(&model, &mut data, &q).unwrap().clone();
        let literal = a * command + b + g;
        let scale = 1.0 + literal.amax();
        for i in 0..n {
            worst = worst.max((tau_rnea[i] - literal[i]).abs() / scale);
            assert_relative_eq!(tau_rnea[i], literal[i], epsilon = 1e-10 * scale);
            assert_relative_eq!(tau_explicit[i], tau_rnea[i], epsilon = 1e-10 * scale);
        }
    }
    eprintln!("worst |RNEA form − (Â Γ* + b̂ + ĝ)| / (1 + |Γ|) = {worst:e}");
}

#[test]
fn perturbed_estimates_break_the_decoupling() {
    // The estimates really come from the estimate model.
    let mut rng = SplitMix64(33);
    let n = 4;
    let plant_model = random_chain(&mut rng, n);
    let estimate = plant_model.map_inertias(|_, inertia| {
        let mut i = *inertia;
        i.mass *= 1.2;
        i.first_moment *= 1.2;
        i.inertia_origin *= 1.2;
        i
    });
    let mut controller = ComputedTorque::new(&plant_model, &[10.0; 4], &[5.0; 4])
        .unwrap()
        .with_estimate_model(&plant_model, estimate)
        .unwrap();
    let mut plant = plant_model.create_data();
    let mut data = plant_model.create_data();
    let q = rng.vector(n, 1.0);
    let qd = rng.vector(n, 1.0);
    let zeros = [0.0; 4];
    let ones = [1.0; 4];
    let reference = JointReference::new(&ones, &zeros, &zeros).unwrap();
    let mut tau = vec![0.0; n];
    controller
        .torque(
            &plant_model,
            &mut data,
            &ControlInput::new(&q, &qd),
            &reference,
            &mut tau,
        )
        .unwrap();
    let qdd = forward_dynamics(&plant_model, &mut plant, &q, &qd, &tau).unwrap();
    let mismatch = (0..n)
        .map(|i| (qdd[i] - controller.command()[i]).abs())
        .fold(0.0_f64, f64::max);
    assert!(mismatch > 1e-2, "mismatch {mismatch}");
}

#[test]
fn gains_and_inputs_are_validated() {
    let model = arm_3dof();
    assert!(matches!(
        ComputedTorque::new(&model, &[1.0, -1.0, 1.0], &[1.0; 3]),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        ComputedTorque::new(&model, &[1.0; 3], &[1.0, 1.0]),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        ComputedTorque::new(&model, &[1.0; 3], &[f64::NAN; 3]),
        Err(OscError::NonFinite { .. })
    ));
    let c = ComputedTorque::new(&model, &[1.0; 3], &[1.0; 3]).unwrap();
    assert!(matches!(
        c.clone()
            .with_integral(&[1.0, 1.0, -0.1], &[f64::INFINITY; 3], 1e-3),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        c.clone().with_integral(&[1.0; 3], &[f64::INFINITY; 3], 0.0),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        c.clone().with_integral(&[1.0; 3], &[-1.0; 3], 1e-3),
        Err(OscError::InvalidArgument { .. })
    ));
    let mut c = c;
    let mut tau = [0.0; 3];
    assert!(matches!(
        JointReference::new(&[0.0; 3], &[0.0; 3], &[0.0; 2]),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut data = model.create_data();
    let (zero, two) = ([0.0; 3], JointReference::zeros(2));
    assert!(matches!(
        c.torque(
            &model,
            &mut data,
            &ControlInput::new(&zero, &zero),
            &two,
            &mut tau
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut pid3 = JointPid::new(&[1.0; 3], &[0.0; 3], &[1.0; 3]).unwrap();
    assert!(
        matches!(
            pid3.torque(
                &model,
                &mut data,
                &ControlInput::new(&zero, &zero),
                &JointReference::zeros(3),
                &mut tau
            ),
            Err(OscError::InvalidArgument { argument: "dt", .. })
        ),
        "the PID needs a sample period as a Controller"
    );

    assert!(matches!(
        JointPid::new(&[1.0], &[-1.0], &[0.0]),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        JointPid::new(&[1.0, 2.0], &[1.0], &[0.0, 0.0]),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut pid = JointPid::new(&[1.0], &[1.0], &[1.0]).unwrap();
    let mut out = [0.0];
    assert!(matches!(
        pid.tick(&[0.0], &[0.0], &[1.0], &[0.0], -1e-3, &mut out),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        pid.tick(&[f64::NAN], &[0.0], &[1.0], &[0.0], 1e-3, &mut out),
        Err(OscError::NonFinite { .. })
    ));
    assert_eq!(
        pid.integral(),
        &[0.0],
        "a failed call leaves the integrator untouched"
    );
    assert!(matches!(
        pid.set_gains(&[1.0], &[1.0], &[-2.0]),
        Err(OscError::InvalidArgument { .. })
    ));
    assert_eq!(pid.kv(), &[1.0]);
}

// ---------------------------------------------------------------------------------------------
// PID on a 1-dof plant
// ---------------------------------------------------------------------------------------------

/// A unit mass q̈ = Γ − d (a constant load d, e.g. gravity on a vertical slide) under PID, from
/// rest at q = 0 towards q_d = 1. The controller runs every `dt` (zero-order hold); the plant
/// is integrated exactly over each step (constant acceleration). Returns (t, e) samples every
/// `sample` seconds and the controller.
fn simulate_unit_mass(
    mut pid: JointPid,
    load: f64,
    dt: f64,
    duration: f64,
    sample: f64,
) -> (Vec<(f64, f64)>, JointPid) {
    let (mut q, mut qd) = (0.0_f64, 0.0_f64);
    let steps = (duration / dt).round() as usize;
    let every = (sample / dt).round() as usize;
    let mut samples = vec![(0.0, 1.0)];
    let mut tau = [0.0];
    for k in 1..=steps {
        pid.tick(&[q], &[qd], &[1.0], &[0.0], dt, &mut tau).unwrap();
        let a = tau[0] - load;
        q += qd * dt + 0.5 * a * dt * dt;
        qd += a * dt;
        if k % every == 0 {
            samples.push((k as f64 * dt, 1.0 - q));
        }
    }
    (samples, pid)
}

#[test]
fn pid_rejects_a_constant_load_with_the_closed_form_response() {
    // Gains placing the three closed-loop poles at −a: k_d = 3a, k_p = 3a², k_i = a³. The error
    // e = q_d − q obeys e⃛ + k_d ë + k_p ė + k_i e = 0 with e(0) = 1, ė(0) = 0,
    // ë(0) = d − k_p, whose solution is e(t) = (1 + a t + (d/2 − a²) t²) e^(−a t).
    let (a, d) = (2.0_f64, 3.0_f64);
    let pid = JointPid::new(&[3.0 * a * a], &[a * a * a], &[3.0 * a]).unwrap();
    let (samples, pid) = simulate_unit_mass(pid, d, 1e-5, 8.0, 0.25);
    let mut worst: f64 = 0.0;
    for &(t, e) in &samples {
        let expected = (1.0 + a * t + (d / 2.0 - a * a) * t * t) * (-a * t).exp();
        worst = worst.max((e - expected).abs());
        assert!(
            (e - expected).abs() < 1e-4,
            "t = {t}: e = {e}, closed form {expected}"
        );
    }
    // The integrator holds the load: k_i z → d.
    assert_relative_eq!(pid.ki()[0] * pid.integral()[0], d, epsilon = 1e-3);
    eprintln!("PID closed-form response: worst |e − e_exact| = {worst:e}");
}

#[test]
fn integrator_clamp_bounds_the_integral_action() {
    // Constant error e = 1 (q held at 0, q_d = 1), pure integral control k_i = 2, clamp 0.5 on
    // the integral torque: Γ_k = k_i z_k with z_k = min(k dt, 0.5 / k_i).
    let dt = 0.01;
    let mut pid = JointPid::new(&[0.0], &[2.0], &[0.0])
        .unwrap()
        .with_integral_limit(&[0.5])
        .unwrap();
    let mut free = JointPid::new(&[0.0], &[2.0], &[0.0]).unwrap();
    let mut tau = [0.0];
    let mut tau_free = [0.0];
    for k in 1..=100 {
        pid.tick(&[0.0], &[0.0], &[1.0], &[0.0], dt, &mut tau)
            .unwrap();
        free.tick(&[0.0], &[0.0], &[1.0], &[0.0], dt, &mut tau_free)
            .unwrap();
        let z = (k as f64 * dt).min(0.25);
        assert_relative_eq!(pid.integral()[0], z, epsilon = 1e-12);
        assert_relative_eq!(tau[0], 2.0 * z, epsilon = 1e-12);
        assert_relative_eq!(tau_free[0], 2.0 * k as f64 * dt, epsilon = 1e-12);
    }
    // The error reverses: the clamped integrator unwinds at once from its bound, the free one
    // keeps pushing the wrong way until it has unwound its excess of 0.75.
    for k in 1..=10 {
        pid.tick(&[0.0], &[0.0], &[-1.0], &[0.0], dt, &mut tau)
            .unwrap();
        free.tick(&[0.0], &[0.0], &[-1.0], &[0.0], dt, &mut tau_free)
            .unwrap();
        assert_relative_eq!(tau[0], 2.0 * (0.25 - k as f64 * dt), epsilon = 1e-12);
        assert_relative_eq!(tau_free[0], 2.0 * (1.0 - k as f64 * dt), epsilon = 1e-12);
    }
    pid.reset();
    assert_eq!(pid.integral(), &[0.0]);
}

#[test]
fn integrator_clamp_leaves_the_predicted_steady_state_error() {
    // The load d = 3 exceeds the integral clamp L = 1: at rest k_p e_ss + L = d, so
    // e_ss = (d − L) / k_p, and the integrator sits on its bound z = L / k_i.
    let (a, d, limit) = (2.0_f64, 3.0_f64, 1.0_f64);
    let pid = JointPid::new(&[3.0 * a * a], &[a * a * a], &[3.0 * a])
        .unwrap()
        .with_integral_limit(&[limit])
        .unwrap();
    let (samples, pid) = simulate_unit_mass(pid, d, 1e-4, 20.0, 1.0);
    let e_final = samples.last().unwrap().1;
    assert_relative_eq!(e_final, (d - limit) / (3.0 * a * a), epsilon = 1e-6);
    assert_relative_eq!(pid.integral()[0], limit / (a * a * a), epsilon = 1e-12);
}

#[test]
fn output_saturation_freezes_the_integrator() {
    let dt = 0.01;
    let mut pid = JointPid::new(&[1.0], &[1.0], &[0.0])
        .unwrap()
        .with_output_limit(&[0.5])
        .unwrap();
    let mut tau = [0.0];
    // e = 1: Γ = 1 + z > 0.5, saturated, and e pushes further into the saturation: z frozen.
    for _ in 0..50 {
        pid.tick(&[0.0], &[0.0], &[1.0], &[0.0], dt, &mut tau)
            .unwrap();
        assert_eq!(tau[0], 0.5);
        assert_eq!(pid.integral()[0], 0.0);
    }
    // e = 0.1: unsaturated, the integrator runs: z_k = 0.1 k dt, Γ = 0.1 + z.
    for k in 1..=20 {
        pid.tick(&[0.0], &[0.0], &[0.1], &[0.0], dt, &mut tau)
            .unwrap();
        let z = 0.1 * k as f64 * dt;
        assert_relative_eq!(pid.integral()[0], z, epsilon = 1e-12);
        assert_relative_eq!(tau[0], 0.1 + z, epsilon = 1e-12);
    }
}

// ---------------------------------------------------------------------------------------------
// Closed loops on the 3-dof arm (RK4 with the articulated body algorithm)
// ---------------------------------------------------------------------------------------------

/// A torque law Γ(q, q̇) written into its third argument.
type TorqueLaw<'a> = dyn FnMut(&[f64], &[f64], &mut [f64]) + 'a;

/// One RK4 step of q̈ = ABA(q, q̇, Γ(q, q̇)) for a torque law `torque` evaluated at every stage.
fn rk4_step(
    model: &Model,
    data: &mut osc_core::Data,
    q: &mut [f64],
    qd: &mut [f64],
    h: f64,
    torque: &mut TorqueLaw<'_>,
) {
    let n = q.len();
    let mut tau = vec![0.0; n];
    let mut derivative = |q: &[f64], qd: &[f64], data: &mut osc_core::Data| -> Vec<f64> {
        torque(q, qd, &mut tau);
        forward_dynamics(model, data, q, qd, &tau)
            .unwrap()
            .as_slice()
            .to_vec()
    };
    let add = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + s * b).collect()
    };
    let k1v = qd.to_vec();
    let k1a = derivative(q, qd, data);
    let (q2, qd2) = (add(q, &k1v, h / 2.0), add(qd, &k1a, h / 2.0));
    let k2v = qd2.clone();
    let k2a = derivative(&q2, &qd2, data);
    let (q3, qd3) = (add(q, &k2v, h / 2.0), add(qd, &k2a, h / 2.0));
    let k3v = qd3.clone();
    let k3a = derivative(&q3, &qd3, data);
    let (q4, qd4) = (add(q, &k3v, h), add(qd, &k3a, h));
    let k4v = qd4.clone();
    let k4a = derivative(&q4, &qd4, data);
    for i in 0..n {
        q[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        qd[i] += h / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
    }
}

#[test]
fn computed_torque_closed_loop_follows_the_decoupled_error_dynamics() {
    // Exact model, critically damped gains k_p = ω², k_v = 2ω, regulation from rest: every
    // joint error follows e(t) = e0 (1 + ω t) e^(−ω t), whatever the coupling and gravity.
    let model = arm_3dof();
    let omega = 4.0;
    let mut controller = ComputedTorque::critically_damped(&model, &[omega; 3]).unwrap();
    assert_eq!(controller.kp(), &[16.0; 3]);
    assert_eq!(controller.kv(), &[8.0; 3]);
    let mut data = model.create_data();
    let mut controller_data = model.create_data();
    let q0 = [0.2, -0.4, 1.2];
    let goal = [1.0, 0.5, -0.3];
    let (mut q, mut qd) = (q0.to_vec(), vec![0.0; 3]);
    let reference = JointReference::set_point(&goal).unwrap();
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for step in 1..=4000 {
        rk4_step(&model, &mut data, &mut q, &mut qd, h, &mut |q, qd, tau| {
            let input = ControlInput::new(q, qd);
            controller
                .torque(&model, &mut controller_data, &input, &reference, tau)
                .unwrap();
        });
        let t = step as f64 * h;
        for i in 0..3 {
            let e0 = goal[i] - q0[i];
            let expected = goal[i] - e0 * (1.0 + omega * t) * (-omega * t).exp();
            worst = worst.max((q[i] - expected).abs());
        }
    }
    assert!(
        worst < 1e-9,
        "worst deviation from the closed form {worst:e}"
    );
    for i in 0..3 {
        assert!(
            (q[i] - goal[i]).abs() < 1e-5,
            "joint {i}: {} vs {}",
            q[i],
            goal[i]
        );
    }
    eprintln!("computed torque vs closed-form error dynamics: worst {worst:e} rad");
}

#[test]
fn computed_torque_with_wrong_estimates_needs_the_integral_term() {
    // Â, b̂, ĝ from a model 30 % heavier than the plant, control at 1 kHz (zero-order hold).
    // Without the integral term gravity leaves a steady-state error (Kp e = Â⁻¹(g − ĝ) at rest);
    // with it (poles of the nominal loop at −a: k_v = 3a, k_p = 3a², k_i = a³) the arm reaches
    // the goal.
    let plant = arm_3dof();
    let estimate = plant.map_inertias(|_, inertia| {
        let mut i = *inertia;
        i.mass *= 1.3;
        i.first_moment *= 1.3;
        i.inertia_origin *= 1.3;
        i
    });
    let a = 4.0;
    let dt = 1e-3;
    let goal = [0.5, 0.6, -0.8];
    let reference = JointReference::set_point(&goal).unwrap();
    let run = |mut controller: ComputedTorque| -> Vec<f64> {
        let mut data = plant.create_data();
        let mut controller_data = plant.create_data();
        let (mut q, mut qd) = (vec![0.0, 0.2, 0.3], vec![0.0; 3]);
        let mut tau = vec![0.0; 3];
        for _ in 0..10_000 {
            let input = ControlInput::new(&q, &qd);
            controller
                .torque(&plant, &mut controller_data, &input, &reference, &mut tau)
                .unwrap();
            let held = tau.clone();
            rk4_step(&plant, &mut data, &mut q, &mut qd, dt, &mut |_, _, out| {
                out.copy_from_slice(&held)
            });
        }
        (0..3).map(|i| goal[i] - q[i]).collect()
    };
    let kv = [3.0 * a; 3];
    let kp = [3.0 * a * a; 3];
    let ki = [a * a * a; 3];
    let with_estimate = |c: ComputedTorque| c.with_estimate_model(&plant, estimate.clone());
    let without = run(with_estimate(ComputedTorque::new(&plant, &kp, &kv).unwrap()).unwrap());
    let with = run(with_estimate(
        ComputedTorque::new(&plant, &kp, &kv)
            .unwrap()
            .with_integral(&ki, &[f64::INFINITY; 3], dt)
            .unwrap(),
    )
    .unwrap());
    let norm = |e: &[f64]| e.iter().map(|v| v * v).sum::<f64>().sqrt();
    eprintln!(
        "steady-state error without / with integral: {:e} / {:e}",
        norm(&without),
        norm(&with)
    );
    assert!(norm(&without) > 1e-3, "the wrong ĝ must show: {without:?}");
    assert!(
        norm(&with) < 1e-6,
        "the integral term must remove it: {with:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// No allocation in the per-cycle calls
// ---------------------------------------------------------------------------------------------

#[test]
fn controllers_do_not_allocate() {
    assert_eq!(
        allocations_after_warm_up(|| drop(std::hint::black_box(vec![1u8; 8]))),
        1
    );
    let mut rng = SplitMix64(34);
    let model = random_chain(&mut rng, 7);
    let mut controller = ComputedTorque::new(&model, &[10.0; 7], &[5.0; 7])
        .unwrap()
        .with_integral(&[1.0; 7], &[2.0; 7], 1e-3)
        .unwrap();
    let mut data = model.create_data();
    let (q, qd) = (rng.vector(7, 1.0), rng.vector(7, 1.0));
    let (q_d, qd_d, qdd_d) = (rng.vector(7, 1.0), rng.vector(7, 1.0), rng.vector(7, 1.0));
    let reference = JointReference::new(&q_d, &qd_d, &qdd_d).unwrap();
    let mut tau = vec![0.0; 7];
    let input = ControlInput::new(&q, &qd);
    assert_eq!(
        allocations_after_warm_up(|| controller
            .torque(&model, &mut data, &input, &reference, &mut tau)
            .unwrap()),
        0
    );
    assert_eq!(
        allocations_after_warm_up(|| controller
            .torque_explicit(&model, &mut data, &input, &reference, &mut tau)
            .unwrap()),
        0
    );
    let mut pid = JointPid::new(&[10.0; 7], &[1.0; 7], &[2.0; 7])
        .unwrap()
        .with_integral_limit(&[1.0; 7])
        .unwrap()
        .with_output_limit(&[50.0; 7])
        .unwrap();
    assert_eq!(
        allocations_after_warm_up(|| pid.tick(&q, &qd, &q_d, &qd_d, 1e-3, &mut tau).unwrap()),
        0
    );
    let mut pid = pid.with_sample_period(1e-3).unwrap();
    assert_eq!(
        allocations_after_warm_up(|| pid
            .torque(&model, &mut data, &input, &reference, &mut tau)
            .unwrap()),
        0
    );
}

#[test]
fn pid_as_a_controller_equals_its_tick() {
    // The Controller implementation is the tick with the configured sample period, q̈_d unused.
    let model = arm_3dof();
    let mut data = model.create_data();
    let make = || {
        JointPid::new(&[30.0, 20.0, 10.0], &[5.0; 3], &[4.0; 3])
            .unwrap()
            .with_integral_limit(&[2.0; 3])
            .unwrap()
    };
    let (mut a, mut b) = (make().with_sample_period(2e-3).unwrap(), make());
    let reference = JointReference::new(&[0.3, -0.2, 0.1], &[0.1; 3], &[7.0; 3]).unwrap();
    let (mut ta, mut tb) = ([0.0; 3], [0.0; 3]);
    for k in 0..50 {
        let q = [0.01 * k as f64, -0.02, 0.03];
        let qd = [0.1, 0.0, -0.1];
        a.torque(
            &model,
            &mut data,
            &ControlInput::new(&q, &qd),
            &reference,
            &mut ta,
        )
        .unwrap();
        b.tick(&q, &qd, &[0.3, -0.2, 0.1], &[0.1; 3], 2e-3, &mut tb)
            .unwrap();
        assert_eq!(ta, tb);
    }
    assert_eq!(a.integral(), b.integral());
}
