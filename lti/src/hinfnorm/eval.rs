//! Evaluation of `σ̄(G(s))` at many points after one Hessenberg reduction.
//!
//! `A = Q H Qᵀ` (Householder, `crate::linalg`'s blocked reduction), so `G(s) = (C Q)(sI − H)⁻¹(Qᵀ B) + D`; each point then
//! costs one Gaussian elimination of the Hessenberg matrix `sI − H` with adjacent-row pivoting,
//! O(n²) per right-hand side (Laub 1981, the method of SLICOT TB05AD).
//!
//! \[1\] A. J. Laub, "Efficient multivariable frequency response computations", IEEE Trans.
//!     Automat. Control 26 (1981) 407–408.

use crate::error::{Error, Result, fmt_complex};
use crate::statespace::StateSpace;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// `G` in Hessenberg coordinates, ready for repeated evaluation.
pub(super) struct HessenbergEval {
    h: DMatrix<f64>,
    qb: DMatrix<f64>,
    cq: DMatrix<f64>,
    d: DMatrix<f64>,
    /// `Some(dt)` for a discrete model: frequency `w` maps to `z = e^{j·w·dt}`.
    dt: Option<f64>,
}

impl HessenbergEval {
    pub(super) fn new(sys: &StateSpace) -> Self {
        let (a, b, c, d) = sys.matrices();
        let (n, m) = (a.nrows(), b.ncols());
        // [Bᵀ; C]·Q gives Bᵀ Q = (Qᵀ B)ᵀ and C Q without forming Q.
        let mut z = DMatrix::zeros(m + c.nrows(), n);
        z.rows_mut(0, m).copy_from(&b.transpose());
        z.rows_mut(m, c.nrows()).copy_from(c);
        let h = if n == 0 {
            DMatrix::zeros(0, 0)
        } else {
            crate::linalg::hessenberg_reduce_into(a, &mut z)
        };
        HessenbergEval {
            qb: z.rows(0, m).transpose(),
            cq: z.rows(m, c.nrows()).into_owned(),
            h,
            d: d.clone(),
            dt: sys.time().dt(),
        }
    }

    /// The poles: the eigenvalues of the Hessenberg `H` (no second reduction).
    pub(super) fn poles(&self) -> Result<Vec<Complex64>> {
        crate::linalg::eigvals_hessenberg(&self.h)
    }

    /// `G(s)` at the complex point `s` (for a discrete model, `s` is `z`).
    pub(super) fn eval(&self, s: Complex64) -> Result<DMatrix<Complex64>> {
        let n = self.h.nrows();
        let m = self.qb.ncols();
        let mut g = self.d.map(|x| Complex64::new(x, 0.0));
        if n == 0 {
            return Ok(g);
        }
        // M = sI − H (upper Hessenberg), X = Qᵀ B; solve M X = Qᵀ B in place.
        let mut mm = self.h.map(|x| Complex64::new(-x, 0.0));
        for i in 0..n {
            mm[(i, i)] += s;
        }
        let mut x = self.qb.map(|x| Complex64::new(x, 0.0));
        for k in 0..n.saturating_sub(1) {
            if mm[(k + 1, k)].norm_sqr() > mm[(k, k)].norm_sqr() {
                for j in k..n {
                    mm.swap((k, j), (k + 1, j));
                }
                for j in 0..m {
                    x.swap((k, j), (k + 1, j));
                }
            }
            let piv = mm[(k, k)];
            if piv == Complex64::new(0.0, 0.0) {
                continue; // singular; caught at the back substitution
            }
            let l = mm[(k + 1, k)] / piv;
            if l != Complex64::new(0.0, 0.0) {
                for j in k + 1..n {
                    let t = mm[(k, j)];
                    mm[(k + 1, j)] -= l * t;
                }
                for j in 0..m {
                    let t = x[(k, j)];
                    x[(k + 1, j)] -= l * t;
                }
            }
        }
        for j in 0..m {
            for i in (0..n).rev() {
                let mut acc = x[(i, j)];
                for k in i + 1..n {
                    acc -= mm[(i, k)] * x[(k, j)];
                }
                x[(i, j)] = acc / mm[(i, i)];
            }
        }
        if x.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return Err(Error::Singular {
                what: format!("sI − A at s = {}", fmt_complex(s)),
                rcond: None,
            });
        }
        let p = self.cq.nrows();
        for i in 0..p {
            for j in 0..m {
                let mut acc = Complex64::new(0.0, 0.0);
                for k in 0..n {
                    acc += x[(k, j)] * self.cq[(i, k)];
                }
                g[(i, j)] += acc;
            }
        }
        Ok(g)
    }

    /// `σ̄(G)` at frequency `w` rad/s (`s = jw`, or `z = e^{jw·dt}`); `w = ∞` gives `σ̄(D)`.
    pub(super) fn sigma_max(&self, w: f64) -> Result<f64> {
        if w.is_infinite() {
            return sigma_max_real(&self.d);
        }
        let s = match self.dt {
            None => Complex64::new(0.0, w),
            Some(dt) => Complex64::from_polar(1.0, w * dt),
        };
        sigma_max_c(&self.eval(s)?)
    }
}

/// Largest singular value of a complex matrix.
///
/// One row or column: the vector norm. Two: the largest eigenvalue of the 2×2 Gram matrix
/// `[[a, b], [b̄, d]]` of the short side in closed form, `(a+d)/2 + √(((a−d)/2)² + |b|²)`,
/// whose relative error is `O(ε)` for the largest eigenvalue of a positive semidefinite
/// matrix (the small one, which would lose accuracy, is not needed). Otherwise an SVD.
pub(super) fn sigma_max_c(g: &DMatrix<Complex64>) -> Result<f64> {
    let (p, m) = g.shape();
    if p == 1 || m == 1 {
        return Ok(g.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt());
    }
    if p == 2 || m == 2 {
        // Gram of the two rows (p = 2) or of the two columns (m = 2).
        let (a, b, d) = if p == 2 {
            let (mut a, mut b, mut d) = (0.0, Complex64::new(0.0, 0.0), 0.0);
            for j in 0..m {
                let (x, y) = (g[(0, j)], g[(1, j)]);
                a += x.norm_sqr();
                d += y.norm_sqr();
                b += x * y.conj();
            }
            (a, b, d)
        } else {
            let (mut a, mut b, mut d) = (0.0, Complex64::new(0.0, 0.0), 0.0);
            for i in 0..p {
                let (x, y) = (g[(i, 0)], g[(i, 1)]);
                a += x.norm_sqr();
                d += y.norm_sqr();
                b += x.conj() * y;
            }
            (a, b, d)
        };
        let h = 0.5 * (a - d);
        return Ok((0.5 * (a + d) + h.hypot(b.norm())).sqrt());
    }
    Ok(crate::linalg::singular_values_c(g)?
        .first()
        .copied()
        .unwrap_or(0.0))
}

/// Largest singular value of a real matrix.
pub(super) fn sigma_max_real(d: &DMatrix<f64>) -> Result<f64> {
    if d.nrows() == 0 || d.ncols() == 0 {
        return Ok(0.0);
    }
    Ok(crate::linalg::svd_full(d)?
        .1
        .first()
        .copied()
        .unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn hessenberg_evaluation_matches_dense_solve() {
        let a = dmatrix![-1.0, 2.0, 0.3, 0.0; 0.5, -3.0, 1.0, 0.2; 0.1, 0.0, -2.0, 4.0;
                         1.0, 0.0, -4.0, -0.5];
        let b = dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0; 0.5, -1.0];
        let c = dmatrix![1.0, 0.0, 2.0, 0.0; 0.0, 1.0, 0.0, 1.0; 1.0, 1.0, 1.0, 1.0];
        let d = dmatrix![0.0, 0.1; 0.2, 0.0; 0.0, 0.0];
        let g = StateSpace::new(a, b, c, d).unwrap();
        let he = HessenbergEval::new(&g);
        for w in [0.0, 0.3, 1.0, 4.0, 100.0] {
            let s = Complex64::new(0.0, w);
            let x = he.eval(s).unwrap();
            let y = g.evalfr(s).unwrap();
            assert!((x - &y).norm() <= 1e-13 * y.norm());
        }
    }

    #[test]
    fn closed_form_sigma_max_matches_svd() {
        let c = |re: f64, im: f64| Complex64::new(re, im);
        for g in [
            DMatrix::from_row_slice(
                2,
                3,
                &[
                    c(1.0, 2.0),
                    c(-0.5, 0.1),
                    c(0.0, 3.0),
                    c(2.0, -1.0),
                    c(0.3, 0.3),
                    c(1.0, 0.0),
                ],
            ),
            DMatrix::from_row_slice(
                3,
                2,
                &[
                    c(1.0, 2.0),
                    c(-0.5, 0.1),
                    c(0.0, 3.0),
                    c(2.0, -1.0),
                    c(0.3, 0.3),
                    c(1.0, 0.0),
                ],
            ),
            DMatrix::from_row_slice(2, 2, &[c(1.0, 0.0), c(1.0, 0.0), c(1.0, 0.0), c(1.0, 0.0)]),
        ] {
            let want = g.singular_values()[0];
            assert!((sigma_max_c(&g).unwrap() - want).abs() <= 4.0 * f64::EPSILON * want);
        }
    }
}
