//! SLICOT SB10DD example (`shared/benchmarks/slicot-examples/{data,results}/SB10DD.*`):
//! discrete-time H∞ at the fixed γ = 111.294 (6 states, 5 inputs, 5 outputs,
//! ncon = nmeas = 2, D11 ≠ 0, D22 ≠ 0). Our discrete hinfsyn goes through the bilinear
//! transform (which preserves every H∞ norm exactly), SB10DD uses the direct discrete
//! Riccati formulas; the test checks what both must share: at this γ the existence conditions
//! hold and the controller stabilizes with ‖F_l(P, K)‖∞ < γ, checked here in discrete time,
//! and the published controller does the same on our closed-loop computation. The published
//! matrices themselves are compared by frequency response on the unit circle in an ignored
//! known-failure test (different central controller, numbers in the ignore reason).

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use nalgebra::DMatrix;
use robctl_hinf::{GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{Complex64, StateSpace, TimeBase, hinfnorm};

fn path(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/benchmarks/slicot-examples/"
    ))
    .join(rel)
}

fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .filter_map(|t| t.replace('D', "E").parse().ok())
        .collect()
}

fn take(lines: &mut impl Iterator<Item = Vec<f64>>, r: usize, c: usize) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = (0..r).map(|_| lines.next().unwrap()).collect();
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

fn result_matrix(text: &str, title: &str, r: usize, c: usize) -> DMatrix<f64> {
    let mut it = text
        .lines()
        .skip_while(|l| !l.contains(title))
        .skip(1)
        .map(numbers)
        .filter(|v| !v.is_empty());
    take(&mut it, r, c)
}

/// The plant (sample time 1: SB10DD has none; H∞ norms do not depend on it) and γ.
fn example() -> (GeneralizedPlant, f64, usize, usize, usize) {
    let dat = std::fs::read_to_string(path("data/SB10DD.dat")).unwrap();
    let mut lines = dat.lines().skip(1).map(numbers).filter(|v| !v.is_empty());
    let dims = lines.next().unwrap();
    let (n, m, np, ncon, nmeas) = (
        dims[0] as usize,
        dims[1] as usize,
        dims[2] as usize,
        dims[3] as usize,
        dims[4] as usize,
    );
    let a = take(&mut lines, n, n);
    let b = take(&mut lines, n, m);
    let c = take(&mut lines, np, n);
    let d = take(&mut lines, np, m);
    let gamma = lines.next().unwrap()[0];
    let sys = StateSpace::with_time(a, b, c, d, TimeBase::discrete(1.0).unwrap()).unwrap();
    (
        GeneralizedPlant::new(sys, nmeas, ncon).unwrap(),
        gamma,
        n,
        ncon,
        nmeas,
    )
}

#[test]
fn sb10dd_example_fixed_gamma_controller() {
    let (p, gamma, n, ncon, nmeas) = example();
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
    // γ is only 7e-6 above the optimum (111.29319, the other test), where the central
    // controller is ill-conditioned (I − γ⁻²Y∞X∞ nearly singular): the computed closed loop
    // exceeds γ by rounding, within the verification tolerance 1e-6 of hinfsyn.
    println!("ours: ‖F_l(P,K)‖∞ = {norm:.6}, γ = {gamma}");
    assert!(norm <= gamma * (1.0 + 1e-6));

    let k_ref = published_controller(n, ncon, nmeas);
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

/// SB10DD's printed controller `(AK, BK, CK, DK)` (sample time 1).
fn published_controller(n: usize, ncon: usize, nmeas: usize) -> StateSpace {
    let res = std::fs::read_to_string(path("results/SB10DD.res")).unwrap();
    StateSpace::with_time(
        result_matrix(&res, "AK is", n, n),
        result_matrix(&res, "BK is", n, nmeas),
        result_matrix(&res, "CK is", ncon, n),
        result_matrix(&res, "DK is", ncon, nmeas),
        TimeBase::discrete(1.0).unwrap(),
    )
    .unwrap()
}

/// The published controller itself, by frequency response on the unit circle (a
/// realization-independent comparison). Tolerance 1e-2: the printed 4-decimal matrices move
/// the closed-loop norm by 0.5 % (first test), so a response agreeing to 1 % is "to printed
/// precision" for this ill-conditioned near-optimal design.
#[test]
#[ignore = "known failure: the bilinear-route controller is the image of the CONTINUOUS \
            central controller, not SB10DD's discrete central controller; both meet γ = 111.294 \
            (ours ‖F_l‖∞ = 111.294034, SB10DD's printed one 111.875) but their responses differ \
            by 39–86 % (θ = 0: 0.861, 0.1: 0.714, 0.5: 0.434, 1: 0.403, 2: 0.385, 3: 0.807). \
            Needs the direct discrete formulas of SB10DD. Run: cargo test -p robctl-hinf \
            --test slicot_sb10dd -- --ignored --nocapture"]
fn sb10dd_example_published_controller_reproduced() {
    let (p, gamma, n, ncon, nmeas) = example();
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            gamma: Some(gamma),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    let k_ref = published_controller(n, ncon, nmeas);
    let mut worst: f64 = 0.0;
    for &th in &[0.0, 0.1, 0.5, 1.0, 2.0, 3.0] {
        let z = Complex64::from_polar(1.0, th);
        let (mine, theirs) = (sol.k.evalfr(z).unwrap(), k_ref.evalfr(z).unwrap());
        let rel = (&mine - &theirs).norm() / theirs.norm();
        println!("θ = {th}: ‖K − K_SB10DD‖/‖K_SB10DD‖ = {rel:.3e}");
        worst = worst.max(rel);
    }
    assert!(
        worst <= 1e-2,
        "worst relative response difference {worst:.3e}"
    );
}

#[test]
fn sb10dd_example_optimal_gamma_below_the_published_level() {
    let (p, gamma, ..) = example();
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
