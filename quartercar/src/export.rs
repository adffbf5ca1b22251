//! The pipeline's models and records as files beside the report: `models.json` (the
//! identified model, the weights and the controllers, exactly) and the measured time series
//! as CSV. Every file is written atomically (temporary file, then rename).
//!
//! # `models.json` (schema `robctl-models/1`)
//!
//! ```text
//! { "schema": "robctl-models/1",
//!   "about": "...",
//!   "models": { "<name>": { "what": "...",
//!                           "time": "continuous" | { "dt": <seconds> },
//!                           "inputs": [..], "outputs": [..],
//!                           "a": [[row], ..], "b": [[..]], "c": [[..]], "d": [[..]] } } }
//! ```
//!
//! Matrices are lists of rows (an empty list for a 0-state model); numbers are written in the
//! shortest form that reads back to the same `f64` (serde_json / ryu), so a model read back
//! is bit-identical. [`read_model`] reads one back.

use std::path::Path;

use nalgebra::DMatrix;
use robctl_lti::{StateSpace, TimeBase};
use serde_json::{Map, Value, json};

use crate::error::{Error, Result};
use crate::pipeline::{Design, DesignWeights, PipelineResult};
use crate::report::write_atomic;

/// The measured outputs, the controllers' inputs.
const Y: [&str; 2] = ["a_b", "a_w"];

fn matrix(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

/// One model in the `robctl-models/1` form (module docs).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// let g = robctl_lti::StateSpace::new(dmatrix![-1.0], dmatrix![1.0], dmatrix![2.0],
///                                     dmatrix![0.0])?;
/// let v = robctl_quartercar::export::model_json(&g, "a first-order lag", &["u"], &["y"]);
/// assert_eq!(v["time"], "continuous");
/// assert_eq!(v["c"][0][0], 2.0);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
pub fn model_json(sys: &StateSpace, what: &str, inputs: &[&str], outputs: &[&str]) -> Value {
    let time = match sys.time() {
        TimeBase::Continuous => json!("continuous"),
        TimeBase::Discrete { dt } => json!({ "dt": dt }),
    };
    json!({
        "what": what,
        "time": time,
        "inputs": inputs,
        "outputs": outputs,
        "a": matrix(sys.a()),
        "b": matrix(sys.b()),
        "c": matrix(sys.c()),
        "d": matrix(sys.d()),
    })
}

fn read_matrix(v: &Value, name: &str, rows: usize, cols: usize) -> Result<DMatrix<f64>> {
    let bad = |why: String| Error::Config {
        path: format!("model matrix {name}"),
        why,
    };
    let r = v
        .as_array()
        .ok_or_else(|| bad("not a list of rows".into()))?;
    if r.len() != rows {
        return Err(bad(format!("{} rows, expected {rows}", r.len())));
    }
    let mut m = DMatrix::zeros(rows, cols);
    for (i, row) in r.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| bad(format!("row {i} is not a list")))?;
        if row.len() != cols {
            return Err(bad(format!(
                "row {i} has {} entries, expected {cols}",
                row.len()
            )));
        }
        for (j, x) in row.iter().enumerate() {
            m[(i, j)] = x
                .as_f64()
                .ok_or_else(|| bad(format!("entry ({i}, {j}) is not a number")))?;
        }
    }
    Ok(m)
}

/// Reads back one model written by [`model_json`].
///
/// # Errors
/// [`Error::Config`] naming the matrix and what is wrong (not a list, wrong row count or
/// length, not a number, an unknown time base); [`Error::Lti`] if the matrices do not make a
/// valid state space (non-finite entries).
///
/// # Example
/// ```
/// use nalgebra::dmatrix;
/// use robctl_quartercar::export::{model_json, read_model};
/// let g = robctl_lti::StateSpace::new_discrete(dmatrix![0.5], dmatrix![1.0], dmatrix![0.1],
///                                              dmatrix![0.0], 1e-3)?;
/// let back = read_model(&model_json(&g, "", &["u"], &["y"]))?;
/// assert_eq!(back, g);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn read_model(v: &Value) -> Result<StateSpace> {
    let rows = |k: &str| v[k].as_array().map_or(0, Vec::len);
    let cols = |k: &str| {
        v[k].as_array()
            .and_then(|r| r.first())
            .and_then(Value::as_array)
            .map_or(0, Vec::len)
    };
    let nx = rows("a");
    let ny = rows("c").max(rows("d"));
    let nu = cols("b").max(cols("d"));
    let a = read_matrix(&v["a"], "a", nx, nx)?;
    let b = read_matrix(&v["b"], "b", nx, nu)?;
    let c = read_matrix(&v["c"], "c", ny, nx)?;
    let d = read_matrix(&v["d"], "d", ny, nu)?;
    match &v["time"] {
        Value::String(s) if s == "continuous" => Ok(StateSpace::new(a, b, c, d)?),
        t => match t.get("dt").and_then(Value::as_f64) {
            Some(dt) => Ok(StateSpace::new_discrete(a, b, c, d, dt)?),
            None => Err(Error::Config {
                path: "model time".into(),
                why: format!("expected \"continuous\" or {{\"dt\": seconds}}, found {t}"),
            }),
        },
    }
}

/// The `models.json` document of a pipeline run: `G`, `W_ab`, `W_aw`, `Wp`, `Wr`, `K_full`,
/// `K_reduced`, `K_discrete`.
///
/// # Errors
/// [`Error::Argument`] if a weight cannot be rebuilt from the design options.
///
/// # Example
/// ```no_run
/// // no_run: needs a pipeline run (seconds in release).
/// use robctl_quartercar::{export::models_json, pipeline::{run, PipelineOptions}};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let res = run(&Rig::new(RigConfig::default())?, &PipelineOptions::default(), |_| {})?;
/// assert!(models_json(&res)?["models"]["K_discrete"]["time"]["dt"].is_number());
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn models_json(res: &PipelineResult) -> Result<Value> {
    let mut m = identified_models(
        &res.identified.fit.model,
        &res.uncertainty.weights[0].sys,
        &res.uncertainty.weights[1].sys,
    );
    m.extend(design_models(&res.options.design.weights, &res.design)?);
    Ok(models_document(m))
}

/// The identification's entries of `models.json`: `G` (the identified model, inputs
/// `[x_a, i_v]`, outputs `[a_b, a_w]`) and the weights `W_ab`, `W_aw`.
///
/// # Example
/// ```
/// let w = robctl_lti::StateSpace::gain(nalgebra::dmatrix![0.1])?;
/// let g = robctl_lti::StateSpace::gain(nalgebra::dmatrix![1.0, 2.0; 3.0, 4.0])?;
/// let m = robctl_quartercar::export::identified_models(&g, &w, &w);
/// assert_eq!(m.keys().collect::<Vec<_>>(), ["G", "W_ab", "W_aw"]);
/// # Ok::<(), robctl_lti::Error>(())
/// ```
pub fn identified_models(
    g: &StateSpace,
    w_ab: &StateSpace,
    w_aw: &StateSpace,
) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert(
        "G".into(),
        model_json(
            g,
            "identified model (order 6 per output, s² zeros on x_a, Padé of the i_v delay)",
            &["x_a", "i_v"],
            &Y,
        ),
    );
    for (name, w) in [("W_ab", w_ab), ("W_aw", w_aw)] {
        m.insert(
            name.into(),
            model_json(
                w,
                "multiplicative output-uncertainty weight",
                &["in"],
                &["out"],
            ),
        );
    }
    m
}

/// The design's entries of `models.json`: the weights `Wp`, `Wr` of `w` and the controllers
/// `K_full`, `K_reduced`, `K_discrete` of `d` (inputs `[a_b, a_w]`, output `i_v`).
///
/// # Errors
/// [`Error::Argument`] if a weight cannot be rebuilt from `w`.
///
/// # Example
/// ```no_run
/// // no_run: needs a design (seconds in release).
/// use robctl_quartercar::pipeline::{Design, DesignWeights};
/// # fn get() -> Design { unimplemented!() }
/// let m = robctl_quartercar::export::design_models(&DesignWeights::default(), &get())?;
/// assert!(m.contains_key("K_discrete"));
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn design_models(w: &DesignWeights, d: &Design) -> Result<Map<String, Value>> {
    let mut m = Map::new();
    let mut put = |name: &str, v: Value| {
        m.insert(name.to_string(), v);
    };
    put(
        "Wp",
        model_json(&w.wp()?, "performance weight on a_b", &["a_b"], &["z_P"]),
    );
    put(
        "Wr",
        model_json(&w.wr()?, "road weight [m]", &["w_r"], &["x_a"]),
    );
    put(
        "K_full",
        model_json(&d.k_full, "μ controller, u = K y", &Y, &["i_v"]),
    );
    put(
        "K_reduced",
        model_json(&d.k_reduced, "Hankel-norm reduced controller", &Y, &["i_v"]),
    );
    put(
        "K_discrete",
        model_json(
            &d.k_discrete,
            "reduced controller, Tustin at the rig's rate (what runs on the rig)",
            &Y,
            &["i_v"],
        ),
    );
    Ok(m)
}

/// A `robctl-models/1` document (module docs) holding `models` (name → [`model_json`]).
///
/// # Example
/// ```
/// use robctl_quartercar::export::{model_json, models_document, read_model};
/// let k = robctl_lti::StateSpace::gain(nalgebra::dmatrix![0.5, -0.25])?;
/// let mut m = serde_json::Map::new();
/// m.insert("K".into(), model_json(&k, "a static gain", &["a_b", "a_w"], &["i_v"]));
/// let doc = models_document(m);
/// assert_eq!(doc["schema"], "robctl-models/1");
/// assert_eq!(read_model(&doc["models"]["K"])?, k);
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn models_document(models: Map<String, Value>) -> Value {
    json!({
        "schema": "robctl-models/1",
        "about": "State-space models of a quarter-car pipeline run; see robctl_quartercar::export.",
        "models": Value::Object(models),
    })
}

/// Writes the JSON document `doc` pretty-printed to `path`, atomically.
///
/// # Errors
/// [`Error::Io`] naming the file that could not be written.
///
/// # Example
/// ```
/// let path = std::env::temp_dir().join(format!("write_json_doc_{}.json", std::process::id()));
/// robctl_quartercar::export::write_json(&path, &serde_json::json!({"a": 1}))?;
/// assert!(std::fs::read_to_string(&path).unwrap().contains("\"a\": 1"));
/// std::fs::remove_file(&path).unwrap();
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn write_json(path: &Path, doc: &Value) -> Result<()> {
    let text = serde_json::to_string_pretty(doc).map_err(|e| Error::Config {
        path: path.display().to_string(),
        why: e.to_string(),
    })?;
    write_atomic(path, &text)
}

/// Reads a `robctl-models/1` file and returns its `models` object (name → model JSON; read
/// one with [`read_model`]).
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; [`Error::Config`] if it is not JSON or has no
/// `models` object.
///
/// # Example
/// ```
/// use robctl_quartercar::export::{models_document, read_models_file, write_json};
/// let path = std::env::temp_dir().join(format!("models_doc_{}.json", std::process::id()));
/// write_json(&path, &models_document(serde_json::Map::new()))?;
/// assert!(read_models_file(&path)?.is_empty());
/// std::fs::remove_file(&path).unwrap();
/// assert!(read_models_file("/no/such/models.json").is_err());
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn read_models_file(path: impl AsRef<Path>) -> Result<Map<String, Value>> {
    let p = path.as_ref();
    let text = std::fs::read_to_string(p).map_err(|source| Error::Io {
        path: p.display().to_string(),
        source,
    })?;
    let bad = |why: String| Error::Config {
        path: p.display().to_string(),
        why,
    };
    let v: Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    match v.get("models") {
        Some(Value::Object(m)) => Ok(m.clone()),
        _ => Err(bad("no \"models\" object (schema robctl-models/1)".into())),
    }
}

/// Writes `models.json` and, with `series`, the identification and closed-loop records as
/// `identification.csv` and `closed_loop.csv` into `dir` (created if missing).
///
/// # Errors
/// [`Error::Io`] naming the file that could not be written.
///
/// # Example
/// ```no_run
/// // no_run: needs a pipeline run (seconds in release).
/// use robctl_quartercar::{export::write_outputs, pipeline::{run, PipelineOptions}};
/// use robctl_quartercar::rig::{Rig, RigConfig};
/// let res = run(&Rig::new(RigConfig::default())?, &PipelineOptions::default(), |_| {})?;
/// write_outputs(std::path::Path::new("out"), &res, true)?;
/// # Ok::<(), robctl_quartercar::Error>(())
/// ```
pub fn write_outputs(dir: &Path, res: &PipelineResult, series: bool) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    write_json(&dir.join("models.json"), &models_json(res)?)?;
    if series {
        res.identification_record
            .write_csv(dir.join("identification.csv"))?;
        res.closed_loop
            .record
            .write_csv(dir.join("closed_loop.csv"))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn models_round_trip_exactly_and_bad_input_is_named() {
        let g = StateSpace::new(
            dmatrix![-1.0 / 3.0, 2.0; 0.0, -7.25e-9],
            dmatrix![1.0, 0.1; 0.0, 1.0],
            dmatrix![std::f64::consts::PI, 0.0],
            dmatrix![0.0, 1e-300],
        )
        .unwrap();
        let v = model_json(&g, "test", &["u1", "u2"], &["y"]);
        let text = serde_json::to_string(&v).unwrap();
        let back = read_model(&serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(back, g);
        let gain = StateSpace::gain(dmatrix![1.5, -2.0]).unwrap();
        assert_eq!(read_model(&model_json(&gain, "", &[], &[])).unwrap(), gain);
        let mut bad = v.clone();
        bad["b"][1] = json!([1.0]);
        let e = read_model(&bad).unwrap_err().to_string();
        assert!(e.contains("matrix b") && e.contains("row 1"), "{e}");
        let mut bad = v;
        bad["time"] = json!("sampled");
        assert!(read_model(&bad).unwrap_err().to_string().contains("time"));
    }
}
