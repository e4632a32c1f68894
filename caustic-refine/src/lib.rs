//! # caustic-refine
//!
//! The refinement step of Günther et al., "Stylized Caustics: Progressive Rendering of
//! Animated Caustics" (CGF 2016): a map h from the interpolated caustic photons I = y(A) onto
//! the target samples B, computed anew every iteration (**§5.2, Alg. 2**), and the three
//! alternatives the paper compares it with (**§8.2**).
//!
//! | method | type | bijective | what it does |
//! |---|---|---|---|
//! | `farthest-closest` (default) | [`FarthestClosest`] | yes | Alg. 2 exactly: repeatedly match the i farthest from its closest remaining b |
//! | `random` | [`RandomPermutation`] | yes | a seeded uniform permutation |
//! | `inverse-cdf` | [`InverseCdf`] | yes | pairs i and b through a shared ξ of grid CDFs (default 2048 × 2048) |
//! | `bidirectional` | [`Bidirectional`] | no | each i to its closest b, then each unchosen b from its closest i; flux split by out-degree |
//!
//! All four implement one trait, [`Refiner`], and return a [`Refinement`]: a [`Matching`]
//! (a permutation, or a weighted plan for `bidirectional`) plus a [`RefineInfo`].
//! [`farthest_closest_brute_force`] is the O(m²) oracle of the fast matching, and [`KdTree`]
//! the exact nearest-neighbour index underneath; [`neighbour_lists`] gives every point's k
//! nearest others on the same tree (the structure metrics of `caustic-blend` use it).
//!
//! **Ties** are part of the definition: distances are squared Euclidean in f64; "closest"
//! breaks ties to the smallest index of B, "farthest" to the smallest index of I. With that
//! rule the fast matching equals the brute force on every input, duplicates included.
//!
//! **Design notes.** Identical points are collapsed into positions with multiplicities first
//! (no jitter: the result stays exact), so 10k equal photons cost one heap entry and one tree
//! slot. The nearest-neighbour index is this crate's own kd-tree rather than kiddo's (kiddo is
//! the test oracle and a bench row): Alg. 2 removes targets until the tree is empty, and the
//! tree needs live-point boxes refit on removal, exact smallest-index tie-breaking, and no
//! bucket limit on equal coordinates. The matching keeps *upper* bounds, not stale lower
//! ones, so all of I far from B (every i sharing one closest b) costs re-queries only for the
//! entries that reach the top, not Θ(m) per step. Parallel parts (the initial all-points
//! query) give the same bits with any number of rayon threads.
//!
//! ```
//! use caustic_refine::{FarthestClosest, Refiner, farthest_closest_brute_force};
//! // B: a 10×10 grid; I: the same grid, jittered and listed in reverse.
//! let b: Vec<[f64; 2]> = (0..100).map(|k| [(k % 10) as f64, (k / 10) as f64]).collect();
//! let i: Vec<[f64; 2]> = b.iter().rev().enumerate()
//!     .map(|(k, p)| [p[0] + 0.01 * (k % 3) as f64, p[1] - 0.013 * (k % 5) as f64])
//!     .collect();
//! let h = FarthestClosest::new().refine(&i, &b).unwrap();
//! let perm = h.perm().unwrap();
//! // every jittered point goes back to its own grid point ...
//! assert!(perm.iter().enumerate().all(|(k, &j)| j == 99 - k));
//! // ... and the fast path equals the brute-force Alg. 2
//! assert_eq!(perm, farthest_closest_brute_force(&i, &b).unwrap().as_slice());
//! ```

mod bidirectional;
mod error;
mod fcp;
mod heap;
mod inverse_cdf;
mod kdtree;
mod positions;
mod prefetch;
mod random;
mod tree;

pub use bidirectional::Bidirectional;
pub use error::{MAX_COORDINATE, RefineError, Side};
pub use fcp::{FcpStats, farthest_closest_brute_force};
pub use inverse_cdf::{DEFAULT_GRID, InverseCdf, MAX_GRID};
pub use kdtree::{KdTree, MAX_NEIGHBOURS, neighbour_lists};
pub use random::RandomPermutation;

/// A point of the plane.
pub type Point = [f64; 2];

/// One edge of a refinement plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanEntry {
    /// Index into I.
    pub i: usize,
    /// Index into B.
    pub j: usize,
    /// Share of i's flux carried by this edge; sums to 1 over the edges of each i.
    pub weight: f64,
    /// Share of j's flux arriving by this edge; sums to 1 over the edges of each j.
    pub target_weight: f64,
}

/// What a refinement produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Matching {
    /// `perm[i]` = index into B of h(i); a bijection of 0..m.
    Bijection(Vec<usize>),
    /// Weighted edges sorted by (i, j), for methods that are not bijective.
    Plan(Vec<PlanEntry>),
}

/// Counters and timing of one refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineInfo {
    /// The method's command-line name.
    pub method: &'static str,
    /// |I|.
    pub m: usize,
    /// |B|.
    pub n: usize,
    /// Σ over edges of weight · ‖i − b‖ (for a bijection: Σ_i ‖i − h(i)‖).
    pub displacement: f64,
    /// Largest ‖i − b‖ over the edges.
    pub max_distance: f64,
    /// Nearest-neighbour queries made (0 for `random`).
    pub queries: usize,
    /// Farthest-closest counters (`farthest-closest` only).
    pub fcp: Option<FcpStats>,
    /// Wall-clock seconds, validation included.
    pub seconds: f64,
}

impl RefineInfo {
    pub(crate) fn new(method: &'static str, m: usize, n: usize) -> Self {
        RefineInfo {
            method,
            m,
            n,
            displacement: 0.0,
            max_distance: 0.0,
            queries: 0,
            fcp: None,
            seconds: 0.0,
        }
    }

    pub(crate) fn with_queries(mut self, q: usize) -> Self {
        self.queries = q;
        self
    }
}

/// The result of a [`Refiner`].
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The map I → B.
    pub matching: Matching,
    /// Counters and timing.
    pub info: RefineInfo,
}

impl Refinement {
    /// The permutation, for bijective methods.
    pub fn perm(&self) -> Option<&[usize]> {
        match &self.matching {
            Matching::Bijection(p) => Some(p),
            Matching::Plan(_) => None,
        }
    }

    /// The map as weighted edges sorted by (i, j); a bijection gives one edge of weight 1
    /// per i.
    pub fn plan(&self) -> Vec<PlanEntry> {
        match &self.matching {
            Matching::Bijection(p) => p
                .iter()
                .enumerate()
                .map(|(i, &j)| PlanEntry {
                    i,
                    j,
                    weight: 1.0,
                    target_weight: 1.0,
                })
                .collect(),
            Matching::Plan(e) => e.clone(),
        }
    }

    pub(crate) fn finish(
        matching: Matching,
        from: &[Point],
        to: &[Point],
        mut info: RefineInfo,
        start: std::time::Instant,
    ) -> Refinement {
        let len = |i: usize, j: usize| tree::dist2(from[i], to[j]).sqrt();
        let (mut sum, mut max) = (0.0f64, 0.0f64);
        match &matching {
            Matching::Bijection(p) => {
                for (i, &j) in p.iter().enumerate() {
                    let d = len(i, j);
                    sum += d;
                    max = max.max(d);
                }
            }
            Matching::Plan(e) => {
                for x in e {
                    let d = len(x.i, x.j);
                    sum += x.weight * d;
                    max = max.max(d);
                }
            }
        }
        info.displacement = sum;
        info.max_distance = max;
        info.seconds = start.elapsed().as_secs_f64();
        Refinement { matching, info }
    }
}

/// A refinement method h: I → B.
///
/// Methods take the coordinates as given (no normalization). Errors: an empty set, a
/// non-finite or out-of-range coordinate, sizes that differ for a bijective method, and
/// method-specific parameter errors. Every method is deterministic: the same input (and seed)
/// gives the same output with any number of rayon threads.
pub trait Refiner {
    /// The method's command-line name.
    fn name(&self) -> &'static str;

    /// Whether [`refine`](Self::refine) returns [`Matching::Bijection`].
    fn is_bijective(&self) -> bool;

    /// Map `from` (I) onto `to` (B).
    fn refine(&self, from: &[Point], to: &[Point]) -> Result<Refinement, RefineError>;
}

/// The refiner of a command-line method name, with default parameters.
///
/// ```
/// let r = caustic_refine::by_name("inverse-cdf").unwrap();
/// assert_eq!(r.name(), "inverse-cdf");
/// assert!(caustic_refine::by_name("nearest").is_err());
/// ```
pub fn by_name(name: &str) -> Result<Box<dyn Refiner + Send + Sync>, RefineError> {
    Ok(match name {
        "farthest-closest" => Box::new(FarthestClosest::new()),
        "random" => Box::new(RandomPermutation::new()),
        "inverse-cdf" => Box::new(InverseCdf::new()),
        "bidirectional" => Box::new(Bidirectional::new()),
        _ => return Err(RefineError::UnknownMethod(name.to_string())),
    })
}

/// Farthest closest point assignment, paper §5.2, Alg. 2, exact (see the crate docs for the
/// tie-breaking rule). Bijective.
///
/// A kd-tree of B with removal, one pairing heap of upper-bounded candidates per live b
/// (melded into a neighbour's when that b is taken) and a heap of those heaps; the proof that
/// it returns Alg. 2's argmax at every step is in the source (`fcp.rs`). The initial
/// nearest-neighbour pass runs on rayon; the result does not depend on the thread count.
///
/// Memory: about 240 bytes a point (64 a distinct source position for the candidates, the
/// rest for the two sets' positions and the kd-tree). A run leaves its buffers to the next,
/// for the whole process: the candidates of up to 2²⁰ positions (64 MiB), the rest of runs
/// of up to 2¹⁷ points (23 MiB). Refinement runs again every blended iteration, and fresh
/// buffers cost their page faults. Results never depend on them.
///
/// ```
/// use caustic_refine::{FarthestClosest, Refiner};
/// let from = [[0.0, 0.0], [1.0, 0.0], [5.0, 0.0]];
/// let to = [[1.1, 0.0], [0.1, 0.0], [2.0, 0.0]];
/// let r = FarthestClosest::new().refine(&from, &to).unwrap();
/// assert_eq!(r.perm().unwrap(), &[1, 0, 2]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FarthestClosest;

impl FarthestClosest {
    /// The method has no parameters.
    pub fn new() -> Self {
        FarthestClosest
    }

    /// The permutation and the run's counters.
    pub fn matching(
        &self,
        from: &[Point],
        to: &[Point],
    ) -> Result<(Vec<usize>, FcpStats), RefineError> {
        validate_bijective(from, to)?;
        Ok(fcp::farthest_closest(from, to))
    }
}

impl Refiner for FarthestClosest {
    fn name(&self) -> &'static str {
        "farthest-closest"
    }

    fn is_bijective(&self) -> bool {
        true
    }

    fn refine(&self, from: &[Point], to: &[Point]) -> Result<Refinement, RefineError> {
        let t = std::time::Instant::now();
        let (perm, stats) = self.matching(from, to)?;
        let mut info =
            RefineInfo::new("farthest-closest", from.len(), to.len()).with_queries(stats.queries);
        info.fcp = Some(stats);
        Ok(Refinement::finish(
            Matching::Bijection(perm),
            from,
            to,
            info,
            t,
        ))
    }
}

/// Largest set size (indices are 32-bit inside; one value is reserved).
pub const MAX_POINTS: usize = u32::MAX as usize - 1;

/// Check one set: non-empty, at most [`MAX_POINTS`], finite coordinates of magnitude at most
/// [`MAX_COORDINATE`].
pub fn validate_points(points: &[Point], side: Side) -> Result<(), RefineError> {
    if points.is_empty() {
        return Err(RefineError::Empty(side));
    }
    if points.len() > MAX_POINTS {
        return Err(RefineError::TooLarge {
            side,
            len: points.len(),
            max: MAX_POINTS,
        });
    }
    for (index, p) in points.iter().enumerate() {
        let [x, y] = *p;
        if !x.is_finite() || !y.is_finite() {
            return Err(RefineError::NonFinite { side, index, x, y });
        }
        if x.abs() > MAX_COORDINATE || y.abs() > MAX_COORDINATE {
            return Err(RefineError::OutOfRange { side, index, x, y });
        }
    }
    Ok(())
}

/// Check both sets and that their sizes are equal (what a bijection needs).
pub fn validate_bijective(from: &[Point], to: &[Point]) -> Result<(), RefineError> {
    validate_points(from, Side::From)?;
    validate_points(to, Side::To)?;
    if from.len() != to.len() {
        return Err(RefineError::SizeMismatch {
            from_len: from.len(),
            to_len: to.len(),
        });
    }
    Ok(())
}
