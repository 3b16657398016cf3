//! Sexagesimal numbers as catalogues and configurations write positions: a right ascension in
//! hours ("06h30m00s", "06:30:00") or a declination in degrees ("+59d30m00s", "-00:30:00",
//! "59d30'00\"").
//!
//! [`parse`] reads up to three fields (units, sixtieths, three-thousand-six-hundredths)
//! separated by any of the characters the caller lists, and returns the sign apart from the
//! magnitude ([`Sexagesimal`]): the sign belongs to the whole value, so "-00:30:00" is minus half
//! a degree although its first field is zero. The range of the value (0 to 24 h, +-90 deg) is
//! the caller's to check, with its own message.

/// A sexagesimal number as written: its sign and its magnitude, in units of its first field
/// (hours or degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sexagesimal {
    /// The text began with `-`. Kept apart from the magnitude, so that a negative zero
    /// ("-00:00:00") is still seen as negative (a right ascension may refuse it).
    pub negative: bool,
    /// The magnitude, finite and not negative: `a + b/60 + c/3600` of "a:b:c".
    pub magnitude: f64,
}

impl Sexagesimal {
    /// The signed value, in units of the first field ("-00:30:00" is -0.5).
    pub fn value(self) -> f64 {
        if self.negative {
            -self.magnitude
        } else {
            self.magnitude
        }
    }
}

/// Read a sexagesimal number `a<sep>b<sep>c<sep>`: an optional sign (`+` or `-`), then one to
/// three fields separated (and optionally followed) by any of `separators`, e.g.
/// `['h', 'm', 's', ':']` for "06h30m00s" and "06:30:00". Each field is a finite,
/// non-negative decimal number; the second and third are below 60. A space is a separator
/// only if listed. `None` if the text is not of this form.
pub fn parse(text: &str, separators: &[char]) -> Option<Sexagesimal> {
    let t = text.trim();
    let (negative, body) = match t.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, t.strip_prefix('+').unwrap_or(t)),
    };
    let fields: Vec<&str> = body
        .split(|c| separators.contains(&c))
        .filter(|s| !s.is_empty())
        .collect();
    if fields.is_empty() || fields.len() > 3 {
        return None;
    }
    let mut magnitude = 0.0;
    let mut scale = 1.0;
    for (k, f) in fields.iter().enumerate() {
        let x: f64 = f.trim().parse().ok()?;
        if !x.is_finite() || x < 0.0 || (k > 0 && x >= 60.0) {
            return None;
        }
        magnitude += x / scale;
        scale *= 60.0;
    }
    Some(Sexagesimal {
        negative,
        magnitude,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOURS: &[char] = &['h', 'm', 's', ':'];
    const DEGREES: &[char] = &['d', 'm', 's', ':', '\'', '"'];

    fn value(text: &str, separators: &[char]) -> Option<f64> {
        parse(text, separators).map(Sexagesimal::value)
    }

    #[test]
    fn hours_in_both_forms() {
        assert_eq!(value("06h30m00s", HOURS), Some(6.5));
        assert_eq!(value("06:30:00", HOURS), Some(6.5));
        assert_eq!(value("06h30m", HOURS), Some(6.5));
        assert_eq!(value("12", HOURS), Some(12.0));
        assert_eq!(value("  23:59:60.0", HOURS), None);
        let h = value("12:30:45.5", HOURS).unwrap();
        assert!(
            (h - (12.0 + 30.0 / 60.0 + 45.5 / 3600.0)).abs() < 1e-14,
            "{h}"
        );
    }

    #[test]
    fn degrees_in_every_form() {
        assert_eq!(value("+59d30m00s", DEGREES), Some(59.5));
        assert_eq!(value("+59:30:00", DEGREES), Some(59.5));
        assert_eq!(value("59d30'00\"", DEGREES), Some(59.5));
        assert_eq!(value("-45:30:00", DEGREES), Some(-45.5));
    }

    #[test]
    fn the_sign_belongs_to_the_whole_value() {
        // A zero first field keeps the sign: -00 30 is half a unit below zero.
        assert_eq!(value("-00:30:00", DEGREES), Some(-0.5));
        assert_eq!(value("-00d30m", DEGREES), Some(-0.5));
        assert_eq!(value("-00 30", &[' ', ':']), Some(-0.5));
        assert_eq!(value("+00 30", &[' ', ':']), Some(0.5));
        // A space is a separator only if listed.
        assert_eq!(parse("-00 30", DEGREES), None);
        // A negative zero is reported as negative.
        assert_eq!(
            parse("-00:00:00", HOURS),
            Some(Sexagesimal {
                negative: true,
                magnitude: 0.0
            })
        );
        // One sign, before the first field only.
        assert_eq!(parse("--1:00", HOURS), None);
        assert_eq!(parse("1:-30", HOURS), None);
    }

    #[test]
    fn malformed_and_non_finite_fields_are_refused() {
        for text in [
            "",
            "-",
            "abc",
            "1:2:3:4",
            "12h61m",
            "12:00:60",
            "inf",
            "NaN",
            "12:inf",
            "1e999",
            "12:NaN:00",
        ] {
            assert_eq!(parse(text, HOURS), None, "{text:?}");
        }
    }
}
