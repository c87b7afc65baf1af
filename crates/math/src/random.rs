//! Deterministic random numbers: one seeded generator for tests, benches and samplers.
//!
//! The project's rule is that the same seed gives the same bits on every machine and for any
//! thread count, so randomness is never drawn from the clock or the OS. Two tools cover every
//! use:
//! - [`SplitMix64`] (Steele, Lea & Flood 2014), a tiny, well-mixed sequential generator for
//!   test inputs and benchmark data;
//! - [`hash_key`], a stateless mix of a key — e.g. `(seed, pixel, sample index, dimension)` —
//!   into 64 random bits, so that a renderer's sample values depend on *which* sample they are,
//!   never on which thread drew them or in what order.

use glam::{DVec3, Vec3};

/// splitmix64: the 64-bit state advances by the golden-ratio increment and is finalised by two
/// multiply–xorshift rounds. Passes BigCrush; period 2⁶⁴.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        finalise(self.0)
    }

    /// Uniform in `[0, 1)` with 53 random bits (every double of the form k·2⁻⁵³).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[0, 1)` with 24 random bits (every float of the form k·2⁻²⁴), so the result
    /// is never rounded up to 1.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// Uniform in `[-1, 1)`.
    pub fn signed(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Uniform in `[lo, hi)`, f32.
    pub fn uniform_f32(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next_f32()
    }

    /// `10^e` with `e` uniform in `[min_exp, max_exp)`: log-uniform magnitudes.
    pub fn log_uniform(&mut self, min_exp: f64, max_exp: f64) -> f64 {
        10f64.powf(self.uniform(min_exp, max_exp))
    }

    /// A uniformly distributed unit vector (rejection sampling in the cube, then normalised).
    pub fn unit_vector(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let l2 = v.length_squared();
            // Reject the corners (non-uniform) and the centre (normalising would amplify
            // rounding).
            if l2 <= 1.0 && l2 > 1e-6 {
                return v / l2.sqrt();
            }
        }
    }

    /// [`SplitMix64::unit_vector`] in f32.
    pub fn unit_vector_f32(&mut self) -> Vec3 {
        self.unit_vector().as_vec3().normalize()
    }
}

/// splitmix64's output function: a bijection of u64 with full avalanche.
fn finalise(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// 64 random bits from a key of any length, by chaining the splitmix finaliser over the key's
/// words. Equal keys give equal bits; keys differing in any word give independent-looking bits.
/// This is how samplers stay deterministic across threads: key by `(seed, pixel, sample,
/// dimension)`.
pub fn hash_key(key: &[u64]) -> u64 {
    key.iter().fold(0x243f_6a88_85a3_08d3, |h, &k| {
        finalise(h ^ finalise(k.wrapping_add(0x9e37_79b9_7f4a_7c15)))
    })
}

/// [`hash_key`] mapped to a uniform f32 in `[0, 1)` (24 bits).
pub fn hash_key_f32(key: &[u64]) -> f32 {
    (hash_key(key) >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // First outputs of the reference splitmix64.c for seed 1234567.
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
    }

    #[test]
    fn uniforms_stay_in_range_and_have_the_right_mean() {
        let mut r = SplitMix64::new(9);
        let n = 100_000;
        let (mut s64, mut s32) = (0.0, 0.0);
        for _ in 0..n {
            let (a, b) = (r.next_f64(), r.next_f32());
            assert!((0.0..1.0).contains(&a) && (0.0..1.0).contains(&b));
            s64 += a;
            s32 += f64::from(b);
        }
        // Mean 1/2, standard error √(1/12/n) ≈ 9.1e-4: 5σ = 4.6e-3.
        assert!((s64 / n as f64 - 0.5).abs() < 4.6e-3);
        assert!((s32 / n as f64 - 0.5).abs() < 4.6e-3);
    }

    #[test]
    fn unit_vectors_are_unit_and_centred() {
        let mut r = SplitMix64::new(3);
        let mut sum = DVec3::ZERO;
        let n = 20_000;
        for _ in 0..n {
            let v = r.unit_vector();
            assert!((v.length() - 1.0).abs() < 4.0 * f64::EPSILON);
            sum += v;
        }
        // Each component has variance 1/3: standard error √(1/3/n) ≈ 4.1e-3; 5σ = 0.02.
        assert!((sum / n as f64).abs().max_element() < 0.02);
    }

    #[test]
    fn hash_key_is_deterministic_and_order_sensitive() {
        assert_eq!(hash_key(&[1, 2, 3, 4]), hash_key(&[1, 2, 3, 4]));
        assert_ne!(hash_key(&[1, 2, 3, 4]), hash_key(&[1, 2, 4, 3]));
        assert_ne!(hash_key(&[0]), hash_key(&[0, 0]));
        // Neighbouring keys give uncorrelated bits: about half the 64 bits flip.
        let flips = (hash_key(&[7, 100, 0]) ^ hash_key(&[7, 101, 0])).count_ones();
        assert!((16..=48).contains(&flips), "{flips}");
        let u = hash_key_f32(&[1, 2]);
        assert!((0.0..1.0).contains(&u));
    }
}
