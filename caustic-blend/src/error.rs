//! Typed errors of the blending pipeline.

use std::path::PathBuf;

use thiserror::Error;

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
        /// What the values are (`"fluxes"`, `"colours"`, `"ids"`, `"weights"`, `"positions"`).
        name: &'static str,
    },
    /// A coordinate is NaN or infinite.
    #[error("{what} {index} has a non-finite position ({x:?}, {y:?})")]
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
    /// A flux, colour channel or weight is negative, NaN or infinite.
    #[error("{what} {index} has {name} {value}: it must be finite and non-negative")]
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
    #[error("{name} = {value} is invalid: {expected}")]
    BadParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// A blend time outside [0, 1].
    #[error("t = {0} is outside [0, 1]")]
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
