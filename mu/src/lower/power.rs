//! The Packard–Fan–Doyle power iteration on vectors (no eigendecomposition per step).
//!
//! Reference: A. Packard and J. C. Doyle, "The complex structured singular value",
//! Automatica 29(1), 1993, §9.2 (the power algorithm for the complex lower bound); A. Packard,
//! M. K. H. Fan and J. C. Doyle, "A power method for the structured singular value", Proc.
//! 27th IEEE CDC, 1988.
//!
//! Symbols (M is p×q, Δ is q×p): a, z ∈ ℂᵖ (M's row partition, the blocks' column counts cᵢ),
//! b, w ∈ ℂ^q (M's column partition, the row counts rᵢ). A fixed point of
//!
//! ```text
//!   β a = M b,            α w = Mᴴ z,
//!   full block i:        zᵢ = (‖wᵢ‖/‖aᵢ‖) aᵢ,   bᵢ = (‖aᵢ‖/‖wᵢ‖) wᵢ,
//!   repeated scalar i:   zᵢ = e^{-jφᵢ} wᵢ,       bᵢ = e^{jφᵢ} aᵢ,   e^{jφᵢ} = aᵢᴴwᵢ/|aᵢᴴwᵢ|,
//! ```
//!
//! gives Q = blockdiag(Qᵢ) in the unit ball of the structure with Q a = b, hence M Q a = β a,
//! and Δ = Q/β makes I − MΔ singular (μ ≥ β). At a point where the bounds meet (always for
//! ≤ 3 full blocks at the global maximum), the optimal upper-bound scaling is read off the
//! same vectors: dᵢ² = ‖wᵢ‖/‖aᵢ‖ (Packard–Doyle §9.2, the relation z = DᴴD a).
//! Each step costs two matrix–vector products; the eigenvalue of MQ is computed once, at the
//! end, by the caller.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::structure::{Block, BlockStructure};
use crate::upper::hermitian::{mul_adj_into, mul_into};

/// The vectors of the iteration at its last step.
pub(crate) struct PowerPoint {
    /// β = ‖M b‖ at the last step (the lower-bound estimate).
    pub beta: f64,
    /// Unit a = M b/β.
    pub a: DVector<Complex64>,
    /// b = Q a.
    pub b: DVector<Complex64>,
    /// Unit w = Mᴴ z/α.
    pub w: DVector<Complex64>,
}

const TINY: f64 = 1e-300;

/// zᵢ from aᵢ and wᵢ (module docs), in place into `z`.
fn align_z(
    s: &BlockStructure,
    a: &DVector<Complex64>,
    w: &DVector<Complex64>,
    z: &mut DVector<Complex64>,
) {
    for (i, blk) in s.blocks().iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        let na = norm(a, rr.clone());
        let nw = norm(w, cc.clone());
        match blk {
            Block::Full { .. } => {
                let f = if na > TINY { nw / na } else { 0.0 };
                for r in rr {
                    z[r] = a[r] * f;
                }
            }
            _ => {
                let ph = phase(dot(a, w, rr.clone(), cc.clone())).conj();
                for (r, c) in rr.zip(cc) {
                    z[r] = w[c] * ph;
                }
            }
        }
    }
}

/// bᵢ from aᵢ and wᵢ (module docs), in place into `b`.
fn align_b(
    s: &BlockStructure,
    a: &DVector<Complex64>,
    w: &DVector<Complex64>,
    b: &mut DVector<Complex64>,
) {
    for (i, blk) in s.blocks().iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        let na = norm(a, rr.clone());
        let nw = norm(w, cc.clone());
        match blk {
            Block::Full { .. } => {
                let f = if nw > TINY { na / nw } else { 0.0 };
                for c in cc {
                    b[c] = w[c] * f;
                }
            }
            _ => {
                let ph = phase(dot(a, w, rr.clone(), cc.clone()));
                for (r, c) in rr.zip(cc) {
                    b[c] = a[r] * ph;
                }
            }
        }
    }
}

fn norm(x: &DVector<Complex64>, r: std::ops::Range<usize>) -> f64 {
    r.map(|k| x[k].norm_sqr()).sum::<f64>().sqrt()
}

/// aᵢᴴ wᵢ over the block's ranges.
fn dot(
    a: &DVector<Complex64>,
    w: &DVector<Complex64>,
    rr: std::ops::Range<usize>,
    cc: std::ops::Range<usize>,
) -> Complex64 {
    rr.zip(cc).map(|(r, c)| a[r].conj() * w[c]).sum()
}

fn phase(z: Complex64) -> Complex64 {
    let n = z.norm();
    if n > TINY {
        z / n
    } else {
        Complex64::new(1.0, 0.0)
    }
}

/// ‖x − y‖ without allocation.
fn dist(x: &DVector<Complex64>, y: &DVector<Complex64>) -> f64 {
    x.iter()
        .zip(y.iter())
        .map(|(a, b)| (a - b).norm_sqr())
        .sum::<f64>()
        .sqrt()
}

/// Runs the iteration from `b0` for at most `iters` steps; stops when a and w have converged
/// to `tol` (2-norm change of the unit vectors).
pub(crate) fn power_vectors(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    b0: &DVector<Complex64>,
    iters: usize,
    tol: f64,
) -> Option<PowerPoint> {
    let (p, q) = s.m_shape();
    let mut b = b0.clone();
    let mut a = DVector::zeros(p);
    mul_into(&mut a, m, &b);
    let beta = a.norm();
    if beta <= TINY || !beta.is_finite() {
        return None;
    }
    a /= Complex64::new(beta, 0.0);
    let z = a.clone();
    let mut w = DVector::zeros(q);
    mul_adj_into(&mut w, m, &z);
    let nw = w.norm();
    if nw <= TINY {
        return None;
    }
    w /= Complex64::new(nw, 0.0);
    align_b(s, &a, &w, &mut b);
    Some(resume(s, m, PowerPoint { beta, a, b, w }, iters, tol))
}

/// Continues the iteration from a previous point (its a and w) until the unit vectors move
/// less than `tol` in a step, or `iters` steps.
pub(crate) fn resume(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    pt: PowerPoint,
    iters: usize,
    tol: f64,
) -> PowerPoint {
    let PowerPoint {
        mut beta,
        mut a,
        mut b,
        mut w,
    } = pt;
    let (p, q) = s.m_shape();
    let mut z = DVector::zeros(p);
    let mut a_new = DVector::zeros(p);
    let mut w_new = DVector::zeros(q);
    for _ in 0..iters {
        align_b(s, &a, &w, &mut b);
        mul_into(&mut a_new, m, &b);
        let bn = a_new.norm();
        if bn <= TINY || !bn.is_finite() {
            break;
        }
        a_new /= Complex64::new(bn, 0.0);
        align_z(s, &a_new, &w, &mut z);
        mul_adj_into(&mut w_new, m, &z);
        let wn = w_new.norm();
        if wn <= TINY || !wn.is_finite() {
            break;
        }
        w_new /= Complex64::new(wn, 0.0);
        let da = dist(&a_new, &a);
        let dw = dist(&w_new, &w);
        std::mem::swap(&mut a, &mut a_new);
        std::mem::swap(&mut w, &mut w_new);
        beta = bn;
        if da < tol && dw < tol {
            break;
        }
    }
    align_b(s, &a, &w, &mut b);
    PowerPoint { beta, a, b, w }
}

/// Q (q×p, in the unit ball of the structure) with Q a = b, from the aligned vectors.
pub(crate) fn q_of(s: &BlockStructure, pt: &PowerPoint) -> DMatrix<Complex64> {
    let (p, q) = s.m_shape();
    let mut out = DMatrix::zeros(q, p);
    for (i, blk) in s.blocks().iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        let na2: f64 = rr.clone().map(|r| pt.a[r].norm_sqr()).sum();
        match blk {
            Block::Full { .. } => {
                if na2 <= TINY {
                    continue;
                }
                // Qᵢ = bᵢ aᵢᴴ/‖aᵢ‖²: rank one with ‖Qᵢ‖ = ‖bᵢ‖/‖aᵢ‖ = 1.
                for c in cc.clone() {
                    for r in rr.clone() {
                        out[(c, r)] = pt.b[c] * pt.a[r].conj() / na2;
                    }
                }
            }
            _ => {
                let ph = phase(dot(&pt.a, &pt.w, rr.clone(), cc.clone()));
                for (r, c) in rr.zip(cc) {
                    out[(c, r)] = ph;
                }
            }
        }
    }
    out
}

/// The scalar scalings dᵢ = (‖wᵢ‖/‖aᵢ‖)^{1/2} for every block (module docs); None if some block
/// of a or w vanishes.
pub(crate) fn d_of(s: &BlockStructure, pt: &PowerPoint) -> Option<Vec<f64>> {
    (0..s.len())
        .map(|i| {
            let na = norm(&pt.a, s.rows_of(i));
            let nw = norm(&pt.w, s.cols_of(i));
            (na > 1e-150 && nw > 1e-150).then(|| (nw / na).sqrt())
        })
        .collect()
}
