//! `ControllerFormula::Descriptor` against the default `Central`: the same controller where
//! `I − γ⁻²Y∞X∞` is well conditioned (random plants, γ = 1.2·γ_opt), and a verified,
//! lower-order controller where it is singular (γ at the optimum of a coupling-limited
//! problem, where the central formula's `Z` blows up).

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

#[path = "common/random.rs"]
mod random;

use nalgebra::dmatrix;
use proptest::prelude::*;
use robctl_hinf::{ControllerFormula, Error, GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{Complex64, StateSpace, hinfnorm};

fn random_plant(n: usize, nw: usize, nz: usize, v: &[f64]) -> GeneralizedPlant {
    let (a, b, c, d) = random::plant_matrices(n, nw, nz, v, 1.0);
    GeneralizedPlant::new(StateSpace::new(a, b, c, d).unwrap(), 1, 1).unwrap()
}

fn with(formula: ControllerFormula, gamma: Option<f64>, rtol: f64) -> HinfOptions {
    HinfOptions {
        gamma,
        rtol,
        formula,
        ..HinfOptions::default()
    }
}

proptest! {
    #![proptest_config(random::config(24, 0xde5c_0001))]
    #[test]
    fn descriptor_and_central_agree_away_from_the_optimum(
        n in 1usize..6, nw in 1usize..3, nz in 1usize..3,
        v in proptest::collection::vec(-1.0f64..1.0, 64),
    ) {
        let p = random_plant(n, nw, nz, &v);
        let opt = match hinfsyn(&p, &HinfOptions::default()) {
            Ok(s) => s.gamma,
            Err(Error::Assumption { .. }) => { prop_assume!(false); unreachable!() }
            Err(e) => { prop_assert!(false, "unexpected error {}", e); unreachable!() }
        };
        let g = 1.2 * opt;
        let kc = hinfsyn(&p, &with(ControllerFormula::Central, Some(g), 1e-4)).unwrap();
        let kd = hinfsyn(&p, &with(ControllerFormula::Descriptor, Some(g), 1e-4)).unwrap();
        prop_assert_eq!(kd.k.nx(), kc.k.nx());
        let cl = p.sys().lft(&kd.k).unwrap();
        prop_assert!(cl.is_stable().unwrap());
        prop_assert!(hinfnorm(&cl).unwrap().value < g);
        for w in [0.0, 0.5, 3.0] {
            let s = Complex64::new(0.0, w);
            let (a, b) = (kc.k.evalfr(s).unwrap(), kd.k.evalfr(s).unwrap());
            prop_assert!((&a - &b).norm() <= 1e-8 * a.norm().max(1.0), "at ω = {}: {} vs {}", w, a, b);
        }
    }
}

/// `ẋ = x + 0.5w + u`, `z = [x; u]`, `y = x + w` (the `hinfsyn` doc example): at its
/// optimum the coupling condition binds, so `I − γ⁻²Y∞X∞` is singular and the optimal
/// controller is static. The descriptor formula at the bracket's upper end (rtol 1e-12)
/// returns it with order 0, verified; the central formula's `Z` is ~1e12 there.
#[test]
fn descriptor_gives_the_reduced_optimal_controller() {
    let sys = StateSpace::new(
        dmatrix![1.0],
        dmatrix![0.5, 1.0],
        dmatrix![1.0; 0.0; 1.0],
        dmatrix![0.0, 0.0; 0.0, 1.0; 1.0, 0.0],
    )
    .unwrap();
    let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
    let d = hinfsyn(&p, &with(ControllerFormula::Descriptor, None, 1e-12)).unwrap();
    let c = hinfsyn(&p, &with(ControllerFormula::Central, None, 1e-12)).unwrap();
    println!(
        "descriptor: γ = {:.14}, order {}, ‖F_l‖∞ = {:.14}; central: γ = {:.14}, order {}, ‖F_l‖∞ = {:.14}",
        d.gamma,
        d.k.nx(),
        d.verified_norm,
        c.gamma,
        c.k.nx(),
        c.verified_norm
    );
    for t in &d.history[d.history.len().saturating_sub(3)..] {
        println!("  {} {} {}", t.gamma, t.accepted, t.why);
    }
    assert_eq!((d.k.nx(), c.k.nx()), (0, 1));
    // The bracket's lower end failed the coupling condition: it is the one that binds.
    assert!(
        d.history
            .iter()
            .any(|t| !t.accepted && t.why.starts_with("ρ(X∞Y∞)"))
    );
    let cl = p.sys().lft(&d.k).unwrap();
    assert!(cl.is_stable().unwrap());
    // Both near-optimal controllers verify within hinfsyn's 1e-6 (the Riccati solutions are
    // at the edge of their existence here: measured excess 4.0e-7 static, 2.0e-7 central).
    assert!(hinfnorm(&cl).unwrap().value <= d.gamma * (1.0 + 1e-6));
}
