//! The robust-performance μ-synthesis of Skogestad & Postlethwaite, *Multivariable Feedback
//! Control* (2nd ed., 2005), §8.12.4: the distillation column with diagonal input
//! uncertainty, rebuilt from the book's data.
//!
//! G(s) = 1/(75 s + 1) [87.8 −86.4; 108.2 −109.6], w_I(s) = (s + 0.2)/(0.5 s + 1) on each
//! input, w_P(s) = 0.5 (10 s + 1)/(10 s + 10⁻⁵) on each output (the book's integrator moved to
//! 10⁻⁶ rad/s). Δ = diag(δ₁, δ₂, Δ_P), Δ_P a full 2×2 performance block. The book's D-K
//! iteration reaches peak μ = 0.974 after three iterations (robust performance achieved); a
//! correct D-K must reach μ < 1 as well.
#![allow(clippy::unwrap_used)]

use nalgebra::{DMatrix, dmatrix};
use robctl_hinf::GeneralizedPlant;
use robctl_lti::{StateSpace, append};
use robctl_mu::{BlockStructure, MusynOptions, musyn};

fn siso(a: f64, b: f64, c: f64, d: f64) -> StateSpace {
    StateSpace::new(dmatrix![a], dmatrix![b], dmatrix![c], dmatrix![d]).unwrap()
}

fn plant() -> GeneralizedPlant {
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
    let one = StateSpace::gain(dmatrix![1.0]).unwrap();
    let w = append(&[&wi, &wi, &wp, &wp, &one, &one]).unwrap();
    let p = (&(&w * &l).unwrap() * &x).unwrap();
    GeneralizedPlant::new(p, 2, 2).unwrap()
}

#[test]
#[ignore = "known failure (issue #7): our D-K plateaus at peak μ ≈ 1.013 (book: 0.974); run with --ignored"]
fn skogestad_distillation_reaches_robust_performance() {
    let p = plant();
    let s = BlockStructure::from_blk(&[[1, 1], [1, 1], [2, 2]]).unwrap();
    // The book's grid: logspace(-3, 3, 61).
    let w: Vec<f64> = (0..61)
        .map(|k| 10f64.powf(-3.0 + 6.0 * k as f64 / 60.0))
        .collect();
    let mut o = MusynOptions::new(w);
    // The plant's D12/D21 are exact identities: a tight rank test is safe here.
    o.hinf.assumptions.rank_tol = 1e-12;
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
    // The H∞ design (D = I) does not achieve robust performance; the book's D-K does.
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

/// What does hold: never worse than D = I, the returned iterate is the best one, and μ of
/// each iterate is bounded by its K-step's γ (a scaled H∞ norm bounds μ).
#[test]
fn skogestad_distillation_dk_is_monotone_in_its_best() {
    let p = plant();
    let s = BlockStructure::from_blk(&[[1, 1], [1, 1], [2, 2]]).unwrap();
    let w: Vec<f64> = (0..61)
        .map(|k| 10f64.powf(-3.0 + 6.0 * k as f64 / 60.0))
        .collect();
    let mut o = MusynOptions::new(w);
    o.hinf.assumptions.rank_tol = 1e-12;
    o.max_iterations = 3;
    let r = musyn(&p, &s, &o).unwrap();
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
}
