//! Structured singular value μ_Δ(M): a D-scaled upper bound with its scaling, a power-iteration
//! lower bound with the destabilizing perturbation Δ (det(I − MΔ) = 0), both certified by
//! direct evaluation, frequency sweeps, robust stability margins with the destabilizing
//! perturbation ([`robstab()`]), and μ-synthesis by D-K iteration ([`musyn()`]).
#![deny(missing_docs)]

mod error;
pub use error::{Error, Result};

pub mod dscale;
pub mod lower;
pub mod mussv;
pub mod musyn;
pub mod robstab;
pub mod structure;
pub mod sweep;
pub mod upper;

pub use dscale::{DScaleOptions, DScales, block_scalings, fit_dscales, scale_plant, scaled_bound};
pub use lower::{MuLower, mu_lower};
pub use mussv::{MuBounds, mussv};
pub use mussv::{MussvOptions, mussv_with};
pub use musyn::{DkIteration, Musyn, MusynOptions, musyn};
pub use num_complex::Complex64;
pub use robstab::{RobustStability, WorstPerturbation, robstab};
pub use structure::{Block, BlockStructure};
pub use sweep::MuPeak;
pub use sweep::{MuSweep, mu_sweep, mu_sweep_frd};
pub use upper::{MuUpper, mu_upper};
