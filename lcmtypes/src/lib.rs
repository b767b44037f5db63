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
    /// Encode, or say which field makes the message unencodable (a count that does
    /// not match its array, a string with a NUL byte). Processes on the bus use
    /// this, so a bad message is an error to log, never a panic.
    fn try_encode(&self) -> Result<Vec<u8>, EncodeError> {
        Ok(self.encode())
    }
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

/// Why a message could not be encoded (a count member that does not match its
/// array, a string with a NUL byte); names the field.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot encode {type_name}.{field}: {problem}")]
pub struct EncodeError {
    pub type_name: &'static str,
    pub field: String,
    pub problem: String,
}

/// One generated type: full name, fingerprint, and the `.lcm` source it came from
/// (e.g. the schema of an MCAP channel).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeInfo {
    pub name: &'static str,
    pub fingerprint: u64,
    pub lcm_source: &'static str,
}

/// Channel names and the channel prefix (see `lcmtypes/README.md`).
pub mod channels;
pub use channels::channel;

/// The generator (parser, fingerprint, emitters) that `build.rs` runs; public
/// for the compatibility tests.
#[doc(hidden)]
pub mod codegen;

/// Deterministic filling of messages (compatibility and property tests).
pub mod fill;

/// Wire-format runtime of the generated code.
#[doc(hidden)]
pub mod wire;

/// The types of LCM package `chairlift`, generated from `lcmtypes/*.lcm`.
/// `depth_frame_t` is `DepthFrame`, and so on; also re-exported at the crate root.
pub mod chairlift {
    include!(concat!(env!("OUT_DIR"), "/chairlift.rs"));
}
pub use chairlift::{
    Contact, DepthFrame, DualGrasp, DualGraspSet, EpisodeStatus, Grasp, GripperCommand, GripperState, Heartbeat,
    JointSetpoint, JointState, PointCloud, Pose, TYPES,
};

/// Types generated from `tests/codegen_fixtures/` that exercise every feature
/// of the generator; not chairlift messages.
#[doc(hidden)]
pub mod chairlift_fixture {
    include!(concat!(env!("OUT_DIR"), "/chairlift_fixture.rs"));
}

/// The liblcm transport (FFI): create, publish, subscribe, handle.
pub mod transport;
pub mod shutdown;

/// Recording bus traffic into MCAP and replaying it.
pub mod record;
