//! Both bounds of μ together, as MATLAB's `mussv`.
//!
//! References: those of [`crate::upper`] and [`crate::lower`]. Special cases exact: a single
//! full block gives μ = σ̄(M) (D = I, Δ from the top singular pair); a single repeated complex
//! scalar gives μ = ρ(M) (the upper bound inf_D σ̄(DMD⁻¹) = ρ(M), approached by the optimizer;
//! the lower bound is exactly ρ(M) with Δ = I/λ); for ≤ 3 full complex blocks the D bound is
//! μ (Doyle 1982) and the power iteration meets it.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::Result;
use crate::lower::{
    MuLower, POWER_ITERS, POWER_TOL, from_power, lower_with_start, mixed, power, power_starts,
    sigma_max, trivial,
};
use crate::structure::BlockStructure;
#[cfg(doc)]
use crate::upper::mu_upper;
use crate::upper::{MuUpper, scalar_scalings, upper_at, upper_from};

/// Upper and lower bounds of μ with their certificates.
#[derive(Debug, Clone)]
pub struct MuBounds {
    /// Upper bound σ̄(d M d_right⁻¹) (evaluated at the returned scalings).
    pub upper: f64,
    /// Lower bound 1/σ̄(Δ) (0 when no Δ was found: M = 0, or no real value destabilizes).
    pub lower: f64,
    /// Left D scaling of the upper bound.
    pub d: DMatrix<Complex64>,
    /// Right D scaling (= `d` for square blocks).
    pub d_right: DMatrix<Complex64>,
    /// G scaling of the mixed upper bound (see [`MuUpper::g`]); `None` for complex structures.
    pub g: Option<DMatrix<Complex64>>,
    /// The destabilizing Δ of the lower bound (real on the real blocks).
    pub delta: Option<DMatrix<Complex64>>,
    /// σ_min(I − MΔ)/(1 + σ̄(M)σ̄(Δ)) (1 for the trivial Δ = 0).
    pub det_check: f64,
}

/// Options of [`mussv_with`].
#[derive(Debug, Clone, Copy)]
pub struct MussvOptions<'a> {
    /// Bounds at a nearby point (e.g. the previous frequency of a sweep): their scaling and
    /// the lower bound's Δ seed the iterations. The result does not depend on it beyond the
    /// optimizer tolerances.
    pub warm_start: Option<&'a MuBounds>,
    /// Seeded random restarts of the lower-bound power iteration (default 4).
    pub restarts: usize,
}

impl Default for MussvOptions<'_> {
    fn default() -> Self {
        Self {
            warm_start: None,
            restarts: 4,
        }
    }
}

/// Relative gap under which the bounds are taken as met and the optimizer is skipped: the
/// upper bound is then μ to this accuracy.
const MET: f64 = 1e-9;
/// First convergence level of the power iteration, tightened to [`POWER_TOL`] only when the
/// bounds do not meet at it.
const COARSE_TOL: f64 = 1e-6;

/// Both μ bounds of `m` for `structure`.
///
/// With repeated real blocks the upper bound is the mixed D,G bound ([`mu_upper`]) and the
/// lower bound is [`mu_lower`](crate::mu_lower)'s mixed search (Δ real on the real blocks, certified; it can
/// fall below μ when the worst real values are interior to the box, and is 0 when no real
/// value destabilizes, as real μ often is for complex M without complex blocks).
///
/// # Errors
/// As [`mu_upper`]: `m` must fit the structure and be finite.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use robctl_mu::{mussv, BlockStructure, Complex64};
/// let m = DMatrix::from_fn(4, 4, |i, j| Complex64::new((i * 3 + j) as f64 % 5.0 - 2.0, (i + j) as f64 % 3.0));
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1], [2, 2]]).unwrap();
/// let b = mussv(&m, &s).unwrap();
/// // Three full blocks: the bound is exact and the two bounds meet.
/// assert!(b.lower <= b.upper * (1.0 + 1e-12));
/// assert!((b.upper - b.lower) / b.upper < 1e-4);
/// assert!(b.det_check < 1e-10);
/// ```
pub fn mussv(m: &DMatrix<Complex64>, structure: &BlockStructure) -> Result<MuBounds> {
    mussv_with(m, structure, &MussvOptions::default())
}

/// [`mussv`] with options (a warm start, the number of restarts).
///
/// Method: for complex structures, first the vector power iteration of Packard–Doyle (two
/// matrix–vector products a step) from the top singular direction of M (or of the warm
/// start's scaled matrix) and seeded restarts; each converged point gives a certified lower
/// bound (Δ from the aligned vectors, the eigenvalue of MΔ polished) and, when every block's
/// scaling is a scalar, the scaling dᵢ² = ‖wᵢ‖/‖aᵢ‖ read off the same vectors. When that D
/// bound meets the lower bound to 1e-9 (the usual case for ≤ 3 full blocks), both are μ and
/// nothing else runs. Otherwise the D optimizer of [`mu_upper`] runs from the better of that
/// D and Osborne's, and the eigenvalue-based power iteration of [`mu_lower`](crate::mu_lower) from the scaled
/// matrix's singular vectors.
///
/// # Errors
/// As [`mussv`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use robctl_mu::{mussv, mussv_with, BlockStructure, Complex64, MussvOptions};
/// let m = DMatrix::from_fn(3, 3, |i, j| Complex64::new((i + 2 * j) as f64 - 2.0, (i * j) as f64));
/// let s = BlockStructure::from_blk(&[[1, 1], [2, 2]]).unwrap();
/// let a = mussv(&m, &s).unwrap();
/// // A nearby matrix, warm-started from the bounds of m.
/// let m2 = &m * Complex64::new(1.001, 0.0);
/// let opts = MussvOptions { warm_start: Some(&a), ..Default::default() };
/// let b = mussv_with(&m2, &s, &opts).unwrap();
/// assert!((b.upper - 1.001 * a.upper).abs() < 1e-6 * b.upper);
/// ```
pub fn mussv_with(
    m: &DMatrix<Complex64>,
    structure: &BlockStructure,
    opts: &MussvOptions<'_>,
) -> Result<MuBounds> {
    structure.check(m)?;
    let s = structure;
    if s.has_real() {
        let MuUpper {
            value,
            d,
            d_right,
            g,
        } = upper_from(m, s, None)?;
        let lower = mixed::mixed_lower(m, s, opts.restarts, value.min(sigma_max(m)))?;
        return Ok(MuBounds {
            upper: value,
            lower: lower.value,
            d,
            d_right,
            g,
            delta: Some(lower.delta),
            det_check: lower.det_check,
        });
    }
    let (p, q) = s.m_shape();
    let single_repeated = s.len() == 1 && s.blocks()[0].is_repeated();
    let mut lower: MuLower = trivial(p, q);
    let mut upper: Option<MuUpper> = None;
    let mut init_d: Option<Vec<f64>> = None;
    if !single_repeated {
        let mut starts = Vec::new();
        if let Some(b0) = opts.warm_start.and_then(|w| warm_vector(m, w)) {
            starts.push(b0);
        }
        starts.extend(power_starts(m, opts.restarts));
        let scalar = scalar_scalings(s);
        for b0 in &starts {
            let Some(mut pt) = power::power_vectors(s, m, b0, POWER_ITERS, COARSE_TOL) else {
                continue;
            };
            // Coarse first: the bounds often meet already; else tighten the same point.
            for tol in [COARSE_TOL, POWER_TOL] {
                if tol < COARSE_TOL {
                    pt = power::resume(s, m, pt, POWER_ITERS, tol);
                }
                if let Some(l) = from_power(s, m, &pt) {
                    if l.value > lower.value {
                        lower = l;
                    }
                }
                if scalar {
                    if let Some(d) = power::d_of(s, &pt) {
                        if let Some(u) = upper_at(m, s, &d) {
                            if upper.as_ref().is_none_or(|b| u.value < b.value) {
                                upper = Some(u);
                                init_d = Some(d);
                            }
                        }
                    }
                }
                if met(&upper, &lower) {
                    break;
                }
            }
            if met(&upper, &lower) {
                break;
            }
        }
    }
    if !met(&upper, &lower) {
        let u = upper_from(m, s, init_d.as_deref())?;
        if upper.as_ref().is_none_or(|b| u.value < b.value) {
            upper = Some(u);
        }
    }
    let upper = upper.ok_or_else(|| crate::Error::Argument {
        what: "M".into(),
        why: "no upper bound could be evaluated".into(),
    })?;
    if !met(&Some(upper.clone()), &lower) {
        let dri = upper
            .d_right
            .clone()
            .try_inverse()
            .unwrap_or_else(|| upper.d_right.clone());
        let scaled = &upper.d * m * dri;
        let l = lower_with_start(s, m, &scaled, opts.restarts, upper.value)?;
        if l.value > lower.value {
            lower = l;
        }
    }
    Ok(MuBounds {
        upper: upper.value,
        lower: lower.value,
        d: upper.d,
        d_right: upper.d_right,
        g: None,
        delta: Some(lower.delta),
        det_check: lower.det_check,
    })
}

/// True when the bounds meet to [`MET`].
fn met(upper: &Option<MuUpper>, lower: &MuLower) -> bool {
    upper
        .as_ref()
        .is_some_and(|u| u.value - lower.value <= MET * u.value)
}

/// A start for the power iteration from a warm start: b₀ = D_r⁻¹ v with v the top right
/// singular vector of D M D_r⁻¹ at the warm start's scaling (a few power steps from Δ's
/// dominant direction).
fn warm_vector(m: &DMatrix<Complex64>, w: &MuBounds) -> Option<DVector<Complex64>> {
    let dri = w.d_right.clone().try_inverse()?;
    if w.d.nrows() != m.nrows() || dri.nrows() != m.ncols() {
        return None;
    }
    let x = &w.d * m * &dri;
    let xh = x.adjoint();
    let mut v = DVector::from_fn(m.ncols(), |i, _| Complex64::new(1.0, 0.1 * i as f64));
    for _ in 0..8 {
        let y = &xh * (&x * &v);
        let n = y.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        v = y / Complex64::new(n, 0.0);
    }
    Some(dri * v)
}
