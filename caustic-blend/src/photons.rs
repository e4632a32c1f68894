//! Caustic photons in the supporting plane: positions, flux, optional colour and source ids.

use caustic_target::REC709;

use crate::{BlendError, Point, What};

/// The luminance (Rec. 709 weights, [`caustic_target::REC709`]) of a linear RGB flux.
#[inline]
pub fn luminance(rgb: [f64; 3]) -> f64 {
    REC709[0] * rgb[0] + REC709[1] * rgb[1] + REC709[2] * rgb[2]
}

/// A set of caustic photons projected into the supporting plane (paper §4, §6).
///
/// * `positions`: the projected 2D positions a_i = P(x_i);
/// * `flux`: one scalar flux per photon. This is what the blend interpolates
///   (`φ(t) = (1 − t) φ_A + t φ_B`, paper Eq. 4). For coloured photons it is their luminance;
/// * `rgb`: optional linear RGB flux per photon. When present, `flux[i]` is its luminance and a
///   blended photon keeps its *chromaticity* (`rgb / flux`) while its luminance blends toward
///   the target's (see [`crate::Frame::rgb`]);
/// * `ids`: optional source ids (light and last specular object, paper §7), which separate
///   caustics for [`crate::MultiBlend`].
///
/// ```
/// use caustic_blend::Photons;
/// let p = Photons::new(vec![[0.0, 0.0], [1.0, 0.5]]);
/// assert_eq!(p.flux(), &[0.5, 0.5]); // total flux 1 by default
/// let c = Photons::with_rgb(vec![[0.0, 0.0]], vec![[1.0, 0.5, 0.25]]).unwrap();
/// assert!((c.flux()[0] - caustic_blend::luminance([1.0, 0.5, 0.25])).abs() < 1e-15);
/// assert!(Photons::with_flux(vec![[0.0, 0.0]], vec![-1.0]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Photons {
    positions: Vec<Point>,
    flux: Vec<f64>,
    rgb: Option<Vec<[f64; 3]>>,
    ids: Option<Vec<u32>>,
}

impl Photons {
    /// Photons of equal flux 1/m each (total flux 1), grey, without ids. Positions are
    /// validated when the photons are used.
    pub fn new(positions: Vec<Point>) -> Self {
        let m = positions.len().max(1) as f64;
        let flux = vec![1.0 / m; positions.len()];
        Photons {
            positions,
            flux,
            rgb: None,
            ids: None,
        }
    }

    /// Grey photons with the given scalar fluxes (finite, non-negative).
    pub fn with_flux(positions: Vec<Point>, flux: Vec<f64>) -> Result<Self, BlendError> {
        check_len(What::Photons, positions.len(), flux.len(), "fluxes")?;
        check_values(What::Photons, flux.iter().copied(), "flux")?;
        Ok(Photons {
            positions,
            flux,
            rgb: None,
            ids: None,
        })
    }

    /// Coloured photons: linear RGB flux per photon (finite, non-negative channels); the
    /// scalar flux is its luminance.
    pub fn with_rgb(positions: Vec<Point>, rgb: Vec<[f64; 3]>) -> Result<Self, BlendError> {
        check_len(What::Photons, positions.len(), rgb.len(), "colours")?;
        check_values(What::Photons, rgb.iter().flatten().copied(), "colour")
            .map_err(|e| reindex(e, 3))?;
        let flux = rgb.iter().map(|&c| luminance(c)).collect();
        Ok(Photons {
            positions,
            flux,
            rgb: Some(rgb),
            ids: None,
        })
    }

    /// Attach one source id per photon.
    pub fn ids(mut self, ids: Vec<u32>) -> Result<Self, BlendError> {
        check_len(What::Photons, self.positions.len(), ids.len(), "ids")?;
        self.ids = Some(ids);
        Ok(self)
    }

    /// Number of photons.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no photons.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The 2D positions.
    pub fn positions(&self) -> &[Point] {
        &self.positions
    }

    /// The scalar fluxes (luminance for coloured photons).
    pub fn flux(&self) -> &[f64] {
        &self.flux
    }

    /// The RGB fluxes, if the photons are coloured.
    pub fn rgb(&self) -> Option<&[[f64; 3]]> {
        self.rgb.as_deref()
    }

    /// The source ids, if any.
    pub fn source_ids(&self) -> Option<&[u32]> {
        self.ids.as_deref()
    }

    /// Σ flux.
    pub fn total_flux(&self) -> f64 {
        self.flux.iter().sum()
    }

    /// The photons at `indices`, in that order (ids dropped); an index past the last photon
    /// is an [`BlendError::IndexOutOfRange`].
    pub fn select(&self, indices: &[usize]) -> Result<Photons, BlendError> {
        if let Some(&index) = indices.iter().find(|&&i| i >= self.len()) {
            return Err(BlendError::IndexOutOfRange {
                name: "photon index",
                index,
                len: self.len(),
            });
        }
        Ok(Photons {
            positions: indices.iter().map(|&i| self.positions[i]).collect(),
            flux: indices.iter().map(|&i| self.flux[i]).collect(),
            rgb: self
                .rgb
                .as_ref()
                .map(|c| indices.iter().map(|&i| c[i]).collect()),
            ids: None,
        })
    }

    /// Check positions (non-empty, finite) and fluxes (finite, non-negative, positive sum).
    pub(crate) fn validate(&self, what: What) -> Result<(), BlendError> {
        validate_points(&self.positions, what)?;
        check_len(what, self.positions.len(), self.flux.len(), "fluxes")?;
        check_values(what, self.flux.iter().copied(), "flux")?;
        if let Some(c) = &self.rgb {
            check_len(what, self.positions.len(), c.len(), "colours")?;
        }
        if let Some(ids) = &self.ids {
            check_len(what, self.positions.len(), ids.len(), "ids")?;
        }
        let total = self.total_flux();
        if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(BlendError::ZeroFlux { what, name: "flux" });
        }
        if !total.is_finite() {
            return Err(BlendError::BadParameter {
                name: "total flux",
                value: total,
                expected: "a finite sum of fluxes",
            });
        }
        Ok(())
    }
}

/// Non-empty, finite, and within [`crate::MAX_COORDINATE`].
pub(crate) fn validate_points(points: &[Point], what: What) -> Result<(), BlendError> {
    if points.is_empty() {
        return Err(BlendError::Empty(what));
    }
    if let Some((index, p)) = points
        .iter()
        .enumerate()
        .find(|(_, p)| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(BlendError::NonFinite {
            what,
            index,
            x: p[0],
            y: p[1],
        });
    }
    if let Some((index, p)) = points
        .iter()
        .enumerate()
        .find(|(_, p)| p[0].abs() > crate::MAX_COORDINATE || p[1].abs() > crate::MAX_COORDINATE)
    {
        return Err(BlendError::OutOfRange {
            what,
            index,
            x: p[0],
            y: p[1],
        });
    }
    Ok(())
}

/// A point set with room to align: not all at one position, and spanning at least
/// [`crate::MIN_EXTENT`] (checked after [`validate_points`]).
pub(crate) fn check_extent(points: &[Point], what: What) -> Result<(), BlendError> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    if extent == 0.0 {
        let p = points.first().copied().unwrap_or([0.0; 2]);
        return Err(BlendError::Coincident {
            what,
            x: p[0],
            y: p[1],
        });
    }
    if extent < crate::MIN_EXTENT {
        return Err(BlendError::TinyExtent { what, extent });
    }
    Ok(())
}

pub(crate) fn check_len(
    what: What,
    points: usize,
    values: usize,
    name: &'static str,
) -> Result<(), BlendError> {
    if points != values {
        return Err(BlendError::LengthMismatch {
            what,
            points,
            values,
            name,
        });
    }
    Ok(())
}

pub(crate) fn check_values(
    what: What,
    values: impl Iterator<Item = f64>,
    name: &'static str,
) -> Result<(), BlendError> {
    for (index, value) in values.enumerate() {
        if !(value.is_finite() && value >= 0.0) {
            return Err(BlendError::BadFlux {
                what,
                index,
                name,
                value,
            });
        }
    }
    Ok(())
}

/// A flattened channel index back to the photon index.
fn reindex(e: BlendError, per: usize) -> BlendError {
    match e {
        BlendError::BadFlux {
            what,
            index,
            name,
            value,
        } => BlendError::BadFlux {
            what,
            index: index / per,
            name,
            value,
        },
        e => e,
    }
}
