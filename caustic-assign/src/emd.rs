//! Exact optimal transport (`emd`): the earth mover's distance between weighted point sets with
//! ground cost ‖a − b‖ (Euclidean, not squared), DESIGN.md §2 "Baselines".
//!
//! The solver is a primal network simplex on the complete bipartite network (sources →
//! sinks, uncapacitated), started from the usual artificial star (every node linked to an
//! artificial root by an arc of "big-M" cost). Implementation notes:
//!
//! - The big M is kept *symbolic*: every node potential is `k·M + r` with an integer-valued
//!   `k` and a real `r`, so reduced costs are compared lexicographically and no precision is
//!   lost to a huge constant.
//! - The spanning tree is kept *strongly feasible* (Cunningham 1976: on the pivot cycle the
//!   last blocking arc seen from the apex leaves), which rules out cycling on the many
//!   degenerate pivots of transportation problems.
//! - The tree is stored as parent / preorder thread / subtree sizes (the augmented threaded
//!   index of Glover, Klingman and Stutz); after a pivot the cut subtree is re-rooted and its
//!   new preorder is assembled from contiguous pieces of the old one, in O(subtree size).
//! - Entering arcs come from block search pricing (Grigoriadis 1986; the rule LEMON and POT
//!   use): scan blocks of about √(|A|·|B|) arcs, take the most negative reduced cost of the
//!   first block that has one. Costs are recomputed from the coordinates during pricing,
//!   which is faster than streaming an |A|×|B| matrix from memory and needs none, and each
//!   arc is first screened without a square root (`c < t` ⇔ `d² < t²` for t > 0, with a
//!   slack that covers rounding): only chunks of eight arcs holding a possible winner pay
//!   for `sqrt`, and the winner found is bit for bit the full scan's, so every pivot is the
//!   same as without the screen (`caustic assign --method emd`, n = 2000 bench points:
//!   57,234 pivots either way; pricing was bound by `sqrt` throughput).
//! - Potentials are recomputed from the tree every 4096 pivots and before optimality is
//!   declared, so accumulated rounding can neither hide an improving arc nor fake one. An
//!   arc enters only if its reduced cost is below −10⁻¹² · D (D the bounding-box diagonal of
//!   both sets, at least the largest cost); the returned cost is therefore optimal to within
//!   10⁻¹² · D · total mass.
//!
//! **Uniform weights, equal sizes**: the transportation polytope is then the Birkhoff
//! polytope scaled by the weight, whose vertices are permutation matrices. The simplex runs on
//! unit supplies, so every flow is an exact integer and the plan is exactly a permutation.
//! [`EmdAlgorithm::Lap`] solves this case with the Jonker–Volgenant LAP
//! ([`crate::lap::solve_dense`]) instead.
//!
//! Flows only change by ±δ along pivot cycles, so every node keeps its supply up to one
//! rounding per pivot through it: the plan's row and column sums match the weights to about
//! 10⁻¹⁶ relative (the tests check 10⁻¹²).

use crate::energy::validate_points;
use crate::{
    AssignError, Assigner, Assignment, EnergyParams, Norm, PlanEntry, Point, Side, Transport,
    TransportPlan, info_for,
};
use rayon::prelude::*;

const NONE: usize = usize::MAX;

/// Which exact solver [`Emd`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum EmdAlgorithm {
    /// The network simplex (default). With uniform weights on equal-size sets it runs on
    /// unit supplies, so its flows are exact integers and the plan is exactly a permutation.
    #[default]
    NetworkSimplex,
    /// The Jonker–Volgenant LAP ([`crate::lap::solve_dense`]) when weights are uniform and
    /// sizes equal; the network simplex otherwise.
    Lap,
}

/// `emd`: exact optimal transport with ground cost ‖a − b‖.
///
/// As a [`Transport`] it moves arbitrary non-negative weights (equal totals) between sets of
/// any sizes and returns the sparse optimal plan. As an [`Assigner`] it transports uniform
/// weights 1/m between equal-size sets, which has a permutation as optimum; it returns that
/// permutation, the plan (mass 1/m per pair) and `info.cost = Σ mass · ‖a − b‖ = L(σ)/m`.
/// β and the norm only affect the reported energy, as for [`crate::Lap`].
///
/// ```
/// use caustic_assign::{Emd, Transport};
/// let a = [[0.0, 0.0], [1.0, 0.0]];
/// let b = [[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]];
/// let plan = Emd::new().transport(&a, &[0.5, 0.5], &b, &[0.25, 0.25, 0.5]).unwrap();
/// let moved: f64 = plan.entries.iter().map(|e| e.mass).sum();
/// assert!((moved - 1.0).abs() < 1e-12);
/// assert!(plan.marginal_error < 1e-12);
/// // a0 sends 0.25 straight up and 0.25 to b1, a1 sends 0.5 to b2
/// let best = 0.25 + 0.25 * 2f64.sqrt() + 0.5 * 2f64.sqrt();
/// assert!((plan.cost - best).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Emd {
    params: EnergyParams,
    algorithm: EmdAlgorithm,
}

impl Emd {
    /// Exact EMD by the network simplex, energies reported with the default β and norm.
    pub fn new() -> Self {
        Self::default()
    }

    /// β of the reported energy (default 4·10⁻⁴).
    pub fn beta(mut self, beta: f64) -> Self {
        self.params.beta = beta;
        self
    }

    /// Norm of the reported energy (default [`Norm::Frobenius`]).
    pub fn norm(mut self, norm: Norm) -> Self {
        self.params.norm = norm;
        self
    }

    /// Solver (default [`EmdAlgorithm::NetworkSimplex`]).
    pub fn algorithm(mut self, algorithm: EmdAlgorithm) -> Self {
        self.algorithm = algorithm;
        self
    }
}

impl Emd {
    /// An optimal permutation for uniform weights on equal-size sets (validated), with the
    /// number of pivots or augmentations.
    fn permutation(&self, geo: &Geometry) -> Result<(Vec<usize>, usize), AssignError> {
        let m = geo.rows();
        match self.algorithm {
            EmdAlgorithm::Lap => {
                let sol = crate::lap::solve_dense(&geo.cost_matrix(), m)?;
                Ok((sol.row_to_col, sol.augmentations))
            }
            EmdAlgorithm::NetworkSimplex => {
                let ones = vec![1.0; m];
                let (flows, pivots) = network_simplex(geo, &ones, &ones);
                // integral supplies: every flow is exactly 0 or 1, one unit per row
                let mut perm = vec![usize::MAX; m];
                for (i, j, f) in flows {
                    if f == 1.0 {
                        perm[i] = j;
                    }
                }
                crate::validate_perm(&perm, m)?;
                Ok((perm, pivots))
            }
        }
    }
}

impl Assigner for Emd {
    fn name(&self) -> &'static str {
        "emd"
    }

    fn assign(&self, source: &[Point], target: &[Point]) -> Result<Assignment, AssignError> {
        let start = std::time::Instant::now();
        crate::validate_pair(source, target)?;
        self.params.validate()?;
        crate::error::check_dense("emd", source.len(), target.len())?;
        let m = source.len();
        let geo = Geometry::new(source, target);
        let (perm, iterations) = self.permutation(&geo)?;
        let mass = 1.0 / m as f64;
        let plan: Vec<PlanEntry> = perm
            .iter()
            .enumerate()
            .map(|(i, &j)| PlanEntry { i, j, mass })
            .collect();
        let cost = plan_cost(&plan, &geo);
        let mut info = info_for(
            "emd",
            source,
            target,
            &perm,
            self.params,
            Some(cost),
            iterations,
            start,
        );
        // mass 1/m on each pair of a permutation: every row and column sum is exactly 1/m
        info.marginal_error = Some(0.0);
        Ok(Assignment {
            perm,
            plan: Some(plan),
            info,
        })
    }
}

impl Transport for Emd {
    /// Exact optimal plan; `iterations` counts simplex pivots (or LAP augmentations).
    ///
    /// Errors: an empty set, non-finite coordinates or coordinates above
    /// [`MAX_COORDINATE`](crate::MAX_COORDINATE), a weight count that differs from the
    /// point count, a negative or non-finite weight, a zero total, totals that differ by more
    /// than 10⁻¹² relative, and |A|·|B| above [`MAX_DENSE_POINTS`](crate::MAX_DENSE_POINTS)²
    /// ([`AssignError::TooLarge`]).
    fn transport(
        &self,
        source: &[Point],
        source_weights: &[f64],
        target: &[Point],
        target_weights: &[f64],
    ) -> Result<TransportPlan, AssignError> {
        let start = std::time::Instant::now();
        validate_weights(source, source_weights, target, target_weights)?;
        crate::error::check_dense("emd", source.len(), target.len())?;
        let uniform = source.len() == target.len()
            && source_weights.iter().all(|&w| w == source_weights[0])
            && target_weights.iter().all(|&w| w == target_weights[0]);
        let geo = Geometry::new(source, target);
        let (entries, iterations) = if uniform {
            let (perm, iterations) = self.permutation(&geo)?;
            let mass = source_weights[0];
            let entries = perm
                .iter()
                .enumerate()
                .map(|(i, &j)| PlanEntry { i, j, mass })
                .collect();
            (entries, iterations)
        } else {
            let sup = Support::new(source_weights, target_weights);
            let a: Vec<Point> = sup.src.iter().map(|&i| source[i]).collect();
            let b: Vec<Point> = sup.dst.iter().map(|&j| target[j]).collect();
            let (flows, pivots) = network_simplex(&Geometry::new(&a, &b), &sup.a, &sup.b);
            let mut entries: Vec<PlanEntry> = flows
                .into_iter()
                .map(|(i, j, mass)| PlanEntry {
                    i: sup.src[i],
                    j: sup.dst[j],
                    mass,
                })
                .collect();
            entries.sort_unstable_by_key(|e| (e.i, e.j));
            (entries, pivots)
        };
        let cost = plan_cost(&entries, &geo);
        let marginal_error = marginal_error(&entries, source_weights, target_weights);
        Ok(TransportPlan {
            entries,
            cost,
            marginal_error,
            iterations,
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Shared with `sinkhorn`: validation, positive-weight support, costs, plan diagnostics.

/// Relative tolerance on the difference of total masses.
pub(crate) const BALANCE_TOL: f64 = 1e-12;

/// Validate a weighted transport problem.
///
/// In this order: both point sets non-empty, finite and within
/// [`MAX_COORDINATE`](crate::MAX_COORDINATE) ([`AssignError::Empty`],
/// [`AssignError::NonFinite`], [`AssignError::OutOfRange`]); one weight per point ([`AssignError::WeightCount`]); every
/// weight finite and ≥ 0 ([`AssignError::BadWeight`] with its index); a positive total per
/// side ([`AssignError::BadWeight`] with `index` = the number of points and `value` = the
/// total); totals equal to 10⁻¹² relative ([`AssignError::UnbalancedMass`]).
pub(crate) fn validate_weights(
    source: &[Point],
    source_weights: &[f64],
    target: &[Point],
    target_weights: &[f64],
) -> Result<(f64, f64), AssignError> {
    validate_points(source, Side::Source)?;
    validate_points(target, Side::Target)?;
    let mut totals = [0.0; 2];
    for (k, (side, pts, w)) in [
        (Side::Source, source, source_weights),
        (Side::Target, target, target_weights),
    ]
    .into_iter()
    .enumerate()
    {
        if pts.len() != w.len() {
            return Err(AssignError::WeightCount {
                side,
                points: pts.len(),
                weights: w.len(),
            });
        }
        if let Some(index) = w.iter().position(|&x| !(x.is_finite() && x >= 0.0)) {
            return Err(AssignError::BadWeight {
                side,
                index,
                value: w[index],
            });
        }
        let total: f64 = w.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(AssignError::BadWeight {
                side,
                index: w.len(),
                value: total,
            });
        }
        totals[k] = total;
    }
    let [sa, sb] = totals;
    if (sa - sb).abs() > BALANCE_TOL * sa.max(sb) {
        return Err(AssignError::UnbalancedMass {
            source_mass: sa,
            target_mass: sb,
        });
    }
    Ok((sa, sb))
}

/// The points that carry mass (zero weights can never carry any and are left out).
pub(crate) struct Support {
    /// Original indices of the source points with positive weight.
    pub src: Vec<usize>,
    /// Original indices of the target points with positive weight.
    pub dst: Vec<usize>,
    /// Their weights.
    pub a: Vec<f64>,
    /// Their weights.
    pub b: Vec<f64>,
}

impl Support {
    pub(crate) fn new(sw: &[f64], tw: &[f64]) -> Self {
        let (src, a) = sw
            .iter()
            .enumerate()
            .filter(|(_, w)| **w > 0.0)
            .map(|(i, &w)| (i, w))
            .unzip();
        let (dst, b) = tw
            .iter()
            .enumerate()
            .filter(|(_, w)| **w > 0.0)
            .map(|(i, &w)| (i, w))
            .unzip();
        Support { src, dst, a, b }
    }
}

/// Two point sets prepared for fast Euclidean costs.
///
/// Costs are `sqrt(dx² + dy²)`, 4–5× faster than `hypot`. When coordinates are so large or
/// so small that the squares could overflow or underflow, both sets are first scaled by a
/// power of two (exact), so the cost is then exactly the scaled-back distance.
pub(crate) struct Geometry {
    a: Vec<Point>,
    b: Vec<Point>,
    unscale: f64,
}

impl Geometry {
    pub(crate) fn new(a: &[Point], b: &[Point]) -> Self {
        let big = a
            .iter()
            .chain(b)
            .flat_map(|p| [p[0].abs(), p[1].abs()])
            .fold(0.0f64, f64::max);
        let (lo, hi) = (2f64.powi(-400), 2f64.powi(400));
        if big == 0.0 || (lo..=hi).contains(&big) {
            return Geometry {
                a: a.to_vec(),
                b: b.to_vec(),
                unscale: 1.0,
            };
        }
        // power of two near `big`, so that scaled coordinates are O(1) and scaling is exact
        let e = big.log2().round() as i32;
        let s = 2f64.powi(-e);
        let sc = |p: &Point| [p[0] * s, p[1] * s];
        Geometry {
            a: a.iter().map(sc).collect(),
            b: b.iter().map(sc).collect(),
            unscale: 2f64.powi(e),
        }
    }

    /// ‖a_i − b_j‖.
    #[inline]
    pub(crate) fn cost(&self, i: usize, j: usize) -> f64 {
        let (p, q) = (self.a[i], self.b[j]);
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        (dx * dx + dy * dy).sqrt() * self.unscale
    }

    /// Row `i` of the cost matrix into `out` (length |B|).
    #[inline]
    pub(crate) fn cost_row(&self, i: usize, out: &mut [f64]) {
        let p = self.a[i];
        for (o, q) in out.iter_mut().zip(&self.b) {
            let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
            *o = (dx * dx + dy * dy).sqrt() * self.unscale;
        }
    }

    pub(crate) fn rows(&self) -> usize {
        self.a.len()
    }

    pub(crate) fn cols(&self) -> usize {
        self.b.len()
    }

    /// The dense row-major |A|×|B| cost matrix (rows in parallel; each entry is computed
    /// independently, so the result does not depend on the thread count).
    pub(crate) fn cost_matrix(&self) -> Vec<f64> {
        let n = self.cols();
        let mut c = vec![0.0; self.rows() * n];
        if n > 0 {
            c.par_chunks_mut(n)
                .enumerate()
                .for_each(|(i, row)| self.cost_row(i, row));
        }
        c
    }
}

/// Σ mass · ‖a_i − b_j‖ in entry order.
pub(crate) fn plan_cost(entries: &[PlanEntry], geo: &Geometry) -> f64 {
    entries.iter().map(|e| e.mass * geo.cost(e.i, e.j)).sum()
}

/// Largest |row sum − source weight| and |column sum − target weight|.
pub(crate) fn marginal_error(entries: &[PlanEntry], sw: &[f64], tw: &[f64]) -> f64 {
    let mut rows = vec![0.0; sw.len()];
    let mut cols = vec![0.0; tw.len()];
    for e in entries {
        rows[e.i] += e.mass;
        cols[e.j] += e.mass;
    }
    let dev = |s: &[f64], w: &[f64]| {
        s.iter()
            .zip(w)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max)
    };
    dev(&rows, sw).max(dev(&cols, tw))
}

// ---------------------------------------------------------------------------------------------
// Network simplex.

/// Exact min-cost flow from supplies `a` (on the rows of `geo`) to demands `b` (on its
/// columns) on the complete bipartite network with costs ‖a_i − b_j‖. Weights are positive
/// with (nearly) equal totals. Returns the positive flows (i, j, mass) and the pivot count.
pub(crate) fn network_simplex(
    geo: &Geometry,
    a: &[f64],
    b: &[f64],
) -> (Vec<(usize, usize, f64)>, usize) {
    let mut s = Simplex::new(geo, a, b);
    s.run();
    let (m, n) = (s.m, s.n);
    let flows = (0..m + n)
        .filter(|&u| s.pred[u] < m * n && s.flow[u] > 0.0)
        .map(|u| (s.pred[u] / n, s.pred[u] % n, s.flow[u]))
        .collect();
    (flows, s.pivots)
}

/// Spanning-tree state of the primal network simplex.
///
/// Nodes: sources `0..m`, sinks `m..m+n` (sink j is node m + j), the artificial root `m+n`.
/// Arc ids: real arc (i, j) is `i·n + j`; the artificial arc of node u is `m·n + u`
/// (source → root or root → sink). Every non-root node u stores the tree arc to its parent:
/// `pred[u]`, its direction `up[u]` (true: u → parent) and its flow `flow[u]`; non-tree arcs
/// carry no flow (all arcs are uncapacitated).
///
/// Costs are recomputed from the (scaled) coordinates instead of read from an m×n matrix:
/// pricing then runs from cache instead of streaming the matrix from memory, which is what
/// bounds its speed. `sqrt` is correctly rounded, so every evaluation of a cost is bit-identical.
/// Costs are in the geometry's scaled units (a positive factor does not change the plan).
struct Simplex {
    m: usize,
    n: usize,
    ax: Vec<f64>,
    ay: Vec<f64>,
    bx: Vec<f64>,
    by: Vec<f64>,
    root: usize,
    parent: Vec<usize>,
    pred: Vec<usize>,
    up: Vec<bool>,
    flow: Vec<f64>,
    /// Preorder successor (circular, through the root).
    thread: Vec<usize>,
    rev_thread: Vec<usize>,
    /// Subtree sizes.
    succ: Vec<usize>,
    /// Real part r of the potentials π = k·M + r.
    pr: Vec<f64>,
    /// k·H for the symbolic part (k ∈ {−1, 0, 1}); H exceeds every real reduced cost, so
    /// `((c − r_j) + r_i) + (kh_i − kh_j)` orders reduced costs lexicographically.
    kh: Vec<f64>,
    h: f64,
    tol: f64,
    /// Slack of the pricing screen (see [`row_min_below`]): far above the rounding error of
    /// any computed reduced cost, whose terms are all below `h`.
    margin: f64,
    in_tree: Vec<bool>,
    /// Real nodes with a positive symbolic potential. While some but not all are, reduced
    /// costs need the symbolic term ("mixed" phase); afterwards it vanishes on real arcs.
    n_pos: usize,
    rows_per_block: usize,
    num_blocks: usize,
    next_block: usize,
    pivots: usize,
    // scratch
    seg: Vec<usize>,
    pos: Vec<usize>,
    new_seg: Vec<usize>,
    path: Vec<usize>,
}

impl Simplex {
    fn new(geo: &Geometry, a: &[f64], b: &[f64]) -> Self {
        let (m, n) = (a.len(), b.len());
        let nodes = m + n + 1;
        let root = m + n;
        let (ax, ay) = geo.a.iter().map(|p| (p[0], p[1])).unzip();
        let (bx, by) = geo.b.iter().map(|p| (p[0], p[1])).unzip();
        // The bounding-box diagonal bounds every cost; real potentials are sums of at most
        // `nodes` costs along tree paths, so H below exceeds any real reduced cost.
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in geo.a.iter().chain(&geo.b) {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let diag = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
        let h = 4.0 * (nodes as f64 + 1.0) * (diag + 1.0);
        let mut s = Simplex {
            m,
            n,
            ax,
            ay,
            bx,
            by,
            root,
            parent: vec![root; nodes],
            pred: (0..nodes).map(|u| m * n + u).collect(),
            up: (0..nodes).map(|u| u < m).collect(),
            flow: a.iter().chain(b).copied().chain([0.0]).collect(),
            thread: (0..nodes).map(|u| (u + 1) % nodes).collect(),
            rev_thread: (0..nodes).map(|u| (u + nodes - 1) % nodes).collect(),
            succ: vec![1; nodes],
            pr: vec![0.0; nodes],
            kh: (0..nodes)
                .map(|u| {
                    if u < m {
                        -h
                    } else if u < m + n {
                        h
                    } else {
                        0.0
                    }
                })
                .collect(),
            h,
            tol: 1e-12 * diag,
            margin: 1e-12 * h,
            in_tree: vec![false; m * n],
            n_pos: n,
            rows_per_block: 1,
            num_blocks: 1,
            next_block: 0,
            pivots: 0,
            seg: Vec::new(),
            pos: vec![0; nodes],
            new_seg: Vec::new(),
            path: Vec::new(),
        };
        s.succ[root] = nodes;
        s.parent[root] = NONE;
        s.pred[root] = NONE;
        let block = ((m * n) as f64).sqrt().ceil().max(10.0) as usize;
        s.rows_per_block = block.div_ceil(n).max(1);
        s.num_blocks = m.div_ceil(s.rows_per_block);
        s
    }

    /// Cost of real arc (i, j), in scaled units.
    #[inline]
    fn cost(&self, i: usize, j: usize) -> f64 {
        let (dx, dy) = (self.ax[i] - self.bx[j], self.ay[i] - self.by[j]);
        (dx * dx + dy * dy).sqrt()
    }

    fn run(&mut self) {
        let mut verified = false;
        let recompute_every = 4096;
        // Finite termination holds in exact arithmetic; this cap only guards against a
        // numerical breakdown looping forever.
        let cap = 1000 * (self.m + self.n) + 10_000_000;
        let mut stale_hits = 0;
        while self.pivots < cap {
            match self.find_entering() {
                Some((i, j)) => {
                    if self.in_tree[i * self.n + j] {
                        // rounding made a tree arc look improving: refresh and retry once
                        stale_hits += 1;
                        if stale_hits > 1 {
                            break;
                        }
                        self.recompute_potentials();
                        continue;
                    }
                    stale_hits = 0;
                    if !self.pivot(i, j) {
                        break;
                    }
                    verified = false;
                    self.pivots += 1;
                    if self.pivots.is_multiple_of(recompute_every) {
                        self.recompute_potentials();
                    }
                }
                None => {
                    if verified {
                        break;
                    }
                    self.recompute_potentials();
                    verified = true;
                }
            }
        }
    }

    /// Potentials from the tree: π_root = 0 and zero reduced cost on every tree arc.
    fn recompute_potentials(&mut self) {
        let (m, n) = (self.m, self.n);
        let mut u = self.thread[self.root];
        while u != self.root {
            let p = self.parent[u];
            let e = self.pred[u];
            let (cr, ck) = if e < m * n {
                (self.cost(e / n, e % n), 0.0)
            } else {
                (0.0, self.h)
            };
            if self.up[u] {
                self.pr[u] = self.pr[p] - cr;
                self.kh[u] = self.kh[p] - ck;
            } else {
                self.pr[u] = self.pr[p] + cr;
                self.kh[u] = self.kh[p] + ck;
            }
            u = self.thread[u];
        }
        self.n_pos = self.kh[..m + n].iter().filter(|&&k| k > 0.0).count();
    }

    /// Block search (Grigoriadis): the most negative reduced cost in the first block of
    /// rows that has one below −tol, starting after the block of the previous success.
    fn find_entering(&mut self) -> Option<(usize, usize)> {
        let (m, n) = (self.m, self.n);
        let mixed = self.n_pos != 0 && self.n_pos != m + n;
        let (bx, by) = (&self.bx[..], &self.by[..]);
        let rs = &self.pr[m..m + n];
        let ks = &self.kh[m..m + n];
        for t in 0..self.num_blocks {
            let blk = (self.next_block + t) % self.num_blocks;
            let r0 = blk * self.rows_per_block;
            let r1 = (r0 + self.rows_per_block).min(m);
            let mut best = -self.tol;
            let mut arg = (NONE, NONE);
            for i in r0..r1 {
                // The row's best arc and its index, found without a square root on the arcs
                // that cannot beat `best` (bit-identical to a full scan of the row).
                let pi = self.pr[i];
                let mix = if mixed { Some((self.kh[i], ks)) } else { None };
                let q = (self.ax[i], self.ay[i]);
                if let Some((mn, j)) = row_min_below(q, bx, by, rs, mix, best - pi, self.margin) {
                    let v = mn + pi;
                    if v < best {
                        best = v;
                        arg = (i, j);
                    }
                }
            }
            if arg.0 != NONE {
                self.next_block = (blk + 1) % self.num_blocks;
                return Some(arg);
            }
        }
        None
    }
    /// One pivot with entering arc (i, j). Returns false if no leaving arc exists (cannot
    /// happen for a transportation problem; guards against numerical breakdown).
    fn pivot(&mut self, i: usize, j: usize) -> bool {
        let (m, n) = (self.m, self.n);
        let e = i * n + j;
        let first = i;
        let second = m + j;
        let rd = self.cost(i, j) + self.pr[first] - self.pr[second];
        let kd = self.kh[first] - self.kh[second];

        // apex of the cycle
        let (mut x, mut y) = (first, second);
        while x != y {
            if self.succ[x] < self.succ[y] {
                x = self.parent[x];
            } else {
                y = self.parent[y];
            }
        }
        let join = x;

        // Leaving arc: flow is pushed first → second, up to the apex, down to first. Arcs
        // against that direction block. Ties go to the last blocking arc met when walking
        // the cycle from the apex (strongly feasible rule): closest to `first` on the first
        // side (strict <), closest to the apex on the second side (≤, and it wins ties).
        let mut delta = f64::INFINITY;
        let mut u_out = NONE;
        let mut on_first = true;
        let mut u = first;
        while u != join {
            if self.up[u] && self.flow[u] < delta {
                delta = self.flow[u];
                u_out = u;
                on_first = true;
            }
            u = self.parent[u];
        }
        u = second;
        while u != join {
            if !self.up[u] && self.flow[u] <= delta {
                delta = self.flow[u];
                u_out = u;
                on_first = false;
            }
            u = self.parent[u];
        }
        if u_out == NONE {
            return false;
        }

        if delta > 0.0 {
            u = first;
            while u != join {
                if self.up[u] {
                    self.flow[u] -= delta;
                } else {
                    self.flow[u] += delta;
                }
                u = self.parent[u];
            }
            u = second;
            while u != join {
                if self.up[u] {
                    self.flow[u] += delta;
                } else {
                    self.flow[u] -= delta;
                }
                u = self.parent[u];
            }
        }

        // u_in: the endpoint of the entering arc inside the subtree T cut off below u_out.
        let (u_in, v_in) = if on_first {
            (first, second)
        } else {
            (second, first)
        };
        let leaving = self.pred[u_out];
        let size = self.succ[u_out];

        // T in old preorder, and cut it out of the thread.
        self.seg.clear();
        let mut w = u_out;
        for _ in 0..size {
            self.pos[w] = self.seg.len();
            self.seg.push(w);
            w = self.thread[w];
        }
        let after = w;
        let before = self.rev_thread[u_out];
        self.thread[before] = after;
        self.rev_thread[after] = before;

        // Subtree sizes outside T: lose T below the apex on the old side, gain it on the new.
        u = self.parent[u_out];
        while u != join {
            self.succ[u] -= size;
            u = self.parent[u];
        }
        u = v_in;
        while u != join {
            self.succ[u] += size;
            u = self.parent[u];
        }

        // The stem u_in = w0, w1, …, wk = u_out gets reversed. New preorder of T: the old
        // subtree of w0, then for each t the old subtree of w_{t+1} minus that of w_t (w_{t+1}
        // first), all contiguous pieces of the old preorder.
        self.path.clear();
        let mut w = u_in;
        loop {
            self.path.push(w);
            if w == u_out {
                break;
            }
            w = self.parent[w];
        }
        self.new_seg.clear();
        {
            let (seg, pos, succ) = (&self.seg, &self.pos, &self.succ);
            let p0 = pos[self.path[0]];
            self.new_seg
                .extend_from_slice(&seg[p0..p0 + succ[self.path[0]]]);
            for t in 0..self.path.len() - 1 {
                let (wt, wn) = (self.path[t], self.path[t + 1]);
                let (pt, st) = (pos[wt], succ[wt]);
                let (pn, sn) = (pos[wn], succ[wn]);
                self.new_seg.extend_from_slice(&seg[pn..pt]);
                self.new_seg.extend_from_slice(&seg[pt + st..pn + sn]);
            }
        }
        debug_assert_eq!(self.new_seg.len(), size);

        // New subtree sizes on the stem: |T| for w0, |T| − old size(w_{t−1}) for w_t.
        let k = self.path.len();
        for t in (1..k).rev() {
            self.succ[self.path[t]] = size - self.succ[self.path[t - 1]];
        }
        self.succ[u_in] = size;

        // Reverse the stem's tree arcs: w_t's old arc (to w_{t+1}) becomes w_{t+1}'s arc.
        for t in (1..k).rev() {
            let (c, w) = (self.path[t - 1], self.path[t]);
            self.parent[w] = c;
            self.pred[w] = self.pred[c];
            self.up[w] = !self.up[c];
            self.flow[w] = self.flow[c];
        }
        self.parent[u_in] = v_in;
        self.pred[u_in] = e;
        self.up[u_in] = on_first; // the entering arc runs first → second
        self.flow[u_in] = delta;
        self.in_tree[e] = true;
        if leaving < m * n {
            self.in_tree[leaving] = false;
        }

        // Hang T's new preorder right after v_in.
        let nx = self.thread[v_in];
        let mut prev = v_in;
        for &w in &self.new_seg {
            self.thread[prev] = w;
            self.rev_thread[w] = prev;
            prev = w;
        }
        self.thread[prev] = nx;
        self.rev_thread[nx] = prev;

        // Shift T's potentials so that the entering arc has zero reduced cost.
        let (dr, dk) = if on_first { (-rd, -kd) } else { (rd, kd) };
        if dk == 0.0 {
            for &w in &self.new_seg {
                self.pr[w] += dr;
            }
        } else {
            // T shares one symbolic part (its nodes hang below the same root arc); it flips
            for &w in &self.new_seg {
                self.pr[w] += dr;
                self.kh[w] += dk;
            }
            if dk > 0.0 {
                self.n_pos += size;
            } else {
                self.n_pos -= size;
            }
        }
        true
    }
}

/// The smallest reduced cost less r_i of row i = (x, y), `s_j = ((c_ij − r_j) [+ (k_i − k_j)])`
/// in this order of operations, and its first index, over the arcs that may have
/// `s_j < bound` (`bound` = the reduced cost to beat minus r_i); `None` when none may.
///
/// Each lane is screened without a square root: `c_ij < r_j [− (k_i − k_j)] + bound` needs
/// `u = r_j [− (k_i − k_j)] + bound + margin > 0` and `d² ≤ u²`, and `margin` exceeds every
/// rounding error of both sides, so every arc with `s_j < bound` as computed passes. A chunk
/// of lanes with one passing is evaluated in full; the true minimum, whenever it is below
/// `bound`, lies in such a chunk, so the answer (value and first index) is the full scan's
/// whenever the caller accepts it, and is never below the full scan's otherwise.
#[inline]
fn row_min_below(
    (x, y): (f64, f64),
    bx: &[f64],
    by: &[f64],
    rs: &[f64],
    mixed: Option<(f64, &[f64])>,
    bound: f64,
    margin: f64,
) -> Option<(f64, usize)> {
    const W: usize = 8;
    let c = bound + margin;
    let (mut mn, mut arg) = (f64::INFINITY, NONE);
    let mut eval = |j0: usize, j1: usize| {
        for j in j0..j1 {
            let (dx, dy) = (x - bx[j], y - by[j]);
            let mut s = (dx * dx + dy * dy).sqrt() - rs[j];
            if let Some((ki, ks)) = mixed {
                s += ki - ks[j];
            }
            if s < mn {
                mn = s;
                arg = j;
            }
        }
    };
    let n = bx.len();
    let full = n - n % W;
    for j0 in (0..full).step_by(W) {
        let (cx, cy, cr) = (&bx[j0..j0 + W], &by[j0..j0 + W], &rs[j0..j0 + W]);
        let mut pass = 0u32;
        match mixed {
            None => {
                for l in 0..W {
                    let (dx, dy) = (x - cx[l], y - cy[l]);
                    let u = cr[l] + c;
                    pass |= u32::from((u > 0.0) & (dx * dx + dy * dy <= u * u));
                }
            }
            Some((ki, ks)) => {
                let ck = &ks[j0..j0 + W];
                for l in 0..W {
                    let (dx, dy) = (x - cx[l], y - cy[l]);
                    let u = cr[l] - (ki - ck[l]) + c;
                    pass |= u32::from((u > 0.0) & (dx * dx + dy * dy <= u * u));
                }
            }
        }
        if pass != 0 {
            eval(j0, j0 + W);
        }
    }
    eval(full, n);
    (arg != NONE).then_some((mn, arg))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Reduced costs of row i without its r_i, as pricing computed them before the screen: `out[j] = c_ij − r_j [+ k_i − k_j]`, with costs
    /// from coordinates (an elementwise map, so it vectorizes, sqrt included).
    #[inline]
    fn row_scores(
        (x, y): (f64, f64),
        bx: &[f64],
        by: &[f64],
        rs: &[f64],
        mixed: Option<(f64, &[f64])>,
        out: &mut [f64],
    ) {
        for (((o, &u), &v), &r) in out.iter_mut().zip(bx).zip(by).zip(rs) {
            let (dx, dy) = (x - u, y - v);
            *o = (dx * dx + dy * dy).sqrt() - r;
        }
        if let Some((ki, ks)) = mixed {
            for (o, &k) in out.iter_mut().zip(ks) {
                *o += ki - k;
            }
        }
    }

    /// Minimum of a slice (four lanes).
    #[inline]
    fn slice_min(s: &[f64]) -> f64 {
        let mut acc = [f64::INFINITY; 4];
        let mut it = s.chunks_exact(4);
        for c in &mut it {
            for l in 0..4 {
                acc[l] = if c[l] < acc[l] { c[l] } else { acc[l] };
            }
        }
        let mut mn = acc[0].min(acc[1]).min(acc[2].min(acc[3]));
        for &v in it.remainder() {
            if v < mn {
                mn = v;
            }
        }
        mn
    }

    /// The full scan that pricing did before the screen: every reduced cost, its minimum
    /// and the first index of it.
    fn full_scan(
        q: (f64, f64),
        bx: &[f64],
        by: &[f64],
        rs: &[f64],
        mixed: Option<(f64, &[f64])>,
    ) -> (f64, usize) {
        let mut out = vec![0.0; bx.len()];
        row_scores(q, bx, by, rs, mixed, &mut out);
        let mn = slice_min(&out);
        (mn, out.iter().position(|&v| v == mn).unwrap())
    }

    proptest! {
        /// Whenever the full scan's best arc would enter (its reduced cost is below the one
        /// to beat), the screened scan returns exactly it; otherwise it never returns a
        /// better-looking one. `best` is set at, just above and just below a lane's own
        /// reduced cost, where a screen without slack drops it (the committed regression
        /// case); half the cases carry the symbolic big-M terms (k ∈ {−1, 0, 1}).
        #[test]
        fn screened_row_minimum_is_the_full_scans(
            q in (-1.0..1.0f64, -1.0..1.0f64),
            pts in prop::collection::vec(
                (-1.0..1.0f64, -1.0..1.0f64, -4.0..4.0f64, -1i32..=1),
                1..70,
            ),
            pi in -4.0..4.0f64,
            ki in -1i32..=1,
            mixed in any::<bool>(),
            lane in any::<prop::sample::Index>(),
            nudge in prop::sample::select(vec![-1e-9, -1e-15, 0.0, 1e-16, 1e-15, 1e-9, 0.5]),
        ) {
            let bx: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let by: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let rs: Vec<f64> = pts.iter().map(|p| p.2).collect();
            // the solver's H and margin for this size (real terms well inside H / 4)
            let h = 4.0 * (2.0 * pts.len() as f64 + 2.0) * (3.0 + 1.0);
            let ks: Vec<f64> = pts.iter().map(|p| p.3 as f64 * h).collect();
            let mix = mixed.then_some((ki as f64 * h, &ks[..]));
            let k = lane.index(pts.len());
            let (dx, dy) = (q.0 - bx[k], q.1 - by[k]);
            let mut sk = (dx * dx + dy * dy).sqrt() - rs[k];
            if let Some((ki, ks)) = mix {
                sk += ki - ks[k];
            }
            let vk = sk + pi;
            let best = vk + nudge * vk.abs().max(1.0);
            let got = row_min_below(q, &bx, &by, &rs, mix, best - pi, 1e-12 * h);
            let (mn, j) = full_scan(q, &bx, &by, &rs, mix);
            if mn + pi < best {
                prop_assert_eq!(got, Some((mn, j)));
            } else if let Some((g, _)) = got {
                prop_assert!(g + pi >= best);
            }
        }
    }
}
