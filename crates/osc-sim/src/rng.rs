//! A small deterministic noise source: SplitMix64 words and Box–Muller Gaussian samples.
//!
//! No random crate and no time-dependent seed: the same seed gives the same sequence on every
//! run and platform (integer arithmetic, then `ln`, `sqrt`, `sin_cos` of IEEE doubles).

/// SplitMix64 (Steele, Lea & Flood 2014) with a Box–Muller Gaussian on top.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseSource {
    state: u64,
    spare: Option<f64>,
}

impl NoiseSource {
    /// A generator whose state is `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    /// The next 64 random bits (SplitMix64).
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1]: the top 53 bits plus one, over 2⁵³ (never 0, so `ln` is finite).
    pub fn uniform_open_closed(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// A standard normal sample by the Box–Muller transform: with u1 ∈ (0, 1], u2 ∈ (0, 1],
    /// r = √(−2 ln u1), z0 = r cos 2πu2, z1 = r sin 2πu2; z1 is kept for the next call.
    pub fn standard_normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = self.uniform_open_closed();
        let u2 = self.uniform_open_closed();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    /// A Gaussian sample of mean 0 and standard deviation `sigma` (0 when `sigma` is 0, without
    /// drawing).
    pub fn gaussian(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            0.0
        } else {
            sigma * self.standard_normal()
        }
    }
}
