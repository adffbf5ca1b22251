//! The central controller in descriptor form, `E ẋ = A_E x + B_E ỹ`, `ũ = Ĉ1 x + D̂11 ỹ`
//! with `E = I − γ⁻²Y∞X∞`: the formulas of [`super::controller`] multiplied through by
//! `Z⁻¹ = E`, so that no inverse appears (Safonov, Limebeer & Chiang, "Simplifying the H∞
//! theory via loop-shifting, matrix-pencil and descriptor concepts", Int. J. Control 50 (1989)
//! 2467–2488; Gahinet & Apkarian 1994 use the same form for the optimal case):
//! ```text
//! B_E = −L2 + (B2 + L12) D̂11,      Ĉ1 = F2 − D̂11 (C2 + F12)
//! A_E = E (A + B F) − B_E (C2 + F12)
//! ```
//! (`D̂21⁻¹Ĉ2 = −(C2 + F12)` and `E B̂2 D̂12⁻¹ = B2 + L12`.) Near the optimum `E` becomes
//! singular where the coupling condition `ρ(X∞Y∞) < γ²` is the one that binds. The
//! descriptor system is then brought to state space by an SVD of `E`: the directions with
//! `σᵢ ≤ SING_TOL·(1 + γ⁻²‖Y∞‖‖X∞‖)` (the size of `E`'s rounding) are algebraic and are eliminated (a Schur complement), which lowers the
//! controller's order by their number; otherwise `E` is only factored (LU), never inverted.

use super::normalize::Normalized;
use super::riccati::Riccatis;
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use robctl_lti::StateSpace;

/// Singular values of `E` below this multiple of `1 + γ⁻²‖Y∞‖‖X∞‖` are treated as zero: the
/// descriptor is then reduced. `E = I − γ⁻²YX` is formed with an absolute error of about
/// `ε·(1 + γ⁻²‖Y‖‖X‖)` (and `X∞`, `Y∞` carry their Riccati residuals), so a threshold much
/// below 1e-10 of that scale would keep rounding noise as dynamics.
pub(crate) const SING_TOL: f64 = 1e-10;

/// The descriptor central controller of the normalized, `D22 = 0` problem, in state space.
pub(crate) fn central_descriptor(n: &Normalized, r: &Riccatis, gamma: f64) -> Result<StateSpace> {
    let (nz, nw, nu, ny, nx) = (n.nz(), n.nw(), n.nu(), n.ny(), n.a.nrows());
    let g2 = gamma * gamma;
    let (p1, m1) = (nz - nu, nw - ny);
    let [d1111, d1112, d1121, d1122] = n.d11_blocks();
    // D̂11 = −D1121 D1111ᵀ (γ²I − D1111 D1111ᵀ)⁻¹ D1112 − D1122 (the only inverse left: of a
    // matrix that is positive definite for every γ above the D11 bound).
    let dh11 = if p1 == 0 || m1 == 0 {
        -&d1122
    } else {
        let w = DMatrix::identity(p1, p1) * g2 - &d1111 * d1111.transpose();
        let sol = w
            .cholesky()
            .ok_or_else(|| Error::Infeasible {
                why: "γ²I − D1111D1111ᵀ is not positive definite (γ at the D11 bound)".into(),
            })?
            .solve(&d1112);
        -(&d1121 * d1111.transpose() * sol) - &d1122
    };
    let f12 = r.f.rows(m1, ny).into_owned();
    let f2 = r.f.rows(nw, nu).into_owned();
    let l12 = r.l.columns(p1, nu).into_owned();
    let l2 = r.l.columns(nz, ny).into_owned();
    let e = DMatrix::identity(nx, nx) - &r.y * &r.x / g2;
    let c2f = &n.c2 + &f12;
    let be = -&l2 + (&n.b2 + &l12) * &dh11;
    let c1 = &f2 - &dh11 * &c2f;
    let mut b = DMatrix::zeros(nx, nw + nu);
    b.columns_mut(0, nw).copy_from(&n.b1);
    b.columns_mut(nw, nu).copy_from(&n.b2);
    let ae = &e * (&n.a + &b * &r.f) - &be * &c2f;
    let scale = 1.0 + r.y.norm() * r.x.norm() / g2;
    to_state_space(&e, scale, &ae, &be, &c1, &dh11)
}

/// `E ẋ = A x + B y`, `u = C x + D y` as a state-space model: by an LU solve with `E` when it
/// has no singular value below `SING_TOL·scale`, else by eliminating those directions.
fn to_state_space(
    e: &DMatrix<f64>,
    scale: f64,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<StateSpace> {
    let nx = e.nrows();
    if nx == 0 {
        return Ok(StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone())?);
    }
    let svd = e.clone().svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Err(Error::Infeasible {
            why: "the SVD of E = I − γ⁻²Y∞X∞ failed".into(),
        });
    };
    // Singular values in descending order (with U's and V's columns alike).
    let mut order: Vec<usize> = (0..nx).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let s = DMatrix::from_fn(nx, 1, |i, _| svd.singular_values[order[i]]);
    let u = DMatrix::from_fn(nx, nx, |i, j| u[(i, order[j])]);
    let vt = DMatrix::from_fn(nx, nx, |i, j| vt[(order[i], j)]);
    let k = s.iter().filter(|&&v| v > SING_TOL * scale).count();
    if k == nx {
        let lu = e.clone().lu();
        let solve = |m: &DMatrix<f64>| {
            lu.solve(m).ok_or_else(|| Error::Infeasible {
                why: "E = I − γ⁻²Y∞X∞ is singular in the descriptor controller".into(),
            })
        };
        return Ok(StateSpace::new(solve(a)?, solve(b)?, c.clone(), d.clone())?);
    }
    // Uᵀ E V = diag(Σ₁, 0): with x = V [x₁; x₂], rows of Uᵀ(A x + B y) split into the dynamic
    // part Σ₁ ẋ₁ = A₁₁x₁ + A₁₂x₂ + B₁y and the algebraic 0 = A₂₁x₁ + A₂₂x₂ + B₂y.
    let v = vt.transpose();
    let (at, bt, ct) = (u.transpose() * a * &v, u.transpose() * b, c * &v);
    let m = nx - k;
    let a22 = at.view((k, k), (m, m)).into_owned();
    let lu22 = a22.lu();
    let elim = |rhs: DMatrix<f64>| {
        lu22.solve(&rhs).ok_or_else(|| Error::Infeasible {
            why: format!(
                "the descriptor controller is impulsive: E has {m} negligible singular value(s) \
                 but A₂₂ is singular"
            ),
        })
    };
    // x₂ = −A₂₂⁻¹(A₂₁x₁ + B₂y).
    let p = elim(at.view((k, 0), (m, k)).into_owned())?;
    let q = elim(bt.rows(k, m).into_owned())?;
    let sinv = DMatrix::from_diagonal(&s.column(0).rows(0, k).map(|v| 1.0 / v));
    let a11 = at.view((0, 0), (k, k)) - at.view((0, k), (k, m)) * &p;
    let b1 = bt.rows(0, k) - at.view((0, k), (k, m)) * &q;
    let c1 = ct.columns(0, k) - ct.columns(k, m) * &p;
    let d1 = d - ct.columns(k, m) * &q;
    Ok(StateSpace::new(&sinv * a11, &sinv * b1, c1, d1)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn singular_descriptor_is_reduced_exactly() {
        // E = diag(1, 0): ẋ₁ = −x₁ + x₂ + y, 0 = x₁ − 2x₂ + y  ⇒  x₂ = (x₁ + y)/2,
        // ẋ₁ = −x₁/2 + 3y/2, u = x₁ + x₂ = 3x₁/2 + y/2.
        let e = dmatrix![1.0, 0.0; 0.0, 0.0];
        let a = dmatrix![-1.0, 1.0; 1.0, -2.0];
        let b = dmatrix![1.0; 1.0];
        let c = dmatrix![1.0, 1.0];
        let d = dmatrix![0.0];
        let k = to_state_space(&e, 1.0, &a, &b, &c, &d).unwrap();
        assert_eq!(k.nx(), 1);
        let s = robctl_lti::Complex64::new(0.3, 1.1);
        let want = robctl_lti::Complex64::new(1.5, 0.0) * 1.5 / (s + 0.5) + 0.5;
        assert!((k.evalfr(s).unwrap()[(0, 0)] - want).norm() < 1e-14);
    }

    #[test]
    fn regular_descriptor_is_solved_not_reduced() {
        let e = dmatrix![2.0, 1.0; 0.0, 1.0];
        let a = dmatrix![-1.0, 0.0; 0.0, -3.0];
        let b = dmatrix![1.0; 0.0];
        let k = to_state_space(&e, 1.0, &a, &b, &dmatrix![0.0, 1.0], &dmatrix![0.0]).unwrap();
        assert_eq!(k.nx(), 2);
        // E⁻¹A, E⁻¹B.
        assert!((k.a() - dmatrix![-0.5, 1.5; 0.0, -3.0]).amax() < 1e-15);
        assert!((k.b() - dmatrix![0.5; 0.0]).amax() < 1e-15);
    }
}
