//! Contact with a plane, the force/torque sensor and the encoders, against closed forms and
//! static equilibria.

mod support;

use nalgebra::{DVector, Matrix3, Vector3};
use osc_core::controller::{ControlInput, Controller};
use osc_core::dynamics::gravity_torques;
use osc_core::kinematics::{frame_jacobian, frame_pose};
use osc_core::model::{JointKind, JointLimits, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Data, Model};
use osc_sim::actuation::Actuation;
use osc_sim::contact::{ContactParameters, ContactState, Plane, PlaneContact};
use osc_sim::sensors::{EncoderModel, Encoders, ForceTorqueParameters, ForceTorqueSensor};
use osc_sim::{ControlLoop, Integrator, Simulator, SimulatorConfig};
use support::panda;

fn config() -> SimulatorConfig {
    support::config(Integrator::Rk4)
}

/// A pendulum about +y (rod along body x, COM at `lc`, tool frame "tip" at `length`). Gravity
/// torque +m g lc cos q about +y (towards q = π/2, hanging).
fn pendulum(mass: f64, lc: f64, length: f64) -> Model {
    support::pendulum(support::Pendulum {
        mass,
        com: lc,
        transverse_inertia: 0.05,
        limits: JointLimits::default(),
        tip: Some(length),
    })
}

#[test]
fn a_tool_resting_on_the_plane_carries_the_closed_form_weight() {
    // Tip at L = 0.8 m resting on the plane z = −0.2: gravity torque m g lc cos q is balanced
    // by the normal force N at the tip, lever L cos q, so N = m g lc / L for any resting angle.
    let (m, lc, length, g) = (3.0, 0.35, 0.8, 9.81);
    let model = pendulum(m, lc, length);
    let mut sim = Simulator::new(model.clone(), config()).unwrap();
    sim.set_actuation(Actuation::ideal(&model)).unwrap();
    let plane = Plane::horizontal(-0.2).unwrap();
    let contact = PlaneContact::new(&model, "tip", plane, ContactParameters::default()).unwrap();
    sim.set_contact(Some(contact)).unwrap();
    sim.set_state(0.0, &[0.0], &[0.0]).unwrap();
    sim.step_n(4000).unwrap();
    let c = *sim.contact_state();
    let expected = m * g * lc / length;
    println!(
        "resting pendulum: F_contact = {:?} N, closed form (0, 0, −{expected:.6}); q = {:.5}, q̇ = {:.1e}",
        c.force.as_slice(),
        sim.state().q[0],
        sim.state().qd[0]
    );
    assert!(c.active);
    assert!(
        (c.force.z + expected).abs() < 1e-6 * expected,
        "{}",
        c.force.z
    );
    assert!(c.force.x.abs() < 1e-6 && c.force.y.abs() < 1e-9);
    // Static penetration N / k_n.
    assert!((c.penetration - expected / 1e4).abs() < 1e-9);
}

/// A pressing servo for the Panda: Γ = g(q) + J_vᵀ F_push − K_d q̇ (J_v of `hand_tcp`).
struct Press {
    tcp: osc_core::FrameId,
    push: Vector3<f64>,
    last: DVector<f64>,
}

impl Controller for Press {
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
        let g = gravity_torques(model, data, r.q)?.clone();
        let j = frame_jacobian(model, data, r.q, self.tcp)?;
        for i in 0..tau.len() {
            let jv = j.fixed_view::<3, 1>(0, i);
            tau[i] = g[i] + jv.dot(&self.push) - 2.0 * r.qd[i];
        }
        self.last.copy_from_slice(tau);
        Ok(())
    }
}

#[test]
fn a_pressed_tool_balances_the_applied_force_and_the_sensor_reads_it() {
    let model = panda();
    let q0 = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    let mut data = model.create_data();
    let tcp = model.frame_id("hand_tcp").unwrap();
    let flange = model.frame_id("flange").unwrap();
    let p0 = frame_pose(&model, &mut data, &q0, tcp).unwrap().translation;
    let plane = Plane::new(p0 - Vector3::new(0.0, 0.0, 0.005), Vector3::z()).unwrap();
    let mut sim = Simulator::new(model.clone(), config()).unwrap();
    sim.set_actuation(Actuation::ideal(&model)).unwrap();
    sim.set_contact(Some(
        PlaneContact::new(&model, "hand_tcp", plane, ContactParameters::default()).unwrap(),
    ))
    .unwrap();
    sim.set_force_torque_sensor(Some(
        ForceTorqueSensor::new(&model, "flange", ForceTorqueParameters::default()).unwrap(),
    ))
    .unwrap();
    sim.set_state(0.0, &q0, &[0.0; 7]).unwrap();
    let push = Vector3::new(0.0, 0.0, -20.0);
    let press = Press {
        tcp,
        push,
        last: DVector::zeros(7),
    };
    let mut servo = ControlLoop::fixed(press, model.clone(), ());
    sim.run(4.0, &mut servo, None).unwrap();
    let c = *sim.contact_state();
    let q = sim.state().q.clone();
    // Static equilibrium of eq. 4.49 in joint space: Γ − g(q) = J_vᵀ F_contact.
    let g = gravity_torques(&model, &mut data, q.as_slice())
        .unwrap()
        .clone();
    let j = frame_jacobian(&model, &mut data, q.as_slice(), tcp)
        .unwrap()
        .clone();
    let tau = sim.applied_torque().to_vec();
    let mut residual = 0.0f64;
    for i in 0..7 {
        let jtf = j.fixed_view::<3, 1>(0, i).dot(&c.force);
        residual = residual.max((tau[i] - g[i] - jtf).abs());
    }
    let force_error = (c.force - push).norm();
    println!(
        "pressed Panda: F_contact = {:?} N (applied {:?}), |ΔF| = {force_error:.2e} N, max |Γ − g − J_vᵀF| = {residual:.2e} N·m, |q̇| = {:.1e}",
        c.force.as_slice(),
        push.as_slice(),
        sim.state().qd.norm()
    );
    assert!(c.active);
    assert!(residual < 1e-4, "joint-space balance residual {residual}");
    assert!(force_error < 1e-4, "contact force error {force_error}");

    // The force/torque sensor at the flange: at steady state its reading is the contact force,
    // with the moment (p_c − p_s) × F_contact about the sensor origin, in the sensor axes.
    let ft = sim.measure().force_torque.unwrap();
    let sensor_pose = frame_pose(&model, &mut data, q.as_slice(), flange).unwrap();
    let rt = sensor_pose.rotation.transpose();
    let expected_force = rt * c.force;
    let expected_moment = rt * (c.point - sensor_pose.translation).cross(&c.force);
    let lever = (c.point - sensor_pose.translation).norm();
    println!(
        "F/T at flange: force {:?}, moment {:?} (lever {lever:.3} m)",
        ft.wrench.linear.as_slice(),
        ft.wrench.angular.as_slice()
    );
    assert!(
        lever > 0.05,
        "the sensor must be away from the contact point for the moment test"
    );
    assert!((ft.wrench.linear - expected_force).norm() < 1e-6);
    assert!((ft.wrench.angular - expected_moment).norm() < 1e-6);
    assert!((ft.wrench_base.linear - c.force).norm() < 1e-6);
    assert!(
        expected_moment.norm() > 0.1,
        "a non-trivial moment: {}",
        expected_moment.norm()
    );
}

/// A Cartesian 2-dof robot: prismatic z (carriage, 0.5 kg), then prismatic x (slider, 1 kg),
/// the tool at the slider origin. Constant mass matrix, so sliding has a closed form.
fn cartesian(m_carriage: f64, m_slider: f64) -> Model {
    let point =
        |m: f64| SpatialInertia::from_com(m, Vector3::zeros(), Matrix3::identity() * 1e-3).unwrap();
    let mut b = ModelBuilder::new("xz");
    let z = b
        .add_joint(
            "z",
            JointKind::Prismatic,
            None,
            Transform::identity(),
            Vector3::z(),
            point(m_carriage),
        )
        .unwrap();
    let x = b
        .add_joint(
            "x",
            JointKind::Prismatic,
            Some(z),
            Transform::identity(),
            Vector3::x(),
            point(m_slider),
        )
        .unwrap();
    b.add_frame("tool", Some(x), Transform::identity()).unwrap();
    b.build().unwrap()
}

#[test]
fn friction_opposes_sliding_and_decelerates_at_mu_g() {
    // Resting on z = 0 with its weight (m_c + m_s) g, sliding along x at 1 m/s: friction
    // μ (m_c + m_s) g opposes the motion, so ẍ = −μ (m_c + m_s) g / m_s while ẋ ≫ v_s.
    let (mc, ms, g) = (0.5, 1.0, 9.81);
    let model = cartesian(mc, ms);
    let params = ContactParameters::default();
    let mu = params.friction_coefficient;
    let mut sim = Simulator::new(model.clone(), config()).unwrap();
    sim.set_actuation(Actuation::ideal(&model)).unwrap();
    let plane = Plane::horizontal(0.0).unwrap();
    sim.set_contact(Some(
        PlaneContact::new(&model, "tool", plane, params).unwrap(),
    ))
    .unwrap();
    let weight = (mc + ms) * g;
    let z_rest = -weight / params.stiffness;
    sim.set_state(0.0, &[z_rest, 0.0], &[0.0, 1.0]).unwrap();
    let c0 = *sim.contact_state();
    // The tool drags the plane along +x (F_contact is the force on the environment): the force
    // on the tool, −F_contact, opposes the velocity.
    assert!(c0.force.x > 0.0 && (-c0.force).dot(&c0.velocity) < 0.0);
    assert!((c0.normal_force - weight).abs() < 1e-9);
    let expected_tangential = mu * weight * (1.0 / params.slip_velocity).tanh();
    assert!((c0.force.x - expected_tangential).abs() < 1e-9);
    sim.step_n(100).unwrap();
    let expected_v = 1.0 - mu * weight / ms * sim.time();
    let v = sim.state().qd[1];
    println!("sliding: ẋ(0.1 s) = {v:.9} m/s, closed form {expected_v:.9}");
    assert!((v - expected_v).abs() < 1e-6, "{v} vs {expected_v}");
    // The slider stops and stays stopped (the regularised friction does not push it back).
    sim.step_n(1000).unwrap();
    assert!(sim.state().qd[1].abs() < 1e-3 * params.slip_velocity);
    assert!(sim.state().qd[1] >= -1e-12);
}

#[test]
fn no_force_out_of_contact_and_no_pulling_when_leaving() {
    let model = cartesian(0.5, 1.0);
    let params = ContactParameters::default();
    let contact =
        PlaneContact::new(&model, "tool", Plane::horizontal(0.0).unwrap(), params).unwrap();
    let mut data = model.create_data();
    let mut tau = [0.0; 2];
    // Above the plane: nothing.
    let s = contact
        .evaluate(
            &model,
            &mut data,
            &[0.01, 0.0],
            &[-1.0, 0.3],
            Some(&mut tau),
        )
        .unwrap();
    assert!(!s.active && s.force == Vector3::zeros() && tau == [0.0, 0.0]);
    // 1 mm inside but leaving at 1 m/s: k δ − d v_n = 10 − 100 < 0, clamped to no force.
    let s = contact
        .evaluate(
            &model,
            &mut data,
            &[-0.001, 0.0],
            &[1.0, 0.0],
            Some(&mut tau),
        )
        .unwrap();
    assert!(s.active && s.normal_force == 0.0 && s.force == Vector3::zeros());
    // 1 mm inside, at rest: 10 N up on the tool = joint z torque +10 N; F_contact = −10 z.
    let s = contact
        .evaluate(
            &model,
            &mut data,
            &[-0.001, 0.0],
            &[0.0, 0.0],
            Some(&mut tau),
        )
        .unwrap();
    assert!((s.force.z + 10.0).abs() < 1e-12 && (tau[0] - 10.0).abs() < 1e-12 && tau[1] == 0.0);
    // A tilted plane through the origin with normal (1, 0, 1)/√2: penetration along the normal.
    let tilted = Plane::new(Vector3::zeros(), Vector3::new(1.0, 0.0, 1.0)).unwrap();
    let c = PlaneContact::new(&model, "tool", tilted, params).unwrap();
    let s = c
        .evaluate(&model, &mut data, &[-0.001, -0.001], &[0.0, 0.0], None)
        .unwrap();
    assert!((s.penetration - 0.002 / 2f64.sqrt()).abs() < 1e-15);
    let n = Vector3::new(1.0, 0.0, 1.0) / 2f64.sqrt();
    assert!((s.force + n * (params.stiffness * s.penetration)).norm() < 1e-9);
}

#[test]
fn force_torque_sensor_lags_with_the_time_constant_ds_over_ks() {
    // A step input W from a contact that appears at t = 0: f_s(t) = W (1 − e^(−t/τ_s)).
    let model = panda();
    let params = ForceTorqueParameters {
        stiffness: 2.0e4,
        damping: 100.0,
        ..ForceTorqueParameters::default()
    };
    let tau = 100.0 / 2.0e4;
    let mut sensor = ForceTorqueSensor::new(&model, "flange", params).unwrap();
    assert!((sensor.time_constant() - tau).abs() < 1e-18);
    let mut data = model.create_data();
    let q = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    let pose = frame_pose(&model, &mut data, &q, model.frame_id("flange").unwrap()).unwrap();
    let contact = ContactState {
        active: true,
        point: pose.translation,
        force: Vector3::new(1.0, -2.0, -15.0),
        ..ContactState::default()
    };
    let w = sensor
        .update_input(&model, &mut data, &q, &contact)
        .unwrap();
    assert!((pose.rotation * w.linear - contact.force).norm() < 1e-12);
    assert!(
        w.angular.norm() < 1e-12,
        "contact at the sensor origin: no moment"
    );
    let h = 1e-3;
    for k in 1..=20 {
        sensor.advance(h);
        let expected = w.linear * (1.0 - (-(k as f64) * h / tau).exp());
        assert!((sensor.filtered().linear - expected).norm() < 1e-12);
    }
    let reading = sensor.read();
    let rate = reading
        .wrench_rate
        .expect("a sensor with a lag reports its rate");
    assert!((rate.linear - (w.linear - reading.wrench.linear) / tau).norm() < 1e-9);
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn encoder_quantisation_error_is_uniform_on_half_a_step() {
    let r = 2.0 * std::f64::consts::PI / 4096.0;
    let mut enc = Encoders::new(EncoderModel {
        resolution: r,
        ..EncoderModel::default()
    })
    .unwrap();
    let n = 20_000;
    let mut errors = Vec::with_capacity(n);
    let (mut qm, mut vm) = ([0.0], [0.0]);
    for k in 0..n {
        // An irrational stride sweeps the phase within a step uniformly.
        let q = -1.0 + k as f64 * 1e-4 * std::f64::consts::SQRT_2;
        enc.measure(&[q], &[0.7], &mut qm, &mut vm);
        assert!(
            ((qm[0] / r).round() * r - qm[0]).abs() < 1e-15,
            "on the grid"
        );
        assert_eq!(vm[0], 0.7);
        errors.push(qm[0] - q);
    }
    let (mean, std) = mean_std(&errors);
    let max = errors.iter().fold(0.0f64, |a, e| a.max(e.abs()));
    println!(
        "quantisation: mean {:.2e} r, σ {:.5} r (uniform: 1/√12 = {:.5}), max {:.4} r",
        mean / r,
        std / r,
        1.0 / 12f64.sqrt(),
        max / r
    );
    assert!(max <= 0.5 * r * (1.0 + 1e-12));
    assert!(mean.abs() < 0.01 * r);
    assert!((std / r - 1.0 / 12f64.sqrt()).abs() < 0.01);
}

#[test]
fn encoder_noise_has_the_requested_mean_and_deviation() {
    let (sq, sv) = (1e-3, 2e-2);
    let mut enc = Encoders::new(EncoderModel {
        position_noise: sq,
        velocity_noise: sv,
        seed: 42,
        ..EncoderModel::default()
    })
    .unwrap();
    let n = 100_000;
    let (q, qd) = ([0.4, -1.2], [0.0, 3.0]);
    let (mut qm, mut vm) = ([0.0; 2], [0.0; 2]);
    let mut eq = Vec::with_capacity(2 * n);
    let mut ev = Vec::with_capacity(2 * n);
    for _ in 0..n {
        enc.measure(&q, &qd, &mut qm, &mut vm);
        for i in 0..2 {
            eq.push(qm[i] - q[i]);
            ev.push(vm[i] - qd[i]);
        }
    }
    let (mq, sdq) = mean_std(&eq);
    let (mv, sdv) = mean_std(&ev);
    let within_one_sigma = eq.iter().filter(|e| e.abs() < sq).count() as f64 / eq.len() as f64;
    let lag1: f64 =
        eq.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / ((eq.len() - 1) as f64 * sdq * sdq);
    println!(
        "noise: position mean {mq:.2e} σ {sdq:.4e} (want {sq:e}); velocity mean {mv:.2e} σ {sdv:.4e} (want {sv:e}); P(|e|<σ) = {within_one_sigma:.4}; lag-1 correlation {lag1:.2e}"
    );
    let m = eq.len() as f64;
    // Means within 4 standard errors, deviations within 1 % (the standard error of σ̂ is
    // σ/√(2m) = 0.16 %), the Gaussian 68.27 % within one σ, no correlation between samples.
    assert!(mq.abs() < 4.0 * sq / m.sqrt());
    assert!(mv.abs() < 4.0 * sv / m.sqrt());
    assert!((sdq / sq - 1.0).abs() < 0.01);
    assert!((sdv / sv - 1.0).abs() < 0.01);
    assert!((within_one_sigma - 0.6827).abs() < 0.005);
    assert!(lag1.abs() < 4.0 / m.sqrt());
}

#[test]
fn simulator_readings_use_the_encoder_model() {
    let model = panda();
    let mut sim = Simulator::new(model.clone(), config()).unwrap();
    let r = 1e-3;
    sim.set_encoders(EncoderModel {
        resolution: r,
        ..EncoderModel::default()
    })
    .unwrap();
    let q = [0.01234, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    sim.set_state(1.5, &q, &[0.1; 7]).unwrap();
    let readings = sim.measure().clone();
    assert_eq!(readings.time, 1.5);
    assert!((readings.q[0] - 0.012).abs() < 1e-15);
    for i in 0..7 {
        assert!((readings.q[i] - q[i]).abs() <= 0.5 * r + 1e-15);
        assert_eq!(readings.qd[i], 0.1);
    }
    assert!(readings.force_torque.is_none());
    assert!(
        sim.set_encoders(EncoderModel {
            resolution: -1.0,
            ..EncoderModel::default()
        })
        .is_err()
    );
}
