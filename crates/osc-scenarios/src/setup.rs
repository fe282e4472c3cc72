//! What every scenario configures the same way: the robot, the operational frame, the run's
//! timing and integrator, and the plant's actuation.

use std::path::PathBuf;

use osc_core::{FrameId, Model};
use osc_sim::actuation::Actuation;
use osc_sim::progress::ProgressMode;
use osc_sim::{Integrator, Result, SimError, Simulator, SimulatorConfig};

/// Where a scenario's robot model comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelSource {
    /// A model bundled with osc (`osc_models::NAMES`, e.g. `"puma560_corke"`): no file is read.
    Bundled(&'static str),
    /// A URDF file.
    File(PathBuf),
    /// A model built by the caller (it must have the scenario's frames and joint count).
    Model(Box<Model>),
}

impl ModelSource {
    /// The model.
    ///
    /// Errors: an unknown bundled name, a file that cannot be read or parsed.
    pub fn load(&self) -> Result<Model> {
        match self {
            ModelSource::Bundled(name) => Ok(osc_sim::models::load(name)?),
            ModelSource::File(path) => Ok(Model::from_urdf_file(path)?),
            ModelSource::Model(model) => Ok((**model).clone()),
        }
    }
}

/// The plant's actuators and joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantActuation {
    /// No saturation, friction or joint stops (the notes' idealised arm).
    Ideal,
    /// The model's effort limits, joint stops and friction ([`Actuation::from_model`]).
    Model,
    /// The model's effort limits and joint stops, without friction.
    ModelWithoutFriction,
}

/// The settings every scenario shares (each scenario's configuration holds one, with its own
/// defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSetup {
    /// The robot.
    pub model: ModelSource,
    /// The operational frame (the controlled frame, or the tool point).
    pub frame: String,
    /// Simulated time of each run (s).
    pub duration: f64,
    /// Plant step h (s).
    pub step: f64,
    /// Servo period (s), a multiple of the step.
    pub servo_period: f64,
    /// The integrator of the ABA simulator.
    pub integrator: Integrator,
    /// The plant's actuation.
    pub actuation: PlantActuation,
    /// Record one row every this many plant steps.
    pub record_every: usize,
}

impl ScenarioSetup {
    /// The bundled model `model` with the operational frame `frame`, run for `duration` s at
    /// 1 ms steps and a 1 ms servo with RK4, the model's actuation without friction, every step
    /// recorded.
    pub fn new(model: &'static str, frame: &str, duration: f64) -> Self {
        Self {
            model: ModelSource::Bundled(model),
            frame: frame.into(),
            duration,
            step: 1.0e-3,
            servo_period: 1.0e-3,
            integrator: Integrator::Rk4,
            actuation: PlantActuation::ModelWithoutFriction,
            record_every: 1,
        }
    }

    /// The model and the id of the operational frame.
    ///
    /// Errors: as [`ModelSource::load`]; a model without the frame.
    pub fn load(&self) -> Result<(Model, FrameId)> {
        let model = self.model.load()?;
        let frame = model.frame_id(&self.frame)?;
        Ok((model, frame))
    }

    /// Checks that `q` has the model's number of joints.
    ///
    /// Errors: [`SimError::InvalidParameter`] naming `name`.
    pub fn check_joints(&self, model: &Model, name: &'static str, q: &[f64]) -> Result<()> {
        if q.len() != model.dof() {
            return Err(SimError::InvalidParameter {
                name,
                reason: format!("{} joints for a model of {}", q.len(), model.dof()),
            });
        }
        Ok(())
    }

    /// The simulator configuration (step, integrator, servo period, `refresh_period`).
    pub fn simulator_config(&self, refresh_period: Option<f64>) -> SimulatorConfig {
        SimulatorConfig {
            step: self.step,
            integrator: self.integrator,
            servo_period: Some(self.servo_period),
            refresh_period,
            progress: ProgressMode::Auto,
        }
    }

    /// A simulator of `model` with this setup's timing and actuation, at rest at `q0`, t = 0.
    ///
    /// Errors: invalid timing, a `q0` of the wrong length or not finite.
    pub fn simulator(
        &self,
        model: &Model,
        q0: &[f64],
        refresh_period: Option<f64>,
    ) -> Result<Simulator> {
        self.check_joints(model, "initial_q", q0)?;
        let mut sim = Simulator::new(model.clone(), self.simulator_config(refresh_period))?;
        sim.set_actuation(self.plant_actuation(model))?;
        sim.set_state(0.0, q0, &vec![0.0; q0.len()])?;
        Ok(sim)
    }

    /// The actuation model of the plant.
    pub fn plant_actuation(&self, model: &Model) -> Actuation {
        match self.actuation {
            PlantActuation::Ideal => Actuation::ideal(model),
            PlantActuation::Model => Actuation::from_model(model),
            PlantActuation::ModelWithoutFriction => Actuation::from_model(model).without_friction(),
        }
    }
}
