//! The standing assumptions of the H∞ output-feedback problem, checked with errors that say
//! which assumption fails and where.
//!
//! Numbering of K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), §17.1
//! (the general case; Glover & Doyle, Systems & Control Letters 11 (1988) 167–172 state the
//! same four):
//! - A1: `(A, B2)` stabilizable and `(C2, A)` detectable — PBH test: for each eigenvalue `λ` of
//!   `A` with `Re λ ≥ 0`, `σ_min([A − λI, B2]) > tol·‖[A B2]‖` (and the dual for `C2`);
//! - A2: `D12` full column rank, `D21` full row rank (singular values against `tol·‖D‖`);
//! - A3: `[A − jωI, B2; C1, D12]` full column rank for all real `ω`;
//! - A4: `[A − jωI, B1; C2, D21]` full row rank for all real `ω`.
//!
//! A1, A3 and A4 are decided on the given AND the balanced state coordinates
//! (`robctl_lti::balance` of `A`) and reported failing only when both agree: the rank
//! decisions by σ_min depend on the scaling, and a false alarm would refuse a solvable problem
//! (a wrong pass is caught by the verification of the closed loop).
//! For A3/A4 the candidate frequencies are `ω = 0`, the imaginary parts of the invariant zeros
//! of `(A, B2, C1, D12)` (resp. `(A, B1, C2, D21)`) that lie near the imaginary axis
//! (`robctl_lti::zeros`), and an optional logarithmic grid ([`AssumptionOptions::grid`]; 400
//! points when the zeros cannot be computed); at each the rank is decided by the smallest
//! singular value.

use crate::error::{Error, Result};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::{StateSpace, balance, linalg::eigvals, zeros};

/// Grid size used for A3/A4 when the invariant zeros cannot be computed.
const FALLBACK_GRID: usize = 400;

/// Tolerances of [`check_assumptions`].
#[derive(Clone, Debug, PartialEq)]
pub struct AssumptionOptions {
    /// Relative rank tolerance: a matrix `M` is rank deficient when
    /// `σ_min(M) ≤ rank_tol · max(1, ‖M‖₂)`. Default `1e-9`.
    pub rank_tol: f64,
    /// Number of points of the logarithmic frequency grid `[1e-4, 1e4]·max(1, ‖A‖)` used
    /// for A3/A4 besides `ω = 0` and the invariant zeros. Default 0 (the zeros are the exact
    /// candidates; the grid is a backup).
    pub grid: usize,
}

impl Default for AssumptionOptions {
    fn default() -> Self {
        Self {
            rank_tol: 1e-9,
            grid: 0,
        }
    }
}

fn complex(m: &DMatrix<f64>) -> DMatrix<Complex64> {
    m.map(|v| Complex64::new(v, 0.0))
}

/// Smallest and largest singular value of a complex matrix (the "min" over the smaller
/// dimension: σ_min of a tall matrix decides column rank, of a wide one row rank).
fn sv_extremes(m: &DMatrix<Complex64>) -> (f64, f64) {
    let s = m.clone().singular_values();
    let max = s.iter().copied().fold(0.0, f64::max);
    let min = s.iter().copied().fold(f64::INFINITY, f64::min);
    (if s.is_empty() { 0.0 } else { min }, max)
}

/// `[A − sI, B; C, D]`.
fn pencil(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s: Complex64,
) -> DMatrix<Complex64> {
    let n = a.nrows();
    let (p, m) = (c.nrows(), b.ncols());
    let mut out = DMatrix::<Complex64>::zeros(n + p, n + m);
    let mut as_ = complex(a);
    for i in 0..n {
        as_[(i, i)] -= s;
    }
    out.view_mut((0, 0), (n, n)).copy_from(&as_);
    out.view_mut((0, n), (n, m)).copy_from(&complex(b));
    out.view_mut((n, 0), (p, n)).copy_from(&complex(c));
    out.view_mut((n, n), (p, m)).copy_from(&complex(d));
    out
}

fn fmt_c(z: Complex64) -> String {
    if z.im == 0.0 {
        format!("{:.6e}", z.re)
    } else {
        format!("{:.6e}{:+.6e}j", z.re, z.im)
    }
}

/// PBH test of A1: every eigenvalue `λ` of `A` with `Re λ ≥ −tol` must keep `[A − λI, B]`
/// full row rank. Returns the first uncontrollable such mode.
fn pbh_unstabilizable(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    tol: f64,
) -> Result<Option<(Complex64, f64)>> {
    let n = a.nrows();
    let scale = a.norm().max(b.norm()).max(1.0);
    for lam in eigvals(a)? {
        // Stable with a margin relative to the mode itself (a lightly damped beam mode at
        // −4e-5 ± 400j is stable, whatever ‖A‖ is).
        if lam.re < -tol * lam.norm().max(1.0) {
            continue;
        }
        let mut m = DMatrix::<Complex64>::zeros(n, n + b.ncols());
        let mut al = complex(a);
        for i in 0..n {
            al[(i, i)] -= lam;
        }
        m.view_mut((0, 0), (n, n)).copy_from(&al);
        m.view_mut((0, n), (n, b.ncols())).copy_from(&complex(b));
        let (smin, _) = sv_extremes(&m);
        if smin <= tol * scale {
            return Ok(Some((lam, smin)));
        }
    }
    Ok(None)
}

/// Checks the rank conditions A3 (`tall = true`: `[A − jωI, B; C, D]` full column rank) or A4
/// (full row rank) at the candidate frequencies; returns the first `ω` where the rank drops.
fn axis_rank_drop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    opts: &AssumptionOptions,
) -> Result<Option<(f64, f64)>> {
    let mut cands = vec![0.0];
    let sys = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone())?;
    let scale = a.norm().max(b.norm()).max(c.norm()).max(d.norm()).max(1.0);
    let mut grid = opts.grid;
    match zeros(&sys) {
        Ok(z) => {
            for zi in z.finite {
                if zi.re.abs() <= 1e-6 * (1.0 + zi.norm()) * scale {
                    cands.push(zi.im.abs());
                }
            }
        }
        // Without the zeros, fall back to a dense grid.
        Err(_) => grid = grid.max(FALLBACK_GRID),
    }
    if grid > 1 {
        let hi = 1e4 * a.norm().max(1.0);
        let lo = 1e-4;
        for k in 0..grid {
            let t = k as f64 / (grid - 1) as f64;
            cands.push(lo * (hi / lo).powf(t));
        }
    }
    for w in cands {
        let m = pencil(a, b, c, d, Complex64::new(0.0, w));
        let (smin, smax) = sv_extremes(&m);
        if smin <= opts.rank_tol * smax.max(1.0) {
            return Ok(Some((w, smin)));
        }
    }
    Ok(None)
}

/// Checks the standing assumptions A1–A4 of Zhou–Doyle–Glover §17.1 (see the module docs) and
/// returns the first that fails.
///
/// # Errors
/// [`Error::Assumption`] with `id` `"A1"`..`"A4"` and the offending mode, singular value or
/// frequency; [`Error::Lti`] if an eigenvalue computation fails.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::{AssumptionOptions, Error, GeneralizedPlant, check_assumptions};
/// use robctl_lti::StateSpace;
/// // D12 = 0: u does not reach z directly, A2 fails.
/// let sys = StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 1.0], dmatrix![1.0; 1.0],
///                           dmatrix![0.0, 0.0; 1.0, 0.0])?;
/// let p = GeneralizedPlant::new(sys, 1, 1)?;
/// let err = check_assumptions(&p, &AssumptionOptions::default()).unwrap_err();
/// assert!(matches!(err, Error::Assumption { id: "A2", .. }));
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
///
/// # References
/// K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), §17.1;
/// K. Glover, J. C. Doyle, Systems & Control Letters 11 (1988) 167–172.
pub fn check_assumptions(p: &GeneralizedPlant, opts: &AssumptionOptions) -> Result<()> {
    if p.sys().time().is_discrete() {
        // The bilinear map s = (z − 1)/(z + 1) takes the unit circle to the imaginary axis
        // (θ ↔ ω = tan(θ/2)) and the open disk to the open left half plane: A1–A4 of the
        // discrete problem are those of its continuous image.
        return check_assumptions(&crate::hinfsyn::bilinear_to_continuous(p)?, opts).map_err(|e| {
            match e {
                Error::Assumption { id, why } => Error::Assumption {
                    id,
                    why: format!(
                        "{why} (discrete plant, checked on its bilinear image s = (z − 1)/(z + 1); \
                         ω ↔ θ = 2·atan(ω) rad/sample)"
                    ),
                },
                other => other,
            }
        });
    }
    let tol = opts.rank_tol;
    // Ranks are invariant under the state similarity x = D x̂; the singular values that decide
    // them are not, so balance A first (LAPACK dgebal; SLICOT TB01ID does the same for the
    // whole system) to judge them against comparable row and column norms.
    let bal = balance(&p.a())?;
    let dg = DMatrix::from_diagonal(&bal.scale);
    let dinv = DMatrix::from_diagonal(&bal.scale.map(|v| 1.0 / v));
    let a = bal.a;
    let (b1, b2) = (&dinv * p.b1(), &dinv * p.b2());
    let (c1, c2) = (p.c1() * &dg, p.c2() * &dg);
    let (d12, d21) = (p.d12(), p.d21());
    // A1 on both the balanced and the given coordinates: a mode fails only if both say so
    // (the rank decision by σ_min depends on the scaling; COMPleib TF1–TF3 pass only unbalanced,
    // AC10 only balanced).
    let (a0, b20, c20) = (p.a(), p.b2(), p.c2());
    let unstab = match pbh_unstabilizable(&a, &b2, tol)? {
        Some(m) if pbh_unstabilizable(&a0, &b20, tol)?.is_some() => Some(m),
        _ => None,
    };
    let undet = match pbh_unstabilizable(&a.transpose(), &c2.transpose(), tol)? {
        Some(m) if pbh_unstabilizable(&a0.transpose(), &c20.transpose(), tol)?.is_some() => Some(m),
        _ => None,
    };
    if let Some((lam, s)) = unstab {
        return Err(Error::Assumption {
            id: "A1",
            why: format!(
                "(A, B2) is not stabilizable: the mode λ = {} (Re λ ≥ 0) is uncontrollable from u \
                 (σ_min([A − λI, B2]) = {s:.3e})",
                fmt_c(lam)
            ),
        });
    }
    if let Some((lam, s)) = undet {
        return Err(Error::Assumption {
            id: "A1",
            why: format!(
                "(C2, A) is not detectable: the mode λ = {} (Re λ ≥ 0) is unobservable from y \
                 (σ_min([A − λI; C2]) = {s:.3e})",
                fmt_c(lam)
            ),
        });
    }
    let rank_check = |m: &DMatrix<f64>| {
        let s = m.clone().singular_values();
        let max = s.iter().copied().fold(0.0, f64::max);
        let min = s.iter().copied().fold(f64::INFINITY, f64::min);
        let min = if s.is_empty() { 0.0 } else { min };
        (min, max, min > tol * max.max(1.0))
    };
    let (smin, smax, ok) = rank_check(&d12);
    if d12.nrows() < d12.ncols() {
        return Err(Error::Assumption {
            id: "A2",
            why: format!(
                "D12 ({}×{}) cannot have full column rank: fewer outputs z ({}) than controls u ({}) \
                 (singular problem; regularize by adding ε·u to z: HinfOptions::regularize)",
                d12.nrows(),
                d12.ncols(),
                d12.nrows(),
                d12.ncols()
            ),
        });
    }
    if !ok {
        return Err(Error::Assumption {
            id: "A2",
            why: format!(
                "D12 ({}×{}) is not full column rank: σ_min = {smin:.3e}, σ_max = {smax:.3e} \
                 (singular problem; regularize with a small ε·I on D12, i.e. add ε·u to z: HinfOptions::regularize)",
                d12.nrows(),
                d12.ncols()
            ),
        });
    }
    let (smin, smax, ok) = rank_check(&d21);
    if d21.ncols() < d21.nrows() {
        return Err(Error::Assumption {
            id: "A2",
            why: format!(
                "D21 ({}×{}) cannot have full row rank: fewer disturbances w ({}) than measurements y ({}) \
                 (singular problem; regularize by adding sensor noise ε·v: HinfOptions::regularize)",
                d21.nrows(),
                d21.ncols(),
                d21.ncols(),
                d21.nrows()
            ),
        });
    }
    if !ok {
        return Err(Error::Assumption {
            id: "A2",
            why: format!(
                "D21 ({}×{}) is not full row rank: σ_min = {smin:.3e}, σ_max = {smax:.3e} \
                 (singular problem; regularize with a small ε·I on D21, i.e. add sensor noise ε·v: HinfOptions::regularize)",
                d21.nrows(),
                d21.ncols()
            ),
        });
    }
    // A3/A4, like A1, fail only when both coordinate systems agree.
    let (b10, c10) = (p.b1(), p.c1());
    let a3 = match axis_rank_drop(&a, &b2, &c1, &d12, opts)? {
        Some(m) if axis_rank_drop(&a0, &b20, &c10, &d12, opts)?.is_some() => Some(m),
        _ => None,
    };
    if let Some((w, s)) = a3 {
        return Err(Error::Assumption {
            id: "A3",
            why: format!(
                "[A − jωI, B2; C1, D12] loses column rank at ω = {w:.6e} rad/s (σ_min = {s:.3e}): \
                 the plant u → z has an invariant zero on the imaginary axis"
            ),
        });
    }
    let a4 = match axis_rank_drop(&a, &b1, &c2, &d21, opts)? {
        Some(m) if axis_rank_drop(&a0, &b10, &c20, &d21, opts)?.is_some() => Some(m),
        _ => None,
    };
    if let Some((w, s)) = a4 {
        return Err(Error::Assumption {
            id: "A4",
            why: format!(
                "[A − jωI, B1; C2, D21] loses row rank at ω = {w:.6e} rad/s (σ_min = {s:.3e}): \
                 the plant w → y has an invariant zero on the imaginary axis"
            ),
        });
    }
    Ok(())
}
