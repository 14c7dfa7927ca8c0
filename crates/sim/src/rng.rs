//! Reproducible random streams, derived from a seed, a trial index and a stream name.
//!
//! Every random draw of the simulator comes from a [`Xoshiro256PlusPlus`] generator seeded with
//!
//! ```text
//! s = splitmix64(splitmix64(splitmix64(seed) ^ trial) ^ stream)
//! ```
//!
//! where `splitmix64` is the finaliser of Steele, Lea and Flood's SplitMix64 (a bijection of
//! `u64` with full avalanche), `trial` is the Monte Carlo trial index and `stream` names the
//! consumer ([`Stream`]). A trial's numbers therefore depend on `(seed, trial, stream)` only:
//! not on the number of threads, nor on the order in which trials run, nor on how many numbers
//! another sensor drew. The systematic errors of a stand instance have their own stream, so the
//! same seed gives the same instance whatever the noise does.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The generator used throughout the simulator.
pub type SimRng = Xoshiro256PlusPlus;

/// The consumers of random numbers, each with its own stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Stream {
    /// The per-instance draw of systematic errors (biases, scale factors, encoder phases).
    Systematic,
    /// The encoder's white angle noise and sampling jitter.
    Encoder,
    /// The gyro's white noise and bias instability.
    Gyro,
    /// The centripetal accelerometer's noise.
    Centripetal,
    /// The tangential accelerometer's noise.
    Tangential,
    /// The gyro's bias instability (apart from its white noise, so that the white noise of a
    /// trial is the same whether the instability is on or off).
    GyroDrift,
    /// The centripetal accelerometer's bias instability.
    CentripetalDrift,
    /// The tangential accelerometer's bias instability.
    TangentialDrift,
}

impl Stream {
    /// The stream's number in the seed derivation (stable: changing it changes every output).
    pub const fn id(self) -> u64 {
        match self {
            Self::Systematic => 0x5359_5354,       // "SYST"
            Self::Encoder => 0x454e_4344,          // "ENCD"
            Self::Gyro => 0x4759_524f,             // "GYRO"
            Self::Centripetal => 0x4143_434e,      // "ACCN"
            Self::Tangential => 0x4143_4354,       // "ACCT"
            Self::GyroDrift => 0x4744_5246,        // "GDRF"
            Self::CentripetalDrift => 0x4e44_5246, // "NDRF"
            Self::TangentialDrift => 0x5444_5246,  // "TDRF"
        }
    }
}

/// The SplitMix64 finaliser: a bijective 64-bit mixer.
///
/// `z = x + 0x9e3779b97f4a7c15; z = (z ^ z>>30) * 0xbf58476d1ce4e5b9;
/// z = (z ^ z>>27) * 0x94d049bb133111eb; z ^ z>>31`.
pub const fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The 64-bit seed of stream `stream` of trial `trial` under the run seed `seed`.
pub const fn derive_seed(seed: u64, trial: u64, stream: Stream) -> u64 {
    splitmix64(splitmix64(splitmix64(seed) ^ trial) ^ stream.id())
}

/// A generator for stream `stream` of trial `trial` under the run seed `seed`.
///
/// # Examples
///
/// ```
/// use rand::RngExt;
/// use ratefuse_sim::rng::{Stream, stream_rng};
///
/// let a: u64 = stream_rng(7, 3, Stream::Gyro).random();
/// let b: u64 = stream_rng(7, 3, Stream::Gyro).random();
/// let c: u64 = stream_rng(7, 4, Stream::Gyro).random();
/// assert_eq!(a, b);
/// assert_ne!(a, c);
/// ```
pub fn stream_rng(seed: u64, trial: u64, stream: Stream) -> SimRng {
    SimRng::seed_from_u64(derive_seed(seed, trial, stream))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_reference_values() {
        // SplitMix64 seeded with 0 (state increments by the golden gamma before mixing):
        // the first outputs of the reference generator.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
        assert_eq!(splitmix64(0x9e37_79b9_7f4a_7c15), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn derived_seeds_differ_across_trials_and_streams() {
        let mut seen = std::collections::HashSet::new();
        for trial in 0..1000 {
            for stream in [
                Stream::Systematic,
                Stream::Encoder,
                Stream::Gyro,
                Stream::Centripetal,
                Stream::Tangential,
                Stream::GyroDrift,
                Stream::CentripetalDrift,
                Stream::TangentialDrift,
            ] {
                assert!(seen.insert(derive_seed(42, trial, stream)));
            }
        }
    }
}
