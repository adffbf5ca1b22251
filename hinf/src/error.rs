//! The one error type of `robctl-hinf`.

/// Everything that can go wrong in `robctl-hinf`, with what a user needs to act on it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error of the underlying LTI layer (available through `source()`).
    #[error("lti: {0}")]
    Lti(#[from] robctl_lti::Error),
    /// A standing assumption of the H∞ problem fails. `id` is the assumption's number in
    /// Zhou, Doyle & Glover, *Robust and Optimal Control* (1996), §17.1 (general case):
    /// A1 (A, B2) stabilizable and (C2, A) detectable; A2 D12 full column rank and D21 full
    /// row rank; A3 `[A − jωI, B2; C1, D12]` full column rank ∀ω; A4 `[A − jωI, B1; C2, D21]`
    /// full row rank ∀ω.
    #[error("assumption {id} fails: {why}")]
    Assumption {
        /// `"A1"`, `"A2"`, `"A3"` or `"A4"` (ZDG §17.1).
        id: &'static str,
        /// What fails, with the offending mode, singular value or frequency.
        why: String,
    },
    /// No stabilizing controller achieves the requested γ (or none was found in the range).
    #[error("infeasible: {why}")]
    Infeasible {
        /// Which existence condition failed, and at which γ.
        why: String,
    },
    /// A controller was computed but its closed loop failed the a-posteriori check.
    #[error("verification failed: {why}")]
    Verification {
        /// What was checked and what was found.
        why: String,
    },
    /// Matrices or a partition have inconsistent sizes.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    Dimension {
        /// What was being checked.
        what: String,
        /// The size required.
        expected: String,
        /// The size found.
        found: String,
    },
    /// An argument is outside its allowed range.
    #[error("invalid argument {what}: {why}")]
    Argument {
        /// Which argument.
        what: String,
        /// What is wrong with it.
        why: String,
    },
    /// A case that is not implemented (named in the message).
    #[error("not implemented: {0}")]
    NotImplemented(String),
}

/// Result type of `robctl-hinf`.
pub type Result<T> = std::result::Result<T, Error>;
