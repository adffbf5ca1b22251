//! The paper's pipeline (Lauwerys, Swevers & Sas, §III–V) on the simulated rig, stage by stage.
//!
//! Reference: `../shared/quartercar/TARGETS.md` (protocol, definitions and figures) and the
//! paper's §III (identification), §IV (uncertainty) and §V (validation). The stages that need
//! no controller are built here:
//!
//! 1. [`identification_experiment`]: 300 s at 1 kHz, road and `i_v` excitation at once, noise on;
//! 2. [`mimo_h1`]: H1 of `[x_a measured, i_v applied] → [a_b, a_w]` (Hann 4096, 50 %);
//! 3. [`identify_model`]: the parametric 2 × 2 fit (order 6, `s²` zeros, delay on `i_v`,
//!    first-order Padé) and the figures I2–I9;
//! 4. [`output_uncertainty`]: multiplicative output uncertainty weights and U1–U4;
//! 5. [`passive_validation`]: passive and open-loop runs, I10–I12;
//! 6. [`design_controller`]: generalized plant, μ-synthesis by D-K iteration, optimal
//!    Hankel-norm reduction and Tustin discretization, S1–S7;
//! 7. [`closed_loop_validation`]: the reduced controller on the nonlinear rig, V1–V13.

mod closed_loop;
mod comfort;
mod design;
mod experiment;
mod identify;
mod uncertainty;
mod validate;

pub use closed_loop::{
    BandDb, ClosedLoopValidation, Comparison, LinearPrediction, RigClosedLoop, SATURATION_LEVEL,
    closed_loop_on_rig, closed_loop_validation, linear_prediction,
};
pub use comfort::{ComfortPrediction, predict_comfort};
pub use design::{
    Design, DesignOptions, DesignWeights, IterateChoice, ReductionTrial, SynthesisFigures,
    design_controller, design_from_models, generalized_plant, mu_grid, rp_structure,
};
pub use experiment::{Seeds, identification_experiment};
pub use identify::{IdentFigures, Identified, ModeFigure, identify_model, mimo_h1};
pub use uncertainty::{UncertaintyFigures, UncertaintyWeights, WeightBand, output_uncertainty};
pub use validate::{PassiveValidation, passive_validation};

use std::time::Instant;

use crate::error::Result;
use crate::rig::{Noise, Rig, RigRecord};

/// Options of a whole [`run`].
#[derive(Debug, Clone, PartialEq)]
pub struct PipelineOptions {
    /// The seeds of the road, the `i_v` excitation and the sensor noise.
    pub seeds: Seeds,
    /// Length of the identification and validation records \[s\] (TARGETS.md: 300).
    pub seconds: f64,
    /// The design (weights, reduction tolerance; the sample time is the rig's).
    pub design: DesignOptions,
}

impl Default for PipelineOptions {
    /// The TARGETS.md protocol: seeds (1, 2, 3), 300 s records.
    fn default() -> Self {
        PipelineOptions {
            seeds: Seeds::default(),
            seconds: 300.0,
            design: DesignOptions::default(),
        }
    }
}

/// Everything [`run`] produced, with the wall-clock time of each stage.
#[derive(Debug, Clone)]
pub struct PipelineResult {
    /// The options of the run.
    pub options: PipelineOptions,
    /// Stage 1: the identification record of the rig (all signals, 1 kHz).
    pub identification_record: RigRecord,
    /// Stages 2–3: the H1 estimate, the fitted model and I1–I9.
    pub identified: Identified,
    /// Stage 4: the weights and U1–U4.
    pub uncertainty: UncertaintyWeights,
    /// Stage 5: passive / open-loop validation, I10–I12.
    pub validation: PassiveValidation,
    /// Stage 6: the controller design, S1–S7.
    pub design: Design,
    /// Stage 7: the closed loop on the rig, V1–V13.
    pub closed_loop: ClosedLoopValidation,
    /// `(stage name, seconds)` in the order run.
    pub stage_seconds: Vec<(String, f64)>,
}

/// Runs stages 1–7 on `rig`; `progress(stage)` is called before each stage starts.
///
/// # Errors
/// The first stage error: an invalid duration, a rig, identification or synthesis failure
/// (see each stage's `# Errors`). A D-K iteration that does not reach μ < 1 is not an
/// error: its best controller is validated and the figures say so.
///
/// # Example
/// ```no_run
/// // no_run: a 60 s run takes a few seconds in release, too long for a debug doctest.
/// use robctl_quartercar::pipeline::{run, PipelineOptions};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rig = Rig::new(RigConfig::default())?;
/// let opts = PipelineOptions { seconds: 60.0, ..PipelineOptions::default() };
/// let res = run(&rig, &opts, |_| {})?;
/// assert!(res.identified.figures.delay_ms > 0.0);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn run(
    rig: &Rig,
    opts: &PipelineOptions,
    mut progress: impl FnMut(&str),
) -> Result<PipelineResult> {
    let mut stage_seconds = Vec::new();
    let mut timed = |name: &str, t0: Instant| {
        stage_seconds.push((name.to_string(), t0.elapsed().as_secs_f64()))
    };

    progress("experiment");
    let t0 = Instant::now();
    let rec = identification_experiment(rig, opts.seconds, &opts.seeds)?;
    timed("experiment", t0);

    progress("h1");
    let t0 = Instant::now();
    let est = mimo_h1(&rec)?;
    timed("h1", t0);

    progress("fit");
    let t0 = Instant::now();
    let identified = identify_model(est)?;
    timed("fit", t0);

    progress("uncertainty");
    let t0 = Instant::now();
    let uncertainty = output_uncertainty(&identified)?;
    timed("uncertainty", t0);

    progress("validation");
    let t0 = Instant::now();
    let validation = passive_validation(
        rig,
        opts.seconds,
        opts.seeds.road,
        Noise::Seeded(opts.seeds.noise),
    )?;
    timed("validation", t0);

    progress("synthesis");
    let t0 = Instant::now();
    // The controller runs at the rig's sample rate, whatever the options say.
    let design_opts = opts.design.at_rate_of(rig);
    let design = design_controller(&identified, &uncertainty, &design_opts)?;
    timed("synthesis", t0);

    progress("closed_loop");
    let t0 = Instant::now();
    let closed_loop = closed_loop_validation(
        rig,
        opts.seconds,
        opts.seeds.road,
        Noise::Seeded(opts.seeds.noise),
        &design.k_discrete,
        &design.k_reduced,
        &identified.fit.model,
        &validation,
    )?;
    timed("closed_loop", t0);

    Ok(PipelineResult {
        options: opts.clone(),
        identification_record: rec,
        identified,
        uncertainty,
        validation,
        design,
        closed_loop,
        stage_seconds,
    })
}
