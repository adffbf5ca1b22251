//! The stable invariant subspace of a 2n×2n matrix by ordered real Schur form, and the
//! Riccati solution `X = U₂ U₁⁻¹` from its basis (Laub 1979, §3).

use crate::balance::balance;
use crate::error::{Error, Result, fmt_complex};
use crate::schur::RealSchur;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// The result of [`riccati_from_subspace`].
pub(crate) struct SubspaceSolution {
    pub x: DMatrix<f64>,
    /// Pivot-ratio estimate of the reciprocal condition of `U₁`.
    pub rcond_u1: f64,
}

/// Computes `X = U₂ U₁⁻¹` from the `n`-dimensional invariant subspace of `h` (2n×2n) whose
/// eigenvalues satisfy `Re μ < 0`.
///
/// `map_back` turns an eigenvalue `μ` of `h` into the eigenvalue the user should see in an
/// error message (the Hamiltonian's own, or the symplectic pencil's `λ` for a Cayley-transformed
/// DARE); `what` names the equation.
pub(crate) fn riccati_from_subspace(
    h: &DMatrix<f64>,
    n: usize,
    do_balance: bool,
    what: &str,
    boundary: &str,
    map_back: impl Fn(Complex64) -> Complex64,
) -> Result<SubspaceSolution> {
    let (hb, d) = if do_balance {
        let b = balance(h)?;
        (b.a, b.scale)
    } else {
        (h.clone(), DVector::from_element(2 * n, 1.0))
    };
    let mut s = RealSchur::new(&hb)?;
    // Eigenvalues within a few rounding units of the axis (relative to ‖Ĥ‖) cannot be told
    // apart from it: there is no (reliable) stabilizing solution.
    let hnorm = hb.norm();
    let tol_axis = 10.0 * (2 * n) as f64 * f64::EPSILON * hnorm;
    // An eigenvalue on the axis is at least double (they come in pairs μ, −μ̄), and rounding
    // splits such a pair by O(√ε·|μ|): a relative distance below 10√ε is taken as "on it".
    let on_axis = |z: &Complex64| z.re.abs() <= tol_axis.max(10.0 * f64::EPSILON.sqrt() * z.norm());
    let ev = s.eigenvalues();
    if let Some(z) = ev
        .iter()
        .filter(|z| on_axis(z))
        .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
    {
        return Err(Error::OnBoundary {
            what: what.into(),
            boundary: boundary.into(),
            eigenvalue: map_back(*z),
            distance: z.re.abs(),
            rounding: tol_axis,
            band: 10.0 * f64::EPSILON.sqrt() * z.norm(),
        });
    }
    let k = s.reorder_by(|z| z.re < 0.0)?;
    if k != n {
        let z = ev
            .iter()
            .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
            .copied()
            .unwrap_or_default();
        return Err(Error::NoSolution {
            what: what.into(),
            which: "stabilizing".into(),
            why: format!(
                "{k} of {} eigenvalues are stable, n = {n} are needed; the one closest to the \
                 {boundary} is {}",
                2 * n,
                fmt_complex(map_back(z))
            ),
        });
    }
    // U = D·Q(:, 0..n) spans the stable subspace of the unbalanced matrix.
    let mut u = s.q.columns(0, n).into_owned();
    for i in 0..2 * n {
        u.row_mut(i).scale_mut(d[i]);
    }
    let u1 = u.rows(0, n).into_owned();
    let u2 = u.rows(n, n).into_owned();
    // X = U₂ U₁⁻¹  ⇔  U₁ᵀ Xᵀ = U₂ᵀ.
    let Some((xt, rcond_u1)) = crate::linalg::lu_solve(&u1.transpose(), &u2.transpose()) else {
        return Err(Error::NoSolution {
            what: what.into(),
            which: "stabilizing".into(),
            why: "the stable invariant subspace has a singular U₁ block (the pair is not \
                  stabilizable/detectable enough)"
                .into(),
        });
    };
    if rcond_u1 < f64::EPSILON {
        return Err(Error::NoSolution {
            what: what.into(),
            which: "stabilizing".into(),
            why: format!(
                "U₁ of the stable invariant subspace is singular to working precision (rcond ≈ {rcond_u1:.1e})"
            ),
        });
    }
    let mut x = xt.transpose();
    let nn = x.nrows();
    for j in 0..nn {
        for i in j + 1..nn {
            let v = 0.5 * (x[(i, j)] + x[(j, i)]);
            x[(i, j)] = v;
            x[(j, i)] = v;
        }
    }
    Ok(SubspaceSolution { x, rcond_u1 })
}
