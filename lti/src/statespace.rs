//! The state-space model `ẋ = A x + B u, y = C x + D u` (or its discrete counterpart).

use crate::error::{Error, Result, check_finite, check_shape, shape};
use crate::time::TimeBase;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Optional names of a model's inputs, outputs and states.
///
/// Each list is either absent or exactly as long as the signal vector it names.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SignalNames {
    /// Names of the inputs `u`.
    pub inputs: Option<Vec<String>>,
    /// Names of the outputs `y`.
    pub outputs: Option<Vec<String>>,
    /// Names of the states `x`.
    pub states: Option<Vec<String>>,
}

/// A finite-dimensional LTI model in state-space form,
/// `G(s) = C (sI − A)⁻¹ B + D` (continuous) or `G(z) = C (zI − A)⁻¹ B + D` (discrete).
///
/// Fields are private: every `StateSpace` was built by a validating constructor, so its
/// matrices have consistent sizes and finite entries, and it has at least one input and one
/// output. A model with `nx = 0` is a static gain.
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_lti::StateSpace;
/// let g = StateSpace::new(
///     dmatrix![0.0, 1.0; -4.0, -0.4],
///     dmatrix![0.0; 1.0],
///     dmatrix![1.0, 0.0],
///     dmatrix![0.0],
/// )?;
/// assert_eq!((g.nx(), g.nu(), g.ny()), (2, 1, 1));
/// # Ok::<(), robctl_lti::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "StateSpaceData"))]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    time: TimeBase,
    names: SignalNames,
}

impl StateSpace {
    /// A continuous-time model from `(A, B, C, D)`.
    ///
    /// # Errors
    /// [`Error::Dimension`] naming the matrix whose size disagrees with `A`, `B` or `C`;
    /// [`Error::NonFinite`] naming the matrix and entry that is NaN or infinite;
    /// [`Error::Empty`] when there are no inputs or no outputs.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let bad = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0, 2.0; 3.0, 4.0],
    ///                                       dmatrix![1.0], dmatrix![0.0]);
    /// assert!(bad.is_err());
    /// ```
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self> {
        Self::with_time(a, b, c, d, TimeBase::Continuous)
    }

    /// A discrete-time model with sample time `dt` seconds.
    ///
    /// # Errors
    /// As [`StateSpace::new`], and [`Error::Argument`] when `dt` is not finite and positive.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new_discrete(dmatrix![0.5], dmatrix![1.0],
    ///                                              dmatrix![1.0], dmatrix![0.0], 0.1)?;
    /// assert_eq!(g.time().dt(), Some(0.1));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn new_discrete(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        dt: f64,
    ) -> Result<Self> {
        Self::with_time(a, b, c, d, TimeBase::discrete(dt)?)
    }

    /// A model with an explicit [`TimeBase`].
    ///
    /// # Errors
    /// As [`StateSpace::new`].
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_lti::{StateSpace, TimeBase};
    /// let g = StateSpace::with_time(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0],
    ///                               dmatrix![0.0], TimeBase::Continuous)?;
    /// assert!(!g.time().is_discrete());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn with_time(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        time: TimeBase,
    ) -> Result<Self> {
        if let TimeBase::Discrete { dt } = time {
            TimeBase::discrete(dt)?;
        }
        let n = a.nrows();
        check_shape("A (must be square)", &a, n, n)?;
        if b.nrows() != n {
            return Err(Error::Dimension {
                what: "B (rows must equal the order of A)".into(),
                expected: shape(n, b.ncols()),
                found: shape(b.nrows(), b.ncols()),
            });
        }
        if c.ncols() != n {
            return Err(Error::Dimension {
                what: "C (columns must equal the order of A)".into(),
                expected: shape(c.nrows(), n),
                found: shape(c.nrows(), c.ncols()),
            });
        }
        let (m, p) = (b.ncols(), c.nrows());
        // With n = 0, B and C carry no size information: take it from D.
        let (m, p) = if n == 0 {
            (d.ncols(), d.nrows())
        } else {
            (m, p)
        };
        let b = if n == 0 { DMatrix::zeros(0, m) } else { b };
        let c = if n == 0 { DMatrix::zeros(p, 0) } else { c };
        check_shape("D (must be outputs × inputs)", &d, p, m)?;
        if m == 0 || p == 0 {
            return Err(Error::Empty {
                what: "state-space model".into(),
                why: format!("it has {m} inputs and {p} outputs; at least one of each is needed"),
            });
        }
        check_finite("A", &a)?;
        check_finite("B", &b)?;
        check_finite("C", &c)?;
        check_finite("D", &d)?;
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            time,
            names: SignalNames::default(),
        })
    }

    /// A static gain `y = D u` (no states).
    ///
    /// # Errors
    /// As [`StateSpace::new`].
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// let k = robctl_lti::StateSpace::gain(dmatrix![2.0, 0.0])?;
    /// assert_eq!((k.nx(), k.nu(), k.ny()), (0, 2, 1));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn gain(d: DMatrix<f64>) -> Result<Self> {
        let (p, m) = d.shape();
        Self::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, m),
            DMatrix::zeros(p, 0),
            d,
        )
    }

    /// The same model in another time base (the matrices are kept as they are; this is a
    /// relabelling, not a discretization — see `c2d` for that).
    ///
    /// # Errors
    /// [`Error::Argument`] for a discrete time base with a bad `dt`.
    ///
    /// # Example
    /// ```
    /// use nalgebra::dmatrix;
    /// use robctl_lti::{StateSpace, TimeBase};
    /// let g = StateSpace::gain(dmatrix![1.0])?.relabel_time(TimeBase::discrete(0.5)?)?;
    /// assert_eq!(g.time().dt(), Some(0.5));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn relabel_time(mut self, time: TimeBase) -> Result<Self> {
        if let TimeBase::Discrete { dt } = time {
            TimeBase::discrete(dt)?;
        }
        self.time = time;
        Ok(self)
    }

    /// State matrix `A` (`nx × nx`).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// assert_eq!(g.a()[(0, 0)], -1.0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix `B` (`nx × nu`).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![2.0], dmatrix![1.0], dmatrix![0.0])?;
    /// assert_eq!(g.b()[(0, 0)], 2.0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix `C` (`ny × nx`).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![3.0], dmatrix![0.0])?;
    /// assert_eq!(g.c()[(0, 0)], 3.0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough matrix `D` (`ny × nu`).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![4.0])?;
    /// assert_eq!(g.d()[(0, 0)], 4.0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// The four matrices at once, `(A, B, C, D)`.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// let (a, _b, _c, d) = g.matrices();
    /// assert_eq!((a.nrows(), d.ncols()), (1, 1));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn matrices(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        (&self.a, &self.b, &self.c, &self.d)
    }
    /// Consumes the model and returns `(A, B, C, D)`.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// let (a, b, c, d) = g.into_matrices();
    /// assert_eq!(a.nrows() + b.ncols() + c.nrows() + d.nrows(), 4);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn into_matrices(self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.a, self.b, self.c, self.d)
    }
    /// Number of states.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// assert_eq!(robctl_lti::StateSpace::gain(dmatrix![1.0])?.nx(), 0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn nx(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// assert_eq!(robctl_lti::StateSpace::gain(dmatrix![1.0, 2.0])?.nu(), 2);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn nu(&self) -> usize {
        self.d.ncols()
    }
    /// Number of outputs.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// assert_eq!(robctl_lti::StateSpace::gain(dmatrix![1.0; 2.0])?.ny(), 2);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn ny(&self) -> usize {
        self.d.nrows()
    }
    /// The time base.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::gain(dmatrix![1.0])?;
    /// assert_eq!(g.time(), robctl_lti::TimeBase::Continuous);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn time(&self) -> TimeBase {
        self.time
    }
    /// The signal names (possibly all absent).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::gain(dmatrix![1.0])?.with_input_names(["u"])?;
    /// assert_eq!(g.names().inputs.as_deref(), Some(&["u".to_string()][..]));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn names(&self) -> &SignalNames {
        &self.names
    }

    /// Names the inputs.
    ///
    /// # Errors
    /// [`Error::Dimension`] when the number of names differs from `nu`.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// assert!(robctl_lti::StateSpace::gain(dmatrix![1.0])?.with_input_names(["a", "b"]).is_err());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn with_input_names<S: Into<String>>(
        mut self,
        names: impl IntoIterator<Item = S>,
    ) -> Result<Self> {
        self.names.inputs = Some(collect_names("input names", names, self.nu())?);
        Ok(self)
    }
    /// Names the outputs.
    ///
    /// # Errors
    /// [`Error::Dimension`] when the number of names differs from `ny`.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::gain(dmatrix![1.0])?.with_output_names(["y"])?;
    /// assert!(g.names().outputs.is_some());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn with_output_names<S: Into<String>>(
        mut self,
        names: impl IntoIterator<Item = S>,
    ) -> Result<Self> {
        self.names.outputs = Some(collect_names("output names", names, self.ny())?);
        Ok(self)
    }
    /// Names the states.
    ///
    /// # Errors
    /// [`Error::Dimension`] when the number of names differs from `nx`.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?
    ///     .with_state_names(["x"])?;
    /// assert!(g.names().states.is_some());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn with_state_names<S: Into<String>>(
        mut self,
        names: impl IntoIterator<Item = S>,
    ) -> Result<Self> {
        self.names.states = Some(collect_names("state names", names, self.nx())?);
        Ok(self)
    }
    /// Replaces all names at once (each list checked against its signal count).
    ///
    /// # Errors
    /// [`Error::Dimension`] when a list has the wrong length.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// use robctl_lti::SignalNames;
    /// let g = robctl_lti::StateSpace::gain(dmatrix![1.0])?.with_names(SignalNames::default())?;
    /// assert!(g.names().inputs.is_none());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn with_names(mut self, names: SignalNames) -> Result<Self> {
        let check = |what: &str, l: &Option<Vec<String>>, n: usize| -> Result<()> {
            match l {
                Some(v) if v.len() != n => Err(Error::Dimension {
                    what: what.into(),
                    expected: n.to_string(),
                    found: v.len().to_string(),
                }),
                _ => Ok(()),
            }
        };
        check("input names", &names.inputs, self.nu())?;
        check("output names", &names.outputs, self.ny())?;
        check("state names", &names.states, self.nx())?;
        self.names = names;
        Ok(self)
    }

    /// Poles: the eigenvalues of `A` (unordered).
    ///
    /// # Errors
    /// [`Error::NoConvergence`] if the eigenvalue iteration fails.
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-3.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// assert_eq!(g.poles()?[0].re, -3.0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn poles(&self) -> Result<Vec<Complex64>> {
        crate::linalg::eigvals(&self.a)
    }

    /// True when every pole is strictly stable (Re p < 0, or |p| < 1 in discrete time).
    ///
    /// # Errors
    /// As [`StateSpace::poles`].
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// let g = robctl_lti::StateSpace::new_discrete(dmatrix![1.5], dmatrix![1.0], dmatrix![1.0],
    ///                                              dmatrix![0.0], 1.0)?;
    /// assert!(!g.is_stable()?);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn is_stable(&self) -> Result<bool> {
        Ok(self.poles()?.iter().all(|&p| self.time.is_stable_pole(p)))
    }

    /// Evaluates the transfer matrix at one complex point, `G(s) = C (sI − A)⁻¹ B + D`
    /// (for a discrete model, `s` is the point `z` itself).
    ///
    /// A dense LU solve per call, O(n³): for many frequencies use `freqresp`, which
    /// reduces `A` to Hessenberg form once.
    ///
    /// # Errors
    /// [`Error::Singular`] when `s` is a pole (`sI − A` singular to working precision).
    ///
    /// # Example
    /// ```
    /// # use nalgebra::dmatrix;
    /// use robctl_lti::Complex64;
    /// let g = robctl_lti::StateSpace::new(dmatrix![-2.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0])?;
    /// let v = g.evalfr(Complex64::new(0.0, 2.0))?;        // 1/(2j + 2)
    /// assert!((v[(0, 0)] - Complex64::new(0.25, -0.25)).norm() < 1e-15);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn evalfr(&self, s: Complex64) -> Result<DMatrix<Complex64>> {
        let n = self.nx();
        let d = self.d.map(|x| Complex64::new(x, 0.0));
        if n == 0 {
            return Ok(d);
        }
        let mut m = self.a.map(|x| Complex64::new(-x, 0.0));
        for i in 0..n {
            m[(i, i)] += s;
        }
        let bc = self.b.map(|x| Complex64::new(x, 0.0));
        let x = crate::linalg::lu_solve_c(&m, &bc).ok_or_else(|| Error::Singular {
            what: format!("sI − A at s = {}", crate::error::fmt_complex(s)),
            rcond: None,
        })?;
        if x.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return Err(Error::Singular {
                what: format!("sI − A at s = {}", crate::error::fmt_complex(s)),
                rcond: None,
            });
        }
        Ok(self.c.map(|x| Complex64::new(x, 0.0)) * x + d)
    }

    /// Replaces the matrices, keeping the time base and the input/output names; state names are
    /// kept only if the order is unchanged. Used by operations that transform a model.
    #[allow(dead_code)] // Used by the algebra and transform modules.
    pub(crate) fn with_matrices(
        &self,
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Result<Self> {
        let mut out = Self::with_time(a, b, c, d, self.time)?;
        out.names.inputs = self.names.inputs.clone().filter(|v| v.len() == out.nu());
        out.names.outputs = self.names.outputs.clone().filter(|v| v.len() == out.ny());
        out.names.states = self.names.states.clone().filter(|v| v.len() == out.nx());
        Ok(out)
    }
}

/// The serialized form of a [`StateSpace`]; deserialization goes through the validating
/// constructor, so a saved file with inconsistent sizes or a bad sample time is rejected.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct StateSpaceData {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    time: TimeBase,
    #[serde(default)]
    names: SignalNames,
}

#[cfg(feature = "serde")]
impl TryFrom<StateSpaceData> for StateSpace {
    type Error = Error;
    fn try_from(v: StateSpaceData) -> Result<Self> {
        StateSpace::with_time(v.a, v.b, v.c, v.d, v.time)?.with_names(v.names)
    }
}

fn collect_names<S: Into<String>>(
    what: &str,
    names: impl IntoIterator<Item = S>,
    n: usize,
) -> Result<Vec<String>> {
    let v: Vec<String> = names.into_iter().map(Into::into).collect();
    if v.len() != n {
        return Err(Error::Dimension {
            what: what.into(),
            expected: n.to_string(),
            found: v.len().to_string(),
        });
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn rejects_bad_shapes_and_names_the_matrix() {
        let e = StateSpace::new(
            dmatrix![-1.0],
            dmatrix![1.0],
            dmatrix![1.0, 2.0],
            dmatrix![0.0],
        )
        .unwrap_err();
        assert!(e.to_string().contains("C"), "{e}");
        let e = StateSpace::new(
            dmatrix![-1.0],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0, 1.0],
        )
        .unwrap_err();
        assert!(e.to_string().contains("D"), "{e}");
    }

    #[test]
    fn rejects_non_finite_entries() {
        let e = StateSpace::new(
            dmatrix![f64::NAN],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![0.0],
        )
        .unwrap_err();
        assert!(matches!(e, Error::NonFinite { ref what, row: 0, col: 0 } if what == "A"));
        let e = StateSpace::new(
            dmatrix![-1.0],
            dmatrix![1.0],
            dmatrix![1.0],
            dmatrix![f64::INFINITY],
        )
        .unwrap_err();
        assert!(matches!(e, Error::NonFinite { ref what, .. } if what == "D"));
    }

    #[test]
    fn rejects_empty_models() {
        let e = StateSpace::gain(DMatrix::zeros(0, 2)).unwrap_err();
        assert!(matches!(e, Error::Empty { .. }));
    }

    #[test]
    fn rejects_bad_sample_time() {
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                StateSpace::new_discrete(
                    dmatrix![0.5],
                    dmatrix![1.0],
                    dmatrix![1.0],
                    dmatrix![0.0],
                    dt
                )
                .is_err()
            );
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn deserialization_validates() {
        let g =
            StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![1.0], dmatrix![0.0]).unwrap();
        let json = serde_json::to_string(&g).unwrap();
        let back: StateSpace = serde_json::from_str(&json).unwrap();
        assert_eq!(back, g);
        // The same file with a 2×1 C must be refused, not accepted as an inconsistent model.
        let bad = json.replacen("\"c\":[[1.0],1,1]", "\"c\":[[1.0,2.0],2,1]", 1);
        assert_ne!(bad, json, "the test must actually corrupt the file: {json}");
        assert!(serde_json::from_str::<StateSpace>(&bad).is_err());
    }

    #[test]
    fn static_gain_has_consistent_empty_b_and_c() {
        let k = StateSpace::gain(dmatrix![1.0, 2.0; 3.0, 4.0; 5.0, 6.0]).unwrap();
        assert_eq!(k.b().shape(), (0, 2));
        assert_eq!(k.c().shape(), (3, 0));
    }
}
