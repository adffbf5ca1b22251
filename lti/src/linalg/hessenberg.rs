//! Householder reduction to upper Hessenberg form `A = Q H Qᵀ` (LAPACK `dgehrd` + `dorghr`).
//!
//! # References
//! - G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Alg. 7.4.2 (Householder
//!   Hessenberg reduction).
//! - G. Quintana-Ortí, R. van de Geijn, "Improving the performance of reduction to Hessenberg
//!   form", ACM TOMS 32 (2006) 180–194: the blocked variant (LAPACK `dlahr2`), whose trailing
//!   update is a matrix product.
//!
//! The reduction is faer's blocked `hessenberg_in_place` (the Quintana-Ortí–van de Geijn
//! scheme with faer's matrix products in the trailing update, unblocked below n = 256);
//! `Q` is accumulated by applying the block reflectors to the identity (`dorghr`'s job),
//! again with faer's blocked kernels. Only the Francis QR that follows is ours
//! ([`super::hqr`]): the reduction is a sequence of level-3 products where faer is hard to
//! beat, while the QR iteration is where the failures and the time were.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::hessenberg;
use faer::linalg::householder;
use nalgebra::DMatrix;

/// Reduces `a` to upper Hessenberg form. Returns `H` (exact zeros below the first
/// subdiagonal) and, if `want_q`, the orthogonal `Q` with `A = Q H Qᵀ`.
pub(crate) fn hessenberg_reduce(
    a: &DMatrix<f64>,
    want_q: bool,
) -> (DMatrix<f64>, Option<DMatrix<f64>>) {
    let n = a.nrows();
    if !want_q {
        return (reduce(a, None, 0), None);
    }
    // Q = I·Q: row and column 0 of Q are e₁, so the reflectors need only rows 1..n.
    let mut q = DMatrix::identity(n, n);
    (reduce(a, Some(&mut q), 1), Some(q))
}

/// Reduces `a` to upper Hessenberg form `H = Qᵀ A Q` and returns `H`, with `z ← z·Q` for a
/// `z` of `n` columns and any number of rows: `C·Q` and `Bᵀ·Q` of a state-space model at the
/// cost of applying the reflectors to those few rows, without forming `Q`.
pub(crate) fn hessenberg_reduce_into(a: &DMatrix<f64>, z: &mut DMatrix<f64>) -> DMatrix<f64> {
    debug_assert_eq!(z.ncols(), a.nrows());
    reduce(a, Some(z), 0)
}

/// `H`, and `z ← z·Q` when a `z` is given, for its rows `r0..` (the others must be zero in
/// the columns `1..n` that the reflectors touch).
fn reduce(a: &DMatrix<f64>, z: Option<&mut DMatrix<f64>>, r0: usize) -> DMatrix<f64> {
    let n = a.nrows();
    if n <= 2 {
        // Already Hessenberg (Q = I).
        return a.clone();
    }
    let par = faer::Par::Seq;
    let rows = z.as_ref().map_or(0, |z| z.nrows().saturating_sub(r0));
    let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let req = hessenberg::hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default()).or(
        householder::apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(
            n - 1,
            bs,
            rows.max(1),
        ),
    );
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    let mut h = super::to_faer(a);
    let mut tau = faer::Mat::<f64>::zeros(bs, n - 1);
    hessenberg::hessenberg_in_place(h.as_mut(), tau.as_mut(), par, stack, Default::default());
    if let Some(z) = z {
        if rows > 0 {
            let mut zf = super::to_faer(z);
            householder::apply_block_householder_sequence_on_the_right_in_place_with_conj(
                h.as_ref().submatrix(1, 0, n - 1, n - 1),
                tau.as_ref(),
                faer::Conj::No,
                zf.as_mut().submatrix_mut(r0, 1, rows, n - 1),
                par,
                stack,
            );
            *z = super::from_faer(zf.as_ref());
        }
    }
    // The reflectors are stored below the subdiagonal; H has zeros there.
    DMatrix::from_fn(n, n, |i, j| if i > j + 1 { 0.0 } else { h[(i, j)] })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_is_a_similarity() {
        for n in [0, 1, 2, 3, 7, 40] {
            let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 11) as f64 - 5.0);
            let (h, q) = hessenberg_reduce(&a, true);
            let q = q.unwrap();
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(h[(i, j)], 0.0);
                }
            }
            let tol = 10.0 * (n.max(1) as f64) * f64::EPSILON * a.norm().max(1.0);
            assert!((&q * &h * q.transpose() - &a).norm() <= tol);
            assert!((q.transpose() * &q - DMatrix::identity(n, n)).norm() <= tol);
        }
    }

    #[test]
    fn thin_reduction_applies_the_same_q() {
        for n in [1, 2, 3, 9, 40] {
            let a = DMatrix::from_fn(n, n, |i, j| ((3 * i + 7 * j) % 11) as f64 - 5.0);
            let z0 = DMatrix::from_fn(3, n, |i, j| ((i + 2 * j) % 5) as f64 - 2.0);
            let (h, q) = hessenberg_reduce(&a, true);
            let q = q.expect("q");
            let mut z = z0.clone();
            let h2 = hessenberg_reduce_into(&a, &mut z);
            assert_eq!(h, h2);
            // Both apply the same reflectors; only the blocking of the products differs.
            let tol = 10.0 * n as f64 * f64::EPSILON * z0.norm();
            assert!((&z - &z0 * &q).norm() <= tol, "n = {n}");
        }
    }
}
