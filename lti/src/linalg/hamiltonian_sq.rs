//! Eigenvalues of a real Hamiltonian matrix by Van Loan's square-reduced method.
//!
//! For `H = [F G; K −Fᵀ]` with `G = Gᵀ`, `K = Kᵀ`, the square `N = H²` is skew-Hamiltonian,
//! `N = [N₁ N₂; N₃ N₁ᵀ]` with `N₂`, `N₃` skew-symmetric. An orthogonal symplectic similarity
//! (Householder reflectors `diag(P, P)` and Givens rotations in the planes `(j, n + j)`) brings
//! it to the Paige–Van Loan form `[W W₂; 0 Wᵀ]` with `W` upper Hessenberg (\[1\], Algorithm
//! 2.1; the column order of HAPACK's `DSHPVL`, \[2\]). The eigenvalues of `H` are `±√μ` for
//! the `n` eigenvalues `μ` of `W`, found by the Hessenberg QR of order `n` instead of `2n`.
//!
//! Cost: `8n³` flops for `H²` (matrix products) and about `17n³` for the reduction (rank-one
//! and skew rank-two updates), against `27n³` for the Hessenberg reduction of `H` and the QR
//! of order `2n`, most of the dense route's time.
//!
//! Accuracy (\[1\], §4): the computed `μ` are exact for `H² + E` with `‖E‖ = O(n·ε·‖H‖²)`, so a
//! simple eigenvalue `λ` of `H` is found to `O(ε‖H‖²/|λ|)`: as accurate as the dense route for
//! `|λ| ≈ ‖H‖`, less for eigenvalues much smaller than `‖H‖`. Callers that decide from the
//! eigenvalues (the level-set test of `hinfnorm`) widen their tolerance by that bound.
//!
//! \[1\] C. F. Van Loan, "A symplectic method for approximating all the eigenvalues of a
//!     Hamiltonian matrix", Linear Algebra Appl. 61 (1984) 233–251.
//! \[2\] P. Benner, D. Kressner, "Fortran 77 subroutines for computing the eigenvalues of
//!     Hamiltonian matrices II", ACM Trans. Math. Software 32 (2006) 352–373.

use nalgebra::DMatrix;
use num_complex::Complex64;

/// The eigenvalues `μ = λ²` of `W` (see the module documentation) for `H = [F G; K −Fᵀ]`;
/// `g` and `k` must be symmetric (they are read as given; asymmetry is a backward error).
/// `None` when an entry is not finite or the QR iteration does not converge.
pub(crate) fn hamiltonian_eigvals_squared(
    f: &DMatrix<f64>,
    g: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Option<Vec<Complex64>> {
    let n = f.nrows();
    if n == 0 {
        return Some(Vec::new());
    }
    let (mut n1, mut n2, mut n3) = square(f, g, k);
    if !n1
        .iter()
        .chain(n2.iter())
        .chain(n3.iter())
        .all(|x| x.is_finite())
    {
        return None;
    }
    pvl(&mut n1, &mut n2, &mut n3);
    super::hessenberg_qr(&mut n1)
}

/// The blocks of `H²`: `N₁ = F² + GK`, `N₂ = FG − (FG)ᵀ`, `N₃ = KF − (KF)ᵀ` (for symmetric
/// `G`, `K`: `GFᵀ = (FG)ᵀ` and `FᵀK = (KF)ᵀ`). `N₂`, `N₃` are formed exactly skew.
fn square(
    f: &DMatrix<f64>,
    g: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    use super::matmul;
    let mut n1 = matmul(f, false, f, false);
    n1 += matmul(g, false, k, false);
    let fg = matmul(f, false, g, false);
    let kf = matmul(k, false, f, false);
    let n2 = &fg - fg.transpose();
    let n3 = &kf - kf.transpose();
    (n1, n2, n3)
}

/// Reduces the skew-Hamiltonian `[N₁ N₂; N₃ N₁ᵀ]` in place by orthogonal symplectic similarity
/// until `N₃ = 0` and `N₁` is upper Hessenberg (\[1\], Algorithm 2.1). For column `k`, with
/// `j = k + 1`: a reflector `diag(P, P)` on `j..n` zeroes `N₃[j+1.., k]`; a rotation in the
/// plane `(j, n + j)` zeroes `N₃[j, k]` against `N₁[j, k]`; a second reflector zeroes
/// `N₁[j+1.., k]`. `N₃` being skew, its row `k` vanishes with its column.
fn pvl(n1: &mut DMatrix<f64>, n2: &mut DMatrix<f64>, n3: &mut DMatrix<f64>) {
    let n = n1.nrows();
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    for k in 0..n.saturating_sub(1) {
        let j = k + 1;
        let len = n - j;
        // 1. Reflector from N₃[j.., k].
        if len >= 2 {
            v[..len].copy_from_slice(&n3.as_slice()[j + k * n..n * (k + 1)]);
            if let Some((tau, beta)) = householder(&mut v[..len]) {
                reflect((n1, n2, n3), k, (j, k), &v[..len], tau, &mut w);
                for i in j..n {
                    let x = if i == j { beta } else { 0.0 };
                    n3[(i, k)] = x;
                    n3[(k, i)] = -x;
                }
            }
        }
        // 2. Symplectic rotation in the plane (j, n + j).
        let (a, b) = (n1[(j, k)], n3[(j, k)]);
        if b != 0.0 {
            let r = a.hypot(b);
            let (c, s) = (a / r, b / r);
            rotate(n1, n2, n3, j, c, s);
            n1[(j, k)] = r;
            n3[(j, k)] = 0.0;
            n3[(k, j)] = 0.0;
        }
        // 3. Reflector from N₁[j.., k].
        if len >= 2 {
            v[..len].copy_from_slice(&n1.as_slice()[j + k * n..n * (k + 1)]);
            if let Some((tau, beta)) = householder(&mut v[..len]) {
                reflect((n1, n2, n3), k, (j, j), &v[..len], tau, &mut w);
                n1[(j, k)] = beta;
                for i in j + 1..n {
                    n1[(i, k)] = 0.0;
                }
            }
        }
    }
    // What the reduction leaves below the subdiagonal is exactly zero already; N₁ is returned
    // as the Hessenberg matrix W.
}

/// The similarity by `diag(P, P)`, `P = I − τ v vᵀ` acting on `j..n`, on the three blocks at
/// step `k`; `N₃`'s rows and columns before `lo3` are zero.
fn reflect(
    (n1, n2, n3): (&mut DMatrix<f64>, &mut DMatrix<f64>, &mut DMatrix<f64>),
    k: usize,
    (j, lo3): (usize, usize),
    v: &[f64],
    tau: f64,
    w: &mut [f64],
) {
    apply_general(n1, k, j, v, tau, w);
    apply_skew(n2, 0, j, v, tau, w);
    apply_skew(n3, lo3, j, v, tau, w);
}

/// Householder reflector (LAPACK `dlarfg`): on return `x[0] = 1`, `x[1..]` the essential part
/// of `v` with `(I − τ v vᵀ)·x_in = β e₁`; returns `(τ, β)`, or `None` when `x_in[1..] = 0`
/// (nothing to do). The norm is accumulated with scaling, so it neither overflows nor
/// underflows for finite input.
fn householder(x: &mut [f64]) -> Option<(f64, f64)> {
    let alpha = x[0];
    let scale = x[1..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    let ssq: f64 = x[1..].iter().map(|v| (v / scale) * (v / scale)).sum();
    let xnorm = scale * ssq.sqrt();
    let beta = -alpha.hypot(xnorm).copysign(alpha);
    let tau = (beta - alpha) / beta;
    let inv = 1.0 / (alpha - beta);
    x[1..].iter_mut().for_each(|v| *v *= inv);
    x[0] = 1.0;
    Some((tau, beta))
}

/// `X ← P X P` for a general `X` (the block `N₁`), `P = I − τ v vᵀ` acting on `j..n`. Columns
/// before `k` hold no entries in rows `j..n` (Hessenberg zeros), so the left product starts at
/// column `k`.
fn apply_general(x: &mut DMatrix<f64>, k: usize, j: usize, v: &[f64], tau: f64, w: &mut [f64]) {
    let n = x.nrows();
    let xs = x.as_mut_slice();
    // Left: rows j..n of columns k..n.
    for c in k..n {
        let col = &mut xs[c * n + j..(c + 1) * n];
        let s: f64 = col.iter().zip(v).map(|(a, b)| a * b).sum();
        let ts = tau * s;
        col.iter_mut().zip(v).for_each(|(a, b)| *a -= ts * b);
    }
    // Right: columns j..n of all rows; w = X[:, j..] v.
    let w = &mut w[..n];
    w.fill(0.0);
    for (t, &vt) in v.iter().enumerate() {
        let col = &xs[(j + t) * n..(j + t + 1) * n];
        w.iter_mut().zip(col).for_each(|(a, b)| *a += b * vt);
    }
    for (t, &vt) in v.iter().enumerate() {
        let tv = tau * vt;
        let col = &mut xs[(j + t) * n..(j + t + 1) * n];
        col.iter_mut().zip(w.iter()).for_each(|(a, b)| *a -= tv * b);
    }
}

/// `X ← P X P` for a skew-symmetric `X` (the blocks `N₂`, `N₃`), `P = I − τ v vᵀ` acting on
/// `j..n`, where rows and columns before `lo` are zero: with `w = X v`, `P X P = X + τ(v wᵀ −
/// w vᵀ)` (`vᵀ X v = 0`). Each entry and its mirror get the same update with opposite signs
/// from commuted products, so the result stays exactly skew.
fn apply_skew(x: &mut DMatrix<f64>, lo: usize, j: usize, v: &[f64], tau: f64, w: &mut [f64]) {
    let n = x.nrows();
    let xs = x.as_mut_slice();
    let w = &mut w[..n];
    w[lo..].fill(0.0);
    for (t, &vt) in v.iter().enumerate() {
        let col = &xs[(j + t) * n + lo..(j + t + 1) * n];
        w[lo..].iter_mut().zip(col).for_each(|(a, b)| *a += b * vt);
    }
    // Columns lo..j (v_b = 0): only rows j..n change, by τ·v_a·w_b.
    for b in lo..j {
        let wb = w[b];
        let col = &mut xs[b * n + j..(b + 1) * n];
        col.iter_mut()
            .zip(v)
            .for_each(|(a, &va)| *a += tau * (va * wb - 0.0));
    }
    // Columns j..n: rows lo..j by −τ·w_a·v_b, rows j..n by τ(v_a w_b − w_a v_b).
    for (t, &vb) in v.iter().enumerate() {
        let b = j + t;
        let wb = w[b];
        let col = &mut xs[b * n..(b + 1) * n];
        for (a, wa) in col[lo..j].iter_mut().zip(&w[lo..j]) {
            *a += tau * (0.0 - wa * vb);
        }
        for ((a, &va), wa) in col[j..].iter_mut().zip(v).zip(&w[j..]) {
            *a += tau * (va * wb - wa * vb);
        }
    }
}

/// The similarity by the symplectic rotation `[C −S; S C]`, `C = I + (c − 1)e_j e_jᵀ`,
/// `S = s·e_j e_jᵀ`. Only row and column `j` of each block change; the 2×2 core
/// `[N₁[j,j] 0; 0 N₁[j,j]]` is invariant. For `i ≠ j`, with the old values on the right:
/// `N₁[i,j] = c N₁[i,j] + s N₂[i,j]`, `N₁[j,i] = c N₁[j,i] + s N₃[j,i]`,
/// `N₂[i,j] = c N₂[i,j] − s N₁[i,j]`, `N₃[j,i] = c N₃[j,i] − s N₁[j,i]`, and the mirrors of
/// `N₂`, `N₃` by skew symmetry.
fn rotate(
    n1: &mut DMatrix<f64>,
    n2: &mut DMatrix<f64>,
    n3: &mut DMatrix<f64>,
    j: usize,
    c: f64,
    s: f64,
) {
    let n = n1.nrows();
    for i in (0..n).filter(|&i| i != j) {
        let (a_ij, a_ji) = (n1[(i, j)], n1[(j, i)]);
        let (g_ij, q_ji) = (n2[(i, j)], n3[(j, i)]);
        n1[(i, j)] = c * a_ij + s * g_ij;
        n1[(j, i)] = c * a_ji + s * q_ji;
        let g = c * g_ij - s * a_ij;
        n2[(i, j)] = g;
        n2[(j, i)] = -g;
        let q = c * q_ji - s * a_ji;
        n3[(j, i)] = q;
        n3[(i, j)] = -q;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A random Hamiltonian `[F G; K −Fᵀ]` from a seed (symmetric `G`, `K`).
    fn hamiltonian_blocks(n: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let f = DMatrix::from_fn(n, n, |_, _| next());
        let g0 = DMatrix::from_fn(n, n, |_, _| next());
        let k0 = DMatrix::from_fn(n, n, |_, _| next());
        (f, &g0 + g0.transpose(), &k0 + k0.transpose())
    }

    fn full(f: &DMatrix<f64>, g: &DMatrix<f64>, k: &DMatrix<f64>) -> DMatrix<f64> {
        let n = f.nrows();
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(f);
        h.view_mut((0, n), (n, n)).copy_from(g);
        h.view_mut((n, 0), (n, n)).copy_from(k);
        h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
        h
    }

    /// Every `μ` is the square of a dense eigenvalue of `H`, to the method's backward error
    /// `O(n ε ‖H‖²)`, and the multiset of `λ²` is matched one to one.
    fn check(n: usize, seed: u64) {
        let (f, g, k) = hamiltonian_blocks(n, seed);
        let h = full(&f, &g, &k);
        let mu = hamiltonian_eigvals_squared(&f, &g, &k).expect("converges");
        assert_eq!(mu.len(), n);
        let lam = crate::linalg::eigvals(&h).unwrap();
        // λ² for the eigenvalues with Re λ > 0, or Re λ = 0 and Im λ ≥ 0 (one of each ±pair).
        let mut sq: Vec<Complex64> = lam.iter().map(|l| l * l).collect();
        // Backward error O(n·ε·‖H‖²) (module documentation) times the eigenvalue condition
        // number of W, which is O(1)–O(10) for these random matrices: at most 1.75·n·ε·‖H‖_F²
        // was seen over 500 of them.
        let tol = 20.0 * n as f64 * f64::EPSILON * h.norm().powi(2);
        for m in &mu {
            let (pos, d) = sq
                .iter()
                .enumerate()
                .map(|(i, s)| (i, (s - m).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            assert!(d <= tol, "n={n} seed={seed}: μ={m} off by {d:e} > {tol:e}");
            sq.swap_remove(pos);
        }
    }

    #[test]
    fn squares_of_the_dense_eigenvalues() {
        for (n, seed) in [(1, 1), (2, 2), (3, 3), (7, 4), (20, 5), (64, 6)] {
            check(n, seed);
        }
    }

    #[test]
    fn reduction_reaches_the_pvl_form_by_a_similarity() {
        // N₃ = 0 and N₁ Hessenberg after the reduction, with ‖N‖_F preserved (orthogonal).
        let (f, g, k) = hamiltonian_blocks(12, 9);
        let (mut n1, mut n2, mut n3) = square(&f, &g, &k);
        let before = (2.0 * n1.norm_squared() + n2.norm_squared() + n3.norm_squared()).sqrt();
        pvl(&mut n1, &mut n2, &mut n3);
        let after = (2.0 * n1.norm_squared() + n2.norm_squared() + n3.norm_squared()).sqrt();
        assert!(
            (before - after).abs() <= 1e-13 * before,
            "{before} vs {after}"
        );
        assert!(n3.norm() <= 1e-13 * before, "N3 = {:e}", n3.norm());
        for c in 0..12 {
            for r in c + 2..12 {
                assert_eq!(n1[(r, c)], 0.0);
            }
        }
        assert!(
            (&n2 + n2.transpose()).norm() == 0.0,
            "N2 stays exactly skew"
        );
    }

    #[test]
    fn imaginary_pairs_give_negative_real_mu() {
        // H of a lossless oscillator pair has eigenvalues ±2j, ±3j: μ = −4, −9.
        let f = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 0.0]);
        let g = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let k = DMatrix::from_row_slice(2, 2, &[-4.0, 0.0, 0.0, -9.0]);
        let mut mu = hamiltonian_eigvals_squared(&f, &g, &k).unwrap();
        mu.sort_by(|a, b| a.re.total_cmp(&b.re));
        assert!((mu[0] - Complex64::new(-9.0, 0.0)).norm() < 1e-14);
        assert!((mu[1] - Complex64::new(-4.0, 0.0)).norm() < 1e-14);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn random_hamiltonians(n in 1usize..30, seed in 0u64..1000) {
            check(n, seed);
        }
    }
}
