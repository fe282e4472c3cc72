//! `osc.MultiArmTracking`: object trajectory tracking by N arms with commanded internal forces
//! (osc-core `multi_arm::controller`, eq. 8.13 with the virtual linkage, eq. 8.21).

use nalgebra::DVector;
use osc_core::controller::{ControlInput, Controller};
use osc_core::multi_arm::{
    MultiArmReference, MultiArmRig, MultiArmTracking, RigData, WrenchDistribution,
};
use osc_core::operational::TaskSelection;
use osc_core::operational::controllers::{ForceGains, ServoGains};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::selection::SelectionMatrices;
use pyo3::prelude::*;

use crate::args;
use crate::arrays;
use crate::controllers::reference::{PoseReferenceKind, from_arguments};
use crate::errors::{IntoPyResult, osc_error};
use crate::multi_arm::{PyMultiArmRig, arm_index};

/// Registers `MultiArmTracking`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMultiArmTracking>()
}

/// Object trajectory tracking by the N arms of a rig with commanded internal forces (§8.1):
///
///     F* = ẍ_d − k_p (x − x_d) − k_v (ẋ − ẋ_d)          (eq. 4.34, the object's point x)
///     M* = ω̇_d − k_p,r δΦ − k_v,r (ω − ω_d)
///     F_i = Λ_i F* + μ_i + p_i + F_c,i                   (arm i's operational force at x)
///     [h_1 … h_N] = G⁻¹ [Λ_L F* + μ_L + p_L; t_d]        (grasp wrenches, virtual linkage)
///     F_c,i = [f_i; n_i + (p_i − x) × f_i]               (h_i moved from p_i to x)
///     Γ_i = J_iᵀ F_i + [I − J_iᵀ J̄_iᵀ] Γ_i0               (eq. 8.21, Γ_i0 of a posture)
///
/// Σ F_i is the F⊕ = Λ⊕ F* + μ⊕ + p⊕ of eq. 8.13, so with a perfect model the object obeys
/// ẍ = F* (eq. 8.14) and the grasp wrenches are h, i.e. the internal forces are t_d. Only the
/// object's need is distributed; each arm carries its own dynamics (applying G⁻¹ to the whole
/// F⊕ would put the arms' unequal inertial reactions into the internal forces). All pieces are
/// published: `osc.AugmentedObject` (Λ_i, μ_i, p_i, Λ_L, μ_L, p_L, J_i, p_i) and
/// `osc.VirtualLinkage` (G⁻¹).
///
/// Args:
///     rig: the `osc.MultiArmRig` (copied).
///     kp, kv: translation gains (s⁻², s⁻¹); kp_rot, kv_rot: rotation gains (default kp, kv).
///     distribution: "virtual_linkage" (default; 2 to 4 arms, internal forces commanded) or
///         "minimum_effort" (the object's need split with minimum total effort; the
///         internal-force set-point is then ignored).
///     orientation_error: δΦ formula ("euler_parameters", "direction_cosines", "exact").
///     force_axes, moment_axes: three booleans each: the axes of `force_frame` (default the
///         world axes) along which the object's force, and about which its moment, on the
///         environment is controlled instead of its motion (Ω̄ of eq. 4.40; default: none).
///         Then F*_force = −kf (F_s − F_d) − kvf ẋ in those directions, and the desired wrench
///         F_d (`torque(force=…)`) is added to what the object needs (eq. 4.50–4.52 for the
///         augmented object); F_s is `torque(sensed_force=…)` when measured.
///     kf, kvf: the force-loop gains (≥ 0, default 0).
///     estimate: an `osc.MultiArmRig` with the rig's kinematics (arms, bases, grasps) and other
///         dynamic parameters (arm inertias, object, gravity), from which every hatted
///         quantity Λ̂_i, μ̂_i, p̂_i, Λ̂_L, μ̂_L, p̂_L of eq. 8.13 is taken; the object then obeys
///         Λ⊕ ẍ + μ⊕ + p⊕ = Λ̂⊕ F* + μ̂⊕ + p̂⊕. Default: the rig itself (perfect estimates).
///
/// The control step runs in Rust; once the arguments are read it allocates nothing (besides
/// the returned array, unless `out=` is given). `RapierRig.run` runs the whole loop in Rust
/// with the GIL released.
///
/// Raises:
///     OscError: gains not finite and ≥ 0, an unknown distribution, the virtual linkage with
///         other than 2, 3 or 4 arms, a grasp frame on an arm's fixed base.
#[pyclass(name = "MultiArmTracking", module = "osc")]
pub(crate) struct PyMultiArmTracking {
    rig: MultiArmRig,
    data: RigData,
    controller: MultiArmTracking,
    reference: MultiArmReference,
    distribution: WrenchDistribution,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    stepped: bool,
}

/// F_d (default 0) and F_s (if given) of a multi-arm reference, 6-vectors, finite.
pub(crate) fn contact_wrenches(
    force: Option<&Bound<'_, PyAny>>,
    sensed_force: Option<&Bound<'_, PyAny>>,
) -> PyResult<(nalgebra::Vector6<f64>, Option<nalgebra::Vector6<f64>>)> {
    let read = |obj: &Bound<'_, PyAny>, name: &str| -> PyResult<nalgebra::Vector6<f64>> {
        let v = arrays::vector6(obj, name)?;
        arrays::check_finite(name, v.as_slice())?;
        Ok(v)
    };
    let f_d = match force.filter(|o| !o.is_none()) {
        Some(f) => read(f, "force")?,
        None => nalgebra::Vector6::zeros(),
    };
    let f_s = sensed_force
        .filter(|o| !o.is_none())
        .map(|f| read(f, "sensed_force"))
        .transpose()?;
    Ok((f_d, f_s))
}

fn gains(kp: f64, kv: f64, name: &str) -> PyResult<ServoGains> {
    ServoGains::new(kp, kv).map_err(|e| osc_error(format!("`{name}` gains: {e}")))
}

fn distribution_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<WrenchDistribution> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(WrenchDistribution::VirtualLinkage);
    };
    match args::text(obj, "distribution")?.as_ref() {
        "virtual_linkage" => Ok(WrenchDistribution::VirtualLinkage),
        "minimum_effort" => Ok(WrenchDistribution::MinimumEffort),
        other => Err(osc_error(format!(
            "`distribution` must be \"virtual_linkage\" or \"minimum_effort\", got {other:?}"
        ))),
    }
}

impl PyMultiArmTracking {
    /// The rig, its workspace and the osc-core controller, for `RapierRig.run`.
    pub(crate) fn loop_parts(&mut self) -> (&MultiArmRig, &mut RigData, &mut MultiArmTracking) {
        (&self.rig, &mut self.data, &mut self.controller)
    }

    /// Marks the diagnostics as those of a completed step (after a run).
    pub(crate) fn set_stepped(&mut self) {
        self.stepped = true;
    }

    /// The number of internal forces 6N − 6 of its reference.
    pub(crate) fn internal_dim(&self) -> usize {
        self.reference.internal_forces.len()
    }

    fn last(&self) -> PyResult<&MultiArmTracking> {
        if self.stepped {
            Ok(&self.controller)
        } else {
            Err(osc_error(
                "MultiArmTracking: no control step yet (call `torque`)",
            ))
        }
    }
}

#[pymethods]
impl PyMultiArmTracking {
    #[new]
    #[pyo3(signature = (rig, kp, kv, *, kp_rot = None, kv_rot = None, distribution = None, orientation_error = None, estimate = None, force_axes = None, moment_axes = None, force_frame = None, kf = 0.0, kvf = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        rig: PyRef<'_, PyMultiArmRig>,
        kp: f64,
        kv: f64,
        kp_rot: Option<f64>,
        kv_rot: Option<f64>,
        distribution: Option<&Bound<'_, PyAny>>,
        orientation_error: Option<&Bound<'_, PyAny>>,
        estimate: Option<PyRef<'_, PyMultiArmRig>>,
        force_axes: Option<[bool; 3]>,
        moment_axes: Option<[bool; 3]>,
        force_frame: Option<&Bound<'_, PyAny>>,
        kf: f64,
        kvf: f64,
    ) -> PyResult<Self> {
        let rig = rig.rig.clone();
        let translation = gains(kp, kv, "kp/kv")?;
        let rotation = gains(kp_rot.unwrap_or(kp), kv_rot.unwrap_or(kv), "kp_rot/kv_rot")?;
        let distribution = distribution_arg(distribution)?;
        let controller = MultiArmTracking::new(&rig, translation, rotation, distribution)
            .py()?
            .with_orientation_error(args::orientation_error_kind(orientation_error)?);
        let controller = match estimate {
            Some(e) => controller.with_estimate_rig(&rig, e.rig.clone()).py()?,
            None => controller,
        };
        let controller = if force_axes.is_some() || moment_axes.is_some() {
            let frame = match force_frame.filter(|f| !f.is_none()) {
                Some(f) => arrays::rotation(f, "force_frame")?,
                None => nalgebra::Matrix3::identity(),
            };
            let free = |axes: Option<[bool; 3]>| axes.unwrap_or([false; 3]).map(|force| !force);
            let selection =
                SelectionMatrices::from_frames(&frame, free(force_axes), &frame, free(moment_axes))
                    .py()?;
            let gains = ForceGains::new(kf, kvf).py()?;
            controller.with_force_control(selection, gains)
        } else {
            controller
        };
        let n = rig.dof();
        let reference = MultiArmReference::new(
            PoseReference::stationary(nalgebra::Vector3::zeros(), nalgebra::Matrix3::identity())
                .py()?,
            rig.arm_count(),
        );
        Ok(Self {
            data: rig.create_data(),
            controller,
            reference,
            distribution,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            tau: vec![0.0; n],
            rig,
            stepped: false,
        })
    }

    /// One control step: the stacked Γ (Σ nᵢ) for the rig state (q, q̇) and the object
    /// reference at this instant.
    ///
    /// Args:
    ///     q, qd: the stacked joint positions and velocities (Σ nᵢ, the rig's order).
    ///     position, velocity, acceleration: x_d, ẋ_d, ẍ_d of the object's point x (3 each,
    ///         world; the derivatives default to 0).
    ///     orientation: R_d, the object frame's desired orientation (3 × 3, world).
    ///     angular_velocity, angular_acceleration: ω_d, ω̇_d (3 each, world, default 0).
    ///     internal_forces: [t_d; m_d] (6N − 6, the order of `osc.VirtualLinkage`: tensions,
    ///         then internal moments; default 0).
    ///     force: F_d, the desired wrench of the object on the environment at x (6, world
    ///         [f; n], default 0; used in the force-controlled directions only).
    ///     sensed_force: F_s, the measured one (6), closing the force loop (default: open).
    ///     out: optional (Σ nᵢ,) float64 array for Γ.
    ///
    /// Raises:
    ///     OscError: wrong lengths, non-finite values, a rotation that is not one, a singular
    ///         arm or grasp arrangement.
    #[pyo3(signature = (q, qd, position, velocity = None, acceleration = None, orientation = None, angular_velocity = None, angular_acceleration = None, *, internal_forces = None, force = None, sensed_force = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn torque<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        orientation: Option<&Bound<'py, PyAny>>,
        angular_velocity: Option<&Bound<'py, PyAny>>,
        angular_acceleration: Option<&Bound<'py, PyAny>>,
        internal_forces: Option<&Bound<'py, PyAny>>,
        force: Option<&Bound<'py, PyAny>>,
        sensed_force: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.reference.pose = from_arguments(
            &PoseReferenceKind {
                selection: TaskSelection::Pose,
            },
            &[
                ("position", Some(position)),
                ("velocity", velocity),
                ("acceleration", acceleration),
                ("orientation", orientation),
                ("angular_velocity", angular_velocity),
                ("angular_acceleration", angular_acceleration),
            ],
        )?;
        match internal_forces.filter(|o| !o.is_none()) {
            Some(obj) => {
                let t = self.reference.internal_forces.as_mut_slice();
                arrays::read_vector(obj, "internal_forces", t)?;
                arrays::check_finite("internal_forces", t)?;
            }
            None => self.reference.internal_forces.fill(0.0),
        }
        let (f_d, f_s) = contact_wrenches(force, sensed_force)?;
        self.reference.force = f_d;
        self.reference.sensed_force = f_s;
        arrays::read_vector(q, "q", &mut self.q)?;
        arrays::read_vector(qd, "qd", &mut self.qd)?;
        arrays::check_finite("q", &self.q)?;
        arrays::check_finite("qd", &self.qd)?;
        self.stepped = false;
        let input = ControlInput::new(&self.q, &self.qd);
        self.controller
            .torque(
                &self.rig,
                &mut self.data,
                &input,
                &self.reference,
                &mut self.tau,
            )
            .py()?;
        self.stepped = true;
        arrays::output_vector(py, "tau", &self.tau, out)
    }

    /// A joint-space posture task in arm `arm`'s null space (eq. 8.21: Γ_i0 = A_i q̈_i0 with
    /// q̈_i0 = −k_p (q_i − q_i0) − k_v q̇_i, projected by [I − J_iᵀ J̄_iᵀ], J̄_i the arm's own
    /// dynamically consistent inverse at x, which is Theorem 4's). Only a redundant arm has a
    /// null space; for a 6-joint arm the projected torque is zero.
    ///
    /// Args:
    ///     arm: the arm index.
    ///     posture: q_i0 (n_i).
    ///     stiffness: k_p (scalar or n_i); damping: k_v (scalar).
    ///
    /// Raises:
    ///     OscError: an arm index out of range, wrong lengths, negative or non-finite gains.
    #[pyo3(signature = (arm, posture, stiffness, damping, *, joint_limit_margin = None, joint_limit_stiffness = 0.0))]
    fn set_posture(
        &mut self,
        arm: i64,
        posture: &Bound<'_, PyAny>,
        stiffness: &Bound<'_, PyAny>,
        damping: f64,
        joint_limit_margin: Option<f64>,
        joint_limit_stiffness: f64,
    ) -> PyResult<()> {
        let i = arm_index(&self.rig, arm)?;
        let task = crate::controllers::posture_task(
            &self.rig.arm(i).model,
            posture,
            stiffness,
            damping,
            joint_limit_margin,
            joint_limit_stiffness,
        )?;
        self.controller.set_posture(i, Some(task)).py()
    }

    /// Removes arm `arm`'s posture of `set_posture`.
    fn clear_posture(&mut self, arm: i64) -> PyResult<()> {
        let i = arm_index(&self.rig, arm)?;
        self.controller.set_posture(i, None).py()
    }

    /// Number of arms N.
    #[getter]
    fn arm_count(&self) -> usize {
        self.rig.arm_count()
    }

    /// Total number of joints Σ nᵢ.
    #[getter]
    fn dof(&self) -> usize {
        self.rig.dof()
    }

    /// "virtual_linkage" or "minimum_effort".
    #[getter]
    fn distribution(&self) -> &'static str {
        match self.distribution {
            WrenchDistribution::VirtualLinkage => "virtual_linkage",
            WrenchDistribution::MinimumEffort => "minimum_effort",
        }
    }

    /// The commanded grasp wrenches h_i of the last step ((N, 6), moment about p_i).
    #[getter]
    fn grasp_wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let h: &DVector<f64> = self.last()?.grasp_wrenches();
        arrays::output_matrix(py, "grasp_wrenches", h.len() / 6, 6, None, |r, c| {
            h[6 * r + c]
        })
    }

    /// F_i, arm i's operational force at x (6, world) of the last step.
    fn arm_force<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyAny>> {
        let i = arm_index(&self.rig, i)?;
        arrays::output_vector(py, "arm_force", self.last()?.arm_force(i).as_slice(), None)
    }

    /// x − x_d (3) of the last step.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.last()?.last_command();
        arrays::output_vector(py, "position_error", c.position_error.as_slice(), None)
    }

    /// δΦ (3) of the last step.
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.last()?.last_command();
        arrays::output_vector(
            py,
            "orientation_error",
            c.orientation_error.as_slice(),
            None,
        )
    }

    /// F*₆ = (F*; M*) (6) of the last step.
    #[getter]
    fn acceleration_command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.last()?.last_command();
        arrays::output_vector(py, "acceleration_command", c.acceleration.as_slice(), None)
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.MultiArmTracking(arms={}, distribution={:?})",
            self.rig.arm_count(),
            self.distribution()
        )
    }
}
