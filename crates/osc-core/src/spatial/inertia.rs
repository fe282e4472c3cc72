use nalgebra::{Matrix3, Matrix6, Vector3};

use super::{SpatialForce, SpatialMotion, Transform, skew};
use crate::{OscError, Result};

/// The inertia of a rigid body, expressed in a frame attached to it.
///
/// Stored as mass m, first moment h = m c (c: centre of mass) and the rotational inertia
/// `inertia_origin` about the frame's origin, so that composite bodies are plain sums
/// (composite rigid body algorithm) and massless bodies need no special case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    pub mass: f64,
    /// First moment of mass h = m c.
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (not about the COM).
    pub inertia_origin: Matrix3<f64>,
}

impl Default for SpatialInertia {
    fn default() -> Self {
        Self::zero()
    }
}

/// [a]×[a]×ᵀ = |a|² I − a aᵀ.
#[inline]
fn cross_gram(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * a.norm_squared() - a * a.transpose()
}

impl SpatialInertia {
    /// No mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass c and the inertia tensor about the COM (axes parallel to the
    /// frame), I_o = I_c + m `[c]×[c]×ᵀ` (parallel-axis theorem). Checks that the mass is
    /// non-negative, the tensor symmetric and positive semi-definite, and that it satisfies the
    /// triangle inequalities of principal moments.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Result<Self> {
        let finite = mass.is_finite()
            && com.iter().all(|v| v.is_finite())
            && inertia_com.iter().all(|v| v.is_finite());
        if !finite {
            return Err(OscError::InvalidModel(
                "non-finite inertial parameters".into(),
            ));
        }
        if mass < 0.0 {
            return Err(OscError::InvalidModel(format!("negative mass {mass}")));
        }
        let asym = (inertia_com - inertia_com.transpose()).amax();
        let scale = inertia_com.amax().max(1e-300);
        if asym > 1e-9 * scale {
            return Err(OscError::InvalidModel(
                "inertia tensor is not symmetric".into(),
            ));
        }
        let sym = (inertia_com + inertia_com.transpose()) * 0.5;
        let eig = sym.symmetric_eigenvalues();
        let tol = 1e-9 * scale;
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        if a < -tol || b < -tol || c < -tol || a + b < c - tol || a + c < b - tol || b + c < a - tol
        {
            return Err(OscError::InvalidModel(format!(
                "inertia tensor with principal moments ({a:.6e}, {b:.6e}, {c:.6e}) is not physical"
            )));
        }
        Ok(Self::from_com_unchecked(mass, com, sym))
    }

    /// As [`SpatialInertia::from_com`] without the physical-validity checks.
    pub fn from_com_unchecked(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        Self {
            mass,
            first_moment: com * mass,
            inertia_origin: inertia_com + cross_gram(&com) * mass,
        }
    }

    /// Centre of mass (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Inertia tensor about the centre of mass.
    pub fn inertia_com(&self) -> Matrix3<f64> {
        if self.mass > 0.0 {
            self.inertia_origin - cross_gram(&self.first_moment) / self.mass
        } else {
            self.inertia_origin
        }
    }

    /// Momentum of the body moving with spatial velocity `v`: I·v = [I_o ω + h × v; m v − h × ω].
    #[inline]
    pub fn mul_motion(&self, v: &SpatialMotion) -> SpatialForce {
        SpatialForce::new(
            self.inertia_origin * v.angular + self.first_moment.cross(&v.linear),
            v.linear * self.mass - self.first_moment.cross(&v.angular),
        )
    }

    /// The same inertia expressed in the parent frame of `x` (x maps this frame to the parent).
    #[inline]
    pub fn transformed(&self, x: &Transform) -> Self {
        // With R, d the rotation and child origin of x and h_R = R h:
        // I_parent = R I_o Rᵀ − [d]×[h_R]× − [h_R]×[d]× − m [d]×[d]×
        //          = R I_o Rᵀ + 2 (d·w) 1 − (d wᵀ + w dᵀ),   w = h_R + (m/2) d,
        // symmetric, so only its upper triangle is computed.
        let r = &x.rotation;
        let d = &x.translation;
        let h_rot = r * self.first_moment;
        let w = h_rot + d * (0.5 * self.mass);
        let diagonal = 2.0 * d.dot(&w);
        let ri = r * self.inertia_origin;
        let mut inertia = Matrix3::zeros();
        for i in 0..3 {
            for j in i..3 {
                let mut v =
                    ri[(i, 0)] * r[(j, 0)] + ri[(i, 1)] * r[(j, 1)] + ri[(i, 2)] * r[(j, 2)]
                        - (d[i] * w[j] + w[i] * d[j]);
                if i == j {
                    v += diagonal;
                }
                inertia[(i, j)] = v;
                inertia[(j, i)] = v;
            }
        }
        Self {
            mass: self.mass,
            first_moment: h_rot + d * self.mass,
            inertia_origin: inertia,
        }
    }

    /// The 6×6 matrix, [angular; linear] ordering: `[[I_o, [h]×], [[h]×ᵀ, m 1]]`.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        self.write_matrix(&mut m);
        m
    }

    /// [`SpatialInertia::to_matrix`] into `out` (every entry written).
    #[inline]
    pub(crate) fn write_matrix(&self, out: &mut Matrix6<f64>) {
        let hx = skew(&self.first_moment);
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.inertia_origin);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
    }

    /// Kinetic energy ½ vᵀ I v of the body moving with spatial velocity `v`.
    pub fn kinetic_energy(&self, v: &SpatialMotion) -> f64 {
        0.5 * v.dot(&self.mul_motion(v))
    }
}

impl std::ops::Add for SpatialInertia {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self {
            mass: self.mass + rhs.mass,
            first_moment: self.first_moment + rhs.first_moment,
            inertia_origin: self.inertia_origin + rhs.inertia_origin,
        }
    }
}

impl std::ops::AddAssign for SpatialInertia {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        self.mass += rhs.mass;
        self.first_moment += rhs.first_moment;
        self.inertia_origin += rhs.inertia_origin;
    }
}
