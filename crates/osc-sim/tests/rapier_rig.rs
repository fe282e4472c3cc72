//! The closed-chain rigs of ch. 8 on rapier ([`RapierRig`]): loop closure at t = 0 (osc-core's
//! forward kinematics against rapier's placed multibodies), the static hold of a 2 kg box and a
//! plate (the grasp wrenches read back from the impulse joints against the load distribution
//! that the joint torques impose), the object's linear and angular momentum balance with the
//! arms limp, rapier's loop-closure error at 1 kHz × 4 and × 10 substeps, the open-loop
//! recording, and one arm + object against osc-sim's RK4 of the arm with the load merged.
//!
//! Test rigs are built consistently (the rule of the ch. 8 work): every arm's q is chosen
//! (non-singular, checked), its flange pose is computed with osc-core's FK, the object frame O
//! is put at the centroid of the grasp points with world axes, and O_T_grasp = O⁻¹ · grasp.

mod support;

use std::f64::consts::PI;

use nalgebra::{DVector, Matrix3, Vector3, Vector6};
use osc_core::Data;
use osc_core::dynamics::gravity_torques;
use osc_core::kinematics::{frame_jacobian, frame_pose};
use osc_core::multi_arm::{MultiArmRig, RigArm, RigObject};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_sim::SimError;
use osc_sim::rapier_backend::{
    DEFAULT_PGS_ITERATIONS, LoopClosureError, ObjectTrajectory, RapierOptions, RapierRig,
    TorqueRefresh,
};

const G: f64 = 9.81;

/// The PUMA's configuration in every test rig: flange ≈ 0.6 m in front of the base at about
/// the shoulder's height, its z axis horizontal (pointing forward), generic wrist angles.
const Q_ARM: [f64; 6] = [PI, -2.3, 0.1, 0.2, 0.8, 0.1];

/// `n` PUMA 560s around the origin, arm k's base yawed by θ_k = φ₀ + 2πk/n and placed so that
/// its flange sits at radius `r` (`Rz(θ)(r, p_y, p_z)`, p = flange position in the base);
/// the object of `inertia` held at the grasps' centroid. Returns the rig and the stacked q.
fn puma_rig(n: usize, r: f64, phi0: f64, inertia: SpatialInertia) -> (MultiArmRig, Vec<f64>) {
    let model = support::puma();
    let flange = model.frame_id("flange").unwrap();
    let mut data = Data::new(&model);
    let local = frame_pose(&model, &mut data, &Q_ARM, flange).unwrap();
    let sv = frame_jacobian(&model, &mut data, &Q_ARM, flange)
        .unwrap()
        .clone()
        .svd(false, false)
        .singular_values;
    assert!(sv.min() > 0.1, "Q_ARM must be non-singular: σ = {sv:?}");
    let mut grasps = Vec::new();
    let mut bases = Vec::new();
    for k in 0..n {
        let theta = phi0 + 2.0 * PI * k as f64 / n as f64;
        let rz = Transform::rotation_about(&Vector3::z(), theta);
        let base = Transform::new(rz, rz * Vector3::new(r - local.translation.x, 0.0, 0.0));
        grasps.push(base * local);
        bases.push(base);
    }
    let centroid = grasps.iter().map(|g| g.translation).sum::<Vector3<f64>>() / n as f64;
    let object_pose = Transform::from_translation(centroid);
    let arms = bases
        .into_iter()
        .zip(&grasps)
        .map(|(base, grasp)| RigArm {
            model: model.clone(),
            base,
            grasp_frame: flange,
            object_to_grasp: object_pose.inverse() * *grasp,
        })
        .collect();
    let rig = MultiArmRig::new(arms, RigObject { inertia }, Vector3::new(0.0, 0.0, -G)).unwrap();
    let q = (0..n).flat_map(|_| Q_ARM).collect();
    (rig, q)
}

/// Two PUMA 560s facing each other along x (bases yawed 0 and π) holding a 2 kg box
/// 0.3 × 0.2 × 0.15 m at its centre.
fn two_pumas_box() -> (MultiArmRig, Vec<f64>) {
    let (a, b, c) = (0.3_f64, 0.2_f64, 0.15_f64);
    let m = 2.0;
    let inertia = SpatialInertia::from_com(
        m,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        )),
    )
    .unwrap();
    puma_rig(2, 0.15, 0.0, inertia)
}

/// Three PUMA 560s at 120° holding a 1.5 kg plate 0.5 × 0.5 × 0.02 m (the virtual-linkage
/// experiment).
fn three_pumas_plate() -> (MultiArmRig, Vec<f64>) {
    let (a, t) = (0.5_f64, 0.02_f64);
    let m = 1.5;
    let inertia = SpatialInertia::from_com(
        m,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(
            m * (a * a + t * t) / 12.0,
            m * (a * a + t * t) / 12.0,
            m * (2.0 * a * a) / 12.0,
        )),
    )
    .unwrap();
    puma_rig(3, 0.25, 0.3, inertia)
}

/// World pose of arm i's grasp frame from osc-core's FK.
fn osc_grasp_pose(rig: &MultiArmRig, q: &[f64], i: usize) -> Transform {
    let arm = rig.arm(i);
    let mut data = Data::new(&arm.model);
    arm.base
        * frame_pose(
            &arm.model,
            &mut data,
            &q[rig.joint_range(i)],
            arm.grasp_frame,
        )
        .unwrap()
}

/// The static load distribution: every arm carries 1/N of the object's weight at the object's
/// COM, h_i = [−m g₀/N; (c − p_i) × (−m g₀/N)] about its grasp point p_i (Σ h_i balances
/// gravity, about c as well), and the joint torques that hold it, Γ_i = g_i(q_i) + J_iᵀ h_i
/// (base axes; arm i feels −h_i).
fn hold(rig: &MultiArmRig, q: &[f64], object_pose: &Transform) -> (Vec<f64>, Vec<Vector6<f64>>) {
    let n = rig.arm_count() as f64;
    let c = object_pose.transform_point(&rig.object().inertia.com());
    let f = -rig.object().inertia.mass * rig.gravity_acceleration() / n;
    let mut tau = vec![0.0; rig.dof()];
    let mut wrenches = Vec::new();
    for i in 0..rig.arm_count() {
        let arm = rig.arm(i);
        let qi = &q[rig.joint_range(i)];
        let p = osc_grasp_pose(rig, q, i).translation;
        let moment = (c - p).cross(&f);
        let h = Vector6::new(f.x, f.y, f.z, moment.x, moment.y, moment.z);
        let rt = arm.base.rotation.transpose();
        let (fb, nb) = (rt * f, rt * moment);
        let hb = DVector::from_column_slice(&[fb.x, fb.y, fb.z, nb.x, nb.y, nb.z]);
        let mut data = Data::new(&arm.model);
        let g = gravity_torques(&arm.model, &mut data, qi).unwrap().clone();
        let j = frame_jacobian(&arm.model, &mut data, qi, arm.grasp_frame)
            .unwrap()
            .clone();
        let t = g + j.transpose() * hb;
        tau[rig.joint_range(i)].copy_from_slice(t.as_slice());
        wrenches.push(h);
    }
    (tau, wrenches)
}

fn options(substeps: usize, refresh: TorqueRefresh) -> RapierOptions {
    RapierOptions {
        torque_refresh: refresh,
        ..RapierOptions::new(1e-3, substeps)
    }
}

#[test]
fn the_loop_is_closed_at_the_start_and_the_state_reads_back() {
    for (name, (rig, q)) in [
        ("2 PUMAs", two_pumas_box()),
        ("3 PUMAs", three_pumas_plate()),
    ] {
        let sim = RapierRig::new(&rig, options(4, TorqueRefresh::PerStep), &q).unwrap();
        assert_eq!(sim.q(), q.as_slice());
        assert!(sim.qd().iter().all(|v| *v == 0.0));
        for i in 0..rig.arm_count() {
            assert_eq!(sim.arm_q(i), &q[rig.joint_range(i)]);
            // rapier's base placement and multibody FK against osc-core's FK.
            let rapier = sim.arm_grasp_pose(i).unwrap();
            let osc = osc_grasp_pose(&rig, &q, i);
            let fk = (rapier.translation - osc.translation)
                .amax()
                .max((rapier.rotation - osc.rotation).amax());
            assert!(fk < 1e-9, "{name} arm {i}: grasp pose rapier vs osc {fk:e}");
            let e = sim.loop_closure_error(i).unwrap();
            println!(
                "{name} arm {i}: FK {fk:.1e}, closure at t = 0 {:.1e} m {:.1e} rad",
                e.position, e.orientation
            );
            assert!(
                e.position < 1e-9 && e.orientation < 1e-9,
                "{name} arm {i}: {e:?}"
            );
        }
        assert!(sim.object_twist().unwrap().amax() < 1e-12);
        assert!(sim.grasp_wrenches().iter().all(|h| h.amax() == 0.0));
    }
}

/// The rig held at rest by Γ = g + Jᵀh for 1 s: the object stays (drift bounded), the grasp
/// wrenches read back (time mean over steps 100..1000) equal the distribution h_i that the
/// torques impose — sign, units, the factor ½ of rapier's angular rows and the moment's
/// reference point all enter — and the vertical grasp forces sum to m g. rapier's step-to-step
/// jitter of the forces (PGS not converged within a substep) is reported and bounded.
#[test]
fn static_hold_grasp_wrenches_match_the_imposed_distribution() {
    // (refresh, substeps, PGS iterations, bound on the per-step jitter of Σ f_z / m g)
    let cases = [
        (TorqueRefresh::PerSubstep, 4, DEFAULT_PGS_ITERATIONS, 1e-6),
        (TorqueRefresh::PerStep, 4, DEFAULT_PGS_ITERATIONS, 1e-6),
        (TorqueRefresh::PerStep, 10, DEFAULT_PGS_ITERATIONS, 1e-6),
        (TorqueRefresh::PerStep, 4, 4, 1e-6),
    ];
    for (name, (rig, q)) in [
        ("2 PUMAs + box", two_pumas_box()),
        ("3 PUMAs + plate", three_pumas_plate()),
    ] {
        for (refresh, substeps, pgs, jitter_bound) in cases {
            let mut sim = RapierRig::new(&rig, options(substeps, refresh), &q).unwrap();
            sim.set_pgs_iterations(pgs).unwrap();
            let pose0 = sim.object_pose().unwrap();
            let (tau, expected) = hold(&rig, &q, &pose0);
            let mg = rig.object().inertia.mass * G;
            let mut mean = vec![Vector6::zeros(); rig.arm_count()];
            let (mut jitter, mut samples) = (0.0_f64, 0);
            for k in 0..1000 {
                sim.step(&tau, None).unwrap();
                let h = sim.grasp_wrenches();
                if k >= 100 {
                    let sum_z: f64 = h.iter().map(|w| w[2]).sum();
                    jitter = jitter.max((sum_z - mg).abs());
                    for (m, hi) in mean.iter_mut().zip(h) {
                        *m += hi;
                    }
                    samples += 1;
                }
            }
            mean.iter_mut().for_each(|m| *m /= samples as f64);
            let mean_sum_z: f64 = mean.iter().map(|w| w[2]).sum();
            let (mut df, mut dn) = (0.0_f64, 0.0_f64);
            for (m, e) in mean.iter().zip(&expected) {
                df = df.max((m.fixed_rows::<3>(0) - e.fixed_rows::<3>(0)).amax());
                dn = dn.max((m.fixed_rows::<3>(3) - e.fixed_rows::<3>(3)).amax());
            }
            let drift = (sim.object_pose().unwrap().translation - pose0.translation).norm();
            println!(
                "{name} {refresh:?}×{substeps} pgs {pgs}: mean Σf_z − mg = {:.2e} N (mg = {mg:.3} N), \
                 per-step |Σf_z − mg| ≤ {jitter:.2e} N, mean |f_i − f_i*| ≤ {df:.2e} N, \
                 mean |n_i − n_i*| ≤ {dn:.2e} N·m, drift {drift:.2e} m",
                mean_sum_z - mg
            );
            assert!(
                (mean_sum_z - mg).abs() < 1e-7 * mg,
                "{name}: mean Σ f_z − mg = {:e}",
                mean_sum_z - mg
            );
            assert!(
                df < 1e-5 && dn < 1e-5,
                "{name}: mean grasp wrench off by {df:e} N, {dn:e} N·m"
            );
            assert!(jitter < jitter_bound * mg, "{name}: jitter {jitter:e} N");
            assert!(drift < 1e-6, "{name}: the held object drifted {drift:e} m");
        }
    }
}

/// Why [`DEFAULT_PGS_ITERATIONS`] is 16: with rapier's default single Gauss–Seidel sweep per
/// substep the three-arm hold is unstable at 1 kHz × 4 (if rapier's solver improves, this test
/// fails and the default can be revisited). 4 sweeps: see `three_pumas_need_more_than_4_pgs_sweeps_in_motion`.
#[test]
fn one_pgs_sweep_per_substep_does_not_hold_three_pumas() {
    let (rig, q) = three_pumas_plate();
    let mut sim = RapierRig::new(&rig, options(4, TorqueRefresh::PerStep), &q).unwrap();
    sim.set_pgs_iterations(1).unwrap();
    let pose0 = sim.object_pose().unwrap();
    let (tau, _) = hold(&rig, &q, &pose0);
    let mut worst = 0.0_f64;
    for _ in 0..300 {
        sim.step(&tau, None).unwrap();
        worst = worst.max(
            sim.grasp_wrenches()
                .iter()
                .map(|h| h.amax())
                .fold(0.0, f64::max),
        );
    }
    let drift = (sim.object_pose().unwrap().translation - pose0.translation).norm();
    println!("3 PUMAs, 1 PGS sweep, 0.3 s: drift {drift:.2e} m, max |h_i| {worst:.2e}");
    assert!(
        drift > 1e-2 && worst > 1e3,
        "drift {drift:e} m, |h| {worst:e}"
    );
    assert!(sim.set_pgs_iterations(0).is_err());
}

/// The arms limp (Γ = 0) under gravity: the object falls, and its momentum changes exactly by
/// gravity plus the grasp forces read back: m (v_c(t + dt) − v_c(t)) = dt (m g₀ + Σ f_i) per
/// step (PerSubstep: every substep's impulse is read, in the solver's own bases).
#[test]
fn limp_arms_object_momentum_balances_gravity_and_grasp_forces() {
    for (name, (rig, q)) in [
        ("2 PUMAs + box", two_pumas_box()),
        ("3 PUMAs + plate", three_pumas_plate()),
    ] {
        let mut sim = RapierRig::new(&rig, options(4, TorqueRefresh::PerSubstep), &q).unwrap();
        let m = rig.object().inertia.mass;
        let g0 = rig.gravity_acceleration();
        let z0 = sim.object_pose().unwrap().translation.z;
        let tau = vec![0.0; rig.dof()];
        let mut v_prev = Vector3::zeros();
        let (mut residual, mut grasp) = (0.0_f64, 0.0_f64);
        for _ in 0..300 {
            sim.step(&tau, None).unwrap();
            let v = sim.object_twist().unwrap().fixed_rows::<3>(0).into_owned();
            let f: Vector3<f64> = sim
                .grasp_wrenches()
                .iter()
                .map(|h| h.fixed_rows::<3>(0).into_owned())
                .sum();
            residual = residual.max((m * (v - v_prev) / 1e-3 - (m * g0 + f)).amax());
            grasp = grasp.max(f.amax());
            v_prev = v;
        }
        let fall = z0 - sim.object_pose().unwrap().translation.z;
        println!(
            "{name}, limp 0.3 s: fell {fall:.3} m, max |Σ f_i| {grasp:.2} N, momentum residual {residual:.2e} N"
        );
        assert!(fall > 0.01, "{name}: the object must fall, fell {fall} m");
        assert!(grasp > 1.0, "{name}: the arms must act on the object");
        assert!(
            residual < 1e-9 * m * G,
            "{name}: momentum residual {residual:e} N"
        );
    }
}

/// rapier's loop-closure error (max over grasps and time of |p_arm − p_object| and the angle
/// between the two grasp frames) over 3 s at 1 kHz with 4 and 10 substeps, in two motions:
/// (a) the limp rig falling under gravity, (b) the held rig (Γ = g + Jᵀh) shaken by a wrench
/// on the object, f = 10 N sin(2π t) along x and z, n = 1 N·m sin(3π t) about z.
#[test]
fn loop_closure_error_at_1khz_with_4_and_10_substeps() {
    let mut rows = Vec::new();
    for (name, (rig, q)) in [
        ("2 PUMAs + box", two_pumas_box()),
        ("3 PUMAs + plate", three_pumas_plate()),
    ] {
        for motion in ["limp", "shaken"] {
            for substeps in [4, 10] {
                let mut sim =
                    RapierRig::new(&rig, options(substeps, TorqueRefresh::PerStep), &q).unwrap();
                let pose0 = sim.object_pose().unwrap();
                let (hold_tau, _) = hold(&rig, &q, &pose0);
                let tau = if motion == "limp" {
                    vec![0.0; rig.dof()]
                } else {
                    hold_tau
                };
                let mut worst = LoopClosureError::default();
                for k in 0..3000 {
                    let t = k as f64 * 1e-3;
                    let w = if motion == "limp" {
                        Vector6::zeros()
                    } else {
                        let s = 10.0 * (2.0 * PI * t).sin();
                        Vector6::new(s, 0.0, s, 0.0, 0.0, (3.0 * PI * t).sin())
                    };
                    sim.step(&tau, Some(&w)).unwrap();
                    worst = worst.max(sim.max_loop_closure_error().unwrap());
                }
                let travel = (sim.object_pose().unwrap().translation - pose0.translation).norm();
                println!(
                    "{name}, {motion}, 1 kHz × {substeps}, 3 s: closure ≤ {:.2e} m, {:.2e} rad (object moved {travel:.3} m)",
                    worst.position, worst.orientation
                );
                rows.push((name, motion, substeps, worst, travel));
            }
        }
    }
    // Bounds ≈ 2–3 × the errors measured with rapier3d-f64 0.36.1 (16 PGS sweeps per substep).
    let bound =
        |name: &str, motion: &str, substeps: usize| match (name.starts_with('2'), motion, substeps)
        {
            (true, "limp", 4) => (1.5e-5, 4e-5),
            (true, "limp", _) => (2.5e-6, 6e-6),
            (true, _, 4) => (1e-5, 2e-5),
            (true, _, _) => (2e-6, 3e-6),
            (false, "limp", 4) => (2e-4, 5e-4),
            (false, "limp", _) => (3e-5, 6e-5),
            (false, _, 4) => (5e-6, 1e-5),
            (false, _, _) => (1e-6, 2e-6),
        };
    for (name, motion, substeps, worst, travel) in rows {
        let (p, r) = bound(name, motion, substeps);
        assert!(
            travel > 1e-3,
            "{name} {motion}: the object must move ({travel} m)"
        );
        assert!(
            worst.position < p && worst.orientation < r,
            "{name} {motion} ×{substeps}: {worst:?}"
        );
    }
}

/// (b) of the loop-closure test with 4 PGS sweeps per substep: the three-arm loop blows up
/// within the 3 s (with the default 16 it stays closed to ~1e-6 m, previous test).
#[test]
fn three_pumas_need_more_than_4_pgs_sweeps_in_motion() {
    let (rig, q) = three_pumas_plate();
    let mut sim = RapierRig::new(&rig, options(4, TorqueRefresh::PerStep), &q).unwrap();
    sim.set_pgs_iterations(4).unwrap();
    let pose0 = sim.object_pose().unwrap();
    let (tau, _) = hold(&rig, &q, &pose0);
    let mut worst = LoopClosureError::default();
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let s = 10.0 * (2.0 * PI * t).sin();
        sim.step(
            &tau,
            Some(&Vector6::new(s, 0.0, s, 0.0, 0.0, (3.0 * PI * t).sin())),
        )
        .unwrap();
        worst = worst.max(sim.max_loop_closure_error().unwrap());
    }
    println!(
        "3 PUMAs shaken, 4 PGS sweeps, 1 kHz × 4, 3 s: closure ≤ {:.2e} m {:.2e} rad",
        worst.position, worst.orientation
    );
    assert!(worst.position > 1e-4, "{worst:?}");
}

/// The open-loop recording: one sample at t₀ and one per step; the same run twice is identical
/// (rapier is deterministic); the same run at ×4, ×10 and ×40 substeps converges (rapier is first
/// order in h = dt / substeps). This is the function to run against osc-sim's own closed-chain
/// integrator on the same rig, torques and initial state.
#[test]
fn open_loop_recording_is_deterministic_and_converges_with_substeps() {
    let (rig, q) = two_pumas_box();
    let pose0 = RapierRig::new(&rig, options(4, TorqueRefresh::PerStep), &q)
        .unwrap()
        .object_pose()
        .unwrap();
    let (hold_tau, _) = hold(&rig, &q, &pose0);
    // The hold torques plus 10 N·m sin(2π t) on every arm's joint 1: the box swings.
    let torques = |_: usize, t: f64, out: &mut [f64]| {
        out.copy_from_slice(&hold_tau);
        out[0] += 10.0 * (2.0 * PI * t).sin();
        out[6] += 10.0 * (2.0 * PI * t).sin();
    };
    let run = |substeps: usize| {
        let mut sim = RapierRig::new(&rig, options(substeps, TorqueRefresh::PerStep), &q).unwrap();
        sim.run_open_loop(1000, torques).unwrap()
    };
    let start = std::time::Instant::now();
    let a = run(4);
    println!(
        "2 PUMAs, 1 kHz × 4: {:.1} µs per step (wall, this build profile, incl. recording)",
        start.elapsed().as_secs_f64() * 1e3
    );
    assert_eq!(a.len(), 1001);
    assert_eq!(a.time[0], 0.0);
    assert!((a.time[1000] - 1.0).abs() < 1e-12);
    assert_eq!(a.grasp_wrenches[1].len(), 2);
    let same = a.difference(&run(4)).unwrap();
    assert_eq!(
        (same.position, same.orientation),
        (0.0, 0.0),
        "rapier must be deterministic"
    );
    let b = run(10);
    let c = run(40);
    let travel = (0..a.len())
        .map(|k| (a.position(k) - a.position(0)).norm())
        .fold(0.0, f64::max);
    let (d4, d10) = (a.difference(&c).unwrap(), b.difference(&c).unwrap());
    println!(
        "2 PUMAs, 1 s open loop (box up to {travel:.3} m from start): ×4 vs ×40 {:.2e} m {:.2e} rad, ×10 vs ×40 {:.2e} m {:.2e} rad",
        d4.position, d4.orientation, d10.position, d10.orientation
    );
    assert!(travel > 1e-2, "the box must move ({travel} m)");
    assert!(
        d10.position < d4.position,
        "first-order convergence: {d4:?} {d10:?}"
    );
    assert!(d4.position < 3e-5 && d10.position < 1e-5, "{d4:?} {d10:?}");
    assert!(a.difference(&ObjectTrajectory::default()).is_err());
}

#[test]
fn bad_input_is_a_typed_error() {
    let (rig, q) = two_pumas_box();
    assert!(matches!(
        RapierRig::new(&rig, options(0, TorqueRefresh::PerStep), &q),
        Err(SimError::InvalidParameter {
            name: "substeps",
            ..
        })
    ));
    assert!(matches!(
        RapierRig::new(&rig, RapierOptions::new(-1e-3, 4), &q),
        Err(SimError::InvalidParameter { name: "dt", .. })
    ));
    assert!(RapierRig::new(&rig, options(4, TorqueRefresh::PerStep), &q[..6]).is_err());
    let mut sim = RapierRig::new(&rig, options(4, TorqueRefresh::PerStep), &q).unwrap();
    assert!(matches!(sim.step(&[0.0; 11], None), Err(SimError::Core(_))));
    let nan = Vector6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        sim.step(&[0.0; 12], Some(&nan)),
        Err(SimError::Core(_))
    ));
    let mut bad_q = q.clone();
    bad_q[3] = f64::INFINITY;
    assert!(sim.set_state(&bad_q, &[0.0; 12]).is_err());
    assert!(sim.loop_closure_error(2).is_err());
    assert!(sim.arm_grasp_pose(5).is_err());
    // Nothing above changed the state.
    assert_eq!(sim.q(), q.as_slice());
    assert_eq!(sim.time(), 0.0);
}

/// The moments read back in motion: with the arms limp, the object's angular momentum about its
/// COM changes by the grasp moments transported to the COM, Σ (n_i + (p_i − c) × f_i), less the
/// gyroscopic term: I_w (ω(t + h) − ω(t)) / h + ω × I_w ω = Σ … per substep (1 kHz × 1,
/// PerSubstep, so every sample is one solver substep). A factor 2 on rapier's angular rows or
/// a wrong reference point for the moments would leave a residual of the size of the moments.
#[test]
fn limp_arms_object_angular_momentum_balances_the_grasp_moments() {
    for (name, (rig, q)) in [
        ("2 PUMAs + box", two_pumas_box()),
        ("3 PUMAs + plate", three_pumas_plate()),
    ] {
        let mut sim = RapierRig::new(&rig, options(1, TorqueRefresh::PerSubstep), &q).unwrap();
        let tau = vec![0.0; rig.dof()];
        let ic = rig.object().inertia.inertia_com();
        let (mut residual, mut moment) = (0.0_f64, 0.0_f64);
        for _ in 0..300 {
            let pose = sim.object_pose().unwrap();
            let w0 = sim.object_twist().unwrap().fixed_rows::<3>(3).into_owned();
            let iw = pose.rotation * ic * pose.rotation.transpose();
            sim.step(&tau, None).unwrap();
            let w1 = sim.object_twist().unwrap().fixed_rows::<3>(3).into_owned();
            let c = sim
                .object_pose()
                .unwrap()
                .transform_point(&rig.object().inertia.com());
            let mut about_com = Vector3::zeros();
            for (i, h) in sim.grasp_wrenches().iter().enumerate() {
                let p = sim.object_grasp_pose(i).unwrap().translation;
                about_com +=
                    h.fixed_rows::<3>(3) + (p - c).cross(&h.fixed_rows::<3>(0).into_owned());
            }
            let r = iw * (w1 - w0) / 1e-3 + w0.cross(&(iw * w0)) - about_com;
            residual = residual.max(r.amax());
            moment = moment.max(about_com.amax());
        }
        println!(
            "{name}, limp 0.3 s at 1 kHz × 1: max |Σ moments about c| {moment:.2e} N·m, angular residual {residual:.2e} N·m"
        );
        assert!(
            moment > 1e-2,
            "{name}: the grasps must exert moments ({moment} N·m)"
        );
        assert!(
            residual < 2e-5 * moment,
            "{name}: angular residual {residual:e} N·m"
        );
    }
}

/// `model` with `load` (expressed in body `body`'s frame) added to that body: the arm and its
/// rigidly held object as one open chain.
fn with_load(model: &osc_core::Model, body: usize, load: SpatialInertia) -> osc_core::Model {
    let mut b = osc_core::model::ModelBuilder::new(model.name());
    for (i, j) in model.joints().iter().enumerate() {
        b.add_joint(
            &j.name,
            j.kind,
            model.parent(i),
            j.placement,
            j.axis.vector(),
            *model.inertia(i),
        )
        .unwrap();
        b.set_armature(i, j.armature).unwrap();
    }
    for f in model.frames() {
        b.add_frame(&f.name, f.body, f.placement).unwrap();
    }
    b.add_inertia(body, load).unwrap();
    b.set_gravity_acceleration(model.gravity_acceleration())
        .unwrap();
    b.build().unwrap()
}

/// One arm rigidly holding an object is the open chain "arm + load": the rapier rig (multibody
/// + free body + fixed impulse joint, tilted base, object COM off O, grasp off the COM) against
/// osc-sim's RK4 `Simulator` of the PUMA with the object's inertia merged into link 6. The
/// object trajectories of the limp system falling for 0.5 s agree, and rapier converges to
/// osc-sim's as its substep shrinks (first order).
#[test]
fn one_arm_rig_converges_to_osc_sims_arm_with_the_load_merged() {
    use osc_sim::actuation::Actuation;
    use osc_sim::{Integrator, Simulator};
    let model = support::puma();
    let flange = model.frame_id("flange").unwrap();
    let base = Transform::new(
        Transform::rotation_about(&Vector3::z(), 0.7)
            * Transform::rotation_about(&Vector3::x(), 0.3),
        Vector3::new(0.1, -0.2, 0.3),
    );
    let object_to_grasp = Transform::new(
        Transform::rotation_about(&Vector3::y(), 0.4),
        Vector3::new(0.05, 0.0, -0.1),
    );
    let inertia = SpatialInertia::from_com(
        2.0,
        Vector3::new(0.02, -0.01, 0.03),
        Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.015, 0.002, 0.0, 0.002, 0.01),
    )
    .unwrap();
    let rig = MultiArmRig::new(
        vec![RigArm {
            model,
            base,
            grasp_frame: flange,
            object_to_grasp,
        }],
        RigObject { inertia },
        Vector3::new(0.0, 0.0, -G),
    )
    .unwrap();
    let arm = &rig.arm(0).model; // gravity already rotated into the base
    let frame = arm.frame(flange).unwrap().clone();
    let link = frame.body.unwrap();
    let link_to_object = frame.placement * object_to_grasp.inverse(); // L_T_O
    let merged = with_load(arm, link, inertia.transformed(&link_to_object));
    let steps = 500;
    // osc-sim: RK4 at 1 ms on osc-core's ABA.
    let mut sim = Simulator::new(merged.clone(), support::config(Integrator::Rk4)).unwrap();
    sim.set_actuation(Actuation::ideal(&merged)).unwrap();
    sim.set_state(0.0, &Q_ARM, &[0.0; 6]).unwrap();
    sim.set_command(&[0.0; 6]).unwrap();
    let mut data = Data::new(&merged);
    let mut reference = Vec::new();
    for _ in 0..steps {
        sim.step().unwrap();
        let q: Vec<f64> = sim.state().q.iter().copied().collect();
        let pose =
            base * frame_pose(&merged, &mut data, &q, flange).unwrap() * object_to_grasp.inverse();
        reference.push(pose);
    }
    let mut errors = Vec::new();
    for substeps in [4, 16] {
        let mut rapier =
            RapierRig::new(&rig, options(substeps, TorqueRefresh::PerStep), &Q_ARM).unwrap();
        let recorded = rapier.run_open_loop(steps, |_, _, _| {}).unwrap();
        let (mut dp, mut dr) = (0.0_f64, 0.0_f64);
        for k in 0..steps {
            let (a, b) = (&recorded.pose[k + 1], &reference[k]);
            dp = dp.max((a.translation - b.translation).norm());
            let r = a.rotation.transpose() * b.rotation;
            dr = dr.max((r - Matrix3::identity()).amax());
        }
        let travel = (recorded.position(steps) - recorded.position(0)).norm();
        println!(
            "1 PUMA + 2 kg object, limp 0.5 s (object moved {travel:.3} m): rapier ×{substeps} vs osc-sim RK4: {dp:.2e} m, {dr:.2e} (rotation entries)"
        );
        assert!(travel > 0.05, "the object must move ({travel} m)");
        errors.push(dp);
    }
    assert!(errors[0] < 5e-4, "rapier ×4 vs osc-sim: {errors:?}");
    assert!(
        errors[1] < errors[0] / 3.0,
        "first-order convergence towards osc-sim: {errors:?}"
    );
}
