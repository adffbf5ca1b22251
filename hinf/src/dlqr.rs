//! Discrete-time linear-quadratic regulator and Kalman filter gains via the DARE of
//! `robctl-lti` (MATLAB `dlqr`, `dlqe`; the discrete counterparts of [`crate::lqr`] and
//! [`crate::lqe`]).
//!
//! # References
//! - R. E. Kalman, "A new approach to linear filtering and prediction problems", J. Basic Eng.
//!   82 (1960) 35–45 (the discrete filter: measurement update and one-step predictor).
//! - T. Pappas, A. J. Laub, N. R. Sandell, IEEE TAC 25 (1980) 631–641 (the DARE underneath).
//!
//! DLQR: minimize `Σ xₖᵀQxₖ + uₖᵀRuₖ + 2xₖᵀNuₖ` subject to `xₖ₊₁ = Axₖ + Buₖ`: `u = −Kx`,
//! `K = (R + BᵀXB)⁻¹(BᵀXA + Nᵀ)`, `AᵀXA − X − (AᵀXB + N)(R + BᵀXB)⁻¹(BᵀXA + Nᵀ) + Q = 0`.
//! DLQE: `xₖ₊₁ = Axₖ + Buₖ + Gwₖ`, `yₖ = Cxₖ + vₖ`, `E[wwᵀ] = Qn`, `E[vvᵀ] = Rn`,
//! `E[wvᵀ] = Nn`; `P` (a-priori error covariance) is the stabilizing solution of the dual DARE
//! `APAᵀ − P − (APCᵀ + GNn)(Rn + CPCᵀ)⁻¹(CPAᵀ + NnᵀGᵀ) + GQnGᵀ = 0`, the innovation gain
//! `M = PCᵀ(CPCᵀ + Rn)⁻¹` (MATLAB `dlqe`'s `M`), the predictor gain
//! `L = (APCᵀ + GNn)(CPCᵀ + Rn)⁻¹` and the a-posteriori covariance `Z = P − MCP`.

use crate::error::{Error, Result};
use crate::lqr::{QuadraticGain, check_noise, check_pd, state_feedback};
use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::{CareOptions, dare};

/// LQR gain `K` (`u = −Kx`) for `xₖ₊₁ = Axₖ + Buₖ`, cost `Σ xᵀQx + uᵀRu + 2xᵀNu`
/// (MATLAB `dlqr`). `closed_loop_poles` are those of `A − BK` (inside the unit circle) and
/// `residual` is the DARE's relative residual.
///
/// # Errors
/// [`Error::Argument`] when `R` is not positive definite; [`Error::Lti`] from `dare` (sizes,
/// no stabilizing solution, e.g. `(A, B)` not stabilizable).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // xₖ₊₁ = 2xₖ + uₖ, Q = R = 1: X = 2 + √5, K = 2X/(1 + X).
/// let g = robctl_hinf::dlqr(&dmatrix![2.0], &dmatrix![1.0], &dmatrix![1.0], &dmatrix![1.0], None)?;
/// let x = 2.0 + 5f64.sqrt();
/// assert!((g.x[(0, 0)] - x).abs() < 1e-12 && (g.gain[(0, 0)] - 2.0 * x / (1.0 + x)).abs() < 1e-12);
/// assert!(g.closed_loop_poles[0].norm() < 1.0);
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<QuadraticGain> {
    state_feedback(dare, a, b, q, r, n, "R (dlqr)")
}

/// The discrete Kalman filter of [`dlqe`], with its evidence.
#[derive(Clone, Debug)]
pub struct DiscreteKalman {
    /// Innovation (measurement-update) gain `M = PCᵀ(CPCᵀ + Rn)⁻¹` (n×p):
    /// `x̂ₖ|ₖ = x̂ₖ|ₖ₋₁ + M(yₖ − Cx̂ₖ|ₖ₋₁)` (MATLAB `dlqe`'s `M`).
    pub innovation_gain: DMatrix<f64>,
    /// One-step predictor gain `L = (APCᵀ + GNn)(CPCᵀ + Rn)⁻¹` (n×p):
    /// `x̂ₖ₊₁|ₖ = Ax̂ₖ|ₖ₋₁ + Buₖ + L(yₖ − Cx̂ₖ|ₖ₋₁)`.
    pub predictor_gain: DMatrix<f64>,
    /// A-priori error covariance `P` (the DARE's stabilizing solution).
    pub p: DMatrix<f64>,
    /// A-posteriori error covariance `Z = P − MCP`.
    pub z: DMatrix<f64>,
    /// Eigenvalues of `A − LC` (inside the unit circle).
    pub closed_loop_poles: Vec<Complex64>,
    /// Relative DARE residual reported by `robctl_lti::dare`.
    pub residual: f64,
}

/// Kalman filter for `xₖ₊₁ = Axₖ + Buₖ + Gwₖ`, `yₖ = Cxₖ + vₖ` with noise covariances
/// `Qn = E[wwᵀ]`, `Rn = E[vvᵀ]`, `Nn = E[wvᵀ]` (MATLAB `dlqe`, and `kalman` with `N`).
///
/// # Errors
/// [`Error::Argument`] when `Rn` is not positive definite; [`Error::Dimension`] when `G` and
/// `Qn` do not fit `A`; [`Error::Lti`] from `dare` (sizes, no stabilizing solution, e.g.
/// `(C, A)` not detectable).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // Random walk xₖ₊₁ = xₖ + wₖ, yₖ = xₖ + vₖ, Qn = Rn = 1: P = (1 + √5)/2, M = P/(P + 1).
/// let k = robctl_hinf::dlqe(&dmatrix![1.0], &dmatrix![1.0], &dmatrix![1.0], &dmatrix![1.0],
///                           &dmatrix![1.0], None)?;
/// let p = 0.5 * (1.0 + 5f64.sqrt());
/// assert!((k.p[(0, 0)] - p).abs() < 1e-12);
/// assert!((k.innovation_gain[(0, 0)] - p / (p + 1.0)).abs() < 1e-12);
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
pub fn dlqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<DiscreteKalman> {
    check_pd(rn, "Rn (dlqe)")?;
    check_noise(a, g, qn, "dlqe")?;
    let sol = dare(
        &a.transpose(),
        &c.transpose(),
        &(g * qn * g.transpose()),
        rn,
        &CareOptions {
            s: nn.map(|nn| g * nn),
            ..CareOptions::default()
        },
    )?;
    let p = sol.x;
    let pct = &p * c.transpose();
    // M = PCᵀ W⁻¹ with W = CPCᵀ + Rn (symmetric positive definite): Mᵀ = W⁻¹CP.
    let w = c * &pct + rn;
    let w = (&w + w.transpose()) * 0.5;
    let chol = w.cholesky().ok_or_else(|| Error::Argument {
        what: "Rn (dlqe)".into(),
        why: "CPCᵀ + Rn is not positive definite for the computed P".into(),
    })?;
    let m = chol.solve(&pct.transpose()).transpose();
    let z = &p - &m * c * &p;
    Ok(DiscreteKalman {
        innovation_gain: m,
        predictor_gain: sol.k.transpose(),
        z: (&z + z.transpose()) * 0.5,
        p,
        closed_loop_poles: sol.closed_loop_poles,
        residual: sol.residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    /// Scalar DARE `b²X² + (r(1 − a²) − qb²)X − qr = 0`, its positive root.
    fn scalar_x(a: f64, b: f64, q: f64, r: f64) -> f64 {
        let h = r * (1.0 - a * a) - q * b * b;
        (-h + (h * h + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b)
    }

    #[test]
    fn scalar_dlqr_matches_the_closed_form() {
        for &(a, b, q, r) in &[
            (0.5, 1.0, 1.0, 1.0),
            (1.5, 0.3, 2.0, 0.1),
            (-3.0, 2.0, 0.5, 4.0),
        ] {
            let g = dlqr(&dmatrix![a], &dmatrix![b], &dmatrix![q], &dmatrix![r], None).unwrap();
            let x = scalar_x(a, b, q, r);
            let k = b * x * a / (r + b * b * x);
            assert!(
                (g.x[(0, 0)] - x).abs() <= 1e-12 * x,
                "X {} vs {x}",
                g.x[(0, 0)]
            );
            assert!((g.gain[(0, 0)] - k).abs() <= 1e-12 * k.abs().max(1.0));
            assert!((a - b * k).abs() < 1.0);
        }
    }

    #[test]
    fn dlqe_is_the_dual_of_dlqr_and_its_gains_agree() {
        let a = dmatrix![0.9, 0.2; -0.1, 1.1];
        let g = dmatrix![1.0; 0.5];
        let c = dmatrix![1.0, 0.0];
        let (qn, rn) = (dmatrix![2.0], dmatrix![0.5]);
        let k = dlqe(&a, &g, &c, &qn, &rn, None).unwrap();
        let d = dlqr(
            &a.transpose(),
            &c.transpose(),
            &(&g * &qn * g.transpose()),
            &rn,
            None,
        )
        .unwrap();
        assert!((&k.p - &d.x).norm() <= 1e-12 * d.x.norm());
        assert!((&k.predictor_gain - d.gain.transpose()).norm() <= 1e-12 * d.gain.norm());
        // Without cross covariance the predictor gain is A·M, and Z = P − MCP ⪯ P.
        assert!((&k.predictor_gain - &a * &k.innovation_gain).norm() <= 1e-12);
        let gap = (&k.p - &k.z).symmetric_eigenvalues();
        assert!(gap.iter().all(|&l| l >= -1e-12));
        assert!(k.closed_loop_poles.iter().all(|z| z.norm() < 1.0));
    }

    #[test]
    fn bad_arguments_are_errors() {
        let one = dmatrix![1.0];
        assert!(matches!(
            dlqr(&one, &one, &one, &dmatrix![-1.0], None),
            Err(Error::Argument { .. })
        ));
        assert!(matches!(
            dlqe(&one, &dmatrix![1.0, 1.0], &one, &one, &one, None),
            Err(Error::Dimension { .. })
        ));
        // x⁺ = 2x with no input: not stabilizable.
        assert!(matches!(
            dlqr(&dmatrix![2.0], &dmatrix![0.0], &one, &one, None),
            Err(Error::Lti(_))
        ));
    }
}
