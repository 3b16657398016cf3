//! The imager's results as recorded messages, once at the end of a run, so that a recording
//! alone shows what the run produced: the dirty and restored images as Foxglove's
//! `foxglove_msgs/msg/RawImage` (drawn by Foxglove's Image panel) and the restoring beam and
//! image metrics of section 4.2.1 as an [`ImageResult`].

use serde::{Deserialize, Serialize};

use crate::wire::StreamMessage;

/// `builtin_interfaces/msg/Time`: an absolute time, seconds and nanoseconds since 1970 (UTC).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds since 1970.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after 1970 (a recording's stamps stay below 2^31 s).
    pub fn from_unix_ns(ns: u64) -> Time {
        Time {
            sec: (ns / 1_000_000_000).min(i32::MAX as u64) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// The pixel encoding of the recorded images: one little-endian 32-bit float per pixel.
pub const IMAGE_ENCODING: &str = "32FC1";

/// An image as Foxglove's `foxglove_msgs/msg/RawImage`: `height` rows of `width` pixels,
/// row 0 at the top. The imager's images are recorded with north up and east to the left
/// (the sky as seen), in Jy/beam as 32-bit floats ([`IMAGE_ENCODING`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawImage {
    /// The time the image belongs to: the end of the observation.
    pub timestamp: Time,
    /// The frame of the image (`sky`).
    pub frame_id: String,
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Pixel encoding ([`IMAGE_ENCODING`]).
    pub encoding: String,
    /// Bytes per row.
    pub step: u32,
    /// The pixels, row after row.
    pub data: Vec<u8>,
}

impl RawImage {
    /// A `pixels` x `pixels` image of the imager's layout (row-major, index `j * pixels + i`,
    /// row j toward north, column i toward east) turned to north up, east left.
    pub fn of_sky(timestamp: Time, pixels: usize, values: &[f64]) -> RawImage {
        let mut data = Vec::with_capacity(values.len() * 4);
        for j in (0..pixels).rev() {
            for i in (0..pixels).rev() {
                let v = values.get(j * pixels + i).copied().unwrap_or(f64::NAN);
                data.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        RawImage {
            timestamp,
            frame_id: "sky".into(),
            width: pixels as u32,
            height: pixels as u32,
            encoding: IMAGE_ENCODING.into(),
            step: pixels as u32 * 4,
            data,
        }
    }

    /// Seconds since the observation start of the run starting at `epoch_unix_ns`.
    fn seconds_after(&self, epoch_unix_ns: u64) -> u32 {
        let ns = u64::try_from(self.timestamp.sec).unwrap_or(0) * 1_000_000_000
            + u64::from(self.timestamp.nanosec);
        (ns.saturating_sub(epoch_unix_ns) / 1_000_000_000) as u32
    }
}

/// A recorded image with the second of the run it belongs to (the recording's stamp; the
/// image's own timestamp is absolute).
#[derive(Clone, Debug, PartialEq)]
pub struct StampedImage {
    /// Seconds since the observation start: its length.
    pub t_s: u32,
    /// The image.
    pub image: RawImage,
}

impl StampedImage {
    /// `image`, stamped `t_s` seconds after the start; its timestamp is the start
    /// (`epoch_unix_ns`) plus `t_s`.
    pub fn new(epoch_unix_ns: u64, t_s: u32, mut image: RawImage) -> StampedImage {
        image.timestamp = Time::from_unix_ns(epoch_unix_ns + u64::from(t_s) * 1_000_000_000);
        debug_assert_eq!(image.seconds_after(epoch_unix_ns), t_s);
        StampedImage { t_s, image }
    }
}

impl Serialize for StampedImage {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.image.serialize(s)
    }
}

impl<'de> Deserialize<'de> for StampedImage {
    /// The image alone: `t_s` is not on the wire (0 here; the recording's log time has it).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(StampedImage {
            t_s: 0,
            image: RawImage::deserialize(d)?,
        })
    }
}

impl StreamMessage for StampedImage {
    const TYPE_NAME: &'static str = "foxglove_msgs/msg/RawImage";
    const DEFINITION: &'static str = "builtin_interfaces/Time timestamp\nstring frame_id\n\
uint32 width\nuint32 height\nstring encoding\nuint32 step\nuint8[] data\n";
    const DEPENDENCIES: &'static [(&'static str, &'static str)] =
        &[("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n")];
    fn seq(&self) -> u64 {
        0
    }
    fn t_s(&self) -> u32 {
        self.t_s
    }
}

/// The imager's figures of a run (section 4.2.1), recorded once after its images.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImageResult {
    /// Sequence number (0: one per run).
    pub seq: u64,
    /// Seconds since the observation start: its length.
    pub t_s: u32,
    /// Image side, pixels.
    pub pixels: u32,
    /// Pixel size, micro-arcseconds.
    pub pixel_size_uas: f64,
    /// Restoring beam, full widths at half maximum, micro-arcseconds.
    pub beam_major_uas: f64,
    /// See `beam_major_uas`.
    pub beam_minor_uas: f64,
    /// Position angle of the beam's major axis, east of north, degrees.
    pub beam_position_angle_deg: f64,
    /// Peak of the restored image, Jy/beam.
    pub peak_jy_per_beam: f64,
    /// Position of the peak, east and north of the phase centre, micro-arcseconds.
    pub peak_east_uas: f64,
    /// See `peak_east_uas`.
    pub peak_north_uas: f64,
    /// Image coherence: peak / model flux (section 4.2.1).
    pub coherence: f64,
    /// Offset of the peak from the true target position, micro-arcseconds.
    pub position_offset_uas: f64,
    /// Offset of the peak from where the reference source's a priori position error moves
    /// it, micro-arcseconds.
    pub astrometric_offset_uas: f64,
    /// rms of the residual image, Jy/beam.
    pub residual_rms_jy_per_beam: f64,
    /// CLEAN subtractions.
    pub clean_iterations: u32,
    /// Visibilities gridded.
    pub visibilities: u64,
}

impl StreamMessage for ImageResult {
    const TYPE_NAME: &'static str = "aris/msg/ImageResult";
    const DEFINITION: &'static str = "uint64 seq\nuint32 t_s\nuint32 pixels\n\
float64 pixel_size_uas\nfloat64 beam_major_uas # restoring beam FWHM\nfloat64 beam_minor_uas\n\
float64 beam_position_angle_deg # east of north\nfloat64 peak_jy_per_beam\n\
float64 peak_east_uas\nfloat64 peak_north_uas\nfloat64 coherence # peak / model flux\n\
float64 position_offset_uas # from the true position\n\
float64 astrometric_offset_uas # from where the reference's a priori error moves it\n\
float64 residual_rms_jy_per_beam\nuint32 clean_iterations\nuint64 visibilities\n";
    const DEPENDENCIES: &'static [(&'static str, &'static str)] = &[];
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
    use crate::wire::{decode, encode};

    #[test]
    fn a_sky_image_is_turned_north_up_east_left_and_has_the_raw_image_layout() {
        // 2 x 2: (i, j) = (0, 0) south-west... value = 10 j + i.
        let values = [0.0, 1.0, 10.0, 11.0];
        let m = StampedImage::new(
            1_000_000_000_500,
            7,
            RawImage::of_sky(Time::default(), 2, &values),
        );
        assert_eq!(
            m.image.timestamp,
            Time {
                sec: 1007,
                nanosec: 500
            }
        );
        let px: Vec<f32> = m
            .image
            .data
            .chunks(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect();
        // Top row is north (j = 1), its left pixel east (i = 1).
        assert_eq!(px, [11.0, 10.0, 1.0, 0.0]);
        let bytes = encode(&m);
        // Header 4; sec @0, nanosec @4, frame_id length @8 (4) "sky\0" @12, width @16,
        // height @20, encoding length @24 (6) "32FC1\0" @28, 2 pad, step @36, data length
        // @40, 16 data bytes @44: 60 bytes of body.
        assert_eq!(bytes.len(), 4 + 60);
        assert_eq!(&bytes[4 + 40..4 + 44], &16u32.to_le_bytes());
        let back: StampedImage = decode(&bytes).unwrap();
        assert_eq!(back.image, m.image);
    }
}
