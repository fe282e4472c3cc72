//! Criterion benchmarks of the macro/mini decomposition (§7.1–7.2 of the notes, osc-core
//! `macro_mini`), group `macro_mini`.
//!
//! Cases, each at one fixed state: the PUMA 560 on its 2-axis gantry (`puma560_gantry.urdf`,
//! frame `flange`, q = (0.2, −0.1, 0.3, −0.6, 0.4, 0.3, 0.8, 0.2)) split at joint 2 (gantry |
//! PUMA) with the pose task (m = 6, n_m = 6); the Panda (`panda.urdf`, frame `hand_tcp`,
//! q = (0.3, −0.6, 0.2, −2.0, 0.4, 1.6, 0.5)) split at joint 1 with the pose task and at joint 2
//! with the position task (m = 3, n_m = 5; a pose task would violate eq. 7.1 there). For each
//! case:
//!
//! * `decomposition/<case>`: `update_joint_space_model` + `MacroMini::update` (V, J_M, J_m,
//!   J0 = [V J_M, J_m], A22, Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C from the LᵀDL factor, Λ0 and Λ_m);
//! * `reference/<case>`: `update_joint_space_model` + `TaskDynamics::update` for the same task
//!   at the same q (Λ⁻¹, Λ, J̄, μ, p);
//! * `update_only/<case>` and `task_dynamics_only/<case>`: the two updates alone, after one
//!   `update_joint_space_model`.
//!
//! Run: `cargo bench --bench macro_mini -- --warm-up-time 1 --measurement-time 2`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use osc::Model;
use osc::dynamics::update_joint_space_model;
use osc::macro_mini::MacroMini;
use osc::operational::{Task, TaskDynamics, TaskSelection};
use std::hint::black_box;

const PANDA_Q: [f64; 7] = [0.3, -0.6, 0.2, -2.0, 0.4, 1.6, 0.5];
const GANTRY_Q: [f64; 8] = [0.2, -0.1, 0.3, -0.6, 0.4, 0.3, 0.8, 0.2];

fn load(file: &str) -> Model {
    let path = format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"));
    Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn benches(c: &mut Criterion) {
    let gantry = load("puma560_gantry.urdf");
    let panda = load("panda.urdf");
    let mut group = c.benchmark_group("macro_mini");
    for (case, model, q, frame, split, selection) in [
        (
            "puma560_gantry_split2_pose",
            &gantry,
            &GANTRY_Q[..],
            "flange",
            2,
            TaskSelection::Pose,
        ),
        (
            "panda_split1_pose",
            &panda,
            &PANDA_Q[..],
            "hand_tcp",
            1,
            TaskSelection::Pose,
        ),
        (
            "panda_split2_position",
            &panda,
            &PANDA_Q[..],
            "hand_tcp",
            2,
            TaskSelection::Position,
        ),
    ] {
        let qd = vec![0.0; model.dof()];
        let task = Task::new(model, frame, selection).unwrap();
        let mut data = model.create_data();
        let mut mm = MacroMini::new(model, split, task).unwrap();
        let mut td = TaskDynamics::new(model, task).unwrap();
        group.bench_function(BenchmarkId::new("decomposition", case), |b| {
            b.iter(|| {
                update_joint_space_model(model, &mut data, black_box(q), &qd).unwrap();
                mm.update(model, &data).unwrap();
                black_box(mm.coupling_inertia_inverse()[(0, 0)])
            })
        });
        group.bench_function(BenchmarkId::new("reference", case), |b| {
            b.iter(|| {
                update_joint_space_model(model, &mut data, black_box(q), &qd).unwrap();
                td.update(model, &data).unwrap();
                black_box(td.inertia()[(0, 0)])
            })
        });
        update_joint_space_model(model, &mut data, q, &qd).unwrap();
        group.bench_function(BenchmarkId::new("update_only", case), |b| {
            b.iter(|| {
                mm.update(model, black_box(&data)).unwrap();
                black_box(mm.coupling_inertia_inverse()[(0, 0)])
            })
        });
        group.bench_function(BenchmarkId::new("task_dynamics_only", case), |b| {
            b.iter(|| {
                td.update(model, black_box(&data)).unwrap();
                black_box(td.inertia()[(0, 0)])
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = macro_mini;
    config = Criterion::default().sample_size(50);
    targets = benches
}
criterion_main!(macro_mini);
