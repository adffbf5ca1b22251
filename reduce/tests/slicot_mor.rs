//! SLICOT / NICONET model-reduction benchmarks (`shared/benchmarks/slicot-mor/json`):
//! Hankel singular values against the published ones (Chahlaoui & Van Dooren 2002), and the
//! bounds `σ_{k+1} ≤ ‖G − G_k‖∞ ≤ 2Σtail` for balanced truncation at a few orders.

#![allow(clippy::unwrap_used)] // Test helpers: a malformed reference file should fail loudly.

use std::path::PathBuf;

use nalgebra::DMatrix;
use robctl_lti::StateSpace;
use robctl_reduce::{Method, Order, balred, hankelmr, hsvd};
use serde_json::Value;

fn load(name: &str) -> Value {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/benchmarks/slicot-mor/json"
    ))
    .join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Dense `{shape, data}` (row-major) or sparse `{shape, format: "coo", row, col, val}`.
fn mat(v: &Value) -> DMatrix<f64> {
    let shape: Vec<usize> = v["shape"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect();
    let (r, c) = (shape[0], shape[1]);
    if v["format"] == "coo" {
        let base = v["index_base"].as_u64().unwrap_or(0) as usize;
        let mut m = DMatrix::zeros(r, c);
        let (rows, cols, vals) = (
            v["row"].as_array().unwrap(),
            v["col"].as_array().unwrap(),
            v["val"].as_array().unwrap(),
        );
        for k in 0..vals.len() {
            let i = rows[k].as_u64().unwrap() as usize - base;
            let j = cols[k].as_u64().unwrap() as usize - base;
            m[(i, j)] += vals[k].as_f64().unwrap();
        }
        m
    } else {
        let d = v["data"].as_array().unwrap();
        DMatrix::from_fn(r, c, |i, j| d[i][j].as_f64().unwrap())
    }
}

fn model(v: &Value) -> StateSpace {
    let m = &v["matrices"];
    let (a, b, c) = (mat(&m["A"]), mat(&m["B"]), mat(&m["C"]));
    let d = if m["D"].is_null() {
        DMatrix::zeros(c.nrows(), b.ncols())
    } else {
        mat(&m["D"])
    };
    StateSpace::new(a, b, c, d).unwrap()
}

/// HSVs vs published (relative 1e-8 for σᵢ ≥ 1e-10·σ₁), then BT and HNA bounds at `orders`.
fn check(name: &str, orders: &[usize], hsv_rel: f64) {
    let v = load(name);
    let g = model(&v);
    let want: Vec<f64> = v["reference"]["hankel_singular_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let got = hsvd(&g).unwrap().hsv;
    let mut worst: f64 = 0.0;
    let mut counted = 0;
    for (i, (s, w)) in got.iter().zip(&want).enumerate() {
        if *w < 1e-10 * want[0] {
            break;
        }
        let rel = (s - w).abs() / w;
        worst = worst.max(rel);
        counted += 1;
        if rel > hsv_rel {
            eprintln!(
                "{name}: σ[{i}] = {s:.15e} vs published {w:.15e} (rel {rel:.2e}, σ/σ₁ = {:.1e})",
                w / want[0]
            );
        }
    }
    eprintln!(
        "{name}: n = {}, {counted} HSVs ≥ 1e-10·σ₁ agree to {worst:.2e} relative",
        g.nx()
    );
    // Backward-stable σᵢ carry absolute errors ~ n·ε·σ₁ (Weyl), so below the relative
    // target the rule is |Δσᵢ| ≤ hsv_rel·σᵢ + n·ε·σ₁ (the SCHEMA §4.7 form); the pure relative
    // deviation is printed above.
    let slack = got.len() as f64 * f64::EPSILON * want[0];
    for (i, (s, w)) in got.iter().zip(&want).enumerate().take(counted) {
        assert!(
            (s - w).abs() <= hsv_rel * w + slack,
            "{name}: σ[{i}] = {s:.15e} vs published {w:.15e}"
        );
    }
    // G − G_k is formed by subtraction: rounding of order n·ε·σ₁ is added to both bounds.
    let floor = 10.0 * g.nx() as f64 * f64::EPSILON * got[0];
    for &k in orders {
        let red = balred(&g, Order::Fixed(k), Method::SqrtBalanced).unwrap();
        let (lo, hi) = (got[k], red.bound);
        assert!(
            red.err_hinf >= lo * (1.0 - 1e-8) - floor && red.err_hinf <= hi * (1.0 + 1e-8) + floor,
            "{name} BT k={k}: {:.6e} not in [{lo:.6e}, {hi:.6e}]",
            red.err_hinf
        );
        let h = hankelmr(&g, Order::Fixed(k)).unwrap();
        assert!(
            h.reduced.err_hinf >= lo * (1.0 - 1e-8)
                && h.reduced.err_hinf <= 2.0 * got[k..].iter().sum::<f64>() * (1.0 + 1e-8) + floor,
            "{name} HNA k={k}: {:.6e}",
            h.reduced.err_hinf
        );
        eprintln!(
            "{name} k={k}: σ_(k+1) = {lo:.4e}, BT ‖E‖∞ = {:.4e} (bound {hi:.4e}), HNA ‖E‖∞ = {:.4e} (bound {:.4e})",
            red.err_hinf, h.reduced.err_hinf, h.reduced.bound
        );
    }
}

#[test]
fn build_48() {
    check("build", &[5, 10, 20], 1e-8);
}

#[test]
fn pde_84() {
    check("pde", &[2, 4, 6], 1e-8);
}

#[test]
fn cdplayer_120() {
    check("CDplayer", &[10, 20, 40], 1e-8);
}

#[test]
#[ignore = "slow: n = 200 in a debug build"]
fn heat_200() {
    check("heat-cont", &[5, 10], 1e-8);
}

#[test]
#[ignore = "slow: n = 270 in a debug build (3.6 s in release: cargo test --release -p robctl-reduce --test slicot_mor -- --ignored)"]
fn iss_270() {
    check("iss", &[10, 20, 40], 1e-8);
}

#[test]
#[ignore = "slow: n = 348 in a debug build"]
fn beam_348() {
    check("beam", &[10, 20, 40], 1e-8);
}

/// Worst relative HSV deviation from the published values over σᵢ ≥ 1e-10·σ₁, and the count.
fn hsv_agreement(name: &str) -> (f64, usize, usize) {
    let v = load(name);
    let g = model(&v);
    let want: Vec<f64> = v["reference"]["hankel_singular_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let got = hsvd(&g).unwrap().hsv;
    let mut worst: f64 = 0.0;
    let mut counted = 0;
    let mut first_bad = usize::MAX;
    for (i, (s, w)) in got.iter().zip(&want).enumerate() {
        if *w < 1e-10 * want[0] {
            break;
        }
        let rel = (s - w).abs() / w;
        if rel > 1e-8 && first_bad == usize::MAX {
            first_bad = i;
        }
        worst = worst.max(rel);
        counted += 1;
    }
    eprintln!(
        "{name}: n = {}, {counted} HSVs ≥ 1e-10·σ₁, worst relative deviation {worst:.2e}{}",
        g.nx(),
        if first_bad == usize::MAX {
            String::new()
        } else {
            format!(
                ", first above 1e-8 at σ[{first_bad}] (σ/σ₁ = {:.1e})",
                want[first_bad] / want[0]
            )
        }
    );
    (worst, counted, first_bad)
}

/// The HSV rule of the acceptance (1e-8 relative for σᵢ ≥ 1e-10·σ₁), pure relative, on all
/// seven models with published values (recorded in the README). build, pde, iss and beam meet
/// it for every such σᵢ. CDplayer and heat-cont miss it only at σᵢ ≈ 1e-10·σ₁, where the
/// absolute floor n·ε·σ₁ of any backward-stable computation (ours and the published one) is
/// already ~1e-4·σᵢ; [`check`] covers them with that floor. random misses it at σ₁ itself
/// (1.3e-8): its published values come from an ill-conditioned pair of Gramians (SOURCE.md
/// measured 1e-5 agreement from scratch), so it is reported here and not asserted.
#[test]
#[ignore = "slow: hsvd of seven models up to n = 348 in a debug build (~20 s)"]
fn hsv_published_all() {
    for name in ["build", "pde", "iss", "beam"] {
        let (worst, _, first_bad) = hsv_agreement(name);
        assert!(
            first_bad == usize::MAX,
            "{name}: {worst:.2e} relative, from σ[{first_bad}]"
        );
    }
    for name in ["CDplayer", "heat-cont", "random"] {
        hsv_agreement(name);
    }
}
