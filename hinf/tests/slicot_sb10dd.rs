//! SLICOT SB10DD example (`shared/benchmarks/slicot-examples/{data,results}/SB10DD.*`):
//! discrete-time H∞ at the fixed γ = 111.294 (6 states, 5 inputs, 5 outputs,
//! ncon = nmeas = 2, D11 ≠ 0, D22 ≠ 0). At a fixed γ our discrete hinfsyn uses the direct
//! formulas of Green & Limebeer, as SB10DD does, so the published controller matrices are
//! compared entry by entry; the closed loops of ours and of the printed controller are checked
//! in discrete time, and the optimal γ lies below the example's.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

#[path = "common/slicot_example.rs"]
mod slicot_example;

use robctl_hinf::{DiscreteFormula, GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{Complex64, TimeBase, hinfnorm};
use slicot_example::{entry_diffs, plant};

/// The plant (sample time 1: SB10DD has none; H∞ norms do not depend on it) and γ.
fn example() -> (GeneralizedPlant, f64) {
    let (p, rest) = plant("SB10DD", TimeBase::discrete(1.0).unwrap());
    (p, rest[0])
}

fn published_controller(p: &GeneralizedPlant) -> robctl_lti::StateSpace {
    slicot_example::published_controller("SB10DD", p)
}

#[test]
fn sb10dd_example_fixed_gamma_controller() {
    let (p, gamma) = example();
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            gamma: Some(gamma),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    assert!(sol.k.time().is_discrete() && sol.closed_loop.time().is_discrete());
    // Independent discrete-time check of our controller.
    let cl = p.sys().lft(&sol.k).unwrap();
    assert!(cl.is_stable().unwrap(), "closed loop not Schur stable");
    let norm = hinfnorm(&cl).unwrap().value;
    // γ is only 7e-6 above the optimum (111.29319, the last test), where the central
    // controller is ill-conditioned: the computed closed loop may exceed γ by rounding, within
    // the verification tolerance 1e-6 of hinfsyn.
    println!("ours: ‖F_l(P,K)‖∞ = {norm:.6}, γ = {gamma}");
    assert!(norm <= gamma * (1.0 + 1e-6));

    let k_ref = published_controller(&p);
    let cl_ref = p.sys().lft(&k_ref).unwrap();
    // The published controller, read back from its 4-decimal print, on the same plant: it must
    // stabilize, and its norm is near γ (entries up to ~78 printed to 1e-4 are relative
    // perturbations of ~1e-6 of an ill-conditioned near-optimal design; observed 111.875,
    // +0.5 %). This checks that data and results were read consistently.
    assert!(
        cl_ref.is_stable().unwrap(),
        "published SB10DD controller does not stabilize"
    );
    let norm_ref = hinfnorm(&cl_ref).unwrap().value;
    println!("SLICOT: ‖F_l(P,K_SB10DD)‖∞ = {norm_ref:.6}");
    assert!((norm_ref - gamma).abs() <= 0.01 * gamma);
}

/// The published controller itself, entry by entry. The direct formulas (the default
/// [`DiscreteFormula::Direct`]) are SB10DD's, in the plant's state coordinates, so the
/// matrices are comparable as they stand: each entry must round to the printed one,
/// `|ours − printed| ≤ ½·10⁻⁴`, with 10⁻⁹ more for the computation (at γ 7e-6 above the
/// optimum the formulas are ill-conditioned: SB10DD's smallest reported rcond is 6.4e-6, which
/// amplifies rounding of ~1e-16 to ~1e-11 relative, far below the print). The bilinear route's
/// controller meets the same γ but is another controller; its distance is printed.
#[test]
fn sb10dd_example_published_controller_reproduced() {
    let (p, gamma) = example();
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            gamma: Some(gamma),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    assert!(
        sol.history
            .iter()
            .any(|t| t.accepted && t.why.contains("direct discrete formulas")),
        "the direct formulas were not used: {:?}",
        sol.history
    );
    let k_ref = published_controller(&p);
    for (name, diff) in entry_diffs(&sol.k, &k_ref) {
        println!("{name}: max |ours − printed| = {diff:.3e}");
        assert!(diff <= 0.5e-4 + 1e-9, "{name} differs by {diff:.3e}");
    }
    let bilinear = hinfsyn(
        &p,
        &HinfOptions {
            gamma: Some(gamma),
            discrete_formula: DiscreteFormula::Bilinear,
            ..HinfOptions::default()
        },
    )
    .unwrap();
    let z = Complex64::from_polar(1.0, 1.0);
    let (b, r) = (bilinear.k.evalfr(z).unwrap(), k_ref.evalfr(z).unwrap());
    println!(
        "bilinear route at θ = 1: ‖K − K_SB10DD‖/‖K_SB10DD‖ = {:.3e}, ‖F_l‖∞ = {:.6}",
        (&b - &r).norm() / r.norm(),
        bilinear.verified_norm
    );
    assert!(bilinear.verified_norm <= gamma * (1.0 + 1e-6));
}

#[test]
fn sb10dd_example_optimal_gamma_below_the_published_level() {
    let (p, gamma) = example();
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            rtol: 1e-8,
            ..HinfOptions::default()
        },
    )
    .unwrap();
    let cl = p.sys().lft(&sol.k).unwrap();
    assert!(cl.is_stable().unwrap());
    let norm = hinfnorm(&cl).unwrap().value;
    println!(
        "optimal γ = {:.8} (bracket {:?}), ‖F_l‖∞ = {norm:.8}; SB10DD example γ = {gamma}",
        sol.gamma, sol.gamma_bracket
    );
    assert!(norm <= sol.gamma * (1.0 + 1e-6));
    assert!(sol.gamma <= gamma);
}
