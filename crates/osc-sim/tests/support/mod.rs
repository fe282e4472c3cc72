//! Helpers shared by the integration tests of `osc-sim`. Each test binary includes this
//! directory module with `mod support;` and uses the part it needs, hence `allow(dead_code)`.
//!
//! * [`counting_allocator`]: osc-core's per-thread counting global allocator (installed only by
//!   the binaries that count allocations).
//! * [`model_file`], [`panda`], [`puma`]: the repository's URDF models.
//! * [`config`]: a simulator configuration without progress output.
//! * [`pendulum`]: a one-joint pendulum about +y built in code.
//! * [`closure_loop`]: a closure `f(input, torque)` in the loop as a controller.

#![allow(dead_code)]

#[path = "../../../osc-core/tests/support/counting_allocator.rs"]
pub mod counting_allocator;

use nalgebra::{Matrix3, Vector3};
use osc_core::controller::{ControlInput, FnController};
use osc_core::model::{JointKind, JointLimits, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Model, Result};
use osc_sim::progress::ProgressMode;
use osc_sim::{ControlLoop, Integrator, SimulatorConfig};

/// The URDF `name` of the repository's `models/` directory.
pub fn model_file(name: &str) -> Model {
    let path = format!("{}/../../models/{name}", env!("CARGO_MANIFEST_DIR"));
    Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The Franka Panda (hand merged into the last link).
pub fn panda() -> Model {
    model_file("panda.urdf")
}

/// The PUMA 560 in the Armstrong–Khatib–Burdick parameters.
pub fn puma() -> Model {
    model_file("puma560_akb.urdf")
}

/// The default configuration with `integrator` and no progress indicator.
pub fn config(integrator: Integrator) -> SimulatorConfig {
    SimulatorConfig {
        integrator,
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    }
}

/// A pendulum about +y: a rod along the body x axis with its COM at `com` and the given
/// transverse inertia about the COM (1e-3 along the rod). Gravity −z gives the torque
/// +m g com cos q about +y, towards q = π/2 (q = 0: horizontal; q = π/2: hanging down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pendulum {
    pub mass: f64,
    pub com: f64,
    pub transverse_inertia: f64,
    pub limits: JointLimits,
    /// A frame `tip` on the rod at this distance from the hinge, if any.
    pub tip: Option<f64>,
}

/// The model of a [`Pendulum`] (joint `hinge`).
pub fn pendulum(p: Pendulum) -> Model {
    let rod = SpatialInertia::from_com(
        p.mass,
        Vector3::new(p.com, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(
            1e-3,
            p.transverse_inertia,
            p.transverse_inertia,
        )),
    )
    .unwrap();
    let mut b = ModelBuilder::new("pendulum");
    let j = b
        .add_joint(
            "hinge",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::y(),
            rod,
        )
        .unwrap();
    b.set_limits(j, p.limits).unwrap();
    if let Some(length) = p.tip {
        b.add_frame(
            "tip",
            Some(j),
            Transform::from_translation(Vector3::new(length, 0.0, 0.0)),
        )
        .unwrap();
    }
    b.build().unwrap()
}

/// The closure `f(input, torque)` as the controller of a loop on `model` (no reference).
pub fn closure_loop<F>(model: &Model, f: F) -> ControlLoop<FnController<F>>
where
    F: FnMut(&ControlInput<'_>, &mut [f64]) -> Result<()>,
{
    ControlLoop::fixed(FnController(f), model.clone(), ())
}
