//! The estimate model of a controller: a second model with the robot's kinematics and other
//! dynamic parameters, from which the controller takes its estimates (eq. 4.22–4.26, 3.23).

use crate::{Data, Model, OscError, Result};

/// A second model, with the same kinematics as the robot and perturbed dynamic parameters
/// (e.g. from [`Model::map_inertias`]), from which a controller takes its estimates Λ̂, μ̂, p̂,
/// Â, b̂ and ĝ (eq. 4.22–4.26, 3.23), with its own workspace.
#[derive(Debug, Clone)]
pub(crate) struct EstimateModel {
    pub(crate) model: Model,
    pub(crate) data: Data,
}

impl EstimateModel {
    /// `estimate` as the dynamic model of `plant`, whose kinematics it must share.
    ///
    /// Errors: [`OscError::InvalidArgument`] if the kinematics differ (tree, joint types, axes,
    /// placements or frames).
    pub(crate) fn new(plant: &Model, estimate: Model) -> Result<Self> {
        check_same_kinematics(plant, &estimate)?;
        let data = estimate.create_data();
        Ok(Self {
            model: estimate,
            data,
        })
    }

    /// The model and workspace the dynamic estimates come from: the estimate model if one is
    /// held, otherwise the robot's own (`model`, `data`).
    #[inline]
    pub(crate) fn select<'a>(
        estimate: &'a mut Option<EstimateModel>,
        model: &'a Model,
        data: &'a mut Data,
    ) -> (&'a Model, &'a mut Data) {
        match estimate {
            Some(e) => (&e.model, &mut e.data),
            None => (model, data),
        }
    }
}

/// Checks that `estimate` has the kinematics of `plant`: same tree, joint types, axes and
/// placements, and the same frames. Inertias, rotor inertias, friction, limits and gravity may
/// differ.
pub(crate) fn check_same_kinematics(plant: &Model, estimate: &Model) -> Result<()> {
    let mismatch = |reason: String| {
        Err(OscError::InvalidArgument {
            argument: "estimate",
            reason,
        })
    };
    if plant.dof() != estimate.dof() || plant.parents() != estimate.parents() {
        return mismatch(format!(
            "the estimate model must have the robot's kinematic tree ({} dof, got {})",
            plant.dof(),
            estimate.dof()
        ));
    }
    for (i, (a, b)) in plant.joints().iter().zip(estimate.joints()).enumerate() {
        if a.kind != b.kind || a.axis != b.axis || a.placement != b.placement {
            return mismatch(format!("joint {i} differs in type, axis or placement"));
        }
    }
    if plant.frames().len() != estimate.frames().len() {
        return mismatch("the estimate model must have the robot's frames".into());
    }
    for (a, b) in plant.frames().iter().zip(estimate.frames()) {
        if a.body != b.body || a.placement != b.placement {
            return mismatch(format!("frame `{}` differs", a.name));
        }
    }
    Ok(())
}
