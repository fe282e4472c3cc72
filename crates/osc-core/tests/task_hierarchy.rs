//! Prioritized task hierarchies with dynamically consistent recursive projection (§5.1.2 applied
//! level by level) on the 7-dof Panda: achieved task accelerations are measured independently,
//! with the articulated body algorithm (q̈) and the basic Jacobian and J̇q̇ of the kinematics.

mod support;

use nalgebra::{DMatrix, DVector};
use osc_core::dynamics::{forward_dynamics, update_joint_space_model};
use osc_core::kinematics::{frame_jacobian, frame_jacobian_dot_qdot};
use osc_core::operational::{InversionPolicy, Task, TaskDynamics, TaskSelection};
use osc_core::redundancy::{TaskHierarchy, posture_torque};
use osc_core::{Data, Model, OscError};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::load_model_file;
use support::rng::{SplitMix64, UniformSource};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

struct Panda {
    model: Model,
    data: Data,
    /// A second workspace for the independent measurements.
    check: Data,
}

impl Panda {
    fn new() -> Self {
        let model = load_model_file("panda.urdf");
        let data = model.create_data();
        let check = model.create_data();
        Self { model, data, check }
    }

    fn task(&self, frame: &str, selection: TaskSelection) -> Task {
        Task::new(&self.model, frame, selection).unwrap()
    }

    /// A state inside the limits (15 % of each range away from them).
    fn random_state(&self, rng: &mut impl UniformSource) -> (Vec<f64>, Vec<f64>) {
        let q = self
            .model
            .joints()
            .iter()
            .map(|j| {
                let w = j.limits.upper - j.limits.lower;
                rng.uniform(j.limits.lower + 0.15 * w, j.limits.upper - 0.15 * w)
            })
            .collect();
        (q, rng.vector(7, 1.0))
    }

    /// The achieved task acceleration S (J0 q̈ + J̇0 q̇) under the torque `tau`, with q̈ from ABA.
    fn achieved(&mut self, task: &Task, q: &[f64], qd: &[f64], tau: &[f64]) -> DVector<f64> {
        let qdd = forward_dynamics(&self.model, &mut self.check, q, qd, tau)
            .unwrap()
            .clone();
        let j0 = frame_jacobian(&self.model, &mut self.check, q, task.frame)
            .unwrap()
            .clone();
        let h0 = frame_jacobian_dot_qdot(&self.model, &mut self.check, q, qd, task.frame).unwrap();
        let s = task.selection.matrix();
        let m = task.dim();
        s.rows(0, m) * (j0 * qdd + h0)
    }

    /// q̈ = A⁻¹(Γ − b − g) by ABA.
    fn acceleration(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> DVector<f64> {
        forward_dynamics(&self.model, &mut self.check, q, qd, tau)
            .unwrap()
            .clone()
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The rounding tolerance of an achieved task acceleration: 1e-10 + 1e-12 · max(|Γ|∞, |F_k|∞).
/// A higher level's acceleration is exactly independent of the lower levels' forces F_k only
/// in exact arithmetic; in floating point the leak is the rounding of J_k|prec (ε ‖J‖ ‖P‖)
/// times F_k, seen through J A⁻¹ (‖A⁻¹‖ of a few hundred on the Panda, ‖P‖ of about ten),
/// i.e. about 3e-13 |F_k|. Conflicting (damped) lower levels command forces of thousands of N
/// along their nearly singular directions, so the higher levels hold to this relative
/// accuracy, not to a fixed one.
fn rounding_tolerance(hierarchy: &TaskHierarchy, tau: &[f64]) -> f64 {
    let largest = |v: &[f64]| v.iter().map(|t| t.abs()).fold(0.0, f64::max);
    let forces = (0..hierarchy.len())
        .map(|k| largest(hierarchy.force(k).unwrap()))
        .fold(0.0, f64::max);
    1e-10 + 1e-12 * largest(tau).max(forces)
}

fn compute(
    panda: &mut Panda,
    hierarchy: &mut TaskHierarchy,
    f_stars: &[Vec<f64>],
    gamma0: Option<&[f64]>,
) -> Vec<f64> {
    let refs: Vec<&[f64]> = f_stars.iter().map(|f| f.as_slice()).collect();
    let mut tau = vec![0.0; 7];
    hierarchy
        .torque_from_joint_space_model(&panda.model, &panda.data, &refs, gamma0, &mut tau)
        .unwrap();
    tau
}

#[test]
fn level_one_is_exact_whatever_the_lower_levels_command() {
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    let orientation = panda.task("flange", TaskSelection::Orientation);
    let forearm = panda.task("panda_link5", TaskSelection::Position);
    let mut hierarchy =
        TaskHierarchy::new(&panda.model, &[position, orientation, forearm]).unwrap();
    let mut plain = TaskDynamics::new(&panda.model, position).unwrap();
    let mut rng = SplitMix64(21);
    let (mut worst, mut worst_force, mut torque_spread) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_tolerance = 0.0f64;
    for _ in 0..10 {
        let (q, qd) = panda.random_state(&mut rng);
        update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
        let f1 = rng.vector(3, 2.0);
        // Level 1 is the plain task: F1 = Λ1 F1* + μ1 + p1.
        plain.update(&panda.model, &panda.data).unwrap();
        let mut f1_plain = [0.0; 3];
        plain.decoupling_force(&f1, &mut f1_plain).unwrap();
        let mut first_tau: Option<Vec<f64>> = None;
        for _ in 0..5 {
            let f_stars = vec![f1.clone(), rng.vector(3, 20.0), rng.vector(3, 20.0)];
            let gamma0 = rng.vector(7, 30.0);
            let tau = compute(&mut panda, &mut hierarchy, &f_stars, Some(&gamma0));
            let achieved = panda.achieved(&position, &q, &qd, &tau);
            let error = max_abs_diff(achieved.as_slice(), &f1);
            worst = worst.max(error);
            worst_tolerance = worst_tolerance.max(error / rounding_tolerance(&hierarchy, &tau));
            worst_force = worst_force.max(max_abs_diff(hierarchy.force(0).unwrap(), &f1_plain));
            match &first_tau {
                None => first_tau = Some(tau),
                Some(t) => torque_spread = torque_spread.max(max_abs_diff(t, &tau)),
            }
        }
    }
    println!(
        "level 1: worst |ẍ1 − F1*| {worst:.2e} ({worst_tolerance:.3} of the rounding \
         tolerance) over lower commands that changed Γ by up to {torque_spread:.1} N·m; F1 vs \
         Λ1F1* + μ1 + p1 worst {worst_force:.2e}"
    );
    assert!(
        torque_spread > 1.0,
        "the lower levels did not change the torque"
    );
    assert!(worst_tolerance < 1.0, "{worst:e}");
    assert!(worst_force < 1e-9, "{worst_force:e}");
}

#[test]
fn level_two_tracks_when_not_conflicting_and_ignores_level_three() {
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    let orientation = panda.task("flange", TaskSelection::Orientation);
    let forearm = panda.task("panda_link5", TaskSelection::Position);
    // Level 3 as a posture (Γ0) and as a conflicting operational task.
    let mut two = TaskHierarchy::new(&panda.model, &[position, orientation]).unwrap();
    let mut three = TaskHierarchy::new(&panda.model, &[position, orientation, forearm]).unwrap();
    let mut rng = SplitMix64(22);
    let (mut worst, mut worst_three, mut worst_tolerance) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..10 {
        let (q, qd) = panda.random_state(&mut rng);
        update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
        let f1 = rng.vector(3, 2.0);
        let f2 = rng.vector(3, 5.0);
        for _ in 0..4 {
            let mut gamma0 = vec![0.0; 7];
            let posture_acc = rng.vector(7, 10.0);
            posture_torque(&panda.model, &panda.data, &posture_acc, &mut gamma0).unwrap();
            let tau = compute(
                &mut panda,
                &mut two,
                &[f1.clone(), f2.clone()],
                Some(&gamma0),
            );
            assert!(!two.conditioning(1).unwrap().regularized);
            let x2 = panda.achieved(&orientation, &q, &qd, &tau);
            worst = worst.max(max_abs_diff(x2.as_slice(), &f2));
            let f_stars = [f1.clone(), f2.clone(), rng.vector(3, 20.0)];
            let tau = compute(&mut panda, &mut three, &f_stars, Some(&gamma0));
            let x2 = panda.achieved(&orientation, &q, &qd, &tau);
            let error = max_abs_diff(x2.as_slice(), &f2);
            worst_three = worst_three.max(error);
            worst_tolerance = worst_tolerance.max(error / rounding_tolerance(&three, &tau));
        }
    }
    println!(
        "level 2 (orientation under position, 3 + 3 ≤ 7): worst |ẍ2 − F2*| {worst:.2e} with a \
         posture level 3, {worst_three:.2e} ({worst_tolerance:.3} of the rounding tolerance) \
         with a conflicting forearm level 3"
    );
    assert!(worst < 1e-9, "{worst:e}");
    assert!(worst_tolerance < 1.0, "{worst_three:e}");
}

#[test]
fn conflicting_lower_level_is_damped_and_higher_levels_still_hold() {
    let mut panda = Panda::new();
    let pose = panda.task("flange", TaskSelection::Pose);
    let position = panda.task("flange", TaskSelection::Position);
    let orientation = panda.task("flange", TaskSelection::Orientation);
    let forearm = panda.task("panda_link5", TaskSelection::Position);
    // The forearm point is the origin of panda_link5, where the axes of joints 5 and 6 meet
    // (moved by joints 1–4).
    // Mind the Panda's geometry: the origin of panda_link4 moves on a sphere about the
    // spherical shoulder (joints 1–3), so its position Jacobian has rank 2 everywhere (case
    // (d) uses it as an intrinsically singular level), and the flange moves on a sphere about
    // that point (joint 7's axis passes through the flange), so flange position and
    // forearm position together have rank 5, not 6.
    // (a) pose (6) then forearm (3): one dof is left for three forearm directions.
    // (b) position (3), orientation (3), then forearm (3) with one dof left.
    // (c) the same task twice with contradicting commands: level 2 has no dof at all.
    // (d) position (3) then the panda_link4 origin (rank 2 by itself).
    let elbow = panda.task("panda_link4", TaskSelection::Position);
    let cases: [(&str, Vec<Task>); 4] = [
        ("pose > forearm", vec![pose, forearm]),
        (
            "position > orientation > forearm",
            vec![position, orientation, forearm],
        ),
        ("position > position", vec![position, position]),
        ("position > link4 origin", vec![position, elbow]),
    ];
    let mut rng = SplitMix64(23);
    for (name, tasks) in cases {
        let mut hierarchy = TaskHierarchy::new(&panda.model, &tasks).unwrap();
        let last = tasks.len() - 1;
        let higher = TaskHierarchy::new(&panda.model, &tasks[..last]).unwrap();
        let mut higher = higher;
        let (mut worst_higher, mut worst_ratio) = (0.0f64, 0.0f64);
        let (mut worst_tolerance, mut largest_torque) = (0.0f64, 0.0f64);
        for _ in 0..10 {
            let (q, qd) = panda.random_state(&mut rng);
            update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
            let f_stars: Vec<Vec<f64>> = tasks.iter().map(|t| rng.vector(t.dim(), 3.0)).collect();
            let tau = compute(&mut panda, &mut hierarchy, &f_stars, None);
            assert!(tau.iter().all(|t| t.is_finite()));
            largest_torque = tau.iter().fold(largest_torque, |a, t| a.max(t.abs()));
            assert!(hierarchy.conditioning(last).unwrap().regularized, "{name}");
            for (k, task) in tasks[..last].iter().enumerate() {
                assert!(!hierarchy.conditioning(k).unwrap().regularized, "{name}");
                let x = panda.achieved(task, &q, &qd, &tau);
                let error = max_abs_diff(x.as_slice(), &f_stars[k]);
                worst_higher = worst_higher.max(error);
                worst_tolerance = worst_tolerance.max(error / rounding_tolerance(&hierarchy, &tau));
            }
            // The conflicting level does what it can: its error is no larger than without it,
            // in the plain norm. The hierarchy passes the projected Jacobian J_k N_prec of a
            // lower level through `update_with_jacobian`, so its S = W Λ_k|prec⁻¹ W has W = I
            // and, with e0 the error without the level, the error with it is
            // e = (I − V diag(σ²/(σ² + ε²)) Vᵀ) e0: a contraction of ‖e‖.
            let x = panda.achieved(&tasks[last], &q, &qd, &tau);
            let error_with = (x - DVector::from_column_slice(&f_stars[last])).norm();
            let tau_without = compute(&mut panda, &mut higher, &f_stars[..last], None);
            let x = panda.achieved(&tasks[last], &q, &qd, &tau_without);
            let error_without = (x - DVector::from_column_slice(&f_stars[last])).norm();
            worst_ratio = worst_ratio.max(error_with / error_without);
        }
        println!(
            "{name}: higher levels worst |ẍ − F*| {worst_higher:.2e} ({worst_tolerance:.3} of the \
             rounding tolerance, |Γ| up to {largest_torque:.1} N·m); conflicting level error \
             with/without it, worst ratio {worst_ratio:.3}"
        );
        assert!(worst_tolerance < 1.0, "{name}: {worst_higher:e}");
        assert!(worst_ratio <= 1.0 + 1e-9, "{name}: {worst_ratio}");
    }
}

#[test]
fn a_level_with_no_motion_left_is_dropped() {
    // Level 2 repeats level 1 with a contradicting command: J2 N1 = 0, so Λ2|1⁻¹ is rounding
    // noise, which a damped inverse relative to its own largest eigenvalue would invert.
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    let orientation = panda.task("flange", TaskSelection::Orientation);
    let mut single = TaskHierarchy::new(&panda.model, &[position, orientation]).unwrap();
    let mut repeated =
        TaskHierarchy::new(&panda.model, &[position, position, orientation]).unwrap();
    let mut exact = TaskHierarchy::new(&panda.model, &[position, position])
        .unwrap()
        .with_policy(InversionPolicy::Exact)
        .unwrap();
    let mut rng = SplitMix64(27);
    let (mut worst, mut largest_authority) = (0.0f64, 0.0f64);
    for _ in 0..10 {
        let (q, qd) = panda.random_state(&mut rng);
        update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
        let (f1, f3) = (rng.vector(3, 3.0), rng.vector(3, 3.0));
        let gamma0 = rng.vector(7, 10.0);
        let tau = compute(
            &mut panda,
            &mut repeated,
            &[f1.clone(), rng.vector(3, 3.0), f3.clone()],
            Some(&gamma0),
        );
        let expected = compute(&mut panda, &mut single, &[f1, f3], Some(&gamma0));
        worst = worst.max(max_abs_diff(&tau, &expected));
        assert!((repeated.authority(0).unwrap() - 1.0).abs() < 1e-12);
        assert!(repeated.is_active(0).unwrap() && repeated.is_active(2).unwrap());
        assert!(!repeated.is_active(1).unwrap());
        assert!(repeated.conditioning(1).unwrap().regularized);
        assert_eq!(repeated.force(1).unwrap(), &[0.0; 3]);
        largest_authority = largest_authority.max(repeated.authority(1).unwrap());
        // The orientation level under position keeps part of its authority, at most all of it.
        let rho = repeated.authority(2).unwrap();
        assert!(rho > 1e-3 && rho <= 1.0, "{rho}");
        let refs: [&[f64]; 2] = [&[0.0; 3], &[1.0; 3]];
        let e = exact.torque_from_joint_space_model(
            &panda.model,
            &panda.data,
            &refs,
            None,
            &mut [0.0; 7],
        );
        assert!(matches!(e, Err(OscError::SingularMatrix { .. })), "{e:?}");
    }
    println!(
        "repeated level: authority at most {largest_authority:.1e}, torque vs the hierarchy \
         without it worst {worst:.2e} N·m"
    );
    assert!(largest_authority < 1e-12, "{largest_authority:e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// The dynamically consistent null-space projector of a stacked Jacobian,
/// P = I − A⁻¹Jᵀ(J A⁻¹ Jᵀ)⁻¹ J, with dense inverses.
fn stacked_projector(a: &DMatrix<f64>, j: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let a_inv = a.clone().try_inverse().unwrap();
    let lambda = (j * &a_inv * j.transpose()).try_inverse().unwrap();
    DMatrix::identity(n, n) - &a_inv * j.transpose() * lambda * j
}

#[test]
fn posture_level_gets_its_acceleration_in_the_stacked_null_space() {
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    let orientation = panda.task("flange", TaskSelection::Orientation);
    let mut hierarchy = TaskHierarchy::new(&panda.model, &[position, orientation]).unwrap();
    let mut rng = SplitMix64(24);
    let (mut worst_projector, mut worst_posture) = (0.0f64, 0.0f64);
    for _ in 0..10 {
        let (q, qd) = panda.random_state(&mut rng);
        update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
        let f_stars = vec![rng.vector(3, 2.0), rng.vector(3, 2.0)];
        let posture_acc = rng.vector(7, 10.0);
        let mut gamma0 = vec![0.0; 7];
        posture_torque(&panda.model, &panda.data, &posture_acc, &mut gamma0).unwrap();
        let tau_none = compute(&mut panda, &mut hierarchy, &f_stars, None);
        let tau = compute(&mut panda, &mut hierarchy, &f_stars, Some(&gamma0));
        // The recursively composed P = N1 N2|1 equals the stacked projector of [J1; J2].
        let j = DMatrix::from_fn(6, 7, |r, c| {
            let level = hierarchy.task_jacobian(r / 3).unwrap();
            level[(r % 3, c)]
        });
        let p = stacked_projector(&panda.data.joint_space.mass_matrix, &j);
        let expected = p.transpose() * DVector::from_column_slice(&gamma0);
        let added: Vec<f64> = tau.iter().zip(&tau_none).map(|(a, b)| a - b).collect();
        worst_projector =
            worst_projector.max(max_abs_diff(&added, expected.as_slice()) / expected.amax());
        // P q̈ = P q̈*: the posture is achieved in the null space of both tasks.
        let qdd = panda.acceleration(&q, &qd, &tau);
        let posture = DVector::from_column_slice(&posture_acc);
        worst_posture = worst_posture.max((&p * qdd - &p * posture).amax());
    }
    println!(
        "posture level: P_Lᵀ Γ0 vs stacked projector worst relative {worst_projector:.2e}; \
         |P q̈ − P q̈*| worst {worst_posture:.2e}"
    );
    assert!(worst_projector < 1e-9, "{worst_projector:e}");
    assert!(worst_posture < 1e-9, "{worst_posture:e}");
}

#[test]
fn position_then_orientation_equals_the_single_pose_task() {
    // Both torques lie in the range of [J1; J2]ᵀ and give ẍ = F*, so they are equal.
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    let orientation = panda.task("flange", TaskSelection::Orientation);
    let mut hierarchy = TaskHierarchy::new(&panda.model, &[position, orientation]).unwrap();
    let mut pose =
        TaskDynamics::new(&panda.model, panda.task("flange", TaskSelection::Pose)).unwrap();
    let mut rng = SplitMix64(25);
    let mut worst = 0.0f64;
    for _ in 0..10 {
        let (q, qd) = panda.random_state(&mut rng);
        update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
        let f_star = rng.vector(6, 3.0);
        let tau = compute(
            &mut panda,
            &mut hierarchy,
            &[f_star[..3].to_vec(), f_star[3..].to_vec()],
            None,
        );
        pose.update(&panda.model, &panda.data).unwrap();
        let mut force = [0.0; 6];
        pose.decoupling_force(&f_star, &mut force).unwrap();
        let mut expected = vec![0.0; 7];
        pose.joint_torque(&force, &mut expected).unwrap();
        let scale = expected.iter().map(|t| t.abs()).fold(0.0, f64::max);
        worst = worst.max(max_abs_diff(&tau, &expected) / scale);
    }
    println!(
        "position > orientation vs the pose task: worst relative torque difference {worst:.2e}"
    );
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn one_task_and_a_posture_equal_the_plain_null_space_form() {
    // Γ = Jᵀ(Λ F* + μ + p) + Nᵀ Γ0 with Γ0 = A q̈*_posture + b + g (eq. 5.11).
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    let mut hierarchy = TaskHierarchy::new(&panda.model, &[position]).unwrap();
    let mut plain = TaskDynamics::new(&panda.model, position).unwrap();
    let mut rng = SplitMix64(26);
    let (mut worst, mut worst_null) = (0.0f64, 0.0f64);
    for _ in 0..10 {
        let (q, qd) = panda.random_state(&mut rng);
        update_joint_space_model(&panda.model, &mut panda.data, &q, &qd).unwrap();
        let f_star = rng.vector(3, 3.0);
        let posture_acc: Vec<f64> = q
            .iter()
            .zip(&qd)
            .map(|(q, v)| -25.0 * (q - 0.1) - 10.0 * v)
            .collect();
        let mut gamma0 = vec![0.0; 7];
        posture_torque(&panda.model, &panda.data, &posture_acc, &mut gamma0).unwrap();
        let tau = compute(
            &mut panda,
            &mut hierarchy,
            std::slice::from_ref(&f_star),
            Some(&gamma0),
        );
        plain.update(&panda.model, &panda.data).unwrap();
        let mut force = [0.0; 3];
        plain.decoupling_force(&f_star, &mut force).unwrap();
        let mut expected = vec![0.0; 7];
        plain.joint_torque(&force, &mut expected).unwrap();
        plain.add_null_space_torque(&gamma0, &mut expected).unwrap();
        let scale = expected.iter().map(|t| t.abs()).fold(0.0, f64::max);
        worst = worst.max(max_abs_diff(&tau, &expected) / scale);
        // And N q̈ = N q̈*, with N = I − J̄ J.
        let j = plain.jacobian().clone();
        let n = DMatrix::identity(7, 7) - plain.dynamically_consistent_inverse() * j;
        let qdd = panda.acceleration(&q, &qd, &tau);
        worst_null = worst_null.max((&n * qdd - &n * DVector::from_vec(posture_acc)).amax());
    }
    println!(
        "task + posture level vs Jᵀ(ΛF* + μ + p) + NᵀΓ0: worst relative {worst:.2e}; |N q̈ − N q̈*| \
         worst {worst_null:.2e}"
    );
    assert!(worst < 1e-12, "{worst:e}");
    assert!(worst_null < 1e-9, "{worst_null:e}");
}

#[test]
fn hierarchy_compute_does_not_allocate() {
    let mut panda = Panda::new();
    let tasks = [
        panda.task("flange", TaskSelection::Position),
        panda.task("flange", TaskSelection::Orientation),
        panda.task("panda_link5", TaskSelection::Position),
    ];
    let mut hierarchy = TaskHierarchy::new(&panda.model, &tasks).unwrap();
    let q = [0.1, -0.3, 0.2, -1.9, 0.1, 1.7, 0.4];
    let qd = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2, 0.1];
    let (f1, f2, f3) = ([0.1, 0.2, 0.3], [0.0, -0.1, 0.2], [1.0, 0.0, -1.0]);
    let gamma0 = [1.0; 7];
    let mut tau = [0.0; 7];
    let Panda { model, data, .. } = &mut panda;
    let count = allocations_after_warm_up(|| {
        update_joint_space_model(model, data, &q, &qd).unwrap();
        hierarchy
            .torque_from_joint_space_model(model, data, &[&f1, &f2, &f3], Some(&gamma0), &mut tau)
            .unwrap();
    });
    assert_eq!(count, 0);
}

#[test]
fn hierarchy_rejects_bad_input() {
    let mut panda = Panda::new();
    let position = panda.task("flange", TaskSelection::Position);
    assert!(matches!(
        TaskHierarchy::new(&panda.model, &[]),
        Err(OscError::InvalidArgument { .. })
    ));
    let mut hierarchy = TaskHierarchy::new(&panda.model, &[position, position]).unwrap();
    update_joint_space_model(&panda.model, &mut panda.data, &[0.0; 7], &[0.0; 7]).unwrap();
    let (model, data) = (&panda.model, &mut panda.data);
    let f = [0.0; 3];
    let mut tau = [0.0; 7];
    let e = hierarchy.torque_from_joint_space_model(model, data, &[&f], None, &mut tau);
    assert!(
        matches!(e, Err(OscError::DimensionMismatch { .. })),
        "{e:?}"
    );
    let e = hierarchy.torque_from_joint_space_model(model, data, &[&f, &[0.0; 2]], None, &mut tau);
    assert!(
        matches!(e, Err(OscError::DimensionMismatch { .. })),
        "{e:?}"
    );
    let e = hierarchy.torque_from_joint_space_model(
        model,
        data,
        &[&f, &[f64::NAN, 0.0, 0.0]],
        None,
        &mut tau,
    );
    assert!(matches!(e, Err(OscError::NonFinite { .. })), "{e:?}");
    let e =
        hierarchy.torque_from_joint_space_model(model, data, &[&f, &f], Some(&[0.0; 6]), &mut tau);
    assert!(
        matches!(e, Err(OscError::DimensionMismatch { .. })),
        "{e:?}"
    );
    let e = hierarchy.torque_from_joint_space_model(model, data, &[&f, &f], None, &mut [0.0; 8]);
    assert!(
        matches!(e, Err(OscError::DimensionMismatch { .. })),
        "{e:?}"
    );
    assert!(hierarchy.force(2).is_err());
    let other = load_model_file("planar_3r.urdf");
    let other_data = other.create_data();
    let e = hierarchy.torque_from_joint_space_model(
        &other,
        &other_data,
        &[&f, &f],
        None,
        &mut [0.0; 3],
    );
    assert!(e.is_err());
}
