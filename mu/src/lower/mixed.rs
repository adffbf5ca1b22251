//! Lower bound of μ with repeated real scalar blocks (mixed μ).
//!
//! References: P. M. Young and J. C. Doyle, "A lower bound for the mixed μ problem", IEEE TAC
//! 42(1), 1997 (μ is the largest real spectral radius of QM over the unit ball of the
//! structure, so a lower bound needs a *real* critical eigenvalue); K. Zhou, J. C. Doyle,
//! K. Glover, *Robust and Optimal Control* (1996), §10.2 (the LFT / Schur-complement split
//! used here).
//!
//! Method (a search of our own, not Young–Doyle's power iteration). Order M's channels real
//! first, `M = [M_RR M_RC; M_CR M_CC]`, and `Δ = diag(Δ_r, Δ_c)`. Then
//!
//! ```text
//!   det(I − MΔ) = det(I − M_RR Δ_r) · det(I − M̃ Δ_c),
//!   M̃ = M_CC + M_CR Δ_r (I − M_RR Δ_r)⁻¹ M_RC,
//! ```
//!
//! so for real values δ (`Δ_r = diag(δᵢ I)`), the complex Δ_c of the complex lower bound of
//! M̃ (certified, σ̄(Δ_c) = 1/μ_c(M̃)) gives a destabilizing Δ with
//! `1/σ̄(Δ) = min(1/‖δ‖∞, μ_c(M̃(δ)))`. That value is maximized over δ: along the ray
//! δ = t·v through each sign pattern v (every vertex of the box for up to [`MAX_ENUM`] real
//! blocks, otherwise seeded vertices; a log grid in t, then golden section), then over each
//! δᵢ alone from the best point (uniform grid, golden section). Without complex blocks the
//! candidates are the real eigenvalues of `M_RR diag(v)` at the vertices and, with two or
//! more real blocks, the real roots of one scalar block's reduced 1×1 M̃ along the other
//! blocks' vertex rays (`real_roots`).
//! Without complex blocks the condition is a real eigenvalue λ of `M_RR diag(v)` (β = |λ|).
//! Every candidate is checked on the full M (σ_min(I − MΔ)) and kept only if it certifies.
//!
//! The bound is valid whatever the search finds; it is exact for one repeated real block
//! (the largest real eigenvalue of M in modulus) and reaches μ when the worst real values sit
//! at vertices, the usual case at the μ peak, but can be below μ when they are interior.
//! Real μ is discontinuous in M: for complex M and one real block, 0 is often the answer
//! (no real δ makes I − MΔ singular), and that is what is returned then.

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::{
    CERT_TOL, MuLower, POWER_ITERS, POWER_TOL, from_power, mu_lower, power, power_starts,
    sigma_max, sigma_max_blocks, trivial,
};
use crate::structure::{Block, BlockStructure};
use crate::{Error, Result};

/// Up to this many real blocks every vertex of the box is tried (2^k patterns); beyond it,
/// `SAMPLED` seeded vertices.
const MAX_ENUM: usize = 4;
const SAMPLED: usize = 16;
/// Grid points of each 1-D search, then golden-section steps (0.618 per step: 24 steps take
/// a grid cell to ~1e-5 of its width).
const GRID: usize = 16;
const GOLDEN: usize = 24;
/// Log-grid points of the root search of the real-only case.
const ROOT_GRID: usize = 64;

fn c(x: f64) -> Complex64 {
    Complex64::new(x, 0.0)
}

/// The channels of a set of blocks: M's rows and columns.
fn channels(s: &BlockStructure, blocks: &[usize]) -> (Vec<usize>, Vec<usize>) {
    let rows = blocks.iter().flat_map(|&i| s.rows_of(i)).collect();
    let cols = blocks.iter().flat_map(|&i| s.cols_of(i)).collect();
    (rows, cols)
}

fn select(m: &DMatrix<Complex64>, rows: &[usize], cols: &[usize]) -> DMatrix<Complex64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

struct Split {
    real: Vec<usize>,
    cplx: Vec<usize>,
    /// Repetition of each real block (its δ multiplies I_k).
    k: Vec<usize>,
    rr: DMatrix<Complex64>,
    rc: DMatrix<Complex64>,
    cr: DMatrix<Complex64>,
    cc: DMatrix<Complex64>,
    sub: Option<BlockStructure>,
    /// σ̄(M), the scale of every certificate (computed once, not per candidate).
    sigma_m: f64,
}

fn split(m: &DMatrix<Complex64>, s: &BlockStructure) -> Result<Split> {
    let (real, cplx): (Vec<usize>, Vec<usize>) =
        (0..s.len()).partition(|&i| matches!(s.blocks()[i], Block::RepeatedReal(_)));
    split_as(m, s, real, cplx)
}

/// The split with the blocks `real` closed as real values and `cplx` kept in M̃.
fn split_as(
    m: &DMatrix<Complex64>,
    s: &BlockStructure,
    real: Vec<usize>,
    cplx: Vec<usize>,
) -> Result<Split> {
    let (r_rows, r_cols) = channels(s, &real);
    let (c_rows, c_cols) = channels(s, &cplx);
    let sub = if cplx.is_empty() {
        None
    } else {
        Some(BlockStructure::new(
            cplx.iter().map(|&i| s.blocks()[i]).collect(),
        )?)
    };
    let k = real.iter().map(|&i| s.rows_of(i).len()).collect();
    Ok(Split {
        rr: select(m, &r_rows, &r_cols),
        rc: select(m, &r_rows, &c_cols),
        cr: select(m, &c_rows, &r_cols),
        cc: select(m, &c_rows, &c_cols),
        real,
        cplx,
        k,
        sub,
        sigma_m: sigma_max(m),
    })
}

/// The diagonal of Δ_r·β for the sign pattern `v` (one value per real block).
fn real_diag(k: &[usize], v: &[f64]) -> Vec<f64> {
    k.iter()
        .zip(v)
        .flat_map(|(&n, &x)| std::iter::repeat_n(x, n))
        .collect()
}

/// M̃ for Δ_r = diag(dr); `None` when I − M_RR Δ_r is singular to working precision.
fn reduced(sp: &Split, dr: &[f64]) -> Option<DMatrix<Complex64>> {
    let n = dr.len();
    let delta_r = DMatrix::from_fn(n, n, |i, j| if i == j { c(dr[i]) } else { c(0.0) });
    let a = DMatrix::<Complex64>::identity(n, n) - &sp.rr * &delta_r;
    let x = a.lu().solve(&sp.rc)?;
    if !x.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        return None;
    }
    Some(&sp.cc + &sp.cr * delta_r * x)
}

/// Δ on the full structure from the real values `dr` (per real block) and the complex
/// blocks' Δ_c (in the sub-structure's layout), with its certificate on M.
fn assemble(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    sp: &Split,
    dr: &[f64],
    dc: Option<&DMatrix<Complex64>>,
) -> Option<MuLower> {
    let (p, q) = s.m_shape();
    let mut delta = DMatrix::<Complex64>::zeros(q, p);
    for (t, &i) in sp.real.iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        for j in 0..rr.len() {
            delta[(cc.start + j, rr.start + j)] = c(dr[t]);
        }
    }
    if let (Some(dc), Some(sub)) = (dc, sp.sub.as_ref()) {
        for (t, &i) in sp.cplx.iter().enumerate() {
            let (rr, cc) = (s.rows_of(i), s.cols_of(i));
            let (sr, sc) = (sub.rows_of(t), sub.cols_of(t));
            delta
                .view_mut((cc.start, rr.start), (cc.len(), rr.len()))
                .copy_from(&dc.view((sc.start, sr.start), (sc.len(), sr.len())));
        }
    }
    let sd = sigma_max_blocks(s, &delta);
    if !(sd.is_finite() && sd > 0.0) {
        return None;
    }
    let imd = DMatrix::<Complex64>::identity(p, p) - m * &delta;
    let smin = imd.singular_values().min();
    let check = smin / (1.0 + sp.sigma_m * sd);
    (check <= CERT_TOL).then(|| MuLower {
        value: 1.0 / sd,
        det_check: check,
        det_abs: imd.determinant().norm(),
        delta,
    })
}

/// The sign patterns tried: every vertex for few real blocks, else seeded ones.
fn patterns(nr: usize) -> Vec<Vec<f64>> {
    if nr <= MAX_ENUM {
        return (0..1usize << nr)
            .map(|bits| {
                (0..nr)
                    .map(|i| if bits >> i & 1 == 1 { -1.0 } else { 1.0 })
                    .collect()
            })
            .collect();
    }
    let mut state = 0xB0B5_u64;
    let mut out = vec![vec![1.0; nr]];
    for _ in 1..SAMPLED {
        out.push(
            (0..nr)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    if state >> 63 == 1 { -1.0 } else { 1.0 }
                })
                .collect(),
        );
    }
    out
}

/// Real-only candidates: Δ_r = diag(v)/λ for each real eigenvalue λ of M_RR diag(v), Δ_c = 0.
fn real_only(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    sp: &Split,
    v: &[f64],
    best: &mut Option<MuLower>,
) {
    let dv = real_diag(&sp.k, v);
    let n = dv.len();
    let a = DMatrix::from_fn(n, n, |i, j| sp.rr[(i, j)] * dv[j]);
    let Some(ev) = nalgebra::Schur::try_new(a, 1e-15, 10_000).and_then(|t| t.eigenvalues()) else {
        return;
    };
    for lam in ev.iter() {
        // Only a (numerically) real eigenvalue can be reached by a real Δ; the certificate
        // on M decides.
        if lam.re == 0.0 || lam.im.abs() > 1e-8 * lam.norm() {
            continue;
        }
        let dr: Vec<f64> = v.iter().map(|x| x / lam.re).collect();
        if let Some(l) = assemble(s, m, sp, &dr, None) {
            keep(best, l);
        }
    }
}

fn keep(best: &mut Option<MuLower>, l: MuLower) {
    if best.as_ref().is_none_or(|b| l.value > b.value) {
        *best = Some(l);
    }
}

/// Only real blocks, at least two: one scalar block (k = 1) at a time is the pivot, kept in
/// M̃ (1×1); along rays δ = t·v of the others' vertices, the roots of Im M̃(t) = 0 (sign
/// changes on a log grid, then bisection) give a real δ_p = 1/M̃(t) closing the loop, value
/// min(1/t, |M̃(t)|). Real μ is reached on such curves, not at isolated vertices.
fn real_roots(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    nr: usize,
    beta_max: f64,
    best: &mut Option<MuLower>,
) -> Result<()> {
    // Called only when every block is real, so the real blocks are the blocks 0..nr.
    debug_assert_eq!(nr, s.len());
    for p in 0..nr {
        if s.rows_of(p).len() != 1 {
            continue;
        }
        let others: Vec<usize> = (0..nr).filter(|&i| i != p).collect();
        let sp = split_as(m, s, others, vec![p])?;
        let mt_at = |v: &[f64], t: f64| -> Option<Complex64> {
            let d: Vec<f64> = v.iter().map(|x| x * t).collect();
            reduced(&sp, &real_diag(&sp.k, &d)).map(|x| x[(0, 0)])
        };
        for v in patterns(nr - 1) {
            let ts: Vec<f64> = (0..ROOT_GRID)
                .map(|j| 1e-4 / beta_max * 1e8f64.powf(j as f64 / (ROOT_GRID - 1) as f64))
                .collect();
            let vals: Vec<Option<Complex64>> = ts.iter().map(|&t| mt_at(&v, t)).collect();
            for j in 1..ROOT_GRID {
                let (Some(a), Some(b)) = (vals[j - 1], vals[j]) else {
                    continue;
                };
                if a.im.signum() == b.im.signum() {
                    continue;
                }
                let (mut lo, mut hi, mut flo) = (ts[j - 1], ts[j], a.im);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let Some(fm) = mt_at(&v, mid) else { break };
                    if fm.im.signum() == flo.signum() {
                        lo = mid;
                        flo = fm.im;
                    } else {
                        hi = mid;
                    }
                }
                let t = 0.5 * (lo + hi);
                let Some(z) = mt_at(&v, t) else { continue };
                if z.re == 0.0 {
                    continue;
                }
                let d: Vec<f64> = v.iter().map(|x| x * t).collect();
                let dc = DMatrix::from_element(1, 1, c(1.0 / z.re));
                if let Some(l) = assemble(s, m, &sp, &d, Some(&dc)) {
                    keep(best, l);
                }
            }
        }
    }
    Ok(())
}

/// Mixed lower bound (module docs). `beta_max` bounds the search from above (an upper bound
/// of μ, or σ̄(M)).
pub(crate) fn mixed_lower(
    m: &DMatrix<Complex64>,
    s: &BlockStructure,
    restarts: usize,
    beta_max: f64,
) -> Result<MuLower> {
    s.check(m)?;
    if !(beta_max.is_finite() && beta_max >= 0.0) {
        return Err(Error::Argument {
            what: "mixed lower bound".into(),
            why: format!("the search bound {beta_max} must be finite and ≥ 0"),
        });
    }
    let (p, q) = s.m_shape();
    let sp = split(m, s)?;
    let nr = sp.real.len();
    let mut best: Option<MuLower> = None;
    let pats = patterns(nr);
    for v in &pats {
        real_only(s, m, &sp, v, &mut best);
    }
    if sp.sub.is_none() && nr >= 2 && beta_max > 0.0 {
        real_roots(s, m, nr, beta_max, &mut best)?;
    }
    if sp.sub.is_some() && beta_max > 0.0 {
        // δ = 0: the complex blocks alone.
        let zero = vec![0.0; nr];
        if let Some(x) = value_at(s, m, &sp, &zero, restarts) {
            keep(&mut best, x);
        }
        let inner = restarts.min(1);
        // Rays δ = t·v through each vertex v, then coordinate searches from the best point.
        let mut at = zero;
        for v in &pats {
            let f = |t: f64| {
                let d: Vec<f64> = v.iter().map(|x| x * t).collect();
                value_at(s, m, &sp, &d, inner)
            };
            if let Some((t, x)) = maximize_1d(f, 1e-4 / beta_max, 1e4 / beta_max, true) {
                if best.as_ref().is_none_or(|b| x.value > b.value) {
                    at = v.iter().map(|x| x * t).collect();
                }
                keep(&mut best, x);
            }
        }
        for i in 0..nr {
            let reach = 1.0 / best.as_ref().map_or(beta_max, |b| b.value).max(1e-300);
            let base = at.clone();
            let f = |t: f64| {
                let mut d = base.clone();
                d[i] = t;
                value_at(s, m, &sp, &d, inner)
            };
            if let Some((t, x)) = maximize_1d(f, -reach, reach, false) {
                if best.as_ref().is_none_or(|b| x.value > b.value) {
                    at[i] = t;
                }
                keep(&mut best, x);
            }
        }
    }
    Ok(best.unwrap_or_else(|| trivial(p, q)))
}

/// The certified bound at the real values δ (one per real block): Δ_c from the complex lower
/// bound of M̃(δ), Δ = diag(δ, Δ_c), value 1/σ̄(Δ) = min(1/‖δ‖∞, μ_c(M̃)).
fn value_at(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    sp: &Split,
    delta_r: &[f64],
    restarts: usize,
) -> Option<MuLower> {
    let mt = reduced(sp, &real_diag(&sp.k, delta_r))?;
    let sub = sp.sub.as_ref()?;
    // The vector power iteration from M̃'s top singular direction first (µs); the full
    // complex lower bound with its restarts only when that start does not certify.
    let fast = power_starts(&mt, 0).first().and_then(|b0| {
        power::power_vectors(sub, &mt, b0, POWER_ITERS, POWER_TOL)
            .and_then(|pt| from_power(sub, &mt, &pt))
    });
    let l = match fast {
        Some(l) => l,
        None => mu_lower(&mt, sub, restarts).ok()?,
    };
    if !(l.value > 0.0 && l.det_check <= CERT_TOL) {
        return None;
    }
    assemble(s, m, sp, delta_r, Some(&l.delta))
}

/// Maximizes the certified value of `f` over [lo, hi] (log-spaced grid when `log`, else
/// uniform), then golden-section refinement between the best point's grid neighbours.
/// Returns the argument and the best certified point seen.
fn maximize_1d(
    f: impl Fn(f64) -> Option<MuLower>,
    lo: f64,
    hi: f64,
    log: bool,
) -> Option<(f64, MuLower)> {
    let at = |j: usize| {
        let u = j as f64 / (GRID - 1) as f64;
        if log {
            lo * (hi / lo).powf(u)
        } else {
            lo + (hi - lo) * u
        }
    };
    let score = |x: &Option<MuLower>| x.as_ref().map_or(-1.0, |l| l.value);
    let mut best: Option<(f64, MuLower)> = None;
    let mut jbest = 0;
    for j in 0..GRID {
        let t = at(j);
        if let Some(x) = f(t) {
            if best.as_ref().is_none_or(|(_, b)| x.value > b.value) {
                best = Some((t, x));
                jbest = j;
            }
        }
    }
    best.as_ref()?;
    let (mut a, mut b) = (at(jbest.saturating_sub(1)), at((jbest + 1).min(GRID - 1)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN {
        let keep_pt = |t: f64, x: &Option<MuLower>, best: &mut Option<(f64, MuLower)>| {
            if let Some(x) = x {
                if best.as_ref().is_none_or(|(_, b)| x.value > b.value) {
                    *best = Some((t, x.clone()));
                }
            }
        };
        keep_pt(x1, &f1, &mut best);
        keep_pt(x2, &f2, &mut best);
        if score(&f1) >= score(&f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn one_real_block_is_the_real_spectral_radius() {
        // Eigenvalues 2, −3, 0.5 (real) after a similarity: μ over δI₃ (δ real) is 3.
        let t = dmatrix![1.0, 2.0, 0.0; 0.0, 1.0, 1.0; 1.0, 0.0, 1.0];
        let ti = t.clone().try_inverse().unwrap();
        let a = &t * DMatrix::from_diagonal(&nalgebra::dvector![2.0, -3.0, 0.5]) * ti;
        let m = a.map(c);
        let s = BlockStructure::from_blk(&[[-3, 0]]).unwrap();
        let l = mixed_lower(&m, &s, 2, 10.0).unwrap();
        assert!((l.value - 3.0).abs() < 1e-12, "{}", l.value);
        assert!(l.delta.iter().all(|z| z.im == 0.0));
        assert!(l.det_check < 1e-12);
    }

    #[test]
    fn no_real_perturbation_destabilizes_j_identity() {
        // det(I − jδI) = (1 − jδ)² ≠ 0 for real δ: real μ is 0.
        let m = DMatrix::from_diagonal(&nalgebra::dvector![
            Complex64::new(0.0, 1.0),
            Complex64::new(0.0, 1.0)
        ]);
        let s = BlockStructure::from_blk(&[[-2, 0]]).unwrap();
        let l = mixed_lower(&m, &s, 2, 1.0).unwrap();
        assert_eq!(l.value, 0.0);
    }

    #[test]
    fn real_and_complex_loop_reaches_the_complex_value() {
        // M = [0 a; b 0]: det(I − MΔ) = 1 − ab δ_r δ_c, so μ = √|ab| with a real δ_r (the
        // complex δ_c takes the phase), the same as with two complex scalars.
        let (a, b) = (Complex64::new(3.0, 1.0), Complex64::new(-0.5, 2.0));
        let m = dmatrix![c(0.0), a; b, c(0.0)];
        let s = BlockStructure::from_blk(&[[-1, 0], [1, 1]]).unwrap();
        let l = mixed_lower(&m, &s, 2, 10.0).unwrap();
        let mu = (a * b).norm().sqrt();
        assert!((l.value - mu).abs() < 1e-6 * mu, "{} vs {mu}", l.value);
        assert_eq!(l.delta[(0, 0)].im, 0.0);
        assert!(l.det_check < 1e-10);
    }

    #[test]
    fn two_real_scalars_match_a_brute_force_root_scan() {
        // det(I − MΔ) = 1 − m₁₁δ₁ − m₂₂δ₂ + det(M)δ₁δ₂ = 0 ⇔ δ₂ = (1 − m₁₁δ₁)/(m₂₂ − det δ₁),
        // which must be real: scan δ₁ for roots of its imaginary part, μ = 1/min max(|δ₁|, |δ₂|).
        let s = BlockStructure::from_blk(&[[-1, 0], [-1, 0]]).unwrap();
        let mut state = 0x2F00_u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let cases: Vec<DMatrix<Complex64>> = (0..20)
            .map(|_| DMatrix::from_fn(2, 2, |_, _| Complex64::new(rnd(), rnd())))
            .collect();
        let mut positive = 0;
        for m in cases {
            let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
            let f = |d1: f64| (c(1.0) - m[(0, 0)] * d1) / (m[(1, 1)] - det * d1);
            let (mut best, lim, n) = (f64::INFINITY, 50.0, 20_000);
            for k in 0..n {
                let (mut a, mut b) = (-lim + 2.0 * lim * k as f64 / n as f64, 0.0);
                b += a + 2.0 * lim / n as f64;
                if f(a).im.signum() == f(b).im.signum() {
                    continue;
                }
                let sa = f(a).im.signum();
                for _ in 0..80 {
                    let mid = 0.5 * (a + b);
                    if f(mid).im.signum() == sa {
                        a = mid
                    } else {
                        b = mid
                    }
                }
                let d2 = f(a);
                if d2.im.abs() < 1e-9 * d2.norm() {
                    best = best.min(a.abs().max(d2.re.abs()));
                }
            }
            let mu = 1.0 / best;
            if mu > 0.0 {
                positive += 1;
            }
            let l = mixed_lower(&m, &s, 2, 1e3).unwrap();
            assert!(
                (l.value - mu).abs() <= 1e-8 * mu,
                "{} vs brute force {mu}",
                l.value
            );
            assert!(l.delta.iter().all(|z| z.im == 0.0), "{}", l.delta);
            if l.value > 0.0 {
                assert!(l.det_check <= 1e-10, "{}", l.det_check);
            }
        }
        assert!(positive >= 5, "only {positive} of 20 cases have real μ > 0");
    }
}
