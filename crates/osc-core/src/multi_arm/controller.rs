//! Object trajectory tracking by N arms with commanded internal forces (§8.1 with the virtual
//! linkage): the multi-arm [`Controller`] over a [`MultiArmRig`].
//!
//! # The law
//!
//! F* from the object's pose error ([`tracking_acceleration`], eq. 4.34 and its orientation
//! analogue, with the object pose and velocity of [`AugmentedObject`]); then each arm carries
//! its own dynamics and only what the object needs is distributed:
//!
//! ```text
//! F_i = Λ_i F* + μ_i + p_i + F_c,i                (operational force of arm i at x),
//! [h_1 … h_N] = G⁻¹ [Λ_L F* + μ_L + p_L; t_d]     (grasp wrenches, virtual linkage),
//! F_c,i = [f_i; n_i + (p_i − x) × f_i]            (h_i moved from p_i to x),
//! Γ_i = J_iᵀ F_i + [I − J_iᵀ J̄_iᵀ] Γ_i0            (eq. 8.21; Γ_i0 = A_i q̈_i0 of a posture).
//! ```
//!
//! **Where the forces act.** F_i is an operational force of arm i *at x* (world axes), the
//! quantity of eq. 8.12 whose sum is F⊕; J_i is arm i's Jacobian of x. The grasp wrench h_i
//! (what arm i exerts on the object, moment about p_i) is F_c,i expressed about p_i; the
//! virtual linkage works with h_i, the arms' torques with F_i. With a perfect model arm i's
//! dynamics at x read Λ_i ẍ + μ_i + p_i = F_i − F_c,i^actual, and the object's
//! Λ_L ẍ + μ_L + p_L = Σ F_c,i^actual; with the law above Σ_i Λ_i (F* − ẍ) + Λ_L (F* − ẍ) = 0,
//! i.e. Λ⊕ (ẍ − F*) = 0 (eq. 8.14), and the grasp wrenches are exactly h (the internal forces
//! are t_d). The sum Σ F_i is the F⊕ of eq. 8.13. Applying G⁻¹ to the whole F⊕ instead would
//! put the arms' unequal inertial reactions Λ_i F* into the internal forces.
//!
//! **Null space (eq. 8.21).** J̄_i is Theorem 4's inverse, which equals the arm's own
//! A_i⁻¹ J_iᵀ Λ_i ([`super::redundant`]), so the projector is the one of the arm's
//! [`crate::operational::TaskDynamics`] at x.
//!
//! **Motion and force (eq. 4.50–4.52 for the augmented object).** With
//! [`MultiArmTracking::with_force_control`] (Ω, Ω̄ of eq. 4.39–4.40 in world axes and force
//! gains k_f, k_vf) the object's acceleration input becomes a* = Ω F*_motion + Ω̄ F*_force with
//! F*_force = −k_f Ω̄ (F_s − F_d) − k_vf Ω̄ ẋ, and the desired contact wrench F_d
//! ([`MultiArmReference::force`], at x) is added to what the object needs:
//!
//! ```text
//! F_i = Λ_i a* + μ_i + p_i + F_c,i,   [h_i] = G⁻¹ [Λ_L a* + μ_L + p_L + Ω̄ F_d; t_d],
//! Σ F_i = Λ⊕ Ω F*_motion + Λ⊕ Ω̄ F*_force + μ⊕ + p⊕ + Ω̄ F_d
//! ```
//!
//! ([`AugmentedObject::motion_force_decoupling_force`]). F_s, the wrench the object exerts on
//! the environment at x, comes with the reference ([`MultiArmReference::sensed_force`], e.g.
//! from a sensor between object and environment); without it the force loop is open (F_d
//! feed-forward and the damping −k_vf Ω̄ ẋ). Against an environment that returns −F_d,
//! ẍ = Ω F*_motion + Ω̄ F*_force exactly (perfect estimates).
//!
//! With [`WrenchDistribution::MinimumEffort`] the object's need is split by
//! [`MinimumEffort`] instead and the internal-force set-point is ignored.
//!
//! **Estimates.** By default the law uses the plant's own dynamics (Λ̂ = Λ, μ̂ = μ, p̂ = p,
//! and ẍ = F* by eq. 8.14). [`MultiArmTracking::with_estimate_rig`] takes every hatted
//! quantity — the arms' Λ̂_i, μ̂_i, p̂_i, Â_i of the posture torques, and the load's Λ̂_L, μ̂_L,
//! p̂_L — from a second rig with the plant's kinematics and other inertias, object or gravity;
//! the object then obeys Λ⊕ ẍ + μ⊕ + p⊕ = Λ̂⊕ F* + μ̂⊕ + p̂⊕ (eq. 8.13 with hats), the internal
//! forces stay zero-resultant whatever the estimates.

use nalgebra::{DVector, Vector3, Vector6};

use super::augmented::AugmentedObject;
use super::distribution::MinimumEffort;
use super::estimate::EstimateRig;
use super::rig::{MultiArmRig, RigData};
use super::virtual_linkage::VirtualLinkage;
use crate::controller::{ControlInput, Controller};
use crate::error::{check_len, check_vector};
use crate::operational::controllers::{
    ForceGains, OperationalState, OrientationErrorKind, ServoGains, TrackingCommand,
    tracking_acceleration,
};
use crate::operational::reference::PoseReference;
use crate::operational::selection::SelectionMatrices;
use crate::redundancy::PostureTask;
use crate::{OscError, Result};

/// How the wrench the object needs is split among the arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WrenchDistribution {
    /// G⁻¹ of the virtual linkage with the commanded internal forces (2 to 4 arms).
    #[default]
    VirtualLinkage,
    /// Minimum total actuator effort ([`MinimumEffort`]); internal forces not controlled.
    MinimumEffort,
}

/// The reference of [`MultiArmTracking`]: the object's pose trajectory sample and the
/// internal-force set-point [t_d; m_d] of the virtual linkage (6N − 6 numbers, in the order
/// of [`VirtualLinkage`]: tensions, then internal moments).
#[derive(Debug, Clone, PartialEq)]
pub struct MultiArmReference {
    /// x_d, ẋ_d, ẍ_d, R_d, ω_d, ω̇_d of the operational point.
    pub pose: PoseReference,
    /// [t_d; m_d] (6N − 6).
    pub internal_forces: DVector<f64>,
    /// F_d, the desired wrench of the object on the environment at x (world axes [f; n]); used
    /// in the force-controlled directions Ω̄ only ([`MultiArmTracking::with_force_control`]).
    pub force: Vector6<f64>,
    /// F_s, the sensed wrench of the object on the environment at x, if measured: closes the
    /// force loop (−k_f Ω̄ (F_s − F_d)).
    pub sensed_force: Option<Vector6<f64>>,
}

impl MultiArmReference {
    /// `pose` with zero internal forces for `arms` arms.
    pub fn new(pose: PoseReference, arms: usize) -> Self {
        Self {
            pose,
            internal_forces: DVector::zeros((6 * arms).saturating_sub(6)),
            force: Vector6::zeros(),
            sensed_force: None,
        }
    }
}

/// Object trajectory tracking with internal-force control by N arms (module docs).
#[derive(Debug, Clone)]
pub struct MultiArmTracking {
    augmented: AugmentedObject,
    estimate: Option<EstimateRig>,
    force_control: Option<(SelectionMatrices, ForceGains)>,
    linkage: Option<VirtualLinkage>,
    effort: MinimumEffort,
    distribution: WrenchDistribution,
    translation: ServoGains,
    rotation: ServoGains,
    orientation_error: OrientationErrorKind,
    postures: Vec<Option<PostureTask>>,
    grasp_points: Vec<Vector3<f64>>,
    grasp_wrenches: DVector<f64>,
    arm_forces: Vec<Vector6<f64>>,
    posture_torques: Vec<DVector<f64>>,
    command: TrackingCommand,
    errors: [f64; 6],
}

impl MultiArmTracking {
    /// The controller for `rig` with the servo gains of the object's translation and rotation.
    ///
    /// Errors: as [`AugmentedObject::new`]; [`OscError::InvalidArgument`] for
    /// [`WrenchDistribution::VirtualLinkage`] with other than 2, 3 or 4 arms.
    pub fn new(
        rig: &MultiArmRig,
        translation: ServoGains,
        rotation: ServoGains,
        distribution: WrenchDistribution,
    ) -> Result<Self> {
        let n = rig.arm_count();
        let linkage = match distribution {
            WrenchDistribution::VirtualLinkage => Some(VirtualLinkage::new(n)?),
            WrenchDistribution::MinimumEffort => None,
        };
        Ok(Self {
            augmented: AugmentedObject::new(rig)?,
            estimate: None,
            force_control: None,
            linkage,
            effort: MinimumEffort::new(n),
            distribution,
            translation,
            rotation,
            orientation_error: OrientationErrorKind::default(),
            postures: vec![None; n],
            grasp_points: vec![Vector3::zeros(); n],
            grasp_wrenches: DVector::zeros(6 * n),
            arm_forces: vec![Vector6::zeros(); n],
            posture_torques: rig
                .arms()
                .iter()
                .map(|a| DVector::zeros(a.model.dof()))
                .collect(),
            command: TrackingCommand::default(),
            errors: [0.0; 6],
        })
    }

    /// The same with another orientation error δΦ.
    pub fn with_orientation_error(mut self, kind: OrientationErrorKind) -> Self {
        self.orientation_error = kind;
        self
    }

    /// Takes every dynamic estimate of the law (Λ̂_i, μ̂_i, p̂_i, Â_i of each arm and Λ̂_L, μ̂_L,
    /// p̂_L of the object) from `estimate`, a rig with the kinematics of `rig` (the plant) and
    /// other dynamic parameters, e.g. arms from [`crate::Model::map_inertias`], another object
    /// inertia or gravity (module docs). The `data` passed to [`Controller::torque`] is then
    /// not used: the estimate rig has its own workspace.
    ///
    /// Errors: [`OscError::InvalidArgument`] if the kinematics differ (number of arms, an arm's
    /// tree, joints or frames, a base placement or a grasp).
    pub fn with_estimate_rig(mut self, rig: &MultiArmRig, estimate: MultiArmRig) -> Result<Self> {
        self.estimate = Some(EstimateRig::new(rig, estimate)?);
        Ok(self)
    }

    /// Motion/force control of the object (module docs): `selection` (Ω, Ω̄ in world axes, e.g.
    /// [`SelectionMatrices::from_frames`]) and the force-loop gains k_f, k_vf.
    pub fn with_force_control(mut self, selection: SelectionMatrices, gains: ForceGains) -> Self {
        self.force_control = Some((selection, gains));
        self
    }

    /// The estimate rig, if one is held.
    pub fn estimate_rig(&self) -> Option<&MultiArmRig> {
        self.estimate.as_ref().map(|e| &e.rig)
    }

    /// A posture task in arm `i`'s null space (eq. 8.21, Γ_i0 = A_i q̈_i0).
    ///
    /// Errors: [`OscError::IndexOutOfRange`] for an arm that does not exist,
    /// [`OscError::DimensionMismatch`] for a posture of another number of joints.
    pub fn set_posture(&mut self, i: usize, posture: Option<PostureTask>) -> Result<()> {
        let len = self.postures.len();
        if i >= len {
            return Err(OscError::IndexOutOfRange {
                kind: "arm",
                index: i,
                len,
            });
        }
        if let Some(p) = &posture {
            p.check_dof(self.posture_torques[i].len())?;
        }
        self.postures[i] = posture;
        Ok(())
    }

    /// The augmented-object model of the last step.
    pub fn augmented(&self) -> &AugmentedObject {
        &self.augmented
    }

    /// The virtual linkage of the last step (`None` for minimum-effort distribution).
    pub fn linkage(&self) -> Option<&VirtualLinkage> {
        self.linkage.as_ref()
    }

    /// The commanded grasp wrenches [h_1; …; h_N] of the last step (moments about p_i).
    pub fn grasp_wrenches(&self) -> &DVector<f64> {
        &self.grasp_wrenches
    }

    /// F_i, arm `i`'s operational force at x (world axes) of the last step.
    pub fn arm_force(&self, i: usize) -> &Vector6<f64> {
        &self.arm_forces[i]
    }

    /// F* and the tracking errors of the last step.
    pub fn last_command(&self) -> &TrackingCommand {
        &self.command
    }
}

impl Controller for MultiArmTracking {
    type System = MultiArmRig;
    type Reference = MultiArmReference;

    fn torque(
        &mut self,
        rig: &MultiArmRig,
        data: &mut RigData,
        input: &ControlInput<'_>,
        reference: &MultiArmReference,
        out: &mut [f64],
    ) -> Result<()> {
        input.check(rig.dof())?;
        check_len("out", out, rig.dof())?;
        let n_arms = rig.arm_count();
        if self.distribution == WrenchDistribution::VirtualLinkage {
            check_vector(
                "internal_forces",
                reference.internal_forces.as_slice(),
                6 * n_arms - 6,
            )?;
        }
        let (rig, data) = EstimateRig::select(&mut self.estimate, rig, data);
        let aug = &mut self.augmented;
        aug.update(rig, data, input.q, input.qd)?;
        let pose = aug.pose();
        let twist = aug.twist();
        let state = OperationalState {
            position: pose.translation,
            rotation: pose.rotation,
            linear_velocity: twist.fixed_rows::<3>(0).into_owned(),
            angular_velocity: twist.fixed_rows::<3>(3).into_owned(),
        };
        self.command = tracking_acceleration(
            &state,
            &reference.pose,
            &self.translation,
            &self.rotation,
            self.orientation_error,
        )?;
        self.errors = self.command.errors();
        let mut f_star = self.command.acceleration;
        let mut contact = Vector6::zeros();
        if let Some((selection, gains)) = &self.force_control {
            check_vector("force", reference.force.as_slice(), 6)?;
            let mut force_error = Vector6::zeros();
            if let Some(sensed) = &reference.sensed_force {
                check_vector("sensed_force", sensed.as_slice(), 6)?;
                force_error = sensed - reference.force;
            }
            let f_star_force = -gains.kf() * force_error - gains.kvf() * twist;
            f_star = selection.motion_part(&f_star) + selection.force_part(&f_star_force);
            contact = selection.force_part(&reference.force);
        }
        let need = aug.load_inertia() * f_star
            + aug.load_coriolis_centrifugal_force()
            + aug.load_gravity_force()
            + contact;
        let x = pose.translation;
        match self.distribution {
            WrenchDistribution::VirtualLinkage => {
                // Built by `new` for this distribution.
                let Some(linkage) = self.linkage.as_mut() else {
                    return Err(OscError::InvalidArgument {
                        argument: "distribution",
                        reason: "the controller has no virtual linkage".into(),
                    });
                };
                for (i, p) in self.grasp_points.iter_mut().enumerate() {
                    *p = *aug.grasp_point(i);
                }
                linkage.update(&self.grasp_points, &x)?;
                linkage.grasp_wrenches(
                    &need,
                    reference.internal_forces.as_slice(),
                    self.grasp_wrenches.as_mut_slice(),
                )?;
                for (i, f_i) in self.arm_forces.iter_mut().enumerate() {
                    let h = self.grasp_wrenches.fixed_rows::<6>(6 * i);
                    let f = h.fixed_rows::<3>(0).into_owned();
                    let n = h.fixed_rows::<3>(3) + (self.grasp_points[i] - x).cross(&f);
                    *f_i = Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
                }
            }
            WrenchDistribution::MinimumEffort => {
                let forces = self
                    .effort
                    .distribute((0..n_arms).map(|i| aug.arm_jacobian(i)), &need)?;
                self.arm_forces.copy_from_slice(forces);
                for (i, f) in forces.iter().enumerate() {
                    let p = *aug.grasp_point(i);
                    let fl = f.fixed_rows::<3>(0).into_owned();
                    let n = f.fixed_rows::<3>(3) - (p - x).cross(&fl);
                    let mut h = self.grasp_wrenches.fixed_rows_mut::<6>(6 * i);
                    h.fixed_rows_mut::<3>(0).copy_from(&fl);
                    h.fixed_rows_mut::<3>(3).copy_from(&n);
                }
            }
        }
        for i in 0..n_arms {
            let f_i = aug.arm_inertia(i) * f_star
                + aug.arm_coriolis_centrifugal_force(i)
                + aug.arm_gravity_force(i)
                + self.arm_forces[i];
            self.arm_forces[i] = f_i;
            let range = rig.joint_range(i);
            let out_i = &mut out[range.clone()];
            aug.arm_torque(i, &f_i, out_i)?;
            if let Some(posture) = self.postures[i].as_mut() {
                let qdd0 = posture.acceleration(&input.q[range.clone()], &input.qd[range])?;
                let a = &data.arms[i].joint_space.mass_matrix;
                let g0 = &mut self.posture_torques[i];
                for (r, g) in g0.iter_mut().enumerate() {
                    *g = (0..qdd0.len()).map(|c| a[(r, c)] * qdd0[c]).sum();
                }
                aug.arm_dynamics(i)
                    .add_null_space_torque(g0.as_slice(), out_i)?;
            }
        }
        Ok(())
    }

    fn task_error(&self) -> &[f64] {
        &self.errors
    }
}
