//! Benches of the D-K kernels: one D-step (`fit_dscales` on 61 frequencies, two scalar
//! blocks and a 2×2 performance block) and three D-K iterations (`musyn`) on the
//! distillation column of Skogestad & Postlethwaite §8.12.4 (6-state plant, 22-state K).
//! Wall time; on a shared machine the figures include other jobs' load.
#![allow(missing_docs, clippy::unwrap_used)] // a bench: a panic is the failure report

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, dmatrix};
use robctl_hinf::{GeneralizedPlant, hinfsyn};
use robctl_lti::{StateSpace, append};
use robctl_mu::{BlockStructure, DScaleOptions, MusynOptions, fit_dscales, mu_sweep_frd, musyn};

fn siso(a: f64, b: f64, c: f64, d: f64) -> StateSpace {
    StateSpace::new(dmatrix![a], dmatrix![b], dmatrix![c], dmatrix![d]).unwrap()
}

/// The RP interconnection of the book's Table 8.3 (w_I = (s+0.2)/(0.5s+1), w_P =
/// 0.5(10s+1)/(10s+1e-5)).
fn plant() -> GeneralizedPlant {
    let k = dmatrix![87.8, -86.4; 108.2, -109.6];
    let i2 = DMatrix::<f64>::identity(2, 2);
    let mut b = DMatrix::zeros(2, 6);
    b.view_mut((0, 0), (2, 2)).copy_from(&(&k / 75.0));
    b.view_mut((0, 4), (2, 2)).copy_from(&(&k / 75.0));
    let mut c = DMatrix::zeros(4, 2);
    c.view_mut((2, 0), (2, 2)).copy_from(&i2);
    let mut d = DMatrix::zeros(4, 6);
    d.view_mut((0, 4), (2, 2)).copy_from(&i2);
    d.view_mut((2, 2), (2, 2)).copy_from(&i2);
    let x = StateSpace::new(i2.clone() * (-1.0 / 75.0), b, c, d).unwrap();
    let mut l = DMatrix::zeros(6, 4);
    l.view_mut((0, 0), (2, 2)).copy_from(&i2);
    l.view_mut((2, 2), (2, 2)).copy_from(&i2);
    l.view_mut((4, 2), (2, 2)).copy_from(&i2);
    let wi = siso(-2.0, 1.0, -3.6, 2.0);
    let wp = siso(-1e-6, 1.0, 0.5 * (0.1 - 1e-6), 0.5);
    let one = StateSpace::gain(dmatrix![1.0]).unwrap();
    let w = append(&[&wi, &wi, &wp, &wp, &one, &one]).unwrap();
    let p = (&(&w * &StateSpace::gain(l).unwrap()).unwrap() * &x).unwrap();
    GeneralizedPlant::new(p, 2, 2).unwrap()
}

fn grid() -> Vec<f64> {
    (0..61)
        .map(|k| 10f64.powf(-3.0 + 6.0 * k as f64 / 60.0))
        .collect()
}

fn bench(c: &mut Criterion) {
    let p = plant();
    let s = BlockStructure::from_blk(&[[1, 1], [1, 1], [2, 2]]).unwrap();
    let mut hopt = robctl_hinf::HinfOptions::default();
    hopt.assumptions.rank_tol = 1e-12;
    let k = hinfsyn(&p, &hopt).unwrap().k;
    let m = p.sys().lft(&k).unwrap().freqresp(&grid()).unwrap();
    let sw = mu_sweep_frd(&m, &s).unwrap();
    c.bench_function("fit_dscales distillation, 61 frequencies", |b| {
        b.iter(|| fit_dscales(&m, &s, &sw, &DScaleOptions::default()).unwrap())
    });
    let mut o = MusynOptions::new(grid());
    o.hinf.assumptions.rank_tol = 1e-12;
    o.max_iterations = 3;
    c.bench_function("musyn distillation, 3 D-K iterations", |b| {
        b.iter(|| musyn(&p, &s, &o).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
