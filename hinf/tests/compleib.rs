//! COMPleib (`shared/benchmarks/compleib/`, references `hinf_refs.json`, fields in
//! `HINF_REFS.md`): hinfsyn on the plants with nx ≤ 100, judged by the acceptance rule of
//! issue 4 as implemented in `common/compleib.rs` (γ and closed-loop norm recomputed there on
//! the ORIGINAL plant, never taken from the solution: SB10AD's own γ was wrong on EB1 and LAH).
//!
//! - Fast part (normal test suite): the 16 regular plants, and the singular plants with
//!   nx ≤ 30, whose default call must name a failing assumption and whose regularized
//!   design must meet the reference on the original plant.
//! - Full part (ignored, release): all 112 plants, each in its own worker process (this test
//!   binary re-run with `COMPLEIB_PLANT=<name>`) so that a per-plant time limit can stop it;
//!   prints the Markdown table of `README.md` and writes it to `$CARGO_TARGET_TMPDIR`.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

#[path = "common/compleib.rs"]
mod compleib;

use compleib::{Ref, Row, Verdict};
use robctl_hinf::{Error, HinfOptions, hinfsyn};
use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn reference(name: &str) -> Ref {
    compleib::refs()
        .into_iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("{name} is not in hinf_refs.json"))
}

/// Runs `refs` and asserts that every one passes, printing all rows first.
fn assert_all_pass(refs: &[Ref]) {
    let rows: Vec<Row> = refs.iter().map(compleib::run).collect();
    println!("{}", compleib::table(&rows));
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| r.verdict != Verdict::Pass)
        .map(|r| format!("{}: {:?}, {}", r.name, r.verdict, r.note))
        .collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

/// Size caps of the fast part (debug build, about 15 s of CPU in all, LAH alone 8 s): every
/// regular plant, and the singular ones up to nx = 30; DLR2, DLR3 (nx 40, 5 s each in debug)
/// and the plants of nx 55–82 are left to the full table.
const FAST_REGULAR_NX: usize = 48;
const FAST_SINGULAR_NX: usize = 30;

/// All 16 regular plants (nx ≤ 48): the γ-iteration must end within
/// `ref_rel_tol` (1e-3) of the certified Riccati optimum of the references, with `F_l(P, K)`
/// stable and `‖F_l‖∞ ≤ γ(1 + 1e-6)` recomputed by the runner. The bisection tolerance
/// (1e-4) is ten times finer than the reference tolerance, so a pass is decided by the
/// existence test, not by where the bisection happens to stop.
#[test]
fn regular_plants_reach_the_reference_gamma_with_a_verified_closed_loop() {
    let refs: Vec<Ref> = compleib::refs()
        .into_iter()
        .filter(|r| r.regular && r.nx <= FAST_REGULAR_NX)
        .collect();
    assert_eq!(refs.len(), 16);
    assert_all_pass(&refs);
}

/// Every non-regular plant with nx ≤ 30 (89 plants, among them the unstabilizable REA4): by
/// default hinfsyn must refuse with `Error::Assumption` naming an assumption the reference
/// found failing (A1–A4 are decided independently there, by SLICOT AB01ND/AB08ND), and an
/// A2 message must point to the regularization.
#[test]
fn singular_plants_up_to_nx_30_name_the_failed_assumption() {
    let refs: Vec<Ref> = compleib::refs()
        .into_iter()
        .filter(|r| !r.regular && r.nx <= FAST_SINGULAR_NX)
        .collect();
    assert_eq!(refs.len(), 89);
    let mut bad = Vec::new();
    for r in &refs {
        assert!(!r.failing.is_empty(), "{}: {r:?}", r.name);
        match hinfsyn(&compleib::plant(&r.name), &HinfOptions::default()) {
            Err(Error::Assumption { id, why }) => {
                if !r.failing.contains(&id) {
                    bad.push(format!(
                        "{}: {id} reported, reference fails {:?}",
                        r.name, r.failing
                    ));
                } else if id == "A2" && !why.contains("regularize") {
                    bad.push(format!(
                        "{}: A2 without the regularization hint: {why}",
                        r.name
                    ));
                }
            }
            other => bad.push(format!(
                "{}: expected an assumption error, got {other:?}",
                r.name
            )),
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

/// The singular plants with nx ≤ 30 that have a reference (75): the controller of the
/// ε-regularized plant, verified on the ORIGINAL plant by the runner, must reach
/// `gamma_ref·(1 + max(0.01, ref_rel_tol))`. Regularization moves the optimum by O(ε)
/// (ε ≤ 1e-3 relative to `‖[C1 D12]‖`, `‖[B1; D21]‖`) and each reference agrees with a
/// certified bound of the same regularization family (or its tolerance covers the
/// difference), so the 1 % margin is met for a mathematical reason, not by tuning.
#[test]
fn singular_plants_up_to_nx_30_regularized_meet_the_reference_on_the_original_plant() {
    let refs: Vec<Ref> = compleib::refs()
        .into_iter()
        .filter(|r| !r.regular && r.nx <= FAST_SINGULAR_NX && r.gamma_ref.is_some())
        .collect();
    assert_eq!(refs.len(), 75);
    assert_all_pass(&refs);
}

/// Per-plant wall-time limit of the full table (release build), in seconds; override with
/// `COMPLEIB_LIMIT_S`. A plant that does not finish is stopped and reported as `timeout`.
const LIMIT_S: f64 = 300.0;

/// Runs `r` in a worker process (this binary, `COMPLEIB_PLANT=<name>`) and stops it after
/// `limit` seconds.
fn run_in_worker(r: &Ref, limit: f64) -> Row {
    let t0 = Instant::now();
    let failed = |verdict: Verdict, secs: f64, note: String| Row {
        name: r.name.clone(),
        nx: r.nx,
        ref_status: r.status.clone(),
        verdict,
        gamma_ref: r.gamma_ref,
        ref_rel_tol: r.ref_rel_tol,
        gamma: None,
        verified: None,
        secs,
        note,
    };
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "full_table",
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("COMPLEIB_PLANT", &r.name)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut out = String::new();
            child
                .stdout
                .take()
                .unwrap()
                .read_to_string(&mut out)
                .unwrap();
            if let Some(row) = out.lines().find_map(|l| compleib::decode(l, r)) {
                return row;
            }
            let mut err = String::new();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            let last = err
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("");
            return failed(
                Verdict::Fail,
                t0.elapsed().as_secs_f64(),
                format!("worker ended ({status}) without a row: {last}"),
            );
        }
        if t0.elapsed().as_secs_f64() > limit {
            // The worker is our own child; stop it by its handle.
            child.kill().unwrap();
            child.wait().unwrap();
            return failed(
                Verdict::Timeout,
                t0.elapsed().as_secs_f64(),
                format!("stopped after the per-plant limit of {limit:.0} s"),
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The full table: all 112 plants (nx ≤ 100), each with a time limit. Fails if any plant
/// fails its criterion or times out (the failures are listed in the README's Known issues).
#[test]
#[ignore = "slow: full COMPleib table, run with --release -- --ignored"]
fn full_table() {
    if let Ok(name) = std::env::var("COMPLEIB_PLANT") {
        // Worker mode: one plant, one row on stdout.
        println!("{}", compleib::encode(&compleib::run(&reference(&name))));
        return;
    }
    let limit = std::env::var("COMPLEIB_LIMIT_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(LIMIT_S);
    let only: Vec<String> = std::env::var("COMPLEIB_ONLY")
        .map(|s| s.split(',').map(str::to_string).collect())
        .unwrap_or_default();
    let refs: Vec<Ref> = compleib::refs()
        .into_iter()
        .filter(|r| only.is_empty() || only.contains(&r.name))
        .collect();
    let mut rows = Vec::new();
    for r in &refs {
        let row = run_in_worker(r, limit);
        eprintln!(
            "{:<10} nx {:>3} {:<8} γ {:?} norm {:?} {:.2} s {}",
            row.name,
            row.nx,
            row.verdict.label(),
            row.gamma,
            row.verified,
            row.secs,
            row.note
        );
        rows.push(row);
    }
    let count = |v: &Verdict, regular: bool| {
        rows.iter()
            .zip(&refs)
            .filter(|(row, r)| &row.verdict == v && r.regular == regular)
            .count()
    };
    let no_ref_with_k = rows
        .iter()
        .filter(|r| r.verdict == Verdict::NoRef && r.verified.is_some())
        .count();
    let summary = format!(
        "regular ({}): {} pass, {} fail, {} timeout; singular/other ({}): {} pass, {} fail, \
         {} timeout, {} without reference (default error named; {no_ref_with_k} of them with a \
         controller verified on P); per-plant limit {limit:.0} s; total time {:.1} s",
        refs.iter().filter(|r| r.regular).count(),
        count(&Verdict::Pass, true),
        count(&Verdict::Fail, true),
        count(&Verdict::Timeout, true),
        refs.iter().filter(|r| !r.regular).count(),
        count(&Verdict::Pass, false),
        count(&Verdict::Fail, false),
        count(&Verdict::Timeout, false),
        count(&Verdict::NoRef, false),
        rows.iter().map(|r| r.secs).sum::<f64>()
    );
    let table = compleib::table(&rows);
    println!("{table}\n{summary}");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("compleib.md");
    std::fs::write(&out, format!("{table}\n{summary}\n")).unwrap();
    eprintln!("table written to {}", out.display());
    let bad: Vec<String> = rows
        .iter()
        .filter(|r| matches!(r.verdict, Verdict::Fail | Verdict::Timeout))
        .map(|r| format!("{}: {}", r.name, r.note))
        .collect();
    assert!(bad.is_empty(), "{} plants fail: {bad:#?}", bad.len());
}
