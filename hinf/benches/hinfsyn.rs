//! `hinfsyn` (optimal γ to the default rtol 1e-4, verification included) on deterministic
//! random plants of order 10, 30, 60, 100, 200 of the family `cargo xtask peers` times against
//! SLICOT SB10AD: stable `A = G/ρ(G) − 1.5·I` (`G` Gaussian), dense `B` (3 columns) and `C`
//! (3 rows), `nw = nz = 2`, one control and one measurement, `D12 = [0; 1]`, `D21 = [0 1]`,
//! `D11 = D22 = 0` (the standing assumptions hold). Order 200 takes several seconds per call.
//!
//! ```text
//! cargo bench -p robctl-hinf --bench hinfsyn -- --warm-up-time 1 --measurement-time 2
//! HINF_BENCH_SIZES=10,30 cargo bench -p robctl-hinf --bench hinfsyn
//! ```
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)] // bench harness

mod common;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use robctl_hinf::{HinfOptions, hinfsyn};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("hinfsyn");
    group.sample_size(10);
    let sizes: Vec<usize> = std::env::var("HINF_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|t| t.parse().ok()).collect())
        .unwrap_or_else(|| vec![10, 30, 60, 100, 200]);
    for n in sizes {
        let p = common::plant(n, false);
        let opts = HinfOptions::default();
        let sol = hinfsyn(&p, &opts).unwrap();
        eprintln!(
            "n = {n}: γ = {:.6}, verified ‖F_l‖∞ = {:.6}, {} γ trials",
            sol.gamma,
            sol.verified_norm,
            sol.history.len()
        );
        group.bench_with_input(BenchmarkId::from_parameter(n), &p, |bch, p| {
            bch.iter(|| hinfsyn(p, &opts).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
