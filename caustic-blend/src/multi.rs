//! Several caustics at once (paper §7, Fig. 5 and 7): one blend per source id.

use rayon::prelude::*;

use crate::seed::{Stream, derive};
use crate::{
    Blend, BlendError, BlendParams, Frame, FrameMetrics, Iteration, Photons, Target, What,
};

/// One [`Blend`] per source id, each with its own target, aligned to its own caustic.
///
/// Photons are split by id; each caustic is blended with its blend (seed derived from the
/// common seed and the id), and the frames are merged back: bijective frames in the input
/// order, plans sorted by photon. Photons whose id has no target are passed through unchanged
/// (position and flux constant in t), so caustics that are not edited stay as rendered.
///
/// ```
/// use caustic_blend::{BlendParams, MultiBlend, Photons, Target};
/// let mut pos = Vec::new();
/// for i in 0..200 {
///     let (a, r) = (i as f64 * 0.1, 0.3 + (i % 7) as f64 * 0.1);
///     pos.push([-3.0 + r * a.cos(), 0.5 * r * a.sin()]); // caustic 0 on the left
///     pos.push([3.0 + 0.5 * r * a.sin(), r * a.cos()]); // caustic 1 on the right
/// }
/// let ids: Vec<u32> = (0..400).map(|k| (k % 2) as u32).collect();
/// let photons = Photons::new(pos).ids(ids).unwrap();
/// let square: Vec<[f64; 2]> = (0..100).map(|k| [(k % 10) as f64, (k / 10) as f64]).collect();
/// let cross: Vec<[f64; 2]> = (0..100).map(|k| if k < 50 { [k as f64, 0.0] } else { [0.0, k as f64 - 75.0] }).collect();
/// let multi = MultiBlend::new(
///     &photons,
///     vec![(0, Target::points(square).unwrap()), (1, Target::points(cross).unwrap())],
///     BlendParams::new().subset(40),
/// )
/// .unwrap();
/// let it = multi.iteration(&photons, 0).unwrap();
/// let end = it.at(1.0).unwrap();
/// // each caustic stays on its own side
/// assert!(end.positions.iter().enumerate().all(|(k, p)| (p[0] < 0.0) == (k % 2 == 0)));
/// ```
#[derive(Debug, Clone)]
pub struct MultiBlend {
    blends: Vec<(u32, Blend)>,
}

impl MultiBlend {
    /// Build one blend per `(id, target)` from the source photons of that id.
    pub fn new(
        source: &Photons,
        targets: Vec<(u32, Target)>,
        params: BlendParams,
    ) -> Result<MultiBlend, BlendError> {
        let ids = source
            .source_ids()
            .ok_or(BlendError::MissingIds(What::Source))?;
        let mut seen = std::collections::HashSet::new();
        for (id, _) in &targets {
            if !seen.insert(*id) {
                return Err(BlendError::DuplicateId(*id));
            }
        }
        let blends = targets
            .into_par_iter()
            .map(|(id, target)| {
                let idx: Vec<usize> = (0..ids.len()).filter(|&k| ids[k] == id).collect();
                if idx.is_empty() {
                    return Err(BlendError::UnknownId(id));
                }
                let p = params.seed(derive(params.seed, Stream::Caustic, id as u64));
                Ok((id, Blend::new(&source.select(&idx)?, target, p)?))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(MultiBlend { blends })
    }

    /// The blends, by id.
    pub fn blends(&self) -> &[(u32, Blend)] {
        &self.blends
    }

    /// Mutable blends (to refit one caustic's spline for an animated target).
    pub fn blends_mut(&mut self) -> &mut [(u32, Blend)] {
        &mut self.blends
    }

    /// Iteration `index` of a photon set with ids (the caustics side by side, in parallel;
    /// the result does not depend on the number of threads).
    pub fn iteration(&self, photons: &Photons, index: u64) -> Result<MultiIteration, BlendError> {
        photons.validate(What::Photons)?;
        let ids = photons
            .source_ids()
            .ok_or(BlendError::MissingIds(What::Photons))?;
        let mut claimed = vec![false; photons.len()];
        let mut todo = Vec::with_capacity(self.blends.len());
        for (id, blend) in &self.blends {
            let idx: Vec<usize> = (0..ids.len()).filter(|&k| ids[k] == *id).collect();
            if idx.is_empty() {
                continue;
            }
            for &k in &idx {
                claimed[k] = true;
            }
            todo.push((*id, blend, idx));
        }
        // The caustics side by side: each refinement is sequential, and each caustic's
        // iteration depends on its own photons alone. The first error in order is returned.
        let done: Vec<Result<Part, BlendError>> = todo
            .into_par_iter()
            .map(|(id, blend, idx)| {
                let it = blend.iteration(&photons.select(&idx)?, index)?;
                Ok((id, idx, it))
            })
            .collect();
        let parts = done.into_iter().collect::<Result<Vec<_>, _>>()?;
        let passthrough: Vec<usize> = (0..photons.len()).filter(|&k| !claimed[k]).collect();
        Ok(MultiIteration {
            m: photons.len(),
            positions: photons.positions().to_vec(),
            flux: photons.flux().to_vec(),
            rgb: photons.rgb().map(|c| c.to_vec()),
            parts,
            passthrough,
        })
    }
}

/// One caustic's share of a [`MultiIteration`]: its id, its photons' indices, its iteration.
type Part = (u32, Vec<usize>, Iteration);

/// One iteration of a [`MultiBlend`].
#[derive(Debug)]
pub struct MultiIteration {
    m: usize,
    positions: Vec<crate::Point>,
    flux: Vec<f64>,
    rgb: Option<Vec<[f64; 3]>>,
    parts: Vec<Part>,
    passthrough: Vec<usize>,
}

impl MultiIteration {
    /// Each caustic's id, its photons' indices in the iteration's photons, and its iteration.
    pub fn parts(&self) -> impl Iterator<Item = (u32, &[usize], &Iteration)> {
        self.parts
            .iter()
            .map(|(id, idx, it)| (*id, idx.as_slice(), it))
    }

    /// Photons without a target (passed through unchanged).
    pub fn passthrough(&self) -> &[usize] {
        &self.passthrough
    }

    /// The merged frame at t.
    pub fn at(&self, t: f64) -> Result<Frame, BlendError> {
        let frames: Vec<Frame> = self
            .parts
            .iter()
            .map(|(_, _, it)| it.at(t))
            .collect::<Result<_, _>>()?;
        let bijective = frames.iter().all(|f| f.bijective);
        let coloured = self.rgb.is_some();
        // particles tagged with their global photon index
        let mut rows: Vec<(usize, crate::Point, f64, Option<[f64; 3]>)> = Vec::new();
        for ((_, idx, _), f) in self.parts.iter().zip(&frames) {
            for k in 0..f.len() {
                rows.push((
                    idx[f.source[k]],
                    f.positions[k],
                    f.flux[k],
                    f.rgb.as_ref().map(|c| c[k]),
                ));
            }
        }
        for &k in &self.passthrough {
            rows.push((
                k,
                self.positions[k],
                self.flux[k],
                self.rgb.as_ref().map(|c| c[k]),
            ));
        }
        // stable: a photon's particles keep their order
        rows.sort_by_key(|r| r.0);
        Ok(Frame {
            t,
            positions: rows.iter().map(|r| r.1).collect(),
            flux: rows.iter().map(|r| r.2).collect(),
            rgb: coloured.then(|| rows.iter().map(|r| r.3.unwrap_or([0.0; 3])).collect()),
            source: rows.iter().map(|r| r.0).collect(),
            bijective: bijective && rows.len() == self.m,
            seconds: frames.iter().map(|f| f.seconds).sum(),
        })
    }

    /// Each caustic's metrics at t, by id.
    pub fn metrics(&self, t: f64) -> Result<Vec<(u32, FrameMetrics)>, BlendError> {
        self.parts
            .iter()
            .map(|(id, _, it)| Ok((*id, it.metrics(&it.at(t)?)?)))
            .collect()
    }
}
