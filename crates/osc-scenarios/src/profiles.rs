//! Reference profiles of the scenarios: a smooth start and the minimum-jerk blend.

/// A phase that starts at rest and ends up turning at the constant rate ω: φ(t) = ω(t −
/// τ(1 − e^(−t/τ))), with φ̇ = ω(1 − e^(−t/τ)) and φ̈ = (ω/τ) e^(−t/τ). φ and φ̇ are continuous at
/// t = 0 (both zero), so a reference built from it starts at rest; φ̈ jumps from 0 to ω/τ there,
/// which the feed-forward term of a tracking law absorbs. Returns (φ, φ̇, φ̈); for t ≤ 0 all
/// zero.
pub fn smooth_start_phase(t: f64, omega: f64, tau: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let e = (-t / tau).exp();
    (
        omega * (t - tau * (1.0 - e)),
        omega * (1.0 - e),
        omega / tau * e,
    )
}

/// The minimum-jerk blend s(t) from 0 at `t0` to 1 at `t0 + duration`: s = 10u³ − 15u⁴ + 6u⁵,
/// u = (t − t0)/duration clamped to [0, 1]. Returns (s, ṡ, s̈), with ṡ = s̈ = 0 at both ends.
pub fn minimum_jerk(t: f64, t0: f64, duration: f64) -> (f64, f64, f64) {
    let u = ((t - t0) / duration).clamp(0.0, 1.0);
    if u <= 0.0 || u >= 1.0 {
        return (u, 0.0, 0.0);
    }
    let (u2, u3) = (u * u, u * u * u);
    let s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
    let sd = 30.0 * u2 * (1.0 - u) * (1.0 - u) / duration;
    let sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
    (s, sd, sdd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_profiles_are_consistent_derivatives() {
        // Central differences of φ and s reproduce the returned derivatives.
        let h = 1e-6;
        for &t in &[0.05, 0.3, 0.9] {
            let f = |t| smooth_start_phase(t, 2.0, 0.2);
            let (_, d, dd) = f(t);
            assert!(((f(t + h).0 - f(t - h).0) / (2.0 * h) - d).abs() < 1e-8);
            assert!(((f(t + h).1 - f(t - h).1) / (2.0 * h) - dd).abs() < 1e-7);
            let g = |t| minimum_jerk(t, 0.1, 0.7);
            let (_, d, dd) = g(t);
            assert!(((g(t + h).0 - g(t - h).0) / (2.0 * h) - d).abs() < 1e-8);
            assert!(((g(t + h).1 - g(t - h).1) / (2.0 * h) - dd).abs() < 1e-6);
        }
        assert_eq!(minimum_jerk(1.0, 0.1, 0.7), (1.0, 0.0, 0.0));
    }
}
