//! The representations of the end-effector coordinates (§1.3), and angle wrap-around.

use std::f64::consts::TAU;

use osc_core::spatial::representation::{OrientationRepresentation, PositionRepresentation};

/// Every position representation x_p.
pub const POSITIONS: [PositionRepresentation; 3] = [
    PositionRepresentation::Cartesian,
    PositionRepresentation::Cylindrical,
    PositionRepresentation::Spherical,
];

/// Every orientation representation x_r.
pub const ORIENTATIONS: [OrientationRepresentation; 3] = [
    OrientationRepresentation::DirectionCosines,
    OrientationRepresentation::EulerAngles,
    OrientationRepresentation::EulerParameters,
];

/// `a` modulo 2π, in [−π, π]: a − 2π round(a / 2π). Exact for |a| < π, so the difference of
/// two nearby angles keeps all its digits.
pub fn wrap_angle(a: f64) -> f64 {
    a - TAU * (a / TAU).round()
}
