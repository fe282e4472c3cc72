//! [`MacroMini`]: the split of a model into macro and mini, and the decomposition
//! Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C of eq. 7.7 from the LᵀDL factor (derivation in the module docs).

use nalgebra::{DMatrix, Dyn, Matrix3, Matrix6, Matrix6xX, MatrixView, U1, U6, Vector3, Vector6};

use crate::kinematics::forward::pose_of_frame;
use crate::kinematics::jacobian::fill_point_jacobian;
use crate::operational::{Task, TaskSelection, cholesky_inverse};
use crate::spatial::skew;
use crate::{Data, Model, OscError, Result};

/// An m × m view into a 6 × 6 buffer.
type SquareView<'a> = MatrixView<'a, f64, Dyn, Dyn, U1, U6>;

/// The linear or the angular block of a pose task (eq. 7.14, 7.17).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperationalBlock {
    /// J_v = [I 0] J0 (eq. 7.14): Λ_v, effective masses m_u.
    Linear,
    /// J_ω = [0 I] J0 (eq. 7.17): Λ_ω, effective inertias I_u.
    Angular,
}

/// The decomposition of eq. 7.15–7.16 for one 3 × 3 block of a pose task:
/// Λ_v⁻¹ = Λ_m(v)⁻¹ + Λ̄_C(v) with Λ̄_C(v) = [I 0] Λ̄_C [I 0]ᵀ (and likewise for ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockDecomposition {
    /// Λ_v⁻¹ = J_v A⁻¹ J_vᵀ, the block of Λ0⁻¹.
    pub inertia_inverse: Matrix3<f64>,
    /// Λ_m(v)⁻¹ = J_m(v) A_m⁻¹ J_m(v)ᵀ, the block of Λ_m⁻¹.
    pub mini_inertia_inverse: Matrix3<f64>,
    /// Λ̄_C(v), the block of Λ̄_C (eq. 7.16), non-negative definite.
    pub coupling_inertia_inverse: Matrix3<f64>,
    /// Λ_v (`None` where Λ_v⁻¹ is singular to working precision).
    pub inertia: Option<Matrix3<f64>>,
    /// Λ_m(v) (`None` where Λ_m(v)⁻¹ is singular to working precision: a singularity of the
    /// mini along this block).
    pub mini_inertia: Option<Matrix3<f64>>,
}

/// A model split into a macro-manipulator (joints 0 .. n_M) and a mini-manipulator (joints
/// n_M .. n) for one operational task (§7.1–7.2), with the workspace of the decomposition.
///
/// R_M is the frame of the macro's last link: the body the first mini joint is mounted on
/// (the parent of joint n_M). Usage per cycle: [`crate::dynamics::update_joint_space_model`],
/// then [`MacroMini::update`], which only reads `data` and does not allocate.
///
/// ```
/// use osc_core::dynamics::update_joint_space_model;
/// use osc_core::macro_mini::{MacroMini, ThreeDofExample};
/// use osc_core::operational::{Task, TaskSelection};
/// use nalgebra::Vector6;
///
/// let model = ThreeDofExample::new(1.0, 2.0, 1.0).unwrap().model().unwrap();
/// let plane = TaskSelection::directions(&[Vector6::x(), Vector6::y()]).unwrap();
/// let task = Task::new(&model, "ee", plane).unwrap();
/// let mut mm = MacroMini::new(&model, 1, task).unwrap();
/// let mut data = model.create_data();
/// update_joint_space_model(&model, &mut data, &[0.0, 0.5, 0.5], &[0.0; 3]).unwrap();
/// mm.update(&model, &data).unwrap();
/// // Λ_m(0) = diag(m2 + m3, m3) = diag(3, 1); Λ0(1) = diag(m3 + m2 η, m3), η = 0.75.
/// let lm = mm.mini_inertia().unwrap();
/// assert!((lm[(0, 0)] - 3.0).abs() < 1e-12 && (lm[(1, 1)] - 1.0).abs() < 1e-12);
/// assert!((mm.inertia().unwrap()[(0, 0)] - 2.5).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct MacroMini {
    task: Task,
    split: usize,
    n: usize,
    m: usize,
    /// The body of R_M (parent of the first mini joint).
    macro_body: usize,
    velocity_transformation: Matrix6<f64>,
    macro_rotation: Matrix3<f64>,
    /// J_M(0), 6 × n_M.
    macro_jacobian: Matrix6xX<f64>,
    /// J_m(0), 6 × n_m.
    mini_jacobian: Matrix6xX<f64>,
    /// [V J_M, J_m], 6 × n.
    basic_jacobian: Matrix6xX<f64>,
    /// J = S J0 (m × n).
    jacobian: DMatrix<f64>,
    /// 6 × n scratch of the point Jacobians.
    point_jacobian: Matrix6xX<f64>,
    /// Rows of Y = L⁻ᵀ Jᵀ (padded to 6).
    half_solve: Vec<Vector6<f64>>,
    mini_mass_matrix: DMatrix<f64>,
    inertia_inverse: Matrix6<f64>,
    mini_inertia_inverse: Matrix6<f64>,
    coupling_inertia_inverse: Matrix6<f64>,
    inertia: Option<Matrix6<f64>>,
    mini_inertia: Option<Matrix6<f64>>,
}

impl MacroMini {
    /// Splits `model` before joint `split_joint` (= n_M: joints 0 .. n_M are the macro, the
    /// rest the mini) for `task`.
    ///
    /// Errors ([`OscError::InvalidArgument`] naming `split_joint` unless stated): n_M = 0 (the
    /// macro needs a degree of freedom, eq. 7.1); `split_joint ≥ n`
    /// ([`OscError::IndexOutOfRange`]); n_m < m (eq. 7.1: the mini must span the task, e.g. a
    /// 3-dof mini with a pose task); a first mini joint mounted on the fixed base; a joint
    /// after the split that is not carried by the first mini joint (a tree whose mini is not
    /// one subtree); a task frame that the mini does not carry.
    pub fn new(model: &Model, split_joint: usize, task: Task) -> Result<Self> {
        let frame = model.frame(task.frame)?;
        let (n, m) = (model.dof(), task.dim());
        let invalid = |reason: String| OscError::InvalidArgument {
            argument: "split_joint",
            reason,
        };
        if split_joint == 0 {
            return Err(invalid(
                "the macro-manipulator needs at least one joint (n_M ≥ 1, eq. 7.1): the split \
                 joint must be ≥ 1"
                    .into(),
            ));
        }
        if split_joint >= n {
            return Err(OscError::IndexOutOfRange {
                kind: "split joint",
                index: split_joint,
                len: n,
            });
        }
        let (n_macro, n_mini) = (split_joint, n - split_joint);
        if n_mini < m {
            return Err(invalid(format!(
                "the mini-manipulator (joints {split_joint}..{n}) has n_m = {n_mini} degrees of \
                 freedom, fewer than the task dimension m = {m}: eq. 7.1 needs n_m ≥ m (a \
                 {n_mini}-dof mini can only span a task of dimension ≤ {n_mini})"
            )));
        }
        let Some(macro_body) = model.parent(split_joint) else {
            return Err(invalid(format!(
                "joint {split_joint} is mounted on the fixed base, so the macro (joints \
                 0..{split_joint}) does not carry the mini"
            )));
        };
        if let Some(k) = (split_joint..n).find(|&k| !model.is_ancestor(split_joint, k)) {
            return Err(invalid(format!(
                "joint {k} is after the split but not carried by joint {split_joint}: the mini \
                 (joints {split_joint}..{n}) must be one subtree"
            )));
        }
        if !frame
            .body
            .is_some_and(|b| model.is_ancestor(split_joint, b))
        {
            return Err(invalid(format!(
                "the task frame `{}` is not carried by the mini (joints {split_joint}..{n})",
                frame.name
            )));
        }
        Ok(Self {
            task,
            split: split_joint,
            n,
            m,
            macro_body,
            velocity_transformation: Matrix6::identity(),
            macro_rotation: Matrix3::identity(),
            macro_jacobian: Matrix6xX::zeros(n_macro),
            mini_jacobian: Matrix6xX::zeros(n_mini),
            basic_jacobian: Matrix6xX::zeros(n),
            jacobian: DMatrix::zeros(m, n),
            point_jacobian: Matrix6xX::zeros(n),
            half_solve: vec![Vector6::zeros(); n],
            mini_mass_matrix: DMatrix::zeros(n_mini, n_mini),
            inertia_inverse: Matrix6::zeros(),
            mini_inertia_inverse: Matrix6::zeros(),
            coupling_inertia_inverse: Matrix6::zeros(),
            inertia: None,
            mini_inertia: None,
        })
    }

    /// Recomputes everything at the state of `data` (the kinematic state and the joint-space
    /// model of [`crate::dynamics::update_joint_space_model`]): V, J_M(0), J_m(0), J0 (eq.
    /// 7.2–7.4), A_m = A22 (Lemma 1), Λ0⁻¹, Λ_m⁻¹, Λ̄_C (eq. 7.7–7.8) and Λ0, Λ_m where they
    /// exist. Reads `data` only; no allocation.
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<()> {
        model.check_data(data)?;
        if model.dof() != self.n {
            return Err(OscError::WorkspaceMismatch {
                model_dof: model.dof(),
                data_dof: self.n,
            });
        }
        let (s, n, m) = (self.split, self.n, self.m);
        // Kinematics (eq. 7.2–7.4): p = p_M + p_m, V = [I −p̂_m; 0 I].
        let frame = model.frame(self.task.frame)?;
        let point = pose_of_frame(model, data, self.task.frame).translation;
        let macro_pose = &data.body_poses[self.macro_body];
        self.macro_rotation = macro_pose.rotation;
        let p_m: Vector3<f64> = point - macro_pose.translation;
        self.velocity_transformation = Matrix6::identity();
        self.velocity_transformation
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-skew(&p_m)));
        // J_M(0): the macro columns of the basic Jacobian of the origin of R_M.
        fill_point_jacobian(
            model,
            &data.body_poses,
            Some(self.macro_body),
            &macro_pose.translation,
            self.point_jacobian.as_mut_slice(),
        );
        self.macro_jacobian
            .copy_from(&self.point_jacobian.columns(0, s));
        // J_m(0): the mini columns of the basic Jacobian of the operational point (they
        // depend on the mini's joints and the point only).
        fill_point_jacobian(
            model,
            &data.body_poses,
            frame.body,
            &point,
            self.point_jacobian.as_mut_slice(),
        );
        self.mini_jacobian
            .copy_from(&self.point_jacobian.columns(s, n - s));
        // J0 = [V J_M, J_m] (eq. 7.3); J = S J0.
        for j in 0..n {
            let col: Vector6<f64> = if j < s {
                self.velocity_transformation * self.macro_jacobian.column(j)
            } else {
                self.mini_jacobian.column(j - s).into_owned()
            };
            self.basic_jacobian.set_column(j, &col);
            let mut row = Vector6::zeros();
            for r in 0..m {
                let v = self.task.selection.select(r, col.as_slice());
                self.jacobian[(r, j)] = v;
                row[r] = v;
            }
            self.half_solve[j] = row;
        }
        // Lemma 1: A_m = A22.
        let js = &data.joint_space;
        self.mini_mass_matrix
            .copy_from(&js.mass_matrix.view((s, s), (n - s, n - s)));
        // Y = L⁻ᵀ Jᵀ; Λ̄_C = Σ_{k<n_M} y_k y_kᵀ / D_k, Λ_m⁻¹ = Σ_{k≥n_M} y_k y_kᵀ / D_k.
        js.ltdl.solve_lt_rows(model, &mut self.half_solve);
        self.coupling_inertia_inverse = Matrix6::zeros();
        self.mini_inertia_inverse = Matrix6::zeros();
        for (k, y) in self.half_solve.iter().enumerate() {
            let target = if k < s {
                &mut self.coupling_inertia_inverse
            } else {
                &mut self.mini_inertia_inverse
            };
            target.ger(1.0 / js.ltdl.diagonal(k), y, y, 1.0);
        }
        // Eq. 7.7.
        self.inertia_inverse = self.mini_inertia_inverse + self.coupling_inertia_inverse;
        self.inertia = exact_inverse(&self.inertia_inverse, m);
        self.mini_inertia = exact_inverse(&self.mini_inertia_inverse, m);
        Ok(())
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// n_M, the first joint of the mini.
    pub fn split_joint(&self) -> usize {
        self.split
    }

    /// n_M, the macro's degrees of freedom.
    pub fn macro_dof(&self) -> usize {
        self.split
    }

    /// n_m, the mini's degrees of freedom.
    pub fn mini_dof(&self) -> usize {
        self.n - self.split
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.m
    }

    /// The body of R_M, the macro's last link (the parent of the first mini joint).
    pub fn macro_body(&self) -> usize {
        self.macro_body
    }

    /// S_M, the rotation of R_M in R0 (eq. 7.2).
    pub fn macro_rotation(&self) -> &Matrix3<f64> {
        &self.macro_rotation
    }

    /// V = [I −p̂_m(0); 0 I] (eq. 7.4), p_m from the origin of R_M to the operational point.
    pub fn velocity_transformation(&self) -> &Matrix6<f64> {
        &self.velocity_transformation
    }

    /// J_M(0) (6 × n_M): the macro's basic Jacobian at the origin of R_M, in R0.
    pub fn macro_jacobian(&self) -> &Matrix6xX<f64> {
        &self.macro_jacobian
    }

    /// J_m(0) (6 × n_m): the mini's basic Jacobian of the operational point, in R0
    /// (= diag(S_M, S_M) times the mini's Jacobian in R_M, eq. 7.2).
    pub fn mini_jacobian(&self) -> &Matrix6xX<f64> {
        &self.mini_jacobian
    }

    /// The composed basic Jacobian J0 = [V J_M(0), J_m(0)] (eq. 7.3), 6 × n.
    pub fn basic_jacobian(&self) -> &Matrix6xX<f64> {
        &self.basic_jacobian
    }

    /// The task Jacobian J = S J0 (m × n).
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }

    /// A_m = A22 (n_m × n_m), the mini's kinetic energy matrix (Lemma 1, eq. 7.5–7.6).
    pub fn mini_mass_matrix(&self) -> &DMatrix<f64> {
        &self.mini_mass_matrix
    }

    /// Λ0⁻¹ = J A⁻¹ Jᵀ (m × m) of the combined system, = Λ_m⁻¹ + Λ̄_C (eq. 7.7).
    pub fn inertia_inverse(&self) -> SquareView<'_> {
        self.inertia_inverse.view((0, 0), (self.m, self.m))
    }

    /// Λ_m(0)⁻¹ = J_m A_m⁻¹ J_mᵀ (m × m), the mini's with the macro locked.
    pub fn mini_inertia_inverse(&self) -> SquareView<'_> {
        self.mini_inertia_inverse.view((0, 0), (self.m, self.m))
    }

    /// Λ̄_C (m × m, eq. 7.8), non-negative definite (Theorem 2).
    pub fn coupling_inertia_inverse(&self) -> SquareView<'_> {
        self.coupling_inertia_inverse.view((0, 0), (self.m, self.m))
    }

    /// Λ0 (m × m), the pseudo kinetic energy matrix of the combined system; an
    /// [`OscError::SingularMatrix`] where Λ0⁻¹ is singular to working precision.
    pub fn inertia(&self) -> Result<SquareView<'_>> {
        self.inertia
            .as_ref()
            .map(|l| l.view((0, 0), (self.m, self.m)))
            .ok_or(OscError::SingularMatrix {
                what: "macro/mini inertia inverse Λ0⁻¹",
            })
    }

    /// Λ_m(0) (m × m), the mini's operational kinetic energy matrix; an
    /// [`OscError::SingularMatrix`] at a singularity of the mini (Λ_m⁻¹ singular).
    pub fn mini_inertia(&self) -> Result<SquareView<'_>> {
        self.mini_inertia
            .as_ref()
            .map(|l| l.view((0, 0), (self.m, self.m)))
            .ok_or(OscError::SingularMatrix {
                what: "mini-manipulator inertia inverse Λ_m⁻¹",
            })
    }

    /// The decomposition of the linear or angular block of a pose task (eq. 7.14–7.17).
    /// [`OscError::InvalidArgument`] for a task other than [`TaskSelection::Pose`] (a position
    /// or orientation task is its own block).
    pub fn block(&self, block: OperationalBlock) -> Result<BlockDecomposition> {
        if !matches!(self.task.selection, TaskSelection::Pose) {
            return Err(OscError::InvalidArgument {
                argument: "block",
                reason: "the linear and angular blocks are those of a pose task (task \
                         \"pose\"); a position or orientation task is its own block"
                    .into(),
            });
        }
        let o = match block {
            OperationalBlock::Linear => 0,
            OperationalBlock::Angular => 3,
        };
        let part = |a: &Matrix6<f64>| -> Matrix3<f64> { a.fixed_view::<3, 3>(o, o).into_owned() };
        let inv3 = |a: &Matrix3<f64>| {
            let mut padded = Matrix6::identity();
            padded.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
            exact_inverse(&padded, 3).map(|l| l.fixed_view::<3, 3>(0, 0).into_owned())
        };
        let inertia_inverse = part(&self.inertia_inverse);
        let mini_inertia_inverse = part(&self.mini_inertia_inverse);
        Ok(BlockDecomposition {
            inertia_inverse,
            mini_inertia_inverse,
            coupling_inertia_inverse: part(&self.coupling_inertia_inverse),
            inertia: inv3(&inertia_inverse),
            mini_inertia: inv3(&mini_inertia_inverse),
        })
    }
}

/// The inverse of the leading m × m block of the symmetric `a` by the Cholesky inverse of
/// [`crate::operational::TaskDynamics`] (fixed-size, no allocation), `None` when it is not
/// positive definite to working precision (a pivot ≤ 0, or 1/(‖a‖_F ‖a⁻¹‖_F) ≤ ε, the test of
/// [`crate::operational::InversionPolicy::Exact`]).
fn exact_inverse(a: &Matrix6<f64>, m: usize) -> Option<Matrix6<f64>> {
    let inverse = cholesky_inverse(a, m)?;
    let norm = |x: &Matrix6<f64>| x.view((0, 0), (m, m)).norm();
    let bound = 1.0 / (norm(a) * norm(&inverse));
    (bound.is_finite() && bound > f64::EPSILON).then_some(inverse)
}
