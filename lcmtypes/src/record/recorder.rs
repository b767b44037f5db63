//! Writing LCM messages into an MCAP file.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use mcap::records::MessageHeader;

use super::{fingerprint_of, RecordError, TypeRegistry, LCM_ENCODING, META_FINGERPRINT, META_TYPE};
use crate::transport::Lcm;

/// Chunk compression of a recording (PyPI's mcap reads all three).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    #[default]
    None,
    /// Zstandard: depth frames shrink several times at modest CPU cost.
    Zstd,
    Lz4,
}

impl Compression {
    fn to_mcap(self) -> Option<mcap::Compression> {
        match self {
            Compression::None => None,
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
        }
    }
}

impl std::str::FromStr for Compression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Compression::None),
            "zstd" => Ok(Compression::Zstd),
            "lz4" => Ok(Compression::Lz4),
            other => Err(format!("compression {other:?}: expected none, zstd or lz4")),
        }
    }
}

/// Per MCAP channel: what was recorded on it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelSummary {
    pub channel: String,
    /// The chairlift type name, if the fingerprint is known.
    pub type_name: Option<String>,
    /// `0x` + 16 hex digits; `None` for messages shorter than 8 bytes.
    pub fingerprint: Option<String>,
    pub messages: u64,
    pub bytes: u64,
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecordSummary {
    pub messages: u64,
    pub bytes: u64,
    /// Messages whose fingerprint no known type has.
    pub unknown_messages: u64,
    /// First and last receive time, microseconds since the epoch.
    pub first_utime: Option<i64>,
    pub last_utime: Option<i64>,
    pub channels: Vec<ChannelSummary>,
}

struct ChannelState {
    id: u16,
    sequence: u32,
    summary: ChannelSummary,
}

/// Writes LCM messages into MCAP; see the module overview for the layout.
pub struct Recorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    registry: TypeRegistry,
    schema_ids: HashMap<u64, u16>,
    channels: HashMap<(String, Option<u64>), ChannelState>,
    summary: RecordSummary,
    path: PathBuf,
}

impl<W: Write + Seek> Recorder<W> {
    /// Uncompressed chunks; `path` only names the output in errors.
    pub fn new(out: W, registry: TypeRegistry, path: &Path) -> Result<Self, RecordError> {
        Self::with_compression(out, registry, path, Compression::None)
    }

    pub fn with_compression(
        out: W,
        registry: TypeRegistry,
        path: &Path,
        compression: Compression,
    ) -> Result<Self, RecordError> {
        let options = mcap::WriteOptions::new()
            .compression(compression.to_mcap())
            .profile("")
            .library(concat!("chairlift-record ", env!("CARGO_PKG_VERSION")));
        let writer = options.create(out).map_err(|source| RecordError::Mcap { path: path.into(), source })?;
        Ok(Recorder {
            writer,
            registry,
            schema_ids: HashMap::new(),
            channels: HashMap::new(),
            summary: RecordSummary::default(),
            path: path.to_path_buf(),
        })
    }

    fn mcap_err(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap { path: self.path.clone(), source }
    }

    /// Records one message as received at `recv_utime` (µs since the epoch).
    pub fn record(&mut self, channel: &str, data: &[u8], recv_utime: i64) -> Result<(), RecordError> {
        let fingerprint = fingerprint_of(data);
        let key = (channel.to_string(), fingerprint);
        if !self.channels.contains_key(&key) {
            let state = self.add_channel(channel, fingerprint)?;
            self.channels.insert(key.clone(), state);
        }
        let state = self.channels.get_mut(&key).expect("inserted above");
        let time_ns = u64::try_from(recv_utime).unwrap_or(0).saturating_mul(1000);
        let header = MessageHeader { channel_id: state.id, sequence: state.sequence, log_time: time_ns, publish_time: time_ns };
        state.sequence = state.sequence.wrapping_add(1);
        state.summary.messages += 1;
        state.summary.bytes += data.len() as u64;
        let known = state.summary.type_name.is_some();
        self.writer.write_to_known_channel(&header, data).map_err(|e| self.mcap_err(e))?;
        let s = &mut self.summary;
        s.messages += 1;
        s.bytes += data.len() as u64;
        s.unknown_messages += u64::from(!known);
        s.first_utime = Some(s.first_utime.map_or(recv_utime, |t| t.min(recv_utime)));
        s.last_utime = Some(s.last_utime.map_or(recv_utime, |t| t.max(recv_utime)));
        Ok(())
    }

    fn add_channel(&mut self, channel: &str, fingerprint: Option<u64>) -> Result<ChannelState, RecordError> {
        let info = fingerprint.and_then(|f| self.registry.get(f)).cloned();
        let mut metadata = BTreeMap::new();
        if let Some(f) = fingerprint {
            metadata.insert(META_FINGERPRINT.to_string(), format!("{f:#018x}"));
        }
        let schema_id = match &info {
            Some(info) => {
                metadata.insert(META_TYPE.to_string(), info.name.clone());
                match self.schema_ids.get(&info.fingerprint) {
                    Some(&id) => id,
                    None => {
                        let id = self
                            .writer
                            .add_schema(&info.name, LCM_ENCODING, info.schema.as_bytes())
                            .map_err(|e| self.mcap_err(e))?;
                        self.schema_ids.insert(info.fingerprint, id);
                        id
                    }
                }
            }
            None => 0,
        };
        let id = self.writer.add_channel(schema_id, channel, LCM_ENCODING, &metadata).map_err(|e| self.mcap_err(e))?;
        Ok(ChannelState {
            id,
            sequence: 0,
            summary: ChannelSummary {
                channel: channel.to_string(),
                type_name: info.map(|i| i.name),
                fingerprint: fingerprint.map(|f| format!("{f:#018x}")),
                messages: 0,
                bytes: 0,
            },
        })
    }

    /// Messages and bytes so far (cheap; [`Recorder::summary`] copies every channel).
    pub fn summary_counts(&self) -> (u64, u64) {
        (self.summary.messages, self.summary.bytes)
    }

    pub fn summary(&self) -> RecordSummary {
        let mut s = self.summary.clone();
        s.channels = self.channels.values().map(|c| c.summary.clone()).collect();
        s.channels.sort_by(|a, b| (&a.channel, &a.fingerprint).cmp(&(&b.channel, &b.fingerprint)));
        s
    }

    /// Writes the summary section and the end of the file; returns the output.
    pub fn finish(mut self) -> Result<(RecordSummary, W), RecordError> {
        let summary = self.summary();
        self.writer.finish().map_err(|e| self.mcap_err(e))?;
        Ok((summary, self.writer.into_inner()))
    }
}

/// A recording into a file that appears under its name only when finished:
/// written to a temporary file beside it, renamed by [`RecordingFile::finish`],
/// removed if dropped unfinished.
pub struct RecordingFile {
    recorder: Option<Recorder<BufWriter<File>>>,
    tmp: PathBuf,
    dest: PathBuf,
}

impl RecordingFile {
    pub fn create(dest: &Path, registry: TypeRegistry) -> Result<Self, RecordError> {
        Self::create_with(dest, registry, Compression::None)
    }

    pub fn create_with(dest: &Path, registry: TypeRegistry, compression: Compression) -> Result<Self, RecordError> {
        let name = dest.file_name().ok_or_else(|| RecordError::Io {
            path: dest.into(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
        })?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".{}.tmp", std::process::id()));
        let tmp = dest.with_file_name(tmp_name);
        let file = File::create(&tmp).map_err(|source| RecordError::Io { path: tmp.clone(), source })?;
        let recorder = Recorder::with_compression(BufWriter::new(file), registry, dest, compression)?;
        Ok(RecordingFile { recorder: Some(recorder), tmp, dest: dest.to_path_buf() })
    }

    pub fn recorder(&mut self) -> &mut Recorder<BufWriter<File>> {
        self.recorder.as_mut().expect("present until finish")
    }

    pub fn finish(mut self) -> Result<RecordSummary, RecordError> {
        let recorder = self.recorder.take().expect("present until finish");
        let (summary, out) = recorder.finish()?;
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| RecordError::Io { path, source }
        };
        let file = out.into_inner().map_err(|e| e.into_error()).map_err(io(&self.tmp))?;
        file.sync_all().map_err(io(&self.tmp))?;
        std::fs::rename(&self.tmp, &self.dest).map_err(io(&self.dest))?;
        Ok(summary)
    }
}

impl Drop for RecordingFile {
    fn drop(&mut self) {
        if self.recorder.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Records every message on channels matching `channel_regex` until `stop`
/// returns true (asked after every wake-up, at least every 100 ms). The
/// subscription is removed before returning.
pub fn record_until<W: Write + Seek>(
    lcm: &mut Lcm,
    channel_regex: &str,
    recorder: &mut Recorder<W>,
    mut stop: impl FnMut(&Recorder<W>) -> bool,
) -> Result<(), RecordError> {
    let (tx, rx) = mpsc::channel::<(String, Vec<u8>, i64)>();
    let sub = lcm.subscribe_raw(channel_regex, move |m| {
        let _ = tx.send((m.channel.to_string(), m.data.to_vec(), m.recv_utime));
    })?;
    let result = (|| {
        while !stop(recorder) {
            // A raw subscription cannot fail to decode and never panics.
            lcm.handle_timeout(Duration::from_millis(100))?;
            while let Ok((channel, data, utime)) = rx.try_recv() {
                recorder.record(&channel, &data, utime)?;
            }
        }
        Ok(())
    })();
    lcm.unsubscribe(sub)?;
    result
}
