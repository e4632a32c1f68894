//! The scene: objects (shape + material), lights, camera, an object BVH; built-in scenes.

use crate::bvh::Bvh;
use crate::error::SppmError;
use crate::light::{Camera, Light, Targets};
use crate::material::Material;
use crate::math::{Aabb, V3, v3};
use crate::render::RenderOptions;
use crate::shape::{Prim, Shape};
use caustic_project::{RayCast, RayHit};

/// One surface of the scene with its material.
#[derive(Debug, Clone)]
pub struct Object {
    /// A name for messages (the TOML `name`, or `object N`).
    pub name: String,
    /// The geometry.
    pub shape: Shape,
    /// The material.
    pub material: Material,
}

impl Object {
    /// An object named `name`.
    pub fn new(name: impl Into<String>, shape: Shape, material: Material) -> Object {
        Object {
            name: name.into(),
            shape,
            material,
        }
    }
}

/// A renderable scene. Implements [`RayCast`] (nearest hit over all objects, the shading
/// normal as the hit's normal) so a photon editor can back-project onto it.
#[derive(Debug, Clone)]
pub struct Scene {
    camera: Camera,
    objects: Vec<Object>,
    lights: Vec<Light>,
    background: [f64; 3],
    options: RenderOptions,
    prims: Vec<Prim>,
    bvh: Bvh,
    unbounded: Vec<u32>,
    pub(crate) targets: Targets,
    /// Ray offset off surfaces (relative to the scene's size).
    pub(crate) eps: f64,
}

/// A hit in scene terms.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Hit {
    pub t: f64,
    pub p: V3,
    pub ng: V3,
    pub ns: V3,
    pub object: u32,
}

/// The names [`Scene::builtin`] knows.
pub const BUILTIN_SCENES: [&str; 3] = ["ring", "sphere", "glass"];

/// Where the `glass` scene's tumbler stands: just above the table (see [`Scene::builtin`]).
const TUMBLER_BASE: [f64; 3] = [0.0, 0.0, 1e-3];

impl Scene {
    /// A scene from its parts; checks every field.
    ///
    /// Errors: [`SppmError::Invalid`] naming the element and field.
    pub fn new(
        camera: Camera,
        objects: Vec<Object>,
        lights: Vec<Light>,
    ) -> Result<Scene, SppmError> {
        camera.validate().map_err(|error| SppmError::Invalid {
            element: "camera".into(),
            error,
        })?;
        for (i, o) in objects.iter().enumerate() {
            let element = format!("object {i} ({} \"{}\")", o.shape.kind(), o.name);
            o.shape.validate().map_err(|error| SppmError::Invalid {
                element: element.clone(),
                error,
            })?;
            o.material
                .validate()
                .map_err(|error| SppmError::Invalid { element, error })?;
        }
        for (i, l) in lights.iter().enumerate() {
            l.validate().map_err(|error| SppmError::Invalid {
                element: format!("light {i} ({})", l.kind()),
                error,
            })?;
        }
        let prims: Vec<Prim> = objects.iter().map(|o| Prim::compile(&o.shape)).collect();
        let mut boxes = Vec::new();
        let mut bounded = Vec::new();
        let mut unbounded = Vec::new();
        let mut all = Aabb::EMPTY;
        let mut spec = Aabb::EMPTY;
        for (i, p) in prims.iter().enumerate() {
            match p.bounds() {
                Some(b) => {
                    boxes.push(b);
                    bounded.push(i as u32);
                    all = all.union(b);
                    if objects[i].material.is_specular() {
                        spec = spec.union(b);
                    }
                }
                None => unbounded.push(i as u32),
            }
        }
        let mut bvh = Bvh::build(&boxes);
        for o in bvh.order.iter_mut() {
            *o = bounded[*o as usize];
        }
        if all.is_empty() {
            all = Aabb {
                min: V3::splat(-1.0),
                max: V3::splat(1.0),
            };
        }
        let sphere = |b: Aabb| (b.center(), 0.5 * (b.max - b.min).length(), b);
        let scene = sphere(all);
        let targets = Targets {
            aim: (!spec.is_empty()).then(|| sphere(spec)),
            scene,
        };
        // Relative to the scene's size alone, so that a scene scaled by any factor renders
        // the same (an absolute floor here once hid every caustic of a scene 10⁻¹⁷ across).
        let eps = if scene.1 > 0.0 { 1e-7 * scene.1 } else { 1e-10 };
        Ok(Scene {
            camera,
            objects,
            lights,
            background: [0.0; 3],
            options: RenderOptions::new(),
            prims,
            bvh,
            unbounded,
            targets,
            eps,
        })
    }

    /// Sets the radiance of rays that leave the scene (default black; it lights nothing).
    ///
    /// Errors: [`SppmError::Invalid`] (element `scene`, field `background`) unless every
    /// channel is finite and in [0, [`crate::MAX_EMISSION`]], as in a scene file; a NaN,
    /// negative or infinite background rendered NaN, negative or infinite pixels.
    pub fn with_background(mut self, background: [f64; 3]) -> Result<Scene, SppmError> {
        crate::check::emission("background", &background).map_err(|error| SppmError::Invalid {
            element: "scene".into(),
            error,
        })?;
        self.background = background;
        Ok(self)
    }
    /// Sets the scene's default render options (a scene file's `[render]` table).
    pub fn with_render_options(mut self, options: RenderOptions) -> Scene {
        self.options = options;
        self
    }
    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }
    /// The objects; an object's index is the `object` part of a [`crate::SourceId`].
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }
    /// The lights; a light's index is the `light` part of a [`crate::SourceId`].
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }
    /// The background radiance.
    pub fn background(&self) -> [f64; 3] {
        self.background
    }
    /// The scene's default render options (its `[render]` table, or a built-in scene's
    /// settings; [`RenderOptions::new`] otherwise).
    pub fn render_options(&self) -> &RenderOptions {
        &self.options
    }
    /// The bounding box `(min, max)` of all finite objects.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let b = self.targets.scene.2;
        (b.min.to_array(), b.max.to_array())
    }

    /// Warnings about surfaces that coincide: a flat face of a specular object lying in the
    /// plane of a diffuse plane, quad or disk, and on it. Such a face and the receiver are the
    /// same surface up to rounding, so a ray meets either first, and after the face the next
    /// hit is sought beyond the receiver: light leaving a glass through a base that rests
    /// exactly on a table, or a mirror lying exactly on it, partly misses the table. Lift the
    /// object by a small gap (the built-in `glass` scene uses 10⁻³). Checked: the triangles
    /// of dielectric meshes, the caps of dielectric rings, and specular planes, quads and
    /// disks. Opaque conductors standing on a receiver are fine and not reported.
    pub fn coincident_surfaces(&self) -> Vec<String> {
        let tol = 10.0 * self.eps;
        let name = |i: usize| {
            let o = &self.objects[i];
            format!("object {i} ({} \"{}\")", o.shape.kind(), o.name)
        };
        let mut out = Vec::new();
        for (j, r) in self.objects.iter().enumerate() {
            if r.material.is_specular() {
                continue;
            }
            let Some(recv) = FlatReceiver::of(&r.shape) else {
                continue;
            };
            for (i, o) in self.objects.iter().enumerate() {
                if i == j || !o.material.is_specular() {
                    continue;
                }
                let dielectric = matches!(o.material, Material::Dielectric { .. });
                if flat_faces(&o.shape, dielectric).any(|f| recv.holds(&f, tol)) {
                    out.push(format!(
                        "{} has a flat face on {}: light crossing that face may miss the \
                         receiver (the two surfaces coincide); lift it by a small gap, e.g. 0.001",
                        name(i),
                        name(j)
                    ));
                }
            }
        }
        out
    }

    /// Nearest hit with `t_min < t < tmax`.
    #[inline]
    pub(crate) fn hit(&self, o: V3, d: V3, t_min: f64, tmax: f64) -> Option<Hit> {
        let mut best = tmax;
        let mut found: Option<(crate::shape::SurfHit, u32)> = None;
        for &i in &self.unbounded {
            if let Some(h) = self.prims[i as usize].intersect(o, d, t_min, best) {
                best = h.t;
                found = Some((h, i));
            }
        }
        let prims = &self.prims;
        self.bvh.traverse(o, d, &mut best, |i, tmax| {
            if let Some(h) = prims[i as usize].intersect(o, d, t_min, *tmax) {
                *tmax = h.t;
                found = Some((h, i));
            }
        });
        let (h, i) = found?;
        Some(Hit {
            t: h.t,
            p: o + d * h.t,
            ng: h.ng,
            ns: h.ns,
            object: i,
        })
    }

    #[inline]
    pub(crate) fn material(&self, object: u32) -> &Material {
        &self.objects[object as usize].material
    }

    /// Looks a built-in scene up by name (see [`BUILTIN_SCENES`]):
    /// - `ring`: a copper ring on a table under a directional light 13° above the table, the
    ///   coffee-cup (nephroid) caustic inside it (paper Fig. 10);
    /// - `sphere`: a glass ball on a table lit by a warm and a cool point light, two separate
    ///   caustics with distinct source ids (Fig. 5);
    /// - `glass`: a tumbler on a table under a spot light, its caustic on the table (Fig. 1).
    pub fn builtin(name: &str) -> Result<Scene, SppmError> {
        let table = |half: f64, albedo: f64| {
            Object::new(
                "table",
                Shape::Quad {
                    center: [0.0; 3],
                    u: [half, 0.0, 0.0],
                    v: [0.0, half, 0.0],
                },
                Material::diffuse(albedo),
            )
        };
        let opts = RenderOptions::new()
            .size(256, 256)
            .iterations(16)
            .photons(250_000);
        match name {
            "ring" => {
                let elev = 13f64.to_radians();
                Scene::new(
                    Camera {
                        position: [-0.2, -2.3, 3.0],
                        look_at: [0.15, 0.05, 0.0],
                        up: [0.0, 0.0, 1.0],
                        fov_deg: 45.0,
                    },
                    vec![
                        table(4.0, 0.75),
                        Object::new(
                            "copper ring",
                            Shape::Ring {
                                base: [0.0; 3],
                                axis: [0.0, 0.0, 1.0],
                                inner_radius: 1.0,
                                outer_radius: 1.06,
                                height: 0.35,
                            },
                            Material::copper(),
                        ),
                    ],
                    vec![Light::Directional {
                        direction: [elev.cos(), 0.0, -elev.sin()],
                        irradiance: [3.0; 3],
                        beam: None,
                    }],
                )
                .map(|s| s.with_render_options(opts.photons(200_000)))
            }
            "sphere" => Scene::new(
                Camera {
                    position: [0.0, -3.2, 2.4],
                    look_at: [0.0, 0.0, 0.25],
                    up: [0.0, 0.0, 1.0],
                    fov_deg: 40.0,
                },
                vec![
                    table(3.0, 0.8),
                    Object::new(
                        "glass ball",
                        Shape::Sphere {
                            center: [0.0, 0.0, 0.5],
                            radius: 0.5,
                        },
                        Material::glass(1.5),
                    ),
                ],
                vec![
                    Light::Point {
                        position: [-1.3, -0.4, 2.2],
                        intensity: [6.0, 4.5, 3.0],
                    },
                    Light::Point {
                        position: [1.4, 0.3, 2.4],
                        intensity: [3.0, 4.5, 7.0],
                    },
                ],
            )
            .map(|s| s.with_render_options(opts)),
            "glass" => {
                // The glass stands 10⁻³ above the table. With its base in the table's plane
                // the two surfaces coincide: a ray leaving through the base meets either first
                // (rounding decides), and when it meets the base first the next hit is sought
                // beyond the table. Light through the bottom was lost that way, and a blend
                // dropped the photons it moved under the glass (11 % at t = 1 with text).
                let tumbler =
                    Shape::tumbler(TUMBLER_BASE, 0.35, 0.9, 0.03, 0.12, 96).map_err(|error| {
                        SppmError::Invalid {
                            element: "tumbler".into(),
                            error,
                        }
                    })?;
                let light_pos = [-1.9, -0.7, 2.1];
                let aim = [0.0, 0.0, 0.35];
                Scene::new(
                    Camera {
                        position: [1.3, -2.6, 1.9],
                        look_at: [0.35, 0.15, 0.3],
                        up: [0.0, 0.0, 1.0],
                        fov_deg: 42.0,
                    },
                    vec![
                        table(3.0, 0.8),
                        Object::new(
                            "tumbler",
                            tumbler,
                            Material::Dielectric {
                                ior: 1.5,
                                absorption: [0.05, 0.1, 0.3],
                            },
                        ),
                    ],
                    vec![Light::Spot {
                        position: light_pos,
                        direction: std::array::from_fn(|k| aim[k] - light_pos[k]),
                        cone_deg: 22.0,
                        falloff_deg: 6.0,
                        intensity: [30.0; 3],
                    }],
                )
                // light is trapped in the thin walls: fewer photons keep it a few seconds
                .map(|s| s.with_render_options(opts.photons(100_000)))
            }
            _ => Err(SppmError::UnknownScene {
                name: name.to_string(),
                known: BUILTIN_SCENES.to_vec(),
            }),
        }
    }

    /// A built-in scene by name, or else a scene file (`.toml`) at that path.
    pub fn load(name_or_path: &str) -> Result<Scene, SppmError> {
        if BUILTIN_SCENES.contains(&name_or_path) {
            Scene::builtin(name_or_path)
        } else {
            Scene::from_file(name_or_path)
        }
    }
}

impl RayCast for Scene {
    fn cast(&self, origin: [f64; 3], direction: [f64; 3], t_min: f64) -> Option<RayHit> {
        let h = self.hit(v3(origin), v3(direction), t_min, f64::INFINITY)?;
        Some(RayHit {
            t: h.t,
            point: h.p.to_array(),
            normal: h.ns.to_array(),
        })
    }
}

impl Scene {
    /// The scene's photon receivers as a [`RayCast`]: the first *diffuse* surface along a
    /// ray, passing through mirrors, conductors and dielectrics. Photons are only stored and
    /// gathered on diffuse surfaces, so this is what a photon editor's back projection must
    /// hit: a ray from ō (the mean last-bounce origin, often on or inside the glass that made
    /// the caustic) would otherwise stop on that glass, where the photon would be invisible.
    pub fn receivers(&self) -> Receivers<'_> {
        Receivers(self)
    }
}

/// The diffuse surfaces of a [`Scene`] as a [`RayCast`] (see [`Scene::receivers`]).
#[derive(Debug, Clone, Copy)]
pub struct Receivers<'a>(pub &'a Scene);

impl RayCast for Receivers<'_> {
    fn cast(&self, origin: [f64; 3], direction: [f64; 3], t_min: f64) -> Option<RayHit> {
        let scene = self.0;
        let (o, d) = (v3(origin), v3(direction));
        let mut t0 = t_min;
        // a ray crosses each closed specular surface at most a few times; the bound only
        // guards against degenerate geometry
        for _ in 0..64 {
            let h = scene.hit(o, d, t0, f64::INFINITY)?;
            if !scene.material(h.object).is_specular() {
                return Some(RayHit {
                    t: h.t,
                    point: h.p.to_array(),
                    normal: h.ns.to_array(),
                });
            }
            t0 = h.t + scene.eps.max(h.t * 1e-9);
        }
        None
    }
}

/// A flat receiver: a point, its unit normal, and its extent.
struct FlatReceiver {
    c: V3,
    n: V3,
    /// Quad half-axes, or a disk's radius (`None` for an infinite plane).
    extent: Option<Extent>,
}

enum Extent {
    Quad(V3, V3),
    Disk(f64),
}

impl FlatReceiver {
    fn of(shape: &Shape) -> Option<FlatReceiver> {
        match *shape {
            Shape::Plane { point, normal } => Some(FlatReceiver {
                c: v3(point),
                n: v3(normal).normalize(),
                extent: None,
            }),
            Shape::Quad { center, u, v } => Some(FlatReceiver {
                c: v3(center),
                n: v3(u).cross(v3(v)).normalize(),
                extent: Some(Extent::Quad(v3(u), v3(v))),
            }),
            Shape::Disk {
                center,
                normal,
                radius,
            } => Some(FlatReceiver {
                c: v3(center),
                n: v3(normal).normalize(),
                extent: Some(Extent::Disk(radius)),
            }),
            _ => None,
        }
    }

    /// Whether the face (its corners) lies in the receiver's plane, facing along its normal
    /// either way, and its centroid on the receiver.
    fn holds(&self, face: &[V3], tol: f64) -> bool {
        if face.iter().any(|p| self.n.dot(*p - self.c).abs() > tol) {
            return false;
        }
        let mid = face.iter().fold(V3::ZERO, |a, p| a + *p) / face.len() as f64;
        let d = mid - self.c;
        match &self.extent {
            None => true,
            Some(Extent::Quad(u, v)) => {
                d.dot(*u).abs() <= u.length_squared() * (1.0 + 1e-9)
                    && d.dot(*v).abs() <= v.length_squared() * (1.0 + 1e-9)
            }
            Some(Extent::Disk(r)) => (d - self.n * self.n.dot(d)).length() <= r * (1.0 + 1e-9),
        }
    }
}

/// The flat faces of a shape as point lists whose centroid is the face's centre: every
/// triangle of a mesh and the caps of a ring when `solid` (light passes through it), and a
/// plane, quad or disk itself.
fn flat_faces(shape: &Shape, solid: bool) -> Box<dyn Iterator<Item = Vec<V3>> + '_> {
    match shape {
        Shape::Mesh(m) if solid => Box::new(
            m.indices()
                .iter()
                .map(|t| t.iter().map(|&k| v3(m.positions()[k as usize])).collect()),
        ),
        Shape::Ring {
            base,
            axis,
            inner_radius,
            outer_radius,
            height,
        } if solid => {
            let a = v3(*axis).normalize();
            let (e1, e2) = crate::math::basis(a);
            let (b, rm) = (v3(*base), 0.5 * (inner_radius + outer_radius));
            Box::new(
                [0.0, *height]
                    .into_iter()
                    .map(move |h| around(b + a * h, e1, e2, rm)),
            )
        }
        Shape::Quad { center, u, v } => {
            let (c, u, v) = (v3(*center), v3(*u), v3(*v));
            Box::new(std::iter::once(vec![
                c + u + v,
                c + u - v,
                c - u - v,
                c - u + v,
            ]))
        }
        Shape::Disk {
            center,
            normal,
            radius,
        } => {
            let (c, n) = (v3(*center), v3(*normal).normalize());
            let (e1, e2) = crate::math::basis(n);
            Box::new(std::iter::once(around(c, e1, e2, *radius)))
        }
        Shape::Plane { point, normal } => {
            let (c, n) = (v3(*point), v3(*normal).normalize());
            let (e1, e2) = crate::math::basis(n);
            Box::new(std::iter::once(around(c, e1, e2, 1.0)))
        }
        _ => Box::new(std::iter::empty()),
    }
}

/// Four points at distance `r` from `c` along ±e1 and ±e2 (in-plane unit vectors): a round
/// or unbounded flat face, with `c` as its centroid.
fn around(c: V3, e1: V3, e2: V3, r: f64) -> Vec<V3> {
    vec![c + e1 * r, c - e1 * r, c + e2 * r, c - e2 * r]
}
