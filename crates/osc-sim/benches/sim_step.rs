//! Criterion benchmark of one simulator step with an operational-space controller in the loop.
//!
//! Group `sim_step`, ids `rk4/puma560`, `rk4/panda`, `semi_implicit_euler/puma560`,
//! `semi_implicit_euler/panda`: one iteration is one servo tick and one 1 ms plant step,
//!
//! 1. `Simulator::measure` (encoder readings);
//! 2. the controller: `update_joint_space_model` (FK, CRBA, LᵀDL, b + g, g) and
//!    `TaskDynamics::update` (J, J̇q̇, Λ⁻¹, Λ, J̄, μ, p) at the measured state, the pose PD
//!    F* = −k_p (p − p_d; δΦ) − k_v J q̇ (δΦ = log(R R_dᵀ)), F = Λ F* + μ + p (eq. 4.21),
//!    Γ = Jᵀ F (eq. 4.20) + Nᵀ Γ0 with the null-space damping Γ0 = −k_d q̇ (eq. 5.11);
//! 3. `Simulator::set_command` and `Simulator::step` (RK4: four ABA evaluations; semi-implicit
//!    Euler: one), with the models' saturation and joint stops on.
//!
//! Group `sim_step_plant` (same ids): the plant step alone (`set_command` + `step`), for
//! reference. Models: `puma560_akb.urdf` (flange), `panda.urdf` (7 dof, hand merged; flange).
//! The controller holds a goal 5 cm from the start, so the state stays bounded however long
//! criterion runs.
//!
//! Run: `cargo bench -p osc-sim --bench sim_step`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3, Vector3};
use osc_core::dynamics::update_joint_space_model;
use osc_core::kinematics::frame_pose;
use osc_core::operational::orientation_error::orientation_error;
use osc_core::operational::{Task, TaskDynamics, TaskSelection};
use osc_core::{Data, Model};
use osc_sim::progress::ProgressMode;
use osc_sim::sensors::SensorReadings;
use osc_sim::{Integrator, Servo, Simulator, SimulatorConfig};
use std::hint::black_box;

/// A minimal dynamic-decoupling controller of the full pose with null-space damping.
struct Decoupling {
    model: Model,
    data: Data,
    td: TaskDynamics,
    goal_position: Vector3<f64>,
    goal_orientation: Matrix3<f64>,
    f_star: [f64; 6],
    force: [f64; 6],
    gamma0: Vec<f64>,
}

impl Decoupling {
    fn new(model: &Model, frame: &str, q0: &[f64]) -> Self {
        let task = Task::new(model, frame, TaskSelection::Pose).unwrap();
        let mut data = model.create_data();
        let pose = frame_pose(model, &mut data, q0, task.frame).unwrap();
        Self {
            model: model.clone(),
            data,
            td: TaskDynamics::new(model, task).unwrap(),
            goal_position: pose.translation + Vector3::new(0.03, -0.02, 0.03),
            goal_orientation: pose.rotation,
            f_star: [0.0; 6],
            force: [0.0; 6],
            gamma0: vec![0.0; model.dof()],
        }
    }
}

impl Servo for Decoupling {
    fn torque(&mut self, r: &SensorReadings, tau: &mut [f64]) -> osc_sim::Result<()> {
        const KP: f64 = 200.0;
        const KV: f64 = 28.0;
        const KD_NULL: f64 = 2.0;
        let (q, qd) = (r.q.as_slice(), r.qd.as_slice());
        update_joint_space_model(&self.model, &mut self.data, q, qd)?;
        self.td.update(&self.model, &self.data)?;
        let pose = &self.data.frame_poses[self.td.task().frame.0];
        let dp = pose.translation - self.goal_position;
        let dphi = orientation_error(&pose.rotation, &self.goal_orientation)?;
        let j = self.td.jacobian();
        for row in 0..6 {
            let velocity: f64 = (0..qd.len()).map(|c| j[(row, c)] * qd[c]).sum();
            let error = if row < 3 { dp[row] } else { dphi[row - 3] };
            self.f_star[row] = -KP * error - KV * velocity;
        }
        self.td.decoupling_force(&self.f_star, &mut self.force)?;
        self.td.joint_torque(&self.force, tau)?;
        for (g, v) in self.gamma0.iter_mut().zip(qd) {
            *g = -KD_NULL * v;
        }
        self.td.add_null_space_torque(&self.gamma0, tau)?;
        Ok(())
    }
}

struct Rig {
    id: &'static str,
    model: Model,
    frame: &'static str,
    q0: Vec<f64>,
}

fn rigs() -> Vec<Rig> {
    let load = |file: &str| {
        Model::from_urdf_file(format!(
            "{}/../../models/{file}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap()
    };
    vec![
        Rig {
            id: "puma560",
            model: load("puma560_akb.urdf"),
            frame: "flange",
            q0: vec![0.3, -0.8, 0.6, 0.4, -0.5, 0.7],
        },
        Rig {
            id: "panda",
            model: load("panda.urdf"),
            frame: "flange",
            q0: vec![0.1, -0.3, 0.05, -2.2, 0.02, 2.0, 0.8],
        },
    ]
}

fn simulator(rig: &Rig, integrator: Integrator) -> Simulator {
    let config = SimulatorConfig {
        integrator,
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    };
    let mut sim = Simulator::new(rig.model.clone(), config).unwrap();
    sim.set_state(0.0, &rig.q0, &vec![0.0; rig.model.dof()])
        .unwrap();
    sim
}

fn bench_sim_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim_step");
    for integrator in Integrator::ALL {
        for rig in rigs() {
            let mut sim = simulator(&rig, integrator);
            let mut servo = Decoupling::new(&rig.model, rig.frame, &rig.q0);
            let mut tau = vec![0.0; rig.model.dof()];
            group.bench_function(BenchmarkId::new(integrator.name(), rig.id), |b| {
                b.iter(|| {
                    let readings = sim.measure();
                    servo.torque(readings, &mut tau).unwrap();
                    sim.set_command(&tau).unwrap();
                    sim.step().unwrap();
                    black_box(sim.state().q[0])
                })
            });
            assert!(sim.state().q.iter().all(|v| v.is_finite()));
        }
    }
    group.finish();

    let mut group = c.benchmark_group("sim_step_plant");
    for integrator in Integrator::ALL {
        for rig in rigs() {
            let mut sim = simulator(&rig, integrator);
            // Gravity compensation at q0 (held): the arm drifts slowly, stays bounded.
            let mut data = rig.model.create_data();
            let g = osc_core::dynamics::gravity_torques(&rig.model, &mut data, &rig.q0)
                .unwrap()
                .clone();
            group.bench_function(BenchmarkId::new(integrator.name(), rig.id), |b| {
                b.iter(|| {
                    sim.set_command(g.as_slice()).unwrap();
                    sim.step().unwrap();
                    black_box(sim.state().q[0])
                })
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_sim_step
}
criterion_main!(benches);
