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
    if n <= 2 {
        // Already Hessenberg.
        return (a.clone(), want_q.then(|| DMatrix::identity(n, n)));
    }
    let par = faer::Par::Seq;
    let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let req = hessenberg::hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default()).or(
        householder::apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(
            n - 1,
            bs,
            n - 1,
        ),
    );
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    let mut h = super::to_faer(a);
    let mut tau = faer::Mat::<f64>::zeros(bs, n - 1);
    hessenberg::hessenberg_in_place(h.as_mut(), tau.as_mut(), par, stack, Default::default());
    let q = want_q.then(|| {
        let mut q = faer::Mat::<f64>::identity(n, n);
        householder::apply_block_householder_sequence_on_the_right_in_place_with_conj(
            h.as_ref().submatrix(1, 0, n - 1, n - 1),
            tau.as_ref(),
            faer::Conj::No,
            q.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
            par,
            stack,
        );
        super::from_faer(q.as_ref())
    });
    // The reflectors are stored below the subdiagonal; H has zeros there.
    let h = DMatrix::from_fn(n, n, |i, j| if i > j + 1 { 0.0 } else { h[(i, j)] });
    (h, q)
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
}
