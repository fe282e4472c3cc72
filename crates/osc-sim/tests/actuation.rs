//! Actuation and joint effects against closed forms and against osc-core's ABA.

mod support;

use nalgebra::{Matrix3, Vector3};
use osc_core::Model;
use osc_core::dynamics::forward_dynamics;
use osc_core::model::{JointKind, JointLimits, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_sim::actuation::Actuation;
use osc_sim::{Integrator, SimError, Simulator, SimulatorConfig};
use support::{config, panda};

/// A rotor about the vertical z axis (gravity −z does no work on it): inertia `inertia` about
/// the axis plus the rotor inertia `armature`.
fn rotor(inertia: f64, armature: f64) -> Model {
    let body = SpatialInertia::from_com(
        1.5,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.3, 0.3, inertia)),
    )
    .unwrap();
    let mut b = ModelBuilder::new("rotor");
    let j = b
        .add_joint(
            "z",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::z(),
            body,
        )
        .unwrap();
    b.set_armature(j, armature).unwrap();
    b.build().unwrap()
}

/// A pendulum about +y: the rod along the body x axis, COM at `l` ([`support::pendulum`]).
fn pendulum(mass: f64, l: f64, limits: JointLimits) -> Model {
    support::pendulum(support::Pendulum {
        mass,
        com: l,
        transverse_inertia: 0.02,
        limits,
        tip: None,
    })
}

#[test]
fn saturation_clamps_the_command_at_the_effort_limits() {
    let model = panda();
    let limits: Vec<f64> = model.joints().iter().map(|j| j.limits.effort).collect();
    assert_eq!(limits, vec![87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]);
    let q0 = [0.1, -0.4, 0.2, -1.8, 0.1, 1.5, 0.3];
    let command = [500.0, -500.0, 50.0, -60.0, 20.0, -20.0, 5.0];
    let clamped = [87.0, -87.0, 50.0, -60.0, 12.0, -12.0, 5.0];
    let h = 1e-3;
    for saturation in [true, false] {
        let mut sim = Simulator::new(model.clone(), config(Integrator::SemiImplicitEuler)).unwrap();
        let mut actuation = Actuation::ideal(&model);
        actuation.saturation.enabled = saturation;
        sim.set_actuation(actuation).unwrap();
        sim.set_state(0.0, &q0, &[0.0; 7]).unwrap();
        sim.set_command(&command).unwrap();
        let expected_torque: &[f64] = if saturation { &clamped } else { &command };
        assert_eq!(sim.applied_torque(), expected_torque);
        assert_eq!(sim.command(), &command);
        // One semi-implicit Euler step from rest: q̇1 = h q̈(q0, 0, Γ) with Γ the applied torque.
        sim.step().unwrap();
        let mut data = model.create_data();
        let qdd = forward_dynamics(&model, &mut data, &q0, &[0.0; 7], expected_torque).unwrap();
        for i in 0..7 {
            assert!((sim.state().qd[i] - h * qdd[i]).abs() < 1e-12 * (1.0 + qdd[i].abs()));
        }
    }
}

#[test]
fn joint_limit_stop_holds_a_falling_joint_at_its_limit() {
    // m = 2 kg, l = 0.5 m: gravity torque at q is +m g l cos q. Upper limit at q = 0.3 rad with
    // the pendulum falling towards +q (down). At rest on the stop, k δ = m g l cos(q_u + δ),
    // δ ≈ m g l cos q_u / k for a stiff stop.
    let (m, l, g) = (2.0, 0.5, 9.81);
    let upper = 0.3;
    let limits = JointLimits {
        lower: -1.0,
        upper,
        ..JointLimits::default()
    };
    let model = pendulum(m, l, limits);
    let mut sim = Simulator::new(model.clone(), config(Integrator::Rk4)).unwrap();
    let mut actuation = Actuation::ideal(&model);
    actuation.stops.enabled = true;
    let k = actuation.stops.stiffness[0];
    sim.set_actuation(actuation).unwrap();
    sim.set_state(0.0, &[-0.5], &[0.0]).unwrap();
    let mut peak = f64::NEG_INFINITY;
    for _ in 0..3000 {
        sim.step().unwrap();
        peak = peak.max(sim.state().q[0]);
    }
    // Static deflection: solve k δ = m g l cos(q_u + δ) by a few fixed-point iterations.
    let mut delta = 0.0;
    for _ in 0..20 {
        delta = m * g * l * (upper + delta).cos() / k;
    }
    let q = sim.state().q[0];
    println!(
        "stop: settled at q = {q:.9} (limit {upper}, closed-form deflection {delta:.3e}), peak overshoot {:.3e} rad, q̇ = {:.2e}",
        peak - upper,
        sim.state().qd[0]
    );
    assert!((q - (upper + delta)).abs() < 1e-6, "settled at {q}");
    assert!(peak - upper < 0.05, "overshoot {}", peak - upper);
    assert!(sim.state().qd[0].abs() < 1e-6);

    // Without the stop the joint falls through the limit to the bottom (π/2) and beyond.
    let mut free = Simulator::new(model.clone(), config(Integrator::Rk4)).unwrap();
    free.set_actuation(Actuation::ideal(&model)).unwrap();
    free.set_state(0.0, &[-0.5], &[0.0]).unwrap();
    let mut free_peak = f64::NEG_INFINITY;
    for _ in 0..3000 {
        free.step().unwrap();
        free_peak = free_peak.max(free.state().q[0]);
    }
    assert!(free_peak > 2.0, "free pendulum peak {free_peak}");
}

#[test]
fn viscous_friction_decays_a_free_joint_at_the_closed_form_rate() {
    // I q̈ = −B q̇ with I = I_zz + armature: q̇(t) = q̇0 e^(−B t / I),
    // q(t) = q0 + q̇0 I/B (1 − e^(−B t / I)). The armature must be in the decay rate.
    let (izz, armature, b) = (0.2, 0.05, 0.4);
    let inertia = izz + armature;
    let mut builder_model = rotor(izz, armature);
    // Viscous friction from the actuation parameters (the model has none).
    let mut actuation = Actuation::ideal(&builder_model);
    actuation.friction.viscous_enabled = true;
    actuation.friction.viscous = vec![b];
    let mut sim = Simulator::new(builder_model.clone(), config(Integrator::Rk4)).unwrap();
    sim.set_actuation(actuation).unwrap();
    let (q0, v0) = (0.1, 3.0);
    sim.set_state(0.0, &[q0], &[v0]).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        sim.step().unwrap();
        let t = sim.time();
        let decay = (-b * t / inertia).exp();
        let v = v0 * decay;
        let q = q0 + v0 * inertia / b * (1.0 - decay);
        worst = worst
            .max((sim.state().qd[0] - v).abs())
            .max((sim.state().q[0] - q).abs());
    }
    println!("viscous decay: max error against the closed form {worst:.2e} over 2 s");
    assert!(worst < 1e-10);
    // The same through the model's Joint::damping (Actuation::from_model).
    let mut b2 = ModelBuilder::new("rotor");
    let body = SpatialInertia::from_com(
        1.5,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.3, 0.3, izz)),
    )
    .unwrap();
    let j = b2
        .add_joint(
            "z",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::z(),
            body,
        )
        .unwrap();
    b2.set_armature(j, armature).unwrap();
    b2.set_friction(j, b, 0.0).unwrap();
    builder_model = b2.build().unwrap();
    let mut sim = Simulator::new(builder_model, config(Integrator::Rk4)).unwrap();
    sim.set_state(0.0, &[q0], &[v0]).unwrap();
    sim.step_n(1000).unwrap();
    let expected = v0 * (-b * 1.0 / inertia).exp();
    assert!((sim.state().qd[0] - expected).abs() < 1e-10);
}

#[test]
fn coulomb_friction_decelerates_at_fc_over_inertia() {
    // I q̈ = −F_c tanh(q̇/v_s) ≈ −F_c while q̇ ≫ v_s: q̇(t) = q̇0 − F_c t / I until it is near 0,
    // then the joint stops (the regularised friction does not reverse it).
    let inertia = 0.25;
    let model = rotor(inertia, 0.0);
    let mut actuation = Actuation::ideal(&model);
    actuation.friction.coulomb_enabled = true;
    actuation.friction.coulomb = vec![0.5];
    let fc = 0.5;
    let vs = actuation.friction.velocity_scale;
    let mut sim = Simulator::new(model, config(Integrator::Rk4)).unwrap();
    sim.set_actuation(actuation).unwrap();
    let v0 = 4.0;
    sim.set_state(0.0, &[0.0], &[v0]).unwrap();
    // Until q̇ = 1 rad/s = 20 v_s, tanh is 1 to 1e-17.
    let t_check = (v0 - 1.0) * inertia / fc;
    sim.step_n((t_check / 1e-3).round() as u64).unwrap();
    let expected = v0 - fc * sim.time() / inertia;
    assert!(
        (sim.state().qd[0] - expected).abs() < 1e-9,
        "{} vs {expected}",
        sim.state().qd[0]
    );
    sim.step_n(2000).unwrap();
    let v = sim.state().qd[0];
    println!("Coulomb: q̇ = {v:.3e} rad/s after stopping (v_s = {vs})");
    assert!(v >= 0.0 && v < 1e-3 * vs, "stopped at {v}");
}

#[test]
fn bad_actuation_parameters_are_errors_not_panics() {
    let model = panda();
    let mut sim = Simulator::new(model.clone(), config(Integrator::Rk4)).unwrap();
    let mut a = Actuation::from_model(&model);
    a.friction.viscous.pop();
    assert!(matches!(sim.set_actuation(a), Err(SimError::Core(_))));
    let mut a = Actuation::from_model(&model);
    a.friction.velocity_scale = 0.0;
    assert!(matches!(
        sim.set_actuation(a),
        Err(SimError::InvalidParameter { .. })
    ));
    let mut a = Actuation::from_model(&model);
    a.stops.stiffness[0] = -1.0;
    assert!(sim.set_actuation(a).is_err());
    let mut a = Actuation::from_model(&model);
    a.saturation.limits[0] = f64::NAN;
    assert!(sim.set_actuation(a).is_err());
    assert!(sim.set_command(&[0.0; 6]).is_err());
    assert!(sim.set_command(&[f64::NAN; 7]).is_err());
    assert!(sim.set_state(0.0, &[0.0; 7], &[0.0; 8]).is_err());
    let bad_step = SimulatorConfig {
        step: -1e-3,
        ..SimulatorConfig::default()
    };
    assert!(Simulator::new(model, bad_step).is_err());
}

#[test]
fn default_stops_hold_a_falling_panda_inside_its_limits() {
    // Zero torque: the Panda falls and swings onto its stops. The default per-joint gains
    // (k_i = A_ii ω², d_i = 2ζ A_ii ω; A_77 = 0.0067 kg·m² at the wrist, 2.9 kg·m² at the
    // shoulder) must keep both integrators stable and the penetration small.
    let model = panda();
    for integrator in Integrator::ALL {
        let mut sim = Simulator::new(model.clone(), config(integrator)).unwrap();
        sim.set_state(
            0.0,
            &[0.5, 1.2, -0.5, -0.5, 1.0, 3.0, 2.0],
            &[1.0, 1.0, -1.0, 1.0, 2.0, 3.0, -4.0],
        )
        .unwrap();
        let mut worst = 0.0f64;
        for _ in 0..5000 {
            sim.step().unwrap();
            for (i, j) in model.joints().iter().enumerate() {
                let q = sim.state().q[i];
                worst = worst.max(q - j.limits.upper).max(j.limits.lower - q);
            }
        }
        println!("{integrator:?}: falling Panda, deepest stop penetration {worst:.3e} rad");
        assert!(worst > 0.0, "the fall must reach a stop");
        assert!(worst < 0.15, "{integrator:?}: penetration {worst}");
    }
}

#[test]
fn a_diverging_integration_is_an_error_and_keeps_the_last_good_state() {
    // A stop far too stiff for the step (h √(k/I) ≈ 1400): the explicit integration blows up
    // within a few steps. The simulator must report it (no panic, no NaN state).
    let limits = JointLimits {
        lower: -1.0,
        upper: 0.3,
        ..JointLimits::default()
    };
    let model = pendulum(2.0, 0.5, limits);
    let mut sim = Simulator::new(model.clone(), config(Integrator::Rk4)).unwrap();
    let mut actuation = Actuation::ideal(&model);
    actuation.stops.enabled = true;
    actuation.stops.set_uniform_gains(1e12, 0.0);
    sim.set_actuation(actuation).unwrap();
    sim.set_state(0.0, &[0.29], &[2.0]).unwrap();
    let mut error = None;
    for _ in 0..1000 {
        let before = sim.state().clone();
        if let Err(e) = sim.step() {
            assert_eq!(
                sim.state(),
                &before,
                "the failing step must not change the state"
            );
            error = Some(e);
            break;
        }
    }
    let error = error.expect("the integration should have diverged");
    println!("diverged: {error}");
    assert!(matches!(error, SimError::Diverged { .. }), "{error:?}");
    assert!(
        sim.state()
            .q
            .iter()
            .chain(sim.state().qd.iter())
            .all(|v| v.is_finite())
    );
}
