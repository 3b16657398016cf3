//! Directions on the sky: angular separation and a declination-sorted index for cone searches.

/// Great-circle angle between two directions (rad), by the Vincenty formula (accurate at all
/// separations).
pub fn angular_separation_rad(ra1: f64, dec1: f64, ra2: f64, dec2: f64) -> f64 {
    let dra = ra2 - ra1;
    let (s1, c1) = dec1.sin_cos();
    let (s2, c2) = dec2.sin_cos();
    let (sd, cd) = dra.sin_cos();
    let num = (c2 * sd).hypot(c1 * s2 - s1 * c2 * cd);
    let den = s1 * s2 + c1 * c2 * cd;
    num.atan2(den)
}

/// Position angle (rad, north through east) of direction 2 seen from direction 1.
pub fn position_angle_rad(ra1: f64, dec1: f64, ra2: f64, dec2: f64) -> f64 {
    let dra = ra2 - ra1;
    let y = dra.sin() * dec2.cos();
    let x = dec1.cos() * dec2.sin() - dec1.sin() * dec2.cos() * dra.cos();
    y.atan2(x).rem_euclid(std::f64::consts::TAU)
}

fn unit(ra: f64, dec: f64) -> [f64; 3] {
    let (sd, cd) = dec.sin_cos();
    let (sr, cr) = ra.sin_cos();
    [cd * cr, cd * sr, sd]
}

/// Points on the sky sorted by declination, for "which points lie within r of this
/// direction": a binary search bounds the declination strip `dec +- r`, and only the points in
/// it are tested (by the dot product of unit vectors).
#[derive(Debug, Clone)]
pub struct SkyIndex {
    /// (dec, unit vector, caller's index), by increasing dec.
    entries: Vec<(f64, [f64; 3], usize)>,
}

impl SkyIndex {
    /// Index `(ra, dec)` points (rad); results refer to positions in `points`.
    pub fn new(points: &[(f64, f64)]) -> Self {
        let mut entries: Vec<(f64, [f64; 3], usize)> = points
            .iter()
            .enumerate()
            .map(|(i, &(ra, dec))| (dec, unit(ra, dec), i))
            .collect();
        entries.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { entries }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn strip(&self, dec: f64, radius: f64) -> &[(f64, [f64; 3], usize)] {
        let lo = self.entries.partition_point(|e| e.0 < dec - radius);
        let hi = self.entries.partition_point(|e| e.0 <= dec + radius);
        &self.entries[lo..hi.max(lo)]
    }

    /// The points within `radius_rad` of `(ra, dec)` (inclusive), as (index, separation rad), in
    /// no particular order.
    pub fn within(&self, ra: f64, dec: f64, radius_rad: f64) -> Vec<(usize, f64)> {
        let u = unit(ra, dec);
        let cos_r = radius_rad.cos();
        self.strip(dec, radius_rad)
            .iter()
            .filter_map(|(_, v, i)| {
                let dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
                // A margin for rounding; the exact separation decides.
                (dot >= cos_r - 1e-12).then(|| {
                    let s = (u[1] * v[2] - u[2] * v[1])
                        .hypot(u[2] * v[0] - u[0] * v[2])
                        .hypot(u[0] * v[1] - u[1] * v[0])
                        .atan2(dot);
                    (*i, s)
                })
            })
            .filter(|&(_, s)| s <= radius_rad)
            .collect()
    }

    /// Whether any point lies within `radius_rad` of `(ra, dec)` (the Monte Carlo's test).
    pub fn any_within(&self, ra: f64, dec: f64, radius_rad: f64) -> bool {
        let u = unit(ra, dec);
        let cos_r = radius_rad.cos();
        self.strip(dec, radius_rad)
            .iter()
            .any(|(_, v, _)| u[0] * v[0] + u[1] * v[1] + u[2] * v[2] >= cos_r)
    }
}
