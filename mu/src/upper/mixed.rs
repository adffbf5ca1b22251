//! The mixed upper bound with D- and G-scalings for repeated real scalar blocks.
//!
//! References: M. K. H. Fan, A. L. Tits and J. C. Doyle, "Robustness in the presence of mixed
//! parametric uncertainty and unmodeled dynamics", IEEE TAC 36(1), 1991, Theorem 4.1 (the
//! bound); P. M. Young, M. P. Newlin and J. C. Doyle, "μ analysis with real parametric
//! uncertainty", Proc. 30th IEEE CDC, 1991, and "Computing bounds for the mixed μ problem",
//! Int. J. Robust Nonlinear Control 5(6), 1995 (the LMI form used here); SLICOT AB13MD
//! (the same bound, computed there by Fan–Tits' algorithm).
//!
//! The bound (FTD Thm 4.1 in LMI form): μ_Δ(M) ≤ β if there are D = DᴴD > 0 commuting with Δ
//! and a Hermitian G, nonzero only on the real blocks (Gᵢ ∈ ℂ^{k×k} Hermitian for δᵢI_k),
//! with Mᴴ D M + j(G M − Mᴴ G) ≤ β² D. Congruence with the factor D̃ (D = D̃ᴴD̃) turns it into
//!
//! ```text
//!   λ_max( XᴴX + j(Ĝ X − Xᴴ Ĝ) ) ≤ β²,   X = D̃ M D̃⁻¹,  Ĝ = D̃⁻ᴴ G D̃⁻¹ (same pattern as G),
//! ```
//!
//! so the bound is β* = (max(0, inf over (D̃, Ĝ) of λ_max(H)))^{1/2} with H the matrix above.
//! It needs M square with square blocks (G multiplies M on both sides); otherwise the caller
//! treats the real blocks as complex.
//!
//! Method: the same continuation as the complex bound, on the smooth maximum
//! F_t = (1/t) log Σⱼ exp(t λⱼ/λ_ref) of H's eigenvalues (λ_ref the current λ_max, refreshed
//! each stage; F_t − ln(n)/t ≤ λ_max/λ_ref ≤ F_t), with t up to 1e11, BFGS at each t from
//! the best point seen, Ĝ scaled by the starting σ̄ so the iteration is invariant to the scale
//! of M. Accuracy of this stage as measured: 1e-10 relative on SLICOT's AB13MD example; with
//! a repeated 2×2 block (real or complex: a matrix D) on random 3×3 matrices, BFGS stalls at
//! large t leave up to ~4e-5 relative above the optimum, because λ_max is not quasiconvex in
//! these coordinates. So its result starts the convex (D, G) form (`gevp.rs`, method of
//! centers), and the better of the two certified values is returned.
//! Derivatives from the eigenvectors vⱼ of H: with
//! u = Xv, p = u − jĜv, r = Xᴴp, for X → X + ZX − XZ (D̃ → (I + Z)D̃):
//! dλ = 2 Re(pᴴZu − rᴴZv); for Ĝ → Ĝ + dG: dλ = tr(dG · j(u vᴴ − v uᴴ)).
//! The returned value is evaluated directly at the returned (D, Ĝ).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use num_complex::Complex64;

use super::{MuUpper, Scaling, gevp, hermitian_sqrt, is_mat, normalize, osborne, tri_grad};
use crate::structure::{Block, BlockStructure};
use crate::{Error, Result};

const J: Complex64 = Complex64 { re: 0.0, im: 1.0 };

/// Box on the D parameters (log dᵢ, log of the triangular factors' diagonal, their other
/// entries): where the infimum is approached only as some dᵢ → 0 or ∞, the optimizer stops
/// at e^±40 instead of overflowing; the bound there is within rounding of the limit.
const D_BOX: f64 = 40.0;

/// Number of G parameters: k² per real block δI_k (k real diagonal entries, k(k−1)/2 complex
/// off-diagonal ones).
fn g_params(s: &BlockStructure) -> usize {
    s.blocks()
        .iter()
        .map(|b| match b {
            Block::RepeatedReal(k) => k * k,
            _ => 0,
        })
        .sum()
}

/// Ĝ from its parameters (the layout of [`g_params`]).
fn g_matrix(s: &BlockStructure, v: &[f64]) -> DMatrix<Complex64> {
    let (p, _) = s.m_shape();
    let mut g = DMatrix::zeros(p, p);
    let mut k0 = 0;
    for (i, b) in s.blocks().iter().enumerate() {
        if let Block::RepeatedReal(k) = *b {
            let o = s.rows_of(i).start;
            for a in 0..k {
                g[(o + a, o + a)] = Complex64::new(v[k0 + a], 0.0);
            }
            let mut q = k0 + k;
            for a in 0..k {
                for c in a + 1..k {
                    let z = Complex64::new(v[q], v[q + 1]);
                    g[(o + a, o + c)] = z;
                    g[(o + c, o + a)] = z.conj();
                    q += 2;
                }
            }
            k0 += k * k;
        }
    }
    g
}

/// H = XᴴX + j(ĜX − XᴴĜ), Hermitized against rounding.
fn h_of(x: &DMatrix<Complex64>, g: &DMatrix<Complex64>) -> DMatrix<Complex64> {
    let xh = x.adjoint();
    let gx = g * x;
    let mut h = &xh * x + (&gx - gx.adjoint()) * J;
    let hh = h.adjoint();
    h = (h + hh) * Complex64::new(0.5, 0.0);
    h
}

/// λ_max(H) at the parameters; None if a scaling block is singular.
fn lam_max(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    v: &DVector<f64>,
    nd: usize,
    gs: f64,
) -> Option<f64> {
    if v.rows(0, nd).amax() > D_BOX {
        return None;
    }
    let sc = Scaling::from_vec(s, &v.rows(0, nd).into_owned());
    let x = sc.apply(s, m)?;
    let g = g_matrix(s, &v.as_slice()[nd..]) * Complex64::new(gs, 0.0);
    let ev = h_of(&x, &g).symmetric_eigenvalues();
    let l = ev.max();
    (l.is_finite() && ev.iter().all(|x| x.is_finite())).then_some(l)
}

/// F_t, its gradient and λ_max at `v`.
fn surrogate(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    v: &DVector<f64>,
    nd: usize,
    gs: f64,
    t: f64,
    lref: f64,
) -> Option<(f64, DVector<f64>, f64)> {
    if v.rows(0, nd).amax() > D_BOX {
        return None;
    }
    let sc = Scaling::from_vec(s, &v.rows(0, nd).into_owned());
    let x = sc.apply(s, m)?;
    let g = g_matrix(s, &v.as_slice()[nd..]) * Complex64::new(gs, 0.0);
    let e = SymmetricEigen::try_new(h_of(&x, &g), 1e-15, 10_000)?;
    let lmax = e.eigenvalues.max();
    if !lmax.is_finite() || !e.eigenvalues.iter().all(|l| l.is_finite()) {
        return None;
    }
    let phi: Vec<f64> = e.eigenvalues.iter().map(|l| l / lref).collect();
    let pmax = lmax / lref;
    let mut w: Vec<f64> = phi.iter().map(|p| (t * (p - pmax)).exp()).collect();
    let sum: f64 = w.iter().sum();
    let f = pmax + sum.ln() / t;
    w.iter_mut().for_each(|wj| *wj /= sum * lref);
    let mut grad = DVector::zeros(v.len());
    let xh = x.adjoint();
    let mut ainv: Vec<Option<DMatrix<Complex64>>> = Vec::with_capacity(s.len());
    for (i, b) in s.blocks().iter().enumerate() {
        ainv.push(if is_mat(b) {
            Some(sc.a[i].clone().try_inverse()?)
        } else {
            None
        });
    }
    for (j, &cj) in w.iter().enumerate() {
        if cj * lref < 1e-300 {
            continue;
        }
        let vj = e.eigenvectors.column(j).into_owned();
        let u = &x * &vj;
        let pj = &u - (&g * &vj) * J;
        let r = &xh * &pj;
        let mut k = 0;
        let mut kg = nd;
        for (i, b) in s.blocks().iter().enumerate() {
            let (rr, cc) = (s.rows_of(i), s.cols_of(i));
            if let Some(ai) = &ainv[i] {
                let n = rr.len();
                // W = 2(u pᴴ − v rᴴ) on the block; dλ = Re tr(Z W), Z = dA A⁻¹.
                let wm = DMatrix::from_fn(n, n, |a, c| {
                    (u[rr.start + a] * pj[rr.start + c].conj()
                        - vj[cc.start + a] * r[cc.start + c].conj())
                        * 2.0
                });
                let h = ai * wm;
                tri_grad(&h, &sc.a[i], cj, &mut grad.as_mut_slice()[k..]);
                k += n * n;
            } else {
                let a: f64 = rr.clone().map(|q| (pj[q].conj() * u[q]).re).sum();
                let bb: f64 = cc.clone().map(|q| (r[q].conj() * vj[q]).re).sum();
                grad[k] += cj * 2.0 * (a - bb);
                k += 1;
            }
            if let Block::RepeatedReal(n) = *b {
                // K = j(u vᴴ − v uᴴ) on the block; dλ = tr(dG K).
                let kk = |a: usize, c: usize| {
                    (u[rr.start + a] * vj[rr.start + c].conj()
                        - vj[rr.start + a] * u[rr.start + c].conj())
                        * J
                };
                // Ĝ = gs·G' with G' the parameters: the chain rule's factor gs.
                let cg = cj * gs;
                for a in 0..n {
                    grad[kg + a] += cg * kk(a, a).re;
                }
                let mut q = kg + n;
                for a in 0..n {
                    for c in a + 1..n {
                        let kba = kk(c, a);
                        grad[q] += cg * 2.0 * kba.re;
                        grad[q + 1] -= cg * 2.0 * kba.im;
                        q += 2;
                    }
                }
                kg += n * n;
            }
        }
    }
    Some((f, grad, lmax))
}

/// BFGS with Armijo backtracking on F_t; tracks the best λ_max seen in `best`.
#[allow(clippy::too_many_arguments)]
fn bfgs(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    mut v: DVector<f64>,
    nd: usize,
    gs: f64,
    t: f64,
    lref: f64,
    iters: usize,
    best: &mut (f64, DVector<f64>),
) {
    let n = v.len();
    let Some((mut f, mut g, lm)) = surrogate(s, m, &v, nd, gs, t, lref) else {
        return;
    };
    if lm < best.0 {
        *best = (lm, v.clone());
    }
    let mut h = DMatrix::<f64>::identity(n, n);
    for _ in 0..iters {
        let gn = g.norm();
        if gn < 1e-14 {
            break;
        }
        let mut dir = -(&h * &g);
        let mut slope = g.dot(&dir);
        if slope >= 0.0 {
            h = DMatrix::identity(n, n);
            dir = -g.clone();
            slope = -gn * gn;
        }
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..50 {
            let vn = &v + &dir * alpha;
            if let Some((fnew, gnew, lm)) = surrogate(s, m, &vn, nd, gs, t, lref) {
                if lm < best.0 {
                    *best = (lm, vn.clone());
                }
                if fnew <= f + 1e-4 * alpha * slope {
                    accepted = Some((vn, fnew, gnew));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((mut vn, mut fnew, mut gnew)) = accepted else {
            break;
        };
        if alpha == 1.0 {
            // The full step was accepted at once: extrapolate while the decrease continues
            // (G may have to grow without bound, e.g. μ = 0 for a non-real scalar).
            // Capped at a change of 30 in any log-scaling: far enough for any practical D.
            let dn = dir.amax();
            while alpha * dn < 15.0 {
                alpha *= 2.0;
                let vt = &v + &dir * alpha;
                let Some((ft, gt, lm)) = surrogate(s, m, &vt, nd, gs, t, lref) else {
                    break;
                };
                if lm < best.0 {
                    *best = (lm, vt.clone());
                }
                if !(ft < fnew && ft <= f + 1e-4 * alpha * slope) {
                    break;
                }
                (vn, fnew, gnew) = (vt, ft, gt);
            }
        }
        let sv = &vn - &v;
        let yv = &gnew - &g;
        let sy = sv.dot(&yv);
        let df = f - fnew;
        v = vn;
        f = fnew;
        g = gnew;
        if sy > 1e-300 {
            let rho = 1.0 / sy;
            let hy = &h * &yv;
            let yhy = yv.dot(&hy);
            h += (&sv * sv.transpose()) * (rho * rho * yhy + rho)
                - (&hy * sv.transpose() + &sv * hy.transpose()) * rho;
        }
        if df.abs() <= 1e-16 * f.abs().max(1.0) && sv.norm() < 1e-14 {
            break;
        }
        if best.0 <= 0.0 {
            // β = 0 is reached (μ over the real blocks is 0 at this point): nothing to gain.
            break;
        }
    }
}

/// The mixed D,G bound of `m` (square, square blocks, some real); module docs.
pub(super) fn mixed_upper(m: &DMatrix<Complex64>, s: &BlockStructure) -> Result<MuUpper> {
    let mut sc = Scaling::identity(s);
    osborne(s, m, &mut sc);
    let dv = sc.to_vec(s);
    let nd = dv.len();
    let ng = g_params(s);
    let mut v = DVector::zeros(nd + ng);
    v.rows_mut(0, nd).copy_from(&dv);
    // Ĝ is optimized as gs·G' with gs = σ̄ at the start, so that G' is dimensionless and the
    // result does not depend on the scale of M (λ and Ĝ scale as |M|² and |M|).
    let l0 = lam_max(s, m, &v, nd, 1.0).unwrap_or(f64::INFINITY);
    let gs = if l0.is_finite() && l0 > 0.0 {
        l0.sqrt()
    } else {
        1.0
    };
    let mut best = (l0, v);
    let iters = 200 + 20 * (nd + ng);
    let mut t = 4.0;
    while t <= 1.1e11 && best.0 > 0.0 {
        let lref = best.0.max(1e-300);
        // Each stage starts from the best point seen (by the true λ_max).
        bfgs(s, m, best.1.clone(), nd, gs, t, lref, iters, &mut best);
        t *= 8.0;
    }
    let u = finish_mixed(m, s, &best.1, nd, gs)?;
    Ok(polish(m, s, u))
}

/// The convex (D, G) form started from `u` (`gevp.rs`); the better of the two certified
/// values is returned.
fn polish(m: &DMatrix<Complex64>, s: &BlockStructure, u: MuUpper) -> MuUpper {
    let Some(g0) = u.g.as_ref() else {
        return u;
    };
    if u.value == 0.0 {
        return u;
    }
    // From X = P M P⁻¹ and Ĝ back to (D, G) = (P², P Ĝ P).
    let d0 = &u.d * &u.d;
    let g0 = &u.d * g0 * &u.d;
    let Some((d, g, _)) = gevp::minimize(m, s, &d0, &g0) else {
        return u;
    };
    let Some((p, gh)) = gevp::scalings(s, &d, &g) else {
        return u;
    };
    match certify(m, p.clone(), p, gh) {
        Some(v) if v.value < u.value => v,
        _ => u,
    }
}

/// The bound evaluated directly at the scalings (dl, dr), normalized, and Ĝ; None if dr is
/// singular or the value is not finite.
fn certify(
    m: &DMatrix<Complex64>,
    dl: DMatrix<Complex64>,
    dr: DMatrix<Complex64>,
    g: DMatrix<Complex64>,
) -> Option<MuUpper> {
    let (dl, dr) = normalize(dl, dr);
    let x = &dl * m * dr.clone().try_inverse()?;
    let ev = h_of(&x, &g).symmetric_eigenvalues();
    let lmax = ev.max();
    (lmax.is_finite() && ev.iter().all(|l| l.is_finite())).then(|| MuUpper {
        value: lmax.max(0.0).sqrt(),
        d: dl,
        d_right: dr,
        g: Some(g),
    })
}

/// D (Hermitian PD blocks, normalized), Ĝ in the matching coordinates, and the value
/// evaluated directly at them.
fn finish_mixed(
    m: &DMatrix<Complex64>,
    s: &BlockStructure,
    v: &DVector<f64>,
    nd: usize,
    gs: f64,
) -> Result<MuUpper> {
    let sc = Scaling::from_vec(s, &v.rows(0, nd).into_owned());
    let mut g = g_matrix(s, &v.as_slice()[nd..]) * Complex64::new(gs, 0.0);
    // The optimizer's factor Aᵢ = Uᵢ Pᵢ (polar, Pᵢ = (AᵢᴴAᵢ)^{1/2} returned); X_A = U X_P Uᴴ,
    // so Ĝ for P is Uᴴ Ĝ U on each matrix block.
    for (i, b) in s.blocks().iter().enumerate() {
        if let (Block::RepeatedReal(_), true) = (b, is_mat(b)) {
            let a = &sc.a[i];
            let pm = hermitian_sqrt(&(a.adjoint() * a));
            let Some(pinv) = pm.try_inverse() else {
                continue;
            };
            let u = a * pinv;
            let rr = s.rows_of(i);
            let gi = g
                .view((rr.start, rr.start), (rr.len(), rr.len()))
                .into_owned();
            let gt = u.adjoint() * gi * &u;
            g.view_mut((rr.start, rr.start), (rr.len(), rr.len()))
                .copy_from(&gt);
        }
    }
    let (dl, dr) = sc.matrices(s);
    certify(m, dl, dr, g).ok_or_else(|| Error::Argument {
        what: "scaling".into(),
        why: "the optimized D is singular, or D and G overflow when applied to M (M too badly \
              scaled)"
            .into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic gradient of F_t against central differences (every parameter kind:
    /// log d, triangular A, G).
    #[test]
    fn surrogate_gradient_matches_differences() {
        let s = BlockStructure::from_blk(&[[-2, 0], [1, 1], [-1, 0]]).unwrap();
        let m = DMatrix::from_fn(4, 4, |i, j| {
            Complex64::new(
                ((i * 5 + j * 3) % 7) as f64 / 3.0 - 1.0,
                ((i + 3 * j) % 5) as f64 / 2.0 - 1.0,
            )
        });
        let nd = Scaling::identity(&s).to_vec(&s).len();
        let n = nd + g_params(&s);
        let v = DVector::from_fn(n, |i, _| 0.1 * ((i * 7 % 5) as f64 - 2.0));
        let (_, g, _) = surrogate(&s, &m, &v, nd, 1.7, 8.0, 3.0).unwrap();
        for k in 0..n {
            let h = 1e-6;
            let mut vp = v.clone();
            vp[k] += h;
            let mut vm = v.clone();
            vm[k] -= h;
            let fp = surrogate(&s, &m, &vp, nd, 1.7, 8.0, 3.0).unwrap().0;
            let fm = surrogate(&s, &m, &vm, nd, 1.7, 8.0, 3.0).unwrap().0;
            let fd = (fp - fm) / (2.0 * h);
            assert!(
                (fd - g[k]).abs() <= 1e-6 * (1.0 + fd.abs()),
                "param {k}: {} vs {fd}",
                g[k]
            );
        }
    }
}
