//! Stages 2–3: the MIMO H1 estimate and the parametric 2 × 2 model (paper §III-B/C;
//! TARGETS.md I1–I9).
//!
//! References: J. S. Bendat and A. G. Piersol, *Random Data*, 4th ed., Wiley, 2010, ch. 9
//! (H1 and its variance); R. Pintelon and J. Schoukens, *System Identification: A Frequency
//! Domain Approach*, IEEE Press, 2001 (the weighted nonlinear least-squares fit, the paper's
//! reference \[10\]).

use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_sysid::fit::{Delay, FitOptions, FitResult, Root, fit_frf};
use robctl_sysid::frf::{FrfEstimate, FrfSettings, h1};

use crate::error::{Error, Result};
use crate::rig::RigRecord;

/// H1 block length (the paper's 4096 samples, 0.244 Hz resolution at 1 kHz).
pub const BLOCK_LEN: usize = 4096;

/// The FRF is estimated from the first bin (0.244 Hz) to 250 Hz: the `i_v` band-pass ends at
/// 100 Hz and the road at 50 Hz, so above 250 Hz neither input has power worth dividing by,
/// while the uncertainty weights need the residual well above 70 Hz (TARGETS.md U4).
const FRF_BAND_HZ: (f64, f64) = (0.2, 250.0);

/// The fit band. Lower edge 0.5 Hz: below it the road's 0.2 Hz high-pass corner leaves little
/// power and there are only two bins, each smeared by the Hann window across the 0.24 Hz
/// spacing. Upper edge 60 Hz: the highest mode (the bushing, ≈ 32 Hz) has its skirt and the
/// delay its phase slope inside, while above ≈ 60 Hz a_b is at the sensor-noise floor
/// (TARGETS.md "Definitions") and the road input is filtered away (50 Hz low-pass).
const FIT_BAND_HZ: (f64, f64) = (0.5, 60.0);

/// The band of the median relative error I8/I9 (TARGETS.md).
const ERR_BAND_HZ: (f64, f64) = (0.5, 50.0);

/// A resonance (pole pair) or a lightly damped zero pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeFigure {
    /// Natural frequency \[Hz\].
    pub f_hz: f64,
    /// Damping ratio.
    pub zeta: f64,
}

/// The identification figures of TARGETS.md §1 (I1–I9); a mode the fit did not produce in its
/// frequency window is `None` (and left out of the report).
#[derive(Debug, Clone, PartialEq)]
pub struct IdentFigures {
    /// I1: H1 blocks.
    pub h1_blocks: usize,
    /// I2: the delay of the `i_v` column \[ms\].
    pub delay_ms: f64,
    /// I3: body mode (pole pair in 0.8–4 Hz).
    pub body_mode: Option<ModeFigure>,
    /// I4: wheel-hop mode (pole pair in 8–20 Hz).
    pub wheel_hop_mode: Option<ModeFigure>,
    /// I5: bushing mode (pole pair in 20–60 Hz).
    pub bushing_mode: Option<ModeFigure>,
    /// I6: the most lightly damped zero pair of `i_v → a_b` in 5–25 Hz.
    pub iv_ab_zero: Option<ModeFigure>,
    /// I8/I9: median `|G/H1 − 1|` over 0.5–50 Hz, `[output][input]` = `[a_b, a_w] × [x_a, i_v]`.
    pub median_rel_err: [[f64; 2]; 2],
}

/// Stages 2–3 together: the H1 estimate, the fit and its figures.
#[derive(Debug, Clone)]
pub struct Identified {
    /// The H1 estimate (2 outputs × 2 inputs) on 0.24–250 Hz.
    pub h1: FrfEstimate,
    /// The fitted model (state space with the Padé section, rational form, fit report).
    pub fit: FitResult,
    /// I1–I9.
    pub figures: IdentFigures,
}

/// MIMO H1 of `[x_a measured, i_v applied] → [a_b, a_w]`: Hann blocks of 4096, 50 % overlap,
/// mean removed, bins 0.24–250 Hz, with coherence and variance.
///
/// # Errors
/// [`Error::Sysid`] from [`h1`] (too short a record, an input without power in a bin).
///
/// # Example
/// ```
/// use robctl_quartercar::pipeline::{identification_experiment, mimo_h1, Seeds};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let rec = identification_experiment(&rig, 12.288, &Seeds::default())?;
/// let est = mimo_h1(&rec)?;
/// // 12288 samples = 5 blocks of 4096 at 50 % overlap.
/// assert_eq!((est.blocks, est.ny(), est.nu()), (5, 2, 2));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn mimo_h1(rec: &RigRecord) -> Result<FrfEstimate> {
    let mut settings = FrfSettings::new(rec.fs, BLOCK_LEN);
    settings.band_hz = Some(FRF_BAND_HZ);
    let inputs = [&rec.x_a_measured[..], &rec.i_v[..]];
    let outputs = [&rec.a_b[..], &rec.a_w[..]];
    Ok(h1(&inputs, &outputs, &settings)?)
}

/// The fit weight of entry `(i, j)` at one bin: `1/|H|`, so the fit minimizes the relative
/// error `|H − G|/|H|` with every bin counted alike (the relative least squares of
/// Pintelon & Schoukens, *System Identification*, 2nd ed., §7.2, with unit noise weighting).
///
/// The maximum-likelihood weight `1/σ`, here `∝ √(γ²/(1 − γ²))/|H|` with `γ²` the multiple
/// coherence (Bendat & Piersol, eq. 9.90), was used before. It is optimal when the random
/// error of the estimate dominates; on this rig the order-6 linear model's structural error
/// (the damper is nonlinear) dominates wherever the coherence is high, and those bins then
/// decided the fit, weighted up to 30× over the rest. Over 24 seed triples the body mode came
/// out at 1.625–1.700 Hz (TARGETS.md I3: 1.5–1.7; linearised rig 1.57 Hz, prototype
/// 1.543–1.635), and 4 triples missed a figure downstream. With `1/|H|` it is at
/// 1.573–1.631 Hz and 23 of the 24 meet every figure (the miss is I12, a rig property; issue
/// #8 notes).
fn weight(h: Complex64) -> f64 {
    let mag = h.norm();
    if mag > 0.0 && mag.is_finite() {
        1.0 / mag
    } else {
        0.0
    }
}

/// The upper-half-plane root of `roots` in `[lo, hi]` Hz with the smallest damping.
fn pick(roots: &[Root], lo: f64, hi: f64) -> Option<ModeFigure> {
    roots
        .iter()
        .filter(|r| r.s.im > 0.0 && r.f_hz >= lo && r.f_hz <= hi)
        .min_by(|a, b| a.zeta.total_cmp(&b.zeta))
        .map(|r| ModeFigure {
            f_hz: r.f_hz,
            zeta: r.zeta,
        })
}

/// Fits the paper's model to the H1 estimate: one 6th-order denominator for the 2 × 2
/// matrix, a double zero at `s = 0` in every entry (accelerations from a displacement and from
/// a force, I7), a delay on the `i_v` column estimated from the phase slope and realized as a
/// first-order Padé. Then the figures I1–I9.
///
/// # Errors
/// [`Error::Argument`] if the estimate is not 2 × 2 or has no bins in the fit band;
/// [`Error::Sysid`] from [`fit_frf`].
///
/// # Example
/// ```no_run
/// // no_run: needs a record long enough for a good fit (seconds in release).
/// use robctl_quartercar::pipeline::{identification_experiment, identify_model, mimo_h1, Seeds};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let rec = identification_experiment(&rig, 60.0, &Seeds::default())?;
/// let id = identify_model(mimo_h1(&rec)?)?;
/// assert_eq!(id.fit.model.nx(), 13); // 6 + 6 + 1 Padé state
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn identify_model(est: FrfEstimate) -> Result<Identified> {
    if est.ny() != 2 || est.nu() != 2 {
        return Err(Error::Argument {
            what: "identify_model: FRF".into(),
            why: format!(
                "expected 2 outputs × 2 inputs, got {} × {}",
                est.ny(),
                est.nu()
            ),
        });
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let idx: Vec<usize> = (0..est.freqs_hz.len())
        .filter(|&k| est.freqs_hz[k] >= FIT_BAND_HZ.0 && est.freqs_hz[k] <= FIT_BAND_HZ.1)
        .collect();
    if idx.len() < 20 {
        return Err(Error::Argument {
            what: "identify_model: FRF".into(),
            why: format!("only {} bins in the fit band {FIT_BAND_HZ:?} Hz", idx.len()),
        });
    }
    let w: Vec<f64> = idx.iter().map(|&k| two_pi * est.freqs_hz[k]).collect();
    let h: Vec<DMatrix<Complex64>> = idx.iter().map(|&k| est.h[k].clone()).collect();
    let wt: Vec<DMatrix<f64>> = idx
        .iter()
        .map(|&k| DMatrix::from_fn(2, 2, |i, j| weight(est.h[k][(i, j)])))
        .collect();

    let mut opt = FitOptions::new(6);
    opt.zeros_at_origin = 2;
    opt.delays = vec![Delay::None, Delay::Estimate];
    opt.pade_order = 1;
    let fit = fit_frf(&w, &h, Some(&wt), &opt)?;

    // I8/I9 on the H1 bins of 0.5–50 Hz, with the model as realized (Padé included).
    let ek: Vec<usize> = (0..est.freqs_hz.len())
        .filter(|&k| est.freqs_hz[k] >= ERR_BAND_HZ.0 && est.freqs_hz[k] <= ERR_BAND_HZ.1)
        .collect();
    let we: Vec<f64> = ek.iter().map(|&k| two_pi * est.freqs_hz[k]).collect();
    let g = fit.tf.frf(&we);
    let mut median_rel_err = [[f64::NAN; 2]; 2];
    for (i, row) in median_rel_err.iter_mut().enumerate() {
        for (j, m) in row.iter_mut().enumerate() {
            let e: Vec<f64> = ek
                .iter()
                .zip(&g)
                .map(|(&k, gk)| (gk[(i, j)] / est.h[k][(i, j)] - 1.0).norm())
                .collect();
            *m = median(e);
        }
    }

    let poles = fit.report.poles.first().map(|p| &p[..]).unwrap_or(&[]);
    // Windows from the physics of RIG.md §10 (linearised: 1.57, 13.9, 32.2 Hz; zero 11.8 Hz),
    // each wide enough for the spread of any sensible rig, and disjoint.
    let figures = IdentFigures {
        h1_blocks: est.blocks,
        delay_ms: 1e3 * fit.report.delays.get(1).copied().unwrap_or(0.0),
        body_mode: pick(poles, 0.8, 4.0),
        wheel_hop_mode: pick(poles, 8.0, 20.0),
        bushing_mode: pick(poles, 20.0, 60.0),
        iv_ab_zero: fit
            .report
            .zeros
            .first()
            .and_then(|r| r.get(1))
            .and_then(|z| pick(z, 5.0, 25.0)),
        median_rel_err,
    };
    Ok(Identified {
        h1: est,
        fit,
        figures,
    })
}

/// Median of the finite values (NaN when there are none).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len();
    if m % 2 == 1 {
        v[m / 2]
    } else {
        0.5 * (v[m / 2 - 1] + v[m / 2])
    }
}
