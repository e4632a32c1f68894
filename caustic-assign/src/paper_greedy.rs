//! `paper-greedy`: Alg. 1 of the paper, exactly as stated (§5.1).
//!
//! Identity start; `for j = 1..m, for k = 1..m` a tentative swap of σ_j and σ_k, accepted when
//! it lowers E; repeat until a full sweep accepts nothing. Each candidate is evaluated with the
//! paper's O(m) incremental update ([`SwapEnergy`]), so a sweep costs O(m³).
//!
//! Two numerical safeguards, neither of which changes the algorithm: E is recomputed from
//! scratch after every sweep, and a swap counts as a decrease only when it lowers E by more
//! than a relative 10⁻¹² (a swap whose true delta is 0 can otherwise look like a decrease in
//! both directions and cycle forever).

use crate::{AssignError, Assigner, Assignment, EnergyParams, Norm, Point, SwapEnergy, info_for};

/// Relative decrease a swap must achieve to be accepted.
pub(crate) const ACCEPT_TOL: f64 = 1e-12;

/// Alg. 1 of the paper: first-improvement swap search from the identity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperGreedy {
    params: EnergyParams,
    max_sweeps: usize,
}

impl Default for PaperGreedy {
    fn default() -> Self {
        PaperGreedy {
            params: EnergyParams::default(),
            max_sweeps: usize::MAX,
        }
    }
}

impl PaperGreedy {
    /// Alg. 1 with β = 4·10⁻⁴, the Frobenius norm and no sweep limit.
    pub fn new() -> Self {
        Self::default()
    }

    /// β ∈ [0, 1].
    pub fn beta(mut self, beta: f64) -> Self {
        self.params.beta = beta;
        self
    }

    /// The norm of S.
    pub fn norm(mut self, norm: Norm) -> Self {
        self.params.norm = norm;
        self
    }

    /// Stop after this many sweeps even if the last one accepted swaps (default: no limit).
    pub fn max_sweeps(mut self, sweeps: usize) -> Self {
        self.max_sweeps = sweeps.max(1);
        self
    }

    /// Run Alg. 1 from the evaluator's current σ (rather than the identity); returns
    /// (accepted swaps, sweeps).
    pub fn descend(&self, s: &mut SwapEnergy) -> (usize, usize) {
        let m = s.len();
        let mut accepted_total = 0;
        let mut sweeps = 0;
        while sweeps < self.max_sweeps {
            sweeps += 1;
            let mut accepted = 0;
            for j in 0..m {
                for k in 0..m {
                    if j == k {
                        continue;
                    }
                    let d = s.delta(j, k);
                    if d < -ACCEPT_TOL * s.energy().abs() && d < 0.0 {
                        s.swap(j, k);
                        accepted += 1;
                    }
                }
            }
            s.refresh();
            accepted_total += accepted;
            if accepted == 0 {
                break;
            }
        }
        (accepted_total, sweeps)
    }
}

impl Assigner for PaperGreedy {
    fn name(&self) -> &'static str {
        "paper-greedy"
    }

    fn assign(&self, source: &[Point], target: &[Point]) -> Result<Assignment, AssignError> {
        let start = std::time::Instant::now();
        crate::validate_pair(source, target)?;
        self.params.validate()?;
        crate::error::check_dense("paper-greedy", source.len(), target.len())?;
        let identity: Vec<usize> = (0..source.len()).collect();
        let mut s = SwapEnergy::new(source, target, &identity, self.params)?;
        let (accepted, _sweeps) = self.descend(&mut s);
        let perm = s.perm().to_vec();
        let info = info_for(
            "paper-greedy",
            source,
            target,
            &perm,
            self.params,
            None,
            accepted,
            start,
        );
        Ok(Assignment {
            perm,
            plan: None,
            info,
        })
    }
}
