//! MCAP recordings: every stream of a run in one file that describes itself.
//!
//! Layout of a recording written by [`RecordingWriter`]:
//! - metadata `aris.run_header` first (before any message, so that a truncated file still
//!   says what it is): `json` = the [`RunHeader`] as JSON (full configuration, seed, program
//!   version), plus `seed`, `aris_version` and `start_utc` for a human with `mcap info`;
//! - one channel per stream (topic `/station/<CODE>`, `/correlator/fringes`,
//!   `/calibrator/solutions`, `/calibrator/calibrated`), message encoding `cdr`, schema
//!   encoding `ros2msg` ([`crate::wire`]); log and publish time = observation start + `t_s`;
//! - chunked, zstd-compressed; a chunk is closed at least every [`FLUSH_INTERVAL`] so a crash
//!   loses at most that much;
//! - metadata `aris.end` last, with the message count of every topic: its presence says the
//!   run ended cleanly.
//!
//! [`scan`] reads any recording front to back, also a truncated or damaged one, and says how
//! far it is readable.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::time::{Duration, Instant};

use crate::RunHeader;
use crate::wire::{MESSAGE_ENCODING, SCHEMA_ENCODING, StreamMessage};

/// How often the writer closes a chunk at the latest (bounds what a crash loses).
pub const FLUSH_INTERVAL: Duration = Duration::from_secs(2);
/// Name of the run-header metadata record.
pub const HEADER_METADATA: &str = "aris.run_header";
/// Name of the end-of-recording metadata record.
pub const END_METADATA: &str = "aris.end";

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// A file operation failed.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        cause: std::io::Error,
    },
    /// The MCAP library refused an operation.
    #[error("{path}: MCAP: {cause}")]
    Mcap {
        /// The file.
        path: String,
        /// The error.
        cause: mcap::McapError,
    },
    /// The recording has no run header.
    #[error("{path}: not an aris recording (no {HEADER_METADATA} metadata){detail}")]
    NoHeader {
        /// The file.
        path: String,
        /// More about why (damage found while looking).
        detail: String,
    },
    /// The run header is not valid JSON of a [`RunHeader`].
    #[error("{path}: the run header is damaged: {cause}")]
    BadHeader {
        /// The file.
        path: String,
        /// The JSON error.
        cause: serde_json::Error,
    },
}

/// A channel of a recording being written.
#[derive(Clone, Copy, Debug)]
pub struct Topic(u16);

/// Writes one recording (see the module documentation for the layout).
pub struct RecordingWriter {
    path: String,
    inner: mcap::Writer<BufWriter<File>>,
    names: BTreeMap<u16, String>,
    counts: BTreeMap<u16, u64>,
    epoch_unix_ns: u64,
    last_flush: Instant,
}

impl RecordingWriter {
    /// Create `path` and write the run header. `epoch_unix_ns` is the observation start
    /// (UTC) in nanoseconds since 1970, the origin of every message's log time.
    pub fn create(
        path: &Path,
        header: &RunHeader,
        epoch_unix_ns: u64,
    ) -> Result<Self, RecordingError> {
        let name = path.display().to_string();
        let file = File::create(path).map_err(|cause| RecordingError::Io {
            path: name.clone(),
            cause,
        })?;
        let mcap_err = |cause| RecordingError::Mcap {
            path: name.clone(),
            cause,
        };
        let mut inner = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .profile("ros2")
            .library(format!("aris {}", header.aris_version))
            .create(BufWriter::with_capacity(1 << 20, file))
            .map_err(mcap_err)?;
        let json = serde_json::to_string(header).map_err(|cause| RecordingError::BadHeader {
            path: name.clone(),
            cause,
        })?;
        let metadata = BTreeMap::from([
            ("json".to_string(), json),
            ("seed".to_string(), header.seed.to_string()),
            ("aris_version".to_string(), header.aris_version.clone()),
            ("start_utc".to_string(), header.start_utc.clone()),
        ]);
        inner
            .write_metadata(&mcap::records::Metadata {
                name: HEADER_METADATA.into(),
                metadata,
            })
            .map_err(mcap_err)?;
        Ok(RecordingWriter {
            path: name,
            inner,
            names: BTreeMap::new(),
            counts: BTreeMap::new(),
            epoch_unix_ns,
            last_flush: Instant::now(),
        })
    }

    fn mcap_err(&self) -> impl Fn(mcap::McapError) -> RecordingError + '_ {
        |cause| RecordingError::Mcap {
            path: self.path.clone(),
            cause,
        }
    }

    /// Add the channel of one stream carrying messages of type `T`.
    pub fn add_topic<T: StreamMessage>(&mut self, topic: &str) -> Result<Topic, RecordingError> {
        let schema = self
            .inner
            .add_schema(T::TYPE_NAME, SCHEMA_ENCODING, T::schema().as_bytes())
            .map_err(|cause| RecordingError::Mcap {
                path: self.path.clone(),
                cause,
            })?;
        let id = self
            .inner
            .add_channel(schema, topic, MESSAGE_ENCODING, &BTreeMap::new())
            .map_err(|cause| RecordingError::Mcap {
                path: self.path.clone(),
                cause,
            })?;
        self.names.insert(id, topic.to_string());
        self.counts.insert(id, 0);
        Ok(Topic(id))
    }

    /// Write one encoded message (the bytes of [`crate::wire::encode`], unchanged).
    pub fn write(
        &mut self,
        topic: Topic,
        seq: u64,
        t_s: u32,
        bytes: &[u8],
    ) -> Result<(), RecordingError> {
        let time = self.epoch_unix_ns + u64::from(t_s) * 1_000_000_000;
        let header = mcap::records::MessageHeader {
            channel_id: topic.0,
            // MCAP's sequence is 32-bit; ours fits (one message per second per stream).
            sequence: seq as u32,
            log_time: time,
            publish_time: time,
        };
        let result = self.inner.write_to_known_channel(&header, bytes);
        result.map_err(self.mcap_err())?;
        *self.counts.entry(topic.0).or_default() += 1;
        if self.last_flush.elapsed() >= FLUSH_INTERVAL {
            let result = self.inner.flush();
            result.map_err(self.mcap_err())?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }

    /// Messages written so far per topic.
    pub fn counts(&self) -> BTreeMap<String, u64> {
        self.counts
            .iter()
            .map(|(id, n)| (self.names[id].clone(), *n))
            .collect()
    }

    /// Close the file. With `complete`, first write the `aris.end` record (every stream
    /// ended cleanly); without it the recording stays readable but says it is incomplete.
    pub fn finish(mut self, complete: bool) -> Result<(), RecordingError> {
        if complete {
            let metadata = self
                .counts()
                .into_iter()
                .map(|(k, v)| (k, v.to_string()))
                .collect();
            let result = self.inner.write_metadata(&mcap::records::Metadata {
                name: END_METADATA.into(),
                metadata,
            });
            result.map_err(self.mcap_err())?;
        }
        let result = self.inner.finish();
        result.map_err(self.mcap_err())?;
        Ok(())
    }
}

/// One message of a recording, as [`scan`] hands it over.
#[derive(Debug)]
pub struct RecordedMessage<'a> {
    /// Its topic.
    pub topic: &'a str,
    /// Its schema's type name (e.g. `aris/msg/StationSample`).
    pub type_name: &'a str,
    /// MCAP sequence number (our per-stream `seq`).
    pub sequence: u32,
    /// Log time, ns since 1970.
    pub log_time_ns: u64,
    /// The CDR bytes.
    pub data: &'a [u8],
}

/// What [`scan`] found in a recording.
#[derive(Debug, Default)]
pub struct TopicStats {
    /// Schema type name.
    pub type_name: String,
    /// Messages read.
    pub count: u64,
    /// First and last log time, ns since 1970.
    pub first_ns: u64,
    /// See `first_ns`.
    pub last_ns: u64,
}

/// The outcome of reading a recording front to back.
#[derive(Debug, Default)]
pub struct ScanReport {
    /// The run header, if the file has one.
    pub header_json: Option<String>,
    /// The `aris.end` record: message counts per topic, if the run ended cleanly.
    pub end: Option<BTreeMap<String, String>>,
    /// Per topic, in topic order.
    pub topics: BTreeMap<String, TopicStats>,
    /// Messages read in all.
    pub messages: u64,
    /// What is damaged, if anything: the reader stopped there.
    pub damage: Option<String>,
}

impl ScanReport {
    /// Whether the recording is whole: no damage and an end record whose counts match.
    pub fn is_complete(&self) -> bool {
        self.damage.is_none()
            && self.end.as_ref().is_some_and(|end| {
                end.iter().all(|(topic, n)| {
                    self.topics
                        .get(topic)
                        .map(|t| t.count.to_string())
                        .as_deref()
                        == Some(n.as_str())
                })
            })
    }

    /// The run header, parsed.
    pub fn header(&self, path: &str) -> Result<RunHeader, RecordingError> {
        let json = self
            .header_json
            .as_deref()
            .ok_or_else(|| RecordingError::NoHeader {
                path: path.into(),
                detail: self
                    .damage
                    .as_ref()
                    .map(|d| format!("; {d}"))
                    .unwrap_or_default(),
            })?;
        serde_json::from_str(json).map_err(|cause| RecordingError::BadHeader {
            path: path.into(),
            cause,
        })
    }

    /// A one-paragraph description of how far the file is readable.
    pub fn readable_extent(&self) -> String {
        let last = self.topics.values().map(|t| t.last_ns).max();
        let first = self.topics.values().map(|t| t.first_ns).min();
        match (first, last) {
            (Some(a), Some(b)) => format!(
                "{} messages readable, {:.0} s of observation ({} topics)",
                self.messages,
                (b - a) as f64 / 1e9,
                self.topics.len()
            ),
            _ => "no message is readable".into(),
        }
    }
}

/// Read a recording's bytes front to back, calling `visit` for every message in file order.
/// Never panics on damaged input: reading stops at the first damage, which the report
/// describes; everything before it has been visited.
pub fn scan(bytes: &[u8], mut visit: impl FnMut(&RecordedMessage)) -> ScanReport {
    let (whole, framing) = well_framed_prefix(bytes);
    // The MCAP reader is given only whole records (it can overflow on a record length near
    // 2^64); a panic inside it on other damage is caught and reported as damage too.
    quiet_reader_panics();
    IN_READER.with(|f| f.set(true));
    let mut report = ScanReport::default();
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        scan_records(&bytes[..whole], &mut visit, &mut report)
    }));
    IN_READER.with(|f| f.set(false));
    if outcome.is_err() {
        report.damage = Some(format!(
            "the MCAP reader failed on a damaged record after {} messages",
            report.messages
        ));
    }
    if let Some(f) = framing {
        report.damage = Some(format!("{f}, after {} messages", report.messages));
    }
    report
}

thread_local! {
    /// Set while this thread is inside the MCAP reader.
    static IN_READER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Keep a panic inside the MCAP reader (on damaged input; [`scan`] reports it as damage)
/// from printing a panic message: the process-wide hook is wrapped once, and stays silent
/// only for the thread that is inside the reader.
fn quiet_reader_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_READER.with(|f| f.get()) {
                previous(info);
            }
        }));
    });
}

/// The length of the prefix of `bytes` whose top-level MCAP records (opcode, little-endian
/// u64 length, body) have sane lengths, and what is wrong after it, if anything. A record
/// that merely runs past the end (a truncated file) is left to the reader, which reads what
/// it can of it; a length beyond any file (2^62 bytes) is damage the reader must not see.
fn well_framed_prefix(bytes: &[u8]) -> (usize, Option<String>) {
    const MAGIC: usize = 8;
    const INSANE: u64 = 1 << 62;
    const MAX_CHUNK: u64 = 1 << 30;
    let mut at = MAGIC;
    while at + 9 <= bytes.len() {
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[at + 1..at + 9]);
        let len = u64::from_le_bytes(len);
        if len >= INSANE {
            return (
                at,
                Some(format!(
                    "damaged: the record at byte {at} claims {len} bytes"
                )),
            );
        }
        // A chunk (opcode 6) says how large it is uncompressed (body bytes 16..24); the MCAP
        // reader allocates that much before it looks (found by the fuzzer). Ours are ~1 MB.
        if bytes[at] == 0x06 && len >= 24 && at + 9 + 24 <= bytes.len() {
            let mut size = [0u8; 8];
            size.copy_from_slice(&bytes[at + 9 + 16..at + 9 + 24]);
            let size = u64::from_le_bytes(size);
            if size > MAX_CHUNK {
                return (
                    at,
                    Some(format!(
                        "damaged: the chunk at byte {at} claims {size} bytes uncompressed"
                    )),
                );
            }
        }
        match (at as u64).checked_add(9 + len) {
            Some(next) if next <= bytes.len() as u64 => at = next as usize,
            _ => break,
        }
    }
    (bytes.len(), None)
}

fn scan_records(bytes: &[u8], visit: &mut impl FnMut(&RecordedMessage), report: &mut ScanReport) {
    let options = mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs;
    let records = match mcap::read::ChunkFlattener::new_with_options(bytes, options) {
        Ok(r) => r,
        Err(e) => {
            report.damage = Some(format!("not an MCAP file: {e}"));
            return;
        }
    };
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut channels: BTreeMap<u16, (String, String)> = BTreeMap::new();
    let mut data_end = false;
    for record in records {
        let record = match record {
            Ok(r) => r,
            Err(e) => {
                report.damage = Some(format!(
                    "damaged or truncated after {} messages: {e}",
                    report.messages
                ));
                return;
            }
        };
        match record {
            mcap::records::Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            mcap::records::Record::Channel(c) => {
                let type_name = schemas.get(&c.schema_id).cloned().unwrap_or_default();
                channels.insert(c.id, (c.topic, type_name));
            }
            mcap::records::Record::Message { header, data } => {
                let Some((topic, type_name)) = channels.get(&header.channel_id) else {
                    report.damage = Some(format!(
                        "message {} refers to channel {} that was never defined",
                        report.messages, header.channel_id
                    ));
                    return;
                };
                let stats = report.topics.entry(topic.clone()).or_default();
                if stats.count == 0 {
                    stats.type_name = type_name.clone();
                    stats.first_ns = header.log_time;
                }
                stats.count += 1;
                stats.last_ns = header.log_time;
                report.messages += 1;
                visit(&RecordedMessage {
                    topic,
                    type_name,
                    sequence: header.sequence,
                    log_time_ns: header.log_time,
                    data: &data,
                });
            }
            mcap::records::Record::Metadata(m) => {
                if m.name == HEADER_METADATA {
                    report.header_json = m.metadata.get("json").cloned();
                } else if m.name == END_METADATA {
                    report.end = Some(m.metadata);
                }
            }
            mcap::records::Record::DataEnd(_) => data_end = true,
            _ => {}
        }
    }
    if !data_end && report.damage.is_none() {
        report.damage = Some(format!(
            "truncated: the file ends after {} messages without MCAP's data-end record",
            report.messages
        ));
    } else if report.end.is_none() && report.damage.is_none() {
        report.damage = Some(
            "the run did not end cleanly: no aris.end record (a stage failed or was stopped)"
                .into(),
        );
    }
}

/// Read the file at `path` (whole, into memory).
pub fn read_file(path: &Path) -> Result<Vec<u8>, RecordingError> {
    std::fs::read(path).map_err(|cause| RecordingError::Io {
        path: path.display().to_string(),
        cause,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAGIC: &[u8] = b"\x89MCAP0\r\n";

    #[test]
    fn a_record_length_near_2_pow_64_is_damage_not_a_panic() {
        // Found by the fuzzer: a metadata record claiming u64::MAX bytes.
        let mut bytes = MAGIC.to_vec();
        bytes.push(0x0c);
        bytes.extend_from_slice(&u64::MAX.to_le_bytes());
        bytes.extend_from_slice(&[0u8; 64]);
        let report = scan(&bytes, |_| panic!("no message here"));
        let damage = report.damage.clone().expect("damage reported");
        assert!(damage.contains("claims"), "{damage}");
        assert!(report.header("x").is_err());
    }

    #[test]
    fn a_chunk_claiming_an_enormous_uncompressed_size_is_damage_not_an_abort() {
        // Found by the fuzzer: the reader would reserve the claimed size.
        let mut bytes = MAGIC.to_vec();
        bytes.push(0x06);
        let mut body = vec![0u8; 16];
        body.extend_from_slice(&(u64::MAX / 2).to_le_bytes());
        body.extend_from_slice(&[0u8; 40]);
        bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&body);
        let report = scan(&bytes, |_| {});
        let damage = report.damage.clone().expect("damage reported");
        assert!(damage.contains("uncompressed"), "{damage}");
    }

    #[test]
    fn garbage_and_empty_input_are_damage() {
        for bytes in [&b""[..], b"not mcap at all", MAGIC] {
            let report = scan(bytes, |_| {});
            assert!(report.damage.is_some(), "{bytes:?}");
            assert_eq!(report.messages, 0);
            assert!(!report.is_complete());
        }
    }
}
