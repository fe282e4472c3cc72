//! Numerical range (issue 14, part 6): serial chains of 1–100 revolute joints with link masses
//! from 1e-4 to 1e4 kg and lengths from 1e-3 to 10 m, each link's mass and length drawn
//! log-uniformly within a scenario's range. For each chain and random state:
//!
//! * ABA ∘ RNEA: q̈ → Γ = RNEA(q, q̇, q̈) → ABA(q, q̇, Γ), relative error against q̈, with the
//!   condition number κ(A) of the joint-space inertia (eigenvalues). Documented bound: where
//!   κ(A) ≤ 1e7 the round trip is within 1e-8 relative. Measured: ≤ 1.2e-9 there; the largest
//!   errors at small κ come from millimetre links, whose gravity torques exceed the inertial
//!   ones by g/l ≈ 1e4 (Γ is mostly g(q), and ABA recovers A q̈ as a difference); above the
//!   bound the error grows with κ (1.5e-4 at κ = 6e17) but stays finite.
//! * Λ of the tip frame (pose task): with the exact policy it is an error or finite; with the
//!   damped policy it is always finite, and where the unit-scaled Λ⁻¹ is ill-conditioned the
//!   result says so (`TaskConditioning::regularized`).
//!
//! The table printed by `cargo test --test numerical_range -- --nocapture` is the README's.

mod support;

use nalgebra::{DVector, Matrix3, Rotation3, SymmetricEigen, Vector3};
use osc_core::dynamics::{
    forward_dynamics, inverse_dynamics, mass_matrix, update_joint_space_model,
};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::operational::{InversionPolicy, Task, TaskDynamics, TaskSelection};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Model, OscError};
use support::rng::{UniformSource, XorShift64Star};

/// Below this κ(A) the ABA ∘ RNEA round trip must be within [`ROUND_TRIP_BOUND`].
const CONDITION_LIMIT: f64 = 1e7;
const ROUND_TRIP_BOUND: f64 = 1e-8;

fn log_uniform(rng: &mut XorShift64Star, lo: f64, hi: f64) -> f64 {
    (rng.uniform(lo.ln(), hi.ln())).exp()
}

/// A chain of `n` revolute joints: link i has length l_i along its x axis (the next joint's
/// offset), a random joint-frame rotation, mass m_i with the centre of mass at l_i/2 and the
/// inertia of a rod of radius l_i/10.
fn chain(rng: &mut XorShift64Star, n: usize, mass: (f64, f64), length: (f64, f64)) -> Model {
    let mut b = ModelBuilder::new("chain");
    let mut parent = None;
    let mut previous_length = 0.0;
    for i in 0..n {
        let m = log_uniform(rng, mass.0, mass.1);
        let l = log_uniform(rng, length.0, length.1);
        let rotation = Rotation3::from_euler_angles(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        )
        .into_inner();
        let placement = Transform::new(rotation, Vector3::new(previous_length, 0.0, 0.0));
        let r = l / 10.0;
        let inertia_com = Matrix3::from_diagonal(&Vector3::new(
            0.5 * m * r * r,
            m * (3.0 * r * r + l * l) / 12.0,
            m * (3.0 * r * r + l * l) / 12.0,
        ));
        let inertia =
            SpatialInertia::from_com(m, Vector3::new(l / 2.0, 0.0, 0.0), inertia_com).unwrap();
        let body = b
            .add_joint(
                format!("j{i}"),
                JointKind::Revolute,
                parent,
                placement,
                Vector3::z(),
                inertia,
            )
            .unwrap();
        parent = Some(body);
        previous_length = l;
    }
    b.add_frame(
        "tip",
        parent,
        Transform::from_translation(Vector3::new(previous_length, 0.0, 0.0)),
    )
    .unwrap();
    b.build().unwrap()
}

struct Row {
    label: String,
    cases: usize,
    worst_condition: f64,
    worst_error_below_limit: f64,
    worst_error: f64,
    regularized: usize,
}

#[test]
fn aba_rnea_round_trip_and_task_inertia_over_masses_lengths_and_chain_lengths() {
    let mut rng = XorShift64Star(0x0A11_CE55);
    let scenarios = [
        ("m 1 kg, l 1 m", (0.5, 2.0), (0.5, 2.0)),
        ("m 1e-4 kg, l 1e-3 m", (1e-4, 2e-4), (1e-3, 2e-3)),
        ("m 1e4 kg, l 10 m", (5e3, 1e4), (5.0, 10.0)),
        ("m 1e-4–1e4 kg, l 1 m", (1e-4, 1e4), (0.5, 2.0)),
        ("m 1 kg, l 1e-3–10 m", (0.5, 2.0), (1e-3, 10.0)),
        ("m 1e-4–1e4 kg, l 1e-3–10 m", (1e-4, 1e4), (1e-3, 10.0)),
    ];
    let mut rows = Vec::new();
    for (label, mass, length) in scenarios {
        for n in [1usize, 3, 10, 30, 100] {
            let mut row = Row {
                label: format!("{label}, n = {n}"),
                cases: 0,
                worst_condition: 0.0,
                worst_error_below_limit: 0.0,
                worst_error: 0.0,
                regularized: 0,
            };
            let chains = if n >= 30 { 2 } else { 4 };
            for _ in 0..chains {
                let model = chain(&mut rng, n, mass, length);
                let mut data = model.create_data();
                let tip = model.frame_id("tip").unwrap();
                let task = Task {
                    frame: tip,
                    selection: TaskSelection::Pose,
                };
                let mut exact = TaskDynamics::new(&model, task)
                    .unwrap()
                    .with_policy(InversionPolicy::Exact)
                    .unwrap();
                let mut damped = TaskDynamics::new(&model, task)
                    .unwrap()
                    .with_policy(InversionPolicy::Damped { threshold: 1e-6 })
                    .unwrap();
                for _ in 0..3 {
                    let q = rng.vector(n, 3.0);
                    let qd = rng.vector(n, 1.0);
                    let qdd = rng.vector(n, 1.0);
                    let a = mass_matrix(&model, &mut data, &q).unwrap().clone();
                    let eig = SymmetricEigen::new(a).eigenvalues;
                    let condition = eig.max() / eig.min();
                    let tau = inverse_dynamics(&model, &mut data, &q, &qd, &qdd)
                        .unwrap()
                        .clone();
                    let back = forward_dynamics(&model, &mut data, &q, &qd, tau.as_slice())
                        .unwrap()
                        .clone();
                    let reference = DVector::from_column_slice(&qdd);
                    let error = (&back - &reference).norm() / reference.norm();
                    assert!(error.is_finite(), "{}: non-finite round trip", row.label);
                    row.cases += 1;
                    row.worst_error = row.worst_error.max(error);
                    if condition.is_finite() && condition > 0.0 {
                        row.worst_condition = row.worst_condition.max(condition);
                    } else {
                        row.worst_condition = f64::INFINITY;
                    }
                    if condition > 0.0 && condition <= CONDITION_LIMIT {
                        row.worst_error_below_limit = row.worst_error_below_limit.max(error);
                        assert!(
                            error <= ROUND_TRIP_BOUND,
                            "{}: κ(A) = {condition:.2e}, ABA∘RNEA error {error:.2e}",
                            row.label
                        );
                    }
                    // Λ of the tip: exact → finite or a typed error; damped → finite, flagged.
                    update_joint_space_model(&model, &mut data, &q, &qd).unwrap();
                    match exact.update(&model, &data) {
                        Ok(_) => assert!(finite(&exact.inertia())),
                        Err(OscError::SingularMatrix { .. }) => {}
                        Err(e) => panic!("{}: exact Λ: {e}", row.label),
                    }
                    let c = damped.update(&model, &data).unwrap();
                    assert!(
                        finite(&damped.inertia()),
                        "{}: damped Λ not finite",
                        row.label
                    );
                    if c.regularized {
                        row.regularized += 1;
                    }
                }
            }
            rows.push(row);
        }
    }
    println!(
        "| chains | cases | worst κ(A) | worst ABA∘RNEA error (κ ≤ 1e7) | worst error (all) | damped Λ regularised |"
    );
    println!("|---|---|---|---|---|---|");
    for r in &rows {
        let below = if r.worst_error_below_limit > 0.0 || r.worst_condition <= CONDITION_LIMIT {
            format!("{:.1e}", r.worst_error_below_limit)
        } else {
            "—".to_string()
        };
        println!(
            "| {} | {} | {:.1e} | {below} | {:.1e} | {} of {} |",
            r.label, r.cases, r.worst_condition, r.worst_error, r.regularized, r.cases
        );
    }
}

fn finite<S: nalgebra::RawStorage<f64, nalgebra::Dyn, nalgebra::Dyn>>(
    m: &nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, S>,
) -> bool {
    m.iter().all(|v| v.is_finite())
}
