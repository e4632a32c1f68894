//! Caustic-like photon sets for tests, benches and the figures: reflections inside a ring
//! (the nephroid of parallel light and the cardioid of a point light on the rim, the
//! "coffee cup" caustics of paper Fig. 10) and fold caustics along strokes (a "C" and an "S",
//! paper Fig. 8).
//!
//! Every generator is seeded and returns coloured [`Photons`] whose total luminance is 1.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Photons, Point, luminance};

/// Copper's reflectance at normal incidence (linear RGB), for the ring's Fresnel colour.
pub const COPPER: [f64; 3] = [0.955, 0.638, 0.538];

/// The cusp of [`nephroid`]'s caustic.
pub const NEPHROID_CUSP: Point = [0.5, 0.0];

/// The cusp of [`cardioid`]'s caustic.
pub const CARDIOID_CUSP: Point = [1.0 / 3.0, 0.0];

/// Schlick's Fresnel reflectance of a metal with normal reflectance `f0` at incidence cosine
/// `c`.
fn schlick(f0: [f64; 3], c: f64) -> [f64; 3] {
    let k = (1.0 - c.clamp(0.0, 1.0)).powi(5);
    [
        f0[0] + (1.0 - f0[0]) * k,
        f0[1] + (1.0 - f0[1]) * k,
        f0[2] + (1.0 - f0[2]) * k,
    ]
}

/// Scale colours to a total luminance of 1.
fn photons(pos: Vec<Point>, mut rgb: Vec<[f64; 3]>) -> Photons {
    let total: f64 = rgb.iter().map(|&c| luminance(c)).sum();
    if total > 0.0 {
        for c in &mut rgb {
            for v in c.iter_mut() {
                *v /= total;
            }
        }
    }
    Photons::with_rgb(pos, rgb).expect("finite non-negative colours of equal length")
}

/// Share of the reflected chord photons land on: rays hit the ring's wall at uniform heights
/// and land that far along the floor (a cup lit from above at an angle), which covers the
/// caustic's envelope (a quarter of the chord for the nephroid, a third for the cardioid)
/// without flooding the whole disk.
const REACH: f64 = 0.6;

/// One reflection inside the unit circle: the ray from `o` along unit `d` hits the circle at
/// h; the photon lands at `u · REACH` of the reflected chord from h, with copper's Fresnel
/// colour at the incidence angle.
fn reflect_in_ring(o: Point, d: Point, u: f64) -> Option<(Point, [f64; 3])> {
    // |o + s d| = 1, s > 0: s² + 2 (o·d) s + |o|² − 1 = 0
    let od = o[0] * d[0] + o[1] * d[1];
    let c = o[0] * o[0] + o[1] * o[1] - 1.0;
    let disc = od * od - c;
    if disc < 0.0 {
        return None;
    }
    let s = -od + disc.sqrt();
    let h = [o[0] + s * d[0], o[1] + s * d[1]];
    let n = [-h[0], -h[1]]; // inward normal
    let dn = d[0] * n[0] + d[1] * n[1];
    let r = [d[0] - 2.0 * dn * n[0], d[1] - 2.0 * dn * n[1]];
    let chord = 2.0 * dn.abs();
    let l = u * REACH * chord;
    Some((
        [h[0] + l * r[0], h[1] + l * r[1]],
        schlick(COPPER, dn.abs()),
    ))
}

/// The nephroid caustic of a copper ring of radius 1 lit by parallel light along +x: `m`
/// photons landing along the reflected chords; their envelope is the bright nephroid arc
/// with its cusp at (0.5, 0) (the paraxial focus, R/2 from the wall).
///
/// ```
/// let p = caustic_blend::sources::nephroid(1000, 1);
/// assert_eq!(p.len(), 1000);
/// assert!(p.positions().iter().all(|q| q[0].hypot(q[1]) <= 1.0 + 1e-12));
/// ```
pub fn nephroid(m: usize, seed: u64) -> Photons {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut pos, mut rgb) = (Vec::with_capacity(m), Vec::with_capacity(m));
    while pos.len() < m {
        let y0: f64 = rng.random_range(-1.0..1.0);
        let u: f64 = rng.random_range(0.0..1.0);
        if let Some((p, c)) = reflect_in_ring([0.0, y0], [1.0, 0.0], u) {
            pos.push(p);
            rgb.push(c);
        }
    }
    photons(pos, rgb)
}

/// The cardioid caustic of a copper ring of radius 1 lit by a point light on its rim at
/// (−1, 0): `m` photons landing along the reflected chords. The cardioid is symmetric about
/// the x axis; its cusp is at (1/3, 0) (the paraxial focus: 1/s + 1/s' = 2/R with s = 2R
/// gives s' = 2R/3 from the wall at (1, 0)) and its round end touches the light at (−1, 0).
///
/// ```
/// let p = caustic_blend::sources::cardioid(1000, 2);
/// assert_eq!(p.len(), 1000);
/// ```
pub fn cardioid(m: usize, seed: u64) -> Photons {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut pos, mut rgb) = (Vec::with_capacity(m), Vec::with_capacity(m));
    // start just inside the rim so the first intersection is the far wall
    let o = [-1.0 + 1e-9, 0.0];
    while pos.len() < m {
        let phi: f64 = rng.random_range(-1.5..1.5);
        let u: f64 = rng.random_range(0.0..1.0);
        if let Some((p, c)) = reflect_in_ring(o, [phi.cos(), phi.sin()], u) {
            pos.push(p);
            rgb.push(c);
        }
    }
    photons(pos, rgb)
}

/// A fold caustic along a polyline: photons at uniform arc length, offset to the left of the
/// stroke by `width · u²` (u uniform), so the density diverges like d^(−1/2) at the stroke
/// (the bright, sharp edge of a fold caustic) and fades over `width`. Warm gold light whose
/// brightness varies smoothly along the stroke (so photon fluxes differ).
///
/// A curve of fewer than two points, of zero length, or whose length is not finite (a NaN
/// coordinate, or points so far apart that the length overflows) gives `m` photons at its
/// first point.
pub fn stroke(curve: &[Point], width: f64, m: usize, seed: u64) -> Photons {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut cum = vec![0.0];
    for w in curve.windows(2) {
        let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        cum.push(cum.last().copied().unwrap_or(0.0) + l);
    }
    let total = cum.last().copied().unwrap_or(0.0);
    let (mut pos, mut rgb) = (Vec::with_capacity(m), Vec::with_capacity(m));
    // random_range(0.0..∞) panics: an infinite length has no uniform arc length either
    if curve.len() < 2 || !total.is_finite() || total <= 0.0 {
        return photons(
            vec![curve.first().copied().unwrap_or([0.0; 2]); m],
            vec![[1.0; 3]; m],
        );
    }
    for _ in 0..m {
        let s = rng.random_range(0.0..total);
        let u: f64 = rng.random_range(0.0..1.0);
        let k = cum.partition_point(|&c| c <= s).clamp(1, curve.len() - 1) - 1;
        let (a, b) = (curve[k], curve[k + 1]);
        let seg = cum[k + 1] - cum[k];
        let f = if seg > 0.0 { (s - cum[k]) / seg } else { 0.0 };
        let (tx, ty) = (
            (b[0] - a[0]) / seg.max(1e-300),
            (b[1] - a[1]) / seg.max(1e-300),
        );
        let d = width * u * u;
        pos.push([
            a[0] + f * (b[0] - a[0]) - d * ty,
            a[1] + f * (b[1] - a[1]) + d * tx,
        ]);
        let glow = 0.75 + 0.25 * (std::f64::consts::TAU * 1.5 * s / total).cos();
        rgb.push([glow, 0.8 * glow, 0.45 * glow]);
    }
    photons(pos, rgb)
}

/// Points of a circular arc from angle `from` to `to` (radians; decreasing for clockwise).
pub fn arc(center: Point, radius: f64, from: f64, to: f64, steps: usize) -> Vec<Point> {
    let steps = steps.max(1);
    (0..=steps)
        .map(|k| {
            let a = from + (to - from) * k as f64 / steps as f64;
            [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
        })
        .collect()
}

/// The stroke of a "C": an arc of radius 1 opening to the right (40° to 320°).
pub fn c_curve() -> Vec<Point> {
    arc(
        [0.0, 0.0],
        1.0,
        40f64.to_radians(),
        320f64.to_radians(),
        200,
    )
}

/// The stroke of an "S": two arcs of radius 0.5 meeting at the origin.
pub fn s_curve() -> Vec<Point> {
    let mut c = arc(
        [0.0, 0.5],
        0.5,
        20f64.to_radians(),
        270f64.to_radians(),
        100,
    );
    c.extend(
        arc(
            [0.0, -0.5],
            0.5,
            90f64.to_radians(),
            -160f64.to_radians(),
            100,
        )
        .into_iter()
        .skip(1),
    );
    c
}

/// A C-shaped fold caustic of `m` photons (paper Fig. 8).
///
/// ```
/// let c = caustic_blend::sources::c_caustic(500, 3);
/// assert_eq!(c.len(), 500);
/// assert!((c.total_flux() - 1.0).abs() < 1e-12);
/// ```
pub fn c_caustic(m: usize, seed: u64) -> Photons {
    stroke(&c_curve(), 0.35, m, seed)
}

/// An S-shaped fold caustic of `m` photons (paper Fig. 8).
pub fn s_caustic(m: usize, seed: u64) -> Photons {
    stroke(&s_curve(), 0.2, m, seed)
}
