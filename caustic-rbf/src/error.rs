//! Typed errors of the spline: bad input and degenerate centers, each naming its cause.

use thiserror::Error;

/// Which input an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// The centers ā_i of the spline.
    Center,
    /// The values y(ā_i) prescribed at the centers.
    Value,
    /// A point at which the spline is evaluated.
    Point,
}

impl std::fmt::Display for Input {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Input::Center => "center",
            Input::Value => "value",
            Input::Point => "evaluation point",
        })
    }
}

/// Everything that can go wrong when fitting or evaluating a thin-plate spline.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RbfError {
    /// Centers and values differ in number.
    #[error("{centers} centers but {values} values: one value per center is needed")]
    LengthMismatch {
        /// Number of centers.
        centers: usize,
        /// Number of values.
        values: usize,
    },
    /// The output buffer of an evaluation differs in length from the points.
    #[error("{points} evaluation points but an output buffer of {out}")]
    OutputLength {
        /// Number of points.
        points: usize,
        /// Length of the output buffer.
        out: usize,
    },
    /// Fewer than 6 centers: the quadratic part alone has 6 coefficients.
    #[error("{0} centers: a thin-plate spline with a quadratic part needs at least 6")]
    TooFewCenters(usize),
    /// A coordinate is NaN or infinite.
    #[error("{input} {index} is not finite: ({x:?}, {y:?})")]
    NonFinite {
        /// Which input.
        input: Input,
        /// Its index.
        index: usize,
        /// First coordinate.
        x: f64,
        /// Second coordinate.
        y: f64,
    },
    /// The smoothing λ must be finite and non-negative.
    #[error("smoothing {0} must be finite and non-negative")]
    BadSmoothing(f64),
    /// The rank tolerance must lie in [0, 1).
    #[error("rank tolerance {0} must lie in [0, 1)")]
    BadTolerance(f64),
    /// Two centers coincide (an interpolating spline cannot take two values at one point).
    #[error("centers {first} and {second} coincide at ({:?}, {:?})", point[0], point[1])]
    DuplicateCenters {
        /// The smaller index.
        first: usize,
        /// The larger index.
        second: usize,
        /// The shared position.
        point: [f64; 2],
    },
    /// All centers lie on one line `a + b·x + c·y = 0` (coefficients `[a, b, c]`, largest
    /// magnitude 1), so even the linear part of the polynomial is not determined.
    #[error("all centers lie on one line {:.6e} + {:.6e}·x + {:.6e}·y = 0", line[0], line[1], line[2])]
    Collinear {
        /// `[a, b, c]` of the line in the input coordinates.
        line: [f64; 3],
    },
    /// All centers lie on one conic `a + b·x + c·y + d·x² + e·x·y + f·y² = 0` (coefficients
    /// `[a, b, c, d, e, f]`, largest magnitude 1; possibly a degenerate conic, a pair of lines):
    /// the 6 monomials are linearly dependent on the centers, so the quadratic part is not
    /// unisolvent.
    #[error(
        "all centers lie on one conic {:.6e} + {:.6e}·x + {:.6e}·y + {:.6e}·x² + {:.6e}·xy + {:.6e}·y² = 0: the quadratic part is not determined",
        conic[0], conic[1], conic[2], conic[3], conic[4], conic[5]
    )]
    OnConic {
        /// `[a, b, c, d, e, f]` of the conic in the input coordinates.
        conic: [f64; 6],
    },
    /// The centers span a range whose squared distances overflow f64.
    #[error("the centers span {0:.3e}, too large for squared distances in f64")]
    Extent(f64),
    /// The centers span less than [`MIN_CENTER_SPREAD`](crate::MIN_CENTER_SPREAD) (but more
    /// than 0): the weights in input units, ŵ/s², would overflow, and any point at an
    /// ordinary distance from such centers is astronomically far in the spline's frame.
    #[error(
        "the centers span only {0:.3e}, below the supported 1e-100 (the spline's weights in input units would overflow)"
    )]
    TinyExtent(f64),
    /// More centers than [`MAX_CENTERS`](crate::MAX_CENTERS): the fit is a dense
    /// (n+6)×(n+6) solve.
    #[error(
        "{n} centers need a dense {dim} × {dim} system ({gb:.3} GB); at most {max} centers are supported",
        dim = .n + 6, gb = gigabytes(*.n + 6)
    )]
    TooManyCenters {
        /// Number of centers.
        n: usize,
        /// [`MAX_CENTERS`](crate::MAX_CENTERS).
        max: usize,
    },
    /// An evaluation point lies more than
    /// [`MAX_EVAL_DISTANCE`](crate::MAX_EVAL_DISTANCE) times the centers' half extent from
    /// their bounding box's center: its squared distances to the centers would overflow.
    #[error(
        "evaluation point {index} ({x:?}, {y:?}) is more than 1e100 times the centers' extent away from them: the spline overflows there"
    )]
    TooFar {
        /// Index of the point.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// The spline's value at an accepted point is not finite (possible only for values of
    /// magnitude above 10⁸⁰ far from the centers).
    #[error(
        "the spline overflows at evaluation point {index} ({x:?}, {y:?}): its value is not finite"
    )]
    Overflow {
        /// Index of the point.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// The linear system is numerically singular (nearly coincident centers, or centers
    /// within rounding of a conic): reciprocal condition estimate below machine epsilon.
    #[error(
        "the spline system is numerically singular (reciprocal condition estimate {rcond:.3e}); are some centers nearly coincident?"
    )]
    Singular {
        /// Reciprocal 1-norm condition estimate of the (n+6)×(n+6) system.
        rcond: f64,
    },
}

/// Size in GB of one dense `dim × dim` matrix of `f64`.
fn gigabytes(dim: usize) -> f64 {
    dim as f64 * dim as f64 * 8.0 / 1e9
}
