//! The mixed-sensitivity generalized plant (`augw`) and its H∞ design (`mixsyn`).
//!
//! # Reference
//! - S. Skogestad, I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed. (2005), §3.8
//!   and §9.3.6: the S/KS/T problem `min ‖[W₁S; W₂KS; W₃T]‖∞`, `S = (I + GK)⁻¹`, `T = GKS`.
//! - MATLAB Robust Control Toolbox `augw`/`mixsyn` (the same partition and signs).
//!
//! With `e = w − G u` the tracking error that the controller sees, the plant is
//! ```text
//!     [z₁]   [W₁  −W₁G] [w]
//!     [z₂] = [ 0    W₂] [u]
//!     [z₃]   [ 0   W₃G]
//!     [ e]   [ I    −G]
//! ```
//! and `u = K e` closes it to `[W₁S; W₂KS; W₃T]`. The realization keeps `G`'s states once
//! (they drive `W₁` and `W₃` both), so its order is `n_G + n_W₁ + n_W₂ + n_W₃`.

use crate::error::{Error, Result};
use crate::hinfsyn::{HinfOptions, HinfSolution, hinfsyn};
use crate::plant::GeneralizedPlant;
use nalgebra::DMatrix;
use robctl_lti::StateSpace;

/// The S/KS/T generalized plant `P` of `G` with the weights `W₁` (on `S`, `ny` inputs), `W₂`
/// (on `KS`, `nu` inputs) and `W₃` (on `T`, `ny` inputs); an absent weight drops its output
/// block, as in MATLAB `augw(G, W1, W2, W3)` with `[]`.
///
/// Inputs `[w; u]` (`ny + nu`), outputs `[z₁; z₂; z₃; e]`, partitioned as `nmeas = ny`,
/// `ncon = nu`.
///
/// # Errors
/// [`Error::Argument`] if no weight is given or a weight's time base differs from `G`'s;
/// [`Error::Dimension`] if a weight's input count does not match the signal it weighs.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::augw;
/// use robctl_lti::{Complex64, StateSpace};
/// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
/// let w1 = StateSpace::gain(dmatrix![2.0])?;
/// let p = augw(&g, Some(&w1), None, None)?;
/// assert_eq!((p.nmeas(), p.ncon()), (1, 1));
/// // z₁ = W₁(w − G u): at s = j, from u the gain is −2/(1 + j).
/// let s = Complex64::new(0.0, 1.0);
/// assert!((p.sys().evalfr(s)?[(0, 1)] + 2.0 / (s + 1.0)).norm() < 1e-15);
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
pub fn augw(
    g: &StateSpace,
    w1: Option<&StateSpace>,
    w2: Option<&StateSpace>,
    w3: Option<&StateSpace>,
) -> Result<GeneralizedPlant> {
    let (ny, nu) = (g.ny(), g.nu());
    if w1.is_none() && w2.is_none() && w3.is_none() {
        return Err(Error::Argument {
            what: "augw weights".into(),
            why: "at least one of W1, W2, W3 is needed (the plant would have no z)".into(),
        });
    }
    for (name, w, inputs) in [("W1", w1, ny), ("W2", w2, nu), ("W3", w3, ny)] {
        let Some(w) = w else { continue };
        if w.nu() != inputs {
            return Err(Error::Dimension {
                what: format!("augw: inputs of {name}"),
                expected: format!("{inputs} ({})", if name == "W2" { "nu" } else { "ny" }),
                found: w.nu().to_string(),
            });
        }
        if w.time() != g.time() {
            return Err(Error::Argument {
                what: format!("augw: {name}"),
                why: format!(
                    "its time base {:?} differs from G's {:?}",
                    w.time(),
                    g.time()
                ),
            });
        }
    }
    let (ag, bg, cg, dg) = g.matrices();
    // An absent weight is an empty block: no states, no outputs.
    let parts = |w: Option<&StateSpace>, m: usize| match w {
        Some(w) => {
            let (a, b, c, d) = w.matrices();
            (a.clone(), b.clone(), c.clone(), d.clone())
        }
        None => (
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
        ),
    };
    let (a1, b1, c1, d1) = &parts(w1, ny);
    let (a2, b2, c2, d2) = &parts(w2, nu);
    let (a3, b3, c3, d3) = &parts(w3, ny);
    let (n0, n1, n2, n3) = (ag.nrows(), a1.nrows(), a2.nrows(), a3.nrows());
    let (p1, p2, p3) = (d1.nrows(), d2.nrows(), d3.nrows());
    let nx = n0 + n1 + n2 + n3;
    let (o1, o2, o3) = (n0, n0 + n1, n0 + n1 + n2);
    let (nin, nout) = (ny + nu, p1 + p2 + p3 + ny);
    let (r2, r3, re) = (p1, p1 + p2, p1 + p2 + p3);

    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DMatrix::zeros(nx, nin);
    let mut c = DMatrix::zeros(nout, nx);
    let mut d = DMatrix::zeros(nout, nin);
    // ẋ_G = A_G x_G + B_G u
    a.view_mut((0, 0), (n0, n0)).copy_from(ag);
    b.view_mut((0, ny), (n0, nu)).copy_from(bg);
    // ẋ₁ = A₁x₁ + B₁(w − C_G x_G − D_G u)
    a.view_mut((o1, 0), (n1, n0)).copy_from(&(-(b1 * cg)));
    a.view_mut((o1, o1), (n1, n1)).copy_from(a1);
    b.view_mut((o1, 0), (n1, ny)).copy_from(b1);
    b.view_mut((o1, ny), (n1, nu)).copy_from(&(-(b1 * dg)));
    // ẋ₂ = A₂x₂ + B₂u
    a.view_mut((o2, o2), (n2, n2)).copy_from(a2);
    b.view_mut((o2, ny), (n2, nu)).copy_from(b2);
    // ẋ₃ = A₃x₃ + B₃(C_G x_G + D_G u)
    a.view_mut((o3, 0), (n3, n0)).copy_from(&(b3 * cg));
    a.view_mut((o3, o3), (n3, n3)).copy_from(a3);
    b.view_mut((o3, ny), (n3, nu)).copy_from(&(b3 * dg));
    // z₁ = C₁x₁ + D₁(w − C_G x_G − D_G u)
    c.view_mut((0, 0), (p1, n0)).copy_from(&(-(d1 * cg)));
    c.view_mut((0, o1), (p1, n1)).copy_from(c1);
    d.view_mut((0, 0), (p1, ny)).copy_from(d1);
    d.view_mut((0, ny), (p1, nu)).copy_from(&(-(d1 * dg)));
    // z₂ = C₂x₂ + D₂u
    c.view_mut((r2, o2), (p2, n2)).copy_from(c2);
    d.view_mut((r2, ny), (p2, nu)).copy_from(d2);
    // z₃ = C₃x₃ + D₃(C_G x_G + D_G u)
    c.view_mut((r3, 0), (p3, n0)).copy_from(&(d3 * cg));
    c.view_mut((r3, o3), (p3, n3)).copy_from(c3);
    d.view_mut((r3, ny), (p3, nu)).copy_from(&(d3 * dg));
    // e = w − C_G x_G − D_G u
    c.view_mut((re, 0), (ny, n0)).copy_from(&(-cg));
    d.view_mut((re, 0), (ny, ny)).fill_with_identity();
    d.view_mut((re, ny), (ny, nu)).copy_from(&(-dg));

    let sys = StateSpace::with_time(a, b, c, d, g.time())?;
    GeneralizedPlant::new(sys, ny, nu)
}

/// H∞ mixed-sensitivity design: [`hinfsyn`] on [`augw`]`(G, W₁, W₂, W₃)`, so that
/// `‖[W₁S; W₂KS; W₃T]‖∞ ≤ γ` for the returned `K` (verified, as every `hinfsyn` result), with
/// `u = K e` and `e = r − y` (MATLAB `mixsyn`).
///
/// # Errors
/// As [`augw`] and [`hinfsyn`] (an `Error::Assumption` names the failed assumption: `W₂`
/// without a direct feedthrough, say, makes D12 rank-deficient).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_hinf::{HinfOptions, mixsyn};
/// use robctl_lti::{StateSpace, hinfnorm};
/// // G = 1/(s + 1); W₁ = 0.5/(s + 0.01) (integral-like tracking), W₂ = 0.1 (control effort).
/// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
/// let w1 = StateSpace::new(dmatrix![-0.01], dmatrix![1.0], dmatrix![0.5], dmatrix![0.0])?;
/// let w2 = StateSpace::gain(dmatrix![0.1])?;
/// let sol = mixsyn(&g, Some(&w1), Some(&w2), None, &HinfOptions::default())?;
/// assert!(sol.closed_loop.is_stable()?);
/// assert!(hinfnorm(&sol.closed_loop)?.value <= sol.gamma * (1.0 + 1e-4));
/// # Ok::<(), robctl_hinf::Error>(())
/// ```
pub fn mixsyn(
    g: &StateSpace,
    w1: Option<&StateSpace>,
    w2: Option<&StateSpace>,
    w3: Option<&StateSpace>,
    opts: &HinfOptions,
) -> Result<HinfSolution> {
    hinfsyn(&augw(g, w1, w2, w3)?, opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;
    use num_complex::Complex64;
    use robctl_lti::{FeedbackSign, vstack};

    fn ss(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> StateSpace {
        StateSpace::new(a, b, c, d).expect("model")
    }

    /// A 2×2 plant with D ≠ 0 and dynamic weights on all three channels.
    fn case() -> (StateSpace, StateSpace, StateSpace, StateSpace) {
        let g = ss(
            dmatrix![-1.0, 0.5, 0.0; 0.0, -2.0, 1.0; 0.3, 0.0, -0.5],
            dmatrix![1.0, 0.0; 0.0, 1.0; 0.5, -0.2],
            dmatrix![1.0, 0.0, 1.0; 0.0, 1.0, -1.0],
            dmatrix![0.1, 0.0; 0.2, 0.3],
        );
        let w1 = ss(
            dmatrix![-0.1, 0.0; 0.0, -0.2],
            dmatrix![1.0, 0.0; 0.0, 1.0],
            dmatrix![0.5, 0.0; 0.0, 0.4],
            dmatrix![0.05, 0.0; 0.0, 0.05],
        );
        let w2 = ss(
            dmatrix![-10.0],
            dmatrix![1.0, 1.0],
            dmatrix![1.0; 0.0],
            dmatrix![0.1, 0.0; 0.0, 0.1],
        );
        let w3 = ss(
            dmatrix![-5.0],
            dmatrix![1.0, -1.0],
            dmatrix![2.0; 1.0],
            dmatrix![0.2, 0.0; 0.0, 0.1],
        );
        (g, w1, w2, w3)
    }

    /// `[W₁S; W₂KS; W₃T]` of the unity loop `u = K e`, built by feedback and series only
    /// (independent of `augw`), and `S = (I + GK)⁻¹` itself.
    fn weighted_sensitivities(
        g: &StateSpace,
        k: &StateSpace,
        w: [&StateSpace; 3],
    ) -> (StateSpace, StateSpace) {
        let eye = StateSpace::gain(DMatrix::identity(g.ny(), g.ny())).expect("I");
        let s_map = eye
            .feedback(&k.series(g).expect("GK"), FeedbackSign::Negative)
            .expect("S");
        let ks = s_map.series(k).expect("KS");
        let t = ks.series(g).expect("T");
        let m = vstack(&[
            &s_map.series(w[0]).expect("W1 S"),
            &ks.series(w[1]).expect("W2 KS"),
            &t.series(w[2]).expect("W3 T"),
        ])
        .expect("stack");
        (m, s_map)
    }

    /// Against the block formula evaluated pointwise from the factors' own responses:
    /// `P(s) = [W₁, −W₁G; 0, W₂; 0, W₃G; I, −G]`.
    #[test]
    fn response_is_the_block_formula() {
        let (g, w1, w2, w3) = case();
        let p = augw(&g, Some(&w1), Some(&w2), Some(&w3)).expect("augw");
        assert_eq!(p.sys().nx(), 3 + 2 + 1 + 1);
        assert_eq!((p.nmeas(), p.ncon()), (2, 2));
        for w in [0.0, 0.3, 2.0, 40.0] {
            let s = Complex64::new(0.0, w);
            let f = |m: &StateSpace| m.evalfr(s).expect("evalfr");
            let (gs, w1s, w2s, w3s) = (f(&g), f(&w1), f(&w2), f(&w3));
            let got = f(p.sys());
            let mut want = DMatrix::<Complex64>::zeros(8, 4);
            want.view_mut((0, 0), (2, 2)).copy_from(&w1s);
            want.view_mut((0, 2), (2, 2)).copy_from(&(-(&w1s * &gs)));
            want.view_mut((2, 2), (2, 2)).copy_from(&w2s);
            want.view_mut((4, 2), (2, 2)).copy_from(&(&w3s * &gs));
            want.view_mut((6, 0), (2, 2)).fill_with_identity();
            want.view_mut((6, 2), (2, 2)).copy_from(&(-&gs));
            let err = (&got - &want).norm() / want.norm();
            assert!(err < 1e-13, "ω = {w}: relative error {err:e}");
        }
    }

    /// Closing `u = K e` gives `[W₁S; W₂KS; W₃T]`, built independently with feedback and series.
    #[test]
    fn closed_loop_is_the_weighted_sensitivities() {
        let (g, w1, w2, w3) = case();
        let p = augw(&g, Some(&w1), Some(&w2), Some(&w3)).expect("augw");
        let k = ss(
            dmatrix![-3.0],
            dmatrix![1.0, 0.5],
            dmatrix![0.4; -0.2],
            dmatrix![0.5, 0.1; 0.0, 0.3],
        );
        let cl = p.sys().lft(&k).expect("lft");
        let (want, _) = weighted_sensitivities(&g, &k, [&w1, &w2, &w3]);
        for w in [0.0, 0.7, 5.0] {
            let s = Complex64::new(0.0, w);
            let (a, b) = (cl.evalfr(s).expect("cl"), want.evalfr(s).expect("want"));
            let err = (&a - &b).norm() / b.norm();
            assert!(err < 1e-12, "ω = {w}: relative error {err:e}");
        }
    }

    #[test]
    fn absent_weights_drop_their_outputs_and_bad_weights_are_named() {
        let (g, w1, w2, _) = case();
        let p = augw(&g, None, Some(&w2), None).expect("augw");
        assert_eq!(p.sys().ny(), 2 + 2);
        assert_eq!(p.sys().nx(), 3 + 1);
        assert!(matches!(
            augw(&g, None, None, None),
            Err(Error::Argument { .. })
        ));
        let bad = StateSpace::gain(dmatrix![1.0]).expect("1×1");
        let e = augw(&g, Some(&bad), None, None).expect_err("W1 has 1 input, G has 2 outputs");
        assert!(e.to_string().contains("W1"), "{e}");
        let wd = StateSpace::new_discrete(
            dmatrix![0.5],
            dmatrix![1.0, 0.0],
            dmatrix![1.0; 1.0],
            dmatrix![0.0, 0.0; 0.0, 0.0],
            0.1,
        )
        .expect("discrete");
        let e = augw(&g, Some(&w1), Some(&wd), None).expect_err("time bases differ");
        assert!(e.to_string().contains("time base"), "{e}");
    }

    /// The design meets its own bound on the independently built `[W₁S; W₂KS; W₃T]`.
    #[test]
    fn mixsyn_meets_gamma_on_the_weighted_sensitivities() {
        let (g, w1, w2, w3) = case();
        let sol =
            mixsyn(&g, Some(&w1), Some(&w2), Some(&w3), &HinfOptions::default()).expect("mixsyn");
        let (m, s_map) = weighted_sensitivities(&g, &sol.k, [&w1, &w2, &w3]);
        assert!(
            s_map.is_stable().expect("poles"),
            "S unstable: K does not stabilize G"
        );
        let norm = robctl_lti::hinfnorm(&m).expect("norm").value;
        assert!(
            norm <= sol.gamma * (1.0 + 1e-4),
            "‖[W1S; W2KS; W3T]‖ = {norm} > γ = {}",
            sol.gamma
        );
    }
}
