//! CAREX / DAREX benchmark examples with closed-form solutions
//! (`shared/benchmarks/slicot-benchlib/README.md`; Benner, Laub & Mehrmann, SLICOT WN
//! 1995-22/23), at their default parameters, plus the hard ones that must give a clear error.
//!
//! Tolerances: the relative forward error of a backward-stable solver is bounded by about
//! `n·ε·κ`, with the Riccati condition number estimated as (Byers 1985; Kenney & Hewer 1990)
//! `κ ≈ ‖Ω⁻¹‖ · (‖Q‖ + 2‖A‖‖X‖ + ‖G‖‖X‖²) / ‖X‖` for the CARE and
//! `κ ≈ ‖Ω⁻¹‖ · (‖Q‖ + ‖A‖²‖X‖ + ‖A‖²‖G‖‖X‖²) / ‖X‖` for the DARE, where `Ω` is the closed-loop
//! Lyapunov (Stein) operator; for a stable closed loop `‖Ω⁻¹‖₂ = ‖Ω⁻¹(I)‖₂` (its inverse is a
//! positive map), so one Lyapunov solve gives it exactly. The test allows `100·n·ε·κ`.
#![allow(clippy::unwrap_used)] // Test and bench code: a panic is a failure report.

use nalgebra::{DMatrix, dmatrix};
use robctl_lti::{CareOptions, CareSolution, Error, care, dare, dlyap, lyap};

const EPS: f64 = f64::EPSILON;

fn norm2(m: &DMatrix<f64>) -> f64 {
    m.clone().singular_values().max()
}

fn kappa_care(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    sol: &CareSolution,
    b: &DMatrix<f64>,
) -> f64 {
    let n = a.nrows();
    let acl = a - b * &sol.k;
    let omega_inv = norm2(&lyap(&acl.transpose(), &DMatrix::identity(n, n)).unwrap().x);
    let x = norm2(&sol.x);
    omega_inv * (norm2(q) + 2.0 * norm2(a) * x + norm2(g) * x * x) / x
}

fn kappa_dare(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    sol: &CareSolution,
    b: &DMatrix<f64>,
) -> f64 {
    let n = a.nrows();
    let acl = a - b * &sol.k;
    let omega_inv = norm2(&dlyap(&acl.transpose(), &DMatrix::identity(n, n)).unwrap().x);
    let x = norm2(&sol.x);
    let na = norm2(a);
    omega_inv * (norm2(q) + na * na * x + na * na * norm2(g) * x * x) / x
}

fn check_care(
    name: &str,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    x_exact: DMatrix<f64>,
) {
    let sol =
        care(&a, &b, &q, &r, &CareOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let g = &b * r.clone().try_inverse().unwrap() * b.transpose();
    let kappa = kappa_care(&a, &g, &q, &sol, &b);
    let err = (&sol.x - &x_exact).norm() / x_exact.norm();
    let tol = tolerance(a.nrows(), kappa);
    eprintln!(
        "{name}: rel err {err:.1e}, κ ≈ {kappa:.1e}, tol {tol:.1e}, residual {:.1e} (Schur {:.1e}, {} Newton)",
        sol.residual, sol.residual_schur, sol.newton_steps
    );
    assert!(
        err <= tol,
        "{name}: rel err {err:.1e} > {tol:.1e} (κ ≈ {kappa:.1e})"
    );
}

fn check_dare(
    name: &str,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    x_exact: DMatrix<f64>,
) {
    let sol =
        dare(&a, &b, &q, &r, &CareOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
    let g = &b * r.clone().try_inverse().unwrap() * b.transpose();
    let kappa = kappa_dare(&a, &g, &q, &sol, &b);
    let err = (&sol.x - &x_exact).norm() / x_exact.norm();
    let tol = tolerance(a.nrows(), kappa);
    eprintln!(
        "{name}: rel err {err:.1e}, κ ≈ {kappa:.1e}, tol {tol:.1e}, residual {:.1e} (Schur {:.1e}, {} Newton)",
        sol.residual, sol.residual_schur, sol.newton_steps
    );
    assert!(
        err <= tol,
        "{name}: rel err {err:.1e} > {tol:.1e} (κ ≈ {kappa:.1e})"
    );
}

/// `100·n·ε·κ`, capped at 1e-6: beyond that the estimate of κ (with its ‖A‖² factors for
/// the DARE) is far above the true condition for badly scaled data, and a test that allows
/// more would not test anything.
fn tolerance(n: usize, kappa: f64) -> f64 {
    (100.0 * n as f64 * EPS * kappa.max(1.0)).min(1e-6)
}

/// V = I − (2/3)·11ᵀ (symmetric, V² = I), used by CAREX 2.6 and DAREX 2.4.
fn v3() -> DMatrix<f64> {
    DMatrix::identity(3, 3) - DMatrix::from_element(3, 3, 2.0 / 3.0)
}

#[test]
fn carex_1_1_laub_ex1() {
    check_care(
        "CAREX 1.1",
        dmatrix![0.0, 1.0; 0.0, 0.0],
        dmatrix![0.0; 1.0],
        dmatrix![1.0, 0.0; 0.0, 2.0],
        dmatrix![1.0],
        dmatrix![2.0, 1.0; 1.0, 2.0],
    );
}

#[test]
fn carex_1_2_uncontrollable_unobservable_modes() {
    let q = dmatrix![9.0, 6.0; 6.0, 4.0];
    let x = &q * (1.0 + 2f64.sqrt());
    check_care(
        "CAREX 1.2",
        dmatrix![4.0, 3.0; -4.5, -3.5],
        dmatrix![1.0; -1.0],
        q,
        dmatrix![1.0],
        x,
    );
}

#[test]
fn carex_2_1_nearly_unstabilizable() {
    let e: f64 = 1e-6;
    let s = (1.0 + e * e).sqrt();
    let x11 = (1.0 + s) / (e * e);
    let x12 = 1.0 / (2.0 + s);
    let x22 = (1.0 - e * e * x12 * x12) / 4.0;
    let c = dmatrix![1.0, 1.0];
    check_care(
        "CAREX 2.1",
        dmatrix![1.0, 0.0; 0.0, -2.0],
        dmatrix![e; 0.0],
        c.transpose() * &c,
        dmatrix![1.0],
        dmatrix![x11, x12; x12, x22],
    );
}

#[test]
fn carex_2_3_ill_conditioned() {
    let e: f64 = 1e6;
    let s = (1.0 + 2.0 * e).sqrt();
    check_care(
        "CAREX 2.3",
        dmatrix![0.0, e; 0.0, 0.0],
        dmatrix![0.0; 1.0],
        DMatrix::identity(2, 2),
        dmatrix![1.0],
        dmatrix![s / e, 1.0; 1.0, s],
    );
}

#[test]
fn carex_2_4_ill_conditioned_hamiltonian() {
    let e: f64 = 1e-7;
    let x11 = (2.0 * (1.0 + e) + 2f64.sqrt() * (((1.0 + e) * (1.0 + e) + 1.0).sqrt() + e)) / 2.0;
    let x12 = x11 / (x11 - (1.0 + e));
    check_care(
        "CAREX 2.4",
        dmatrix![1.0 + e, 1.0; 1.0, 1.0 + e],
        DMatrix::identity(2, 2),
        DMatrix::identity(2, 2) * (e * e),
        DMatrix::identity(2, 2),
        dmatrix![x11, x12; x12, x11],
    );
}

#[test]
fn carex_2_5_hamiltonian_eigenvalues_on_the_axis() {
    let ex = |e: f64| {
        (
            dmatrix![3.0 - e, 1.0; 4.0, 2.0 - e],
            dmatrix![1.0; 1.0],
            dmatrix![4.0 * e - 11.0, 2.0 * e - 5.0; 2.0 * e - 5.0, 2.0 * e - 2.0],
        )
    };
    // Default ε = 0: eigenvalues ±i on the imaginary axis, no stabilizing solution.
    let (a, b, q) = ex(0.0);
    match care(&a, &b, &q, &dmatrix![1.0], &CareOptions::default()) {
        Err(e @ Error::OnBoundary { .. }) => {
            assert!(e.to_string().contains("imaginary axis"), "{e}")
        }
        other => panic!("CAREX 2.5 (ε = 0) must fail clearly: {other:?}"),
    }
    // For ε > 0, X = [2 1; 1 1] is stabilizing (closed-loop poles −ε ± i); indefinite Q.
    let (a, b, q) = ex(1e-2);
    check_care(
        "CAREX 2.5 (ε = 1e-2)",
        a,
        b,
        q,
        dmatrix![1.0],
        dmatrix![2.0, 1.0; 1.0, 1.0],
    );
}

#[test]
fn carex_2_6_badly_scaled() {
    let e: f64 = 1e6;
    let v = v3();
    let a = &v * DMatrix::from_diagonal(&nalgebra::dvector![e, 2.0 * e, 3.0 * e]) * &v;
    let q = &v * DMatrix::from_diagonal(&nalgebra::dvector![1.0 / e, 1.0, e]) * &v;
    let d = nalgebra::dvector![
        e * e + (e.powi(4) + 1.0).sqrt(),
        2.0 * e * e + (4.0 * e.powi(4) + e).sqrt(),
        3.0 * e * e + e * (9.0 * e * e + 1.0).sqrt()
    ];
    let x = &v * DMatrix::from_diagonal(&d) * &v;
    check_care(
        "CAREX 2.6",
        a,
        DMatrix::identity(3, 3),
        q,
        DMatrix::identity(3, 3) * e,
        x,
    );
}

#[test]
fn carex_3_2_circulant() {
    let n = 64;
    let a = DMatrix::from_fn(n, n, |i, j| {
        let d = (i + n - j) % n;
        if d == 0 {
            -2.0
        } else if d == 1 || d == n - 1 {
            1.0
        } else {
            0.0
        }
    });
    let pi = std::f64::consts::PI;
    let lam: Vec<f64> = (0..n)
        .map(|k| {
            let dk = (2.0 * pi * k as f64 / n as f64).cos();
            -2.0 + 2.0 * dk + (5.0 + 4.0 * dk * (dk - 2.0)).sqrt()
        })
        .collect();
    let col: Vec<f64> = (0..n)
        .map(|j| {
            (0..n)
                .map(|k| lam[k] * (2.0 * pi * (k * j) as f64 / n as f64).cos())
                .sum::<f64>()
                / n as f64
        })
        .collect();
    let x = DMatrix::from_fn(n, n, |i, j| col[(i + n - j) % n]);
    check_care(
        "CAREX 3.2",
        a,
        DMatrix::identity(n, n),
        DMatrix::identity(n, n),
        DMatrix::identity(n, n),
        x,
    );
}

#[test]
fn darex_1_1_singular_r_is_a_clear_error() {
    let r = dmatrix![0.0];
    let c = dmatrix![0.0, 1.0];
    match dare(
        &dmatrix![2.0, -1.0; 1.0, 0.0],
        &dmatrix![1.0; 0.0],
        &(c.transpose() * &c),
        &r,
        &CareOptions::default(),
    ) {
        Err(Error::Singular { what, .. }) => assert!(what.contains('R'), "{what}"),
        other => panic!("DAREX 1.1 (R = 0): {other:?}"),
    }
}

#[test]
fn darex_1_3_jonckheere() {
    let s5 = 5f64.sqrt();
    check_dare(
        "DAREX 1.3",
        dmatrix![0.0, 1.0; 0.0, 0.0],
        dmatrix![0.0; 1.0],
        dmatrix![1.0, 2.0; 2.0, 4.0],
        dmatrix![1.0],
        dmatrix![1.0, 2.0; 2.0, 2.0 + s5],
    );
}

#[test]
fn darex_2_1_laub_ex2() {
    let e: f64 = 1e6;
    let q = dmatrix![9.0, 6.0; 6.0, 4.0];
    let t = (1.0 + (1.0 + 4.0 * e).sqrt()) / 2.0;
    check_dare(
        "DAREX 2.1",
        dmatrix![4.0, 3.0; -4.5, -3.5],
        dmatrix![1.0; -1.0],
        q.clone(),
        dmatrix![e],
        q * t,
    );
}

#[test]
fn darex_2_3_badly_scaled() {
    let e: f64 = 1e6;
    check_dare(
        "DAREX 2.3",
        dmatrix![0.0, e; 0.0, 0.0],
        dmatrix![0.0; 1.0],
        DMatrix::identity(2, 2),
        dmatrix![1.0],
        dmatrix![1.0, 0.0; 0.0, 1.0 + e * e],
    );
}

#[test]
fn darex_2_4_increasingly_bad_scaling() {
    let e: f64 = 1e6;
    let v = v3();
    let a = &v * DMatrix::from_diagonal(&nalgebra::dvector![0.0, 1.0, 3.0]) * &v;
    let d = nalgebra::dvector![
        e,
        e * (1.0 + 5f64.sqrt()) / 2.0,
        e * (9.0 + 85f64.sqrt()) / 2.0
    ];
    let x = &v * DMatrix::from_diagonal(&d) * &v;
    check_dare(
        "DAREX 2.4",
        a,
        DMatrix::identity(3, 3),
        DMatrix::identity(3, 3) * e,
        DMatrix::identity(3, 3) * e,
        x,
    );
}

#[test]
fn darex_2_5_paper_machine() {
    let tau: f64 = 1e8;
    let (dd, kk, r) = (1.0, 1.0, 0.25);
    let t = dd / tau;
    let (alpha, beta) = (1.0 - t, kk * t);
    let mut a = DMatrix::zeros(4, 4);
    a[(0, 0)] = alpha;
    for i in 1..4 {
        a[(i, i - 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(4, 1);
    b[(0, 0)] = beta;
    let mut q = DMatrix::zeros(4, 4);
    q[(3, 3)] = 1.0;
    let s = r * (alpha + 1.0) * (alpha - 1.0) + beta * beta;
    let x11 = (s + (s * s + 4.0 * beta * beta * r).sqrt()) / (2.0 * beta * beta);
    let x = DMatrix::from_diagonal(&nalgebra::dvector![x11, 1.0, 1.0, 1.0]);
    check_dare("DAREX 2.5", a, b, q, dmatrix![r], x);
}

#[test]
fn darex_4_1_shift() {
    let n = 20;
    let a = DMatrix::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let x = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(n, |i, _| (i + 1) as f64));
    check_dare("DAREX 4.1", a, b, DMatrix::identity(n, n), dmatrix![1.0], x);
}
