//! Joining the two sides' timings into ratios, and the Markdown report: the ratio table and,
//! below it, what each side returned (so a ratio is only read when both solved the same
//! problem, and a peer whose answer is wrong is seen to be wrong).

use super::problems::ROUTINES;
use serde_json::{Value, json};

/// One row of `ratios.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ratio {
    /// Routine name, as in the issues' targets.
    pub routine: String,
    /// Size (state dimension; samples per channel for `h1`).
    pub n: usize,
    /// robctl median per call in seconds.
    pub robctl_s: Option<f64>,
    /// The peer's name (routine and options).
    pub peer: String,
    /// The peer's median per call in seconds.
    pub peer_s: Option<f64>,
    /// Why there is no peer time (error or unavailable), if so.
    pub peer_note: Option<String>,
}

impl Ratio {
    /// robctl time / peer time, when both exist.
    pub fn ratio(&self) -> Option<f64> {
        match (self.robctl_s, self.peer_s) {
            (Some(r), Some(p)) if p > 0.0 => Some(r / p),
            _ => None,
        }
    }

    /// The `ratios.json` record (`{"routine","n","robctl_s","peer","peer_s","ratio"}`).
    pub fn to_json(&self) -> Value {
        json!({"routine": self.routine, "n": self.n, "robctl_s": self.robctl_s, "peer": self.peer,
               "peer_s": self.peer_s, "ratio": self.ratio()})
    }
}

fn matches(v: &Value, r: &str, n: usize) -> bool {
    v["routine"] == r && v["n"].as_u64() == Some(n as u64)
}

/// Joins the Rust timings with the peers' (one row per peer; a routine without a peer
/// measurement gets a row with `peer_s = null`).
pub fn join(rust: &[Value], peers: &[Value], plan: &[(String, Vec<usize>)]) -> Vec<Ratio> {
    let mut out = Vec::new();
    for (r, sizes) in plan {
        for &n in sizes {
            let robctl_s = rust
                .iter()
                .find(|v| matches(v, r, n))
                .and_then(|v| v["median_s"].as_f64());
            let mine: Vec<&Value> = peers.iter().filter(|v| matches(v, r, n)).collect();
            if mine.is_empty() {
                out.push(Ratio {
                    routine: r.clone(),
                    n,
                    robctl_s,
                    peer: "(none)".into(),
                    peer_s: None,
                    peer_note: None,
                });
            }
            for p in mine {
                let note = p
                    .get("unavailable")
                    .or_else(|| p.get("error"))
                    .and_then(Value::as_str)
                    .map(str::to_string);
                out.push(Ratio {
                    routine: r.clone(),
                    n,
                    robctl_s,
                    peer: p["peer"].as_str().unwrap_or("?").into(),
                    peer_s: p["median_s"].as_f64(),
                    peer_note: note,
                });
            }
        }
    }
    out
}

fn ms(x: Option<f64>) -> String {
    x.map_or_else(|| "missing".into(), |s| format!("{:.4}", s * 1e3))
}

fn e3(x: Option<f64>) -> String {
    x.map_or_else(|| "?".into(), |v| format!("{v:.6e}"))
}

/// Largest relative difference of two lists of numbers (element by element, relative to
/// the larger magnitude); `None` when a list is missing or the lengths differ.
fn max_rel_diff(a: &Value, b: &Value) -> Option<f64> {
    let (a, b) = (a.as_array()?, b.as_array()?);
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let (x, y) = (x.as_f64()?, y.as_f64()?);
            Some((x - y).abs() / x.abs().max(y.abs()).max(1e-300))
        })
        .try_fold(0.0f64, |m, d| d.map(|d| m.max(d)))
}

/// Largest `|H_a − H_b| / |H_b|` over the reported H1 bins and entries.
fn h1_diff(a: &Value, b: &Value) -> Option<f64> {
    let (a, b) = (a.as_array()?, b.as_array()?);
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let mut worst = 0.0f64;
    for (ba, bb) in a.iter().zip(b) {
        let (ba, bb) = (ba.as_array()?, bb.as_array()?);
        if ba.len() != bb.len() {
            return None;
        }
        for (x, y) in ba.iter().zip(bb) {
            let (xr, xi, yr, yi) = (
                x[0].as_f64()?,
                x[1].as_f64()?,
                y[0].as_f64()?,
                y[1].as_f64()?,
            );
            let d = ((xr - yr).powi(2) + (xi - yi).powi(2)).sqrt();
            worst = worst.max(d / (yr * yr + yi * yi).sqrt().max(1e-300));
        }
    }
    Some(worst)
}

/// What the two sides returned for one (routine, size), as one line; `None` when there is
/// nothing to compare.
pub fn check_line(routine: &str, n: usize, rust: &[Value], peers: &[Value]) -> Option<String> {
    let mine = rust.iter().find(|v| matches(v, routine, n));
    let r = mine.map(|v| &v["result"]);
    let theirs: Vec<&Value> = peers
        .iter()
        .filter(|v| matches(v, routine, n) && v.get("result").is_some())
        .collect();
    let err = mine.and_then(|v| v["error"].as_str());
    let mut parts = Vec::new();
    if let Some(err) = err {
        parts.push(format!("robctl error: {err}"));
    }
    match routine {
        "care" | "dare" => {
            if let Some(r) = r.and_then(|r| r["residual_rel"].as_f64()) {
                parts.push(format!("robctl residual {r:.1e}"));
            }
            for p in &theirs {
                if let Some(x) = p["result"]["residual_rel"].as_f64() {
                    parts.push(format!("{} residual {x:.1e}", p["peer"].as_str()?));
                }
            }
        }
        "hinfsyn" => {
            if let Some(r) = r.filter(|r| r["gamma"].is_number()) {
                parts.push(format!(
                    "robctl γ = {}, ‖F_l(P,K)‖∞ = {}, max Re λ(cl) = {:.3e}, K order {}",
                    e3(r["gamma"].as_f64()),
                    e3(r["cl_norm"].as_f64()),
                    r["cl_max_re"].as_f64().unwrap_or(f64::NAN),
                    r["k_order"]
                ));
            }
            for p in &theirs {
                let q = &p["result"];
                parts.push(format!(
                    "{}: reported γ = {}, ‖F_l(P,K)‖∞ = {}, max Re λ(cl) = {:.3e}{}",
                    p["peer"].as_str()?,
                    e3(q["gamma"].as_f64()),
                    e3(q["cl_norm"].as_f64()),
                    q["cl_max_re"].as_f64().unwrap_or(f64::NAN),
                    match (q["gamma"].as_f64(), q["cl_norm"].as_f64()) {
                        (Some(g), Some(c)) if c > g * (1.0 + 1e-6) => " — its γ is NOT achieved",
                        _ => "",
                    }
                ));
            }
        }
        "hsvd" => {
            for p in &theirs {
                if let Some(d) = r.and_then(|r| max_rel_diff(&r["hsv"], &p["result"]["hsv"])) {
                    parts.push(format!(
                        "σ₁…σ₅ vs {}: max rel. diff {d:.1e}",
                        p["peer"].as_str()?
                    ));
                }
            }
        }
        "balred" | "hankelmr" => {
            if let Some(r) = r.filter(|r| r["err_hinf"].is_number()) {
                parts.push(format!(
                    "robctl order {}, ‖G − Gr‖∞ = {} (bound {})",
                    r["nr"],
                    e3(r["err_hinf"].as_f64()),
                    e3(r["bound"].as_f64())
                ));
            }
            for p in &theirs {
                let q = &p["result"];
                parts.push(format!(
                    "{}: order {}, ‖G − Gr‖∞ = {}",
                    p["peer"].as_str()?,
                    q["nr"],
                    e3(q["err_hinf"].as_f64())
                ));
            }
        }
        "h1" => {
            for p in &theirs {
                if let Some(d) = r.and_then(|r| h1_diff(&r["h_bins"], &p["result"]["h_bins"])) {
                    parts.push(format!(
                        "H at the check bins vs {}: max rel. diff {d:.1e}",
                        p["peer"].as_str()?
                    ));
                }
            }
        }
        _ => {}
    }
    (!parts.is_empty()).then(|| format!("- {routine} n={n}: {}", parts.join("; ")))
}

/// The Markdown report: the ratio table, the missing routines, and the checks.
pub fn markdown(rows: &[Ratio], header: &str, checks: &[String]) -> String {
    let mut s = format!(
        "{header}\n\n| routine | n | robctl [ms] | peer | peer [ms] | ratio robctl/peer |\n|---|---:|---:|---|---:|---:|\n"
    );
    for r in rows {
        let peer_ms = match (&r.peer_s, &r.peer_note) {
            (None, Some(_)) => "n/a".to_string(),
            _ => ms(r.peer_s),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.routine,
            r.n,
            ms(r.robctl_s),
            r.peer,
            peer_ms,
            r.ratio().map_or_else(|| "–".into(), |x| format!("{x:.2}"))
        ));
    }
    let missing: Vec<&str> = ROUTINES
        .iter()
        .copied()
        .filter(|r| {
            rows.iter().any(|x| x.routine == *r)
                && rows
                    .iter()
                    .filter(|x| x.routine == *r)
                    .all(|x| x.robctl_s.is_none())
        })
        .collect();
    if !missing.is_empty() {
        s.push_str(&format!(
            "\nMissing on the robctl side (no ratio): {}.\n",
            missing.join(", ")
        ));
    }
    let mut notes: Vec<String> = rows
        .iter()
        .filter_map(|r| {
            r.peer_note
                .as_ref()
                .filter(|_| r.peer_s.is_none())
                .map(|w| format!("- {} n={} {}: {w}", r.routine, r.n, r.peer))
        })
        .collect();
    notes.dedup();
    if !notes.is_empty() {
        s.push_str("\nPeers without a time (`n/a`):\n\n");
        s.push_str(&notes.join("\n"));
        s.push('\n');
    }
    if !checks.is_empty() {
        s.push_str("\nWhat each side returned (computed outside the timed region):\n\n");
        s.push_str(&checks.join("\n"));
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(r: &[&str], n: &[usize]) -> Vec<(String, Vec<usize>)> {
        r.iter().map(|r| (r.to_string(), n.to_vec())).collect()
    }

    #[test]
    fn join_lists_missing_rust_sides() {
        let rust = vec![json!({"routine": "lyap", "n": 10, "median_s": 2e-5})];
        let peers = vec![
            json!({"routine": "lyap", "n": 10, "peer": "slycot.sb03md", "median_s": 1e-5}),
            json!({"routine": "hsvd", "n": 10, "peer": "control.hsvd", "median_s": 3e-4}),
            json!({"routine": "hankelmr", "n": 10, "peer": "AB09CD", "unavailable": "no libslicot"}),
        ];
        let rows = join(
            &rust,
            &peers,
            &plan(&["lyap", "hsvd", "h1", "hankelmr"], &[10]),
        );
        assert_eq!(rows.len(), 4);
        assert!((rows[0].ratio().expect("both sides") - 2.0).abs() < 1e-12);
        assert_eq!(rows[1].robctl_s, None);
        assert_eq!(rows[1].to_json()["ratio"], Value::Null);
        assert_eq!(rows[2].peer_s, None);
        assert_eq!(rows[3].peer_note.as_deref(), Some("no libslicot"));
        let md = markdown(&rows, "h", &[]);
        assert!(
            md.contains("Missing on the robctl side (no ratio): hsvd, hankelmr, h1."),
            "{md}"
        );
        assert!(md.contains("- hankelmr n=10 AB09CD: no libslicot"), "{md}");
    }

    #[test]
    fn hinfsyn_check_flags_a_gamma_that_is_not_achieved() {
        let rust = vec![json!({"routine": "hinfsyn", "n": 10, "median_s": 1e-3,
            "result": {"gamma": 2.0, "cl_norm": 1.9999, "cl_max_re": -0.1, "k_order": 10}})];
        let peers = vec![
            json!({"routine": "hinfsyn", "n": 10, "peer": "slycot.sb10ad",
            "median_s": 2e-3, "result": {"gamma": 1.5, "cl_norm": 2.1, "cl_max_re": -0.2}}),
        ];
        let line = check_line("hinfsyn", 10, &rust, &peers).expect("a line");
        assert!(line.contains("its γ is NOT achieved"), "{line}");
        assert!(
            line.starts_with("- hinfsyn n=10: robctl γ = 2.000000e0"),
            "{line}"
        );
    }

    #[test]
    fn relative_differences() {
        assert_eq!(
            max_rel_diff(&json!([1.0, 2.0]), &json!([1.0, 2.0])),
            Some(0.0)
        );
        let d = max_rel_diff(&json!([1.0, 2.0]), &json!([1.0, 2.2])).expect("same length");
        assert!((d - 0.2 / 2.2).abs() < 1e-15);
        assert_eq!(max_rel_diff(&json!([1.0]), &json!([1.0, 2.0])), None);
        let h = h1_diff(&json!([[[3.0, 4.0]]]), &json!([[[3.0, 4.5]]])).expect("h");
        assert!((h - 0.5 / (9.0f64 + 20.25).sqrt()).abs() < 1e-15);
    }
}
