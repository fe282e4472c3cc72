//! Tests of `osc_core::spatial::representation`: position and orientation representations
//! (§1.3 of the notes) and their matrices E(x), E⁺(x) (§2.1.2–2.2.3).
//!
//! Everything is checked against independent references: nalgebra's rotations and quaternions,
//! central finite differences of the coordinate maps, and the elementary rotations of eq. 1.18
//! written out by hand.

mod support;

use std::f64::consts::PI;

use approx::{abs_diff_eq, assert_abs_diff_eq, assert_relative_eq};
use nalgebra::{
    DMatrix, DVector, Matrix3, Rotation3, SVector, Unit, UnitQuaternion, Vector3, Vector6,
};
use osc_core::OscError;
use osc_core::spatial::representation::*;
use proptest::prelude::*;
use support::coordinates::{ORIENTATIONS, POSITIONS, wrap_angle};
use support::strategies::{rotation, unit_vector, vector};

// ---------------------------------------------------------------------------------------------
// Helpers and strategies
// ---------------------------------------------------------------------------------------------

/// Central-difference step.
const H: f64 = 1e-6;

/// A random rotation whose ZXZ Euler angles are well away from their singularity.
fn regular_rotation() -> impl Strategy<Value = Matrix3<f64>> {
    rotation().prop_filter("sin²θ away from 0", |r| {
        1.0 - r[(2, 2)] * r[(2, 2)] > 0.01
    })
}

/// A point at distance ≥ 0.5 from the z axis (off the singular set of cylindrical and spherical
/// coordinates).
fn regular_point() -> impl Strategy<Value = Vector3<f64>> {
    vector(5.0).prop_filter("away from the z axis", |p| p.x.hypot(p.y) > 0.5)
}

/// exp(ω̂ t) R0: the rotation reached from R0 with constant angular velocity ω (in R0).
fn rotate(omega: &Vector3<f64>, t: f64, r0: &Matrix3<f64>) -> Matrix3<f64> {
    Rotation3::new(omega * t).into_inner() * r0
}

/// (f(h) − f(−h)) / 2h, with the entries listed in `angles` differenced modulo 2π.
fn central_difference(f: impl Fn(f64) -> Vec<f64>, angles: &[usize]) -> DVector<f64> {
    let plus = f(H);
    let minus = f(-H);
    DVector::from_iterator(
        plus.len(),
        plus.iter().zip(&minus).enumerate().map(|(i, (p, m))| {
            let d = if angles.contains(&i) {
                wrap_angle(p - m)
            } else {
                p - m
            };
            d / (2.0 * H)
        }),
    )
}

/// Indices of x_p that are angles.
fn position_angles(rep: PositionRepresentation) -> &'static [usize] {
    match rep {
        PositionRepresentation::Cartesian => &[],
        PositionRepresentation::Cylindrical | PositionRepresentation::Spherical => &[1],
    }
}

/// Indices of x_r that are angles defined modulo 2π (ψ and φ).
fn orientation_angles(rep: OrientationRepresentation) -> &'static [usize] {
    match rep {
        OrientationRepresentation::EulerAngles => &[0, 2],
        _ => &[],
    }
}

/// x_r of `r`, with Euler parameters given the sign closest to `reference` (a rotation matrix
/// fixes them only up to sign).
fn orientation_coordinates_near(
    rep: OrientationRepresentation,
    r: &Matrix3<f64>,
    reference: &[f64],
) -> Vec<f64> {
    let mut buffer = [0.0; 9];
    let m = orientation_coordinates(rep, r, &mut buffer).unwrap();
    let mut x = buffer[..m].to_vec();
    if rep == OrientationRepresentation::EulerParameters {
        let dot: f64 = x.iter().zip(reference).map(|(a, b)| a * b).sum();
        if dot < 0.0 {
            x.iter_mut().for_each(|v| *v = -*v);
        }
    }
    x
}

fn orientation_vec(rep: OrientationRepresentation, r: &Matrix3<f64>) -> Vec<f64> {
    let mut buffer = [0.0; 9];
    let m = orientation_coordinates(rep, r, &mut buffer).unwrap();
    buffer[..m].to_vec()
}

/// Hamilton product of Euler parameters (λ ⊗ μ), written out independently of the crate.
fn compose(a: &EulerParameters, b: &EulerParameters) -> EulerParameters {
    let (a0, av) = (a.l0, a.vector_part());
    let (b0, bv) = (b.l0, b.vector_part());
    let v = a0 * bv + b0 * av + av.cross(&bv);
    EulerParameters::new(a0 * b0 - av.dot(&bv), v.x, v.y, v.z)
}

fn distance(a: &EulerParameters, b: &EulerParameters) -> f64 {
    (a.to_vector() - b.to_vector()).norm()
}

fn is_singular_error<T>(result: &Result<T, OscError>, name: &str) -> bool {
    matches!(result, Err(OscError::SingularRepresentation { representation, .. }) if *representation == name)
}

// The elementary rotations of eq. 1.18, typed in from the notes.
fn s_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

fn s_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

// ---------------------------------------------------------------------------------------------
// Dimensions and API basics
// ---------------------------------------------------------------------------------------------

#[test]
fn dimensions_of_the_representations() {
    for rep in POSITIONS {
        assert_eq!(rep.dim(), 3);
    }
    assert_eq!(OrientationRepresentation::DirectionCosines.dim(), 9);
    assert_eq!(OrientationRepresentation::EulerAngles.dim(), 3);
    assert_eq!(OrientationRepresentation::EulerParameters.dim(), 4);

    let r = s_z(0.3) * s_x(0.7) * s_z(-0.2);
    let mut out = [f64::NAN; 9];
    for rep in ORIENTATIONS {
        assert_eq!(
            orientation_coordinates(rep, &r, &mut out).unwrap(),
            rep.dim()
        );
        let mut short = vec![0.0; rep.dim() - 1];
        assert!(matches!(
            orientation_coordinates(rep, &r, &mut short),
            Err(OscError::DimensionMismatch { expected, .. }) if expected == rep.dim()
        ));
    }
}

#[test]
fn representation_builders_check_their_arguments() {
    let x_p = [1.0, 0.5, 0.2];
    let x_r = EulerParameters::from_axis_angle(&Vector3::new(1.0, 2.0, 3.0), 0.4)
        .unwrap()
        .to_array();
    let ep = OrientationRepresentation::EulerParameters;
    let cyl = PositionRepresentation::Cylindrical;

    let mut wrong_rows = DMatrix::zeros(6, 6);
    assert!(matches!(
        representation_matrix(cyl, &x_p, ep, &x_r, &mut wrong_rows),
        Err(OscError::DimensionMismatch {
            expected: 7,
            actual: 6,
            ..
        })
    ));
    let mut wrong_cols = DMatrix::zeros(7, 7);
    assert!(matches!(
        representation_matrix(cyl, &x_p, ep, &x_r, &mut wrong_cols),
        Err(OscError::DimensionMismatch {
            expected: 6,
            actual: 7,
            ..
        })
    ));
    let mut wrong_inverse = DMatrix::zeros(7, 6);
    assert!(matches!(
        representation_left_inverse(cyl, &x_p, ep, &x_r, &mut wrong_inverse),
        Err(OscError::DimensionMismatch { .. })
    ));

    let mut out = DMatrix::zeros(7, 6);
    assert!(matches!(
        representation_matrix(cyl, &x_p, ep, &x_r[..3], &mut out),
        Err(OscError::DimensionMismatch {
            argument: "x_r",
            expected: 4,
            actual: 3
        })
    ));
    assert!(matches!(
        representation_matrix(cyl, &x_p[..2], ep, &x_r, &mut out),
        Err(OscError::DimensionMismatch {
            argument: "x_p",
            expected: 3,
            actual: 2
        })
    ));
    assert!(matches!(
        representation_matrix(cyl, &[1.0, f64::NAN, 0.0], ep, &x_r, &mut out),
        Err(OscError::NonFinite {
            argument: "x_p",
            index: 1
        })
    ));
    assert!(matches!(
        position_coordinates(cyl, &Vector3::new(f64::INFINITY, 0.0, 0.0)),
        Err(OscError::NonFinite { .. })
    ));
    let mut buffer = [0.0; 9];
    let mut bad = Matrix3::identity();
    bad[(1, 2)] = f64::NAN;
    for rep in ORIENTATIONS {
        assert!(matches!(
            orientation_coordinates(rep, &bad, &mut buffer),
            Err(OscError::NonFinite { argument: "r", .. })
        ));
    }
    // Coordinates that do not describe a rotation.
    assert!(matches!(
        orientation_from_coordinates(ep, &[1.0, 1.0, 0.0, 0.0]),
        Err(OscError::InvalidArgument { .. })
    ));
    let mut not_rotation = [0.0; 9];
    not_rotation[0] = 2.0;
    not_rotation[4] = 1.0;
    not_rotation[8] = 1.0;
    assert!(matches!(
        orientation_from_coordinates(OrientationRepresentation::DirectionCosines, &not_rotation),
        Err(OscError::InvalidArgument { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Positions
// ---------------------------------------------------------------------------------------------

proptest! {
    #[test]
    fn cylindrical_round_trips(
        p in vector(10.0),
        rho in 0.01f64..10.0,
        theta in -3.1f64..3.1,
        z in -10.0f64..10.0,
    ) {
        let back = Cylindrical::from_cartesian(&p).to_cartesian();
        prop_assert!(abs_diff_eq!(back, p, epsilon = 1e-12));

        let x = Cylindrical::new(rho, theta, z);
        let p = x.to_cartesian();
        // The formula of §2.1.3 for the point.
        prop_assert!(abs_diff_eq!(
            p, Vector3::new(rho * theta.cos(), rho * theta.sin(), z), epsilon = 1e-14
        ));
        let again = Cylindrical::from_cartesian(&p);
        prop_assert!(abs_diff_eq!(&again.to_array()[..], &x.to_array()[..], epsilon = 1e-12));
    }

    #[test]
    fn spherical_round_trips(
        p in vector(10.0),
        rho in 0.01f64..10.0,
        theta in -3.1f64..3.1,
        phi in 0.01f64..(PI - 0.01),
    ) {
        let back = Spherical::from_cartesian(&p).to_cartesian();
        prop_assert!(abs_diff_eq!(back, p, epsilon = 1e-12));

        let x = Spherical::new(rho, theta, phi);
        let p = x.to_cartesian();
        // The formula of §2.1.3: x = ρ cos θ sin φ, y = ρ sin θ sin φ, z = ρ cos φ.
        prop_assert!(abs_diff_eq!(
            p,
            Vector3::new(
                rho * theta.cos() * phi.sin(),
                rho * theta.sin() * phi.sin(),
                rho * phi.cos()
            ),
            epsilon = 1e-14
        ));
        let again = Spherical::from_cartesian(&p);
        prop_assert!(abs_diff_eq!(&again.to_array()[..], &x.to_array()[..], epsilon = 1e-12));
    }

    #[test]
    fn position_coordinates_round_trip_for_every_representation(p in vector(10.0)) {
        for rep in POSITIONS {
            let x = position_coordinates(rep, &p).unwrap();
            prop_assert!(abs_diff_eq!(position_from_coordinates(rep, &x), p, epsilon = 1e-12));
        }
        prop_assert_eq!(
            position_coordinates(PositionRepresentation::Cartesian, &p).unwrap(),
            [p.x, p.y, p.z]
        );
    }

    #[test]
    fn e_p_inverse_times_e_p_is_identity(p in regular_point()) {
        for rep in POSITIONS {
            let x = position_coordinates(rep, &p).unwrap();
            let e_p = rep.e_p(&x).unwrap();
            let e_p_inverse = rep.e_p_inverse(&x).unwrap();
            prop_assert!(abs_diff_eq!(e_p_inverse * e_p, Matrix3::identity(), epsilon = 1e-12));
            prop_assert!(abs_diff_eq!(e_p * e_p_inverse, Matrix3::identity(), epsilon = 1e-12));
        }
        let x = position_coordinates(PositionRepresentation::Cartesian, &p).unwrap();
        prop_assert_eq!(
            PositionRepresentation::Cartesian.e_p(&x).unwrap(), Matrix3::identity()
        );
    }

    /// ẋ_p = E_p(x_p) v along p(t) = p0 + v t (eq. 2.18, 2.19).
    #[test]
    fn e_p_matches_finite_differences(p0 in regular_point(), v in vector(1.0)) {
        for rep in POSITIONS {
            let x0 = position_coordinates(rep, &p0).unwrap();
            let numeric = central_difference(
                |t| position_coordinates(rep, &(p0 + v * t)).unwrap().to_vec(),
                position_angles(rep),
            );
            let analytic = rep.e_p(&x0).unwrap() * v;
            prop_assert!(
                abs_diff_eq!(numeric.as_slice(), analytic.as_slice(), epsilon = 1e-6),
                "{rep:?}: finite differences {numeric:?}, E_p v {analytic:?}"
            );
            // And back: v = E_p⁻¹ ẋ_p.
            let v_back = rep.e_p_inverse(&x0).unwrap()
                * Vector3::new(numeric[0], numeric[1], numeric[2]);
            prop_assert!(abs_diff_eq!(v_back, v, epsilon = 1e-5));
        }
    }
}

#[test]
fn e_p_is_singular_on_the_z_axis() {
    let cyl = "cylindrical coordinates";
    let sph = "spherical coordinates";
    assert!(is_singular_error(
        &Cylindrical::new(0.0, 0.3, 1.0).e_p(),
        cyl
    ));
    assert!(is_singular_error(
        &Cylindrical::new(-0.0, 0.3, 1.0).e_p(),
        cyl
    ));
    // 1/ρ would be +inf for a subnormal ρ.
    assert!(is_singular_error(
        &Cylindrical::new(1e-310, 0.3, 1.0).e_p(),
        cyl
    ));
    assert!(is_singular_error(&Spherical::new(0.0, 0.3, 1.0).e_p(), sph));
    assert!(is_singular_error(&Spherical::new(2.0, 0.3, 0.0).e_p(), sph));
    assert!(is_singular_error(&Spherical::new(2.0, 0.3, PI).e_p(), sph));
    assert!(is_singular_error(
        &Spherical::new(1e-310, 0.3, 1.0).e_p(),
        sph
    ));
    // Through the enum and the combined builder, on points of the z axis.
    for (rep, name) in [
        (PositionRepresentation::Cylindrical, cyl),
        (PositionRepresentation::Spherical, sph),
    ] {
        let x = position_coordinates(rep, &Vector3::new(0.0, 0.0, 1.5)).unwrap();
        assert!(x.iter().all(|v| v.is_finite()));
        assert!(is_singular_error(&rep.e_p(&x), name));
        let mut out = DMatrix::from_element(7, 6, 42.0);
        let x_r = [1.0, 0.0, 0.0, 0.0];
        let result = representation_matrix(
            rep,
            &x,
            OrientationRepresentation::EulerParameters,
            &x_r,
            &mut out,
        );
        assert!(is_singular_error(&result, name));
        assert!(
            out.iter().all(|&v| v == 42.0),
            "out must be left unchanged on error"
        );
        // E_p⁻¹ exists there (finite, rank-deficient).
        let inverse = rep.e_p_inverse(&x).unwrap();
        assert!(inverse.iter().all(|v| v.is_finite()));
        assert!(inverse.determinant().abs() < 1e-12);
    }
    // Close to, but not on, the singular set: finite.
    let near = Spherical::new(1e-3, 0.3, 1e-3).e_p().unwrap();
    assert!(near.iter().all(|v| v.is_finite()));
    assert!(Cylindrical::new(1e-6, 0.3, 1.0).e_p().is_ok());
    assert!(matches!(
        Cylindrical::new(f64::NAN, 0.3, 1.0).e_p(),
        Err(OscError::NonFinite { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Direction cosines
// ---------------------------------------------------------------------------------------------

proptest! {
    #[test]
    fn direction_cosines_round_trip(r in rotation()) {
        let dc = DirectionCosines::from_rotation(&r);
        // x_r = (s1; s2; s3), the columns of S (eq. 1.16–1.17).
        prop_assert_eq!(dc.s1(), r.column(0).into_owned());
        prop_assert_eq!(dc.s2(), r.column(1).into_owned());
        prop_assert_eq!(dc.s3(), r.column(2).into_owned());
        let column_1 = r.column(1).into_owned();
        prop_assert_eq!(&dc.as_vector().as_slice()[3..6], column_1.as_slice());
        prop_assert_eq!(dc.to_rotation().unwrap(), r);
        prop_assert!(abs_diff_eq!(dc.to_rotation_projected().unwrap(), r, epsilon = 1e-12));

        let rep = OrientationRepresentation::DirectionCosines;
        let x = orientation_vec(rep, &r);
        prop_assert_eq!(orientation_from_coordinates(rep, &x).unwrap(), r);
        prop_assert_eq!(DirectionCosines::from_slice(&x).unwrap(), dc);
    }

    #[test]
    fn direction_cosines_projection_restores_a_rotation(
        r in rotation(),
        noise in prop::array::uniform9(-1e-3f64..1e-3),
    ) {
        let drifted = DirectionCosines::from_vector(
            dc_vector(&r) + SVector::<f64, 9>::from_column_slice(&noise)
        );
        prop_assume!(noise.iter().any(|v| v.abs() > 1e-6));
        let rejected = matches!(drifted.to_rotation(), Err(OscError::InvalidArgument { .. }));
        prop_assert!(rejected, "drifted direction cosines accepted as a rotation");
        let projected = drifted.to_rotation_projected().unwrap();
        prop_assert!(abs_diff_eq!(
            projected.transpose() * projected, Matrix3::identity(), epsilon = 1e-12
        ));
        prop_assert!((projected.determinant() - 1.0).abs() < 1e-12);
        prop_assert!((projected - r).amax() < 1e-2);
        // The nearest rotation is at least as close as R itself.
        let m = drifted.to_matrix();
        prop_assert!((m - projected).norm() <= (m - r).norm() + 1e-12);
    }

    /// E_rᵀE_r = 2I₃ (§2.2.3) and E_r⁺E_r = I₃ with E_r⁺ = ½E_rᵀ (eq. 2.42).
    #[test]
    fn direction_cosines_e_r_identities(r in rotation()) {
        let dc = DirectionCosines::from_rotation(&r);
        let e_r = dc.e_r();
        prop_assert!(abs_diff_eq!(e_r.transpose() * e_r, 2.0 * Matrix3::identity(), epsilon = 1e-12));
        prop_assert!(abs_diff_eq!(dc.e_r_left_inverse() * e_r, Matrix3::identity(), epsilon = 1e-12));
        // Block i is −ŝ_i: −ŝ_i ω = ω × s_i.
        let omega = Vector3::new(0.3, -1.2, 0.7);
        let rates = e_r * omega;
        for i in 0..3 {
            let expected = omega.cross(&r.column(i).into_owned());
            prop_assert!(abs_diff_eq!(
                rates.fixed_rows::<3>(3 * i).into_owned(), expected, epsilon = 1e-14
            ));
        }
    }
}

fn dc_vector(r: &Matrix3<f64>) -> SVector<f64, 9> {
    *DirectionCosines::from_rotation(r).as_vector()
}

#[test]
fn direction_cosines_projection_of_a_reflection_is_a_rotation() {
    let reflection = -(s_z(0.4) * s_x(1.0));
    let projected = DirectionCosines::from_rotation(&reflection)
        .to_rotation_projected()
        .unwrap();
    assert_relative_eq!(projected.determinant(), 1.0, epsilon = 1e-12);
    assert_abs_diff_eq!(
        projected.transpose() * projected,
        Matrix3::identity(),
        epsilon = 1e-12
    );
    assert!(matches!(
        DirectionCosines::from_rotation(&Matrix3::zeros()).to_rotation_projected(),
        Err(OscError::InvalidArgument { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// ZXZ Euler angles
// ---------------------------------------------------------------------------------------------

proptest! {
    #[test]
    fn euler_angles_round_trip_from_rotation(r in rotation()) {
        prop_assume!(1.0 - r[(2, 2)] * r[(2, 2)] > 1e-6);
        let angles = EulerAngles::from_rotation(&r).unwrap();
        prop_assert!(angles.theta > 0.0 && angles.theta < PI);
        prop_assert!(angles.psi.abs() <= PI && angles.phi.abs() <= PI);
        prop_assert!(abs_diff_eq!(angles.to_rotation(), r, epsilon = 1e-12));

        let rep = OrientationRepresentation::EulerAngles;
        let x = orientation_vec(rep, &r);
        prop_assert_eq!(&x[..], &angles.to_array()[..]);
        prop_assert!(abs_diff_eq!(
            orientation_from_coordinates(rep, &x).unwrap(), r, epsilon = 1e-12
        ));
    }

    #[test]
    fn euler_angles_round_trip_from_angles(
        psi in -3.1f64..3.1,
        theta in 0.01f64..(PI - 0.01),
        phi in -3.1f64..3.1,
    ) {
        let angles = EulerAngles::new(psi, theta, phi);
        let back = EulerAngles::from_rotation(&angles.to_rotation()).unwrap();
        prop_assert!(abs_diff_eq!(&back.to_array()[..], &angles.to_array()[..], epsilon = 1e-11));
    }

    /// The closed form of eq. 1.19 is the product S_ψ S_θ S_φ of eq. 1.18.
    #[test]
    fn euler_angles_rotation_is_the_product_of_eq_1_18(
        psi in -PI..PI,
        theta in -PI..PI,
        phi in -PI..PI,
    ) {
        let product = s_z(psi) * s_x(theta) * s_z(phi);
        prop_assert!(abs_diff_eq!(
            EulerAngles::new(psi, theta, phi).to_rotation(), product, epsilon = 1e-14
        ));
        // The same with nalgebra's rotations (intrinsic z, x, z).
        let z = Vector3::z_axis();
        let x = Vector3::x_axis();
        let reference = (Rotation3::from_axis_angle(&z, psi)
            * Rotation3::from_axis_angle(&x, theta)
            * Rotation3::from_axis_angle(&z, phi))
            .into_inner();
        prop_assert!(abs_diff_eq!(product, reference, epsilon = 1e-14));
    }

    /// E_r⁻¹E_r = I₃ (eq. 2.27, 2.43).
    #[test]
    fn euler_angles_e_r_inverse_times_e_r_is_identity(
        psi in -PI..PI,
        theta in 0.05f64..(PI - 0.05),
        phi in -PI..PI,
    ) {
        let angles = EulerAngles::new(psi, theta, phi);
        let e_r = angles.e_r().unwrap();
        let e_r_inverse = angles.e_r_inverse();
        prop_assert!(abs_diff_eq!(e_r_inverse * e_r, Matrix3::identity(), epsilon = 1e-12));
        prop_assert!(abs_diff_eq!(e_r * e_r_inverse, Matrix3::identity(), epsilon = 1e-12));
    }
}

#[test]
fn euler_angles_at_theta_zero_are_singular() {
    let name = "ZXZ Euler angles";
    // θ = 0: S = S_{ψ+φ}; only ψ + φ is defined.
    assert!(is_singular_error(
        &EulerAngles::from_rotation(&Matrix3::identity()),
        name
    ));
    assert!(is_singular_error(
        &EulerAngles::from_rotation(&s_z(0.7)),
        name
    ));
    assert!(is_singular_error(
        &EulerAngles::from_rotation(&EulerAngles::new(0.3, 0.0, 0.5).to_rotation()),
        name
    ));
    // θ = π: only ψ − φ is defined.
    assert!(is_singular_error(
        &EulerAngles::from_rotation(&(s_z(0.3) * s_x(PI))),
        name
    ));
    // Within the tolerance (1 − s33² ≈ 1e-14) and just outside it.
    assert!(is_singular_error(
        &EulerAngles::from_rotation(&s_x(1e-7)),
        name
    ));
    let just_regular = EulerAngles::from_rotation(&s_x(1e-5)).unwrap();
    assert_relative_eq!(just_regular.theta, 1e-5, max_relative = 1e-6);

    // E_r (eq. 2.27) has 1/sin θ entries.
    assert!(is_singular_error(
        &EulerAngles::new(0.2, 0.0, 0.4).e_r(),
        name
    ));
    assert!(is_singular_error(
        &EulerAngles::new(0.2, PI, 0.4).e_r(),
        name
    ));
    assert!(is_singular_error(
        &EulerAngles::new(0.2, -2.0 * PI, 0.4).e_r(),
        name
    ));
    assert!(EulerAngles::new(0.2, 0.0, 0.4).is_singular());
    assert!(!EulerAngles::new(0.2, 0.5, 0.4).is_singular());
    // E_r⁻¹ (eq. 2.43) stays finite (rank 2).
    let inverse = EulerAngles::new(0.2, 0.0, 0.4).e_r_inverse();
    assert!(inverse.iter().all(|v| v.is_finite()));
    assert!(inverse.determinant().abs() < 1e-15);

    // From Euler parameters (eq. 1.28 inverted) and through the run-time API.
    let at_zero = EulerAngles::new(0.2, 0.0, 0.4).to_euler_parameters();
    assert!(is_singular_error(
        &EulerAngles::from_euler_parameters(&at_zero),
        name
    ));
    let mut buffer = [0.0; 3];
    assert!(is_singular_error(
        &orientation_coordinates(
            OrientationRepresentation::EulerAngles,
            &Matrix3::identity(),
            &mut buffer
        ),
        name
    ));
    let mut out = DMatrix::zeros(6, 6);
    assert!(is_singular_error(
        &representation_matrix(
            PositionRepresentation::Cartesian,
            &[1.0, 2.0, 3.0],
            OrientationRepresentation::EulerAngles,
            &[0.2, 0.0, 0.4],
            &mut out,
        ),
        name
    ));
}

// ---------------------------------------------------------------------------------------------
// Euler parameters
// ---------------------------------------------------------------------------------------------

proptest! {
    /// Eq. 1.23 satisfies eq. 1.24, and eq. 1.25 is the rotation by θ about w.
    #[test]
    fn euler_parameters_from_axis_angle(axis in unit_vector(), angle in -2.0 * PI..2.0 * PI) {
        let lambda = EulerParameters::from_axis_angle(&(3.0 * axis), angle).unwrap();
        prop_assert!((lambda.norm_squared() - 1.0).abs() < 1e-15);
        prop_assert!(lambda.is_normalized(1e-15));
        prop_assert!((lambda.l0 - (angle / 2.0).cos()).abs() < 1e-15);
        prop_assert!(abs_diff_eq!(
            lambda.vector_part(), axis * (angle / 2.0).sin(), epsilon = 1e-15
        ));
        let reference = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle).into_inner();
        prop_assert!(abs_diff_eq!(lambda.to_rotation(), reference, epsilon = 1e-14));
        // λ and −λ give the same rotation.
        prop_assert!(abs_diff_eq!((-lambda).to_rotation(), reference, epsilon = 1e-14));
    }

    #[test]
    fn euler_parameters_round_trip(r in rotation(), l in prop::array::uniform4(-1.0f64..1.0)) {
        let lambda = EulerParameters::from_rotation(&r).unwrap();
        prop_assert!(lambda.l0 >= 0.0);
        prop_assert!(lambda.is_normalized(1e-14));
        prop_assert!(abs_diff_eq!(lambda.to_rotation(), r, epsilon = 1e-13));
        // Same λ as nalgebra's quaternion, up to sign.
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        let reference = EulerParameters::new(q.w, q.i, q.j, q.k);
        let reference = if reference.l0 < 0.0 { -reference } else { reference };
        prop_assert!(distance(&lambda, &reference) < 1e-12 || lambda.l0.abs() < 1e-12);

        let rep = OrientationRepresentation::EulerParameters;
        let x = orientation_vec(rep, &r);
        prop_assert_eq!(&x[..], &lambda.to_array()[..]);
        prop_assert!(abs_diff_eq!(
            orientation_from_coordinates(rep, &x).unwrap(), r, epsilon = 1e-13
        ));

        // λ → S → λ for a random unit λ with λ0 ≥ 0.
        let n = l.iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assume!(n > 0.1);
        let mut given = EulerParameters::from_array(&l.map(|v| v / n));
        if given.l0 < 0.0 {
            given = -given;
        }
        let back = EulerParameters::from_rotation(&given.to_rotation()).unwrap();
        prop_assert!(distance(&back, &given) < 1e-12 || given.l0 < 1e-12);
    }

    /// Eq. 1.26 agrees with the robust extraction away from θ = π, to the √ε accuracy it has
    /// (a small λ_k is the square root of a cancelling sum of diagonal entries).
    #[test]
    fn eq_1_26_agrees_with_robust_extraction_away_from_pi(
        axis in unit_vector(),
        angle in 0.0f64..2.7,
    ) {
        // λ0 = cos(θ/2) ≥ cos 1.35 ≈ 0.22.
        let r = EulerParameters::from_axis_angle(&axis, angle).unwrap().to_rotation();
        let robust = EulerParameters::from_rotation(&r).unwrap();
        let naive = EulerParameters::from_rotation_eq_1_26(&r).unwrap();
        prop_assert!(distance(&naive, &robust) < 1e-7);
        prop_assert!(abs_diff_eq!(naive.to_rotation(), r, epsilon = 1e-7));
    }

    /// Near θ = π the robust extraction stays exact.
    #[test]
    fn robust_extraction_is_accurate_near_pi(axis in unit_vector(), delta in 0.0f64..1e-6) {
        let lambda = EulerParameters::from_axis_angle(&axis, PI - delta).unwrap();
        let r = lambda.to_rotation();
        let robust = EulerParameters::from_rotation(&r).unwrap();
        prop_assert!(abs_diff_eq!(robust.to_rotation(), r, epsilon = 1e-14));
        prop_assert!(distance(&robust, &lambda).min(distance(&robust, &-lambda)) < 1e-14);
    }

    /// λ̌ᵀλ̌ = I₃ (eq. 2.44), so E_r⁺E_r = I₃ with E_r⁺ = 4E_rᵀ = 2λ̌ᵀ (eq. 2.45).
    #[test]
    fn euler_parameters_e_r_identities(r in rotation()) {
        let lambda = EulerParameters::from_rotation(&r).unwrap();
        let check = lambda.lambda_check();
        prop_assert!(abs_diff_eq!(check.transpose() * check, Matrix3::identity(), epsilon = 1e-14));
        prop_assert!(abs_diff_eq!(lambda.e_r(), 0.5 * check, epsilon = 0.0));
        prop_assert!(abs_diff_eq!(lambda.e_r_left_inverse(), 4.0 * lambda.e_r().transpose(), epsilon = 1e-15));
        prop_assert!(abs_diff_eq!(
            lambda.e_r_left_inverse() * lambda.e_r(), Matrix3::identity(), epsilon = 1e-14
        ));
        // λ̌ is orthogonal to λ: E_r ω never changes the norm (to first order).
        prop_assert!((check.transpose() * lambda.to_vector()).amax() < 1e-15);
    }
}

/// At θ = π exactly, eq. 1.26 as printed (sgn 0 = 0) loses the vector part; the robust
/// extraction does not.
#[test]
fn eq_1_26_fails_at_pi_where_the_robust_extraction_does_not() {
    let axis = Vector3::new(1.0, -1.0, 0.5).normalize();
    let lambda = EulerParameters::new(0.0, axis.x, axis.y, axis.z);
    let r = lambda.to_rotation();
    let naive = EulerParameters::from_rotation_eq_1_26(&r).unwrap();
    assert!((naive.to_rotation() - r).amax() > 0.5);
    let robust = EulerParameters::from_rotation(&r).unwrap();
    assert_abs_diff_eq!(robust.to_rotation(), r, epsilon = 1e-15);
    assert!(distance(&robust, &lambda).min(distance(&robust, &-lambda)) < 1e-15);
}

#[test]
fn euler_parameters_reject_bad_input() {
    assert!(matches!(
        EulerParameters::from_axis_angle(&Vector3::zeros(), 1.0),
        Err(OscError::InvalidArgument {
            argument: "axis",
            ..
        })
    ));
    assert!(matches!(
        EulerParameters::from_axis_angle(&Vector3::x(), f64::NAN),
        Err(OscError::NonFinite {
            argument: "angle",
            ..
        })
    ));
    assert!(matches!(
        EulerParameters::new(0.0, 0.0, 0.0, 0.0).normalized(),
        Err(OscError::InvalidArgument { .. })
    ));
    let huge = EulerParameters::new(1e300, 1e300, 0.0, 0.0)
        .normalized()
        .unwrap();
    assert_relative_eq!(huge.l0, 0.5_f64.sqrt(), epsilon = 1e-15);
    // Huge axis components do not overflow the normalisation.
    let lambda = EulerParameters::from_axis_angle(&Vector3::new(1e300, 1e300, 0.0), PI).unwrap();
    assert_relative_eq!(lambda.l1, 0.5_f64.sqrt(), epsilon = 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Euler angles ↔ Euler parameters (eq. 1.28)
// ---------------------------------------------------------------------------------------------

proptest! {
    /// Eq. 1.28 agrees with eq. 1.25 ∘ eq. 1.19, including at the singular θ = kπ.
    #[test]
    fn eq_1_28_agrees_with_the_rotation_matrices(
        psi in -PI..PI,
        theta in -PI..PI,
        phi in -PI..PI,
        singular in any::<bool>(),
    ) {
        let theta = if singular { 0.0 } else { theta };
        let angles = EulerAngles::new(psi, theta, phi);
        let lambda = angles.to_euler_parameters();
        prop_assert!(lambda.is_normalized(1e-14));
        prop_assert!(abs_diff_eq!(lambda.to_rotation(), angles.to_rotation(), epsilon = 1e-14));
        // The product of the elementary rotations' Euler parameters (z, x, z) gives eq. 1.28
        // exactly (not just up to sign).
        let z = Vector3::z();
        let x = Vector3::x();
        let product = compose(
            &compose(
                &EulerParameters::from_axis_angle(&z, psi).unwrap(),
                &EulerParameters::from_axis_angle(&x, theta).unwrap(),
            ),
            &EulerParameters::from_axis_angle(&z, phi).unwrap(),
        );
        prop_assert!(distance(&product, &lambda) < 1e-14);
    }

    #[test]
    fn euler_angles_and_parameters_round_trip(r in regular_rotation(), flip in any::<bool>()) {
        let angles = EulerAngles::from_rotation(&r).unwrap();
        let lambda = EulerParameters::from_rotation(&r).unwrap();
        let lambda = if flip { -lambda } else { lambda };
        // Eq. 1.28 inverted agrees with eq. 1.21, whatever the sign of λ.
        let from_lambda = EulerAngles::from_euler_parameters(&lambda).unwrap();
        for (a, b) in from_lambda.to_array().iter().zip(angles.to_array()) {
            prop_assert!(wrap_angle(a - b).abs() < 1e-12, "{from_lambda:?} vs {angles:?}");
        }
        // EA → λ → EA and λ → EA → λ (up to sign).
        let there = angles.to_euler_parameters();
        prop_assert!(distance(&there, &lambda).min(distance(&there, &-lambda)) < 1e-12);
        let back = EulerAngles::from_euler_parameters(&there).unwrap();
        for (a, b) in back.to_array().iter().zip(angles.to_array()) {
            prop_assert!(wrap_angle(a - b).abs() < 1e-12);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// E_r against finite differences, and the combined E, E⁺
// ---------------------------------------------------------------------------------------------

proptest! {
    /// ẋ_r = E_r(x_r) ω along R(t) = exp(ω̂ t) R0 (eq. 2.26, 2.27, 2.30), and ω = E_r⁺ ẋ_r.
    #[test]
    fn e_r_matches_finite_differences(r0 in regular_rotation(), omega in vector(1.0)) {
        for rep in ORIENTATIONS {
            let x0 = orientation_vec(rep, &r0);
            let numeric = central_difference(
                |t| orientation_coordinates_near(rep, &rotate(&omega, t, &r0), &x0),
                orientation_angles(rep),
            );
            let m = rep.dim();
            let mut e = DMatrix::zeros(3 + m, 6);
            representation_matrix(PositionRepresentation::Cartesian, &[0.0; 3], rep, &x0, &mut e)
                .unwrap();
            let e_r = e.view((3, 3), (m, 3)).into_owned();
            let analytic = &e_r * DVector::from_column_slice(omega.as_slice());
            prop_assert!(
                abs_diff_eq!(numeric.as_slice(), analytic.as_slice(), epsilon = 1e-6),
                "{rep:?}: finite differences {numeric:?}, E_r ω {analytic:?}"
            );
            let mut e_plus = DMatrix::zeros(6, 3 + m);
            representation_left_inverse(
                PositionRepresentation::Cartesian, &[0.0; 3], rep, &x0, &mut e_plus
            ).unwrap();
            let omega_back = e_plus.view((3, 3), (3, m)) * &numeric;
            prop_assert!(abs_diff_eq!(omega_back.as_slice(), omega.as_slice(), epsilon = 1e-5));
        }
    }

    /// E⁺E = I₆ for every combination of representations (eq. 2.17, 2.39), with the blocks
    /// equal to the typed E_p, E_r and zero elsewhere.
    #[test]
    fn combined_left_inverse_times_e_is_identity(p in regular_point(), r in regular_rotation()) {
        for pos in POSITIONS {
            for rot in ORIENTATIONS {
                let x_p = position_coordinates(pos, &p).unwrap();
                let x_r = orientation_vec(rot, &r);
                let m = 3 + rot.dim();
                let mut e = DMatrix::from_element(m, 6, f64::NAN);
                let mut e_plus = DMatrix::from_element(6, m, f64::NAN);
                representation_matrix(pos, &x_p, rot, &x_r, &mut e).unwrap();
                representation_left_inverse(pos, &x_p, rot, &x_r, &mut e_plus).unwrap();
                let product = &e_plus * &e;
                prop_assert!(
                    abs_diff_eq!(product, DMatrix::identity(6, 6), epsilon = 1e-12),
                    "{pos:?} + {rot:?}: E⁺E = {product}"
                );
                prop_assert_eq!(e.view((0, 0), (3, 3)).into_owned(), pos.e_p(&x_p).unwrap());
                prop_assert_eq!(
                    e_plus.view((0, 0), (3, 3)).into_owned(), pos.e_p_inverse(&x_p).unwrap()
                );
                prop_assert!(e.view((0, 3), (3, 3)).iter().all(|&v| v == 0.0));
                prop_assert!(e.view((3, 0), (m - 3, 3)).iter().all(|&v| v == 0.0));
                prop_assert!(e_plus.view((0, 3), (3, m - 3)).iter().all(|&v| v == 0.0));
                prop_assert!(e_plus.view((3, 0), (3, 3)).iter().all(|&v| v == 0.0));
            }
        }
    }

    /// ẋ = E(x) (v; ω) for the full configuration x = (x_p; x_r) (eq. 2.16–2.17).
    #[test]
    fn combined_e_matches_finite_differences(
        p0 in regular_point(),
        r0 in regular_rotation(),
        v in vector(1.0),
        omega in vector(1.0),
    ) {
        let twist = Vector6::new(v.x, v.y, v.z, omega.x, omega.y, omega.z);
        for pos in POSITIONS {
            for rot in ORIENTATIONS {
                let x_p0 = position_coordinates(pos, &p0).unwrap();
                let x_r0 = orientation_vec(rot, &r0);
                let configuration = |t: f64| {
                    let mut x = position_coordinates(pos, &(p0 + v * t)).unwrap().to_vec();
                    x.extend(orientation_coordinates_near(rot, &rotate(&omega, t, &r0), &x_r0));
                    x
                };
                let angles: Vec<usize> = position_angles(pos)
                    .iter()
                    .copied()
                    .chain(orientation_angles(rot).iter().map(|i| i + 3))
                    .collect();
                let numeric = central_difference(configuration, &angles);
                let mut e = DMatrix::zeros(3 + rot.dim(), 6);
                representation_matrix(pos, &x_p0, rot, &x_r0, &mut e).unwrap();
                let analytic = e * DVector::from_column_slice(twist.as_slice());
                prop_assert!(
                    abs_diff_eq!(numeric.as_slice(), analytic.as_slice(), epsilon = 1e-6),
                    "{pos:?} + {rot:?}"
                );
            }
        }
    }
}

#[test]
fn combined_e_is_block_diagonal_with_known_blocks() {
    // A hand-checkable case: cylindrical at θ = 0, ρ = 2 and direction cosines of the identity.
    let mut e = DMatrix::zeros(12, 6);
    let identity = orientation_vec(
        OrientationRepresentation::DirectionCosines,
        &Matrix3::identity(),
    );
    representation_matrix(
        PositionRepresentation::Cylindrical,
        &[2.0, 0.0, 1.0],
        OrientationRepresentation::DirectionCosines,
        &identity,
        &mut e,
    )
    .unwrap();
    let mut expected = DMatrix::zeros(12, 6);
    expected[(0, 0)] = 1.0; // ρ̇ = ẋ
    expected[(1, 1)] = 0.5; // θ̇ = ẏ / ρ
    expected[(2, 2)] = 1.0; // ż
    // ṡ1 = ω × x̂ = (0, ω_z, −ω_y), ṡ2 = ω × ŷ = (−ω_z, 0, ω_x), ṡ3 = ω × ẑ = (ω_y, −ω_x, 0).
    expected[(4, 5)] = 1.0;
    expected[(5, 4)] = -1.0;
    expected[(6, 5)] = -1.0;
    expected[(8, 3)] = 1.0;
    expected[(9, 4)] = 1.0;
    expected[(10, 3)] = -1.0;
    assert_eq!(e, expected);

    // Cartesian + Euler parameters of the identity: E = diag(I₃, ½λ̌(1, 0, 0, 0)).
    let mut e = DMatrix::zeros(7, 6);
    representation_matrix(
        PositionRepresentation::Cartesian,
        &[0.1, 0.2, 0.3],
        OrientationRepresentation::EulerParameters,
        &[1.0, 0.0, 0.0, 0.0],
        &mut e,
    )
    .unwrap();
    let mut expected = DMatrix::zeros(7, 6);
    for i in 0..3 {
        expected[(i, i)] = 1.0;
        expected[(4 + i, 3 + i)] = 0.5;
    }
    assert_eq!(e, expected);
}

// ---------------------------------------------------------------------------------------------
// Sign continuity (Lemma 1, eq. 1.27, Table 1.1)
// ---------------------------------------------------------------------------------------------

/// The axis of the test trajectory: slowly moving, never zero.
fn moving_axis(t: f64) -> Vector3<f64> {
    Vector3::new(0.4 + 0.3 * t.sin(), -0.5 + 0.2 * (0.5 * t).cos(), 0.8).normalize()
}

/// Over one full turn, R(t) = Rot(w(t), t) R0 with a slowly moving axis w(t), the naive λ0 ≥ 0
/// formula (eq. 1.26) jumps while the tracker stays continuous and ends at −λ(0).
#[test]
fn tracker_is_continuous_over_a_full_turn_where_eq_1_26_jumps() {
    let r0 = EulerParameters::from_axis_angle(&Vector3::new(0.3, -0.5, 0.8), 1.1)
        .unwrap()
        .to_rotation();
    let start = EulerParameters::from_rotation(&r0).unwrap();
    assert!(start.l0 > 0.5);
    let mut tracker = EulerParameterTracker::new(start).unwrap();
    assert_eq!(tracker.parameters(), start);

    let steps = 4000;
    let mut previous_tracked = start;
    let mut previous_naive = EulerParameters::from_rotation_eq_1_26(&r0).unwrap();
    let mut previous_robust = start;
    let (mut max_step_tracked, mut max_step_naive, mut max_step_robust) =
        (0.0_f64, 0.0_f64, 0.0_f64);
    let mut columns_used = [false; 4];
    for i in 1..=steps {
        let t = 2.0 * PI * i as f64 / steps as f64;
        // The continuous truth: λ(t) = λ_w(t) ⊗ λ(0), independent of the tracker.
        let turn = EulerParameters::from_axis_angle(&moving_axis(t), t).unwrap();
        let truth = compose(&turn, &start);
        let r = turn.to_rotation() * r0;
        assert_abs_diff_eq!(truth.to_rotation(), r, epsilon = 1e-13);

        columns_used[tracker.largest_index()] = true;
        let tracked = tracker.update(&r);
        let naive = EulerParameters::from_rotation_eq_1_26(&r).unwrap();
        let robust = EulerParameters::from_rotation(&r).unwrap();
        assert!(
            distance(&tracked, &truth) < 1e-12,
            "step {i}: tracker {tracked:?}, truth {truth:?}"
        );
        assert_abs_diff_eq!(tracked.to_rotation(), r, epsilon = 1e-13);

        max_step_tracked = max_step_tracked.max(distance(&tracked, &previous_tracked));
        max_step_naive = max_step_naive.max(distance(&naive, &previous_naive));
        max_step_robust = max_step_robust.max(distance(&robust, &previous_robust));
        previous_tracked = tracked;
        previous_naive = naive;
        previous_robust = robust;
    }
    // |λ̇| = ½|ω| and each step is ≈ 2π/4000 s, so a continuous λ moves by ~1e-3 per step.
    assert!(
        max_step_tracked < 1e-2,
        "tracker max step {max_step_tracked}"
    );
    assert!(max_step_naive > 1.0, "eq. 1.26 max step {max_step_naive}");
    assert!(max_step_robust > 1.0, "λ0 ≥ 0 max step {max_step_robust}");
    // After exactly 2π: the same rotation, the opposite Euler parameters.
    let end = tracker.parameters();
    assert!(
        distance(&end, &-start) < 1e-12,
        "end {end:?}, start {start:?}"
    );
    // The trajectory made the tracker switch columns of Table 1.1.
    assert!(
        columns_used.iter().filter(|&&used| used).count() >= 2,
        "{columns_used:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A full turn about any fixed axis, from any start, with any sign of the start.
    #[test]
    fn tracker_full_turn_flips_sign(
        r0 in rotation(),
        axis in unit_vector(),
        speed in 0.2f64..5.0,
        flip in any::<bool>(),
    ) {
        let start = EulerParameters::from_rotation(&r0).unwrap();
        let start = if flip { -start } else { start };
        let mut tracker = EulerParameterTracker::new(start).unwrap();
        let steps = 500;
        let omega = axis * speed;
        let period = 2.0 * PI / speed;
        let mut previous = start;
        for i in 1..=steps {
            let t = period * i as f64 / steps as f64;
            let r = rotate(&omega, t, &r0);
            let lambda = tracker.update(&r);
            prop_assert!(abs_diff_eq!(lambda.to_rotation(), r, epsilon = 1e-12));
            // ‖Δλ‖ ≈ ½|ω|Δt = π/500.
            prop_assert!(distance(&lambda, &previous) < 2.0 * PI / steps as f64);
            previous = lambda;
        }
        prop_assert!(distance(&tracker.parameters(), &-start) < 1e-10);
    }

    /// Whatever the sequence (even with jumps the algorithm is not meant for), every update
    /// returns unit Euler parameters of the given rotation.
    #[test]
    fn tracker_always_represents_the_rotation(rotations in prop::collection::vec(rotation(), 1..20)) {
        let mut tracker = EulerParameterTracker::from_rotation(&rotations[0]).unwrap();
        for r in &rotations {
            let lambda = tracker.update(r);
            prop_assert!(lambda.is_normalized(1e-14));
            prop_assert!(abs_diff_eq!(lambda.to_rotation(), *r, epsilon = 1e-12));
            prop_assert_eq!(tracker.parameters(), lambda);
        }
    }
}

#[test]
fn tracker_rejects_bad_input_without_losing_its_state() {
    assert!(matches!(
        EulerParameterTracker::new(EulerParameters::new(1.0, 1.0, 0.0, 0.0)),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        EulerParameterTracker::new(EulerParameters::new(f64::NAN, 0.0, 0.0, 0.0)),
        Err(OscError::NonFinite { .. })
    ));
    let start = EulerParameters::from_axis_angle(&Vector3::new(0.0, 1.0, 1.0), -0.5).unwrap();
    let mut tracker = EulerParameterTracker::new(-start).unwrap();
    let initial = tracker.parameters();
    assert!(distance(&initial, &-start) < 1e-15);
    let mut bad = start.to_rotation();
    bad[(0, 1)] = f64::INFINITY;
    assert_eq!(tracker.update(&bad), initial);
    assert!(matches!(
        tracker.try_update(&bad),
        Err(OscError::NonFinite { argument: "r", .. })
    ));
    assert_eq!(tracker.parameters(), initial);
    // A valid update keeps the (negative) sign chosen at the start.
    let next = EulerParameters::from_axis_angle(&Vector3::new(0.0, 1.0, 1.0), -0.49).unwrap();
    let tracked = tracker.try_update(&next.to_rotation()).unwrap();
    assert!(distance(&tracked, &-next) < 1e-14);
    tracker.reset(start).unwrap();
    assert!(distance(&tracker.parameters(), &start) < 1e-15);
}
