//! Small polynomial and least-squares kernels used by the fits. Polynomials are real,
//! coefficients in ascending powers (`c[k]` multiplies `x^k`).
//!
//! Reference: Horner's rule and its error bound, N. J. Higham, *Accuracy and Stability of
//! Numerical Algorithms*, 2nd ed., SIAM, 2002, §5.1.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::{Error, Result};

/// Horner evaluation of a real polynomial at a complex point.
pub(crate) fn eval(c: &[f64], x: Complex64) -> Complex64 {
    c.iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &ck| acc * x + ck)
}

/// Product of two polynomials.
pub(crate) fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &ai) in a.iter().enumerate() {
        for (j, &bj) in b.iter().enumerate() {
            out[i + j] += ai * bj;
        }
    }
    out
}

/// Roots of a real polynomial: eigenvalues of the companion matrix (as MATLAB's `roots`).
/// Leading coefficients below `1e-14 · ‖c‖∞` are dropped: they are roots at infinity.
pub(crate) fn roots(c: &[f64]) -> Result<Vec<Complex64>> {
    let scale = c.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if scale == 0.0 {
        return Ok(Vec::new());
    }
    let mut deg = c.len() - 1;
    while deg > 0 && c[deg].abs() <= 1e-14 * scale {
        deg -= 1;
    }
    // Roots at zero are split off exactly, so that an imposed `s^z` factor stays exact.
    let mut low = 0;
    while low < deg && c[low] == 0.0 {
        low += 1;
    }
    let mut out = vec![Complex64::new(0.0, 0.0); low];
    let m = deg - low;
    if m == 0 {
        return Ok(out);
    }
    let lead = c[deg];
    let mut comp = DMatrix::<f64>::zeros(m, m);
    for i in 1..m {
        comp[(i, i - 1)] = 1.0;
    }
    for i in 0..m {
        comp[(i, m - 1)] = -c[low + i] / lead;
    }
    out.extend(robctl_lti::linalg::eigvals(&comp)?);
    Ok(out)
}

/// Real polynomial with the given roots (conjugate pairs must both be present).
#[cfg(test)]
pub(crate) fn from_roots(r: &[Complex64]) -> Vec<f64> {
    let mut p = vec![Complex64::new(1.0, 0.0)];
    for &z in r {
        let mut next = vec![Complex64::new(0.0, 0.0); p.len() + 1];
        for (k, &pk) in p.iter().enumerate() {
            next[k + 1] += pk;
            next[k] -= pk * z;
        }
        p = next;
    }
    p.iter().map(|z| z.re).collect()
}

/// Least squares `min ‖A x − b‖₂` by Householder QR (LAPACK `xGELS` without pivoting), with
/// the columns scaled to unit norm first; falls back to an SVD with a relative cut-off when
/// `R` is numerically rank deficient. Returns the solution and the residual vector.
pub(crate) fn lstsq(mut a: DMatrix<f64>, b: &DVector<f64>) -> Result<(DVector<f64>, DVector<f64>)> {
    let (m, n) = a.shape();
    if n == 0 {
        return Ok((DVector::zeros(0), b.clone()));
    }
    if m < n {
        return Err(Error::InsufficientData {
            what: "least-squares subproblem".to_string(),
            why: format!("{m} equations for {n} unknowns"),
        });
    }
    let mut scale = vec![1.0; n];
    for j in 0..n {
        let s = a.column(j).norm();
        if s > 0.0 && s.is_finite() {
            scale[j] = s;
            a.column_mut(j).scale_mut(1.0 / s);
        }
    }
    let a0 = a.clone();
    let qr = a.qr();
    let r = qr.r();
    let dmax = (0..n).fold(0.0_f64, |acc, i| acc.max(r[(i, i)].abs()));
    let dmin = (0..n).fold(f64::INFINITY, |acc, i| acc.min(r[(i, i)].abs()));
    let mut x = if dmax > 0.0 && dmin > 1e-12 * dmax {
        let mut qtb = b.clone();
        qr.q_tr_mul(&mut qtb);
        let rhs = qtb.rows(0, n).into_owned();
        r.solve_upper_triangular(&rhs)
            .ok_or_else(|| Error::Singular {
                what: "least-squares triangular factor".to_string(),
                why: "zero on the diagonal".to_string(),
            })?
    } else {
        let svd = a0.clone().svd(true, true);
        let tol = 1e-12 * svd.singular_values.max();
        svd.solve(b, tol).map_err(|why| Error::Singular {
            what: "least-squares subproblem".to_string(),
            why: why.to_string(),
        })?
    };
    let resid = b - &a0 * &x;
    for j in 0..n {
        x[j] /= scale[j];
    }
    Ok((x, resid))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_product_are_recovered() {
        let r = [
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, -2.0),
            Complex64::new(-3.0, 0.0),
            Complex64::new(0.0, 0.0),
        ];
        let p = from_roots(&r);
        let mut got = roots(&p).unwrap();
        got.sort_by(|a, b| {
            a.re.partial_cmp(&b.re)
                .unwrap()
                .then(a.im.partial_cmp(&b.im).unwrap())
        });
        let mut want = r.to_vec();
        want.sort_by(|a, b| {
            a.re.partial_cmp(&b.re)
                .unwrap()
                .then(a.im.partial_cmp(&b.im).unwrap())
        });
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-12, "{g} vs {w}");
        }
        assert_eq!(got.iter().filter(|z| z.norm() == 0.0).count(), 1);
    }

    #[test]
    fn lstsq_solves_consistent_system() {
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 1.0, 1.0, 2.0, 1.0, 3.0, 1.0, 4.0]);
        let x = DVector::from_vec(vec![0.5, -2.0]);
        let b = &a * &x;
        let (got, res) = lstsq(a, &b).unwrap();
        assert!((got - x).norm() < 1e-13);
        assert!(res.norm() < 1e-13);
    }
}
