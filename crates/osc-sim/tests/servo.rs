//! The controller loop: zero-order hold, rate validation, the refresh hook, reference
//! sources, a settling PD, no allocation per tick.

mod support;

use std::cell::RefCell;
use std::rc::Rc;

use nalgebra::{Matrix3, Vector3};
use osc_core::controller::{ControlInput, Controller, ZeroTorque};
use osc_core::dynamics::gravity_torques;
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Data, Model};
use osc_sim::actuation::Actuation;
use osc_sim::progress::ProgressMode;
use osc_sim::{
    ControlLoop, Integrator, Recorder, ServoSchedule, SimError, Simulator, SimulatorConfig,
};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::{closure_loop, puma};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn sim_with(model: &Model, servo_period: f64, refresh_period: Option<f64>) -> Simulator {
    let config = SimulatorConfig {
        servo_period: Some(servo_period),
        refresh_period,
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    };
    let mut sim = Simulator::new(model.clone(), config).unwrap();
    sim.set_actuation(Actuation::ideal(model)).unwrap();
    sim
}

#[test]
fn torques_are_held_between_servo_ticks() {
    let model = puma();
    let mut sim = sim_with(&model, 5e-3, None);
    sim.set_state(0.0, &[0.1, -0.5, 0.4, 0.0, 0.3, 0.0], &[0.0; 6])
        .unwrap();
    // A servo whose output changes at every call: the k-th call commands k on every joint.
    let calls = Rc::new(RefCell::new(Vec::<f64>::new()));
    let log = calls.clone();
    let mut servo = closure_loop(&model, move |r, tau| {
        log.borrow_mut().push(r.time);
        let k = log.borrow().len() as f64;
        tau.fill(k);
        Ok(())
    });
    let mut rec = Recorder::new(6);
    let summary = sim.run(0.1, &mut servo, Some(&mut rec)).unwrap();
    assert_eq!(summary.steps, 100);
    assert_eq!(summary.servo_ticks, 20);
    assert_eq!(rec.len(), 101);
    let tau0 = rec.column("tau0").unwrap();
    let t = rec.column("t").unwrap();
    for s in 0..100 {
        // Row s: the torque applied over [s h, (s + 1) h) is the one computed at tick ⌊s/5⌋.
        assert_eq!(tau0[s], (s / 5 + 1) as f64, "row {s}");
        assert!((t[s] - s as f64 * 1e-3).abs() < 1e-15);
    }
    // The servo was called exactly at the tick times, with readings of those times.
    let times = calls.borrow();
    assert_eq!(times.len(), 20);
    for (k, &tk) in times.iter().enumerate() {
        assert!((tk - k as f64 * 5e-3).abs() < 1e-15, "tick {k} at {tk}");
    }
}

#[test]
fn servo_and_refresh_periods_must_be_multiples() {
    let h = 1e-3;
    assert!(ServoSchedule::new(h, 5e-3, None).is_ok());
    assert_eq!(ServoSchedule::new(h, 5e-3, None).unwrap().servo_steps(), 5);
    // 0.003 / 0.001 is 2.9999999999999996 in doubles: accepted as 3.
    assert_eq!(
        ServoSchedule::new(h, 0.003, Some(0.009))
            .unwrap()
            .refresh_ticks(),
        Some(3)
    );
    for (servo, refresh) in [
        (1.5e-3, None),
        (0.5e-3, None),
        (0.0, None),
        (-1e-3, None),
        (f64::NAN, None),
        (2e-3, Some(7e-3)),
        (2e-3, Some(1e-3)),
        (2e-3, Some(0.0)),
    ] {
        let r = ServoSchedule::new(h, servo, refresh);
        assert!(
            matches!(r, Err(SimError::InvalidParameter { .. })),
            "servo {servo}, refresh {refresh:?}: {r:?}"
        );
    }
    // Through the simulator's configuration and setter.
    let model = puma();
    let bad = SimulatorConfig {
        servo_period: Some(2.5e-3),
        ..SimulatorConfig::default()
    };
    assert!(Simulator::new(model.clone(), bad).is_err());
    let mut sim = sim_with(&model, 2e-3, None);
    assert!(sim.set_servo_rates(Some(3e-3), Some(4e-3)).is_err());
    assert_eq!(
        sim.schedule().servo_steps(),
        2,
        "a rejected change keeps the old rates"
    );
    assert!(sim.set_servo_rates(Some(3e-3), Some(12e-3)).is_ok());
    assert_eq!(sim.schedule().refresh_ticks(), Some(4));
    // A negative duration is an error too.
    let mut zero = ControlLoop::fixed(ZeroTorque, model.clone(), ());
    assert!(sim.run(-1.0, &mut zero, None).is_err());
    // A controller for another arm is an error, not a panic.
    let mut other = ControlLoop::fixed(ZeroTorque, support::panda(), ());
    assert!(matches!(
        sim.run(0.1, &mut other, None),
        Err(SimError::InvalidParameter {
            name: "controller",
            ..
        })
    ));
}

/// Records the order and times of refresh and torque calls.
#[derive(Default)]
struct TwoRateProbe {
    events: Vec<(char, f64)>,
    refreshed_at: f64,
    errors: [f64; 2],
    /// The refresh period the probe asks for.
    period: Option<f64>,
}

impl Controller for TwoRateProbe {
    type System = Model;
    type Reference = ();

    fn refresh(&mut self, _: &Model, _: &mut Data, r: &ControlInput<'_>) -> osc_core::Result<()> {
        self.events.push(('r', r.time));
        self.refreshed_at = r.time;
        Ok(())
    }

    fn torque(
        &mut self,
        _: &Model,
        _: &mut Data,
        r: &ControlInput<'_>,
        _: &(),
        tau: &mut [f64],
    ) -> osc_core::Result<()> {
        self.events.push(('t', r.time));
        tau.fill(0.0);
        // Age of the coefficients, as a task error.
        self.errors = [r.time - self.refreshed_at, r.time];
        Ok(())
    }

    fn refresh_period(&self) -> Option<f64> {
        self.period
    }

    fn task_error(&self) -> &[f64] {
        &self.errors
    }
}

#[test]
fn the_refresh_hook_runs_at_its_own_rate_before_the_servo() {
    let model = puma();
    let mut sim = sim_with(&model, 2e-3, Some(10e-3));
    let mut probe = ControlLoop::fixed(TwoRateProbe::default(), model.clone(), ());
    let mut rec = Recorder::new(6).with_task_errors(&["age", "time"]).unwrap();
    let summary = sim.run(0.1, &mut probe, Some(&mut rec)).unwrap();
    assert_eq!((summary.servo_ticks, summary.refreshes), (50, 10));
    let probe = probe.into_controller();
    let refreshes: Vec<f64> = probe
        .events
        .iter()
        .filter(|e| e.0 == 'r')
        .map(|e| e.1)
        .collect();
    assert_eq!(refreshes.len(), 10);
    for (k, &t) in refreshes.iter().enumerate() {
        assert!((t - k as f64 * 0.01).abs() < 1e-15);
    }
    // On a refresh tick the refresh comes first, at the same time as the torque call.
    for w in probe.events.windows(2) {
        if w[0].0 == 'r' {
            assert_eq!(w[1].0, 't');
            assert_eq!(w[0].1, w[1].1);
        }
    }
    // The task errors reached the recorder: the coefficient age cycles 0, 2, 4, 6, 8 ms.
    let age = rec.column("age").unwrap();
    for (s, a) in age.iter().take(100).enumerate() {
        let expected = ((s / 2) % 5) as f64 * 2e-3;
        assert!(
            (a - expected).abs() < 1e-12,
            "row {s}: age {a}, expected {expected}"
        );
    }
    assert!(rec.to_csv_string().starts_with("t,q0,"));
}

#[test]
fn without_a_schedule_the_controller_chooses_its_refresh_period() {
    // No refresh period in the simulator's schedule: the controller's own (10 ms) applies; a
    // period that is not a whole number of servo periods is an error.
    let model = puma();
    let mut sim = sim_with(&model, 2e-3, None);
    let probe = TwoRateProbe {
        period: Some(10e-3),
        ..TwoRateProbe::default()
    };
    let mut control = ControlLoop::fixed(probe, model.clone(), ());
    let summary = sim.run(0.1, &mut control, None).unwrap();
    assert_eq!((summary.servo_ticks, summary.refreshes), (50, 10));
    control.controller_mut().period = Some(3e-3);
    assert!(matches!(
        sim.run(0.1, &mut control, None),
        Err(SimError::InvalidParameter {
            name: "refresh_period",
            ..
        })
    ));
    // The schedule's period wins over the controller's.
    let mut sim = sim_with(&model, 2e-3, Some(20e-3));
    control.controller_mut().period = Some(10e-3);
    let summary = sim.run(0.1, &mut control, None).unwrap();
    assert_eq!(summary.refreshes, 5);
}

#[test]
fn a_reference_source_updates_the_reference_at_every_tick() {
    // The reference is a function of the reading's time, written in place before the torque.
    let model = puma();
    let mut sim = sim_with(&model, 5e-3, None);
    struct Echo;
    impl Controller for Echo {
        type System = Model;
        type Reference = [f64; 6];
        fn torque(
            &mut self,
            _: &Model,
            _: &mut Data,
            _: &ControlInput<'_>,
            reference: &[f64; 6],
            tau: &mut [f64],
        ) -> osc_core::Result<()> {
            tau.copy_from_slice(reference);
            Ok(())
        }
    }
    let source = |t: f64, r: &mut [f64; 6]| {
        r.fill(1000.0 * t);
        Ok(())
    };
    let mut control = ControlLoop::new(Echo, model.clone(), [0.0; 6], source);
    let mut rec = Recorder::new(6);
    sim.run(0.05, &mut control, Some(&mut rec)).unwrap();
    let tau = rec.column("tau3").unwrap();
    for (s, v) in tau.iter().take(50).enumerate() {
        assert_eq!(*v, ((s / 5) * 5) as f64, "row {s}");
    }
    assert_eq!(control.reference(), &[45.0; 6]);
}

#[test]
fn a_servo_tick_allocates_nothing() {
    // A run allocates its torque buffer and nothing per tick: a 1-tick and a 200-tick run of
    // the same controller allocate the same.
    let model = puma();
    let mut sim = sim_with(&model, 1e-3, None);
    sim.set_state(0.0, &[0.1, -0.5, 0.4, 0.0, 0.3, 0.0], &[0.0; 6])
        .unwrap();
    let mut control = ControlLoop::fixed(
        JointPd {
            goal: vec![0.0; 6],
            kp: vec![100.0; 6],
            kv: vec![20.0; 6],
        },
        model.clone(),
        (),
    );
    let short = allocations_after_warm_up(|| {
        sim.run(1e-3, &mut control, None).unwrap();
    });
    let long = allocations_after_warm_up(|| {
        sim.run(0.2, &mut control, None).unwrap();
    });
    assert_eq!(
        short, long,
        "allocations per run: {short} (1 tick), {long} (200 ticks)"
    );
}

/// The allocations of a 1-tick and of a 100-tick run of `control` on `sim` (after warm-up).
fn run_allocations<C, S>(sim: &mut Simulator, control: &mut ControlLoop<C, S>) -> (u64, u64)
where
    C: Controller<System = Model>,
    S: osc_sim::ReferenceSource<C::Reference>,
{
    let short = allocations_after_warm_up(|| {
        sim.run(1e-3, control, None).unwrap();
    });
    let long = allocations_after_warm_up(|| {
        sim.run(0.1, control, None).unwrap();
    });
    (short as u64, long as u64)
}

#[test]
fn every_built_in_controller_in_the_loop_allocates_nothing_per_tick() {
    // The whole servo tick — measure, the controller's torque, set_command, step — for the
    // joint-space and operational-space controllers and every integrator: a 100-tick run
    // allocates what a 1-tick run does (the run's own buffers), i.e. nothing per tick.
    use osc_core::control::{ComputedTorque, JointPid, JointReference};
    use osc_core::operational::controllers::{
        DynamicDecoupling, GoalPositionController, PassiveController, ServoGains, TaskCommand,
        TrajectoryTracking, TwoRateController,
    };
    use osc_core::operational::reference::{PoseReference, PoseSetPoint};
    use osc_core::operational::{Task, TaskSelection};
    let model = puma();
    let q0 = [0.1, -0.5, 0.4, 0.2, 0.3, 0.1];
    let task = Task::new(&model, "flange", TaskSelection::Pose).unwrap();
    let g = ServoGains::new(100.0, 20.0).unwrap();
    let decoupling = DynamicDecoupling::new(&model, task).unwrap();
    let mut data = model.create_data();
    let pose = osc_core::kinematics::frame_pose(&model, &mut data, &q0, task.frame).unwrap();
    let set_point = PoseSetPoint::new(pose.translation, pose.rotation).unwrap();
    let held = PoseReference::stationary(pose.translation, pose.rotation).unwrap();
    let joint = JointReference::set_point(&[0.0; 6]).unwrap();
    for integrator in Integrator::ALL {
        let mut sim = Simulator::new(
            model.clone(),
            SimulatorConfig {
                progress: ProgressMode::Off,
                ..SimulatorConfig::with_integrator(integrator)
            },
        )
        .unwrap();
        sim.set_state(0.0, &q0, &[0.0; 6]).unwrap();
        let mut counts = Vec::new();
        let m = model.clone();
        counts.push((
            "zero torque",
            run_allocations(&mut sim, &mut ControlLoop::fixed(ZeroTorque, m.clone(), ())),
        ));
        let pid = JointPid::new(&[50.0; 6], &[1.0; 6], &[10.0; 6])
            .unwrap()
            .with_sample_period(1e-3)
            .unwrap();
        counts.push((
            "PID",
            run_allocations(
                &mut sim,
                &mut ControlLoop::fixed(pid, m.clone(), joint.clone()),
            ),
        ));
        let ct = ComputedTorque::new(&model, &[50.0; 6], &[10.0; 6]).unwrap();
        counts.push((
            "computed torque",
            run_allocations(
                &mut sim,
                &mut ControlLoop::fixed(ct, m.clone(), joint.clone()),
            ),
        ));
        let command = TaskCommand::new(&[0.1; 6]).unwrap();
        counts.push((
            "decoupling",
            run_allocations(
                &mut sim,
                &mut ControlLoop::fixed(decoupling.clone(), m.clone(), command),
            ),
        ));
        let passive = PassiveController::new(&model, task, g, g).unwrap();
        counts.push((
            "passive",
            run_allocations(
                &mut sim,
                &mut ControlLoop::fixed(passive, m.clone(), set_point),
            ),
        ));
        let goal = GoalPositionController::new(decoupling.clone(), g, 0.5, g, 1.0).unwrap();
        counts.push((
            "goal position",
            run_allocations(
                &mut sim,
                &mut ControlLoop::fixed(goal, m.clone(), set_point),
            ),
        ));
        let tracking = TrajectoryTracking::new(decoupling.clone(), g, g);
        counts.push((
            "trajectory tracking",
            run_allocations(&mut sim, &mut ControlLoop::fixed(tracking, m.clone(), held)),
        ));
        // The two-rate controller with its low-rate refresh every 5 servo ticks.
        let mut sim_two_rate = Simulator::new(
            model.clone(),
            SimulatorConfig {
                servo_period: Some(1e-3),
                refresh_period: Some(5e-3),
                progress: ProgressMode::Off,
                ..SimulatorConfig::with_integrator(integrator)
            },
        )
        .unwrap();
        sim_two_rate.set_state(0.0, &q0, &[0.0; 6]).unwrap();
        let two_rate = TwoRateController::new(&model, decoupling.clone(), g, g).unwrap();
        counts.push((
            "two-rate",
            run_allocations(
                &mut sim_two_rate,
                &mut ControlLoop::fixed(two_rate, m.clone(), held),
            ),
        ));
        for (name, (short, long)) in counts {
            assert_eq!(
                short, long,
                "{integrator:?}, {name}: {short} allocations in a 1-tick run, {long} in 100 ticks"
            );
        }
    }
}

/// Joint PD with gravity compensation, Γ = g(q) + K_p (q_d − q) − K_v q̇, on the measured state.
struct JointPd {
    goal: Vec<f64>,
    kp: Vec<f64>,
    kv: Vec<f64>,
}

impl Controller for JointPd {
    type System = Model;
    type Reference = ();

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        r: &ControlInput<'_>,
        _: &(),
        tau: &mut [f64],
    ) -> osc_core::Result<()> {
        let g = gravity_torques(model, data, r.q)?;
        for i in 0..tau.len() {
            tau[i] = g[i] + self.kp[i] * (self.goal[i] - r.q[i]) - self.kv[i] * r.qd[i];
        }
        Ok(())
    }
}

#[test]
fn a_joint_pd_servo_settles_the_puma() {
    // Gains ω = 20 rad/s, ζ = 1 on the diagonal of A (rough inertias), servo at 500 Hz. With
    // exact gravity compensation the equilibrium q = q_d is globally asymptotically stable
    // (Takegaki–Arimoto); 3 s is about 60 / ω.
    let model = puma();
    let inertia = [3.0, 5.0, 1.2, 0.25, 0.2, 0.2];
    let w = 20.0;
    let goal = vec![0.5, -0.9, 0.8, -0.3, 0.6, 1.0];
    let pd = JointPd {
        goal: goal.clone(),
        kp: inertia.iter().map(|m| m * w * w).collect(),
        kv: inertia.iter().map(|m| 2.0 * m * w).collect(),
    };
    let mut servo = ControlLoop::fixed(pd, model.clone(), ());
    let mut sim = sim_with(&model, 2e-3, None);
    sim.set_state(0.0, &[0.0, -0.5, 0.3, 0.0, 0.2, 0.0], &[0.0; 6])
        .unwrap();
    sim.run(3.0, &mut servo, None).unwrap();
    let err = sim
        .state()
        .q
        .iter()
        .zip(&goal)
        .map(|(q, g)| (q - g).abs())
        .fold(0.0, f64::max);
    println!(
        "PD: max |q − q_d| after 3 s = {err:.2e} rad, |q̇| = {:.2e}",
        sim.state().qd.norm()
    );
    assert!(err < 1e-6, "not settled: {err}");
    assert!(sim.state().qd.norm() < 1e-5);
}

#[test]
fn a_pd_rotor_follows_the_closed_form_critically_damped_response() {
    // I θ̈ = k_p (θ_d − θ) − k_v θ̇ with k_v = 2√(k_p I): θ(t) = θ_d (1 − (1 + ω t) e^(−ω t)).
    // The zero-order hold over the 1 ms servo period delays the torque by h/2 on average, an
    // O(ω h) effect on the response of about θ̇_max h/2 = ω θ_d e⁻¹ h/2 = 1.5e-3 θ_d (measured:
    // RK4 1.5e-3, semi-implicit Euler 2.5e-3); the tolerance is 5e-3 θ_d.
    let inertia = 0.5;
    let body = SpatialInertia::from_com(
        1.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.3, 0.3, inertia)),
    )
    .unwrap();
    let mut b = ModelBuilder::new("rotor");
    b.add_joint(
        "z",
        JointKind::Revolute,
        None,
        Transform::identity(),
        Vector3::z(),
        body,
    )
    .unwrap();
    let model = b.build().unwrap();
    let (w, goal) = (8.0, 1.0);
    let (kp, kv) = (inertia * w * w, 2.0 * inertia * w);
    for integrator in [Integrator::Rk4, Integrator::SemiImplicitEuler] {
        let mut sim = sim_with(&model, 1e-3, None);
        sim.set_integrator(integrator);
        let mut servo = closure_loop(&model, |r, tau| {
            tau[0] = kp * (goal - r.q[0]) - kv * r.qd[0];
            Ok(())
        });
        let mut rec = Recorder::new(1);
        sim.run(1.5, &mut servo, Some(&mut rec)).unwrap();
        let (t, q) = (rec.column("t").unwrap(), rec.column("q0").unwrap());
        let worst = t
            .iter()
            .zip(&q)
            .map(|(&t, &q)| (q - goal * (1.0 - (1.0 + w * t) * (-w * t).exp())).abs())
            .fold(0.0, f64::max);
        println!("{integrator:?}: PD rotor, max deviation from the closed form {worst:.2e} rad");
        assert!(worst < 5e-3 * goal, "{integrator:?}: {worst}");
    }
}

#[test]
fn the_recorder_writes_a_csv_that_reads_back_bit_for_bit() {
    let model = puma();
    let flange = model.frame_id("flange").unwrap();
    let mut sim = sim_with(&model, 1e-3, None);
    sim.set_state(
        0.0,
        &[0.3, -0.8, 0.6, 0.4, -0.5, 0.7],
        &[0.8, -0.6, 1.0, 1.5, -1.2, 2.0],
    )
    .unwrap();
    let mut rec = Recorder::new(6)
        .with_frame(flange)
        .unwrap()
        .with_task_errors(&["ex", "ey"])
        .unwrap()
        .with_contact_force()
        .unwrap()
        .with_decimation(10)
        .unwrap();
    rec.set_task_error(&[0.25, -1.0 / 3.0]).unwrap();
    assert!(rec.set_task_error(&[1.0]).is_err());
    let mut zero = ControlLoop::fixed(ZeroTorque, model.clone(), ());
    sim.run(0.2, &mut zero, Some(&mut rec)).unwrap();
    assert_eq!(rec.len(), 21);
    let header: Vec<String> = ["t"]
        .into_iter()
        .map(String::from)
        .chain((0..6).map(|i| format!("q{i}")))
        .chain((0..6).map(|i| format!("qd{i}")))
        .chain((0..6).map(|i| format!("tau{i}")))
        .chain(["x", "y", "z", "ex", "ey", "fc_x", "fc_y", "fc_z"].map(String::from))
        .collect();
    assert_eq!(rec.columns(), header.as_slice());
    // The x column is the flange position, recomputed here by forward kinematics.
    let last = rec.row(20).unwrap();
    let mut data = model.create_data();
    let p = osc_core::kinematics::frame_pose(&model, &mut data, &last[1..7], flange).unwrap();
    assert_eq!(&last[19..22], p.translation.as_slice());
    assert_eq!(last[22], 0.25);
    let path = std::env::temp_dir().join(format!("osc_sim_recorder_{}.csv", std::process::id()));
    rec.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(text, rec.to_csv_string());
    for (k, line) in text.lines().skip(1).enumerate() {
        let parsed: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        let row = rec.row(k).unwrap();
        assert!(
            parsed
                .iter()
                .zip(row)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
    assert!(rec.write_csv("/nonexistent-dir/x.csv").is_err());
}
