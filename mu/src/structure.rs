//! Block structures of the uncertainty Δ and their bookkeeping.
//!
//! Convention (that of MATLAB `mussv`'s `BLK`): Δ = blockdiag(Δ₁, …, Δ_N) in the order
//! given, where block i is
//! - `Full { rows: r, cols: c }`: a full complex r×c matrix (`BLK` row `[r c]`);
//! - `RepeatedComplex(k)`: δ·I_k with one complex scalar δ (`BLK` row `[k 0]`);
//! - `RepeatedReal(k)`: δ·I_k with one real scalar δ (`BLK` row `[-k 0]`).
//!
//! Δ is (Σ rᵢ)×(Σ cᵢ), so M must be (Σ cᵢ)×(Σ rᵢ) for M·Δ to be square: the **rows** of M are
//! partitioned by the blocks' column counts cᵢ and the **columns** of M by their row counts rᵢ.
//! For square blocks both partitions coincide.

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::{Error, Result};

/// One block of the uncertainty structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Block {
    /// A full complex block Δᵢ ∈ ℂ^{rows×cols}.
    Full {
        /// Rows of Δᵢ (= columns of M it occupies).
        rows: usize,
        /// Columns of Δᵢ (= rows of M it occupies).
        cols: usize,
    },
    /// A repeated complex scalar δ·I_k.
    RepeatedComplex(usize),
    /// A repeated real scalar δ·I_k, δ ∈ ℝ. The upper bound is the mixed D,G bound (M square
    /// with square blocks; otherwise the block is treated as complex, valid but conservative),
    /// the lower bound a certified search with real δ (see [`crate::mussv()`]).
    RepeatedReal(usize),
}

impl Block {
    /// A square full complex k×k block.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// assert_eq!(Block::full(3).shape(), (3, 3));
    /// ```
    pub fn full(k: usize) -> Self {
        Block::Full { rows: k, cols: k }
    }

    /// `(rows, cols)` of the block Δᵢ.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// assert_eq!(Block::Full { rows: 1, cols: 2 }.shape(), (1, 2));
    /// ```
    pub fn shape(&self) -> (usize, usize) {
        match *self {
            Block::Full { rows, cols } => (rows, cols),
            Block::RepeatedComplex(k) | Block::RepeatedReal(k) => (k, k),
        }
    }

    /// True for a repeated scalar block (complex or real).
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// assert!(Block::RepeatedComplex(2).is_repeated() && !Block::full(2).is_repeated());
    /// ```
    pub fn is_repeated(&self) -> bool {
        !matches!(self, Block::Full { .. })
    }
}

/// A validated block structure Δ = blockdiag(Δ₁, …, Δ_N) (module docs: the convention).
///
/// # Example
/// ```
/// use robctl_mu::{Block, BlockStructure};
/// // MATLAB BLK = [2 2; 3 0; 1 2]: a 2×2 full block, δI₃, a 1×2 full block.
/// let s = BlockStructure::from_blk(&[[2, 2], [3, 0], [1, 2]]).unwrap();
/// assert_eq!(s.blocks()[1], Block::RepeatedComplex(3));
/// // Δ is 6×7, so M must be 7×6.
/// assert_eq!(s.delta_shape(), (6, 7));
/// assert_eq!(s.m_shape(), (7, 6));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockStructure {
    blocks: Vec<Block>,
    /// Offsets of each block in M's rows (partition by the blocks' column counts), len N+1.
    row_off: Vec<usize>,
    /// Offsets of each block in M's columns (partition by the blocks' row counts), len N+1.
    col_off: Vec<usize>,
}

impl BlockStructure {
    /// Validates a list of blocks.
    ///
    /// # Errors
    /// [`Error::Structure`] if the list is empty or a block has a zero dimension.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::full(2), Block::RepeatedComplex(1)]).unwrap();
    /// assert_eq!(s.m_shape(), (3, 3));
    /// assert!(BlockStructure::new(vec![]).is_err());
    /// ```
    pub fn new(blocks: Vec<Block>) -> Result<Self> {
        if blocks.is_empty() {
            return Err(Error::Structure {
                why: "no blocks given".into(),
            });
        }
        let mut row_off = vec![0];
        let mut col_off = vec![0];
        for (i, b) in blocks.iter().enumerate() {
            let (r, c) = b.shape();
            if r == 0 || c == 0 {
                return Err(Error::Structure {
                    why: format!("block {i} ({b:?}) has a zero dimension"),
                });
            }
            row_off.push(row_off[i] + c);
            col_off.push(col_off[i] + r);
        }
        Ok(Self {
            blocks,
            row_off,
            col_off,
        })
    }

    /// Parses MATLAB's `BLK` rows: `[r c]` full r×c, `[k 0]` repeated complex δI_k,
    /// `[-k 0]` repeated real δI_k.
    ///
    /// # Errors
    /// [`Error::Structure`] for a zero row size, a negative column entry or a row `[-k c]`
    /// with c ≠ 0.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::from_blk(&[[-1, 0], [2, 0]]).unwrap();
    /// assert_eq!(s.blocks(), &[Block::RepeatedReal(1), Block::RepeatedComplex(2)]);
    /// assert!(BlockStructure::from_blk(&[[0, 3]]).is_err());
    /// ```
    #[doc(alias = "BLK")]
    pub fn from_blk(blk: &[[i64; 2]]) -> Result<Self> {
        let mut blocks = Vec::with_capacity(blk.len());
        for (i, &[r, c]) in blk.iter().enumerate() {
            let bad = |why: &str| Error::Structure {
                why: format!("BLK row {i} = [{r} {c}]: {why}"),
            };
            let b = match (r, c) {
                (r, 0) if r > 0 => Block::RepeatedComplex(r as usize),
                (r, 0) if r < 0 => Block::RepeatedReal(r.unsigned_abs() as usize),
                (r, c) if r > 0 && c > 0 => Block::Full {
                    rows: r as usize,
                    cols: c as usize,
                },
                _ => {
                    return Err(bad(
                        "expected [r c] (full), [k 0] or [-k 0] with r, c, k > 0",
                    ));
                }
            };
            blocks.push(b);
        }
        Self::new(blocks)
    }

    /// The blocks in order.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::full(2), Block::RepeatedComplex(1)]).unwrap();
    /// assert_eq!(s.blocks()[0], Block::full(2));
    /// ```
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// Number of blocks.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::full(2), Block::RepeatedComplex(1)]).unwrap();
    /// assert_eq!(s.len(), 2);
    /// ```
    pub fn len(&self) -> usize {
        self.blocks.len()
    }

    /// Always false (a structure has at least one block); for clippy's `len_without_is_empty`.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::full(1)]).unwrap();
    /// assert!(!s.is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// `(rows, cols)` of Δ: (Σ rᵢ, Σ cᵢ).
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::Full { rows: 1, cols: 2 }]).unwrap();
    /// assert_eq!(s.delta_shape(), (1, 2));
    /// ```
    pub fn delta_shape(&self) -> (usize, usize) {
        (self.col_off[self.len()], self.row_off[self.len()])
    }

    /// `(rows, cols)` M must have: (Σ cᵢ, Σ rᵢ).
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::Full { rows: 1, cols: 2 }]).unwrap();
    /// assert_eq!(s.m_shape(), (2, 1));
    /// ```
    pub fn m_shape(&self) -> (usize, usize) {
        (self.row_off[self.len()], self.col_off[self.len()])
    }

    /// True if some block is a repeated real scalar.
    ///
    /// # Example
    /// ```
    /// use robctl_mu::{Block, BlockStructure};
    /// let s = BlockStructure::new(vec![Block::RepeatedReal(2), Block::full(1)]).unwrap();
    /// assert!(s.has_real());
    /// ```
    pub fn has_real(&self) -> bool {
        self.blocks
            .iter()
            .any(|b| matches!(b, Block::RepeatedReal(_)))
    }

    /// Range of M's rows belonging to block i (= Δᵢ's columns).
    pub(crate) fn rows_of(&self, i: usize) -> std::ops::Range<usize> {
        self.row_off[i]..self.row_off[i + 1]
    }

    /// Range of M's columns belonging to block i (= Δᵢ's rows).
    pub(crate) fn cols_of(&self, i: usize) -> std::ops::Range<usize> {
        self.col_off[i]..self.col_off[i + 1]
    }

    /// Checks that `m` fits the structure and is finite.
    ///
    /// # Errors
    /// [`Error::Dimension`] if `m` is not (Σ cᵢ)×(Σ rᵢ); [`Error::Argument`] for a non-finite
    /// entry.
    ///
    /// # Example
    /// ```
    /// use nalgebra::DMatrix;
    /// use robctl_mu::{BlockStructure, Complex64};
    /// let s = BlockStructure::from_blk(&[[1, 2]]).unwrap();
    /// assert!(s.check(&DMatrix::<Complex64>::zeros(2, 1)).is_ok());
    /// assert!(s.check(&DMatrix::<Complex64>::zeros(1, 2)).is_err());
    /// ```
    pub fn check(&self, m: &DMatrix<Complex64>) -> Result<()> {
        let (p, q) = self.m_shape();
        if m.shape() != (p, q) {
            return Err(Error::Dimension {
                what: format!("M for block structure {:?}", self.blocks),
                expected: format!("{p}×{q}"),
                found: format!("{}×{}", m.nrows(), m.ncols()),
            });
        }
        if let Some(k) = m
            .iter()
            .position(|z| !z.re.is_finite() || !z.im.is_finite())
        {
            return Err(Error::Argument {
                what: "M".into(),
                why: format!(
                    "non-finite entry at ({}, {})",
                    k % m.nrows().max(1),
                    k / m.nrows().max(1)
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_follow_the_mussv_convention() {
        // Δ₁ 2×3 full, δI₂: Δ is 4×5, M is 5×4; M's rows split 3+2, columns 2+2.
        let s = BlockStructure::from_blk(&[[2, 3], [2, 0]]).unwrap();
        assert_eq!(s.delta_shape(), (4, 5));
        assert_eq!(s.m_shape(), (5, 4));
        assert_eq!((s.rows_of(0), s.rows_of(1)), (0..3, 3..5));
        assert_eq!((s.cols_of(0), s.cols_of(1)), (0..2, 2..4));
    }

    #[test]
    fn invalid_structures_and_matrices_are_reported() {
        assert!(matches!(
            BlockStructure::from_blk(&[[-2, 1]]),
            Err(Error::Structure { .. })
        ));
        assert!(matches!(
            BlockStructure::from_blk(&[]),
            Err(Error::Structure { .. })
        ));
        let s = BlockStructure::from_blk(&[[-1, 0], [1, 1]]).unwrap();
        assert!(s.has_real());
        let mut m = DMatrix::<Complex64>::zeros(2, 2);
        assert!(s.check(&m).is_ok());
        m[(1, 0)] = Complex64::new(f64::NAN, 0.0);
        let e = s.check(&m).unwrap_err().to_string();
        assert!(e.contains("(1, 0)"), "{e}");
        let e = s.check(&DMatrix::zeros(3, 2)).unwrap_err().to_string();
        assert!(e.contains("2×2") && e.contains("3×2"), "{e}");
    }
}
