//! Discrete-time hinfsyn on random plants: the direct formulas (Green & Limebeer, as SLICOT
//! SB10DD) give a Schur-stable closed loop below γ, checked here independently in discrete
//! time, at the optimum and at a suboptimal γ; the bilinear route gives another controller
//! meeting the same γ. The discrete H2 controller (SB10SD formulas) reaches its predicted
//! optimum, and perturbing it does not lower the norm.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

#[path = "common/random.rs"]
mod random;

use nalgebra::DMatrix;
use proptest::prelude::*;
use robctl_hinf::{DiscreteFormula, Error, GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{StateSpace, TimeBase, hinfnorm};

/// A random discrete plant (sample time 0.1) of `common/random.rs`'s family, `A` scaled by
/// 0.8 (not required to be stable).
fn random_plant(n: usize, nw: usize, nz: usize, v: &[f64]) -> GeneralizedPlant {
    let (a, b, c, d) = random::plant_matrices(n, nw, nz, v, 0.8);
    let sys = StateSpace::with_time(a, b, c, d, TimeBase::discrete(0.1).unwrap()).unwrap();
    GeneralizedPlant::new(sys, 1, 1).unwrap()
}

/// The closed loop of `k`, built and checked here: Schur stable, and its norm.
fn closed_loop_norm(p: &GeneralizedPlant, k: &StateSpace) -> f64 {
    let cl = p.sys().lft(k).unwrap();
    assert!(cl.time().is_discrete());
    assert!(cl.is_stable().unwrap(), "closed loop not Schur stable");
    hinfnorm(&cl).unwrap().value
}

fn used_direct(h: &[robctl_hinf::GammaTrial]) -> bool {
    h.iter()
        .any(|t| t.accepted && t.why.contains("direct discrete formulas"))
}

proptest! {
    #![proptest_config(random::config(24, 0xd15c_0e7e))]
    #[test]
    fn direct_discrete_controller_is_stabilizing_and_below_gamma(
        n in 1usize..6, nw in 1usize..3, nz in 1usize..3,
        v in proptest::collection::vec(-1.0f64..1.0, 64),
    ) {
        let p = random_plant(n, nw, nz, &v);
        let sol = match hinfsyn(&p, &HinfOptions::default()) {
            Ok(s) => s,
            // Random data may violate A1/A3/A4 (rare): that must be reported, not hidden.
            Err(Error::Assumption { .. }) => { prop_assume!(false); unreachable!() }
            Err(e) => { prop_assert!(false, "unexpected error {}", e); unreachable!() }
        };
        let norm = closed_loop_norm(&p, &sol.k);
        prop_assert!(norm <= sol.gamma * (1.0 + 1e-6), "‖F_l‖∞ = {} > γ = {}", norm, sol.gamma);
        // At 1.2·γ_opt the existence conditions hold with margin: the direct formulas must
        // succeed (no fallback), and the loop is strictly below that γ.
        let g = 1.2 * sol.gamma;
        let fixed = |f| HinfOptions { gamma: Some(g), discrete_formula: f, ..HinfOptions::default() };
        let direct = hinfsyn(&p, &fixed(DiscreteFormula::Direct)).unwrap();
        prop_assert!(used_direct(&direct.history), "{:?}", direct.history);
        prop_assert!(closed_loop_norm(&p, &direct.k) < g);
        // X∞ and Z∞ of the direct formulas are positive semidefinite.
        for x in [&direct.x_inf, &direct.y_inf] {
            let lmin = x.clone().symmetric_eigenvalues().min();
            prop_assert!(lmin >= -1e-9 * x.norm().max(1.0), "λ_min = {}", lmin);
        }
        let bilinear = hinfsyn(&p, &fixed(DiscreteFormula::Bilinear)).unwrap();
        prop_assert!(!used_direct(&bilinear.history));
        prop_assert!(closed_loop_norm(&p, &bilinear.k) < g);
    }
}

/// `k` with every matrix entry perturbed by `eps` times a fixed pseudo-random pattern.
fn perturbed(k: &StateSpace, eps: f64, seed: u64) -> StateSpace {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut pert = |m: &DMatrix<f64>| m.map(|v| v + eps * (1.0 + v.abs()) * next());
    StateSpace::with_time(pert(k.a()), pert(k.b()), pert(k.c()), pert(k.d()), k.time()).unwrap()
}

proptest! {
    #![proptest_config(random::config(24, 0xd15c_0e72))]
    /// Discrete h2syn: the closed-loop H2 norm (lti's h2norm, recomputed here) equals the
    /// predicted optimum, and no perturbation of the controller lowers it (a first-order
    /// decrease of size ~1e-5 would show; the second-order increase is ~1e-10).
    #[test]
    fn discrete_h2_controller_is_optimal(
        n in 1usize..6, nw in 1usize..3, nz in 1usize..3,
        v in proptest::collection::vec(-1.0f64..1.0, 64),
    ) {
        let p = random_plant(n, nw, nz, &v);
        let sol = match robctl_hinf::h2syn(&p) {
            Ok(s) => s,
            Err(Error::Assumption { .. }) => { prop_assume!(false); unreachable!() }
            Err(e) => { prop_assert!(false, "unexpected error {}", e); unreachable!() }
        };
        prop_assert!(sol.k.time().is_discrete());
        let cl = p.sys().lft(&sol.k).unwrap();
        prop_assert!(cl.is_stable().unwrap());
        let norm = robctl_lti::h2norm(&cl).unwrap();
        // 1e-9 relative, and 1e-12 absolute for an optimum of 0 (y measuring w exactly; the
        // random plants' entries are O(1)).
        prop_assert!((norm - sol.predicted_norm).abs() <= 1e-9 * norm + 1e-12,
            "‖F_l‖₂ = {} vs predicted {}", norm, sol.predicted_norm);
        for seed in 1..=6u64 {
            let cl = p.sys().lft(&perturbed(&sol.k, 1e-5, seed)).unwrap();
            if cl.is_stable().unwrap() {
                let other = robctl_lti::h2norm(&cl).unwrap();
                prop_assert!(other >= norm * (1.0 - 1e-9) - 1e-12, "perturbed {} < optimal {}", other, norm);
            }
        }
    }
}

/// Edge cases: a static discrete plant (no states), and a first-order one with `D11 = 0`,
/// `D22 = 0`; both formulas, H∞ and H2, give a stabilizing controller meeting the level.
#[test]
fn static_and_first_order_discrete_plants() {
    use nalgebra::dmatrix;
    let dt = TimeBase::discrete(0.5).unwrap();
    // z = [w + u; u], y = w: u = k·y gives ‖T_zw‖² = (1 + k)² + k², least at k = −1/2:
    // γ_opt = ‖T_zw‖₂,opt = 1/√2 (a static problem: the H∞ and H2 norms coincide).
    let sys = StateSpace::with_time(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 2),
        DMatrix::zeros(3, 0),
        dmatrix![1.0, 1.0; 0.0, 1.0; 1.0, 0.0],
        dt,
    )
    .unwrap();
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    let sol = hinfsyn(&p, &HinfOptions::default()).unwrap();
    let opt = 0.5f64.sqrt();
    assert!(sol.k.nx() == 0 && sol.verified_norm <= sol.gamma * (1.0 + 1e-6));
    assert!((sol.gamma - opt).abs() <= 2e-4 * opt, "γ = {}", sol.gamma);
    let h2 = robctl_hinf::h2syn(&p).unwrap();
    assert!((h2.norm - opt).abs() <= 1e-12 && (h2.predicted_norm - opt).abs() <= 1e-12);
    assert!((h2.k.d()[(0, 0)] + 0.5).abs() <= 1e-12);
    // x⁺ = 1.2x + w + u, z = [x; u], y = x + 0.1w (unstable open loop).
    let sys = StateSpace::with_time(
        dmatrix![1.2],
        dmatrix![1.0, 1.0],
        dmatrix![1.0; 0.0; 1.0],
        dmatrix![0.0, 0.0; 0.0, 1.0; 0.1, 0.0],
        dt,
    )
    .unwrap();
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    let sol = hinfsyn(&p, &HinfOptions::default()).unwrap();
    assert!(used_direct(&sol.history), "{:?}", sol.history);
    assert!(closed_loop_norm(&p, &sol.k) <= sol.gamma * (1.0 + 1e-6));
    let h2 = robctl_hinf::h2syn(&p).unwrap();
    assert!(p.sys().lft(&h2.k).unwrap().is_stable().unwrap());
}

/// A singular discrete plant: `u` reaches only `x₂` and `z = x₁`, so `u → z` vanishes and
/// the standing assumptions fail (on the bilinear image, where they are checked: `D12`
/// becomes `D12 − C1(I + A)⁻¹B2 = 0`). The default call names the failed assumption; with
/// regularization the discrete plant itself is augmented (`ε·u` in `z`, `ε·v` in `y`), its
/// controller comes from the direct formulas and is verified on the original plant, whose
/// optimum is `‖w → x₁‖∞ = 1/(1 − 0.5) = 2` (u cannot help; it only has to stabilize `x₂`).
#[test]
fn singular_discrete_plant_regularized() {
    use nalgebra::dmatrix;
    // x₁⁺ = 0.5x₁ + w, x₂⁺ = 1.2x₂ + u, z = x₁, y = x₂ + w.
    let sys = StateSpace::with_time(
        dmatrix![0.5, 0.0; 0.0, 1.2],
        dmatrix![1.0, 0.0; 0.0, 1.0],
        dmatrix![1.0, 0.0; 0.0, 1.0],
        dmatrix![0.0, 0.0; 1.0, 0.0],
        TimeBase::discrete(0.1).unwrap(),
    )
    .unwrap();
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    match hinfsyn(&p, &HinfOptions::default()) {
        Err(Error::Assumption { id, why }) => {
            assert!(matches!(id, "A2" | "A3"), "{id}: {why}");
            assert!(why.contains("bilinear image"), "{why}");
        }
        other => panic!("expected an assumption error, got {other:?}"),
    }
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            regularize: Some(1e-3),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    assert!(sol.k.time().is_discrete());
    assert!(used_direct(&sol.history), "{:?}", sol.history);
    let norm = closed_loop_norm(&p, &sol.k);
    // verify() computes the norm to 1e-7 relative (0.1 of its tolerance), ours to 1e-10.
    assert!(
        (norm - sol.verified_norm).abs() <= 2e-7 * norm,
        "{norm} vs {}",
        sol.verified_norm
    );
    assert!(
        (2.0 * (1.0 - 1e-6)..=2.0 * 1.01).contains(&norm),
        "‖F_l‖∞ = {norm}"
    );
}
