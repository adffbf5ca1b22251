//! Householder reduction to upper Hessenberg form `A = Q H Qᵀ` (LAPACK `dgehrd` + `dorghr`).
//!
//! # References
//! - G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Alg. 7.4.2 (Householder
//!   Hessenberg reduction).
//! - G. Quintana-Ortí, R. van de Geijn, "Improving the performance of reduction to Hessenberg
//!   form", ACM TOMS 32 (2006) 180–194: the blocked variant (LAPACK `dlahr2`), whose trailing
//!   update is a matrix product.
//!
//! From n = 64 the reduction is faer's blocked `hessenberg_in_place` (the Quintana-Ortí–van
//! de Geijn scheme with faer's matrix products in the trailing update); `Q` is accumulated by
//! applying the block reflectors to the identity (`dorghr`'s job), again with faer's blocked
//! kernels. Below that, our unblocked `dgehd2` loop is faster (see [`SMALL`]). The Francis QR
//! that follows is ours ([`super::hqr`]).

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

/// Below this order the reduction is our unblocked loop ([`reduce_small`]). Measured on one
/// thread with the Francis QR after it (Intel Xeon, 2026-12-20, best of 5, alternating
/// binaries), ours against faer's: `RealSchur::new` at n = 30 0.11–0.16 against 0.16–0.19 ms,
/// at 60 0.67–0.71 against 0.76–0.79 ms; at n = 100–120 the two were within the machine's
/// noise (faer ahead for eigenvalues only), and faer's blocked trailing update wins from 128.
/// At n = 10 faer's generic block-reflector machinery was 7 µs of a 24 µs H2 norm.
const SMALL: usize = 64;

/// `H`, and `z ← z·Q` when a `z` is given, for its rows `r0..` (the others must be zero in
/// the columns `1..n` that the reflectors touch).
fn reduce(a: &DMatrix<f64>, z: Option<&mut DMatrix<f64>>, r0: usize) -> DMatrix<f64> {
    let n = a.nrows();
    if n <= 2 {
        // Already Hessenberg (Q = I).
        return a.clone();
    }
    if n < SMALL {
        return reduce_small(a, z, r0);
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

/// Unblocked Householder reduction (LAPACK `dgehd2`; Golub & Van Loan Alg. 7.4.2): for
/// `k = 0..n−2` the reflector `P_k = I − τ v vᵀ` (`v₀ = 1`, `dlarfg`'s sign: `β = −sign(α)‖x‖`)
/// zeroes column `k` below the subdiagonal, `H ← P_k H P_k`, and `z ← z P_k` on rows `r0..`.
/// The norm is formed with scaling by the largest entry, so it neither overflows nor
/// underflows.
fn reduce_small(a: &DMatrix<f64>, mut z: Option<&mut DMatrix<f64>>, r0: usize) -> DMatrix<f64> {
    let n = a.nrows();
    let mut h = a.clone();
    let hs = h.as_mut_slice();
    let mut v = vec![0.0; n];
    // Scratch of right_apply: a row count of H or of z.
    let mut w = vec![0.0; n.max(z.as_deref().map_or(0, DMatrix::nrows))];
    for k in 0..n - 2 {
        // x = H[k+1.., k]
        let col = &hs[k * n + k + 1..(k + 1) * n];
        let scale = col[1..].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        if scale == 0.0 {
            continue;
        }
        // Everything in units of the largest entry: |α − β| ≥ 1 there, so 1/(α − β) cannot
        // overflow even when the column is subnormal.
        let big = scale.max(col[0].abs());
        let alpha = col[0] / big;
        let ssq: f64 = col.iter().map(|x| (x / big) * (x / big)).sum();
        let beta = -ssq.sqrt().copysign(alpha);
        let tau = (beta - alpha) / beta;
        let inv = 1.0 / (alpha - beta);
        let m = n - k - 1;
        v[0] = 1.0;
        for (vi, x) in v[1..m].iter_mut().zip(&col[1..]) {
            *vi = (x / big) * inv;
        }
        let beta = beta * big;
        let v = &v[..m];
        // Column k: β on the subdiagonal, zeros below.
        hs[k * n + k + 1] = beta;
        hs[k * n + k + 2..(k + 1) * n].fill(0.0);
        // From the left: rows k+1.., columns k+1...
        for j in k + 1..n {
            let c = &mut hs[j * n + k + 1..(j + 1) * n];
            let w = tau * c.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            c.iter_mut().zip(v).for_each(|(x, y)| *x -= w * y);
        }
        // From the right: all rows, columns k+1.. (w = H[:, k+1..] v, then a rank-1 update).
        right_apply(hs, n, 0, k + 1, v, tau, &mut w);
        if let Some(z) = z.as_deref_mut() {
            let zr = z.nrows();
            if r0 < zr {
                right_apply(z.as_mut_slice(), zr, r0, k + 1, v, tau, &mut w);
            }
        }
    }
    h
}

/// `M[r0.., c0..c0+len(v)] ← M[r0.., c0..] (I − τ v vᵀ)` for a column-major `M` with `ld` rows.
/// `w` is scratch of at least `ld − r0` entries.
fn right_apply(m: &mut [f64], ld: usize, r0: usize, c0: usize, v: &[f64], tau: f64, w: &mut [f64]) {
    let w = &mut w[..ld - r0];
    w.fill(0.0);
    for (t, &vt) in v.iter().enumerate() {
        let c = &m[(c0 + t) * ld + r0..(c0 + t + 1) * ld];
        w.iter_mut().zip(c).for_each(|(wi, x)| *wi += x * vt);
    }
    for (t, &vt) in v.iter().enumerate() {
        let f = tau * vt;
        let c = &mut m[(c0 + t) * ld + r0..(c0 + t + 1) * ld];
        c.iter_mut().zip(w.iter()).for_each(|(x, wi)| *x -= f * wi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_is_a_similarity() {
        for n in [0, 1, 2, 3, 7, 40, SMALL - 1, SMALL, 70] {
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

    /// The unblocked path scales its norms: entries near the overflow and underflow
    /// thresholds give a finite `H` with the usual relative backward error.
    #[test]
    fn extreme_scales_neither_overflow_nor_underflow() {
        for scale in [1e300, 1e-300] {
            let n = 9;
            let a = DMatrix::from_fn(n, n, |i, j| scale * (((i * 5 + j * 3) % 7) as f64 - 3.0));
            let (h, q) = hessenberg_reduce(&a, true);
            let q = q.expect("q");
            assert!(h.iter().all(|x| x.is_finite()), "scale {scale:e}");
            // Norms of the unscaled matrices would overflow themselves.
            let err = ((&q * &h * q.transpose() - &a) / scale).norm() / (&a / scale).norm();
            assert!(
                err <= 10.0 * n as f64 * f64::EPSILON,
                "scale {scale:e}: {err:e}"
            );
        }
    }

    #[test]
    fn thin_reduction_applies_the_same_q() {
        for n in [1, 2, 3, 9, 40, SMALL, 60] {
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
