//! Benches of issue 7's targets: `mussv` on a 6×6 complex matrix with 3 full blocks
//! (< 50 µs), and a robust-performance μ sweep over 1000 frequencies for the quarter-car
//! structure (two 1×1 complex uncertainties + one 2×2 performance block, M 4×4) of a
//! deterministic stable 30-state system, on two rayon threads (< 100 ms).
//! Wall time: on a shared machine the figures include other jobs' load (the per-thread CPU
//! clock of `/proc/thread-self/schedstat` is too coarse for the ~10 µs single-matrix cases).
#![allow(missing_docs, clippy::unwrap_used)] // a bench: a panic is the failure report

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use robctl_lti::StateSpace;
use robctl_mu::{BlockStructure, Complex64, mu_lower, mu_sweep, mu_sweep_frd, mu_upper, mussv};

/// A fixed LCG: deterministic well-spread numbers in [-1, 1).
fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn matrix() -> DMatrix<Complex64> {
    let mut next = lcg(12345);
    DMatrix::from_fn(6, 6, |_, _| Complex64::new(next(), next()))
}

/// 30 states, 4 in / 4 out: 15 damped modes (ω from 0.1 to 100 rad/s, ζ from 0.05 to 0.5)
/// mixed by dense seeded B, C and a small D.
fn plant() -> StateSpace {
    let mut next = lcg(777);
    let mut a = DMatrix::zeros(30, 30);
    for k in 0..15 {
        let w = 0.1 * 1000f64.powf(k as f64 / 14.0);
        let zeta = 0.05 + 0.45 * (0.5 + 0.5 * next());
        let (i, j) = (2 * k, 2 * k + 1);
        a[(i, j)] = 1.0;
        a[(j, i)] = -w * w;
        a[(j, j)] = -2.0 * zeta * w;
    }
    let b = DMatrix::from_fn(30, 4, |_, _| next());
    let c = DMatrix::from_fn(4, 30, |_, _| next());
    let d = DMatrix::from_fn(4, 4, |_, _| 0.1 * next());
    StateSpace::new(a, b, c, d).unwrap()
}

fn bench(c: &mut Criterion) {
    let m = matrix();
    let s = BlockStructure::from_blk(&[[1, 1], [2, 2], [3, 3]]).unwrap();
    c.bench_function("mussv 6x6, 3 full blocks", |b| {
        b.iter(|| mussv(&m, &s).unwrap())
    });
    c.bench_function("mu_upper 6x6, 3 full blocks (optimizer only)", |b| {
        b.iter(|| mu_upper(&m, &s).unwrap())
    });
    let r = BlockStructure::from_blk(&[[2, 0], [1, 1], [3, 3]]).unwrap();
    c.bench_function("mussv 6x6, repeated 2 + full 1 + full 3", |b| {
        b.iter(|| mussv(&m, &r).unwrap())
    });
    // Mixed: the D,G upper bound and the real-value search of the lower bound.
    let x = BlockStructure::from_blk(&[[-1, 0], [-1, 0], [1, 1], [3, 3]]).unwrap();
    c.bench_function("mussv 6x6, real 1 + real 1 + full 1 + full 3", |b| {
        b.iter(|| mussv(&m, &x).unwrap())
    });
    c.bench_function("mu_lower 6x6, real 1 + real 1 + full 1 + full 3", |b| {
        b.iter(|| mu_lower(&m, &x, 2).unwrap())
    });
    c.bench_function("mu_upper 6x6, real 1 + real 1 + full 1 + full 3", |b| {
        b.iter(|| mu_upper(&m, &x).unwrap())
    });
    // A matrix D with G: the repeated real 2×2 block (the D,G bound's convex stage matters).
    let y = BlockStructure::from_blk(&[[-2, 0], [1, 1], [3, 3]]).unwrap();
    c.bench_function("mu_upper 6x6, real 2 + full 1 + full 3", |b| {
        b.iter(|| mu_upper(&m, &y).unwrap())
    });
}

fn bench_sweep(c: &mut Criterion) {
    let g = plant();
    let w: Vec<f64> = (0..1000)
        .map(|k| 1e-2 * 1e5f64.powf(k as f64 / 999.0))
        .collect();
    let qc = BlockStructure::from_blk(&[[1, 0], [1, 0], [2, 2]]).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let frd = g.freqresp(&w).unwrap();
    let mut group = c.benchmark_group("quarter-car RP sweep");
    group.sample_size(10);
    group.bench_function("mu_sweep_frd 1000 freqs, 4x4, 2 threads", |b| {
        b.iter(|| pool.install(|| mu_sweep_frd(&frd, &qc).unwrap()))
    });
    group.bench_function("mu_sweep (freqresp + peak refinement), 2 threads", |b| {
        b.iter(|| pool.install(|| mu_sweep(&g, &w, &qc).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench, bench_sweep);
criterion_main!(benches);
