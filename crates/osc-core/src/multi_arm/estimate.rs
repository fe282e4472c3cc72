//! The estimate rig of a multi-arm controller: a second [`MultiArmRig`] with the plant's
//! kinematics (arms, bases, grasps) and other dynamic parameters — the arms' inertias, the
//! object's inertia, gravity — from which the controller takes Λ̂_i, μ̂_i, p̂_i, Λ̂_L, μ̂_L, p̂_L
//! and so Λ̂⊕, μ̂⊕, p̂⊕ of eq. 8.13. With the plant's own rig as estimate the law is the
//! perfect-estimate one, for which eq. 8.14 gives ẍ = F*; otherwise the object obeys
//! Λ⊕ ẍ + μ⊕ + p⊕ = Λ̂⊕ F* + μ̂⊕ + p̂⊕.

use super::rig::{MultiArmRig, RigData};
use crate::controller::check_same_kinematics;
use crate::{OscError, Result};

/// A rig with the plant's kinematics and its own workspace, from which a multi-arm controller
/// takes its dynamic estimates.
#[derive(Debug, Clone)]
pub(crate) struct EstimateRig {
    pub(crate) rig: MultiArmRig,
    pub(crate) data: RigData,
}

impl EstimateRig {
    /// `estimate` as the dynamic model of `plant`.
    ///
    /// Errors: [`OscError::InvalidArgument`] if the kinematics differ: the number of arms,
    /// an arm's kinematic tree, joints or frames, its base placement, its grasp frame or where
    /// it holds the object.
    pub(crate) fn new(plant: &MultiArmRig, estimate: MultiArmRig) -> Result<Self> {
        let mismatch = |reason: String| {
            Err(OscError::InvalidArgument {
                argument: "estimate",
                reason,
            })
        };
        if plant.arm_count() != estimate.arm_count() {
            return mismatch(format!(
                "the estimate rig must have the plant's {} arms, got {}",
                plant.arm_count(),
                estimate.arm_count()
            ));
        }
        for (i, (a, b)) in plant.arms().iter().zip(estimate.arms()).enumerate() {
            match check_same_kinematics(&a.model, &b.model) {
                Ok(()) => {}
                Err(OscError::InvalidArgument { reason, .. }) => {
                    return mismatch(format!("arm {i}: {reason}"));
                }
                Err(e) => return Err(e),
            }
            if a.base != b.base {
                return mismatch(format!("arm {i}: the base placement differs"));
            }
            if a.grasp_frame != b.grasp_frame || a.object_to_grasp != b.object_to_grasp {
                return mismatch(format!("arm {i}: the grasp differs"));
            }
        }
        let data = estimate.create_data();
        Ok(Self {
            rig: estimate,
            data,
        })
    }

    /// The rig and workspace the estimates come from: the estimate rig if one is held,
    /// otherwise the plant's own (`rig`, `data`).
    #[inline]
    pub(crate) fn select<'a>(
        estimate: &'a mut Option<EstimateRig>,
        rig: &'a MultiArmRig,
        data: &'a mut RigData,
    ) -> (&'a MultiArmRig, &'a mut RigData) {
        match estimate {
            Some(e) => (&e.rig, &mut e.data),
            None => (rig, data),
        }
    }
}
