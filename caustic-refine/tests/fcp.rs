//! Farthest-closest point matching (Alg. 2) against its oracles, and adversarial inputs.

mod common;

use caustic_refine::{FarthestClosest, Refiner, farthest_closest_brute_force};
use common::*;
use proptest::prelude::*;

fn fast(from: &[[f64; 2]], to: &[[f64; 2]]) -> Vec<usize> {
    FarthestClosest::new().matching(from, to).unwrap().0
}

/// The fast path equals the brute force on these sets.
fn assert_equals_brute_force(from: &[[f64; 2]], to: &[[f64; 2]]) {
    assert_eq!(
        fast(from, to),
        farthest_closest_brute_force(from, to).unwrap()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn fast_equals_brute_force_without_ties((from, to) in pair_of(coord(), 80)) {
        let f = fast(&from, &to);
        prop_assert!(is_bijection(&f, to.len()));
        prop_assert_eq!(f, farthest_closest_brute_force(&from, &to).unwrap());
    }

    #[test]
    fn fast_equals_brute_force_with_ties_and_duplicates((from, to) in pair_of(grid_coord(), 60)) {
        let f = fast(&from, &to);
        prop_assert!(is_bijection(&f, to.len()));
        prop_assert_eq!(f, farthest_closest_brute_force(&from, &to).unwrap());
    }

    #[test]
    fn brute_force_equals_the_literal_cubic_reading((from, to) in pair_of(grid_coord(), 20)) {
        prop_assert_eq!(farthest_closest_brute_force(&from, &to).unwrap(), naive_fcp(&from, &to));
    }

    #[test]
    fn brute_force_equals_the_literal_cubic_reading_continuous((from, to) in pair_of(coord(), 25)) {
        prop_assert_eq!(farthest_closest_brute_force(&from, &to).unwrap(), naive_fcp(&from, &to));
    }

    /// All of I far away from B: every i shares its closest b, the case that breaks
    /// eager re-querying and lazy heaps alike.
    #[test]
    fn fast_equals_brute_force_far_apart((from, to) in pair_of(coord(), 60), dx in 5.0f64..1e4) {
        let from: Vec<[f64; 2]> = from.iter().map(|p| [p[0] + dx, p[1] - 0.3 * dx]).collect();
        prop_assert_eq!(fast(&from, &to), farthest_closest_brute_force(&from, &to).unwrap());
    }
}

#[test]
fn realistic_sets_equal_brute_force() {
    for (m, seed) in [(1000, 1), (2500, 2)] {
        let b = caustic_like(m, seed);
        let near = jitter(&b, 0.01, seed + 10);
        assert_equals_brute_force(&near, &b);
        let resample = caustic_like(m, seed + 20);
        assert_equals_brute_force(&resample, &b);
    }
}

#[test]
fn far_and_scaled_sets_equal_brute_force() {
    let b = uniform(400, 5);
    let far: Vec<[f64; 2]> = uniform(400, 6)
        .iter()
        .map(|p| [p[0] + 1000.0, p[1]])
        .collect();
    assert_equals_brute_force(&far, &b);
    // huge and tiny coordinate scales (the key quantum follows the data)
    for s in [1e-120, 1e-9, 1e9, 1e140] {
        let a: Vec<[f64; 2]> = uniform(300, 7)
            .iter()
            .map(|p| [p[0] * s, p[1] * s])
            .collect();
        let c: Vec<[f64; 2]> = uniform(300, 8)
            .iter()
            .map(|p| [p[0] * s, p[1] * s])
            .collect();
        assert_eq!(
            fast(&a, &c),
            farthest_closest_brute_force(&a, &c).unwrap(),
            "scale {s}"
        );
    }
}

/// With all of B at one point, Alg. 2 matches I in order of decreasing distance (ties: smaller
/// index first) to B's indices in increasing order.
fn expected_for_single_target(from: &[[f64; 2]], b: [f64; 2]) -> Vec<usize> {
    let d2 = |p: [f64; 2]| (p[0] - b[0]) * (p[0] - b[0]) + (p[1] - b[1]) * (p[1] - b[1]);
    let mut order: Vec<usize> = (0..from.len()).collect();
    order.sort_by(|&x, &y| d2(from[y]).total_cmp(&d2(from[x])).then(x.cmp(&y)));
    let mut perm = vec![0; from.len()];
    for (k, &i) in order.iter().enumerate() {
        perm[i] = k;
    }
    perm
}

/// Large enough (≥ 16384 target positions) for the loop's prefetching path, which must
/// change nothing.
#[test]
fn a_set_above_the_prefetching_size_equals_brute_force() {
    let b = caustic_like(16_500, 51);
    let near = jitter(&b, 0.003, 52);
    assert_equals_brute_force(&near, &b);
}

/// A run leaves its buffers (entry arena, positions, tree) to the next; whatever they held
/// must never show, whatever the sizes and duplicates of the runs before.
#[test]
fn arenas_left_by_earlier_runs_never_show_in_a_result() {
    let big = caustic_like(2500, 61);
    let big_i = jitter(&big, 0.01, 62);
    let small = uniform(300, 63);
    let small_i = uniform(300, 64);
    // many duplicates on a coarse grid: other position counts and index runs
    let snap = |v: &[[f64; 2]]| -> Vec<[f64; 2]> {
        v.iter()
            .map(|p| [(p[0] * 8.0).round() / 8.0, (p[1] * 8.0).round() / 8.0])
            .collect()
    };
    let (dup, dup_i) = (snap(&uniform(900, 65)), snap(&uniform(900, 66)));
    let expect_big = farthest_closest_brute_force(&big_i, &big).unwrap();
    let expect_small = farthest_closest_brute_force(&small_i, &small).unwrap();
    let expect_dup = farthest_closest_brute_force(&dup_i, &dup).unwrap();
    for _ in 0..3 {
        assert_eq!(fast(&big_i, &big), expect_big);
        assert_eq!(fast(&small_i, &small), expect_small);
        assert_eq!(fast(&dup_i, &dup), expect_dup);
        assert_eq!(
            fast(&dup, &dup_i),
            farthest_closest_brute_force(&dup, &dup_i).unwrap()
        );
    }
}

#[test]
fn ten_thousand_identical_points() {
    let m = 10_000;
    let same = vec![[0.25, -0.5]; m];
    // identical on both sides: all ties, so the smallest i takes the smallest j each step
    assert_eq!(fast(&same, &same), (0..m).collect::<Vec<_>>());
    // identical targets, spread sources
    let spread = uniform(m, 11);
    assert_eq!(
        fast(&spread, &same),
        expected_for_single_target(&spread, [0.25, -0.5])
    );
    // identical sources, spread targets: a bijection, and equal to brute force on a smaller copy
    let f = fast(&same, &spread);
    assert!(is_bijection(&f, m));
    let small = &spread[..1500];
    assert_equals_brute_force(&same[..1500], small);
}

#[test]
fn heavy_duplicates_mixed_with_distinct_points() {
    // 40% of each set on 5 points, the rest spread: multiplicities and ties everywhere.
    let mk = |seed: u64| -> Vec<[f64; 2]> {
        let u = uniform(1200, seed);
        u.iter()
            .enumerate()
            .map(|(k, p)| {
                if k % 5 < 2 {
                    [(k % 5) as f64 * 0.1, 0.2]
                } else {
                    *p
                }
            })
            .collect()
    };
    let (a, b) = (mk(21), mk(22));
    assert_equals_brute_force(&a, &b);
}

#[test]
fn far_offset_large_is_a_bijection_and_stays_lazy() {
    let m = 20_000;
    let b = uniform(m, 31);
    let far: Vec<[f64; 2]> = uniform(m, 32)
        .iter()
        .map(|p| [p[0] + 100.0, p[1]])
        .collect();
    let (perm, stats) = FarthestClosest::new().matching(&far, &b).unwrap();
    assert!(is_bijection(&perm, m));
    // eager re-querying would need ~m²/2 = 2·10⁸ queries here
    assert!(stats.queries < 60 * m, "{stats:?}");
}

#[test]
fn single_point_and_identity() {
    assert_eq!(fast(&[[3.0, 4.0]], &[[-1.0, 0.5]]), vec![0]);
    let b = caustic_like(3000, 41);
    assert_eq!(fast(&b, &b), (0..3000).collect::<Vec<_>>());
}

#[test]
fn refine_reports_displacement_and_counters() {
    let b = uniform(500, 51);
    let i = jitter(&b, 0.02, 52);
    let r = FarthestClosest::new().refine(&i, &b).unwrap();
    let perm = r.perm().unwrap();
    let sum: f64 = perm
        .iter()
        .enumerate()
        .map(|(k, &j)| ((i[k][0] - b[j][0]).powi(2) + (i[k][1] - b[j][1]).powi(2)).sqrt())
        .sum();
    assert!((r.info.displacement - sum).abs() < 1e-9);
    let s = r.info.fcp.unwrap();
    assert_eq!((s.source_positions, s.target_positions), (500, 500));
    assert!(s.queries >= 500 && r.info.queries == s.queries);
    assert_eq!(r.info.method, "farthest-closest");
}

/// Two different shapes that only partly overlap (as in the blend pipeline: a spline image of
/// the photons against samples of a letter): most bounds are melded many times, so the
/// tightening, the in-hand query and the in-hand match all run, and the cache of nearest
/// targets goes stale. Duplicated targets add stale stamps.
#[test]
fn partly_overlapping_shapes_equal_brute_force() {
    let m = 3000;
    let i = caustic_like(m, 61);
    let mut b: Vec<[f64; 2]> = uniform(m, 62)
        .iter()
        .map(|p| [0.6 * p[0] + 0.5, 0.25 * p[1] - 0.2])
        .collect();
    for k in (0..m).step_by(7) {
        b[k] = b[k / 2];
    }
    let (perm, stats) = FarthestClosest::new().matching(&i, &b).unwrap();
    assert_eq!(perm, farthest_closest_brute_force(&i, &b).unwrap());
    assert!(
        stats.tightened > 0 && stats.requeries > 0 && stats.melds > 0,
        "{stats:?}"
    );
}
