//! The one error type of `robctl-mu`.

/// Everything that can go wrong in `robctl-mu`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error of the underlying LTI layer (e.g. from a frequency response).
    #[error(transparent)]
    Lti(#[from] robctl_lti::Error),
    /// The block structure itself is invalid (empty, a zero-sized block, ...).
    #[error("invalid block structure: {why}")]
    Structure {
        /// What is wrong with it.
        why: String,
    },
    /// A matrix does not fit the block structure.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    Dimension {
        /// What was being checked.
        what: String,
        /// The size required.
        expected: String,
        /// The size found.
        found: String,
    },
    /// An argument is outside its allowed range (non-finite entries, bad options).
    #[error("invalid argument {what}: {why}")]
    Argument {
        /// Which argument.
        what: String,
        /// What is wrong with it.
        why: String,
    },
    /// A K-step failure of the D-K iteration (H∞ synthesis: assumptions, infeasible γ, ...).
    #[error("K-step (H∞ synthesis): {0}")]
    Hinf(#[from] robctl_hinf::Error),
    /// A D-step failure of the D-K iteration (the magnitude fit of a scaling).
    #[error("D-step (scaling fit): {0}")]
    Sysid(#[from] robctl_sysid::Error),
    /// A case this crate does not handle yet, named.
    #[error("not implemented: {0}")]
    NotImplemented(String),
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
