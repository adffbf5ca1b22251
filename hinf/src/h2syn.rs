//! H2-optimal output feedback (LQG in generalized-plant form) by two Riccati equations
//! (continuous time here; discrete time in [`discrete`]).
//!
//! # References
//! - J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
//!   standard H2 and H∞ control problems", IEEE TAC 34 (1989) 831–847, §II.
//! - K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), Theorem 14.7 (the
//!   optimal controller and `min ‖T_zw‖₂² = ‖G_c B1‖₂² + ‖F2 G_f‖₂²`).
//! - SLICOT `SB10HD` (same controller; normalization as `SB10UD`).
//!
//! After the `D12`/`D21` normalization (as for [`hinfsyn`](crate::hinfsyn)):
//! `X2 = Ric(A, B2, C1ᵀC1, I, S = C1ᵀD12)`, `F2 = −(B2ᵀX2 + D12ᵀC1)`;
//! `Y2 = Ric(Aᵀ, C2ᵀ, B1B1ᵀ, I, S = B1D21ᵀ)`, `L2 = −(Y2C2ᵀ + B1D21ᵀ)`;
//! `K = (A + B2F2 + L2C2, −L2, F2, 0)`, then the loop shift for `D22` and the unscaling.

mod discrete;

use crate::assumptions::{AssumptionOptions, check_assumptions};
use crate::error::{Error, Result};
use crate::hinfsyn::{controller, normalize};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;
use robctl_lti::{CareOptions, StateSpace, care, h2norm};

/// Result of [`h2syn`], with its evidence.
#[derive(Clone, Debug)]
pub struct H2Solution {
    /// The H2-optimal controller `u = K y`.
    pub k: StateSpace,
    /// The closed loop `F_l(P, K)` on the original plant.
    pub closed_loop: StateSpace,
    /// `‖F_l(P, K)‖₂` computed by `robctl_lti::h2norm`.
    pub norm: f64,
    /// The optimal value predicted by the theory, `√(tr(B1ᵀX2B1) + tr(F2Y2F2ᵀ))` (ZDG Thm
    /// 14.7) in continuous time, the full-information plus estimation cost of the discrete
    /// formulas in discrete time; it agrees with `norm` to `1e-6` relative (checked; in
    /// discrete time on the squares, with a floor of 1e-10 of the traces' magnitude for an
    /// optimum at or near 0).
    pub predicted_norm: f64,
    /// `X2` (control Riccati solution; a DARE's in discrete time).
    pub x2: DMatrix<f64>,
    /// `Y2` (filter Riccati solution; a DARE's in discrete time).
    pub y2: DMatrix<f64>,
}

/// H2-optimal output-feedback controller of a generalized plant: continuous time with
/// `D11 = 0` (ZDG Thm 14.7, as SLICOT `SB10HD`), or discrete time with any `D11` (two DAREs,
/// as SLICOT `SB10ED`/`SB10SD`, whose controller has `D_K ≠ 0`; see `h2syn/discrete.rs`).
///
/// # Errors
/// [`Error::Assumption`] (A1–A4, see [`check_assumptions`]); [`Error::Argument`] when
/// `D11 ≠ 0` in continuous time (the closed-loop H2 norm would be infinite);
/// [`Error::Verification`] when the
/// closed loop is unstable or its H2 norm disagrees with the predicted optimum;
/// [`Error::Lti`] from the Riccati solvers.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::{GeneralizedPlant, h2syn};
/// use robctl_lti::StateSpace;
/// let sys = StateSpace::new(dmatrix![1.0], dmatrix![0.5, 1.0], dmatrix![1.0; 0.0; 1.0],
///                           dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0])?;
/// let sol = h2syn(&GeneralizedPlant::new(sys, 1, 1)?)?;
/// assert!(sol.closed_loop.is_stable()?);
/// assert!((sol.norm - sol.predicted_norm).abs() <= 1e-6 * sol.predicted_norm);
/// // The same structure in discrete time (x⁺ = 1.2x + 0.5w + u, sample time 0.1 s).
/// let sysd = StateSpace::with_time(dmatrix![1.2], dmatrix![0.5, 1.0], dmatrix![1.0; 0.0; 1.0],
///                                  dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0],
///                                  robctl_lti::TimeBase::discrete(0.1)?)?;
/// let sold = h2syn(&GeneralizedPlant::new(sysd, 1, 1)?)?;
/// assert!(sold.k.time().is_discrete() && sold.closed_loop.is_stable()?);
/// assert!((sold.norm - sold.predicted_norm).abs() <= 1e-6 * sold.predicted_norm);
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
#[doc(alias = "SB10HD")]
#[doc(alias = "SB10ED")]
pub fn h2syn(p: &GeneralizedPlant) -> Result<H2Solution> {
    check_assumptions(p, &AssumptionOptions::default())?;
    if p.sys().time().is_discrete() {
        // The bilinear transform does not preserve the H2 norm: direct DARE formulas.
        return discrete::h2syn_discrete(p);
    }
    if p.d11().iter().any(|v| *v != 0.0) {
        return Err(Error::Argument {
            what: "plant (h2syn)".into(),
            why: "D11 must be zero: otherwise no controller gives a finite H2 norm".into(),
        });
    }
    let n = normalize::normalize(p)?;
    let (nu, ny) = (n.nu(), n.ny());
    let d12 = n.d12();
    let d21 = n.d21();
    let x = care(
        &n.a,
        &n.b2,
        &(n.c1.transpose() * &n.c1),
        &DMatrix::identity(nu, nu),
        &CareOptions {
            s: Some(n.c1.transpose() * &d12),
            ..CareOptions::default()
        },
    )?;
    let y = care(
        &n.a.transpose(),
        &n.c2.transpose(),
        &(&n.b1 * n.b1.transpose()),
        &DMatrix::identity(ny, ny),
        &CareOptions {
            s: Some(&n.b1 * d21.transpose()),
            ..CareOptions::default()
        },
    )?;
    let f2 = -&x.k;
    let l2 = -y.k.transpose();
    let ak = &n.a + &n.b2 * &f2 + &l2 * &n.c2;
    let k0 = StateSpace::new(ak, -&l2, f2.clone(), DMatrix::zeros(nu, ny))?;
    let k = controller::to_original(&n, &k0)?;
    let terms = [
        (n.b1.transpose() * &x.x * &n.b1).trace(),
        (&f2 * &y.x * f2.transpose()).trace(),
    ];
    verified(p, k, &terms, x.x, y.x)
}

/// The closed loop of `k` on `p`, checked: stable, and its H2 norm (`robctl_lti::h2norm`)
/// equal to the predicted optimum `√(Σ terms)`. The comparison is made in the squares, to
/// 2e-6 relative (the 1e-6 of the norms) plus 1e-10 of the terms' magnitude `Σ|termᵢ|`: the
/// discrete optimum is a sum with cancellation, and can be 0 (when `y` measures `w` exactly).
fn verified(
    p: &GeneralizedPlant,
    k: StateSpace,
    terms: &[f64],
    x2: DMatrix<f64>,
    y2: DMatrix<f64>,
) -> Result<H2Solution> {
    let cl = p.sys().lft(&k)?;
    if !cl.is_stable()? {
        return Err(Error::Verification {
            why: "the H2 closed loop F_l(P, K) is not stable".into(),
        });
    }
    let norm = h2norm(&cl)?;
    let pred2: f64 = terms.iter().sum();
    let mag2: f64 = terms.iter().map(|t| t.abs()).sum();
    let predicted = pred2.max(0.0).sqrt();
    if (norm * norm - pred2).abs() > 2e-6 * pred2.abs() + 1e-10 * mag2 {
        return Err(Error::Verification {
            why: format!(
                "‖F_l(P,K)‖₂ = {norm:.10e} differs from the predicted optimum {predicted:.10e}"
            ),
        });
    }
    Ok(H2Solution {
        k,
        closed_loop: cl,
        norm,
        predicted_norm: predicted,
        x2,
        y2,
    })
}
