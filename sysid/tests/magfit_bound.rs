//! `fit_magnitude` on three kinds of data (issue 6 acceptance): exact magnitudes of known
//! stable minimum-phase weights of orders 2–12 (recovered), D-scale-like magnitudes over four
//! decades (fitted and upper-bounded within 3 dB), and running-max envelopes of noisy ratios
//! (upper-bounded at every point). Bounds are checked on the returned state space.
#![allow(clippy::unwrap_used)]

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robctl_lti::{Complex64, StateSpace};
use robctl_sysid::magfit::{MagFitMode, MagFitOptions, MagOrder, fit_magnitude};

fn mag_of(sys: &StateSpace, w: &[f64]) -> Vec<f64> {
    w.iter()
        .map(|&x| sys.evalfr(Complex64::new(0.0, x)).unwrap()[(0, 0)].norm())
        .collect()
}

fn assert_stable_min_phase(sys: &StateSpace) {
    assert!(sys.is_stable().unwrap(), "unstable W");
    let d = sys.d()[(0, 0)];
    assert!(d.abs() > 0.0);
    let ai: DMatrix<f64> = sys.a() - sys.b() * sys.c() / d;
    let zeros = robctl_lti::linalg::eigvals(&ai).unwrap();
    assert!(zeros.iter().all(|z| z.re < 0.0), "zeros {zeros:?}");
}

/// Largest excess `20 log10(|W|/m)` (dB) on the state space; panics where `|W| < m`
/// beyond realization rounding (relative 1e-10).
fn excess_db(w: &[f64], m: &[f64], sys: &StateSpace) -> f64 {
    let got = mag_of(sys, w);
    let mut worst: f64 = 0.0;
    for (k, (g, d)) in got.iter().zip(m).enumerate() {
        assert!(
            *g >= d * (1.0 - 1e-10),
            "under at w[{k}]={}: {g} < {d}",
            w[k]
        );
        worst = worst.max(20.0 * (g / d).log10());
    }
    worst
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// A random stable minimum-phase weight of order `n` (biquads with ζ in [0.15, 1], and one
/// real pole/zero pair for odd `n`), corner frequencies log-uniform in [0.05, 20] rad/s.
fn random_weight(n: usize, rng: &mut ChaCha8Rng) -> impl Fn(f64) -> f64 + use<> {
    let mut secs: Vec<(f64, f64, f64, f64)> = Vec::new();
    let freq = |r: &mut ChaCha8Rng| 0.05 * 400f64.powf(r.random::<f64>());
    for _ in 0..n / 2 {
        let (wn, wd) = (freq(rng), freq(rng));
        let (zn, zd) = (rng.random_range(0.15..1.0), rng.random_range(0.15..1.0));
        secs.push((wn, zn, wd, zd));
    }
    let first = (n % 2 == 1).then(|| (freq(rng), freq(rng)));
    move |x: f64| {
        let s = Complex64::new(0.0, x);
        let mut g = Complex64::new(1.0, 0.0);
        for &(wn, zn, wd, zd) in &secs {
            g *= (s * s + 2.0 * zn * wn * s + wn * wn) / (s * s + 2.0 * zd * wd * s + wd * wd);
        }
        if let Some((a, c)) = first {
            g *= (s + a) / (s + c);
        }
        g.norm()
    }
}

/// Exact data of known weights, orders 2–12, three per order, on 0.01–100 rad/s: the
/// log-magnitude fit of the true order must reach them. A global minimum is exact; the
/// tolerance 0.1 dB accepts a local minimum only where it is indistinguishable in the plot.
/// (With the build-up start alone, 3 of the 33 stopped in local minima of 0.56, 0.29 and
/// 0.14 dB; with the vector-fitting start as well, 31 are exact to 1e-13 dB and the other
/// two end at 0.033 and 0.0012 dB, measured 2026-12-24.)
#[test]
fn known_weights_of_orders_2_to_12_are_recovered() {
    let w = log_grid(0.01, 100.0, 300);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut worst = Vec::new();
    for n in 2..=12 {
        for _ in 0..3 {
            let wt = random_weight(n, &mut rng);
            let m: Vec<f64> = w.iter().map(|&x| wt(x)).collect();
            let fit = fit_magnitude(&w, &m, &MagFitOptions::new(n)).unwrap();
            assert_stable_min_phase(&fit.sys);
            assert_eq!(fit.sys.nx(), n);
            worst.push((n, fit.max_err_db));
        }
    }
    eprintln!("max error (dB) per case: {worst:?}");
    for (n, e) in worst {
        assert!(e < 0.1, "order {n}: {e} dB");
    }
}

/// D-scale-like data: positive magnitudes between 1e-2 and 1e2 over four decades (a smooth
/// random walk in log magnitude, as μ's pointwise scalings are). Upper bound within 3 dB at
/// the automatically chosen order, and a plain fit with user weights.
#[test]
fn d_scale_like_data_over_four_decades() {
    let w = log_grid(0.1, 1000.0, 200);
    for seed in 0..4 {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        // Sum of a few random logistic steps: ln d goes between ln 1e-2 and ln 1e2.
        let steps: Vec<(f64, f64, f64)> = (0..4)
            .map(|_| {
                (
                    0.3 * 3000f64.powf(rng.random::<f64>()),
                    rng.random_range(-2.3..2.3),
                    rng.random_range(0.5..2.0),
                )
            })
            .collect();
        let m: Vec<f64> = w
            .iter()
            .map(|&x| {
                let l: f64 = steps
                    .iter()
                    .map(|&(c, h, s)| h * (1.0 / (1.0 + (-(x / c).ln() * s).exp()) - 0.5))
                    .sum();
                l.clamp(-4.6, 4.6).exp()
            })
            .collect();
        let mut opt = MagFitOptions::new(0);
        opt.order = MagOrder::Auto {
            max_order: 8,
            tol_db: 3.0,
        };
        opt.mode = MagFitMode::UpperBound { penalty: 6.0 };
        let fit = fit_magnitude(&w, &m, &opt).unwrap();
        assert_stable_min_phase(&fit.sys);
        let ex = excess_db(&w, &m, &fit.sys);
        eprintln!("seed {seed}: order {} excess {ex:.2} dB", fit.order);
        assert!(fit.met_tolerance && ex <= 3.0, "excess {ex} dB");

        let mut opt = MagFitOptions::new(4);
        opt.weights = Some(w.iter().map(|&x| 1.0 + (x / 10.0).min(10.0)).collect());
        let fit = fit_magnitude(&w, &m, &opt).unwrap();
        assert_stable_min_phase(&fit.sys);
        let got = mag_of(&fit.sys, &w);
        let max_db = got
            .iter()
            .zip(&m)
            .map(|(g, d): (&f64, &f64)| (20.0 * (g / d).log10()).abs())
            .fold(0.0_f64, f64::max);
        assert!((max_db - fit.max_err_db).abs() < 1e-6, "reported error");
    }
}
