//! The real Schur form and the eigenvalues by our Francis QR (`RealSchur::new`,
//! `linalg::eigvals`) against the paths they replaced, in the same run: nalgebra's
//! `Schur::try_new` (what `RealSchur::new` called before, without the O(n²) standardization
//! of its 2×2 blocks) and faer's `Mat::eigenvalues` (what `eigvals` called before), on
//! random [−1, 1] matrices; single-threaded (faer's global parallelism set to sequential),
//! per-thread CPU time.
//!
//! Run: `cargo bench -p robctl-lti --bench schur_paths -- --warm-up-time 1 --measurement-time 3`.
#![allow(clippy::unwrap_used)] // Bench code: a panic is a failure report.

mod common;
use common::CpuTime;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use robctl_lti::RealSchur;
use std::hint::black_box;

/// Deterministic uniform [−1, 1] entries (64-bit LCG, fixed seed), as in `equations`.
fn random(n: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    DMatrix::from_fn(n, n, |_, _| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    })
}

fn bench(c: &mut Criterion<CpuTime>) {
    faer::set_global_parallelism(faer::Par::Seq);
    let mut g = c.benchmark_group("schur_paths");
    g.sample_size(10);
    for n in [10, 100, 400] {
        let a = random(n, 1);
        g.bench_with_input(BenchmarkId::new("schur_ours", n), &a, |bch, a| {
            bch.iter(|| RealSchur::new(black_box(a)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("schur_nalgebra", n), &a, |bch, a| {
            bch.iter(|| {
                nalgebra::linalg::Schur::try_new(black_box(a).clone(), f64::EPSILON, 100 * n)
                    .unwrap()
                    .unpack()
            })
        });
        g.bench_with_input(BenchmarkId::new("eigvals_ours", n), &a, |bch, a| {
            bch.iter(|| robctl_lti::linalg::eigvals(black_box(a)).unwrap())
        });
        let fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
        g.bench_with_input(BenchmarkId::new("eigvals_faer", n), &fa, |bch, fa| {
            bch.iter(|| black_box(fa).eigenvalues().unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = bench
}
criterion_main!(benches);
