//! The notes' example of §7.2 (Fig. 7.3): a 3-dof arm, one revolute macro joint carrying a
//! 2-dof prismatic mini, with its closed forms.
//!
//! In R1 the end effector is at (q2, q3) and
//!
//! ```text
//! J0(1) = [−q3 1 0; q2 0 1]
//! A(q)  = [I1 + m2 q2² + m3 (q2² + q3²)   −m3 q3    m3 q2;
//!          −m3 q3                          m2 + m3  0;
//!          m3 q2                           0        m3]
//! Λ_m(0) = diag(m2 + m3, m3)
//! Λ0(1)  = diag(m3 + m2 η, m3),   η = (I1 + m2 q2²) / (I1 + m2 (q2² + q3²)) ≤ 1
//! Λ0     = Ω Λ0(1) Ωᵀ,            Ω = rotation by q1
//! ```
//!
//! The notes print the (1, 1) entry of Λ0(1) as m2 + m3 η; that is a misprint (m2 and m3
//! swapped): their own A and J give Λ0(1)⁻¹ = J0(1) A⁻¹ J0(1)ᵀ = diag(1/(m3 + m2 η), 1/m3)
//! (checked numerically in `crates/osc-core/tests/macro_mini.rs`). Λ_m(0) is the notes'
//! matrix in R1 (the mini's axes turn with link 1); in R0 it is Ω Λ_m Ωᵀ.

use nalgebra::{Matrix2, Matrix3, Vector3};

use crate::model::{JointKind, JointLimits, ModelBuilder};
use crate::spatial::{SpatialInertia, Transform};
use crate::{Model, OscError, Result};

/// Parameters of the 3-dof macro/mini arm of the notes (§7.2, Fig. 7.3): I1 (inertia of link 1
/// about joint axis 1), m2, m3 (point masses of links 2 and 3, link 2's on joint axis 3 and
/// link 3's at the end effector).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreeDofExample {
    /// I1 (kg·m²).
    pub link1_inertia: f64,
    /// m2 (kg).
    pub link2_mass: f64,
    /// m3 (kg).
    pub link3_mass: f64,
}

/// Mass of link 1 in `models/macro_mini.urdf` (it does not enter A: the COM is on axis 1).
const LINK1_MASS: f64 = 5.0;

impl ThreeDofExample {
    /// The parameters of `models/macro_mini.urdf`: I1 = 0.8, m2 = 1, m3 = 0.4.
    pub const URDF: Self = Self {
        link1_inertia: 0.8,
        link2_mass: 1.0,
        link3_mass: 0.4,
    };

    /// The arm with parameters I1, m2, m3 (each finite and > 0).
    pub fn new(link1_inertia: f64, link2_mass: f64, link3_mass: f64) -> Result<Self> {
        for (argument, v) in [
            ("link1_inertia", link1_inertia),
            ("link2_mass", link2_mass),
            ("link3_mass", link3_mass),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(OscError::InvalidArgument {
                    argument,
                    reason: format!("must be finite and > 0, got {}", crate::error::number(v)),
                });
            }
        }
        Ok(Self {
            link1_inertia,
            link2_mass,
            link3_mass,
        })
    }

    /// The model: exactly the one `models/macro_mini.urdf` loads to for [`Self::URDF`] (joints
    /// `j1` revolute about z, `j2` prismatic along x1, `j3` prismatic along y; frames
    /// `base_link`, `link1`, `link2`, `link3`, `ee`; link 1 a 5 kg disc, Ixx = Iyy = I1/2,
    /// Izz = I1; the file's limits).
    pub fn model(&self) -> Result<Model> {
        let i1 = self.link1_inertia;
        let mut b = ModelBuilder::new("macro_mini");
        let disc = SpatialInertia::from_com(
            LINK1_MASS,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(i1 / 2.0, i1 / 2.0, i1)),
        )?;
        let point = |m: f64| SpatialInertia::from_com(m, Vector3::zeros(), Matrix3::zeros());
        let origin = Transform::identity();
        let j1 = b.add_joint("j1", JointKind::Revolute, None, origin, Vector3::z(), disc)?;
        b.set_limits(j1, limits(std::f64::consts::PI, 100.0, 10.0))?;
        let j2 = b.add_joint(
            "j2",
            JointKind::Prismatic,
            Some(j1),
            origin,
            Vector3::x(),
            point(self.link2_mass)?,
        )?;
        b.set_limits(j2, limits(1.0, 100.0, 2.0))?;
        let j3 = b.add_joint(
            "j3",
            JointKind::Prismatic,
            Some(j2),
            origin,
            Vector3::y(),
            point(self.link3_mass)?,
        )?;
        b.set_limits(j3, limits(1.0, 100.0, 2.0))?;
        b.add_frame("base_link", None, origin)?;
        b.add_frame("link1", Some(j1), origin)?;
        b.add_frame("link2", Some(j2), origin)?;
        b.add_frame("link3", Some(j3), origin)?;
        b.add_frame("ee", Some(j3), origin)?;
        b.build()
    }

    /// η = (I1 + m2 q2²) / (I1 + m2 (q2² + q3²)) ≤ 1.
    pub fn eta(&self, q2: f64, q3: f64) -> f64 {
        let (i1, m2) = (self.link1_inertia, self.link2_mass);
        (i1 + m2 * q2 * q2) / (i1 + m2 * (q2 * q2 + q3 * q3))
    }

    /// Λ_m(0) = diag(m2 + m3, m3) (constant; the mini's axes are those of R1, so it is the
    /// same in R1).
    pub fn mini_inertia_in_link1(&self) -> Matrix2<f64> {
        let (m2, m3) = (self.link2_mass, self.link3_mass);
        Matrix2::new(m2 + m3, 0.0, 0.0, m3)
    }

    /// Λ0(1) = diag(m3 + m2 η, m3) (the notes' misprinted m2 + m3 η corrected).
    pub fn inertia_in_link1(&self, q2: f64, q3: f64) -> Matrix2<f64> {
        let (m2, m3) = (self.link2_mass, self.link3_mass);
        Matrix2::new(m3 + m2 * self.eta(q2, q3), 0.0, 0.0, m3)
    }

    /// Ω, the rotation of R1 in R0 (by q1 about z).
    pub fn link1_rotation(q1: f64) -> Matrix2<f64> {
        let (s, c) = q1.sin_cos();
        Matrix2::new(c, -s, s, c)
    }

    /// Λ0 = Ω Λ0(1) Ωᵀ in R0 (planar position task x, y).
    pub fn inertia(&self, q: [f64; 3]) -> Matrix2<f64> {
        let o = Self::link1_rotation(q[0]);
        o * self.inertia_in_link1(q[1], q[2]) * o.transpose()
    }

    /// Λ_m(0) in R0: Ω Λ_m Ωᵀ (the mini's axes turn with link 1).
    pub fn mini_inertia(&self, q1: f64) -> Matrix2<f64> {
        let o = Self::link1_rotation(q1);
        o * self.mini_inertia_in_link1() * o.transpose()
    }
}

fn limits(bound: f64, effort: f64, velocity: f64) -> JointLimits {
    JointLimits {
        lower: -bound,
        upper: bound,
        velocity,
        effort,
    }
}
