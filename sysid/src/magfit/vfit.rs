//! A second start for the log-magnitude fit: magnitude vector fitting of `|W|²`.
//!
//! `Φ(jω) = |W(jω)|²` is a rational function of `y = ω²` of degree n, with real
//! coefficients: `Φ = d + Σᵢ cᵢ/(y − aᵢ)`. Its poles and zeros in y are `y = −p²` for the poles
//! and zeros p of W, so W follows from them by taking the left-half-plane square roots
//! (the spectral factor), and `k² = d`. The poles aᵢ are found by Sanathanan–Koerner
//! relocation in the vector-fitting form (Gustavsen–Semlyen), which is linear at each step,
//! in a partial-fraction basis that stays well conditioned over many decades, and does not
//! depend on a greedy build-up of sections as the main start does.
//!
//! # References
//! B. Gustavsen and A. Semlyen, "Rational approximation of frequency domain responses by
//! vector fitting", IEEE Trans. Power Delivery 14(3) (1999) 1052–1061 (the relocation and its
//! real form); A. Semlyen and B. Gustavsen, "A half-size singularity test matrix for fast and
//! reliable passivity assessment of rational models", IEEE Trans. Power Delivery 24(1) (2009)
//! (zeros as eigenvalues of `A − b cᵀ/d`); D. De Tommasi, M. de Magistris, D. Deschrijver and
//! T. Dhaene, "Magnitude vector fitting", IEEE Microwave Wireless Compon. Lett. (2010) (fitting
//! `|H|²` in this way).

use nalgebra::{DMatrix, DVector};
use robctl_lti::Complex64;

use super::{Data, Params};

/// Relocation steps.
const STEPS: usize = 20;

/// The poles of the basis: real aᵢ, or pairs (a, ā) stored once with Im a > 0.
#[derive(Clone, Debug)]
struct Poles(Vec<Complex64>);

impl Poles {
    /// Number of real basis functions (two per pair).
    fn len(&self) -> usize {
        self.0.iter().map(|a| if a.im == 0.0 { 1 } else { 2 }).sum()
    }

    /// The real basis functions at y: 1/(y − a), or 2 Re(1/(y − a)), −2 Im(1/(y − a)).
    fn basis(&self, y: f64, out: &mut [f64]) {
        let mut k = 0;
        for &a in &self.0 {
            let r = Complex64::new(1.0, 0.0) / (Complex64::new(y, 0.0) - a);
            if a.im == 0.0 {
                out[k] = r.re;
                k += 1;
            } else {
                out[k] = 2.0 * r.re;
                out[k + 1] = -2.0 * r.im;
                k += 2;
            }
        }
    }

    /// The real state-space form (A, b) with cᵀ(yI − A)⁻¹b = Σ cᵢ φᵢ(y).
    fn realization(&self) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        let mut k = 0;
        for &p in &self.0 {
            if p.im == 0.0 {
                a[(k, k)] = p.re;
                b[k] = 1.0;
                k += 1;
            } else {
                a[(k, k)] = p.re;
                a[(k, k + 1)] = p.im;
                a[(k + 1, k)] = -p.im;
                a[(k + 1, k + 1)] = p.re;
                b[k] = 2.0;
                k += 2;
            }
        }
        (a, b)
    }

    /// From eigenvalues: one of each conjugate pair, real parts of nearly real ones, and the
    /// poles on the data's half-axis y > 0 (undamped in s) reflected to y < 0.
    fn from_eigs(ev: &[Complex64]) -> Self {
        let mut out = Vec::new();
        for &z in ev {
            if z.im.abs() <= 1e-10 * z.norm() {
                let r = z.re;
                out.push(Complex64::new(if r > 0.0 { -r } else { r }, 0.0));
            } else if z.im > 0.0 {
                out.push(z);
            }
        }
        Poles(out)
    }
}

/// Least squares `min ‖M x − r‖` (column-scaled QR, SVD fallback: [`crate::fit::poly::lstsq`]).
fn lsq(m: DMatrix<f64>, r: &DVector<f64>) -> Option<DVector<f64>> {
    let (x, _) = crate::fit::poly::lstsq(m, r).ok()?;
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The y-roots of W's sections: the spectral factor's poles or zeros p = −√(−y) (left half
/// plane), as biquads (ω₀, ζ) and real roots.
fn s_roots(y: &[Complex64], zmin: f64) -> (Vec<(f64, f64)>, Vec<f64>) {
    let mut quads = Vec::new();
    let mut reals = Vec::new();
    for &r in y {
        if r.im == 0.0 {
            reals.push(r.re.abs().sqrt());
        } else {
            let p = -(-r).sqrt();
            let w0 = p.norm();
            quads.push((w0, (-p.re / w0).max(zmin)));
        }
    }
    reals.sort_by(f64::total_cmp);
    // Adjacent real roots a ≤ b make a biquad with ω₀ = √(ab), ζ = (a + b)/(2√(ab)) ≥ 1.
    let mut single = Vec::new();
    let mut it = reals.chunks(2);
    for ch in &mut it {
        if let [a, b] = *ch {
            let w0 = (a * b).sqrt();
            quads.push((w0, (a + b) / (2.0 * w0)));
        } else {
            single.push(ch[0]);
        }
    }
    quads.sort_by(|a, b| a.0.total_cmp(&b.0));
    (quads, single)
}

/// Parameters of order `n` (≥ 2) from magnitude vector fitting of the working data; None if
/// the fit breaks down (a singular step, a non-positive gain or a section count that does not
/// match the order).
pub(super) fn start(data: &Data, n: usize) -> Option<Params> {
    let k = data.x.len();
    if n < 2 || k < 2 * n + 2 {
        return None;
    }
    let y: Vec<f64> = data.x.iter().map(|x| x * x).collect();
    let f: Vec<f64> = data.lm.iter().map(|l| (2.0 * l).exp()).collect();
    // Rows weighted by √v/f: the relative error of Φ, twice the log error for small errors.
    let wt: Vec<f64> = (0..k).map(|i| data.v[i].sqrt() / f[i]).collect();
    // Start: pairs at ζ = 0.5 over the band (and a real pole for odd n), as y = −p².
    let (l0, l1) = (data.lo.ln(), data.hi.ln());
    let npair = n / 2;
    let mut p0 = Vec::new();
    for i in 0..npair {
        let w0 = (l0 + (l1 - l0) * (i as f64 + 0.5) / npair as f64).exp();
        let p = Complex64::from_polar(w0, 2.0 * std::f64::consts::PI / 3.0);
        let a = -(p * p);
        p0.push(if a.im > 0.0 { a } else { a.conj() });
    }
    if n % 2 == 1 {
        p0.push(Complex64::new(-(0.5 * (l0 + l1)).exp().powi(2), 0.0));
    }
    let mut poles = Poles(p0);
    let mut phi = vec![0.0; n];
    for _ in 0..STEPS {
        // Σ cᵢφᵢ + d − f Σ c̃ᵢφᵢ = f, weighted.
        let mut m = DMatrix::zeros(k, 2 * n + 1);
        let mut r = DVector::zeros(k);
        for i in 0..k {
            poles.basis(y[i], &mut phi);
            for j in 0..n {
                m[(i, j)] = wt[i] * phi[j];
                m[(i, n + 1 + j)] = -wt[i] * f[i] * phi[j];
            }
            m[(i, n)] = wt[i];
            r[i] = wt[i] * f[i];
        }
        let sol = lsq(m, &r)?;
        let (a, b) = poles.realization();
        let ct = DVector::from_fn(n, |j, _| sol[n + 1 + j]);
        let ev = robctl_lti::linalg::eigvals(&(a - &b * ct.transpose())).ok()?;
        let next = Poles::from_eigs(&ev);
        if next.len() != n {
            return None;
        }
        poles = next;
    }
    // Residues and d with the poles fixed; zeros of N = eig(A − b cᵀ/d).
    let mut m = DMatrix::zeros(k, n + 1);
    let mut r = DVector::zeros(k);
    for i in 0..k {
        poles.basis(y[i], &mut phi);
        for j in 0..n {
            m[(i, j)] = wt[i] * phi[j];
        }
        m[(i, n)] = wt[i];
        r[i] = wt[i] * f[i];
    }
    let sol = lsq(m, &r)?;
    let d = sol[n];
    if !(d > 0.0 && d.is_finite()) {
        return None;
    }
    let (a, b) = poles.realization();
    let c = DVector::from_fn(n, |j, _| sol[j]);
    let zev = robctl_lti::linalg::eigvals(&(&a - &b * c.transpose() / d)).ok()?;
    let zeros = Poles::from_eigs(&zev);
    if zeros.len() != n {
        return None;
    }
    let (nq, nr) = s_roots(&zeros.0, data.zmin);
    let (dq, dr) = s_roots(&poles.0, data.zmin);
    if nq.len() != npair || dq.len() != npair || nr.len() != n % 2 || dr.len() != n % 2 {
        return None;
    }
    let mut th = vec![0.5 * d.ln()];
    for (&(wn, zn), &(wd, zd)) in nq.iter().zip(&dq) {
        th.extend([wn.ln(), zn.ln(), wd.ln(), zd.ln()]);
    }
    if n % 2 == 1 {
        th.extend([nr[0].ln(), dr[0].ln()]);
    }
    let mut p = Params {
        th,
        nbq: npair,
        first: n % 2 == 1,
    };
    if p.th.iter().any(|t| !t.is_finite()) {
        return None;
    }
    data.clamp(&mut p);
    Some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact |W|² of a known order-5 weight (a lightly damped pair, a well-damped pair, a real
    /// pole and zero): the vector-fitting start alone reproduces it, before any LM step.
    #[test]
    fn exact_magnitude_is_recovered_by_the_start_alone() {
        let x: Vec<f64> = (0..300)
            .map(|k| 0.01 * 10f64.powf(4.0 * k as f64 / 299.0))
            .collect();
        let wt = |s: Complex64| {
            1.7 * (s * s + 0.3 * s + 0.25) / (s * s + 0.02 * s + 1.0) * (s * s + 3.0 * s + 9.0)
                / (s * s + 2.0 * s + 25.0)
                * (s + 0.05)
                / (s + 0.4)
        };
        let lm: Vec<f64> = x
            .iter()
            .map(|&w| wt(Complex64::new(0.0, w)).norm().ln())
            .collect();
        let n = x.len() as f64;
        let data = Data {
            x: x.clone(),
            lm: lm.clone(),
            v: vec![1.0 / n; x.len()],
            lo: x[0],
            hi: x[x.len() - 1],
            zmin: 0.005,
        };
        let p = start(&data, 5).unwrap();
        assert_eq!((p.nbq, p.first), (2, true));
        let e = data.errors(&p);
        let worst = e.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // Relocation converges to the exact poles on noise-free data; the residual is the
        // least-squares rounding over a 10⁸ range of |W|².
        assert!(worst < 1e-8, "max log error {worst}");
    }
}
