//! Small-bulge multishift QR sweep with windowed, level-3 off-diagonal updates (the idea of
//! LAPACK `dlaqr5`), used by [`super::hqr::lahqr`] on large active blocks when the Schur
//! factor is wanted.
//!
//! # References
//! - K. Braman, R. Byers, R. Mathias, "The multishift QR algorithm. Part I: Maintaining
//!   well-focused shifts and level 3 performance", SIAM J. Matrix Anal. Appl. 23 (2002)
//!   929–947: a chain of small (3×3) bulges chased together; the transformations of a
//!   diagonal window are accumulated in a small orthogonal `U` and applied to the rest of
//!   `H` and to `Z` by matrix products.
//! - LAPACK 3.12 `dlaqr5` (the sweep) and `dlaqr0` (shifts: eigenvalues of the trailing
//!   `ns×ns` block).
//!
//! Differences from `dlaqr5`, for simplicity: the bulges are 4 rows apart (not 3), and inside
//! a window they are chased one after the other (deepest first) rather than in lockstep. A
//! bulge then never meets the fill of its neighbour, so each chase step is exactly the
//! double-shift step of `dlahqr`, and the sweep is, in exact arithmetic, the product of the
//! `ns/2` double-shift sweeps with the same shifts.
//!
//! Storage: `h` is `n×n`, `z` has `n` columns (any number of rows), both column-major
//! (`h` indexed `i + j·n`). Symbol key: the active block is `l..=i`; a window is
//! rows/columns `ws..=we`; `u` its accumulated orthogonal factor (`w×w`,
//! `w = we − ws + 1`); `pos[j]` the position of the next step of bulge `j`.

use super::hqr::{apply2_right, apply3_right, first_column, larfg};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// Active blocks at least this large are swept with multiple shifts (LAPACK's `NMIN = 75`).
pub(crate) const NMIN: usize = 75;

/// Distance between consecutive bulges of the chain (see the module doc).
const SPACING: usize = 4;

/// Matrices of lower order keep the double-shift iteration throughout: while `H` and `Z`
/// fit in the core's caches its level-1 updates are faster than the windowed products
/// (measured: n = 100 takes 4 ms either way or worse with windows, n = 150 26 ms with
/// windows against 40 ms without).
pub(crate) const MIN_ORDER: usize = 128;

/// Number of shifts for an active block of size `p`. LAPACK's `iparmq` takes about
/// `p / log₂ p`; here the chase inside a window is level-1 work proportional to the number of
/// bulges, and fewer shifts per sweep measured faster (n = 200: 10 shifts 42 ms, 24 shifts
/// 44 ms; n = 400: 10 shifts 192 ms, 16 shifts 191 ms, 24 shifts 207 ms).
fn shift_count(p: usize) -> usize {
    let ns = if p < 300 { 10 } else { 16 };
    (ns.min(p / 6).max(2) / 2) * 2
}

/// Shifts of a sweep as pairs `((re₁, im₁), (re₂, im₂))` from candidate eigenvalues: complex
/// ones in conjugate pairs, real ones paired with each other, largest modulus first (dlaqr0
/// sorts its shifts the same way). `None` when a candidate is not finite.
#[allow(clippy::type_complexity)]
fn pair_shifts(wr: &[f64], wi: &[f64]) -> Option<Vec<((f64, f64), (f64, f64))>> {
    let ns = wr.len();
    let mut pairs = Vec::with_capacity(ns / 2);
    let mut reals = Vec::new();
    let mut k = 0;
    while k < ns {
        if wi[k] != 0.0 && k + 1 < ns {
            pairs.push(((wr[k], wi[k]), (wr[k + 1], wi[k + 1])));
            k += 2;
        } else {
            reals.push(wr[k]);
            k += 1;
        }
    }
    reals.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
    for r in reals.chunks_exact(2) {
        pairs.push(((r[0], 0.0), (r[1], 0.0)));
    }
    if !pairs
        .iter()
        .all(|((a, b), (c, d))| a.is_finite() && b.is_finite() && c.is_finite() && d.is_finite())
    {
        return None;
    }
    pairs.sort_by(|x, y| {
        let m = |p: &((f64, f64), (f64, f64))| p.0.0.hypot(p.0.1);
        m(y).total_cmp(&m(x))
    });
    Some(pairs)
}

/// The eigenvalues of the trailing `ns×ns` block of `H` (ending at row `i`) as shifts
/// (dlaqr0's choice when aggressive early deflation gave too few).
#[allow(clippy::type_complexity)]
fn trailing_shifts(
    h: &[f64],
    n: usize,
    i: usize,
    ns: usize,
) -> Option<Vec<((f64, f64), (f64, f64))>> {
    let s0 = i + 1 - ns;
    let mut t = vec![0.0; ns * ns];
    for c in 0..ns {
        for r in 0..ns.min(c + 2) {
            t[r + c * ns] = h[(s0 + r) + (s0 + c) * n];
        }
    }
    let (wr, wi) = super::hqr::lahqr(&mut t, ns, false, None).ok()?;
    pair_shifts(&wr, &wi)
}

/// One chase step of a double-shift bulge at position `k` (the body of `dlahqr`'s loop 130),
/// restricted to the window `ws..=we`: from the left on columns `k..=we` (and column `k − 1`,
/// whose bulge it removes), from the right on rows `ws..=min(k+3, i)`; the reflector is also
/// accumulated into the window's `u`. With `intro = Some(v)` the step creates the bulge at
/// `k = l` from the first column `v` of the shift polynomial.
#[allow(clippy::too_many_arguments)]
fn chase_step(
    h: &mut [f64],
    n: usize,
    k: usize,
    i: usize,
    intro: Option<[f64; 3]>,
    (ws, we): (usize, usize),
    u: &mut [f64],
    hi: &mut [usize],
) {
    let ix = |r: usize, c: usize| r + c * n;
    let w = we + 1 - ws;
    let nr = 3.min(i - k + 1);
    let mut v = match intro {
        Some(v0) => v0,
        None => super::hqr::bulge_column(h, ix(k, k - 1), nr),
    };
    let t1 = larfg(nr, &mut v);
    if intro.is_none() {
        h[ix(k, k - 1)] = v[0];
        h[ix(k + 1, k - 1)] = 0.0;
        if k + 2 <= i {
            h[ix(k + 2, k - 1)] = 0.0;
        }
    }
    let rows = ws..(k + 3).min(i) + 1;
    if nr == 3 {
        let (v2, v3) = (v[1], v[2]);
        let (t2, t3) = (t1 * v2, t1 * v3);
        for col in h[ix(0, k)..ix(0, we + 1)].chunks_exact_mut(n) {
            let r = &mut col[k..k + 3];
            let sum = r[0] + v2 * r[1] + v3 * r[2];
            r[0] -= sum * t1;
            r[1] -= sum * t2;
            r[2] -= sum * t3;
        }
        apply3_right(h, n, k, rows, v2, v3, t1);
        // Columns c of U vanish below row hi[c]; the reflector mixes three of them.
        let c = k - ws;
        let top = hi[c].max(hi[c + 1]).max(hi[c + 2]);
        hi[c..c + 3].fill(top);
        apply3_right(u, w, c, 0..top + 1, v2, v3, t1);
    } else if nr == 2 {
        let v2 = v[1];
        let t2 = t1 * v2;
        for col in h[ix(0, k)..ix(0, we + 1)].chunks_exact_mut(n) {
            let r = &mut col[k..k + 2];
            let sum = r[0] + v2 * r[1];
            r[0] -= sum * t1;
            r[1] -= sum * t2;
        }
        apply2_right(h, n, k, rows, v2, t1);
        let c = k - ws;
        let top = hi[c].max(hi[c + 1]);
        hi[c..c + 2].fill(top);
        apply2_right(u, w, c, 0..top + 1, v2, t1);
    }
}

/// Applies a window's accumulated `u` outside the window (Braman–Byers–Mathias §3):
/// `H(W, we+1..=i2) ← uᵀ H(W, we+1..=i2)`, `H(i1..ws, W) ← H(i1..ws, W) u`,
/// `Z(:, W) ← Z(:, W) u`; `i1..=i2` are the rows/columns of `H` the iteration keeps up to
/// date (all of them for the Schur factor, the active block for eigenvalues only).
fn apply_window(
    h: &mut [f64],
    n: usize,
    (ws, we): (usize, usize),
    u: &[f64],
    z: Option<&mut [f64]>,
    (i1, i2): (usize, usize),
    tmp: &mut Vec<f64>,
) {
    let w = we + 1 - ws;
    let um = MatRef::from_column_major_slice_with_stride(u, w, w, w);
    let par = Par::Seq;
    // dst ← src·u or uᵀ·src through a reused copy of the block (`tmp`); `ld` is the
    // column stride (and row count) of `m`.
    let mut product =
        |m: &mut [f64], ld: usize, r0: usize, c0: usize, nr: usize, nc: usize, left: bool| {
            if nr == 0 || nc == 0 {
                return;
            }
            tmp.clear();
            for c in c0..c0 + nc {
                tmp.extend_from_slice(&m[r0 + c * ld..r0 + nr + c * ld]);
            }
            let src = MatRef::from_column_major_slice_with_stride(tmp.as_slice(), nr, nc, nr);
            let mm = MatMut::from_column_major_slice_with_stride_mut(m, ld, n, ld);
            let dst = mm.submatrix_mut(r0, c0, nr, nc);
            if left {
                matmul(dst, Accum::Replace, um.transpose(), src, 1.0, par);
            } else {
                matmul(dst, Accum::Replace, src, um, 1.0, par);
            }
        };
    product(h, n, ws, we + 1, w, (i2 + 1).saturating_sub(we + 1), true);
    product(h, n, i1, ws, ws - i1, w, false);
    if let Some(z) = z {
        // z has n columns and any number of rows (see `hqr::lahqr`).
        let zr = z.len() / n;
        product(z, zr, 0, ws, zr, w, false);
    }
}

/// Aggressive early deflation (Braman, Byers, Mathias, "The multishift QR algorithm. Part
/// II: Aggressive early deflation", SIAM J. Matrix Anal. Appl. 23 (2002) 948–973; LAPACK
/// `dlaqr3`) on the trailing `nw×nw` window of the active block `l..=i`.
///
/// The window `T = H(kw.., kw..)` is reduced to Schur form `T = V S Vᵀ` (our `dlahqr`); the
/// spike `s·V(0, :)`, `s = H(kw, kw−1)`, then shows which eigenvalues of `S` are converged:
/// those whose spike entries are below `ε·|λ|` are deflated (moved to the bottom), the others
/// are moved to the top by Bai–Demmel swaps. When something deflated, the undeflated part is
/// returned to Hessenberg form (a reflector that maps the spike to `β e₁`, then a
/// Hessenberg reduction) and `V` is applied to the rest of `H` and to `Z`.
///
/// Returns the number of deflated rows and the undeflated eigenvalues of the window (shift
/// candidates, top to bottom); `None` when the window's QR iteration fails (nothing changed).
#[allow(clippy::type_complexity)]
fn aed(
    h: &mut [f64],
    n: usize,
    l: usize,
    i: usize,
    nw: usize,
    z: Option<&mut [f64]>,
    span: (usize, usize),
) -> Option<(usize, Vec<f64>, Vec<f64>)> {
    use nalgebra::DMatrix;
    let ix = |r: usize, c: usize| r + c * n;
    let kw = i + 1 - nw;
    let jw = nw;
    let spike = if kw > l { h[ix(kw, kw - 1)] } else { 0.0 };
    let mut t = DMatrix::<f64>::from_fn(jw, jw, |r, c| {
        if r > c + 1 {
            0.0
        } else {
            h[ix(kw + r, kw + c)]
        }
    });
    let mut v = DMatrix::<f64>::identity(jw, jw);
    super::hqr::lahqr(t.as_mut_slice(), jw, true, Some(v.as_mut_slice())).ok()?;
    if !t.iter().chain(v.iter()).all(|x| x.is_finite()) {
        return None;
    }
    for c in 0..jw {
        for r in c + 2..jw {
            t[(r, c)] = 0.0;
        }
    }
    let ulp = f64::EPSILON;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let mut sch = crate::RealSchur { q: v, t };
    // Blocks 0..ilst are undeflatable; ns is the end of the undecided part.
    let mut ns = jw;
    let mut ilst = 0;
    while ilst < ns {
        let t = &sch.t;
        let two = ns >= 2 && t[(ns - 1, ns - 2)] != 0.0;
        let (start, size) = if two { (ns - 2, 2) } else { (ns - 1, 1) };
        let mut scale = t[(ns - 1, ns - 1)].abs();
        if two {
            scale += t[(ns - 1, ns - 2)].abs().sqrt() * t[(ns - 2, ns - 1)].abs().sqrt();
        }
        if scale == 0.0 {
            scale = spike.abs();
        }
        let mut sv = (spike * sch.q[(0, ns - 1)]).abs();
        if two {
            sv = sv.max((spike * sch.q[(0, ns - 2)]).abs());
        }
        if sv <= smlnum.max(ulp * scale) {
            ns -= size;
        } else if start == ilst {
            ilst += size;
        } else if let Ok(p) = sch.move_block(start, ilst) {
            let nb = if p + 1 < jw && sch.t[(p + 1, p)] != 0.0 {
                2
            } else {
                1
            };
            ilst = p + nb;
        } else {
            // A rejected swap: keep the rest undeflated (dlaqr3 also gives up on the block).
            break;
        }
    }
    let ld = jw - ns;
    // Undeflated eigenvalues (the shift candidates).
    let (mut wr, mut wi) = (Vec::with_capacity(ns), Vec::with_capacity(ns));
    let mut k = 0;
    while k < ns {
        if k + 1 < ns && sch.t[(k + 1, k)] != 0.0 {
            let (a, b, c) = (sch.t[(k, k)], sch.t[(k, k + 1)], sch.t[(k + 1, k)]);
            let im = b.abs().sqrt() * c.abs().sqrt();
            wr.extend([a, a]);
            wi.extend([im, -im]);
            k += 2;
        } else {
            wr.push(sch.t[(k, k)]);
            wi.push(0.0);
            k += 1;
        }
    }
    if ld == 0 && spike != 0.0 {
        return Some((0, wr, wi));
    }
    let crate::RealSchur { q: mut v, mut t } = sch;
    if ns > 1 && spike != 0.0 {
        // Reflector mapping the spike s·V(0, 0..ns) to β e₁ (dlaqr3 after loop 60).
        let x: Vec<f64> = (0..ns).map(|c| spike * v[(0, c)]).collect();
        let (tau, beta, u) = house(&x);
        // T(0..ns, :) ← (I − τuuᵀ) T(0..ns, :); T(:, 0..ns) ← T(:, 0..ns)(I − τuuᵀ); same on V.
        for c in 0..jw {
            let d: f64 = (0..ns).map(|r| u[r] * t[(r, c)]).sum::<f64>() * tau;
            for r in 0..ns {
                t[(r, c)] -= d * u[r];
            }
        }
        for r in 0..jw {
            let d: f64 = (0..ns).map(|c| t[(r, c)] * u[c]).sum::<f64>() * tau;
            for c in 0..ns {
                t[(r, c)] -= d * u[c];
            }
            let d: f64 = (0..ns).map(|c| v[(r, c)] * u[c]).sum::<f64>() * tau;
            for c in 0..ns {
                v[(r, c)] -= d * u[c];
            }
        }
        // Back to Hessenberg form; the reduction keeps row and column 0, hence β e₁.
        let t11 = t.view((0, 0), (ns, ns)).into_owned();
        let (h11, q1) = super::hessenberg::hessenberg_reduce(&t11, true);
        let q1 = q1?;
        t.view_mut((0, 0), (ns, ns)).copy_from(&h11);
        if ns < jw {
            let t12 = q1.transpose() * t.view((0, ns), (ns, jw - ns));
            t.view_mut((0, ns), (ns, jw - ns)).copy_from(&t12);
        }
        let v1 = v.columns(0, ns) * &q1;
        v.columns_mut(0, ns).copy_from(&v1);
        if kw > l {
            h[ix(kw, kw - 1)] = beta;
        }
    } else if kw > l {
        // ns = 1 keeps its spike entry; ns = 0 deflated the whole window (dlaqr3: S = 0).
        h[ix(kw, kw - 1)] = if ns == 0 { 0.0 } else { spike * v[(0, 0)] };
    }
    if kw > l {
        for r in kw + 1..=i {
            h[ix(r, kw - 1)] = 0.0;
        }
    }
    for c in 0..jw {
        for r in 0..jw {
            h[ix(kw + r, kw + c)] = if r > c + 1 { 0.0 } else { t[(r, c)] };
        }
    }
    apply_window(h, n, (kw, i), v.as_slice(), z, span, &mut Vec::new());
    Some((ld, wr, wi))
}

/// Householder vector of `x` (LAPACK `dlarfg` without the rescaling loop): `(τ, β, u)` with
/// `u₀ = 1` and `(I − τuuᵀ)x = β e₁`.
fn house(x: &[f64]) -> (f64, f64, Vec<f64>) {
    let mut u = x.to_vec();
    let xnorm = x[1..].iter().map(|a| a * a).sum::<f64>().sqrt();
    if xnorm == 0.0 {
        u[0] = 1.0;
        return (0.0, x[0], u);
    }
    let alpha = x[0];
    let beta = -super::hqr::pythag(alpha, xnorm).copysign(alpha);
    let tau = (beta - alpha) / beta;
    let scal = 1.0 / (alpha - beta);
    u[1..].iter_mut().for_each(|a| *a *= scal);
    u[0] = 1.0;
    (tau, beta, u)
}

/// One iteration of the large-block path of [`super::hqr::lahqr`] on the active block
/// `l..=i` (LAPACK `dlaqr0`'s loop body; with `want_t` the whole of `H` is kept up to date,
/// otherwise only the active block): aggressive early
/// deflation, then, unless it deflated enough, a multishift sweep on what remains.
///
/// Returns the number of rows deflated at the bottom (their blocks are standardized), or
/// `None` when neither step could be taken (`h` and `z` unchanged; the caller then takes a
/// double-shift step).
pub(crate) fn aed_and_sweep(
    h: &mut [f64],
    n: usize,
    l: usize,
    i: usize,
    want_t: bool,
    mut z: Option<&mut [f64]>,
) -> Option<usize> {
    let p = i + 1 - l;
    let span = if want_t { (0, n - 1) } else { (l, i) };
    let ns_rec = shift_count(p);
    // dlaqr0 (iparmq): a deflation window as wide as the number of shifts (below n = 500),
    // at most a third of the block.
    let nw = ns_rec.clamp(2, p / 3);
    let (ld, wr, wi) =
        aed(h, n, l, i, nw, z.as_deref_mut(), span).unwrap_or((0, Vec::new(), Vec::new()));
    // dlaqr0's NIBBLE = 14: skip the sweep when over 14% of the window deflated.
    if ld > 0 && (100 * ld > 14 * nw || p - ld < NMIN) {
        return Some(ld);
    }
    let i2 = i - ld;
    let undeflated = wr.len();
    let pairs = if undeflated >= 2 && ld < nw {
        let take = undeflated.min(ns_rec) / 2 * 2;
        let from = undeflated - take;
        // Keep conjugate pairs together.
        let from = if from > 0 && wi[from] != 0.0 && wi[from] < 0.0 {
            from - 1
        } else {
            from
        };
        pair_shifts(&wr[from..], &wi[from..])
    } else {
        None
    };
    let pairs = match pairs {
        Some(pr) if !pr.is_empty() => Some(pr),
        _ => trailing_shifts(h, n, i2, ns_rec.min(i2 + 1 - l)),
    };
    match pairs {
        Some(pr) if !pr.is_empty() => {
            sweep(h, n, l, i2, &pr, z, span);
            Some(ld)
        }
        _ if ld > 0 => Some(ld),
        _ => None,
    }
}

/// One multishift QR sweep on the active block `l..=i` of `h` (and `z`) with the given
/// shift pairs, one bulge per pair; `span` as in [`apply_window`].
#[allow(clippy::type_complexity)]
fn sweep(
    h: &mut [f64],
    n: usize,
    l: usize,
    i: usize,
    pairs: &[((f64, f64), (f64, f64))],
    mut z: Option<&mut [f64]>,
    span: (usize, usize),
) {
    let nb = pairs.len();
    // Window size: the chain (≈ SPACING·nb rows) plus as much again, so that each window
    // moves the chain by about half its size (BBM §3 use windows of about twice the chain).
    let wsize = 2 * SPACING * nb + 4;
    // pos[j]: None before bulge j is created, Some(k) for its next step at k (k = i: done).
    let mut pos: Vec<Option<usize>> = vec![None; nb];
    let mut u = Vec::new();
    let mut hi = Vec::new();
    let mut tmp = Vec::new();
    let mut stalled = false;
    loop {
        // The window starts at the pending column of the top-most live bulge, or at l while
        // bulges remain to be created.
        let ws = if pos.iter().any(Option::is_none) {
            l
        } else {
            match pos.iter().rev().flatten().find(|&&k| k < i) {
                Some(&k) => k - 1,
                None => break,
            }
        };
        // A window that moved nothing (which the spacing rules should exclude) is followed
        // by one that runs to the bottom, so that no bulge is ever left in H.
        let we = if stalled { i } else { (ws + wsize - 1).min(i) };
        let w = we + 1 - ws;
        u.clear();
        u.resize(w * w, 0.0);
        for d in 0..w {
            u[d + d * w] = 1.0;
        }
        hi.clear();
        hi.extend(0..w);
        let before = pos.clone();
        let mut prev: Option<usize> = None;
        for j in 0..nb {
            // A bulge stays SPACING rows behind the one ahead (unless that one is gone), and
            // inside the window: its right update reaches row k + 3.
            let mut limit = if we == i {
                i as isize - 1
            } else {
                we as isize - 3
            };
            if let Some(q) = prev.filter(|&q| q < i) {
                limit = limit.min(q as isize - SPACING as isize);
            }
            let mut k = match pos[j] {
                Some(k) => k,
                None => {
                    if ws != l || (l as isize) > limit {
                        break;
                    }
                    let v = first_column(h, n, l, pairs[j].0, pairs[j].1);
                    chase_step(h, n, l, i, Some(v), (ws, we), &mut u, &mut hi);
                    l + 1
                }
            };
            while (k as isize) <= limit {
                chase_step(h, n, k, i, None, (ws, we), &mut u, &mut hi);
                k += 1;
            }
            pos[j] = Some(k);
            prev = Some(k);
        }
        apply_window(h, n, (ws, we), &u, z.as_deref_mut(), span, &mut tmp);
        stalled = pos == before;
    }
}

#[cfg(test)]
mod tests {
    use super::super::hqr::tests::{check_schur, random};
    use nalgebra::DMatrix;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Backward error, orthogonality and shape of the Schur form on the multishift path
    /// (n ≥ MIN_ORDER), by the double-shift tests' check: the Francis QR with AED is backward
    /// stable too, `O(n·ε)` relative (Braman–Byers–Mathias).
    fn check(a: &DMatrix<f64>) {
        assert!(
            a.nrows() >= super::MIN_ORDER,
            "the test must reach the multishift path"
        );
        check_schur(a);
    }

    #[test]
    fn random_and_sparse_matrices() {
        check(&random(130, 1));
        check(&random(170, 2));
        // Exact zeros (reducible pieces, zero subdiagonals after the reduction).
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut a = random(140, 3);
        a.iter_mut().for_each(|x| {
            if rng.random_range(0..3) < 2 {
                *x = 0.0
            }
        });
        check(&a);
    }

    /// Eigenvalues only (the multishift path restricted to the active block) agree with the
    /// Schur form's: both are backward stable, and a random matrix's eigenvalues are well
    /// conditioned, so they agree to a few ε‖A‖ (10⁻¹² ‖A‖ leaves a factor 100 for the
    /// conditioning).
    #[test]
    fn eigenvalues_only_agree_with_the_schur_form() {
        let a = random(180, 7);
        let ev = crate::linalg::eigvals(&a).expect("eigvals");
        let s = crate::RealSchur::new(&a).expect("schur");
        let mut used = vec![false; ev.len()];
        for z in s.eigenvalues() {
            let (k, d) = ev
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, w)| (k, (w - z).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .expect("as many eigenvalues");
            used[k] = true;
            assert!(
                d <= 1e-12 * a.norm(),
                "eigenvalue {z} missing (distance {d:.2e})"
            );
        }
    }

    /// Eigenvalues that are hard for the shifts and for the AED swaps: the cyclic
    /// permutation (all on the unit circle), a Jordan block (one defective eigenvalue) and a
    /// Hamiltonian of a lightly damped system (± pairs close to the imaginary axis).
    #[test]
    fn hard_spectra() {
        let n = 130;
        let mut p = DMatrix::zeros(n, n);
        for i in 0..n {
            p[((i + 1) % n, i)] = 1.0;
        }
        check(&p);
        let mut j = DMatrix::identity(n, n) * 2.0;
        for i in 0..n - 1 {
            j[(i, i + 1)] = 1.0;
        }
        check(&j.transpose());
        let m = 70;
        let a = random(m, 4) - DMatrix::identity(m, m) * 0.01;
        let b = random(m, 5).columns(0, 1).into_owned();
        let c = random(m, 6).rows(0, 1).into_owned();
        let mut h = DMatrix::zeros(2 * m, 2 * m);
        h.view_mut((0, 0), (m, m)).copy_from(&a);
        h.view_mut((0, m), (m, m)).copy_from(&(&b * b.transpose()));
        h.view_mut((m, 0), (m, m))
            .copy_from(&(-(c.transpose() * &c)));
        h.view_mut((m, m), (m, m)).copy_from(&(-a.transpose()));
        check(&h);
    }
}
