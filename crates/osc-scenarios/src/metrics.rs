//! Metrics computed from a recording: the true plant state (frame positions, velocities
//! recomputed from the recorded q and q̇), never a controller's internal estimate.

use nalgebra::Vector3;
use osc_core::kinematics::frame_jacobian;
use osc_core::{FrameId, Model};
use osc_sim::{Recorder, Result, SimError};

use crate::probe::POSE_ERROR_COLUMNS;

/// The recorded frame positions (`x`, `y`, `z` columns) of a recorder.
///
/// Errors: [`SimError::InvalidParameter`] if the recorder has no frame columns.
pub fn recorded_positions(recorder: &Recorder) -> Result<Vec<Vector3<f64>>> {
    let missing = || SimError::InvalidParameter {
        name: "recorder",
        reason: "records no frame position".into(),
    };
    let x = recorder.column("x").ok_or_else(missing)?;
    let y = recorder.column("y").ok_or_else(missing)?;
    let z = recorder.column("z").ok_or_else(missing)?;
    Ok((0..x.len())
        .map(|i| Vector3::new(x[i], y[i], z[i]))
        .collect())
}

/// The linear velocity v = J_v(q) q̇ of the origin of `frame` at every recorded row, computed
/// afresh from the recorded true (q, q̇) (columns `q0…`, `qd0…`), independently of any
/// controller.
///
/// Errors: [`SimError::InvalidParameter`] if the recorder's joint columns do not match the
/// model; the errors of `frame_jacobian`.
pub fn recorded_linear_velocities(
    model: &Model,
    recorder: &Recorder,
    frame: FrameId,
) -> Result<Vec<Vector3<f64>>> {
    let n = model.dof();
    recorder.check_dof(n)?;
    let mut data = model.create_data();
    let mut out = Vec::with_capacity(recorder.len());
    for i in 0..recorder.len() {
        let row = recorder.row(i).unwrap_or_default();
        let (q, qd) = (&row[1..1 + n], &row[1 + n..1 + 2 * n]);
        let j = frame_jacobian(model, &mut data, q, frame)?;
        let mut v = Vector3::zeros();
        for (c, w) in qd.iter().enumerate() {
            v += j.fixed_view::<3, 1>(0, c) * *w;
        }
        out.push(v);
    }
    Ok(out)
}

/// Distance of the point `p` from the segment [`a`, `b`] (from `a` when a = b).
pub fn distance_from_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * s)).norm()
}

/// √(Σ vᵢ² / N) (0 for no values).
pub fn rms(values: impl IntoIterator<Item = f64>) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        count += 1;
    }
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

/// The settling time: the first recorded time `times[i]` from which on every `errors[j]`,
/// j ≥ i, is ≤ `tolerance`. `None` if the last error is above the tolerance.
pub fn settling_time(times: &[f64], errors: &[f64], tolerance: f64) -> Option<f64> {
    let last_out = errors.iter().rposition(|e| e.is_nan() || *e > tolerance);
    match last_out {
        None => times.first().copied(),
        Some(i) if i + 1 < errors.len().min(times.len()) => Some(times[i + 1]),
        Some(_) => None,
    }
}

/// The recorded task errors of a [`crate::probe::PoseErrorProbe`] run: per row, |x − x_d| and |δΦ|.
pub fn recorded_pose_errors(recorder: &Recorder) -> Result<(Vec<f64>, Vec<f64>)> {
    let column = |name: &str| {
        recorder
            .column(name)
            .ok_or_else(|| SimError::InvalidParameter {
                name: "recorder",
                reason: format!("records no `{name}` column"),
            })
    };
    let c: Vec<Vec<f64>> = POSE_ERROR_COLUMNS
        .iter()
        .map(|n| column(n))
        .collect::<Result<_>>()?;
    let norm = |a: &[f64], b: &[f64], d: &[f64], i: usize| {
        (a[i] * a[i] + b[i] * b[i] + d[i] * d[i]).sqrt()
    };
    let rows = recorder.len();
    Ok((
        (0..rows).map(|i| norm(&c[0], &c[1], &c[2], i)).collect(),
        (0..rows).map(|i| norm(&c[3], &c[4], &c[5], i)).collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_and_settling() {
        let (a, b) = (Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(
            distance_from_segment(&Vector3::new(0.5, 0.3, 0.4), &a, &b),
            0.5
        );
        assert_eq!(
            distance_from_segment(&Vector3::new(2.0, 0.0, 0.0), &a, &b),
            1.0
        );
        let t = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(settling_time(&t, &[5.0, 0.5, 2.0, 0.1], 1.0), Some(3.0));
        assert_eq!(settling_time(&t, &[0.5, 0.5, 0.2, 0.1], 1.0), Some(0.0));
        assert_eq!(settling_time(&t, &[0.5, 0.5, 0.2, 3.0], 1.0), None);
        assert!((rms([3.0, 4.0]) - (12.5f64).sqrt()).abs() < 1e-15);
    }
}
