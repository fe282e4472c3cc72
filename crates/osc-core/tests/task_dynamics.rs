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
use osc_core::operational::christoffel_force::{
    ChristoffelForceWorkspace, coriolis_centrifugal_force_coefficients,
    coriolis_centrifugal_force_from_coefficients,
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
        .with_gravity_acceleration(Vector3::new(0.0, -9.81, 0.0))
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
    let cond = td.update(model, &data).unwrap();
    assert!(
        !cond.regularized,
        "regular state treated as singular: {cond:?}"
    );
}

fn lambda_of(td: &TaskDynamics) -> DMatrix<f64> {
    td.inertia().into_owned()
}

/// The unit scaling of Λ⁻¹ (m × m) of `task` documented by `TaskDynamics`: S = W Λ⁻¹ W with
/// one weight per unit block. With ℓ_i = |a_v|² the linear share of selection row i
/// (1 for a linear row, 0 for an angular one), mean_v = Σ ℓ_i Λ⁻¹_ii / Σ ℓ_i and
/// mean_ω = Σ (1 − ℓ_i) Λ⁻¹_ii / Σ (1 − ℓ_i) (the plain means over the linear and the angular
/// rows when no row mixes both; 0 for an empty block), and
/// w_i = (ℓ_i mean_v + (1 − ℓ_i) mean_ω)^(-1/2), or 1 where that is not positive.
/// Returns (S, w). Computed from the task's selection matrix, not by the library.
fn unit_scaled(lambda_inv: &DMatrix<f64>, task: &Task) -> (DMatrix<f64>, DVector<f64>) {
    let m = lambda_inv.nrows();
    assert_eq!(m, task.dim());
    let sel = selection_matrix(task);
    let linear: Vec<f64> = (0..m)
        .map(|i| sel.row(i).columns(0, 3).norm_squared())
        .collect();
    let mean = |share: &dyn Fn(usize) -> f64| {
        let (sum, count) = (0..m).fold((0.0, 0.0), |(s, c), i| {
            (s + share(i) * lambda_inv[(i, i)], c + share(i))
        });
        if count > 0.0 && sum > 0.0 {
            sum / count
        } else {
            0.0
        }
    };
    let mean_v = mean(&|i| linear[i]);
    let mean_w = mean(&|i| 1.0 - linear[i]);
    let w = DVector::from_fn(m, |i, _| {
        let d = linear[i] * mean_v + (1.0 - linear[i]) * mean_w;
        if d > 0.0 { 1.0 / d.sqrt() } else { 1.0 }
    });
    let s = DMatrix::from_fn(m, m, |i, j| w[i] * lambda_inv[(i, j)] * w[j]);
    (s, w)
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

/// `update_kinematics` then `update_dynamics` is `update`, bit for bit, on every case; and the
/// kinematic stage alone gives J and J̇q̇ while leaving Λ of the previous state in place.
#[test]
fn staged_update_equals_update() {
    for (name, model, task) in all_cases() {
        let mut whole = TaskDynamics::new(&model, task).unwrap();
        let mut staged = TaskDynamics::new(&model, task).unwrap();
        let mut data = model.create_data();
        let states = regular_states(&model, &task, 6, 23);
        for (k, (q, qd)) in states.iter().enumerate() {
            update_joint_space_model(&model, &mut data, q, qd).unwrap();
            let a = whole.update(&model, &data).unwrap();
            let before = staged.inertia().into_owned();
            staged.update_kinematics(&model, &data).unwrap();
            assert_eq!(staged.jacobian(), whole.jacobian(), "{name}: J");
            assert_eq!(
                staged.bias_acceleration(),
                whole.bias_acceleration(),
                "{name}: J̇q̇"
            );
            assert_eq!(staged.inertia().into_owned(), before, "{name}: Λ untouched");
            let b = staged.update_dynamics(&model, &data).unwrap();
            assert_eq!(a, b, "{name}: conditioning");
            assert_eq!(staged.inertia(), whole.inertia(), "{name} state {k}: Λ");
            assert_eq!(
                staged.dynamically_consistent_inverse(),
                whole.dynamically_consistent_inverse(),
                "{name}: J̄"
            );
            assert_eq!(
                staged.coriolis_centrifugal_force(),
                whole.coriolis_centrifugal_force(),
                "{name}: μ"
            );
            assert_eq!(staged.gravity_force(), whole.gravity_force(), "{name}: p");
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
            td.update(&model, &data).unwrap();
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
                * (dvec(&f) - td.coriolis_centrifugal_force() - td.gravity_force());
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
            td.update(&model, &data).unwrap();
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
        let mut ws = ChristoffelForceWorkspace::new(&model);
        let mut coefficients = DMatrix::zeros(m, pairs);
        let mut products = vec![0.0; pairs];
        let mut mu_christoffel = DVector::zeros(m);
        for (q, qd) in regular_states(&model, &task, 15, 61) {
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            td.update(&model, &data).unwrap();
            let mu = td.coriolis_centrifugal_force().clone();
            let p = td.gravity_force().clone();
            let ctx = format!("{name} q = {q:?}");
            coriolis_centrifugal_force_coefficients(
                &model,
                &mut data,
                &mut ws,
                &td,
                &q,
                &mut coefficients,
            )
            .unwrap();
            coriolis_centrifugal_force_from_coefficients(
                &coefficients,
                &qd,
                &mut products,
                &mut mu_christoffel,
            )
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
            td.update(&model, &data).unwrap();
            worst.check(
                "μ(2q̇) − 4μ(q̇)",
                (td.coriolis_centrifugal_force() - &mu * 4.0).amax()
                    / (4.0 * mu_scale.max(mu.amax())),
                1e-11,
                &ctx,
            );
            worst.check(
                "p independent of q̇",
                (td.gravity_force() - &p).amax() / p.amax().max(1e-6),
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
    td.update(&model, &data).unwrap();
    assert!(td.coriolis_centrifugal_force().amax() < 1e-14);
    assert!(td.gravity_force().amax() < 1e-12, "{}", td.gravity_force());
    update_joint_space_model(&model, &mut data, &q, &[1.0, -2.0, 0.5]).unwrap();
    td.update(&model, &data).unwrap();
    assert!(td.coriolis_centrifugal_force().amax() > 1e-2);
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
            td.update(&model, &data).unwrap();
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
        && td
            .coriolis_centrifugal_force()
            .iter()
            .all(|v| v.is_finite())
        && td.gravity_force().iter().all(|v| v.is_finite())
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
        let cond = damped.update(model, &data).unwrap();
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
        match exact.update(model, &data) {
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
/// threshold is below σ_min/σ_max of the unit-scaled S = W Λ⁻¹ W the damped Λ is the exact one.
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
        exact.update(&model, &data).unwrap();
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
            let cond = damped.update(&model, &data).unwrap();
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

/// The damped Λ is the documented function of Λ⁻¹: with the unit scaling S = W Λ⁻¹ W (one
/// weight per unit block, `unit_scaled`, formed here independently of the library), and S = V diag(σ) Vᵀ (nalgebra's eigen-decomposition of S formed
/// from the dense J A⁻¹ Jᵀ), Λ = W V diag(σ/(σ² + ε²)) Vᵀ W with ε² = max(0, σ0² − σ̂_min²),
/// σ0 = threshold · ‖S‖_F, σ̂_min = 1/‖S⁻¹‖_F (0 at the singularity); where ε = 0, Λ is the
/// exact inverse and is not flagged as regularised. Near and at the PUMA wrist singularity
/// and at the stretched 3R arm.
#[test]
fn damped_inertia_is_the_damped_least_squares_inverse() {
    let mut worst = Worst::new();
    let puma = load_model_file("puma560_akb.urdf");
    let puma_task = Task::new(&puma, "flange", TaskSelection::Pose).unwrap();
    let (planar, planar_task) = planar_3r();
    let cases: Vec<(&Model, Task, Vec<f64>)> = vec![
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 1e-1, -0.2]),
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 1e-2, -0.2]),
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 1e-3, -0.2]),
        (&puma, puma_task, vec![0.3, -0.5, 0.8, 0.4, 0.0, -0.2]),
        (&planar, planar_task, vec![0.7, 1e-3, 0.0]),
        (&planar, planar_task, vec![0.7, 1e-5, 0.0]),
        (&planar, planar_task, vec![0.0, 0.0, 0.0]),
    ];
    let (mut damped_cases, mut exact_cases) = (0, 0);
    for (model, task, q) in cases {
        let mut data = model.create_data();
        update_joint_space_model(model, &mut data, &q, &vec![0.1; q.len()]).unwrap();
        let mut a_data = model.create_data();
        let a = mass_matrix(model, &mut a_data, &q).unwrap().clone();
        let j = reference_jacobian(model, &task, &q);
        let lambda_inv = &j * a.try_inverse().unwrap() * j.transpose();
        let (scaled, w) = unit_scaled(&lambda_inv, &task);
        let w_inv = &DMatrix::from_diagonal(&w.map(|v| 1.0 / v));
        let w = DMatrix::from_diagonal(&w);
        let eig = scaled.clone().symmetric_eigen();
        let sigma_max = scaled.norm();
        let sigma_min = scaled
            .clone()
            .cholesky()
            .map_or(0.0, |c| 1.0 / c.inverse().norm());
        for threshold in [1e-2, 1e-4, 1e-6] {
            let mut td = TaskDynamics::new(model, task)
                .unwrap()
                .with_policy(InversionPolicy::Damped { threshold })
                .unwrap();
            let cond = td.update(model, &data).unwrap();
            let sigma0 = threshold * sigma_max;
            let eps2 = (sigma0 * sigma0 - sigma_min * sigma_min).max(0.0);
            let ctx = format!("q = {q:?}, threshold {threshold}, {cond:?}");
            if eps2 == 0.0 {
                assert!(!cond.regularized, "{ctx}");
                worst.check(
                    "Λ vs W S⁻¹ W where ε = 0",
                    rel(
                        &lambda_of(&td),
                        &(&w * scaled.clone().try_inverse().unwrap() * &w),
                        0.0,
                    ),
                    1e-7,
                    &ctx,
                );
                exact_cases += 1;
                continue;
            }
            assert!(cond.regularized, "{ctx}");
            let damped = eig
                .eigenvalues
                .map(|s| s.max(0.0) / (s.max(0.0).powi(2) + eps2));
            let reference =
                &eig.eigenvectors * DMatrix::from_diagonal(&damped) * eig.eigenvectors.transpose();
            // Compared in the scaled space: W⁻¹ Λ W⁻¹ = V diag(σ/(σ² + ε²)) Vᵀ. The function
            // f(σ) = σ/(σ² + ε²) has |f'| ≤ 1/ε², so (Frobenius norm, symmetric arguments) f(S)
            // moves by at most ‖δS‖_F/ε² when S does: δS is the rounding difference between
            // the library's sparse Λ⁻¹ and the dense one, plus that of the eigensolver. At the
            // singularity this is the only error left (σ_min of S is rounding noise).
            let lambda_scaled = w_inv * lambda_of(&td) * w_inv;
            let (scaled_td, _) = unit_scaled(&td.inertia_inverse().into_owned(), &task);
            let rounding = ((&scaled_td - &scaled).norm() + 8.0 * f64::EPSILON * sigma_max) / eps2;
            let scale = reference.amax();
            worst.check(
                "damped W⁻¹ΛW⁻¹ vs V diag(σ/(σ² + ε²)) Vᵀ (tolerance 1e-7 + rounding allowance)",
                (&lambda_scaled - &reference).amax() / scale,
                1e-7 + rounding / scale,
                &format!("{ctx}, rounding allowance {:.1e}", rounding / scale),
            );
            damped_cases += 1;
        }
    }
    eprintln!("{damped_cases} damped and {exact_cases} exact (ε = 0) cases");
    assert!(
        damped_cases >= 15 && exact_cases >= 3,
        "the cases must cover both paths: {damped_cases} damped, {exact_cases} exact"
    );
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
        let cond = td.update(&model, &data).unwrap();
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

/// The reported conditioning refers to the unit-scaled S = W Λ⁻¹ W (one weight per unit block,
/// `unit_scaled`, formed here from `inertia_inverse()` and the selection, not by the library): while S has a Cholesky factor
/// `reciprocal_condition_estimate` is a lower bound of σ_min/σ_max of S within a factor m
/// (1/(‖S⁻¹‖_F ‖S‖_F)), on the exact and on the damped inverse; where the eigen-decomposition
/// was computed it is σ_min/σ_max of S itself, with `eigenvalue_range` = (σ_min, σ_max) of S
/// (see the singular configurations test). Checked against nalgebra's eigenvalues at random
/// states and along q5 → 0 at the PUMA wrist, which crosses from the exact to the damped
/// inverse.
#[test]
fn conditioning_estimate_bounds_the_reciprocal_condition_number() {
    let mut worst = Worst::new();
    let mut check = |name: &str, td: &TaskDynamics, cond: TaskConditioning| {
        let (scaled, _) = unit_scaled(&td.inertia_inverse().into_owned(), td.task());
        let norm = scaled.norm();
        let eig = scaled.symmetric_eigen().eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        let rcond = lo / hi;
        // Near the singularity σ_min is at the rounding level: the eigensolver (and the order
        // of the scaling's products) moves it by a few ε_mach ‖S‖_F.
        let slack = 8.0 * f64::EPSILON * norm / hi;
        let estimate = cond.reciprocal_condition_estimate;
        let ctx = format!("{name}: {cond:?}, σ(S) = ({lo:e}, {hi:e})");
        match cond.eigenvalue_range {
            None => {
                assert!(
                    estimate <= rcond * (1.0 + 1e-9) + slack,
                    "{ctx}: not a lower bound"
                );
                worst.check(
                    "rcond / (m · estimate) (Cholesky path)",
                    (rcond - slack) / (td.dim() as f64 * estimate),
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
            let cond = td.update(&model, &data).unwrap();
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
        let cond = td.update(&model, &data).unwrap();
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
                td.update(&model, &data).unwrap();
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
    td.update(&puma, &data).unwrap();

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
        td.update(&puma, &panda_data),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    update_joint_space_model(&panda, &mut panda_data, &[0.1; 7], &[0.0; 7]).unwrap();
    assert!(matches!(
        td.update(&panda, &panda_data),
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
        td_tcp.update(&nohand, &nohand_data),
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

// ---------------------------------------------------------------------------------------------
// Unit invariance of the inversion policy (unit-block scaling)
// ---------------------------------------------------------------------------------------------

/// The URDF `xml` with every length multiplied by `s` and every mass by `mu` (origins, hence
/// joint placements and centres of mass, by s; masses by μ; inertia tensors by μ s²; angles
/// unchanged): the same robot in other length and mass units. (The files scaled here have no
/// rotor inertias, which would scale by μ s² too.)
fn scale_urdf_units(xml: &str, s: f64, mu: f64) -> String {
    assert!(
        !xml.contains("transmission"),
        "rotor inertias are not scaled"
    );
    let mut text = xml.to_string();
    let prefixes = [
        ("<origin xyz=\"", s),
        ("<mass value=\"", mu),
        ("ixx=\"", mu * s * s),
        ("ixy=\"", mu * s * s),
        ("ixz=\"", mu * s * s),
        ("iyy=\"", mu * s * s),
        ("iyz=\"", mu * s * s),
        ("izz=\"", mu * s * s),
    ];
    for (prefix, factor) in prefixes {
        let mut out = String::with_capacity(text.len());
        let mut rest = text.as_str();
        while let Some(start) = rest.find(prefix) {
            let (head, tail) = rest.split_at(start + prefix.len());
            let end = tail.find('"').expect("unterminated attribute");
            let values: Vec<String> = tail[..end]
                .split_whitespace()
                .map(|v| format!("{:e}", v.parse::<f64>().unwrap() * factor))
                .collect();
            out.push_str(head);
            out.push_str(&values.join(" "));
            rest = &tail[end..];
        }
        out.push_str(rest);
        text = out;
    }
    text
}

/// σ_max/σ_min of the 6 × n basic Jacobian J0 of `frame` (SI units, rows [v; ω]).
fn jacobian_condition_number(model: &Model, frame: FrameId, q: &[f64]) -> f64 {
    let mut data = model.create_data();
    let j0 = frame_jacobian(model, &mut data, q, frame).unwrap();
    let s = DMatrix::from_column_slice(6, model.dof(), j0.as_slice())
        .svd(false, false)
        .singular_values;
    s.max() / s.min()
}

/// `count` seeded UR5 configurations (q within ±π) far from every singularity of the flange
/// pose: cond(J0) < 100.
fn ordinary_ur5_poses(model: &Model, frame: FrameId, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let q = rng.vector(6, PI);
        if jacobian_condition_number(model, frame, &q) < 100.0 {
            out.push(q);
        }
    }
    out
}

/// The inversion policy is invariant to the choice of units, which rescales all linear rows of
/// the task by one factor and all angular rows by another, on the regular, the damped and the
/// singular path. With lengths × s and masses × μ (inertias × μ s², angles unchanged), J's
/// linear rows scale by s and A by μ s², so Λ⁻¹ becomes D Λ⁻¹ D / (μ s²) with
/// D = diag(s, s, s, 1, 1, 1) (linear rows × μ^(-1/2), angular rows × (μ s²)^(-1/2)), and Λ
/// must become μ s² D⁻¹ Λ D⁻¹, with the same `regularized` flag and the same
/// reciprocal-condition estimate. Two unit systems for the UR5:
/// * millimetres and kilograms (s = 1000, μ = 1): the angular block of Λ⁻¹ shrinks by 10⁶
///   relative to the linear one;
/// * inches and grams (s = 1/0.0254, μ = 1000): both blocks rescale, by different factors.
///
/// (Row scales of a caller-supplied Jacobian D J are no longer checked: their units are
/// unknown to `update_with_jacobian`, W = I there, and an arbitrary D changes the conditioning
/// of S on purpose. A change of units is the row rescaling the block weights must absorb.)
///
/// States: ordinary poses (cond(J0) < 100), the wrist near (q5 = 10⁻², 10⁻³, where the default
/// policy damps) and at its singularity (q5 = 0). An unscaled conditioning test fails this.
#[test]
fn inversion_is_invariant_to_units_and_to_row_scales() {
    let xml = std::fs::read_to_string(support::model_files::model_path("ur5.urdf")).unwrap();
    let metres = Model::from_urdf_str(&xml).unwrap();
    let task = Task::new(&metres, "tool0", TaskSelection::Pose).unwrap();
    let systems: Vec<(&str, f64, f64, Model)> =
        [("mm, kg", 1000.0, 1.0), ("in, g", 1.0 / 0.0254, 1000.0)]
            .into_iter()
            .map(|(name, s, mu)| {
                (
                    name,
                    s,
                    mu,
                    Model::from_urdf_str(&scale_urdf_units(&xml, s, mu)).unwrap(),
                )
            })
            .collect();
    let mut states = ordinary_ur5_poses(&metres, task.frame, 4, 5);
    for q5 in [1e-2, 1e-3, 0.0] {
        states.push(vec![0.3, -1.0, 1.2, 0.4, q5, -0.2]);
    }
    let mut worst = Worst::new();
    let mut regularized = 0;
    for q in &states {
        let qd = [0.1; 6];
        let mut data = metres.create_data();
        update_joint_space_model(&metres, &mut data, q, &qd).unwrap();
        let mut td = TaskDynamics::new(&metres, task).unwrap();
        let cond = td.update(&metres, &data).unwrap();
        let lambda = lambda_of(&td);
        regularized += usize::from(cond.regularized);
        // Λ is as sensitive to the rounding of Λ⁻¹ as cond(S) on the exact path and 1/ε
        // (ε = 10⁻⁶ ‖S‖_F) on the damped one: the tolerance is relative to that conditioning
        // (from 3·10⁻⁸ at the ordinary poses to 10⁻⁵ at the singularity).
        let tolerance = 1e-11 / cond.reciprocal_condition_estimate.max(1e-6);
        for (name, s, mu, scaled) in &systems {
            let (s, mu) = (*s, *mu);
            let d = [s, s, s, 1.0, 1.0, 1.0];
            let scaled_task = Task::new(scaled, "tool0", TaskSelection::Pose).unwrap();
            let mut data_u = scaled.create_data();
            update_joint_space_model(scaled, &mut data_u, q, &qd).unwrap();
            let mut td_u = TaskDynamics::new(scaled, scaled_task).unwrap();
            let cond_u = td_u.update(scaled, &data_u).unwrap();
            let ctx = format!("q = {q:?}: SI {cond:?}, {name} {cond_u:?}");
            assert_eq!(cond.regularized, cond_u.regularized, "{ctx}");
            worst.check(
                "reciprocal-condition estimate, other units vs SI",
                (cond_u.reciprocal_condition_estimate - cond.reciprocal_condition_estimate).abs(),
                1e-12 + 1e-9 * cond.reciprocal_condition_estimate,
                &ctx,
            );
            let expected =
                DMatrix::from_fn(6, 6, |i, j| mu * s * s * lambda[(i, j)] / (d[i] * d[j]));
            worst.check(
                "Λ in other units vs μ s² D⁻¹ Λ D⁻¹ (relative to the conditioning)",
                rel(&lambda_of(&td_u), &expected, 0.0),
                tolerance,
                &ctx,
            );
        }
    }
    assert!(
        regularized >= 2 && regularized < states.len(),
        "the states must cover the exact and the damped inverse ({regularized} damped)"
    );
}

/// The default policy does not damp ordinary UR5 poses: at 20 seeded configurations far from
/// the singularities (cond(J0) < 100) the flange pose task is not regularised and Λ is the
/// dense (J A⁻¹ Jᵀ)⁻¹; the wrist singularity (q5 = 0, axes 4 and 6 parallel) still is
/// regularised, at several arm configurations, with a finite Λ. The unscaled test
/// 1/(‖Λ‖_F ‖Λ⁻¹‖_F) < 10⁻⁶ would have damped some of the ordinary poses (checked, so that the
/// sample exercises the unit-mixing problem the unit-block scaling removes).
#[test]
fn default_policy_leaves_ordinary_ur5_poses_exact_and_damps_the_wrist_singularity() {
    let model = load_model_file("ur5.urdf");
    let task = Task::new(&model, "tool0", TaskSelection::Pose).unwrap();
    let mut data = model.create_data();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    let mut worst = Worst::new();
    let (mut unscaled_damped, mut smallest_estimate) = (0, f64::INFINITY);
    let poses = ordinary_ur5_poses(&model, task.frame, 20, 71);
    for q in &poses {
        update_joint_space_model(&model, &mut data, q, &[0.0; 6]).unwrap();
        let cond = td.update(&model, &data).unwrap();
        let ctx = format!("q = {q:?}: {cond:?}");
        assert!(!cond.regularized, "ordinary pose damped: {ctx}");
        smallest_estimate = smallest_estimate.min(cond.reciprocal_condition_estimate);
        let reference = dense(&model, &task, q).lambda;
        worst.check(
            "Λ vs dense (J A⁻¹ Jᵀ)⁻¹ at ordinary poses",
            rel(&lambda_of(&td), &reference, 0.0),
            1e-9,
            &ctx,
        );
        let lambda_inv = td.inertia_inverse().into_owned();
        unscaled_damped += usize::from(1.0 / (lambda_inv.norm() * reference.norm()) < 1e-6);
    }
    eprintln!(
        "{} ordinary poses: smallest scaled estimate {smallest_estimate:.2e}; the unscaled \
         test would damp {unscaled_damped}",
        poses.len()
    );
    assert!(
        unscaled_damped > 0,
        "no pose of the sample exercises the unit mixing"
    );
    for arm in [
        [0.3, -1.0, 1.2, 0.4, 0.0, -0.2],
        [-1.1, -2.0, 0.7, 2.5, 0.0, 1.3],
        [2.0, -0.6, -1.5, -0.9, 0.0, 0.4],
    ] {
        update_joint_space_model(&model, &mut data, &arm, &[0.0; 6]).unwrap();
        let cond = td.update(&model, &data).unwrap();
        assert!(
            cond.regularized,
            "wrist singularity at {arm:?} not damped: {cond:?}"
        );
        assert!(all_finite(&td), "{arm:?}: non-finite model");
        assert!(
            cond.reciprocal_condition_estimate <= 1e-12,
            "{arm:?}: {cond:?}"
        );
    }
}

/// A task row that is zero up to rounding (the stretched planar 3R arm pointing along y,
/// q1 = π/2: the y row of J is cos(π/2)-level noise) is not scaled up to a well-conditioned
/// unit direction (the Jacobi scaling floors the diagonal of Λ⁻¹ at ε_mach times its largest
/// entry): the model is regularised, Λ stays of the size of the arm pointing along x (q1 = 0,
/// where that row is exactly zero; without the floor max |Λ| ≈ 2·10³¹), and along the
/// achievable direction it is that arm's Λ with x and y exchanged. The same for a custom
/// Jacobian whose second row is rounding noise (10⁻¹⁷ relative).
///
/// (The entries coupling the noise row are not the pseudo-inverse's: with the floor δ they are
/// of relative size (row ratio)/δ = O(1), see the ignored test below.)
#[test]
fn rounding_level_task_rows_stay_singular() {
    let (model, task) = planar_3r();
    let mut data = model.create_data();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    update_joint_space_model(&model, &mut data, &[0.0; 3], &[0.0; 3]).unwrap();
    let cond = td.update(&model, &data).unwrap();
    assert!(cond.regularized, "{cond:?}");
    let along_x = lambda_of(&td);
    update_joint_space_model(&model, &mut data, &[PI / 2.0, 0.0, 0.0], &[0.0; 3]).unwrap();
    let cond = td.update(&model, &data).unwrap();
    let noise = td.jacobian().row(1).amax() / td.jacobian().row(0).amax();
    assert!(
        noise > 0.0 && noise < 1e-15,
        "the y row must be rounding noise: {noise:e}"
    );
    assert!(cond.regularized, "{cond:?}");
    let along_y = lambda_of(&td);
    let ctx = format!("{cond:?}, Λ(q1 = π/2) = {along_y}, Λ(q1 = 0) = {along_x}");
    assert!(along_y.amax() <= 10.0 * along_x.amax(), "{ctx}");
    let mut worst = Worst::new();
    worst.check(
        "Λ_xx at q1 = π/2 vs Λ_yy at q1 = 0",
        (along_y[(0, 0)] - along_x[(1, 1)]).abs() / along_x[(1, 1)],
        1e-9,
        &ctx,
    );

    update_joint_space_model(&model, &mut data, &[0.3, 0.4, 0.5], &[0.0; 3]).unwrap();
    let j = DMatrix::from_row_slice(2, 3, &[1.0, 0.5, 0.2, 1e-17, -3e-17, 2e-17]);
    let cond = td
        .update_with_jacobian(&model, &data, j.as_view(), &[0.0; 2])
        .unwrap();
    assert!(cond.regularized, "{cond:?}");
    assert!(all_finite(&td));
}

/// Regression test for a defect of the former per-row (Jacobi) scaling, fixed by one scale
/// per unit block (linear and angular rows): a per-row W normalised away a near-singular
/// direction lying along a task axis, and a singular direction close to (not on) a task axis
/// made cond(W) unbounded.
/// * PUMA pose task at qz with the wrist straightening (q5 = 10⁻⁴ … 10⁻⁸, σ_min/σ_max of Λ⁻¹
///   from 2·10⁻⁹ to 10⁻¹⁶): the scaled estimate stays at 0.085, nothing is damped and Λ grows
///   like 1/q5², to 4·10¹⁵; required here: max |Λ| at most 100 times its value at q5 = 10⁻².
/// * Stretched planar 3R arm at q1 = 10⁻⁴ (xy task, units homogeneous): the damped Λ is the
///   W-weighted generalized inverse, and the command of a unit acceleration along the arm (the
///   lost direction) yields Λ⁻¹ Λ a of 5000 m/s² across it; required here: no amplification,
///   ‖Λ⁻¹ Λ a‖ ≤ ‖a‖ (true of V diag(σ²/(σ² + ε²)) Vᵀ for any rotation-covariant damping).
#[test]
fn near_singularities_along_a_task_axis_are_damped_without_amplification() {
    let model = load_model_file("puma560_akb.urdf");
    let task = Task::new(&model, "flange", TaskSelection::Pose).unwrap();
    let mut data = model.create_data();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    let mut largest = |q5: f64| {
        update_joint_space_model(&model, &mut data, &[0.0, 0.0, 0.0, 0.0, q5, 0.0], &[0.0; 6])
            .unwrap();
        let cond = td.update(&model, &data).unwrap();
        (lambda_of(&td).amax(), cond)
    };
    let (reference, _) = largest(1e-2);
    for q5 in [1e-4, 1e-6, 1e-8] {
        let (size, cond) = largest(q5);
        assert!(
            size <= 100.0 * reference,
            "PUMA at qz, q5 = {q5:e}: max |Λ| {size:e} vs {reference:e} at q5 = 1e-2, {cond:?}"
        );
    }

    let (model, task) = planar_3r();
    let mut data = model.create_data();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    for q1 in [1e-4, 1e-2, 0.7] {
        update_joint_space_model(&model, &mut data, &[q1, 0.0, 0.0], &[0.0; 3]).unwrap();
        let cond = td.update(&model, &data).unwrap();
        let along_arm = DVector::from_column_slice(&[q1.cos(), q1.sin()]);
        let achieved = td.inertia_inverse().into_owned() * lambda_of(&td) * along_arm;
        assert!(
            achieved.norm() <= 1.0 + 1e-9,
            "3R stretched at q1 = {q1}: a unit command along the arm gives ẍ = {:?}, {cond:?}",
            achieved.as_slice()
        );
    }
}
