//! Chapter 6 of the notes, inertial properties (osc-core `inertial`): methods of `osc.Model`
//! for the effective mass and inertia at an operational point (eq. 6.3–6.5), the blocks of
//! Λ0⁻¹ (eq. 6.1, 6.2, 6.7) and their extremes, the sphere map of m_u, and the ellipsoid and
//! belted ellipsoid (eq. 6.8) as (rows, cols, 3) vertex grids for plotting.
//!
//! Every method computes Λ0⁻¹(q) of the point from the LᵀDL factor of A(q)
//! (`mass_matrix`, `ltdl_factor`, `InertialProperties::update`), without forming A⁻¹.

use nalgebra::{Matrix3, Vector3};
use osc_core::dynamics::{ltdl_factor, mass_matrix};
use osc_core::inertial::{
    DirectionGrid, EllipsoidKind, InertialBlock, InertialProperties, PrincipalAxes,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;
use crate::errors::{IntoPyResult, osc_error};
use crate::model::{PyModel, Workspace};

/// Default grid of the sphere map and the ellipsoids: 10° steps in latitude and longitude.
const DEFAULT_RESOLUTION: (usize, usize) = (19, 37);

impl PyModel {
    /// Λ0⁻¹(q) of the point `point` (frame coordinates; the origin without it) of `frame`, in
    /// a fresh [`InertialProperties`] updated from q in `ws`.
    fn inertial_at(
        &self,
        ws: &mut Workspace,
        q: &Bound<'_, PyAny>,
        frame: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<InertialProperties> {
        let id = ws.frame_id(&self.model, frame)?;
        let mut props = InertialProperties::new(&self.model, id).py()?;
        if let Some(point) = point {
            props = props.with_point(arrays::vector3(point, "point")?).py()?;
        }
        ws.read_q(q)?;
        // The LᵀDL route (CRBA, factor, J0, half solve): on the Panda cheaper than the O(n)
        // recursion (criterion group `inertial`).
        mass_matrix(&self.model, &mut ws.data, &ws.q).py()?;
        ltdl_factor(&self.model, &mut ws.data).py()?;
        props.update(&self.model, &ws.data).py()?;
        Ok(props)
    }
}

/// `"linear"` (Λ_v⁻¹, effective masses) or `"angular"` (Λ_ω⁻¹, effective inertias).
fn block_arg(kind: Option<&Bound<'_, PyAny>>) -> PyResult<InertialBlock> {
    let Some(kind) = kind else {
        return Ok(InertialBlock::Linear);
    };
    match crate::args::text(kind, "kind")?.as_ref() {
        "linear" => Ok(InertialBlock::Linear),
        "angular" => Ok(InertialBlock::Angular),
        other => Err(osc_error(format!(
            "`kind` must be \"linear\" or \"angular\", got {other:?}"
        ))),
    }
}

/// The direction grid of a `resolution=` argument: an int r (r latitudes, 2r − 1 longitudes,
/// equal steps) or a pair (rows, cols).
fn grid_arg(resolution: Option<&Bound<'_, PyAny>>) -> PyResult<DirectionGrid> {
    let (rows, cols) = match resolution {
        None => DEFAULT_RESOLUTION,
        Some(r) => {
            if r.is_instance_of::<pyo3::types::PyBool>() {
                return Err(resolution_error(r));
            }
            if let Ok(rows) = r.extract::<usize>() {
                (rows, rows.saturating_mul(2).saturating_sub(1))
            } else if let Ok(pair) = r.extract::<(usize, usize)>() {
                pair
            } else {
                return Err(resolution_error(r));
            }
        }
    };
    DirectionGrid::new(rows, cols).py()
}

fn resolution_error(r: &Bound<'_, PyAny>) -> PyErr {
    osc_error(format!(
        "`resolution` must be an int (rows) or a pair (rows, cols) of ints ≥ (2, 3), got {}",
        r.repr().map(|s| s.to_string()).unwrap_or_default()
    ))
}

/// A `scale=` argument (> 0, finite; default 1).
fn scale_arg(scale: Option<&Bound<'_, PyAny>>) -> PyResult<f64> {
    crate::args::real(scale, "scale", 1.0)
}

/// The principal axes as a dict.
fn axes_dict<'py>(py: Python<'py>, axes: &PrincipalAxes) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let (lo, lo_dir) = axes.minimum();
    let (hi, hi_dir) = axes.maximum();
    d.set_item("minimum", lo)?;
    d.set_item(
        "minimum_direction",
        arrays::output_vector(py, "minimum_direction", lo_dir.as_slice(), None)?,
    )?;
    d.set_item("maximum", hi)?;
    d.set_item(
        "maximum_direction",
        arrays::output_vector(py, "maximum_direction", hi_dir.as_slice(), None)?,
    )?;
    d.set_item(
        "values",
        arrays::output_vector(py, "values", axes.values.as_slice(), None)?,
    )?;
    d.set_item(
        "directions",
        arrays::output_matrix3(py, "directions", &axes.directions)?,
    )?;
    Ok(d)
}

/// Vertices as a (rows, cols, 3) array.
fn mesh_output<'py>(
    py: Python<'py>,
    name: &str,
    grid: &DirectionGrid,
    vertices: &[Vector3<f64>],
) -> PyResult<Bound<'py, PyAny>> {
    arrays::output(py, name, &[grid.rows(), grid.cols(), 3], None, |s| {
        for (k, v) in vertices.iter().enumerate() {
            s[3 * k..3 * k + 3].copy_from_slice(v.as_slice());
        }
    })
}

#[pymethods]
impl PyModel {
    /// The effective mass m_u = 1/(uᵀ Λ_v⁻¹ u) (eq. 6.3, kg) perceived at the origin of
    /// `frame` (or at `point`, frame coordinates) along the direction `u` (base frame,
    /// normalised): from rest and without gravity, a unit force along u accelerates the point
    /// along u by 1/m_u. Λ_v⁻¹ = J_v A⁻¹ J_vᵀ (eq. 6.1).
    ///
    /// Args:
    ///     q: joint positions (n).
    ///     frame: frame name (or index); not one fixed to the base.
    ///     u: direction (3, non-zero).
    ///     point: optional point (3) in frame coordinates.
    ///
    /// Raises:
    ///     OscError: bad input, or uᵀ Λ_v⁻¹ u = 0 to working precision (the point cannot
    ///         accelerate along u at this configuration).
    #[pyo3(signature = (q, frame, u, *, point = None))]
    fn effective_mass(
        &self,
        q: &Bound<'_, PyAny>,
        frame: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let u = arrays::vector3(u, "u")?;
        let mut ws = self.workspace();
        let props = self.inertial_at(&mut ws, q, frame, point)?;
        props.effective_mass(&u).py()
    }

    /// The effective inertia I_u = 1/(uᵀ Λ_ω⁻¹ u) (eq. 6.4, kg m²) of `frame` about the
    /// direction `u` (base frame, normalised): from rest and without gravity, a unit moment
    /// about u gives the angular acceleration 1/I_u about u. Λ_ω⁻¹ = J_ω A⁻¹ J_ωᵀ (eq. 6.2) is
    /// the same for every point of the frame.
    #[pyo3(signature = (q, frame, u))]
    fn effective_inertia(
        &self,
        q: &Bound<'_, PyAny>,
        frame: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let u = arrays::vector3(u, "u")?;
        let mut ws = self.workspace();
        let props = self.inertial_at(&mut ws, q, frame, None)?;
        props.effective_inertia(&u).py()
    }

    /// σ_w = 1/(wᵀ Λ0⁻¹ w) (eq. 6.5): the effective inertial property along the 6-vector `w`
    /// ([v; ω] order, normalised; it mixes units, as the notes say).
    #[pyo3(signature = (q, frame, w, *, point = None))]
    fn effective_inertial_property(
        &self,
        q: &Bound<'_, PyAny>,
        frame: &Bound<'_, PyAny>,
        w: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        let w = arrays::vector6(w, "w")?;
        let mut ws = self.workspace();
        let props = self.inertial_at(&mut ws, q, frame, point)?;
        props.effective_inertial_property(&w).py()
    }

    /// The inertial properties of chapter 6 at the origin of `frame` (or at `point`, frame
    /// coordinates), all in the base frame.
    ///
    /// Returns:
    ///     dict: ``inertia_inverse`` Λ0⁻¹ = J0 A⁻¹ J0ᵀ (6 × 6, [v; ω]);
    ///     ``linear_inertia_inverse`` Λ_v⁻¹ (eq. 6.1); ``angular_inertia_inverse`` Λ_ω⁻¹
    ///     (eq. 6.2); ``coupling`` Λ̄_vω = J_v A⁻¹ J_ωᵀ (eq. 6.7); ``linear_inertia`` Λ_v =
    ///     (Λ_v⁻¹)⁻¹ (the position task's inertia — not the linear block of Λ0);
    ///     ``angular_inertia`` Λ_ω; ``mass_extremes`` and ``inertia_extremes`` (dicts:
    ///     ``minimum``, ``minimum_direction``, ``maximum``, ``maximum_direction``, and
    ///     ``values`` / ``directions``, the effective values along the three principal
    ///     directions (columns), increasing); ``point`` (3, the point in the base frame).
    ///
    /// Raises:
    ///     OscError: bad input, or a block that is singular at q (J_v or J_ω loses rank:
    ///         Λ_v, Λ_ω and the maximum are unbounded).
    #[pyo3(signature = (q, frame, *, point = None))]
    fn inertial_properties<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut ws = self.workspace();
        let props = self.inertial_at(&mut ws, q, frame, point)?;
        let d = PyDict::new(py);
        let l = props.inertia_inverse();
        d.set_item(
            "inertia_inverse",
            arrays::output_matrix(py, "inertia_inverse", 6, 6, None, |r, c| l[(r, c)])?,
        )?;
        let m3 = |name: &str, m: &Matrix3<f64>| arrays::output_matrix3(py, name, m);
        d.set_item(
            "linear_inertia_inverse",
            m3("linear_inertia_inverse", &props.linear_inertia_inverse())?,
        )?;
        d.set_item(
            "angular_inertia_inverse",
            m3("angular_inertia_inverse", &props.angular_inertia_inverse())?,
        )?;
        d.set_item("coupling", m3("coupling", &props.coupling())?)?;
        d.set_item(
            "linear_inertia",
            m3("linear_inertia", &props.linear_inertia().py()?)?,
        )?;
        d.set_item(
            "angular_inertia",
            m3("angular_inertia", &props.angular_inertia().py()?)?,
        )?;
        d.set_item(
            "mass_extremes",
            axes_dict(py, &props.principal_axes(InertialBlock::Linear).py()?)?,
        )?;
        d.set_item(
            "inertia_extremes",
            axes_dict(py, &props.principal_axes(InertialBlock::Angular).py()?)?,
        )?;
        d.set_item(
            "point",
            arrays::output_vector(py, "point", props.point().as_slice(), None)?,
        )?;
        Ok(d)
    }

    /// The map of the effective mass (``kind="linear"``) or inertia (``"angular"``) over a
    /// latitude/longitude grid of unit directions u_ij = (sin θ_i cos φ_j, sin θ_i sin φ_j,
    /// cos θ_i), θ_i = π i/(rows − 1), φ_j = 2π j/(cols − 1) (base frame; the last column
    /// repeats the first).
    ///
    /// Args:
    ///     resolution: rows (then 2·rows − 1 columns) or (rows, cols); default (19, 37).
    ///
    /// Returns:
    ///     (directions, values): (rows, cols, 3) and (rows, cols).
    #[pyo3(signature = (q, frame, *, kind = None, resolution = None, point = None))]
    fn inertial_map<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        kind: Option<&Bound<'py, PyAny>>,
        resolution: Option<&Bound<'py, PyAny>>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let block = block_arg(kind)?;
        let grid = grid_arg(resolution)?;
        let mut ws = self.workspace();
        let props = self.inertial_at(&mut ws, q, frame, point)?;
        let mut values = vec![0.0; grid.len()];
        props.sphere_map(block, &grid, &mut values).py()?;
        let directions = mesh_output(py, "directions", &grid, grid.directions())?;
        let values = arrays::output(py, "values", &[grid.rows(), grid.cols()], None, |s| {
            s.copy_from_slice(&values)
        })?;
        Ok((directions, values))
    }

    /// The ellipsoid vᵀ Λ⁻¹ v = 1 (Fig. 6.2) of Λ_v⁻¹ (``kind="linear"``) or Λ_ω⁻¹
    /// (``"angular"``) as a (rows, cols, 3) latitude/longitude vertex grid in world (base)
    /// coordinates, centred at the point: vertex = point + scale · √m_u · u over the grid of
    /// ``inertial_map``. Its radius along u is √m_u (√I_u).
    ///
    /// Args:
    ///     q: joint positions (n).
    ///     frame: frame name (or index).
    ///     kind: "linear" (default) or "angular".
    ///     resolution: rows or (rows, cols); default (19, 37).
    ///     scale: length per unit of radius (> 0; default 1).
    ///     point: optional point (3) in frame coordinates.
    #[pyo3(signature = (q, frame, *, kind = None, resolution = None, scale = None, point = None))]
    #[allow(clippy::too_many_arguments)]
    fn inertia_ellipsoid<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        kind: Option<&Bound<'py, PyAny>>,
        resolution: Option<&Bound<'py, PyAny>>,
        scale: Option<&Bound<'py, PyAny>>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.surface(
            py,
            "inertia_ellipsoid",
            EllipsoidKind::Ellipsoid,
            (q, frame, kind, resolution, scale, point),
        )
    }

    /// The belted ellipsoid wᵀ Λ⁻¹ w / √(wᵀ w) = 1 (eq. 6.8, Fig. 6.3–6.4): each ellipsoid
    /// point v moved to w = ‖v‖ v, so that its radius along u is the effective mass m_u (or
    /// inertia I_u) itself. Same arguments and layout as ``inertia_ellipsoid``: vertex =
    /// point + scale · m_u · u.
    #[pyo3(signature = (q, frame, *, kind = None, resolution = None, scale = None, point = None))]
    #[allow(clippy::too_many_arguments)]
    fn belted_ellipsoid<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        kind: Option<&Bound<'py, PyAny>>,
        resolution: Option<&Bound<'py, PyAny>>,
        scale: Option<&Bound<'py, PyAny>>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.surface(
            py,
            "belted_ellipsoid",
            EllipsoidKind::Belted,
            (q, frame, kind, resolution, scale, point),
        )
    }
}

/// The arguments of the two surface methods.
type SurfaceArgs<'a, 'py> = (
    &'a Bound<'py, PyAny>,
    &'a Bound<'py, PyAny>,
    Option<&'a Bound<'py, PyAny>>,
    Option<&'a Bound<'py, PyAny>>,
    Option<&'a Bound<'py, PyAny>>,
    Option<&'a Bound<'py, PyAny>>,
);

impl PyModel {
    fn surface<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        kind: EllipsoidKind,
        (q, frame, block, resolution, scale, point): SurfaceArgs<'_, 'py>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let block = block_arg(block)?;
        let grid = grid_arg(resolution)?;
        let scale = scale_arg(scale)?;
        let mut ws = self.workspace();
        let props = self.inertial_at(&mut ws, q, frame, point)?;
        let mut vertices = vec![Vector3::zeros(); grid.len()];
        props
            .ellipsoid(block, kind, &grid, scale, &mut vertices)
            .py()?;
        mesh_output(py, name, &grid, &vertices)
    }
}
