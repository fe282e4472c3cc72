//! Determinism (bit-for-bit repeatable runs, seeds that matter) and allocation-free stepping.

mod support;

use nalgebra::Vector3;
use osc_core::controller::{ControlInput, Controller};
use osc_core::dynamics::gravity_torques;
use osc_core::{Data, Model};
use osc_sim::contact::{ContactParameters, Plane, PlaneContact};
use osc_sim::progress::ProgressMode;
use osc_sim::sensors::{EncoderModel, ForceTorqueParameters, ForceTorqueSensor};
use osc_sim::{ControlLoop, Integrator, Recorder, Simulator, SimulatorConfig};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::panda;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const Q0: [f64; 7] = [0.1, -0.3, 0.05, -2.2, 0.02, 2.0, 0.8];

/// Joint PD with gravity compensation on the (noisy) readings, pushing the tool down into the
/// plane a little (goal 3 cm below the start in joint 2).
struct Pd;

impl Controller for Pd {
    type System = Model;
    type Reference = [f64; 7];

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        r: &ControlInput<'_>,
        goal: &[f64; 7],
        tau: &mut [f64],
    ) -> osc_core::Result<()> {
        let g = gravity_torques(model, data, r.q)?;
        for i in 0..7 {
            tau[i] = g[i] + 100.0 * (goal[i] - r.q[i]) - 10.0 * r.qd[i];
        }
        if let Some(ft) = r.wrench() {
            tau[0] += 1e-3 * ft.wrench.linear.z;
        }
        Ok(())
    }
}

/// A Panda with every feature on: friction (none in the URDF, so add some), stops, saturation,
/// contact with a plane just under the tool, a noisy F/T sensor and noisy, quantised encoders.
fn rig(integrator: Integrator, seed: u64) -> Simulator {
    let model = panda();
    let config = SimulatorConfig {
        integrator,
        servo_period: Some(2e-3),
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    };
    let mut sim = Simulator::new(model.clone(), config).unwrap();
    let mut actuation = osc_sim::actuation::Actuation::from_model(&model);
    actuation.friction.viscous = vec![0.5; 7];
    actuation.friction.coulomb = vec![0.3; 7];
    sim.set_actuation(actuation).unwrap();
    let mut data = model.create_data();
    let tcp = model.frame_id("hand_tcp").unwrap();
    let p = osc_core::kinematics::frame_pose(&model, &mut data, &Q0, tcp)
        .unwrap()
        .translation;
    let plane = Plane::new(
        p - Vector3::new(0.0, 0.0, 0.01),
        Vector3::new(0.1, 0.0, 1.0),
    )
    .unwrap();
    sim.set_contact(Some(
        PlaneContact::new(&model, "hand_tcp", plane, ContactParameters::default()).unwrap(),
    ))
    .unwrap();
    sim.set_force_torque_sensor(Some(
        ForceTorqueSensor::new(
            &model,
            "flange",
            ForceTorqueParameters {
                force_noise: 0.5,
                moment_noise: 0.05,
                seed: seed ^ 0xF7,
                ..ForceTorqueParameters::default()
            },
        )
        .unwrap(),
    ))
    .unwrap();
    sim.set_encoders(EncoderModel {
        resolution: 1e-5,
        position_noise: 1e-4,
        velocity_noise: 1e-3,
        seed,
    })
    .unwrap();
    sim.set_state(0.0, &Q0, &[0.0; 7]).unwrap();
    sim
}

fn trajectory(integrator: Integrator, seed: u64) -> (String, Vec<u64>) {
    let mut sim = rig(integrator, seed);
    let model = sim.model().clone();
    let mut goal = Q0;
    goal[1] += 0.05;
    let mut servo = ControlLoop::fixed(Pd, model.clone(), goal);
    let mut rec = Recorder::new(7)
        .with_frame(model.frame_id("hand_tcp").unwrap())
        .unwrap()
        .with_contact_force()
        .unwrap();
    sim.run(1.0, &mut servo, Some(&mut rec)).unwrap();
    let bits = sim
        .state()
        .q
        .iter()
        .chain(sim.state().qd.iter())
        .map(|v| v.to_bits())
        .collect();
    (rec.to_csv_string(), bits)
}

#[test]
fn identical_runs_are_identical_bit_for_bit_and_seeds_matter() {
    for integrator in Integrator::ALL {
        let (csv_a, bits_a) = trajectory(integrator, 7);
        let (csv_b, bits_b) = trajectory(integrator, 7);
        let (csv_c, bits_c) = trajectory(integrator, 8);
        // The CSV holds every recorded double in round-trip form: equal text = equal bits.
        assert_eq!(csv_a.lines().count(), 1002);
        assert!(
            csv_a == csv_b,
            "{integrator:?}: two runs with the same seed differ"
        );
        assert_eq!(bits_a, bits_b);
        assert!(
            csv_a != csv_c,
            "{integrator:?}: another seed gave the same trajectory"
        );
        assert_ne!(bits_a, bits_c);
        // The rig really was in contact (so the contact and sensor paths were exercised).
        let fz_column = csv_a
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == "fc_z")
            .unwrap();
        let pressed = csv_a
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(fz_column).unwrap().parse::<f64>().unwrap() < -1.0)
            .count();
        assert!(
            pressed > 100,
            "{integrator:?}: only {pressed} rows in contact"
        );
    }
}

#[test]
fn a_step_with_everything_on_allocates_nothing() {
    for integrator in Integrator::ALL {
        let mut sim = rig(integrator, 3);
        let torque = [1.0, -2.0, 0.5, 3.0, -0.2, 0.1, 0.05];
        let count = allocations_after_warm_up(|| {
            let r = sim.measure();
            std::hint::black_box(r.q[0]);
            sim.set_command(&torque).unwrap();
            sim.step().unwrap();
            std::hint::black_box(sim.contact_state().force);
        });
        assert_eq!(count, 0, "{integrator:?}: {count} allocations per step");
        // A plain arm (no contact, no sensor) too.
        let model = panda();
        let mut plain =
            Simulator::new(model, SimulatorConfig::with_integrator(integrator)).unwrap();
        plain.set_state(0.0, &Q0, &[0.0; 7]).unwrap();
        let count = allocations_after_warm_up(|| plain.step().unwrap());
        assert_eq!(count, 0);
    }
}
