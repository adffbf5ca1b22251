//! Scaling of `D12` and `D21` to the normalized form `D12 = [0; I]`, `D21 = [0 I]`, as SLICOT
//! `SB10PD` does (there by QR and SVD; here by the SVD alone, same result up to an orthogonal
//! change of `z` and `w`, which leaves every closed-loop H∞ norm unchanged).
//!
//! `D12 = U Σ Vᵀ` with `U = [U1 U2]` (`U1` the `ncon` principal left singular vectors):
//! `z̃ = Q12ᵀ z` with `Q12 = [U2 U1]` orthogonal, and `u = R12⁻¹ ũ` with `R12 = U1ᵀ D12`, so
//! that `Q12ᵀ D12 R12⁻¹ = [0; I]`. Dually `D21 = [0 R21] Q21ᵀ` with `w = Q21 w̃`,
//! `ỹ = R21⁻¹ y`. A controller `K̃` of the scaled problem gives `K = R12⁻¹ K̃ R21⁻¹`.

use crate::error::{Error, Result};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;

/// The plant in normalized coordinates (`D12 = [0; I]`, `D21 = [0 I]` implied).
#[derive(Clone, Debug)]
pub(crate) struct Normalized {
    pub a: DMatrix<f64>,
    pub b1: DMatrix<f64>,
    pub b2: DMatrix<f64>,
    pub c1: DMatrix<f64>,
    pub c2: DMatrix<f64>,
    pub d11: DMatrix<f64>,
    pub d22: DMatrix<f64>,
    /// `u = r12_inv · ũ`.
    pub r12_inv: DMatrix<f64>,
    /// `ỹ = r21_inv · y`.
    pub r21_inv: DMatrix<f64>,
}

impl Normalized {
    pub fn nz(&self) -> usize {
        self.c1.nrows()
    }
    pub fn nw(&self) -> usize {
        self.b1.ncols()
    }
    pub fn nu(&self) -> usize {
        self.b2.ncols()
    }
    pub fn ny(&self) -> usize {
        self.c2.nrows()
    }
    /// The blocks `[D1111 D1112; D1121 D1122]` of `D11` (rows `nz − nu`, `nu`; columns
    /// `nw − ny`, `ny`), as the central-controller formulas name them.
    pub fn d11_blocks(&self) -> [DMatrix<f64>; 4] {
        let (p1, m1) = (self.nz() - self.nu(), self.nw() - self.ny());
        let (nu, ny) = (self.nu(), self.ny());
        [
            self.d11.view((0, 0), (p1, m1)).into_owned(),
            self.d11.view((0, m1), (p1, ny)).into_owned(),
            self.d11.view((p1, 0), (nu, m1)).into_owned(),
            self.d11.view((p1, m1), (nu, ny)).into_owned(),
        ]
    }
    /// `D12 = [0; I]`.
    pub fn d12(&self) -> DMatrix<f64> {
        let (nz, nu) = (self.nz(), self.nu());
        let mut d = DMatrix::zeros(nz, nu);
        d.view_mut((nz - nu, 0), (nu, nu)).fill_with_identity();
        d
    }
    /// `D21 = [0 I]`.
    pub fn d21(&self) -> DMatrix<f64> {
        let (ny, nw) = (self.ny(), self.nw());
        let mut d = DMatrix::zeros(ny, nw);
        d.view_mut((0, nw - ny), (ny, ny)).fill_with_identity();
        d
    }
}

/// `[U2 U1]` for a tall full-column-rank `d` (`U1` spans its range, `U2` the complement).
fn range_last_basis(d: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let (r, c) = d.shape();
    let mut pad = DMatrix::zeros(r, r);
    pad.view_mut((0, 0), (r, c)).copy_from(d);
    let svd = pad.svd(true, false);
    let u = svd.u.ok_or_else(|| Error::Argument {
        what: "D12/D21 normalization".into(),
        why: "the SVD did not return singular vectors".into(),
    })?;
    let mut idx: Vec<usize> = (0..r).collect();
    idx.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    // Complement first (smallest singular values), then the range.
    let order: Vec<usize> = idx[c..].iter().chain(idx[..c].iter()).copied().collect();
    Ok(DMatrix::from_fn(r, r, |i, j| u[(i, order[j])]))
}

fn inverse(m: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    m.clone().try_inverse().ok_or_else(|| Error::Assumption {
        id: "A2",
        why: format!("{what} is singular after normalization"),
    })
}

/// Normalizes `p` (assumption A2 must hold).
pub(crate) fn normalize(p: &GeneralizedPlant) -> Result<Normalized> {
    let (nu, ny) = (p.ncon(), p.nmeas());
    let (nz, nw) = (p.nz(), p.nw());
    let (d12, d21) = (p.d12(), p.d21());
    let q12 = range_last_basis(&d12)?;
    let q21 = range_last_basis(&d21.transpose())?;
    let r12 = q12.columns(nz - nu, nu).transpose() * &d12;
    let r21 = &d21 * q21.columns(nw - ny, ny);
    let r12_inv = inverse(&r12, "the nonsingular part R12 of D12")?;
    let r21_inv = inverse(&r21, "the nonsingular part R21 of D21")?;
    Ok(Normalized {
        a: p.a(),
        b1: p.b1() * &q21,
        b2: p.b2() * &r12_inv,
        c1: q12.transpose() * p.c1(),
        c2: &r21_inv * p.c2(),
        d11: q12.transpose() * p.d11() * &q21,
        d22: &r21_inv * p.d22() * &r12_inv,
        r12_inv,
        r21_inv,
    })
}
