//! The one error type of `robctl-quartercar`.

/// Everything that can go wrong in `robctl-quartercar`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error of the LTI layer.
    #[error(transparent)]
    Lti(#[from] robctl_lti::Error),
    /// An error of the identification layer.
    #[error(transparent)]
    Sysid(#[from] robctl_sysid::Error),
    /// An error of the H∞ layer (the generalized plant's partition).
    #[error(transparent)]
    Hinf(#[from] robctl_hinf::Error),
    /// An error of the μ layer (D-K iteration, μ sweeps).
    #[error(transparent)]
    Mu(#[from] robctl_mu::Error),
    /// An error of the model-reduction layer.
    #[error(transparent)]
    Reduce(#[from] robctl_reduce::Error),
    /// A configuration (rig TOML) value is missing or invalid.
    #[error("configuration {path}: {why}")]
    Config {
        /// The file or key.
        path: String,
        /// What is wrong.
        why: String,
    },
    /// An argument is outside its allowed range.
    #[error("invalid argument {what}: {why}")]
    Argument {
        /// Which argument.
        what: String,
        /// What is wrong with it.
        why: String,
    },
    /// A figure could not be drawn (plotters' error, or inconsistent data).
    #[error("figure {figure}: {why}")]
    Figure {
        /// The figure's file name.
        figure: String,
        /// What went wrong.
        why: String,
    },
    /// A data file (a record CSV) has a bad header or row.
    #[error("{path}:{line}: {why}")]
    Data {
        /// The file.
        path: String,
        /// The 1-based line number (1 is the header).
        line: usize,
        /// What is wrong, naming the column.
        why: String,
    },
    /// An I/O error, with the path involved.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Convenient alias used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
