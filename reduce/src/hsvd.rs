//! Hankel singular values of a continuous- or discrete-time model (of its stable part when
//! it has unstable poles). Discrete time uses the discrete Gramians (Hammarling's discrete
//! variant); the same square-root formula then applies unchanged.
//!
//! # References
//! - M. S. Tombs, I. Postlethwaite, "Truncated balanced realization of a stable non-minimal
//!   state-space system", Int. J. Control 46 (1987) 1319–1330 (σᵢ from the Cholesky
//!   factors, without forming the Gramians' product).
//! - S. J. Hammarling, IMA J. Numer. Anal. 2 (1982) 303–323 (the factors).
//! - SLICOT `AB13AD` / `AB09MD` (the `alpha` boundary and the stable part of an unstable
//!   system).

use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::{RealSchur, SchurGramFactors, StateSpace, gram_chol_schur};

use crate::decompose::{check_alpha, default_alpha, is_stable_strict, stabsep};
use crate::error::{Error, Result};

/// Hankel singular values and what was split off to compute them.
#[derive(Clone, Debug, PartialEq)]
pub struct Hsvd {
    /// The Hankel singular values of the stable part `Gs`, descending (`nx(Gs)` values).
    pub hsv: Vec<f64>,
    /// Number of poles not in the stable region (`Re λ ≥ alpha`, or `|λ| ≥ alpha` in
    /// discrete time, or near it): the order of the unstable part `Gu`, which has no Hankel
    /// singular values.
    pub n_unstable: usize,
    /// Poles within `BOUNDARY_TOL·max(1,|λ|)` of the boundary `Re λ = alpha` (`|λ| = alpha`
    /// in discrete time), counted in `n_unstable`: an axis pole cannot be told from a
    /// slightly stable one, so it is kept out of the stable part and reported here.
    pub near_boundary: Vec<Complex64>,
    /// The stability boundary used.
    pub alpha: f64,
}

/// The square-root factors of a stable model: `P = SSᵀ`, `Q = LLᵀ` with `S = R_cᵀ`,
/// `L = R_oᵀ`, and the SVD `Lᵀ S = R_o R_cᵀ = U Σ Vᵀ` (σ descending).
pub(crate) struct SqrtFactors {
    pub s: DMatrix<f64>,
    pub l: DMatrix<f64>,
    pub u: DMatrix<f64>,
    pub sigma: Vec<f64>,
    pub v: DMatrix<f64>,
}

impl SqrtFactors {
    /// Hammarling factors and one SVD (Tombs & Postlethwaite 1987, eq. (9)–(10)), given (or
    /// computing) one real Schur form `A = Q T Qᵀ`.
    ///
    /// Both Gramians are solved on `T` (as SLICOT `AB13AD` / `AB09AX` do with one `dgees`)
    /// by [`gram_chol_schur`]: `QᵀPQ = UUᵀ`, `QᵀQ_oQ = LLᵀ`, so `S = QU`, `L = QL` and
    /// `LᵀS = LᵀU` in Schur coordinates.
    pub fn with_schur(
        gs: &StateSpace,
        schur: Option<(DMatrix<f64>, DMatrix<f64>)>,
    ) -> Result<Self> {
        let n = gs.nx();
        if n == 0 {
            return Ok(SqrtFactors {
                s: DMatrix::zeros(0, 0),
                l: DMatrix::zeros(0, 0),
                u: DMatrix::zeros(0, 0),
                sigma: Vec::new(),
                v: DMatrix::zeros(0, 0),
            });
        }
        let (sch, g, prod) = gram_product(gs, schur)?;
        // faer's SVD through the lti facade: nalgebra's implicit-shift SVD was seen to stop
        // on a non-negligible off-diagonal entry (a 7-state discrete model: σ₂ off by 8e-3
        // with ε as threshold, reconstruction error 8e-12·‖·‖ with 5ε). The factorization is
        // checked a posteriori.
        let (u, sv, v0) = robctl_lti::linalg::svd(&prod)?;
        // ‖LᵀS − UΣVᵀ‖_F ≤ c·n·ε·‖LᵀS‖_F for a backward-stable SVD; c = 100 leaves room for
        // the constant of the bidiagonalization.
        let mut us = u.clone();
        for (k, sk) in sv.iter().enumerate() {
            us.column_mut(k).scale_mut(*sk);
        }
        let recon = (&us * v0.transpose() - &prod).norm();
        let scale = prod.norm();
        if recon > 100.0 * n as f64 * f64::EPSILON * scale {
            return Err(Error::Numerical {
                what: "SVD of R_o·R_cᵀ (hsvd)".into(),
                why: format!(
                    "the factorization does not reproduce its matrix: ‖LᵀS − UΣVᵀ‖/‖LᵀS‖ = \
                     {:.3e}",
                    recon / scale
                ),
            });
        }
        let vt = v0.transpose();
        // Sort descending explicitly (the order of the SVD's output is not part of its
        // contract).
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&i, &j| sv[j].total_cmp(&sv[i]));
        let sigma: Vec<f64> = idx.iter().map(|&i| sv[i]).collect();
        let u = DMatrix::from_fn(n, n, |r, k| u[(r, idx[k])]);
        let v = DMatrix::from_fn(n, n, |r, k| vt[(idx[k], r)]);
        Ok(SqrtFactors {
            s: &sch.q * &g.u,
            l: &sch.q * &g.l,
            u,
            sigma,
            v,
        })
    }

    /// Number of σᵢ above `n·ε·σ₁` (the numerically minimal order).
    pub fn minimal_order(&self) -> usize {
        let n = self.sigma.len();
        let Some(&s1) = self.sigma.first() else {
            return 0;
        };
        let tol = n as f64 * f64::EPSILON * s1;
        self.sigma.iter().take_while(|&&s| s > tol).count()
    }
}

/// Hankel singular values with the default stability boundary ([`hsvd_with`]): the imaginary
/// axis (`alpha = 0`) in continuous time, the unit circle (`alpha = 1`) in discrete time.
///
/// # Errors
/// As [`hsvd_with`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // G(s) = 1/(s + 1): P = Q = 1/2, so σ₁ = 1/2.
/// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0],
///                                     dmatrix![0.0])?;
/// let h = robctl_reduce::hsvd(&g)?;
/// assert!((h.hsv[0] - 0.5).abs() < 1e-15 && h.n_unstable == 0);
/// # Ok::<(), robctl_reduce::Error>(())
/// ```
///
/// # References
/// Tombs & Postlethwaite (1987); SLICOT `AB13AD`.
#[doc(alias = "AB13AD")]
#[doc(alias = "hankel_singular_values")]
pub fn hsvd(sys: &StateSpace) -> Result<Hsvd> {
    hsvd_with(sys, default_alpha(sys))
}

/// Hankel singular values of the `alpha`-stable part of `sys` (SLICOT `AB13AD` with
/// `ALPHA`; MATLAB `hsvd`), with the number of poles left out.
///
/// `σᵢ = sqrt(λᵢ(PQ))` are computed as the singular values of `R_o R_cᵀ` where `P = R_cᵀR_c`,
/// `Q = R_oᵀR_o` are Hammarling's Cholesky factors, never forming `PQ` (Tombs &
/// Postlethwaite 1987), so small σᵢ keep their relative accuracy. When `A` has poles with
/// `Re λ ≥ alpha` (or within `BOUNDARY_TOL` of it), the model is first split by
/// [`stabsep`] and the values are those of the stable part.
///
/// Discrete time: the boundary is the circle `|λ| = alpha` (`0 < alpha ≤ 1`) and the
/// Gramians are the discrete ones, `APAᵀ − P + BBᵀ = 0`, `AᵀQA − Q + CᵀC = 0` (Hammarling's
/// discrete variant).
///
/// # Errors
/// [`Error::Argument`] for `alpha` outside its range (finite `≤ 0` in continuous time,
/// `(0, 1]` in discrete time);
/// [`Error::Lti`] / [`Error::Numerical`] from the decomposition or the factors.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // 1/(s + 1) + 1/(s − 1): one stable pole (σ = 1/2) and one unstable pole.
/// let g = robctl_lti::StateSpace::new(dmatrix![-1.0, 0.0; 0.0, 1.0], dmatrix![1.0; 1.0],
///                                     dmatrix![1.0, 1.0], dmatrix![0.0])?;
/// let h = robctl_reduce::hsvd_with(&g, 0.0)?;
/// assert_eq!(h.n_unstable, 1);
/// assert!((h.hsv[0] - 0.5).abs() < 1e-14);
/// # Ok::<(), robctl_reduce::Error>(())
/// ```
///
/// # References
/// Tombs & Postlethwaite (1987); SLICOT `AB09MD` (`ALPHA`).
pub fn hsvd_with(sys: &StateSpace, alpha: f64) -> Result<Hsvd> {
    check_alpha(alpha, sys.time(), "alpha (hsvd)")?;
    let mut split = stable_part(sys, alpha)?;
    let n_unstable = split.n_unstable();
    let hsv = hankel_values(&split.gs, split.schur.take())?;
    Ok(Hsvd {
        hsv,
        n_unstable,
        near_boundary: split.near,
        alpha,
    })
}

/// The real Schur form of `Gs`'s `A` (given or computed), the Gramians' Cholesky factors on
/// it, and `LᵀU`: `P = (QU)(QU)ᵀ`, `Q_o = (QL)(QL)ᵀ`, so `LᵀS = (QL)ᵀ(QU) = LᵀU` (Q cancels).
fn gram_product(
    gs: &StateSpace,
    schur: Option<(DMatrix<f64>, DMatrix<f64>)>,
) -> Result<(RealSchur, SchurGramFactors, DMatrix<f64>)> {
    let sch = match schur {
        Some((q, t)) => RealSchur { q, t },
        None => RealSchur::new(gs.a())?,
    };
    let g = gram_chol_schur(&sch, gs)?;
    let prod = g.l.transpose() * &g.u;
    Ok((sch, g, prod))
}

/// The Hankel singular values alone: the Gramian factors of [`SqrtFactors::with_schur`] and
/// the singular values of `LᵀU` without the vectors (as AB13AD, which needs no balancing
/// transformation). Checked a posteriori by the trace identity `Σσᵢ² = ‖LᵀU‖²_F`: a
/// backward-stable SVD gives the exact values of `LᵀU + E` with `‖E‖ ≤ c·n·ε·‖LᵀU‖`, so the two
/// sides agree to `2c·n·ε·‖LᵀU‖²_F` (c = 100 as for the full SVD's reconstruction check).
fn hankel_values(gs: &StateSpace, schur: Option<(DMatrix<f64>, DMatrix<f64>)>) -> Result<Vec<f64>> {
    let n = gs.nx();
    if n == 0 {
        return Ok(Vec::new());
    }
    let (_, _, prod) = gram_product(gs, schur)?;
    let sigma = robctl_lti::linalg::singular_values(&prod)?;
    let fro2 = prod.norm_squared();
    let sum2: f64 = sigma.iter().map(|s| s * s).sum();
    if (sum2 - fro2).abs() > 200.0 * n as f64 * f64::EPSILON * fro2 {
        return Err(Error::Numerical {
            what: "singular values of R_o·R_cᵀ (hsvd)".into(),
            why: format!(
                "Σσ² = {sum2:.6e} differs from ‖LᵀS‖²_F = {fro2:.6e} by more than the SVD's \
                 backward error allows"
            ),
        });
    }
    Ok(sigma)
}

/// The split of a model for reduction: `Gs`, `Gu` (None when every pole is stable), the
/// near-boundary poles, and a real Schur form `(Q, T)` of `Gs`'s `A` for [`SqrtFactors`].
pub(crate) struct Split {
    pub gs: StateSpace,
    pub gu: Option<StateSpace>,
    pub near: Vec<Complex64>,
    pub schur: Option<(DMatrix<f64>, DMatrix<f64>)>,
}

impl Split {
    pub fn n_unstable(&self) -> usize {
        self.gu.as_ref().map_or(0, StateSpace::nx)
    }
}

/// `Gs = sys` itself when every pole is stable, else [`stabsep`]. One real Schur form of `A`
/// decides, and is handed on; after a split, `Gs`'s `A` is the leading block `T₁₁` of the
/// reordered Schur form, already quasi-triangular (`Q = I`).
pub(crate) fn stable_part(sys: &StateSpace, alpha: f64) -> Result<Split> {
    let n = sys.nx();
    if n == 0 {
        return Ok(Split {
            gs: sys.clone(),
            gu: None,
            near: Vec::new(),
            schur: None,
        });
    }
    let schur = RealSchur::new(sys.a())?;
    let time = sys.time();
    if schur
        .eigenvalues()
        .iter()
        .all(|&l| is_stable_strict(l, alpha, time))
    {
        return Ok(Split {
            gs: sys.clone(),
            gu: None,
            near: Vec::new(),
            schur: Some((schur.q, schur.t)),
        });
    }
    let dec = stabsep(sys, alpha)?;
    let ns = dec.stable.nx();
    Ok(Split {
        schur: Some((DMatrix::identity(ns, ns), dec.stable.a().clone())),
        gs: dec.stable,
        gu: Some(dec.unstable),
        near: dec.near_boundary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn double_integrator_has_no_hsv_and_reports_axis_poles() {
        let g = StateSpace::new(
            dmatrix![0.0, 1.0; 0.0, 0.0],
            dmatrix![0.0; 1.0],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap();
        let h = hsvd(&g).unwrap();
        assert!(h.hsv.is_empty());
        assert_eq!(h.n_unstable, 2);
        assert_eq!(h.near_boundary.len(), 2);
    }

    #[test]
    fn positive_alpha_is_rejected() {
        let g =
            StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        assert!(matches!(hsvd_with(&g, 0.5), Err(Error::Argument { .. })));
    }

    #[test]
    fn discrete_first_order() {
        // G(z) = 1/(z − a): P = 1/(1 − a²) = Q, so σ = 1/(1 − a²).
        let a = 0.6;
        let g = StateSpace::new_discrete(
            dmatrix![a],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            0.5,
        )
        .unwrap();
        let h = hsvd(&g).unwrap();
        assert!((h.hsv[0] - 1.0 / (1.0 - a * a)).abs() < 1e-15);
        assert_eq!((h.n_unstable, h.alpha), (0, 1.0));
        assert!(matches!(hsvd_with(&g, 0.0), Err(Error::Argument { .. })));
        // Radius 0.5: the pole 0.6 is then outside the stable disc.
        let h = hsvd_with(&g, 0.5).unwrap();
        assert!(h.hsv.is_empty() && h.n_unstable == 1);
    }
}
