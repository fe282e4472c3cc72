//! [`InertialProperties`]: Λ0⁻¹ of one operational point and everything chapter 6 reads off it.

use nalgebra::{Matrix3, Matrix6, Matrix6xX, Vector3, Vector6};

use super::effective::{
    effective_inertia_from_inverse, effective_inertial_property_from_inverse,
    effective_mass_from_inverse,
};
use super::{
    DirectionGrid, EllipsoidKind, PrincipalAxes, ellipsoid_surface, principal_axes_from_inverse,
    sphere_map,
};
use crate::error::check_finite;
use crate::kinematics::jacobian::fill_point_jacobian;
use crate::operational::recursive_inverse_inertia::recursive_inverse_inertia_at_point;
use crate::{Data, FrameId, Model, OscError, Result};

/// The linear or the angular 3 × 3 block of Λ0⁻¹ (eq. 6.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertialBlock {
    /// Λ_v⁻¹ = J_v A⁻¹ J_vᵀ (eq. 6.1): effective masses (kg).
    Linear,
    /// Λ_ω⁻¹ = J_ω A⁻¹ J_ωᵀ (eq. 6.2): effective inertias (kg m²).
    Angular,
}

/// The inertial properties of chapter 6 at one operational point: a frame of the model and an
/// optional point fixed in it (default its origin).
///
/// Built once with [`InertialProperties::new`]; each update computes Λ0⁻¹ = J0 A⁻¹ J0ᵀ (6 × 6,
/// [v; ω] in the base frame, at the point) without forming A⁻¹ and without allocating:
///
/// * [`Self::update`] from the LᵀDL factor A = LᵀDL in `data` (Y = L⁻ᵀ J0ᵀ, Λ0⁻¹ = Yᵀ D⁻¹ Y, the
///   half solve of [`crate::operational::TaskDynamics`]), after
///   [`crate::dynamics::update_joint_space_model`] — or, cheaper, after
///   [`crate::dynamics::mass_matrix`] and [`crate::dynamics::ltdl_factor`] at q, which is all it
///   reads (with the body poses they leave);
/// * [`Self::update_from_configuration`] from q alone, by the O(n) recursion of
///   [`crate::operational::recursive_inverse_inertia()`] (no A; only `data`'s private scratch is
///   written, the kinematic state and the joint-space model are left alone).
///
/// The queries then read the stored Λ0⁻¹: the blocks (eq. 6.1, 6.2, 6.7), Λ_v, Λ_ω, Λ0, the
/// effective mass and inertia (eq. 6.3, 6.4), σ_w (eq. 6.5), the principal axes, the sphere
/// map and the ellipsoid surfaces. Directions are in the base frame.
#[derive(Debug, Clone)]
pub struct InertialProperties {
    frame: FrameId,
    body: usize,
    /// The point in the frame's coordinates, and in the body's.
    offset: Vector3<f64>,
    point_in_body: Vector3<f64>,
    placement: crate::spatial::Transform,
    n: usize,
    jacobian: Matrix6xX<f64>,
    rows: Vec<Vector6<f64>>,
    inertia_inverse: Matrix6<f64>,
    point: Vector3<f64>,
}

impl InertialProperties {
    /// The workspace of the origin of `frame` on `model`. Errors: an unknown frame
    /// ([`OscError::IndexOutOfRange`]), or a frame fixed to the base
    /// ([`OscError::InvalidArgument`]: nothing moves it, its effective mass is unbounded).
    pub fn new(model: &Model, frame: FrameId) -> Result<Self> {
        let f = model.frame(frame)?;
        let Some(body) = f.body else {
            return Err(OscError::InvalidArgument {
                argument: "frame",
                reason: format!(
                    "`{}` is fixed to the base: no joint moves it (unbounded effective mass)",
                    f.name
                ),
            });
        };
        let n = model.dof();
        Ok(Self {
            frame,
            body,
            offset: Vector3::zeros(),
            point_in_body: f.placement.translation,
            placement: f.placement,
            n,
            jacobian: Matrix6xX::zeros(n),
            rows: vec![Vector6::zeros(); n],
            inertia_inverse: Matrix6::zeros(),
            point: Vector3::zeros(),
        })
    }

    /// The same for the point with coordinates `point` in the frame (a tool point, a contact
    /// point). Error: a non-finite `point`.
    pub fn with_point(mut self, point: Vector3<f64>) -> Result<Self> {
        check_finite("point", point.as_slice())?;
        self.offset = point;
        self.point_in_body = self.placement.transform_point(&point);
        Ok(self)
    }

    /// The frame.
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// The point's coordinates in the frame.
    pub fn offset(&self) -> Vector3<f64> {
        self.offset
    }

    /// The point's position in the base frame at the last update (the centre of the
    /// ellipsoids).
    pub fn point(&self) -> Vector3<f64> {
        self.point
    }

    /// Λ0⁻¹ = J0 A⁻¹ J0ᵀ from the LᵀDL factor `data.joint_space.ltdl` and the body poses
    /// `data.body_poses` (see the type's docs for what must have run). Reads `data` only.
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<()> {
        self.check(model, data)?;
        let p = data.body_poses[self.body].transform_point(&self.point_in_body);
        fill_point_jacobian(
            model,
            &data.body_poses,
            Some(self.body),
            &p,
            self.jacobian.as_mut_slice(),
        );
        for (k, row) in self.rows.iter_mut().enumerate() {
            row.copy_from(&self.jacobian.column(k));
        }
        self.inertia_inverse = data
            .joint_space
            .ltdl
            .inverse_inertia_rows(model, &mut self.rows);
        self.point = p;
        Ok(())
    }

    /// Λ0⁻¹(q) by the O(n) articulated-body recursion, without A (see the type's docs). Errors:
    /// bad `q`, a foreign `data`, [`OscError::SingularMatrix`] when a joint moves no inertia.
    pub fn update_from_configuration(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
    ) -> Result<()> {
        self.check(model, data)?;
        let (inverse, p) =
            recursive_inverse_inertia_at_point(model, data, q, self.body, &self.point_in_body)?;
        // Symmetric by construction up to round-off; make it exactly so.
        self.inertia_inverse = (inverse + inverse.transpose()) * 0.5;
        self.point = p;
        Ok(())
    }

    fn check(&self, model: &Model, data: &Data) -> Result<()> {
        model.check_data(data)?;
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        Ok(())
    }

    /// Λ0⁻¹ = J0 A⁻¹ J0ᵀ (6 × 6, [v; ω]; eq. 6.7).
    pub fn inertia_inverse(&self) -> &Matrix6<f64> {
        &self.inertia_inverse
    }

    /// Λ_v⁻¹ = J_v A⁻¹ J_vᵀ (eq. 6.1).
    pub fn linear_inertia_inverse(&self) -> Matrix3<f64> {
        self.inertia_inverse.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// Λ_ω⁻¹ = J_ω A⁻¹ J_ωᵀ (eq. 6.2).
    pub fn angular_inertia_inverse(&self) -> Matrix3<f64> {
        self.inertia_inverse.fixed_view::<3, 3>(3, 3).into_owned()
    }

    /// Λ̄_vω = J_v A⁻¹ J_ωᵀ, the coupling block of Λ0⁻¹ (eq. 6.7).
    pub fn coupling(&self) -> Matrix3<f64> {
        self.inertia_inverse.fixed_view::<3, 3>(0, 3).into_owned()
    }

    /// Λ_v⁻¹ or Λ_ω⁻¹.
    pub fn block_inverse(&self, block: InertialBlock) -> Matrix3<f64> {
        match block {
            InertialBlock::Linear => self.linear_inertia_inverse(),
            InertialBlock::Angular => self.angular_inertia_inverse(),
        }
    }

    /// Λ_v = (Λ_v⁻¹)⁻¹, the inertia of the position task (not the linear block of Λ0; module
    /// docs). [`OscError::SingularMatrix`] where J_v loses rank.
    pub fn linear_inertia(&self) -> Result<Matrix3<f64>> {
        self.block_inertia(InertialBlock::Linear)
    }

    /// Λ_ω = (Λ_ω⁻¹)⁻¹, the inertia of the orientation task.
    pub fn angular_inertia(&self) -> Result<Matrix3<f64>> {
        self.block_inertia(InertialBlock::Angular)
    }

    /// Λ_v or Λ_ω, by Cholesky (fixed size, no allocation).
    pub fn block_inertia(&self, block: InertialBlock) -> Result<Matrix3<f64>> {
        self.block_inverse(block)
            .cholesky()
            .filter(|c| positive_pivots(c.l_dirty().diagonal().as_slice()))
            .map(|c| c.inverse())
            .ok_or(OscError::SingularMatrix {
                what: match block {
                    InertialBlock::Linear => "Λ_v⁻¹ (J_v loses rank)",
                    InertialBlock::Angular => "Λ_ω⁻¹ (J_ω loses rank)",
                },
            })
    }

    /// Λ0 = (Λ0⁻¹)⁻¹ (6 × 6, by Cholesky). [`OscError::SingularMatrix`] at a singular
    /// configuration of J0 (Λ0⁻¹ always exists, Λ0 does not).
    pub fn inertia(&self) -> Result<Matrix6<f64>> {
        self.inertia_inverse
            .cholesky()
            .filter(|c| positive_pivots(c.l_dirty().diagonal().as_slice()))
            .map(|c| c.inverse())
            .ok_or(OscError::SingularMatrix {
                what: "Λ0⁻¹ (J0 loses rank)",
            })
    }

    /// The effective mass m_u(Λ_v) = 1/(uᵀ Λ_v⁻¹ u) along `u` (eq. 6.3; `u` normalised); see
    /// [`effective_mass_from_inverse`] for the errors.
    pub fn effective_mass(&self, u: &Vector3<f64>) -> Result<f64> {
        effective_mass_from_inverse(&self.linear_inertia_inverse(), u)
    }

    /// The effective inertia I_u(Λ_ω) = 1/(uᵀ Λ_ω⁻¹ u) about `u` (eq. 6.4).
    pub fn effective_inertia(&self, u: &Vector3<f64>) -> Result<f64> {
        effective_inertia_from_inverse(&self.angular_inertia_inverse(), u)
    }

    /// σ_w(Λ0) = 1/(wᵀ Λ0⁻¹ w) along the 6-vector `w` ([v; ω], normalised; eq. 6.5).
    pub fn effective_inertial_property(&self, w: &Vector6<f64>) -> Result<f64> {
        effective_inertial_property_from_inverse(&self.inertia_inverse, w)
    }

    /// The principal axes of a block: minimum and maximum effective mass (inertia) and their
    /// directions.
    pub fn principal_axes(&self, block: InertialBlock) -> Result<PrincipalAxes> {
        principal_axes_from_inverse(&self.block_inverse(block))
    }

    /// m_u (or I_u) of a block at every direction of `grid`, into `out` (grid.len()).
    pub fn sphere_map(
        &self,
        block: InertialBlock,
        grid: &DirectionGrid,
        out: &mut [f64],
    ) -> Result<()> {
        sphere_map(&self.block_inverse(block), grid, out)
    }

    /// The ellipsoid or belted ellipsoid of a block over `grid`, centred at [`Self::point`]
    /// (base frame), radii times `scale` (see [`ellipsoid_surface`]).
    pub fn ellipsoid(
        &self,
        block: InertialBlock,
        kind: EllipsoidKind,
        grid: &DirectionGrid,
        scale: f64,
        out: &mut [Vector3<f64>],
    ) -> Result<()> {
        ellipsoid_surface(
            &self.block_inverse(block),
            kind,
            grid,
            &self.point,
            scale,
            out,
        )
    }
}

/// True when every Cholesky pivot is positive and finite, and the smallest is not negligible
/// against the largest (a rank-deficient matrix whose Cholesky succeeds on rounding noise).
fn positive_pivots(diagonal: &[f64]) -> bool {
    let max = diagonal.iter().fold(0.0f64, |a, &b| a.max(b));
    diagonal
        .iter()
        .all(|&d| d.is_finite() && d > 0.0 && d * d > 8.0 * f64::EPSILON * max * max)
}
