//! Single-source random-groups UVFITS (AIPS memo 117) with an `AIPS AN` antenna table: what
//! AIPS, CASA `importuvfits`, difmap and pyuvdata read.
//!
//! The primary HDU holds the groups (`BITPIX = -32`): the data axes COMPLEX (re, im, weight),
//! STOKES (RR), FREQ, IF, RA, DEC; the random parameters `UU`, `VV`, `WW` (seconds),
//! `BASELINE` (256 a1 + a2), `DATE` twice (the Julian date split over two 32-bit floats, the
//! first with `PZERO` = the Julian date of 0h UTC of the reference date, so times keep
//! microsecond precision) and `INTTIM`. The AN table follows AIPS: `ARRAYX/Y/Z` is a point on
//! the surface at longitude 0 ([`Setup::array_centre_itrf_m`]), `STABXYZ` relative to it,
//! `FRAME = 'ITRF'`; an orbiting antenna has `MNTSTA = 2`, its elements in `ORBPARM` and
//! `STABXYZ = 0`, as in FITS-IDI ([`crate::Antenna::station_offset_m`]). The `AIPS SU` table
//! holds the one source (no `SOURCE` random parameter: a single-source file).

use std::path::Path;

use fitsio::tables::ColumnDataType as T;

use crate::fitsutil::{Writer, col, complete_or_absent, fit, text_col};
use crate::{Dataset, ExchangeError, ReferenceDate, SPEED_OF_LIGHT_M_S, Setup};

/// The random parameters, in order.
const PARAMS: [&str; 7] = ["UU", "VV", "WW", "BASELINE", "DATE", "DATE", "INTTIM"];

/// Checks that every record's baseline names two antennas of the array, i < j, and that
/// there is something to write.
pub(crate) fn check_records(setup: &Setup, data: &Dataset) -> Result<(), ExchangeError> {
    let n = setup.antennas.len();
    if data.visibilities.is_empty() {
        return Err(ExchangeError::Empty {
            name: data.source.name.clone(),
        });
    }
    if data.visibilities.n_channels() != setup.channel_frequencies_hz.len() {
        return Err(ExchangeError::ChannelCount {
            expected: setup.channel_frequencies_hz.len(),
            got: data.visibilities.n_channels(),
        });
    }
    for (record, r) in data.visibilities.rows().iter().enumerate() {
        let [i, j] = r.baseline;
        if i >= j || usize::from(j) >= n {
            return Err(ExchangeError::Baseline { record, i, j, n });
        }
    }
    Ok(())
}

/// Writes `data` as a UVFITS file at `path` (replacing one there); on an error nothing is
/// left at `path`.
///
/// # Errors
/// An invalid set-up or record ([`ExchangeError`]), or what cfitsio reports.
pub fn write(path: &Path, setup: &Setup, data: &Dataset) -> Result<(), ExchangeError> {
    setup.validate()?;
    check_records(setup, data)?;
    complete_or_absent(path, || {
        let mut w = create_groups(path, setup, data.visibilities.len())?;
        let date = ReferenceDate::of(setup.start);
        primary_keys(&mut w, setup, &date, data)?;
        groups(&mut w, setup, &date, data)?;
        antenna_table(&mut w, setup, &date)?;
        source_table(&mut w, data)?;
        w.flush()
    })
}

/// A new file whose primary HDU is a random-groups array of `gcount` groups.
fn create_groups(path: &Path, setup: &Setup, gcount: usize) -> Result<Writer, ExchangeError> {
    let nchan = setup.channel_frequencies_hz.len() as std::os::raw::c_long;
    Writer::create_with(path, |fptr, status| {
        let mut naxes: [std::os::raw::c_long; 7] = [0, 3, 1, nchan, 1, 1, 1];
        // SAFETY: a live fitsfile from ffinit, seven axis lengths.
        unsafe {
            fitsio::sys::ffphpr(
                fptr,
                1,
                -32,
                7,
                naxes.as_mut_ptr(),
                PARAMS.len() as i64,
                gcount as i64,
                1,
                status,
            )
        };
    })
}

fn primary_keys(
    w: &mut Writer,
    setup: &Setup,
    date: &ReferenceDate,
    data: &Dataset,
) -> Result<(), ExchangeError> {
    let s = data.source;
    w.key_str("OBJECT", &fit(&s.name, 16), "")?;
    w.key_str("TELESCOP", &fit(&setup.telescope, 16), "")?;
    w.key_str("INSTRUME", &fit(&setup.telescope, 16), "")?;
    w.key_str("OBSERVER", &fit(&setup.observer, 16), "")?;
    w.key_str("DATE-OBS", &date.iso(), "reference date")?;
    w.key_str("ORIGIN", "ARIS-RS simulation", "")?;
    w.key_str("BUNIT", "UNCALIB", "")?;
    w.key_f64("EPOCH", 2000.0, "")?;
    w.key_f64("EQUINOX", 2000.0, "")?;
    w.key_f64("OBSRA", s.ra_rad.to_degrees(), "deg")?;
    w.key_f64("OBSDEC", s.dec_rad.to_degrees(), "deg")?;
    w.key_f64("BSCALE", 1.0, "")?;
    w.key_f64("BZERO", 0.0, "")?;
    let axes: [(&str, f64, f64, f64); 6] = [
        ("COMPLEX", 1.0, 1.0, 1.0),
        ("STOKES", -1.0, -1.0, 1.0),
        (
            "FREQ",
            setup.reference_frequency_hz(),
            setup.channel_width_hz,
            1.0,
        ),
        ("IF", 1.0, 1.0, 1.0),
        ("RA", s.ra_rad.to_degrees(), 1.0, 1.0),
        ("DEC", s.dec_rad.to_degrees(), 1.0, 1.0),
    ];
    for (k, (name, crval, cdelt, crpix)) in axes.iter().enumerate() {
        let k = k + 2;
        w.key_str(&format!("CTYPE{k}"), name, "")?;
        w.key_f64(&format!("CRVAL{k}"), *crval, "")?;
        w.key_f64(&format!("CDELT{k}"), *cdelt, "")?;
        w.key_f64(&format!("CRPIX{k}"), *crpix, "")?;
        w.key_f64(&format!("CROTA{k}"), 0.0, "")?;
    }
    for (k, name) in PARAMS.iter().enumerate() {
        let k = k + 1;
        w.key_str(&format!("PTYPE{k}"), name, "")?;
        w.key_f64(&format!("PSCAL{k}"), 1.0, "")?;
        let zero = if k == 5 { date.jd_0h } else { 0.0 };
        w.key_f64(&format!("PZERO{k}"), zero, "")?;
    }
    w.history(if data.phase_referenced {
        "ARIS-RS: phase-referenced to the calibrator (eqs 4-5, 4-6)"
    } else {
        "ARIS-RS: correlator output, not calibrated"
    })
}

fn groups(
    w: &mut Writer,
    setup: &Setup,
    date: &ReferenceDate,
    data: &Dataset,
) -> Result<(), ExchangeError> {
    let v = data.visibilities;
    let c = SPEED_OF_LIGHT_M_S;
    let mut values = Vec::with_capacity(3 * v.n_channels());
    for (k, r) in v.rows().iter().enumerate() {
        let days = date.days(r.t_s);
        let hi = days as f32;
        let lo = (days - f64::from(hi)) as f32;
        // (u, v, w) of r_i - r_j and the visibility as it is (see the crate overview).
        let mut params = [
            (-r.uvw_m[0] / c) as f32,
            (-r.uvw_m[1] / c) as f32,
            (-r.uvw_m[2] / c) as f32,
            (256 * (u32::from(r.baseline[0]) + 1) + u32::from(r.baseline[1]) + 1) as f32,
            hi,
            lo,
            setup.integration_s as f32,
        ];
        let weight = if r.flagged { -r.weight.abs() } else { r.weight };
        values.clear();
        for z in v.vis(k) {
            values.extend([z.re, z.im, weight]);
        }
        let group = k as std::os::raw::c_long + 1;
        let mut status = 0;
        // SAFETY: a live fitsfile; `params` holds PCOUNT floats and `values` one group's data
        // (3 x channels); cfitsio only reads them. No scaling: PSCAL = BSCALE = 1, and the
        // DATE offset (PZERO5) is for the reader.
        unsafe {
            fitsio::sys::ffpgpe(
                w.file.as_raw(),
                group,
                1,
                params.len() as std::os::raw::c_long,
                params.as_mut_ptr(),
                &mut status,
            );
            fitsio::sys::ffppre(
                w.file.as_raw(),
                group,
                1,
                values.len() as i64,
                values.as_mut_ptr(),
                &mut status,
            );
        }
        if status != 0 {
            return Err(w.fail(
                &format!("writing group {group}"),
                crate::fitsutil::status_text(status),
            ));
        }
    }
    Ok(())
}

fn antenna_table(w: &mut Writer, setup: &Setup, date: &ReferenceDate) -> Result<(), ExchangeError> {
    let a = setup.antenna_columns();
    let n = a.names.len();
    let hdu = w.table(
        "AIPS AN",
        &[
            text_col("ANNAME", 8)?,
            col("STABXYZ", T::Double, 3)?,
            col("ORBPARM", T::Double, a.numorb)?,
            col("NOSTA", T::Int, 1)?,
            col("MNTSTA", T::Int, 1)?,
            col("STAXOF", T::Float, 1)?,
            text_col("POLTYA", 1)?,
            col("POLAA", T::Float, 1)?,
            col("POLCALA", T::Float, 2)?,
            text_col("POLTYB", 1)?,
            col("POLAB", T::Float, 1)?,
            col("POLCALB", T::Float, 2)?,
            col("DIAMETER", T::Float, 1)?,
        ],
    )?;
    let centre = setup.array_centre_itrf_m();
    w.key_i64("EXTVER", 1, "")?;
    w.key_f64("ARRAYX", centre[0], "m, ITRF")?;
    w.key_f64("ARRAYY", centre[1], "m, ITRF")?;
    w.key_f64("ARRAYZ", centre[2], "m, ITRF")?;
    w.key_f64("GSTIA0", date.gst_0h_deg, "deg, GMST at 0h UTC (UT1 = UTC)")?;
    w.key_f64("DEGPDY", 360.985_647_366_29, "deg per day")?;
    w.key_f64("FREQ", setup.reference_frequency_hz(), "Hz")?;
    w.key_str("RDATE", &date.iso(), "")?;
    w.key_f64("POLARX", 0.0, "arcsec")?;
    w.key_f64("POLARY", 0.0, "arcsec")?;
    w.key_f64("UT1UTC", 0.0, "s")?;
    w.key_f64("DATUTC", 0.0, "s")?;
    w.key_str("TIMSYS", "UTC", "")?;
    w.key_str("ARRNAM", &fit(&setup.telescope, 16), "")?;
    w.key_str("XYZHAND", "RIGHT", "")?;
    w.key_str("FRAME", "ITRF", "")?;
    w.key_i64("NUMORB", a.numorb as i64, "")?;
    w.key_i64("NO_IF", 1, "")?;
    w.key_i64("NOPCAL", 2, "")?;
    w.key_str("POLTYPE", "APPROX", "")?;
    w.key_i64("FREQID", 1, "")?;
    w.key_f64("IATUTC", date.tai_utc_s, "s")?;
    w.column(&hdu, "ANNAME", &a.names)?;
    w.column(&hdu, "STABXYZ", &a.stabxyz)?;
    if a.numorb > 0 {
        w.column(&hdu, "ORBPARM", &a.orbparm)?;
    }
    w.column(&hdu, "NOSTA", &a.nosta)?;
    w.column(&hdu, "MNTSTA", &a.mntsta)?;
    w.column(&hdu, "STAXOF", &vec![0.0f32; n])?;
    w.column(&hdu, "POLTYA", &vec![String::from("R"); n])?;
    w.column(&hdu, "POLAA", &vec![0.0f32; n])?;
    w.column(&hdu, "POLCALA", &vec![0.0f32; 2 * n])?;
    w.column(&hdu, "POLTYB", &vec![String::from("L"); n])?;
    w.column(&hdu, "POLAB", &vec![0.0f32; n])?;
    w.column(&hdu, "POLCALB", &vec![0.0f32; 2 * n])?;
    w.column(&hdu, "DIAMETER", &a.diameter)
}

/// The `AIPS SU` table (memo 117) of the one source: its name, flux, J2000 position and
/// (zero: a continuum observation) systemic velocity and rest frequency. A single-source
/// file needs none, but CASA's `importuvfits` takes the velocity and rest frequency of its
/// SOURCE table from here and warns without them.
fn source_table(w: &mut Writer, data: &Dataset) -> Result<(), ExchangeError> {
    let hdu = w.table(
        "AIPS SU",
        &[
            col("ID. NO.", T::Int, 1)?,
            text_col("SOURCE", 16)?,
            col("QUAL", T::Int, 1)?,
            text_col("CALCODE", 4)?,
            col("IFLUX", T::Float, 1)?,
            col("QFLUX", T::Float, 1)?,
            col("UFLUX", T::Float, 1)?,
            col("VFLUX", T::Float, 1)?,
            col("FREQOFF", T::Double, 1)?,
            col("BANDWIDTH", T::Double, 1)?,
            col("RAEPO", T::Double, 1)?,
            col("DECEPO", T::Double, 1)?,
            col("EPOCH", T::Double, 1)?,
            col("RAAPP", T::Double, 1)?,
            col("DECAPP", T::Double, 1)?,
            col("LSRVEL", T::Double, 1)?,
            col("RESTFREQ", T::Double, 1)?,
            col("PMRA", T::Double, 1)?,
            col("PMDEC", T::Double, 1)?,
        ],
    )?;
    w.key_i64("EXTVER", 1, "")?;
    w.key_i64("NO_IF", 1, "")?;
    w.key_str("VELTYP", "GEOCENTR", "")?;
    w.key_str("VELDEF", "RADIO", "")?;
    w.key_i64("FREQID", 1, "")?;
    let s = data.source;
    let (ra, dec) = (s.ra_rad.to_degrees(), s.dec_rad.to_degrees());
    w.column(&hdu, "ID. NO.", &[1i32])?;
    w.column(&hdu, "SOURCE", &[fit(&s.name, 16)])?;
    w.column(&hdu, "QUAL", &[0i32])?;
    w.column(&hdu, "CALCODE", &[String::from(data.calcode())])?;
    w.column(&hdu, "IFLUX", &[s.flux_jy as f32])?;
    for c in ["QFLUX", "UFLUX", "VFLUX"] {
        w.column(&hdu, c, &[0.0f32])?;
    }
    for c in [
        "FREQOFF",
        "BANDWIDTH",
        "LSRVEL",
        "RESTFREQ",
        "PMRA",
        "PMDEC",
    ] {
        w.column(&hdu, c, &[0.0f64])?;
    }
    // The simulation works in the GCRS: the apparent place is the J2000 one.
    w.column(&hdu, "RAEPO", &[ra])?;
    w.column(&hdu, "DECEPO", &[dec])?;
    w.column(&hdu, "EPOCH", &[2000.0f64])?;
    w.column(&hdu, "RAAPP", &[ra])?;
    w.column(&hdu, "DECAPP", &[dec])
}
