//! Conformance case `reduce_pub_013` (balanced truncation of a 120-state model to r = 60):
//! the peer's `‖G − Gr‖∞` (AB13DD, 3.20356e-8) against ours (3.20937e-8). Here `σ̄(G − Gr)`
//! is evaluated in double-double arithmetic — `(jωI − A)X = B` by LU with iterative
//! refinement whose residuals are computed in double-double, then `C X + D` accumulated in
//! double-double — so `G(jω) − Gr(jω)` is exact to ~1e-30 absolute despite the cancellation
//! (‖G‖ ~ 1 vs ‖G − Gr‖ ~ 3e-8). A local maximization in ω near the peak then gives an
//! attained value of `σ̄`, i.e. a rigorous lower bound on the supremum, to compare with the
//! peer's figure — for our `Gr` and for the peer's own reduced model from the reference file.

#![allow(clippy::unwrap_used)] // Test helpers: a malformed reference file should fail loudly.

use std::path::PathBuf;

use nalgebra::DMatrix;
use robctl_lti::{Complex64, StateSpace, hinfnorm};
use robctl_reduce::{Method, Order, balred};
use serde_json::Value;

mod common;
use common::{golden_max, sigma_err_dd};

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let c = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), c, |i, j| rows[i][j].as_f64().unwrap())
}

fn sys(v: &Value) -> StateSpace {
    StateSpace::new(mat(&v["A"]), mat(&v["B"]), mat(&v["C"]), mat(&v["D"])).unwrap()
}

#[test]
#[ignore = "slow: ~120 double-double evaluations of a 120-state model, ~20 s in a debug build"]
fn pub013_peer_err_hinf_is_below_an_attained_value() {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/peers/refs-public/reduce.json"
    ));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let case = v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "reduce_pub_013")
        .unwrap();
    let g = sys(&case["inputs"]["sys"]);
    let bt = case["expected"]["balanced_truncation"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["order"] == 60)
        .unwrap();
    let e_peer = bt["err_hinf"].as_f64().unwrap();
    let w_peer = bt["err_peak_freq"].as_f64().unwrap();
    let rel_tol = case["tol"]["bt_err_hinf_rel"].as_f64().unwrap();
    let gr_peer = sys(&bt["reduced"]);
    let ours = balred(&g, Order::Fixed(60), Method::SqrtBalanced).unwrap();
    let h = hinfnorm(&(&g - &ours.sys).unwrap()).unwrap();
    eprintln!(
        "ours: hinfnorm {:.10e} at ω = {:.10}, certified ≤ {:.10e}; peer {e_peer:.10e} at ω = {w_peer:.10}",
        h.value, h.peak_freq, h.upper_bound
    );
    // Agreement of the two reduced models in double-double at the peak: both are the same
    // truncation up to rounding, so their errors should nearly coincide.
    for (name, gr) in [("ours", &ours.sys), ("peer Gr", &gr_peer)] {
        let at_peer = sigma_err_dd(&g, gr, w_peer);
        let at_ours = sigma_err_dd(&g, gr, h.peak_freq);
        let lo = h.peak_freq.min(w_peer) * 0.98;
        let hi = h.peak_freq.max(w_peer) * 1.02;
        let (wm, fm) = golden_max(|w| sigma_err_dd(&g, gr, w), lo, hi, 60);
        eprintln!(
            "{name}: σ̄(G − Gr) in double-double: {at_peer:.10e} at the peer's ω, \
             {at_ours:.10e} at our ω, local max {fm:.10e} at ω = {wm:.10}"
        );
        if name == "peer Gr" {
            // The peer's figure is σ̄ at its own peak frequency, accurately evaluated (to the
            // f64 evaluation noise of 2e-5 – 2e-4 relative measured at these frequencies):
            // AB13DD stopped at a lower local peak.
            assert!(
                (at_peer - e_peer).abs() <= 1e-4 * e_peer,
                "peer value {e_peer:.10e} vs σ̄ at its ω {at_peer:.10e}"
            );
        }
        // An attained value is a lower bound on the supremum: the peer's figure lies below
        // it by more than the case's tolerance, for its own reduced model as well.
        assert!(
            fm > e_peer * (1.0 + rel_tol),
            "{name}: the attained {fm:.10e} does not exceed the peer's {e_peer:.10e}"
        );
        // How far plain f64 evaluation is from the truth here: σ̄ of the error system's
        // realization (what hinfnorm evaluates) and of G(jω) − Gr(jω) from two f64 solves.
        let err_sys = (&g - gr).unwrap();
        let f64_sys = err_sys.evalfr(Complex64::new(0.0, wm)).unwrap().norm();
        let s = Complex64::new(0.0, wm);
        let f64_diff = (g.evalfr(s).unwrap() - gr.evalfr(s).unwrap()).norm();
        eprintln!(
            "{name}: at ω = {wm:.10}: f64 error system {f64_sys:.10e} (rel {:.1e}), \
             f64 G − Gr {f64_diff:.10e} (rel {:.1e})",
            (f64_sys - fm) / fm,
            (f64_diff - fm) / fm
        );
        if name == "ours" {
            // Our certified upper bound must not be below an attained value.
            assert!(fm <= h.upper_bound * (1.0 + 1e-9));
            eprintln!(
                "ours: hinfnorm exceeds the double-double maximum by {:.2e} relative",
                (h.value - fm) / fm
            );
        }
    }
}
