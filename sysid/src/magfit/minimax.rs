//! Minimax (Chebyshev) fit in log magnitude: `min_θ max_k |e_k(θ)|`, `e_k = ln|W(jω_k)| −
//! ln m_k`, by Madsen's trust-region method of successive linear programs \[1\]: at `θ`, the
//! step `h` solves the linear minimax problem `min_h max_k |e_k + J_k h|` with `‖h‖_∞ ≤ Λ`
//! (an LP, [`super::lp`]); it is taken if the true maximum falls by a fair share of the
//! predicted fall, and `Λ` follows the agreement of the two. Near a strongly unique minimax
//! point the convergence is quadratic \[1\], so a handful of steps turn the least-squares start
//! into an equioscillating fit; LM least squares with Lawson's reweighting only creeps there.
//!
//! The gain `ln k` is a free parameter with `∂e_k/∂ln k = 1`, so the minimax error is half the
//! range of `ln|W| − ln m`: raising the gain by that half turns the minimax fit into the upper
//! bound with the smallest excess over the data for the sections found.
//!
//! # References
//! \[1\] K. Madsen, "An algorithm for minimax solution of overdetermined systems of
//!     non-linear equations", J. Inst. Math. Appl. 16 (1975) 321–328; see also
//!     K. Madsen, H. B. Nielsen, J. Søndergaard, "Robust subroutines for non-linear
//!     optimization", IMM-REP-2002-02, DTU (2002), §3 (the `Λ` update used here).

use nalgebra::DMatrix;

use super::lp;
use super::{Data, Params};

/// Largest `max_k |e_k|` over the working points.
fn max_abs(e: &[f64]) -> f64 {
    e.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Madsen's SLP from `p`, at most `max_iter` linear programs; returns the best point found
/// (never worse than `p` on the working points).
pub(super) fn minimax(data: &Data, mut p: Params, max_iter: usize) -> Params {
    let k = data.x.len();
    let np = p.th.len();
    let (lo, hi) = data.bounds(&p);
    let mut e = data.errors(&p);
    let mut f = max_abs(&e);
    let mut lambda: f64 = 0.25;
    let mut jac = DMatrix::<f64>::zeros(k, np);
    let mut c = vec![0.0; np + 1];
    c[np] = 1.0;
    let mut rows: Vec<(usize, f64)> = Vec::new();
    for _ in 0..max_iter {
        let _ = data.eval(&p, Some(&mut jac));
        // Only rows that can be active within the trust region enter the LP: with
        // `r_k = Λ ‖J_k‖₁`, the optimum t* ≥ max_k (|e_k| − r_k), so point k matters only if
        // |e_k| + r_k reaches that, and only its sign's row unless |e_k| ≤ r_k. This is exact
        // (no point that could bind is left out) and keeps the LP small on dense grids.
        let reach: Vec<f64> = (0..k)
            .map(|i| lambda * (0..np).map(|d| jac[(i, d)].abs()).sum::<f64>())
            .collect();
        let floor = (0..k).fold(0.0_f64, |m, i| m.max(e[i].abs() - reach[i]));
        rows.clear();
        for i in 0..k {
            if e[i].abs() + reach[i] < floor {
                continue;
            }
            // Row e_k + J_k h ≤ t (sign +1) and −e_k − J_k h ≤ t (sign −1).
            if e[i] + reach[i] >= floor {
                rows.push((i, 1.0));
            }
            if -e[i] + reach[i] >= floor {
                rows.push((i, -1.0));
            }
        }
        let m = rows.len() + 2 * np;
        let mut g = DMatrix::<f64>::zeros(m, np + 1);
        let mut b = vec![0.0; m];
        for (r, &(i, sg)) in rows.iter().enumerate() {
            for d in 0..np {
                g[(r, d)] = sg * jac[(i, d)];
            }
            g[(r, np)] = -1.0;
            b[r] = -sg * e[i];
        }
        // lo − θ ≤ h ≤ hi − θ, within ±Λ.
        for d in 0..np {
            let r = rows.len() + 2 * d;
            g[(r, d)] = 1.0;
            g[(r + 1, d)] = -1.0;
            b[r] = lambda.min(hi[d] - p.th[d]).max(0.0);
            b[r + 1] = lambda.min(p.th[d] - lo[d]).max(0.0);
        }
        let Some(sol) = lp::solve(&g, &b, &c).filter(|s| s.max_violation <= 1e-8 * (1.0 + f))
        else {
            break;
        };
        let pred = f - sol.z[np];
        if pred.is_nan() || pred <= 1e-10 * f.max(1e-300) {
            break;
        }
        let mut q = p.clone();
        let mut hmax: f64 = 0.0;
        for d in 0..np {
            q.th[d] += sol.z[d];
            hmax = hmax.max(sol.z[d].abs());
        }
        data.clamp(&mut q);
        let eq = data.errors(&q);
        let fq = max_abs(&eq);
        let rho = (f - fq) / pred;
        if std::env::var("MAGFIT_DEBUG").is_ok() {
            eprintln!(
                "slp m {} f {f:.5} pred {pred:.3e} fq {fq:.5} rho {rho:.3} lam {lambda:.3e} hmax {hmax:.3e}",
                rows.len()
            );
        }
        if rho > 1e-2 && fq.is_finite() {
            p = q;
            e = eq;
            f = fq;
        }
        lambda = if rho < 0.25 {
            hmax / 4.0
        } else if rho > 0.75 {
            (2.0 * hmax).max(lambda).min(2.0)
        } else {
            lambda
        };
        if lambda < 1e-9 {
            break;
        }
    }
    p
}
