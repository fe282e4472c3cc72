//! The references of the controller classes, read from Python: one kind per reference type of
//! osc-core ([`osc_core::Controller::Reference`]), each with the names of its entries.
//!
//! The same names are the keyword arguments of the class's `torque(q, qd, ...)` and the keys of
//! the `reference` dict of `Simulator.run` (fixed, or sampled per servo tick with one more
//! leading dimension, or returned by a callable `t -> dict`): both go through
//! [`ReferenceKind::parse`], so a reference means the same thing in a hand-written loop and in
//! `run`.

use nalgebra::{Matrix3, Vector3, Vector6};
use osc_core::control::JointReference;
use osc_core::operational::TaskSelection;
use osc_core::operational::controllers::{MotionForceReference, TaskCommand};
use osc_core::operational::reference::{PoseReference, PoseSetPoint};
use osc_core::redundancy::HierarchyCommand;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};

/// The value of a reference entry by name (`None` when absent).
pub(crate) type Entry<'a, 'py> = &'a dyn Fn(&'static str) -> PyResult<Option<Bound<'py, PyAny>>>;

/// A kind of reference: its entries and how to read them.
pub(crate) trait ReferenceKind: Clone + Send + 'static {
    /// The core reference type.
    type Reference: Send + 'static;

    /// The entries: (name, number of dimensions of the value at one instant).
    fn keys(&self) -> &'static [(&'static str, usize)];

    /// The reference from its entries.
    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<Self::Reference>;

    /// The same into an existing reference (without allocating, for the kinds that hold
    /// vectors). On error `reference` may be partly written.
    fn parse_into(&self, entry: Entry<'_, '_>, reference: &mut Self::Reference) -> PyResult<()> {
        *reference = self.parse(entry)?;
        Ok(())
    }

    /// For a dict whose entries are sampled (one more leading dimension than `keys` says), the
    /// number of samples; `None` for a dict of one instant.
    fn sample_count(&self, dict: &Bound<'_, PyDict>) -> PyResult<Option<usize>> {
        let mut count: Option<usize> = None;
        let mut fixed = false;
        for (key, ndim) in self.keys() {
            let Some(value) = dict.get_item(*key)? else {
                continue;
            };
            if value.is_none() {
                continue;
            }
            let array = arrays::float_array(&value, key)?;
            let shape = numpy::PyUntypedArrayMethods::shape(&array).to_vec();
            if shape.len() == ndim + 1 {
                match count {
                    Some(c) if c != shape[0] => {
                        return Err(osc_error(format!(
                            "`reference[{key:?}]` has {} samples, the other entries {c}",
                            shape[0]
                        )));
                    }
                    _ => count = Some(shape[0]),
                }
            } else {
                fixed = true;
            }
        }
        if fixed && count.is_some() {
            return Err(osc_error(
                "`reference`: either every entry is sampled (one more leading dimension) or none",
            ));
        }
        Ok(count)
    }

    /// The entry `value` of sample `k` of a sampled reference.
    fn sample<'py>(&self, value: &Bound<'py, PyAny>, k: usize) -> PyResult<Bound<'py, PyAny>> {
        value.get_item(k)
    }

    /// Checks the names of a reference dict: every key must be one of `keys`.
    fn check_names(&self, dict: &Bound<'_, PyDict>) -> PyResult<()> {
        for key in dict.keys() {
            let name: String = key.extract().map_err(|_| {
                osc_error("`reference` keys must be strings (the names of the entries)")
            })?;
            if !self.keys().iter().any(|(k, _)| *k == name) {
                return Err(osc_error(format!(
                    "`reference` has no entry {name:?}; the entries are {}",
                    self.keys()
                        .iter()
                        .map(|(k, _)| *k)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        Ok(())
    }
}

/// An optional 3-vector (zero when absent).
fn vector3_or_zero(entry: Entry<'_, '_>, name: &'static str) -> PyResult<Vector3<f64>> {
    match entry(name)? {
        Some(v) => arrays::vector3(&v, name),
        None => Ok(Vector3::zeros()),
    }
}

/// A required entry.
fn required<'py>(
    entry: Entry<'_, 'py>,
    name: &'static str,
    what: &str,
) -> PyResult<Bound<'py, PyAny>> {
    entry(name)?.ok_or_else(|| osc_error(format!("`{name}` ({what}) is required")))
}

/// Whether a task involves the orientation (and thus needs a reference orientation).
fn uses_orientation(selection: &TaskSelection) -> bool {
    match selection {
        TaskSelection::Position => false,
        TaskSelection::Pose | TaskSelection::Orientation => true,
        TaskSelection::Directions { rows, count } => {
            (0..*count).any(|r| (3..6).any(|c| rows[(r, c)] != 0.0))
        }
    }
}

/// The orientation entry: required for a task that controls the orientation, the identity
/// otherwise.
fn orientation(entry: Entry<'_, '_>, selection: &TaskSelection) -> PyResult<Matrix3<f64>> {
    match entry("orientation")? {
        Some(r) => arrays::rotation(&r, "orientation"),
        None if !uses_orientation(selection) => Ok(Matrix3::identity()),
        None => Err(osc_error(
            "`orientation` (3 × 3 rotation matrix) is required for a task that controls the \
             orientation",
        )),
    }
}

/// A pose set-point (goal): `position` (3) and `orientation` (3 × 3; not needed for a task
/// that does not control the orientation).
#[derive(Debug, Clone)]
pub(crate) struct PoseSetPointKind {
    pub(crate) selection: TaskSelection,
}

impl ReferenceKind for PoseSetPointKind {
    type Reference = PoseSetPoint;

    fn keys(&self) -> &'static [(&'static str, usize)] {
        &[("position", 1), ("orientation", 2)]
    }

    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<PoseSetPoint> {
        let position = arrays::vector3(
            &required(entry, "position", "the goal position, 3")?,
            "position",
        )?;
        PoseSetPoint::new(position, orientation(entry, &self.selection)?).py()
    }
}

/// A pose trajectory sample: `position`, `velocity`, `acceleration` (3 each),
/// `orientation` (3 × 3), `angular_velocity`, `angular_acceleration` (3 each); the
/// derivatives default to zero.
#[derive(Debug, Clone)]
pub(crate) struct PoseReferenceKind {
    pub(crate) selection: TaskSelection,
}

/// The entries of a pose trajectory sample.
const POSE_KEYS: [(&str, usize); 6] = [
    ("position", 1),
    ("velocity", 1),
    ("acceleration", 1),
    ("orientation", 2),
    ("angular_velocity", 1),
    ("angular_acceleration", 1),
];

/// A pose trajectory sample from its entries.
fn pose_reference(entry: Entry<'_, '_>, selection: &TaskSelection) -> PyResult<PoseReference> {
    let position = arrays::vector3(
        &required(entry, "position", "the desired position, 3")?,
        "position",
    )?;
    PoseReference::new(
        position,
        vector3_or_zero(entry, "velocity")?,
        vector3_or_zero(entry, "acceleration")?,
        orientation(entry, selection)?,
        vector3_or_zero(entry, "angular_velocity")?,
        vector3_or_zero(entry, "angular_acceleration")?,
    )
    .py()
}

impl ReferenceKind for PoseReferenceKind {
    type Reference = PoseReference;

    fn keys(&self) -> &'static [(&'static str, usize)] {
        &POSE_KEYS
    }

    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<PoseReference> {
        pose_reference(entry, &self.selection)
    }
}

/// The command of dynamic decoupling: `f_star` (m) and an added operational force `force`
/// (m, default zero).
#[derive(Debug, Clone)]
pub(crate) struct TaskCommandKind {
    pub(crate) dim: usize,
}

impl ReferenceKind for TaskCommandKind {
    type Reference = TaskCommand;

    fn keys(&self) -> &'static [(&'static str, usize)] {
        &[("f_star", 1), ("force", 1)]
    }

    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<TaskCommand> {
        let mut buffer = [0.0; 6];
        let m = self.dim;
        let mut command = TaskCommand::default();
        let f_star = required(entry, "f_star", "the desired task acceleration, m")?;
        arrays::read_vector(&f_star, "f_star", &mut buffer[..m])?;
        command.set_acceleration(&buffer[..m]).py()?;
        if let Some(force) = entry("force")? {
            arrays::read_vector(&force, "force", &mut buffer[..m])?;
            command.set_force(&buffer[..m]).py()?;
        }
        Ok(command)
    }
}

/// The reference of unified motion and force control: the pose trajectory sample entries and
/// `desired_force` (6: force; moment, to apply to the environment, base frame). The sensed
/// force is measured, not a reference.
#[derive(Debug, Clone)]
pub(crate) struct MotionForceKind;

impl ReferenceKind for MotionForceKind {
    type Reference = MotionForceReference;

    fn keys(&self) -> &'static [(&'static str, usize)] {
        &[
            ("position", 1),
            ("velocity", 1),
            ("acceleration", 1),
            ("orientation", 2),
            ("angular_velocity", 1),
            ("angular_acceleration", 1),
            ("desired_force", 1),
        ]
    }

    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<MotionForceReference> {
        Ok(MotionForceReference {
            motion: pose_reference(entry, &TaskSelection::Pose)?,
            desired_force: arrays::vector6(
                &required(
                    entry,
                    "desired_force",
                    "the force to apply, 6: force; moment",
                )?,
                "desired_force",
            )?,
        })
    }
}

/// The commands of a task hierarchy: `f_stars`, one array per level (m_k each).
#[derive(Debug, Clone)]
pub(crate) struct HierarchyKind {
    pub(crate) dims: Vec<usize>,
}

impl HierarchyKind {
    /// The per-level arrays of an `f_stars` value.
    fn levels<'py>(&self, value: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let items: Vec<Bound<'py, PyAny>> = value
            .try_iter()
            .map_err(|_| osc_error("`f_stars` must be a sequence of arrays, one per level"))?
            .collect::<PyResult<_>>()?;
        if items.len() != self.dims.len() {
            return Err(osc_error(format!(
                "`f_stars` must hold {} arrays (one per level), got {}",
                self.dims.len(),
                items.len()
            )));
        }
        Ok(items)
    }
}

impl ReferenceKind for HierarchyKind {
    type Reference = HierarchyCommand;

    fn keys(&self) -> &'static [(&'static str, usize)] {
        &[("f_stars", 1)]
    }

    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<HierarchyCommand> {
        let value = required(entry, "f_stars", "the desired accelerations, one per level")?;
        let mut command = HierarchyCommand::zeros(self.dims.len());
        for (k, (item, m)) in self.levels(&value)?.iter().zip(&self.dims).enumerate() {
            let mut v = [0.0; 6];
            arrays::read_vector(item, &format!("f_stars[{k}]"), &mut v[..*m])?;
            arrays::check_finite(&format!("f_stars[{k}]"), &v[..*m])?;
            command.accelerations[k] = Vector6::from_column_slice(&v);
        }
        Ok(command)
    }

    /// Sampled when every level's array is 2-D (samples × m_k).
    fn sample_count(&self, dict: &Bound<'_, PyDict>) -> PyResult<Option<usize>> {
        let Some(value) = dict.get_item("f_stars")? else {
            return Ok(None);
        };
        let mut count: Option<usize> = None;
        for (k, item) in self.levels(&value)?.iter().enumerate() {
            let array = arrays::float_array(item, "f_stars")?;
            let shape = numpy::PyUntypedArrayMethods::shape(&array).to_vec();
            let samples = (shape.len() == 2).then_some(shape[0]);
            if k > 0 && samples != count {
                return Err(osc_error(
                    "`reference[\"f_stars\"]`: every level must have the same number of samples",
                ));
            }
            count = samples;
        }
        Ok(count)
    }

    fn sample<'py>(&self, value: &Bound<'py, PyAny>, k: usize) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<Bound<'py, PyAny>> = self
            .levels(value)?
            .iter()
            .map(|item| item.get_item(k))
            .collect::<PyResult<_>>()?;
        Ok(pyo3::types::PyList::new(value.py(), rows)?.into_any())
    }
}

/// A joint reference: `q_des`, `qd_des`, `qdd_des` (n each; the derivatives default to zero).
#[derive(Debug, Clone)]
pub(crate) struct JointReferenceKind {
    pub(crate) dof: usize,
}

impl ReferenceKind for JointReferenceKind {
    type Reference = JointReference;

    fn keys(&self) -> &'static [(&'static str, usize)] {
        &[("q_des", 1), ("qd_des", 1), ("qdd_des", 1)]
    }

    fn parse(&self, entry: Entry<'_, '_>) -> PyResult<JointReference> {
        let mut r = JointReference::zeros(self.dof);
        self.parse_into(entry, &mut r)?;
        Ok(r)
    }

    fn parse_into(&self, entry: Entry<'_, '_>, r: &mut JointReference) -> PyResult<()> {
        if r.dof() != self.dof {
            *r = JointReference::zeros(self.dof);
        }
        r.qd.fill(0.0);
        r.qdd.fill(0.0);
        let q = required(entry, "q_des", "the joint set-point, n")?;
        arrays::read_vector(&q, "q_des", r.q.as_mut_slice())?;
        if let Some(v) = entry("qd_des")? {
            arrays::read_vector(&v, "qd_des", r.qd.as_mut_slice())?;
        }
        if let Some(v) = entry("qdd_des")? {
            arrays::read_vector(&v, "qdd_des", r.qdd.as_mut_slice())?;
        }
        for (name, v) in [("q_des", &r.q), ("qd_des", &r.qd), ("qdd_des", &r.qdd)] {
            arrays::check_finite(name, v.as_slice())?;
        }
        Ok(())
    }
}

/// A reference read from keyword arguments: `entries` maps names to the given values.
pub(crate) fn from_arguments<K: ReferenceKind>(
    kind: &K,
    entries: &[(&'static str, Option<&Bound<'_, PyAny>>)],
) -> PyResult<K::Reference> {
    kind.parse(&|name| {
        Ok(entries
            .iter()
            .find(|(k, _)| same_key(k, name))
            .and_then(|(_, v)| *v)
            .filter(|v| !v.is_none())
            .cloned())
    })
}

/// True when two entry names are equal; the names are usually the same static string, so that
/// comparing the pointers first decides without reading the text.
#[inline]
fn same_key(a: &str, b: &str) -> bool {
    std::ptr::eq(a, b) || a == b
}

/// A reference read from keyword arguments into `reference` (no allocation for the kinds that
/// hold vectors).
pub(crate) fn into_from_arguments<K: ReferenceKind>(
    kind: &K,
    entries: &[(&'static str, Option<&Bound<'_, PyAny>>)],
    reference: &mut K::Reference,
) -> PyResult<()> {
    kind.parse_into(
        &|name| {
            Ok(entries
                .iter()
                .find(|(k, _)| same_key(k, name))
                .and_then(|(_, v)| *v)
                .filter(|v| !v.is_none())
                .cloned())
        },
        reference,
    )
}

/// A reference read from a dict of one instant.
pub(crate) fn from_dict<K: ReferenceKind>(
    kind: &K,
    dict: &Bound<'_, PyDict>,
) -> PyResult<K::Reference> {
    kind.check_names(dict)?;
    kind.parse(&|name| Ok(dict.get_item(name)?.filter(|v| !v.is_none())))
}

/// Sample `k` of a sampled reference dict.
pub(crate) fn sample_of<K: ReferenceKind>(
    kind: &K,
    dict: &Bound<'_, PyDict>,
    k: usize,
) -> PyResult<K::Reference> {
    kind.parse(
        &|name| match dict.get_item(name)?.filter(|v| !v.is_none()) {
            Some(v) => Ok(Some(kind.sample(&v, k)?)),
            None => Ok(None),
        },
    )
}
