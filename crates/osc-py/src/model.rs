//! `osc.Model`: an immutable robot model with a hidden, reused workspace.
//!
//! The Python class owns an [`osc_core::Model`], its [`osc_core::Data`] and scratch buffers for
//! the inputs, so that every method (`model.mass_matrix(q)`, `model.jacobian(q, "flange")`, …)
//! runs without allocating anything but its result array. This file holds the constructors and
//! attributes; the computations are in `kinematics.rs`, `dynamics.rs` and `operational.rs`
//! (further `#[pymethods]` blocks on the same class).

use nalgebra::Vector3;
use osc_core::dynamics::ChristoffelWorkspace;
use osc_core::model::JointKind;
use osc_core::model::urdf::UrdfOptions;
use osc_core::operational::{InversionPolicy, Task, TaskDynamics, TaskSelection};
use osc_core::spatial::SpatialInertia;
use osc_core::{Data, FrameId, Model};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};

/// How many (name object → frame id) pairs a model remembers.
const FRAME_CACHE_SIZE: usize = 8;

/// Scratch state reused by every call on one model.
pub(crate) struct Workspace {
    /// Input buffers (n each): q, q̇ and a third vector (q̈ or τ).
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) third: Vec<f64>,
    /// Zeros (n), for q̇ = 0.
    pub(crate) zeros: Vec<f64>,
    /// Recently used frame-name objects, compared by identity (string literals are shared).
    frame_cache: Vec<(Py<PyString>, FrameId)>,
    frame_cache_next: usize,
    /// The task dynamics of the last operational-space call, with its inversion policy.
    pub(crate) task: Option<(InversionPolicy, TaskDynamics)>,
    /// Christoffel workspace, created on first use.
    pub(crate) christoffel: Option<ChristoffelWorkspace>,
}

impl Workspace {
    /// The task dynamics buffers for (`frame`, `selection`, `policy`) on `model`, reused when
    /// the last call used the same task.
    pub(crate) fn task_dynamics(
        &mut self,
        model: &Model,
        frame: FrameId,
        selection: TaskSelection,
        policy: InversionPolicy,
    ) -> PyResult<&mut TaskDynamics> {
        let reusable = matches!(&self.task, Some((p, td))
            if td.task().frame == frame && td.task().selection == selection && *p == policy);
        if !reusable {
            let task = Task { frame, selection };
            let td = TaskDynamics::new(model, task)
                .and_then(|td| td.with_policy(policy))
                .py()?;
            self.task = Some((policy, td));
        }
        Ok(&mut self.task.as_mut().expect("set above").1)
    }

    fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            q: vec![0.0; n],
            qd: vec![0.0; n],
            third: vec![0.0; n],
            zeros: vec![0.0; n],
            frame_cache: Vec::with_capacity(FRAME_CACHE_SIZE),
            frame_cache_next: 0,
            task: None,
            christoffel: None,
        }
    }
}

/// A robot model: the kinematic tree, link inertias, rotor inertias, joint limits, named frames
/// and gravity (§1.2 of the notes), with a hidden workspace reused by every method.
///
/// Build one with `Model.from_urdf(path)`, `Model.from_urdf_string(xml)`, `Model.from_dh(rows)`
/// or a bundled model (`osc.models.panda()`, …). Methods take numpy arrays (or anything
/// `numpy.asarray(x, dtype=float)` accepts for real numbers) and return new float64 arrays;
/// most accept `out=` to write into a preallocated array instead.
///
/// Conventions: q is in the order of `joint_names`; Jacobians are 6 × n with rows [v; ω] (linear
/// first) expressed in the base frame; frames are named by `frame_names` (every URDF link).
/// Errors raise `osc.OscError` (a `ValueError`).
///
/// A model is not thread-safe for concurrent calls (its workspace is shared); use
/// `model.copy()` per thread.
#[pyclass(name = "Model", module = "osc")]
pub struct PyModel {
    pub(crate) model: Model,
    pub(crate) data: Data,
    pub(crate) ws: Workspace,
}

impl PyModel {
    /// Wraps a core model with a fresh workspace.
    pub(crate) fn new(model: Model) -> Self {
        let data = model.create_data();
        let ws = Workspace::new(&model);
        Self { model, data, ws }
    }

    /// The frame named by `frame` (a `str`, or an `int` frame index), with a small cache of
    /// the name objects seen last (compared by identity: string literals are shared objects).
    pub(crate) fn frame_id(&mut self, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
        if let Ok(name) = frame.cast::<PyString>() {
            for (cached, id) in &self.ws.frame_cache {
                if cached.as_ptr() == name.as_ptr() {
                    return Ok(*id);
                }
            }
            let id = self.model.frame_id(&name.to_cow()?).py()?;
            let entry = (name.clone().unbind(), id);
            if self.ws.frame_cache.len() < FRAME_CACHE_SIZE {
                self.ws.frame_cache.push(entry);
            } else {
                self.ws.frame_cache[self.ws.frame_cache_next] = entry;
                self.ws.frame_cache_next = (self.ws.frame_cache_next + 1) % FRAME_CACHE_SIZE;
            }
            return Ok(id);
        }
        resolve_frame(&self.model, frame)
    }

    /// Reads q into the scratch buffer.
    #[inline]
    pub(crate) fn read_q(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.ws.q)
    }

    /// Reads q and q̇ into the scratch buffers.
    #[inline]
    pub(crate) fn read_q_qd(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.ws.q)?;
        arrays::read_vector(qd, "qd", &mut self.ws.qd)
    }

    /// Replaces the core model (same structure or not) and resets the workspace.
    fn replace(&mut self, model: Model) {
        *self = Self::new(model);
    }
}

/// The frame of `model` named by `frame`: a `str` name or an `int` index.
pub(crate) fn resolve_frame(model: &Model, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
    if let Ok(name) = frame.cast::<PyString>() {
        return model.frame_id(&name.to_cow()?).py();
    }
    if !frame.is_instance_of::<pyo3::types::PyBool>()
        && let Ok(index) = frame.extract::<usize>()
    {
        let id = FrameId(index);
        model.frame(id).py()?;
        return Ok(id);
    }
    Err(osc_error(format!(
        "`frame` must be a frame name (str) or index (int), got {}",
        frame
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    )))
}

/// Reads an optional gravity argument.
fn gravity_arg(gravity: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vector3<f64>>> {
    gravity.map(|g| arrays::vector3(g, "gravity")).transpose()
}

/// Applies an optional gravity to a model.
pub(crate) fn with_optional_gravity(
    model: Model,
    gravity: Option<&Bound<'_, PyAny>>,
) -> PyResult<Model> {
    match gravity_arg(gravity)? {
        Some(g) => model.with_gravity_acceleration(g).py(),
        None => Ok(model),
    }
}

/// A path argument: `str` or `os.PathLike`.
fn path_arg(path: &Bound<'_, PyAny>) -> PyResult<String> {
    let fspath = path
        .py()
        .import("os")?
        .getattr("fspath")?
        .call1((path,))
        .map_err(|_| osc_error("`path` must be a str or os.PathLike"))?;
    fspath
        .extract::<String>()
        .map_err(|_| osc_error("`path` must name a file (str, not bytes)"))
}

fn urdf_options(strict: bool) -> UrdfOptions {
    if strict {
        UrdfOptions::strict()
    } else {
        UrdfOptions::default()
    }
}

#[pymethods]
impl PyModel {
    /// Loads a model from a URDF file.
    ///
    /// Revolute, continuous and prismatic joints are degrees of freedom, in depth-first order
    /// from the root link (for a chain: from the base to the tip); fixed joints merge their
    /// link's inertia into the parent body and keep the link as a frame. Rotor inertias come from
    /// Drake-style `<transmission>` tags (`drake:rotor_inertia`, `drake:gear_ratio`), friction
    /// from `<dynamics>`. Meshes are never loaded.
    ///
    /// Args:
    ///     path: the file (str or os.PathLike).
    ///     strict: also reject inertia tensors violating the triangle inequality (the published
    ///         PUMA 560 data do).
    ///     gravity: gravity vector in the base frame (default (0, 0, -9.81)).
    ///
    /// Raises:
    ///     OscError: the file cannot be read, parsed or is not a supported tree.
    #[staticmethod]
    #[pyo3(signature = (path, *, strict = false, gravity = None))]
    fn from_urdf(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        strict: bool,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let path = path_arg(path)?;
        let options = urdf_options(strict);
        let model = py
            .detach(|| Model::from_urdf_file_with(&path, &options))
            .py()?;
        Ok(Self::new(with_optional_gravity(model, gravity)?))
    }

    /// Loads a model from URDF text (see `Model.from_urdf`).
    #[staticmethod]
    #[pyo3(signature = (xml, *, strict = false, gravity = None))]
    fn from_urdf_string(
        xml: &Bound<'_, PyAny>,
        strict: bool,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let xml = crate::args::text(xml, "xml")?;
        let model = Model::from_urdf_str_with(&xml, &urdf_options(strict)).py()?;
        Ok(Self::new(with_optional_gravity(model, gravity)?))
    }

    /// A serial chain from a Denavit–Hartenberg table.
    ///
    /// With `convention="modified"` (Craig, eq. 1.8 of the notes, the default),
    /// T_(i-1)i = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i); with
    /// `convention="standard"` (Paul, Corke's toolbox), T_(i-1)i = Rz(theta_i) Tz(d_i) Tx(a_i)
    /// Rx(alpha_i). The joint variable adds to theta (revolute) or d (prismatic).
    ///
    /// Each row is either a tuple of 4 numbers — modified: (alpha_prev, a_prev, d, theta),
    /// standard: (d, a, alpha, theta), all revolute and massless — or a dict with the keys
    ///
    /// * kinematics: modified `alpha` (= alpha_(i-1), alias `alpha_prev`), `a` (= a_(i-1),
    ///   alias `a_prev`), `d`, `theta`; standard `d`, `a`, `alpha`, `theta` (missing: 0);
    ///   `type`: "revolute" (default) or "prismatic";
    /// * dynamics (default massless): `mass`, `com` (3, in link frame i of the table's
    ///   convention), `inertia` about the COM (3 × 3, or [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]),
    ///   `rotor_inertia` (motor side J_m) and `gear_ratio` G (the link side sees G² J_m);
    /// * limits: `lower`, `upper`, `velocity`, `effort` (default unbounded).
    ///
    /// Frames are `link0` (base) … `link<n>` and `tool` when `tool` (a 4 × 4 homogeneous
    /// transform from link n) is given; joints are `joint1` … `joint<n>`.
    ///
    /// Raises:
    ///     OscError: unknown keys, non-finite or non-physical parameters.
    #[staticmethod]
    #[pyo3(signature = (rows, *, convention = None, tool = None, name = None, gravity = None, strict = false))]
    fn from_dh(
        rows: &Bound<'_, PyAny>,
        convention: Option<&Bound<'_, PyAny>>,
        tool: Option<&Bound<'_, PyAny>>,
        name: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        strict: bool,
    ) -> PyResult<Self> {
        let convention = match convention {
            Some(c) => crate::args::text(c, "convention")?.into_owned(),
            None => "modified".to_owned(),
        };
        let name = match name {
            Some(n) => crate::args::text(n, "name")?.into_owned(),
            None => "dh_robot".to_owned(),
        };
        let model = crate::dh::model_from_dh(rows, &convention, tool, &name, strict)?;
        Ok(Self::new(with_optional_gravity(model, gravity)?))
    }

    /// A copy of the model (with its own workspace).
    fn copy(&self) -> Self {
        Self::new(self.model.clone())
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    /// A copy of the model with another gravity vector (3).
    fn with_gravity(&self, gravity: &Bound<'_, PyAny>) -> PyResult<Self> {
        let g = arrays::vector3(gravity, "gravity")?;
        Ok(Self::new(
            self.model.clone().with_gravity_acceleration(g).py()?,
        ))
    }

    /// A copy of the model with every link's mass, first moment and rotational inertia
    /// multiplied by `scale` (a number, or one non-negative factor per body, in q order): the
    /// perturbed estimate models Â, b̂, ĝ of eq. 4.22-4.26 (e.g. `model.with_scaled_inertias(1.1)`).
    /// Rotor inertias are not scaled.
    fn with_scaled_inertias(&self, scale: &Bound<'_, PyAny>) -> PyResult<Self> {
        let n = self.model.dof();
        let factors = match scale.extract::<f64>() {
            Ok(s) => vec![s; n],
            Err(_) => arrays::vector(scale, "scale", Some(n))?,
        };
        arrays::check_finite("scale", &factors)?;
        if let Some(i) = factors.iter().position(|s| *s < 0.0) {
            return Err(osc_error(format!(
                "`scale` must be non-negative, got {} at index {i}",
                factors[i]
            )));
        }
        let model = self.model.map_inertias(|i, inertia| SpatialInertia {
            mass: inertia.mass * factors[i],
            first_moment: inertia.first_moment * factors[i],
            inertia_origin: inertia.inertia_origin * factors[i],
        });
        Ok(Self::new(model))
    }

    /// The robot name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// Number of degrees of freedom n (the length of q).
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Joint names, in the order of q.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(str::to_owned).collect()
    }

    /// Joint types ("revolute" or "prismatic"), in the order of q.
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.model
            .joints()
            .iter()
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// Parent body of every body (-1: the fixed base); body i is moved by joint i.
    #[getter]
    fn parents(&self) -> Vec<i64> {
        self.model
            .parents()
            .iter()
            .map(|p| p.map_or(-1, |p| p as i64))
            .collect()
    }

    /// Names of every frame (every URDF link, also those attached by fixed joints), in index
    /// order.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.model.frame_names().map(str::to_owned).collect()
    }

    /// The body carrying each frame (-1: the fixed base), in frame index order.
    #[getter]
    fn frame_bodies(&self) -> Vec<i64> {
        self.model
            .frames()
            .iter()
            .map(|f| f.body.map_or(-1, |b| b as i64))
            .collect()
    }

    /// True when the model has a frame called `name`.
    fn has_frame(&self, name: &Bound<'_, PyAny>) -> PyResult<bool> {
        let name = crate::args::text(name, "name")?;
        Ok(self.model.frame_id(&name).is_ok())
    }

    /// The index of the frame called `name` (also accepted wherever a frame name is).
    fn frame_index(&self, name: &Bound<'_, PyAny>) -> PyResult<usize> {
        let name = crate::args::text(name, "name")?;
        Ok(self.model.frame_id(&name).py()?.0)
    }

    /// The placement (4 × 4) of frame `frame` in the frame of its body (the joint frame of the
    /// body moving it, or the base frame).
    fn frame_placement<'py>(
        &mut self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let id = self.frame_id(frame)?;
        let h = self.model.frame(id).py()?.placement.to_homogeneous();
        arrays::output_matrix(py, "frame_placement", 4, 4, None, |r, c| h[(r, c)])
    }

    /// Lower position limits (n; -inf when unbounded).
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.limits.lower)
    }

    /// Upper position limits (n; +inf when unbounded).
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.limits.upper)
    }

    /// Velocity limits (n; +inf when unbounded).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.limits.velocity)
    }

    /// Effort (torque or force) limits (n; +inf when unbounded).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.limits.effort)
    }

    /// Rotor inertias reflected to the link side, G² J_m (n), added to the diagonal of A.
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.armature)
    }

    /// Viscous friction coefficients (n, link side; for simulation, not part of A, b, g).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.damping)
    }

    /// Coulomb friction (n, link side; for simulation, not part of A, b, g).
    #[getter]
    fn friction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.joint_values(py, |j| j.friction)
    }

    /// Total mass of the moving links (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Mass of every body (n).
    #[getter]
    fn link_masses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let masses: Vec<f64> = self.model.inertias().iter().map(|i| i.mass).collect();
        arrays::output_vector(py, "link_masses", &masses, None)
    }

    /// The gravity acceleration g0 in the base frame (3; default (0, 0, -9.81)). Setting it
    /// changes this model only (controllers copy the model when they are built). Not to be
    /// confused with the method `gravity(q)`, the joint torques g(q).
    #[getter(gravity_vector)]
    fn get_gravity_vector<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(
            py,
            "gravity_vector",
            self.model.gravity_acceleration().as_slice(),
            None,
        )
    }

    #[setter(gravity_vector)]
    fn set_gravity_vector(&mut self, gravity: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = arrays::vector3(gravity, "gravity")?;
        let model = self.model.clone().with_gravity_acceleration(g).py()?;
        self.replace(model);
        Ok(())
    }

    fn __repr__(&self) -> String {
        let g = self.model.gravity_acceleration();
        format!(
            "osc.Model(name={:?}, dof={}, frames={}, total_mass={:.4}, gravity=[{}, {}, {}])",
            self.model.name(),
            self.model.dof(),
            self.model.frames().len(),
            self.model.total_mass() + 0.0, // an empty sum is −0.0
            g.x,
            g.y,
            g.z
        )
    }
}

impl PyModel {
    fn joint_values<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&osc_core::model::Joint) -> f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self.model.joints().iter().map(f).collect();
        let array = numpy::PyArray1::from_vec(py, v);
        Ok(array.into_any())
    }
}
