//! Discrete-time synthesis on deterministic random plants of order 10, 30, 60: `hinfsyn`
//! (optimal γ on the bilinear image, then the direct discrete controller of SB10DD's formulas,
//! verified in discrete time; and the same with the bilinear-route controller), `h2syn`
//! (SB10ED's formulas, checked against the predicted optimum) and `dlqr`. The plants are the
//! `hinfsyn` bench's family with `A = 0.9·G/ρ(G)` (Schur stable), sample time 0.01 s.
//!
//! ```text
//! cargo bench -p robctl-hinf --bench discrete -- --warm-up-time 1 --measurement-time 2
//! ```
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)] // bench harness

mod common;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use robctl_hinf::{DiscreteFormula, HinfOptions, dlqr, h2syn, hinfsyn};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("discrete");
    group.sample_size(10);
    for n in [10, 30, 60] {
        let p = common::plant(n, true);
        for (name, f) in [
            ("hinfsyn direct", DiscreteFormula::Direct),
            ("hinfsyn bilinear", DiscreteFormula::Bilinear),
        ] {
            let opts = HinfOptions {
                discrete_formula: f,
                ..HinfOptions::default()
            };
            let sol = hinfsyn(&p, &opts).unwrap();
            eprintln!(
                "{name} n = {n}: γ = {:.6}, verified ‖F_l‖∞ = {:.6}",
                sol.gamma, sol.verified_norm
            );
            group.bench_with_input(BenchmarkId::new(name, n), &p, |bch, p| {
                bch.iter(|| hinfsyn(p, &opts).unwrap())
            });
        }
        group.bench_with_input(BenchmarkId::new("h2syn", n), &p, |bch, p| {
            bch.iter(|| h2syn(p).unwrap())
        });
        let (a, b2) = (p.a(), p.b2());
        let (q, r) = (DMatrix::identity(n, n), DMatrix::identity(1, 1));
        group.bench_with_input(BenchmarkId::new("dlqr", n), &(), |bch, _| {
            bch.iter(|| dlqr(&a, &b2, &q, &r, None).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
