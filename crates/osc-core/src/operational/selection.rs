//! Generalized selection matrices Ω and Ω̄ (§4.4.1, eq. 4.35–4.40).
//!
//! A fine-motion task is described in a task frame R_F for forces/translations and a task
//! frame R_M for moments/rotations. Along each axis of R_F the task specifies either free motion
//! (σ = 1) or force control (σ = 0); the same for rotations about the axes of R_M. The motion
//! specification matrices Σ_F = diag(σ_Fx, σ_Fy, σ_Fz) (eq. 4.35) and Σ_M (eq. 4.37) and their
//! complements Σ̄ = I₃ − Σ (eq. 4.36, 4.38) are brought back to the base frame R0, where the
//! models live, giving the 6×6 generalized task specification matrices
//!
//! ```text
//! Ω = diag(S_Fᵀ Σ_F S_F, S_Mᵀ Σ_M S_M)   (eq. 4.39),
//! Ω̄ = diag(S_Fᵀ Σ̄_F S_F, S_Mᵀ Σ̄_M S_M)  (eq. 4.40),
//! ```
//!
//! acting on 6-vectors (linear part first, like (𝓕; 𝓜) of eq. 4.46 and (v; ω) of eq. 4.43)
//! expressed in R0. Ω selects the motion-controlled directions, Ω̄ the force-controlled ones.
//!
//! ## Rotation convention
//!
//! In the notes S_F "transforms a vector from R0 to R_F": it is the transpose of the task
//! frame's orientation. This API takes the orientation itself: the rotation matrix R_F whose
//! columns are the task axes x_F, y_F, z_F (expressed in R0 for a frame fixed in the base, in
//! end-effector coordinates for a frame attached to the end effector). Then S_F = R_Fᵀ and
//!
//! ```text
//! Ω = diag(R_F Σ_F R_Fᵀ, R_M Σ_M R_Mᵀ) = diag(Σ_{i: σ_Fi = 1} f_i f_iᵀ, Σ_{i: σ_Mi = 1} m_i m_iᵀ),
//! ```
//!
//! with f_i, m_i the columns of R_F, R_M in R0: orthogonal projectors onto the free axes.
//! Hence Ω + Ω̄ = I₆, ΩΩ̄ = 0, Ω² = Ω, Ω̄² = Ω̄ and both are symmetric.
//!
//! For a task frame attached to the end effector (notes: "for tasks specified with respect to
//! the end-effector coordinate frame") the frame in R0 is R R_F, with R the current
//! end-effector rotation, so Ω changes with the configuration; [`TaskFrameSelection::matrices`]
//! takes R for that reason.

use nalgebra::{Matrix3, Matrix6, Vector6};

use crate::Result;
use crate::spatial::representation::{ROTATION_TOLERANCE, check_rotation};

/// The binary specification matrix Σ = diag(σx, σy, σz) of eq. 4.35 (forces) or eq. 4.37
/// (moments): σ_i = 1 (`true`) where free motion (free rotation) is specified along (about) task
/// axis i, 0 where force (moment) is controlled.
pub fn specification_matrix(free: [bool; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| if i == j && free[i] { 1.0 } else { 0.0 })
}

/// The complementary specification matrix Σ̄ = I₃ − Σ of eq. 4.36 (forces) or eq. 4.38
/// (moments): 1 along the force-controlled (moment-controlled) task axes.
pub fn complementary_specification_matrix(free: [bool; 3]) -> Matrix3<f64> {
    specification_matrix(free.map(|f| !f))
}

/// R Σ Rᵀ = Σ_{i: selected_i} r_i r_iᵀ for the columns r_i of `frame`: symmetric by construction.
fn projector(frame: &Matrix3<f64>, selected: [bool; 3]) -> Matrix3<f64> {
    let mut p = Matrix3::zeros();
    for (i, _) in selected.iter().enumerate().filter(|(_, s)| **s) {
        let axis = frame.column(i);
        p += axis * axis.transpose();
    }
    p
}

/// The pair of generalized task specification matrices (Ω, Ω̄) of eq. 4.39–4.40 in the base
/// frame R0, for 6-vectors with the linear part first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectionMatrices {
    /// Ω (eq. 4.39): projector onto the motion-controlled directions.
    pub omega: Matrix6<f64>,
    /// Ω̄ (eq. 4.40): projector onto the force-controlled directions.
    pub omega_bar: Matrix6<f64>,
}

impl SelectionMatrices {
    /// Ω = I₆, Ω̄ = 0: free motion in all six directions (no force control).
    pub fn free_motion() -> Self {
        Self {
            omega: Matrix6::identity(),
            omega_bar: Matrix6::zeros(),
        }
    }

    /// Ω = diag(R_F Σ_F R_Fᵀ, R_M Σ_M R_Mᵀ) and Ω̄ = diag(R_F Σ̄_F R_Fᵀ, R_M Σ̄_M R_Mᵀ)
    /// (eq. 4.39–4.40 with S = Rᵀ).
    ///
    /// `force_frame` R_F and `moment_frame` R_M are the task frames in R0 (columns = task axes);
    /// `motion_axes[i]` is σ_Fi (true: free translation along axis i of R_F, false: force
    /// control), `rotation_axes[i]` is σ_Mi (true: free rotation about axis i of R_M, false:
    /// moment control).
    ///
    /// Errors: [`OscError::NonFinite`](crate::OscError::NonFinite),
    /// [`OscError::InvalidArgument`](crate::OscError::InvalidArgument) if a frame is not a
    /// rotation matrix within [`ROTATION_TOLERANCE`].
    pub fn from_frames(
        force_frame: &Matrix3<f64>,
        motion_axes: [bool; 3],
        moment_frame: &Matrix3<f64>,
        rotation_axes: [bool; 3],
    ) -> Result<Self> {
        check_rotation("force_frame", force_frame, ROTATION_TOLERANCE)?;
        check_rotation("moment_frame", moment_frame, ROTATION_TOLERANCE)?;
        let mut omega = Matrix6::zeros();
        let mut omega_bar = Matrix6::zeros();
        omega
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&projector(force_frame, motion_axes));
        omega
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&projector(moment_frame, rotation_axes));
        omega_bar
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&projector(force_frame, motion_axes.map(|f| !f)));
        omega_bar
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&projector(moment_frame, rotation_axes.map(|f| !f)));
        Ok(Self { omega, omega_bar })
    }

    /// Ω x: the motion-controlled part of a 6-vector given in R0 (linear part first).
    #[inline]
    pub fn motion_part(&self, x: &Vector6<f64>) -> Vector6<f64> {
        self.omega * x
    }

    /// Ω̄ x: the force-controlled part of a 6-vector given in R0 (linear part first).
    #[inline]
    pub fn force_part(&self, x: &Vector6<f64>) -> Vector6<f64> {
        self.omega_bar * x
    }
}

/// Where a task frame is attached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TaskFrameAttachment {
    /// Fixed in the base: the task frame orientations are given in R0 and Ω is constant.
    #[default]
    Base,
    /// Attached to the end effector: the task frame orientations are given in end-effector
    /// coordinates, and in R0 they are R R_F, R R_M for the current end-effector rotation R.
    EndEffector,
}

/// A motion/force task specification (§4.4.1): the task frames R_F (forces/translations) and
/// R_M (moments/rotations), the free axes σ_F, σ_M, and where the frames are attached.
///
/// Built once (the frames are checked then); [`TaskFrameSelection::matrices`] gives (Ω, Ω̄) in
/// R0 for the current end-effector rotation, without allocating.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskFrameSelection {
    attachment: TaskFrameAttachment,
    force_frame: Matrix3<f64>,
    motion_axes: [bool; 3],
    moment_frame: Matrix3<f64>,
    rotation_axes: [bool; 3],
}

impl Default for TaskFrameSelection {
    fn default() -> Self {
        Self::free_motion()
    }
}

impl TaskFrameSelection {
    /// Free motion in all six directions (Ω = I₆), frames fixed in the base.
    pub fn free_motion() -> Self {
        Self {
            attachment: TaskFrameAttachment::Base,
            force_frame: Matrix3::identity(),
            motion_axes: [true; 3],
            moment_frame: Matrix3::identity(),
            rotation_axes: [true; 3],
        }
    }

    /// A task with force frame `force_frame` (R_F, columns = task axes) and free translation
    /// axes `motion_axes` (σ_F, eq. 4.35), moment frame `moment_frame` (R_M) and free rotation
    /// axes `rotation_axes` (σ_M, eq. 4.37). The frames are expressed in R0 for
    /// [`TaskFrameAttachment::Base`], in end-effector coordinates for
    /// [`TaskFrameAttachment::EndEffector`].
    ///
    /// Errors: [`OscError::NonFinite`](crate::OscError::NonFinite),
    /// [`OscError::InvalidArgument`](crate::OscError::InvalidArgument) if a frame is not a
    /// rotation matrix within [`ROTATION_TOLERANCE`].
    pub fn new(
        attachment: TaskFrameAttachment,
        force_frame: &Matrix3<f64>,
        motion_axes: [bool; 3],
        moment_frame: &Matrix3<f64>,
        rotation_axes: [bool; 3],
    ) -> Result<Self> {
        check_rotation("force_frame", force_frame, ROTATION_TOLERANCE)?;
        check_rotation("moment_frame", moment_frame, ROTATION_TOLERANCE)?;
        Ok(Self {
            attachment,
            force_frame: *force_frame,
            motion_axes,
            moment_frame: *moment_frame,
            rotation_axes,
        })
    }

    /// A task whose force and moment frames coincide (the common case, §4.4.1): R_F = R_M =
    /// `frame`.
    ///
    /// Errors: as [`TaskFrameSelection::new`].
    pub fn with_common_frame(
        attachment: TaskFrameAttachment,
        frame: &Matrix3<f64>,
        motion_axes: [bool; 3],
        rotation_axes: [bool; 3],
    ) -> Result<Self> {
        Self::new(attachment, frame, motion_axes, frame, rotation_axes)
    }

    /// Where the task frames are attached.
    #[inline]
    pub fn attachment(&self) -> TaskFrameAttachment {
        self.attachment
    }

    /// R_F as given (in R0 or in end-effector coordinates, see [`Self::attachment`]).
    #[inline]
    pub fn force_frame(&self) -> &Matrix3<f64> {
        &self.force_frame
    }

    /// R_M as given (in R0 or in end-effector coordinates, see [`Self::attachment`]).
    #[inline]
    pub fn moment_frame(&self) -> &Matrix3<f64> {
        &self.moment_frame
    }

    /// σ_F: `true` for the task axes of R_F with free translation.
    #[inline]
    pub fn motion_axes(&self) -> [bool; 3] {
        self.motion_axes
    }

    /// σ_M: `true` for the task axes of R_M with free rotation.
    #[inline]
    pub fn rotation_axes(&self) -> [bool; 3] {
        self.rotation_axes
    }

    /// The task frames (R_F, R_M) expressed in R0 for the end-effector rotation
    /// `end_effector_rotation` R: unchanged for [`TaskFrameAttachment::Base`] (R is then not
    /// used or checked), (R R_F, R R_M) for [`TaskFrameAttachment::EndEffector`].
    ///
    /// Errors: for an end-effector attachment, [`OscError::NonFinite`](crate::OscError::NonFinite)
    /// and [`OscError::InvalidArgument`](crate::OscError::InvalidArgument) if R is not a
    /// rotation matrix within [`ROTATION_TOLERANCE`].
    pub fn frames_in_base(
        &self,
        end_effector_rotation: &Matrix3<f64>,
    ) -> Result<(Matrix3<f64>, Matrix3<f64>)> {
        match self.attachment {
            TaskFrameAttachment::Base => Ok((self.force_frame, self.moment_frame)),
            TaskFrameAttachment::EndEffector => {
                check_rotation(
                    "end_effector_rotation",
                    end_effector_rotation,
                    ROTATION_TOLERANCE,
                )?;
                Ok((
                    end_effector_rotation * self.force_frame,
                    end_effector_rotation * self.moment_frame,
                ))
            }
        }
    }

    /// (Ω, Ω̄) of eq. 4.39–4.40 in R0 for the end-effector rotation `end_effector_rotation`
    /// (ignored for frames fixed in the base): Ω = diag(R_F⁰ Σ_F R_F⁰ᵀ, R_M⁰ Σ_M R_M⁰ᵀ) with
    /// R_F⁰, R_M⁰ from [`Self::frames_in_base`].
    ///
    /// Errors: as [`Self::frames_in_base`].
    pub fn matrices(&self, end_effector_rotation: &Matrix3<f64>) -> Result<SelectionMatrices> {
        let (force_frame, moment_frame) = self.frames_in_base(end_effector_rotation)?;
        SelectionMatrices::from_frames(
            &force_frame,
            self.motion_axes,
            &moment_frame,
            self.rotation_axes,
        )
    }
}
