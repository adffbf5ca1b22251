//! Small dense kernels for the bounds' inner loops, without nalgebra's generic complex paths
//! (which dominate the cost at n ≤ 10): the largest eigenvalue of a Hermitian matrix, the
//! Gram matrix XᴴX, and matrix–vector products.
//!
//! λ_max: Householder reduction to real symmetric tridiagonal form (LAPACK `zhetrd`, the
//! subdiagonal's phases dropped by a diagonal unitary similarity), then bisection on Sturm
//! sequence counts (LAPACK `dstebz`; W. Kahan, "Accurate eigenvalues of a symmetric
//! tri-diagonal matrix", Stanford CS41, 1966): backward stable, so the value is exact for a
//! Hermitian matrix within ~n·ε·‖H‖ of H.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// Largest eigenvalue of the Hermitian matrix `h` (only its lower triangle is read). NaN for
/// non-finite input; −∞ for an empty matrix.
pub(crate) fn lambda_max(h: &DMatrix<Complex64>) -> f64 {
    let n = h.nrows();
    if n == 0 {
        return f64::NEG_INFINITY;
    }
    let (d, e) = tridiagonal(h);
    if !d.iter().chain(e.iter()).all(|x| x.is_finite()) {
        return f64::NAN;
    }
    top_of_tridiagonal(&d, &e)
}

/// Householder tridiagonalization; returns the diagonal and the moduli of the subdiagonal.
fn tridiagonal(h: &DMatrix<Complex64>) -> (Vec<f64>, Vec<f64>) {
    let n = h.nrows();
    // Full Hermitian working copy from the lower triangle, column-major.
    let mut a = vec![Complex64::new(0.0, 0.0); n * n];
    for j in 0..n {
        for i in j..n {
            let z = h[(i, j)];
            a[i + j * n] = z;
            a[j + i * n] = z.conj();
        }
    }
    let mut e = vec![0.0; n.saturating_sub(1)];
    let mut v = vec![Complex64::new(0.0, 0.0); n];
    let mut p = vec![Complex64::new(0.0, 0.0); n];
    for k in 0..n.saturating_sub(2) {
        let m = n - k - 1;
        let col = (k + 1) + k * n;
        let alpha = (0..m).map(|i| a[col + i].norm_sqr()).sum::<f64>().sqrt();
        if alpha == 0.0 {
            e[k] = 0.0;
            continue;
        }
        let x0 = a[col];
        let ph = if x0.norm() > 0.0 {
            x0 / x0.norm()
        } else {
            Complex64::new(1.0, 0.0)
        };
        // v = x + φ‖x‖e₁ (no cancellation), H = I − τ v vᴴ with τ = 2/‖v‖².
        v[..m].copy_from_slice(&a[col..col + m]);
        v[0] += ph * alpha;
        let vn2: f64 = v[..m].iter().map(|z| z.norm_sqr()).sum();
        let tau = 2.0 / vn2;
        // p = τ A₂₂ v, K = (τ/2) vᴴp, q = p − K v, A₂₂ ← A₂₂ − v qᴴ − q vᴴ.
        for i in 0..m {
            let mut s = Complex64::new(0.0, 0.0);
            for j in 0..m {
                s += a[(k + 1 + i) + (k + 1 + j) * n] * v[j];
            }
            p[i] = s * tau;
        }
        let vp: Complex64 = (0..m).map(|i| v[i].conj() * p[i]).sum();
        let kk = vp * (0.5 * tau);
        for i in 0..m {
            p[i] -= kk * v[i];
        }
        for j in 0..m {
            let (vj, qj) = (v[j].conj(), p[j].conj());
            for i in 0..m {
                a[(k + 1 + i) + (k + 1 + j) * n] -= v[i] * qj + p[i] * vj;
            }
        }
        e[k] = alpha;
    }
    if n >= 2 {
        e[n - 2] = a[(n - 1) + (n - 2) * n].norm();
    }
    let d = (0..n).map(|i| a[i + i * n].re).collect();
    (d, e)
}

/// Largest eigenvalue of the symmetric tridiagonal (d, e) by bisection on Sturm counts.
fn top_of_tridiagonal(d: &[f64], e: &[f64]) -> f64 {
    let n = d.len();
    let off = |i: usize| {
        let l = if i > 0 { e[i - 1].abs() } else { 0.0 };
        let r = if i + 1 < n { e[i].abs() } else { 0.0 };
        l + r
    };
    let mut lo = (0..n).map(|i| d[i] - off(i)).fold(f64::INFINITY, f64::min);
    let mut hi = (0..n)
        .map(|i| d[i] + off(i))
        .fold(f64::NEG_INFINITY, f64::max);
    let scale = lo.abs().max(hi.abs());
    if scale == 0.0 {
        return 0.0;
    }
    // Pivots are kept away from 0 by this amount (dstebz's PIVMIN).
    let pivmin = f64::MIN_POSITIVE * e.iter().map(|x| x * x).fold(1.0, f64::max);
    let below = |x: f64| -> usize {
        let mut cnt = 0;
        let mut q = d[0] - x;
        if q.abs() < pivmin {
            q = -pivmin;
        }
        if q < 0.0 {
            cnt += 1;
        }
        for i in 1..n {
            q = d[i] - x - e[i - 1] * e[i - 1] / q;
            if q.abs() < pivmin {
                q = -pivmin;
            }
            if q < 0.0 {
                cnt += 1;
            }
        }
        cnt
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if hi - lo <= 2.0 * f64::EPSILON * lo.abs().max(hi.abs()) || mid <= lo || mid >= hi {
            break;
        }
        if below(mid) == n {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// XᴴX (q×q) by column dot products.
pub(crate) fn gram(x: &DMatrix<Complex64>) -> DMatrix<Complex64> {
    let (p, q) = x.shape();
    let xs = x.as_slice();
    let mut g = DMatrix::zeros(q, q);
    for j in 0..q {
        let cj = &xs[j * p..(j + 1) * p];
        for i in j..q {
            let ci = &xs[i * p..(i + 1) * p];
            let s: Complex64 = ci.iter().zip(cj).map(|(a, b)| a.conj() * b).sum();
            g[(i, j)] = s;
            g[(j, i)] = s.conj();
        }
    }
    g
}

/// y = A x.
pub(crate) fn mul_into(y: &mut DVector<Complex64>, a: &DMatrix<Complex64>, x: &DVector<Complex64>) {
    let p = a.nrows();
    let asl = a.as_slice();
    let ys = y.as_mut_slice();
    ys.iter_mut().for_each(|z| *z = Complex64::new(0.0, 0.0));
    for (j, xj) in x.iter().enumerate() {
        let col = &asl[j * p..(j + 1) * p];
        for (yi, aij) in ys.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

/// y = Aᴴ x (column dot products of A, no transpose formed).
pub(crate) fn mul_adj_into(
    y: &mut DVector<Complex64>,
    a: &DMatrix<Complex64>,
    x: &DVector<Complex64>,
) {
    let p = a.nrows();
    let asl = a.as_slice();
    let xs = x.as_slice();
    for (j, yj) in y.iter_mut().enumerate() {
        let col = &asl[j * p..(j + 1) * p];
        *yj = col.iter().zip(xs).map(|(a, b)| a.conj() * b).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_max_matches_a_full_eigensolver() {
        for n in 1..9 {
            let x = DMatrix::from_fn(n, n, |i, j| {
                Complex64::new(
                    ((i * 7 + j * 3) % 11) as f64 - 5.0,
                    ((i + 2 * j) % 5) as f64 - 2.0,
                )
            });
            let h = &x.adjoint() * &x - DMatrix::identity(n, n) * Complex64::new(30.0, 0.0);
            let want = h.symmetric_eigenvalues().max();
            let got = lambda_max(&h);
            let scale = h.norm();
            // Both are backward stable: agreement to a few n·ε·‖H‖.
            assert!(
                (got - want).abs() <= 20.0 * n as f64 * f64::EPSILON * scale,
                "n {n}: {got} vs {want}"
            );
            let g = gram(&x);
            assert!((g - x.adjoint() * &x).norm() <= 1e-13 * scale);
        }
        assert_eq!(lambda_max(&DMatrix::zeros(3, 3)), 0.0);
    }
}
