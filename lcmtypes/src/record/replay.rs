//! Reading an MCAP recording back and publishing it with the recorded timing.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::{RecordError, LCM_ENCODING};
use crate::transport::Publisher;

/// One recorded message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReplayMessage {
    pub channel: String,
    /// Receive time at recording, nanoseconds since the epoch.
    pub log_time_ns: u64,
    pub data: Vec<u8>,
}

/// What a replay did.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplaySummary {
    pub messages: u64,
    pub bytes: u64,
    /// Recorded span, first to last message, seconds.
    pub recorded_seconds: f64,
    /// Wall time the replay took, seconds.
    pub seconds: f64,
    /// True if `stop` ended the replay early.
    pub interrupted: bool,
}

/// Every message of an MCAP recording, in log-time order (stable for equal times).
/// Channels whose message encoding is not `lcm` are an error.
pub fn read_recording(path: &Path) -> Result<Vec<ReplayMessage>, RecordError> {
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io { path: path.into(), source })?;
    let mcap_err = |source| RecordError::Mcap { path: PathBuf::from(path), source };
    let mut out = Vec::new();
    for message in mcap::MessageStream::new(&bytes).map_err(mcap_err)? {
        let message = message.map_err(mcap_err)?;
        if message.channel.message_encoding != LCM_ENCODING {
            return Err(RecordError::NotLcm {
                path: path.into(),
                channel: message.channel.topic.clone(),
                encoding: message.channel.message_encoding.clone(),
            });
        }
        out.push(ReplayMessage {
            channel: message.channel.topic.clone(),
            log_time_ns: message.log_time,
            data: message.data.into_owned(),
        });
    }
    out.sort_by_key(|m| m.log_time_ns);
    Ok(out)
}

/// Publishes `messages` (sorted by time) with their recorded spacing divided by
/// `speed`; the first goes out at once. Returns early if `stop` becomes true.
pub fn replay(
    messages: &[ReplayMessage],
    publisher: &Publisher,
    speed: f64,
    stop: &AtomicBool,
) -> Result<ReplaySummary, RecordError> {
    replay_with_progress(messages, publisher, speed, stop, |_| {})
}

/// As [`replay`], calling `published` after each message goes out.
pub fn replay_with_progress(
    messages: &[ReplayMessage],
    publisher: &Publisher,
    speed: f64,
    stop: &AtomicBool,
    mut published: impl FnMut(&ReplayMessage),
) -> Result<ReplaySummary, RecordError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(RecordError::BadSpeed(speed));
    }
    let start = Instant::now();
    let t0 = messages.first().map_or(0, |m| m.log_time_ns);
    let mut summary = ReplaySummary { messages: 0, bytes: 0, recorded_seconds: 0.0, seconds: 0.0, interrupted: false };
    for m in messages {
        let offset = Duration::from_secs_f64(m.log_time_ns.saturating_sub(t0) as f64 * 1e-9 / speed);
        if !sleep_until(start + offset, stop) {
            summary.interrupted = true;
            break;
        }
        publisher.publish_raw(&m.channel, &m.data)?;
        published(m);
        summary.messages += 1;
        summary.bytes += m.data.len() as u64;
    }
    if let (Some(a), Some(b)) = (messages.first(), messages.last()) {
        summary.recorded_seconds = b.log_time_ns.saturating_sub(a.log_time_ns) as f64 * 1e-9;
    }
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}

/// Sleeps until `when` in slices of at most 50 ms; false if `stop` was raised.
fn sleep_until(when: Instant, stop: &AtomicBool) -> bool {
    loop {
        if stop.load(Ordering::Relaxed) {
            return false;
        }
        let left = when.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return true;
        }
        std::thread::sleep(left.min(Duration::from_millis(50)));
    }
}
