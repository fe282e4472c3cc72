//! Published reference values of the PUMA 560 (models/reference/puma560.json).

use std::f64::consts::{FRAC_PI_4, PI};

use nalgebra::DMatrix;

/// The Robotics Toolbox's nominal configuration qn = (0, π/4, π, 0, π/4, 0).
pub const QN: [f64; 6] = [0.0, FRAC_PI_4, PI, 0.0, FRAC_PI_4, 0.0];

/// M(qn) of Corke's PUMA 560 including the reflected rotor inertias G²Jm, to 4 decimals, as
/// published by RTB-python's tests/test_DHRobot.py `test_inertia` (puma560.json
/// reference_values.rtb_python_tests.inertia_qn).
pub fn rtb_inertia_at_qn() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        6,
        6,
        &[
            3.6594, -0.4044, 0.1006, -0.0025, 0.0, -0.0, //
            -0.4044, 4.4137, 0.3509, 0.0, 0.0024, 0.0, //
            0.1006, 0.3509, 0.9378, 0.0, 0.0015, 0.0, //
            -0.0025, 0.0, 0.0, 0.1925, 0.0, 0.0, //
            0.0, 0.0024, 0.0015, 0.0, 0.1713, 0.0, //
            -0.0, 0.0, 0.0, 0.0, 0.0, 0.1941,
        ],
    )
}
