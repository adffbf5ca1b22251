//! Real polynomials, stored by coefficients in ascending powers.
//!
//! Representation: `p(s) = c₀ + c₁ s + … + c_n sⁿ` with `coeffs = [c₀, c₁, …, c_n]`,
//! trailing (highest-power) exact zeros removed so the degree is the length minus one; the
//! zero polynomial has no coefficients. Ascending order makes the index equal the power,
//! so nothing depends on the length when polynomials are added or multiplied. Users coming
//! from MATLAB / python-control, who write `[1, 3, 2]` for `s² + 3s + 2` (descending),
//! use [`Polynomial::from_descending`] or [`tf`](crate::tf).
//!
//! Evaluation: Horner's rule for `|s| ≤ 1`, and for `|s| > 1` Horner's rule on the reversed
//! coefficients in `1/s`, `p(s) = sⁿ · Σ c_k s^{k−n}`, so every intermediate stays bounded
//! by the coefficients and the rounding error is relative to `Σ |c_k| |s|^k`
//! (N. J. Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., SIAM, 2002, §5.1).

use crate::error::{Error, Result};
use num_complex::Complex64;
use std::ops::{Add, Mul, Neg, Sub};

/// A polynomial with real, finite coefficients in ascending powers (see the module doc).
///
/// # Example
/// ```
/// use robctl_lti::{Complex64, Polynomial};
/// let p = Polynomial::from_descending(&[1.0, 3.0, 2.0])?; // s² + 3s + 2
/// assert_eq!(p.coeffs(), &[2.0, 3.0, 1.0]);
/// assert_eq!(p.eval(Complex64::new(-1.0, 0.0)), Complex64::new(0.0, 0.0));
/// # Ok::<(), robctl_lti::Error>(())
/// ```
///
/// With the `serde` feature a polynomial serializes as its array of ascending coefficients;
/// deserialization validates it like [`Polynomial::new`].
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "Vec<f64>", into = "Vec<f64>"))]
pub struct Polynomial {
    coeffs: Vec<f64>,
}

impl TryFrom<Vec<f64>> for Polynomial {
    type Error = Error;
    /// [`Polynomial::new`] (ascending coefficients).
    fn try_from(ascending: Vec<f64>) -> Result<Self> {
        Polynomial::new(ascending)
    }
}

impl From<Polynomial> for Vec<f64> {
    /// The ascending coefficients.
    fn from(p: Polynomial) -> Vec<f64> {
        p.coeffs
    }
}

impl Polynomial {
    /// A polynomial from coefficients in ascending powers, `[c₀, c₁, …]`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] when a coefficient is NaN or infinite.
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::new(vec![1.0, 0.0, 2.0, 0.0])?; // 1 + 2s²
    /// assert_eq!(p.degree(), Some(2));
    /// assert!(robctl_lti::Polynomial::new(vec![f64::NAN]).is_err());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn new(ascending: Vec<f64>) -> Result<Self> {
        if let Some(k) = ascending.iter().position(|c| !c.is_finite()) {
            return Err(Error::NonFinite {
                what: "polynomial coefficients (ascending powers)".into(),
                row: 0,
                col: k,
            });
        }
        Ok(Self::trimmed(ascending))
    }

    /// A polynomial from coefficients in descending powers, `[c_n, …, c₁, c₀]`
    /// (MATLAB / python-control order).
    ///
    /// # Errors
    /// [`Error::NonFinite`] when a coefficient is NaN or infinite.
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::from_descending(&[2.0, 1.0])?; // 2s + 1
    /// assert_eq!(p.coeffs(), &[1.0, 2.0]);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn from_descending(descending: &[f64]) -> Result<Self> {
        Self::new(descending.iter().rev().copied().collect())
    }

    /// The monic polynomial `Π (s − rₖ)` with the given roots; complex roots must come in
    /// conjugate pairs (the imaginary parts of the product, rounding errors, are dropped
    /// after checking they are small).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite root; [`Error::Argument`] when the roots are
    /// not closed under conjugation (the product has a non-negligible imaginary part) or
    /// when a coefficient overflows.
    ///
    /// # Example
    /// ```
    /// use robctl_lti::{Complex64, Polynomial};
    /// let p = Polynomial::from_roots(&[Complex64::new(-1.0, 2.0), Complex64::new(-1.0, -2.0)])?;
    /// assert_eq!(p.coeffs(), &[5.0, 2.0, 1.0]); // s² + 2s + 5
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    #[doc(alias = "poly")]
    pub fn from_roots(roots: &[Complex64]) -> Result<Self> {
        if let Some(k) = roots
            .iter()
            .position(|r| !(r.re.is_finite() && r.im.is_finite()))
        {
            return Err(Error::NonFinite {
                what: "polynomial roots".into(),
                row: 0,
                col: k,
            });
        }
        let mut c = vec![Complex64::new(1.0, 0.0)];
        for &r in roots {
            // Multiply by (s − r): new[k] = old[k−1] − r·old[k].
            c.push(Complex64::new(0.0, 0.0));
            for k in (0..c.len()).rev() {
                let lower = if k > 0 {
                    c[k - 1]
                } else {
                    Complex64::new(0.0, 0.0)
                };
                c[k] = lower - r * c[k];
            }
        }
        if c.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return Err(Error::Argument {
                what: "polynomial roots".into(),
                why: format!(
                    "the coefficients of the product of {} factors overflow f64",
                    roots.len()
                ),
            });
        }
        // Rounding leaves imaginary parts of order ε·Σ|cₖ|; a conjugation-closed set of
        // roots cannot leave more than a modest multiple of that.
        let scale: f64 = c.iter().map(|z| z.norm()).sum();
        let bad = c.iter().map(|z| z.im.abs()).fold(0.0, f64::max);
        if bad > 1e3 * (roots.len() as f64 + 1.0) * f64::EPSILON * scale {
            return Err(Error::Argument {
                what: "polynomial roots".into(),
                why: format!(
                    "complex roots must come in conjugate pairs (imaginary residue {bad:.1e})"
                ),
            });
        }
        Ok(Self::trimmed(c.into_iter().map(|z| z.re).collect()))
    }

    /// The constant polynomial `c`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] when `c` is not finite.
    ///
    /// # Example
    /// ```
    /// assert_eq!(robctl_lti::Polynomial::constant(3.0)?.degree(), Some(0));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn constant(c: f64) -> Result<Self> {
        Self::new(vec![c])
    }

    /// The zero polynomial (no coefficients, no degree).
    ///
    /// # Example
    /// ```
    /// assert!(robctl_lti::Polynomial::zero().is_zero());
    /// ```
    pub fn zero() -> Self {
        Self { coeffs: Vec::new() }
    }

    /// Builds from coefficients known to be finite, removing trailing exact zeros.
    pub(crate) fn trimmed(mut coeffs: Vec<f64>) -> Self {
        while coeffs.last() == Some(&0.0) {
            coeffs.pop();
        }
        Self { coeffs }
    }

    /// Coefficients in ascending powers, `[c₀, c₁, …, c_n]` (empty for the zero polynomial).
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::new(vec![1.0, 2.0])?;
    /// assert_eq!(p.coeffs(), &[1.0, 2.0]);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Coefficients in descending powers (MATLAB / python-control order).
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::new(vec![1.0, 2.0])?;
    /// assert_eq!(p.to_descending(), vec![2.0, 1.0]);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn to_descending(&self) -> Vec<f64> {
        self.coeffs.iter().rev().copied().collect()
    }

    /// The degree, or `None` for the zero polynomial.
    ///
    /// # Example
    /// ```
    /// assert_eq!(robctl_lti::Polynomial::zero().degree(), None);
    /// ```
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }

    /// True for the zero polynomial.
    ///
    /// # Example
    /// ```
    /// assert!(!robctl_lti::Polynomial::constant(1.0)?.is_zero());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// The coefficient of the highest power (0 for the zero polynomial).
    ///
    /// # Example
    /// ```
    /// assert_eq!(robctl_lti::Polynomial::new(vec![1.0, 4.0])?.leading(), 4.0);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn leading(&self) -> f64 {
        self.coeffs.last().copied().unwrap_or(0.0)
    }

    /// Evaluates `p(s)`: Horner for `|s| ≤ 1`, reversed Horner in `1/s` for `|s| > 1`
    /// (see the module doc).
    ///
    /// # Example
    /// ```
    /// use robctl_lti::{Complex64, Polynomial};
    /// let p = Polynomial::new(vec![1.0, 0.0, 1.0])?; // 1 + s²
    /// assert!((p.eval(Complex64::new(0.0, 1.0))).norm() < 1e-15);
    /// assert!((p.eval(Complex64::new(1e3, 0.0)).re - (1e6 + 1.0)).abs() < 1e-9);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn eval(&self, s: Complex64) -> Complex64 {
        let zero = Complex64::new(0.0, 0.0);
        if self.coeffs.is_empty() {
            return zero;
        }
        if s.norm() <= 1.0 {
            self.coeffs.iter().rev().fold(zero, |acc, &c| acc * s + c)
        } else {
            // p(s) = sⁿ (c_n + c_{n−1}/s + … + c₀/sⁿ).
            let r = s.inv();
            let q = self.coeffs.iter().fold(zero, |acc, &c| acc * r + c);
            let n = self.coeffs.len() as i32 - 1;
            q * s.powi(n)
        }
    }

    /// Roots (unordered), as the eigenvalues of the companion matrix (the method of MATLAB's
    /// `roots`); leading zero coefficients cannot occur, and zero roots are split off exactly.
    ///
    /// # Errors
    /// [`Error::Empty`] for the zero polynomial (every point is a root);
    /// [`Error::NoConvergence`] if the eigenvalue iteration fails.
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::from_descending(&[1.0, 3.0, 2.0])?;
    /// let mut r: Vec<f64> = p.roots()?.iter().map(|z| z.re).collect();
    /// r.sort_by(f64::total_cmp);
    /// assert!((r[0] + 2.0).abs() < 1e-14 && (r[1] + 1.0).abs() < 1e-14);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn roots(&self) -> Result<Vec<Complex64>> {
        if self.is_zero() {
            return Err(Error::Empty {
                what: "polynomial".into(),
                why: "the zero polynomial has no finite set of roots".into(),
            });
        }
        let zeros_at_origin = self.coeffs.iter().take_while(|&&c| c == 0.0).count();
        let c = &self.coeffs[zeros_at_origin..];
        let n = c.len() - 1;
        let mut roots = vec![Complex64::new(0.0, 0.0); zeros_at_origin];
        if n == 0 {
            return Ok(roots);
        }
        let lead = c[n];
        let comp = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -c[n - 1 - j] / lead
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        roots.extend(crate::linalg::eigvals(&comp)?);
        Ok(roots)
    }

    /// `c · p`.
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::new(vec![1.0, 2.0])?;
    /// assert_eq!(p.scale(2.0).coeffs(), &[2.0, 4.0]);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    pub fn scale(&self, c: f64) -> Polynomial {
        Self::trimmed(self.coeffs.iter().map(|x| x * c).collect())
    }
}

impl Add for &Polynomial {
    type Output = Polynomial;
    /// Sum of two polynomials.
    ///
    /// # Example
    /// ```
    /// use robctl_lti::Polynomial;
    /// let p = Polynomial::new(vec![1.0, 1.0])?;
    /// let q = Polynomial::new(vec![0.0, -1.0])?;
    /// assert_eq!((&p + &q).degree(), Some(0));
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    fn add(self, rhs: &Polynomial) -> Polynomial {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        let get = |v: &[f64], k: usize| v.get(k).copied().unwrap_or(0.0);
        Polynomial::trimmed(
            (0..n)
                .map(|k| get(&self.coeffs, k) + get(&rhs.coeffs, k))
                .collect(),
        )
    }
}

impl Sub for &Polynomial {
    type Output = Polynomial;
    /// Difference of two polynomials.
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::new(vec![1.0, 1.0])?;
    /// assert!((&p - &p).is_zero());
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    fn sub(self, rhs: &Polynomial) -> Polynomial {
        self + &(-rhs)
    }
}

impl Neg for &Polynomial {
    type Output = Polynomial;
    /// Negation.
    ///
    /// # Example
    /// ```
    /// let p = robctl_lti::Polynomial::new(vec![1.0])?;
    /// assert_eq!((-&p).coeffs(), &[-1.0]);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    fn neg(self) -> Polynomial {
        self.scale(-1.0)
    }
}

impl Mul for &Polynomial {
    type Output = Polynomial;
    /// Product (coefficient convolution).
    ///
    /// # Example
    /// ```
    /// use robctl_lti::Polynomial;
    /// let p = Polynomial::new(vec![1.0, 1.0])?; // 1 + s
    /// assert_eq!((&p * &p).coeffs(), &[1.0, 2.0, 1.0]);
    /// # Ok::<(), robctl_lti::Error>(())
    /// ```
    fn mul(self, rhs: &Polynomial) -> Polynomial {
        if self.is_zero() || rhs.is_zero() {
            return Polynomial::zero();
        }
        let mut out = vec![0.0; self.coeffs.len() + rhs.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            for (j, b) in rhs.coeffs.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Polynomial::trimmed(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reversed_horner_matches_direct_sum_at_large_s() {
        let p = Polynomial::new(vec![0.5, -1.0, 2.0, 3.0]).unwrap();
        let s = Complex64::new(30.0, -40.0);
        let direct: Complex64 = p
            .coeffs()
            .iter()
            .enumerate()
            .map(|(k, &c)| s.powi(k as i32) * c)
            .sum();
        assert!((p.eval(s) - direct).norm() <= 1e-14 * direct.norm());
    }

    #[test]
    fn roots_round_trip_through_from_roots() {
        let r = [
            Complex64::new(-1.0, 0.0),
            Complex64::new(-0.5, 2.0),
            Complex64::new(-0.5, -2.0),
            Complex64::new(0.0, 0.0),
        ];
        let p = Polynomial::from_roots(&r).unwrap();
        let q = Polynomial::from_roots(&p.roots().unwrap()).unwrap();
        for (a, b) in p.coeffs().iter().zip(q.coeffs()) {
            assert!((a - b).abs() < 1e-13, "{p:?} vs {q:?}");
        }
    }

    #[test]
    fn overflowing_products_are_rejected() {
        let r = vec![Complex64::new(-1e200, 0.0); 3];
        assert!(matches!(
            Polynomial::from_roots(&r),
            Err(Error::Argument { .. })
        ));
    }

    #[test]
    fn unpaired_complex_roots_are_rejected() {
        let e = Polynomial::from_roots(&[Complex64::new(0.0, 1.0)]).unwrap_err();
        assert!(matches!(e, Error::Argument { .. }), "{e}");
    }
}
