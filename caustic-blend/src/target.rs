//! Targets: an image distribution, a point set, or key frames of either (animated targets).

use caustic_target::{Distribution2D, LumaImage, Sampler, Side, Spread};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::photons::{check_len, check_values, validate_points};
use crate::{BlendError, Point, What};

/// One key frame of a target.
#[derive(Debug, Clone, PartialEq)]
pub enum KeyFrame {
    /// A target irradiance image, sampled by the inverse CDF method (paper §7).
    Image(Distribution2D),
    /// A point set; `weights` (optional, non-negative) make the per-sample flux proportional
    /// to them.
    Points {
        /// The points.
        points: Vec<Point>,
        /// Optional weight per point.
        weights: Option<Vec<f64>>,
    },
}

/// A blend target: one key frame, or several (an animated target, paper §7 and Fig. 6).
///
/// Every key frame must be of one kind: images of one size (the same ξ then map to
/// corresponding places, [`caustic_target::Sampler::sample_frames`]) or point sets of one
/// size with corresponding points (point k of every key frame is the same feature, as the
/// paper's elephant vertices). The alignment into the source frame is computed once from key
/// frame 0 and used for all key frames, so the animation's own motion is kept.
///
/// **Sampling** an iteration of m photons gives m target samples B and their fluxes:
/// * images: m inverse-CDF samples from the iteration's seeded ξ (the same ξ for every key
///   frame and every t of that iteration), each with flux Φ/m (Φ = the iteration's total
///   photon flux);
/// * point sets: m indices drawn without replacement when m ≤ |B| (each point at most once),
///   otherwise every point ⌊m/|B|⌋ times plus a random subset once more; flux Φ·w_j / Σ w over
///   the drawn samples (Φ/m each without weights). The same indices for every key frame.
///
/// Either way Σ φ_B = Φ, so the blended total flux `(1 − t)Φ + tΦ = Φ` is preserved at every t.
///
/// ```
/// use caustic_blend::Target;
/// use caustic_target::{Canvas, Shape};
/// let heart = Target::luma(&Canvas::new(64, 64).shape(Shape::Heart).unwrap());
/// assert_eq!(heart.key_frames(), 1);
/// let pts = Target::points(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
/// assert!(Target::animated(vec![]).is_err());
/// # let _ = pts;
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    frames: Vec<KeyFrame>,
}

impl Target {
    /// A target image's distribution.
    pub fn image(dist: Distribution2D) -> Self {
        Target {
            frames: vec![KeyFrame::Image(dist)],
        }
    }

    /// A luminance image (its [`Distribution2D`] in the unit frame).
    pub fn luma(image: &LumaImage) -> Self {
        Self::image(Distribution2D::new(image))
    }

    /// A point set (non-empty, finite).
    pub fn points(points: Vec<Point>) -> Result<Self, BlendError> {
        Self::key_frames_of(vec![KeyFrame::Points {
            points,
            weights: None,
        }])
    }

    /// A weighted point set (weights finite, non-negative, positive sum).
    pub fn weighted_points(points: Vec<Point>, weights: Vec<f64>) -> Result<Self, BlendError> {
        Self::key_frames_of(vec![KeyFrame::Points {
            points,
            weights: Some(weights),
        }])
    }

    /// Key-frame images (all of one size).
    pub fn animated(frames: Vec<Distribution2D>) -> Result<Self, BlendError> {
        Self::key_frames_of(frames.into_iter().map(KeyFrame::Image).collect())
    }

    /// Key-frame point sets with correspondence (all of one size).
    pub fn animated_points(frames: Vec<Vec<Point>>) -> Result<Self, BlendError> {
        Self::key_frames_of(
            frames
                .into_iter()
                .map(|points| KeyFrame::Points {
                    points,
                    weights: None,
                })
                .collect(),
        )
    }

    /// Any validated list of key frames.
    pub fn key_frames_of(frames: Vec<KeyFrame>) -> Result<Self, BlendError> {
        let first = frames
            .first()
            .ok_or_else(|| BlendError::BadTarget("no key frames".into()))?;
        for (k, f) in frames.iter().enumerate() {
            match (first, f) {
                (KeyFrame::Image(a), KeyFrame::Image(b)) => {
                    if (a.width(), a.height()) != (b.width(), b.height()) {
                        return Err(BlendError::BadTarget(format!(
                            "key frame {k} is {}×{} but key frame 0 is {}×{}",
                            b.width(),
                            b.height(),
                            a.width(),
                            a.height()
                        )));
                    }
                }
                (KeyFrame::Points { points: a, .. }, KeyFrame::Points { points, weights }) => {
                    validate_points(points, What::Target)?;
                    if points.len() != a.len() {
                        return Err(BlendError::BadTarget(format!(
                            "key frame {k} has {} points but key frame 0 has {}",
                            points.len(),
                            a.len()
                        )));
                    }
                    if let Some(w) = weights {
                        check_len(What::Target, points.len(), w.len(), "weights")?;
                        check_values(What::Target, w.iter().copied(), "weight")?;
                        if w.iter().sum::<f64>() <= 0.0 {
                            return Err(BlendError::ZeroFlux {
                                what: What::Target,
                                name: "weight",
                            });
                        }
                    }
                }
                _ => {
                    return Err(BlendError::BadTarget(format!(
                        "key frame {k} is not of the same kind as key frame 0 (images and point sets cannot mix)"
                    )));
                }
            }
        }
        Ok(Target { frames })
    }

    /// Number of key frames.
    pub fn key_frames(&self) -> usize {
        self.frames.len()
    }

    /// Key frame `k`.
    pub fn key_frame(&self, k: usize) -> Result<&KeyFrame, BlendError> {
        self.frames.get(k).ok_or(BlendError::KeyFrame {
            index: k,
            count: self.frames.len(),
        })
    }

    /// Mean and σ of key frame `k` in its own coordinates: exact for images (the
    /// piecewise-constant density, pixel variance s²/12 included), of the points for point
    /// sets.
    pub fn spread(&self, k: usize) -> Result<Spread, BlendError> {
        match self.key_frame(k)? {
            KeyFrame::Image(d) => Ok(image_spread(d)),
            KeyFrame::Points { points, .. } => Ok(Spread::of(points, Side::Target)?),
        }
    }

    /// Points whose convex hull contains key frame `k`'s support: for images the outer
    /// corners of the first and last lit pixel of every row, for point sets the points.
    pub fn support_hull_points(&self, k: usize) -> Result<Vec<Point>, BlendError> {
        match self.key_frame(k)? {
            KeyFrame::Image(d) => Ok(image_support(d)),
            KeyFrame::Points { points, .. } => Ok(points.clone()),
        }
    }
}

/// Exact mean and principal σ of an image distribution (frame coordinates).
fn image_spread(d: &Distribution2D) -> Spread {
    let (w, h) = (d.width(), d.height());
    let (mut mx, mut my, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for j in 0..h {
        for i in 0..w {
            let p = d.pixel_probability(i, j);
            if p > 0.0 {
                let c = d.to_frame([i as f64 + 0.5, j as f64 + 0.5]);
                mx += p * c[0];
                my += p * c[1];
                sxx += p * c[0] * c[0];
                sxy += p * c[0] * c[1];
                syy += p * c[1] * c[1];
            }
        }
    }
    let s = d.pixel_size();
    let var_pixel = s * s / 12.0;
    let (a, b, c) = (
        sxx - mx * mx + var_pixel,
        sxy - mx * my,
        syy - my * my + var_pixel,
    );
    let lambda = (a + c) / 2.0 + (((a - c) / 2.0).powi(2) + b * b).sqrt();
    Spread {
        mean: [mx, my],
        sigma: lambda.max(0.0).sqrt(),
    }
}

/// Corners of the first and last lit pixel of each row.
fn image_support(d: &Distribution2D) -> Vec<Point> {
    let (w, h) = (d.width(), d.height());
    let mut out = Vec::new();
    for j in 0..h {
        let lit = |i: &usize| d.pixel_probability(*i, j) > 0.0;
        if let (Some(first), Some(last)) = ((0..w).find(lit), (0..w).rev().find(lit)) {
            for (x, y) in [(first, j), (first, j + 1), (last + 1, j), (last + 1, j + 1)] {
                out.push(d.to_frame([x as f64, y as f64]));
            }
        }
    }
    out
}

/// The target samples of one iteration in the target's own coordinates, with their share of
/// the total flux (Σ shares = 1).
pub(crate) struct Samples {
    pub points: Vec<Point>,
    pub share: Vec<f64>,
}

impl KeyFrame {
    /// `m` samples from a seeded ξ (images) or index draw (point sets).
    pub(crate) fn sample(
        &self,
        m: usize,
        seed: u64,
        stratified: bool,
    ) -> Result<Samples, BlendError> {
        match self {
            KeyFrame::Image(d) => {
                let points = Sampler::new(m)
                    .seed(seed)
                    .stratified(stratified)
                    .sample(d)?;
                Ok(Samples {
                    points,
                    share: vec![1.0 / m as f64; m],
                })
            }
            KeyFrame::Points { points, weights } => {
                let idx = draw_indices(points.len(), m, seed);
                let pts = idx.iter().map(|&k| points[k]).collect();
                let share = match weights {
                    None => vec![1.0 / m as f64; m],
                    Some(w) => {
                        let total: f64 = idx.iter().map(|&k| w[k]).sum();
                        if total.is_infinite() {
                            // finite weights can sum to ∞, and w / ∞ = 0 would lose all the
                            // target flux: shares of the weights over their maximum then (only
                            // then, so ordinary weights keep their bits)
                            let max = idx.iter().map(|&k| w[k]).fold(0.0, f64::max);
                            let total: f64 = idx.iter().map(|&k| w[k] / max).sum();
                            idx.iter().map(|&k| w[k] / max / total).collect()
                        } else if total > 0.0 {
                            idx.iter().map(|&k| w[k] / total).collect()
                        } else {
                            // the drawn points all have weight 0: spread the flux evenly
                            vec![1.0 / m as f64; m]
                        }
                    }
                };
                Ok(Samples { points: pts, share })
            }
        }
    }
}

/// `m` indices into `0..n`: a seeded partial shuffle for m ≤ n, otherwise every index
/// ⌊m/n⌋ times plus `m mod n` distinct ones; returned in a seeded random order.
pub(crate) fn draw_indices(n: usize, m: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pool: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(m);
    for _ in 0..m / n {
        out.extend_from_slice(&pool);
    }
    let rest = m % n;
    for k in 0..rest {
        let j = rng.random_range(k..n);
        pool.swap(k, j);
    }
    out.extend_from_slice(&pool[..rest]);
    for k in (1..out.len()).rev() {
        let j = rng.random_range(0..=k);
        out.swap(k, j);
    }
    out
}
