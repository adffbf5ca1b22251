//! `quartercar`: the paper's pipeline as a command-line program.
//!
//! `quartercar reproduce [--out DIR] [--seed-road N --seed-iv N --seed-noise N] [--quick]
//! [--quiet]` (the default subcommand) runs the whole pipeline (identification, uncertainty,
//! passive / open-loop validation, μ-synthesis, reduction, closed-loop validation on the rig)
//! and writes `DIR/report.json`, `DIR/report.md`, `DIR/report.html` and the SVG figures.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use robctl_quartercar::figures::write_figures;
use robctl_quartercar::pipeline::{PipelineOptions, Seeds, run};
use robctl_quartercar::report::{
    TARGETS_PATH, compare, load_targets, to_json, write_report_with_figures,
};
use robctl_quartercar::rig::{Rig, RigConfig};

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
}

#[derive(Args, Clone)]
struct ReproduceArgs {
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Road seed.
    #[arg(long, default_value_t = 1)]
    seed_road: u64,
    /// i_v excitation seed.
    #[arg(long, default_value_t = 2)]
    seed_iv: u64,
    /// Sensor-noise seed.
    #[arg(long, default_value_t = 3)]
    seed_noise: u64,
    /// Short records (60 s instead of 300 s), for smoke tests; figures are not comparable.
    #[arg(long)]
    quick: bool,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
    /// Do not write the time series (identification.csv, closed_loop.csv: about 40 MB each).
    #[arg(long)]
    no_series: bool,
}

fn reproduce(a: &ReproduceArgs) -> Result<bool, String> {
    let rig = Rig::new(RigConfig::default()).map_err(|e| e.to_string())?;
    let opts = PipelineOptions {
        seeds: Seeds {
            road: a.seed_road,
            iv: a.seed_iv,
            noise: a.seed_noise,
        },
        seconds: if a.quick { 60.0 } else { 300.0 },
        ..PipelineOptions::default()
    };
    let quiet = a.quiet;
    let res = run(&rig, &opts, |stage| {
        if !quiet {
            eprintln!("quartercar: stage {stage} …");
        }
    })
    .map_err(|e| e.to_string())?;
    let doc = to_json(&res);
    let targets = load_targets(TARGETS_PATH).ok();
    let figures = write_figures(&a.out, &res).map_err(|e| e.to_string())?;
    write_report_with_figures(&a.out, &doc, targets.as_ref(), &figures)
        .map_err(|e| e.to_string())?;
    robctl_quartercar::export::write_outputs(&a.out, &res, !a.no_series)
        .map_err(|e| e.to_string())?;
    let mut all_met = true;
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
                    (Some(v), Some(m)) => {
                        all_met &= m;
                        println!(
                            "{id:<4} {key:<55} {v:>10.4} {band:<16} {}",
                            if m { "met" } else { "MISSED" }
                        );
                    }
                    _ => println!("{id:<4} {key:<55} {:>10} {band:<16} missing", "–"),
                }
            }
        }
        println!(
            "D-K: {}",
            doc.pointer("/synthesis/dk_stopped")
                .and_then(|v| v.as_str())
                .unwrap_or("?")
        );
        println!("wrote {}", a.out.join("report.json").display());
    }
    Ok(all_met)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let args = match &cli.command {
        Some(Command::Reproduce(a)) => a.clone(),
        None => cli.reproduce.clone(),
    };
    match reproduce(&args) {
        // Figures that miss a band are reported, not an error of the program: exit 0, but the
        // table says MISSED (cargo xtask reproduce is the acceptance gate).
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quartercar: error: {e}");
            ExitCode::FAILURE
        }
    }
}
