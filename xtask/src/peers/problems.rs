//! The timing problems of `cargo xtask peers`: generated here from fixed seeds (or loaded from
//! `../shared/benchmarks/slicot-mor/`) and written to `target/peers/problems/`, so that the
//! Python peers and robctl read the very same numbers.
//!
//! Well-posedness is checked at generation, not hoped for: a Riccati problem is built with a
//! few unstable modes only (two, as many as inputs) and every unstable mode is checked to be
//! controllable by the Popov–Belevitch–Hautus test `σ_min([A − λI, B]) > 1e-6·‖[A B]‖`
//! (Hautus 1969), with `Q = I` (so `(A, Q^{1/2})` is observable); such a problem has a unique
//! stabilizing solution (Kučera 1972; Lancaster & Rodman, *Algebraic Riccati Equations*,
//! 1995, Thm 7.9.3 / 13.1.1).
//!
//! A random `A/√n` has its eigenvalues spread over the unit disc (Girko's circular law), so
//! the earlier problems (`A = randn/√n`, or `ρ(A) = 1.2` in discrete time) had dozens of
//! unstable modes at n = 100–200 for two inputs: stabilizable in exact arithmetic, but so
//! weakly that SB02OD, scipy and robctl all found no stabilizing solution.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde_json::{Value, json};

/// The routines of the issues' targets, in order.
pub const ROUTINES: [&str; 13] = [
    "freqresp", "lyap", "dlyap", "care", "dare", "hinfnorm", "h2norm", "zeros", "hinfsyn", "hsvd",
    "balred", "hankelmr", "h1",
];

/// Default sizes per routine: the matrix-equation kernels at 10–200 (issue 3), `hinfsyn` at
/// the orders of issue 4, the reductions at the slicot-mor models of issue 5 (CD player 120,
/// ISS 270, beam 348), and H1 at the paper's record length (300 s at 1 kHz, issue 6).
pub fn default_sizes(routine: &str) -> Vec<usize> {
    match routine {
        "hinfsyn" => vec![10, 30, 60, 100],
        "hsvd" | "balred" | "hankelmr" => vec![120, 270, 348],
        "h1" => vec![300_000],
        _ => vec![10, 50, 100, 200],
    }
}

/// The slicot-mor model used for a reduction problem of size `n`, if there is one.
pub fn mor_model(n: usize) -> Option<&'static str> {
    match n {
        120 => Some("CDplayer"),
        270 => Some("iss"),
        348 => Some("beam"),
        _ => None,
    }
}

/// SplitMix64 (Steele, Lea, Flood, OOPSLA 2014) with Box–Muller normals: a tiny seeded
/// generator whose stream is fixed by this file, so the problems are reproducible without a
/// dependency.
pub struct Rng(pub u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self) -> f64 {
        // 53 random bits in (0, 1).
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal sample.
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.normal())
    }
}

/// A matrix as a JSON list of rows.
pub fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

/// A matrix from a JSON list of rows (`key` names it in errors).
pub fn mat(v: &Value, key: &str) -> Result<DMatrix<f64>, String> {
    let r = v[key]
        .as_array()
        .ok_or_else(|| format!("problem has no {key}"))?;
    let nr = r.len();
    let nc = r.first().and_then(Value::as_array).map_or(0, Vec::len);
    let mut m = DMatrix::zeros(nr, nc);
    for (i, row) in r.iter().enumerate() {
        let row = row
            .as_array()
            .filter(|row| row.len() == nc)
            .ok_or_else(|| format!("{key}[{i}] is not a row of {nc} numbers"))?;
        for (j, x) in row.iter().enumerate() {
            m[(i, j)] = x
                .as_f64()
                .ok_or_else(|| format!("{key}[{i}][{j}] is not a number"))?;
        }
    }
    Ok(m)
}

fn eigvals(a: &DMatrix<f64>) -> Result<Vec<Complex64>, String> {
    robctl_lti::linalg::eigvals(a).map_err(|e| e.to_string())
}

fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, String> {
    Ok(eigvals(a)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// Continuous stable `A`: a random matrix of spectral radius 1 shifted left by 1.5 (so
/// every eigenvalue has real part below −0.5).
fn stable_a(rng: &mut Rng, n: usize) -> Result<DMatrix<f64>, String> {
    let g = rng.matrix(n, n) / (n as f64).sqrt();
    let r = spectral_radius(&g)?;
    Ok(g * (1.0 / r.max(1e-300)) - DMatrix::identity(n, n) * 1.5)
}

/// Discrete stable `A`: spectral radius 0.9 (as in `../shared/peers/TIMINGS.md`).
fn schur_a(rng: &mut Rng, n: usize) -> Result<DMatrix<f64>, String> {
    let g = rng.matrix(n, n);
    let r = spectral_radius(&g)?;
    Ok(g * (0.9 / r.max(1e-300)))
}

/// Splits a sorted-descending list of eigenvalue "instability measures" (real parts, or
/// moduli) after the first `k` values, moving past a complex pair that would straddle the
/// split; returns the midpoint and the number of values above it.
fn split_after(measures: &[f64], k: usize) -> (f64, usize) {
    let mut k = k.min(measures.len().saturating_sub(1)).max(1);
    // A complex pair has equal measures: keep both on the same side.
    while k + 1 < measures.len()
        && (measures[k - 1] - measures[k]).abs() <= 1e-10 * measures[k - 1].abs().max(1.0)
    {
        k += 1;
    }
    if measures.len() < 2 {
        return (
            measures.first().copied().unwrap_or(0.0) - 0.5,
            measures.len(),
        );
    }
    (0.5 * (measures[k - 1] + measures[k]), k)
}

/// Continuous `A` with exactly `k` (or `k + 1`, for a complex pair) eigenvalues in the open
/// right half-plane: `A = G/√n − s·I` with the shift `s` halfway between the `k`-th and
/// `(k+1)`-th largest real parts of `G/√n`.
fn care_a(rng: &mut Rng, n: usize, k: usize) -> Result<DMatrix<f64>, String> {
    let g = rng.matrix(n, n) / (n as f64).sqrt();
    let mut re: Vec<f64> = eigvals(&g)?.iter().map(|z| z.re).collect();
    re.sort_by(|a, b| b.total_cmp(a));
    let (s, _) = split_after(&re, k);
    Ok(g - DMatrix::identity(n, n) * s)
}

/// Discrete `A` with `k` (or `k + 1`) eigenvalues outside the unit circle: `G` scaled so
/// that the unit circle lies halfway between the `k`-th and `(k+1)`-th largest moduli.
fn dare_a(rng: &mut Rng, n: usize, k: usize) -> Result<DMatrix<f64>, String> {
    let g = rng.matrix(n, n);
    let mut r: Vec<f64> = eigvals(&g)?.iter().map(|z| z.norm()).collect();
    r.sort_by(|a, b| b.total_cmp(a));
    let (mid, _) = split_after(&r, k);
    Ok(g / mid.max(1e-300))
}

/// The smallest `σ_min([A − λI, B]) / ‖[A B]‖_F` over the eigenvalues `λ` of `A` that are
/// not stable (`Re λ ≥ 0`, or `|λ| ≥ 1` when `discrete`), and how many there are: the
/// Popov–Belevitch–Hautus test of stabilizability, as a relative distance.
pub fn pbh_margin(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    discrete: bool,
) -> Result<(f64, usize), String> {
    let n = a.nrows();
    let scale = (a.norm_squared() + b.norm_squared()).sqrt().max(1e-300);
    let unstable: Vec<Complex64> = eigvals(a)?
        .into_iter()
        .filter(|z| {
            if discrete {
                z.norm() >= 1.0
            } else {
                z.re >= 0.0
            }
        })
        .collect();
    let mut worst = f64::INFINITY;
    for &lam in &unstable {
        let mut m = DMatrix::<Complex64>::zeros(n, n + b.ncols());
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = Complex64::new(a[(i, j)], 0.0);
            }
            m[(i, i)] -= lam;
            for j in 0..b.ncols() {
                m[(i, n + j)] = Complex64::new(b[(i, j)], 0.0);
            }
        }
        let sv: DVector<f64> = m.singular_values();
        worst = worst.min(sv.iter().copied().fold(f64::INFINITY, f64::min) / scale);
    }
    Ok((worst, unstable.len()))
}

/// The smallest PBH margin a generated Riccati problem must have (relative to ‖[A B]‖):
/// far above rounding, so "stabilizable" holds numerically, not only in exact arithmetic.
pub const PBH_MIN: f64 = 1e-6;

/// Loads the matrices `A, B, C` of a slicot-mor model (dense rows or 0-based COO) and a zero `D`.
fn mor_matrices(name: &str) -> Result<[DMatrix<f64>; 4], String> {
    let path =
        crate::util::repo_root().join(format!("../shared/benchmarks/slicot-mor/json/{name}.json"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let get = |key: &str| -> Result<DMatrix<f64>, String> {
        let m = &v["matrices"][key];
        let shape: Vec<usize> = m["shape"]
            .as_array()
            .map(|s| {
                s.iter()
                    .filter_map(Value::as_u64)
                    .map(|x| x as usize)
                    .collect()
            })
            .unwrap_or_default();
        let [nr, nc] = shape[..] else {
            return Err(format!("{name}: {key} has no shape [rows, cols]"));
        };
        if m["format"] == "coo" {
            let idx = |k: &str| -> Vec<usize> {
                m[k].as_array()
                    .map(|a| {
                        a.iter()
                            .filter_map(Value::as_u64)
                            .map(|x| x as usize)
                            .collect()
                    })
                    .unwrap_or_default()
            };
            let (r, c) = (idx("row"), idx("col"));
            let val: Vec<f64> = m["val"]
                .as_array()
                .map(|a| a.iter().filter_map(Value::as_f64).collect())
                .unwrap_or_default();
            if r.len() != val.len() || c.len() != val.len() {
                return Err(format!("{name}: {key} COO arrays differ in length"));
            }
            let base = m["index_base"].as_u64().unwrap_or(0) as usize;
            let mut out = DMatrix::zeros(nr, nc);
            for ((&i, &j), &x) in r.iter().zip(&c).zip(&val) {
                let (i, j) = (i - base.min(i), j - base.min(j));
                if i >= nr || j >= nc {
                    return Err(format!(
                        "{name}: {key} COO index ({i}, {j}) out of {nr}×{nc}"
                    ));
                }
                out[(i, j)] += x;
            }
            Ok(out)
        } else {
            let mut wrapped = json!({});
            wrapped[key] = m["data"].clone();
            let out = mat(&wrapped, key)?;
            if out.shape() != (nr, nc) {
                return Err(format!("{name}: {key} data is not {nr}×{nc}"));
            }
            Ok(out)
        }
    };
    let (a, b, c) = (get("A")?, get("B")?, get("C")?);
    let d = DMatrix::zeros(c.nrows(), b.ncols());
    Ok([a, b, c, d])
}

/// Name of the binary data file of an H1 problem (next to its JSON).
pub fn h1_data_name(n: usize) -> String {
    format!("h1_n{n}.f64le")
}

/// The H1 record: `n` samples of 2 inputs (white Gaussian) and 2 outputs of a known 2×2
/// discrete system plus white measurement noise (SNR about 20 dB), as one flat list
/// `u0, u1, y0, y1` (each `n` long).
pub fn h1_data(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng(seed);
    let u: Vec<Vec<f64>> = (0..2)
        .map(|_| (0..n).map(|_| rng.normal()).collect())
        .collect();
    // Two lightly damped second-order resonances (poles 0.97·e^{±0.3i}, 0.9·e^{±1.1i}) with
    // cross-coupling: y0 = G00 u0 + G01 u1, y1 = G10 u0 + G11 u1.
    let (r0, t0, r1, t1) = (0.97f64, 0.3f64, 0.9f64, 1.1f64);
    let (a01, a02) = (2.0 * r0 * t0.cos(), -r0 * r0);
    let (a11, a12) = (2.0 * r1 * t1.cos(), -r1 * r1);
    let mut y = vec![vec![0.0; n]; 2];
    for k in 0..n {
        let at = |v: &Vec<f64>, d: usize| if k >= d { v[k - d] } else { 0.0 };
        y[0][k] = a01 * at(&y[0], 1) + a02 * at(&y[0], 2) + 0.1 * u[0][k] + 0.05 * at(&u[1], 1);
        y[1][k] = a11 * at(&y[1], 1) + a12 * at(&y[1], 2) + 0.3 * u[1][k] - 0.2 * at(&u[0], 2);
    }
    let mut out = Vec::with_capacity(4 * n);
    out.extend(u.iter().flatten());
    for ch in &y {
        let rms = (ch.iter().map(|x| x * x).sum::<f64>() / n.max(1) as f64).sqrt();
        out.extend(ch.iter().map(|x| x + 0.1 * rms * rng.normal()));
    }
    out
}

/// The problem for `routine` at size `n`: the same JSON is read by both sides. H1 problems
/// name a binary data file ([`h1_data_name`], written by the caller from [`h1_data`]).
///
/// # Errors
/// When a Riccati problem fails its PBH check, a slicot-mor file cannot be read, or an
/// eigenvalue computation fails.
pub fn problem(routine: &str, n: usize) -> Result<Value, String> {
    let seed = 1000 * n as u64 + ROUTINES.iter().position(|r| *r == routine).unwrap_or(99) as u64;
    let mut rng = Rng(seed);
    let (m, p) = (2, 2);
    let mut v = json!({"routine": routine, "n": n, "seed": seed, "m": m, "p": p, "dt": 0.0});
    match routine {
        "lyap" | "dlyap" => {
            let a = if routine == "lyap" {
                stable_a(&mut rng, n)?
            } else {
                schur_a(&mut rng, n)?
            };
            let f = rng.matrix(n, n);
            v["A"] = rows(&a);
            v["Q"] = rows(&(&f * f.transpose() / n as f64 + DMatrix::identity(n, n)));
        }
        "care" | "dare" => {
            // m = 2, Q = I, R = I (as in TIMINGS.md); two unstable modes, checked controllable.
            let discrete = routine == "dare";
            let a = if discrete {
                dare_a(&mut rng, n, m)?
            } else {
                care_a(&mut rng, n, m)?
            };
            let b = rng.matrix(n, m);
            let (margin, n_unstable) = pbh_margin(&a, &b, discrete)?;
            if margin <= PBH_MIN {
                return Err(format!(
                    "{routine} n={n}: an unstable mode is nearly uncontrollable \
                     (PBH σ_min/‖[A B]‖ = {margin:.3e} ≤ {PBH_MIN:e})"
                ));
            }
            v["A"] = rows(&a);
            v["B"] = rows(&b);
            v["Q"] = rows(&DMatrix::identity(n, n));
            v["R"] = rows(&DMatrix::identity(m, m));
            v["n_unstable"] = json!(n_unstable);
            v["pbh_margin"] = json!(margin);
        }
        "hinfsyn" => {
            // nw = nz = 2, ncon = nmeas = 1, stable open loop, D11 = 0, D22 = 0,
            // D12 = [0; 1], D21 = [0, 1]: the standing assumptions of SB10AD hold.
            v["A"] = rows(&stable_a(&mut rng, n)?);
            v["B"] = rows(&rng.matrix(n, 3));
            v["C"] = rows(&rng.matrix(3, n));
            let mut d = DMatrix::zeros(3, 3);
            d[(1, 2)] = 1.0;
            d[(2, 1)] = 1.0;
            v["D"] = rows(&d);
            v["ncon"] = json!(1);
            v["nmeas"] = json!(1);
            // γ-iteration tolerance on both sides (robctl `rtol`, SB10AD `GTOL`).
            v["gtol"] = json!(1e-4);
        }
        "hsvd" | "balred" | "hankelmr" => {
            let (a, b, c, d, nr) = if let Some(name) = mor_model(n) {
                let [a, b, c, d] = mor_matrices(name)?;
                v["model"] = json!(name);
                (a, b, c, d, 20)
            } else {
                v["model"] = json!("random");
                let a = stable_a(&mut rng, n)?;
                (
                    a,
                    rng.matrix(n, m),
                    rng.matrix(p, n),
                    rng.matrix(p, m),
                    (n / 4).max(1),
                )
            };
            v["m"] = json!(b.ncols());
            v["p"] = json!(c.nrows());
            v["A"] = rows(&a);
            v["B"] = rows(&b);
            v["C"] = rows(&c);
            v["D"] = rows(&d);
            v["nr"] = json!(nr.min(n));
        }
        "h1" => {
            // The paper's settings: 1 kHz, Hann blocks of 4096 samples, 50 % overlap.
            v["fs"] = json!(1000.0);
            v["nperseg"] = json!(4096);
            v["noverlap"] = json!(2048);
            v["data_file"] = json!(h1_data_name(n));
            // Bins whose H1 estimates both sides report, to check they computed the same.
            v["check_bins"] = json!([16, 200, 700, 1500]);
        }
        _ => {
            v["A"] = rows(&stable_a(&mut rng, n)?);
            v["B"] = rows(&rng.matrix(n, m));
            v["C"] = rows(&rng.matrix(p, n));
            // H2 needs D = 0 in continuous time.
            let d = if routine == "h2norm" {
                DMatrix::zeros(p, m)
            } else {
                rng.matrix(p, m)
            };
            v["D"] = rows(&d);
            if routine == "freqresp" {
                // 1000 frequencies, logspace(−2, 3).
                let w: Vec<f64> = (0..1000)
                    .map(|k| 10f64.powf(-2.0 + 5.0 * k as f64 / 999.0))
                    .collect();
                v["w"] = json!(w);
            }
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_are_deterministic_and_well_formed() {
        assert_eq!(problem("lyap", 6), problem("lyap", 6));
        let lyap = problem("lyap", 6).expect("lyap");
        assert_ne!(lyap["A"], problem("dlyap", 6).expect("dlyap")["A"]);
        let p = problem("hinfnorm", 8).expect("hinfnorm");
        let ev = eigvals(&mat(&p, "A").expect("A")).expect("eig");
        assert!(
            ev.iter().all(|z| z.re < 0.0),
            "continuous problems are stable"
        );
        let d = problem("dlyap", 8).expect("dlyap");
        let ev = eigvals(&mat(&d, "A").expect("A")).expect("eig");
        assert!(ev.iter().all(|z| z.norm() < 0.9 + 1e-12));
        let f = problem("freqresp", 4).expect("freqresp");
        assert_eq!(f["w"].as_array().map(Vec::len), Some(1000));
    }

    #[test]
    fn riccati_problems_have_few_controllable_unstable_modes() {
        for routine in ["care", "dare"] {
            for n in [10, 50] {
                let p = problem(routine, n).expect("generator checks PBH");
                let (a, b) = (mat(&p, "A").expect("A"), mat(&p, "B").expect("B"));
                let (margin, k) = pbh_margin(&a, &b, routine == "dare").expect("pbh");
                assert!((2..=3).contains(&k), "{routine} n={n}: {k} unstable modes");
                assert!(margin > PBH_MIN, "{routine} n={n}: PBH margin {margin:e}");
            }
        }
    }

    #[test]
    fn care_problem_has_a_stabilizing_solution() {
        // Solved by robctl: residual small and closed loop stable, the property the
        // n = 100, 200 problems lacked before (checked at those sizes by the ignored test).
        let p = problem("care", 30).expect("care");
        let (a, b, q, r) = (
            mat(&p, "A").expect("A"),
            mat(&p, "B").expect("B"),
            mat(&p, "Q").expect("Q"),
            mat(&p, "R").expect("R"),
        );
        let sol = robctl_lti::care(&a, &b, &q, &r, &robctl_lti::CareOptions::default())
            .expect("stabilizing solution exists");
        assert!(sol.closed_loop_poles.iter().all(|z| z.re < 0.0));
        // Backward error of a Schur-method solve: a modest multiple of n·ε.
        assert!(sol.residual < 1e-10, "residual {:e}", sol.residual);
    }

    #[test]
    #[ignore = "slow in debug: CARE and DARE at n = 100, 200"]
    fn large_riccati_problems_have_stabilizing_solutions() {
        for n in [100, 200] {
            for routine in ["care", "dare"] {
                let p = problem(routine, n).expect("generator checks PBH");
                let (a, b, q, r) = (
                    mat(&p, "A").expect("A"),
                    mat(&p, "B").expect("B"),
                    mat(&p, "Q").expect("Q"),
                    mat(&p, "R").expect("R"),
                );
                let o = robctl_lti::CareOptions::default();
                let sol = if routine == "care" {
                    robctl_lti::care(&a, &b, &q, &r, &o)
                } else {
                    robctl_lti::dare(&a, &b, &q, &r, &o)
                }
                .expect("stabilizing solution exists");
                assert!(
                    sol.residual < 1e-9,
                    "{routine} n={n}: residual {:e}",
                    sol.residual
                );
            }
        }
    }

    #[test]
    fn split_keeps_complex_pairs_together() {
        assert_eq!(split_after(&[3.0, 2.0, 2.0, 1.0], 2), (1.5, 3));
        assert_eq!(split_after(&[3.0, 2.0, 1.0], 2), (1.5, 2));
    }

    #[test]
    fn reduction_problems_use_the_mor_models() {
        let p = problem("hsvd", 120).expect("CDplayer loads");
        assert_eq!(p["model"], "CDplayer");
        assert_eq!(mat(&p, "A").expect("A").shape(), (120, 120));
        assert_eq!(mat(&p, "B").expect("B").shape(), (120, 2));
        let r = problem("balred", 12).expect("random");
        assert_eq!(
            (r["model"].as_str(), r["nr"].as_u64()),
            (Some("random"), Some(3))
        );
    }

    #[test]
    fn h1_data_is_deterministic() {
        let d = h1_data(5000, 7);
        assert_eq!(d.len(), 20_000);
        assert_eq!(d, h1_data(5000, 7));
        assert!(d.iter().all(|x| x.is_finite()));
    }
}
