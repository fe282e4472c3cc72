//! `osc.Model`: an immutable robot model with hidden, reused workspaces.
//!
//! The Python class owns an [`osc_core::Model`] and a pool of workspaces (an
//! [`osc_core::Data`] and scratch buffers for the inputs), so that every method
//! (`model.mass_matrix(q)`, `model.jacobian(q, "flange")`, …) runs without allocating anything
//! but its result array, and a model shared by several threads gives each running call a
//! workspace of its own, also while a long call has released the GIL. This file holds the
//! constructors, attributes and the workspace pool; the computations are in `kinematics.rs`,
//! `dynamics.rs`, `operational.rs` and `redundancy.rs` (further `#[pymethods]` blocks on the
//! same class).

use std::cell::UnsafeCell;
use std::ops::{Deref, DerefMut};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use nalgebra::Vector3;
use osc_core::dynamics::{ChristoffelWorkspace, update_joint_space_model};
use osc_core::model::JointKind;
use osc_core::model::urdf::UrdfOptions;
use osc_core::operational::{InversionPolicy, Task, TaskConditioning, TaskDynamics, TaskSelection};
use osc_core::spatial::SpatialInertia;
use osc_core::{Data, FrameId, Model};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::args::{self, resolve_frame};
use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};

/// How many (name object → frame id) pairs a workspace remembers.
const FRAME_CACHE_SIZE: usize = 8;

/// Models with at least this many degrees of freedom release the GIL in their O(n²)–O(n³)
/// calls (Λ, J̄, Nᵀ, A⁻¹, …): from here on the computation (tens of µs) outweighs the cost of
/// releasing and re-taking the GIL. Christoffel symbols, ∂A/∂q and inverse kinematics always
/// release it.
pub(crate) const LARGE_MODEL_DOF: usize = 24;

/// Scratch state of one call on a model: the core [`Data`] and the buffers of the inputs.
/// A call owns its workspace exclusively (see [`WorkspacePool`]).
pub(crate) struct Workspace {
    /// The core workspace of the algorithms.
    pub(crate) data: Data,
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
    fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            data: model.create_data(),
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

    /// The frame named by `frame` (a `str`, or an `int` frame index), with a small cache of
    /// the name objects seen last (compared by identity: string literals are shared objects).
    pub(crate) fn frame_id(
        &mut self,
        model: &Model,
        frame: &Bound<'_, PyAny>,
    ) -> PyResult<FrameId> {
        if let Ok(name) = frame.cast::<PyString>() {
            for (cached, id) in &self.frame_cache {
                if cached.as_ptr() == name.as_ptr() {
                    return Ok(*id);
                }
            }
            let id = model.frame_id(&name.to_cow()?).py()?;
            let entry = (name.clone().unbind(), id);
            if self.frame_cache.len() < FRAME_CACHE_SIZE {
                self.frame_cache.push(entry);
            } else {
                self.frame_cache[self.frame_cache_next] = entry;
                self.frame_cache_next = (self.frame_cache_next + 1) % FRAME_CACHE_SIZE;
            }
            return Ok(id);
        }
        resolve_frame(model, frame)
    }

    /// Reads q into its buffer.
    #[inline]
    pub(crate) fn read_q(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.q)
    }

    /// Reads q and q̇ into their buffers.
    #[inline]
    pub(crate) fn read_q_qd(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        arrays::read_vector(q, "q", &mut self.q)?;
        arrays::read_vector(qd, "qd", &mut self.qd)
    }

    /// (Data, the Christoffel workspace (created on first use), q) for the Christoffel forms.
    pub(crate) fn christoffel_parts(
        &mut self,
        model: &Model,
    ) -> (&mut Data, &mut ChristoffelWorkspace, &[f64]) {
        let ch = self
            .christoffel
            .get_or_insert_with(|| ChristoffelWorkspace::new(model));
        (&mut self.data, ch, &self.q)
    }

    /// Updates the joint-space model at (q, v) (v = q̇ with `with_velocity`, else 0) and the task
    /// dynamics of (`frame`, `selection`, `policy`), whose buffers are reused when the last
    /// call had the same task. Pure Rust: runs with or without the GIL.
    pub(crate) fn update_task_dynamics(
        &mut self,
        model: &Model,
        frame: FrameId,
        selection: TaskSelection,
        policy: InversionPolicy,
        with_velocity: bool,
    ) -> osc_core::Result<TaskConditioning> {
        let Self {
            data,
            q,
            qd,
            zeros,
            task,
            ..
        } = self;
        let velocity = if with_velocity { &*qd } else { &*zeros };
        update_joint_space_model(model, data, q, velocity)?;
        let reusable = matches!(&*task, Some((p, td))
            if td.task().frame == frame && td.task().selection == selection && *p == policy);
        if !reusable {
            let td = TaskDynamics::new(model, Task { frame, selection })?.with_policy(policy)?;
            *task = Some((policy, td));
        }
        let (_, td) = task.as_mut().expect("set above");
        td.update(model, data)
    }

    /// The task dynamics of the last [`Workspace::update_task_dynamics`].
    pub(crate) fn task_dynamics(&self) -> &TaskDynamics {
        &self
            .task
            .as_ref()
            .expect("update_task_dynamics ran first")
            .1
    }
}

/// A value that one caller at a time may hold, taken without ever waiting: the lock of the
/// primary workspace. Cheaper than a `Mutex` on the path every call takes (one
/// compare-and-swap to take it, a plain release store to give it back, no poisoning: a call
/// that panics leaves nothing half-done that the next call reads, see [`WorkspacePool::take`]).
struct TryCell<T> {
    held: AtomicBool,
    value: UnsafeCell<T>,
}

// SAFETY: the value is reached only through a `TryCellGuard`, of which at most one exists at a
// time (the `held` flag, taken with acquire and released with release ordering), so moving the
// value between threads (T: Send) is all that sharing the cell allows.
unsafe impl<T: Send> Sync for TryCell<T> {}

impl<T> TryCell<T> {
    fn new(value: T) -> Self {
        Self {
            held: AtomicBool::new(false),
            value: UnsafeCell::new(value),
        }
    }

    /// The value, unless another caller holds it.
    #[inline]
    fn try_take(&self) -> Option<TryCellGuard<'_, T>> {
        self.held
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .ok()
            .map(|_| TryCellGuard { cell: self })
    }
}

/// Exclusive access to the value of a [`TryCell`], given back on drop.
pub(crate) struct TryCellGuard<'a, T> {
    cell: &'a TryCell<T>,
}

impl<T> Deref for TryCellGuard<'_, T> {
    type Target = T;
    #[inline]
    fn deref(&self) -> &T {
        // SAFETY: this guard is the only one (see `TryCell`).
        unsafe { &*self.cell.value.get() }
    }
}

impl<T> DerefMut for TryCellGuard<'_, T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut T {
        // SAFETY: this guard is the only one (see `TryCell`).
        unsafe { &mut *self.cell.value.get() }
    }
}

impl<T> Drop for TryCellGuard<'_, T> {
    #[inline]
    fn drop(&mut self) {
        self.cell.held.store(false, Ordering::Release);
    }
}

/// The workspaces of one model: a primary one, locked by the running call, and spares for
/// the calls that find it locked (another thread's call is running without the GIL), created
/// on first need and reused. Two calls never share a workspace, and a single-threaded program
/// uses the primary workspace forever (no allocation but the result arrays; one uncontended
/// lock per call).
pub(crate) struct WorkspacePool {
    primary: TryCell<Workspace>,
    /// Boxed: taking and returning a spare moves a pointer, not the workspace.
    #[allow(clippy::vec_box)]
    spares: Mutex<Vec<Box<Workspace>>>,
}

impl WorkspacePool {
    fn new(model: &Model) -> Self {
        Self {
            primary: TryCell::new(Workspace::new(model)),
            spares: Mutex::new(Vec::new()),
        }
    }

    /// A workspace for one call: the primary one if it is free, else a spare.
    #[inline]
    fn take(&self, model: &Model) -> PooledWorkspace<'_> {
        // A panic inside a call cannot leave a workspace unusable: every call overwrites the
        // inputs and results it reads.
        match self.primary.try_take() {
            Some(guard) => PooledWorkspace::Primary(guard),
            None => self.take_spare(model),
        }
    }

    /// A spare workspace (the primary one is in use by a call that released the GIL).
    #[cold]
    #[inline(never)]
    fn take_spare(&self, model: &Model) -> PooledWorkspace<'_> {
        let spare = self.spares().pop();
        let ws = spare.unwrap_or_else(|| Box::new(Workspace::new(model)));
        PooledWorkspace::Spare {
            pool: self,
            ws: Some(ws),
        }
    }

    /// The free spares (pushed and popped only: a poisoned lock is taken as it is).
    #[allow(clippy::vec_box)]
    fn spares(&self) -> MutexGuard<'_, Vec<Box<Workspace>>> {
        self.spares.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// A workspace owned by one call until it is dropped (also when the call fails).
pub(crate) enum PooledWorkspace<'a> {
    /// The primary workspace, given back on drop.
    Primary(TryCellGuard<'a, Workspace>),
    /// A spare, put back into the pool on drop.
    Spare {
        pool: &'a WorkspacePool,
        ws: Option<Box<Workspace>>,
    },
}

impl Deref for PooledWorkspace<'_> {
    type Target = Workspace;
    #[inline]
    fn deref(&self) -> &Workspace {
        match self {
            Self::Primary(guard) => guard,
            Self::Spare { ws, .. } => ws.as_deref().expect("present until drop"),
        }
    }
}

impl DerefMut for PooledWorkspace<'_> {
    #[inline]
    fn deref_mut(&mut self) -> &mut Workspace {
        match self {
            Self::Primary(guard) => guard,
            Self::Spare { ws, .. } => ws.as_deref_mut().expect("present until drop"),
        }
    }
}

impl Drop for PooledWorkspace<'_> {
    #[inline]
    fn drop(&mut self) {
        if let Self::Spare { pool, ws } = self
            && let Some(ws) = ws.take()
        {
            pool.spares().push(ws);
        }
    }
}

/// A robot model: the kinematic tree, link inertias, rotor inertias, joint limits, named
/// frames, the gravity acceleration g0 (§1.2 of the notes) and the singularity threshold of
/// its operational-space calls. Immutable: the `with_*` methods return modified copies.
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
/// Threads: a model may be shared by any number of Python threads. Each call works in a
/// workspace of its own (reused from call to call), and the long calls (inverse kinematics,
/// Christoffel symbols and ∂A/∂q, and the operational-space calls of models with 24 or more
/// dof) release the GIL, so that other threads run meanwhile.
#[pyclass(name = "Model", module = "osc", frozen)]
pub struct PyModel {
    pub(crate) model: Model,
    /// The inversion policy of Λ when a call does not give `singularity_threshold`.
    pub(crate) policy: InversionPolicy,
    workspaces: WorkspacePool,
}

impl PyModel {
    /// Wraps a core model, with the default singularity threshold.
    pub(crate) fn new(model: Model) -> Self {
        Self::with_policy(model, InversionPolicy::default())
    }

    fn with_policy(model: Model, policy: InversionPolicy) -> Self {
        let workspaces = WorkspacePool::new(&model);
        Self {
            model,
            policy,
            workspaces,
        }
    }

    /// A model of `model` with the singularity setting of `self`.
    fn derived(&self, model: Model) -> Self {
        Self::with_policy(model, self.policy)
    }

    /// A workspace for one call, owned by the caller until it is dropped.
    #[inline]
    pub(crate) fn workspace(&self) -> PooledWorkspace<'_> {
        self.workspaces.take(&self.model)
    }

    /// True when the O(n²)–O(n³) calls of this model release the GIL.
    #[inline]
    pub(crate) fn is_large(&self) -> bool {
        self.model.dof() >= LARGE_MODEL_DOF
    }
}

/// Runs `f` with the GIL released when `release` is true (long computations), else holding it.
#[inline]
pub(crate) fn detach_if<T: Send>(py: Python<'_>, release: bool, f: impl FnOnce() -> T + Send) -> T {
    if release { py.detach(f) } else { f() }
}

/// A gravity acceleration argument g0 (3, base frame).
fn gravity_acceleration_arg(g0: &Bound<'_, PyAny>) -> PyResult<Vector3<f64>> {
    let g0 = arrays::vector3(g0, "gravity_acceleration")?;
    arrays::check_finite("gravity_acceleration", g0.as_slice())?;
    Ok(g0)
}

/// Applies an optional gravity acceleration g0 to a model.
pub(crate) fn with_optional_gravity_acceleration(
    model: Model,
    gravity_acceleration: Option<&Bound<'_, PyAny>>,
) -> PyResult<Model> {
    match gravity_acceleration {
        Some(g0) => model
            .with_gravity_acceleration(gravity_acceleration_arg(g0)?)
            .py(),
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
    /// from `<dynamics>`. Meshes are never loaded; visual, collision, gazebo and material
    /// elements are not parsed. `<mimic>` joints load as independent joints, and an inertia
    /// tensor with a rounding-level negative principal moment (≤ max(1e-6 · trace, 1e-6 kg·m²))
    /// is repaired; both are listed in `model.warnings`.
    ///
    /// Args:
    ///     path: the file (str or os.PathLike).
    ///     strict: also reject inertia tensors violating the triangle inequality (the published
    ///         PUMA 560 data do) and those the rounding repair would fix.
    ///     gravity_acceleration: the gravity acceleration g0 in the base frame (3; default
    ///         (0, 0, -9.81) m/s²).
    ///
    /// Raises:
    ///     OscError: the file cannot be read, parsed or is not a supported tree.
    #[staticmethod]
    #[pyo3(signature = (path, *, strict = false, gravity_acceleration = None))]
    fn from_urdf(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        strict: bool,
        gravity_acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let path = path_arg(path)?;
        let options = urdf_options(strict);
        let model = py
            .detach(|| Model::from_urdf_file_with(&path, &options))
            .py()?;
        Ok(Self::new(with_optional_gravity_acceleration(
            model,
            gravity_acceleration,
        )?))
    }

    /// Loads a model from URDF text (see `Model.from_urdf`).
    #[staticmethod]
    #[pyo3(signature = (xml, *, strict = false, gravity_acceleration = None))]
    fn from_urdf_string(
        xml: &Bound<'_, PyAny>,
        strict: bool,
        gravity_acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let xml = crate::args::text(xml, "xml")?;
        let model = Model::from_urdf_str_with(&xml, &urdf_options(strict)).py()?;
        Ok(Self::new(with_optional_gravity_acceleration(
            model,
            gravity_acceleration,
        )?))
    }

    /// A serial chain from a Denavit–Hartenberg table.
    ///
    /// With `convention="modified"` (Craig, eq. 1.8 of the notes, the default),
    /// T_(i-1)i = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i); with
    /// `convention="standard"` (Paul, Corke's toolbox), T_(i-1)i = Rz(theta_i) Tz(d_i) Tx(a_i)
    /// Rx(alpha_i). The joint variable adds to theta (revolute) or d (prismatic).
    ///
    /// Each row is either a tuple of 4 numbers — modified: (alpha, a, d, theta) with
    /// alpha = alpha_(i-1) and a = a_(i-1), standard: (d, a, alpha, theta), all revolute and
    /// massless — or a dict with the keys
    ///
    /// * kinematics: modified `alpha` (= alpha_(i-1)), `a` (= a_(i-1)), `d`, `theta`; standard
    ///   `d`, `a`, `alpha`, `theta` (missing: 0);
    ///   `type`: "revolute" (default) or "prismatic";
    /// * dynamics (default massless): `mass`, `com` (3, in link frame i of the table's
    ///   convention), `inertia` about the COM (3 × 3, or [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]),
    ///   `rotor_inertia` (motor side J_m) and `gear_ratio` G (the link side sees G² J_m);
    /// * limits: `lower`, `upper`, `velocity`, `effort` (default unbounded).
    ///
    /// Frames are `link0` (base) … `link<n>` and `tool` when `tool` (a 4 × 4 homogeneous
    /// transform from link n) is given; joints are `joint1` … `joint<n>`. `gravity_acceleration`
    /// is g0 as for `Model.from_urdf`.
    ///
    /// Raises:
    ///     OscError: unknown keys, non-finite or non-physical parameters.
    #[staticmethod]
    #[pyo3(signature = (rows, *, convention = None, tool = None, name = None, gravity_acceleration = None, strict = false))]
    fn from_dh(
        rows: &Bound<'_, PyAny>,
        convention: Option<&Bound<'_, PyAny>>,
        tool: Option<&Bound<'_, PyAny>>,
        name: Option<&Bound<'_, PyAny>>,
        gravity_acceleration: Option<&Bound<'_, PyAny>>,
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
        Ok(Self::new(with_optional_gravity_acceleration(
            model,
            gravity_acceleration,
        )?))
    }

    /// A copy of the model. Models are immutable and may be shared by threads, so a copy is
    /// seldom needed.
    fn copy(&self) -> Self {
        self.derived(self.model.clone())
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    /// A copy of the model with another gravity acceleration g0 (3, base frame; e.g.
    /// `(0, -9.81, 0)` for the notes' RP manipulator, `(0, 0, 0)` without gravity).
    fn with_gravity_acceleration(&self, gravity_acceleration: &Bound<'_, PyAny>) -> PyResult<Self> {
        let g0 = gravity_acceleration_arg(gravity_acceleration)?;
        Ok(self.derived(self.model.clone().with_gravity_acceleration(g0).py()?))
    }

    /// A copy of the model whose operational-space calls (`task_inertia`,
    /// `dynamically_consistent_inverse`, `null_space_projector`, `task_bias`,
    /// `operational_dynamics`, …) use `singularity_threshold` when they are not given one: a
    /// number in (0, 1), the threshold on σ_min/σ_max of Λ⁻¹ below which Λ is the damped
    /// inverse, or None for the exact inverse (a singular Λ⁻¹ raises). The default of a new
    /// model is 1e-6.
    fn with_singularity_threshold(
        &self,
        singularity_threshold: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let policy = match args::SingularityThreshold::from_arg(singularity_threshold)? {
            args::SingularityThreshold::ModelSetting => self.policy,
            given => given.policy(self.policy)?,
        };
        Ok(Self::with_policy(self.model.clone(), policy))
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
        Ok(self.derived(model))
    }

    /// The robot name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// What the loader changed or interpreted (a list of sentences): an inertia tensor repaired
    /// from a rounding-level violation, a `<mimic>` joint loaded as an independent joint.
    /// Empty for a model taken exactly as written.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.model.warnings().to_vec()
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
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let id = resolve_frame(&self.model, frame)?;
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

    /// The gravity acceleration g0 in the base frame (3, m/s²; default (0, 0, -9.81)), from
    /// which the gravity torques `gravity(q)` = g(q) (eq. 3.22) follow. Read-only: use
    /// `with_gravity_acceleration` for a model with another g0.
    #[getter]
    fn gravity_acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(
            py,
            "gravity_acceleration",
            self.model.gravity_acceleration().as_slice(),
            None,
        )
    }

    /// The singularity threshold of the operational-space calls that are not given one: a
    /// number in (0, 1) (damped inverse of Λ⁻¹ below that σ_min/σ_max) or None (the exact
    /// inverse). Read-only: use `with_singularity_threshold` for a model with another setting.
    #[getter]
    fn singularity_threshold(&self) -> Option<f64> {
        args::policy_threshold(self.policy)
    }

    fn __repr__(&self) -> String {
        let g = self.model.gravity_acceleration();
        let threshold = match args::policy_threshold(self.policy) {
            Some(t) => format!("{t:e}"),
            None => "None".to_owned(),
        };
        format!(
            "osc.Model(name={:?}, dof={}, frames={}, total_mass={:.4}, \
             gravity_acceleration=[{}, {}, {}], singularity_threshold={threshold})",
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
