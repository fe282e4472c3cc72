//! The interface between a simulated mechanism and the controller loop.
//!
//! A [`Plant`] is anything that advances a mechanical state by fixed steps under a joint-torque
//! command held over the step (zero-order hold) and can be read by sensors: the ABA simulator
//! of this crate ([`crate::Simulator`]), the rapier backend, and later the multi-arm rigs (one
//! plant, the q of all arms concatenated). [`crate::servo::run`] drives any plant with any
//! [`crate::ControlLoop`].

use nalgebra::Vector3;
use osc_core::FrameId;

use crate::error::Result;
use crate::sensors::SensorReadings;

/// A simulated mechanism driven by joint torques.
pub trait Plant {
    /// Number of degrees of freedom (length of q, q̇ and of the torque command).
    fn dof(&self) -> usize;

    /// Current simulated time (s).
    fn time(&self) -> f64;

    /// The fixed step h (s).
    fn step_size(&self) -> f64;

    /// True joint positions q (not the encoder reading).
    fn positions(&self) -> &[f64];

    /// True joint velocities q̇.
    fn velocities(&self) -> &[f64];

    /// Sets the motor torque command, held until the next call (zero-order hold). The plant
    /// applies its own actuator model (e.g. saturation) to it.
    fn set_command(&mut self, torque: &[f64]) -> Result<()>;

    /// The motor torque actually applied over the next step (the command after the actuator
    /// model, e.g. saturated).
    fn applied_torque(&self) -> &[f64];

    /// Advances the state by one step h with the held command.
    fn step(&mut self) -> Result<()>;

    /// Samples every sensor at the current state (encoders, force/torque sensor). Noisy sensors
    /// draw new noise at every call.
    fn measure(&mut self) -> Result<&SensorReadings>;

    /// Position of the origin of model frame `frame` in the base frame at the current state.
    fn frame_position(&mut self, frame: FrameId) -> Result<Vector3<f64>>;

    /// The contact force F_contact of eq. 4.49 (the force of the tool on the environment, base
    /// frame) at the current state; zero for a plant without contact.
    fn contact_force(&self) -> Vector3<f64> {
        Vector3::zeros()
    }
}
