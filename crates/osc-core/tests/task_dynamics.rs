//! Tests of `osc_core::operational::TaskDynamics` (§4.2, §4.4.2 and §5.1 of the notes): the
//! operational-space model Λ⁻¹ = J A⁻¹ Jᵀ (eq. 5.1), Λ, the dynamically consistent inverse
//! J̄ = A⁻¹ Jᵀ Λ (eq. 5.6), μ = J̄ᵀ b − Λ J̇q̇ (eq. 5.8), p = J̄ᵀ g (eq. 5.9) and the null-space
//! projection Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.11).
//!
//! References, all independent of the sparse LᵀDL path of `TaskDynamics`:
//! * dense nalgebra inverses of A(q) (CRBA) and of J (eq. 4.44, 4.7, 5.6);
//! * the articulated body algorithm (ABA) for q̈, so that the projected equation of motion
//!   (eq. 5.7/5.10) and perfect decoupling (eq. 4.27) are checked against the joint-space
//!   dynamics, with J̇q̇ by central finite differences of J(q) q̇;
//! * the Christoffel form of μ (eq. 4.17) from ∂A/∂q and the Jacobian Hessian;
//! * the kinetic energy ½ q̇ᵀ A q̇ (eq. 4.4/4.7) for J̄ minimising it among right inverses;
//! * the representation matrices E(x), E⁺(x) of §2.1–2.2 for eq. 4.45.
//!
//! The random states come from a seeded generator (SplitMix64) and are rejected when the task
//! Jacobian is close to singular (σ_min/σ_max < 0.05). Each test prints the worst error it
//! observed (run with `--nocapture`).

mod support;

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use osc_core::dynamics::{
    forward_dynamics, gravity_torques, ltdl_solve, mass_matrix, update_joint_space_model,
};
use osc_core::kinematics::{frame_jacobian, frame_jacobian_dot_qdot};
use osc_core::operational::christoffel_bias::{
    ChristoffelBiasWorkspace, task_coriolis_coefficients, task_coriolis_from_coefficients,
};
use osc_core::operational::representation_inertia::task_inertia_in_representation;
use osc_core::operational::{InversionPolicy, Task, TaskConditioning, TaskDynamics, TaskSelection};
use osc_core::spatial::representation::{
    OrientationRepresentation, orientation_coordinates, position_coordinates,
    representation_left_inverse, representation_matrix,
};
use osc_core::{FrameId, Model, OscError};
use support::coordinates::{ORIENTATIONS, POSITIONS};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::load_model_file;
use support::rng::{SplitMix64, UniformSource};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// Worst error per label over a test, printed when the test ends; every recorded error is
/// asserted against its tolerance.
struct Worst(Vec<(&'static str, f64)>);

impl Worst {
    fn new() -> Self {
        Worst(Vec::new())
    }

    /// Asserts `error ≤ tolerance` (with `context` in the message) and keeps the worst error.
    fn check(&mut self, label: &'static str, error: f64, tolerance: f64, context: &str) {
        assert!(
            error <= tolerance,
            "{label}: error {error:.3e} > tolerance {tolerance:.1e} ({context})"
        );
        match self.0.iter_mut().find(|(l, _)| *l == label) {
            Some((_, w)) => *w = w.max(error),
            None => self.0.push((label, error)),
        }
    }
}

impl Drop for Worst {
    fn drop(&mut self) {
        for (label, e) in &self.0 {
            eprintln!("{label}: worst error {e:.3e}");
        }
    }
}

/// max |a − b| / max(max |b|, floor).
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>, floor: f64) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax() / b.amax().max(floor)
}

/// The same for vectors.
fn relv(a: &DVector<f64>, b: &DVector<f64>, floor: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    (a - b).amax() / b.amax().max(floor)
}

/// The planar 3R arm of §2.2.4 / §5.1.4 (`models/planar_3r.urdf`) with gravity turned into the
/// plane of motion (the file's −z gravity is normal to it, so g = 0 there), and its task: the
/// position of `ee` restricted to x and y.
fn planar_3r() -> (Model, Task) {
    let model = load_model_file("planar_3r.urdf")
        .with_gravity(Vector3::new(0.0, -9.81, 0.0))
        .unwrap();
    let task = Task::new(&model, "ee", xy_directions()).unwrap();
    (model, task)
}

/// The x and y directions of [v; ω].
fn xy_directions() -> TaskSelection {
    TaskSelection::directions(&[
        Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
    ])
    .unwrap()
}

/// Three directions that mix linear and angular rows: v_x, 0.6 v_y + 0.8 ω_x, ω_z.
fn mixed_directions() -> TaskSelection {
    TaskSelection::directions(&[
        Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 0.6, 0.0, 0.8, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
    ])
    .unwrap()
}

/// Five directions (a task of a 7-dof arm with two redundant dof): v_x, v_y, v_z, ω_x and
/// 0.8 ω_y + 0.6 ω_z (the pose without the direction 0.6 ω_y − 0.8 ω_z).
fn five_directions() -> TaskSelection {
    TaskSelection::directions(&[
        Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
        Vector6::new(0.0, 0.0, 0.0, 0.0, 0.8, 0.6),
    ])
    .unwrap()
}

fn model_task(file: &str, frame: &str, selection: TaskSelection) -> (Model, Task) {
    let model = load_model_file(file);
    let task = Task::new(&model, frame, selection).unwrap();
    (model, task)
}

/// The selection matrix S (m × 6) of a task.
fn selection_matrix(task: &Task) -> DMatrix<f64> {
    let s = task.selection.matrix();
    DMatrix::from_fn(task.dim(), 6, |r, c| s[(r, c)])
}

/// J = S J0 from `frame_jacobian` (its own forward kinematics), dense m × n.
fn reference_jacobian(model: &Model, task: &Task, q: &[f64]) -> DMatrix<f64> {
    let mut data = model.create_data();
    let j0 = frame_jacobian(model, &mut data, q, task.frame).unwrap();
    selection_matrix(task) * DMatrix::from_column_slice(6, model.dof(), j0.as_slice())
}

/// J̇q̇ = d/dt (J(q) q̇) at q̈ = 0 by central differences along q̇:
/// (J(q + h q̇) − J(q − h q̇)) q̇ / 2h.
fn bias_by_finite_differences(model: &Model, task: &Task, q: &[f64], qd: &[f64]) -> DVector<f64> {
    let h = 1e-6;
    let plus: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + h * b).collect();
    let minus: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - h * b).collect();
    let dj = (reference_jacobian(model, task, &plus) - reference_jacobian(model, task, &minus))
        / (2.0 * h);
    dj * DVector::from_column_slice(qd)
}

/// S J̇0q̇ from `frame_jacobian_dot_qdot` (a velocity pass without gravity).
fn reference_bias(model: &Model, task: &Task, q: &[f64], qd: &[f64]) -> DVector<f64> {
    let mut data = model.create_data();
    let h0 = frame_jacobian_dot_qdot(model, &mut data, q, qd, task.frame).unwrap();
    selection_matrix(task) * DVector::from_column_slice(h0.as_slice())
}

fn smallest_over_largest_singular_value(j: &DMatrix<f64>) -> f64 {
    let s = j.clone().svd(false, false).singular_values;
    s.min() / s.max()
}

/// `count` seeded random states (q within ±π, q̇ within ±1) at which the task Jacobian is well
/// conditioned (σ_min/σ_max ≥ 0.05).
fn regular_states(
    model: &Model,
    task: &Task,
    count: usize,
    seed: u64,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = SplitMix64(seed);
    let n = model.dof();
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let q = rng.vector(n, PI);
        let qd = rng.vector(n, 1.0);
        if smallest_over_largest_singular_value(&reference_jacobian(model, task, &q)) >= 0.05 {
            out.push((q, qd));
        }
    }
    out
}

/// Dense references at one state: A (CRBA), A⁻¹, J, Λ = (J A⁻¹ Jᵀ)⁻¹, J̄ = A⁻¹ Jᵀ Λ, g.
struct Dense {
    a: DMatrix<f64>,
    a_inv: DMatrix<f64>,
    j: DMatrix<f64>,
    lambda: DMatrix<f64>,
    jbar: DMatrix<f64>,
    g: DVector<f64>,
}

fn dense(model: &Model, task: &Task, q: &[f64]) -> Dense {
    let mut data = model.create_data();
    let a = mass_matrix(model, &mut data, q).unwrap().clone();
    let g = gravity_torques(model, &mut data, q).unwrap().clone();
    let a_inv = a.clone().try_inverse().unwrap();
    let j = reference_jacobian(model, task, q);
    let lambda = (&j * &a_inv * j.transpose()).try_inverse().unwrap();
    let jbar = &a_inv * j.transpose() * &lambda;
    Dense {
        a,
        a_inv,
        j,
        lambda,
        jbar,
        g,
    }
}

/// The task model of `td` at (q, q̇), with the default damped policy.
fn update(model: &Model, td: &mut TaskDynamics, q: &[f64], qd: &[f64]) {
    let mut data = model.create_data();
    update_joint_space_model(model, &mut data, q, qd).unwrap();
    let cond = td.update(model, &mut data).unwrap();
    assert!(
        !cond.regularized,
        "regular state treated as singular: {cond:?}"
    );
}

fn lambda_of(td: &TaskDynamics) -> DMatrix<f64> {
    td.inertia().into_owned()
}

fn dvec(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

/// Every robot and task the identities are checked on.
fn all_cases() -> Vec<(&'static str, Model, Task)> {
    let (m3, t3) = planar_3r();
    let mut cases = vec![("3R xy", m3, t3)];
    for (name, file, frame, selection) in [
        (
            "PUMA AKB pose",
            "puma560_akb.urdf",
            "flange",
            TaskSelection::Pose,
        ),
        (
            "PUMA AKB position",
            "puma560_akb.urdf",
            "flange",
            TaskSelection::Position,
        ),
        (
            "PUMA Corke pose",
            "puma560_corke.urdf",
            "flange",
            TaskSelection::Pose,
        ),
        (
            "PUMA Corke orientation",
            "puma560_corke.urdf",
            "flange",
            TaskSelection::Orientation,
        ),
        ("Panda pose", "panda.urdf", "flange", TaskSelection::Pose),
        (
            "Panda position",
            "panda.urdf",
            "hand_tcp",
            TaskSelection::Position,
        ),
        (
            "Panda 5 directions",
            "panda.urdf",
            "flange",
            five_directions(),
        ),
        ("Panda mixed", "panda.urdf", "flange", mixed_directions()),
        ("UR5 pose", "ur5.urdf", "tool0", TaskSelection::Pose),
    ] {
        let (model, task) = model_task(file, frame, selection);
        cases.push((name, model, task));
    }
    cases
}

// ---------------------------------------------------------------------------------------------
// Λ for a square Jacobian (eq. 4.44, 4.7) and J̄ (eq. 5.6)
// ---------------------------------------------------------------------------------------------

/// For a non-redundant arm with the full pose as task (square J0), Λ of eq. 5.1 equals
/// J⁻ᵀ A J⁻¹ (eq. 4.44, a dense inverse of J0) and A = Jᵀ Λ J (eq. 4.7).
#[test]
fn square_jacobian_inertia_is_inverse_jacobian_transform_of_joint_inertia() {
    let mut worst = Worst::new();
    for (file, frame) in [
        ("puma560_akb.urdf", "flange"),
        ("puma560_corke.urdf", "flange"),
        ("ur5.urdf", "tool0"),
    ] {
        let (model, task) = model_task(file, frame, TaskSelection::Pose);
        let mut td = TaskDynamics::new(&model, task).unwrap();
        for (q, qd) in regular_states(&model, &task, 60, 11) {
            update(&model, &mut td, &q, &qd);
            let d = dense(&model, &task, &q);
            let j_inv = d.j.clone().try_inverse().unwrap();
            let lambda_44 = j_inv.transpose() * &d.a * &j_inv;
            let lambda = lambda_of(&td);
            let ctx = format!("{file} q = {q:?}");
            worst.check("Λ vs J⁻ᵀ A J⁻¹", rel(&lambda, &lambda_44, 0.0), 1e-9, &ctx);
            let a_47 = d.j.transpose() * &lambda * &d.j;
            worst.check("Jᵀ Λ J vs A", rel(&a_47, &d.a, 0.0), 1e-9, &ctx);
            // For square J the dynamically consistent inverse is J⁻¹ (§5.1.1).
            worst.check(
                "J̄ vs J⁻¹",
                rel(td.dynamically_consistent_inverse(), &j_inv, 0.0),
                1e-9,
                &ctx,
            );
        }
    }
}

/// Λ⁻¹ (eq. 5.1), Λ, A⁻¹Jᵀ and J̄ (eq. 5.6) against dense references on every case, and
/// J J̄ = I (J̄ is a right inverse).
#[test]
fn task_inertia_and_dynamically_consistent_inverse_match_dense_references() {
    let mut worst = Worst::new();
    for (name, model, task) in all_cases() {
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let m = task.dim();
        for (q, qd) in regular_states(&model, &task, 40, 23) {
            update(&model, &mut td, &q, &qd);
            let d = dense(&model, &task, &q);
            let ctx = format!("{name} q = {q:?}");
            worst.check(
                "J vs frame_jacobian",
                rel(td.jacobian(), &d.j, 0.0),
                1e-14,
                &ctx,
            );
            let lambda_inv = &d.j * &d.a_inv * d.j.transpose();
            worst.check(
                "Λ⁻¹ vs J A⁻¹ Jᵀ",
                rel(&td.inertia_inverse().into_owned(), &lambda_inv, 0.0),
                1e-11,
                &ctx,
            );
            worst.check("Λ", rel(&lambda_of(&td), &d.lambda, 0.0), 1e-9, &ctx);
            worst.check(
                "A⁻¹ Jᵀ",
                rel(
                    td.mass_inverse_jacobian_transpose(),
                    &(&d.a_inv * d.j.transpose()),
                    0.0,
                ),
                1e-11,
                &ctx,
            );
            let jbar = td.dynamically_consistent_inverse();
            worst.check("J̄ vs A⁻¹Jᵀ(JA⁻¹Jᵀ)⁻¹", rel(jbar, &d.jbar, 0.0), 1e-9, &ctx);
            worst.check(
                "J J̄ − I",
                (&d.j * jbar - DMatrix::identity(m, m)).amax(),
                1e-9,
                &ctx,
            );
        }
    }
}

/// J̄ δx is the right-inverse solution of δx = J δq of least kinetic energy (end of §5.1):
/// ½ δqᵀ A δq at δq = J̄ δx equals ½ δxᵀ Λ δx and is smaller than at δq = J⁺ δx and at any
/// other solution J⁺ δx + (I − J⁺J) z or J̄ δx + (I − J̄ J) z.
#[test]
fn dynamically_consistent_inverse_minimises_kinetic_energy() {
    let mut worst = Worst::new();
    let mut rng = SplitMix64(5);
    for (name, model, task) in all_cases() {
        let (m, n) = (task.dim(), model.dof());
        let mut td = TaskDynamics::new(&model, task).unwrap();
        for (q, qd) in regular_states(&model, &task, 20, 31) {
            update(&model, &mut td, &q, &qd);
            let d = dense(&model, &task, &q);
            let jbar = td.dynamically_consistent_inverse();
            let energy = |dq: &DVector<f64>| 0.5 * (dq.transpose() * &d.a * dq)[0];
            let jplus = d.j.transpose() * (&d.j * d.j.transpose()).try_inverse().unwrap();
            let kinematic_null = DMatrix::identity(n, n) - &jplus * &d.j;
            let dynamic_null = DMatrix::identity(n, n) - jbar * &d.j;
            for _ in 0..5 {
                let dx = dvec(&rng.vector(m, 1.0));
                let dq_bar = jbar * &dx;
                let e_bar = energy(&dq_bar);
                let e_task = 0.5 * (dx.transpose() * lambda_of(&td) * &dx)[0];
                let ctx = format!("{name} q = {q:?}");
                worst.check(
                    "½δqᵀAδq − ½δxᵀΛδx",
                    (e_bar - e_task).abs() / e_task,
                    1e-9,
                    &ctx,
                );
                let mut candidates = vec![&jplus * &dx];
                for _ in 0..4 {
                    let z = dvec(&rng.vector(n, 1.0));
                    candidates.push(&jplus * &dx + &kinematic_null * &z);
                    candidates.push(&dq_bar + &dynamic_null * &z);
                }
                for dq in candidates {
                    // Every candidate solves δx = J δq ...
                    worst.check(
                        "J δq − δx (candidates)",
                        (&d.j * &dq - &dx).amax() / dx.amax(),
                        1e-9,
                        &ctx,
                    );
                    // ... and none has less energy (the excess is ½ (δq − δq̄)ᵀ A (δq − δq̄)).
                    let excess = energy(&dq) - e_bar;
                    let expected = energy(&(&dq - &dq_bar));
                    worst.check(
                        "energy excess vs ½ΔqᵀAΔq",
                        (excess - expected).abs() / e_bar,
                        1e-8,
                        &ctx,
                    );
                    assert!(excess >= -1e-12 * e_bar, "{ctx}: J̄ δx is not minimal");
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Dynamic consistency (eq. 5.5) and the projected equation of motion (eq. 5.7, 5.10)
// ---------------------------------------------------------------------------------------------

/// J A⁻¹ Nᵀ = 0 for the dynamically consistent projector Nᵀ = I − Jᵀ J̄ᵀ (eq. 5.5, Theorem 1),
/// both for the explicit n × n projector and for `add_null_space_torque`; on the 3R arm the
/// pseudo-inverse projector I − Jᵀ J⁺ᵀ violates it by a clearly non-zero amount (§5.1.4).
#[test]
fn null_space_torques_are_dynamically_consistent_and_pseudo_inverse_ones_are_not() {
    let mut worst = Worst::new();
    let mut rng = SplitMix64(77);
    for (name, model, task) in all_cases() {
        let n = model.dof();
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let mut n_t = DMatrix::zeros(n, n);
        let mut data = model.create_data();
        for (q, qd) in regular_states(&model, &task, 20, 41) {
            update(&model, &mut td, &q, &qd);
            let d = dense(&model, &task, &q);
            let scale = (&d.j * &d.a_inv).amax();
            let ctx = format!("{name} q = {q:?}");
            td.null_space_projector(&mut n_t).unwrap();
            worst.check(
                "J A⁻¹ Nᵀ (explicit)",
                (&d.j * &d.a_inv * &n_t).amax() / scale,
                1e-10,
                &ctx,
            );
            // Nᵀ is a projector and annihilates Jᵀ: Nᵀ Nᵀ = Nᵀ, Nᵀ Jᵀ = 0.
            worst.check("NᵀNᵀ − Nᵀ", (&n_t * &n_t - &n_t).amax(), 1e-9, &ctx);
            worst.check(
                "Nᵀ Jᵀ",
                (&n_t * d.j.transpose()).amax() / d.j.amax(),
                1e-9,
                &ctx,
            );
            // add_null_space_torque adds Nᵀ Γ0 to its output; A⁻¹ by the LᵀDL solve.
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            let gamma0 = rng.vector(n, 10.0);
            let offset = rng.vector(n, 1.0);
            let mut tau = offset.clone();
            td.add_null_space_torque(&gamma0, &mut tau).unwrap();
            let added: Vec<f64> = tau.iter().zip(&offset).map(|(t, o)| t - o).collect();
            worst.check(
                "add_null_space_torque vs Nᵀ Γ0",
                relv(&dvec(&added), &(&n_t * dvec(&gamma0)), 1.0),
                1e-12,
                &ctx,
            );
            let mut acc = added.clone();
            ltdl_solve(&model, &data, &mut acc).unwrap();
            worst.check(
                "J A⁻¹ Nᵀ Γ0",
                (&d.j * dvec(&acc)).amax() / ((&d.j * &d.a_inv).amax() * 10.0),
                1e-10,
                &ctx,
            );
        }
    }
    // The pseudo-inverse projector on the 3R arm: J A⁻¹ (I − Jᵀ J⁺ᵀ) ≠ 0.
    let (model, task) = planar_3r();
    let mut smallest = f64::INFINITY;
    for (q, _) in regular_states(&model, &task, 30, 43) {
        let d = dense(&model, &task, &q);
        let jplus = d.j.transpose() * (&d.j * d.j.transpose()).try_inverse().unwrap();
        let n_plus = DMatrix::identity(3, 3) - d.j.transpose() * jplus.transpose();
        let violation = (&d.j * &d.a_inv * &n_plus).amax() / (&d.j * &d.a_inv).amax();
        smallest = smallest.min(violation);
    }
    eprintln!("3R: smallest |J A⁻¹ (I − Jᵀ J⁺ᵀ)| / |J A⁻¹| = {smallest:.3e}");
    assert!(
        smallest > 1e-2,
        "the pseudo-inverse projector should not be dynamically consistent ({smallest:e})"
    );
}

/// J̇q̇ of `TaskDynamics` (from the RNEA pass of `update_joint_space_model`, gravity removed)
/// against central finite differences of J(q) q̇ and against `frame_jacobian_dot_qdot`.
#[test]
fn task_bias_acceleration_matches_finite_differences() {
    let mut worst = Worst::new();
    for (name, model, task) in all_cases() {
        let mut td = TaskDynamics::new(&model, task).unwrap();
        for (q, qd) in regular_states(&model, &task, 20, 47) {
            update(&model, &mut td, &q, &qd);
            let fd = bias_by_finite_differences(&model, &task, &q, &qd);
            let ctx = format!("{name} q = {q:?}");
            worst.check(
                "J̇q̇ vs finite differences",
                relv(td.bias_acceleration(), &fd, 1e-3),
                1e-7,
                &ctx,
            );
            worst.check(
                "J̇q̇ vs frame_jacobian_dot_qdot",
                relv(
                    td.bias_acceleration(),
                    &reference_bias(&model, &task, &q, &qd),
                    1e-3,
                ),
                1e-12,
                &ctx,
            );
        }
    }
}

/// The projected equation of motion (eq. 5.7 / 5.10): under Γ = Jᵀ F + Nᵀ Γ0 for arbitrary F
/// and Γ0, the task acceleration ẍ = J q̈ + J̇ q̇, with q̈ from the articulated body algorithm and
/// J̇q̇ by finite differences, equals Λ⁻¹ (F − μ − p).
#[test]
fn projected_equation_of_motion_holds_for_arbitrary_forces_and_null_space_torques() {
    let mut worst = Worst::new();
    let mut rng = SplitMix64(101);
    for (name, model, task) in all_cases() {
        let (m, n) = (task.dim(), model.dof());
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let mut data = model.create_data();
        let mut aba_data = model.create_data();
        let mut tau = vec![0.0; n];
        for (q, qd) in regular_states(&model, &task, 25, 53) {
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            td.update(&model, &mut data).unwrap();
            let f = rng.vector(m, 20.0);
            let gamma0 = rng.vector(n, 20.0);
            td.joint_torque(&f, &mut tau).unwrap();
            td.add_null_space_torque(&gamma0, &mut tau).unwrap();
            let qdd = dvec(
                forward_dynamics(&model, &mut aba_data, &q, &qd, &tau)
                    .unwrap()
                    .as_slice(),
            );
            let j = reference_jacobian(&model, &task, &q);
            let xdd = &j * qdd + bias_by_finite_differences(&model, &task, &q, &qd);
            let predicted = td.inertia_inverse().into_owned()
                * (dvec(&f) - td.coriolis_centrifugal() - td.gravity());
            worst.check(
                "ẍ vs Λ⁻¹(F − μ − p)",
                relv(&xdd, &predicted, 1.0),
                1e-7,
                &format!("{name} q = {q:?}"),
            );
        }
    }
}

/// Perfect decoupling (eq. 4.27): with F = Λ F* + μ + p (and any null-space torque Nᵀ Γ0 for
/// redundant tasks), the task acceleration from ABA is ẍ = F* to machine precision, for
/// position, orientation, pose and mixed linear/angular tasks.
#[test]
fn decoupling_force_gives_unit_mass_task_dynamics() {
    let mut worst = Worst::new();
    let mut rng = SplitMix64(131);
    for (name, model, task) in all_cases() {
        let (m, n) = (task.dim(), model.dof());
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let mut data = model.create_data();
        let mut aba_data = model.create_data();
        let mut f = vec![0.0; m];
        let mut tau = vec![0.0; n];
        for (q, qd) in regular_states(&model, &task, 25, 59) {
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            td.update(&model, &mut data).unwrap();
            let f_star = rng.vector(m, 5.0);
            let gamma0 = rng.vector(n, 20.0);
            td.decoupling_force(&f_star, &mut f).unwrap();
            td.joint_torque(&f, &mut tau).unwrap();
            td.add_null_space_torque(&gamma0, &mut tau).unwrap();
            let qdd = dvec(
                forward_dynamics(&model, &mut aba_data, &q, &qd, &tau)
                    .unwrap()
                    .as_slice(),
            );
            let j = reference_jacobian(&model, &task, &q);
            let xdd = &j * qdd + reference_bias(&model, &task, &q, &qd);
            // Rounding errors grow with the condition number of Λ⁻¹ (up to ~10⁵ at the
            // accepted states): the error is measured in units of ε (100 + cond(Λ⁻¹)).
            let eig = td
                .inertia_inverse()
                .into_owned()
                .symmetric_eigen()
                .eigenvalues;
            let cond = eig.max() / eig.min();
            worst.check(
                "(ẍ − F*) / (ε (100 + cond Λ⁻¹))",
                relv(&xdd, &dvec(&f_star), 1.0) / (f64::EPSILON * (100.0 + cond)),
                300.0,
                &format!("{name} q = {q:?}, cond {cond:.2e}"),
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// μ and p (eq. 4.9, 4.10, 4.17, 5.8, 5.9)
// ---------------------------------------------------------------------------------------------

/// μ = J̄ᵀ b − Λ J̇q̇ (eq. 4.9 / 5.8) equals the Christoffel form (J̄ᵀ B − Λ H)[q̇q̇] of eq. 4.17
/// (B from ∂A/∂q, H from ∂J/∂q: an algorithm that shares nothing with RNEA), p = J̄ᵀ g
/// (eq. 4.10 / 5.9) with dense J̄ and g, and μ is quadratic in q̇: μ(q, 2q̇) = 4 μ(q, q̇).
///
/// Eq. 4.17 is printed with J⁻ᵀ; for redundant arms J̄ᵀ takes its place (§5.1, eq. 5.8).
#[test]
fn coriolis_matches_christoffel_form_and_gravity_matches_dense_reference() {
    let mut worst = Worst::new();
    for (name, model, task) in all_cases() {
        let (m, n) = (task.dim(), model.dof());
        let pairs = n * (n + 1) / 2;
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let mut data = model.create_data();
        let mut ws = ChristoffelBiasWorkspace::new(&model);
        let mut coefficients = DMatrix::zeros(m, pairs);
        let mut products = vec![0.0; pairs];
        let mut mu_christoffel = DVector::zeros(m);
        for (q, qd) in regular_states(&model, &task, 15, 61) {
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            td.update(&model, &mut data).unwrap();
            let mu = td.coriolis_centrifugal().clone();
            let p = td.gravity().clone();
            let ctx = format!("{name} q = {q:?}");
            task_coriolis_coefficients(&model, &mut data, &mut ws, &td, &q, &mut coefficients)
                .unwrap();
            task_coriolis_from_coefficients(&coefficients, &qd, &mut products, &mut mu_christoffel)
                .unwrap();
            let mu_scale = td.inertia().amax() * td.bias_acceleration().amax().max(1e-3);
            worst.check(
                "μ vs Christoffel form",
                (&mu - &mu_christoffel).amax() / mu_scale.max(mu.amax()),
                1e-9,
                &ctx,
            );
            let d = dense(&model, &task, &q);
            worst.check(
                "p vs J̄ᵀ g",
                relv(&p, &(d.jbar.transpose() * &d.g), 1e-6),
                1e-9,
                &ctx,
            );
            let qd2: Vec<f64> = qd.iter().map(|v| 2.0 * v).collect();
            update_joint_space_model(&model, &mut data, &q, &qd2).unwrap();
            td.update(&model, &mut data).unwrap();
            worst.check(
                "μ(2q̇) − 4μ(q̇)",
                (td.coriolis_centrifugal() - &mu * 4.0).amax() / (4.0 * mu_scale.max(mu.amax())),
                1e-11,
                &ctx,
            );
            worst.check(
                "p independent of q̇",
                (td.gravity() - &p).amax() / p.amax().max(1e-6),
                1e-11,
                &ctx,
            );
        }
    }
}

/// p = 0 and μ = −Λ J̇q̇ + J̄ᵀ b with b = 0 at q̇ = 0: μ vanishes at rest, and with zero gravity
/// (the planar 3R file's own −z gravity, normal to the plane of motion) p vanishes.
#[test]
fn coriolis_vanishes_at_rest_and_gravity_vanishes_without_gravity() {
    let model = load_model_file("planar_3r.urdf");
    let task = Task::new(&model, "ee", xy_directions()).unwrap();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    let mut data = model.create_data();
    let q = [0.3, 1.1, -0.7];
    update_joint_space_model(&model, &mut data, &q, &[0.0; 3]).unwrap();
    td.update(&model, &mut data).unwrap();
    assert!(td.coriolis_centrifugal().amax() < 1e-14);
    assert!(td.gravity().amax() < 1e-12, "{}", td.gravity());
    update_joint_space_model(&model, &mut data, &q, &[1.0, -2.0, 0.5]).unwrap();
    td.update(&model, &mut data).unwrap();
    assert!(td.coriolis_centrifugal().amax() > 1e-2);
}

// ---------------------------------------------------------------------------------------------
// Representation independence (§4.4.2, eq. 4.41–4.45)
// ---------------------------------------------------------------------------------------------

/// Λ0 (eq. 4.44) is a property of the end-effector, not of its coordinates: for every position ×
/// orientation representation x with ẋ = E ϑ, Λ(x) = E⁻ᵀ Λ0 E⁻¹ (eq. 4.45, with the left
/// inverse E⁺ for the redundant representations) gives the same kinetic energy,
/// ½ ẋᵀ Λ(x) ẋ = ½ ϑᵀ Λ0 ϑ, and Eᵀ Λ(x) E = Λ0. For the square E of Euler angles, Λ(x) also
/// equals (E J0)⁻ᵀ A (E J0)⁻¹ (dense, PUMA) and the Λ that eq. 5.1 gives for the task Jacobian
/// J = E J0 (eq. 4.41), on the PUMA and the Panda.
#[test]
fn task_inertia_is_independent_of_the_representation() {
    let mut worst = Worst::new();
    let mut rng = SplitMix64(171);
    let mut square_checked = 0;
    for (file, frame) in [("puma560_akb.urdf", "flange"), ("panda.urdf", "flange")] {
        let (model, task) = model_task(file, frame, TaskSelection::Pose);
        let n = model.dof();
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let mut td_x = TaskDynamics::new(&model, task).unwrap();
        let mut data = model.create_data();
        for (q, qd) in regular_states(&model, &task, 15, 67) {
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            td.update(&model, &mut data).unwrap();
            let lambda0: Matrix6<f64> = td.inertia().fixed_view::<6, 6>(0, 0).into_owned();
            let lambda0_d = DMatrix::from_column_slice(6, 6, lambda0.as_slice());
            let pose = data.frame_poses[task.frame.0];
            let d = dense(&model, &task, &q);
            for pos in POSITIONS {
                for rot in ORIENTATIONS {
                    let ctx = format!("{file} {pos:?} × {rot:?} q = {q:?}");
                    let x_p = position_coordinates(pos, &pose.translation).unwrap();
                    let mut x_r = [0.0; 9];
                    let m_r = orientation_coordinates(rot, &pose.rotation, &mut x_r).unwrap();
                    let mx = 3 + m_r;
                    let mut e = DMatrix::zeros(mx, 6);
                    representation_matrix(pos, &x_p, rot, &x_r[..m_r], &mut e).unwrap();
                    let mut e_plus = DMatrix::zeros(6, mx);
                    representation_left_inverse(pos, &x_p, rot, &x_r[..m_r], &mut e_plus).unwrap();
                    worst.check(
                        "E⁺E − I",
                        (&e_plus * &e - DMatrix::identity(6, 6)).amax(),
                        1e-9,
                        &ctx,
                    );
                    let mut lambda_x = DMatrix::zeros(mx, mx);
                    task_inertia_in_representation(&lambda0, &e_plus, &mut lambda_x).unwrap();
                    for _ in 0..3 {
                        let theta = dvec(&rng.vector(6, 1.0));
                        let xdot = &e * &theta;
                        let t_x = 0.5 * (xdot.transpose() * &lambda_x * &xdot)[0];
                        let t_0 = 0.5 * (theta.transpose() * &lambda0_d * &theta)[0];
                        worst.check("½ẋᵀΛ(x)ẋ − ½ϑᵀΛ0ϑ", (t_x - t_0).abs() / t_0, 1e-10, &ctx);
                    }
                    worst.check(
                        "EᵀΛ(x)E − Λ0",
                        rel(&(e.transpose() * &lambda_x * &e), &lambda0_d, 0.0),
                        1e-10,
                        &ctx,
                    );
                    if rot != OrientationRepresentation::EulerAngles {
                        continue;
                    }
                    // Square E: the task Jacobian J = E J0 and its own Λ by eq. 5.1.
                    let j_x = &e * &d.j;
                    let h_x = DVector::zeros(6);
                    td_x.update_with_jacobian(&model, &data, j_x.as_view(), h_x.as_slice())
                        .unwrap();
                    worst.check(
                        "Λ(x) by eq. 5.1 with J = E J0 vs eq. 4.45",
                        rel(&lambda_of(&td_x), &lambda_x, 0.0),
                        1e-9,
                        &ctx,
                    );
                    if n == 6 {
                        let j_inv = j_x.clone().try_inverse().unwrap();
                        worst.check(
                            "Λ(x) vs (E J0)⁻ᵀ A (E J0)⁻¹",
                            rel(&lambda_x, &(j_inv.transpose() * &d.a * &j_inv), 0.0),
                            1e-9,
                            &ctx,
                        );
                    }
                    square_checked += 1;
                }
            }
        }
    }
    assert!(
        square_checked >= 60,
        "too few square representations checked"
    );
}

// ---------------------------------------------------------------------------------------------
// Singularities
// ---------------------------------------------------------------------------------------------

/// Every output of the task model is finite.
fn all_finite(td: &TaskDynamics) -> bool {
    td.inertia().iter().all(|v| v.is_finite())
        && td.inertia_inverse().iter().all(|v| v.is_finite())
        && td
            .dynamically_consistent_inverse()
            .iter()
            .all(|v| v.is_finite())
        && td.coriolis_centrifugal().iter().all(|v| v.is_finite())
        && td.gravity().iter().all(|v| v.is_finite())
}

/// At the PUMA wrist singularity (q5 = 0, axes 4 and 6 collinear) and at the stretched 3R arm,
/// Λ⁻¹ is singular: the damped default policy returns a finite, regularised model; the exact
/// policy reports `SingularMatrix`; no NaN or inf appears anywhere.
#[test]
fn singular_configurations_are_regularised_or_reported() {
    let puma = load_model_file("puma560_akb.urdf");
    let puma_task = Task::new(&puma, "flange", TaskSelection::Pose).unwrap();
    let (planar, planar_task) = planar_3r();
    let cases: Vec<(&str, &Model, Task, Vec<f64>)> = vec![
        (
            "PUMA q5 = 0",
            &puma,
            puma_task,
            vec![0.3, -0.5, 0.8, 0.4, 0.0, -0.2],
        ),
        ("PUMA q5 = 0 at qz", &puma, puma_task, vec![0.0; 6]),
        (
            "3R stretched, q1 = 0",
            &planar,
            planar_task,
            vec![0.0, 0.0, 0.0],
        ),
        (
            "3R stretched, q1 = 0.7",
            &planar,
            planar_task,
            vec![0.7, 0.0, 0.0],
        ),
        ("3R folded back", &planar, planar_task, vec![0.7, PI, PI]),
    ];
    for (name, model, task, q) in cases {
        let n = model.dof();
        let qd: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
        let mut data = model.create_data();
        update_joint_space_model(model, &mut data, &q, &qd).unwrap();
        let j = reference_jacobian(model, &task, &q);
        let ratio = smallest_over_largest_singular_value(&j);
        assert!(ratio < 1e-12, "{name}: not singular (σ ratio {ratio:e})");

        let mut damped = TaskDynamics::new(model, task).unwrap();
        let cond = damped.update(model, &mut data).unwrap();
        eprintln!("{name}: damped conditioning {cond:?}");
        assert!(cond.regularized, "{name}: {cond:?}");
        assert!(all_finite(&damped), "{name}: non-finite damped model");
        assert!(
            cond.reciprocal_condition_estimate <= 1e-12,
            "{name}: {cond:?}"
        );
        if let Some((lo, hi)) = cond.eigenvalue_range {
            assert!(
                lo.is_finite() && hi.is_finite() && lo <= 1e-9 * hi,
                "{name}: {lo} {hi}"
            );
        }
        let mut f = vec![0.0; task.dim()];
        let mut tau = vec![0.0; n];
        damped
            .decoupling_force(&vec![1.0; task.dim()], &mut f)
            .unwrap();
        damped.joint_torque(&f, &mut tau).unwrap();
        damped
            .add_null_space_torque(&vec![1.0; n], &mut tau)
            .unwrap();
        assert!(tau.iter().all(|v| v.is_finite()), "{name}: {tau:?}");

        let mut exact = TaskDynamics::new(model, task)
            .unwrap()
            .with_policy(InversionPolicy::Exact)
            .unwrap();
        match exact.update(model, &mut data) {
            Err(OscError::SingularMatrix { .. }) => {}
            other => panic!(
                "{name}: exact policy gave {other:?}, max |Λ| = {:e}",
                exact.inertia().amax()
            ),
        }
    }
}

/// Near (not at) the wrist singularity, the damped Λ tends to the exact one as the threshold
/// goes to 0, and continuously: on a fine grid of thresholds (ratio 10^0.05) the relative error
/// never increases as the threshold decreases and never jumps by more than 0.25, and once the
/// threshold is below σ_min/σ_max of Λ⁻¹ the damped Λ is the exact one.
#[test]
fn damped_inertia_converges_to_the_exact_one_near_the_singularity() {
    let model = load_model_file("puma560_akb.urdf");
    let task = Task::new(&model, "flange", TaskSelection::Pose).unwrap();
    let mut data = model.create_data();
    let mut worst = Worst::new();
    for q5 in [1e-2, 1e-3, 1e-4] {
        let q = [0.3, -0.5, 0.8, 0.4, q5, -0.2];
        update_joint_space_model(&model, &mut data, &q, &[0.1; 6]).unwrap();
        let mut exact = TaskDynamics::new(&model, task)
            .unwrap()
            .with_policy(InversionPolicy::Exact)
            .unwrap();
        exact.update(&model, &mut data).unwrap();
        let reference = dense(&model, &task, &q).lambda;
        let ctx = format!("q5 = {q5}");
        worst.check(
            "exact Λ near the singularity vs dense",
            rel(&lambda_of(&exact), &reference, 0.0),
            1e-5,
            &ctx,
        );
        let mut previous = 1.0;
        let mut errors = Vec::new();
        for k in 1..=240 {
            let threshold = 10f64.powf(-0.05 * k as f64);
            let mut damped = TaskDynamics::new(&model, task)
                .unwrap()
                .with_policy(InversionPolicy::Damped { threshold })
                .unwrap();
            let cond = damped.update(&model, &mut data).unwrap();
            let error = rel(&lambda_of(&damped), &lambda_of(&exact), 0.0);
            errors.push((threshold, cond.regularized, error));
            assert!(
                error <= previous * (1.0 + 1e-9) + 1e-9,
                "q5 = {q5}: error grew when the threshold decreased: {errors:?}"
            );
            worst.check(
                "error step between neighbouring thresholds",
                previous - error,
                0.25,
                &format!("{ctx}: {errors:?}"),
            );
            previous = error;
        }
        assert!(
            errors.iter().any(|e| e.1) && !errors.last().unwrap().1,
            "{ctx}: the grid must cover both paths"
        );
        worst.check("damped Λ at threshold 1e-12", previous, 1e-9, &ctx);
    }
}

/// The damped Λ is the documented function of Λ⁻¹: V diag(σ/(σ² + ε²)) Vᵀ (nalgebra's
/// eigen-decomposition of the dense J A⁻¹ Jᵀ) with ε² = max(0, σ0² − σ̂_min²),
/// σ0 = threshold · ‖Λ⁻¹‖_F, σ̂_min = 1/‖Λ‖_F (0 at the singularity), near and at the PUMA
/// wrist singularity and at the stretched 3R arm.
#[test]
fn damped_inertia_is_the_damped_least_squares_inverse() {
    let mut worst = Worst::new();
    let puma = load_model_file("puma560_akb.urdf");
    let puma_task = Task::new(&puma, "flange", TaskSelection::Pose).unwrap();
    let (planar, planar_task) = planar_3r();
    let cases: Vec<(&Model, Task, Vec<f64>)> = vec![
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 1e-2, -0.2]),
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 1e-3, -0.2]),
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 0.0, -0.2]),
        (&planar, planar_task, vec![0.7, 1e-3, 0.0]),
        (&planar, planar_task, vec![0.0, 0.0, 0.0]),
    ];
    for (model, task, q) in cases {
        let mut data = model.create_data();
        update_joint_space_model(model, &mut data, &q, &vec![0.1; q.len()]).unwrap();
        let mut a_data = model.create_data();
        let a = mass_matrix(model, &mut a_data, &q).unwrap().clone();
        let j = reference_jacobian(model, &task, &q);
        let lambda_inv = &j * a.try_inverse().unwrap() * j.transpose();
        let eig = lambda_inv.clone().symmetric_eigen();
        let sigma_max = lambda_inv.norm();
        let sigma_min = lambda_inv
            .clone()
            .cholesky()
            .map_or(0.0, |c| 1.0 / c.inverse().norm());
        for threshold in [1e-2, 1e-4, 1e-6] {
            let mut td = TaskDynamics::new(model, task)
                .unwrap()
                .with_policy(InversionPolicy::Damped { threshold })
                .unwrap();
            let cond = td.update(model, &mut data).unwrap();
            let sigma0 = threshold * sigma_max;
            let eps2 = (sigma0 * sigma0 - sigma_min * sigma_min).max(0.0);
            if eps2 == 0.0 {
                continue;
            }
            assert!(
                cond.regularized,
                "q = {q:?}, threshold {threshold}: {cond:?}"
            );
            let damped = eig
                .eigenvalues
                .map(|s| s.max(0.0) / (s.max(0.0).powi(2) + eps2));
            let reference =
                &eig.eigenvectors * DMatrix::from_diagonal(&damped) * eig.eigenvectors.transpose();
            worst.check(
                "damped Λ vs V diag(σ/(σ² + ε²)) Vᵀ",
                rel(&lambda_of(&td), &reference, 0.0),
                1e-7,
                &format!("q = {q:?}, threshold {threshold}, {cond:?}"),
            );
        }
    }
}

/// With the default policy, Λ is a continuous function of q through the switch from the
/// Cholesky inverse to the damped one: along q5 → 0 at the PUMA wrist, in steps of 1 %, the
/// largest eigenvalue of Λ changes by at most 10 % from one step to the next (the exact Λ
/// grows like 1/q5², 2 % per step), while the path switches to the damped inverse.
#[test]
fn damped_inertia_is_continuous_across_the_policy_switch() {
    let model = load_model_file("puma560_akb.urdf");
    let task = Task::new(&model, "flange", TaskSelection::Pose).unwrap();
    let mut data = model.create_data();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    let mut previous: Option<(f64, bool)> = None;
    let mut switches = 0;
    let mut worst = Worst::new();
    let mut q5 = 0.1;
    while q5 > 1e-5 {
        let q = [0.3, -0.5, 0.8, 0.4, q5, -0.2];
        update_joint_space_model(&model, &mut data, &q, &[0.1; 6]).unwrap();
        let cond = td.update(&model, &mut data).unwrap();
        let largest = lambda_of(&td).symmetric_eigen().eigenvalues.max();
        if let Some((last, regularized)) = previous {
            let ratio = largest / last;
            worst.check(
                "|log ratio of λ_max(Λ)| per 1 % step of q5",
                ratio.ln().abs(),
                0.1f64.ln_1p(),
                &format!("q5 = {q5:e}, {cond:?}"),
            );
            switches += usize::from(regularized != cond.regularized);
        }
        previous = Some((largest, cond.regularized));
        q5 *= 0.99;
    }
    assert!(switches >= 1, "the sweep did not cross the policy switch");
    assert!(previous.unwrap().1, "the sweep must end on the damped path");
}

/// The reported conditioning: while Λ⁻¹ has a Cholesky factor `reciprocal_condition_estimate`
/// is a lower bound of σ_min/σ_max of Λ⁻¹ within a factor m (1/(‖Λ‖_F ‖Λ⁻¹‖_F)), on the exact
/// and on the damped inverse; where the eigen-decomposition was computed it is σ_min/σ_max
/// itself, with `eigenvalue_range` = (σ_min, σ_max) (see the singular configurations test).
/// Checked against nalgebra's eigenvalues at random states and along q5 → 0 at the PUMA wrist,
/// which crosses from the exact to the damped inverse.
#[test]
fn conditioning_estimate_bounds_the_reciprocal_condition_number() {
    let mut worst = Worst::new();
    let mut check = |name: &str, td: &TaskDynamics, cond: TaskConditioning| {
        let eig = td
            .inertia_inverse()
            .into_owned()
            .symmetric_eigen()
            .eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        let rcond = lo / hi;
        let estimate = cond.reciprocal_condition_estimate;
        let ctx = format!("{name}: {cond:?}, σ = ({lo:e}, {hi:e})");
        match cond.eigenvalue_range {
            None => {
                assert!(estimate <= rcond * (1.0 + 1e-9), "{ctx}: not a lower bound");
                worst.check(
                    "rcond / (m · estimate) (Cholesky path)",
                    rcond / (td.dim() as f64 * estimate),
                    1.0 + 1e-9,
                    &ctx,
                );
            }
            Some((l, h)) => {
                worst.check(
                    "eigenvalue_range vs eigenvalues",
                    ((l - lo).abs() + (h - hi).abs()) / hi,
                    1e-12,
                    &ctx,
                );
                worst.check(
                    "estimate vs σ_min/σ_max (damped path)",
                    (estimate - rcond).abs(),
                    1e-12,
                    &ctx,
                );
            }
        }
    };
    for (name, model, task) in all_cases() {
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let mut data = model.create_data();
        for (q, qd) in regular_states(&model, &task, 20, 83) {
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            let cond = td.update(&model, &mut data).unwrap();
            check(name, &td, cond);
        }
    }
    let model = load_model_file("puma560_akb.urdf");
    let task = Task::new(&model, "flange", TaskSelection::Pose).unwrap();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    let mut data = model.create_data();
    let mut paths = [0usize; 2];
    for k in 0..40 {
        let q5 = 10f64.powf(-0.2 * k as f64);
        update_joint_space_model(
            &model,
            &mut data,
            &[0.3, -0.5, 0.8, 0.4, q5, -0.2],
            &[0.1; 6],
        )
        .unwrap();
        let cond = td.update(&model, &mut data).unwrap();
        paths[usize::from(cond.regularized)] += 1;
        check("PUMA q5 sweep", &td, cond);
    }
    assert!(
        paths[0] > 0 && paths[1] > 0,
        "the sweep must cover the exact and the damped inverse: {paths:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// Allocation and bad input
// ---------------------------------------------------------------------------------------------

/// One control cycle (joint-space model, task model, decoupling force, Jᵀ F and a null-space
/// torque) allocates nothing, on the regular and on the regularised (singular) path.
#[test]
fn a_control_cycle_does_not_allocate() {
    for (name, model, task) in all_cases() {
        let (m, n) = (task.dim(), model.dof());
        let mut data = model.create_data();
        let mut td = TaskDynamics::new(&model, task).unwrap();
        let states = regular_states(&model, &task, 2, 3);
        let f_star = vec![0.5; m];
        let gamma0 = vec![0.25; n];
        let mut f = vec![0.0; m];
        let mut tau = vec![0.0; n];
        let singular = vec![0.0; n];
        for q in [&states[0].0, &states[1].0, &singular] {
            let qd = &states[0].1;
            let count = allocations_after_warm_up(|| {
                update_joint_space_model(&model, &mut data, q, qd).unwrap();
                td.update(&model, &mut data).unwrap();
                td.decoupling_force(&f_star, &mut f).unwrap();
                td.joint_torque(&f, &mut tau).unwrap();
                td.add_null_space_torque(&gamma0, &mut tau).unwrap();
            });
            assert_eq!(count, 0, "{name} at q = {q:?}: {count} allocations");
        }
        let j = td.jacobian().clone();
        let h = vec![0.0; m];
        let count = allocations_after_warm_up(|| {
            td.update_with_jacobian(&model, &data, j.as_view(), &h)
                .unwrap();
        });
        assert_eq!(count, 0, "{name}: update_with_jacobian allocates");
    }
}

/// Wrong lengths, NaN, a workspace or task of another model and a wrong-size custom Jacobian
/// are typed errors, never panics.
#[test]
fn bad_input_is_reported_with_typed_errors() {
    let puma = load_model_file("puma560_akb.urdf");
    let task = Task::new(&puma, "flange", TaskSelection::Position).unwrap();
    let mut td = TaskDynamics::new(&puma, task).unwrap();
    let mut data = puma.create_data();
    let q = [0.3, -0.5, 0.8, 0.4, 0.6, -0.2];
    let qd = [0.1; 6];

    // Joint-space model inputs.
    assert!(matches!(
        update_joint_space_model(&puma, &mut data, &q[..5], &qd),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut q_nan = q;
    q_nan[2] = f64::NAN;
    assert!(matches!(
        update_joint_space_model(&puma, &mut data, &q_nan, &qd),
        Err(OscError::NonFinite { index: 2, .. })
    ));
    update_joint_space_model(&puma, &mut data, &q, &qd).unwrap();
    td.update(&puma, &mut data).unwrap();

    // Per-cycle outputs and inputs of the wrong length or with NaN.
    let mut f = [0.0; 3];
    let mut tau = [0.0; 6];
    assert!(matches!(
        td.decoupling_force(&[1.0; 2], &mut f),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        td.decoupling_force(&[1.0, f64::NAN, 0.0], &mut f),
        Err(OscError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        td.decoupling_force(&[1.0; 3], &mut [0.0; 4]),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        td.joint_torque(&[1.0; 6], &mut tau),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        td.joint_torque(&[1.0, 2.0, f64::INFINITY], &mut tau),
        Err(OscError::NonFinite { .. })
    ));
    assert!(matches!(
        td.joint_torque(&[1.0; 3], &mut [0.0; 5]),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        td.add_null_space_torque(&[1.0; 3], &mut tau),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        td.add_null_space_torque(&[f64::NAN; 6], &mut tau),
        Err(OscError::NonFinite { .. })
    ));
    assert!(matches!(
        td.null_space_projector(&mut DMatrix::zeros(6, 5)),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut eig = [0.0; 2];
    assert!(matches!(
        td.inertia_inverse_eigenvalues(&mut eig),
        Err(OscError::DimensionMismatch { .. })
    ));

    // A workspace of another model; a task model of another model.
    let panda = load_model_file("panda.urdf");
    let mut panda_data = panda.create_data();
    assert!(matches!(
        td.update(&puma, &mut panda_data),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    update_joint_space_model(&panda, &mut panda_data, &[0.1; 7], &[0.0; 7]).unwrap();
    assert!(matches!(
        td.update(&panda, &mut panda_data),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    // Same dof, fewer frames: the Panda's `hand_tcp` does not exist by that id without the hand.
    let panda_tcp = Task::new(&panda, "hand_tcp", TaskSelection::Pose).unwrap();
    let mut td_tcp = TaskDynamics::new(&panda, panda_tcp).unwrap();
    let nohand = load_model_file("panda_nohand.urdf");
    assert!(nohand.frames().len() <= panda_tcp.frame.0);
    let mut nohand_data = nohand.create_data();
    update_joint_space_model(&nohand, &mut nohand_data, &[0.1; 7], &[0.0; 7]).unwrap();
    assert!(matches!(
        td_tcp.update(&nohand, &mut nohand_data),
        Err(OscError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        TaskDynamics::new(
            &puma,
            Task {
                frame: FrameId(99),
                selection: TaskSelection::Pose
            }
        ),
        Err(OscError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        Task::new(&puma, "no_such_frame", TaskSelection::Pose),
        Err(OscError::UnknownFrame(_))
    ));

    // Custom Jacobians of the wrong size, with NaN, or with a wrong bias length.
    let good = DMatrix::from_element(3, 6, 0.1) + DMatrix::identity(3, 6);
    td.update_with_jacobian(&puma, &data, good.as_view(), &[0.0; 3])
        .unwrap();
    for bad in [
        DMatrix::zeros(6, 6),
        DMatrix::zeros(3, 7),
        DMatrix::zeros(2, 6),
    ] {
        assert!(matches!(
            td.update_with_jacobian(&puma, &data, bad.as_view(), &[0.0; 3]),
            Err(OscError::DimensionMismatch { .. })
        ));
    }
    let mut nan = good.clone();
    nan[(1, 4)] = f64::NAN;
    assert!(matches!(
        td.update_with_jacobian(&puma, &data, nan.as_view(), &[0.0; 3]),
        Err(OscError::NonFinite { .. })
    ));
    assert!(matches!(
        td.update_with_jacobian(&puma, &data, good.as_view(), &[0.0; 6]),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        td.update_with_jacobian(&puma, &data, good.as_view(), &[0.0, f64::NAN, 0.0]),
        Err(OscError::NonFinite { .. })
    ));

    // Inversion policy and task directions.
    for threshold in [0.0, 1.0, -1e-3, f64::NAN] {
        assert!(matches!(
            TaskDynamics::new(&puma, task)
                .unwrap()
                .with_policy(InversionPolicy::Damped { threshold }),
            Err(OscError::InvalidArgument { .. })
        ));
    }
    assert!(TaskSelection::directions(&[]).is_err());
    assert!(TaskSelection::directions(&[Vector6::x(); 7]).is_err());
    assert!(matches!(
        TaskSelection::directions(&[Vector6::x(), Vector6::new(1.0, 1.0, 0.0, 0.0, 0.0, 0.0)]),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        TaskSelection::directions(&[Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0)]),
        Err(OscError::NonFinite { .. })
    ));
}
