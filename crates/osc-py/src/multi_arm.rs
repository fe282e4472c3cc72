//! Chapter 8 of the notes, multi-arm systems (osc-core `multi_arm`): the class
//! `osc.MultiArmRig`, N arms placed in a world frame that rigidly hold one object.

use nalgebra::Vector3;
use osc_core::multi_arm::{MultiArmRig, RigArm, RigData, RigObject};
use osc_core::spatial::{SpatialInertia, Transform};
use pyo3::prelude::*;

use crate::args;
use crate::arrays;
use crate::dh::transform_arg;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::PyModel;

/// Registers `MultiArmRig`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMultiArmRig>()
}

/// N arms rigidly grasping one rigid object (chapter 8 of the notes).
///
/// `MultiArmRig(models, bases, grasp_frames, object_to_grasp, object_mass, object_com=(0, 0, 0),
/// object_inertia=None, gravity_acceleration=(0, 0, -9.81))`:
///
/// * `models`: the arms (`osc.Model`, one per arm, in the rig's order);
/// * `bases`: world_T_base of each arm (4 × 4);
/// * `grasp_frames`: the frame of each arm's model that holds the object (name or index);
/// * `object_to_grasp`: O_T_grasp, each grasp frame's pose in the object frame O (4 × 4);
/// * the object: mass, centre of mass and inertia about it (3 × 3, default zero) in O, whose
///   origin is the operational point x;
/// * `gravity_acceleration`: g0 in world axes; each arm's model gets g0 rotated into its base.
///
/// Conventions (as in Rust): everything in world axes; the stacked q, q̇ and Γ of the rig are
/// the arms' vectors concatenated in the rig's order (`joint_range(i)`); wrenches are [f; n],
/// and the grasp wrench of arm i is what it exerts on the object, moment about its grasp point.
///
/// `MultiArmRig.from_configuration(models, bases, grasp_frames, q, object_pose, ...)` builds a
/// rig whose loops close at the stacked configuration q with O at `object_pose`.
///
/// Raises:
///     OscError: lists of different lengths (the arm count must agree), no arm, an unknown
///         grasp frame, a transform that is not rigid, non-finite numbers, an object mass that
///         is not > 0, an unphysical inertia.
#[pyclass(name = "MultiArmRig", module = "osc")]
pub(crate) struct PyMultiArmRig {
    pub(crate) rig: MultiArmRig,
    data: RigData,
    q: Vec<f64>,
    poses: Vec<Transform>,
}

/// The items of a list argument (any iterable but a str).
fn list<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(osc_error(format!("`{name}` must be a list, got a str")));
    }
    obj.try_iter()
        .map_err(|_| {
            osc_error(format!(
                "`{name}` must be a list, got {}",
                args::type_name(obj)
            ))
        })?
        .collect::<PyResult<Vec<_>>>()
}

/// The arms and object of a constructor call.
fn rig_parts(
    models: &Bound<'_, PyAny>,
    bases: &Bound<'_, PyAny>,
    grasp_frames: &Bound<'_, PyAny>,
    object_to_grasp: Option<&Bound<'_, PyAny>>,
    object: (f64, Option<&Bound<'_, PyAny>>, Option<&Bound<'_, PyAny>>),
) -> PyResult<(Vec<RigArm>, RigObject)> {
    let models = list(models, "models")?;
    let bases = list(bases, "bases")?;
    let frames = list(grasp_frames, "grasp_frames")?;
    let placements = object_to_grasp
        .map(|o| list(o, "object_to_grasp"))
        .transpose()?;
    let count = models.len();
    let mut lengths = vec![("bases", bases.len()), ("grasp_frames", frames.len())];
    if let Some(p) = &placements {
        lengths.push(("object_to_grasp", p.len()));
    }
    for (name, len) in lengths {
        if len != count {
            return Err(osc_error(format!(
                "mismatched arm count: {count} models but {len} entries in `{name}`"
            )));
        }
    }
    let mut arms = Vec::with_capacity(count);
    for i in 0..count {
        let model = models[i]
            .cast::<PyModel>()
            .map_err(|_| {
                osc_error(format!(
                    "`models[{i}]` must be an osc.Model, got {}",
                    args::type_name(&models[i])
                ))
            })?
            .get()
            .model
            .clone();
        let grasp_frame = args::resolve_frame(&model, &frames[i])
            .map_err(|e| osc_error(format!("`grasp_frames[{i}]`: {e}")))?;
        let base = transform_arg(&bases[i], &format!("bases[{i}]"))?;
        let object_to_grasp = match &placements {
            Some(p) => transform_arg(&p[i], &format!("object_to_grasp[{i}]"))?,
            None => Transform::identity(),
        };
        arms.push(RigArm {
            model,
            base,
            grasp_frame,
            object_to_grasp,
        });
    }
    let (mass, com, inertia) = object;
    let com = match com {
        Some(c) => {
            let c = arrays::vector3(c, "object_com")?;
            arrays::check_finite("object_com", c.as_slice())?;
            c
        }
        None => Vector3::zeros(),
    };
    let inertia = match inertia {
        Some(i) => {
            let i = arrays::matrix3(i, "object_inertia")?;
            arrays::check_finite("object_inertia", i.as_slice())?;
            i
        }
        None => nalgebra::Matrix3::zeros(),
    };
    if !(mass.is_finite() && mass > 0.0) {
        return Err(osc_error(format!(
            "`object_mass` must be finite and > 0, got {mass}"
        )));
    }
    let inertia = SpatialInertia::from_com(mass, com, inertia).py()?;
    Ok((arms, RigObject { inertia }))
}

/// `i` as an arm index of `rig`, or an `osc.OscError`.
pub(crate) fn arm_index(rig: &MultiArmRig, i: i64) -> PyResult<usize> {
    usize::try_from(i)
        .ok()
        .filter(|&i| i < rig.arm_count())
        .ok_or_else(|| {
            osc_error(format!(
                "arm index {i} out of range: the rig has {} arms",
                rig.arm_count()
            ))
        })
}

fn gravity_arg(g: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    match g {
        Some(g) => {
            let g = arrays::vector3(g, "gravity_acceleration")?;
            arrays::check_finite("gravity_acceleration", g.as_slice())?;
            Ok(g)
        }
        None => Ok(osc_core::model::DEFAULT_GRAVITY_ACCELERATION),
    }
}

pub(crate) fn homogeneous<'py>(
    py: Python<'py>,
    name: &str,
    x: &Transform,
) -> PyResult<Bound<'py, PyAny>> {
    let h = x.to_homogeneous();
    arrays::output_matrix(py, name, 4, 4, None, |r, c| h[(r, c)])
}

impl PyMultiArmRig {
    pub(crate) fn wrap(rig: MultiArmRig) -> Self {
        Self {
            data: rig.create_data(),
            q: vec![0.0; rig.dof()],
            poses: vec![Transform::identity(); rig.arm_count()],
            rig,
        }
    }

    fn arm_index(&self, i: i64) -> PyResult<usize> {
        arm_index(&self.rig, i)
    }
}

#[pymethods]
impl PyMultiArmRig {
    #[new]
    #[pyo3(signature = (models, bases, grasp_frames, object_to_grasp, object_mass, object_com = None, object_inertia = None, gravity_acceleration = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        models: &Bound<'_, PyAny>,
        bases: &Bound<'_, PyAny>,
        grasp_frames: &Bound<'_, PyAny>,
        object_to_grasp: &Bound<'_, PyAny>,
        object_mass: f64,
        object_com: Option<&Bound<'_, PyAny>>,
        object_inertia: Option<&Bound<'_, PyAny>>,
        gravity_acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (arms, object) = rig_parts(
            models,
            bases,
            grasp_frames,
            Some(object_to_grasp),
            (object_mass, object_com, object_inertia),
        )?;
        let rig = MultiArmRig::new(arms, object, gravity_arg(gravity_acceleration)?).py()?;
        Ok(Self::wrap(rig))
    }

    /// A rig whose loops close at the stacked configuration `q` (Σ nᵢ) with the object frame
    /// at `object_pose` (world_T_O, 4 × 4): each grasp placement O_T_grasp is derived from the
    /// arms' grasp poses there. Other arguments as for the constructor.
    #[staticmethod]
    #[pyo3(signature = (models, bases, grasp_frames, q, object_pose, object_mass, object_com = None, object_inertia = None, gravity_acceleration = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_configuration(
        models: &Bound<'_, PyAny>,
        bases: &Bound<'_, PyAny>,
        grasp_frames: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        object_pose: &Bound<'_, PyAny>,
        object_mass: f64,
        object_com: Option<&Bound<'_, PyAny>>,
        object_inertia: Option<&Bound<'_, PyAny>>,
        gravity_acceleration: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (arms, object) = rig_parts(
            models,
            bases,
            grasp_frames,
            None,
            (object_mass, object_com, object_inertia),
        )?;
        let dof: usize = arms.iter().map(|a| a.model.dof()).sum();
        let q = arrays::vector(q, "q", Some(dof))?;
        arrays::check_finite("q", &q)?;
        let pose = transform_arg(object_pose, "object_pose")?;
        let g = gravity_arg(gravity_acceleration)?;
        let rig = MultiArmRig::from_configuration(arms, object, g, &q, &pose).py()?;
        Ok(Self::wrap(rig))
    }

    /// Number of arms N.
    #[getter]
    fn arm_count(&self) -> usize {
        self.rig.arm_count()
    }

    /// Total number of joints Σ nᵢ (the length of the stacked q, q̇, Γ).
    #[getter]
    fn dof(&self) -> usize {
        self.rig.dof()
    }

    /// (start, stop) of arm i's joints in the stacked vectors: `q[start:stop]`.
    fn joint_range(&self, i: i64) -> PyResult<(usize, usize)> {
        let r = self.rig.joint_range(self.arm_index(i)?);
        Ok((r.start, r.end))
    }

    /// Arm i's model (a copy, with the world gravity rotated into its base frame).
    fn arm_model(&self, i: i64) -> PyResult<PyModel> {
        Ok(PyModel::new(self.rig.arm(self.arm_index(i)?).model.clone()))
    }

    /// world_T_base of arm i (4 × 4).
    fn base<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyAny>> {
        homogeneous(py, "base", &self.rig.arm(self.arm_index(i)?).base)
    }

    /// The name of arm i's grasp frame.
    fn grasp_frame(&self, i: i64) -> PyResult<String> {
        let arm = self.rig.arm(self.arm_index(i)?);
        Ok(arm.model.frame(arm.grasp_frame).py()?.name.clone())
    }

    /// O_T_grasp of arm i (4 × 4): its grasp frame's pose in the object frame.
    fn object_to_grasp<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyAny>> {
        homogeneous(
            py,
            "object_to_grasp",
            &self.rig.arm(self.arm_index(i)?).object_to_grasp,
        )
    }

    /// The object's mass (kg).
    #[getter]
    fn object_mass(&self) -> f64 {
        self.rig.object().inertia.mass
    }

    /// The object's centre of mass in O (3).
    #[getter]
    fn object_com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(
            py,
            "object_com",
            self.rig.object().inertia.com().as_slice(),
            None,
        )
    }

    /// The object's inertia about its centre of mass, axes of O (3 × 3).
    #[getter]
    fn object_inertia<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_matrix3(
            py,
            "object_inertia",
            &self.rig.object().inertia.inertia_com(),
        )
    }

    /// World gravity acceleration g0 (3).
    #[getter]
    fn gravity_acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.rig.gravity_acceleration();
        arrays::output_vector(py, "gravity_acceleration", g.as_slice(), None)
    }

    /// world_T_grasp of every arm at the stacked configuration q: an (N, 4, 4) array.
    ///
    /// Raises:
    ///     OscError: q of the wrong length or not finite.
    fn grasp_poses<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        arrays::read_vector(q, "q", &mut self.q)?;
        self.rig
            .grasp_poses(&mut self.data, &self.q, &mut self.poses)
            .py()?;
        let poses = &self.poses;
        arrays::output(py, "grasp_poses", &[poses.len(), 4, 4], None, |s| {
            for (k, x) in poses.iter().enumerate() {
                let h = x.to_homogeneous();
                for r in 0..4 {
                    for c in 0..4 {
                        s[16 * k + 4 * r + c] = h[(r, c)];
                    }
                }
            }
        })
    }

    /// The largest loop-closure error at q with the object at `object_pose` (4 × 4):
    /// (position error in m, orientation error in rad) over the arms.
    fn closure_error(
        &mut self,
        q: &Bound<'_, PyAny>,
        object_pose: &Bound<'_, PyAny>,
    ) -> PyResult<(f64, f64)> {
        arrays::read_vector(q, "q", &mut self.q)?;
        let pose = transform_arg(object_pose, "object_pose")?;
        self.rig
            .closure_error(&mut self.data, &self.q, &pose, &mut self.poses)
            .py()
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self.rig.arms().iter().map(|a| a.model.name()).collect();
        format!(
            "osc.MultiArmRig(arms={:?}, dof={}, object_mass={})",
            names,
            self.rig.dof(),
            self.rig.object().inertia.mass
        )
    }
}
