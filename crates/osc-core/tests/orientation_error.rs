//! Tests of `osc_core::operational::orientation_error`: the instantaneous angular error δΦ of
//! eq. 4.60 (direction cosines) and eq. 4.61 (Euler parameters), and the exact error
//! log(R R_dᵀ).
//!
//! The reference is the true rotation: R = exp(δΦ̂) R_d built with nalgebra's exponential map
//! (`Rotation3::new`, `UnitQuaternion::from_scaled_axis`), independent of osc-core.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};
use osc_core::OscError;
use osc_core::operational::orientation_error::*;
use osc_core::spatial::representation::{DirectionCosines, EulerParameters};
use osc_core::spatial::rotation_vector;
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// exp(φ̂), by nalgebra.
fn exp(phi: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::new(*phi).into_inner()
}

/// Euler parameters (λ0, λ1, λ2, λ3) of a nalgebra unit quaternion (w, i, j, k).
fn lambda_of(q: &UnitQuaternion<f64>) -> EulerParameters {
    EulerParameters::new(q.w, q.i, q.j, q.k)
}

fn unit_quaternion() -> impl Strategy<Value = UnitQuaternion<f64>> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("quaternion away from zero", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        })
        .prop_map(|q| UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])))
}

fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-1.0f64..1.0)
        .prop_filter("away from zero", |v| {
            v.iter().map(|x| x * x).sum::<f64>() > 0.01
        })
        .prop_map(|v| Vector3::new(v[0], v[1], v[2]).normalize())
}

/// The three errors (exact log, eq. 4.60, eq. 4.61) for actual q and desired q_d.
fn errors(q: &UnitQuaternion<f64>, q_d: &UnitQuaternion<f64>) -> [Vector3<f64>; 3] {
    let r = q.to_rotation_matrix().into_inner();
    let r_d = q_d.to_rotation_matrix().into_inner();
    [
        orientation_error(&r, &r_d).unwrap(),
        orientation_error_direction_cosines(
            &DirectionCosines::from_rotation(&r),
            &DirectionCosines::from_rotation(&r_d),
        )
        .unwrap(),
        orientation_error_euler_parameters(&lambda_of(q), &lambda_of(q_d)).unwrap(),
    ]
}

// ---------------------------------------------------------------------------------------------
// Small rotations: all three are the true δΦ to first order
// ---------------------------------------------------------------------------------------------

proptest! {
    /// R = exp(δΦ̂) R_d with a small δΦ: the exact error returns δΦ to round-off, eq. 4.60 and
    /// eq. 4.61 return it up to |δΦ|³/6 and |δΦ|³/24 (sin θ = θ − θ³/6 + …,
    /// 2 sin θ/2 = θ − θ³/24 + …) — within the O(|δΦ|²) the first-order derivation promises,
    /// and with the sign of the notes (pointing from R_d to R).
    #[test]
    fn small_rotation_is_recovered(q_d in unit_quaternion(), axis in unit_vector(),
                                   eps in 1e-4f64..0.1) {
        let delta_phi = eps * axis;
        let q = UnitQuaternion::from_scaled_axis(delta_phi) * q_d;
        let [exact, dc, ep] = errors(&q, &q_d);
        prop_assert!((exact - delta_phi).norm() <= 1e-14, "log error {}", (exact - delta_phi).norm());
        let bound_dc = eps.powi(3) / 6.0 * (1.0 + 1e-3) + 1e-15;
        let bound_ep = eps.powi(3) / 24.0 * (1.0 + 1e-3) + 1e-15;
        prop_assert!((dc - delta_phi).norm() <= bound_dc, "eq. 4.60 error {}", (dc - delta_phi).norm());
        prop_assert!((ep - delta_phi).norm() <= bound_ep, "eq. 4.61 error {}", (ep - delta_phi).norm());
        prop_assert!((dc - ep).norm() <= bound_dc + bound_ep);
    }
}

/// The approximation error of eq. 4.60 and eq. 4.61 shrinks (faster than) quadratically with
/// |δΦ|: it is in fact cubic, a factor 1000 per decade, with the constants 1/6 and 1/24.
#[test]
fn approximation_error_scales_cubically() {
    let r_d = exp(&Vector3::new(0.4, -1.1, 0.7));
    let q_d = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_d));
    let axis = Vector3::new(1.0, 2.0, -2.0) / 3.0;
    let mut previous: Option<(f64, f64)> = None;
    for eps in [1e-1f64, 1e-2, 1e-3] {
        let delta_phi = eps * axis;
        let q = UnitQuaternion::from_scaled_axis(delta_phi) * q_d;
        let [_, dc, ep] = errors(&q, &q_d);
        let (e_dc, e_ep) = ((dc - delta_phi).norm(), (ep - delta_phi).norm());
        eprintln!("|δΦ| = {eps:e}: eq. 4.60 error {e_dc:e}, eq. 4.61 error {e_ep:e}");
        assert!((e_dc / eps.powi(3) - 1.0 / 6.0).abs() < 1e-2 / 6.0 + 1e-15 / eps.powi(3));
        assert!((e_ep / eps.powi(3) - 1.0 / 24.0).abs() < 1e-2 / 24.0 + 1e-15 / eps.powi(3));
        if let Some((p_dc, p_ep)) = previous {
            // Quadratic would be a ratio of 100; cubic gives 1000.
            assert!(
                p_dc / e_dc > 900.0 && p_ep / e_ep > 900.0,
                "{} {}",
                p_dc / e_dc,
                p_ep / e_ep
            );
        }
        previous = Some((e_dc, e_ep));
    }
}

// ---------------------------------------------------------------------------------------------
// Large rotations: the closed forms
// ---------------------------------------------------------------------------------------------

proptest! {
    /// For R R_dᵀ = exp(θ û^), θ ∈ (0, π): log = θ û, eq. 4.60 = sin θ û,
    /// eq. 4.61 = 2 sin(θ/2) û when λ·λ_d ≥ 0 and −2 sin(θ/2) û when λ·λ_d < 0 (the long way),
    /// and the "shortest" variant = 2 sin(θ/2) û in both cases.
    #[test]
    fn large_rotation_closed_forms(q_d in unit_quaternion(), axis in unit_vector(),
                                   theta in 1e-3f64..(PI - 1e-3)) {
        let phi = theta * axis;
        // Composing nalgebra quaternions keeps λ·λ_d = cos θ/2 > 0.
        let q = UnitQuaternion::from_scaled_axis(phi) * q_d;
        let [exact, dc, ep] = errors(&q, &q_d);
        prop_assert!((exact - phi).norm() <= 1e-12, "log error {}", (exact - phi).norm());
        prop_assert!((dc - theta.sin() * axis).norm() <= 1e-14);
        prop_assert!((ep - 2.0 * (0.5 * theta).sin() * axis).norm() <= 1e-14);

        let lambda = lambda_of(&q);
        let opposite = -lambda_of(&q_d);
        let long_way = orientation_error_euler_parameters(&lambda, &opposite).unwrap();
        prop_assert!((long_way + 2.0 * (0.5 * theta).sin() * axis).norm() <= 1e-14);
        for lambda_d in [lambda_of(&q_d), opposite] {
            let short = orientation_error_euler_parameters_shortest(&lambda, &lambda_d).unwrap();
            prop_assert!((short - 2.0 * (0.5 * theta).sin() * axis).norm() <= 1e-14);
        }
    }

    /// Eq. 4.60 and 4.61 are the general eq. 4.59, δΦ = E_r⁺(x_r)(x_r − x_rd), written out:
    /// compare with E_r⁺ of the representation module (eq. 2.42, eq. 2.45), for any pair.
    #[test]
    fn closed_forms_are_eq_4_59(q in unit_quaternion(), q_d in unit_quaternion()) {
        let r = q.to_rotation_matrix().into_inner();
        let r_d = q_d.to_rotation_matrix().into_inner();
        let (x_r, x_rd) = (DirectionCosines::from_rotation(&r), DirectionCosines::from_rotation(&r_d));
        let general_dc: Vector3<f64> = x_r.e_r_left_inverse() * (x_r.as_vector() - x_rd.as_vector());
        let dc = orientation_error_direction_cosines(&x_r, &x_rd).unwrap();
        prop_assert!((dc - general_dc).norm() <= 1e-14);

        let (lambda, lambda_d) = (lambda_of(&q), lambda_of(&q_d));
        let general_ep: Vector3<f64> =
            lambda.e_r_left_inverse() * (lambda.to_vector() - lambda_d.to_vector());
        let ep = orientation_error_euler_parameters(&lambda, &lambda_d).unwrap();
        prop_assert!((ep - general_ep).norm() <= 1e-14);
    }

    /// exp(log Q) = Q for any rotation Q, and the angle is in [0, π].
    #[test]
    fn rotation_vector_inverts_exp(q in unit_quaternion()) {
        let r = q.to_rotation_matrix().into_inner();
        let phi = rotation_vector(&r).unwrap();
        prop_assert!(phi.norm() <= PI + 1e-15);
        prop_assert!((exp(&phi) - r).amax() <= 1e-14);
        let r_d = exp(&Vector3::new(0.3, 0.2, -0.5));
        let err = orientation_error(&(r * r_d), &r_d).unwrap();
        prop_assert!((exp(&err) * r_d - r * r_d).amax() <= 1e-14);
    }
}

/// Near and at θ = π, where sin θ → 0 and the skew part of Q no longer fixes the axis: the
/// exact error stays accurate (the naive θ/(2 sin θ) · vee(Q − Qᵀ) would lose all digits).
#[test]
fn rotation_vector_is_accurate_near_pi() {
    let axes = [
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
        Vector3::new(1.0, -2.0, 2.0) / 3.0,
        Vector3::new(-0.48, 0.6, 0.64),
    ];
    let mut worst: f64 = 0.0;
    for axis in axes {
        for delta in [1e-2, 1e-5, 1e-8, 1e-11, 1e-14] {
            let phi = (PI - delta) * axis;
            let r = exp(&phi);
            let got = rotation_vector(&r).unwrap();
            worst = worst.max((got - phi).norm());
            assert!(
                (got - phi).norm() <= 1e-13,
                "θ = π − {delta:e}: error {:e}",
                (got - phi).norm()
            );
        }
        // Exactly π (as exactly as a floating-point matrix allows): either sign is correct.
        let r = exp(&(PI * axis));
        let got = rotation_vector(&r).unwrap();
        assert!((got.norm() - PI).abs() <= 1e-14);
        assert!((got - PI * axis).norm().min((got + PI * axis).norm()) <= 1e-13);
        assert!((exp(&got) - r).amax() <= 1e-14);
    }
    eprintln!("largest error of the rotation vector near π: {worst:e}");
}

/// At θ = π eq. 4.60 vanishes (sin π = 0), eq. 4.61 has magnitude 2: the documented behaviour
/// beyond π/2.
#[test]
fn behaviour_at_half_turn() {
    let r_d = exp(&Vector3::new(-0.2, 0.9, 0.1));
    let axis = Vector3::new(0.0, 0.6, 0.8);
    let r = exp(&(PI * axis)) * r_d;
    let dc = orientation_error_direction_cosines(
        &DirectionCosines::from_rotation(&r),
        &DirectionCosines::from_rotation(&r_d),
    )
    .unwrap();
    assert!(dc.norm() <= 1e-15, "{dc}");
    let q_d = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_d));
    let q = UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), PI) * q_d;
    let ep = orientation_error_euler_parameters(&lambda_of(&q), &lambda_of(&q_d)).unwrap();
    assert!((ep - 2.0 * axis).norm() <= 1e-14, "{ep}");
}

// ---------------------------------------------------------------------------------------------
// Invalid input
// ---------------------------------------------------------------------------------------------

#[test]
fn invalid_input_is_reported() {
    let r = exp(&Vector3::new(0.1, 0.2, 0.3));
    let mut nan = r;
    nan[(1, 2)] = f64::NAN;
    assert!(matches!(
        orientation_error(&nan, &r),
        Err(OscError::NonFinite { argument: "r", .. })
    ));
    assert!(matches!(
        orientation_error(&r, &nan),
        Err(OscError::NonFinite {
            argument: "r_d",
            ..
        })
    ));
    let scaled = 1.01 * r;
    assert!(matches!(
        orientation_error(&r, &scaled),
        Err(OscError::InvalidArgument { .. })
    ));
    let reflection = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    assert!(matches!(
        rotation_vector(&reflection),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        orientation_error_direction_cosines(
            &DirectionCosines::from_rotation(&scaled),
            &DirectionCosines::from_rotation(&r)
        ),
        Err(OscError::InvalidArgument {
            argument: "x_r",
            ..
        })
    ));

    let unit = EulerParameters::IDENTITY;
    let long = EulerParameters::from_array(&[1.0, 0.1, 0.0, 0.0]);
    assert!(matches!(
        orientation_error_euler_parameters(&unit, &long),
        Err(OscError::InvalidArgument {
            argument: "lambda_d",
            ..
        })
    ));
    let nan_lambda = EulerParameters::new(f64::NAN, 0.0, 0.0, 0.0);
    assert!(matches!(
        orientation_error_euler_parameters_shortest(&nan_lambda, &unit),
        Err(OscError::NonFinite {
            argument: "lambda",
            ..
        })
    ));
    // Within the normality tolerance is accepted (and normalised).
    let almost = EulerParameters::new(1.0 + 1e-8, 0.0, 0.0, 0.0);
    assert!(
        orientation_error_euler_parameters(&almost, &unit)
            .unwrap()
            .norm()
            <= 1e-15
    );
}
