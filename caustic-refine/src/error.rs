//! Typed errors of the refinement layer.

use thiserror::Error;

/// Which of the two point sets an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The interpolated caustic photons I = y(A) (the refinement's domain).
    From,
    /// The target samples B (the refinement's range).
    To,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Side::From => "from (I)",
            Side::To => "to (B)",
        })
    }
}

/// Largest accepted coordinate magnitude: beyond it a squared distance can overflow to ∞,
/// and ∞ = ∞ would turn every comparison into a tie.
pub const MAX_COORDINATE: f64 = 1e150;

/// Everything that can go wrong when refining I onto B.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RefineError {
    /// A point set has no points.
    #[error("the {0} point set is empty")]
    Empty(Side),
    /// A bijective method was given sets of different sizes.
    #[error("I has {from_len} points but B has {to_len}: a bijective refinement needs equal sizes")]
    SizeMismatch {
        /// |I|
        from_len: usize,
        /// |B|
        to_len: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("{side} point {index} has a non-finite coordinate ({x:?}, {y:?})")]
    NonFinite {
        /// Which set.
        side: Side,
        /// Index of the point.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// A coordinate is finite but larger in magnitude than [`MAX_COORDINATE`].
    #[error(
        "{side} point {index} has a coordinate of magnitude above 1e150 ({x:?}, {y:?}): squared distances would overflow"
    )]
    OutOfRange {
        /// Which set.
        side: Side,
        /// Index of the point.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// A set has more points than the 32-bit indices used internally can address.
    #[error("the {side} point set has {len} points; at most {max} are supported")]
    TooLarge {
        /// Which set.
        side: Side,
        /// Its size.
        len: usize,
        /// The supported maximum.
        max: usize,
    },
    /// The inverse-CDF grid needs 1 ..= [`crate::MAX_GRID`] cells along each axis.
    #[error(
        "the inverse-CDF grid is {nx} × {ny}: both sizes must be between 1 and {max}",
        max = crate::MAX_GRID
    )]
    GridSize {
        /// Cells along x.
        nx: usize,
        /// Cells along y.
        ny: usize,
    },
    /// A neighbour count outside 1 ..= min(points − 1, [`crate::MAX_NEIGHBOURS`]).
    #[error("{k} neighbours per point asked of {len} points: need 1 ≤ k < {len} and k ≤ {max}")]
    NeighbourCount {
        /// The count asked for.
        k: usize,
        /// Points in the set.
        len: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A method name that no refiner answers to.
    #[error(
        "unknown refinement method {0:?} (expected farthest-closest, random, inverse-cdf or bidirectional)"
    )]
    UnknownMethod(String),
}
