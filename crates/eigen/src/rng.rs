//! A tiny seeded pseudo-random number generator (SplitMix64) for reproducible jitter, random
//! start vectors and randomized tests across the workspace.
//!
//! SplitMix64 (Steele, Lea and Flood 2014, the seeding generator of `java.util.SplittableRandom`):
//! `state += 0x9E3779B97F4A7C15`, then two xor-shift-multiply rounds. It is not cryptographic;
//! it is fast, passes BigCrush, and every seed (including 0) gives a full-period stream.

/// SplitMix64 generator state.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample of `[0, 1)` with 53 random bits (`(bits >> 11) · 2⁻⁵³`, exact).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform sample of `[−1, 1)`: `2u − 1` with `u` from [`SplitMix64::next_f64`] (exact).
    pub fn next_signed(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }

    /// A uniform sample of the closed disc of radius `radius` centred at the origin.
    pub fn in_disc(&mut self, radius: f64) -> (f64, f64) {
        let r = radius * self.next_f64().sqrt();
        let t = std::f64::consts::TAU * self.next_f64();
        (r * t.cos(), r * t.sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values() {
        // First outputs of SplitMix64 seeded with 1234567 (reference implementation by Vigna).
        let mut g = SplitMix64::new(1234567);
        assert_eq!(g.next_u64(), 6457827717110365317);
        assert_eq!(g.next_u64(), 3203168211198807973);
    }

    #[test]
    fn unit_interval_and_disc() {
        let mut g = SplitMix64::new(0);
        for _ in 0..1000 {
            let x = g.next_f64();
            assert!((0.0..1.0).contains(&x));
            let (a, b) = g.in_disc(0.3);
            assert!(a.hypot(b) <= 0.3);
        }
    }
}
