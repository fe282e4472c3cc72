//! What a controller reads at one tick.

use nalgebra::Vector3;

use crate::error::check_vector;
use crate::spatial::{SpatialForce, Transform};
use crate::{FrameId, OscError, Result};

/// A wrench measured by a wrist force/torque sensor (§4.4.3) mounted at a model frame: the
/// force and moment that the end effector applies to the environment (F_contact of
/// eq. 4.49, positive pushing on the environment), about the origin of the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensedWrench {
    /// The model frame of the sensor (its origin is the point the moment is taken about).
    pub frame: FrameId,
    /// The wrench in the sensor's axes (what the sensor outputs): moment, force.
    pub wrench: SpatialForce,
    /// The same wrench in the base-frame axes (still about the sensor origin), R_s · wrench.
    pub wrench_base: SpatialForce,
    /// Its rate of change in the sensor's axes, when the sensor provides one.
    pub wrench_rate: Option<SpatialForce>,
}

impl SensedWrench {
    /// A reading from the wrench in the sensor axes and the sensor's orientation R_s in the
    /// base frame.
    pub fn from_sensor_axes(
        frame: FrameId,
        wrench: SpatialForce,
        sensor_rotation: &nalgebra::Matrix3<f64>,
        wrench_rate: Option<SpatialForce>,
    ) -> Self {
        Self {
            frame,
            wrench,
            wrench_base: SpatialForce::new(
                sensor_rotation * wrench.angular,
                sensor_rotation * wrench.linear,
            ),
            wrench_rate,
        }
    }

    /// A reading given in the base-frame axes, about the origin of `frame` (no rate).
    pub fn from_base_axes(
        frame: FrameId,
        wrench_base: SpatialForce,
        frame_pose: &Transform,
    ) -> Self {
        let rt = frame_pose.rotation.transpose();
        Self {
            frame,
            wrench: SpatialForce::new(rt * wrench_base.angular, rt * wrench_base.linear),
            wrench_base,
            wrench_rate: None,
        }
    }

    /// The operational force F_sensor = (𝓕; 𝓜) at the point `point` (base frame), in the
    /// base-frame axes: 𝓕 = f, 𝓜 = m_s + (p_s − p) × f, with p_s the sensor origin
    /// `sensor_origin`. Returns (force, moment).
    #[inline]
    pub fn at_point(
        &self,
        sensor_origin: &Vector3<f64>,
        point: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let f = self.wrench_base.linear;
        (
            f,
            self.wrench_base.angular + (sensor_origin - point).cross(&f),
        )
    }
}

/// The measurements of one control tick: time, measured joint state and sensed wrenches.
///
/// For a single arm `q`, `qd` have the model's n entries and `wrenches` holds the reading of
/// the wrist sensor, if the arm has one; for a multi-arm system the arms' vectors are
/// concatenated and there is one wrench per instrumented wrist.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInput<'a> {
    /// Time of the measurement (s).
    pub time: f64,
    /// Measured joint positions q.
    pub q: &'a [f64],
    /// Measured joint velocities q̇.
    pub qd: &'a [f64],
    /// The force/torque sensor readings (none, one per instrumented wrist).
    pub wrenches: &'a [SensedWrench],
}

impl<'a> ControlInput<'a> {
    /// The state (q, q̇) at time 0 with no sensed wrench.
    pub fn new(q: &'a [f64], qd: &'a [f64]) -> Self {
        Self {
            time: 0.0,
            q,
            qd,
            wrenches: &[],
        }
    }

    /// The same at time `time`.
    pub fn at_time(mut self, time: f64) -> Self {
        self.time = time;
        self
    }

    /// The same with the sensed wrenches `wrenches`.
    pub fn with_wrenches(mut self, wrenches: &'a [SensedWrench]) -> Self {
        self.wrenches = wrenches;
        self
    }

    /// The first sensed wrench (the wrist sensor of a single arm), if any.
    pub fn wrench(&self) -> Option<&SensedWrench> {
        self.wrenches.first()
    }

    /// Checks that q and q̇ have `dof` finite entries and that the time and the wrenches are
    /// finite.
    ///
    /// Errors: [`OscError::DimensionMismatch`], [`OscError::NonFinite`].
    pub fn check(&self, dof: usize) -> Result<()> {
        check_vector("q", self.q, dof)?;
        check_vector("qd", self.qd, dof)?;
        if !self.time.is_finite() {
            return Err(OscError::NonFinite {
                argument: "time",
                index: 0,
            });
        }
        for w in self.wrenches {
            // Moment first, as `SpatialForce::to_vector`.
            check_vector("wrench", w.wrench.to_vector().as_slice(), 6)?;
            check_vector("wrench_base", w.wrench_base.to_vector().as_slice(), 6)?;
            if let Some(r) = &w.wrench_rate {
                check_vector("wrench_rate", r.to_vector().as_slice(), 6)?;
            }
        }
        Ok(())
    }
}
