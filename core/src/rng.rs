//! The engine's only source of randomness: PCG32 (XSH-RR 64/32, O'Neill 2014).
//!
//! Small (two words of state, trivially saved in a snapshot), fast, and the
//! same bits on every platform. Exposed through `rand_core` so that callers
//! can treat it like any other generator.

use core::convert::Infallible;
use rand_core::{SeedableRng, TryRng};

const MULTIPLIER: u64 = 6_364_136_223_846_793_005;
/// 2⁻⁵³: turns 53 random bits into a double in [0, 1).
pub(crate) const UNIT: f64 = 1.0 / (1u64 << 53) as f64;

/// PCG32 with a selectable stream.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
    increment: u64,
}

impl Pcg32 {
    /// The reference seeding procedure (`pcg32_srandom_r`).
    pub const fn new(seed: u64, stream: u64) -> Self {
        let increment = (stream << 1) | 1;
        let mut rng = Pcg32 { state: 0, increment };
        rng.step();
        rng.state = rng.state.wrapping_add(seed);
        rng.step();
        rng
    }

    /// The engine's generator for a 64-bit seed (SPEC §6): SplitMix64 expands
    /// the seed into PCG's initial state and its stream, so that consecutive
    /// seeds (0, 1, 2, … as multi-seed experiments use) give unrelated streams.
    /// Seeding PCG directly with them does not: the first draws of seeds
    /// 1000..4999 on one stream fail a χ² test at p ≈ 4e-22.
    pub const fn from_seed_u64(seed: u64) -> Self {
        let mut expander = SplitMix64(seed);
        let state = expander.next();
        Pcg32::new(state, expander.next())
    }

    /// The raw words, for snapshots.
    pub(crate) const fn words(&self) -> (u64, u64) {
        (self.state, self.increment)
    }

    /// Rebuilds from raw words; `None` if the increment is even (not a PCG state).
    pub(crate) const fn from_words(state: u64, increment: u64) -> Option<Self> {
        if increment & 1 == 1 { Some(Pcg32 { state, increment }) } else { None }
    }

    const fn step(&mut self) {
        self.state = self.state.wrapping_mul(MULTIPLIER).wrapping_add(self.increment);
    }

    fn next(&mut self) -> u32 {
        let old = self.state;
        self.step();
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// 53 random bits, the top of two outputs.
    pub fn next_bits53(&mut self) -> u64 {
        (u64::from(self.next()) << 32 | u64::from(self.next())) >> 11
    }

    /// A uniform double in [0, 1): `next_bits53() · 2⁻⁵³`.
    pub fn next_unit(&mut self) -> f64 {
        self.next_bits53() as f64 * UNIT
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit counter through a strong
/// finaliser, the standard way to expand one seed word into generator state.
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub(crate) const fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

impl TryRng for Pcg32 {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.next())
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(u64::from(self.next()) << 32 | u64::from(self.next()))
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        rand_core::utils::fill_bytes_via_next_word(dst, || self.try_next_u32())
    }
}

impl SeedableRng for Pcg32 {
    type Seed = [u8; 16];

    fn from_seed(seed: [u8; 16]) -> Self {
        let mut word = [0u8; 8];
        word.copy_from_slice(&seed[..8]);
        let state = u64::from_le_bytes(word);
        word.copy_from_slice(&seed[8..]);
        Pcg32::new(state, u64::from_le_bytes(word))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::Rng;

    #[test]
    fn matches_the_reference_pcg32_demo_sequence() {
        // pcg32-demo from the PCG reference C library: seed 42, sequence 54.
        let mut rng = Pcg32::new(42, 54);
        let expected = [0xa15c02b7u32, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e];
        for e in expected {
            assert_eq!(rng.next_u32(), e);
        }
    }

    #[test]
    fn splitmix64_matches_its_reference_outputs() {
        // The first outputs of SplitMix64 seeded with 1234567, as Rosetta Code's
        // "Pseudo-random numbers/Splitmix64" task lists them.
        let mut s = SplitMix64(1_234_567);
        let expected = [6_457_827_717_110_365_317u64, 3_203_168_211_198_807_973, 9_817_491_932_198_370_423];
        for e in expected {
            assert_eq!(s.next(), e);
        }
    }

    #[test]
    fn unit_draws_lie_in_the_half_open_interval() {
        let mut rng = Pcg32::new(7, 1);
        for _ in 0..10_000 {
            let u = rng.next_unit();
            assert!((0.0..1.0).contains(&u));
        }
    }

    #[test]
    fn words_round_trip() {
        let mut a = Pcg32::new(3, 9);
        a.next_unit();
        let (s, i) = a.words();
        let mut b = Pcg32::from_words(s, i).unwrap();
        assert_eq!(a.next_unit(), b.next_unit());
        assert!(Pcg32::from_words(1, 2).is_none());
    }
}
