//! The caustic-blending photon editor for `caustic-sppm` (paper §4–§6; feature `sppm`): each
//! iteration, every
//! caustic (a group of photons with one source id) that has a target is blended by a
//! [`caustic_blend::SceneBlend`] (built once from the first iteration's photons: plane and ō
//! frozen, spline fitted once): projected onto its supporting plane (P), blended at the
//! frame's t and cast back into the scene from ō (P⁻¹). At t = 0 photons are left exactly as
//! traced, so the frame equals the unedited render.

use std::collections::{BTreeMap, HashMap};

use crate::{BlendParams, Move, SceneBlend, SceneIteration, Target};
use caustic_project::RayCast;
use caustic_sppm::{EditContext, EditError, PhotonEditor, PhotonGroup, SourceId};

/// Fewest photons a caustic needs in its first iteration to be blended.
pub const MIN_PHOTONS: usize = 64;

/// Iterations per caustic whose blend is kept for later frames (memory stays bounded when a
/// frame has more iterations; those are recomputed in every frame).
const CACHE_LIMIT: usize = 64;

struct GroupState {
    blend: SceneBlend,
    /// Per iteration index: the projected, refined iteration. The renderer traces the same
    /// photons for iteration k of every frame, so projection, target sampling and refinement
    /// run once per iteration index and only `at(t)` runs per frame.
    cache: HashMap<usize, Cached>,
}

struct Cached {
    /// Photon count and first position, to check the photons really are the same.
    key: (usize, [u64; 3]),
    it: SceneIteration,
}

/// Blends the largest caustics toward the targets, in order: target k goes to the caustic
/// with the k-th most photons in the first iteration (ties by source id). Caustics beyond
/// the targets, or with fewer than [`MIN_PHOTONS`] photons, are left as they are.
///
/// ```
/// use caustic_blend::{BlendEditor, BlendParams, Target};
/// use caustic_sppm::{RenderOptions, Scene, render};
/// use caustic_target::{Canvas, Shape};
/// let scene = Scene::builtin("ring").unwrap();
/// let opts = RenderOptions::new().size(64, 48).photons(20_000).iterations(1).frames(2);
/// let heart = Target::luma(&Canvas::new(64, 64).shape(Shape::Heart).unwrap());
/// let mut editor = BlendEditor::new(vec![heart], BlendParams::new().subset(100));
/// let out = render(&scene, &opts, &mut editor, &mut |_| {}).unwrap();
/// assert_eq!(out.frames.len(), 2);
/// assert_eq!(editor.assignments().len(), 1); // the ring's caustic got the heart
/// ```
pub struct BlendEditor {
    targets: Vec<Target>,
    params: BlendParams,
    states: BTreeMap<SourceId, Option<GroupState>>,
    assigned: bool,
    /// Photons whose projection or back projection was undefined (left unedited / dropped).
    pub rejected: u64,
    /// Seconds spent building blends (assignment and spline fit).
    pub seconds_build: f64,
}

impl BlendEditor {
    /// An editor blending toward `targets` with `params`.
    pub fn new(targets: Vec<Target>, params: BlendParams) -> Self {
        BlendEditor {
            targets,
            params,
            states: BTreeMap::new(),
            assigned: false,
            rejected: 0,
            seconds_build: 0.0,
        }
    }

    /// Which caustics were given which target: (source id, target index).
    pub fn assignments(&self) -> Vec<(SourceId, usize)> {
        let mut v: Vec<(SourceId, usize)> = Vec::new();
        let mut k = 0;
        for (id, st) in &self.states {
            if st.is_some() {
                v.push((*id, k));
                k += 1;
            }
        }
        v
    }

    fn build(&mut self, groups: &[PhotonGroup]) -> Result<(), EditError> {
        let t0 = std::time::Instant::now();
        let mut order: Vec<&PhotonGroup> = groups
            .iter()
            .filter(|g| g.photons.len() >= MIN_PHOTONS)
            .collect();
        order.sort_by(|a, b| {
            b.photons
                .len()
                .cmp(&a.photons.len())
                .then(a.source.cmp(&b.source))
        });
        for g in groups {
            self.states.insert(g.source, None);
        }
        for (g, target) in order.into_iter().zip(self.targets.clone()) {
            let pos: Vec<[f64; 3]> = g.photons.iter().map(|p| p.position).collect();
            let orig: Vec<[f64; 3]> = g.photons.iter().map(|p| p.origin).collect();
            let rgb: Vec<[f64; 3]> = g.photons.iter().map(|p| p.flux).collect();
            let blend = SceneBlend::new(&pos, &orig, &rgb, target, self.params)?;
            self.states.insert(
                g.source,
                Some(GroupState {
                    blend,
                    cache: HashMap::new(),
                }),
            );
        }
        self.assigned = true;
        self.seconds_build += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

impl PhotonEditor for BlendEditor {
    /// The caustics are blended side by side (each is a sequential farthest-closest
    /// refinement, so a scene with several caustics would otherwise leave cores idle); each
    /// caustic's result depends on its own photons alone, so nothing depends on the thread
    /// count. The first error in group order is returned.
    ///
    /// (Tried, not kept, 2026-12-22: keeping the photons of the iterations seen at t = 0 and
    /// refining them side by side when the first frame with t > 0 begins. The demo's frame 1
    /// blended in 1.4–1.8 s instead of 2.4–2.9 s, with the same bytes, but under glibc's
    /// malloc the later frames' buffers then page-faulted about five times as often (552k
    /// against 106k minor faults a demo) and the demo was no faster; with mimalloc as the
    /// binary's allocator it was faster in 8 of 8 interleaved pairs, by a median 7 %. A
    /// library user on the system allocator would pay the faults.)
    fn edit(&mut self, ctx: &EditContext<'_>, groups: &mut [PhotonGroup]) -> Result<(), EditError> {
        if !self.assigned {
            self.build(groups)?;
        }
        if ctx.t == 0.0 {
            return Ok(());
        }
        use rayon::prelude::*;
        let mut states: HashMap<SourceId, &mut GroupState> = self
            .states
            .iter_mut()
            .filter_map(|(id, st)| st.as_mut().map(|st| (*id, st)))
            .collect();
        let mut work = Vec::new();
        let mut taken = std::collections::HashSet::new();
        let mut again = Vec::new();
        for (k, g) in groups.iter_mut().enumerate() {
            match states.remove(&g.source) {
                Some(st) => {
                    taken.insert(g.source);
                    work.push((g, st));
                }
                // a second group of an id already taken (the renderer never sends one)
                None if taken.contains(&g.source) => again.push(k),
                None => {}
            }
        }
        // (an indexed parallel collect keeps the groups' order)
        let done: Vec<Result<u64, EditError>> = work
            .into_par_iter()
            .map(|(g, st)| edit_group(ctx, g, st))
            .collect();
        for r in done {
            self.rejected += r?;
        }
        for k in again {
            let g = &mut groups[k];
            if let Some(Some(st)) = self.states.get_mut(&g.source) {
                self.rejected += edit_group(ctx, g, st)?;
            }
        }
        Ok(())
    }
}

/// Blend one caustic's photons at the frame's t (the iteration is computed once per
/// iteration index and cached); returns the photons rejected.
fn edit_group(
    ctx: &EditContext<'_>,
    g: &mut PhotonGroup,
    state: &mut GroupState,
) -> Result<u64, EditError> {
    let mut rejected = 0;
    let key = (
        g.photons.len(),
        g.photons
            .first()
            .map_or([0; 3], |p| p.position.map(f64::to_bits)),
    );
    let hit = matches!(state.cache.get(&ctx.iteration), Some(c) if c.key == key);
    let mut fresh = None;
    if !hit {
        let pos: Vec<[f64; 3]> = g.photons.iter().map(|p| p.position).collect();
        let rgb: Vec<[f64; 3]> = g.photons.iter().map(|p| p.flux).collect();
        let it = state.blend.iteration(&pos, &rgb, ctx.iteration as u64)?;
        rejected += it.rejected().len() as u64;
        if state.cache.len() < CACHE_LIMIT || state.cache.contains_key(&ctx.iteration) {
            state.cache.insert(ctx.iteration, Cached { key, it });
        } else {
            fresh = Some(it);
        }
    }
    let it = match &fresh {
        Some(it) => it,
        None => &state.cache[&ctx.iteration].it,
    };
    let frame = it.at(ctx.scene as &dyn RayCast, ctx.t)?;
    if frame.source.len() != g.photons.len() {
        return Err("the blend must be bijective to edit photons (use a bijective refinement: farthest-closest, random or inverse-cdf)".into());
    }
    for ((&i, mv), rgb) in frame.source.iter().zip(&frame.moves).zip(&frame.rgb) {
        let p = &mut g.photons[i];
        match mv {
            Move::Keep => {}
            Move::To(h) => {
                p.move_to(h.point, h.normal);
                p.flux = *rgb;
            }
            Move::Missed => {
                p.dropped = true;
                rejected += 1;
            }
        }
    }
    Ok(rejected)
}
