//! Method names: the assignment (`--method`), the subset optimizer of `ours` (`--optimizer`)
//! and the refinement (`--refine`).

use std::str::FromStr;

use crate::BlendError;

/// The member of `all` named `lower` (a trimmed, lower-cased name).
fn parse_name<T: Copy>(all: &[T], name: fn(T) -> &'static str, lower: &str) -> Option<T> {
    all.iter().copied().find(|&m| name(m) == lower)
}

/// `Display` as the command-line name.
macro_rules! display_by_name {
    ($t:ty) => {
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

/// How source photons find their targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AssignMethod {
    /// `ours` (default): the paper's pipeline (§5.2): structure-preserving assignment of the
    /// subsets ([`caustic_assign::Greedy`]), thin-plate spline y fitted once, and every
    /// iteration I = y(A) refined onto fresh target samples; paths through a, y(a), g(a).
    #[default]
    Ours,
    /// `lap`: the linear assignment problem on the *full* photon set of every iteration
    /// (paper §8.1: the β = 1 special case, linear paths).
    Lap,
    /// `emd`: exact optimal transport of the photons' fluxes onto the target samples' fluxes
    /// on the full set, blended by displacement interpolation (one particle per plan entry,
    /// linear path, constant mass).
    Emd,
    /// `sinkhorn`: entropic optimal transport (ε, default 10⁻²), blended like `emd`.
    Sinkhorn,
}

impl AssignMethod {
    /// Every method, in the order of their names in errors.
    pub const ALL: [AssignMethod; 4] = [
        AssignMethod::Ours,
        AssignMethod::Lap,
        AssignMethod::Emd,
        AssignMethod::Sinkhorn,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            AssignMethod::Ours => "ours",
            AssignMethod::Lap => "lap",
            AssignMethod::Emd => "emd",
            AssignMethod::Sinkhorn => "sinkhorn",
        }
    }

    /// Whether a blended frame has one photon per source photon, in source order.
    pub fn is_bijective(self) -> bool {
        matches!(self, AssignMethod::Ours | AssignMethod::Lap)
    }
}

impl FromStr for AssignMethod {
    type Err = BlendError;

    /// `ours` (alias `greedy`), `lap`, `emd`, `sinkhorn`; case and surrounding space ignored.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let n = s.trim().to_ascii_lowercase();
        if n == "greedy" {
            return Ok(AssignMethod::Ours);
        }
        parse_name(&AssignMethod::ALL, AssignMethod::name, &n).ok_or_else(|| {
            BlendError::UnknownMethod {
                kind: "assignment",
                name: s.to_string(),
                expected: "ours, lap, emd or sinkhorn",
            }
        })
    }
}

display_by_name!(AssignMethod);

/// The optimizer of [`AssignMethod::Ours`]'s subset assignment σ̄ (paper §5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SubsetOptimizer {
    /// `greedy` (default): our optimizer, [`caustic_assign::Greedy`] (lower energies than
    /// Alg. 1: on the permutation-recovery benchmark 100 % against about 94 %).
    #[default]
    Greedy,
    /// `paper-greedy`: the paper's Alg. 1 exactly, [`caustic_assign::PaperGreedy`] (identity
    /// start, first improvement): the optimizer the paper's figures were made with, for
    /// reproducing them (paper Fig. 10's β threshold depends on it, see `fig10`).
    PaperGreedy,
}

impl SubsetOptimizer {
    /// Every optimizer.
    pub const ALL: [SubsetOptimizer; 2] = [SubsetOptimizer::Greedy, SubsetOptimizer::PaperGreedy];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            SubsetOptimizer::Greedy => "greedy",
            SubsetOptimizer::PaperGreedy => "paper-greedy",
        }
    }
}

impl FromStr for SubsetOptimizer {
    type Err = BlendError;

    /// `greedy` or `paper-greedy`; case and surrounding space ignored.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let n = s.trim().to_ascii_lowercase();
        parse_name(&SubsetOptimizer::ALL, SubsetOptimizer::name, &n).ok_or_else(|| {
            BlendError::UnknownMethod {
                kind: "subset optimizer",
                name: s.to_string(),
                expected: "greedy or paper-greedy",
            }
        })
    }
}

display_by_name!(SubsetOptimizer);

/// The per-iteration refinement h: I → B of [`AssignMethod::Ours`] (paper §5.2, §8.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RefineMethod {
    /// `farthest-closest` (default): Alg. 2, [`caustic_refine::FarthestClosest`].
    #[default]
    FarthestClosest,
    /// `random`: a seeded random permutation, [`caustic_refine::RandomPermutation`].
    Random,
    /// `inverse-cdf`: pairs through a shared ξ of grid CDFs, [`caustic_refine::InverseCdf`].
    InverseCdf,
    /// `bidirectional`: closest points both ways, not bijective (a plan: flux divided by
    /// out-degree), [`caustic_refine::Bidirectional`].
    Bidirectional,
}

impl RefineMethod {
    /// Every method.
    pub const ALL: [RefineMethod; 4] = [
        RefineMethod::FarthestClosest,
        RefineMethod::Random,
        RefineMethod::InverseCdf,
        RefineMethod::Bidirectional,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            RefineMethod::FarthestClosest => "farthest-closest",
            RefineMethod::Random => "random",
            RefineMethod::InverseCdf => "inverse-cdf",
            RefineMethod::Bidirectional => "bidirectional",
        }
    }

    /// Whether the refinement is a bijection.
    pub fn is_bijective(self) -> bool {
        !matches!(self, RefineMethod::Bidirectional)
    }
}

impl FromStr for RefineMethod {
    type Err = BlendError;

    /// The command-line names; case and surrounding space ignored.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let n = s.trim().to_ascii_lowercase();
        parse_name(&RefineMethod::ALL, RefineMethod::name, &n).ok_or_else(|| {
            BlendError::UnknownMethod {
                kind: "refinement",
                name: s.to_string(),
                expected: "farthest-closest, random, inverse-cdf or bidirectional",
            }
        })
    }
}

display_by_name!(RefineMethod);
