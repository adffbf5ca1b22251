//! Lower bound of μ for complex structures: a perturbation Δ in the structure with
//! det(I − MΔ) = 0 gives μ_Δ(M) ≥ 1/σ̄(Δ).
//!
//! References: A. Packard, M. K. H. Fan and J. C. Doyle, "A power method for the structured
//! singular value", Proc. 27th IEEE CDC, 1988; A. Packard and J. C. Doyle, "The complex
//! structured singular value", Automatica 29(1), 1993, §9 (μ = max ρ(MQ) over block-unitary
//! Q, and the power iteration); P. M. Young and J. C. Doyle, "A lower bound for the mixed μ
//! problem", IEEE TAC 42(1), 1997.
//!
//! Method. For Q in the unit ball of the structure, with λ the eigenvalue of MQ of largest
//! modulus, Δ = Q/λ makes I − MΔ singular and σ̄(Δ) ≤ 1/|λ|. Each step takes the right and
//! left eigenvectors x, y of MQ (MQx = λx, yᴴMQ = λyᴴ; by inverse iteration on the Schur
//! eigenvalue), the first-order change dλ = yᴴM dQ x / (yᴴx), and replaces every block of Q by
//! the maximizer of that linearization over the ball: for a full block the rank-one
//! Qᵢ = e^{iφ} gᵢxᵢᴴ/(‖gᵢ‖‖xᵢ‖) with g = Mᴴy, for a repeated scalar the phase qᵢI (the
//! alignment conditions of Packard–Doyle's power iteration). A step that does not increase
//! |λ| is damped (convex combinations stay in the ball). Deterministic restarts: the top
//! singular pairs of the D-scaled matrix (aligned as above), Q = I, and seeded random phases.

use nalgebra::{DMatrix, DVector, SVD, Schur};
use num_complex::Complex64;

use crate::structure::{Block, BlockStructure};
use crate::upper::hermitian::{gram, lambda_max, mul_adj_into, mul_into};
use crate::{Error, Result};

pub(crate) mod mixed;
pub(crate) mod power;

/// A certified lower bound of μ.
#[derive(Debug, Clone)]
pub struct MuLower {
    /// 1/σ̄(Δ), evaluated directly.
    pub value: f64,
    /// The destabilizing perturbation (Σrᵢ × Σcᵢ, in the structure); zero, with `value` 0 and
    /// `det_check` 1, when no start gave MQ a nonzero eigenvalue (e.g. M = 0).
    pub delta: DMatrix<Complex64>,
    /// Relative distance of I − MΔ from singularity (≈ ε for a certificate): an upper bound
    /// of σ_min(I − MΔ)/(1 + σ̄(M)σ̄(Δ)), namely ‖(I − MΔ)x‖/(1 + c·σ̄(Δ)) at the computed unit
    /// null vector x, with c ≤ σ̄(M) the largest column norm of M (a smaller c only makes the
    /// check larger). There is an E with ‖E‖ = ‖(I − MΔ)x‖ making I − MΔ − E singular.
    pub det_check: f64,
    /// |det(I − MΔ)|.
    pub det_abs: f64,
}

fn c(re: f64) -> Complex64 {
    Complex64::new(re, 0.0)
}

/// Dominant eigenvalue of a square complex matrix with right and left eigenvectors.
fn dominant(a: &DMatrix<Complex64>) -> Option<(Complex64, DVector<Complex64>, DVector<Complex64>)> {
    let n = a.nrows();
    let ev = Schur::try_new(a.clone(), 1e-15, 10_000)?.eigenvalues()?;
    let lam = *ev.iter().max_by(|p, q| p.norm().total_cmp(&q.norm()))?;
    if lam.norm() == 0.0 {
        // Nilpotent MQ: no eigenvalue to follow; report ρ = 0 with a unit vector.
        let e = DVector::from_fn(n, |i, _| c(if i == 0 { 1.0 } else { 0.0 }));
        return Some((lam, e.clone(), e));
    }
    let scale = a.norm();
    let shift = lam + Complex64::new(scale * 1e-13, scale * 1e-13);
    let eye = DMatrix::<Complex64>::identity(n, n);
    let lu = (a - &eye * shift).lu();
    let lu_h = (a.adjoint() - &eye * shift.conj()).lu();
    let start = DVector::from_fn(n, |i, _| Complex64::new(1.0 + 0.1 * i as f64, 0.3));
    let mut x = start.clone();
    let mut y = start;
    for _ in 0..3 {
        x = lu.solve(&x)?;
        x /= c(x.norm());
        y = lu_h.solve(&y)?;
        y /= c(y.norm());
    }
    if !x
        .iter()
        .chain(y.iter())
        .all(|z| z.re.is_finite() && z.im.is_finite())
    {
        return None;
    }
    Some((lam, x, y))
}

/// Q aligned to map the p-vector `x` (rows partition) toward the q-vector `g` (columns
/// partition) with the overall phase `kappa`; blocks where a vector vanishes keep `old`.
fn align(
    s: &BlockStructure,
    x: &DVector<Complex64>,
    g: &DVector<Complex64>,
    kappa: Complex64,
    old: &DMatrix<Complex64>,
) -> DMatrix<Complex64> {
    let mut q = old.clone();
    let kh = if kappa.norm() > 0.0 {
        (kappa / kappa.norm()).conj()
    } else {
        c(1.0)
    };
    for (i, b) in s.blocks().iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        let xi = x.rows(rr.start, rr.len());
        let gi = g.rows(cc.start, cc.len());
        let (nx, ng) = (xi.norm(), gi.norm());
        if nx < 1e-300 || ng < 1e-300 {
            continue;
        }
        let mut blk = q.view_mut((cc.start, rr.start), (cc.len(), rr.len()));
        match b {
            Block::Full { .. } => {
                blk.copy_from(&(gi * xi.adjoint() * (kh / (nx * ng))));
            }
            _ => {
                let z = (gi.adjoint() * xi)[(0, 0)] * kappa;
                let ph = if z.norm() > 0.0 {
                    (z / z.norm()).conj()
                } else {
                    c(1.0)
                };
                blk.fill_with_identity();
                for k in 0..rr.len() {
                    blk[(k, k)] = ph;
                }
            }
        }
    }
    q
}

/// Power iteration from the start `q0`; returns (|λ|, Q, λ).
fn power(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    q0: DMatrix<Complex64>,
    target: f64,
) -> Option<(f64, DMatrix<Complex64>, Complex64, DVector<Complex64>)> {
    let mut q = q0;
    let (mut lam, mut x, mut y) = dominant(&(m * &q))?;
    for _ in 0..200 {
        // Met the upper bound to rounding: no Δ can do better.
        if lam.norm() >= target * (1.0 - 1e-13) {
            break;
        }
        let g = m.adjoint() * &y;
        let yx = (y.adjoint() * &x)[(0, 0)];
        let kappa = if yx.norm() > 0.0 {
            lam.conj() / yx
        } else {
            lam.conj()
        };
        let target = align(s, &x, &g, kappa, &q);
        let mut alpha = 1.0;
        let mut moved = false;
        for _ in 0..8 {
            let qn = &target * c(alpha) + &q * c(1.0 - alpha);
            if let Some((ln, xn, yn)) = dominant(&(m * &qn)) {
                if ln.norm() > lam.norm() * (1.0 + 1e-15) {
                    let gain = ln.norm() / lam.norm() - 1.0;
                    q = qn;
                    lam = ln;
                    x = xn;
                    y = yn;
                    moved = gain > 1e-14;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !moved {
            break;
        }
    }
    Some((lam.norm(), q, lam, x))
}

/// Splitmix64: a tiny deterministic generator for the restart phases.
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Power-iteration lower bound with restarts (module docs). `scaled` is the D-scaled matrix
/// D M D_r⁻¹ of the upper bound (or M itself); its top singular pairs seed the iteration.
/// `target` is a known upper bound of μ: the iteration stops once it is met to rounding.
pub(crate) fn lower_with_start(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    scaled: &DMatrix<Complex64>,
    restarts: usize,
    target: f64,
) -> Result<MuLower> {
    let (p, qn) = s.m_shape();
    let mut starts = Vec::new();
    if let Some(svd) = SVD::try_new(scaled.clone(), true, true, 1e-15, 0) {
        if let (Some(u), Some(vt)) = (svd.u.as_ref(), svd.v_t.as_ref()) {
            let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
            order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
            for &j in order.iter().take(3) {
                let uj = u.column(j).into_owned();
                let vj = vt.row(j).adjoint();
                starts.push(align(s, &uj, &vj, c(1.0), &DMatrix::zeros(qn, p)));
            }
        }
    }
    starts.push(DMatrix::identity(qn, p));
    let mut state = 0x5EED_u64;
    for _ in 0..restarts {
        let x = DVector::from_fn(p, |_, _| {
            Complex64::from_polar(1.0, std::f64::consts::TAU * splitmix(&mut state))
        });
        let g = DVector::from_fn(qn, |_, _| {
            Complex64::from_polar(1.0, std::f64::consts::TAU * splitmix(&mut state))
        });
        starts.push(align(s, &x, &g, c(1.0), &DMatrix::zeros(qn, p)));
    }
    let mut best: Option<(f64, DMatrix<Complex64>, Complex64, DVector<Complex64>)> = None;
    for q0 in starts {
        if let Some(r) = power(s, m, q0, target) {
            if best.as_ref().is_none_or(|b| r.0 > b.0) {
                best = Some(r);
            }
        }
        // The restarts only matter while a gap to the upper bound remains.
        if best.as_ref().is_some_and(|b| b.0 >= target * (1.0 - 1e-13)) {
            break;
        }
    }
    let (rho, q, lam, x) = best.ok_or_else(|| Error::Argument {
        what: "M".into(),
        why: "eigenvalue computation failed in the lower-bound iteration".into(),
    })?;
    if rho <= 0.0 {
        return Ok(trivial(p, qn));
    }
    Ok(certify(s, m, &q, lam, &x).unwrap_or_else(|| trivial(p, qn)))
}

/// The trivial bound μ ≥ 0 with Δ = 0, used when MQ is nilpotent for every start tried
/// (e.g. M = 0): Δ = 0 certifies nothing, I − MΔ = I (det_check 1 says so).
pub(crate) fn trivial(p: usize, q: usize) -> MuLower {
    MuLower {
        value: 0.0,
        delta: DMatrix::zeros(q, p),
        det_check: 1.0,
        det_abs: 1.0,
    }
}

/// σ̄ of a small matrix from the largest eigenvalue of its Gram matrix (the largest singular
/// value is well conditioned: relative error ~ε).
pub(crate) fn sigma_max(x: &DMatrix<Complex64>) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let g = if x.nrows() < x.ncols() {
        gram(&x.adjoint())
    } else {
        gram(x)
    };
    if !g.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        return f64::INFINITY;
    }
    lambda_max(&g).max(0.0).sqrt()
}

/// σ̄(Δ) of a block-diagonal Δ: the largest σ̄ of its blocks.
fn sigma_max_blocks(s: &BlockStructure, delta: &DMatrix<Complex64>) -> f64 {
    (0..s.len())
        .map(|i| {
            let (rr, cc) = (s.rows_of(i), s.cols_of(i));
            sigma_max(
                &delta
                    .view((cc.start, rr.start), (cc.len(), rr.len()))
                    .into_owned(),
            )
        })
        .fold(0.0, f64::max)
}

/// The certificate of a point Q in the ball: polishes the eigenpair (λ, x) of MQ near the
/// estimate by inverse iteration (shifted by a relative 1e-10 so the shifted matrix stays
/// invertible), sets Δ = Q/λ and evaluates σ̄(Δ), ‖(I − MΔ)x‖ and |det(I − MΔ)|.
pub(crate) fn certify(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    q: &DMatrix<Complex64>,
    lam0: Complex64,
    x0: &DVector<Complex64>,
) -> Option<MuLower> {
    let n = m.nrows();
    let a = m * q;
    let mut lam = lam0;
    let mut x = x0.clone();
    let nx = x.norm();
    if nx <= 0.0 || lam.norm() <= 0.0 {
        return None;
    }
    x /= c(nx);
    let eye = DMatrix::<Complex64>::identity(n, n);
    for _ in 0..3 {
        let shift = lam * Complex64::new(1.0 + 1e-10, 1e-10);
        let Some(y) = (&a - &eye * shift).lu().solve(&x) else {
            break;
        };
        let ny = y.norm();
        if !(ny.is_finite() && ny > 0.0) {
            break;
        }
        x = y / c(ny);
        // Rayleigh quotient of the (non-normal) MQ at x.
        let ax = &a * &x;
        let l = x.dotc(&ax);
        if l.norm() <= 0.0 || !l.re.is_finite() || !l.im.is_finite() {
            break;
        }
        lam = l;
    }
    let delta = q / lam;
    let sd = sigma_max_blocks(s, &delta);
    if !(sd.is_finite() && sd > 0.0) {
        return None;
    }
    let imd = &eye - m * &delta;
    let res = (&imd * &x).norm();
    let mcol = (0..m.ncols())
        .map(|j| m.column(j).norm())
        .fold(0.0, f64::max);
    Some(MuLower {
        value: 1.0 / sd,
        det_check: res / (1.0 + mcol * sd),
        det_abs: imd.determinant().norm(),
        delta,
    })
}

/// Lower bound of μ_Δ(M), with the destabilizing Δ.
///
/// For complex structures, the power iteration of the module docs. With repeated real blocks,
/// a search over the real blocks' vertex values around the complex lower bound of the reduced
/// matrix (the `mixed` module): the Δ returned is real on the real blocks and certified like
/// the complex one, but the bound can fall below μ when the worst real values are interior.
///
/// # Errors
/// [`Error::Dimension`]/[`Error::Argument`] if `m` does not fit or is not finite.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use robctl_mu::{mu_lower, BlockStructure, Complex64};
/// let m = DMatrix::from_fn(3, 3, |i, j| Complex64::new((i + 2 * j) as f64, (i * j) as f64 - 1.0));
/// let s = BlockStructure::from_blk(&[[1, 1], [2, 2]]).unwrap();
/// let lb = mu_lower(&m, &s, 4).unwrap();
/// // Certificate: I − MΔ is singular and σ̄(Δ) = 1/lower.
/// assert!(lb.det_check < 1e-10);
/// assert!((lb.delta.singular_values().max() * lb.value - 1.0).abs() < 1e-12);
/// ```
pub fn mu_lower(
    m: &DMatrix<Complex64>,
    structure: &BlockStructure,
    restarts: usize,
) -> Result<MuLower> {
    structure.check(m)?;
    if structure.has_real() {
        return mixed::mixed_lower(m, structure, restarts, sigma_max(m));
    }
    let mut best: Option<MuLower> = None;
    for b0 in power_starts(m, restarts) {
        let cand = power::power_vectors(structure, m, &b0, POWER_ITERS, POWER_TOL)
            .and_then(|pt| from_power(structure, m, &pt));
        if let Some(l) = cand {
            if best.as_ref().is_none_or(|b| l.value > b.value) {
                best = Some(l);
            }
        }
    }
    let slow = lower_with_start(structure, m, m, restarts, f64::INFINITY)?;
    Ok(match best {
        Some(b) if b.value >= slow.value => b,
        _ => slow,
    })
}

/// Step cap of the vector power iteration: it converges linearly, and a start that has not
/// settled in this many steps is cycling (Packard–Doyle §9.2 note this); restarts cover it.
pub(crate) const POWER_ITERS: usize = 400;
/// Convergence of the unit vectors: an eigenvalue error ~ tol² for the polished certificate
/// and a D read off the vectors accurate to ~tol.
pub(crate) const POWER_TOL: f64 = 1e-11;
/// The largest relative residual `‖(I − MΔ)x‖/(1 + ‖M‖σ̄(Δ))` accepted as a certificate.
pub(crate) const CERT_TOL: f64 = 1e-10;

/// The certificate of a converged vector power iteration (`power::power_vectors`): Q from
/// the aligned vectors, the eigenvalue of MQ polished from β and a.
pub(crate) fn from_power(
    s: &BlockStructure,
    m: &DMatrix<Complex64>,
    pt: &power::PowerPoint,
) -> Option<MuLower> {
    let q = power::q_of(s, pt);
    // A lower bound is one only if I − MΔ is singular: a point whose polished eigenpair does
    // not certify (two eigenvalues of MQ of nearly equal modulus slow the iteration; a
    // proptest case returned 1.5236165 > ρ(M) = 1.5236163 with a residual of 4e-7) is not
    // used, and the callers fall back to their other starts.
    certify(s, m, &q, c(pt.beta), &pt.a).filter(|l| l.det_check <= CERT_TOL)
}

/// Start vectors b₀ ∈ ℂ^q for the vector power iteration: an approximate top right singular
/// vector of M (a few power steps on MᴴM from a fixed vector), then `restarts` seeded random
/// phase vectors.
pub(crate) fn power_starts(m: &DMatrix<Complex64>, restarts: usize) -> Vec<DVector<Complex64>> {
    let q = m.ncols();
    let mut v = DVector::from_fn(q, |i, _| Complex64::new(1.0, 0.1 * i as f64));
    let mut mv = DVector::zeros(m.nrows());
    let mut y = DVector::zeros(q);
    for _ in 0..8 {
        mul_into(&mut mv, m, &v);
        mul_adj_into(&mut y, m, &mv);
        let n = y.norm();
        if !(n.is_finite() && n > 0.0) {
            break;
        }
        v = &y / c(n);
    }
    let mut out = vec![v];
    let mut state = 0x5EED_u64;
    for _ in 0..restarts {
        out.push(DVector::from_fn(q, |_, _| {
            Complex64::from_polar(1.0, std::f64::consts::TAU * splitmix(&mut state))
        }));
    }
    out
}
