//! Random plants meeting the standing assumptions, shared by the property tests of
//! `synthesis.rs`, `discrete.rs` and `descriptor.rs`, and their deterministic proptest
//! configuration (fixed seeds, the project's rule).
#![allow(dead_code)] // each includer uses a part

use nalgebra::DMatrix;
use proptest::prelude::ProptestConfig;

/// Deterministic proptest configuration.
pub fn config(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..ProptestConfig::default()
    }
}

/// `(A, B, C, D)` of a random plant with `nw` disturbances, `nz` errors, one control and one
/// measurement: `D12 = [R; I]`, `D21 = [R I]` (full rank), random `D11` and `D22`; the entries
/// cycle through `v`, `A`'s scaled by `a_scale`.
pub fn plant_matrices(
    n: usize,
    nw: usize,
    nz: usize,
    v: &[f64],
    a_scale: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (m, p) = (nw + 1, nz + 1);
    let mut it = v.iter().copied().cycle();
    let mut next = || it.next().unwrap_or(0.0);
    let a = DMatrix::from_fn(n, n, |_, _| a_scale * next());
    let b = DMatrix::from_fn(n, m, |_, _| next());
    let c = DMatrix::from_fn(p, n, |_, _| next());
    let mut d = DMatrix::from_fn(p, m, |_, _| 0.3 * next());
    d[(nz, nw)] = 0.2 * next();
    d[(nz - 1, nw)] = 1.0;
    d[(nz, nw - 1)] = 1.0;
    (a, b, c, d)
}
