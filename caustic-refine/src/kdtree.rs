//! A public nearest-neighbour index over a point set (the query engine of this crate).

use rayon::prelude::*;

use crate::positions::{Positions, morton_order};
use crate::tree::Tree;
use crate::{Point, RefineError, Side, validate_points};

/// The largest neighbour count [`neighbour_lists`] answers.
pub const MAX_NEIGHBOURS: usize = 32;

/// The `k` nearest other points of every point of `points`, flattened: entries
/// `k·i .. k·(i + 1)` are point i's, nearest first.
///
/// Distances are squared Euclidean in f64. Ties are part of the answer, so the lists are a
/// function of the input alone: the duplicates of a point come first (distance 0, in index
/// order); among distinct positions at equal distance, the one whose smallest index is smaller
/// comes first, and the points of one position come in index order. Parallel (rayon); the
/// result does not depend on the number of threads.
///
/// ```
/// use caustic_refine::neighbour_lists;
/// let pts = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [1.0, 0.0]];
/// let nb = neighbour_lists(&pts, 2).unwrap();
/// // point 0: the two copies of (1, 0); point 1: its copy, then (0, 0)
/// assert_eq!(&nb[0..2], &[1, 3]);
/// assert_eq!(&nb[2..4], &[3, 0]);
/// // point 2: the copies of (1, 0), index order
/// assert_eq!(&nb[4..6], &[1, 3]);
/// ```
pub fn neighbour_lists(points: &[Point], k: usize) -> Result<Vec<u32>, RefineError> {
    validate_points(points, Side::From)?;
    let m = points.len();
    if k == 0 || k >= m || k > MAX_NEIGHBOURS {
        return Err(RefineError::NeighbourCount {
            k,
            len: m,
            max: MAX_NEIGHBOURS,
        });
    }
    let pos = Positions::new(points);
    let tree = Tree::over(&pos);
    // A point's k nearest others lie in its own position and the k nearest other positions
    // (each holds at least one point): k + 1 positions by (distance, smallest index), which
    // is the order above. The query size is rounded up to one of a few compiled sizes.
    let slots = match k + 1 {
        0..=3 => near_positions::<3>(&tree, &pos.xy),
        4..=5 => near_positions::<5>(&tree, &pos.xy),
        6..=9 => near_positions::<9>(&tree, &pos.xy),
        10..=17 => near_positions::<17>(&tree, &pos.xy),
        _ => near_positions::<{ MAX_NEIGHBOURS + 1 }>(&tree, &pos.xy),
    };
    let width = slots.len() / pos.len();
    let mut position_of = vec![0u32; m];
    for p in 0..pos.len() {
        for &i in pos.indices(p) {
            position_of[i as usize] = p as u32;
        }
    }
    let mut out = vec![0u32; m * k];
    out.par_chunks_mut(k)
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, list)| {
            let p = position_of[i] as usize;
            let mut n = 0;
            // slot 0 is the point's own position (the only one at distance 0)
            for &s in &slots[p * width..(p + 1) * width] {
                for &j in pos.indices(s as usize) {
                    if j as usize != i && n < k {
                        list[n] = j;
                        n += 1;
                    }
                }
                if n == k {
                    break;
                }
            }
            debug_assert_eq!(n, k);
        });
    Ok(out)
}

/// The `K` nearest positions of every position, itself first, flattened; with fewer than `K`
/// positions in all, each list holds all of them.
fn near_positions<const K: usize>(tree: &Tree, xy: &[Point]) -> Vec<u32> {
    let width = K.min(xy.len());
    let mut found: Vec<[u32; K]> = Vec::new();
    tree.nearest_k_into::<K, _>(xy, |_, (s, _, _)| s, &mut found);
    found
        .iter()
        .flat_map(|s| s[..width].iter().copied())
        .collect()
}

/// A static 2D kd-tree for exact nearest-neighbour queries.
///
/// Duplicated points are stored once; a query answers the smallest index among the nearest
/// points (ties in squared distance included), so answers are a function of the input alone.
/// Building and batch queries use rayon; results do not depend on the number of threads.
///
/// ```
/// use caustic_refine::KdTree;
/// let tree = KdTree::new(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 2.0]]).unwrap();
/// // two copies of (1, 0): the smaller index answers; the distance is squared
/// let (j, d2) = tree.nearest([0.9, 0.1]).unwrap();
/// assert_eq!(j, 1);
/// assert!((d2 - 0.02).abs() < 1e-15);
/// assert_eq!(tree.nearest_all(&[[0.0, 1.0], [0.1, 1.9]]).unwrap()[1].0, 3);
/// ```
#[derive(Debug, Clone)]
pub struct KdTree {
    tree: Tree,
    /// Smallest input index at each tree slot's position.
    index: Vec<usize>,
    len: usize,
}

impl KdTree {
    /// Build over `points` (finite, non-empty).
    pub fn new(points: &[Point]) -> Result<KdTree, RefineError> {
        validate_points(points, Side::To)?;
        Ok(Self::new_unchecked(points))
    }

    pub(crate) fn new_unchecked(points: &[Point]) -> KdTree {
        let tree = Tree::over(&Positions::new(points));
        let index = (0..tree.len() as u32)
            .map(|s| tree.key(s) as usize)
            .collect();
        KdTree {
            tree,
            index,
            len: points.len(),
        }
    }

    /// Number of points (duplicates counted).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the tree holds no points (never: construction rejects empty sets).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `(index, squared distance)` of the point nearest to `q`, ties to the smallest index.
    pub fn nearest(&self, q: Point) -> Result<(usize, f64), RefineError> {
        validate_points(&[q], Side::From)?;
        Ok(self.nearest_unchecked(q))
    }

    #[inline]
    pub(crate) fn nearest_unchecked(&self, q: Point) -> (usize, f64) {
        let (s, d2) = self.tree.nearest(q).expect("non-empty tree");
        (self.index[s as usize], d2)
    }

    /// [`nearest`](Self::nearest) for every query, in parallel.
    pub fn nearest_all(&self, queries: &[Point]) -> Result<Vec<(usize, f64)>, RefineError> {
        if !queries.is_empty() {
            validate_points(queries, Side::From)?;
        }
        Ok(self.nearest_all_unchecked(queries))
    }

    pub(crate) fn nearest_all_unchecked(&self, queries: &[Point]) -> Vec<(usize, f64)> {
        let answer = |r: Option<(u32, f64)>| {
            let (s, d2) = r.expect("non-empty tree");
            (self.index[s as usize], d2)
        };
        if queries.len() < 1024 {
            return self
                .tree
                .nearest_all(queries)
                .into_iter()
                .map(answer)
                .collect();
        }
        // Query in Morton order (consecutive queries walk the same paths: far fewer cache
        // misses), then put the answers back in the caller's order.
        let order = morton_order(queries);
        let sorted: Vec<Point> = order.iter().map(|&k| queries[k as usize]).collect();
        let found = self.tree.nearest_all(&sorted);
        let mut out = vec![(0, 0.0); queries.len()];
        for (&k, r) in order.iter().zip(found) {
            out[k as usize] = answer(r);
        }
        out
    }
}
