//! The wire form of every stream: OMG CDR (little endian, with the 4-byte encapsulation header
//! of ROS 2) described by `ros2msg` schemas.
//!
//! One encoding serves both the shared-memory IPC and the MCAP recording: a stage encodes a
//! message once, the recorder stores those bytes unchanged, and standard MCAP tools (Foxglove,
//! the Python `mcap` + `mcap-ros2-support` readers) decode them from the schema text alone,
//! without our code. CDR aligns each primitive to its size, counted from the end of the
//! encapsulation header; sequences carry a `uint32` length; fixed arrays carry none.
//!
//! Every stream message carries its per-stream sequence number `seq` (0, 1, 2, ...) and the
//! second `t_s` it belongs to; the correlator and calibrator streams carry one batch per
//! second of the observation.

use byteorder::LittleEndian;
use serde::{Deserialize, Serialize, de::DeserializeOwned};

use crate::{CalSolution, CalibratedFringe, Fringe, StationSample};

/// MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "cdr";
/// MCAP schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "ros2msg";

/// The ROS 2 encapsulation header of little-endian plain CDR.
const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message that travels on a stream: its schema, its sequence number and its second.
pub trait StreamMessage: Serialize + DeserializeOwned {
    /// The ros2msg type name, e.g. `aris/msg/StationSample`.
    const TYPE_NAME: &'static str;
    /// This type's own ros2msg definition (without its dependencies).
    const DEFINITION: &'static str;
    /// The nested types it uses, as (name, definition).
    const DEPENDENCIES: &'static [(&'static str, &'static str)];
    /// Per-stream sequence number.
    fn seq(&self) -> u64;
    /// The second of the observation this message belongs to.
    fn t_s(&self) -> u32;

    /// The full ros2msg schema text: the definition, then each dependency after a separator
    /// line and `MSG: name`, as MCAP's ros2msg profile defines.
    fn schema() -> String {
        let mut text = Self::DEFINITION.to_string();
        for (name, def) in Self::DEPENDENCIES {
            text.push_str(&"=".repeat(80));
            text.push_str("\nMSG: ");
            text.push_str(name);
            text.push('\n');
            text.push_str(def);
        }
        text
    }
}

/// Why bytes could not be decoded as a stream message.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// Shorter than the encapsulation header.
    #[error("message of {0} bytes is shorter than the 4-byte CDR header")]
    TooShort(usize),
    /// Not little-endian plain CDR.
    #[error("CDR header {0:02x?}: expected little-endian plain CDR (00 01 00 00)")]
    Header([u8; 4]),
    /// The body does not match the schema.
    #[error("{type_name}: the body does not match the schema")]
    Body {
        /// The expected type.
        type_name: &'static str,
        /// What the CDR decoder said.
        source: cdr_encoding::Error,
    },
    /// Bytes left over after the message.
    #[error("{type_name}: {extra} bytes left after the message")]
    Trailing {
        /// The expected type.
        type_name: &'static str,
        /// Bytes left over.
        extra: usize,
    },
}

/// Encode a message: CDR header + little-endian CDR body.
pub fn encode<T: StreamMessage>(message: &T) -> Vec<u8> {
    let mut out = Vec::with_capacity(256);
    out.extend_from_slice(&CDR_LE_HEADER);
    // Serializing our own plain structs into a Vec cannot fail: every sequence has a
    // known length and writing to memory does not fail.
    if let Err(e) = cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, message) {
        unreachable!("CDR encoding of {} failed: {e}", T::TYPE_NAME);
    }
    out
}

/// Decode a message encoded by [`encode`] (or by any CDR writer of the same schema).
pub fn decode<T: StreamMessage>(bytes: &[u8]) -> Result<T, WireError> {
    if bytes.len() < 4 {
        return Err(WireError::TooShort(bytes.len()));
    }
    let header = [bytes[0], bytes[1], bytes[2], bytes[3]];
    if header != CDR_LE_HEADER {
        return Err(WireError::Header(header));
    }
    let (value, used) =
        cdr_encoding::from_bytes::<T, LittleEndian>(&bytes[4..]).map_err(|source| {
            WireError::Body {
                type_name: T::TYPE_NAME,
                source,
            }
        })?;
    // CDR pads only before a field, never after the last one.
    let extra = bytes.len() - 4 - used;
    if extra != 0 {
        return Err(WireError::Trailing {
            type_name: T::TYPE_NAME,
            extra,
        });
    }
    Ok(value)
}

/// One second of the correlator's output: every fringe formed at second `t_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FringeBatch {
    /// Per-stream sequence number (= `t_s`).
    pub seq: u64,
    /// The second.
    pub t_s: u32,
    /// The fringes, in baseline order.
    pub fringes: Vec<Fringe>,
}

/// The calibrator's solutions (scan vector averages of the calibrator, eq 4-5's phi_n)
/// closed while it processed one fringe batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolutionBatch {
    /// Per-stream sequence number.
    pub seq: u64,
    /// The second of the fringe batch that closed them (the observation length for the
    /// final batch, emitted at the end of the stream).
    pub t_s: u32,
    /// The solutions.
    pub solutions: Vec<CalSolution>,
}

/// The phase-referenced target fringes (eq 4-6) released while the calibrator processed one
/// fringe batch (a target scan is released once the next calibrator scan has closed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibratedBatch {
    /// Per-stream sequence number.
    pub seq: u64,
    /// As [`SolutionBatch::t_s`].
    pub t_s: u32,
    /// The calibrated fringes.
    pub fringes: Vec<CalibratedFringe>,
}

const DELAY_ERRORS: (&str, &str) = (
    "aris/DelayErrors",
    "float64 troposphere_dynamic_s\nfloat64 troposphere_static_s\nfloat64 station_position_s\n\
float64 earth_orientation_s\nfloat64 orbit_determination_s\nfloat64 source_position_s\n\
float64 ionosphere_dynamic_tec\nfloat64 ionosphere_static_tec\n",
);
const LINE_OF_SIGHT: (&str, &str) = (
    "aris/LineOfSight",
    "float64 elevation_rad\nfloat64 azimuth_rad\nfloat64 sefd_jy\nuint16 flags\n\
aris/DelayErrors delay\n",
);
const COMPLEX: (&str, &str) = ("aris/Complex", "float64 re\nfloat64 im\n");
const FRINGE: (&str, &str) = (
    "aris/Fringe",
    "uint64 seq\nuint32 t_s\nuint16[2] baseline\nuint8 source # 0 target, 1 calibrator, 2 secondary calibrator\n\
float64[3] uvw_m\nuint16 flags\nfloat64 sigma_jy\naris/Complex model\nfloat64 delay_error_s\n\
float64 tec_error\naris/Complex[] vis\n",
);
const CAL_SOLUTION: (&str, &str) = (
    "aris/CalSolution",
    "uint64 seq\nuint8 source # 1 calibrator, 2 secondary calibrator\nuint16[2] baseline\n\
uint32 cycle\nfloat64 t_centre_s\nfloat64 phase_rad\n\
float64 amplitude_jy\nuint32 n_samples\n",
);
const CALIBRATED_FRINGE: (&str, &str) = (
    "aris/CalibratedFringe",
    "uint64 seq\nuint32 t_s\nuint16[2] baseline\nfloat64[3] uvw_m\nuint16 flags\n\
float64 sigma_jy\naris/Complex model\nfloat64 delay_error_s\nfloat64 tec_error\n\
float64 phase_cal_rad\nfloat64 phase_adjust_rad\nfloat64 bigradient_phase_rad\n\
aris/Complex[] vis\n",
);

impl StreamMessage for StationSample {
    const TYPE_NAME: &'static str = "aris/msg/StationSample";
    const DEFINITION: &'static str = "uint64 seq\nuint16 station\nuint32 t_s\n\
uint8 pointing # 0 slewing, 1 target, 2 calibrator, 3 secondary calibrator, 4 fringe finder\n\
float64[3] position_gcrs_m\n\
aris/LineOfSight[] los # 0 target, 1 calibrator, 2 secondary calibrator (bigradient runs)\n";
    const DEPENDENCIES: &'static [(&'static str, &'static str)] = &[LINE_OF_SIGHT, DELAY_ERRORS];
    fn seq(&self) -> u64 {
        self.seq
    }
    fn t_s(&self) -> u32 {
        self.t_s
    }
}

impl StreamMessage for FringeBatch {
    const TYPE_NAME: &'static str = "aris/msg/FringeBatch";
    const DEFINITION: &'static str = "uint64 seq\nuint32 t_s\naris/Fringe[] fringes\n";
    const DEPENDENCIES: &'static [(&'static str, &'static str)] = &[FRINGE, COMPLEX];
    fn seq(&self) -> u64 {
        self.seq
    }
    fn t_s(&self) -> u32 {
        self.t_s
    }
}

impl StreamMessage for SolutionBatch {
    const TYPE_NAME: &'static str = "aris/msg/SolutionBatch";
    const DEFINITION: &'static str = "uint64 seq\nuint32 t_s\naris/CalSolution[] solutions\n";
    const DEPENDENCIES: &'static [(&'static str, &'static str)] = &[CAL_SOLUTION];
    fn seq(&self) -> u64 {
        self.seq
    }
    fn t_s(&self) -> u32 {
        self.t_s
    }
}

impl StreamMessage for CalibratedBatch {
    const TYPE_NAME: &'static str = "aris/msg/CalibratedBatch";
    const DEFINITION: &'static str = "uint64 seq\nuint32 t_s\naris/CalibratedFringe[] fringes\n";
    const DEPENDENCIES: &'static [(&'static str, &'static str)] = &[CALIBRATED_FRINGE, COMPLEX];
    fn seq(&self) -> u64 {
        self.seq
    }
    fn t_s(&self) -> u32 {
        self.t_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Complex, DelayErrors, Flags, LineOfSight, Pointing, SourceRole};

    fn sample() -> StationSample {
        let los = LineOfSight {
            elevation_rad: 0.5,
            azimuth_rad: 1.5,
            sefd_jy: 1234.5,
            flags: Flags::SLEWING,
            delay: DelayErrors {
                troposphere_dynamic_s: 1e-11,
                ionosphere_static_tec: 3e16,
                ..DelayErrors::default()
            },
        };
        StationSample {
            seq: 7,
            station: 3,
            t_s: 7,
            pointing: Pointing::OnSource(SourceRole::Calibrator),
            position_gcrs_m: [1.0, -2.0, 3.5e6],
            los: vec![los, los],
        }
    }

    #[test]
    fn station_samples_round_trip_and_have_the_cdr_layout_the_schema_describes() {
        let s = sample();
        let bytes = encode(&s);
        assert_eq!(decode::<StationSample>(&bytes).unwrap(), s);
        // Hand layout from the schema: header 4, then (offsets from byte 4)
        // seq u64 @0, station u16 @8, t_s u32 @12, pointing u8 @16, 7 pad, 3 f64 @24..48,
        // the sequence length u32 @48, 4 pad, 2 x LineOfSight: 3 f64 + u16 + 6 pad + 8 f64 =
        // 96 each -> 56 + 192 = 248.
        assert_eq!(bytes.len(), 4 + 248);
        assert_eq!(&bytes[52..56], &2u32.to_le_bytes(), "two lines of sight");
        assert_eq!(&bytes[4..12], &7u64.to_le_bytes());
        assert_eq!(&bytes[12..14], &3u16.to_le_bytes());
        assert_eq!(&bytes[16..20], &7u32.to_le_bytes());
        assert_eq!(bytes[20], 2, "pointing: 2 = calibrator");
        assert_eq!(&bytes[28..36], &1.0f64.to_le_bytes());
    }

    #[test]
    fn batches_round_trip_bit_for_bit() {
        let f = Fringe {
            seq: 1,
            t_s: 2,
            baseline: [0, 10],
            source: SourceRole::Target,
            uvw_m: [1e7, -2e7, 3.0],
            flags: Flags::NONE,
            sigma_jy: 0.1,
            model: Complex::new(0.3, -0.0),
            delay_error_s: -1e-12,
            tec_error: 1e15,
            vis: crate::Channels::from_elem(Complex::new(f64::MIN_POSITIVE, -1.0 / 3.0), 4),
        };
        let b = FringeBatch {
            seq: 2,
            t_s: 2,
            fringes: vec![f.clone(), f],
        };
        let back: FringeBatch = decode(&encode(&b)).unwrap();
        assert_eq!(back, b);
        assert_eq!(
            back.fringes[0].model.im.to_bits(),
            (-0.0f64).to_bits(),
            "signed zero kept"
        );
    }

    #[test]
    fn damaged_bytes_are_errors_not_panics() {
        let bytes = encode(&sample());
        assert!(matches!(
            decode::<StationSample>(&bytes[..2]),
            Err(WireError::TooShort(2))
        ));
        assert!(decode::<StationSample>(&bytes[..100]).is_err());
        let mut bad = bytes.clone();
        bad[1] = 0;
        assert!(matches!(
            decode::<StationSample>(&bad),
            Err(WireError::Header(_))
        ));
        let mut long = bytes;
        long.push(0);
        assert!(matches!(
            decode::<StationSample>(&long),
            Err(WireError::Trailing { .. })
        ));
        let mut pointing = encode(&sample());
        pointing[20] = 9;
        assert!(decode::<StationSample>(&pointing).is_err());
        // 3 is the bigradient secondary calibrator, 4 the fringe finder, 5 nothing.
        pointing[20] = 3;
        let on_secondary = decode::<StationSample>(&pointing).unwrap();
        assert_eq!(
            on_secondary.pointing,
            Pointing::OnSource(SourceRole::Secondary)
        );
        // The sample has no line of sight to a secondary calibrator: flagged, no panic.
        assert_eq!(on_secondary.data_flags(), Flags::STATION_FLAGGED);
        pointing[20] = 5;
        assert!(decode::<StationSample>(&pointing).is_err());
        pointing[20] = 4;
        let on_fringe_finder = decode::<StationSample>(&pointing).unwrap();
        assert_eq!(on_fringe_finder.pointing, Pointing::FringeFinder);
        assert_eq!(on_fringe_finder.data_flags(), Flags::FRINGE_FINDER);
    }

    #[test]
    fn schemas_name_every_dependency_once() {
        let text = FringeBatch::schema();
        assert!(text.starts_with("uint64 seq\n"));
        assert_eq!(text.matches("MSG: aris/Fringe\n").count(), 1);
        assert_eq!(text.matches("MSG: aris/Complex\n").count(), 1);
    }
}
