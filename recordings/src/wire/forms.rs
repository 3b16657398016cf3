//! The wire forms of the batch messages: what a person plotting a recording needs beside
//! what the stages need, written on encoding and checked (or dropped) on decoding.
//!
//! - Every complex value (`aris/Complex`) carries its amplitude and phase beside re and im.
//!   They are derived: a decoder takes re and im and ignores the other two.
//! - Every batch carries the run's station codes, and each of its elements the name of its
//!   baseline (`"KP-VSOP2"`: the codes of `baseline[0]` and `baseline[1]`), so a plot can
//!   pick a baseline by name. A decoder checks each name against the codes.

use std::sync::Arc;

use serde::ser::{SerializeSeq, SerializeStruct};
use serde::{Deserialize, Serialize, Serializer};

use crate::{CalSolution, CalibratedFringe, Channels, Complex, Flags, Fringe, SourceRole};

/// The name of baseline `b` among `stations`: their two codes joined by `-` (`?` for an index
/// outside the list).
pub fn baseline_name(stations: &[String], b: [u16; 2]) -> String {
    let code = |i: u16| stations.get(usize::from(i)).map_or("?", String::as_str);
    format!("{}-{}", code(b[0]), code(b[1]))
}

/// A complex value as the wire writes it: re, im, amplitude, phase (rad, in (-pi, pi]).
struct ComplexOut<'a>(&'a Complex);

impl Serialize for ComplexOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Complex", 4)?;
        st.serialize_field("re", &self.0.re)?;
        st.serialize_field("im", &self.0.im)?;
        st.serialize_field("amplitude", &self.0.norm())?;
        st.serialize_field("phase_rad", &self.0.arg())?;
        st.end()
    }
}

/// A sequence of complex values in their wire form.
struct ChannelsOut<'a>(&'a [Complex]);

impl Serialize for ChannelsOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for v in self.0 {
            seq.serialize_element(&ComplexOut(v))?;
        }
        seq.end()
    }
}

/// A complex value as read from the wire: the derived amplitude and phase are read past
/// (serde skips the fields it has no place for only by name, and CDR has no names).
#[derive(Deserialize)]
struct ComplexIn {
    re: f64,
    im: f64,
    #[serde(rename = "amplitude")]
    _amplitude: f64,
    #[serde(rename = "phase_rad")]
    _phase_rad: f64,
}

impl From<ComplexIn> for Complex {
    fn from(c: ComplexIn) -> Complex {
        Complex::new(c.re, c.im)
    }
}

fn channels(v: Vec<ComplexIn>) -> Channels {
    v.into_iter().map(Complex::from).collect()
}

/// The station codes of a batch as a sequence of strings.
struct StationsOut<'a>(&'a [String]);

impl Serialize for StationsOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0)
    }
}

/// A batch's elements with their baseline names.
struct ElementsOut<'a, T> {
    stations: &'a [String],
    items: &'a [T],
}

impl<T: Element> Serialize for ElementsOut<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.items.len()))?;
        for item in self.items {
            seq.serialize_element(&Named {
                item,
                name: baseline_name(self.stations, item.baseline()),
            })?;
        }
        seq.end()
    }
}

/// One element of a batch with its baseline's name.
struct Named<'a, T> {
    item: &'a T,
    name: String,
}

/// A batch element: it has a baseline and writes its wire form given its name.
pub(super) trait Element {
    /// The number of fields of the wire form.
    const FIELDS: usize;
    /// Its baseline.
    fn baseline(&self) -> [u16; 2];
    /// Its fields, in the order of its ros2msg definition, `name` after `baseline`.
    fn write<S: SerializeStruct>(&self, name: &str, st: &mut S) -> Result<(), S::Error>;
}

impl<T: Element> Serialize for Named<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("Element", T::FIELDS)?;
        self.item.write(&self.name, &mut st)?;
        st.end()
    }
}

impl Element for Fringe {
    const FIELDS: usize = 12;
    fn baseline(&self) -> [u16; 2] {
        self.baseline
    }
    fn write<S: SerializeStruct>(&self, name: &str, st: &mut S) -> Result<(), S::Error> {
        st.serialize_field("seq", &self.seq)?;
        st.serialize_field("t_s", &self.t_s)?;
        st.serialize_field("baseline", &self.baseline)?;
        st.serialize_field("baseline_name", name)?;
        st.serialize_field("source", &self.source)?;
        st.serialize_field("uvw_m", &self.uvw_m)?;
        st.serialize_field("flags", &self.flags)?;
        st.serialize_field("sigma_jy", &self.sigma_jy)?;
        st.serialize_field("model", &ComplexOut(&self.model))?;
        st.serialize_field("delay_error_s", &self.delay_error_s)?;
        st.serialize_field("tec_error", &self.tec_error)?;
        st.serialize_field("vis", &ChannelsOut(&self.vis))
    }
}

impl Element for CalibratedFringe {
    const FIELDS: usize = 14;
    fn baseline(&self) -> [u16; 2] {
        self.baseline
    }
    fn write<S: SerializeStruct>(&self, name: &str, st: &mut S) -> Result<(), S::Error> {
        st.serialize_field("seq", &self.seq)?;
        st.serialize_field("t_s", &self.t_s)?;
        st.serialize_field("baseline", &self.baseline)?;
        st.serialize_field("baseline_name", name)?;
        st.serialize_field("uvw_m", &self.uvw_m)?;
        st.serialize_field("flags", &self.flags)?;
        st.serialize_field("sigma_jy", &self.sigma_jy)?;
        st.serialize_field("model", &ComplexOut(&self.model))?;
        st.serialize_field("delay_error_s", &self.delay_error_s)?;
        st.serialize_field("tec_error", &self.tec_error)?;
        st.serialize_field("phase_cal_rad", &self.phase_cal_rad)?;
        st.serialize_field("phase_adjust_rad", &self.phase_adjust_rad)?;
        st.serialize_field("bigradient_phase_rad", &self.bigradient_phase_rad)?;
        st.serialize_field("vis", &ChannelsOut(&self.vis))
    }
}

impl Element for CalSolution {
    const FIELDS: usize = 9;
    fn baseline(&self) -> [u16; 2] {
        self.baseline
    }
    fn write<S: SerializeStruct>(&self, name: &str, st: &mut S) -> Result<(), S::Error> {
        st.serialize_field("seq", &self.seq)?;
        st.serialize_field("source", &self.source)?;
        st.serialize_field("baseline", &self.baseline)?;
        st.serialize_field("baseline_name", name)?;
        st.serialize_field("cycle", &self.cycle)?;
        st.serialize_field("t_centre_s", &self.t_centre_s)?;
        st.serialize_field("phase_rad", &self.phase_rad)?;
        st.serialize_field("amplitude_jy", &self.amplitude_jy)?;
        st.serialize_field("n_samples", &self.n_samples)
    }
}

/// Write a batch: `seq`, `t_s`, the station codes, then the elements named.
pub(super) fn write_batch<S: Serializer, T: Element>(
    s: S,
    seq: u64,
    t_s: u32,
    stations: &[String],
    items: &[T],
) -> Result<S::Ok, S::Error> {
    let mut st = s.serialize_struct("Batch", 4)?;
    st.serialize_field("seq", &seq)?;
    st.serialize_field("t_s", &t_s)?;
    st.serialize_field("stations", &StationsOut(stations))?;
    st.serialize_field("items", &ElementsOut { stations, items })?;
    st.end()
}

/// A batch as read from the wire, before its names are checked.
#[derive(Deserialize)]
pub(super) struct BatchIn<T> {
    seq: u64,
    t_s: u32,
    stations: Vec<String>,
    items: Vec<T>,
}

/// The parts of a batch read from the wire: `seq`, `t_s`, the station codes, the elements.
pub(super) type BatchParts<T> = (u64, u32, Arc<[String]>, Vec<T>);

impl<T: ElementIn> BatchIn<T> {
    /// The batch's parts, each element's name checked against the station codes.
    pub fn checked(self) -> Result<BatchParts<T::Out>, String> {
        let mut items = Vec::with_capacity(self.items.len());
        for item in self.items {
            let (name, item) = item.split();
            let expected = baseline_name(&self.stations, T::baseline(&item));
            if name != expected {
                return Err(format!(
                    "baseline_name {name:?} of element {} is not {expected:?}, its baseline's",
                    items.len()
                ));
            }
            items.push(item);
        }
        Ok((self.seq, self.t_s, self.stations.into(), items))
    }
}

/// An element as read from the wire: its baseline name and the element.
pub(super) trait ElementIn {
    /// The message type.
    type Out;
    /// The baseline name and the message.
    fn split(self) -> (String, Self::Out);
    /// The message's baseline.
    fn baseline(out: &Self::Out) -> [u16; 2];
}

/// A [`Fringe`] as read from the wire.
#[derive(Deserialize)]
pub(super) struct FringeIn {
    seq: u64,
    t_s: u32,
    baseline: [u16; 2],
    baseline_name: String,
    source: SourceRole,
    uvw_m: [f64; 3],
    flags: Flags,
    sigma_jy: f64,
    model: ComplexIn,
    delay_error_s: f64,
    tec_error: f64,
    vis: Vec<ComplexIn>,
}

impl ElementIn for FringeIn {
    type Out = Fringe;
    fn split(self) -> (String, Fringe) {
        let f = Fringe {
            seq: self.seq,
            t_s: self.t_s,
            baseline: self.baseline,
            source: self.source,
            uvw_m: self.uvw_m,
            flags: self.flags,
            sigma_jy: self.sigma_jy,
            model: self.model.into(),
            delay_error_s: self.delay_error_s,
            tec_error: self.tec_error,
            vis: channels(self.vis),
        };
        (self.baseline_name, f)
    }
    fn baseline(out: &Fringe) -> [u16; 2] {
        out.baseline
    }
}

/// A [`CalibratedFringe`] as read from the wire.
#[derive(Deserialize)]
pub(super) struct CalibratedIn {
    seq: u64,
    t_s: u32,
    baseline: [u16; 2],
    baseline_name: String,
    uvw_m: [f64; 3],
    flags: Flags,
    sigma_jy: f64,
    model: ComplexIn,
    delay_error_s: f64,
    tec_error: f64,
    phase_cal_rad: f64,
    phase_adjust_rad: f64,
    bigradient_phase_rad: f64,
    vis: Vec<ComplexIn>,
}

impl ElementIn for CalibratedIn {
    type Out = CalibratedFringe;
    fn split(self) -> (String, CalibratedFringe) {
        let c = CalibratedFringe {
            seq: self.seq,
            t_s: self.t_s,
            baseline: self.baseline,
            uvw_m: self.uvw_m,
            flags: self.flags,
            sigma_jy: self.sigma_jy,
            model: self.model.into(),
            delay_error_s: self.delay_error_s,
            tec_error: self.tec_error,
            phase_cal_rad: self.phase_cal_rad,
            phase_adjust_rad: self.phase_adjust_rad,
            bigradient_phase_rad: self.bigradient_phase_rad,
            vis: channels(self.vis),
        };
        (self.baseline_name, c)
    }
    fn baseline(out: &CalibratedFringe) -> [u16; 2] {
        out.baseline
    }
}

/// A [`CalSolution`] as read from the wire.
#[derive(Deserialize)]
pub(super) struct SolutionIn {
    seq: u64,
    source: SourceRole,
    baseline: [u16; 2],
    baseline_name: String,
    cycle: u32,
    t_centre_s: f64,
    phase_rad: f64,
    amplitude_jy: f64,
    n_samples: u32,
}

impl ElementIn for SolutionIn {
    type Out = CalSolution;
    fn split(self) -> (String, CalSolution) {
        let s = CalSolution {
            seq: self.seq,
            source: self.source,
            baseline: self.baseline,
            cycle: self.cycle,
            t_centre_s: self.t_centre_s,
            phase_rad: self.phase_rad,
            amplitude_jy: self.amplitude_jy,
            n_samples: self.n_samples,
        };
        (self.baseline_name, s)
    }
    fn baseline(out: &CalSolution) -> [u16; 2] {
        out.baseline
    }
}
