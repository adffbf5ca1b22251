//! Upper bound of μ by D-scaling: μ_Δ(M) ≤ inf_D σ̄(D M D⁻¹) over the scalings D commuting
//! with Δ.
//!
//! References: J. C. Doyle, "Analysis of feedback systems with structured uncertainties",
//! IEE Proc. D 129(6), 1982 (the bound, exact for ≤ 3 full blocks); A. Packard and J. C.
//! Doyle, "The complex structured singular value", Automatica 29(1), 1993, §6–§9 (scalings
//! for repeated scalars, Osborne start); M. K. H. Fan, A. L. Tits and J. C. Doyle,
//! "Robustness in the presence of mixed parametric uncertainty and unmodeled dynamics",
//! IEEE TAC 36(1), 1991 (the gradient of σ̄ in log d); R. Sezginer and M. Overton, "The
//! largest singular value of e^X A e^{-X} is convex on convex sets of commuting matrices",
//! IEEE TAC 35(2), 1990 (convexity in log d).
//!
//! Method. (1) Osborne balancing of the block row/column Frobenius norms (the minimizer of
//! ‖DMD⁻¹‖_F, convex in log d). (2) BFGS with Armijo backtracking on the smooth surrogate
//! F_t = log (Σ_j σ_j^t)^{1/t} (the Schatten-t norm of D M D⁻¹), with continuation
//! t = 2 → 10⁶. F_t ≥ log σ̄ ≥ F_t − ln(n)/t, so the nonsmooth case of a multiple σ̄ at the
//! optimum (the usual one) is handled smoothly and the final error is O(ln(r)/t) ≤ 1e-6
//! (r = multiplicity). Full blocks carry one parameter log dᵢ; a repeated complex scalar
//! block carries a general invertible k×k matrix Aᵢ (D M D⁻¹ depends on Dᵢ only through
//! DᵢᴴDᵢ, so the optimum is the Hermitian positive definite (AᵢᴴAᵢ)^{1/2} returned at the
//! end). Gradients come from the singular vectors: for D → (I + Z)D,
//! dσ_j = σ_j Re(u_jᴴ Z u_j − v_jᴴ Z v_j).
//! The returned value is σ̄(D M D_r⁻¹) evaluated directly at the returned scaling.

use nalgebra::{DMatrix, DVector, SVD, SymmetricEigen};
use num_complex::Complex64;

use crate::lower::sigma_max;
use crate::structure::{Block, BlockStructure};
use crate::{Error, Result};

const SVD_EPS: f64 = 1e-15;
const MAX_SWEEPS: usize = 0; // 0 = until convergence inside nalgebra

/// The D-scaled upper bound of μ and its scaling (the certificate).
#[derive(Debug, Clone)]
pub struct MuUpper {
    /// σ̄(d · M · d_right⁻¹), evaluated directly at the returned scalings.
    pub value: f64,
    /// The left scaling (acting on M's rows), block diagonal: dᵢ·I for full blocks,
    /// Hermitian positive definite for repeated scalars.
    pub d: DMatrix<Complex64>,
    /// The right scaling (acting on M's columns); equal to `d` when every block is square.
    pub d_right: DMatrix<Complex64>,
    /// The G scaling of the mixed bound (structures with repeated real blocks, M square):
    /// Hermitian, nonzero only on the real blocks, in the scaled coordinates, so that
    /// `value² = max(0, λ_max(XᴴX + j(G X − Xᴴ G)))` with X = d · M · d_right⁻¹. `None` for
    /// complex structures (and for real blocks treated as complex, see [`mu_upper`]).
    pub g: Option<DMatrix<Complex64>>,
}

mod gevp;
pub(crate) mod hermitian;
mod mixed;

/// Block diagonal scalings being optimized.
#[derive(Clone)]
struct Scaling {
    /// Per block: log d (full) — unused for repeated.
    logd: Vec<f64>,
    /// Per block: Aᵢ (repeated) — empty for full.
    a: Vec<DMatrix<Complex64>>,
}

/// True for a block whose scaling is a matrix Aᵢ (a repeated scalar of size ≥ 2); the others
/// (full blocks, 1×1 scalars) carry one log dᵢ.
fn is_mat(b: &Block) -> bool {
    b.is_repeated() && b.shape().0 > 1
}

fn c(re: f64) -> Complex64 {
    Complex64::new(re, 0.0)
}

impl Scaling {
    fn identity(s: &BlockStructure) -> Self {
        let a = s
            .blocks()
            .iter()
            .map(|b| {
                let k = if is_mat(b) { b.shape().0 } else { 0 };
                DMatrix::identity(k, k)
            })
            .collect();
        Self {
            logd: vec![0.0; s.len()],
            a,
        }
    }

    fn nparams(s: &BlockStructure) -> usize {
        s.blocks()
            .iter()
            .map(|b| {
                if is_mat(b) {
                    b.shape().0 * b.shape().0
                } else {
                    1
                }
            })
            .sum()
    }

    fn to_vec(&self, s: &BlockStructure) -> DVector<f64> {
        let mut v = Vec::with_capacity(Self::nparams(s));
        for (i, b) in s.blocks().iter().enumerate() {
            if is_mat(b) {
                // Aᵢ upper triangular with a positive diagonal (a Cholesky factor of DᵢᴴDᵢ:
                // every Hermitian PD scaling has one, and no unitary factor is left to make
                // the optimizer's Hessian singular): log of the diagonal, then the strict
                // upper entries (re, im), column by column.
                let a = &self.a[i];
                for cb in 0..a.ncols() {
                    for ra in 0..=cb {
                        if ra == cb {
                            v.push(a[(ra, cb)].re.max(1e-300).ln());
                        } else {
                            v.push(a[(ra, cb)].re);
                            v.push(a[(ra, cb)].im);
                        }
                    }
                }
            } else {
                v.push(self.logd[i]);
            }
        }
        DVector::from_vec(v)
    }

    fn from_vec(s: &BlockStructure, v: &DVector<f64>) -> Self {
        let mut out = Self::identity(s);
        let mut p = 0;
        for (i, b) in s.blocks().iter().enumerate() {
            if is_mat(b) {
                let a = &mut out.a[i];
                a.fill(Complex64::new(0.0, 0.0));
                for cb in 0..a.ncols() {
                    for ra in 0..=cb {
                        if ra == cb {
                            a[(ra, cb)] = c(v[p].exp());
                            p += 1;
                        } else {
                            a[(ra, cb)] = Complex64::new(v[p], v[p + 1]);
                            p += 2;
                        }
                    }
                }
            } else {
                out.logd[i] = v[p];
                p += 1;
            }
        }
        out
    }

    /// X = D_l M D_r⁻¹; None if some Aᵢ is singular.
    fn apply(&self, s: &BlockStructure, m: &DMatrix<Complex64>) -> Option<DMatrix<Complex64>> {
        let mut x = m.clone();
        for (i, b) in s.blocks().iter().enumerate() {
            let (rr, cc) = (s.rows_of(i), s.cols_of(i));
            if is_mat(b) {
                let a = &self.a[i];
                let ainv = a.clone().try_inverse()?;
                let rows = a * x.rows(rr.start, rr.len());
                x.rows_mut(rr.start, rr.len()).copy_from(&rows);
                let cols = x.columns(cc.start, cc.len()) * ainv;
                x.columns_mut(cc.start, cc.len()).copy_from(&cols);
            } else {
                let d = self.logd[i].exp();
                x.rows_mut(rr.start, rr.len()).scale_mut(d);
                x.columns_mut(cc.start, cc.len()).scale_mut(1.0 / d);
            }
        }
        if x.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            Some(x)
        } else {
            None
        }
    }

    /// The explicit (left, right) scaling matrices with Hermitian PD repeated blocks.
    fn matrices(&self, s: &BlockStructure) -> (DMatrix<Complex64>, DMatrix<Complex64>) {
        let (p, q) = s.m_shape();
        let mut dl = DMatrix::zeros(p, p);
        let mut dr = DMatrix::zeros(q, q);
        for (i, b) in s.blocks().iter().enumerate() {
            let (rr, cc) = (s.rows_of(i), s.cols_of(i));
            if is_mat(b) {
                let h = hermitian_sqrt(&(self.a[i].adjoint() * &self.a[i]));
                dl.view_mut((rr.start, rr.start), (rr.len(), rr.len()))
                    .copy_from(&h);
                dr.view_mut((cc.start, cc.start), (cc.len(), cc.len()))
                    .copy_from(&h);
            } else {
                let d = c(self.logd[i].exp());
                for j in rr {
                    dl[(j, j)] = d;
                }
                for j in cc {
                    dr[(j, j)] = d;
                }
            }
        }
        (dl, dr)
    }
}

/// Adds `wgt ×` the gradient of Re tr(dA·A⁻¹W) = Re tr(dA·h) (h = A⁻¹W) with respect to the
/// triangular parameters of A (`Scaling::to_vec`) into `g`: ∂/∂Re A(r,c) = Re h(c,r),
/// ∂/∂Im A(r,c) = −Im h(c,r), and ∂/∂log A(r,r) = A(r,r)·Re h(r,r).
fn tri_grad(h: &DMatrix<Complex64>, a: &DMatrix<Complex64>, wgt: f64, g: &mut [f64]) {
    let mut p = 0;
    for cb in 0..a.ncols() {
        for ra in 0..=cb {
            let hba = h[(cb, ra)];
            if ra == cb {
                g[p] += wgt * a[(ra, ra)].re * hba.re;
                p += 1;
            } else {
                g[p] += wgt * hba.re;
                g[p + 1] -= wgt * hba.im;
                p += 2;
            }
        }
    }
}

/// (AᴴA)^{1/2} for Hermitian PSD input, by the Hermitian eigendecomposition.
fn hermitian_sqrt(h: &DMatrix<Complex64>) -> DMatrix<Complex64> {
    let hs = (h + h.adjoint()) * c(0.5);
    match SymmetricEigen::try_new(hs.clone(), SVD_EPS, 10_000) {
        Some(e) => {
            let sq = e.eigenvalues.map(|l| c(l.max(0.0).sqrt()));
            &e.eigenvectors * DMatrix::from_diagonal(&sq) * e.eigenvectors.adjoint()
        }
        None => hs,
    }
}

/// F_t and its gradient; also returns σ̄ at the point.
fn surrogate(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    v: &DVector<f64>,
    t: f64,
) -> Option<(f64, DVector<f64>, f64)> {
    let sc = Scaling::from_vec(s, v);
    let x = sc.apply(s, m)?;
    let svd = SVD::try_new(x, true, true, SVD_EPS, MAX_SWEEPS)?;
    let (u, vt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
    let sv = &svd.singular_values;
    let smax = sv.max();
    if smax <= 0.0 || !smax.is_finite() {
        return Some((f64::NEG_INFINITY, DVector::zeros(v.len()), 0.0));
    }
    // weights w_j = (σ_j/σ̄)^t / Σ, F = ln σ̄ + ln(Σ (σ_j/σ̄)^t)/t
    let mut w: Vec<f64> = sv.iter().map(|&sj| (sj / smax).powf(t)).collect();
    let sum: f64 = w.iter().sum();
    let f = smax.ln() + sum.ln() / t;
    w.iter_mut().for_each(|wj| *wj /= sum);
    let mut g = DVector::zeros(v.len());
    let mut p = 0;
    for (i, b) in s.blocks().iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        if is_mat(b) {
            let k = rr.len();
            // W = Σ w_j (u_j u_jᴴ − v_j v_jᴴ) restricted to the block.
            let mut wm = DMatrix::<Complex64>::zeros(k, k);
            for (j, &wj) in w.iter().enumerate() {
                if wj < 1e-300 {
                    continue;
                }
                let uj = u.view((rr.start, j), (k, 1));
                let vj = vt.view((j, cc.start), (1, k)).adjoint();
                wm += (uj * uj.adjoint() - &vj * vj.adjoint()) * c(wj);
            }
            let ainv = sc.a[i].clone().try_inverse()?;
            let h = ainv * wm;
            tri_grad(&h, &sc.a[i], 1.0, &mut g.as_mut_slice()[p..]);
            p += k * k;
        } else {
            let mut gi = 0.0;
            for (j, &wj) in w.iter().enumerate() {
                if wj < 1e-300 {
                    continue;
                }
                let nu: f64 = rr.clone().map(|r| u[(r, j)].norm_sqr()).sum();
                let nv: f64 = cc.clone().map(|r| vt[(j, r)].norm_sqr()).sum();
                gi += wj * (nu - nv);
            }
            g[p] = gi;
            p += 1;
        }
    }
    Some((f, g, smax))
}

/// Osborne balancing of block row/column Frobenius norms (a few sweeps).
fn osborne(s: &BlockStructure, m: &DMatrix<Complex64>, sc: &mut Scaling) {
    for _ in 0..20 {
        let Some(x) = sc.apply(s, m) else { return };
        let mut moved = 0.0f64;
        for i in 0..s.len() {
            let (rr, cc) = (s.rows_of(i), s.cols_of(i));
            let mut rn = 0.0;
            let mut cn = 0.0;
            for r in rr.clone() {
                for col in 0..x.ncols() {
                    if !cc.contains(&col) {
                        rn += x[(r, col)].norm_sqr();
                    }
                }
            }
            for col in cc.clone() {
                for r in 0..x.nrows() {
                    if !rr.contains(&r) {
                        cn += x[(r, col)].norm_sqr();
                    }
                }
            }
            if rn > 1e-300 && cn > 1e-300 {
                // Gauss–Seidel would re-evaluate X; Jacobi on the current X is enough here.
                let step = 0.25 * (cn / rn).ln();
                moved = moved.max(step.abs());
                if is_mat(&s.blocks()[i]) {
                    sc.a[i] *= c(step.exp());
                } else {
                    sc.logd[i] += step;
                }
            }
        }
        if moved < 1e-3 {
            return;
        }
    }
}

/// BFGS with Armijo backtracking on F_t from `v`; returns the final point.
fn bfgs(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    mut v: DVector<f64>,
    t: f64,
    iters: usize,
    best: &mut (f64, DVector<f64>),
) -> DVector<f64> {
    let n = v.len();
    let Some((mut f, mut g, smax)) = surrogate(s, m, &v, t) else {
        return v;
    };
    if smax < best.0 {
        *best = (smax, v.clone());
    }
    let mut h = DMatrix::<f64>::identity(n, n);
    for _ in 0..iters {
        let gn = g.norm();
        if gn < 1e-13 {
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
        for _ in 0..40 {
            let vn = &v + &dir * alpha;
            if let Some((fnew, gnew, sm)) = surrogate(s, m, &vn, t) {
                if sm < best.0 {
                    *best = (sm, vn.clone());
                }
                if fnew <= f + 1e-4 * alpha * slope {
                    accepted = Some((vn, fnew, gnew));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((vn, fnew, gnew)) = accepted else {
            break;
        };
        let sv = &vn - &v;
        let yv = &gnew - &g;
        let sy = sv.dot(&yv);
        let df = f - fnew;
        v = vn;
        f = fnew;
        g = gnew;
        if sy > 1e-300 {
            // Inverse BFGS update.
            let rho = 1.0 / sy;
            let hy = &h * &yv;
            let yhy = yv.dot(&hy);
            h += (&sv * sv.transpose()) * (rho * rho * yhy + rho)
                - (&hy * sv.transpose() + &sv * hy.transpose()) * rho;
        }
        if df.abs() <= 1e-15 * f.abs().max(1.0) && sv.norm() < 1e-12 {
            break;
        }
    }
    v
}

/// The D-scaled upper bound μ_Δ(M) ≤ σ̄(D M D⁻¹), minimized over D commuting with Δ.
///
/// With repeated real blocks (and all blocks square) the bound is the mixed D,G bound of
/// Fan–Tits–Doyle ([`MuUpper::g`] holds G; module `upper::mixed`); with a non-square full
/// block next to real ones, the real blocks are treated as complex (valid, maybe conservative).
///
/// # Errors
/// [`Error::Dimension`] or [`Error::Argument`] if `m` does not fit `structure` or is not
/// finite.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use robctl_mu::{mu_upper, BlockStructure, Complex64};
/// let m = DMatrix::from_row_slice(2, 2, &[1.0, 100.0, 0.01, 1.0]).map(|x| Complex64::new(x, 0.0));
/// let s = BlockStructure::from_blk(&[[1, 1], [1, 1]]).unwrap();
/// let ub = mu_upper(&m, &s).unwrap();
/// // Diagonal structure of a 2×2: μ = ρ-like value |m11| + sqrt(|m12 m21|) ... here 2.
/// assert!((ub.value - 2.0).abs() < 1e-6);
/// // The certificate: σ̄(D M D⁻¹) at the returned D.
/// let dinv = ub.d_right.clone().try_inverse().unwrap();
/// let x = &ub.d * &m * dinv;
/// assert!((x.singular_values().max() - ub.value).abs() < 1e-12);
/// ```
///
/// Reference: module documentation (Doyle 1982; Packard & Doyle 1993; Fan, Tits & Doyle 1991).
pub fn mu_upper(m: &DMatrix<Complex64>, structure: &BlockStructure) -> Result<MuUpper> {
    structure.check(m)?;
    upper_from(m, structure, None)
}

/// True if every block's scaling is a scalar dᵢ·I (full blocks and 1×1 repeated scalars).
pub(crate) fn scalar_scalings(s: &BlockStructure) -> bool {
    s.blocks()
        .iter()
        .all(|b| !b.is_repeated() || b.shape().0 == 1)
}

/// The D-scaled bound at scalar scalings `d` (one per block; [`scalar_scalings`] must hold).
pub(crate) fn upper_at(m: &DMatrix<Complex64>, s: &BlockStructure, d: &[f64]) -> Option<MuUpper> {
    let sc = Scaling {
        logd: d.iter().map(|x| x.ln()).collect(),
        a: vec![DMatrix::zeros(0, 0); s.len()],
    };
    finish(m, s, &sc).ok()
}

/// The optimizer of [`mu_upper`], started from the better of Osborne balancing and `init`
/// (scalar scalings, one per block, e.g. read off a power-iteration point).
pub(crate) fn upper_from(
    m: &DMatrix<Complex64>,
    s: &BlockStructure,
    init: Option<&[f64]>,
) -> Result<MuUpper> {
    if s.has_real() && s.blocks().iter().all(|b| b.shape().0 == b.shape().1) {
        return mixed::mixed_upper(m, s);
    }
    let mut sc = Scaling::identity(s);
    let mut rounding = 0.0;
    // Single full block: μ = σ̄(M), D = I. Single repeated scalar: μ = ρ(M), reached by the
    // eigenvector scaling D = V⁻¹ (D M D⁻¹ = Λ) when M is diagonalizable.
    if s.len() == 1 && s.blocks()[0].is_repeated() {
        if let Some(a) = eigvec_scaling(m) {
            // σ̄ of the computed D M D⁻¹ can fall below ρ(M) by the rounding of forming it,
            // at most about n ε ‖D‖ ‖M‖ ‖D⁻¹‖ (large when M is nearly defective: a proptest
            // case gave 1.6e-7 relative). It is added to the value so that the returned
            // number stays an upper bound.
            let n = m.nrows() as f64;
            let r = a.clone().try_inverse().map_or(f64::INFINITY, |ai| {
                4.0 * n * f64::EPSILON * a.norm() * m.norm() * ai.norm()
            });
            let cand = Scaling {
                logd: vec![0.0],
                a: vec![a],
            };
            let ok = cand
                .apply(s, m)
                .map(|x| sigma_max(&x))
                .unwrap_or(f64::INFINITY);
            if ok.is_finite() && r.is_finite() {
                sc = cand;
                rounding = r;
            }
        }
    } else if s.len() > 1 {
        osborne(s, m, &mut sc);
        let eval = |sc: &Scaling| {
            sc.apply(s, m)
                .map(|x| sigma_max(&x))
                .unwrap_or(f64::INFINITY)
        };
        let mut s0 = eval(&sc);
        if let Some(d) = init.filter(|d| d.len() == s.len() && scalar_scalings(s)) {
            let cand = Scaling {
                logd: d.iter().map(|x| x.ln()).collect(),
                a: sc.a.clone(),
            };
            let s1 = eval(&cand);
            if s1 < s0 {
                sc = cand;
                s0 = s1;
            }
        }
        let mut v = sc.to_vec(s);
        let mut best = (s0, v.clone());
        let np = v.len();
        let iters = 20 + 10 * np;
        for &t in &[4.0, 64.0, 1e3, 3e4, 1e6] {
            v = bfgs(s, m, v, t, iters, &mut best);
        }
        sc = Scaling::from_vec(s, &best.1);
    }
    let mut u = finish(m, s, &sc)?;
    u.value += rounding;
    Ok(u)
}

/// Normalizes the scaling (last block's level 1) and evaluates σ̄(D M D_r⁻¹) at it.
fn finish(m: &DMatrix<Complex64>, s: &BlockStructure, sc: &Scaling) -> Result<MuUpper> {
    let (dl, dr) = sc.matrices(s);
    let (dl, dr) = normalize(dl, dr);
    let dri = dr.clone().try_inverse().ok_or_else(|| Error::Argument {
        what: "scaling".into(),
        why: "the optimized D is singular (M too badly scaled)".into(),
    })?;
    let value = sigma_max(&(&dl * m * dri));
    Ok(MuUpper {
        value,
        d: dl,
        d_right: dr,
        g: None,
    })
}

/// D = V⁻¹ for the eigenvectors V = U·Y of M from its complex Schur form M = U T Uᴴ (Y upper
/// triangular with unit diagonal, by back substitution as LAPACK `ztrevc`). None if the
/// eigenvalues are (numerically) repeated or the result is not finite.
fn eigvec_scaling(m: &DMatrix<Complex64>) -> Option<DMatrix<Complex64>> {
    let n = m.nrows();
    let (u, t) = nalgebra::Schur::try_new(m.clone(), 1e-15, 10_000)?.unpack();
    let tiny = 1e-14 * t.norm().max(1e-300);
    let mut y = DMatrix::<Complex64>::identity(n, n);
    for k in 0..n {
        for i in (0..k).rev() {
            let mut acc = Complex64::new(0.0, 0.0);
            for j in i + 1..=k {
                acc += t[(i, j)] * y[(j, k)];
            }
            let den = t[(i, i)] - t[(k, k)];
            if den.norm() < tiny {
                return None;
            }
            y[(i, k)] = -acc / den;
        }
    }
    let v = u * y;
    let d = v.try_inverse()?;
    d.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(d)
}

fn normalize(
    dl: DMatrix<Complex64>,
    dr: DMatrix<Complex64>,
) -> (DMatrix<Complex64>, DMatrix<Complex64>) {
    let n = dl.nrows();
    let z = dl[(n - 1, n - 1)].re;
    if z > 0.0 && z.is_finite() {
        (dl * c(1.0 / z), dr * c(1.0 / z))
    } else {
        (dl, dr)
    }
}
