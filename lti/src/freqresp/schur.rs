//! The fast per-frequency kernel of `freqresp`: with `A = Q T Qᵀ` in real Schur form
//! (`T` quasi-upper-triangular, 1×1 and 2×2 diagonal blocks), `(sI − T) X = Qᵀ B` is a block
//! back substitution. Its off-diagonal part `−T` is *real*, so each update is a real column
//! times a complex scalar — two real multiply-adds per entry instead of the four of a complex
//! product, and no elimination phase: about a third of the flops of the Hessenberg LU of
//! SLICOT TB05AD, with the same backward stability (orthogonal similarity plus a triangular
//! solve; Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., Thm. 8.5).
//!
//! `T` is stored column-major so each update runs down a contiguous column (an axpy that the
//! compiler vectorizes); the solution is kept as real and imaginary planes.

use super::hessenberg::rdot;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// `(T, Qᵀ B, C Q, D)` in the kernel's layout, with the block structure of `T`.
pub(crate) struct SchurSystem {
    pub n: usize,
    pub m: usize,
    pub p: usize,
    /// `T`, column-major.
    t: Vec<f64>,
    /// `(first row, size)` of each diagonal block, top to bottom.
    blocks: Vec<(usize, usize)>,
    /// `Qᵀ B`, column-major `n × m`.
    b: Vec<f64>,
    /// `C Q`, row-major `p × n`.
    c: Vec<f64>,
    d: DMatrix<f64>,
    /// `‖T‖₁`, for the singularity test.
    tnorm: f64,
}

/// Solution planes, reused across frequencies.
pub(crate) struct SchurWork {
    xr: Vec<f64>,
    xi: Vec<f64>,
}

impl SchurSystem {
    /// Real Schur form by this crate's Francis QR (double shift below n = 128, multishift
    /// with aggressive early deflation above), with the transformations applied to the rows
    /// of `C` and `Bᵀ` instead of accumulated into `Q` ([`crate::linalg::schur_into`]).
    ///
    /// A-posteriori check (Freivalds' idea: test a matrix identity on a random vector): the
    /// same transformations carry a fixed pseudo-random row `xᵀ` and `xᵀA`, and
    /// `‖(xᵀA)Q − (xᵀQ)T‖ ≤ 100·n·ε·‖x‖·‖A‖_F` must hold, as it does for a backward-stable
    /// `A + E = Q T Qᵀ`; with quasi-triangular structure, that is the check of a Schur form
    /// at O(n²). Returns `None` when the iteration does not converge or a check fails; the
    /// caller then uses the Hessenberg kernel, which always succeeds.
    pub fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DMatrix<f64>,
        d: &DMatrix<f64>,
    ) -> Option<Self> {
        let n = a.nrows();
        let (m, p) = (d.ncols(), d.nrows());
        if n == 0 {
            return None;
        }
        let x = probe(n);
        let xa = x.transpose() * a;
        // Rows: C (p), Bᵀ (m), xᵀ, xᵀA.
        let mut z = DMatrix::zeros(p + m + 2, n);
        z.rows_mut(0, p).copy_from(c);
        z.rows_mut(p, m).copy_from(&b.transpose());
        z.row_mut(p + m).copy_from(&x.transpose());
        z.row_mut(p + m + 1).copy_from(&xa);
        let mut t = crate::linalg::schur_into(a, &mut z)?;
        for j in 0..n {
            for i in (j + 2)..n {
                t[(i, j)] = 0.0;
            }
        }
        let mut blocks = Vec::new();
        let mut i = 0;
        while i < n {
            if i + 1 < n && t[(i + 1, i)] != 0.0 {
                if i + 2 < n && t[(i + 2, i + 1)] != 0.0 {
                    return None; // not quasi-triangular
                }
                blocks.push((i, 2));
                i += 2;
            } else {
                blocks.push((i, 1));
                i += 1;
            }
        }
        let res = (z.row(p + m + 1) - z.row(p + m) * &t).norm();
        let bound = 100.0 * n as f64 * f64::EPSILON * x.norm() * a.norm();
        if res.is_nan() || res > bound.max(f64::MIN_POSITIVE) {
            return None;
        }
        let tnorm = (0..n)
            .map(|j| t.column(j).iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        // Qᵀ B column-major (n × m); C Q row-major (p × n).
        let mut bt = vec![0.0; n * m];
        for j in 0..m {
            for k in 0..n {
                bt[j * n + k] = z[(p + j, k)];
            }
        }
        let mut cr = vec![0.0; p * n];
        for i in 0..p {
            for k in 0..n {
                cr[i * n + k] = z[(i, k)];
            }
        }
        Some(SchurSystem {
            n,
            m,
            p,
            t: t.as_slice().to_vec(),
            blocks,
            b: bt,
            c: cr,
            d: d.clone(),
            tnorm,
        })
    }

    pub fn work(&self) -> SchurWork {
        SchurWork {
            xr: vec![0.0; self.n * self.m],
            xi: vec![0.0; self.n * self.m],
        }
    }

    /// Writes `G(s)` into `out`; on a pole returns `Err(rcond)` (pivot or 2×2 block
    /// determinant below `n·ε` relative to `‖T‖₁ + |s|`).
    ///
    /// The body is compiled once more for the widest SIMD instruction set the CPU reports at
    /// run time (pulp's dispatch: AVX2 on x86-64 where available). The column updates are
    /// independent per entry, so the wider vectors change no result bit.
    pub fn eval(
        &self,
        s: Complex64,
        w: &mut SchurWork,
        out: &mut DMatrix<Complex64>,
    ) -> Result<(), f64> {
        pulp::Arch::new().dispatch(Eval {
            sys: self,
            s,
            w,
            out,
        })
    }

    #[inline(always)]
    fn eval_body(
        &self,
        s: Complex64,
        w: &mut SchurWork,
        out: &mut DMatrix<Complex64>,
    ) -> Result<(), f64> {
        let (n, m, p) = (self.n, self.m, self.p);
        let SchurWork { xr, xi } = w;
        xr.copy_from_slice(&self.b);
        xi.iter_mut().for_each(|x| *x = 0.0);
        let scale = self.tnorm + s.norm();
        let tol = n as f64 * f64::EPSILON * scale;
        let t = &self.t;
        // Pivot sizes are compared squared (no `hypot` per block: it cost as much as the
        // back substitution itself at n = 100).
        let tol2 = tol * tol;
        let mut minpiv2 = f64::INFINITY;
        for &(i0, sz) in self.blocks.iter().rev() {
            if sz == 1 {
                let piv = s - t[i0 * n + i0];
                let piv2 = piv.norm_sqr();
                minpiv2 = minpiv2.min(piv2);
                if piv2.is_nan() || piv2 <= tol2 {
                    return Err(minpiv2.sqrt() / scale);
                }
                let inv = piv.inv();
                let col = &t[i0 * n..i0 * n + i0];
                for j in 0..m {
                    let o = j * n;
                    let x = Complex64::new(xr[o + i0], xi[o + i0]) * inv;
                    xr[o + i0] = x.re;
                    xi[o + i0] = x.im;
                    // rhs[0..i0] −= (−T[0..i0, i0]) x, both planes in one pass.
                    axpy_c(&mut xr[o..o + i0], &mut xi[o..o + i0], col, x.re, x.im);
                }
            } else {
                let i1 = i0 + 1;
                let a11 = s - t[i0 * n + i0];
                let a22 = s - t[i1 * n + i1];
                let a12 = Complex64::new(-t[i1 * n + i0], 0.0);
                let a21 = Complex64::new(-t[i0 * n + i1], 0.0);
                let det = a11 * a22 - a12 * a21;
                let bnorm = (a11.norm_sqr().sqrt() + a21.re.abs())
                    .max(a12.re.abs() + a22.norm_sqr().sqrt());
                // σ_min of the 2×2 block is |det|/σ_max, and σ_max ≈ its 1-norm.
                let smin = if bnorm > 0.0 {
                    det.norm_sqr().sqrt() / bnorm
                } else {
                    0.0
                };
                minpiv2 = minpiv2.min(smin * smin);
                if smin.is_nan() || smin <= tol {
                    return Err(minpiv2.sqrt() / scale);
                }
                let dinv = det.inv();
                let col0 = &t[i0 * n..i0 * n + i0];
                let col1 = &t[i1 * n..i1 * n + i0];
                for j in 0..m {
                    let o = j * n;
                    let r1 = Complex64::new(xr[o + i0], xi[o + i0]);
                    let r2 = Complex64::new(xr[o + i1], xi[o + i1]);
                    let x1 = (a22 * r1 - a12 * r2) * dinv;
                    let x2 = (a11 * r2 - a21 * r1) * dinv;
                    xr[o + i0] = x1.re;
                    xi[o + i0] = x1.im;
                    xr[o + i1] = x2.re;
                    xi[o + i1] = x2.im;
                    axpy2(&mut xr[o..o + i0], col0, x1.re, col1, x2.re);
                    axpy2(&mut xi[o..o + i0], col0, x1.im, col1, x2.im);
                }
            }
        }
        for j in 0..m {
            let o = j * n;
            for i in 0..p {
                let (sr, si) = rdot(&self.c[i * n..i * n + n], &xr[o..o + n], &xi[o..o + n]);
                out[(i, j)] = Complex64::new(self.d[(i, j)] + sr, si);
            }
        }
        if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return Err(minpiv2.sqrt() / scale);
        }
        Ok(())
    }
}

/// The probe vector of the a-posteriori check: entries in [−1, 1) from a fixed SplitMix64
/// stream (deterministic, and with no structure a bug could line up with).
fn probe(n: usize) -> DMatrix<f64> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    DMatrix::from_fn(n, 1, |_, _| {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}

/// One call of [`SchurSystem::eval`], as pulp's dispatch wants it: a struct whose
/// `with_simd` is inlined into the SIMD-enabled caller (a closure is not).
struct Eval<'a> {
    sys: &'a SchurSystem,
    s: Complex64,
    w: &'a mut SchurWork,
    out: &'a mut DMatrix<Complex64>,
}

impl pulp::WithSimd for Eval<'_> {
    type Output = Result<(), f64>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        self.sys.eval_body(self.s, self.w, self.out)
    }
}

/// `(yr, yi) += x·(ar + i·ai)` for a real column `x`.
#[inline(always)]
fn axpy_c(yr: &mut [f64], yi: &mut [f64], x: &[f64], ar: f64, ai: f64) {
    for ((r, i), &v) in yr.iter_mut().zip(yi.iter_mut()).zip(x) {
        *r += v * ar;
        *i += v * ai;
    }
}

#[inline(always)]
fn axpy2(y: &mut [f64], x0: &[f64], a0: f64, x1: &[f64], a1: f64) {
    for ((yi, &u), &v) in y.iter_mut().zip(x0).zip(x1) {
        *yi += u * a0 + v * a1;
    }
}
