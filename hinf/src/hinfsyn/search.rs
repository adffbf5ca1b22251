//! The γ bracket of `hinfsyn`: bisection, accelerated by predicting the threshold from the
//! margins of the existence conditions, and safeguarded so it is never much slower than
//! bisection.
//!
//! The optimal γ is the largest of the thresholds of the conditions (Glover–Doyle 1988): the
//! `X∞` and `Y∞` Hamiltonians lose their dichotomy (a pair of eigenvalues meets on the
//! imaginary axis) or the coupling `ρ(X∞Y∞) < γ²` fails. Each has a margin that is smooth in
//! γ and, near its threshold, close to linear: `(min |Re λ(H)|)²` (a generic collision of two
//! eigenvalues at `jω₀` gives `Re λ ∝ √(γ − γ*)`) and `1 − ρ(X∞Y∞)/γ²`. A root of each
//! margin's secant (regula falsi where the margin changes sign between trials, else the
//! extrapolation of the two trials nearest the bracket) predicts its threshold; the largest
//! prediction is the estimate `p` of `γ_opt`. This is the idea of the secant/Newton variants
//! of the γ-iteration (e.g. Scherer, "H∞-optimization without assumptions on finite or
//! infinite zeros", SIAM J. Control Optim. 30 (1992), and the "bisection + secant" of SLICOT's
//! `SB10AD`, `JOB = 3`), with the bracket kept so every answer is certified by trials:
//! the next γ is `p(1 + 0.3·rtol)` (expected feasible: a new upper end next to the threshold),
//! or, when that is already at `hi`, `hi(1 − 0.9·rtol)` (expected infeasible: it closes the
//! bracket). A prediction outside `(lo, hi)`, or two interpolation steps in a row that did not
//! halve the bracket, give a bisection step instead (Brent's safeguard), so at most about
//! three times the bisection's trials are ever needed and usually far fewer.

/// The margins of the existence conditions at one γ (`None` where not computed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Margins {
    /// `(min |Re λ|)²` over the stable eigenvalues of the `X∞` Hamiltonian (`A − B·K_X`).
    pub hx: Option<f64>,
    /// The same for the `Y∞` Hamiltonian.
    pub hy: Option<f64>,
    /// `1 − ρ(X∞Y∞)/γ²`.
    pub coupling: Option<f64>,
}

impl Margins {
    fn get(&self, c: usize) -> Option<f64> {
        [self.hx, self.hy, self.coupling][c].filter(|m| m.is_finite())
    }
}

/// What the step in progress was.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    Bisection,
    /// Just above the prediction (expected feasible).
    Above,
    /// Just below `hi` (expected infeasible, closing the bracket).
    Close,
}

/// The bracket `lo < γ_opt ≤ hi` (`lo` infeasible or a lower bound, `hi` feasible) and the
/// margins seen so far.
#[derive(Clone, Debug)]
pub(crate) struct Search {
    lo: f64,
    hi: f64,
    rtol: f64,
    points: Vec<(f64, Margins)>,
    /// Interpolation steps left: about the bisection's count, so the search never takes more
    /// than about twice its trials.
    budget: u32,
    /// Set when a closing step was feasible (the prediction was too high): bisect next.
    bisect_next: bool,
    pending: Option<Step>,
    /// The previous step's prediction.
    previous: Option<f64>,
}

impl Search {
    /// A bracket with `lo ≥ 0` (0: no lower end known yet; steps then halve `hi`) and the
    /// feasible `hi` with its margins.
    pub fn new(lo: f64, hi: f64, rtol: f64, points: Vec<(f64, Margins)>) -> Self {
        let bisections = if lo > 0.0 {
            ((hi - lo) / (rtol * lo)).log2().ceil().max(0.0) as u32
        } else {
            40
        };
        Self {
            lo,
            hi,
            rtol,
            points,
            budget: bisections + 2,
            bisect_next: false,
            pending: None,
            previous: None,
        }
    }

    /// The bracket.
    pub fn bracket(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// Whether `hi − lo ≤ rtol·hi`.
    pub fn done(&self) -> bool {
        self.hi - self.lo <= self.rtol * self.hi
    }

    /// The next γ to test, strictly inside `(lo, hi)`.
    pub fn next(&mut self) -> f64 {
        let mid = if self.lo > 0.0 {
            0.5 * (self.lo + self.hi)
        } else {
            0.5 * self.hi
        };
        let p = self.predict();
        let prev = std::mem::replace(&mut self.previous, p);
        let mut step = Step::Bisection;
        let mut g = mid;
        let bisect = std::mem::take(&mut self.bisect_next);
        if !bisect
            && self.budget > 0
            && let Some(p) = p.filter(|p| *p > self.lo && *p < self.hi)
        {
            // Aim above p by the change of the prediction since the last step (an estimate of
            // its error: the secants' errors shrink superlinearly), at least 0.3·rtol·p, at
            // most half-way to hi; when that reaches hi, close the bracket from below.
            let err = prev.map_or(0.0, |q| 0.5 * (p - q).abs());
            let above = (p + err.max(0.3 * self.rtol * p)).min(0.5 * (p + self.hi));
            let (s, t) = if above >= self.hi * (1.0 - 0.2 * self.rtol) {
                (Step::Close, self.hi * (1.0 - 0.9 * self.rtol))
            } else {
                (Step::Above, above)
            };
            if t > self.lo && t < self.hi {
                self.budget -= 1;
                step = s;
                g = t;
            }
        }
        self.pending = Some(step);
        g
    }

    /// Records the outcome of the trial at `g`.
    pub fn record(&mut self, g: f64, feasible: bool, margins: Margins) {
        if feasible {
            self.hi = self.hi.min(g);
        } else {
            self.lo = self.lo.max(g);
        }
        if margins != Margins::default() {
            self.points.push((g, margins));
        }
        match self.pending.take() {
            Some(Step::Close) if feasible => self.bisect_next = true,
            _ => {}
        }
    }

    /// The predicted threshold: the largest of the conditions' secant roots.
    fn predict(&self) -> Option<f64> {
        (0..3).filter_map(|c| self.root(c)).reduce(f64::max)
    }

    /// The secant root of condition `c`'s margin: regula falsi across its highest sign
    /// change, else the extrapolation of its two lowest positive trials (only with a
    /// positive slope: the margin grows with γ).
    fn root(&self, c: usize) -> Option<f64> {
        let mut pts: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter_map(|(g, m)| m.get(c).map(|v| (*g, v)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let secant = |(g1, m1): (f64, f64), (g2, m2): (f64, f64)| {
            let slope = (m2 - m1) / (g2 - g1);
            (slope > 0.0 && slope.is_finite()).then(|| g1 - m1 / slope)
        };
        if let Some(w) = pts.windows(2).rev().find(|w| w[0].1 <= 0.0 && w[1].1 > 0.0) {
            return secant(w[0], w[1]);
        }
        let mut pos: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.1 > 0.0).collect();
        pos.dedup_by(|a, b| a.0 == b.0);
        if pos.len() >= 3
            && let Some(r) = quadratic_root(pos[0], pos[1], pos[2])
        {
            return Some(r);
        }
        if pos.len() >= 2 {
            return secant(pos[0], pos[1]);
        }
        None
    }
}

/// The root below `p1.0` of the quadratic through three points `γ₁ < γ₂ < γ₃` of a margin
/// (Newton's divided differences), where the quadratic increases; `None` if there is none.
/// A margin that is concave near its threshold (a `√`-collision seen from afar) makes the
/// secant of the two nearest points undershoot; the quadratic follows the curvature.
fn quadratic_root(p1: (f64, f64), p2: (f64, f64), p3: (f64, f64)) -> Option<f64> {
    let d12 = (p2.1 - p1.1) / (p2.0 - p1.0);
    let d23 = (p3.1 - p2.1) / (p3.0 - p2.0);
    let c = (d23 - d12) / (p3.0 - p1.0);
    // m(γ₁ + u) = m₁ + b·u + c·u², b = d12 − c·(γ₂ − γ₁).
    let b = d12 - c * (p2.0 - p1.0);
    let m1 = p1.1;
    let disc = b * b - 4.0 * c * m1;
    if !(disc >= 0.0 && disc.is_finite()) || c == 0.0 {
        return None;
    }
    // The roots u = (−b ± √disc)/(2c), in the cancellation-free form; keep u < 0 with
    // m'(u) = b + 2cu > 0 (then the quadratic crosses zero upwards there).
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    [q / c, m1 / q]
        .into_iter()
        .filter(|u| u.is_finite() && *u < 0.0 && b + 2.0 * c * u > 0.0)
        .map(|u| p1.0 + u)
        .reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Runs the search on synthetic margins whose thresholds are `t` (condition c feasible
    /// for γ > t[c]; margin shapes: √-collision, linear, convex); returns (trials, bracket).
    fn run(t: [f64; 3], lo: f64, hi: f64, rtol: f64) -> (usize, (f64, f64)) {
        let margins = |g: f64| Margins {
            hx: (g > t[0]).then(|| (g - t[0]) / (1.0 + (g - t[0]))),
            hy: (g > t[1]).then(|| 3.0 * (g - t[1])),
            coupling: (g > t[0].max(t[1])).then(|| (g - t[2]) * (g - t[2]).abs() / g),
        };
        let opt = t.iter().copied().fold(0.0, f64::max);
        let mut s = Search::new(lo, hi, rtol, vec![(hi, margins(hi))]);
        let mut n = 0;
        while !s.done() {
            let g = s.next();
            assert!(g > s.lo && g < s.hi, "{g} outside ({}, {})", s.lo, s.hi);
            s.record(g, g > opt, margins(g));
            n += 1;
            assert!(n < 200, "no convergence");
        }
        (n, s.bracket())
    }

    #[test]
    fn brackets_the_optimum_in_fewer_trials_than_bisection() {
        let (n, (lo, hi)) = run([17.04, 12.0, 3.0], 16.0, 32.0, 1e-4);
        assert!(
            lo < 17.04 && 17.04 <= hi && hi - lo <= 1e-4 * hi,
            "{lo} {hi}"
        );
        // Bisection needs ⌈log2(16 / (1e-4·17))⌉ = 14.
        assert!(n < 14, "{n} trials");
    }

    proptest! {
        #[test]
        fn always_certifies_the_optimum_within_three_bisections(
            t0 in 0.1f64..10.0, t1 in 0.1f64..10.0, t2 in 0.1f64..10.0, rtol in 1e-8f64..1e-2,
        ) {
            let opt = t0.max(t1).max(t2);
            let (lo, hi) = (0.5 * opt, 4.0 * opt);
            let (n, (a, b)) = run([t0, t1, t2], lo, hi, rtol);
            prop_assert!(a < opt && opt <= b && b - a <= rtol * b);
            let bisections = ((hi - lo) / (rtol * opt)).log2().ceil() as usize;
            prop_assert!(n <= 3 * bisections + 3, "{} trials vs {} bisections", n, bisections);
        }

        #[test]
        fn halving_from_zero_lower_end_terminates(t in 1e-3f64..1.0, rtol in 1e-6f64..1e-2) {
            let (_, (a, b)) = run([t, 0.5 * t, 0.1 * t], 0.0, 1.0, rtol);
            prop_assert!(a < t && t <= b && b - a <= rtol * b);
        }
    }
}
