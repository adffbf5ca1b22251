//! The pipeline's report: `report.json` (every figure under the key path of
//! `../shared/quartercar/targets.json`, plus `seed` and `stage_seconds`) and a short
//! `report.md` (each figure, its accepted band, met or missed; links to the SVG figures of
//! [`crate::figures`] when given) and the same as a self-contained `report.html`. All are
//! written atomically:
//! to a temporary file in the same folder, then renamed over the old one, so an existing report
//! is never half-overwritten.
//!
//! A figure that could not be computed (NaN, ∞) is absent from the JSON, never filled with a
//! placeholder.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value, json};

use crate::error::{Error, Result};
use crate::pipeline::{
    Comparison, Identified, LinearPrediction, ModeFigure, PassiveValidation, PipelineResult,
    RigClosedLoop, SynthesisFigures, UncertaintyWeights, WeightBand,
};

/// The shipped acceptance targets (`../shared/quartercar/targets.json` from this crate).
pub const TARGETS_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/quartercar/targets.json"
);

/// Sets `root[a][b][c] = v` for the dotted `path` "a.b.c", creating objects on the way.
fn set(root: &mut Value, path: &str, v: Value) {
    let mut cur = root;
    let mut parts = path.split('.').peekable();
    while let Some(p) = parts.next() {
        if !cur.is_object() {
            *cur = Value::Object(Map::new());
        }
        let Value::Object(map) = cur else { return };
        if parts.peek().is_none() {
            map.insert(p.to_string(), v);
            return;
        }
        cur = map
            .entry(p.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
    }
}

/// The value at the dotted `path`, if present.
///
/// # Example
/// ```
/// let v = serde_json::json!({"a": {"b": 2.5}});
/// assert_eq!(robctl_quartercar::report::lookup(&v, "a.b").and_then(|x| x.as_f64()), Some(2.5));
/// assert!(robctl_quartercar::report::lookup(&v, "a.c").is_none());
/// ```
pub fn lookup<'a>(root: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(root, |cur, p| cur.get(p))
}

/// Inserts a finite number; NaN/∞ (a figure that could not be computed) is left out.
fn set_num(root: &mut Value, path: &str, x: f64) {
    if x.is_finite() {
        set(root, path, json!(x));
    }
}

fn set_mode(root: &mut Value, path: &str, m: &Option<ModeFigure>) {
    if let Some(m) = m {
        set_num(root, &format!("{path}.f_hz"), m.f_hz);
        set_num(root, &format!("{path}.zeta"), m.zeta);
    }
}

fn set_band(root: &mut Value, path: &str, b: &Option<WeightBand>) {
    if let Some(b) = b {
        set_num(root, &format!("{path}.below_0db_lo_hz"), b.below_0db_lo_hz);
        set_num(root, &format!("{path}.below_0db_hi_hz"), b.below_0db_hi_hz);
        set_num(root, &format!("{path}.zero_peak_db"), b.zero_peak_db);
        set_num(root, &format!("{path}.zero_peak_hz"), b.zero_peak_hz);
        set_num(root, &format!("{path}.at_0_5hz_db"), b.at_0_5hz_db);
        set_num(
            root,
            &format!("{path}.above_70hz_min_db"),
            b.above_70hz_min_db,
        );
    }
}

fn set_identified(doc: &mut Value, id: &Identified) {
    let f = &id.figures;
    set(doc, "identification.h1_blocks", json!(f.h1_blocks));
    set_num(doc, "identification.delay_ms", f.delay_ms);
    set_mode(doc, "identification.body_mode", &f.body_mode);
    set_mode(doc, "identification.wheel_hop_mode", &f.wheel_hop_mode);
    set_mode(doc, "identification.bushing_mode", &f.bushing_mode);
    set_mode(doc, "identification.iv_ab_zero", &f.iv_ab_zero);
    for (i, out) in ["ab", "aw"].iter().enumerate() {
        for (j, inp) in ["xa", "iv"].iter().enumerate() {
            set_num(
                doc,
                &format!("identification.median_rel_err.{inp}_{out}"),
                f.median_rel_err[i][j],
            );
        }
    }
    let rep = &id.fit.report;
    set_num(doc, "identification.fit.cost", rep.cost);
    set_num(
        doc,
        "identification.fit.realization_error",
        rep.realization_error,
    );
    set(
        doc,
        "identification.fit.model_states",
        json!(id.fit.model.nx()),
    );
}

fn set_uncertainty(doc: &mut Value, u: &UncertaintyWeights) {
    set_band(doc, "uncertainty.a_b", &u.figures.a_b);
    set_band(doc, "uncertainty.a_w", &u.figures.a_w);
    for (i, name) in ["a_b", "a_w"].iter().enumerate() {
        set(
            doc,
            &format!("uncertainty.{name}.order"),
            json!(u.weights[i].order),
        );
        set_num(
            doc,
            &format!("uncertainty.{name}.frac_under"),
            u.figures.frac_under[i],
        );
        set_num(
            doc,
            &format!("uncertainty.{name}.max_err_db"),
            u.weights[i].max_err_db,
        );
    }
}

/// The identification figures (I1–I9 and the fit) and the weights' figures (U1–U4) of the
/// stand-alone `identify` step, under the same keys as in `report.json`
/// (`identification.*`, `uncertainty.*`).
///
/// # Example
/// ```no_run
/// // no_run: needs a record long enough for a good fit (seconds in release).
/// use robctl_quartercar::pipeline::*;
/// use robctl_quartercar::report::{identification_json, lookup};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let rec = identification_experiment(&Rig::new(RigConfig::default())?, 60.0,
///                                     &Seeds::default())?;
/// let id = identify_model(mimo_h1(&rec)?)?;
/// let doc = identification_json(&id, &output_uncertainty(&id)?);
/// assert!(lookup(&doc, "identification.delay_ms").is_some());
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn identification_json(id: &Identified, unc: &UncertaintyWeights) -> Value {
    let mut doc = json!({ "schema": "quartercar-identification/1" });
    set_identified(&mut doc, id);
    set_uncertainty(&mut doc, unc);
    doc
}

/// The synthesis figures (S1–S7, the D-K history, the reductions tried) of the stand-alone
/// `design` step, under the same keys as in `report.json` (`synthesis.*`).
///
/// # Example
/// ```no_run
/// // no_run: a D-K iteration takes seconds in release.
/// use robctl_quartercar::pipeline::*;
/// # fn get() -> Design { unimplemented!() }
/// let d: Design = get();
/// let doc = robctl_quartercar::report::synthesis_json(&d.figures);
/// assert!(doc["synthesis"]["dk_history"].is_array());
/// ```
pub fn synthesis_json(f: &SynthesisFigures) -> Value {
    let mut doc = json!({ "schema": "quartercar-synthesis/1" });
    set_synthesis(&mut doc, f);
    doc
}

/// The validation figures of the stand-alone `validate` step under the `report.json` keys
/// (`validation.*`, `identification.passive_optimum_c` and the passive sweep): the passive /
/// open-loop runs `pv`, the controller on the rig `cl` and, when the model and the continuous
/// controller were at hand, the linear prediction `lin` (V12, V13; absent otherwise).
///
/// # Example
/// ```no_run
/// // no_run: needs the closed loop on the rig (seconds in release).
/// use robctl_quartercar::pipeline::*;
/// # fn get() -> (PassiveValidation, RigClosedLoop) { unimplemented!() }
/// let (pv, cl) = get();
/// let doc = robctl_quartercar::report::validation_json(&pv, &cl, None);
/// assert!(doc["validation"]["linear_closed_loop_stable"].is_null());
/// ```
pub fn validation_json(
    pv: &PassiveValidation,
    cl: &RigClosedLoop,
    lin: Option<&LinearPrediction>,
) -> Value {
    let mut doc = json!({ "schema": "quartercar-validation/1" });
    set_passive(&mut doc, pv);
    set_comparison(&mut doc, "validation.vs_open_loop", &cl.vs_open_loop);
    set_comparison(&mut doc, "validation.vs_passive", &cl.vs_passive);
    set_rig_loop(
        &mut doc,
        cl.rms_closed_loop,
        cl.rms_reduction_vs_open_loop,
        cl.rms_reduction_vs_passive,
        cl.saturation_fraction,
    );
    if let Some(l) = lin {
        set_linear(
            &mut doc,
            l.linear_atten_1_5hz_mean_db,
            l.linear_minus_nonlinear_1_5hz_db,
            l.linear_amp_20_100hz_db,
            l.linear_closed_loop_stable,
        );
    }
    doc
}

/// The `report.json` document of a pipeline run.
///
/// # Example
/// ```no_run
/// // no_run: needs a pipeline run (seconds in release).
/// use robctl_quartercar::{pipeline::{run, PipelineOptions}, report::{lookup, to_json}};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let res = run(&Rig::new(RigConfig::default())?, &PipelineOptions::default(), |_| {})?;
/// let doc = to_json(&res);
/// assert_eq!(lookup(&doc, "identification.h1_blocks").and_then(|v| v.as_u64()), Some(145));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn to_json(res: &PipelineResult) -> Value {
    let mut doc = json!({
        "schema": "quartercar-report/1",
        "seed": {
            "road": res.options.seeds.road,
            "iv": res.options.seeds.iv,
            "noise": res.options.seeds.noise,
        },
        "record_seconds": res.options.seconds,
    });
    let st: Map<String, Value> = res
        .stage_seconds
        .iter()
        .map(|(k, v)| (k.clone(), json!(v)))
        .collect();
    set(&mut doc, "stage_seconds", Value::Object(st));
    set_identified(&mut doc, &res.identified);
    set_passive(&mut doc, &res.validation);
    set_uncertainty(&mut doc, &res.uncertainty);
    set_synthesis(&mut doc, &res.design.figures);
    set_closed_loop(&mut doc, res);
    doc
}

fn set_synthesis(doc: &mut Value, f: &SynthesisFigures) {
    set(doc, "synthesis.plant_order", json!(f.plant_order));
    set_num(doc, "synthesis.mu_iter0", f.mu_iter0);
    set_num(doc, "synthesis.mu_best", f.mu_best);
    set(doc, "synthesis.best_iteration", json!(f.best_iteration));
    set(doc, "synthesis.chosen_iteration", json!(f.chosen_iteration));
    set_num(doc, "synthesis.mu_chosen", f.mu_chosen);
    set(doc, "synthesis.k_order_full", json!(f.k_order_full));
    set(doc, "synthesis.k_order_reduced", json!(f.k_order_reduced));
    set_num(doc, "synthesis.mu_reduced", f.mu_reduced);
    set_num(
        doc,
        "synthesis.mu_reduced_minus_full",
        f.mu_reduced_minus_full,
    );
    set_num(
        doc,
        "synthesis.mu_reduced_pointwise_excess",
        f.mu_reduced_pointwise_excess,
    );
    set_num(doc, "synthesis.mu_rs", f.mu_rs);
    set_num(doc, "synthesis.nominal_performance", f.nominal_performance);
    set(doc, "synthesis.dk_stopped", json!(f.stopped));
    let hist: Vec<Value> = f
        .history
        .iter()
        .map(|h| {
            let mut v = json!({
                "iteration": h.iteration,
                "d_orders": h.d_orders,
                "k_order": h.k_order,
            });
            set_num(&mut v, "gamma", h.gamma);
            set_num(&mut v, "mu_peak", h.mu_peak);
            set_num(&mut v, "mu_lower_peak", h.mu_lower_peak);
            set_num(
                &mut v,
                "mu_peak_hz",
                h.mu_peak_freq / (2.0 * std::f64::consts::PI),
            );
            set_num(&mut v, "d_fitted_bound", h.d_fitted_bound);
            set_num(&mut v, "hinf_rank_tol", h.rank_tol);
            v
        })
        .collect();
    set(doc, "synthesis.dk_history", Value::Array(hist));
    let its: Vec<Value> = f
        .iterates
        .iter()
        .map(|c| {
            let mut v = json!({
                "iteration": c.iteration,
                "mu_within_tolerance": c.mu_within_tolerance,
                "eligible": c.eligible,
            });
            set_num(&mut v, "mu_peak", c.mu_peak);
            if let Some(p) = &c.prediction {
                set_num(&mut v, "predicted_rms_ab", p.rms_ab);
                set_num(&mut v, "predicted_rms_reduction", p.rms_reduction);
                set_num(&mut v, "predicted_sigma_iv", p.sigma_iv);
                set_num(&mut v, "predicted_saturation", p.saturation);
            }
            v
        })
        .collect();
    set(doc, "synthesis.iterates_weighed", Value::Array(its));
    let red: Vec<Value> = f
        .reduction_tried
        .iter()
        .map(|t| {
            let mut v = json!({ "order": t.order, "closed_loop_stable": t.mu_peak.is_finite() });
            set_num(&mut v, "mu_peak", t.mu_peak);
            set_num(&mut v, "mu_excess", t.mu_excess);
            set_num(&mut v, "mu_excess_hz", t.mu_excess_hz);
            v
        })
        .collect();
    set(doc, "synthesis.reduction_tried", Value::Array(red));
}

fn set_comparison(doc: &mut Value, path: &str, c: &Comparison) {
    set_num(
        doc,
        &format!("{path}.atten_1_5hz_mean_db"),
        c.atten_1_5hz.mean,
    );
    set_num(
        doc,
        &format!("{path}.atten_1_5hz_min_db"),
        c.atten_1_5hz.min,
    );
    set_num(
        doc,
        &format!("{path}.atten_body_mean_db"),
        c.atten_body.mean,
    );
    set_num(
        doc,
        &format!("{path}.amp_20_50hz_max_db"),
        c.gain_20_50hz.max,
    );
    set_num(
        doc,
        &format!("{path}.amp_20_50hz_mean_db"),
        c.gain_20_50hz.mean,
    );
    set_num(
        doc,
        &format!("{path}.amp_50_100hz_mean_db"),
        c.gain_50_100hz.mean,
    );

    if let Some(f) = c.first_worse_above_2hz_hz {
        set_num(doc, &format!("{path}.first_worse_above_2hz_hz"), f);
    }
}

fn set_passive(doc: &mut Value, v: &PassiveValidation) {
    set_num(doc, "identification.passive_optimum_c", v.passive_optimum_c);
    set(
        doc,
        "identification.passive_sweep",
        Value::Array(
            v.sweep
                .iter()
                .map(|(c, r)| json!({"c": c, "rms_a_b": r}))
                .collect(),
        ),
    );
    set_num(
        doc,
        "validation.passive_vs_open_loop.atten_1_5hz_mean_db",
        v.passive_vs_open_loop_atten_db,
    );
    set_num(doc, "validation.rms_ab.open_loop", v.rms_open_loop);
    set_num(doc, "validation.rms_ab.passive", v.rms_passive);
}

fn set_rig_loop(doc: &mut Value, rms: f64, red_ol: f64, red_p: f64, sat: f64) {
    set_num(doc, "validation.rms_ab.closed_loop", rms);
    set_num(doc, "validation.rms_ab_reduction.vs_open_loop", red_ol);
    set_num(doc, "validation.rms_ab_reduction.vs_passive", red_p);
    set_num(doc, "validation.saturation_fraction", sat);
}

fn set_linear(doc: &mut Value, atten: f64, lin_minus: f64, amp: f64, stable: bool) {
    set_num(doc, "validation.linear_atten_1_5hz_mean_db", atten);
    set_num(doc, "validation.linear_minus_nonlinear_1_5hz_db", lin_minus);
    set_num(doc, "validation.linear_amp_20_100hz_db", amp);
    set(doc, "validation.linear_closed_loop_stable", json!(stable));
}

fn set_closed_loop(doc: &mut Value, res: &PipelineResult) {
    let v = &res.closed_loop;
    set_comparison(doc, "validation.vs_open_loop", &v.vs_open_loop);
    set_comparison(doc, "validation.vs_passive", &v.vs_passive);
    set_rig_loop(
        doc,
        v.rms_closed_loop,
        v.rms_reduction_vs_open_loop,
        v.rms_reduction_vs_passive,
        v.saturation_fraction,
    );
    set_linear(
        doc,
        v.linear_atten_1_5hz_mean_db,
        v.linear_minus_nonlinear_1_5hz_db,
        v.linear_amp_20_100hz_db,
        v.linear_closed_loop_stable,
    );
}

/// Reads the targets file (`targets.json` format: `{"targets": [{"id", "key", "min", "max",
/// "what"}]}`).
///
/// # Errors
/// [`Error::Io`] if it cannot be read, [`Error::Config`] if it is not that JSON.
///
/// # Example
/// ```
/// let t = robctl_quartercar::report::load_targets(robctl_quartercar::report::TARGETS_PATH)?;
/// assert!(t["targets"].as_array().is_some_and(|a| !a.is_empty()));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn load_targets(path: impl AsRef<Path>) -> Result<Value> {
    let p = path.as_ref();
    let text = std::fs::read_to_string(p).map_err(|source| Error::Io {
        path: p.display().to_string(),
        source,
    })?;
    let v: Value = serde_json::from_str(&text).map_err(|e| Error::Config {
        path: p.display().to_string(),
        why: e.to_string(),
    })?;
    if !v["targets"].is_array() {
        return Err(Error::Config {
            path: p.display().to_string(),
            why: "no \"targets\" array".into(),
        });
    }
    Ok(v)
}

/// One row of the comparison: `(id, key, value, min, max, met)`; `value = None` when the
/// report has no such key (a figure that could not be computed).
pub type TargetRow = (
    String,
    String,
    Option<f64>,
    Option<f64>,
    Option<f64>,
    Option<bool>,
);

/// Compares the report with the targets, one row per target.
///
/// # Example
/// ```
/// use serde_json::json;
/// let t = json!({"targets": [{"id": "X", "key": "a.b", "min": 1.0, "max": 2.0}]});
/// let rows = robctl_quartercar::report::compare(&json!({"a": {"b": 3.0}}), &t);
/// assert_eq!(rows[0].5, Some(false));
/// ```
pub fn compare(report: &Value, targets: &Value) -> Vec<TargetRow> {
    let empty = Vec::new();
    targets["targets"]
        .as_array()
        .unwrap_or(&empty)
        .iter()
        .map(|t| {
            let key = t["key"].as_str().unwrap_or("").to_string();
            let (lo, hi) = (t["min"].as_f64(), t["max"].as_f64());
            let val = lookup(report, &key).and_then(Value::as_f64);
            let met = val.map(|x| lo.is_none_or(|l| x >= l) && hi.is_none_or(|h| x <= h));
            (
                t["id"].as_str().unwrap_or("").to_string(),
                key,
                val,
                lo,
                hi,
                met,
            )
        })
        .collect()
}

/// The readable summary `report.md`: the stage times, then each target with its band and
/// whether it is met (`targets = None`: the figures alone).
///
/// # Example
/// ```
/// use serde_json::json;
/// let t = json!({"targets": [{"id": "X", "key": "a", "min": null, "max": 2.0, "what": "a thing"}]});
/// let md = robctl_quartercar::report::to_markdown(&json!({"a": 1.0}), Some(&t));
/// assert!(md.contains("| X | a thing |") && md.contains("met"));
/// ```
pub fn to_markdown(report: &Value, targets: Option<&Value>) -> String {
    let mut s = String::from("# Quarter-car reproduction: report\n\n");
    s.push_str(
        "Stages: identification experiment, MIMO H1, parametric fit, uncertainty weights, \
         passive / open-loop validation, μ-synthesis by D-K iteration, Hankel-norm \
         reduction, closed-loop validation on the nonlinear rig. A figure that could not be \
         computed is absent (\"missing\"), never faked.\n\n",
    );
    if let Some(st) = lookup(report, "synthesis.dk_stopped").and_then(Value::as_str) {
        s.push_str(&format!("D-K iteration stopped: {st}.\n\n"));
    }
    let num = |k: &str| lookup(report, k).and_then(Value::as_f64);
    if let (Some(c), Some(b), Some(mc), Some(mb)) = (
        num("synthesis.chosen_iteration"),
        num("synthesis.best_iteration"),
        num("synthesis.mu_chosen"),
        num("synthesis.mu_best"),
    ) {
        s.push_str(&format!(
            "The controller is D-K iteration {c} (μ_RP {mc:.4}; the best, {mb:.4}, is iteration \
             {b}): of the iterates within 0.05 of the best μ and predicted to saturate i_v no \
             more than 0.4 % of the time, the one with the least RMS body acceleration \
             predicted on the identified model (if none is, the one predicted to saturate \
             least; `synthesis.iterates_weighed`).\n\n"
        ));
    }
    if let Some(seed) = report.get("seed") {
        s.push_str(&format!("Seeds: {seed}\n\n"));
    }
    if let Some(Value::Object(st)) = report.get("stage_seconds") {
        s.push_str("| stage | seconds |\n|---|---|\n");
        for (k, v) in st {
            s.push_str(&format!(
                "| {k} | {:.2} |\n",
                v.as_f64().unwrap_or(f64::NAN)
            ));
        }
        s.push('\n');
    }
    match targets {
        Some(t) => {
            s.push_str(
                "| # | figure | key | value | accept | result |\n|---|---|---|---|---|---|\n",
            );
            let what: Vec<&str> = t["targets"]
                .as_array()
                .map(|a| a.iter().map(|x| x["what"].as_str().unwrap_or("")).collect())
                .unwrap_or_default();
            for (k, (id, key, val, lo, hi, met)) in compare(report, t).into_iter().enumerate() {
                let band = match (lo, hi) {
                    (Some(l), Some(h)) if l == h => format!("= {l}"),
                    (Some(l), Some(h)) => format!("{l} … {h}"),
                    (Some(l), None) => format!("≥ {l}"),
                    (None, Some(h)) => format!("≤ {h}"),
                    (None, None) => "report".into(),
                };
                let (v, r) = match (val, met) {
                    (Some(x), Some(true)) => (format!("{x:.4}"), "met"),
                    (Some(x), _) => (format!("{x:.4}"), "**MISSED**"),
                    (None, _) => ("–".into(), "missing"),
                };
                // A `|` inside a cell (`|G/H1 − 1|`) is escaped, as GitHub markdown wants.
                let w = what.get(k).copied().unwrap_or("").replace('|', "\\|");
                s.push_str(&format!("| {id} | {w} | `{key}` | {v} | {band} | {r} |\n"));
            }
        }
        None => s.push_str("(targets.json not found: figures only, see report.json)\n"),
    }
    s
}

/// Writes `contents` to `path` atomically: a temporary file beside it, then a rename.
///
/// # Errors
/// [`Error::Io`] naming the file that could not be written or renamed.
///
/// # Example
/// ```
/// let dir = std::env::temp_dir().join("robctl-report-doctest");
/// std::fs::create_dir_all(&dir).unwrap();
/// let p = dir.join("x.txt");
/// robctl_quartercar::report::write_atomic(&p, "hello")?;
/// assert_eq!(std::fs::read_to_string(&p).unwrap(), "hello");
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn write_atomic(path: &Path, contents: &str) -> Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let io = |p: &Path| {
        let p = p.display().to_string();
        move |source| Error::Io { path: p, source }
    };
    std::fs::write(&tmp, contents).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(path)(e)
    })
}

/// The "Figures" section of `report.md`: per `(file, caption)` an image link relative to the
/// report's folder, whose alt text is the caption's label (the text before its first `": "`),
/// and the caption as the paragraph under it (markdown viewers show a paragraph, not an alt
/// text). Empty for no figures.
///
/// # Example
/// ```
/// let figs = [("f.svg".into(), "Fig. 1: a line".into())];
/// let md = robctl_quartercar::report::figures_markdown(&figs);
/// assert!(md.contains("![Fig. 1](f.svg)\n\nFig. 1: a line\n"));
/// ```
pub fn figures_markdown(figures: &[(String, String)]) -> String {
    if figures.is_empty() {
        return String::new();
    }
    let mut s = String::from("\n## Figures\n\n");
    for (file, caption) in figures {
        let label = caption
            .split_once(": ")
            .map_or(caption.as_str(), |(l, _)| l);
        s.push_str(&format!("![{label}]({file})\n\n{caption}\n\n"));
    }
    s
}

/// A `<figure>` with its image and caption (both escaped by the caller).
fn html_figure(src: &str, alt: &str, caption: &str) -> String {
    format!(
        "<figure><img src=\"{src}\" alt=\"{alt}\"><figcaption>{caption}</figcaption></figure>\n"
    )
}

/// Escapes `&`, `<`, `>` and `"` for HTML text and attributes.
fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Inline markdown of the report (escaped): `` `code` `` and `**bold**`.
fn html_inline(s: &str) -> String {
    html_escape(s)
        .split('`')
        .enumerate()
        .map(|(k, part)| {
            if k % 2 == 1 {
                format!("<code>{part}</code>")
            } else {
                html_bold(part)
            }
        })
        .collect()
}

/// `**bold**` → `<strong>bold</strong>`.
fn html_bold(s: &str) -> String {
    s.split("**")
        .enumerate()
        .map(|(m, p)| {
            if m % 2 == 1 {
                format!("<strong>{p}</strong>")
            } else {
                p.to_string()
            }
        })
        .collect()
}

/// The cells of a markdown table row `| a | b |`; `\|` is a `|` inside a cell.
fn table_cells(line: &str) -> Vec<String> {
    let t = line.trim();
    let t = t.strip_prefix('|').unwrap_or(t);
    let t = t.strip_suffix('|').unwrap_or(t);
    let (mut cells, mut cur) = (Vec::new(), String::new());
    let mut chars = t.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                chars.next();
                cur.push('|');
            }
            '|' => cells.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    cells.push(cur);
    cells.iter().map(|c| c.trim().to_string()).collect()
}

/// `report.html`: the subset of markdown that [`to_markdown`] and [`figures_markdown`] write
/// (headings, paragraphs, tables, `![caption](file.svg)` images, inline code and bold)
/// rendered as one self-contained HTML page; the figures are embedded with `<img>` by their
/// relative file names, so the page works beside them. An image's caption is the paragraph
/// after it if that paragraph starts with the image's alt text (as [`figures_markdown`]
/// writes them), else the alt text.
///
/// # Example
/// ```
/// let md = "# Title\n\n| a | b |\n|---|---|\n| 1 | **x** |\n| \\|G\\| | 2 |\n\n![Fig](f.svg)\n";
/// let html = robctl_quartercar::report::to_html(md);
/// assert!(html.contains("<h1>Title</h1>") && html.contains("<th>a</th>"));
/// assert!(html.contains("<td>|G|</td><td>2</td>")); // an escaped `|` stays in its cell
/// assert!(html.contains("<td><strong>x</strong></td>") && html.contains("<img src=\"f.svg\""));
/// assert!(html.contains("<figcaption>Fig</figcaption>"));
/// // The paragraph under an image is its caption when it starts with the alt text.
/// let html = robctl_quartercar::report::to_html("![Fig. 2](g.svg)\n\nFig. 2: a <map>\n\nmore\n");
/// assert!(html.contains("alt=\"Fig. 2\"><figcaption>Fig. 2: a &lt;map&gt;</figcaption>"));
/// assert!(html.contains("<p>more</p>") && !html.contains("<p>Fig. 2"));
/// ```
pub fn to_html(markdown: &str) -> String {
    let mut body = String::new();
    let mut in_table = false;
    // An image waiting for its caption paragraph: (src escaped, alt as written).
    let mut pending: Option<(String, &str)> = None;
    for line in markdown.lines() {
        let t = line.trim();
        if let Some((src, alt)) = pending.take() {
            if t.is_empty() {
                pending = Some((src, alt));
                continue;
            }
            let esc = html_escape(alt);
            if t.starts_with(alt) && !t.starts_with("![") {
                body.push_str(&html_figure(&src, &esc, &html_inline(t)));
                continue;
            }
            body.push_str(&html_figure(&src, &esc, &esc));
        }
        let is_row = t.starts_with('|');
        if in_table && !is_row {
            body.push_str("</table>\n");
            in_table = false;
        }
        if is_row {
            let cells = table_cells(t);
            if cells
                .iter()
                .all(|c| !c.is_empty() && c.chars().all(|ch| matches!(ch, '-' | ':')))
            {
                continue; // the header separator
            }
            let tag = if in_table { "td" } else { "th" };
            if !in_table {
                body.push_str("<table>\n");
                in_table = true;
            }
            let row: String = cells
                .iter()
                .map(|c| format!("<{tag}>{}</{tag}>", html_inline(c)))
                .collect();
            body.push_str(&format!("<tr>{row}</tr>\n"));
        } else if let Some(h) = t.strip_prefix("## ") {
            body.push_str(&format!("<h2>{}</h2>\n", html_inline(h)));
        } else if let Some(h) = t.strip_prefix("# ") {
            body.push_str(&format!("<h1>{}</h1>\n", html_inline(h)));
        } else if let Some((alt, src)) = t
            .strip_prefix("![")
            .and_then(|r| r.strip_suffix(')'))
            .and_then(|r| r.split_once("]("))
        {
            pending = Some((html_escape(src), alt));
        } else if !t.is_empty() {
            body.push_str(&format!("<p>{}</p>\n", html_inline(t)));
        }
    }
    if let Some((src, alt)) = pending {
        let esc = html_escape(alt);
        body.push_str(&html_figure(&src, &esc, &esc));
    }
    if in_table {
        body.push_str("</table>\n");
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>Quarter-car reproduction: report</title>\n<style>\n\
         body {{ font-family: sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; }}\n\
         table {{ border-collapse: collapse; margin: 1em 0; }}\n\
         th, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; }}\n\
         th {{ background: #eee; }}\n\
         img {{ max-width: 100%; }}\n\
         figure {{ margin: 1.5em 0; }}\n\
         </style>\n</head>\n<body>\n{body}</body>\n</html>\n"
    )
}

/// Writes `report.json`, `report.md` and `report.html` into `dir` (created if missing),
/// atomically.
///
/// # Errors
/// [`Error::Io`] if the folder cannot be created or a file written.
///
/// # Example
/// ```
/// let dir = std::env::temp_dir().join("robctl-report-doctest2");
/// robctl_quartercar::report::write_report(&dir, &serde_json::json!({"a": 1}), None)?;
/// assert!(dir.join("report.json").exists() && dir.join("report.md").exists());
/// assert!(dir.join("report.html").exists());
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn write_report(dir: &Path, report: &Value, targets: Option<&Value>) -> Result<()> {
    write_report_with_figures(dir, report, targets, &[])
}

/// As [`write_report`], with a "Figures" section in `report.md` and `report.html` that links
/// the `(file, caption)` figures (as [`crate::figures::write_figures`] returns them).
///
/// # Errors
/// [`Error::Io`] if the folder cannot be created or a file written.
///
/// # Example
/// ```
/// let dir = std::env::temp_dir().join("robctl-report-doctest3");
/// let figs = [("fig.svg".to_string(), "A figure".to_string())];
/// robctl_quartercar::report::write_report_with_figures(&dir, &serde_json::json!({"a": 1}), None, &figs)?;
/// let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
/// assert!(html.contains("<img src=\"fig.svg\""));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn write_report_with_figures(
    dir: &Path,
    report: &Value,
    targets: Option<&Value>,
    figures: &[(String, String)],
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let text = serde_json::to_string_pretty(report).map_err(|e| Error::Argument {
        what: "report".into(),
        why: e.to_string(),
    })?;
    write_atomic(&dir.join("report.json"), &text)?;
    let md = to_markdown(report, targets) + &figures_markdown(figures);
    write_atomic(&dir.join("report.md"), &md)?;
    write_atomic(&dir.join("report.html"), &to_html(&md))
}
