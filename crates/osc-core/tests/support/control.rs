//! Calling controllers from a bare state: the [`osc_core::Controller`] tick at (q, q̇), and a
//! sensed wrench given as an operational force (𝓕; 𝓜) at a frame.

use nalgebra::{Matrix3, Vector6};
use osc_core::controller::{ControlInput, Controller, SensedWrench};
use osc_core::spatial::SpatialForce;
use osc_core::{Data, FrameId, Model, Result};

/// `compute(model, data, q, qd, reference, out)`: the controller's tick with the input (q, q̇)
/// at t = 0 and no sensed wrench.
pub trait Compute: Controller<System = Model> {
    fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        reference: &Self::Reference,
        out: &mut [f64],
    ) -> Result<()> {
        self.torque(model, data, &ControlInput::new(q, qd), reference, out)
    }
}

impl<C: Controller<System = Model>> Compute for C {}

/// The sensor reading at `frame` (orientation `rotation` in R0) of the operational force
/// F = (𝓕; 𝓜) (base axes, about the frame origin) and its optional rate (same layout).
pub fn wrench_at_frame(
    frame: FrameId,
    rotation: &Matrix3<f64>,
    force: &Vector6<f64>,
    rate: Option<&Vector6<f64>>,
) -> SensedWrench {
    let spatial = |v: &Vector6<f64>| {
        SpatialForce::new(
            v.fixed_rows::<3>(3).into_owned(),
            v.fixed_rows::<3>(0).into_owned(),
        )
    };
    let rt = rotation.transpose();
    let to_sensor = |w: SpatialForce| SpatialForce::new(rt * w.angular, rt * w.linear);
    SensedWrench {
        frame,
        wrench: to_sensor(spatial(force)),
        wrench_base: spatial(force),
        wrench_rate: rate.map(|r| to_sensor(spatial(r))),
    }
}
