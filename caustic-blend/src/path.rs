//! Photon paths, paper Eq. 1–2 (DESIGN.md §2 "Paths").
//!
//! * linear: `p(t) = (1 − t) a + t g(a)`;
//! * spline: `q(t)`, the natural cubic spline through a, y(a), g(a) with chordal parameters
//!   u₀ = 0, u₁ = ‖y − a‖, u₂ = u₁ + ‖g − y‖ = L, evaluated at u = t·L;
//! * blended: `a'(t) = (1 − w) p(t) + w q(t)`.
//!
//! With three knots and natural ends (S'' = 0 at a and g) the spline has one unknown second
//! derivative, `M₁ = 3 ((g − y)/d₂ − (y − a)/d₁) / L`, and its two pieces are written as
//! `a + (y − a)s + (M₁d₁²/6)(s³ − s)` and `y + (g − y)r + (M₁d₂²/6)((1 − r)³ − (1 − r))`
//! (s, r ∈ [0, 1] the local parameters), which stay accurate however short one chord is.
//! When a chord is shorter than 10⁻¹² of L (coincident control points, including L = 0) the
//! chordal parameterization is undefined and q falls back to the linear path.

use crate::Point;

/// Chords shorter than this fraction of the total length count as coincident points.
pub const COINCIDENT: f64 = 1e-12;

#[inline]
fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

/// Euclidean length; `sqrt(x² + y²)` rather than `hypot` (3× faster), exact enough for
/// plane coordinates below 10¹⁵⁰ in magnitude.
#[inline]
fn norm(v: Point) -> f64 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

/// The linear path p(t).
#[inline]
pub fn linear(a: Point, g: Point, t: f64) -> Point {
    let s = 1.0 - t;
    [s * a[0] + t * g[0], s * a[1] + t * g[1]]
}

/// The three-point path a → y → g with its spline coefficients.
///
/// ```
/// use caustic_blend::Path;
/// let p = Path::new([0.0, 0.0], [1.0, 1.0], [2.0, 0.0]);
/// // the spline passes through y at its chordal parameter t = ‖y − a‖ / L = 0.5
/// let q = p.spline(0.5);
/// assert!((q[0] - 1.0).abs() < 1e-15 && (q[1] - 1.0).abs() < 1e-15);
/// // w = 0 is the linear path
/// assert_eq!(p.at(0.25, 0.0), [0.5, 0.0]);
/// // coincident control points fall back to the line
/// let c = Path::new([0.0, 0.0], [0.0, 0.0], [2.0, 0.0]);
/// assert!(c.is_linear());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    a: Point,
    y: Point,
    g: Point,
    d1: f64,
    d2: f64,
    len: f64,
    /// M₁, or `None` for the linear fallback.
    m1: Option<Point>,
    /// Per piece, the unit chord ((y − a)/d₁, (g − y)/d₂) and d/6 (zeros for the linear
    /// fallback): [`velocity`](Self::velocity) needs them at every call, and `length` calls
    /// it dozens of times. The same operations on the same values, so the same bits.
    unit: [Point; 2],
    sixth: [f64; 2],
}

impl Path {
    /// The path through `a` (t = 0), `y` (the spline image y(a)) and `g` (t = 1).
    #[inline]
    pub fn new(a: Point, y: Point, g: Point) -> Path {
        let (e1, e2) = (sub(y, a), sub(g, y));
        let (d1, d2) = (norm(e1), norm(e2));
        let len = d1 + d2;
        let (m1, unit, sixth) = if d1 > COINCIDENT * len && d2 > COINCIDENT * len {
            let k = 3.0 / len;
            let (u1, u2) = ([e1[0] / d1, e1[1] / d1], [e2[0] / d2, e2[1] / d2]);
            (
                Some([k * (u2[0] - u1[0]), k * (u2[1] - u1[1])]),
                [u1, u2],
                [d1 / 6.0, d2 / 6.0],
            )
        } else {
            (None, [[0.0; 2]; 2], [0.0; 2])
        };
        Path {
            a,
            y,
            g,
            d1,
            d2,
            len,
            m1,
            unit,
            sixth,
        }
    }

    /// Whether the spline fell back to the linear path (coincident control points).
    pub fn is_linear(&self) -> bool {
        self.m1.is_none()
    }

    /// Total chord length L = ‖y − a‖ + ‖g − y‖.
    pub fn chord_length(&self) -> f64 {
        self.len
    }

    /// The spline q(t), t ∈ [0, 1] (the linear path when control points coincide).
    #[inline]
    pub fn spline(&self, t: f64) -> Point {
        let Some(m) = self.m1 else {
            return linear(self.a, self.g, t);
        };
        let u = t * self.len;
        if u <= self.d1 {
            let s = u / self.d1;
            let c = self.d1 * self.d1 / 6.0 * (s * s * s - s);
            [
                self.a[0] + (self.y[0] - self.a[0]) * s + m[0] * c,
                self.a[1] + (self.y[1] - self.a[1]) * s + m[1] * c,
            ]
        } else {
            let r = ((u - self.d1) / self.d2).min(1.0);
            let o = 1.0 - r;
            let c = self.d2 * self.d2 / 6.0 * (o * o * o - o);
            [
                self.y[0] + (self.g[0] - self.y[0]) * r + m[0] * c,
                self.y[1] + (self.g[1] - self.y[1]) * r + m[1] * c,
            ]
        }
    }

    /// The blended position `(1 − w) p(t) + w q(t)`: exactly `a` at t = 0 and `g` at t = 1,
    /// for every w.
    #[inline]
    pub fn at(&self, t: f64, w: f64) -> Point {
        // p and q meet at the ends, but their blend rounds (0.7·0.1 + 0.3·0.1 =
        // 0.09999999999999999), and DESIGN §2 pins the ends exactly; only the ends, so
        // 0 < t < 1 keeps its bits
        if t == 0.0 {
            return self.a;
        }
        if t == 1.0 {
            return self.g;
        }
        let p = linear(self.a, self.g, t);
        if w == 0.0 {
            return p;
        }
        let q = self.spline(t);
        let v = 1.0 - w;
        [v * p[0] + w * q[0], v * p[1] + w * q[1]]
    }

    /// d/dt of the blended position.
    #[inline]
    pub fn velocity(&self, t: f64, w: f64) -> Point {
        let lin = sub(self.g, self.a);
        let q = match self.m1 {
            None => lin,
            Some(m) => {
                let u = t * self.len;
                // dq/du on the piece of u, times du/dt = L: (chord)/d + M₁ (d/6) f(u)
                let (piece, f) = if u <= self.d1 {
                    let s = u / self.d1;
                    (0, 3.0 * s * s - 1.0)
                } else {
                    let o = 1.0 - ((u - self.d1) / self.d2).min(1.0);
                    (1, 1.0 - 3.0 * o * o)
                };
                let (e, k) = (self.unit[piece], self.sixth[piece] * f);
                [self.len * (e[0] + m[0] * k), self.len * (e[1] + m[1] * k)]
            }
        };
        let v = 1.0 - w;
        [v * lin[0] + w * q[0], v * lin[1] + w * q[1]]
    }

    /// Arc length of the blended path from 0 to t: exact for linear paths, otherwise
    /// adaptive Gauss–Legendre (8 nodes, intervals halved until two halves agree with their
    /// whole to 10⁻¹¹ relative, at most 12 levels) on each smooth piece (the knot at
    /// t₁ = ‖y − a‖/L splits the spline). The speed can vanish inside a piece (a cusp of
    /// the path), which is what the adaptivity is for.
    pub fn length(&self, t: f64, w: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        if w == 0.0 || self.m1.is_none() {
            return t * norm(sub(self.g, self.a));
        }
        let t1 = self.d1 / self.len;
        let speed = |x: f64| norm(self.velocity(x, w));
        let gl = |lo: f64, hi: f64| {
            let (c, h) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
            GL8.iter()
                .map(|&(x, wt)| wt * h * speed(c + h * x))
                .sum::<f64>()
        };
        fn adapt(gl: &dyn Fn(f64, f64) -> f64, lo: f64, hi: f64, whole: f64, depth: u32) -> f64 {
            let mid = (lo + hi) / 2.0;
            let (l, r) = (gl(lo, mid), gl(mid, hi));
            if depth == 0 || (l + r - whole).abs() <= 1e-11 * (l + r).abs().max(1e-300) {
                l + r
            } else {
                adapt(gl, lo, mid, l, depth - 1) + adapt(gl, mid, hi, r, depth - 1)
            }
        }
        let mut total = 0.0;
        for (lo, hi) in [(0.0, t.min(t1)), (t1.min(t), t)] {
            if hi > lo {
                total += adapt(&gl, lo, hi, gl(lo, hi), 12);
            }
        }
        total
    }
}

/// 8-point Gauss–Legendre nodes and weights on [−1, 1].
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];
