//! Dextrous dynamic coordination (§7.3, eq. 7.19–7.21) on the PUMA 560 on a 2-axis gantry:
//! dynamic consistency of the null-space torque (J A⁻¹ Nᵀ Γ0 = 0, eq. 5.5), the torque as the
//! plain whole-system tracking torque plus Nᵀ Γ0, Γ0 of both forms against a dense
//! recomputation, the potential of eq. 7.19, typed errors, and no allocation per torque.
//! (The closed-loop properties, with the simulator, are in osc-scenarios' tests.)

mod support;

use nalgebra::{DMatrix, DVector, Vector3};
use osc_core::dynamics::{gravity_torques, mass_matrix};
use osc_core::kinematics::{frame_jacobian, frame_pose};
use osc_core::macro_mini::{DextrousCoordination, NullSpaceGradient};
use osc_core::operational::controllers::{DynamicDecoupling, ServoGains, TrajectoryTracking};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::{Task, TaskSelection};
use osc_core::redundancy::{JointLimitPotential, PostureTask};
use osc_core::{ControlInput, Controller, Model, OscError};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::load_model_file;
use support::rng::{UniformSource, XorShift64Star};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const SPLIT: usize = 2;

fn rig() -> Model {
    load_model_file("puma560_gantry.urdf")
}

fn gains() -> ServoGains {
    ServoGains::critically_damped(8.0).unwrap()
}

fn decoupling(model: &Model, selection: TaskSelection) -> DynamicDecoupling {
    DynamicDecoupling::new(model, Task::new(model, "flange", selection).unwrap()).unwrap()
}

/// A coordination controller with every null-space term on.
fn controller(
    model: &Model,
    selection: TaskSelection,
    form: NullSpaceGradient,
) -> DextrousCoordination {
    DextrousCoordination::new(model, decoupling(model, selection), SPLIT, gains(), gains())
        .unwrap()
        .with_mid_range_gain(3.0)
        .unwrap()
        .with_joint_limit_avoidance(JointLimitPotential::new(model, 0.3, 40.0).unwrap())
        .unwrap()
        .with_dissipation(4.0)
        .unwrap()
        .with_gradient(form)
}

/// A random state: q inside the limits (some mini joints in the limit bands), q̇ ∈ [−1, 1).
fn random_state(model: &Model, rng: &mut XorShift64Star) -> (Vec<f64>, Vec<f64>) {
    let q = model
        .joints()
        .iter()
        .map(|j| rng.uniform(j.limits.lower, j.limits.upper))
        .collect();
    (q, rng.vector(model.dof(), 1.0))
}

fn reference_near(model: &Model, q: &[f64], rng: &mut XorShift64Star) -> PoseReference {
    let mut data = model.create_data();
    let pose = frame_pose(model, &mut data, q, model.frame_id("flange").unwrap()).unwrap();
    PoseReference::new(
        pose.translation + Vector3::from_vec(rng.vector(3, 0.1)),
        Vector3::from_vec(rng.vector(3, 0.5)),
        Vector3::from_vec(rng.vector(3, 2.0)),
        pose.rotation,
        Vector3::zeros(),
        Vector3::zeros(),
    )
    .unwrap()
}

/// Dense J (m × n) of the task at q, A(q) and g(q), computed independently of the controller.
fn dense(
    model: &Model,
    q: &[f64],
    selection: TaskSelection,
) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let mut data = model.create_data();
    let frame = model.frame_id("flange").unwrap();
    let j0 = frame_jacobian(model, &mut data, q, frame).unwrap().clone();
    let s = selection.matrix();
    let m = selection.dim();
    let j = DMatrix::from_fn(m, model.dof(), |r, c| {
        (0..6).map(|k| s[(r, k)] * j0[(k, c)]).sum()
    });
    let a = mass_matrix(model, &mut data, q).unwrap().clone();
    let g = DVector::from_column_slice(gravity_torques(model, &mut data, q).unwrap().as_slice());
    (j, a, g)
}

/// Eq. 5.5 with J̄ of eq. 5.6: J A⁻¹ Nᵀ Γ0 = 0 for the controller's null-space torque, on 40
/// random states of the rig, both forms, position and pose tasks. The torque is large (limit
/// bands, dissipation, gravity), so the check is relative to |J A⁻¹ Γ0|, which is O(1) or more.
#[test]
fn the_null_space_torque_does_not_accelerate_the_end_effector() {
    let model = rig();
    let mut data = model.create_data();
    let mut rng = XorShift64Star(0x7_19_21);
    let mut worst: f64 = 0.0;
    for selection in [TaskSelection::Position, TaskSelection::Pose] {
        for form in [
            NullSpaceGradient::Unweighted,
            NullSpaceGradient::MassWeighted,
        ] {
            let mut ctl = controller(&model, selection, form);
            for _ in 0..10 {
                let (q, qd) = random_state(&model, &mut rng);
                let r = reference_near(&model, &q, &mut rng);
                let mut out = vec![0.0; model.dof()];
                ctl.torque(&model, &mut data, &ControlInput::new(&q, &qd), &r, &mut out)
                    .unwrap();
                let (j, a, _) = dense(&model, &q, selection);
                let a_inv = a.clone().cholesky().unwrap().inverse();
                let nd = DVector::from_column_slice(ctl.null_space_torque());
                let g0 = DVector::from_column_slice(ctl.unprojected_null_space_torque());
                let scale = (&j * &a_inv * &g0).norm().max(1.0);
                let residual = (&j * &a_inv * &nd).norm() / scale;
                worst = worst.max(residual);
                assert!(
                    residual < 1e-10,
                    "{selection:?} {form:?}: |J A⁻¹ Γ_nd| / |J A⁻¹ Γ0| = {residual:e}"
                );
                // And the projection did something: Nᵀ Γ0 ≠ Γ0 for a torque with a task part.
                assert!((&nd - &g0).norm() > 1e-6 * g0.norm());
            }
        }
    }
    println!("worst relative |J A⁻¹ Γ_nd| = {worst:e}");
}

/// Γ0 of each form against a dense recomputation: Unweighted −∇V − k_vq A q̇ + g (eq. 7.20),
/// MassWeighted −A(∇V + k_vq q̇) + g (eq. 5.18), with ∇V = 2 k_d (q − q_mid) on the mini joints
/// (eq. 7.19) plus the limit bands; and the torque is the whole-system tracking torque plus
/// Nᵀ Γ0, compared with the `TrajectoryTracking` controller of the same task and gains.
#[test]
fn the_torque_is_whole_system_tracking_plus_the_projected_gradient() {
    let model = rig();
    let mut data = model.create_data();
    let mut rng = XorShift64Star(0x5_18);
    let (k_d, k_vq) = (3.0, 4.0);
    let limits = JointLimitPotential::new(&model, 0.3, 40.0).unwrap();
    for form in [
        NullSpaceGradient::Unweighted,
        NullSpaceGradient::MassWeighted,
    ] {
        let mut ctl = controller(&model, TaskSelection::Position, form);
        let mut tracking = TrajectoryTracking::new(
            decoupling(&model, TaskSelection::Position),
            gains(),
            gains(),
        );
        let mid = ctl.mid_range().to_vec();
        for _ in 0..8 {
            let (q, qd) = random_state(&model, &mut rng);
            let r = reference_near(&model, &q, &mut rng);
            let input = ControlInput::new(&q, &qd);
            let mut out = vec![0.0; model.dof()];
            ctl.torque(&model, &mut data, &input, &r, &mut out).unwrap();
            let (_, a, g) = dense(&model, &q, TaskSelection::Position);
            let mut grad = DVector::zeros(model.dof());
            for i in SPLIT..model.dof() {
                grad[i] = 2.0 * k_d * (q[i] - mid[i]);
            }
            let band = {
                use osc_core::redundancy::NullSpacePotential;
                let mut b = vec![0.0; model.dof()];
                limits.gradient(&q, &mut b);
                DVector::from_vec(b)
            };
            let qd_v = DVector::from_column_slice(&qd);
            let expected = match form {
                NullSpaceGradient::Unweighted => -(&grad + &band) - k_vq * (&a * &qd_v) + &g,
                NullSpaceGradient::MassWeighted => -(&a * (&grad + &band + k_vq * &qd_v)) + &g,
            };
            let got = DVector::from_column_slice(ctl.unprojected_null_space_torque());
            assert!(
                (&got - &expected).amax() < 1e-9 * expected.amax().max(1.0),
                "{form:?}: {got} vs {expected}"
            );
            let mut plain = vec![0.0; model.dof()];
            tracking
                .torque(&model, &mut data, &input, &r, &mut plain)
                .unwrap();
            for i in 0..model.dof() {
                let diff = out[i] - plain[i] - ctl.null_space_torque()[i];
                assert!(
                    diff.abs() < 1e-9 * out[i].abs().max(1.0),
                    "joint {i}: {diff:e}"
                );
            }
            assert_eq!(ctl.task_error(), tracking.task_error());
        }
    }
}

/// Eq. 7.19: V = k_d Σ_{i ≥ split} (q_i − (q̄_i + q_i)/2)², with the bounds of the model or of a
/// working range; the mid-range of the macro joints carries no stiffness.
#[test]
fn the_mid_range_potential_is_eq_7_19() {
    let model = rig();
    let ctl = DextrousCoordination::new(
        &model,
        decoupling(&model, TaskSelection::Position),
        SPLIT,
        gains(),
        gains(),
    )
    .unwrap()
    .with_mid_range_gain(2.5)
    .unwrap();
    let mid: Vec<f64> = model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            if i < SPLIT {
                0.0
            } else {
                0.5 * (j.limits.lower + j.limits.upper)
            }
        })
        .collect();
    assert_eq!(ctl.mid_range(), mid.as_slice());
    let mut rng = XorShift64Star(0x7_19);
    for _ in 0..5 {
        let (q, _) = random_state(&model, &mut rng);
        let v: f64 = (SPLIT..8).map(|i| 2.5 * (q[i] - mid[i]).powi(2)).sum();
        assert!((ctl.mid_range_potential(&q) - v).abs() < 1e-12 * v.max(1.0));
    }
    let lower = [-1.0, -0.6, -0.6, -1.0, 0.2, -1.0];
    let upper = [1.0, 0.6, 0.4, 1.0, 1.4, 1.0];
    let ctl = ctl.with_working_range(&lower, &upper).unwrap();
    // Mid-range (0, 0, −0.1, 0, 0.8, 0); the macro entries (5, −3) do not count.
    let q = [5.0, -3.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let v = 2.5 * (0.1f64.powi(2) + 0.2f64.powi(2));
    assert!(
        (ctl.mid_range_potential(&q) - v).abs() < 1e-12,
        "{}",
        ctl.mid_range_potential(&q)
    );
    assert_eq!(ctl.working_range(), (&lower[..], &upper[..]));
}

/// j1 revolute with limits, j2 continuous.
const TWO_LINKS: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="link1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j2" type="continuous"><origin xyz="1 0 0"/><parent link="link1"/><child link="link2"/>
    <axis xyz="0 0 1"/></joint>
  <link name="link2"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
</robot>"#;

fn invalid_argument(r: Result<DextrousCoordination, OscError>) -> &'static str {
    match r {
        Err(OscError::InvalidArgument { argument, .. }) => argument,
        other => panic!("expected InvalidArgument, got {other:?}"),
    }
}

/// A split outside 1 ≤ split < n, bad gains, ranges and decouplings are typed errors.
#[test]
fn bad_inputs_are_typed_errors() {
    let model = rig();
    let d = || decoupling(&model, TaskSelection::Position);
    let new = |split| DextrousCoordination::new(&model, d(), split, gains(), gains());
    for split in [0, 8, 9, usize::MAX] {
        assert_eq!(invalid_argument(new(split)), "split", "split {split}");
    }
    let ok = || new(SPLIT).unwrap();
    assert_eq!(invalid_argument(ok().with_mid_range_gain(-1.0)), "k_d");
    assert!(matches!(
        ok().with_mid_range_gain(f64::NAN),
        Err(OscError::NonFinite { .. })
    ));
    assert_eq!(invalid_argument(ok().with_dissipation(-0.1)), "k_vq");
    assert!(matches!(
        ok().with_working_range(&[0.0; 5], &[1.0; 5]),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert_eq!(
        invalid_argument(ok().with_working_range(&[0.0; 6], &[0.0; 6])),
        "upper"
    );
    // A decoupling with its own posture or an estimate model.
    let posture = PostureTask::uniform(&[0.0; 8], 1.0, 1.0).unwrap();
    let with_posture = d().with_posture(posture).unwrap();
    assert_eq!(
        invalid_argument(DextrousCoordination::new(
            &model,
            with_posture,
            SPLIT,
            gains(),
            gains()
        )),
        "decoupling"
    );
    let with_estimate = d().with_estimate_model(&model, model.clone()).unwrap();
    assert_eq!(
        invalid_argument(DextrousCoordination::new(
            &model,
            with_estimate,
            SPLIT,
            gains(),
            gains()
        )),
        "decoupling"
    );
    // A decoupling of another robot; a mini joint without limits.
    let puma = load_model_file("puma560_akb.urdf");
    let other = DynamicDecoupling::new(
        &puma,
        Task::new(&puma, "flange", TaskSelection::Position).unwrap(),
    )
    .unwrap();
    assert!(matches!(
        DextrousCoordination::new(&model, other, SPLIT, gains(), gains()),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    // A mini joint without position limits (continuous) has no mid-range.
    let two = Model::from_urdf_str(TWO_LINKS).unwrap();
    let task = Task::new(&two, "link2", TaskSelection::Position).unwrap();
    assert_eq!(
        invalid_argument(DextrousCoordination::new(
            &two,
            DynamicDecoupling::new(&two, task).unwrap(),
            1,
            gains(),
            gains()
        )),
        "model"
    );
    // Per-cycle: wrong sizes and non-finite inputs.
    let mut ctl = ok();
    let mut data = model.create_data();
    let q = [0.0; 8];
    let r = PoseReference::stationary(Vector3::zeros(), nalgebra::Matrix3::identity()).unwrap();
    let mut out = [0.0; 8];
    assert!(matches!(
        ctl.torque(
            &model,
            &mut data,
            &ControlInput::new(&q[..7], &q[..7]),
            &r,
            &mut out
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    let nan = [f64::NAN; 8];
    assert!(matches!(
        ctl.torque(
            &model,
            &mut data,
            &ControlInput::new(&q, &nan),
            &r,
            &mut out
        ),
        Err(OscError::NonFinite { .. })
    ));
    assert!(matches!(
        ctl.torque(
            &model,
            &mut data,
            &ControlInput::new(&q, &q),
            &r,
            &mut out[..3]
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut pdata = puma.create_data();
    assert!(
        ctl.torque(
            &puma,
            &mut pdata,
            &ControlInput::new(&q[..6], &q[..6]),
            &r,
            &mut out[..6]
        )
        .is_err()
    );
}

/// No allocation per torque, for both forms and both task kinds.
#[test]
fn the_torque_does_not_allocate() {
    let model = rig();
    let mut data = model.create_data();
    let mut rng = XorShift64Star(0xA110C);
    for selection in [TaskSelection::Position, TaskSelection::Pose] {
        for form in [
            NullSpaceGradient::Unweighted,
            NullSpaceGradient::MassWeighted,
        ] {
            let mut ctl = controller(&model, selection, form);
            let (q, qd) = random_state(&model, &mut rng);
            let r = reference_near(&model, &q, &mut rng);
            let input = ControlInput::new(&q, &qd);
            let mut out = vec![0.0; model.dof()];
            let n = allocations_after_warm_up(|| {
                ctl.torque(&model, &mut data, &input, &r, &mut out).unwrap();
            });
            assert_eq!(n, 0, "{selection:?} {form:?}");
            assert!(out.iter().all(|v| v.is_finite()));
        }
    }
}
