//! Frequency response of a state-space model over a frequency grid, Bode and singular-value
//! data, default grids and the DC gain.
//!
//! Algorithm of SLICOT TB05AD \[1\] (INITA = 'G', then 'H' for every further frequency):
//! 1. reduce `A` once by an orthogonal similarity and transform `B̃ = Qᵀ B`, `C̃ = C Q`;
//! 2. for each frequency, solve `(sI − Ã) X = B̃` in O(n²) instead of O(n³);
//! 3. `G(s) = C̃ X + D`, with `s = jω` (continuous) or `s = e^{jω·dt}` (discrete).
//!
//! Two kernels implement step 2 (`freqresp/schur.rs`, `freqresp/hessenberg.rs`):
//! - the default reduces `A` to real Schur form `T` (quasi-triangular); then step 2 is a
//!   block back substitution whose off-diagonal data are real, about a third of the flops of
//!   TB05AD's per-frequency work \[2\];
//! - when the Schur iteration does not converge or its result fails the a-posteriori checks,
//!   TB05AD's own recipe is used: upper Hessenberg form `H` (LAPACK DGEHRD) and, per
//!   frequency, Gaussian elimination with partial pivoting between adjacent rows
//!   (SLICOT MB02SZ/MB02RZ).
//!
//! Orthogonal similarity followed by a pivoted elimination or a triangular solve is backward
//! stable, so the computed `G(s)` is the exact response of a model whose `A` is perturbed by
//! O(n·ε·‖A‖) — the guarantee of a dense LU solve per frequency, at a fraction of the cost.
//!
//! \[1\] SLICOT Library routine TB05AD, "Frequency response matrix of a state-space
//!     representation", NICONET; A. J. Laub, "Efficient multivariable frequency response
//!     computations", IEEE TAC 26(2) (1981) 407–408 (the Hessenberg method).
//! \[2\] The Schur variant is this crate's choice (the reduction costs more once, about 10n³
//!     against 10n³/3 — less than a full Schur decomposition, because the QR's rotations go
//!     to the rows of `C` and `Bᵀ` instead of into an `n×n` `Q` — but each frequency then
//!     costs `m·n²` real multiply-adds against about `(1 + m)·2n²` for the complex Hessenberg
//!     LU); the backward-stability argument is that of Higham, *Accuracy and Stability of
//!     Numerical Algorithms*, 2nd ed., Thm. 8.5.

mod hessenberg;
mod schur;

use crate::error::{Error, Result, fmt_complex};
use crate::frd::{Bode, Frd, check_grid};
use crate::statespace::StateSpace;
use crate::time::TimeBase;
use hessenberg::{HessSystem, Work};
use nalgebra::DMatrix;
use num_complex::Complex64;
use schur::{SchurSystem, SchurWork};

/// The evaluation point of frequency `w` rad/s: `jw`, or `e^{jw·dt}` in discrete time.
pub(crate) fn point(time: TimeBase, w: f64) -> Complex64 {
    match time {
        TimeBase::Continuous => Complex64::new(0.0, w),
        TimeBase::Discrete { dt } => Complex64::from_polar(1.0, w * dt),
    }
}

/// The per-frequency solver: the real Schur kernel when the Schur form is available and
/// passes its checks, otherwise the Hessenberg LU of TB05AD.
enum Kernel {
    Schur(SchurSystem, SchurWork),
    Hessenberg(HessSystem, Work),
}

impl Kernel {
    fn new(g: &StateSpace) -> Kernel {
        let (a, b, c, d) = g.matrices();
        match SchurSystem::new(a, b, c, d) {
            Some(s) => {
                let w = s.work();
                Kernel::Schur(s, w)
            }
            None => {
                let h = HessSystem::new(a, b, c, d);
                let w = h.work();
                Kernel::Hessenberg(h, w)
            }
        }
    }

    fn eval(&mut self, s: Complex64, out: &mut DMatrix<Complex64>) -> std::result::Result<(), f64> {
        match self {
            Kernel::Schur(k, w) => k.eval(s, w, out),
            Kernel::Hessenberg(k, w) => k.eval(s, w, out),
        }
    }
}

impl StateSpace {
    /// Frequency response `G(jω_k) = C (jω_k I − A)⁻¹ B + D` (discrete: at `z = e^{jω_k·dt}`)
    /// on the grid `w` (rad/s), as SLICOT TB05AD organizes it: one orthogonal reduction of
    /// `A` (real Schur form, or TB05AD's Hessenberg form as the fallback), then an O(n²)
    /// solve per frequency (see the module documentation).
    ///
    /// # Errors
    /// [`Error::Empty`] / [`Error::Argument`] for an empty grid or one that is not finite,
    /// ≥ 0 and strictly increasing; [`Error::Singular`] when a frequency hits a pole
    /// (`sI − A` singular to working precision), naming that frequency.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// use robctl_lti::{Complex64, StateSpace};
    /// let g = StateSpace::new(dmatrix![0.0, 1.0; -4.0, -0.4], dmatrix![0.0; 1.0],
    ///                         dmatrix![1.0, 0.0], dmatrix![0.0])?;
    /// let f = g.freqresp(&[0.5, 2.0, 8.0])?;
    /// // Agrees with a dense solve at each point.
    /// for (k, &w) in f.freqs().iter().enumerate() {
    ///     let dense = g.evalfr(Complex64::new(0.0, w))?;
    ///     assert!((f.responses()[k][(0, 0)] - dense[(0, 0)]).norm() < 1e-13);
    /// }
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    #[doc(alias = "frequency_response")]
    #[doc(alias = "tb05ad")]
    pub fn freqresp(&self, w: &[f64]) -> Result<Frd> {
        check_grid(w)?;
        let mut kernel = Kernel::new(self);
        let mut resp = Vec::with_capacity(w.len());
        for &wk in w {
            let s = point(self.time(), wk);
            let mut g = DMatrix::zeros(self.ny(), self.nu());
            kernel
                .eval(s, &mut g)
                .map_err(|rcond| singular_at(self.time(), wk, s, rcond))?;
            resp.push(g);
        }
        Ok(Frd::from_parts(w.to_vec(), resp, self.time()))
    }

    /// Bode data on the grid `w`: magnitude in dB and unwrapped phase in degrees per entry
    /// (see [`Frd::bode`]).
    ///
    /// # Errors
    /// As [`StateSpace::freqresp`].
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// // 1/(s + 1) at its corner frequency: −3.01 dB, −45°.
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// let b = g.bode(&[1.0])?;
    /// assert!((b.mag_db[0][(0, 0)] + 10.0 * 2f64.log10()).abs() < 1e-12);
    /// assert!((b.phase_deg[0][(0, 0)] + 45.0).abs() < 1e-12);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn bode(&self, w: &[f64]) -> Result<Bode> {
        Ok(self.freqresp(w)?.bode())
    }

    /// Singular values of `G(jω)` on the grid `w`: row `k` holds them in descending order
    /// (see [`Frd::sigma`]).
    ///
    /// # Errors
    /// As [`StateSpace::freqresp`].
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::gain(dmatrix![1.0, 0.0; 0.0, 2.0])?;
    /// let s = g.sigma(&[1.0])?;
    /// assert!((s[(0, 0)] - 2.0).abs() < 1e-14);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn sigma(&self, w: &[f64]) -> Result<DMatrix<f64>> {
        Ok(self.freqresp(w)?.sigma())
    }

    /// A logarithmic grid of `n` frequencies (rad/s) covering the model's dynamics, as
    /// python-control's default: from one decade below the slowest to one decade above the
    /// fastest pole or finite zero magnitude (rounded out to whole decades); for a discrete
    /// model a pole or zero `z` counts as `|ln z|/dt` and the grid ends at the Nyquist
    /// frequency `π/dt`. Poles and zeros at the origin (or at `z = 1`, `z = 0`) carry no time
    /// scale and are skipped; without any feature the grid spans `[0.1, 10]` rad/s.
    ///
    /// # Errors
    /// [`Error::Argument`] when `n < 2`; [`Error::NoConvergence`] from the eigenvalues.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-2.0, 0.0; 0.0, -300.0], dmatrix![1.0; 1.0],
    ///                                     dmatrix![1.0, 1.0], dmatrix![0.0])?;
    /// let w = g.freq_grid(100)?;
    /// assert!(w[0] <= 0.2 && *w.last().unwrap() >= 3000.0);
    /// assert!(w.windows(2).all(|p| p[0] < p[1]));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    #[doc(alias = "default_frequency_range")]
    pub fn freq_grid(&self, n: usize) -> Result<Vec<f64>> {
        if n < 2 {
            return Err(Error::Argument {
                what: "freq_grid: n".into(),
                why: format!("at least 2 frequencies are needed, got {n}"),
            });
        }
        let dt = self.time().dt();
        let mut feats: Vec<f64> = Vec::new();
        // Zeros are features too; when their computation fails the poles alone decide.
        let zs = crate::zeros::zeros(self)
            .map(|z| z.finite)
            .unwrap_or_default();
        for p in self.poles()?.into_iter().chain(zs) {
            let f = match dt {
                None => p.norm(),
                Some(dt) => {
                    if p.norm() < 1e-300 {
                        continue;
                    }
                    p.ln().norm() / dt
                }
            };
            if f.is_finite() && f > 1e-10 * (1.0 + self.a().amax()) {
                feats.push(f);
            }
        }
        let (mut lo, mut hi) = if feats.is_empty() {
            (-1.0, 1.0)
        } else {
            let mn = feats.iter().copied().fold(f64::INFINITY, f64::min);
            let mx = feats.iter().copied().fold(0.0, f64::max);
            (mn.log10().floor() - 1.0, mx.log10().ceil() + 1.0)
        };
        if let Some(dt) = dt {
            hi = (std::f64::consts::PI / dt).log10();
            if lo >= hi {
                lo = hi - 2.0;
            }
        }
        let mut w: Vec<f64> = (0..n)
            .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / (n - 1) as f64))
            .collect();
        if let Some(dt) = dt {
            // Land exactly on Nyquist (powf may overshoot by an ulp).
            w[n - 1] = std::f64::consts::PI / dt;
        }
        Ok(w)
    }

    /// The steady-state gain: `G(0) = D − C A⁻¹ B` (continuous) or
    /// `G(1) = D + C (I − A)⁻¹ B` (discrete).
    ///
    /// # Errors
    /// [`Error::Singular`] when the model has a pole at `s = 0` (`z = 1`): the DC gain is
    /// then infinite.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-4.0], dmatrix![2.0], dmatrix![1.0], dmatrix![1.0])?;
    /// assert!((g.dcgain()?[(0, 0)] - 1.5).abs() < 1e-15);
    /// let integrator = robctl_lti::StateSpace::new(dmatrix![0.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// assert!(integrator.dcgain().is_err());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn dcgain(&self) -> Result<DMatrix<f64>> {
        let hs = HessSystem::new(self.a(), self.b(), self.c(), self.d());
        let mut work = hs.work();
        let s = point(self.time(), 0.0);
        let mut g = DMatrix::zeros(hs.p, hs.m);
        hs.eval(s, &mut work, &mut g)
            .map_err(|rcond| singular_at(self.time(), 0.0, s, rcond))?;
        Ok(g.map(|z| z.re))
    }
}

fn singular_at(time: TimeBase, w: f64, s: Complex64, rcond: f64) -> Error {
    let var = if time.is_discrete() { "z" } else { "s" };
    Error::Singular {
        what: format!(
            "{var}I − A at w = {w} rad/s ({var} = {}): the model has a pole there",
            fmt_complex(s)
        ),
        rcond: Some(rcond),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn hessenberg_form_is_an_orthogonal_similarity() {
        let a = DMatrix::from_fn(7, 7, |i, j| ((i * 7 + j) as f64 * 0.37).sin());
        let b = DMatrix::from_fn(7, 2, |i, j| (i + j) as f64);
        let c = DMatrix::from_fn(3, 7, |i, j| (i as f64 - j as f64) * 0.1);
        let d = DMatrix::zeros(3, 2);
        let hs = HessSystem::new(&a, &b, &c, &d);
        let h = hs.h_matrix();
        for j in 0..7 {
            for i in (j + 2)..7 {
                assert_eq!(h[(i, j)], 0.0);
            }
        }
        // Same spectrum, same transfer function at a point.
        let g = StateSpace::new(a.clone(), b, c, d).unwrap();
        let s = Complex64::new(0.3, 1.7);
        let mut out = DMatrix::zeros(3, 2);
        hs.eval(s, &mut hs.work(), &mut out).unwrap();
        let dense = g.evalfr(s).unwrap();
        assert!((out - &dense).norm() <= 1e-13 * dense.norm());
    }

    #[test]
    fn schur_and_hessenberg_kernels_agree() {
        let n = 9;
        let a = DMatrix::from_fn(n, n, |i, j| {
            (1.3 * (i * i) as f64 + 0.7 * j as f64).sin() - if i == j { 1.5 } else { 0.0 }
        });
        let b = DMatrix::from_fn(n, 2, |i, j| ((i + 3 * j) as f64).cos());
        let c = DMatrix::from_fn(3, n, |i, j| ((2 * i + j) as f64).sin());
        let d = DMatrix::from_fn(3, 2, |i, j| (i + j) as f64 * 0.1);
        let sk = SchurSystem::new(&a, &b, &c, &d).expect("Schur form converges here");
        let hk = HessSystem::new(&a, &b, &c, &d);
        let g = StateSpace::new(a, b, c, d).unwrap();
        for w in [0.0, 0.3, 1.0, 4.0, 50.0] {
            let s = Complex64::new(0.0, w);
            let (mut o1, mut o2) = (DMatrix::zeros(3, 2), DMatrix::zeros(3, 2));
            sk.eval(s, &mut sk.work(), &mut o1).unwrap();
            hk.eval(s, &mut hk.work(), &mut o2).unwrap();
            let dense = g.evalfr(s).unwrap();
            assert!(
                (&o1 - &dense).norm() <= 1e-12 * dense.norm(),
                "Schur at w = {w}"
            );
            assert!(
                (&o2 - &dense).norm() <= 1e-12 * dense.norm(),
                "Hessenberg at w = {w}"
            );
        }
    }

    /// On the multishift path (n ≥ 128) too, the Schur kernel's probe check accepts the
    /// form and its response matches the Hessenberg kernel's (both backward stable; the
    /// bound is n·ε times the response's conditioning, generous here at 1e-10).
    #[test]
    fn kernels_agree_on_the_multishift_path() {
        let n = 140;
        let a = DMatrix::from_fn(n, n, |i, j| {
            0.3 * (1.3 * (i * j) as f64 + 0.7 * j as f64).sin() - if i == j { 2.0 } else { 0.0 }
        });
        let b = DMatrix::from_fn(n, 2, |i, j| ((i + 3 * j) as f64).cos());
        let c = DMatrix::from_fn(2, n, |i, j| ((2 * i + j) as f64).sin());
        let d = DMatrix::zeros(2, 2);
        let sk = SchurSystem::new(&a, &b, &c, &d).expect("Schur form passes its checks");
        let hk = HessSystem::new(&a, &b, &c, &d);
        for w in [0.0, 0.5, 2.0, 30.0] {
            let s = Complex64::new(0.0, w);
            let (mut o1, mut o2) = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 2));
            sk.eval(s, &mut sk.work(), &mut o1).unwrap();
            hk.eval(s, &mut hk.work(), &mut o2).unwrap();
            assert!((&o1 - &o2).norm() <= 1e-10 * o2.norm(), "w = {w}");
        }
    }

    #[test]
    fn pole_on_the_axis_is_singular_with_the_frequency() {
        // Undamped oscillator, poles ±2j.
        let g = StateSpace::new(
            dmatrix![0.0, 1.0; -4.0, 0.0],
            dmatrix![0.0; 1.0],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap();
        let e = g.freqresp(&[1.0, 2.0, 3.0]).unwrap_err();
        assert!(matches!(e, Error::Singular { .. }), "{e}");
        assert!(e.to_string().contains("w = 2 rad/s"), "{e}");
        // Discrete integrator: pole at z = 1, hit at w = 0.
        let d = StateSpace::new_discrete(
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            0.1,
        )
        .unwrap();
        assert!(matches!(d.freqresp(&[0.0]), Err(Error::Singular { .. })));
        assert!(matches!(d.dcgain(), Err(Error::Singular { .. })));
    }

    #[test]
    fn bad_grids_are_rejected() {
        let g = StateSpace::gain(dmatrix![1.0]).unwrap();
        assert!(matches!(
            g.freqresp(&[f64::NAN]),
            Err(Error::Argument { .. })
        ));
        assert!(matches!(
            g.freqresp(&[-1.0, 1.0]),
            Err(Error::Argument { .. })
        ));
        assert!(matches!(
            g.freqresp(&[2.0, 1.0]),
            Err(Error::Argument { .. })
        ));
        assert!(matches!(g.freqresp(&[]), Err(Error::Empty { .. })));
        assert!(g.freq_grid(1).is_err());
    }

    #[test]
    fn discrete_grid_ends_at_nyquist() {
        let g = StateSpace::new_discrete(
            dmatrix![0.9],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            0.01,
        )
        .unwrap();
        let w = g.freq_grid(50).unwrap();
        assert_eq!(*w.last().unwrap(), std::f64::consts::PI / 0.01);
        // |ln 0.9|/0.01 ≈ 10.5 rad/s: the grid starts at or below 1 rad/s.
        assert!(w[0] <= 1.0);
    }

    #[test]
    fn discrete_dcgain() {
        let g = StateSpace::new_discrete(
            dmatrix![0.5],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            1.0,
        )
        .unwrap();
        assert!((g.dcgain().unwrap()[(0, 0)] - 2.0).abs() < 1e-15);
    }
}
