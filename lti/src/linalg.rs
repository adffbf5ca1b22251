//! The one facade over the dense linear-algebra backends (nalgebra, faer).
//!
//! Public signatures of every robctl crate use nalgebra's `DMatrix`; faer is used inside,
//! where it is faster or offers what nalgebra lacks (QZ, fast SVD and eigenvectors), and only
//! through the functions of this module. The real Schur form and the eigenvalues are our own
//! Francis QR (submodule `hqr`), on faer's blocked Hessenberg reduction (`hessenberg`).
//! Architecture invariant: no faer type appears in a public signature; other modules convert
//! through `to_faer`-style helpers kept here.

use crate::error::{Error, Result};
use nalgebra::DMatrix;
use num_complex::Complex64;

pub(crate) use hamiltonian_sq::hamiltonian_eigvals_squared;
pub(crate) use hessenberg::hessenberg_reduce_into;
pub(crate) use inverse_iteration::eigvals_near;

mod hamiltonian_sq;
mod hessenberg;
mod hqr;
mod inverse_iteration;
mod multishift;

/// Eigenvalues of a real square matrix (unordered), by Householder reduction to Hessenberg
/// form and the Francis double-shift QR iteration without accumulating the Schur form
/// (LAPACK `dhseqr` with `JOB = 'E'`, here its `dlahqr` kernel); faer's eigenvalue solver is
/// the fallback should the iteration not converge.
///
/// # Errors
/// [`Error::Dimension`] when `a` is not square, [`Error::NonFinite`] for NaN/∞ entries,
/// [`Error::NoConvergence`] when the QR iteration fails.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// let ev = robctl_lti::linalg::eigvals(&dmatrix![0.0, 1.0; -2.0, -3.0])?;
/// let mut re: Vec<f64> = ev.iter().map(|z| z.re).collect();
/// re.sort_by(f64::total_cmp);
/// assert!((re[0] + 2.0).abs() < 1e-12 && (re[1] + 1.0).abs() < 1e-12);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
///
/// # References
/// LAPACK `dgehrd`, `dlahqr`; see the submodules `hessenberg` and `hqr` for the papers.
pub fn eigvals(a: &DMatrix<f64>) -> Result<Vec<Complex64>> {
    if a.nrows() != a.ncols() {
        return Err(Error::Dimension {
            what: "eigvals: matrix must be square".into(),
            expected: format!("{0}×{0}", a.nrows()),
            found: format!("{}×{}", a.nrows(), a.ncols()),
        });
    }
    crate::error::check_finite("A (eigvals)", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let (mut h, _) = hessenberg::hessenberg_reduce(a, false);
    if let Some(ev) = hessenberg_qr(&mut h) {
        return Ok(ev);
    }
    let ev = to_faer(a).eigenvalues().map_err(|_| Error::NoConvergence {
        routine: "eigvals (Francis QR, then faer's multishift QR)".into(),
        iterations: 30 * n.max(10),
    })?;
    Ok(ev.into_iter().map(|z| Complex64::new(z.re, z.im)).collect())
}

/// Eigenvalues of an upper Hessenberg matrix (entries below the subdiagonal are ignored):
/// [`eigvals`] without the reduction, for callers that already hold `H`.
pub(crate) fn eigvals_hessenberg(h: &DMatrix<f64>) -> Result<Vec<Complex64>> {
    let n = h.nrows();
    if let Some(ev) = hessenberg_qr(&mut h.clone()) {
        return Ok(ev);
    }
    eigvals(&DMatrix::from_fn(n, n, |i, j| {
        if i > j + 1 { 0.0 } else { h[(i, j)] }
    }))
}

/// The eigenvalues of the upper Hessenberg `h` by our Francis QR ([`hqr::lahqr`], eigenvalues
/// only; `h` is overwritten); `None` when it does not converge or gives a non-finite value.
fn hessenberg_qr(h: &mut DMatrix<f64>) -> Option<Vec<Complex64>> {
    let n = h.nrows();
    let (wr, wi) = hqr::lahqr(h.as_mut_slice(), n, false, None).ok()?;
    wr.iter().chain(&wi).all(|x| x.is_finite()).then(|| {
        wr.into_iter()
            .zip(wi)
            .map(|(re, im)| Complex64::new(re, im))
            .collect()
    })
}

/// Copies a nalgebra matrix into a faer matrix.
pub(crate) fn to_faer(a: &DMatrix<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// Copies a faer matrix into a nalgebra matrix.
#[allow(dead_code)]
pub(crate) fn from_faer(a: faer::MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// Real Schur decomposition `A = Q T Qᵀ` (T upper quasi-triangular, Q orthogonal), unordered.
/// Used by [`crate::RealSchur`], which standardizes and reorders.
///
/// Householder Hessenberg reduction ([`hessenberg`]) and our Francis double-shift QR
/// ([`hqr`], LAPACK `dlahqr`), which already leaves the 2×2 blocks standardized. Should it
/// not converge, nalgebra's Francis QR is tried on the original matrix; if that fails too,
/// the error is returned (never a partial form).
pub(crate) fn real_schur_unordered(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    if let Some(qt) = francis_schur(a) {
        return Ok(qt);
    }
    // 100 sweeps per eigenvalue is far above what the double-shift QR needs (≈ 2–4).
    let s = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100 * n.max(1)).ok_or_else(
        || Error::NoConvergence {
            routine: "real Schur (Francis double-shift QR, ours and nalgebra's)".into(),
            iterations: 100 * n.max(1),
        },
    )?;
    Ok(s.unpack())
}

/// Our real Schur form `(Q, T)`, or `None` when the QR iteration did not converge or
/// produced non-finite numbers (overflow on badly scaled input).
fn francis_schur(a: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    let (mut t, q) = hessenberg::hessenberg_reduce(a, true);
    let mut q = q?;
    hqr::lahqr(t.as_mut_slice(), n, true, Some(q.as_mut_slice())).ok()?;
    let finite = t.iter().chain(q.iter()).all(|x| x.is_finite());
    finite.then_some((q, t))
}

/// The real Schur factor `T = Qᵀ A Q` (our Hessenberg reduction and Francis QR, as
/// [`real_schur_unordered`]) with `z ← z·Q` for a `z` of `n` columns and any number of rows,
/// `Q` never formed: for `C·Q` and `Bᵀ·Q` of a model this saves the `n×n` accumulation, half
/// the QR's flops. `None` when the QR does not converge or the numbers overflow.
pub(crate) fn schur_into(a: &DMatrix<f64>, z: &mut DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut t = hessenberg::hessenberg_reduce_into(a, z);
    hqr::lahqr(t.as_mut_slice(), n, true, Some(z.as_mut_slice())).ok()?;
    let finite = t.iter().chain(z.iter()).all(|x| x.is_finite());
    finite.then_some(t)
}

/// `op(A)·op(B)` (`op(M) = Mᵀ` when the flag is set) by faer's cache-blocked matrix product
/// on one thread (Goto & van de Geijn, "Anatomy of high-performance matrix multiplication",
/// ACM TOMS 34 (2008) 12), reading nalgebra's column-major storage without copies.
pub(crate) fn matmul(a: &DMatrix<f64>, ta: bool, b: &DMatrix<f64>, tb: bool) -> DMatrix<f64> {
    fn view(m: &DMatrix<f64>, t: bool) -> faer::MatRef<'_, f64> {
        let v = faer::MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols());
        if t { v.transpose() } else { v }
    }
    let (fa, fb) = (view(a, ta), view(b, tb));
    let mut c = DMatrix::<f64>::zeros(fa.nrows(), fb.ncols());
    if fa.ncols() != fb.nrows() || c.is_empty() {
        // Shapes are the caller's invariant; an inner-dimension mismatch or an empty
        // product gives the zero matrix of the outer shape, never a panic.
        return c;
    }
    let (r, k) = (c.nrows(), c.ncols());
    let dst = faer::MatMut::from_column_major_slice_mut(c.as_mut_slice(), r, k);
    faer::linalg::matmul::matmul(dst, faer::Accum::Replace, fa, fb, 1.0, faer::Par::Seq);
    c
}

/// The order from which [`lu_solve`] uses faer's blocked LU; below it nalgebra's unblocked
/// LU (the same partial pivoting; blocking does not pay in cache-resident sizes). Switching all
/// sizes to faer moved the H∞ conformance case hinfsyn_pub_007, whose γ-optimal closed loop sits
/// at ‖F_l‖∞/γ − 1 ≈ 1e-6, from just inside its 1e-6 tolerance to 1.2e-6 (issue #4 notes).
const BLOCKED_LU_MIN: usize = 64;

/// LU solve `A X = B` with partial pivoting; `None` when `A` is exactly singular.
/// Also returns a cheap reciprocal pivot-growth estimate `min|uᵢᵢ| / max|uᵢᵢ|`.
///
/// faer's blocked right-looking LU (Golub & Van Loan Alg. 3.4.2 in its blocked form, LAPACK
/// `dgetrf`/`dgetrs`): its trailing updates and triangular solves are matrix products, where
/// nalgebra's LU is unblocked (the DARE's 2n×2n solves with 2n right-hand sides were a
/// tenth of its time).
pub(crate) fn lu_solve(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<(DMatrix<f64>, f64)> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n {
        return None;
    }
    if n == 0 {
        return Some((b.clone(), 1.0));
    }
    if n < BLOCKED_LU_MIN {
        let lu = a.clone().lu();
        let u = lu.u();
        let growth = pivot_ratio((0..n).map(|i| u[(i, i)]))?;
        return Some((lu.solve(b)?, growth));
    }
    let fa = faer::MatRef::from_column_major_slice(a.as_slice(), n, n);
    let lu = fa.partial_piv_lu();
    let u = lu.U();
    let growth = pivot_ratio((0..n).map(|i| u[(i, i)]))?;
    let fb = faer::MatRef::from_column_major_slice(b.as_slice(), n, b.ncols());
    let x = from_faer(faer::linalg::solvers::Solve::solve(&lu, fb).as_ref());
    Some((x, growth))
}

/// Complex LU solve `A X = B` with partial pivoting (as [`lu_solve`]: nalgebra's unblocked LU
/// below [`BLOCKED_LU_MIN`], faer's blocked one, LAPACK `zgetrf`/`zgetrs`, above); `None` when
/// a pivot is exactly zero or not finite.
pub(crate) fn lu_solve_c(
    a: &DMatrix<Complex64>,
    b: &DMatrix<Complex64>,
) -> Option<DMatrix<Complex64>> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n {
        return None;
    }
    if n < BLOCKED_LU_MIN {
        return a.clone().lu().solve(b);
    }
    let fa = faer::MatRef::from_column_major_slice(a.as_slice(), n, n);
    let lu = fa.partial_piv_lu();
    let u = lu.U();
    pivot_ratio((0..n).map(|i| u[(i, i)].norm()))?;
    let fb = faer::MatRef::from_column_major_slice(b.as_slice(), n, b.ncols());
    let x = faer::linalg::solvers::Solve::solve(&lu, fb);
    Some(DMatrix::from_fn(n, b.ncols(), |i, j| x[(i, j)]))
}

/// `min|uᵢᵢ| / max|uᵢᵢ|` of an LU factor's pivots; `None` when a pivot is zero or NaN (NaN
/// pivots count as singular).
fn pivot_ratio(pivots: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for d in pivots.map(f64::abs) {
        lo = lo.min(d);
        hi = hi.max(d);
    }
    if lo.is_nan() || lo <= 0.0 {
        return None;
    }
    Some(if hi > 0.0 { lo / hi } else { 0.0 })
}

// ---------------------------------------------------------------------------------------------
// Private helpers of the `lti-analysis` package (zeros, staircase, minreal, hinfnorm).
// ---------------------------------------------------------------------------------------------

/// Full singular value decomposition `A = U diag(s) Vᵀ` with square orthogonal `U` (r×r) and
/// `V` (c×c), singular values in non-increasing order (faer's bidiagonal SVD, LAPACK dgesvd's
/// job). Empty dimensions are allowed and give identity factors.
pub(crate) fn svd_full(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>, DMatrix<f64>)> {
    let (r, c) = a.shape();
    if r == 0 || c == 0 {
        return Ok((DMatrix::identity(r, r), Vec::new(), DMatrix::identity(c, c)));
    }
    let svd = to_faer(a).svd().map_err(|_| Error::NoConvergence {
        routine: "SVD (faer bidiagonal QR)".into(),
        iterations: 30 * r.max(c),
    })?;
    let s = svd.S().column_vector();
    let s: Vec<f64> = (0..r.min(c)).map(|i| s[i]).collect();
    Ok((from_faer(svd.U()), s, from_faer(svd.V())))
}

/// Singular values of a complex matrix, non-increasing (faer's SVD).
pub(crate) fn singular_values_c(a: &DMatrix<Complex64>) -> Result<Vec<f64>> {
    let (r, c) = a.shape();
    if r == 0 || c == 0 {
        return Ok(Vec::new());
    }
    let fa = faer::Mat::<faer::c64>::from_fn(r, c, |i, j| {
        let z = a[(i, j)];
        faer::c64::new(z.re, z.im)
    });
    fa.singular_values().map_err(|_| Error::NoConvergence {
        routine: "complex SVD (faer)".into(),
        iterations: 30 * r.max(c),
    })
}

/// Generalized eigenvalues of the real pencil `A − λ B` by the QZ algorithm (faer's
/// Hessenberg–triangular reduction and real QZ, LAPACK dggev without eigenvectors).
///
/// Returns the pairs `(α, β)` with `λ = α/β`; `β ≈ 0` marks an infinite eigenvalue.
pub(crate) fn gen_eigvals(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<Vec<(Complex64, f64)>> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::ComputeEigenvectors;
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut fa = to_faer(a);
    let mut fb = to_faer(b);
    let mut s_re = faer::diag::Diag::<f64>::zeros(n);
    let mut s_im = faer::diag::Diag::<f64>::zeros(n);
    let mut beta = faer::diag::Diag::<f64>::zeros(n);
    let par = faer::Par::Seq;
    let req = faer::linalg::gevd::gevd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    );
    let mut buf = MemBuffer::new(req);
    faer::linalg::gevd::gevd_real(
        fa.as_mut(),
        fb.as_mut(),
        s_re.as_mut(),
        s_im.as_mut(),
        beta.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|_| Error::NoConvergence {
        routine: "QZ (faer generalized Schur)".into(),
        iterations: 30 * n,
    })?;
    let (re, im, be) = (
        s_re.column_vector(),
        s_im.column_vector(),
        beta.column_vector(),
    );
    // A complex pair is stored in consecutive entries. faer 0.24's real QZ scales the second
    // member of a pair inconsistently (its β is the first member's β, its α uses the other
    // diagonal entry), so the second member is rebuilt as the conjugate of the first: for a
    // real pencil the two are exact conjugates.
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let z = Complex64::new(re[i], im[i]);
        if im[i] != 0.0 && i + 1 < n && im[i + 1] != 0.0 && im[i].signum() != im[i + 1].signum() {
            out.push((z, be[i]));
            out.push((z.conj(), be[i]));
            i += 2;
        } else {
            out.push((z, be[i]));
            i += 1;
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Public SVD facade (added for `robctl-reduce`: nalgebra's SVD loses accuracy on some inputs).
// ---------------------------------------------------------------------------------------------

/// Full SVD `A = U diag(s) Vᵀ` of a real matrix: `U` (r×r) and `V` (c×c) orthogonal, `s`
/// non-increasing (faer's bidiagonal SVD, the job of LAPACK `dgesvd`).
///
/// # Errors
/// [`Error::NoConvergence`] when the bidiagonal QR iteration fails.
///
/// # Example
/// ```
/// use nalgebra::{dmatrix, DMatrix};
/// let a = dmatrix![3.0, 1.0; 1.0, 3.0; 0.0, 1.0];
/// let (u, s, v) = robctl_lti::linalg::svd(&a)?;
/// let mut sig = DMatrix::zeros(3, 2);
/// sig[(0, 0)] = s[0];
/// sig[(1, 1)] = s[1];
/// assert!((&u * sig * v.transpose() - &a).norm() < 1e-14 && s[0] >= s[1]);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
pub fn svd(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>, DMatrix<f64>)> {
    svd_full(a)
}

/// Singular values of a real matrix, non-increasing (faer's bidiagonal SVD without the
/// vectors: LAPACK `dgesvd` with `JOBU = JOBVT = 'N'`, a fraction of the full SVD's work).
///
/// # Errors
/// [`Error::NoConvergence`] when the bidiagonal QR iteration fails.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// let s = robctl_lti::linalg::singular_values(&dmatrix![3.0, 0.0; 0.0, -4.0])?;
/// assert_eq!(s, vec![4.0, 3.0]);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
pub fn singular_values(a: &DMatrix<f64>) -> Result<Vec<f64>> {
    let (r, c) = a.shape();
    if r == 0 || c == 0 {
        return Ok(Vec::new());
    }
    let mut s = to_faer(a)
        .singular_values()
        .map_err(|_| Error::NoConvergence {
            routine: "singular values (faer bidiagonal QR)".into(),
            iterations: 30 * r.max(c),
        })?;
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The values alone agree with the full SVD's to a few ε·σ₁ (same bidiagonalization, the
    /// QR iteration without the rotations' accumulation).
    #[test]
    fn singular_values_agree_with_the_full_svd() {
        for (r, c) in [(1, 1), (5, 3), (3, 5), (40, 40), (90, 70)] {
            let a = DMatrix::from_fn(r, c, |i, j| {
                ((i * 7 + j * 11) % 13) as f64 - 6.0 + 0.1 * (i as f64)
            });
            let s = singular_values(&a).expect("values");
            let (_, s_full, _) = svd(&a).expect("svd");
            assert_eq!(s.len(), s_full.len());
            for (x, y) in s.iter().zip(&s_full) {
                assert!((x - y).abs() <= 20.0 * r.max(c) as f64 * f64::EPSILON * s_full[0]);
            }
            assert!(s.windows(2).all(|w| w[0] >= w[1]));
        }
    }

    /// Both sides of the blocked-LU threshold solve to a backward error of a few `n·ε`
    /// (`‖AX − B‖ / (‖A‖‖X‖ + ‖B‖)`, Higham Thm 9.4), and an exactly singular matrix is
    /// reported, not solved into infinities.
    #[test]
    fn complex_lu_solve_is_backward_stable_and_reports_singularity() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in [5, BLOCKED_LU_MIN - 1, BLOCKED_LU_MIN, 150] {
            let a = DMatrix::from_fn(n, n, |_, _| Complex64::new(r(), r()));
            let b = DMatrix::from_fn(n, 3, |_, _| Complex64::new(r(), r()));
            let x = lu_solve_c(&a, &b).expect("regular");
            let be = (&a * &x - &b).norm() / (a.norm() * x.norm() + b.norm());
            assert!(
                be < 10.0 * n as f64 * f64::EPSILON,
                "n = {n}: backward error {be:e}"
            );
            let mut sing = a.clone();
            sing.set_column(1, &a.column(0).clone_owned());
            sing.set_column(2, &a.column(0).clone_owned());
            let z = Complex64::new(0.0, 0.0);
            sing.column_mut(0).fill(z);
            assert!(
                lu_solve_c(&sing, &b).is_none(),
                "n = {n}: singular matrix solved"
            );
        }
    }
}
