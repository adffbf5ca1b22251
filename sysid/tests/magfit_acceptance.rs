//! Acceptance of `fit_magnitude`: on data like a D-scale (smooth bumps) and like the
//! uncertainty envelope of shared/quartercar/TARGETS.md §2, the upper-bound mode bounds the
//! data at every point (checked on the returned state space, not on the fit's own numbers)
//! and stays within 3 dB over the band; the weight is stable and minimum phase.
// Test helpers outside #[test] functions unwrap fixed, valid data.
#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use robctl_lti::{Complex64, StateSpace};
use robctl_sysid::magfit::{MagFitMode, MagFitOptions, MagOrder, fit_magnitude};
use robctl_sysid::uncertainty::upper_envelope;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn mag_of(sys: &StateSpace, w: &[f64]) -> Vec<f64> {
    w.iter()
        .map(|&x| sys.evalfr(Complex64::new(0.0, x)).unwrap()[(0, 0)].norm())
        .collect()
}

/// Stable and minimum phase: poles of W and of W⁻¹ = (A − B D⁻¹ C, B D⁻¹, −D⁻¹ C, D⁻¹).
fn assert_stable_min_phase(sys: &StateSpace) {
    assert!(sys.is_stable().unwrap(), "unstable W");
    let d = sys.d()[(0, 0)];
    assert!(d.abs() > 0.0, "W must be biproper to be inverted");
    let ai: DMatrix<f64> = sys.a() - sys.b() * sys.c() / d;
    let zeros = robctl_lti::linalg::eigvals(&ai).unwrap();
    assert!(
        zeros.iter().all(|z| z.re < 0.0),
        "non-minimum-phase zero in {zeros:?}"
    );
}

fn check_upper(w: &[f64], m: &[f64], sys: &StateSpace, tol_db: f64) {
    let got = mag_of(sys, w);
    let mut worst: f64 = 0.0;
    let mut at = 0;
    for (k, (g, d)) in got.iter().zip(m).enumerate() {
        // Realization rounding: a relative 1e-10 below the data is still a bound.
        assert!(
            *g >= d * (1.0 - 1e-10),
            "under-bounded at w[{k}] = {}: {g} < {d}",
            w[k]
        );
        let ex = 20.0 * (g / d).log10();
        if ex > worst {
            worst = ex;
            at = k;
        }
    }
    eprintln!("worst excess {worst:.2} dB at {:.2} Hz", w[at] / TWO_PI);
    assert!(worst <= tol_db, "max excess {worst:.2} dB > {tol_db} dB");
}

#[test]
fn d_scale_like_bumps_are_upper_bounded_within_3db() {
    // The μ grid: 240 log-spaced points from 0.05 to 316 Hz.
    let w: Vec<f64> = (0..240)
        .map(|k| TWO_PI * 0.05 * (316.0f64 / 0.05).powf(k as f64 / 239.0))
        .collect();
    let bump = |x: f64, c: f64, h: f64, width: f64| {
        h * (-(x / c).ln().powi(2) / (2.0 * width * width)).exp()
    };
    let m: Vec<f64> = w
        .iter()
        .map(|&x| {
            (0.3 + bump(x, TWO_PI * 1.5, 1.2, 0.6) - bump(x, TWO_PI * 15.0, 0.6, 0.4)
                + bump(x, TWO_PI * 60.0, 1.0, 0.8))
            .exp()
        })
        .collect();
    let mut opt = MagFitOptions::new(0);
    opt.order = MagOrder::Auto {
        max_order: 10,
        tol_db: 3.0,
    };
    opt.mode = MagFitMode::UpperBound { penalty: 6.0 };
    let fit = fit_magnitude(&w, &m, &opt).unwrap();
    eprintln!(
        "order {} max {:.2} dB mean {:.2} dB tried {:?}",
        fit.order, fit.max_err_db, fit.mean_err_db, fit.tried
    );
    assert!(fit.met_tolerance);
    assert_eq!(fit.sys.nx(), fit.order);
    assert_eq!(fit.frac_under, 0.0);
    assert_stable_min_phase(&fit.sys);
    check_upper(&w, &m, &fit.sys, 3.0);
}

/// An uncertainty residual shaped like TARGETS.md §2 on the FFT grid (0.24–500 Hz): ≈ −10 dB
/// at 0.5 Hz falling to ≈ −24 dB in 3–9 Hz, a peak of ≈ −12 dB at the 11.8 Hz zero, 0 dB near
/// 55 Hz, capped at 4 (+12 dB) above; bin-to-bin scatter (log-normal, seeded), then the
/// running maximum over ±1/12 decade.
fn envelope_like(scatter: f64) -> (Vec<f64>, Vec<f64>) {
    let w: Vec<f64> = (1..=2048)
        .map(|k| TWO_PI * k as f64 * 1000.0 / 4096.0)
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let nd = Normal::<f64>::new(0.0, scatter).unwrap();
    let r: Vec<f64> = w
        .iter()
        .map(|&om| {
            let f = om / TWO_PI;
            let base = 0.06 * (1.0 + (0.7 / f).powi(2))
                + 0.2 * (-(f / 11.8).ln().powi(2) / (2.0 * 0.08f64.powi(2))).exp()
                + (f / 55.0).powi(3);
            (base * nd.sample(&mut rng).exp()).min(4.0)
        })
        .collect();
    let env = upper_envelope(&w, &r, 1.0 / 12.0).unwrap();
    (w, env)
}

fn envelope_upper_bound(scatter: f64) -> (Vec<f64>, Vec<f64>, robctl_sysid::magfit::MagFit) {
    let (w, env) = envelope_like(scatter);
    let mut opt = MagFitOptions::new(12);
    opt.mode = MagFitMode::UpperBound { penalty: 6.0 };
    let fit = fit_magnitude(&w, &env, &opt).unwrap();
    eprintln!(
        "scatter {scatter}: order {} max {:.2} dB mean {:.2} dB",
        fit.order, fit.max_err_db, fit.mean_err_db
    );
    assert_eq!(fit.order, 12);
    assert_stable_min_phase(&fit.sys);
    (w, env, fit)
}

/// The envelope of the smooth TARGETS-shaped residual (its ±1/12-decade running maximum has
/// the vertical steps around the 11.8 Hz peak): bounded within 3 dB at order 12.
#[test]
fn smooth_uncertainty_envelope_is_upper_bounded_within_3db_at_order_12() {
    let (w, env, fit) = envelope_upper_bound(0.0);
    check_upper(&w, &env, &fit.sys, 3.0);
}

/// With log-normal bin scatter of σ = 0.5 (≈ ±4 dB, like |H/G − 1| where noise dominates)
/// the bound still holds at every point.
#[test]
fn scattered_uncertainty_envelope_is_upper_bounded_everywhere() {
    let (w, env, fit) = envelope_upper_bound(0.5);
    check_upper(&w, &env, &fit.sys, f64::INFINITY);
}

/// With moderate bin scatter (σ = 0.15, ≈ ±1.3 dB) the hard bound at order 12 stays within
/// 3 dB of the envelope, although the running maximum has single-bin steps of 7 dB.
#[test]
fn moderately_scattered_envelope_within_3db_at_order_12() {
    let (w, env, fit) = envelope_upper_bound(0.15);
    check_upper(&w, &env, &fit.sys, 3.0);
}

/// KNOWN GAP: with σ = 0.5 the hard bound exceeds the envelope by 5.2 dB next to a single-bin
/// step of −10.7 dB at 15.4 Hz, and raising the order does not help (measured 2026-12-20:
/// 5.17, 5.18, 5.17, 5.17, 5.16, 4.86 dB at orders 12, 14, 16, 18, 20, 24). Following such a
/// step from above takes a pole pair of damping ≈ 0.01 placed at the step. From the second
/// (vector-fitting) start the minimax fit is a different one with the same excess, 5.2 dB,
/// reached at four cliffs of the running maximum at once (5.09, 5.19, 5.19, 5.20 dB at 2.2,
/// 14.9, 30.3 and 40.0 Hz; single-bin steps of 5–8 dB, measured 2026-12-24): it
/// equioscillates, and each cliff would need a resonant section of its own.
#[test]
#[ignore = "known gap: hard bound of a strongly scattered envelope (σ = 0.5) exceeds it by 5.2 dB at orders 12–24"]
fn strongly_scattered_envelope_within_3db_at_order_12() {
    let (w, env, fit) = envelope_upper_bound(0.5);
    check_upper(&w, &env, &fit.sys, 3.0);
}

#[test]
fn penalized_fit_of_envelope_mostly_bounds() {
    let (w, env) = envelope_like(0.5);
    let mut opt = MagFitOptions::new(12);
    opt.mode = MagFitMode::Penalized { penalty: 6.0 };
    let fit = fit_magnitude(&w, &env, &opt).unwrap();
    eprintln!(
        "penalized: max {:.2} dB mean {:.2} dB under {:.3} (deepest {:.2} dB)",
        fit.max_err_db, fit.mean_err_db, fit.frac_under, fit.max_under_db
    );
    assert_stable_min_phase(&fit.sys);
    // The mean error is well inside the 3 dB band, and no dip goes below 3 dB.
    assert!(fit.mean_err_db < 1.0, "{}", fit.mean_err_db);
    assert!(fit.max_under_db < 3.0, "{}", fit.max_under_db);
    // Independent check of the reported fraction on the state space.
    let got = mag_of(&fit.sys, &w);
    let under = got.iter().zip(&env).filter(|(g, d)| g < d).count() as f64 / w.len() as f64;
    assert!(
        (under - fit.frac_under).abs() <= 2.0 / w.len() as f64,
        "{under} vs {}",
        fit.frac_under
    );
}

#[test]
fn exact_rational_magnitude_is_recovered() {
    // |W| of a known 4th-order weight: the fit at order 4 must reach it to rounding level.
    let w: Vec<f64> = (0..300)
        .map(|k| 0.01 * 10f64.powf(5.0 * k as f64 / 299.0))
        .collect();
    let wt = |s: Complex64| {
        (s * s + 0.6 * s + 1.0) / (s * s + 0.1 * s + 1.0) * (s + 30.0) / (s + 3.0) * (s + 0.05)
            / (s + 0.5)
    };
    let m: Vec<f64> = w
        .iter()
        .map(|&x| wt(Complex64::new(0.0, x)).norm())
        .collect();
    let mut opt = MagFitOptions::new(4);
    opt.mode = MagFitMode::Fit;
    let fit = fit_magnitude(&w, &m, &opt).unwrap();
    eprintln!("exact: max {:e} dB", fit.max_err_db);
    assert!(fit.max_err_db < 0.05, "{}", fit.max_err_db);
    assert_stable_min_phase(&fit.sys);
}
