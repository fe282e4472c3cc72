//! Sensors: joint encoders and a wrist force/torque sensor.
//!
//! **Encoders.** q_meas,i = Q(q_i + n_q), Q(x) = r · round(x / r) for a resolution r (no
//! quantisation when r = 0), n_q ~ N(0, σ_q²); q̇_meas,i = q̇_i + n_v, n_v ~ N(0, σ_v²) (the
//! velocity is not quantised: a servo that wants the finite difference of the quantised
//! positions can form it itself). The noise comes from a seeded [`NoiseSource`]; the same seed
//! gives the same readings.
//!
//! **Force/torque sensor (§4.4.3).** The notes model the end-effector/sensor system as a mass on
//! a spring of stiffness k_s whose deflection z gives the reading f_s = k_s z. Here the sensor is
//! a massless compliant element (stiffness k_s in parallel with a damper d_s, a Kelvin–Voigt
//! element) between the sensor frame and the tool, carrying the wrench W that the tool
//! transmits: k_s z + d_s ż = W, f_s = k_s z, hence
//!
//! τ_s ḟ_s + f_s = W,   τ_s = d_s / k_s,
//!
//! a first-order lag of the transmitted wrench. W is the contact force F_contact of eq. 4.49
//! (the force of the tool on the environment, [`crate::contact::ContactState::force`]) acting
//! at the contact point p_c, transported to the sensor origin p_s and expressed in the sensor
//! axes R_s: force Rₛᵀ F_contact, moment Rₛᵀ ((p_c − p_s) × F_contact). It is exactly the
//! F_sensor that eq. 4.52 feeds back (F_sensor = F_contact at steady state). The tool beyond
//! the sensor is part of the last link's rigid inertia, so the sensor reads no tool weight;
//! the deflection z = f_s/k_s is not fed back into the tool position (the element is assumed
//! stiff compared with the contact, k_s ≫ k_n). Each simulator step advances the lag exactly for
//! W held over the step: f_s ← W + (f_s − W) e^(−h/τ_s) (f_s = W when d_s = 0). Optional
//! seeded Gaussian noise is added to the output, not to the filter state.

use nalgebra::{DVector, Matrix3, Vector3};
use osc_core::controller::{ControlInput, SensedWrench};
use osc_core::kinematics::frame_pose;
use osc_core::spatial::SpatialForce;
use osc_core::{Data, FrameId, Model};

use crate::contact::ContactState;
use crate::error::{Result, check_non_negative, check_positive};
use crate::rng::NoiseSource;

/// Parameters of the joint encoders (shared by every joint).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EncoderModel {
    /// Quantisation step r of the position (rad or m); 0: no quantisation.
    pub resolution: f64,
    /// Standard deviation σ_q of the position noise; 0: none.
    pub position_noise: f64,
    /// Standard deviation σ_v of the velocity noise; 0: none.
    pub velocity_noise: f64,
    /// Seed of the noise source.
    pub seed: u64,
}

impl EncoderModel {
    /// Perfect encoders: q and q̇ exactly.
    pub fn ideal() -> Self {
        Self::default()
    }

    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        check_non_negative("resolution", self.resolution)?;
        check_non_negative("position_noise", self.position_noise)?;
        check_non_negative("velocity_noise", self.velocity_noise)
    }
}

/// The joint encoders of one arm: an [`EncoderModel`] and its noise source.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoders {
    model: EncoderModel,
    noise: NoiseSource,
}

impl Encoders {
    /// Encoders with the given model, the noise source seeded with `model.seed`.
    pub fn new(model: EncoderModel) -> Result<Self> {
        model.validate()?;
        Ok(Self {
            model,
            noise: NoiseSource::new(model.seed),
        })
    }

    /// The model.
    pub fn model(&self) -> &EncoderModel {
        &self.model
    }

    /// Q(x) = r · round(x / r) (x itself when r = 0).
    #[inline]
    pub fn quantize(&self, x: f64) -> f64 {
        let r = self.model.resolution;
        if r > 0.0 { r * (x / r).round() } else { x }
    }

    /// One reading of every joint: `q_out` = Q(q + n_q), `qd_out` = q̇ + n_v (lengths must
    /// match; noise drawn joint by joint, position then velocity).
    pub fn measure(&mut self, q: &[f64], qd: &[f64], q_out: &mut [f64], qd_out: &mut [f64]) {
        for i in 0..q.len().min(q_out.len()) {
            let noisy = q[i] + self.noise.gaussian(self.model.position_noise);
            q_out[i] = self.quantize(noisy);
            qd_out[i] = qd[i] + self.noise.gaussian(self.model.velocity_noise);
        }
    }
}

/// Parameters of the wrist force/torque sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceTorqueParameters {
    /// Stiffness k_s of the compliant element (N/m), > 0.
    pub stiffness: f64,
    /// Damping d_s of the compliant element (N·s/m), ≥ 0; τ_s = d_s / k_s.
    pub damping: f64,
    /// Standard deviation of the noise on each force component (N); 0: none.
    pub force_noise: f64,
    /// Standard deviation of the noise on each moment component (N·m); 0: none.
    pub moment_noise: f64,
    /// Seed of the noise source.
    pub seed: u64,
}

impl Default for ForceTorqueParameters {
    /// k_s = 10⁵ N/m, d_s = 100 N·s/m (τ_s = 1 ms), no noise.
    fn default() -> Self {
        Self {
            stiffness: 1.0e5,
            damping: 100.0,
            force_noise: 0.0,
            moment_noise: 0.0,
            seed: 0,
        }
    }
}

/// A force/torque sensor at a model frame, in series with the contact (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceTorqueSensor {
    frame: FrameId,
    parameters: ForceTorqueParameters,
    state: SpatialForce,
    input: SpatialForce,
    rotation: Matrix3<f64>,
    noise: NoiseSource,
}

impl ForceTorqueSensor {
    /// A sensor at model frame `sensor_frame`.
    pub fn new(
        model: &Model,
        sensor_frame: &str,
        parameters: ForceTorqueParameters,
    ) -> Result<Self> {
        check_positive("stiffness", parameters.stiffness)?;
        check_non_negative("damping", parameters.damping)?;
        check_non_negative("force_noise", parameters.force_noise)?;
        check_non_negative("moment_noise", parameters.moment_noise)?;
        Ok(Self {
            frame: model.frame_id(sensor_frame)?,
            parameters,
            state: SpatialForce::zeros(),
            input: SpatialForce::zeros(),
            rotation: Matrix3::identity(),
            noise: NoiseSource::new(parameters.seed),
        })
    }

    /// The sensor frame.
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// The parameters.
    pub fn parameters(&self) -> &ForceTorqueParameters {
        &self.parameters
    }

    /// τ_s = d_s / k_s (s).
    pub fn time_constant(&self) -> f64 {
        self.parameters.damping / self.parameters.stiffness
    }

    /// The noise-free filter state f_s (sensor axes).
    pub fn filtered(&self) -> &SpatialForce {
        &self.state
    }

    /// Recomputes the transmitted wrench W at q from the contact (module docs) and stores it
    /// as the current filter input; returns it (sensor axes). Uses `data` as workspace.
    pub fn update_input(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        contact: &ContactState,
    ) -> Result<SpatialForce> {
        let pose = frame_pose(model, data, q, self.frame)?;
        let rt = pose.rotation.transpose();
        let (force, moment) = if contact.active {
            let f = contact.force;
            (f, (contact.point - pose.translation).cross(&f))
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        self.rotation = pose.rotation;
        self.input = SpatialForce::new(rt * moment, rt * force);
        Ok(self.input)
    }

    /// Sets the filter state to the current input (a sensor in steady state).
    pub fn settle(&mut self) {
        self.state = self.input;
    }

    /// Advances the lag by `h` with the current input held: f_s ← W + (f_s − W) e^(−h/τ_s).
    pub fn advance(&mut self, h: f64) {
        let tau = self.time_constant();
        if tau > 0.0 {
            let decay = (-h / tau).exp();
            let w = self.input;
            self.state = SpatialForce::new(
                w.angular + (self.state.angular - w.angular) * decay,
                w.linear + (self.state.linear - w.linear) * decay,
            );
        } else {
            self.state = self.input;
        }
    }

    /// One reading: the filter state plus noise, its base-frame version and the rate
    /// ḟ_s = (W − f_s)/τ_s (noise-free; `None` when τ_s = 0, the sensor then has no lag to
    /// differentiate).
    pub fn read(&mut self) -> SensedWrench {
        let p = self.parameters;
        let mut noise = |sigma: f64| {
            Vector3::new(
                self.noise.gaussian(sigma),
                self.noise.gaussian(sigma),
                self.noise.gaussian(sigma),
            )
        };
        let force = self.state.linear + noise(p.force_noise);
        let moment = self.state.angular + noise(p.moment_noise);
        let tau = self.time_constant();
        let rate = (tau > 0.0).then(|| {
            SpatialForce::new(
                (self.input.angular - self.state.angular) / tau,
                (self.input.linear - self.state.linear) / tau,
            )
        });
        SensedWrench::from_sensor_axes(
            self.frame,
            SpatialForce::new(moment, force),
            &self.rotation,
            rate,
        )
    }
}

/// Everything a servo may read at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorReadings {
    /// Simulated time of the reading (s).
    pub time: f64,
    /// Encoder positions.
    pub q: DVector<f64>,
    /// Encoder velocities.
    pub qd: DVector<f64>,
    /// The force/torque sensor, when the arm has one: the wrench of the tool on the
    /// environment about the sensor origin (osc-core's [`SensedWrench`]).
    pub force_torque: Option<SensedWrench>,
}

impl SensorReadings {
    /// Zero readings for `dof` joints.
    pub fn zeros(dof: usize) -> Self {
        Self {
            time: 0.0,
            q: DVector::zeros(dof),
            qd: DVector::zeros(dof),
            force_torque: None,
        }
    }

    /// The readings as a controller's input ([`osc_core::Controller::torque`]).
    pub fn control_input(&self) -> ControlInput<'_> {
        ControlInput {
            time: self.time,
            q: self.q.as_slice(),
            qd: self.qd.as_slice(),
            wrenches: self.force_torque.as_slice(),
        }
    }
}
