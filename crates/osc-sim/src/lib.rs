//! # osc-sim
//!
//! Simulation of the articulated dynamics of any `osc_core::Model`, the plant on which the
//! controllers of the CS327A notes are exercised.
//!
//! * [`Simulator`] ([`simulator`]): state (t, q, q̇), a fixed step (default 1 ms), RK4 or
//!   semi-implicit Euler ([`integrator`]) on osc-core's articulated body algorithm;
//!   deterministic and allocation-free per step.
//! * [`actuation`]: torque saturation at the effort limits, viscous and Coulomb joint friction,
//!   joint-limit stops (rotor inertia is part of the model's A).
//! * [`contact`]: compliant contact of a tool point with a plane (normal spring–damper,
//!   regularised Coulomb friction), applied as J_vᵀ F.
//! * [`sensors`]: joint encoders (quantisation, seeded noise) and a wrist force/torque sensor
//!   (§4.4.3), with the deterministic noise source of [`rng`].
//! * [`ControlLoop`] ([`servo`]): any [`osc_core::Controller`] in the loop at its own rate,
//!   zero-order hold, the low-rate refresh of §4.4.5, a fixed or time-varying reference, and
//!   [`servo::run`] for any [`Plant`] ([`plant`]).
//! * [`RigSimulator`] ([`rig`]): closed-chain multi-arm rigs (ch. 8), N arms rigidly holding
//!   one free object, with the loop-closure constraints solved on the arms' LᵀDL factors.
//! * [`Recorder`] ([`recording`]): time series written as CSV; [`progress`]: a progress
//!   indicator on stderr for long runs.
//! * `rapier_backend` (cargo feature `rapier`, on by default): the same `Model` as a
//!   rapier3d-f64 multibody.
//! * [`models`]: the robot models bundled in [`osc_models`], loaded as `Model`s.
//!
//! The scenarios of the notes, run on this simulator, are the crate `osc-scenarios`.
//!
//! ```
//! use osc_core::controller::ZeroTorque;
//! use osc_sim::{ControlLoop, Simulator, SimulatorConfig, actuation::Actuation};
//! let model = osc_sim::models::planar_3r().unwrap();
//! let mut sim = Simulator::new(model.clone(), SimulatorConfig::default()).unwrap();
//! sim.set_actuation(Actuation::ideal(&model)).unwrap();
//! sim.set_state(0.0, &[0.3, -0.2, 0.1], &[0.0; 3]).unwrap();
//! let e0 = sim.mechanical_energy().unwrap();
//! let mut passive = ControlLoop::fixed(ZeroTorque, model, ());
//! sim.run(0.5, &mut passive, None).unwrap();
//! assert!((sim.mechanical_energy().unwrap() - e0).abs() < 1e-6 * (1.0 + e0.abs()));
//! ```

// No panic paths in library code (issue 14): input reaches no `unwrap`, `expect` or `panic!`;
// `scripts/check_lints.sh` (run by `.ci/run`) denies them with clippy. Test code may use them.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod actuation;
pub mod contact;
pub mod error;
pub mod integrator;
pub mod models;
pub mod plant;
pub mod progress;
pub mod recording;
pub mod rig;
pub mod rng;
pub mod sensors;
pub mod servo;
pub mod simulator;
pub mod state;

pub use error::{Result, SimError};
pub use integrator::Integrator;
pub use plant::Plant;
pub use recording::Recorder;
pub use rig::{RigSimulator, RigSimulatorConfig, RigState};
pub use servo::{ControlLoop, FixedReference, ReferenceSource, ServoSchedule};
pub use simulator::{Simulator, SimulatorConfig};
pub use state::State;
#[cfg(feature = "rapier")]
pub mod rapier_backend;
