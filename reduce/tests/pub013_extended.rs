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

/// A double-double number `hi + lo`, `|lo| ≤ ulp(hi)/2` (Dekker 1971; Hida, Li & Bailey 2001).
#[derive(Clone, Copy, Debug, Default)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd {
        hi: s,
        lo: (a - (s - bb)) + (b - bb),
    }
}

fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    Dd {
        hi: p,
        lo: a.mul_add(b, -p),
    }
}

impl Dd {
    fn from(x: f64) -> Self {
        Dd { hi: x, lo: 0.0 }
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.hi, o.hi);
        let t = two_sum(self.lo, o.lo);
        let v = two_sum(s.hi, s.lo + t.hi);
        two_sum(v.hi, v.lo + t.lo)
    }
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    /// `self · b` for an `f64` `b`.
    fn mul_f(self, b: f64) -> Dd {
        let p = two_prod(self.hi, b);
        two_sum(p.hi, p.lo + self.lo * b)
    }
    fn mul(self, o: Dd) -> Dd {
        let p = two_prod(self.hi, o.hi);
        two_sum(p.hi, p.lo + (self.hi * o.lo + self.lo * o.hi))
    }
    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// A complex double-double.
#[derive(Clone, Copy, Debug, Default)]
struct Cdd {
    re: Dd,
    im: Dd,
}

impl Cdd {
    fn add(self, o: Cdd) -> Cdd {
        Cdd {
            re: self.re.add(o.re),
            im: self.im.add(o.im),
        }
    }
    /// `self · z` for an `f64` complex `z`.
    fn mul_c(self, z: Complex64) -> Cdd {
        Cdd {
            re: self.re.mul_f(z.re).add(self.im.mul_f(z.im).neg()),
            im: self.re.mul_f(z.im).add(self.im.mul_f(z.re)),
        }
    }
    fn abs2(self) -> Dd {
        self.re.mul(self.re).add(self.im.mul(self.im))
    }
    fn to_c64(self) -> Complex64 {
        Complex64::new(self.re.to_f64(), self.im.to_f64())
    }
}

/// `G(jω)` in double-double: `X` with `(jωI − A)X = B` refined until the correction is below
/// 1e-31 relative, then `C X + D`. `jωI − A` is exact in `f64`, so the residual
/// `B − (jωI − A)X` computed in double-double is the true residual to ~1e-32.
fn eval_dd(g: &StateSpace, w: f64) -> Vec<Vec<Cdd>> {
    let (a, b, c, d) = g.matrices();
    let (n, m, p) = (g.nx(), g.nu(), g.ny());
    let mat = DMatrix::from_fn(n, n, |i, j| {
        Complex64::new(-a[(i, j)], if i == j { w } else { 0.0 })
    });
    let lu = mat.clone().lu();
    let mut x = vec![vec![Cdd::default(); m]; n];
    for _ in 0..8 {
        // r = B − M X in double-double.
        let mut r = DMatrix::<Complex64>::zeros(n, m);
        for j in 0..m {
            for i in 0..n {
                let mut acc = Cdd {
                    re: Dd::from(b[(i, j)]),
                    im: Dd::from(0.0),
                };
                for (k, xk) in x.iter().enumerate() {
                    acc = acc.add(xk[j].mul_c(-mat[(i, k)]));
                }
                r[(i, j)] = acc.to_c64();
            }
        }
        let dx = lu.solve(&r).unwrap();
        let (mut dn, mut xn) = (0.0_f64, 0.0_f64);
        for j in 0..m {
            for i in 0..n {
                x[i][j] = x[i][j].add(Cdd {
                    re: Dd::from(dx[(i, j)].re),
                    im: Dd::from(dx[(i, j)].im),
                });
                dn = dn.max(dx[(i, j)].norm());
                xn = xn.max(x[i][j].to_c64().norm());
            }
        }
        if dn <= 1e-31 * xn {
            break;
        }
    }
    (0..p)
        .map(|i| {
            (0..m)
                .map(|j| {
                    let mut acc = Cdd {
                        re: Dd::from(d[(i, j)]),
                        im: Dd::from(0.0),
                    };
                    for (k, xk) in x.iter().enumerate() {
                        acc = acc.add(xk[j].mul_c(Complex64::new(c[(i, k)], 0.0)));
                    }
                    acc
                })
                .collect()
        })
        .collect()
}

/// `σ̄(G(jω) − Gr(jω))` for a single-output model (`p = 1`: the row's 2-norm), with the
/// difference and the squares taken in double-double.
fn sigma_err_dd(g: &StateSpace, gr: &StateSpace, w: f64) -> f64 {
    assert_eq!(g.ny(), 1, "the row-norm shortcut needs p = 1");
    let (x, y) = (eval_dd(g, w), eval_dd(gr, w));
    let mut s = Dd::from(0.0);
    for j in 0..g.nu() {
        let e = x[0][j].add(Cdd {
            re: y[0][j].re.neg(),
            im: y[0][j].im.neg(),
        });
        s = s.add(e.abs2());
    }
    s.to_f64().sqrt()
}

/// Golden-section maximization of `f` on `[lo, hi]` (unimodal near a peak), 60 steps.
fn golden_max(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> (f64, f64) {
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - phi * (hi - lo);
    let mut x2 = lo + phi * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + phi * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - phi * (hi - lo);
            f1 = f(x1);
        }
    }
    if f1 > f2 { (x1, f1) } else { (x2, f2) }
}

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
        let (wm, fm) = golden_max(|w| sigma_err_dd(&g, gr, w), lo, hi);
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
