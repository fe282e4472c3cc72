//! The O(n) force-propagator recursion for Λ0⁻¹ = J0 A⁻¹ J0ᵀ (eq. 5.1) against the dense
//! route (CRBA, a dense inverse of A, J0 from the Jacobian code) on random chains and trees
//! with every kind of joint, rotor inertia and frames on every body, against `TaskDynamics`
//! (the LᵀDL route) on the PUMA, Panda and UR5, and its allocation and error behaviour.
//!
//! Run with `--nocapture` to see the worst errors observed.

mod support;

use nalgebra::{DMatrix, Matrix6};
use osc_core::kinematics::frame_jacobian;
use osc_core::operational::{Task, TaskDynamics, TaskSelection, recursive_inverse_inertia};
use osc_core::{FrameId, OscError};
use proptest::prelude::*;
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::dynamics::mass_matrix_of;
use support::model_files::load_model_file;
use support::property::{ensure, run_property};
use support::random_robot::{ALL_PARAMS, Joints, RobotSpec, Topology, joint_params, random_robot};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// J0 A⁻¹ J0ᵀ with a dense inverse of A.
fn dense_inverse_inertia(model: &osc_core::Model, q: &[f64], frame: FrameId) -> Matrix6<f64> {
    let mut data = model.create_data();
    let j = DMatrix::from_iterator(
        6,
        model.dof(),
        frame_jacobian(model, &mut data, q, frame)
            .unwrap()
            .iter()
            .copied(),
    );
    let a_inv = mass_matrix_of(model, q).try_inverse().unwrap();
    let dense = &j * a_inv * j.transpose();
    Matrix6::from_fn(|r, c| dense[(r, c)])
}

#[test]
fn recursion_equals_j_a_inverse_jt_on_random_trees_at_every_frame() {
    let strategy = (
        joint_params(ALL_PARAMS, 1..=20),
        prop_oneof![
            2 => Just(Topology::Chain),
            1 => Just(Topology::Tree),
            1 => Just(Topology::TwoBranches),
        ],
        any::<bool>(),
    );
    run_property(
        "Λ0⁻¹ recursive = J0 A⁻¹ J0ᵀ",
        96,
        strategy,
        |(params, topology, armature)| {
            let r = random_robot(
                &params,
                RobotSpec {
                    topology,
                    joints: Joints::Random,
                    frames: true,
                    armature,
                },
            );
            let m = &r.model;
            let mut data = m.create_data();
            let mut worst = 0.0f64;
            for f in 0..m.frames().len() {
                let frame = FrameId(f);
                let recursive = recursive_inverse_inertia(m, &mut data, &r.q, frame).unwrap();
                let dense = dense_inverse_inertia(m, &r.q, frame);
                let scale = dense.amax().max(1e-12);
                let e = (recursive - dense).amax() / scale;
                ensure(e < 1e-9, || {
                    format!("frame {f}: recursive {recursive} ≠ dense {dense}")
                })?;
                ensure(
                    (recursive - recursive.transpose()).amax() <= 1e-12 * scale,
                    || "not symmetric".into(),
                )?;
                worst = worst.max(e);
            }
            Ok(vec![("recursive − dense", worst)])
        },
    );
}

#[test]
fn recursion_equals_the_ltdl_route_of_task_dynamics_on_the_bundled_arms() {
    for (file, frame) in [
        ("puma560_akb.urdf", "flange"),
        ("panda.urdf", "hand_tcp"),
        ("ur5.urdf", "tool0"),
    ] {
        let model = load_model_file(file);
        let n = model.dof();
        let mut data = model.create_data();
        let task = Task::new(&model, frame, TaskSelection::Pose).unwrap();
        let frame_id = task.frame;
        // Λ⁻¹ does not depend on the inversion policy (which only decides how Λ is formed).
        let mut dynamics = TaskDynamics::new(&model, task).unwrap();
        let mut worst = 0.0f64;
        for k in 0..20 {
            let q: Vec<f64> = (0..n)
                .map(|i| 2.5 * ((k * n + i) as f64 * 0.618 + 0.3).sin())
                .collect();
            let qd = vec![0.0; n];
            osc_core::dynamics::update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
            dynamics.update(&model, &data).unwrap();
            let ltdl = Matrix6::from_fn(|r, c| dynamics.inertia_inverse()[(r, c)]);
            let recursive = recursive_inverse_inertia(&model, &mut data, &q, frame_id).unwrap();
            let e = (recursive - ltdl).amax() / ltdl.amax();
            worst = worst.max(e);
        }
        println!("{file}: |recursive − LᵀDL| / |Λ0⁻¹| ≤ {worst:.2e}");
        assert!(worst < 1e-11, "{file}: {worst:e}");
    }
}

#[test]
fn recursion_allocates_nothing_and_rejects_bad_input() {
    let model = load_model_file("panda.urdf");
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let q = vec![0.1, -0.4, 0.3, -2.0, 0.2, 1.6, 0.7];
    let count = allocations_after_warm_up(|| {
        std::hint::black_box(recursive_inverse_inertia(&model, &mut data, &q, frame).unwrap());
    });
    assert_eq!(count, 0);
    assert!(matches!(
        recursive_inverse_inertia(&model, &mut data, &q[..6], frame),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut nan = q.clone();
    nan[2] = f64::NAN;
    assert!(matches!(
        recursive_inverse_inertia(&model, &mut data, &nan, frame),
        Err(OscError::NonFinite { .. })
    ));
    assert!(recursive_inverse_inertia(&model, &mut data, &q, FrameId(10_000)).is_err());
    let other = load_model_file("puma560_akb.urdf");
    assert!(matches!(
        recursive_inverse_inertia(&model, &mut other.create_data(), &q, frame),
        Err(OscError::WorkspaceMismatch { .. })
    ));
}

#[test]
fn a_frame_on_the_base_has_zero_inverse_inertia() {
    let model = load_model_file("puma560_akb.urdf");
    let base = (0..model.frames().len())
        .map(FrameId)
        .find(|f| model.frame(*f).unwrap().body.is_none())
        .expect("the URDF has a base-fixed frame");
    let mut data = model.create_data();
    let zero = recursive_inverse_inertia(&model, &mut data, &[0.1; 6], base).unwrap();
    assert_eq!(zero, Matrix6::zeros());
}
