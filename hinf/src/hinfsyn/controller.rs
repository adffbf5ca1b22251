//! The central controller of Glover–Doyle (1988), Theorem 3 / Zhou–Doyle–Glover (1996)
//! Theorem 17.11 (general `D11`, normalized `D12 = [0; I]`, `D21 = [0 I]`, `D22 = 0`), then the
//! loop shift for `D22 ≠ 0` (ZDG §17.2: `K = K₀(I + D22K₀)⁻¹`, Safonov–Limebeer–Chiang 1989)
//! and the undoing of the `D12`/`D21` scaling.
//!
//! With `F = [F11; F12; F2]` (rows `nw − ny`, `ny`, `nu`), `L = [L11 L12 L2]` (columns
//! `nz − nu`, `nu`, `ny`), `D11 = [D1111 D1112; D1121 D1122]`, `Z = (I − γ⁻²Y∞X∞)⁻¹`:
//! ```text
//! D̂11 = −D1121 D1111ᵀ (γ²I − D1111 D1111ᵀ)⁻¹ D1112 − D1122
//! D̂12 D̂12ᵀ = I − D1121 (γ²I − D1111ᵀ D1111)⁻¹ D1121ᵀ        (Cholesky)
//! D̂21ᵀ D̂21 = I − D1112ᵀ (γ²I − D1111 D1111ᵀ)⁻¹ D1112        (Cholesky)
//! B̂2 = Z (B2 + L12) D̂12,        Ĉ2 = −D̂21 (C2 + F12)
//! B̂1 = −Z L2 + B̂2 D̂12⁻¹ D̂11,   Ĉ1 = F2 + D̂11 D̂21⁻¹ Ĉ2
//! Â  = A + B F + B̂1 D̂21⁻¹ Ĉ2
//! K  = (Â, B̂1, Ĉ1, D̂11)   (the central controller, free parameter Q = 0)
//! ```

use super::normalize::Normalized;
use super::riccati::Riccatis;
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use robctl_lti::StateSpace;

fn inv(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    if m.is_empty() {
        return Ok(m.clone());
    }
    m.clone().try_inverse().ok_or_else(|| Error::Infeasible {
        why: format!("{what} is singular in the central-controller formulas"),
    })
}

fn chol_lower(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    if m.is_empty() {
        return Ok(m.clone());
    }
    let s = (m + m.transpose()) * 0.5;
    s.cholesky()
        .map(|c| c.l())
        .ok_or_else(|| Error::Infeasible {
            why: format!("{what} is not positive definite (γ too close to the D11 bound)"),
        })
}

fn eye(n: usize) -> DMatrix<f64> {
    DMatrix::identity(n, n)
}

/// Central controller of the normalized, `D22 = 0` problem (`ỹ → ũ`).
pub(crate) fn central(n: &Normalized, r: &Riccatis, gamma: f64) -> Result<StateSpace> {
    let (nz, nw, nu, ny, nx) = (n.nz(), n.nw(), n.nu(), n.ny(), n.a.nrows());
    let g2 = gamma * gamma;
    let (p1, m1) = (nz - nu, nw - ny);
    let [d1111, d1112, d1121, d1122] = n.d11_blocks();
    let w1 = inv(
        &(eye(p1) * g2 - &d1111 * d1111.transpose()),
        "γ²I − D1111D1111ᵀ",
    )?;
    let w2 = inv(
        &(eye(m1) * g2 - d1111.transpose() * &d1111),
        "γ²I − D1111ᵀD1111",
    )?;
    let dh11 = -(&d1121 * d1111.transpose() * &w1 * &d1112) - &d1122;
    let dh12 = chol_lower(
        &(eye(nu) - &d1121 * &w2 * d1121.transpose()),
        "I − D1121(γ²I − D1111ᵀD1111)⁻¹D1121ᵀ",
    )?;
    let dh21 = chol_lower(
        &(eye(ny) - d1112.transpose() * &w1 * &d1112),
        "I − D1112ᵀ(γ²I − D1111D1111ᵀ)⁻¹D1112",
    )?
    .transpose();
    let f12 = r.f.rows(m1, ny).into_owned();
    let f2 = r.f.rows(nw, nu).into_owned();
    let l12 = r.l.columns(p1, nu).into_owned();
    let l2 = r.l.columns(nz, ny).into_owned();
    let z = inv(&(eye(nx) - &r.y * &r.x / g2), "I − γ⁻²Y∞X∞")?;
    let dh12_inv = inv(&dh12, "D̂12")?;
    let dh21_inv = inv(&dh21, "D̂21")?;
    let bh2 = &z * (&n.b2 + &l12) * &dh12;
    let ch2 = -(&dh21 * (&n.c2 + &f12));
    let bh1 = -(&z * &l2) + &bh2 * &dh12_inv * &dh11;
    let ch1 = &f2 + &dh11 * &dh21_inv * &ch2;
    let mut b = DMatrix::zeros(nx, nw + nu);
    b.columns_mut(0, nw).copy_from(&n.b1);
    b.columns_mut(nw, nu).copy_from(&n.b2);
    let ah = &n.a + &b * &r.f + &bh1 * &dh21_inv * &ch2;
    Ok(StateSpace::new(ah, bh1, ch1, dh11)?)
}

/// Loop shift for `D22 ≠ 0` and undoing the scaling: `K̃ = K₀(I + D̃22 K₀)⁻¹`, then
/// `K = R12⁻¹ K̃ R21⁻¹` (maps the original `y` to the original `u`).
pub(crate) fn to_original(n: &Normalized, k0: &StateSpace) -> Result<StateSpace> {
    let (ak, bk, ck, dk) = (k0.a(), k0.b(), k0.c(), k0.d());
    let nu = n.nu();
    let d22 = &n.d22;
    // u = M (Ck x + Dk ỹ) with M = (I + Dk D22)⁻¹ (y0 = ỹ − D22 ũ is what K₀ expects).
    let m = (eye(nu) + dk * d22)
        .try_inverse()
        .ok_or_else(|| Error::Infeasible {
            why: "I + D_K·D22 is singular: the loop-shifted controller is ill-posed".into(),
        })?;
    let a = ak - bk * d22 * &m * ck;
    let b = bk * (eye(n.ny()) - d22 * &m * dk);
    let c = &m * ck;
    let d = &m * dk;
    Ok(StateSpace::new(
        a,
        b * &n.r21_inv,
        &n.r12_inv * c,
        &n.r12_inv * d * &n.r21_inv,
    )?)
}
