//! Minimal contact hooks for contact-rich scenes: a ground plane on the fixed base and a ball
//! on a body (e.g. the tool). Both colliders have density 0, so they add no mass: the
//! multibody's inertia stays exactly the model's. The contacts of the tool balls are read back
//! as forces by [`super::contact_forces`].

use nalgebra::{Unit, Vector3};
use osc_core::OscError;
use osc_core::spatial::Transform;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::{ColliderBuilder, ColliderHandle};

use super::contact_forces::ToolCollider;
use super::conversions::transform_to_rapier;
use super::plant::RapierPlant;
use crate::error::Result;

impl RapierPlant {
    /// Adds a plane fixed to the base: the half-space below the plane z = 0 of the frame `pose`
    /// (base frame), i.e. outward normal = the frame's z axis, with Coulomb friction
    /// coefficient `friction`.
    pub fn add_ground_plane(&mut self, pose: &Transform, friction: f64) -> Result<ColliderHandle> {
        check_non_negative("friction", friction)?;
        let collider = ColliderBuilder::halfspace(Unit::new_unchecked(Vector::Z))
            .position(transform_to_rapier(pose))
            .friction(friction)
            .density(0.0);
        let base = self.base_handle();
        Ok(self.world_mut().insert_collider(collider, Some(base)))
    }

    /// Adds a massless ball of `radius` centred at `center` (in body `body`'s frame) to body
    /// `body`, e.g. a tool tip for contact with [`RapierPlant::add_ground_plane`]. The ball is
    /// a *tool collider*: the contact impulses on it are read back after every step as the
    /// contact state ([`RapierPlant::contact_state`], [`super::contact_forces`]).
    pub fn add_tool_ball(
        &mut self,
        body: usize,
        center: &Vector3<f64>,
        radius: f64,
        friction: f64,
    ) -> Result<ColliderHandle> {
        let handle = self.body_handle(body).ok_or(OscError::IndexOutOfRange {
            kind: "body",
            index: body,
            len: self.model().dof(),
        })?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(OscError::InvalidArgument {
                argument: "radius",
                reason: format!("must be positive and finite, got {radius}"),
            }
            .into());
        }
        check_non_negative("friction", friction)?;
        let collider = ColliderBuilder::ball(radius)
            .position(transform_to_rapier(&Transform::from_translation(*center)))
            .friction(friction)
            .density(0.0);
        let collider = self.world_mut().insert_collider(collider, Some(handle));
        self.tools.push(ToolCollider { collider, body });
        Ok(collider)
    }
}

impl RapierPlant {
    /// Removes a collider added by [`RapierPlant::add_ground_plane`] or
    /// [`RapierPlant::add_tool_ball`]; returns whether it existed. A removed tool ball no
    /// longer reports contact; the contact state of the last step is kept until the next one.
    pub fn remove_collider(&mut self, handle: ColliderHandle) -> bool {
        self.tools.retain(|t| t.collider != handle);
        self.world_mut().remove_collider(handle).is_some()
    }
}

fn check_non_negative(argument: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(OscError::InvalidArgument {
            argument,
            reason: format!("must be non-negative and finite, got {value}"),
        }
        .into())
    }
}
