//! `osc.scenarios`: the scenarios of the notes (`osc_scenarios`), run in Rust with the GIL
//! released; each returns its metrics, its one-line summary, the CSV text and the recorded
//! series of its runs.

use osc_scenarios::{self as scenarios, ModelSource, ScenarioReport, ScenarioRun, ScenarioSetup};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{self, integrator_arg, positive};
use crate::errors::{IntoSimResult, osc_error};
use crate::model::PyModel;
use crate::reports::recorder_dict;

/// Registers the scenario functions (`osc._native.scenario_<name>`, re-exported as
/// `osc.scenarios.<name>`).
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scenario_dynamic_consistency, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_goal_position, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_trajectory_tracking, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_force_control, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_passive_vs_decoupling, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_robustness, m)?)?;
    Ok(())
}

/// `[("name", report.name as a Python object), …]`: the named fields of a report as metrics.
macro_rules! fields {
    ($py:expr, $r:expr, [$($f:ident),* $(,)?]) => {
        [$((stringify!($f), $r.$f.into_pyobject($py)?.into_any())),*]
    };
}

/// The report of a scenario as a dict: its metrics, `summary` (the one-line metric), `csv`
/// (the CSV text of its runs) and `runs` (label → series dict, see `Simulator.run`).
fn report_dict<'py, R: ScenarioReport>(
    py: Python<'py>,
    report: &R,
    metrics: &[(&str, Bound<'py, PyAny>)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in metrics {
        d.set_item(*k, v)?;
    }
    d.set_item("summary", report.summary())?;
    d.set_item("csv", report.to_csv_string().sim()?)?;
    let runs = PyDict::new(py);
    for ScenarioRun { label, recorder } in report.runs() {
        runs.set_item(label.as_str(), recorder_dict(py, recorder)?)?;
    }
    d.set_item("runs", runs)?;
    Ok(d)
}

/// The tracking errors as a dict.
fn tracking_dict<'py>(
    py: Python<'py>,
    e: &scenarios::trajectory_tracking::TrackingErrors,
) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    d.set_item("rms_position", e.rms_position)?;
    d.set_item("rms_orientation", e.rms_orientation)?;
    d.set_item("max_position", e.max_position)?;
    d.set_item("max_orientation", e.max_orientation)?;
    d.set_item("max_joint_excursion", e.max_joint_excursion)?;
    Ok(d.into_any())
}

/// Applies the overrides every scenario accepts to its setup: `duration` (s), `dt` (the plant
/// step; the servo runs at the new step too when it ran at every step), `integrator` and
/// `model` (an `osc.Model` in place of the bundled robot).
fn common_overrides(
    setup: &mut ScenarioSetup,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'_, PyAny>>,
    model: Option<PyRef<'_, PyModel>>,
) -> PyResult<()> {
    if let Some(d) = duration {
        setup.duration = positive("duration", d)?;
    }
    if let Some(h) = dt {
        let every_step = setup.servo_period == setup.step;
        setup.step = positive("dt", h)?;
        if every_step {
            setup.servo_period = setup.step;
        }
    }
    if let Some(i) = integrator {
        setup.integrator = integrator_arg(i)?;
    }
    if let Some(m) = model {
        setup.model = ModelSource::Model(Box::new(m.model.clone()));
    }
    Ok(())
}

/// Runs `f` with the GIL released and converts its error.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> osc_sim::Result<T> + Send) -> PyResult<T> {
    py.detach(f).sim()
}

/// Dynamic consistency on the 3R arm (§5.1.4, Fig. 5.1/5.2): the end-effector position held
/// while a null-space torque Γ0 = −A∇V0 drives the arm, once projected with the pseudo-inverse
/// J⁺ and once with the dynamically consistent inverse J̄.
///
/// Returns a dict: pseudo_inverse_drift, dynamically_consistent_drift (max |x(t) − x₀|, m),
/// null_space_amplitude (rad), summary, csv, runs ("pseudo_inverse",
/// "dynamically_consistent").
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, model = None))]
fn scenario_dynamic_consistency<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::dynamic_consistency::DynamicConsistencyConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    let r = detached(py, || scenarios::dynamic_consistency::run(&c))?;
    report_dict(
        py,
        &r,
        &fields!(
            py,
            r,
            [
                pseudo_inverse_drift,
                dynamically_consistent_drift,
                null_space_amplitude
            ]
        ),
    )
}

/// PUMA 560 goal-position motion with velocity saturation (§4.3.3, eq. 4.29-4.33): a straight
/// line at V_max except while accelerating and decelerating.
///
/// Returns a dict: max_line_deviation (m), peak_speed, v_max (m/s), distance, final_error (m),
/// cruise_time (s), summary, csv, runs ("goal_position").
#[pyfunction]
#[pyo3(signature = (*, v_max = None, duration = None, dt = None, integrator = None, model = None))]
fn scenario_goal_position<'py>(
    py: Python<'py>,
    v_max: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::goal_position::GoalPositionConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    if let Some(v) = v_max {
        c.v_max = positive("v_max", v)?;
    }
    let r = detached(py, || scenarios::goal_position::run(&c))?;
    report_dict(
        py,
        &r,
        &fields!(
            py,
            r,
            [
                max_line_deviation,
                peak_speed,
                v_max,
                distance,
                final_error,
                cruise_time
            ]
        ),
    )
}

/// Trajectory tracking on the Panda (§4.3.4, §4.4.5): a circle with fixed orientation and a
/// posture task in the null space, single-rate and (if configured) two-rate.
///
/// Returns a dict: single_rate, two_rate (None or a dict of rms_position (m),
/// rms_orientation (rad), max_position, max_orientation, max_joint_excursion), summary, csv,
/// runs.
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, model = None))]
fn scenario_trajectory_tracking<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::trajectory_tracking::TrajectoryTrackingConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    let r = detached(py, || scenarios::trajectory_tracking::run(&c))?;
    let two_rate = match &r.two_rate {
        Some(e) => tracking_dict(py, e)?,
        None => py.None().into_bound(py),
    };
    report_dict(
        py,
        &r,
        &[
            ("single_rate", tracking_dict(py, &r.single_rate)?),
            ("two_rate", two_rate),
        ],
    )
}

/// Unified motion and force control (§4.4.4) on the plane: the tool presses with the desired
/// normal force while sliding along a line.
///
/// backend: "compliant" (default: the ABA simulator's spring–damper plane contact) or "rapier"
/// (rapier's multibody, a 5 mm tool ball on a half-space, 4 substeps per step; the force is
/// read back from rapier's contact impulses).
///
/// Returns a dict: max_force_error, rms_force_error (N, after settling), max_tangential_error,
/// rms_tangential_error (m), contact_time (s or None), desired_force (N), summary, csv, runs.
#[pyfunction]
#[pyo3(signature = (*, desired_force = None, backend = None, duration = None, dt = None, integrator = None, model = None))]
#[allow(clippy::too_many_arguments)]
fn scenario_force_control<'py>(
    py: Python<'py>,
    desired_force: Option<f64>,
    backend: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    use scenarios::force_control::ContactBackend;
    let mut c = scenarios::force_control::ForceControlConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    if let Some(f) = desired_force {
        c.desired_force = positive("desired_force", f)?;
    }
    if let Some(b) = backend {
        c.backend = match args::text(b, "backend")?.as_ref() {
            "compliant" => ContactBackend::Compliant,
            "rapier" => ContactBackend::Rapier {
                substeps: 4,
                ball_radius: 5e-3,
            },
            other => {
                return Err(osc_error(format!(
                    "`backend` must be \"compliant\" or \"rapier\", got {other:?}"
                )));
            }
        };
    }
    let r = detached(py, || scenarios::force_control::run(&c))?;
    report_dict(
        py,
        &r,
        &fields!(
            py,
            r,
            [
                max_force_error,
                rms_force_error,
                max_tangential_error,
                rms_tangential_error,
                contact_time,
                desired_force
            ]
        ),
    )
}

/// The metrics of one goal motion as a dict.
fn goal_metrics_dict<'py>(
    py: Python<'py>,
    m: &scenarios::passive_vs_decoupling::GoalMotionMetrics,
) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    d.set_item("settling_time", m.settling_time)?;
    d.set_item("max_path_deviation", m.max_path_deviation)?;
    d.set_item("final_error", m.final_error)?;
    Ok(d.into_any())
}

/// Passive control (§4.3.1) against dynamic decoupling (§4.3.2) on the same PUMA goal.
///
/// Returns a dict: passive, decoupling (dicts of settling_time (s or None),
/// max_path_deviation, final_error (m)), settling_tolerance, summary, csv, runs.
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, model = None))]
fn scenario_passive_vs_decoupling<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::passive_vs_decoupling::PassiveVsDecouplingConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    let r = detached(py, || scenarios::passive_vs_decoupling::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            ("passive", goal_metrics_dict(py, &r.passive)?),
            ("decoupling", goal_metrics_dict(py, &r.decoupling)?),
            (
                "settling_tolerance",
                r.settling_tolerance.into_pyobject(py)?.into_any(),
            ),
        ],
    )
}

/// Robustness of dynamic decoupling (§4.3.2): tracking with exact and with perturbed model
/// estimates, each with and without μ̂.
///
/// Returns a dict: exact, exact_without_coriolis, perturbed, perturbed_without_coriolis (dicts
/// of tracking errors, see `trajectory_tracking`), summary, csv, runs.
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, model = None))]
fn scenario_robustness<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::robustness::RobustnessConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    let r = detached(py, || scenarios::robustness::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            ("exact", tracking_dict(py, &r.exact)?),
            (
                "exact_without_coriolis",
                tracking_dict(py, &r.exact_without_coriolis)?,
            ),
            ("perturbed", tracking_dict(py, &r.perturbed)?),
            (
                "perturbed_without_coriolis",
                tracking_dict(py, &r.perturbed_without_coriolis)?,
            ),
        ],
    )
}
