//! Issue 5 / DESIGN.md §5 "photon tracing, analytic scene": ≥ 2 M caustic photons traced per
//! second on this 2-core machine in the built-in `ring` scene; also the other built-in
//! scenes, one full 256×256 SPPM iteration of `ring` (camera pass, photons, splatting), and
//! the rays per second of the crate's own SAH BVH on a 100k-triangle mesh (one thread and
//! all threads). Criterion's throughput is caustic photons (or rays) per second.
//! Peer: `python3 benches/peers/sppm.py` (the ring photons traced vectorized in numpy).

use caustic_blend::{BlendEditor, BlendParams, Target};
use caustic_project::RayCast;
use caustic_sppm::{NoEdit, RenderOptions, Renderer, Scene, TriangleMesh, trace_caustics};
use caustic_target::{Canvas, Shape};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

const PHOTONS: usize = 200_000;

fn tracing(c: &mut Criterion) {
    let mut g = c.benchmark_group("sppm_trace");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    for name in ["ring", "sphere", "glass"] {
        let scene = Scene::builtin(name).unwrap();
        // throughput in caustic photons: the budget's unit
        let caustic: usize = trace_caustics(&scene, PHOTONS, 0, 0, 16)
            .groups
            .iter()
            .map(|g| g.photons.len())
            .sum();
        eprintln!("{name}: {PHOTONS} photons emitted, {caustic} caustic photons per pass");
        g.throughput(Throughput::Elements(caustic as u64));
        let mut it = 0u64;
        g.bench_function(format!("{name}_{PHOTONS}_emitted"), |b| {
            b.iter(|| {
                it += 1;
                black_box(trace_caustics(&scene, PHOTONS, 0, it % 4, 16))
            })
        });
    }
    g.finish();
}

fn iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("sppm_iteration");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    let scene = Scene::builtin("ring").unwrap();
    let opts = RenderOptions::new()
        .size(256, 256)
        .photons(PHOTONS)
        .iterations(1_000_000);
    let mut r = Renderer::new(&scene, opts).unwrap();
    // per-stage times of one iteration, printed once
    let s = r.iterate(&mut NoEdit).unwrap();
    eprintln!(
        "ring 256x256, {PHOTONS} photons: camera {:.1} ms, tracing {:.1} ms, editing {:.3} ms, splatting {:.1} ms, {} caustic photons",
        1e3 * s.seconds_camera,
        1e3 * s.seconds_tracing,
        1e3 * s.seconds_editing,
        1e3 * s.seconds_splatting,
        s.caustic_photons
    );
    g.bench_function("ring_256x256_200k_photons", |b| {
        b.iter(|| black_box(r.iterate(&mut NoEdit).unwrap()))
    });
    g.finish();
}

/// Photons emitted per blended iteration: about 100k of them are caustic photons in `ring`,
/// and in `sphere` (its two caustics together).
const BLEND_PHOTONS: [(&str, usize); 2] = [("ring", 130_000), ("sphere", 350_000)];

/// Issue 5's "one blended iteration of 100k caustic photons ≤ 150 ms end to end": one SPPM
/// iteration (camera pass, tracing, then the caustic-blend editor: project, sample the
/// target, evaluate y, refine, paths at t = 0.5, back-project; then splatting) with fresh
/// photons every time (a new iteration index, so nothing is reused from a cache). The blends
/// themselves (assignment, spline fit) are built in the first, untimed iteration. `ring` has
/// one caustic (the demo's: a heart); `sphere` two, each with its own target (a heart and a
/// star), which the editor blends side by side.
fn blended_iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("sppm_blended_iteration");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(6))
        .warm_up_time(Duration::from_secs(1));
    for (name, photons) in BLEND_PHOTONS {
        let scene = Scene::builtin(name).unwrap();
        let opts = RenderOptions::new()
            .size(320, 240)
            .photons(photons)
            .iterations(1_000_000);
        // the demo's target and parameters
        let shape = |s| Target::luma(&Canvas::new(512, 512).shape(s).unwrap());
        let targets = if name == "sphere" {
            vec![shape(Shape::Heart), shape(Shape::Star)]
        } else {
            vec![shape(Shape::Heart)]
        };
        let params = BlendParams::new()
            .beta(2e-4)
            .affine(caustic_target::Affine2::scale(0.35));
        let mut editor = BlendEditor::new(targets, params);
        let mut r = Renderer::new(&scene, opts).unwrap();
        r.begin_frame(0, 0.5).unwrap();
        r.iterate(&mut editor).unwrap();
        let s = r.iterate(&mut editor).unwrap();
        eprintln!(
            "{name} 320x240 blended at t = 0.5, {photons} photons: camera {:.1} ms, tracing {:.1} ms, \
             editing (project, blend, back-project) {:.1} ms, splatting {:.1} ms, {} caustic photons \
             in {} blended caustics",
            1e3 * s.seconds_camera,
            1e3 * s.seconds_tracing,
            1e3 * s.seconds_editing,
            1e3 * s.seconds_splatting,
            s.caustic_photons,
            editor.assignments().len()
        );
        g.throughput(Throughput::Elements(s.caustic_photons));
        g.bench_function(
            format!("{name}_320x240_{}k_photons_t0.5", photons / 1000),
            |b| b.iter(|| black_box(r.iterate(&mut editor).unwrap())),
        );
    }
    g.finish();
}

fn bvh(c: &mut Criterion) {
    let mut g = c.benchmark_group("sppm_bvh");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    // a wavy vase: 250 × 200 × 2 = 100k triangles
    let profile: Vec<[f64; 2]> = (0..=250)
        .map(|i| {
            let z = i as f64 / 250.0;
            [0.3 + 0.1 * (12.0 * z).sin() + 0.05 * (37.0 * z).cos(), z]
        })
        .collect();
    let mesh = TriangleMesh::revolve(&profile, 200).unwrap();
    eprintln!("bvh mesh: {} triangles", mesh.indices().len());
    let n = 200_000;
    let rays: Vec<([f64; 3], [f64; 3])> = (0..n)
        .map(|k| {
            let a = k as f64 * 0.754_877_666;
            let o = [2.0 * a.cos(), 2.0 * a.sin(), 0.5 + (1.3 * a).sin()];
            let t = [
                0.35 * (2.1 * a).cos(),
                0.35 * (1.7 * a).sin(),
                0.5 + 0.45 * (0.9 * a).cos(),
            ];
            let l = ((t[0] - o[0]).powi(2) + (t[1] - o[1]).powi(2) + (t[2] - o[2]).powi(2)).sqrt();
            (o, [(t[0] - o[0]) / l, (t[1] - o[1]) / l, (t[2] - o[2]) / l])
        })
        .collect();
    let hits = rays
        .iter()
        .filter(|(o, d)| mesh.cast(*o, *d, 0.0).is_some())
        .count();
    eprintln!("bvh: {hits} of {n} rays hit");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("mesh_100k_tris_1_thread", |b| {
        b.iter(|| {
            rays.iter()
                .filter(|(o, d)| mesh.cast(*o, *d, 0.0).is_some())
                .count()
        })
    });
    g.bench_function("mesh_100k_tris_all_threads", |b| {
        b.iter(|| {
            rays.par_iter()
                .with_min_len(1024)
                .filter(|(o, d)| mesh.cast(*o, *d, 0.0).is_some())
                .count()
        })
    });
    g.finish();
}

criterion_group!(benches, tracing, iteration, blended_iteration, bvh);
criterion_main!(benches);
