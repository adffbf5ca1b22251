//! The CARE by the matrix sign function of the Hamiltonian: the fallback of the H∞
//! existence test when the Schur method of `robctl_lti::care` does not converge (seen on
//! regularized COMPleib plants, where `R` is `O(ε²)` and the Hamiltonian is badly scaled).
//!
//! References: J. D. Roberts, "Linear model reduction and solution of the algebraic Riccati
//! equation by use of the sign function", Int. J. Control 32 (1980) 677–687 (method); R. Byers,
//! "Solving the algebraic Riccati equation with the matrix sign function", Linear Algebra
//! Appl. 85 (1987) 267–279 (determinant scaling `c = |det Z|^{1/2n}`, the least-squares
//! extraction of `X`, eq. (8)).
//!
//! CARE `AᵀX + XA − (XB + S)R⁻¹(XB + S)ᵀ + Q = 0` (the convention of `robctl_lti::care`), with
//! `Ā = A − BR⁻¹Sᵀ`, `G = BR⁻¹Bᵀ`, `Q̄ = Q − SR⁻¹Sᵀ`, `H = [Ā −G; −Q̄ −Āᵀ]`. If `H` has no
//! imaginary-axis eigenvalue, `W = sign(H)` and the stable invariant subspace is
//! `ker(W + I) = range [I; X]`, so `[W12; W22 + I] X = −[W11 + I; W21]` (2n×n, least squares).

use nalgebra::DMatrix;

/// The stabilizing `X` and the gain `K = R⁻¹(BᵀX + Sᵀ)`, or why there is none.
pub(crate) fn care_sign(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> std::result::Result<(DMatrix<f64>, DMatrix<f64>), String> {
    let n = a.nrows();
    let rinv = r
        .clone()
        .try_inverse()
        .ok_or_else(|| "R is singular (sign-function CARE)".to_string())?;
    let zero_s = DMatrix::zeros(n, b.ncols());
    let s = s.unwrap_or(&zero_s);
    let abar = a - b * &rinv * s.transpose();
    let g = b * &rinv * b.transpose();
    let qbar = q - s * &rinv * s.transpose();
    let mut z = DMatrix::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(&abar);
    z.view_mut((0, n), (n, n)).copy_from(&(-&g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-&qbar));
    z.view_mut((n, n), (n, n)).copy_from(&(-abar.transpose()));
    if !z.iter().all(|v| v.is_finite()) {
        return Err("the Hamiltonian has non-finite entries (sign-function CARE)".into());
    }
    // Newton iteration Z ← (Z/c + c Z⁻¹)/2 with Byers' determinant scaling while far from
    // convergence; stop when the relative change is at the rounding level.
    let tol = 1e2 * (2 * n) as f64 * f64::EPSILON;
    let mut converged = false;
    let mut scale = true;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let zi = lu
            .try_inverse()
            .ok_or_else(|| "the Hamiltonian is singular: an eigenvalue at 0".to_string())?;
        let c = if scale && det.is_finite() && det != 0.0 {
            det.abs().powf(1.0 / (2 * n) as f64)
        } else {
            1.0
        };
        let next = (&z / c + &zi * c) * 0.5;
        let change = (&next - &z).norm() / next.norm().max(f64::MIN_POSITIVE);
        z = next;
        if !z.iter().all(|v| v.is_finite()) {
            return Err("the sign iteration overflowed".into());
        }
        if change < 1e-2 {
            scale = false;
        }
        if change <= tol {
            converged = true;
            break;
        }
    }
    // ‖W² − I‖ decides whether an eigenvalue was on (or within rounding of) the axis.
    let w2 = &z * &z - DMatrix::identity(2 * n, 2 * n);
    if !converged && w2.norm() > 1e-6 * z.norm().max(1.0) {
        return Err(
            "the sign iteration did not converge: the Hamiltonian has eigenvalues on (or \
             within rounding of) the imaginary axis"
                .into(),
        );
    }
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    let mut w22 = z.view((n, n), (n, n)).into_owned();
    for i in 0..n {
        w22[(i, i)] += 1.0;
    }
    lhs.view_mut((n, 0), (n, n)).copy_from(&w22);
    let mut rhs = DMatrix::zeros(2 * n, n);
    let mut w11 = z.view((0, 0), (n, n)).into_owned();
    for i in 0..n {
        w11[(i, i)] += 1.0;
    }
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-w11));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n)).into_owned()));
    let x = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|e| format!("least-squares extraction of X failed: {e}"))?;
    let x = (&x + x.transpose()) * 0.5;
    let k = &rinv * (b.transpose() * &x + s.transpose());
    Ok((x, k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn matches_the_closed_form_of_a_scalar_care() {
        // 2ax − x²b²/r + q = 0: x = r(a + √(a² + b²q/r))/b².
        let (a, b, q, r) = (1.0, 2.0, 3.0, 0.5);
        let (x, k) =
            care_sign(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r], None).unwrap();
        let want = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!((x[(0, 0)] - want).abs() <= 1e-13 * want);
        assert!(a - b * k[(0, 0)] < 0.0);
    }

    #[test]
    fn residual_is_small_with_cross_term_and_indefinite_r() {
        let a = dmatrix![0.5, 1.0, 0.0; -1.0, -0.3, 2.0; 0.2, 0.0, -1.0];
        let b = dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0];
        let q = dmatrix![2.0, 0.1, 0.0; 0.1, 1.0, 0.0; 0.0, 0.0, 1.0];
        let r = dmatrix![-25.0, 0.0; 0.0, 1.0]; // H∞ type: −γ² on w
        let s = dmatrix![0.1, 0.0; 0.0, 0.2; 0.0, 0.0];
        let (x, k) = care_sign(&a, &b, &q, &r, Some(&s)).unwrap();
        let xbs = &x * &b + &s;
        let res = a.transpose() * &x + &x * &a
            - &xbs * r.clone().try_inverse().unwrap() * xbs.transpose()
            + &q;
        assert!(
            res.norm() <= 1e-12 * (1.0 + x.norm()),
            "residual {}",
            res.norm()
        );
        let cl = &a - &b * &k;
        assert!(cl.complex_eigenvalues().iter().all(|z| z.re < 0.0));
    }
}
