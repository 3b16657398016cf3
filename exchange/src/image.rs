//! FITS images with a celestial WCS, as AIPS, CASA, DS9 and astropy expect them.
//!
//! Four axes (RA, DEC, FREQ, STOKES; the last two of length 1), 32-bit floats in the primary
//! HDU. The imager's layout (row-major, column `i` at `l = (i - n/2) dx` toward the east) is
//! flipped in RA so that east is to the left, the astronomical convention: FITS pixel
//! `x = n - i` (1-based) with `CDELT1 = -dx`, and the phase centre at
//! `(CRPIX1, CRPIX2) = (n/2, n/2 + 1)`. The projection is `SIN`: the imager's FFT axes are
//! direction cosines `l`, `m`, which is what `SIN` maps.

use std::path::Path;

use fitsio::images::{ImageDescription, ImageType};

use crate::ExchangeError;
use crate::fitsutil::{Writer, complete_or_absent, fit, remove_existing};

/// An elliptical Gaussian restoring beam, FWHM.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestoringBeam {
    /// Major axis, rad.
    pub major_rad: f64,
    /// Minor axis, rad.
    pub minor_rad: f64,
    /// Position angle of the major axis east of north, rad.
    pub position_angle_rad: f64,
}

/// One image and what its header says.
#[derive(Clone, Copy, Debug)]
pub struct SkyImage<'a> {
    /// Side in pixels.
    pub pixels: usize,
    /// Pixel size, rad.
    pub pixel_size_rad: f64,
    /// Row-major values, index `j * pixels + i`, column `i` toward the east (imager layout).
    pub data: &'a [f64],
    /// Phase centre (J2000), rad.
    pub ra_rad: f64,
    /// Phase centre (J2000), rad.
    pub dec_rad: f64,
    /// Centre frequency, Hz.
    pub frequency_hz: f64,
    /// Bandwidth, Hz.
    pub bandwidth_hz: f64,
    /// The restoring beam, written as `BMAJ`, `BMIN`, `BPA` (deg).
    pub beam: Option<RestoringBeam>,
    /// `BUNIT`, e.g. `JY/BEAM`.
    pub unit: &'a str,
    /// `OBJECT`.
    pub object: &'a str,
    /// `TELESCOP`.
    pub telescope: &'a str,
    /// `DATE-OBS`, ISO 8601 UTC: a date (`YYYY-MM-DD`) or a date and time
    /// (`YYYY-MM-DDThh:mm:ss`); `MJD-OBS` is derived from it.
    pub date_obs: &'a str,
    /// What the image is, for a HISTORY card (e.g. `restored CLEAN image`).
    pub what: &'a str,
}

/// Writes `image` to `path` (replacing a file there); on an error nothing is left there.
///
/// # Errors
/// [`ExchangeError::ImageShape`] if the data do not fill a square of the given side, or what
/// cfitsio reports.
pub fn write(path: &Path, image: &SkyImage) -> Result<(), ExchangeError> {
    let n = image.pixels;
    if n < 2 || image.data.len() != n * n {
        return Err(ExchangeError::ImageShape {
            side: n,
            len: image.data.len(),
        });
    }
    let mjd_obs = mjd_of(image.date_obs)?;
    complete_or_absent(path, || {
        remove_existing(path)?;
        let description = ImageDescription {
            data_type: ImageType::Float,
            // C order: STOKES, FREQ, DEC, RA (fitsio reverses to NAXIS1 = RA).
            dimensions: &[1, 1, n, n],
        };
        let file = fitsio::FitsFile::create(path)
            .with_custom_primary(&description)
            .open()
            .map_err(|e| ExchangeError::Fits {
                path: path.to_path_buf(),
                what: "creating the image".into(),
                message: crate::fitsutil::fitsio_text(&e),
            })?;
        let mut w = Writer {
            file,
            path: path.to_path_buf(),
        };
        w.delete_key("EXTNAME")?;
        header(&mut w, image, mjd_obs)?;
        let mut flipped = Vec::with_capacity(n * n);
        for j in 0..n {
            let row = &image.data[j * n..(j + 1) * n];
            flipped.extend(row.iter().rev().map(|&v| v as f32));
        }
        let hdu = w
            .file
            .primary_hdu()
            .map_err(|e| w.fail("the primary HDU", crate::fitsutil::fitsio_text(&e)))?;
        hdu.write_image(&mut w.file, &flipped)
            .map_err(|e| w.fail("the pixels", crate::fitsutil::fitsio_text(&e)))?;
        w.flush()
    })
}

/// The modified Julian date (UTC) of an ISO 8601 UTC date (`YYYY-MM-DD`, 0h) or date and
/// time (`YYYY-MM-DDThh:mm:ss`): `MJD-OBS` beside `DATE-OBS` (without it astropy's WCS
/// reader reports that it derived one: "'datfix' made the change 'Set MJD-OBS ...'").
fn mjd_of(date_obs: &str) -> Result<f64, ExchangeError> {
    let text = if date_obs.contains('T') {
        format!("{date_obs} UTC")
    } else {
        format!("{date_obs}T00:00:00 UTC")
    };
    text.parse::<hifitime::Epoch>()
        .map(|e| e.to_mjd_utc_days())
        .map_err(|_| ExchangeError::DateObs {
            value: date_obs.to_string(),
        })
}

fn header(w: &mut Writer, im: &SkyImage, mjd_obs: f64) -> Result<(), ExchangeError> {
    let n = im.pixels;
    let dx = im.pixel_size_rad.to_degrees();
    w.key_str("BUNIT", im.unit, "")?;
    w.key_str("BTYPE", "Intensity", "")?;
    w.key_str("OBJECT", &fit(im.object, 16), "")?;
    w.key_str("TELESCOP", &fit(im.telescope, 16), "")?;
    w.key_str("DATE-OBS", im.date_obs, "")?;
    w.key_f64("MJD-OBS", mjd_obs, "UTC, DATE-OBS")?;
    w.key_str("ORIGIN", "ARIS-RS simulation", "")?;
    w.key_str("RADESYS", "ICRS", "")?;
    w.key_f64("EQUINOX", 2000.0, "")?;
    let axes: [(&str, f64, f64, f64, &str); 4] = [
        (
            "RA---SIN",
            im.ra_rad.to_degrees(),
            -dx,
            (n / 2) as f64,
            "deg",
        ),
        (
            "DEC--SIN",
            im.dec_rad.to_degrees(),
            dx,
            (n / 2 + 1) as f64,
            "deg",
        ),
        ("FREQ", im.frequency_hz, im.bandwidth_hz, 1.0, "Hz"),
        ("STOKES", 1.0, 1.0, 1.0, ""),
    ];
    for (k, (ctype, crval, cdelt, crpix, cunit)) in axes.iter().enumerate() {
        let k = k + 1;
        w.key_str(&format!("CTYPE{k}"), ctype, "")?;
        w.key_f64(&format!("CRVAL{k}"), *crval, "")?;
        w.key_f64(&format!("CDELT{k}"), *cdelt, "")?;
        w.key_f64(&format!("CRPIX{k}"), *crpix, "")?;
        if !cunit.is_empty() {
            w.key_str(&format!("CUNIT{k}"), cunit, "")?;
        }
    }
    w.key_f64("LONPOLE", 180.0, "")?;
    if let Some(b) = im.beam {
        w.key_f64("BMAJ", b.major_rad.to_degrees(), "deg, restoring beam FWHM")?;
        w.key_f64("BMIN", b.minor_rad.to_degrees(), "deg")?;
        w.key_f64(
            "BPA",
            b.position_angle_rad.to_degrees(),
            "deg, east of north",
        )?;
    }
    w.history(&format!("ARIS-RS: {}", im.what))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrong_shape_is_refused_and_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("exchange-image-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        let path = dir.join("bad.fits");
        let data = vec![0.0; 10];
        let im = SkyImage {
            pixels: 4,
            pixel_size_rad: 1e-9,
            data: &data,
            ra_rad: 1.0,
            dec_rad: 0.5,
            frequency_hz: 8.4e9,
            bandwidth_hz: 2.56e8,
            beam: None,
            unit: "JY/BEAM",
            object: "x",
            telescope: "VLBA",
            date_obs: "2007-01-01",
            what: "test",
        };
        assert!(matches!(
            write(&path, &im),
            Err(ExchangeError::ImageShape { side: 4, len: 10 })
        ));
        assert!(!path.exists());
        let data = vec![0.0; 16];
        let bad_date = SkyImage {
            data: &data,
            date_obs: "1 Jan 2007",
            ..im
        };
        assert!(matches!(
            write(&path, &bad_date),
            Err(ExchangeError::DateObs { .. })
        ));
        assert!(!path.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn mjd_obs_of_a_date_and_of_a_date_and_time() {
        // MJD 54101 is 2007-01-01 (JD 2454101.5, Meeus).
        assert_eq!(mjd_of("2007-01-01").ok(), Some(54_101.0));
        let t = mjd_of("2007-01-01T18:00:00").expect("a date and time");
        assert!((t - 54_101.75).abs() < 1e-9, "{t}");
        assert!(mjd_of("2007-13-01").is_err());
    }
}
