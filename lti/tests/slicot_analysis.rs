//! The published SLICOT examples of the analysis routines (AB08ND, AB13CD, AB13DD, TB01PD): data read
//! from `shared/benchmarks/slicot-examples/data/*.dat` as `READ_ORDER.md` describes, results
//! compared with `results/*.res` to their printed precision.
#![allow(clippy::unwrap_used)] // Test code.

mod analysis_common;

use analysis_common::*;
use nalgebra::DMatrix;
use robctl_lti::{Complex64, StateSpace, hinfnorm_with, minreal, zeros};

/// The integer after `=` on the line containing `heading`.
fn int_after_eq(res: &str, heading: &str) -> usize {
    let l = res.lines().find(|l| l.contains(heading)).unwrap();
    l.split('=').nth(1).unwrap().trim().parse().unwrap()
}

/// All number blocks following each occurrence of `heading`.
fn blocks_after_each(res: &str, heading: &str) -> Vec<Vec<Vec<f64>>> {
    let mut out = Vec::new();
    let mut rest = res;
    while let Some(i) = rest.find(heading) {
        out.push(block_after(&rest[i..], heading));
        rest = &rest[i + heading.len()..];
    }
    out
}

fn ints(v: &[Vec<f64>]) -> Vec<usize> {
    v.iter().flatten().map(|&x| x as usize).collect()
}

/// Half a unit in the last place of a number printed with `decimals` decimals.
fn half_unit(decimals: i32) -> f64 {
    0.5 * 10f64.powi(-decimals)
}

#[test]
fn ab08nd_example() {
    let mut r = ListReader::slicot("AB08ND");
    let h = r.item(5);
    let (n, m, p): (usize, usize, usize) = (
        h[0].parse().unwrap(),
        h[1].parse().unwrap(),
        h[2].parse().unwrap(),
    );
    let (a, b, c, d) = r.system_rows(n, m, p);
    let res = slicot_result("AB08ND");
    // The zeros are printed with 4 decimals.
    let tol = half_unit(4);

    // The example first finds the output-decoupling zeros and the left indices of (A, C)
    // (the pencil [A − λI; C]: we append a zero input column, which only adds a right index
    // 0), then the input-decoupling zeros and the right indices of (A, B).
    let obs = StateSpace::new(
        a.clone(),
        DMatrix::zeros(n, 1),
        c.clone(),
        DMatrix::zeros(p, 1),
    )
    .unwrap();
    let zo = zeros(&obs).unwrap();
    let kl = ints(&block_after(&res, "left Kronecker indices of (A,C)"));
    assert_eq!(sorted(zo.left_kronecker.clone()), sorted(kl));
    assert_eq!(
        n - zo.finite.len(),
        int_after_eq(&res, "observable subspace")
    );
    let afs = blocks_after_each(&res, "The matrix AF is");
    let want: Vec<Complex64> = afs[0].iter().map(|r| Complex64::new(r[0], 0.0)).collect();
    assert!(
        match_sets(&zo.finite, &want, &vec![tol; want.len()]),
        "{:?}",
        zo.finite
    );

    let ctr = StateSpace::new(
        a.clone(),
        b.clone(),
        DMatrix::zeros(1, n),
        DMatrix::zeros(1, m),
    )
    .unwrap();
    let zc = zeros(&ctr).unwrap();
    let kr = ints(&block_after(&res, "right Kronecker indices of (A,B)"));
    assert_eq!(sorted(zc.right_kronecker.clone()), sorted(kr));
    assert_eq!(
        n - zc.finite.len(),
        int_after_eq(&res, "controllable subspace")
    );
    let want: Vec<Complex64> = afs[1].iter().map(|r| Complex64::new(r[0], 0.0)).collect();
    assert!(
        match_sets(&zc.finite, &want, &vec![tol; want.len()]),
        "{:?}",
        zc.finite
    );

    // The invariant zeros of (A, B, C, D).
    let g = StateSpace::new(a, b, c, d).unwrap();
    let z = zeros(&g).unwrap();
    assert_eq!(
        z.finite.len(),
        int_after_eq(&res, "number of finite invariant zeros")
    );
    let want: Vec<Complex64> = block_after(&res, "The finite invariant zeros are")
        .iter()
        .map(|r| Complex64::new(r[0], r.get(1).copied().unwrap_or(0.0)))
        .collect();
    assert!(
        match_sets(&z.finite, &want, &vec![tol; want.len()]),
        "{:?}",
        z.finite
    );
    assert_eq!(
        z.n_infinite(),
        int_after_eq(&res, "number of infinite zeros")
    );
    // The example prints the order of each infinite zero; ours are counts by order.
    let mut orders = Vec::new();
    for (k, &cnt) in z.infinite_zero_orders.iter().enumerate() {
        orders.extend(std::iter::repeat_n(k + 1, cnt));
    }
    assert_eq!(
        orders,
        ints(&block_after(&res, "orders of the infinite zeros"))
    );
    assert_eq!(
        z.right_kronecker.len(),
        int_after_eq(&res, "number of right Kronecker")
    );
    assert_eq!(
        z.left_kronecker.len(),
        int_after_eq(&res, "number of left Kronecker")
    );
    let kl = ints(&block_after(
        &res,
        "left Kronecker (row) indices of (A,B,C,D)",
    ));
    assert_eq!(sorted(z.left_kronecker.clone()), sorted(kl));
}

#[test]
fn ab13dd_example() {
    let mut r = ListReader::slicot("AB13DD");
    // N; M; P; FPEAK (two reals: ω = FPEAK(1)/FPEAK(2)); TOL; DICO; JOBE; EQUIL; JOBD.
    let h = r.item(10);
    let (n, m, p): (usize, usize, usize) = (
        h[0].parse().unwrap(),
        h[1].parse().unwrap(),
        h[2].parse().unwrap(),
    );
    assert_eq!(
        (h[6].as_str(), h[7].as_str(), h[9].as_str()),
        ("C", "I", "D")
    );
    let (a, b, c, d) = r.system_rows(n, m, p);
    let g = StateSpace::new(a, b, c, d).unwrap();
    let res = slicot_result("AB13DD");
    let norm = block_after(&res, "L_infty norm of the system")[0][0];
    let fpeak = block_after(&res, "peak frequency")[0][0];
    // Printed with 10 significant digits (D format, mantissa in [0.1, 1)).
    let ulp = |x: f64| 0.5e-10 * 10f64.powf(x.abs().log10().floor() + 1.0);
    let rtol = 1e-12;
    let hn = hinfnorm_with(&g, rtol).unwrap();
    assert!(
        (hn.value - norm).abs() <= ulp(norm) + 2.0 * rtol * norm,
        "{} vs {norm}",
        hn.value
    );
    assert!(
        (hn.peak_freq - fpeak).abs() <= ulp(fpeak),
        "{} vs {fpeak}",
        hn.peak_freq
    );
}

/// AB13CD: the H∞ norm of three decoupled modes `[0 1; −aₖ −cₖ]` (damping ratios 1.4e-4,
/// 1e-5, 7e-7); the last one's peak, 5e5 at ω ≈ √2, is a resonance a grid would miss.
///
/// AB13CD prints 0.5000000006D+06, but the example asks it only for TOL = 1e-9 relative. The
/// true norm, the maximum of `|G(jω)|` evaluated here in a cancellation-free partial-fraction
/// form (`aₖ − ω²` by one fused multiply-add, so each term has relative error ~ε, not
/// ε·κ(jωI − A) ~ 1e-10), is 500000.0000794 (mpmath at 40 digits agrees: 500000.00007938888719
/// at ω = 1.41421356237781), 1.04e-9 below AB13CD's. So ours must meet that to 1e-11, and
/// AB13CD's figure to its TOL plus half a unit of its print.
#[test]
fn ab13cd_example() {
    let mut r = ListReader::slicot("AB13CD");
    let h = r.item(3);
    let (n, m, p): (usize, usize, usize) = (
        h[0].parse().unwrap(),
        h[1].parse().unwrap(),
        h[2].parse().unwrap(),
    );
    let (a, b, c, d) = r.system_rows(n, m, p);
    let tol: f64 = r.reals(1)[0];
    let g = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone()).unwrap();
    let res = slicot_result("AB13CD");
    let norm = block_after(&res, "H_infty norm of the system")[0][0];
    let fpeak = block_after(&res, "peak frequency")[0][0];
    let hn = hinfnorm_with(&g, 1e-12).unwrap();

    // |G(jω)| from the 2×2 diagonal blocks (the data's structure, checked).
    assert!((0..n).all(|i| (0..n).all(|j| i / 2 == j / 2 || a[(i, j)] == 0.0)));
    let mag = |w: f64| {
        let s = Complex64::new(0.0, w);
        let mut sum = Complex64::new(d[(0, 0)], 0.0);
        for k in (0..n).step_by(2) {
            assert!(a[(k, k)] == 0.0 && a[(k, k + 1)] == 1.0);
            let (ak, ck) = (-a[(k + 1, k)], -a[(k + 1, k + 1)]);
            // C_k (sI − A_k)⁻¹ B_k = [c1 c2] [s + c, 1; −a, s] [b1; b2] / (a − ω² + j·c·ω).
            let den = Complex64::new(w.mul_add(-w, ak), ck * w);
            let (b1, b2, c1, c2) = (b[(k, 0)], b[(k + 1, 0)], c[(0, k)], c[(0, k + 1)]);
            let num = c1 * ((s + ck) * b1 + b2) + c2 * (-ak * b1 + s * b2);
            sum += num / den;
        }
        sum.norm()
    };
    // Golden-section search around the reported peak, then the best of it and our peak.
    let (mut lo, mut hi) = (hn.peak_freq * (1.0 - 1e-5), hn.peak_freq * (1.0 + 1e-5));
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (x1, x2) = (hi - gr * (hi - lo), lo + gr * (hi - lo));
        if mag(x1) > mag(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let truth = mag(0.5 * (lo + hi)).max(mag(hn.peak_freq));
    println!(
        "ours {:.10} at ω = {:.12}; partial fractions {truth:.10}; AB13CD {norm:.10} at {fpeak}",
        hn.value, hn.peak_freq
    );
    assert!(
        (hn.value - truth).abs() <= 1e-11 * truth,
        "{} vs {truth}",
        hn.value
    );
    // AB13CD's figure: accurate to its TOL, then printed to 10 digits (half a unit: 5e-5).
    let ulp = 0.5e-10 * 10f64.powf(norm.log10().floor() + 1.0);
    assert!(
        (hn.value - norm).abs() <= tol * norm + ulp,
        "{} vs AB13CD {norm}",
        hn.value
    );
    // The peak frequency, printed to 10 digits: within half a unit.
    assert!(
        (hn.peak_freq - fpeak).abs() <= 0.5e-9,
        "{} vs {fpeak}",
        hn.peak_freq
    );
}

#[test]
fn tb01pd_example() {
    let mut r = ListReader::slicot("TB01PD");
    let h = r.item(6);
    let (n, m, p): (usize, usize, usize) = (
        h[0].parse().unwrap(),
        h[1].parse().unwrap(),
        h[2].parse().unwrap(),
    );
    assert_eq!((h[4].as_str(), h[5].as_str()), ("M", "N"));
    let a = r.matrix_rows(n, n);
    let b = r.matrix_cols(n, m);
    let c = r.matrix_rows(p, n);
    let g = StateSpace::new(a, b, c, DMatrix::zeros(p, m)).unwrap();
    let res = slicot_result("TB01PD");
    let nr = int_after_eq(&res, "order of the minimal realization");
    let mr = minreal(&g, 0.0).unwrap();
    assert_eq!(mr.sys.nx(), nr);
    // The printed minimal realization (4 decimals) defines the same transfer function; the
    // state coordinates are not unique, so the transfer functions are compared.
    let to_m = |blk: Vec<Vec<f64>>| {
        let (rows, cols) = (blk.len(), blk[0].len());
        DMatrix::from_fn(rows, cols, |i, j| blk[i][j])
    };
    let ar = to_m(block_after(&res, "state dynamics matrix of a minimal"));
    let br = to_m(block_after(&res, "input/state matrix of a minimal"));
    let cr = to_m(block_after(&res, "state/output matrix of a minimal"));
    let printed = StateSpace::new(ar, br, cr, DMatrix::zeros(p, m)).unwrap();
    for w in [0.1, 0.7, 2.0, 10.0] {
        let s = Complex64::new(0.0, w);
        let x = mr.sys.evalfr(s).unwrap();
        let y = printed.evalfr(s).unwrap();
        let z = g.evalfr(s).unwrap();
        // Entries rounded to 4 decimals perturb G by about 5e-5 × ‖(sI − A)⁻¹‖-sized terms;
        // 1e-3 relative covers it at these frequencies (none near a pole).
        assert!((&x - &y).norm() <= 1e-3 * y.norm(), "ω = {w}: {x} vs {y}");
        assert!((&x - &z).norm() <= 1e-13 * z.norm());
    }
}
