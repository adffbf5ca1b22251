//! μ bounds over frequency: [`mussv`](crate::mussv()) at every point of an [`Frd`] (or of a [`StateSpace`]'s
//! frequency response), in parallel over frequencies with rayon.
//!
//! Reference: as [`crate::mussv()`]. The grid is cut into contiguous chunks evaluated in
//! parallel; inside a chunk each frequency is warm-started from the previous one
//! ([`MussvOptions::warm_start`]: its scaling seeds the power iteration), which is what makes
//! a dense grid cheap. For a [`StateSpace`], the grid peak of the upper bound is refined by a
//! golden-section search on log ω between its grid neighbours (the bound is continuous in ω;
//! the search finds the local maximum inside that bracket, not a global one).

use num_complex::Complex64;
use rayon::prelude::*;
use robctl_lti::{Frd, StateSpace};

use crate::Result;
use crate::mussv::{MuBounds, MussvOptions, mussv_with};
use crate::structure::BlockStructure;

/// Frequencies per parallel chunk: long enough for warm starts to pay, short enough to spread
/// over the threads.
const CHUNK: usize = 32;
/// Golden-section steps of the peak refinement: the bracket shrinks by 0.618 per step, so 30
/// steps take a one-decade bracket to ~1e-6 relative in ω.
const REFINE_STEPS: usize = 30;

/// A peak located between grid points.
#[derive(Debug, Clone)]
pub struct MuPeak {
    /// Frequency (rad/s) of the refined peak.
    pub freq: f64,
    /// The bounds at `freq`.
    pub bounds: MuBounds,
}

/// μ bounds at each frequency of a grid and the grid peak of the upper bound.
#[derive(Debug, Clone)]
pub struct MuSweep {
    /// Frequencies (rad/s), as in the input.
    pub freqs: Vec<f64>,
    /// The bounds (with their certificates) at each frequency.
    pub bounds: Vec<MuBounds>,
    /// Index of the largest upper bound on the grid.
    pub peak_index: usize,
    /// The peak refined between the grid neighbours of `peak_index` ([`mu_sweep`] only; `None`
    /// for an [`Frd`], which has no values between its points, or when the peak sits at a
    /// grid end). Its upper bound is ≥ the grid peak's.
    pub refined: Option<MuPeak>,
}

impl MuSweep {
    /// The largest upper bound on the grid.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_mu::{mu_sweep_frd, BlockStructure};
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// // 1/(s + 1): one full 1×1 block, so μ = |G| and the peak is at the lowest frequency.
    /// let sw = mu_sweep_frd(&g.freqresp(&[0.1, 1.0, 10.0])?, &BlockStructure::from_blk(&[[1, 1]])?)?;
    /// assert!((sw.peak_upper() - 1.0 / (1.01f64).sqrt()).abs() < 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn peak_upper(&self) -> f64 {
        self.bounds[self.peak_index].upper
    }

    /// The largest lower bound on the grid.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_mu::{mu_sweep_frd, BlockStructure};
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// // 1/(s + 1): one full 1×1 block, so μ = |G| and the peak is at the lowest frequency.
    /// let sw = mu_sweep_frd(&g.freqresp(&[0.1, 1.0, 10.0])?, &BlockStructure::from_blk(&[[1, 1]])?)?;
    /// assert!((sw.peak_lower() - sw.peak_upper()).abs() < 1e-9);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn peak_lower(&self) -> f64 {
        self.bounds.iter().map(|b| b.lower).fold(0.0, f64::max)
    }

    /// The frequency (rad/s) of [`MuSweep::peak_upper`].
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_mu::{mu_sweep_frd, BlockStructure};
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// // 1/(s + 1): one full 1×1 block, so μ = |G| and the peak is at the lowest frequency.
    /// let sw = mu_sweep_frd(&g.freqresp(&[0.1, 1.0, 10.0])?, &BlockStructure::from_blk(&[[1, 1]])?)?;
    /// assert_eq!(sw.peak_freq(), 0.1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn peak_freq(&self) -> f64 {
        self.freqs[self.peak_index]
    }

    /// The best known peak of the upper bound: (frequency, upper) of [`MuSweep::refined`] if
    /// present, else of the grid peak.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_mu::{mu_sweep, BlockStructure};
    /// // A lightly damped resonance at 1 rad/s, missed by a coarse grid.
    /// let g = robctl_lti::StateSpace::new(dmatrix![0.0, 1.0; -1.0, -0.02], dmatrix![0.0; 1.0],
    ///                                     dmatrix![1.0, 0.0], dmatrix![0.0])?;
    /// let sw = mu_sweep(&g, &[0.5, 0.9, 1.3, 2.0], &BlockStructure::from_blk(&[[1, 1]])?)?;
    /// let (w, mu) = sw.peak();
    /// // |G(jω)| peaks at ω = sqrt(1 − 2ζ²) with ζ = 0.01, value 1/(2ζ sqrt(1 − ζ²)).
    /// assert!((w - (1.0f64 - 2e-4).sqrt()).abs() < 1e-5);
    /// assert!((mu - 1.0 / (0.02 * (1.0f64 - 1e-4).sqrt())).abs() < 1e-6 * mu);
    /// assert!(mu > sw.peak_upper());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn peak(&self) -> (f64, f64) {
        match &self.refined {
            Some(p) => (p.freq, p.bounds.upper),
            None => (self.peak_freq(), self.peak_upper()),
        }
    }
}

/// μ bounds of a frequency response at every frequency (parallel over frequencies).
///
/// # Errors
/// As [`mussv`](crate::mussv()) at the first failing frequency (the response must fit `structure`, finite);
/// [`crate::Error::Argument`] for an empty response.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{mu_sweep_frd, BlockStructure};
/// let g = StateSpace::new(dmatrix![-1.0, 0.0; 0.0, -2.0], dmatrix![1.0, 0.0; 0.0, 1.0],
///                         dmatrix![1.0, 1.0; 0.0, 1.0], dmatrix![0.0, 0.0; 0.0, 0.0])?;
/// let f = g.freqresp(&[0.1, 1.0, 10.0])?;
/// // One full 2×2 block: μ = σ̄ at each frequency.
/// let sw = mu_sweep_frd(&f, &BlockStructure::from_blk(&[[2, 2]])?)?;
/// let s = f.sigma();
/// for k in 0..3 {
///     assert!((sw.bounds[k].upper - s[(k, 0)]).abs() < 1e-12 * s[(k, 0)]);
/// }
/// assert_eq!(sw.peak_index, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn mu_sweep_frd(frd: &Frd, structure: &BlockStructure) -> Result<MuSweep> {
    if frd.is_empty() {
        return Err(crate::Error::Argument {
            what: "frd".into(),
            why: "no frequencies".into(),
        });
    }
    let chunks = frd
        .responses()
        .par_chunks(CHUNK)
        .map(|ms| {
            let mut out: Vec<MuBounds> = Vec::with_capacity(ms.len());
            for m in ms {
                let opts = MussvOptions {
                    warm_start: out.last(),
                    ..Default::default()
                };
                out.push(mussv_with(m, structure, &opts)?);
            }
            Ok(out)
        })
        .collect::<Result<Vec<_>>>()?;
    let bounds: Vec<MuBounds> = chunks.into_iter().flatten().collect();
    let peak_index = (0..bounds.len())
        .max_by(|&a, &b| bounds[a].upper.total_cmp(&bounds[b].upper))
        .unwrap_or(0);
    Ok(MuSweep {
        freqs: frd.freqs().to_vec(),
        bounds,
        peak_index,
        refined: None,
    })
}

/// μ bounds of `sys(jω)` on the grid `w` (rad/s); see [`mu_sweep_frd`].
///
/// # Errors
/// [`crate::Error::Lti`] if the frequency response fails (bad grid, a pole on the axis);
/// otherwise as [`mu_sweep_frd`].
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// use robctl_mu::{mu_sweep, BlockStructure};
/// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![2.0], dmatrix![0.0])?;
/// let sw = mu_sweep(&g, &[0.0, 1.0], &BlockStructure::from_blk(&[[1, 0]])?)?;
/// // |2/(jω+1)|: 2 at DC.
/// assert!((sw.peak_upper() - 2.0).abs() < 1e-12 && sw.peak_freq() == 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn mu_sweep(sys: &StateSpace, w: &[f64], structure: &BlockStructure) -> Result<MuSweep> {
    let frd = sys.freqresp(w)?;
    let mut sw = mu_sweep_frd(&frd, structure)?;
    sw.refined = refine_peak(sys, &sw, structure)?;
    Ok(sw)
}

/// Golden-section search for the largest upper bound between the grid neighbours of the
/// peak (on log ω when both are positive, else on ω). None when the peak is at a grid end.
fn refine_peak(sys: &StateSpace, sw: &MuSweep, s: &BlockStructure) -> Result<Option<MuPeak>> {
    let k = sw.peak_index;
    if k == 0 || k + 1 >= sw.freqs.len() {
        return Ok(None);
    }
    let (lo, hi) = (sw.freqs[k - 1], sw.freqs[k + 1]);
    let log = lo > 0.0 && hi > lo;
    let (to, from): (fn(f64) -> f64, fn(f64) -> f64) = if log {
        (f64::ln, f64::exp)
    } else {
        (|x| x, |x| x)
    };
    let warm = &sw.bounds[k];
    let eval = |x: f64| -> Result<(f64, MuBounds)> {
        let w = from(x);
        let s_of = match sys.time() {
            robctl_lti::TimeBase::Discrete { dt } => Complex64::from_polar(1.0, w * dt),
            _ => Complex64::new(0.0, w),
        };
        let m = sys.evalfr(s_of)?;
        let opts = MussvOptions {
            warm_start: Some(warm),
            ..Default::default()
        };
        Ok((w, mussv_with(&m, s, &opts)?))
    };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (to(lo), to(hi));
    let mut best = MuPeak {
        freq: sw.freqs[k],
        bounds: sw.bounds[k].clone(),
    };
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (eval(x1)?, eval(x2)?);
    for _ in 0..REFINE_STEPS {
        for (w, bd) in [&f1, &f2] {
            if bd.upper > best.bounds.upper {
                best = MuPeak {
                    freq: *w,
                    bounds: bd.clone(),
                };
            }
        }
        if f1.1.upper >= f2.1.upper {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = eval(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = eval(x2)?;
        }
    }
    for (w, bd) in [f1, f2] {
        if bd.upper > best.bounds.upper {
            best = MuPeak {
                freq: w,
                bounds: bd,
            };
        }
    }
    Ok(Some(best))
}
