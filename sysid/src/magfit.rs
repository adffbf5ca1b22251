//! Magnitude fitting: a stable, minimum-phase SISO weight `W(s)` whose `|W(jω)|` fits given
//! magnitude data in log magnitude, optionally as an upper bound. It makes uncertainty
//! weights from a residual envelope, and μ's D-scales from the pointwise scalings.
//!
//! **Model.** `W(s) = k · Π_i (s² + 2ζ_ni ω_ni s + ω_ni²)/(s² + 2ζ_di ω_di s + ω_di²)`
//! `· [(s + a)/(s + c)]` (biquads, plus one first-order section for an odd order), every
//! positive quantity written as `exp(θ)`. Each section then has all its poles and zeros in the
//! open left half-plane for every θ, so `W` is stable and minimum phase by construction. This
//! is the "robust inside D-K" requirement: no parameter value can produce a bad weight. A
//! biquad with `ζ > 1` is two real poles (or zeros).
//!
//! **Fit.** Gauss–Newton with Levenberg–Marquardt damping \[1\] on the log-magnitude residual
//! `e_k = ln|W(jω_k)| − ln m_k`, with the analytic Jacobian of the sections. The cost is
//! `Σ v_k ρ(e_k) e_k²`, where `v_k` are log-frequency quadrature weights (each decade counts
//! equally, whatever the grid) and `ρ = penalty` where `W` under-bounds the data (`e < 0`),
//! 1 elsewhere: the asymmetric penalty of the quarter-car prototype (TARGETS.md, 6×). The cost
//! is C¹, and Gauss–Newton on the current sign pattern is consistent. In
//! [`MagFitMode::UpperBound`] the gain is then raised by `max_k(−e_k)`, so `|W| ≥ m` at every
//! point. Before the shift, a continuation in the penalty (×8, ×64, ×512) and Lawson's
//! reweighting move the fit towards the minimax one, which is what makes the excess small.
//!
//! **Start and order.** Orders are built up two at a time, each from the previous solution
//! (a continuation, the greedy form of the "straight-line asymptote" start \[2\]). A new biquad
//! starts as a peaking section, numerator = denominator frequency at the largest residual,
//! with the damping ratio set so its peak cancels that residual. LM then moves all sections.
//! Two candidates (largest positive and largest negative residual) are tried and the better
//! kept. An odd order starts from a first-order shelf. A second start at the requested order
//! (at every order tried, with [`MagOrder::Auto`]; n ≥ 2) comes from magnitude vector fitting of `|W|²` as a rational function of ω² (`vfit.rs`:
//! linear pole relocation, then the left-half-plane spectral factor), which does not depend
//! on the build-up; the lower least-squares cost after LM goes on. On exact data of 33 known
//! weights of orders 2–12, the build-up alone stopped in local minima on 3 (up to 0.56 dB),
//! the two starts on none. With [`MagOrder::Auto`] the first order whose maximum log error is
//! within the tolerance is returned.
//!
//! # References
//! \[1\] D. W. Marquardt, J. SIAM 11(2) (1963) 431–441; J. J. Moré, "The Levenberg–Marquardt
//!     algorithm: implementation and theory", LNM 630 (1978) 105–116.
//! \[2\] G. Balas, R. Chiang, A. Packard, M. Safonov, *Robust Control Toolbox User's Guide*,
//!     `fitmagfrd` (log-magnitude fit of a stable minimum-phase system, with upper-bound
//!     constraints); K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, §11.5
//!     (D-scale fitting in D-K iteration).

use nalgebra::{DMatrix, DVector};
use robctl_lti::StateSpace;

use crate::fit::validate;
use crate::{Error, Result};

mod lp;
mod minimax;
mod vfit;

/// How the magnitude data are to be matched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MagFitMode {
    /// Least squares in log magnitude.
    Fit,
    /// Least squares in log magnitude with `penalty` (> 0) times the weight where `|W|` is
    /// below the data.
    Penalized {
        /// The penalty factor on under-bounding (the quarter-car prototype uses 6).
        penalty: f64,
    },
    /// As `Penalized`, then the gain raised so that `|W(jω_k)| ≥ m_k` at every point.
    UpperBound {
        /// The penalty factor used during the fit.
        penalty: f64,
    },
}

/// The order of `W`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MagOrder {
    /// Exactly this order (number of poles).
    Fixed(usize),
    /// The lowest order `≤ max_order` whose maximum log error is `≤ tol_db` (dB); if none
    /// reaches it, the order with the smallest maximum error.
    Auto {
        /// The largest order tried.
        max_order: usize,
        /// The tolerance on `max_k |20 log10(|W(jω_k)| / m_k)|`.
        tol_db: f64,
    },
}

/// Options of [`fit_magnitude`].
#[derive(Clone, Debug)]
pub struct MagFitOptions {
    /// The order, fixed or chosen automatically.
    pub order: MagOrder,
    /// Fit, penalised fit or upper bound.
    pub mode: MagFitMode,
    /// Optional extra weight per frequency point (≥ 0), multiplied with the log-spacing weights.
    pub weights: Option<Vec<f64>>,
    /// Maximum Levenberg–Marquardt iterations per order and start.
    pub max_iterations: usize,
    /// The smallest damping ratio of every biquad's poles and zeros (default 0.005; in
    /// (0, 50)). A floor makes the weight smooth: it cannot ring at a step of the data.
    pub min_damping: f64,
    /// Also start the order (n ≥ 2) from magnitude vector fitting of `|W|²` and keep the
    /// better least-squares fit (default true; [module documentation](self)). It costs about
    /// one more Levenberg–Marquardt run per order fitted (measured 1.16× at order 12 on 2048
    /// points). Off, the fit is the build-up alone, as before this start existed (an
    /// application may pin that to keep a validated design reproducible).
    pub vector_fitting_start: bool,
}

impl MagFitOptions {
    /// A fit of the given fixed order in plain log magnitude, 200 iterations.
    ///
    /// # Example
    /// ```
    /// use robctl_sysid::magfit::{MagFitMode, MagFitOptions, MagOrder};
    /// let opt = MagFitOptions::new(4);
    /// assert_eq!((opt.order, opt.mode), (MagOrder::Fixed(4), MagFitMode::Fit));
    /// ```
    pub fn new(order: usize) -> Self {
        MagFitOptions {
            order: MagOrder::Fixed(order),
            mode: MagFitMode::Fit,
            weights: None,
            max_iterations: 200,
            min_damping: 0.005,
            vector_fitting_start: true,
        }
    }
}

/// A fitted weight and the evidence of the fit.
#[derive(Clone, Debug)]
pub struct MagFit {
    /// `W(s)`, SISO, stable and minimum phase, order [`MagFit::order`].
    pub sys: StateSpace,
    /// The order chosen.
    pub order: usize,
    /// `max_k |20 log10(|W(jω_k)|/m_k)|` in dB.
    pub max_err_db: f64,
    /// Mean of `|20 log10(|W(jω_k)|/m_k)|` in dB (unweighted mean over the points).
    pub mean_err_db: f64,
    /// Fraction of the points where `|W| < m` (0 in upper-bound mode, up to rounding:
    /// the bound is checked with a relative slack of 1e-12).
    pub frac_under: f64,
    /// The deepest under-bounding, `max_k 20 log10(m_k/|W(jω_k)|)` in dB (0 when bounded).
    pub max_under_db: f64,
    /// Whether the tolerance of [`MagOrder::Auto`] was met (always true for a fixed order).
    pub met_tolerance: bool,
    /// For each order tried, the order and its maximum error in dB.
    pub tried: Vec<(usize, f64)>,
}

/// Parameter layout: `[ln k, (ln ω_n, ln ζ_n, ln ω_d, ln ζ_d) per biquad, (ln a, ln c)?]`,
/// frequencies in the scaled variable `ω/ω_s`.
#[derive(Clone, Debug)]
struct Params {
    th: Vec<f64>,
    nbq: usize,
    first: bool,
}

impl Params {
    fn order(&self) -> usize {
        2 * self.nbq + usize::from(self.first)
    }
}

/// Largest number of points the iterations run on (see [`Data::binned`]).
const WORK_POINTS: usize = 400;

/// Linear programs per minimax fit (each one a trust-region step, see [`minimax`]).
const MINIMAX_STEPS: usize = 100;

/// A candidate evaluated on all points.
struct Finished {
    p: Params,
    max: f64,
    mean: f64,
    under: f64,
    max_under: f64,
}

/// The data in scaled, log form.
#[derive(Clone)]
struct Data {
    /// Scaled frequencies.
    x: Vec<f64>,
    /// ln m.
    lm: Vec<f64>,
    /// Quadrature × user weights, normalised to sum 1.
    v: Vec<f64>,
    lo: f64,
    hi: f64,
    /// The damping floor of the biquads.
    zmin: f64,
}

/// `½ ln((ω₀² − ω²)² + (2ζω₀ω)²)` and its derivatives in `ln ω₀`, `ln ζ`.
fn quad_log(lw: f64, lz: f64, x: f64) -> (f64, f64, f64) {
    let w0 = lw.exp();
    let z = lz.exp();
    let u = w0 * w0 - x * x;
    let v = 2.0 * z * w0 * x;
    let q = (u * u + v * v).max(f64::MIN_POSITIVE);
    (0.5 * q.ln(), (2.0 * w0 * w0 * u + v * v) / q, v * v / q)
}

/// `½ ln(a² + ω²)` and its derivative in `ln a`.
fn lin_log(la: f64, x: f64) -> (f64, f64) {
    let a = la.exp();
    let q = a * a + x * x;
    (0.5 * q.ln(), a * a / q)
}

impl Data {
    /// Merges the points into `nb` equal bins in log frequency: each bin keeps the sum of its
    /// weights and either its largest value at that point's frequency (`upper`: the bound is
    /// then met where it binds) or its weighted mean at the weighted mean log frequency.
    fn binned(&self, nb: usize, upper: bool) -> Data {
        let (l0, l1) = (self.x[0].ln(), self.x[self.x.len() - 1].ln());
        let width = (l1 - l0) / nb as f64;
        let mut out = Data {
            x: Vec::new(),
            lm: Vec::new(),
            v: Vec::new(),
            lo: self.lo,
            hi: self.hi,
            zmin: self.zmin,
        };
        let mut k = 0;
        for b in 0..nb {
            let end = if b + 1 == nb {
                f64::INFINITY
            } else {
                l0 + width * (b + 1) as f64
            };
            let (mut vs, mut sx, mut sl) = (0.0, 0.0, 0.0);
            let mut imax: Option<usize> = None;
            let start = k;
            while k < self.x.len() && self.x[k].ln() <= end {
                vs += self.v[k];
                sx += self.v[k] * self.x[k].ln();
                sl += self.v[k] * self.lm[k];
                if imax.is_none_or(|i| self.lm[k] > self.lm[i]) {
                    imax = Some(k);
                }
                k += 1;
            }
            let Some(im) = imax else { continue };
            out.v.push(vs);
            if upper || vs <= 0.0 {
                out.x.push(self.x[im]);
                out.lm
                    .push(if upper { self.lm[im] } else { self.lm[start] });
            } else {
                out.x.push((sx / vs).exp());
                out.lm.push(sl / vs);
            }
        }
        out
    }

    /// Log-magnitude of the model at every point, and optionally the Jacobian.
    fn eval(&self, p: &Params, jac: Option<&mut DMatrix<f64>>) -> Vec<f64> {
        let k = self.x.len();
        let mut out = vec![p.th[0]; k];
        let mut jm = jac;
        for (i, &x) in self.x.iter().enumerate() {
            if let Some(j) = jm.as_deref_mut() {
                j[(i, 0)] = 1.0;
            }
            for b in 0..p.nbq {
                let o = 1 + 4 * b;
                let (gn, dwn, dzn) = quad_log(p.th[o], p.th[o + 1], x);
                let (gd, dwd, dzd) = quad_log(p.th[o + 2], p.th[o + 3], x);
                out[i] += gn - gd;
                if let Some(j) = jm.as_deref_mut() {
                    j[(i, o)] = dwn;
                    j[(i, o + 1)] = dzn;
                    j[(i, o + 2)] = -dwd;
                    j[(i, o + 3)] = -dzd;
                }
            }
            if p.first {
                let o = 1 + 4 * p.nbq;
                let (hn, dn) = lin_log(p.th[o], x);
                let (hd, dd) = lin_log(p.th[o + 1], x);
                out[i] += hn - hd;
                if let Some(j) = jm.as_deref_mut() {
                    j[(i, o)] = dn;
                    j[(i, o + 1)] = -dd;
                }
            }
        }
        out
    }

    fn errors(&self, p: &Params) -> Vec<f64> {
        self.eval(p, None)
            .iter()
            .zip(&self.lm)
            .map(|(g, m)| g - m)
            .collect()
    }

    fn cost(&self, e: &[f64], penalty: f64) -> f64 {
        e.iter()
            .zip(&self.v)
            .map(|(&ek, &vk)| vk * if ek < 0.0 { penalty } else { 1.0 } * ek * ek)
            .sum()
    }

    /// Box of the parameters: frequencies within two decades of the band, dampings in
    /// [`MagFitOptions::min_damping`, 50], the gain free.
    fn bounds(&self, p: &Params) -> (Vec<f64>, Vec<f64>) {
        let (wlo, whi) = ((self.lo / 100.0).ln(), (self.hi * 100.0).ln());
        let (zlo, zhi) = (self.zmin.ln(), 50.0_f64.ln());
        let mut lo = vec![f64::NEG_INFINITY; p.th.len()];
        let mut hi = vec![f64::INFINITY; p.th.len()];
        for b in 0..p.nbq {
            let o = 1 + 4 * b;
            for (d, (l, h)) in [(wlo, whi), (zlo, zhi), (wlo, whi), (zlo, zhi)]
                .into_iter()
                .enumerate()
            {
                lo[o + d] = l;
                hi[o + d] = h;
            }
        }
        if p.first {
            let o = 1 + 4 * p.nbq;
            lo[o..o + 2].fill(wlo);
            hi[o..o + 2].fill(whi);
        }
        (lo, hi)
    }

    /// Projects `p` into [`Data::bounds`].
    fn clamp(&self, p: &mut Params) {
        let (lo, hi) = self.bounds(p);
        for (t, (l, h)) in p.th.iter_mut().zip(lo.iter().zip(&hi)) {
            *t = t.clamp(*l, *h);
        }
    }

    /// Levenberg–Marquardt on the (penalised) log-magnitude cost, from `p`.
    fn lm(&self, mut p: Params, penalty: f64, max_iter: usize) -> (Params, f64) {
        let k = self.x.len();
        let np = p.th.len();
        let mut e = self.errors(&p);
        let mut cost = self.cost(&e, penalty);
        let mut lambda = 1e-2;
        let mut jac = DMatrix::<f64>::zeros(k, np);
        let mut small = 0;
        for _ in 0..max_iter {
            let _ = self.eval(&p, Some(&mut jac));
            // Row weights sqrt(v ρ) on the current sign pattern.
            let mut jw = jac.clone();
            let mut rw = DVector::<f64>::zeros(k);
            for i in 0..k {
                let s = (self.v[i] * if e[i] < 0.0 { penalty } else { 1.0 }).sqrt();
                jw.row_mut(i).scale_mut(s);
                rw[i] = s * e[i];
            }
            let jtj = jw.tr_mul(&jw);
            let g = jw.tr_mul(&rw);
            let mut accepted = false;
            for _ in 0..10 {
                let mut a = jtj.clone();
                for d in 0..np {
                    a[(d, d)] += lambda * (jtj[(d, d)] + 1e-9);
                }
                let Some(step) = a.cholesky().map(|c| c.solve(&(-&g))) else {
                    lambda *= 10.0;
                    continue;
                };
                if step.iter().any(|s| !s.is_finite()) {
                    lambda *= 10.0;
                    continue;
                }
                let mut q = p.clone();
                for d in 0..np {
                    // A step of more than one unit in a log-parameter is a factor e: cap it so
                    // one bad linearisation cannot throw a section out of the band.
                    q.th[d] += step[d].clamp(-1.0, 1.0);
                }
                self.clamp(&mut q);
                let eq = self.errors(&q);
                let cq = self.cost(&eq, penalty);
                if cq.is_finite() && cq < cost {
                    let rel = (cost - cq) / cost.max(f64::MIN_POSITIVE);
                    p = q;
                    e = eq;
                    cost = cq;
                    lambda = (lambda * 0.3).max(1e-9);
                    accepted = true;
                    small = if rel < 1e-9 { small + 1 } else { 0 };
                    break;
                }
                lambda *= 10.0;
            }
            if !accepted || small >= 3 || cost == 0.0 {
                break;
            }
        }
        (p, cost)
    }

    /// Adds one biquad to `p`, tries the starts, returns the best after LM.
    fn add_biquad(&self, p: &Params, penalty: f64, max_iter: usize) -> (Params, f64) {
        let e = self.errors(p);
        let imax = argbest(&e, |a, b| a > b);
        let imin = argbest(&e, |a, b| a < b);
        let mut best: Option<(Params, f64)> = None;
        for &i in &[imin, imax] {
            let lw = self.x[i].ln();
            let zd: f64 = 0.5_f64.max(self.zmin);
            // At ω₀ the section's gain is ζ_n/ζ_d: choose it to cancel the residual there.
            let zn = (zd * (-e[i]).exp()).clamp(self.zmin, 50.0);
            let mut q = p.clone();
            let at = 1 + 4 * p.nbq;
            q.th.splice(at..at, [lw, zn.ln(), lw, zd.ln()]);
            q.nbq += 1;
            let (r, c) = self.lm(q, penalty, max_iter);
            if best.as_ref().is_none_or(|(_, cb)| c < *cb) {
                best = Some((r, c));
            }
        }
        best.unwrap_or_else(|| (p.clone(), self.cost(&e, penalty)))
    }

    /// Order 0 (gain only) or 1 (gain and a first-order shelf).
    fn base(&self, first: bool, penalty: f64, max_iter: usize) -> (Params, f64) {
        let mean: f64 = self.lm.iter().zip(&self.v).map(|(l, v)| l * v).sum();
        let p0 = Params {
            th: vec![mean],
            nbq: 0,
            first: false,
        };
        let (p0, c0) = self.lm(p0, penalty, max_iter);
        if !first {
            return (p0, c0);
        }
        let mut best: Option<(Params, f64)> = None;
        for &(da, dc) in &[
            (0.5, -0.5),
            (-0.5, 0.5),
            (2.0, 0.0),
            (0.0, 2.0),
            (-2.0, 0.0),
            (0.0, -2.0),
        ] {
            let q = Params {
                th: vec![p0.th[0], da, dc],
                nbq: 0,
                first: true,
            };
            let (r, c) = self.lm(q, penalty, max_iter);
            if best.as_ref().is_none_or(|(_, cb)| c < *cb) {
                best = Some((r, c));
            }
        }
        best.unwrap_or((p0, c0))
    }
}

fn argbest(v: &[f64], better: impl Fn(f64, f64) -> bool) -> usize {
    let mut b = 0;
    for i in 1..v.len() {
        if better(v[i], v[b]) {
            b = i;
        }
    }
    b
}

/// Realizes `W` (scaled parameters, frequency scale `ws`) as a cascade of sections:
/// each biquad `1 + ((a − c)s + (b − d))/(s² + cs + d)` with `A = [0 ω₀; −ω₀ −c]`
/// (`ω₀ = √d`), which keeps the entries of the order of the section's frequency.
fn realize(p: &Params, ws: f64) -> Result<StateSpace> {
    let n = p.order();
    let mut sections: Vec<[DMatrix<f64>; 4]> = Vec::new();
    for b in 0..p.nbq {
        let o = 1 + 4 * b;
        let (wn, zn) = (ws * p.th[o].exp(), p.th[o + 1].exp());
        let (wd, zd) = (ws * p.th[o + 2].exp(), p.th[o + 3].exp());
        let (na, nb) = (2.0 * zn * wn, wn * wn);
        let (dc, dd) = (2.0 * zd * wd, wd * wd);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, wd, -wd, -dc]);
        let bm = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 2, &[(nb - dd) / wd, na - dc]);
        sections.push([a, bm, c, DMatrix::from_element(1, 1, 1.0)]);
    }
    if p.first {
        let o = 1 + 4 * p.nbq;
        let (za, pc) = (ws * p.th[o].exp(), ws * p.th[o + 1].exp());
        sections.push([
            DMatrix::from_element(1, 1, -pc),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, za - pc),
            DMatrix::from_element(1, 1, 1.0),
        ]);
    }
    // Series cascade: x₂' = A₂x₂ + B₂(C₁x₁ + D₁u).
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DMatrix::<f64>::zeros(n, 1);
    let mut c = DMatrix::<f64>::zeros(1, n);
    let mut d = 1.0;
    let mut at = 0;
    for s in &sections {
        let m = s[0].nrows();
        // New section fed by the cascade so far: its input is c x + d u.
        let cprev = c.clone();
        a.view_mut((at, at), (m, m)).copy_from(&s[0]);
        for i in 0..m {
            for j in 0..at {
                a[(at + i, j)] = s[1][(i, 0)] * cprev[(0, j)];
            }
            b[(at + i, 0)] = s[1][(i, 0)] * d;
        }
        let dk = s[3][(0, 0)];
        for j in 0..at {
            c[(0, j)] = dk * cprev[(0, j)];
        }
        for j in 0..m {
            c[(0, at + j)] = s[2][(0, j)];
        }
        d *= dk;
        at += m;
    }
    let k = p.th[0].exp();
    c *= k;
    d *= k;
    Ok(StateSpace::new(a, b, c, DMatrix::from_element(1, 1, d))?)
}

/// Fits a stable, minimum-phase weight `W(s)` to magnitude data `m_k > 0` at `w_k` (rad/s)
/// in log magnitude; optionally an upper bound. See the [module documentation](self).
///
/// # Errors
/// [`Error::Dimension`] if `mag` (or the weights) differ in length from `w`,
/// [`Error::NonFinite`] for NaN/∞, [`Error::Argument`] for non-increasing frequencies,
/// non-positive magnitudes, negative weights, a penalty ≤ 0 or a tolerance ≤ 0,
/// [`Error::InsufficientData`] when the order has more parameters (`2n + 1`) than points.
///
/// # Example
/// ```
/// use robctl_sysid::magfit::{fit_magnitude, MagFitMode, MagFitOptions, MagOrder};
/// // A smooth bump like a D-scale: |(s² + 2 s + 4)/(s² + 0.4 s + 4)| on 0.01–100 rad/s.
/// let w: Vec<f64> = (0..200).map(|k| 0.01 * 10f64.powf(4.0 * k as f64 / 199.0)).collect();
/// let m: Vec<f64> = w.iter().map(|&x| {
///     let s = robctl_lti::Complex64::new(0.0, x);
///     ((s * s + 2.0 * s + 4.0) / (s * s + 0.4 * s + 4.0)).norm()
/// }).collect();
/// let mut opt = MagFitOptions::new(2);
/// opt.order = MagOrder::Auto { max_order: 6, tol_db: 1.0 };
/// opt.mode = MagFitMode::UpperBound { penalty: 6.0 };
/// let fit = fit_magnitude(&w, &m, &opt)?;
/// assert!(fit.sys.is_stable()? && fit.max_err_db <= 1.0 && fit.frac_under == 0.0);
/// # Ok::<(), robctl_sysid::Error>(())
/// ```
#[doc(alias = "fitmagfrd")]
#[doc(alias = "fitmag")]
pub fn fit_magnitude(w: &[f64], mag: &[f64], opt: &MagFitOptions) -> Result<MagFit> {
    validate::frequencies("fit_magnitude: frequencies w", w)?;
    if mag.len() != w.len() {
        return Err(Error::Dimension {
            what: "fit_magnitude: magnitudes".to_string(),
            expected: format!("{} (one per frequency)", w.len()),
            found: mag.len().to_string(),
        });
    }
    for (k, &m) in mag.iter().enumerate() {
        if !m.is_finite() {
            return Err(Error::NonFinite {
                what: "fit_magnitude: magnitudes".to_string(),
                index: k,
            });
        }
        if m <= 0.0 {
            return Err(Error::Argument {
                what: "fit_magnitude: magnitudes".to_string(),
                why: format!("magnitude {k} is {m:e}; log-magnitude fitting needs m > 0"),
            });
        }
    }
    let penalty = match opt.mode {
        MagFitMode::Fit => 1.0,
        MagFitMode::Penalized { penalty } | MagFitMode::UpperBound { penalty } => penalty,
    };
    if !(penalty.is_finite() && penalty > 0.0) {
        return Err(Error::Argument {
            what: "MagFitOptions::mode penalty".to_string(),
            why: format!("must be finite and > 0, got {penalty}"),
        });
    }
    let kpts = w.len();
    let (min_order, max_order, tol) = match opt.order {
        MagOrder::Fixed(n) => (n, n, f64::INFINITY),
        MagOrder::Auto { max_order, tol_db } => {
            if !(tol_db.is_finite() && tol_db > 0.0) {
                return Err(Error::Argument {
                    what: "MagOrder::Auto::tol_db".to_string(),
                    why: format!("must be finite and > 0, got {tol_db}"),
                });
            }
            (0, max_order.min(kpts.saturating_sub(1) / 2), tol_db)
        }
    };
    if 2 * min_order + 1 > kpts {
        return Err(Error::InsufficientData {
            what: "fit_magnitude".to_string(),
            why: format!(
                "order {min_order} has {} parameters but there are {kpts} points",
                2 * min_order + 1
            ),
        });
    }
    // Log-frequency quadrature weights (trapezoid in ln ω), times the user's.
    let lw: Vec<f64> = w.iter().map(|x| x.ln()).collect();
    let mut v: Vec<f64> = (0..kpts)
        .map(|k| {
            if kpts == 1 {
                1.0
            } else {
                let a = if k == 0 { lw[0] } else { lw[k - 1] };
                let b = if k + 1 == kpts {
                    lw[kpts - 1]
                } else {
                    lw[k + 1]
                };
                0.5 * (b - a)
            }
        })
        .collect();
    if !(opt.min_damping > 0.0 && opt.min_damping < 50.0) {
        return Err(Error::Argument {
            what: "MagFitOptions::min_damping".to_string(),
            why: format!("must be in (0, 50), got {}", opt.min_damping),
        });
    }
    if let Some(uw) = &opt.weights {
        if uw.len() != kpts {
            return Err(Error::Dimension {
                what: "MagFitOptions::weights".to_string(),
                expected: kpts.to_string(),
                found: uw.len().to_string(),
            });
        }
        for (k, &u) in uw.iter().enumerate() {
            if !u.is_finite() {
                return Err(Error::NonFinite {
                    what: "MagFitOptions::weights".to_string(),
                    index: k,
                });
            }
            if u < 0.0 {
                return Err(Error::Argument {
                    what: "MagFitOptions::weights".to_string(),
                    why: format!("weight {k} is negative ({u})"),
                });
            }
            v[k] *= u;
        }
    }
    let vs: f64 = v.iter().sum();
    if vs.is_nan() || vs <= 0.0 {
        return Err(Error::Argument {
            what: "MagFitOptions::weights".to_string(),
            why: "all weights are zero".to_string(),
        });
    }
    v.iter_mut().for_each(|x| *x /= vs);
    let ws = (w[0] * w[kpts - 1]).sqrt();
    let full = Data {
        x: w.iter().map(|x| x / ws).collect(),
        lm: mag.iter().map(|m| m.ln()).collect(),
        v,
        lo: w[0] / ws,
        hi: w[kpts - 1] / ws,
        zmin: opt.min_damping,
    };
    let upper = matches!(opt.mode, MagFitMode::UpperBound { .. });
    // The iterations run on at most WORK_POINTS log-spaced bins (an FFT grid is dense at high
    // frequency, where the log weights are small anyway); the bound and the reported errors
    // are computed on all the points.
    let data = if kpts > WORK_POINTS {
        full.binned(WORK_POINTS, upper)
    } else {
        full.clone()
    };
    let it = opt.max_iterations.max(1);
    // Final evaluation of a candidate on all points: the upper-bound shift, then the error
    // figures in dB.
    let finish = |mut p: Params| -> Finished {
        let mut e = full.errors(&p);
        if upper {
            let shift = e.iter().fold(0.0_f64, |m, &x| m.max(-x));
            // A relative slack of 1e-12 so that rounding in the realization cannot dip below.
            p.th[0] += shift + 1e-12;
            e.iter_mut().for_each(|x| *x += shift + 1e-12);
        }
        let db = 20.0 / std::f64::consts::LN_10;
        Finished {
            max: e.iter().fold(0.0_f64, |m, &x| m.max(x.abs())) * db,
            mean: e.iter().map(|x| x.abs()).sum::<f64>() / e.len() as f64 * db,
            under: e.iter().filter(|&&x| x < 0.0).count() as f64 / e.len() as f64,
            max_under: e.iter().fold(0.0_f64, |m, &x| m.max(-x)) * db,
            p,
        }
    };
    let mut tried = Vec::new();
    let mut best: Option<Finished> = None;
    let mut chain: [Option<Params>; 2] = [None, None];
    let mut met = false;
    for n in 0..=max_order {
        let par = n % 2;
        if min_order == max_order && par != max_order % 2 {
            // A fixed order needs only the chain of its own parity.
            continue;
        }
        let (mut p, cost) = match chain[par].take() {
            None => data.base(par == 1, penalty, it),
            Some(prev) => data.add_biquad(&prev, penalty, it),
        };
        // The second start, independent of the build-up: the better least-squares fit goes on.
        // A fixed order's lower orders only start the next one, so it is tried there alone.
        let second = (opt.vector_fitting_start && (n == max_order || min_order != max_order))
            .then(|| vfit::start(&data, n));
        if let Some(q) = second.flatten() {
            let (q, cq) = data.lm(q, penalty, it);
            if cq < cost {
                p = q;
            }
        }
        chain[par] = Some(p.clone());
        if n < min_order {
            continue;
        }
        let mut cand = finish(p.clone());
        if upper {
            // The minimax fit from the least-squares start: its error range is the bound's
            // excess after the gain shift.
            let c = finish(minimax::minimax(&full, p, MINIMAX_STEPS));
            if c.max < cand.max {
                cand = c;
            }
        }
        tried.push((n, cand.max));
        if let MagOrder::Auto { .. } = opt.order {
            if cand.max <= tol {
                best = Some(cand);
                met = true;
                break;
            }
            if best.as_ref().is_none_or(|b| cand.max < b.max) {
                best = Some(cand);
            }
        } else {
            best = Some(cand);
        }
    }
    let Some(Finished {
        p,
        max: max_err_db,
        mean: mean_err_db,
        under: frac_under,
        max_under: max_under_db,
    }) = best
    else {
        return Err(Error::InsufficientData {
            what: "fit_magnitude".to_string(),
            why: format!("no order could be fitted to {kpts} points"),
        });
    };
    let sys = realize(&p, ws)?;
    if !sys.is_stable()? {
        // Cannot happen with positive section parameters; checked because D-K relies on it.
        return Err(Error::NoConvergence {
            routine: "fit_magnitude (unstable realization)".to_string(),
            iterations: 0,
        });
    }
    Ok(MagFit {
        sys,
        order: p.order(),
        max_err_db,
        mean_err_db,
        frac_under,
        max_under_db,
        met_tolerance: met || matches!(opt.order, MagOrder::Fixed(_)),
        tried,
    })
}
