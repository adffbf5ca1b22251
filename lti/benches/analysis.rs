//! `hinfnorm` and `zeros` for random stable systems with m = p = 2 and D ≠ 0 at n = 10, 50,
//! 100, 200, 400, the sizes of issue #3 (`shared/peers/TIMINGS.md` has SLICOT AB13DD:
//! 0.16 / 1.35 / 23.6 / 138 ms and AB08ND + eigvals: 0.09 / 0.61 / 2.8 / 24.4 ms at
//! n = 10 / 50 / 100 / 200, through slycot; ratios measured in one run come from
//! `cargo xtask peers`).
//!
//! `cargo bench -p robctl-lti --bench analysis -- --warm-up-time 1 --measurement-time 2`
#![allow(clippy::unwrap_used)] // Bench code.

mod common;
use common::CpuTime;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robctl_lti::StateSpace;

fn random_stable(n: usize, seed: u64) -> StateSpace {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0) / (n as f64).sqrt());
    // Shift the spectrum into the left half-plane.
    let shift = robctl_lti::linalg::eigvals(&a)
        .unwrap()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
        + 0.1;
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    let b = DMatrix::from_fn(n, 2, |_, _| rng.random_range(-1.0..1.0));
    let c = DMatrix::from_fn(2, n, |_, _| rng.random_range(-1.0..1.0));
    let d = DMatrix::from_fn(2, 2, |_, _| rng.random_range(-1.0..1.0));
    StateSpace::new(a, b, c, d).unwrap()
}

fn bench(c: &mut Criterion<CpuTime>) {
    let mut group = c.benchmark_group("hinfnorm");
    group.sample_size(10);
    for n in [10, 50, 100, 200, 400] {
        let g = random_stable(n, 1000 + n as u64);
        group.bench_with_input(BenchmarkId::from_parameter(n), &g, |bch, g| {
            bch.iter(|| robctl_lti::hinfnorm(g).unwrap())
        });
    }
    group.finish();
    let mut group = c.benchmark_group("zeros");
    group.sample_size(10);
    for n in [10, 50, 100, 200, 400] {
        let g = random_stable(n, 2000 + n as u64);
        group.bench_with_input(BenchmarkId::from_parameter(n), &g, |bch, g| {
            bch.iter(|| robctl_lti::zeros(g).unwrap())
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = bench
}
criterion_main!(benches);
