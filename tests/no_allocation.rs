//! Proves that the per-cycle algorithms do not touch the heap: a counting global allocator
//! records every allocation made by this thread while a closure runs.

// The counting allocator shared with osc-core's integration tests (a std-only file).
#[allow(dead_code)]
#[path = "../crates/osc-core/tests/support/counting_allocator.rs"]
mod counting_allocator;

use osc::Model;
use osc::dynamics::{
    coriolis_centrifugal, forward_dynamics, gravity_torques, inverse_dynamics, kinetic_energy,
    kinetic_energy_gradient, kinetic_energy_gradient_from_kinematics, ltdl_factor, ltdl_solve,
    ltdl_solve_columns, ltdl_solve_l_columns, ltdl_solve_lt_columns, mass_matrix,
    mass_matrix_product, nonlinear_effects, potential_energy, update_joint_space_model,
};
use osc::kinematics::{
    com_jacobians, forward_kinematics, frame_jacobian, frame_jacobian_dot_qdot,
    frame_jacobian_from_kinematics, frame_pose, point_jacobian,
};
use osc::operational::{Task, TaskDynamics, TaskSelection, recursive_inverse_inertia};
use osc::redundancy::{PosturePotential, TaskHierarchy, null_space_torque, posture_torque};

use counting_allocator::{CountingAllocator, allocations_during};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn models() -> Vec<Model> {
    [
        "puma560_akb.urdf",
        "panda.urdf",
        "ur5.urdf",
        "branching_test.urdf",
    ]
    .iter()
    .map(|f| Model::from_urdf_file(format!("{}/models/{f}", env!("CARGO_MANIFEST_DIR"))).expect(f))
    .collect()
}

#[test]
fn the_allocator_counts() {
    assert_eq!(
        allocations_during(|| drop(std::hint::black_box(vec![1u8; 16]))),
        1
    );
}

#[test]
fn per_cycle_algorithms_do_not_allocate() {
    for model in models() {
        let n = model.dof();
        let mut data = model.create_data();
        let frame = model
            .frame_id(model.frames().last().unwrap().name.as_str())
            .unwrap();
        let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
        let qd: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
        let qdd: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let mut rhs = qdd.clone();
        let mut block = nalgebra::DMatrix::<f64>::from_element(n, 6, 1.0);
        let mut product = vec![0.0; n];
        let frame_name = model.frames().last().unwrap().name.clone();
        let pose_task = Task::new(&model, &frame_name, TaskSelection::Pose).unwrap();
        let position_task = Task::new(&model, &frame_name, TaskSelection::Position).unwrap();
        let mut pose_dynamics = TaskDynamics::new(&model, pose_task).unwrap();
        let mut position_dynamics = TaskDynamics::new(&model, position_task).unwrap();
        let mut hierarchy = TaskHierarchy::new(&model, &[position_task, pose_task]).unwrap();
        let potential = PosturePotential::uniform(&vec![0.0; n], 2.0).unwrap();
        let mut torque = vec![0.0; n];
        let mut gamma0 = vec![0.0; n];
        let mut run = |data: &mut osc::Data| {
            forward_kinematics(&model, data, &q).unwrap();
            frame_pose(&model, data, &q, frame).unwrap();
            frame_jacobian(&model, data, &q, frame).unwrap();
            frame_jacobian_dot_qdot(&model, data, &q, &qd, frame).unwrap();
            inverse_dynamics(&model, data, &q, &qd, &qdd).unwrap();
            nonlinear_effects(&model, data, &q, &qd).unwrap();
            coriolis_centrifugal(&model, data, &q, &qd).unwrap();
            gravity_torques(&model, data, &q).unwrap();
            kinetic_energy_gradient(&model, data, &q, &qd).unwrap();
            kinetic_energy_gradient_from_kinematics(&model, data, &qd).unwrap();
            mass_matrix(&model, data, &q).unwrap();
            forward_dynamics(&model, data, &q, &qd, &qdd).unwrap();
            ltdl_factor(&model, data).unwrap();
            ltdl_solve(&model, data, &mut rhs).unwrap();
            ltdl_solve_columns(&model, data, &mut block).unwrap();
            ltdl_solve_lt_columns(&model, data, &mut block).unwrap();
            ltdl_solve_l_columns(&model, data, &mut block).unwrap();
            mass_matrix_product(&model, data, &qd, &mut product).unwrap();
            kinetic_energy(&model, data, &q, &qd).unwrap();
            potential_energy(&model, data, &q).unwrap();
            point_jacobian(
                &model,
                data,
                &q,
                Some(n - 1),
                &nalgebra::Vector3::new(0.1, 0.0, 0.0),
            )
            .unwrap();
            com_jacobians(&model, data, &q, n - 1).unwrap();
            recursive_inverse_inertia(&model, data, &q, frame).unwrap();
            // The operational-space cycle.
            update_joint_space_model(&model, data, &q, &qd).unwrap();
            frame_jacobian_from_kinematics(&model, data, frame);
            pose_dynamics.update(&model, data).unwrap();
            position_dynamics.update(&model, data).unwrap();
            posture_torque(&model, data, &qdd, &mut gamma0).unwrap();
            null_space_torque(&model, data, &potential, 1.0, &q, &qd, &mut gamma0).unwrap();
            hierarchy
                .torque_from_joint_space_model(
                    &model,
                    data,
                    &[&[0.1, 0.2, 0.3], &[0.0; 6]],
                    Some(&gamma0),
                    &mut torque,
                )
                .unwrap();
        };
        run(&mut data); // warm up: nothing is lazily allocated, but be fair
        let count = allocations_during(|| run(&mut data));
        assert_eq!(count, 0, "{}: {count} allocations per cycle", model.name());
    }
}

#[test]
fn errors_on_the_hot_path_do_not_allocate_either() {
    let model = &models()[0];
    let mut data = model.create_data();
    let short = vec![0.0; model.dof() - 1];
    let count = allocations_during(|| {
        assert!(inverse_dynamics(model, &mut data, &short, &short, &short).is_err());
    });
    assert_eq!(count, 0);
}
