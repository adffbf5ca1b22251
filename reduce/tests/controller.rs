//! Controller reduction through the closed loop on an observer-based (LQG) controller of an
//! unstable 16-state plant, in the generalized-plant (LFT) form.

#![allow(clippy::unwrap_used)] // Test helpers.

use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robctl_lti::{CareOptions, StateSpace, care};
use robctl_reduce::{ControllerMethod, ControllerReductionOptions, Method, reduce_controller_lft};

fn randm(rng: &mut ChaCha8Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.random_range(-1.0..1.0))
}

/// A 16-state, 2×2 plant with its rightmost pole at +0.3, the generalized plant
/// `P = [G G; G G]` (input disturbance w, measurement y = z) and the LQG controller
/// `K = (A − BF − LC, L, −F, 0)` in positive feedback `u = K y`.
fn lqg_case() -> (StateSpace, StateSpace) {
    let (n, m, p) = (16, 2, 2);
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut a = randm(&mut rng, n, n) * 2.0;
    let ev = robctl_lti::linalg::eigvals(&a).unwrap();
    let maxre = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    for i in 0..n {
        a[(i, i)] -= maxre - 0.3;
    }
    let b = randm(&mut rng, n, m);
    let c = randm(&mut rng, p, n);
    let opts = CareOptions::default();
    let f = care(
        &a,
        &b,
        &(c.transpose() * &c),
        &DMatrix::identity(m, m),
        &opts,
    )
    .unwrap()
    .k;
    let l = care(
        &a.transpose(),
        &c.transpose(),
        &(&b * b.transpose()),
        &DMatrix::identity(p, p),
        &opts,
    )
    .unwrap()
    .k
    .transpose();
    let ak = &a - &b * &f - &l * &c;
    let k = StateSpace::new(ak, l, -f, DMatrix::zeros(m, p)).unwrap();
    let mut bp = DMatrix::zeros(n, 2 * m);
    bp.columns_mut(0, m).copy_from(&b);
    bp.columns_mut(m, m).copy_from(&b);
    let mut cp = DMatrix::zeros(2 * p, n);
    cp.rows_mut(0, p).copy_from(&c);
    cp.rows_mut(p, p).copy_from(&c);
    let plant = StateSpace::new(a, bp, cp, DMatrix::zeros(2 * p, 2 * m)).unwrap();
    (plant, k)
}

#[test]
fn lqg_controller_sweep() {
    let (p, k) = lqg_case();
    let k_unstable = k.poles().unwrap().iter().filter(|z| z.re >= 0.0).count();
    for method in [
        ControllerMethod::Hankel,
        ControllerMethod::Balanced(Method::SqrtBalanced),
        ControllerMethod::Balanced(Method::SingularPerturbation),
    ] {
        let opts = ControllerReductionOptions {
            method,
            rel_tol: 0.05,
            ..Default::default()
        };
        let red = reduce_controller_lft(&p, &k, &opts).unwrap();
        assert_eq!(red.n_unstable, k_unstable);
        assert_eq!(red.checks.len(), k.nx() - k_unstable);
        for c in &red.checks {
            // Each reported stability verdict and difference is recomputed from Kr alone.
            let t = p.lft(&c.kr).unwrap();
            let stable = t.poles().unwrap().iter().all(|z| z.re < 0.0);
            assert_eq!(stable, c.stable, "{method:?} r={}", c.requested);
            assert!(c.kr.nx() <= c.requested);
            assert!(c.k_err_hinf <= c.k_bound * (1.0 + 1e-8) + 1e-12);
        }
        let chosen = red
            .chosen
            .expect("some order within 5 % for an LQG controller");
        let best = &red.checks[chosen];
        assert!(best.stable && best.cl_diff_rel <= opts.rel_tol);
        assert!(
            red.checks[..chosen]
                .iter()
                .all(|c| !c.stable || c.cl_diff_rel > opts.rel_tol)
        );
        let line: Vec<String> = red
            .checks
            .iter()
            .map(|c| {
                format!(
                    "{}:{}",
                    c.requested,
                    if c.stable {
                        format!("{:.1e}", c.cl_diff_rel)
                    } else {
                        "unstable".into()
                    }
                )
            })
            .collect();
        eprintln!(
            "{method:?}: K has {} states ({} unstable); chosen order {} (‖ΔT‖∞/‖T‖∞ = {:.2e}); {}",
            k.nx(),
            k_unstable,
            best.kr.nx(),
            best.cl_diff_rel,
            line.join(" ")
        );
    }
}
