//! SLICOT SB10ED example (`shared/benchmarks/slicot-examples/{data,results}/SB10ED.*`): the
//! discrete-time H2-optimal controller (6 states, 5 inputs, 5 outputs, ncon = nmeas = 2,
//! D11 ≠ 0, D22 ≠ 0). Our discrete `h2syn` uses the formulas of SB10SD in general form, in
//! the plant's state coordinates, so the published matrices are compared entry by entry: each
//! must round to the printed one.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

#[path = "common/slicot_example.rs"]
mod slicot_example;

use robctl_hinf::h2syn;
use robctl_lti::{TimeBase, h2norm};
use slicot_example::{entry_diffs, plant, published_controller};

#[test]
fn sb10ed_example_published_controller_reproduced() {
    let (p, _) = plant("SB10ED", TimeBase::discrete(1.0).unwrap());
    let sol = h2syn(&p).unwrap();
    let k_ref = published_controller("SB10ED", &p);
    // Half a unit of the 4-decimal print, plus 1e-9 for the computation (the smallest
    // condition estimate SB10ED prints is 5.5e-4: rounding of ~1e-16 stays below 1e-12).
    for (name, diff) in entry_diffs(&sol.k, &k_ref) {
        println!("{name}: max |ours − printed| = {diff:.3e}");
        assert!(diff <= 0.5e-4 + 1e-9, "{name} differs by {diff:.3e}");
    }
    // The closed loops: ours Schur stable at the predicted optimum; the printed controller,
    // rounded, is no better.
    let cl = p.sys().lft(&sol.k).unwrap();
    assert!(cl.is_stable().unwrap());
    let norm = h2norm(&cl).unwrap();
    let norm_ref = h2norm(&p.sys().lft(&k_ref).unwrap()).unwrap();
    println!(
        "‖F_l‖₂: ours {norm:.10}, predicted {:.10}, printed controller {norm_ref:.10}",
        sol.predicted_norm
    );
    assert!((norm - sol.predicted_norm).abs() <= 1e-10 * norm);
    assert!(norm <= norm_ref * (1.0 + 1e-12));
}
