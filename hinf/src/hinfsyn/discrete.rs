//! The discrete-time central controller at a fixed γ by the direct formulas of Green &
//! Limebeer, *Linear Robust Control* (1995), §8.3–8.4 (full information, then the filter of
//! the transformed problem), in the factored form of SLICOT `SB10DD`, with the loop shift
//! `K = K₀(I + D22K₀)⁻¹` for `D22 ≠ 0`. No normalization of `D12`, `D21` is needed.
//!
//! With `B = [B1 B2]`, `D1 = [D11 D12]`, `J_k = diag(I_k, 0)`:
//! ```text
//! X:  DARE(A, B; Q = C1ᵀC1, R = D1ᵀD1 − γ²J_m1, S = C1ᵀD1)        stabilizing, X ≥ 0
//!     R̄ = R + BᵀXB = [R̄11 R̄12; R̄21 R̄22],  R̄22 = L22L22ᵀ > 0,
//!     W = R̄21ᵀR̄22⁻¹R̄21 − R̄11 = L11L11ᵀ > 0
//!     T = D1ᵀC1 + BᵀXA = [T1; T2],  T̂2 = L22⁻¹T2,  T̂1 = L11⁻¹(T1 − R̄12R̄22⁻¹T2)
//! transformed problem:
//!     Ã = A + B1L11⁻ᵀT̂1,  B̃ = γB1L11⁻ᵀ,
//!     C̃ = [T̂2; C2] + [V; D21]L11⁻ᵀT̂1,  D̃ = γ[V; D21]L11⁻ᵀ,   V = L22⁻¹R̄21
//! Z:  DARE(Ãᵀ, C̃ᵀ; Q = B̃B̃ᵀ, R = D̃D̃ᵀ − γ²J_m2, S = B̃D̃ᵀ)           stabilizing, Z ≥ 0
//!     R̃ = R + C̃ZC̃ᵀ = [R̃11 R̃12; R̃21 R̃22],  R̃22 > 0,  R̃12R̃22⁻¹R̃21 − R̃11 > 0
//! controller (D22 = 0):
//!     D_K = −L22⁻ᵀR̃12R̃22⁻¹,   C_K = −L22⁻ᵀ(C̃1 − R̃12R̃22⁻¹C̃2)
//!     B̂ = (B̃D̃2ᵀ + ÃZC̃2ᵀ)R̃22⁻¹,  A_K = Ã + B2C_K − B̂C̃2,  B_K = B̂ + B2D_K
//! ```
//! (`C̃1`, `C̃2`: the first `m2` and last `p2` rows of `C̃`; `D̃2` the last `p2` rows of `D̃`.)

use crate::error::{Error, Result};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;
use robctl_lti::{CareOptions, StateSpace, dare};

/// The controller of the direct formulas and the two Riccati solutions.
pub(crate) struct Direct {
    /// The controller `u = K y`, in the plant's time base.
    pub k: StateSpace,
    /// `X` of the full-information DARE.
    pub x: DMatrix<f64>,
    /// `Z` of the transformed problem's filter DARE.
    pub z: DMatrix<f64>,
}

fn infeasible(why: String) -> Error {
    Error::Infeasible { why }
}

/// Lower Cholesky factor of the symmetric part of `m`, or why it fails.
fn chol(m: &DMatrix<f64>, what: &str, gamma: f64) -> Result<DMatrix<f64>> {
    if m.is_empty() {
        return Ok(m.clone());
    }
    let s = (m + m.transpose()) * 0.5;
    s.cholesky().map(|c| c.l()).ok_or_else(|| {
        infeasible(format!(
            "discrete formulas at γ = {gamma:.10e}: {what} is not positive definite"
        ))
    })
}

/// `L⁻¹ B` for lower triangular `L`.
fn lsolve(l: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    l.solve_lower_triangular(b)
        .unwrap_or_else(|| DMatrix::from_element(b.nrows(), b.ncols(), f64::NAN))
}

/// `L⁻ᵀ B` for lower triangular `L`.
fn ltsolve(l: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    l.transpose()
        .solve_upper_triangular(b)
        .unwrap_or_else(|| DMatrix::from_element(b.nrows(), b.ncols(), f64::NAN))
}

/// `B L⁻ᵀ` for lower triangular `L` (`(L⁻¹Bᵀ)ᵀ`).
fn right_ltsolve(b: &DMatrix<f64>, l: &DMatrix<f64>) -> DMatrix<f64> {
    lsolve(l, &b.transpose()).transpose()
}

/// The smallest eigenvalue of the symmetric `x` against `−tol·max(1, ‖x‖)`.
fn psd(x: &DMatrix<f64>, what: &str, gamma: f64, tol: f64) -> Result<()> {
    let lmin = super::riccati::min_sym_eig(x);
    let scale = x.norm().max(1.0);
    if lmin.is_nan() || lmin < -tol * scale {
        return Err(infeasible(format!(
            "discrete formulas at γ = {gamma:.10e}: {what} is not positive semidefinite \
             (λ_min = {lmin:.3e}, ‖·‖_F = {scale:.3e})"
        )));
    }
    Ok(())
}

/// `diag(I_k, 0_(m−k))`.
fn j(m: usize, k: usize) -> DMatrix<f64> {
    DMatrix::from_fn(m, m, |r, c| if r == c && r < k { 1.0 } else { 0.0 })
}

/// Green–Limebeer's discrete central controller at `gamma` (SLICOT `SB10DD`, module docs).
/// `Err(Infeasible)` names the condition that fails at this γ.
pub(crate) fn central(p: &GeneralizedPlant, gamma: f64, psd_tol: f64) -> Result<Direct> {
    let (a, b1, b2, c1, c2) = (p.a(), p.b1(), p.b2(), p.c1(), p.c2());
    let (d11, d12, d21, d22) = (p.d11(), p.d12(), p.d21(), p.d22());
    let (n, m1, m2, p2) = (p.nx(), p.nw(), p.ncon(), p.nmeas());
    let g2 = gamma * gamma;
    let m = m1 + m2;
    let mut b = DMatrix::zeros(n, m);
    b.columns_mut(0, m1).copy_from(&b1);
    b.columns_mut(m1, m2).copy_from(&b2);
    let mut d1 = DMatrix::zeros(c1.nrows(), m);
    d1.columns_mut(0, m1).copy_from(&d11);
    d1.columns_mut(m1, m2).copy_from(&d12);

    // Full information: X.
    let r = d1.transpose() * &d1 - j(m, m1) * g2;
    let xs = dare(
        &a,
        &b,
        &(c1.transpose() * &c1),
        &r,
        &CareOptions {
            s: Some(c1.transpose() * &d1),
            ..CareOptions::default()
        },
    )
    .map_err(|e| infeasible(format!("X∞ DARE at γ = {gamma:.10e}: {e}")))?;
    let x = xs.x;
    psd(&x, "X∞", gamma, psd_tol)?;
    let rb = &r + b.transpose() * &x * &b;
    let l22 = chol(
        &rb.view((m1, m1), (m2, m2)).into_owned(),
        "D12ᵀD12 + B2ᵀX∞B2",
        gamma,
    )?;
    let v = lsolve(&l22, &rb.view((m1, 0), (m2, m1)).into_owned());
    let l11 = chol(
        &(v.transpose() * &v - rb.view((0, 0), (m1, m1))),
        "γ²I − (R̄11 − R̄12R̄22⁻¹R̄21) (the worst-case disturbance's Schur complement)",
        gamma,
    )?;
    let t = d1.transpose() * &c1 + b.transpose() * &x * &a;
    let t2 = lsolve(&l22, &t.rows(m1, m2).into_owned());
    let t1 = lsolve(&l11, &(t.rows(0, m1) - v.transpose() * &t2));

    // The transformed problem.
    let b1l = right_ltsolve(&b1, &l11);
    let at = &a + &b1l * &t1;
    let bt = &b1l * gamma;
    let q = m2 + p2;
    let mut vd = DMatrix::zeros(q, m1);
    vd.rows_mut(0, m2).copy_from(&v);
    vd.rows_mut(m2, p2).copy_from(&d21);
    let vdl = right_ltsolve(&vd, &l11);
    let mut ct = DMatrix::zeros(q, n);
    ct.rows_mut(0, m2).copy_from(&t2);
    ct.rows_mut(m2, p2).copy_from(&c2);
    ct += &vdl * &t1;
    let dt = &vdl * gamma;

    // Filter of the transformed problem: Z.
    let rz = &dt * dt.transpose() - j(q, m2) * g2;
    let zs = dare(
        &at.transpose(),
        &ct.transpose(),
        &(&bt * bt.transpose()),
        &rz,
        &CareOptions {
            s: Some(&bt * dt.transpose()),
            ..CareOptions::default()
        },
    )
    .map_err(|e| infeasible(format!("Z∞ DARE at γ = {gamma:.10e}: {e}")))?;
    let z = zs.x;
    psd(&z, "Z∞", gamma, psd_tol)?;
    let rt = &rz + &ct * &z * ct.transpose();
    let lt22 = chol(
        &rt.view((m2, m2), (p2, p2)).into_owned(),
        "R̃22 = D̃21D̃21ᵀ + C̃2Z∞C̃2ᵀ",
        gamma,
    )?;
    // R̃12 R̃22⁻¹ = ((L̃L̃ᵀ)⁻¹ R̃21)ᵀ.
    let r12 = rt.view((0, m2), (m2, p2)).into_owned();
    let lw = lsolve(&lt22, &r12.transpose());
    let r12_r22 = ltsolve(&lt22, &lw).transpose();
    chol(
        &(lw.transpose() * &lw - rt.view((0, 0), (m2, m2))),
        "R̃12R̃22⁻¹R̃21 − R̃11 (the filter's Schur complement)",
        gamma,
    )?;

    // The controller for D22 = 0, then the loop shift.
    let ct1 = ct.rows(0, m2).into_owned();
    let ct2 = ct.rows(m2, p2).into_owned();
    let dk0 = -ltsolve(&l22, &r12_r22);
    let ck0 = -ltsolve(&l22, &(&ct1 - &r12_r22 * &ct2));
    let bhat_rhs = &bt * dt.rows(m2, p2).transpose() + &at * &z * ct2.transpose();
    let bhat = ltsolve(&lt22, &lsolve(&lt22, &bhat_rhs.transpose())).transpose();
    let ak0 = &at + &b2 * &ck0 - &bhat * &ct2;
    let bk0 = &bhat + &b2 * &dk0;
    let mm = (DMatrix::identity(m2, m2) + &dk0 * &d22)
        .try_inverse()
        .ok_or_else(|| {
            infeasible("I + D_K·D22 is singular: the loop-shifted controller is ill-posed".into())
        })?;
    let ck = &mm * &ck0;
    let dk = &mm * &dk0;
    let bd = &bk0 * &d22;
    let ak = &ak0 - &bd * &ck;
    let bk = &bk0 - &bd * &dk;
    let k = StateSpace::with_time(ak, bk, ck, dk, p.sys().time())?;
    Ok(Direct { k, x, z })
}
