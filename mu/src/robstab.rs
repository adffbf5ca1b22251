//! Robust stability (and, with a performance block, robust performance) of an uncertain
//! closed loop from its μ sweep, as MATLAB's `robstab`: the margin, where it is reached, and
//! the smallest destabilizing perturbation found, also as a stable real-rational Δ(s).
//!
//! References: K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control* (1996), Theorem
//! 11.8 (robust stability ⇔ sup_ω μ_Δ(M(jω)) < 1/β for ‖Δ‖∞ < β) and the proof of Theorem 9.1
//! (a constant complex Δ destabilizing at ω₀ interpolated by all-pass factors: a rank-one
//! block σ u vᴴ becomes σ u(s) v(s)ᴴ with each entry |uₖ| times a first-order all-pass of the
//! right phase at ω₀, so ‖Δ‖∞ = σ); S. Skogestad and I. Postlethwaite, *Multivariable Feedback
//! Control* (2005), §8.10 (robust performance as μ with the performance block).

use nalgebra::DMatrix;
use num_complex::Complex64;
use robctl_lti::{StateSpace, append};

use crate::structure::{Block, BlockStructure};
use crate::sweep::{MuSweep, mu_sweep};
use crate::{Error, Result};

/// The result of [`robstab`].
#[derive(Debug, Clone)]
pub struct RobustStability {
    /// The stability margin is at least this: `1/max μ̄` (the peak upper bound, refined between
    /// grid points); every Δ in the structure with ‖Δ‖∞ < `margin_lower` keeps the loop stable
    /// (over the grid and the refined peak).
    pub margin_lower: f64,
    /// The margin is at most this: `1/max μ` of the lower bound, the size of the destabilizing Δ
    /// found (∞ if none was found).
    pub margin_upper: f64,
    /// Where the upper bound peaks (rad/s; the refined peak when there is one).
    pub critical_freq: f64,
    /// The peak of the upper bound (`1/margin_lower`).
    pub mu_upper: f64,
    /// The peak of the lower bound (`1/margin_upper`).
    pub mu_lower: f64,
    /// The destabilizing perturbation: the constant Δ of the largest lower bound, with
    /// σ̄(Δ) = `margin_upper`, and the frequency where `I − M(jω)Δ` is singular.
    pub worst: Option<WorstPerturbation>,
    /// The sweep the figures come from.
    pub sweep: MuSweep,
}

/// A destabilizing perturbation of [`RobustStability`].
#[derive(Debug, Clone)]
pub struct WorstPerturbation {
    /// Frequency (rad/s) where `I − M(jω)Δ` is singular.
    pub freq: f64,
    /// The constant complex Δ (block diagonal in the structure).
    pub delta: DMatrix<Complex64>,
    /// σ_min(I − M(jω)Δ)/(1 + σ̄(M)σ̄(Δ)), the certificate of the lower bound.
    pub det_check: f64,
    /// A stable real-rational Δ(s) with Δ(jω) = `delta` at `freq` and ‖Δ‖∞ = σ̄(`delta`)
    /// (continuous time, ω > 0, every full block rank one); `None` otherwise.
    pub dynamic: Option<StateSpace>,
    /// `‖Δ(jω) − delta‖ / ‖delta‖` of the realization (0 without one).
    pub realization_error: f64,
}

/// Robust stability analysis of the loop `M` closed with `Δ` (module docs): `m` is the
/// stable nominal map from Δ's outputs to its inputs (`w → z`), `structure` Δ's blocks,
/// `freqs` the grid (rad/s). With the last block a full performance block, the same figures
/// are the robust performance test: margin > 1 ⇔ robust performance.
///
/// # Errors
/// [`Error::Lti`] (`Unstable`) if `m` is not stable: the margin of an unstable nominal loop
/// is 0; the errors of [`mu_sweep`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{robstab, BlockStructure};
/// // M = 2/(s + 1) with one complex scalar: the loop 1 − Mδ is first singular for |δ| = 1/2
/// // at ω = 0.
/// let m = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![2.0], dmatrix![0.0])?;
/// let w: Vec<f64> = (0..40).map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 39.0)).collect();
/// let r = robstab(&m, &BlockStructure::from_blk(&[[1, 1]])?, &w)?;
/// assert!((r.margin_lower - 0.5).abs() < 1e-3 && r.margin_lower <= r.margin_upper + 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[doc(alias = "robustness margin")]
pub fn robstab(
    m: &StateSpace,
    structure: &BlockStructure,
    freqs: &[f64],
) -> Result<RobustStability> {
    if !m.is_stable()? {
        let worst = m
            .poles()?
            .into_iter()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .unwrap_or_default();
        return Err(Error::Lti(robctl_lti::Error::Unstable {
            what: "robstab (the nominal loop M)".into(),
            pole: format!("{:.6e}{:+.6e}j", worst.re, worst.im),
            why: "robust stability needs a stable nominal loop: its margin is 0".into(),
        }));
    }
    let sweep = mu_sweep(m, freqs, structure)?;
    let (critical_freq, mu_upper) = sweep.peak();
    // The largest certified lower bound: the refined peak's or a grid point's.
    let mut cand: Vec<(f64, &crate::mussv::MuBounds)> = sweep
        .freqs
        .iter()
        .copied()
        .zip(sweep.bounds.iter())
        .collect();
    if let Some(r) = sweep.refined.as_ref() {
        cand.push((r.freq, &r.bounds));
    }
    let best = cand
        .into_iter()
        .filter(|(_, b)| b.lower > 0.0 && b.delta.is_some())
        .max_by(|a, b| a.1.lower.total_cmp(&b.1.lower));
    let mu_lower = best.map_or(0.0, |(_, b)| b.lower);
    let worst = best.map(|(w, b)| {
        let delta = b.delta.clone().unwrap_or_default();
        let dynamic = if m.time().is_discrete() || !(w > 0.0 && w.is_finite()) {
            None
        } else {
            realize(structure, &delta, w)
        };
        let realization_error = dynamic.as_ref().map_or(0.0, |d| {
            d.evalfr(Complex64::new(0.0, w))
                .map(|v| (v - &delta).norm() / delta.norm().max(f64::MIN_POSITIVE))
                .unwrap_or(f64::INFINITY)
        });
        WorstPerturbation {
            freq: w,
            delta,
            det_check: b.det_check,
            dynamic,
            realization_error,
        }
    });
    Ok(RobustStability {
        margin_lower: 1.0 / mu_upper,
        margin_upper: if mu_lower > 0.0 {
            1.0 / mu_lower
        } else {
            f64::INFINITY
        },
        critical_freq,
        mu_upper,
        mu_lower,
        worst,
        sweep,
    })
}

/// `m·f(s)` with f a stable all-pass (or ±1) of phase `theta` at `w` > 0:
/// f(s) = ±(a − s)/(a + s), whose phase at jw is −2·atan(w/a) (sign +) or that plus π.
fn allpass(m: f64, theta: f64, w: f64) -> Option<StateSpace> {
    let pi = std::f64::consts::PI;
    // θ in (−π, π].
    let t = theta - (2.0 * pi) * ((theta + pi) / (2.0 * pi)).floor();
    let t = if t <= -pi { t + 2.0 * pi } else { t };
    let gain = |g: f64| StateSpace::gain(DMatrix::from_element(1, 1, g)).ok();
    const FLAT: f64 = 1e-12;
    if t.abs() <= FLAT {
        return gain(m);
    }
    if (pi - t.abs()).abs() <= FLAT {
        return gain(-m);
    }
    // Sign + for θ ∈ (−π, 0), sign − (phase θ − π) for θ ∈ (0, π).
    let (sign, phi) = if t < 0.0 { (1.0, t) } else { (-1.0, t - pi) };
    let a = w / (-phi / 2.0).tan();
    if !(a.is_finite() && a > 0.0) {
        return None;
    }
    // (a − s)/(a + s) = −1 + 2a/(s + a).
    StateSpace::new(
        DMatrix::from_element(1, 1, -a),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, sign * m * 2.0 * a),
        DMatrix::from_element(1, 1, -sign * m),
    )
    .ok()
}

/// The all-pass interpolation of the module docs; `None` for a full block that is not rank
/// one, or if a factor cannot be built.
fn realize(s: &BlockStructure, delta: &DMatrix<Complex64>, w: f64) -> Option<StateSpace> {
    let mut blocks = Vec::with_capacity(s.len());
    for (i, b) in s.blocks().iter().enumerate() {
        let (rr, cc) = (s.rows_of(i), s.cols_of(i));
        let di = delta
            .view((cc.start, rr.start), (cc.len(), rr.len()))
            .into_owned();
        let sys = match b {
            Block::RepeatedReal(k) => {
                StateSpace::gain(DMatrix::identity(*k, *k) * di[(0, 0)].re).ok()?
            }
            Block::RepeatedComplex(k) => {
                let z = di[(0, 0)];
                let f = allpass(z.norm(), z.arg(), w)?;
                append(&vec![&f; *k]).ok()?
            }
            Block::Full { .. } => {
                let svd = di.clone().svd(true, true);
                let sv = &svd.singular_values;
                let (u, vt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
                let s1 = sv[0];
                if sv.len() > 1 && sv[1] > 1e-10 * s1 {
                    return None;
                }
                // Δᵢ = s1 · u₁ (v₁ᴴ): a column of all-passes times a row of all-passes.
                let col: Vec<StateSpace> = (0..u.nrows())
                    .map(|k| allpass(u[(k, 0)].norm(), u[(k, 0)].arg(), w))
                    .collect::<Option<_>>()?;
                let row: Vec<StateSpace> = (0..vt.ncols())
                    .map(|k| allpass(vt[(0, k)].norm(), vt[(0, k)].arg(), w))
                    .collect::<Option<_>>()?;
                let fan_out = StateSpace::gain(DMatrix::from_element(col.len(), 1, s1)).ok()?;
                let sum = StateSpace::gain(DMatrix::from_element(1, row.len(), 1.0)).ok()?;
                let ucol = (&append(&col.iter().collect::<Vec<_>>()).ok()? * &fan_out).ok()?;
                let vrow = (&sum * &append(&row.iter().collect::<Vec<_>>()).ok()?).ok()?;
                (&ucol * &vrow).ok()?
            }
        };
        blocks.push(sys);
    }
    append(&blocks.iter().collect::<Vec<_>>()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn allpass_has_the_phase_and_the_magnitude() {
        for theta in [-3.0, -1.2, -0.1, 0.0, 0.4, 2.5, 3.1, std::f64::consts::PI] {
            let f = allpass(0.7, theta, 2.0).unwrap();
            let at = f.evalfr(Complex64::new(0.0, 2.0)).unwrap()[(0, 0)];
            assert!(
                (at - Complex64::from_polar(0.7, theta)).norm() < 1e-12,
                "{theta}: {at}"
            );
            for w in [0.0, 0.3, 10.0, 1e4] {
                let v = f.evalfr(Complex64::new(0.0, w)).unwrap()[(0, 0)];
                assert!((v.norm() - 0.7).abs() < 1e-12);
            }
            assert!(f.is_stable().unwrap());
        }
    }

    #[test]
    fn unstable_nominal_loop_is_refused() {
        let m =
            StateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        let s = BlockStructure::from_blk(&[[1, 1]]).unwrap();
        let e = robstab(&m, &s, &[0.1, 1.0]).unwrap_err().to_string();
        assert!(e.contains("stable"), "{e}");
    }

    #[test]
    fn worst_perturbation_destabilizes_the_loop() {
        // Two complex scalars and a 2×1 full block around a stable 4-state M.
        let a = dmatrix![-1.0, 2.0, 0.0, 0.0; -2.0, -1.0, 0.0, 0.0; 0.0, 0.0, -0.5, 1.0; 0.0, 0.0, -1.0, -0.5];
        let b = dmatrix![1.0, 0.0, 0.5; 0.0, 1.0, 0.0; 0.3, 0.0, 1.0; 0.0, 0.4, 0.2];
        let c = dmatrix![1.0, 0.0, 0.2, 0.0; 0.0, 1.0, 0.0, 0.3; 0.5, 0.0, 1.0, 0.0; 0.0, 0.2, 0.0, 1.0];
        let d = DMatrix::zeros(4, 3);
        let m = StateSpace::new(a, b, c, d).unwrap();
        // Δ: δ₁ (1×1), δ₂ (1×1), Δ₃ 1×2: Δ is 3×4, M is 4×3.
        let s = BlockStructure::from_blk(&[[1, 1], [1, 1], [1, 2]]).unwrap();
        let w: Vec<f64> = (0..60)
            .map(|k| 10f64.powf(-2.0 + 4.0 * k as f64 / 59.0))
            .collect();
        let r = robstab(&m, &s, &w).unwrap();
        assert!(r.margin_lower <= r.margin_upper * (1.0 + 1e-9));
        let worst = r.worst.as_ref().unwrap();
        assert!(worst.det_check < 1e-10);
        let dyn_d = worst.dynamic.as_ref().unwrap();
        assert!(
            worst.realization_error < 1e-10,
            "{}",
            worst.realization_error
        );
        assert!(dyn_d.is_stable().unwrap());
        // ‖Δ(s)‖∞ = σ̄(Δ) = margin_upper, and the loop closed with Δ(s) has a pole at jω₀.
        let hn = robctl_lti::hinfnorm(dyn_d).unwrap();
        assert!((hn.value - r.margin_upper).abs() < 1e-8 * r.margin_upper);
        let mw = m.evalfr(Complex64::new(0.0, worst.freq)).unwrap();
        let dw = dyn_d.evalfr(Complex64::new(0.0, worst.freq)).unwrap();
        let imd = DMatrix::<Complex64>::identity(4, 4) - mw * dw;
        assert!(imd.singular_values().min() < 1e-9);
    }
}
