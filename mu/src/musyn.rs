//! μ-synthesis by D-K iteration, as MATLAB's `musyn`.
//!
//! References: J. C. Doyle, "Structured uncertainty in control system design", 24th IEEE CDC
//! (1985); K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), §11.5;
//! S. Skogestad and I. Postlethwaite, *Multivariable Feedback Control* (2nd ed., 2005), §8.12.
//!
//! Iteration k: the K-step designs the H∞-optimal controller of the D-scaled plant
//! `diag(D̂_L, I) P diag(D̂_R⁻¹, I)` ([`robctl_hinf::hinfsyn`], γ by bisection, every γ
//! verified on the closed loop); the μ upper bound of `F_l(P, K)` (the unscaled closed loop)
//! is swept over the grid; the D-step fits the new pointwise scalings ([`fit_dscales`], order
//! chosen by the bound it reaches). Iteration 0 uses D = I, so it is plain H∞ synthesis,
//! unless initial scalings are given ([`MusynOptions::initial_dscales`]).
//!
//! Robustness. D-K is not convex jointly and can diverge, typically because a low-order fit
//! of the scalings is poor where μ peaks. So: (1) the orders are chosen by the bound they
//! reach; (2) the best controller seen is kept and returned, never a worse one; (3) when an
//! iterate is worse than the best, the next D-step starts again from the best iterate's
//! scalings with a higher maximum order; (4) the iteration stops after `patience` iterations
//! without a relative improvement of `min_improvement`.
//!
//! The H∞ assumptions A3/A4 are rank tests relative to the pencil's scale; fitted scalings
//! with roots far from the plant's frequencies can fail them spuriously on the scaled plant.
//! A K-step refused that way is retried with the tests at the rounding level
//! ([`DkIteration::rank_tol`] says when), the controller still verified by `hinfsyn`.
//!
//! Real parametric blocks are treated as complex (D-K, not D-G-K): the bound stays valid but
//! may be conservative. A repeated scalar `δI_k` of size `k > 1` is scaled by `d(s)·I_k`, the
//! scalings of a full `k×k` block, not by a `k×k` matrix `D(s)`: valid, but the K-step then
//! bounds the full-block relaxation's μ, which may lie above μ with `δI_k` (the history's
//! peaks are measured with `δI_k` itself).

use robctl_hinf::{GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::StateSpace;

use crate::dscale::{DScaleOptions, DScales, fit_dscales, scale_plant};
use crate::structure::{Block, BlockStructure};
use crate::sweep::{MuSweep, mu_sweep_frd};
use crate::{Error, Result};

/// Options of [`musyn`].
#[derive(Clone, Debug, PartialEq)]
pub struct MusynOptions {
    /// The frequency grid of the μ sweeps and D fits (rad/s, positive, increasing).
    pub freqs: Vec<f64>,
    /// The largest number of D-K iterations after iteration 0 (default 10).
    pub max_iterations: usize,
    /// Stop after this many iterations without improvement (default 2).
    pub patience: usize,
    /// The relative decrease of the peak μ that counts as an improvement (default 1e-3).
    pub min_improvement: f64,
    /// The D-step's options.
    pub dscale: DScaleOptions,
    /// The K-step's options (default: `HinfOptions` with `rtol = 1e-3`).
    pub hinf: HinfOptions,
    /// Suboptimality of each K-step: after the γ iteration finds `γ_opt`, the controller is
    /// the central one at `gamma_backoff·γ_opt` (default 1: the optimal one). Near `γ_opt`
    /// the central controller is ill-conditioned (`I − γ⁻²Y∞X∞` nearly singular) and has
    /// fast, lightly damped modes; a few per cent of γ buys a much tamer controller.
    /// Must be in `[1, 2]`.
    pub gamma_backoff: f64,
    /// The hard cap on the D-scale order: after a worse iterate the D-step refits from the
    /// best one with `dscale.max_order` raised by one each time, up to this (default 8; set
    /// it to `dscale.max_order` to keep a fixed order, as a protocol may prescribe).
    pub max_dscale_order: usize,
    /// The scalings of iteration 0, one SISO `dᵢ(s)` per block, stable and minimum phase
    /// (default `None`: D = I, plain H∞ synthesis). A warm start from an earlier design or a
    /// published scaling, as the initial D of the μ-Tools `dkit`; D-K then goes on from there.
    pub initial_dscales: Option<Vec<StateSpace>>,
}

impl MusynOptions {
    /// Defaults on the given grid (rad/s).
    ///
    /// # Example
    /// ```
    /// use robctl_mu::MusynOptions;
    /// let o = MusynOptions::new(vec![0.1, 1.0, 10.0]);
    /// assert_eq!((o.max_iterations, o.patience), (10, 2));
    /// ```
    pub fn new(freqs: Vec<f64>) -> Self {
        MusynOptions {
            freqs,
            max_iterations: 10,
            patience: 2,
            min_improvement: 1e-3,
            dscale: DScaleOptions::default(),
            hinf: HinfOptions {
                rtol: 1e-3,
                ..HinfOptions::default()
            },
            gamma_backoff: 1.0,
            max_dscale_order: 8,
            initial_dscales: None,
        }
    }
}

/// One iteration of the D-K history.
#[derive(Clone, Debug, PartialEq)]
pub struct DkIteration {
    /// 0 for the D = I design.
    pub iteration: usize,
    /// The K-step's verified γ on the scaled plant (≥ the peak μ of this controller).
    pub gamma: f64,
    /// The peak μ upper bound of `F_l(P, K)` on the grid.
    pub mu_peak: f64,
    /// Where it peaks (rad/s).
    pub mu_peak_freq: f64,
    /// The peak μ lower bound on the grid.
    pub mu_lower_peak: f64,
    /// The orders of the D-scales this K-step used (one per block).
    pub d_orders: Vec<usize>,
    /// The bound the fitted scalings give on the previous (or best) controller, the start of
    /// this K-step (NaN at iteration 0).
    pub d_fitted_bound: f64,
    /// The controller's order.
    pub k_order: usize,
    /// This iteration's controller (`u = K y`), so a caller can weigh iterates of nearly
    /// equal μ by a criterion of its own.
    pub k: StateSpace,
    /// The rank tolerance of the H∞ assumptions A3/A4 in this K-step: the user's
    /// (`MusynOptions::hinf`), or 100ε where those tests failed on the D-scaled plant only
    /// because of the scalings' own far-off roots (see the module docs).
    pub rank_tol: f64,
}

/// The result of [`musyn`].
#[derive(Clone, Debug)]
pub struct Musyn {
    /// The best controller found (`u = K y`).
    pub k: StateSpace,
    /// `F_l(P, K)`, the unscaled closed loop of the best controller.
    pub closed_loop: StateSpace,
    /// Its peak μ upper bound on the grid.
    pub mu_peak: f64,
    /// The iteration it came from.
    pub best_iteration: usize,
    /// Its μ sweep (bounds, scalings and certificates at every grid point).
    pub sweep: MuSweep,
    /// The D-scales its K-step used.
    pub dscales: DScales,
    /// Every iteration, in order.
    pub history: Vec<DkIteration>,
    /// Why the iteration stopped.
    pub stopped: String,
}

fn check_options(o: &MusynOptions) -> Result<()> {
    let bad = |why: String| {
        Err(Error::Argument {
            what: "MusynOptions".into(),
            why,
        })
    };
    if o.freqs.len() < 2 {
        return bad(format!(
            "the grid has {} frequencies; at least 2 are needed",
            o.freqs.len()
        ));
    }
    if o.freqs.iter().any(|w| !(w.is_finite() && *w > 0.0))
        || o.freqs.windows(2).any(|p| p[1] <= p[0])
    {
        return bad("the grid must be positive, finite and strictly increasing".into());
    }
    if !(1.0..=2.0).contains(&o.gamma_backoff) {
        return bad(format!(
            "gamma_backoff = {} must be in [1, 2]",
            o.gamma_backoff
        ));
    }
    if !(o.min_improvement >= 0.0 && o.min_improvement < 1.0) {
        return bad(format!(
            "min_improvement = {} must be in [0, 1)",
            o.min_improvement
        ));
    }
    Ok(())
}

struct Iterate {
    k: StateSpace,
    closed_loop: StateSpace,
    frd: robctl_lti::Frd,
    sweep: MuSweep,
    dscales: DScales,
    /// The A3/A4 rank tolerance the K-step's `hinfsyn` used.
    rank_tol: f64,
}

/// The plant in balanced state coordinates (`D⁻¹AD`, `D⁻¹B`, `CD`, `D` a diagonal of powers
/// of 2 from LAPACK `dgebal`'s scaling loop: exact, no rounding). The controller does not
/// depend on the plant's state coordinates, but the rank tests of the H∞ assumptions are
/// relative to `‖[A − jωI, B; C, D]‖`, and the D-scaled plants of the quarter car reach
/// `‖A‖ ≈ 3·10⁵` unbalanced against `2·10³` balanced: near-axis weight poles then fail A4
/// spuriously.
fn balanced(p: &GeneralizedPlant) -> Result<GeneralizedPlant> {
    let sys = p.sys();
    if sys.nx() == 0 {
        return Ok(p.clone());
    }
    let bal = robctl_lti::balance(sys.a())?;
    let t = nalgebra::DMatrix::from_diagonal(&bal.scale);
    Ok(GeneralizedPlant::new(
        sys.similarity(&t)?,
        p.nmeas(),
        p.ncon(),
    )?)
}

/// The rank tolerance of the A3/A4 tests ([`robctl_hinf::AssumptionOptions::rank_tol`]) in a
/// K-step retried after those tests failed on a plant with dynamic D-scales: a rank drop at
/// the rounding level of the pencil (100ε). The fitted scalings are stable and minimum phase,
/// so they add no zeros on the axis; but a root of `d̂(s)` far below the plant's own
/// frequencies (0.003–0.2 rad/s against `‖[A − jωI, B1; C2, D21]‖ > 10⁵` on the quarter car)
/// puts a zero of the scaled `w → y` within `10⁻⁹` of the pencil's scale from `s = 0`, which
/// the scale-relative default takes for one on the axis. D-K then fell back to first- or
/// second-order scalings, whose controllers cut the quarter car's RMS body acceleration on
/// its rig by 20–36 % where the refused third- and fourth-order ones cut it by 30–35 % at the
/// same μ (14 of 34 seeds, issue #8 notes). The controller is still verified by `hinfsyn`
/// (closed-loop stability and norm), and μ is measured on the unscaled loop;
/// [`DkIteration::rank_tol`] records which tolerance was used.
const SCALED_RANK_TOL: f64 = 100.0 * f64::EPSILON;

/// The structure whose D-scales the D-step fits: `structure` with every repeated scalar
/// `δI_k` of size `k > 1` relaxed to a full `k×k` complex block. The scalings that commute
/// with a full block, `d·I_k`, commute with `δI_k` too, so they are valid (if conservative)
/// scalings of the repeated block; the full `k×k` matrix scalings of `δI_k` are not fitted.
/// μ itself is always measured on `structure`.
fn scaling_structure(structure: &BlockStructure) -> Result<BlockStructure> {
    let blocks = structure
        .blocks()
        .iter()
        .map(|b| match *b {
            Block::RepeatedComplex(k) | Block::RepeatedReal(k) if k > 1 => {
                Block::Full { rows: k, cols: k }
            }
            other => other,
        })
        .collect();
    BlockStructure::new(blocks)
}

/// One K-step with the scalings `d` laid out on `ds` (the partition of `s`; see
/// [`scaling_structure`]), and the μ sweep of the resulting closed loop on `s`.
fn k_step(
    plant: &GeneralizedPlant,
    s: &BlockStructure,
    ds: &BlockStructure,
    d: DScales,
    opts: &MusynOptions,
) -> Result<(Iterate, f64)> {
    // As given first; in balanced coordinates when that fails (see `balanced`); with the
    // rank tests of A3/A4 at the rounding level when those still fail for dynamic scalings
    // (see `SCALED_RANK_TOL`).
    let scaled = scale_plant(plant, ds, &d.fits)?;
    let mut hinf = opts.hinf.clone();
    let (pd, mut sol) = match hinfsyn(&scaled, &hinf) {
        Ok(sol) => (scaled, sol),
        Err(first) => {
            let pb = balanced(&scaled)?;
            match hinfsyn(&pb, &hinf) {
                Ok(sol) => (pb, sol),
                Err(robctl_hinf::Error::Assumption {
                    id: "A3" | "A4", ..
                }) if d.orders.iter().any(|&q| q > 0)
                    && hinf.assumptions.rank_tol > SCALED_RANK_TOL =>
                {
                    hinf.assumptions.rank_tol = SCALED_RANK_TOL;
                    match hinfsyn(&pb, &hinf) {
                        Ok(sol) => (pb, sol),
                        Err(_) => return Err(first.into()),
                    }
                }
                Err(_) => return Err(first.into()),
            }
        }
    };
    if opts.gamma_backoff > 1.0 {
        let sub = HinfOptions {
            gamma: Some(sol.gamma * opts.gamma_backoff),
            ..hinf.clone()
        };
        // The suboptimal design exists whenever the optimal one does (γ > γ_opt); should
        // it fail numerically, the optimal controller is kept.
        if let Ok(k) = hinfsyn(&pd, &sub) {
            sol = k;
        }
    }
    let closed_loop = plant.sys().lft(&sol.k)?;
    if !closed_loop.is_stable()? {
        return Err(Error::Argument {
            what: "K-step".into(),
            why: "the closed loop F_l(P, K) is not stable".into(),
        });
    }
    let frd = closed_loop.freqresp(&opts.freqs)?;
    let sweep = mu_sweep_frd(&frd, s)?;
    Ok((
        Iterate {
            k: sol.k,
            closed_loop,
            frd,
            sweep,
            dscales: d,
            rank_tol: hinf.assumptions.rank_tol,
        },
        sol.gamma,
    ))
}

/// μ-synthesis by D-K iteration (module docs: the method and its safeguards).
///
/// `structure` is the uncertainty structure of `M = F_l(P, K)`, the map from `w` (the first
/// `nw` inputs of P) to `z` (its first `nz` outputs): the uncertainty blocks and, for robust
/// performance, the performance block last. Returns the best controller seen with the whole
/// history.
///
/// # Errors
/// [`Error::Argument`] for bad options; [`Error::Dimension`] if the structure does not match
/// the plant's `w → z` partition; the K-step's error ([`Error::Hinf`]) if iteration 0 fails
/// (later failures stop the iteration and are reported in [`Musyn::stopped`]).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::GeneralizedPlant;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{musyn, BlockStructure, MusynOptions};
/// // P: one uncertainty channel (w₁ → z₁) and one performance channel (w₂ → z₂) around
/// // the plant 1/(s + 1) with control u and measurement y.
/// let a = dmatrix![-1.0];
/// let b = dmatrix![1.0, 1.0, 1.0];
/// let c = dmatrix![0.5; 1.0; 1.0];
/// let d = dmatrix![0.0, 0.0, 0.5; 0.0, 0.0, 0.1; 0.0, 1.0, 0.0];
/// let p = GeneralizedPlant::new(StateSpace::new(a, b, c, d)?, 1, 1)?;
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1]])?;
/// let w: Vec<f64> = (0..40).map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 39.0)).collect();
/// let r = musyn(&p, &s, &MusynOptions::new(w))?;
/// // Never worse than the D = I design, and the best iterate is the one returned.
/// assert!(r.mu_peak <= r.history[0].mu_peak);
/// assert_eq!(r.mu_peak, r.history[r.best_iteration].mu_peak);
/// assert_eq!(r.k, r.history[r.best_iteration].k);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[doc(alias = "dksyn")]
pub fn musyn(
    plant: &GeneralizedPlant,
    structure: &BlockStructure,
    opts: &MusynOptions,
) -> Result<Musyn> {
    check_options(opts)?;
    let (nz, nw) = structure.m_shape();
    if plant.nz() != nz || plant.nw() != nw {
        return Err(Error::Dimension {
            what: "generalized plant vs structure".into(),
            expected: format!("w → z of size {nz}×{nw} (the structure's M)"),
            found: format!("{}×{}", plant.nz(), plant.nw()),
        });
    }
    // Repeated scalars of size > 1 get scalar scalings d·I (see `scaling_structure`).
    let ds = scaling_structure(structure)?;
    let relaxed = ds != *structure;
    let d0 = match &opts.initial_dscales {
        None => DScales::identity(&ds)?,
        Some(fits) => initial(&ds, fits)?,
    };
    let (first, gamma0) = k_step(plant, structure, &ds, d0, opts)?;
    let mut history = vec![record(0, gamma0, &first, f64::NAN)];
    let mut best = first;
    let mut best_iteration = 0;
    let mut current_is_best = true;
    let mut since_improvement = 0;
    let mut extra_order = 0;
    let mut tried_from_best: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut stopped = format!("the iteration limit ({}) was reached", opts.max_iterations);
    for it in 1..=opts.max_iterations {
        // D-step: from the current iterate when it is the best; otherwise restart from the
        // best with a higher maximum order (the usual cause of divergence is a poor fit).
        if !current_is_best {
            extra_order += 1;
        }
        let mut dopt = opts.dscale.clone();
        dopt.max_order =
            (dopt.max_order + extra_order).min(opts.max_dscale_order.max(dopt.max_order));
        // A higher cap alone changes nothing when a low order already meets the tolerance:
        // the tolerance is halved as well, so the refit is more accurate, not just allowed to be.
        dopt.rel_tol /= f64::from(1u32 << extra_order.min(20));
        // A fitted scaling can make the K-step fail (a pole or zero of D̂ near the axis
        // breaks an assumption numerically); lower orders are then tried before giving up.
        let mut outcome = None;
        let mut why = String::new();
        loop {
            let fit = if relaxed {
                mu_sweep_frd(&best.frd, &ds).and_then(|sw| fit_dscales(&best.frd, &ds, &sw, &dopt))
            } else {
                fit_dscales(&best.frd, structure, &best.sweep, &dopt)
            };
            match fit {
                Ok(d) => {
                    // The same D orders from the same best iterate give the same K again.
                    let attempt = (best_iteration, d.orders.clone());
                    if tried_from_best.contains(&attempt) {
                        why = format!(
                            "the D-step repeated an earlier fit (orders {:?}) from iteration \
                             {best_iteration}",
                            d.orders
                        );
                        break;
                    }
                    tried_from_best.push(attempt);
                    let q = d.orders.iter().copied().max().unwrap_or(0);
                    let fitted = d.fitted_bound;
                    match k_step(plant, structure, &ds, d, opts) {
                        Ok(x) => {
                            outcome = Some((x, fitted));
                            break;
                        }
                        Err(e) => {
                            why = format!("the K-step with D-scales of order {q} failed: {e}")
                        }
                    }
                    if q == 0 {
                        break;
                    }
                    dopt.max_order = q - 1;
                }
                Err(e) => {
                    why = format!("the D-step failed: {e}");
                    break;
                }
            }
        }
        let Some(((next, gamma), fitted)) = outcome else {
            stopped = format!("iteration {it}: {why}");
            break;
        };

        history.push(record(it, gamma, &next, fitted));
        let mu = next.sweep.peak_upper();
        let best_mu = best.sweep.peak_upper();
        if mu < best_mu * (1.0 - opts.min_improvement) {
            since_improvement = 0;
        } else {
            since_improvement += 1;
        }
        current_is_best = mu < best_mu;
        if current_is_best {
            best = next;
            best_iteration = it;
        }
        if since_improvement >= opts.patience {
            stopped = format!(
                "peak μ did not improve by {} (relative) in {} iterations",
                opts.min_improvement, opts.patience
            );
            break;
        }
    }
    Ok(Musyn {
        mu_peak: best.sweep.peak_upper(),
        k: best.k,
        closed_loop: best.closed_loop,
        best_iteration,
        sweep: best.sweep,
        dscales: best.dscales,
        history,
        stopped,
    })
}

/// The user's initial scalings, checked: one SISO system per block, each stable with a stable
/// inverse (a D-scale and its inverse both enter the scaled plant).
fn initial(structure: &BlockStructure, fits: &[StateSpace]) -> Result<DScales> {
    let bad = |why: String| Error::Argument {
        what: "MusynOptions::initial_dscales".into(),
        why,
    };
    if fits.len() != structure.len() {
        return Err(bad(format!(
            "{} scalings for {} blocks",
            fits.len(),
            structure.len()
        )));
    }
    for (i, f) in fits.iter().enumerate() {
        if f.nu() != 1 || f.ny() != 1 || f.time().is_discrete() {
            return Err(bad(format!(
                "scaling {i} is not a continuous-time SISO system"
            )));
        }
        let inv = f
            .inv()
            .map_err(|e| bad(format!("scaling {i} is not invertible: {e}")))?;
        if !f.is_stable()? || !inv.is_stable()? {
            return Err(bad(format!(
                "scaling {i} must be stable and minimum phase (its inverse enters the plant)"
            )));
        }
    }
    Ok(DScales {
        orders: fits.iter().map(StateSpace::nx).collect(),
        fits: fits.to_vec(),
        fitted_bound: f64::NAN,
        pointwise_peak: f64::NAN,
        tried: Vec::new(),
    })
}

fn record(iteration: usize, gamma: f64, x: &Iterate, d_fitted_bound: f64) -> DkIteration {
    DkIteration {
        iteration,
        gamma,
        mu_peak: x.sweep.peak_upper(),
        mu_peak_freq: x.sweep.peak_freq(),
        mu_lower_peak: x.sweep.peak_lower(),
        d_orders: x.dscales.orders.clone(),
        d_fitted_bound,
        k_order: x.k.nx(),
        k: x.k.clone(),
        rank_tol: x.rank_tol,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;
    use robctl_lti::StateSpace;

    /// The plant of the `musyn` doc example: uncertainty and performance channels around
    /// 1/(s + 1).
    fn plant() -> GeneralizedPlant {
        let sys = StateSpace::new(
            dmatrix![-1.0],
            dmatrix![1.0, 1.0, 1.0],
            dmatrix![0.5; 1.0; 1.0],
            dmatrix![0.0, 0.0, 0.5; 0.0, 0.0, 0.1; 0.0, 1.0, 0.0],
        )
        .unwrap();
        GeneralizedPlant::new(sys, 1, 1).unwrap()
    }

    fn grid() -> Vec<f64> {
        (0..40)
            .map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 39.0))
            .collect()
    }

    #[test]
    fn bad_options_and_structures_are_named() {
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
        let mut o = MusynOptions::new(grid());
        o.gamma_backoff = 0.9;
        let e = musyn(&plant(), &s, &o).unwrap_err().to_string();
        assert!(e.contains("gamma_backoff"), "{e}");
        let o = MusynOptions::new(vec![1.0]);
        assert!(musyn(&plant(), &s, &o).is_err());
        let o = MusynOptions::new(vec![1.0, 0.5]);
        assert!(musyn(&plant(), &s, &o).is_err());
        // Three blocks for a 2 × 2 M.
        let s3 = BlockStructure::from_blk(&[[1, 1], [1, 1], [1, 1]]).unwrap();
        assert!(matches!(
            musyn(&plant(), &s3, &MusynOptions::new(grid())),
            Err(Error::Dimension { .. })
        ));
    }

    #[test]
    fn history_is_consistent_and_the_best_is_returned() {
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
        let mut o = MusynOptions::new(grid());
        o.gamma_backoff = 1.03;
        let r = musyn(&plant(), &s, &o).unwrap();
        assert_eq!(r.history[0].iteration, 0);
        assert_eq!(r.history[0].d_orders, vec![0, 0]);
        for h in &r.history {
            // A scaled H∞ norm bounds μ on the grid; the K-step's γ is that norm.
            assert!(h.mu_peak <= h.gamma * (1.0 + 1e-6), "{h:?}");
            assert!(h.mu_lower_peak <= h.mu_peak * (1.0 + 1e-9));
        }
        let best = r
            .history
            .iter()
            .map(|h| h.mu_peak)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(r.mu_peak, best);
        assert!(r.closed_loop.is_stable().unwrap());
        // The returned closed loop is F_l(P, K) of the returned K.
        let cl = plant().sys().lft(&r.k).unwrap();
        let w = [0.3, 3.0];
        let a = cl.freqresp(&w).unwrap();
        let b = r.closed_loop.freqresp(&w).unwrap();
        for (x, y) in a.responses().iter().zip(b.responses()) {
            assert!((x - y).norm() <= 1e-10 * (1.0 + x.norm()));
        }
    }
}

#[cfg(test)]
mod rank_retry_tests {
    use super::*;
    use nalgebra::dmatrix;
    use robctl_lti::StateSpace;

    /// `z₁ = ½·s/(s + 1000)·w₂`, `z₂ = x₂ + 0.1u`, `y = w₁ + s/(s + 1000)·w₂ + x₂` with
    /// `ẋ₂ = −x₂ + u`: at `s = 0` only `w₁` reaches `y` and `z₁` vanishes (like the quarter
    /// car's accelerations), so a scaling `d₁ = (s + 1)/(s + ε)` (stable, minimum phase) puts
    /// a zero of the scaled `w → y` at `−ε`, `ε/1000` from the axis relative to the pencil's
    /// scale (ε = 10⁻⁷ below), while its large gain at `s = 0` meets no signal in `z₁`.
    fn plant() -> GeneralizedPlant {
        let sys = StateSpace::new(
            dmatrix![-1000.0, 0.0; 0.0, -1.0],
            dmatrix![0.0, 1000.0, 0.0; 0.0, 0.0, 1.0],
            dmatrix![-0.5, 0.0; 0.0, 1.0; -1.0, 1.0],
            dmatrix![0.0, 0.5, 0.0; 0.0, 0.0, 0.1; 1.0, 1.0, 0.0],
        )
        .unwrap();
        GeneralizedPlant::new(sys, 1, 1).unwrap()
    }

    fn scales(eps: f64) -> DScales {
        let d1 = StateSpace::new(
            dmatrix![-eps],
            dmatrix![1.0],
            dmatrix![1.0 - eps],
            dmatrix![1.0],
        )
        .unwrap();
        DScales {
            fits: vec![d1, StateSpace::gain(dmatrix![1.0]).unwrap()],
            orders: vec![1, 0],
            fitted_bound: f64::NAN,
            pointwise_peak: f64::NAN,
            tried: Vec::new(),
        }
    }

    #[test]
    fn a_scaling_root_near_the_origin_is_not_taken_for_an_axis_zero() {
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
        let mut o = MusynOptions::new(
            (0..40)
                .map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 39.0))
                .collect(),
        );
        o.gamma_backoff = 1.03;
        // An ordinary root: the user's tolerance.
        let (x, _) = k_step(&plant(), &s, &s, scales(0.5), &o).unwrap();
        assert_eq!(x.rank_tol, o.hinf.assumptions.rank_tol);
        // A root at 1e-7: hinfsyn alone refuses the scaled plant (A4) ...
        let scaled = scale_plant(&plant(), &s, &scales(1e-7).fits).unwrap();
        let e = hinfsyn(&balanced(&scaled).unwrap(), &o.hinf).unwrap_err();
        assert!(e.to_string().contains("A4"), "{e}");
        // ... the K-step retries at the rounding level, and the loop it returns is stable.
        let (x, gamma) = k_step(&plant(), &s, &s, scales(1e-7), &o).unwrap();
        assert_eq!(x.rank_tol, SCALED_RANK_TOL);
        assert!(x.closed_loop.is_stable().unwrap());
        assert!(x.sweep.peak_upper() <= gamma * (1.0 + 1e-6));
    }
}
