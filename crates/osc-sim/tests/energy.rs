//! Energy behaviour of the integrators, measured with osc-core's energies (T from the link
//! velocities, eq. 3.5–3.6, U from the link positions, eq. 3.21): algorithms independent of the
//! ABA that produces the trajectory.

mod support;

use osc_core::dynamics::{kinetic_energy, potential_energy};
use osc_core::model::JointLimits;
use osc_core::{Data, Model};
use osc_sim::actuation::Actuation;
use osc_sim::progress::ProgressMode;
use osc_sim::{Integrator, Recorder, Simulator, SimulatorConfig};
use support::{closure_loop, model_file};

/// A non-trivial PUMA state: every joint moving, away from the singularities, inside the limits.
const Q0: [f64; 6] = [0.3, -0.8, 0.6, 0.4, -0.5, 0.7];
const QD0: [f64; 6] = [0.8, -0.6, 1.0, 1.5, -1.2, 2.0];

fn ideal_sim(model: &Model, integrator: Integrator, h: f64) -> Simulator {
    let config = SimulatorConfig {
        step: h,
        integrator,
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    };
    let mut sim = Simulator::new(model.clone(), config).unwrap();
    sim.set_actuation(Actuation::ideal(model)).unwrap();
    sim
}

fn energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    kinetic_energy(model, data, q, qd).unwrap() + potential_energy(model, data, q).unwrap()
}

/// max |E − E0| over consecutive windows of `window` steps, for `windows` windows.
fn windowed_energy_error(sim: &mut Simulator, window: usize, windows: usize) -> Vec<f64> {
    let model = sim.model().clone();
    let mut data = model.create_data();
    let e0 = energy(
        &model,
        &mut data,
        sim.state().q.as_slice(),
        sim.state().qd.as_slice(),
    );
    (0..windows)
        .map(|_| {
            let mut worst = 0.0f64;
            for _ in 0..window {
                sim.step().unwrap();
                let s = sim.state();
                let e = energy(&model, &mut data, s.q.as_slice(), s.qd.as_slice());
                worst = worst.max((e - e0).abs());
            }
            worst
        })
        .collect()
}

#[test]
fn rk4_conserves_the_puma_energy_to_1e_6_over_10_s() {
    let model = model_file("puma560_akb.urdf");
    let mut sim = ideal_sim(&model, Integrator::Rk4, 1e-3);
    sim.set_state(0.0, &Q0, &QD0).unwrap();
    let t0 = sim.kinetic_energy().unwrap();
    let worst = windowed_energy_error(&mut sim, 10_000, 1)[0];
    // Relative to the initial kinetic energy (the zero of U is arbitrary; T0 = 3.57 J is the
    // energy that is exchanged). Measured: 5.0e-11 J, 1.4e-11 relative.
    let relative = worst / t0;
    println!("RK4, PUMA, 10 s at 1 ms: max |ΔE| = {worst:.3e} J, relative to T0 = {relative:.3e}");
    assert!(relative < 1e-6, "relative energy drift {relative:e}");
    assert!((sim.time() - 10.0).abs() < 1e-12);
}

/// A 1-dof pendulum: constant mass matrix, so the Hamiltonian is separable and semi-implicit
/// Euler is exactly the symplectic Euler method, whose energy error is bounded (it conserves a
/// modified energy within O(h)).
fn pendulum() -> Model {
    support::pendulum(support::Pendulum {
        mass: 2.0,
        com: 0.6,
        transverse_inertia: 0.06,
        limits: JointLimits::default(),
        tip: None,
    })
}

#[test]
fn semi_implicit_euler_energy_error_is_bounded_on_a_separable_system() {
    let model = pendulum();
    let mut sim = ideal_sim(&model, Integrator::SemiImplicitEuler, 1e-3);
    // 2.5 rad from the bottom (the bottom is q = π/2 about +y with the rod along x): a strongly
    // nonlinear swing.
    sim.set_state(0.0, &[std::f64::consts::FRAC_PI_2 + 2.5], &[0.0])
        .unwrap();
    let windows = windowed_energy_error(&mut sim, 10_000, 10);
    let (first, last) = (windows[0], windows[9]);
    let peak = windows.iter().cloned().fold(0.0, f64::max);
    println!(
        "semi-implicit Euler, pendulum, 100 s: max |ΔE| first 10 s {first:.3e} J, last 10 s {last:.3e} J, all {peak:.3e} J"
    );
    // No secular growth: the last window's error is not larger than the first's (a 5 % margin
    // for where the sampled peak falls). Explicit Euler grows the energy every swing, and so
    // would a q-update with the old velocity.
    assert!(last <= 1.05 * first, "first {first:e}, last {last:e}");
    // And O(h): the pendulum's energy scale is m g l = 11.8 J; h = 1e-3.
    assert!(peak < 0.05 * 11.8, "peak {peak:e}");
}

#[test]
fn semi_implicit_euler_energy_drift_on_the_puma_is_first_order() {
    // With a configuration-dependent A(q) the explicit kick q̇ ← q̇ + h q̈(q, q̇) is not a
    // canonical map, so semi-implicit Euler is not symplectic on the PUMA and its energy
    // error does grow over 100 s (measured: max |ΔE| 0.10 J in the first 10 s, 0.54 J in the
    // last, T0 = 3.57 J). The growth is an O(h) integration error: at h/4 it is about half
    // (chaotic trajectories make the ratio noisy; measured 0.27 J at h = 0.25 ms). The
    // symplectic Euler method in the momenta (test below) has no such growth.
    let model = model_file("puma560_akb.urdf");
    let mut errors = Vec::new();
    for h in [1e-3, 2.5e-4] {
        let mut sim = ideal_sim(&model, Integrator::SemiImplicitEuler, h);
        sim.set_state(0.0, &Q0, &QD0).unwrap();
        let w = windowed_energy_error(&mut sim, (10.0 / h).round() as usize, 10);
        println!(
            "semi-implicit Euler, PUMA, h = {h}: max |ΔE| per 10 s window {:?}",
            w.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
        );
        errors.push(w);
    }
    let (coarse, fine) = (&errors[0], &errors[1]);
    assert!(
        fine[0] < 0.35 * coarse[0],
        "first window {} vs {}",
        fine[0],
        coarse[0]
    );
    assert!(
        fine[9] < 0.75 * coarse[9],
        "last window {} vs {}",
        fine[9],
        coarse[9]
    );
    // Bounded in the loose sense that it stays a fraction of the kinetic energy scale.
    assert!(coarse[9] < 0.25 * 3.57);
}

#[test]
fn symplectic_euler_energy_error_stays_bounded_on_the_puma_over_100_s() {
    // The symplectic Euler method in (q, p = A q̇) is a canonical map for any A(q), so the
    // energy error of the conservative PUMA oscillates within O(h) and does not grow, unlike
    // semi-implicit Euler in (q, q̇) above (0.10 J → 0.54 J over the same 100 s).
    let model = model_file("puma560_akb.urdf");
    let t0 = 3.57;
    let mut peaks = Vec::new();
    for h in [1e-3, 2.5e-4] {
        let mut sim = ideal_sim(&model, Integrator::SymplecticEuler, h);
        sim.set_state(0.0, &Q0, &QD0).unwrap();
        let w = windowed_energy_error(&mut sim, (10.0 / h).round() as usize, 10);
        println!(
            "symplectic Euler, PUMA, h = {h}: max |ΔE| per 10 s window {:?}",
            w.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
        );
        let (first, last) = (w[0], w[9]);
        let peak = w.iter().cloned().fold(0.0, f64::max);
        // No secular growth: no later window exceeds the first by more than a sampling margin.
        assert!(
            peak <= 1.5 * first,
            "h = {h}: first window {first:e}, worst {peak:e}, last {last:e}"
        );
        assert!(peak < 0.05 * t0, "h = {h}: peak {peak:e}");
        peaks.push(peak);
    }
    // First order: a quarter of the step, about a quarter of the error.
    let ratio = peaks[1] / peaks[0];
    println!("symplectic Euler, PUMA: error ratio at h/4 = {ratio:.3}");
    assert!((0.15..0.35).contains(&ratio), "ratio {ratio}");
}

#[test]
fn symplectic_euler_equals_semi_implicit_euler_for_a_constant_mass_matrix() {
    // For the pendulum A is constant, ∂T/∂q = 0 and p = A q̇: the two Euler methods are the
    // same map, so their trajectories agree to round-off (an independent check of the
    // momentum form: wrong p, A⁻¹ or gravity sign would separate them at once).
    let model = pendulum();
    let q0 = [std::f64::consts::FRAC_PI_2 + 2.5];
    let mut a = ideal_sim(&model, Integrator::SemiImplicitEuler, 1e-3);
    let mut b = ideal_sim(&model, Integrator::SymplecticEuler, 1e-3);
    a.set_state(0.0, &q0, &[0.3]).unwrap();
    b.set_state(0.0, &q0, &[0.3]).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..5000 {
        a.step().unwrap();
        b.step().unwrap();
        worst = worst
            .max((a.state().q[0] - b.state().q[0]).abs())
            .max((a.state().qd[0] - b.state().qd[0]).abs());
    }
    println!("pendulum, 5 s: |semi-implicit − symplectic| ≤ {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
    assert!(a.state().qd[0].abs() > 0.1, "the pendulum must swing");
}

#[test]
fn power_balance_change_of_energy_equals_actuator_work() {
    // Friction, stops and saturation off; torques from a servo (sinusoids, at 5 ms held for 5
    // steps). Over a step with Γ held, ∫Γᵀq̇ dt = Γᵀ Δq exactly, so W = Σ Γ_kᵀ (q_{k+1} − q_k) is
    // the work of the zero-order-held torques (the RK4-consistent quadrature: RK4's Δq is the
    // RK4 quadrature of q̇); the trapezoid Σ h/2 Γ_kᵀ (q̇_k + q̇_{k+1}) is compared too.
    let model = model_file("puma560_akb.urdf");
    for integrator in Integrator::ALL {
        let mut sim = ideal_sim(&model, integrator, 1e-3);
        sim.set_servo_rates(Some(5e-3), None).unwrap();
        sim.set_state(0.0, &Q0, &QD0).unwrap();
        let mut servo = closure_loop(&model, |r, tau| {
            for (i, t) in tau.iter_mut().enumerate() {
                let amplitude = [20.0, 30.0, 15.0, 2.0, 2.0, 1.0][i];
                *t = amplitude * (2.0 * (i as f64 + 1.0) * r.time).sin();
            }
            Ok(())
        });
        let mut rec = Recorder::new(6);
        sim.run(2.0, &mut servo, Some(&mut rec)).unwrap();
        let n = 6;
        let mut data = model.create_data();
        let (mut work, mut trapezoid) = (0.0, 0.0);
        for k in 0..rec.len() - 1 {
            let (a, b) = (rec.row(k).unwrap(), rec.row(k + 1).unwrap());
            let h = b[0] - a[0];
            for i in 0..n {
                let tau = a[1 + 2 * n + i];
                work += tau * (b[1 + i] - a[1 + i]);
                trapezoid += 0.5 * h * tau * (a[1 + n + i] + b[1 + n + i]);
            }
        }
        let first = rec.row(0).unwrap();
        let last = rec.row(rec.len() - 1).unwrap();
        let e0 = energy(
            &model,
            &mut data,
            &first[1..1 + n],
            &first[1 + n..1 + 2 * n],
        );
        let e1 = energy(&model, &mut data, &last[1..1 + n], &last[1 + n..1 + 2 * n]);
        let delta = e1 - e0;
        println!(
            "{integrator:?}: ΔE = {delta:.6} J, Σ Γᵀ Δq = {work:.6} J (diff {:.2e}), trapezoid {trapezoid:.6} J (diff {:.2e})",
            delta - work,
            delta - trapezoid
        );
        assert!(work.abs() > 1.0, "the torques must do work: {work}");
        match integrator {
            // Measured 1e-10 J: the integration error of RK4 only.
            Integrator::Rk4 => {
                assert!((delta - work).abs() < 1e-7 * work.abs().max(1.0));
                assert!((delta - trapezoid).abs() < 1e-4 * work.abs().max(1.0));
            }
            // First order: ΔE − W is the O(h) energy error of the method (§ test above).
            Integrator::SemiImplicitEuler | Integrator::SymplecticEuler => {
                assert!((delta - work).abs() < 2e-2 * work.abs().max(1.0));
            }
        }
    }
}

#[test]
fn friction_dissipates_energy_monotonically_at_the_friction_power() {
    // Corke's PUMA with its link-side viscous B and Coulomb Tc (<dynamics> of the URDF), zero
    // torque, stops off so that T + U is the whole mechanical energy.
    let model = model_file("puma560_corke.urdf");
    let mut sim = ideal_sim(&model, Integrator::Rk4, 1e-3);
    let mut actuation = Actuation::ideal(&model);
    actuation.friction.viscous_enabled = true;
    actuation.friction.coulomb_enabled = true;
    assert!(actuation.friction.coulomb.iter().all(|&c| c > 0.0));
    sim.set_actuation(actuation.clone()).unwrap();
    sim.set_state(0.0, &[0.2, 0.5, -0.4, 0.3, 0.6, -0.2], &QD0)
        .unwrap();
    let mut data = model.create_data();
    let state = sim.state().clone();
    let mut e_prev = energy(&model, &mut data, state.q.as_slice(), state.qd.as_slice());
    let e0 = e_prev;
    let t0 = sim.kinetic_energy().unwrap();
    let friction_power = |qd: &[f64]| -> f64 {
        qd.iter()
            .enumerate()
            .map(|(i, &v)| actuation.friction_torque(i, v) * v)
            .sum()
    };
    let mut p_prev = friction_power(state.qd.as_slice());
    let (mut dissipated, mut worst_rise) = (0.0, f64::NEG_INFINITY);
    for _ in 0..3000 {
        sim.step().unwrap();
        let s = sim.state();
        let e = energy(&model, &mut data, s.q.as_slice(), s.qd.as_slice());
        let p = friction_power(s.qd.as_slice());
        dissipated += 0.5 * 1e-3 * (p + p_prev);
        worst_rise = worst_rise.max(e - e_prev);
        e_prev = e;
        p_prev = p;
    }
    let delta = e_prev - e0;
    println!(
        "friction: ΔE = {delta:.6} J over 3 s (T0 = {t0:.3} J), ∫ Γ_fᵀ q̇ dt = {dissipated:.6} J, largest one-step rise {worst_rise:.2e} J"
    );
    // Monotone (to 1e-9 of T0: the RK4 error per step is ~1e-14 J).
    assert!(
        worst_rise <= 1e-9 * t0,
        "energy rose by {worst_rise:e} J in one step"
    );
    assert!(
        delta < -0.5 * t0,
        "friction must take most of the kinetic energy: {delta}"
    );
    // The energy lost is the friction work (trapezoid quadrature, O(h²)).
    assert!(
        (delta - dissipated).abs() < 1e-3 * delta.abs(),
        "{delta} vs {dissipated}"
    );
}

/// max |E − E0| over consecutive windows of `window` steps, E sampled every `every` steps.
fn sampled_energy_error(
    sim: &mut Simulator,
    window: usize,
    windows: usize,
    every: usize,
) -> Vec<f64> {
    let model = sim.model().clone();
    let mut data = model.create_data();
    let s = sim.state();
    let e0 = energy(&model, &mut data, s.q.as_slice(), s.qd.as_slice());
    (0..windows)
        .map(|_| {
            let mut worst = 0.0f64;
            for k in 0..window {
                sim.step().unwrap();
                if (k + 1) % every == 0 {
                    let s = sim.state();
                    let e = energy(&model, &mut data, s.q.as_slice(), s.qd.as_slice());
                    assert!(e.is_finite(), "non-finite energy at t = {}", sim.time());
                    worst = worst.max((e - e0).abs());
                }
            }
            worst
        })
        .collect()
}

#[test]
fn soak_rk4_puma_passive_for_a_million_steps() {
    // Issue 14's soak run: 10⁶ RK4 steps at 1 ms (1000 s simulated) of the unactuated PUMA.
    let model = model_file("puma560_akb.urdf");
    let mut sim = ideal_sim(&model, Integrator::Rk4, 1e-3);
    sim.set_state(0.0, &Q0, &QD0).unwrap();
    let t0 = sim.kinetic_energy().unwrap();
    let w = sampled_energy_error(&mut sim, 100_000, 10, 10);
    let worst = w.iter().cloned().fold(0.0, f64::max);
    let relative = worst / t0;
    println!(
        "RK4, PUMA, 10⁶ steps: max |ΔE| per 100 s window {:?} J; worst relative to T0 {relative:.3e}",
        w.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>()
    );
    assert!(relative < 1e-6, "relative energy drift {relative:e}");
    assert!((sim.time() - 1000.0).abs() < 1e-9);
}

#[test]
fn soak_symplectic_euler_puma_energy_bounded_for_a_million_steps() {
    // 10⁶ symplectic Euler steps at 1 ms: no 100 s window's energy error above 1.5× the first's.
    let model = model_file("puma560_akb.urdf");
    let mut sim = ideal_sim(&model, Integrator::SymplecticEuler, 1e-3);
    sim.set_state(0.0, &Q0, &QD0).unwrap();
    let w = sampled_energy_error(&mut sim, 100_000, 10, 10);
    println!(
        "symplectic Euler, PUMA, 10⁶ steps: max |ΔE| per 100 s window {:?} J",
        w.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
    );
    let peak = w.iter().cloned().fold(0.0, f64::max);
    assert!(
        peak <= 1.5 * w[0],
        "first window {:e}, worst {peak:e}",
        w[0]
    );
}
