//! `quartercar`: the paper's pipeline as a command-line program, whole or piece by piece.
//!
//! * `quartercar reproduce [--out DIR] [--seed-road N --seed-iv N --seed-noise N] [--quick]`
//!   (the default subcommand) runs the whole pipeline (identification, uncertainty,
//!   passive / open-loop validation, μ-synthesis, reduction, closed-loop validation on the rig)
//!   and writes `DIR/report.json`, `DIR/report.md`, `DIR/report.html` and the SVG figures.
//! * `quartercar simulate --out DIR [--seconds S] [--seed-…]`: the identification experiment
//!   on the rig, written as `DIR/identification.csv`.
//! * `quartercar identify --data FILE.csv --out DIR [--fs HZ]`: H1, the parametric fit and the
//!   uncertainty weights from a record CSV (a real rig's log or `simulate`'s file); writes
//!   `DIR/models.json` (`G`, `W_ab`, `W_aw`) and `DIR/identification.json`.
//! * `quartercar design --model DIR/models.json --out DIR`: μ-synthesis, reduction and
//!   discretization from those models; writes `DIR/models.json` with the controllers and
//!   `DIR/synthesis.json`.
//! * `quartercar validate --controller DIR/models.json --out DIR [--seconds S] [--seed-…]`:
//!   the passive / open-loop runs and `K_discrete` on the rig (and the linear prediction if
//!   `G` and `K_reduced` are in the file); writes `DIR/validation.json`.
//!
//! Every subcommand takes `--rig FILE` (a rig TOML instead of the shipped one) and `--quiet`.
//! Every failure is one line `quartercar: error: …` on stderr and exit code 1.
//!
//! Progress goes to stderr, never stdout (other tools read stdout): on a terminal, a spinner
//! naming the current stage and its elapsed time; otherwise `reproduce` writes one line
//! `quartercar: stage NAME …` per stage and the other subcommands nothing. `--quiet` silences
//! both.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use robctl_quartercar::export::{
    design_models, identified_models, models_document, read_model, read_models_file, write_json,
};
use robctl_quartercar::figures::write_figures;
use robctl_quartercar::pipeline::{
    DesignOptions, PipelineOptions, Seeds, SynthesisFigures, closed_loop_on_rig,
    design_from_models, identification_experiment, identify_model, linear_prediction, mimo_h1,
    output_uncertainty, passive_validation, run,
};
use robctl_quartercar::report::{
    TARGETS_PATH, compare, identification_json, load_targets, synthesis_json, to_json,
    validation_json, write_report_with_figures,
};
use robctl_quartercar::rig::{Noise, Rig, RigConfig, read_record_csv};
use robctl_quartercar::{Error, Result};
use serde_json::{Map, Value};

#[derive(Parser)]
#[command(
    name = "quartercar",
    about = "Quarter-car active suspension: the paper's pipeline on the simulated rig"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    reproduce: ReproduceArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Run the pipeline and write report.json / report.md / report.html and the figures (the
    /// default).
    Reproduce(ReproduceArgs),
    /// Run the identification experiment on the rig and write DIR/identification.csv.
    Simulate(SimulateArgs),
    /// Identify G and the uncertainty weights from a record CSV; write DIR/models.json and
    /// DIR/identification.json.
    Identify(IdentifyArgs),
    /// Design the μ controller from G, W_ab, W_aw of a models.json; write DIR/models.json
    /// with the controllers and DIR/synthesis.json.
    Design(DesignArgs),
    /// Run K_discrete of a models.json on the rig; write DIR/validation.json.
    Validate(ValidateArgs),
}

/// Options every subcommand takes.
#[derive(Args, Clone)]
struct Common {
    /// Rig parameters (TOML, the format of the shipped rig.toml) instead of the shipped rig.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args, Clone)]
struct SeedArgs {
    /// Road seed.
    #[arg(long, default_value_t = 1)]
    seed_road: u64,
    /// i_v excitation seed.
    #[arg(long, default_value_t = 2)]
    seed_iv: u64,
    /// Sensor-noise seed.
    #[arg(long, default_value_t = 3)]
    seed_noise: u64,
}

impl SeedArgs {
    fn seeds(&self) -> Seeds {
        Seeds {
            road: self.seed_road,
            iv: self.seed_iv,
            noise: self.seed_noise,
        }
    }
}

#[derive(Args, Clone)]
struct ReproduceArgs {
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    seeds: SeedArgs,
    /// Short records (60 s instead of 300 s), for smoke tests; figures are not comparable.
    #[arg(long)]
    quick: bool,
    /// Do not write the time series (identification.csv, closed_loop.csv: about 40 MB each).
    #[arg(long)]
    no_series: bool,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Clone)]
struct SimulateArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Record length, in seconds.
    #[arg(long, default_value_t = 300.0)]
    seconds: f64,
    #[command(flatten)]
    seeds: SeedArgs,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Clone)]
struct IdentifyArgs {
    /// The record CSV (header naming t, x_a or x_a_measured, i_v, a_b, a_w).
    #[arg(long, value_name = "FILE.csv")]
    data: PathBuf,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Sample rate in Hz (default: from the t column).
    #[arg(long, value_name = "HZ")]
    fs: Option<f64>,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Clone)]
struct DesignArgs {
    /// A models.json with G, W_ab and W_aw (as written by `identify`).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Clone)]
struct ValidateArgs {
    /// A models.json with K_discrete (and G, K_reduced for the linear prediction).
    #[arg(long, value_name = "FILE")]
    controller: PathBuf,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Length of each validation record, in seconds.
    #[arg(long, default_value_t = 300.0)]
    seconds: f64,
    #[command(flatten)]
    seeds: SeedArgs,
    #[command(flatten)]
    common: Common,
}

/// Progress on stderr: a spinner on a terminal, else (if `lines`) one line per stage, and
/// nothing with `--quiet`. The spinner is cleared when the value is dropped, so an error
/// message or the stdout summary never lands in its line.
struct Progress {
    bar: Option<ProgressBar>,
    lines: bool,
}

impl Progress {
    /// `quiet`: nothing at all; `lines`: the plain per-stage lines when stderr is not a
    /// terminal.
    fn new(quiet: bool, lines: bool) -> Self {
        if quiet {
            return Progress {
                bar: None,
                lines: false,
            };
        }
        if !std::io::stderr().is_terminal() {
            return Progress { bar: None, lines };
        }
        let bar = ProgressBar::new_spinner();
        // The template is a constant; should it ever fail to parse, the default spinner
        // (message only) is still progress.
        if let Ok(style) = ProgressStyle::with_template("{spinner} quartercar: {msg} [{elapsed}]") {
            bar.set_style(style);
        }
        // 10 redraws a second: smooth, and nothing next to the seconds-long stages.
        bar.enable_steady_tick(Duration::from_millis(100));
        Progress {
            bar: Some(bar),
            lines: false,
        }
    }

    /// Stage `name` starts: the spinner's message and elapsed time restart.
    fn stage(&self, name: &str) {
        if let Some(bar) = &self.bar {
            // Elapsed first: set_message redraws, which would show the old stage's time.
            bar.reset_elapsed();
            bar.set_message(format!("stage {name}"));
        } else if self.lines {
            eprintln!("quartercar: stage {name} …");
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The rig of `--rig`, or the shipped one.
fn load_rig(c: &Common) -> Result<Rig> {
    let cfg = match &c.rig {
        Some(p) => RigConfig::from_file(p)?,
        None => RigConfig::default(),
    };
    Rig::new(cfg)
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })
}

/// Prints the rows of the acceptance table whose key is in `doc` (the shipped targets; the
/// table is skipped if they cannot be read).
fn print_targets(doc: &Value) {
    let Ok(t) = load_targets(TARGETS_PATH) else {
        return;
    };
    for (id, key, val, lo, hi, met) in compare(doc, &t) {
        let band = format!(
            "[{}, {}]",
            lo.map_or("-∞".into(), |x| x.to_string()),
            hi.map_or("∞".into(), |x| x.to_string())
        );
        if let (Some(v), Some(m)) = (val, met) {
            println!(
                "{id:<4} {key:<55} {v:>10.4} {band:<16} {}",
                if m { "met" } else { "MISSED" }
            );
        }
    }
}

/// Model `name` of a models.json's `models` object read from `path`.
fn model(models: &Map<String, Value>, name: &str, path: &Path) -> Result<robctl_lti::StateSpace> {
    match models.get(name) {
        Some(v) => read_model(v),
        None => Err(Error::Config {
            path: path.display().to_string(),
            why: format!("no model {name:?}"),
        }),
    }
}

fn reproduce(a: &ReproduceArgs) -> Result<()> {
    let rig = load_rig(&a.common)?;
    let opts = PipelineOptions {
        seeds: a.seeds.seeds(),
        seconds: if a.quick { 60.0 } else { 300.0 },
        ..PipelineOptions::default()
    };
    let quiet = a.common.quiet;
    let progress = Progress::new(quiet, true);
    let res = run(&rig, &opts, |stage| progress.stage(stage))?;
    let doc = to_json(&res);
    let targets = load_targets(TARGETS_PATH).ok();
    // The writing steps get the spinner only: the plain lines stay those of the pipeline.
    let step = |name: &str| {
        if progress.bar.is_some() {
            progress.stage(name);
        }
    };
    step("figures");
    let figures = write_figures(&a.out, rig.config(), &res)?;
    write_report_with_figures(&a.out, &doc, targets.as_ref(), &figures)?;
    step("outputs");
    robctl_quartercar::export::write_outputs(&a.out, &res, !a.no_series)?;
    drop(progress);
    // Figures that miss a band are reported, not an error of the program: exit 0, but the
    // table says MISSED (cargo xtask reproduce is the acceptance gate).
    if !quiet {
        for (name, s) in &res.stage_seconds {
            println!("stage {name:<12} {s:8.2} s");
        }
        if let Some(t) = &targets {
            for (id, key, val, lo, hi, met) in compare(&doc, t) {
                let band = format!(
                    "[{}, {}]",
                    lo.map_or("-∞".into(), |x| x.to_string()),
                    hi.map_or("∞".into(), |x| x.to_string())
                );
                match (val, met) {
                    (Some(v), Some(m)) => println!(
                        "{id:<4} {key:<55} {v:>10.4} {band:<16} {}",
                        if m { "met" } else { "MISSED" }
                    ),
                    _ => println!("{id:<4} {key:<55} {:>10} {band:<16} missing", "–"),
                }
            }
        }
        print_dk(&res.design.figures);
        println!("wrote {}", a.out.join("report.json").display());
    }
    Ok(())
}

/// The D-K history, why it stopped, and which iterate's controller is used (stdout).
fn print_dk(f: &SynthesisFigures) {
    println!(
        "D-K iteration (generalized plant of order {}):",
        f.plant_order
    );
    for (h, c) in f.history.iter().zip(&f.iterates) {
        let pred = c.prediction.map_or(String::new(), |p| {
            format!(
                "; predicted RMS a_b −{:.1} %, i_v saturated {:.2} %",
                100.0 * p.rms_reduction,
                100.0 * p.saturation
            )
        });
        println!(
            "  iteration {:>2}: γ = {:.4}, μ peak = {:.4} (lower {:.4}) at {:.2} Hz, \
             D orders {:?}, K order {}{pred}",
            h.iteration,
            h.gamma,
            h.mu_peak,
            h.mu_lower_peak,
            h.mu_peak_freq / (2.0 * std::f64::consts::PI),
            h.d_orders,
            h.k_order
        );
    }
    println!("D-K: {}", f.stopped);
    println!(
        "using iteration {} (μ {:.4}; the best μ, {:.4}, is iteration {}), reduced {} → {} states",
        f.chosen_iteration,
        f.mu_chosen,
        f.mu_best,
        f.best_iteration,
        f.k_order_full,
        f.k_order_reduced
    );
}

fn simulate(a: &SimulateArgs) -> Result<()> {
    let rig = load_rig(&a.common)?;
    let progress = Progress::new(a.common.quiet, false);
    progress.stage("experiment");
    let rec = identification_experiment(&rig, a.seconds, &a.seeds.seeds())?;
    create_dir(&a.out)?;
    let path = a.out.join("identification.csv");
    progress.stage("csv");
    rec.write_csv(&path)?;
    drop(progress);
    if !a.common.quiet {
        println!(
            "{} samples at {} Hz, {:.2} % saturated; wrote {}",
            rec.len(),
            rec.fs,
            100.0 * rec.saturation_fraction(),
            path.display()
        );
    }
    Ok(())
}

fn identify(a: &IdentifyArgs) -> Result<()> {
    // The rig is not used, but a bad --rig is reported like everywhere else.
    load_rig(&a.common)?;
    let progress = Progress::new(a.common.quiet, false);
    progress.stage("read csv");
    let rec = read_record_csv(&a.data, a.fs)?;
    progress.stage("h1");
    let est = mimo_h1(&rec)?;
    progress.stage("fit");
    let id = identify_model(est)?;
    progress.stage("uncertainty");
    let unc = output_uncertainty(&id)?;
    drop(progress);
    create_dir(&a.out)?;
    let models = identified_models(&id.fit.model, &unc.weights[0].sys, &unc.weights[1].sys);
    write_json(&a.out.join("models.json"), &models_document(models))?;
    let doc = identification_json(&id, &unc);
    write_json(&a.out.join("identification.json"), &doc)?;
    if !a.common.quiet {
        println!(
            "{} samples at {} Hz from {}",
            rec.len(),
            rec.fs,
            a.data.display()
        );
        print_targets(&doc);
        println!("wrote {}", a.out.join("models.json").display());
    }
    Ok(())
}

fn design(a: &DesignArgs) -> Result<()> {
    let rig = load_rig(&a.common)?;
    let models = read_models_file(&a.model)?;
    let g = model(&models, "G", &a.model)?;
    let w_ab = model(&models, "W_ab", &a.model)?;
    let w_aw = model(&models, "W_aw", &a.model)?;
    // The controller runs at the rig's sample rate.
    let opts = DesignOptions::default().at_rate_of(&rig);
    let progress = Progress::new(a.common.quiet, false);
    progress.stage("synthesis");
    let d = design_from_models(&g, &w_ab, &w_aw, &opts)?;
    drop(progress);
    create_dir(&a.out)?;
    let mut out = identified_models(&g, &w_ab, &w_aw);
    out.extend(design_models(&opts.weights, &d)?);
    write_json(&a.out.join("models.json"), &models_document(out))?;
    let doc = synthesis_json(&d.figures);
    write_json(&a.out.join("synthesis.json"), &doc)?;
    if !a.common.quiet {
        print_dk(&d.figures);
        print_targets(&doc);
        println!("wrote {}", a.out.join("models.json").display());
    }
    Ok(())
}

fn validate(a: &ValidateArgs) -> Result<()> {
    let rig = load_rig(&a.common)?;
    let models = read_models_file(&a.controller)?;
    let k_discrete = model(&models, "K_discrete", &a.controller)?;
    // The linear prediction needs the model and the continuous controller; without them the
    // rig figures are still computed.
    let linear_models = match (models.get("G"), models.get("K_reduced")) {
        (Some(g), Some(k)) => Some((read_model(g)?, read_model(k)?)),
        _ => None,
    };
    let seeds = a.seeds.seeds();
    let progress = Progress::new(a.common.quiet, false);
    progress.stage("validation");
    let pv = passive_validation(&rig, a.seconds, seeds.road, Noise::Seeded(seeds.noise))?;
    progress.stage("closed_loop");
    let cl = closed_loop_on_rig(
        &rig,
        a.seconds,
        seeds.road,
        Noise::Seeded(seeds.noise),
        &k_discrete,
        &pv,
    )?;
    let lin = match &linear_models {
        Some((g, k)) => {
            progress.stage("linear prediction");
            Some(linear_prediction(g, k, &cl)?)
        }
        None => None,
    };
    drop(progress);
    create_dir(&a.out)?;
    let doc = validation_json(&pv, &cl, lin.as_ref());
    write_json(&a.out.join("validation.json"), &doc)?;
    if !a.common.quiet {
        print_targets(&doc);
        if lin.is_none() {
            println!(
                "no G / K_reduced in {}: linear prediction skipped",
                a.controller.display()
            );
        }
        println!("wrote {}", a.out.join("validation.json").display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line, like every other failure (clap's own text has a usage block).
            // Its first paragraph (the message and any listed arguments) joined on one line.
            let text = e.to_string();
            let msg: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.is_empty())
                .collect();
            eprintln!(
                "quartercar: error: {} (see quartercar --help)",
                msg.join(" ").trim_start_matches("error: ")
            );
            return ExitCode::FAILURE;
        }
    };
    let result = match &cli.command {
        Some(Command::Reproduce(a)) => reproduce(a),
        None => reproduce(&cli.reproduce),
        Some(Command::Simulate(a)) => simulate(a),
        Some(Command::Identify(a)) => identify(a),
        Some(Command::Design(a)) => design(a),
        Some(Command::Validate(a)) => validate(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quartercar: error: {e}");
            ExitCode::FAILURE
        }
    }
}
