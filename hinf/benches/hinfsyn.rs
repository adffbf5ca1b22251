//! `hinfsyn` (optimal γ to the default rtol 1e-4, verification included) on deterministic
//! random plants of order 10, 30, 60, 100 meeting the assumptions: `A` Gaussian/√n (some
//! unstable modes), dense `B1` (4 columns), `B2` (2), `C1` (2 rows), `C2` (2),
//! `z = [C1 x; u]`, `y = C2 x + [0 I] w` (`D12 = [0; I]`, `D21 = [0 I]`), `D11 = D22 = 0`.
//!
//! ```text
//! cargo bench -p robctl-hinf --bench hinfsyn -- --warm-up-time 1 --measurement-time 2
//! ```
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)] // bench harness

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use robctl_hinf::{GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::StateSpace;

/// The random plant of order `n` (seed `n`).
fn plant(n: usize) -> GeneralizedPlant {
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
    let mut g = |r: usize, c: usize, s: f64| {
        DMatrix::from_fn(r, c, |_, _| {
            let v: f64 = StandardNormal.sample(&mut rng);
            v * s
        })
    };
    let (nw, nu, nz1, ny) = (4, 2, 2, 2);
    let a = g(n, n, 1.0 / (n as f64).sqrt());
    let b1 = g(n, nw, 1.0);
    let b2 = g(n, nu, 1.0);
    let c1 = g(nz1, n, 1.0);
    let c2 = g(ny, n, 1.0);
    let mut b = DMatrix::zeros(n, nw + nu);
    b.columns_mut(0, nw).copy_from(&b1);
    b.columns_mut(nw, nu).copy_from(&b2);
    let mut c = DMatrix::zeros(nz1 + nu + ny, n);
    c.rows_mut(0, nz1).copy_from(&c1);
    c.rows_mut(nz1 + nu, ny).copy_from(&c2);
    let mut d = DMatrix::zeros(nz1 + nu + ny, nw + nu);
    for i in 0..nu {
        d[(nz1 + i, nw + i)] = 1.0;
    }
    for i in 0..ny {
        d[(nz1 + nu + i, nw - ny + i)] = 1.0;
    }
    GeneralizedPlant::new(StateSpace::new(a, b, c, d).unwrap(), ny, nu).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("hinfsyn");
    group.sample_size(10);
    let sizes: Vec<usize> = std::env::var("HINF_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|t| t.parse().ok()).collect())
        .unwrap_or_else(|| vec![10, 30, 60, 100]);
    for n in sizes {
        let p = plant(n);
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
