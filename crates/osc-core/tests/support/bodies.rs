//! Physically valid rigid bodies with simple closed-form inertias.

use nalgebra::{Matrix3, Vector3};
use osc_core::spatial::SpatialInertia;

/// Principal moments of inertia about the centre of a solid box of mass `m` and sides `s`:
/// m/12 (s_y² + s_z², s_x² + s_z², s_x² + s_y²) (they satisfy the triangle inequalities).
pub fn box_moments(m: f64, s: [f64; 3]) -> Vector3<f64> {
    Vector3::new(
        s[1] * s[1] + s[2] * s[2],
        s[0] * s[0] + s[2] * s[2],
        s[0] * s[0] + s[1] * s[1],
    ) * (m / 12.0)
}

/// A thin rod of `length` and `mass` along the body x axis from the origin: COM at
/// (length/2, 0, 0), moments (10⁻³, m l²/12, m l²/12) about the COM.
pub fn rod(length: f64, mass: f64) -> SpatialInertia {
    SpatialInertia::from_com(
        mass,
        Vector3::new(length / 2.0, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(
            1e-3,
            mass * length * length / 12.0,
            mass * length * length / 12.0,
        )),
    )
    .unwrap()
}
