//! Module-level functions on position and orientation representations (§1.3, §2.1-2.2 of the
//! notes): E(x), E⁺(x), conversions between rotation matrices and coordinates, orientation
//! errors δΦ (eq. 4.60-4.61), desired angular motion from orientation trajectories
//! (eq. 4.62-4.68) and the selection matrices Ω, Ω̄ (eq. 4.39-4.40).

use nalgebra::{DMatrix, SVector, Vector4};
use osc_core::operational::reference::{
    angular_motion_from_direction_cosines, angular_motion_from_euler_parameters,
    direction_cosine_rates, euler_parameter_rates,
};
use osc_core::operational::selection::SelectionMatrices;
use osc_core::spatial::representation::{
    DirectionCosines, EulerAngles, EulerParameters, orientation_coordinates,
    orientation_from_coordinates, position_coordinates, position_from_coordinates,
    representation_left_inverse, representation_matrix as core_representation_matrix,
};
use osc_core::spatial::rotation_vector as core_rotation_vector;
use osc_core::spatial::{Transform, skew as core_skew};
use pyo3::prelude::*;

use crate::args;
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};

type Out<'py> = PyResult<Bound<'py, PyAny>>;

/// E(x) = diag(E_p(x_p), E_r(x_r)) (eq. 2.17): the (3 + m_r) × 6 matrix with ẋ = E(x) [v; ω]
/// (eq. 2.16, 2.35) for the position coordinates `x_p` (3) of `position_rep` ("cartesian",
/// "cylindrical" (ρ, θ, z), "spherical" (ρ, θ, φ)) and the orientation coordinates `x_r` of
/// `orientation_rep` ("direction_cosines" (9: s1, s2, s3), "euler_angles" (3: ZXZ ψ, θ, φ),
/// "euler_parameters" (4: λ0..λ3)).
///
/// Raises:
///     OscError: wrong lengths, NaN/inf, or a singular representation (cylindrical ρ = 0,
///     spherical ρ sin φ = 0, Euler angles sin θ = 0), where E does not exist.
#[pyfunction]
pub(crate) fn representation_matrix<'py>(
    py: Python<'py>,
    position_rep: &Bound<'py, PyAny>,
    orientation_rep: &Bound<'py, PyAny>,
    x_p: &Bound<'py, PyAny>,
    x_r: &Bound<'py, PyAny>,
) -> Out<'py> {
    let pos = args::position_representation(position_rep)?;
    let rot = args::orientation_representation(orientation_rep)?;
    let x_p = arrays::vector(x_p, "x_p", Some(3))?;
    let x_r = arrays::vector(x_r, "x_r", Some(rot.dim()))?;
    let mut e = DMatrix::zeros(3 + rot.dim(), 6);
    core_representation_matrix(pos, &x_p, rot, &x_r, &mut e).py()?;
    arrays::output_dmatrix(py, "representation_matrix", &e, None)
}

/// The left inverse E⁺(x) = diag(E_p⁻¹, E_r⁺) (eq. 2.39-2.45): 6 × (3 + m_r), with
/// [v; ω] = E⁺(x) ẋ and E⁺E = I₆ wherever E exists. Finite for every finite x. See
/// `representation_matrix` for the arguments.
#[pyfunction]
#[pyo3(name = "representation_left_inverse")]
pub(crate) fn representation_left_inverse_matrix<'py>(
    py: Python<'py>,
    position_rep: &Bound<'py, PyAny>,
    orientation_rep: &Bound<'py, PyAny>,
    x_p: &Bound<'py, PyAny>,
    x_r: &Bound<'py, PyAny>,
) -> Out<'py> {
    let pos = args::position_representation(position_rep)?;
    let rot = args::orientation_representation(orientation_rep)?;
    let x_p = arrays::vector(x_p, "x_p", Some(3))?;
    let x_r = arrays::vector(x_r, "x_r", Some(rot.dim()))?;
    let mut e = DMatrix::zeros(6, 3 + rot.dim());
    representation_left_inverse(pos, &x_p, rot, &x_r, &mut e).py()?;
    arrays::output_dmatrix(py, "representation_left_inverse", &e, None)
}

/// The position coordinates x_p (3) of the point `p` (Cartesian, base frame) in `rep`
/// ("cartesian", "cylindrical" (ρ, θ, z) or "spherical" (ρ, θ, φ)).
#[pyfunction]
#[pyo3(signature = (p, rep = None))]
pub(crate) fn position_to_coordinates<'py>(
    py: Python<'py>,
    p: &Bound<'py, PyAny>,
    rep: Option<&Bound<'py, PyAny>>,
) -> Out<'py> {
    let rep = rep
        .map(args::position_representation)
        .transpose()?
        .unwrap_or(osc_core::spatial::representation::PositionRepresentation::Cartesian);
    let p = arrays::vector3(p, "p")?;
    let x = position_coordinates(rep, &p).py()?;
    arrays::output_vector(py, "position_to_coordinates", &x, None)
}

/// The point (Cartesian, 3) with the position coordinates `x_p` of `rep`.
#[pyfunction]
#[pyo3(signature = (x_p, rep = None))]
pub(crate) fn coordinates_to_position<'py>(
    py: Python<'py>,
    x_p: &Bound<'py, PyAny>,
    rep: Option<&Bound<'py, PyAny>>,
) -> Out<'py> {
    let rep = rep
        .map(args::position_representation)
        .transpose()?
        .unwrap_or(osc_core::spatial::representation::PositionRepresentation::Cartesian);
    let x = arrays::vector3(x_p, "x_p")?;
    arrays::check_finite("x_p", x.as_slice())?;
    let p = position_from_coordinates(rep, &[x[0], x[1], x[2]]);
    arrays::output_vector(py, "coordinates_to_position", p.as_slice(), None)
}

/// The orientation coordinates x_r of the rotation matrix `r` (3 × 3) in `rep`
/// ("direction_cosines" (9), "euler_angles" (ZXZ, 3), "euler_parameters" (4, λ0 ≥ 0)).
#[pyfunction]
pub(crate) fn rotation_to_coordinates<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
    rep: &Bound<'py, PyAny>,
) -> Out<'py> {
    let rep = args::orientation_representation(rep)?;
    let r = arrays::rotation(r, "r")?;
    let mut x = [0.0; 9];
    let m = orientation_coordinates(rep, &r, &mut x).py()?;
    arrays::output_vector(py, "rotation_to_coordinates", &x[..m], None)
}

/// The rotation matrix (3 × 3) of the orientation coordinates `x_r` of `rep` (direction
/// cosines must be orthonormal, Euler parameters of unit norm).
#[pyfunction]
pub(crate) fn coordinates_to_rotation<'py>(
    py: Python<'py>,
    x_r: &Bound<'py, PyAny>,
    rep: &Bound<'py, PyAny>,
) -> Out<'py> {
    let rep = args::orientation_representation(rep)?;
    let x = arrays::vector(x_r, "x_r", Some(rep.dim()))?;
    let r = orientation_from_coordinates(rep, &x).py()?;
    arrays::output_matrix3(py, "coordinates_to_rotation", &r)
}

/// ZXZ Euler angles (ψ, θ, φ) of the rotation matrix `r` (eq. 1.21, θ ∈ [0, π]).
///
/// Raises:
///     OscError: at the singularity s33 = ±1 (θ = 0 or π), where ψ and φ are not separable.
#[pyfunction]
pub(crate) fn rotation_to_euler_angles<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    let r = arrays::rotation(r, "r")?;
    arrays::check_finite("r", r.as_slice())?;
    let a = EulerAngles::from_rotation(&r).py()?;
    arrays::output_vector(py, "rotation_to_euler_angles", &a.to_array(), None)
}

/// The rotation matrix of the ZXZ Euler angles (ψ, θ, φ) (eq. 1.19): Rz(ψ) Rx(θ) Rz(φ).
#[pyfunction]
pub(crate) fn euler_angles_to_rotation<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
) -> Out<'py> {
    let a = arrays::vector3(angles, "angles")?;
    arrays::check_finite("angles", a.as_slice())?;
    let r = EulerAngles::new(a[0], a[1], a[2]).to_rotation();
    arrays::output_matrix3(py, "euler_angles_to_rotation", &r)
}

/// The Euler parameters (unit quaternion) λ = (λ0, λ1, λ2, λ3) of the rotation matrix `r`
/// (Table 1.1, λ0 ≥ 0; robust for every angle).
#[pyfunction]
pub(crate) fn rotation_to_euler_parameters<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
) -> Out<'py> {
    let r = arrays::rotation(r, "r")?;
    arrays::check_finite("r", r.as_slice())?;
    let l = EulerParameters::from_rotation(&r).py()?;
    arrays::output_vector(py, "rotation_to_euler_parameters", &l.to_array(), None)
}

/// The rotation matrix of the Euler parameters λ (4, normalised first; eq. 1.25).
#[pyfunction]
pub(crate) fn euler_parameters_to_rotation<'py>(
    py: Python<'py>,
    lambda_: &Bound<'py, PyAny>,
) -> Out<'py> {
    let v = arrays::vector(lambda_, "lambda_", Some(4))?;
    arrays::check_finite("lambda_", &v)?;
    let l = EulerParameters::new(v[0], v[1], v[2], v[3])
        .normalized()
        .py()?;
    arrays::output_matrix3(py, "euler_parameters_to_rotation", &l.to_rotation())
}

/// Euler parameters of the rotation by `angle` (rad) about `axis` (3, normalised):
/// (cos θ/2, sin θ/2 · axis).
#[pyfunction]
pub(crate) fn axis_angle_to_euler_parameters<'py>(
    py: Python<'py>,
    axis: &Bound<'py, PyAny>,
    angle: f64,
) -> Out<'py> {
    let axis = arrays::vector3(axis, "axis")?;
    let l = EulerParameters::from_axis_angle(&axis, angle).py()?;
    arrays::output_vector(py, "axis_angle_to_euler_parameters", &l.to_array(), None)
}

/// The 9 direction cosines x_r = (s1; s2; s3) of `r` (its columns stacked, eq. 1.16-1.17).
#[pyfunction]
pub(crate) fn rotation_to_direction_cosines<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
) -> Out<'py> {
    let r = arrays::rotation(r, "r")?;
    arrays::check_finite("r", r.as_slice())?;
    let x = DirectionCosines::from_rotation(&r);
    arrays::output_vector(
        py,
        "rotation_to_direction_cosines",
        x.as_vector().as_slice(),
        None,
    )
}

/// The rotation matrix Rot(axis, angle) (axis normalised).
#[pyfunction]
pub(crate) fn axis_angle_to_rotation<'py>(
    py: Python<'py>,
    axis: &Bound<'py, PyAny>,
    angle: f64,
) -> Out<'py> {
    let axis = arrays::vector3(axis, "axis")?;
    arrays::check_finite("axis", axis.as_slice())?;
    let norm = axis.norm();
    if norm.is_nan() || norm <= 1e-12 || !angle.is_finite() {
        return Err(osc_error("`axis` must be non-zero and `angle` finite"));
    }
    let r = Transform::rotation_about(&(axis / norm), angle);
    arrays::output_matrix3(py, "axis_angle_to_rotation", &r)
}

/// The rotation vector θ u (3, θ ∈ [0, π]) of the rotation matrix `r`: exp(θ û) = r.
#[pyfunction]
pub(crate) fn rotation_vector<'py>(py: Python<'py>, r: &Bound<'py, PyAny>) -> Out<'py> {
    let r = arrays::rotation(r, "r")?;
    let v = core_rotation_vector(&r).py()?;
    arrays::output_vector(py, "rotation_vector", v.as_slice(), None)
}

/// The skew-symmetric matrix v̂ (3 × 3) with v̂ w = v × w.
#[pyfunction]
pub(crate) fn skew<'py>(py: Python<'py>, v: &Bound<'py, PyAny>) -> Out<'py> {
    let v = arrays::vector3(v, "v")?;
    arrays::check_finite("v", v.as_slice())?;
    arrays::output_matrix3(py, "skew", &core_skew(&v))
}

/// The instantaneous angular error δΦ (3, base frame) between the actual orientation `r` and
/// the desired `r_d` (R = exp(δΦ̂) R_d): `kind="euler_parameters"` (default, eq. 4.61,
/// 2 sin(θ/2) u, the short way), `"direction_cosines"` (eq. 4.60, sin θ u) or `"exact"` (θ u).
#[pyfunction]
#[pyo3(signature = (r, r_d, kind = None))]
pub(crate) fn orientation_error<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
    r_d: &Bound<'py, PyAny>,
    kind: Option<&Bound<'py, PyAny>>,
) -> Out<'py> {
    let kind = args::orientation_error_kind(kind)?;
    let r = arrays::rotation(r, "r")?;
    let r_d = arrays::rotation(r_d, "r_d")?;
    let e = kind.delta_phi(&r, &r_d).py()?;
    arrays::output_vector(py, "orientation_error", e.as_slice(), None)
}

/// Desired (ω_d, ω̇_d) (3 each) from an Euler-parameter trajectory (λ_d, λ̇_d, λ̈_d)
/// (§4.4.5: ω_d = 2λ̌ᵀ λ̇_d, ω̇_d = 2λ̌ᵀ λ̈_d, eq. 4.67-4.68 corrected).
#[pyfunction]
#[pyo3(name = "angular_motion_from_euler_parameters")]
pub(crate) fn angular_motion_from_euler_parameters_py<'py>(
    py: Python<'py>,
    lambda_d: &Bound<'py, PyAny>,
    lambda_dot: &Bound<'py, PyAny>,
    lambda_ddot: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let l = arrays::vector(lambda_d, "lambda_d", Some(4))?;
    let ld = arrays::vector(lambda_dot, "lambda_dot", Some(4))?;
    let ldd = arrays::vector(lambda_ddot, "lambda_ddot", Some(4))?;
    let (w, wd) = angular_motion_from_euler_parameters(
        &EulerParameters::new(l[0], l[1], l[2], l[3]),
        &Vector4::from_column_slice(&ld),
        &Vector4::from_column_slice(&ldd),
    )
    .py()?;
    Ok((
        arrays::output_vector(py, "angular_motion", w.as_slice(), None)?,
        arrays::output_vector(py, "angular_motion", wd.as_slice(), None)?,
    ))
}

/// Desired (ω_d, ω̇_d) (3 each) from a direction-cosine trajectory (x_rd, ẋ_rd, ẍ_rd) (9 each)
/// (§4.4.5, eq. 4.62-4.65).
#[pyfunction]
#[pyo3(name = "angular_motion_from_direction_cosines")]
pub(crate) fn angular_motion_from_direction_cosines_py<'py>(
    py: Python<'py>,
    x_rd: &Bound<'py, PyAny>,
    x_rd_dot: &Bound<'py, PyAny>,
    x_rd_ddot: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let x = arrays::vector(x_rd, "x_rd", Some(9))?;
    let xd = arrays::vector(x_rd_dot, "x_rd_dot", Some(9))?;
    let xdd = arrays::vector(x_rd_ddot, "x_rd_ddot", Some(9))?;
    let (w, wd) = angular_motion_from_direction_cosines(
        &DirectionCosines::from_vector(SVector::<f64, 9>::from_column_slice(&x)),
        &SVector::<f64, 9>::from_column_slice(&xd),
        &SVector::<f64, 9>::from_column_slice(&xdd),
    )
    .py()?;
    Ok((
        arrays::output_vector(py, "angular_motion", w.as_slice(), None)?,
        arrays::output_vector(py, "angular_motion", wd.as_slice(), None)?,
    ))
}

/// The Euler-parameter rates (λ̇, λ̈) (4 each) of the orientation λ moving with angular
/// velocity ω and acceleration ω̇ (base frame): λ̇ = ½λ̌ω (eq. 2.28), λ̈ = ½λ̌ω̇ − ¼|ω|²λ
/// (eq. 4.66 corrected).
#[pyfunction]
#[pyo3(name = "euler_parameter_rates")]
pub(crate) fn euler_parameter_rates_py<'py>(
    py: Python<'py>,
    lambda_: &Bound<'py, PyAny>,
    omega: &Bound<'py, PyAny>,
    omega_dot: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let l = arrays::vector(lambda_, "lambda_", Some(4))?;
    let w = arrays::vector3(omega, "omega")?;
    let wd = arrays::vector3(omega_dot, "omega_dot")?;
    let (ld, ldd) =
        euler_parameter_rates(&EulerParameters::new(l[0], l[1], l[2], l[3]), &w, &wd).py()?;
    Ok((
        arrays::output_vector(py, "euler_parameter_rates", ld.as_slice(), None)?,
        arrays::output_vector(py, "euler_parameter_rates", ldd.as_slice(), None)?,
    ))
}

/// The direction-cosine rates (ẋ_r, ẍ_r) (9 each) of the orientation `r` (3 × 3) moving with
/// angular velocity ω and acceleration ω̇: ṡ_i = ω × s_i, s̈_i = ω̇ × s_i + ω × (ω × s_i).
#[pyfunction]
#[pyo3(name = "direction_cosine_rates")]
pub(crate) fn direction_cosine_rates_py<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
    omega: &Bound<'py, PyAny>,
    omega_dot: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let r = arrays::rotation(r, "r")?;
    let w = arrays::vector3(omega, "omega")?;
    let wd = arrays::vector3(omega_dot, "omega_dot")?;
    let (xd, xdd) = direction_cosine_rates(&r, &w, &wd).py()?;
    Ok((
        arrays::output_vector(py, "direction_cosine_rates", xd.as_slice(), None)?,
        arrays::output_vector(py, "direction_cosine_rates", xdd.as_slice(), None)?,
    ))
}

/// Three booleans from a sequence.
pub(crate) fn axes_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[bool; 3]> {
    let v: Vec<bool> = obj
        .extract()
        .map_err(|_| osc_error(format!("`{name}` must be a sequence of 3 booleans")))?;
    <[bool; 3]>::try_from(v)
        .map_err(|v| osc_error(format!("`{name}` must hold 3 booleans, got {}", v.len())))
}

/// The generalized task specification matrices (Ω, Ω̄) (6 × 6 each, eq. 4.39-4.40) for the
/// task frames `force_frame` R_F and `moment_frame` R_M (3 × 3, columns = task axes in the base
/// frame; default identity) with `motion_axes[i]` true where translation along axis i of R_F
/// is free (false: force-controlled) and `rotation_axes[i]` true where rotation about axis i
/// of R_M is free. Ω + Ω̄ = I.
#[pyfunction]
#[pyo3(signature = (motion_axes, rotation_axes, force_frame = None, moment_frame = None))]
pub(crate) fn selection_matrices<'py>(
    py: Python<'py>,
    motion_axes: &Bound<'py, PyAny>,
    rotation_axes: &Bound<'py, PyAny>,
    force_frame: Option<&Bound<'py, PyAny>>,
    moment_frame: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let motion = axes_arg(motion_axes, "motion_axes")?;
    let rotation = axes_arg(rotation_axes, "rotation_axes")?;
    let rf = force_frame
        .map(|f| arrays::rotation(f, "force_frame"))
        .transpose()?
        .unwrap_or_else(nalgebra::Matrix3::identity);
    let rm = moment_frame
        .map(|f| arrays::rotation(f, "moment_frame"))
        .transpose()?
        .unwrap_or_else(nalgebra::Matrix3::identity);
    let s = SelectionMatrices::from_frames(&rf, motion, &rm, rotation).py()?;
    Ok((
        arrays::output_matrix(py, "selection_matrices", 6, 6, None, |r, c| s.omega[(r, c)])?,
        arrays::output_matrix(py, "selection_matrices", 6, 6, None, |r, c| {
            s.omega_bar[(r, c)]
        })?,
    ))
}

/// Registers the functions of this file in the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(representation_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(representation_left_inverse_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(position_to_coordinates, m)?)?;
    m.add_function(wrap_pyfunction!(coordinates_to_position, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_to_coordinates, m)?)?;
    m.add_function(wrap_pyfunction!(coordinates_to_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_to_euler_angles, m)?)?;
    m.add_function(wrap_pyfunction!(euler_angles_to_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_to_euler_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(euler_parameters_to_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(axis_angle_to_euler_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_to_direction_cosines, m)?)?;
    m.add_function(wrap_pyfunction!(axis_angle_to_rotation, m)?)?;
    m.add_function(wrap_pyfunction!(rotation_vector, m)?)?;
    m.add_function(wrap_pyfunction!(skew, m)?)?;
    m.add_function(wrap_pyfunction!(orientation_error, m)?)?;
    m.add_function(wrap_pyfunction!(
        angular_motion_from_euler_parameters_py,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(
        angular_motion_from_direction_cosines_py,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(euler_parameter_rates_py, m)?)?;
    m.add_function(wrap_pyfunction!(direction_cosine_rates_py, m)?)?;
    m.add_function(wrap_pyfunction!(selection_matrices, m)?)?;
    Ok(())
}
