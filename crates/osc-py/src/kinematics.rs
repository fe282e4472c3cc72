//! Kinematics methods of `osc.Model` (chapter 2 of the notes): frame poses, the basic
//! Jacobian J0 (eq. 2.9), J̇q̇ (eq. 4.8), the geometric model in a chosen representation and its
//! Jacobian J = E J0 (eq. 2.16), inverse kinematics.

use nalgebra::{DMatrix, Matrix6xX};
use osc_core::OscError;
use osc_core::kinematics::geometric_model::{
    MAX_COORDINATES, coordinate_count, geometric_model, representation_jacobian,
};
use osc_core::kinematics::inverse_kinematics::{InverseKinematicsOptions, inverse_kinematics};
use osc_core::kinematics::resolved_rate::{RateInverse, ResolvedRateWorkspace};
use osc_core::kinematics::{
    forward_kinematics, frame_jacobian, frame_jacobian_dot_qdot, frame_pose, point_jacobian,
};
use osc_core::operational::TaskSelection;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::arrays;
use crate::dh::transform_arg;
use crate::errors::{IntoPyResult, core_error};
use crate::model::PyModel;

/// Iterations of `inverse_kinematics` between two checks for Ctrl-C.
const IK_ITERATIONS_PER_SIGNAL_CHECK: usize = 10_000;

/// Entry (r, c) of the task Jacobian S J0 for the selection S.
#[inline]
pub(crate) fn selected_entry(
    selection: &TaskSelection,
    s: &nalgebra::SMatrix<f64, 6, 6>,
    j0: &Matrix6xX<f64>,
    r: usize,
    c: usize,
) -> f64 {
    match selection {
        TaskSelection::Pose | TaskSelection::Position => j0[(r, c)],
        TaskSelection::Orientation => j0[(r + 3, c)],
        TaskSelection::Directions { .. } => (0..6).map(|k| s[(r, k)] * j0[(k, c)]).sum(),
    }
}

/// Component r of S x for a 6-vector x.
#[inline]
pub(crate) fn selected_component(
    selection: &TaskSelection,
    s: &nalgebra::SMatrix<f64, 6, 6>,
    x: &[f64],
    r: usize,
) -> f64 {
    match selection {
        TaskSelection::Pose | TaskSelection::Position => x[r],
        TaskSelection::Orientation => x[r + 3],
        TaskSelection::Directions { .. } => (0..6).map(|k| s[(r, k)] * x[k]).sum(),
    }
}

#[pymethods]
impl PyModel {
    /// The pose T_0f(q) (4 × 4 homogeneous transform) of frame `frame` in the base frame
    /// (eq. 1.12-1.13).
    ///
    /// Args:
    ///     q: joint positions (n).
    ///     frame: frame name (or index).
    ///     out: optional (4, 4) float64 array to write into.
    #[pyo3(signature = (q, frame, *, out = None))]
    fn frame_pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        ws.read_q(q)?;
        let pose = frame_pose(&self.model, &mut ws.data, &ws.q, id).py()?;
        let (r, p) = (pose.rotation, pose.translation);
        arrays::output(py, "frame_pose", &[4, 4], out, |s| {
            for i in 0..3 {
                s[4 * i] = r[(i, 0)];
                s[4 * i + 1] = r[(i, 1)];
                s[4 * i + 2] = r[(i, 2)];
                s[4 * i + 3] = p[i];
            }
            s[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
        })
    }

    /// The position (3) of the origin of frame `frame` in the base frame.
    #[pyo3(signature = (q, frame, *, out = None))]
    fn frame_position<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        ws.read_q(q)?;
        let pose = frame_pose(&self.model, &mut ws.data, &ws.q, id).py()?;
        arrays::output_vector(py, "frame_position", pose.translation.as_slice(), out)
    }

    /// The orientation (3 × 3 rotation matrix, columns = frame axes in the base frame) of frame
    /// `frame`.
    #[pyo3(signature = (q, frame, *, out = None))]
    fn frame_rotation<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        ws.read_q(q)?;
        let pose = frame_pose(&self.model, &mut ws.data, &ws.q, id).py()?;
        let r = pose.rotation;
        arrays::output_matrix(py, "frame_rotation", 3, 3, out, |i, j| r[(i, j)])
    }

    /// The poses of every frame, (F, 4, 4) in the order of `frame_names`, from one forward
    /// kinematics pass.
    #[pyo3(signature = (q, *, out = None))]
    fn frame_poses<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        ws.read_q(q)?;
        forward_kinematics(&self.model, &mut ws.data, &ws.q).py()?;
        let poses = &ws.data.frame_poses;
        arrays::output(py, "frame_poses", &[poses.len(), 4, 4], out, |s| {
            for (k, pose) in poses.iter().enumerate() {
                let h = pose.to_homogeneous();
                for i in 0..4 {
                    for j in 0..4 {
                        s[16 * k + 4 * i + j] = h[(i, j)];
                    }
                }
            }
        })
    }

    /// The basic Jacobian J0(q) of the origin of frame `frame` (eq. 2.9): 6 × n, rows [v; ω]
    /// (linear velocity first) in the base frame, so that [v; ω] = J0 q̇. With `task`
    /// ("position", "orientation" or an (m, 6) array S of orthonormal rows) the m rows S J0.
    ///
    /// Args:
    ///     q: joint positions (n).
    ///     frame: frame name (or index).
    ///     task: "pose" (default), "position", "orientation" or an (m, 6) selection.
    ///     out: optional (m, n) float64 array to write into.
    #[pyo3(signature = (q, frame, *, task = None, out = None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        let selection = args::task_selection(task)?;
        ws.read_q(q)?;
        let j0 = frame_jacobian(&self.model, &mut ws.data, &ws.q, id).py()?;
        let n = j0.ncols();
        let rows = match selection {
            TaskSelection::Pose => (0, 6),
            TaskSelection::Position => (0, 3),
            TaskSelection::Orientation => (3, 3),
            TaskSelection::Directions { .. } => {
                let s = selection.matrix();
                return arrays::output_matrix(py, "jacobian", selection.dim(), n, out, |r, c| {
                    selected_entry(&selection, &s, j0, r, c)
                });
            }
        };
        arrays::output_column_major(py, "jacobian", j0.as_slice(), 6, rows, n, out)
    }

    /// The basic Jacobian (6 × n, [v; ω], base frame) of the point with coordinates `point`
    /// (3) in frame `frame`.
    #[pyo3(signature = (q, frame, point, *, out = None))]
    fn point_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        point: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        let point = arrays::vector3(point, "point")?;
        arrays::check_finite("point", point.as_slice())?;
        ws.read_q(q)?;
        let f = self.model.frame(id).py()?;
        let (body, in_body) = (f.body, f.placement.transform_point(&point));
        let j = point_jacobian(&self.model, &mut ws.data, &ws.q, body, &in_body).py()?;
        arrays::output_column_major(
            py,
            "point_jacobian",
            j.as_slice(),
            6,
            (0, 6),
            j.ncols(),
            out,
        )
    }

    /// J̇(q, q̇) q̇ (eq. 4.8) of frame `frame`: the [linear; angular] acceleration of the frame
    /// origin at q̈ = 0 (6, base frame), or its task rows with `task`.
    #[pyo3(signature = (q, qd, frame, *, task = None, out = None))]
    fn jacobian_dot_qdot<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        task: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        let selection = args::task_selection(task)?;
        ws.read_q_qd(q, qd)?;
        let h = frame_jacobian_dot_qdot(&self.model, &mut ws.data, &ws.q, &ws.qd, id).py()?;
        let s = selection.matrix();
        let m = selection.dim();
        arrays::output(py, "jacobian_dot_qdot", &[m], out, |o| {
            for (r, v) in o.iter_mut().enumerate() {
                *v = selected_component(&selection, &s, h.as_slice(), r);
            }
        })
    }

    /// The spatial velocity [v; ω] = J0(q) q̇ (6, base frame) of frame `frame`.
    #[pyo3(signature = (q, qd, frame, *, out = None))]
    fn frame_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        ws.read_q_qd(q, qd)?;
        let j = frame_jacobian(&self.model, &mut ws.data, &ws.q, id).py()?;
        let qd = &ws.qd;
        arrays::check_finite("qd", qd)?;
        arrays::output(py, "frame_velocity", &[6], out, |o| {
            for (r, v) in o.iter_mut().enumerate() {
                *v = (0..qd.len()).map(|c| j[(r, c)] * qd[c]).sum();
            }
        })
    }

    /// The configuration x = G(q) (eq. 1.14-1.15) of frame `frame` in a representation:
    /// (x_p; x_r) with x_p the 3 position coordinates ("cartesian", "cylindrical" (ρ, θ, z),
    /// "spherical" (ρ, θ, φ)) and x_r the orientation coordinates ("direction_cosines" (9),
    /// "euler_angles" ZXZ (3), "euler_parameters" (4, λ0 ≥ 0)).
    #[pyo3(signature = (q, frame, position_rep = None, orientation_rep = None))]
    fn pose_coordinates<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        position_rep: Option<&Bound<'py, PyAny>>,
        orientation_rep: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        let (pos, rot) = representations(position_rep, orientation_rep)?;
        ws.read_q(q)?;
        let mut x = [0.0; MAX_COORDINATES];
        let m = geometric_model(&self.model, &mut ws.data, &ws.q, id, pos, rot, &mut x).py()?;
        arrays::output_vector(py, "pose_coordinates", &x[..m], None)
    }

    /// The Jacobian J = E(x) J0 (eq. 2.16) of the representation x = G(q) of frame `frame`
    /// ((3 + m_r) × n; see `pose_coordinates` for the representations), so that ẋ = J q̇.
    #[pyo3(signature = (q, frame, position_rep = None, orientation_rep = None))]
    fn representation_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        position_rep: Option<&Bound<'py, PyAny>>,
        orientation_rep: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut ws = self.workspace();
        let ws = &mut *ws;
        let id = ws.frame_id(&self.model, frame)?;
        let (pos, rot) = representations(position_rep, orientation_rep)?;
        ws.read_q(q)?;
        let mut j = DMatrix::zeros(coordinate_count(pos, rot), self.model.dof());
        representation_jacobian(&self.model, &mut ws.data, &ws.q, id, pos, rot, &mut j).py()?;
        arrays::output_dmatrix(py, "representation_jacobian", &j, None)
    }

    /// Iterative inverse kinematics by resolved motion-rate steps (§3.1.1): the q that puts
    /// frame `frame` at the pose `target` (4 × 4), starting from `q0`.
    ///
    /// With `posture` (n) a redundant arm is pulled towards it in the null space (eq. 3.3).
    /// Joint limits are not enforced. Releases the GIL while it iterates.
    ///
    /// Returns:
    ///     (q, info): the solution and a dict with `iterations`, `position_error`,
    ///     `orientation_error`.
    ///
    /// Raises:
    ///     OscError: no convergence within `max_iterations` (unreachable target), or a singular
    ///     Jacobian.
    #[pyo3(signature = (frame, target, q0, *, posture = None, max_iterations = 200, position_tolerance = 1e-10, orientation_tolerance = 1e-10, damping = None))]
    #[allow(clippy::too_many_arguments)]
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
        target: &Bound<'py, PyAny>,
        q0: &Bound<'py, PyAny>,
        posture: Option<&Bound<'py, PyAny>>,
        max_iterations: usize,
        position_tolerance: f64,
        orientation_tolerance: f64,
        damping: Option<f64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
        let mut ws = self.workspace();
        let id = ws.frame_id(&self.model, frame)?;
        let target = transform_arg(target, "target")?;
        let n = self.model.dof();
        let mut q = arrays::vector(q0, "q0", Some(n))?;
        let posture = posture
            .map(|p| arrays::vector(p, "posture", Some(n)))
            .transpose()?;
        let mut options = InverseKinematicsOptions {
            max_iterations,
            position_tolerance,
            orientation_tolerance,
            ..Default::default()
        };
        if let Some(lambda) = damping {
            options.inverse = RateInverse::Damped { lambda };
        }
        let mut rate_ws = ResolvedRateWorkspace::new(&self.model);
        let (model, data) = (&self.model, &mut ws.data);
        // Iterative: releases the GIL, in chunks of IK_ITERATIONS_PER_SIGNAL_CHECK iterations
        // with Ctrl-C checked between them. Each iteration depends only on q, so a chunk that
        // starts from the last one's iterate continues the same iteration.
        let mut done = 0;
        let solution = loop {
            let chunk = (max_iterations - done).min(IK_ITERATIONS_PER_SIGNAL_CHECK);
            let chunk_options = InverseKinematicsOptions {
                max_iterations: chunk,
                ..options
            };
            let result = py.detach(|| {
                inverse_kinematics(
                    model,
                    data,
                    id,
                    &target,
                    &mut q,
                    posture.as_deref(),
                    &chunk_options,
                    &mut rate_ws,
                )
            });
            match result {
                Ok(mut s) => {
                    s.iterations += done;
                    break s;
                }
                Err(OscError::NoConvergence { .. }) if done + chunk < max_iterations => {
                    done += chunk;
                    py.check_signals()?;
                }
                Err(OscError::NoConvergence { what, residual, .. }) => {
                    return Err(core_error(OscError::NoConvergence {
                        what,
                        iterations: max_iterations,
                        residual,
                    }));
                }
                Err(e) => return Err(core_error(e)),
            }
        };
        let info = PyDict::new(py);
        info.set_item("iterations", solution.iterations)?;
        info.set_item("position_error", solution.position_error)?;
        info.set_item("orientation_error", solution.orientation_error)?;
        Ok((
            arrays::output_vector(py, "inverse_kinematics", &q, None)?,
            info,
        ))
    }
}

/// The (position, orientation) representations of optional string arguments; defaults:
/// Cartesian and Euler parameters.
pub(crate) fn representations(
    position_rep: Option<&Bound<'_, PyAny>>,
    orientation_rep: Option<&Bound<'_, PyAny>>,
) -> PyResult<(
    osc_core::spatial::representation::PositionRepresentation,
    osc_core::spatial::representation::OrientationRepresentation,
)> {
    use osc_core::spatial::representation::{OrientationRepresentation, PositionRepresentation};
    let pos = position_rep
        .map(args::position_representation)
        .transpose()?
        .unwrap_or(PositionRepresentation::Cartesian);
    let rot = orientation_rep
        .map(args::orientation_representation)
        .transpose()?
        .unwrap_or(OrientationRepresentation::EulerParameters);
    Ok((pos, rot))
}
