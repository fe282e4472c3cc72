//! Owned results of the joint-space algorithms on fresh `Data`, for tests that compare
//! algorithms with each other.

use nalgebra::DMatrix;
use osc_core::Model;
use osc_core::dynamics::mass_matrix;

/// A(q) by the composite rigid body algorithm.
pub fn mass_matrix_of(model: &Model, q: &[f64]) -> DMatrix<f64> {
    mass_matrix(model, &mut model.create_data(), q)
        .unwrap()
        .clone()
}
