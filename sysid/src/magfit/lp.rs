//! A small dense linear program, `min cᵀz` subject to `G z ≤ b` with `z` free, solved as its
//! dual `min bᵀy` subject to `Gᵀy = −c`, `y ≥ 0` by the two-phase tableau simplex method
//! (Dantzig's rule, Bland's rule after a run of degenerate pivots so it cannot cycle). The
//! primal solution is the simplex multiplier vector of the dual, `z = π`.
//!
//! Sized for the linearised minimax steps of [`super::minimax`]: a few tens of unknowns and
//! up to a few thousand inequalities, so the dual has few rows and a tableau is cheap.
//!
//! # References
//! G. B. Dantzig, *Linear Programming and Extensions*, Princeton (1963), ch. 5 (two-phase
//! method) and ch. 6 (duality); R. G. Bland, "New finite pivoting rules for the simplex
//! method", Math. Oper. Res. 2(2) (1977) 103–107.

use nalgebra::DMatrix;

/// Relative size below which a tableau entry is treated as zero.
const PIVOT_TOL: f64 = 1e-10;

/// The solution of [`solve`]: the primal point and `max_i (G z − b)_i` (≤ 0 up to rounding),
/// the evidence that `z` is feasible.
pub(crate) struct LpSolution {
    pub z: Vec<f64>,
    pub max_violation: f64,
}

/// `min cᵀz` s.t. `G z ≤ b`; `None` if the simplex did not finish within its pivot budget
/// or the problem is infeasible or unbounded (neither happens for the bounded minimax steps).
pub(crate) fn solve(g: &DMatrix<f64>, b: &[f64], c: &[f64]) -> Option<LpSolution> {
    let (m, n) = g.shape();
    if b.len() != m || c.len() != n || n == 0 {
        return None;
    }
    // Dual in standard form: n equality rows Gᵀy = −c, m structural columns, then n
    // artificials. A row with a negative right-hand side is negated (flip), so the
    // artificials start as a feasible basis.
    let cols = m + n;
    let mut t = DMatrix::<f64>::zeros(n, cols + 1);
    let mut flip = vec![1.0; n];
    for i in 0..n {
        if -c[i] < 0.0 {
            flip[i] = -1.0;
        }
        for j in 0..m {
            t[(i, j)] = flip[i] * g[(j, i)];
        }
        t[(i, m + i)] = 1.0;
        t[(i, cols)] = -flip[i] * c[i];
    }
    let mut basis: Vec<usize> = (m..m + n).collect();
    let scale = g.iter().fold(0.0_f64, |a, x| a.max(x.abs())).max(1.0);
    let tol = PIVOT_TOL * scale;
    let budget = 50 * (n + 10) + m;
    // Phase 1: minimise the sum of the artificials.
    let phase1: Vec<f64> = (0..cols).map(|j| if j >= m { 1.0 } else { 0.0 }).collect();
    if !simplex(&mut t, &mut basis, &phase1, m, true, tol, budget) {
        return None;
    }
    let infeas: f64 = (0..n)
        .filter(|&i| basis[i] >= m)
        .map(|i| t[(i, cols)])
        .sum();
    if infeas > 1e-9 * (1.0 + c.iter().fold(0.0_f64, |a, x| a.max(x.abs()))) {
        return None;
    }
    // Drive the artificials left in the basis (at zero) out where a structural column has a
    // nonzero entry in their row; a row without one is redundant and never changes again.
    for i in 0..n {
        if basis[i] < m {
            continue;
        }
        if let Some(j) = (0..m).find(|&j| t[(i, j)].abs() > tol * 1e3) {
            pivot(&mut t, i, j);
            basis[i] = j;
        }
    }
    // Phase 2: the dual objective bᵀy; artificials may no longer enter.
    let mut cost = vec![0.0; cols];
    cost[..m].copy_from_slice(b);
    if !simplex(&mut t, &mut basis, &cost, m, false, tol, budget) {
        return None;
    }
    // π' = c_Bᵀ B⁻¹ (B⁻¹ is the tableau's artificial block); π = F π'.
    let z: Vec<f64> = (0..n)
        .map(|i| {
            let s: f64 = (0..n).map(|r| cost[basis[r]] * t[(r, m + i)]).sum();
            flip[i] * s
        })
        .collect();
    let gz = g * nalgebra::DVector::from_column_slice(&z);
    let max_violation = (0..m).fold(f64::NEG_INFINITY, |a, j| a.max(gz[j] - b[j]));
    Some(LpSolution { z, max_violation })
}

/// Pivots the tableau on entry `(r, q)`.
fn pivot(t: &mut DMatrix<f64>, r: usize, q: usize) {
    let p = t[(r, q)];
    let ncol = t.ncols();
    for j in 0..ncol {
        t[(r, j)] /= p;
    }
    for i in 0..t.nrows() {
        if i == r {
            continue;
        }
        let f = t[(i, q)];
        if f != 0.0 {
            for j in 0..ncol {
                let v = t[(r, j)];
                t[(i, j)] -= f * v;
            }
        }
    }
}

/// Primal simplex on the tableau with the given costs; columns `≥ m` (the artificials) may
/// enter only in phase 1. Returns false when the pivot budget is exhausted or the problem is
/// unbounded.
fn simplex(
    t: &mut DMatrix<f64>,
    basis: &mut [usize],
    cost: &[f64],
    m: usize,
    phase1: bool,
    tol: f64,
    budget: usize,
) -> bool {
    let n = t.nrows();
    let cols = cost.len();
    let rhs = t.ncols() - 1;
    let enter_limit = if phase1 { cols } else { m };
    let mut degenerate = 0;
    let mut reduced = vec![0.0; enter_limit];
    for _ in 0..budget {
        // Reduced costs d_j = c_j − c_Bᵀ T_j.
        for (j, d) in reduced.iter_mut().enumerate() {
            let mut s = cost[j];
            for i in 0..n {
                s -= cost[basis[i]] * t[(i, j)];
            }
            *d = s;
        }
        let cmax = cost.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
        let dtol = 1e-11 * cmax;
        let bland = degenerate > 2 * n;
        let entering = if bland {
            (0..enter_limit).find(|&j| reduced[j] < -dtol)
        } else {
            (0..enter_limit)
                .filter(|&j| reduced[j] < -dtol)
                .min_by(|&a, &b| reduced[a].total_cmp(&reduced[b]))
        };
        let Some(q) = entering else { return true };
        // Ratio test (ties to the smallest basis index under Bland's rule).
        let mut leave: Option<(usize, f64)> = None;
        for i in 0..n {
            let a = t[(i, q)];
            if a > tol {
                let ratio = t[(i, rhs)].max(0.0) / a;
                let better = match leave {
                    None => true,
                    Some((r, best)) => {
                        ratio < best - 1e-14 * best.abs()
                            || (ratio <= best + 1e-14 * best.abs() && basis[i] < basis[r])
                    }
                };
                if better {
                    leave = Some((i, ratio));
                }
            }
        }
        let Some((r, ratio)) = leave else {
            return false;
        };
        degenerate = if ratio == 0.0 { degenerate + 1 } else { 0 };
        pivot(t, r, q);
        basis[r] = q;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_line_fit() {
        // min_z max_k |z0 + z1 x_k − y_k| for y = x² on {0, 0.5, 1}: the best line is
        // x − 1/8 (equioscillation at 0, 0.5, 1 with error 1/8).
        let xs = [0.0, 0.5, 1.0];
        let mut g = DMatrix::zeros(6, 3);
        let mut b = vec![0.0; 6];
        for (k, &x) in xs.iter().enumerate() {
            // z0 + z1 x − t ≤ y, −z0 − z1 x − t ≤ −y
            g[(2 * k, 0)] = 1.0;
            g[(2 * k, 1)] = x;
            g[(2 * k, 2)] = -1.0;
            b[2 * k] = x * x;
            g[(2 * k + 1, 0)] = -1.0;
            g[(2 * k + 1, 1)] = -x;
            g[(2 * k + 1, 2)] = -1.0;
            b[2 * k + 1] = -x * x;
        }
        let s = solve(&g, &b, &[0.0, 0.0, 1.0]).unwrap();
        assert!((s.z[0] + 0.125).abs() < 1e-12, "{:?}", s.z);
        assert!((s.z[1] - 1.0).abs() < 1e-12);
        assert!((s.z[2] - 0.125).abs() < 1e-12);
        assert!(s.max_violation < 1e-12);
    }

    #[test]
    fn box_bounded_minimum() {
        // min −z0 − 2 z1 s.t. z0 + z1 ≤ 4, z0 ≤ 3, z1 ≤ 3, −z0 ≤ 0, −z1 ≤ 0: z = (1, 3).
        let g =
            DMatrix::from_row_slice(5, 2, &[1.0, 1.0, 1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0]);
        let s = solve(&g, &[4.0, 3.0, 3.0, 0.0, 0.0], &[-1.0, -2.0]).unwrap();
        assert!((s.z[0] - 1.0).abs() < 1e-12 && (s.z[1] - 3.0).abs() < 1e-12);
    }
}
