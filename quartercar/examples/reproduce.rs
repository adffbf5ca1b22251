//! The paper's whole chain in one page: identify the rig, estimate the uncertainty, design a
//! μ controller by D-K iteration, reduce it, and validate it on the nonlinear rig.
//!
//! `cargo run --release -p robctl-quartercar --example reproduce [road iv noise]`
//!
//! Each call is one stage of `robctl_quartercar::pipeline`; swap any of them for your own
//! (a real rig's CSV for the experiment, other weights for the design).

use robctl_quartercar::pipeline::{
    DesignOptions, Seeds, closed_loop_validation, design_controller, identification_experiment,
    identify_model, mimo_h1, output_uncertainty, passive_validation,
};
use robctl_quartercar::rig::{Noise, Rig, RigConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let s: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let seeds = match s[..] {
        [road, iv, noise] => Seeds { road, iv, noise },
        _ => Seeds::default(),
    };
    let seconds = 300.0;
    let rig = Rig::new(RigConfig::default())?;

    // §III: excite road and valve at once, H1 of [x_a, i_v] → [a_b, a_w], parametric fit.
    let record = identification_experiment(&rig, seconds, &seeds)?;
    let id = identify_model(mimo_h1(&record)?)?;
    let f = &id.figures;
    println!(
        "identified: delay {:.2} ms, body mode {:?}",
        f.delay_ms, f.body_mode
    );

    // §IV: multiplicative output uncertainty from the FRF residuals, fitted weights.
    let unc = output_uncertainty(&id)?;
    println!(
        "uncertainty weights: orders {} and {}",
        unc.weights[0].order, unc.weights[1].order
    );

    // §IV–V: generalized plant (Wr, Wu, Wp, uncertainty), D-K iteration, Hankel reduction.
    let opts = DesignOptions::default().at_rate_of(&rig);
    let design = design_controller(&id, &unc, &opts)?;
    for h in &design.figures.history {
        println!(
            "D-K iteration {}: γ {:.4}, peak μ {:.4}, D orders {:?}, K order {}",
            h.iteration, h.gamma, h.mu_peak, h.d_orders, h.k_order
        );
    }
    let sf = &design.figures;
    println!(
        "controller: order {} → {} (μ {:.3} → {:.3})",
        sf.k_order_full, sf.k_order_reduced, sf.mu_best, sf.mu_reduced
    );

    // §V: passive, open-loop and controlled runs on the same road; H1 road → a_b.
    let noise = Noise::Seeded(seeds.noise);
    let reference = passive_validation(&rig, seconds, seeds.road, noise)?;
    let v = closed_loop_validation(
        &rig,
        seconds,
        seeds.road,
        noise,
        &design.k_discrete,
        &design.k_reduced,
        &id.fit.model,
        &reference,
    )?;
    println!(
        "body acceleration 1–5 Hz: {:.1} dB below open loop, {:.1} dB below passive; \
         RMS −{:.0} % vs open loop; i_v saturated {:.2} % of the time",
        v.vs_open_loop.atten_1_5hz.mean,
        v.vs_passive.atten_1_5hz.mean,
        100.0 * v.rms_reduction_vs_open_loop,
        100.0 * v.saturation_fraction
    );
    Ok(())
}
