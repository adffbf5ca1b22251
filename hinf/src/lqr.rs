//! Linear-quadratic regulator and Kalman (LQE) gains via the CARE of `robctl-lti`.
//!
//! # References
//! - R. E. Kalman, "Contributions to the theory of optimal control", Bol. Soc. Mat. Mexicana 5
//!   (1960) 102–119; R. E. Kalman, R. S. Bucy, J. Basic Eng. 83 (1961) 95–108.
//! - A. J. Laub, IEEE TAC 24 (1979) 913–921 (the Schur-method CARE used underneath).
//!
//! LQR: minimize `∫ xᵀQx + uᵀRu + 2xᵀNu` subject to `ẋ = Ax + Bu`: `u = −Kx`,
//! `K = R⁻¹(BᵀX + Nᵀ)`, `AᵀX + XA − (XB + N)R⁻¹(XB + N)ᵀ + Q = 0` (MATLAB `lqr(A,B,Q,R,N)`).
//! LQE: `ẋ = Ax + Bu + Gw`, `y = Cx + v`, `E[wwᵀ] = Qn`, `E[vvᵀ] = Rn`, `E[wvᵀ] = Nn`:
//! `L = (PCᵀ + GNn)Rn⁻¹` with `P` the stabilizing solution of the dual CARE (MATLAB `lqe`).

use crate::error::{Error, Result};
use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::{CareOptions, care};

/// A state-feedback (LQR) or estimator (LQE) gain with its evidence.
#[derive(Clone, Debug)]
pub struct QuadraticGain {
    /// The gain: `K` (`u = −Kx`, m×n) for [`lqr`], `L` (n×p) for [`lqe`].
    pub gain: DMatrix<f64>,
    /// The Riccati solution (`X` for [`lqr`], the error covariance `P` for [`lqe`]).
    pub x: DMatrix<f64>,
    /// Eigenvalues of `A − BK` (resp. `A − LC`), all in the open left half-plane.
    pub closed_loop_poles: Vec<Complex64>,
    /// Relative CARE residual reported by `robctl_lti::care`.
    pub residual: f64,
}

pub(crate) fn check_pd(r: &DMatrix<f64>, what: &str) -> Result<()> {
    let ok = r.is_square() && (r + r.transpose()).scale(0.5).cholesky().is_some();
    if ok {
        Ok(())
    } else {
        Err(Error::Argument {
            what: what.into(),
            why: format!(
                "must be symmetric positive definite ({}×{} given)",
                r.nrows(),
                r.ncols()
            ),
        })
    }
}

/// LQR gain `K` (`u = −Kx`) for `ẋ = Ax + Bu`, cost `∫ xᵀQx + uᵀRu + 2xᵀNu`.
///
/// # Errors
/// [`Error::Argument`] when `R` is not positive definite; [`Error::Lti`] from `care` (sizes,
/// no stabilizing solution, e.g. `(A, B)` not stabilizable).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // Double integrator, Q = I, R = 1: K = [1, √3].
/// let g = robctl_hinf::lqr(&dmatrix![0.0, 1.0; 0.0, 0.0], &dmatrix![0.0; 1.0],
///                          &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], None)?;
/// assert!((g.gain - dmatrix![1.0, 3f64.sqrt()]).norm() < 1e-12);
/// assert!(g.closed_loop_poles.iter().all(|p| p.re < 0.0));
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<QuadraticGain> {
    state_feedback(care, a, b, q, r, n, "R (lqr)")
}

/// The Riccati solver both [`lqr`] and [`crate::dlqr`] call (`care` or `dare`).
pub(crate) type Riccati = fn(
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    &CareOptions,
) -> robctl_lti::Result<robctl_lti::CareSolution>;

/// `R` checked positive definite, then the regulator gain of `riccati` with cross term `n`.
pub(crate) fn state_feedback(
    riccati: Riccati,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
    what: &str,
) -> Result<QuadraticGain> {
    check_pd(r, what)?;
    let sol = riccati(
        a,
        b,
        q,
        r,
        &CareOptions {
            s: n.cloned(),
            ..CareOptions::default()
        },
    )?;
    Ok(QuadraticGain {
        gain: sol.k,
        x: sol.x,
        closed_loop_poles: sol.closed_loop_poles,
        residual: sol.residual,
    })
}

/// `G` (n×k) and `Qn` (k×k) fit `A` (n×n): the noise model of [`lqe`] and [`crate::dlqe`].
pub(crate) fn check_noise(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    what: &str,
) -> Result<()> {
    if g.nrows() != a.nrows() || g.ncols() != qn.nrows() || !qn.is_square() {
        return Err(Error::Dimension {
            what: format!("G and Qn ({what})"),
            expected: format!("G {}×k and Qn k×k", a.nrows()),
            found: format!(
                "G {}×{}, Qn {}×{}",
                g.nrows(),
                g.ncols(),
                qn.nrows(),
                qn.ncols()
            ),
        });
    }
    Ok(())
}

/// Kalman estimator gain `L` for `ẋ = Ax + Bu + Gw`, `y = Cx + v` with noise intensities
/// `Qn = E[wwᵀ]`, `Rn = E[vvᵀ]`, `Nn = E[wvᵀ]`; the estimator is `x̂' = Ax̂ + Bu + L(y − Cx̂)`.
///
/// # Errors
/// [`Error::Argument`] when `Rn` is not positive definite; [`Error::Lti`] from `care` (sizes,
/// no stabilizing solution, e.g. `(C, A)` not detectable).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // ẋ = w, y = x + v, Qn = Rn = 1: P = 1, L = 1.
/// let e = robctl_hinf::lqe(&dmatrix![0.0], &dmatrix![1.0], &dmatrix![1.0], &dmatrix![1.0],
///                          &dmatrix![1.0], None)?;
/// assert!((e.gain[(0, 0)] - 1.0).abs() < 1e-12 && (e.x[(0, 0)] - 1.0).abs() < 1e-12);
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
#[doc(alias = "kalman")]
pub fn lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<QuadraticGain> {
    check_pd(rn, "Rn (lqe)")?;
    check_noise(a, g, qn, "lqe")?;
    let s = nn.map(|nn| g * nn);
    let sol = care(
        &a.transpose(),
        &c.transpose(),
        &(g * qn * g.transpose()),
        rn,
        &CareOptions {
            s,
            ..CareOptions::default()
        },
    )?;
    Ok(QuadraticGain {
        gain: sol.k.transpose(),
        x: sol.x,
        closed_loop_poles: sol.closed_loop_poles,
        residual: sol.residual,
    })
}
