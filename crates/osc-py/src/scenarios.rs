//! `osc.scenarios`: the scenarios of the notes (`osc_scenarios`), run in Rust with the GIL
//! released; each returns its metrics, its one-line summary, the CSV text and the recorded
//! series of its runs.

use numpy::{PyArray1, PyArray2};
use osc_scenarios::singularities::{Fig55Config, Fig56Config};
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
    m.add_function(wrap_pyfunction!(scenario_fig_5_5, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_fig_5_6, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_macro_mini_coordination, m)?)?;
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

/// A bool as a Python object.
fn flag(py: Python<'_>, value: bool) -> Bound<'_, PyAny> {
    pyo3::types::PyBool::new(py, value).to_owned().into_any()
}

/// A finite number or an `osc.OscError` naming it.
fn finite(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(osc_error(format!("`{name}` must be finite, got {value}")))
    }
}

/// Adds to the series dict of every run of a singularity scenario the pose error as two
/// (N, 3) arrays: `position_error` (x − x_g, m) and `orientation_error` (δΦ = log(R R_gᵀ), rad),
/// stacked from the columns ex, ey, ez and ephi_x, ephi_y, ephi_z.
fn add_pose_errors<R: ScenarioReport>(report: &R, dict: &Bound<'_, PyDict>) -> PyResult<()> {
    let py = dict.py();
    let runs = dict
        .get_item("runs")?
        .ok_or_else(|| osc_error("scenario report without runs"))?
        .cast_into::<PyDict>()?;
    for ScenarioRun { label, recorder } in report.runs() {
        let Some(series) = runs.get_item(label.as_str())? else {
            continue;
        };
        let series = series.cast_into::<PyDict>()?;
        for (key, names) in [
            ("position_error", ["ex", "ey", "ez"]),
            ("orientation_error", ["ephi_x", "ephi_y", "ephi_z"]),
        ] {
            let columns: Vec<Vec<f64>> = names
                .iter()
                .map(|n| recorder.column(n).unwrap_or_default())
                .collect();
            let rows: Vec<Vec<f64>> = (0..recorder.len())
                .map(|i| {
                    columns
                        .iter()
                        .map(|c| c.get(i).copied().unwrap_or(f64::NAN))
                        .collect()
                })
                .collect();
            let array = if rows.is_empty() {
                PyArray2::<f64>::zeros(py, [0, 3], false).into_any()
            } else {
                PyArray2::from_vec2(py, &rows)
                    .map_err(|e| osc_error(e.to_string()))?
                    .into_any()
            };
            series.set_item(key, array)?;
        }
    }
    Ok(())
}

/// Fig. 5.5 of the notes (§5.2.3): the PUMA 560 starts in the compound elbow-lock + wrist-lock
/// configuration (arm stretched along x0, q5 = 0) and the singularity-aware goal-position
/// controller (`osc.SingularityAwareController`, closed form, η = 0.15) translates the flange
/// `distance` m along the arm's line, inward, holding the other five coordinates: the Type 1
/// handling moves the end effector along the singular direction by the elbow's null motion,
/// without internal motion of joints 4 and 6.
///
/// Args:
///     distance: the translation along the arm's line (m; default 0.1; negative: outward,
///         beyond the reach).
///     closed_form: the PUMA closed form (default True) or the numeric detector (False).
///     duration (default 3 s), dt, integrator, model: as for every scenario.
///
/// Returns a dict: direction (3, the arm's line at the start, inward), held_position_error
/// (m, max error orthogonal to it), held_orientation_error (rad), final_error (m),
/// wrist_roll_motion (rad, max |Δq4|, |Δq6|), peak_torque_ratio (max |Γ_i|/effort limit_i of
/// the commands), peak_joint_rate (rad/s), non_finite, boundary_exit (s or None: when the
/// run left the last neighbourhood), summary, csv, runs ("fig_5_5": t, q, qd, tau, x,
/// position_error (N, 3), orientation_error (N, 3), singular_count, full_task_weight,
/// min_ratio, and the columns ex … ephi_z).
#[pyfunction]
#[pyo3(signature = (*, distance = None, closed_form = None, duration = None, dt = None, integrator = None, model = None))]
#[allow(clippy::too_many_arguments)]
fn scenario_fig_5_5<'py>(
    py: Python<'py>,
    distance: Option<f64>,
    closed_form: Option<bool>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = Fig55Config::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    if let Some(d) = distance {
        c.distance = finite("distance", d)?;
    }
    if let Some(cf) = closed_form {
        c.controller.closed_form = cf;
    }
    let r = detached(py, || scenarios::singularities::fig_5_5(&c))?;
    let mut metrics = vec![(
        "direction",
        PyArray1::from_slice(py, r.direction.as_slice()).into_any(),
    )];
    metrics.extend(fields!(
        py,
        r,
        [
            held_position_error,
            held_orientation_error,
            final_error,
            wrist_roll_motion,
            peak_torque_ratio,
            peak_joint_rate,
            boundary_exit
        ]
    ));
    metrics.push(("non_finite", flag(py, r.non_finite)));
    let d = report_dict(py, &r, &metrics)?;
    add_pose_errors(&r, &d)?;
    Ok(d)
}

/// Fig. 5.6 of the notes (§5.2.3): the PUMA 560 starts in wrist lock (q = (0, π/4, −π, 0, 0,
/// 0), q5 = 0) and is commanded to rotate `angle` about the singular direction n = z4 × z5,
/// holding the position. The Type 2 handling turns n away from the commanded rotation by the
/// self-motion of joints 4 and 6 (q4 + q6 constant), after which joint 5 carries the rotation;
/// the joint velocities change steeply at the neighbourhood's boundary while the end effector
/// moves smoothly.
///
/// Args:
///     angle: the rotation about n (rad; default π/4).
///     closed_form: the PUMA closed form (default True) or the numeric detector (False).
///     duration (default 4 s), dt, integrator, model: as for every scenario.
///
/// Returns a dict: direction (3, n at the start), final_orientation_error (rad),
/// position_excursion (m, max |x − x_g|), joint_change (6, q(T) − q(0), rad),
/// arm_joint_motion (rad, max |Δq_i| of joints 1–3), peak_torque_ratio, peak_joint_rate,
/// non_finite, boundary_exit (s or None), summary, csv, runs ("fig_5_6", as for `fig_5_5`).
#[pyfunction]
#[pyo3(signature = (*, angle = None, closed_form = None, duration = None, dt = None, integrator = None, model = None))]
#[allow(clippy::too_many_arguments)]
fn scenario_fig_5_6<'py>(
    py: Python<'py>,
    angle: Option<f64>,
    closed_form: Option<bool>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = Fig56Config::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    if let Some(a) = angle {
        c.angle = finite("angle", a)?;
    }
    if let Some(cf) = closed_form {
        c.controller.closed_form = cf;
    }
    let r = detached(py, || scenarios::singularities::fig_5_6(&c))?;
    let mut metrics = vec![
        (
            "direction",
            PyArray1::from_slice(py, r.direction.as_slice()).into_any(),
        ),
        (
            "joint_change",
            PyArray1::from_slice(py, &r.joint_change).into_any(),
        ),
    ];
    metrics.extend(fields!(
        py,
        r,
        [
            final_orientation_error,
            position_excursion,
            arm_joint_motion,
            peak_torque_ratio,
            peak_joint_rate,
            boundary_exit
        ]
    ));
    metrics.push(("non_finite", flag(py, r.non_finite)));
    let d = report_dict(py, &r, &metrics)?;
    add_pose_errors(&r, &d)?;
    Ok(d)
}

/// Dextrous dynamic coordination (§7.3, eq. 7.19–7.21) on the PUMA 560 on a 2-axis gantry
/// (`osc.models.puma560_gantry()`): the flange makes a step and a 2 Hz circle in the horizontal
/// plane, moved by (i) the gantry alone, the PUMA held at its mid-range posture
/// ("macro_alone"), (ii) whole-system operational-space control without the mid-range
/// potential ("whole_system"), (iii) with it (`osc.DextrousCoordination`, "dextrous"). The
/// mid-range is that of a working range of the PUMA (±π/2 on j1, ±0.6 rad about j2 = j3 = 0,
/// the limits on the wrist), because the mid-range of its joint limits is a singular posture.
///
/// Args:
///     step: the step of the flange (3, m; default (0.3, 0.2, 0)).
///     circle_radius: m (default 0.05); circle_frequency: Hz (default 2).
///     mid_range_gain: k_d (default 160 N·m/rad²); dissipation: k_vq (default 4 s⁻¹).
///     gradient: "unweighted" (default, eq. 7.20) or "mass_weighted" (eq. 5.18).
///     duration (default 5 s per run), dt, integrator, model: as for every scenario.
///
/// Returns a dict: strategies (dict name → dict with rise_time (s or None), step_final_error
/// (m), circle_peak_error, circle_rms_error (m, after two periods), mini_excursion (max |q_i −
/// q_mid,i| / half-width of the working range; ≥ 1 is outside it), final_mini_excursion,
/// limit_clearance (rad, smallest distance of a mini joint to its hard limit), macro_travel
/// (m)), mid_range (6), summary, csv, runs ("<strategy>_step", "<strategy>_circle": t, q, qd,
/// tau, x, position_error (N, 3), orientation_error (N, 3)).
#[pyfunction]
#[pyo3(signature = (*, step = None, circle_radius = None, circle_frequency = None, mid_range_gain = None, dissipation = None, gradient = None, duration = None, dt = None, integrator = None, model = None))]
#[allow(clippy::too_many_arguments)]
fn scenario_macro_mini_coordination<'py>(
    py: Python<'py>,
    step: Option<&Bound<'py, PyAny>>,
    circle_radius: Option<f64>,
    circle_frequency: Option<f64>,
    mid_range_gain: Option<f64>,
    dissipation: Option<f64>,
    gradient: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    model: Option<PyRef<'py, PyModel>>,
) -> PyResult<Bound<'py, PyDict>> {
    use osc_core::macro_mini::NullSpaceGradient;
    use osc_scenarios::macro_mini::MacroMiniConfig;
    let mut c = MacroMiniConfig::default();
    common_overrides(&mut c.setup, duration, dt, integrator, model)?;
    if let Some(s) = step {
        let v = crate::arrays::vector(s, "step", Some(3))?;
        crate::arrays::check_finite("step", &v)?;
        c.step = [v[0], v[1], v[2]];
    }
    if let Some(r) = circle_radius {
        c.circle_radius = positive("circle_radius", r)?;
    }
    if let Some(f) = circle_frequency {
        c.circle_frequency = positive("circle_frequency", f)?;
    }
    if let Some(k) = mid_range_gain {
        c.mid_range_gain = finite("mid_range_gain", k)?;
    }
    if let Some(k) = dissipation {
        c.dissipation = finite("dissipation", k)?;
    }
    if let Some(g) = gradient {
        c.gradient = match args::text(g, "gradient")?.as_ref() {
            "mass_weighted" => NullSpaceGradient::MassWeighted,
            "unweighted" => NullSpaceGradient::Unweighted,
            other => {
                return Err(osc_error(format!(
                    "`gradient` must be \"mass_weighted\" or \"unweighted\", got {other:?}"
                )));
            }
        };
    }
    let r = detached(py, || scenarios::macro_mini::run(&c))?;
    let strategies = PyDict::new(py);
    for m in &r.strategies {
        let d = PyDict::new(py);
        d.set_item("rise_time", m.rise_time)?;
        d.set_item("step_final_error", m.step_final_error)?;
        d.set_item("circle_peak_error", m.circle_peak_error)?;
        d.set_item("circle_rms_error", m.circle_rms_error)?;
        d.set_item("mini_excursion", m.mini_excursion)?;
        d.set_item("final_mini_excursion", m.final_mini_excursion)?;
        d.set_item("limit_clearance", m.limit_clearance)?;
        d.set_item("macro_travel", m.macro_travel)?;
        strategies.set_item(m.strategy.name(), d)?;
    }
    let metrics = vec![
        ("strategies", strategies.into_any()),
        (
            "mid_range",
            PyArray1::from_slice(py, &r.mid_range).into_any(),
        ),
    ];
    let d = report_dict(py, &r, &metrics)?;
    add_pose_errors(&r, &d)?;
    Ok(d)
}
