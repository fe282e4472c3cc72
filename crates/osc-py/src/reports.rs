//! What a simulation reports to Python: the sensor readings of a tick (`measure()`, and the
//! argument of a Python controller in `run`), the contact state, and the recorded series of a
//! run or a scenario.

use numpy::{PyArray1, PyArray2};
use osc_core::controller::ControlInput;
use osc_core::spatial::SpatialForce;
use osc_sim::Recorder;
use osc_sim::contact::ContactState;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::osc_error;

/// A wrench as a (6,) array, moment first: [n; f] (`SpatialForce::to_vector`).
fn wrench_array<'py>(py: Python<'py>, w: &SpatialForce) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, w.to_vector().as_slice())
}

/// The contact state as a dict (see `PySimulator::contact`).
pub(crate) fn contact_dict<'py>(py: Python<'py>, c: &ContactState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("active", c.active)?;
    d.set_item("penetration", c.penetration)?;
    d.set_item("point", PyArray1::from_slice(py, c.point.as_slice()))?;
    d.set_item("velocity", PyArray1::from_slice(py, c.velocity.as_slice()))?;
    d.set_item("normal_force", c.normal_force)?;
    d.set_item("force", PyArray1::from_slice(py, c.force.as_slice()))?;
    Ok(d)
}

/// The dict of `Simulator.measure()` for the readings of one tick, a controller's input (t, q,
/// qd and, with a sensor, wrench, wrench_base, wrench_rate — zeros when the sensor reports no
/// rate); also what a Python controller in `Simulator.run` gets.
pub(crate) fn readings_dict<'py>(
    py: Python<'py>,
    r: &ControlInput<'_>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", r.time)?;
    d.set_item("q", PyArray1::from_slice(py, r.q))?;
    d.set_item("qd", PyArray1::from_slice(py, r.qd))?;
    if let Some(ft) = r.wrench() {
        d.set_item("wrench", wrench_array(py, &ft.wrench))?;
        d.set_item("wrench_base", wrench_array(py, &ft.wrench_base))?;
        d.set_item(
            "wrench_rate",
            wrench_array(py, &ft.wrench_rate.unwrap_or_default()),
        )?;
    }
    Ok(d)
}

/// The series of a recorder as a dict of numpy arrays: `t` (N,), `q`, `qd`, `tau` (N, n), `x`
/// (N, 3) when a frame is recorded, `contact_force` (N, 3) when recorded, and every other
/// column (task errors) as a 1-D array under its own name.
pub(crate) fn recorder_dict<'py>(py: Python<'py>, rec: &Recorder) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let columns = rec.columns();
    let rows = rec.len();
    let column = |name: &str| rec.column(name).unwrap_or_default();
    let group = |names: &[String]| -> Vec<Vec<f64>> {
        (0..rows)
            .map(|i| {
                let row = rec.row(i).unwrap_or(&[]);
                names
                    .iter()
                    .map(|n| {
                        rec.column_index(n)
                            .and_then(|c| row.get(c).copied())
                            .unwrap_or(f64::NAN)
                    })
                    .collect()
            })
            .collect()
    };
    let numbered = |prefix: &str| -> Vec<String> {
        columns
            .iter()
            .filter(|c| {
                c.strip_prefix(prefix).is_some_and(|rest| {
                    !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit())
                })
            })
            .cloned()
            .collect()
    };
    let matrix = |names: &[String]| -> PyResult<Bound<'py, PyAny>> {
        let rows = group(names);
        if rows.is_empty() {
            return Ok(PyArray2::<f64>::zeros(py, [0, names.len()], false).into_any());
        }
        Ok(PyArray2::from_vec2(py, &rows)
            .map_err(|e| osc_error(e.to_string()))?
            .into_any())
    };
    d.set_item("t", PyArray1::from_vec(py, column("t")))?;
    let mut used: Vec<String> = vec!["t".into()];
    for prefix in ["q", "qd", "tau"] {
        let names = numbered(prefix);
        d.set_item(prefix, matrix(&names)?)?;
        used.extend(names);
    }
    let triples = [
        ("x", ["x", "y", "z"]),
        ("contact_force", ["fc_x", "fc_y", "fc_z"]),
    ];
    for (key, names) in triples {
        if names.iter().all(|n| columns.iter().any(|c| c == n)) {
            let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
            d.set_item(key, matrix(&names)?)?;
            used.extend(names);
        }
    }
    for c in columns {
        if !used.contains(c) {
            d.set_item(c.as_str(), PyArray1::from_vec(py, column(c)))?;
        }
    }
    Ok(d)
}
