//! The supporting plane: PCA recovery, cross-check with numpy, progressive averaging,
//! freezing and orientation.

mod common;

use caustic_project::{Moments, ProjectError, Projector, SupportingPlane};
use common::*;

#[test]
fn pca_recovers_a_tilted_plane_with_noise() {
    let normal = unit([0.3, -0.5, 0.8]);
    let center = [5.0, -2.0, 11.0];
    let pts = tilted_patch(1, 5000, center, normal, [4.0, 1.5], 0.01);
    let p = SupportingPlane::from_points(&pts).unwrap();
    // uniform noise on [−0.01, 0.01] has variance 0.01² / 3; the normal error is ~σ/extent/√n
    assert!(
        dot(p.normal(), normal).abs() > 1.0 - 1e-6,
        "{:?}",
        p.normal()
    );
    assert!(dist(p.center(), center) < 0.1);
    assert!(p.signed_distance(center).abs() < 1e-3);
    let ev = p.eigenvalues();
    assert!(
        (ev[2] / (0.01f64.powi(2) / 3.0) - 1.0).abs() < 0.1,
        "{ev:?}"
    );
    // the long side (half extent 4, variance 16/3) is the first axis
    assert!((ev[0] / (16.0 / 3.0) - 1.0).abs() < 0.1, "{ev:?}");
    let (e1, _, _) = frame(normal);
    assert!(dot(p.u(), e1).abs() > 0.999);
    assert_eq!(p.count(), 5000);
}

#[test]
fn exact_plane_without_noise() {
    let normal = unit([1.0, 1.0, 1.0]);
    let pts = tilted_patch(2, 50, [0.0, 0.0, 0.0], normal, [1.0, 1.0], 0.0);
    let p = SupportingPlane::from_points(&pts).unwrap();
    assert!(dot(p.normal(), normal).abs() > 1.0 - 1e-14);
    for x in &pts {
        assert!(p.signed_distance(*x).abs() < 1e-14);
    }
}

// Covariance entries above ~1e154 or below ~1e-162 used to stop the eigen-solver before its
// first rotation, so the "normal" was a coordinate axis.
#[test]
fn tilted_plane_at_extreme_scales() {
    let normal = unit([-0.5, -0.25, 1.0]);
    let unit_pts = tilted_patch(3, 300, [0.0; 3], normal, [1.0, 1.0], 0.0);
    let unit_plane = SupportingPlane::from_points(&unit_pts).unwrap();
    for k in [-340, 266, 500] {
        // 2^-340 ≈ 1e-102, 2^266 ≈ 1e80, 2^500 ≈ 3e150: exact scalings of the unit patch.
        let f = 2f64.powi(k);
        let pts: Vec<[f64; 3]> = unit_pts.iter().map(|p| p.map(|x| x * f)).collect();
        let p = SupportingPlane::from_points(&pts).unwrap();
        assert!(
            dot(p.normal(), normal).abs() > 1.0 - 1e-14,
            "2^{k}: {:?}",
            p.normal()
        );
        assert_eq!(p.normal(), unit_plane.normal(), "2^{k}");
    }
    // Coordinates near 1e-160 give subnormal covariance entries (a few digits only), yet
    // still a plane close to the right one.
    let pts: Vec<[f64; 3]> = unit_pts.iter().map(|p| p.map(|x| x * 1e-160)).collect();
    let p = SupportingPlane::from_points(&pts).unwrap();
    assert!(
        dot(p.normal(), normal).abs() > 1.0 - 1e-3,
        "{:?}",
        p.normal()
    );
}

#[test]
fn pca_matches_numpy_eigh() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/pca.json"
    ))
    .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let v3 = |v: &serde_json::Value| -> [f64; 3] {
        let a = v.as_array().unwrap();
        [0, 1, 2].map(|k| a[k].as_f64().unwrap())
    };
    let cases = json["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let pts: Vec<[f64; 3]> = case["points"].as_array().unwrap().iter().map(v3).collect();
        let m = Moments::from_points(&pts).unwrap();
        let mean = v3(&case["mean"]);
        let want_cov: Vec<[f64; 3]> = case["covariance"]
            .as_array()
            .unwrap()
            .iter()
            .map(v3)
            .collect();
        let cov = m.covariance();
        let cov_scale = want_cov
            .iter()
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        for i in 0..3 {
            assert!(
                (m.mean()[i] - mean[i]).abs() < 1e-12 * (1.0 + mean[i].abs()),
                "{name}"
            );
            for j in 0..3 {
                assert!(
                    (cov[i][j] - want_cov[i][j]).abs() < 1e-12 * cov_scale,
                    "{name}"
                );
            }
        }
        let p = SupportingPlane::from_points(&pts).unwrap();
        let ev = v3(&case["eigenvalues"]);
        for k in 0..3 {
            assert!(
                (p.eigenvalues()[k] - ev[k]).abs() < 1e-12 * ev[0],
                "{name} {k}"
            );
        }
        let vecs: Vec<[f64; 3]> = case["eigenvectors"]
            .as_array()
            .unwrap()
            .iter()
            .map(v3)
            .collect();
        assert!(dot(p.normal(), vecs[2]).abs() > 1.0 - 1e-10, "{name}");
        assert!(dot(p.u(), vecs[0]).abs() > 1.0 - 1e-10, "{name}");
    }
}

/// Photons of several iterations: each batch a different sample (and size) of one caustic.
/// (positions, origins) of one iteration.
type Batch = (Vec<[f64; 3]>, Vec<[f64; 3]>);

fn batches() -> Vec<Batch> {
    let normal = unit([0.2, 0.1, 1.0]);
    [(10, 3usize), (11, 500), (12, 9000), (13, 1), (14, 777)]
        .iter()
        .map(|&(seed, n)| {
            let x = tilted_patch(seed, n, [1.0, 2.0, 0.0], normal, [2.0, 1.0], 0.2);
            let o = origins_around(seed + 100, n, [1.5, 2.0, 6.0], 0.5);
            (x, o)
        })
        .collect()
}

#[test]
fn progressive_averaging_equals_the_pca_of_the_union() {
    let bs = batches();
    let all_x: Vec<[f64; 3]> = bs.iter().flat_map(|b| b.0.clone()).collect();
    let all_o: Vec<[f64; 3]> = bs.iter().flat_map(|b| b.1.clone()).collect();
    let reference = [1.0, 0.3, 0.0];
    let mut progressive = Projector::new().reference_axis(reference);
    for (x, o) in &bs {
        progressive.accumulate(x, o).unwrap();
    }
    let mut once = Projector::new().reference_axis(reference);
    once.accumulate(&all_x, &all_o).unwrap();
    let (p, q) = (progressive.plane().unwrap(), once.plane().unwrap());
    assert_eq!(p.count(), all_x.len() as u64);
    assert!(dist(p.center(), q.center()) < 1e-12);
    for (a, b) in [(p.u(), q.u()), (p.v(), q.v()), (p.normal(), q.normal())] {
        assert!(dist(a, b) < 1e-12, "{a:?} {b:?}");
    }
    for k in 0..3 {
        assert!((p.eigenvalues()[k] - q.eigenvalues()[k]).abs() < 1e-12 * q.eigenvalues()[0]);
    }
    // ō is the mean of every origin
    let mut mean = [0.0; 3];
    for o in &all_o {
        mean = add(mean, scale(*o, 1.0 / all_o.len() as f64));
    }
    assert!(dist(progressive.mean_origin().unwrap(), mean) < 1e-12);
    // and the one-shot PCA agrees up to the orientation rule
    let r = SupportingPlane::from_points(&all_x).unwrap();
    assert!(dist(r.center(), p.center()) < 1e-12);
    assert!(dot(r.normal(), p.normal()).abs() > 1.0 - 1e-14);
}

#[test]
fn freezing_stops_plane_updates_but_not_the_origin() {
    let bs = batches();
    let mut pr = Projector::new();
    pr.accumulate(&bs[2].0, &bs[2].1).unwrap();
    let frozen = pr.freeze().unwrap();
    assert!(pr.is_frozen() && !pr.is_origin_frozen());
    let moments = *pr.moments();
    let o1 = pr.mean_origin().unwrap();
    // very different photons: another plane entirely, far-away origins
    let other = tilted_patch(
        99,
        1000,
        [0.0, 0.0, -20.0],
        [1.0, 0.0, 0.0],
        [5.0, 5.0],
        0.0,
    );
    let far = vec![[30.0, 0.0, -20.0]; 1000];
    pr.accumulate(&other, &far).unwrap();
    assert_eq!(pr.plane().unwrap(), frozen);
    assert_eq!(*pr.moments(), moments);
    let o2 = pr.mean_origin().unwrap();
    assert!(dist(o1, o2) > 1.0, "ō keeps averaging");
    assert_eq!(pr.freeze_origin().unwrap(), o2);
    pr.accumulate(&other, &far).unwrap();
    assert_eq!(pr.mean_origin().unwrap(), o2);
    assert_eq!(pr.plane().unwrap(), frozen);
    // freezing is idempotent
    assert_eq!(pr.freeze().unwrap(), frozen);
    // an unfrozen twin does move
    let mut twin = Projector::new();
    twin.accumulate(&bs[2].0, &bs[2].1).unwrap();
    twin.accumulate(&other, &far).unwrap();
    assert!(dist(twin.plane().unwrap().center(), frozen.center()) > 1.0);
}

#[test]
fn freezing_needs_a_plane() {
    let mut pr = Projector::new();
    assert!(matches!(pr.freeze(), Err(ProjectError::NoPhotons(_))));
    assert!(matches!(
        pr.freeze_origin(),
        Err(ProjectError::NoPhotons(_))
    ));
    pr.accumulate(&[[0.0; 3], [1.0, 0.0, 0.0]], &[[0.0, 0.0, 1.0]; 2])
        .unwrap();
    assert!(matches!(
        pr.freeze(),
        Err(ProjectError::DegeneratePlane { count: 2, .. })
    ));
    assert!(!pr.is_frozen());
    // a third, non-collinear photon completes the plane
    pr.accumulate(&[[0.0, 1.0, 0.0]], &[[0.0, 0.0, 1.0]])
        .unwrap();
    let p = pr.freeze().unwrap();
    assert_eq!(p.count(), 3);
    assert!(dot(p.normal(), [0.0, 0.0, 1.0]) > 1.0 - 1e-14);
}

#[test]
fn orientation_is_stable_over_iterations() {
    // A round caustic (λ₁ ≈ λ₂): its principal axes spin from batch to batch, the frame
    // must not.
    let normal = unit([0.0, -0.3, 1.0]);
    let (e1, _, _) = frame(normal);
    let mut pr = Projector::new();
    let mut prev: Option<SupportingPlane> = None;
    let probe = [0.7, 0.4, 0.0];
    let mut prev_a: Option<[f64; 2]> = None;
    let mut first_axes: Vec<[f64; 3]> = Vec::new();
    for it in 0..40u64 {
        let x = tilted_patch(200 + it, 400, [0.0; 3], normal, [1.0, 1.0], 0.05);
        let o = origins_around(300 + it, 400, [0.2, -1.0, 5.0], 0.3);
        pr.accumulate(&x, &o).unwrap();
        let p = pr.plane().unwrap();
        let o_mean = pr.mean_origin().unwrap();
        assert!(p.signed_distance(o_mean) > 0.0, "n faces ō");
        assert!(
            dot(cross(p.u(), p.v()), p.normal()) > 1.0 - 1e-14,
            "right-handed"
        );
        // each batch's own principal axis, to show that it does spin
        let own = SupportingPlane::from_points(&x).unwrap();
        first_axes.push(own.u());
        if let Some(q) = prev {
            assert!(dot(p.normal(), q.normal()) > 0.99, "it {it}");
            assert!(dot(p.u(), q.u()) > 0.99, "it {it}");
            assert!(dot(p.v(), q.v()) > 0.99, "it {it}");
        }
        let a = pr.project(&[probe]).unwrap().points[0].unwrap();
        if let Some(b) = prev_a {
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!(d < 0.1, "the probe's 2D image jumps by {d} at it {it}");
        }
        prev = Some(p);
        prev_a = Some(a);
    }
    let spread = first_axes
        .iter()
        .map(|u| dot(*u, e1).abs())
        .fold(1.0f64, f64::min);
    assert!(
        spread < 0.9,
        "the per-batch axes should spin ({spread}) for the test to mean much"
    );
}

#[test]
fn normal_faces_the_mean_origin_on_either_side() {
    let pts = tilted_patch(5, 300, [0.0; 3], [0.0, 0.0, 1.0], [1.0, 1.0], 0.0);
    for side in [1.0, -1.0] {
        let mut pr = Projector::new();
        pr.accumulate(&pts, &vec![[0.0, 0.0, 3.0 * side]; 300])
            .unwrap();
        let p = pr.plane().unwrap();
        assert!((p.normal()[2] - side).abs() < 1e-14);
        assert!(dot(cross(p.u(), p.v()), p.normal()) > 1.0 - 1e-14);
    }
}

#[test]
fn default_orientation_ignores_point_order() {
    let mut pts = tilted_patch(6, 1000, [1.0, 1.0, 1.0], [0.4, -0.2, 1.0], [2.0, 1.0], 0.1);
    let a = SupportingPlane::from_points(&pts).unwrap();
    pts.reverse();
    let b = SupportingPlane::from_points(&pts).unwrap();
    for (x, y) in [(a.u(), b.u()), (a.v(), b.v()), (a.normal(), b.normal())] {
        assert!(dist(x, y) < 1e-12);
    }
}

#[test]
fn reference_axis_sets_u() {
    let pts = tilted_patch(7, 500, [0.0; 3], [0.0, 0.0, 1.0], [2.0, 1.0], 0.0);
    let mut pr = Projector::new().reference_axis([1.0, 1.0, 3.0]);
    pr.accumulate(&pts, &vec![[0.0, 0.0, 2.0]; 500]).unwrap();
    let p = pr.plane().unwrap();
    let h = 1.0 / 2f64.sqrt();
    assert!(dist(p.u(), [h, h, 0.0]) < 1e-12);
    assert!(dist(p.v(), [-h, h, 0.0]) < 1e-12);
}
