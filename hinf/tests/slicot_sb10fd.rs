//! SLICOT SB10FD and SB10HD examples (`shared/benchmarks/slicot-examples/{data,results}/SB10FD.*`): the
//! central H∞ controller at the fixed γ = 15 (6 states, 5 inputs, 5 outputs, ncon = nmeas = 2,
//! D11 ≠ 0). Controllers are compared by frequency response and closed-loop poles (a
//! realization-independent check) against the published 4-digit matrices.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use robctl_hinf::{GeneralizedPlant, HinfOptions, h2syn, hinfsyn};
use robctl_lti::{Complex64, StateSpace};

#[path = "common/slicot_example.rs"]
mod slicot_example;

use slicot_example::{numbers, path, result_matrix, take};

#[test]
fn sb10fd_example_controller_matches_published() {
    let dat = std::fs::read_to_string(path("data/SB10FD.dat")).unwrap();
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
    let p = GeneralizedPlant::new(StateSpace::new(a, b, c, d).unwrap(), nmeas, ncon).unwrap();
    let sol = hinfsyn(
        &p,
        &HinfOptions {
            gamma: Some(gamma),
            ..HinfOptions::default()
        },
    )
    .unwrap();
    assert!(sol.verified_norm < gamma);

    let res = std::fs::read_to_string(path("results/SB10FD.res")).unwrap();
    let ak = result_matrix(&res, "AK is", n, n);
    let bk = result_matrix(&res, "BK is", n, nmeas);
    let ck = result_matrix(&res, "CK is", ncon, n);
    let dk = result_matrix(&res, "DK is", ncon, nmeas);
    let k_ref = StateSpace::new(ak, bk, ck, dk).unwrap();
    // Printed to 4 decimals (entries up to ~30): relative agreement ~1e-3 of the response.
    for &w in &[0.0, 0.1, 1.0, 3.0, 10.0, 100.0] {
        let s = Complex64::new(0.0, w);
        let (mine, theirs) = (sol.k.evalfr(s).unwrap(), k_ref.evalfr(s).unwrap());
        let rel = (&mine - &theirs).norm() / theirs.norm();
        println!("ω = {w}: ‖K − K_SLICOT‖/‖K_SLICOT‖ = {rel:.2e}");
        assert!(rel < 5e-3, "K differs at ω = {w}: rel {rel:.2e}");
    }
    // Closed-loop poles: published real parts (5 significant digits).
    let mut want: Vec<f64> = res
        .lines()
        .skip_while(|l| !l.contains("closed-loop system poles"))
        .skip(1)
        .flat_map(numbers)
        .take(2 * n) // the closed loop has the plant's and the controller's states
        .collect();
    let mut got: Vec<f64> = sol
        .closed_loop
        .poles()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .collect();
    want.sort_by(f64::total_cmp);
    got.sort_by(f64::total_cmp);
    assert_eq!(want.len(), got.len());
    for (g, w) in got.iter().zip(&want) {
        assert!(
            (g - w).abs() <= 1e-4 * w.abs().max(1.0),
            "pole real part {g} vs published {w}"
        );
    }
}

/// SB10HD (H2-optimal controller; D11 = 0, D22 ≠ 0 in the example data).
#[test]
fn sb10hd_example_h2_controller_matches_published() {
    let dat = std::fs::read_to_string(path("data/SB10HD.dat")).unwrap();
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
    let p = GeneralizedPlant::new(StateSpace::new(a, b, c, d).unwrap(), nmeas, ncon).unwrap();
    let sol = h2syn(&p).unwrap();
    let res = std::fs::read_to_string(path("results/SB10HD.res")).unwrap();
    let k_ref = StateSpace::new(
        result_matrix(&res, "AK is", n, n),
        result_matrix(&res, "BK is", n, nmeas),
        result_matrix(&res, "CK is", ncon, n),
        result_matrix(&res, "DK is", ncon, nmeas),
    )
    .unwrap();
    for &w in &[0.0, 0.1, 1.0, 3.0, 10.0, 100.0] {
        let s = Complex64::new(0.0, w);
        let (mine, theirs) = (sol.k.evalfr(s).unwrap(), k_ref.evalfr(s).unwrap());
        let rel = (&mine - &theirs).norm() / theirs.norm();
        println!("H2 ω = {w}: ‖K − K_SLICOT‖/‖K_SLICOT‖ = {rel:.2e}");
        assert!(rel < 5e-3, "K differs at ω = {w}: rel {rel:.2e}");
    }
}
