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

    /// The inverse map, or `None` when M is singular, an entry is not finite, or the
    /// inverse overflows f64. det M itself may over- or underflow: M is then inverted scaled
    /// by a power of two.
    pub fn inverse(&self) -> Option<Affine2> {
        if !self.is_finite() {
            return None;
        }
        let det = self.determinant();
        let inv = if det.is_normal() {
            let m = &self.matrix;
            [
                [m[1][1] / det, -m[0][1] / det],
                [-m[1][0] / det, m[0][0] / det],
            ]
        } else {
            // det over- or underflowed (entries beyond ~1e154 or below ~1e-154, e.g. the
            // scale match of sets 1e200 apart), or M is singular: invert 2^-e M, whose
            // largest entry is in [1, 2), and scale back (exact powers of two).
            let max = self
                .matrix
                .iter()
                .flatten()
                .fold(0.0f64, |a, v| a.max(v.abs()));
            if max == 0.0 {
                return None;
            }
            let e = exponent(max);
            let m = self.matrix.map(|row| row.map(|v| mul_pow2(v, -e)));
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det == 0.0 {
                return None;
            }
            [
                [m[1][1] / det, -m[0][1] / det],
                [-m[1][0] / det, m[0][0] / det],
            ]
            .map(|row| row.map(|v| mul_pow2(v, -e)))
        };
        let t = self.translation;
        let it = [
            -(inv[0][0] * t[0] + inv[0][1] * t[1]),
            -(inv[1][0] * t[0] + inv[1][1] * t[1]),
        ];
        let inverse = Affine2::new(inv, it);
        inverse.is_finite().then_some(inverse)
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
    ///
    /// Correct at every finite scale: sets whose largest coordinate magnitude lies outside
    /// [2⁻⁴⁰⁰, 2⁴⁰⁰] are computed with exact power-of-two scalings of the coordinates and
    /// of the deviations. Errors: no points, a non-finite coordinate, or
    /// [`TargetError::SpreadOverflow`] when σ itself exceeds `f64::MAX` (coordinates within a
    /// factor ~√2 of it).
    pub fn of(points: &[[f64; 2]], side: Side) -> Result<Spread, TargetError> {
        check_points(points, side)?;
        let max = points
            .iter()
            .fold(0.0f64, |acc, p| acc.max(p[0].abs()).max(p[1].abs()));
        // Inside this range neither the coordinate sums nor the squared deviations can over-
        // or underflow (for any slice length); outside it `dx * dx` overflowed (σ = 0 or ∞)
        // and the sum made the mean ∞.
        if max != 0.0 && !(SAFE_LO..=SAFE_HI).contains(&max) {
            let (mean, sigma) = spread_scaled(points);
            if !sigma.is_finite() {
                return Err(TargetError::SpreadOverflow(side));
            }
            return Ok(Spread { mean, sigma });
        }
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

/// [`Spread::of`] for extreme scales: (mean, σ), σ = ∞ when it exceeds `f64::MAX`.
///
/// Each axis is scaled by 2^k_d so its largest magnitude is in [1, 2) (exact), which keeps the
/// sum and the deviations finite and the small axis's bits; the deviations of both axes are
/// then brought to one common power-of-two scale (the covariance mixes the axes) whose
/// largest is in [1, 2), so their squares neither overflow nor underflow.
fn spread_scaled(points: &[[f64; 2]]) -> ([f64; 2], f64) {
    let m = points.len() as f64;
    let axis_max = |d: usize| points.iter().fold(0.0f64, |acc, p| acc.max(p[d].abs()));
    let scale_exp = |v: f64| if v > 0.0 { -exponent(v) } else { 0 };
    let k = [scale_exp(axis_max(0)), scale_exp(axis_max(1))];
    let f = |p: &[f64; 2], d: usize| mul_pow2(p[d], k[d]);
    let mut mean_s = [0.0; 2];
    for p in points {
        mean_s[0] += f(p, 0);
        mean_s[1] += f(p, 1);
    }
    // The true mean lies within [-2, 2] here; keep rounding from taking it past ±f64::MAX
    // when scaled back.
    let limit = |d: usize| mul_pow2(f64::MAX, k[d]).min(2.0);
    let mean_s = [0, 1].map(|d| (mean_s[d] / m).clamp(-limit(d), limit(d)));
    let mean = [0, 1].map(|d| mul_pow2(mean_s[d], -k[d]));
    // The deviation on axis d in units of 2^-k_d is f(p, d) - mean_s[d], at most 4.
    let dev_max = |d: usize| {
        points
            .iter()
            .fold(0.0f64, |acc, p| acc.max((f(p, d) - mean_s[d]).abs()))
    };
    let j = [0, 1]
        .iter()
        .filter_map(|&d| {
            let v = dev_max(d);
            (v > 0.0).then(|| exponent(v) - k[d])
        })
        .max();
    let Some(j) = j else {
        return (mean, 0.0);
    };
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let dx = mul_pow2(f(p, 0) - mean_s[0], -k[0] - j);
        let dy = mul_pow2(f(p, 1) - mean_s[1], -k[1] - j);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let (a, b, c) = (sxx / m, sxy / m, syy / m);
    let lambda_max = (a + c) / 2.0 + ((a - c) / 2.0).hypot(b);
    (mean, mul_pow2(lambda_max.max(0.0).sqrt(), j))
}

/// 2⁻⁴⁰⁰ and 2⁴⁰⁰: the coordinate magnitudes [`Spread::of`] computes unscaled.
const SAFE_LO: f64 = f64::from_bits((1023 - 400) << 52);
const SAFE_HI: f64 = f64::from_bits((1023 + 400) << 52);

/// ⌊log₂ x⌋ for finite x > 0 (subnormals included). (caustic-project and caustic-target
/// each keep this and [`mul_pow2`]: the two crates share no dependency, DESIGN.md §1.)
fn exponent(x: f64) -> i32 {
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: normalize first (2^64 is exact).
        exponent(x * f64::from_bits((1023 + 64) << 52)) - 64
    } else {
        biased - 1023
    }
}

/// x · 2ⁿ, in steps whose factors are representable (2ⁿ alone is not for |n| > 1022);
/// exact unless the result over- or underflows, and the identity for n = 0.
fn mul_pow2(mut x: f64, mut n: i32) -> f64 {
    let pow2 = |k: i32| f64::from_bits(((k + 1023) as u64) << 52);
    while n > 1000 {
        x *= pow2(1000);
        n -= 1000;
    }
    while n < -1000 {
        x *= pow2(-1000);
        n += 1000;
    }
    x * pow2(n)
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
        // A box wider than f64::MAX (coordinates near ±1e308) is halved before subtracting;
        // only then, so that ordinary boxes keep their bits.
        let half_side = |d: usize| {
            let w = hi[d] - lo[d];
            if w.is_finite() {
                w / 2.0
            } else {
                hi[d] / 2.0 - lo[d] / 2.0
            }
        };
        let mid = |d: usize| {
            let s = lo[d] + hi[d];
            if s.is_finite() {
                s / 2.0
            } else {
                lo[d] / 2.0 + hi[d] / 2.0
            }
        };
        let half = half_side(0).max(half_side(1));
        if half <= 0.0 || !half.is_finite() {
            return Err(TargetError::DegenerateSpread(Side::Source));
        }
        let center = [mid(0), mid(1)];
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
