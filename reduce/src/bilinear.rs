//! The bilinear (Möbius) map between discrete and continuous time used to carry the optimal
//! Hankel-norm approximation over to discrete-time models.
//!
//! `z = (1 + s)/(1 − s)` maps the open unit disc onto the open left half plane and the unit
//! circle onto the imaginary axis (`z = e^{jθ} ↔ s = j·tan(θ/2)`), so `G_c(s) = G_d(z)`
//! has the same L∞ norm (the sup over the boundary is taken over the same values). With the
//! `√2` scaling below, the continuous Gramians of `(A_c, B_c, C_c)` equal the discrete
//! Gramians of `(A, B, C)`, so the Hankel singular values (and hence Hankel norms) are equal
//! too; an optimal Hankel-norm approximation of `G_c` maps back to one of `G_d` with the same
//! errors. This is how SLICOT `AB09CD` treats `DICO = 'D'` (through `AB04MD`).
//!
//! # References
//! - K. Glover, Int. J. Control 39 (1984) 1115–1193, §4 (invariance under the bilinear map).
//! - SLICOT `AB04MD` (the bilinear transformation with `ALPHA = BETA = 1`).

use nalgebra::DMatrix;
use robctl_lti::{StateSpace, TimeBase};

use crate::error::{Error, Result};

/// `(A, B, C, D)` (discrete, no pole at `z = −1`) to `A_c = (I + A)⁻¹(A − I)`,
/// `B_c = √2 (I + A)⁻¹B`, `C_c = √2 C (I + A)⁻¹`, `D_c = D − C (I + A)⁻¹B`.
pub(crate) fn d2c(sys: &StateSpace) -> Result<StateSpace> {
    let (a, b, c, d) = sys.matrices();
    let n = sys.nx();
    let i = DMatrix::<f64>::identity(n, n);
    let lu = (&i + a).lu();
    let (m_a, m_b) = match (lu.solve(&(a - &i)), lu.solve(b)) {
        (Some(x), Some(y)) => (x, y),
        _ => return Err(singular("I + A (discrete → continuous bilinear map)")),
    };
    // C (I + A)⁻¹ = ((I + A)⁻ᵀ Cᵀ)ᵀ.
    let lut = (&i + a).transpose().lu();
    let c_m = lut
        .solve(&c.transpose())
        .ok_or_else(|| singular("I + A (discrete → continuous bilinear map)"))?
        .transpose();
    let r2 = std::f64::consts::SQRT_2;
    let dc = d - c * &m_b;
    Ok(StateSpace::new(m_a, m_b * r2, c_m * r2, dc)?)
}

/// The inverse map back to discrete time with sample time `dt`: `A = (I + A_c)(I − A_c)⁻¹`,
/// `B = √2 (I − A_c)⁻¹B_c`, `C = √2 C_c (I − A_c)⁻¹`, `D = D_c + C_c (I − A_c)⁻¹B_c`.
pub(crate) fn c2d(sys: &StateSpace, time: TimeBase) -> Result<StateSpace> {
    let (a, b, c, d) = sys.matrices();
    let n = sys.nx();
    let i = DMatrix::<f64>::identity(n, n);
    // (I − A_c)⁻¹ once: A_c is stable here, so I − A_c has its eigenvalues in Re > 1.
    let ninv = (&i - a)
        .lu()
        .solve(&i)
        .ok_or_else(|| singular("I − A_c (continuous → discrete bilinear map)"))?;
    // (I + A_c)(I − A_c)⁻¹ = 2(I − A_c)⁻¹ − I.
    let ad = &ninv * 2.0 - &i;
    let n_b = &ninv * b;
    let c_n = c * &ninv;
    let r2 = std::f64::consts::SQRT_2;
    let dd = d + &c_n * b;
    Ok(StateSpace::with_time(ad, n_b * r2, c_n * r2, dd, time)?)
}

fn singular(what: &str) -> Error {
    Error::Numerical {
        what: what.into(),
        why: "the matrix is singular (a pole at z = −1, or at s = 1)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;
    use robctl_lti::Complex64;

    #[test]
    fn round_trip_and_boundary_values() {
        let g = StateSpace::new_discrete(
            dmatrix![0.5, 0.2; -0.3, 0.1],
            dmatrix![1.0; 0.5],
            dmatrix![1.0, -2.0],
            dmatrix![0.3],
            0.1,
        )
        .unwrap();
        let gc = d2c(&g).unwrap();
        // G_c(jω) = G_d(e^{jθ}) with ω = tan(θ/2).
        for theta in [0.1_f64, 1.0, 2.5] {
            let z = Complex64::from_polar(1.0, theta);
            let s = Complex64::new(0.0, (theta / 2.0).tan());
            let (a, b) = (g.evalfr(z).unwrap(), gc.evalfr(s).unwrap());
            assert!((a - b).norm() < 1e-14);
        }
        let back = c2d(&gc, g.time()).unwrap();
        assert!((back.a() - g.a()).norm() < 1e-14 && (back.b() - g.b()).norm() < 1e-14);
        assert!((back.c() - g.c()).norm() < 1e-14 && (back.d() - g.d()).norm() < 1e-14);
        assert!(back.time().is_discrete());
    }
}
