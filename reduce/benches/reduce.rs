//! `hsvd`, balanced truncation and Hankel-norm approximation on the SLICOT/NICONET CD player
//! (n = 120), ISS (270) and beam (348) models of `shared/benchmarks/slicot-mor`.
//!
//! `cargo bench -p robctl-reduce --bench reduce -- --warm-up-time 1 --measurement-time 2`
#![allow(clippy::unwrap_used)] // Bench code.

use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use robctl_lti::StateSpace;
use robctl_reduce::{Method, Order, balred, hankelmr, hsvd};
use serde_json::Value;

/// Dense `{shape, data}` (row-major) or sparse COO `{shape, row, col, val}`.
fn mat(v: &Value) -> DMatrix<f64> {
    let r = v["shape"][0].as_u64().unwrap() as usize;
    let c = v["shape"][1].as_u64().unwrap() as usize;
    if v["format"] == "coo" {
        let base = v["index_base"].as_u64().unwrap_or(0) as usize;
        let mut m = DMatrix::zeros(r, c);
        for k in 0..v["val"].as_array().unwrap().len() {
            let i = v["row"][k].as_u64().unwrap() as usize - base;
            let j = v["col"][k].as_u64().unwrap() as usize - base;
            m[(i, j)] += v["val"][k].as_f64().unwrap();
        }
        m
    } else {
        DMatrix::from_fn(r, c, |i, j| v["data"][i][j].as_f64().unwrap())
    }
}

fn model(name: &str) -> StateSpace {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/benchmarks/slicot-mor/json"
    ))
    .join(format!("{name}.json"));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let m = &v["matrices"];
    let (a, b, c) = (mat(&m["A"]), mat(&m["B"]), mat(&m["C"]));
    let d = DMatrix::zeros(c.nrows(), b.ncols());
    StateSpace::new(a, b, c, d).unwrap()
}

fn bench(cr: &mut Criterion) {
    let mut group = cr.benchmark_group("reduce");
    group.sample_size(10);
    for name in ["CDplayer", "iss", "beam"] {
        let g = model(name);
        let n = g.nx();
        group.bench_with_input(BenchmarkId::new("hsvd", n), &g, |b, g| {
            b.iter(|| hsvd(g).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("balred_sqrt_r20", n), &g, |b, g| {
            b.iter(|| balred(g, Order::Fixed(20), Method::SqrtBalanced).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("hankelmr_r20", n), &g, |b, g| {
            b.iter(|| hankelmr(g, Order::Fixed(20)).unwrap())
        });
    }
    group.finish();
}

/// The pieces of `hsvd` on the CD player, to see where the time goes.
fn parts(cr: &mut Criterion) {
    let mut group = cr.benchmark_group("hsvd_parts");
    group.sample_size(10);
    let g = model("CDplayer");
    let n = g.nx();
    group.bench_with_input(BenchmarkId::new("poles", n), &g, |b, g| {
        b.iter(|| g.poles().unwrap())
    });
    group.bench_with_input(BenchmarkId::new("real_schur", n), &g, |b, g| {
        b.iter(|| robctl_lti::RealSchur::new(g.a()).unwrap())
    });
    let t = robctl_lti::RealSchur::new(g.a()).unwrap().t;
    group.bench_with_input(BenchmarkId::new("real_schur_of_t", n), &t, |b, t| {
        b.iter(|| robctl_lti::RealSchur::new(t).unwrap())
    });
    let tf = DMatrix::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
    group.bench_with_input(BenchmarkId::new("real_schur_of_jttj", n), &tf, |b, t| {
        b.iter(|| robctl_lti::RealSchur::new(t).unwrap())
    });
    group.bench_with_input(BenchmarkId::new("gram_chol_c", n), &g, |b, g| {
        b.iter(|| robctl_lti::gram_chol(g, robctl_lti::GramKind::Controllability).unwrap())
    });
    group.bench_with_input(BenchmarkId::new("hinfnorm_err_r20", n), &g, |b, g| {
        let red = balred(g, Order::Fixed(20), Method::SqrtBalanced).unwrap();
        let e = (g - &red.sys).unwrap();
        b.iter(|| robctl_lti::hinfnorm(&e).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench, parts);
criterion_main!(benches);
