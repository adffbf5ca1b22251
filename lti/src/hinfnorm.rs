//! The H∞ (L∞) norm `‖G‖∞ = sup_ω σ̄(G(jω))` and the frequency of the peak.
//!
//! # Reference
//! \[1\] N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H∞-norm of a transfer
//!     function matrix", Systems & Control Letters 14 (1990) 287–293.
//! \[2\] S. Boyd, V. Balakrishnan, "A regularity result for the singular values of a transfer
//!     matrix and a quadratically convergent algorithm for computing its L∞-norm", Systems &
//!     Control Letters 15 (1990) 1–7.
//! \[3\] S. Boyd, V. Balakrishnan, P. Kabamba, "A bisection method for computing the H∞ norm of
//!     a transfer matrix and related problems", Math. Control Signals Systems 2 (1989) 207–219.
//! \[4\] SLICOT AB13DD (the peer of the reference cases).
//! \[5\] C. F. Van Loan, "A symplectic method for approximating all the eigenvalues of a
//!     Hamiltonian matrix", Linear Algebra Appl. 61 (1984) 233–251.
//!
//! # Method (Section 3 of \[1\])
//! 1. A lower bound `γ_lb = max σ̄(G(jω))` over test frequencies: `ω = 0`, `ω = ∞` (`σ̄(D)`),
//!    the natural frequencies `|λ|` and `Im λ` of the most lightly damped poles (\[1\],
//!    step 1, which takes one such pole; more cost little after the Hessenberg reduction) and
//!    a coarse logarithmic grid spanning the pole magnitudes.
//! 2. For `γ = (1 + 2·rtol)·γ_lb`, the eigenvalues `jω_i` of the Hamiltonian `H(γ)` on the
//!    imaginary axis are the frequencies where some singular value of `G` equals `γ` (\[3\],
//!    Theorem 1). None: `γ_lb ≤ ‖G‖∞ ≤ γ`, stop.
//! 3. Otherwise evaluate `σ̄` at the midpoints of consecutive `ω_i` (\[1\], step 3; \[2\] shows
//!    the iteration converges quadratically; we take both the arithmetic and the geometric
//!    mean), raise `γ_lb` to the largest value and repeat.
//!
//! Every frequency proposed by the Hamiltonian is verified by evaluating `σ̄(G)` (Hessenberg
//! solves, [`eval`]), so the returned value is always an attained `σ̄(G(jω))`: a lower bound,
//! within the relative tolerance of the upper bound certified by step 2.
//!
//! The eigenvalues of `H(γ)` (step 2) come from Van Loan's square-reduced method \[5\]: the
//! QR iteration of order `n` on the Paige–Van Loan form of `H²`, instead of order `2n` on `H`,
//! about twice as fast. Squaring costs accuracy near `λ = 0` and near double eigenvalues
//! (absolute error `O(nε‖H‖²)` in `λ²`), so its test flags every eigenvalue that may be on the
//! axis within that error. When all flagged frequencies prove false (σ̄ below the level between
//! them, which happens at the last level just above a peak), the eigenvalues of `H` itself near
//! them are computed by shifted inverse iteration with a verified residual, and decide. Where
//! many poles crowd that error's reach (stiff or wide-band models) or a refinement does not
//! converge, the dense eigenvalues of `H` are used, as they always are for `n = 1`.
//!
//! Discrete time: the bilinear map `z = (1 + s)/(1 − s)` sends the unit circle onto the
//! imaginary axis, `z = e^{jθ} ↔ s = j·tan(θ/2)`, and preserves `sup σ̄` exactly; the
//! continuous realization is `A_c = (I + A)⁻¹(A − I)`, `B_c = √2 (I + A)⁻¹B`,
//! `C_c = √2 C (I + A)⁻¹`, `D_c = D − C (I + A)⁻¹B` (a pole at `z = −1` is on the unit circle
//! and rejected before). The Hamiltonian of `(A_c, B_c, C_c, D_c)` only proposes frequencies
//! `θ = 2·atan(ω_c)`; all values are evaluated on the original discrete model at `e^{jθ}`.

mod eval;
mod hamiltonian;

use crate::error::{Error, Result, fmt_complex};
use crate::statespace::StateSpace;
use eval::HessenbergEval;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// The result of [`hinfnorm`]: the norm, where it is attained, and the evidence.
#[derive(Debug, Clone, PartialEq)]
pub struct HinfNorm {
    /// `‖G‖∞` (L∞ norm for an unstable model): the largest `σ̄(G)` found, attained at
    /// `peak_freq` and evaluated there directly.
    pub value: f64,
    /// Frequency of the peak in rad/s, `∞` when the supremum is the limit `σ̄(D)` at infinite
    /// frequency (continuous time). For a static gain (no states) `0`. Discrete: in
    /// `[0, π/dt]`.
    pub peak_freq: f64,
    /// A certified upper bound: the level `γ = (1 + 2·rtol)·value` at which the Hamiltonian
    /// had no verified imaginary-axis eigenvalue (equals `value` for a static gain, and for
    /// `G ≡ 0`, which is proved by `G` vanishing at `n` extra points).
    pub upper_bound: f64,
    /// Number of Hamiltonian eigenvalue problems solved (a refinement of a few eigenvalues
    /// by inverse iteration, see the module documentation, is not counted).
    pub iterations: usize,
    /// The relative tolerance used.
    pub rtol: f64,
}

/// Default relative tolerance of [`hinfnorm`].
pub const HINFNORM_RTOL: f64 = 1e-10;

/// The H∞ norm of `sys` (the L∞ norm `sup_ω σ̄(G(jω))` if it is unstable) and the peak
/// frequency, to relative tolerance [`HINFNORM_RTOL`] = 1e-10; see [`hinfnorm_with`].
///
/// Bruinsma–Steinbuch \[1\] / Boyd–Balakrishnan \[2\] level-set iteration on the Hamiltonian
/// (general `D`), continuous or discrete time (bilinear map, see the module documentation).
///
/// # Errors
/// [`Error::Unstable`] naming the pole when `sys` has a pole on the imaginary axis (unit circle
/// in discrete time): the norm is infinite there (MATLAB returns `Inf`; we say why);
/// [`Error::NoConvergence`] if an eigenvalue problem fails or the iteration does not settle.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // G(s) = 1/(s² + 2ζs + 1), ζ = 0.05: ‖G‖∞ = 1/(2ζ√(1−ζ²)) at ω = √(1−2ζ²).
/// let z: f64 = 0.05;
/// let g = robctl_lti::StateSpace::new(dmatrix![0.0, 1.0; -1.0, -2.0 * z],
///                                     dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], dmatrix![0.0])?;
/// let h = robctl_lti::hinfnorm(&g)?;
/// let exact = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
/// assert!((h.value - exact).abs() <= 1e-9 * exact);
/// assert!((h.peak_freq - (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-4);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
///
/// # References
/// \[1\] N. A. Bruinsma, M. Steinbuch, Systems & Control Letters 14 (1990) 287–293.
/// \[2\] S. Boyd, V. Balakrishnan, Systems & Control Letters 15 (1990) 1–7.
#[doc(alias = "norm_inf")]
#[doc(alias = "linfnorm")]
#[doc(alias = "AB13DD")]
pub fn hinfnorm(sys: &StateSpace) -> Result<HinfNorm> {
    hinfnorm_with(sys, HINFNORM_RTOL)
}

/// [`hinfnorm`] with relative tolerance `rtol`: on return
/// `value ≤ ‖G‖∞ ≤ upper_bound = (1 + 2·rtol)·value`.
///
/// # Errors
/// [`Error::Argument`] when `rtol` is not in `[1e-14, 0.1]`; otherwise as [`hinfnorm`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// // G(s) = 2 + 1/(s + 1) peaks at DC with value 3.
/// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0],
///                                     dmatrix![2.0])?;
/// let h = robctl_lti::hinfnorm_with(&g, 1e-6)?;
/// assert!((h.value - 3.0).abs() < 1e-12 && h.peak_freq == 0.0);
/// assert!(h.upper_bound >= h.value);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
pub fn hinfnorm_with(sys: &StateSpace, rtol: f64) -> Result<HinfNorm> {
    level_set(sys, rtol, Route::Squared)
}

/// How the level-set test finds the imaginary eigenvalues of the Hamiltonian.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Route {
    /// Van Loan's squared method where it resolves them (see [`SQUARED_MIN_ORDER`]), the
    /// dense eigenvalues otherwise.
    Squared,
    /// The dense eigenvalues of the `2n×2n` Hamiltonian throughout (kept to test the other
    /// route against).
    #[cfg_attr(not(test), allow(dead_code))]
    Dense,
}

/// [`hinfnorm_with`] on the given route.
fn level_set(sys: &StateSpace, rtol: f64, route: Route) -> Result<HinfNorm> {
    if !(1e-14..=0.1).contains(&rtol) {
        return Err(Error::Argument {
            what: "rtol (hinfnorm)".into(),
            why: format!("the relative tolerance must be in [1e-14, 0.1], got {rtol}"),
        });
    }
    let ev = HessenbergEval::new(sys);
    let n = sys.nx();
    if n == 0 {
        let v = eval::sigma_max_real(sys.d())?;
        return Ok(HinfNorm {
            value: v,
            peak_freq: 0.0,
            upper_bound: v,
            iterations: 0,
            rtol,
        });
    }
    let dt = sys.time().dt();
    let poles = ev.poles()?;
    check_no_boundary_poles(sys, &poles)?;

    // The continuous-time realization whose Hamiltonian proposes the frequencies, and its
    // poles (the bilinear map sends p to (p − 1)/(p + 1)).
    let poles_c: Vec<Complex64> = match dt {
        None => poles.clone(),
        Some(_) => poles.iter().map(|&p| (p - 1.0) / (p + 1.0)).collect(),
    };
    let (ac, bc, cc, dc) = match dt {
        None => {
            let (a, b, c, d) = sys.matrices();
            (a.clone(), b.clone(), c.clone(), d.clone())
        }
        Some(_) => bilinear_to_continuous(sys)?,
    };
    // Frequencies are handled in the model's own variable (ω rad/s, or θ = ω·dt rad); the
    // Hamiltonian's ω_c maps to θ = 2·atan(ω_c).
    let to_w = |theta: f64| dt.map_or(theta, |dt| theta / dt);
    let sigma_at = |x: f64| ev.sigma_max(to_w(x));

    // Step 1: test frequencies.
    let mut tests: Vec<f64> = vec![0.0];
    match dt {
        None => tests.push(f64::INFINITY),
        Some(_) => tests.push(std::f64::consts::PI),
    }
    tests.extend(pole_test_frequencies(&poles, dt.is_some()));
    tests.extend(coarse_grid(&poles, dt.is_some()));
    let (mut gamma_lb, mut x_peak) = (0.0f64, 0.0f64);
    for &x in &tests {
        let s = sigma_at(x)?;
        if s > gamma_lb {
            gamma_lb = s;
            x_peak = x;
        }
    }
    if gamma_lb == 0.0 {
        // G vanished at every test point. G − D = N(s)/det(sI − A) with deg N < n, so if G
        // also vanishes at n further distinct points (none a pole), N ≡ 0 and G ≡ 0.
        let scale = 1.0 + sys.a().norm();
        let mut all_zero = true;
        for k in 0..n {
            let x = match dt {
                None => scale * (k as f64 + 1.0) / n as f64,
                Some(_) => std::f64::consts::PI * (k as f64 + 0.5) / (n as f64 + 1.0),
            };
            let s = sigma_at(x)?;
            if s > gamma_lb {
                gamma_lb = s;
                x_peak = x;
            }
            all_zero &= s == 0.0;
        }
        if all_zero {
            return Ok(HinfNorm {
                value: 0.0,
                peak_freq: 0.0,
                upper_bound: 0.0,
                iterations: 0,
                rtol,
            });
        }
    }

    // Steps 2–3: the level-set iteration.
    let sigma_dc = eval::sigma_max_real(&dc)?;
    const MAX_ITER: usize = 100;
    let mut iterations = 0;
    let mut dense_only = false;
    let upper_bound = loop {
        if iterations >= MAX_ITER {
            return Err(Error::NoConvergence {
                routine: "hinfnorm (Bruinsma–Steinbuch level-set iteration)".into(),
                iterations,
            });
        }
        iterations += 1;
        // γ must exceed σ̄(D_c) for R and S to be definite. In discrete time D_c = G(−1) is
        // formed through (I + A)⁻¹ and may differ from the σ̄ evaluated at θ = π by rounding,
        // so the level is kept a little above σ̄(D_c) itself.
        let gamma = ((1.0 + 2.0 * rtol) * gamma_lb.max(f64::MIN_POSITIVE))
            .max((1.0 + 4.0 * rtol) * sigma_dc);
        let h = hamiltonian::Blocks::new(&ac, &bc, &cc, &dc, gamma)?;
        // The peak so far as a Hamiltonian frequency (θ = 2·atan ω_c in discrete time).
        let wc = match dt {
            None => x_peak.is_finite().then_some(x_peak),
            Some(_) => (x_peak < std::f64::consts::PI).then(|| (0.5 * x_peak).tan()),
        };
        let squared = if n >= SQUARED_MIN_ORDER
            && !dense_only
            && route == Route::Squared
            && h.squared_resolves(&poles_c, wc)
        {
            hamiltonian::SquaredTest::new(&h)
        } else {
            None
        };
        let mut xs = match &squared {
            Some(t) => t.candidates(),
            None => hamiltonian::axis_frequencies(&h.full())?,
        };
        let mut best = best_midpoint(&mut xs, dt.is_some(), &sigma_at)?;
        if let Some(t) = squared.filter(|_| !xs.is_empty() && best.0 <= gamma) {
            // Every candidate of the squared route was false: the eigenvalues of H itself
            // near them decide (the refinement), or, should that fail, all of them (the
            // dense route, here and in the iterations left).
            xs = match t.refine(&h) {
                Some(xs) => xs,
                None => {
                    dense_only = true;
                    iterations += 1;
                    hamiltonian::axis_frequencies(&h.full())?
                }
            };
            best = best_midpoint(&mut xs, dt.is_some(), &sigma_at)?;
        }
        if xs.is_empty() {
            break gamma;
        }
        if best.0 > gamma_lb {
            gamma_lb = best.0;
            x_peak = best.1;
        }
        if best.0 <= gamma {
            // No candidate interval is above the level: the proposed crossings were rounding
            // artefacts of eigenvalues near the axis, and γ is an upper bound to the accuracy
            // of the eigenvalue test.
            break gamma;
        }
    };
    Ok(HinfNorm {
        value: gamma_lb,
        peak_freq: to_w(x_peak),
        upper_bound,
        iterations,
        rtol,
    })
}

/// From this order on, the Hamiltonian's imaginary eigenvalues come from Van Loan's
/// square-reduced method where it resolves them (`crate::linalg::hamiltonian_sq`); at n = 1
/// the dense problem is 2×2 and there is nothing to gain. Measured per `hinfnorm` call
/// against the dense route (AMD EPYC, 2026-12-24, 600 models with n = 1–40, five calls each):
/// 0.6× the time on random stable and unstable models, 1.04–1.06× on stiff and wide-band ones
/// (the squared attempt before the fallback); the peers' problems n = 50 2.5 → 1.4 ms and
/// n = 100 14.2 → 8.6 ms.
const SQUARED_MIN_ORDER: usize = 2;

/// Step 3 of the module documentation: `σ̄` at the midpoints of consecutive crossings `xs`
/// (Hamiltonian frequencies, mapped to `θ` in discrete time) and the largest value with its
/// frequency; `(−∞, 0)` when `xs` is empty.
///
/// A wide interval reaching far above the peak (σ̄ tends to σ̄(D) like 1/ω², so the upper
/// crossing of a level just above σ̄(D) is far out and computed inaccurately) can put the
/// arithmetic mean where σ̄ is barely above γ; the geometric mean is then the informative
/// point, so both are evaluated.
fn best_midpoint(
    xs: &mut [f64],
    discrete: bool,
    sigma_at: &impl Fn(f64) -> Result<f64>,
) -> Result<(f64, f64)> {
    if discrete {
        for w in xs.iter_mut() {
            *w = 2.0 * w.atan();
        }
    }
    let mut mids: Vec<f64> = Vec::with_capacity(2 * xs.len());
    if xs.len() == 1 {
        mids.push(xs[0]);
    }
    for p in xs.windows(2) {
        mids.push(0.5 * (p[0] + p[1]));
        if p[0] > 0.0 {
            mids.push((p[0] * p[1]).sqrt());
        }
    }
    let mut best = (f64::NEG_INFINITY, 0.0);
    for &x in &mids {
        let s = sigma_at(x)?;
        if s > best.0 {
            best = (s, x);
        }
    }
    Ok(best)
}

/// Rejects poles on the stability boundary (imaginary axis / unit circle), within
/// `100·n·ε·max(‖A‖_F, 1)`: the eigenvalue backward error is `ε‖A‖`, so a computed pole that
/// close to the boundary cannot be told apart from one on it.
fn check_no_boundary_poles(sys: &StateSpace, poles: &[Complex64]) -> Result<()> {
    let n = sys.nx() as f64;
    let tol = 100.0 * n * f64::EPSILON * sys.a().norm().max(1.0);
    let discrete = sys.time().is_discrete();
    for &p in poles {
        let dist = if discrete {
            (p.norm() - 1.0).abs()
        } else {
            p.re.abs()
        };
        if dist <= tol {
            return Err(Error::Unstable {
                what: "hinfnorm".into(),
                pole: fmt_complex(p),
                why: if discrete {
                    "no pole on the unit circle: there ‖G‖∞ is infinite".into()
                } else {
                    "no pole on the imaginary axis: there ‖G‖∞ is infinite".into()
                },
            });
        }
    }
    Ok(())
}

/// Test frequencies from the poles: for the 12 most lightly damped poles, `Im λ` and `|λ|`
/// (continuous), or `arg λ` (discrete, θ in radians). Twelve bound the cost at O(n²) each.
fn pole_test_frequencies(poles: &[Complex64], discrete: bool) -> Vec<f64> {
    let mut ranked: Vec<(f64, Complex64)> = poles
        .iter()
        .filter(|p| p.im >= 0.0)
        .map(|&p| {
            let damping = if discrete {
                (1.0 - p.norm()).abs()
            } else {
                p.re.abs() / p.norm().max(f64::MIN_POSITIVE)
            };
            (damping, p)
        })
        .collect();
    ranked.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    for (_, p) in ranked.into_iter().take(12) {
        if discrete {
            out.push(p.im.atan2(p.re).abs());
        } else {
            if p.im > 0.0 {
                out.push(p.im);
            }
            out.push(p.norm());
        }
    }
    out
}

/// A coarse grid of 16 frequencies that brackets the poles: logarithmic from `min|λ|/10` to
/// `10·max|λ|` (continuous), uniform in `(0, π)` (discrete θ). It costs 16 O(n²) evaluations and
/// makes the starting level robust when no pole frequency is near the peak.
fn coarse_grid(poles: &[Complex64], discrete: bool) -> Vec<f64> {
    const K: usize = 16;
    if discrete {
        return (1..=K)
            .map(|k| std::f64::consts::PI * k as f64 / (K + 1) as f64)
            .collect();
    }
    let mags: Vec<f64> = poles
        .iter()
        .map(|p| p.norm())
        .filter(|&r| r > 0.0)
        .collect();
    let (lo, hi) = mags
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
    if mags.is_empty() {
        return Vec::new();
    }
    let (l0, l1) = ((0.1 * lo).ln(), (10.0 * hi).ln());
    (0..K)
        .map(|k| (l0 + (l1 - l0) * k as f64 / (K - 1) as f64).exp())
        .collect()
}

/// The bilinear map of the module documentation, `z = (1 + s)/(1 − s)`.
fn bilinear_to_continuous(
    sys: &StateSpace,
) -> Result<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let (a, b, c, d) = sys.matrices();
    let n = a.nrows();
    let mut m = a.clone();
    for i in 0..n {
        m[(i, i)] += 1.0;
    }
    let lu = m.clone().lu();
    let singular = || Error::Singular {
        what: "I + A (bilinear map of hinfnorm; a pole at z = −1)".into(),
        rcond: None,
    };
    let mut am = a.clone();
    for i in 0..n {
        am[(i, i)] -= 1.0;
    }
    let ac = lu.solve(&am).ok_or_else(singular)?;
    let mib = lu.solve(b).ok_or_else(singular)?;
    // C (I + A)⁻¹ = ((I + A)⁻ᵀ Cᵀ)ᵀ.
    let cmi = m
        .transpose()
        .lu()
        .solve(&c.transpose())
        .ok_or_else(singular)?
        .transpose();
    let r2 = std::f64::consts::SQRT_2;
    let dc = d - c * &mib;
    Ok((ac, mib * r2, cmi * r2, dc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn bilinear_map_preserves_the_frequency_response() {
        let a = dmatrix![0.5, 0.2; -0.3, 0.7];
        let b = dmatrix![1.0; 0.5];
        let c = dmatrix![1.0, -1.0];
        let d = dmatrix![0.3];
        let g = StateSpace::new_discrete(a, b, c, d, 0.1).unwrap();
        let (ac, bc, cc, dc) = bilinear_to_continuous(&g).unwrap();
        let gc = StateSpace::new(ac, bc, cc, dc).unwrap();
        for theta in [0.0, 0.4, 1.3, 3.0] {
            let zd = g.evalfr(Complex64::from_polar(1.0, theta)).unwrap();
            let zc = gc
                .evalfr(Complex64::new(0.0, (0.5f64 * theta).tan()))
                .unwrap();
            assert!((zd - &zc).norm() < 1e-13 * zc.norm());
        }
    }

    #[test]
    fn peak_at_infinity_is_reported_as_infinite() {
        // G = 2 − 1/(s + 1): |G| rises from 1 at DC to 2 at ∞.
        let g =
            StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![-1.0], dmatrix![2.0]).unwrap();
        let h = hinfnorm(&g).unwrap();
        assert!((h.value - 2.0).abs() < 1e-12);
        assert!(h.peak_freq.is_infinite());
    }

    #[test]
    fn imaginary_axis_pole_is_named() {
        let g = StateSpace::new(
            dmatrix![0.0, 1.0; -4.0, 0.0],
            dmatrix![0.0; 1.0],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap();
        let e = hinfnorm(&g).unwrap_err();
        assert!(matches!(e, Error::Unstable { .. }), "{e}");
        assert!(e.to_string().contains("2.0"), "{e}");
        let g = StateSpace::new_discrete(
            dmatrix![-1.0],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            0.5,
        )
        .unwrap();
        assert!(matches!(hinfnorm(&g), Err(Error::Unstable { .. })));
    }

    #[test]
    fn unstable_model_gives_the_l_infinity_norm() {
        // G = 1/(s − 1): |G(jω)| = 1/√(1+ω²), L∞ norm 1 at DC.
        let g =
            StateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        let h = hinfnorm(&g).unwrap();
        assert!((h.value - 1.0).abs() < 1e-12 && h.peak_freq == 0.0);
    }

    #[test]
    fn zero_system_and_static_gain() {
        let g =
            StateSpace::new(dmatrix![-1.0], dmatrix![0.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        assert_eq!(hinfnorm(&g).unwrap().value, 0.0);
        let k = StateSpace::gain(dmatrix![3.0, 4.0]).unwrap();
        assert!((hinfnorm(&k).unwrap().value - 5.0).abs() < 1e-14);
    }

    #[test]
    fn bad_tolerance_is_rejected() {
        let k = StateSpace::gain(dmatrix![1.0]).unwrap();
        for r in [0.0, -1.0, f64::NAN, 0.5] {
            assert!(matches!(hinfnorm_with(&k, r), Err(Error::Argument { .. })));
        }
    }

    /// A model of one of six families from a seed: random stable (kinds 0, 1), lightly damped
    /// modes spread over six decades (2), unstable (3, the L∞ norm), stiff (rows scaled over
    /// eight decades; 4, 5); with and without `D`; one in five discrete.
    fn family_model(seed: u64) -> StateSpace {
        let mut s = seed.wrapping_mul(7919).wrapping_add(13);
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let n = 1 + ((next() + 1.0) * 12.0) as usize;
        let (m, p) = (
            1 + ((next() + 1.0) * 1.5) as usize,
            1 + ((next() + 1.0) * 1.5) as usize,
        );
        let mut a = DMatrix::from_fn(n, n, |_, _| next() / (n as f64).sqrt());
        let max_re = |a: &DMatrix<f64>| {
            let ev = crate::linalg::eigvals(a).unwrap();
            ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
        };
        match seed % 6 {
            0 | 1 => {
                let shift = max_re(&a) + 10f64.powf(-1.5 * (next() + 1.0));
                a -= DMatrix::identity(n, n) * shift;
            }
            2 => {
                a.fill(0.0);
                let mut i = 0;
                while i + 1 < n {
                    let w = 10f64.powf(3.0 * next());
                    let z = 10f64.powf(-2.5 - 1.5 * next());
                    a[(i, i)] = -z * w;
                    a[(i, i + 1)] = w;
                    a[(i + 1, i)] = -w;
                    a[(i + 1, i + 1)] = -z * w;
                    i += 2;
                }
                if i < n {
                    a[(i, i)] = -10f64.powf(2.0 * next());
                }
                let t = DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.3 * next() });
                a = &t * a * t.clone().try_inverse().unwrap();
            }
            3 => {
                let ev = crate::linalg::eigvals(&a).unwrap();
                let mean = ev.iter().map(|z| z.re).sum::<f64>() / n as f64;
                a -= DMatrix::identity(n, n) * (mean + 0.01);
            }
            _ => {
                let shift = max_re(&a) + 0.1;
                a -= DMatrix::identity(n, n) * shift;
                for i in 0..n {
                    let f = 10f64.powf(4.0 * next());
                    a.row_mut(i).scale_mut(f);
                }
            }
        }
        let b = DMatrix::from_fn(n, m, |_, _| next());
        let c = DMatrix::from_fn(p, n, |_, _| next());
        let d = if seed % 4 < 2 {
            DMatrix::from_fn(p, m, |_, _| next())
        } else {
            DMatrix::zeros(p, m)
        };
        if seed % 5 == 0 {
            let ad = DMatrix::identity(n, n) + &a * (0.5 / (1.0 + a.norm()));
            return StateSpace::new_discrete(ad, b, c, d, 0.1).unwrap();
        }
        StateSpace::new(a, b, c, d).unwrap()
    }

    #[test]
    fn squared_and_dense_routes_agree() {
        // Both values are attained σ̄ within (1 + 2·rtol) of the norm, so they differ by at
        // most 2·rtol relative, and each is below the other's certified upper bound. The same
        // check over 3000 such models (n up to 40) found no difference above 1e-9 relative.
        let rtol = HINFNORM_RTOL;
        for seed in 0..180 {
            let g = family_model(seed);
            let (sq, de) = match (
                level_set(&g, rtol, Route::Squared),
                level_set(&g, rtol, Route::Dense),
            ) {
                (Ok(sq), Ok(de)) => (sq, de),
                (Err(a), Err(b)) => {
                    assert_eq!(a.to_string(), b.to_string(), "seed {seed}");
                    continue;
                }
                (a, b) => panic!("seed {seed}: squared {a:?}, dense {b:?}"),
            };
            let scale = sq.value.max(de.value);
            assert!(
                (sq.value - de.value).abs() <= 2.0 * rtol * scale,
                "seed {seed} (n = {}): squared {} at {}, dense {} at {}",
                g.nx(),
                sq.value,
                sq.peak_freq,
                de.value,
                de.peak_freq
            );
            assert!(
                sq.value <= de.upper_bound && de.value <= sq.upper_bound,
                "seed {seed}"
            );
        }
    }

    #[test]
    fn pinned_level_just_above_sigma_d() {
        // Once found by the property test: the start level was σ̄(D) (peak at ∞ among the test
        // points), the Hamiltonian gave the crossings [4.15, ~2e5] and the arithmetic midpoint
        // sat where σ̄ is barely above the level, so the iteration stopped at σ̄(D) = 1.129
        // while σ̄(G(5.766j)) = 1.1455.
        let a = DMatrix::from_column_slice(
            3,
            3,
            &[
                -2.059446989140042,
                -3.3854151590096233,
                -0.02192768810129936,
                2.9992121292356835,
                -1.8745185173752101,
                0.10534769151089182,
                -0.20515611923147303,
                -0.34269507616971945,
                -1.9664077745435613,
            ],
        );
        let b = DMatrix::from_column_slice(
            3,
            1,
            &[0.15048122529318056, 0.3331285631185896, -0.202789690048434],
        );
        let c = DMatrix::from_column_slice(
            3,
            3,
            &[
                -0.5442892053682445,
                0.7550449647000516,
                -0.3197536277393466,
                0.6637467639996814,
                0.28512872507992476,
                -0.5864413707106405,
                -0.5240484728443705,
                -0.9781251423199615,
                0.9308604508696494,
            ],
        );
        let d = DMatrix::from_column_slice(
            3,
            1,
            &[0.8409401670315364, -0.6935895699709917, 0.29429509972662937],
        );
        let g = StateSpace::new(a, b, c, d).unwrap();
        let at_peak = g
            .evalfr(Complex64::new(0.0, 5.766))
            .unwrap()
            .singular_values()[0];
        let h = hinfnorm(&g).unwrap();
        assert!(h.value >= at_peak, "{} < {at_peak}", h.value);
        assert!((h.peak_freq - 5.766).abs() < 0.05, "{}", h.peak_freq);
    }
}
