//! A small deterministic random number generator for the plant's noise and turbulence
//! (docs/plant-options.md §7): xoshiro256** (Blackman & Vigna) seeded through SplitMix64, and
//! standard normal variates by Marsaglia's polar method (which yields pairs; the second is
//! kept as a spare).
//!
//! The whole generator state is four `u64` words plus the spare, and saves to
//! [`Rng::N_SAVE_F64`] finite `f64` values: each word as two exact 32-bit halves (an `f64`
//! bit pattern could be a NaN, which an FMU-state layer may refuse or canonicalise), then a
//! 0/1 flag and the spare. Restoring them continues the sequence bit for bit.
#![forbid(unsafe_code)]

/// xoshiro256** with a cached second normal variate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
}

/// One step of SplitMix64 (Vigna), the recommended seeder of the xoshiro family.
#[inline]
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

const TWO_32: f64 = 4_294_967_296.0;

impl Rng {
    /// Values [`Rng::save`] writes.
    pub const N_SAVE_F64: usize = 10;

    /// The generator for `seed`: the four state words are the first four SplitMix64 outputs
    /// (never all zero, since SplitMix64 is a bijection of a counter).
    pub fn new(seed: u64) -> Rng {
        let mut sm = seed;
        let s = [splitmix64(&mut sm), splitmix64(&mut sm), splitmix64(&mut sm), splitmix64(&mut sm)];
        Rng { s, spare: None }
    }

    /// A generator with the given raw state (for reference tests). `None` if all words are 0.
    pub fn from_state(s: [u64; 4]) -> Option<Rng> {
        (s != [0; 4]).then_some(Rng { s, spare: None })
    }

    /// Next 64 random bits (xoshiro256**).
    #[inline]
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

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A standard normal variate (mean 0, variance 1), Marsaglia's polar method.
    #[inline]
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * crate::fmath::ln(s) / s).sqrt();
                self.spare = Some(v * f);
                return u * f;
            }
        }
    }

    /// Append the state as [`Rng::N_SAVE_F64`] finite values (exact integers, flag, spare).
    pub fn save(&self, out: &mut Vec<f64>) {
        let mut v = [0.0; Self::N_SAVE_F64];
        for (pair, w) in v.chunks_exact_mut(2).zip(self.s) {
            pair.copy_from_slice(&[(w >> 32) as f64, (w & 0xFFFF_FFFF) as f64]);
        }
        if let Some(z) = self.spare {
            v[Self::N_SAVE_F64 - 2..].copy_from_slice(&[1.0, z]);
        }
        out.extend_from_slice(&v);
    }

    /// Restore what [`Rng::save`] wrote.
    pub fn load(values: &[f64]) -> Result<Rng, String> {
        if values.len() != Self::N_SAVE_F64 {
            return Err(format!("random generator state: {} values, expected {}", values.len(), Self::N_SAVE_F64));
        }
        let half = |v: f64| -> Result<u64, String> {
            if (0.0..TWO_32).contains(&v) && v.fract() == 0.0 {
                Ok(v as u64)
            } else {
                Err(format!("random generator state: {v} is not a 32-bit word"))
            }
        };
        let mut s = [0u64; 4];
        for (i, w) in s.iter_mut().enumerate() {
            *w = (half(values[2 * i])? << 32) | half(values[2 * i + 1])?;
        }
        if s == [0; 4] {
            return Err("random generator state: all words are zero".into());
        }
        let spare = if values[8] == 0.0 {
            None
        } else if values[8] == 1.0 && values[9].is_finite() {
            Some(values[9])
        } else {
            return Err("random generator state: bad spare flag or value".into());
        };
        Ok(Rng { s, spare })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro256starstar_matches_the_reference_sequence() {
        // The reference implementation (xoshiro256starstar.c) from state {1, 2, 3, 4}: the
        // first outputs, computed by hand from the algorithm: 11520 = rotl(2·5, 7)·9, then 0
        // (s1 became 0), then 1509978240 and 1215971899390074240.
        let mut r = Rng::from_state([1, 2, 3, 4]).unwrap();
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(got, [11520, 0, 1509978240, 1215971899390074240]);
        assert!(Rng::from_state([0; 4]).is_none());
    }

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // splitmix64.c from seed 0: the first output is the well-known 0xE220A8397B1DCDAF.
        let mut s = 0u64;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn seeds_reproduce_and_differ() {
        let a: Vec<f64> = {
            let mut r = Rng::new(42);
            (0..100).map(|_| r.normal()).collect()
        };
        let b: Vec<f64> = {
            let mut r = Rng::new(42);
            (0..100).map(|_| r.normal()).collect()
        };
        let c: Vec<f64> = {
            let mut r = Rng::new(43);
            (0..100).map(|_| r.normal()).collect()
        };
        assert_eq!(
            a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        assert!(a.iter().zip(&c).all(|(x, y)| x != y));
    }

    #[test]
    fn normal_has_unit_variance_within_the_sample_tolerance() {
        // n independent N(0,1): the sample mean has standard error 1/√n and the sample
        // variance 2^½/√n (Var s² = 2σ⁴/n). Tolerance: 4 standard errors (a false alarm
        // about once in 16 000 seeds; the seed is fixed, so the test is deterministic).
        let n = 1_000_000;
        let mut r = Rng::new(7);
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = r.normal();
            s1 += z;
            s2 += z * z;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let se = 1.0 / (n as f64).sqrt();
        assert!(mean.abs() < 4.0 * se, "mean {mean}");
        assert!((var - 1.0).abs() < 4.0 * 2f64.sqrt() * se, "var {var}");
        // Uniforms stay in [0, 1).
        assert!((0..10_000).all(|_| (0.0..1.0).contains(&r.uniform())));
    }

    #[test]
    fn save_and_load_continue_bit_for_bit_including_the_spare() {
        let mut r = Rng::new(99);
        for skip in [0usize, 1] {
            for _ in 0..(3 + skip) {
                r.normal();
            }
            let mut v = Vec::new();
            r.save(&mut v);
            assert_eq!(v.len(), Rng::N_SAVE_F64);
            assert!(v.iter().all(|x| x.is_finite()));
            let mut back = Rng::load(&v).unwrap();
            assert_eq!(back, r);
            for _ in 0..10 {
                assert_eq!(back.normal().to_bits(), r.normal().to_bits());
            }
        }
        let mut bad = Vec::new();
        Rng::new(1).save(&mut bad);
        bad[0] = 0.5;
        assert!(Rng::load(&bad).is_err());
        assert!(Rng::load(&[0.0; 10]).is_err());
    }
}
