//! The blend's parameters, with their documented defaults.

use caustic_target::Affine2;

use crate::{AssignMethod, BlendError, RefineMethod, SubsetOptimizer};

/// Default subset size n (paper §5.2, §8.6).
pub const DEFAULT_SUBSET: usize = 300;
/// Default path weight w (paper §8.4: "we recommend the half-way blend w = 0.5").
pub const DEFAULT_W: f64 = 0.5;
/// Default largest set one baseline solve (LAP, EMD, Sinkhorn) assigns at once.
pub const DEFAULT_BASELINE_CHUNK: usize = 2000;
/// Default Sinkhorn regularization ε (in units of the normalized [−1, 1]² frame).
pub const DEFAULT_SINKHORN_REG: f64 = 1e-2;
/// Default smoothing λ of the subset spline, in the normalized [−1, 1]² frame (our choice;
/// the paper interpolates, λ = 0).
///
/// Ā and B̄ are independent random samples, so even a perfect assignment pairs each ā with a
/// b̄ that is off the ideal smooth map by about one subset spacing, in a random direction. An
/// interpolating spline reproduces that jitter and folds (I = y(A) shreds into creases); a
/// little smoothing averages it out. On the Fig. 8 case (C → S and S → C, m = 2000, w = 0.5,
/// 3 seeds) λ = 10⁻² raised the kNN preservation at t = 0.4 from 0.56 to 0.66 (C → S) and
/// from 0.43 to 0.50 (S → C) and cut tearing from 0.17 to 0.10 and from 0.21 to 0.11; larger
/// λ keeps improving the metrics slowly (0.69 / 0.52 at 10⁻¹) but leaves I a blob far from
/// the target, so the refinement does more of the motion. t = 1 is exact for any λ.
pub const DEFAULT_SMOOTHING: f64 = 1e-2;
/// Default relative prune level of plan particles (see [`BlendParams::plan_prune`]).
pub const DEFAULT_PLAN_PRUNE: f64 = 1e-3;

/// Parameters of a [`crate::Blend`].
///
/// | parameter | default | meaning |
/// |---|---|---|
/// | [`beta`](Self::beta) | 4·10⁻⁴ | β of the subset energy (paper §5.1, §8.4) |
/// | [`subset`](Self::subset) | 300 | subset size n (clamped to the distinct source positions) |
/// | [`w`](Self::w) | 0.5 | path weight: 0 linear, 1 the spline through y(a) |
/// | [`method`](Self::method) | `ours` | assignment method |
/// | [`optimizer`](Self::optimizer) | `greedy` | subset optimizer of `ours` (`paper-greedy`: Alg. 1) |
/// | [`refine`](Self::refine) | `farthest-closest` | refinement of `ours` |
/// | [`seed`](Self::seed) | 0 | every random choice (subsets, ξ, Greedy, random refinement, chunks) |
/// | [`angle`](Self::angle) | 0 | rotation of the target about its mean, radians (counter-clockwise) |
/// | [`affine`](Self::affine) | none | user affine after the 3σ scale match |
/// | [`stratified`](Self::stratified) | false | stratified ξ for the target samples (the paper draws i.i.d.) |
/// | [`baseline_chunk`](Self::baseline_chunk) | 2000 | largest set one LAP/EMD/Sinkhorn solve takes |
/// | [`sinkhorn_reg`](Self::sinkhorn_reg) | 10⁻² | Sinkhorn ε |
/// | [`plan_prune`](Self::plan_prune) | 10⁻³ | drop plan particles below this share of their photon's largest |
/// | [`smoothing`](Self::smoothing) | 10⁻² | smoothing λ of the subset spline ([`DEFAULT_SMOOTHING`]; 0 interpolates) |
///
/// ```
/// use caustic_blend::{AssignMethod, BlendParams};
/// let p = BlendParams::new().beta(2e-4).w(1.0).method(AssignMethod::Lap).seed(3);
/// assert_eq!(p.get_beta(), 2e-4);
/// assert!(BlendParams::new().w(1.5).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendParams {
    pub(crate) beta: f64,
    pub(crate) subset: usize,
    pub(crate) w: f64,
    pub(crate) method: AssignMethod,
    pub(crate) optimizer: SubsetOptimizer,
    pub(crate) refine: RefineMethod,
    pub(crate) seed: u64,
    pub(crate) angle: f64,
    pub(crate) affine: Option<Affine2>,
    pub(crate) stratified: bool,
    pub(crate) baseline_chunk: usize,
    pub(crate) sinkhorn_reg: f64,
    pub(crate) plan_prune: f64,
    pub(crate) smoothing: f64,
}

impl Default for BlendParams {
    fn default() -> Self {
        BlendParams {
            beta: caustic_assign::DEFAULT_BETA,
            subset: DEFAULT_SUBSET,
            w: DEFAULT_W,
            method: AssignMethod::Ours,
            optimizer: SubsetOptimizer::Greedy,
            refine: RefineMethod::FarthestClosest,
            seed: 0,
            angle: 0.0,
            affine: None,
            stratified: false,
            baseline_chunk: DEFAULT_BASELINE_CHUNK,
            sinkhorn_reg: DEFAULT_SINKHORN_REG,
            plan_prune: DEFAULT_PLAN_PRUNE,
            smoothing: DEFAULT_SMOOTHING,
        }
    }
}

impl BlendParams {
    /// The defaults of the table above.
    pub fn new() -> Self {
        Self::default()
    }

    /// β ∈ [0, 1] of the subset assignment (default 4·10⁻⁴).
    pub fn beta(mut self, beta: f64) -> Self {
        self.beta = beta;
        self
    }

    /// Subset size n ≥ 6 (default 300).
    pub fn subset(mut self, n: usize) -> Self {
        self.subset = n;
        self
    }

    /// Path weight w ∈ [0, 1] (default 0.5).
    pub fn w(mut self, w: f64) -> Self {
        self.w = w;
        self
    }

    /// Assignment method (default [`AssignMethod::Ours`]).
    pub fn method(mut self, method: AssignMethod) -> Self {
        self.method = method;
        self
    }

    /// Optimizer of [`AssignMethod::Ours`]'s subset assignment (default
    /// [`SubsetOptimizer::Greedy`]; the baselines assign no subsets and ignore it).
    pub fn optimizer(mut self, optimizer: SubsetOptimizer) -> Self {
        self.optimizer = optimizer;
        self
    }

    /// Refinement method of [`AssignMethod::Ours`] (default farthest-closest; the baselines
    /// have no refinement step and ignore it).
    pub fn refine(mut self, refine: RefineMethod) -> Self {
        self.refine = refine;
        self
    }

    /// Seed of every random choice (default 0).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Counter-clockwise rotation of the target about its mean before the scale match,
    /// radians (default 0).
    pub fn angle(mut self, radians: f64) -> Self {
        self.angle = radians;
        self
    }

    /// User affine applied about the source mean after the scale match (default none).
    pub fn affine(mut self, affine: Affine2) -> Self {
        self.affine = Some(affine);
        self
    }

    /// Stratified ξ for the target samples (default false: i.i.d. as in the paper).
    pub fn stratified(mut self, on: bool) -> Self {
        self.stratified = on;
        self
    }

    /// Largest set one LAP/EMD/Sinkhorn solve assigns (default 2000; ≥ 1). Larger photon sets
    /// are cut into equal random chunks of photons and of target samples, each assigned on
    /// its own (see [`crate::Blend`]).
    pub fn baseline_chunk(mut self, n: usize) -> Self {
        self.baseline_chunk = n;
        self
    }

    /// Sinkhorn ε in the normalized frame (default 10⁻²).
    pub fn sinkhorn_reg(mut self, eps: f64) -> Self {
        self.sinkhorn_reg = eps;
        self
    }

    /// Plan particles carrying less than this fraction of their photon's largest plan entry
    /// are dropped and the rest rescaled, so flux is still preserved exactly (default 10⁻³;
    /// 0 keeps every entry the solver returns). In [0, 1).
    pub fn plan_prune(mut self, fraction: f64) -> Self {
        self.plan_prune = fraction;
        self
    }

    /// Smoothing λ ≥ 0 of the subset spline in the normalized frame (see
    /// [`DEFAULT_SMOOTHING`]; 0 interpolates the subset pairs exactly, as the paper states).
    pub fn smoothing(mut self, lambda: f64) -> Self {
        self.smoothing = lambda;
        self
    }

    /// Smoothing λ.
    pub fn get_smoothing(&self) -> f64 {
        self.smoothing
    }

    /// β.
    pub fn get_beta(&self) -> f64 {
        self.beta
    }

    /// Subset size n.
    pub fn get_subset(&self) -> usize {
        self.subset
    }

    /// Path weight w.
    pub fn get_w(&self) -> f64 {
        self.w
    }

    /// Assignment method.
    pub fn get_method(&self) -> AssignMethod {
        self.method
    }

    /// Subset optimizer.
    pub fn get_optimizer(&self) -> SubsetOptimizer {
        self.optimizer
    }

    /// Refinement method.
    pub fn get_refine(&self) -> RefineMethod {
        self.refine
    }

    /// Seed.
    pub fn get_seed(&self) -> u64 {
        self.seed
    }

    /// Check every parameter's range.
    pub fn validate(&self) -> Result<(), BlendError> {
        let bad = |name, value, expected| {
            Err(BlendError::BadParameter {
                name,
                value,
                expected,
            })
        };
        if !(0.0..=1.0).contains(&self.beta) {
            return bad("beta", self.beta, "a number in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.w) {
            return bad("w", self.w, "a path weight in [0, 1]");
        }
        if self.subset < MIN_SUBSET {
            return bad(
                "subset",
                self.subset as f64,
                "at least 6 (the spline's quadratic part has 6 terms)",
            );
        }
        if self.subset > caustic_assign::MAX_DENSE_POINTS {
            // the subset assignment and the spline fit are dense in the subset size
            return bad(
                "subset",
                self.subset as f64,
                "at most 16384 (the subset assignment and spline fit are dense)",
            );
        }
        if !self.angle.is_finite() {
            return bad("angle", self.angle, "a finite angle in radians");
        }
        if self.baseline_chunk == 0 {
            return bad("baseline_chunk", 0.0, "at least 1");
        }
        if !(self.sinkhorn_reg.is_finite() && self.sinkhorn_reg > 0.0) {
            return bad("sinkhorn_reg", self.sinkhorn_reg, "finite and positive");
        }
        if !(0.0..1.0).contains(&self.plan_prune) {
            return bad("plan_prune", self.plan_prune, "a fraction in [0, 1)");
        }
        if !(self.smoothing.is_finite() && self.smoothing >= 0.0) {
            return bad("smoothing", self.smoothing, "finite and non-negative");
        }
        if let Some(a) = self.affine
            && a.inverse().is_none()
        {
            return Err(BlendError::Target(caustic_target::TargetError::BadAffine(
                format!("{a:?}"),
            )));
        }
        Ok(())
    }
}

/// The spline's minimum number of centers.
pub const MIN_SUBSET: usize = 6;
