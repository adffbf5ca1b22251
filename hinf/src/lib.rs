//! H∞ output-feedback synthesis for continuous- and discrete-time generalized plants: the
//! Glover–Doyle two-Riccati γ-iteration with checked standing assumptions and a verified
//! closed loop.
//!
//! - [`GeneralizedPlant`]: a `StateSpace` with its partition (`nmeas`, `ncon`).
//! - [`check_assumptions`]: the standing assumptions A1–A4 (Zhou–Doyle–Glover §17.1).
//! - [`hinfsyn`]: γ-iteration and the central controller; every result is verified on the
//!   original plant (`F_l(P, K)` stable and `‖F_l(P, K)‖∞ ≤ γ(1 + tol)`). Discrete plants
//!   get the discrete central controller of the direct formulas ([`DiscreteFormula`]).
//! - [`h2syn`]: the H2-optimal controller (two Riccatis), its H2 norm checked against the
//!   predicted optimum.
//! - [`lqr`], [`lqe`]: LQR and Kalman gains; [`dlqr`], [`dlqe`]: their discrete-time forms.
#![deny(missing_docs)]

mod assumptions;
mod augw;
mod dlqr;
mod error;
mod h2syn;
mod hinfsyn;
mod lqr;
mod plant;

pub use assumptions::{AssumptionOptions, check_assumptions};
pub use augw::{augw, mixsyn};
pub use dlqr::{DiscreteKalman, dlqe, dlqr};
pub use error::{Error, Result};
pub use h2syn::{H2Solution, h2syn};
pub use hinfsyn::{
    ControllerFormula, DiscreteFormula, GammaTrial, HinfOptions, HinfSolution, hinfsyn,
};
pub use lqr::{QuadraticGain, lqe, lqr};
pub use plant::GeneralizedPlant;
