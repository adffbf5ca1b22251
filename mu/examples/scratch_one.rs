#![allow(missing_docs, clippy::unwrap_used)]
use nalgebra::DMatrix;
use robctl_mu::{BlockStructure, Complex64, mussv};
use std::time::Instant;
fn main() {
    let mut s = 12345u64;
    let mut next = || { s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0 };
    let m = DMatrix::from_fn(6, 6, |_, _| Complex64::new(next(), next()));
    let st = BlockStructure::from_blk(&[[1, 1], [2, 2], [3, 3]]).unwrap();
    let b = mussv(&m, &st).unwrap();
    println!("{} {} {}", b.upper, b.lower, b.det_check);
    let mut best = f64::INFINITY;
    for _ in 0..300 {
        let t = Instant::now();
        for _ in 0..20 { std::hint::black_box(mussv(&m, &st).unwrap()); }
        best = best.min(t.elapsed().as_secs_f64() / 20.0);
    }
    println!("mussv min-of-batches {:.1} us", best * 1e6);
}
