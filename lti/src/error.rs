//! The one error type of `robctl-lti`.

use std::fmt;

/// Everything that can go wrong in `robctl-lti`, with what a user needs to act on it.
///
/// Downstream crates wrap this type (`robctl_hinf::Error::Lti(..)`) and expose it through
/// [`std::error::Error::source`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A matrix or vector has the wrong size.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    Dimension {
        /// Which matrix, vector or operation (e.g. `"B (rows must equal A's)"`).
        what: String,
        /// The size that was required, as text (e.g. `"3×2"`).
        expected: String,
        /// The size that was given.
        found: String,
    },
    /// A matrix holds NaN or ±∞.
    #[error("{what} has a non-finite entry (NaN or infinity) at ({row}, {col})")]
    NonFinite {
        /// Which matrix.
        what: String,
        /// Row of the first offending entry (0-based).
        row: usize,
        /// Column of the first offending entry (0-based).
        col: usize,
    },
    /// A model without inputs or outputs, or an empty data set, where one is required.
    #[error("empty {what}: {why}")]
    Empty {
        /// What is empty.
        what: String,
        /// Why that is not allowed here.
        why: String,
    },
    /// Two models with different time bases were combined.
    #[error("time bases differ: {left} and {right}")]
    TimeBase {
        /// Time base of the left operand.
        left: String,
        /// Time base of the right operand.
        right: String,
    },
    /// An argument is outside its allowed range (sample time ≤ 0, a negative order, …).
    #[error("invalid argument {what}: {why}")]
    Argument {
        /// Which argument.
        what: String,
        /// What is wrong with it.
        why: String,
    },
    /// A matrix that must be inverted is singular to working precision.
    #[error("{what} is singular to working precision{}", fmt_rcond(*rcond))]
    Singular {
        /// Which matrix (e.g. `"I + D₂₂·K_D (feedback)"`).
        what: String,
        /// Reciprocal condition estimate, when one is known.
        rcond: Option<f64>,
    },
    /// The model has poles where the operation needs none (unstable for an H2 norm, on the
    /// imaginary axis for an H∞ norm, …).
    #[error("{what}: pole {pole} violates the requirement ({why})")]
    Unstable {
        /// The operation that needs stability.
        what: String,
        /// The first offending pole, printed as `re±imj`.
        pole: String,
        /// What was required.
        why: String,
    },
    /// An equation has no (stabilizing) solution, e.g. a Riccati equation whose Hamiltonian
    /// has eigenvalues on the imaginary axis.
    #[error("{what} has no {which} solution: {why}")]
    NoSolution {
        /// Which equation.
        what: String,
        /// Which kind of solution was sought (`"stabilizing"`, `"unique"`).
        which: String,
        /// Why none exists, with the offending value where there is one.
        why: String,
    },
    /// A Riccati equation has no stabilizing solution because its Hamiltonian (CARE) or the
    /// Cayley image of its symplectic pencil (DARE) has an eigenvalue on the stability
    /// boundary, or too close to it to tell. `distance` and `rounding` are measured on the
    /// matrix whose Schur form was computed: `distance ≤ rounding` means "on the boundary to
    /// working precision"; `rounding < distance` means the eigenvalue is off it, but by less
    /// than the `10√ε·|μ|` by which rounding splits a true boundary pair, so the Schur method
    /// cannot decide (a method that decides by convergence, e.g. the matrix sign function,
    /// may still find the solution).
    #[error(
        "{what} has no stabilizing solution: eigenvalue {} lies on the {boundary} (distance {distance:.1e}; rounding level {rounding:.1e}, √ε band {band:.1e})",
        fmt_complex(*eigenvalue)
    )]
    OnBoundary {
        /// Which equation (`"CARE"`, `"DARE"`).
        what: String,
        /// `"imaginary axis"` or `"unit circle"`.
        boundary: String,
        /// The offending eigenvalue, as the user's equation sees it (for the DARE: of the
        /// symplectic pencil).
        eigenvalue: num_complex::Complex64,
        /// `|Re μ|` of the computed eigenvalue `μ` of the Schur-reduced matrix.
        distance: f64,
        /// The rounding level `10·2n·ε·‖H‖` of that matrix.
        rounding: f64,
        /// The √ε band `10√ε·|μ|` within which a split pair is taken as one on the boundary.
        band: f64,
    },
    /// An iterative method stopped before it converged.
    #[error("{routine} did not converge in {iterations} iterations")]
    NoConvergence {
        /// Which routine.
        routine: String,
        /// How many iterations were run.
        iterations: usize,
    },
    /// The input is valid but this case is not supported yet; the message says which case.
    #[error("not implemented: {0}")]
    NotImplemented(String),
}

fn fmt_rcond(r: Option<f64>) -> String {
    match r {
        Some(r) => format!(" (rcond ≈ {r:.1e})"),
        None => String::new(),
    }
}

/// Convenient alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Formats a matrix shape as `rows×cols` for error messages.
pub(crate) fn shape(r: usize, c: usize) -> String {
    format!("{r}×{c}")
}

/// Checks that every entry of `m` is finite; the error names `what` and the first bad entry.
pub(crate) fn check_finite(what: &str, m: &nalgebra::DMatrix<f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(Error::NonFinite {
                    what: what.to_string(),
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Checks that `m` is `r×c`.
pub(crate) fn check_shape(
    what: &str,
    m: &nalgebra::DMatrix<f64>,
    r: usize,
    c: usize,
) -> Result<()> {
    if m.nrows() != r || m.ncols() != c {
        return Err(Error::Dimension {
            what: what.to_string(),
            expected: shape(r, c),
            found: shape(m.nrows(), m.ncols()),
        });
    }
    Ok(())
}

/// Formats a complex number compactly for messages.
pub(crate) fn fmt_complex(z: num_complex::Complex64) -> String {
    if z.im == 0.0 {
        format!("{:.6e}", z.re)
    } else {
        format!("{:.6e}{:+.6e}j", z.re, z.im)
    }
}

impl fmt::Display for crate::TimeBase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            crate::TimeBase::Continuous => write!(f, "continuous"),
            crate::TimeBase::Discrete { dt } => write!(f, "discrete (dt = {dt} s)"),
        }
    }
}
