//! Matrix exponential and logarithm of real matrices, and a checked LU solve.
//!
//! `expm`: scaling and squaring with Padé approximants of degree 3, 5, 7, 9 or 13,
//! N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26(4) (2005) 1179–1193, Algorithm 2.3 (θ_m of Table 2.3).
//!
//! `logm`: inverse scaling and squaring — repeated square roots (Denman–Beavers iteration,
//! Higham, *Functions of Matrices*, SIAM 2008, eq. (6.15)) until `‖X − I‖₁ ≤ 1/4`, then
//! `log(I + Y) = ∫₀¹ Y (I + tY)⁻¹ dt` by Gauss–Legendre quadrature, which is the
//! partial-fraction form of the diagonal Padé approximant of `log(1 + x)` (Higham 2008,
//! §11.4, eq. (11.18)); finally `log X = 2^k log X^{1/2^k}`.

use crate::error::{Error, Result};
use nalgebra::DMatrix;

/// `θ_m` of Higham (2005), Table 2.3: the largest `‖A‖₁` for which the degree-`m` Padé
/// approximant has backward error ≤ 2⁻⁵³.
const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.53939833006323e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
const THETA13: f64 = 5.371920351148152;

pub(crate) fn norm1(a: &DMatrix<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Coefficients `b_k = (2m−k)! m! / ((2m)! k! (m−k)!)` of the degree-`m` Padé numerator of
/// `e^x` (the denominator has `(−1)^k b_k`), by their ratio recurrence.
fn pade_coeffs(m: usize) -> Vec<f64> {
    let mut b = vec![1.0; m + 1];
    for k in 0..m {
        b[k + 1] = b[k] * (m - k) as f64 / ((k + 1) * (2 * m - k)) as f64;
    }
    b
}

/// Solves `A X = B` by LU with partial pivoting; `A` singular to working precision (pivot
/// ratio below `n·ε`) is an [`Error::Singular`] naming `what`.
pub(crate) fn lu_solve(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if n == 0 {
        // No states: the solution of a 0×0 system is empty (not singular).
        return Ok(DMatrix::zeros(0, b.ncols()));
    }
    let lu = a.clone().lu();
    let u = lu.u();
    let minpiv = (0..n)
        .map(|i| u[(i, i)].abs())
        .fold(f64::INFINITY, f64::min);
    let nrm = norm1(a);
    let rcond = if nrm > 0.0 { minpiv / nrm } else { 0.0 };
    if rcond.is_nan() || rcond <= n as f64 * f64::EPSILON {
        return Err(Error::Singular {
            what: what.to_string(),
            rcond: Some(rcond),
        });
    }
    lu.solve(b).ok_or_else(|| Error::Singular {
        what: what.to_string(),
        rcond: Some(rcond),
    })
}

/// `e^A` by scaling and squaring (Higham 2005, Algorithm 2.3).
pub(crate) fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let eye = DMatrix::<f64>::identity(n, n);
    let nrm = norm1(a);
    let a2 = a * a;
    // Low degrees: U = A Σ_odd b_k A^{k−1}, V = Σ_even b_k A^k (Higham 2005, eq. (2.3)).
    for &(m, theta) in &THETA {
        if nrm <= theta {
            let b = pade_coeffs(m);
            let mut u = eye.clone() * b[1];
            let mut v = eye.clone() * b[0];
            let mut pow = eye.clone();
            for k in 1..=m / 2 {
                pow = &pow * &a2;
                u += &pow * b[2 * k + 1];
                v += &pow * b[2 * k];
            }
            let u = a * u;
            return pade_quotient(&u, &v);
        }
    }
    // Degree 13 with scaling A/2^s, s = ⌈log₂(‖A‖₁/θ₁₃)⌉ (Higham 2005, eq. (2.5)–(2.6)).
    let s = if nrm > THETA13 {
        (nrm / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let sc = 2f64.powi(-s);
    let a1 = a * sc;
    let a2 = &a2 * (sc * sc);
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = pade_coeffs(13);
    let u_in = &a6 * (&a6 * b[13] + &a4 * b[11] + &a2 * b[9])
        + &a6 * b[7]
        + &a4 * b[5]
        + &a2 * b[3]
        + &eye * b[1];
    let u = &a1 * u_in;
    let v = &a6 * (&a6 * b[12] + &a4 * b[10] + &a2 * b[8])
        + &a6 * b[6]
        + &a4 * b[4]
        + &a2 * b[2]
        + &eye * b[0];
    let mut x = pade_quotient(&u, &v)?;
    for _ in 0..s {
        x = &x * &x;
    }
    Ok(x)
}

/// `r_m(A) = (V − U)⁻¹ (V + U)`.
fn pade_quotient(u: &DMatrix<f64>, v: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    lu_solve(&(v - u), &(v + u), "V − U (Padé denominator in expm)")
}

/// Gauss–Legendre nodes and weights on [0, 1] (Newton on the Legendre recurrence).
fn gauss_legendre(m: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(m);
    for i in 1..=m {
        let mut x = (std::f64::consts::PI * (i as f64 - 0.25) / (m as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=m {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = m as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push(((x + 1.0) / 2.0, w / 2.0));
    }
    out
}

/// Principal square root by the Denman–Beavers iteration `Y ← (Y + Z⁻¹)/2`,
/// `Z ← (Z + Y⁻¹)/2` with determinant scaling (Higham 2008, eqs. (6.15), (6.28)).
fn sqrtm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let mut y = a.clone();
    let mut z = DMatrix::<f64>::identity(n, n);
    for it in 0..100 {
        let yi = lu_solve(
            &y,
            &DMatrix::identity(n, n),
            "Y (square root iteration in logm)",
        )?;
        let zi = lu_solve(
            &z,
            &DMatrix::identity(n, n),
            "Z (square root iteration in logm)",
        )?;
        // Scaling only while far from convergence; it is harmless but useless later.
        let mu = if it < 6 {
            let d = (y.determinant() * z.determinant()).abs();
            if d.is_finite() && d > 0.0 {
                d.powf(-1.0 / (2.0 * n as f64))
            } else {
                1.0
            }
        } else {
            1.0
        };
        let yn = (&y * mu + &zi / mu) * 0.5;
        let zn = (&z * mu + &yi / mu) * 0.5;
        let change = norm1(&(&yn - &y));
        y = yn;
        z = zn;
        if change <= 10.0 * n as f64 * f64::EPSILON * norm1(&y) {
            return Ok(y);
        }
    }
    Err(Error::NoConvergence {
        routine: "sqrtm (Denman–Beavers iteration in logm)".into(),
        iterations: 100,
    })
}

/// Principal logarithm of a real matrix with no eigenvalue on the closed negative real axis
/// (the caller checks that).
pub(crate) fn logm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let eye = DMatrix::<f64>::identity(n, n);
    let mut x = a.clone();
    let mut k = 0;
    while norm1(&(&x - &eye)) > 0.25 {
        if k >= 60 {
            return Err(Error::NoConvergence {
                routine: "logm (inverse scaling: repeated square roots)".into(),
                iterations: k,
            });
        }
        x = sqrtm(&x)?;
        k += 1;
    }
    let y = &x - &eye;
    // ‖Y‖₁ ≤ 1/4: 16-point Gauss–Legendre is exact to rounding (the error of the [m/m] Padé
    // approximant of log(1+x) at |x| = 1/4 is far below 1e-20 for m = 16).
    let mut l = DMatrix::zeros(n, n);
    for (t, w) in gauss_legendre(16) {
        let m = &eye + &y * t;
        l += lu_solve(&m, &y, "I + tY (logm quadrature)")? * w;
    }
    Ok(l * 2f64.powi(k as i32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn expm_of_a_rotation_generator_for_every_degree() {
        // e^{[[0, θ], [−θ, 0]]} = [[cos θ, sin θ], [−sin θ, cos θ]]; θ spans every branch.
        for theta in [1e-3, 0.1, 0.6, 1.5, 3.0, 20.0, 300.0] {
            let e = expm(&dmatrix![0.0, theta; -theta, 0.0]).unwrap();
            let exact = dmatrix![theta.cos(), theta.sin(); -theta.sin(), theta.cos()];
            // Squaring amplifies rounding by about the number of squarings.
            let tol = 1e-15 * (1.0 + theta) * 10.0;
            assert!((e - exact).amax() <= tol, "θ = {theta}");
        }
    }

    #[test]
    fn expm_of_a_jordan_block_and_inverse_property() {
        // e^{[[λ, 1], [0, λ]]} = e^λ [[1, 1], [0, 1]].
        let l = -2.5;
        let e = expm(&dmatrix![l, 1.0; 0.0, l]).unwrap();
        let exact = dmatrix![1.0, 1.0; 0.0, 1.0] * l.exp();
        assert!((e - exact).amax() <= 1e-15);
        let a = DMatrix::from_fn(6, 6, |i, j| ((i * 6 + j) as f64 * 0.91).sin() * 2.0);
        let p = expm(&a).unwrap() * expm(&(-&a)).unwrap();
        assert!((p - DMatrix::identity(6, 6)).amax() <= 1e-12);
    }

    #[test]
    fn logm_inverts_expm() {
        let a = DMatrix::from_fn(5, 5, |i, j| ((i * 5 + j) as f64 * 0.53).cos() * 0.8);
        let e = expm(&a).unwrap();
        let l = logm(&e).unwrap();
        assert!(
            (l - &a).amax() <= 1e-12,
            "{}",
            (logm(&e).unwrap() - &a).amax()
        );
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let q = gauss_legendre(8);
        let s: f64 = q.iter().map(|&(t, w)| w * t.powi(15)).sum();
        assert!((s - 1.0 / 16.0).abs() < 1e-15);
    }
}
