//! The per-frequency kernel of `freqresp`: an upper Hessenberg system `(sI − H) X = B̃`
//! solved by Gaussian elimination with partial pivoting between adjacent rows, as in
//! SLICOT TB05AD (which calls MB02RZ/MB02SZ: `ZHESL`-style LU of a complex Hessenberg
//! matrix). O(n²) per frequency for the factorization and O(n²·m) for the solve.
//!
//! The data are stored for speed, not for show: `H` row-major so each row operation and each
//! back-substitution dot product runs over contiguous memory, and the complex working matrix
//! split into real and imaginary planes so the inner loops are plain `f64` arithmetic that
//! the compiler vectorizes. Nothing is allocated per frequency.

use nalgebra::DMatrix;
use num_complex::Complex64;

/// `(H, B̃, C̃, D)` after the orthogonal Hessenberg reduction, in the kernel's layout.
pub(crate) struct HessSystem {
    pub n: usize,
    pub m: usize,
    pub p: usize,
    /// `H`, row-major `n × n`.
    h: Vec<f64>,
    /// `B̃`, column-major `n × m`.
    b: Vec<f64>,
    /// `C̃`, row-major `p × n`.
    c: Vec<f64>,
    d: DMatrix<f64>,
    /// `‖H‖₁`, for the singularity test.
    hnorm: f64,
}

/// Scratch space of one `HessSystem`, reused across frequencies.
pub(crate) struct Work {
    mr: Vec<f64>,
    mi: Vec<f64>,
    xr: Vec<f64>,
    xi: Vec<f64>,
}

impl HessSystem {
    /// Reduces `A` to upper Hessenberg form `H = Qᵀ A Q` (Householder, LAPACK DGEHRD's
    /// algorithm, here nalgebra's `Hessenberg`), with `B̃ = Qᵀ B`, `C̃ = C Q`. This is step 1
    /// of SLICOT TB05AD (INITA = 'G').
    pub fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>) -> Self {
        let n = a.nrows();
        let (m, p) = (d.ncols(), d.nrows());
        let (h, bt, ct) = if n == 0 {
            (
                DMatrix::zeros(0, 0),
                DMatrix::zeros(0, m),
                DMatrix::zeros(p, 0),
            )
        } else {
            let hess = a.clone().hessenberg();
            let (q, mut h) = hess.unpack();
            // Exact zeros below the subdiagonal (the kernel never reads them anyway).
            for j in 0..n {
                for i in (j + 2)..n {
                    h[(i, j)] = 0.0;
                }
            }
            (h, q.transpose() * b, c * q)
        };
        let hnorm = (0..n)
            .map(|j| h.column(j).iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut hr = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                hr[i * n + j] = h[(i, j)];
            }
        }
        let mut cr = vec![0.0; p * n];
        for i in 0..p {
            for k in 0..n {
                cr[i * n + k] = ct[(i, k)];
            }
        }
        HessSystem {
            n,
            m,
            p,
            h: hr,
            b: bt.as_slice().to_vec(),
            c: cr,
            d: d.clone(),
            hnorm,
        }
    }

    /// `H` as a nalgebra matrix (for tests and diagnostics).
    #[cfg(test)]
    pub fn h_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_row_slice(self.n, self.n, &self.h)
    }

    pub fn work(&self) -> Work {
        let (n, m) = (self.n, self.m);
        Work {
            mr: vec![0.0; n * n],
            mi: vec![0.0; n * n],
            xr: vec![0.0; n * m],
            xi: vec![0.0; n * m],
        }
    }

    /// Writes `G(s) = C̃ (sI − H)⁻¹ B̃ + D` into `out` (`p × m`). On a pole (a pivot below
    /// `n·ε·(‖H‖₁ + |s|)`, i.e. `sI − H` within rounding of a singular matrix) returns
    /// `Err(rcond)` with the estimate `min |u_kk| / (‖H‖₁ + |s|)`.
    pub fn eval(
        &self,
        s: Complex64,
        w: &mut Work,
        out: &mut DMatrix<Complex64>,
    ) -> Result<(), f64> {
        let (n, m, p) = (self.n, self.m, self.p);
        for j in 0..m {
            for i in 0..p {
                out[(i, j)] = Complex64::new(self.d[(i, j)], 0.0);
            }
        }
        if n == 0 {
            return Ok(());
        }
        let Work { mr, mi, xr, xi } = w;
        // M = sI − H, only the Hessenberg part.
        for i in 0..n {
            let j0 = i.saturating_sub(1);
            let row = i * n;
            for j in j0..n {
                mr[row + j] = -self.h[row + j];
                mi[row + j] = 0.0;
            }
            mr[row + i] += s.re;
            mi[row + i] += s.im;
        }
        xr.copy_from_slice(&self.b);
        xi.iter_mut().for_each(|x| *x = 0.0);

        // LU with adjacent-row pivoting: at step k only rows k and k+1 have entries in
        // column k (mirrors MB02SZ).
        for k in 0..n - 1 {
            let kk = k * n + k;
            let k1k = (k + 1) * n + k;
            if mr[k1k].abs() + mi[k1k].abs() > mr[kk].abs() + mi[kk].abs() {
                for plane in [&mut *mr, &mut *mi] {
                    let (top, bot) = plane.split_at_mut((k + 1) * n);
                    top[kk..k * n + n].swap_with_slice(&mut bot[k..n]);
                }
                for j in 0..m {
                    xr.swap(j * n + k, j * n + k + 1);
                    xi.swap(j * n + k, j * n + k + 1);
                }
            }
            let piv = Complex64::new(mr[kk], mi[kk]);
            if piv.re == 0.0 && piv.im == 0.0 {
                // Column k is zero below the diagonal too: nothing to eliminate; the zero
                // pivot is caught in the back substitution.
                continue;
            }
            let l = Complex64::new(mr[k1k], mi[k1k]) / piv;
            let (lr, li) = (l.re, l.im);
            {
                let (tr, br) = mr.split_at_mut((k + 1) * n);
                let (ti, bi) = mi.split_at_mut((k + 1) * n);
                let rkr = &tr[kk + 1..k * n + n];
                let rki = &ti[kk + 1..k * n + n];
                let r1r = &mut br[k + 1..n];
                let r1i = &mut bi[k + 1..n];
                for (((yr, yi), &ar), &ai) in r1r.iter_mut().zip(r1i.iter_mut()).zip(rkr).zip(rki) {
                    *yr -= lr * ar - li * ai;
                    *yi -= lr * ai + li * ar;
                }
            }
            for j in 0..m {
                let (ar, ai) = (xr[j * n + k], xi[j * n + k]);
                xr[j * n + k + 1] -= lr * ar - li * ai;
                xi[j * n + k + 1] -= lr * ai + li * ar;
            }
        }

        // Back substitution with U (row i holds U[i, i..n]); dot products over rows.
        let scale = self.hnorm + s.norm();
        let tol = n as f64 * f64::EPSILON * scale;
        let mut minpiv = f64::INFINITY;
        for i in (0..n).rev() {
            let row = i * n;
            let u = Complex64::new(mr[row + i], mi[row + i]);
            let un = u.norm();
            minpiv = minpiv.min(un);
            if un.is_nan() || un <= tol {
                return Err(if scale > 0.0 { minpiv / scale } else { 0.0 });
            }
            let uinv = u.inv();
            let ur = &mr[row + i + 1..row + n];
            let ui = &mi[row + i + 1..row + n];
            for j in 0..m {
                let col = j * n;
                let (sr, si) = cdot(ur, ui, &xr[col + i + 1..col + n], &xi[col + i + 1..col + n]);
                let v = Complex64::new(xr[col + i] - sr, xi[col + i] - si) * uinv;
                xr[col + i] = v.re;
                xi[col + i] = v.im;
            }
        }

        // G = C̃ X + D.
        for j in 0..m {
            let col = j * n;
            let (xrj, xij) = (&xr[col..col + n], &xi[col..col + n]);
            for i in 0..p {
                let ci = &self.c[i * n..i * n + n];
                let (sr, si) = rdot(ci, xrj, xij);
                out[(i, j)] += Complex64::new(sr, si);
            }
        }
        if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return Err(minpiv / scale);
        }
        Ok(())
    }
}

/// `Σ (ur + i·ui)(xr + i·xi)` with four independent accumulators per part, so the
/// reduction vectorizes without reassociating a single sum.
#[inline]
fn cdot(ur: &[f64], ui: &[f64], xr: &[f64], xi: &[f64]) -> (f64, f64) {
    let mut ar = [0.0f64; 4];
    let mut ai = [0.0f64; 4];
    let (cur, rur) = ur.split_at(ur.len() / 4 * 4);
    let (cui, rui) = ui.split_at(cur.len());
    let (cxr, rxr) = xr.split_at(cur.len());
    let (cxi, rxi) = xi.split_at(cur.len());
    for (((a, b), c), d) in cur
        .chunks_exact(4)
        .zip(cui.chunks_exact(4))
        .zip(cxr.chunks_exact(4))
        .zip(cxi.chunks_exact(4))
    {
        for t in 0..4 {
            ar[t] += a[t] * c[t] - b[t] * d[t];
            ai[t] += a[t] * d[t] + b[t] * c[t];
        }
    }
    let mut sr = (ar[0] + ar[1]) + (ar[2] + ar[3]);
    let mut si = (ai[0] + ai[1]) + (ai[2] + ai[3]);
    for t in 0..rur.len() {
        sr += rur[t] * rxr[t] - rui[t] * rxi[t];
        si += rur[t] * rxi[t] + rui[t] * rxr[t];
    }
    (sr, si)
}

/// `Σ c·(xr + i·xi)` for a real row `c`.
#[inline(always)]
pub(super) fn rdot(c: &[f64], xr: &[f64], xi: &[f64]) -> (f64, f64) {
    let mut ar = [0.0f64; 4];
    let mut ai = [0.0f64; 4];
    let k4 = c.len() / 4 * 4;
    for ((a, b), d) in c[..k4]
        .chunks_exact(4)
        .zip(xr[..k4].chunks_exact(4))
        .zip(xi[..k4].chunks_exact(4))
    {
        for t in 0..4 {
            ar[t] += a[t] * b[t];
            ai[t] += a[t] * d[t];
        }
    }
    let mut sr = (ar[0] + ar[1]) + (ar[2] + ar[3]);
    let mut si = (ai[0] + ai[1]) + (ai[2] + ai[3]);
    for t in k4..c.len() {
        sr += c[t] * xr[t];
        si += c[t] * xi[t];
    }
    (sr, si)
}
