//! H∞ output-feedback synthesis by γ-iteration on the two-Riccati existence conditions, with
//! the central controller and an a-posteriori verification of every result.
//!
//! # References
//! - K. Glover, J. C. Doyle, "State-space formulae for all stabilizing controllers that
//!   satisfy an H∞-norm bound and relations to risk sensitivity", Systems & Control Letters 11
//!   (1988) 167–172 (existence conditions and controller formulas, general `D11`).
//! - J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
//!   standard H2 and H∞ control problems", IEEE TAC 34 (1989) 831–847.
//! - K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), ch. 16–17
//!   (assumption numbering A1–A4 of §17.1, loop shifting §17.2).
//! - SLICOT `SB10PD` (normalization of `D12`, `D21`), `SB10AD`/`SB10FD` (γ-iteration, central
//!   controller).
//!
//! Steps: (1) assumptions A1–A4 ([`check_assumptions`](crate::check_assumptions));
//! (2) normalization `D12 = [0; I]`, `D21 = [0 I]` (SB10PD); (3) `D22` set aside for the loop
//! shift; (4) γ bracket: lower end `max(σ̄[D1111 D1112], σ̄[D1111ᵀ D1121ᵀ])` (no controller can
//! beat it), upper end by steps of ×4, then bisection accelerated by the existence conditions'
//! margins (`search`) to relative width `rtol`; (5) the central
//! controller at the feasible end; (6) loop shift and unscaling; (7) verification on the
//! ORIGINAL plant: `F_l(P, K)` stable and `‖F_l(P, K)‖∞ ≤ γ(1 + verify_rtol)` by
//! `robctl_lti::hinfnorm_with`; if it fails, γ is raised to γ₀(1 + 2^(k−1)·rtol) (k ≤ 8, then
//! ×4 per step) and the
//! controller rebuilt, at most 20 times, then [`Error::Verification`]. A controller that
//! verifies only in the upper half of the band (`‖F_l‖∞ > γ(1 + verify_rtol/2)`) is kept while
//! at most two further raises look for one with that margin (an independent recheck of a
//! near-optimal loop differs at the level of the controller's rounding); of the verified
//! controllers the one with the smallest `‖F_l‖∞` is returned.

pub(crate) mod controller;
mod descriptor;
mod discrete;
pub(crate) mod normalize;
mod riccati;
mod search;
mod sign;

use crate::assumptions::{AssumptionOptions, check_assumptions};
use crate::error::{Error, Result};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;
use robctl_lti::{Discretization, StateSpace, TimeBase, hinfnorm_with};

/// How often γ is raised when the verification fails (k = 1..=20, see the module docs).
const MAX_RAISES: i32 = 20;

/// Further raises tried for a controller with margin when the first verified one sits in the
/// upper half of the tolerance band (two raises stay within 5·rtol of the bisection's end, so
/// inside the γ tolerance of a caller who chose `rtol` a tenth of it).
const EDGE_RAISES: i32 = 2;

/// Options of [`hinfsyn`].
#[derive(Clone, Debug, PartialEq)]
pub struct HinfOptions {
    /// Relative tolerance of the γ bisection: stops when `(γ_hi − γ_lo) ≤ rtol·γ_hi`.
    /// Default `1e-4`; must be in `[1e-12, 0.5]`.
    pub rtol: f64,
    /// Fixed γ (suboptimal design, MATLAB's `gamTry`): no iteration; error if infeasible.
    pub gamma: Option<f64>,
    /// Optional lower end of the search range (raised to the `D11` bound if below it).
    pub gamma_min: Option<f64>,
    /// Optional upper end of the search range (default: found by steps of ×4).
    pub gamma_max: Option<f64>,
    /// Relative tolerance of the `X∞ ≥ 0`, `Y∞ ≥ 0` tests: `λ_min ≥ −psd_tol·max(1, ‖X‖)`.
    /// Default `1e-9`.
    pub psd_tol: f64,
    /// Tolerance of the a-posteriori check `‖F_l(P, K)‖∞ ≤ γ(1 + verify_rtol)` (default
    /// `1e-6`, the pass rule of the peer references; in `[1e-12, 0.1]`). Near the optimum the
    /// central controller is ill-conditioned (`I − γ⁻²Y∞X∞` nearly singular) and the computed
    /// closed loop can exceed γ by more than rounding; γ is then raised until the check holds.
    pub verify_rtol: f64,
    /// Regularization of singular problems (A2, A3 or A4 failing): with `Some(ε)` (absolute,
    /// so scale `z` and `w` to unit size first), `ε·u` is appended to `z` and `ε·v` (new
    /// disturbances) to `y`, so `D12`, `D21` get full rank; if A3/A4 still fail, `ε·x` is also
    /// appended to `z` and state noise `ε·ξ` to `ẋ` (the regularization of the COMPleib
    /// references). The controller of this augmented plant is then verified on the ORIGINAL
    /// plant (whose closed loop is a sub-block, so its norm is not larger). Default `None`.
    pub regularize: Option<f64>,
    /// Tolerances of the assumption checks.
    pub assumptions: AssumptionOptions,
    /// The controller formula for discrete-time plants (default
    /// [`DiscreteFormula::Direct`]); ignored for continuous-time plants.
    pub discrete_formula: DiscreteFormula,
    /// How the central controller is formed from `X∞`, `Y∞` (default
    /// [`ControllerFormula::Central`]); for a discrete plant it applies to the bilinear
    /// route only.
    pub formula: ControllerFormula,
}

/// How [`hinfsyn`] forms the central controller from `X∞` and `Y∞`. Both give the same
/// controller in exact arithmetic when `I − γ⁻²Y∞X∞` is nonsingular.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::{ControllerFormula, GeneralizedPlant, HinfOptions, hinfsyn};
/// use robctl_lti::{Complex64, StateSpace};
/// let sys = StateSpace::new(dmatrix![1.0], dmatrix![0.5, 1.0], dmatrix![1.0; 0.0; 1.0],
///                           dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0])?;
/// let p = GeneralizedPlant::new(sys, 1, 1)?;
/// let k = |f| hinfsyn(&p, &HinfOptions { gamma: Some(2.0), formula: f, ..HinfOptions::default() });
/// let (kc, kd) = (k(ControllerFormula::Central)?, k(ControllerFormula::Descriptor)?);
/// let s = Complex64::new(0.0, 1.0);
/// assert!((kc.k.evalfr(s)? - kd.k.evalfr(s)?).norm() < 1e-12);
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ControllerFormula {
    /// Glover–Doyle (1988) with `Z = (I − γ⁻²Y∞X∞)⁻¹` formed explicitly (as SLICOT
    /// `SB10AD`/`SB10FD`); the order is that of the plant.
    #[default]
    Central,
    /// The same controller multiplied through by `Z⁻¹` (descriptor form, Safonov–Limebeer–
    /// Chiang 1989): no inverse of `I − γ⁻²Y∞X∞` is formed; it is factored, and where it is
    /// singular to 1e-10 of its scale `1 + γ⁻²‖Y∞‖‖X∞‖` (γ at the optimum of a
    /// coupling-limited problem) the algebraic directions are eliminated and the controller
    /// has lower order.
    Descriptor,
}

/// Which central controller [`hinfsyn`] returns for a discrete-time plant. Both are verified
/// in discrete time, and γ (found on the bilinear image, where the existence conditions are
/// the same) does not depend on the choice; the controllers differ (the central controller
/// of one problem is not the bilinear image of the other's).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::{DiscreteFormula, GeneralizedPlant, HinfOptions, hinfsyn};
/// use robctl_lti::{StateSpace, TimeBase};
/// // x⁺ = 1.2x + 0.5w + u (unstable), z = [x; u], y = x + w, sample time 0.1 s.
/// let sys = StateSpace::with_time(dmatrix![1.2], dmatrix![0.5, 1.0],
///                                 dmatrix![1.0; 0.0; 1.0],
///                                 dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0],
///                                 TimeBase::discrete(0.1)?)?;
/// let p = GeneralizedPlant::new(sys, 1, 1)?;
/// for f in [DiscreteFormula::Direct, DiscreteFormula::Bilinear] {
///     let opts = HinfOptions { gamma: Some(2.0), discrete_formula: f, ..HinfOptions::default() };
///     let sol = hinfsyn(&p, &opts)?;
///     assert!(sol.k.time().is_discrete() && sol.closed_loop.is_stable()?);
///     assert!(sol.verified_norm < 2.0);
/// }
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DiscreteFormula {
    /// The discrete central controller of Green & Limebeer (1995) §8.3–8.4 by its direct
    /// formulas (two DAREs, as SLICOT `SB10DD`); if they fail at the final γ (a Cholesky
    /// factor of an existence condition lost to rounding next to the optimum), the
    /// bilinear-route controller is returned instead and the history says so.
    #[default]
    Direct,
    /// The continuous central controller of the bilinear image, mapped back by the inverse
    /// bilinear transform.
    Bilinear,
}

impl Default for HinfOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-4,
            gamma: None,
            gamma_min: None,
            gamma_max: None,
            psd_tol: 1e-9,
            verify_rtol: 1e-6,
            regularize: None,
            assumptions: AssumptionOptions::default(),
            discrete_formula: DiscreteFormula::Direct,
            formula: ControllerFormula::Central,
        }
    }
}

/// One γ tried by [`hinfsyn`] and the outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct GammaTrial {
    /// The γ tested.
    pub gamma: f64,
    /// Whether the existence conditions (and, for the final trials, the verification) held.
    pub accepted: bool,
    /// Why it was accepted or rejected (which condition, with numbers).
    pub why: String,
}

/// Result of [`hinfsyn`], with its evidence.
#[derive(Clone, Debug)]
pub struct HinfSolution {
    /// The controller `u = K y` (inputs: the `nmeas` measurements, outputs: the `ncon` controls).
    pub k: StateSpace,
    /// The closed loop `F_l(P, K)` built from the ORIGINAL plant (`w → z`).
    pub closed_loop: StateSpace,
    /// The γ the controller was designed and verified for.
    pub gamma: f64,
    /// The final bisection bracket `(γ_lo, γ_hi)`: the existence conditions fail at `γ_lo`
    /// (or it is the `D11` bound) and hold at `γ_hi`, so `γ_lo ≤ γ_opt ≤ γ_hi`;
    /// `gamma ≥ γ_hi` (larger when the verification made γ rise). For a fixed γ: `(γ, γ)`.
    pub gamma_bracket: (f64, f64),
    /// `‖F_l(P, K)‖∞` computed independently by `robctl_lti::hinfnorm_with`; `≤ γ(1 + tol)`.
    pub verified_norm: f64,
    /// `X∞` at `gamma` (invariant under the `D12`/`D21` scaling). For a discrete plant with
    /// the direct formulas ([`DiscreteFormula::Direct`]), the `X` of the full-information
    /// DARE (SLICOT `SB10DD`'s `X`); with the bilinear route, that of the continuous image.
    pub x_inf: DMatrix<f64>,
    /// `Y∞` at `gamma`. For a discrete plant with the direct formulas, the `Z` of the
    /// transformed problem's filter DARE (`SB10DD`'s `Z`); with the bilinear route, the
    /// continuous image's `Y∞`.
    pub y_inf: DMatrix<f64>,
    /// Every γ tried, in order.
    pub history: Vec<GammaTrial>,
}

fn check_options(o: &HinfOptions) -> Result<()> {
    if !(1e-12..=0.5).contains(&o.rtol) {
        return Err(Error::Argument {
            what: "HinfOptions::rtol".into(),
            why: format!("must be in [1e-12, 0.5], got {}", o.rtol),
        });
    }
    if !(1e-12..=0.1).contains(&o.verify_rtol) {
        return Err(Error::Argument {
            what: "HinfOptions::verify_rtol".into(),
            why: format!("must be in [1e-12, 0.1], got {}", o.verify_rtol),
        });
    }
    for (name, v) in [
        ("gamma", o.gamma),
        ("gamma_min", o.gamma_min),
        ("gamma_max", o.gamma_max),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(Error::Argument {
                what: format!("HinfOptions::{name}"),
                why: format!("must be finite and positive, got {v}"),
            });
        }
    }
    Ok(())
}

/// Verifies `k` on the original plant; `Ok(norm)` or `Err(reason)`.
fn verify(
    p: &GeneralizedPlant,
    k: &StateSpace,
    gamma: f64,
    tol: f64,
) -> Result<(StateSpace, std::result::Result<f64, String>)> {
    // On the closed loop as formed (not balanced first: balancing moved the computed norm of
    // near-optimal controllers by up to 4e-6 relative, so γ was raised past the peer-case
    // tolerance; see refs_hinfsyn).
    let cl = p.sys().lft(k)?;
    let time = cl.time();
    if let Some(pole) = cl.poles()?.into_iter().find(|z| !time.is_stable_pole(*z)) {
        return Ok((
            cl,
            Err(format!(
                "closed loop unstable: pole {:.6e}{:+.6e}j",
                pole.re, pole.im
            )),
        ));
    }
    let norm = match hinfnorm_with(&cl, (tol * 0.1).clamp(1e-12, 1e-6)) {
        Ok(h) => h.upper_bound,
        Err(e) => return Ok((cl, Err(format!("closed-loop H∞ norm failed: {e}")))),
    };
    if norm <= gamma * (1.0 + tol) {
        Ok((cl, Ok(norm)))
    } else {
        Ok((
            cl,
            Err(format!(
                "‖F_l(P,K)‖∞ = {norm:.10e} > γ(1+{tol:.0e}) = {:.10e}",
                gamma * (1.0 + tol)
            )),
        ))
    }
}

/// H∞ output-feedback synthesis: the smallest γ (to relative tolerance `opts.rtol`) for which
/// a stabilizing `K` with `‖F_l(P, K)‖∞ < γ` exists, and the central controller there,
/// verified on the original plant (see the module documentation for the steps).
///
/// `D11 ≠ 0` and `D22 ≠ 0` are handled (Glover–Doyle general formulas; loop shifting).
///
/// Discrete-time plants: the γ-iteration runs on the bilinear image `s = (z − 1)/(z + 1)`,
/// which preserves stability and every H∞ norm, so the existence conditions and the optimal
/// γ are the same (the bracket is that of the image). The controller at the final γ is, by
/// default, the discrete central controller of the direct formulas (Green & Limebeer §8.3–8.4,
/// as SLICOT `SB10DD`; [`DiscreteFormula`]), else the continuous one mapped back; either is
/// verified IN DISCRETE TIME on `p` (Schur-stable closed loop, norm on the unit circle), γ
/// raised when that check fails.
///
/// # Errors
/// [`Error::Assumption`] naming A1–A4 when a standing assumption fails;
/// [`Error::Infeasible`] when the fixed `opts.gamma` (or every γ up to `gamma_max`/1e12·start)
/// fails the existence conditions; [`Error::Verification`] when no controller passes the
/// closed-loop check; [`Error::Argument`] for bad options; [`Error::Lti`] from the numerics.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::{GeneralizedPlant, HinfOptions, hinfsyn};
/// use robctl_lti::{StateSpace, hinfnorm};
/// // ẋ = x + 0.5w + u (unstable), z = [x; u], y = x + w.
/// let sys = StateSpace::new(dmatrix![1.0], dmatrix![0.5, 1.0],
///                           dmatrix![1.0; 0.0; 1.0],
///                           dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0])?;
/// let p = GeneralizedPlant::new(sys, 1, 1)?;
/// let sol = hinfsyn(&p, &HinfOptions::default())?;
/// assert!(sol.closed_loop.is_stable()?);
/// assert!(hinfnorm(&sol.closed_loop)?.value <= sol.gamma * (1.0 + 1e-4));
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
#[doc(alias = "SB10AD")]
#[doc(alias = "SB10DD")]
#[doc(alias = "SB10FD")]
pub fn hinfsyn(p: &GeneralizedPlant, opts: &HinfOptions) -> Result<HinfSolution> {
    check_options(opts)?;
    if p.sys().time().is_discrete() {
        // Discrete time through the bilinear transform, every controller mapped back and
        // verified in discrete time on `p` (see `bilinear_to_continuous`).
        return synthesize(&bilinear_to_continuous(p)?, opts, Some(p));
    }
    synthesize(p, opts, None)
}

/// `k` of the continuous problem as the controller of the plant that is verified: `k` itself,
/// or, for a discrete `orig`, its inverse bilinear image `z = (1 + s)/(1 − s)` with `orig`'s
/// sample time.
fn back_to(orig: Option<&GeneralizedPlant>, k: StateSpace) -> Result<StateSpace> {
    match orig {
        None => Ok(k),
        Some(pd) => Ok(k
            .c2d(2.0, Discretization::Tustin { prewarp: None })?
            .relabel_time(pd.sys().time())?),
    }
}

/// The γ-iteration of [`hinfsyn`] on the continuous plant `p`; with `orig = Some(pd)` (`p` the
/// bilinear image of the discrete `pd`) every controller is mapped back by [`back_to`] and
/// verified in discrete time on `pd`, and γ is raised as usual when that check fails.
fn synthesize(
    p: &GeneralizedPlant,
    opts: &HinfOptions,
    orig: Option<&GeneralizedPlant>,
) -> Result<HinfSolution> {
    if let Some(eps) = opts.regularize {
        return regularized(p, opts, eps, orig);
    }
    // A discrete `orig` is checked on its bilinear image (`p`), with the message saying so.
    check_assumptions(orig.unwrap_or(p), &opts.assumptions)?;
    let target = orig.unwrap_or(p);
    let n = normalize::normalize(p)?;
    let mut history = Vec::new();
    let y_failed_last = std::cell::Cell::new(false);
    let test = |g: f64,
                history: &mut Vec<GammaTrial>|
     -> Result<(Option<riccati::Riccatis>, search::Margins)> {
        let (r, margins) = riccati::riccatis(&n, g, opts.psd_tol, y_failed_last.get())?;
        if let Err(why) = &r {
            y_failed_last.set(why.starts_with("Y∞ Riccati"));
        }
        let (accepted, why) = match &r {
            Ok(r) => (
                true,
                format!("existence conditions hold (ρ(X∞Y∞) = {:.6e} < γ²)", r.rho),
            ),
            Err(why) => (false, why.clone()),
        };
        history.push(GammaTrial {
            gamma: g,
            accepted,
            why,
        });
        Ok((r.ok(), margins))
    };
    let gd = riccati::gamma_d11(&n);
    let (mut gamma, mut ric, bracket) = if let Some(g) = opts.gamma {
        match test(g, &mut history)?.0 {
            Some(r) => (g, r, (g, g)),
            None => {
                return Err(Error::Infeasible {
                    why: format!(
                        "γ = {g} fails the existence conditions: {}",
                        history.last().map_or("", |t| t.why.as_str())
                    ),
                });
            }
        }
    } else {
        // A D11 bound at rounding level (COMPleib NN10: 1e-303) is no scale for the start.
        let gd_start = if gd <= 1e-12 * (1.0 + n.d11.norm()) {
            0.0
        } else {
            gd
        };
        let mut lo = gd_start.max(opts.gamma_min.unwrap_or(0.0));
        // Upper end: the given one or steps of ×4 from a scale-aware start.
        let mut hi = opts
            .gamma_max
            .unwrap_or(if lo > 0.0 { 2.0 * lo } else { 1.0 })
            .max(lo * (1.0 + opts.rtol));
        let mut best = None;
        // ×4 per step (40 steps span the 2⁸⁰ of the former doubling with half the trials; the
        // wider bracket costs the margin-guided search below about one trial).
        for _ in 0..40 {
            if let (Some(r), m) = test(hi, &mut history)? {
                best = Some((r, m));
                break;
            }
            if opts.gamma_max.is_some() {
                break;
            }
            lo = hi;
            hi *= 4.0;
        }
        let Some((mut best, margins)) = best else {
            return Err(Error::Infeasible {
                why: format!(
                    "no γ ≤ {:.6e} meets the existence conditions (first, γ = {:.6e}: {}; last: {})",
                    history.last().map_or(hi, |t| t.gamma),
                    history.first().map_or(0.0, |t| t.gamma),
                    history.first().map_or("", |t| t.why.as_str()),
                    history.last().map_or("", |t| t.why.as_str())
                ),
            });
        };
        // Bracket to relative width rtol ([`search`]: bisection accelerated by the margins'
        // secants). With no positive lower end yet, the first steps halve γ (γ_opt may be
        // tiny); they stop at 1e-6 of the first feasible γ: below it γ⁻² ≳ 1e12 swamps the
        // Hamiltonians and the existence test is no longer meaningful in double precision
        // (the returned γ is then a verified upper bound of a γ_opt that is ≈ 0 at this
        // scale).
        let first_feasible = hi;
        let mut search = search::Search::new(lo, hi, opts.rtol, vec![(hi, margins)]);
        while !search.done() {
            let (lo, hi) = search.bracket();
            if lo == 0.0 && hi <= 1e-6 * first_feasible {
                break;
            }
            let g = search.next();
            let (r, m) = test(g, &mut history)?;
            let feasible = r.is_some();
            if let Some(r) = r {
                // A feasible trial is the new upper end (the search only tests inside it).
                best = r;
            }
            search.record(g, feasible, m);
        }
        let (lo, hi) = search.bracket();
        (hi, best, (lo, hi))
    };
    // Controller and verification; raise γ when the check fails. A controller whose verified
    // norm lies in the upper half of the tolerance band, γ(1 + vtol/2) < ‖F_l‖∞ ≤ γ(1 + vtol),
    // passes but sits at the edge: an equally valid recomputation of F_l(P, K) (another LFT
    // formula, another norm routine) differs at the level of the controller's rounding, which
    // near the optimum is large (hinfsyn_pub_007: ‖F_l‖∞/γ − 1 moved from 1.0e-6 to 1.2e-6
    // under a rounding-level change of LU; controller entries ~1e8). Such a controller is
    // kept, and up to EDGE_RAISES further raises are tried (fewer if one verifies with the
    // margin); of these verified controllers the one with the smallest ‖F_l‖∞, the level a
    // controller actually achieves, is returned, so the result is never worse than the first.
    let vtol = opts.verify_rtol;
    let gamma0 = gamma;
    let mut last_why = String::new();
    let mut edge: Option<(i32, HinfSolution)> = None;
    for attempt in 0..=MAX_RAISES {
        if let Some((a0, _)) = &edge
            && attempt > a0 + EDGE_RAISES
        {
            break;
        }
        if attempt > 0 {
            // γ₀(1 + rtol·2^(k−1)) for k ≤ 8, then ×4 per step: the first raises stay within a
            // few rtol of the optimum, the last reach 2⁷·4¹²·rtol (≥ 20 % for rtol ≥ 1e-8).
            let step = if attempt <= 8 {
                2f64.powi(attempt - 1)
            } else {
                128.0 * 4f64.powi(attempt - 8)
            };
            gamma = gamma0 * (1.0 + opts.rtol * step);
            match test(gamma, &mut history)?.0 {
                Some(r) => ric = r,
                None => continue,
            }
        }
        // For a discrete plant, the direct discrete formulas first (DiscreteFormula::Direct).
        let direct = match orig {
            Some(pd) if opts.discrete_formula == DiscreteFormula::Direct => {
                match discrete::central(pd, gamma, opts.psd_tol) {
                    Ok(d) => Some(d),
                    Err(e) => {
                        history.push(GammaTrial {
                            gamma,
                            accepted: false,
                            why: format!(
                                "direct discrete formulas: {e}; the bilinear-route controller instead"
                            ),
                        });
                        None
                    }
                }
            }
            _ => None,
        };
        let where_ = match (orig, &direct) {
            (None, _) => "",
            (Some(_), Some(_)) => " in discrete time (direct discrete formulas)",
            (Some(_), None) => {
                " in discrete time (controller mapped back by the inverse bilinear transform)"
            }
        };
        let (k, x_inf, y_inf) = match direct {
            Some(d) => (Ok(d.k), d.x, d.z),
            None => (
                match opts.formula {
                    ControllerFormula::Central => controller::central(&n, &ric, gamma),
                    ControllerFormula::Descriptor => {
                        descriptor::central_descriptor(&n, &ric, gamma)
                    }
                }
                .and_then(|k0| controller::to_original(&n, &k0))
                .and_then(|k| back_to(orig, k)),
                ric.x.clone(),
                ric.y.clone(),
            ),
        };
        let k = match k {
            Ok(k) => k,
            Err(e) => {
                last_why = e.to_string();
                history.push(GammaTrial {
                    gamma,
                    accepted: false,
                    why: format!("controller: {last_why}"),
                });
                continue;
            }
        };
        let (cl, v) = verify(target, &k, gamma, vtol)?;
        match v {
            Ok(norm) => {
                let at_edge = norm > gamma * (1.0 + 0.5 * vtol);
                history.push(GammaTrial {
                    gamma,
                    accepted: true,
                    why: format!(
                        "verified{where_}: F_l(P,K) stable, ‖F_l‖∞ = {norm:.10e} ≤ γ(1+{vtol:.0e}){}",
                        if at_edge && opts.gamma.is_none() && edge.is_none() {
                            format!(" but > γ(1+{:.0e}): raising γ for margin", 0.5 * vtol)
                        } else {
                            String::new()
                        }
                    ),
                });
                let sol = HinfSolution {
                    k,
                    closed_loop: cl,
                    gamma,
                    gamma_bracket: bracket,
                    verified_norm: norm,
                    x_inf,
                    y_inf,
                    history: Vec::new(),
                };
                if opts.gamma.is_some() || (!at_edge && edge.is_none()) {
                    return Ok(HinfSolution { history, ..sol });
                }
                match &mut edge {
                    None => edge = Some((attempt, sol)),
                    Some((_, best)) if norm < best.verified_norm => *best = sol,
                    Some(_) => {}
                }
                if !at_edge {
                    break;
                }
            }
            Err(why) => {
                history.push(GammaTrial {
                    gamma,
                    accepted: false,
                    why: format!("verification{where_}: {why}"),
                });
                last_why = why;
            }
        }
        if opts.gamma.is_some() {
            break;
        }
    }
    if let Some((_, sol)) = edge {
        history.push(GammaTrial {
            gamma: sol.gamma,
            accepted: true,
            why: format!(
                "returned: γ = {:.10e}, the smallest verified ‖F_l‖∞ = {:.10e} of the raises \
                 tried for margin",
                sol.gamma, sol.verified_norm
            ),
        });
        return Ok(HinfSolution { history, ..sol });
    }
    Err(Error::Verification {
        why: format!(
            "no controller passed the closed-loop check near γ = {gamma:.10e}: {last_why}"
        ),
    })
}

/// The ε-regularized plant of [`HinfOptions::regularize`]: inputs `[w; v; (ξ); u]`, outputs
/// `[z; ε·u; (ε·x); y]`, with `y = C2 x + D21 w + ε·v + D22 u` and, when `state` is set, the
/// state noise `ε·ξ` in `ẋ` and `ε·x` in `z` (these make the imaginary-axis rank conditions
/// A3/A4 hold as well: an axis zero of `(A, B2, C1, D12)` needs `u = 0` and then an
/// unobservable axis mode of `([C1; εI], A)`, which is impossible).
fn regularized_plant(p: &GeneralizedPlant, eps: f64, state: bool) -> Result<GeneralizedPlant> {
    let (nw, nz, nu, ny, nx) = (p.nw(), p.nz(), p.ncon(), p.nmeas(), p.nx());
    let nxi = if state { nx } else { 0 };
    let (nw2, nz2) = (nw + ny + nxi, nz + nu + nxi);
    let mut b = DMatrix::zeros(nx, nw2 + nu);
    b.columns_mut(0, nw).copy_from(&p.b1());
    b.columns_mut(nw2, nu).copy_from(&p.b2());
    let mut c = DMatrix::zeros(nz2 + ny, nx);
    c.rows_mut(0, nz).copy_from(&p.c1());
    c.rows_mut(nz2, ny).copy_from(&p.c2());
    let mut d = DMatrix::zeros(nz2 + ny, nw2 + nu);
    d.view_mut((0, 0), (nz, nw)).copy_from(&p.d11());
    d.view_mut((0, nw2), (nz, nu)).copy_from(&p.d12());
    d.view_mut((nz2, 0), (ny, nw)).copy_from(&p.d21());
    d.view_mut((nz2, nw2), (ny, nu)).copy_from(&p.d22());
    for i in 0..nu {
        d[(nz + i, nw2 + i)] = eps;
    }
    for i in 0..ny {
        d[(nz2 + i, nw + i)] = eps;
    }
    for i in 0..nxi {
        b[(i, nw + ny + i)] = eps;
        c[(nz + nu + i, i)] = eps;
    }
    GeneralizedPlant::new(
        StateSpace::with_time(p.a(), b, c, d, p.sys().time())?,
        ny,
        nu,
    )
}

/// `hinfsyn` on the ε-regularized plant, verified on the original one (see
/// [`HinfOptions::regularize`]). For a discrete `orig` (`p` its bilinear image) the discrete
/// plant itself is regularized, so its controller comes from the discrete formulas
/// ([`HinfOptions::discrete_formula`]) and is verified on `orig`.
fn regularized(
    p: &GeneralizedPlant,
    opts: &HinfOptions,
    eps: f64,
    orig: Option<&GeneralizedPlant>,
) -> Result<HinfSolution> {
    if !(eps.is_finite() && eps > 0.0) {
        return Err(Error::Argument {
            what: "HinfOptions::regularize".into(),
            why: format!("ε must be finite and positive, got {eps}"),
        });
    }
    let p = orig.unwrap_or(p);
    // ε on D12/D21 first; the state terms only when A3/A4 still fail (the smaller change).
    let mut aug = regularized_plant(p, eps, false)?;
    let mut state = false;
    if let Err(Error::Assumption {
        id: "A3" | "A4", ..
    }) = check_assumptions(&aug, &opts.assumptions)
    {
        aug = regularized_plant(p, eps, true)?;
        state = true;
    }
    let mut sol = hinfsyn(
        &aug,
        &HinfOptions {
            regularize: None,
            ..opts.clone()
        },
    )?;
    let k = sol.k.clone();
    let (cl, v) = verify(p, &k, sol.gamma, opts.verify_rtol)?;
    let what = if state {
        "ε·u, ε·v, ε·x, ε·ξ"
    } else {
        "ε·u, ε·v"
    };
    match v {
        Ok(norm) => {
            sol.history.push(GammaTrial {
                gamma: sol.gamma,
                accepted: true,
                why: format!(
                    "verified on the original plant (regularized with {what}, ε = {eps:e}): ‖F_l‖∞ = {norm:.10e}"
                ),
            });
            sol.k = k;
            sol.closed_loop = cl;
            sol.verified_norm = norm;
            Ok(sol)
        }
        Err(why) => Err(Error::Verification {
            why: format!("on the original plant (regularized with {what}, ε = {eps:e}): {why}"),
        }),
    }
}

/// The bilinear (Tustin) image `s = (z − 1)/(z + 1)` of a discrete plant: `robctl_lti`'s
/// `d2c(Tustin)` after relabelling the sample time to 2 (so the map does not depend on `dt`).
/// It maps the unit circle onto the imaginary axis (`z = e^{jθ}` ↔ `s = j·tan(θ/2)`) and the
/// open unit disk onto the open left half plane, so it preserves H∞ norms EXACTLY (the same
/// values are taken on the boundary) and internal stability; lower LFTs commute with it (a
/// change of the frequency variable in every transfer function).
pub(crate) fn bilinear_to_continuous(p: &GeneralizedPlant) -> Result<GeneralizedPlant> {
    let sys = p
        .sys()
        .clone()
        .relabel_time(TimeBase::discrete(2.0)?)?
        .d2c(Discretization::Tustin { prewarp: None })?;
    GeneralizedPlant::new(sys, p.nmeas(), p.ncon())
}
