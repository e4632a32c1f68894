//! Paper Fig. 10's case, shared by `fig10` and its test: a symmetric cardioid caustic blended
//! into a heart, and two objective measures of a "flip" (the symmetric problem solved the
//! wrong way round).
//!
//! The heart is rotated (−90°) so that its notch faces the cardioid's cusp: the unflipped
//! blend sends the cusp to the notch. Both measures read the spline y fitted from the subsets
//! (the refinement only moves photons locally around y):
//!
//! * **cusp → tip**: y(cusp) lies closer to the heart's tip than to its notch;
//! * **mirror**: most photons off the symmetry axis (|y| > 0.1 of the ring's radius) land on
//!   the other side of the heart's axis (the reflection both shapes are symmetric under).
//!
//! ```no_run
//! use caustic_blend::{Blend, sources};
//! let case = caustic_examples::heart::HeartCase::new(128).unwrap();
//! let photons = sources::cardioid(2000, 1);
//! let blend = Blend::new(&photons, case.target.clone(), case.params().beta(2e-4)).unwrap();
//! let (cusp_to_tip, mirrored_share) = case.flips(&blend, &photons).unwrap();
//! assert!(!cusp_to_tip && mirrored_share < 0.5);
//! ```

use caustic_blend::{Blend, BlendError, BlendParams, Photons, Target, sources};
use caustic_target::{Canvas, Distribution2D, Shape};

/// The heart target with its notch and tip in the target's frame.
#[derive(Debug, Clone)]
pub struct HeartCase {
    /// The heart, drawn on a square canvas.
    pub target: Target,
    /// The notch (top of the heart's center column) in the target's frame.
    pub notch: [f64; 2],
    /// The tip (bottom of that column).
    pub tip: [f64; 2],
}

impl HeartCase {
    /// The heart drawn on a `size` × `size` canvas.
    pub fn new(size: usize) -> Result<HeartCase, BlendError> {
        let img = Canvas::new(size, size).shape(Shape::Heart)?;
        let dist = Distribution2D::new(&img);
        // notch: the highest lit pixel of the center column; tip: the lowest
        let col = img.width() / 2;
        let lit: Vec<usize> = (0..img.height())
            .filter(|&y| img.get(col, y).unwrap_or(0.0) > 0.5)
            .collect();
        let (top, bottom) = (lit[0], lit[lit.len() - 1]);
        Ok(HeartCase {
            notch: dist.to_frame([col as f64, top as f64]),
            tip: dist.to_frame([col as f64, bottom as f64 + 1.0]),
            target: Target::image(dist),
        })
    }

    /// The default parameters with the heart rotated so that its notch faces the cusp.
    pub fn params(&self) -> BlendParams {
        BlendParams::new().angle(-std::f64::consts::FRAC_PI_2)
    }

    /// Flip measures of one blend of cardioid `photons`: (the cusp maps nearer the tip, the
    /// share of off-axis photons mirrored).
    pub fn flips(&self, blend: &Blend, photons: &Photons) -> Result<(bool, f64), BlendError> {
        let map = blend.target_to_source();
        let (n, t) = (map.apply(self.notch), map.apply(self.tip));
        let c = blend
            .spline_at(sources::CARDIOID_CUSP)?
            .unwrap_or([f64::NAN; 2]);
        let d = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
        let cusp_to_tip = d(c, t) < d(c, n);
        // the heart's axis through notch and tip; side = sign of the cross product
        let side = |p: [f64; 2]| (t[0] - n[0]) * (p[1] - n[1]) - (t[1] - n[1]) * (p[0] - n[0]);
        let it = blend.iteration(photons, 0)?;
        let mid = it.mid_points().unwrap_or(&[]);
        let (mut off, mut mirrored) = (0usize, 0usize);
        for (a, y) in photons.positions().iter().zip(mid) {
            if a[1].abs() > 0.1 {
                off += 1;
                // the cardioid's axis is y = 0; the rotated heart's axis runs tip → notch (+x)
                if (a[1] > 0.0) != (side(*y) < 0.0) {
                    mirrored += 1;
                }
            }
        }
        Ok((cusp_to_tip, mirrored as f64 / off.max(1) as f64))
    }
}
