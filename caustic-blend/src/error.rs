//! Typed errors of the blending pipeline.

use std::path::PathBuf;

use thiserror::Error;

/// The largest coordinate magnitude of a point the blend accepts: beyond it squared
/// distances (and the spread σ²) overflow f64. The same bound as
/// [`caustic_refine::MAX_COORDINATE`].
pub const MAX_COORDINATE: f64 = caustic_refine::MAX_COORDINATE;

/// The smallest extent (the longer side of the bounding box) a source or target point set
/// may have: below it squared distances underflow, and the spread σ² is zero.
pub const MIN_EXTENT: f64 = 1e-150;

/// A number for a message: plain when short, else in exponent form (`1e300`), so that no
/// message spells out hundreds of digits.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Which input an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum What {
    /// The photons the blend was built from.
    Source,
    /// The photons of one iteration.
    Photons,
    /// A target point set.
    Target,
    /// A blended frame handed to a metric or renderer.
    Frame,
}

impl std::fmt::Display for What {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            What::Source => "source photons",
            What::Photons => "iteration photons",
            What::Target => "target points",
            What::Frame => "frame",
        })
    }
}

/// Everything that can go wrong when building, iterating, measuring or rendering a blend.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BlendError {
    /// A point set has no points.
    #[error("the {0} are empty")]
    Empty(What),
    /// Two per-point arrays differ in length.
    #[error("the {what} have {points} positions but {values} {name}")]
    LengthMismatch {
        /// Which input.
        what: What,
        /// Number of positions.
        points: usize,
        /// Number of values given.
        values: usize,
        /// What the values are (`"fluxes"`, `"colours"`, `"ids"`, `"weights"`, `"positions"`,
        /// `"source indices"`).
        name: &'static str,
    },
    /// A coordinate is NaN or infinite.
    #[error("{what} {index} has a non-finite position ({}, {})", num(*x), num(*y))]
    NonFinite {
        /// Which input.
        what: What,
        /// Index of the point.
        index: usize,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// A coordinate of magnitude above [`MAX_COORDINATE`]: squared distances would overflow.
    #[error(
        "{what} {index} = ({}, {}) has a coordinate of magnitude above {} (squared distances would overflow)",
        num(*x), num(*y), num(MAX_COORDINATE)
    )]
    OutOfRange {
        /// Which input.
        what: What,
        /// Index of the point.
        index: usize,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// Every point of a set is at one position: there is no spread to align or fit.
    #[error("all {what} coincide at ({}, {}): there is no spread to align", num(*x), num(*y))]
    Coincident {
        /// Which input.
        what: What,
        /// x of the shared position.
        x: f64,
        /// y of the shared position.
        y: f64,
    },
    /// The points span less than [`MIN_EXTENT`]: squared distances underflow.
    #[error(
        "the {what} span only {:.3e} (below {}, squared distances underflow): rescale them",
        extent,
        num(MIN_EXTENT)
    )]
    TinyExtent {
        /// Which input.
        what: What,
        /// The longer side of the bounding box.
        extent: f64,
    },
    /// The source positions picked for the subset spline all lie on one line or one conic,
    /// so the spline's polynomial part is not determined.
    #[error(
        "the source points {shape}, so the subset spline (paper §5.2) is not determined: it needs points in general position"
    )]
    DegenerateSource {
        /// `"all lie on one line"` or `"all lie on one conic"`.
        shape: &'static str,
    },
    /// A flux, colour channel or weight is negative, NaN or infinite.
    #[error("{what} {index} has {name} {}: it must be finite and non-negative", num(*value))]
    BadFlux {
        /// Which input.
        what: What,
        /// Index of the point.
        index: usize,
        /// `"flux"`, `"colour"` or `"weight"`.
        name: &'static str,
        /// The value.
        value: f64,
    },
    /// All fluxes (or weights) of a set are zero.
    #[error("every {name} of the {what} is zero: there is no light to blend")]
    ZeroFlux {
        /// Which input.
        what: What,
        /// `"flux"` or `"weight"`.
        name: &'static str,
    },
    /// A parameter outside its range.
    #[error("{name} = {} is invalid: {expected}", num(*value))]
    BadParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// A blend time outside [0, 1].
    #[error("t = {} is outside [0, 1]", num(*.0))]
    BadTime(f64),
    /// Too few distinct source positions for the subset spline (it needs 6).
    #[error(
        "the source has {distinct} distinct positions: the subset spline needs at least {needed}"
    )]
    TooFewDistinct {
        /// Distinct positions found.
        distinct: usize,
        /// The minimum.
        needed: usize,
    },
    /// A target without key frames, or key frames of different kinds or sizes.
    #[error("invalid target: {0}")]
    BadTarget(String),
    /// A key frame index past the target's last.
    #[error("key frame {index} asked for, but the target has {count}")]
    KeyFrame {
        /// The index asked for.
        index: usize,
        /// Number of key frames.
        count: usize,
    },
    /// A method name no assignment or refinement answers to.
    #[error("unknown {kind} method {name:?} (expected {expected})")]
    UnknownMethod {
        /// `"assignment"` or `"refinement"`.
        kind: &'static str,
        /// The name given.
        name: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// Multi-caustic blending needs a source id per photon.
    #[error("the {0} carry no source ids, which several caustics need")]
    MissingIds(What),
    /// Two targets for one source id.
    #[error("source id {0} has two targets")]
    DuplicateId(u32),
    /// A target for a source id that no source photon has.
    #[error("source id {0} has a target but no source photons")]
    UnknownId(u32),
    /// Too few points for a structure metric.
    #[error("{metric} needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// The metric's name.
        metric: &'static str,
        /// The minimum.
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// An index past the end of what it indexes (a photon, a pixel row or column, a point).
    #[error("{name} {index} is out of range 0..{len}")]
    IndexOutOfRange {
        /// What the index is (`"photon index"`, `"source index"`, `"pixel x"`, …).
        name: &'static str,
        /// The index given.
        index: usize,
        /// How many there are.
        len: usize,
    },
    /// The subset assignment failed.
    #[error("subset assignment: {0}")]
    Assign(#[from] caustic_assign::AssignError),
    /// The spline fit or evaluation failed (e.g. subset centers on a conic).
    #[error("subset spline: {0}")]
    Spline(#[from] caustic_rbf::RbfError),
    /// The refinement failed.
    #[error("refinement: {0}")]
    Refine(#[from] caustic_refine::RefineError),
    /// Projecting or back-projecting 3D photons failed.
    #[error("projection: {0}")]
    Project(#[from] caustic_project::ProjectError),
    /// Sampling or aligning the target failed.
    #[error("target: {0}")]
    Target(#[from] caustic_target::TargetError),
    /// The Delaunay triangulation of a metric failed.
    #[error("Delaunay triangulation: {0}")]
    Delaunay(String),
    /// The kd-tree of a metric could not be built.
    #[error("kd-tree: {0}")]
    NeighbourIndex(String),
    /// Writing an image or animation failed.
    #[error("{}: cannot write: {message}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The encoder's or the operating system's message.
        message: String,
    },
}

impl BlendError {
    /// The input an error is about, when it is about one: [`What::Source`] for the photons
    /// the blend was built from (their positions, fluxes, distinct count, the subset
    /// spline on them, the source side of the alignment), [`What::Photons`] for one
    /// iteration's photons, [`What::Target`] for the target (its points, weights, image,
    /// key frames, the target side of the alignment), [`What::Frame`] for a frame. `None`
    /// for parameters, the solvers and I/O.
    ///
    /// ```
    /// use caustic_blend::{BlendError, What};
    /// assert_eq!(BlendError::Empty(What::Target).input(), Some(What::Target));
    /// assert_eq!(BlendError::BadTime(2.0).input(), None);
    /// ```
    pub fn input(&self) -> Option<What> {
        use caustic_target::{Side, TargetError};
        match self {
            BlendError::Empty(w) | BlendError::MissingIds(w) => Some(*w),
            BlendError::LengthMismatch { what, .. }
            | BlendError::NonFinite { what, .. }
            | BlendError::OutOfRange { what, .. }
            | BlendError::Coincident { what, .. }
            | BlendError::TinyExtent { what, .. }
            | BlendError::BadFlux { what, .. }
            | BlendError::ZeroFlux { what, .. } => Some(*what),
            BlendError::TooFewDistinct { .. }
            | BlendError::DegenerateSource { .. }
            | BlendError::Spline(_)
            | BlendError::UnknownId(_) => Some(What::Source),
            BlendError::BadTarget(_) | BlendError::KeyFrame { .. } | BlendError::DuplicateId(_) => {
                Some(What::Target)
            }
            BlendError::Target(e) => match e {
                TargetError::EmptyPoints(Side::Source)
                | TargetError::NonFinitePoint {
                    side: Side::Source, ..
                }
                | TargetError::DegenerateSpread(Side::Source)
                | TargetError::SpreadOverflow(Side::Source) => Some(What::Source),
                TargetError::BadAffine(_) => None,
                _ => Some(What::Target),
            },
            _ => None,
        }
    }
}
