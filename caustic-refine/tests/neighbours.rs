//! `neighbour_lists` against an O(m² log m) brute force (ties and duplicates included) and
//! against kiddo on tie-free data.

mod common;

use caustic_refine::{MAX_NEIGHBOURS, RefineError, neighbour_lists};
use common::*;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use proptest::prelude::*;

/// Every other point by (squared distance, smallest index at its position, index), cut to k.
fn brute(pts: &[[f64; 2]], k: usize) -> Vec<u32> {
    let first = |j: usize| (0..pts.len()).find(|&t| pts[t] == pts[j]).unwrap();
    let mut out = Vec::new();
    for (i, p) in pts.iter().enumerate() {
        let mut others: Vec<(f64, usize, usize)> = (0..pts.len())
            .filter(|&j| j != i)
            .map(|j| {
                let (dx, dy) = (pts[j][0] - p[0], pts[j][1] - p[1]);
                (dx * dx + dy * dy, first(j), j)
            })
            .collect();
        others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        out.extend(others[..k].iter().map(|o| o.2 as u32));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Grid coordinates: many equal distances and duplicate points.
    #[test]
    fn equals_brute_force_with_ties((pts, _) in pair_of(grid_coord(), 90), k in 1usize..40) {
        prop_assume!(pts.len() >= 2);
        let k = k.min(pts.len() - 1).min(MAX_NEIGHBOURS);
        prop_assert_eq!(neighbour_lists(&pts, k).unwrap(), brute(&pts, k));
    }

    #[test]
    fn equals_brute_force((pts, _) in pair_of(coord(), 150), k in 1usize..40) {
        prop_assume!(pts.len() >= 2);
        let k = k.min(pts.len() - 1).min(MAX_NEIGHBOURS);
        prop_assert_eq!(neighbour_lists(&pts, k).unwrap(), brute(&pts, k));
    }
}

#[test]
fn a_large_set_equals_kiddo_and_does_not_depend_on_threads() {
    // 20k caustic-like points: no ties, so kiddo's lists are the same lists
    let pts = caustic_like(20_000, 5);
    let tree: ImmutableKdTree<f64, 2> = ImmutableKdTree::new_from_slice(&pts).unwrap();
    let ours = neighbour_lists(&pts, 8).unwrap();
    for (i, p) in pts.iter().enumerate() {
        let found = tree
            .query(p)
            .nearest_n::<SquaredEuclidean<f64>>(std::num::NonZeroUsize::new(9).unwrap())
            .execute();
        let theirs: Vec<u32> = found
            .iter()
            .map(|r| r.item)
            .filter(|&j| j as usize != i)
            .take(8)
            .collect();
        assert_eq!(&ours[8 * i..8 * (i + 1)], theirs.as_slice(), "point {i}");
    }
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    assert_eq!(one.install(|| neighbour_lists(&pts, 8).unwrap()), ours);
}

#[test]
fn bad_counts_and_points_are_errors() {
    let pts = uniform(10, 1);
    for k in [0, 10, 11] {
        assert!(matches!(
            neighbour_lists(&pts, k),
            Err(RefineError::NeighbourCount { len: 10, .. })
        ));
    }
    let many = uniform(100, 2);
    assert!(matches!(
        neighbour_lists(&many, MAX_NEIGHBOURS + 1),
        Err(RefineError::NeighbourCount {
            max: MAX_NEIGHBOURS,
            ..
        })
    ));
    assert!(neighbour_lists(&many, MAX_NEIGHBOURS).is_ok());
    assert!(matches!(
        neighbour_lists(&[], 1),
        Err(RefineError::Empty(_))
    ));
    assert!(matches!(
        neighbour_lists(&[[0.0, 0.0], [f64::NAN, 1.0]], 1),
        Err(RefineError::NonFinite { index: 1, .. })
    ));
    // all points equal: the others in index order
    let same = vec![[2.0, -1.0]; 5];
    assert_eq!(
        neighbour_lists(&same, 4).unwrap(),
        vec![1, 2, 3, 4, 0, 2, 3, 4, 0, 1, 3, 4, 0, 1, 2, 4, 0, 1, 2, 3]
    );
}
