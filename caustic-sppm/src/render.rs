//! The SPPM passes (paper §6–7): camera pass with direct light by ray casting, caustic
//! photon pass with source ids, the editing hook, splatting with a shrinking global radius,
//! and the frame loop of an animation.

use crate::error::SppmError;
use crate::grid::PhotonGrid;
use crate::material::{Material, fresnel_conductor, fresnel_dielectric};
use crate::math::{Aabb, V3, reflect, v3};
use crate::output::{Image, MAX_IMAGE_SIDE};
use crate::photon::{EditContext, Photon, PhotonEditor, PhotonGroup, SourceId};
use crate::rng::{Purpose, Rng};
use crate::scene::{Hit, Scene};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::Instant;

/// Photons per parallel work item; fixed so that results never depend on the thread count.
const PHOTON_CHUNK: usize = 4096;

/// Most photons emitted per iteration, for [`RenderOptions::photons`] and (separately)
/// [`RenderOptions::indirect_photons`]: 2^25 = 33 554 432.
///
/// A pass keeps every photon it stores: a stored caustic photon is a 128-byte [`Photon`],
/// and while the pass sorts them by source also a 136-byte record with its [`SourceId`],
/// so 2^25 photons, all stored, take up to about 9 GB (the built-in `sphere` scene keeps
/// 9.6 M of them and peaks at 2.3 GB); an indirect photon stores a 72-byte record per
/// diffuse bounce after its first. Beyond this a huge count aborted on a failed allocation;
/// more photons are better spent as more iterations, which cost no more memory.
pub const MAX_PHOTONS: usize = 1 << 25;

/// Most bounces of a camera or photon path ([`RenderOptions::max_depth`]). Each bounce is a
/// ray cast per pixel or photon, and a path between perfect mirrors never ends before the
/// limit (a camera inside a mirror sphere with a limit of 10⁹ hung); caustics need a few
/// bounces, 1024 leaves ample room.
pub const MAX_DEPTH: usize = 1024;

/// Render settings, built as `RenderOptions::new().size(512, 512).photons(1_000_000)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RenderOptions {
    /// Image width in pixels (default 256; 1 ..= [`crate::MAX_IMAGE_SIDE`]).
    pub width: usize,
    /// Image height in pixels (default 256; 1 ..= [`crate::MAX_IMAGE_SIDE`]).
    pub height: usize,
    /// SPPM iterations per frame (default 16).
    pub iterations: usize,
    /// Caustic photons emitted per iteration, split evenly over the lights (default 200 000;
    /// at most [`MAX_PHOTONS`]).
    pub photons: usize,
    /// Non-caustic indirect photons (`L … D … D` paths) emitted per iteration (default 0:
    /// off, the image is direct light plus caustics; at most [`MAX_PHOTONS`]).
    pub indirect_photons: usize,
    /// Seed of every random stream (default 0).
    pub seed: u64,
    /// Radius reduction rate α of Knaus & Zwicker (default 2/3).
    pub alpha: f64,
    /// Initial kernel radius in scene units, in [[`crate::MIN_LENGTH`],
    /// [`crate::MAX_COORDINATE`]] (default `None`: three times the mean pixel footprint at
    /// the visible points of the first iteration).
    pub radius: Option<f64>,
    /// Maximum number of bounces of a camera or photon path (default 16; 1 ..=
    /// [`MAX_DEPTH`]).
    pub max_depth: usize,
    /// Frames of the animation (default 1).
    pub frames: usize,
    /// The `t` of each frame (default `None`: `frame / (frames − 1)`, and 0 for one frame).
    pub times: Option<Vec<f64>>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions::new()
    }
}

impl RenderOptions {
    /// The defaults listed on each field.
    pub fn new() -> RenderOptions {
        RenderOptions {
            width: 256,
            height: 256,
            iterations: 16,
            photons: 200_000,
            indirect_photons: 0,
            seed: 0,
            alpha: 2.0 / 3.0,
            radius: None,
            max_depth: 16,
            frames: 1,
            times: None,
        }
    }
    /// Sets the image size.
    pub fn size(mut self, width: usize, height: usize) -> Self {
        self.width = width;
        self.height = height;
        self
    }
    /// Sets the iterations per frame.
    pub fn iterations(mut self, k: usize) -> Self {
        self.iterations = k;
        self
    }
    /// Sets the caustic photons per iteration.
    pub fn photons(mut self, n: usize) -> Self {
        self.photons = n;
        self
    }
    /// Sets the indirect photons per iteration (0 = off).
    pub fn indirect_photons(mut self, n: usize) -> Self {
        self.indirect_photons = n;
        self
    }
    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Sets α.
    pub fn alpha(mut self, alpha: f64) -> Self {
        self.alpha = alpha;
        self
    }
    /// Sets the initial radius.
    pub fn radius(mut self, r: f64) -> Self {
        self.radius = Some(r);
        self
    }
    /// Sets the maximum path depth.
    pub fn max_depth(mut self, d: usize) -> Self {
        self.max_depth = d;
        self
    }
    /// Sets the number of frames (with the default `t` schedule).
    pub fn frames(mut self, f: usize) -> Self {
        self.frames = f;
        self
    }
    /// Sets one `t` per frame (and the frame count).
    pub fn times(mut self, t: Vec<f64>) -> Self {
        self.frames = t.len();
        self.times = Some(t);
        self
    }

    /// The `t` of every frame.
    pub fn schedule(&self) -> Vec<f64> {
        match &self.times {
            Some(t) => t.clone(),
            None if self.frames <= 1 => vec![0.0; self.frames],
            None => (0..self.frames)
                .map(|f| f as f64 / (self.frames - 1) as f64)
                .collect(),
        }
    }

    /// Checks every option.
    pub fn validate(&self) -> Result<(), SppmError> {
        let bad = |name, reason: &str| {
            Err(SppmError::BadOption {
                name,
                reason: reason.into(),
            })
        };
        for (name, side) in [("width", self.width), ("height", self.height)] {
            if !(1..=MAX_IMAGE_SIDE).contains(&side) {
                return bad(name, &format!("must be in 1..={MAX_IMAGE_SIDE}"));
            }
        }
        if self.iterations == 0 {
            return bad("iterations", "must be >= 1");
        }
        for (name, n) in [
            ("photons", self.photons),
            ("indirect_photons", self.indirect_photons),
        ] {
            if n > MAX_PHOTONS {
                return bad(
                    name,
                    &format!("must be at most {MAX_PHOTONS} (2^25) per iteration"),
                );
            }
        }
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return bad("alpha", "must be in (0, 1)");
        }
        if let Some(r) = self.radius {
            // the kernel divides by r²: outside the length range it under- or overflows
            crate::check::length("radius", r).map_err(|e| SppmError::BadOption {
                name: e.field,
                reason: e.message,
            })?;
        }
        if !(1..=MAX_DEPTH).contains(&self.max_depth) {
            return bad("max_depth", &format!("must be in 1..={MAX_DEPTH}"));
        }
        if self.frames == 0 {
            return bad("frames", "must be >= 1");
        }
        if let Some(t) = &self.times {
            if t.len() != self.frames {
                return bad("times", "must have one entry per frame");
            }
            if t.iter().any(|v| !v.is_finite()) {
                return bad("times", "must be finite");
            }
        }
        Ok(())
    }
}

/// Timings and counts of one iteration.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IterationStats {
    /// Photons emitted (caustic pass plus indirect pass).
    pub photons_emitted: u64,
    /// Caustic photons stored (before editing).
    pub caustic_photons: u64,
    /// Indirect photons stored.
    pub indirect_photons: u64,
    /// Caustic photons the editor dropped, or left with a non-finite position or normal or
    /// a non-finite or negative flux.
    pub dropped_photons: u64,
    /// Kernel radius used.
    pub radius: f64,
    /// Seconds in the camera pass (visible points and direct light).
    pub seconds_camera: f64,
    /// Seconds tracing photons.
    pub seconds_tracing: f64,
    /// Seconds in the editor.
    pub seconds_editing: f64,
    /// Seconds building the photon grid and splatting.
    pub seconds_splatting: f64,
}

/// Statistics of one frame (serializable for `--json`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FrameStats {
    /// Frame index.
    pub frame: usize,
    /// The frame's `t`.
    pub t: f64,
    /// Iterations rendered.
    pub iterations: usize,
    /// Image size.
    pub width: usize,
    /// Image size.
    pub height: usize,
    /// Photons emitted in all iterations.
    pub photons_emitted: u64,
    /// Caustic photons stored in all iterations.
    pub caustic_photons: u64,
    /// Indirect photons stored in all iterations.
    pub indirect_photons: u64,
    /// Caustic photons dropped by the editor or left unusable (see
    /// [`IterationStats::dropped_photons`]).
    pub dropped_photons: u64,
    /// First iteration's radius.
    pub initial_radius: f64,
    /// Last iteration's radius.
    pub final_radius: f64,
    /// Seconds in camera passes.
    pub seconds_camera: f64,
    /// Seconds tracing photons.
    pub seconds_tracing: f64,
    /// Seconds in the editor.
    pub seconds_editing: f64,
    /// Seconds splatting.
    pub seconds_splatting: f64,
    /// Wall-clock seconds of the frame.
    pub seconds_total: f64,
    /// Photons emitted per second of tracing.
    pub photons_per_second: f64,
    /// Caustic photons stored per second of tracing.
    pub caustic_photons_per_second: f64,
}

/// Where a render stands, for progress bars (called after every iteration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The frame in progress.
    pub frame: usize,
    /// Number of frames.
    pub frames: usize,
    /// Iterations completed in this frame.
    pub iteration: usize,
    /// Iterations per frame.
    pub iterations: usize,
    /// Iterations completed in the whole render.
    pub done: usize,
    /// Iterations of the whole render.
    pub total: usize,
    /// The last iteration's statistics.
    pub last: IterationStats,
}

/// The frames of a render and their statistics.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// Linear RGB images, one per frame.
    pub frames: Vec<Image>,
    /// Statistics, one per frame.
    pub stats: Vec<FrameStats>,
}

/// The caustic photons of one iteration's photon pass.
#[derive(Debug, Clone)]
pub struct TracedPhotons {
    /// Groups by source id, sorted by id, photons in emission order.
    pub groups: Vec<PhotonGroup>,
    /// Photons emitted.
    pub emitted: u64,
}

/// Renders every frame of `options` (frames × iterations): the same photon and pixel random
/// streams in every frame, so frames differ only by what `editor` does with `t`.
/// `progress` is called after each iteration.
pub fn render(
    scene: &Scene,
    options: &RenderOptions,
    editor: &mut dyn PhotonEditor,
    progress: &mut dyn FnMut(&Progress),
) -> Result<Rendered, SppmError> {
    options.validate()?;
    let times = options.schedule();
    let mut frames = Vec::with_capacity(times.len());
    let mut stats = Vec::with_capacity(times.len());
    let mut r = Renderer::new(scene, options.clone())?;
    let total = options.frames * options.iterations;
    for (f, &t) in times.iter().enumerate() {
        r.begin_frame(f, t)?;
        for k in 0..options.iterations {
            let last = r.iterate(editor)?;
            progress(&Progress {
                frame: f,
                frames: options.frames,
                iteration: k + 1,
                iterations: options.iterations,
                done: f * options.iterations + k + 1,
                total,
                last,
            });
        }
        frames.push(r.image());
        stats.push(r.frame_stats());
    }
    Ok(Rendered { frames, stats })
}

/// Progressive rendering of one frame at a time: [`Renderer::iterate`] runs one SPPM
/// iteration, [`Renderer::image`] is the mean of the per-iteration estimates so far (Eq. 6).
pub struct Renderer<'a> {
    scene: &'a Scene,
    opts: RenderOptions,
    frame: usize,
    t: f64,
    k: usize,
    radius0: Option<f64>,
    radius: f64,
    sum: Vec<V3>,
    stats: FrameStats,
    started: Instant,
}

/// A visible point: the first diffuse hit of a camera path.
#[derive(Clone, Copy)]
struct Visible {
    p: V3,
    n: V3,
    /// Path throughput × BRDF (albedo / π).
    w: V3,
}

impl<'a> Renderer<'a> {
    /// A renderer for `scene` (frame 0, t from the schedule).
    pub fn new(scene: &'a Scene, options: RenderOptions) -> Result<Renderer<'a>, SppmError> {
        options.validate()?;
        let n = options.width * options.height;
        let t0 = options.schedule().first().copied().unwrap_or(0.0);
        let mut r = Renderer {
            scene,
            radius0: options.radius,
            radius: options.radius.unwrap_or(0.0),
            opts: options,
            frame: 0,
            t: t0,
            k: 0,
            sum: vec![V3::ZERO; n],
            stats: FrameStats::default(),
            started: Instant::now(),
        };
        r.begin_frame(0, t0)?;
        Ok(r)
    }

    /// Starts frame `frame` at time `t`: clears the estimate and restarts the radius
    /// schedule (iteration k of every frame uses the same random streams).
    ///
    /// Errors: [`SppmError::BadOption`] (`t`) for a non-finite `t`, as
    /// [`RenderOptions::validate`] refuses in `times` (the editor was handed a NaN `t`);
    /// nothing changes then.
    pub fn begin_frame(&mut self, frame: usize, t: f64) -> Result<(), SppmError> {
        if !t.is_finite() {
            return Err(SppmError::BadOption {
                name: "t",
                reason: "must be finite".into(),
            });
        }
        self.frame = frame;
        self.t = t;
        self.k = 0;
        self.sum.iter_mut().for_each(|s| *s = V3::ZERO);
        if let Some(r0) = self.radius0 {
            self.radius = r0;
        }
        self.stats = FrameStats {
            frame,
            t,
            width: self.opts.width,
            height: self.opts.height,
            ..FrameStats::default()
        };
        self.started = Instant::now();
        Ok(())
    }

    /// Iterations done in this frame.
    pub fn iterations_done(&self) -> usize {
        self.k
    }
    /// The radius the next iteration will use (0 before an automatic radius is known).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// One SPPM iteration: camera pass, photon pass, `editor`, splatting, radius update.
    pub fn iterate(&mut self, editor: &mut dyn PhotonEditor) -> Result<IterationStats, SppmError> {
        let scene = self.scene;
        let o = &self.opts;
        let mut st = IterationStats::default();

        let t0 = Instant::now();
        let (direct, visible, footprint) = camera_pass(scene, o, self.k as u64);
        st.seconds_camera = t0.elapsed().as_secs_f64();
        if self.radius0.is_none() {
            // three mean pixel footprints (falls back to 1/1000 of the scene for an empty view)
            let r = if footprint > 0.0 {
                3.0 * footprint
            } else {
                1e-3 * scene.targets.scene.1
            };
            self.radius0 = Some(r);
            self.radius = r;
        }
        st.radius = self.radius;

        let t1 = Instant::now();
        let traced = trace_caustics(scene, o.photons, o.seed, self.k as u64, o.max_depth);
        let indirect = trace_indirect(
            scene,
            o.indirect_photons,
            o.seed,
            self.k as u64,
            o.max_depth,
        );
        st.seconds_tracing = t1.elapsed().as_secs_f64();
        st.photons_emitted = traced.emitted + o.indirect_photons as u64;
        st.caustic_photons = traced.groups.iter().map(|g| g.photons.len() as u64).sum();
        st.indirect_photons = indirect.len() as u64;

        let mut groups = traced.groups;
        // where the photons landed before editing, for `gather_region`
        let mut landed = Aabb::EMPTY;
        for p in groups.iter().flat_map(|g| &g.photons) {
            landed.grow(v3(p.position));
        }
        for (x, _, _) in &indirect {
            landed.grow(*x);
        }
        let t2 = Instant::now();
        let receivers = scene.receivers();
        let ctx = EditContext {
            frame: self.frame,
            frames: o.frames,
            t: self.t,
            iteration: self.k,
            iterations: o.iterations,
            radius: self.radius,
            scene: &receivers,
        };
        editor
            .edit(&ctx, &mut groups)
            .map_err(|e| SppmError::Editor {
                frame: self.frame,
                iteration: self.k,
                message: e.to_string(),
            })?;
        st.seconds_editing = t2.elapsed().as_secs_f64();

        let t3 = Instant::now();
        let mut splat: Vec<(V3, V3, V3)> =
            Vec::with_capacity(st.caustic_photons as usize + indirect.len());
        for g in &groups {
            for p in &g.photons {
                if p.dropped {
                    st.dropped_photons += 1;
                    continue;
                }
                let (x, n, f) = (v3(p.position), v3(p.normal), v3(p.flux));
                // an edited flux that is infinite or negative would make infinite or negative
                // radiance: dropped like a photon moved to a non-finite point
                if x.is_finite() && n.is_finite() && f.is_finite() && f.min_element() >= 0.0 {
                    splat.push((x, n, f));
                } else {
                    st.dropped_photons += 1;
                }
            }
        }
        splat.extend(indirect);
        // The grid stores positions in f32 relative to the photons' bounding box: one photon
        // an editor moved to 10¹² cost every other photon its precision (the mean radiance
        // moved by 6 %). Photons far outside the traced ones and the visible points can
        // never be gathered: leave them out. Unedited photons always lie inside, so then the
        // vector, and the image's bits, stay as they are.
        let reach = gather_region(landed, &visible, self.radius);
        if !reach.is_empty() && splat.iter().any(|(x, _, _)| !reach.contains(*x)) {
            splat.retain(|(x, _, _)| reach.contains(*x));
        }
        let grid = PhotonGrid::build(&splat, self.radius);
        let kernel = 1.0 / (PI * self.radius * self.radius);
        self.sum
            .par_iter_mut()
            .with_min_len(256)
            .zip(direct.par_iter().zip(visible.par_iter()))
            .for_each(|(s, (d, v))| {
                let mut l = *d;
                if let Some(v) = v {
                    l += v.w * grid.gather(v.p, v.n) * kernel;
                }
                *s += l;
            });
        st.seconds_splatting = t3.elapsed().as_secs_f64();

        // r_{k+1} = r_k sqrt((k + α)/(k + 1)), k counted from 1 (Knaus & Zwicker 2011)
        self.k += 1;
        let k = self.k as f64;
        self.radius *= ((k + o.alpha) / (k + 1.0)).sqrt();

        let fs = &mut self.stats;
        if fs.iterations == 0 {
            fs.initial_radius = st.radius;
        }
        fs.iterations += 1;
        fs.final_radius = st.radius;
        fs.photons_emitted += st.photons_emitted;
        fs.caustic_photons += st.caustic_photons;
        fs.indirect_photons += st.indirect_photons;
        fs.dropped_photons += st.dropped_photons;
        fs.seconds_camera += st.seconds_camera;
        fs.seconds_tracing += st.seconds_tracing;
        fs.seconds_editing += st.seconds_editing;
        fs.seconds_splatting += st.seconds_splatting;
        Ok(st)
    }

    /// The mean of the per-iteration estimates so far (black before the first iteration).
    pub fn image(&self) -> Image {
        let inv = if self.k > 0 { 1.0 / self.k as f64 } else { 0.0 };
        Image {
            width: self.opts.width,
            height: self.opts.height,
            pixels: self
                .sum
                .iter()
                .map(|s| [(s.x * inv) as f32, (s.y * inv) as f32, (s.z * inv) as f32])
                .collect(),
        }
    }

    /// The statistics of the frame so far.
    pub fn frame_stats(&self) -> FrameStats {
        let mut s = self.stats.clone();
        s.seconds_total = self.started.elapsed().as_secs_f64();
        if s.seconds_tracing > 0.0 {
            s.photons_per_second = s.photons_emitted as f64 / s.seconds_tracing;
            s.caustic_photons_per_second = s.caustic_photons as f64 / s.seconds_tracing;
        }
        s
    }
}

/// The box `landed` (around the photons as traced) and the visible points, grown on every
/// side by its largest extent plus `r` (empty if both are). A photon outside it is farther
/// than `r` from every visible point, and no unedited photon lies outside.
fn gather_region(mut b: Aabb, visible: &[Option<Visible>], r: f64) -> Aabb {
    for v in visible.iter().flatten() {
        b.grow(v.p);
    }
    if b.is_empty() {
        return b;
    }
    let m = V3::splat((b.max - b.min).max_element() + r);
    Aabb {
        min: b.min - m,
        max: b.max + m,
    }
}

/// The side-facing frame of a hit: geometric and shading normals turned towards the ray's
/// origin, and whether the ray arrived from outside (against the surface orientation).
#[inline]
fn facing(h: &Hit, d: V3) -> (V3, V3, bool) {
    let front = d.dot(h.ng) < 0.0;
    let ng = if front { h.ng } else { -h.ng };
    let mut ns = if front { h.ns } else { -h.ns };
    if ns.dot(ng) <= 0.0 {
        ns = ng;
    }
    (ng, ns, front)
}

/// One specular interaction: the new direction, the weight (throughput factor) and whether
/// the ray stays on the incoming side. `None` for diffuse materials.
#[inline]
fn scatter_specular(
    m: &Material,
    d: V3,
    ns: V3,
    front: bool,
    t: f64,
    rng: &mut Rng,
) -> Option<(V3, V3, bool)> {
    match m {
        Material::Diffuse { .. } => None,
        Material::Mirror { reflectance } => Some((reflect(d, ns), v3(*reflectance), true)),
        Material::Conductor { eta, k } => {
            let c = (-d.dot(ns)).clamp(0.0, 1.0);
            let f = V3::new(
                fresnel_conductor(c, eta[0], k[0]),
                fresnel_conductor(c, eta[1], k[1]),
                fresnel_conductor(c, eta[2], k[2]),
            );
            Some((reflect(d, ns), f, true))
        }
        Material::Dielectric { ior, absorption } => {
            // the segment that ended here ran inside the medium when we hit its back side
            let w = if front {
                V3::ONE
            } else {
                V3::new(
                    (-absorption[0] * t).exp(),
                    (-absorption[1] * t).exp(),
                    (-absorption[2] * t).exp(),
                )
            };
            let (ei, et) = if front { (1.0, *ior) } else { (*ior, 1.0) };
            let cos_i = (-d.dot(ns)).clamp(0.0, 1.0);
            let fr = fresnel_dielectric(cos_i, ei, et);
            if rng.f64() < fr {
                Some((reflect(d, ns), w, true))
            } else {
                let eta = ei / et;
                let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).max(0.0).sqrt();
                let dt = (d * eta + ns * (eta * cos_i - cos_t)).normalize();
                Some((dt, w, false))
            }
        }
    }
}

#[inline]
fn offset(p: V3, ng: V3, same_side: bool, eps: f64) -> V3 {
    if same_side {
        p + ng * eps
    } else {
        p - ng * eps
    }
}

/// Visible points and direct light of every pixel; also the mean pixel footprint.
fn camera_pass(
    scene: &Scene,
    o: &RenderOptions,
    iteration: u64,
) -> (Vec<V3>, Vec<Option<Visible>>, f64) {
    let (w, h) = (o.width, o.height);
    let (eye, fwd, right, up) = scene.camera().frame(w as f64 / h as f64);
    let pix_angle = 2.0 * up.length() / h as f64;
    let mut direct = vec![V3::ZERO; w * h];
    let mut visible: Vec<Option<Visible>> = vec![None; w * h];
    let bg = v3(scene.background());
    let eps = scene.eps;
    let foot: Vec<(f64, usize)> = direct
        .par_chunks_mut(w)
        .zip(visible.par_chunks_mut(w))
        .enumerate()
        .map(|(y, (drow, vrow))| {
            let mut fsum = 0.0;
            let mut fcount = 0usize;
            for x in 0..w {
                let idx = (y * w + x) as u64;
                let mut rng = Rng::stream(o.seed, Purpose::Camera, iteration, idx);
                let sx = 2.0 * (x as f64 + rng.f64()) / w as f64 - 1.0;
                let sy = 1.0 - 2.0 * (y as f64 + rng.f64()) / h as f64;
                let mut d = (fwd + right * sx + up * sy).normalize();
                let mut org = eye;
                let mut thr = V3::ONE;
                let mut travelled = 0.0;
                for _ in 0..o.max_depth {
                    let Some(hit) = scene.hit(org, d, 0.0, f64::INFINITY) else {
                        drow[x] += thr * bg;
                        break;
                    };
                    travelled += hit.t;
                    let (ng, ns, front) = facing(&hit, d);
                    let m = scene.material(hit.object);
                    if let Material::Diffuse { albedo } = m {
                        let wgt = thr * v3(*albedo) / PI;
                        let mut e = V3::ZERO;
                        let from = hit.p + ng * eps;
                        for light in scene.lights() {
                            let Some((wi, dist, el)) = light.illuminate(hit.p, &mut rng) else {
                                continue;
                            };
                            let cos = ns.dot(wi);
                            if cos <= 0.0 || ng.dot(wi) <= 0.0 {
                                continue;
                            }
                            let tmax = if dist.is_finite() {
                                dist * (1.0 - 1e-9) - eps
                            } else {
                                f64::INFINITY
                            };
                            if scene.hit(from, wi, 0.0, tmax).is_none() {
                                e += el * cos;
                            }
                        }
                        drow[x] += wgt * e;
                        vrow[x] = Some(Visible {
                            p: hit.p,
                            n: ns,
                            w: wgt,
                        });
                        fsum += travelled * pix_angle;
                        fcount += 1;
                        break;
                    }
                    let Some((nd, wt, same)) = scatter_specular(m, d, ns, front, hit.t, &mut rng)
                    else {
                        break;
                    };
                    thr *= wt;
                    org = offset(hit.p, ng, same, eps);
                    d = nd;
                    if thr.max_element() <= 0.0 {
                        break;
                    }
                }
            }
            (fsum, fcount)
        })
        .collect();
    let (fs, fc) = foot
        .iter()
        .fold((0.0, 0usize), |(a, b), (c, d)| (a + c, b + d));
    (direct, visible, if fc > 0 { fs / fc as f64 } else { 0.0 })
}

/// How many photons light `l` of `n_lights` emits out of `n` (an even split, the remainder
/// to the first lights) and its first global photon index.
fn light_share(n: usize, n_lights: usize, l: usize) -> (usize, usize) {
    let base = n / n_lights;
    let rem = n % n_lights;
    let count = base + usize::from(l < rem);
    let first = l * base + l.min(rem);
    (count, first)
}

/// Traces one iteration's caustic photons (`L S⁺ D` paths): `photons` emitted in total,
/// split evenly over the lights and aimed at the specular objects' bounding sphere. The
/// photons of iteration `iteration` are a pure function of `(scene, seed, iteration)`.
/// `photons` and `max_depth` are not checked here: keep them within [`MAX_PHOTONS`] and
/// [`MAX_DEPTH`] (as [`RenderOptions::validate`] does), or memory or time may run out.
pub fn trace_caustics(
    scene: &Scene,
    photons: usize,
    seed: u64,
    iteration: u64,
    max_depth: usize,
) -> TracedPhotons {
    let n_lights = scene.lights().len();
    if n_lights == 0 || photons == 0 || scene.targets.aim.is_none() {
        return TracedPhotons {
            groups: Vec::new(),
            emitted: 0,
        };
    }
    let emitters: Vec<_> = scene
        .lights()
        .iter()
        .map(|l| l.emitter(&scene.targets, true))
        .collect();
    let chunks = photons.div_ceil(PHOTON_CHUNK);
    let parts: Vec<Vec<(SourceId, Photon)>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let lo = c * PHOTON_CHUNK;
            let hi = (lo + PHOTON_CHUNK).min(photons);
            let mut out = Vec::with_capacity(hi - lo);
            let mut l = 0;
            let (mut count, mut first) = light_share(photons, n_lights, 0);
            for g in lo..hi {
                while g >= first + count {
                    l += 1;
                    (count, first) = light_share(photons, n_lights, l);
                }
                let mut rng = Rng::stream(seed, Purpose::Caustic, iteration, g as u64);
                let Some(em) = &emitters[l] else { continue };
                if let Some(p) = trace_caustic(scene, em, l, count, &mut rng, max_depth) {
                    out.push(p);
                }
            }
            out
        })
        .collect();
    // exact allocations (growing vectors of 150-byte photons cost page faults)
    let mut counts: BTreeMap<SourceId, usize> = BTreeMap::new();
    for part in &parts {
        for (s, _) in part {
            *counts.entry(*s).or_default() += 1;
        }
    }
    let mut by_source: BTreeMap<SourceId, Vec<Photon>> = counts
        .into_iter()
        .map(|(s, n)| (s, Vec::with_capacity(n)))
        .collect();
    for part in parts {
        for (s, p) in part {
            if let Some(v) = by_source.get_mut(&s) {
                v.push(p);
            }
        }
    }
    TracedPhotons {
        groups: by_source
            .into_iter()
            .map(|(source, photons)| PhotonGroup { source, photons })
            .collect(),
        emitted: photons as u64,
    }
}

#[inline]
fn trace_caustic(
    scene: &Scene,
    em: &crate::light::Emitter,
    l: usize,
    count: usize,
    rng: &mut Rng,
    max_depth: usize,
) -> Option<(SourceId, Photon)> {
    let (mut org, mut d, flux) = em.sample(rng)?;
    let mut flux = flux / count as f64;
    let mut last: Option<u32> = None;
    let eps = scene.eps;
    for _ in 0..max_depth {
        let hit = scene.hit(org, d, 0.0, f64::INFINITY)?;
        let (ng, ns, front) = facing(&hit, d);
        let m = scene.material(hit.object);
        match scatter_specular(m, d, ns, front, hit.t, rng) {
            None => {
                let object = last?;
                return Some((
                    SourceId {
                        light: l as u32,
                        object,
                    },
                    Photon {
                        position: hit.p.to_array(),
                        normal: ns.to_array(),
                        direction: d.to_array(),
                        flux: flux.to_array(),
                        origin: org.to_array(),
                        dropped: false,
                    },
                ));
            }
            Some((nd, w, same)) => {
                flux *= w;
                if flux.max_element() <= 0.0 {
                    return None;
                }
                last = Some(hit.object);
                org = offset(hit.p, ng, same, eps);
                d = nd;
            }
        }
    }
    None
}

/// Indirect photons (paths with a diffuse bounce before the final diffuse hit), returned
/// as (position, normal, flux) for splatting; Russian roulette on the albedo.
fn trace_indirect(
    scene: &Scene,
    photons: usize,
    seed: u64,
    iteration: u64,
    max_depth: usize,
) -> Vec<(V3, V3, V3)> {
    let n_lights = scene.lights().len();
    if n_lights == 0 || photons == 0 {
        return Vec::new();
    }
    let emitters: Vec<_> = scene
        .lights()
        .iter()
        .map(|l| l.emitter(&scene.targets, false))
        .collect();
    let chunks = photons.div_ceil(PHOTON_CHUNK);
    let parts: Vec<Vec<(V3, V3, V3)>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let lo = c * PHOTON_CHUNK;
            let hi = (lo + PHOTON_CHUNK).min(photons);
            let mut out = Vec::new();
            for g in lo..hi {
                let mut l = 0;
                let (mut count, mut first) = light_share(photons, n_lights, 0);
                while g >= first + count {
                    l += 1;
                    (count, first) = light_share(photons, n_lights, l);
                }
                let mut rng = Rng::stream(seed, Purpose::Indirect, iteration, g as u64);
                let Some((mut org, mut d, f)) =
                    emitters[l].as_ref().and_then(|e| e.sample(&mut rng))
                else {
                    continue;
                };
                let mut flux = f / count as f64;
                let mut diffuse_before = false;
                for _ in 0..max_depth {
                    let Some(hit) = scene.hit(org, d, 0.0, f64::INFINITY) else {
                        break;
                    };
                    let (ng, ns, front) = facing(&hit, d);
                    let m = scene.material(hit.object);
                    if let Material::Diffuse { albedo } = m {
                        if diffuse_before {
                            out.push((hit.p, ns, flux));
                        }
                        let a = v3(*albedo);
                        let q = a.max_element();
                        if rng.f64() >= q {
                            break;
                        }
                        flux *= a / q;
                        diffuse_before = true;
                        // cosine-weighted bounce about the shading normal
                        let r = rng.f64().sqrt();
                        let phi = std::f64::consts::TAU * rng.f64();
                        let (t, b) = crate::math::basis(ns);
                        d = (t * (r * phi.cos())
                            + b * (r * phi.sin())
                            + ns * (1.0 - r * r).max(0.0).sqrt())
                        .normalize();
                        org = hit.p + ng * scene.eps;
                        continue;
                    }
                    let Some((nd, w, same)) = scatter_specular(m, d, ns, front, hit.t, &mut rng)
                    else {
                        break;
                    };
                    flux *= w;
                    org = offset(hit.p, ng, same, scene.eps);
                    d = nd;
                }
            }
            out
        })
        .collect();
    parts.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_shares_partition_the_photons() {
        for (n, l) in [(10, 3), (7, 7), (5, 8), (1000, 2)] {
            let mut next = 0;
            for i in 0..l {
                let (c, f) = light_share(n, l, i);
                assert_eq!(f, next);
                next += c;
            }
            assert_eq!(next, n);
        }
    }

    /// The sizes [`MAX_PHOTONS`]'s memory estimate is made of.
    #[test]
    fn photon_record_sizes() {
        assert_eq!(std::mem::size_of::<Photon>(), 128);
        assert_eq!(std::mem::size_of::<(SourceId, Photon)>(), 136);
        assert_eq!(std::mem::size_of::<(V3, V3, V3)>(), 72);
    }

    /// A camera inside a mirror sphere bounces until `max_depth`: at the limit a render
    /// still ends (10⁹ bounces per pixel once hung).
    #[test]
    fn a_camera_inside_a_mirror_ends_at_max_depth() {
        use crate::light::{Camera, Light};
        use crate::scene::Object;
        use crate::shape::Shape;
        let scene = Scene::new(
            Camera {
                position: [0.0; 3],
                look_at: [1.0, 0.0, 0.0],
                up: [0.0, 0.0, 1.0],
                fov_deg: 40.0,
            },
            vec![Object::new(
                "mirror",
                Shape::Sphere {
                    center: [0.0; 3],
                    radius: 1.0,
                },
                Material::Mirror {
                    reflectance: [1.0; 3],
                },
            )],
            vec![Light::Point {
                position: [0.0, 0.0, 0.5],
                intensity: [5.0; 3],
            }],
        )
        .unwrap();
        let opts = RenderOptions::new()
            .size(4, 4)
            .iterations(1)
            .photons(16)
            .max_depth(MAX_DEPTH);
        let out = render(&scene, &opts, &mut crate::NoEdit, &mut |_| {}).unwrap();
        assert_eq!(out.frames[0].pixels.len(), 16);
    }

    #[test]
    fn radius_schedule_and_options() {
        let o = RenderOptions::new();
        assert_eq!(o.schedule(), vec![0.0]);
        assert_eq!(o.clone().frames(3).schedule(), vec![0.0, 0.5, 1.0]);
        assert!(matches!(
            o.clone().size(0, 4).validate(),
            Err(SppmError::BadOption { name: "width", .. })
        ));
        assert!(matches!(
            o.clone().alpha(1.0).validate(),
            Err(SppmError::BadOption { name: "alpha", .. })
        ));
        assert!(matches!(
            o.clone().radius(-1.0).validate(),
            Err(SppmError::BadOption { name: "radius", .. })
        ));
        assert!(matches!(
            o.clone().iterations(0).validate(),
            Err(SppmError::BadOption {
                name: "iterations",
                ..
            })
        ));
        // photon counts are bounded by memory, each reported under its own name
        assert!(o.clone().photons(MAX_PHOTONS).validate().is_ok());
        let e = o.clone().photons(MAX_PHOTONS + 1).validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "render option photons must be at most 33554432 (2^25) per iteration"
        );
        let e = o
            .clone()
            .indirect_photons(usize::MAX)
            .validate()
            .unwrap_err();
        assert!(
            matches!(
                e,
                SppmError::BadOption {
                    name: "indirect_photons",
                    ..
                }
            ),
            "{e}"
        );
        // the radius is a length: r² must neither underflow nor overflow
        for (r, want) in [
            (1e-200, "must be at least 1e-30"),
            (1e200, "must be at most 1e30"),
            (f64::INFINITY, "must be finite"),
            (f64::NAN, "must be finite"),
            (0.0, "must be > 0"),
        ] {
            let e = o.clone().radius(r).validate().unwrap_err().to_string();
            assert_eq!(e, format!("render option radius {want}"), "{r}");
        }
        assert!(o.clone().radius(crate::MIN_LENGTH).validate().is_ok());
        assert!(o.clone().max_depth(MAX_DEPTH).validate().is_ok());
        let e = o.clone().max_depth(MAX_DEPTH + 1).validate().unwrap_err();
        assert_eq!(e.to_string(), "render option max_depth must be in 1..=1024");
        let mut bad_t = o.clone().times(vec![0.0, 1.0]);
        bad_t.frames = 3;
        assert!(matches!(
            bad_t.validate(),
            Err(SppmError::BadOption { name: "times", .. })
        ));
    }
}
