//! Typed errors of the projection layer.

use thiserror::Error;

/// Which input an error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// A photon position x (3D).
    Position,
    /// A photon's last ray origin (3D).
    Origin,
    /// A point of the supporting plane in plane coordinates (2D), the input of P⁻¹.
    PlanePoint,
    /// A vector handed to a constructor (a normal, a center, an axis).
    Geometry,
}

impl std::fmt::Display for Input {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Input::Position => "photon position",
            Input::Origin => "photon ray origin",
            Input::PlanePoint => "plane point",
            Input::Geometry => "geometry vector",
        })
    }
}

/// Everything that can go wrong when estimating the supporting plane or projecting photons.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProjectError {
    /// No photons were given (an empty batch), or none have been accumulated yet.
    #[error("no photons: {0}")]
    NoPhotons(&'static str),
    /// The photons do not span a plane: fewer than 3, all coincident, or all collinear.
    #[error(
        "the {count} photons do not span a plane (covariance eigenvalues {eigenvalues:?}): \
         the supporting plane needs at least 3 non-collinear photons"
    )]
    DegeneratePlane {
        /// Number of photons the PCA saw.
        count: u64,
        /// Covariance eigenvalues, descending.
        eigenvalues: [f64; 3],
    },
    /// A coordinate is NaN or infinite.
    #[error("{input} {index} has a non-finite coordinate {axis} = {value}")]
    NonFinite {
        /// Which input.
        input: Input,
        /// Index of the offending point in its slice.
        index: usize,
        /// Which coordinate (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// The offending value.
        value: f64,
    },
    /// Positions and ray origins must come in pairs.
    #[error("{positions} photon positions but {origins} ray origins: each photon needs both")]
    LengthMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of origins.
        origins: usize,
    },
    /// The center of projection ō lies on the supporting plane: every ray from ō runs inside
    /// the plane, so the projection is undefined.
    #[error(
        "the center of projection lies on the supporting plane (distance {distance:e}, \
         scene scale {scale:e}): the projection is undefined"
    )]
    OriginOnPlane {
        /// |n · (ō − c)|.
        distance: f64,
        /// The length scale the distance was compared with.
        scale: f64,
    },
    /// A parameter or a constructor argument is out of its domain.
    #[error("invalid {name} = {value:?}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The offending value (a length for vectors).
        value: f64,
        /// What the domain is.
        reason: &'static str,
    },
}
