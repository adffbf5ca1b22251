//! The robust-performance μ-synthesis of Skogestad & Postlethwaite, *Multivariable Feedback
//! Control* (2nd ed., 2005), §8.12.4: the distillation column with diagonal input
//! uncertainty, rebuilt from the book's data.
//!
//! G(s) = 1/(75 s + 1) [87.8 −86.4; 108.2 −109.6], w_I(s) = (s + 0.2)/(0.5 s + 1) on each
//! input, w_P(s) = 0.5 (10 s + 1)/(10 s + 10⁻⁵) on each output (the book's integrator moved to
//! 10⁻⁶ rad/s). Δ = diag(δ₁, δ₂, Δ_P), Δ_P a full 2×2 performance block, on the book's grid
//! logspace(−3, 3, 61).
//!
//! What the book reports (Table 8.2 and the script of §8.12.4 that produced it): three D-K
//! iterations with 4th-order D fits give γ = 1.1823, 1.0238, 1.0189 and peak μ = 1.1818,
//! 1.0238, 1.0189, so its D-K alone does not reach robust performance. μ < 1 comes from the
//! "μ-optimal" scaling (8.144), d(s) = 2·10⁻³ (s + 1000)(s + 0.25)(s + 0.054) /
//! ((s + 0.013)(s² + 1.34 s + 0.7625)) on both uncertainty channels, refined by hand after
//! further iterations: one H∞ step with it gives γ = μ = 0.9737 (μ-tools `hinfsyn`, γ
//! bisection to an absolute 0.001).
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, dmatrix};
use robctl_hinf::{GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{StateSpace, append, tf};
use robctl_mu::{BlockStructure, MusynOptions, mu_sweep_frd, musyn, robstab, scale_plant};

fn siso(a: f64, b: f64, c: f64, d: f64) -> StateSpace {
    StateSpace::new(dmatrix![a], dmatrix![b], dmatrix![c], dmatrix![d]).unwrap()
}

fn plant() -> GeneralizedPlant {
    plant_with_second_weight(1.0)
}

/// The plant with the second input's uncertainty weight scaled by `g2` (the book: 1).
fn plant_with_second_weight(g2: f64) -> GeneralizedPlant {
    let k = dmatrix![87.8, -86.4; 108.2, -109.6];
    let ag = DMatrix::identity(2, 2) * (-1.0 / 75.0);
    let bg = &k / 75.0;
    let i2 = DMatrix::<f64>::identity(2, 2);
    // X: inputs [u_Δ, w, u] → outputs [u; e], e = G (u + u_Δ) + w.
    let mut b = DMatrix::zeros(2, 6);
    b.view_mut((0, 0), (2, 2)).copy_from(&bg);
    b.view_mut((0, 4), (2, 2)).copy_from(&bg);
    let mut c = DMatrix::zeros(4, 2);
    c.view_mut((2, 0), (2, 2)).copy_from(&i2);
    let mut d = DMatrix::zeros(4, 6);
    d.view_mut((0, 4), (2, 2)).copy_from(&i2);
    d.view_mut((2, 2), (2, 2)).copy_from(&i2);
    let x = StateSpace::new(ag, b, c, d).unwrap();
    // [u; e] → [u; e; e]
    let mut l = DMatrix::zeros(6, 4);
    l.view_mut((0, 0), (2, 2)).copy_from(&i2);
    l.view_mut((2, 2), (2, 2)).copy_from(&i2);
    l.view_mut((4, 2), (2, 2)).copy_from(&i2);
    let l = StateSpace::gain(l).unwrap();
    // w_I = 2 − 3.6/(s + 2); w_P = 0.5 + 0.5 (0.1 − 1e-6)/(s + 1e-6).
    let wi = siso(-2.0, 1.0, -3.6, 2.0);
    let wp = siso(-1e-6, 1.0, 0.5 * (0.1 - 1e-6), 0.5);
    let wi2 = siso(-2.0, 1.0, -3.6 * g2, 2.0 * g2);
    let one = StateSpace::gain(dmatrix![1.0]).unwrap();
    let w = append(&[&wi, &wi2, &wp, &wp, &one, &one]).unwrap();
    let p = (&(&w * &l).unwrap() * &x).unwrap();
    GeneralizedPlant::new(p, 2, 2).unwrap()
}

/// The plant, Δ = diag(δ₁, δ₂, Δ_P), and D-K options on the book's grid logspace(−3, 3, 61).
/// The plant's D12/D21 are exact identities: a tight rank test is safe here.
fn problem() -> (GeneralizedPlant, BlockStructure, MusynOptions) {
    let w: Vec<f64> = (0..61)
        .map(|k| 10f64.powf(-3.0 + 6.0 * k as f64 / 60.0))
        .collect();
    let mut o = MusynOptions::new(w);
    o.hinf.assumptions.rank_tol = 1e-12;
    let s = BlockStructure::from_blk(&[[1, 1], [1, 1], [2, 2]]).unwrap();
    (plant(), s, o)
}

/// Whether our D-K, started from D = I with the default options, finds robust performance on
/// its own, which the book's D-K did not (it needed the hand-refined scaling (8.144)).
#[test]
#[ignore = "known failure (issue #7): D-K from D = I plateaus at peak μ 1.0119 after 10 iterations (allowed 20, it stops at 13 with 1.0093); the optimum is ≤ 0.9734 (test below); run with --ignored"]
fn skogestad_distillation_dk_alone_reaches_robust_performance() {
    let (p, s, o) = problem();
    let r = musyn(&p, &s, &o).unwrap();
    for h in &r.history {
        eprintln!(
            "iter {}: γ {:.4}  μ {:.4} (lower {:.4}) at {:.3} rad/s  D orders {:?} (fitted bound {:.4})  K order {}",
            h.iteration,
            h.gamma,
            h.mu_peak,
            h.mu_lower_peak,
            h.mu_peak_freq,
            h.d_orders,
            h.d_fitted_bound,
            h.k_order
        );
    }
    eprintln!("stopped: {}", r.stopped);
    // The book's iteration 0 (D = I): γ = 1.1798.
    assert!(
        (r.history[0].gamma - 1.1798).abs() < 0.002,
        "γ₀ = {}",
        r.history[0].gamma
    );
    // The H∞ design (D = I) does not achieve robust performance.
    assert!(
        r.history[0].mu_peak > 1.0,
        "μ with D = I: {}",
        r.history[0].mu_peak
    );
    assert!(r.mu_peak < 1.0, "best peak μ {} ≥ 1", r.mu_peak);
    assert!(r.closed_loop.is_stable().unwrap());
    // The certificate of the returned K: μ lower ≤ upper at every grid point.
    assert!(
        r.sweep
            .bounds
            .iter()
            .all(|b| b.lower <= b.upper * (1.0 + 1e-9))
    );
    // γ of each K-step bounds its μ.
    assert!(
        r.history
            .iter()
            .all(|h| h.mu_peak <= h.gamma * (1.0 + 1e-6))
    );
}

/// What does hold: never worse than D = I, the returned iterate is the best one, μ of each
/// iterate is bounded by its K-step's γ (a scaled H∞ norm bounds μ), and with its default
/// budget of 10 iterations our D-K ends at least as low as the book's three (1.0189).
/// Measured: 1.1796, 1.0374, 1.0334, 1.0283, … 1.0119, slower per iteration than the book's
/// (1.0238 after its first D-step) but lower at the end.
#[test]
fn skogestad_distillation_dk_is_monotone_in_its_best() {
    let (p, s, o) = problem();
    let r = musyn(&p, &s, &o).unwrap();
    let mus: Vec<f64> = r.history.iter().map(|h| h.mu_peak).collect();
    eprintln!("peak μ per iteration: {mus:.4?}; stopped: {}", r.stopped);
    assert!(
        (r.history[0].gamma - 1.1798).abs() < 0.002,
        "γ₀ = {}",
        r.history[0].gamma
    );
    assert!(r.mu_peak < r.history[0].mu_peak);
    assert_eq!(r.mu_peak, r.history[r.best_iteration].mu_peak);
    assert!(
        r.history
            .iter()
            .all(|h| h.mu_peak <= h.gamma * (1.0 + 1e-6))
    );
    assert!(r.closed_loop.is_stable().unwrap());
    assert!(
        r.mu_peak <= 1.0189,
        "peak μ {} above the book's three-iteration D-K (1.0189)",
        r.mu_peak
    );
}

fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            r[i + j] += x * y;
        }
    }
    r
}

/// The book's μ-optimal scaling (8.144), d(s) = 2e-3 (s + 1000)(s + 0.25)(s + 0.054) /
/// ((s + 0.013)(s + 0.67 ± 0.56j)).
fn book_dscale() -> StateSpace {
    let num: Vec<f64> = poly_mul(&poly_mul(&[1.0, 1000.0], &[1.0, 0.25]), &[1.0, 0.054])
        .iter()
        .map(|c| 2e-3 * c)
        .collect();
    let den = poly_mul(&[1.0, 0.013], &[1.0, 1.34, 0.67 * 0.67 + 0.56 * 0.56]);
    tf(&num, &den).unwrap().to_ss().unwrap()
}

/// D-K warm-started from the book's scaling (8.144) (`initial_dscales`, as the μ-Tools `dkit`
/// takes an initial D): robust performance from iteration 0 on, and the best iterate is never
/// worse. Measured: 0.9743, 0.9752, 1.0038 (a refit from the best after a worse iterate), so
/// the best is iteration 0; D-K from D = I stalls at 1.01 instead (test above), which shows the
/// iteration has more than one fixed point and D = I leads to the worse one here.
#[test]
fn skogestad_distillation_dk_from_the_book_dscale_keeps_robust_performance() {
    let (p, s, mut o) = problem();
    o.max_iterations = 3;
    let d = book_dscale();
    o.initial_dscales = Some(vec![d.clone(), d, StateSpace::gain(dmatrix![1.0]).unwrap()]);
    let r = musyn(&p, &s, &o).unwrap();
    let mus: Vec<f64> = r.history.iter().map(|h| h.mu_peak).collect();
    eprintln!("from the book's D: peak μ per iteration {mus:.4?}");
    assert_eq!(r.history[0].d_orders, vec![3, 3, 0]);
    assert!(r.history[0].mu_peak < 1.0 && r.mu_peak <= r.history[0].mu_peak);
    assert!(r.closed_loop.is_stable().unwrap());
    // A non-minimum-phase scaling is refused: its inverse would enter the plant unstable.
    let nmp = tf(&[1.0, -1.0], &[1.0, 2.0]).unwrap().to_ss().unwrap();
    o.initial_dscales = Some(vec![
        nmp.clone(),
        nmp,
        StateSpace::gain(dmatrix![1.0]).unwrap(),
    ]);
    let e = musyn(&p, &s, &o).unwrap_err().to_string();
    assert!(e.contains("minimum phase"), "{e}");
}

/// The book's μ-optimal design: one K-step with its D-scale (8.144) reaches robust
/// performance, and our γ-optimal K-step lands where the book's does. The book's γ comes from
/// a bisection to an absolute 0.001, printed to 4 decimals: γ_book ∈ [γ_opt, γ_opt + 0.001]
/// ± 0.00005, so our γ_opt (bisected here to 1e-6 relative) must be in
/// [0.9737 − 0.00105, 0.9737 + 0.00005].
#[test]
fn skogestad_distillation_book_dscale_reaches_robust_performance() {
    let (p, s, o) = problem();
    let w = o.freqs;
    let d = book_dscale();
    let one = StateSpace::gain(dmatrix![1.0]).unwrap();
    let pd = scale_plant(&p, &s, &[d.clone(), d, one]).unwrap();
    let mut ho = HinfOptions {
        rtol: 1e-6,
        ..HinfOptions::default()
    };
    ho.assumptions.rank_tol = 1e-12;
    let sol = hinfsyn(&pd, &ho).unwrap();
    assert!(
        sol.gamma >= 0.9737 - 0.00105 && sol.gamma <= 0.9737 + 0.00005,
        "γ_opt with the book's D = {} (book 0.9737)",
        sol.gamma
    );
    // μ of the unscaled closed loop: below 1 (robust performance), bounded by γ, and certified
    // by the lower bound at the peak.
    let cl = p.sys().lft(&sol.k).unwrap();
    assert!(cl.is_stable().unwrap());
    let sw = mu_sweep_frd(&cl.freqresp(&w).unwrap(), &s).unwrap();
    assert!(sw.peak_upper() < 1.0, "peak μ {}", sw.peak_upper());
    assert!(sw.peak_upper() <= sol.gamma * (1.0 + 1e-6));
    assert!(sw.peak_lower() >= sw.peak_upper() * (1.0 - 1e-3));
    // The same as a robust-performance margin (RP ⇔ margin > 1), with the worst Δ realized.
    let rp = robstab(&cl, &s, &w).unwrap();
    assert!(rp.margin_lower > 1.0, "RP margin {}", rp.margin_lower);
    let worst = rp.worst.as_ref().unwrap();
    assert!(worst.det_check < 1e-10 && worst.realization_error < 1e-10);
    eprintln!(
        "book D: γ {:.5}, peak μ {:.5} (lower {:.5}) at {:.4} rad/s, K order {}",
        sol.gamma,
        sw.peak_upper(),
        sw.peak_lower(),
        sw.peak_freq(),
        sol.k.nx()
    );
}

/// The same column with one uncertain gain common to both inputs, the second weighted by
/// 0.3: Δ = diag(δI₂, Δ_P), a repeated complex scalar of size 2. D-K scales δI₂ by d(s)·I₂
/// (the scalings of a full 2×2 block), so each K-step's γ bounds the full-block relaxation's
/// μ, which bounds μ with δI₂; the history's μ is measured with δI₂ itself, and is below the
/// relaxation's here (measured: 0.9290 against 0.9312 at iteration 0, 0.8529 against 0.8542
/// after three iterations).
#[test]
fn repeated_scalar_uncertainty_is_synthesized_with_scalar_scalings() {
    let (_, _, mut o) = problem();
    let p = plant_with_second_weight(0.3);
    o.max_iterations = 3;
    let s = BlockStructure::from_blk(&[[2, 0], [2, 2]]).unwrap();
    let r = musyn(&p, &s, &o).unwrap();
    let full = BlockStructure::from_blk(&[[2, 2], [2, 2]]).unwrap();
    assert!(r.history.len() >= 2, "no D-step was taken: {}", r.stopped);
    for h in &r.history {
        let cl = p.sys().lft(&h.k).unwrap();
        let m = cl.freqresp(&o.freqs).unwrap();
        let own = mu_sweep_frd(&m, &s).unwrap().peak_upper();
        let relaxed = mu_sweep_frd(&m, &full).unwrap().peak_upper();
        eprintln!(
            "iteration {}: μ(δI₂) {:.4}, relaxation {relaxed:.4}, γ {:.4}, D orders {:?}",
            h.iteration, h.mu_peak, h.gamma, h.d_orders
        );
        // The history measures μ with δI₂; μ(δI₂) ≤ μ(full 2×2 block) ≤ γ.
        assert!(
            (h.mu_peak - own).abs() <= 1e-9 * own,
            "{} vs {own}",
            h.mu_peak
        );
        assert!(
            h.mu_peak <= relaxed * (1.0 + 1e-6),
            "{} > {relaxed}",
            h.mu_peak
        );
        assert!(
            relaxed <= h.gamma * (1.0 + 1e-6),
            "{relaxed} > γ {}",
            h.gamma
        );
    }
    assert!(r.mu_peak <= r.history[0].mu_peak);
    assert!(r.closed_loop.is_stable().unwrap());
}
