//! Criterion benchmarks of the multi-arm control of osc-core (ch. 8 of the notes).
//!
//! Group `multi_arm`, rigs `2_pumas` (two `puma560_akb.urdf` facing each other), `3_pumas`
//! (three around a circle) and `2_pandas` (`panda.urdf`, with a null-space posture per arm),
//! each holding a 2 kg box at a fixed consistent state (q̇ ≠ 0):
//!
//! * `augmented_update`: `AugmentedObject::update` — per arm the joint-space model
//!   (FK, CRBA, LᵀDL, RNEA), J and J̇q̇ of the operational point, Λ_i, J̄_i, μ_i, p_i, the
//!   rotation to world axes; then Λ_L, μ_L, p_L and Λ⊕, μ⊕, p⊕.
//! * `control_step`: one full `MultiArmTracking::torque` with the virtual-linkage
//!   distribution: the update above, F* from the pose error, G and G⁻¹ (Gauss–Jordan,
//!   12 × 12 or 18 × 18), the grasp wrenches and Γ_i = J_iᵀ F_i (+ Nᵀ Γ_i0 on the Pandas).
//!
//! Compare with `operational/osc_step/puma560` of the same session:
//! `cargo bench --bench operational -- 'osc_step/puma560$'` then `cargo bench --bench multi_arm`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3, Vector3};
use osc::kinematics::frame_pose;
use osc::multi_arm::{
    AugmentedObject, MultiArmReference, MultiArmRig, MultiArmTracking, RigArm, RigObject,
    WrenchDistribution,
};
use osc::operational::controllers::ServoGains;
use osc::operational::reference::PoseReference;
use osc::redundancy::PostureTask;
use osc::spatial::{SpatialInertia, Transform};
use osc::{ControlInput, Controller, Model};
use std::hint::black_box;

fn yaw(angle: f64, at: [f64; 3]) -> Transform {
    Transform::new(
        Transform::rotation_about(&Vector3::z(), angle),
        Vector3::new(at[0], at[1], at[2]),
    )
}

/// A consistent rig: the object frame at the mean of the grasp points.
fn rig(file: &str, arms: &[(Transform, Vec<f64>)]) -> (MultiArmRig, Vec<f64>) {
    let path = format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let f = model.frame_id("flange").unwrap();
    let poses: Vec<Transform> = arms
        .iter()
        .map(|(base, q)| base.compose(&frame_pose(&model, &mut model.create_data(), q, f).unwrap()))
        .collect();
    let centre = poses.iter().map(|p| p.translation).sum::<Vector3<f64>>() / poses.len() as f64;
    let world_t_o = Transform::from_translation(centre);
    let rig_arms = arms
        .iter()
        .zip(&poses)
        .map(|((base, _), pose)| RigArm {
            model: model.clone(),
            base: *base,
            grasp_frame: f,
            object_to_grasp: world_t_o.inverse().compose(pose),
        })
        .collect();
    let inertia = SpatialInertia::from_com(
        2.0,
        Vector3::new(0.0, 0.0, 0.02),
        Matrix3::from_diagonal(&Vector3::new(0.008, 0.015, 0.02)),
    )
    .unwrap();
    let q = arms.iter().flat_map(|(_, q)| q.clone()).collect();
    let rig = MultiArmRig::new(
        rig_arms,
        RigObject { inertia },
        Vector3::new(0.0, 0.0, -9.81),
    )
    .unwrap();
    (rig, q)
}

fn rigs() -> Vec<(&'static str, MultiArmRig, Vec<f64>)> {
    let pi = std::f64::consts::PI;
    let puma_q = |k: f64| vec![0.1 * k, -0.5, 0.4 + 0.05 * k, 0.3, 0.6, -0.2];
    let (two, q2) = rig(
        "puma560_akb.urdf",
        &[
            (yaw(0.0, [0.0, 0.0, 0.0]), puma_q(0.0)),
            (yaw(pi, [1.1, 0.05, 0.0]), puma_q(1.0)),
        ],
    );
    let three_arms: Vec<(Transform, Vec<f64>)> = (0..3)
        .map(|k| {
            let a = 2.0 * pi * k as f64 / 3.0;
            (
                yaw(a + pi, [0.9 * a.cos(), 0.9 * a.sin(), 0.0]),
                puma_q(k as f64),
            )
        })
        .collect();
    let (three, q3) = rig("puma560_akb.urdf", &three_arms);
    let (pandas, qp) = rig(
        "panda.urdf",
        &[
            (
                yaw(0.3, [0.0, -0.45, 0.0]),
                vec![0.2, -0.5, 0.1, -2.0, 0.2, 1.6, 0.6],
            ),
            (
                yaw(-0.2, [0.05, 0.45, 0.02]),
                vec![-0.3, -0.6, -0.1, -2.2, -0.1, 1.7, 0.9],
            ),
        ],
    );
    vec![
        ("2_pumas", two, q2),
        ("3_pumas", three, q3),
        ("2_pandas", pandas, qp),
    ]
}

fn benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("multi_arm");
    let gains = ServoGains::critically_damped(10.0).unwrap();
    for (id, rig, q) in rigs() {
        let qd: Vec<f64> = (0..rig.dof())
            .map(|k| 0.1 * ((k % 5) as f64 - 2.0))
            .collect();
        let mut data = rig.create_data();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        aug.update(&rig, &mut data, &q, &qd).unwrap();
        group.bench_function(format!("augmented_update/{id}"), |b| {
            b.iter(|| {
                aug.update(&rig, &mut data, black_box(&q), black_box(&qd))
                    .unwrap();
                black_box(aug.inertia()[(0, 0)])
            })
        });
        let pose = aug.pose();
        let reference = MultiArmReference::new(
            PoseReference::new(
                pose.translation + Vector3::new(0.02, -0.01, 0.01),
                Vector3::zeros(),
                Vector3::zeros(),
                pose.rotation,
                Vector3::zeros(),
                Vector3::zeros(),
            )
            .unwrap(),
            rig.arm_count(),
        );
        let mut ctl =
            MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage).unwrap();
        if rig.arm(0).model.dof() == 7 {
            for i in 0..rig.arm_count() {
                let target = q[rig.joint_range(i)].to_vec();
                ctl.set_posture(i, Some(PostureTask::uniform(&target, 20.0, 4.0).unwrap()))
                    .unwrap();
            }
        }
        let mut tau = vec![0.0; rig.dof()];
        group.bench_function(format!("control_step/{id}"), |b| {
            b.iter(|| {
                let input = ControlInput::new(black_box(&q), black_box(&qd));
                ctl.torque(&rig, &mut data, &input, &reference, &mut tau)
                    .unwrap();
                black_box(tau[0])
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = multi_arm;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(multi_arm);
