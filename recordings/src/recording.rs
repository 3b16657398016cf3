//! MCAP recordings: every stream of a run in one file that describes itself.
//!
//! Layout of a recording written by [`RecordingWriter`]:
//! - metadata `aris.run_header` first (before any message, so that a truncated file still
//!   says what it is): `json` = the [`RunHeader`] as JSON (full configuration, seed, program
//!   version), plus `seed`, `aris_version` and `start_utc` for a human with `mcap info`;
//! - one channel per stream (topic `/station/<CODE>`, `/correlator/fringes`,
//!   `/calibrator/solutions`, `/calibrator/calibrated`, and the imager's `/imager/dirty`,
//!   `/imager/restored`, `/imager/result`), message encoding `cdr`, schema encoding `ros2msg`
//!   ([`crate::wire`], [`crate::products`]); log and publish time = observation start +
//!   `t_s`, the second of the data the message carries;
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
/// The run-header metadata entry holding the CRC-32 (ISO-HDLC, as MCAP's own chunk CRCs) of
/// the `json` entry, as 8 lowercase hex digits. MCAP checksums chunks but not metadata records
/// outside them, so without it a flipped bit in the header can pass as a different, valid
/// configuration. Recordings written before it existed have none and are read unchecked.
pub const HEADER_CRC_ENTRY: &str = "json_crc32";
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
    #[error("{path}: MCAP: {}", with_causes(cause))]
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
    /// The run header's checksum does not match its JSON (a damaged header).
    #[error("{path}: {detail}")]
    HeaderChecksum {
        /// The file.
        path: String,
        /// What does not match.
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
            (HEADER_CRC_ENTRY.to_string(), header_crc(&json)),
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
    /// Why the run header cannot be trusted (its checksum does not match), if it cannot.
    pub header_damage: Option<String>,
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
    /// Whether the recording is whole: no damage, a run header whose checksum holds, and an
    /// end record whose counts match.
    pub fn is_complete(&self) -> bool {
        self.damage.is_none()
            && self.header_json.is_some()
            && self.header_damage.is_none()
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
        if let Some(detail) = &self.header_damage {
            return Err(RecordingError::HeaderChecksum {
                path: path.into(),
                detail: detail.clone(),
            });
        }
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
///
/// The framing of records and chunks is read here, with every length checked against what
/// is there before anything is allocated (the MCAP reader trusts lengths: the fuzzer found
/// aborts in it); each record's body is parsed by the `mcap` crate. A chunk cut short by a
/// truncated file is decompressed as far as it goes, so its whole messages are read.
pub fn scan(bytes: &[u8], mut visit: impl FnMut(&RecordedMessage)) -> ScanReport {
    let mut report = ScanReport::default();
    let mut state = ScanState::default();
    quiet_reader_panics();
    IN_READER.with(|f| f.set(true));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        each_record(bytes, &mut |record| {
            state.record(record, &mut visit, &mut report)
        })
    }));
    IN_READER.with(|f| f.set(false));
    let damage = match outcome {
        Ok(Ok(())) => None,
        Ok(Err(e)) => Some(e),
        Err(_) => Some("the MCAP reader failed on a damaged record".to_string()),
    };
    if let Some(d) = damage {
        report.damage = Some(format!("{d} (after {} messages)", report.messages));
    } else if !state.data_end {
        report.damage = Some(format!(
            "truncated: the file ends after {} messages without MCAP's data-end record",
            report.messages
        ));
    } else if report.end.is_none() {
        report.damage = Some(
            "the run did not end cleanly: no aris.end record (a stage failed or was stopped)"
                .into(),
        );
    }
    report
}

/// The entries of a run-header record ([`HEADER_CRC_ENTRY`] since it exists).
const HEADER_ENTRIES: [&str; 5] = [
    "json",
    HEADER_CRC_ENTRY,
    "seed",
    "aris_version",
    "start_utc",
];

/// The CRC-32 of a run header's JSON, as written in [`HEADER_CRC_ENTRY`].
fn header_crc(json: &str) -> String {
    format!("{:08x}", crc32fast::hash(json.as_bytes()))
}

/// The `json` entry of a run-header record, checked against its [`HEADER_CRC_ENTRY`] (when
/// the recording has one); an error says what is wrong.
fn checked_header(entries: &BTreeMap<String, String>) -> Result<String, String> {
    let json = entries
        .get("json")
        .ok_or_else(|| "the run header has no json entry".to_string())?;
    if let Some(odd) = entries
        .keys()
        .find(|k| !HEADER_ENTRIES.contains(&k.as_str()))
    {
        return Err(format!(
            "the run header is damaged: an unknown entry {odd:?}"
        ));
    }
    match entries.get(HEADER_CRC_ENTRY) {
        Some(crc) if *crc != header_crc(json) => Err(format!(
            "the run header is damaged: its checksum does not match ({HEADER_CRC_ENTRY} {crc}, the JSON's {})",
            header_crc(json)
        )),
        _ => Ok(json.clone()),
    }
}

/// The run header's JSON, read from the front of a recording without opening its chunks
/// (the header is written first); an error says what is damaged before it.
pub fn header_json(bytes: &[u8]) -> Result<String, String> {
    const FOUND: &str = "\0found";
    let mut json = None;
    quiet_reader_panics();
    IN_READER.with(|f| f.set(true));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        each_record(bytes, &mut |record| match record {
            mcap::records::Record::Metadata(m) if m.name == HEADER_METADATA => {
                json = Some(checked_header(&m.metadata));
                Err(FOUND.into())
            }
            mcap::records::Record::Message { .. } => {
                Err("no run header before the first message".into())
            }
            _ => Ok(()),
        })
    }));
    IN_READER.with(|f| f.set(false));
    match (outcome, json) {
        (Ok(Err(e)), Some(checked)) if e == FOUND => checked,
        (Ok(Err(e)), _) => Err(e),
        (Ok(Ok(())), _) => Err("not an aris recording (no run header)".into()),
        (Err(_), _) => Err("the MCAP reader failed on a damaged record".into()),
    }
}

thread_local! {
    /// Set while this thread is inside the MCAP reader.
    static IN_READER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Keep a panic inside the MCAP record parser (on damaged input; [`scan`] reports it as
/// damage) from printing a panic message: the process-wide hook is wrapped once, and stays
/// silent only for the thread that is inside the reader.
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

/// The MCAP magic at both ends of a file.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";
/// Opcode of a chunk record.
const OP_CHUNK: u8 = 0x06;
/// The largest chunk (uncompressed) we read; ours are about 1 MB.
const MAX_CHUNK: u64 = 1 << 30;
/// The length the MCAP writer puts in a chunk's record and size fields until it closes the
/// chunk (all ones): a file that ends in it was cut while the chunk was open.
const UNFINISHED: u64 = u64::MAX;

/// Little-endian u64 at `at`, if there.
fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at.checked_add(8)?)
        .map(|x| u64::from_le_bytes([x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]]))
}

/// Little-endian u32 at `at`, if there.
fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at.checked_add(4)?)
        .map(|x| u32::from_le_bytes([x[0], x[1], x[2], x[3]]))
}

/// Call `f` with every record of the file, chunks opened. Errors say what is damaged where.
fn each_record(
    bytes: &[u8],
    f: &mut dyn FnMut(mcap::records::Record) -> Result<(), String>,
) -> Result<(), String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err("not an MCAP file (no MCAP magic at the start)".into());
    }
    let mut at = MAGIC.len();
    while at < bytes.len() {
        if bytes.len() - at == MAGIC.len() && &bytes[at..] == MAGIC {
            return Ok(());
        }
        let op = bytes[at];
        let len = u64_at(bytes, at + 1)
            .ok_or_else(|| format!("truncated: a partial record header at byte {at}"))?;
        let start = at + 9;
        let room = (bytes.len() - start) as u64;
        if len > room {
            // The last record, cut short: a chunk gives what it can; anything else is lost.
            if op == OP_CHUNK {
                open_chunk(&bytes[start..], true, at, f)?;
            }
            if op == OP_CHUNK && len == UNFINISHED {
                return Err(format!(
                    "truncated: the record at byte {at} was never finished (its writer stopped while writing it)"
                ));
            }
            return Err(format!(
                "truncated: the record at byte {at} needs {len} bytes, {room} remain"
            ));
        }
        let body = &bytes[start..start + len as usize];
        if op == OP_CHUNK {
            open_chunk(body, false, at, f)?;
        } else {
            check_lengths(op, body).map_err(|e| format!("damaged record at byte {at}: {e}"))?;
            let record = mcap::read::parse_record(op, body)
                .map_err(|e| format!("damaged record at byte {at}: {e}"))?;
            f(record)?;
        }
        at = start + len as usize;
    }
    Ok(())
}

/// Decompress one chunk (`partial`: cut short by the end of the file) and hand over its
/// records.
fn open_chunk(
    body: &[u8],
    partial: bool,
    at: usize,
    f: &mut dyn FnMut(mcap::records::Record) -> Result<(), String>,
) -> Result<(), String> {
    let bad = |what: &str| format!("damaged chunk at byte {at}: {what}");
    let uncompressed_size = u64_at(body, 16).ok_or_else(|| bad("short header"))?;
    let crc = u32_at(body, 24).ok_or_else(|| bad("short header"))?;
    let name_len = u32_at(body, 28).ok_or_else(|| bad("short header"))? as usize;
    let name_end = 32usize
        .checked_add(name_len)
        .filter(|e| *e <= body.len())
        .ok_or_else(|| bad("compression name past the end"))?;
    let compression =
        std::str::from_utf8(&body[32..name_end]).map_err(|_| bad("compression name"))?;
    let compressed_size = u64_at(body, name_end).ok_or_else(|| bad("short header"))?;
    let data_start = name_end + 8;
    // A chunk its writer never closed still has placeholder sizes: read what its stream
    // holds, up to the largest chunk we read.
    let unfinished = partial && uncompressed_size == UNFINISHED;
    let limit = if unfinished {
        MAX_CHUNK
    } else {
        uncompressed_size
    };
    if limit > MAX_CHUNK {
        return Err(bad(&format!(
            "claims {uncompressed_size} bytes uncompressed"
        )));
    }
    let available = (body.len() - data_start) as u64;
    if !partial && compressed_size != available {
        return Err(bad(&format!(
            "claims {compressed_size} compressed bytes, holds {available}"
        )));
    }
    let data = &body[data_start..data_start + compressed_size.min(available) as usize];
    let capacity = limit as usize;
    let records = match (compression, partial) {
        ("", _) => data.to_vec(),
        ("zstd", false) => {
            zstd::bulk::decompress(data, capacity).map_err(|e| bad(&format!("zstd: {e}")))?
        }
        ("zstd", true) => {
            // As far as the stream goes; the cut-off tail is dropped below.
            use std::io::Read;
            let mut out = Vec::with_capacity(capacity.min(1 << 24));
            let decoder =
                zstd::stream::read::Decoder::new(data).map_err(|e| bad(&format!("zstd: {e}")))?;
            let _ = decoder.take(limit).read_to_end(&mut out);
            out
        }
        (other, _) => return Err(bad(&format!("unsupported compression \"{other}\""))),
    };
    if !partial {
        if records.len() as u64 != uncompressed_size {
            return Err(bad("uncompressed size differs from the header"));
        }
        if crc != 0 && crc32fast::hash(&records) != crc {
            return Err(bad("CRC mismatch"));
        }
    }
    let mut i = 0usize;
    while i + 9 <= records.len() {
        let op = records[i];
        let len = u64_at(&records, i + 1).ok_or_else(|| bad("record header"))?;
        let room = (records.len() - i - 9) as u64;
        if len > room {
            if partial {
                return Ok(());
            }
            return Err(bad(&format!(
                "an inner record claims {len} bytes, {room} remain"
            )));
        }
        let inner = &records[i + 9..i + 9 + len as usize];
        check_lengths(op, inner).map_err(|e| bad(&format!("inner record: {e}")))?;
        let record =
            mcap::read::parse_record(op, inner).map_err(|e| bad(&format!("inner record: {e}")))?;
        f(record)?;
        i += 9 + len as usize;
    }
    if i != records.len() && !partial {
        return Err(bad("trailing bytes"));
    }
    Ok(())
}

/// What [`scan`] has learnt so far: schemas, channels, whether the data section ended.
#[derive(Default)]
struct ScanState {
    schemas: BTreeMap<u16, String>,
    channels: BTreeMap<u16, (String, String)>,
    data_end: bool,
}

impl ScanState {
    fn record(
        &mut self,
        record: mcap::records::Record,
        visit: &mut impl FnMut(&RecordedMessage),
        report: &mut ScanReport,
    ) -> Result<(), String> {
        match record {
            mcap::records::Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name);
            }
            mcap::records::Record::Channel(c) => {
                let type_name = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                self.channels.insert(c.id, (c.topic, type_name));
            }
            mcap::records::Record::Message { header, data } => {
                let Some((topic, type_name)) = self.channels.get(&header.channel_id) else {
                    return Err(format!(
                        "message {} refers to channel {} that was never defined",
                        report.messages, header.channel_id
                    ));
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
                    report.header_damage = checked_header(&m.metadata).err();
                } else if m.name == END_METADATA {
                    report.end = Some(m.metadata);
                }
            }
            mcap::records::Record::DataEnd(_) => self.data_end = true,
            _ => {}
        }
        Ok(())
    }
}

/// Read the file at `path` (whole, into memory).
pub fn read_file(path: &Path) -> Result<Vec<u8>, RecordingError> {
    std::fs::read(path).map_err(|cause| RecordingError::Io {
        path: path.display().to_string(),
        cause,
    })
}

/// One field of an MCAP record body, for [`check_lengths`].
#[derive(Clone, Copy)]
enum Field {
    /// A fixed number of bytes.
    Fixed(usize),
    /// A `uint32` byte count and that many bytes (strings, bytes, arrays of fixed entries).
    Prefixed32,
    /// A `uint64` byte count and that many bytes (an attachment's data).
    Prefixed64,
    /// A `uint32` byte count of `string` to `string` entries.
    StringMap,
    /// Everything left (a message's data).
    Rest,
}

/// The fields of each record type that carries length prefixes (MCAP specification,
/// "Records"); the others have none to check.
fn layout(op: u8) -> &'static [Field] {
    use Field::*;
    match op {
        0x01 => &[Prefixed32, Prefixed32],                       // Header
        0x03 => &[Fixed(2), Prefixed32, Prefixed32, Prefixed32], // Schema
        0x04 => &[Fixed(4), Prefixed32, Prefixed32, StringMap],  // Channel
        0x07 => &[Fixed(2), Prefixed32],                         // Message Index
        0x08 => &[Fixed(32), Prefixed32, Fixed(8), Prefixed32, Fixed(16)], // Chunk Index
        0x09 => &[Fixed(16), Prefixed32, Prefixed32, Prefixed64, Fixed(4)], // Attachment
        0x0A => &[Fixed(40), Prefixed32, Prefixed32],            // Attachment Index
        0x0B => &[Fixed(42), Prefixed32],                        // Statistics
        0x0C => &[Prefixed32, StringMap],                        // Metadata
        0x0D => &[Fixed(16), Prefixed32],                        // Metadata Index
        _ => &[Rest],
    }
}

/// Check every length prefix of a record body against the bytes that remain, before the
/// mcap crate parses it: mcap 0.26 reserves what a string's length claims before reading it,
/// so a damaged length inside a record of a few kilobytes asked for gigabytes (found by the
/// fuzzer: a Metadata record whose string claimed 2.6 GB).
fn check_lengths(op: u8, body: &[u8]) -> Result<(), String> {
    let mut at = 0usize;
    let take = |at: &mut usize, n: u64, what: &str| -> Result<(), String> {
        let left = (body.len() - *at) as u64;
        if n > left {
            return Err(format!("{what} of {n} bytes, {left} left in the record"));
        }
        *at += n as usize;
        Ok(())
    };
    for field in layout(op) {
        match *field {
            Field::Fixed(n) => take(&mut at, n as u64, "a field")?,
            Field::Rest => return Ok(()),
            Field::Prefixed32 | Field::StringMap => {
                let n = u32_at(body, at).ok_or("a length past the end of the record")?;
                take(&mut at, 4, "a length")?;
                let start = at;
                take(&mut at, u64::from(n), "a string or array")?;
                if matches!(field, Field::StringMap) {
                    let mut e = start;
                    while e < at {
                        for _ in 0..2 {
                            let k = u32_at(body, e)
                                .filter(|_| e + 4 <= at)
                                .ok_or("a map entry past the end of its map")?;
                            e += 4;
                            if u64::from(k) > (at - e) as u64 {
                                return Err(format!(
                                    "a map string of {k} bytes, {} left in its map",
                                    at - e
                                ));
                            }
                            e += k as usize;
                        }
                    }
                }
            }
            Field::Prefixed64 => {
                let n = u64_at(body, at).ok_or("a length past the end of the record")?;
                take(&mut at, 8, "a length")?;
                take(&mut at, n, "data")?;
            }
        }
    }
    Ok(())
}

/// An error's message followed by those of its causes: the MCAP writer's "I/O error from
/// writing" keeps the operating system's reason ("No space left on device") as its source.
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}

#[cfg(test)]
mod tests {

    /// A full disk is named in the error (`/dev/full` fails every write with ENOSPC).
    #[test]
    fn a_full_disk_is_named() {
        let path = std::path::Path::new("/dev/full");
        if !path.exists() {
            return;
        }
        let header = crate::RunHeader {
            aris_version: "test".into(),
            config_toml: String::new(),
            seed: 1,
            start_utc: "2007-01-01T23:00:00 UTC".into(),
            duration_s: 1,
            stations: Vec::new(),
            sources: Vec::new(),
            channel_frequencies_hz: vec![43e9],
            channel_width_hz: 1.0,
            static_draws: Vec::new(),
            eop_series: None,
        };
        let e = super::RecordingWriter::create(path, &header, 0)
            .and_then(|w| w.finish(true))
            .expect_err("nothing can be written to /dev/full")
            .to_string();
        assert!(e.contains("No space left on device"), "{e}");
    }

    #[test]
    fn every_record_layout_matches_what_the_mcap_writer_writes() {
        // A file from the mcap crate's writer with every record kind that has length
        // prefixes (header, schema, channel, chunks with messages and message indexes,
        // metadata, an attachment, and the summary: statistics, chunk, attachment and
        // metadata indexes): each record's
        // length prefixes must account for its body exactly.
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let mut w = mcap::Writer::new(&mut buf).unwrap();
            let schema = w.add_schema("s", "ros2msg", b"uint8 x\n").unwrap();
            let mut meta = std::collections::BTreeMap::new();
            meta.insert("k".to_string(), "value".to_string());
            let ch = w.add_channel(schema, "/t", "cdr", &meta).unwrap();
            for i in 0..3u64 {
                let header = mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: i,
                    publish_time: i,
                };
                w.write_to_known_channel(&header, &[1, 2, 3]).unwrap();
            }
            w.write_metadata(&mcap::records::Metadata {
                name: "m".into(),
                metadata: meta.clone(),
            })
            .unwrap();
            w.attach(&mcap::Attachment {
                log_time: 1,
                create_time: 2,
                name: "a".into(),
                media_type: "text/plain".into(),
                data: std::borrow::Cow::Borrowed(b"attached"),
            })
            .unwrap();
            w.finish().unwrap();
        }
        let bytes = buf.into_inner();
        let mut at = MAGIC.len();
        let mut seen = std::collections::BTreeSet::new();
        while at + 9 <= bytes.len() {
            let op = bytes[at];
            let len = u64_at(&bytes, at + 1).unwrap() as usize;
            let body = &bytes[at + 9..at + 9 + len];
            check_lengths(op, body).unwrap_or_else(|e| panic!("op {op:#x}: {e}"));
            // Exactly: the fixed fields and prefixes of the layout sum to the body.
            if !matches!(layout(op), [Field::Rest]) {
                let mut used = 0usize;
                for f in layout(op) {
                    used += match *f {
                        Field::Fixed(n) => n,
                        Field::Prefixed32 | Field::StringMap => {
                            4 + u32_at(body, used).unwrap() as usize
                        }
                        Field::Prefixed64 => 8 + u64_at(body, used).unwrap() as usize,
                        Field::Rest => unreachable!(),
                    };
                }
                assert_eq!(used, len, "op {op:#x}");
            }
            seen.insert(op);
            at += 9 + len;
        }
        for op in [
            0x01, 0x03, 0x04, 0x06, 0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C, 0x0D,
        ] {
            assert!(seen.contains(&op), "no record {op:#x} in the file");
        }
    }
    use super::*;

    #[test]
    fn a_record_length_near_2_pow_64_is_damage_not_a_panic() {
        // Found by the fuzzer: a metadata record claiming u64::MAX bytes.
        let mut bytes = MAGIC.to_vec();
        bytes.push(0x0c);
        bytes.extend_from_slice(&u64::MAX.to_le_bytes());
        bytes.extend_from_slice(&[0u8; 64]);
        let report = scan(&bytes, |_| panic!("no message here"));
        let damage = report.damage.clone().expect("damage reported");
        assert!(damage.contains("needs"), "{damage}");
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

    /// A recording cut while its last chunk was open (the writer's placeholder sizes still in
    /// the chunk header, as a killed recorder leaves it): the records the chunk's stream holds
    /// are read, and the damage says the record was never finished instead of quoting the
    /// placeholder length.
    #[test]
    fn an_unfinished_last_chunk_gives_what_its_stream_holds() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../tests/recordings/small-ground.mcap"
        );
        let whole = std::fs::read(path).expect("the golden recording");
        let complete = scan(&whole, |_| {});
        assert!(complete.is_complete());
        // The chunk records, in file order.
        let mut chunks = Vec::new();
        let mut at = MAGIC.len();
        while at + 9 <= whole.len() {
            let len = u64_at(&whole, at + 1).expect("length") as usize;
            if whole[at] == OP_CHUNK {
                chunks.push((at, len));
            }
            at += 9 + len;
        }
        assert!(chunks.len() >= 2, "{} chunks", chunks.len());
        let (at, len) = chunks[chunks.len() - 1];
        let mut cut = whole[..at + 9 + len].to_vec();
        // What the writer has on disk before it closes the chunk: all-ones record length,
        // uncompressed size, CRC and compressed size.
        cut[at + 1..at + 9].copy_from_slice(&UNFINISHED.to_le_bytes());
        let body = at + 9;
        cut[body + 16..body + 24].copy_from_slice(&UNFINISHED.to_le_bytes());
        cut[body + 24..body + 28].copy_from_slice(&u32::MAX.to_le_bytes());
        let name_len = u32_at(&cut, body + 28).expect("name length") as usize;
        let sizes = body + 32 + name_len;
        cut[sizes..sizes + 8].copy_from_slice(&UNFINISHED.to_le_bytes());
        let before_last = scan(&whole[..at], |_| {});
        let report = scan(&cut, |_| {});
        let damage = report.damage.clone().expect("damage reported");
        assert!(damage.contains("never finished"), "{damage}");
        assert!(!damage.contains(&u64::MAX.to_string()), "{damage}");
        assert!(!report.is_complete());
        assert!(
            report.messages > before_last.messages,
            "{} messages, {} before the last chunk",
            report.messages,
            before_last.messages
        );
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
