//! Francis double-shift QR iteration on an upper Hessenberg matrix (LAPACK `dlahqr`):
//! `H = Z T Zᵀ` with `T` upper quasi-triangular in standardized form.
//!
//! # References
//! - J. G. F. Francis, "The QR transformation, part 2", Comput. J. 4 (1962) 332–345.
//! - G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Alg. 7.5.1–7.5.2.
//! - M. Ahues, F. Tisseur, "A new deflation criterion for the QR algorithm", LAPACK Working
//!   Note 122 (1997): the conservative small-subdiagonal test used below (as in `dlahqr`
//!   since LAPACK 3.1).
//! - LAPACK 3.12 `dlahqr` (shift strategy, exceptional shifts every `KEXSH = 10` iterations
//!   without deflation, the two-small-subdiagonals start of the bulge, `ITMAX = 30·max(10, nh)`)
//!   and `dlanv2` (standardized 2×2 blocks, [`crate::schur::small::lanv2`]).
//!
//! - K. Braman, R. Byers, R. Mathias, "The multishift QR algorithm", Parts I and II, SIAM J.
//!   Matrix Anal. Appl. 23 (2002) 929–973: large problems take aggressive early deflation and
//!   multishift sweeps with level-3 updates instead of the double-shift step (submodule
//!   `multishift`, LAPACK `dlaqr0`'s scheme).
//!
//! Storage: `h` is `n×n` and `z` has `n` columns (and any number of rows), both
//! column-major (nalgebra's layout); `h` is indexed `i + j·n`.
//! Symbol key (as in `dlahqr`, 0-based): the active block is rows/columns `l..=i`; `i1..=i2`
//! the columns/rows of `H` a transformation touches (the whole of `T` when it is wanted, only
//! the active block otherwise); `k` the position of the 3×3 reflector chasing the bulge;
//! `m` the row where the bulge starts.

use crate::schur::small::lanv2;

/// Exceptional-shift weights (`dlahqr`'s `DAT1`, `DAT2`) and period (`KEXSH`).
const DAT1: f64 = 0.75;
const DAT2: f64 = -0.4375;
const KEXSH: usize = 10;

/// The Francis iteration failed to split off an eigenvalue within its iteration budget.
#[derive(Debug)]
pub(crate) struct NotConverged;

/// Runs the double-shift QR on the `n×n` Hessenberg matrix `h` (column-major).
///
/// With `want_t`, `h` is overwritten by the full Schur factor `T`; otherwise only the
/// eigenvalues are computed and the parts of `h` outside the diagonal blocks are garbage.
/// With `z = Some(z)`, the transformations are accumulated into `z ← z·Q` (pass the
/// Hessenberg `Q` to get the Schur vectors of the original matrix). `z` is column-major with
/// `n` columns and `z.len() / n` rows: a thin `z` (a few rows, such as `C·Q_H`) carries the
/// transformations to where they are needed without the `n×n` accumulation. Returns the real and
/// imaginary parts of the eigenvalues, in their order along the diagonal (a complex pair as
/// `+`, then `−`).
pub(crate) fn lahqr(
    h: &mut [f64],
    n: usize,
    want_t: bool,
    mut z: Option<&mut [f64]>,
) -> Result<(Vec<f64>, Vec<f64>), NotConverged> {
    debug_assert_eq!(h.len(), n * n);
    // Rows of z (its column stride).
    let zr = z.as_deref().map_or(0, |z| z.len() / n.max(1));
    debug_assert!(z.as_deref().is_none_or(|z| z.len() == zr * n));
    let mut wr = vec![0.0; n];
    let mut wi = vec![0.0; n];
    if n == 0 {
        return Ok((wr, wi));
    }
    let ix = |i: usize, j: usize| i + j * n;
    // Clear out the trash below the subdiagonal (dlahqr does the same).
    for j in 0..n.saturating_sub(2) {
        for i in j + 2..n {
            h[ix(i, j)] = 0.0;
        }
    }
    let ulp = f64::EPSILON;
    let safmin = f64::MIN_POSITIVE;
    let smlnum = safmin * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let mut kdefl = 0usize;
    // Rows `iend..n` hold converged blocks.
    let mut iend = n;
    while iend > 0 {
        let i = iend - 1;
        let mut l = 0usize;
        let mut split = false;
        let mut aed_deflated = 0;
        for _its in 0..=itmax {
            // Look for a single small subdiagonal element (Ahues–Tisseur criterion).
            let mut k = i;
            while k > l {
                let hk = h[ix(k, k - 1)].abs();
                if hk <= smlnum {
                    break;
                }
                let mut tst = h[ix(k - 1, k - 1)].abs() + h[ix(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[ix(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[ix(k + 1, k)].abs();
                    }
                }
                if hk <= ulp * tst {
                    let up = h[ix(k - 1, k)].abs();
                    let ab = hk.max(up);
                    let ba = hk.min(up);
                    let dkk = h[ix(k, k)].abs();
                    let diff = (h[ix(k - 1, k - 1)] - h[ix(k, k)]).abs();
                    let aa = dkk.max(diff);
                    let bb = dkk.min(diff);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[ix(l, l - 1)] = 0.0;
            }
            // A 1×1 or 2×2 block has split off.
            if l + 1 >= i {
                split = true;
                break;
            }
            kdefl += 1;
            // Large problems: aggressive early deflation and a multishift sweep with level-3
            // updates (dlaqr0); exceptional-shift iterations keep the double-shift step.
            // For eigenvalues only, the updates stay inside the active block, which decides.
            let order = if want_t { n } else { i + 1 - l };
            if order >= super::multishift::MIN_ORDER
                && i + 1 - l >= super::multishift::NMIN
                && kdefl % KEXSH != 0
            {
                if let Some(ld) =
                    super::multishift::aed_and_sweep(h, n, l, i, want_t, z.as_deref_mut())
                {
                    if ld > 0 {
                        aed_deflated = ld;
                        break;
                    }
                    continue;
                }
            }
            let (i1, i2) = if want_t { (0, n - 1) } else { (l, i) };
            let (s1, s2) = shifts(h, n, l, i, kdefl);
            let (m, mut v) = bulge_start(h, n, l, i, s1, s2);
            // The double-shift sweep: chase the bulge from row m down to row i.
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    v = bulge_column(h, ix(k, k - 1), nr);
                }
                let t1 = larfg(nr, &mut v);
                if k > m {
                    h[ix(k, k - 1)] = v[0];
                    h[ix(k + 1, k - 1)] = 0.0;
                    if k + 2 <= i {
                        h[ix(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    // dlahqr: H(k,k−1)·(1 − τ) rather than −H(k,k−1), safe when v₂, v₃
                    // underflow.
                    h[ix(k, k - 1)] *= 1.0 - t1;
                }
                if nr == 3 {
                    let (v2, v3) = (v[1], v[2]);
                    let (t2, t3) = (t1 * v2, t1 * v3);
                    // From the left: rows k..k+2, columns k..=i2.
                    for col in h[ix(0, k)..ix(0, i2 + 1)].chunks_exact_mut(n) {
                        let r = &mut col[k..k + 3];
                        let sum = r[0] + v2 * r[1] + v3 * r[2];
                        r[0] -= sum * t1;
                        r[1] -= sum * t2;
                        r[2] -= sum * t3;
                    }
                    // From the right: columns k..k+2, rows i1..=min(k+3, i).
                    let rows = i1..(k + 3).min(i) + 1;
                    apply3_right(h, n, k, rows, v2, v3, t1);
                    if let Some(z) = z.as_deref_mut() {
                        apply3_right(z, zr, k, 0..zr, v2, v3, t1);
                    }
                } else if nr == 2 {
                    let v2 = v[1];
                    let t2 = t1 * v2;
                    for col in h[ix(0, k)..ix(0, i2 + 1)].chunks_exact_mut(n) {
                        let r = &mut col[k..k + 2];
                        let sum = r[0] + v2 * r[1];
                        r[0] -= sum * t1;
                        r[1] -= sum * t2;
                    }
                    apply2_right(h, n, k, i1..i + 1, v2, t1);
                    if let Some(z) = z.as_deref_mut() {
                        apply2_right(z, zr, k, 0..zr, v2, t1);
                    }
                }
            }
        }
        if aed_deflated > 0 {
            // Rows i+1−ld..=i hold converged, standardized blocks.
            let top = i + 1 - aed_deflated;
            let mut r = top;
            while r <= i {
                if r < i && h[ix(r + 1, r)] != 0.0 {
                    let (re, im) = block_eigs([
                        h[ix(r, r)],
                        h[ix(r, r + 1)],
                        h[ix(r + 1, r)],
                        h[ix(r + 1, r + 1)],
                    ]);
                    wr[r] = re[0];
                    wr[r + 1] = re[1];
                    wi[r] = im;
                    wi[r + 1] = -im;
                    r += 2;
                } else {
                    wr[r] = h[ix(r, r)];
                    wi[r] = 0.0;
                    r += 1;
                }
            }
            kdefl = 0;
            iend = top;
            continue;
        }
        if !split {
            return Err(NotConverged);
        }
        if l == i {
            // One real eigenvalue has converged.
            wr[i] = h[ix(i, i)];
            wi[i] = 0.0;
        } else {
            // A 2×2 block has converged: standardize it (dlanv2) and apply the rotation.
            let p = i - 1;
            let (g, s) = lanv2(h[ix(p, p)], h[ix(p, i)], h[ix(i, p)], h[ix(i, i)]);
            h[ix(p, p)] = s[0];
            h[ix(p, i)] = s[1];
            h[ix(i, p)] = s[2];
            h[ix(i, i)] = s[3];
            if want_t {
                // Rows p, i of columns i+1..n; columns p, i of rows 0..p.
                for col in h[ix(0, i + 1).min(n * n)..].chunks_exact_mut(n) {
                    let (x, y) = (col[p], col[i]);
                    col[p] = g.c * x + g.s * y;
                    col[i] = g.c * y - g.s * x;
                }
                rot_cols(h, n, p, 0..p, g.c, g.s);
            }
            if let Some(z) = z.as_deref_mut() {
                rot_cols(z, zr, p, 0..zr, g.c, g.s);
            }
            let (re, im) = block_eigs(s);
            wr[p] = re[0];
            wr[i] = re[1];
            wi[p] = im;
            wi[i] = -im;
        }
        kdefl = 0;
        iend = l;
    }
    Ok((wr, wi))
}

/// The two shifts (eigenvalues of the trailing 2×2 block, or `dlahqr`'s exceptional shifts
/// after `KEXSH` iterations without deflation), as `(re₁ + i·im₁, re₂ + i·im₂)` packed in
/// two pairs. Real shifts are both set to the eigenvalue closer to `H(i,i)` (dlahqr).
fn shifts(h: &[f64], n: usize, l: usize, i: usize, kdefl: usize) -> ((f64, f64), (f64, f64)) {
    let ix = |r: usize, c: usize| r + c * n;
    let (mut h11, mut h12, mut h21, mut h22);
    if kdefl % (2 * KEXSH) == 0 {
        let s = h[ix(i, i - 1)].abs() + h[ix(i - 1, i - 2)].abs();
        h11 = DAT1 * s + h[ix(i, i)];
        h12 = DAT2 * s;
        h21 = s;
        h22 = h11;
    } else if kdefl % KEXSH == 0 {
        let s = h[ix(l + 1, l)].abs() + h[ix(l + 2, l + 1)].abs();
        h11 = DAT1 * s + h[ix(l, l)];
        h12 = DAT2 * s;
        h21 = s;
        h22 = h11;
    } else {
        h11 = h[ix(i - 1, i - 1)];
        h21 = h[ix(i, i - 1)];
        h12 = h[ix(i - 1, i)];
        h22 = h[ix(i, i)];
    }
    let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
    if s == 0.0 {
        return ((0.0, 0.0), (0.0, 0.0));
    }
    h11 /= s;
    h21 /= s;
    h12 /= s;
    h22 /= s;
    let tr = (h11 + h22) / 2.0;
    let det = (h11 - tr) * (h22 - tr) - h12 * h21;
    let rtdisc = det.abs().sqrt();
    if det >= 0.0 {
        // Complex conjugate shifts.
        ((tr * s, rtdisc * s), (tr * s, -rtdisc * s))
    } else {
        // Real shifts: use only the one closer to H(i,i), twice.
        let r1 = tr + rtdisc;
        let r2 = tr - rtdisc;
        let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
            r1
        } else {
            r2
        } * s;
        ((r, 0.0), (r, 0.0))
    }
}

/// Finds the row `m ≥ l` where the bulge may start: two consecutive small subdiagonal
/// entries make the first column of the shift polynomial a negligible perturbation
/// (Golub & Van Loan §7.5.6; dlahqr loop 50). Returns `m` and that scaled first column.
fn bulge_start(
    h: &[f64],
    n: usize,
    l: usize,
    i: usize,
    (rt1r, rt1i): (f64, f64),
    (rt2r, rt2i): (f64, f64),
) -> (usize, [f64; 3]) {
    let ix = |r: usize, c: usize| r + c * n;
    let ulp = f64::EPSILON;
    let mut m = i - 2;
    loop {
        let v = first_column(h, n, m, (rt1r, rt1i), (rt2r, rt2i));
        if m == l {
            return (m, v);
        }
        let h00 = h[ix(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
        let h01 = ulp
            * v[0].abs()
            * (h[ix(m - 1, m - 1)].abs() + h[ix(m, m)].abs() + h[ix(m + 1, m + 1)].abs());
        if h00 <= h01 {
            return (m, v);
        }
        m -= 1;
    }
}

/// The first column of `(H − s₁I)(H − s₂I)` restricted to rows `m..m+3`, scaled to unit
/// 1-norm (dlahqr loop 50; Golub & Van Loan Alg. 7.5.1), for a Hessenberg `H` whose
/// subdiagonal entry `H(m, m−1)` may be ignored.
pub(super) fn first_column(
    h: &[f64],
    n: usize,
    m: usize,
    (rt1r, rt1i): (f64, f64),
    (rt2r, rt2i): (f64, f64),
) -> [f64; 3] {
    let ix = |r: usize, c: usize| r + c * n;
    let h21s = h[ix(m + 1, m)];
    let s = (h[ix(m, m)] - rt2r).abs() + rt2i.abs() + h21s.abs();
    let h21s = h21s / s;
    let mut v = [
        h21s * h[ix(m, m + 1)] + (h[ix(m, m)] - rt1r) * ((h[ix(m, m)] - rt2r) / s)
            - rt1i * (rt2i / s),
        h21s * (h[ix(m, m)] + h[ix(m + 1, m + 1)] - rt1r - rt2r),
        h21s * h[ix(m + 2, m + 1)],
    ];
    let s = v[0].abs() + v[1].abs() + v[2].abs();
    if s > 0.0 {
        v.iter_mut().for_each(|x| *x /= s);
    }
    v
}

/// The `nr ≤ 3` entries of `h` from `at` down a column, read one by one.
///
/// Not `copy_from_slice`: for a run-time length it becomes a `memcpy` call whose two
/// overlapping 16-byte loads read what the previous step's vectorized column update has just
/// stored. That call cost a third of the QR's time at some orders (n ≡ 0, 1 mod 8 with
/// vectors, n ≡ 2, 3 mod 8 without), most likely by store-to-load forwarding failing where a
/// load straddles two stores (inferred from the pattern: the VM has no hardware counters to
/// show it); scalar loads removed it.
#[inline(always)]
pub(super) fn bulge_column(h: &[f64], at: usize, nr: usize) -> [f64; 3] {
    let mut v = [0.0; 3];
    for (r, x) in v.iter_mut().enumerate().take(nr) {
        *x = h[at + r];
    }
    v
}

/// `√(a² + b²)`, directly where the squares can neither overflow nor lose the larger one to
/// underflow, else by `f64::hypot` (libm's scaled, correctly rounded version, several times
/// slower; the direct form is within 2 ulp).
#[inline(always)]
pub(super) fn pythag(a: f64, b: f64) -> f64 {
    let big = a.abs().max(b.abs());
    if big > 1e-150 && big < 1e150 {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// Householder reflector (LAPACK `dlarfg`) for `x = v[..nr]`: on return `v[0] = β` and
/// `v[1..nr]` the essential part of `u` (u₀ = 1) with `(I − τ u uᵀ) x = β e₁`; returns `τ`.
pub(super) fn larfg(nr: usize, v: &mut [f64; 3]) -> f64 {
    if nr <= 1 {
        return 0.0;
    }
    let mut xnorm = v[1..nr].iter().map(|x| x * x).sum::<f64>().sqrt();
    if xnorm == 0.0 {
        return 0.0;
    }
    let mut alpha = v[0];
    let mut beta = -pythag(alpha, xnorm).copysign(alpha);
    let rsafmn = f64::EPSILON / f64::MIN_POSITIVE;
    let safmin = f64::MIN_POSITIVE / f64::EPSILON;
    let mut knt = 0;
    // Rescale tiny vectors so that β is computed without underflow (dlarfg's loop).
    while beta.abs() < safmin && knt < 20 {
        knt += 1;
        v[1..nr].iter_mut().for_each(|x| *x *= rsafmn);
        beta *= rsafmn;
        alpha *= rsafmn;
    }
    if knt > 0 {
        xnorm = v[1..nr].iter().map(|x| x * x).sum::<f64>().sqrt();
        beta = -pythag(alpha, xnorm).copysign(alpha);
    }
    let tau = (beta - alpha) / beta;
    let scal = 1.0 / (alpha - beta);
    v[1..nr].iter_mut().for_each(|x| *x *= scal);
    for _ in 0..knt {
        beta *= safmin;
    }
    v[0] = beta;
    tau
}

/// Columns `k, k+1, k+2` of `m` (rows `rows`) ← columns · `(I − τ u uᵀ)`, `u = (1, v2, v3)`.
pub(super) fn apply3_right(
    m: &mut [f64],
    n: usize,
    k: usize,
    rows: std::ops::Range<usize>,
    v2: f64,
    v3: f64,
    t1: f64,
) {
    let (t2, t3) = (t1 * v2, t1 * v3);
    let (a, rest) = m[k * n..(k + 3) * n].split_at_mut(n);
    let (b, c) = rest.split_at_mut(n);
    let (a, b, c) = (
        &mut a[rows.clone()],
        &mut b[rows.clone()],
        &mut c[rows.clone()],
    );
    for ((x, y), w) in a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()) {
        let sum = *x + v2 * *y + v3 * *w;
        *x -= sum * t1;
        *y -= sum * t2;
        *w -= sum * t3;
    }
}

/// Columns `k, k+1` of `m` (rows `rows`) ← columns · `(I − τ u uᵀ)`, `u = (1, v2)`.
pub(super) fn apply2_right(
    m: &mut [f64],
    n: usize,
    k: usize,
    rows: std::ops::Range<usize>,
    v2: f64,
    t1: f64,
) {
    let t2 = t1 * v2;
    let (a, b) = m[k * n..(k + 2) * n].split_at_mut(n);
    let (a, b) = (&mut a[rows.clone()], &mut b[rows]);
    for (x, y) in a.iter_mut().zip(b.iter_mut()) {
        let sum = *x + v2 * *y;
        *x -= sum * t1;
        *y -= sum * t2;
    }
}

/// Columns `p, p+1` of `m` (rows `rows`) ← `[col p, col p+1] · [c −s; s c]` (LAPACK `drot`).
fn rot_cols(m: &mut [f64], n: usize, p: usize, rows: std::ops::Range<usize>, c: f64, s: f64) {
    let (a, b) = m[p * n..(p + 2) * n].split_at_mut(n);
    let (a, b) = (&mut a[rows.clone()], &mut b[rows]);
    for (x, y) in a.iter_mut().zip(b.iter_mut()) {
        let (u, w) = (*x, *y);
        *x = c * u + s * w;
        *y = c * w - s * u;
    }
}

/// Eigenvalues of a standardized 2×2 block `[a b; c d]` (dlanv2 output): `([re₁, re₂], im)`.
fn block_eigs(s: [f64; 4]) -> ([f64; 2], f64) {
    let [a, b, c, d] = s;
    if c == 0.0 {
        ([a, d], 0.0)
    } else {
        ([a, d], b.abs().sqrt() * c.abs().sqrt())
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::linalg::francis_schur;
    use nalgebra::DMatrix;
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Backward error and orthogonality of our Schur form, and its shape: `T` quasi-triangular
    /// with standardized 2×2 blocks (`dlanv2`: equal diagonal, `b·c < 0`) that never touch.
    /// The Francis QR is backward stable: both residuals are `O(n·ε)` relative (Golub & Van
    /// Loan §7.5.6); `c = 20` covers the constants of the reflector and product roundings.
    /// Shared with the multishift tests.
    pub(in crate::linalg) fn check_schur(a: &DMatrix<f64>) {
        let n = a.nrows();
        let (q, t) = francis_schur(a).expect("our Francis QR converges");
        let tol = 20.0 * n.max(1) as f64 * f64::EPSILON;
        let an = a.norm().max(f64::MIN_POSITIVE);
        let back = (&q * &t * q.transpose() - a).norm() / an;
        let orth = (q.transpose() * &q - DMatrix::identity(n, n)).norm();
        assert!(
            back <= tol,
            "n = {n}: ‖A − QTQᵀ‖/‖A‖ = {back:.2e} > {tol:.2e}"
        );
        assert!(orth <= tol, "n = {n}: ‖QᵀQ − I‖ = {orth:.2e} > {tol:.2e}");
        for j in 0..n {
            for i in j + 2..n {
                assert_eq!(t[(i, j)], 0.0, "T({i},{j}) below the subdiagonal");
            }
        }
        for i in 0..n.saturating_sub(1) {
            if t[(i + 1, i)] != 0.0 {
                assert!(
                    i + 2 >= n || t[(i + 2, i + 1)] == 0.0,
                    "blocks touch at {i}"
                );
                assert_eq!(
                    t[(i, i)],
                    t[(i + 1, i + 1)],
                    "block at {i} not standardized"
                );
                assert!(
                    t[(i, i + 1)] * t[(i + 1, i)] < 0.0,
                    "block at {i} has real eigenvalues"
                );
            }
        }
    }

    /// A thin `z` (here 3 rows) receives exactly the transformations of the full Schur
    /// vectors: `T` is bit for bit the same (the accumulation never feeds back into `H`) and
    /// `z = z₀·Q` to the rounding of the products, on both the double-shift (n < 128) and the
    /// multishift path.
    #[test]
    fn thin_accumulation_matches_the_schur_vectors() {
        for (n, seed) in [(1, 1), (2, 2), (7, 3), (40, 4), (150, 5)] {
            let a = random(n, seed);
            let z0 = DMatrix::from_fn(3, n, |i, j| ((i * 7 + j * 3) % 13) as f64 / 6.0 - 1.0);
            let (q, t) = francis_schur(&a).expect("full");
            let mut z = z0.clone();
            let t2 = crate::linalg::schur_into(&a, &mut z).expect("thin");
            assert_eq!(t, t2, "n = {n}: T differs");
            let tol = 20.0 * n as f64 * f64::EPSILON * z0.norm();
            let err = (&z - &z0 * &q).norm();
            assert!(err <= tol, "n = {n}: ‖z − z₀Q‖ = {err:.2e} > {tol:.2e}");
        }
    }

    pub(in crate::linalg) fn random(n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0))
    }

    proptest! {
        /// The direct `√(a² + b²)` is within 2 ulp of libm's `hypot` (two roundings in the
        /// squares, one in the sum, half an ulp in the root), and exact at the scaled
        /// fallback's extremes.
        #[test]
        fn pythag_agrees_with_hypot(ma in -1.0f64..1.0, ea in -320i32..300, mb in -1.0f64..1.0, eb in -320i32..300) {
            let (a, b) = (ma * 2f64.powi(ea), mb * 2f64.powi(eb));
            let (p, h) = (pythag(a, b), a.hypot(b));
            prop_assert!((p - h).abs() <= 2.0 * f64::EPSILON * h, "{a:e}, {b:e}: {p:e} vs {h:e}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn random_matrices(n in 0usize..=12, seed in 0u64..1_000_000, zeros in 0usize..3) {
            let mut a = random(n, seed);
            // Sparse patterns (reducible matrices, exact zeros on the subdiagonal) too.
            if zeros > 0 {
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
                a.iter_mut().for_each(|x| if rng.random_range(0..3) < zeros { *x = 0.0 });
            }
            check_schur(&a);
        }
    }

    #[test]
    fn eigenvalues_match_the_schur_form() {
        let a = random(30, 7);
        let n = a.nrows();
        let (mut h, _) = crate::linalg::hessenberg::hessenberg_reduce(&a, false);
        let (wr, wi) = lahqr(h.as_mut_slice(), n, false, None).unwrap();
        let (_, t) = francis_schur(&a).unwrap();
        let s = crate::RealSchur {
            q: DMatrix::identity(n, n),
            t,
        };
        // Same spectrum (as multisets) whether or not T is accumulated: the eigenvalues are
        // well conditioned for a random matrix, so both agree to a few ε‖A‖.
        for z in s.eigenvalues() {
            let d = wr
                .iter()
                .zip(&wi)
                .map(|(r, i)| (num_complex::Complex64::new(*r, *i) - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-12 * a.norm(),
                "eigenvalue {z} missing (distance {d:.2e})"
            );
        }
    }

    /// Matrices on which unmodified Francis shifts stall: the cyclic permutation (all
    /// eigenvalues on the unit circle; the standard shifts are zero and the exceptional shifts
    /// of `dlahqr` are needed), Jordan blocks, companion matrices, exact zeros and a graded
    /// matrix.
    #[test]
    fn hard_cases() {
        for n in [2, 3, 4, 7, 10] {
            let mut p = DMatrix::zeros(n, n);
            for i in 0..n {
                p[((i + 1) % n, i)] = 1.0;
            }
            check_schur(&p);
            let mut j = DMatrix::identity(n, n) * 2.0;
            for i in 0..n - 1 {
                j[(i, i + 1)] = 1.0;
            }
            check_schur(&j);
            check_schur(&j.transpose());
            // Companion matrix of (s + 1)ⁿ: one eigenvalue of multiplicity n.
            let mut c = DMatrix::zeros(n, n);
            let mut binom = 1.0;
            for k in 0..n {
                binom = binom * (n - k) as f64 / (k + 1) as f64;
                c[(0, k)] = -binom;
            }
            for i in 1..n {
                c[(i, i - 1)] = 1.0;
            }
            check_schur(&c);
            let graded = DMatrix::from_fn(n, n, |i, j| 10f64.powi(-2 * (i + j) as i32));
            check_schur(&graded);
        }
        check_schur(&DMatrix::zeros(5, 5));
        check_schur(&DMatrix::from_element(4, 4, 1.0));
    }

    /// A Hamiltonian `[A, BBᵀ; −CᵀC, −Aᵀ]` (eigenvalues in ± pairs, as in `care` and
    /// `hinfnorm`) of a lightly damped oscillator chain: many pairs close to the axis.
    #[test]
    fn hamiltonian_matrices() {
        for (n, seed) in [(3, 1), (6, 2), (20, 3)] {
            let a = random(n, seed) - DMatrix::identity(n, n) * 0.01;
            let b = random(n, seed + 10).columns(0, 1).into_owned();
            let c = random(n, seed + 20).rows(0, 1).into_owned();
            let mut h = DMatrix::zeros(2 * n, 2 * n);
            h.view_mut((0, 0), (n, n)).copy_from(&a);
            h.view_mut((0, n), (n, n)).copy_from(&(&b * b.transpose()));
            h.view_mut((n, 0), (n, n))
                .copy_from(&(-(c.transpose() * &c)));
            h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
            check_schur(&h);
        }
    }

    /// Dense `{shape, data}` (row-major) or sparse COO matrix of `shared/benchmarks/slicot-mor`.
    fn mor_matrix(v: &serde_json::Value) -> DMatrix<f64> {
        let dim = |k: usize| v["shape"][k].as_u64().unwrap() as usize;
        let mut m = DMatrix::zeros(dim(0), dim(1));
        if v["format"] == "coo" {
            let base = v["index_base"].as_u64().unwrap_or(0) as usize;
            let (r, c, x) = (&v["row"], &v["col"], &v["val"]);
            for k in 0..x.as_array().unwrap().len() {
                let (i, j) = (
                    r[k].as_u64().unwrap() as usize,
                    c[k].as_u64().unwrap() as usize,
                );
                m[(i - base, j - base)] += x[k].as_f64().unwrap();
            }
        } else {
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    m[(i, j)] = v["data"][i][j].as_f64().unwrap();
                }
            }
        }
        m
    }

    /// The ISS 1R model (n = 270, SLICOT model-reduction benchmarks) and the 540×540
    /// Hamiltonian of its H∞ level set at γ = 0.1: faer's multishift QR hung on a Hamiltonian
    /// of this family (the 580×580 one of a reduced ISS error system in `robctl-reduce`).
    #[test]
    #[ignore = "slow: a 540×540 Schur form in a debug build"]
    fn iss_model_and_its_hamiltonian() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/benchmarks/slicot-mor/json/iss.json"
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let m = &v["matrices"];
        let (a, b, c) = (
            mor_matrix(&m["A"]),
            mor_matrix(&m["B"]),
            mor_matrix(&m["C"]),
        );
        let n = a.nrows();
        assert_eq!(n, 270);
        check_schur(&a);
        let gamma = 0.1;
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&a);
        h.view_mut((0, n), (n, n))
            .copy_from(&(&b * b.transpose() / gamma));
        h.view_mut((n, 0), (n, n))
            .copy_from(&(-(c.transpose() * &c) / gamma));
        h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
        check_schur(&h);
        let ev = crate::linalg::eigvals(&h).unwrap();
        assert_eq!(ev.len(), 2 * n);
    }

    /// A random 6×6 Hamiltonian `[A, G; F, −Aᵀ]` (`G`, `F` symmetric) of the kind `hinfsyn`'s
    /// CARE builds for 3-state plants, with exact zeros in the data (the shape of the plants
    /// on which nalgebra's Francis QR stalled, see `robctl-hinf`'s rotated `care` retry).
    fn sparse_hamiltonian(seed: u64) -> DMatrix<f64> {
        let n = 3;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = || {
            if rng.random_range(0..4) == 0 {
                0.0
            } else {
                rng.random_range(-1.0..1.0)
            }
        };
        let a = DMatrix::from_fn(n, n, |_, _| x());
        let b = DMatrix::from_fn(n, 2, |_, _| x());
        let c = DMatrix::from_fn(2, n, |_, _| x());
        let gamma2 = 0.5;
        // G = B diag(1, −1/γ²) Bᵀ (indefinite, as for the X∞ equation), F = −CᵀC.
        let w = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, -1.0 / gamma2]));
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&a);
        h.view_mut((0, n), (n, n))
            .copy_from(&(-(&b * w * b.transpose())));
        h.view_mut((n, 0), (n, n))
            .copy_from(&(-(c.transpose() * &c)));
        h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
        h
    }

    /// Seeds below 20 000 on which nalgebra's Francis QR (ε, 600 sweeps) does not converge,
    /// as printed by `sparse_hamiltonians_where_nalgebra_fails`; they are inputs, checked
    /// here on every run together with the first 400 seeds.
    const NALGEBRA_FAILS: [u64; 8] = [1789, 4288, 5525, 5940, 6079, 9129, 14664, 15216];

    #[test]
    fn sparse_hamiltonians() {
        for seed in (0..400).chain(NALGEBRA_FAILS) {
            check_schur(&sparse_hamiltonian(seed));
        }
    }

    /// Diagnostic: counts the sparse Hamiltonians on which nalgebra's Francis QR fails and
    /// checks ours on them (`--ignored --nocapture` prints the seeds).
    #[test]
    #[ignore = "diagnostic: 20 000 Schur forms against nalgebra's"]
    fn sparse_hamiltonians_where_nalgebra_fails() {
        let mut fails = Vec::new();
        for seed in 0..20_000 {
            let h = sparse_hamiltonian(seed);
            if nalgebra::linalg::Schur::try_new(h.clone(), f64::EPSILON, 600).is_none() {
                fails.push(seed);
                check_schur(&h);
            }
        }
        eprintln!("nalgebra's Schur failed on seeds {fails:?}; ours converged on all of them");
    }

    #[test]
    fn deterministic_n100() {
        check_schur(&random(100, 100));
    }

    #[test]
    #[ignore = "slow: n = 400 in a debug build (about 10 s)"]
    fn deterministic_n400() {
        check_schur(&random(400, 400));
    }
}
