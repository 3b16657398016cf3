//! The NRAO VLBA calibrator list (`vlbaCalib_allfreq_full.txt`): `#` comment lines, then one
//! source a line with 20 whitespace-separated fields:
//!
//! ```text
//! J2000 B1950 ICRF3 Other RA DEC RAE DECE  S:Sh Lg  C:Sh Lg  X:Sh Lg  U:Sh Lg  K:Sh Lg  Ka Ref
//! J0000-3221  2357-326  J000020.3-322101  --------  00h00m20.39997606s -32d21'01.2337415"  0.12  0.26    0.569  0.428     --     --      0.260  0.138     --     --       --     --    N  ICRF3SX
//! ```
//!
//! Per the header: RA/Dec J2000, errors in mas; Sh is the correlated flux density on a 400-km
//! baseline and Lg on a 5000-km baseline (Jy); `--` is not measured and `<x` an upper limit;
//! bands S = 2.2, C = 4.8, X = 8.6, U = 15, K = 23 GHz. A name of dashes is no name.

use crate::error::CatalogueError;
use crate::read::{ReadOptions, Sink, dec_deg_to_rad, number, ra_hours_to_rad};
use crate::source::{BandFluxes, Flux, Source, VisibilityPoint};

/// The list's bands, in column order: (letter, frequency Hz).
pub(crate) const BANDS: [(&str, f64); 5] = [
    ("S", 2.2e9),
    ("C", 4.8e9),
    ("X", 8.6e9),
    ("U", 15e9),
    ("K", 23e9),
];

const FIELDS: usize = 20;

pub(crate) fn parse(
    text: &str,
    options: &ReadOptions,
    sink: &mut Sink<'_>,
) -> Result<(), CatalogueError> {
    for (k, line) in text.lines().enumerate() {
        let n = k + 1;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        match source_from(t, n, options) {
            Ok(s) => sink.sources.push(s),
            Err(message) => sink.bad(n, message)?,
        }
    }
    Ok(())
}

fn flux(text: &str, what: &str) -> Result<Option<Flux>, String> {
    if text.chars().all(|c| c == '-') {
        return Ok(None);
    }
    let (limit, body) = match text.strip_prefix('<') {
        Some(b) => (true, b),
        None => (false, text),
    };
    let v = number(body, what)?;
    if v < 0.0 {
        return Err(format!("{what} \"{text}\" is negative"));
    }
    Ok(Some(if limit {
        Flux::UpperLimit(v)
    } else {
        Flux::Measured(v)
    }))
}

fn source_from(line: &str, n: usize, options: &ReadOptions) -> Result<Source, String> {
    let f: Vec<&str> = line.split_whitespace().collect();
    if f.len() != FIELDS {
        return Err(format!(
            "expected {FIELDS} fields (4 names, RA, Dec, 2 errors, Sh and Lg for S C X U K, Ka, Ref), found {} (truncated line?)",
            f.len()
        ));
    }
    let names: Vec<String> = f[..4]
        .iter()
        .filter(|s| !s.chars().all(|c| c == '-'))
        .map(|s| s.to_string())
        .collect();
    let Some(name) = names.first().cloned() else {
        return Err("the source has no name".to_string());
    };
    let ra_rad = ra_hours_to_rad(f[4], &['h', 'm', 's', ':'])?;
    let dec_rad = dec_deg_to_rad(f[5], &['d', '\'', '"', ':'])?;
    let ra_error_mas = Some(number(f[6], "RA error")?);
    let dec_error_mas = Some(number(f[7], "Dec error")?);
    let mut bands = Vec::new();
    for (k, (letter, hz)) in BANDS.iter().enumerate() {
        let sh = flux(f[8 + 2 * k], &format!("{letter} Sh"))?;
        let lg = flux(f[9 + 2 * k], &format!("{letter} Lg"))?;
        let points: Vec<VisibilityPoint> = [
            (options.vlba_short_baseline_m, sh),
            (options.vlba_long_baseline_m, lg),
        ]
        .into_iter()
        .filter_map(|(baseline_m, fl)| fl.map(|flux| VisibilityPoint { baseline_m, flux }))
        .collect();
        if !points.is_empty() {
            bands.push(BandFluxes {
                frequency_hz: *hz,
                points,
            });
        }
    }
    Ok(Source {
        name,
        aliases: names[1..].to_vec(),
        ra_rad,
        dec_rad,
        ra_error_mas,
        dec_error_mas,
        bands,
        line: n,
    })
}
