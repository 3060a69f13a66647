//! Counter-based random numbers: every draw is a hash of (seed, stream, counters), so a result
//! never depends on the order in which threads ask for numbers. SplitMix64's finaliser
//! (Steele, Lea & Flood 2014) is the mixing function.

/// Streams keep the draws of different purposes independent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Consumption: one draw per (step, particle id).
    Consume = 1,
    /// Feed-port insertion.
    Feed = 2,
    /// Prefill insertion.
    Prefill = 3,
}

#[inline]
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A 64-bit hash of the seed, stream and two counters.
pub fn hash(seed: u64, stream: Stream, a: u64, b: u64) -> u64 {
    mix(mix(mix(mix(seed) ^ stream as u64) ^ a) ^ b)
}

/// Uniform in [0, 1) from 53 bits of a hash.
pub fn uniform(seed: u64, stream: Stream, a: u64, b: u64) -> f64 {
    (hash(seed, stream, a, b) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A sequential generator for serial code (insertion): draw `k` is `uniform(seed, stream,
/// event, k)`, so the sequence is fixed by (seed, stream, event).
pub struct Seq {
    seed: u64,
    stream: Stream,
    event: u64,
    k: u64,
}

impl Seq {
    /// Generator for one event (e.g. one insertion step).
    pub fn new(seed: u64, stream: Stream, event: u64) -> Self {
        Seq {
            seed,
            stream,
            event,
            k: 0,
        }
    }
    /// Next uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.k += 1;
        uniform(self.seed, self.stream, self.event, self.k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_is_uniform_enough_and_stream_dependent() {
        let n = 200_000u64;
        let mean: f64 = (0..n)
            .map(|k| uniform(7, Stream::Consume, 3, k))
            .sum::<f64>()
            / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        assert_ne!(hash(7, Stream::Consume, 1, 2), hash(7, Stream::Feed, 1, 2));
        assert_ne!(
            hash(7, Stream::Consume, 1, 2),
            hash(7, Stream::Consume, 2, 1)
        );
    }
}

#[cfg(test)]
mod small_p {
    use super::*;
    #[test]
    fn small_probabilities_are_unbiased() {
        let mut hits = [0u64; 4];
        let ps = [1e-4, 1e-3, 1e-2, 0.1];
        let mut n = 0u64;
        for step in (50..=20_000u64).step_by(50) {
            for id in 1..=5_000u64 {
                let u = uniform(99, Stream::Consume, step, id);
                for k in 0..4 {
                    hits[k] += (u < ps[k]) as u64;
                }
                n += 1;
            }
        }
        for k in 0..4 {
            let e = ps[k] * n as f64;
            let s = (e * (1.0 - ps[k])).sqrt();
            println!("p = {}: {} hits vs {e:.0} ± {s:.0}", ps[k], hits[k]);
            assert!((hits[k] as f64 - e).abs() < 4.0 * s);
        }
    }
}
