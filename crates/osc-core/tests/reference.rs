//! Tests of `osc_core::operational::reference`: the saturation function and the speed-limited
//! goal law (§4.3.3, eq. 4.29–4.33), and desired angular velocity / acceleration from
//! orientation trajectories in direction cosines and Euler parameters (§4.4.5, eq. 4.62–4.68).
//!
//! The orientation trajectory used throughout is R_d(t) = exp(φ(t)^) R0 with
//! φ(t) = t ω0 + t² α, sampled analytically with nalgebra's exponential map (and its
//! quaternion λ(t) = q(φ(t)) ⊗ λ0). Its angular velocity is known in closed form,
//! ω(t) = J_l(φ) φ̇ with the left Jacobian of SO(3), J_l(φ) = I + (1 − cos θ)/θ² φ̂ +
//! (θ − sin θ)/θ³ φ̂²; coordinate rates and ω̇ come from 5-point central differences.
//!
//! Misprints in the notes checked here: eq. 4.66 (λ̈ = ¼λ̌ω̇ − ½(ωᵀω)λ as printed; correct is
//! λ̈ = ½λ̌ω̇ − ¼(ωᵀω)λ) and eq. 4.67–4.68 (ω̇ = 4λ̌λ̈ as printed; correct is ω̇ = 2λ̌ᵀλ̈). See
//! `printed_euler_parameter_accelerations_are_misprints`.

use nalgebra::{Matrix3, Quaternion, Rotation3, SVector, UnitQuaternion, Vector3, Vector4};
use osc_core::OscError;
use osc_core::operational::orientation_error::orientation_error;
use osc_core::operational::reference::*;
use osc_core::spatial::representation::{DirectionCosines, EulerParameters};
use osc_core::spatial::skew;
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// Saturation and goal law
// ---------------------------------------------------------------------------------------------

#[test]
fn sat_is_eq_4_33() {
    for (x, expected) in [
        (0.0, 0.0),
        (0.3, 0.3),
        (-0.7, -0.7),
        (1.0, 1.0),
        (-1.0, -1.0),
        (1.0 + 1e-12, 1.0),
        (1.5, 1.0),
        (-4.0, -1.0),
        (f64::INFINITY, 1.0),
        (f64::NEG_INFINITY, -1.0),
    ] {
        assert_eq!(sat(x), expected, "sat({x})");
    }
    assert!(sat(f64::NAN).is_nan());
}

fn vector(range: f64) -> impl Strategy<Value = Vector3<f64>> {
    prop::array::uniform3(-range..range).prop_map(Vector3::from)
}

proptest! {
    /// ν ẋ_d has magnitude min(V_max, (k_p/k_v)|x_g − x|), points from x to x_g, and equals the
    /// literal ν = sat(V_max/|ẋ_d|) times ẋ_d = (k_p/k_v)(x_g − x).
    #[test]
    fn goal_velocity_is_limited_and_points_at_goal(
        x in vector(2.0), x_goal in vector(2.0), k_p in 0.1f64..400.0, k_v in 0.1f64..40.0,
        v_max in 0.0f64..3.0,
    ) {
        let e = x_goal - x;
        prop_assume!(e.norm() > 1e-6);
        let v = goal_velocity(&x, &x_goal, k_p, k_v, v_max).unwrap();
        let expected_norm = v_max.min(k_p / k_v * e.norm());
        prop_assert!((v.norm() - expected_norm).abs() <= 1e-12 * (1.0 + expected_norm));
        prop_assert!(v.cross(&e).norm() <= 1e-12 * (1.0 + v.norm()) * e.norm());
        prop_assert!(v.dot(&e) >= 0.0);
        let xdot_d = k_p / k_v * e;
        let literal = sat(v_max / xdot_d.norm()) * xdot_d;
        prop_assert!((v - literal).norm() <= 1e-12 * (1.0 + v.norm()));

        // Orientation: ω_d = −(k_p/k_v) δΦ with the same limit.
        let omega = goal_angular_velocity(&e, k_p, k_v, v_max).unwrap();
        prop_assert!((omega + v).norm() <= 1e-15 * (1.0 + v.norm()));
    }
}

/// At the goal the command is zero (no 0/0), and a zero limit commands zero.
#[test]
fn goal_velocity_edge_cases() {
    let x = Vector3::new(0.1, 0.2, 0.3);
    assert_eq!(
        goal_velocity(&x, &x, 10.0, 2.0, 0.5).unwrap(),
        Vector3::zeros()
    );
    assert_eq!(
        goal_velocity(&x, &x, 10.0, 2.0, 0.0).unwrap(),
        Vector3::zeros()
    );
    assert_eq!(
        goal_velocity(&x, &(x + Vector3::x()), 10.0, 2.0, 0.0).unwrap(),
        Vector3::zeros()
    );
    assert_eq!(
        goal_angular_velocity(&Vector3::zeros(), 10.0, 2.0, 0.0).unwrap(),
        Vector3::zeros()
    );
    // Worked example: e = (3, 4, 0), k_p/k_v = 2 → ẋ_d = (6, 8, 0), |ẋ_d| = 10, V_max = 2.5.
    let v = goal_velocity(
        &Vector3::zeros(),
        &Vector3::new(3.0, 4.0, 0.0),
        8.0,
        4.0,
        2.5,
    )
    .unwrap();
    assert!((v - Vector3::new(1.5, 2.0, 0.0)).norm() <= 1e-15);
    // Small error: unsaturated, ẋ_d itself.
    let v = goal_velocity(
        &Vector3::zeros(),
        &Vector3::new(0.03, 0.04, 0.0),
        8.0,
        4.0,
        2.5,
    )
    .unwrap();
    assert!((v - Vector3::new(0.06, 0.08, 0.0)).norm() <= 1e-15);
}

#[test]
fn goal_law_rejects_bad_gains() {
    let (x, g) = (Vector3::zeros(), Vector3::x());
    let invalid = |r: osc_core::Result<Vector3<f64>>, name: &str| matches!(r, Err(OscError::InvalidArgument { argument, .. }) if argument == name);
    assert!(invalid(goal_velocity(&x, &g, 1.0, 0.0, 1.0), "k_v"));
    assert!(invalid(goal_velocity(&x, &g, 1.0, -2.0, 1.0), "k_v"));
    assert!(invalid(goal_velocity(&x, &g, -1.0, 2.0, 1.0), "k_p"));
    assert!(invalid(goal_velocity(&x, &g, 1.0, 2.0, -0.1), "v_max"));
    assert!(invalid(
        goal_angular_velocity(&g, 1.0, 2.0, -0.1),
        "omega_max"
    ));
    assert!(matches!(
        goal_velocity(&x, &g, 1.0, 2.0, f64::NAN),
        Err(OscError::NonFinite {
            argument: "v_max",
            ..
        })
    ));
    assert!(matches!(
        goal_velocity(&Vector3::new(f64::NAN, 0.0, 0.0), &g, 1.0, 2.0, 1.0),
        Err(OscError::NonFinite { argument: "x", .. })
    ));
    assert!(matches!(
        goal_angular_velocity(&Vector3::new(0.0, f64::INFINITY, 0.0), 1.0, 2.0, 1.0),
        Err(OscError::NonFinite {
            argument: "delta_phi",
            ..
        })
    ));
}

/// Following the commanded velocity exactly (a perfect velocity servo, explicit Euler steps):
/// the point travels on the straight line to the goal at V_max, until the error is
/// V_max k_v/k_p, then decays. The same for orientation with δΦ = log(R R_dᵀ): the rotation
/// stays on the geodesic (constant axis) and turns at ω_max.
#[test]
fn goal_law_moves_in_a_straight_line_at_the_speed_limit() {
    let (k_p, k_v, v_max, dt) = (16.0_f64, 4.0_f64, 0.5_f64, 1e-3_f64);
    let x0: Vector3<f64> = Vector3::new(0.2, -0.1, 0.4);
    let goal = Vector3::new(-0.4, 0.7, 0.1);
    let direction = (goal - x0).normalize();
    let mut x = x0;
    let cruise_steps: f64 = ((goal - x0).norm() - v_max * k_v / k_p) / (v_max * dt);
    for step in 1..=(cruise_steps.floor() as usize) {
        x += dt * goal_velocity(&x, &goal, k_p, k_v, v_max).unwrap();
        let travelled = x - x0;
        assert!(travelled.cross(&direction).norm() <= 1e-14);
        assert!((travelled.norm() - step as f64 * v_max * dt).abs() <= 1e-13);
    }
    for _ in 0..5000 {
        x += dt * goal_velocity(&x, &goal, k_p, k_v, v_max).unwrap();
    }
    assert!((x - goal).norm() <= 1e-6);

    let (omega_max, theta0) = (1.0_f64, 2.5_f64);
    let axis = Vector3::new(2.0, -1.0, 2.0) / 3.0;
    let r_d = Rotation3::new(Vector3::new(0.3, 0.1, -0.2)).into_inner();
    let mut r = Rotation3::new(theta0 * axis).into_inner() * r_d;
    let steps = ((theta0 - omega_max * k_v / k_p) / (omega_max * dt)).floor() as usize;
    for step in 1..=steps {
        let delta_phi = orientation_error(&r, &r_d).unwrap();
        let omega = goal_angular_velocity(&delta_phi, k_p, k_v, omega_max).unwrap();
        r = Rotation3::new(dt * omega).into_inner() * r;
        let remaining = orientation_error(&r, &r_d).unwrap();
        assert!(remaining.cross(&axis).norm() <= 1e-12);
        assert!((remaining.norm() - (theta0 - step as f64 * omega_max * dt)).abs() <= 1e-12);
    }
}

// ---------------------------------------------------------------------------------------------
// The test trajectory
// ---------------------------------------------------------------------------------------------

/// R_d(t) = exp((t ω0 + t² α)^) R0 with its Euler parameters, sampled analytically.
#[derive(Debug, Clone, Copy)]
struct Trajectory {
    omega0: Vector3<f64>,
    alpha: Vector3<f64>,
    q0: UnitQuaternion<f64>,
}

impl Trajectory {
    fn phi(&self, t: f64) -> Vector3<f64> {
        t * self.omega0 + t * t * self.alpha
    }

    fn quaternion(&self, t: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_scaled_axis(self.phi(t)) * self.q0
    }

    fn rotation(&self, t: f64) -> Matrix3<f64> {
        self.quaternion(t).to_rotation_matrix().into_inner()
    }

    fn direction_cosines(&self, t: f64) -> SVector<f64, 9> {
        *DirectionCosines::from_rotation(&self.rotation(t)).as_vector()
    }

    fn lambda(&self, t: f64) -> Vector4<f64> {
        let q = self.quaternion(t);
        Vector4::new(q.w, q.i, q.j, q.k)
    }

    /// Closed-form ω(t) = J_l(φ) φ̇ (R = exp(φ̂) R0 ⇒ Ṙ Rᵀ = (J_l(φ) φ̇)^).
    fn omega(&self, t: f64) -> Vector3<f64> {
        let phi = self.phi(t);
        let phi_dot = self.omega0 + 2.0 * t * self.alpha;
        let theta = phi.norm();
        let p = skew(&phi);
        let (a, b) = if theta < 1e-6 {
            (
                0.5 - theta * theta / 24.0,
                1.0 / 6.0 - theta * theta / 120.0,
            )
        } else {
            (
                (1.0 - theta.cos()) / (theta * theta),
                (theta - theta.sin()) / theta.powi(3),
            )
        };
        (Matrix3::identity() + a * p + b * p * p) * phi_dot
    }
}

/// 5-point central first derivative.
fn d1<const N: usize>(f: impl Fn(f64) -> SVector<f64, N>, t: f64, h: f64) -> SVector<f64, N> {
    (-f(t + 2.0 * h) + 8.0 * f(t + h) - 8.0 * f(t - h) + f(t - 2.0 * h)) / (12.0 * h)
}

/// 5-point central second derivative.
fn d2<const N: usize>(f: impl Fn(f64) -> SVector<f64, N>, t: f64, h: f64) -> SVector<f64, N> {
    (-f(t + 2.0 * h) + 16.0 * f(t + h) - 30.0 * f(t) + 16.0 * f(t - h) - f(t - 2.0 * h))
        / (12.0 * h * h)
}

const H1: f64 = 1e-3;
const H2: f64 = 2e-3;

fn trajectory() -> impl Strategy<Value = Trajectory> {
    (
        vector(1.5),
        vector(1.0),
        prop::array::uniform4(-1.0f64..1.0).prop_filter("away from zero", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        }),
    )
        .prop_map(|(omega0, alpha, q)| Trajectory {
            omega0,
            alpha,
            q0: UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
        })
}

fn lambda_from(v: &Vector4<f64>) -> EulerParameters {
    EulerParameters::new(v[0], v[1], v[2], v[3])
}

// ---------------------------------------------------------------------------------------------
// Desired angular velocity and acceleration
// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On the same trajectory, (ω_d, ω̇_d) from direction cosines (x_rd, ẋ_rd, ẍ_rd) and from
    /// Euler parameters (λ_d, λ̇_d, λ̈_d), with the coordinate rates from finite differences,
    /// agree with each other, with the closed-form ω(t) and with the finite difference of ω(t).
    #[test]
    fn desired_angular_motion_from_both_representations(traj in trajectory(), t in -1.0f64..1.0) {
        let omega_true = traj.omega(t);
        let omega_dot_true = d1(|s| traj.omega(s), t, H1);

        let x_rd = DirectionCosines::from_vector(traj.direction_cosines(t));
        let xdot = d1(|s| traj.direction_cosines(s), t, H1);
        let xddot = d2(|s| traj.direction_cosines(s), t, H2);
        let (omega_dc, omega_dot_dc) =
            angular_motion_from_direction_cosines(&x_rd, &xdot, &xddot).unwrap();

        let lambda = lambda_from(&traj.lambda(t));
        let lambda_dot = d1(|s| traj.lambda(s), t, H1);
        let lambda_ddot = d2(|s| traj.lambda(s), t, H2);
        let (omega_ep, omega_dot_ep) =
            angular_motion_from_euler_parameters(&lambda, &lambda_dot, &lambda_ddot).unwrap();

        prop_assert!((omega_dc - omega_true).norm() <= 1e-10, "{}", (omega_dc - omega_true).norm());
        prop_assert!((omega_ep - omega_true).norm() <= 1e-10, "{}", (omega_ep - omega_true).norm());
        prop_assert!((omega_dot_dc - omega_dot_true).norm() <= 1e-8,
            "{}", (omega_dot_dc - omega_dot_true).norm());
        prop_assert!((omega_dot_ep - omega_dot_true).norm() <= 1e-8,
            "{}", (omega_dot_ep - omega_dot_true).norm());
        prop_assert!((omega_dot_dc - omega_dot_ep).norm() <= 1e-8);

        // The constructors give the same reference.
        let (p, v, a) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.0, -0.1), Vector3::z());
        let from_dc = PoseReference::from_direction_cosines(p, v, a, &x_rd, &xdot, &xddot).unwrap();
        let from_ep = PoseReference::from_euler_parameters(p, v, a, &lambda, &lambda_dot, &lambda_ddot)
            .unwrap();
        prop_assert!((from_dc.orientation - traj.rotation(t)).amax() <= 1e-15);
        prop_assert!((from_ep.orientation - traj.rotation(t)).amax() <= 1e-14);
        prop_assert!((from_dc.angular_velocity - from_ep.angular_velocity).norm() <= 2e-10);
        prop_assert!((from_dc.angular_acceleration - from_ep.angular_acceleration).norm() <= 2e-8);
        prop_assert_eq!((from_ep.position, from_ep.velocity, from_ep.acceleration), (p, v, a));
    }

    /// The forward maps (eq. 4.63–4.65 and the corrected eq. 4.66) against finite differences of
    /// the trajectory, given the true ω and the finite-difference ω̇.
    #[test]
    fn coordinate_rates_match_finite_differences(traj in trajectory(), t in -1.0f64..1.0) {
        let omega = traj.omega(t);
        let omega_dot = d1(|s| traj.omega(s), t, H1);
        let (xdot, xddot) = direction_cosine_rates(&traj.rotation(t), &omega, &omega_dot).unwrap();
        prop_assert!((xdot - d1(|s| traj.direction_cosines(s), t, H1)).amax() <= 1e-10);
        prop_assert!((xddot - d2(|s| traj.direction_cosines(s), t, H2)).amax() <= 1e-8);
        let (ldot, lddot) = euler_parameter_rates(&lambda_from(&traj.lambda(t)), &omega, &omega_dot)
            .unwrap();
        prop_assert!((ldot - d1(|s| traj.lambda(s), t, H1)).amax() <= 1e-10);
        prop_assert!((lddot - d2(|s| traj.lambda(s), t, H2)).amax() <= 1e-8);
    }

    /// Exact round trip (ω, ω̇) → coordinate rates → (ω, ω̇) for both representations, and the
    /// R term of the direction-cosine formula, ½Rᵀ(x_r, ω)ẋ_r = ½Σ(s_iᵀω)ṡ_i, vanishes on a
    /// consistent trajectory (as stated in the module documentation).
    #[test]
    fn round_trip_is_exact(q in prop::array::uniform4(-1.0f64..1.0)
                               .prop_filter("nonzero", |q| q.iter().map(|v| v * v).sum::<f64>() > 0.01),
                           omega in vector(3.0), omega_dot in vector(3.0)) {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        let r = q.to_rotation_matrix().into_inner();
        let (xdot, xddot) = direction_cosine_rates(&r, &omega, &omega_dot).unwrap();
        let (w, wd) = angular_motion_from_direction_cosines(&DirectionCosines::from_rotation(&r), &xdot, &xddot)
            .unwrap();
        prop_assert!((w - omega).norm() <= 1e-14 && (wd - omega_dot).norm() <= 1e-13);
        let r_term: Vector3<f64> = (0..3)
            .map(|i| r.column(i).dot(&omega) * xdot.fixed_rows::<3>(3 * i))
            .sum();
        prop_assert!(r_term.norm() <= 1e-13, "{}", r_term.norm());

        let lambda = EulerParameters::new(q.w, q.i, q.j, q.k);
        let (ldot, lddot) = euler_parameter_rates(&lambda, &omega, &omega_dot).unwrap();
        prop_assert!(ldot.dot(&lambda.to_vector()).abs() <= 1e-14); // tangent to the unit sphere
        let (w, wd) = angular_motion_from_euler_parameters(&lambda, &ldot, &lddot).unwrap();
        prop_assert!((w - omega).norm() <= 1e-14 && (wd - omega_dot).norm() <= 1e-13);
    }
}

/// The printed eq. 4.66 and eq. 4.67 are wrong; the corrected ones are right. With λ̈ from
/// finite differences of a trajectory: ¼λ̌ω̇ − ½|ω|²λ misses by O(|ω̇| + |ω|²), and 4λ̌ᵀλ̈ gives
/// 2ω̇ (the printed 4λ̌λ̈ does not even have the right shape: λ̌ is 4×3).
#[test]
fn printed_euler_parameter_accelerations_are_misprints() {
    let traj = Trajectory {
        omega0: Vector3::new(0.8, -0.5, 1.1),
        alpha: Vector3::new(-0.6, 0.9, 0.3),
        q0: UnitQuaternion::from_scaled_axis(Vector3::new(0.2, 0.4, -0.7)),
    };
    let t = 0.4;
    let lambda = lambda_from(&traj.lambda(t));
    let check = lambda.lambda_check();
    let omega = traj.omega(t);
    let omega_dot = d1(|s| traj.omega(s), t, H1);
    let lambda_ddot = d2(|s| traj.lambda(s), t, H2);

    let corrected = 0.5 * check * omega_dot - 0.25 * omega.norm_squared() * lambda.to_vector();
    let printed = 0.25 * check * omega_dot - 0.5 * omega.norm_squared() * lambda.to_vector();
    let corrected_error = (corrected - lambda_ddot).norm();
    let printed_error = (printed - lambda_ddot).norm();
    eprintln!("eq. 4.66: corrected error {corrected_error:e}, printed error {printed_error:e}");
    assert!(corrected_error <= 1e-9);
    assert!(printed_error >= 0.1);

    let from_corrected: Vector3<f64> = 2.0 * check.transpose() * lambda_ddot;
    let from_printed_factor: Vector3<f64> = 4.0 * check.transpose() * lambda_ddot;
    assert!((from_corrected - omega_dot).norm() <= 1e-8);
    assert!((from_printed_factor - 2.0 * omega_dot).norm() <= 2e-8);
}

#[test]
fn invalid_trajectories_are_reported() {
    let z9 = SVector::<f64, 9>::zeros();
    let z4 = Vector4::zeros();
    let not_rotation = DirectionCosines::from_rotation(&(1.1 * Matrix3::identity()));
    assert!(matches!(
        angular_motion_from_direction_cosines(&not_rotation, &z9, &z9),
        Err(OscError::InvalidArgument {
            argument: "x_rd",
            ..
        })
    ));
    let mut nan9 = z9;
    nan9[4] = f64::NAN;
    let identity = DirectionCosines::from_rotation(&Matrix3::identity());
    assert!(matches!(
        angular_motion_from_direction_cosines(&identity, &z9, &nan9),
        Err(OscError::NonFinite {
            argument: "xddot_rd",
            index: 4
        })
    ));
    let long = EulerParameters::new(1.0, 0.0, 0.01, 0.0);
    assert!(matches!(
        angular_motion_from_euler_parameters(&long, &z4, &z4),
        Err(OscError::InvalidArgument {
            argument: "lambda_d",
            ..
        })
    ));
    assert!(matches!(
        euler_parameter_rates(&long, &Vector3::zeros(), &Vector3::zeros()),
        Err(OscError::InvalidArgument {
            argument: "lambda",
            ..
        })
    ));
    assert!(matches!(
        direction_cosine_rates(
            &(-Matrix3::identity()),
            &Vector3::zeros(),
            &Vector3::zeros()
        ),
        Err(OscError::InvalidArgument { argument: "r", .. })
    ));
    let p = Vector3::zeros();
    assert!(matches!(
        PoseReference::new(
            p,
            p,
            Vector3::new(0.0, f64::NAN, 0.0),
            Matrix3::identity(),
            p,
            p
        ),
        Err(OscError::NonFinite {
            argument: "acceleration",
            index: 1
        })
    ));
    assert!(matches!(
        PoseReference::stationary(p, 2.0 * Matrix3::identity()),
        Err(OscError::InvalidArgument {
            argument: "orientation",
            ..
        })
    ));
    let held = PoseReference::stationary(Vector3::x(), Matrix3::identity()).unwrap();
    assert_eq!(
        held.velocity + held.angular_velocity + held.angular_acceleration,
        p
    );
}

#[test]
fn goal_velocity_saturates_without_overflow() {
    // A goal 1e160 m away: |e|² overflows, but the command is still V_max along e.
    let x = Vector3::new(0.1, -0.2, 0.3);
    let far = Vector3::new(1e160, 2e160, -2e160);
    let v = goal_velocity(&x, &far, 100.0, 20.0, 0.5).unwrap();
    assert!((v.norm() - 0.5).abs() < 1e-15, "{v}");
    assert!(
        (v.normalize() - Vector3::new(1.0, 2.0, -2.0) / 3.0).norm() < 1e-15,
        "{v}"
    );
    // k_p = 1e156 (k_p/k_v · |e| overflows): the same saturated command, not k_p = 0.
    let near = x + Vector3::new(0.0, 0.0, 1e-3);
    let v = goal_velocity(&x, &near, 1e156, 1e-10, 0.5).unwrap();
    assert!((v - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15, "{v}");
    // Positions at ±1e308 (x_g − x itself overflows).
    let v = goal_velocity(
        &Vector3::new(-1e308, 0.0, 0.0),
        &Vector3::new(1e308, 0.0, 0.0),
        1.0,
        1.0,
        2.0,
    )
    .unwrap();
    assert_eq!(v, Vector3::new(2.0, 0.0, 0.0));
    // No speed limit (V_max = f64::MAX) and an overflowing product: finite, along e.
    let v = goal_velocity(&x, &far, 1e200, 1.0, f64::MAX).unwrap();
    assert!(
        v.iter().all(|c| c.is_finite()) && v.y > 0.0 && v.z < 0.0,
        "{v}"
    );
    // Below the limit the law is unchanged: (k_p/k_v)(x_g − x).
    let v = goal_velocity(&x, &near, 100.0, 20.0, 0.5).unwrap();
    assert!((v - Vector3::new(0.0, 0.0, 5e-3)).norm() < 1e-17, "{v}");
    // The angular law likewise.
    let w = goal_angular_velocity(&Vector3::new(0.0, 3.0, 0.0), 1e300, 1e-300, 1.5).unwrap();
    assert!((w - Vector3::new(0.0, -1.5, 0.0)).norm() < 1e-15, "{w}");
}
