//! The closed-chain rig simulator (`osc_sim::rig`): loop-closure drift with projection and with
//! Baumgarte alone, energy of the unactuated closed chain, static hold, Newton's law on the
//! object, singular arms and rank loss, allocation-free steps.

mod support;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use osc_core::dynamics::gravity_torques;
use osc_core::kinematics::{frame_jacobian, frame_pose};
use osc_core::multi_arm::{MultiArmRig, RigArm, RigObject};
use osc_core::spatial::{SpatialInertia, Transform, skew};
use osc_core::{Model, OscError};
use osc_sim::rig::{ProjectionConfig, RankLossPolicy, RigSimulator, RigSimulatorConfig};
use osc_sim::{Integrator, SimError};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const G: f64 = 9.81;

fn rot_x(a: f64) -> Matrix3<f64> {
    Transform::rotation_about(&Vector3::x(), a)
}

fn rot_z(a: f64) -> Matrix3<f64> {
    Transform::rotation_about(&Vector3::z(), a)
}

/// A 2 kg box 0.3 × 0.2 × 0.1 m, COM offset a little from O (so M_o couples).
fn box_object() -> RigObject {
    let (m, a, b, c) = (2.0, 0.3, 0.2, 0.1);
    let inertia = Matrix3::from_diagonal(&Vector3::new(
        m * (b * b + c * c) / 12.0,
        m * (a * a + c * c) / 12.0,
        m * (a * a + b * b) / 12.0,
    ));
    RigObject {
        inertia: SpatialInertia::from_com(m, Vector3::new(0.02, -0.01, 0.015), inertia).unwrap(),
    }
}

/// A consistent rig: each arm at its q, the object frame at the mean of the grasp positions
/// (rotation `object_rotation`), object_to_grasp derived. Returns the rig and the stacked q.
fn closed_rig(
    arms: Vec<(Model, Transform, Vec<f64>)>,
    object_rotation: Matrix3<f64>,
    gravity: Vector3<f64>,
) -> (MultiArmRig, Vec<f64>, Transform) {
    let mut grasps = Vec::new();
    let mut q_all = Vec::new();
    for (model, base, q) in &arms {
        let frame = model
            .frame_id("flange")
            .or_else(|_| model.frame_id("ee"))
            .unwrap();
        let mut data = model.create_data();
        let pose = *base * frame_pose(model, &mut data, q, frame).unwrap();
        grasps.push((frame, pose));
        q_all.extend_from_slice(q);
    }
    let centre = grasps
        .iter()
        .map(|(_, p)| p.translation)
        .sum::<Vector3<f64>>()
        / grasps.len() as f64;
    let object_pose = Transform::new(object_rotation, centre);
    let rig_arms = arms
        .into_iter()
        .zip(&grasps)
        .map(|((model, base, _), (frame, pose))| RigArm {
            model,
            base,
            grasp_frame: *frame,
            object_to_grasp: object_pose.inverse() * *pose,
        })
        .collect();
    let rig = MultiArmRig::new(rig_arms, box_object(), gravity).unwrap();
    (rig, q_all, object_pose)
}

fn puma() -> Model {
    osc_sim::models::puma560().unwrap()
}

const Q_A: [f64; 6] = [0.3, -0.8, 0.6, 0.4, -0.5, 0.7];
const Q_B: [f64; 6] = [-0.2, -0.6, 0.4, -0.3, 0.6, -0.4];

/// Two floor-mounted PUMAs facing each other.
fn two_pumas() -> (MultiArmRig, Vec<f64>, Transform) {
    closed_rig(
        vec![
            (
                puma(),
                Transform::new(Matrix3::identity(), Vector3::new(0.0, -0.45, 0.0)),
                Q_A.to_vec(),
            ),
            (
                puma(),
                Transform::new(rot_z(std::f64::consts::PI), Vector3::new(0.0, 0.45, 0.0)),
                Q_B.to_vec(),
            ),
        ],
        rot_z(0.3),
        Vector3::new(0.0, 0.0, -G),
    )
}

/// Two ceiling-mounted PUMAs (bases upside down at z = 1.6 m): the unactuated chain hangs and
/// swings about a stable equilibrium.
fn two_hanging_pumas() -> (MultiArmRig, Vec<f64>, Transform) {
    closed_rig(
        vec![
            (
                puma(),
                Transform::new(rot_x(std::f64::consts::PI), Vector3::new(0.0, -0.45, 1.6)),
                Q_A.to_vec(),
            ),
            (
                puma(),
                Transform::new(
                    rot_x(std::f64::consts::PI) * rot_z(std::f64::consts::PI),
                    Vector3::new(0.0, 0.45, 1.6),
                ),
                Q_B.to_vec(),
            ),
        ],
        Matrix3::identity(),
        Vector3::new(0.0, 0.0, -G),
    )
}

fn config(integrator: Integrator, projection: Option<ProjectionConfig>) -> RigSimulatorConfig {
    RigSimulatorConfig {
        integrator,
        projection,
        ..RigSimulatorConfig::default()
    }
}

fn simulator(
    rig: MultiArmRig,
    q: &[f64],
    pose: &Transform,
    cfg: RigSimulatorConfig,
) -> RigSimulator {
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig, cfg).unwrap();
    let a = sim
        .assemble(0.0, q, &vec![0.0; n], Some(pose), &Vector6::zeros())
        .unwrap();
    assert!(a.position_error < 1e-12, "{a:?}");
    sim
}

/// World Jacobian of arm i's grasp frame and its gravity torques, computed here from osc-core.
fn arm_jacobian_and_gravity(
    rig: &MultiArmRig,
    i: usize,
    q: &[f64],
) -> (DMatrix<f64>, DVector<f64>) {
    let arm = rig.arm(i);
    let qi = &q[rig.joint_range(i)];
    let mut data = arm.model.create_data();
    let jb = frame_jacobian(&arm.model, &mut data, qi, arm.grasp_frame)
        .unwrap()
        .clone();
    let n = arm.model.dof();
    let mut jw = DMatrix::zeros(6, n);
    let r = arm.base.rotation;
    for c in 0..n {
        let lin = r * Vector3::new(jb[(0, c)], jb[(1, c)], jb[(2, c)]);
        let ang = r * Vector3::new(jb[(3, c)], jb[(4, c)], jb[(5, c)]);
        for k in 0..3 {
            jw[(k, c)] = lin[k];
            jw[(k + 3, c)] = ang[k];
        }
    }
    let g = gravity_torques(&arm.model, &mut data, qi).unwrap().clone();
    (jw, g)
}

/// Joint torques that hold the rig at rest: the minimum-norm grasp wrenches with
/// Σ T_iᵀ h_i = −w_g (a small least-squares problem), then Γ_i = g_i + J_iᵀ h_i.
fn holding_torques(sim: &RigSimulator) -> Vec<f64> {
    let rig = sim.rig();
    let s = sim.state();
    let n_arms = rig.arm_count();
    let object = rig.object().inertia;
    let p_o = s.object_pose.translation;
    let c = s.object_pose.transform_point(&object.com());
    let fg = rig.gravity_acceleration() * object.mass;
    let ng = (c - p_o).cross(&fg);
    let w_g = DVector::from_column_slice(&[fg.x, fg.y, fg.z, ng.x, ng.y, ng.z]);
    let mut gm = DMatrix::zeros(6, 6 * n_arms);
    for i in 0..n_arms {
        let r = sim.grasp_pose(i).translation - p_o;
        let mut t = DMatrix::identity(6, 6);
        t.view_mut((3, 0), (3, 3)).copy_from(&skew(&r));
        gm.view_mut((0, 6 * i), (6, 6)).copy_from(&t);
    }
    let h = gm.transpose() * (&gm * gm.transpose()).try_inverse().unwrap() * (-w_g);
    let mut tau = Vec::new();
    for i in 0..n_arms {
        let (jw, g) = arm_jacobian_and_gravity(rig, i, s.q.as_slice());
        let hi = h.rows(6 * i, 6).into_owned();
        tau.extend((g + jw.transpose() * hi).iter());
    }
    tau
}

#[test]
fn static_hold_grasp_forces_carry_the_box() {
    let (rig, q, pose) = two_pumas();
    let mut sim = simulator(rig, &q, &pose, RigSimulatorConfig::default());
    let tau = holding_torques(&sim);
    sim.set_command(&tau).unwrap();
    let qdd = DVector::from_column_slice(sim.joint_accelerations());
    assert!(qdd.amax() < 1e-9, "q̈ = {qdd}");
    assert!(sim.object_acceleration().amax() < 1e-9);
    let lift: f64 = sim.grasp_wrenches().iter().map(|h| h[2]).sum();
    assert!((lift - 2.0 * G).abs() < 1e-9, "Σ f_z = {lift}");
    // It stays at rest for 1 s (the hold is an equilibrium of the simulated dynamics).
    let q0 = sim.state().q.clone();
    sim.step_n(1000).unwrap();
    assert!((&sim.state().q - q0).amax() < 1e-9);
    let lift: f64 = sim.grasp_wrenches().iter().map(|h| h[2]).sum();
    assert!((lift - 2.0 * G).abs() < 1e-9, "Σ f_z = {lift}");
}

#[test]
fn newtons_law_on_the_object() {
    // Moving state, arbitrary torques and external wrench: Σ grasp wrenches + gravity +
    // external (at the COM) equals the rate of momentum m a_C, and the moments about the COM
    // equal I_C α + ω × I_C ω, from the simulator's ν̇ (a formulation about the COM, not the
    // one about O the simulator uses).
    let (rig, q, pose) = two_pumas();
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig, RigSimulatorConfig::default()).unwrap();
    let qd: Vec<f64> = (0..n).map(|k| 0.4 * ((k as f64) * 1.3).sin()).collect();
    let nu = Vector6::new(0.1, -0.2, 0.05, 0.3, -0.1, 0.2);
    sim.assemble(0.0, &q, &qd, Some(&pose), &nu).unwrap();
    assert!(sim.constraint_velocity_error() < 1e-12);
    let tau: Vec<f64> = (0..n)
        .map(|k| 5.0 * ((k as f64) * 0.7 + 0.2).cos())
        .collect();
    sim.set_command(&tau).unwrap();
    let f_ext = Vector6::new(1.5, -2.0, 3.0, 0.2, 0.3, -0.4);
    sim.set_external_wrench(&f_ext).unwrap();
    let s = sim.state().clone();
    let object = sim.rig().object().inertia;
    let m = object.mass;
    let r_o = s.object_pose.rotation;
    let p_o = s.object_pose.translation;
    let c = s.object_pose.transform_point(&object.com());
    let i_c = r_o * object.inertia_com() * r_o.transpose();
    let w = s.object_velocity.fixed_rows::<3>(3).into_owned();
    let acc = sim.object_acceleration();
    let (a_o, alpha) = (
        acc.fixed_rows::<3>(0).into_owned(),
        acc.fixed_rows::<3>(3).into_owned(),
    );
    let rc = c - p_o;
    let a_c = a_o + alpha.cross(&rc) + w.cross(&w.cross(&rc));
    let mut force = sim.rig().gravity_acceleration() * m + f_ext.fixed_rows::<3>(0);
    let mut moment_c = f_ext.fixed_rows::<3>(3).into_owned()
        + (p_o - c).cross(&f_ext.fixed_rows::<3>(0).into_owned());
    for (i, h) in sim.grasp_wrenches().iter().enumerate() {
        let f = h.fixed_rows::<3>(0).into_owned();
        let p_i = sim.grasp_pose(i).translation;
        force += f;
        moment_c += h.fixed_rows::<3>(3).into_owned() + (p_i - c).cross(&f);
    }
    let linear = m * a_c - force;
    let angular = i_c * alpha + w.cross(&(i_c * w)) - moment_c;
    assert!(linear.amax() < 1e-9 * force.amax().max(1.0), "{linear}");
    assert!(
        angular.amax() < 1e-9 * moment_c.amax().max(1.0),
        "{angular}"
    );
    // The accelerations keep the constraints: d/dt (J_i q̇_i) = d/dt (T_i ν) along (q̈, ν̇),
    // by central differences of both grasp-point velocities (osc-core's Jacobian here).
    let eps = 1e-6;
    let qdd = DVector::from_column_slice(sim.joint_accelerations());
    let grasp_velocities = |sign: f64| -> Vec<Vector6<f64>> {
        let q = &s.q + &s.qd * (sign * eps);
        let qd = &s.qd + &qdd * (sign * eps);
        let nu = s.object_velocity + acc * (sign * eps);
        let w = s.object_velocity.fixed_rows::<3>(3).into_owned();
        let rot = Transform::rotation_about(&w.normalize(), sign * eps * w.norm()) * r_o;
        let rig = sim.rig();
        (0..rig.arm_count())
            .map(|i| {
                let (jw, _) = arm_jacobian_and_gravity(rig, i, q.as_slice());
                let arm_twist = &jw * qd.rows(rig.joint_range(i).start, rig.arm(i).model.dof());
                let r = rot * rig.arm(i).object_to_grasp.translation;
                let (v, wn) = (
                    nu.fixed_rows::<3>(0).into_owned(),
                    nu.fixed_rows::<3>(3).into_owned(),
                );
                let obj = v + wn.cross(&r);
                Vector6::new(
                    arm_twist[0] - obj.x,
                    arm_twist[1] - obj.y,
                    arm_twist[2] - obj.z,
                    arm_twist[3] - wn.x,
                    arm_twist[4] - wn.y,
                    arm_twist[5] - wn.z,
                )
            })
            .collect()
    };
    let (plus, minus) = (grasp_velocities(1.0), grasp_velocities(-1.0));
    for (a, b) in plus.iter().zip(&minus) {
        let rate = (a - b) / (2.0 * eps);
        assert!(rate.amax() < 1e-6, "d/dt Φ̇ = {rate}");
    }
}

/// Runs `seconds` of the unactuated rig at 1 kHz; returns (max |Φ| position part in m, max
/// relative energy error |E − E0| / max T).
fn run_unactuated(cfg: RigSimulatorConfig, seconds: f64, hanging: bool) -> (f64, f64, f64) {
    let (rig, q, pose) = if hanging {
        two_hanging_pumas()
    } else {
        two_pumas()
    };
    let mut sim = simulator(rig, &q, &pose, cfg);
    let e0 = sim.mechanical_energy().unwrap();
    let steps = (seconds / sim.step_size()).round() as u64;
    let (mut drift, mut de, mut t_max) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..steps {
        sim.step().unwrap();
        drift = drift.max(sim.constraint_position_error());
        if k % 10 == 0 {
            let t = sim.kinetic_energy().unwrap();
            let e = t + sim.potential_energy().unwrap();
            de = de.max((e - e0).abs());
            t_max = t_max.max(t);
        }
    }
    (drift, de, t_max)
}

#[test]
fn constraint_drift_with_projection_rk4() {
    let (drift, de, t_max) = run_unactuated(RigSimulatorConfig::default(), 10.0, true);
    println!(
        "RK4 + projection, 10 s at 1 kHz: max loop-closure error {drift:.2e} m, |ΔE| {de:.2e} J, max T {t_max:.3} J, |ΔE|/max T {:.2e}",
        de / t_max
    );
    assert!(drift < 1e-9, "drift {drift:e}");
    assert!(t_max > 1.0, "the chain must really swing (max T = {t_max})");
    assert!(de / t_max < 1e-6, "energy drift {:.3e}", de / t_max);
}

#[test]
fn constraint_drift_with_baumgarte_alone_rk4() {
    let (drift, de, t_max) = run_unactuated(config(Integrator::Rk4, None), 10.0, true);
    println!(
        "RK4 + Baumgarte alone, 10 s at 1 kHz: max loop-closure error {drift:.2e} m, |ΔE|/max T {:.2e}",
        de / t_max
    );
    assert!(drift < 1e-6, "drift {drift:e}");
}

#[test]
fn semi_implicit_euler_with_projection_stays_closed() {
    let (drift, de, t_max) = run_unactuated(
        config(
            Integrator::SemiImplicitEuler,
            Some(ProjectionConfig::default()),
        ),
        2.0,
        true,
    );
    println!(
        "semi-implicit Euler + projection, 2 s at 1 kHz: max loop-closure error {drift:.2e} m, |ΔE|/max T {:.2e}",
        de / t_max
    );
    assert!(drift < 1e-9, "drift {drift:e}");
    assert!(de / t_max < 5e-2);
}

#[test]
fn symplectic_euler_is_refused() {
    let (rig, _, _) = two_pumas();
    let err = RigSimulator::new(rig, config(Integrator::SymplecticEuler, None)).unwrap_err();
    assert!(matches!(
        err,
        SimError::InvalidParameter {
            name: "integrator",
            ..
        }
    ));
}

#[test]
fn one_singular_arm_simulates_normally() {
    // Arm A at the PUMA's wrist singularity (q5 = 0): J_A loses rank, Φ_q does not.
    let mut qa = Q_A;
    qa[4] = 0.0;
    let (rig, q, pose) = closed_rig(
        vec![
            (
                puma(),
                Transform::new(Matrix3::identity(), Vector3::new(0.0, -0.45, 0.0)),
                qa.to_vec(),
            ),
            (
                puma(),
                Transform::new(rot_z(std::f64::consts::PI), Vector3::new(0.0, 0.45, 0.0)),
                Q_B.to_vec(),
            ),
        ],
        Matrix3::identity(),
        Vector3::new(0.0, 0.0, -G),
    );
    let mut sim = simulator(rig, &q, &pose, RigSimulatorConfig::default());
    let tau = holding_torques(&sim);
    sim.set_command(&tau).unwrap();
    assert!(!sim.regularized());
    let lift: f64 = sim.grasp_wrenches().iter().map(|h| h[2]).sum();
    assert!((lift - 2.0 * G).abs() < 1e-8, "Σ f_z = {lift}");
    sim.set_command(&[0.0; 12]).unwrap();
    sim.step_n(500).unwrap();
    assert!(sim.state().q.iter().all(|v| v.is_finite()));
    assert!(sim.constraint_position_error() < 1e-9);
}

/// Two PUMAs on the same base at the same wrist-singular configuration grasping the object at
/// the same place: the wrench that both wrists cannot resist cancels between the arms, so
/// Φ_q loses rank (redundant constraints).
fn redundant_rig() -> (MultiArmRig, Vec<f64>, Transform) {
    let mut qa = Q_A;
    qa[4] = 0.0;
    let base = Transform::new(Matrix3::identity(), Vector3::new(0.0, -0.45, 0.0));
    closed_rig(
        vec![(puma(), base, qa.to_vec()), (puma(), base, qa.to_vec())],
        Matrix3::identity(),
        Vector3::new(0.0, 0.0, -G),
    )
}

#[test]
fn rank_loss_is_a_typed_error() {
    let (rig, q, pose) = redundant_rig();
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig, RigSimulatorConfig::default()).unwrap();
    let err = sim
        .set_state(0.0, &q, &vec![0.0; n], &pose, &Vector6::zeros())
        .unwrap_err();
    assert!(
        matches!(err, SimError::Core(OscError::SingularMatrix { .. })),
        "{err}"
    );
    // Non-singular, the same doubled arm is fine.
    let (rig2, _, _) = two_pumas();
    assert!(RigSimulator::new(rig2, RigSimulatorConfig::default()).is_ok());
}

#[test]
fn rank_loss_regularised_solve_stays_finite() {
    let (rig, q, pose) = redundant_rig();
    let cfg = RigSimulatorConfig {
        rank_loss: RankLossPolicy::Regularize(1e-8),
        ..RigSimulatorConfig::default()
    };
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig, cfg).unwrap();
    sim.set_state(0.0, &q, &vec![0.0; n], &pose, &Vector6::zeros())
        .unwrap();
    assert!(sim.regularized());
    sim.step_n(200).unwrap();
    let s = sim.state();
    assert!(s.q.iter().chain(s.qd.iter()).all(|v| v.is_finite()));
    assert!(
        sim.grasp_wrenches()
            .iter()
            .all(|h| h.iter().all(|v| v.is_finite()))
    );
    assert!(
        sim.constraint_position_error() < 1e-6,
        "{}",
        sim.constraint_position_error()
    );
}

#[test]
fn assembly_closes_the_loops_from_an_approximate_state() {
    let (rig, q, pose) = two_pumas();
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig, RigSimulatorConfig::default()).unwrap();
    let q_off: Vec<f64> = q
        .iter()
        .enumerate()
        .map(|(k, v)| v + 0.02 * ((k as f64) * 2.1).sin())
        .collect();
    let a = sim
        .assemble(0.0, &q_off, &vec![0.0; n], None, &Vector6::zeros())
        .unwrap();
    assert!(a.position_error < 1e-12, "{a:?}");
    assert!(sim.constraint_error() < 1e-12);
    // The object pose came from arm 0's loop (None): close to the nominal one.
    assert!((sim.state().object_pose.translation - pose.translation).amax() < 0.1);
}

#[test]
fn a_step_does_not_allocate() {
    let (rig, q, pose) = two_pumas();
    let mut sim = simulator(rig, &q, &pose, RigSimulatorConfig::default());
    let tau = holding_torques(&sim);
    let n = allocations_after_warm_up(|| {
        sim.set_command(&tau).unwrap();
        sim.set_external_wrench(&Vector6::new(0.0, 0.0, 0.5, 0.0, 0.0, 0.0))
            .unwrap();
        sim.step().unwrap();
    });
    assert_eq!(n, 0);
    let mut euler = simulator(
        two_pumas().0,
        &q,
        &pose,
        config(
            Integrator::SemiImplicitEuler,
            Some(ProjectionConfig::default()),
        ),
    );
    assert_eq!(allocations_after_warm_up(|| euler.step().unwrap()), 0);
}

/// The bundled rigs: from their stored nominal state, assembly closes every loop to < 1e-12
/// (the stored q are the inverse-kinematics solutions to 1e-6 rad, so the assembly moves
/// little), the constraint matrix has full rank, and holding torques carry the object (Σ f_z
/// = m g).
#[test]
fn bundled_rigs_assemble_and_hold() {
    for r in osc_models::RIGS {
        let file = osc_sim::models::rig(r.name).unwrap();
        let n = file.rig.dof();
        let mass = file.rig.object().inertia.mass;
        let mut sim = RigSimulator::new(file.rig.clone(), RigSimulatorConfig::default()).unwrap();
        let a = sim
            .assemble(
                0.0,
                file.nominal_q.as_slice(),
                &vec![0.0; n],
                Some(&file.nominal_object_pose),
                &Vector6::zeros(),
            )
            .unwrap();
        assert!(a.position_error < 1e-12, "{}: {a:?}", r.name);
        let moved = (&sim.state().q - &file.nominal_q).amax();
        assert!(moved < 1e-4, "{}: assembly moved q by {moved}", r.name);
        let tau = holding_torques(&sim);
        sim.set_command(&tau).unwrap();
        let lift: f64 = sim.grasp_wrenches().iter().map(|h| h[2]).sum();
        assert!((lift - mass * G).abs() < 1e-9, "{}: Σ f_z = {lift}", r.name);
        assert!(sim.object_acceleration().amax() < 1e-9, "{}", r.name);
        sim.step_n(100).unwrap();
        assert!(sim.constraint_error() < 1e-12, "{}", r.name);
    }
}

/// Two planar 3R arms in one plane holding an object: neither can move out of the plane, so
/// the out-of-plane constraint rows of both grasps are redundant (a degenerate grasp) at every
/// configuration — a typed error, or with the regularised solve a finite motion that keeps the
/// loops closed and the object in its plane.
#[test]
fn degenerate_grasp_of_coplanar_planar_arms() {
    let planar = osc_sim::models::planar_3r().unwrap();
    let (rig, q, pose) = closed_rig(
        vec![
            (planar.clone(), Transform::identity(), vec![0.3, 0.5, 0.4]),
            (
                planar,
                Transform::new(rot_z(std::f64::consts::PI), Vector3::new(2.5, 0.0, 0.0)),
                vec![0.2, 0.6, -0.3],
            ),
        ],
        Matrix3::identity(),
        Vector3::new(0.0, 0.0, -G),
    );
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig.clone(), RigSimulatorConfig::default()).unwrap();
    let err = sim
        .set_state(0.0, &q, &vec![0.0; n], &pose, &Vector6::zeros())
        .unwrap_err();
    assert!(
        matches!(err, SimError::Core(OscError::SingularMatrix { .. })),
        "{err}"
    );
    assert!(sim.step().is_err(), "no valid state yet");
    let cfg = RigSimulatorConfig {
        rank_loss: RankLossPolicy::Regularize(1e-9),
        ..RigSimulatorConfig::default()
    };
    let mut sim = RigSimulator::new(rig, cfg).unwrap();
    sim.set_state(0.0, &q, &vec![0.0; n], &pose, &Vector6::zeros())
        .unwrap();
    sim.set_command(&[1.0, -0.5, 0.2, 0.0, 0.3, 0.1]).unwrap();
    sim.step_n(500).unwrap();
    assert!(sim.regularized());
    let s = sim.state();
    assert!(s.q.iter().chain(s.qd.iter()).all(|v| v.is_finite()));
    assert!(sim.constraint_error() < 1e-9, "{}", sim.constraint_error());
    assert!((s.object_pose.translation.z - pose.translation.z).abs() < 1e-9);
    assert!(
        (&s.q - DVector::from_column_slice(&q)).amax() > 1e-3,
        "it moved"
    );
}

/// The velocity projection is M-orthogonal: it removes only the constraint-violating part, so
/// T(ẋ) = T(P ẋ) + T(ẋ − P ẋ) (Pythagoras in the kinetic metric), and a consistent velocity
/// is left unchanged.
#[test]
fn velocity_projection_is_orthogonal_in_the_mass_metric() {
    let (rig, q, pose) = two_pumas();
    let n = rig.dof();
    let mut sim = RigSimulator::new(rig, RigSimulatorConfig::default()).unwrap();
    let qd: Vec<f64> = (0..n)
        .map(|k| 0.5 * ((k as f64) * 0.9 + 0.3).sin())
        .collect();
    let nu = Vector6::new(0.2, -0.1, 0.3, -0.4, 0.2, 0.1);
    sim.assemble(0.0, &q, &qd, Some(&pose), &nu).unwrap();
    let (q_c, pose_c) = (sim.state().q.clone(), sim.state().object_pose);
    let (qd_p, nu_p) = (sim.state().qd.clone(), sim.state().object_velocity);
    assert!(sim.constraint_velocity_error() < 1e-12);
    let mut energy = |qd: &[f64], nu: &Vector6<f64>| {
        sim.set_state(0.0, q_c.as_slice(), qd, &pose_c, nu).unwrap();
        sim.kinetic_energy().unwrap()
    };
    let t_full = energy(&qd, &nu);
    let t_proj = energy(qd_p.as_slice(), &nu_p);
    let dqd: Vec<f64> = qd.iter().zip(qd_p.iter()).map(|(a, b)| a - b).collect();
    let t_removed = energy(&dqd, &(nu - nu_p));
    assert!(
        t_removed > 1e-3 * t_full,
        "the start velocity really violated the constraints"
    );
    assert!(
        (t_full - t_proj - t_removed).abs() < 1e-12 * t_full,
        "{t_full} vs {t_proj} + {t_removed}"
    );
    // Projecting again changes nothing.
    let a = sim
        .assemble(0.0, q_c.as_slice(), qd_p.as_slice(), Some(&pose_c), &nu_p)
        .unwrap();
    assert_eq!(a.iterations, 0);
    assert!((&sim.state().qd - &qd_p).amax() < 1e-12);
}
