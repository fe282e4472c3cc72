//! Chapter 8 scenarios on the closed-chain simulator: the bounds, and how the effect of
//! a change of internal-force set-point on the path scales with the servo period.

use osc_scenarios::multi_arm::{box_circle_with_step, pandas_posture_with, plate_line};

#[test]
fn scenario_a_tracks_the_circle_and_holds_the_commanded_tension() {
    let a = box_circle_with_step(1e-3, false).unwrap();
    let run = &a.with_tension_step;
    let circle = run.max_position_error_after(1.0);
    let tension = run.max_internal_force_error();
    let path = run.max_path_difference(&a.with_constant_tension);
    println!(
        "circle error {circle:.3e} m, tension error {tension:.3e} N, path change {path:.3e} m"
    );
    assert!(circle < 5e-3, "{circle}");
    assert!(tension < 0.1, "{tension}");
    assert!(run.max_closure_error < 1e-9, "{}", run.max_closure_error);
    // The tension step (10 N) moves the object only through the zero-order hold of the torques
    // over a servo period: J(q(t))ᵀ no longer equals J(q_k)ᵀ inside the step.
    assert!(path < 5e-6, "{path}");
    // Half the servo period halves that effect (first order in h): the decomposition itself
    // is exact.
    let b = box_circle_with_step(5e-4, false).unwrap();
    let path_half = b
        .with_tension_step
        .max_path_difference(&b.with_constant_tension);
    println!(
        "path change at h/2: {path_half:.3e} m (ratio {:.2})",
        path / path_half
    );
    assert!(
        (1.6..2.5).contains(&(path / path_half)),
        "{path} {path_half}"
    );
    // With the control law evaluated at every RK4 stage (continuous-time control, perfect
    // estimates) the tension step leaves the path unchanged.
    let c = box_circle_with_step(1e-3, true).unwrap();
    let path_continuous = c
        .with_tension_step
        .max_path_difference(&c.with_constant_tension);
    println!("path change with per-stage control: {path_continuous:.3e} m");
    assert!(path_continuous < 1e-9, "{path_continuous}");
    assert!(c.with_tension_step.max_internal_force_error() < 0.1);
}

#[test]
fn scenario_b_moves_the_plate_with_the_internal_forces_at_their_set_points() {
    let b = plate_line().unwrap();
    let pos = b.max_position_error_after(0.0);
    let rot = b.orientation_error.iter().fold(0.0_f64, |m, v| m.max(*v));
    let internal = b.max_internal_force_error();
    println!("plate: {pos:.3e} m, {rot:.3e} rad, internal {internal:.3e} N");
    assert!(
        pos < 1e-4 && rot < 1e-4 && internal < 1e-3,
        "{pos} {rot} {internal}"
    );
    // The set-point did change mid-run (0 → 5 N on the three members).
    assert_eq!(b.internal_commanded.first().unwrap()[0], 0.0);
    assert_eq!(b.internal_commanded.last().unwrap()[0], 5.0);
}

#[test]
fn scenario_c_postures_move_and_the_object_does_not_notice() {
    let c = pandas_posture_with(1e-3, false).unwrap();
    let swing = c.moving_postures.joint_excursion(0);
    let path = c.moving_postures.max_path_difference(&c.fixed_postures);
    println!("joint 1 swing {swing:.3} rad, object path change {path:.3e} m");
    assert!(swing > 0.1, "{swing}");
    assert!(path < 2e-5, "{path}");
    // With the torques held over the servo period the null-space torque is consistent only at
    // the start of each period (J̄(q(t)) drifts from J̄(q_k)): first order in h.
    let c_half = pandas_posture_with(5e-4, false).unwrap();
    let path_half = c_half
        .moving_postures
        .max_path_difference(&c_half.fixed_postures);
    println!(
        "path change at h/2: {path_half:.3e} m (ratio {:.2})",
        path / path_half
    );
    assert!(
        (1.6..2.5).contains(&(path / path_half)),
        "{path} {path_half}"
    );
    // The law at every RK4 stage in both runs: Theorem 4 holds at every instant and the object
    // path does not change beyond the integrator's error (1.5e-12 m at 1 ms, 3e-13 m at 0.5 ms).
    let d = pandas_posture_with(1e-3, true).unwrap();
    let path_continuous = d.moving_postures.max_path_difference(&d.fixed_postures);
    println!("object path change with per-stage control: {path_continuous:.3e} m");
    assert!(d.moving_postures.joint_excursion(0) > 0.1);
    assert!(path_continuous < 1e-10, "{path_continuous}");
}
