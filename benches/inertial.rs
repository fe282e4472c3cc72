//! Criterion benchmarks of the inertial properties of chapter 6 (`osc::inertial`) on the Panda
//! (`panda.urdf`, frame `flange`, 7 dof). Every iteration evaluates the next of 1000 fixed
//! random configurations (seeded, q uniform within ±π), as in `operational.rs`.
//!
//! Group `inertial`:
//! * `effective_mass_recursive`: m_u along one fixed direction from q —
//!   `InertialProperties::update_from_configuration` (the O(n) articulated-body recursion for
//!   Λ0⁻¹, no A) + `effective_mass`.
//! * `effective_mass_ltdl`: the same by the LᵀDL route — `mass_matrix` (FK + CRBA) +
//!   `ltdl_factor` + `InertialProperties::update` (J0, Y = L⁻ᵀ J0ᵀ, Λ0⁻¹ = Yᵀ D⁻¹ Y) +
//!   `effective_mass`.
//! * `blocks`: from q (recursion), Λ_v⁻¹, Λ_ω⁻¹, Λ̄_vω and the inverses Λ_v, Λ_ω.
//! * `principal_axes`: from q (recursion), the extremes of both blocks (two 3 × 3 symmetric
//!   eigen-decompositions).
//! * `belted_ellipsoid`: from q (recursion), the belted ellipsoid of Λ_v on a fixed 19 × 37 mesh
//!   (703 vertices).
//! * `reference_task_dynamics`: `update_joint_space_model` + `TaskDynamics::update` for the
//!   pose task of the same frame, from the same q (what a controller computes every cycle; it
//!   gives Λ0 but also J̄, μ, p). The target of issue 12: `effective_mass_*` cost no more.
//!
//! Run: `cargo bench --bench inertial`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use osc::Model;
use osc::dynamics::{ltdl_factor, mass_matrix, update_joint_space_model};
use osc::inertial::{DirectionGrid, EllipsoidKind, InertialBlock, InertialProperties};
use osc::operational::{Task, TaskDynamics, TaskSelection};
use std::hint::black_box;

const STATES: usize = 1000;

/// SplitMix64 uniform in [−w, w), so the states are the same on every run.
struct SplitMix(u64);
impl SplitMix {
    fn uniform(&mut self, half_width: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * half_width
    }
}

fn bench_inertial(c: &mut Criterion) {
    let path = format!("{}/models/panda.urdf", env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_urdf_file(&path).unwrap();
    let frame = model.frame_id("flange").unwrap();
    let n = model.dof();
    let mut rng = SplitMix(42);
    let states: Vec<Vec<f64>> = (0..STATES)
        .map(|_| (0..n).map(|_| rng.uniform(std::f64::consts::PI)).collect())
        .collect();
    let zeros = vec![0.0; n];
    let u = Vector3::new(0.6, -0.48, 0.64);
    let mut data = model.create_data();
    let mut props = InertialProperties::new(&model, frame).unwrap();
    let grid = DirectionGrid::new(19, 37).unwrap();
    let mut vertices = vec![Vector3::zeros(); grid.len()];
    let mut td = TaskDynamics::new(
        &model,
        Task {
            frame,
            selection: TaskSelection::Pose,
        },
    )
    .unwrap();

    let mut group = c.benchmark_group("inertial");
    let mut k = 0;
    let mut next = || {
        k = (k + 1) % STATES;
        k
    };
    group.bench_function("effective_mass_recursive", |b| {
        b.iter(|| {
            let q = &states[next()];
            props
                .update_from_configuration(&model, &mut data, q)
                .unwrap();
            black_box(props.effective_mass(&u).unwrap())
        })
    });
    group.bench_function("effective_mass_ltdl", |b| {
        b.iter(|| {
            let q = &states[next()];
            mass_matrix(&model, &mut data, q).unwrap();
            ltdl_factor(&model, &mut data).unwrap();
            props.update(&model, &data).unwrap();
            black_box(props.effective_mass(&u).unwrap())
        })
    });
    group.bench_function("blocks", |b| {
        b.iter(|| {
            let q = &states[next()];
            props
                .update_from_configuration(&model, &mut data, q)
                .unwrap();
            black_box((
                props.linear_inertia_inverse(),
                props.angular_inertia_inverse(),
                props.coupling(),
                props.linear_inertia().unwrap(),
                props.angular_inertia().unwrap(),
            ))
        })
    });
    group.bench_function("principal_axes", |b| {
        b.iter(|| {
            let q = &states[next()];
            props
                .update_from_configuration(&model, &mut data, q)
                .unwrap();
            black_box((
                props.principal_axes(InertialBlock::Linear).unwrap(),
                props.principal_axes(InertialBlock::Angular).unwrap(),
            ))
        })
    });
    group.bench_function("belted_ellipsoid", |b| {
        b.iter(|| {
            let q = &states[next()];
            props
                .update_from_configuration(&model, &mut data, q)
                .unwrap();
            props
                .ellipsoid(
                    InertialBlock::Linear,
                    EllipsoidKind::Belted,
                    &grid,
                    0.01,
                    &mut vertices,
                )
                .unwrap();
            black_box(vertices[100])
        })
    });
    group.bench_function("reference_task_dynamics", |b| {
        b.iter(|| {
            let q = &states[next()];
            update_joint_space_model(&model, &mut data, q, &zeros).unwrap();
            td.update(&model, &data).unwrap();
            black_box(td.inertia()[(0, 0)])
        })
    });
    group.finish();
}

criterion_group!(benches, bench_inertial);
criterion_main!(benches);
