//! [`RapierPlant`] as a [`Plant`] of the controller loop ([`crate::servo::run`]).

use nalgebra::Vector3;
use osc_core::FrameId;

use super::plant::RapierPlant;
use crate::error::Result;
use crate::plant::Plant;
use crate::sensors::SensorReadings;

/// The rapier plant in the servo loop: the held command goes through the plant's actuation
/// model, each step is [`RapierPlant::step_held`]. `contact_force` keeps the trait's default
/// (zero): reading rapier's contact impulses back as F_contact is not implemented yet.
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
}
