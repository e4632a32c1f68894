//! # caustic-assign
//!
//! Structure-preserving assignment between two planar point sets, the core of Günther et al.,
//! "Stylized Caustics: Progressive Rendering of Animated Caustics" (CGF 2016), **§5.1**, and the
//! baselines it is compared with in **§8.1**: the linear assignment problem (LAP), exact optimal
//! transport (EMD) and entropic optimal transport (Sinkhorn).
//!
//! A bijection σ: A → B is scored by the energy of DESIGN.md §2,
//!
//! ```text
//! E(σ) = (1 − β) · S(σ) / m + β · L(σ),   S = ‖D_A − D_B(σ)‖_F,   L = Σ_i ‖a_i − b_σ(i)‖,
//! ```
//!
//! available from scratch ([`energy`]) and by exact incremental swap deltas ([`SwapEnergy`]).
//! Every method implements one trait, [`Assigner`], and returns an [`Assignment`]: the
//! permutation plus an [`AssignInfo`] with the energy, its terms, iterations and seconds.
//!
//! | method | type | what it minimizes |
//! |---|---|---|
//! | `greedy` (default) | [`Greedy`] | E, by our optimizer (iterated-LAP starts + Taillard delta-matrix swap search) |
//! | `paper-greedy` | [`PaperGreedy`] | E, by Alg. 1 exactly as the paper states it |
//! | `lap` | [`Lap`] | L alone (β = 1), exactly |
//! | `emd` | [`Emd`] | Σ mass · ‖a − b‖ over transport plans, exactly |
//! | `sinkhorn` | [`Sinkhorn`] | the entropic transport cost, log-domain stabilized |
//!
//! ```
//! use caustic_assign::{Assigner, Greedy, PaperGreedy, energy, EnergyParams};
//! // a small "L" shape and the same shape shifted and reordered
//! let a: Vec<[f64; 2]> = (0..12).map(|i| if i < 8 { [0.0, i as f64 * 0.1] } else { [(i - 7) as f64 * 0.1, 0.0] }).collect();
//! let b: Vec<[f64; 2]> = a.iter().rev().map(|p| [p[0] + 0.05, p[1] + 0.02]).collect();
//! let ours = Greedy::new().beta(4e-3).seed(7).assign(&a, &b).unwrap();
//! let paper = PaperGreedy::new().beta(4e-3).assign(&a, &b).unwrap();
//! assert!(ours.info.energy <= paper.info.energy + 1e-12);
//! // the reported energy is the energy of the returned permutation
//! let e = energy(&a, &b, &ours.perm, EnergyParams::new(4e-3)).unwrap();
//! assert!((e.energy - ours.info.energy).abs() < 1e-12);
//! ```

mod energy;
mod error;
mod greedy;
pub mod lap;
mod paper_greedy;
// Optimal-transport baselines.
mod emd;
mod sinkhorn;

pub use emd::Emd;
pub use emd::EmdAlgorithm;
pub use energy::{
    Energy, EnergyParams, Norm, SwapEnergy, cross_distance, delta_energy, distance_matrix, energy,
    validate_pair, validate_perm, validate_points,
};
pub use error::{AssignError, MAX_COORDINATE, MAX_DENSE_POINTS, MIN_EXTENT, Side};
pub use greedy::Greedy;
pub use lap::Lap;
pub use paper_greedy::PaperGreedy;
pub use sinkhorn::Sinkhorn;

/// A point of the plane.
pub type Point = [f64; 2];

/// Default β (paper §8.4).
pub const DEFAULT_BETA: f64 = 4e-4;

/// What an assignment run reports beside the permutation.
#[derive(Debug, Clone, PartialEq)]
pub struct AssignInfo {
    /// The method's command-line name (`greedy`, `paper-greedy`, `lap`, `emd`, `sinkhorn`).
    pub method: &'static str,
    /// Number of points m.
    pub m: usize,
    /// E(σ) of the returned permutation under `beta` and `norm`.
    pub energy: f64,
    /// S(σ) under `norm`.
    pub structure: f64,
    /// L(σ).
    pub displacement: f64,
    /// The baseline's own objective: L for `lap`, Σ mass·‖a − b‖ of the plan for `emd` and
    /// `sinkhorn`; `None` for the energy minimizers.
    pub cost: Option<f64>,
    /// β used for `energy`.
    pub beta: f64,
    /// Norm used for `energy`.
    pub norm: Norm,
    /// Method-specific iteration count (accepted swaps, augmentations, pivots, Sinkhorn sweeps).
    pub iterations: usize,
    /// Wall-clock seconds of the solve (validation and reporting included).
    pub seconds: f64,
    /// For the transport methods, the largest absolute deviation of `plan`'s row and column
    /// sums from the weights 1/m, as [`TransportPlan::marginal_error`]: for `sinkhorn` a
    /// sign of convergence (a plan that stopped at its iteration cap can be far from the
    /// marginals, and its `cost` with it), for `emd` 0 (its plan is a permutation of mass
    /// 1/m per pair). `None` for the permutation methods.
    pub marginal_error: Option<f64>,
}

/// One entry of a sparse transport plan: `mass` moves from source `i` to target `j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanEntry {
    /// Source index.
    pub i: usize,
    /// Target index.
    pub j: usize,
    /// Mass moved.
    pub mass: f64,
}

/// The result of an [`Assigner`].
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// `perm[i]` = index in the target assigned to source `i` (a bijection of 0..m).
    pub perm: Vec<usize>,
    /// The transport plan for `emd` and `sinkhorn` (uniform weights 1/m); `None` otherwise.
    pub plan: Option<Vec<PlanEntry>>,
    /// Energy, terms, iterations, seconds.
    pub info: AssignInfo,
}

/// A bijective assignment method between equal-size point sets.
///
/// All methods take the source A and target B as given (no normalization) and report E(σ) for
/// their own β and norm, so that any two methods can be compared on the same footing.
pub trait Assigner {
    /// The method's command-line name.
    fn name(&self) -> &'static str;

    /// Assign `source[i]` to `target[perm[i]]`.
    ///
    /// Errors: empty sets, sizes that differ, non-finite coordinates or coordinates above
    /// [`MAX_COORDINATE`], β outside [0, 1], more than [`MAX_DENSE_POINTS`] points, and
    /// method-specific parameter errors.
    fn assign(&self, source: &[Point], target: &[Point]) -> Result<Assignment, AssignError>;
}

/// A transport plan between weighted point sets, with its cost and diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct TransportPlan {
    /// Non-zero entries (for Sinkhorn: entries above a relative threshold, see its docs).
    pub entries: Vec<PlanEntry>,
    /// Σ mass · ‖a_i − b_j‖ over the entries.
    pub cost: f64,
    /// Largest absolute deviation of the plan's row and column sums from the weights.
    pub marginal_error: f64,
    /// Method-specific iteration count.
    pub iterations: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// Optimal transport between weighted point sets of possibly different sizes.
pub trait Transport {
    /// Transport `source_weights` on `source` onto `target_weights` on `target` with ground
    /// cost ‖a − b‖. Weights must be finite, non-negative, with equal positive totals.
    fn transport(
        &self,
        source: &[Point],
        source_weights: &[f64],
        target: &[Point],
        target_weights: &[f64],
    ) -> Result<TransportPlan, AssignError>;
}

/// Build the [`AssignInfo`] for a finished permutation.
#[allow(clippy::too_many_arguments)]
pub(crate) fn info_for(
    method: &'static str,
    a: &[Point],
    b: &[Point],
    perm: &[usize],
    params: EnergyParams,
    cost: Option<f64>,
    iterations: usize,
    start: std::time::Instant,
) -> AssignInfo {
    let e = energy::energy_unchecked(a, b, perm, params);
    AssignInfo {
        method,
        m: a.len(),
        energy: e.energy,
        structure: e.structure,
        displacement: e.displacement,
        cost,
        beta: params.beta,
        norm: params.norm,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
        marginal_error: None,
    }
}
