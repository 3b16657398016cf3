//! Physical quantities written with their units in the configuration ("15 h", "2 deg",
//! "43 GHz"), converted to SI. A quantity in the wrong dimension ("10 m" for a speed) is an
//! error that names the accepted units.

use std::fmt;

/// The dimension a configuration key expects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dimension {
    /// Seconds.
    Time,
    /// Radians.
    Angle,
    /// Hertz.
    Frequency,
    /// Metres.
    Length,
    /// Metres per second.
    Speed,
    /// Jansky.
    FluxDensity,
    /// Radians per second (slew rates).
    AngularRate,
}

impl Dimension {
    /// Accepted units and their SI factors.
    fn units(self) -> &'static [(&'static str, f64)] {
        const DEG: f64 = std::f64::consts::PI / 180.0;
        match self {
            Dimension::Time => &[
                ("s", 1.0),
                ("min", 60.0),
                ("h", 3600.0),
                ("d", 86400.0),
                ("ms", 1e-3),
            ],
            Dimension::Angle => &[
                ("deg", DEG),
                ("rad", 1.0),
                ("arcmin", DEG / 60.0),
                ("arcsec", DEG / 3600.0),
                ("mas", DEG / 3.6e6),
                ("uas", DEG / 3.6e9),
            ],
            Dimension::Frequency => &[("Hz", 1.0), ("kHz", 1e3), ("MHz", 1e6), ("GHz", 1e9)],
            Dimension::Length => &[("m", 1.0), ("km", 1e3), ("cm", 1e-2), ("mm", 1e-3)],
            Dimension::Speed => &[("m/s", 1.0), ("km/s", 1e3)],
            Dimension::FluxDensity => &[("Jy", 1.0), ("mJy", 1e-3), ("uJy", 1e-6)],
            Dimension::AngularRate => &[
                ("deg/s", DEG),
                ("deg/min", DEG / 60.0),
                ("rad/s", 1.0),
                ("arcmin/s", DEG / 60.0),
            ],
        }
    }

    fn name(self) -> &'static str {
        match self {
            Dimension::Time => "a time",
            Dimension::Angle => "an angle",
            Dimension::Frequency => "a frequency",
            Dimension::Length => "a length",
            Dimension::Speed => "a speed",
            Dimension::FluxDensity => "a flux density",
            Dimension::AngularRate => "an angular rate",
        }
    }
}

/// Why a quantity string was not understood.
#[derive(Debug, Clone, PartialEq)]
pub struct QuantityError {
    text: String,
    dimension: Dimension,
    reason: &'static str,
}

impl fmt::Display for QuantityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let units: Vec<&str> = self.dimension.units().iter().map(|(u, _)| *u).collect();
        write!(
            f,
            "\"{}\" is not {} ({}); write a number and one of: {}",
            shown(&self.text),
            self.dimension.name(),
            self.reason,
            units.join(", ")
        )
    }
}

/// Longest value echoed in full in a message, characters.
pub const SHOWN_CHARS: usize = 60;

/// A value as echoed in a message: in full up to [`SHOWN_CHARS`] characters, else its
/// first [`SHOWN_CHARS`] characters and its length ("xxxx… (52428800 bytes)"), so that a
/// huge value never floods the terminal.
pub fn shown(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(SHOWN_CHARS) {
        None => std::borrow::Cow::Borrowed(text),
        Some((end, _)) => format!("{}… ({} bytes)", &text[..end], text.len()).into(),
    }
}

/// Parse `"<number> <unit>"` (the space is optional) into SI units.
pub fn parse(text: &str, dimension: Dimension) -> Result<f64, QuantityError> {
    let err = |reason| QuantityError {
        text: text.to_string(),
        dimension,
        reason,
    };
    let t = text.trim();
    let bytes: Vec<char> = t.chars().collect();
    let split = (0..bytes.len()).find(|&i| {
        let c = bytes[i];
        let exponent = (c == 'e' || c == 'E')
            && i > 0
            && bytes
                .get(i + 1)
                .is_some_and(|n| n.is_ascii_digit() || *n == '-' || *n == '+');
        (c.is_alphabetic() || c == '/') && !exponent
    });
    let split = split.map(|i| t.char_indices().nth(i).map_or(t.len(), |(b, _)| b));
    let (number, unit) = match split {
        Some(i) => (t[..i].trim(), t[i..].trim()),
        None => return Err(err("no unit")),
    };
    let value: f64 = number
        .parse()
        .map_err(|_| err("the number is not readable"))?;
    if !value.is_finite() {
        return Err(err("the number is not finite"));
    }
    match dimension.units().iter().find(|(u, _)| *u == unit) {
        Some((_, factor)) => Ok(value * factor),
        None => Err(err("unknown or wrong unit")),
    }
}

/// Separators of a right ascension in hours: "06h00m00s", "06:00:00".
const HOURS: &[char] = &['h', 'm', 's', ':'];

/// Separators of a declination in degrees: "+59d00m00s", "+59:00:00", "59d00'00\"".
const DEGREES: &[char] = &['d', 'm', 's', ':', '\'', '"'];

/// Parse a sexagesimal right ascension "06h00m00s" or "06:00:00" into radians (read by
/// [`catalogues::sexagesimal::parse`]; 0 h to 24 h, no sign).
pub fn parse_ra(text: &str) -> Result<f64, String> {
    let ra = catalogues::sexagesimal::parse(text, HOURS).ok_or_else(|| {
        format!(
            "\"{}\" is not a right ascension like \"06h00m00s\" or \"06:00:00\"",
            shown(text)
        )
    })?;
    if ra.negative || !(0.0..24.0).contains(&ra.magnitude) {
        return Err(format!(
            "\"{}\": right ascension must be 0h to 24h",
            shown(text)
        ));
    }
    Ok(ra.magnitude * std::f64::consts::PI / 12.0)
}

/// Parse a sexagesimal declination "+59d00m00s" or "+59:00:00" into radians (read by
/// [`catalogues::sexagesimal::parse`]; within +-90 deg).
pub fn parse_dec(text: &str) -> Result<f64, String> {
    let deg = catalogues::sexagesimal::parse(text, DEGREES)
        .ok_or_else(|| {
            format!(
                "\"{}\" is not a declination like \"+59d00m00s\" or \"+59:00:00\"",
                shown(text)
            )
        })?
        .value();
    if !(-90.0..=90.0).contains(&deg) {
        return Err(format!(
            "\"{}\": declination must be within +-90 deg",
            shown(text)
        ));
    }
    Ok(deg.to_radians())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_to_si() {
        assert_eq!(parse("15 h", Dimension::Time).unwrap(), 54000.0);
        assert_eq!(parse("43 GHz", Dimension::Frequency).unwrap(), 43e9);
        assert!(
            (parse("3.8 uas", Dimension::Angle).unwrap()
                - 3.8e-6 / 3600.0 * std::f64::consts::PI / 180.0)
                .abs()
                < 1e-20
        );
        assert_eq!(parse("10m/s", Dimension::Speed).unwrap(), 10.0);
        assert!(
            (parse("30 deg/min", Dimension::AngularRate).unwrap() - 0.5f64.to_radians()).abs()
                < 1e-15
        );
        assert_eq!(parse("1.5e-2 Jy", Dimension::FluxDensity).unwrap(), 0.015);
        assert_eq!(
            parse("-90 deg", Dimension::Angle).unwrap(),
            -std::f64::consts::FRAC_PI_2
        );
    }

    #[test]
    fn wrong_units_are_named() {
        let e = parse("10 m", Dimension::Speed).unwrap_err().to_string();
        assert!(e.contains("not a speed") && e.contains("m/s"), "{e}");
        assert!(
            parse("60", Dimension::Time)
                .unwrap_err()
                .to_string()
                .contains("no unit")
        );
        assert!(parse("abc s", Dimension::Time).is_err());
    }

    #[test]
    fn sexagesimal_positions() {
        assert!((parse_ra("06h00m00s").unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((parse_ra("06:30:00").unwrap() - 6.5 * std::f64::consts::PI / 12.0).abs() < 1e-15);
        assert!((parse_dec("+59d30m00s").unwrap() - 59.5f64.to_radians()).abs() < 1e-15);
        assert!((parse_dec("-00:30:00").unwrap() + 0.5f64.to_radians()).abs() < 1e-15);
        assert!(parse_ra("25h").is_err());
        assert!(parse_dec("+91d").is_err());
        // A right ascension has no sign, not even on zero; a declination's sign is the whole
        // value's.
        for ra in ["-00h30m", "-0h"] {
            assert!(
                parse_ra(ra).unwrap_err().contains("must be 0h to 24h"),
                "{ra}"
            );
        }
        assert!((parse_dec("-00d30m").unwrap() + 0.5f64.to_radians()).abs() < 1e-15);
        // A field that is not a finite number is not a position at all.
        assert!(
            parse_ra("inf")
                .unwrap_err()
                .contains("is not a right ascension")
        );
        assert!(
            parse_dec("12:NaN")
                .unwrap_err()
                .contains("is not a declination")
        );
    }
}
