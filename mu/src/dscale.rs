//! D-scales of the D-K iteration: the pointwise scalings of a μ sweep, their fit by stable,
//! minimum-phase transfer functions, and the D-scaled generalized plant.
//!
//! References: K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), §11.5
//! (D-K iteration: "fit the magnitude of each dᵢ(ω) by a stable minimum-phase dᵢ(s)") and
//! G. Balas et al., *Robust Control Toolbox* (`musyn`, `fitmagfrd`): the order of each fit is
//! chosen by the μ bound it reaches, not by the fit error of the magnitude alone.
//!
//! Only scalar scalings are fitted: a full block Δᵢ commutes with dᵢ·I, and a 1×1 repeated
//! scalar with any dᵢ. The last block's scaling is normalized to 1 (μ is invariant under a
//! common factor), so it carries no states. Repeated scalars of size k > 1 (whose scalings
//! are k×k matrices) are not supported by the fit and return [`Error::NotImplemented`].

use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_hinf::GeneralizedPlant;
use robctl_lti::{Frd, StateSpace, append};
use robctl_sysid::magfit::{MagFitMode, MagFitOptions, fit_magnitude};

use crate::mussv::MuBounds;
use crate::structure::{Block, BlockStructure};
use crate::sweep::MuSweep;
use crate::{Error, Result};

/// Options of the D-scale fit ([`fit_dscales`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DScaleOptions {
    /// The largest order tried for each scaling (default 4).
    pub max_order: usize,
    /// Accept the lowest order whose fit error in the μ sense,
    /// `max_ω (σ̄(D̂ M D̂⁻¹) − μ̄(ω)) / max_ω μ̄(ω)`, is at most this (default 0.01): the fitted
    /// scalings must give nearly the pointwise bound at every frequency, not only at the peak,
    /// because the next controller moves the peak. If no order reaches it, the order with the
    /// smallest error.
    pub rel_tol: f64,
    /// The fit's weight at ω is `(μ̄(ω)/max μ̄)^weight_power` (default 2): the scalings matter
    /// where μ is near its peak and hardly at all where it is small.
    pub weight_power: f64,
    /// Reweighted refits per order towards the minimax goal (default 4; module docs).
    pub refits: usize,
    /// [`MagFitOptions::vector_fitting_start`] of the fits (default false). The scalings are
    /// smooth and of low order, where the build-up start rarely stops short; with the second
    /// start, D-K on Skogestad's distillation column from D = I ended at peak μ 1.0131 after
    /// 10 iterations instead of 1.0119, and the quarter car's designs became more aggressive
    /// (measured 2026-12-24). D-K's path depends on every fit, so the default keeps it.
    pub vector_fitting_start: bool,
}

impl Default for DScaleOptions {
    fn default() -> Self {
        DScaleOptions {
            max_order: 4,
            rel_tol: 0.01,
            weight_power: 2.0,
            refits: 4,
            vector_fitting_start: false,
        }
    }
}

/// The fitted scalings of one D-step.
#[derive(Clone, Debug)]
pub struct DScales {
    /// One SISO, stable, minimum-phase `dᵢ(s)` per block (the last is the constant 1).
    pub fits: Vec<StateSpace>,
    /// The order of each fit.
    pub orders: Vec<usize>,
    /// `max_ω σ̄(D̂(jω) M(jω) D̂(jω)⁻¹)` on the grid with the fitted scalings: the H∞ norm of the
    /// scaled closed loop there, so the next K-step's γ is at most this.
    pub fitted_bound: f64,
    /// `max_ω μ̄(ω)`, the peak of the pointwise upper bound the fit approximates.
    pub pointwise_peak: f64,
    /// Each common order tried and its fit error in the μ sense,
    /// `max_ω (σ̄(D̂ M D̂⁻¹) − μ̄(ω)) / max_ω μ̄(ω)`.
    pub tried: Vec<(usize, f64)>,
}

impl DScales {
    /// The identity scalings (iteration 0 of D-K), one per block of `structure`.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{BlockStructure, DScales};
    /// let s = BlockStructure::from_blk(&[[1, 0], [1, 2]])?;
    /// let d = DScales::identity(&s)?;
    /// assert_eq!(d.orders, vec![0, 0]);
    /// assert_eq!(d.fits[0].d()[(0, 0)], 1.0);
    /// # Ok::<(), robctl_mu::Error>(())
    /// ```
    pub fn identity(structure: &BlockStructure) -> Result<Self> {
        let one = constant(1.0)?;
        Ok(DScales {
            fits: vec![one; structure.len()],
            orders: vec![0; structure.len()],
            fitted_bound: f64::NAN,
            pointwise_peak: f64::NAN,
            tried: Vec::new(),
        })
    }

    /// The sum of the orders (the states the scalings add to the plant, counting `dᵢ` and
    /// `dᵢ⁻¹` once each per channel of the block).
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{BlockStructure, DScales};
    /// let s = BlockStructure::from_blk(&[[1, 0], [1, 2]])?;
    /// assert_eq!(DScales::identity(&s)?.total_order(), 0);
    /// # Ok::<(), robctl_mu::Error>(())
    /// ```
    pub fn total_order(&self) -> usize {
        self.orders.iter().sum()
    }
}

/// The SISO constant `g`.
fn constant(g: f64) -> Result<StateSpace> {
    Ok(StateSpace::gain(DMatrix::from_element(1, 1, g))?)
}

/// Offsets of the blocks in M's rows (by the blocks' column counts) and columns (by rows).
fn offsets(s: &BlockStructure) -> (Vec<usize>, Vec<usize>) {
    let mut r = vec![0];
    let mut c = vec![0];
    for b in s.blocks() {
        let (rows, cols) = b.shape();
        r.push(r[r.len() - 1] + cols);
        c.push(c[c.len() - 1] + rows);
    }
    (r, c)
}

fn check_scalar_scalings(s: &BlockStructure) -> Result<()> {
    for (i, b) in s.blocks().iter().enumerate() {
        if let Block::RepeatedComplex(k) | Block::RepeatedReal(k) = *b {
            if k > 1 {
                return Err(Error::NotImplemented(format!(
                    "D-scale fitting for block {i}, a repeated scalar of size {k} (its scaling \
                     is a {k}×{k} matrix); only full blocks and 1×1 scalars are supported"
                )));
            }
        }
    }
    Ok(())
}

/// The scalar scalings `dᵢ > 0` of a [`MuBounds`] (one per block, the last normalized to 1).
///
/// # Errors
/// [`Error::NotImplemented`] for a repeated scalar block of size > 1; [`Error::Dimension`] if
/// the bounds' scaling does not fit `structure`.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_mu::{block_scalings, mussv, BlockStructure, Complex64};
/// let c = |x: f64| Complex64::new(x, 0.0);
/// let m = dmatrix![c(1.0), c(4.0); c(0.25), c(1.0)];
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1]])?;
/// let d = block_scalings(&s, &mussv(&m, &s)?)?;
/// // The optimal d₁/d₂ balances |m₁₂| d₁/d₂ = |m₂₁| d₂/d₁: d₁/d₂ = 1/4.
/// assert!((d[0] / d[1] - 0.25).abs() < 1e-4 && d[1] == 1.0);
/// # Ok::<(), robctl_mu::Error>(())
/// ```
pub fn block_scalings(structure: &BlockStructure, bounds: &MuBounds) -> Result<Vec<f64>> {
    check_scalar_scalings(structure)?;
    let (r, _) = offsets(structure);
    let n = r[r.len() - 1];
    if bounds.d.nrows() != n || bounds.d.ncols() != n {
        return Err(Error::Dimension {
            what: "MuBounds::d".into(),
            expected: format!("{n}×{n}"),
            found: format!("{}×{}", bounds.d.nrows(), bounds.d.ncols()),
        });
    }
    let raw: Vec<f64> = (0..structure.len())
        .map(|i| bounds.d[(r[i], r[i])].norm())
        .collect();
    let last = raw[raw.len() - 1];
    Ok(raw
        .iter()
        .map(|&x| {
            let v = x / last;
            if v.is_finite() && v > 0.0 { v } else { 1.0 }
        })
        .collect())
}

/// `σ̄(D̂ M D̂⁻¹)` with the scalar scalings `d[i]` (complex) of each block.
fn scaled_sigma(m: &DMatrix<Complex64>, d: &[Complex64], r: &[usize], c: &[usize]) -> f64 {
    let mut x = m.clone();
    for i in 0..d.len() {
        for row in r[i]..r[i + 1] {
            for col in 0..x.ncols() {
                x[(row, col)] *= d[i];
            }
        }
        let inv = Complex64::new(1.0, 0.0) / d[i];
        for col in c[i]..c[i + 1] {
            for row in 0..x.nrows() {
                x[(row, col)] *= inv;
            }
        }
    }
    x.singular_values().max()
}

/// The peak over the grid of `σ̄(D̂(jω) M(jω) D̂(jω)⁻¹)` for the scalings `fits`.
///
/// # Errors
/// [`Error::Dimension`] if `fits` has not one SISO system per block or `m` does not fit the
/// structure; the frequency-response errors of `robctl-lti`.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{scaled_bound, BlockStructure, DScales};
/// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 0.0], dmatrix![1.0; 0.0],
///                         dmatrix![0.0, 0.0; 0.0, 0.0])?;
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1]])?;
/// let frd = g.freqresp(&[0.1, 1.0])?;
/// // With D = I the bound is the H∞ norm on the grid: |1/(0.1j + 1)|.
/// let b = scaled_bound(&frd, &s, &DScales::identity(&s)?.fits)?;
/// assert!((b - 1.0 / 1.01f64.sqrt()).abs() < 1e-12);
/// # Ok::<(), robctl_mu::Error>(())
/// ```
pub fn scaled_bound(m: &Frd, structure: &BlockStructure, fits: &[StateSpace]) -> Result<f64> {
    Ok(scaled_sigmas(m, structure, fits)?
        .into_iter()
        .fold(0.0, f64::max))
}

/// `σ̄(D̂(jω) M(jω) D̂(jω)⁻¹)` at each frequency of `m`.
fn scaled_sigmas(m: &Frd, structure: &BlockStructure, fits: &[StateSpace]) -> Result<Vec<f64>> {
    check_fits(structure, fits)?;
    let (r, c) = offsets(structure);
    let resp: Vec<Vec<Complex64>> = fits
        .iter()
        .map(|f| {
            f.freqresp(m.freqs())
                .map(|fr| fr.responses().iter().map(|x| x[(0, 0)]).collect())
        })
        .collect::<std::result::Result<_, _>>()?;
    let mut out = Vec::with_capacity(m.len());
    for (k, mk) in m.responses().iter().enumerate() {
        structure.check(mk)?;
        let d: Vec<Complex64> = resp.iter().map(|v| v[k]).collect();
        out.push(scaled_sigma(mk, &d, &r, &c));
    }
    Ok(out)
}

fn check_fits(structure: &BlockStructure, fits: &[StateSpace]) -> Result<()> {
    if fits.len() != structure.len() || fits.iter().any(|f| f.nu() != 1 || f.ny() != 1) {
        return Err(Error::Dimension {
            what: "D-scale fits".into(),
            expected: format!("{} SISO systems (one per block)", structure.len()),
            found: format!(
                "{} systems of sizes {:?}",
                fits.len(),
                fits.iter().map(|f| (f.ny(), f.nu())).collect::<Vec<_>>()
            ),
        });
    }
    Ok(())
}

/// A stable, minimum-phase fit of order `q` to `mag` (weighted log-magnitude least squares);
/// order 0 is the weighted geometric mean.
fn fit_one(w: &[f64], mag: &[f64], weights: &[f64], q: usize, vf: bool) -> Result<StateSpace> {
    if q == 0 {
        let (s, sw) = mag
            .iter()
            .zip(weights)
            .fold((0.0, 0.0), |(s, sw), (&m, &wt)| (s + wt * m.ln(), sw + wt));
        let g = if sw > 0.0 { (s / sw).exp() } else { 1.0 };
        return constant(g);
    }
    let mut opt = MagFitOptions::new(q);
    opt.mode = MagFitMode::Fit;
    opt.weights = Some(weights.to_vec());
    opt.vector_fitting_start = vf;
    Ok(fit_magnitude(w, mag, &opt)?.sys)
}

/// The D-step: fits the pointwise scalings of `sweep` (the μ sweep of the closed loop `m`) by
/// stable, minimum-phase transfer functions, choosing their order by the bound they reach.
///
/// For each common order q = 0, 1, …, `max_order`, every block's `|dᵢ(ω)|` is fitted in
/// weighted log magnitude (weights `(μ̄(ω)/max μ̄)^p`, then reweighted `refits` times where
/// the fitted scalings fall short), and the fit error in the μ sense,
/// `max_ω (σ̄(D̂ M D̂⁻¹) − μ̄(ω)) / max μ̄`, is evaluated on the grid. The lowest order with
/// an error ≤ `rel_tol` is returned, or else the order with the smallest error.
///
/// # Errors
/// [`Error::NotImplemented`] for repeated scalar blocks of size > 1; [`Error::Dimension`] if
/// the sweep and `m` differ in length; [`Error::Argument`] for bad options; the fit's errors.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{fit_dscales, mu_sweep_frd, BlockStructure, DScaleOptions};
/// // Off-diagonal coupling that varies with frequency: the optimal d₁/d₂ varies too.
/// let g = StateSpace::new(dmatrix![-1.0, 0.0; 0.0, -10.0], dmatrix![1.0, 0.0; 0.0, 1.0],
///                         dmatrix![0.0, 1.0; 10.0, 0.0], dmatrix![0.1, 0.0; 0.0, 0.1])?;
/// let w: Vec<f64> = (0..60).map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 59.0)).collect();
/// let m = g.freqresp(&w)?;
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1]])?;
/// let sw = mu_sweep_frd(&m, &s)?;
/// let d = fit_dscales(&m, &s, &sw, &DScaleOptions::default())?;
/// assert!(d.fitted_bound >= d.pointwise_peak * (1.0 - 1e-9));
/// assert!(d.fitted_bound <= d.pointwise_peak * 1.05);
/// assert!(d.fits.iter().all(|f| f.is_stable().unwrap()));
/// # Ok::<(), robctl_mu::Error>(())
/// ```
pub fn fit_dscales(
    m: &Frd,
    structure: &BlockStructure,
    sweep: &MuSweep,
    opts: &DScaleOptions,
) -> Result<DScales> {
    check_scalar_scalings(structure)?;
    if !(opts.rel_tol >= 0.0 && opts.weight_power >= 0.0 && opts.weight_power.is_finite()) {
        return Err(Error::Argument {
            what: "DScaleOptions".into(),
            why: format!(
                "rel_tol ({}) and weight_power ({}) must be finite and ≥ 0",
                opts.rel_tol, opts.weight_power
            ),
        });
    }
    if sweep.bounds.len() != m.len() || sweep.freqs.as_slice() != m.freqs() {
        return Err(Error::Dimension {
            what: "μ sweep vs closed-loop response".into(),
            expected: format!("{} frequencies, the same grid", m.len()),
            found: format!("{} frequencies", sweep.bounds.len()),
        });
    }
    let w = m.freqs();
    let nb = structure.len();
    let mut mags = vec![Vec::with_capacity(w.len()); nb];
    for b in &sweep.bounds {
        for (i, d) in block_scalings(structure, b)?.into_iter().enumerate() {
            mags[i].push(d);
        }
    }
    let peak = sweep.peak_upper();
    let weights: Vec<f64> = sweep
        .bounds
        .iter()
        .map(|b| (b.upper / peak).powf(opts.weight_power).max(1e-6))
        .collect();
    let one = constant(1.0)?;
    let mut tried = Vec::new();
    let mut best: Option<(f64, f64, usize, Vec<StateSpace>)> = None;
    let mu: Vec<f64> = sweep.bounds.iter().map(|b| b.upper).collect();
    let tol = opts.rel_tol.max(1e-6);
    for q in 0..=opts.max_order {
        // The fit error in the μ sense: e = max_ω (σ̄(D̂ M D̂⁻¹) − μ̄(ω))/max μ̄. Reweighting
        // (Lawson style) towards the minimax goal: where the excess is large the weight
        // grows by (1 + excess/tol), so the next fit follows d(ω) more closely there.
        let mut wq = weights.clone();
        let rounds = if q == 0 { 1 } else { 1 + opts.refits };
        let mut best_q: Option<f64> = None;
        for _ in 0..rounds {
            let mut fits = Vec::with_capacity(nb);
            let mut failed = false;
            for (i, mag) in mags.iter().enumerate() {
                if i + 1 == nb {
                    fits.push(one.clone());
                    continue;
                }
                match fit_one(w, mag, &wq, q, opts.vector_fitting_start) {
                    Ok(f) => fits.push(f),
                    // A failed fit of one order (too few points, no convergence) is not
                    // fatal: the other orders are still tried.
                    Err(_) => {
                        failed = true;
                        break;
                    }
                }
            }
            if failed {
                break;
            }
            let sig = scaled_sigmas(m, structure, &fits)?;
            let excess: Vec<f64> = sig.iter().zip(&mu).map(|(s, u)| (s - u) / peak).collect();
            let e = excess.iter().copied().fold(0.0, f64::max);
            let bound = sig.iter().copied().fold(0.0, f64::max);
            best_q = Some(best_q.map_or(e, |b: f64| b.min(e)));
            if best.as_ref().is_none_or(|(be, _, _, _)| e < *be) {
                best = Some((e, bound, q, fits));
            }
            if e <= tol {
                break;
            }
            for (wk, x) in wq.iter_mut().zip(&excess) {
                *wk *= 1.0 + x.max(0.0) / tol;
            }
        }
        if let Some(e) = best_q {
            tried.push((q, e));
            if e <= tol {
                break;
            }
        }
    }
    let (_, fitted_bound, q, fits) = best.ok_or_else(|| Error::Argument {
        what: "D-scale fit".into(),
        why: format!("no order in 0..={} could be fitted", opts.max_order),
    })?;
    let mut orders = vec![q; nb];
    orders[nb - 1] = 0;
    Ok(DScales {
        fits,
        orders,
        fitted_bound,
        pointwise_peak: peak,
        tried,
    })
}

/// The D-scaled generalized plant `diag(D̂_L, I) P diag(D̂_R⁻¹, I)` of the K-step: `D̂_L` acts on
/// `z` (block i: `dᵢ(s)·I` over the block's columns), `D̂_R⁻¹` on `w` (`dᵢ(s)⁻¹·I` over its
/// rows); the measurements and controls are untouched. Constant scalings add no states.
///
/// # Errors
/// [`Error::Dimension`] if the structure does not match `P`'s `w`/`z` partition or `fits` has
/// not one SISO system per block; [`Error::Argument`] if a scaling is not invertible; the
/// algebra's errors.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::GeneralizedPlant;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{scale_plant, BlockStructure, DScales};
/// let sys = StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 0.0, 1.0],
///                           dmatrix![1.0; 0.0; 1.0],
///                           dmatrix![0.0, 0.0, 0.0; 0.0, 0.0, 1.0; 0.0, 1.0, 0.0])?;
/// let p = GeneralizedPlant::new(sys, 1, 1)?;
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1]])?;
/// let mut d = DScales::identity(&s)?;
/// d.fits[0] = StateSpace::gain(dmatrix![2.0])?;
/// let pd = scale_plant(&p, &s, &d.fits)?;
/// // z₁ is scaled by 2 and w₁ by 1/2.
/// assert_eq!(pd.sys().c()[(0, 0)], 2.0);
/// assert_eq!(pd.sys().b()[(0, 0)], 0.5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn scale_plant(
    plant: &GeneralizedPlant,
    structure: &BlockStructure,
    fits: &[StateSpace],
) -> Result<GeneralizedPlant> {
    check_fits(structure, fits)?;
    let (nz, nw) = structure.m_shape();
    if plant.nz() != nz || plant.nw() != nw {
        return Err(Error::Dimension {
            what: "generalized plant vs structure".into(),
            expected: format!("w → z of size {nz}×{nw} (the structure's M)"),
            found: format!("{}×{}", plant.nz(), plant.nw()),
        });
    }
    let mut left = Vec::new();
    let mut right = Vec::new();
    for (b, f) in structure.blocks().iter().zip(fits) {
        let (rows, cols) = b.shape();
        let inv = f.inv().map_err(|e| Error::Argument {
            what: "D-scale".into(),
            why: format!("not invertible (needs a nonzero D term): {e}"),
        })?;
        for _ in 0..cols {
            left.push(f.clone());
        }
        for _ in 0..rows {
            right.push(inv.clone());
        }
    }
    left.push(StateSpace::gain(DMatrix::identity(
        plant.nmeas(),
        plant.nmeas(),
    ))?);
    right.push(StateSpace::gain(DMatrix::identity(
        plant.ncon(),
        plant.ncon(),
    ))?);
    let l = append(&left.iter().collect::<Vec<_>>())?;
    let r = append(&right.iter().collect::<Vec<_>>())?;
    let sys = (&(&l * plant.sys())? * &r)?;
    Ok(GeneralizedPlant::new(sys, plant.nmeas(), plant.ncon())?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::mu_sweep_frd;
    use nalgebra::dmatrix;

    fn grid() -> Vec<f64> {
        (0..80)
            .map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 79.0))
            .collect()
    }

    /// `M(s) = D(s)⁻¹ N D(s)` with `N` constant and `D = diag(d(s), 1)`: μ(M(jω)) = μ(N) at
    /// every ω (μ is invariant under the structure's scalings), and the pointwise optimal
    /// scaling is `d(jω)` times N's. A fit of order ≥ 1 can therefore make the scaled bound
    /// meet the pointwise one; order 0 cannot (|d| varies by 20 dB).
    #[test]
    fn a_known_dynamic_scaling_is_recovered() {
        let n = StateSpace::gain(dmatrix![0.3, 2.0; 0.05, 0.4]).unwrap();
        // d(s) = (s + 1)/(s + 10): stable, minimum phase, 0.1 at dc, 1 at ∞.
        let d = StateSpace::new(
            dmatrix![-10.0],
            dmatrix![1.0],
            dmatrix![-9.0],
            dmatrix![1.0],
        )
        .unwrap();
        let d_inv = d.inv().unwrap();
        let one = constant(1.0).unwrap();
        let left = append(&[&d_inv, &one]).unwrap();
        let right = append(&[&d, &one]).unwrap();
        let m = (&(&left * &n).unwrap() * &right).unwrap();
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
        let frd = m.freqresp(&grid()).unwrap();
        let sw = mu_sweep_frd(&frd, &s).unwrap();
        let fit = fit_dscales(&frd, &s, &sw, &DScaleOptions::default()).unwrap();
        // The order-0 attempt is far off; the accepted fit meets the 1 % criterion.
        let e0 = fit.tried.iter().find(|t| t.0 == 0).map(|t| t.1).unwrap();
        assert!(e0 > 0.05, "order 0 should not fit: {e0}");
        assert!(fit.orders[0] >= 1 && fit.orders[1] == 0, "{:?}", fit.orders);
        assert!(fit.fitted_bound <= fit.pointwise_peak * 1.01);
        assert!(fit.fitted_bound >= fit.pointwise_peak * (1.0 - 1e-9));
        assert!(fit.fits.iter().all(|f| f.is_stable().unwrap()));
        // The fitted bound is what scaled_bound reports for the same fits.
        let b = scaled_bound(&frd, &s, &fit.fits).unwrap();
        assert!((b - fit.fitted_bound).abs() <= 1e-12 * b);
    }

    #[test]
    fn identity_scalings_leave_the_plant_unchanged() {
        let p = StateSpace::new(
            dmatrix![-1.0, 0.5; 0.0, -2.0],
            dmatrix![1.0, 0.0, 1.0; 0.0, 1.0, 0.5],
            dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0],
            dmatrix![0.0, 0.0, 1.0; 0.0, 0.0, 0.0; 0.0, 1.0, 0.0],
        )
        .unwrap();
        let gp = GeneralizedPlant::new(p, 1, 1).unwrap();
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
        let id = DScales::identity(&s).unwrap();
        let scaled = scale_plant(&gp, &s, &id.fits).unwrap();
        let w = [0.1, 1.0, 10.0];
        let a = gp.sys().freqresp(&w).unwrap();
        let b = scaled.sys().freqresp(&w).unwrap();
        for (x, y) in a.responses().iter().zip(b.responses()) {
            assert!((x - y).norm() <= 1e-14 * x.norm());
        }
    }

    #[test]
    fn wrong_fits_and_options_are_rejected() {
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
        let frd = StateSpace::gain(dmatrix![0.3, 2.0; 0.05, 0.4])
            .unwrap()
            .freqresp(&grid())
            .unwrap();
        // One fit for two blocks.
        assert!(scaled_bound(&frd, &s, &[constant(1.0).unwrap()]).is_err());
        let sw = mu_sweep_frd(&frd, &s).unwrap();
        let bad = DScaleOptions {
            rel_tol: -1.0,
            ..DScaleOptions::default()
        };
        assert!(fit_dscales(&frd, &s, &sw, &bad).is_err());
        // Repeated scalars of size 2 are not fitted.
        let rep = BlockStructure::from_blk(&[[2, 0], [1, 1]]).unwrap();
        let m3 = StateSpace::gain(DMatrix::identity(3, 3) * 0.5)
            .unwrap()
            .freqresp(&grid())
            .unwrap();
        let sw3 = mu_sweep_frd(&m3, &rep).unwrap();
        assert!(matches!(
            fit_dscales(&m3, &rep, &sw3, &DScaleOptions::default()),
            Err(Error::NotImplemented(_))
        ));
    }
}
