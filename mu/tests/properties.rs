//! Property tests of the μ bounds (small sizes, bounded case counts).

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use robctl_mu::{
    Block, BlockStructure, Complex64, MussvOptions, mu_lower, mu_sweep, mu_upper, mussv, mussv_with,
};

/// Structures exercised: full, repeated, mixed, a non-square full block.
fn structures() -> Vec<BlockStructure> {
    [
        vec![[1, 1], [1, 1], [2, 2]],
        vec![[2, 0], [1, 1]],
        vec![[1, 1], [1, 1], [1, 1], [1, 1]],
        vec![[3, 0]],
        vec![[2, 2], [1, 2]],
        vec![[2, 0], [2, 0], [1, 1]],
    ]
    .iter()
    .map(|b| BlockStructure::from_blk(b).unwrap())
    .collect()
}

fn matrix(p: usize, q: usize, v: &[f64]) -> DMatrix<Complex64> {
    DMatrix::from_fn(p, q, |i, j| {
        Complex64::new(v[2 * (i * q + j)], v[2 * (i * q + j) + 1])
    })
}

/// A block-diagonal unitary commuting with Δ acting on M's rows (partition cᵢ), from the QR
/// factors of seeded blocks.
fn block_unitary(s: &BlockStructure, v: &[f64]) -> DMatrix<Complex64> {
    let (p, _) = s.m_shape();
    let mut u = DMatrix::<Complex64>::zeros(p, p);
    let mut off = 0;
    for b in s.blocks() {
        let k = b.shape().1;
        let g = DMatrix::from_fn(k, k, |i, j| {
            Complex64::new(v[(off + i) * 12 + j], v[(off + i) * 12 + j + 6])
        });
        let q = g.qr().q();
        u.view_mut((off, off), (k, k)).copy_from(&q);
        off += k;
    }
    u
}

fn in_structure(s: &BlockStructure, d: &DMatrix<Complex64>) -> bool {
    let (mut r0, mut c0) = (0, 0);
    let mut mask = DMatrix::from_element(d.nrows(), d.ncols(), false);
    for b in s.blocks() {
        let (r, c) = b.shape();
        let blk = d.view((r0, c0), (r, c));
        if let Block::RepeatedComplex(k) = b {
            let z = blk[(0, 0)];
            for i in 0..*k {
                for j in 0..*k {
                    let want = if i == j { z } else { Complex64::new(0.0, 0.0) };
                    if (blk[(i, j)] - want).norm() > 1e-12 * z.norm().max(1e-300) {
                        return false;
                    }
                }
            }
        }
        for i in 0..r {
            for j in 0..c {
                mask[(r0 + i, c0 + j)] = true;
            }
        }
        r0 += r;
        c0 += c;
    }
    d.iter()
        .zip(mask.iter())
        .all(|(z, &m)| m || z.norm() == 0.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn bounds_ordered_and_delta_certified(k in 0usize..6, v in prop::collection::vec(-1.0f64..1.0, 72)) {
        let s = &structures()[k];
        let (p, q) = s.m_shape();
        let m = matrix(p, q, &v);
        let b = mussv(&m, s).unwrap();
        prop_assert!(b.lower <= b.upper * (1.0 + 1e-10), "lower {} > upper {}", b.lower, b.upper);
        let delta = b.delta.unwrap();
        prop_assert!(in_structure(s, &delta));
        // I − MΔ singular to rounding (backward error ~ n·ε).
        prop_assert!(b.det_check < 1e-12, "det check {}", b.det_check);
        let sd = delta.singular_values().max();
        prop_assert!((sd * b.lower - 1.0).abs() < 1e-12);
        // The upper-bound certificate: direct evaluation at the returned scalings.
        let x = &b.d * &m * b.d_right.clone().try_inverse().unwrap();
        prop_assert!((x.singular_values().max() - b.upper).abs() <= 1e-12 * b.upper);
    }

    #[test]
    fn homogeneous(k in 0usize..6, v in prop::collection::vec(-1.0f64..1.0, 72), re in -3.0f64..3.0, im in -3.0f64..3.0) {
        let s = &structures()[k];
        let (p, q) = s.m_shape();
        let m = matrix(p, q, &v);
        let alpha = Complex64::new(re, im);
        prop_assume!(alpha.norm() > 1e-2);
        let a = mussv(&m, s).unwrap().upper;
        let b = mussv(&(&m * alpha), s).unwrap().upper;
        // Optimizer tolerance: the surrogate's final error ln(r)/t with t = 1e6.
        prop_assert!((b - alpha.norm() * a).abs() <= 2e-6 * b, "{} vs {}", b, alpha.norm() * a);
    }

    #[test]
    fn invariant_under_block_unitary_similarity(k in 0usize..4, v in prop::collection::vec(-1.0f64..1.0, 72), w in prop::collection::vec(-1.0f64..1.0, 72)) {
        // Square structures only (k < 4): U M Uᴴ with U = blockdiag(Uᵢ) commuting with Δ.
        let s = &structures()[k];
        let (p, q) = s.m_shape();
        let m = matrix(p, q, &v);
        let u = block_unitary(s, &w);
        let mt = &u * &m * u.adjoint();
        let a = mussv(&m, s).unwrap();
        let b = mussv(&mt, s).unwrap();
        prop_assert!((a.upper - b.upper).abs() <= 2e-6 * a.upper, "{} vs {}", a.upper, b.upper);
    }

    #[test]
    fn at_most_three_full_blocks_bounds_meet(v in prop::collection::vec(-1.0f64..1.0, 72), k in 0usize..3) {
        let blk: [&[[i64; 2]]; 3] = [&[[1, 1], [1, 1], [2, 2]], &[[2, 2], [3, 3]], &[[1, 1], [1, 1], [1, 1]]];
        let s = BlockStructure::from_blk(blk[k]).unwrap();
        let (p, q) = s.m_shape();
        let m = matrix(p, q, &v);
        let b = mussv(&m, &s).unwrap();
        prop_assert!((b.upper - b.lower) / b.upper <= 1e-3, "upper {} lower {}", b.upper, b.lower);
    }
}

#[test]
fn single_blocks_are_exact() {
    let v: Vec<f64> = (0..72)
        .map(|i| ((i * 37 % 23) as f64 / 11.0) - 1.0)
        .collect();
    let m = matrix(4, 4, &v);
    let full = mussv(&m, &BlockStructure::from_blk(&[[4, 4]]).unwrap()).unwrap();
    let smax = m.singular_values().max();
    assert!((full.upper - smax).abs() <= 1e-13 * smax);
    assert!((full.lower - smax).abs() <= 1e-12 * smax);
    let rep = mussv(&m, &BlockStructure::from_blk(&[[4, 0]]).unwrap()).unwrap();
    let ev = nalgebra::Schur::new(m.clone()).eigenvalues().unwrap();
    let rho = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!(
        (rep.upper - rho).abs() <= 1e-10 * rho,
        "{} vs {rho}",
        rep.upper
    );
    assert!((rep.lower - rho).abs() <= 1e-12 * rho);
}

#[test]
fn zero_matrix_has_zero_bounds() {
    let s = BlockStructure::from_blk(&[[1, 1], [2, 0]]).unwrap();
    let b = mussv(&DMatrix::zeros(3, 3), &s).unwrap();
    assert_eq!((b.upper, b.lower), (0.0, 0.0));
    assert_eq!(b.det_check, 1.0);
}

/// Mixed structures (repeated real blocks next to complex ones), all blocks square.
fn mixed_structures() -> Vec<BlockStructure> {
    [
        vec![[-1, 0], [1, 1], [2, 2]],
        vec![[-2, 0], [1, 1]],
        vec![[-1, 0], [-1, 0], [1, 0], [1, 1]],
        vec![[-1, 0], [2, 0]],
    ]
    .iter()
    .map(|b| BlockStructure::from_blk(b).unwrap())
    .collect()
}

/// The same structure with every real block read as a complex one.
fn complexified(s: &BlockStructure) -> BlockStructure {
    let blocks = s
        .blocks()
        .iter()
        .map(|b| match b {
            Block::RepeatedReal(k) => Block::RepeatedComplex(*k),
            b => *b,
        })
        .collect();
    BlockStructure::new(blocks).unwrap()
}

/// λ_max(XᴴX + j(GX − XᴴG))^{1/2} at the returned scalings (the mixed bound's certificate),
/// and the rounding bound of that evaluation: each entry of the products is an n-term sum,
/// so |δλ| ≤ 4nε(‖X‖²_F + 2‖G‖_F‖X‖_F) (Higham, *Accuracy and Stability*, 2002, §3.5) plus
/// the eigensolver's backward error of the same order, and |δβ| ≤ min(√|δλ|, |δλ|/β).
/// Scalings near the floor of the optimizer (cond(D) up to n·10⁶) make ‖X‖ large against β.
fn mixed_certificate(m: &DMatrix<Complex64>, u: &robctl_mu::MuUpper) -> (f64, f64) {
    let x = &u.d * m * u.d_right.clone().try_inverse().unwrap();
    let g = u.g.as_ref().unwrap();
    let j = Complex64::new(0.0, 1.0);
    let h = x.adjoint() * &x + (g * &x - x.adjoint() * g) * j;
    let h = (&h + h.adjoint()) * Complex64::new(0.5, 0.0);
    let beta = h.symmetric_eigenvalues().max().max(0.0).sqrt();
    let n = x.nrows() as f64;
    let dl = 8.0 * n * f64::EPSILON * (x.norm_squared() + 2.0 * g.norm() * x.norm());
    (beta, dl.sqrt().min(dl / beta.max(1e-300)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The public bounds computed apart (`mu_lower` has its own starts) are still ordered.
    #[test]
    fn separate_lower_below_separate_upper(k in 0usize..6, v in prop::collection::vec(-1.0f64..1.0, 72)) {
        let s = &structures()[k];
        let (p, q) = s.m_shape();
        let m = matrix(p, q, &v);
        let lo = mu_lower(&m, s, 2).unwrap();
        let up = mu_upper(&m, s).unwrap();
        prop_assert!(lo.value <= up.value * (1.0 + 1e-10), "lower {} > upper {}", lo.value, up.value);
        prop_assert!(lo.det_check < 1e-12, "det check {}", lo.det_check);
    }

    /// Where the bounds meet, both scale: μ(αM) = |α| μ(M) for the lower bound too.
    #[test]
    fn homogeneous_where_bounds_meet(v in prop::collection::vec(-1.0f64..1.0, 72), re in -3.0f64..3.0, im in -3.0f64..3.0) {
        let s = BlockStructure::from_blk(&[[1, 0], [1, 0], [2, 2]]).unwrap();
        let m = matrix(4, 4, &v);
        let alpha = Complex64::new(re, im);
        prop_assume!(alpha.norm() > 1e-2);
        let a = mussv(&m, &s).unwrap();
        let b = mussv(&(&m * alpha), &s).unwrap();
        prop_assume!((a.upper - a.lower) <= 1e-9 * a.upper);
        prop_assert!((b.lower - alpha.norm() * a.lower).abs() <= 1e-3 * b.upper);
        prop_assert!((b.upper - alpha.norm() * a.upper).abs() <= 1e-6 * b.upper);
    }

    /// A warm start (here from an unrelated matrix) changes the work, not the answer.
    #[test]
    fn warm_start_does_not_change_the_bound(v in prop::collection::vec(-1.0f64..1.0, 72), w in prop::collection::vec(-1.0f64..1.0, 72)) {
        let s = BlockStructure::from_blk(&[[1, 1], [2, 2], [3, 3]]).unwrap();
        let (m, other) = (matrix(6, 6, &v), matrix(6, 6, &w));
        let cold = mussv(&m, &s).unwrap();
        let prev = mussv(&other, &s).unwrap();
        let opts = MussvOptions { warm_start: Some(&prev), ..Default::default() };
        let warm = mussv_with(&m, &s, &opts).unwrap();
        prop_assert!((warm.upper - cold.upper).abs() <= 2e-6 * cold.upper, "{} vs {}", warm.upper, cold.upper);
        prop_assert!(warm.det_check < 1e-12);
    }

    /// The mixed D,G bound: certified by direct evaluation, never above the bound with the
    /// real blocks read as complex (G = 0 is a candidate), homogeneous for real α, invariant
    /// under block unitaries (they commute with real scalar blocks too). Structures whose
    /// scalings are all scalars (for a repeated 2×2 block, whose D is a matrix, see the ignored
    /// test below).
    #[test]
    fn mixed_bound_certified_and_below_complex(k in prop::sample::select(vec![0usize, 2]), v in prop::collection::vec(-1.0f64..1.0, 72), w in prop::collection::vec(-1.0f64..1.0, 72), alpha in -3.0f64..3.0) {
        mixed_case(k, &v, &w, alpha)?;
    }

    /// One real scalar: μ = |m| for real m and 0 otherwise, and the G bound reaches it.
    #[test]
    fn single_real_scalar_is_exact(re in -2.0f64..2.0, im in -2.0f64..2.0, real in any::<bool>()) {
        let s = BlockStructure::from_blk(&[[-1, 0]]).unwrap();
        let z = Complex64::new(re, if real { 0.0 } else { im });
        prop_assume!(real || im.abs() > 1e-3);
        let up = mu_upper(&DMatrix::from_element(1, 1, z), &s).unwrap();
        let want = if real { re.abs() } else { 0.0 };
        prop_assert!((up.value - want).abs() <= 1e-9 * re.abs().max(1.0), "{} vs {want}", up.value);
        let lo = mu_lower(&DMatrix::from_element(1, 1, z), &s, 2).unwrap();
        prop_assert!((lo.value - want).abs() <= 1e-12 * re.abs().max(1.0), "lower {} vs {want}", lo.value);
    }
}

/// A sweep point equals the stand-alone bounds there (warm starts inside the chunks change
/// nothing beyond the optimizer tolerance), and the refined peak is at least the grid peak.
#[test]
fn sweep_matches_pointwise_and_refines_the_peak() {
    use nalgebra::dmatrix;
    let a = dmatrix![0.0, 1.0, 0.0, 0.0; -4.0, -0.4, 1.0, 0.0; 0.0, 0.0, 0.0, 1.0; 0.5, 0.0, -9.0, -0.3];
    let b = dmatrix![0.0, 0.0, 0.0; 1.0, 0.5, 0.0; 0.0, 0.0, 0.2; 0.0, 1.0, 1.0];
    let c = dmatrix![1.0, 0.0, 0.3, 0.0; 0.0, 0.0, 1.0, 0.0; 0.2, 1.0, 0.0, 0.5];
    let g = robctl_lti::StateSpace::new(a, b, c, DMatrix::from_element(3, 3, 0.05)).unwrap();
    let s = BlockStructure::from_blk(&[[1, 0], [2, 2]]).unwrap();
    let w: Vec<f64> = (0..80)
        .map(|k| 0.1 * 100f64.powf(k as f64 / 79.0))
        .collect();
    let sw = mu_sweep(&g, &w, &s).unwrap();
    for (k, bd) in sw.bounds.iter().enumerate() {
        let m = g.evalfr(Complex64::new(0.0, w[k])).unwrap();
        let alone = mussv(&m, &s).unwrap();
        assert!(
            (alone.upper - bd.upper).abs() <= 2e-6 * alone.upper,
            "{k}: {} vs {}",
            alone.upper,
            bd.upper
        );
        assert!(bd.lower <= bd.upper * (1.0 + 1e-10));
    }
    let r = sw.refined.as_ref().unwrap();
    assert!(r.bounds.upper >= sw.peak_upper());
    assert!(r.freq >= w[sw.peak_index - 1] && r.freq <= w[sw.peak_index + 1]);
    assert_eq!(sw.peak().1, r.bounds.upper);
}

fn mixed_case(k: usize, v: &[f64], w: &[f64], alpha: f64) -> Result<(), TestCaseError> {
    prop_assume!(alpha.abs() > 1e-2);
    let s = &mixed_structures()[k];
    let (p, q) = s.m_shape();
    let m = matrix(p, q, v);
    let up = mu_upper(&m, s).unwrap();
    let (cert, tol) = mixed_certificate(&m, &up);
    prop_assert!(
        (cert - up.value).abs() <= tol,
        "certificate {cert} vs {} (rounding bound {tol})",
        up.value
    );
    let cplx = mu_upper(&m, &complexified(s)).unwrap();
    prop_assert!(
        up.value <= cplx.value * (1.0 + 1e-9),
        "mixed {} > complex {}",
        up.value,
        cplx.value
    );
    let scaled = mu_upper(&(&m * Complex64::new(alpha, 0.0)), s).unwrap();
    // Two runs of the optimizer agree to 1e-9: the convex (D, G) stage stops at a level gap of
    // 1e-12 relative (`upper/gevp.rs`); on 1000 cases of each test the largest disagreement
    // stayed below this.
    prop_assert!(
        (scaled.value - alpha.abs() * up.value).abs() <= 1e-9 * scaled.value.max(1e-12),
        "{} vs {}",
        scaled.value,
        alpha.abs() * up.value
    );
    let u = block_unitary(s, w);
    let rot = mu_upper(&(&u * &m * u.adjoint()), s).unwrap();
    prop_assert!(
        (rot.value - up.value).abs() <= 1e-9 * up.value.max(1e-12),
        "{} vs {}",
        rot.value,
        up.value
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// As `mixed_bound_certified_and_below_complex` for structures with a repeated 2×2 block
    /// (a matrix D): a repeated real 2×2 block beside a full 1×1 block, and a real scalar
    /// beside a repeated complex 2×2 block. Here the infimum is often approached only as D
    /// becomes singular; the optimizer's floor on D is invariant to the scale of M and to the
    /// block unitaries, so the runs still agree to 1e-9.
    #[test]
    fn mixed_repeated_block_homogeneous(k in prop::sample::select(vec![1usize, 3]), v in prop::collection::vec(-1.0f64..1.0, 72), w in prop::collection::vec(-1.0f64..1.0, 72), alpha in -3.0f64..3.0) {
        mixed_case(k, &v, &w, alpha)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The mixed lower bound: below the mixed upper bound and the complexified lower bound's
    /// upper bound, Δ real on the real blocks and in the structure, I − MΔ singular.
    #[test]
    fn mixed_lower_certified_real_and_below_upper(k in 0usize..4, v in prop::collection::vec(-1.0f64..1.0, 72)) {
        let s = &mixed_structures()[k];
        let (p, q) = s.m_shape();
        let m = matrix(p, q, &v);
        let b = mussv(&m, s).unwrap();
        let up_c = mu_upper(&m, &complexified(s)).unwrap();
        prop_assert!(b.lower <= b.upper * (1.0 + 1e-9), "lower {} > upper {}", b.lower, b.upper);
        prop_assert!(b.lower <= up_c.value * (1.0 + 1e-9));
        let d = b.delta.as_ref().unwrap();
        if b.lower > 0.0 {
            prop_assert!(b.det_check <= 1e-10, "det check {}", b.det_check);
            prop_assert!(in_structure(s, d));
            prop_assert!((d.singular_values().max() * b.lower - 1.0).abs() < 1e-9);
            for (i, blk) in s.blocks().iter().enumerate() {
                if matches!(blk, Block::RepeatedReal(_)) {
                    let off: usize = s.blocks()[..i].iter().map(|x| x.shape().0).sum();
                    let offc: usize = s.blocks()[..i].iter().map(|x| x.shape().1).sum();
                    prop_assert_eq!(d[(off, offc)].im, 0.0);
                }
            }
        }
    }
}
