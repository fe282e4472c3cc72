//! `osc.RapierRig`: a closed-chain multi-arm rig simulated by rapier3d-f64 (osc-sim
//! `rapier_backend::RapierRig`): each arm a multibody, the object a free rigid body, the grasps
//! fixed impulse joints, the grasp wrenches read back from the joints' impulses.

use nalgebra::Vector6;
use numpy::PyArray1;
use osc_sim::rapier_backend::{RapierOptions, RapierRig, TorqueRefresh};
use pyo3::prelude::*;
use pyo3::types::PyBool;

use crate::args::{self, positive, type_name};
use crate::arrays;
use crate::errors::{IntoSimResult, osc_error};
use crate::multi_arm::PyMultiArmRig;

/// Registers `RapierRig`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRapierRig>()
}

/// `step` moves `&mut RapierRig` into a GIL-released closure.
const _: fn() = || {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<RapierRig>();
};

fn count_arg(obj: &Bound<'_, PyAny>, name: &str, min: u64) -> PyResult<u64> {
    let bad = || {
        osc_error(format!(
            "`{name}` must be an int ≥ {min}, got {}",
            obj.repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| type_name(obj))
        ))
    };
    if obj.is_instance_of::<PyBool>() {
        return Err(bad());
    }
    match obj.extract::<u64>() {
        Ok(n) if n >= min => Ok(n),
        _ => Err(bad()),
    }
}

fn torque_refresh_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<TorqueRefresh> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(TorqueRefresh::PerStep);
    };
    match args::text(obj, "torque_refresh")?.as_ref() {
        "per_step" => Ok(TorqueRefresh::PerStep),
        "per_substep" => Ok(TorqueRefresh::PerSubstep),
        other => Err(osc_error(format!(
            "`torque_refresh` must be \"per_step\" or \"per_substep\", got {other:?}"
        ))),
    }
}

/// A multi-arm rig on rapier3d-f64 (chapter 8 rigs): every arm a reduced-coordinate multibody
/// with its base at world_T_base, the object a free dynamic rigid body (frame O, the rig's
/// mass, centre of mass and inertia), every grasp a fixed impulse joint from the arm's grasp
/// frame to O_T_grasp; gravity on everything, ideal actuation, no colliders.
///
/// rapier's joints are velocity-level constraints with a position correction, solved by
/// projected Gauss–Seidel (16 sweeps per substep): the loops do not close exactly
/// (`loop_closure_error`: about 5e-6 m at 1 kHz × 4 substeps for two PUMAs moving a box,
/// 8e-7 m with 10 substeps, measured in osc-sim's tests). The grasp wrenches h_i (what arm i
/// exerts on the object, world axes, moment about the grasp point) are read back from the
/// joints' impulses of each step: what an F/T sensor at each wrist measures.
///
/// Args:
///     rig: the `osc.MultiArmRig` (copied).
///     q0: the stacked initial configuration (Σ nᵢ), at rest; the object is placed from arm 0.
///     dt: step (s, > 0; default 1 ms).
///     substeps: rapier substeps per step (int ≥ 1; default 4).
///     torque_refresh: "per_step" (default) or "per_substep", as for `osc.RapierSimulator`.
///
/// Raises:
///     OscError: bad dt/substeps, q0 of the wrong length or not finite, an arm rapier cannot
///         build.
#[pyclass(name = "RapierRig", module = "osc")]
pub(crate) struct PyRapierRig {
    pub(crate) sim: RapierRig,
    pub(crate) tau: Vec<f64>,
}

#[pymethods]
impl PyRapierRig {
    #[new]
    #[pyo3(signature = (rig, q0, dt = 1e-3, substeps = None, *, torque_refresh = None))]
    fn new(
        rig: PyRef<'_, PyMultiArmRig>,
        q0: &Bound<'_, PyAny>,
        dt: f64,
        substeps: Option<&Bound<'_, PyAny>>,
        torque_refresh: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let dt = positive("dt", dt)?;
        let substeps = match substeps {
            Some(s) => count_arg(s, "substeps", 1)? as usize,
            None => 4,
        };
        let q = arrays::vector(q0, "q0", Some(rig.rig.dof()))?;
        arrays::check_finite("q0", &q)?;
        let mut options = RapierOptions::new(dt, substeps);
        options.torque_refresh = torque_refresh_arg(torque_refresh)?;
        let sim = RapierRig::new(&rig.rig, options, &q).sim()?;
        Ok(Self {
            tau: vec![0.0; rig.rig.dof()],
            sim,
        })
    }

    /// Sets the stacked state (q, q̇) (Σ nᵢ each; q̇ default 0) with the object placed from
    /// arm 0's grasp (its velocity from arm 0's).
    ///
    /// Raises:
    ///     OscError: wrong lengths or non-finite values.
    #[pyo3(signature = (q, qd = None))]
    fn set_state(&mut self, q: &Bound<'_, PyAny>, qd: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let n = self.sim.rig().dof();
        let mut qv = vec![0.0; n];
        let mut qdv = vec![0.0; n];
        arrays::read_vector(q, "q", &mut qv)?;
        if let Some(qd) = qd.filter(|o| !o.is_none()) {
            arrays::read_vector(qd, "qd", &mut qdv)?;
        }
        arrays::check_finite("q", &qv)?;
        arrays::check_finite("qd", &qdv)?;
        self.sim.set_state(&qv, &qdv).sim()
    }

    /// Advances `steps` steps (default 1) with the stacked joint torques `tau` (Σ nᵢ; default:
    /// the last given, initially zero) and an optional wrench on the object (`wrench`, [f; n]
    /// in world axes, moment about O's origin) held over them. Long runs (> 1000 steps) release
    /// the GIL, checking Ctrl-C between chunks. Afterwards `grasp_wrenches` holds the last
    /// step's grasp wrenches.
    ///
    /// Raises:
    ///     OscError: wrong shapes, non-finite values, a diverged step (the state is then that
    ///         of the start of the failing step).
    #[pyo3(signature = (tau = None, wrench = None, steps = None))]
    fn step(
        &mut self,
        py: Python<'_>,
        tau: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
        steps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        if let Some(tau) = tau.filter(|t| !t.is_none()) {
            let mut t = vec![0.0; self.tau.len()];
            arrays::read_vector(tau, "tau", &mut t)?;
            arrays::check_finite("tau", &t)?;
            self.tau = t;
        }
        let wrench: Option<Vector6<f64>> = match wrench.filter(|w| !w.is_none()) {
            Some(w) => {
                let w = arrays::vector6(w, "wrench")?;
                arrays::check_finite("wrench", w.as_slice())?;
                Some(w)
            }
            None => None,
        };
        let steps = match steps {
            Some(s) => count_arg(s, "steps", 0)?,
            None => 1,
        };
        let sim = &mut self.sim;
        let tau = &self.tau;
        crate::run::step_in_chunks(py, steps, |n| {
            for _ in 0..n {
                sim.step(tau, wrench.as_ref())?;
            }
            Ok(())
        })
    }

    /// Simulated time t (s).
    #[getter]
    fn t(&self) -> f64 {
        self.sim.time()
    }

    /// Step dt (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt()
    }

    /// The stacked joint positions q (Σ nᵢ).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.q())
    }

    /// The stacked joint velocities q̇ (Σ nᵢ).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.qd())
    }

    /// world_T_O of rapier's object body (4 × 4).
    #[getter]
    fn object_pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let h = self.sim.object_pose().sim()?.to_homogeneous();
        arrays::output_matrix(py, "object_pose", 4, 4, None, |r, c| h[(r, c)])
    }

    /// The object velocity [v; ω] at O's origin, world axes (6).
    #[getter]
    fn object_twist<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.sim.object_twist().sim()?;
        arrays::output_vector(py, "object_twist", v.as_slice(), None)
    }

    /// The grasp wrenches h_i of the last step ((N, 6), [f; n] what arm i exerts on the
    /// object, world axes, moment about the grasp point; zero before the first step).
    #[getter]
    fn grasp_wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let h = self.sim.grasp_wrenches();
        arrays::output_matrix(py, "grasp_wrenches", h.len(), 6, None, |r, c| h[r][c])
    }

    /// The largest loop-closure error over the grasps: (position in m, orientation in rad)
    /// between each arm's grasp frame and the object's grasp placement world_T_O · O_T_grasp.
    #[getter]
    fn loop_closure_error(&self) -> PyResult<(f64, f64)> {
        let e = self.sim.max_loop_closure_error().sim()?;
        Ok((e.position, e.orientation))
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.RapierRig(arms={}, dt={}, substeps={}, t={})",
            self.sim.rig().arm_count(),
            self.sim.dt(),
            self.sim.options().substeps,
            self.sim.time()
        )
    }
}
