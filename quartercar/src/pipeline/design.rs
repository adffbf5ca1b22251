//! Stages 6–7: the performance weights, the generalized plant, μ-synthesis by D-K iteration
//! and the controller reduction by optimal Hankel-norm approximation (the paper's §IV–V,
//! TARGETS.md §3).
//!
//! The generalized plant (TARGETS.md §3) has inputs `[u_Δb, u_Δw, w_r, i_v]` and outputs
//! `[v_Δb, v_Δw, z_P, z_u, y_b, y_w]`:
//!
//! ```text
//! (a_b0, a_w0) = G [Wr w_r; i_v]          nominal accelerations
//! v_Δb = W_Δb a_b0,  v_Δw = W_Δw a_w0     into the multiplicative output uncertainty
//! z_P = Wp (a_b0 + u_Δb),  z_u = Wu i_v   performance
//! y = (a_b0 + u_Δb, a_w0 + u_Δw)          measured, u = i_v = K y
//! ```
//!
//! The structure of `M = F_l(P, K)` is Δ = diag(δ_b, δ_w, Δ_P): two complex scalars for the
//! uncertainty and a full 1×2 performance block (`w_r` ← `[z_P, z_u]`).

use std::f64::consts::PI;

use nalgebra::{DMatrix, dmatrix};
use robctl_hinf::GeneralizedPlant;
use robctl_lti::{Discretization, StateSpace, append};
use robctl_mu::{BlockStructure, DkIteration, MuSweep, MusynOptions, mu_sweep, musyn};
use robctl_reduce::{Order, hankelmr};

use super::SATURATION_LEVEL;
use super::comfort::{ComfortPrediction, predict_comfort};
use super::identify::Identified;
use super::uncertainty::UncertaintyWeights;
use crate::error::{Error, Result};

/// The design weights of TARGETS.md §3 (the fixed-Wp protocol).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignWeights {
    /// Gain of Wp.
    pub k_p: f64,
    /// Lower corner of Wp's band \[Hz\].
    pub f_l: f64,
    /// Upper corner of Wp's band \[Hz\].
    pub f_h: f64,
    /// Gain of the road weight Wr \[m\].
    pub k_r: f64,
    /// Wu (a constant).
    pub w_u: f64,
}

impl Default for DesignWeights {
    /// TARGETS.md §3: k_p = 12, 0.5–11 Hz, k_r = 0.0101 m, Wu = 1.
    fn default() -> Self {
        DesignWeights {
            k_p: 12.0,
            f_l: 0.5,
            f_h: 11.0,
            k_r: 0.0101,
            w_u: 1.0,
        }
    }
}

fn siso(a: f64, b: f64, c: f64, d: f64) -> Result<StateSpace> {
    Ok(StateSpace::new(
        dmatrix![a],
        dmatrix![b],
        dmatrix![c],
        dmatrix![d],
    )?)
}

impl DesignWeights {
    /// `Wp = k_p [(s/ω_l)/(1 + s/ω_l)]² / (1 + s/ω_h)²` (4 states).
    ///
    /// # Errors
    /// [`Error::Argument`] for non-positive or non-finite corners or gain.
    ///
    /// # Example
    /// ```
    /// use robctl_quartercar::pipeline::DesignWeights;
    /// let wp = DesignWeights::default().wp()?;
    /// // In the band the gain is about k_p = 12.
    /// let g = wp.evalfr(robctl_lti::Complex64::new(0.0, 2.0 * std::f64::consts::PI * 2.3))?;
    /// assert!((g[(0, 0)].norm() - 12.0).abs() < 1.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn wp(&self) -> Result<StateSpace> {
        self.check()?;
        let (wl, wh) = (2.0 * PI * self.f_l, 2.0 * PI * self.f_h);
        // (s/ω_l)/(1 + s/ω_l) = 1 − 1/(1 + s/ω_l); 1/(1 + s/ω_h).
        let hp = siso(-wl, wl, -1.0, 1.0)?;
        let lp = siso(-wh, wh, 1.0, 0.0)?;
        let k = StateSpace::gain(dmatrix![self.k_p])?;
        Ok((&(&(&(&k * &hp)? * &hp)? * &lp)? * &lp)?)
    }

    /// `Wr = k_r (1 + s/(2π·50))/(1 + s/(2π·0.2))` (1 state).
    ///
    /// # Errors
    /// [`Error::Argument`] for a non-positive or non-finite gain.
    ///
    /// # Example
    /// ```
    /// use robctl_quartercar::pipeline::DesignWeights;
    /// let wr = DesignWeights::default().wr()?;
    /// assert!((wr.dcgain()?[(0, 0)] - 0.0101).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn wr(&self) -> Result<StateSpace> {
        self.check()?;
        let (w0, w1) = (2.0 * PI * 0.2, 2.0 * PI * 50.0);
        siso(-w0, w0, self.k_r * (1.0 - w0 / w1), self.k_r * w0 / w1)
    }

    fn check(&self) -> Result<()> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(self.k_p) && ok(self.f_l) && ok(self.f_h) && ok(self.k_r) && ok(self.w_u)) {
            return Err(Error::Argument {
                what: "design weights".into(),
                why: format!("every gain and corner must be positive and finite: {self:?}"),
            });
        }
        Ok(())
    }
}

/// The robust-performance structure Δ = diag(δ_b, δ_w, Δ_P), Δ_P ∈ ℂ^{1×2}.
///
/// # Example
/// ```
/// let s = robctl_quartercar::pipeline::rp_structure()?;
/// assert_eq!(s.m_shape(), (4, 3));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
///
/// # Errors
/// None in practice (the structure is fixed and valid); the type is that of
/// [`BlockStructure::new`].
pub fn rp_structure() -> Result<BlockStructure> {
    Ok(BlockStructure::new(vec![
        robctl_mu::Block::RepeatedComplex(1),
        robctl_mu::Block::RepeatedComplex(1),
        robctl_mu::Block::Full { rows: 1, cols: 2 },
    ])?)
}

/// The generalized plant of the module docs from the identified `g` (inputs `[x_a, i_v]`,
/// outputs `[a_b, a_w]`) and the uncertainty weights `w_ab`, `w_aw`.
///
/// # Errors
/// [`Error::Argument`] if `g` is not 2×2 or a weight is not SISO; the algebra's errors.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_quartercar::pipeline::{generalized_plant, DesignWeights};
/// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 1.0], dmatrix![1.0; 1.0],
///                         dmatrix![0.0, 0.0; 0.0, 0.0])?;
/// let w = StateSpace::gain(dmatrix![0.5])?;
/// let p = generalized_plant(&g, &w, &w, &DesignWeights::default())?;
/// assert_eq!((p.nw(), p.nz(), p.nmeas(), p.ncon()), (3, 4, 2, 1));
/// assert_eq!(p.nx(), 1 + 1 + 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn generalized_plant(
    g: &StateSpace,
    w_ab: &StateSpace,
    w_aw: &StateSpace,
    weights: &DesignWeights,
) -> Result<GeneralizedPlant> {
    if g.ny() != 2 || g.nu() != 2 || [w_ab, w_aw].iter().any(|w| w.ny() != 1 || w.nu() != 1) {
        return Err(Error::Argument {
            what: "generalized plant".into(),
            why: format!(
                "G must be 2×2 ([x_a, i_v] → [a_b, a_w]) and the weights SISO; got G {}×{}",
                g.ny(),
                g.nu()
            ),
        });
    }
    let one = StateSpace::gain(dmatrix![1.0])?;
    // G_w: [w_r, i_v] → [a_b0, a_w0], then [a_b0, a_w0, i_v].
    let gw = (g * &append(&[&weights.wr()?, &one])?)?;
    let pass_iv = StateSpace::gain(dmatrix![0.0, 1.0])?;
    let gw = robctl_lti::vstack(&[&gw, &pass_iv])?;
    // X: [u_Δb, u_Δw, w_r, i_v] → [u_Δb, u_Δw, a_b0, a_w0, i_v].
    let x = append(&[&StateSpace::gain(DMatrix::identity(2, 2))?, &gw])?;
    // L: → [a_b0, a_w0, a_b0 + u_Δb, i_v, a_b0 + u_Δb, a_w0 + u_Δw].
    let l = StateSpace::gain(dmatrix![
        0.0, 0.0, 1.0, 0.0, 0.0;
        0.0, 0.0, 0.0, 1.0, 0.0;
        1.0, 0.0, 1.0, 0.0, 0.0;
        0.0, 0.0, 0.0, 0.0, 1.0;
        1.0, 0.0, 1.0, 0.0, 0.0;
        0.0, 1.0, 0.0, 1.0, 0.0
    ])?;
    let wu = StateSpace::gain(dmatrix![weights.w_u])?;
    let w = append(&[w_ab, w_aw, &weights.wp()?, &wu, &one, &one])?;
    let p = (&(&w * &l)? * &x)?;
    Ok(GeneralizedPlant::new(p, 2, 1)?)
}

/// The grid of TARGETS.md §3: 240 log-spaced frequencies from 0.05 to 316 Hz, in rad/s.
///
/// # Example
/// ```
/// let w = robctl_quartercar::pipeline::mu_grid();
/// assert_eq!(w.len(), 240);
/// assert!((w[0] / (2.0 * std::f64::consts::PI) - 0.05).abs() < 1e-12);
/// ```
pub fn mu_grid() -> Vec<f64> {
    let (lo, hi) = (0.05f64.log10(), 316.0f64.log10());
    (0..240)
        .map(|k| 2.0 * PI * 10f64.powf(lo + (hi - lo) * k as f64 / 239.0))
        .collect()
}

/// The synthesis and reduction figures (TARGETS.md S1–S7).
#[derive(Debug, Clone)]
pub struct SynthesisFigures {
    /// S1: order of the generalized plant.
    pub plant_order: usize,
    /// S2: peak μ_RP of the D = I (H∞) design.
    pub mu_iter0: f64,
    /// S3: peak μ_RP of the best D-K iterate.
    pub mu_best: f64,
    /// The iteration of the best iterate.
    pub best_iteration: usize,
    /// The iteration whose controller is used (see [`DesignOptions::iterate_mu_tolerance`]).
    pub chosen_iteration: usize,
    /// Peak μ_RP of the controller used (`≤ mu_best + iterate_mu_tolerance`).
    pub mu_chosen: f64,
    /// Every D-K iterate as the choice weighed it, in iteration order.
    pub iterates: Vec<IterateChoice>,
    /// S4: order of the full controller.
    pub k_order_full: usize,
    /// S5: order of the reduced controller.
    pub k_order_reduced: usize,
    /// Peak μ_RP with the reduced controller.
    pub mu_reduced: f64,
    /// S6: `mu_reduced − mu_chosen` (reduced minus the full controller it approximates).
    pub mu_reduced_minus_full: f64,
    /// S7: peak robust-stability μ (the two uncertainty blocks), full controller (the one used).
    pub mu_rs: f64,
    /// S7: peak nominal performance `σ̄(M₂₂)` (w_r → [z_P, z_u]), full controller.
    pub nominal_performance: f64,
    /// The D-K history.
    pub history: Vec<DkIteration>,
    /// Why D-K stopped.
    pub stopped: String,
    /// `max_ω (μ_RP,reduced(ω) − μ_RP,full(ω))` of the reduced controller.
    pub mu_reduced_pointwise_excess: f64,
    /// Every reduced order tried, in order.
    pub reduction_tried: Vec<ReductionTrial>,
}

/// One D-K iterate, as the choice of the controller weighed it.
#[derive(Debug, Clone, PartialEq)]
pub struct IterateChoice {
    /// Its iteration number.
    pub iteration: usize,
    /// Its peak μ_RP.
    pub mu_peak: f64,
    /// Its predicted comfort on the identified model (`None` if the prediction failed, e.g.
    /// an unstable nominal loop).
    pub prediction: Option<ComfortPrediction>,
    /// Whether its peak μ_RP is within [`DesignOptions::iterate_mu_tolerance`] of the best
    /// (the μ-best iterate itself always is).
    pub mu_within_tolerance: bool,
    /// Whether it was eligible: μ within the tolerance and the predicted saturation within
    /// [`DesignOptions::max_predicted_saturation`].
    pub eligible: bool,
}

/// The iterate used: of the eligible ones, the one with the least predicted RMS a_b; if none
/// is eligible, of those within the μ tolerance, the one predicted to saturate least (comfort
/// is of no use to a controller that saturates: on seed 321 the μ-best fallback saturated
/// 1.4 % of the samples on the rig, against 1 % allowed); without predictions, `best`.
fn choose_iterate(iterates: &[IterateChoice], best: usize) -> usize {
    let least = |ok: &dyn Fn(&IterateChoice) -> bool, key: &dyn Fn(&ComfortPrediction) -> f64| {
        iterates
            .iter()
            .enumerate()
            .filter(|(_, c)| ok(c))
            .filter_map(|(i, c)| c.prediction.as_ref().map(|p| (i, key(p))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    };
    least(&|c| c.eligible, &|p| p.rms_ab)
        .or_else(|| least(&|c| c.mu_within_tolerance, &|p| p.saturation))
        .unwrap_or(best)
}

/// One Hankel-norm approximation of the full controller, as the reduction judged it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReductionTrial {
    /// Its order.
    pub order: usize,
    /// Peak μ_RP over the grid (∞ if the closed loop is unstable).
    pub mu_peak: f64,
    /// `max_ω (μ_RP,reduced(ω) − μ_RP,full(ω))` (∞ if unstable).
    pub mu_excess: f64,
    /// Where that maximum is \[Hz\] (NaN if unstable).
    pub mu_excess_hz: f64,
}

/// `max_k (reduced_k − full_k)` and the `w_k` where it is, over two μ curves on the grid `w`
/// (NaN frequency for an empty grid).
fn pointwise_excess(full: &[f64], reduced: &[f64], w: &[f64]) -> (f64, f64) {
    full.iter()
        .zip(reduced)
        .zip(w)
        .map(|((f, r), w)| (r - f, *w))
        .fold(
            (f64::NEG_INFINITY, f64::NAN),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// The result of stages 6–7.
#[derive(Debug, Clone)]
pub struct Design {
    /// The generalized plant.
    pub plant: GeneralizedPlant,
    /// The full μ controller (continuous time).
    pub k_full: StateSpace,
    /// The reduced controller (continuous time).
    pub k_reduced: StateSpace,
    /// The reduced controller discretized by Tustin at the rig's rate.
    pub k_discrete: StateSpace,
    /// μ_RP over the grid with the full controller.
    pub sweep_full: MuSweep,
    /// μ_RP over the grid with the reduced controller.
    pub sweep_reduced: MuSweep,
    /// S1–S7.
    pub figures: SynthesisFigures,
}

/// Options of [`design_controller`].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// The weights.
    pub weights: DesignWeights,
    /// The sampling time of the discrete controller \[s\].
    pub dt: f64,
    /// The largest loss of peak μ accepted for the reduction (TARGETS.md S6: 0.05).
    pub mu_tolerance: f64,
    /// The largest loss of μ accepted at any one grid frequency (default 0.05). The peak alone
    /// let through approximations that were μ-equivalent at the peak but gained 0.2–6 in μ at
    /// 20–30 Hz or 200–316 Hz; on the rig those amplified a_b by 12–24 dB over 20–50 Hz or
    /// raised its RMS (issue #8 notes, seeds 51, 61, 81).
    pub mu_pointwise_tolerance: f64,
    /// The largest reduced order tried (default 16: the paper reduces to 14, TARGETS.md S5
    /// accepts ≤ 16).
    pub max_reduced_order: usize,
    /// [`MusynOptions::gamma_backoff`] of the K-steps (default 1.03). The γ-optimal central
    /// controllers are μ-optimal but ill-conditioned near γ_opt; on the rig they amplified
    /// a_b by 15–19 dB over 20–50 Hz and raised its RMS on 3 of 7 seeds (backoff 1.0), while
    /// 1.02–1.05 met every validation band on most seeds at a μ cost of ≤ 0.05 (issue #8
    /// notes the sweep). μ is reported for the controller actually used.
    pub gamma_backoff: f64,
    /// D-K iterates whose peak μ_RP is within this of the best one's (default 0.05, the
    /// reduction's S6 budget) are weighed by predicted comfort, when the best μ is below 1:
    /// of those predicted to saturate at most `max_predicted_saturation`, the one with the
    /// least predicted RMS a_b (identified model, the road of `Wr`'s shape with RMS
    /// `road_rms`) is used; if none is, the one predicted to saturate least. μ alone does not
    /// rank controllers for comfort: on 3 of 14 seeds the μ-best iterate (μ 0.77–0.79)
    /// amplified a_b by 5–6 dB over 20–30 Hz and cut its RMS on the rig by 17–20 %, while an
    /// iterate 0.025–0.031 higher in μ cut it by 23–29 % (issue #8 notes).
    /// 0 keeps the μ-best iterate.
    pub iterate_mu_tolerance: f64,
    /// RMS of the road displacement \[m\] for the comfort prediction (default 0.004, the
    /// shipped rig's `[road] rms`; [`DesignOptions::at_rate_of`] takes the rig's).
    pub road_rms: f64,
    /// The largest predicted fraction of time at `|i_v| ≥ 0.999` an iterate may have to be
    /// weighed (default 0.004: below half of TARGETS.md V11's 1 %, since the Gaussian
    /// prediction ran up to 2.3× below the rig's count). The μ-best iterate is not exempt:
    /// over 34 seed triples it was the most comfortable one on seed 41, predicted at 0.40 %
    /// and saturating 0.94 % on the rig; without the exemption the rig's largest count was
    /// 0.71 % and the smallest RMS reduction (V9) 0.27 against 0.20 required.
    pub max_predicted_saturation: f64,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            weights: DesignWeights::default(),
            dt: 1e-3,
            mu_tolerance: 0.05,
            mu_pointwise_tolerance: 0.05,
            max_reduced_order: 16,
            gamma_backoff: 1.03,
            iterate_mu_tolerance: 0.05,
            road_rms: 0.004,
            max_predicted_saturation: 0.004,
        }
    }
}

impl DesignOptions {
    /// These options with the controller's sample time set to the rig's (`1/fs`) and the
    /// comfort prediction's road RMS to the rig's road.
    ///
    /// # Example
    /// ```
    /// use robctl_quartercar::pipeline::DesignOptions;
    /// use robctl_quartercar::rig::{Rig, RigConfig};
    /// let rig = Rig::new(RigConfig::default())?;
    /// assert_eq!(DesignOptions::default().at_rate_of(&rig).dt, 1.0 / rig.config().sim.fs);
    /// # Ok::<(), robctl_quartercar::Error>(())
    /// ```
    pub fn at_rate_of(&self, rig: &crate::rig::Rig) -> Self {
        DesignOptions {
            dt: 1.0 / rig.config().sim.fs,
            road_rms: rig.config().road.rms,
            ..self.clone()
        }
    }
}

/// Stages 6–7: the generalized plant, D-K iteration, Hankel-norm reduction and Tustin
/// discretization.
///
/// The reduced order is the smallest `r ≤ max_reduced_order` whose closed loop is stable,
/// whose peak μ_RP is within `mu_tolerance` of the full controller's and whose μ_RP exceeds
/// the full controller's by at most `mu_pointwise_tolerance` at every grid frequency. If no
/// order meets the pointwise test, the order among those meeting the peak test with the
/// smallest pointwise excess; if none meets the peak test, the smallest peak.
///
/// # Errors
/// The synthesis errors ([`Error::Mu`]); [`Error::Argument`] if no reduced order keeps the
/// closed loop stable.
///
/// # Example
/// ```no_run
/// // no_run: needs an identified model (stages 1–4, a few seconds in release).
/// use robctl_quartercar::pipeline::*;
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let rec = identification_experiment(&rig, 300.0, &Seeds::default())?;
/// let id = identify_model(mimo_h1(&rec)?)?;
/// let unc = output_uncertainty(&id)?;
/// let d = design_controller(&id, &unc, &DesignOptions::default())?;
/// assert!(d.figures.mu_best < 1.0);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn design_controller(
    id: &Identified,
    unc: &UncertaintyWeights,
    opts: &DesignOptions,
) -> Result<Design> {
    design_from_models(
        &id.fit.model,
        &unc.weights[0].sys,
        &unc.weights[1].sys,
        opts,
    )
}

/// [`design_controller`] from bare models: the identified plant `g` (inputs `[x_a, i_v]`,
/// outputs `[a_b, a_w]`) and the output-uncertainty weights `w_ab`, `w_aw` (SISO), e.g. as
/// read back from `models.json` ([`crate::export::read_model`]).
///
/// # Errors
/// As [`design_controller`]; [`Error::Argument`] / LTI errors if the models have the wrong
/// shapes for the generalized plant.
///
/// # Example
/// ```no_run
/// // no_run: a D-K iteration takes seconds in release.
/// use robctl_quartercar::export::read_model;
/// use robctl_quartercar::pipeline::{design_from_models, DesignOptions};
/// let doc: serde_json::Value =
///     serde_json::from_str(&std::fs::read_to_string("out/models.json").unwrap()).unwrap();
/// let m = |n: &str| read_model(&doc["models"][n]);
/// let d = design_from_models(&m("G")?, &m("W_ab")?, &m("W_aw")?, &DesignOptions::default())?;
/// assert!(d.k_discrete.is_stable()?);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn design_from_models(
    g: &StateSpace,
    w_ab: &StateSpace,
    w_aw: &StateSpace,
    opts: &DesignOptions,
) -> Result<Design> {
    let plant = generalized_plant(g, w_ab, w_aw, &opts.weights)?;
    let s = rp_structure()?;
    let grid = mu_grid();
    let mut mo = MusynOptions::new(grid.clone());
    mo.gamma_backoff = opts.gamma_backoff;
    // The D-scales are fitted by the build-up start alone, as this design was validated. With
    // the vector-fitting start as well (2026-12-24, 34 + 16 seed triples), the fits were
    // closer and D-K's controllers more aggressive: V4, V9 and V10 gained, but seed 181
    // saturated 1.14 % of the samples on the rig (V11 allows 1 %; predicted 0.33 %, its road
    // rough enough to fail I12 as well) and seed 12345 0.91 %.
    mo.dscale.vector_fitting_start = false;

    let dk = musyn(&plant, &s, &mo)?;

    // Among the iterates of nearly the best μ, the one predicted to give the most comfort.
    let wr = opts.weights.wr()?;
    let tol = if dk.mu_peak < 1.0 {
        opts.iterate_mu_tolerance
    } else {
        0.0
    };
    let predictions: Vec<Option<ComfortPrediction>> = dk
        .history
        .iter()
        .map(|h| predict_comfort(g, &h.k, &wr, opts.road_rms, SATURATION_LEVEL).ok())
        .collect();
    // Eligible: μ within the tolerance of the best and the predicted saturation within the
    // limit (`choose_iterate` says what happens when none is).
    let iterates: Vec<IterateChoice> = dk
        .history
        .iter()
        .zip(predictions)
        .map(|(h, prediction)| {
            let mu_ok = h.iteration == dk.best_iteration || h.mu_peak <= dk.mu_peak + tol;
            IterateChoice {
                iteration: h.iteration,
                mu_peak: h.mu_peak,
                prediction,
                mu_within_tolerance: mu_ok,
                eligible: mu_ok
                    && prediction.is_some_and(|p| p.saturation <= opts.max_predicted_saturation),
            }
        })
        .collect();
    let pick = choose_iterate(&iterates, dk.best_iteration);
    let (k_full, closed_loop, sweep_full) = if pick == dk.best_iteration {
        (dk.k.clone(), dk.closed_loop.clone(), dk.sweep.clone())
    } else {
        let k = dk.history[pick].k.clone();
        let cl = plant.sys().lft(&k)?;
        let sw = mu_sweep(&cl, &grid, &s)?;
        (k, cl, sw)
    };
    let mu_full = sweep_full.peak_upper();

    // S7: robust stability (the two uncertainty channels) and nominal performance.
    let m = closed_loop.freqresp(&grid)?;
    let rs_s = BlockStructure::new(vec![
        robctl_mu::Block::RepeatedComplex(1),
        robctl_mu::Block::RepeatedComplex(1),
    ])?;
    let rs = robctl_mu::mu_sweep_frd(&m.select(&[0, 1], &[0, 1])?, &rs_s)?.peak_upper();
    let np = m
        .select(&[2, 3], &[2])?
        .sigma()
        .column(0)
        .iter()
        .copied()
        .fold(0.0, f64::max);

    // Stage 7: the smallest Hankel-norm approximation that keeps μ, at the peak and pointwise.
    let mu_full_at: Vec<f64> = sweep_full.bounds.iter().map(|b| b.upper).collect();
    let mut tried = Vec::new();
    // (pointwise excess, K, sweep) of the orders meeting the peak test; (peak, K, sweep) of the rest.
    let mut best_peak_ok: Option<(f64, StateSpace, MuSweep)> = None;
    let mut best_bad: Option<(f64, StateSpace, MuSweep)> = None;
    let mut chosen: Option<(StateSpace, MuSweep)> = None;
    for r in 1..=opts.max_reduced_order.min(k_full.nx()) {
        let Ok(hk) = hankelmr(&k_full, Order::Fixed(r)) else {
            continue;
        };
        let kr = hk.reduced.sys;

        let cl = plant.sys().lft(&kr)?;
        if !cl.is_stable()? {
            tried.push(ReductionTrial {
                order: kr.nx(),
                mu_peak: f64::INFINITY,
                mu_excess: f64::INFINITY,
                mu_excess_hz: f64::NAN,
            });
            continue;
        }
        let sw = mu_sweep(&cl, &grid, &s)?;
        let mu = sw.peak_upper();
        let mu_at: Vec<f64> = sw.bounds.iter().map(|b| b.upper).collect();
        let (excess, at) = pointwise_excess(&mu_full_at, &mu_at, &grid);
        tried.push(ReductionTrial {
            order: kr.nx(),
            mu_peak: mu,
            mu_excess: excess,
            mu_excess_hz: at / (2.0 * PI),
        });
        if mu - mu_full <= opts.mu_tolerance {
            if excess <= opts.mu_pointwise_tolerance {
                chosen = Some((kr, sw));
                break;
            }
            if best_peak_ok.as_ref().is_none_or(|b| excess < b.0) {
                best_peak_ok = Some((excess, kr, sw));
            }
        } else if best_bad.as_ref().is_none_or(|b| mu < b.0) {
            best_bad = Some((mu, kr, sw));
        }
    }
    let (k_reduced, sweep_reduced) = match (chosen, best_peak_ok, best_bad) {
        (Some(c), _, _) => c,
        (None, Some((_, k, sw)), _) | (None, None, Some((_, k, sw))) => (k, sw),
        (None, None, None) => {
            return Err(Error::Argument {
                what: "controller reduction".into(),
                why: format!(
                    "no Hankel-norm approximation of order ≤ {} keeps the closed loop stable",
                    opts.max_reduced_order
                ),
            });
        }
    };
    let red_excess = tried
        .iter()
        .rev()
        .find(|t| t.order == k_reduced.nx())
        .map_or(f64::NAN, |t| t.mu_excess);
    let k_discrete = k_reduced.c2d(opts.dt, Discretization::Tustin { prewarp: None })?;
    let mu_reduced = sweep_reduced.peak_upper();
    let figures = SynthesisFigures {
        plant_order: plant.nx(),
        mu_iter0: dk.history[0].mu_peak,
        mu_best: dk.mu_peak,
        best_iteration: dk.best_iteration,
        chosen_iteration: dk.history[pick].iteration,
        mu_chosen: mu_full,
        iterates,
        k_order_full: k_full.nx(),
        k_order_reduced: k_reduced.nx(),
        mu_reduced,
        mu_reduced_minus_full: mu_reduced - mu_full,
        mu_reduced_pointwise_excess: red_excess,
        mu_rs: rs,
        nominal_performance: np,
        history: dk.history.clone(),
        stopped: dk.stopped.clone(),
        reduction_tried: tried,
    };
    Ok(Design {
        plant,
        k_full,
        k_reduced,
        k_discrete,
        sweep_full,
        sweep_reduced,
        figures,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(iteration: usize, rms_ab: f64, saturation: f64, eligible: bool) -> IterateChoice {
        IterateChoice {
            iteration,
            mu_peak: 0.8,
            prediction: Some(ComfortPrediction {
                rms_ab,
                rms_ab_open_loop: 1.0,
                rms_reduction: 1.0 - rms_ab,
                sigma_iv: 0.2,
                saturation,
            }),
            mu_within_tolerance: eligible,
            eligible,
        }
    }

    #[test]
    fn the_eligible_iterate_of_least_predicted_rms_is_chosen() {
        let its = vec![
            choice(0, 0.1, 0.0, false), // least RMS, but not eligible (e.g. μ > 1)
            choice(1, 0.5, 0.0, true),  // the μ-best
            choice(2, 0.3, 0.0, true),
            choice(3, 0.4, 0.0, true),
        ];
        assert_eq!(choose_iterate(&its, 1), 2);
        // Nothing else eligible, or no prediction: the μ-best.
        let mut its = vec![choice(0, 0.1, 0.0, false), choice(1, 0.5, 0.0, true)];
        assert_eq!(choose_iterate(&its, 1), 1);
        its[1].prediction = None;
        assert_eq!(choose_iterate(&its, 1), 1);
        assert_eq!(choose_iterate(&[], 0), 0);
    }

    #[test]
    fn without_an_eligible_iterate_the_least_saturating_within_mu_is_chosen() {
        // All within the μ tolerance, all predicted above the saturation limit.
        let mut its = vec![
            choice(0, 0.1, 0.0, false), // μ > 1: never
            choice(1, 0.3, 0.020, false),
            choice(2, 0.2, 0.008, false), // the μ-best, but saturating more than 3
            choice(3, 0.4, 0.005, false),
        ];
        for c in &mut its[1..] {
            c.mu_within_tolerance = true;
        }
        assert_eq!(choose_iterate(&its, 2), 3);
    }

    #[test]
    fn pointwise_excess_is_the_largest_gain_of_the_reduced_curve() {
        let w = [1.0, 2.0, 3.0, 4.0];
        let full = [0.8, 0.5, 0.3, 0.2];
        // Lower at the peak (1.0), 0.25 higher at w = 3.
        let red = [0.7, 0.5, 0.55, 0.25];
        let (e, at) = pointwise_excess(&full, &red, &w);
        assert!((e - 0.25).abs() < 1e-15);
        assert_eq!(at, 3.0);
        // Everywhere lower: the excess is negative, the least negative point counts.
        let (e, at) = pointwise_excess(&full, &[0.7, 0.4, 0.29, 0.1], &w);
        assert!((e + 0.01).abs() < 1e-12);
        assert_eq!(at, 3.0);
        assert!(pointwise_excess(&[], &[], &[]).1.is_nan());
    }
}
