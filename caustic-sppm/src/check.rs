//! The ranges a scene's numbers must lie in, checked once where a scene is built so that the
//! renderer never meets an overflow or an underflow it would turn into a silently wrong image.

use crate::error::FieldError;
use crate::math::v3;

/// Largest accepted intensity, irradiance or radiance per channel: far above any physical
/// light in any unit, far below where fluxes and estimates would overflow f64.
pub const MAX_EMISSION: f64 = 1e30;

/// Largest accepted magnitude of a scene coordinate, length or vector component. A sphere of
/// radius 10²⁰⁰ squared its radius to infinity in every intersection test and vanished from
/// the image without a word; below 10³⁰ squares and cross products of cross products stay
/// far inside f64's range.
pub const MAX_COORDINATE: f64 = 1e30;

/// Smallest accepted positive length (a radius, a height) and smallest length of a vector
/// (a normal, an axis, a quad's half edge): the mirror image of [`MAX_COORDINATE`], so that
/// squares and cross products never underflow to zero.
pub const MIN_LENGTH: f64 = 1e-30;

/// An emitted RGB value (a light's intensity, irradiance or radiance, the scene's
/// background): each channel finite and in [0, [`MAX_EMISSION`]].
pub(crate) fn emission(name: &'static str, c: &[f64; 3]) -> Result<(), FieldError> {
    if !c.iter().all(|v| v.is_finite() && *v >= 0.0) {
        Err(FieldError::new(name, "must be >= 0 per channel"))
    } else if c.iter().any(|v| *v > MAX_EMISSION) {
        // Photon fluxes and radiance estimates multiply it by areas and divide it by squared
        // radii: near f64's range they overflow and the image goes black.
        Err(FieldError::new(
            name,
            format!("must be at most {MAX_EMISSION:e} per channel"),
        ))
    } else {
        Ok(())
    }
}

/// A point: finite, every coordinate of magnitude at most [`MAX_COORDINATE`].
pub(crate) fn position(name: &'static str, p: &[f64; 3]) -> Result<(), FieldError> {
    if !p.iter().all(|c| c.is_finite()) {
        Err(FieldError::new(name, "must be finite"))
    } else if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
        Err(FieldError::new(
            name,
            format!("must have coordinates of magnitude at most {MAX_COORDINATE:e}"),
        ))
    } else {
        Ok(())
    }
}

/// A direction or an extent: a [`position`] whose length is at least [`MIN_LENGTH`].
pub(crate) fn vector(name: &'static str, p: &[f64; 3]) -> Result<(), FieldError> {
    position(name, p)?;
    if p.iter().all(|c| *c == 0.0) {
        Err(FieldError::new(name, "must be a non-zero vector"))
    } else if v3(*p).length() < MIN_LENGTH {
        Err(FieldError::new(
            name,
            format!("must have a length of at least {MIN_LENGTH:e}"),
        ))
    } else {
        Ok(())
    }
}

/// A positive length in [[`MIN_LENGTH`], [`MAX_COORDINATE`]].
pub(crate) fn length(name: &'static str, v: f64) -> Result<(), FieldError> {
    // NaN and +inf are not too small: "must be > 0" misled for `radius = inf`
    if v.is_nan() || v == f64::INFINITY {
        Err(FieldError::new(name, "must be finite"))
    } else if v <= 0.0 {
        Err(FieldError::new(name, "must be > 0"))
    } else if v < MIN_LENGTH {
        Err(FieldError::new(
            name,
            format!("must be at least {MIN_LENGTH:e}"),
        ))
    } else if v > MAX_COORDINATE {
        Err(FieldError::new(
            name,
            format!("must be at most {MAX_COORDINATE:e}"),
        ))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each check accepts its range's ends and rejects just outside them, with the message
    /// that names the limit.
    #[test]
    fn limits_and_messages() {
        assert!(position("p", &[MAX_COORDINATE, -MAX_COORDINATE, 0.0]).is_ok());
        let e = position("p", &[0.0, 2e30, 0.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p must have coordinates of magnitude at most 1e30"
        );
        assert_eq!(
            position("p", &[f64::NAN, 0.0, 0.0])
                .unwrap_err()
                .to_string(),
            "p must be finite"
        );
        assert!(vector("n", &[MIN_LENGTH, 0.0, 0.0]).is_ok());
        assert_eq!(
            vector("n", &[0.0, -0.0, 0.0]).unwrap_err().to_string(),
            "n must be a non-zero vector"
        );
        assert_eq!(
            vector("n", &[1e-31, 0.0, 0.0]).unwrap_err().to_string(),
            "n must have a length of at least 1e-30"
        );
        assert!(length("r", MIN_LENGTH).is_ok() && length("r", MAX_COORDINATE).is_ok());
        assert_eq!(length("r", 0.0).unwrap_err().to_string(), "r must be > 0");
        assert_eq!(
            length("r", f64::NEG_INFINITY).unwrap_err().to_string(),
            "r must be > 0"
        );
        for v in [f64::INFINITY, f64::NAN] {
            assert_eq!(length("r", v).unwrap_err().to_string(), "r must be finite");
        }
        assert_eq!(
            length("r", 5e-31).unwrap_err().to_string(),
            "r must be at least 1e-30"
        );
        assert_eq!(
            length("r", 1e200).unwrap_err().to_string(),
            "r must be at most 1e30"
        );
        assert!(emission("i", &[MAX_EMISSION; 3]).is_ok());
        assert!(emission("i", &[0.0, 2e30, 0.0]).is_err());
    }
}
