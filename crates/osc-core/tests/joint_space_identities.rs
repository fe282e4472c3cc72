//! Identities between the core joint-space algorithms (chapter 3) and the kinematics they use
//! (chapter 2), on random serial chains of 1–30 joints (random joint types and axes, including
//! non-axis-aligned ones, random placements and physically valid inertias), random trees, and a
//! tree with two branches off joint 1.
//!
//! * RNEA(q, q̇, q̈) = A q̈ + b + g (eq. 3.13) with A from CRBA, b from RNEA without gravity and
//!   g from the composite-COM pass; ABA inverts RNEA.
//! * CRBA = Σ m_i J_viᵀ J_vi + J_ωiᵀ I_Ci J_ωi (eq. 3.12).
//! * The LᵀDL solves equal a dense Cholesky solve, and Lᵀ D L = A.
//! * g = RNEA(q, 0, 0) = ∇U (eq. 3.21–3.22), T = ½ q̇ᵀ A q̇ (eq. 3.5).
//! * J0, J̇q̇, ∂J/∂q and the COM Jacobians against finite differences of forward kinematics.
//! * Rotor inertia adds diag(G²J_m) to A and keeps ABA and RNEA inverse to each other.
//!
//! Run with `--nocapture` to see the worst errors observed.

use std::cell::RefCell;
use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Vector3};
use osc_core::dynamics::ltdl::{ltdl_solve_l_columns, ltdl_solve_lt_columns};
use osc_core::dynamics::mass_matrix_sum::mass_matrix_from_com_jacobians;
use osc_core::dynamics::{
    coriolis_centrifugal, forward_dynamics, gravity_torques, inverse_dynamics, kinetic_energy,
    ltdl_factor, ltdl_solve, ltdl_solve_columns, mass_matrix, nonlinear_effects, potential_energy,
};
use osc_core::kinematics::{
    com_jacobians, frame_jacobian, frame_jacobian_dot_qdot, frame_pose, point_jacobian,
    point_jacobian_derivatives,
};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{FrameId, Model};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

// ---------------------------------------------------------------------------------------------
// Property-test driver that reports the worst error of a run.

/// Named error ratios observed in one case.
type Errors = Vec<(&'static str, f64)>;

/// Runs `test` on `cases` values of `strategy`; `test` returns the error ratios it observed,
/// each reported as the worst over the run.
fn run_property<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<Errors, TestCaseError>,
) {
    let worst: RefCell<Errors> = RefCell::new(Vec::new());
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&strategy, |value| {
        let errors = test(value)?;
        let mut worst = worst.borrow_mut();
        for (label, e) in errors {
            match worst.iter_mut().find(|(l, _)| *l == label) {
                Some((_, w)) => *w = w.max(e),
                None => worst.push((label, e)),
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    for (label, e) in worst.borrow().iter() {
        eprintln!("{name} [{label}]: worst relative error {e:.3e}");
    }
}

fn ensure(ok: bool, message: impl FnOnce() -> String) -> Result<(), TestCaseError> {
    if ok {
        Ok(())
    } else {
        Err(TestCaseError::fail(message()))
    }
}

// ---------------------------------------------------------------------------------------------
// Random robots.

/// Parameters per joint, each in [−1, 1] (see `build_robot`).
const PARAMS: usize = 36;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// Serial chain.
    Chain,
    /// The parent of body i is any earlier body (or the base for body 0).
    Tree,
    /// Two branches off joint 1 (body 0): bodies 1, 3, 5, … and 2, 4, 6, ….
    TwoBranches,
}

impl Shape {
    fn parent(self, i: usize, choice: f64) -> Option<usize> {
        match (self, i) {
            (_, 0) => None,
            (Shape::Chain, _) => Some(i - 1),
            (Shape::Tree, _) => Some((((choice + 1.0) / 2.0 * i as f64) as usize).min(i - 1)),
            (Shape::TwoBranches, _) => Some(i.saturating_sub(2)),
        }
    }
}

struct Robot {
    model: Model,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// The link-side rotor inertia each joint gets when armature is on.
    armature: Vec<f64>,
}

fn unit(v: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n < 0.1 { fallback } else { v / n }
}

/// Rotation from axis p[0..3] and angle π p[3].
fn random_rotation(p: &[f64]) -> Matrix3<f64> {
    let axis = unit(Vector3::new(p[0], p[1], p[2]), Vector3::z());
    Transform::rotation_about(&axis, PI * p[3])
}

/// A physically valid inertia: mass in [0.1, 3], COM within 0.3 of the origin, the principal
/// moments of a solid box of sides in [0.05, 0.55], principal axes rotated at random.
fn random_inertia(p: &[f64]) -> SpatialInertia {
    let mass = 0.1 + 1.45 * (p[0] + 1.0);
    let com = Vector3::new(p[1], p[2], p[3]) * 0.3;
    let side = |x: f64| 0.05 + 0.25 * (x + 1.0);
    let (a, b, c) = (side(p[4]), side(p[5]), side(p[6]));
    let principal = Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (mass / 12.0);
    let r = random_rotation(&p[7..11]);
    let inertia = r * Matrix3::from_diagonal(&principal) * r.transpose();
    SpatialInertia::from_com(mass, com, inertia).expect("a box inertia is physical")
}

/// Joint axis: arbitrary from p[0..3], or a coordinate axis when p[3] < −0.6.
fn random_axis(p: &[f64]) -> Vector3<f64> {
    if p[3] < -0.6 {
        match ((p[4] + 1.0) * 1.5) as usize {
            0 => Vector3::x(),
            1 => Vector3::y(),
            _ => Vector3::z(),
        }
    } else {
        unit(Vector3::new(p[0], p[1], p[2]), Vector3::z())
    }
}

/// Builds a robot from one parameter vector per joint. Layout of a joint's parameters:
/// 0 joint type (prismatic when > 0.4), 1–5 axis, 6–9 placement rotation, 10–12 placement
/// translation, 13–23 inertia, 24 q, 25 q̇, 26 q̈, 27 parent choice (trees), 28–34 placement of
/// the frame `f{i}` on body i, 35 armature. Every robot also has a frame `fixed` on the base.
fn build_robot(params: &[Vec<f64>], shape: Shape, with_armature: bool) -> Robot {
    let mut builder = ModelBuilder::new("random");
    let (mut q, mut qd, mut qdd, mut armature) = (vec![], vec![], vec![], vec![]);
    for (i, p) in params.iter().enumerate() {
        let kind = if p[0] > 0.4 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let placement = Transform::new(
            random_rotation(&p[6..10]),
            Vector3::new(p[10], p[11], p[12]) * 0.5,
        );
        let body = builder
            .add_joint(
                format!("j{i}"),
                kind,
                shape.parent(i, p[27]),
                placement,
                random_axis(&p[1..6]),
                random_inertia(&p[13..24]),
            )
            .unwrap();
        let frame = Transform::new(
            random_rotation(&p[28..32]),
            Vector3::new(p[32], p[33], p[34]) * 0.4,
        );
        builder
            .add_frame(format!("f{i}"), Some(body), frame)
            .unwrap();
        armature.push(0.5 * (p[35] + 1.0));
        if with_armature {
            builder.set_armature(body, armature[i]).unwrap();
        }
        q.push(match kind {
            JointKind::Revolute => PI * p[24],
            JointKind::Prismatic => 0.5 * p[24],
        });
        qd.push(2.0 * p[25]);
        qdd.push(3.0 * p[26]);
    }
    builder
        .add_frame(
            "fixed",
            None,
            Transform::from_translation(Vector3::new(0.1, 0.2, 0.3)),
        )
        .unwrap();
    Robot {
        model: builder.build().unwrap(),
        q,
        qd,
        qdd,
        armature,
    }
}

fn shape_strategy() -> impl Strategy<Value = Shape> {
    prop_oneof![
        2 => Just(Shape::Chain),
        1 => Just(Shape::Tree),
        1 => Just(Shape::TwoBranches),
    ]
}

/// (joint parameters, shape, armature on).
fn robot_strategy(
    joints: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = (Vec<Vec<f64>>, Shape, bool)> {
    (
        prop::collection::vec(prop::collection::vec(-1.0..1.0_f64, PARAMS), joints),
        shape_strategy(),
        any::<bool>(),
    )
}

fn robot_from((params, shape, armature): &(Vec<Vec<f64>>, Shape, bool)) -> Robot {
    build_robot(params, *shape, *armature)
}

// ---------------------------------------------------------------------------------------------
// Small helpers.

fn crba(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = model.create_data();
    mass_matrix(model, &mut data, q).unwrap().clone()
}

fn vamax(v: &DVector<f64>) -> f64 {
    v.amax()
}

fn shifted(q: &[f64], k: usize, h: f64) -> Vec<f64> {
    let mut out = q.to_vec();
    out[k] += h;
    out
}

fn along(q: &[f64], qd: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(qd).map(|(a, b)| a + h * b).collect()
}

fn frame_ids(model: &Model) -> Vec<FrameId> {
    (0..model.frames().len()).map(FrameId).collect()
}

// ---------------------------------------------------------------------------------------------
// Equation of motion, ABA, CRBA.

#[test]
fn rnea_equals_a_qdd_plus_b_plus_g() {
    run_property("RNEA = A q̈ + b + g", 128, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let m = &r.model;
        let mut data = m.create_data();
        let tau = inverse_dynamics(m, &mut data, &r.q, &r.qd, &r.qdd)
            .unwrap()
            .clone();
        let a = crba(m, &r.q);
        let b = coriolis_centrifugal(m, &mut data, &r.q, &r.qd)
            .unwrap()
            .clone();
        let g = gravity_torques(m, &mut data, &r.q).unwrap().clone();
        let nle = nonlinear_effects(m, &mut data, &r.q, &r.qd)
            .unwrap()
            .clone();
        let aq = &a * DVector::from_column_slice(&r.qdd);
        let scale = vamax(&tau).max(vamax(&aq)).max(vamax(&b)).max(vamax(&g));
        let e = (&tau - (&aq + &b + &g)).amax() / scale;
        ensure(e < 1e-10, || format!("RNEA {tau} ≠ A q̈ + b + g"))?;
        let e2 = (&nle - (&b + &g)).amax() / scale;
        ensure(e2 < 1e-10, || format!("nonlinear_effects {nle} ≠ b + g"))?;
        Ok(vec![
            ("RNEA − (A q̈ + b + g)", e),
            ("nonlinear_effects − (b + g)", e2),
        ])
    });
}

#[test]
fn aba_inverts_rnea() {
    run_property(
        "ABA(q, q̇, RNEA(q, q̇, q̈)) = q̈",
        128,
        robot_strategy(1..=30),
        |case| {
            let r = robot_from(&case);
            let m = &r.model;
            let mut data = m.create_data();
            let tau = inverse_dynamics(m, &mut data, &r.q, &r.qd, &r.qdd)
                .unwrap()
                .clone();
            let qdd = forward_dynamics(m, &mut data, &r.q, &r.qd, tau.as_slice())
                .unwrap()
                .clone();
            let expected = DVector::from_column_slice(&r.qdd);
            // The error of a linear solve grows with cond(A): measure it against
            // cond(A) ε |q̈|, and also in torque space.
            let a = crba(m, &r.q);
            let eig = a.clone().symmetric_eigenvalues();
            let cond = eig.max() / eig.min();
            let e_raw = (&qdd - &expected).amax() / vamax(&expected).max(1e-12);
            let e = e_raw / cond;
            ensure(e < 1e-12, || {
                format!("ABA q̈ = {qdd} ≠ {expected} (cond {cond:.2e})")
            })?;
            let tau_back = inverse_dynamics(m, &mut data, &r.q, &r.qd, qdd.as_slice())
                .unwrap()
                .clone();
            let e_tau = (&tau_back - &tau).amax() / vamax(&tau).max(1e-12);
            ensure(e_tau < 1e-9, || {
                format!("RNEA(ABA(τ)) = {tau_back} ≠ τ = {tau}")
            })?;
            Ok(vec![
                ("q̈ error / (cond(A) |q̈|)", e),
                ("q̈ error / |q̈|", e_raw),
                ("torque residual", e_tau),
            ])
        },
    );
}

#[test]
fn crba_equals_sum_of_link_terms() {
    run_property("CRBA = eq. 3.12", 128, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let n = r.model.dof();
        let mut data = r.model.create_data();
        let mut sum = DMatrix::zeros(n, n);
        mass_matrix_from_com_jacobians(&r.model, &mut data, &r.q, &mut sum).unwrap();
        let a = crba(&r.model, &r.q);
        let e = (&a - &sum).amax() / a.amax();
        ensure(e < 1e-12, || format!("CRBA {a} ≠ eq. 3.12 {sum}"))?;
        ensure((&a - a.transpose()).amax() == 0.0, || {
            "CRBA not symmetric".into()
        })?;
        Ok(vec![("CRBA − eq. 3.12", e)])
    });
}

#[test]
fn rotor_inertia_adds_to_the_diagonal_only() {
    run_property(
        "A(armature) − A = diag(armature)",
        128,
        (
            prop::collection::vec(prop::collection::vec(-1.0..1.0_f64, PARAMS), 1..=30),
            shape_strategy(),
        ),
        |(params, shape)| {
            let with = build_robot(&params, shape, true);
            let without = build_robot(&params, shape, false);
            let diff = crba(&with.model, &with.q) - crba(&without.model, &without.q);
            let expected = DMatrix::from_diagonal(&DVector::from_column_slice(&with.armature));
            let e = (&diff - &expected).amax() / crba(&without.model, &with.q).amax();
            ensure(e < 1e-13, || {
                format!("A difference {diff} ≠ diag(armature)")
            })?;
            // Γ changes by diag(armature) q̈ only; b and g do not see the rotors.
            let mut d1 = with.model.create_data();
            let mut d2 = without.model.create_data();
            let t1 = inverse_dynamics(&with.model, &mut d1, &with.q, &with.qd, &with.qdd)
                .unwrap()
                .clone();
            let t2 = inverse_dynamics(&without.model, &mut d2, &with.q, &with.qd, &with.qdd)
                .unwrap()
                .clone();
            let rotor = expected * DVector::from_column_slice(&with.qdd);
            let e2 = (&t1 - &t2 - &rotor).amax() / vamax(&t1).max(vamax(&t2));
            ensure(e2 < 1e-12, || {
                format!("RNEA rotor term {} ≠ {rotor}", &t1 - &t2)
            })?;
            Ok(vec![("A difference", e), ("RNEA rotor term", e2)])
        },
    );
}

// ---------------------------------------------------------------------------------------------
// LᵀDL.

#[test]
fn ltdl_solves_match_dense_cholesky() {
    run_property(
        "LᵀDL vs Cholesky",
        128,
        (
            robot_strategy(1..=30),
            prop::collection::vec(-1.0..1.0_f64, 30 * 4),
        ),
        |(case, rhs)| {
            let r = robot_from(&case);
            let m = &r.model;
            let n = m.dof();
            let mut data = m.create_data();
            let a = mass_matrix(m, &mut data, &r.q).unwrap().clone();
            ltdl_factor(m, &mut data).unwrap();
            let chol = a.clone().cholesky().expect("A is positive definite");
            let eig = a.clone().symmetric_eigenvalues();
            let cond = eig.max() / eig.min();
            // The factor itself: Lᵀ D L = A, L unit lower triangular from data.ltdl.
            let h = &data.ltdl;
            let mut l = DMatrix::identity(n, n);
            let mut d = DMatrix::zeros(n, n);
            for i in 0..n {
                d[(i, i)] = h[(i, i)];
                for j in 0..i {
                    l[(i, j)] = h[(i, j)];
                }
            }
            let e_factor = (l.transpose() * &d * &l - &a).amax() / a.amax();
            ensure(e_factor < 1e-12, || {
                format!("Lᵀ D L ≠ A (error {e_factor:.2e})")
            })?;
            // One right-hand side.
            let b = DVector::from_column_slice(&rhs[..n]);
            let mut x = b.clone();
            ltdl_solve(m, &data, x.as_mut_slice()).unwrap();
            let x_ref = chol.solve(&b);
            let e1 = (&x - &x_ref).amax() / (vamax(&x_ref) * cond);
            ensure(e1 < 1e-12, || format!("ltdl_solve {x} ≠ {x_ref}"))?;
            // Three columns.
            let bm = DMatrix::from_column_slice(n, 3, &rhs[n..4 * n]);
            let mut xm = bm.clone();
            ltdl_solve_columns(m, &data, &mut xm).unwrap();
            let xm_ref = chol.solve(&bm);
            let e2 = (&xm - &xm_ref).amax() / (xm_ref.amax() * cond);
            ensure(e2 < 1e-12, || format!("ltdl_solve_columns {xm} ≠ {xm_ref}"))?;
            // Half solves: (L⁻ᵀ B)ᵀ D⁻¹ (L⁻ᵀ B) = Bᵀ A⁻¹ B.
            let mut y = bm.clone();
            ltdl_solve_lt_columns(m, &data, &mut y).unwrap();
            let mut dy = y.clone();
            for i in 0..n {
                for c in 0..3 {
                    dy[(i, c)] /= data.ltdl[(i, i)];
                }
            }
            let gram = y.transpose() * &dy;
            let gram_ref = bm.transpose() * &xm_ref;
            let e3 = (&gram - &gram_ref).amax() / (gram_ref.amax() * cond);
            ensure(e3 < 1e-12, || {
                format!("(L⁻ᵀB)ᵀ D⁻¹ (L⁻ᵀB) {gram} ≠ Bᵀ A⁻¹ B {gram_ref}")
            })?;
            // L⁻¹ undoes L.
            let mut z = &l * &bm;
            ltdl_solve_l_columns(m, &data, &mut z).unwrap();
            let e4 = (&z - &bm).amax() / bm.amax().max(1e-12);
            ensure(e4 < 1e-9, || format!("L⁻¹ L B ≠ B (error {e4:.2e})"))?;
            Ok(vec![
                ("LᵀDL − A", e_factor),
                ("ltdl_solve / cond", e1),
                ("ltdl_solve_columns / cond", e2),
                ("half solves / cond", e3),
                ("L⁻¹ L", e4),
            ])
        },
    );
}

// ---------------------------------------------------------------------------------------------
// Gravity and energies.

#[test]
fn gravity_is_rnea_at_rest_and_the_gradient_of_the_potential() {
    run_property(
        "g = RNEA(q, 0, 0) = ∇U",
        128,
        (
            robot_strategy(1..=30),
            prop::array::uniform3(-10.0..10.0_f64),
        ),
        |(case, gravity)| {
            let r = robot_from(&case);
            let m = r
                .model
                .clone()
                .with_gravity(Vector3::from(gravity))
                .unwrap();
            let n = m.dof();
            let mut data = m.create_data();
            let g = gravity_torques(&m, &mut data, &r.q).unwrap().clone();
            let zeros = vec![0.0; n];
            let rest = inverse_dynamics(&m, &mut data, &r.q, &zeros, &zeros)
                .unwrap()
                .clone();
            let scale = vamax(&g).max(1e-9);
            let e1 = (&g - &rest).amax() / scale;
            ensure(e1 < 1e-11, || format!("g {g} ≠ RNEA(q, 0, 0) {rest}"))?;
            let h = 1e-5;
            let grad = DVector::from_iterator(
                n,
                (0..n).map(|k| {
                    let up = potential_energy(&m, &mut data, &shifted(&r.q, k, h)).unwrap();
                    let down = potential_energy(&m, &mut data, &shifted(&r.q, k, -h)).unwrap();
                    (up - down) / (2.0 * h)
                }),
            );
            let e2 = (&g - &grad).amax() / scale;
            ensure(e2 < 1e-6, || format!("g {g} ≠ ∇U {grad}"))?;
            Ok(vec![("g − RNEA(q, 0, 0)", e1), ("g − FD ∇U", e2)])
        },
    );
}

#[test]
fn kinetic_energy_is_the_quadratic_form_of_a() {
    run_property("T = ½ q̇ᵀ A q̇", 128, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let mut data = r.model.create_data();
        let t = kinetic_energy(&r.model, &mut data, &r.q, &r.qd).unwrap();
        let qd = DVector::from_column_slice(&r.qd);
        let expected = 0.5 * qd.dot(&(crba(&r.model, &r.q) * &qd));
        let e = (t - expected).abs() / expected.abs().max(1e-12);
        ensure(e < 1e-12, || format!("T = {t} ≠ ½ q̇ᵀ A q̇ = {expected}"))?;
        Ok(vec![("T − ½ q̇ᵀAq̇", e)])
    });
}

// ---------------------------------------------------------------------------------------------
// Jacobians against finite differences of forward kinematics.

/// log(R_plus R_minusᵀ) / (2h): the angular velocity that turns R_minus into R_plus.
///
/// The logarithm is taken as θ u with sin θ u = vee(R − Rᵀ)/2 and cos θ = (tr R − 1)/2,
/// θ = atan2(sin, cos): accurate for the tiny angles of a finite difference, where the acos of
/// the trace (as in `Rotation3::scaled_axis`) loses half the digits.
fn rotation_rate(plus: &Matrix3<f64>, minus: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let r = plus * minus.transpose();
    let sin_axis = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let sin = sin_axis.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    if sin == 0.0 {
        return Vector3::zeros();
    }
    sin_axis * (sin.atan2(cos) / sin) / (2.0 * h)
}

#[test]
fn frame_jacobian_matches_finite_differences_of_forward_kinematics() {
    run_property("J0 vs FD of FK", 96, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let m = &r.model;
        let n = m.dof();
        let mut data = m.create_data();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for frame in frame_ids(m) {
            let j = frame_jacobian(m, &mut data, &r.q, frame).unwrap().clone();
            let mut fd = Matrix6xX::zeros(n);
            for k in 0..n {
                let up = frame_pose(m, &mut data, &shifted(&r.q, k, h), frame).unwrap();
                let down = frame_pose(m, &mut data, &shifted(&r.q, k, -h), frame).unwrap();
                let v = (up.translation - down.translation) / (2.0 * h);
                let w = rotation_rate(&up.rotation, &down.rotation, h);
                fd.fixed_view_mut::<3, 1>(0, k).copy_from(&v);
                fd.fixed_view_mut::<3, 1>(3, k).copy_from(&w);
            }
            let e = (&j - &fd).amax() / j.amax().max(1.0);
            ensure(e < 1e-6, || format!("frame {}: J0 {j} ≠ FD {fd}", frame.0))?;
            worst = worst.max(e);
        }
        Ok(vec![("J0 − FD", worst)])
    });
}

#[test]
fn jacobian_dot_qdot_matches_finite_differences_along_qdot() {
    run_property(
        "J̇q̇ vs (J(q + h q̇) − J(q − h q̇)) q̇ / 2h",
        96,
        robot_strategy(1..=30),
        |case| {
            let r = robot_from(&case);
            let m = &r.model;
            let mut data = m.create_data();
            let h = 1e-6;
            let qd = DVector::from_column_slice(&r.qd);
            let mut worst: f64 = 0.0;
            for frame in frame_ids(m) {
                let jdqd = frame_jacobian_dot_qdot(m, &mut data, &r.q, &r.qd, frame).unwrap();
                let up = frame_jacobian(m, &mut data, &along(&r.q, &r.qd, h), frame)
                    .unwrap()
                    .clone();
                let down = frame_jacobian(m, &mut data, &along(&r.q, &r.qd, -h), frame)
                    .unwrap()
                    .clone();
                let fd = (up - down) * &qd / (2.0 * h);
                let j = frame_jacobian(m, &mut data, &r.q, frame).unwrap();
                let scale = (j * &qd).amax().powi(2).max(fd.amax()).max(1e-9);
                let e = fd
                    .iter()
                    .zip(jdqd.iter())
                    .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
                    / scale;
                ensure(e < 1e-6, || {
                    format!("frame {}: J̇q̇ {jdqd} ≠ FD {fd}", frame.0)
                })?;
                worst = worst.max(e);
            }
            Ok(vec![("J̇q̇ − FD", worst)])
        },
    );
}

#[test]
fn point_jacobian_derivatives_match_finite_differences() {
    run_property(
        "∂J/∂q vs FD",
        96,
        (
            robot_strategy(1..=30),
            0.0..1.0_f64,
            prop::array::uniform3(-0.5..0.5_f64),
        ),
        |(case, body_choice, point)| {
            let r = robot_from(&case);
            let m = &r.model;
            let n = m.dof();
            let body = ((body_choice * n as f64) as usize).min(n - 1);
            let point = Vector3::from(point);
            let mut data = m.create_data();
            let mut analytic = vec![Matrix6xX::zeros(n); n];
            point_jacobian_derivatives(m, &mut data, &r.q, body, &point, &mut analytic).unwrap();
            let h = 1e-6;
            let j = point_jacobian(m, &mut data, &r.q, Some(body), &point)
                .unwrap()
                .clone();
            let scale = j.amax().max(1.0);
            let mut worst: f64 = 0.0;
            for (k, dj) in analytic.iter().enumerate() {
                let up = point_jacobian(m, &mut data, &shifted(&r.q, k, h), Some(body), &point)
                    .unwrap()
                    .clone();
                let down = point_jacobian(m, &mut data, &shifted(&r.q, k, -h), Some(body), &point)
                    .unwrap()
                    .clone();
                let fd = (up - down) / (2.0 * h);
                let e = (dj - &fd).amax() / scale;
                ensure(e < 1e-6, || format!("∂J/∂q_{k} {dj} ≠ FD {fd}"))?;
                worst = worst.max(e);
            }
            Ok(vec![("∂J/∂q − FD", worst)])
        },
    );
}

#[test]
fn com_jacobians_match_finite_differences_of_the_centres_of_mass() {
    run_property("COM Jacobians vs FD", 96, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let m = &r.model;
        let n = m.dof();
        let mut data = m.create_data();
        let h = 1e-6;
        let com_pose = |data: &mut osc_core::Data, q: &[f64], i: usize| {
            osc_core::kinematics::forward_kinematics(m, data, q).unwrap();
            let pose = data.body_poses[i];
            (pose.transform_point(&m.inertia(i).com()), pose.rotation)
        };
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let j = com_jacobians(m, &mut data, &r.q, i).unwrap().clone();
            let mut fd = Matrix6xX::zeros(n);
            for k in 0..n {
                let (pu, ru) = com_pose(&mut data, &shifted(&r.q, k, h), i);
                let (pd, rd) = com_pose(&mut data, &shifted(&r.q, k, -h), i);
                fd.fixed_view_mut::<3, 1>(0, k)
                    .copy_from(&((pu - pd) / (2.0 * h)));
                fd.fixed_view_mut::<3, 1>(3, k)
                    .copy_from(&rotation_rate(&ru, &rd, h));
            }
            let e = (&j - &fd).amax() / j.amax().max(1.0);
            ensure(e < 1e-6, || format!("body {i}: COM Jacobian {j} ≠ FD {fd}"))?;
            worst = worst.max(e);
        }
        Ok(vec![("COM Jacobian − FD", worst)])
    });
}
