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
use crate::pipeline::PipelineResult;
use crate::report::write_atomic;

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
    let y = ["a_b", "a_w"];
    let w = &res.options.design.weights;
    let mut m = Map::new();
    let mut put = |name: &str, v: Value| {
        m.insert(name.to_string(), v);
    };
    put(
        "G",
        model_json(
            &res.identified.fit.model,
            "identified model (order 6 per output, s² zeros on x_a, Padé of the i_v delay)",
            &["x_a", "i_v"],
            &y,
        ),
    );
    for (i, name) in ["W_ab", "W_aw"].iter().enumerate() {
        put(
            name,
            model_json(
                &res.uncertainty.weights[i].sys,
                "multiplicative output-uncertainty weight",
                &["in"],
                &["out"],
            ),
        );
    }
    put(
        "Wp",
        model_json(&w.wp()?, "performance weight on a_b", &["a_b"], &["z_P"]),
    );
    put(
        "Wr",
        model_json(&w.wr()?, "road weight [m]", &["w_r"], &["x_a"]),
    );
    let d = &res.design;
    put(
        "K_full",
        model_json(&d.k_full, "μ controller, u = K y", &y, &["i_v"]),
    );
    put(
        "K_reduced",
        model_json(&d.k_reduced, "Hankel-norm reduced controller", &y, &["i_v"]),
    );
    put(
        "K_discrete",
        model_json(
            &d.k_discrete,
            "reduced controller, Tustin at the rig's rate (what runs on the rig)",
            &y,
            &["i_v"],
        ),
    );
    Ok(json!({
        "schema": "robctl-models/1",
        "about": "State-space models of a quarter-car pipeline run; see robctl_quartercar::export.",
        "models": Value::Object(m),
    }))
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
    let text = serde_json::to_string_pretty(&models_json(res)?).map_err(|e| Error::Config {
        path: "models.json".into(),
        why: e.to_string(),
    })?;
    write_atomic(&dir.join("models.json"), &text)?;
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
