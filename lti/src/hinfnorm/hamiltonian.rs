//! The Hamiltonian matrix of the level-set test and its imaginary-axis eigenvalues.
//!
//! For `γ > σ̄(D)`, with `R = γ²I − DᵀD` and `S = γ²I − DDᵀ` (both positive definite),
//!
//! ```text
//!        [ A + B R⁻¹ Dᵀ C          γ B R⁻¹ Bᵀ       ]
//! H(γ) = [                                            ]
//!        [ −γ Cᵀ S⁻¹ C        −(A + B R⁻¹ Dᵀ C)ᵀ  ]
//! ```
//!
//! has `jω` as an eigenvalue iff `γ` is a singular value of `G(jω)` (Boyd, Balakrishnan &
//! Kabamba 1989, Theorem 1; Bruinsma & Steinbuch 1990, eq. (5)).
//!
//! \[1\] S. Boyd, V. Balakrishnan, P. Kabamba, Math. Control Signals Systems 2 (1989) 207–219.
//! \[2\] N. A. Bruinsma, M. Steinbuch, Systems & Control Letters 14 (1990) 287–293.

use crate::error::{Error, Result};
use nalgebra::DMatrix;
use num_complex::Complex64;

/// The blocks of `H(γ) = [F G; K −Fᵀ]`: `F = A + B R⁻¹ Dᵀ C`, `G = γ B R⁻¹ Bᵀ`,
/// `K = −γ Cᵀ S⁻¹ C`, with `G` and `K` symmetrized exactly.
pub(super) struct Blocks {
    f: DMatrix<f64>,
    g: DMatrix<f64>,
    k: DMatrix<f64>,
}

impl Blocks {
    /// The blocks for the continuous-time system `(A, B, C, D)`; `γ > σ̄(D)` is required.
    pub(super) fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DMatrix<f64>,
        d: &DMatrix<f64>,
        gamma: f64,
    ) -> Result<Self> {
        let (p, m) = d.shape();
        let g2 = gamma * gamma;
        let r = DMatrix::identity(m, m) * g2 - d.transpose() * d;
        let s = DMatrix::identity(p, p) * g2 - d * d.transpose();
        let not_pd = |what: &str| Error::Singular {
            what: format!("{what} = γ²I − … at γ = {gamma:e} (hinfnorm Hamiltonian)"),
            rcond: None,
        };
        let rc = r.cholesky().ok_or_else(|| not_pd("R"))?;
        let sc = s.cholesky().ok_or_else(|| not_pd("S"))?;
        // R⁻¹ Bᵀ and R⁻¹ Dᵀ C by Cholesky solves, S⁻¹ C likewise.
        let rib = rc.solve(&b.transpose());
        let ridc = rc.solve(&(d.transpose() * c));
        let sic = sc.solve(c);
        let sym = |x: DMatrix<f64>| (&x + x.transpose()) * 0.5;
        Ok(Blocks {
            f: a + b * ridc,
            g: sym(b * rib * gamma),
            k: sym(c.transpose() * sic * (-gamma)),
        })
    }

    /// The full `2n×2n` matrix `H(γ)`.
    pub(super) fn full(&self) -> DMatrix<f64> {
        let n = self.f.nrows();
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&self.f);
        h.view_mut((0, n), (n, n)).copy_from(&self.g);
        h.view_mut((n, 0), (n, n)).copy_from(&self.k);
        h.view_mut((n, n), (n, n)).copy_from(&(-self.f.transpose()));
        h
    }

    /// `‖H(γ)‖_F²`.
    fn norm_squared(&self) -> f64 {
        2.0 * self.f.norm_squared() + self.g.norm_squared() + self.k.norm_squared()
    }

    /// The squaring's error bound `δ = 10·n·ε·‖H‖_F²` (see [`SquaredTest`]).
    fn squared_delta(&self) -> f64 {
        10.0 * self.f.nrows() as f64 * f64::EPSILON * self.norm_squared()
    }

    /// Whether the squared route is likely to resolve the level set at peak frequency `wc`
    /// (Hamiltonian frequency; `None` for a peak at infinity) without falling back: its roots
    /// are known to about `√δ`, so eigenvalues of `H` within a few `√δ` of `0` or of `jω_c`
    /// (for a level near `γ`, those of `H` are near the poles `p` and `−p̄`) form groups that
    /// only the dense eigenvalues or inverse iteration resolve, the latter for at most
    /// [`refine_limit`] eigenvalues within `27√δ` (the reach of [`SquaredTest::refine`]). With
    /// more poles there, the dense route is taken from the start.
    pub(super) fn squared_resolves(&self, poles: &[Complex64], wc: Option<f64>) -> bool {
        let reach = 27.0 * self.squared_delta().sqrt();
        let crowded = poles
            .iter()
            .filter(|p| {
                p.norm() <= reach
                    || wc.is_some_and(|w| Complex64::new(p.re, p.im.abs() - w).norm() <= reach)
            })
            .count();
        2 * crowded <= refine_limit(2 * self.f.nrows())
    }
}

/// `H(γ)` for the continuous-time system `(A, B, C, D)`; `γ > σ̄(D)` is required.
#[cfg(test)]
pub(super) fn hamiltonian(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    gamma: f64,
) -> Result<DMatrix<f64>> {
    Ok(Blocks::new(a, b, c, d, gamma)?.full())
}

/// Relative distance from the imaginary axis below which an eigenvalue of `H(γ)` is taken as
/// a candidate crossing: `100·√ε ≈ 1.5e-6`.
///
/// Why this size: as γ approaches a peak, a pair `±jω` of eigenvalues coalesces into a double,
/// defective eigenvalue; a backward error `ε‖H‖` of the (non-structured) eigensolver moves a
/// defective pair by `O(√(ε‖H‖·|λ|))`, i.e. off the axis by a relative `O(√ε)`. A tighter test
/// would lose genuine crossings near the peak and stop the iteration early; a looser one only
/// adds candidates, and every candidate interval is verified by evaluating `σ̄` (a false one
/// costs one evaluation, never a wrong answer).
pub(super) fn axis_rtol() -> f64 {
    100.0 * f64::EPSILON.sqrt()
}

/// The non-negative imaginary parts of the eigenvalues of `h` near the imaginary axis
/// (see [`axis_rtol`]; an absolute floor `√ε·‖H‖_F` admits the pair near `ω = 0`), sorted.
pub(super) fn axis_frequencies(h: &DMatrix<f64>) -> Result<Vec<f64>> {
    let ev = crate::linalg::eigvals(h)?;
    let mut w = on_axis(&ev, axis_floor(h), 1.0);
    w.sort_by(f64::total_cmp);
    w.dedup();
    Ok(w)
}

/// The most groups [`SquaredTest::refine`] refines: each costs a complex LU of `H`, and three
/// cost about as much as the dense eigenvalues.
const MAX_GROUPS: usize = 2;

/// The most eigenvalues [`SquaredTest::refine`] computes by inverse iteration for one group of
/// a Hamiltonian of order `order` (`2n`): an eighth of them, or 4. Its steps cost
/// `O(order²·p)`; more would approach the dense route's `O(order³)` and converge slowly.
fn refine_limit(order: usize) -> usize {
    (order / 8).max(4)
}

/// The absolute floor of the axis test, `√ε·‖H‖_F`.
fn axis_floor(h: &DMatrix<f64>) -> f64 {
    f64::EPSILON.sqrt() * h.norm()
}

/// `Im λ` of the eigenvalues with `Im λ ≥ 0` and `|Re λ| ≤ scale·(axis_rtol·|λ| + floor)`.
fn on_axis(ev: &[Complex64], floor: f64, scale: f64) -> Vec<f64> {
    let (tol, floor) = (scale * axis_rtol(), scale * floor);
    ev.iter()
        .filter(|z| z.im >= 0.0 && z.re.abs() <= tol * z.norm() + floor)
        .map(|z| z.im)
        .collect()
}

/// The level-set test from the squared eigenvalues `μ = λ²` of Van Loan's method
/// (`crate::linalg::hamiltonian_eigvals_squared`).
///
/// An imaginary pair `±jω` gives `μ = −ω²`. The computed `μ` carry an absolute error up to
/// `δ = 10·n·ε·‖H‖_F²` (the squaring's backward error; 1.75·n·ε·‖H‖_F² was the largest seen
/// over 500 random Hamiltonians, see that module's tests), and a nearly double `μ` (two
/// crossings about to merge at a peak, or a pair just off the axis above it) splits by up to
/// `√(δ·|μ|)`; so a root `λ` is known to about `1.5·√δ`, and near `μ = 0` not even the sign
/// of `μ` is. A `μ` is flagged when it may come from a crossing:
/// `|Im μ| ≤ 2·axis_rtol·|μ| + 2(√(δ|μ|) + δ)` and `Re μ ≤ 1.5δ` (the largest `Re(−ω² + e)`
/// for `|e| ≤ δ + ω√δ` is `1.25δ`; the factors 2 and 1.5 are margin, which only adds flags),
/// or when `|μ| ≤ 4δ`.
///
/// [`SquaredTest::candidates`] are the flagged frequencies `√max(−Re μ, 0)`: no flag is the
/// certificate of no crossing. When the caller finds every candidate false (σ̄ below the
/// level between them), [`SquaredTest::refine`] recomputes the eigenvalues of `H` itself
/// near each group of flagged roots by shifted inverse iteration (`crate::linalg::eigvals_near`,
/// verified residual) and tests them as the dense route does.
pub(super) struct SquaredTest {
    /// The root `λ⁺ = √μ` with `Im λ⁺ ≥ 0` of each `μ` (the eigenvalue of `H` near `+jω`),
    /// flagged or not.
    roots: Vec<Complex64>,
    /// Which roots are flagged.
    flagged: Vec<bool>,
    /// `√δ`.
    sd: f64,
}

impl SquaredTest {
    /// `None` when Van Loan's method fails (the caller then takes the dense route).
    pub(super) fn new(h: &Blocks) -> Option<Self> {
        let mu = crate::linalg::hamiltonian_eigvals_squared(&h.f, &h.g, &h.k)?;
        let delta = h.squared_delta();
        let tau = 2.0 * axis_rtol();
        let flagged = mu
            .iter()
            .map(|z| {
                let r = z.norm();
                r <= 4.0 * delta
                    || (z.re <= 1.5 * delta
                        && z.im.abs() <= tau * r + 2.0 * ((delta * r).sqrt() + delta))
            })
            .collect();
        let roots = mu
            .iter()
            .map(|z| {
                let r = z.sqrt();
                if r.im < 0.0 { -r } else { r }
            })
            .collect();
        Some(SquaredTest {
            roots,
            flagged,
            sd: delta.sqrt(),
        })
    }

    /// The flagged frequencies, sorted.
    pub(super) fn candidates(&self) -> Vec<f64> {
        let mut w: Vec<f64> = self
            .roots
            .iter()
            .zip(&self.flagged)
            .filter(|(_, f)| **f)
            .map(|(z, _)| z.im)
            .collect();
        w.sort_by(f64::total_cmp);
        w.dedup();
        w
    }

    /// The crossings from the eigenvalues of `H` near the flagged roots: these are grouped
    /// (consecutive in `Im λ` with gaps ≤ 3√δ); each group is refined at the shift
    /// `r + j·(mean Im λ)`, `r` its radius (its spread plus 3√δ), for as many eigenvalues as
    /// there are estimates `±λ⁺` within `8r` of the shift. `None` when a refinement fails to
    /// converge, or when there are more than [`MAX_GROUPS`] groups.
    pub(super) fn refine(&self, h: &Blocks) -> Option<Vec<f64>> {
        let mut flagged: Vec<Complex64> = self
            .roots
            .iter()
            .zip(&self.flagged)
            .filter(|(_, f)| **f)
            .map(|(z, _)| *z)
            .collect();
        flagged.sort_by(|a, b| a.im.total_cmp(&b.im));
        let mut groups = Vec::new();
        let mut start = 0;
        while start < flagged.len() {
            let mut end = start + 1;
            while end < flagged.len() && flagged[end].im - flagged[end - 1].im <= 3.0 * self.sd {
                end += 1;
            }
            groups.push(&flagged[start..end]);
            start = end;
        }
        if groups.len() > MAX_GROUPS {
            return None;
        }
        let full = h.full();
        let floor = axis_floor(&full);
        let mut w = Vec::new();
        for group in groups {
            let centre = group.iter().map(|z| z.im).sum::<f64>() / group.len() as f64;
            let radius = group
                .iter()
                .map(|z| (z - Complex64::new(0.0, centre)).norm())
                .fold(0.0, f64::max)
                + 3.0 * self.sd;
            // The shift is one radius off the axis: a pair about to merge at a peak is nearly
            // defective, and a shift too near it leaves the second direction of its invariant
            // subspace below the solves' rounding. The group lies within two radii of the
            // shift; every estimate within eight is counted, so the basis gains a factor of
            // about 4 per step at worst.
            let shift = Complex64::new(radius, centre);
            let near = |z: Complex64| (z - shift).norm() <= 8.0 * radius;
            let p = self
                .roots
                .iter()
                .map(|&z| usize::from(near(z)) + usize::from(near(-z)))
                .sum::<usize>();
            let p = p.max(group.len());
            if p > refine_limit(full.nrows()) {
                // Many eigenvalues near one another (‖H‖ far above the modes that matter,
                // a stiff model): inverse iteration would converge slowly; the dense route.
                return None;
            }
            let (ev, rho) = crate::linalg::eigvals_near(&full, shift, p)?;
            // Backward error ρ instead of the dense route's ≈ n·ε·‖H‖: its tolerances, which
            // follow the √(backward error) sensitivity of a nearly defective pair, grow by √.
            let unit = full.nrows() as f64 * f64::EPSILON * full.norm();
            let scale = (rho / unit).sqrt().max(1.0);
            w.extend(on_axis(&ev, floor, scale));
        }
        w.sort_by(f64::total_cmp);
        w.dedup();
        Some(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn first_order_crossing() {
        // G = 1/(s+1): σ̄(G(jω)) = 1/√(1+ω²); γ = 0.5 is reached at ω = √3.
        let (a, b, c, d) = (dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]);
        let h = hamiltonian(&a, &b, &c, &d, 0.5).unwrap();
        let w = axis_frequencies(&h).unwrap();
        assert_eq!(w.len(), 1);
        assert!((w[0] - 3f64.sqrt()).abs() < 1e-12);
        let h = hamiltonian(&a, &b, &c, &d, 1.5).unwrap();
        assert!(axis_frequencies(&h).unwrap().is_empty());
    }
}
