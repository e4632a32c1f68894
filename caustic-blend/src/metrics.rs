//! Structure metrics of a blended frame (how much of the source caustic's structure survives).
//!
//! * **kNN preservation**: for each photon, the share of its k = 8 nearest source neighbours
//!   that are still among its 8 nearest neighbours in the frame, averaged over photons
//!   (1 = every neighbourhood kept; a random shuffle gives about k/m). Neighbours come from
//!   caustic-refine's kd-tree (`neighbour_lists`); a photon is never its own neighbour. Ties
//!   at equal distance go to the smaller index (a photon's duplicates first), so the metric
//!   is a function of the positions alone; caustic data has no ties anyway.
//! * **Tearing**: the share of the source's Delaunay edges (spade) whose length in the frame
//!   exceeds 3× their source length. Duplicate source positions are one Delaunay vertex
//!   (the first photon at that position), so their copies own no edge.
//! * **Mean path length**: the mean arc length photons travelled from t = 0 to t
//!   ([`crate::Iteration::mean_path_length`]).
//!
//! [`Structure`] computes the source side once (neighbour lists and edges) and measures any
//! number of frames against it; [`knn_preservation`] and [`tearing`] are one-shot calls.

use rayon::prelude::*;
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation, mitigate_underflow};

use crate::photons::{check_extent, validate_points};
use crate::{BlendError, Point, What};

/// Neighbours per photon of the kNN preservation metric.
pub const KNN: usize = 8;
/// The most neighbours per photon [`Structure::with_k`] takes.
pub const MAX_K: usize = caustic_refine::MAX_NEIGHBOURS;
/// Stretch factor above which a Delaunay edge counts as torn.
pub const TEAR_RATIO: f64 = 3.0;

/// The source side of the structure metrics.
///
/// ```
/// use caustic_blend::Structure;
/// let src: Vec<[f64; 2]> = (0..100).map(|i| [(i % 10) as f64 + 0.01 * (i as f64).sin(), (i / 10) as f64]).collect();
/// let s = Structure::new(&src).unwrap();
/// // the source itself keeps everything and tears nothing
/// assert_eq!(s.knn_preservation(&src).unwrap(), 1.0);
/// assert_eq!(s.tearing(&src).unwrap(), 0.0);
/// // a uniform scale keeps neighbourhoods and tears nothing below 3×
/// let big: Vec<[f64; 2]> = src.iter().map(|p| [2.5 * p[0], 2.5 * p[1]]).collect();
/// assert_eq!(s.tearing(&big).unwrap(), 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    m: usize,
    k: usize,
    /// `k` neighbour indices per point, nearest first.
    neighbours: Vec<u32>,
    /// Delaunay edges (u < v), sorted.
    edges: Vec<[u32; 2]>,
    /// Source length of each edge.
    lengths: Vec<f64>,
}

impl Structure {
    /// Neighbour lists (k = [`KNN`], or m − 1 for smaller sets) and Delaunay edges of a
    /// source set of at least 3 finite points.
    pub fn new(source: &[Point]) -> Result<Structure, BlendError> {
        Self::with_k(source, KNN)
    }

    /// As [`Structure::new`] with `k` neighbours (1 ..= [`MAX_K`]; clamped to m − 1).
    pub fn with_k(source: &[Point], k: usize) -> Result<Structure, BlendError> {
        validate_points(source, What::Source)?;
        let m = source.len();
        if m < 3 {
            return Err(BlendError::TooFewPoints {
                metric: "the structure metrics",
                needed: 3,
                got: m,
            });
        }
        if k == 0 {
            return Err(BlendError::BadParameter {
                name: "k",
                value: 0.0,
                expected: "at least one neighbour",
            });
        }
        if k > MAX_K {
            return Err(BlendError::BadParameter {
                name: "k",
                value: k as f64,
                expected: "at most 32 neighbours",
            });
        }
        let k = k.min(m - 1);
        let neighbours = knn_lists(source, k)?;
        let edges = delaunay_edges(source)?;
        let lengths = edges
            .iter()
            .map(|&[u, v]| dist(source[u as usize], source[v as usize]))
            .collect();
        Ok(Structure {
            m,
            k,
            neighbours,
            edges,
            lengths,
        })
    }

    /// Number of source points.
    pub fn len(&self) -> usize {
        self.m
    }

    /// Always false (a structure has at least 3 points).
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }

    /// Neighbours per point.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The source neighbours of point `i`, nearest first, or a
    /// [`BlendError::IndexOutOfRange`] when `i` is not below [`Structure::len`].
    pub fn neighbours(&self, i: usize) -> Result<&[u32], BlendError> {
        if i >= self.m {
            return Err(BlendError::IndexOutOfRange {
                name: "point",
                index: i,
                len: self.m,
            });
        }
        Ok(&self.neighbours[i * self.k..(i + 1) * self.k])
    }

    /// The source's Delaunay edges `[u, v]` with u < v, sorted.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    fn check(&self, frame: &[Point]) -> Result<(), BlendError> {
        validate_points(frame, What::Frame)?;
        if frame.len() != self.m {
            return Err(BlendError::LengthMismatch {
                what: What::Frame,
                points: frame.len(),
                values: self.m,
                name: "source positions",
            });
        }
        Ok(())
    }

    /// Mean share of each point's source neighbours among its neighbours in `frame`
    /// (`frame[i]` is where source point i went).
    pub fn knn_preservation(&self, frame: &[Point]) -> Result<f64, BlendError> {
        self.check(frame)?;
        let now = knn_lists(frame, self.k)?;
        let k = self.k;
        let kept: usize = (0..self.m)
            .into_par_iter()
            .with_min_len(1024)
            .map(|i| {
                let (a, b) = (
                    &self.neighbours[i * k..(i + 1) * k],
                    &now[i * k..(i + 1) * k],
                );
                a.iter().filter(|x| b.contains(x)).count()
            })
            .sum();
        Ok(kept as f64 / (k * self.m) as f64)
    }

    /// Share of the source's Delaunay edges longer than [`TEAR_RATIO`] × their source
    /// length in `frame`.
    pub fn tearing(&self, frame: &[Point]) -> Result<f64, BlendError> {
        self.tearing_ratio(frame, TEAR_RATIO)
    }

    /// [`Structure::tearing`] with another stretch factor.
    pub fn tearing_ratio(&self, frame: &[Point], ratio: f64) -> Result<f64, BlendError> {
        self.check(frame)?;
        if self.edges.is_empty() {
            return Ok(0.0);
        }
        let torn = self
            .edges
            .iter()
            .zip(&self.lengths)
            .filter(|&(e, &l)| dist(frame[e[0] as usize], frame[e[1] as usize]) > ratio * l)
            .count();
        Ok(torn as f64 / self.edges.len() as f64)
    }
}

/// One-shot kNN preservation of `frame` against `source` (k = 8).
pub fn knn_preservation(source: &[Point], frame: &[Point]) -> Result<f64, BlendError> {
    let k = KNN.min(source.len().saturating_sub(1)).max(1);
    let neighbours = {
        validate_points(source, What::Source)?;
        if source.len() < 2 {
            return Err(BlendError::TooFewPoints {
                metric: "kNN preservation",
                needed: 2,
                got: source.len(),
            });
        }
        knn_lists(source, k)?
    };
    let s = Structure {
        m: source.len(),
        k,
        neighbours,
        edges: Vec::new(),
        lengths: Vec::new(),
    };
    s.knn_preservation(frame)
}

/// One-shot tearing of `frame` against `source` (Delaunay edges stretched more than 3×).
pub fn tearing(source: &[Point], frame: &[Point]) -> Result<f64, BlendError> {
    Structure::with_k(source, 1)?.tearing(frame)
}

#[inline]
fn dist(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// `k` nearest neighbours of every point (itself excluded), flattened, nearest first
/// (`caustic_refine::neighbour_lists`: ties to the smaller index; `points` already checked).
pub(crate) fn knn_lists(points: &[Point], k: usize) -> Result<Vec<u32>, BlendError> {
    caustic_refine::neighbour_lists(points, k)
        .map_err(|e| BlendError::NeighbourIndex(e.to_string()))
}

#[derive(Debug, Clone, Copy)]
struct Vertex {
    p: Point2<f64>,
    i: u32,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// The Delaunay edges `[u, v]` (u < v, sorted) of a point set, by spade.
///
/// The points are first moved to their bounding box's centre and scaled by a power of two
/// into [−1, 1]²: spade refuses coordinates below about 10⁻⁴³ or above 10⁷⁵ in magnitude, and
/// the edges do not depend on where the set lies or how large it is.
///
/// The points are checked as the rest of the crate's (as [`What::Source`]): non-empty,
/// finite, within [`crate::MAX_COORDINATE`], and, unless they all coincide (no edges),
/// spanning at least [`crate::MIN_EXTENT`]; outside these the power of two overflows.
pub fn delaunay_edges(points: &[Point]) -> Result<Vec<[u32; 2]>, BlendError> {
    validate_points(points, What::Source)?;
    match check_extent(points, What::Source) {
        Ok(()) | Err(BlendError::Coincident { .. }) => {}
        Err(e) => return Err(e),
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let c = [0.5 * lo[0] + 0.5 * hi[0], 0.5 * lo[1] + 0.5 * hi[1]];
    let half = (0.5 * hi[0] - 0.5 * lo[0]).max(0.5 * hi[1] - 0.5 * lo[1]);
    let scale = if half > 0.0 && half.is_finite() {
        2f64.powi(-(half.log2().ceil() as i32))
    } else {
        1.0
    };
    let vs: Vec<Vertex> = points
        .iter()
        .enumerate()
        .map(|(i, p)| Vertex {
            // a coordinate within 1.8e-43 of the centre's (after scaling; the set's half extent
            // is 1 here) would be spade's TooSmall: spade's own mitigation rounds it to 0
            p: mitigate_underflow(Point2::new((p[0] - c[0]) * scale, (p[1] - c[1]) * scale)),
            i: i as u32,
        })
        .collect();
    let tri = DelaunayTriangulation::<Vertex>::bulk_load_stable(vs)
        .map_err(|e| BlendError::Delaunay(format!("{e:?}")))?;
    let mut edges: Vec<[u32; 2]> = tri
        .undirected_edges()
        .map(|e| {
            let [u, v] = e.vertices();
            let (a, b) = (u.data().i, v.data().i);
            [a.min(b), a.max(b)]
        })
        .collect();
    edges.sort_unstable();
    Ok(edges)
}
