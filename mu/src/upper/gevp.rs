//! The D,G bound in its convex form: a generalized eigenvalue problem (GEVP) in (D, G), solved
//! by the method of centers.
//!
//! References: S. Boyd and L. El Ghaoui, "Method of centers for minimizing generalized
//! eigenvalues", Linear Algebra Appl. 188–189, 1993 (the algorithm); S. Boyd, L. El Ghaoui,
//! E. Feron and V. Balakrishnan, "Linear Matrix Inequalities in System and Control Theory",
//! SIAM, 1994, §2.4 (the GEVP and its quasiconvexity); P. M. Young, M. P. Newlin and J. C.
//! Doyle, "Computing bounds for the mixed μ problem", Int. J. Robust Nonlinear Control 5(6),
//! 1995 (the bound as this LMI); Y. Nesterov and A. Nemirovskii, "Interior-Point Polynomial
//! Algorithms in Convex Programming", SIAM, 1994, §2.2 (damped Newton on a self-concordant
//! barrier).
//!
//! Problem: minimize λ over D ≻ 0 commuting with Δ and G Hermitian on the real blocks, subject
//! to A(D, G) = MᴴDM + j(GM − MᴴG) ≼ λD; the bound is β = max(0, λ*)^{1/2}. This λ_max(A, D) is
//! quasiconvex in (D, G), and from a point that is not optimal the segment towards a better
//! one descends strictly (if A₂ ≼ λ₂D₂ with λ₂ < λ₁, every interior point of the segment is
//! strictly feasible for λ₁). So there are no spurious stationary points. In the factored
//! coordinates (D̃, Ĝ) of `mixed.rs` the same function is not quasiconvex, and its smoothed
//! BFGS was measured to stall up to ~4e-5 above the optimum with a matrix D; its result
//! starts this method.
//!
//! Method. (D, G) = Σ xᵢ Eᵢ over a real basis of the structured Hermitian matrices. For a
//! level λ above the current value, the analytic center of
//! φ_λ(x) = −log det(λD − A) − log det D − log(R_D − tr D) − log(R_G² − ‖G‖²_F)
//! is found by damped Newton steps (φ_λ is self-concordant; step 1/(1 + δ) for a Newton
//! decrement δ > 1/4); the last two terms bound the feasible cone (the bound is invariant to
//! the scale of (D, G), so R_D only fixes that scale; R_G is 10³ times G's natural size
//! ‖D‖·‖M‖). The level then moves to λ(x_c) + θ(λ − λ(x_c)), with λ(x_c) = λ_max(A, D) at the
//! center, below λ by construction. Each center is strictly feasible for the next level.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};
use num_complex::Complex64;

use super::hermitian::lambda_max;
use super::{hermitian_sqrt, is_mat};
use crate::structure::{Block, BlockStructure};

const J: Complex64 = Complex64 { re: 0.0, im: 1.0 };

/// The fraction θ of the gap kept when the level moves.
const THETA: f64 = 0.1;
/// The floor ε_D of D relative to its mean eigenvalue: D ⪰ ε_D (tr D / n) I. Where the
/// infimum is approached only as D becomes singular (measured on random 3×3 matrices with a
/// repeated real 2×2 block), the certificate in the scaled coordinates X = D^{1/2}MD^{-1/2}
/// loses about cond(D)·ε of accuracy to cancellation; the floor keeps cond(D) ≤ n/ε_D, so the
/// returned value is exact to ~1e-10 relative, at the price of an O(ε_D) gap to the infimum.
const D_FLOOR: f64 = 1e-6;
/// The first level above the start's value, relative.
const START_GAP: f64 = 1e-6;
/// The level gap (relative) at which the iteration stops.
const GAP_TOL: f64 = 1e-12;
/// Outer iterations (levels) at most.
const MAX_LEVELS: usize = 400;
/// Newton steps per center at most.
const MAX_NEWTON: usize = 60;

/// A real basis of the structured (D, G) pairs, with the constant matrices of the LMI.
struct Basis {
    /// Eᵢ as a D (zero for G parameters), n×n.
    d: Vec<DMatrix<Complex64>>,
    /// Eᵢ as a G (zero for D parameters), n×n.
    g: Vec<DMatrix<Complex64>>,
    /// Eᵢ − ε_D (tr Eᵢ / n) I: the floor constraint D ⪰ ε_D (tr D / n) I is Σ xᵢ (this) ≻ 0.
    df: Vec<DMatrix<Complex64>>,
    /// Aᵢ: MᴴEᵢM for a D parameter, j(EᵢM − MᴴEᵢ) for a G parameter.
    a: Vec<DMatrix<Complex64>>,
    /// True for a D parameter.
    is_d: Vec<bool>,
    /// tr Eᵢ (D) and ‖Eᵢ‖²_F (G).
    tr: Vec<f64>,
    /// ‖Eᵢ‖²_F for G parameters (0 for D).
    w: Vec<f64>,
}

/// The Hermitian basis on the index range `o..o + k` (diagonal entries first, then each
/// pair a < c as its real and imaginary part), with each element's coordinate of `h`.
fn hermitian_basis(
    n: usize,
    o: usize,
    k: usize,
    h: &DMatrix<Complex64>,
) -> Vec<(DMatrix<Complex64>, f64)> {
    let mut out = Vec::with_capacity(k * k);
    for a in 0..k {
        let mut e = DMatrix::zeros(n, n);
        e[(o + a, o + a)] = Complex64::new(1.0, 0.0);
        out.push((e, h[(o + a, o + a)].re));
    }
    for a in 0..k {
        for c in a + 1..k {
            let mut e = DMatrix::zeros(n, n);
            e[(o + a, o + c)] = Complex64::new(1.0, 0.0);
            e[(o + c, o + a)] = Complex64::new(1.0, 0.0);
            out.push((e, h[(o + a, o + c)].re));
            let mut e = DMatrix::zeros(n, n);
            e[(o + a, o + c)] = J;
            e[(o + c, o + a)] = -J;
            out.push((e, h[(o + a, o + c)].im));
        }
    }
    out
}

impl Basis {
    /// The basis for `s` and the coordinates of (d0, g0) in it.
    fn new(
        m: &DMatrix<Complex64>,
        s: &BlockStructure,
        d0: &DMatrix<Complex64>,
        g0: &DMatrix<Complex64>,
    ) -> (Self, DVector<f64>) {
        let n = m.nrows();
        let mh = m.adjoint();
        let mut b = Basis {
            d: Vec::new(),
            g: Vec::new(),
            df: Vec::new(),
            a: Vec::new(),
            is_d: Vec::new(),
            tr: Vec::new(),
            w: Vec::new(),
        };
        let mut x = Vec::new();
        for (i, blk) in s.blocks().iter().enumerate() {
            let rr = s.rows_of(i);
            let elems = if is_mat(blk) {
                hermitian_basis(n, rr.start, rr.len(), d0)
            } else {
                let mut e = DMatrix::zeros(n, n);
                for q in rr.clone() {
                    e[(q, q)] = Complex64::new(1.0, 0.0);
                }
                vec![(e, d0[(rr.start, rr.start)].re)]
            };
            for (e, xi) in elems {
                b.a.push(&mh * &e * m);
                let tr: f64 = e.diagonal().iter().map(|z| z.re).sum();
                b.df.push(
                    &e - DMatrix::identity(n, n) * Complex64::new(D_FLOOR * tr / n as f64, 0.0),
                );
                b.tr.push(tr);
                b.w.push(0.0);
                b.d.push(e);
                b.g.push(DMatrix::zeros(n, n));
                b.is_d.push(true);
                x.push(xi);
            }
        }
        for (i, blk) in s.blocks().iter().enumerate() {
            if let Block::RepeatedReal(k) = *blk {
                for (e, xi) in hermitian_basis(n, s.rows_of(i).start, k, g0) {
                    let em = &e * m;
                    b.a.push((&em - em.adjoint()) * J);
                    b.w.push(e.norm_squared());
                    b.tr.push(0.0);
                    b.d.push(DMatrix::zeros(n, n));
                    b.df.push(DMatrix::zeros(n, n));
                    b.g.push(e);
                    b.is_d.push(false);
                    x.push(xi);
                }
            }
        }
        (b, DVector::from_vec(x))
    }

    fn len(&self) -> usize {
        self.a.len()
    }

    /// (D, A) at x.
    fn assemble(&self, x: &DVector<f64>) -> (DMatrix<Complex64>, DMatrix<Complex64>) {
        let n = self.a[0].nrows();
        let mut d = DMatrix::zeros(n, n);
        let mut a = DMatrix::zeros(n, n);
        for i in 0..self.len() {
            let xi = Complex64::new(x[i], 0.0);
            a += &self.a[i] * xi;
            if self.is_d[i] {
                d += &self.d[i] * xi;
            }
        }
        (d, a)
    }

    /// G at x.
    fn assemble_g(&self, x: &DVector<f64>) -> DMatrix<Complex64> {
        let n = self.a[0].nrows();
        let mut g = DMatrix::zeros(n, n);
        for i in (0..self.len()).filter(|&i| !self.is_d[i]) {
            g += &self.g[i] * Complex64::new(x[i], 0.0);
        }
        g
    }

    /// ‖G‖²_F at x.
    fn g_norm2(&self, x: &DVector<f64>) -> f64 {
        (0..self.len()).map(|i| self.w[i] * x[i] * x[i]).sum()
    }

    /// D − ε_D (tr D / n) I at x, from D and tr D.
    fn floored(&self, d: &DMatrix<Complex64>, td: f64) -> DMatrix<Complex64> {
        let n = d.nrows();
        d - DMatrix::identity(n, n) * Complex64::new(D_FLOOR * td / n as f64, 0.0)
    }

    /// tr D at x.
    fn trace_d(&self, x: &DVector<f64>) -> f64 {
        (0..self.len()).map(|i| self.tr[i] * x[i]).sum()
    }
}

/// L⁻¹ H L⁻ᴴ for the Cholesky factor L of a Hermitian PD matrix; None if L is singular.
fn congruence(ch: &Cholesky<Complex64, Dyn>, h: &DMatrix<Complex64>) -> Option<DMatrix<Complex64>> {
    let l = ch.l_dirty();
    let y = l.solve_lower_triangular(h)?;
    l.solve_lower_triangular(&y.adjoint())
}

/// λ_max(A, D) = λ_max(L⁻¹AL⁻ᴴ), D = LLᴴ; None if D is not positive definite.
fn gen_lambda_max(d: &DMatrix<Complex64>, a: &DMatrix<Complex64>) -> Option<f64> {
    let ch = Cholesky::new(d.clone())?;
    let l = lambda_max(&congruence(&ch, a)?);
    l.is_finite().then_some(l)
}

/// Σ log of the diagonal of a Cholesky factor times 2: log det.
fn log_det(ch: &Cholesky<Complex64, Dyn>) -> f64 {
    2.0 * ch
        .l_dirty()
        .diagonal()
        .iter()
        .map(|z| z.re.ln())
        .sum::<f64>()
}

/// Re Σ X ∘ conj(Y) = Re tr(X Yᴴ) = tr(XY) for Hermitian X, Y.
fn tr_prod(x: &DMatrix<Complex64>, y: &DMatrix<Complex64>) -> f64 {
    x.iter().zip(y.iter()).map(|(a, b)| (a * b.conj()).re).sum()
}

/// The barrier problem at one level.
struct Barrier<'a> {
    b: &'a Basis,
    lam: f64,
    r_d: f64,
    r_g2: f64,
}

impl Barrier<'_> {
    /// φ at x; None outside the domain.
    fn value(&self, x: &DVector<f64>) -> Option<f64> {
        let (d, a) = self.b.assemble(x);
        let (td, q) = (self.b.trace_d(x), self.b.g_norm2(x));
        if !(td < self.r_d && q < self.r_g2) {
            return None;
        }
        let cf = Cholesky::new(&d * Complex64::new(self.lam, 0.0) - a)?;
        let cd = Cholesky::new(self.b.floored(&d, td))?;
        let v = -log_det(&cf) - log_det(&cd) - (self.r_d - td).ln() - (self.r_g2 - q).ln();
        v.is_finite().then_some(v)
    }

    /// φ, its gradient and Hessian at x; None outside the domain.
    fn derivatives(&self, x: &DVector<f64>) -> Option<(f64, DVector<f64>, DMatrix<f64>)> {
        let b = self.b;
        let p = b.len();
        let (d, a) = b.assemble(x);
        let (td, q) = (b.trace_d(x), b.g_norm2(x));
        if !(td < self.r_d && q < self.r_g2) {
            return None;
        }
        let lam = Complex64::new(self.lam, 0.0);
        let cf = Cholesky::new(&d * lam - a)?;
        let cd = Cholesky::new(b.floored(&d, td))?;
        let (sd, sg) = (self.r_d - td, self.r_g2 - q);
        let f = -log_det(&cf) - log_det(&cd) - sd.ln() - sg.ln();
        if !f.is_finite() {
            return None;
        }
        // Wᵢ = L_F⁻¹FᵢL_F⁻ᴴ with Fᵢ = λEᵢ − Aᵢ; Vᵢ = L_D⁻¹EᵢL_D⁻ᴴ.
        let w = (0..p)
            .map(|i| congruence(&cf, &(&b.d[i] * lam - &b.a[i])))
            .collect::<Option<Vec<_>>>()?;
        let mut v: Vec<Option<DMatrix<Complex64>>> = Vec::with_capacity(p);
        for i in 0..p {
            v.push(if b.is_d[i] {
                Some(congruence(&cd, &b.df[i])?)
            } else {
                None
            });
        }
        let mut g = DVector::zeros(p);
        let mut h = DMatrix::zeros(p, p);
        for i in 0..p {
            g[i] = -w[i].trace().re + b.tr[i] / sd + 2.0 * b.w[i] * x[i] / sg;
            if let Some(vi) = &v[i] {
                g[i] -= vi.trace().re;
            }
            for j in 0..=i {
                let mut hij = tr_prod(&w[i], &w[j])
                    + b.tr[i] * b.tr[j] / (sd * sd)
                    + 4.0 * b.w[i] * x[i] * b.w[j] * x[j] / (sg * sg);
                if let (Some(vi), Some(vj)) = (&v[i], &v[j]) {
                    hij += tr_prod(vi, vj);
                }
                if i == j {
                    hij += 2.0 * b.w[i] / sg;
                }
                h[(i, j)] = hij;
                h[(j, i)] = hij;
            }
        }
        Some((f, g, h))
    }

    /// Damped Newton from a point of the domain to (near) the analytic center.
    fn center(&self, mut x: DVector<f64>) -> DVector<f64> {
        for _ in 0..MAX_NEWTON {
            let Some((f, g, h)) = self.derivatives(&x) else {
                break;
            };
            let Some(dx) = newton_step(&h, &g) else {
                break;
            };
            let dec2 = -g.dot(&dx);
            if dec2.is_nan() || dec2 <= 1e-9 {
                break;
            }
            let dec = dec2.sqrt();
            let mut t = if dec > 0.25 { 1.0 / (1.0 + dec) } else { 1.0 };
            let mut moved = false;
            for _ in 0..30 {
                let xn = &x + &dx * t;
                if self.value(&xn).is_some_and(|fv| fv <= f) {
                    x = xn;
                    moved = true;
                    break;
                }
                t *= 0.5;
            }
            if !moved {
                break;
            }
        }
        x
    }
}

/// The Newton step −H⁻¹g, with H scaled to a unit diagonal and, where that is numerically
/// singular (a direction of G that does not change A, e.g. when M's block has some symmetry,
/// is curved only by the weak norm barrier), shifted by the smallest multiple of I from
/// 1e-12 on that makes the Cholesky factorization succeed.
fn newton_step(h: &DMatrix<f64>, g: &DVector<f64>) -> Option<DVector<f64>> {
    let p = h.nrows();
    let sd = DVector::from_fn(p, |i, _| 1.0 / h[(i, i)].max(f64::MIN_POSITIVE).sqrt());
    let hs = DMatrix::from_fn(p, p, |i, j| h[(i, j)] * sd[i] * sd[j]);
    let gs = g.component_mul(&sd);
    let mut shift = 1e-12;
    while shift < 1.0 {
        if let Some(ch) = Cholesky::new(&hs + DMatrix::identity(p, p) * shift) {
            let y = ch.solve(&gs);
            let dx = -y.component_mul(&sd);
            return dx.iter().all(|z| z.is_finite()).then_some(dx);
        }
        shift *= 100.0;
    }
    None
}

/// (D, G) and λ_max(A, D) at the best point found from (d0, g0) (D ≻ 0 commuting with Δ, G
/// Hermitian on the real blocks, both n×n); None if the start is not strictly feasible.
pub(super) fn minimize(
    m: &DMatrix<Complex64>,
    s: &BlockStructure,
    d0: &DMatrix<Complex64>,
    g0: &DMatrix<Complex64>,
) -> Option<(DMatrix<Complex64>, DMatrix<Complex64>, f64)> {
    let n = m.nrows();
    let t0: f64 = d0.diagonal().iter().map(|z| z.re).sum();
    if !(t0 > 0.0 && t0.is_finite()) {
        return None;
    }
    // (D, G) scaled to tr D = n: the bound does not change.
    let sc = Complex64::new(n as f64 / t0, 0.0);
    let mut d0 = d0 * sc;
    let eye = DMatrix::<Complex64>::identity(n, n);
    if Cholesky::new(&d0 - &eye * Complex64::new(D_FLOOR, 0.0)).is_none() {
        // A start below the floor (the factored optimizer's D can be nearly singular) is
        // lifted above it.
        d0 += &eye * Complex64::new(2.0 * D_FLOOR, 0.0);
    }
    let (b, mut x) = Basis::new(m, s, &d0, &(g0 * sc));
    let (d, a) = b.assemble(&x);
    let lx = gen_lambda_max(&d, &a)?;
    let scale = m.norm_squared().max(f64::MIN_POSITIVE);
    let r_d = 2.0 * n as f64;
    let r_g = (1e3 * r_d * m.norm()).max(4.0 * b.g_norm2(&x).sqrt());
    let mut best = (lx, x.clone());
    let mut lam = lx + START_GAP * lx.abs().max(1e-6 * scale);
    for _ in 0..MAX_LEVELS {
        if best.0 <= 0.0 {
            break;
        }
        let bar = Barrier {
            b: &b,
            lam,
            r_d,
            r_g2: r_g * r_g,
        };
        x = bar.center(x);
        let (d, a) = b.assemble(&x);
        let Some(l) = gen_lambda_max(&d, &a) else {
            break;
        };
        if l < best.0 {
            best = (l, x.clone());
        }
        // The center is strictly inside the level set, so l < λ; the gap λ − l bounds how far
        // the level is above the value reached.
        let gap = lam - l;
        if gap.is_nan() || gap <= GAP_TOL * l.abs().max(1e-6 * scale) {
            break;
        }
        lam = l + THETA * gap;
    }
    let (d, _) = b.assemble(&best.1);
    let g = b.assemble_g(&best.1);
    Some((d, g, best.0))
}

/// The scalings of [`super::MuUpper`] from a solution (D, G): P = D^{1/2} block by block, X = PMP⁻¹,
/// Ĝ = P⁻¹GP⁻¹ (so that XᴴX + j(ĜX − XᴴĜ) = P⁻¹(MᴴDM + j(GM − MᴴG))P⁻¹).
pub(super) fn scalings(
    s: &BlockStructure,
    d: &DMatrix<Complex64>,
    g: &DMatrix<Complex64>,
) -> Option<(DMatrix<Complex64>, DMatrix<Complex64>)> {
    let n = d.nrows();
    let mut p = DMatrix::zeros(n, n);
    for (i, blk) in s.blocks().iter().enumerate() {
        let rr = s.rows_of(i);
        if is_mat(blk) {
            let sub = d
                .view((rr.start, rr.start), (rr.len(), rr.len()))
                .into_owned();
            p.view_mut((rr.start, rr.start), (rr.len(), rr.len()))
                .copy_from(&hermitian_sqrt(&sub));
        } else {
            let v = d[(rr.start, rr.start)].re;
            if v.is_nan() || v <= 0.0 {
                return None;
            }
            for q in rr {
                p[(q, q)] = Complex64::new(v.sqrt(), 0.0);
            }
        }
    }
    let pinv = p.clone().try_inverse()?;
    let gh = &pinv * g * &pinv;
    let gh = (&gh + gh.adjoint()) * Complex64::new(0.5, 0.0);
    Some((p, gh))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The barrier's gradient and Hessian against central differences.
    #[test]
    fn barrier_derivatives_match_differences() {
        let s = BlockStructure::from_blk(&[[-2, 0], [1, 1], [-1, 0]]).unwrap();
        let m = DMatrix::from_fn(4, 4, |i, j| {
            Complex64::new(
                ((i * 5 + j * 3) % 7) as f64 / 3.0 - 1.0,
                ((i + 3 * j) % 5) as f64 / 2.0 - 1.0,
            )
        });
        let mut d0 = DMatrix::<Complex64>::identity(4, 4);
        d0[(0, 1)] = Complex64::new(0.2, 0.1);
        d0[(1, 0)] = Complex64::new(0.2, -0.1);
        let mut g0 = DMatrix::<Complex64>::zeros(4, 4);
        g0[(0, 0)] = Complex64::new(0.3, 0.0);
        g0[(0, 1)] = Complex64::new(-0.1, 0.2);
        g0[(1, 0)] = Complex64::new(-0.1, -0.2);
        g0[(3, 3)] = Complex64::new(0.4, 0.0);
        let (b, x) = Basis::new(&m, &s, &d0, &g0);
        assert_eq!(b.len(), 4 + 1 + 1 + 4 + 1);
        let (d, a) = b.assemble(&x);
        let lam = gen_lambda_max(&d, &a).unwrap() + 1.0;
        let bar = Barrier {
            b: &b,
            lam,
            r_d: 10.0,
            r_g2: 50.0,
        };
        let (_, g, h) = bar.derivatives(&x).unwrap();
        let step = 1e-6;
        for k in 0..b.len() {
            let mut xp = x.clone();
            xp[k] += step;
            let mut xm = x.clone();
            xm[k] -= step;
            let fd = (bar.value(&xp).unwrap() - bar.value(&xm).unwrap()) / (2.0 * step);
            assert!(
                (fd - g[k]).abs() <= 1e-6 * (1.0 + fd.abs()),
                "grad {k}: {} vs {fd}",
                g[k]
            );
            let gp = bar.derivatives(&xp).unwrap().1;
            let gm = bar.derivatives(&xm).unwrap().1;
            for j in 0..b.len() {
                let hd = (gp[j] - gm[j]) / (2.0 * step);
                assert!(
                    (hd - h[(j, k)]).abs() <= 1e-5 * (1.0 + hd.abs()),
                    "hess {j},{k}: {} vs {hd}",
                    h[(j, k)]
                );
            }
        }
    }

    /// The convex form converges from a poor start (D = I, G = 0) to the value it reaches
    /// from the factored optimizer's result: there are no spurious stationary points.
    #[test]
    fn converges_from_identity_to_the_polished_value() {
        let mut state = 0x5EED_u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for blk in [
            &[[-2, 0], [1, 1]][..],
            &[[-1, 0], [2, 0]],
            &[[-1, 0], [-1, 0], [2, 2]],
        ] {
            let s = BlockStructure::from_blk(blk).unwrap();
            let n = s.m_shape().0;
            for _ in 0..5 {
                let m = DMatrix::from_fn(n, n, |_, _| Complex64::new(rnd(), rnd()));
                let polished = crate::mu_upper(&m, &s).unwrap().value;
                let eye = DMatrix::identity(n, n);
                let (d, g, l) = minimize(&m, &s, &eye, &DMatrix::zeros(n, n)).unwrap();
                let (p, gh) = scalings(&s, &d, &g).unwrap();
                let x = &p * &m * p.clone().try_inverse().unwrap();
                let h = x.adjoint() * &x + (&gh * &x - x.adjoint() * &gh) * J;
                let cert = h.symmetric_eigenvalues().max().max(0.0).sqrt();
                let beta = l.max(0.0).sqrt();
                assert!(
                    (cert - beta).abs() <= 1e-9 * beta.max(1e-300),
                    "{cert} vs {beta}"
                );
                assert!(
                    (beta - polished).abs() <= 1e-9 * polished,
                    "{blk:?}: from I {beta} vs polished {polished}"
                );
            }
        }
    }
}
