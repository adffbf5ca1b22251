//! SLICOT's interconnection examples: AB05MD (cascade), AB05ND (feedback), AB05PD (parallel)
//! and AB07ND (inverse). The published results are multiples of 0.25, so their 4-decimal
//! prints are exact; ours are compared with them entry by entry (both keep the states in the
//! order `[x₁; x₂]`; the inverse's state sign differs, see there) and,
//! realization-independently, by frequency response at three points.
#![allow(clippy::unwrap_used)] // Test code.

mod analysis_common;

use analysis_common::*;
use nalgebra::DMatrix;
use robctl_lti::{Complex64, FeedbackSign, StateSpace};

/// The two systems of the AB05 examples (the second one's input count is the first one's
/// output count, its output count `p2`; `b2` given column by column).
fn two_systems(name: &str, m2_is_p1: bool) -> (StateSpace, StateSpace) {
    let mut r = ListReader::slicot(name);
    // N1 M1 P1 N2, then P2 (AB05MD), ALPHA (AB05PD) or nothing (AB05ND).
    let h = r.item(if name == "AB05ND" { 4 } else { 5 });
    let [n1, m1, p1, n2] = [0, 1, 2, 3].map(|i| h[i].parse::<usize>().unwrap());
    let p2 = match name {
        "AB05MD" => h[4].parse::<usize>().unwrap(),
        "AB05ND" => m1,
        _ => {
            assert_eq!(fortran_f64(&h[4]), 1.0, "ALPHA");
            p1
        }
    };
    let a1 = r.matrix_rows(n1, n1);
    let b1 = r.matrix_cols(n1, m1);
    let c1 = r.matrix_rows(p1, n1);
    let d1 = r.matrix_rows(p1, m1);
    let m2 = if m2_is_p1 { p1 } else { m1 };
    let a2 = r.matrix_rows(n2, n2);
    let b2 = r.matrix_cols(n2, m2);
    let c2 = r.matrix_rows(p2, n2);
    let d2 = r.matrix_rows(p2, m2);
    (
        StateSpace::new(a1, b1, c1, d1).unwrap(),
        StateSpace::new(a2, b2, c2, d2).unwrap(),
    )
}

/// The published `(A, B, C, D)` under the four headings (`A` first).
fn published(name: &str, n: usize, m: usize, p: usize) -> StateSpace {
    let res = slicot_result(name);
    let heads = [
        "state transition",
        "input/state",
        "state/output",
        "input/output",
    ];
    let heads: Vec<&str> = if name == "AB07ND" {
        vec![
            "state dynamics",
            "input/state",
            "state/output",
            "feedthrough",
        ]
    } else {
        heads.to_vec()
    };
    let mat = |h: &str, r: usize, c: usize| {
        let rows = block_after(&res, h);
        DMatrix::from_fn(r, c, |i, j| rows[i][j])
    };
    StateSpace::new(
        mat(heads[0], n, n),
        mat(heads[1], n, m),
        mat(heads[2], p, n),
        mat(heads[3], p, m),
    )
    .unwrap()
}

fn same(ours: &StateSpace, theirs: &StateSpace, what: &str) {
    same_response(ours, theirs, what);
    let pairs = [
        (ours.a(), theirs.a()),
        (ours.b(), theirs.b()),
        (ours.c(), theirs.c()),
        (ours.d(), theirs.d()),
    ];
    for (k, (x, y)) in pairs.iter().enumerate() {
        let diff = (*x - *y).amax();
        assert!(
            diff <= 1e-12,
            "{what}: matrix {} differs by {diff:.3e}\nours {x:.4}",
            ["A", "B", "C", "D"][k]
        );
    }
}

/// The frequency responses agree at three points (to rounding).
fn same_response(ours: &StateSpace, theirs: &StateSpace, what: &str) {
    for s in [
        Complex64::new(0.0, 0.3),
        Complex64::new(1.0, 2.0),
        Complex64::new(0.0, 5.0),
    ] {
        let (g, h) = (ours.evalfr(s).unwrap(), theirs.evalfr(s).unwrap());
        assert!(
            (&g - &h).norm() <= 1e-12 * h.norm().max(1.0),
            "{what} at s = {s}"
        );
    }
}

#[test]
fn ab05md_cascade() {
    let (g1, g2) = two_systems("AB05MD", true);
    let ours = g1.series(&g2).unwrap();
    same(&ours, &published("AB05MD", 6, 2, 2), "AB05MD");
}

#[test]
fn ab05nd_feedback() {
    // Negative feedback (ALPHA = −1 in AB05ND's terms): with D1 = I, D2 = [1 1; 0 1] the
    // positive loop would be ill-posed (I − D1·D2 singular); the printed D is (I + D1D2)⁻¹D1.
    let (g1, g2) = two_systems("AB05ND", true);
    let ours = g1.feedback(&g2, FeedbackSign::Negative).unwrap();
    same(&ours, &published("AB05ND", 6, 2, 2), "AB05ND");
}

#[test]
fn ab05pd_parallel() {
    let (g1, g2) = two_systems("AB05PD", false);
    let ours = g1.parallel(&g2).unwrap();
    same(&ours, &published("AB05PD", 6, 2, 2), "AB05PD");
}

#[test]
fn ab07nd_inverse() {
    let mut r = ListReader::slicot("AB07ND");
    let h = r.item(2);
    let [n, m] = [0, 1].map(|i| h[i].parse::<usize>().unwrap());
    let g = StateSpace::new(
        r.matrix_rows(n, n),
        r.matrix_rows(n, m),
        r.matrix_rows(m, n),
        r.matrix_rows(m, m),
    )
    .unwrap();
    // The inverse's realization is unique up to the sign of the state: AB07ND takes
    // (A − BD⁻¹C, −BD⁻¹, D⁻¹C, D⁻¹), we take (A − BD⁻¹C, BD⁻¹, −D⁻¹C, D⁻¹).
    let ours = g.inv().unwrap();
    let theirs = published("AB07ND", n, m, m);
    same_response(&ours, &theirs, "AB07ND");
    assert!((ours.a() - theirs.a()).amax() <= 1e-12 && (ours.d() - theirs.d()).amax() <= 1e-12);
    assert!((ours.b() + theirs.b()).amax() <= 1e-12 && (ours.c() + theirs.c()).amax() <= 1e-12);
}
