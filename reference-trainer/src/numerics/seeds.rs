//! Independent, reproducible random streams: one per (run seed, epoch, task, phase),
//! so results do not depend on thread count or on the order work is scheduled in;
//! and the normal draws taken from them.

use rmrl_gts_core::Pcg32;

/// What a stream is for.
#[derive(Clone, Copy, Debug)]
pub enum Phase {
    Init = 0,
    Train = 1,
    Valid = 2,
    EvalPre = 3,
    EvalPost = 4,
}

/// SplitMix64's finaliser: a well-mixed 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

pub fn stream(seed: u64, epoch: u64, task: u64, phase: Phase) -> Pcg32 {
    let key = mix(mix(mix(seed) ^ epoch) ^ task);
    Pcg32::new(key, phase as u64)
}

/// A standard normal draw by Box–Muller (one of the pair; simple and reproducible).
pub fn standard_normal(rng: &mut Pcg32) -> f64 {
    let u1 = 1.0 - rng.next_unit(); // (0, 1]
    let u2 = rng.next_unit();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
