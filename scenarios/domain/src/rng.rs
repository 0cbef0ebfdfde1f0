//! The benchmark's random numbers: one small generator, written out here so that a seed means
//! the same numbers on every platform, compiler and dependency version, forever.
//!
//! - `Rng` is xoshiro256** (Blackman and Vigna, 2018): 256 bits of state, period 2^256 - 1,
//!   passes BigCrush, four shifts, rotates and multiplies per draw. Its state is filled from
//!   the 64-bit seed by SplitMix64 (Steele, Lea and Flood, 2014), as the authors recommend, so
//!   that nearby seeds (0, 1, 2, ...) give unrelated streams and the state is never all zero.
//! - `derive(seed, key)` gives the seed of one part of a sweep (a trial, a scene, a camera
//!   image) from the sweep's seed and a key that names the part, such as
//!   `[trial_id, STREAM_SCENE]`. Seeds come from what a thing is, never from the order in which
//!   things happen to be run, so a trial gets the same numbers alone, in a batch, on one
//!   thread or on many, and in a resumed sweep.
//!
//! Conversions: `f64()` takes the top 53 bits (`[0, 1)`, every multiple of 2^-53), `f32()` the
//! top 24; `below(n)` is unbiased (Lemire's multiply-and-reject); `normal()` is Box-Muller on
//! `1 - f64()` (never zero, so `ln` is finite), one value per two uniforms, nothing cached.

use glam::Quat;

/// SplitMix64's increment, 2^64 / golden ratio
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function: a bijective 64-bit mix with full avalanche.
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64: advances `state` and returns the next output. Used to seed `Rng`.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(GOLDEN);
    mix64(*state)
}

/// The seed of a part of a sweep, from the sweep's seed and a key naming the part. Order
/// matters (`[1, 2]` and `[2, 1]` differ) and so does length (`[0]` and `[0, 0]` differ).
pub fn derive(seed: u64, key: &[u64]) -> u64 {
    // absorb each word into a running SplitMix64 state, then mix in the length
    let mut h = mix64(seed ^ 0x6D6F_6762_656E_6368); // "mogbench"
    for &k in key {
        h = mix64(h.wrapping_add(GOLDEN) ^ mix64(k));
    }
    mix64(h ^ key.len() as u64)
}

/// A key word from a name (FNV-1a, 64 bit), for keys such as `[name_key("cube_m_s"), trial]`.
pub fn name_key(name: &str) -> u64 {
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    for b in name.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// xoshiro256** with SplitMix64 seeding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        let mut sm = seed;
        Rng { s: [splitmix64(&mut sm), splitmix64(&mut sm), splitmix64(&mut sm), splitmix64(&mut sm)] }
    }

    /// The generator of a part of a sweep: `Rng::new(derive(seed, key))`.
    pub fn derived(seed: u64, key: &[u64]) -> Rng {
        Rng::new(derive(seed, key))
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    pub fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    /// uniform in [0, 1), 53 bits
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// uniform in [0, 1), 24 bits
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    /// uniform in [lo, hi); `lo` when the range is empty
    pub fn range_f64(&mut self, lo: f64, hi: f64) -> f64 {
        let v = lo + (hi - lo) * self.f64();
        // rounding can reach `hi` itself; fold that one value back onto `lo`
        if v < hi {
            v
        } else {
            lo
        }
    }

    /// uniform in [lo, hi), drawn in f64; `lo` when the range is empty
    pub fn range_f32(&mut self, lo: f32, hi: f32) -> f32 {
        let v = self.range_f64(lo as f64, hi as f64) as f32;
        if v < hi {
            v
        } else {
            lo
        }
    }

    /// uniform integer in [0, n); 0 when n is 0
    pub fn below(&mut self, n: u64) -> u64 {
        if n == 0 {
            return 0;
        }
        // Lemire: the high word of x * n is uniform once the low word's biased zone is rejected
        let threshold = n.wrapping_neg() % n;
        loop {
            let m = (self.next_u64() as u128) * (n as u128);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }

    /// standard normal (Box-Muller)
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.f64();
        let u2 = self.f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// normal with a mean and standard deviation; exactly `mean` when `std` is zero (no draw
    /// is skipped, so turning noise off does not shift the numbers that follow)
    pub fn gaussian(&mut self, mean: f64, std: f64) -> f64 {
        let z = self.normal();
        if std == 0.0 {
            mean
        } else {
            mean + std * z
        }
    }

    /// `gaussian` in f32
    pub fn gaussian_f32(&mut self, mean: f32, std: f32) -> f32 {
        self.gaussian(mean as f64, std as f64) as f32
    }

    /// A rotation uniform over SO(3) (Shoemake's subgroup algorithm).
    pub fn rotation(&mut self) -> Quat {
        let (u1, u2, u3) = (self.f64(), self.f64(), self.f64());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t2, t3) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
        let q = Quat::from_xyzw((a * t2.sin()) as f32, (a * t2.cos()) as f32, (b * t3.sin()) as f32, (b * t3.cos()) as f32);
        q.normalize()
    }

    /// Fisher-Yates shuffle.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i as u64 + 1) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference() {
        // the first output of SplitMix64 from state 0, as published with the algorithm
        let mut s = 0;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn xoshiro256starstar_matches_the_reference_vector() {
        // the reference C code from state {1, 2, 3, 4}
        let mut r = Rng { s: [1, 2, 3, 4] };
        let out: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(out, [11520, 0, 1509978240, 1215971899390074240]);
    }

    #[test]
    fn known_first_outputs() {
        // computed by an independent Python transcription of SplitMix64 + xoshiro256**
        let mut r = Rng::new(0);
        assert_eq!(
            [r.next_u64(), r.next_u64(), r.next_u64(), r.next_u64()],
            [0x99EC_5F36_CB75_F2B4, 0xBF6E_1F78_4956_452A, 0x1A5F_849D_4933_E6E0, 0x6AA5_94F1_262D_2D2C]
        );
        let mut r = Rng::new(42);
        assert_eq!(r.next_u64(), 0x1578_0B2E_0C2E_C716);
        assert_eq!(r.next_u64(), 0x6104_D986_6D11_3A7E);
    }

    #[test]
    fn derive_depends_on_seed_key_order_and_length() {
        assert_eq!(derive(42, &[]), 0x96F0_A63A_5907_55A5);
        assert_eq!(derive(42, &[1, 2]), 0x727D_9BBB_A691_605E);
        assert_eq!(derive(42, &[2, 1]), 0xA4D2_D726_AD5C_4553);
        assert_ne!(derive(42, &[0]), derive(42, &[0, 0]));
        assert_ne!(derive(41, &[1, 2]), derive(42, &[1, 2]));
        // many keys, no collisions
        let mut seen: Vec<u64> = (0..1000u64).flat_map(|a| (0..10u64).map(move |b| derive(7, &[a, b]))).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 10_000);
    }

    #[test]
    fn uniforms_stay_in_range_with_the_right_moments() {
        let mut r = Rng::new(1);
        let n = 200_000;
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for _ in 0..n {
            let u = r.f64();
            assert!((0.0..1.0).contains(&u));
            sum += u;
            sum_sq += u * u;
            let v = r.range_f32(-0.25, 0.75);
            assert!((-0.25..0.75).contains(&v));
        }
        let mean = sum / n as f64;
        let var = sum_sq / n as f64 - mean * mean;
        // standard error of the mean: sqrt(1/12 / n) = 0.00065
        assert!((mean - 0.5).abs() < 0.003, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 0.002, "variance {var}");
    }

    #[test]
    fn below_is_uniform_over_small_ranges() {
        let mut r = Rng::new(2);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[r.below(7) as usize] += 1;
        }
        // chi-square with 6 degrees of freedom; 22.5 is the 0.999 quantile
        let chi2: f64 = counts.iter().map(|&c| (c as f64 - 10_000.0).powi(2) / 10_000.0).sum();
        assert!(chi2 < 22.5, "{counts:?} chi2 {chi2}");
        assert_eq!(r.below(0), 0);
        assert_eq!(r.below(1), 0);
    }

    #[test]
    fn normal_has_zero_mean_unit_variance_and_normal_tails() {
        let mut r = Rng::new(3);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let beyond_2 = xs.iter().filter(|x| x.abs() > 1.959964).count() as f64 / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        assert!((beyond_2 - 0.05).abs() < 0.003, "P(|z| > 1.96) = {beyond_2}");
        assert_eq!(Rng::new(3).gaussian(2.0, 0.0), 2.0);
    }

    #[test]
    fn rotations_are_unit_and_cover_the_sphere() {
        let mut r = Rng::new(4);
        let n = 20_000;
        let mut mean_z = glam::Vec3::ZERO;
        for _ in 0..n {
            let q = r.rotation();
            assert!((q.length() - 1.0).abs() < 1e-5);
            mean_z += q * glam::Vec3::Z;
        }
        // a uniform rotation sends z to a uniform direction: the mean direction is ~0
        assert!((mean_z / n as f32).length() < 0.03, "{mean_z}");
    }

    #[test]
    fn same_seed_same_stream_and_shuffle_is_a_permutation() {
        let (mut a, mut b) = (Rng::derived(9, &[1]), Rng::derived(9, &[1]));
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let mut v: Vec<u32> = (0..50).collect();
        a.shuffle(&mut v);
        assert_ne!(v, (0..50).collect::<Vec<_>>());
        v.sort_unstable();
        assert_eq!(v, (0..50).collect::<Vec<_>>());
    }
}
