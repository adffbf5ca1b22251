//! The plant family of the `hinfsyn` and `discrete` benches (that of `cargo xtask peers`).
#![allow(dead_code)] // each bench uses a part

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use robctl_hinf::GeneralizedPlant;
use robctl_lti::{StateSpace, TimeBase};

/// The random plant of order `n` (seed `n`): `A` from a Gaussian `G` (continuous:
/// `G/ρ(G) − 1.5·I`; discrete, sample time 0.01 s: `0.9·G/ρ(G)`), dense `B` (3 columns) and
/// `C` (3 rows), `nw = nz = 2`, one control and one measurement, `D12 = [0; 1]`,
/// `D21 = [0 1]`, `D11 = D22 = 0`: the standing assumptions hold.
pub fn plant(n: usize, discrete: bool) -> GeneralizedPlant {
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
    let (b, c) = (g(n, 3), g(3, n));
    let mut d = DMatrix::zeros(3, 3);
    d[(1, 2)] = 1.0;
    d[(2, 1)] = 1.0;
    let sys = if discrete {
        let a = a0 * (0.9 / rho);
        StateSpace::with_time(a, b, c, d, TimeBase::discrete(0.01).unwrap()).unwrap()
    } else {
        let a = a0 / rho - DMatrix::identity(n, n) * 1.5;
        StateSpace::new(a, b, c, d).unwrap()
    };
    GeneralizedPlant::new(sys, 1, 1).unwrap()
}
