//! Caustic photons, their source ids, and the photon-editing hook.

use caustic_project::RayCast;
use serde::{Deserialize, Serialize};

/// Which caustic a photon belongs to: the light it came from and the specular object it
/// left last (paper §7: "which light source the photon originated from and which object it
/// hit last"). Indices into [`crate::Scene::lights`] and [`crate::Scene::objects`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SourceId {
    /// Index of the light.
    pub light: u32,
    /// Index of the last specular object on the photon's path.
    pub object: u32,
}

/// A caustic photon: a light path `L S⁺ D` ending on a diffuse surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Photon {
    /// Where it landed (an editor may move it).
    pub position: [f64; 3],
    /// Unit normal of the receiving side of the surface (it faces against `direction`).
    /// Splatting counts a photon for a visible point only if their normals agree
    /// (cosine > 1/2), which keeps light from leaking through thin walls.
    pub normal: [f64; 3],
    /// Unit travel direction of its last segment.
    pub direction: [f64; 3],
    /// RGB flux (W), already divided by the number of photons emitted.
    pub flux: [f64; 3],
    /// Origin of its last ray segment (the last specular vertex): what the paper's mean ray
    /// origin ō averages.
    pub origin: [f64; 3],
    /// An editor sets this to leave the photon out of this iteration's estimate.
    pub dropped: bool,
}

impl Photon {
    /// Moves the photon onto a surface point with the surface's normal (any orientation, e.g.
    /// a [`caustic_project::RayHit`]'s), turned to face against the photon's direction.
    pub fn move_to(&mut self, point: [f64; 3], normal: [f64; 3]) {
        let d: f64 = (0..3).map(|k| normal[k] * self.direction[k]).sum();
        self.position = point;
        self.normal = if d > 0.0 { normal.map(|c| -c) } else { normal };
    }
}

/// The caustic photons of one source, in emission order (the same order in every frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhotonGroup {
    /// The caustic they belong to.
    pub source: SourceId,
    /// The photons.
    pub photons: Vec<Photon>,
}

/// What an editor is told about the iteration it edits.
#[derive(Clone, Copy)]
pub struct EditContext<'a> {
    /// The frame being rendered (0-based).
    pub frame: usize,
    /// Number of frames.
    pub frames: usize,
    /// The frame's animation time (the render's schedule, by default `frame / (frames − 1)`).
    pub t: f64,
    /// The iteration within the frame (0-based); its photons are the same in every frame.
    pub iteration: usize,
    /// Iterations per frame.
    pub iterations: usize,
    /// This iteration's kernel radius.
    pub radius: f64,
    /// The scene's photon receivers, for back projection: its diffuse surfaces
    /// ([`crate::Scene::receivers`]; rays pass through specular objects).
    pub scene: &'a dyn RayCast,
}

/// The error an editor may return (the render stops with [`crate::SppmError::Editor`]).
pub type EditError = Box<dyn std::error::Error + Send + Sync>;

/// The per-iteration photon-editing hook: after tracing and before splatting, the renderer
/// hands over the caustic photons grouped by [`SourceId`] (groups sorted by id). The editor
/// may move photons ([`Photon::move_to`]), change their flux, or drop them.
///
/// A photon left with a non-finite position or normal, or a flux that is non-finite or
/// negative in any channel, is dropped as if the editor had set [`Photon::dropped`], and
/// counted in [`crate::IterationStats::dropped_photons`]. A finite flux is used as it is:
/// keep fluxes near the traced ones, since one large enough that the radiance estimate
/// leaves f32's range (e.g. 10³⁰⁰) gives infinite pixels. A photon moved far outside the
/// traced photons and the visible points (beyond the box around them grown by its own size)
/// can reach no pixel and is left out of the estimate without being counted as dropped.
pub trait PhotonEditor {
    /// Edits one iteration's caustic photons in place.
    fn edit(&mut self, ctx: &EditContext<'_>, groups: &mut [PhotonGroup]) -> Result<(), EditError>;
}

/// The editor that changes nothing (renders the plain caustic).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoEdit;

impl PhotonEditor for NoEdit {
    fn edit(&mut self, _: &EditContext<'_>, _: &mut [PhotonGroup]) -> Result<(), EditError> {
        Ok(())
    }
}

/// Any closure with the same signature is an editor.
impl<F> PhotonEditor for F
where
    F: FnMut(&EditContext<'_>, &mut [PhotonGroup]) -> Result<(), EditError>,
{
    fn edit(&mut self, ctx: &EditContext<'_>, groups: &mut [PhotonGroup]) -> Result<(), EditError> {
        self(ctx, groups)
    }
}
