//! The SLICOT AB13MD example (data and printed result read from `shared/benchmarks`).
//!
//! AB13MD's conventions: NBLOCK(i) is the size of block i, ITYPE(i) = 1 a real block (a real
//! scalar, repeated NBLOCK(i) times), ITYPE(i) = 2 a full complex NBLOCK(i)×NBLOCK(i) block.
//! AB13MD computes the mixed upper bound with D- and G-scalings, as `mu_upper` does for
//! structures with real blocks.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use nalgebra::DMatrix;
use robctl_mu::{Block, BlockStructure, Complex64, mu_upper};

const DAT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/benchmarks/slicot-examples/data/AB13MD.dat"
);
const RES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/benchmarks/slicot-examples/results/AB13MD.res"
);

fn fnum(s: &str) -> f64 {
    s.trim().replace(['D', 'd'], "E").parse().unwrap()
}

/// (Z, structure, the structure with real blocks read as complex scalars, printed μ bound).
fn read() -> (DMatrix<Complex64>, BlockStructure, BlockStructure, f64) {
    let dat = std::fs::read_to_string(DAT).unwrap();
    let mut lines = dat.lines().skip(1);
    let ints =
        |l: &str| -> Vec<usize> { l.split_whitespace().map(|t| t.parse().unwrap()).collect() };
    let nm = ints(lines.next().unwrap());
    let (n, m) = (nm[0], nm[1]);
    let nblock = ints(lines.next().unwrap());
    let itype = ints(lines.next().unwrap());
    assert_eq!((nblock.len(), itype.len()), (m, m));
    let rest: String = lines.collect::<Vec<_>>().join(" ");
    let nums: Vec<f64> = rest
        .split(['(', ')', ','])
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .flat_map(|t| t.split_whitespace().map(fnum).collect::<Vec<_>>())
        .collect();
    assert_eq!(nums.len(), 2 * n * n);
    let z = DMatrix::from_fn(n, n, |i, j| {
        Complex64::new(nums[2 * (i * n + j)], nums[2 * (i * n + j) + 1])
    });
    let mk = |real_as_complex: bool| {
        let blocks = nblock
            .iter()
            .zip(&itype)
            .map(|(&k, &t)| match (t, real_as_complex) {
                (1, false) => Block::RepeatedReal(k),
                (1, true) => Block::RepeatedComplex(k),
                _ => Block::full(k),
            })
            .collect();
        BlockStructure::new(blocks).unwrap()
    };
    let res = std::fs::read_to_string(RES).unwrap();
    let bound = res
        .lines()
        .filter_map(|l| l.trim().replace('D', "E").parse::<f64>().ok())
        .next_back()
        .unwrap();
    (z, mk(false), mk(true), bound)
}

/// The complex-only D bound is an upper bound of the mixed one (G = 0 is allowed there): it
/// must not be below AB13MD's mixed bound by more than the printed digits.
#[test]
fn ab13md_complex_bound_is_not_below_mixed_bound() {
    let (z, _, s_cplx, printed) = read();
    let ub_c = mu_upper(&z, &s_cplx).unwrap();
    assert!(
        ub_c.value >= printed * (1.0 - 5e-10),
        "{} < {printed}",
        ub_c.value
    );
}

/// The D,G bound reproduces AB13MD's value to its printed 10 significant digits (half a unit
/// of the last digit, 5e-10 relative at 0.417…D+02, is the printing's resolution).
#[test]
fn ab13md_reproduces_printed_upper_bound() {
    let (z, s_mixed, s_cplx, printed) = read();
    let ub = mu_upper(&z, &s_mixed).unwrap();
    let ub_c = mu_upper(&z, &s_cplx).unwrap();
    println!(
        "AB13MD printed {printed:.10e}, ours mixed {:.12e}, complex {:.12e}",
        ub.value, ub_c.value
    );
    assert!((ub.value - printed).abs() <= 1.2e-10 * printed);
    // The certificate: the LMI value evaluated at the returned D and G.
    let g = ub.g.as_ref().unwrap();
    let x = &ub.d * &z * ub.d_right.clone().try_inverse().unwrap();
    let j = Complex64::new(0.0, 1.0);
    let h = x.adjoint() * &x + (g * &x - x.adjoint() * g) * j;
    let h = (&h + h.adjoint()) * Complex64::new(0.5, 0.0);
    let lmax = h.symmetric_eigenvalues().max();
    assert!((lmax.sqrt() - ub.value).abs() <= 1e-12 * ub.value);
}
