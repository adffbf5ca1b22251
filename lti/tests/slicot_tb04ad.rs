//! SLICOT TB04AD example: the transfer matrix of a 3-state, 2-input, 2-output system. TB04AD
//! prints each row over its least common denominator (after removing the row's uncontrollable
//! part); `StateSpace::to_tf` puts every entry over the characteristic polynomial `χ` (as
//! MATLAB's `ss2tf`, no cancellation). The two agree when `N_ij·d_i = N'_ij·χ` as polynomials;
//! the published coefficients are integers printed to 2 decimals, so they are exact, and the
//! products must agree to rounding (1e-12 of the largest coefficient).
#![allow(clippy::unwrap_used)] // Test code.

mod analysis_common;

use analysis_common::*;
use robctl_lti::{Polynomial, StateSpace};

#[test]
fn tb04ad_example() {
    let mut r = ListReader::slicot("TB04AD");
    let h = r.item(6);
    let [n, m, p] = [0, 1, 2].map(|i| h[i].parse::<usize>().unwrap());
    assert_eq!(h[5], "R");
    let a = r.matrix_rows(n, n);
    let b = r.matrix_cols(n, m);
    let c = r.matrix_rows(p, n);
    let d = r.matrix_rows(p, m);
    let t = StateSpace::new(a, b, c, d).unwrap().to_tf().unwrap();
    let res = slicot_result("TB04AD");
    let degrees: Vec<usize> = block_after(&res, "degrees of the denominator polynomials")[0]
        .iter()
        .map(|&x| x as usize)
        .collect();
    assert_eq!(degrees.len(), p);
    // "element ( i, j) is   n0 n1 …" / "-----" / "d0 d1 …": highest power first, padded.
    let lines: Vec<&str> = res.lines().collect();
    let mut checked = 0;
    for (k, l) in lines.iter().enumerate() {
        let Some(rest) = l.split_once(") is") else {
            continue;
        };
        let idx: Vec<usize> = l
            .split(['(', ',', ')'])
            .filter_map(|s| s.trim().parse().ok())
            .collect();
        let (i, j) = (idx[0] - 1, idx[1] - 1);
        let parse = |s: &str| -> Vec<f64> {
            s.split_whitespace()
                .filter_map(|t| t.parse().ok())
                .collect()
        };
        let deg = degrees[i];
        // Highest power first, degree+1 meaningful values; ascending for Polynomial.
        let to_poly = |v: Vec<f64>| {
            let mut asc: Vec<f64> = v[..=deg].to_vec();
            asc.reverse();
            Polynomial::new(asc).unwrap()
        };
        let num_pub = to_poly(parse(rest.1));
        let den_pub = to_poly(parse(lines[k + 2]));
        let lhs = t.num(i, j).unwrap() * &den_pub;
        let rhs = &num_pub * t.den(i, j).unwrap();
        let diff = &lhs - &rhs;
        let scale = lhs
            .coeffs()
            .iter()
            .chain(rhs.coeffs())
            .fold(0.0_f64, |s, c| s.max(c.abs()));
        let err = diff.coeffs().iter().fold(0.0_f64, |s, c| s.max(c.abs()));
        assert!(
            err <= 1e-12 * scale,
            "T({i},{j}): N·d' − N'·χ has a coefficient {err:.3e} (scale {scale:.3e})"
        );
        checked += 1;
    }
    assert_eq!(checked, p * m);
}
