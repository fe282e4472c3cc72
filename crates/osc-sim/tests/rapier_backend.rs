//! The rapier backend against osc-core's own algorithms.
//!
//! Oracles are independent of the backend: osc-core's forward kinematics (eq. 1.12), its
//! composite rigid body algorithm (A(q), eq. 3.12 with rotor inertia on A_ii) and an RK4
//! integration of its articulated body algorithm (q̈ = A⁻¹(Γ − b − g), eq. 3.13) written in
//! this file. rapier assembles its own M(q) = Σ Jᵢᵀ Mᵢ Jᵢ from its own link Jacobians and
//! integrates with its own first-order scheme, so agreement is not by construction.

use std::time::Instant;

mod support;

use nalgebra::{DMatrix, DVector};
use osc_core::dynamics::{forward_dynamics, mass_matrix};
use osc_core::kinematics::forward_kinematics;
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Data, Model};
use osc_sim::Plant;
use osc_sim::progress::ProgressMode;
use osc_sim::rapier_backend::{RapierOptions, RapierPlant, TorqueRefresh};
use osc_sim::servo::{ServoSchedule, run};
use support::{closure_loop, model_file as model, puma};

/// Deterministic, non-trivial joint vectors (large angles, both signs, several turns).
fn sample_states(n: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    (0..6)
        .map(|k| {
            let q = (0..n)
                .map(|i| 1.7 * ((k * n + i) as f64 * 0.731 + 0.4).sin() * (1.0 + k as f64))
                .collect();
            let qd = (0..n)
                .map(|i| 1.3 * ((k * n + i) as f64 * 1.913 + 0.1).cos())
                .collect();
            (q, qd)
        })
        .collect()
}

/// Largest entry-wise difference between two rigid transforms (rotation and translation).
fn pose_error(a: &Transform, b: &Transform) -> f64 {
    (a.rotation - b.rotation)
        .amax()
        .max((a.translation - b.translation).amax())
}

#[test]
fn set_state_round_trips_and_body_poses_equal_osc_forward_kinematics() {
    // PUMA (all axes z, modified DH placements), a tree with a non-axis-aligned revolute axis,
    // a rotated placement, a massless link and a prismatic joint along −z, and the RP arm.
    for file in [
        "puma560_akb.urdf",
        "branching_test.urdf",
        "rp_manipulator.urdf",
    ] {
        let model = model(file);
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
        let mut worst = 0.0_f64;
        for (q, qd) in sample_states(n) {
            plant.set_state(&q, &qd).unwrap();
            let (q_back, qd_back) = plant.state();
            // Coordinates are set as 0 + q, exactly; velocities are copied.
            assert_eq!(q_back, q.as_slice(), "{file}: q round trip");
            assert_eq!(qd_back, qd.as_slice(), "{file}: qd round trip");
            forward_kinematics(&model, &mut data, &q).unwrap();
            for i in 0..n {
                let rb = plant.body_pose(i).unwrap();
                let link = plant.link_pose(i).unwrap();
                worst = worst
                    .max(pose_error(&rb, &data.body_poses[i]))
                    .max(pose_error(&link, &data.body_poses[i]));
            }
        }
        println!("{file}: max |T_rapier − T_osc| over bodies and states = {worst:.2e}");
        assert!(worst < 1e-9, "{file}: FK mismatch {worst:e}");
    }
}

#[test]
fn rapier_mass_matrix_equals_crba_with_rotor_inertia() {
    // planar_3r has slender rods (Ixx = 0): this also checks the principal-inertia floor.
    for file in [
        "puma560_akb.urdf",
        "branching_test.urdf",
        "rp_manipulator.urdf",
        "planar_3r.urdf",
    ] {
        let model = model(file);
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
        let armature: Vec<f64> = model.armature().collect();
        let mut worst = 0.0_f64;
        for (q, qd) in sample_states(n) {
            plant.set_state(&q, &qd).unwrap();
            let m_rapier = plant.mass_matrix().unwrap();
            let a = mass_matrix(&model, &mut data, &q).unwrap().clone();
            let scale = a.amax();
            worst = worst.max((&m_rapier - &a).amax() / scale);
            // The inverse straight from rapier's LU factor, against A⁻¹.
            let a_inv = a.clone().try_inverse().unwrap();
            let m_inv = plant.inverse_mass_matrix().unwrap();
            worst = worst.max((&m_inv - &a_inv).amax() / a_inv.amax());
            // Rotor inertia really is mapped: without it rapier would miss exactly diag(armature).
            if armature.iter().any(|&j| j > 0.0) {
                let without = &a - DMatrix::from_diagonal(&DVector::from_column_slice(&armature));
                assert!(
                    (&m_rapier - &without).amax() > 0.1,
                    "{file}: armature missing"
                );
            }
        }
        println!("{file}: max |M_rapier − A_crba| / max|A| = {worst:.2e}");
        assert!(worst < 1e-9, "{file}: mass matrix mismatch {worst:e}");
    }
}

#[test]
fn one_substep_from_rest_is_h_times_aba_acceleration() {
    // From rest (q̇ = 0: no Coriolis, centrifugal or gyroscopic term, and rapier's semi-implicit
    // terms vanish) one substep of rapier's semi-implicit Euler gives q̇₁ = h M⁻¹(Γ + Jᵀ m g)
    // exactly. So q̇₁ / h must equal osc-core's ABA q̈ = A⁻¹(Γ − g(q)) to rounding: this checks
    // the equal-and-opposite torque mapping joint by joint (a wrong sign, a wrong axis or a
    // non-collinear prismatic pair would show here), gravity and the armature.
    for file in [
        "puma560_akb.urdf",
        "branching_test.urdf",
        "rp_manipulator.urdf",
    ] {
        let model = model(file);
        let n = model.dof();
        let mut data = Data::new(&model);
        let h = 1e-3;
        let mut worst = 0.0_f64;
        for (q, _) in sample_states(n) {
            let tau: Vec<f64> = (0..n).map(|i| 3.0 * (i as f64 + 0.5).sin()).collect();
            for with_gravity in [false, true] {
                let m = if with_gravity {
                    model.clone()
                } else {
                    model
                        .clone()
                        .with_gravity_acceleration(nalgebra::Vector3::zeros())
                        .unwrap()
                };
                let mut plant = RapierPlant::new(&m, h, 1).unwrap();
                plant.set_state(&q, &vec![0.0; n]).unwrap();
                plant.step(&tau).unwrap();
                let qdd = forward_dynamics(&m, &mut data, &q, &vec![0.0; n], &tau)
                    .unwrap()
                    .clone();
                for i in 0..n {
                    let err = (plant.qd()[i] / h - qdd[i]).abs() / (1.0 + qdd.amax());
                    worst = worst.max(err);
                }
            }
        }
        println!("{file}: max |q̇₁/h − q̈_ABA| / (1 + |q̈|) = {worst:.2e}");
        assert!(worst < 1e-9, "{file}: first substep mismatch {worst:e}");
    }
}

/// A sampled trajectory: (q, q̇) at every sample.
type Trajectory = Vec<(DVector<f64>, DVector<f64>)>;

/// RK4 on osc-core's ABA with constant torque, `steps` steps of `h`; returns the state after
/// every `every` steps.
fn rk4_trajectory(
    model: &Model,
    q0: &[f64],
    qd0: &[f64],
    tau: &[f64],
    h: f64,
    steps: usize,
    every: usize,
) -> Trajectory {
    let mut data = Data::new(model);
    let mut accel = |q: &DVector<f64>, qd: &DVector<f64>| -> DVector<f64> {
        forward_dynamics(model, &mut data, q.as_slice(), qd.as_slice(), tau)
            .unwrap()
            .clone()
    };
    let mut q = DVector::from_column_slice(q0);
    let mut qd = DVector::from_column_slice(qd0);
    let mut out = vec![(q.clone(), qd.clone())];
    for k in 1..=steps {
        let a1 = accel(&q, &qd);
        let (q2, qd2) = (&q + &qd * (h / 2.0), &qd + &a1 * (h / 2.0));
        let a2 = accel(&q2, &qd2);
        let (q3, qd3) = (&q + &qd2 * (h / 2.0), &qd + &a2 * (h / 2.0));
        let a3 = accel(&q3, &qd3);
        let (q4, qd4) = (&q + &qd3 * h, &qd + &a3 * h);
        let a4 = accel(&q4, &qd4);
        q += (&qd + &qd2 * 2.0 + &qd3 * 2.0 + &qd4) * (h / 6.0);
        qd += (&a1 + &a2 * 2.0 + &a3 * 2.0 + &a4) * (h / 6.0);
        if k % every == 0 {
            out.push((q.clone(), qd.clone()));
        }
    }
    out
}

/// The rapier trajectory sampled every dt (1 ms), plus the mean wall time of one step.
fn rapier_trajectory(
    model: &Model,
    options: RapierOptions,
    q0: &[f64],
    qd0: &[f64],
    tau: &[f64],
    steps: usize,
) -> (Trajectory, f64) {
    let mut plant = RapierPlant::with_options(model, options).unwrap();
    plant.set_state(q0, qd0).unwrap();
    let mut out = vec![(
        DVector::from_column_slice(q0),
        DVector::from_column_slice(qd0),
    )];
    let start = Instant::now();
    for _ in 0..steps {
        plant.step(tau).unwrap();
        out.push((
            DVector::from_column_slice(plant.q()),
            DVector::from_column_slice(plant.qd()),
        ));
    }
    let per_step = start.elapsed().as_secs_f64() / steps as f64;
    (out, per_step)
}

/// Max over the samples of |q − q_ref|∞ and |q̇ − q̇_ref|∞.
fn trajectory_error(
    a: &[(DVector<f64>, DVector<f64>)],
    reference: &[(DVector<f64>, DVector<f64>)],
) -> (f64, f64) {
    assert_eq!(a.len(), reference.len());
    a.iter()
        .zip(reference)
        .fold((0.0_f64, 0.0_f64), |(eq, eqd), ((q, qd), (qr, qdr))| {
            (eq.max((q - qr).amax()), eqd.max((qd - qdr).amax()))
        })
}

#[test]
fn puma_one_second_trajectory_agrees_with_rk4_and_converges_at_first_order() {
    let model = puma();
    // Non-trivial start: away from the zero pose, every joint moving; gravity on; a constant
    // torque that does not balance gravity (the arm swings through a large motion).
    let q0 = [0.4, -0.9, 0.6, 0.8, -0.7, 0.3];
    let qd0 = [0.6, -0.4, 0.9, -1.2, 0.8, 1.5];
    let tau = [5.0, 20.0, 8.0, 1.0, -0.8, 0.4];
    let dt = 1e-3;
    let steps = 1000; // 1 s

    // Reference: RK4 at h = 1e-4 (its own error ~1e-12, far below everything compared here).
    let reference = rk4_trajectory(&model, &q0, &qd0, &tau, 1e-4, 10 * steps, 10);
    // osc's RK4 at the simulator's 1 ms step.
    let rk4_1ms = rk4_trajectory(&model, &q0, &qd0, &tau, dt, steps, 1);
    let (rk4_q, rk4_qd) = trajectory_error(&rk4_1ms, &reference);
    let (q_end, _) = reference.last().unwrap();
    let travel = (q_end - DVector::from_column_slice(&q0)).amax();
    println!("reference: max joint travel over 1 s = {travel:.3} rad");
    println!(
        "osc RK4 @ 1 ms vs reference: max |Δq| = {rk4_q:.2e} rad, max |Δq̇| = {rk4_qd:.2e} rad/s"
    );

    let mut errors = Vec::new();
    for refresh in [TorqueRefresh::PerStep, TorqueRefresh::PerSubstep] {
        for substeps in [5, 10, 20] {
            let options = RapierOptions {
                torque_refresh: refresh,
                ..RapierOptions::new(dt, substeps)
            };
            let (traj, per_step) = rapier_trajectory(&model, options, &q0, &qd0, &tau, steps);
            let (eq, eqd) = trajectory_error(&traj, &reference);
            println!(
                "rapier {refresh:?} 1 ms x {substeps:2} (h = {:.0e}): max |Δq| = {eq:.3e} rad, \
                 max |Δq̇| = {eqd:.3e} rad/s, {:.1} µs/step",
                dt / substeps as f64,
                per_step * 1e6
            );
            errors.push((refresh, substeps, eq, eqd));
        }
    }

    // The motion is large, so the comparison means something.
    assert!(travel > 0.5, "the test trajectory barely moves ({travel})");
    // RK4 at 1 ms is fourth order: far more accurate than rapier.
    assert!(rk4_q < 1e-8, "osc RK4 @ 1 ms error {rk4_q:e}");
    for &(refresh, substeps, eq, eqd) in &errors {
        // Stated tolerance at 1 ms × 10 (h = 1e-4): 1e-3 rad and 3e-3 rad/s over the whole
        // second (measured 3.3e-4 rad and 8.9e-4 rad/s: a margin of about 3).
        if substeps == 10 {
            assert!(eq < 1e-3, "{refresh:?}: rapier q error {eq:e}");
            assert!(eqd < 3e-3, "{refresh:?}: rapier q̇ error {eqd:e}");
        }
        // rapier is far less accurate than RK4 at the same 1 ms step: first order.
        assert!(eq > 100.0 * rk4_q);
    }
    // First order: halving h halves the error (ratio 2 ± 25 %).
    for refresh in [TorqueRefresh::PerStep, TorqueRefresh::PerSubstep] {
        let e: Vec<f64> = errors
            .iter()
            .filter(|(r, ..)| *r == refresh)
            .map(|&(_, _, eq, _)| eq)
            .collect();
        for pair in e.windows(2) {
            let ratio = pair[0] / pair[1];
            println!("{refresh:?}: error ratio for h → h/2: {ratio:.3}");
            assert!((1.5..2.5).contains(&ratio), "{refresh:?}: ratio {ratio}");
        }
    }
}

#[test]
fn body_poses_after_stepping_are_the_forward_kinematics_of_the_reported_q() {
    // After the integration the rigid bodies, the multibody links and the reported q must still
    // describe one configuration (no lag of the poses, unlike the rigid-body velocities).
    let model = puma();
    let mut data = Data::new(&model);
    let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
    plant
        .set_state(
            &[0.1, -0.5, 0.7, 0.2, 0.4, -0.3],
            &[1.0, -0.5, 0.8, 2.0, -1.5, 3.0],
        )
        .unwrap();
    for _ in 0..200 {
        plant.step(&[1.0, 10.0, 5.0, 0.1, 0.1, 0.1]).unwrap();
    }
    forward_kinematics(&model, &mut data, plant.q()).unwrap();
    let worst = (0..model.dof())
        .map(|i| pose_error(&plant.body_pose(i).unwrap(), &data.body_poses[i]))
        .fold(0.0, f64::max);
    println!("after 200 steps: max |T_rapier − FK(q_rapier)| = {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
    assert!((plant.time() - 0.2).abs() < 1e-12);
    // And rapier's M at the reached state is still osc's A there.
    let a = mass_matrix(&model, &mut data, plant.q()).unwrap().clone();
    let m = plant.mass_matrix().unwrap();
    let err = (&m - &a).amax() / a.amax();
    println!("after 200 steps: max |M_rapier − A_crba| / max|A| = {err:.2e}");
    assert!(err < 1e-9, "{err:e}");
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let model = puma();
    assert!(RapierPlant::new(&model, 0.0, 4).is_err());
    assert!(RapierPlant::new(&model, f64::NAN, 4).is_err());
    assert!(RapierPlant::new(&model, 1e-3, 0).is_err());
    let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
    assert!(plant.set_state(&[0.0; 5], &[0.0; 6]).is_err());
    assert!(
        plant
            .set_state(&[0.0; 6], &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0])
            .is_err()
    );
    assert!(plant.step(&[0.0; 7]).is_err());
    assert!(
        plant
            .step(&[f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0])
            .is_err()
    );
    assert!(plant.body_pose(6).is_none());
    // The failed calls left the state alone.
    assert_eq!(plant.state(), (&[0.0; 6][..], &[0.0; 6][..]));
    assert!(
        plant
            .add_tool_ball(6, &nalgebra::Vector3::zeros(), 0.1, 0.5)
            .is_err()
    );
    assert!(
        plant
            .add_tool_ball(5, &nalgebra::Vector3::zeros(), 0.0, 0.5)
            .is_err()
    );
    assert!(
        plant
            .add_ground_plane(&Transform::identity(), -1.0)
            .is_err()
    );
}

#[test]
fn the_servo_loop_drives_the_rapier_plant_deterministically() {
    // The Plant implementation: servo::run with a joint PD servo (1 kHz servo, plant at 1 ms)
    // equals the same servo applied by hand with RapierPlant::step, bit for bit, and a second
    // identical run repeats it bit for bit.
    let model = puma();
    let q0 = [0.2, -0.6, 0.4, 0.1, 0.3, -0.2];
    let target = [0.5, -0.3, 0.1, -0.4, 0.6, 0.2];
    let pd = |q: &[f64], qd: &[f64], out: &mut [f64]| {
        for i in 0..6 {
            out[i] = 200.0 * (target[i] - q[i]) - 20.0 * qd[i];
        }
    };
    let by_servo_loop = || {
        let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
        plant.set_state(&q0, &[0.0; 6]).unwrap();
        let schedule = ServoSchedule::every_step(1e-3).unwrap();
        let mut servo = closure_loop(&model, |r, out| {
            pd(r.q, r.qd, out);
            Ok(())
        });
        run(
            &mut plant,
            &schedule,
            ProgressMode::Off,
            0.3,
            &mut servo,
            None,
        )
        .unwrap();
        (plant.q().to_vec(), plant.qd().to_vec(), Plant::time(&plant))
    };
    let (q_a, qd_a, t_a) = by_servo_loop();
    let (q_b, qd_b, _) = by_servo_loop();
    assert_eq!((&q_a, &qd_a), (&q_b, &qd_b), "two identical runs differ");
    let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
    plant.set_state(&q0, &[0.0; 6]).unwrap();
    let mut tau = [0.0; 6];
    for _ in 0..300 {
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        pd(&q, &qd, &mut tau);
        plant.step(&tau).unwrap();
    }
    assert_eq!(plant.q(), q_a.as_slice());
    assert_eq!(plant.qd(), qd_a.as_slice());
    assert!((t_a - 0.3).abs() < 1e-12);
    // The servo did something: the arm moved towards the target.
    let moved = (0..6).map(|i| (q_a[i] - q0[i]).abs()).fold(0.0, f64::max);
    assert!(moved > 0.05, "{moved}");
}

#[test]
fn a_tool_ball_comes_to_rest_on_the_ground_plane_and_adds_no_mass() {
    // A vertical slider (prismatic along z, 2 kg) carrying a ball of radius 5 cm, released
    // at rest 0.3 m above a plane z = 0. Without the plane it falls 0.5 g t² = 4.9 m in 1 s;
    // with it, the ball ends resting on the plane: centre height ≈ radius.
    let mass = 2.0;
    let radius = 0.05;
    let mut builder = ModelBuilder::new("slider");
    builder
        .add_joint(
            "z",
            JointKind::Prismatic,
            None,
            Transform::identity(),
            nalgebra::Vector3::z(),
            SpatialInertia::from_com(
                mass,
                nalgebra::Vector3::zeros(),
                nalgebra::Matrix3::identity() * 0.01,
            )
            .unwrap(),
        )
        .unwrap();
    let model = builder.build().unwrap();
    let drop = |with_plane: bool| {
        let mut plant = RapierPlant::new(&model, 1e-3, 4).unwrap();
        plant
            .add_tool_ball(0, &nalgebra::Vector3::zeros(), radius, 0.5)
            .unwrap();
        if with_plane {
            plant.add_ground_plane(&Transform::identity(), 0.5).unwrap();
        }
        plant.set_state(&[0.3], &[0.0]).unwrap();
        // Density 0: the collider adds no mass.
        let m = plant.mass_matrix().unwrap()[(0, 0)];
        assert!((m - mass).abs() < 1e-12, "mass {m}");
        for _ in 0..1000 {
            plant.step(&[0.0]).unwrap();
        }
        (plant.q()[0], plant.qd()[0])
    };
    let (z_free, _) = drop(false);
    let (z_rest, v_rest) = drop(true);
    println!(
        "slider after 1 s: free fall z = {z_free:.4} m, on the plane z = {z_rest:.5} m, v = {v_rest:.2e}"
    );
    assert!((z_free - (0.3 - 0.5 * 9.81)).abs() < 1e-2, "{z_free}");
    assert!((z_rest - radius).abs() < 2e-3, "{z_rest}");
    assert!(v_rest.abs() < 1e-2, "{v_rest}");
}
