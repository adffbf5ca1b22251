//! The Glover–Doyle existence test at one γ for the normalized plant (general `D11`).
//!
//! K. Glover, J. C. Doyle, "State-space formulae for all stabilizing controllers that satisfy
//! an H∞-norm bound and relations to risk sensitivity", Systems & Control Letters 11 (1988)
//! 167–172, Theorem 3; K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996),
//! §17.3 (Theorem 17.11 in the general case). With `D1• = [D11 D12]`, `D•1 = [D11; D21]`,
//! `R = D1•ᵀD1• − diag(γ²I, 0)`, `R̃ = D•1D•1ᵀ − diag(γ²I, 0)`:
//! `X∞` is the stabilizing solution of the CARE with `B = [B1 B2]`, `Q = C1ᵀC1`, `R`,
//! `S = C1ᵀD1•` (the H∞ Hamiltonian, indefinite `R`); `Y∞` of the dual CARE with `Aᵀ`,
//! `Cᵀ = [C1; C2]ᵀ`, `Q = B1B1ᵀ`, `R̃`, `S = B1D•1ᵀ`. A stabilizing `K` with
//! `‖F_l(P, K)‖∞ < γ` exists iff `γ > max(σ̄[D1111 D1112], σ̄[D1111ᵀ D1121ᵀ])`,
//! `X∞ ≥ 0`, `Y∞ ≥ 0` exist and `ρ(X∞Y∞) < γ²`.

use super::normalize::Normalized;
use super::search::Margins;
use super::sign::care_sign;
use crate::error::Result;
use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::{CareOptions, care, linalg::eigvals};

/// `X∞`, `Y∞` and the gains `F = −R⁻¹(D1•ᵀC1 + BᵀX∞)`, `L = −(B1D•1ᵀ + Y∞Cᵀ)R̃⁻¹`.
#[derive(Clone, Debug)]
pub(crate) struct Riccatis {
    pub x: DMatrix<f64>,
    pub y: DMatrix<f64>,
    pub f: DMatrix<f64>,
    pub l: DMatrix<f64>,
    pub rho: f64,
}

/// `max(σ̄[D1111 D1112], σ̄[D1111ᵀ D1121ᵀ])`: no controller can bring `‖F_l‖∞` below it
/// (Glover–Doyle 1988, the Parrott bound of the `D11` parts the controller cannot reach).
pub(crate) fn gamma_d11(n: &Normalized) -> f64 {
    let (nz, nw, nu, ny) = (n.nz(), n.nw(), n.nu(), n.ny());
    let top = n.d11.rows(0, nz - nu).into_owned();
    let left = n.d11.columns(0, nw - ny).into_owned();
    let s = |m: DMatrix<f64>| {
        if m.is_empty() {
            0.0
        } else {
            m.singular_values().iter().copied().fold(0.0, f64::max)
        }
    };
    s(top).max(s(left))
}

fn hstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    m.columns_mut(0, a.ncols()).copy_from(a);
    m.columns_mut(a.ncols(), b.ncols()).copy_from(b);
    m
}

fn vstack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    hstack(&a.transpose(), &b.transpose()).transpose()
}

/// The smallest eigenvalue of the symmetric part of `x` (0 for an empty matrix).
pub(super) fn min_sym_eig(x: &DMatrix<f64>) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let s = (x + x.transpose()) * 0.5;
    s.symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// A CARE's `(X, K, eig(A − BK))`.
type Care = (DMatrix<f64>, DMatrix<f64>, Vec<Complex64>);

/// `care`, retried in rotated state coordinates when the Schur iteration does not converge
/// (seen on random 3-state plants: the Francis QR of `robctl-lti` stalls on some
/// Hamiltonians), and then by the matrix sign function ([`super::sign`], which needs no QR;
/// seen on regularized COMPleib plants). With the Householder reflection
/// `H = I − 2vvᵀ/vᵀv` (`H = Hᵀ = H⁻¹`), `x = H x̃` maps the CARE to `(HAH, HB, HQH, R, HS)` and
/// back by `X = H X̃ H`, `K = K̃ H`; the Hamiltonian changes by an orthogonal symplectic
/// similarity (same eigenvalues). Returns `(X, K)`; `Err(reason)` when there is no
/// stabilizing solution.
fn care_retry(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
) -> std::result::Result<Care, String> {
    let first = match care(a, b, q, r, opts) {
        Ok(sol) => return Ok((sol.x, sol.k, sol.closed_loop_poles)),
        Err(e @ robctl_lti::Error::NoConvergence { .. }) if a.nrows() > 1 => e,
        // `care` calls an eigenvalue "on the axis" when |Re μ| < 10√ε·|μ| (rounding splits
        // a true axis pair by O(√ε)); a lightly damped, nearly uncontrollable mode (COMPleib
        // EB4: −1e-5 ± 100j) is off the axis yet within that band. The sign iteration decides
        // by convergence instead. It is not tried when |Re μ| is at the rounding level of
        // ‖H‖: that eigenvalue is on the axis to working precision, and the iteration would
        // only stall on it (100 inversions of the 2n×2n Hamiltonian: most of the time of a
        // γ-iteration whose optimum is set by the Hamiltonian's own condition).
        Err(
            e @ robctl_lti::Error::OnBoundary {
                distance, rounding, ..
            },
        ) => {
            if distance > rounding {
                return sign_checked(a, b, q, r, opts, &e.to_string());
            }
            return Err(e.to_string());
        }
        Err(e) => return Err(e.to_string()),
    };
    let n = a.nrows();
    let v = DMatrix::from_fn(n, 1, |i, _| 1.0 + (i as f64 * 0.7548776662).fract());
    let h = DMatrix::identity(n, n) - &v * v.transpose() * (2.0 / v.norm_squared());
    let o = CareOptions {
        s: opts.s.as_ref().map(|s| &h * s),
        ..opts.clone()
    };
    match care(&(&h * a * &h), &(&h * b), &(&h * q * &h), r, &o) {
        Ok(sol) => return Ok((&h * &sol.x * &h, &sol.k * &h, sol.closed_loop_poles)),
        Err(robctl_lti::Error::NoConvergence { .. }) => {}
        Err(e) => return Err(e.to_string()),
    }
    sign_checked(a, b, q, r, opts, &first.to_string())
}

/// [`care_sign`] with the closed loop `A − BK` checked stable; `first` is the Schur method's
/// complaint, kept in the error.
fn sign_checked(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
    first: &str,
) -> std::result::Result<Care, String> {
    let (x, k) = care_sign(a, b, q, r, opts.s.as_ref())
        .map_err(|why| format!("{first}; sign-function fallback: {why}"))?;
    // Accept only a clearly stabilizing solution with a small residual: near a γ where
    // Hamiltonian eigenvalues touch the axis the iteration can "converge" to a wrong X
    // (seen on COMPleib EB1, γ ≈ 3.02 < γ_opt = 3.104, which the verification then rejects).
    let cl = a - b * &k;
    let poles = eigvals(&cl).map_err(|e| format!("{first}; sign-function fallback: {e}"))?;
    if let Some(z) = poles.iter().find(|z| z.re >= -1e-9 * z.norm().max(1.0)) {
        return Err(format!(
            "{first}; sign-function fallback: A − BK has the eigenvalue {:.3e}{:+.3e}j (not \
             clearly stable)",
            z.re, z.im
        ));
    }
    let rinv = r.clone().try_inverse().unwrap_or_else(|| r.clone());
    let xbs = match opts.s.as_ref() {
        Some(s) => &x * b + s,
        None => &x * b,
    };
    let t = &xbs * &rinv * xbs.transpose();
    let (atx, xa) = (a.transpose() * &x, &x * a);
    let res = (&atx + &xa - &t + q).norm()
        / (atx.norm() + xa.norm() + t.norm() + q.norm()).max(f64::MIN_POSITIVE);
    if res > 1e-8 {
        return Err(format!(
            "{first}; sign-function fallback: relative residual {res:.1e} > 1e-8"
        ));
    }
    Ok((x, k, poles))
}

/// From this γ the H∞ CAREs are solved in scaled form (see [`scaled_care`]).
const SCALE_FROM_GAMMA: f64 = 1e4;

/// [`care_retry`] for an H∞ CARE whose first `k` inputs carry `−γ²` in `R`. For
/// `γ ≥ SCALE_FROM_GAMMA` those inputs are scaled by `1/γ` (`B̃ = BT`, `S̃ = ST`,
/// `R̃ = TRT`, `T = diag(I/γ, I)`): the same equation for `X` (the Hamiltonian's blocks
/// `BR⁻¹Bᵀ`, `BR⁻¹Sᵀ`, `SR⁻¹Sᵀ` are invariant) with `R̃ = O(1)` instead of an `R` whose
/// condition `≈ γ²` `care` rejects as singular from `γ ≈ 1e7` (seen: a 60-state plant with
/// γ_opt beyond that was reported infeasible). The gain is mapped back, `K = T K̃`.
fn scaled_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
    k: usize,
    gamma: f64,
) -> std::result::Result<Care, String> {
    if gamma < SCALE_FROM_GAMMA {
        return care_retry(a, b, q, r, opts);
    }
    let s = 1.0 / gamma;
    let mut bt = b.clone();
    bt.columns_mut(0, k).scale_mut(s);
    let mut rt = r.clone();
    rt.rows_mut(0, k).scale_mut(s);
    rt.columns_mut(0, k).scale_mut(s);
    let mut o = opts.clone();
    if let Some(sm) = o.s.as_mut() {
        sm.columns_mut(0, k).scale_mut(s);
    }
    let (x, mut kk, poles) = care_retry(a, &bt, q, &rt, &o)?;
    kk.rows_mut(0, k).scale_mut(s);
    Ok((x, kk, poles))
}

/// `(min |Re λ|)²` over the closed-loop eigenvalues of a CARE: the squared distance of the
/// Hamiltonian's spectrum from the imaginary axis (the margin of [`Margins::hx`]).
fn axis_margin(poles: &[Complex64]) -> Option<f64> {
    poles.iter().map(|z| z.re * z.re).reduce(f64::min)
}

/// Runs the test at γ: `(Ok(Riccatis) or Err(reason naming the condition), margins)`; the
/// margins are those of the conditions that could be evaluated (see [`Margins`]). With
/// `y_first` the `Y∞` Riccati is solved before `X∞` (same outcome, other order of work).
pub(crate) fn riccatis(
    n: &Normalized,
    gamma: f64,
    psd_tol: f64,
    y_first: bool,
) -> Result<(std::result::Result<Riccatis, String>, Margins)> {
    let mut margins = Margins::default();
    let gd = gamma_d11(n);
    if gamma <= gd {
        return Ok((
            Err(format!(
                "γ = {gamma:.10e} ≤ max(σ̄[D1111 D1112], σ̄[D1111ᵀ D1121ᵀ]) = {gd:.10e}"
            )),
            margins,
        ));
    }
    let g2 = gamma * gamma;
    let (nw, nz) = (n.nw(), n.nz());
    let opts = CareOptions::default();
    // X∞ (Glover–Doyle Thm 3; ZDG Thm 17.11).
    let d1dot = hstack(&n.d11, &n.d12());
    let mut r = d1dot.transpose() * &d1dot;
    for i in 0..nw {
        r[(i, i)] -= g2;
    }
    let b = hstack(&n.b1, &n.b2);
    let qx = n.c1.transpose() * &n.c1;
    let opts_x = CareOptions {
        s: Some(n.c1.transpose() * &d1dot),
        ..opts.clone()
    };
    // Y∞, the dual.
    let ddot1 = vstack(&n.d11, &n.d21());
    let mut rt = &ddot1 * ddot1.transpose();
    for i in 0..nz {
        rt[(i, i)] -= g2;
    }
    let c = vstack(&n.c1, &n.c2);
    let qy = &n.b1 * n.b1.transpose();
    let opts_y = CareOptions {
        s: Some(&n.b1 * ddot1.transpose()),
        ..opts
    };
    // The Riccati that failed last is solved first: an infeasible γ usually fails the same
    // condition as the previous one, and then costs one CARE instead of two.
    let solve_x = || scaled_care(&n.a, &b, &qx, &r, &opts_x, nw, gamma);
    let solve_y = || {
        scaled_care(
            &n.a.transpose(),
            &c.transpose(),
            &qy,
            &rt,
            &opts_y,
            nz,
            gamma,
        )
    };
    // One Riccati (`dual`: Y∞), its margin recorded; the error names the failed one.
    let run = |m: &mut Margins, dual: bool| -> std::result::Result<Care, String> {
        let (which, sol) = if dual {
            ("Y∞", solve_y())
        } else {
            ("X∞", solve_x())
        };
        let sol = sol.map_err(|e| format!("{which} Riccati has no stabilizing solution ({e})"))?;
        *if dual { &mut m.hy } else { &mut m.hx } = axis_margin(&sol.2);
        Ok(sol)
    };
    let pair = (|| {
        let first = run(&mut margins, y_first)?;
        let second = run(&mut margins, !y_first)?;
        Ok(if y_first {
            (second, first)
        } else {
            (first, second)
        })
    })();
    let (x, y) = match pair {
        Ok(p) => p,
        Err(why) => return Ok((Err(why), margins)),
    };
    // An indefinite X∞ or Y∞ fails a condition whose margin is not tracked: its trial keeps no
    // margins (the Hamiltonians' there would extrapolate to a threshold below it).
    let (xm, ym) = (min_sym_eig(&x.0), min_sym_eig(&y.0));
    if xm < -psd_tol * x.0.norm().max(1.0) {
        return Ok((
            Err(format!(
                "X∞ is not positive semidefinite (λ_min = {xm:.3e})"
            )),
            Margins::default(),
        ));
    }
    if ym < -psd_tol * y.0.norm().max(1.0) {
        return Ok((
            Err(format!(
                "Y∞ is not positive semidefinite (λ_min = {ym:.3e})"
            )),
            Margins::default(),
        ));
    }
    let xy = &x.0 * &y.0;
    let rho = if xy.is_empty() {
        0.0
    } else {
        eigvals(&xy)?.iter().map(|v| v.norm()).fold(0.0, f64::max)
    };
    margins.coupling = Some(1.0 - rho / g2);
    if rho >= g2 {
        return Ok((
            Err(format!("ρ(X∞Y∞) = {rho:.10e} ≥ γ² = {g2:.10e}")),
            margins,
        ));
    }
    Ok((
        Ok(Riccatis {
            f: -x.1,
            l: -y.1.transpose(),
            x: x.0,
            y: y.0,
            rho,
        }),
        margins,
    ))
}
