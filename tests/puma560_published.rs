//! Published reference values for the PUMA 560 from Corke's Robotics Toolbox (standard-DH model
//! with G²·Jm rotor inertias on the diagonal), copied from `models/reference/puma560.json`
//! (`reference_values`): the toolbox tests assert them to 4 decimals, so we compare to 1e-4
//! (plus half a unit of the last printed digit).

use nalgebra::{DMatrix, DVector};
use osc::Model;
use osc::dynamics::{coriolis_centrifugal, gravity_torques, mass_matrix};
use std::f64::consts::PI;

const TOL: f64 = 1e-4 + 5e-5;

fn corke_puma() -> Model {
    Model::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/puma560_corke.urdf"
    ))
    .unwrap()
}

fn matrix(rows: [[f64; 6]; 6]) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| rows[i][j])
}

fn assert_close(what: &str, ours: &DMatrix<f64>, published: &DMatrix<f64>) {
    let err = (ours - published).amax();
    assert!(
        err <= TOL,
        "{what}: max deviation {err:.2e} from the published values\nours:{ours:.5}published:{published:.4}"
    );
}

const QN: [f64; 6] = [0.0, PI / 4.0, PI, 0.0, PI / 4.0, 0.0];
const Q1_MATLAB: [f64; 6] = [0.0, PI / 4.0, -PI, 1.0, PI / 4.0, 0.0];
const Q2_MATLAB: [f64; 6] = [0.0, PI / 2.0, -PI, 1.0, PI / 2.0, 0.0];

#[test]
fn mass_matrix_matches_robotics_toolbox_python_at_qn() {
    // RTB-python tests/test_DHRobot.py, test_inertia: puma.inertia(qn).
    let published = matrix([
        [3.6594, -0.4044, 0.1006, -0.0025, 0.0, -0.0],
        [-0.4044, 4.4137, 0.3509, 0.0, 0.0024, 0.0],
        [0.1006, 0.3509, 0.9378, 0.0, 0.0015, 0.0],
        [-0.0025, 0.0, 0.0, 0.1925, 0.0, 0.0],
        [0.0, 0.0024, 0.0015, 0.0, 0.1713, 0.0],
        [-0.0, 0.0, 0.0, 0.0, 0.0, 0.1941],
    ]);
    let model = corke_puma();
    let mut data = model.create_data();
    let a = mass_matrix(&model, &mut data, &QN).unwrap().clone();
    assert_close("M(qn)", &a, &published);
}

#[test]
fn mass_matrix_matches_robotics_toolbox_matlab_at_two_poses() {
    // RTB-MATLAB unit_test/SerialLinkTest.m, inertia_test.
    let q1 = matrix([
        [3.6591, -0.4042, 0.1013, -0.0021, -0.0015, -0.0],
        [-0.4042, 4.4128, 0.3504, -0.0008, 0.0017, 0.0],
        [0.1013, 0.3504, 0.9377, -0.0008, 0.0008, 0.0],
        [-0.0021, -0.0008, -0.0008, 0.1925, 0.0, 0.0],
        [-0.0015, 0.0017, 0.0008, 0.0, 0.1713, 0.0],
        [-0.0, 0.0, 0.0, 0.0, 0.0, 0.1941],
    ]);
    let q2 = matrix([
        [2.6621, -0.688, 0.0035, -0.0007, -0.001, 0.0],
        [-0.688, 4.4114, 0.3487, -0.001, 0.0015, 0.0],
        [0.0035, 0.3487, 0.9359, -0.001, 0.0003, 0.0],
        [-0.0007, -0.001, -0.001, 0.1926, 0.0, 0.0],
        [-0.001, 0.0015, 0.0003, 0.0, 0.1713, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.1941],
    ]);
    let model = corke_puma();
    let mut data = model.create_data();
    assert_close(
        "M(q1)",
        &mass_matrix(&model, &mut data, &Q1_MATLAB).unwrap().clone(),
        &q1,
    );
    assert_close(
        "M(q2)",
        &mass_matrix(&model, &mut data, &Q2_MATLAB).unwrap().clone(),
        &q2,
    );
}

#[test]
fn gravity_matches_robotics_toolbox() {
    let model = corke_puma();
    let mut data = model.create_data();
    for (q, published) in [
        // RTB-python test_gravload (qn); RTB-MATLAB gravload_test (q1, q2).
        (QN, [-0.0, 31.6399, 6.0351, 0.0, 0.0283, 0.0]),
        (Q1_MATLAB, [-0.0, 31.6334, 6.0286, -0.0119, 0.0218, 0.0]),
        (Q2_MATLAB, [0.0, 7.7198, 8.7439, -0.0238, -0.0, 0.0]),
    ] {
        let g = gravity_torques(&model, &mut data, &q).unwrap().clone();
        let err = (&g - DVector::from_row_slice(&published)).amax();
        assert!(
            err <= TOL,
            "g({q:?}) = {:.5} deviates by {err:.2e}",
            g.transpose()
        );
    }
}

#[test]
fn coriolis_torques_match_robotics_toolbox() {
    // The toolbox publishes a Coriolis matrix C with τ_c = C q̇ (test_coriolis at qn with
    // q̇ = [1 2 3 1 2 3]; MATLAB coriolis_test at q1 with q̇ = 0.5). Its C is not unique, but
    // C q̇ = b(q, q̇) is: compare b.
    let c_qn = matrix([
        [-0.1735, -2.0494, -0.1178, -0.0002, -0.0045, 0.0001],
        [0.6274, 1.1572, 1.9287, -0.0015, -0.0003, -0.0],
        [-0.3608, -0.7734, -0.0018, -0.0009, -0.0064, -0.0],
        [0.0011, 0.0005, -0.0001, 0.0002, 0.0002, -0.0001],
        [-0.0002, 0.0028, 0.0046, -0.0002, -0.0, -0.0],
        [0.0001, 0.0, 0.0, 0.0, 0.0, 0.0],
    ]);
    let c_q1 = matrix([
        [-0.1336, -0.6458, 0.0845, 0.0005, -0.0008, 0.0],
        [0.3136, 0.1922, 0.3851, -0.0018, -0.0007, 0.0],
        [-0.1803, -0.1934, -0.0005, -0.0009, -0.0014, 0.0],
        [0.0007, 0.0008, 0.0003, 0.0001, 0.0003, -0.0],
        [-0.0004, 0.0005, 0.0005, -0.0003, -0.0, -0.0],
        [0.0, 0.0, 0.0, -0.0, 0.0, 0.0],
    ]);
    let model = corke_puma();
    let mut data = model.create_data();
    for (q, qd, c) in [
        (QN, [1.0, 2.0, 3.0, 1.0, 2.0, 3.0], c_qn),
        (Q1_MATLAB, [0.5; 6], c_q1),
    ] {
        let published = &c * DVector::from_row_slice(&qd);
        let b = coriolis_centrifugal(&model, &mut data, &q, &qd)
            .unwrap()
            .clone();
        // Each product sums six 4-decimal entries weighted by q̇ ≤ 3: rounding up to 6·3·5e-5.
        let tol = 1e-4 + 6.0 * 3.0 * 5e-5;
        let err = (&b - &published).amax();
        assert!(
            err <= tol,
            "b({q:?}, {qd:?}) = {:.5}, published C q̇ = {:.5}",
            b.transpose(),
            published.transpose()
        );
    }
}

#[test]
fn inertial_torque_matches_robotics_toolbox() {
    // RTB-python test_itorque: M(qn) [1 2 3 1 2 3].
    let model = corke_puma();
    let mut data = model.create_data();
    let tau = mass_matrix(&model, &mut data, &QN).unwrap()
        * DVector::from_row_slice(&[1.0, 2.0, 3.0, 1.0, 2.0, 3.0]);
    let published = DVector::from_row_slice(&[3.15, 9.4805, 3.6189, 0.1901, 0.3519, 0.5823]);
    let err = (&tau - &published).amax();
    assert!(err <= TOL * 3.0, "M(qn) q̈ = {:.5}", tau.transpose());
}
