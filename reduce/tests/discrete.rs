//! Discrete-time models: Hankel singular values from the discrete Gramians, balanced
//! truncation / singular perturbation with their bounds, and Hankel-norm approximation through
//! the bilinear map, on seeded random stable and unstable systems.

#![allow(clippy::unwrap_used)] // Test helpers.

use nalgebra::DMatrix;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robctl_lti::{Complex64, StateSpace, dlyap};
use robctl_reduce::{Method, Order, balred, hankelmr, hsvd};

fn randm(rng: &mut ChaCha8Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}

/// A random discrete model whose spectral radius is `rho` (the matrix is scaled).
fn random_dsys(seed: u64, n: usize, m: usize, p: usize, rho: f64) -> StateSpace {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let a = randm(&mut rng, n, n);
    let ev = robctl_lti::linalg::eigvals(&a).unwrap();
    let r = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    StateSpace::new_discrete(
        a * (rho / r),
        randm(&mut rng, n, m),
        randm(&mut rng, p, n),
        randm(&mut rng, p, m),
        0.05,
    )
    .unwrap()
}

const METHODS: [Method; 3] = [
    Method::SqrtBalanced,
    Method::BalancingFree,
    Method::SingularPerturbation,
];

/// `σᵢ = √λᵢ(PQ)` from the explicit discrete Gramians (`dlyap`): an independent route.
fn hsv_explicit(g: &StateSpace) -> Vec<f64> {
    let (a, b, c, _) = g.matrices();
    let p = dlyap(a, &(b * b.transpose())).unwrap().x;
    let q = dlyap(&a.transpose(), &(c.transpose() * c)).unwrap().x;
    let mut ev: Vec<f64> = robctl_lti::linalg::eigvals(&(p * q))
        .unwrap()
        .iter()
        .map(|z| z.re.max(0.0).sqrt())
        .collect();
    ev.sort_by(|x, y| y.total_cmp(x));
    ev
}

#[test]
fn hsv_agree_with_explicit_gramians() {
    for seed in 0..8 {
        let g = random_dsys(seed, 7, 2, 2, 0.9);
        let got = hsvd(&g).unwrap().hsv;
        let want = hsv_explicit(&g);
        // The explicit product PQ loses relative accuracy in the small values; the leading
        // ones agree to a multiple of ε·κ.
        for (s, w) in got.iter().zip(&want).take(3) {
            assert!((s - w).abs() <= 1e-9 * want[0], "seed {seed}: {s} vs {w}");
        }
    }
}

#[test]
fn spa_matches_dc_gain_at_z_equal_one() {
    let g = random_dsys(3, 8, 1, 2, 0.8);
    let red = balred(&g, Order::Fixed(3), Method::SingularPerturbation).unwrap();
    let one = Complex64::new(1.0, 0.0);
    let (g1, r1) = (g.evalfr(one).unwrap(), red.sys.evalfr(one).unwrap());
    assert!((&g1 - &r1).norm() <= 1e-11 * g1.norm());
    assert!(red.sys.time().is_discrete());
}

#[test]
fn unstable_discrete_part_is_kept() {
    // Stable part (radius 0.7) plus one pole at z = 1.5.
    let gs = random_dsys(11, 6, 1, 1, 0.7);
    let (a, b, c, d) = gs.matrices();
    let n = a.nrows();
    let mut a2 = DMatrix::zeros(n + 1, n + 1);
    a2.view_mut((0, 0), (n, n)).copy_from(a);
    a2[(n, n)] = 1.5;
    let mut b2 = DMatrix::from_element(n + 1, 1, 1.0);
    b2.view_mut((0, 0), (n, 1)).copy_from(b);
    let mut c2 = DMatrix::from_element(1, n + 1, 1.0);
    c2.view_mut((0, 0), (1, n)).copy_from(c);
    let g = StateSpace::new_discrete(a2, b2, c2, d.clone(), 0.05).unwrap();
    let h = hsvd(&g).unwrap();
    assert_eq!(h.n_unstable, 1);
    for red in METHODS.map(|m| balred(&g, Order::Fixed(3), m).unwrap()) {
        assert_eq!((red.sys.nx(), red.n_unstable), (3, 1));
        assert!(red.err_hinf <= red.bound * (1.0 + 1e-8));
        assert!(
            red.sys
                .poles()
                .unwrap()
                .iter()
                .any(|p| (p.norm() - 1.5).abs() < 1e-12)
        );
    }
    let hr = hankelmr(&g, Order::Fixed(3)).unwrap();
    assert_eq!(hr.reduced.sys.nx(), 3);
    assert!(hr.reduced.err_hinf <= hr.reduced.bound * (1.0 + 1e-8));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// σ_{r+1} ≤ ‖G − Gr‖∞ ≤ 2Σtail for truncation and SPA; for Hankel-norm approximation
    /// the Hankel norm of the error is σ_{r+1} (Glover 1984 Thm 7.2, carried over by the
    /// bilinear map) and σ_{r+1} ≤ ‖G − Gh‖∞ ≤ the returned bound. Slack 1e-8: hinfnorm's
    /// 1e-10 tolerance and the rounding in G − Gr.
    #[test]
    fn bounds_hold_on_stable_discrete_systems(seed in 0u64..10_000, n in 2usize..=8,
            m in 1usize..=3, p in 1usize..=3, rfrac in 0.0f64..1.0, rho in 0.3f64..0.97) {
        let g = random_dsys(seed, n, m, p, rho);
        let r = ((n as f64) * rfrac) as usize;
        let hs = hsvd(&g).unwrap().hsv;
        // Skip near-multiple σ_{r+1} (the dilation's order test is then ill-conditioned);
        // proptest draws another case.
        prop_assume!(r == 0 || r >= n || hs[r - 1] > hs[r] * (1.0 + 1e-6));
        for method in METHODS {
            let red = balred(&g, Order::Fixed(r), method).unwrap();
            prop_assert!(red.sys.time().is_discrete());
            prop_assert!(red.err_hinf <= red.bound * (1.0 + 1e-8) + 1e-12,
                "{method:?} r={r}: {} > {}", red.err_hinf, red.bound);
            prop_assert!(red.err_hinf >= red.lower_bound * (1.0 - 1e-8),
                "{method:?} r={r}: {} < {}", red.err_hinf, red.lower_bound);
        }
        let h = hankelmr(&g, Order::Fixed(r)).unwrap();
        let gh = &h.reduced.sys;
        prop_assert!(gh.time().is_discrete() && gh.nx() == r.min(hs.len()));
        prop_assert!(gh.poles().unwrap().iter().all(|z| z.norm() < 1.0));
        prop_assert!(h.reduced.err_hinf <= h.reduced.bound * (1.0 + 1e-8) + 1e-12);
        prop_assert!(h.reduced.err_hinf >= h.hankel_error * (1.0 - 1e-8));
        if r < n {
            let e = hsvd(&(&g - gh).unwrap()).unwrap().hsv[0];
            prop_assert!((e - hs[r]).abs() <= 1e-7 * hs[r] + 1e-12 * hs[0],
                "r={r}: ‖G − Gh‖_H = {e}, σ = {}", hs[r]);
        }
    }

    /// Reduction to full order reproduces G (every method).
    #[test]
    fn full_order_reproduces_discrete_g(seed in 0u64..10_000, n in 1usize..=6) {
        let g = random_dsys(seed, n, 2, 2, 0.8);
        let z = Complex64::from_polar(1.0, 0.7);
        let g0 = g.evalfr(z).unwrap();
        for method in METHODS {
            let red = balred(&g, Order::Fixed(n), method).unwrap();
            let dev = (red.sys.evalfr(z).unwrap() - &g0).norm();
            prop_assert!(dev <= 1e-9 * (1.0 + g0.norm()), "{method:?}: {dev}");
        }
        let h = hankelmr(&g, Order::Fixed(n)).unwrap();
        let dev = (h.reduced.sys.evalfr(z).unwrap() - &g0).norm();
        prop_assert!(dev <= 1e-9 * (1.0 + g0.norm()), "hankel: {dev}");
    }
}
