//! `osc.scenarios.multi_arm_*`: chapter 8's scenarios (`osc_scenarios::multi_arm`) on the
//! closed-chain simulator, run in Rust with the GIL released; each returns its metrics, the CSV
//! text and the recorded series of its runs.

use numpy::{PyArray1, PyArray2};
use osc_scenarios::multi_arm::{self, RigRun, SERVO_STEP};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::positive;
use crate::errors::{IntoSimResult, osc_error};

/// Registers `scenario_multi_arm_box_circle`, `…_plate_line` and `…_pandas_posture`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scenario_multi_arm_box_circle, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_multi_arm_plate_line, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_multi_arm_pandas_posture, m)?)?;
    Ok(())
}

/// Rows of equal length as an (N, k) array ((0, k) when empty).
fn rows_array<'py>(py: Python<'py>, rows: &[Vec<f64>], k: usize) -> PyResult<Bound<'py, PyAny>> {
    if rows.is_empty() {
        return Ok(PyArray2::<f64>::zeros(py, [0, k], false).into_any());
    }
    Ok(PyArray2::from_vec2(py, rows)
        .map_err(|e| osc_error(e.to_string()))?
        .into_any())
}

/// One run's series: t (N,), position and reference (N, 3), orientation_error (N,),
/// internal_commanded and internal_measured (N, 6N − 6), q (N, n).
fn run_dict<'py>(py: Python<'py>, run: &RigRun) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let points = |v: &[nalgebra::Vector3<f64>]| -> Vec<Vec<f64>> {
        v.iter().map(|p| p.as_slice().to_vec()).collect()
    };
    let k = run.internal_commanded.first().map_or(0, Vec::len);
    let n = run.q.first().map_or(0, Vec::len);
    d.set_item("t", PyArray1::from_slice(py, &run.t))?;
    d.set_item("position", rows_array(py, &points(&run.position), 3)?)?;
    d.set_item("reference", rows_array(py, &points(&run.reference), 3)?)?;
    d.set_item(
        "orientation_error",
        PyArray1::from_slice(py, &run.orientation_error),
    )?;
    d.set_item(
        "internal_commanded",
        rows_array(py, &run.internal_commanded, k)?,
    )?;
    d.set_item(
        "internal_measured",
        rows_array(py, &run.internal_measured, k)?,
    )?;
    d.set_item("q", rows_array(py, &run.q, n)?)?;
    d.set_item("max_closure_error", run.max_closure_error)?;
    Ok(d)
}

/// `metrics` plus `summary` (`name: metric value unit, …`, the one-line metric of every
/// scenario), `csv` (the runs' CSV with a leading `run` key column) and `runs` (key → series,
/// [`run_dict`], with the run's description as `label`).
fn report<'py>(
    py: Python<'py>,
    name: &str,
    metrics: &[(&str, f64, &str)],
    runs: &[(&str, &RigRun)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut summary = format!("{name}:");
    for (i, (k, v, unit)) in metrics.iter().enumerate() {
        d.set_item(*k, *v)?;
        let sep = if i == 0 { " " } else { ", " };
        summary.push_str(&format!("{sep}{} {v:.3e} {unit}", k.replace('_', " ")));
    }
    d.set_item("summary", summary)?;
    let mut csv = String::new();
    let series = PyDict::new(py);
    for (key, run) in runs {
        let text = run.to_csv();
        let mut lines = text.lines();
        if csv.is_empty() {
            csv.push_str("run,");
            csv.push_str(lines.next().unwrap_or_default());
            csv.push('\n');
        } else {
            lines.next();
        }
        for line in lines {
            csv.push_str(key);
            csv.push(',');
            csv.push_str(line);
            csv.push('\n');
        }
        let d = run_dict(py, run)?;
        d.set_item("label", run.label.as_str())?;
        series.set_item(*key, d)?;
    }
    d.set_item("csv", csv)?;
    d.set_item("runs", series)?;
    Ok(d)
}

/// The servo period: `dt` if given (> 0), else 1 ms.
fn servo_step(dt: Option<f64>) -> PyResult<f64> {
    dt.map_or(Ok(SERVO_STEP), |h| positive("dt", h))
}

/// Scenario (a) of chapter 8: two PUMA 560s (bundled rig `two_puma560_box`) carry the 2 kg
/// box around a 0.15 m circle in 3 s under `MultiArmTracking` (virtual linkage, perfect
/// estimates), the tension 5 N then 15 N from 1.5 s; and the same with the tension held at
/// 5 N. osc-sim's `RigSimulator` (RK4, projection) at the servo period.
///
/// Args:
///     dt: the servo period = simulator step (s, default 1e-3).
///     per_stage: evaluate the control law at every RK4 stage (continuous-time control)
///         instead of holding the torques over the period (default False).
///
/// Returns a dict: summary, circle_error (max |x − x_d| after 1 s, m), tension_error (max
/// |t_measured − t_commanded|, N, measured from the simulator's grasp wrenches), path_change
/// (max distance between the two runs' object paths, m), closure_error (m), csv, runs
/// ("tension_step", "constant_tension": t, position, reference, orientation_error,
/// internal_commanded, internal_measured, q, max_closure_error, label).
#[pyfunction]
#[pyo3(signature = (*, dt = None, per_stage = false))]
fn scenario_multi_arm_box_circle<'py>(
    py: Python<'py>,
    dt: Option<f64>,
    per_stage: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let step = servo_step(dt)?;
    let a = py
        .detach(|| multi_arm::box_circle_with_step(step, per_stage))
        .sim()?;
    let run = &a.with_tension_step;
    report(
        py,
        "multi_arm_box_circle",
        &[
            ("circle_error", run.max_position_error_after(1.0), "m"),
            ("tension_error", run.max_internal_force_error(), "N"),
            (
                "path_change",
                run.max_path_difference(&a.with_constant_tension),
                "m",
            ),
            ("closure_error", run.max_closure_error, "m"),
        ],
        &[
            ("tension_step", run),
            ("constant_tension", &a.with_constant_tension),
        ],
    )
}

/// Scenario (b) of chapter 8: three PUMA 560s (`three_puma560_plate`) move the plate 0.1 m
/// along x and turn it 0.2 rad in 2 s, internal forces 0, then 5 N on the three members from
/// 1 s (RigSimulator, RK4, 1 ms).
///
/// Returns a dict: summary, position_error (max |x − x_d|, m), orientation_error (max |δΦ|,
/// rad),
/// internal_force_error (N), closure_error (m), csv, runs ("plate", as for
/// `multi_arm_box_circle`).
#[pyfunction]
fn scenario_multi_arm_plate_line(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let run = py.detach(multi_arm::plate_line).sim()?;
    let orientation = run.orientation_error.iter().copied().fold(0.0, f64::max);
    report(
        py,
        "multi_arm_plate_line",
        &[
            ("position_error", run.max_position_error_after(0.0), "m"),
            ("orientation_error", orientation, "rad"),
            ("internal_force_error", run.max_internal_force_error(), "N"),
            ("closure_error", run.max_closure_error, "m"),
        ],
        &[("plate", &run)],
    )
}

/// Scenario (c) of chapter 8: two Pandas (`two_panda_box`) lift the box 0.1 m in 2 s while
/// joint 1 of each arm's null-space posture swings ±0.3 rad at 1 Hz, and the same lift with
/// fixed postures: by Theorem 4 the object must not notice.
///
/// Args:
///     dt: the servo period = simulator step (s, default 1e-3).
///     per_stage: the control law at every RK4 stage in both runs (default False: torques
///         held over the period, which leaves a first-order effect of the posture motion).
///
/// Returns a dict: summary, joint_swing (max |q_1(t) − q_1(0)| of arm 1, rad), path_change (max
/// distance between the two object paths, m), closure_error (m), csv, runs
/// ("postures_swinging", "postures_fixed").
#[pyfunction]
#[pyo3(signature = (*, dt = None, per_stage = false))]
fn scenario_multi_arm_pandas_posture<'py>(
    py: Python<'py>,
    dt: Option<f64>,
    per_stage: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let step = servo_step(dt)?;
    let c = py
        .detach(|| multi_arm::pandas_posture_with(step, per_stage))
        .sim()?;
    let moving = &c.moving_postures;
    report(
        py,
        "multi_arm_pandas_posture",
        &[
            ("joint_swing", moving.joint_excursion(0), "rad"),
            (
                "path_change",
                moving.max_path_difference(&c.fixed_postures),
                "m",
            ),
            (
                "closure_error",
                moving
                    .max_closure_error
                    .max(c.fixed_postures.max_closure_error),
                "m",
            ),
        ],
        &[
            ("postures_swinging", moving),
            ("postures_fixed", &c.fixed_postures),
        ],
    )
}
