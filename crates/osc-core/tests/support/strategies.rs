//! Proptest strategies for rotations and vectors.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;

/// A random rotation matrix (from a random quaternion, via nalgebra).
pub fn rotation() -> impl Strategy<Value = Matrix3<f64>> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("quaternion away from zero", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        })
        .prop_map(|q| {
            UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
                .to_rotation_matrix()
                .into_inner()
        })
}

/// A vector with components uniform in [−range, range).
pub fn vector(range: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-range..range).prop_map(|v| Vector3::new(v[0], v[1], v[2]))
}

/// A unit vector (the direction of a [`vector`]`(1.0)` of norm > 0.1).
pub fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    vector(1.0)
        .prop_filter("away from zero", |v| v.norm() > 0.1)
        .prop_map(|v| v.normalize())
}
