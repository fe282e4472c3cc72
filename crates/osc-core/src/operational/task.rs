use nalgebra::{Matrix6, SMatrix, Vector6};

use crate::kinematics::jacobian::fill_point_jacobian;
use crate::kinematics::jacobian_dot::frame_bias_acceleration;
use crate::{Data, FrameId, Model, OscError, Result};

/// The directions of an operational frame that a task controls: the task Jacobian is
/// J = S J0 with S an m × 6 matrix of orthonormal rows acting on [v; ω] in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaskSelection {
    /// Position and orientation, m = 6 (J = J0).
    Pose,
    /// Position only, m = 3 (the v rows of J0).
    Position,
    /// Orientation only, m = 3 (the ω rows of J0).
    Orientation,
    /// Any m ≤ 6 orthonormal directions of [v; ω] (rows of `rows`, first `count` used).
    Directions {
        rows: SMatrix<f64, 6, 6>,
        count: usize,
    },
}

impl TaskSelection {
    /// Task dimension m.
    pub fn dim(&self) -> usize {
        match self {
            TaskSelection::Pose => 6,
            TaskSelection::Position | TaskSelection::Orientation => 3,
            TaskSelection::Directions { count, .. } => *count,
        }
    }

    /// A task along the given directions of [v; ω] (1 to 6 of them, orthonormal to 1e-9).
    pub fn directions(directions: &[Vector6<f64>]) -> Result<Self> {
        let count = directions.len();
        if count == 0 || count > 6 {
            return Err(OscError::InvalidArgument {
                argument: "directions",
                reason: format!("a task has 1 to 6 directions, got {count}"),
            });
        }
        let mut rows = SMatrix::<f64, 6, 6>::zeros();
        for (i, d) in directions.iter().enumerate() {
            if d.iter().any(|v| !v.is_finite()) {
                return Err(OscError::NonFinite {
                    argument: "directions",
                    index: i,
                });
            }
            rows.set_row(i, &d.transpose());
        }
        let gram = rows.rows(0, count) * rows.rows(0, count).transpose();
        let off = (gram - nalgebra::DMatrix::<f64>::identity(count, count)).amax();
        if off > 1e-9 {
            return Err(OscError::InvalidArgument {
                argument: "directions",
                reason: "task directions must be orthonormal".into(),
            });
        }
        Ok(TaskSelection::Directions { rows, count })
    }

    /// The task of the motion directions selected by a generalized specification matrix Ω
    /// (eq. 4.39): an orthonormal basis of the range of Ω (a symmetric projector), so that the
    /// task Jacobian is full rank where Ω J0 is not.
    pub fn from_specification(omega: &Matrix6<f64>) -> Result<Self> {
        if omega.iter().any(|v| !v.is_finite()) {
            return Err(OscError::NonFinite {
                argument: "omega",
                index: 0,
            });
        }
        let sym = (omega + omega.transpose()) * 0.5;
        if (omega - sym).amax() > 1e-9 || (sym * sym - sym).amax() > 1e-9 {
            return Err(OscError::InvalidArgument {
                argument: "omega",
                reason: "a specification matrix must be a symmetric projector".into(),
            });
        }
        let eig = crate::eigen::symmetric_eigen("omega", &sym)?;
        let directions: Vec<Vector6<f64>> = (0..6)
            .filter(|&i| eig.eigenvalues[i] > 0.5)
            .map(|i| eig.eigenvectors.column(i).into_owned())
            .collect();
        Self::directions(&directions)
    }

    /// The selection matrix S (m × 6), written into the top rows of a 6 × 6 matrix.
    pub fn matrix(&self) -> SMatrix<f64, 6, 6> {
        match self {
            TaskSelection::Pose => SMatrix::identity(),
            TaskSelection::Position => {
                let mut s = SMatrix::<f64, 6, 6>::zeros();
                s.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
                s
            }
            TaskSelection::Orientation => {
                let mut s = SMatrix::<f64, 6, 6>::zeros();
                s.fixed_view_mut::<3, 3>(0, 3).fill_with_identity();
                s
            }
            TaskSelection::Directions { rows, .. } => *rows,
        }
    }

    /// Row `i` of S applied to a [v; ω] 6-vector.
    #[inline]
    pub(crate) fn select(&self, i: usize, x: &[f64]) -> f64 {
        match self {
            TaskSelection::Pose => x[i],
            TaskSelection::Position => x[i],
            TaskSelection::Orientation => x[i + 3],
            TaskSelection::Directions { rows, .. } => (0..6).map(|k| rows[(i, k)] * x[k]).sum(),
        }
    }
}

/// An operational task: a frame of the model and the directions of it that are controlled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Task {
    pub frame: FrameId,
    pub selection: TaskSelection,
}

impl Task {
    /// A task on the frame called `frame`.
    pub fn new(model: &Model, frame: &str, selection: TaskSelection) -> Result<Self> {
        Ok(Self {
            frame: model.frame_id(frame)?,
            selection,
        })
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.selection.dim()
    }

    /// J = S J0 (m × n, column-major, into `jacobian`) and J̇q̇ = S J̇0q̇ (into the first m entries
    /// of `bias_acceleration`, eq. 4.8) from the kinematic state and the joint-space model in
    /// `data` (the RNEA accelerations with base acceleration −g, which is removed). J0 goes to
    /// `basic_jacobian` (6 × n, column-major) unless S = I, where it is written to `jacobian`
    /// directly. The step shared by [`super::TaskDynamics::update`] and the task hierarchy.
    pub(crate) fn fill_jacobian_and_bias(
        &self,
        model: &Model,
        data: &Data,
        basic_jacobian: &mut [f64],
        jacobian: &mut [f64],
        bias_acceleration: &mut [f64],
    ) -> Result<()> {
        let frame = self.frame;
        let body = model.frame(frame)?.body;
        let point = data.frame_poses[frame.0].translation;
        let selection = &self.selection;
        let m = self.dim();
        if let TaskSelection::Pose = selection {
            fill_point_jacobian(model, &data.body_poses, body, &point, jacobian);
        } else {
            // Column by column (both column-major: column c of J0 is j0[6c..6c + 6]).
            fill_point_jacobian(model, &data.body_poses, body, &point, basic_jacobian);
            let j0 = &*basic_jacobian;
            match selection {
                TaskSelection::Position | TaskSelection::Orientation => {
                    let offset = if matches!(selection, TaskSelection::Position) {
                        0
                    } else {
                        3
                    };
                    for (o, col) in jacobian.chunks_exact_mut(3).zip(j0.chunks_exact(6)) {
                        o.copy_from_slice(&col[offset..offset + 3]);
                    }
                }
                _ => {
                    for (o, col) in jacobian.chunks_exact_mut(m).zip(j0.chunks_exact(6)) {
                        for (r, v) in o.iter_mut().enumerate() {
                            *v = selection.select(r, col);
                        }
                    }
                }
            }
        }
        let js = &data.joint_space;
        let h0 = frame_bias_acceleration(
            model,
            &data.body_poses,
            &js.velocities,
            &js.accelerations,
            frame,
            true,
        );
        for (r, b) in bias_acceleration.iter_mut().enumerate().take(m) {
            *b = selection.select(r, h0.as_slice());
        }
        Ok(())
    }
}
