//! Time series of a run, written as CSV.
//!
//! One row per recorded instant, with the columns (in this order)
//!
//! * `t`;
//! * `q0` … `q{n−1}`, `qd0` … `qd{n−1}`: the true joint state (not the encoder reading);
//! * `tau0` … `tau{n−1}`: the motor torque applied over the following step (after saturation);
//! * `x`, `y`, `z`: the position of a chosen frame in the base frame ([`Recorder::with_frame`]);
//! * the task-error columns named by [`Recorder::with_task_errors`], filled from the slot that
//!   [`Recorder::set_task_error`] (or the controller's [`osc_core::Controller::task_error`] in a run) writes;
//! * `fc_x`, `fc_y`, `fc_z`: the contact force F_contact of eq. 4.49 (the force of the tool on
//!   the environment, base frame; [`Recorder::with_contact_force`]).
//!
//! Numbers are written with Rust's shortest round-trip formatting, so the CSV reproduces the
//! recorded doubles exactly.

use std::fmt::Write as _;

use nalgebra::Vector3;
use osc_core::FrameId;

use crate::error::{Result, SimError, check_length, check_vector};
use crate::plant::Plant;

/// A recorder of the time series of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorder {
    dof: usize,
    frame: Option<FrameId>,
    task_columns: usize,
    contact: bool,
    decimation: usize,
    columns: Vec<String>,
    values: Vec<f64>,
    task_error: Vec<f64>,
}

impl Recorder {
    /// A recorder of t, q, q̇ and Γ for an arm with `dof` joints, recording every step.
    pub fn new(dof: usize) -> Self {
        let mut columns = vec!["t".to_string()];
        for prefix in ["q", "qd", "tau"] {
            columns.extend((0..dof).map(|i| format!("{prefix}{i}")));
        }
        Self {
            dof,
            frame: None,
            task_columns: 0,
            contact: false,
            decimation: 1,
            columns,
            values: Vec::new(),
            task_error: Vec::new(),
        }
    }

    /// Also records the position of the origin of `frame` (columns `x`, `y`, `z`).
    /// Call before recording any row.
    pub fn with_frame(mut self, frame: FrameId) -> Result<Self> {
        self.check_empty()?;
        if self.frame.is_some() {
            return Err(SimError::InvalidParameter {
                name: "frame",
                reason: "a frame is already recorded".into(),
            });
        }
        self.frame = Some(frame);
        let at = 1 + 3 * self.dof;
        for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
            self.columns.insert(at + k, name.to_string());
        }
        Ok(self)
    }

    /// Also records task errors, one column per name (initially 0).
    pub fn with_task_errors(mut self, names: &[&str]) -> Result<Self> {
        self.check_empty()?;
        let at = 1 + 3 * self.dof + if self.frame.is_some() { 3 } else { 0 } + self.task_columns;
        for (k, name) in names.iter().enumerate() {
            if self.columns.iter().any(|c| c == name) {
                return Err(SimError::InvalidParameter {
                    name: "task error name",
                    reason: format!("duplicate column `{name}`"),
                });
            }
            self.columns.insert(at + k, name.to_string());
        }
        self.task_columns += names.len();
        self.task_error.resize(self.task_columns, 0.0);
        Ok(self)
    }

    /// Also records the contact force (columns `fc_x`, `fc_y`, `fc_z`).
    pub fn with_contact_force(mut self) -> Result<Self> {
        self.check_empty()?;
        if !self.contact {
            self.contact = true;
            self.columns
                .extend(["fc_x", "fc_y", "fc_z"].map(String::from));
        }
        Ok(self)
    }

    /// Records every `steps`-th plant step only (≥ 1) when driven by [`crate::servo::run`].
    pub fn with_decimation(mut self, steps: usize) -> Result<Self> {
        if steps == 0 {
            return Err(SimError::InvalidParameter {
                name: "decimation",
                reason: "must be ≥ 1".into(),
            });
        }
        self.decimation = steps;
        Ok(self)
    }

    fn check_empty(&self) -> Result<()> {
        if self.values.is_empty() {
            Ok(())
        } else {
            Err(SimError::InvalidParameter {
                name: "recorder",
                reason: "columns cannot change after rows were recorded".into(),
            })
        }
    }

    /// Errors unless the recorder was made for `dof` joints.
    pub fn check_dof(&self, dof: usize) -> Result<()> {
        check_length("recorder dof", self.dof, dof)
    }

    /// The decimation (plant steps per recorded row).
    pub fn decimation(&self) -> usize {
        self.decimation
    }

    /// Number of task-error columns.
    pub fn task_error_len(&self) -> usize {
        self.task_columns
    }

    /// Reserves room for `rows` more rows.
    pub fn reserve_rows(&mut self, rows: u64) {
        let rows = usize::try_from(rows).unwrap_or(usize::MAX / 2);
        self.values
            .reserve(rows.saturating_mul(self.columns.len()).min(1 << 28));
    }

    /// Sets the task errors written into the following rows (length = number of task-error
    /// columns, finite).
    pub fn set_task_error(&mut self, errors: &[f64]) -> Result<()> {
        check_vector("task errors", errors, self.task_columns)?;
        self.task_error.copy_from_slice(errors);
        Ok(())
    }

    /// Records one row from the current state of `plant`.
    pub fn record<P: Plant + ?Sized>(&mut self, plant: &mut P) -> Result<()> {
        self.check_dof(plant.dof())?;
        let x = match self.frame {
            Some(f) => Some(plant.frame_position(f)?),
            None => None,
        };
        let fc = self.contact.then(|| plant.contact_force());
        self.push_row(
            plant.time(),
            plant.positions(),
            plant.velocities(),
            plant.applied_torque(),
            x.as_ref(),
            fc.as_ref(),
        )
    }

    /// Records one row from explicit values (for loops written by hand). `x` and
    /// `contact_force` are required exactly when the recorder has those columns.
    pub fn push_row(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        x: Option<&Vector3<f64>>,
        contact_force: Option<&Vector3<f64>>,
    ) -> Result<()> {
        check_length("q", q.len(), self.dof)?;
        check_length("qd", qd.len(), self.dof)?;
        check_length("tau", tau.len(), self.dof)?;
        if x.is_some() != self.frame.is_some() || contact_force.is_some() != self.contact {
            return Err(SimError::InvalidParameter {
                name: "row",
                reason: "frame position / contact force given but not recorded, or missing".into(),
            });
        }
        self.values.push(t);
        self.values.extend_from_slice(q);
        self.values.extend_from_slice(qd);
        self.values.extend_from_slice(tau);
        if let Some(x) = x {
            self.values.extend_from_slice(x.as_slice());
        }
        self.values.extend_from_slice(&self.task_error);
        if let Some(f) = contact_force {
            self.values.extend_from_slice(f.as_slice());
        }
        Ok(())
    }

    /// Column headers.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Number of recorded rows.
    pub fn len(&self) -> usize {
        self.values.len() / self.columns.len()
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Row `i` (`None` when out of range).
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let w = self.columns.len();
        self.values.get(i * w..(i + 1) * w)
    }

    /// Index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of column `name`, one per row (`None`: no such column).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.column_index(name)?;
        let w = self.columns.len();
        Some(self.values.iter().skip(c).step_by(w).copied().collect())
    }

    /// Forgets every row (the columns stay).
    pub fn clear(&mut self) {
        self.values.clear();
    }

    /// The CSV text: a header line, then one line per row.
    pub fn to_csv_string(&self) -> String {
        let mut s = String::with_capacity(16 * self.values.len() + 64);
        s.push_str(&self.columns.join(","));
        s.push('\n');
        for row in self.values.chunks(self.columns.len()) {
            for (k, v) in row.iter().enumerate() {
                if k > 0 {
                    s.push(',');
                }
                let _ = write!(s, "{v}");
            }
            s.push('\n');
        }
        s
    }

    /// Writes the CSV text to `path`.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_csv_string()).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}
