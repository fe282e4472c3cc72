//! The joint-space model left in `Data` by `update_joint_space_model` survives every call that
//! is documented not to write it.
//!
//! A clean run computes the joint-space model at (q, q̇) and, from it, the task models of three
//! tasks (`TaskDynamics::update`: J, J̇q̇, Λ⁻¹, Λ, A⁻¹Jᵀ, J̄, μ, p), a two-level task hierarchy,
//! a posture torque and a null-space torque. A second run computes the same joint-space model,
//! then calls every other kinematics and dynamics function of the public API — the dynamics at
//! *other* states (q₂, q̇₂, q̈₂, Γ₂), the kinematics at the same q (they write the kinematic
//! state, which is the caller's to keep: see `Data`) — and then the same consumers. Every
//! result must be bit-for-bit identical to the clean run.

mod support;

use nalgebra::{DMatrix, Matrix6xX, Vector3, Vector6};
use osc_core::Model;
use osc_core::dynamics::christoffel::{
    ChristoffelWorkspace, centrifugal_coefficients, christoffel_symbols,
    coriolis_centrifugal_coefficients, coriolis_coefficients, coriolis_matrix,
};
use osc_core::dynamics::{
    MassMatrixDerivativeWorkspace, coriolis_centrifugal, forward_dynamics, gravity_torques,
    inverse_dynamics, kinetic_energy, kinetic_energy_gradient,
    kinetic_energy_gradient_from_kinematics, ltdl_solve, ltdl_solve_columns,
    mass_matrix_derivatives, mass_matrix_from_com_jacobians, mass_matrix_product,
    mass_matrix_time_derivative, nonlinear_effects, potential_energy, update_joint_space_model,
};
use osc_core::kinematics::{
    com_jacobians, frame_jacobian, frame_jacobian_dot_qdot, frame_jacobian_from_kinematics,
    frame_jacobian_hessian, frame_pose, point_jacobian, point_jacobian_derivatives,
};
use osc_core::operational::christoffel_force::{
    ChristoffelForceWorkspace, coriolis_centrifugal_force_coefficients,
};
use osc_core::operational::{Task, TaskDynamics, TaskSelection, recursive_inverse_inertia};
use osc_core::redundancy::{PosturePotential, TaskHierarchy, null_space_torque, posture_torque};
use support::model_files::load_model_file;

/// Everything the consumers of the joint-space model computed, as owned numbers.
#[derive(Debug, PartialEq)]
struct Consumers {
    /// Per task: J, J̇q̇, Λ⁻¹, Λ, A⁻¹Jᵀ, J̄, μ, p (flattened in that order).
    tasks: Vec<Vec<f64>>,
    hierarchy_torque: Vec<f64>,
    posture_torque: Vec<f64>,
    null_space_torque: Vec<f64>,
    /// A⁻¹ x and A x through the factor.
    solve: Vec<f64>,
    product: Vec<f64>,
}

struct Case {
    model: Model,
    tasks: Vec<Task>,
    q: Vec<f64>,
    qd: Vec<f64>,
    /// Another state, for the calls in between.
    q2: Vec<f64>,
    qd2: Vec<f64>,
    qdd2: Vec<f64>,
    tau2: Vec<f64>,
}

fn state(n: usize, offset: f64, step: f64) -> Vec<f64> {
    (0..n).map(|i| offset + step * i as f64).collect()
}

fn case(file: &str, frames: &[&str]) -> Case {
    let model = load_model_file(file);
    let n = model.dof();
    let direction = Vector6::new(0.0, 0.6, 0.0, 0.8, 0.0, 0.0);
    let tasks = vec![
        Task::new(&model, frames[0], TaskSelection::Pose).unwrap(),
        Task::new(&model, frames[1], TaskSelection::Position).unwrap(),
        Task::new(
            &model,
            frames[0],
            TaskSelection::directions(&[direction]).unwrap(),
        )
        .unwrap(),
    ];
    Case {
        q: state(n, 0.3, 0.17),
        qd: state(n, 0.5, -0.21),
        q2: state(n, -0.8, 0.31),
        qd2: state(n, -1.1, 0.37),
        qdd2: state(n, 2.0, -0.45),
        tau2: state(n, 3.0, -1.3),
        model,
        tasks,
    }
}

/// The consumers of the joint-space model in `data`.
fn consumers(case: &Case, data: &mut osc_core::Data) -> Consumers {
    let model = &case.model;
    let n = model.dof();
    let mut tasks = Vec::new();
    for task in &case.tasks {
        let mut td = TaskDynamics::new(model, *task).unwrap();
        td.update(model, data).unwrap();
        let mut v: Vec<f64> = td.jacobian().iter().copied().collect();
        v.extend(td.bias_acceleration().iter());
        v.extend(td.inertia_inverse().iter());
        v.extend(td.inertia().iter());
        v.extend(td.mass_inverse_jacobian_transpose().iter());
        v.extend(td.dynamically_consistent_inverse().iter());
        v.extend(td.coriolis_centrifugal_force().iter());
        v.extend(td.gravity_force().iter());
        tasks.push(v);
    }
    let mut hierarchy = TaskHierarchy::new(model, &case.tasks[..2]).unwrap();
    let f1 = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];
    let f2 = [0.7, -0.8, 0.9];
    let gamma0 = state(n, 0.2, 0.1);
    let mut hierarchy_torque = vec![0.0; n];
    hierarchy
        .torque_from_joint_space_model(
            model,
            data,
            &[&f1, &f2],
            Some(&gamma0),
            &mut hierarchy_torque,
        )
        .unwrap();
    let mut posture = vec![0.0; n];
    posture_torque(model, data, &state(n, -0.4, 0.2), &mut posture).unwrap();
    let potential = PosturePotential::uniform(&vec![0.1; n], 4.0).unwrap();
    let mut null_space = vec![0.0; n];
    null_space_torque(
        model,
        data,
        &potential,
        2.0,
        &case.q,
        &case.qd,
        &mut null_space,
    )
    .unwrap();
    let mut solve = state(n, 1.0, 0.5);
    ltdl_solve(model, data, &mut solve).unwrap();
    let mut product = vec![0.0; n];
    mass_matrix_product(model, data, &state(n, 1.0, 0.5), &mut product).unwrap();
    Consumers {
        tasks,
        hierarchy_torque,
        posture_torque: posture,
        null_space_torque: null_space,
        solve,
        product,
    }
}

/// Every function documented to leave the joint-space model alone: the dynamics at the other
/// state, the kinematics at the model's own q.
fn interleave(case: &Case, data: &mut osc_core::Data) {
    let model = &case.model;
    let n = model.dof();
    let (q, q2, qd2) = (&case.q, &case.q2, &case.qd2);
    let frame = case.tasks[0].frame;
    let body = model.frames()[frame.0].body;

    // Dynamics at (q₂, q̇₂, q̈₂, Γ₂).
    inverse_dynamics(model, data, q2, qd2, &case.qdd2).unwrap();
    coriolis_centrifugal(model, data, q2, qd2).unwrap();
    nonlinear_effects(model, data, q2, qd2).unwrap();
    gravity_torques(model, data, q2).unwrap();
    kinetic_energy_gradient(model, data, q2, qd2).unwrap();
    kinetic_energy_gradient_from_kinematics(model, data, qd2).unwrap();
    forward_dynamics(model, data, q2, qd2, &case.tau2).unwrap();
    kinetic_energy(model, data, q2, qd2).unwrap();
    potential_energy(model, data, q2).unwrap();
    let mut a_sum = DMatrix::zeros(n, n);
    mass_matrix_from_com_jacobians(model, data, q2, &mut a_sum).unwrap();
    let mut derivatives = MassMatrixDerivativeWorkspace::new(model);
    let mut da = vec![DMatrix::zeros(n, n); n];
    mass_matrix_derivatives(model, data, &mut derivatives, q2, &mut da).unwrap();
    let mut a_dot = DMatrix::zeros(n, n);
    mass_matrix_time_derivative(model, data, &mut derivatives, q2, qd2, &mut a_dot).unwrap();
    let mut christoffel = ChristoffelWorkspace::new(model);
    christoffel_symbols(model, data, &mut christoffel, q2).unwrap();
    let mut b = DMatrix::zeros(n, osc_core::dynamics::christoffel::coriolis_pair_count(n));
    coriolis_coefficients(model, data, &mut christoffel, q2, &mut b).unwrap();
    let mut c = DMatrix::zeros(n, n);
    centrifugal_coefficients(model, data, &mut christoffel, q2, &mut c).unwrap();
    coriolis_matrix(model, data, &mut christoffel, q2, qd2, &mut c).unwrap();
    let mut full = DMatrix::zeros(n, n * (n + 1) / 2);
    coriolis_centrifugal_coefficients(model, data, &mut christoffel, q2, &mut full).unwrap();
    recursive_inverse_inertia(model, data, q2, frame).unwrap();

    // Kinematics at the model's q (other velocities), and the read-only factor operations.
    frame_pose(model, data, q, frame).unwrap();
    frame_jacobian(model, data, q, frame).unwrap();
    frame_jacobian_from_kinematics(model, data, frame);
    point_jacobian(model, data, q, body, &Vector3::new(0.1, -0.2, 0.3)).unwrap();
    com_jacobians(model, data, q, n - 1).unwrap();
    frame_jacobian_dot_qdot(model, data, q, qd2, frame).unwrap();
    let mut dj = vec![Matrix6xX::zeros(n); n];
    point_jacobian_derivatives(model, data, q, n - 1, &Vector3::new(0.0, 0.1, 0.0), &mut dj)
        .unwrap();
    let mut hessian = Matrix6xX::zeros(n * (n + 1) / 2);
    frame_jacobian_hessian(model, data, q, frame, &mut dj, &mut hessian).unwrap();
    let mut rhs = state(n, 0.1, 0.2);
    ltdl_solve(model, data, &mut rhs).unwrap();
    let mut block = DMatrix::from_element(n, 6, 0.5);
    ltdl_solve_columns(model, data, &mut block).unwrap();
    let mut td = TaskDynamics::new(model, case.tasks[0]).unwrap();
    td.update(model, data).unwrap();
    let mut ws = ChristoffelForceWorkspace::new(model);
    let mut coefficients = DMatrix::zeros(td.dim(), n * (n + 1) / 2);
    coriolis_centrifugal_force_coefficients(model, data, &mut ws, &td, q, &mut coefficients)
        .unwrap();
}

fn check(file: &str, frames: &[&str]) {
    let case = case(file, frames);
    let mut clean = case.model.create_data();
    update_joint_space_model(&case.model, &mut clean, &case.q, &case.qd).unwrap();
    let expected = consumers(&case, &mut clean);

    let mut data = case.model.create_data();
    update_joint_space_model(&case.model, &mut data, &case.q, &case.qd).unwrap();
    interleave(&case, &mut data);
    let got = consumers(&case, &mut data);
    for (k, (g, e)) in got.tasks.iter().zip(&expected.tasks).enumerate() {
        let worst = g
            .iter()
            .zip(e)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            g == e,
            "{file}: task {k} changed by the interleaved calls (largest difference {worst:e})"
        );
    }
    assert_eq!(
        got, expected,
        "{file}: a consumer of the joint-space model changed"
    );
    // And a consumer run changes nothing either (it only reads the model).
    let again = consumers(&case, &mut data);
    assert_eq!(again, expected, "{file}: consumers are not repeatable");
}

#[test]
fn the_joint_space_model_survives_every_other_call_panda() {
    check("panda.urdf", &["flange", "panda_link4"]);
}

#[test]
fn the_joint_space_model_survives_every_other_call_puma() {
    check("puma560_akb.urdf", &["flange", "link3"]);
}

#[test]
fn the_joint_space_model_survives_every_other_call_branching_tree() {
    check("branching_test.urdf", &["l_tool", "r_gripper"]);
}
