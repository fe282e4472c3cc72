//! Criterion benchmark of one closed-chain simulation step of the bundled multi-arm rigs.
//!
//! Group `multi_arm`, ids `rig_step/rk4/two_puma560`, `rig_step/rk4/three_puma560`,
//! `rig_step/rk4/two_panda`: one `RigSimulator::set_command` + `step` (RK4, 1 ms, projection
//! on), three new evaluations of the constrained dynamics plus the one at the end of the step
//! (per arm: FK, CRBA, LᵀDL, RNEA, J and J̇q̇ of the grasp frame, A⁻¹Jᵀ; the 6N × 6N constraint
//! matrix and its Cholesky factor). The rig holds its object at rest under the static holding
//! torques (minimum-norm grasp wrenches), so it stays put however long criterion runs.
//!
//! `plant_step/rk4/puma560` is the single-arm reference of the target (the same
//! measurement as `sim_step_plant/rk4/puma560` of the `sim_step` bench), in the same run.
//!
//! Run: `cargo bench -p osc-sim --bench multi_arm`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use osc_core::dynamics::gravity_torques;
use osc_core::kinematics::frame_jacobian;
use osc_core::spatial::skew;
use osc_sim::progress::ProgressMode;
use osc_sim::rig::{RigSimulator, RigSimulatorConfig};
use osc_sim::{Integrator, Simulator, SimulatorConfig};
use std::hint::black_box;

/// Joint torques holding the rig at rest: minimum-norm grasp wrenches with Σ T_iᵀ h_i = −w_g,
/// then Γ_i = g_i + J_iᵀ h_i.
fn holding_torques(sim: &RigSimulator) -> Vec<f64> {
    let rig = sim.rig();
    let s = sim.state();
    let object = rig.object().inertia;
    let p_o = s.object_pose.translation;
    let c = s.object_pose.transform_point(&object.com());
    let fg = rig.gravity_acceleration() * object.mass;
    let ng = (c - p_o).cross(&fg);
    let w_g = DVector::from_column_slice(&[fg.x, fg.y, fg.z, ng.x, ng.y, ng.z]);
    let k = rig.arm_count();
    let mut gm = DMatrix::zeros(6, 6 * k);
    for i in 0..k {
        let mut t = DMatrix::identity(6, 6);
        t.view_mut((3, 0), (3, 3))
            .copy_from(&skew(&(sim.grasp_pose(i).translation - p_o)));
        gm.view_mut((0, 6 * i), (6, 6)).copy_from(&t);
    }
    let h = gm.transpose() * (&gm * gm.transpose()).try_inverse().unwrap() * (-w_g);
    let mut tau = Vec::new();
    for (i, arm) in rig.arms().iter().enumerate() {
        let qi = &s.q.as_slice()[rig.joint_range(i)];
        let mut data = arm.model.create_data();
        let jb = frame_jacobian(&arm.model, &mut data, qi, arm.grasp_frame)
            .unwrap()
            .clone();
        let n = arm.model.dof();
        let mut jw = DMatrix::zeros(6, n);
        for col in 0..n {
            let lin = arm.base.rotation * Vector3::new(jb[(0, col)], jb[(1, col)], jb[(2, col)]);
            let ang = arm.base.rotation * Vector3::new(jb[(3, col)], jb[(4, col)], jb[(5, col)]);
            for r in 0..3 {
                jw[(r, col)] = lin[r];
                jw[(r + 3, col)] = ang[r];
            }
        }
        let g = gravity_torques(&arm.model, &mut data, qi).unwrap().clone();
        tau.extend((g + jw.transpose() * h.rows(6 * i, 6)).iter());
    }
    tau
}

fn bench_multi_arm(c: &mut Criterion) {
    let mut group = c.benchmark_group("multi_arm");
    {
        let model = osc_sim::models::puma560().unwrap();
        let config = SimulatorConfig {
            progress: ProgressMode::Off,
            ..SimulatorConfig::with_integrator(Integrator::Rk4)
        };
        let q0 = [0.3, -0.8, 0.6, 0.4, -0.5, 0.7];
        let mut sim = Simulator::new(model.clone(), config).unwrap();
        sim.set_state(0.0, &q0, &[0.0; 6]).unwrap();
        let mut data = model.create_data();
        let g = gravity_torques(&model, &mut data, &q0).unwrap().clone();
        group.bench_function("plant_step/rk4/puma560", |b| {
            b.iter(|| {
                sim.set_command(g.as_slice()).unwrap();
                sim.step().unwrap();
                black_box(sim.state().q[0])
            })
        });
    }
    for (id, name) in [
        ("two_puma560", "two_puma560_box"),
        ("three_puma560", "three_puma560_plate"),
        ("two_panda", "two_panda_box"),
    ] {
        let file = osc_sim::models::rig(name).unwrap();
        let n = file.rig.dof();
        let mut sim = RigSimulator::new(file.rig.clone(), RigSimulatorConfig::default()).unwrap();
        sim.assemble(
            0.0,
            file.nominal_q.as_slice(),
            &vec![0.0; n],
            Some(&file.nominal_object_pose),
            &Vector6::zeros(),
        )
        .unwrap();
        let tau = holding_torques(&sim);
        group.bench_function(format!("rig_step/rk4/{id}"), |b| {
            b.iter(|| {
                sim.set_command(&tau).unwrap();
                sim.step().unwrap();
                black_box(sim.state().q[0])
            })
        });
        assert!(sim.constraint_error() < 1e-9);
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_multi_arm
}
criterion_main!(benches);
