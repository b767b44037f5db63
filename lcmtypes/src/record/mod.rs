//! Recording LCM traffic into MCAP and playing it back.
//!
//! * [`TypeRegistry`] knows the chairlift types: fingerprint → full name and the
//!   `.lcm` text, so a recording is self-describing.
//! * [`Recorder`] writes messages into an MCAP file: message encoding `lcm`, one
//!   MCAP channel per (LCM channel, type), schema encoding `lcm` with the type's
//!   `.lcm` text as data, and the fingerprint (`0x…`, 16 hex digits) and type name
//!   in the channel metadata. Traffic of unknown types is recorded too, on a
//!   channel without schema. [`RecordingFile`] writes to a temporary file and
//!   renames it into place only when the recording is finished.
//! * [`read_recording`] and [`replay`] put a recording back on the bus with the
//!   recorded timing, scaled by a speed factor.

mod recorder;
mod registry;
mod replay;

pub use recorder::{record_until, ChannelSummary, Compression, Recorder, RecordingFile, RecordSummary};
pub use registry::{TypeInfo, TypeRegistry};
pub use replay::{read_recording, replay, replay_with_progress, ReplayMessage, ReplaySummary};

use std::path::PathBuf;

/// Metadata key of a channel's type fingerprint, `0x` and 16 hex digits.
pub const META_FINGERPRINT: &str = "fingerprint";
/// Metadata key of a channel's type name (`chairlift.pose_t`), when known.
pub const META_TYPE: &str = "lcm_type";
/// MCAP message (and schema) encoding of LCM data.
pub const LCM_ENCODING: &str = "lcm";

/// Everything recording and replay can report; each names the file or channel.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a readable MCAP file: {source}")]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    #[error("{path}: channel {channel:?} has message encoding {encoding:?}, expected \"lcm\"")]
    NotLcm { path: PathBuf, channel: String, encoding: String },
    #[error("replay speed {0} must be a positive finite number")]
    BadSpeed(f64),
    #[error(transparent)]
    Bus(#[from] crate::transport::BusError),
}

/// The fingerprint an LCM buffer starts with, if it has 8 bytes.
pub fn fingerprint_of(data: &[u8]) -> Option<u64> {
    data.get(..8).map(|b| u64::from_be_bytes(b.try_into().expect("8 bytes")))
}
