//! Per-instance random number generators whose full state serializes
//! (docs/optimizer.md §5).
//!
//! Two generators: xoshiro256++ (the default, rand_xoshiro's, seeded through SplitMix64
//! and fed to rand_distr's ziggurat normal) and MT19937 with NumPy's legacy polar normals
//! (the optional `numpy` mode, which reproduces `np.random.RandomState(seed).randn` so
//! that trace tests against the Python `cmaes` library are possible). NumPy's generator
//! is written here because no kept crate reproduces its legacy normals.

use rand::{Rng, RngCore, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::{SplitMix64, Xoshiro256PlusPlus};
use serde::{Deserialize, Serialize};

use super::OptimError;

/// Which generator an optimizer draws from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RngMode {
    /// xoshiro256++ seeded through SplitMix64; normals from rand_distr.
    #[default]
    Xoshiro256,
    /// MT19937 `init_genrand(seed)` with NumPy's legacy polar normals; seeds must fit in
    /// 32 bits, as in NumPy.
    Numpy,
}

impl RngMode {
    /// A seed for stream `index` of a run seeded with `base` (populations, restarts,
    /// initialisers), reduced to 32 bits in `numpy` mode so it stays a valid seed there.
    pub fn derive_seed(self, base: u64, index: u64) -> u64 {
        let mut mixer = SplitMix64::seed_from_u64(base ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03));
        mixer.next_u64();
        let seed = mixer.next_u64();
        match self {
            RngMode::Xoshiro256 => seed,
            RngMode::Numpy => seed & 0xFFFF_FFFF,
        }
    }
}

const MT_N: usize = 624;
const MT_M: usize = 397;

/// MT19937 as NumPy's legacy `RandomState` runs it, plus its cached second polar normal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NumpyRandom {
    /// The 624 state words (a `Vec` because serde has no impl for arrays this long).
    mt: Vec<u32>,
    /// Index of the next word to temper; 624 means "regenerate first".
    index: usize,
    /// The second normal of the last polar pair, returned by the next call.
    #[serde(with = "super::serde_f64::option")]
    cached_normal: Option<f64>,
}

impl NumpyRandom {
    /// `init_genrand(seed)`, which is what `RandomState(seed)` does for an integer seed.
    pub fn new(seed: u32) -> Self {
        let mut mt = vec![0u32; MT_N];
        mt[0] = seed;
        for i in 1..MT_N {
            mt[i] = 1_812_433_253u32
                .wrapping_mul(mt[i - 1] ^ (mt[i - 1] >> 30))
                .wrapping_add(i as u32);
        }
        Self {
            mt,
            index: MT_N,
            cached_normal: None,
        }
    }

    fn regenerate(&mut self) {
        for k in 0..MT_N {
            let y = (self.mt[k] & 0x8000_0000) | (self.mt[(k + 1) % MT_N] & 0x7FFF_FFFF);
            let twist = if y & 1 == 1 { 0x9908_B0DF } else { 0 };
            self.mt[k] = self.mt[(k + MT_M) % MT_N] ^ (y >> 1) ^ twist;
        }
        self.index = 0;
    }

    /// The next tempered 32-bit word.
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= MT_N {
            self.regenerate();
        }
        let mut y = self.mt[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9D2C_5680;
        y ^= (y << 15) & 0xEFC6_0000;
        y ^= y >> 18;
        y
    }

    /// A double in [0, 1) with 53 random bits, as NumPy builds it from two words.
    pub fn next_f64(&mut self) -> f64 {
        let a = (self.next_u32() >> 5) as f64;
        let b = (self.next_u32() >> 6) as f64;
        (a * 67_108_864.0 + b) / 9_007_199_254_740_992.0
    }

    /// NumPy's legacy Marsaglia polar normal; the pair's second value is cached.
    pub fn next_normal(&mut self) -> f64 {
        if let Some(cached) = self.cached_normal.take() {
            return cached;
        }
        loop {
            let x1 = 2.0 * self.next_f64() - 1.0;
            let x2 = 2.0 * self.next_f64() - 1.0;
            let r2 = x1 * x1 + x2 * x2;
            if r2 < 1.0 && r2 != 0.0 {
                let f = (-2.0 * r2.ln() / r2).sqrt();
                self.cached_normal = Some(f * x1);
                return f * x2;
            }
        }
    }

    /// Uniform integer in `0..=max` by masked rejection (NumPy's bounded-integer method).
    fn next_at_most(&mut self, max: u32) -> u32 {
        if max == 0 {
            return 0;
        }
        let mask = u32::MAX >> max.leading_zeros();
        loop {
            let value = self.next_u32() & mask;
            if value <= max {
                return value;
            }
        }
    }
}

/// The generator an optimizer owns: one of the two modes, with serializable state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OptimRng {
    Xoshiro256(Xoshiro256PlusPlus),
    Numpy(NumpyRandom),
}

impl OptimRng {
    /// A generator of the given mode. In `numpy` mode the seed must fit in 32 bits.
    pub fn new(mode: RngMode, seed: u64) -> Result<Self, OptimError> {
        match mode {
            RngMode::Xoshiro256 => Ok(OptimRng::Xoshiro256(Xoshiro256PlusPlus::seed_from_u64(
                seed,
            ))),
            RngMode::Numpy => {
                let seed32 =
                    u32::try_from(seed).map_err(|_| OptimError::NumpySeedTooLarge { seed })?;
                Ok(OptimRng::Numpy(NumpyRandom::new(seed32)))
            }
        }
    }

    /// Which generator this is.
    pub fn mode(&self) -> RngMode {
        match self {
            OptimRng::Xoshiro256(_) => RngMode::Xoshiro256,
            OptimRng::Numpy(_) => RngMode::Numpy,
        }
    }

    /// A new generator of the same mode seeded with `seed`.
    pub fn reseeded(&self, seed: u64) -> Result<Self, OptimError> {
        OptimRng::new(self.mode(), seed)
    }

    /// One standard normal.
    pub fn standard_normal(&mut self) -> f64 {
        match self {
            OptimRng::Xoshiro256(rng) => StandardNormal.sample(rng),
            OptimRng::Numpy(rng) => rng.next_normal(),
        }
    }

    /// A double in [0, 1).
    pub fn uniform01(&mut self) -> f64 {
        match self {
            OptimRng::Xoshiro256(rng) => rng.random::<f64>(),
            OptimRng::Numpy(rng) => rng.next_f64(),
        }
    }

    /// `low + (high − low)·u` with u in [0, 1), NumPy's `uniform` formula.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.uniform01()
    }

    /// A uniform index in `0..len`; `len` must be at least 1.
    pub fn index_below(&mut self, len: usize) -> usize {
        debug_assert!(len > 0);
        match self {
            OptimRng::Xoshiro256(rng) => rng.random_range(0..len),
            OptimRng::Numpy(rng) => {
                let max = u32::try_from(len - 1).unwrap_or(u32::MAX);
                rng.next_at_most(max) as usize
            }
        }
    }

    /// Checks a deserialized state (the MT state must have 624 words).
    pub(crate) fn validate(&self) -> Result<(), OptimError> {
        match self {
            OptimRng::Xoshiro256(rng) if is_all_zero(rng) => Err(OptimError::InvalidState {
                what: "xoshiro256++ state is all zero".into(),
            }),
            OptimRng::Numpy(rng) if rng.mt.len() != MT_N || rng.index > MT_N => {
                Err(OptimError::InvalidState {
                    what: format!(
                        "MT19937 state needs {MT_N} words and an index <= {MT_N}, found {} words and index {}",
                        rng.mt.len(),
                        rng.index
                    ),
                })
            }
            _ => Ok(()),
        }
    }
}

/// Whether a (deserialized) xoshiro256++ state is the all-zero one, from which the
/// generator yields zeros forever. The state is private to rand_xoshiro; its serialized
/// form is `{"s": [s0, s1, s2, s3]}`.
fn is_all_zero(rng: &Xoshiro256PlusPlus) -> bool {
    serde_json::to_value(rng).ok() == Some(serde_json::json!({ "s": [0, 0, 0, 0] }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference MT19937 (Matsumoto and Nishimura, mt19937ar.c) with
    /// `init_genrand(5489)` starts with 3499211612, 581869302, 3890346734.
    #[test]
    fn mt19937_matches_reference_words_for_default_seed() {
        let mut rng = NumpyRandom::new(5489);
        assert_eq!(rng.next_u32(), 3_499_211_612);
        assert_eq!(rng.next_u32(), 581_869_302);
        assert_eq!(rng.next_u32(), 3_890_346_734);
    }

    #[test]
    fn numpy_seed_above_32_bits_is_rejected() {
        assert!(matches!(
            OptimRng::new(RngMode::Numpy, 1 << 32),
            Err(OptimError::NumpySeedTooLarge { .. })
        ));
    }

    #[test]
    fn derived_numpy_seeds_fit_in_32_bits_and_streams_differ() {
        let a = RngMode::Numpy.derive_seed(1, 0);
        let b = RngMode::Numpy.derive_seed(1, 1);
        assert!(a <= u32::MAX as u64 && b <= u32::MAX as u64);
        assert_ne!(a, b);
        assert_ne!(
            RngMode::Xoshiro256.derive_seed(1, 0),
            RngMode::Xoshiro256.derive_seed(2, 0)
        );
    }

    #[test]
    fn index_below_stays_in_range_in_both_modes() {
        for mode in [RngMode::Xoshiro256, RngMode::Numpy] {
            let mut rng = OptimRng::new(mode, 3).unwrap();
            let mut seen = [false; 5];
            for _ in 0..1000 {
                let i = rng.index_below(5);
                assert!(i < 5);
                seen[i] = true;
            }
            assert!(seen.iter().all(|&s| s), "{mode:?} never drew some index");
        }
    }
}
