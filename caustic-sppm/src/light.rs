//! Lights and the pinhole camera.

use crate::error::FieldError;
use crate::math::{Aabb, V3, basis, v3};
use crate::rng::Rng;
use std::f64::consts::{PI, TAU};

/// A collimated circular beam for a directional light (instead of lighting everything).
///
/// Caustic photons start where they can reach the specular objects: over the beam's disk,
/// or, when the rectangle the specular objects' bounding box casts along the light is
/// smaller, over that rectangle with those outside the beam discarded. So a beam much wider
/// than the objects costs no caustic photons, while one that covers a small part of a large
/// rectangle discards most of its samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// A point on the beam's axis.
    pub center: [f64; 3],
    /// The beam's radius (> 0).
    pub radius: f64,
}

/// A light source. Lights are not part of the geometry (rays pass through them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// An isotropic point light of radiant intensity `intensity` (W/sr per RGB channel;
    /// power = 4π·intensity).
    Point {
        /// Position.
        position: [f64; 3],
        /// Radiant intensity per channel (≥ 0).
        intensity: [f64; 3],
    },
    /// A spot light: intensity `intensity` on its axis, full out to
    /// `cone_deg − falloff_deg` off axis, then a smoothstep down to zero at `cone_deg`.
    Spot {
        /// Position.
        position: [f64; 3],
        /// Axis direction (non-zero).
        direction: [f64; 3],
        /// Half angle of the cone, degrees in (0, 90].
        cone_deg: f64,
        /// Width of the soft edge inside the cone, degrees in [0, cone_deg].
        falloff_deg: f64,
        /// Radiant intensity on the axis per channel (≥ 0).
        intensity: [f64; 3],
    },
    /// A distant light: parallel rays travelling along `direction` with `irradiance` (W/m²
    /// on a surface facing the light), over the whole scene or within a [`Beam`].
    Directional {
        /// Travel direction of the light (non-zero).
        direction: [f64; 3],
        /// Irradiance per channel (≥ 0).
        irradiance: [f64; 3],
        /// Optional collimated beam; `None` lights everything.
        beam: Option<Beam>,
    },
    /// A one-sided Lambertian parallelogram emitter `center + α·u + β·v`, |α|, |β| ≤ 1,
    /// emitting towards `u × v` with radiance `radiance`.
    Quad {
        /// Center.
        center: [f64; 3],
        /// First half edge.
        u: [f64; 3],
        /// Second half edge.
        v: [f64; 3],
        /// Emitted radiance per channel (≥ 0).
        radiance: [f64; 3],
    },
}

/// Where photons should go: the bounding sphere of the specular objects, and the bounds of
/// all finite geometry (to place directional lights' origins).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Targets {
    pub aim: Option<(V3, f64, Aabb)>,
    pub scene: (V3, f64, Aabb),
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Cone {
    axis: V3,
    /// −1 for the whole sphere.
    cos_max: f64,
}

impl Cone {
    fn omega(&self) -> f64 {
        TAU * (1.0 - self.cos_max)
    }
    #[inline]
    fn sample(&self, rng: &mut Rng) -> V3 {
        if self.cos_max <= -1.0 {
            let z = 1.0 - 2.0 * rng.f64();
            let s = (1.0 - z * z).max(0.0).sqrt();
            let phi = TAU * rng.f64();
            V3::new(s * phi.cos(), s * phi.sin(), z)
        } else {
            uniform_cone(rng, self.axis, self.cos_max)
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Area {
    Disk { c: V3, r: f64 },
    Rect { o: V3, a: V3, b: V3 },
}

/// A light's emission prepared for one photon pass (see [`Light::emitter`]).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Emitter {
    /// Point and spot lights: directions in `cone`, flux per sample `flux` (× the spot
    /// profile `(axis, cos_cone, cos_full, cone_deg, falloff_deg)`).
    Point {
        p: V3,
        cone: Cone,
        flux: V3,
        spot: Option<(V3, f64, f64, f64, f64)>,
    },
    /// Directional lights: origins over `area` ⟂ `d`, moved before the scene sphere (sc, sr);
    /// with `clip` (a beam's axis point and radius) only those inside the beam.
    Parallel {
        d: V3,
        e1: V3,
        e2: V3,
        sc: V3,
        sr: f64,
        area: Area,
        clip: Option<(V3, f64)>,
        flux: V3,
    },
    /// Quad lights: `radiance` already × area.
    Area {
        c: V3,
        u: V3,
        v: V3,
        n: V3,
        aim: Option<(V3, f64)>,
        radiance: V3,
    },
}

impl Emitter {
    /// One emitted photon `(origin, direction, flux)`; divide the flux by the photon count.
    #[inline]
    pub(crate) fn sample(&self, rng: &mut Rng) -> Option<(V3, V3, V3)> {
        match self {
            Emitter::Point {
                p,
                cone,
                flux,
                spot,
            } => {
                let d = cone.sample(rng);
                let w = match spot {
                    None => 1.0,
                    Some((axis, cos_cone, cos_full, cone_deg, falloff_deg)) => {
                        let c = axis.dot(d);
                        if c <= *cos_cone {
                            return None;
                        }
                        if c >= *cos_full {
                            1.0
                        } else {
                            let ang = c.clamp(-1.0, 1.0).acos().to_degrees();
                            smoothstep((cone_deg - ang) / falloff_deg)
                        }
                    }
                };
                Some((*p, d, *flux * w))
            }
            Emitter::Parallel {
                d,
                e1,
                e2,
                sc,
                sr,
                area,
                clip,
                flux,
            } => {
                let p = match area {
                    Area::Disk { c, r } => {
                        let rr = r * rng.f64().sqrt();
                        let phi = TAU * rng.f64();
                        *c + *e1 * (rr * phi.cos()) + *e2 * (rr * phi.sin())
                    }
                    Area::Rect { o, a, b } => *o + *a * rng.f64() + *b * rng.f64(),
                };
                if let Some((c, r)) = clip {
                    // the test of `illuminate`: distance from the beam's axis
                    let off = p - *c;
                    if (off - *d * off.dot(*d)).length() > *r {
                        return None;
                    }
                }
                // start in front of all finite geometry (a margin relative to the scene: an
                // absolute one lost the caustics of scenes 10⁻¹⁸ across in rounding)
                let back = (p - *sc).dot(*d) + 2.0 * sr;
                Some((p - *d * back, *d, *flux))
            }
            Emitter::Area {
                c,
                u,
                v,
                n,
                aim,
                radiance,
            } => {
                let p = *c + *u * (2.0 * rng.f64() - 1.0) + *v * (2.0 * rng.f64() - 1.0);
                match aim {
                    Some((tc, tr)) => {
                        let (d, omega) = toward(rng, p, *tc, *tr);
                        let cos = d.dot(*n);
                        if cos <= 0.0 {
                            return None;
                        }
                        Some((p, d, *radiance * (cos * omega)))
                    }
                    None => Some((p, cosine_hemisphere(rng, *n), *radiance * PI)),
                }
            }
        }
    }
}

#[inline]
fn uniform_cone(rng: &mut Rng, axis: V3, cos_max: f64) -> V3 {
    let c = 1.0 - rng.f64() * (1.0 - cos_max);
    let s = (1.0 - c * c).max(0.0).sqrt();
    let phi = TAU * rng.f64();
    let (t, b) = basis(axis);
    (t * (s * phi.cos()) + b * (s * phi.sin()) + axis * c).normalize()
}

#[inline]
fn cosine_hemisphere(rng: &mut Rng, n: V3) -> V3 {
    let r = rng.f64().sqrt();
    let phi = TAU * rng.f64();
    let (t, b) = basis(n);
    let z = (1.0 - r * r).max(0.0).sqrt();
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * z).normalize()
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Emission from a point towards a target sphere: a direction and the solid angle sampled.
fn toward(rng: &mut Rng, p: V3, c: V3, r: f64) -> (V3, f64) {
    let to = c - p;
    let dist = to.length();
    if dist <= r * (1.0 + 1e-9) {
        let z = 1.0 - 2.0 * rng.f64();
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = TAU * rng.f64();
        return (V3::new(s * phi.cos(), s * phi.sin(), z), 4.0 * PI);
    }
    let sin_max = r / dist;
    let cos_max = (1.0 - sin_max * sin_max).max(0.0).sqrt();
    (uniform_cone(rng, to / dist, cos_max), TAU * (1.0 - cos_max))
}

impl Light {
    /// The kind's name as in the scene format.
    pub fn kind(&self) -> &'static str {
        match self {
            Light::Point { .. } => "point",
            Light::Spot { .. } => "spot",
            Light::Directional { .. } => "directional",
            Light::Quad { .. } => "quad",
        }
    }

    /// Checks the fields: emission per channel in [0, [`crate::MAX_EMISSION`]], positions and
    /// vectors as for shapes ([`crate::MAX_COORDINATE`], [`crate::MIN_LENGTH`]).
    pub fn validate(&self) -> Result<(), FieldError> {
        use crate::check::{emission, length, position as point, vector};
        match self {
            Light::Point {
                position,
                intensity,
            } => {
                point("position", position)?;
                emission("intensity", intensity)
            }
            Light::Spot {
                position,
                direction,
                cone_deg,
                falloff_deg,
                intensity,
            } => {
                point("position", position)?;
                vector("direction", direction)?;
                if !(cone_deg.is_finite() && *cone_deg > 0.0 && *cone_deg <= 90.0) {
                    return Err(FieldError::new("cone", "must be in (0, 90] degrees"));
                }
                if !(falloff_deg.is_finite() && *falloff_deg >= 0.0 && falloff_deg <= cone_deg) {
                    return Err(FieldError::new("falloff", "must be in [0, cone] degrees"));
                }
                emission("intensity", intensity)
            }
            Light::Directional {
                direction,
                irradiance,
                beam,
            } => {
                vector("direction", direction)?;
                emission("irradiance", irradiance)?;
                if let Some(b) = beam {
                    point("beam_center", &b.center)?;
                    length("beam_radius", b.radius)?;
                }
                Ok(())
            }
            Light::Quad {
                center,
                u,
                v,
                radiance,
            } => {
                point("center", center)?;
                vector("u", u)?;
                vector("v", v)?;
                if v3(*u).cross(v3(*v)).length() <= 1e-12 * v3(*u).length() * v3(*v).length() {
                    return Err(FieldError::new("v", "must not be parallel to u"));
                }
                emission("radiance", radiance)
            }
        }
    }

    fn spot_profile(&self, d: V3) -> f64 {
        if let Light::Spot {
            direction,
            cone_deg,
            falloff_deg,
            ..
        } = self
        {
            let ang = v3(*direction)
                .normalize()
                .dot(d)
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            if ang >= *cone_deg {
                0.0
            } else if ang <= cone_deg - falloff_deg {
                1.0
            } else {
                smoothstep((cone_deg - ang) / falloff_deg)
            }
        } else {
            1.0
        }
    }

    /// Samples an emitted photon: `(origin, direction, flux)` (see [`Emitter`]).
    #[cfg(test)]
    pub(crate) fn emit(&self, rng: &mut Rng, tg: &Targets, aimed: bool) -> Option<(V3, V3, V3)> {
        self.emitter(tg, aimed)?.sample(rng)
    }

    /// Precomputes the emission of this light for one photon pass. With `aimed`, directions
    /// are restricted to those that can reach the specular objects (every `L S⁺ D` path
    /// starts that way), weighted by the solid angle or area actually sampled, so the
    /// estimate stays unbiased. `None` when aimed and there is nothing specular.
    pub(crate) fn emitter(&self, tg: &Targets, aimed: bool) -> Option<Emitter> {
        let aim = if aimed { Some(tg.aim?) } else { None };
        let cone_to = |p: V3, c: V3, r: f64| -> Cone {
            let to = c - p;
            let dist = to.length();
            if dist <= r * (1.0 + 1e-9) {
                Cone {
                    axis: V3::Z,
                    cos_max: -1.0,
                }
            } else {
                let s = r / dist;
                Cone {
                    axis: to / dist,
                    cos_max: (1.0 - s * s).max(0.0).sqrt(),
                }
            }
        };
        Some(match self {
            Light::Point {
                position,
                intensity,
            } => {
                let p = v3(*position);
                let cone = match aim {
                    Some((c, r, _)) => cone_to(p, c, r),
                    None => Cone {
                        axis: V3::Z,
                        cos_max: -1.0,
                    },
                };
                Emitter::Point {
                    p,
                    cone,
                    flux: v3(*intensity) * cone.omega(),
                    spot: None,
                }
            }
            Light::Spot {
                position,
                direction,
                cone_deg,
                falloff_deg,
                intensity,
            } => {
                let p = v3(*position);
                let axis = v3(*direction).normalize();
                let own = Cone {
                    axis,
                    cos_max: cone_deg.to_radians().cos(),
                };
                // sample whichever cone is smaller: both contain every useful direction
                let cone = match aim {
                    Some((c, r, _)) => {
                        let t = cone_to(p, c, r);
                        if t.omega() < own.omega() { t } else { own }
                    }
                    None => own,
                };
                let full = (cone_deg - falloff_deg).to_radians().cos();
                Emitter::Point {
                    p,
                    cone,
                    flux: v3(*intensity) * cone.omega(),
                    spot: Some((axis, own.cos_max, full, *cone_deg, *falloff_deg)),
                }
            }
            Light::Directional {
                direction,
                irradiance,
                beam,
            } => {
                let d = v3(*direction).normalize();
                let (e1, e2) = basis(d);
                let (sc, sr, _) = tg.scene;
                // the rectangle ⟂ d that the box of the specular objects (or of the whole
                // scene) projects into: every aimed photon that can hit them starts inside it
                let shadow = || {
                    let bx = match aim {
                        Some((_, _, bx)) => bx,
                        None => tg.scene.2,
                    };
                    let (mut a0, mut a1, mut b0, mut b1) = (
                        f64::INFINITY,
                        f64::NEG_INFINITY,
                        f64::INFINITY,
                        f64::NEG_INFINITY,
                    );
                    for c in bx.corners() {
                        let (a, b) = (c.dot(e1), c.dot(e2));
                        a0 = a0.min(a);
                        a1 = a1.max(a);
                        b0 = b0.min(b);
                        b1 = b1.max(b);
                    }
                    Area::Rect {
                        o: e1 * a0 + e2 * b0 + d * bx.center().dot(d),
                        a: e1 * (a1 - a0),
                        b: e2 * (b1 - b0),
                    }
                };
                let size = |area: &Area| match *area {
                    Area::Disk { r, .. } => PI * r * r,
                    Area::Rect { a, b, .. } => a.length() * b.length(),
                };
                let (area, clip) = match beam {
                    None => (shadow(), None),
                    Some(b) => {
                        let disk = Area::Disk {
                            c: v3(b.center),
                            r: b.radius,
                        };
                        // aimed, a beam wider than the specular objects' shadow samples the
                        // shadow and keeps the origins inside the beam (exact: flux per
                        // sample is irradiance × the area sampled); sampling the whole disk
                        // left 241 of 100 000 photons for a ball under a beam of radius 10
                        let rect = shadow();
                        if aim.is_some() && size(&rect) < size(&disk) {
                            (rect, Some((v3(b.center), b.radius)))
                        } else {
                            (disk, None)
                        }
                    }
                };
                let size = size(&area);
                Emitter::Parallel {
                    d,
                    e1,
                    e2,
                    sc,
                    sr,
                    area,
                    clip,
                    flux: v3(*irradiance) * size,
                }
            }
            Light::Quad {
                center,
                u,
                v,
                radiance,
            } => {
                let (u, v) = (v3(*u), v3(*v));
                let n = u.cross(v);
                let area = 4.0 * n.length();
                Emitter::Area {
                    c: v3(*center),
                    u,
                    v,
                    n: n.normalize(),
                    aim: aim.map(|(c, r, _)| (c, r)),
                    radiance: v3(*radiance) * area,
                }
            }
        })
    }

    /// Direct illumination at `x`: `(direction to the light, distance, irradiance on a
    /// surface facing the light)`; one stochastic sample for area lights.
    pub(crate) fn illuminate(&self, x: V3, rng: &mut Rng) -> Option<(V3, f64, V3)> {
        match self {
            Light::Point {
                position,
                intensity,
            } => {
                let to = v3(*position) - x;
                let d2 = to.length_squared();
                let dist = d2.sqrt();
                Some((to / dist, dist, v3(*intensity) / d2))
            }
            Light::Spot {
                position,
                intensity,
                ..
            } => {
                let to = v3(*position) - x;
                let d2 = to.length_squared();
                let dist = d2.sqrt();
                let w = self.spot_profile(-to / dist);
                (w > 0.0).then(|| (to / dist, dist, v3(*intensity) * (w / d2)))
            }
            Light::Directional {
                direction,
                irradiance,
                beam,
            } => {
                let d = v3(*direction).normalize();
                if let Some(b) = beam {
                    let off = x - v3(b.center);
                    if (off - d * off.dot(d)).length() > b.radius {
                        return None;
                    }
                }
                Some((-d, f64::INFINITY, v3(*irradiance)))
            }
            Light::Quad {
                center,
                u,
                v,
                radiance,
            } => {
                let (u, v) = (v3(*u), v3(*v));
                let n = u.cross(v);
                let area = 4.0 * n.length();
                let n = n.normalize();
                let p = v3(*center) + u * (2.0 * rng.f64() - 1.0) + v * (2.0 * rng.f64() - 1.0);
                let to = p - x;
                let d2 = to.length_squared();
                let dist = d2.sqrt();
                let wi = to / dist;
                let cos_l = -wi.dot(n);
                (cos_l > 0.0).then(|| (wi, dist, v3(*radiance) * (cos_l * area / d2)))
            }
        }
    }
}

/// A pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The eye.
    pub position: [f64; 3],
    /// The point looked at (the image center).
    pub look_at: [f64; 3],
    /// The up direction (not parallel to the view direction).
    pub up: [f64; 3],
    /// Vertical field of view, degrees in (0, 180).
    pub fov_deg: f64,
}

impl Camera {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), FieldError> {
        use crate::check::{MIN_LENGTH, position, vector};
        position("position", &self.position)?;
        position("look_at", &self.look_at)?;
        if self.up.iter().all(|c| *c == 0.0) {
            return Err(FieldError::new(
                "up",
                "must not be zero or parallel to the view direction",
            ));
        }
        vector("up", &self.up)?;
        let f = v3(self.look_at) - v3(self.position);
        if f.length() < MIN_LENGTH {
            return Err(FieldError::new(
                "look_at",
                format!("must differ from position (by at least {MIN_LENGTH:e})"),
            ));
        }
        if f.normalize().cross(v3(self.up).normalize()).length() < 1e-9 {
            return Err(FieldError::new(
                "up",
                "must not be zero or parallel to the view direction",
            ));
        }
        if !(self.fov_deg.is_finite() && self.fov_deg > 0.0 && self.fov_deg < 180.0) {
            return Err(FieldError::new("fov", "must be in (0, 180) degrees"));
        }
        Ok(())
    }

    /// The frame: (eye, forward, right, up) scaled so that image-plane coordinates in
    /// [−1, 1] map to the field of view; `aspect` = width / height.
    pub(crate) fn frame(&self, aspect: f64) -> (V3, V3, V3, V3) {
        let f = (v3(self.look_at) - v3(self.position)).normalize();
        let r = f.cross(v3(self.up)).normalize();
        let u = r.cross(f);
        let h = (self.fov_deg.to_radians() * 0.5).tan();
        (v3(self.position), f, r * (h * aspect), u * h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn targets() -> Targets {
        let bx = Aabb {
            min: V3::splat(-1.0),
            max: V3::splat(1.0),
        };
        Targets {
            aim: Some((V3::ZERO, 3f64.sqrt(), bx)),
            scene: (V3::ZERO, 3f64.sqrt(), bx),
        }
    }

    /// Aimed emission conserves power: the mean flux of samples towards the target equals
    /// intensity × solid angle of the cone, and unaimed emission equals the total power.
    #[test]
    fn emission_weights() {
        let tg = targets();
        let l = Light::Point {
            position: [0.0, 0.0, 10.0],
            intensity: [1.0, 2.0, 3.0],
        };
        let mut rng = Rng::stream(1, crate::rng::Purpose::Caustic, 0, 0);
        let (_, d, f) = l.emit(&mut rng, &tg, true).unwrap();
        let cos_max = (1.0 - 3.0 / 100.0f64).sqrt();
        assert!((f.x - TAU * (1.0 - cos_max)).abs() < 1e-12);
        assert!(d.z < -cos_max + 1e-12);
        let (_, _, f) = l.emit(&mut rng, &tg, false).unwrap();
        assert!((f.y - 2.0 * 4.0 * PI).abs() < 1e-12);
        // a spot light whose cone is narrower than the target samples its own cone
        let s = Light::Spot {
            position: [0.0, 0.0, 3.0],
            direction: [0.0, 0.0, -1.0],
            cone_deg: 10.0,
            falloff_deg: 0.0,
            intensity: [1.0; 3],
        };
        let (_, d, f) = s.emit(&mut rng, &tg, true).unwrap();
        assert!((f.x - TAU * (1.0 - 10f64.to_radians().cos())).abs() < 1e-12);
        assert!(d.z <= -10f64.to_radians().cos() + 1e-12);
        // a directional light covers the projected box
        let dl = Light::Directional {
            direction: [0.0, 0.0, -1.0],
            irradiance: [2.0; 3],
            beam: None,
        };
        let (o, _, f) = dl.emit(&mut rng, &tg, true).unwrap();
        assert!((f.x - 2.0 * 4.0).abs() < 1e-12 && o.z > 1.0);
    }

    /// Aimed, a beam wider than the specular objects' shadow samples the shadow and keeps
    /// the origins inside the beam: the mean flux of the kept samples over all samples is
    /// the irradiance × the area of shadow ∩ beam (the whole disk was sampled, and a beam of
    /// radius 10 over a ball kept 241 of 100 000 photons). Unaimed (the indirect pass) it
    /// still samples the disk, and a beam narrower than the shadow samples its disk aimed too.
    #[test]
    fn a_wide_beam_samples_the_shadow_of_its_targets() {
        let tg = targets(); // box [-1, 1]³: its shadow along -z is the square [-1, 1]²
        let (cx, r) = (0.8, 1.5);
        let beam = |radius: f64| Light::Directional {
            direction: [0.0, 0.0, -1.0],
            irradiance: [2.0; 3],
            beam: Some(Beam {
                center: [cx, 0.0, 5.0],
                radius,
            }),
        };
        // area of the square ∩ the disk, by the midpoint rule
        let n = 2000;
        let h = 2.0 / n as f64;
        let mut inside = 0usize;
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (-1.0 + (i as f64 + 0.5) * h, -1.0 + (j as f64 + 0.5) * h);
                inside += usize::from((x - cx).hypot(y) <= r);
            }
        }
        let want = 2.0 * inside as f64 * h * h;
        let samples = 200_000;
        let mut rng = Rng::stream(3, crate::rng::Purpose::Caustic, 0, 0);
        let (mut sum, mut kept) = (0.0, 0usize);
        for _ in 0..samples {
            if let Some((o, d, f)) = beam(r).emit(&mut rng, &tg, true) {
                assert!(
                    o.x.abs() <= 1.0 + 1e-12 && o.y.abs() <= 1.0 + 1e-12,
                    "{o:?}"
                );
                assert!((o.x - cx).hypot(o.y) <= r && d == -V3::Z);
                assert_eq!(f.x, 2.0 * 4.0); // irradiance × the square's area
                sum += f.x;
                kept += 1;
            }
        }
        let got = sum / samples as f64;
        assert!((got - want).abs() < 0.01 * want, "{got} vs {want}");
        assert!(kept > samples / 2, "{kept}");
        // unaimed: the whole disk, every sample kept
        let (o, _, f) = beam(r).emit(&mut rng, &tg, false).unwrap();
        assert!((f.x - 2.0 * PI * r * r).abs() < 1e-12 && (o.x - cx).hypot(o.y) <= r);
        // a narrow beam samples its disk
        let (_, _, f) = beam(0.5).emit(&mut rng, &tg, true).unwrap();
        assert!((f.x - 2.0 * PI * 0.25).abs() < 1e-12);
    }

    #[test]
    fn spot_profile_and_direct_light() {
        let s = Light::Spot {
            position: [0.0, 0.0, 1.0],
            direction: [0.0, 0.0, -1.0],
            cone_deg: 30.0,
            falloff_deg: 10.0,
            intensity: [1.0; 3],
        };
        let mut rng = Rng::stream(1, crate::rng::Purpose::Camera, 0, 0);
        let (wi, dist, e) = s.illuminate(V3::ZERO, &mut rng).unwrap();
        assert_eq!((wi, dist, e.x), (V3::Z, 1.0, 1.0));
        // 25° off axis: halfway down the smoothstep
        let x = V3::new(25f64.to_radians().tan(), 0.0, 0.0);
        let (_, dist, e) = s.illuminate(x, &mut rng).unwrap();
        assert!((e.x * dist * dist - 0.5).abs() < 1e-9);
        assert!(s.illuminate(V3::new(1.0, 0.0, 0.0), &mut rng).is_none());
    }

    #[test]
    fn invalid_fields_are_named() {
        let cases = [
            (
                Light::Point {
                    position: [f64::NAN, 0.0, 0.0],
                    intensity: [1.0; 3],
                },
                "position",
            ),
            (
                Light::Point {
                    position: [0.0; 3],
                    intensity: [-1.0, 0.0, 0.0],
                },
                "intensity",
            ),
            (
                Light::Spot {
                    position: [0.0; 3],
                    direction: [0.0; 3],
                    cone_deg: 10.0,
                    falloff_deg: 1.0,
                    intensity: [1.0; 3],
                },
                "direction",
            ),
            (
                Light::Spot {
                    position: [0.0; 3],
                    direction: [0.0, 0.0, 1.0],
                    cone_deg: 100.0,
                    falloff_deg: 1.0,
                    intensity: [1.0; 3],
                },
                "cone",
            ),
            (
                Light::Spot {
                    position: [0.0; 3],
                    direction: [0.0, 0.0, 1.0],
                    cone_deg: 10.0,
                    falloff_deg: 11.0,
                    intensity: [1.0; 3],
                },
                "falloff",
            ),
            (
                Light::Directional {
                    direction: [0.0, 0.0, -1.0],
                    irradiance: [1.0; 3],
                    beam: Some(Beam {
                        center: [0.0; 3],
                        radius: 0.0,
                    }),
                },
                "beam_radius",
            ),
            (
                Light::Quad {
                    center: [0.0; 3],
                    u: [1.0, 0.0, 0.0],
                    v: [1.0, 0.0, 0.0],
                    radiance: [1.0; 3],
                },
                "v",
            ),
        ];
        for (l, f) in cases {
            assert_eq!(l.validate().unwrap_err().field, f);
        }
        let cam = Camera {
            position: [0.0; 3],
            look_at: [0.0, 0.0, 1.0],
            up: [0.0, 0.0, 1.0],
            fov_deg: 40.0,
        };
        assert_eq!(cam.validate().unwrap_err().field, "up");
        let cam = Camera {
            up: [0.0, 1.0, 0.0],
            fov_deg: 180.0,
            ..cam
        };
        assert_eq!(cam.validate().unwrap_err().field, "fov");
    }
}
