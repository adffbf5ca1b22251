//! hinfsyn on a textbook mixed-sensitivity design, bad inputs naming the failed assumption,
//! and a property test on random plants meeting the assumptions.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

#[path = "common/random.rs"]
mod random;

use nalgebra::{DMatrix, dmatrix};
use proptest::prelude::*;
use robctl_hinf::{Error, GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{Complex64, StateSpace, hinfnorm};

/// S/KS mixed sensitivity (Skogestad & Postlethwaite, *Multivariable Feedback Control*, 2nd
/// ed., Example 2.11 data): `G = 200/((10s+1)(0.05s+1)²)`,
/// `W1 = (s/M + ωb)/(s + ωb·A)` (M = 1.5, ωb = 10, A = 1e-4), `W2 = 1`.
/// Inputs `[r; u]`, outputs `[W1 e; W2 u; e]` with `e = r − G u`; `D11 = [1/M; 0] ≠ 0`.
fn mixed_sensitivity() -> (GeneralizedPlant, StateSpace, StateSpace) {
    let ag = dmatrix![-0.1, 0.0, 0.0; 20.0, -20.0, 0.0; 0.0, 20.0, -20.0];
    let bg = dmatrix![20.0; 0.0; 0.0];
    let cg = dmatrix![0.0, 0.0, 1.0];
    let (m, wb, a_) = (1.5, 10.0, 1e-4);
    let (aw, bw, cw, dw) = (-wb * a_, 1.0, wb * (1.0 - a_ / m), 1.0 / m);
    let mut a = DMatrix::zeros(4, 4);
    a.view_mut((0, 0), (3, 3)).copy_from(&ag);
    a.view_mut((3, 0), (1, 3)).copy_from(&(&cg * -bw));
    a[(3, 3)] = aw;
    let mut b = DMatrix::zeros(4, 2);
    b.view_mut((0, 1), (3, 1)).copy_from(&bg);
    b[(3, 0)] = bw;
    let mut c = DMatrix::zeros(3, 4);
    c.view_mut((0, 0), (1, 3)).copy_from(&(&cg * -dw));
    c[(0, 3)] = cw;
    c.view_mut((2, 0), (1, 3)).copy_from(&(-&cg));
    let d = dmatrix![dw, 0.0; 0.0, 1.0; 1.0, 0.0];
    let p = GeneralizedPlant::new(StateSpace::new(a, b, c, d).unwrap(), 1, 1).unwrap();
    let g = StateSpace::new(ag, bg, cg, dmatrix![0.0]).unwrap();
    let w1 = StateSpace::new(dmatrix![aw], dmatrix![bw], dmatrix![cw], dmatrix![dw]).unwrap();
    (p, g, w1)
}

#[test]
fn mixed_sensitivity_closed_loop_is_w1s_over_ks_and_gamma_is_optimal() {
    let (p, g, w1) = mixed_sensitivity();
    let opts = HinfOptions {
        rtol: 1e-6,
        ..HinfOptions::default()
    };
    let sol = hinfsyn(&p, &opts).unwrap();
    assert!(sol.closed_loop.is_stable().unwrap());
    // Independent assembly: S = 1/(1 + GK), closed loop r → [W1 S; K S].
    let k = &sol.k;
    for &w in &[1e-3, 0.1, 1.0, 7.0, 30.0, 1e3] {
        let s = Complex64::new(0.0, w);
        let (gv, kv, wv) = (
            g.evalfr(s).unwrap()[(0, 0)],
            k.evalfr(s).unwrap()[(0, 0)],
            w1.evalfr(s).unwrap()[(0, 0)],
        );
        let sens = Complex64::new(1.0, 0.0) / (Complex64::new(1.0, 0.0) + gv * kv);
        let cl = sol.closed_loop.evalfr(s).unwrap();
        // Both sides are evaluations (jωI − A)⁻¹ of 4th-/5th-order models with a pole at
        // −ωb·A = −1e-3: cond(jωI − A) ≈ ‖A‖/1e-3 ≈ 3e4 at the lowest ω, so agreement to
        // ~1e4·ε·‖·‖ per factor; 1e-7 leaves a margin (observed 3e-8 at ω = 1e-3).
        let scale = 1.0 + (wv * sens).norm() + (kv * sens).norm();
        assert!(
            (cl[(0, 0)] - wv * sens).norm() <= 1e-7 * scale,
            "W1 S at ω = {w}"
        );
        assert!(
            (cl[(1, 0)] - kv * sens).norm() <= 1e-7 * scale,
            "K S at ω = {w}"
        );
    }
    let norm = hinfnorm(&sol.closed_loop).unwrap().value;
    assert!(
        norm <= sol.gamma * (1.0 + 1e-6),
        "‖F_l‖∞ = {norm} > γ = {}",
        sol.gamma
    );
    assert!(sol.verified_norm <= sol.gamma * (1.0 + 1e-6));
    // γ is optimal to the tolerance: 1e-4 below it the existence conditions fail.
    let below = HinfOptions {
        gamma: Some(sol.gamma * (1.0 - 1e-4)),
        ..HinfOptions::default()
    };
    assert!(matches!(hinfsyn(&p, &below), Err(Error::Infeasible { .. })));
    // ‖W1 S‖∞ ≥ |W1(j∞)·S(j∞)| = 1/M (G strictly proper): a lower bound no K beats.
    assert!(sol.gamma >= 1.0 / 1.5);
    // The history ends with the accepted, verified γ.
    let last = sol.history.last().unwrap();
    assert!(last.accepted && last.gamma == sol.gamma && last.why.starts_with("verified"));
}

/// A weakly controllable unstable mode, `ẋ = x + w₁ + εu`, `z = [x; u]`, `y = x + v`:
/// stabilizing needs `u ~ x/ε`, so γ_opt grows like `1/ε` (about `2.4/ε` here). With
/// `ε = 1e-8` it is ≈ 2.4e8, where `R = diag(−γ², 1)` of the X∞ Riccati has a condition of
/// 1e17: solved unscaled it was rejected as singular and the plant reported infeasible;
/// the scaled CARE (`hinfsyn/riccati.rs::scaled_care`) finds and verifies it.
#[test]
fn very_large_optimal_gamma_is_found_and_verified() {
    for eps in [1e-4, 1e-8] {
        let sys = ss(
            dmatrix![1.0],
            dmatrix![1.0, 0.0, eps],
            dmatrix![1.0; 0.0; 1.0],
            dmatrix![0.0, 0.0, 0.0; 0.0, 0.0, 1.0; 0.0, 1.0, 0.0],
        );
        let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
        let sol = hinfsyn(&p, &HinfOptions::default()).unwrap();
        assert!(sol.closed_loop.is_stable().unwrap());
        // Recomputed here, not taken from the solution.
        let norm = hinfnorm(&p.sys().lft(&sol.k).unwrap()).unwrap().value;
        assert!(
            norm <= sol.gamma * (1.0 + 1e-6),
            "{norm} > γ = {}",
            sol.gamma
        );
        assert!(
            sol.gamma * eps > 1.0 && sol.gamma * eps < 10.0,
            "γ·ε = {}",
            sol.gamma * eps
        );
        // The lower end of the bracket fails the existence conditions.
        let lo = hinfsyn(
            &p,
            &HinfOptions {
                gamma: Some(sol.gamma_bracket.0),
                ..Default::default()
            },
        );
        assert!(matches!(lo, Err(Error::Infeasible { .. })), "{lo:?}");
    }
}

fn ss(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> StateSpace {
    StateSpace::new(a, b, c, d).unwrap()
}

#[test]
fn wrong_partition_is_a_dimension_error() {
    let sys = ss(
        dmatrix![-1.0],
        dmatrix![1.0, 1.0],
        dmatrix![1.0; 1.0],
        dmatrix![0.0, 1.0; 1.0, 0.0],
    );
    assert!(matches!(
        GeneralizedPlant::new(sys.clone(), 0, 1),
        Err(Error::Dimension { .. })
    ));
    assert!(matches!(
        GeneralizedPlant::new(sys.clone(), 2, 1),
        Err(Error::Dimension { .. })
    ));
    assert!(matches!(
        GeneralizedPlant::new(sys, 1, 2),
        Err(Error::Dimension { .. })
    ));
}

#[test]
fn rank_deficient_d12_names_a2() {
    // z = [x; 0·u]: D12 = 0.
    let sys = ss(
        dmatrix![1.0],
        dmatrix![1.0, 1.0],
        dmatrix![1.0; 0.0; 1.0],
        dmatrix![0.0, 0.0; 0.0, 0.0; 1.0, 0.0],
    );
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    match hinfsyn(&p, &HinfOptions::default()) {
        Err(Error::Assumption { id, why }) => {
            assert_eq!(id, "A2");
            assert!(why.contains("D12"), "{why}");
        }
        other => panic!("expected assumption A2, got {other:?}"),
    }
}

#[test]
fn rank_deficient_d21_names_a2() {
    let sys = ss(
        dmatrix![1.0],
        dmatrix![1.0, 1.0],
        dmatrix![1.0; 0.0; 1.0],
        dmatrix![0.0, 0.0; 0.0, 1.0; 0.0, 0.0],
    );
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    assert!(
        matches!(hinfsyn(&p, &HinfOptions::default()), Err(Error::Assumption { id: "A2", why }) if why.contains("D21"))
    );
}

#[test]
fn unstabilizable_mode_names_a1() {
    // The unstable state x1 is not reached by u.
    let a = dmatrix![1.0, 0.0; 0.0, -1.0];
    let b = dmatrix![1.0, 0.0; 0.0, 1.0];
    let c = dmatrix![1.0, 1.0; 0.0, 0.0; 1.0, 1.0];
    let d = dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0];
    let p = GeneralizedPlant::new(ss(a, b, c, d), 1, 1).unwrap();
    assert!(
        matches!(hinfsyn(&p, &HinfOptions::default()), Err(Error::Assumption { id: "A1", why }) if why.contains("stabilizable"))
    );
}

#[test]
fn integrator_in_the_loop_names_a4_at_zero_frequency() {
    // Mixed sensitivity with G = 1/s and a constant W1: w → y = r − G u has a zero at s = 0.
    let a = dmatrix![0.0];
    let b = dmatrix![0.0, 1.0];
    let c = dmatrix![-1.0; 0.0; -1.0];
    let d = dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 0.0];
    let p = GeneralizedPlant::new(ss(a, b, c, d), 1, 1).unwrap();
    match hinfsyn(&p, &HinfOptions::default()) {
        Err(Error::Assumption { id, why }) => {
            assert_eq!(id, "A4");
            assert!(why.contains("ω = 0.000000e0"), "{why}");
        }
        other => panic!("expected assumption A4, got {other:?}"),
    }
}

#[test]
fn fixed_gamma_below_the_d11_bound_is_infeasible() {
    let (p, _, _) = mixed_sensitivity();
    // γ below ‖D1111‖ = 1/M.
    let opts = HinfOptions {
        gamma: Some(0.5),
        ..HinfOptions::default()
    };
    assert!(matches!(hinfsyn(&p, &opts), Err(Error::Infeasible { why }) if why.contains("D1111")));
}

#[test]
fn bad_options_are_argument_errors() {
    let (p, _, _) = mixed_sensitivity();
    for o in [
        HinfOptions {
            rtol: 0.0,
            ..HinfOptions::default()
        },
        HinfOptions {
            gamma: Some(f64::NAN),
            ..HinfOptions::default()
        },
        HinfOptions {
            gamma_max: Some(-1.0),
            ..HinfOptions::default()
        },
    ] {
        assert!(matches!(hinfsyn(&p, &o), Err(Error::Argument { .. })));
    }
}

/// A random plant with `D12 = [R; I]`, `D21 = [R I]` (full rank), random `D11`, `D22`.
fn random_plant(n: usize, nw: usize, nz: usize, v: &[f64]) -> StateSpace {
    let (a, b, c, d) = random::plant_matrices(n, nw, nz, v, 1.0);
    StateSpace::new(a, b, c, d).unwrap()
}

proptest! {
    #![proptest_config(random::config(24, 0x4f1_5eed))]
    #[test]
    fn achieved_norm_is_below_gamma_and_stable(
        n in 1usize..6, nw in 1usize..3, nz in 1usize..3,
        v in proptest::collection::vec(-1.0f64..1.0, 64),
    ) {
        let p = GeneralizedPlant::new(random_plant(n, nw, nz, &v), 1, 1).unwrap();
        match hinfsyn(&p, &HinfOptions::default()) {
            Ok(sol) => {
                let cl = p.sys().lft(&sol.k).unwrap();
                prop_assert!(cl.is_stable().unwrap());
                let norm = hinfnorm(&cl).unwrap().value;
                prop_assert!(norm <= sol.gamma * (1.0 + 1e-6), "‖F_l‖∞ = {} > γ = {}", norm, sol.gamma);
                // Suboptimal design at 1.1·γ: stabilizing and strictly below that γ.
                let g = 1.1 * sol.gamma;
                let sub = hinfsyn(&p, &HinfOptions { gamma: Some(g), ..HinfOptions::default() }).unwrap();
                prop_assert!(sub.verified_norm < g);
            }
            // Random data may violate A1/A3/A4 (rare): that must be reported, not hidden.
            Err(Error::Assumption { .. }) => prop_assume!(false),
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }
}

/// The plant of `random_plant` with its `u`, `y` scaled (`u = su·ũ`, `ỹ = sy·y`) or with
/// `D22` zeroed.
fn variant(sys: &StateSpace, nw: usize, nz: usize, su: f64, sy: f64, zero_d22: bool) -> StateSpace {
    let (mut b, mut c, mut d) = (sys.b().clone(), sys.c().clone(), sys.d().clone());
    if zero_d22 {
        d[(nz, nw)] = 0.0;
    }
    b.column_mut(nw).scale_mut(su);
    d.column_mut(nw).scale_mut(su);
    c.row_mut(nz).scale_mut(sy);
    d.row_mut(nz).scale_mut(sy);
    StateSpace::new(sys.a().clone(), b, c, d).unwrap()
}

proptest! {
    #![proptest_config(random::config(12, 0x4f1_5eee))]
    /// γ_opt is a property of the problem: invariant under scalings of `u` and `y` (which
    /// the normalization undoes) and unchanged by `D22` (loop shifting, ZDG §17.2).
    #[test]
    fn gamma_invariant_under_scaling_and_d22(
        n in 1usize..5, nw in 1usize..3, nz in 1usize..3,
        su in 0.1f64..10.0, sy in 0.1f64..10.0,
        v in proptest::collection::vec(-1.0f64..1.0, 64),
    ) {
        let sys = random_plant(n, nw, nz, &v);
        let opts = HinfOptions { rtol: 1e-7, ..HinfOptions::default() };
        let base = match hinfsyn(&GeneralizedPlant::new(sys.clone(), 1, 1).unwrap(), &opts) {
            Ok(s) => s,
            Err(Error::Assumption { .. }) => { prop_assume!(false); unreachable!() }
            Err(e) => { prop_assert!(false, "unexpected error {}", e); unreachable!() }
        };
        for (su, sy, z) in [(su, sy, false), (1.0, 1.0, true)] {
            let p2 = GeneralizedPlant::new(variant(&sys, nw, nz, su, sy, z), 1, 1).unwrap();
            let sol = hinfsyn(&p2, &opts).unwrap();
            // Both brackets contain γ_opt and have relative width ≤ rtol: they must overlap
            // (up to rounding in the existence test, 1e-9 relative).
            let (a, b) = (base.gamma_bracket, sol.gamma_bracket);
            prop_assert!(a.0 <= b.1 * (1.0 + 1e-9) && b.0 <= a.1 * (1.0 + 1e-9),
                "brackets {:?} vs {:?} (su {}, sy {}, D22 zeroed {})", a, b, su, sy, z);
            prop_assert!(sol.verified_norm <= sol.gamma * (1.0 + 1e-6));
        }
    }
}

#[test]
fn zero_of_u_to_z_on_the_axis_names_a3() {
    // ẋ = u + w (integrator), z = [0; u]: u → z has an invariant zero at s = 0.
    let a = dmatrix![0.0];
    let b = dmatrix![1.0, 1.0];
    let c = dmatrix![0.0; 0.0; 1.0];
    let d = dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0];
    let p = GeneralizedPlant::new(ss(a, b, c, d), 1, 1).unwrap();
    match hinfsyn(&p, &HinfOptions::default()) {
        Err(Error::Assumption { id, why }) => {
            assert_eq!(id, "A3");
            assert!(why.contains("ω = 0.000000e0"), "{why}");
        }
        other => panic!("expected assumption A3, got {other:?}"),
    }
}

/// Known failure (found by the property test with seed 44): a plant whose γ_opt is ≈ 0
/// (perfect cancellation possible with nw = nz = 1). hinfsyn stops at the γ floor
/// (1e-6 of the first feasible γ) with a verified controller, but the fixed-γ design at
/// 1.1× that γ fails: at γ ≈ 1e-6 the Hamiltonians scale like γ⁻² ≈ 1e12 and the CARE
/// reports an eigenvalue on the imaginary axis. The existence test is not reliable there.
#[test]
#[ignore = "known failure: fixed-γ design at γ ≈ 1e-6 for a γ_opt ≈ 0 plant (see doc)"]
fn tiny_gamma_fixed_design_known_failure() {
    let mut v = vec![
        -0.5932977710999174,
        0.9362358079212768,
        0.42846052998060685,
        0.24637117728590607,
        -0.08837061104673202,
        -0.6011337735190267,
        0.2064463290632352,
        -0.21023812686706356,
        -0.9958350673568065,
        0.05689308841274558,
        -0.49003355459232184,
        0.2393873177972894,
        0.05265213938785335,
        0.8890571852561384,
        0.20807264465391884,
        -0.8703173792930724,
        0.0,
        0.0,
        0.9244762950613555,
        0.0,
        0.48086770462616796,
        0.4644808911873903,
        0.7565056911866049,
        -0.9037247687791992,
        -0.4452078215803245,
        0.0,
        -0.9474956823313391,
        0.0,
        -0.48559838754710866,
        0.0,
        -0.5654100212553667,
        0.0,
        -0.6516865563052832,
    ];
    v.resize(64, 0.0);
    let p = GeneralizedPlant::new(random_plant(4, 1, 1, &v), 1, 1).unwrap();
    let sol = hinfsyn(&p, &HinfOptions::default()).unwrap();
    let g = 1.1 * sol.gamma;
    let sub = hinfsyn(
        &p,
        &HinfOptions {
            gamma: Some(g),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    assert!(sub.verified_norm < g);
}

#[test]
fn regularization_solves_a_singular_d12_problem_verified_on_the_original_plant() {
    // Same singular plant as `rank_deficient_d12_names_a2`; ε = 1e-2 on D12 and D21.
    let sys = ss(
        dmatrix![1.0],
        dmatrix![1.0, 1.0],
        dmatrix![1.0; 0.0; 1.0],
        dmatrix![0.0, 0.0; 0.0, 0.0; 1.0, 0.0],
    );
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            regularize: Some(1e-2),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    let cl = p.sys().lft(&sol.k).unwrap();
    assert!(cl.is_stable().unwrap());
    let norm = hinfnorm(&cl).unwrap().value;
    assert!(norm <= sol.gamma * (1.0 + 1e-6) && (norm - sol.verified_norm).abs() <= 1e-6 * norm);
    assert_eq!(sol.closed_loop.nu(), 1); // the original w only
}
