//! Stage 8: the closed-loop validation on the nonlinear rig (the paper's §V, Fig. 11;
//! TARGETS.md §4, V1–V13).
//!
//! The discrete (Tustin, 1 kHz) reduced controller runs on the rig on the same road and noise
//! seeds as the passive and open-loop runs of stage 5, with `i_ext = 0`. The figures compare
//! H1 estimates road → a_b bin by bin (TARGETS.md "Definitions"): attenuation over a band is
//! the mean and the minimum of `−20 log10 |H_CL/H_ref|` over its FFT bins, amplification the
//! maximum of `20 log10 |H_CL/H_ref|`. The linear prediction (V12, V13) closes the loop on the
//! identified model with the continuous reduced controller:
//! `a_b = [(I − G_iv K)⁻¹ G_xa]_b x_a`, evaluated on the same bins.

use nalgebra::DMatrix;
use robctl_lti::{Complex64, StateSpace};
use robctl_sysid::frf::FrfEstimate;

use super::experiment::samples;
use super::validate::{PassiveValidation, rms, road_to_ab};
use crate::error::{Error, Result};
use crate::rig::{Mode, Noise, Rig, RigRecord, road_signal};

/// The largest |i_v| counted as not saturated (TARGETS.md V11: |i_v| ≥ 0.999 is saturated).
pub const SATURATION_LEVEL: f64 = 0.999;

/// Band statistics of `20 log10 |H/H_ref|` over the FFT bins of a band \[dB\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandDb {
    /// Mean over the bins.
    pub mean: f64,
    /// Minimum over the bins.
    pub min: f64,
    /// Maximum over the bins.
    pub max: f64,
    /// Number of bins.
    pub bins: usize,
}

/// One comparison of the closed loop against a reference (open loop or passive).
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Attenuation (`−20 log10 |H_CL/H_ref|`) over 1–5 Hz.
    pub atten_1_5hz: BandDb,
    /// Attenuation at the body mode, 1.2–2.0 Hz.
    pub atten_body: BandDb,
    /// Gain (`+20 log10 |H_CL/H_ref|`) over 20–50 Hz.
    pub gain_20_50hz: BandDb,
    /// Gain over 50–100 Hz (a_b approaches the noise floor there; TARGETS.md "Definitions").
    pub gain_50_100hz: BandDb,

    /// The first bin above 2 Hz where the closed loop is worse than the reference \[Hz\]
    /// (`None` if it never is up to 100 Hz).
    pub first_worse_above_2hz_hz: Option<f64>,
}

/// The closed-loop validation figures and FRFs (V1–V13).
#[derive(Debug, Clone)]
pub struct ClosedLoopValidation {
    /// H1 road (measured x_a) → a_b with the controller on the rig.
    pub h_closed_loop: FrfEstimate,
    /// The linear prediction road → a_b (identified G, reduced continuous K) on the same bins.
    pub h_linear_closed_loop: Vec<Complex64>,
    /// The identified model's open loop road → a_b on the same bins.
    pub h_linear_open_loop: Vec<Complex64>,
    /// V1–V4 (the rig, against the open-loop active damper).
    pub vs_open_loop: Comparison,
    /// V5–V8 (the rig, against the passive damper c = 1000 N s/m).
    pub vs_passive: Comparison,
    /// RMS of the measured a_b in closed loop \[m/s²\].
    pub rms_closed_loop: f64,
    /// V9: `1 − RMS_CL / RMS_open_loop`.
    pub rms_reduction_vs_open_loop: f64,
    /// V10: `1 − RMS_CL / RMS_passive`.
    pub rms_reduction_vs_passive: f64,
    /// V11: fraction of the samples with `|i_v| ≥ 0.999`.
    pub saturation_fraction: f64,
    /// The linear prediction's attenuation vs the linear open loop, 1–5 Hz mean \[dB\].
    pub linear_atten_1_5hz_mean_db: f64,
    /// V12: linear minus rig, 1–5 Hz mean attenuation \[dB\].
    pub linear_minus_nonlinear_1_5hz_db: f64,
    /// V13: the linear prediction's amplification vs the linear open loop, max over 20–100 Hz.
    pub linear_amp_20_100hz_db: f64,
    /// Whether the linear closed loop (identified G, reduced K) is stable.
    pub linear_closed_loop_stable: bool,
    /// The closed-loop record of the rig (all signals, 1 kHz).
    pub record: RigRecord,
}

/// `20 log10 |h_k / h_ref,k|` on the common bins, with their frequencies.
pub(super) fn ratio_db(h: &FrfEstimate, h_ref: &FrfEstimate) -> Vec<(f64, f64)> {
    h.freqs_hz
        .iter()
        .zip(h_ref.freqs_hz.iter())
        .enumerate()
        .filter(|(_, (f, fr))| f == fr)
        .map(|(k, (f, _))| {
            (
                *f,
                20.0 * (h.h[k][(0, 0)].norm() / h_ref.h[k][(0, 0)].norm()).log10(),
            )
        })
        .collect()
}

/// Mean, min and max of the values whose frequency is in `[lo, hi]`.
pub(super) fn band(v: &[(f64, f64)], lo: f64, hi: f64) -> Result<BandDb> {
    let x: Vec<f64> = v
        .iter()
        .filter(|(f, _)| *f >= lo && *f <= hi)
        .map(|p| p.1)
        .collect();
    if x.is_empty() {
        return Err(Error::Argument {
            what: "validation band".into(),
            why: format!("no FFT bins in {lo}–{hi} Hz"),
        });
    }
    Ok(BandDb {
        mean: x.iter().sum::<f64>() / x.len() as f64,
        min: x.iter().copied().fold(f64::INFINITY, f64::min),
        max: x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        bins: x.len(),
    })
}

fn negate(b: BandDb) -> BandDb {
    BandDb {
        mean: -b.mean,
        min: -b.max,
        max: -b.min,
        bins: b.bins,
    }
}

fn compare(h_cl: &FrfEstimate, h_ref: &FrfEstimate) -> Result<Comparison> {
    let r = ratio_db(h_cl, h_ref);
    Ok(Comparison {
        atten_1_5hz: negate(band(&r, 1.0, 5.0)?),
        atten_body: negate(band(&r, 1.2, 2.0)?),
        gain_20_50hz: band(&r, 20.0, 50.0)?,
        gain_50_100hz: band(&r, 50.0, 100.0)?,

        first_worse_above_2hz_hz: r
            .iter()
            .find(|(f, db)| *f > 2.0 && *f <= 100.0 && *db > 0.0)
            .map(|p| p.0),
    })
}

/// The linear loop road → a_b: `g` (inputs `[x_a, i_v]`, outputs `[a_b, a_w]`) closed by
/// `i_v = K [a_b, a_w]`.
fn linear_loop(g: &StateSpace, k: &StateSpace) -> Result<StateSpace> {
    // Outputs [a_b (performance); a_b, a_w (to K)], inputs [x_a; i_v (from K)].
    let p = g.select(&[0, 0, 1], &[0, 1])?;
    Ok(p.lft(k)?)
}

/// The rig part of the closed-loop validation (V1–V11): the H1 estimate and the comparisons
/// against the stage-5 references, without the linear prediction.
#[derive(Debug, Clone)]
pub struct RigClosedLoop {
    /// H1 road (measured x_a) → a_b with the controller on the rig.
    pub h_closed_loop: FrfEstimate,
    /// V1–V4 (the rig, against the open-loop active damper).
    pub vs_open_loop: Comparison,
    /// V5–V8 (the rig, against the passive damper).
    pub vs_passive: Comparison,
    /// RMS of the measured a_b in closed loop \[m/s²\].
    pub rms_closed_loop: f64,
    /// V9: `1 − RMS_CL / RMS_open_loop`.
    pub rms_reduction_vs_open_loop: f64,
    /// V10: `1 − RMS_CL / RMS_passive`.
    pub rms_reduction_vs_passive: f64,
    /// V11: fraction of the samples with `|i_v| ≥ 0.999`.
    pub saturation_fraction: f64,
    /// The closed-loop record of the rig (all signals).
    pub record: RigRecord,
}

/// The linear prediction of the closed loop (V12, V13) on the bins of a rig estimate.
#[derive(Debug, Clone)]
pub struct LinearPrediction {
    /// The linear prediction road → a_b (identified G, reduced continuous K).
    pub h_linear_closed_loop: Vec<Complex64>,
    /// The identified model's open loop road → a_b.
    pub h_linear_open_loop: Vec<Complex64>,
    /// The linear prediction's attenuation vs the linear open loop, 1–5 Hz mean \[dB\].
    pub linear_atten_1_5hz_mean_db: f64,
    /// V12: linear minus rig, 1–5 Hz mean attenuation \[dB\].
    pub linear_minus_nonlinear_1_5hz_db: f64,
    /// V13: the linear prediction's amplification vs the linear open loop, max over 20–100 Hz.
    pub linear_amp_20_100hz_db: f64,
    /// Whether the linear closed loop (identified G, reduced K) is stable.
    pub linear_closed_loop_stable: bool,
}

/// Runs the closed loop on the rig (discrete `k_discrete`, `i_ext = 0`) on the road of
/// `road_seed` with `noise`, and computes V1–V11 against the stage-5 references `passive`.
/// This is [`closed_loop_validation`] without the linear prediction, for a controller whose
/// model is not at hand.
///
/// # Errors
/// [`Error::Argument`] for a bad duration or a controller the rig rejects (it must be
/// discrete at the rig's rate, 2 inputs, 1 output); rig and H1 errors.
///
/// # Example
/// ```no_run
/// // no_run: needs a designed controller (stages 1–7, seconds in release).
/// use robctl_quartercar::pipeline::*;
/// use robctl_quartercar::rig::{Noise, Rig, RigConfig};
/// # fn k() -> robctl_lti::StateSpace { unimplemented!() }
/// let rig = Rig::new(RigConfig::default())?;
/// let pv = passive_validation(&rig, 300.0, 1, Noise::Seeded(3))?;
/// let v = closed_loop_on_rig(&rig, 300.0, 1, Noise::Seeded(3), &k(), &pv)?;
/// assert!(v.vs_open_loop.atten_1_5hz.mean > 0.0);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn closed_loop_on_rig(
    rig: &Rig,
    seconds: f64,
    road_seed: u64,
    noise: Noise,
    k_discrete: &StateSpace,
    passive: &PassiveValidation,
) -> Result<RigClosedLoop> {
    let cfg = rig.config();
    let n = samples(seconds, cfg.sim.fs)?;
    let x_a = road_signal(cfg, n, road_seed)?;
    let rec = rig.simulate(
        &x_a,
        Mode::ClosedLoop {
            controller: k_discrete,
            i_ext: None,
        },
        noise,
    )?;
    let h_cl = road_to_ab(&rec)?;
    let vs_open_loop = compare(&h_cl, &passive.h_open_loop)?;
    let vs_passive = compare(&h_cl, &passive.h_passive)?;
    let rms_cl = rms(&rec.a_b);
    let saturated = rec
        .i_v
        .iter()
        .filter(|i| i.abs() >= SATURATION_LEVEL)
        .count();
    Ok(RigClosedLoop {
        rms_reduction_vs_open_loop: 1.0 - rms_cl / passive.rms_open_loop,
        rms_reduction_vs_passive: 1.0 - rms_cl / passive.rms_passive,
        rms_closed_loop: rms_cl,
        saturation_fraction: saturated as f64 / rec.i_v.len().max(1) as f64,
        h_closed_loop: h_cl,
        record: rec,
        vs_open_loop,
        vs_passive,
    })
}

/// The linear prediction (V12, V13) of the loop closed on the identified model `g` (inputs
/// `[x_a, i_v]`, outputs `[a_b, a_w]`) by the continuous controller `k`, on the bins of the
/// rig's closed-loop estimate `rig` (whose 1–5 Hz attenuation V12 is measured against).
///
/// # Errors
/// [`Error::Argument`] if the bins miss the 1–5 Hz or 20–100 Hz band; LTI errors (the LFT,
/// the frequency responses).
///
/// # Example
/// ```no_run
/// // no_run: needs the whole pipeline (stages 1–7, seconds in release).
/// use robctl_quartercar::pipeline::*;
/// # fn get() -> (RigClosedLoop, robctl_lti::StateSpace, robctl_lti::StateSpace) { unimplemented!() }
/// let (on_rig, g, k_reduced) = get();
/// let lin = linear_prediction(&g, &k_reduced, &on_rig)?;
/// assert!(lin.linear_closed_loop_stable);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn linear_prediction(
    g: &StateSpace,
    k: &StateSpace,
    rig: &RigClosedLoop,
) -> Result<LinearPrediction> {
    let h_cl = &rig.h_closed_loop;
    let lin = linear_loop(g, k)?;
    let linear_closed_loop_stable = lin.is_stable()?;
    let w: Vec<f64> = h_cl
        .freqs_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let first = |m: &DMatrix<Complex64>| m[(0, 0)];
    let h_lin_cl: Vec<Complex64> = lin.freqresp(&w)?.responses().iter().map(first).collect();
    let h_lin_ol: Vec<Complex64> = g
        .select(&[0], &[0])?
        .freqresp(&w)?
        .responses()
        .iter()
        .map(first)
        .collect();
    let lin_db: Vec<(f64, f64)> = h_cl
        .freqs_hz
        .iter()
        .zip(h_lin_cl.iter().zip(h_lin_ol.iter()))
        .map(|(f, (c, o))| (*f, 20.0 * (c.norm() / o.norm()).log10()))
        .collect();
    let linear_atten = -band(&lin_db, 1.0, 5.0)?.mean;
    let linear_amp = band(&lin_db, 20.0, 100.0)?.max;
    Ok(LinearPrediction {
        h_linear_closed_loop: h_lin_cl,
        h_linear_open_loop: h_lin_ol,
        linear_atten_1_5hz_mean_db: linear_atten,
        linear_minus_nonlinear_1_5hz_db: linear_atten - rig.vs_open_loop.atten_1_5hz.mean,
        linear_amp_20_100hz_db: linear_amp,
        linear_closed_loop_stable,
    })
}

/// Runs the closed loop on the rig (discrete `k_discrete`, `i_ext = 0`) on the road of
/// `road_seed` with `noise`, and computes V1–V13 against the stage-5 references `passive`
/// and the linear prediction from the identified model `g` with the continuous `k`
/// ([`closed_loop_on_rig`] followed by [`linear_prediction`]).
///
/// # Errors
/// [`Error::Argument`] for a bad duration or a controller the rig rejects (it must be
/// discrete at the rig's rate, 2 inputs, 1 output); rig, H1 and LTI errors.
///
/// # Example
/// ```no_run
/// // no_run: needs the whole pipeline (stages 1–7, seconds in release).
/// use robctl_quartercar::pipeline::*;
/// use robctl_quartercar::rig::{Noise, Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let seeds = Seeds::default();
/// let rec = identification_experiment(&rig, 300.0, &seeds)?;
/// let id = identify_model(mimo_h1(&rec)?)?;
/// let unc = output_uncertainty(&id)?;
/// let d = design_controller(&id, &unc, &DesignOptions::default())?;
/// let pv = passive_validation(&rig, 300.0, seeds.road, Noise::Seeded(seeds.noise))?;
/// let v = closed_loop_validation(&rig, 300.0, seeds.road, Noise::Seeded(seeds.noise),
///                                &d.k_discrete, &d.k_reduced, &id.fit.model, &pv)?;
/// assert!(v.vs_open_loop.atten_1_5hz.mean > 0.0);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn closed_loop_validation(
    rig: &Rig,
    seconds: f64,
    road_seed: u64,
    noise: Noise,
    k_discrete: &StateSpace,
    k: &StateSpace,
    g: &StateSpace,
    passive: &PassiveValidation,
) -> Result<ClosedLoopValidation> {
    let on_rig = closed_loop_on_rig(rig, seconds, road_seed, noise, k_discrete, passive)?;
    let lin = linear_prediction(g, k, &on_rig)?;
    Ok(ClosedLoopValidation {
        h_closed_loop: on_rig.h_closed_loop,
        h_linear_closed_loop: lin.h_linear_closed_loop,
        h_linear_open_loop: lin.h_linear_open_loop,
        vs_open_loop: on_rig.vs_open_loop,
        vs_passive: on_rig.vs_passive,
        rms_closed_loop: on_rig.rms_closed_loop,
        rms_reduction_vs_open_loop: on_rig.rms_reduction_vs_open_loop,
        rms_reduction_vs_passive: on_rig.rms_reduction_vs_passive,
        saturation_fraction: on_rig.saturation_fraction,
        linear_atten_1_5hz_mean_db: lin.linear_atten_1_5hz_mean_db,
        linear_minus_nonlinear_1_5hz_db: lin.linear_minus_nonlinear_1_5hz_db,
        linear_amp_20_100hz_db: lin.linear_amp_20_100hz_db,
        linear_closed_loop_stable: lin.linear_closed_loop_stable,
        record: on_rig.record,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::dmatrix;

    #[test]
    fn band_statistics_and_negation() {
        let v = [(0.5, 9.0), (1.0, -2.0), (3.0, 4.0), (5.0, 1.0), (6.0, 50.0)];
        let b = band(&v, 1.0, 5.0).unwrap();
        assert_eq!(b.bins, 3);
        assert_relative_eq!(b.mean, 1.0);
        assert_eq!((b.min, b.max), (-2.0, 4.0));
        let a = negate(b);
        assert_eq!((a.mean, a.min, a.max), (-1.0, -4.0, 2.0));
        assert!(band(&v, 10.0, 20.0).is_err());
    }

    #[test]
    fn linear_loop_is_the_feedback_formula() {
        // G = [g_x g_i; h_x h_i] static; K = [k_b k_w]:
        // a_b = g_x x + g_i u, a_w = h_x x + h_i u, u = k_b a_b + k_w a_w.
        let g = StateSpace::gain(dmatrix![2.0, 0.5; -1.0, 0.25]).unwrap();
        let k = StateSpace::gain(dmatrix![0.3, -0.2]).unwrap();
        let l = linear_loop(&g, &k).unwrap();
        // u = (k_b g_x + k_w h_x) x / (1 − k_b g_i − k_w h_i).
        let (gx, gi, hx, hi, kb, kw) = (2.0, 0.5, -1.0, 0.25, 0.3, -0.2);
        let u = (kb * gx + kw * hx) / (1.0 - kb * gi - kw * hi);
        assert_relative_eq!(l.d()[(0, 0)], 2.0 + 0.5 * u, epsilon = 1e-14);
    }
}
