//! Small deterministic random-number generators, so that the tests need no random crate and
//! every run of a seeded test sees the same numbers.

use nalgebra::DMatrix;

/// A source of uniform 64-bit words, and the uniform samples the tests draw from it.
pub trait UniformSource {
    /// The next 64 random bits.
    fn next_u64(&mut self) -> u64;

    /// Uniform in [lo, hi), from the top 53 bits of [`Self::next_u64`].
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `n` samples uniform in [−range, range).
    fn vector(&mut self, n: usize, range: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-range, range)).collect()
    }

    /// A rows × cols matrix with entries uniform in [−range, range), drawn column by column.
    fn matrix(&mut self, rows: usize, cols: usize, range: f64) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| self.uniform(-range, range))
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014); the state is the seed.
pub struct SplitMix64(pub u64);

impl UniformSource for SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// xorshift64* (Vigna 2016); the state is the seed, which must not be zero.
pub struct XorShift64Star(pub u64);

impl UniformSource for XorShift64Star {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}
