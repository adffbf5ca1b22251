//! The eigenvalues nearest a complex shift, by shifted inverse subspace iteration.
//!
//! Orthogonal iteration on `(A − σI)⁻¹` (Golub & Van Loan, *Matrix Computations*, 4th ed. 2013,
//! §7.3.2 and §8.2.4), one complex LU factorization reused by every step, and the
//! Rayleigh–Ritz values of the converged basis. Used where the squared Hamiltonian of
//! `hinfnorm` cannot resolve a cluster of eigenvalues (`hamiltonian_sq`).

use nalgebra::DMatrix;
use num_complex::Complex64;

/// Steps before giving up: the basis gains a factor `|λ_p − σ| / |λ_{p+1} − σ|` per step,
/// far below 1e-2 for the isolated clusters this is used for.
const MAX_STEPS: usize = 30;

/// The `p` eigenvalues of the real matrix `a` nearest `shift` and the residual that verifies
/// them: with the orthonormal basis `Q` and `T = Qᴴ A Q`, the returned eigenvalues of `T` are
/// exact eigenvalues of `A − R Qᴴ`, `R = A Q − Q T`, and `ρ = ‖R‖_F` is returned. The
/// iteration stops at `ρ ≤ n·ε·‖A‖_F` (about the rounding of forming `R`), or when `ρ` stops
/// decreasing; `ρ ≤ 10⁶·n·ε·‖A‖_F` is required. (Near a nearly defective pair the solves'
/// rounding, amplified by up to `‖A‖/|λ − σ|`, keeps `ρ` above the first bound; callers scale
/// their tolerances by `√(ρ / (n·ε·‖A‖_F))`, the sensitivity of such a pair.)
///
/// `None` when `A − σI` is singular to working precision (a zero or non-finite pivot), `p` is
/// not in `1..=n`, or `ρ` is still above the required bound after [`MAX_STEPS`] steps
/// (eigenvalue `p + 1` about as near the shift as eigenvalue `p`).
pub(crate) fn eigvals_near(
    a: &DMatrix<f64>,
    shift: Complex64,
    p: usize,
) -> Option<(Vec<Complex64>, f64)> {
    let n = a.nrows();
    if p == 0 || p > n || a.ncols() != n {
        return None;
    }
    let shifted = faer::Mat::<Complex64>::from_fn(n, n, |i, j| {
        Complex64::new(a[(i, j)], 0.0)
            - if i == j {
                shift
            } else {
                Complex64::new(0.0, 0.0)
            }
    });
    let lu = shifted.partial_piv_lu();
    let u = lu.U();
    if (0..n).any(|i| u[(i, i)].norm() == 0.0 || !u[(i, i)].is_finite()) {
        return None;
    }
    let mut rng = Lcg(0x9E37_79B9_7F4A_7C15);
    let mut x = faer::Mat::<Complex64>::from_fn(n, p, |_, _| rng.next());
    orthonormalize(&mut x, &mut rng)?;
    let unit = n as f64 * f64::EPSILON * a.norm();
    let af = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    // The best Ritz values so far, with their residual.
    let mut best: Option<(faer::Mat<Complex64>, f64)> = None;
    let mut stalled = 0;
    for step in 0..MAX_STEPS {
        x = faer::linalg::solvers::Solve::solve(&lu, &x);
        orthonormalize(&mut x, &mut rng)?;
        if step == 0 {
            continue;
        }
        // A·X for a real A and complex X, as two real products.
        let xr = faer::Mat::<f64>::from_fn(n, p, |i, j| x[(i, j)].re);
        let xi = faer::Mat::<f64>::from_fn(n, p, |i, j| x[(i, j)].im);
        let (ar, ai) = (&af * &xr, &af * &xi);
        let ax =
            faer::Mat::<Complex64>::from_fn(n, p, |i, j| Complex64::new(ar[(i, j)], ai[(i, j)]));
        let t = x.adjoint() * &ax;
        let rho = (&ax - &x * &t).norm_l2();
        if !rho.is_finite() {
            return None;
        }
        match &best {
            Some((_, b)) if rho >= 0.5 * b => stalled += 1,
            _ => {
                stalled = 0;
                best = Some((t, rho));
            }
        }
        if rho <= unit || stalled >= 3 {
            break;
        }
    }
    let (t, rho) = best?;
    if rho > 1e6 * unit {
        return None;
    }
    Some((t.eigenvalues().ok()?, rho))
}

/// A fixed linear congruential sequence of complex numbers in the unit square (a
/// deterministic start and restarts).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> Complex64 {
        let mut half = || {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        Complex64::new(half(), half())
    }
}

/// Modified Gram–Schmidt, twice (Giraud, Langou & Rozložník 2005: "twice is enough"), in
/// place. A column that is dependent on the ones before it to working precision (inverse
/// iteration drives the columns toward the eigenvectors of the nearest eigenvalues, nearly
/// parallel for a nearly defective pair) is replaced by a fresh pseudo-random one, so the
/// basis keeps its dimension. `None` for non-finite columns.
fn orthonormalize(x: &mut faer::Mat<Complex64>, rng: &mut Lcg) -> Option<()> {
    let (n, p) = (x.nrows(), x.ncols());
    let norm = |x: &faer::Mat<Complex64>, j: usize| {
        (0..n).map(|i| x[(i, j)].norm_sqr()).sum::<f64>().sqrt()
    };
    for j in 0..p {
        for attempt in 0..3 {
            let before = norm(x, j);
            if !before.is_finite() {
                return None;
            }
            for _ in 0..2 {
                for k in 0..j {
                    let d: Complex64 = (0..n).map(|i| x[(i, k)].conj() * x[(i, j)]).sum();
                    for i in 0..n {
                        let v = x[(i, k)];
                        x[(i, j)] -= d * v;
                    }
                }
            }
            let after = norm(x, j);
            if after > 1e-10 * before {
                for i in 0..n {
                    x[(i, j)] /= after;
                }
                break;
            }
            if attempt == 2 {
                return None;
            }
            for i in 0..n {
                x[(i, j)] = rng.next();
            }
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A similarity of a block diagonal matrix: eigenvalues `1e-6 ± 2e-6 j`, `1e-5`, a pair
    /// `−1e-7 ± 3j`, and others of modulus ≥ 4.
    fn test_matrix() -> DMatrix<f64> {
        let n = 14;
        let mut d = DMatrix::<f64>::zeros(n, n);
        let mut pair = |i: usize, re: f64, im: f64| {
            d[(i, i)] = re;
            d[(i, i + 1)] = im;
            d[(i + 1, i)] = -im;
            d[(i + 1, i + 1)] = re;
        };
        pair(0, 1e-6, 2e-6);
        pair(3, -1e-7, 3.0);
        d[(2, 2)] = 1e-5;
        for i in 5..n {
            d[(i, i)] = -(i as f64);
            if i + 1 < n {
                d[(i, i + 1)] = 0.7;
            }
        }
        let t = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                2.0
            } else {
                ((i * 7 + j * 3) % 5) as f64 * 0.1
            }
        });
        &t * d * t.clone().try_inverse().unwrap()
    }

    fn sorted(mut ev: Vec<Complex64>) -> Vec<Complex64> {
        ev.sort_by(|x, y| x.im.total_cmp(&y.im));
        ev
    }

    #[test]
    fn finds_the_eigenvalues_nearest_zero_and_an_imaginary_shift() {
        let a = test_matrix();
        // Simple eigenvalues: the backward error ρ (at most 10⁶·n·ε‖A‖, 3e-9·‖A‖, but the
        // iteration ends near n·ε‖A‖ here) times condition numbers of order ‖T‖‖T⁻¹‖ ≈ 10.
        let tol = 1e-10 * a.norm();
        let (ev, rho) = eigvals_near(&a, Complex64::new(0.0, 0.0), 3).unwrap();
        assert!(rho <= 1e6 * 14.0 * f64::EPSILON * a.norm());
        let ev = sorted(ev);
        let want = [(1e-6, -2e-6), (1e-5, 0.0), (1e-6, 2e-6)];
        for (e, w) in ev.iter().zip(want) {
            assert!((e - Complex64::new(w.0, w.1)).norm() <= tol, "{e} vs {w:?}");
        }
        let (ev, _) = eigvals_near(&a, Complex64::new(0.0, 2.9), 1).unwrap();
        assert!(
            (ev[0] - Complex64::new(-1e-7, 3.0)).norm() <= tol,
            "{}",
            ev[0]
        );
    }

    #[test]
    fn singular_and_bad_arguments_give_none() {
        let a = DMatrix::<f64>::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(eigvals_near(&a, Complex64::new(0.0, 0.0), 1).is_none());
        let b = DMatrix::<f64>::identity(3, 3);
        assert!(eigvals_near(&b, Complex64::new(0.5, 0.0), 0).is_none());
        assert!(eigvals_near(&b, Complex64::new(0.5, 0.0), 4).is_none());
    }
}
