//! Controller reduction watched through the closed loop: reduce `K` to each candidate order,
//! close the loop with `Kr`, and report whether it stays stable and how far the closed loop
//! moved, `‖T(K) − T(Kr)‖∞`; pick the smallest order that meets a tolerance.
//!
//! Reducing a controller open loop (small `‖K − Kr‖∞`) says little about the closed loop:
//! what matters is `T(Kr)` (Anderson & Liu 1989). This module does what MATLAB's
//! `reducespec`/`balred` workflow for controllers does by hand — a sweep over orders with the
//! closed-loop evidence for each — for any closed-loop map given as a closure (or the lower
//! LFT of a generalized plant). The frequency-weighted refinements (Enns 1984; the
//! closed-loop weights of Obinata & Anderson 2001, SLICOT `AB09ID`/`SB16AD`) reduce with
//! weights; the sweep here is unweighted reduction with an exact closed-loop check, so a
//! chosen order is always verified, whatever the reduction method.
//!
//! # References
//! - B. D. O. Anderson, Y. Liu, "Controller reduction: concepts and approaches", IEEE TAC 34
//!   (1989) 802–812.
//! - G. Obinata, B. D. O. Anderson, *Model Reduction for Control System Design*, Springer
//!   2001, ch. 5–6 (closed-loop criteria: stability of the loop with `Kr` and the
//!   closed-loop error `‖T(K) − T(Kr)‖∞`).
//! - D. Enns, "Model reduction with balanced realizations: an error bound and a frequency
//!   weighted generalization", Proc. 23rd IEEE CDC (1984) 127–132.

use robctl_lti::{StateSpace, hinfnorm};

use crate::balred::{Method, Order, balred_with};
use crate::decompose::default_alpha;
use crate::error::{Error, Result};
use crate::hankel::hankelmr_with;
use crate::hsvd::hsvd_with;

/// How the controller is reduced at each candidate order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerMethod {
    /// Balanced truncation or singular perturbation ([`crate::balred_with`]).
    Balanced(Method),
    /// Optimal Hankel-norm approximation ([`crate::hankelmr_with`]).
    Hankel,
}

/// Settings of [`reduce_controller`].
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerReductionOptions {
    /// The reduction applied to `K`.
    pub method: ControllerMethod,
    /// Candidate orders (total, unstable part of `K` included). `None`: every order from the
    /// number of unstable controller poles to `nx(K) − 1`.
    pub orders: Option<Vec<usize>>,
    /// Tolerance on `‖T(K) − T(Kr)‖∞ / ‖T(K)‖∞` for the choice of order.
    pub rel_tol: f64,
    /// Stability boundary for splitting `K` (`None`: the default of the time base).
    pub alpha: Option<f64>,
}

impl Default for ControllerReductionOptions {
    /// Hankel-norm approximation, every order, 1 % closed-loop tolerance.
    fn default() -> Self {
        ControllerReductionOptions {
            method: ControllerMethod::Hankel,
            orders: None,
            rel_tol: 1e-2,
            alpha: None,
        }
    }
}

/// The evidence for one candidate order.
#[derive(Clone, Debug)]
pub struct OrderCheck {
    /// The order asked for.
    pub requested: usize,
    /// The reduced controller `Kr` (its order can be lower than asked when `K` is not minimal
    /// or the order falls inside a cluster of equal Hankel singular values).
    pub kr: StateSpace,
    /// `‖K − Kr‖∞` (open loop), from the reduction.
    pub k_err_hinf: f64,
    /// A priori bound on `‖K − Kr‖∞` from the reduction.
    pub k_bound: f64,
    /// Whether the closed loop with `Kr` is stable.
    pub stable: bool,
    /// Spectral abscissa (continuous) or spectral radius (discrete) of the closed loop with
    /// `Kr`.
    pub max_pole: f64,
    /// `‖T(K) − T(Kr)‖∞`, `∞` when the loop with `Kr` is unstable.
    pub cl_diff_hinf: f64,
    /// `cl_diff_hinf / ‖T(K)‖∞`.
    pub cl_diff_rel: f64,
}

/// Result of [`reduce_controller`]: one [`OrderCheck`] per candidate order (ascending) and
/// the choice.
#[derive(Clone, Debug)]
pub struct ControllerReduction {
    /// The checks, by ascending requested order.
    pub checks: Vec<OrderCheck>,
    /// Index into `checks` of the smallest order whose loop is stable with
    /// `cl_diff_rel ≤ rel_tol`; `None` if no candidate qualifies.
    pub chosen: Option<usize>,
    /// `‖T(K)‖∞` of the full-order closed loop.
    pub nominal_hinf: f64,
    /// Hankel singular values of the stable part of `K` (descending).
    pub hsv: Vec<f64>,
    /// Number of unstable (or boundary) poles of `K`, kept in every `Kr`.
    pub n_unstable: usize,
}

impl ControllerReduction {
    /// The chosen check, if any.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_lti::StateSpace;
    /// use robctl_reduce::{reduce_controller, ControllerReductionOptions};
    /// // Static plant 1 and a stable controller: every order gives a stable loop.
    /// let k = StateSpace::new(dmatrix![-1.0, 0.0; 0.0, -100.0], dmatrix![1.0; 1.0],
    ///                         dmatrix![1.0, 0.01], dmatrix![0.0])?;
    /// let red = reduce_controller(&k, |kr| Ok(kr.clone()), &ControllerReductionOptions::default())?;
    /// assert_eq!(red.best().map(|c| c.requested), red.chosen.map(|i| red.checks[i].requested));
    /// # Ok::<(), robctl_reduce::Error>(())
    /// ```
    pub fn best(&self) -> Option<&OrderCheck> {
        self.chosen.and_then(|i| self.checks.get(i))
    }
}

/// Reduces the controller `k` and checks each candidate order through the closed loop
/// `T(Kr) = closed_loop(Kr)`.
///
/// Steps (Anderson & Liu 1989; Obinata & Anderson 2001, ch. 5): `T(K)` must be stable; for
/// each order `r`, `Kr` is computed by `method` (the unstable part of `K` is kept); the loop
/// `T(Kr)` is formed by `closed_loop` and its poles checked; for a stable loop
/// `‖T(K) − T(Kr)‖∞` is computed by `robctl_lti::hinfnorm` (relative tolerance 1e-10). The
/// chosen order is the smallest with a stable loop and `‖T(K) − T(Kr)‖∞ ≤ rel_tol·‖T(K)‖∞`.
///
/// # Errors
/// [`Error::Argument`] when `rel_tol` is negative or NaN, a candidate order exceeds `nx(K)`,
/// or the full-order loop `T(K)` is unstable; [`Error::Lti`] from `closed_loop` (e.g. an
/// ill-posed interconnection) or the H∞ norm; errors of the reduction.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::{FeedbackSign, StateSpace};
/// use robctl_reduce::{reduce_controller, ControllerMethod, ControllerReductionOptions, Method};
/// // Plant 1/(s − 1) and a controller 20/(s + 10) plus a fast, weak mode.
/// let g = StateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
/// let k = StateSpace::new(dmatrix![-10.0, 0.0; 0.0, -500.0], dmatrix![1.0; 1.0],
///                         dmatrix![20.0, 0.5], dmatrix![0.0])?;
/// // T = G K / (1 + G K) (complementary sensitivity).
/// let t = |kr: &StateSpace| (&g * kr)?.feedback(&StateSpace::gain(dmatrix![1.0])?,
///                                                 FeedbackSign::Negative);
/// let opts = ControllerReductionOptions {
///     method: ControllerMethod::Balanced(Method::SqrtBalanced),
///     ..Default::default()
/// };
/// let red = reduce_controller(&k, t, &opts)?;
/// // Order 0 (Kr = D = 0) cannot stabilize 1/(s − 1); order 1 does, within 1 %.
/// assert!(!red.checks[0].stable);
/// let best = red.best().unwrap();
/// assert_eq!(best.kr.nx(), 1);
/// assert!(best.stable && best.cl_diff_rel <= 1e-2);
/// # Ok::<(), robctl_reduce::Error>(())
/// ```
///
/// # References
/// Anderson & Liu (1989); Obinata & Anderson (2001).
#[doc(alias = "reducespec")]
#[doc(alias = "controller_reduction")]
pub fn reduce_controller<F>(
    k: &StateSpace,
    closed_loop: F,
    opts: &ControllerReductionOptions,
) -> Result<ControllerReduction>
where
    F: Fn(&StateSpace) -> robctl_lti::Result<StateSpace>,
{
    if opts.rel_tol.is_nan() || opts.rel_tol < 0.0 {
        return Err(Error::Argument {
            what: "rel_tol (reduce_controller)".into(),
            why: format!(
                "the closed-loop tolerance must be ≥ 0, got {}",
                opts.rel_tol
            ),
        });
    }
    let alpha = opts.alpha.unwrap_or_else(|| default_alpha(k));
    let h = hsvd_with(k, alpha)?;
    let t_full = closed_loop(k)?;
    let (stable, max_pole) = loop_stability(&t_full)?;
    if !stable {
        return Err(Error::Argument {
            what: "k (reduce_controller)".into(),
            why: format!(
                "the full-order closed loop is unstable (largest pole measure {max_pole:.3e}); \
                 there is nothing to preserve"
            ),
        });
    }
    let nominal_hinf = hinfnorm(&t_full)?.value;
    let n = k.nx();
    let mut orders = match &opts.orders {
        Some(o) => o.clone(),
        None => (h.n_unstable..n).collect(),
    };
    orders.sort_unstable();
    orders.dedup();
    if let Some(&bad) = orders.iter().find(|&&r| r > n) {
        return Err(Error::Argument {
            what: "orders (reduce_controller)".into(),
            why: format!("order {bad} exceeds the controller's order {n}"),
        });
    }
    let mut checks = Vec::with_capacity(orders.len());
    for &r in &orders {
        let red = match opts.method {
            ControllerMethod::Balanced(m) => balred_with(k, Order::Fixed(r), m, alpha)?,
            ControllerMethod::Hankel => hankelmr_with(k, Order::Fixed(r), alpha)?.reduced,
        };
        let t_red = closed_loop(&red.sys)?;
        let (stable, max_pole) = loop_stability(&t_red)?;
        let cl_diff_hinf = if stable {
            hinfnorm(&(&t_full - &t_red)?)?.value
        } else {
            f64::INFINITY
        };
        let cl_diff_rel = if nominal_hinf > 0.0 {
            cl_diff_hinf / nominal_hinf
        } else {
            cl_diff_hinf
        };
        checks.push(OrderCheck {
            requested: r,
            kr: red.sys,
            k_err_hinf: red.err_hinf,
            k_bound: red.bound,
            stable,
            max_pole,
            cl_diff_hinf,
            cl_diff_rel,
        });
    }
    let chosen = checks
        .iter()
        .position(|c| c.stable && c.cl_diff_rel <= opts.rel_tol);
    Ok(ControllerReduction {
        checks,
        chosen,
        nominal_hinf,
        hsv: h.hsv,
        n_unstable: h.n_unstable,
    })
}

/// [`reduce_controller`] for the lower LFT `T(K) = F_l(P, K)` of a generalized plant `P`:
/// `K`'s outputs drive the last `k.ny()` inputs of `P` (the controls, `ncon`), and the last
/// `k.nu()` outputs of `P` (the measurements, `nmeas`) drive `K` ([`StateSpace::lft`]).
///
/// # Errors
/// As [`reduce_controller`]; [`Error::Lti`] when `P` and `K` do not fit or the LFT is
/// ill-posed.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_reduce::{reduce_controller_lft, ControllerMethod, ControllerReductionOptions, Method};
/// // P = [0 1; 1 −G] with G = 1/(s + 1): F_l(P, K) = K / (1 + G K).
/// let p = StateSpace::new(dmatrix![-1.0], dmatrix![0.0, 1.0], dmatrix![0.0; -1.0],
///                         dmatrix![0.0, 1.0; 1.0, 0.0])?;
/// let k = StateSpace::new(dmatrix![-2.0, 0.0; 0.0, -300.0], dmatrix![1.0; 1.0],
///                         dmatrix![3.0, 0.2], dmatrix![0.5])?;
/// let opts = ControllerReductionOptions {
///     method: ControllerMethod::Balanced(Method::SingularPerturbation),
///     ..Default::default()
/// };
/// let red = reduce_controller_lft(&p, &k, &opts)?;
/// let best = red.best().unwrap();
/// assert!(best.stable && best.kr.nx() < k.nx());
/// # Ok::<(), robctl_reduce::Error>(())
/// ```
///
/// # References
/// As [`reduce_controller`].
pub fn reduce_controller_lft(
    p: &StateSpace,
    k: &StateSpace,
    opts: &ControllerReductionOptions,
) -> Result<ControllerReduction> {
    reduce_controller(k, |kr| p.lft(kr), opts)
}

/// (stable, spectral abscissa or radius) of a closed loop.
fn loop_stability(t: &StateSpace) -> Result<(bool, f64)> {
    let poles = t.poles()?;
    let time = t.time();
    let stable = poles.iter().all(|&p| time.is_stable_pole(p));
    let measure = |p: &robctl_lti::Complex64| {
        if time.is_discrete() { p.norm() } else { p.re }
    };
    let max_pole = poles.iter().map(measure).fold(f64::NEG_INFINITY, f64::max);
    Ok((stable, max_pole))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;
    use robctl_lti::{Complex64, FeedbackSign};

    fn plant() -> StateSpace {
        StateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap()
    }

    fn t_of(g: &StateSpace) -> impl Fn(&StateSpace) -> robctl_lti::Result<StateSpace> + '_ {
        move |kr| (g * kr)?.feedback(&StateSpace::gain(dmatrix![1.0])?, FeedbackSign::Negative)
    }

    #[test]
    fn sweep_reports_each_order_and_full_order_is_exact() {
        let g = plant();
        let k = StateSpace::new(
            dmatrix![-10.0, 0.0, 0.0; 0.0, -60.0, 0.0; 0.0, 0.0, -900.0],
            dmatrix![1.0; 1.0; 1.0],
            dmatrix![20.0, 3.0, 1.0],
            dmatrix![0.0],
        )
        .unwrap();
        let opts = ControllerReductionOptions {
            method: ControllerMethod::Balanced(Method::SqrtBalanced),
            orders: Some(vec![0, 1, 2, 3]),
            ..Default::default()
        };
        let red = reduce_controller(&k, t_of(&g), &opts).unwrap();
        assert_eq!(red.checks.len(), 4);
        assert!(!red.checks[0].stable && red.checks[0].cl_diff_hinf.is_infinite());
        let full = &red.checks[3];
        assert!(full.stable && full.cl_diff_hinf <= 1e-9 * red.nominal_hinf);
        // The reported closed-loop difference is an H∞ norm: no frequency exceeds it.
        let t_full = t_of(&g)(&k).unwrap();
        for c in red.checks.iter().filter(|c| c.stable) {
            let t_r = t_of(&g)(&c.kr).unwrap();
            for w in [0.1, 1.0, 10.0, 100.0] {
                let s = Complex64::new(0.0, w);
                let d = (t_full.evalfr(s).unwrap() - t_r.evalfr(s).unwrap()).norm();
                assert!(d <= c.cl_diff_hinf * (1.0 + 1e-8) + 1e-14);
            }
        }
        let best = red.best().unwrap();
        assert!(best.cl_diff_rel <= opts.rel_tol);
        assert!(
            red.checks[..red.chosen.unwrap()]
                .iter()
                .all(|c| !c.stable || c.cl_diff_rel > opts.rel_tol)
        );
    }

    #[test]
    fn unstable_nominal_loop_and_bad_tolerance_are_rejected() {
        let g = plant();
        // K = 0.5/(s + 10): 1 + G K has a root in the right half plane.
        let k =
            StateSpace::new(dmatrix![-10.0], dmatrix![1.0], dmatrix![0.5], dmatrix![0.0]).unwrap();
        let opts = ControllerReductionOptions::default();
        assert!(matches!(
            reduce_controller(&k, t_of(&g), &opts),
            Err(Error::Argument { .. })
        ));
        let bad = ControllerReductionOptions {
            rel_tol: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            reduce_controller(&k, t_of(&g), &bad),
            Err(Error::Argument { .. })
        ));
    }
}
