//! §5.1 of the notes: null-space potentials and torques, dynamic consistency of the null-space
//! projection (the 3R example of §5.1.4) and the combined dissipation of §5.1.3.

mod support;

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use osc_core::dynamics::{forward_dynamics, kinetic_energy, update_joint_space_model};
use osc_core::model::{JointKind, JointLimits, ModelBuilder};
use osc_core::operational::{Task, TaskDynamics, TaskSelection};
use osc_core::redundancy::{
    JointLimitPotential, NullSpacePotential, PosturePotential, PotentialSum, check_dissipation,
    dissipation_matrix, dissipative_torque, null_space_torque,
};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Data, Model, OscError};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::finite_difference::shifted;
use support::model_files::load_model_file;
use support::rng::{SplitMix64, UniformSource};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// A configuration inside the joint limits, `inset` of the range away from each limit.
fn random_configuration(model: &Model, rng: &mut impl UniformSource, inset: f64) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            let w = hi - lo;
            rng.uniform(lo + inset * w, hi - inset * w)
        })
        .collect()
}

/// Central finite-difference gradient of `potential`.
fn numeric_gradient(potential: &dyn NullSpacePotential, q: &[f64], h: f64) -> Vec<f64> {
    (0..q.len())
        .map(|k| {
            (potential.value(&shifted(q, k, h)) - potential.value(&shifted(q, k, -h))) / (2.0 * h)
        })
        .collect()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

#[test]
fn posture_gradient_matches_finite_differences() {
    let model = load_model_file("panda.urdf");
    let mut rng = SplitMix64(11);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let q = random_configuration(&model, &mut rng, 0.0);
        let posture = random_configuration(&model, &mut rng, 0.0);
        let stiffness: Vec<f64> = (0..7).map(|_| rng.uniform(0.0, 20.0)).collect();
        let v = PosturePotential::new(&posture, &stiffness).unwrap();
        let mut grad = vec![0.0; 7];
        v.gradient(&q, &mut grad);
        let numeric = numeric_gradient(&v, &q, 1e-5);
        worst = worst.max(max_abs_diff(&grad, &numeric) / max_abs(&grad).max(1.0));
        // V0 is zero at the posture and positive elsewhere.
        assert_eq!(v.value(&posture), 0.0);
        assert!(v.value(&q) > 0.0);
    }
    println!("posture potential: worst relative gradient error {worst:.2e}");
    assert!(worst < 1e-8, "{worst:e}");
    assert!(PosturePotential::new(&[0.0, 1.0], &[1.0, -1.0]).is_err());
    assert!(PosturePotential::new(&[0.0, 1.0], &[1.0]).is_err());
}

#[test]
fn joint_limit_gradient_matches_finite_differences() {
    let model = load_model_file("panda.urdf");
    let (margin, k) = (0.3, 7.0);
    let v = JointLimitPotential::new(&model, margin, k).unwrap();
    let mut rng = SplitMix64(12);
    let (mut worst, mut active) = (0.0f64, 0);
    for _ in 0..200 {
        // Anywhere from 0.2 rad beyond the lower limit to 0.2 rad beyond the upper one.
        let q: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| rng.uniform(j.limits.lower - 0.2, j.limits.upper + 0.2))
            .collect();
        // Central differences are exact for the piecewise quadratic unless a step crosses an
        // activation threshold (where V0 is only C¹): skip those samples.
        let h = 1e-5;
        let near_kink = (0..7).any(|i| {
            let (lo, hi) = v.free_zone(i).unwrap();
            (q[i] - lo).abs() < 2.0 * h || (q[i] - hi).abs() < 2.0 * h
        });
        if near_kink {
            continue;
        }
        let mut grad = vec![0.0; 7];
        v.gradient(&q, &mut grad);
        active += grad.iter().filter(|g| **g != 0.0).count();
        worst = worst.max(max_abs_diff(&grad, &numeric_gradient(&v, &q, h)));
    }
    println!("joint-limit potential: worst gradient error {worst:.2e}, {active} active terms");
    assert!(
        active > 100,
        "too few samples in the margin bands: {active}"
    );
    assert!(worst < 1e-8, "{worst:e}");
    // Zero in the free zone.
    let middle: Vec<f64> = model
        .joints()
        .iter()
        .map(|j| 0.5 * (j.limits.lower + j.limits.upper))
        .collect();
    assert_eq!(v.value(&middle), 0.0);
}

#[test]
fn joint_limit_potential_closed_form_and_unbounded_joints() {
    let mut b = ModelBuilder::new("three");
    let rod = SpatialInertia::from_com(
        1.0,
        Vector3::new(0.5, 0.0, 0.0),
        nalgebra::Matrix3::identity() * 0.1,
    )
    .unwrap();
    for i in 0..4 {
        let parent = if i == 0 { None } else { Some(i - 1) };
        b.add_joint(
            format!("j{i}"),
            JointKind::Revolute,
            parent,
            Transform::identity(),
            Vector3::z(),
            rod,
        )
        .unwrap();
    }
    let limits = |lower: f64, upper: f64| JointLimits {
        lower,
        upper,
        ..JointLimits::default()
    };
    b.set_limits(0, limits(-1.0, 1.0)).unwrap(); // bounded
    // joint 1: unbounded (default limits)
    b.set_limits(2, limits(0.5, f64::INFINITY)).unwrap(); // bounded below only
    b.set_limits(3, limits(-0.1, 0.1)).unwrap(); // narrower than two margins
    let model = b.build().unwrap();
    let (margin, k) = (0.2, 3.0);
    let v = JointLimitPotential::new(&model, margin, k).unwrap();
    assert_eq!(v.free_zone(1), Some((f64::NEG_INFINITY, f64::INFINITY)));
    assert_eq!(v.free_zone(2), Some((0.7, f64::INFINITY)));
    assert_eq!(v.free_zone(3), Some((0.0, 0.0)));
    // d = (0.95 − 0.8, 0, 0.4 − 0.7, 0.05 − 0): V = ½ k Σ d².
    let q = [0.95, 100.0, 0.4, 0.05];
    let expected = 0.5 * k * (0.15f64.powi(2) + 0.3f64.powi(2) + 0.05f64.powi(2));
    assert!(
        (v.value(&q) - expected).abs() < 1e-14,
        "{} vs {expected}",
        v.value(&q)
    );
    let mut grad = [0.0; 4];
    v.gradient(&q, &mut grad);
    let expected_grad = [k * 0.15, 0.0, -k * 0.3, k * 0.05];
    assert!(max_abs_diff(&grad, &expected_grad) < 1e-14, "{grad:?}");
    assert!(JointLimitPotential::new(&model, 0.0, 1.0).is_err());
    assert!(JointLimitPotential::new(&model, 0.1, -1.0).is_err());
}

#[test]
fn potential_sum_adds_values_and_gradients() {
    let model = load_model_file("panda.urdf");
    let mut rng = SplitMix64(13);
    let posture = random_configuration(&model, &mut rng, 0.1);
    let a = PosturePotential::uniform(&posture, 4.0).unwrap();
    let b = JointLimitPotential::new(&model, 0.4, 10.0).unwrap();
    let sum = PotentialSum::new()
        .with(a.clone())
        .unwrap()
        .with(b.clone())
        .unwrap();
    // Terms for different numbers of joints do not add up.
    let three = PosturePotential::uniform(&[0.0; 3], 1.0).unwrap();
    assert!(
        PotentialSum::new()
            .with(a.clone())
            .unwrap()
            .with(three.clone())
            .is_err()
    );
    assert_eq!(sum.len(), 2);
    for _ in 0..10 {
        let q = random_configuration(&model, &mut rng, -0.02);
        assert!((sum.value(&q) - a.value(&q) - b.value(&q)).abs() < 1e-12);
        let (mut gs, mut ga, mut gb) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
        sum.gradient(&q, &mut gs);
        a.gradient(&q, &mut ga);
        b.gradient(&q, &mut gb);
        let added: Vec<f64> = ga.iter().zip(&gb).map(|(x, y)| x + y).collect();
        assert!(max_abs_diff(&gs, &added) < 1e-12);
    }
}

/// −A(∇V0 + k_vq q̇) from the dense A of `data.joint_space.mass_matrix` (the function uses the LᵀDL factor).
fn reference_null_space_torque(
    data: &Data,
    potential: &dyn NullSpacePotential,
    k_vq: f64,
    q: &[f64],
    qd: &[f64],
) -> Vec<f64> {
    let mut g = vec![0.0; q.len()];
    potential.gradient(q, &mut g);
    let v = DVector::from_iterator(q.len(), g.iter().zip(qd).map(|(g, v)| g + k_vq * v));
    (-(&data.joint_space.mass_matrix * v)).as_slice().to_vec()
}

#[test]
fn null_space_torque_is_minus_a_times_gradient_plus_damping() {
    let mut rng = SplitMix64(14);
    let mut worst = 0.0f64;
    for file in [
        "panda.urdf",
        "branching_test.urdf",
        "planar_3r.urdf",
        "ur5.urdf",
    ] {
        let model = load_model_file(file);
        let n = model.dof();
        let mut data = model.create_data();
        for _ in 0..10 {
            let q = rng.vector(n, 1.5);
            let qd = rng.vector(n, 2.0);
            let posture = rng.vector(n, 1.0);
            let v = PosturePotential::uniform(&posture, 5.0).unwrap();
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            let mut out = vec![0.0; n];
            null_space_torque(&model, &data, &v, 3.0, &q, &qd, &mut out).unwrap();
            let reference = reference_null_space_torque(&data, &v, 3.0, &q, &qd);
            worst = worst.max(max_abs_diff(&out, &reference) / max_abs(&reference));
        }
        assert!(
            null_space_torque(
                &model,
                &data,
                &PotentialSum::new(),
                -1.0,
                &vec![0.0; n],
                &vec![0.0; n],
                &mut vec![0.0; n]
            )
            .is_err()
        );
        assert!(matches!(
            null_space_torque(
                &model,
                &data,
                &PotentialSum::new(),
                1.0,
                &vec![0.0; n],
                &vec![0.0; n],
                &mut vec![0.0; n + 1]
            ),
            Err(OscError::DimensionMismatch { .. })
        ));
        let other = PosturePotential::uniform(&vec![0.0; n + 1], 1.0).unwrap();
        let zeros = vec![0.0; n];
        let e = null_space_torque(
            &model,
            &data,
            &other,
            1.0,
            &zeros,
            &zeros,
            &mut vec![0.0; n],
        );
        assert!(
            matches!(e, Err(OscError::DimensionMismatch { .. })),
            "{e:?}"
        );
    }
    println!("null-space torque vs dense −A(∇V0 + k_vq q̇): worst relative error {worst:.2e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// The position task (x, y) of `ee` on the 3R arm of §5.1.4.
fn planar_task(model: &Model) -> Task {
    let selection = TaskSelection::directions(&[Vector6::x(), Vector6::y()]).unwrap();
    Task::new(model, "ee", selection).unwrap()
}

/// The pseudo-inverse null-space projector I − Jᵀ J⁺ᵀ = I − Jᵀ (J Jᵀ)⁻¹ J (§5.1.4).
fn pseudo_inverse_projector(j: &DMatrix<f64>) -> DMatrix<f64> {
    let n = j.ncols();
    let jjt_inv = (j * j.transpose()).try_inverse().unwrap();
    DMatrix::identity(n, n) - j.transpose() * jjt_inv * j
}

/// How a null-space torque changes the task acceleration: J (q̈(Γ + Γ_null) − q̈(Γ)), by ABA.
fn task_acceleration_change(
    model: &Model,
    data: &mut Data,
    j: &DMatrix<f64>,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    tau_null: &[f64],
) -> DVector<f64> {
    let without = forward_dynamics(model, data, q, qd, tau).unwrap().clone();
    let with: Vec<f64> = tau.iter().zip(tau_null).map(|(a, b)| a + b).collect();
    let with = forward_dynamics(model, data, q, qd, &with).unwrap().clone();
    j * (with - without)
}

#[test]
fn null_space_torque_is_dynamically_consistent_only_with_jbar() {
    let model = load_model_file("planar_3r.urdf");
    let mut data = model.create_data();
    let mut td = TaskDynamics::new(&model, planar_task(&model)).unwrap();
    let mut rng = SplitMix64(15);
    let (mut worst_jbar, mut least_pinv) = (0.0f64, f64::INFINITY);
    for _ in 0..50 {
        let q = vec![
            rng.uniform(-3.0, 3.0),
            rng.uniform(0.4, 2.6),
            rng.uniform(0.4, 2.6),
        ];
        let qd = rng.vector(3, 1.0);
        update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
        td.update(&model, &data).unwrap();
        let f_star = rng.vector(2, 1.0);
        let mut force = [0.0; 2];
        td.decoupling_force(&f_star, &mut force).unwrap();
        let mut tau = vec![0.0; 3];
        td.joint_torque(&force, &mut tau).unwrap();
        // Γ0 = −A ∇V0 (§5.1.4).
        let v = PosturePotential::uniform(&rng.vector(3, 2.0), 10.0).unwrap();
        let mut gamma0 = vec![0.0; 3];
        null_space_torque(&model, &data, &v, 0.0, &q, &qd, &mut gamma0).unwrap();
        let scale = max_abs(&gamma0);
        let mut jbar_null = vec![0.0; 3];
        td.add_null_space_torque(&gamma0, &mut jbar_null).unwrap();
        let j = td.jacobian().clone();
        let pinv_null = (pseudo_inverse_projector(&j) * DVector::from_column_slice(&gamma0))
            .as_slice()
            .to_vec();
        let d_jbar = task_acceleration_change(&model, &mut data, &j, &q, &qd, &tau, &jbar_null);
        let d_pinv = task_acceleration_change(&model, &mut data, &j, &q, &qd, &tau, &pinv_null);
        worst_jbar = worst_jbar.max(d_jbar.amax() / scale);
        least_pinv = least_pinv.min(d_pinv.amax() / scale);
    }
    println!(
        "3R, task acceleration change per unit null-space torque: J̄ {worst_jbar:.2e} (worst), \
         pseudo-inverse {least_pinv:.2e} (least)"
    );
    assert!(worst_jbar < 1e-12, "{worst_jbar:e}");
    assert!(least_pinv > 1e-4, "{least_pinv:e}");
}

/// Which null-space projection the §5.1.4 simulation uses.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Projection {
    DynamicallyConsistent,
    PseudoInverse,
}

/// The closed loop of §5.1.4 on the 3R arm: the end effector held at `x_goal` by operational
/// forces F = Λ(−k_p (x − x_goal) − k_v ẋ) + μ + p, and Γ0 = −A ∇V0 (no dissipation) projected
/// with `projection`. Returns q̈ at (q, q̇).
struct Section514 {
    model: Model,
    data: Data,
    td: TaskDynamics,
    potential: PosturePotential,
    x_goal: [f64; 2],
    projection: Projection,
}

impl Section514 {
    const KP: f64 = 100.0;
    const KV: f64 = 20.0;

    fn end_effector(&self) -> [f64; 2] {
        let p = self.data.frame_poses[self.td.task().frame.0].translation;
        [p.x, p.y]
    }

    fn acceleration(&mut self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        let (model, data) = (&self.model, &mut self.data);
        update_joint_space_model(model, data, q, qd).unwrap();
        self.td.update(model, data).unwrap();
        let p = data.frame_poses[self.td.task().frame.0].translation;
        let j = self.td.jacobian().clone();
        let xd = &j * DVector::from_column_slice(qd);
        let f_star = [
            -Self::KP * (p.x - self.x_goal[0]) - Self::KV * xd[0],
            -Self::KP * (p.y - self.x_goal[1]) - Self::KV * xd[1],
        ];
        let mut force = [0.0; 2];
        self.td.decoupling_force(&f_star, &mut force).unwrap();
        let mut tau = vec![0.0; 3];
        self.td.joint_torque(&force, &mut tau).unwrap();
        let mut gamma0 = vec![0.0; 3];
        null_space_torque(model, data, &self.potential, 0.0, q, qd, &mut gamma0).unwrap();
        match self.projection {
            Projection::DynamicallyConsistent => {
                self.td.add_null_space_torque(&gamma0, &mut tau).unwrap()
            }
            Projection::PseudoInverse => {
                let projected = pseudo_inverse_projector(&j) * DVector::from_column_slice(&gamma0);
                for (t, p) in tau.iter_mut().zip(projected.iter()) {
                    *t += p;
                }
            }
        }
        forward_dynamics(model, data, q, qd, &tau)
            .unwrap()
            .as_slice()
            .to_vec()
    }
}

/// One RK4 step of (q, q̇) with the control law evaluated at every stage (continuous-time
/// controller).
fn rk4_step(
    q: &mut [f64],
    qd: &mut [f64],
    h: f64,
    mut accel: impl FnMut(&[f64], &[f64]) -> Vec<f64>,
) {
    let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + s * y).collect()
    };
    let k1v = qd.to_vec();
    let k1a = accel(q, qd);
    let k2v = add(qd, &k1a, 0.5 * h);
    let k2a = accel(&add(q, &k1v, 0.5 * h), &k2v);
    let k3v = add(qd, &k2a, 0.5 * h);
    let k3a = accel(&add(q, &k2v, 0.5 * h), &k3v);
    let k4v = add(qd, &k3a, h);
    let k4a = accel(&add(q, &k3v, h), &k4v);
    for i in 0..q.len() {
        q[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        qd[i] += h / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
    }
}

/// Runs §5.1.4 for 3 s at 1 ms; returns the largest end-effector drift ‖x − x_goal‖ and the
/// range of q3 (how much the null-space oscillation moved the arm), and q3's range in the last
/// second (the oscillation is undamped).
fn run_section_5_1_4(projection: Projection) -> (f64, f64, f64) {
    let model = load_model_file("planar_3r.urdf");
    let mut data = model.create_data();
    let q0 = vec![0.3, 1.2, 1.0];
    update_joint_space_model(&model, &mut data, &q0, &[0.0; 3]).unwrap();
    let td = TaskDynamics::new(&model, planar_task(&model)).unwrap();
    let p0 = data.frame_poses[td.task().frame.0].translation;
    // The posture attracts the arm away from q0 along its self-motion.
    let potential = PosturePotential::uniform(&[-0.5, 1.6, 0.3], 20.0).unwrap();
    let mut sim = Section514 {
        model,
        data,
        td,
        potential,
        x_goal: [p0.x, p0.y],
        projection,
    };
    let (mut q, mut qd) = (q0.clone(), vec![0.0; 3]);
    let (h, steps) = (1e-3, 3000);
    let (mut drift, mut q3_min, mut q3_max) = (0.0f64, q0[2], q0[2]);
    let (mut late_min, mut late_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for step in 1..=steps {
        rk4_step(&mut q, &mut qd, h, |q, qd| sim.acceleration(q, qd));
        update_joint_space_model(&sim.model, &mut sim.data, &q, &qd).unwrap();
        let x = sim.end_effector();
        drift = drift.max(((x[0] - sim.x_goal[0]).powi(2) + (x[1] - sim.x_goal[1]).powi(2)).sqrt());
        q3_min = q3_min.min(q[2]);
        q3_max = q3_max.max(q[2]);
        if step > 2000 {
            late_min = late_min.min(q[2]);
            late_max = late_max.max(q[2]);
        }
    }
    (drift, q3_max - q3_min, late_max - late_min)
}

#[test]
fn section_5_1_4_null_space_oscillation_keeps_the_end_effector_only_with_jbar() {
    let (drift_jbar, range_jbar, late_jbar) = run_section_5_1_4(Projection::DynamicallyConsistent);
    let (drift_pinv, range_pinv, late_pinv) = run_section_5_1_4(Projection::PseudoInverse);
    println!(
        "§5.1.4, 3 s at 1 ms (RK4): end-effector drift with J̄ {drift_jbar:.3e} m (q3 range \
         {range_jbar:.2} rad, last second {late_jbar:.2}), with the pseudo-inverse \
         {drift_pinv:.3e} m (q3 range {range_pinv:.2}, last second {late_pinv:.2}); ratio {:.1e}",
        drift_pinv / drift_jbar
    );
    // The null-space motion is large and undamped in both runs, so the test is not vacuous.
    assert!(
        range_jbar > 0.5 && late_jbar > 0.3,
        "{range_jbar} {late_jbar}"
    );
    assert!(range_pinv > 0.3, "{range_pinv}");
    assert!(drift_jbar < 1e-6, "{drift_jbar:e}");
    assert!(
        drift_pinv > 100.0 * drift_jbar,
        "{drift_pinv:e} vs {drift_jbar:e}"
    );
}

/// Eigenvalues of A⁻¹D, i.e. of L⁻¹ D L⁻ᵀ with A = L Lᵀ (symmetric), in increasing order.
fn generalized_eigenvalues(d: &DMatrix<f64>, a: &DMatrix<f64>) -> Vec<f64> {
    let l = a.clone().cholesky().unwrap().l();
    let l_inv = l.try_inverse().unwrap();
    let m = &l_inv * d * l_inv.transpose();
    let m = (&m + m.transpose()) * 0.5;
    let mut e: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    e
}

#[test]
fn dissipation_matrix_is_positive_definite_exactly_when_both_gains_are_positive() {
    let model = load_model_file("panda.urdf");
    let n = model.dof();
    let mut data = model.create_data();
    let mut rng = SplitMix64(16);
    let mut worst_eig = 0.0f64;
    let mut worst_torque = 0.0f64;
    for selection in [TaskSelection::Position, TaskSelection::Pose] {
        let mut td =
            TaskDynamics::new(&model, Task::new(&model, "flange", selection).unwrap()).unwrap();
        let m = td.dim();
        for _ in 0..5 {
            let q = random_configuration(&model, &mut rng, 0.15);
            let qd = rng.vector(n, 1.0);
            update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            assert!(!td.update(&model, &data).unwrap().regularized);
            let mut d = DMatrix::zeros(n, n);
            let gains = [-1.0, 0.0, 0.5, 3.0];
            for &k_v in &gains {
                for &k_vq in &gains {
                    dissipation_matrix(&model, &data, &td, k_v, k_vq, &mut d).unwrap();
                    // A⁻¹D has exactly the eigenvalues k_v (m-fold) and k_vq ((n − m)-fold).
                    let eig = generalized_eigenvalues(&d, &data.joint_space.mass_matrix);
                    let mut expected: Vec<f64> = std::iter::repeat_n(k_v, m)
                        .chain(std::iter::repeat_n(k_vq, n - m))
                        .collect();
                    expected.sort_by(f64::total_cmp);
                    worst_eig = worst_eig.max(max_abs_diff(&eig, &expected));
                    // D ≻ 0 (smallest eigenvalue clearly positive) ⇔ check_dissipation accepts.
                    let dsym = (&d + d.transpose()) * 0.5;
                    let ev = dsym.symmetric_eigen().eigenvalues;
                    let positive_definite = ev.min() > 1e-9 * ev.amax();
                    assert_eq!(
                        positive_definite,
                        check_dissipation(k_v, k_vq).is_ok(),
                        "k_v = {k_v}, k_vq = {k_vq}, λ_min(D) = {:e}",
                        ev.min()
                    );
                    // Γ_dis = −k_v JᵀΛJ q̇ + Nᵀ(−k_vq A q̇) equals −D q̇ (the notes' algebra).
                    let mut tau = vec![0.0; n];
                    dissipative_torque(&model, &data, &td, k_v, k_vq, &qd, &mut tau).unwrap();
                    let expected = -(&d * DVector::from_column_slice(&qd));
                    worst_torque = worst_torque
                        .max(max_abs_diff(&tau, expected.as_slice()) / expected.amax().max(1e-3));
                }
            }
        }
    }
    println!(
        "dissipation: eigenvalues of A⁻¹D vs {{k_v, k_vq}} worst {worst_eig:.2e}; Γ_dis vs −D q̇ \
         worst relative {worst_torque:.2e}"
    );
    assert!(worst_eig < 1e-9, "{worst_eig:e}");
    assert!(worst_torque < 1e-10, "{worst_torque:e}");
    assert!(check_dissipation(f64::NAN, 1.0).is_err());
    assert!(check_dissipation(1.0, f64::INFINITY).is_err());
}

#[test]
fn combined_dissipation_brings_null_space_motion_of_the_panda_to_rest() {
    let model = load_model_file("panda.urdf");
    let n = model.dof();
    let mut data = model.create_data();
    let task = Task::new(&model, "flange", TaskSelection::Position).unwrap();
    let mut td = TaskDynamics::new(&model, task).unwrap();
    let (kp, k_v, k_vq) = (100.0, 20.0, 5.0);
    check_dissipation(k_v, k_vq).unwrap();
    let q0 = vec![0.2, -0.4, 0.3, -2.0, 0.2, 1.8, 0.5];
    // q̇0 = N q̇_rand: pure null-space velocity, J q̇0 = 0.
    let mut rng = SplitMix64(17);
    update_joint_space_model(&model, &mut data, &q0, &[0.0; 7]).unwrap();
    td.update(&model, &data).unwrap();
    let x0 = data.frame_poses[task.frame.0].translation;
    let jbar = td.dynamically_consistent_inverse().clone();
    let j = td.jacobian().clone();
    let null = DMatrix::identity(n, n) - &jbar * &j;
    let qd0 = null * DVector::from_vec(rng.vector(n, 1.0));
    // Scaled to a kinetic energy of 0.5 J.
    let t_unit = 0.5 * qd0.dot(&(&data.joint_space.mass_matrix * &qd0));
    let qd0: Vec<f64> = (qd0 * (0.5 / t_unit).sqrt()).as_slice().to_vec();
    assert!((&j * DVector::from_column_slice(&qd0)).amax() < 1e-12);

    // Γ = Jᵀ(Λ(−k_p e) + μ + p) + Γ_dis + Nᵀ g: the task PD with dissipation −k_v Λ ẋ, the
    // null-space damping −k_vq A q̇ and the null-space part of gravity compensation.
    let accel = |q: &[f64], qd: &[f64], data: &mut Data, td: &mut TaskDynamics| -> Vec<f64> {
        update_joint_space_model(&model, data, q, qd).unwrap();
        td.update(&model, data).unwrap();
        let x = data.frame_poses[task.frame.0].translation;
        let lambda = td.inertia().into_owned();
        let f = lambda * (-(x - x0) * kp);
        let f = [
            f[0] + td.coriolis_centrifugal_force()[0] + td.gravity_force()[0],
            f[1] + td.coriolis_centrifugal_force()[1] + td.gravity_force()[1],
            f[2] + td.coriolis_centrifugal_force()[2] + td.gravity_force()[2],
        ];
        let mut tau = vec![0.0; n];
        td.joint_torque(&f, &mut tau).unwrap();
        let mut dis = vec![0.0; n];
        dissipative_torque(&model, data, td, k_v, k_vq, qd, &mut dis).unwrap();
        let g = data.joint_space.gravity_torque.as_slice().to_vec();
        td.add_null_space_torque(&g, &mut tau).unwrap();
        for (t, d) in tau.iter_mut().zip(&dis) {
            *t += d;
        }
        forward_dynamics(&model, data, q, qd, &tau)
            .unwrap()
            .as_slice()
            .to_vec()
    };
    let (mut q, mut qd) = (q0.clone(), qd0.clone());
    let t0 = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
    let (h, steps) = (1e-3, 2000);
    let (mut previous, mut drift, mut worst_decay) = (t0, 0.0f64, 0.0f64);
    for step in 1..=steps {
        rk4_step(&mut q, &mut qd, h, |q, qd| accel(q, qd, &mut data, &mut td));
        let t = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
        assert!(
            t < previous,
            "kinetic energy rose at step {step}: {t:e} after {previous:e}"
        );
        previous = t;
        // Along internal motions (ẋ ≡ 0) dT/dt = −k_vq q̇ᵀ Nᵀ A q̇ = −2 k_vq T: T = T0 e^{−2 k_vq t}.
        let time = step as f64 * h;
        worst_decay = worst_decay.max((t / (t0 * (-2.0 * k_vq * time).exp()) - 1.0).abs());
        update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
        drift = drift.max((data.frame_poses[task.frame.0].translation - x0).norm());
    }
    let ratio = previous / t0;
    println!(
        "Panda null-space damping: T0 = {t0:.3e} J, T(2 s)/T0 = {ratio:.2e} (e^(−2 k_vq t) = \
         {:.2e}, worst relative deviation {worst_decay:.2e}), flange drift {drift:.2e} m",
        (-2.0 * k_vq * 2.0f64).exp()
    );
    assert!(t0 > 0.1, "{t0}");
    assert!(ratio < 1e-6, "{ratio:e}");
    assert!(worst_decay < 1e-4, "{worst_decay:e}");
    assert!(drift < 1e-6, "{drift:e}");
}

#[test]
fn null_space_and_dissipative_torques_do_not_allocate() {
    let model = load_model_file("panda.urdf");
    let mut data = model.create_data();
    let q = vec![0.1, -0.3, 0.2, -1.9, 0.1, 1.7, 0.4];
    let qd = vec![0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
    update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
    let mut td = TaskDynamics::new(
        &model,
        Task::new(&model, "flange", TaskSelection::Pose).unwrap(),
    )
    .unwrap();
    td.update(&model, &data).unwrap();
    let v = PotentialSum::new()
        .with(PosturePotential::uniform(&[0.0; 7], 2.0).unwrap())
        .unwrap()
        .with(JointLimitPotential::new(&model, 0.3, 5.0).unwrap())
        .unwrap();
    let mut out = vec![0.0; 7];
    let count = allocations_after_warm_up(|| {
        null_space_torque(&model, &data, &v, 1.0, &q, &qd, &mut out).unwrap();
        dissipative_torque(&model, &data, &td, 10.0, 2.0, &qd, &mut out).unwrap();
    });
    assert_eq!(count, 0);
}
