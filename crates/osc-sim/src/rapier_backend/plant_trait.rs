//! [`RapierPlant`] as a [`Plant`] of the controller loop ([`crate::servo::run`]).

use nalgebra::Vector3;
use osc_core::FrameId;

use super::plant::RapierPlant;
use crate::error::Result;
use crate::plant::Plant;
use crate::sensors::SensorReadings;

/// The rapier plant in the servo loop: the held command goes through the plant's actuation
/// model, each step is [`RapierPlant::step_held`]. `contact_force` is F_contact of eq. 4.49
/// read back from rapier's contact impulses on the tool colliders over the last step
/// ([`RapierPlant::contact_state`], [`super::contact_forces`]).
impl Plant for RapierPlant {
    fn dof(&self) -> usize {
        self.model().dof()
    }

    fn time(&self) -> f64 {
        RapierPlant::time(self)
    }

    fn step_size(&self) -> f64 {
        self.dt()
    }

    fn positions(&self) -> &[f64] {
        self.q()
    }

    fn velocities(&self) -> &[f64] {
        self.qd()
    }

    fn set_command(&mut self, torque: &[f64]) -> Result<()> {
        RapierPlant::set_command(self, torque)
    }

    fn applied_torque(&self) -> &[f64] {
        RapierPlant::applied_torque(self)
    }

    fn step(&mut self) -> Result<()> {
        self.step_held()
    }

    fn measure(&mut self) -> Result<&SensorReadings> {
        Ok(RapierPlant::measure(self))
    }

    fn frame_position(&mut self, frame: FrameId) -> Result<Vector3<f64>> {
        RapierPlant::frame_position(self, frame)
    }

    fn contact_force(&self) -> Vector3<f64> {
        self.contact_state().force
    }
}
