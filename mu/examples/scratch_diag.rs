#![allow(missing_docs, clippy::unwrap_used)]
use nalgebra::DMatrix;
use robctl_mu::{BlockStructure, Complex64, mussv, mu_upper};
use std::time::Instant;

fn matrix(n: usize, seed: u64) -> DMatrix<Complex64> {
    let mut s = seed;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    DMatrix::from_fn(n, n, |_, _| Complex64::new(next(), next()))
}

fn main() {
    for blk in [vec![[1, 1], [2, 2], [3, 3]], vec![[1, 0], [1, 0], [2, 2]], vec![[1,1],[1,1],[1,1],[1,1]]] {
        let s = BlockStructure::from_blk(&blk).unwrap();
        let n = s.m_shape().0;
        let mut tot = 0.0;
        let mut worst = 0.0f64;
        for seed in 0..50u64 {
            let m = matrix(n, 12345 + seed);
            let t = Instant::now();
            let b = mussv(&m, &s).unwrap();
            let dt = t.elapsed().as_secs_f64();
            tot += dt;
            let u = mu_upper(&m, &s).unwrap().value;
            let gap = (b.upper - b.lower) / b.upper;
            worst = worst.max(gap);
            if seed < 5 || gap > 1e-6 { println!("{blk:?} seed {seed}: upper {:.12} (opt {:.12}) lower {:.12} gap {gap:.1e} det {:.1e} {:.1} us", b.upper, u, b.lower, b.det_check, dt*1e6); }
        }
        println!("{blk:?}: mean {:.1} us, worst gap {worst:.1e}", tot / 50.0 * 1e6);
    }
}
