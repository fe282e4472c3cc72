//! A scenario's output: its runs (time series) and the one-line summary of its metrics.

use std::fmt::Write as _;
use std::path::Path;

use osc_sim::{Recorder, Result, SimError};

/// One simulated run of a scenario: a label (e.g. `"pseudo_inverse"`) and its time series.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// Short name of the run, used as the column prefix in a multi-run CSV.
    pub label: String,
    /// The recorded time series (t, q, q̇, Γ, frame position, task errors, contact force).
    pub recorder: Recorder,
}

/// What every scenario report provides: the one-line metric and the time series.
pub trait ScenarioReport {
    /// The one-line summary of the metrics (what the example prints).
    fn summary(&self) -> String;

    /// The runs of the scenario, in order.
    fn runs(&self) -> &[ScenarioRun];

    /// The CSV text of all runs ([`runs_to_csv`]).
    fn to_csv_string(&self) -> Result<String> {
        runs_to_csv(self.runs())
    }

    /// Writes [`Self::to_csv_string`] to `path`, creating the parent directories.
    fn write_csv(&self, path: &Path) -> Result<()> {
        let text = self.to_csv_string()?;
        let io = |e: std::io::Error| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        if let Some(parent) = path.parent()
            && !parent.as_os_str().is_empty()
        {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        std::fs::write(path, text).map_err(io)
    }
}

/// The CSV text of one or more runs recorded at the same instants.
///
/// One run: the recorder's own CSV ([`Recorder::to_csv_string`]). Several runs: one header line
/// `t,<label>.<column>,…` (the `t` column once, every other column of every run prefixed with
/// the run's label), then one line per instant.
///
/// Errors: [`SimError::InvalidParameter`] if there are no runs, or if the runs do not have the
/// same number of rows and the same times.
pub fn runs_to_csv(runs: &[ScenarioRun]) -> Result<String> {
    let invalid = |reason: String| SimError::InvalidParameter {
        name: "runs",
        reason,
    };
    let first = runs
        .first()
        .ok_or_else(|| invalid("no run to write".into()))?;
    if runs.len() == 1 {
        return Ok(first.recorder.to_csv_string());
    }
    let rows = first.recorder.len();
    let t_first = first.recorder.column("t").unwrap_or_default();
    for run in runs {
        let t = run.recorder.column("t").unwrap_or_default();
        if run.recorder.len() != rows || t != t_first {
            return Err(invalid(format!(
                "run `{}` was not recorded at the instants of run `{}`",
                run.label, first.label
            )));
        }
    }
    let mut s = String::from("t");
    for run in runs {
        for c in run.recorder.columns().iter().skip(1) {
            let _ = write!(s, ",{}.{c}", run.label);
        }
    }
    s.push('\n');
    for (i, t) in t_first.iter().enumerate() {
        let _ = write!(s, "{t}");
        for run in runs {
            let row = run.recorder.row(i).unwrap_or_default();
            for v in row.iter().skip(1) {
                let _ = write!(s, ",{v}");
            }
        }
        s.push('\n');
    }
    Ok(s)
}
