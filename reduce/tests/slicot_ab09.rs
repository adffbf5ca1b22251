//! SLICOT example programs AB09AD (BT), AB09BD (SPA), AB09CD (Hankel-norm), AB09MD (BT of an
//! unstable system with `ALPHA`) and AB09ND (SPA of an unstable system with `ALPHA`): data
//! from `shared/benchmarks/slicot-examples`, compared to the printed results (4 decimals) —
//! the order, the HSVs, `Dr`, the reduced model's frequency response, and the printed
//! matrices themselves after the one state transformation that maps ours onto them (state
//! coordinates are not unique, so the matrices can only be compared up to it); and TB01KD
//! (the additive spectral decomposition behind `stabsep`).

#![allow(clippy::unwrap_used)] // Test helpers: a malformed reference file should fail loudly.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use robctl_lti::{Complex64, StateSpace};
use robctl_reduce::{Method, Order, balred_with, hankelmr, hsvd_with};

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/benchmarks/slicot-examples"
    ))
    .join(rel)
}

/// Tokens after the title line; Fortran `D` exponents read as `E`.
fn tokens(rtn: &str) -> Vec<String> {
    let text = std::fs::read_to_string(shared(&format!("data/{rtn}.dat"))).unwrap();
    text.lines()
        .skip(1)
        .flat_map(|l| l.split_whitespace().map(|t| t.replace(['D', 'd'], "E")))
        .collect()
}

fn take(t: &[String], at: &mut usize, r: usize, c: usize) -> DMatrix<f64> {
    let m = DMatrix::from_fn(r, c, |i, j| t[*at + i * c + j].parse::<f64>().unwrap());
    *at += r * c;
    m
}

/// A printed matrix after the line containing `title` (rows until a blank line).
fn printed(rtn: &str, title: &str) -> Option<DMatrix<f64>> {
    let text = std::fs::read_to_string(shared(&format!("results/{rtn}.res"))).unwrap();
    let mut lines = text.lines().skip_while(|l| !l.contains(title));
    lines.next()?;
    let rows: Vec<Vec<f64>> = lines
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let c = rows.first()?.len();
    Some(DMatrix::from_fn(rows.len(), c, |i, j| rows[i][j]))
}

fn printed_order(rtn: &str) -> usize {
    let text = std::fs::read_to_string(shared(&format!("results/{rtn}.res"))).unwrap();
    let l = text
        .lines()
        .find(|l| l.contains("order of reduced model"))
        .unwrap();
    l.split('=').nth(1).unwrap().trim().parse().unwrap()
}

/// Reads (sys, scalars) with `nscal` header items after N, M, P.
fn model(rtn: &str, nscal: usize, has_d: bool) -> (StateSpace, Vec<String>) {
    let t = tokens(rtn);
    let n: usize = t[0].parse().unwrap();
    let m: usize = t[1].parse().unwrap();
    let p: usize = t[2].parse().unwrap();
    let head = t[3..3 + nscal].to_vec();
    let mut at = 3 + nscal;
    let a = take(&t, &mut at, n, n);
    let b = take(&t, &mut at, n, m);
    let c = take(&t, &mut at, p, n);
    let d = if has_d {
        take(&t, &mut at, p, m)
    } else {
        DMatrix::zeros(p, m)
    };
    (StateSpace::new(a, b, c, d).unwrap(), head)
}

/// `max_k ‖G₁(jω_k) − G₂(jω_k)‖_F / ‖G₂(jω_k)‖_F` on a few frequencies.
fn fr_dev(g1: &StateSpace, g2: &StateSpace) -> f64 {
    [0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0]
        .iter()
        .map(|&w| {
            let s = Complex64::new(0.0, w);
            let (a, b) = (g1.evalfr(s).unwrap(), g2.evalfr(s).unwrap());
            (a - &b).norm() / b.norm()
        })
        .fold(0.0, f64::max)
}

fn printed_sys(rtn: &str, p: usize, m: usize) -> StateSpace {
    let ar = printed(rtn, "matrix Ar").unwrap();
    let br = printed(rtn, "matrix Br").unwrap();
    let cr = printed(rtn, "matrix Cr").unwrap();
    let dr = printed(rtn, "matrix Dr").unwrap_or_else(|| DMatrix::zeros(p, m));
    StateSpace::new(ar, br, cr, dr).unwrap()
}

/// HSVs to the printed 4 decimals (half a unit of the last digit, plus one for rounding).
fn check_hsv(rtn: &str, got: &[f64]) {
    let text = std::fs::read_to_string(shared(&format!("results/{rtn}.res"))).unwrap();
    let line = text
        .lines()
        .skip_while(|l| !l.contains("singular values"))
        .nth(1)
        .unwrap();
    let want: Vec<f64> = line
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(got.len(), want.len(), "{rtn}: HSV count");
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-4, "{rtn}: σ = {g:.6} vs printed {w}");
    }
}

/// The printed 4-decimal reduced matrices carry relative errors up to ~5e-5/|entry|; the
/// resulting response deviation is bounded here by 2e-3 (measured values are printed).
const FR_TOL: f64 = 2e-3;

#[test]
fn ab09ad_balanced_truncation() {
    let (g, head) = model("AB09AD", 6, false);
    let tol: f64 = head[1].parse().unwrap();
    let h = hsvd_with(&g, 0.0).unwrap();
    check_hsv("AB09AD", &h.hsv);
    // ORDSEL = 'A': order = number of σ > TOL (AB09AD), i.e. bound-free selection.
    let r = h.hsv.iter().filter(|&&s| s > tol).count();
    assert_eq!(r, printed_order("AB09AD"));
    for method in [Method::SqrtBalanced, Method::BalancingFree] {
        let red = balred_with(&g, Order::Fixed(r), method, 0.0).unwrap();
        let dev = fr_dev(&red.sys, &printed_sys("AB09AD", g.ny(), g.nu()));
        eprintln!("AB09AD {method:?}: response deviation from printed Gr {dev:.2e}");
        assert!(dev <= FR_TOL, "{method:?}: {dev:.3e}");
    }
}

#[test]
fn ab09bd_singular_perturbation() {
    let (g, head) = model("AB09BD", 7, true);
    let tol: f64 = head[1].parse().unwrap();
    let h = hsvd_with(&g, 0.0).unwrap();
    check_hsv("AB09BD", &h.hsv);
    let r = h.hsv.iter().filter(|&&s| s > tol).count();
    assert_eq!(r, printed_order("AB09BD"));
    let red = balred_with(&g, Order::Fixed(r), Method::SingularPerturbation, 0.0).unwrap();
    let dev = fr_dev(&red.sys, &printed_sys("AB09BD", g.ny(), g.nu()));
    eprintln!("AB09BD SPA: response deviation from printed Gr {dev:.2e}");
    assert!(dev <= FR_TOL, "{dev:.3e}");
}

#[test]
fn ab09md_unstable_with_alpha() {
    let (g, head) = model("AB09MD", 7, false);
    let alpha: f64 = head[1].parse().unwrap();
    let tol: f64 = head[2].parse().unwrap();
    let h = hsvd_with(&g, alpha).unwrap();
    check_hsv("AB09MD", &h.hsv);
    let r = h.n_unstable + h.hsv.iter().filter(|&&s| s > tol).count();
    assert_eq!(r, printed_order("AB09MD"));
    // The example runs JOB = 'N' (balancing-free); both variants give the same Gr.
    for method in [Method::SqrtBalanced, Method::BalancingFree] {
        let red = balred_with(&g, Order::Fixed(r), method, alpha).unwrap();
        let dev = fr_dev(&red.sys, &printed_sys("AB09MD", g.ny(), g.nu()));
        eprintln!("AB09MD {method:?}: response deviation from printed Gr {dev:.2e}");
        assert!(dev <= FR_TOL, "{dev:.3e}");
    }
}

#[test]
fn ab09cd_hankel_norm() {
    let (g, head) = model("AB09CD", 6, true);
    let tol: f64 = head[1].parse().unwrap();
    let h = hsvd_with(&g, 0.0).unwrap();
    check_hsv("AB09CD", &h.hsv);
    let r = h.hsv.iter().filter(|&&s| s > tol).count();
    assert_eq!(r, printed_order("AB09CD"));
    let ours = hankelmr(&g, Order::Fixed(r)).unwrap();
    let theirs = printed_sys("AB09CD", g.ny(), g.nu());
    // Ours must have Hankel-norm error σ_{r+1} to working accuracy.
    let e_ours = hsvd_with(&(&g - &ours.reduced.sys).unwrap(), 0.0)
        .unwrap()
        .hsv[0];
    let e_theirs = hsvd_with(&(&g - &theirs).unwrap(), 0.0).unwrap().hsv[0];
    assert!(
        (e_ours - h.hsv[r]).abs() <= 1e-10 * h.hsv[r],
        "{e_ours} vs {}",
        h.hsv[r]
    );
    // SLICOT's printed 4-decimal Gh is only that accurate: its Hankel error may move from σ
    // by about ‖ΔGh‖∞ (a few 1e-4 here), so it is checked against σ within 1% only.
    assert!(
        (e_theirs - h.hsv[r]).abs() <= 1e-2 * h.hsv[r],
        "{e_theirs} vs {}",
        h.hsv[r]
    );
    let dev = fr_dev(&ours.reduced.sys, &theirs);
    eprintln!(
        "AB09CD: ‖G − Gh‖_H ours {e_ours:.6e}, printed Gh {e_theirs:.6e}, σ = {:.6e}; \
         response deviation from printed Gh {dev:.2e}",
        h.hsv[r]
    );
    assert!(dev <= FR_TOL, "{dev:.3e}");
}

/// The similarity `T` (`x_printed = T x_ours`) that best maps ours onto the printed model in
/// least squares: `T A_o ≈ A_p T`, `T B_o ≈ B_p`, `C_o ≈ C_p T` (linear in `vec T`). For two
/// minimal realizations of one transfer function the exact `T` is unique, so a small misfit
/// after it is evidence that the printed matrices are ours to their printed digits.
fn similarity_fit(ours: &StateSpace, printed: &StateSpace) -> DMatrix<f64> {
    let (ao, bo, co, _) = ours.matrices();
    let (ap, bp, cp, _) = printed.matrices();
    let (n, m, p) = (ours.nx(), ours.nu(), ours.ny());
    let i = DMatrix::<f64>::identity(n, n);
    let rows = n * n + n * m + p * n;
    let mut k = DMatrix::<f64>::zeros(rows, n * n);
    let mut rhs = DVector::<f64>::zeros(rows);
    // vec(T A_o − A_p T) = (A_oᵀ ⊗ I − I ⊗ A_p) vec T.
    k.view_mut((0, 0), (n * n, n * n))
        .copy_from(&(ao.transpose().kronecker(&i) - i.kronecker(ap)));
    // vec(T B_o) = (B_oᵀ ⊗ I) vec T = vec B_p.
    k.view_mut((n * n, 0), (n * m, n * n))
        .copy_from(&bo.transpose().kronecker(&i));
    rhs.rows_mut(n * n, n * m)
        .copy_from(&DVector::from_column_slice(bp.as_slice()));
    // vec(C_p T) = (I ⊗ C_p) vec T = vec C_o.
    k.view_mut((n * n + n * m, 0), (p * n, n * n))
        .copy_from(&i.kronecker(cp));
    rhs.rows_mut(n * n + n * m, p * n)
        .copy_from(&DVector::from_column_slice(co.as_slice()));
    let t = k.svd(true, true).solve(&rhs, 1e-12).unwrap();
    DMatrix::from_column_slice(n, n, t.as_slice())
}

/// Largest entry deviation of `T·ours·T⁻¹` from the printed matrices (A, B, C).
fn printed_matrix_dev(ours: &StateSpace, printed: &StateSpace) -> f64 {
    let t = similarity_fit(ours, printed);
    let tinv = t.clone().try_inverse().unwrap();
    let (ao, bo, co, _) = ours.matrices();
    let (ap, bp, cp, _) = printed.matrices();
    let da = &t * ao * &tinv - ap;
    let db = &t * bo - bp;
    let dc = co * &tinv - cp;
    da.amax().max(db.amax()).max(dc.amax())
}

/// Printed to 4 decimals: an entry is known to ±5e-5. The fitted `T` is itself determined
/// from rounded data, which adds a rounding of the same size to the transformed entries, so
/// the test allows one unit of the last printed digit, 1e-4.
const PRINTED_TOL: f64 = 1e-4;

fn check_printed(rtn: &str, ours: &StateSpace, what: &str) {
    let printed = printed_sys(rtn, ours.ny(), ours.nu());
    let dev = printed_matrix_dev(ours, &printed);
    let dd = (ours.d() - printed.d()).amax();
    eprintln!(
        "{rtn} {what}: printed (Ar, Br, Cr) reproduced to {dev:.2e} after the fitted \
               similarity; Dr to {dd:.2e}"
    );
    assert!(
        dev <= PRINTED_TOL,
        "{rtn} {what}: matrices off by {dev:.3e}"
    );
    // Dr does not depend on the coordinates: half a unit of the last digit (+ rounding).
    assert!(dd <= 5.0e-5 + 1e-12, "{rtn} {what}: Dr off by {dd:.3e}");
}

#[test]
fn printed_matrices_up_to_similarity() {
    let (g, head) = model("AB09AD", 6, false);
    let tol: f64 = head[1].parse().unwrap();
    let r = hsvd_with(&g, 0.0)
        .unwrap()
        .hsv
        .iter()
        .filter(|&&s| s > tol)
        .count();
    for method in [Method::SqrtBalanced, Method::BalancingFree] {
        let red = balred_with(&g, Order::Fixed(r), method, 0.0).unwrap();
        check_printed("AB09AD", &red.sys, &format!("{method:?}"));
    }
    let (g, head) = model("AB09BD", 7, true);
    let tol: f64 = head[1].parse().unwrap();
    let r = hsvd_with(&g, 0.0)
        .unwrap()
        .hsv
        .iter()
        .filter(|&&s| s > tol)
        .count();
    let red = balred_with(&g, Order::Fixed(r), Method::SingularPerturbation, 0.0).unwrap();
    check_printed("AB09BD", &red.sys, "SPA");
    for (rtn, nscal, has_d, method) in [
        ("AB09MD", 7, false, Method::SqrtBalanced),
        ("AB09MD", 7, false, Method::BalancingFree),
        ("AB09ND", 8, true, Method::SingularPerturbation),
    ] {
        let (g, head) = model(rtn, nscal, has_d);
        let alpha: f64 = head[1].parse().unwrap();
        let tol: f64 = head[2].parse().unwrap();
        let h = hsvd_with(&g, alpha).unwrap();
        let r = h.n_unstable + h.hsv.iter().filter(|&&s| s > tol).count();
        let red = balred_with(&g, Order::Fixed(r), method, alpha).unwrap();
        check_printed(rtn, &red.sys, &format!("{method:?}"));
    }
    let (g, head) = model("AB09CD", 6, true);
    let tol: f64 = head[1].parse().unwrap();
    let r = hsvd_with(&g, 0.0)
        .unwrap()
        .hsv
        .iter()
        .filter(|&&s| s > tol)
        .count();
    let h = hankelmr(&g, Order::Fixed(r)).unwrap();
    check_printed("AB09CD", &h.reduced.sys, "Hankel");
}

#[test]
fn ab09nd_spa_unstable_with_alpha() {
    let (g, head) = model("AB09ND", 8, true);
    let alpha: f64 = head[1].parse().unwrap();
    let tol: f64 = head[2].parse().unwrap();
    let h = hsvd_with(&g, alpha).unwrap();
    check_hsv("AB09ND", &h.hsv);
    let r = h.n_unstable + h.hsv.iter().filter(|&&s| s > tol).count();
    assert_eq!(r, printed_order("AB09ND"));
    let red = balred_with(&g, Order::Fixed(r), Method::SingularPerturbation, alpha).unwrap();
    assert_eq!(red.n_unstable, h.n_unstable);
    // SPA keeps the DC gain of the stable part, and the unstable part is kept: Gr(0) = G(0).
    let z = Complex64::new(0.0, 0.0);
    let (g0, r0) = (g.evalfr(z).unwrap(), red.sys.evalfr(z).unwrap());
    assert!((&g0 - &r0).norm() <= 1e-12 * g0.norm());
    let dev = fr_dev(&red.sys, &printed_sys("AB09ND", g.ny(), g.nu()));
    eprintln!("AB09ND: response deviation from printed Gr {dev:.2e}");
    assert!(dev <= FR_TOL, "{dev:.3e}");
}

/// `g` with every entry moved by a uniform pseudo-random amount in `±half` (the rounding of a
/// print), `seed` choosing the pattern.
fn jittered(g: &StateSpace, half: f64, seed: u64) -> StateSpace {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut j = |m: &DMatrix<f64>| m.map(|v| v + half * next());
    StateSpace::new(j(g.a()), j(g.b()), j(g.c()), j(g.d())).unwrap()
}

/// TB01KD: the additive spectral decomposition at `ALPHA = −1` (continuous, `STDOM = U`: the
/// two eigenvalues right of −1 form the first part). Ours is `stabsep(g, −1)`; each part is
/// compared by frequency response with the part of TB01KD's printed block-diagonal system.
/// The print has 4 decimals, so the tolerance is what rounding of that print can do: 3× the
/// largest deviation among 20 copies of the printed parts with every entry moved by up to
/// half a unit (5e-5).
#[test]
fn tb01kd_spectral_separation() {
    let (g, head) = model("TB01KD", 4, false);
    assert_eq!(
        (head[0].as_str(), head[1].as_str(), head[2].as_str()),
        ("-1.0", "C", "U")
    );
    let alpha: f64 = head[0].parse().unwrap();
    let dec = robctl_reduce::stabsep(&g, alpha).unwrap();
    let a = printed("TB01KD", "inv(U)*A*U").unwrap();
    let b = printed("TB01KD", "inv(U)*B").unwrap();
    let c = printed("TB01KD", "C*U").unwrap();
    let ndim = 2; // "The number of eigenvalues in the domain of interest = 2"
    let n = a.nrows();
    let part = |r: std::ops::Range<usize>| {
        let k = r.len();
        StateSpace::new(
            a.view((r.start, r.start), (k, k)).into_owned(),
            b.rows(r.start, k).into_owned(),
            c.columns(r.start, k).into_owned(),
            DMatrix::zeros(c.nrows(), b.ncols()),
        )
        .unwrap()
    };
    let (pub_u, pub_s) = (part(0..ndim), part(ndim..n));
    assert_eq!((dec.unstable.nx(), dec.stable.nx()), (ndim, n - ndim));
    for (what, ours, theirs) in [
        ("inside", &dec.unstable, &pub_u),
        ("outside", &dec.stable, &pub_s),
    ] {
        let dev = fr_dev(ours, theirs);
        let print = (1..=20)
            .map(|k| fr_dev(&jittered(theirs, 0.5e-4, k), theirs))
            .fold(0.0, f64::max);
        println!("TB01KD {what}: response deviation {dev:.2e}, print rounding up to {print:.2e}");
        assert!(dev <= 3.0 * print, "{what}: {dev:.2e} > 3 × {print:.2e}");
    }
}
