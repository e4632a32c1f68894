//! Alignment of the target samples with the projected source (paper §4, last paragraph, and
//! DESIGN.md §2): mean shift, user rotation, 3σ scale match, optional user affine, and a joint
//! translation and uniform scaling into [−1, 1]².

use crate::{Side, TargetError};

/// A planar affine map `p ↦ M p + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine2 {
    /// The linear part, row-major: `M[r][c]`.
    pub matrix: [[f64; 2]; 2],
    /// The translation.
    pub translation: [f64; 2],
}

impl Default for Affine2 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Affine2 {
    /// The identity.
    pub const IDENTITY: Affine2 = Affine2 {
        matrix: [[1.0, 0.0], [0.0, 1.0]],
        translation: [0.0, 0.0],
    };

    /// `p ↦ matrix · p + translation`.
    pub fn new(matrix: [[f64; 2]; 2], translation: [f64; 2]) -> Self {
        Self {
            matrix,
            translation,
        }
    }

    /// `p ↦ p + t`.
    pub fn translate(t: [f64; 2]) -> Self {
        Self::new(Self::IDENTITY.matrix, t)
    }

    /// `p ↦ s · p`.
    pub fn scale(s: f64) -> Self {
        Self::new([[s, 0.0], [0.0, s]], [0.0, 0.0])
    }

    /// Counter-clockwise rotation by `radians` about the origin.
    pub fn rotate(radians: f64) -> Self {
        let (s, c) = radians.sin_cos();
        Self::new([[c, -s], [s, c]], [0.0, 0.0])
    }

    /// The image of one point.
    #[inline]
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let m = &self.matrix;
        [
            m[0][0] * p[0] + m[0][1] * p[1] + self.translation[0],
            m[1][0] * p[0] + m[1][1] * p[1] + self.translation[1],
        ]
    }

    /// The images of a point set.
    pub fn apply_all(&self, points: &[[f64; 2]]) -> Vec<[f64; 2]> {
        points.iter().map(|&p| self.apply(p)).collect()
    }

    /// `next ∘ self`: first `self`, then `next`.
    pub fn then(&self, next: &Affine2) -> Affine2 {
        let (a, b) = (&next.matrix, &self.matrix);
        let matrix = [
            [
                a[0][0] * b[0][0] + a[0][1] * b[1][0],
                a[0][0] * b[0][1] + a[0][1] * b[1][1],
            ],
            [
                a[1][0] * b[0][0] + a[1][1] * b[1][0],
                a[1][0] * b[0][1] + a[1][1] * b[1][1],
            ],
        ];
        Affine2::new(matrix, next.apply(self.translation))
    }

    /// det M.
    pub fn determinant(&self) -> f64 {
        let m = &self.matrix;
        m[0][0] * m[1][1] - m[0][1] * m[1][0]
    }

    /// The inverse map, or `None` when M is singular or an entry is not finite.
    pub fn inverse(&self) -> Option<Affine2> {
        let det = self.determinant();
        if det == 0.0 || !det.is_finite() || !self.is_finite() {
            return None;
        }
        let m = &self.matrix;
        let inv = [
            [m[1][1] / det, -m[0][1] / det],
            [-m[1][0] / det, m[0][0] / det],
        ];
        let t = self.translation;
        let it = [
            -(inv[0][0] * t[0] + inv[0][1] * t[1]),
            -(inv[1][0] * t[0] + inv[1][1] * t[1]),
        ];
        Some(Affine2::new(inv, it))
    }

    fn is_finite(&self) -> bool {
        self.matrix.iter().flatten().all(|v| v.is_finite())
            && self.translation.iter().all(|v| v.is_finite())
    }
}

/// Mean and spread of a point set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The centroid.
    pub mean: [f64; 2],
    /// σ = √λ_max of the population covariance (1/m normalization): the standard deviation
    /// along the principal axis. Rotation-invariant, so rotating before scaling is harmless.
    pub sigma: f64,
}

impl Spread {
    /// Mean and σ of a non-empty, finite point set (two-pass, f64).
    pub fn of(points: &[[f64; 2]], side: Side) -> Result<Spread, TargetError> {
        check_points(points, side)?;
        let m = points.len() as f64;
        let mut mean = [0.0; 2];
        for p in points {
            mean[0] += p[0];
            mean[1] += p[1];
        }
        mean = [mean[0] / m, mean[1] / m];
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for p in points {
            let (dx, dy) = (p[0] - mean[0], p[1] - mean[1]);
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
        }
        let (a, b, c) = (sxx / m, sxy / m, syy / m);
        // hypot: the squares of second moments overflow for coordinates above ~1e77
        let lambda_max = (a + c) / 2.0 + ((a - c) / 2.0).hypot(b);
        Ok(Spread {
            mean,
            sigma: lambda_max.max(0.0).sqrt(),
        })
    }
}

fn check_points(points: &[[f64; 2]], side: Side) -> Result<(), TargetError> {
    if points.is_empty() {
        return Err(TargetError::EmptyPoints(side));
    }
    if let Some((index, p)) = points
        .iter()
        .enumerate()
        .find(|(_, p)| !p[0].is_finite() || !p[1].is_finite())
    {
        return Err(TargetError::NonFinitePoint {
            side,
            index,
            x: p[0],
            y: p[1],
        });
    }
    Ok(())
}

/// The alignment of paper §4 / DESIGN.md §2, in this order, for source A and target B:
///
/// 1. translate B so its mean is at A's mean μ_A;
/// 2. rotate B about μ_A by the user angle (counter-clockwise, radians; default 0);
/// 3. scale B uniformly about μ_A by σ_A / σ_B, so its 3σ interval along the principal axis
///    matches A's (σ = √λ_max of the population covariance, see [`Spread`]);
/// 4. apply the optional user affine `U` about μ_A: `x ↦ μ_A + U(x − μ_A)` (default identity);
/// 5. translate and scale both sets uniformly (one map `N` for both) so that the bounding
///    box of A ∪ B' is centered at the origin and its longer side spans [−1, 1].
///
/// [`Alignment`] returns both transforms, so callers can map results back (`inverse`).
///
/// ```
/// use caustic_target::Align;
/// let a = vec![[10.0, 10.0], [12.0, 10.0], [10.0, 14.0], [12.0, 14.0]];
/// let b = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.5, 0.5]];
/// let al = Align::new().angle(0.25).align(&a, &b).unwrap();
/// assert!(al.source.iter().chain(&al.target).all(|p| p[0].abs() <= 1.0 && p[1].abs() <= 1.0));
/// let back = al.target_transform.inverse().unwrap().apply(al.target[4]);
/// assert!((back[0] - 0.5).abs() < 1e-12 && (back[1] - 0.5).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Align {
    angle: f64,
    affine: Option<Affine2>,
}

/// The result of [`Align::align`].
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// `N`: original source coordinates to the common [−1, 1]² frame.
    pub source_transform: Affine2,
    /// `N ∘ U ∘ S ∘ R ∘ T`: original target coordinates to the common frame.
    pub target_transform: Affine2,
    /// The source in the common frame (clamped to [−1, 1] against rounding).
    pub source: Vec<[f64; 2]>,
    /// The aligned target in the common frame (clamped to [−1, 1] against rounding).
    pub target: Vec<[f64; 2]>,
    /// Mean and σ of the original source.
    pub source_spread: Spread,
    /// Mean and σ of the original target.
    pub target_spread: Spread,
}

impl Align {
    /// No rotation, no user affine.
    pub fn new() -> Self {
        Self::default()
    }

    /// Counter-clockwise rotation of the target about its mean, radians (default 0).
    pub fn angle(mut self, radians: f64) -> Self {
        self.angle = radians;
        self
    }

    /// A user affine applied after the scale match, about the source mean (default none).
    pub fn affine(mut self, affine: Affine2) -> Self {
        self.affine = Some(affine);
        self
    }

    /// The transform of step 1–4 alone (target to the source's frame, before `N`).
    pub fn target_to_source(
        &self,
        source: &Spread,
        target: &Spread,
    ) -> Result<Affine2, TargetError> {
        if !self.angle.is_finite() {
            return Err(TargetError::BadParameter {
                name: "angle",
                value: self.angle,
                expected: "a finite angle in radians",
            });
        }
        if source.sigma <= 0.0 || !source.sigma.is_finite() {
            return Err(TargetError::DegenerateSpread(Side::Source));
        }
        if target.sigma <= 0.0 || !target.sigma.is_finite() {
            return Err(TargetError::DegenerateSpread(Side::Target));
        }
        let user = self.affine.unwrap_or(Affine2::IDENTITY);
        if user.inverse().is_none() {
            return Err(TargetError::BadAffine(format!("{user:?}")));
        }
        let mu_b = target.mean;
        let mu_a = source.mean;
        let t = Affine2::translate([-mu_b[0], -mu_b[1]])
            .then(&Affine2::rotate(self.angle))
            .then(&Affine2::scale(source.sigma / target.sigma))
            .then(&Affine2::new(user.matrix, user.translation))
            .then(&Affine2::translate(mu_a));
        if t.inverse().is_none() {
            return Err(TargetError::BadAffine(format!("{t:?} (the composed map)")));
        }
        Ok(t)
    }

    /// Aligns target B to source A and maps both into [−1, 1]².
    pub fn align(
        &self,
        source: &[[f64; 2]],
        target: &[[f64; 2]],
    ) -> Result<Alignment, TargetError> {
        let sa = Spread::of(source, Side::Source)?;
        let sb = Spread::of(target, Side::Target)?;
        let t = self.target_to_source(&sa, &sb)?;
        let moved = t.apply_all(target);
        check_points(&moved, Side::Target)?;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in source.iter().chain(&moved) {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let half = ((hi[0] - lo[0]).max(hi[1] - lo[1])) / 2.0;
        if half <= 0.0 || !half.is_finite() {
            return Err(TargetError::DegenerateSpread(Side::Source));
        }
        let center = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        let n = Affine2::translate([-center[0], -center[1]]).then(&Affine2::scale(1.0 / half));
        let clamp = |p: [f64; 2]| [p[0].clamp(-1.0, 1.0), p[1].clamp(-1.0, 1.0)];
        Ok(Alignment {
            source_transform: n,
            target_transform: t.then(&n),
            source: source.iter().map(|&p| clamp(n.apply(p))).collect(),
            target: moved.iter().map(|&p| clamp(n.apply(p))).collect(),
            source_spread: sa,
            target_spread: sb,
        })
    }
}
