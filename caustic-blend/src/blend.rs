//! The blend: built once (alignment, subsets, assignment, spline), then one [`Iteration`] per
//! photon set, evaluated at any number of times t.

use std::collections::HashSet;
use std::sync::OnceLock;
use std::time::Instant;

use caustic_assign::{AssignInfo, Assigner, Assignment, Greedy, PaperGreedy};
use caustic_rbf::{RbfError, ThinPlateSpline, Tps};
use caustic_refine::{
    Bidirectional, FarthestClosest, InverseCdf, Matching, RandomPermutation, Refiner,
};
use caustic_target::{Affine2, Align, Sampler, Side, Spread, TargetError};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::baseline;
use crate::metrics::Structure;
use crate::path::{Path, linear};
use crate::seed::{Stream, derive};
use crate::target::KeyFrame;
use crate::{
    AssignMethod, BlendError, BlendParams, Photons, Point, RefineMethod, SubsetOptimizer, Target,
    What, params::MIN_SUBSET,
};

/// Points per parallel task in the per-photon passes (fixed, so results do not depend on
/// the number of threads; every output depends only on its own inputs anyway).
const CHUNK: usize = 4096;

/// How B̄ is drawn, so that it can be redrawn coherently for another key frame.
#[derive(Debug, Clone, PartialEq)]
enum SubsetDraw {
    /// ξ of the n image samples.
    Xi(Vec<[f64; 2]>),
    /// Indices into the point-set key frames.
    Indices(Vec<usize>),
}

/// The subset assignment and the spline of [`AssignMethod::Ours`].
#[derive(Debug, Clone)]
struct SubsetFit {
    /// Ā in the normalized frame (the spline's centers).
    centers: Vec<Point>,
    /// Indices of Ā in the build photons.
    source_indices: Vec<usize>,
    draw: SubsetDraw,
    /// B̄ of the fitted key frame, normalized frame, in draw order.
    targets: Vec<Point>,
    /// σ̄: centers[i] ↦ targets[perm[i]].
    perm: Vec<usize>,
    spline: ThinPlateSpline,
    key_frame: usize,
}

/// What building a [`Blend`] did and how long each step took.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildInfo {
    /// Photons the blend was built from.
    pub m: usize,
    /// Subset size n actually used (the parameter, clamped to the distinct source
    /// positions); 0 for the baselines, which use no subsets.
    pub subset: usize,
    /// The subset assignment's report (`ours` only).
    pub assign: Option<AssignInfo>,
    /// Seconds of the alignment.
    pub seconds_align: f64,
    /// Seconds drawing Ā and B̄.
    pub seconds_subsets: f64,
    /// Seconds of the subset assignment.
    pub seconds_assign: f64,
    /// Seconds of the spline fit.
    pub seconds_fit: f64,
    /// RMS of ‖y(ā_i) − b̄_σ̄(i)‖ over the subset, normalized frame (0 when interpolating;
    /// the subset's mean spacing is about 2/√n there).
    pub fit_rms: f64,
}

/// A caustic blend (paper §5.2–5.3): everything that is computed once.
///
/// [`Blend::new`] takes the source photons (in the caller's plane coordinates, the *source
/// frame*), a [`Target`] and [`BlendParams`], and
///
/// 1. **aligns** the target with the source ([`caustic_target::Align`]): its mean moves to
///    the source's, it is rotated by `angle`, scaled so its 3σ interval matches the source's,
///    and the optional user affine is applied. For images the target's mean and σ are the
///    exact moments of its density, not of a sample. A normalization N (translation and
///    uniform scale) then maps the bounding box of the source and the aligned target's
///    support into [−1, 1]² (paper §4: so that β is comparable across data sets). The
///    alignment is computed from key frame 0 and kept for all key frames.
/// 2. for `ours`: draws the random subsets Ā (n distinct source positions, or all of them
///    when the source has fewer; [`BuildInfo::subset`] reports the n used) and B̄ (n target
///    samples), assigns them with [`caustic_assign::Greedy`] (β), and fits the thin-plate
///    spline y: Ā ↦ B̄_σ̄ ([`caustic_rbf::ThinPlateSpline`]), all in the normalized frame.
///
/// Each new photon set (the renderer traces a fresh one every iteration; m may change) then
/// goes through [`Blend::iteration`]: m target samples from the iteration's seeded ξ, I = y(A),
/// the refinement h: I → B ([`caustic_refine`]), giving an [`Iteration`] that evaluates the
/// blended photons at any t ([`Iteration::at`]). Outputs are in the source frame.
///
/// **Baselines** (`lap`, `emd`, `sinkhorn`): following the paper (§8.1: "matching large photon
/// sets by LAP or EMD in each light transport iteration") they assign the *full* photon set
/// of each iteration to its target samples directly, with linear paths and no spline. Sets
/// larger than [`BlendParams::baseline_chunk`] (default 2000) are cut into equal random
/// chunks of photons and of samples, and each chunk pair is solved on its own: the block
/// diagonal approximation of the full problem, which is what makes 100k photons feasible at
/// all (one 2000² solve takes about a second). EMD transports the photons' fluxes onto the
/// samples' fluxes; with equal fluxes the optimal plan is a permutation (the Birkhoff
/// polytope's vertices), so EMD then equals LAP up to ties. Plans become particles
/// ([`Link`]), one per plan entry, each moving linearly and carrying its mass; a photon the
/// plan gives no mass (zero flux) gets one particle to the nearest sample of its chunk, so
/// every photon is in every frame (at its own position at t = 0).
///
/// ```
/// use caustic_blend::{Blend, BlendParams, Photons, Target};
/// use caustic_target::{Canvas, Shape};
/// let src: Vec<[f64; 2]> = (0..400)
///     .map(|i| { let a = i as f64 * 0.05; [a.cos() * (1.0 + 0.3 * (3.0 * a).sin()), a.sin()] })
///     .collect();
/// let photons = Photons::new(src.clone());
/// let star = Target::luma(&Canvas::new(64, 64).shape(Shape::Star).unwrap());
/// let blend = Blend::new(&photons, star, BlendParams::new().subset(50)).unwrap();
/// let it = blend.iteration(&photons, 0).unwrap();
/// let start = it.at(0.0).unwrap();
/// assert_eq!(start.positions, src); // t = 0 is the source, bit for bit
/// let end = it.at(1.0).unwrap();
/// let b = it.target_points();
/// assert!(end.positions.iter().zip(it.perm().unwrap()).all(|(p, &j)| *p == b[j]));
/// let mid = it.at(0.5).unwrap();
/// let total: f64 = mid.flux.iter().sum();
/// assert!((total - 1.0).abs() < 1e-12); // flux is preserved
/// ```
#[derive(Debug, Clone)]
pub struct Blend {
    params: BlendParams,
    target: Target,
    to_source: Affine2,
    normalize: Affine2,
    denormalize: Affine2,
    fit: Option<SubsetFit>,
    info: BuildInfo,
}

impl Blend {
    /// Align, draw subsets, assign and fit (see the type's docs).
    pub fn new(source: &Photons, target: Target, params: BlendParams) -> Result<Blend, BlendError> {
        params.validate()?;
        source.validate(What::Source)?;
        let t0 = Instant::now();
        let (to_source, normalize) = align(&params, source.positions(), &target)?;
        let denormalize = normalize
            .inverse()
            .ok_or_else(|| TargetError::BadAffine(format!("{normalize:?} (normalization)")))?;
        let mut info = BuildInfo {
            m: source.len(),
            subset: 0,
            assign: None,
            seconds_align: t0.elapsed().as_secs_f64(),
            seconds_subsets: 0.0,
            seconds_assign: 0.0,
            seconds_fit: 0.0,
            fit_rms: 0.0,
        };
        let mut blend = Blend {
            params,
            target,
            to_source,
            normalize,
            denormalize,
            fit: None,
            info: info.clone(),
        };
        if params.method == AssignMethod::Ours {
            let fit = blend.fit_subsets(source, 0, &mut info)?;
            blend.fit = Some(fit);
        }
        blend.info = info;
        Ok(blend)
    }

    fn fit_subsets(
        &self,
        source: &Photons,
        key: usize,
        info: &mut BuildInfo,
    ) -> Result<SubsetFit, BlendError> {
        let p = &self.params;
        let t = Instant::now();
        let source_indices = pick_distinct(
            source.positions(),
            p.subset,
            derive(p.seed, Stream::SubsetSource, 0),
        )?;
        let n = source_indices.len();
        let centers: Vec<Point> = source_indices
            .iter()
            .map(|&i| self.normalize.apply(source.positions()[i]))
            .collect();
        let tseed = derive(p.seed, Stream::SubsetTarget, 0);
        let draw = match self.target.key_frame(key)? {
            KeyFrame::Image(_) => {
                SubsetDraw::Xi(Sampler::new(n).seed(tseed).stratified(p.stratified).xi()?)
            }
            KeyFrame::Points { points, .. } => {
                SubsetDraw::Indices(crate::target::draw_indices(points.len(), n, tseed))
            }
        };
        let targets = self.subset_targets(&draw, key)?;
        info.subset = n;
        info.seconds_subsets = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let assignment = assign_subsets(p, 0, &centers, &targets)?;
        info.seconds_assign = t.elapsed().as_secs_f64();
        info.assign = Some(assignment.info.clone());
        let t = Instant::now();
        let perm = assignment.perm;
        let values: Vec<Point> = perm.iter().map(|&j| targets[j]).collect();
        let spline = Tps::new()
            .smoothing(p.smoothing)
            .fit(&centers, &values)
            .map_err(|e| match e {
                RbfError::Collinear { .. } => BlendError::DegenerateSource {
                    shape: "all lie on one line",
                },
                RbfError::OnConic { .. } => BlendError::DegenerateSource {
                    shape: "all lie on one conic",
                },
                e => BlendError::Spline(e),
            })?;
        info.seconds_fit = t.elapsed().as_secs_f64();
        info.fit_rms = fit_rms(&spline, &centers, &values)?;
        Ok(SubsetFit {
            centers,
            source_indices,
            draw,
            targets,
            perm,
            spline,
            key_frame: key,
        })
    }

    /// B̄ of key frame `key` in the normalized frame.
    fn subset_targets(&self, draw: &SubsetDraw, key: usize) -> Result<Vec<Point>, BlendError> {
        let to_norm = self.to_source.then(&self.normalize);
        Ok(match (draw, self.target.key_frame(key)?) {
            (SubsetDraw::Xi(xi), KeyFrame::Image(d)) => xi
                .iter()
                .map(|&u| to_norm.apply(d.sample_point(u)))
                .collect(),
            (SubsetDraw::Indices(idx), KeyFrame::Points { points, .. }) => {
                idx.iter().map(|&k| to_norm.apply(points[k])).collect()
            }
            _ => {
                return Err(BlendError::BadTarget(format!(
                    "key frame {key} is not of the kind the subsets were drawn from"
                )));
            }
        })
    }

    /// Refit the spline y for key frame `key` of an animated target, keeping the subset
    /// assignment σ̄: the same ξ (images) or the same indices (point sets) give B̄ of that key
    /// frame, and y is fitted to Ā ↦ B̄_σ̄ again (paper §7: frame coherence). A no-op for the
    /// baselines. Until called, y stays fitted to the key frame it was last fitted for.
    pub fn refit(&mut self, key: usize) -> Result<(), BlendError> {
        let Some(fit) = &self.fit else {
            self.target.key_frame(key)?;
            return Ok(());
        };
        let t = Instant::now();
        let targets = self.subset_targets(&fit.draw, key)?;
        let values: Vec<Point> = fit.perm.iter().map(|&j| targets[j]).collect();
        let spline = Tps::new()
            .smoothing(self.params.smoothing)
            .fit(&fit.centers, &values)?;
        let seconds = t.elapsed().as_secs_f64();
        self.info.fit_rms = fit_rms(&spline, &fit.centers, &values)?;
        let fit = self.fit.as_mut().expect("checked above");
        fit.targets = targets;
        fit.spline = spline;
        fit.key_frame = key;
        self.info.seconds_fit = seconds;
        Ok(())
    }

    /// Redo the subset assignment against key frame `key` (new σ̄, same Ā and the same ξ or
    /// indices for B̄) and refit y. Use when a key frame differs too much for σ̄ to carry.
    pub fn reassign(&mut self, key: usize) -> Result<(), BlendError> {
        let Some(fit) = &self.fit else {
            self.target.key_frame(key)?;
            return Ok(());
        };
        let t = Instant::now();
        let targets = self.subset_targets(&fit.draw, key)?;
        let assignment = assign_subsets(&self.params, key, &fit.centers, &targets)?;
        let seconds_assign = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let values: Vec<Point> = assignment.perm.iter().map(|&j| targets[j]).collect();
        let spline = Tps::new()
            .smoothing(self.params.smoothing)
            .fit(&fit.centers, &values)?;
        self.info.seconds_fit = t.elapsed().as_secs_f64();
        self.info.fit_rms = fit_rms(&spline, &fit.centers, &values)?;
        self.info.seconds_assign = seconds_assign;
        self.info.assign = Some(assignment.info.clone());
        let fit = self.fit.as_mut().expect("checked above");
        fit.targets = targets;
        fit.perm = assignment.perm;
        fit.spline = spline;
        fit.key_frame = key;
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &BlendParams {
        &self.params
    }

    /// The target.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// What building did, with timings.
    pub fn info(&self) -> &BuildInfo {
        &self.info
    }

    /// The map from the target's own coordinates into the source frame (alignment steps 1–4).
    pub fn target_to_source(&self) -> Affine2 {
        self.to_source
    }

    /// N: the source frame to the normalized [−1, 1]² frame where assignment, spline and
    /// refinement compute.
    pub fn normalization(&self) -> Affine2 {
        self.normalize
    }

    /// The box `[[x_min, y_min], [x_max, y_max]]` of the source frame that N maps onto
    /// [−1, 1]²: it holds the source and the aligned target (a good default view).
    pub fn view_bounds(&self) -> [[f64; 2]; 2] {
        let lo = self.denormalize.apply([-1.0, -1.0]);
        let hi = self.denormalize.apply([1.0, 1.0]);
        [
            [lo[0].min(hi[0]), lo[1].min(hi[1])],
            [lo[0].max(hi[0]), lo[1].max(hi[1])],
        ]
    }

    /// The spline y in the normalized frame (`ours` only).
    pub fn spline(&self) -> Option<&ThinPlateSpline> {
        self.fit.as_ref().map(|f| &f.spline)
    }

    /// y mapped to the source frame, `N⁻¹ ∘ y ∘ N`, at one point (`ours` only).
    pub fn spline_at(&self, p: Point) -> Result<Option<Point>, BlendError> {
        match &self.fit {
            None => Ok(None),
            Some(f) => {
                let q = f.spline.evaluate_point(self.normalize.apply(p))?;
                Ok(Some(self.denormalize.apply(q)))
            }
        }
    }

    /// Ā (source frame) and B̄_σ̄ (source frame, the spline's values), pairwise (`ours`
    /// only).
    pub fn subset_pairs(&self) -> Option<(Vec<Point>, Vec<Point>)> {
        self.fit.as_ref().map(|f| {
            let a = f
                .centers
                .iter()
                .map(|&c| self.denormalize.apply(c))
                .collect();
            let b = f
                .perm
                .iter()
                .map(|&j| self.denormalize.apply(f.targets[j]))
                .collect();
            (a, b)
        })
    }

    /// Indices of Ā in the photons the blend was built from (`ours` only).
    pub fn subset_indices(&self) -> Option<&[usize]> {
        self.fit.as_ref().map(|f| f.source_indices.as_slice())
    }

    /// The key frame y is currently fitted to (`ours`), or 0.
    pub fn fitted_key_frame(&self) -> usize {
        self.fit.as_ref().map_or(0, |f| f.key_frame)
    }

    /// Blend iteration `index` of a photon set against the key frame y is fitted to.
    pub fn iteration(&self, photons: &Photons, index: u64) -> Result<Iteration, BlendError> {
        self.iteration_key(photons, index, self.fitted_key_frame())
    }

    /// Blend iteration `index` of a photon set against key frame `key`.
    ///
    /// Target samples come from the ξ of iteration `index` (seeded by the blend's seed), the
    /// same ξ for every key frame: sample i of iteration k is the same ξ pushed through each
    /// key frame (frame coherence, paper §7). Different iterations get independent ξ, so a
    /// progressive render converges to the target. The spline is the one last fitted
    /// ([`Blend::refit`]).
    pub fn iteration_key(
        &self,
        photons: &Photons,
        index: u64,
        key: usize,
    ) -> Result<Iteration, BlendError> {
        photons.validate(What::Photons)?;
        let frame = self.target.key_frame(key)?;
        let m = photons.len();
        let total = photons.total_flux();
        let p = &self.params;

        let t = Instant::now();
        let samples = frame.sample(m, derive(p.seed, Stream::Sample, index), p.stratified)?;
        let (target, target_norm): (Vec<Point>, Vec<Point>) = samples
            .points
            .par_iter()
            .with_min_len(CHUNK)
            .map(|&b| {
                let s = self.to_source.apply(b);
                (s, self.normalize.apply(s))
            })
            .unzip();
        let target_flux: Vec<f64> = samples.share.iter().map(|s| s * total).collect();
        let seconds_sample = t.elapsed().as_secs_f64();

        let source_norm: Vec<Point> = photons
            .positions()
            .par_iter()
            .with_min_len(CHUNK)
            .map(|&a| self.normalize.apply(a))
            .collect();

        let mut info = IterationInfo {
            index,
            key_frame: key,
            m,
            particles: m,
            method: p.method,
            refine: (p.method == AssignMethod::Ours).then_some(p.refine),
            seconds_sample,
            seconds_evaluate: 0.0,
            seconds_refine: 0.0,
            seconds_assign: 0.0,
        };
        let (mid, links) = match &self.fit {
            Some(fit) => {
                let t = Instant::now();
                let mut inter = vec![[0.0; 2]; m];
                fit.spline.evaluate_into(&source_norm, &mut inter)?;
                info.seconds_evaluate = t.elapsed().as_secs_f64();
                let t = Instant::now();
                let refinement = match p.refine {
                    RefineMethod::FarthestClosest => {
                        FarthestClosest::new().refine(&inter, &target_norm)
                    }
                    RefineMethod::Random => RandomPermutation::new()
                        .seed(derive(p.seed, Stream::Refine, index))
                        .refine(&inter, &target_norm),
                    RefineMethod::InverseCdf => InverseCdf::new().refine(&inter, &target_norm),
                    RefineMethod::Bidirectional => {
                        Bidirectional::new().refine(&inter, &target_norm)
                    }
                }?;
                let links = match refinement.matching {
                    Matching::Bijection(perm) => Links::Perm(perm),
                    Matching::Plan(entries) => Links::Plan(
                        entries
                            .iter()
                            .map(|e| Link {
                                i: e.i,
                                j: e.j,
                                from: photons.flux()[e.i] * e.weight,
                                to: target_flux[e.j] * e.target_weight,
                            })
                            .collect(),
                    ),
                };
                info.seconds_refine = t.elapsed().as_secs_f64();
                let mid: Vec<Point> = inter
                    .par_iter()
                    .with_min_len(CHUNK)
                    .map(|&q| self.denormalize.apply(q))
                    .collect();
                (Some(mid), links)
            }
            None => {
                let t = Instant::now();
                let links = baseline::assign(
                    p,
                    &source_norm,
                    photons.flux(),
                    &target_norm,
                    &target_flux,
                    derive(p.seed, Stream::Chunks, index),
                )?;
                info.seconds_assign = t.elapsed().as_secs_f64();
                (None, links)
            }
        };
        if let Links::Plan(l) = &links {
            info.particles = l.len();
        }
        Ok(Iteration {
            w: p.w,
            source: photons.positions().to_vec(),
            flux: photons.flux().to_vec(),
            rgb: photons.rgb().map(|c| c.to_vec()),
            mid,
            target,
            target_flux,
            links,
            info,
            structure: OnceLock::new(),
        })
    }
}

/// The subset assignment σ̄ of key frame `key` by the chosen optimizer (Greedy's seed is
/// derived per key frame; Alg. 1 starts from the identity and draws nothing).
fn assign_subsets(
    p: &BlendParams,
    key: usize,
    centers: &[Point],
    targets: &[Point],
) -> Result<Assignment, BlendError> {
    Ok(match p.optimizer {
        SubsetOptimizer::Greedy => Greedy::new()
            .beta(p.beta)
            .seed(derive(p.seed, Stream::Greedy, key as u64))
            .assign(centers, targets)?,
        SubsetOptimizer::PaperGreedy => PaperGreedy::new().beta(p.beta).assign(centers, targets)?,
    })
}

/// RMS distance between the spline at its centers and the values asked for.
fn fit_rms(
    spline: &ThinPlateSpline,
    centers: &[Point],
    values: &[Point],
) -> Result<f64, BlendError> {
    let got = spline.evaluate(centers)?;
    let ss: f64 = got
        .iter()
        .zip(values)
        .map(|(g, v)| (g[0] - v[0]).powi(2) + (g[1] - v[1]).powi(2))
        .sum();
    Ok((ss / centers.len() as f64).sqrt())
}

/// Alignment steps 1–4 (`to_source`) and the normalization N of step 5.
fn align(
    params: &BlendParams,
    source: &[Point],
    target: &Target,
) -> Result<(Affine2, Affine2), BlendError> {
    crate::photons::check_extent(source, What::Source)?;
    if let KeyFrame::Points { points, .. } = target.key_frame(0)? {
        crate::photons::check_extent(points, What::Target)?;
    }
    let sa = Spread::of(source, Side::Source)?;
    let sb = target.spread(0)?;
    let mut al = Align::new().angle(params.angle);
    if let Some(u) = params.affine {
        al = al.affine(u);
    }
    let to_source = al.target_to_source(&sa, &sb)?;
    let hull = target.support_hull_points(0)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in source
        .iter()
        .copied()
        .chain(hull.iter().map(|&q| to_source.apply(q)))
    {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let half = (hi[0] - lo[0]).max(hi[1] - lo[1]) / 2.0;
    if !(half > 0.0 && half.is_finite()) {
        return Err(TargetError::DegenerateSpread(Side::Source).into());
    }
    let center = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let normalize = Affine2::translate([-center[0], -center[1]]).then(&Affine2::scale(1.0 / half));
    Ok((to_source, normalize))
}

/// Up to `n` indices of distinct positions, in a seeded random order.
fn pick_distinct(points: &[Point], n: usize, seed: u64) -> Result<Vec<usize>, BlendError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..points.len()).collect();
    let mut seen = HashSet::new();
    let mut out = Vec::with_capacity(n.min(points.len()));
    for k in 0..order.len() {
        if out.len() == n {
            break;
        }
        let j = rng.random_range(k..order.len());
        order.swap(k, j);
        let p = points[order[k]];
        // +0.0 turns −0.0 into 0.0: equal coordinates are one position
        if seen.insert(((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())) {
            out.push(order[k]);
        }
    }
    if out.len() < MIN_SUBSET {
        return Err(BlendError::TooFewDistinct {
            distinct: out.len(),
            needed: MIN_SUBSET,
        });
    }
    Ok(out)
}

/// One particle of a non-bijective map: it starts at source photon `i`, ends at target
/// sample `j`, and carries flux `(1 − t)·from + t·to`.
///
/// Refinement plans (`bidirectional`): `from` = φ_A,i / out-degree(i), `to` = φ_B,j × its
/// share of j's incoming edges. Transport plans (`emd`, `sinkhorn`; displacement
/// interpolation): `from` and `to` are the plan's mass scaled to the photon's and the
/// sample's flux (equal up to the plan's marginal error); a photon without plan mass has one
/// link to its nearest sample with `from` = its flux (0 for a photon of zero flux), `to` = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Source photon.
    pub i: usize,
    /// Target sample.
    pub j: usize,
    /// Flux at t = 0.
    pub from: f64,
    /// Flux at t = 1.
    pub to: f64,
}

/// The map g of an iteration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Links {
    /// Bijection: photon i ↦ sample perm[i].
    Perm(Vec<usize>),
    /// Particles sorted by (i, j).
    Plan(Vec<Link>),
}

/// Timings and sizes of one iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationInfo {
    /// The iteration index (selects the ξ).
    pub index: u64,
    /// The key frame sampled.
    pub key_frame: usize,
    /// Photons.
    pub m: usize,
    /// Particles of a frame (m for bijective methods, plan entries otherwise).
    pub particles: usize,
    /// Assignment method.
    pub method: AssignMethod,
    /// Refinement method (`ours` only).
    pub refine: Option<RefineMethod>,
    /// Seconds sampling the target (and mapping the samples into the frames).
    pub seconds_sample: f64,
    /// Seconds evaluating y at the photons (`ours`).
    pub seconds_evaluate: f64,
    /// Seconds of the refinement h (`ours`).
    pub seconds_refine: f64,
    /// Seconds of the full-set assignment (baselines).
    pub seconds_assign: f64,
}

/// Blended photons at one time t, in the source frame.
///
/// For bijective maps (`ours` with a bijective refinement, `lap`) there is one photon per
/// source photon, in source order (`source[k] = k`). For plans there is one particle per
/// link, sorted by source photon.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// The time.
    pub t: f64,
    /// Positions a'(t).
    pub positions: Vec<Point>,
    /// Scalar fluxes φ(t) (luminance for coloured photons).
    pub flux: Vec<f64>,
    /// Linear RGB fluxes, when the photons are coloured: each particle keeps its photon's
    /// chromaticity and takes the blended luminance, `rgb(t) = rgb_A · φ(t) / φ_A` (grey,
    /// `φ(t)·(1, 1, 1)`, for a photon of zero flux). At t = 0 a bijective frame returns the
    /// source colours exactly. So the total luminance is preserved at every t, and the
    /// photons' colours survive into the target shape (the target only prescribes
    /// irradiance, paper §7).
    pub rgb: Option<Vec<[f64; 3]>>,
    /// The source photon of each particle.
    pub source: Vec<usize>,
    /// Whether the frame has one photon per source photon in source order.
    pub bijective: bool,
    /// Seconds evaluating the paths.
    pub seconds: f64,
}

impl Frame {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the frame is empty.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Σ flux.
    pub fn total_flux(&self) -> f64 {
        self.flux.iter().sum()
    }

    /// The fields are public, so a frame built by hand can have per-particle arrays of
    /// different lengths: a typed error, not an index panic.
    fn check_len(&self, values: usize, name: &'static str) -> Result<(), BlendError> {
        crate::photons::check_len(What::Frame, self.len(), values, name)
    }

    /// Rows `(x, y, flux, source index)`, the layout of `frame_NNN.npy`. A
    /// [`BlendError::LengthMismatch`] when `flux` or `source` is not one per position.
    pub fn rows(&self) -> Result<Vec<[f64; 4]>, BlendError> {
        self.check_len(self.flux.len(), "fluxes")?;
        self.check_len(self.source.len(), "source indices")?;
        Ok((0..self.len())
            .map(|k| {
                [
                    self.positions[k][0],
                    self.positions[k][1],
                    self.flux[k],
                    self.source[k] as f64,
                ]
            })
            .collect())
    }

    /// One position per source photon: the frame itself when bijective, otherwise the
    /// flux-weighted mean of each photon's particles (the plan's barycentric projection;
    /// equal weights where a photon's particles carry no flux). `m` = number of photons.
    /// Frames of an [`Iteration`] have a particle for every photon; in a frame built by hand
    /// a photon without one gets NaN (which the metrics reject). A
    /// [`BlendError::LengthMismatch`] when `flux` or `source` is not one per position, an
    /// [`BlendError::IndexOutOfRange`] when a source index is not below `m`.
    pub fn per_photon(&self, m: usize) -> Result<Vec<Point>, BlendError> {
        if self.bijective && self.len() == m {
            return Ok(self.positions.clone());
        }
        self.check_len(self.flux.len(), "fluxes")?;
        self.check_len(self.source.len(), "source indices")?;
        if let Some(&index) = self.source.iter().find(|&&i| i >= m) {
            return Err(BlendError::IndexOutOfRange {
                name: "source index",
                index,
                len: m,
            });
        }
        let mut acc = vec![[0.0f64; 3]; m];
        let mut cnt = vec![[0.0f64; 3]; m];
        for k in 0..self.len() {
            let (i, p, f) = (self.source[k], self.positions[k], self.flux[k]);
            acc[i][0] += f * p[0];
            acc[i][1] += f * p[1];
            acc[i][2] += f;
            cnt[i][0] += p[0];
            cnt[i][1] += p[1];
            cnt[i][2] += 1.0;
        }
        Ok((0..m)
            .map(|i| {
                if acc[i][2] > 0.0 {
                    [acc[i][0] / acc[i][2], acc[i][1] / acc[i][2]]
                } else if cnt[i][2] > 0.0 {
                    [cnt[i][0] / cnt[i][2], cnt[i][1] / cnt[i][2]]
                } else {
                    [f64::NAN, f64::NAN]
                }
            })
            .collect())
    }
}

/// Structure metrics of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameMetrics {
    /// The time.
    pub t: f64,
    /// Share of 8-nearest source neighbourhoods kept ([`crate::metrics`]).
    pub knn_preservation: f64,
    /// Share of source Delaunay edges stretched more than 3×.
    pub tearing: f64,
    /// Mean arc length travelled from 0 to t, source-frame units.
    pub mean_path_length: f64,
}

/// One iteration of a blend: a photon set, its target samples and the map between them.
#[derive(Debug)]
pub struct Iteration {
    w: f64,
    source: Vec<Point>,
    flux: Vec<f64>,
    rgb: Option<Vec<[f64; 3]>>,
    /// y(a) in the source frame (`ours`).
    mid: Option<Vec<Point>>,
    target: Vec<Point>,
    target_flux: Vec<f64>,
    links: Links,
    info: IterationInfo,
    structure: OnceLock<Result<Structure, BlendError>>,
}

impl Iteration {
    /// Number of photons.
    pub fn len(&self) -> usize {
        self.source.len()
    }

    /// Whether there are no photons (never: an iteration needs at least one).
    pub fn is_empty(&self) -> bool {
        self.source.is_empty()
    }

    /// Timings and sizes.
    pub fn info(&self) -> &IterationInfo {
        &self.info
    }

    /// The path weight w in use.
    pub fn w(&self) -> f64 {
        self.w
    }

    /// Use another path weight w ∈ [0, 1] for later frames (Fig. 11 compares them on one
    /// iteration).
    pub fn set_w(&mut self, w: f64) -> Result<(), BlendError> {
        if !(0.0..=1.0).contains(&w) {
            return Err(BlendError::BadParameter {
                name: "w",
                value: w,
                expected: "a path weight in [0, 1]",
            });
        }
        self.w = w;
        Ok(())
    }

    /// The photons' positions (source frame).
    pub fn source_points(&self) -> &[Point] {
        &self.source
    }

    /// The photons' fluxes.
    pub fn source_flux(&self) -> &[f64] {
        &self.flux
    }

    /// The target samples B (source frame): the t = 1 positions.
    pub fn target_points(&self) -> &[Point] {
        &self.target
    }

    /// The target samples' fluxes φ_B (Σ = the photons' total flux).
    pub fn target_flux(&self) -> &[f64] {
        &self.target_flux
    }

    /// I = y(A) in the source frame (`ours`), the paths' middle control points.
    pub fn mid_points(&self) -> Option<&[Point]> {
        self.mid.as_deref()
    }

    /// The permutation g (photon i ↦ sample `perm[i]`) of bijective maps.
    pub fn perm(&self) -> Option<&[usize]> {
        match &self.links {
            Links::Perm(p) => Some(p),
            Links::Plan(_) => None,
        }
    }

    /// The particles of a plan (sorted by photon), for non-bijective maps.
    pub fn plan(&self) -> Option<&[Link]> {
        match &self.links {
            Links::Perm(_) => None,
            Links::Plan(l) => Some(l),
        }
    }

    /// Whether frames have one photon per source photon.
    pub fn is_bijective(&self) -> bool {
        matches!(self.links, Links::Perm(_))
    }

    #[inline]
    fn position(&self, i: usize, j: usize, t: f64) -> Point {
        let (a, b) = (self.source[i], self.target[j]);
        match &self.mid {
            Some(mid) if self.w > 0.0 => Path::new(a, mid[i], b).at(t, self.w),
            _ => linear(a, b, t),
        }
    }

    /// The blended frame at time t ∈ [0, 1].
    ///
    /// t = 0 returns the source positions, fluxes and colours bit for bit (for plans: each
    /// particle at its photon's exact position with its share of the flux); t = 1 returns the
    /// target samples (`target_points()[g(i)]`) and their fluxes exactly.
    pub fn at(&self, t: f64) -> Result<Frame, BlendError> {
        let mut f = Frame::default();
        self.at_into(t, &mut f)?;
        Ok(f)
    }

    /// [`Iteration::at`] into a caller's frame (its buffers are reused).
    pub fn at_into(&self, t: f64, out: &mut Frame) -> Result<(), BlendError> {
        if !(0.0..=1.0).contains(&t) {
            return Err(BlendError::BadTime(t));
        }
        let start = Instant::now();
        let s = 1.0 - t;
        out.t = t;
        match &self.links {
            Links::Perm(perm) => {
                let m = perm.len();
                out.bijective = true;
                out.source.clear();
                out.source.extend(0..m);
                if t == 0.0 {
                    out.positions.clone_from(&self.source);
                    out.flux.clone_from(&self.flux);
                    out.rgb.clone_from(&self.rgb);
                    out.seconds = start.elapsed().as_secs_f64();
                    return Ok(());
                }
                out.positions.resize(m, [0.0; 2]);
                out.flux.resize(m, 0.0);
                out.positions
                    .par_chunks_mut(CHUNK)
                    .zip(out.flux.par_chunks_mut(CHUNK))
                    .enumerate()
                    .for_each(|(c, (pos, fl))| {
                        for (k, (p, f)) in pos.iter_mut().zip(fl.iter_mut()).enumerate() {
                            let i = c * CHUNK + k;
                            let j = perm[i];
                            if t == 1.0 {
                                *p = self.target[j];
                                *f = self.target_flux[j];
                            } else {
                                *p = self.position(i, j, t);
                                *f = s * self.flux[i] + t * self.target_flux[j];
                            }
                        }
                    });
            }
            Links::Plan(links) => {
                let n = links.len();
                out.bijective = false;
                out.source.clear();
                out.source.extend(links.iter().map(|l| l.i));
                out.positions.resize(n, [0.0; 2]);
                out.flux.resize(n, 0.0);
                out.positions
                    .par_chunks_mut(CHUNK)
                    .zip(out.flux.par_chunks_mut(CHUNK))
                    .enumerate()
                    .for_each(|(c, (pos, fl))| {
                        for (k, (p, f)) in pos.iter_mut().zip(fl.iter_mut()).enumerate() {
                            let l = links[c * CHUNK + k];
                            if t == 0.0 {
                                *p = self.source[l.i];
                                *f = l.from;
                            } else if t == 1.0 {
                                *p = self.target[l.j];
                                *f = l.to;
                            } else {
                                *p = self.position(l.i, l.j, t);
                                *f = s * l.from + t * l.to;
                            }
                        }
                    });
            }
        }
        out.rgb = self.rgb.as_ref().map(|rgb| {
            out.source
                .par_iter()
                .with_min_len(CHUNK)
                .zip(out.flux.par_iter())
                .map(|(&i, &f)| {
                    let (c, fa) = (rgb[i], self.flux[i]);
                    if fa > 0.0 {
                        let k = f / fa;
                        [c[0] * k, c[1] * k, c[2] * k]
                    } else {
                        [f, f, f]
                    }
                })
                .collect()
        });
        out.seconds = start.elapsed().as_secs_f64();
        Ok(())
    }

    /// Mean over photons of the arc length travelled from 0 to t (source-frame units).
    /// Plan particles count with their share of their photon (`from / φ_A`, or evenly when
    /// the photon has no flux), so every photon weighs 1.
    pub fn mean_path_length(&self, t: f64) -> Result<f64, BlendError> {
        if !(0.0..=1.0).contains(&t) {
            return Err(BlendError::BadTime(t));
        }
        let len = |i: usize, j: usize| {
            let (a, b) = (self.source[i], self.target[j]);
            match &self.mid {
                Some(mid) if self.w > 0.0 => Path::new(a, mid[i], b).length(t, self.w),
                _ => t * (b[0] - a[0]).hypot(b[1] - a[1]),
            }
        };
        let m = self.len();
        let total: f64 = match &self.links {
            Links::Perm(perm) => {
                let per: Vec<f64> = (0..m)
                    .into_par_iter()
                    .with_min_len(CHUNK)
                    .map(|i| len(i, perm[i]))
                    .collect();
                per.iter().sum()
            }
            Links::Plan(links) => {
                let mut degree = vec![0usize; m];
                for l in links {
                    degree[l.i] += 1;
                }
                let per: Vec<f64> = links
                    .par_iter()
                    .with_min_len(CHUNK)
                    .map(|l| {
                        let share = if self.flux[l.i] > 0.0 {
                            l.from / self.flux[l.i]
                        } else {
                            1.0 / degree[l.i] as f64
                        };
                        share * len(l.i, l.j)
                    })
                    .collect();
                per.iter().sum()
            }
        };
        Ok(total / m as f64)
    }

    /// The source side of the structure metrics, computed on first use.
    pub fn structure(&self) -> Result<&Structure, BlendError> {
        self.structure
            .get_or_init(|| Structure::new(&self.source))
            .as_ref()
            .map_err(|e| e.clone())
    }

    /// kNN preservation, tearing (on [`Frame::per_photon`] positions) and mean path length
    /// of a frame of this iteration.
    pub fn metrics(&self, frame: &Frame) -> Result<FrameMetrics, BlendError> {
        let s = self.structure()?;
        let pos = frame.per_photon(self.len())?;
        Ok(FrameMetrics {
            t: frame.t,
            knn_preservation: s.knn_preservation(&pos)?,
            tearing: s.tearing(&pos)?,
            mean_path_length: self.mean_path_length(frame.t)?,
        })
    }
}
