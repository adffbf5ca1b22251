//! Discrete-time H2-optimal output feedback by two DAREs, in the general form of the
//! normalized formulas of SLICOT `SB10SD` (no normalization needed: every term below is
//! invariant under the scalings and rotations SB10PD would apply), then the loop shift for
//! `D22 ≠ 0`.
//!
//! ```text
//! X = DARE(A, B2; C1ᵀC1, D12ᵀD12, S = C1ᵀD12),   R1 = D12ᵀD12 + B2ᵀXB2
//! F2 = −R1⁻¹(B2ᵀXA + D12ᵀC1),   F0 = −R1⁻¹(B2ᵀXB1 + D12ᵀD11)
//! Y = DARE(Aᵀ, C2ᵀ; B1B1ᵀ, D21D21ᵀ, S = B1D21ᵀ),  R2 = D21D21ᵀ + C2YC2ᵀ
//! L2 = −(AYC2ᵀ + B1D21ᵀ)R2⁻¹,   L0 = (F2YC2ᵀ + F0D21ᵀ)R2⁻¹
//! K = (A + B2F2 + L2C2 − B2L0C2,  B2L0 − L2,  F2 − L0C2,  L0)
//! ```
//! `F2x + F0w` is the full-information optimum and `L0` its best current estimate from `y`
//! (so `D_K ≠ 0`: in discrete time the control may use the current measurement). The optimal
//! value is the full-information cost plus the `R1`-weighted error of that estimate,
//! ```text
//! ‖T_zw‖₂² = tr(D11ᵀD11 + B1ᵀXB1 − F0ᵀR1F0) + tr(R1(F2YF2ᵀ + F0F0ᵀ − L0R2L0ᵀ)),
//! ```
//! the second term the a-posteriori covariance of `F2x + F0w` given `y` (prior covariance
//! `diag(Y, I)`, observation `[C2 D21]`); it is checked against the closed loop's `h2norm`.

use super::H2Solution;
use crate::error::{Error, Result};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;
use robctl_lti::{CareOptions, StateSpace, dare};

/// `B M⁻¹` for the symmetric positive definite `m`.
fn right_solve(b: &DMatrix<f64>, m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    let c = ((m + m.transpose()) * 0.5)
        .cholesky()
        .ok_or_else(|| Error::Verification {
            why: format!("{what} is not positive definite for the computed Riccati solution"),
        })?;
    Ok(c.solve(&b.transpose()).transpose())
}

/// [`h2syn`](crate::h2syn) for a discrete-time plant (module docs).
pub(super) fn h2syn_discrete(p: &GeneralizedPlant) -> Result<H2Solution> {
    let (a, b1, b2, c1, c2) = (p.a(), p.b1(), p.b2(), p.c1(), p.c2());
    let (d11, d12, d21, d22) = (p.d11(), p.d12(), p.d21(), p.d22());
    let nu = p.ncon();
    let x = dare(
        &a,
        &b2,
        &(c1.transpose() * &c1),
        &(d12.transpose() * &d12),
        &CareOptions {
            s: Some(c1.transpose() * &d12),
            ..CareOptions::default()
        },
    )?;
    let y = dare(
        &a.transpose(),
        &c2.transpose(),
        &(&b1 * b1.transpose()),
        &(&d21 * d21.transpose()),
        &CareOptions {
            s: Some(&b1 * d21.transpose()),
            ..CareOptions::default()
        },
    )?;
    let r1 = d12.transpose() * &d12 + b2.transpose() * &x.x * &b2;
    let r2 = &d21 * d21.transpose() + &c2 * &y.x * c2.transpose();
    let f2 = -&x.k;
    let f0 = -right_solve(
        &(b2.transpose() * &x.x * &b1 + d12.transpose() * &d11).transpose(),
        &r1,
        "D12ᵀD12 + B2ᵀXB2",
    )?
    .transpose();
    let l2 = -y.k.transpose();
    let l0 = right_solve(
        &(&f2 * &y.x * c2.transpose() + &f0 * d21.transpose()),
        &r2,
        "D21D21ᵀ + C2YC2ᵀ",
    )?;
    let ak0 = &a + &b2 * &f2 + &l2 * &c2 - &b2 * &l0 * &c2;
    let bk0 = &b2 * &l0 - &l2;
    let ck0 = &f2 - &l0 * &c2;
    // Loop shift: u = M(C_K0 x + D_K0 y), M = (I + D_K0 D22)⁻¹.
    let m = (DMatrix::identity(nu, nu) + &l0 * &d22)
        .try_inverse()
        .ok_or_else(|| Error::Verification {
            why: "I + D_K·D22 is singular: the loop-shifted H2 controller is ill-posed".into(),
        })?;
    let ck = &m * &ck0;
    let dk = &m * &l0;
    let bd = &bk0 * &d22;
    let k = StateSpace::with_time(&ak0 - &bd * &ck, &bk0 - &bd * &dk, ck, dk, p.sys().time())?;
    // The optimum as a sum of traces with cancellation (see `verified`).
    let terms = [
        (d11.transpose() * &d11).trace(),
        (b1.transpose() * &x.x * &b1).trace(),
        -(f0.transpose() * &r1 * &f0).trace(),
        (&r1 * (&f2 * &y.x * f2.transpose() + &f0 * f0.transpose())).trace(),
        -(&r1 * &l0 * &r2 * l0.transpose()).trace(),
    ];
    super::verified(p, k, &terms, x.x, y.x)
}
