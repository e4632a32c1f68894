//! Typed errors of the assignment layer.

use thiserror::Error;

/// Which of the two point sets an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The source set A (the caustic).
    Source,
    /// The target set B.
    Target,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Side::Source => "source",
            Side::Target => "target",
        })
    }
}

/// Largest accepted coordinate magnitude: beyond it a squared distance can overflow to ∞
/// (and ∞ − ∞ = NaN in the energy), as in `caustic_refine::MAX_COORDINATE`.
pub const MAX_COORDINATE: f64 = 1e150;

/// Smallest accepted span of a point set's coordinates, other than 0 (all points at one
/// position), for the energy and the bijective methods (`Emd::transport` rescales its costs
/// exactly and has no such limit): below it squared distances underflow (1e-150² = 1e-300 is near the smallest
/// normal f64), and the energy would silently lose its structure term. Scale such sets up:
/// with the default Frobenius norm, S and L both scale with the points, so a common scale
/// leaves the optimal assignment unchanged.
pub const MIN_EXTENT: f64 = 1e-150;

/// Largest point count of the dense methods (`greedy`, `paper-greedy`, `lap`, `emd`,
/// `sinkhorn`): they hold m×m (or |A|×|B|) matrices, and one m×m `f64` matrix at this size
/// takes 2.1 GB (`greedy` keeps four of them). For `emd` and `sinkhorn` transport between
/// sets of different sizes the bound is on the product, |A|·|B| ≤ `MAX_DENSE_POINTS²`.
/// Larger sets are what the subset pipeline of `caustic-blend` is for.
pub const MAX_DENSE_POINTS: usize = 16384;

/// Everything that can go wrong when assigning or transporting point sets.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AssignError {
    /// A point set has no points.
    #[error("the {0} point set is empty")]
    Empty(Side),
    /// A bijection was asked for between sets of different sizes.
    #[error(
        "the source has {source_len} points but the target has {target_len}: a bijection needs equal sizes"
    )]
    SizeMismatch {
        /// |A|
        source_len: usize,
        /// |B|
        target_len: usize,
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
    /// A set's coordinates span less than [`MIN_EXTENT`] (but not 0).
    #[error(
        "the {side} point set spans only {extent:?}, below 1e-150: squared distances would underflow (scale the points up)"
    )]
    TinyExtent {
        /// Which set.
        side: Side,
        /// The larger of its x and y spans.
        extent: f64,
    },
    /// The sets are too large for a method that holds dense |A|×|B| matrices
    /// (see [`MAX_DENSE_POINTS`]).
    #[error(
        "{method} needs dense {rows} × {cols} matrices ({gb:.3} GB each); at most {max} × {max} is supported",
        gb = gigabytes(.rows, .cols)
    )]
    TooLarge {
        /// The method's name.
        method: &'static str,
        /// |A|.
        rows: usize,
        /// |B|.
        cols: usize,
        /// [`MAX_DENSE_POINTS`].
        max: usize,
    },
    /// β must lie in [0, 1].
    #[error("beta = {0:?} is outside [0, 1]")]
    BetaOutOfRange(f64),
    /// A weight is negative, NaN or infinite, or all weights of a set are zero.
    #[error(
        "{side} weight {index} is {value:?}: weights must be finite and non-negative, with a positive sum"
    )]
    BadWeight {
        /// Which set.
        side: Side,
        /// Index of the weight (or the length of the set when the sum is zero).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The weight vector's length differs from the number of points.
    #[error("{side} has {points} points but {weights} weights")]
    WeightCount {
        /// Which set.
        side: Side,
        /// Number of points.
        points: usize,
        /// Number of weights.
        weights: usize,
    },
    /// Total masses of the two sides differ (exact transport needs balanced masses).
    #[error(
        "the source weights sum to {source_mass:?} but the target weights to {target_mass:?}: transport needs equal total mass"
    )]
    UnbalancedMass {
        /// Σ source weights.
        source_mass: f64,
        /// Σ target weights.
        target_mass: f64,
    },
    /// The entropic regularization must be finite and positive.
    #[error("regularization {0:?} must be finite and positive")]
    BadRegularization(f64),
    /// A cost matrix (or potential) entry is NaN or infinite.
    #[error("cost entry ({row}, {col}) is {value:?}: costs must be finite")]
    NonFiniteCost {
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The value.
        value: f64,
    },
    /// A permutation handed in is not a bijection of 0..m.
    #[error("invalid permutation: {0}")]
    InvalidPermutation(String),
    /// An index handed in (a swap of [`SwapEnergy`](crate::SwapEnergy)) is not below the
    /// number of points.
    #[error("index {index} is out of range for {len} points")]
    IndexOutOfRange {
        /// The index.
        index: usize,
        /// The number of points m.
        len: usize,
    },
    /// A column price (an auction's) or potential (a warm-started LAP's) is NaN or infinite.
    #[error("column price {col} is {value:?}: prices and potentials must be finite")]
    NonFinitePrice {
        /// Column of the price.
        col: usize,
        /// The value.
        value: f64,
    },
    /// A parameter of [`lap::auction`](crate::lap::auction) is outside its domain: ε
    /// (`eps_start`, `eps_end`) must be finite and positive, `factor` finite and above 1,
    /// and the prices the schedule can reach (`price bound`) far below `f64::MAX`.
    #[error("auction {name} = {value:?} is invalid: {rule}")]
    BadAuctionParameter {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        rule: &'static str,
    },
}

/// Size in GB of a dense `rows × cols` matrix of `f64`.
fn gigabytes(rows: &usize, cols: &usize) -> f64 {
    *rows as f64 * *cols as f64 * 8.0 / 1e9
}

/// Reject sets too large for a dense method: |A|·|B| ≤ [`MAX_DENSE_POINTS`]².
pub(crate) fn check_dense(
    method: &'static str,
    rows: usize,
    cols: usize,
) -> Result<(), AssignError> {
    let max = MAX_DENSE_POINTS;
    if rows.checked_mul(cols).is_none_or(|p| p > max * max) {
        return Err(AssignError::TooLarge {
            method,
            rows,
            cols,
            max,
        });
    }
    Ok(())
}
