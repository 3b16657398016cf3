//! FITS-IDI (the FITS Interferometry Data Interchange convention, AIPS memo 114): what a VLBI
//! correlator delivers to AIPS `FITLD` and CASA `importfitsidi`.
//!
//! One file holds one [`Dataset`]: the primary HDU (no data, `GROUPS = T`, `CORRELAT`), then
//! ARRAY_GEOMETRY, FREQUENCY, SOURCE, ANTENNA and UV_DATA, each with the shared keywords
//! (`TABREV`, `OBSCODE`, `NO_STKD`, `STK_1`, `NO_BAND`, `NO_CHAN`, `REF_FREQ`, `CHAN_BW`,
//! `REF_PIXL`).
//!
//! - ARRAY_GEOMETRY: `STABXYZ` are the ITRF positions relative to `ARRAYX/Y/Z` (a point on
//!   the surface at longitude 0, [`Setup::array_centre_itrf_m`]); an orbiting antenna has
//!   `MNTSTA = 2`, `STABXYZ = 0` (the convention of both antenna tables:
//!   [`crate::Antenna::station_offset_m`]) and `NUMORB = 6` orbital elements in `ORBPARM`
//!   (semi-major axis m, eccentricity, inclination, right ascension of the ascending node,
//!   argument of perigee, mean anomaly at 0h of `RDATE`, degrees, in the GCRS); ground
//!   antennas have zeros there.
//! - UV_DATA: `UU--SIN`, `VV--SIN`, `WW--SIN` in seconds (double precision), `DATE` (Julian
//!   date of 0h UTC of `RDATE`), `TIME` (days since), `BASELINE` = 256 a1 + a2, `SOURCE`,
//!   `FREQID`, `INTTIM`, `WEIGHT` (one per band and Stokes; 0 when flagged) and `FLUX`
//!   (`TMATX` true; axes COMPLEX (re, im), STOKES, FREQ, BAND, RA, DEC), the conjugate of
//!   the UVFITS visibility (see the crate overview). `EQUINOX = 2000.0`, a real as the FITS
//!   Standard reserves the keyword; the SOURCE table's `EQUINOX` column holds `'J2000'`.

use std::path::Path;

use fitsio::tables::ColumnDataType as T;

use crate::fitsutil::{Writer, col, complete_or_absent, fit, text_col};
use crate::{Dataset, ExchangeError, ReferenceDate, SPEED_OF_LIGHT_M_S, Setup};

/// Writes `data` as a FITS-IDI file at `path` (replacing one there); on an error nothing is
/// left at `path`.
///
/// # Errors
/// An invalid set-up or record ([`ExchangeError`]), or what cfitsio reports.
pub fn write(path: &Path, setup: &Setup, data: &Dataset) -> Result<(), ExchangeError> {
    setup.validate()?;
    crate::uvfits::check_records(setup, data)?;
    complete_or_absent(path, || {
        let mut w = Writer::create_empty(path)?;
        let date = ReferenceDate::of(setup.start);
        primary(&mut w, setup, &date)?;
        array_geometry(&mut w, setup, &date)?;
        frequency(&mut w, setup, &date)?;
        source(&mut w, setup, &date, data)?;
        antenna(&mut w, setup, &date)?;
        uv_data(&mut w, setup, &date, data)?;
        w.flush()
    })
}

fn primary(w: &mut Writer, setup: &Setup, date: &ReferenceDate) -> Result<(), ExchangeError> {
    w.key_bool("GROUPS", true, "FITS-IDI: groups convention, no data here")?;
    w.key_i64("GCOUNT", 0, "")?;
    w.key_i64("PCOUNT", 0, "")?;
    w.key_str("CORRELAT", "ARIS-RS", "simulated correlator (ARIS-RS)")?;
    w.key_str("FXCORVER", env!("CARGO_PKG_VERSION"), "")?;
    w.key_str("TELESCOP", &fit(&setup.telescope, 16), "")?;
    w.key_str("OBSERVER", &fit(&setup.observer, 16), "")?;
    w.key_str("ORIGIN", "ARIS-RS simulation", "")?;
    w.key_str("DATE-OBS", &date.iso(), "reference date")?;
    w.history("ARIS-RS: simulated VLBI phase-referencing observation (Asaki et al. 2007)")
}

/// The keywords every FITS-IDI table carries.
fn shared_keys(w: &mut Writer, setup: &Setup, date: &ReferenceDate) -> Result<(), ExchangeError> {
    w.key_i64("EXTVER", 1, "")?;
    w.key_i64("TABREV", 2, "")?;
    w.key_str("OBSCODE", &fit(&setup.observer, 16), "")?;
    w.key_str("RDATE", &date.iso(), "reference date")?;
    w.key_i64("NO_STKD", 1, "one polarisation product")?;
    w.key_i64("STK_1", -1, "RR: one polarisation product")?;
    w.key_i64("NO_BAND", 1, "")?;
    w.key_i64("NO_CHAN", setup.channel_frequencies_hz.len() as i64, "")?;
    w.key_f64("REF_FREQ", setup.reference_frequency_hz(), "Hz")?;
    w.key_f64("CHAN_BW", setup.channel_width_hz, "Hz")?;
    w.key_f64("REF_PIXL", 1.0, "")
}

fn array_geometry(
    w: &mut Writer,
    setup: &Setup,
    date: &ReferenceDate,
) -> Result<(), ExchangeError> {
    let a = setup.antenna_columns();
    let n = a.names.len();
    let hdu = w.table(
        "ARRAY_GEOMETRY",
        &[
            text_col("ANNAME", 8)?,
            col("STABXYZ", T::Double, 3)?,
            col("DERXYZ", T::Float, 3)?,
            col("ORBPARM", T::Double, a.numorb)?,
            col("NOSTA", T::Int, 1)?,
            col("MNTSTA", T::Int, 1)?,
            col("STAXOF", T::Float, 3)?,
            col("DIAMETER", T::Float, 1)?,
        ],
    )?;
    shared_keys(w, setup, date)?;
    let centre = setup.array_centre_itrf_m();
    w.key_f64("ARRAYX", centre[0], "m, ITRF")?;
    w.key_f64("ARRAYY", centre[1], "m, ITRF")?;
    w.key_f64("ARRAYZ", centre[2], "m, ITRF")?;
    w.key_str("ARRNAM", &fit(&setup.telescope, 16), "")?;
    w.key_str("FRAME", "GEOCENTRIC", "")?;
    w.key_i64(
        "NUMORB",
        a.numorb as i64,
        "orbital elements of orbiting antennas",
    )?;
    w.key_f64("FREQ", setup.reference_frequency_hz(), "Hz")?;
    w.key_str("TIMSYS", "UTC", "")?;
    w.key_str("TIMESYS", "UTC", "")?;
    w.key_f64("GSTIA0", date.gst_0h_deg, "deg, GMST at 0h UTC (UT1 = UTC)")?;
    w.key_f64("DEGPDY", 360.985_647_366_29, "deg per day, Earth rotation")?;
    w.key_f64("UT1UTC", 0.0, "s")?;
    w.key_f64("IATUTC", date.tai_utc_s, "s")?;
    w.key_f64("POLARX", 0.0, "arcsec")?;
    w.key_f64("POLARY", 0.0, "arcsec")?;
    w.column(&hdu, "ANNAME", &a.names)?;
    w.column(&hdu, "STABXYZ", &a.stabxyz)?;
    w.column(&hdu, "DERXYZ", &vec![0.0f32; 3 * n])?;
    if a.numorb > 0 {
        w.column(&hdu, "ORBPARM", &a.orbparm)?;
    }
    w.column(&hdu, "NOSTA", &a.nosta)?;
    w.column(&hdu, "MNTSTA", &a.mntsta)?;
    w.column(&hdu, "STAXOF", &vec![0.0f32; 3 * n])?;
    w.column(&hdu, "DIAMETER", &a.diameter)
}

fn frequency(w: &mut Writer, setup: &Setup, date: &ReferenceDate) -> Result<(), ExchangeError> {
    let hdu = w.table(
        "FREQUENCY",
        &[
            col("FREQID", T::Int, 1)?,
            col("BANDFREQ", T::Double, 1)?,
            col("CH_WIDTH", T::Float, 1)?,
            col("TOTAL_BANDWIDTH", T::Float, 1)?,
            col("SIDEBAND", T::Int, 1)?,
            col("BB_CHAN", T::Int, 1)?,
        ],
    )?;
    shared_keys(w, setup, date)?;
    let n = setup.channel_frequencies_hz.len() as f64;
    w.column(&hdu, "FREQID", &[1i32])?;
    w.column(&hdu, "BANDFREQ", &[0.0f64])?;
    w.column(&hdu, "CH_WIDTH", &[setup.channel_width_hz as f32])?;
    w.column(
        &hdu,
        "TOTAL_BANDWIDTH",
        &[(setup.channel_width_hz * n) as f32],
    )?;
    w.column(&hdu, "SIDEBAND", &[1i32])?;
    w.column(&hdu, "BB_CHAN", &[1i32])
}

fn source(
    w: &mut Writer,
    setup: &Setup,
    date: &ReferenceDate,
    data: &Dataset,
) -> Result<(), ExchangeError> {
    let hdu = w.table(
        "SOURCE",
        &[
            col("SOURCE_ID", T::Int, 1)?,
            text_col("SOURCE", 16)?,
            col("QUAL", T::Int, 1)?,
            text_col("CALCODE", 4)?,
            col("FREQID", T::Int, 1)?,
            col("IFLUX", T::Float, 1)?,
            col("QFLUX", T::Float, 1)?,
            col("UFLUX", T::Float, 1)?,
            col("VFLUX", T::Float, 1)?,
            col("ALPHA", T::Float, 1)?,
            col("FREQOFF", T::Double, 1)?,
            col("RAEPO", T::Double, 1)?,
            col("DECEPO", T::Double, 1)?,
            text_col("EQUINOX", 8)?,
            col("RAAPP", T::Double, 1)?,
            col("DECAPP", T::Double, 1)?,
            col("SYSVEL", T::Double, 1)?,
            text_col("VELTYP", 8)?,
            text_col("VELDEF", 8)?,
            col("RESTFREQ", T::Double, 1)?,
            col("PMRA", T::Double, 1)?,
            col("PMDEC", T::Double, 1)?,
            col("PARALLAX", T::Float, 1)?,
            col("EPOCH", T::Double, 1)?,
        ],
    )?;
    shared_keys(w, setup, date)?;
    let s = data.source;
    let (ra, dec) = (s.ra_rad.to_degrees(), s.dec_rad.to_degrees());
    w.column(&hdu, "SOURCE_ID", &[1i32])?;
    w.column(&hdu, "SOURCE", &[fit(&s.name, 16)])?;
    w.column(&hdu, "QUAL", &[0i32])?;
    w.column(&hdu, "CALCODE", &[String::from(data.calcode())])?;
    w.column(&hdu, "FREQID", &[1i32])?;
    w.column(&hdu, "IFLUX", &[s.flux_jy as f32])?;
    for c in ["QFLUX", "UFLUX", "VFLUX", "ALPHA", "PARALLAX"] {
        w.column(&hdu, c, &[0.0f32])?;
    }
    for c in ["FREQOFF", "SYSVEL", "RESTFREQ", "PMRA", "PMDEC"] {
        w.column(&hdu, c, &[0.0f64])?;
    }
    // The simulation works in the GCRS: the apparent place is the J2000 one.
    w.column(&hdu, "RAEPO", &[ra])?;
    w.column(&hdu, "DECEPO", &[dec])?;
    w.column(&hdu, "RAAPP", &[ra])?;
    w.column(&hdu, "DECAPP", &[dec])?;
    w.column(&hdu, "EQUINOX", &[String::from("J2000")])?;
    w.column(&hdu, "VELTYP", &[String::from("GEOCENTR")])?;
    w.column(&hdu, "VELDEF", &[String::from("RADIO")])?;
    w.column(&hdu, "EPOCH", &[2000.0f64])
}

fn antenna(w: &mut Writer, setup: &Setup, date: &ReferenceDate) -> Result<(), ExchangeError> {
    let hdu = w.table(
        "ANTENNA",
        &[
            col("TIME", T::Double, 1)?,
            col("TIME_INTERVAL", T::Float, 1)?,
            text_col("ANNAME", 8)?,
            col("ANTENNA_NO", T::Int, 1)?,
            col("ARRAY", T::Int, 1)?,
            col("FREQID", T::Int, 1)?,
            col("NO_LEVELS", T::Int, 1)?,
            text_col("POLTYA", 1)?,
            col("POLAA", T::Float, 1)?,
            text_col("POLTYB", 1)?,
            col("POLAB", T::Float, 1)?,
        ],
    )?;
    shared_keys(w, setup, date)?;
    w.key_i64("NOPCAL", 0, "")?;
    w.key_str("POLTYPE", "APPROX", "")?;
    let n = setup.antennas.len();
    // One row per antenna valid for ten days around the start.
    w.column(&hdu, "TIME", &vec![date.days(0.0); n])?;
    w.column(&hdu, "TIME_INTERVAL", &vec![10.0f32; n])?;
    let names: Vec<String> = setup.antennas.iter().map(|x| fit(&x.name, 8)).collect();
    w.column(&hdu, "ANNAME", &names)?;
    w.column(&hdu, "ANTENNA_NO", &(1..=n as i32).collect::<Vec<_>>())?;
    w.column(&hdu, "ARRAY", &vec![1i32; n])?;
    w.column(&hdu, "FREQID", &vec![1i32; n])?;
    w.column(&hdu, "NO_LEVELS", &vec![4i32; n])?;
    w.column(&hdu, "POLTYA", &vec![String::from("R"); n])?;
    w.column(&hdu, "POLAA", &vec![0.0f32; n])?;
    w.column(&hdu, "POLTYB", &vec![String::from("L"); n])?;
    w.column(&hdu, "POLAB", &vec![0.0f32; n])
}

/// Rows written per cfitsio call.
const CHUNK: usize = 8192;

/// The UV_DATA table: its columns, its keywords (the FLUX matrix's axes among them) and its
/// records.
fn uv_data(
    w: &mut Writer,
    setup: &Setup,
    date: &ReferenceDate,
    data: &Dataset,
) -> Result<(), ExchangeError> {
    let nchan = setup.channel_frequencies_hz.len();
    w.table(
        "UV_DATA",
        &[
            col("UU--SIN", T::Double, 1)?,
            col("VV--SIN", T::Double, 1)?,
            col("WW--SIN", T::Double, 1)?,
            col("DATE", T::Double, 1)?,
            col("TIME", T::Double, 1)?,
            col("BASELINE", T::Int, 1)?,
            col("SOURCE", T::Int, 1)?,
            col("FREQID", T::Int, 1)?,
            col("INTTIM", T::Float, 1)?,
            col("WEIGHT", T::Float, 1)?,
            col("FLUX", T::Float, 2 * nchan)?,
        ],
    )?;
    shared_keys(w, setup, date)?;
    for (k, unit) in [
        (1, "SECONDS"),
        (2, "SECONDS"),
        (3, "SECONDS"),
        (4, "DAYS"),
        (5, "DAYS"),
        (9, "SECONDS"),
        (11, "UNCALIB"),
    ] {
        w.key_str(&format!("TUNIT{k}"), unit, "")?;
    }
    w.key_i64("NMATRIX", 1, "")?;
    w.key_i64("MAXIS", 6, "")?;
    w.key_bool("TMATX11", true, "FLUX is the matrix")?;
    let axes: [(&str, usize, f64, f64, f64); 6] = [
        ("COMPLEX", 2, 1.0, 1.0, 1.0),
        ("STOKES", 1, -1.0, -1.0, 1.0),
        (
            "FREQ",
            nchan,
            setup.reference_frequency_hz(),
            setup.channel_width_hz,
            1.0,
        ),
        ("BAND", 1, 1.0, 1.0, 1.0),
        ("RA", 1, data.source.ra_rad.to_degrees(), 1.0, 1.0),
        ("DEC", 1, data.source.dec_rad.to_degrees(), 1.0, 1.0),
    ];
    for (k, (name, n, crval, cdelt, crpix)) in axes.iter().enumerate() {
        let k = k + 1;
        w.key_i64(&format!("MAXIS{k}"), *n as i64, "")?;
        w.key_str(&format!("CTYPE{k}"), name, "")?;
        w.key_f64(&format!("CDELT{k}"), *cdelt, "")?;
        w.key_f64(&format!("CRPIX{k}"), *crpix, "")?;
        w.key_f64(&format!("CRVAL{k}"), *crval, "")?;
    }
    // The FITS Standard reserves EQUINOX for a real number of years (casacore, reading it
    // for CASA's importfitsidi, warns of a string); the SOURCE table's EQUINOX column
    // carries the convention's 'J2000' for each source.
    w.key_f64("EQUINOX", 2000.0, "years: J2000")?;
    w.key_str("WEIGHTYP", "NORMAL", "")?;
    w.key_str("DATE-OBS", &date.iso(), "")?;
    w.key_str("TELESCOP", &fit(&setup.telescope, 16), "")?;
    w.key_str("OBSERVER", &fit(&setup.observer, 16), "")?;
    w.key_f64("VIS_SCAL", 1.0, "")?;
    w.key_str("SORT", "T*", "time order")?;
    uv_data_rows(w, setup, date, data)
}

/// The records of UV_DATA, [`CHUNK`] rows per cfitsio call.
fn uv_data_rows(
    w: &mut Writer,
    setup: &Setup,
    date: &ReferenceDate,
    data: &Dataset,
) -> Result<(), ExchangeError> {
    let nchan = setup.channel_frequencies_hz.len();
    let v = data.visibilities;
    let rows = v.rows();
    let c = SPEED_OF_LIGHT_M_S;
    for start in (0..rows.len()).step_by(CHUNK) {
        let end = (start + CHUNK).min(rows.len());
        let chunk = &rows[start..end];
        let col_f64 = |f: &dyn Fn(&crate::Row) -> f64| chunk.iter().map(f).collect::<Vec<f64>>();
        // (u, v, w) of r_i - r_j and the conjugate visibility (see the crate overview).
        let uu = col_f64(&|r| -r.uvw_m[0] / c);
        let vv = col_f64(&|r| -r.uvw_m[1] / c);
        let ww = col_f64(&|r| -r.uvw_m[2] / c);
        let day = col_f64(&|_| date.jd_0h);
        let time = col_f64(&|r| date.days(r.t_s));
        let bl: Vec<i32> = chunk
            .iter()
            .map(|r| 256 * (i32::from(r.baseline[0]) + 1) + i32::from(r.baseline[1]) + 1)
            .collect();
        let ones = vec![1i32; chunk.len()];
        let inttim = vec![setup.integration_s as f32; chunk.len()];
        let weight: Vec<f32> = chunk
            .iter()
            .map(|r| if r.flagged { 0.0 } else { r.weight })
            .collect();
        let mut flux = Vec::with_capacity(2 * nchan * chunk.len());
        for k in start..end {
            for z in v.vis(k) {
                flux.push(z.re);
                flux.push(-z.im);
            }
        }
        w.cells("UU--SIN", start, &uu)?;
        w.cells("VV--SIN", start, &vv)?;
        w.cells("WW--SIN", start, &ww)?;
        w.cells("DATE", start, &day)?;
        w.cells("TIME", start, &time)?;
        w.cells("BASELINE", start, &bl)?;
        w.cells("SOURCE", start, &ones)?;
        w.cells("FREQID", start, &ones)?;
        w.cells("INTTIM", start, &inttim)?;
        w.cells("WEIGHT", start, &weight)?;
        w.cells("FLUX", start, &flux)?;
    }
    Ok(())
}
