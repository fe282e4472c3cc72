//! References for operational-space motion control: the velocity-saturated goal law
//! (§4.3.3, eq. 4.29–4.33) and desired angular velocities and accelerations from orientation
//! trajectories (§4.4.5, eq. 4.62–4.68), collected in a [`PoseReference`].
//!
//! ## Goal position with a speed limit (§4.3.3)
//!
//! The PD law F* = −k_v ẋ − k_p (x − x_g) (eq. 4.28) is a velocity servo F* = −k_v(ẋ − ẋ_d)
//! (eq. 4.29) with ẋ_d = (k_p/k_v)(x_g − x) (eq. 4.30). Limiting the magnitude of ẋ_d to V_max
//! while keeping its direction gives F* = −k_v(ẋ − ν ẋ_d) (eq. 4.31) with
//! ν = sat(V_max/|ẋ_d|) (eq. 4.32). [`goal_velocity`] returns the commanded velocity ν ẋ_d,
//! [`goal_angular_velocity`] the same for orientation, with ω_d = −(k_p/k_v) δΦ.
//!
//! ## Desired angular motion (§4.4.5, "Trajectory Tracking")
//!
//! ω_d = E_r⁺(x_rd) ẋ_rd and ω̇_d = E_r⁺(ẍ_rd − Ė_r ω_d) (eq. 4.62), written out:
//!
//! * direction cosines ([`angular_motion_from_direction_cosines`]): ω_d = ½E_rᵀ ẋ_rd and
//!   ω̇_d = ½E_rᵀ ẍ_rd + ½Rᵀ(x_rd, ω_d) ẋ_rd as printed after eq. 4.65. The algebra and the
//!   sign of the R term are right; note however that on a consistent trajectory
//!   (S orthonormal, ẋ_rd = E_r ω_d) the R term vanishes identically,
//!   Rᵀẋ = Σ (s_iᵀω) ω × s_i = ω × (SSᵀω) = ω × ω = 0 (and so does E_rᵀRω), so
//!   ω̇_d = ½E_rᵀ ẍ_rd. It is kept as printed: it costs nothing and changes nothing there.
//! * Euler parameters ([`angular_motion_from_euler_parameters`]): ω_d = 2λ̌ᵀλ̇_d
//!   (E_r⁺ = 4E_rᵀ = 2λ̌ᵀ, eq. 2.45) and ω̇_d = 2λ̌ᵀ(λ_d) λ̈_d. **Misprints in eq. 4.66–4.68**:
//!   from λ̇ = ½λ̌ω (eq. 2.28) and λ̌(λ̇)ω = −½|ω|²λ the second derivative is
//!   λ̈ = ½λ̌ω̇ − ¼(ωᵀω)λ; the notes print the factors exchanged (¼λ̌ω̇ − ½(ωᵀω)λ, eq. 4.66).
//!   Inverting with λ̌ᵀλ̌ = I₃ and λ̌ᵀλ = 0 gives ω̇ = 2λ̌ᵀλ̈; eq. 4.67–4.68 print 4λ̌λ̈ (a wrong
//!   factor, following from the misprinted 4.66, and λ̌ for λ̌ᵀ, which does not even have the
//!   right shape).
//!
//! The forward maps, from (ω, ω̇) to the rates of the coordinates, are
//! [`direction_cosine_rates`] (eq. 4.63–4.65) and [`euler_parameter_rates`] (eq. 2.28 and the
//! corrected eq. 4.66).
//!
//! All functions work on fixed-size nalgebra types and never allocate (the error path formats a
//! message).

use nalgebra::{Matrix3, SVector, Vector3, Vector4};

use super::orientation_error::unit_euler_parameters;
use crate::error::check_finite;
use crate::spatial::representation::{
    DirectionCosines, EulerParameters, ROTATION_TOLERANCE, check_rotation,
};
use crate::{OscError, Result};

/// The saturation function of eq. 4.33: sat(x) = x for |x| ≤ 1, sgn(x) for |x| > 1.
/// NaN is returned unchanged.
#[inline]
pub fn sat(x: f64) -> f64 {
    if x.abs() <= 1.0 { x } else { x.signum() }
}

/// Checks the gains of the goal law: k_p ≥ 0, k_v > 0, limit ≥ 0, all finite.
fn check_goal_gains(k_p: f64, k_v: f64, limit_name: &'static str, limit: f64) -> Result<()> {
    check_finite("k_p", &[k_p])?;
    check_finite("k_v", &[k_v])?;
    check_finite(limit_name, &[limit])?;
    let invalid = |argument: &'static str, reason: &str| {
        Err(OscError::InvalidArgument {
            argument,
            reason: reason.into(),
        })
    };
    if k_p < 0.0 {
        return invalid("k_p", "the position gain must be non-negative");
    }
    if k_v <= 0.0 {
        return invalid("k_v", "the velocity gain must be positive (it divides k_p)");
    }
    if limit < 0.0 {
        return invalid(limit_name, "the speed limit must be non-negative");
    }
    Ok(())
}

/// `ratio · (to − from)` with its magnitude limited to `limit`, without overflow: the direction
/// and the magnitude are formed separately (the difference halved, then scaled by its largest
/// component), so a goal 1e160 m away or a gain ratio of 1e156 give a velocity of magnitude
/// `limit` along the error instead of a norm that overflows to ∞ and a zero command.
fn limited_gain_times_difference(
    ratio: f64,
    to: &Vector3<f64>,
    from: &Vector3<f64>,
    limit: f64,
) -> Vector3<f64> {
    let half = to * 0.5 - from * 0.5; // finite for finite inputs
    let scale = half.amax();
    if scale == 0.0 || ratio == 0.0 {
        return Vector3::zeros();
    }
    let unit = half / scale; // largest component ±1
    let length = unit.norm(); // in [1, √3]
    let magnitude = (ratio * (2.0 * scale) * length).min(limit);
    unit * (magnitude / length)
}

/// The commanded velocity ν ẋ_d of the speed-limited goal law (eq. 4.30–4.32):
/// ẋ_d = (k_p/k_v)(x_g − x), ν = sat(V_max/|ẋ_d|).
///
/// The result points from `x` to `x_goal` and has magnitude min(V_max, (k_p/k_v)|x_g − x|).
/// The servo input is then F* = −k_v(ẋ − ν ẋ_d) (eq. 4.31). For no speed limit pass
/// `v_max = f64::MAX`.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for k_p < 0, k_v ≤ 0 or
/// V_max < 0.
pub fn goal_velocity(
    x: &Vector3<f64>,
    x_goal: &Vector3<f64>,
    k_p: f64,
    k_v: f64,
    v_max: f64,
) -> Result<Vector3<f64>> {
    check_finite("x", x.as_slice())?;
    check_finite("x_goal", x_goal.as_slice())?;
    check_goal_gains(k_p, k_v, "v_max", v_max)?;
    Ok(limited_gain_times_difference(k_p / k_v, x_goal, x, v_max))
}

/// The commanded angular velocity of the speed-limited goal law for orientation: the analogue
/// of eq. 4.30–4.32 for 𝓜* = −k_p δΦ − k_v ω (§4.4.5, "Goal-Position Control"), i.e.
/// ω_d = −(k_p/k_v) δΦ with its magnitude limited to `omega_max` and 𝓜* = −k_v(ω − ν ω_d).
///
/// `delta_phi` is the instantaneous angular error δΦ (R = exp(δΦ̂) R_d) from any of the
/// functions of [`super::orientation_error`]. The result has magnitude
/// min(ω_max, (k_p/k_v)|δΦ|) and the direction of −δΦ.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] for k_p < 0, k_v ≤ 0 or
/// ω_max < 0.
pub fn goal_angular_velocity(
    delta_phi: &Vector3<f64>,
    k_p: f64,
    k_v: f64,
    omega_max: f64,
) -> Result<Vector3<f64>> {
    check_finite("delta_phi", delta_phi.as_slice())?;
    check_goal_gains(k_p, k_v, "omega_max", omega_max)?;
    Ok(limited_gain_times_difference(
        k_p / k_v,
        &Vector3::zeros(),
        delta_phi,
        omega_max,
    ))
}

/// The i-th 3-block (s_i) of a stacked 9-vector (s1; s2; s3).
#[inline]
fn block(x: &SVector<f64, 9>, i: usize) -> Vector3<f64> {
    x.fixed_rows::<3>(3 * i).into_owned()
}

/// Checks that the direction cosines `x_r` form a rotation matrix and returns it.
fn checked_rotation(argument: &'static str, x_r: &DirectionCosines) -> Result<Matrix3<f64>> {
    let s = x_r.to_matrix();
    check_rotation(argument, &s, ROTATION_TOLERANCE)?;
    Ok(s)
}

/// Desired angular velocity and acceleration (ω_d, ω̇_d) from a direction-cosine trajectory
/// (x_rd, ẋ_rd, ẍ_rd) (§4.4.5, eq. 4.62–4.65 and the text after them):
///
/// ```text
/// ω_d = E_r⁺(x_rd) ẋ_rd = ½E_rᵀ(x_rd) ẋ_rd,
/// ω̇_d = ½E_rᵀ(x_rd) ẍ_rd + ½Rᵀ(x_rd, ω_d) ẋ_rd,   R = ((s1dᵀω_d) I₃; (s2dᵀω_d) I₃; (s3dᵀω_d) I₃).
/// ```
///
/// With E_rᵀ = (ŝ1 ŝ2 ŝ3): ω_d = ½ Σ s_id × ṡ_id, ω̇_d = ½ Σ s_id × s̈_id + ½ Σ (s_idᵀω_d) ṡ_id.
/// The R term is zero on a consistent trajectory (see the [module documentation](self)). Since
/// E_rᵀE_r = 2I₃, ω_d is the least-squares solution of E_r ω = ẋ_rd: a component of ẋ_rd that
/// is not a rigid rotation rate is discarded.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if x_rd is not a rotation
/// matrix within [`ROTATION_TOLERANCE`].
pub fn angular_motion_from_direction_cosines(
    x_rd: &DirectionCosines,
    xdot_rd: &SVector<f64, 9>,
    xddot_rd: &SVector<f64, 9>,
) -> Result<(Vector3<f64>, Vector3<f64>)> {
    checked_rotation("x_rd", x_rd)?;
    check_finite("xdot_rd", xdot_rd.as_slice())?;
    check_finite("xddot_rd", xddot_rd.as_slice())?;
    let e_r_t = x_rd.e_r().transpose();
    let omega = 0.5 * e_r_t * xdot_rd;
    // ½Rᵀ(x_rd, ω_d) ẋ_rd = ½ Σ (s_idᵀ ω_d) ṡ_id.
    let r_term = (0..3).fold(Vector3::zeros(), |acc, i| {
        acc + block(x_rd.as_vector(), i).dot(&omega) * block(xdot_rd, i)
    });
    let omega_dot = 0.5 * e_r_t * xddot_rd + 0.5 * r_term;
    Ok((omega, omega_dot))
}

/// Desired angular velocity and acceleration (ω_d, ω̇_d) from an Euler-parameter trajectory
/// (λ_d, λ̇_d, λ̈_d) (§4.4.5):
///
/// ```text
/// ω_d = E_r⁺(λ_d) λ̇_d = 2λ̌ᵀ(λ_d) λ̇_d,   ω̇_d = 2λ̌ᵀ(λ_d) λ̈_d.
/// ```
///
/// The acceleration is the corrected eq. 4.67–4.68 (printed 4λ̌λ̈, see the
/// [module documentation](self)); it is exact, because the other term 2λ̌ᵀ(λ̇_d)λ̇_d of the
/// time derivative of ω_d = 2λ̌ᵀ(λ_d)λ̇_d is twice the vector part of the quaternion product
/// λ̇_d ⊗ λ̇_d* = (|λ̇_d|², 0), which is zero.
/// λ_d is normalised first; a component of λ̇_d along λ_d (which a unit trajectory cannot
/// have) is discarded by λ̌ᵀ.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if λ_d violates eq. 1.24 by
/// more than [`EULER_PARAMETERS_NORMALITY_TOLERANCE`](crate::spatial::representation::EULER_PARAMETERS_NORMALITY_TOLERANCE).
pub fn angular_motion_from_euler_parameters(
    lambda_d: &EulerParameters,
    lambda_dot_d: &Vector4<f64>,
    lambda_ddot_d: &Vector4<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>)> {
    let lambda_d = unit_euler_parameters("lambda_d", lambda_d)?;
    check_finite("lambda_dot_d", lambda_dot_d.as_slice())?;
    check_finite("lambda_ddot_d", lambda_ddot_d.as_slice())?;
    let e_r_plus = lambda_d.e_r_left_inverse();
    Ok((e_r_plus * lambda_dot_d, e_r_plus * lambda_ddot_d))
}

/// The direction-cosine rates (ẋ_r, ẍ_r) of the orientation `r` = (s1 s2 s3) moving with
/// angular velocity ω and angular acceleration ω̇ (in R0): ṡ_i = ω × s_i (eq. 2.20–2.26) and
/// s̈_i = ω̇ × s_i + ω × (ω × s_i) = −ŝ_i ω̇ + (s_iᵀω) ω − |ω|² s_i (eq. 4.63–4.65), i.e.
/// ẋ_r = E_r ω and ẍ_r = E_r ω̇ + R(x_r, ω) ω − (ωᵀω) x_r.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if `r` is not a rotation
/// matrix within [`ROTATION_TOLERANCE`].
pub fn direction_cosine_rates(
    r: &Matrix3<f64>,
    omega: &Vector3<f64>,
    omega_dot: &Vector3<f64>,
) -> Result<(SVector<f64, 9>, SVector<f64, 9>)> {
    check_rotation("r", r, ROTATION_TOLERANCE)?;
    check_finite("omega", omega.as_slice())?;
    check_finite("omega_dot", omega_dot.as_slice())?;
    let mut xdot = SVector::<f64, 9>::zeros();
    let mut xddot = SVector::<f64, 9>::zeros();
    for i in 0..3 {
        let s = r.column(i).into_owned();
        let s_dot = omega.cross(&s);
        let s_ddot = omega_dot.cross(&s) + omega.cross(&s_dot);
        xdot.fixed_rows_mut::<3>(3 * i).copy_from(&s_dot);
        xddot.fixed_rows_mut::<3>(3 * i).copy_from(&s_ddot);
    }
    Ok((xdot, xddot))
}

/// The Euler-parameter rates (λ̇, λ̈) of the orientation λ moving with angular velocity ω and
/// angular acceleration ω̇ (in R0): λ̇ = ½λ̌ω (eq. 2.28) and
/// λ̈ = ½λ̌ω̇ − ¼(ωᵀω)λ — eq. 4.66 with its misprinted factors corrected (the notes print
/// ¼λ̌ω̇ − ½(ωᵀω)λ). λ is normalised first.
///
/// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if λ violates eq. 1.24 by
/// more than [`EULER_PARAMETERS_NORMALITY_TOLERANCE`](crate::spatial::representation::EULER_PARAMETERS_NORMALITY_TOLERANCE).
pub fn euler_parameter_rates(
    lambda: &EulerParameters,
    omega: &Vector3<f64>,
    omega_dot: &Vector3<f64>,
) -> Result<(Vector4<f64>, Vector4<f64>)> {
    let lambda = unit_euler_parameters("lambda", lambda)?;
    check_finite("omega", omega.as_slice())?;
    check_finite("omega_dot", omega_dot.as_slice())?;
    let check = lambda.lambda_check();
    let lambda_dot = 0.5 * check * omega;
    let lambda_ddot = 0.5 * check * omega_dot - 0.25 * omega.norm_squared() * lambda.to_vector();
    Ok((lambda_dot, lambda_ddot))
}

/// A pose set-point: the goal of the goal-position (§4.3.3) and passive (§4.3.1)
/// controllers, a position x_g of the operational point and an orientation R_g, in R0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSetPoint {
    /// x_g, the goal position of the operational point.
    pub position: Vector3<f64>,
    /// R_g, the goal orientation (columns s1, s2, s3).
    pub orientation: Matrix3<f64>,
}

impl PoseSetPoint {
    /// A set-point, checked.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if `orientation` is not a
    /// rotation matrix within [`ROTATION_TOLERANCE`].
    pub fn new(position: Vector3<f64>, orientation: Matrix3<f64>) -> Result<Self> {
        check_finite("position", position.as_slice())?;
        check_rotation("orientation", &orientation, ROTATION_TOLERANCE)?;
        Ok(Self {
            position,
            orientation,
        })
    }

    /// A position goal with the identity orientation (for tasks that do not control the
    /// orientation).
    ///
    /// Errors: [`OscError::NonFinite`].
    pub fn at_position(position: Vector3<f64>) -> Result<Self> {
        Self::new(position, Matrix3::identity())
    }
}

impl From<PoseSetPoint> for PoseReference {
    /// The set-point held at rest (zero velocities and accelerations).
    fn from(goal: PoseSetPoint) -> Self {
        Self {
            position: goal.position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            orientation: goal.orientation,
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}

/// A desired end-effector motion at one instant, in the base frame R0: what the
/// trajectory-tracking servo of §4.4.5 consumes,
/// 𝓕* = ẍ_pd − k_p(x_p − x_pd) − k_v(ẋ_p − ẋ_pd) and
/// 𝓜* = ω̇_d − k_p δΦ − k_v(ω − ω_d).
///
/// Position in Cartesian coordinates (E_p = I₃); the orientation as a rotation matrix, with the
/// angular velocity and acceleration (not coordinate rates). A goal (§4.3.3) is a
/// [`PoseSetPoint`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseReference {
    /// x_pd, desired position of the operational point.
    pub position: Vector3<f64>,
    /// ẋ_pd, desired linear velocity.
    pub velocity: Vector3<f64>,
    /// ẍ_pd, desired linear acceleration.
    pub acceleration: Vector3<f64>,
    /// R_d, desired orientation (columns s1d, s2d, s3d).
    pub orientation: Matrix3<f64>,
    /// ω_d, desired angular velocity.
    pub angular_velocity: Vector3<f64>,
    /// ω̇_d, desired angular acceleration.
    pub angular_acceleration: Vector3<f64>,
}

impl PoseReference {
    /// A reference from its six parts, checked.
    ///
    /// Errors: [`OscError::NonFinite`], [`OscError::InvalidArgument`] if `orientation` is not a
    /// rotation matrix within [`ROTATION_TOLERANCE`].
    pub fn new(
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        acceleration: Vector3<f64>,
        orientation: Matrix3<f64>,
        angular_velocity: Vector3<f64>,
        angular_acceleration: Vector3<f64>,
    ) -> Result<Self> {
        check_finite("position", position.as_slice())?;
        check_finite("velocity", velocity.as_slice())?;
        check_finite("acceleration", acceleration.as_slice())?;
        check_rotation("orientation", &orientation, ROTATION_TOLERANCE)?;
        check_finite("angular_velocity", angular_velocity.as_slice())?;
        check_finite("angular_acceleration", angular_acceleration.as_slice())?;
        Ok(Self {
            position,
            velocity,
            acceleration,
            orientation,
            angular_velocity,
            angular_acceleration,
        })
    }

    /// A pose held at rest: zero velocities and accelerations (a goal, §4.3.3).
    ///
    /// Errors: as [`PoseReference::new`].
    pub fn stationary(position: Vector3<f64>, orientation: Matrix3<f64>) -> Result<Self> {
        Self::new(
            position,
            Vector3::zeros(),
            Vector3::zeros(),
            orientation,
            Vector3::zeros(),
            Vector3::zeros(),
        )
    }

    /// From a position trajectory (x_pd, ẋ_pd, ẍ_pd) and a direction-cosine orientation
    /// trajectory (x_rd, ẋ_rd, ẍ_rd), with ω_d, ω̇_d from
    /// [`angular_motion_from_direction_cosines`].
    ///
    /// Errors: as [`PoseReference::new`] and [`angular_motion_from_direction_cosines`].
    pub fn from_direction_cosines(
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        acceleration: Vector3<f64>,
        x_rd: &DirectionCosines,
        xdot_rd: &SVector<f64, 9>,
        xddot_rd: &SVector<f64, 9>,
    ) -> Result<Self> {
        let (omega, omega_dot) = angular_motion_from_direction_cosines(x_rd, xdot_rd, xddot_rd)?;
        Self::new(
            position,
            velocity,
            acceleration,
            x_rd.to_matrix(),
            omega,
            omega_dot,
        )
    }

    /// From a position trajectory (x_pd, ẋ_pd, ẍ_pd) and an Euler-parameter orientation
    /// trajectory (λ_d, λ̇_d, λ̈_d), with ω_d, ω̇_d from
    /// [`angular_motion_from_euler_parameters`]; the orientation is the rotation matrix of the
    /// normalised λ_d (eq. 1.25).
    ///
    /// Errors: as [`PoseReference::new`] and [`angular_motion_from_euler_parameters`].
    pub fn from_euler_parameters(
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        acceleration: Vector3<f64>,
        lambda_d: &EulerParameters,
        lambda_dot_d: &Vector4<f64>,
        lambda_ddot_d: &Vector4<f64>,
    ) -> Result<Self> {
        let (omega, omega_dot) =
            angular_motion_from_euler_parameters(lambda_d, lambda_dot_d, lambda_ddot_d)?;
        let orientation = unit_euler_parameters("lambda_d", lambda_d)?.to_rotation();
        Self::new(
            position,
            velocity,
            acceleration,
            orientation,
            omega,
            omega_dot,
        )
    }
}
