//! Force distribution among the grasps of a multi-arm rig in Python (osc-core
//! `multi_arm::{virtual_linkage, distribution}`): `osc.VirtualLinkage` (the grasp matrix G of
//! Williams & Khatib 1993 and its inverse) and `osc.minimum_norm_grasp_wrenches`.

use nalgebra::Vector3;
use numpy::PyUntypedArrayMethods;
use osc_core::multi_arm::{VirtualLinkage, minimum_norm_grasp_wrenches};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};

/// Registers `VirtualLinkage` and `minimum_norm_grasp_wrenches`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyVirtualLinkage>()?;
    m.add_function(wrap_pyfunction!(py_minimum_norm_grasp_wrenches, m)?)
}

/// Reads N points (an (N, 3) array, N = `expected` if given).
fn points_arg(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expected: Option<usize>,
) -> PyResult<Vec<Vector3<f64>>> {
    let m = arrays::matrix_any(obj, name, expected, Some(3))?;
    arrays::check_finite(name, m.as_slice())?;
    Ok((0..m.nrows())
        .map(|r| Vector3::new(m[(r, 0)], m[(r, 1)], m[(r, 2)]))
        .collect())
}

/// Reads N grasp wrenches given as (N, 6) or stacked (6N,), into `out` (6N, [f_i; n_i]).
fn wrenches_arg(
    obj: &Bound<'_, PyAny>,
    name: &str,
    grasps: usize,
    out: &mut [f64],
) -> PyResult<()> {
    let array = arrays::float_array(obj, name)?;
    if array.ndim() == 2 {
        let m = arrays::matrix(obj, name, grasps, 6)?;
        for r in 0..grasps {
            for c in 0..6 {
                out[6 * r + c] = m[(r, c)];
            }
        }
    } else {
        arrays::read_vector(obj, name, out)?;
    }
    arrays::check_finite(name, out)
}

/// The grasp matrix of the virtual linkage (Williams & Khatib 1993; §8.1 "internal forces")
/// for N = 2, 3 or 4 grasps. The grasp wrenches h = [h_1; …; h_N], h_i = [f_i; n_i] what arm i
/// exerts on the object (world axes, moment about the grasp point p_i), map to
///
///     G h = [F_R (6); t (K); m (6N − 6 − K)],   F_R = Σ [f_i; n_i + (p_i − x) × f_i],
///
/// the resultant at the operational point x, the K = N(N − 1)/2 member tensions
/// t = (BᵀB)⁻¹ Bᵀ f (member (i, j) in the order (0,1), (0,2), …, (1,2), …; positive = the
/// arms pull the object apart, negative = they squeeze it; for N = 2, t = ½ e·(f_2 − f_1)) and
/// the internal moments (N ≥ 3: the grasp moments n_i; N = 2: the bending moments
/// [u·n_1, w·n_1, u·n_2, w·n_2] and the twist ½ e·(n_2 − n_1) with e = e_12, (e, u, w)
/// right-handed). G is square and invertible for distinct points in general position.
///
/// `VirtualLinkage(grasps)`, then `update(points, x)` for the grasp points (N, 3) and x (3).
///
/// Raises:
///     OscError: `grasps` not 2, 3 or 4; in `update`, a wrong number of points, non-finite
///         values, coincident grasp points or a degenerate arrangement (collinear for N = 3,
///         coplanar for N = 4): a singular G.
#[pyclass(name = "VirtualLinkage", module = "osc")]
pub(crate) struct PyVirtualLinkage {
    linkage: VirtualLinkage,
    h: Vec<f64>,
    internal: Vec<f64>,
    updated: bool,
}

impl PyVirtualLinkage {
    fn ready(&self) -> PyResult<&VirtualLinkage> {
        if self.updated {
            Ok(&self.linkage)
        } else {
            Err(osc_error(
                "VirtualLinkage: call `update(points, x)` before using G",
            ))
        }
    }
}

#[pymethods]
impl PyVirtualLinkage {
    #[new]
    fn new(grasps: i64) -> PyResult<Self> {
        let n = usize::try_from(grasps)
            .map_err(|_| osc_error(format!("`grasps` must be 2, 3 or 4, got {grasps}")))?;
        let linkage = VirtualLinkage::new(n).py()?;
        Ok(Self {
            h: vec![0.0; 6 * n],
            internal: vec![0.0; linkage.internal_dim()],
            linkage,
            updated: false,
        })
    }

    /// Recomputes G and G⁻¹ for the grasp points `points` ((N, 3), world) and the operational
    /// point `x` (3).
    fn update(&mut self, points: &Bound<'_, PyAny>, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = points_arg(points, "points", Some(self.linkage.grasps()))?;
        let x = arrays::vector3(x, "x")?;
        arrays::check_finite("x", x.as_slice())?;
        self.updated = false;
        self.linkage.update(&p, &x).py()?;
        self.updated = true;
        Ok(())
    }

    /// Number of grasps N.
    #[getter]
    fn grasps(&self) -> usize {
        self.linkage.grasps()
    }

    /// The members (i, j), i < j, in the order of the tensions.
    #[getter]
    fn members(&self) -> Vec<(usize, usize)> {
        self.linkage.members().to_vec()
    }

    /// Number of tensions K = N(N − 1)/2.
    #[getter]
    fn tension_count(&self) -> usize {
        self.linkage.tension_count()
    }

    /// Number of internal quantities 6N − 6 (tensions, then internal moments).
    #[getter]
    fn internal_dim(&self) -> usize {
        self.linkage.internal_dim()
    }

    /// G (6N × 6N) of the last `update`.
    #[getter]
    fn grasp_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_dmatrix(py, "grasp_matrix", self.ready()?.grasp_matrix(), None)
    }

    /// G⁻¹ (6N × 6N) of the last `update`.
    #[getter]
    fn grasp_matrix_inverse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let inverse = self.ready()?.grasp_matrix_inverse().py()?;
        arrays::output_dmatrix(py, "grasp_matrix_inverse", &inverse, None)
    }

    /// [t; m] (6N − 6), rows 6.. of G h: the internal forces and moments of the grasp wrenches
    /// `grasp_wrenches` ((N, 6) or stacked (6N,)).
    fn internal_forces<'py>(
        &mut self,
        py: Python<'py>,
        grasp_wrenches: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.ready()?;
        wrenches_arg(
            grasp_wrenches,
            "grasp_wrenches",
            self.linkage.grasps(),
            &mut self.h,
        )?;
        self.linkage
            .internal_forces(&self.h, &mut self.internal)
            .py()?;
        arrays::output_vector(py, "internal_forces", &self.internal, None)
    }

    /// h = G⁻¹ [resultant; internal] as an (N, 6) array: the grasp wrenches that apply
    /// `resultant` (6, at x) and hold the internal forces and moments `internal` (6N − 6;
    /// default zero: the statically neutral share of the resultant).
    #[pyo3(signature = (resultant, internal = None))]
    fn grasp_wrenches<'py>(
        &mut self,
        py: Python<'py>,
        resultant: &Bound<'py, PyAny>,
        internal: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.ready()?;
        let r = arrays::vector6(resultant, "resultant")?;
        arrays::check_finite("resultant", r.as_slice())?;
        match internal.filter(|o| !o.is_none()) {
            Some(obj) => {
                arrays::read_vector(obj, "internal", &mut self.internal)?;
                arrays::check_finite("internal", &self.internal)?;
            }
            None => self.internal.fill(0.0),
        }
        self.linkage
            .grasp_wrenches(&r, &self.internal, &mut self.h)
            .py()?;
        let h = &self.h;
        arrays::output_matrix(py, "grasp_wrenches", h.len() / 6, 6, None, |r, c| {
            h[6 * r + c]
        })
    }

    fn __repr__(&self) -> String {
        format!("osc.VirtualLinkage(grasps={})", self.linkage.grasps())
    }
}

/// Minimum-norm grasp wrenches (§8.1, "minimum contact wrenches"): among the grasp wrenches h
/// (moments about the grasp points p_i) whose resultant at x is `wrench`, the one of least
/// |h|²,
///
///     h = Wᵀ (W Wᵀ)⁻¹ F,   W_i = [I 0; (p_i − x)^ I],
///
/// as an (N, 6) array. (|h|² mixes N² and (N·m)², so this depends on the unit of length; the
/// virtual linkage's G⁻¹ with zero internal forces is the unit-consistent alternative.)
///
/// Args:
///     points: the grasp points p_i ((N, 3), world).
///     x: the operational point (3).
///     wrench: the resultant [f; n] at x (6).
///
/// Raises:
///     OscError: wrong shapes, non-finite values, no grasp point.
#[pyfunction(name = "minimum_norm_grasp_wrenches")]
fn py_minimum_norm_grasp_wrenches<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    wrench: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = points_arg(points, "points", None)?;
    let x = arrays::vector3(x, "x")?;
    let w = arrays::vector6(wrench, "wrench")?;
    arrays::check_finite("x", x.as_slice())?;
    arrays::check_finite("wrench", w.as_slice())?;
    let mut h = vec![0.0; 6 * p.len()];
    minimum_norm_grasp_wrenches(&p, &x, &w, &mut h).py()?;
    arrays::output_matrix(
        py,
        "minimum_norm_grasp_wrenches",
        p.len(),
        6,
        None,
        |r, c| h[6 * r + c],
    )
}
