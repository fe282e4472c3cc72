//! Criterion benchmarks of the per-cycle kinematics and dynamics algorithms of osc-core.
//!
//! Groups `fk`, `jacobian`, `rnea`, `crba`, `aba`, `gravity`, `jacobian_dot_qdot`, `crba_ltdl_solve`,
//! each with ids `puma560`, `panda` and `ur5`. Every iteration evaluates the algorithm at the
//! next of 1000 fixed random states (seeded, uniform within ±π, velocities and accelerations
//! within ±1), as in Pinocchio's timing protocol, so that branch prediction and caches see
//! varied inputs.
//!
//! Run: `cargo bench --bench kinematics_dynamics`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use osc::dynamics::{
    forward_dynamics, gravity_torques, inverse_dynamics, ltdl_factor, ltdl_solve, mass_matrix,
};
use osc::kinematics::{forward_kinematics, frame_jacobian, frame_jacobian_dot_qdot};
use osc::{FrameId, Model};
use std::hint::black_box;

const STATES: usize = 1000;

struct Bench {
    id: &'static str,
    model: Model,
    frame: FrameId,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    qdd: Vec<Vec<f64>>,
}

/// Small deterministic generator (SplitMix64), so the states are the same on every run.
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

fn load(id: &'static str, file: &str, frame: &str) -> Bench {
    let path = format!("{}/models/{file}", env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let frame = model.frame_id(frame).expect("frame");
    let n = model.dof();
    let mut rng = SplitMix(42);
    let mut states = |w: f64| -> Vec<Vec<f64>> {
        (0..STATES)
            .map(|_| (0..n).map(|_| rng.uniform(w)).collect())
            .collect()
    };
    let q = states(std::f64::consts::PI);
    let qd = states(1.0);
    let qdd = states(1.0);
    Bench {
        id,
        model,
        frame,
        q,
        qd,
        qdd,
    }
}

fn robots() -> Vec<Bench> {
    vec![
        load("puma560", "puma560_akb.urdf", "flange"),
        load("panda", "panda.urdf", "flange"),
        load("ur5", "ur5.urdf", "tool0"),
    ]
}

fn benches(c: &mut Criterion) {
    let robots = robots();
    macro_rules! group {
        ($name:literal, |$b:ident, $data:ident, $k:ident| $body:expr) => {{
            let mut group = c.benchmark_group($name);
            for $b in &robots {
                let mut $data = $b.model.create_data();
                let mut $k = 0usize;
                group.bench_function(BenchmarkId::from_parameter($b.id), |bencher| {
                    bencher.iter(|| {
                        $k = ($k + 1) % STATES;
                        black_box($body);
                    })
                });
            }
            group.finish();
        }};
    }
    group!("fk", |b, d, k| forward_kinematics(
        &b.model, &mut d, &b.q[k]
    )
    .is_ok());
    group!("jacobian", |b, d, k| frame_jacobian(
        &b.model, &mut d, &b.q[k], b.frame
    )
    .map(|j| j[(0, 0)])
    .ok());
    group!("jacobian_dot_qdot", |b, d, k| frame_jacobian_dot_qdot(
        &b.model, &mut d, &b.q[k], &b.qd[k], b.frame
    )
    .ok());
    group!("rnea", |b, d, k| inverse_dynamics(
        &b.model, &mut d, &b.q[k], &b.qd[k], &b.qdd[k]
    )
    .map(|t| t[0])
    .ok());
    group!("crba", |b, d, k| mass_matrix(&b.model, &mut d, &b.q[k])
        .map(|m| m[(0, 0)])
        .ok());
    group!("aba", |b, d, k| forward_dynamics(
        &b.model, &mut d, &b.q[k], &b.qd[k], &b.qdd[k]
    )
    .map(|a| a[0])
    .ok());
    group!("gravity", |b, d, k| gravity_torques(
        &b.model, &mut d, &b.q[k]
    )
    .map(|g| g[0])
    .ok());
    let mut rhs: Vec<f64> = Vec::new();
    group!("crba_ltdl_solve", |b, d, k| {
        rhs.clear();
        rhs.extend_from_slice(&b.qdd[k]);
        mass_matrix(&b.model, &mut d, &b.q[k]).ok();
        ltdl_factor(&b.model, &mut d).ok();
        ltdl_solve(&b.model, &d, &mut rhs).ok();
        rhs[0]
    });
}

criterion_group! {
    name = kinematics_dynamics;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(kinematics_dynamics);
