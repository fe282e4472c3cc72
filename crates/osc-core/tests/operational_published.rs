//! Published operational-space values of the PUMA 560 (models/reference/puma560.json),
//! checked through `TaskDynamics` (Λ of eq. 5.1 from the sparse LᵀDL factor of A) on
//! `models/puma560_corke.urdf` (Corke's standard-DH model with d1 = 0 and the reflected rotor
//! inertias G²Jm on the diagonal of A, as the Robotics Toolbox adds them).
//!
//! * `reference_values.rtb_python_tests.inertia_x_qn`: RTB-python's `test_inertia_x`,
//!   Λ(qn) = J0⁻ᵀ M J0⁻¹ for the origin of DH frame 6 (the `flange` frame, no tool), [v; ω] in
//!   the base frame, asserted there to 4 decimals. RTB-python's model has a pedestal
//!   d1 = 0.672 m; Λ does not depend on it (it translates every body along z0, which changes
//!   neither A nor the lever arms p − o_i of J0).
//! * `reference_values.rtb_matlab_tests.cinertia_q1`: RTB-MATLAB's `cinertia_test` at
//!   q1 = (0, π/4, −π, 1, π/4, 0), printed to 4 decimals.
//! * `reference_values.rtb_matlab_tests.maniplty_q1.yoshikawa`: √det(J0 J0ᵀ) = |det J0(q1)|
//!   = 0.0786 (`maniplty_test`).
//!
//! Tolerance: 1e-4 for the model (the published matrices come from the toolbox's own
//! floating-point pipeline and parameter transcription) plus 0.5e-4 for the rounding of the
//! 4-decimal print.

mod support;

use std::f64::consts::{FRAC_PI_4, PI};

use nalgebra::DMatrix;
use osc_core::dynamics::update_joint_space_model;
use osc_core::kinematics::frame_jacobian;
use osc_core::operational::{InversionPolicy, Task, TaskDynamics, TaskSelection};
use support::model_files::load_model_file;
use support::puma560::QN;

/// 1e-4 of model agreement plus half a unit of the fourth decimal.
const TOLERANCE: f64 = 1e-4 + 0.5e-4;

/// RTB-python tests/test_DHRobot.py `test_inertia_x`: Λ(qn) (puma560.json
/// `reference_values.rtb_python_tests.inertia_x_qn`).
fn rtb_python_inertia_x_qn() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        6,
        6,
        &[
            17.2954, -2.7542, -9.6233, -0.0, 0.2795, 0.0, //
            -2.7542, 12.1909, 1.2459, -0.3254, -0.0703, -0.9652, //
            -9.6233, 1.2459, 13.3348, -0.0, 0.2767, -0.0, //
            -0.0, -0.3254, -0.0, 0.1941, 0.0, 0.1941, //
            0.2795, -0.0703, 0.2767, 0.0, 0.1713, 0.0, //
            0.0, -0.9652, -0.0, 0.1941, 0.0, 0.5791,
        ],
    )
}

/// The configuration q1 = (0, π/4, −π, 1, π/4, 0) of RTB-MATLAB's SerialLinkTest.m (q4 = 1 rad).
const Q1: [f64; 6] = [0.0, FRAC_PI_4, -PI, 1.0, FRAC_PI_4, 0.0];

/// RTB-MATLAB unit_test/SerialLinkTest.m `cinertia_test`: Λ(q1) (puma560.json
/// `reference_values.rtb_matlab_tests.cinertia_q1`).
fn rtb_matlab_cinertia_q1() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        6,
        6,
        &[
            18.0741, -2.2763, -8.8446, -0.0283, 0.7541, -0.4015, //
            -2.2763, 11.2461, 1.7238, -0.075, 0.2214, -0.4733, //
            -8.8446, 1.7238, 14.1135, -0.03, 0.7525, -0.4032, //
            -0.0283, -0.075, -0.03, 0.1377, -0.0171, 0.0492, //
            0.7541, 0.2214, 0.7525, -0.0171, 0.4612, -0.2461, //
            -0.4015, -0.4733, -0.4032, 0.0492, -0.2461, 0.3457,
        ],
    )
}

/// Λ of the full-pose task of the `flange` frame of Corke's PUMA at q, by eq. 5.1 with the
/// exact inversion policy (so that a regularised Λ could not pass unnoticed).
fn corke_task_inertia(q: &[f64]) -> DMatrix<f64> {
    let model = load_model_file("puma560_corke.urdf");
    let task = Task::new(&model, "flange", TaskSelection::Pose).unwrap();
    let mut td = TaskDynamics::new(&model, task)
        .unwrap()
        .with_policy(InversionPolicy::Exact)
        .unwrap();
    let mut data = model.create_data();
    update_joint_space_model(&model, &mut data, q, &[0.0; 6]).unwrap();
    let cond = td.update(&model, &data).unwrap();
    assert!(!cond.regularized);
    td.inertia().into_owned()
}

fn assert_matches_published(name: &str, ours: &DMatrix<f64>, published: &DMatrix<f64>) {
    let error = (ours - published).amax();
    eprintln!("{name}: max |Λ − published| = {error:.2e}");
    assert!(
        error <= TOLERANCE,
        "{name}: max |Λ − published| = {error:e} > {TOLERANCE:e}\nours = {ours:.4}published = {published:.4}"
    );
}

#[test]
fn puma560_task_inertia_at_qn_matches_robotics_toolbox_python() {
    assert_matches_published(
        "RTB-python inertia_x(qn)",
        &corke_task_inertia(&QN),
        &rtb_python_inertia_x_qn(),
    );
}

#[test]
fn puma560_task_inertia_at_q1_matches_robotics_toolbox_matlab() {
    assert_matches_published(
        "RTB-MATLAB cinertia(q1)",
        &corke_task_inertia(&Q1),
        &rtb_matlab_cinertia_q1(),
    );
}

/// Yoshikawa's manipulability √det(J0 J0ᵀ) = |det J0| for the square J0 of the PUMA at q1:
/// 0.0786 in RTB-MATLAB's `maniplty_test`. It also equals the factorised form
/// a2 (d4 c3 + a3 s3)(a2 c2 + a3 c23 − d4 s23) s5 of puma560.json `det_J0_factorisation`.
#[test]
fn puma560_manipulability_at_q1_matches_robotics_toolbox_matlab() {
    let model = load_model_file("puma560_corke.urdf");
    let frame = model.frame_id("flange").unwrap();
    let mut data = model.create_data();
    let j0 = frame_jacobian(&model, &mut data, &Q1, frame).unwrap();
    let det = DMatrix::from_column_slice(6, 6, j0.as_slice()).determinant();
    let (a2, a3, d4) = (0.4318, 0.0203, 0.4318);
    let (q2, q3, q5) = (Q1[1], Q1[2], Q1[4]);
    let factorised = a2
        * (d4 * q3.cos() + a3 * q3.sin())
        * (a2 * q2.cos() + a3 * (q2 + q3).cos() - d4 * (q2 + q3).sin())
        * q5.sin();
    eprintln!(
        "|det J0(q1)| = {:.6}, factorised {:.6}",
        det.abs(),
        factorised.abs()
    );
    assert!(
        (det.abs() - 0.0786).abs() <= 0.5e-4,
        "|det J0(q1)| = {}",
        det.abs()
    );
    assert!((det.abs() - factorised.abs()).abs() <= 1e-12);
}
