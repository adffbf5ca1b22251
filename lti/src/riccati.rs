//! Algebraic Riccati equations, continuous (CARE) and discrete (DARE), with a cross term `S`
//! and possibly indefinite `Q` (H∞ synthesis needs it).
//!
//! CARE: `AᵀX + XA − (XB + S) R⁻¹ (XB + S)ᵀ + Q = 0`, gain `K = R⁻¹(BᵀX + Sᵀ)`, `A − BK`
//! Hurwitz.
//! DARE: `AᵀXA − X − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0`,
//! gain `K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`, `A − BK` Schur stable.
//!
//! # References
//! - A. J. Laub, "A Schur method for solving algebraic Riccati equations", IEEE Trans.
//!   Automat. Control 24 (1979) 913–921 (the Schur method on the Hamiltonian / symplectic
//!   matrix, §3–§4; as SLICOT `SB02MD`).
//! - T. Pappas, A. J. Laub, N. R. Sandell, "On the numerical solution of the discrete-time
//!   algebraic Riccati equation", IEEE TAC 25 (1980) 631–641 (the symplectic pencil
//!   `L − λM`, eq. (9)).
//! - D. L. Kleinman, "On an iterative technique for Riccati equation computations", IEEE TAC
//!   13 (1968) 114–115; G. A. Hewer, IEEE TAC 16 (1971) 382–384; P. Benner, R. Byers,
//!   "An exact line search method for solving generalized continuous-time algebraic Riccati
//!   equations", IEEE TAC 43 (1998) 101–107 (Newton refinement as a residual correction).
//! - P. Benner, A. J. Laub, V. Mehrmann, "A collection of benchmark examples for the
//!   numerical solution of algebraic Riccati equations I/II" (CAREX/DAREX), SLICOT WN 1995-22/23.
//!
//! Symbol key: `G = B R⁻¹ Bᵀ`, `Ā = A − B R⁻¹ Sᵀ`, `Q̄ = Q − S R⁻¹ Sᵀ` (the cross term folded
//! in, Laub §5); `H = [Ā −G; −Q̄ −Āᵀ]` the Hamiltonian; `L = [Ā 0; −Q̄ I]`, `M = [I G; 0 Āᵀ]`
//! the symplectic pencil; `[U₁; U₂]` a basis of the stable invariant (deflating) subspace and
//! `X = U₂ U₁⁻¹`.

mod subspace;

use crate::error::{Error, Result, check_finite, check_shape, fmt_complex};
use crate::lyapunov::{dlyap, lyap};
use nalgebra::DMatrix;
use num_complex::Complex64;
use subspace::riccati_from_subspace;

/// Options of [`care`] and [`dare`].
#[derive(Clone, Debug, PartialEq)]
pub struct CareOptions {
    /// Cross term `S` (n×m); `None` means `S = 0`.
    pub s: Option<DMatrix<f64>>,
    /// Balance the Hamiltonian (or transformed symplectic) matrix before the Schur form
    /// (LAPACK `dgebal` scaling); default `true`.
    pub balance: bool,
    /// Maximum number of Newton steps (Kleinman/Hewer, as a residual correction) applied to
    /// the Schur-method solution; a step is kept only if it lowers the relative residual.
    /// Default 2; 0 turns refinement off.
    pub newton_steps: usize,
}

impl Default for CareOptions {
    fn default() -> Self {
        Self {
            s: None,
            balance: true,
            newton_steps: 2,
        }
    }
}

/// Solution of an algebraic Riccati equation with its evidence.
#[derive(Clone, Debug, PartialEq)]
pub struct CareSolution {
    /// The symmetric stabilizing solution `X` (n×n).
    pub x: DMatrix<f64>,
    /// The gain `K` (m×n): CARE `R⁻¹(BᵀX + Sᵀ)`, DARE `(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`.
    pub k: DMatrix<f64>,
    /// Eigenvalues of `A − BK` (checked stable before returning).
    pub closed_loop_poles: Vec<Complex64>,
    /// Relative residual. CARE, with `T = (XB + S)R⁻¹(XB + S)ᵀ`:
    /// `‖AᵀX + XA − T + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖T‖_F + ‖Q‖_F)`; DARE, with
    /// `T = (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`:
    /// `‖AᵀXA − X − T + Q‖_F / (‖AᵀXA‖_F + ‖X‖_F + ‖T‖_F + ‖Q‖_F)` (`peers/SCHEMA.md` §4.1).
    pub residual: f64,
    /// Reciprocal pivot-ratio estimate of the condition of `U₁` in `X = U₂U₁⁻¹`; small values
    /// warn of an ill-conditioned (nearly unstabilizable or undetectable) problem.
    pub rcond_u1: f64,
    /// Residual of the Schur-method solution before Newton refinement.
    pub residual_schur: f64,
    /// Number of Newton steps that were kept.
    pub newton_steps: usize,
}

impl CareSolution {
    /// The trivial solution of an equation with no states (`n = 0`, `m` inputs).
    fn empty(m: usize) -> Self {
        CareSolution {
            x: DMatrix::zeros(0, 0),
            k: DMatrix::zeros(m, 0),
            closed_loop_poles: Vec::new(),
            residual: 0.0,
            rcond_u1: 1.0,
            residual_schur: 0.0,
            newton_steps: 0,
        }
    }
}

/// The validated data with the cross term folded in.
struct Data {
    n: usize,
    m: usize,
    s: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    /// `Ā = A − B R⁻¹ Sᵀ`.
    abar: DMatrix<f64>,
    /// `Q̄ = Q − S R⁻¹ Sᵀ`.
    qbar: DMatrix<f64>,
    /// `G = B R⁻¹ Bᵀ`.
    g: DMatrix<f64>,
}

fn symmetric_part(what: &str, m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let asym = (m - m.transpose()).norm();
    if asym > 1e3 * f64::EPSILON * m.norm() {
        return Err(Error::Argument {
            what: what.into(),
            why: format!(
                "must be symmetric (‖M − Mᵀ‖_F = {asym:.1e}, ‖M‖_F = {:.1e})",
                m.norm()
            ),
        });
    }
    Ok((m + m.transpose()) * 0.5)
}

fn prepare(
    routine: &str,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
) -> Result<Data> {
    let n = a.nrows();
    let m = b.ncols();
    check_shape(&format!("A ({routine}: must be square)"), a, n, n)?;
    check_shape(&format!("B ({routine}: rows must equal A's)"), b, n, m)?;
    check_shape(&format!("Q ({routine}: same size as A)"), q, n, n)?;
    check_shape(&format!("R ({routine}: m×m, m = columns of B)"), r, m, m)?;
    check_finite(&format!("A ({routine})"), a)?;
    check_finite(&format!("B ({routine})"), b)?;
    check_finite(&format!("Q ({routine})"), q)?;
    check_finite(&format!("R ({routine})"), r)?;
    let s = match &opts.s {
        Some(s) => {
            check_shape(&format!("S ({routine}: cross term, n×m)"), s, n, m)?;
            check_finite(&format!("S ({routine})"), s)?;
            s.clone()
        }
        None => DMatrix::zeros(n, m),
    };
    let q = symmetric_part(&format!("Q ({routine})"), q)?;
    let r = symmetric_part(&format!("R ({routine})"), r)?;
    // R⁻¹ [Bᵀ Sᵀ] by one LU factorization.
    let mut rhs = DMatrix::<f64>::zeros(m, 2 * n);
    rhs.columns_mut(0, n).copy_from(&b.transpose());
    rhs.columns_mut(n, n).copy_from(&s.transpose());
    let solved = if m == 0 {
        Some((rhs.clone(), 1.0))
    } else {
        crate::linalg::lu_solve(&r, &rhs)
    };
    let rc = solved.as_ref().map(|(_, rc)| *rc);
    let Some((rinv, _)) = solved.filter(|(_, rc)| *rc > f64::EPSILON) else {
        return Err(Error::Singular {
            what: format!(
                "R ({routine}; the extended-pencil method for singular R is not implemented)"
            ),
            rcond: rc,
        });
    };
    let rinv_bt = rinv.columns(0, n).into_owned();
    let rinv_st = rinv.columns(n, n).into_owned();
    let abar = a - b * &rinv_st;
    let mut qbar = &q - &s * &rinv_st;
    let mut g = b * &rinv_bt;
    qbar = (&qbar + qbar.transpose()) * 0.5;
    g = (&g + g.transpose()) * 0.5;
    Ok(Data {
        n,
        m,
        s,
        q,
        r,
        abar,
        qbar,
        g,
    })
}

/// CARE residual (definition of [`CareSolution::residual`]) and the residual matrix.
fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    d: &Data,
    x: &DMatrix<f64>,
) -> (f64, DMatrix<f64>) {
    let xb_s = x * b + &d.s;
    let t = if d.m == 0 {
        DMatrix::zeros(d.n, d.n)
    } else {
        let sol = crate::linalg::lu_solve(&d.r, &xb_s.transpose()).map(|(v, _)| v);
        match sol {
            Some(v) => &xb_s * v,
            None => DMatrix::from_element(d.n, d.n, f64::NAN),
        }
    };
    let atx = a.transpose() * x;
    let xa = x * a;
    let res = &atx + &xa - &t + &d.q;
    let den = atx.norm() + xa.norm() + t.norm() + d.q.norm();
    (if den > 0.0 { res.norm() / den } else { 0.0 }, res)
}

/// DARE residual (definition of [`CareSolution::residual`]), residual matrix and gain.
fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    d: &Data,
    x: &DMatrix<f64>,
) -> (f64, DMatrix<f64>, Option<DMatrix<f64>>) {
    let xa = x * a;
    let atxa = a.transpose() * &xa;
    let btxa_st = b.transpose() * &xa + d.s.transpose();
    let w = &d.r + b.transpose() * x * b;
    let k = if d.m == 0 {
        Some(DMatrix::zeros(0, d.n))
    } else {
        crate::linalg::lu_solve(&w, &btxa_st).map(|(v, _)| v)
    };
    let t = match &k {
        Some(k) => btxa_st.transpose() * k,
        None => DMatrix::from_element(d.n, d.n, f64::NAN),
    };
    let res = &atxa - x - &t + &d.q;
    let den = atxa.norm() + x.norm() + t.norm() + d.q.norm();
    (if den > 0.0 { res.norm() / den } else { 0.0 }, res, k)
}

/// The scaling `ρ = √(‖Q̄‖_F / ‖G‖_F)`, rounded to a power of 2, of SLICOT `SB02MD`
/// (SCAL = 'G'): solving for `X/ρ` with `ρG` and `Q̄/ρ` balances the off-diagonal blocks of the
/// Hamiltonian / symplectic pencil while keeping its structure (a symplectic similarity).
fn structure_scaling(d: &Data, enabled: bool) -> f64 {
    let (qn, gn) = (d.qbar.norm(), d.g.norm());
    if !enabled || qn == 0.0 || gn == 0.0 {
        return 1.0;
    }
    (qn / gn).sqrt().log2().round().exp2()
}

fn sym(x: DMatrix<f64>) -> DMatrix<f64> {
    (&x + x.transpose()) * 0.5
}

/// Solves the continuous algebraic Riccati equation
/// `AᵀX + XA − (XB + S) R⁻¹ (XB + S)ᵀ + Q = 0` for its stabilizing solution (MATLAB's
/// `icare`/`care`, SLICOT `SB02MD`).
///
/// Laub's Schur method \[1\]: the Hamiltonian `H = [Ā −G; −Q̄ −Āᵀ]` is balanced (`dgebal`),
/// reduced to real Schur form and reordered (Bai–Demmel swaps) so that its `n` stable
/// eigenvalues come first; `X = U₂U₁⁻¹` from the Schur vectors. Then up to
/// `opts.newton_steps` Newton steps \[2\] `(A − BK)ᵀΔ + Δ(A − BK) + 𝓡(X) = 0` refine `X`.
/// `Q` may be indefinite and `R` indefinite (nonsingular); `X` is then the stabilizing
/// solution when it exists.
///
/// # Errors
/// Shape/finiteness errors; [`Error::Argument`] when `Q` or `R` is not symmetric;
/// [`Error::Singular`] when `R` is singular; [`Error::OnBoundary`] when `H` has an
/// eigenvalue on the imaginary axis or too close to it to tell (the value and its distance
/// are given); [`Error::NoSolution`] when `U₁` is singular or `A − BK` is not stable.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::{care, CareOptions};
/// // Laub 1979, Ex. 1 (CAREX 1.1): X = [2 1; 1 2].
/// let a = dmatrix![0.0, 1.0; 0.0, 0.0];
/// let b = dmatrix![0.0; 1.0];
/// let q = dmatrix![1.0, 0.0; 0.0, 2.0];
/// let r = dmatrix![1.0];
/// let sol = care(&a, &b, &q, &r, &CareOptions::default())?;
/// assert!((sol.x - dmatrix![2.0, 1.0; 1.0, 2.0]).norm() < 1e-13);
/// assert!(sol.residual < 1e-14 && sol.closed_loop_poles.iter().all(|p| p.re < 0.0));
/// # Ok::<(), robctl_lti::Error>(())
/// ```
///
/// # References
/// \[1\] A. J. Laub, IEEE TAC 24 (1979) 913–921. \[2\] D. L. Kleinman, IEEE TAC 13 (1968) 114–115.
#[doc(alias = "icare")]
#[doc(alias = "solve_continuous_are")]
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
) -> Result<CareSolution> {
    let d = prepare("care", a, b, q, r, opts)?;
    let n = d.n;
    if n == 0 {
        return Ok(CareSolution::empty(d.m));
    }
    // Laub (1979) eq. (6): the Hamiltonian matrix, for X/ρ with G → ρG, Q̄ → Q̄/ρ.
    let rho = structure_scaling(&d, opts.balance);
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&d.abar);
    h.view_mut((0, n), (n, n)).copy_from(&(&d.g * -rho));
    h.view_mut((n, 0), (n, n))
        .copy_from(&(&d.qbar * (-1.0 / rho)));
    h.view_mut((n, n), (n, n)).copy_from(&(-d.abar.transpose()));
    let sub = riccati_from_subspace(&h, n, opts.balance, "CARE", "imaginary axis", |z| z)?;
    let mut x = sub.x * rho;
    let (res0, mut resm) = care_residual(a, b, &d, &x);
    let mut res = res0;
    let gain = |x: &DMatrix<f64>| -> DMatrix<f64> {
        // K = R⁻¹(BᵀX + Sᵀ) = R⁻¹Bᵀ X + R⁻¹Sᵀ, from G and Ā: B K = G X + B R⁻¹ Sᵀ.
        let rhs = b.transpose() * x + d.s.transpose();
        crate::linalg::lu_solve(&d.r, &rhs)
            .map(|(v, _)| v)
            .unwrap_or_else(|| rhs.clone())
    };
    let mut k = gain(&x);
    let mut steps = 0;
    for _ in 0..opts.newton_steps {
        if res <= 100.0 * f64::EPSILON || res.is_nan() {
            break;
        }
        // Newton (Kleinman) as residual correction: (A − BK)ᵀΔ + Δ(A − BK) + 𝓡(X) = 0.
        let acl = a - b * &k;
        let Ok(delta) = lyap(&acl.transpose(), &resm) else {
            break;
        };
        let xn = sym(&x + &delta.x);
        let (rn, rm) = care_residual(a, b, &d, &xn);
        if rn >= res || rn.is_nan() {
            break;
        }
        x = xn;
        res = rn;
        resm = rm;
        k = gain(&x);
        steps += 1;
    }
    let acl = a - b * &k;
    let closed_loop_poles = crate::linalg::eigvals(&acl)?;
    if let Some(p) = closed_loop_poles
        .iter()
        .find(|p| p.re >= 0.0 || p.re.is_nan())
    {
        return Err(Error::NoSolution {
            what: "CARE".into(),
            which: "stabilizing".into(),
            why: format!(
                "the computed X leaves the closed-loop pole {} of A − BK unstable (residual {res:.1e})",
                fmt_complex(*p)
            ),
        });
    }
    Ok(CareSolution {
        x,
        k,
        closed_loop_poles,
        residual: res,
        rcond_u1: sub.rcond_u1,
        residual_schur: res0,
        newton_steps: steps,
    })
}

/// Solves the discrete algebraic Riccati equation
/// `AᵀXA − X − (AᵀXB + S)(R + BᵀXB)⁻¹(BᵀXA + Sᵀ) + Q = 0` for its stabilizing solution
/// (MATLAB's `idare`/`dare`).
///
/// Schur method on the symplectic pencil `L − λM` of Pappas, Laub & Sandell \[1\],
/// `L = [Ā 0; −Q̄ I]`, `M = [I G; 0 Āᵀ]`, without inverting `A`: the Cayley transform
/// `Ĥ = (L ± M)⁻¹(L ∓ M)` (the sign giving the better-conditioned `L ± M`) maps the pencil's
/// eigenvalues inside the unit circle to the open left half plane with the same deflating
/// subspace, which Laub's ordered Schur method \[2\] then extracts. Newton steps (Hewer)
/// `(A − BK)ᵀΔ(A − BK) − Δ + 𝓡(X) = 0` refine `X`.
///
/// # Errors
/// As [`care`]; [`Error::OnBoundary`] names an eigenvalue of the pencil on the unit circle.
/// `R` must be nonsingular (the extended pencil of SLICOT `SB02OD` for singular `R` is not
/// implemented: [`Error::Singular`]).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::{dare, CareOptions};
/// // DAREX 2.3 with ε = 1: X = diag(1, 1 + ε²).
/// let a = dmatrix![0.0, 1.0; 0.0, 0.0];
/// let b = dmatrix![0.0; 1.0];
/// let q = dmatrix![1.0, 0.0; 0.0, 1.0];
/// let r = dmatrix![1.0];
/// let sol = dare(&a, &b, &q, &r, &CareOptions::default())?;
/// assert!((sol.x - dmatrix![1.0, 0.0; 0.0, 2.0]).norm() < 1e-13);
/// assert!(sol.closed_loop_poles.iter().all(|p| p.norm() < 1.0));
/// # Ok::<(), robctl_lti::Error>(())
/// ```
///
/// # References
/// \[1\] T. Pappas, A. J. Laub, N. R. Sandell, IEEE TAC 25 (1980) 631–641.
/// \[2\] A. J. Laub, IEEE TAC 24 (1979) 913–921. \[3\] G. A. Hewer, IEEE TAC 16 (1971) 382–384.
#[doc(alias = "idare")]
#[doc(alias = "solve_discrete_are")]
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    opts: &CareOptions,
) -> Result<CareSolution> {
    let d = prepare("dare", a, b, q, r, opts)?;
    let n = d.n;
    if n == 0 {
        return Ok(CareSolution::empty(d.m));
    }
    // Pappas–Laub–Sandell (1980) eq. (9): L − λM.
    // Solved for X/ρ with G → ρG, Q̄ → Q̄/ρ.
    let rho = structure_scaling(&d, opts.balance);
    let mut l = DMatrix::<f64>::zeros(2 * n, 2 * n);
    l.view_mut((0, 0), (n, n)).copy_from(&d.abar);
    l.view_mut((n, 0), (n, n))
        .copy_from(&(&d.qbar * (-1.0 / rho)));
    l.view_mut((n, n), (n, n)).fill_with_identity();
    let mut mm = DMatrix::<f64>::zeros(2 * n, 2 * n);
    mm.view_mut((0, 0), (n, n)).fill_with_identity();
    mm.view_mut((0, n), (n, n)).copy_from(&(&d.g * rho));
    mm.view_mut((n, n), (n, n)).copy_from(&d.abar.transpose());
    let plus = &l + &mm;
    let minus = &l - &mm;
    // σ = +1: Ĥ = (L+M)⁻¹(L−M), μ = (λ−1)/(λ+1); σ = −1: Ĥ = (L−M)⁻¹(L+M), μ = (λ+1)/(λ−1).
    // Both send |λ| < 1 to Re μ < 0; take the better-conditioned factor.
    let p = crate::linalg::lu_solve(&plus, &minus);
    let mi = crate::linalg::lu_solve(&minus, &plus);
    let (h, sigma) = match (p, mi) {
        (Some((hp, rp)), Some((hm, rm))) => {
            if rp >= rm {
                (hp, 1.0)
            } else {
                (hm, -1.0)
            }
        }
        (Some((hp, _)), None) => (hp, 1.0),
        (None, Some((hm, _))) => (hm, -1.0),
        (None, None) => {
            return Err(Error::NoSolution {
                what: "DARE".into(),
                which: "stabilizing".into(),
                why: "the symplectic pencil has eigenvalues at both +1 and −1 (on the unit circle)"
                    .into(),
            });
        }
    };
    let one = Complex64::new(1.0, 0.0);
    let map_back = move |mu: Complex64| {
        if sigma > 0.0 {
            (one + mu) / (one - mu)
        } else {
            (mu + one) / (mu - one)
        }
    };
    let sub = riccati_from_subspace(&h, n, opts.balance, "DARE", "unit circle", map_back)?;
    let mut x = sub.x * rho;
    let (res0, mut resm, mut kopt) = dare_residual(a, b, &d, &x);
    let mut res = res0;
    let mut steps = 0;
    for _ in 0..opts.newton_steps {
        if res <= 100.0 * f64::EPSILON || res.is_nan() {
            break;
        }
        let Some(k) = &kopt else { break };
        // Newton (Hewer) as residual correction: (A − BK)ᵀΔ(A − BK) − Δ + 𝓡(X) = 0.
        let acl = a - b * k;
        let Ok(delta) = dlyap(&acl.transpose(), &resm) else {
            break;
        };
        let xn = sym(&x + &delta.x);
        let (rn, rm, kn) = dare_residual(a, b, &d, &xn);
        if rn >= res || rn.is_nan() || kn.is_none() {
            break;
        }
        x = xn;
        res = rn;
        resm = rm;
        kopt = kn;
        steps += 1;
    }
    let Some(k) = kopt else {
        return Err(Error::NoSolution {
            what: "DARE".into(),
            which: "stabilizing".into(),
            why: "R + BᵀXB is singular for the computed X".into(),
        });
    };
    let acl = a - b * &k;
    let closed_loop_poles = crate::linalg::eigvals(&acl)?;
    if let Some(p) = closed_loop_poles
        .iter()
        .find(|p| p.norm() >= 1.0 || p.norm().is_nan())
    {
        return Err(Error::NoSolution {
            what: "DARE".into(),
            which: "stabilizing".into(),
            why: format!(
                "the computed X leaves the closed-loop pole {} of A − BK outside the unit circle (residual {res:.1e})",
                fmt_complex(*p)
            ),
        });
    }
    Ok(CareSolution {
        x,
        k,
        closed_loop_poles,
        residual: res,
        rcond_u1: sub.rcond_u1,
        residual_schur: res0,
        newton_steps: steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_term_matches_completed_square() {
        // With S, the CARE equals the S = 0 CARE for Ā, Q̄: check the residual directly.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -1.0, -2.0, 0.5]);
        let b = DMatrix::from_row_slice(3, 2, &[0.0, 1.0, 1.0, 0.0, 0.5, 1.0]);
        let q = DMatrix::identity(3, 3) * 2.0;
        let r = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        let s = DMatrix::from_row_slice(3, 2, &[0.1, 0.0, 0.2, 0.1, 0.0, -0.1]);
        let opts = CareOptions {
            s: Some(s),
            ..CareOptions::default()
        };
        let sol = care(&a, &b, &q, &r, &opts).unwrap();
        assert!(sol.residual < 1e-14, "{}", sol.residual);
        let sol = dare(&(&a * 0.5), &b, &q, &r, &opts).unwrap();
        assert!(sol.residual < 1e-14, "{}", sol.residual);
    }

    #[test]
    fn imaginary_axis_eigenvalue_is_reported() {
        // A = [0 1; −1 0], B = 0-ish direction unreachable, Q = 0: Hamiltonian eigenvalues ±i.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 0.0]);
        let q = DMatrix::zeros(2, 2);
        let r = DMatrix::identity(1, 1);
        match care(&a, &b, &q, &r, &CareOptions::default()) {
            Err(Error::OnBoundary {
                boundary,
                eigenvalue,
                distance,
                rounding,
                ..
            }) => {
                assert_eq!(boundary, "imaginary axis");
                assert!((eigenvalue.im.abs() - 1.0).abs() < 1e-12, "{eigenvalue}");
                assert!(distance <= rounding, "{distance:e} > {rounding:e}");
            }
            other => panic!("{other:?}"),
        }
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        match dare(&a, &b, &q, &r, &CareOptions::default()) {
            Err(Error::OnBoundary {
                boundary,
                eigenvalue,
                ..
            }) => {
                assert_eq!(boundary, "unit circle");
                assert!((eigenvalue.norm() - 1.0).abs() < 1e-12, "{eigenvalue}");
            }
            other => panic!("{other:?}"),
        }
    }
}
