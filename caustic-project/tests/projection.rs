//! P and P⁻¹: identity on the plane, rejected photons, round trips, a scalar oracle,
//! determinism across thread counts.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use caustic_project::{
    CentralProjection, Disk, Plane, Projector, Quad, Ray, RayCast, RayHit, Reject, Sphere,
    SupportingPlane,
};
use common::*;

fn tilted_setup() -> (Vec<[f64; 3]>, Vec<[f64; 3]>, [f64; 3]) {
    let normal = unit([0.3, 0.2, 1.0]);
    let x = tilted_patch(21, 2000, [1.0, -1.0, 0.5], normal, [2.0, 1.5], 0.0);
    let o = origins_around(22, 2000, [1.5, -0.5, 6.0], 0.5);
    (x, o, normal)
}

#[test]
fn points_on_the_plane_map_to_their_plane_coordinates() {
    let (x, o, _) = tilted_setup();
    let mut pr = Projector::new();
    pr.accumulate(&x, &o).unwrap();
    let plane = pr.plane().unwrap();
    let proj = pr.project(&x).unwrap();
    assert_eq!(proj.counts.accepted, x.len());
    let scale_len = plane.eigenvalues()[0].sqrt();
    for (p, a) in x.iter().zip(&proj.points) {
        let a = a.unwrap();
        let want = plane.to_plane(*p);
        for k in 0..2 {
            assert!((a[k] - want[k]).abs() < 1e-12 * scale_len, "{a:?} {want:?}");
        }
        // and the plane point of a is x itself
        assert!(dist(plane.from_plane(a), *p) < 1e-12 * scale_len);
    }
}

/// Oracle: P by casting the ray ō → x against the supporting plane as a `Plane`.
#[test]
fn projection_matches_a_ray_plane_oracle() {
    let normal = unit([0.3, 0.2, 1.0]);
    let plane = SupportingPlane::from_frame([0.0, 0.0, 0.2], normal, [1.0, 0.0, 0.0]).unwrap();
    let mut pr = Projector::new();
    // a thick slab of photons around ō's height: some lie above ō, behind it
    let x = tilted_patch(23, 3000, [0.0, 0.0, 0.0], [0.0, 0.4, 1.0], [2.0, 2.0], 1.0);
    let o = origins_around(24, 3000, [0.2, 0.1, 0.9], 0.1);
    pr.accumulate(&x, &o).unwrap();
    let ob = pr.mean_origin().unwrap();
    let cp = CentralProjection::new(plane, ob).unwrap();
    let got = cp.project(&x).unwrap();
    assert!(
        got.counts.behind_origin > 100 && got.counts.accepted > 100,
        "{:?}",
        got.counts
    );
    let as_plane = Plane::new(plane.center(), plane.normal()).unwrap();
    for (p, a) in x.iter().zip(&got.points) {
        let d = unit(sub(*p, ob));
        match as_plane.cast(ob, d, 0.0) {
            Some(h) => {
                let want = plane.to_plane(h.point);
                let a = a.unwrap();
                assert!((a[0] - want[0]).abs() < 1e-11 && (a[1] - want[1]).abs() < 1e-11);
            }
            None => assert_eq!(*a, Err(Reject::BehindOrigin)),
        }
    }
}

#[test]
fn parallel_behind_and_at_origin_photons_are_reported() {
    let plane = SupportingPlane::from_frame([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
    let o = [0.0, 0.0, 2.0];
    let cp = CentralProjection::new(plane, o).unwrap();
    let x = [
        [1.0, 0.0, 0.0],         // fine: on the plane
        [3.0, 1.0, 2.0],         // the ray ō → x is parallel to the plane
        [0.0, 1.0, 3.0],         // above ō: the plane is behind
        [0.0, 0.0, 2.0],         // at ō
        [0.5, 0.5, 1.0],         // between ō and the plane: fine, beyond x
        [2.0, -1.0, -2.0],       // beyond the plane: fine
        [1.0, 0.0, 2.0 + 1e-14], // parallel within the tolerance
    ];
    let p = cp.project(&x).unwrap();
    assert_eq!(p.points[0], Ok([1.0, 0.0]));
    assert_eq!(p.points[1], Err(Reject::Parallel));
    assert_eq!(p.points[2], Err(Reject::BehindOrigin));
    assert_eq!(p.points[3], Err(Reject::AtOrigin));
    assert_eq!(p.points[4], Ok([1.0, 1.0]));
    assert_eq!(p.points[5], Ok([1.0, -0.5]));
    assert_eq!(p.points[6], Err(Reject::Parallel));
    assert_eq!(
        (
            p.counts.accepted,
            p.counts.parallel,
            p.counts.behind_origin,
            p.counts.at_origin
        ),
        (3, 2, 1, 1)
    );
    assert_eq!(p.counts.total(), x.len());
    assert_eq!(p.accepted().map(|(i, _)| i).collect::<Vec<_>>(), [0, 4, 5]);
    // a larger tolerance also rejects a grazing ray
    let grazing = [[100.0, 0.0, 1.0]];
    assert!(cp.project(&grazing).unwrap().points[0].is_ok());
    let strict = cp.parallel_tolerance(0.05);
    assert_eq!(
        strict.project(&grazing).unwrap().points[0],
        Err(Reject::Parallel)
    );
}

#[test]
fn missed_back_projections_are_reported() {
    let plane = SupportingPlane::from_frame([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
    let cp = CentralProjection::new(plane, [0.0, 0.0, 2.0]).unwrap();
    assert_eq!(cp.origin(), [0.0, 0.0, 2.0]);
    let disk = Disk::new([0.0; 3], [0.0, 0.0, 1.0], 1.0).unwrap();
    let a = [[0.5, 0.0], [2.0, 0.0], [0.0, -0.99], [0.8, 0.8]];
    let b = cp.back_project(&disk, &a).unwrap();
    assert!(dist(b.hits[0].unwrap().point, [0.5, 0.0, 0.0]) < 1e-15);
    assert_eq!(b.hits[1], Err(Reject::Missed));
    assert!(b.hits[2].is_ok());
    assert_eq!(b.hits[3], Err(Reject::Missed));
    assert_eq!((b.counts.accepted, b.counts.missed), (2, 2));
    assert_eq!((b.counts.rejected(), b.counts.total()), (2, 4));
    assert_eq!(b.accepted().map(|(i, _)| i).collect::<Vec<_>>(), [0, 2]);
    // t_min past the disk: everything misses
    let far = cp.t_min(10.0).back_project(&disk, &a).unwrap();
    assert_eq!(far.counts.missed, 4);
}

#[test]
fn round_trip_onto_a_plane_receiver() {
    let (x, o, normal) = tilted_setup();
    let receiver = Plane::new([1.0, -1.0, 0.5], normal).unwrap();
    let mut pr = Projector::new();
    pr.accumulate(&x, &o).unwrap();
    let a = pr.project(&x).unwrap();
    let pts: Vec<[f64; 2]> = a.accepted().map(|(_, p)| p).collect();
    let back = pr.back_project(&receiver, &pts).unwrap();
    assert_eq!(back.counts.accepted, x.len());
    for (h, p) in back.hits.iter().zip(&x) {
        assert!(dist(h.unwrap().point, *p) < 1e-12 * (1.0 + norm(*p)));
    }
}

#[test]
fn round_trip_does_not_depend_on_the_plane() {
    // Paper §4: unaltered visible photons come back whatever the supporting plane.
    let ball = Sphere::new([0.0, 0.0, 0.0], 1.0).unwrap();
    let floor = Plane::new([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]).unwrap();
    let scene: Vec<Box<dyn RayCast>> = vec![Box::new(ball), Box::new(floor)];
    let o = [0.3, 0.2, 4.0];
    let mut x = sphere_cap(31, 500, [0.0; 3], 1.0, [0.0, 0.0, 1.0], 0.9);
    // floor photons visible past the ball
    x.extend(tilted_patch(
        32,
        500,
        [3.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
        [0.5, 2.0],
        0.0,
    ));
    let visible: Vec<bool> = x
        .iter()
        .map(|p| {
            let h = scene.cast(o, unit(sub(*p, o)), 0.0).unwrap();
            dist(h.point, *p) < 1e-9
        })
        .collect();
    assert!(visible.iter().filter(|v| **v).count() > 900);
    for (normal, hint) in [
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.5, -0.3, 1.0], [0.0, 1.0, 0.0]),
    ] {
        let plane = SupportingPlane::from_frame([0.1, 0.0, 0.5], normal, hint).unwrap();
        let cp = CentralProjection::new(plane, o).unwrap();
        let a = cp.project(&x).unwrap();
        assert_eq!(a.counts.accepted, x.len());
        let pts: Vec<[f64; 2]> = a.points.iter().map(|p| p.unwrap()).collect();
        let back = cp.back_project(&scene, &pts).unwrap();
        for ((h, p), vis) in back.hits.iter().zip(&x).zip(&visible) {
            if *vis {
                assert!(dist(h.unwrap().point, *p) < 1e-9 * norm(sub(*p, o)));
            }
        }
    }
}

#[test]
fn round_trip_from_inside_a_sphere() {
    // ō inside the ball: every point of the sphere is visible.
    let ball = Sphere::new([1.0, 2.0, 3.0], 2.0).unwrap();
    let x = sphere_cap(41, 1000, [1.0, 2.0, 3.0], 2.0, [0.0, -1.0, 0.2], 1.2);
    let o = vec![[1.2, 1.9, 3.1]; x.len()];
    let mut pr = Projector::new();
    pr.accumulate(&x, &o).unwrap();
    let a = pr.project(&x).unwrap();
    assert_eq!(a.counts.accepted, x.len());
    let pts: Vec<[f64; 2]> = a.points.iter().map(|p| p.unwrap()).collect();
    let back = pr.back_project(&ball, &pts).unwrap();
    for (h, p) in back.hits.iter().zip(&x) {
        assert!(dist(h.unwrap().point, *p) < 1e-12 * 4.0);
    }
}

/// A scene that counts its casts, to check that each photon is cast exactly once.
struct Counting {
    inner: Quad,
    casts: AtomicUsize,
}

impl RayCast for Counting {
    fn cast(&self, origin: [f64; 3], direction: [f64; 3], t_min: f64) -> Option<RayHit> {
        assert!((norm(direction) - 1.0).abs() < 1e-14, "directions are unit");
        self.casts.fetch_add(1, Ordering::Relaxed);
        self.inner.cast(origin, direction, t_min)
    }
}

#[test]
fn back_projection_casts_each_photon_once() {
    let quad = Quad::new([0.0; 3], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let scene = Counting {
        inner: quad,
        casts: AtomicUsize::new(0),
    };
    let plane = SupportingPlane::from_frame([0.0; 3], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]).unwrap();
    let cp = CentralProjection::new(plane, [0.0, 0.0, 1.0]).unwrap();
    let a: Vec<[f64; 2]> = (0..5000)
        .map(|i| [(i % 100) as f64 * 0.05 - 2.5, 0.0])
        .collect();
    let b = cp.back_project(&scene, &a).unwrap();
    assert_eq!(scene.casts.load(Ordering::Relaxed), 5000);
    assert_eq!(b, cp.back_project(&quad, &a).unwrap());
    // quad half-width 2: the points with |a₀| > 2 miss
    let want_missed = a.iter().filter(|p| p[0].abs() > 2.0).count();
    assert_eq!(b.counts.missed, want_missed);
    assert_eq!(b.counts.accepted, 5000 - want_missed);
    // the points-only variant agrees
    let mut pts = Vec::new();
    let c = cp.back_project_points_into(&quad, &a, &mut pts).unwrap();
    assert_eq!(c, b.counts);
    for (p, h) in pts.iter().zip(&b.hits) {
        assert_eq!(*p, h.map(|h| h.point));
    }
}

#[test]
fn cast_many_matches_cast() {
    let ball = Sphere::new([0.0, 0.0, 0.0], 1.0).unwrap();
    let rays: Vec<Ray> = (0..3000)
        .map(|i| {
            let t = i as f64 * 0.001 - 1.5;
            Ray {
                origin: [t, 0.3 * t, 5.0],
                direction: [0.0, 0.0, -1.0],
            }
        })
        .collect();
    let mut out = vec![None; rays.len()];
    ball.cast_many(&rays, 0.0, &mut out);
    for (r, h) in rays.iter().zip(&out) {
        assert_eq!(*h, ball.cast(r.origin, r.direction, 0.0));
    }
    assert!(out.iter().any(|h| h.is_some()) && out.iter().any(|h| h.is_none()));
}

#[test]
fn into_variants_reuse_buffers_and_agree() {
    let (x, o, normal) = tilted_setup();
    let receiver = Plane::new([1.0, -1.0, 0.5], normal).unwrap();
    let mut pr = Projector::new();
    pr.accumulate(&x, &o).unwrap();
    let mut buf = vec![Err(Reject::Missed); 7];
    let counts = pr.project_into(&x, &mut buf).unwrap();
    let full = pr.project(&x).unwrap();
    assert_eq!(buf, full.points);
    assert_eq!(counts, full.counts);
    let pts: Vec<[f64; 2]> = full.accepted().map(|(_, p)| p).collect();
    let mut hits = Vec::new();
    let c = pr.back_project_into(&receiver, &pts, &mut hits).unwrap();
    assert_eq!(hits, pr.back_project(&receiver, &pts).unwrap().hits);
    assert_eq!(c.accepted, pts.len());
    // shrinking reuse
    pr.project_into(&x[..10], &mut buf).unwrap();
    assert_eq!(buf.len(), 10);
}

type PipelineOut = (
    Vec<Result<[f64; 2], Reject>>,
    Vec<Result<RayHit, Reject>>,
    SupportingPlane,
    [f64; 3],
);

fn pipeline() -> PipelineOut {
    let ball = Sphere::new([0.0, 0.0, 0.0], 1.0).unwrap();
    let floor = Plane::new([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]).unwrap();
    let scene: Vec<Box<dyn RayCast>> = vec![Box::new(ball), Box::new(floor)];
    let mut pr = Projector::new();
    for it in 0..3u64 {
        let mut x = tilted_patch(
            50 + it,
            30_000,
            [0.5, 0.0, -1.0],
            [0.0, 0.0, 1.0],
            [3.0, 3.0],
            0.0,
        );
        x.extend(sphere_cap(
            60 + it,
            10_000,
            [0.0; 3],
            1.0,
            [0.0, 0.2, 1.0],
            1.0,
        ));
        let o = origins_around(70 + it, x.len(), [0.0, 0.0, 5.0], 1.0);
        pr.accumulate(&x, &o).unwrap();
    }
    let x = tilted_patch(
        80,
        50_000,
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
        [4.0, 4.0],
        0.0,
    );
    let a = pr.project(&x).unwrap();
    let pts: Vec<[f64; 2]> = a
        .accepted()
        .map(|(_, p)| [p[0] * 1.1, p[1] - 0.2])
        .collect();
    let b = pr.back_project(&scene, &pts).unwrap();
    (
        a.points,
        b.hits,
        pr.plane().unwrap(),
        pr.mean_origin().unwrap(),
    )
}

#[test]
fn identical_results_for_any_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(pipeline)
    };
    let reference = run(1);
    for threads in [2, 3, 4] {
        let other = run(threads);
        // bit-identical: PartialEq on f64 without NaNs compares values exactly
        assert!(other == reference, "{threads} threads differ from 1");
    }
}
