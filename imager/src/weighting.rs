//! Cell-density bookkeeping for uniform and robust weighting (Asaki et al. 2007, section
//! 4.2.1 uses uniform weighting): the summed natural weight in each uv cell of the
//! *image-sized* grid, du = 1 / (pixels * pixel size), Hermitian partners included
//! (AIPS/CASA, UVBOX = 0), and the rules that turn it into imaging weights.

/// Summed weight per uv cell of an n x n weighting grid.
#[derive(Debug, Clone)]
pub(crate) struct CellDensity {
    n: usize,
    du: f64,
    sum: Vec<f64>,
}

impl CellDensity {
    pub(crate) fn new(n: usize, pixel_size_rad: f64) -> Self {
        Self {
            n,
            du: 1.0 / (n as f64 * pixel_size_rad),
            sum: vec![0.0; n * n],
        }
    }

    /// Row-major index of the cell nearest to (u, v).  The caller guarantees that
    /// (u, v) is on the gridding grid, which keeps the index in 2..=n-2.
    #[inline]
    pub(crate) fn cell(&self, u_lambda: f64, v_lambda: f64) -> usize {
        let c = (self.n / 2) as f64;
        // Both coordinates are positive here, so adding 0.5 and truncating rounds.
        let i = (u_lambda / self.du + c + 0.5) as usize;
        let j = (v_lambda / self.du + c + 0.5) as usize;
        j * self.n + i
    }

    /// Adds a natural weight to a cell.
    #[inline]
    pub(crate) fn add(&mut self, cell: usize, weight: f64) {
        self.sum[cell] += weight;
    }

    /// Summed weight of a cell plus that of its Hermitian partner cell.
    #[inline]
    pub(crate) fn total(&self, cell: usize) -> f64 {
        let n = self.n;
        let (j, i) = (cell / n, cell % n);
        let mirror = ((n - j) % n) * n + (n - i) % n;
        self.sum[cell] + self.sum[mirror]
    }
}

/// The weight a record gets from its statistical weight and its cell's summed weight
/// `W_k` ([`CellDensity::total`]), for every scheme that needs the cell sums.
#[derive(Debug, Clone, Copy)]
pub(crate) enum DensityRule {
    /// `omega / W_k`.
    Uniform,
    /// CASA's Briggs: `omega / (1 + W_k f^2)`.
    Briggs { f2: f64 },
    /// AIPS's ROBUST: `omega / (W_k + S)`.
    Aips { s: f64 },
}

impl DensityRule {
    /// The rule of `scheme` for records given as (statistical weight `omega_i`, summed
    /// weight `W_k` of the record's cell, Hermitian partners included).
    ///
    /// CASA's `sum_k W_k^2 / sum_i omega_i` runs over every cell and every sample, the
    /// Hermitian partners included; since `W_k` is the sum of the `omega_i` in cell k,
    /// `sum_k W_k^2 = sum_i omega_i W_k(i)`, and a partner has its record's omega and
    /// W_k, so the ratio is the omega-weighted mean of `W_k(i)` over the records.  AIPS's
    /// `<W_k>` is the plain mean over the records (each partner repeats its record).
    pub(crate) fn new(scheme: crate::Weighting, records: impl Iterator<Item = (f64, f64)>) -> Self {
        use crate::Weighting::*;
        match scheme {
            Natural | Uniform => DensityRule::Uniform,
            Briggs { robust } => {
                let (sum_w, sum_wk) = records.fold((0.0, 0.0), |(a, b), (w, c)| (a + w, b + w * c));
                let f2 = (5.0 * 10f64.powf(-robust)).powi(2) / (sum_wk / sum_w);
                DensityRule::Briggs { f2 }
            }
            AipsRobust { robust } => {
                let (n, sum) = records.fold((0.0, 0.0), |(n, s), (_, c)| (n + 1.0, s + c));
                DensityRule::Aips {
                    s: 10f64.powf(robust) * (sum / n) / 5.0,
                }
            }
        }
    }

    /// The imaging weight of a record of statistical weight `omega` in a cell summing to
    /// `total`.
    #[inline]
    pub(crate) fn weight(&self, omega: f64, total: f64) -> f64 {
        match *self {
            DensityRule::Uniform => omega / total,
            DensityRule::Briggs { f2 } => omega / (1.0 + total * f2),
            DensityRule::Aips { s } => omega / (total + s),
        }
    }
}
