//! The blend pipeline: exact ends, conservation, colour, determinism across thread counts,
//! several caustics, animated targets, the baselines, and every bad input.

use caustic_blend::{
    Animator, AssignMethod, Blend, BlendError, BlendParams, Frame, KeyFrame, MultiBlend, Photons,
    RefineMethod, Splatter, SubsetOptimizer, Target, What, luminance, sources,
};
use caustic_target::{Align, Canvas, Distribution2D, LumaImage, Shape};

fn star() -> Target {
    Target::luma(&Canvas::new(64, 64).shape(Shape::Star).unwrap())
}

fn heart() -> Target {
    Target::luma(&Canvas::new(64, 64).shape(Shape::Heart).unwrap())
}

/// Every assignment method with its default refinement, and `ours` with every refinement.
fn configurations() -> Vec<BlendParams> {
    let base = BlendParams::new().subset(60).seed(3);
    let mut v: Vec<BlendParams> = AssignMethod::ALL.iter().map(|&m| base.method(m)).collect();
    v.extend(RefineMethod::ALL.iter().skip(1).map(|&r| base.refine(r)));
    v
}

fn bits(f: &Frame) -> Vec<u64> {
    let mut v: Vec<u64> = f.positions.iter().flatten().map(|x| x.to_bits()).collect();
    v.extend(f.flux.iter().map(|x| x.to_bits()));
    v.extend(f.source.iter().map(|&s| s as u64));
    if let Some(c) = &f.rgb {
        v.extend(c.iter().flatten().map(|x| x.to_bits()));
    }
    v
}

#[test]
fn t0_is_the_source_and_t1_the_target_exactly() {
    let build = sources::nephroid(600, 1);
    let photons = sources::nephroid(700, 2); // another iteration: another count
    for p in configurations() {
        let blend = Blend::new(&build, star(), p).unwrap();
        let it = blend.iteration(&photons, 5).unwrap();
        let (start, end) = (it.at(0.0).unwrap(), it.at(1.0).unwrap());
        let b = it.target_points();
        let name = format!("{} / {}", p.get_method(), p.get_refine());
        if it.is_bijective() {
            let pb = |p: &[[f64; 2]]| p.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            let fb = |p: &[f64]| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(pb(&start.positions), pb(photons.positions()), "{name}");
            assert_eq!(fb(&start.flux), fb(photons.flux()), "{name}");
            let cb = |c: &[[f64; 3]]| c.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                cb(start.rgb.as_ref().unwrap()),
                cb(photons.rgb().unwrap()),
                "{name}"
            );
            let perm = it.perm().unwrap();
            for i in 0..photons.len() {
                assert_eq!(end.positions[i], b[perm[i]], "{name}");
                assert_eq!(end.flux[i], it.target_flux()[perm[i]], "{name}");
            }
        } else {
            let plan = it.plan().unwrap();
            for (k, l) in plan.iter().enumerate() {
                assert_eq!(start.positions[k], photons.positions()[l.i], "{name}");
                assert_eq!(start.flux[k], l.from, "{name}");
                assert_eq!(end.positions[k], b[l.j], "{name}");
                assert_eq!(end.flux[k], l.to, "{name}");
            }
        }
    }
}

#[test]
fn every_frame_keeps_the_count_and_the_total_flux() {
    let photons = sources::cardioid(800, 4);
    let total = photons.total_flux();
    for p in configurations() {
        let blend = Blend::new(&photons, heart(), p).unwrap();
        let it = blend.iteration(&photons, 0).unwrap();
        let tf: f64 = it.target_flux().iter().sum();
        assert!((tf - total).abs() < 1e-12, "target flux {tf}");
        for t in [0.0, 0.13, 0.5, 0.77, 1.0] {
            let f = it.at(t).unwrap();
            let name = format!("{} / {} at t = {t}", p.get_method(), p.get_refine());
            if it.is_bijective() {
                assert_eq!(f.len(), photons.len(), "{name}");
                assert!(f.bijective && f.source.iter().enumerate().all(|(k, &s)| k == s));
            } else {
                assert_eq!(f.len(), it.plan().unwrap().len(), "{name}");
                assert!(f.len() >= photons.len().min(it.target_points().len()));
            }
            assert!(
                (f.total_flux() - total).abs() < 1e-12 * total,
                "{name}: {}",
                f.total_flux()
            );
            // total luminance of the colours is the total flux too
            let lum: f64 = f.rgb.as_ref().unwrap().iter().map(|&c| luminance(c)).sum();
            assert!((lum - total).abs() < 1e-12 * total, "{name}: {lum}");
        }
    }
}

#[test]
fn plans_conserve_each_photons_flux_at_t0_and_each_samples_at_t1() {
    let photons = sources::c_caustic(500, 9);
    for p in [
        BlendParams::new().method(AssignMethod::Emd),
        BlendParams::new().method(AssignMethod::Sinkhorn),
        BlendParams::new()
            .subset(50)
            .refine(RefineMethod::Bidirectional),
    ] {
        let blend = Blend::new(&photons, star(), p).unwrap();
        let it = blend.iteration(&photons, 1).unwrap();
        let plan = it.plan().unwrap();
        let (mut out, mut inn) = (
            vec![0.0; photons.len()],
            vec![0.0; it.target_points().len()],
        );
        for l in plan {
            out[l.i] += l.from;
            inn[l.j] += l.to;
        }
        for (i, (&o, &f)) in out.iter().zip(photons.flux()).enumerate() {
            assert!(
                (o - f).abs() < 1e-15 + 1e-12 * f,
                "{}: photon {i}",
                p.get_method()
            );
        }
        for (j, (&o, &f)) in inn.iter().zip(it.target_flux()).enumerate() {
            assert!(
                (o - f).abs() < 1e-15 + 1e-12 * f,
                "{}: sample {j}",
                p.get_method()
            );
        }
        assert!(plan.windows(2).all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j)));
    }
    // the photons' fluxes differ, so the exact plan splits some photons
    let emd = Blend::new(
        &photons,
        star(),
        BlendParams::new().method(AssignMethod::Emd),
    )
    .unwrap();
    let plan_len = emd.iteration(&photons, 1).unwrap().plan().unwrap().len();
    assert!(plan_len > photons.len(), "{plan_len}");
    let sk = Blend::new(
        &photons,
        star(),
        BlendParams::new().method(AssignMethod::Sinkhorn),
    )
    .unwrap();
    let sk_len = sk.iteration(&photons, 1).unwrap().plan().unwrap().len();
    assert!(
        sk_len > 2 * plan_len,
        "entropic plans spread: {sk_len} vs {plan_len}"
    );
}

#[test]
fn equal_fluxes_make_emd_a_permutation_equal_to_lap() {
    let photons = Photons::new(sources::nephroid(300, 5).positions().to_vec());
    let base = BlendParams::new().seed(1);
    let emd = Blend::new(&photons, star(), base.method(AssignMethod::Emd)).unwrap();
    let lap = Blend::new(&photons, star(), base.method(AssignMethod::Lap)).unwrap();
    let (ie, il) = (
        emd.iteration(&photons, 0).unwrap(),
        lap.iteration(&photons, 0).unwrap(),
    );
    let plan = ie.plan().unwrap();
    assert_eq!(plan.len(), photons.len());
    let cost = |pairs: &mut dyn Iterator<Item = (usize, usize)>| -> f64 {
        pairs
            .map(|(i, j)| {
                let (a, b) = (photons.positions()[i], ie.target_points()[j]);
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .sum()
    };
    let ce = cost(&mut plan.iter().map(|l| (l.i, l.j)));
    let cl = cost(&mut il.perm().unwrap().iter().copied().enumerate());
    assert_eq!(
        ie.target_points(),
        il.target_points(),
        "same samples for every method"
    );
    assert!((ce - cl).abs() < 1e-9 * cl, "both optimal: {ce} vs {cl}");
}

#[test]
fn colour_is_kept_and_luminance_blends() {
    let photons = sources::nephroid(400, 6);
    let blend = Blend::new(&photons, heart(), BlendParams::new().subset(40)).unwrap();
    let it = blend.iteration(&photons, 0).unwrap();
    let rgb = photons.rgb().unwrap();
    for t in [0.25, 0.6, 1.0] {
        let f = it.at(t).unwrap();
        let perm = it.perm().unwrap();
        for i in 0..photons.len() {
            let c = f.rgb.as_ref().unwrap()[i];
            let want = (1.0 - t) * photons.flux()[i] + t * it.target_flux()[perm[i]];
            assert!((luminance(c) - want).abs() < 1e-15 + 1e-12 * want);
            // chromaticity: channel ratios of the source photon
            let k = c[0] / rgb[i][0];
            assert!((c[1] - k * rgb[i][1]).abs() < 1e-12 * c[1].max(1e-300));
            assert!((c[2] - k * rgb[i][2]).abs() < 1e-12 * c[2].max(1e-300));
        }
    }
}

#[test]
fn same_seed_same_bytes_on_any_number_of_threads() {
    let photons = sources::s_caustic(3000, 8);
    let cases = [
        BlendParams::new().seed(11),
        BlendParams::new().seed(11).refine(RefineMethod::Random),
        BlendParams::new()
            .seed(11)
            .method(AssignMethod::Emd)
            .baseline_chunk(1000),
    ];
    for p in cases {
        let run = || {
            let blend = Blend::new(&photons, star(), p).unwrap();
            let it = blend.iteration(&photons, 2).unwrap();
            let mut v = bits(&it.at(0.45).unwrap());
            v.extend(bits(&it.at(1.0).unwrap()));
            v
        };
        let reference = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(run);
        for threads in [2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            assert!(
                pool.install(run) == reference,
                "{} threads, {}",
                threads,
                p.get_method()
            );
        }
        // another seed gives another blend
        let other = Blend::new(&photons, star(), p.seed(12)).unwrap();
        let it = other.iteration(&photons, 2).unwrap();
        let mut v = bits(&it.at(0.45).unwrap());
        v.extend(bits(&it.at(1.0).unwrap()));
        assert_ne!(v, reference);
    }
}

#[test]
fn iterations_draw_fresh_samples_and_the_same_index_repeats() {
    let photons = sources::nephroid(500, 1);
    let blend = Blend::new(&photons, star(), BlendParams::new().subset(40)).unwrap();
    let a = blend.iteration(&photons, 0).unwrap();
    let b = blend.iteration(&photons, 1).unwrap();
    let a2 = blend.iteration(&photons, 0).unwrap();
    assert_ne!(a.target_points(), b.target_points());
    assert_eq!(a.target_points(), a2.target_points());
    // the spline is fitted once: the middle points do not depend on the iteration
    assert_eq!(a.mid_points(), b.mid_points());
}

#[test]
fn the_alignment_matches_caustic_target_align() {
    let photons = sources::cardioid(500, 3);
    let target: Vec<[f64; 2]> = (0..400)
        .map(|k| {
            let a = k as f64 * 0.7;
            [10.0 + 3.0 * a.cos() * (k as f64 / 400.0), -4.0 + a.sin()]
        })
        .collect();
    let p = BlendParams::new().subset(40).angle(0.3);
    let blend = Blend::new(&photons, Target::points(target.clone()).unwrap(), p).unwrap();
    let al = Align::new()
        .angle(0.3)
        .align(photons.positions(), &target)
        .unwrap();
    let (n, mine) = (al.source_transform, blend.normalization());
    let (tt, mt) = (al.target_transform, blend.target_to_source().then(&mine));
    for (x, y) in [(n, mine), (tt, mt)] {
        for r in 0..2 {
            assert!((x.translation[r] - y.translation[r]).abs() < 1e-12);
            for c in 0..2 {
                assert!((x.matrix[r][c] - y.matrix[r][c]).abs() < 1e-12);
            }
        }
    }
    // source and aligned target support lie in [−1, 1]²
    let it = blend.iteration(&photons, 0).unwrap();
    for q in photons.positions().iter().chain(it.target_points()) {
        let u = mine.apply(*q);
        assert!(u[0].abs() <= 1.0 + 1e-12 && u[1].abs() <= 1.0 + 1e-12);
    }
    // an image's mean and σ are the exact moments: the aligned samples' mean is near the source's
    let blend = Blend::new(&photons, heart(), BlendParams::new().subset(40)).unwrap();
    let it = blend.iteration(&sources::cardioid(20_000, 4), 0).unwrap();
    let mean = |p: &[[f64; 2]]| {
        let s = p.iter().fold([0.0, 0.0], |a, q| [a[0] + q[0], a[1] + q[1]]);
        [s[0] / p.len() as f64, s[1] / p.len() as f64]
    };
    let (ms, mt) = (mean(photons.positions()), mean(it.target_points()));
    assert!(
        (ms[0] - mt[0]).hypot(ms[1] - mt[1]) < 0.02,
        "{ms:?} vs {mt:?}"
    );
}

#[test]
fn several_caustics_go_to_their_own_targets() {
    // two caustics side by side, swapped targets: a star for the left, a heart for the right
    let left = sources::nephroid(1500, 1);
    let right = sources::cardioid(1000, 2);
    let mut pos: Vec<[f64; 2]> = left
        .positions()
        .iter()
        .map(|p| [p[0] - 3.0, p[1]])
        .collect();
    pos.extend(right.positions().iter().map(|p| [p[0] + 3.0, p[1] + 0.5]));
    let mut rgb: Vec<[f64; 3]> = left.rgb().unwrap().to_vec();
    rgb.extend_from_slice(right.rgb().unwrap());
    let ids: Vec<u32> = (0..pos.len())
        .map(|k| if k < 1500 { 7 } else { 2 })
        .collect();
    let photons = Photons::with_rgb(pos, rgb)
        .unwrap()
        .ids(ids.clone())
        .unwrap();
    let multi = MultiBlend::new(
        &photons,
        vec![(7, star()), (2, heart())],
        BlendParams::new().subset(80),
    )
    .unwrap();
    let it = multi.iteration(&photons, 0).unwrap();
    for t in [0.5, 1.0] {
        let f = it.at(t).unwrap();
        assert!(f.bijective);
        assert_eq!(f.len(), photons.len());
        for (k, p) in f.positions.iter().enumerate() {
            if ids[k] == 7 {
                assert!(p[0] < -1.0, "left photon {k} at {p:?}");
            } else {
                assert!(p[0] > 1.0, "right photon {k} at {p:?}");
            }
        }
        assert!((f.total_flux() - photons.total_flux()).abs() < 1e-12);
    }
    // at t = 1 each caustic is its own target's samples
    let end = it.at(1.0).unwrap();
    for (id, idx, part) in it.parts() {
        let b = part.target_points();
        let perm = part.perm().unwrap();
        for (local, &k) in idx.iter().enumerate() {
            assert_eq!(end.positions[k], b[perm[local]], "id {id}");
        }
    }
    let metrics = it.metrics(0.5).unwrap();
    assert_eq!(metrics.len(), 2);
    // the caustics are computed side by side: the same bytes on one thread
    let alone = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| bits(&multi.iteration(&photons, 0).unwrap().at(0.5).unwrap()));
    assert!(alone == bits(&it.at(0.5).unwrap()));
    // photons of an id without a target pass through unchanged
    let mut pos = photons.positions().to_vec();
    pos.push([0.0, 9.0]);
    let mut ids2 = ids.clone();
    ids2.push(99);
    let p2 = Photons::new(pos).ids(ids2).unwrap();
    let f = multi.iteration(&p2, 0).unwrap().at(0.6).unwrap();
    assert_eq!(f.positions[p2.len() - 1], [0.0, 9.0]);
    assert_eq!(
        multi.iteration(&p2, 0).unwrap().passthrough(),
        &[p2.len() - 1]
    );
}

fn blob(width: usize, height: usize, cx: f64, cy: f64) -> LumaImage {
    LumaImage::from_fn(width, height, |x, y| {
        let (dx, dy) = (x as f64 - cx, y as f64 - cy);
        let r2 = dx * dx / 120.0 + dy * dy / 40.0;
        if r2 < 1.0 {
            1.0 + (x as i64 - cx as i64).rem_euclid(3) as f64
        } else {
            0.0
        }
    })
    .unwrap()
}

#[test]
fn animated_targets_sample_coherently_and_refit_on_request() {
    let photons = sources::nephroid(1000, 1);
    let frames = vec![
        Distribution2D::new(&blob(64, 64, 30.0, 30.0)),
        Distribution2D::new(&blob(64, 64, 35.0, 30.0)),
    ];
    let p = BlendParams::new().subset(60).smoothing(0.0);
    let mut blend = Blend::new(&photons, Target::animated(frames).unwrap(), p).unwrap();
    let k0 = blend.iteration_key(&photons, 3, 0).unwrap();
    let k1 = blend.iteration_key(&photons, 3, 1).unwrap();
    // the same ξ through a key frame moved by 5 pixels: every sample moves by the same vector
    let shift = [
        k1.target_points()[0][0] - k0.target_points()[0][0],
        k1.target_points()[0][1] - k0.target_points()[0][1],
    ];
    assert!(shift[0].abs() > 1e-3);
    for (a, b) in k0.target_points().iter().zip(k1.target_points()) {
        assert!((b[0] - a[0] - shift[0]).abs() < 1e-9 && (b[1] - a[1] - shift[1]).abs() < 1e-9);
    }
    // y stays fitted to key frame 0 until asked
    assert_eq!(k0.mid_points(), k1.mid_points());
    assert_eq!(blend.fitted_key_frame(), 0);
    let before = blend.spline_at([0.1, 0.2]).unwrap().unwrap();
    blend.refit(1).unwrap();
    assert_eq!(blend.fitted_key_frame(), 1);
    let after = blend.spline_at([0.1, 0.2]).unwrap().unwrap();
    // same σ̄, B̄ translated: the spline is translated (its quadratic part reproduces it)
    assert!(
        (after[0] - before[0] - shift[0]).abs() < 1e-9,
        "{before:?} {after:?} {shift:?}"
    );
    assert!((after[1] - before[1] - shift[1]).abs() < 1e-9);
    // the interpolating spline meets the key frame's B̄ at Ā
    let (a, b) = blend.subset_pairs().unwrap();
    for (x, y) in a.iter().zip(&b) {
        let v = blend.spline_at(*x).unwrap().unwrap();
        assert!((v[0] - y[0]).abs() < 1e-9 && (v[1] - y[1]).abs() < 1e-9);
    }
    blend.reassign(1).unwrap();
    assert!(blend.info().assign.is_some());
    assert!(matches!(
        blend.refit(2),
        Err(BlendError::KeyFrame { index: 2, count: 2 })
    ));
    assert!(matches!(
        blend.iteration_key(&photons, 0, 5),
        Err(BlendError::KeyFrame { index: 5, .. })
    ));
}

#[test]
fn point_key_frames_keep_their_correspondence() {
    let photons = sources::cardioid(600, 2);
    let base: Vec<[f64; 2]> = sources::c_caustic(300, 1).positions().to_vec();
    let moved: Vec<[f64; 2]> = base.iter().map(|p| [p[0] * 1.1, p[1] + 0.2]).collect();
    let t = Target::animated_points(vec![base.clone(), moved.clone()]).unwrap();
    let blend = Blend::new(&photons, t, BlendParams::new().subset(50)).unwrap();
    let (a, b) = (
        blend.iteration_key(&photons, 4, 0).unwrap(),
        blend.iteration_key(&photons, 4, 1).unwrap(),
    );
    // the same indices are drawn for both key frames
    let map = blend.target_to_source();
    let inv = map.inverse().unwrap();
    for (p, q) in a.target_points().iter().zip(b.target_points()) {
        let (u, v) = (inv.apply(*p), inv.apply(*q));
        assert!((v[0] - 1.1 * u[0]).abs() < 1e-9 && (v[1] - u[1] - 0.2).abs() < 1e-9);
    }
    // m > |B|: every point at least ⌊m/|B|⌋ times
    let it = blend.iteration(&photons, 0).unwrap();
    assert_eq!(it.target_points().len(), 600);
}

#[test]
fn weighted_point_targets_set_the_sample_flux() {
    let photons = sources::nephroid(200, 1);
    let pts: Vec<[f64; 2]> = (0..200)
        .map(|k| [(k % 20) as f64, (k / 20) as f64])
        .collect();
    let w: Vec<f64> = (0..200).map(|k| if k < 100 { 3.0 } else { 1.0 }).collect();
    let blend = Blend::new(
        &photons,
        Target::weighted_points(pts.clone(), w).unwrap(),
        BlendParams::new().subset(40),
    )
    .unwrap();
    let it = blend.iteration(&photons, 0).unwrap();
    let inv = blend.target_to_source().inverse().unwrap();
    let total = photons.total_flux();
    for (p, f) in it.target_points().iter().zip(it.target_flux()) {
        let u = inv.apply(*p);
        let heavy = u[1] < 4.5;
        let want = if heavy { 3.0 } else { 1.0 } * total / 400.0;
        assert!((f - want).abs() < 1e-12, "{u:?}: {f} vs {want}");
    }
}

#[test]
fn baselines_chunk_large_sets_into_valid_maps() {
    let photons = sources::s_caustic(1050, 3);
    let lap = BlendParams::new()
        .method(AssignMethod::Lap)
        .baseline_chunk(200);
    let it = Blend::new(&photons, star(), lap)
        .unwrap()
        .iteration(&photons, 0)
        .unwrap();
    let mut seen = it.perm().unwrap().to_vec();
    seen.sort_unstable();
    assert_eq!(seen, (0..1050).collect::<Vec<_>>());
    let emd = BlendParams::new()
        .method(AssignMethod::Emd)
        .baseline_chunk(300);
    let it = Blend::new(&photons, star(), emd)
        .unwrap()
        .iteration(&photons, 0)
        .unwrap();
    let f = it.at(0.5).unwrap();
    assert!((f.total_flux() - photons.total_flux()).abs() < 1e-12);
}

#[test]
fn frames_have_rows_and_per_photon_positions() {
    let photons = sources::c_caustic(300, 2);
    let blend = Blend::new(
        &photons,
        star(),
        BlendParams::new().method(AssignMethod::Sinkhorn),
    )
    .unwrap();
    let it = blend.iteration(&photons, 0).unwrap();
    let f = it.at(0.0).unwrap();
    let rows = f.rows().unwrap();
    assert_eq!(rows.len(), f.len());
    assert_eq!(
        rows[0],
        [
            f.positions[0][0],
            f.positions[0][1],
            f.flux[0],
            f.source[0] as f64
        ]
    );
    // at t = 0 every particle of a photon sits on it, so the barycenters are the photons
    let per = f.per_photon(photons.len()).unwrap();
    for (p, q) in per.iter().zip(photons.positions()) {
        assert!((p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12);
    }
    let m = it.metrics(&f).unwrap();
    assert!(m.knn_preservation > 0.999 && m.tearing == 0.0 && m.mean_path_length == 0.0);
}

#[test]
fn the_subset_optimizer_is_greedy_or_the_papers_alg1() {
    // n = 100 ≤ 128, where Alg. 1 is one of Greedy's starts: ours is never above it
    let photons = sources::cardioid(3000, 5);
    let energy_of = |o: SubsetOptimizer| {
        let p = BlendParams::new().subset(100).optimizer(o);
        assert_eq!(p.get_optimizer(), o);
        let blend = Blend::new(&photons, heart(), p).unwrap();
        let info = blend.info().assign.clone().unwrap();
        assert_eq!(info.method, o.name());
        // either way the ends are exact
        let it = blend.iteration(&photons, 0).unwrap();
        assert_eq!(it.at(0.0).unwrap().positions, photons.positions());
        let end = it.at(1.0).unwrap();
        let (b, perm) = (it.target_points(), it.perm().unwrap());
        assert!((0..photons.len()).all(|i| end.positions[i] == b[perm[i]]));
        info.energy
    };
    let (ours, alg1) = (
        energy_of(SubsetOptimizer::Greedy),
        energy_of(SubsetOptimizer::PaperGreedy),
    );
    assert!(ours <= alg1, "{ours} > {alg1}");
    assert_eq!(BlendParams::new().get_optimizer(), SubsetOptimizer::Greedy);
}

#[test]
fn stratified_samples_are_an_option() {
    let photons = sources::nephroid(400, 1);
    let p = BlendParams::new().subset(40).stratified(true);
    let a = Blend::new(&photons, star(), p)
        .unwrap()
        .iteration(&photons, 0)
        .unwrap();
    let b = Blend::new(&photons, star(), p.stratified(false))
        .unwrap()
        .iteration(&photons, 0)
        .unwrap();
    assert_ne!(a.target_points(), b.target_points());
}

#[test]
fn set_w_changes_the_paths_only() {
    let photons = sources::nephroid(300, 1);
    let blend = Blend::new(&photons, star(), BlendParams::new().subset(40)).unwrap();
    let mut it = blend.iteration(&photons, 0).unwrap();
    let half = it.at(0.5).unwrap();
    it.set_w(0.0).unwrap();
    let lin = it.at(0.5).unwrap();
    assert_ne!(half.positions, lin.positions);
    assert_eq!(half.flux, lin.flux);
    let (a, b, perm) = (photons.positions(), it.target_points(), it.perm().unwrap());
    for i in 0..a.len() {
        assert_eq!(
            lin.positions[i],
            caustic_blend::linear(a[i], b[perm[i]], 0.5)
        );
    }
    assert!(matches!(
        it.set_w(1.5),
        Err(BlendError::BadParameter { name: "w", .. })
    ));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let ok = sources::nephroid(200, 1);
    let p = BlendParams::new().subset(30);
    let build = |ph: &Photons, t: Target, p: BlendParams| Blend::new(ph, t, p).err().unwrap();

    assert!(matches!(
        build(&Photons::new(vec![]), star(), p),
        BlendError::Empty(What::Source)
    ));
    let mut pos = ok.positions().to_vec();
    pos[7] = [f64::INFINITY, 0.0];
    assert!(matches!(
        build(&Photons::new(pos), star(), p),
        BlendError::NonFinite {
            what: What::Source,
            index: 7,
            ..
        }
    ));
    assert!(matches!(
        Photons::with_flux(vec![[0.0, 0.0]; 3], vec![1.0, -2.0, 1.0]),
        Err(BlendError::BadFlux { index: 1, .. })
    ));
    assert!(matches!(
        Photons::with_flux(vec![[0.0, 0.0]; 3], vec![1.0]),
        Err(BlendError::LengthMismatch { .. })
    ));
    assert!(matches!(
        Photons::with_rgb(vec![[0.0, 0.0]; 2], vec![[0.0; 3], [0.1, f64::NAN, 0.0]]),
        Err(BlendError::BadFlux {
            index: 1,
            name: "colour",
            ..
        })
    ));
    assert!(matches!(
        Photons::new(vec![[0.0, 0.0]; 2]).ids(vec![1]),
        Err(BlendError::LengthMismatch { name: "ids", .. })
    ));
    let dark = Photons::with_flux(ok.positions().to_vec(), vec![0.0; 200]).unwrap();
    assert!(matches!(
        build(&dark, star(), p),
        BlendError::ZeroFlux { .. }
    ));

    for (bad, name) in [
        (p.beta(1.5), "beta"),
        (p.beta(f64::NAN), "beta"),
        (p.w(-0.1), "w"),
        (p.subset(5), "subset"),
        (p.subset(caustic_assign::MAX_DENSE_POINTS + 1), "subset"),
        (p.angle(f64::NAN), "angle"),
        (p.baseline_chunk(0), "baseline_chunk"),
        (p.sinkhorn_reg(0.0), "sinkhorn_reg"),
        (p.plan_prune(1.0), "plan_prune"),
        (p.smoothing(-1.0), "smoothing"),
    ] {
        assert!(
            matches!(build(&ok, star(), bad), BlendError::BadParameter { name: n, .. } if n == name),
            "{name}"
        );
    }
    let singular = caustic_target::Affine2::new([[1.0, 2.0], [2.0, 4.0]], [0.0, 0.0]);
    assert!(matches!(
        build(&ok, star(), p.affine(singular)),
        BlendError::Target(_)
    ));

    // too few distinct positions for the subset spline
    let five = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.5, 0.3]];
    let few = Photons::new((0..100).map(|k| five[k % 5]).collect());
    assert!(matches!(
        build(&few, star(), p),
        BlendError::TooFewDistinct {
            distinct: 5,
            needed: 6
        }
    ));
    // subset centers on one line: the error says the source is collinear
    let line = Photons::new((0..100).map(|k| [k as f64, 2.0 * k as f64]).collect());
    assert!(matches!(
        build(&line, star(), p),
        BlendError::DegenerateSource {
            shape: "all lie on one line"
        }
    ));

    // targets
    assert!(matches!(
        Target::points(vec![]),
        Err(BlendError::Empty(What::Target))
    ));
    assert!(matches!(
        Target::points(vec![[0.0, f64::NAN]]),
        Err(BlendError::NonFinite { .. })
    ));
    assert!(matches!(
        Target::animated(vec![]),
        Err(BlendError::BadTarget(_))
    ));
    let (d1, d2) = (
        Distribution2D::new(&blob(64, 64, 30.0, 30.0)),
        Distribution2D::new(&blob(32, 64, 16.0, 30.0)),
    );
    assert!(matches!(
        Target::animated(vec![d1.clone(), d2]),
        Err(BlendError::BadTarget(_))
    ));
    assert!(matches!(
        Target::key_frames_of(vec![
            KeyFrame::Image(d1),
            KeyFrame::Points {
                points: vec![[0.0; 2]],
                weights: None
            }
        ]),
        Err(BlendError::BadTarget(_))
    ));
    assert!(matches!(
        Target::animated_points(vec![vec![[0.0; 2]; 3], vec![[0.0; 2]; 4]]),
        Err(BlendError::BadTarget(_))
    ));
    assert!(matches!(
        Target::weighted_points(vec![[0.0; 2]; 3], vec![1.0; 2]),
        Err(BlendError::LengthMismatch { .. })
    ));
    assert!(matches!(
        Target::weighted_points(vec![[0.0; 2]; 3], vec![0.0; 3]),
        Err(BlendError::ZeroFlux { .. })
    ));
    let same = Target::points(vec![[1.0, 1.0]; 50]).unwrap();
    assert!(matches!(
        build(&ok, same, p),
        BlendError::Coincident {
            what: What::Target,
            ..
        }
    ));
    assert!(
        LumaImage::new(4, 4, vec![0.0; 16]).is_err(),
        "an all-black target never gets here"
    );

    // iterations and frames
    let blend = Blend::new(&ok, star(), p).unwrap();
    assert!(matches!(
        blend.iteration(&Photons::new(vec![]), 0),
        Err(BlendError::Empty(What::Photons))
    ));
    let it = blend.iteration(&ok, 0).unwrap();
    for t in [-0.1, 1.0001, f64::NAN] {
        assert!(matches!(it.at(t), Err(BlendError::BadTime(_))));
        assert!(matches!(
            it.mean_path_length(t),
            Err(BlendError::BadTime(_))
        ));
    }

    // names
    assert!(matches!(
        "hungarian".parse::<AssignMethod>(),
        Err(BlendError::UnknownMethod { .. })
    ));
    assert!(matches!(
        "nearest".parse::<RefineMethod>(),
        Err(BlendError::UnknownMethod { .. })
    ));
    assert_eq!(" LAP ".parse::<AssignMethod>().unwrap(), AssignMethod::Lap);
    assert_eq!(
        "greedy".parse::<AssignMethod>().unwrap(),
        AssignMethod::Ours
    );
    for m in RefineMethod::ALL {
        assert_eq!(m.name().parse::<RefineMethod>().unwrap(), m);
    }
    for o in SubsetOptimizer::ALL {
        assert_eq!(o.name().parse::<SubsetOptimizer>().unwrap(), o);
    }
    assert!(matches!(
        "faq".parse::<SubsetOptimizer>(),
        Err(BlendError::UnknownMethod { .. })
    ));

    // several caustics
    assert!(matches!(
        MultiBlend::new(&ok, vec![(0, star())], p),
        Err(BlendError::MissingIds(What::Source))
    ));
    let with_ids = ok.clone().ids(vec![1; 200]).unwrap();
    assert!(matches!(
        MultiBlend::new(&with_ids, vec![(1, star()), (1, heart())], p),
        Err(BlendError::DuplicateId(1))
    ));
    assert!(matches!(
        MultiBlend::new(&with_ids, vec![(4, star())], p),
        Err(BlendError::UnknownId(4))
    ));
    let multi = MultiBlend::new(&with_ids, vec![(1, star())], p).unwrap();
    assert!(matches!(
        multi.iteration(&ok, 0),
        Err(BlendError::MissingIds(What::Photons))
    ));
}

#[test]
fn scene_blends_project_blend_and_back_project() {
    use caustic_blend::{Move, SceneBlend};
    use caustic_project::Sphere;
    // photons on the cap of a unit sphere facing ō = (0, 0, 3), as caustic-project's example
    let mut pos: Vec<[f64; 3]> = (0..1500)
        .map(|i| {
            let (th, ph) = (0.6 * (i as f64 / 1500.0).sqrt(), i as f64 * 2.39996);
            [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]
        })
        .collect();
    let origins = vec![[0.0, 0.0, 3.0]; pos.len()];
    let rgb = vec![[1e-3, 5e-4, 2e-4]; pos.len()];
    let ball = Sphere::new([0.0, 0.0, 0.0], 1.0).unwrap();
    let sb = SceneBlend::new(&pos, &origins, &rgb, star(), BlendParams::new().subset(60)).unwrap();
    // one photon above ō has no image under P: it is reported and kept
    pos.push([0.0, 0.5, 4.0]);
    let mut rgb2 = rgb.clone();
    rgb2.push([0.5, 0.5, 0.5]);
    let it = sb.iteration(&pos, &rgb2, 0).unwrap();
    assert_eq!(it.rejected().len(), 1);
    assert_eq!(it.rejected()[0].0, 1500);
    let start = it.at(&ball, 0.0).unwrap();
    assert!(start.moves.iter().all(|m| *m == Move::Keep));
    let end = it.at(&ball, 1.0).unwrap();
    assert_eq!(end.source.len(), 1501);
    assert_eq!(*end.moves.last().unwrap(), Move::Keep);
    assert_eq!(*end.rgb.last().unwrap(), [0.5, 0.5, 0.5]);
    // blended photons land on the sphere, and P of the landing point is their 2D target;
    // the aligned star's tips reach past the sphere's silhouette seen from ō: those miss
    let b = it.iteration().target_points();
    let perm = it.iteration().perm().unwrap();
    let missed = end.moves.iter().filter(|m| **m == Move::Missed).count();
    assert_eq!(missed, end.missed);
    assert!(missed > 0 && missed < 300, "{missed}");
    for (k, m) in end.moves.iter().take(1500).enumerate() {
        let Move::To(hit) = m else {
            continue;
        };
        let r = hit.point.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((r - 1.0).abs() < 1e-9);
        let back = sb.projector().project(&[hit.point]).unwrap().points[0].unwrap();
        let want = b[perm[end.source[k]]];
        assert!((back[0] - want[0]).abs() < 1e-9 && (back[1] - want[1]).abs() < 1e-9);
    }
    let total: f64 = end.rgb.iter().take(1500).map(|&c| luminance(c)).sum();
    let src: f64 = rgb.iter().map(|&c| luminance(c)).sum();
    assert!((total - src).abs() < 1e-12 * src);
}

#[test]
fn blends_can_be_shared_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Blend>();
    send_sync::<caustic_blend::Iteration>();
    send_sync::<MultiBlend>();
    send_sync::<caustic_blend::SceneBlend>();
    send_sync::<BlendError>();
}

mod invariants {
    use super::*;
    use proptest::prelude::*;

    fn cloud() -> impl Strategy<Value = Vec<[f64; 2]>> {
        prop::collection::vec(prop::array::uniform2(-5.0f64..5.0), 20..80)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        #[test]
        fn any_blend_keeps_ends_count_and_flux(
            src in cloud(),
            dst in cloud(),
            flux in prop::collection::vec(0.01f64..10.0, 80),
            t in 0.0f64..=1.0,
            w in 0.0f64..=1.0,
            method in 0usize..4,
            seed in 0u64..1000,
        ) {
            let m = src.len();
            let photons = Photons::with_flux(src.clone(), flux[..m].to_vec()).unwrap();
            let p = BlendParams::new()
                .subset(12)
                .w(w)
                .seed(seed)
                .method(AssignMethod::ALL[method]);
            let blend = match Blend::new(&photons, Target::points(dst).unwrap(), p) {
                Ok(b) => b,
                // random clouds can put 12 subset centers on a conic: a typed error, not a panic
                Err(BlendError::Spline(_)) => return Ok(()),
                Err(e) => panic!("{e}"),
            };
            let it = blend.iteration(&photons, seed).unwrap();
            let f = it.at(t).unwrap();
            let total = photons.total_flux();
            prop_assert!((f.total_flux() - total).abs() <= 1e-12 * total);
            if it.is_bijective() {
                prop_assert_eq!(f.len(), m);
                let mut seen = it.perm().unwrap().to_vec();
                seen.sort_unstable();
                prop_assert_eq!(seen, (0..m).collect::<Vec<_>>());
            }
            let start = it.at(0.0).unwrap().per_photon(m).unwrap();
            if it.is_bijective() {
                prop_assert_eq!(&start, &src);
            } else {
                // plan particles sit on their photon; the flux-weighted mean rounds
                for (p, q) in start.iter().zip(&src) {
                    prop_assert!((p[0] - q[0]).abs() <= 1e-14 * (1.0 + q[0].abs()));
                    prop_assert!((p[1] - q[1]).abs() <= 1e-14 * (1.0 + q[1].abs()));
                }
            }
            prop_assert!(f.positions.iter().all(|p| p[0].is_finite() && p[1].is_finite()));
        }
    }
}

/// A photon of zero flux is valid input, but a transport plan gives it no mass: it still
/// gets a particle (at itself at t = 0, massless on its nearest sample at t = 1), so frames
/// have one barycenter per photon and the metrics and the animator work, as with LAP.
#[test]
fn baselines_keep_a_particle_for_a_photon_of_zero_flux() {
    let s = sources::c_caustic(400, 1);
    let mut fl = s.flux().to_vec();
    fl[7] = 0.0;
    let p = Photons::with_flux(s.positions().to_vec(), fl).unwrap();
    let d2 = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    for method in [AssignMethod::Emd, AssignMethod::Sinkhorn, AssignMethod::Lap] {
        for chunk in [2000, 150] {
            let params = BlendParams::new().method(method).baseline_chunk(chunk);
            let b = Blend::new(&p, star(), params).unwrap();
            let it = b.iteration(&p, 0).unwrap();
            let f0 = it.at(0.0).unwrap();
            assert!(f0.source.contains(&7), "{method:?}");
            assert!(
                f0.source
                    .iter()
                    .zip(&f0.positions)
                    .all(|(&i, q)| *q == p.positions()[i])
            );
            let f1 = it.at(1.0).unwrap();
            if let Some(plan) = it.plan() {
                let l: Vec<_> = plan.iter().filter(|l| l.i == 7).collect();
                assert_eq!(l.len(), 1, "{method:?}");
                assert_eq!((l[0].from, l[0].to), (0.0, 0.0));
                let b = it.target_points();
                assert!(plan.iter().zip(&f1.positions).all(|(l, q)| *q == b[l.j]));
                if chunk == 2000 {
                    // one chunk: the nearest of all samples
                    let a = p.positions()[7];
                    let best = b.iter().map(|&q| d2(a, q)).fold(f64::INFINITY, f64::min);
                    assert!(d2(a, b[l[0].j]) <= best * (1.0 + 1e-12));
                }
            }
            let mid = it.at(0.5).unwrap();
            assert!((mid.total_flux() - p.total_flux()).abs() < 1e-12);
            let per = mid.per_photon(p.len()).unwrap();
            assert!(per.iter().all(|q| q[0].is_finite() && q[1].is_finite()));
            it.metrics(&mid).unwrap();
            Animator::new(Splatter::new(32, 32))
                .run(&b, &p, &[0.0, 0.5, 1.0])
                .unwrap();
        }
    }
}

/// Finite weights whose sum overflows to ∞ still share the target flux (w / ∞ would be 0).
#[test]
fn weights_summing_past_the_largest_f64_keep_the_target_flux() {
    let s = sources::c_caustic(300, 1);
    let pts: Vec<[f64; 2]> = sources::s_caustic(100, 2).positions().to_vec();
    let flux_of = |t: Target| {
        let b = Blend::new(&s, t, BlendParams::new().subset(30)).unwrap();
        b.iteration(&s, 0).unwrap().target_flux().to_vec()
    };
    // equal weights: the flux of the unweighted target, bit for bit
    let huge = flux_of(Target::weighted_points(pts.clone(), vec![1e308; 100]).unwrap());
    assert_eq!(huge, flux_of(Target::points(pts.clone()).unwrap()));
    // unequal: in proportion, summing to the photons' flux
    let w: Vec<f64> = (0..100)
        .map(|k| if k % 2 == 0 { 1e308 } else { 5e307 })
        .collect();
    let t = Target::weighted_points(pts, w).unwrap();
    let b = Blend::new(&s, t, BlendParams::new().subset(30)).unwrap();
    let it = b.iteration(&s, 0).unwrap();
    let total: f64 = it.target_flux().iter().sum();
    assert!((total - s.total_flux()).abs() < 1e-12, "{total}");
    let (lo, hi) = it
        .target_flux()
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!((hi / lo - 2.0).abs() < 1e-12, "{lo} {hi}");
}

/// Indices from the caller (photon selections, the photon count of a frame, hand-built
/// frames with fields of different lengths) are typed errors, not index panics.
#[test]
fn indices_and_lengths_out_of_range_are_typed_errors() {
    let s = sources::c_caustic(300, 1);
    assert_eq!(s.select(&[0, 299]).unwrap().len(), 2);
    assert_eq!(
        s.select(&[0, 300]).unwrap_err(),
        BlendError::IndexOutOfRange {
            name: "photon index",
            index: 300,
            len: 300
        }
    );
    let b = Blend::new(&s, star(), BlendParams::new().subset(30)).unwrap();
    let it = b.iteration(&s, 0).unwrap();
    let f = it.at(0.5).unwrap();
    assert_eq!(f.per_photon(300).unwrap(), f.positions);
    assert_eq!(
        f.per_photon(10).unwrap_err(),
        BlendError::IndexOutOfRange {
            name: "source index",
            index: 10,
            len: 10
        }
    );
    // a frame of another photon set: its source indices are past this iteration's photons
    let more = sources::c_caustic(400, 2);
    let g = b.iteration(&more, 0).unwrap().at(0.5).unwrap();
    assert!(matches!(
        it.metrics(&g),
        Err(BlendError::IndexOutOfRange { index: 300, .. })
    ));
    let short_flux = Frame {
        positions: vec![[0.0; 2]; 3],
        flux: vec![1.0],
        source: vec![0, 1, 2],
        ..Frame::default()
    };
    let mismatch = |values, name| BlendError::LengthMismatch {
        what: What::Frame,
        points: 3,
        values,
        name,
    };
    assert_eq!(short_flux.rows().unwrap_err(), mismatch(1, "fluxes"));
    assert_eq!(short_flux.per_photon(3).unwrap_err(), mismatch(1, "fluxes"));
    let short_source = Frame {
        source: vec![0],
        flux: vec![1.0; 3],
        ..short_flux
    };
    assert_eq!(
        short_source.rows().unwrap_err(),
        mismatch(1, "source indices")
    );
    assert_eq!(
        short_source.per_photon(3).unwrap_err(),
        mismatch(1, "source indices")
    );
}

/// A curve whose length overflows has no uniform arc length: degenerate, not a panic in
/// the sampler.
#[test]
fn a_stroke_of_overflowing_length_is_degenerate() {
    let p = sources::stroke(&[[-1e308, 0.0], [1e308, 0.0]], 0.1, 10, 1);
    assert_eq!(p.len(), 10);
    assert!(p.positions().iter().all(|q| *q == [-1e308, 0.0]));
    assert!((p.total_flux() - 1.0).abs() < 1e-12);
}
