//! Structure metrics against brute-force oracles (all-pairs kNN, the empty-circle Delaunay
//! test) and scipy (cKDTree, Qhull), plus mean path length against direct sums.

use std::collections::BTreeSet;

use caustic_blend::metrics::{delaunay_edges, knn_preservation, tearing};
use caustic_blend::{Blend, BlendError, BlendParams, Photons, Structure, Target, What};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn uniform(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
        .collect()
}

fn d2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// k nearest of each point by sorting all distances (ties to the smaller index).
fn brute_knn(p: &[[f64; 2]], k: usize) -> Vec<Vec<usize>> {
    (0..p.len())
        .map(|i| {
            let mut o: Vec<usize> = (0..p.len()).filter(|&j| j != i).collect();
            o.sort_by(|&a, &b| d2(p[i], p[a]).total_cmp(&d2(p[i], p[b])).then(a.cmp(&b)));
            o.truncate(k);
            o
        })
        .collect()
}

fn brute_knn_preservation(src: &[[f64; 2]], now: &[[f64; 2]], k: usize) -> f64 {
    let (a, b) = (brute_knn(src, k), brute_knn(now, k));
    let kept: usize = a
        .iter()
        .zip(&b)
        .map(|(x, y)| x.iter().filter(|j| y.contains(j)).count())
        .sum();
    kept as f64 / (k * src.len()) as f64
}

/// Delaunay edges by the empty circumcircle test over all triples (general position).
fn brute_delaunay(p: &[[f64; 2]]) -> BTreeSet<[u32; 2]> {
    let n = p.len();
    let mut edges = BTreeSet::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let (a, b, c) = (p[i], p[j], p[k]);
                let det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                if det.abs() < 1e-14 {
                    continue;
                }
                // circumcenter
                let (bx, by, cx, cy) = (b[0] - a[0], b[1] - a[1], c[0] - a[0], c[1] - a[1]);
                let d = 2.0 * (bx * cy - by * cx);
                let ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d;
                let uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d;
                let center = [a[0] + ux, a[1] + uy];
                let r2 = ux * ux + uy * uy;
                let empty = (0..n)
                    .filter(|&q| q != i && q != j && q != k)
                    .all(|q| d2(p[q], center) > r2 * (1.0 + 1e-12));
                if empty {
                    for (u, v) in [(i, j), (j, k), (i, k)] {
                        edges.insert([u as u32, v as u32]);
                    }
                }
            }
        }
    }
    edges
}

fn brute_tearing(src: &[[f64; 2]], now: &[[f64; 2]]) -> f64 {
    let e = brute_delaunay(src);
    let torn = e
        .iter()
        .filter(|[u, v]| {
            let (u, v) = (*u as usize, *v as usize);
            d2(now[u], now[v]).sqrt() > 3.0 * d2(src[u], src[v]).sqrt()
        })
        .count();
    torn as f64 / e.len() as f64
}

/// A frame that keeps some structure and scrambles the rest.
fn perturbed(src: &[[f64; 2]], seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    src.iter()
        .map(|p| {
            if rng.random_range(0.0..1.0) < 0.3 {
                [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]
            } else {
                [1.5 * p[0] + 0.02 * rng.random_range(-1.0..1.0), p[1] * 0.8]
            }
        })
        .collect()
}

#[test]
fn knn_lists_match_brute_force() {
    for (n, seed) in [(60, 1), (200, 2), (9, 3)] {
        let p = uniform(n, seed);
        let s = Structure::new(&p).unwrap();
        let want = brute_knn(&p, 8.min(n - 1));
        for (i, w) in want.iter().enumerate() {
            let got: Vec<usize> = s
                .neighbours(i)
                .unwrap()
                .iter()
                .map(|&j| j as usize)
                .collect();
            assert_eq!(&got, w, "point {i}");
        }
    }
}

#[test]
fn knn_preservation_matches_brute_force() {
    for seed in 0..5 {
        let src = uniform(150, 10 + seed);
        let now = perturbed(&src, 20 + seed);
        let got = knn_preservation(&src, &now).unwrap();
        let want = brute_knn_preservation(&src, &now, 8);
        assert_eq!(got, want, "seed {seed}");
        assert!(
            got > 0.2 && got < 0.9,
            "{got}: the perturbation keeps some structure"
        );
        let s = Structure::new(&src).unwrap();
        assert_eq!(s.knn_preservation(&now).unwrap(), want);
    }
}

#[test]
fn knn_preservation_of_a_shuffle_is_near_k_over_m() {
    let src = uniform(2000, 4);
    let mut now = src.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for i in (1..now.len()).rev() {
        now.swap(i, rng.random_range(0..=i));
    }
    let v = knn_preservation(&src, &now).unwrap();
    assert!(v < 0.01, "{v}");
}

#[test]
fn delaunay_edges_match_brute_force() {
    for (n, seed) in [(30, 6), (45, 7)] {
        let p = uniform(n, seed);
        let got: BTreeSet<[u32; 2]> = delaunay_edges(&p).unwrap().into_iter().collect();
        assert_eq!(got, brute_delaunay(&p), "n = {n}");
    }
}

#[test]
fn tearing_matches_brute_force() {
    for seed in 0..4 {
        let src = uniform(40, 30 + seed);
        let now = perturbed(&src, 40 + seed);
        let got = tearing(&src, &now).unwrap();
        let want = brute_tearing(&src, &now);
        assert_eq!(got, want, "seed {seed}");
        assert!(got > 0.0 && got < 1.0);
    }
    // exactly at the threshold is not torn, just above is
    let src = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let s = Structure::new(&src).unwrap();
    assert_eq!(
        s.tearing(&[[0.0, 0.0], [3.0, 0.0], [0.0, 1.0]]).unwrap(),
        0.0
    );
    let t = s
        .tearing(&[[0.0, 0.0], [3.000001, 0.0], [0.0, 1.0]])
        .unwrap();
    assert!((t - 1.0 / 3.0).abs() < 1e-15);
}

#[test]
fn metrics_match_scipy() {
    let f: serde_json::Value = serde_json::from_str(include_str!("fixtures/knn.json")).unwrap();
    let pts: Vec<[f64; 2]> = f["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect();
    let s = Structure::new(&pts).unwrap();
    for (i, row) in f["knn"].as_array().unwrap().iter().enumerate() {
        let want: Vec<u32> = row
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as u32)
            .collect();
        assert_eq!(s.neighbours(i).unwrap(), want.as_slice(), "point {i}");
    }
    let f: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/delaunay.json")).unwrap();
    let pts: Vec<[f64; 2]> = f["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect();
    let want: Vec<[u32; 2]> = f["edges"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| [e[0].as_u64().unwrap() as u32, e[1].as_u64().unwrap() as u32])
        .collect();
    assert_eq!(delaunay_edges(&pts).unwrap(), want);
}

#[test]
fn mean_path_length_matches_a_direct_sum() {
    let src: Vec<[f64; 2]> = uniform(500, 50);
    let target: Vec<[f64; 2]> = uniform(500, 51)
        .iter()
        .map(|p| [p[0] + 0.5, p[1] * 0.5])
        .collect();
    let photons = Photons::new(src.clone());
    for w in [0.0, 0.5] {
        let blend = Blend::new(
            &photons,
            Target::points(target.clone()).unwrap(),
            BlendParams::new().subset(60).w(w),
        )
        .unwrap();
        let it = blend.iteration(&photons, 0).unwrap();
        let (perm, b, mid) = (
            it.perm().unwrap(),
            it.target_points(),
            it.mid_points().unwrap(),
        );
        for t in [0.3, 1.0] {
            let want: f64 = (0..500)
                .map(|i| caustic_blend::Path::new(src[i], mid[i], b[perm[i]]).length(t, w))
                .sum::<f64>()
                / 500.0;
            let got = it.mean_path_length(t).unwrap();
            assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
            if w == 0.0 {
                let lin: f64 = (0..500)
                    .map(|i| t * d2(src[i], b[perm[i]]).sqrt())
                    .sum::<f64>()
                    / 500.0;
                assert!((got - lin).abs() < 1e-12 * lin);
            }
        }
        assert_eq!(it.mean_path_length(0.0).unwrap(), 0.0);
    }
}

#[test]
fn bad_metric_inputs_are_typed_errors() {
    let src = uniform(10, 1);
    assert!(matches!(
        Structure::new(&src[..2]),
        Err(BlendError::TooFewPoints { got: 2, .. })
    ));
    assert!(matches!(
        knn_preservation(&src, &src[..5]),
        Err(BlendError::LengthMismatch { .. })
    ));
    let mut bad = src.clone();
    bad[3] = [f64::NAN, 0.0];
    assert!(matches!(
        tearing(&src, &bad),
        Err(BlendError::NonFinite { index: 3, .. })
    ));
    assert!(matches!(
        Structure::new(&bad),
        Err(BlendError::NonFinite { index: 3, .. })
    ));
    assert!(matches!(
        knn_preservation(&[], &[]),
        Err(BlendError::Empty(_))
    ));
    assert!(matches!(
        Structure::with_k(&src, 0),
        Err(BlendError::BadParameter { name: "k", .. })
    ));
    assert!(matches!(
        Structure::with_k(&src, caustic_blend::metrics::MAX_K + 1),
        Err(BlendError::BadParameter { name: "k", .. })
    ));
    assert_eq!(
        Structure::with_k(&src, caustic_blend::metrics::MAX_K)
            .unwrap()
            .k(),
        caustic_blend::metrics::MAX_K.min(src.len() - 1)
    );
}

/// `delaunay_edges` is public: its input is checked as the rest of the crate's, since its
/// power-of-two scale overflowed at f64's extremes (a 2e308 span gave no edges, a 1e-310
/// span spade's "TooLarge").
#[test]
fn delaunay_edges_check_their_input() {
    assert_eq!(
        delaunay_edges(&[]).unwrap_err(),
        BlendError::Empty(What::Source)
    );
    assert!(matches!(
        delaunay_edges(&[[f64::NAN, 0.0], [0.0, 0.0], [1.0, 0.0]]),
        Err(BlendError::NonFinite { index: 0, .. })
    ));
    assert!(matches!(
        delaunay_edges(&[[-1e308, 0.0], [1e308, 0.0], [0.0, 1e308]]),
        Err(BlendError::OutOfRange { index: 0, .. })
    ));
    let tiny = [[0.0, 0.0], [1e-310, 0.0], [0.0, 1e-310], [1e-310, 1e-310]];
    assert!(matches!(
        delaunay_edges(&tiny),
        Err(BlendError::TinyExtent {
            what: What::Source,
            ..
        })
    ));
    assert!(matches!(
        Structure::new(&tiny),
        Err(BlendError::TinyExtent { .. })
    ));
    // coincident points have no edges, as before
    assert!(delaunay_edges(&[[1.0, 1.0]; 5]).unwrap().is_empty());
    // within the bounds, the scale does not change the edges
    let unit = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.1]];
    for k in [1e-149, 1e149] {
        let scaled: Vec<[f64; 2]> = unit.iter().map(|p| [p[0] * k, p[1] * k]).collect();
        assert_eq!(
            delaunay_edges(&scaled).unwrap(),
            delaunay_edges(&unit).unwrap()
        );
    }
}

/// A coordinate a hair (below spade's 1.8e-43) off the box's centre was spade's
/// "TooSmall" for valid points; it rounds to the centre.
#[test]
fn delaunay_edges_take_coordinates_next_to_the_centre() {
    let p = [[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1e-50, -0.5]];
    let q = [[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, -0.5]];
    assert_eq!(delaunay_edges(&p).unwrap(), delaunay_edges(&q).unwrap());
    assert_eq!(Structure::new(&p).unwrap().edges().len(), 5);
}

#[test]
fn neighbours_of_a_point_past_the_last_are_a_typed_error() {
    let s = Structure::new(&uniform(10, 1)).unwrap();
    assert_eq!(s.neighbours(9).unwrap().len(), 8);
    assert_eq!(
        s.neighbours(10).unwrap_err(),
        BlendError::IndexOutOfRange {
            name: "point",
            index: 10,
            len: 10
        }
    );
}
