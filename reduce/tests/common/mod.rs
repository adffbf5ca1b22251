//! Double-double evaluation of transfer-function differences, shared by the tests that must
//! tell a reference's `‖G − Gr‖∞` from an attained value when `‖G − Gr‖ ≪ ‖G‖` (f64
//! evaluation then carries `ε·κ·‖G‖/‖G − Gr‖` relative error, 1e-4 on `reduce_pub_013`).

#![allow(dead_code, clippy::unwrap_used)] // Not every test uses every helper.

use nalgebra::DMatrix;
use robctl_lti::{Complex64, StateSpace};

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
pub struct Cdd {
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
    fn sub(self, o: Cdd) -> Cdd {
        Cdd {
            re: self.re.add(o.re.neg()),
            im: self.im.add(o.im.neg()),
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
pub fn eval_dd(g: &StateSpace, w: f64) -> Vec<Vec<Cdd>> {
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

/// `σ̄(G(jω) − Gr(jω))` with the difference taken in double-double: the entries of the
/// difference are exact to ~1e-30 absolute, so rounding them to `f64` and taking the largest
/// singular value in `f64` gives `σ̄` to ~ε relative of `‖G − Gr‖` itself.
pub fn sigma_err_dd(g: &StateSpace, gr: &StateSpace, w: f64) -> f64 {
    let (x, y) = (eval_dd(g, w), eval_dd(gr, w));
    let (p, m) = (g.ny(), g.nu());
    if p == 1 {
        // A row: σ̄ is its 2-norm, summed in double-double.
        let mut s = Dd::from(0.0);
        for j in 0..m {
            s = s.add(x[0][j].sub(y[0][j]).abs2());
        }
        return s.to_f64().sqrt();
    }
    let e = DMatrix::from_fn(p, m, |i, j| x[i][j].sub(y[i][j]).to_c64());
    e.singular_values().iter().copied().fold(0.0, f64::max)
}

/// Golden-section maximization of `f` on `[lo, hi]` (unimodal near a peak), `steps` steps
/// (the bracket shrinks by 0.618 per step); returns `(argmax, max)` of the points evaluated.
pub fn golden_max(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, steps: usize) -> (f64, f64) {
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - phi * (hi - lo);
    let mut x2 = lo + phi * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..steps {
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
