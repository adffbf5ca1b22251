//! Readers of the SLICOT example files (`shared/benchmarks/slicot-examples/{data,results}`)
//! shared by the SB10DD, SB10ED, SB10FD and SB10HD tests.
#![allow(dead_code)] // each includer uses a part
#![allow(clippy::unwrap_used)] // test harness: a panic is the failure report

use nalgebra::DMatrix;
use robctl_hinf::GeneralizedPlant;
use robctl_lti::{StateSpace, TimeBase};

pub fn path(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/benchmarks/slicot-examples/"
    ))
    .join(rel)
}

/// The numbers of one line (Fortran `D` exponents accepted).
pub fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .filter_map(|t| t.replace('D', "E").parse().ok())
        .collect()
}

/// Reads `r` rows of `c` numbers each from `lines` (one matrix row per line).
pub fn take(lines: &mut impl Iterator<Item = Vec<f64>>, r: usize, c: usize) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = (0..r).map(|_| lines.next().unwrap()).collect();
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

/// The matrix printed after the heading containing `title` in a results file.
pub fn result_matrix(text: &str, title: &str, r: usize, c: usize) -> DMatrix<f64> {
    let mut it = text
        .lines()
        .skip_while(|l| !l.contains(title))
        .skip(1)
        .map(numbers)
        .filter(|v| !v.is_empty());
    take(&mut it, r, c)
}

/// An SB10 example's plant (`N M NP NCON NMEAS`, then `A`, `B`, `C`, `D` by rows) in the
/// given time base, and the numbers of the line after `D` (γ, tolerances).
pub fn plant(routine: &str, time: TimeBase) -> (GeneralizedPlant, Vec<f64>) {
    let dat = std::fs::read_to_string(path(&format!("data/{routine}.dat"))).unwrap();
    let mut lines = dat.lines().skip(1).map(numbers).filter(|v| !v.is_empty());
    let dims = lines.next().unwrap();
    let [n, m, np, ncon, nmeas] = [0, 1, 2, 3, 4].map(|i| dims[i] as usize);
    let a = take(&mut lines, n, n);
    let b = take(&mut lines, n, m);
    let c = take(&mut lines, np, n);
    let d = take(&mut lines, np, m);
    let rest = lines.next().unwrap_or_default();
    let sys = StateSpace::with_time(a, b, c, d, time).unwrap();
    (GeneralizedPlant::new(sys, nmeas, ncon).unwrap(), rest)
}

/// The printed controller `(AK, BK, CK, DK)` of an SB10 example for plant `p`.
pub fn published_controller(routine: &str, p: &GeneralizedPlant) -> StateSpace {
    let res = std::fs::read_to_string(path(&format!("results/{routine}.res"))).unwrap();
    let (n, nu, ny) = (p.nx(), p.ncon(), p.nmeas());
    StateSpace::with_time(
        result_matrix(&res, "AK is", n, n),
        result_matrix(&res, "BK is", n, ny),
        result_matrix(&res, "CK is", nu, n),
        result_matrix(&res, "DK is", nu, ny),
        p.sys().time(),
    )
    .unwrap()
}

/// The largest entry difference of the four controller matrices, per matrix.
pub fn entry_diffs(k: &StateSpace, r: &StateSpace) -> [(&'static str, f64); 4] {
    [
        ("AK", (k.a() - r.a()).amax()),
        ("BK", (k.b() - r.b()).amax()),
        ("CK", (k.c() - r.c()).amax()),
        ("DK", (k.d() - r.d()).amax()),
    ]
}
