//! ∂A/∂q, the Christoffel symbols and the B / C forms of b(q, q̇) (§3.2, eq. 3.12–3.22, 4.12–4.15).
//!
//! Oracles: the closed forms of the RP manipulator of §3.2 Example 1, central finite
//! differences of the composite rigid body algorithm, the recursive Newton–Euler algorithm
//! (b = RNEA(q, q̇, 0) without gravity) and the skew symmetry of Ȧ − 2C(q, q̇). Run with
//! `--nocapture` to see the worst errors observed.

mod support;

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use osc_core::dynamics::christoffel::{
    ChristoffelWorkspace, centrifugal_coefficients, christoffel_symbols,
    coriolis_centrifugal_coefficients, coriolis_coefficients, coriolis_matrix, coriolis_pair_count,
    velocity_product_count, velocity_products, velocity_products_full, velocity_squares,
};
use osc_core::dynamics::mass_matrix_derivative::{
    MassMatrixDerivativeWorkspace, mass_matrix_derivatives, mass_matrix_time_derivative,
};
use osc_core::dynamics::mass_matrix_sum::mass_matrix_from_com_jacobians;
use osc_core::dynamics::{coriolis_centrifugal, gravity_torques, mass_matrix, nonlinear_effects};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Model, OscError};
use proptest::prelude::*;
use support::bodies::box_moments;
use support::counting_allocator::{CountingAllocator, allocations_during};
use support::dynamics::mass_matrix_of;
use support::finite_difference::{along, shifted};
use support::property::{ensure, run_property};
use support::random_robot::{BODY_PARAMS, Joints, RobotSpec, Topology, joint_params, random_robot};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// ---------------------------------------------------------------------------------------------
// Error measure.

/// max |a − b| / max(scale, tiny).
fn relative_error(a: &DMatrix<f64>, b: &DMatrix<f64>, scale: f64) -> f64 {
    (a - b).amax() / scale.max(1e-300)
}

// ---------------------------------------------------------------------------------------------
// Random robots (support::random_robot).

/// A PUMA-like 6R arm: modified-DH twists 0, −π/2, 0, −π/2, π/2, −π/2 with random lengths and
/// offsets, z joint axes.
const PUMA_LIKE: RobotSpec = RobotSpec {
    joints: Joints::PumaLike,
    ..CHAIN
};

/// Random serial chains of revolute and prismatic joints with arbitrary axes.
const CHAIN: RobotSpec = RobotSpec {
    topology: Topology::Chain,
    joints: Joints::Random,
    frames: false,
    armature: false,
};

/// Random trees (the parent of body i is any earlier body or the base), mixed joints.
const TREE: RobotSpec = RobotSpec {
    topology: Topology::Tree,
    ..CHAIN
};

fn robot_strategy(joints: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Vec<Vec<f64>>> {
    joint_params(BODY_PARAMS, joints)
}

// ---------------------------------------------------------------------------------------------
// Helpers on the algorithms.

/// Central differences (A(q + h e_k) − A(q − h e_k)) / 2h of CRBA.
fn crba_partials_fd(model: &Model, q: &[f64], h: f64) -> Vec<DMatrix<f64>> {
    (0..q.len())
        .map(|k| {
            (mass_matrix_of(model, &shifted(q, k, h)) - mass_matrix_of(model, &shifted(q, k, -h)))
                / (2.0 * h)
        })
        .collect()
}

fn analytic_partials(model: &Model, q: &[f64]) -> Vec<DMatrix<f64>> {
    let n = model.dof();
    let mut data = model.create_data();
    let mut ws = MassMatrixDerivativeWorkspace::new(model);
    let mut out = vec![DMatrix::zeros(n, n); n];
    mass_matrix_derivatives(model, &mut data, &mut ws, q, &mut out).unwrap();
    out
}

/// Worst of max|∂A_k − FD_k| / max(max_k |FD_k|, |A|).
fn partials_error(model: &Model, q: &[f64]) -> f64 {
    let analytic = analytic_partials(model, q);
    let fd = crba_partials_fd(model, q, 1e-5);
    let scale = fd
        .iter()
        .map(|m| m.amax())
        .fold(mass_matrix_of(model, q).amax(), f64::max);
    analytic
        .iter()
        .zip(&fd)
        .map(|(a, f)| relative_error(a, f, scale))
        .fold(0.0, f64::max)
}

/// b = B[q̇q̇] + C[q̇²] (eq. 3.16) and b = B_full[q̇q̇] (eq. 4.12) from this crate's functions.
fn christoffel_b(model: &Model, q: &[f64], qd: &[f64]) -> (DVector<f64>, DVector<f64>) {
    let n = model.dof();
    let mut data = model.create_data();
    let mut ws = ChristoffelWorkspace::new(model);
    let mut b = DMatrix::zeros(n, coriolis_pair_count(n));
    let mut c = DMatrix::zeros(n, n);
    let mut full = DMatrix::zeros(n, velocity_product_count(n));
    coriolis_coefficients(model, &mut data, &mut ws, q, &mut b).unwrap();
    centrifugal_coefficients(model, &mut data, &mut ws, q, &mut c).unwrap();
    coriolis_centrifugal_coefficients(model, &mut data, &mut ws, q, &mut full).unwrap();
    let mut pairs = DVector::zeros(coriolis_pair_count(n));
    let mut squares = DVector::zeros(n);
    let mut all = DVector::zeros(velocity_product_count(n));
    velocity_products(qd, pairs.as_mut_slice()).unwrap();
    velocity_squares(qd, squares.as_mut_slice()).unwrap();
    velocity_products_full(qd, all.as_mut_slice()).unwrap();
    (b * pairs + c * squares, full * all)
}

fn rnea_b(model: &Model, q: &[f64], qd: &[f64]) -> DVector<f64> {
    let mut data = model.create_data();
    coriolis_centrifugal(model, &mut data, q, qd)
        .unwrap()
        .clone()
}

// ---------------------------------------------------------------------------------------------
// §3.2 Example 1: the RP manipulator.

/// Parameters of the RP arm.
#[derive(Debug, Clone, Copy)]
struct Rp {
    m1: f64,
    l1: f64,
    i1: Vector3<f64>,
    m2: f64,
    i2: Vector3<f64>,
    g0: f64,
}

/// The RP manipulator of Figure 3.5. Joint 1 turns about z0 at the base origin; the body frame
/// of link 1 is R0 turned by q1, with the COM of link 1 at (l1, 0, 0). Joint 2 slides along the
/// x axis of link 1 (the rotated x axis), from the origin, so the origin of link 2 — where its
/// COM sits — is at distance q2 from axis 1: p_C1 = (l1 c1, l1 s1, 0), p_C2 = (q2 c1, q2 s1, 0)
/// as in the notes. The notes give I_C1, I_C2 diagonal in axes parallel to R0; here they are
/// diagonal in the link frames, which turn about z: the two agree at q1 = 0 and, since both
/// links only turn about z (J_ω = [z 0]), only I_zz enters A, which the turn about z leaves
/// unchanged. Gravity is (0, −g0, 0) as in the notes (g0 along −y0), not the crate's default.
fn rp_model(p: &Rp) -> Model {
    let mut b = ModelBuilder::new("rp");
    let link1 = SpatialInertia::from_com(
        p.m1,
        Vector3::new(p.l1, 0.0, 0.0),
        Matrix3::from_diagonal(&p.i1),
    )
    .unwrap();
    let link2 =
        SpatialInertia::from_com(p.m2, Vector3::zeros(), Matrix3::from_diagonal(&p.i2)).unwrap();
    let j1 = b
        .add_joint(
            "joint1",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::z(),
            link1,
        )
        .unwrap();
    b.add_joint(
        "joint2",
        JointKind::Prismatic,
        Some(j1),
        Transform::identity(),
        Vector3::x(),
        link2,
    )
    .unwrap();
    b.set_gravity_acceleration(Vector3::new(0.0, -p.g0, 0.0))
        .unwrap();
    b.build().unwrap()
}

fn rp_strategy() -> impl Strategy<Value = (Rp, [f64; 2], [f64; 2])> {
    (
        (0.1..5.0_f64, 0.1..2.0_f64, 0.1..5.0_f64, 1.0..20.0_f64),
        prop::array::uniform3(0.05..1.0_f64),
        prop::array::uniform3(0.05..1.0_f64),
        (-PI..PI, -2.0..2.0_f64),
        prop::array::uniform2(-3.0..3.0_f64),
    )
        .prop_map(|((m1, l1, m2, g0), s1, s2, (q1, q2), qd)| {
            let p = Rp {
                m1,
                l1,
                i1: box_moments(m1, s1),
                m2,
                i2: box_moments(m2, s2),
                g0,
            };
            (p, [q1, q2], qd)
        })
}

#[test]
fn rp_manipulator_matches_example_1() {
    run_property("RP example 1", 256, rp_strategy(), |(p, q, qd)| {
        let model = rp_model(&p);
        let mut data = model.create_data();
        let mut ws = ChristoffelWorkspace::new(&model);
        let (s1, c1) = q[0].sin_cos();
        let q2 = q[1];
        let a11 = p.m1 * p.l1 * p.l1 + p.i1.z + p.m2 * q2 * q2 + p.i2.z;
        let a_expected = DMatrix::from_row_slice(2, 2, &[a11, 0.0, 0.0, p.m2]);
        let b_expected = DMatrix::from_row_slice(2, 1, &[2.0 * p.m2 * q2, 0.0]);
        let c_expected = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, -p.m2 * q2, 0.0]);
        let g_expected = DVector::from_vec(vec![
            (p.m1 * p.l1 + p.m2 * q2) * p.g0 * c1,
            p.m2 * p.g0 * s1,
        ]);
        // b = [2 m2 q2 q̇1 q̇2; −m2 q2 q̇1²] (the notes' "Vector b").
        let bias_expected = DVector::from_vec(vec![
            2.0 * p.m2 * q2 * qd[0] * qd[1],
            -p.m2 * q2 * qd[0] * qd[0],
        ]);
        let scale_a = a_expected.amax();
        let mut worst: f64 = 0.0;

        let a_crba = mass_matrix(&model, &mut data, &q).unwrap().clone();
        let mut a_sum = DMatrix::zeros(2, 2);
        mass_matrix_from_com_jacobians(&model, &mut data, &q, &mut a_sum).unwrap();
        for (name, a) in [("CRBA", &a_crba), ("eq. 3.12", &a_sum)] {
            let e = relative_error(a, &a_expected, scale_a);
            ensure(e < 1e-12, || format!("{name} A = {a} ≠ {a_expected}"))?;
            worst = worst.max(e);
        }

        let mut b = DMatrix::zeros(2, 1);
        let mut c = DMatrix::zeros(2, 2);
        coriolis_coefficients(&model, &mut data, &mut ws, &q, &mut b).unwrap();
        centrifugal_coefficients(&model, &mut data, &mut ws, &q, &mut c).unwrap();
        let scale_bc = p.m2 * (1.0 + q2.abs());
        let e = relative_error(&b, &b_expected, scale_bc);
        ensure(e < 1e-10, || format!("B = {b} ≠ {b_expected}"))?;
        worst = worst.max(e);
        let e = relative_error(&c, &c_expected, scale_bc);
        ensure(e < 1e-10, || format!("C = {c} ≠ {c_expected}"))?;
        worst = worst.max(e);
        // The only non-zero a_ijk is a_112 = 2 m2 q2, so b_1,12 = m2 q2, b_2,11 = −m2 q2.
        let b112 = ws.symbol(0, 0, 1).unwrap();
        let b211 = ws.symbol(1, 0, 0).unwrap();
        ensure((b112 - p.m2 * q2).abs() < 1e-10 * scale_bc, || {
            format!("b_1,12 = {b112}")
        })?;
        ensure((b211 + p.m2 * q2).abs() < 1e-10 * scale_bc, || {
            format!("b_2,11 = {b211}")
        })?;

        let g = gravity_torques(&model, &mut data, &q).unwrap().clone();
        let scale_g = (p.m1 * p.l1 + p.m2 * (1.0 + q2.abs())) * p.g0;
        let e = (&g - &g_expected).amax() / scale_g;
        ensure(e < 1e-12, || format!("g = {g} ≠ {g_expected}"))?;
        worst = worst.max(e);

        let (b_split, b_full) = christoffel_b(&model, &q, &qd);
        let b_rnea = rnea_b(&model, &q, &qd);
        let scale_b = p.m2 * (1.0 + q2.abs()) * (qd[0] * qd[0] + qd[1] * qd[1]).max(1e-3);
        for (name, b) in [
            ("B[q̇q̇] + C[q̇²]", &b_split),
            ("B_full[q̇q̇]", &b_full),
            ("RNEA", &b_rnea),
        ] {
            let e = (b - &bias_expected).amax() / scale_b;
            ensure(e < 1e-10, || format!("{name}: b = {b} ≠ {bias_expected}"))?;
            worst = worst.max(e);
        }
        // The full equation of motion at q̈ = 0: b + g.
        let bg = nonlinear_effects(&model, &mut data, &q, &qd)
            .unwrap()
            .clone();
        let e = (&bg - &bias_expected - &g_expected).amax() / (scale_b + scale_g);
        ensure(e < 1e-10, || format!("b + g = {bg}"))?;
        Ok(worst.max(e))
    });
}

// ---------------------------------------------------------------------------------------------
// ∂A/∂q against finite differences of CRBA.

#[test]
fn mass_matrix_derivatives_match_finite_differences_on_puma_like_arm() {
    run_property(
        "∂A/∂q vs FD, PUMA-like 6R",
        64,
        robot_strategy(6..=6),
        |params| {
            let robot = random_robot(&params, PUMA_LIKE);
            let e = partials_error(&robot.model, &robot.q);
            ensure(e < 1e-6, || format!("relative error {e:.3e}"))?;
            Ok(e)
        },
    );
}

#[test]
fn mass_matrix_derivatives_match_finite_differences_with_prismatic_joints() {
    run_property(
        "∂A/∂q vs FD, random RP chains (arbitrary axes)",
        64,
        robot_strategy(1..=16),
        |params| {
            let robot = random_robot(&params, CHAIN);
            let e = partials_error(&robot.model, &robot.q);
            ensure(e < 1e-6, || format!("relative error {e:.3e}"))?;
            Ok(e)
        },
    );
}

#[test]
fn mass_matrix_derivatives_match_finite_differences_on_trees() {
    run_property(
        "∂A/∂q vs FD, random trees",
        64,
        robot_strategy(2..=12),
        |params| {
            let robot = random_robot(&params, TREE);
            let e = partials_error(&robot.model, &robot.q);
            ensure(e < 1e-6, || format!("relative error {e:.3e}"))?;
            Ok(e)
        },
    );
}

/// A massless rotor-only end link exercises the m = 0 branch (COM at the origin) and the
/// armature, which must not appear in ∂A/∂q.
#[test]
fn mass_matrix_derivatives_ignore_armature_and_handle_massless_links() {
    let mut b = ModelBuilder::new("massless end");
    let rod = SpatialInertia::from_com(
        1.0,
        Vector3::new(0.3, 0.1, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.025)),
    )
    .unwrap();
    let disc = SpatialInertia::from_com(
        0.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, 0.0)),
    )
    .unwrap();
    let j0 = b
        .add_joint(
            "a",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::z(),
            rod,
        )
        .unwrap();
    let j1 = b
        .add_joint(
            "b",
            JointKind::Revolute,
            Some(j0),
            Transform::new(
                Transform::rotation_about(&Vector3::x(), 0.7),
                Vector3::new(0.6, 0.0, 0.1),
            ),
            Vector3::new(0.0, 1.0, 1.0),
            rod,
        )
        .unwrap();
    let j2 = b
        .add_joint(
            "c",
            JointKind::Revolute,
            Some(j1),
            Transform::from_translation(Vector3::new(0.5, 0.0, 0.0)),
            Vector3::x(),
            disc,
        )
        .unwrap();
    b.set_armature(j2, 0.3).unwrap();
    b.set_armature(j0, 1.1).unwrap();
    let model = b.build().unwrap();
    let q = [0.4, -1.2, 2.1];
    let e = partials_error(&model, &q);
    eprintln!("∂A/∂q vs FD with armature and a massless link: {e:.3e}");
    assert!(e < 1e-6, "relative error {e:.3e}");
}

// ---------------------------------------------------------------------------------------------
// Christoffel forms against RNEA.

#[test]
fn christoffel_forms_of_b_match_rnea() {
    run_property(
        "B[q̇q̇] + C[q̇²], B_full[q̇q̇] vs RNEA",
        128,
        (robot_strategy(1..=16), any::<bool>()),
        |(params, tree)| {
            let robot = random_robot(&params, mixed_shape(tree));
            let (model, q, qd) = (&robot.model, &robot.q, &robot.qd);
            let (b_split, b_full) = christoffel_b(model, q, qd);
            let b_rnea = rnea_b(model, q, qd);
            // Scale: Σ_jk |b_i,jk q̇_j q̇_k|, the size of the terms that cancel, or |A| |q̇|² when
            // b vanishes (e.g. one joint, where ∂A/∂q carries rounding noise only).
            let mut data = model.create_data();
            let mut ws = ChristoffelWorkspace::new(model);
            christoffel_symbols(model, &mut data, &mut ws, q).unwrap();
            let n = model.dof();
            let qd_max = qd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let mut scale: f64 = mass_matrix_of(model, q).amax() * qd_max * qd_max + 1e-300;
            for i in 0..n {
                let mut s = 0.0;
                for j in 0..n {
                    for k in 0..n {
                        s += (ws.symbol(i, j, k).unwrap() * qd[j] * qd[k]).abs();
                    }
                }
                scale = scale.max(s);
            }
            let e1 = (&b_split - &b_rnea).amax() / scale;
            let e2 = (&b_full - &b_rnea).amax() / scale;
            ensure(e1 < 1e-10, || {
                format!("B[q̇q̇] + C[q̇²] = {b_split} ≠ RNEA {b_rnea}")
            })?;
            ensure(e2 < 1e-10, || {
                format!("B_full[q̇q̇] = {b_full} ≠ RNEA {b_rnea}")
            })?;
            // b = C(q, q̇) q̇.
            let mut c = DMatrix::zeros(n, n);
            coriolis_matrix(model, &mut data, &mut ws, q, qd, &mut c).unwrap();
            let e3 = (&c * DVector::from_column_slice(qd) - &b_rnea).amax() / scale;
            ensure(e3 < 1e-10, || format!("C(q, q̇) q̇ ≠ RNEA {b_rnea}"))?;
            // Eq. 3.14: b = Ȧ q̇ − ½ (q̇ᵀ A_qi q̇)_i, from the ∂A/∂q_k left in the workspace.
            let qdv = DVector::from_column_slice(qd);
            let mut a_dot = DMatrix::zeros(n, n);
            for (k, &qdk) in qd.iter().enumerate() {
                a_dot += ws.mass_matrix_derivative(k).unwrap() * qdk;
            }
            let b_314 = DVector::from_iterator(
                n,
                (0..n).map(|i| {
                    (&a_dot * &qdv)[i]
                        - 0.5 * qdv.dot(&(ws.mass_matrix_derivative(i).unwrap() * &qdv))
                }),
            );
            let e4 = (&b_314 - &b_rnea).amax() / scale;
            ensure(e4 < 1e-10, || {
                format!("eq. 3.14 b = {b_314} ≠ RNEA {b_rnea}")
            })?;
            // Symmetry b_i,jk = b_i,kj.
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        let (x, y) = (ws.symbol(i, j, k).unwrap(), ws.symbol(i, k, j).unwrap());
                        ensure(x == y, || {
                            format!("b_{i},{j}{k} = {x} ≠ b_{i},{k}{j} = {y}")
                        })?;
                    }
                }
            }
            Ok(e1.max(e2).max(e3).max(e4))
        },
    );
}

/// a_ii = S_iᵀ I^c_i S_i depends only on the joints strictly inside the subtree of joint i, so
/// b_i,ii = ½ a_iii = 0 and b_i,ij = b_i,ji = ½ ∂a_ii/∂q_j = 0 unless j is a strict descendant
/// of i. Note: Example 1 of the notes states "b_iii = b_iji = 0"; the second part is a misprint
/// in general (for the RP arm itself b_1,21 = b_1,12 = m2 q2 ≠ 0, as its matrix B shows): the
/// zero symbols are b_i,ij = b_i,ji with j at or before i.
#[test]
fn symbols_with_a_repeated_index_vanish_unless_j_is_below_i() {
    run_property(
        "b_i,ij = 0 for j not below i",
        64,
        (robot_strategy(1..=16), any::<bool>()),
        |(params, tree)| {
            let robot = random_robot(&params, mixed_shape(tree));
            let model = &robot.model;
            let n = model.dof();
            let mut data = model.create_data();
            let mut ws = ChristoffelWorkspace::new(model);
            christoffel_symbols(model, &mut data, &mut ws, &robot.q).unwrap();
            let scale = (0..n)
                .map(|k| ws.mass_matrix_derivative(k).unwrap().amax())
                .fold(mass_matrix_of(model, &robot.q).amax(), f64::max);
            let mut worst: f64 = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let below = j != i && model.is_ancestor(i, j);
                    let b = ws.symbol(i, i, j).unwrap();
                    if !below {
                        let e = b.abs() / scale;
                        ensure(e < 1e-13, || format!("b_{i},{i}{j} = {b} ≠ 0"))?;
                        worst = worst.max(e);
                    }
                }
            }
            Ok(worst)
        },
    );
}

// ---------------------------------------------------------------------------------------------
// Ȧ and the skew symmetry of Ȧ − 2C(q, q̇).

fn mixed_shape(tree: bool) -> RobotSpec {
    if tree { TREE } else { CHAIN }
}

fn a_dot(model: &Model, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let mut data = model.create_data();
    let mut ws = MassMatrixDerivativeWorkspace::new(model);
    let mut out = DMatrix::zeros(n, n);
    mass_matrix_time_derivative(model, &mut data, &mut ws, q, qd, &mut out).unwrap();
    out
}

#[test]
fn a_dot_minus_two_c_is_skew_symmetric() {
    run_property(
        "Ȧ − 2C(q, q̇) skew",
        128,
        (robot_strategy(1..=16), any::<bool>()),
        |(params, tree)| {
            let robot = random_robot(&params, mixed_shape(tree));
            let (model, q, qd) = (&robot.model, &robot.q, &robot.qd);
            let n = model.dof();
            let mut data = model.create_data();
            let mut ws = ChristoffelWorkspace::new(model);
            let mut c = DMatrix::zeros(n, n);
            coriolis_matrix(model, &mut data, &mut ws, q, qd, &mut c).unwrap();
            let a_dot = a_dot(model, q, qd);
            let s = &a_dot - &c * 2.0;
            // Scale: the entries of Ȧ and 2C, or |A| |q̇| when both vanish (one joint).
            let qd_max = qd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let scale = a_dot
                .amax()
                .max(2.0 * c.amax())
                .max(mass_matrix_of(model, q).amax() * qd_max);
            let e = (&s + s.transpose()).amax() / scale.max(1e-300);
            ensure(e < 1e-10, || format!("Ȧ − 2C not skew: {s}"))?;
            Ok(e)
        },
    );
}

#[test]
fn a_dot_matches_finite_differences_along_qdot() {
    run_property(
        "Ȧ vs FD (A(q + h q̇) − A(q − h q̇)) / 2h",
        128,
        (robot_strategy(1..=16), any::<bool>()),
        |(params, tree)| {
            let robot = random_robot(&params, mixed_shape(tree));
            let (model, q, qd) = (&robot.model, &robot.q, &robot.qd);
            let a_dot = a_dot(model, q, qd);
            let h = 1e-5;
            let fd = (mass_matrix_of(model, &along(q, qd, h))
                - mass_matrix_of(model, &along(q, qd, -h)))
                / (2.0 * h);
            let scale = fd.amax().max(mass_matrix_of(model, q).amax());
            let e = relative_error(&a_dot, &fd, scale);
            ensure(e < 1e-6, || format!("Ȧ = {a_dot} ≠ FD {fd}"))?;
            Ok(e)
        },
    );
}

// ---------------------------------------------------------------------------------------------
// eq. 3.12 against CRBA (the sum is the reference used above).

#[test]
fn mass_matrix_sum_matches_crba() {
    run_property(
        "eq. 3.12 vs CRBA",
        128,
        (robot_strategy(1..=20), any::<bool>()),
        |(params, tree)| {
            let robot = random_robot(&params, mixed_shape(tree));
            let n = robot.model.dof();
            let mut data = robot.model.create_data();
            let mut a = DMatrix::zeros(n, n);
            mass_matrix_from_com_jacobians(&robot.model, &mut data, &robot.q, &mut a).unwrap();
            let reference = mass_matrix_of(&robot.model, &robot.q);
            let e = relative_error(&a, &reference, reference.amax());
            ensure(e < 1e-12, || format!("eq. 3.12 {a} ≠ CRBA {reference}"))?;
            Ok(e)
        },
    );
}

// ---------------------------------------------------------------------------------------------
// No allocation, and typed errors on bad input.

#[test]
fn per_call_functions_do_not_allocate() {
    let params: Vec<Vec<f64>> = (0..7)
        .map(|i| {
            (0..BODY_PARAMS)
                .map(|k| ((i * BODY_PARAMS + k) as f64 * 0.618_034).fract() * 2.0 - 1.0)
                .collect()
        })
        .collect();
    let robot = random_robot(&params, CHAIN);
    let (model, q, qd) = (&robot.model, &robot.q, &robot.qd);
    let n = model.dof();
    let mut data = model.create_data();
    let mut ws = ChristoffelWorkspace::new(model);
    let mut derivatives = MassMatrixDerivativeWorkspace::new(model);
    let mut square = DMatrix::zeros(n, n);
    let mut partials = vec![DMatrix::zeros(n, n); n];
    let mut b = DMatrix::zeros(n, coriolis_pair_count(n));
    let mut full = DMatrix::zeros(n, velocity_product_count(n));
    let mut pairs = vec![0.0; coriolis_pair_count(n)];
    let mut all = vec![0.0; velocity_product_count(n)];
    let mut squares = vec![0.0; n];
    let count = allocations_during(|| {
        mass_matrix_from_com_jacobians(model, &mut data, q, &mut square).unwrap();
        mass_matrix_derivatives(model, &mut data, &mut derivatives, q, &mut partials).unwrap();
        mass_matrix_time_derivative(model, &mut data, &mut derivatives, q, qd, &mut square)
            .unwrap();
        christoffel_symbols(model, &mut data, &mut ws, q).unwrap();
        coriolis_coefficients(model, &mut data, &mut ws, q, &mut b).unwrap();
        centrifugal_coefficients(model, &mut data, &mut ws, q, &mut square).unwrap();
        coriolis_centrifugal_coefficients(model, &mut data, &mut ws, q, &mut full).unwrap();
        coriolis_matrix(model, &mut data, &mut ws, q, qd, &mut square).unwrap();
        velocity_products(qd, &mut pairs).unwrap();
        velocity_products_full(qd, &mut all).unwrap();
        velocity_squares(qd, &mut squares).unwrap();
    });
    assert_eq!(count, 0, "heap allocations in per-call functions");
}

#[test]
fn bad_inputs_return_typed_errors() {
    let params: Vec<Vec<f64>> = (0..3).map(|i| vec![0.1 * i as f64; BODY_PARAMS]).collect();
    let robot = random_robot(&params, CHAIN);
    let model = &robot.model;
    let n = model.dof();
    let mut data = model.create_data();
    let mut ws = ChristoffelWorkspace::new(model);
    let q = robot.q.clone();
    let qd = robot.qd.clone();
    let mut square = DMatrix::zeros(n, n);

    // Wrong q length, NaN in q and q̇.
    assert!(matches!(
        christoffel_symbols(model, &mut data, &mut ws, &q[..2]),
        Err(OscError::DimensionMismatch { argument: "q", .. })
    ));
    let mut q_nan = q.clone();
    q_nan[1] = f64::NAN;
    assert!(matches!(
        mass_matrix_from_com_jacobians(model, &mut data, &q_nan, &mut square),
        Err(OscError::NonFinite {
            argument: "q",
            index: 1
        })
    ));
    let mut qd_inf = qd.clone();
    qd_inf[2] = f64::INFINITY;
    assert!(matches!(
        coriolis_matrix(model, &mut data, &mut ws, &q, &qd_inf, &mut square),
        Err(OscError::NonFinite {
            argument: "qd",
            index: 2
        })
    ));
    assert!(matches!(
        velocity_products(&qd_inf, &mut [0.0; 3]),
        Err(OscError::NonFinite {
            argument: "qd",
            index: 2
        })
    ));

    // Wrong output shapes.
    let mut wrong = DMatrix::zeros(n, n + 1);
    assert!(matches!(
        coriolis_coefficients(model, &mut data, &mut ws, &q, &mut wrong),
        Err(OscError::DimensionMismatch {
            argument: "out (columns)",
            expected: 3,
            actual: 4
        })
    ));
    assert!(matches!(
        coriolis_centrifugal_coefficients(model, &mut data, &mut ws, &q, &mut wrong),
        Err(OscError::DimensionMismatch {
            argument: "out (columns)",
            expected: 6,
            actual: 4
        })
    ));
    let mut derivatives = MassMatrixDerivativeWorkspace::new(model);
    let mut short = vec![DMatrix::zeros(n, n); n - 1];
    assert!(matches!(
        mass_matrix_derivatives(model, &mut data, &mut derivatives, &q, &mut short),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut wrong_inner = vec![DMatrix::zeros(n, n + 1); n];
    assert!(matches!(
        mass_matrix_derivatives(model, &mut data, &mut derivatives, &q, &mut wrong_inner),
        Err(OscError::DimensionMismatch {
            argument: "out (columns)",
            ..
        })
    ));
    assert!(matches!(
        velocity_products_full(&qd, &mut [0.0; 5]),
        Err(OscError::DimensionMismatch {
            expected: 6,
            actual: 5,
            ..
        })
    ));
    assert!(matches!(
        velocity_squares(&qd, &mut [0.0; 2]),
        Err(OscError::DimensionMismatch {
            expected: 3,
            actual: 2,
            ..
        })
    ));

    // Workspaces of another model; out-of-range symbol indices.
    let other = random_robot(&params[..2], CHAIN).model;
    let mut other_ws = ChristoffelWorkspace::new(&other);
    assert!(matches!(
        christoffel_symbols(model, &mut data, &mut other_ws, &q),
        Err(OscError::WorkspaceMismatch {
            model_dof: 3,
            data_dof: 2
        })
    ));
    let mut other_data = other.create_data();
    assert!(matches!(
        christoffel_symbols(model, &mut other_data, &mut ws, &q),
        Err(OscError::WorkspaceMismatch { .. })
    ));
    christoffel_symbols(model, &mut data, &mut ws, &q).unwrap();
    assert!(ws.symbol(0, 1, 2).is_ok());
    assert!(matches!(
        ws.symbol(0, 3, 1),
        Err(OscError::IndexOutOfRange {
            index: 3,
            len: 3,
            ..
        })
    ));
    assert!(ws.mass_matrix_derivative(3).is_err());
    assert!(derivatives.mass_matrix_derivative(3).is_err());
    let mut other_derivatives = MassMatrixDerivativeWorkspace::new(&other);
    let mut out = vec![DMatrix::zeros(n, n); n];
    assert!(matches!(
        mass_matrix_derivatives(model, &mut data, &mut other_derivatives, &q, &mut out),
        Err(OscError::WorkspaceMismatch {
            model_dof: 3,
            data_dof: 2
        })
    ));
}
