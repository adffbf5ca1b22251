//! SLICOT TF01MD example: the output sequence of a discrete-time system from a given initial
//! state and input sequence (`x(k+1) = Ax(k) + Bu(k)`, `y(k) = Cx(k) + Du(k)`), read as
//! `READ_ORDER.md` describes and compared with `results/TF01MD.res` to its 4 printed decimals.
#![allow(clippy::unwrap_used)] // Test code.

mod analysis_common;

use analysis_common::*;
use nalgebra::{DMatrix, DVector};
use robctl_lti::StateSpace;

#[test]
fn tf01md_example() {
    let mut r = ListReader::slicot("TF01MD");
    let h = r.item(4);
    let [n, m, p, ny] = [0, 1, 2, 3].map(|i| h[i].parse::<usize>().unwrap());
    let a = r.matrix_cols(n, n);
    let b = r.matrix_cols(n, m);
    let c = r.matrix_cols(p, n);
    let d = r.matrix_cols(p, m);
    let x0 = DVector::from_vec(r.reals(n));
    // U is M × NY, column k the input at step k; lsim wants samples × inputs.
    let u = r.matrix_cols(m, ny).transpose();
    let g = StateSpace::new_discrete(a, b, c, d, 1.0).unwrap();
    let t: Vec<f64> = (0..ny).map(|k| k as f64).collect();
    let y = g.lsim(&u, &t, Some(&x0)).unwrap().y;
    let res = slicot_result("TF01MD");
    // "Y( k) :   y1" then "y2" on the next line: the numbers after each "Y(" heading.
    let published: Vec<f64> = res
        .lines()
        .skip_while(|l| !l.contains("output sequence"))
        .skip(1)
        .flat_map(|l| {
            let l = l.split(':').next_back().unwrap_or("");
            l.split_whitespace()
                .filter_map(|t| t.parse::<f64>().ok())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(published.len(), ny * p);
    let want = DMatrix::from_row_slice(ny, p, &published);
    let diff = (&y - &want).amax();
    // Half a unit of the 4th decimal (the data are exact 4-decimal numbers; 10 steps of a
    // stable system add rounding far below it).
    assert!(
        diff <= 0.5e-4 + 1e-12,
        "max |y − y_TF01MD| = {diff:.3e}\n{y:.4}"
    );
}
