//! CPython's `random` module, the part EvoGym's environments draw from: the Mersenne Twister
//! (MT19937) seeded as `random.seed(n)` seeds it from an integer, `random.random()`,
//! `getrandbits`, `randrange(start, stop)` and `randint(a, b)`, each giving CPython's numbers
//! (CPython 3.2 and later draw them the same way). Catcher-v0 places its package with
//! `randint` and BidirectionalWalker-v0 draws its goals with `randrange`; with this generator
//! the engine draws, for an episode it runs itself, what EvoGym's environment would draw after
//! the same `random.seed`.
//!
//! Written from the published algorithm (Matsumoto and Nishimura's `init_by_array` and
//! `genrand_int32`, and CPython's documented use of them: `random_seed` splits the seed's
//! absolute value into 32-bit words, least significant first; `getrandbits(k)` for `k <= 32`
//! keeps the top `k` bits of one draw; `randrange` rejects draws of `bit_length(width)` bits
//! until one is below the width). tests/engine/python_random.rs checks it against numbers
//! CPython printed.

/// Words of state.
const N: usize = 624;
/// The twist's offset.
const M: usize = 397;
const MATRIX_A: u32 = 0x9908_b0df;
const UPPER_MASK: u32 = 0x8000_0000;
const LOWER_MASK: u32 = 0x7fff_ffff;

/// CPython's `random.Random` (see the [module](self) documentation).
#[derive(Clone)]
pub struct PythonRandom {
    state: [u32; N],
    index: usize,
}

impl std::fmt::Debug for PythonRandom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PythonRandom")
            .field("index", &self.index)
            .finish_non_exhaustive()
    }
}

/// A range `randrange` or `randint` cannot draw from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("empty range for randrange({start}, {stop})")]
pub struct EmptyRange {
    /// The range's first value.
    pub start: i64,
    /// One past its last value.
    pub stop: i64,
}

impl PythonRandom {
    /// `random.seed(seed)` for an integer seed (its absolute value, as CPython takes it).
    pub fn new(seed: i64) -> Self {
        let value = seed.unsigned_abs();
        let mut key = vec![value as u32];
        if value >> 32 != 0 {
            key.push((value >> 32) as u32);
        }
        Self::from_key(&key)
    }

    fn init_genrand(seed: u32) -> Self {
        let mut state = [0u32; N];
        state[0] = seed;
        for i in 1..N {
            let previous = state[i - 1];
            state[i] = 1_812_433_253u32
                .wrapping_mul(previous ^ (previous >> 30))
                .wrapping_add(i as u32);
        }
        PythonRandom { state, index: N }
    }

    /// Matsumoto and Nishimura's `init_by_array`.
    fn from_key(key: &[u32]) -> Self {
        let mut random = Self::init_genrand(19_650_218);
        let mt = &mut random.state;
        let (mut i, mut j) = (1usize, 0usize);
        for _ in 0..N.max(key.len()) {
            let previous = mt[i - 1];
            mt[i] = (mt[i] ^ (previous ^ (previous >> 30)).wrapping_mul(1_664_525))
                .wrapping_add(key[j])
                .wrapping_add(j as u32);
            i += 1;
            j += 1;
            if i >= N {
                mt[0] = mt[N - 1];
                i = 1;
            }
            if j >= key.len() {
                j = 0;
            }
        }
        for _ in 0..N - 1 {
            let previous = mt[i - 1];
            mt[i] = (mt[i] ^ (previous ^ (previous >> 30)).wrapping_mul(1_566_083_941))
                .wrapping_sub(i as u32);
            i += 1;
            if i >= N {
                mt[0] = mt[N - 1];
                i = 1;
            }
        }
        mt[0] = 0x8000_0000;
        random
    }

    /// The next 32 bits (`genrand_int32`).
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= N {
            self.twist();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    fn twist(&mut self) {
        let mt = &mut self.state;
        for k in 0..N {
            let y = (mt[k] & UPPER_MASK) | (mt[(k + 1) % N] & LOWER_MASK);
            let mag = if y & 1 == 0 { 0 } else { MATRIX_A };
            mt[k] = mt[(k + M) % N] ^ (y >> 1) ^ mag;
        }
        self.index = 0;
    }

    /// `random.random()`: 53 random bits as a float in [0, 1).
    pub fn random(&mut self) -> f64 {
        let a = self.next_u32() >> 5;
        let b = self.next_u32() >> 6;
        (a as f64 * 67_108_864.0 + b as f64) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// `random.getrandbits(k)` for `k` from 0 to 64 (CPython's words, least significant
    /// first, each the top bits of a draw).
    pub fn getrandbits(&mut self, k: u32) -> u64 {
        match k {
            0 => 0,
            1..=32 => u64::from(self.next_u32() >> (32 - k)),
            _ => {
                let low = u64::from(self.next_u32());
                let high = u64::from(self.next_u32() >> (64 - k.min(64)));
                low | (high << 32)
            }
        }
    }

    /// `random.randrange(start, stop)`: uniform in `start..stop`.
    pub fn randrange(&mut self, start: i64, stop: i64) -> Result<i64, EmptyRange> {
        if stop <= start {
            return Err(EmptyRange { start, stop });
        }
        let width = (stop as i128 - start as i128) as u64;
        Ok((start as i128 + self.below(width) as i128) as i64)
    }

    /// `random.randint(a, b)`: uniform in `a..=b`.
    pub fn randint(&mut self, a: i64, b: i64) -> Result<i64, EmptyRange> {
        self.randrange(a, b.checked_add(1).ok_or(EmptyRange { start: a, stop: b })?)
    }

    /// CPython's `_randbelow_with_getrandbits(n)`: draws of `n.bit_length()` bits until
    /// one is below `n` (`n` at least 1).
    fn below(&mut self, n: u64) -> u64 {
        let k = 64 - n.leading_zeros();
        loop {
            let r = self.getrandbits(k);
            if r < n {
                return r;
            }
        }
    }
}
