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

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use robctl_hinf::{DiscreteFormula, GeneralizedPlant, HinfOptions, dlqr, h2syn, hinfsyn};
use robctl_lti::{StateSpace, TimeBase};

/// The random discrete plant of order `n` (seed `n`).
fn plant(n: usize) -> GeneralizedPlant {
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    let mut g = |r: usize, c: usize| {
        DMatrix::from_fn(r, c, |_, _| {
            let v: f64 = StandardNormal.sample(&mut rng);
            v
        })
    };
    let a0 = g(n, n);
    let rho = robctl_lti::linalg::eigvals(&a0)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    let a = a0 * (0.9 / rho);
    let (b, c) = (g(n, 3), g(3, n));
    let mut d = DMatrix::zeros(3, 3);
    d[(1, 2)] = 1.0;
    d[(2, 1)] = 1.0;
    let sys = StateSpace::with_time(a, b, c, d, TimeBase::discrete(0.01).unwrap()).unwrap();
    GeneralizedPlant::new(sys, 1, 1).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("discrete");
    group.sample_size(10);
    for n in [10, 30, 60] {
        let p = plant(n);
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
