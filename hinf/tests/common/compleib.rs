//! COMPleib runner shared by `tests/compleib.rs` and `examples/compleib.rs`: reads the plants
//! (`shared/benchmarks/compleib/json/<NAME>.json`) and the references
//! (`shared/benchmarks/compleib/hinf_refs.json`, fields in `HINF_REFS.md`), runs `hinfsyn` and
//! judges the result by the acceptance rule of issue 4:
//! - regular plants: `|γ − gamma_ref| ≤ ref_rel_tol·gamma_ref` and the closed loop
//!   `F_l(P, K)` stable with `‖F_l‖∞ ≤ γ(1 + 1e-6)`, both recomputed HERE (not taken from the
//!   solution);
//! - singular plants: the default call must fail with `Error::Assumption` naming one of the
//!   assumptions the reference found failing; with regularization (ε·u, ε·v, and ε·x, ε·ξ
//!   when A3/A4 fail; ε relative to `‖[C1 D12]‖`, `‖[B1; D21]‖` as in the references, tried
//!   1e-3, 1e-4, 1e-5, 1e-6, 1e-2 until one passes) a controller whose closed-loop norm on the
//!   ORIGINAL plant is `≤ gamma_ref·(1 + max(0.01, ref_rel_tol))`.
#![allow(dead_code)] // each includer uses a part
#![allow(clippy::unwrap_used)] // test/example harness: a panic is the failure report

use nalgebra::DMatrix;
use robctl_hinf::{Error, GeneralizedPlant, HinfOptions, hinfsyn};
use robctl_lti::{StateSpace, hinfnorm_with};
use serde_json::Value;
use std::time::Instant;

/// The folder of the COMPleib data.
pub fn dir() -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/benchmarks/compleib/"
    ))
}

/// One entry of `hinf_refs.json`.
#[derive(Clone, Debug)]
pub struct Ref {
    pub name: String,
    pub nx: usize,
    pub status: String,
    pub regular: bool,
    /// The assumptions the reference found failing, as ZDG ids ("A1".."A4").
    pub failing: Vec<&'static str>,
    pub gamma_ref: Option<f64>,
    pub ref_rel_tol: f64,
    pub gamma_reg_ub: Option<f64>,
}

/// All references (112 plants, nx ≤ 100, increasing nx).
pub fn refs() -> Vec<Ref> {
    let text = std::fs::read_to_string(dir().join("hinf_refs.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["schema"], "compleib-hinf/1");
    v["plants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let a = &p["assumptions"];
            let mut failing = Vec::new();
            for (key, id) in [
                ("stabilizable_A_B2", "A1"),
                ("detectable_C2_A", "A1"),
                ("D12_full_column_rank", "A2"),
                ("D21_full_row_rank", "A2"),
                ("A3_rank_A_B2_C1_D12", "A3"),
                ("A4_rank_A_B1_C2_D21", "A4"),
            ] {
                if a[key] == Value::Bool(false) && !failing.contains(&id) {
                    failing.push(id);
                }
            }
            Ref {
                name: p["name"].as_str().unwrap().to_string(),
                nx: p["nx"].as_u64().unwrap() as usize,
                status: p["status"].as_str().unwrap().to_string(),
                regular: p["regular"].as_bool().unwrap_or(false),
                failing,
                gamma_ref: p["gamma_ref"].as_f64(),
                ref_rel_tol: p["ref_rel_tol"].as_f64().unwrap_or(1e-3),
                gamma_reg_ub: p["gamma_reg_ub"].as_f64(),
            }
        })
        .collect()
}

fn matrix(m: &Value) -> DMatrix<f64> {
    let shape = m["shape"].as_array().unwrap();
    let (r, c) = (
        shape[0].as_u64().unwrap() as usize,
        shape[1].as_u64().unwrap() as usize,
    );
    let mut out = DMatrix::zeros(r, c);
    if m["format"] == "coo" {
        let base = m["index_base"].as_u64().unwrap_or(0) as usize;
        let (ri, ci, vi) = (
            m["row"].as_array().unwrap(),
            m["col"].as_array().unwrap(),
            m["val"].as_array().unwrap(),
        );
        for k in 0..vi.len() {
            let (i, j) = (
                ri[k].as_u64().unwrap() as usize - base,
                ci[k].as_u64().unwrap() as usize - base,
            );
            out[(i, j)] += vi[k].as_f64().unwrap();
        }
    } else if r > 0 && c > 0 {
        let rows = m["data"].as_array().unwrap();
        for i in 0..r {
            let row = rows[i].as_array().unwrap();
            for j in 0..c {
                out[(i, j)] = row[j].as_f64().unwrap();
            }
        }
    }
    out
}

fn hcat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    m.columns_mut(0, a.ncols()).copy_from(a);
    m.columns_mut(a.ncols(), b.ncols()).copy_from(b);
    m
}

/// Stacks `[[a, b], [c, d]]`.
fn blocks(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>) -> DMatrix<f64> {
    let (r1, r2, c1, c2) = (a.nrows(), c.nrows(), a.ncols(), b.ncols());
    let mut m = DMatrix::zeros(r1 + r2, c1 + c2);
    m.view_mut((0, 0), (r1, c1)).copy_from(a);
    m.view_mut((0, c1), (r1, c2)).copy_from(b);
    m.view_mut((r1, 0), (r2, c1)).copy_from(c);
    m.view_mut((r1, c1), (r2, c2)).copy_from(d);
    m
}

/// The plant `NAME` (`D22 = 0`), with `z` scaled by `sz` and `w` by `sw` (`1, 1`: as stored).
pub fn plant_scaled(name: &str, sz: f64, sw: f64) -> GeneralizedPlant {
    let text = std::fs::read_to_string(dir().join(format!("json/{name}.json"))).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let m = &v["matrices"];
    let (a, b1, b2) = (matrix(&m["A"]), matrix(&m["B1"]), matrix(&m["B"]));
    let (c1, c2) = (matrix(&m["C1"]), matrix(&m["C"]));
    let (d11, d12, d21) = (matrix(&m["D11"]), matrix(&m["D12"]), matrix(&m["D21"]));
    let (nu, ny) = (b2.ncols(), c2.nrows());
    let b = hcat(&(b1 * sw), &b2);
    let c = hcat(&(c1 * sz).transpose(), &c2.transpose()).transpose();
    let d = blocks(
        &(d11 * (sz * sw)),
        &(d12 * sz),
        &(d21 * sw),
        &DMatrix::zeros(ny, nu),
    );
    GeneralizedPlant::new(StateSpace::new(a, b, c, d).unwrap(), ny, nu).unwrap()
}

/// The plant as stored.
pub fn plant(name: &str) -> GeneralizedPlant {
    plant_scaled(name, 1.0, 1.0)
}

fn spectral(m: &DMatrix<f64>) -> f64 {
    if m.is_empty() {
        0.0
    } else {
        m.singular_values().iter().copied().fold(0.0, f64::max)
    }
}

/// The closed-loop norm of `k` on `p`, recomputed here: `Ok(‖F_l(P, K)‖∞)` (certified upper
/// bound of `robctl_lti::hinfnorm_with`, rtol 1e-8, on balanced coordinates) if stable, else `Err(why)`.
pub fn closed_loop_norm(p: &GeneralizedPlant, k: &StateSpace) -> Result<f64, String> {
    let cl = p.sys().lft(k).map_err(|e| format!("lft: {e}"))?;
    // Balanced state coordinates (same transfer function): near-optimal controllers have huge
    // entries, and faer's Schur iteration was seen to stall on such unbalanced Hamiltonians.
    let bal = robctl_lti::balance(cl.a()).map_err(|e| format!("balance: {e}"))?;
    let dg = DMatrix::from_diagonal(&bal.scale);
    let dinv = DMatrix::from_diagonal(&bal.scale.map(|v| 1.0 / v));
    let cl = StateSpace::new(bal.a, &dinv * cl.b(), cl.c() * &dg, cl.d().clone())
        .map_err(|e| format!("balanced closed loop: {e}"))?;
    let poles = cl.poles().map_err(|e| format!("poles: {e}"))?;
    if let Some(z) = poles.iter().find(|z| z.re >= 0.0) {
        return Err(format!(
            "closed loop unstable (pole {:.3e}{:+.3e}j)",
            z.re, z.im
        ));
    }
    hinfnorm_with(&cl, 1e-8)
        .map(|h| h.upper_bound)
        .map_err(|e| format!("hinfnorm: {e}"))
}

/// Outcome of one plant.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Meets the acceptance rule.
    Pass,
    /// Does not (the reason is in `Row::note`).
    Fail,
    /// No reference to judge against (`gamma_ref` null); `Row::note` says what we got.
    NoRef,
    /// Not finished within the per-plant time limit of the full table (the run was stopped).
    Timeout,
}

impl Verdict {
    /// The table's spelling.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "**FAIL**",
            Verdict::NoRef => "no ref",
            Verdict::Timeout => "timeout",
        }
    }
}

/// One row of the table.
#[derive(Clone, Debug)]
pub struct Row {
    pub name: String,
    pub nx: usize,
    pub ref_status: String,
    pub verdict: Verdict,
    pub gamma_ref: Option<f64>,
    pub ref_rel_tol: f64,
    /// γ returned by hinfsyn (regular: the optimal γ; singular: on the regularized plant).
    pub gamma: Option<f64>,
    /// Closed-loop norm on the ORIGINAL plant, recomputed by the runner.
    pub verified: Option<f64>,
    pub secs: f64,
    pub note: String,
}

fn opts() -> HinfOptions {
    HinfOptions::default()
}

/// Runs one plant and judges it.
pub fn run(r: &Ref) -> Row {
    let t0 = Instant::now();
    let mut row = Row {
        name: r.name.clone(),
        nx: r.nx,
        ref_status: r.status.clone(),
        verdict: Verdict::Fail,
        gamma_ref: r.gamma_ref,
        ref_rel_tol: r.ref_rel_tol,
        gamma: None,
        verified: None,
        secs: 0.0,
        note: String::new(),
    };
    let p = plant(&r.name);
    let first = hinfsyn(&p, &opts());
    if r.regular {
        match first {
            Ok(sol) => {
                row.gamma = Some(sol.gamma);
                match closed_loop_norm(&p, &sol.k) {
                    Ok(norm) => {
                        row.verified = Some(norm);
                        let g_ref = r.gamma_ref.unwrap();
                        let rel = (sol.gamma - g_ref).abs() / g_ref;
                        let ok_norm = norm <= sol.gamma * (1.0 + 1e-6);
                        row.note = format!("rel. dev. {rel:.1e}");
                        if rel <= r.ref_rel_tol && ok_norm {
                            row.verdict = Verdict::Pass;
                        } else if !ok_norm {
                            row.note = format!("‖F_l‖∞ = {norm:.6e} > γ(1+1e-6)");
                        }
                    }
                    Err(why) => row.note = why,
                }
            }
            Err(e) => row.note = format!("error: {e}"),
        }
        row.secs = t0.elapsed().as_secs_f64();
        return row;
    }
    // Singular (or unstabilizable / failed): first the default error must name a failing
    // assumption.
    let named = match &first {
        Err(Error::Assumption { id, .. }) => {
            if r.failing.contains(id) {
                Some(*id)
            } else {
                row.note = format!("default: {id} reported, reference fails {:?}; ", r.failing);
                None
            }
        }
        Err(e) => {
            row.note = format!("default: not an assumption error: {e}; ");
            None
        }
        Ok(sol) => {
            row.note = format!(
                "default: no error (γ = {:.6e}), reference fails {:?}; ",
                sol.gamma, r.failing
            );
            None
        }
    };
    // Regularized, with z, w scaled to unit size so ε is relative as in the references.
    let p0 = plant(&r.name);
    let cz = hcat(&p0.c1(), &p0.d12());
    let bw = hcat(&p0.b1().transpose(), &p0.d21().transpose());
    let (sz, sw) = (
        1.0 / spectral(&cz).max(1e-300),
        1.0 / spectral(&bw).max(1e-300),
    );
    let ps = plant_scaled(&r.name, sz, sw);
    let bound = r.gamma_ref.map(|g| g * (1.0 + r.ref_rel_tol.max(0.01)));
    let mut best: Option<(f64, f64, f64)> = None; // (norm, gamma, eps)
    let mut last_err = String::new();
    for eps in [1e-3, 1e-4, 1e-5, 1e-6, 1e-2] {
        let o = HinfOptions {
            regularize: Some(eps),
            ..opts()
        };
        match hinfsyn(&ps, &o) {
            Ok(sol) => match closed_loop_norm(&p, &sol.k) {
                Ok(norm) => {
                    let g = sol.gamma / (sz * sw);
                    if best.is_none_or(|b| norm < b.0) {
                        best = Some((norm, g, eps));
                    }
                    if bound.is_some_and(|b| norm <= b) {
                        break;
                    }
                }
                Err(why) => last_err = format!("ε = {eps:e}: {why}"),
            },
            Err(e) => last_err = format!("ε = {eps:e}: {e}"),
        }
    }
    match best {
        Some((norm, g, eps)) => {
            row.gamma = Some(g);
            row.verified = Some(norm);
            match bound {
                Some(b) => {
                    if norm <= b && named.is_some() {
                        row.verdict = Verdict::Pass;
                        row.note
                            .push_str(&format!("{} named; ε = {eps:.0e}", named.unwrap_or("")));
                    } else if norm <= b {
                        row.note.push_str(&format!("ε = {eps:.0e}"));
                    } else {
                        row.note.push_str(&format!(
                            "best ‖F_l‖∞ {norm:.6e} > bound {b:.6e} (ε = {eps:.0e})"
                        ));
                    }
                }
                None => {
                    row.verdict = if named.is_some() {
                        Verdict::NoRef
                    } else {
                        Verdict::Fail
                    };
                    let ub = r
                        .gamma_reg_ub
                        .map_or("—".to_string(), |u| format!("{u:.6e}"));
                    row.note.push_str(&format!(
                        "{} named; ε = {eps:.0e}; reference reg. bound {ub}",
                        named.unwrap_or("")
                    ));
                }
            }
        }
        None => {
            if r.gamma_ref.is_none() && named.is_some() {
                row.verdict = Verdict::NoRef;
            }
            row.note.push_str(&format!(
                "{} named; regularized: no verified controller ({last_err})",
                named.unwrap_or("")
            ));
        }
    }
    row.secs = t0.elapsed().as_secs_f64();
    row
}

/// One line that carries a row from a worker process to the table (`decode` reads it back):
/// tab-separated, floats in round-trip form, the note last (tabs and newlines replaced).
pub fn encode(r: &Row) -> String {
    let f = |v: Option<f64>| v.map_or("-".to_string(), |g| format!("{g:e}"));
    format!(
        "COMPLEIB_ROW\t{}\t{}\t{}\t{}\t{}\t{}",
        r.name,
        r.verdict.label(),
        f(r.gamma),
        f(r.verified),
        r.secs,
        r.note.replace(['\t', '\n'], " ")
    )
}

/// The row of `reference` from a line that contains an [`encode`]d row (the test harness may
/// print its `test … ` prefix on the same line).
pub fn decode(line: &str, reference: &Ref) -> Option<Row> {
    let tag = "COMPLEIB_ROW\t";
    let start = line.find(tag)? + tag.len();
    let mut it = line[start..].splitn(6, '\t');
    let name = it.next()?;
    if name != reference.name {
        return None;
    }
    let verdict = match it.next()? {
        "pass" => Verdict::Pass,
        "**FAIL**" => Verdict::Fail,
        "no ref" => Verdict::NoRef,
        _ => Verdict::Timeout,
    };
    let f = |t: &str| t.parse::<f64>().ok();
    let gamma = f(it.next()?);
    let verified = f(it.next()?);
    let secs = f(it.next()?)?;
    Some(Row {
        name: name.to_string(),
        nx: reference.nx,
        ref_status: reference.status.clone(),
        verdict,
        gamma_ref: reference.gamma_ref,
        ref_rel_tol: reference.ref_rel_tol,
        gamma,
        verified,
        secs,
        note: it.next().unwrap_or("").to_string(),
    })
}

/// Seven significant digits (the references' precision), in scientific notation outside
/// `[1e-3, 1e7)`.
fn fmt_g(v: Option<f64>) -> String {
    v.map_or("—".into(), |g| {
        let a = g.abs();
        if a == 0.0 {
            "0".into()
        } else if !(1e-3..1e7).contains(&a) {
            format!("{g:.6e}")
        } else {
            let digits = (6 - a.log10().floor() as i32).clamp(0, 12) as usize;
            format!("{g:.digits$}")
        }
    })
}

/// The markdown table (plant, status, reference γ, ours, verified norm, time, note).
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| plant | nx | reference status | result | γ_ref (tol) | γ (ours) | ‖F_l(P,K)‖∞ on P | time [s] | note |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let verdict = r.verdict.label();
        let gref = r.gamma_ref.map_or("—".into(), |g| {
            format!("{} ({:.0e})", fmt_g(Some(g)), r.ref_rel_tol)
        });
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {} |\n",
            r.name,
            r.nx,
            r.ref_status,
            verdict,
            gref,
            fmt_g(r.gamma),
            fmt_g(r.verified),
            r.secs,
            r.note.replace('|', "\\|")
        ));
    }
    s
}
