use nalgebra::{Vector3, Vector6};

use super::SpatialForce;

/// A spatial motion vector (twist, spatial velocity or acceleration): the angular part ω and
/// the linear velocity v of the body-fixed point at the origin of the frame it is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpatialMotion {
    pub angular: Vector3<f64>,
    pub linear: Vector3<f64>,
}

impl SpatialMotion {
    #[inline]
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }

    #[inline]
    pub fn zeros() -> Self {
        Self::default()
    }

    /// Spatial cross product for motions, `self ×  m`: [ω × ω_m; ω × v_m + v × ω_m].
    #[inline]
    pub fn cross_motion(&self, m: &SpatialMotion) -> SpatialMotion {
        SpatialMotion::new(
            self.angular.cross(&m.angular),
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        )
    }

    /// Spatial cross product for forces, `self ×* f`: [ω × n + v × f; ω × f].
    #[inline]
    pub fn cross_force(&self, f: &SpatialForce) -> SpatialForce {
        SpatialForce::new(
            self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            self.angular.cross(&f.linear),
        )
    }

    /// Power pairing with a wrench: ω·n + v·f.
    #[inline]
    pub fn dot(&self, f: &SpatialForce) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }

    /// As a 6-vector, angular part first.
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }

    /// From a 6-vector, angular part first.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self::new(
            v.fixed_rows::<3>(0).into_owned(),
            v.fixed_rows::<3>(3).into_owned(),
        )
    }
}

impl std::ops::Add for SpatialMotion {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::new(self.angular + rhs.angular, self.linear + rhs.linear)
    }
}

impl std::ops::Sub for SpatialMotion {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::new(self.angular - rhs.angular, self.linear - rhs.linear)
    }
}

impl std::ops::Mul<f64> for SpatialMotion {
    type Output = Self;
    #[inline]
    fn mul(self, s: f64) -> Self {
        Self::new(self.angular * s, self.linear * s)
    }
}
