//! The comfort prediction that weighs D-K iterates of nearly equal μ: RMS body acceleration
//! and saturation of `i_v` predicted on the identified model under the design's road model.
//!
//! Reference: the stationary-response variance of a linear system driven by coloured noise,
//! `σ_y² = ∫₀^∞ |T(j2πf)|² S_u(f) df` with the one-sided input PSD `S_u` (e.g. Papoulis,
//! *Probability, Random Variables and Stochastic Processes*, §9.2), evaluated by the trapezoid
//! rule on a logarithmic grid; the saturation fraction of a zero-mean Gaussian,
//! `P(|x| ≥ a) = erfc(a / (σ√2))`.
//!
//! The road model is the design's own: the shape `|Wr(j2πf)|²` of the road weight
//! (TARGETS.md §3: a lag at 0.2 Hz, the leaky integrator of the rig's road, RIG.md §8),
//! scaled so that the road's RMS is `road_rms`. `Wr`'s level `k_r` normalizes an H∞ problem,
//! not a stochastic road, so the level comes from the road's RMS instead.

use std::f64::consts::PI;

use robctl_lti::StateSpace;

use crate::error::{Error, Result};

/// The band of the prediction \[Hz\]: from well below the road's 0.2 Hz corner to the rig's
/// Nyquist frequency.
const BAND_HZ: (f64, f64) = (1e-3, 500.0);
/// Points of the logarithmic integration grid (about 160 per decade: the lightly damped
/// wheel mode, ζ ≈ 0.01 at 12 Hz, spans about 3 points of its half-power band).
const GRID_POINTS: usize = 1100;

/// What a controller is predicted to do on the identified model under the design's road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComfortPrediction {
    /// Predicted RMS of a_b in closed loop [m/s²] (the sensor noise is not included).
    pub rms_ab: f64,
    /// Predicted RMS of a_b with `i_v = 0` [m/s²].
    pub rms_ab_open_loop: f64,
    /// `1 − rms_ab / rms_ab_open_loop` (the linear counterpart of TARGETS.md V9).
    pub rms_reduction: f64,
    /// Predicted standard deviation of `i_v` (before the saturation).
    pub sigma_iv: f64,
    /// Predicted fraction of the time with `|i_v| ≥ level`, for a Gaussian `i_v`.
    pub saturation: f64,
}

/// The road PSD's shape `|Wr|²` on `f` \[Hz\], scaled so its integral is `road_rms²`.
fn road_psd(wr: &StateSpace, f: &[f64], road_rms: f64) -> Result<Vec<f64>> {
    let w: Vec<f64> = f.iter().map(|x| 2.0 * PI * x).collect();
    let shape: Vec<f64> = wr
        .freqresp(&w)?
        .responses()
        .iter()
        .map(|m| m[(0, 0)].norm_sqr())
        .collect();
    let total = trapezoid(f, &shape);
    if !(total.is_finite() && total > 0.0) {
        return Err(Error::Argument {
            what: "road weight Wr".into(),
            why: format!("its squared magnitude integrates to {total} over {BAND_HZ:?} Hz"),
        });
    }
    let c = road_rms * road_rms / total;
    Ok(shape.into_iter().map(|s| c * s).collect())
}

fn trapezoid(f: &[f64], y: &[f64]) -> f64 {
    f.windows(2)
        .zip(y.windows(2))
        .map(|(f, y)| 0.5 * (f[1] - f[0]) * (y[0] + y[1]))
        .sum()
}

/// Predicts RMS a_b and the saturation of `i_v` for the loop `g` (inputs `[x_a, i_v]`,
/// outputs `[a_b, a_w]`) closed by `i_v = K [a_b, a_w]`, with the road `x_a` of PSD shape
/// `|Wr|²` and RMS `road_rms` \[m\], and saturation at `|i_v| ≥ level`.
///
/// # Errors
/// [`Error::Argument`] for a non-positive `road_rms` or `level`, an unstable closed loop (a
/// variance does not exist) or a `Wr` without energy; LTI errors for shapes that do not fit.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_quartercar::pipeline::{DesignWeights, predict_comfort};
/// // a_b = x_a·1 + i_v, a_w = 0; K = −0.5 on a_b halves a_b (a_b = x_a − 0.5 a_b ⇒ a_b = x_a/1.5).
/// let g = StateSpace::gain(dmatrix![1.0, 1.0; 0.0, 0.0])?;
/// let k = StateSpace::gain(dmatrix![-0.5, 0.0])?;
/// let wr = DesignWeights::default().wr()?;
/// let p = predict_comfort(&g, &k, &wr, 0.004, 0.999)?;
/// assert!((p.rms_ab_open_loop - 0.004).abs() < 1e-12);
/// assert!((p.rms_reduction - (1.0 - 1.0 / 1.5)).abs() < 1e-12);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn predict_comfort(
    g: &StateSpace,
    k: &StateSpace,
    wr: &StateSpace,
    road_rms: f64,
    level: f64,
) -> Result<ComfortPrediction> {
    if !(road_rms.is_finite() && road_rms > 0.0 && level.is_finite() && level > 0.0) {
        return Err(Error::Argument {
            what: "comfort prediction".into(),
            why: format!("road RMS {road_rms} and saturation level {level} must be positive"),
        });
    }
    let (lo, hi) = (BAND_HZ.0.log10(), BAND_HZ.1.log10());
    let f: Vec<f64> = (0..GRID_POINTS)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / (GRID_POINTS - 1) as f64))
        .collect();
    let w: Vec<f64> = f.iter().map(|x| 2.0 * PI * x).collect();
    let s = road_psd(wr, &f, road_rms)?;
    // x_a → (a_b, a_w) closed: P has outputs [(a_b, a_w); (a_b, a_w) to K] and inputs
    // [x_a; i_v from K]; a_b is the first output, i_v = K y at each frequency.
    let y_cl = g.select(&[0, 1, 0, 1], &[0, 1])?.lft(k)?;
    if !y_cl.is_stable()? {
        return Err(Error::Argument {
            what: "comfort prediction".into(),
            why: "the linear closed loop (identified G, K) is not stable".into(),
        });
    }
    let t_y = y_cl.freqresp(&w)?;
    let t_k = k.freqresp(&w)?;
    let t_ol = g.select(&[0], &[0])?.freqresp(&w)?;
    let mut ab = Vec::with_capacity(f.len());
    let mut ab_ol = Vec::with_capacity(f.len());
    let mut iv = Vec::with_capacity(f.len());
    for i in 0..f.len() {
        let y = &t_y.responses()[i];
        ab.push(y[(0, 0)].norm_sqr() * s[i]);
        ab_ol.push(t_ol.responses()[i][(0, 0)].norm_sqr() * s[i]);
        let kk = &t_k.responses()[i];
        iv.push((kk[(0, 0)] * y[(0, 0)] + kk[(0, 1)] * y[(1, 0)]).norm_sqr() * s[i]);
    }
    let rms_ab = trapezoid(&f, &ab).sqrt();
    let rms_ab_open_loop = trapezoid(&f, &ab_ol).sqrt();
    let sigma_iv = trapezoid(&f, &iv).sqrt();
    let saturation = if sigma_iv > 0.0 {
        libm::erfc(level / (sigma_iv * std::f64::consts::SQRT_2))
    } else {
        0.0
    };
    Ok(ComfortPrediction {
        rms_ab,
        rms_ab_open_loop,
        rms_reduction: 1.0 - rms_ab / rms_ab_open_loop,
        sigma_iv,
        saturation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    fn lag(f_hz: f64) -> StateSpace {
        let w = 2.0 * PI * f_hz;
        StateSpace::new(dmatrix![-w], dmatrix![w], dmatrix![1.0], dmatrix![0.0]).unwrap()
    }

    #[test]
    fn open_loop_rms_is_the_road_rms_through_a_unit_gain() {
        let g = StateSpace::gain(dmatrix![1.0, 0.0; 0.0, 0.0]).unwrap();
        let k = StateSpace::gain(dmatrix![0.0, 0.0]).unwrap();
        let p = predict_comfort(&g, &k, &lag(0.2), 0.004, 1.0).unwrap();
        assert!((p.rms_ab_open_loop - 0.004).abs() < 1e-15);
        assert_eq!(p.rms_reduction, 0.0);
        assert_eq!((p.sigma_iv, p.saturation), (0.0, 0.0));
    }

    #[test]
    fn a_low_pass_passes_the_share_of_the_road_below_its_corner() {
        // Road: lag at a = 0.2 Hz; a_b = x_a through a lag at b = 2 Hz. For white noise
        // through both lags the variance is ∝ ab/(a + b) (∫₀^∞ dx/((x² + a²)(x² + b²)) =
        // π/(2ab(a + b))), against ∝ a through the first alone: the ratio is b/(a + b) = 10/11.
        let b = 2.0 * PI * 2.0;
        let g = StateSpace::new(
            dmatrix![-b],
            dmatrix![b, 0.0],
            dmatrix![1.0; 0.0],
            dmatrix![0.0, 0.0; 0.0, 0.0],
        )
        .unwrap();
        let k = StateSpace::gain(dmatrix![0.0, 0.0]).unwrap();
        let p = predict_comfort(&g, &k, &lag(0.2), 1.0, 1.0).unwrap();
        let exact = (10.0f64 / 11.0).sqrt();
        // The band's ends (1e-3 and 500 Hz) and the trapezoid rule: each below 1e-3 relative.
        assert!((p.rms_ab_open_loop / exact - 1.0).abs() < 1e-3, "{p:?}");
    }

    #[test]
    fn the_saturation_fraction_is_the_gaussian_tail() {
        // g = [1, 0; 0, 0]: a_b = x_a whatever i_v, so i_v = 125·a_b has σ_iv = 125·0.004.
        let g = StateSpace::gain(dmatrix![1.0, 0.0; 0.0, 0.0]).unwrap();
        let k = StateSpace::gain(dmatrix![125.0, 0.0]).unwrap();
        let p = predict_comfort(&g, &k, &lag(0.2), 0.004, 1.0).unwrap();
        assert!((p.sigma_iv - 0.5).abs() < 1e-12);
        // P(|x| ≥ 2σ) = 4.550026e-2.
        assert!(
            (p.saturation - 0.045_500_263_896_358_4).abs() < 1e-9,
            "{p:?}"
        );
    }

    #[test]
    fn bad_arguments_and_unstable_loops_are_errors() {
        let g = StateSpace::gain(dmatrix![1.0, 1.0; 0.0, 0.0]).unwrap();
        let k = StateSpace::gain(dmatrix![0.0, 0.0]).unwrap();
        assert!(predict_comfort(&g, &k, &lag(0.2), 0.0, 1.0).is_err());
        assert!(predict_comfort(&g, &k, &lag(0.2), 0.004, f64::NAN).is_err());
        // a_b = x_a + x, ẋ = −x + 2 i_v; i_v = a_b gives ẋ = x + 2 x_a: unstable.
        let g2 = StateSpace::new(
            dmatrix![-1.0],
            dmatrix![0.0, 2.0],
            dmatrix![1.0; 0.0],
            dmatrix![1.0, 0.0; 0.0, 0.0],
        )
        .unwrap();
        let k2 = StateSpace::gain(dmatrix![1.0, 0.0]).unwrap();
        assert!(predict_comfort(&g2, &k2, &lag(0.2), 0.004, 1.0).is_err());
    }
}
