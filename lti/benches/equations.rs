//! Benchmarks of the matrix-equation kernels at n = 10, 50, 100, 200, 400 (m = 2), on random
//! stable (lyap, dlyap) and generic (care, dare) problems, as in `shared/peers/TIMINGS.md`.
//!
//! Run briefly: `cargo bench -p robctl-lti --bench equations -- --warm-up-time 1 --measurement-time 2`.
#![allow(clippy::unwrap_used)] // Test and bench code: a panic is a failure report.

mod common;
use common::CpuTime;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use robctl_lti::{CareOptions, RealSchur, care, dare, dlyap, lyap};
use std::hint::black_box;

/// Deterministic uniform [−1, 1] entries (64-bit LCG, fixed seed).
fn random(r: usize, c: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    DMatrix::from_fn(r, c, |_, _| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    })
}

/// A random matrix shifted to be Hurwitz (spectral radius of the random part ≤ √n·…).
fn stable(n: usize, seed: u64) -> DMatrix<f64> {
    let r = random(n, n, seed) / (n as f64).sqrt();
    r - DMatrix::identity(n, n) * 2.5
}

const SIZES: [usize; 5] = [10, 50, 100, 200, 400];

fn bench(c: &mut Criterion<CpuTime>) {
    let mut g = c.benchmark_group("schur");
    g.sample_size(10);
    for &n in &SIZES {
        let a = random(n, n, 1);
        g.bench_with_input(BenchmarkId::from_parameter(n), &a, |bch, a| {
            bch.iter(|| RealSchur::new(black_box(a)).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("lyap");
    g.sample_size(10);
    for &n in &SIZES {
        let a = stable(n, 2);
        let q = DMatrix::identity(n, n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &(a, q), |bch, (a, q)| {
            bch.iter(|| lyap(black_box(a), q).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("dlyap");
    g.sample_size(10);
    for &n in &SIZES {
        let a = random(n, n, 3) * (0.9 / (n as f64).sqrt() / 2.0);
        let q = DMatrix::identity(n, n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &(a, q), |bch, (a, q)| {
            bch.iter(|| dlyap(black_box(a), q).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("care");
    g.sample_size(10);
    for &n in &SIZES {
        let a = stable(n, 4);
        let b = random(n, 2, 5);
        let (q, r) = (DMatrix::identity(n, n), DMatrix::identity(2, 2));
        g.bench_with_input(
            BenchmarkId::from_parameter(n),
            &(a, b, q, r),
            |bch, (a, b, q, r)| {
                bch.iter(|| care(black_box(a), b, q, r, &CareOptions::default()).unwrap())
            },
        );
    }
    g.finish();
    let mut g = c.benchmark_group("dare");
    g.sample_size(10);
    for &n in &SIZES {
        let a = random(n, n, 6) * (0.9 / (n as f64).sqrt() / 2.0);
        let b = random(n, 2, 7);
        let (q, r) = (DMatrix::identity(n, n), DMatrix::identity(2, 2));
        g.bench_with_input(
            BenchmarkId::from_parameter(n),
            &(a, b, q, r),
            |bch, (a, b, q, r)| {
                bch.iter(|| dare(black_box(a), b, q, r, &CareOptions::default()).unwrap())
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = bench
}
criterion_main!(benches);
