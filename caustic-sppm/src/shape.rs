//! Analytic surfaces and meshes, and their ray intersection.

use crate::error::FieldError;
use crate::math::{Aabb, V3, basis, v3};
use crate::mesh::TriangleMesh;
use std::sync::Arc;

/// A surface of the scene. Closed solids (sphere, ring, closed meshes, solids of revolution)
/// have outward normals, which dielectrics need; planes, quads, disks and open cylinders
/// are two-sided sheets.
#[derive(Debug, Clone)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Center.
        center: [f64; 3],
        /// Radius (> 0).
        radius: f64,
    },
    /// An infinite plane (its normal is the reported orientation).
    Plane {
        /// A point on the plane.
        point: [f64; 3],
        /// The normal (non-zero; normalized when compiled).
        normal: [f64; 3],
    },
    /// A parallelogram `center + α·u + β·v`, |α|, |β| ≤ 1; normal `u × v`.
    Quad {
        /// Center.
        center: [f64; 3],
        /// First half edge.
        u: [f64; 3],
        /// Second half edge (not parallel to `u`).
        v: [f64; 3],
    },
    /// A flat disk.
    Disk {
        /// Center.
        center: [f64; 3],
        /// Normal (non-zero).
        normal: [f64; 3],
        /// Radius (> 0).
        radius: f64,
    },
    /// An open cylinder wall (no caps) from `base` along `axis` for `height`; normals point
    /// away from the axis.
    Cylinder {
        /// Center of the bottom circle.
        base: [f64; 3],
        /// Axis direction (non-zero; normalized when compiled).
        axis: [f64; 3],
        /// Radius (> 0).
        radius: f64,
        /// Height (> 0).
        height: f64,
    },
    /// A ring (a thick tube): inner and outer cylinder walls joined by flat annular caps at
    /// both ends, a closed solid. The inner wall of a metal ring makes the coffee-cup
    /// caustic.
    Ring {
        /// Center of the bottom annulus.
        base: [f64; 3],
        /// Axis direction (non-zero).
        axis: [f64; 3],
        /// Inner wall radius (> 0).
        inner_radius: f64,
        /// Outer wall radius (> `inner_radius`).
        outer_radius: f64,
        /// Height (> 0).
        height: f64,
    },
    /// A triangle mesh (shared, so scenes can instance one mesh cheaply).
    Mesh(Arc<TriangleMesh>),
}

impl Shape {
    /// The kind's name as in the scene format (`"sphere"`, `"ring"`, …); a mesh made by
    /// [`TriangleMesh::revolve`] or [`Shape::tumbler`] is a `"revolution"` or a `"tumbler"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Plane { .. } => "plane",
            Shape::Quad { .. } => "quad",
            Shape::Disk { .. } => "disk",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Ring { .. } => "ring",
            Shape::Mesh(m) => m.kind(),
        }
    }

    /// A tumbler glass standing on `base` (z up): outer wall of `radius`, walls `wall` thick,
    /// a solid bottom `bottom` thick and a rounded rim, revolved with `segments` steps
    /// (3 ..= [`crate::MAX_SEGMENTS`]).
    ///
    /// To stand it on a table, put `base` a little above the table's plane (the built-in
    /// `glass` scene uses 10⁻³). In the plane, base and table coincide: a ray leaving through
    /// the base meets either first as rounding decides, and after the base its next hit is
    /// sought beyond the table, so part of the light through the bottom (and of a photon
    /// editor's back projection onto the table under the glass) is lost.
    /// [`Scene::coincident_surfaces`](crate::Scene::coincident_surfaces) reports such faces
    /// (`caustic render` prints them as warnings).
    pub fn tumbler(
        base: [f64; 3],
        radius: f64,
        height: f64,
        wall: f64,
        bottom: f64,
        segments: usize,
    ) -> Result<Shape, FieldError> {
        for (name, v) in [
            ("radius", radius),
            ("height", height),
            ("wall", wall),
            ("bottom", bottom),
        ] {
            crate::check::length(name, v)?;
        }
        crate::check::position("base", &base)?;
        if wall >= radius {
            return Err(FieldError::new("wall", "must be < radius"));
        }
        if bottom + wall >= height {
            return Err(FieldError::new("bottom", "must be < height - wall"));
        }
        let mut profile = vec![[0.0, 0.0], [radius - 0.5 * wall, 0.0]];
        // rounded outer foot, straight outer wall, semicircular rim, inner wall, bottom
        let foot = 6;
        for k in 1..=foot {
            let a =
                -std::f64::consts::FRAC_PI_2 + std::f64::consts::FRAC_PI_2 * k as f64 / foot as f64;
            profile.push([
                radius - 0.5 * wall + 0.5 * wall * a.cos(),
                0.5 * wall + 0.5 * wall * a.sin(),
            ]);
        }
        let rc = radius - 0.5 * wall;
        let rim = 10;
        for k in 0..=rim {
            let a = std::f64::consts::PI * k as f64 / rim as f64;
            profile.push([
                rc + 0.5 * wall * a.cos(),
                height - 0.5 * wall + 0.5 * wall * a.sin(),
            ]);
        }
        profile.push([radius - wall, bottom]);
        profile.push([0.0, bottom]);
        let mesh = TriangleMesh::revolve(&profile, segments)?;
        let b = v3(base);
        let moved = mesh.transformed(|p| p + b, |n| n)?.with_kind("tumbler");
        Ok(Shape::Mesh(Arc::new(moved)))
    }

    /// Checks the fields: finite, within the ranges of [`crate::MAX_COORDINATE`] and
    /// [`crate::MIN_LENGTH`], positive radii, non-degenerate directions.
    pub fn validate(&self) -> Result<(), FieldError> {
        use crate::check::{length, position, vector};
        match self {
            Shape::Sphere { center, radius } => {
                position("center", center)?;
                length("radius", *radius)
            }
            Shape::Plane { point, normal } => {
                position("point", point)?;
                vector("normal", normal)
            }
            Shape::Quad { center, u, v } => {
                position("center", center)?;
                vector("u", u)?;
                vector("v", v)?;
                let (u, v) = (v3(*u), v3(*v));
                if u.cross(v).length() <= 1e-12 * u.length() * v.length() {
                    return Err(FieldError::new("v", "must not be parallel to u"));
                }
                Ok(())
            }
            Shape::Disk {
                center,
                normal,
                radius,
            } => {
                position("center", center)?;
                vector("normal", normal)?;
                length("radius", *radius)
            }
            Shape::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                position("base", base)?;
                vector("axis", axis)?;
                length("radius", *radius)?;
                length("height", *height)
            }
            Shape::Ring {
                base,
                axis,
                inner_radius,
                outer_radius,
                height,
            } => {
                position("base", base)?;
                vector("axis", axis)?;
                length("inner_radius", *inner_radius)?;
                length("outer_radius", *outer_radius)?;
                if outer_radius <= inner_radius {
                    return Err(FieldError::new("outer_radius", "must be > inner_radius"));
                }
                length("height", *height)
            }
            Shape::Mesh(_) => Ok(()),
        }
    }
}

/// A surface hit in the renderer's terms.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SurfHit {
    pub t: f64,
    /// Geometric normal (the surface's orientation).
    pub ng: V3,
    /// Shading normal (same side as `ng`).
    pub ns: V3,
}

/// A shape compiled for intersection (unit vectors, local frames).
#[derive(Debug, Clone)]
pub(crate) enum Prim {
    Sphere {
        c: V3,
        r: f64,
    },
    Plane {
        p: V3,
        n: V3,
    },
    Quad {
        c: V3,
        n: V3,
        du: V3,
        dv: V3,
        u: V3,
        v: V3,
    },
    Disk {
        c: V3,
        n: V3,
        r2: f64,
    },
    /// A tube: walls at `ri` (when > 0, normal inwards) and `ro`; caps when `caps`.
    Tube {
        b: V3,
        a: V3,
        e1: V3,
        e2: V3,
        ri: f64,
        ro: f64,
        h: f64,
        caps: bool,
    },
    Mesh(Arc<TriangleMesh>),
}

impl Prim {
    pub fn compile(s: &Shape) -> Prim {
        match s {
            Shape::Sphere { center, radius } => Prim::Sphere {
                c: v3(*center),
                r: *radius,
            },
            Shape::Plane { point, normal } => Prim::Plane {
                p: v3(*point),
                n: v3(*normal).normalize(),
            },
            Shape::Quad { center, u, v } => {
                let (u, v) = (v3(*u), v3(*v));
                let n = u.cross(v);
                let nn = n.length_squared();
                Prim::Quad {
                    c: v3(*center),
                    n: n / nn.sqrt(),
                    du: v.cross(n) / nn,
                    dv: n.cross(u) / nn,
                    u,
                    v,
                }
            }
            Shape::Disk {
                center,
                normal,
                radius,
            } => Prim::Disk {
                c: v3(*center),
                n: v3(*normal).normalize(),
                r2: radius * radius,
            },
            Shape::Cylinder {
                base,
                axis,
                radius,
                height,
            } => {
                let a = v3(*axis).normalize();
                let (e1, e2) = basis(a);
                Prim::Tube {
                    b: v3(*base),
                    a,
                    e1,
                    e2,
                    ri: 0.0,
                    ro: *radius,
                    h: *height,
                    caps: false,
                }
            }
            Shape::Ring {
                base,
                axis,
                inner_radius,
                outer_radius,
                height,
            } => {
                let a = v3(*axis).normalize();
                let (e1, e2) = basis(a);
                Prim::Tube {
                    b: v3(*base),
                    a,
                    e1,
                    e2,
                    ri: *inner_radius,
                    ro: *outer_radius,
                    h: *height,
                    caps: true,
                }
            }
            Shape::Mesh(m) => Prim::Mesh(m.clone()),
        }
    }

    /// Bounding box; `None` for unbounded shapes (planes).
    pub fn bounds(&self) -> Option<Aabb> {
        Some(match self {
            Prim::Sphere { c, r } => Aabb {
                min: *c - V3::splat(*r),
                max: *c + V3::splat(*r),
            },
            Prim::Plane { .. } => return None,
            Prim::Quad { c, u, v, .. } => {
                let (u, v) = (*u, *v);
                let mut b = Aabb::EMPTY;
                for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    b.grow(*c + s * u + t * v);
                }
                b
            }
            Prim::Disk { c, n, r2 } => {
                let r = r2.sqrt();
                let e = V3::new(
                    (1.0 - n.x * n.x).max(0.0).sqrt(),
                    (1.0 - n.y * n.y).max(0.0).sqrt(),
                    (1.0 - n.z * n.z).max(0.0).sqrt(),
                ) * r;
                Aabb {
                    min: *c - e,
                    max: *c + e,
                }
            }
            Prim::Tube { b, a, ro, h, .. } => {
                let e = V3::new(
                    (1.0 - a.x * a.x).max(0.0).sqrt(),
                    (1.0 - a.y * a.y).max(0.0).sqrt(),
                    (1.0 - a.z * a.z).max(0.0).sqrt(),
                ) * *ro;
                let top = *b + *a * *h;
                Aabb {
                    min: b.min(top) - e,
                    max: b.max(top) + e,
                }
            }
            Prim::Mesh(m) => m.aabb(),
        })
    }

    /// Nearest hit with `t_min < t < tmax`.
    #[inline]
    pub fn intersect(&self, o: V3, d: V3, t_min: f64, tmax: f64) -> Option<SurfHit> {
        match self {
            Prim::Sphere { c, r } => {
                let oc = o - *c;
                let b = oc.dot(d);
                let perp = oc - d * b;
                let pl = perp.length();
                let disc = (r - pl) * (r + pl);
                if disc.is_nan() || disc < 0.0 {
                    return None;
                }
                let cc = oc.length_squared() - r * r;
                let sq = disc.sqrt();
                let q = if b > 0.0 { -b - sq } else { -b + sq };
                let (mut t0, mut t1) = (q, if q != 0.0 { cc / q } else { 0.0 });
                if t0 > t1 {
                    std::mem::swap(&mut t0, &mut t1);
                }
                let t = if t0 > t_min {
                    t0
                } else if t1 > t_min {
                    t1
                } else {
                    return None;
                };
                if t >= tmax {
                    return None;
                }
                let n = (o + d * t - *c) / *r;
                Some(SurfHit { t, ng: n, ns: n })
            }
            Prim::Plane { p, n } => {
                let t = n.dot(*p - o) / n.dot(d);
                (t > t_min && t < tmax).then_some(SurfHit { t, ng: *n, ns: *n })
            }
            Prim::Quad { c, n, du, dv, .. } => {
                let t = n.dot(*c - o) / n.dot(d);
                if !(t > t_min && t < tmax) {
                    return None;
                }
                let r = o + d * t - *c;
                (r.dot(*du).abs() <= 1.0 && r.dot(*dv).abs() <= 1.0).then_some(SurfHit {
                    t,
                    ng: *n,
                    ns: *n,
                })
            }
            Prim::Disk { c, n, r2 } => {
                let t = n.dot(*c - o) / n.dot(d);
                if !(t > t_min && t < tmax) {
                    return None;
                }
                let r = o + d * t - *c;
                (r.length_squared() <= *r2).then_some(SurfHit { t, ng: *n, ns: *n })
            }
            Prim::Tube {
                b,
                a,
                e1,
                e2,
                ri,
                ro,
                h,
                caps,
            } => {
                // local frame: x, y across the axis, z along it
                let rel = o - *b;
                let (ox, oy, oz) = (rel.dot(*e1), rel.dot(*e2), rel.dot(*a));
                let (dx, dy, dz) = (d.dot(*e1), d.dot(*e2), d.dot(*a));
                let mut best = tmax;
                let mut hit: Option<(V3, f64)> = None; // (local normal, t)
                let aa = dx * dx + dy * dy;
                let bb = ox * dx + oy * dy;
                let oo = ox * ox + oy * oy;
                for (r, sign) in [(*ro, 1.0), (*ri, -1.0)] {
                    if r <= 0.0 || aa <= 0.0 {
                        continue;
                    }
                    let disc = bb * bb - aa * (oo - r * r);
                    if disc < 0.0 {
                        continue;
                    }
                    let sq = disc.sqrt();
                    let q = if bb > 0.0 { -bb - sq } else { -bb + sq };
                    let (t0, t1) = (q / aa, if q != 0.0 { (oo - r * r) / q } else { 0.0 });
                    for t in [t0.min(t1), t0.max(t1)] {
                        if t > t_min && t < best {
                            let z = oz + t * dz;
                            if (0.0..=*h).contains(&z) {
                                let (x, y) = (ox + t * dx, oy + t * dy);
                                best = t;
                                hit = Some((V3::new(x, y, 0.0) * (sign / r), t));
                                break;
                            }
                        }
                    }
                }
                if *caps && dz != 0.0 {
                    for (z, nz) in [(0.0, -1.0), (*h, 1.0)] {
                        let t = (z - oz) / dz;
                        if t > t_min && t < best {
                            let (x, y) = (ox + t * dx, oy + t * dy);
                            let rr = x * x + y * y;
                            if rr >= ri * ri && rr <= ro * ro {
                                best = t;
                                hit = Some((V3::new(0.0, 0.0, nz), t));
                            }
                        }
                    }
                }
                let (nl, t) = hit?;
                let n = *e1 * nl.x + *e2 * nl.y + *a * nl.z;
                Some(SurfHit { t, ng: n, ns: n })
            }
            Prim::Mesh(m) => m.intersect(o, d, t_min, tmax).map(|h| SurfHit {
                t: h.t,
                ng: h.ng,
                ns: h.ns,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit(s: &Shape, o: [f64; 3], d: [f64; 3]) -> Option<SurfHit> {
        s.validate().unwrap();
        Prim::compile(s).intersect(v3(o), v3(d).normalize(), 0.0, f64::INFINITY)
    }

    #[test]
    fn ring_walls_and_caps() {
        let ring = Shape::Ring {
            base: [0.0, 0.0, 0.0],
            axis: [0.0, 0.0, 2.0],
            inner_radius: 1.0,
            outer_radius: 1.2,
            height: 0.5,
        };
        // from outside along x at mid height: the outer wall, normal outwards
        let h = hit(&ring, [-3.0, 0.0, 0.25], [1.0, 0.0, 0.0]).unwrap();
        assert!((h.t - 1.8).abs() < 1e-12 && (h.ng.x + 1.0).abs() < 1e-12);
        // from the axis outwards: the inner wall, normal towards the axis
        let h = hit(&ring, [0.0, 0.0, 0.25], [1.0, 0.0, 0.0]).unwrap();
        assert!((h.t - 1.0).abs() < 1e-12 && (h.ng.x + 1.0).abs() < 1e-12);
        // from above onto the annulus: the top cap
        let h = hit(&ring, [1.1, 0.0, 2.0], [0.0, 0.0, -1.0]).unwrap();
        assert!((h.t - 1.5).abs() < 1e-12 && (h.ng.z - 1.0).abs() < 1e-12);
        // from above through the hole: nothing
        assert!(hit(&ring, [0.5, 0.0, 2.0], [0.0, 0.0, -1.0]).is_none());
        // above the ring: nothing
        assert!(hit(&ring, [-3.0, 0.0, 0.6], [1.0, 0.0, 0.0]).is_none());
        // the box contains the ring
        let b = Prim::compile(&ring).bounds().unwrap();
        assert!((b.max.x - 1.2).abs() < 1e-12 && (b.max.z - 0.5).abs() < 1e-12);
    }

    #[test]
    fn open_cylinder_is_two_sided() {
        let c = Shape::Cylinder {
            base: [0.0, 0.0, -1.0],
            axis: [0.0, 0.0, 1.0],
            radius: 1.0,
            height: 2.0,
        };
        let h = hit(&c, [-3.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
        assert!((h.t - 2.0).abs() < 1e-12 && h.ng.x < -0.99);
        let h = hit(&c, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap();
        assert!((h.t - 1.0).abs() < 1e-12 && h.ng.y > 0.99);
        // along the axis: no caps
        assert!(hit(&c, [0.0, 0.0, -3.0], [0.0, 0.0, 1.0]).is_none());
    }

    /// Analytic quad/disk/plane/sphere agree with caustic-project's receivers (oracle).
    #[test]
    fn flat_shapes_and_sphere_match_caustic_project() {
        use caustic_project::RayCast;
        let q = Shape::Quad {
            center: [0.2, 0.1, 0.0],
            u: [1.0, 0.2, 0.0],
            v: [0.0, 0.7, 0.3],
        };
        let qp =
            caustic_project::Quad::new([0.2, 0.1, 0.0], [1.0, 0.2, 0.0], [0.0, 0.7, 0.3]).unwrap();
        let d = Shape::Disk {
            center: [0.0, 0.0, 0.5],
            normal: [0.1, 0.0, 1.0],
            radius: 0.8,
        };
        let dp = caustic_project::Disk::new([0.0, 0.0, 0.5], [0.1, 0.0, 1.0], 0.8).unwrap();
        let s = Shape::Sphere {
            center: [0.1, 0.0, 0.2],
            radius: 0.6,
        };
        let sp = caustic_project::Sphere::new([0.1, 0.0, 0.2], 0.6).unwrap();
        for k in 0..500 {
            let a = k as f64 * 0.731;
            let o = [2.0 * a.cos(), 2.0 * a.sin(), 2.0 + (3.0 * a).sin()];
            let t = [1.2 * (1.7 * a).cos(), 1.2 * (2.3 * a).sin(), 0.3 * a.cos()];
            let dir = (v3(t) - v3(o)).normalize().to_array();
            for (mine, theirs) in [
                (hit(&q, o, dir), qp.cast(o, dir, 0.0)),
                (hit(&d, o, dir), dp.cast(o, dir, 0.0)),
                (hit(&s, o, dir), sp.cast(o, dir, 0.0)),
            ] {
                match (mine, theirs) {
                    (Some(a), Some(b)) => {
                        assert!((a.t - b.t).abs() < 1e-12);
                        assert!((a.ng - v3(b.normal)).length() < 1e-12);
                    }
                    (None, None) => {}
                    other => panic!("{other:?}"),
                }
            }
        }
    }

    #[test]
    fn invalid_fields_are_named() {
        let bad = [
            (
                Shape::Sphere {
                    center: [0.0; 3],
                    radius: 0.0,
                },
                "radius",
            ),
            (
                Shape::Plane {
                    point: [0.0; 3],
                    normal: [0.0; 3],
                },
                "normal",
            ),
            (
                Shape::Quad {
                    center: [0.0; 3],
                    u: [1.0, 0.0, 0.0],
                    v: [2.0, 0.0, 0.0],
                },
                "v",
            ),
            (
                Shape::Disk {
                    center: [f64::NAN, 0.0, 0.0],
                    normal: [0.0, 0.0, 1.0],
                    radius: 1.0,
                },
                "center",
            ),
            (
                Shape::Cylinder {
                    base: [0.0; 3],
                    axis: [0.0, 0.0, 1.0],
                    radius: 1.0,
                    height: -1.0,
                },
                "height",
            ),
            (
                Shape::Ring {
                    base: [0.0; 3],
                    axis: [0.0, 0.0, 1.0],
                    inner_radius: 1.0,
                    outer_radius: 0.9,
                    height: 1.0,
                },
                "outer_radius",
            ),
        ];
        for (s, field) in bad {
            assert_eq!(s.validate().unwrap_err().field, field, "{s:?}");
        }
        assert_eq!(
            Shape::tumbler([0.0; 3], 0.3, 1.0, 0.4, 0.1, 32)
                .unwrap_err()
                .field,
            "wall"
        );
        assert_eq!(
            Shape::tumbler([0.0; 3], 0.3, 1.0, 0.05, 0.99, 32)
                .unwrap_err()
                .field,
            "bottom"
        );
    }

    /// The tumbler is watertight along vertical rays: every ray through it crosses an even
    /// number of surfaces.
    #[test]
    fn tumbler_is_closed() {
        let Shape::Mesh(m) = Shape::tumbler([0.0; 3], 0.4, 1.0, 0.04, 0.15, 48).unwrap() else {
            panic!()
        };
        for k in 0..300 {
            let a = k as f64 * 2.399;
            let r = 0.39 * (k as f64 / 300.0).sqrt();
            let mut o = V3::new(r * a.cos(), r * a.sin(), 2.0);
            let d = V3::new(0.0, 0.0, -1.0);
            let mut n = 0;
            while let Some(h) = m.intersect(o, d, 1e-9, f64::INFINITY) {
                o += d * h.t;
                n += 1;
                assert!(n < 20);
            }
            assert_eq!(n % 2, 0, "ray {k} at r = {r} crossed {n} surfaces");
        }
    }
}
