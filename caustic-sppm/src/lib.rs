//! # caustic-sppm
//!
//! The renderer of the caustic toolkit: stochastic progressive photon mapping (SPPM) with
//! caustic-photon tagging and a per-iteration photon-editing hook, after Günther et al.,
//! "Stylized Caustics: Progressive Rendering of Animated Caustics" (CGF 2016), **§6–7**
//! (DESIGN.md §2 "SPPM").
//!
//! Each iteration
//! 1. **camera pass**: one jittered ray per pixel follows mirrors and glass (Fresnel
//!    reflection/refraction chosen stochastically) to its first diffuse hit, the *visible
//!    point*; direct light there is exact ray casting (one shadow ray per light; one sample
//!    per iteration for area lights);
//! 2. **photon pass**: photons leave the lights aimed at the specular objects' bounding
//!    sphere (weighted by the solid angle or area sampled, so nothing is biased); a photon
//!    whose path is `L S⁺ D` (at least one mirror/metal/glass bounce, then a diffuse hit) is
//!    a caustic [`Photon`] with position, normal, incoming direction, RGB flux and last ray
//!    origin, in a group keyed by its [`SourceId`] = (light, last specular object);
//! 3. **editing**: the groups and the scene (as `&dyn RayCast`) go to a [`PhotonEditor`],
//!    which may move photons, change their flux or drop them ([`NoEdit`] changes nothing);
//! 4. **splatting**: the radiance estimate (Eq. 5) with the disk kernel 1/(πr²) over a hashed
//!    grid of photons, one global radius shrinking as r_{k+1} = r_k·sqrt((k+α)/(k+1)),
//!    α = 2/3 (Knaus & Zwicker 2011);
//!
//! and the image is the mean of the per-iteration estimates (Eq. 6). Optional indirect
//! photons (paths with an earlier diffuse bounce) complete global illumination; they are off
//! by default. Every pixel's and photon's random stream is a hash of (seed, iteration,
//! index) and work is split into fixed chunks, so the same seed gives the same bits on any
//! number of threads. An animation renders F frames with the **same** photons in every frame
//! (iteration k of each frame reuses the streams of iteration k), so frames differ only by
//! what the editor does with the frame's `t`.
//!
//! Entry points: [`render`] (all frames, a progress callback, per-frame [`FrameStats`]),
//! [`Renderer`] (one iteration at a time), [`trace_caustics`] (one photon pass), the
//! scene ([`Scene::builtin`], [`Scene::from_file`], [`Scene::new`]), outputs
//! ([`Image::write_exr`], [`Image::write_png`], [`write_gif`]).
//!
//! ```
//! use caustic_sppm::{render, NoEdit, RenderOptions, Scene};
//! let scene = Scene::builtin("sphere").unwrap();
//! let opts = RenderOptions::new().size(48, 48).iterations(2).photons(20_000);
//! let out = render(&scene, &opts, &mut NoEdit, &mut |_| {}).unwrap();
//! let (img, stats) = (&out.frames[0], &out.stats[0]);
//! assert_eq!((img.width, img.height, stats.iterations), (48, 48, 2));
//! // both lights make a caustic through the ball: photons from light 0 and from light 1
//! assert!(stats.caustic_photons > 10_000);
//! let traced = caustic_sppm::trace_caustics(&scene, 10_000, 0, 0, 16);
//! let lights: Vec<u32> = traced.groups.iter().map(|g| g.source.light).collect();
//! assert_eq!(lights, vec![0, 1]);
//! // the table under the lights is lit
//! assert!(img.mean()[0] > 0.0);
//! ```
//!
//! ## Scene files (TOML)
//!
//! Lengths are in scene units, angles in degrees, colours are `[r, g, b]` or one number for
//! grey. Mesh paths are relative to the scene file. Unknown keys are errors, and every
//! error names the file, the line and the field, e.g.
//! `scene.toml:12: material "glass": ior must be > 0`.
//!
//! ```toml
//! [camera]
//! position = [0.0, -3.2, 2.4]
//! look_at = [0.0, 0.0, 0.25]
//! up = [0.0, 0.0, 1.0]        # optional, default +z
//! fov = 40.0                  # vertical field of view, degrees
//!
//! [render]                    # optional: this scene's default RenderOptions
//! width = 256
//! height = 256
//! iterations = 16             # per frame
//! photons = 250000            # caustic photons emitted per iteration, 1 ..= 2^25
//! indirect_photons = 0        # 0 = off; at most 2^25 (MAX_PHOTONS)
//! seed = 0
//! alpha = 0.6666667
//! radius = 0.01               # initial radius, a length; default: 3 pixel footprints
//! max_depth = 16              # bounces per path, 1 ..= 1024 (MAX_DEPTH)
//! background = 0.0            # radiance of rays leaving the scene
//!
//! [materials.table]
//! type = "diffuse"
//! albedo = 0.8
//!
//! [materials.glass]
//! type = "dielectric"
//! ior = 1.5
//! absorption = [0.05, 0.1, 0.3]   # Beer–Lambert, per unit length (optional)
//!
//! [materials.copper]
//! type = "conductor"
//! preset = "copper"           # copper | gold | silver | aluminium, or eta = [..] and k = [..]
//!                             # (eta in [1e-6, 1e6], k in [0, 1e6]; metals lie below 100)
//!
//! [materials.mirror]
//! type = "mirror"
//! reflectance = 0.95          # optional, default 1
//!
//! [[objects]]
//! name = "table"              # optional, for messages
//! type = "quad"               # center ± u ± v (half edges), normal u × v
//! center = [0.0, 0.0, 0.0]
//! u = [3.0, 0.0, 0.0]
//! v = [0.0, 3.0, 0.0]
//! material = "table"
//!
//! [[objects]]
//! type = "plane"              # infinite, two-sided
//! point = [0.0, 4.0, 0.0]     # any point on it
//! normal = [0.0, -1.0, 0.0]   # non-zero
//! material = "table"
//!
//! [[objects]]
//! type = "sphere"
//! center = [0.0, 0.0, 0.5]
//! radius = 0.5
//! material = "glass"
//!
//! [[objects]]
//! type = "ring"               # inner + outer walls and annular caps (a closed solid)
//! base = [2.0, 0.0, 0.0]      # center of the bottom annulus
//! axis = [0.0, 0.0, 1.0]      # optional, default +z
//! inner_radius = 0.5
//! outer_radius = 0.53
//! height = 0.2
//! material = "copper"
//!
//! [[objects]]
//! type = "cylinder"           # an open wall without caps
//! base = [-2.0, 0.0, 0.0]     # center of the bottom circle
//! axis = [0.0, 0.0, 1.0]      # optional, default +z
//! radius = 0.3
//! height = 0.4
//! material = "mirror"
//!
//! [[objects]]
//! type = "disk"
//! center = [0.0, 2.0, 0.001]
//! normal = [0.0, 0.0, 1.0]
//! radius = 0.3
//! material = "mirror"
//!
//! [[objects]]
//! type = "tumbler"            # a glass: outer wall, inner wall, rounded rim, thick bottom
//! base = [1.0, 1.0, 0.001]    # just above the floor (see `Shape::tumbler`)
//! radius = 0.35
//! height = 0.9
//! wall = 0.03
//! bottom = 0.12
//! segments = 96               # optional, default 96, 3 ..= 65536 (MAX_SEGMENTS)
//! material = "glass"
//!
//! [[objects]]
//! type = "revolution"         # any closed profile [r, z] revolved about +z, outside on
//!                             # the right of the walk (up the outside, down the inside)
//! base = [-1.0, 1.0, 0.001]   # optional, default [0, 0, 0]; lifted off the table
//! profile = [[0.0, 0.0], [0.3, 0.0], [0.2, 0.4], [0.0, 0.4]]  # r >= 0
//! segments = 96               # optional, as for the tumbler
//! material = "glass"
//!
//! [[objects]]
//! type = "mesh"               # .obj (tobj) or .ply (ascii / binary little endian)
//! file = "meshes/prism.obj"   # faces counter-clockwise seen from outside
//! scale = 0.5                 # number or [sx, sy, sz]; then rotate (x, y, z), translate
//! rotate = [0.0, 0.0, 30.0]
//! translate = [-1.0, -1.0, 0.001]
//! material = "glass"
//!
//! [[lights]]
//! type = "point"
//! position = [-1.3, -0.4, 2.2]
//! intensity = [6.0, 4.5, 3.0] # W/sr
//!
//! [[lights]]
//! type = "spot"
//! position = [1.4, 0.3, 2.4]
//! look_at = [0.0, 0.0, 0.5]   # or direction = [..]
//! cone = 25.0                 # half angle
//! falloff = 5.0               # soft edge inside the cone (optional, default 0)
//! intensity = 10.0
//!
//! [[lights]]
//! type = "directional"
//! direction = [0.97, 0.0, -0.22]  # travel direction
//! irradiance = 3.0                # W/m² facing the light
//! # beam_center = [..] and beam_radius = .. restrict it to a collimated beam
//!
//! [[lights]]
//! type = "quad"               # one-sided Lambertian emitter towards u × v
//! center = [0.0, 0.0, 3.0]
//! u = [0.2, 0.0, 0.0]
//! v = [0.0, -0.2, 0.0]
//! radiance = 5.0
//! ```
//!
//! Emission (intensity, irradiance, radiance) is a number or an RGB triple, each channel in
//! [0, 10³⁰] ([`MAX_EMISSION`]). Lights are not geometry: camera rays do not see them.
//! Geometry (positions, vertices, vectors, radii, heights) has coordinates of magnitude at
//! most 10³⁰ ([`MAX_COORDINATE`]); positive lengths and the lengths of vectors are at least
//! 10⁻³⁰ ([`MIN_LENGTH`]); so is `[render] radius`. Within that range a scene scaled by any
//! factor renders the same image (its lights' emission scaled to match). A solid of
//! revolution has at most [`MAX_REVOLVED_TRIANGLES`] triangles (profile segments × 2 ×
//! `segments`). A flat face of a glass or mirror lying exactly on a diffuse plane, quad or
//! disk is reported ([`Scene::coincident_surfaces`]): lift it by a small gap, as above.
//! `caustic-sppm/scenes/` holds the built-in scenes as files (`ring.toml`, `sphere.toml`,
//! `glass.toml`) and a mesh scene.
//!
//! ## Outputs
//!
//! [`Image`] is linear radiance; [`Image::write_exr`] writes it as float EXR,
//! [`Image::write_png`] and [`write_gif`] apply a [`Tonemap`]: multiply by 2^exposure,
//! Reinhard on luminance (`L/(1+L)`, hue kept), clamp, the sRGB transfer curve.

mod bvh;
mod check;
mod error;
mod grid;
mod light;
mod material;
mod math;
mod mesh;
mod output;
mod photon;
mod ply;
mod render;
mod rng;
mod scene;
mod shape;
mod toml_scene;

pub use check::{MAX_COORDINATE, MAX_EMISSION, MIN_LENGTH};
pub use error::{FieldError, SppmError};
pub use light::{Beam, Camera, Light};
pub use material::{
    ALUMINIUM, COPPER, GOLD, MAX_CONDUCTOR_IOR, MIN_CONDUCTOR_ETA, Material, SILVER,
    fresnel_conductor, fresnel_dielectric,
};
pub use mesh::{MAX_REVOLVED_TRIANGLES, MAX_SEGMENTS, TriangleMesh};
pub use output::{Image, MAX_IMAGE_SIDE, ToneCurve, Tonemap, write_gif};
pub use photon::{EditContext, EditError, NoEdit, Photon, PhotonEditor, PhotonGroup, SourceId};
pub use render::{
    FrameStats, IterationStats, MAX_DEPTH, MAX_PHOTONS, Progress, RenderOptions, Rendered,
    Renderer, TracedPhotons, render, trace_caustics,
};
pub use scene::{BUILTIN_SCENES, Object, Receivers, Scene};
pub use shape::Shape;
