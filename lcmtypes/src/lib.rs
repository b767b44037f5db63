//! LCM message layer of chairlift.
//!
//! The `.lcm` files in this crate's directory are the single source of truth for
//! every message on the bus. Rust types are generated from them at build time;
//! the transport wraps Debian's liblcm.
#![forbid(unsafe_op_in_unsafe_fn)]

/// A type that can be sent over LCM: the encoding lcm-gen defines.
pub trait Message: Sized {
    /// The 64-bit fingerprint lcm-gen computes for this type.
    const FINGERPRINT: u64;
    /// The type's full name, `package.type`.
    const NAME: &'static str;
    /// Encode with the fingerprint in front, exactly as lcm-gen's encoders do.
    fn encode(&self) -> Vec<u8>;
    /// Decode a buffer that starts with the fingerprint.
    fn decode(buf: &[u8]) -> Result<Self, DecodeError>;
}

/// Why a buffer could not be decoded; names the field where decoding stopped.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot decode {type_name}.{field}: {problem}")]
pub struct DecodeError {
    pub type_name: &'static str,
    pub field: String,
    pub problem: String,
}

/// The liblcm transport (FFI): create, publish, subscribe, handle.
pub mod transport;

/// Recording bus traffic into MCAP and replaying it.
pub mod record;
