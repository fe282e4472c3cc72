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
//! * ∂T/∂q (the O(n) recursion) = FD of T in q = ½ q̇ᵀ (∂A/∂q_i) q̇, and b = Ȧ q̇ − ∂T/∂q.
//! * J0, J̇q̇, ∂J/∂q and the COM Jacobians against finite differences of forward kinematics.
//! * Rotor inertia adds diag(G²J_m) to A and keeps ABA and RNEA inverse to each other.
//!
//! Run with `--nocapture` to see the worst errors observed.

mod support;

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use osc_core::dynamics::ltdl::{ltdl_solve_l_columns, ltdl_solve_lt_columns};
use osc_core::dynamics::mass_matrix_sum::mass_matrix_from_com_jacobians;
use osc_core::dynamics::{
    MassMatrixDerivativeWorkspace, coriolis_centrifugal, forward_dynamics, gravity_torques,
    inverse_dynamics, kinetic_energy, kinetic_energy_gradient,
    kinetic_energy_gradient_from_kinematics, ltdl_factor, ltdl_solve, ltdl_solve_columns,
    mass_matrix, mass_matrix_derivatives, mass_matrix_time_derivative, nonlinear_effects,
    potential_energy, update_joint_space_model,
};
use osc_core::kinematics::{
    com_jacobians, frame_jacobian, frame_jacobian_dot_qdot, frame_pose, point_jacobian,
    point_jacobian_derivatives,
};
use osc_core::{FrameId, Model};
use proptest::prelude::*;
use support::dynamics::mass_matrix_of;
use support::finite_difference::{along, pose_jacobian_fd, shifted};
use support::property::{ensure, run_property};
use support::random_robot::{
    ALL_PARAMS, Joints, RandomRobot, RobotSpec, Topology, joint_params, random_robot,
};

// ---------------------------------------------------------------------------------------------
// Random robots (support::random_robot): every body i carries a frame `f{i}`, the base a frame
// `fixed`; the rotor inertias are on or off.

/// The robot of `topology` with frames, and armature when `armature`.
fn spec(topology: Topology, armature: bool) -> RobotSpec {
    RobotSpec {
        topology,
        joints: Joints::Random,
        frames: true,
        armature,
    }
}

fn shape_strategy() -> impl Strategy<Value = Topology> {
    prop_oneof![
        2 => Just(Topology::Chain),
        1 => Just(Topology::Tree),
        1 => Just(Topology::TwoBranches),
    ]
}

/// (joint parameters, topology, armature on).
fn robot_strategy(
    joints: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = (Vec<Vec<f64>>, Topology, bool)> {
    (
        joint_params(ALL_PARAMS, joints),
        shape_strategy(),
        any::<bool>(),
    )
}

fn robot_from((params, topology, armature): &(Vec<Vec<f64>>, Topology, bool)) -> RandomRobot {
    random_robot(params, spec(*topology, *armature))
}

// ---------------------------------------------------------------------------------------------
// Small helpers.

fn vamax(v: &DVector<f64>) -> f64 {
    v.amax()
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
        let a = mass_matrix_of(m, &r.q);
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

/// The one-pass joint-space model (CRBA in the base frame, g(q) read off its composite inertias)
/// against the stand-alone algorithms: A by CRBA alone, g by the subtree-mass pass, b + g by RNEA.
#[test]
fn joint_space_model_matches_the_separate_algorithms() {
    run_property(
        "update_joint_space_model = (CRBA, g, RNEA)",
        128,
        robot_strategy(1..=30),
        |case| {
            let r = robot_from(&case);
            let m = &r.model;
            let mut data = m.create_data();
            let a = mass_matrix(m, &mut data, &r.q).unwrap().clone();
            let g = gravity_torques(m, &mut data, &r.q).unwrap().clone();
            let nle = nonlinear_effects(m, &mut data, &r.q, &r.qd)
                .unwrap()
                .clone();
            update_joint_space_model(m, &mut data, &r.q, &r.qd).unwrap();
            let js = &data.joint_space;
            let e_a = (&js.mass_matrix - &a).amax() / a.amax().max(1e-12);
            let e_g = (&js.gravity_torque - &g).amax() / vamax(&g).max(1e-12);
            let e_h = (&js.nonlinear_effects - &nle).amax() / vamax(&nle).max(1e-12);
            ensure(e_a == 0.0, || {
                "A of the joint-space model ≠ mass_matrix".into()
            })?;
            ensure(e_g < 1e-12, || {
                format!("g off the composites {} ≠ g {g}", js.gravity_torque)
            })?;
            ensure(e_h == 0.0, || {
                "b + g of the joint-space model ≠ RNEA".into()
            })?;
            Ok(vec![("g (composites) − g (subtree pass)", e_g)])
        },
    );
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
            let a = mass_matrix_of(m, &r.q);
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
        let a = mass_matrix_of(&r.model, &r.q);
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
        (joint_params(ALL_PARAMS, 1..=30), shape_strategy()),
        |(params, topology)| {
            let with = random_robot(&params, spec(topology, true));
            let without = random_robot(&params, spec(topology, false));
            let diff =
                mass_matrix_of(&with.model, &with.q) - mass_matrix_of(&without.model, &without.q);
            let expected = DMatrix::from_diagonal(&DVector::from_column_slice(&with.armature));
            let e = (&diff - &expected).amax() / mass_matrix_of(&without.model, &with.q).amax();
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
            // The factor itself: Lᵀ D L = A, L unit lower triangular from data.joint_space.ltdl.
            let h = data.joint_space.ltdl.packed();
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
                    dy[(i, c)] /= data.joint_space.ltdl.diagonal(i);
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
                .with_gravity_acceleration(Vector3::from(gravity))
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
        let expected = 0.5 * qd.dot(&(mass_matrix_of(&r.model, &r.q) * &qd));
        let e = (t - expected).abs() / expected.abs().max(1e-12);
        ensure(e < 1e-12, || format!("T = {t} ≠ ½ q̇ᵀ A q̇ = {expected}"))?;
        Ok(vec![("T − ½ q̇ᵀAq̇", e)])
    });
}

#[test]
fn kinetic_energy_gradient_matches_finite_differences_and_the_mass_matrix_derivatives() {
    run_property("∂T/∂q", 96, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let m = &r.model;
        let n = m.dof();
        let mut data = m.create_data();
        let grad = kinetic_energy_gradient(m, &mut data, &r.q, &r.qd)
            .unwrap()
            .clone();
        // The variant that reuses the joint transforms of the last call at q (here CRBA's).
        mass_matrix(m, &mut data, &r.q).unwrap();
        let reused = kinetic_energy_gradient_from_kinematics(m, &mut data, &r.qd)
            .unwrap()
            .clone();
        ensure(reused == grad, || {
            format!("from kinematics {reused} ≠ {grad}")
        })?;
        let t = kinetic_energy(m, &mut data, &r.q, &r.qd).unwrap();
        let h = 1e-5;
        let fd = DVector::from_iterator(
            n,
            (0..n).map(|k| {
                let up = kinetic_energy(m, &mut data, &shifted(&r.q, k, h), &r.qd).unwrap();
                let down = kinetic_energy(m, &mut data, &shifted(&r.q, k, -h), &r.qd).unwrap();
                (up - down) / (2.0 * h)
            }),
        );
        // ∂T/∂q_i scales like T (per radian or per metre of q): compare relative to T.
        let scale = t.max(vamax(&grad)).max(1e-12);
        let e_fd = (&grad - &fd).amax() / scale;
        ensure(e_fd < 1e-7, || format!("∂T/∂q {grad} ≠ FD {fd}"))?;

        let mut workspace = MassMatrixDerivativeWorkspace::new(m);
        let mut derivatives = vec![DMatrix::zeros(n, n); n];
        mass_matrix_derivatives(m, &mut data, &mut workspace, &r.q, &mut derivatives).unwrap();
        let qd = DVector::from_column_slice(&r.qd);
        let quadratic =
            DVector::from_iterator(n, derivatives.iter().map(|d| 0.5 * qd.dot(&(d * &qd))));
        let e_quad = (&grad - &quadratic).amax() / scale;
        ensure(e_quad < 1e-11, || {
            format!("∂T/∂q {grad} ≠ ½ q̇ᵀ A_q q̇ {quadratic}")
        })?;

        let mut a_dot = DMatrix::zeros(n, n);
        mass_matrix_time_derivative(m, &mut data, &mut workspace, &r.q, &r.qd, &mut a_dot).unwrap();
        let b = coriolis_centrifugal(m, &mut data, &r.q, &r.qd)
            .unwrap()
            .clone();
        let adot_qd = &a_dot * &qd;
        let b_scale = scale.max(vamax(&b)).max(vamax(&adot_qd));
        let e_b = (&b - (&adot_qd - &grad)).amax() / b_scale;
        ensure(e_b < 1e-11, || format!("b {b} ≠ Ȧ q̇ − ∂T/∂q"))?;
        Ok(vec![
            ("∂T/∂q − FD", e_fd),
            ("∂T/∂q − ½ q̇ᵀ A_q q̇", e_quad),
            ("b − (Ȧ q̇ − ∂T/∂q)", e_b),
        ])
    });
}

// ---------------------------------------------------------------------------------------------
// Jacobians against finite differences of forward kinematics.

#[test]
fn frame_jacobian_matches_finite_differences_of_forward_kinematics() {
    run_property("J0 vs FD of FK", 96, robot_strategy(1..=30), |case| {
        let r = robot_from(&case);
        let m = &r.model;
        let mut data = m.create_data();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for frame in frame_ids(m) {
            let j = frame_jacobian(m, &mut data, &r.q, frame).unwrap().clone();
            let fd = pose_jacobian_fd(&r.q, h, |q| {
                let pose = frame_pose(m, &mut data, q, frame).unwrap();
                (pose.translation, pose.rotation)
            });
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
            let fd = pose_jacobian_fd(&r.q, h, |q| com_pose(&mut data, q, i));
            let e = (&j - &fd).amax() / j.amax().max(1.0);
            ensure(e < 1e-6, || format!("body {i}: COM Jacobian {j} ≠ FD {fd}"))?;
            worst = worst.max(e);
        }
        Ok(vec![("COM Jacobian − FD", worst)])
    });
}
