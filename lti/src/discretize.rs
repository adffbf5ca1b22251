//! Discretization of continuous-time models (`c2d`) and its inverse (`d2c`).
//!
//! - Zero-order hold, exact for piecewise-constant inputs: `[[A_d, B_d], [0, I]] =
//!   exp([[A, B], [0, 0]]·dt)` (C. F. Van Loan, "Computing integrals involving the matrix
//!   exponential", IEEE TAC 23(3) (1978) 395–404, Thm. 1); the exponential by scaling and
//!   squaring (Higham 2005, see `discretize/expm.rs`). The inverse takes the principal
//!   matrix logarithm of the same block matrix (inverse scaling and squaring).
//! - Tustin (bilinear) `s = (2/h)(z − 1)/(z + 1)`, with `h = dt`, or with frequency prewarping
//!   at `ω` `h = 2 tan(ω·dt/2)/ω` so that `G_d(e^{jω·dt}) = G(jω)` exactly at `ω`
//!   (Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., §6.3.2).
//!   Realization as in scipy's `cont2discrete(method="bilinear")` (generalized bilinear
//!   transform, α = ½): `A_d = (I − hA/2)⁻¹(I + hA/2)`, `B_d = (I − hA/2)⁻¹ h B`,
//!   `C_d = C (I − hA/2)⁻¹`, `D_d = D + ½ C B_d`. Its inverse is exact:
//!   `I − hA/2 = 2 (A_d + I)⁻¹`.

mod expm;
use crate::error::{Error, Result};
use crate::statespace::StateSpace;
use crate::time::TimeBase;
use nalgebra::DMatrix;

/// How a continuous model is turned into a discrete one (and back).
///
/// # Example
/// ```
/// use robctl_lti::Discretization;
/// let m = Discretization::Tustin { prewarp: Some(10.0) };
/// assert_ne!(m, Discretization::Zoh);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discretization {
    /// Zero-order hold on the inputs: exact for piecewise-constant inputs.
    Zoh,
    /// Bilinear (Tustin) transform, optionally prewarped to match the response exactly at
    /// `prewarp` rad/s (which must lie in `(0, π/dt)`).
    Tustin {
        /// Frequency in rad/s where continuous and discrete responses agree exactly.
        prewarp: Option<f64>,
    },
}

/// The bilinear step `h` (`s = (2/h)(z−1)/(z+1)`), prewarped when asked.
fn tustin_h(dt: f64, prewarp: Option<f64>) -> Result<f64> {
    match prewarp {
        None => Ok(dt),
        Some(w) => {
            let nyq = std::f64::consts::PI / dt;
            if !(w.is_finite() && w > 0.0 && w < nyq) {
                return Err(Error::Argument {
                    what: "Tustin prewarp frequency".into(),
                    why: format!("must lie in (0, π/dt) = (0, {nyq}) rad/s, got {w}"),
                });
            }
            Ok(2.0 * (w * dt / 2.0).tan() / w)
        }
    }
}

impl StateSpace {
    /// The discrete-time equivalent with sample time `dt` (see the module documentation for
    /// the formulas and references).
    ///
    /// # Errors
    /// [`Error::Argument`] when the model is already discrete, `dt` is not finite and
    /// positive, or the prewarp frequency is outside `(0, π/dt)`; [`Error::Singular`] for
    /// Tustin when `I − (h/2)A` is singular (a pole at `s = 2/h`).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// use robctl_lti::{Discretization, StateSpace};
    /// // ZOH of 1/(s + 1): A_d = e^{−dt}, B_d = 1 − e^{−dt}.
    /// let g = StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// let gd = g.c2d(0.1, Discretization::Zoh)?;
    /// assert!((gd.a()[(0, 0)] - (-0.1f64).exp()).abs() < 1e-15);
    /// assert!((gd.b()[(0, 0)] - (1.0 - (-0.1f64).exp())).abs() < 1e-15);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    #[doc(alias = "cont2discrete")]
    #[doc(alias = "sample_system")]
    pub fn c2d(&self, dt: f64, method: Discretization) -> Result<StateSpace> {
        if self.time().is_discrete() {
            return Err(Error::Argument {
                what: "c2d".into(),
                why: format!("the model is already discrete ({})", self.time()),
            });
        }
        let time = TimeBase::discrete(dt)?;
        let (a, b, c, d) = self.matrices();
        let (n, m) = (self.nx(), self.nu());
        let out = match method {
            Discretization::Zoh => {
                // Van Loan (1978): exp of the (n+m)×(n+m) block matrix [[A, B], [0, 0]]·dt.
                let mut big = DMatrix::zeros(n + m, n + m);
                big.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
                big.view_mut((0, n), (n, m)).copy_from(&(b * dt));
                let e = expm::expm(&big)?;
                let ad = e.view((0, 0), (n, n)).into_owned();
                let bd = e.view((0, n), (n, m)).into_owned();
                (ad, bd, c.clone(), d.clone())
            }
            Discretization::Tustin { prewarp } => {
                let h = tustin_h(dt, prewarp)?;
                let eye = DMatrix::<f64>::identity(n, n);
                let ima = &eye - a * (h / 2.0);
                let what = "I − (h/2)·A (Tustin: pole at s = 2/h)";
                let ad = expm::lu_solve(&ima, &(&eye + a * (h / 2.0)), what)?;
                let bd = expm::lu_solve(&ima, &(b * h), what)?;
                let cd = expm::lu_solve(&ima.transpose(), &c.transpose(), what)?.transpose();
                let dd = d + (c * &bd) * 0.5;
                (ad, bd, cd, dd)
            }
        };
        self.with_matrices(out.0, out.1, out.2, out.3)?
            .relabel_time(time)
    }

    /// The continuous-time model whose discretization by `method` (at this model's sample
    /// time) is `self`: the inverse of [`StateSpace::c2d`].
    ///
    /// ZOH inverts through the principal matrix logarithm of `[[A_d, B_d], [0, I]]`; it
    /// exists only when `A_d` has no eigenvalue on the closed negative real axis (a pole at
    /// `z ≤ 0` has no continuous ZOH equivalent). Tustin inverts exactly.
    ///
    /// # Errors
    /// [`Error::Argument`] when the model is continuous or has a pole on `z ≤ 0` (ZOH);
    /// [`Error::Singular`] for Tustin when `A_d + I` is singular (a pole at `z = −1`);
    /// [`Error::NoConvergence`] if the square-root iteration of the logarithm fails.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// use robctl_lti::{Discretization, StateSpace};
    /// let g = StateSpace::new(dmatrix![-1.0, 2.0; 0.0, -3.0], dmatrix![0.0; 1.0],
    ///                         dmatrix![1.0, 0.0], dmatrix![0.5])?;
    /// let back = g.c2d(0.05, Discretization::Zoh)?.d2c(Discretization::Zoh)?;
    /// assert!((back.a() - g.a()).amax() < 1e-11 && (back.b() - g.b()).amax() < 1e-11);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    #[doc(alias = "discrete2cont")]
    pub fn d2c(&self, method: Discretization) -> Result<StateSpace> {
        let Some(dt) = self.time().dt() else {
            return Err(Error::Argument {
                what: "d2c".into(),
                why: "the model is already continuous".into(),
            });
        };
        let (ad, bd, cd, dd) = self.matrices();
        let (n, m) = (self.nx(), self.nu());
        let out = match method {
            Discretization::Zoh => {
                for p in self.poles()? {
                    if p.re <= 0.0 && p.im.abs() <= 1e-12 * (1.0 + p.re.abs()) {
                        return Err(Error::Argument {
                            what: "d2c (ZOH)".into(),
                            why: format!(
                                "pole z = {} lies on the closed negative real axis: no \
                                 real continuous-time ZOH equivalent exists",
                                crate::error::fmt_complex(p)
                            ),
                        });
                    }
                }
                let mut big = DMatrix::identity(n + m, n + m);
                big.view_mut((0, 0), (n, n)).copy_from(ad);
                big.view_mut((0, n), (n, m)).copy_from(bd);
                let l = expm::logm(&big)? / dt;
                let a = l.view((0, 0), (n, n)).into_owned();
                let b = l.view((0, n), (n, m)).into_owned();
                (a, b, cd.clone(), dd.clone())
            }
            Discretization::Tustin { prewarp } => {
                let h = tustin_h(dt, prewarp)?;
                let eye = DMatrix::<f64>::identity(n, n);
                let what = "A_d + I (inverse Tustin: pole at z = −1)";
                let adpi = ad + &eye;
                // I − hA/2 = 2 (A_d + I)⁻¹, so A = (2/h)(A_d − I)(A_d + I)⁻¹.
                let ima = expm::lu_solve(&adpi, &(&eye * 2.0), what)?;
                let a = expm::lu_solve(&adpi.transpose(), &(ad - &eye).transpose(), what)?
                    .transpose()
                    * (2.0 / h);
                let b = &ima * bd / h;
                let c = cd * &ima;
                let d = dd - (&c * bd) * 0.5;
                (a, b, c, d)
            }
        };
        self.with_matrices(out.0, out.1, out.2, out.3)?
            .relabel_time(TimeBase::Continuous)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Complex64;
    use nalgebra::dmatrix;

    fn example() -> StateSpace {
        StateSpace::new(
            dmatrix![-0.5, 2.0, 0.0; -2.0, -0.5, 1.0; 0.0, 0.0, -4.0],
            dmatrix![0.0, 1.0; 1.0, 0.0; 1.0, 1.0],
            dmatrix![1.0, 0.0, 1.0],
            dmatrix![0.0, 0.3],
        )
        .unwrap()
    }

    #[test]
    fn static_models_convert_both_ways() {
        // No states: every method keeps D (the 0×0 solves are empty, not singular).
        let g = StateSpace::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 2),
            DMatrix::zeros(1, 0),
            dmatrix![1.5, -2.0],
        )
        .unwrap();
        for m in [
            Discretization::Zoh,
            Discretization::Tustin { prewarp: None },
        ] {
            let gd = g.c2d(0.1, m).unwrap();
            assert_eq!((gd.nx(), gd.d()), (0, g.d()));
            let back = gd.d2c(m).unwrap();
            assert!(back.time().dt().is_none() && back.d() == g.d());
        }
    }

    #[test]
    fn tustin_maps_s_to_z_exactly() {
        let g = example();
        let dt = 0.05;
        for prewarp in [None, Some(3.0)] {
            let gd = g.c2d(dt, Discretization::Tustin { prewarp }).unwrap();
            let h = tustin_h(dt, prewarp).unwrap();
            for w in [0.3, 3.0, 20.0] {
                let z = Complex64::from_polar(1.0, w * dt);
                let s = (z - 1.0) / (z + 1.0) * (2.0 / h);
                let e = (gd.evalfr(z).unwrap() - g.evalfr(s).unwrap()).norm();
                assert!(e < 1e-13, "w = {w}: {e}");
            }
            if let Some(w) = prewarp {
                let z = Complex64::from_polar(1.0, w * dt);
                let e = (gd.evalfr(z).unwrap() - g.evalfr(Complex64::new(0.0, w)).unwrap()).norm();
                assert!(e < 1e-13);
            }
        }
    }

    #[test]
    fn bad_arguments() {
        let g = example();
        assert!(g.c2d(0.0, Discretization::Zoh).is_err());
        assert!(g.c2d(f64::NAN, Discretization::Zoh).is_err());
        assert!(g.d2c(Discretization::Zoh).is_err());
        let nyq = std::f64::consts::PI / 0.1;
        assert!(
            g.c2d(0.1, Discretization::Tustin { prewarp: Some(nyq) })
                .is_err()
        );
        let gd = g.c2d(0.1, Discretization::Zoh).unwrap();
        assert!(gd.c2d(0.1, Discretization::Zoh).is_err());
        let neg = StateSpace::new_discrete(
            dmatrix![-0.5],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            1.0,
        )
        .unwrap();
        assert!(matches!(
            neg.d2c(Discretization::Zoh),
            Err(Error::Argument { .. })
        ));
        let minus1 = StateSpace::new_discrete(
            dmatrix![-1.0],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
            1.0,
        )
        .unwrap();
        assert!(matches!(
            minus1.d2c(Discretization::Tustin { prewarp: None }),
            Err(Error::Singular { .. })
        ));
    }
}
