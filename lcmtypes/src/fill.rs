//! Deterministic message filling: every generated type implements [`Fill`], which
//! fills each field in declaration order (arrays row-major, nested types
//! recursively) from a SplitMix64 stream. Array-size members get 0..=3 and their
//! arrays that many elements; strings 0..=8 letters; floats are exactly
//! representable values, so C and Rust agree bit for bit.
//!
//! The compatibility tests generate the same filling in C over lcm-gen's C
//! bindings (`codegen::c_fill`) and compare the encodings byte for byte; the
//! property tests use random seeds to get random messages.

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, and easy to repeat in C.
#[derive(Debug, Clone)]
pub struct FillRng {
    state: u64,
}

impl FillRng {
    pub fn new(seed: u64) -> Self {
        FillRng { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    pub fn i8(&mut self) -> i8 {
        self.next_u64() as i8
    }
    pub fn i16(&mut self) -> i16 {
        self.next_u64() as i16
    }
    pub fn i32(&mut self) -> i32 {
        self.next_u64() as i32
    }
    pub fn i64(&mut self) -> i64 {
        self.next_u64() as i64
    }
    pub fn u8(&mut self) -> u8 {
        self.next_u64() as u8
    }
    pub fn bool(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }
    /// A multiple of 1/64 in [-65536, 65536): exact in f32.
    pub fn f32(&mut self) -> f32 {
        ((self.next_u64() >> 41) as i64 - (1 << 22)) as f32 / 64.0
    }
    /// A multiple of 1/1024 in [-2^42, 2^42): exact in f64.
    pub fn f64(&mut self) -> f64 {
        ((self.next_u64() >> 11) as i64 - (1 << 52)) as f64 / 1024.0
    }
    /// 0 to 8 lowercase letters.
    pub fn string(&mut self) -> String {
        let n = self.next_u64() % 9;
        (0..n).map(|_| (b'a' + (self.next_u64() % 26) as u8) as char).collect()
    }
    /// An array size, 0 to 3.
    pub fn count(&mut self) -> u64 {
        self.next_u64() % 4
    }
}

/// A message filled deterministically from a seed.
pub trait Fill: Sized {
    fn fill(rng: &mut FillRng) -> Self;
    fn filled(seed: u64) -> Self {
        Self::fill(&mut FillRng::new(seed))
    }
}
