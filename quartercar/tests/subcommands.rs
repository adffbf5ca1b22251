//! The `quartercar` binary's piece-by-piece subcommands, run as a user would: `simulate` into
//! a folder, `identify` on its CSV, `validate` of a bare controller file, and the one-line
//! errors (exit code 1) for bad input. Records are short (20 s) to keep this fast in debug.

// The helpers outside #[test] fns unwrap too (test code).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use robctl_quartercar::export::{
    model_json, models_document, read_model, read_models_file, write_json,
};
use robctl_quartercar::rig::read_record_csv;

const BIN: &str = env!("CARGO_BIN_EXE_quartercar");

/// A fresh folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("quartercar_sub_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn quartercar(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// stderr of a failed run: exactly one line `quartercar: error: …`, exit code 1.
fn one_line_error(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    assert!(err.starts_with("quartercar: error: "), "{err}");
    err
}

#[test]
fn simulate_then_identify_writes_models_that_read_back() {
    let dir = temp_dir("sim_ident");
    let out = quartercar(&["simulate", "--out", s(&dir), "--seconds", "20", "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "--quiet printed something");
    let csv = dir.join("identification.csv");
    let rec = read_record_csv(&csv, None).unwrap();
    assert_eq!((rec.len(), rec.fs), (20_000, 1000.0));

    let out = quartercar(&["identify", "--data", s(&csv), "--out", s(&dir), "--quiet"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let models = read_models_file(dir.join("models.json")).unwrap();
    let g = read_model(&models["G"]).unwrap();
    // 2 × 2 from [x_a, i_v] to [a_b, a_w]; 6 + 6 states and one Padé state (identify_model).
    assert_eq!((g.ny(), g.nu(), g.nx()), (2, 2, 13));
    for w in ["W_ab", "W_aw"] {
        let w = read_model(&models[w]).unwrap();
        assert_eq!((w.ny(), w.nu()), (1, 1));
        assert!(w.is_stable().unwrap());
    }
    let id: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("identification.json")).unwrap())
            .unwrap();
    // Welch blocks of a 20 s record: (20000 − 4096) / 2048 + 1.
    assert_eq!(
        id["identification"]["h1_blocks"].as_u64(),
        Some((20_000 - 4096) / 2048 + 1)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn identify_on_a_malformed_csv_fails_with_the_line_number() {
    let dir = temp_dir("malformed");
    let csv = dir.join("bad.csv");
    std::fs::write(
        &csv,
        "t,x_a,i_v,a_b,a_w\n0,0,0,0,0\n1e-3,0,0,0,0\n2e-3,0,0,1.5.2,0\n",
    )
    .unwrap();
    let err = one_line_error(&quartercar(&[
        "identify",
        "--data",
        s(&csv),
        "--out",
        s(&dir),
    ]));
    assert!(err.contains("bad.csv:4:") && err.contains("a_b"), "{err}");
    assert!(!dir.join("models.json").exists());

    std::fs::write(&csv, "t,x_a,i_v,a_b\n0,0,0,0\n").unwrap();
    let err = one_line_error(&quartercar(&[
        "identify",
        "--data",
        s(&csv),
        "--out",
        s(&dir),
    ]));
    assert!(err.contains("bad.csv:1:") && err.contains("a_w"), "{err}");

    let missing = dir.join("none.csv");
    one_line_error(&quartercar(&[
        "identify",
        "--data",
        s(&missing),
        "--out",
        s(&dir),
    ]));
    one_line_error(&quartercar(&[
        "simulate",
        "--out",
        s(&dir),
        "--rig",
        s(&missing),
    ]));
    one_line_error(&quartercar(&[
        "design",
        "--model",
        s(&missing),
        "--out",
        s(&dir),
    ]));
    // A clap usage error is one line too.
    one_line_error(&quartercar(&["simulate"]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn validate_without_a_model_skips_the_linear_prediction() {
    let dir = temp_dir("validate");
    // The zero controller: the closed loop is the open-loop damper (i_v = 0) on the same road
    // and noise, so the rig figures against the open loop are exactly 0.
    let k = robctl_lti::StateSpace::new_discrete(
        nalgebra::dmatrix![0.5],
        nalgebra::dmatrix![0.0, 0.0],
        nalgebra::dmatrix![0.0],
        nalgebra::dmatrix![0.0, 0.0],
        1e-3,
    )
    .unwrap();
    let mut m = serde_json::Map::new();
    m.insert(
        "K_discrete".into(),
        model_json(&k, "zero", &["a_b", "a_w"], &["i_v"]),
    );
    let file = dir.join("models.json");
    write_json(&file, &models_document(m)).unwrap();
    let out = quartercar(&[
        "validate",
        "--controller",
        s(&file),
        "--out",
        s(&dir),
        "--seconds",
        "20",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("linear prediction skipped"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("validation.json")).unwrap())
            .unwrap();
    let val = &v["validation"];
    assert_eq!(
        val["vs_open_loop"]["atten_1_5hz_mean_db"].as_f64(),
        Some(0.0)
    );
    assert_eq!(val["rms_ab_reduction"]["vs_open_loop"].as_f64(), Some(0.0));
    assert_eq!(val["saturation_fraction"].as_f64(), Some(0.0));
    assert!(val["vs_passive"]["atten_1_5hz_mean_db"].is_number());
    assert!(val.get("linear_closed_loop_stable").is_none());
    assert!(val.get("linear_minus_nonlinear_1_5hz_db").is_none());

    // A controller at another rate than the rig's is refused in one line.
    let k2 = robctl_lti::StateSpace::new_discrete(
        nalgebra::dmatrix![0.5],
        nalgebra::dmatrix![0.0, 0.0],
        nalgebra::dmatrix![0.0],
        nalgebra::dmatrix![0.0, 0.0],
        2e-3,
    )
    .unwrap();
    let mut m = serde_json::Map::new();
    m.insert(
        "K_discrete".into(),
        model_json(&k2, "", &["a_b", "a_w"], &["i_v"]),
    );
    write_json(&file, &models_document(m)).unwrap();
    one_line_error(&quartercar(&[
        "validate",
        "--controller",
        s(&file),
        "--out",
        s(&dir),
        "--seconds",
        "20",
    ]));
    std::fs::remove_dir_all(&dir).unwrap();
}
