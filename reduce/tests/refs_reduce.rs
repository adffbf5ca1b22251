//! The public peer reference cases of kind `reduce` (`shared/peers/refs-public/reduce.json`,
//! schema `peers-refs/1`), checked with the pass rules of `shared/peers/SCHEMA.md` §4.7.

#![allow(clippy::unwrap_used)] // Test helpers: a malformed reference file should fail loudly.

use std::path::PathBuf;

use nalgebra::DMatrix;
use robctl_lti::{Complex64, StateSpace};
use robctl_reduce::{Method, Order, balred, hankelmr, hsvd};
use serde_json::Value;

mod common;

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared")).join(rel)
}

/// Reads `reduce.json`, or every `reduce_part*.json` in part order (SCHEMA §1).
fn cases() -> Vec<Value> {
    let dir = shared("peers/refs-public");
    let single = dir.join("reduce.json");
    let mut files = Vec::new();
    if single.exists() {
        files.push(single);
    } else {
        let mut parts: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|f| f.to_str())
                    .is_some_and(|f| f.starts_with("reduce_part"))
            })
            .collect();
        parts.sort();
        files.extend(parts);
    }
    assert!(!files.is_empty(), "no reference file for reduce");
    let mut out = Vec::new();
    for f in files {
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        assert_eq!(v["schema"], "peers-refs/1");
        out.extend(v["cases"].as_array().unwrap().iter().cloned());
    }
    out
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let r = rows.len();
    let c = rows.first().map_or(0, |row| row.as_array().unwrap().len());
    DMatrix::from_fn(r, c, |i, j| rows[i][j].as_f64().unwrap())
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn sys(v: &Value) -> StateSpace {
    assert_eq!(
        v["dt"].as_f64().unwrap(),
        0.0,
        "reduce cases are continuous"
    );
    StateSpace::new(mat(&v["A"]), mat(&v["B"]), mat(&v["C"]), mat(&v["D"])).unwrap()
}

/// `Gr_freqresp` = `{re, im}`, each `[k][i][j]`.
fn frd(v: &Value) -> Vec<DMatrix<Complex64>> {
    let (re, im) = (v["re"].as_array().unwrap(), v["im"].as_array().unwrap());
    re.iter()
        .zip(im)
        .map(|(r, i)| {
            let (r, i) = (mat(r), mat(i));
            DMatrix::from_fn(r.nrows(), r.ncols(), |a, b| {
                Complex64::new(r[(a, b)], i[(a, b)])
            })
        })
        .collect()
}

/// Runs `check` on every case and reports all failures at once.
fn run(what: &str, check: impl Fn(&Value) -> Result<String, String>) {
    let mut failures = Vec::new();
    let all = cases();
    for case in &all {
        let id = case["id"].as_str().unwrap();
        match check(case) {
            Ok(msg) => eprintln!("{id}: pass ({msg})"),
            Err(msg) => failures.push(format!("{id} {:?}: {msg}", case["tags"])),
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} {what} cases failed:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
}

/// A lower bound on `‖G − Gr‖∞` near `wp`: a grid of 201 points in `[wp/√10, wp·√10]`
/// (steps of 1.2 % in ω) is swept in f64 only to LOCATE the peak, then `σ̄(G(jω) − Gr(jω))`
/// is maximized by golden section between the neighbours of the best grid point with every
/// value evaluated in double-double (`tests/common`), so the returned value is attained.
/// Plain f64 is not enough for the value itself: with `‖G − Gr‖ ≪ ‖G‖` its error
/// `ε·κ(jωI − A)·‖G‖` is 2e-5 – 2e-4 of `‖G − Gr‖` on `reduce_pub_013` (README), the size of
/// the discrepancy it must judge; it is enough for the location. A grid that misses the
/// highest peak can only LOWER the bound (the test then fails; it cannot pass wrongly).
/// 40 steps shrink the two-step bracket by 0.618⁴⁰ ≈ 4e-9.
fn sweep_max(g: &StateSpace, gr: &StateSpace, wp: f64) -> f64 {
    let w = |k: i32| wp * 10f64.powf((f64::from(k) - 100.0) / 200.0);
    let f64_err = |k: i32| {
        let s = Complex64::new(0.0, w(k));
        let e = g.evalfr(s).unwrap() - gr.evalfr(s).unwrap();
        e.svd(false, false).singular_values[0]
    };
    let best = (0..=200)
        .map(|k| (k, f64_err(k)))
        .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a })
        .0;
    let at_best = common::sigma_err_dd(g, gr, w(best));
    let (_, fm) = common::golden_max(
        |x| common::sigma_err_dd(g, gr, x),
        w((best - 1).max(0)),
        w((best + 1).min(200)),
        40,
    );
    at_best.max(fm)
}

/// The f64 evaluation error of `σ̄(G(jω) − Gr(jω))` near the peak, measured: the largest
/// relative gap between the f64 value (`evalfr`, LU) and the double-double value on the 11 grid
/// points of [`sweep_max`] around `wp`. The cancellation `‖G‖ ≫ ‖G − Gr‖` makes any f64
/// evaluation of the error system inexact at this level (the normwise first-order bound,
/// `n·ε·κ₂(jωI − A)·‖C‖‖X‖/‖G − Gr‖`, is 3.5 on `reduce_pub_013`: true but useless), and our
/// `hinfnorm` is one more f64 evaluation of the same system.
fn f64_eval_error(g: &StateSpace, gr: &StateSpace, wp: f64) -> f64 {
    (-5..=5)
        .map(|k: i32| {
            let w = wp * 10f64.powf(f64::from(k) / 200.0);
            let s = Complex64::new(0.0, w);
            let e = g.evalfr(s).unwrap() - gr.evalfr(s).unwrap();
            let f = e.svd(false, false).singular_values[0];
            let d = common::sigma_err_dd(g, gr, w);
            (f - d).abs() / d
        })
        .fold(0.0, f64::max)
}

#[test]
fn refs_hsv() {
    run("reduce/hsv", |case| {
        let g = sys(&case["inputs"]["sys"]);
        let want = vecf(&case["expected"]["hsv"]);
        let got = hsvd(&g).map_err(|e| e.to_string())?.hsv;
        if got.len() != want.len() {
            return Err(format!("{} values, expected {}", got.len(), want.len()));
        }
        let n = want.len() as f64;
        let mut worst: f64 = 0.0;
        for (i, (s, r)) in got.iter().zip(&want).enumerate() {
            let tol = 1e-9 * r + 1e-12 * n * want[0];
            let ratio = (s - r).abs() / tol;
            if ratio > 1.0 {
                return Err(format!(
                    "σ[{i}] = {s:.15e}, reference {r:.15e} (|Δ|/tol {ratio:.2})"
                ));
            }
            worst = worst.max(ratio);
        }
        Ok(format!("max |Δσ|/tol = {worst:.3}"))
    });
}

#[test]
fn refs_balanced_truncation() {
    run("reduce/balanced_truncation", |case| {
        let g = sys(&case["inputs"]["sys"]);
        let tol = &case["tol"];
        let rel_fr = tol["bt_Gr_freqresp_rel"].as_f64().unwrap();
        let rel_err = tol["bt_err_hinf_rel"].as_f64().unwrap();
        let mut msg = Vec::new();
        for bt in case["expected"]["balanced_truncation"].as_array().unwrap() {
            let r = bt["order"].as_u64().unwrap() as usize;
            for method in [Method::SqrtBalanced, Method::BalancingFree] {
                let red = balred(&g, Order::Fixed(r), method).map_err(|e| e.to_string())?;
                if red.sys.nx() != r {
                    return Err(format!("order {r} {method:?}: got {} states", red.sys.nx()));
                }
                let w = vecf(&bt["freqs"]);
                let want = frd(&bt["Gr_freqresp"]);
                let got = red.sys.freqresp(&w).map_err(|e| e.to_string())?;
                let mut worst: f64 = 0.0;
                for (k, (gk, wk)) in got.responses().iter().zip(&want).enumerate() {
                    let scale = wk.iter().map(|z| z.norm()).fold(0.0, f64::max);
                    let dev = (gk - wk).iter().map(|z| z.norm()).fold(0.0, f64::max);
                    if dev > rel_fr * scale {
                        return Err(format!(
                            "order {r} {method:?}: Gr(j·{}) off by {:.3e} relative",
                            w[k],
                            dev / scale
                        ));
                    }
                    worst = worst.max(dev / scale);
                }
                let e_ref = bt["err_hinf"].as_f64().unwrap();
                let e_rel = (red.err_hinf - e_ref).abs() / e_ref;
                let mut note = "";
                if e_rel > rel_err {
                    // A certified lower bound: σ_max(G(jω) − Gr(jω)) evaluated in
                    // double-double (exact to far below ‖G − Gr‖∞) on a fine grid around
                    // the peer's peak. If it exceeds the reference by more than the
                    // tolerance, the reference underestimates the supremum.
                    let wp = bt["err_peak_freq"].as_f64().unwrap();
                    let sweep = sweep_max(&g, &red.sys, wp);
                    // Ours is an f64 norm of the error system (evaluated through the Schur
                    // form, not by LU), so it may sit below the attained value by an
                    // evaluation error of the measured size η, with either sign: allowed 2η
                    // (η is a sample of 11 points, ours a different rounding path). Until
                    // 2026-12 this was 1e-9, which held only because ours happened to round up.
                    let eta = f64_eval_error(&g, &red.sys, wp);
                    if sweep > e_ref * (1.0 + rel_err) && red.err_hinf >= sweep * (1.0 - 2.0 * eta)
                    {
                        note = " (reference below the sweep lower bound)";
                        eprintln!(
                            "{}: order {r} {method:?}: reference ‖G − Gr‖∞ = {e_ref:.10e} is \
                             below an attained σ̄(G − Gr) = {sweep:.10e} (double-double); ours {:.10e} \
                             (f64 evaluation error measured near the peak: {eta:.1e} relative)",
                            case["id"], red.err_hinf
                        );
                    }
                }
                if e_rel > rel_err && note.is_empty() {
                    return Err(format!(
                        "order {r} {method:?}: ‖G − Gr‖∞ = {:.12e}, reference {e_ref:.12e} \
                         (rel {e_rel:.2e})",
                        red.err_hinf
                    ));
                }
                let lo = bt["lower_bound_sigma_r+1"].as_f64().unwrap();
                let hi = bt["upper_bound_2sum_tail"].as_f64().unwrap();
                // hinfnorm is accurate to its rtol (1e-9 relative, say), hence the slack.
                if red.err_hinf < lo * (1.0 - 1e-9) || red.err_hinf > hi * (1.0 + 1e-9) {
                    return Err(format!(
                        "order {r} {method:?}: ‖G − Gr‖∞ = {:.6e} outside [{lo:.6e}, {hi:.6e}]",
                        red.err_hinf
                    ));
                }
                msg.push(format!(
                    "r={r} {method:?} fr {worst:.1e} err {e_rel:.1e}{note}"
                ));
            }
        }
        Ok(msg.join("; "))
    });
}

#[test]
fn refs_hankel_norm_approx() {
    run("reduce/hankel_norm_approx", |case| {
        let g = sys(&case["inputs"]["sys"]);
        let hsv = vecf(&case["expected"]["hsv"]);
        let mut msg = Vec::new();
        for h in case["expected"]["hankel_norm_approx"].as_array().unwrap() {
            let r = h["order"].as_u64().unwrap() as usize;
            let approx = hankelmr(&g, Order::Fixed(r)).map_err(|e| format!("order {r}: {e}"))?;
            let gh = &approx.reduced.sys;
            if gh.nx() != r {
                return Err(format!("order {r}: got {} states", gh.nx()));
            }
            let err = (&g - gh).map_err(|e| e.to_string())?;
            let hank = hsvd(&err).map_err(|e| e.to_string())?.hsv[0];
            let rel = (hank - hsv[r]).abs() / hsv[r];
            // SCHEMA §4.7: where the peer itself lost accuracy only the bounds are checked;
            // the Hankel-norm deviation is still printed.
            let consistent = h["peer_consistent_with_theory"].as_bool().unwrap_or(true);
            if consistent && rel > 1e-6 {
                return Err(format!(
                    "order {r}: ‖G − Gh‖_H = {hank:.12e}, σ_(r+1) = {:.12e} (rel {rel:.2e})",
                    hsv[r]
                ));
            }
            let lo = hsv[r];
            let hi = 2.0 * hsv[r..].iter().sum::<f64>();
            let e = approx.reduced.err_hinf;
            if e < lo * (1.0 - 1e-9) || e > hi * (1.0 + 1e-9) {
                return Err(format!(
                    "order {r}: ‖G − Gh‖∞ = {e:.6e} outside [{lo:.6e}, {hi:.6e}]"
                ));
            }
            if e > approx.reduced.bound * (1.0 + 1e-9) {
                return Err(format!(
                    "order {r}: ‖G − Gh‖∞ = {e:.6e} above the returned bound {:.6e}",
                    approx.reduced.bound
                ));
            }
            let glover = h["glover_bound_sum_distinct_tail"]
                .as_f64()
                .unwrap_or(f64::NAN);
            msg.push(format!(
                "r={r}{} hankel rel {rel:.1e}, ‖E‖∞/σ = {:.4}, Σdistinct/σ = {:.4}",
                if consistent {
                    ""
                } else {
                    " (peer inconsistent: bounds only)"
                },
                e / lo,
                glover / lo
            ));
        }
        Ok(msg.join("; "))
    });
}
