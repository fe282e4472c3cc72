//! An open-loop run of a rig recorded as the object's trajectory, for comparing two simulators
//! of the same rig (rapier's [`RapierRig`] against osc-sim's own closed-chain integrator): the
//! same initial state, the same stacked torques per step, and [`ObjectTrajectory::difference`]
//! of the two recordings.

use nalgebra::{Vector3, Vector6};
use osc_core::spatial::Transform;

use super::{LoopClosureError, RapierRig, rotation_angle};
use crate::error::{Result, SimError};

/// The object's trajectory sampled at t₀ and after every step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjectTrajectory {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// world_T_O.
    pub pose: Vec<Transform>,
    /// [v; ω] of O's origin, world axes.
    pub twist: Vec<Vector6<f64>>,
    /// The grasp wrenches h_i of the step ending at each sample (zero at t₀), rig order.
    pub grasp_wrenches: Vec<Vec<Vector6<f64>>>,
    /// The largest loop-closure error over the grasps at each sample.
    pub loop_closure: Vec<LoopClosureError>,
}

/// How far apart two trajectories are: the largest distance of O's origin and the largest
/// rotation angle between the two object orientations over the common samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrajectoryDifference {
    /// max |x_a − x_b| (m).
    pub position: f64,
    /// max angle(R_aᵀ R_b) (rad).
    pub orientation: f64,
    /// The time of the largest position difference (s).
    pub time_of_max_position: f64,
}

impl ObjectTrajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// O's origin at sample k.
    pub fn position(&self, k: usize) -> Vector3<f64> {
        self.pose[k].translation
    }

    /// The difference to `other`, sample by sample. Error: different sample counts or sample
    /// times further apart than 1e-9 s.
    pub fn difference(&self, other: &ObjectTrajectory) -> Result<TrajectoryDifference> {
        if self.len() != other.len() {
            return Err(SimError::InvalidParameter {
                name: "other",
                reason: format!(
                    "trajectories of {} and {} samples cannot be compared",
                    self.len(),
                    other.len()
                ),
            });
        }
        let mut d = TrajectoryDifference::default();
        for k in 0..self.len() {
            if (self.time[k] - other.time[k]).abs() > 1e-9 {
                return Err(SimError::InvalidParameter {
                    name: "other",
                    reason: format!(
                        "sample {k} is at t = {} s here and at {} s in the other trajectory",
                        self.time[k], other.time[k]
                    ),
                });
            }
            let p = (self.pose[k].translation - other.pose[k].translation).norm();
            if p > d.position {
                d.position = p;
                d.time_of_max_position = self.time[k];
            }
            let r = self.pose[k].rotation.transpose() * other.pose[k].rotation;
            d.orientation = d.orientation.max(rotation_angle(&r));
        }
        Ok(d)
    }
}

impl RapierRig {
    fn record(&self, out: &mut ObjectTrajectory) -> Result<()> {
        out.time.push(self.time());
        out.pose.push(self.object_pose()?);
        out.twist.push(self.object_twist()?);
        out.grasp_wrenches.push(self.grasp_wrenches().to_vec());
        out.loop_closure.push(self.max_loop_closure_error()?);
        Ok(())
    }

    /// Runs `steps` steps open loop from the current state: before step k (time t) `torque(k,
    /// t, Γ)` fills the stacked torques Γ (rig order, zero on entry), applied over the step
    /// with no wrench on the object. Records the object at the start and after every step
    /// (`steps + 1` samples). Errors: those of [`RapierRig::step`] (the recording up to the
    /// failing step is lost).
    pub fn run_open_loop(
        &mut self,
        steps: usize,
        mut torque: impl FnMut(usize, f64, &mut [f64]),
    ) -> Result<ObjectTrajectory> {
        let mut out = ObjectTrajectory::default();
        let mut tau = vec![0.0; self.rig().dof()];
        self.record(&mut out)?;
        for k in 0..steps {
            tau.fill(0.0);
            torque(k, self.time(), &mut tau);
            self.step(&tau, None)?;
            self.record(&mut out)?;
        }
        Ok(out)
    }
}
