//! The generalized plant `P` of the standard H∞ / H2 problem with its partition.
//!
//! ```text
//!        ┌───────┐
//!  z ◄── │       │ ◄── w        ẋ = A x + B1 w + B2 u
//!        │   P   │              z = C1 x + D11 w + D12 u
//!  y ──► │       │ ◄── u        y = C2 x + D21 w + D22 u
//!        └───────┘
//! ```
//! Inputs `[w; u]` (`nw`, `ncon`), outputs `[z; y]` (`nz`, `nmeas`); the controller `u = K y`
//! closes the lower LFT `F_l(P, K)` (`StateSpace::lft`).
//!
//! Reference: K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall
//! (1996), §14.1 and §17.1 (notation followed here).

use crate::error::{Error, Result};
use nalgebra::DMatrix;
use robctl_lti::StateSpace;

/// A generalized plant (continuous or discrete time) with its partition (`nmeas` measurements, `ncon`
/// controls, both the LAST outputs / inputs of the system).
#[derive(Clone, Debug)]
pub struct GeneralizedPlant {
    sys: StateSpace,
    nmeas: usize,
    ncon: usize,
}

impl GeneralizedPlant {
    /// Wraps `sys` (inputs `[w; u]`, outputs `[z; y]`) with `nmeas = dim y`, `ncon = dim u`.
    ///
    /// Continuous- or discrete-time (`hinfsyn` handles both; `h2syn` continuous only).
    ///
    /// # Errors
    /// [`Error::Dimension`] if `nmeas` or `ncon`
    /// is zero or not smaller than the number of outputs / inputs (`z` and `w` must be
    /// non-empty).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_hinf::GeneralizedPlant;
    /// use robctl_lti::StateSpace;
    /// let sys = StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 1.0], dmatrix![1.0; 1.0],
    ///                           dmatrix![0.0, 1.0; 1.0, 0.0])?;
    /// let p = GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!((p.nw(), p.nz()), (1, 1));
    /// assert_eq!(p.d12()[(0, 0)], 1.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn new(sys: StateSpace, nmeas: usize, ncon: usize) -> Result<Self> {
        let (p, m) = (sys.ny(), sys.nu());
        if nmeas == 0 || nmeas >= p {
            return Err(Error::Dimension {
                what: "nmeas (measurements y = last outputs of the plant)".into(),
                expected: format!(
                    "1..={} (the plant has {p} outputs; z must be non-empty)",
                    p.saturating_sub(1)
                ),
                found: nmeas.to_string(),
            });
        }
        if ncon == 0 || ncon >= m {
            return Err(Error::Dimension {
                what: "ncon (controls u = last inputs of the plant)".into(),
                expected: format!(
                    "1..={} (the plant has {m} inputs; w must be non-empty)",
                    m.saturating_sub(1)
                ),
                found: ncon.to_string(),
            });
        }
        Ok(Self { sys, nmeas, ncon })
    }

    /// The whole plant as a state-space model.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.sys().nu(), 2);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn sys(&self) -> &StateSpace {
        &self.sys
    }
    /// Number of states.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.nx(), 1);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn nx(&self) -> usize {
        self.sys.nx()
    }
    /// Number of measurements `y` (inputs of the controller).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.nmeas(), 1);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn nmeas(&self) -> usize {
        self.nmeas
    }
    /// Number of controls `u` (outputs of the controller).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.ncon(), 1);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn ncon(&self) -> usize {
        self.ncon
    }
    /// Number of disturbance inputs `w`.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.nw(), 1);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn nw(&self) -> usize {
        self.sys.nu() - self.ncon
    }
    /// Number of performance outputs `z`.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.nz(), 1);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn nz(&self) -> usize {
        self.sys.ny() - self.nmeas
    }
    /// `A`.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.a()[(0, 0)], -1.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn a(&self) -> DMatrix<f64> {
        self.sys.a().clone()
    }
    /// `B1` (columns of `w`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.b1()[(0, 0)], 2.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn b1(&self) -> DMatrix<f64> {
        self.sys.b().columns(0, self.nw()).into_owned()
    }
    /// `B2` (columns of `u`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.b2()[(0, 0)], 3.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn b2(&self) -> DMatrix<f64> {
        self.sys.b().columns(self.nw(), self.ncon).into_owned()
    }
    /// `C1` (rows of `z`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.c1()[(0, 0)], 4.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn c1(&self) -> DMatrix<f64> {
        self.sys.c().rows(0, self.nz()).into_owned()
    }
    /// `C2` (rows of `y`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.c2()[(0, 0)], 5.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn c2(&self) -> DMatrix<f64> {
        self.sys.c().rows(self.nz(), self.nmeas).into_owned()
    }
    /// `D11` (`w → z`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.d11()[(0, 0)], 0.5);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn d11(&self) -> DMatrix<f64> {
        self.sys
            .d()
            .view((0, 0), (self.nz(), self.nw()))
            .into_owned()
    }
    /// `D12` (`u → z`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.d12()[(0, 0)], 1.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn d12(&self) -> DMatrix<f64> {
        self.sys
            .d()
            .view((0, self.nw()), (self.nz(), self.ncon))
            .into_owned()
    }
    /// `D21` (`w → y`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.d21()[(0, 0)], 1.0);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn d21(&self) -> DMatrix<f64> {
        self.sys
            .d()
            .view((self.nz(), 0), (self.nmeas, self.nw()))
            .into_owned()
    }
    /// `D22` (`u → y`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let sys = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0, 3.0], dmatrix![4.0; 5.0],
    ///                                       dmatrix![0.5, 1.0; 1.0, 0.25])?;
    /// let p = robctl_hinf::GeneralizedPlant::new(sys, 1, 1)?;
    /// assert_eq!(p.d22()[(0, 0)], 0.25);
    /// # Ok::<(), robctl_hinf::Error>(())
    /// ```
    pub fn d22(&self) -> DMatrix<f64> {
        self.sys
            .d()
            .view((self.nz(), self.nw()), (self.nmeas, self.ncon))
            .into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn blocks_by_name() {
        let sys = StateSpace::new(
            dmatrix![-1.0, 0.0; 0.0, -2.0],
            dmatrix![1.0, 2.0, 3.0; 4.0, 5.0, 6.0],
            dmatrix![1.0, 0.0; 0.0, 1.0; 1.0, 1.0],
            dmatrix![0.1, 0.2, 0.3; 0.4, 0.5, 0.6; 0.7, 0.8, 0.9],
        )
        .unwrap();
        let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
        assert_eq!(p.b1(), dmatrix![1.0, 2.0; 4.0, 5.0]);
        assert_eq!(p.b2(), dmatrix![3.0; 6.0]);
        assert_eq!(p.c1(), dmatrix![1.0, 0.0; 0.0, 1.0]);
        assert_eq!(p.c2(), dmatrix![1.0, 1.0]);
        assert_eq!(p.d11(), dmatrix![0.1, 0.2; 0.4, 0.5]);
        assert_eq!(p.d12(), dmatrix![0.3; 0.6]);
        assert_eq!(p.d21(), dmatrix![0.7, 0.8]);
        assert_eq!(p.d22(), dmatrix![0.9]);
    }
}
