//! (sin q, cos q) of a joint angle, the one transcendental of every joint transform.
//!
//! Cody–Waite reduction by π/2 in three parts (the first two short enough that k·P1 and k·P2
//! are exact for |k| < 2²⁰), then the Taylor polynomials of sin to r¹⁷ and cos to r¹⁶ on
//! |r| ≤ π/4, where the truncation error (< 1e-19 relative) is far below an ulp. Within 2 ulp of
//! the C library's `sincos` (tested), and about a third cheaper here, for |q| ≤ 10⁶; larger,
//! infinite or NaN angles go to the library.

/// π/2 = P1 + P2 + P3 (P1, P2: the leading 33 bits of π/2 and of the rest; P3 the rest).
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_795_950_6e-21;
/// 1.5 · 2⁵²: adding and subtracting it rounds to the nearest integer (no SSE4.1 `round`).
const ROUND: f64 = 6_755_399_441_055_744.0;

/// (sin x, cos x).
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= 1.0e6) {
        return x.sin_cos();
    }
    let k = (x * std::f64::consts::FRAC_2_PI + ROUND) - ROUND;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let s = r + r
        * z
        * (-1.0 / 6.0
            + z * (1.0 / 120.0
                + z * (-1.0 / 5_040.0
                    + z * (1.0 / 362_880.0
                        + z * (-1.0 / 39_916_800.0
                            + z * (1.0 / 6_227_020_800.0
                                + z * (-1.0 / 1_307_674_368_000.0
                                    + z * (1.0 / 355_687_428_096_000.0))))))));
    let c = 1.0
        + z * (-0.5
            + z * (1.0 / 24.0
                + z * (-1.0 / 720.0
                    + z * (1.0 / 40_320.0
                        + z * (-1.0 / 3_628_800.0
                            + z * (1.0 / 479_001_600.0
                                + z * (-1.0 / 87_178_291_200.0
                                    + z * (1.0 / 20_922_789_888_000.0))))))));
    // Quadrant k mod 4 without branches (the angles of successive calls need not share one):
    // swap for odd k, then the signs of (sin, cos) per quadrant.
    const SIN_SIGN: [f64; 4] = [1.0, 1.0, -1.0, -1.0];
    const COS_SIGN: [f64; 4] = [1.0, -1.0, -1.0, 1.0];
    let quadrant = (k as i64 & 3) as usize;
    let odd = quadrant & 1 == 1;
    let (a, b) = if odd { (c, s) } else { (s, c) };
    (a * SIN_SIGN[quadrant], b * COS_SIGN[quadrant])
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Distance in units in the last place of the larger magnitude (1 ulp of 1.0 for values
    /// near 0, where sin and cos are computed to absolute precision).
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE))
    }

    #[test]
    fn within_two_ulp_of_the_library() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut worst_abs: f64 = 0.0;
        let mut worst_rel: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst_abs = worst_abs.max((s - s0).abs()).max((c - c0).abs());
            if s0.abs() > 1e-3 {
                worst_rel = worst_rel.max(ulps(s, s0));
            }
            if c0.abs() > 1e-3 {
                worst_rel = worst_rel.max(ulps(c, c0));
            }
        };
        for i in 0..400_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let scale = [8.0, 200.0, 2.0e6, 1e-6][i % 4];
            check(u * scale);
        }
        for k in -64..=64 {
            // Near the quadrant boundaries, where the reduction cancels.
            let b = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in [0.0, 1e-12, -1e-12, 1e-6, -1e-6] {
                check(b + d);
            }
        }
        // Two ulp of the result (2⁻⁵¹ relative; each function is within about one of the true value),
        // or one of 1 where the result is tiny.
        assert!(
            worst_abs <= 2.3e-16,
            "worst absolute difference {worst_abs:e}"
        );
        assert!(
            worst_rel <= 2.0,
            "worst relative difference {worst_rel} ulp"
        );
    }

    #[test]
    fn exact_at_zero_and_library_beyond_the_range() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).1, 1.0);
        assert_eq!(sin_cos(3.0e7), 3.0e7f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }
}
