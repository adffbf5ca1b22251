//! Stage 4: multiplicative output uncertainty of `a_b` and `a_w` (paper §IV; TARGETS.md
//! "Definitions" and §2, U1–U4).
//!
//! `r_i(f) = max_j √(max(0, ρ_ij² − s_ij²))` with `ρ_ij = min(4, |H1_ij/G_ij − 1|)` and
//! `s_ij = σ_ij/|G_ij|`, the H1 estimate's own relative standard deviation: the residual with
//! the estimate's variance taken out (`E ρ² = e² + s²` for a model error `e` and an unbiased
//! estimate). It is raised to `s_i(f) = max_j s_ij` where the data cannot resolve more; its
//! running maximum over ±1/12 decade, and a stable minimum-phase weight fitted to that
//! envelope in log magnitude with a 6× penalty on under-bounding (order 12 for a_b, 4 for
//! a_w, as the paper). The variance of the H1 estimate is Bendat and Piersol's (*Random
//! Data*, 4th ed., Wiley, 2010, ch. 9).
//!
//! Taking the variance out is ours too. Without it, where the estimate is noisy the realized
//! residual alone decides: on seed 161 the `i_v → a_b` residual at 0.49 Hz was 1.8 σ
//! (−0.9 dB against σ/|G| = −6.2 dB), and the weight was above 0 dB there (U1). Where the
//! residual is well above σ (most of the band) the correction is below 1 dB.
//!
//! The `s_i` floor is ours (TARGETS.md's prototype uses the residual alone). The paper's a_b
//! uncertainty peaks at the lightly damped 12 Hz zero of `G` (§IV): there `|G|` is small, the
//! output is buried in noise and σ/|G| rises 10–20 dB above its surroundings. The residual
//! shows that peak only when the realized error at the bins nearest the zero happens to be
//! large; on 4 of 14 seeds it was not (seed 61: −22.6 dB at 11.7 Hz, where σ/|G| is
//! −15.9 dB), and the weight lost the peak. A residual below σ, the RMS of the estimate's
//! error, is below what the data resolve. Elsewhere σ/|G| stays 5–20 dB below the residual.
//! A 2σ floor (a 98 % bound for a complex Gaussian error) was tried: it raised the weight at
//! 0.5 Hz by 5–10 dB, μ by 0.1, and cost RMS reduction and saturation on the rig.
//!
//! The weights are used by the μ analysis on the 240-point grid from 0.05 Hz
//! ([`super::mu_grid`]), which reaches below the first FFT bin (0.24 Hz) and falls between the
//! bins at low frequency. Fitted on the bins alone, a 12th-order weight is free to put a
//! lightly damped pole pair between or below them (seed 41: +55 dB at 0.17 Hz, where no
//! bin looks), and D-K then chases that spike. So the fit also sees the μ grid's points:
//! between bins the envelope interpolated linearly in log–log, below the first bin the first
//! bin's value held (no data says the uncertainty is smaller there).

use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::StateSpace;
use robctl_sysid::magfit::{MagFit, MagFitMode, MagFitOptions, fit_magnitude};
use robctl_sysid::uncertainty::{InputCombine, relative_residuals, relative_std, upper_envelope};

use super::identify::Identified;
use crate::error::{Error, Result};

/// Cap of the relative residual (TARGETS.md).
const CAP: f64 = 4.0;
/// Half width of the running maximum [decades].
const HALF_WIDTH: f64 = 1.0 / 12.0;
/// The residual is raised to this many relative standard deviations of the estimate (see
/// the module doc).
const K_SIGMA: f64 = 1.0;
/// Damping floor of the weights' biquads (`MagFitOptions::min_damping`). The running
/// maximum turns the 12 Hz zero's spike into a plateau over 9.7–14.3 Hz with a 10–15 dB step
/// at each end. With the default floor (0.005) the order-12 fit rang at both steps, and its
/// maximum fell on whichever edge hump was higher, by as little as 0.1 dB: U3's location was
/// 10.01 Hz on 7 of 14 seeds and 14.2 or 9.8 Hz on others (band 10–14). With ζ ≥ 0.1 every
/// section's peak is below 14 dB and the weight has one hump: U3 at 10.7–13.2 Hz on all 14.
const MIN_DAMPING: f64 = 0.1;
/// Penalty on under-bounding in the log-magnitude fit.
const PENALTY: f64 = 6.0;
/// Weight orders for a_b and a_w (the paper's).
const ORDERS: [usize; 2] = [12, 4];

/// The `|W| < 1` band and the shape figures of one weight.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightBand {
    /// Lowest FFT bin of the contiguous `|W| < 1` band containing the minimum in 1–10 Hz \[Hz\].
    pub below_0db_lo_hz: f64,
    /// Highest bin of that band \[Hz\].
    pub below_0db_hi_hz: f64,
    /// Max of `|W|` (dB) in 9–15 Hz minus the min in 3–9 Hz (U3).
    pub zero_peak_db: f64,
    /// Where that maximum is \[Hz\].
    pub zero_peak_hz: f64,
    /// `|W(j 2π 0.5)|` in dB (U4).
    pub at_0_5hz_db: f64,
    /// Minimum of `|W|` (dB) over the bins above 70 Hz (U4).
    pub above_70hz_min_db: f64,
}

/// U1–U4 for both weights (`None` where the weight is ≥ 1 over all of 1–10 Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct UncertaintyFigures {
    /// The a_b weight.
    pub a_b: Option<WeightBand>,
    /// The a_w weight.
    pub a_w: Option<WeightBand>,
    /// Fraction of the envelope points each weight under-bounds `[a_b, a_w]`.
    pub frac_under: [f64; 2],
}

/// The weights, the data they were fitted to, and the figures.
#[derive(Debug, Clone)]
pub struct UncertaintyWeights {
    /// Frequencies of the residuals \[Hz\] (the H1 bins).
    pub freqs_hz: Vec<f64>,
    /// Raw residual `min(4, max_j |H1_ij/G_ij − 1|)` per output `[a_b, a_w]` (before the
    /// variance is taken out; see the module doc).
    pub residual: [Vec<f64>; 2],
    /// The estimate's relative standard deviation `max_j σ_ij/|G_ij|` per output.
    pub relative_std: [Vec<f64>; 2],
    /// The ±1/12-decade upper envelope of `max(r_i, relative_std)` (module doc).
    pub envelope: [Vec<f64>; 2],
    /// The fitted weights `[W_Δb, W_Δw]`.
    pub weights: [MagFit; 2],
    /// U1–U4.
    pub figures: UncertaintyFigures,
}

fn mag_db(sys: &StateSpace, f_hz: f64) -> Result<f64> {
    let g = sys.evalfr(Complex64::new(0.0, 2.0 * std::f64::consts::PI * f_hz))?;
    Ok(20.0 * g[(0, 0)].norm().log10())
}

/// The figures of one weight on the FFT grid `k fs/N`, `k ≥ 2` (from 0.49 Hz, the first bin
/// ≥ 0.25 Hz) to Nyquist.
fn band(sys: &StateSpace, fs: f64) -> Result<Option<WeightBand>> {
    let df = fs / super::identify::BLOCK_LEN as f64;
    let grid: Vec<f64> = (2..=super::identify::BLOCK_LEN / 2)
        .map(|k| k as f64 * df)
        .collect();
    let db: Vec<f64> = grid
        .iter()
        .map(|&f| mag_db(sys, f))
        .collect::<Result<_>>()?;
    let g = &grid;
    let in_band = |lo: f64, hi: f64| (0..g.len()).filter(move |&k| g[k] >= lo && g[k] <= hi);
    let Some(kmin) = in_band(1.0, 10.0).min_by(|&a, &b| db[a].total_cmp(&db[b])) else {
        return Ok(None);
    };
    if db[kmin] >= 0.0 {
        return Ok(None);
    }
    let (mut lo, mut hi) = (kmin, kmin);
    while lo > 0 && db[lo - 1] < 0.0 {
        lo -= 1;
    }
    while hi + 1 < grid.len() && db[hi + 1] < 0.0 {
        hi += 1;
    }
    let kpk = in_band(9.0, 15.0).max_by(|&a, &b| db[a].total_cmp(&db[b]));
    let trough = in_band(3.0, 9.0)
        .map(|k| db[k])
        .fold(f64::INFINITY, f64::min);
    let (zero_peak_db, zero_peak_hz) = match kpk {
        Some(k) => (db[k] - trough, grid[k]),
        None => (f64::NAN, f64::NAN),
    };
    Ok(Some(WeightBand {
        below_0db_lo_hz: grid[lo],
        below_0db_hi_hz: grid[hi],
        zero_peak_db,
        zero_peak_hz,
        at_0_5hz_db: mag_db(sys, 0.5)?,
        above_70hz_min_db: in_band(70.0 + 1e-9, f64::INFINITY)
            .map(|k| db[k])
            .fold(f64::INFINITY, f64::min),
    }))
}

/// The fit's points: the bins `w` (values `m`) and the points of `grid` from its start up to
/// the last bin that are not bins, valued by log–log interpolation of `m` (held at `m[0]`
/// below the first bin). `w` increasing and positive; `m` positive.
fn with_grid_points(w: &[f64], m: &[f64], grid: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (Some(&w0), Some(&wl)) = (w.first(), w.last()) else {
        return (w.to_vec(), m.to_vec());
    };
    let mut pts: Vec<(f64, f64)> = w.iter().copied().zip(m.iter().copied()).collect();
    for &g in grid.iter().filter(|&&g| g <= wl) {
        let k = w.partition_point(|&x| x < g);
        if w.get(k) == Some(&g) {
            continue;
        }
        let v = if g < w0 {
            m[0]
        } else {
            let (a, b) = (k - 1, k);
            let t = (g / w[a]).ln() / (w[b] / w[a]).ln();
            (m[a].ln() + t * (m[b].ln() - m[a].ln())).exp()
        };
        pts.push((g, v));
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts.into_iter().unzip()
}

/// Fits the output-uncertainty weights of `a_b` and `a_w` to the H1 estimate and model of
/// `id`, and computes U1–U4.
///
/// # Errors
/// [`Error::Argument`] if the estimate is not 2 × 2; [`Error::Sysid`] from the residual,
/// envelope or magnitude fit; [`Error::Lti`] evaluating a weight.
///
/// # Example
/// ```no_run
/// // no_run: a full identification takes seconds in release.
/// use robctl_quartercar::pipeline::*;
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let rec = identification_experiment(&rig, 60.0, &Seeds::default())?;
/// let unc = output_uncertainty(&identify_model(mimo_h1(&rec)?)?)?;
/// assert!(unc.weights.iter().all(|w| w.sys.is_stable().unwrap_or(false)));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn output_uncertainty(id: &Identified) -> Result<UncertaintyWeights> {
    let est = &id.h1;
    if est.ny() != 2 || est.nu() != 2 {
        return Err(Error::Argument {
            what: "output_uncertainty: FRF".into(),
            why: format!("expected 2 × 2, got {} × {}", est.ny(), est.nu()),
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let w: Vec<f64> = est.freqs_hz.iter().map(|f| two_pi * f).collect();
    let g = id.fit.tf.frf(&w);
    let resid = relative_residuals(&est.h, &g, CAP, InputCombine::Max)?;
    let sd = relative_std(&est.variance, &g, CAP, InputCombine::Max)?;
    // Per input j: the residual with the estimate's variance taken out, E|r_ij|² = e_ij² + s_ij².
    let col = |m: &[DMatrix<Complex64>], j: usize| -> Vec<DMatrix<Complex64>> {
        m.iter().map(|x| x.columns(j, 1).into_owned()).collect()
    };
    let colr = |m: &[DMatrix<f64>], j: usize| -> Vec<DMatrix<f64>> {
        m.iter().map(|x| x.columns(j, 1).into_owned()).collect()
    };
    let mut debiased = vec![vec![0.0f64; w.len()]; 2];
    for j in 0..2 {
        let rj = relative_residuals(&col(&est.h, j), &col(&g, j), CAP, InputCombine::Max)?;
        let sj = relative_std(&colr(&est.variance, j), &col(&g, j), CAP, InputCombine::Max)?;
        for i in 0..2 {
            for k in 0..w.len() {
                let (x, s) = (rj[i][k], sj[i][k]);
                let e = (x * x - s * s).max(0.0).sqrt();
                debiased[i][k] = debiased[i][k].max(e);
            }
        }
    }
    let r: Vec<Vec<f64>> = debiased
        .iter()
        .zip(&sd)
        .map(|(ri, si)| {
            ri.iter()
                .zip(si)
                .map(|(&x, &s)| x.max((K_SIGMA * s).min(CAP)))
                .collect()
        })
        .collect();
    let mut env = Vec::with_capacity(2);
    let mut fits = Vec::with_capacity(2);
    for (i, ri) in r.iter().enumerate() {
        let e = upper_envelope(&w, ri, HALF_WIDTH)?;
        let mut opt = MagFitOptions::new(ORDERS[i]);
        opt.mode = MagFitMode::Penalized { penalty: PENALTY };
        opt.min_damping = MIN_DAMPING;
        // The build-up start alone, as the weights were validated (the vector-fitting start
        // changed them by less than 1e-8 dB on 34 seed triples; it is off so that the design
        // downstream stays exactly the validated one).
        opt.vector_fitting_start = false;
        // The envelope can touch 0 only for a perfect model; floor it far below any weight.
        let m: Vec<f64> = e.iter().map(|&x| x.max(1e-6)).collect();
        let (wf, mf) = with_grid_points(&w, &m, &super::mu_grid());
        fits.push(fit_magnitude(&wf, &mf, &opt)?);
        env.push(e);
    }
    let fs = est.freqs_hz.get(1).map_or(1000.0, |f1| {
        // Bin spacing × block length recovers the sample rate.
        let df = f1 - est.freqs_hz[0];
        df * super::identify::BLOCK_LEN as f64
    });
    let [w_b, w_w]: [MagFit; 2] = fits.try_into().map_err(|_| Error::Argument {
        what: "output_uncertainty".into(),
        why: "expected two weights".into(),
    })?;
    let figures = UncertaintyFigures {
        a_b: band(&w_b.sys, fs)?,
        a_w: band(&w_w.sys, fs)?,
        frac_under: [w_b.frac_under, w_w.frac_under],
    };
    let [e_b, e_w]: [Vec<f64>; 2] = env.try_into().map_err(|_| Error::Argument {
        what: "output_uncertainty".into(),
        why: "expected two envelopes".into(),
    })?;
    let mut rr = resid.into_iter();
    let (r_b, r_w) = (rr.next().unwrap_or_default(), rr.next().unwrap_or_default());
    let mut ss = sd.into_iter();
    let (s_b, s_w) = (ss.next().unwrap_or_default(), ss.next().unwrap_or_default());
    Ok(UncertaintyWeights {
        freqs_hz: est.freqs_hz.clone(),
        residual: [r_b, r_w],
        relative_std: [s_b, s_w],
        envelope: [e_b, e_w],
        weights: [w_b, w_w],
        figures,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_points_are_interpolated_in_log_log_and_held_below() {
        let w = [1.0, 4.0, 16.0];
        let m = [2.0, 8.0, 8.0];
        let (wf, mf) = with_grid_points(&w, &m, &[0.5, 2.0, 4.0, 20.0]);
        // 20 is above the last bin; 4 is a bin; 0.5 is held; 2 is halfway in log from 1 to 4.
        assert_eq!(wf, vec![0.5, 1.0, 2.0, 4.0, 16.0]);
        assert_eq!(mf[0], 2.0);
        assert!((mf[2] - 4.0).abs() < 1e-12);
        assert_eq!((mf[1], mf[3], mf[4]), (2.0, 8.0, 8.0));
    }
}
