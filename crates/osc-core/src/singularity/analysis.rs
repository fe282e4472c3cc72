//! The singular directions near a singular configuration, paired with the null motions that act
//! on them, and their type (§5.2.1–5.2.2), numerically for any arm or in closed form for the
//! PUMA 560.

use nalgebra::{DMatrix, DVectorView, Matrix6, Matrix6xX, Vector6};

use super::SingularityType;
use super::detector::{SingularityDetector, check_threshold};
use super::puma::{PumaSingularities, PumaSingularity};
use super::svd::SmallSvd;
use crate::kinematics::forward_kinematics;
use crate::kinematics::jacobian_derivative::accumulate_point_jacobian_derivatives;
use crate::operational::{Task, TaskSelection};
use crate::{Data, Model, OscError, Result};

/// Where the singular directions come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SingularitySource {
    /// The SVD of W J: directions u_i with σ_i/σ_max ≤ η, classified numerically.
    Numeric,
    /// The closed-form PUMA 560 factors: directions whose normalised factor |s_i| ≤ `threshold`,
    /// with the types of §5.2.3 (pose tasks on a frame fixed to link 6 only).
    Puma {
        closed_form: PumaSingularities,
        threshold: f64,
    },
}

/// One singular direction inside its neighbourhood, at the state of the last
/// [`SingularityAnalysis::update`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularDirection {
    /// How far from singular: σ_i/σ_max (numeric) or the normalised |s_i| (closed form); 0 at
    /// the singularity, the neighbourhood is `ratio ≤ η`.
    pub ratio: f64,
    /// The direction in task coordinates (first m entries, unit): for a pose task a [v; ω]
    /// direction in the base frame.
    pub direction: Vector6<f64>,
    /// The same in weighted task coordinates W x (unit), the basis the controller works in.
    pub weighted_direction: Vector6<f64>,
    /// Type 1 or Type 2 (§5.2.2).
    pub kind: SingularityType,
    /// g = dᵀ W J z: first-order motion along the direction per unit of the paired null motion z
    /// (m/rad, weighted; ≥ 0, z is oriented so).
    pub first_order: f64,
    /// κ = dᵀ W J̇(z) z: second-order motion along the direction, d²(dᵀWx)/dt² for q̇ = z
    /// (m/rad², weighted).
    pub curvature: f64,
    /// ρ = |ḋ − (ḋ·d)d|: the rate at which z turns the direction (1/rad).
    pub rotation_rate: f64,
    /// ŵ = that rate's direction (weighted task coordinates, unit; zero when ρ = 0).
    pub rotation_direction: Vector6<f64>,
    /// σ_ŵ = |(W J)ᵀ ŵ|: the first-order gain of the direction d turns towards (m/rad).
    pub rotation_gain: f64,
    /// The closed-form singularity, for [`SingularitySource::Puma`].
    pub puma: Option<PumaSingularity>,
    /// λ = min(1, ratio/η): how much first-order authority the paired null motion has along
    /// the direction (0 at the singularity, 1 at the neighbourhood's boundary).
    pub authority: f64,
}

impl Default for SingularDirection {
    fn default() -> Self {
        Self {
            ratio: 1.0,
            direction: Vector6::zeros(),
            weighted_direction: Vector6::zeros(),
            kind: SingularityType::Type2,
            first_order: 0.0,
            curvature: 0.0,
            rotation_rate: 0.0,
            rotation_direction: Vector6::zeros(),
            rotation_gain: 0.0,
            puma: None,
            authority: 1.0,
        }
    }
}

impl SingularDirection {
    /// The direction as an operational [v; ω] 6-vector in the base frame (Sᵀ times the task
    /// direction, normalised), for the task `selection` of its analysis.
    pub fn operational_direction(&self, selection: &TaskSelection) -> Vector6<f64> {
        super::detector::operational_direction(selection, &self.direction)
    }

    /// The displacement t* along the paired null motion z that the handling of §5.2.2 aims at,
    /// for the weighted task error `error` (W(x − x_g), m) and the weighted command
    /// `command` (W F*, m). Returns (t*, reachable).
    ///
    /// * Type 1: the root nearest 0 of dᵀ W e + g t + ½ κ t² = 0 (the end effector moved to the
    ///   goal along the singular direction), t* = −2 e_s/(g + √(g² − 2κ e_s)); when the quadratic
    ///   has no root (the goal lies outward, beyond the reach along d), t* = −g/κ, the closest
    ///   approach, and `reachable` is false.
    /// * Type 2: λ t_motion + (1 − λ) t_turn with the authority λ = ratio/η ∈ [0, 1]: t_motion
    ///   the Type 1 target (near but not at the singularity, g > 0, the null motion still moves
    ///   the end effector along the direction), bounded to |t| ≤ 1 rad; t_turn the turn of the
    ///   direction: with d(t) ≈ d cos ρt + ŵ sin ρt, the angle nearest 0 at which d(t) ⊥ F*,
    ///   θ* = atan2(−c_u sgn c_w, |c_w|) (c_u = d·f̂, c_w = ŵ·f̂, f̂ = W F*/|W F*|), scaled by the
    ///   blocked fraction |c_u| of the command: t* = θ* |c_u|/ρ. The scaling keeps t* small, and
    ///   continuous in c_u, when the command is nearly orthogonal to both d and ŵ (θ* jumps to
    ///   ±π/2 there); it is 0 without a command or without rotation (ρ = 0).
    pub fn target(&self, error: &[f64], command: &[f64]) -> (f64, bool) {
        let (motion, reachable) = self.motion_target(error);
        match self.kind {
            SingularityType::Type1 => (motion, reachable),
            SingularityType::Type2 => {
                // Blend by the authority λ = ratio/η: the turn of the direction at the
                // singularity, the first-order motion along it at the neighbourhood's boundary.
                let l = self.authority;
                let motion = if reachable {
                    motion.clamp(-1.0, 1.0)
                } else {
                    0.0
                };
                (l * motion + (1.0 - l) * self.rotation_target(command), true)
            }
        }
    }

    /// The root nearest 0 of e_s + g t + ½ κ t² = 0 (Type 1), or −g/κ when there is none.
    fn motion_target(&self, error: &[f64]) -> (f64, bool) {
        let d = &self.weighted_direction;
        let e: f64 = error.iter().enumerate().map(|(r, v)| d[r] * v).sum();
        let (g, k) = (self.first_order, self.curvature);
        let disc = g * g - 2.0 * k * e;
        if disc >= 0.0 {
            let den = g + disc.sqrt();
            if den > 0.0 {
                (-2.0 * e / den, true)
            } else {
                (0.0, e == 0.0)
            }
        } else if k != 0.0 {
            (-g / k, false)
        } else {
            (0.0, false)
        }
    }

    /// θ* |c_u|/ρ (Type 2).
    fn rotation_target(&self, command: &[f64]) -> f64 {
        let d = &self.weighted_direction;
        let norm: f64 = command.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= 1e-12 || self.rotation_rate <= 1e-9 {
            return 0.0;
        }
        let w = &self.rotation_direction;
        let (mut cu, mut cw) = (0.0, 0.0);
        for (r, f) in command.iter().enumerate() {
            cu += d[r] * f / norm;
            cw += w[r] * f / norm;
        }
        let sign = if cw >= 0.0 { 1.0 } else { -1.0 };
        let angle = (-cu * sign).atan2(cw.abs());
        angle * cu.abs() / self.rotation_rate
    }
}

/// Detection, null-motion pairing and classification of the singular directions of a task
/// (§5.2.1–5.2.2). No allocation per update.
///
/// **Pairing.** Each singular direction d_i (numeric: u_i; closed form: the PUMA direction) is
/// handled through one joint motion z_i in the null space of the reduced task: the right
/// singular vectors v of W J for the k smallest σ (at the singularity, null motions of J),
/// rotated among themselves to match the directions by the orthogonal Procrustes solution
/// Z' = Z Q maximising tr(E Q), E_ij = d_iᵀ W(J z_j + ½ J̇(z_j) z_j) (the first- and
/// second-order motion of direction i under a unit step of z_j). Where the σ are distinct this
/// keeps the SVD's pairing; at a compound singularity (several σ = 0, whose singular vectors the
/// SVD returns in an arbitrary basis) it pairs by the second-order effects. Cross terms of the
/// second-order map between different null motions are neglected.
///
/// **Classification (numeric).** Along the paired null motion z (q = q0 + t z), two
/// second-order effects make a command along the singular direction d achievable: the end
/// effector moves along d at the rate κ t (κ = dᵀ W J̇(z) z, the curvature), and d itself turns
/// at the rate ρ = |ḋ_⊥| towards ŵ (ḋ from the SVD perturbation formula with Ṁ = W J̇(z)), so
/// that the command's component along ŵ, ≈ ρ t, becomes achievable at first order with the gain
/// σ_ŵ = |(W J)ᵀ ŵ|, a rate ρ σ_ŵ t. The direction is **Type 1** (null-space torques move the
/// end effector along it) when κ > ρ σ_ŵ, else **Type 2** (null-space torques turn it).
#[derive(Debug, Clone)]
pub struct SingularityAnalysis {
    detector: SingularityDetector,
    source: SingularitySource,
    task: Task,
    n: usize,
    derivatives: Vec<Matrix6xX<f64>>,
    /// Paired null motions z_i (columns, n × 6).
    null_motions: DMatrix<f64>,
    directions: [SingularDirection; 6],
    count: usize,
    /// Scratch kinematics for the finite-difference rate of the closed-form directions.
    scratch: Data,
    q_scratch: Vec<f64>,
    jz: Matrix6xX<f64>,
    /// Z Q of the pairing (row i: the new z_i).
    rotated: Matrix6xX<f64>,
    /// Skip the SVD at states certainly outside every neighbourhood ([`Self::with_screening`]).
    screening: bool,
    /// Whether the last update decomposed W J.
    decomposed: bool,
}

impl SingularityAnalysis {
    /// The numeric analysis of `task` (see [`SingularityDetector::new`] for L and η).
    ///
    /// Errors: as [`SingularityDetector::new`].
    pub fn new(model: &Model, task: Task, length_scale: f64, threshold: f64) -> Result<Self> {
        let n = model.dof();
        Ok(Self {
            detector: SingularityDetector::new(model, task, length_scale, threshold)?,
            source: SingularitySource::Numeric,
            task,
            n,
            derivatives: vec![Matrix6xX::zeros(n); n],
            null_motions: DMatrix::zeros(n, 6),
            directions: [SingularDirection::default(); 6],
            count: 0,
            scratch: model.create_data(),
            q_scratch: vec![0.0; n],
            jz: Matrix6xX::zeros(n),
            rotated: Matrix6xX::zeros(n),
            screening: false,
            decomposed: false,
        })
    }

    /// The same with screening on or off (default off). With screening, an update at a state
    /// certainly outside every neighbourhood returns 0 without the SVD of W J: numerically when
    /// the caller passes J and the certified bound (‖G‖_F ‖G⁻¹‖_F)^(−1/2) ≤ σ_min/σ_max (G =
    /// (W J)(W J)ᵀ, inverted by its Cholesky factor) exceeds η; in closed form when every normalised factor
    /// is outside its neighbourhood. The detector then keeps the decomposition of its last
    /// decomposed state ([`Self::is_decomposed`] tells). The count and the directions are the
    /// same with and without screening.
    pub fn with_screening(mut self, screening: bool) -> Self {
        self.screening = screening;
        self
    }

    /// Whether screening is on.
    pub fn screening(&self) -> bool {
        self.screening
    }

    /// Whether the last update decomposed W J (so that the detector's singular values and
    /// vectors are those of the last state); false when screening found the state regular.
    pub fn is_decomposed(&self) -> bool {
        self.decomposed
    }

    /// The same with the closed-form PUMA 560 directions and types (neighbourhood
    /// |s_i| ≤ `threshold` on the normalised factors).
    ///
    /// Errors: [`OscError::InvalidArgument`] unless the task is a pose task on a frame fixed to
    /// link 6 of a 6-joint model, or for a threshold outside (0, 1).
    pub fn with_puma(
        mut self,
        model: &Model,
        closed_form: PumaSingularities,
        threshold: f64,
    ) -> Result<Self> {
        check_threshold("threshold", threshold)?;
        if !matches!(self.task.selection, TaskSelection::Pose)
            || model.dof() != 6
            || model.frame(self.task.frame)?.body != Some(5)
        {
            return Err(OscError::InvalidArgument {
                argument: "task",
                reason: "the closed-form PUMA analysis needs a pose task on a frame fixed to \
                         link 6"
                    .into(),
            });
        }
        self.source = SingularitySource::Puma {
            closed_form,
            threshold,
        };
        Ok(self)
    }

    /// The source of the directions.
    pub fn source(&self) -> &SingularitySource {
        &self.source
    }

    /// The numeric detector (the SVD of W J of the last decomposed update, see
    /// [`Self::is_decomposed`]).
    pub fn detector(&self) -> &SingularityDetector {
        &self.detector
    }

    /// η of the neighbourhoods: on σ_i/σ_max (numeric) or on the normalised factors |s_i|
    /// (closed form).
    pub fn threshold(&self) -> f64 {
        match &self.source {
            SingularitySource::Numeric => self.detector.threshold(),
            SingularitySource::Puma { threshold, .. } => *threshold,
        }
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// Forward kinematics at q, then [`Self::update_from_kinematics`].
    ///
    /// Errors: as [`forward_kinematics`] and [`Self::update_from_kinematics`].
    pub fn update(&mut self, model: &Model, data: &mut Data, q: &[f64]) -> Result<usize> {
        forward_kinematics(model, data, q)?;
        self.update_from_kinematics(model, data, q, None)
    }

    /// The singular directions inside their neighbourhoods at the kinematic state in `data`
    /// (forward kinematics at `q` done), sorted from the most singular, paired and classified.
    /// `jacobian` is the task Jacobian at that state if the caller has it (else it is computed).
    /// Returns their number k.
    ///
    /// Errors: [`OscError::WorkspaceMismatch`], [`OscError::DimensionMismatch`],
    /// [`OscError::NonFinite`], [`OscError::NoConvergence`].
    pub fn update_from_kinematics(
        &mut self,
        model: &Model,
        data: &Data,
        q: &[f64],
        jacobian: Option<nalgebra::DMatrixView<f64>>,
    ) -> Result<usize> {
        crate::error::check_vector("q", q, self.n)?;
        if self.screening && self.certainly_regular(q, jacobian) {
            self.count = 0;
            self.decomposed = false;
            return Ok(0);
        }
        self.decomposed = true;
        match jacobian {
            Some(j) => self.detector.update_with_jacobian(j)?,
            None => self.detector.update(model, data)?,
        };
        let m = self.task.dim();
        let weights = weights6(self.detector.weights());
        // The near-singular directions, most singular first.
        self.count = 0;
        match self.source {
            SingularitySource::Numeric => {
                let k = self.detector.near_singular_count();
                for i in 0..k {
                    let idx = m - 1 - i;
                    let ratio = self.detector.ratio(idx);
                    let mut s = SingularDirection {
                        ratio,
                        authority: (ratio / self.detector.threshold()).min(1.0),
                        weighted_direction: self.detector.left_singular_vector(idx),
                        direction: self.detector.singular_direction(idx),
                        ..SingularDirection::default()
                    };
                    s.kind = SingularityType::Type2;
                    self.directions[i] = s;
                }
                self.count = k;
            }
            SingularitySource::Puma {
                closed_form,
                threshold,
            } => {
                let f = closed_form.normalized_factors(q);
                let mut order = [0usize, 1, 2];
                order.sort_by(|&a, &b| f[a].abs().total_cmp(&f[b].abs()));
                for &i in &order {
                    if f[i].abs() > threshold {
                        continue;
                    }
                    let which = PumaSingularity::ALL[i];
                    let d = closed_form.singular_direction(model, data, self.task.frame, which)?;
                    let w = weigh(&d, &weights, m);
                    self.directions[self.count] = SingularDirection {
                        ratio: f[i].abs(),
                        authority: (f[i].abs() / threshold).min(1.0),
                        direction: d,
                        weighted_direction: w,
                        kind: which.kind(),
                        puma: Some(which),
                        ..SingularDirection::default()
                    };
                    self.count += 1;
                }
            }
        }
        let k = self.count;
        if k == 0 {
            return Ok(0);
        }
        // ∂J0/∂q_k of the task point, for J̇(z) = Σ z_k ∂J0/∂q_k.
        let frame = model.frame(self.task.frame)?;
        let body = frame.body.ok_or_else(|| OscError::InvalidArgument {
            argument: "task",
            reason: "a frame on the fixed base has no singularities to handle".into(),
        })?;
        let p = data.frame_poses[self.task.frame.0].translation;
        accumulate_point_jacobian_derivatives(
            model,
            &data.body_poses,
            body,
            &p,
            &mut self.derivatives,
        );
        // Null motions: the right singular vectors of the k smallest σ.
        for i in 0..k {
            let v = self.detector.right_singular_vector(m - 1 - i);
            for r in 0..self.n {
                self.null_motions[(r, i)] = v[r];
            }
        }
        self.pair(m, k);
        for i in 0..k {
            self.measure(model, data, q, i)?;
        }
        Ok(k)
    }

    /// The screen of [`Self::with_screening`]: true only if no direction can be inside its
    /// neighbourhood.
    fn certainly_regular(&self, q: &[f64], jacobian: Option<nalgebra::DMatrixView<f64>>) -> bool {
        match &self.source {
            SingularitySource::Numeric => jacobian.is_some_and(|j| {
                j.nrows() == self.task.dim()
                    && j.ncols() == self.n
                    && super::screen::ratio_lower_bound(self.detector.weights(), j)
                        .is_some_and(|bound| bound > self.detector.threshold())
            }),
            SingularitySource::Puma {
                closed_form,
                threshold,
            } => closed_form
                .normalized_factors(q)
                .iter()
                .all(|f| f.abs() > *threshold),
        }
    }

    /// Pairs the null motions with the directions (type docs): the closed-form wrist lock takes
    /// the exact self-motion (0, 0, 0, 1, 0, −1)/√2, the rest the orthogonal Procrustes rotation.
    fn pair(&mut self, m: usize, k: usize) {
        if k == 1 && !self.has_wrist_lock() {
            return;
        }
        let mut free = [0usize; 6];
        let mut count = 0;
        if let Some(iw) = self.wrist_lock_index() {
            self.fix_wrist_self_motion(iw, k);
            for i in (0..k).filter(|&i| i != iw) {
                free[count] = i;
                count += 1;
            }
        } else {
            for (i, f) in free.iter_mut().enumerate().take(k) {
                *f = i;
            }
            count = k;
        }
        if count >= 2 {
            self.procrustes(m, &free[..count]);
        }
    }

    fn wrist_lock_index(&self) -> Option<usize> {
        if !matches!(self.source, SingularitySource::Puma { .. }) {
            return None;
        }
        self.directions[..self.count]
            .iter()
            .position(|d| d.puma == Some(PumaSingularity::Wrist))
    }

    fn has_wrist_lock(&self) -> bool {
        self.wrist_lock_index().is_some()
    }

    /// z_iw = the wrist self-motion; the other k − 1 null motions: the columns of Z with the
    /// largest parts orthogonal to it, orthonormalised.
    fn fix_wrist_self_motion(&mut self, iw: usize, k: usize) {
        let n = self.n;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let zw = |r: usize| match r {
            3 => h,
            5 => -h,
            _ => 0.0,
        };
        // Residuals of the columns, into `rotated` rows 0..k.
        let mut norms = [0.0f64; 6];
        for j in 0..k {
            let c: f64 = (0..n).map(|r| self.null_motions[(r, j)] * zw(r)).sum();
            for r in 0..n {
                self.rotated[(j, r)] = self.null_motions[(r, j)] - c * zw(r);
            }
            norms[j] = (0..n)
                .map(|r| self.rotated[(j, r)].powi(2))
                .sum::<f64>()
                .sqrt();
        }
        let mut order = [0usize, 1, 2, 3, 4, 5];
        order[..k].sort_by(|&a, &b| norms[b].total_cmp(&norms[a]));
        let mut slot = 0;
        for i in 0..k {
            if i == iw {
                for r in 0..n {
                    self.null_motions[(r, i)] = zw(r);
                }
                continue;
            }
            let j = order[slot];
            slot += 1;
            // Gram–Schmidt against z_w and the columns already placed.
            let mut v = [0.0; 6];
            for (r, x) in v.iter_mut().enumerate().take(n) {
                *x = self.rotated[(j, r)];
            }
            for p in 0..i {
                if p == iw {
                    continue;
                }
                let c: f64 = (0..n).map(|r| v[r] * self.null_motions[(r, p)]).sum();
                for (r, x) in v.iter_mut().enumerate().take(n) {
                    *x -= c * self.null_motions[(r, p)];
                }
            }
            let norm = v[..n].iter().map(|x| x * x).sum::<f64>().sqrt();
            for (r, x) in v.iter().enumerate().take(n) {
                self.null_motions[(r, i)] = if norm > 0.0 { x / norm } else { 0.0 };
            }
        }
    }

    /// Orthogonal Procrustes rotation of the null motions `free` among themselves, maximising
    /// tr(E Q) with E_ij = d_iᵀ W(J z_j + ½ J̇(z_j) z_j) over those directions.
    fn procrustes(&mut self, m: usize, free: &[usize]) {
        let k = free.len();
        let mut e = Matrix6::<f64>::zeros();
        let mut frob = 0.0;
        for (b, &j) in free.iter().enumerate() {
            let (first, second) = self.motion_of(j, m);
            for (a, &i) in free.iter().enumerate() {
                let d = &self.directions[i].weighted_direction;
                let v: f64 = (0..m).map(|r| d[r] * (first[r] + 0.5 * second[r])).sum();
                e[(a, b)] = v;
                frob += v * v;
            }
        }
        if frob == 0.0 {
            return;
        }
        let Ok(svd) = SmallSvd::new(&e, k) else {
            return;
        };
        // Q = V Uᵀ (k × k).
        let q = svd.right * svd.left.transpose();
        let rotated = &mut self.rotated;
        rotated.fill(0.0);
        for a in 0..k {
            for (b, &j) in free.iter().enumerate() {
                let qba = q[(b, a)];
                for r in 0..self.n {
                    rotated[(a, r)] += self.null_motions[(r, j)] * qba;
                }
            }
        }
        for (a, &i) in free.iter().enumerate() {
            let norm: f64 = (0..self.n)
                .map(|r| rotated[(a, r)].powi(2))
                .sum::<f64>()
                .sqrt();
            for r in 0..self.n {
                self.null_motions[(r, i)] = if norm > 0.0 {
                    rotated[(a, r)] / norm
                } else {
                    0.0
                };
            }
        }
    }

    /// (W S J z_j, W S J̇(z_j) z_j) for the null motion j (m entries each).
    fn motion_of(&mut self, j: usize, m: usize) -> ([f64; 6], [f64; 6]) {
        self.fill_jacobian_derivative(j);
        let z = self.null_motions.column(j);
        let j0 = self.detector.jacobian();
        let w = self.detector.weights();
        let (mut first, mut second) = ([0.0; 6], [0.0; 6]);
        let mut jz6 = [0.0; 6];
        for r in 0..6 {
            jz6[r] = (0..self.n).map(|c| self.jz[(r, c)] * z[c]).sum();
        }
        for r in 0..m {
            first[r] = w[r] * (0..self.n).map(|c| j0[(r, c)] * z[c]).sum::<f64>();
            second[r] = w[r] * self.task.selection.select(r, &jz6);
        }
        (first, second)
    }

    /// self.jz = J̇0(z_j) = Σ_k z_jk ∂J0/∂q_k.
    fn fill_jacobian_derivative(&mut self, j: usize) {
        self.jz.fill(0.0);
        for k in 0..self.n {
            let zk = self.null_motions[(k, j)];
            if zk != 0.0 {
                for (a, b) in self
                    .jz
                    .as_mut_slice()
                    .iter_mut()
                    .zip(self.derivatives[k].as_slice())
                {
                    *a += zk * b;
                }
            }
        }
    }

    /// g, κ, ρ, ŵ and (numeric) the type of direction i with its paired null motion.
    fn measure(&mut self, model: &Model, data: &Data, q: &[f64], i: usize) -> Result<()> {
        let m = self.task.dim();
        let (first, second) = self.motion_of(i, m);
        let d = self.directions[i].weighted_direction;
        let mut g: f64 = (0..m).map(|r| d[r] * first[r]).sum();
        let kappa: f64 = (0..m).map(|r| d[r] * second[r]).sum();
        if g < 0.0 {
            g = -g;
            for r in 0..self.n {
                self.null_motions[(r, i)] = -self.null_motions[(r, i)];
            }
            // J̇(−z) = −J̇(z): keep self.jz consistent with the flipped z.
            self.jz.neg_mut();
        }
        let d_dot = match self.source {
            SingularitySource::Numeric => self.numeric_direction_rate(i),
            SingularitySource::Puma { .. } => self.closed_form_direction_rate(model, data, q, i)?,
        };
        let along = d_dot.dot(&d);
        let perp = d_dot - d * along;
        let rho = perp.norm();
        let w_hat = if rho > 0.0 {
            perp / rho
        } else {
            Vector6::zeros()
        };
        let (j, w) = (self.detector.jacobian(), self.detector.weights());
        let mut gain2 = 0.0;
        for c in 0..self.n {
            let v: f64 = (0..m).map(|r| w_hat[r] * w[r] * j[(r, c)]).sum();
            gain2 += v * v;
        }
        let gain = gain2.sqrt();
        let s = &mut self.directions[i];
        s.first_order = g;
        s.curvature = kappa;
        s.rotation_rate = rho;
        s.rotation_direction = w_hat;
        s.rotation_gain = gain;
        if matches!(self.source, SingularitySource::Numeric) {
            s.kind = if kappa.abs() > rho * gain {
                SingularityType::Type1
            } else {
                SingularityType::Type2
            };
        }
        Ok(())
    }

    /// ḋ of the SVD direction i along its null motion (self.jz = J̇(z_i)):
    /// u̇_s = Σ_k u_k (σ_s u_kᵀ Ṁ v_s + σ_k u_sᵀ Ṁ v_k)/(σ_s² − σ_k²) over the directions k
    /// outside the near-singular cluster, Ṁ = W S J̇(z).
    fn numeric_direction_rate(&self, i: usize) -> Vector6<f64> {
        let m = self.task.dim();
        let svd = self.detector.svd();
        let sig = svd.singular_values();
        let w = self.detector.weights();
        let s_idx = m - 1 - i;
        let m_dot = |a: &Vector6<f64>, v: DVectorView<f64>| -> f64 {
            // aᵀ Ṁ v = Σ_r a_r w_r (S_r J̇ v)
            let mut jv = [0.0; 6];
            for (r, x) in jv.iter_mut().enumerate() {
                *x = (0..self.n).map(|c| self.jz[(r, c)] * v[c]).sum();
            }
            (0..m)
                .map(|r| a[r] * w[r] * self.task.selection.select(r, &jv))
                .sum()
        };
        let (us, vs, ss) = (svd.left(s_idx), svd.right(s_idx), sig[s_idx]);
        let mut rate = Vector6::zeros();
        for k in 0..m - self.count {
            let (uk, vk, sk) = (svd.left(k), svd.right(k), sig[k]);
            let den = ss * ss - sk * sk;
            if den.abs() <= f64::EPSILON * sk * sk {
                continue;
            }
            let c = (ss * m_dot(&uk, vs) + sk * m_dot(&us, vk)) / den;
            rate += uk * c;
        }
        rate
    }

    /// ḋ of the closed-form direction i along its null motion z_i, by central differences of
    /// the direction at q ± h z_i (h = 1e-6 rad).
    fn closed_form_direction_rate(
        &mut self,
        model: &Model,
        data: &Data,
        q: &[f64],
        i: usize,
    ) -> Result<Vector6<f64>> {
        let SingularitySource::Puma { closed_form, .. } = self.source else {
            return Ok(Vector6::zeros());
        };
        let Some(which) = self.directions[i].puma else {
            return Ok(Vector6::zeros());
        };
        let _ = data;
        let h = 1e-6;
        let m = self.task.dim();
        let weights = weights6(self.detector.weights());
        let mut at = |sign: f64| -> Result<Vector6<f64>> {
            for (r, x) in self.q_scratch.iter_mut().enumerate() {
                *x = q[r] + sign * h * self.null_motions[(r, i)];
            }
            forward_kinematics(model, &mut self.scratch, &self.q_scratch)?;
            let d = closed_form.singular_direction(model, &self.scratch, self.task.frame, which)?;
            Ok(weigh(&d, &weights, m))
        };
        let plus = at(1.0)?;
        let minus = at(-1.0)?;
        Ok((plus - minus) / (2.0 * h))
    }

    /// The singular directions of the last update, most singular first.
    pub fn directions(&self) -> &[SingularDirection] {
        &self.directions[..self.count]
    }

    /// The null motion z_i paired with direction i (n, unit).
    pub fn null_motion(&self, i: usize) -> DVectorView<'_, f64> {
        self.null_motions.column(i)
    }

    /// The number k of singular directions of the last update.
    pub fn count(&self) -> usize {
        self.count
    }
}

/// W d (task coordinates → weighted, normalised), d an operational [v; ω] direction for a
/// pose task (S = I).
fn weigh(d: &Vector6<f64>, weights: &[f64; 6], m: usize) -> Vector6<f64> {
    let mut w = Vector6::zeros();
    for r in 0..m {
        w[r] = d[r] * weights[r];
    }
    let norm = w.norm();
    if norm > 0.0 { w / norm } else { w }
}

/// The row weights padded to 6 entries.
fn weights6(weights: &[f64]) -> [f64; 6] {
    let mut a = [1.0; 6];
    a[..weights.len()].copy_from_slice(weights);
    a
}
