//! Stage 5 without a controller: the passive damper (c = 1000 N s/m) and the open-loop active
//! damper (`i_ext = 0`) on the same road, the tuned-passive sweep, and the road → a_b FRFs
//! (TARGETS.md I10–I12; the references of the paper's Fig. 11).

use robctl_sysid::frf::{FrfEstimate, FrfSettings, h1};

use super::closed_loop::{band, ratio_db};
use super::experiment::samples;
use super::identify::BLOCK_LEN;
use crate::error::Result;
use crate::rig::{Mode, Noise, Rig, RigRecord, passive_sweep, passive_sweep_grid, road_signal};

/// The passive reference damper of the validation (TARGETS.md "Definitions").
pub const C_PASSIVE: f64 = 1000.0;

/// The controller-free validation figures and FRFs.
#[derive(Debug, Clone)]
pub struct PassiveValidation {
    /// H1 road (measured x_a) → a_b with the passive damper.
    pub h_passive: FrfEstimate,
    /// H1 road → a_b with the open-loop active damper.
    pub h_open_loop: FrfEstimate,
    /// I10: the sweep `(c, RMS a_b)` over 600–2200 N s/m.
    pub sweep: Vec<(f64, f64)>,
    /// I10: the c of the sweep's RMS minimum.
    pub passive_optimum_c: f64,
    /// I11: mean over the bins in 1–5 Hz of `−20 log10 |H_passive/H_open_loop|` \[dB\].
    pub passive_vs_open_loop_atten_db: f64,
    /// I12: RMS of the measured a_b, open loop [m/s²].
    pub rms_open_loop: f64,
    /// I12: RMS of the measured a_b, passive [m/s²].
    pub rms_passive: f64,
}

/// Root mean square (0 for an empty slice).
pub(super) fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

pub(crate) fn road_to_ab(rec: &RigRecord) -> Result<FrfEstimate> {
    let mut s = FrfSettings::new(rec.fs, BLOCK_LEN);
    s.band_hz = Some((0.2, 100.0));
    Ok(h1(&[&rec.x_a_measured[..]], &[&rec.a_b[..]], &s)?)
}

/// Mean over the common bins in `[lo, hi]` Hz of `−20 log10 |H/H_ref|`.
pub(crate) fn attenuation_mean_db(
    h: &FrfEstimate,
    h_ref: &FrfEstimate,
    lo: f64,
    hi: f64,
) -> Result<f64> {
    Ok(-band(&ratio_db(h, h_ref), lo, hi)?.mean)
}

/// Runs the passive (c = 1000) and open-loop active (`i_ext = 0`) validations on the road of
/// seed `road_seed` for `seconds`, the passive sweep 600–2200 N s/m on the same road, and
/// computes I10–I12.
///
/// # Errors
/// [`Error::Argument`](crate::Error::Argument) for a bad duration; rig and H1 errors.
///
/// # Example
/// ```no_run
/// // no_run: 11 runs of the rig; about a second per 300 s run in release.
/// use robctl_quartercar::pipeline::passive_validation;
/// use robctl_quartercar::rig::{Noise, Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let v = passive_validation(&rig, 60.0, 1, Noise::Seeded(3))?;
/// assert!(v.rms_passive > 0.0 && v.sweep.len() == 9);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn passive_validation(
    rig: &Rig,
    seconds: f64,
    road_seed: u64,
    noise: Noise,
) -> Result<PassiveValidation> {
    let cfg = rig.config();
    let n = samples(seconds, cfg.sim.fs)?;
    let x_a = road_signal(cfg, n, road_seed)?;
    let passive = rig
        .with_passive_c(C_PASSIVE)?
        .simulate(&x_a, Mode::Passive, noise)?;
    let open = rig.simulate(&x_a, Mode::OpenLoop { i_ext: None }, noise)?;
    let h_passive = road_to_ab(&passive)?;
    let h_open_loop = road_to_ab(&open)?;
    let sweep: Vec<(f64, f64)> = passive_sweep(rig, &x_a, &passive_sweep_grid(), noise)?
        .into_iter()
        .map(|p| (p.c, p.rms_a_b))
        .collect();
    let passive_optimum_c = sweep
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(f64::NAN, |p| p.0);
    Ok(PassiveValidation {
        passive_vs_open_loop_atten_db: attenuation_mean_db(&h_passive, &h_open_loop, 1.0, 5.0)?,
        rms_open_loop: rms(&open.a_b),
        rms_passive: rms(&passive.a_b),
        h_passive,
        h_open_loop,
        sweep,
        passive_optimum_c,
    })
}
