//! The integrators on their own: convergence orders against a closed-form solution, the
//! requirements of the symplectic method, and its failure mode.

mod support;

use osc_sim::actuation::Actuation;
use osc_sim::integrator::{IntegratorWorkspace, SecondOrderDynamics};
use osc_sim::progress::ProgressMode;
use osc_sim::{Integrator, SimError, Simulator, SimulatorConfig};
use support::puma;

/// q̈ = −ω² q: a system that provides q̈ only (no A(q), no ∂T/∂q).
struct Oscillator {
    omega: f64,
}

impl SecondOrderDynamics for Oscillator {
    fn dof(&self) -> usize {
        1
    }

    fn acceleration(&mut self, q: &[f64], _qd: &[f64], qdd: &mut [f64]) -> osc_sim::Result<()> {
        qdd[0] = -self.omega * self.omega * q[0];
        Ok(())
    }
}

/// |q(T) − cos(ωT)| after integrating q(0) = 1, q̇(0) = 0 to T = 2 s with step h.
fn oscillator_error(integrator: Integrator, h: f64) -> f64 {
    let mut system = Oscillator { omega: 3.0 };
    let mut workspace = IntegratorWorkspace::new(1);
    let (mut q, mut qd) = ([1.0], [0.0]);
    let steps = (2.0 / h).round() as usize;
    for _ in 0..steps {
        workspace
            .step(integrator, &mut system, &mut q, &mut qd, h)
            .unwrap();
    }
    (q[0] - (3.0_f64 * 2.0).cos()).abs()
}

#[test]
fn rk4_is_fourth_order_and_semi_implicit_euler_first_order() {
    for (integrator, order) in [(Integrator::Rk4, 4.0), (Integrator::SemiImplicitEuler, 1.0)] {
        let coarse = oscillator_error(integrator, 1e-2);
        let fine = oscillator_error(integrator, 5e-3);
        let observed = (coarse / fine).log2();
        println!("{integrator:?}: errors {coarse:.3e}, {fine:.3e}, observed order {observed:.2}");
        assert!(
            (observed - order).abs() < 0.2,
            "{integrator:?}: order {observed}"
        );
    }
}

#[test]
fn symplectic_euler_needs_a_mechanical_system() {
    let mut system = Oscillator { omega: 1.0 };
    let mut workspace = IntegratorWorkspace::new(1);
    let (mut q, mut qd) = ([1.0], [0.0]);
    let err = workspace
        .step(
            Integrator::SymplecticEuler,
            &mut system,
            &mut q,
            &mut qd,
            1e-3,
        )
        .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::InvalidParameter {
                name: "integrator",
                ..
            }
        ),
        "{err}"
    );
    assert_eq!((q, qd), ([1.0], [0.0]));
}

#[test]
fn integrator_names_round_trip() {
    for integrator in Integrator::ALL {
        assert_eq!(Integrator::from_name(integrator.name()), Some(integrator));
    }
    assert_eq!(Integrator::from_name("leapfrog"), None);
}

#[test]
fn a_step_too_long_for_the_implicit_iteration_is_an_error_and_keeps_the_state() {
    // At 20 rad/s per joint and h = 0.2 s the fixed-point map of the symplectic step no longer
    // contracts (its factor is about h ‖A⁻¹ ∂²T/∂q∂q̇‖ ∝ h |q̇|).
    let model = puma();
    let config = SimulatorConfig {
        step: 0.2,
        integrator: Integrator::SymplecticEuler,
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    };
    let mut sim = Simulator::new(model.clone(), config).unwrap();
    sim.set_actuation(Actuation::ideal(&model)).unwrap();
    let q0 = [0.3, -0.8, 0.6, 0.4, -0.5, 0.7];
    let qd0 = [20.0, -20.0, 20.0, 20.0, -20.0, 20.0];
    sim.set_state(0.0, &q0, &qd0).unwrap();
    let err = sim.step().unwrap_err();
    println!("{err}");
    assert!(
        matches!(
            err,
            SimError::NotConverged { .. } | SimError::Diverged { .. }
        ),
        "{err}"
    );
    assert_eq!(sim.state().q.as_slice(), &q0);
    assert_eq!(sim.state().qd.as_slice(), &qd0);
    assert_eq!(sim.step_count(), 0);
    // The same state at 1 ms steps is fine.
    let mut fine = Simulator::new(
        model.clone(),
        SimulatorConfig {
            progress: ProgressMode::Off,
            ..SimulatorConfig::with_integrator(Integrator::SymplecticEuler)
        },
    )
    .unwrap();
    fine.set_actuation(Actuation::ideal(&model)).unwrap();
    fine.set_state(0.0, &q0, &qd0).unwrap();
    fine.step_n(100).unwrap();
}

#[test]
fn the_symplectic_step_never_reuses_a_stale_mass_matrix_factor() {
    // The simulator keeps the factor of A(q_{k+1}) for the next step. After a jump of the state
    // (set_state) or steps of another integrator, a run must equal, bit for bit, the same run
    // of a fresh simulator.
    let model = puma();
    let make = || {
        let mut sim = Simulator::new(
            model.clone(),
            SimulatorConfig {
                progress: ProgressMode::Off,
                ..SimulatorConfig::with_integrator(Integrator::SymplecticEuler)
            },
        )
        .unwrap();
        sim.set_actuation(Actuation::ideal(&model)).unwrap();
        sim
    };
    let (qa, qda) = (
        [0.3, -0.8, 0.6, 0.4, -0.5, 0.7],
        [0.8, -0.6, 1.0, 1.5, -1.2, 2.0],
    );
    let (qb, qdb) = (
        [-0.2, 0.4, -0.9, 1.1, 0.6, -0.3],
        [0.5, 0.2, -0.7, 0.9, -1.4, 0.6],
    );
    let mut reused = make();
    reused.set_state(0.0, &qa, &qda).unwrap();
    reused.step_n(50).unwrap();
    reused.set_state(0.0, &qb, &qdb).unwrap();
    reused.step_n(50).unwrap();
    let mut fresh = make();
    fresh.set_state(0.0, &qb, &qdb).unwrap();
    fresh.step_n(50).unwrap();
    assert_eq!(reused.state().q, fresh.state().q);
    assert_eq!(reused.state().qd, fresh.state().qd);
    // Interleaved with RK4 steps (which move q without touching the factor).
    let mut mixed = make();
    mixed.set_state(0.0, &qa, &qda).unwrap();
    mixed.step_n(10).unwrap();
    mixed.set_integrator(Integrator::Rk4);
    mixed.step_n(10).unwrap();
    let (q_mid, qd_mid) = (mixed.state().q.clone(), mixed.state().qd.clone());
    mixed.set_integrator(Integrator::SymplecticEuler);
    mixed.step_n(20).unwrap();
    let mut reference = make();
    reference
        .set_state(0.0, q_mid.as_slice(), qd_mid.as_slice())
        .unwrap();
    reference.step_n(20).unwrap();
    assert_eq!(mixed.state().q, reference.state().q);
    assert_eq!(mixed.state().qd, reference.state().qd);
}
