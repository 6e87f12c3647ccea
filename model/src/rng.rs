//! A small deterministic random source: Monte-Carlo sampling and sensor noise.
//!
//! SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators",
//! OOPSLA). Chosen over a crate so that a seed gives the same samples in every build and
//! version of this tool: reproducibility from a seed is a requirement, and a generic RNG crate
//! does not promise a stable stream across its releases.

/// SplitMix64 state.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator for stream `stream` of seed `seed`: independent streams for parallel samples.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut g = SplitMix64(seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
        g.next_u64(); // decorrelate neighbouring streams
        g
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi].
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Uniform index in 0..n (n > 0).
    pub fn index(&mut self, n: usize) -> usize {
        ((self.next_f64() * n as f64) as usize).min(n - 1)
    }
}

/// Gaussian noise source (Box–Muller on SplitMix64).
#[derive(Debug, Clone)]
pub struct Noise {
    rng: SplitMix64,
    spare: Option<f64>,
}

impl Noise {
    /// Stream `stream` of `seed`.
    pub fn new(seed: u64, stream: u64) -> Noise {
        Noise {
            rng: SplitMix64::new(seed, stream),
            spare: None,
        }
    }

    /// A standard normal sample.
    pub fn standard(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let u1 = self.rng.next_f64().max(f64::MIN_POSITIVE);
        let u2 = self.rng.next_f64();
        let r = (-2.0 * u1.ln()).sqrt();
        let t = std::f64::consts::TAU * u2;
        self.spare = Some(r * t.sin());
        r * t.cos()
    }

    /// `value` plus noise of standard deviation `sigma` (exact when sigma is 0).
    pub fn add(&mut self, value: f64, sigma: f64) -> f64 {
        if sigma == 0.0 {
            value
        } else {
            value + sigma * self.standard()
        }
    }
}
