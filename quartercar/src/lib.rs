//! The quarter-car active suspension of Lauwerys, Swevers & Sas, reproduced end to end on a
//! simulated nonlinear rig: the rig itself (`rig`), and each stage of the paper's pipeline as a
//! function.
#![deny(missing_docs)]

mod error;
pub use error::{Error, Result};

// Work package `quartercar-rig`: the simulator of ../shared/quartercar/RIG.md.
pub mod rig;

// Work package `pipeline`: the stages of the paper's pipeline and the report.
pub mod export;
pub mod pipeline;
pub mod report;

// The SVG figures of a pipeline run (plotters).
pub mod figures;
