use nalgebra::{Vector3, Vector6};

/// A spatial force vector (wrench): the moment n about the origin of the frame it is expressed
/// in, and the force f.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpatialForce {
    pub angular: Vector3<f64>,
    pub linear: Vector3<f64>,
}

impl SpatialForce {
    #[inline]
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }

    #[inline]
    pub fn zeros() -> Self {
        Self::default()
    }

    /// As a 6-vector, moment first.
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

    /// From a 6-vector, moment first.
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self::new(
            v.fixed_rows::<3>(0).into_owned(),
            v.fixed_rows::<3>(3).into_owned(),
        )
    }
}

impl std::ops::Add for SpatialForce {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::new(self.angular + rhs.angular, self.linear + rhs.linear)
    }
}

impl std::ops::AddAssign for SpatialForce {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        self.angular += rhs.angular;
        self.linear += rhs.linear;
    }
}

impl std::ops::Sub for SpatialForce {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::new(self.angular - rhs.angular, self.linear - rhs.linear)
    }
}
