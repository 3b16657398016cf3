//! Other catalogues: a CSV file (comma-separated, first line the column names, no quoted
//! commas) read through a column mapping.
//!
//! The mapping names the columns of the name, the J2000 right ascension and declination in
//! degrees, and for each band its frequency and the columns of its visibility points, each at a
//! projected baseline (0 km for a total flux density). As text ([`ColumnMap::parse`]):
//!
//! ```text
//! name=j2000;ra=ra_deg;dec=dec_deg;2.2GHz=S2p2_total_Jy@0km,S2p2_unres_Jy@8000km;8.4GHz=X8p4_total_Jy@0km,X8p4_unres_Jy@8000km
//! ```
//!
//! Flux cells: empty (or `--`) is not measured; a negative number or `<x` is an upper limit
//! (the RFC convention); otherwise Jy. [`ColumnMap::rfc_derived`] is the mapping of the flattened
//! RFC file `rfc_2015a_sx_derived.csv`.

use crate::error::CatalogueError;
use crate::read::{Sink, number};
use crate::source::{BandFluxes, Flux, Source, VisibilityPoint};

/// One band of a [`ColumnMap`].
#[derive(Debug, Clone, PartialEq)]
pub struct CsvBand {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// (projected baseline m, column name) of each visibility point.
    pub columns: Vec<(f64, String)>,
}

/// Which CSV columns hold what.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnMap {
    /// Column of the source name.
    pub name: String,
    /// Column of the right ascension, deg (J2000).
    pub ra_deg: String,
    /// Column of the declination, deg (J2000).
    pub dec_deg: String,
    /// The bands.
    pub bands: Vec<CsvBand>,
}

impl ColumnMap {
    /// The mapping of `rfc_2015a_sx_derived.csv` (the RFC flattened; unresolved flux at
    /// `unresolved_baseline_m`).
    pub fn rfc_derived(unresolved_baseline_m: f64) -> Self {
        let band = |ghz: f64, prefix: &str| CsvBand {
            frequency_hz: ghz * 1e9,
            columns: vec![
                (0.0, format!("{prefix}_total_Jy")),
                (unresolved_baseline_m, format!("{prefix}_unres_Jy")),
            ],
        };
        Self {
            name: "j2000".into(),
            ra_deg: "ra_deg".into(),
            dec_deg: "dec_deg".into(),
            bands: vec![
                band(2.2, "S2p2"),
                band(5.0, "C5p0"),
                band(8.4, "X8p4"),
                band(15.2, "U15"),
                band(22.2, "K22p2"),
            ],
        }
    }

    /// Parse the text form (see the module documentation).
    pub fn parse(spec: &str) -> Result<Self, String> {
        let mut map = ColumnMap {
            name: String::new(),
            ra_deg: String::new(),
            dec_deg: String::new(),
            bands: Vec::new(),
        };
        for part in spec.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("column mapping \"{part}\": expected key=column"))?;
            let (key, value) = (key.trim(), value.trim());
            match key {
                "name" => map.name = value.to_string(),
                "ra" => map.ra_deg = value.to_string(),
                "dec" => map.dec_deg = value.to_string(),
                _ => {
                    let ghz = key
                        .strip_suffix("GHz")
                        .and_then(|g| g.trim().parse::<f64>().ok())
                        .filter(|g| *g > 0.0)
                        .ok_or_else(|| {
                            format!("column mapping \"{part}\": the key must be name, ra, dec or a frequency like 8.4GHz")
                        })?;
                    let mut columns = Vec::new();
                    for c in value.split(',') {
                        let (col, km) = c.split_once('@').ok_or_else(|| {
                            format!(
                                "column mapping \"{c}\": write COLUMN@BASELINEkm, e.g. X_total@0km"
                            )
                        })?;
                        let km = km
                            .trim()
                            .strip_suffix("km")
                            .and_then(|k| k.trim().parse::<f64>().ok())
                            .filter(|k| *k >= 0.0)
                            .ok_or_else(|| {
                                format!("column mapping \"{c}\": the baseline must be like 8000km")
                            })?;
                        columns.push((km * 1e3, col.trim().to_string()));
                    }
                    map.bands.push(CsvBand {
                        frequency_hz: ghz * 1e9,
                        columns,
                    });
                }
            }
        }
        for (what, v) in [
            ("name", &map.name),
            ("ra", &map.ra_deg),
            ("dec", &map.dec_deg),
        ] {
            if v.is_empty() {
                return Err(format!("column mapping: {what}=COLUMN is missing"));
            }
        }
        Ok(map)
    }
}

pub(crate) fn parse(
    text: &str,
    map: &ColumnMap,
    sink: &mut Sink<'_>,
) -> Result<(), CatalogueError> {
    let mut lines = text.lines().enumerate();
    let Some((hk, header)) = lines.find(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'))
    else {
        return Err(sink.fatal(1, "no header line".to_string()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |c: &str| {
        names.iter().position(|n| *n == c).ok_or_else(|| {
            format!(
                "the header has no column \"{c}\" (it has: {})",
                names.join(", ")
            )
        })
    };
    let header_line = hk + 1;
    let idx_name = col(&map.name).map_err(|e| sink.fatal(header_line, e))?;
    let idx_ra = col(&map.ra_deg).map_err(|e| sink.fatal(header_line, e))?;
    let idx_dec = col(&map.dec_deg).map_err(|e| sink.fatal(header_line, e))?;
    let mut band_idx = Vec::new();
    for b in &map.bands {
        let mut cols = Vec::new();
        for (baseline_m, c) in &b.columns {
            cols.push((*baseline_m, col(c).map_err(|e| sink.fatal(header_line, e))?));
        }
        band_idx.push((b.frequency_hz, cols));
    }
    for (k, line) in lines {
        let n = k + 1;
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            sink.bad(
                n,
                format!(
                    "expected {} cells, found {} (truncated line?)",
                    names.len(),
                    cells.len()
                ),
            )?;
            continue;
        }
        match row(&cells, n, idx_name, idx_ra, idx_dec, &band_idx) {
            Ok(s) => sink.sources.push(s),
            Err(e) => sink.bad(n, e)?,
        }
    }
    Ok(())
}

fn row(
    cells: &[&str],
    n: usize,
    idx_name: usize,
    idx_ra: usize,
    idx_dec: usize,
    bands: &[(f64, Vec<(f64, usize)>)],
) -> Result<Source, String> {
    let ra = number(cells[idx_ra], "ra")?;
    let dec = number(cells[idx_dec], "dec")?;
    if !(0.0..360.0).contains(&ra) || !(-90.0..=90.0).contains(&dec) {
        return Err(format!("position ({ra}, {dec}) deg is outside the sky"));
    }
    let mut out = Vec::new();
    for (hz, cols) in bands {
        let mut points = Vec::new();
        for (baseline_m, i) in cols {
            let c = cells[*i];
            if c.is_empty() || c.chars().all(|ch| ch == '-') {
                continue;
            }
            let flux = match c.strip_prefix('<') {
                Some(b) => Flux::UpperLimit(number(b, "flux")?.abs()),
                None => {
                    let v = number(c, "flux")?;
                    if v < 0.0 {
                        Flux::UpperLimit(-v)
                    } else {
                        Flux::Measured(v)
                    }
                }
            };
            points.push(VisibilityPoint {
                baseline_m: *baseline_m,
                flux,
            });
        }
        points.sort_by(|a, b| a.baseline_m.total_cmp(&b.baseline_m));
        if !points.is_empty() {
            out.push(BandFluxes {
                frequency_hz: *hz,
                points,
            });
        }
    }
    Ok(Source {
        name: cells[idx_name].to_string(),
        aliases: Vec::new(),
        ra_rad: ra.to_radians(),
        dec_rad: dec.to_radians(),
        ra_error_mas: None,
        dec_error_mas: None,
        bands: out,
        line: n,
    })
}
