//! Determinism, the editing hook, animation frames, source ids.

#![allow(clippy::needless_range_loop)] // index loops over RGB channels read best

use caustic_sppm::{
    EditContext, EditError, Image, NoEdit, PhotonGroup, RenderOptions, Renderer, Scene, SppmError,
    render, trace_caustics,
};

fn small() -> RenderOptions {
    RenderOptions::new()
        .size(32, 24)
        .iterations(2)
        .photons(30_000)
}

fn run(
    scene: &Scene,
    opts: &RenderOptions,
    editor: &mut dyn caustic_sppm::PhotonEditor,
) -> Vec<Image> {
    render(scene, opts, editor, &mut |_| {}).unwrap().frames
}

/// Bitwise-equal images with 1 and 2 rayon threads; another seed changes them.
#[test]
fn deterministic_across_thread_counts_and_seeds() {
    for name in ["sphere", "ring"] {
        let scene = Scene::builtin(name).unwrap();
        let opts = small().indirect_photons(5_000);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| run(&scene, &opts, &mut NoEdit));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| run(&scene, &opts, &mut NoEdit));
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap()
            .install(|| run(&scene, &opts, &mut NoEdit));
        assert_eq!(one, two, "{name}");
        assert_eq!(one, three, "{name}");
        let other = run(&scene, &opts.clone().seed(1), &mut NoEdit);
        assert_ne!(one, other, "{name}");
    }
}

/// A no-op editor (the provided one, a closure that does nothing, and one that rewrites
/// every photon with its own values) renders exactly the image of the unedited render.
#[test]
fn no_op_editors_change_nothing() {
    let scene = Scene::builtin("sphere").unwrap();
    let opts = small();
    let plain = run(&scene, &opts, &mut NoEdit);
    let mut nothing =
        |_: &EditContext<'_>, _: &mut [PhotonGroup]| -> Result<(), EditError> { Ok(()) };
    assert_eq!(run(&scene, &opts, &mut nothing), plain);
    let mut rewrite =
        |ctx: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
            for g in groups {
                for p in &mut g.photons {
                    let (pos, n) = (p.position, p.normal);
                    // the scene is there for back projection: the photon lies on the surface hit
                    // from its last origin
                    let d = p.direction;
                    let hit = ctx
                        .scene
                        .cast(p.origin, d, 0.0)
                        .expect("photon origin sees it");
                    let off: f64 = (0..3)
                        .map(|k| (hit.point[k] - pos[k]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!(off < 1e-6, "{off}");
                    p.move_to(pos, n.map(|c| -c));
                    assert_eq!(
                        p.normal, n,
                        "move_to turns the normal against the direction"
                    );
                }
            }
            Ok(())
        };
    assert_eq!(run(&scene, &opts, &mut rewrite), plain);
}

/// The hook acts: dropping every caustic photon leaves the direct light, doubling their flux
/// doubles the caustic part (the estimate is linear in the flux).
#[test]
fn editor_drops_and_scales_photons() {
    let scene = Scene::builtin("sphere").unwrap();
    let opts = small();
    let plain = &run(&scene, &opts, &mut NoEdit)[0];
    let mut drop_all = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        groups
            .iter_mut()
            .flat_map(|g| &mut g.photons)
            .for_each(|p| p.dropped = true);
        Ok(())
    };
    let direct = &run(&scene, &opts, &mut drop_all)[0];
    let mut double = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        groups
            .iter_mut()
            .flat_map(|g| &mut g.photons)
            .for_each(|p| p.flux = p.flux.map(|f| 2.0 * f));
        Ok(())
    };
    let doubled = &run(&scene, &opts, &mut double)[0];
    let (mut caustic, mut worst) = (0.0, 0.0f64);
    for i in 0..plain.pixels.len() {
        for k in 0..3 {
            let c = plain.pixels[i][k] as f64 - direct.pixels[i][k] as f64;
            assert!(c >= -1e-6);
            caustic += c;
            let e = doubled.pixels[i][k] as f64 - direct.pixels[i][k] as f64 - 2.0 * c;
            worst = worst.max(e.abs() / (1.0 + c));
        }
    }
    assert!(caustic > 1.0, "the caustics add light: {caustic}");
    assert!(worst < 1e-4, "{worst}");
    let stats = render(&scene, &opts, &mut drop_all, &mut |_| {})
        .unwrap()
        .stats;
    assert_eq!(stats[0].dropped_photons, stats[0].caustic_photons);
}

/// Animation: the same photons in every frame, t from the schedule, progress reported after
/// each iteration; frames with a no-op editor are bitwise equal.
#[test]
fn frames_reuse_the_photon_sequence() {
    let scene = Scene::builtin("ring").unwrap();
    let opts = small().frames(3);
    let mut seen: Vec<(usize, usize, f64, u64)> = Vec::new();
    let mut record = |ctx: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        // a fingerprint of the photons
        let mut h = 0u64;
        for g in groups.iter() {
            for p in &g.photons {
                h = h.rotate_left(5) ^ p.position[0].to_bits() ^ p.flux[1].to_bits();
            }
        }
        seen.push((ctx.frame, ctx.iteration, ctx.t, h));
        Ok(())
    };
    let mut ticks = Vec::new();
    let out = render(&scene, &opts, &mut record, &mut |p| {
        ticks.push((p.frame, p.iteration, p.done, p.total))
    })
    .unwrap();
    assert_eq!(out.frames.len(), 3);
    assert_eq!(out.frames[0], out.frames[1]);
    assert_eq!(out.frames[0], out.frames[2]);
    assert_eq!(
        seen.iter().map(|s| s.2).collect::<Vec<_>>(),
        vec![0.0, 0.0, 0.5, 0.5, 1.0, 1.0]
    );
    for f in 1..3 {
        for k in 0..2 {
            assert_eq!(seen[f * 2 + k].3, seen[k].3, "frame {f} iteration {k}");
        }
    }
    assert_ne!(seen[0].3, seen[1].3, "iterations differ");
    assert_eq!(
        ticks,
        vec![
            (0, 1, 1, 6),
            (0, 2, 2, 6),
            (1, 1, 3, 6),
            (1, 2, 4, 6),
            (2, 1, 5, 6),
            (2, 2, 6, 6)
        ]
    );
    let s = &out.stats[2];
    assert_eq!((s.frame, s.t, s.iterations), (2, 1.0, 2));
    assert!(
        s.caustic_photons > 0 && s.photons_per_second > 0.0 && s.final_radius < s.initial_radius
    );
    // stats serialize for --json
    let json = serde_json::to_value(s).unwrap();
    assert!(json["caustic_photons_per_second"].as_f64().unwrap() > 0.0);
}

/// An editor that moves photons: the caustic moves with them (here onto a spot of the table
/// found by back projection onto the scene).
#[test]
fn editor_moves_photons_with_back_projection() {
    let scene = Scene::builtin("sphere").unwrap();
    let opts = small();
    let mut squeeze =
        |ctx: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
            for g in groups {
                for p in &mut g.photons {
                    let target = [1.0, -0.5, 0.0];
                    let from = [1.0, -0.5, 2.0];
                    let hit = ctx
                        .scene
                        .cast(from, [0.0, 0.0, -1.0], 0.0)
                        .ok_or("no table")?;
                    assert!((hit.point[2] - target[2]).abs() < 1e-9);
                    p.move_to(hit.point, hit.normal);
                }
            }
            Ok(())
        };
    let moved = &run(&scene, &opts, &mut squeeze)[0];
    let plain = &run(&scene, &opts, &mut NoEdit)[0];
    let mut drop_all = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        groups
            .iter_mut()
            .flat_map(|g| &mut g.photons)
            .for_each(|p| p.dropped = true);
        Ok(())
    };
    let direct = &run(&scene, &opts, &mut drop_all)[0];
    // pixels the caustic brightens: all of the moved caustic sits in the kernel's disk
    // around one point, far fewer pixels than the two real caustics cover
    let lit = |img: &Image| {
        (0..img.pixels.len())
            .filter(|&i| img.pixels[i][1] > direct.pixels[i][1] + 1e-3)
            .count()
    };
    let (lm, lp) = (lit(moved), lit(plain));
    assert!(lm > 0 && lm * 3 < lp, "{lm} {lp}");
    // an editor error stops the render with a typed error
    let mut fail = |_: &EditContext<'_>, _: &mut [PhotonGroup]| -> Result<(), EditError> {
        Err("no target".into())
    };
    let e = render(&scene, &opts, &mut fail, &mut |_| {}).unwrap_err();
    assert!(matches!(
        e,
        SppmError::Editor {
            frame: 0,
            iteration: 0,
            ..
        }
    ));
    assert!(e.to_string().contains("no target"));
}

/// The two lights of `sphere` make two caustics with distinct source ids, on opposite sides
/// of the ball, each tinted by its light.
#[test]
fn source_ids_separate_the_two_caustics_of_sphere() {
    let scene = Scene::builtin("sphere").unwrap();
    let traced = trace_caustics(&scene, 100_000, 0, 0, 16);
    let ids: Vec<(u32, u32)> = traced
        .groups
        .iter()
        .map(|g| (g.source.light, g.source.object))
        .collect();
    assert_eq!(ids, vec![(0, 1), (1, 1)]);
    let stats = |g: &PhotonGroup| {
        let n = g.photons.len() as f64;
        let mut c = [0.0; 3];
        let mut f = [0.0; 3];
        for p in &g.photons {
            for k in 0..3 {
                c[k] += p.position[k] / n;
                f[k] += p.flux[k];
            }
        }
        (c, f)
    };
    let (c0, f0) = stats(&traced.groups[0]);
    let (c1, f1) = stats(&traced.groups[1]);
    // light 0 is at x < 0, so its caustic lies at x > 0, and the other way round
    assert!(c0[0] > 0.2 && c1[0] < -0.2, "{c0:?} {c1:?}");
    // the groups do not overlap: every photon is nearer its own centroid
    let d = |p: [f64; 3], c: [f64; 3]| (p[0] - c[0]).hypot(p[1] - c[1]);
    let mixed = traced.groups[0]
        .photons
        .iter()
        .filter(|p| d(p.position, c1) < d(p.position, c0))
        .count()
        + traced.groups[1]
            .photons
            .iter()
            .filter(|p| d(p.position, c0) < d(p.position, c1))
            .count();
    let total = traced.groups[0].photons.len() + traced.groups[1].photons.len();
    // (a few per cent reflect inside the ball and scatter widely)
    assert!(mixed * 20 < total, "{mixed} of {total}");
    // warm light 0 (more red than blue), cool light 1
    assert!(f0[0] > f0[2] && f1[2] > f1[0]);
    // photons lie on the table, normals up, origins on the ball
    for p in traced.groups.iter().flat_map(|g| &g.photons).take(1000) {
        assert!(p.position[2].abs() < 1e-9 && p.normal[2] > 0.99);
        let r: f64 =
            (p.origin[0].powi(2) + p.origin[1].powi(2) + (p.origin[2] - 0.5).powi(2)).sqrt();
        assert!((r - 0.5).abs() < 1e-6, "{r}");
    }
}

/// The progressive renderer: the mean of per-iteration estimates, the radius schedule
/// r_{k+1} = r_k sqrt((k + α)/(k + 1)).
#[test]
fn progressive_renderer_radius_schedule() {
    let scene = Scene::builtin("ring").unwrap();
    let mut r = Renderer::new(&scene, small().radius(0.1).iterations(4)).unwrap();
    let mut radii = Vec::new();
    for _ in 0..4 {
        radii.push(r.iterate(&mut NoEdit).unwrap().radius);
    }
    let a = 2.0 / 3.0;
    for k in 1..4 {
        let want = radii[k - 1] * ((k as f64 + a) / (k as f64 + 1.0)).sqrt();
        assert!((radii[k] - want).abs() < 1e-15);
    }
    assert_eq!(radii[0], 0.1);
    assert_eq!(r.iterations_done(), 4);
    // the image after 4 iterations equals render()'s
    let img = r.image();
    let full = run(&scene, &small().radius(0.1).iterations(4), &mut NoEdit);
    assert_eq!(img, full[0]);
    // bad options are typed errors
    assert!(matches!(
        Renderer::new(&scene, small().size(0, 1)),
        Err(SppmError::BadOption { name: "width", .. })
    ));
}

/// A scene scaled by 2^k (its geometry; its point lights' intensity by 2^(2k), so that the
/// irradiance stays the same) renders bitwise the same image, from 10⁻²⁷ to 10¹³ across:
/// nothing in the renderer depends on the absolute scale. (An absolute floor on the ray
/// offset hid every caustic of a scene 10⁻¹⁷ across, and f32 photon positions, radii and
/// fluxes under- or overflowed at the ends of this range.)
#[test]
fn a_scaled_scene_renders_the_same_image() {
    let scene_at = |k: i32| {
        let s = 2f64.powi(k);
        let p = |v: [f64; 3]| format!("[{:?}, {:?}, {:?}]", v[0] * s, v[1] * s, v[2] * s);
        let i = |v: [f64; 3]| {
            let s2 = s * s;
            format!("[{:?}, {:?}, {:?}]", v[0] * s2, v[1] * s2, v[2] * s2)
        };
        let text = format!(
            "[camera]\nposition = {}\nlook_at = {}\nfov = 40.0\n\
             [materials.table]\ntype = \"diffuse\"\nalbedo = 0.8\n\
             [materials.glass]\ntype = \"dielectric\"\nior = 1.5\n\
             [[objects]]\ntype = \"quad\"\ncenter = {}\nu = {}\nv = {}\nmaterial = \"table\"\n\
             [[objects]]\ntype = \"sphere\"\ncenter = {}\nradius = {:?}\nmaterial = \"glass\"\n\
             [[lights]]\ntype = \"point\"\nposition = {}\nintensity = {}\n\
             [[lights]]\ntype = \"point\"\nposition = {}\nintensity = {}\n",
            p([0.0, -3.2, 2.4]),
            p([0.0, 0.0, 0.25]),
            p([0.0; 3]),
            p([3.0, 0.0, 0.0]),
            p([0.0, 3.0, 0.0]),
            p([0.0, 0.0, 0.5]),
            0.5 * s,
            p([-1.3, -0.4, 2.2]),
            i([6.0, 4.5, 3.0]),
            p([1.4, 0.3, 2.4]),
            i([3.0, 4.5, 7.0]),
        );
        Scene::from_toml_str(&text, "scaled.toml", std::path::Path::new(".")).unwrap()
    };
    let opts = small();
    let unit = run(&scene_at(0), &opts, &mut NoEdit);
    let lit = unit[0].pixels.iter().filter(|p| p[0] > 0.0).count();
    assert!(lit > unit[0].pixels.len() / 2, "{lit}");
    for k in [-90, -60, 30, 43] {
        let scaled = run(&scene_at(k), &opts, &mut NoEdit);
        assert!(scaled == unit, "scaled by 2^{k}");
    }
}

/// The same for a directional light (the built-in `ring`: its photons start in front of the
/// scene, a distance that once had an absolute term and lost every caustic at 2⁻⁶⁰).
#[test]
fn a_scaled_ring_under_a_directional_light_renders_the_same_image() {
    let scene_at = |k: i32| {
        let s = 2f64.powi(k);
        let p = |v: [f64; 3]| format!("[{:?}, {:?}, {:?}]", v[0] * s, v[1] * s, v[2] * s);
        let text = format!(
            "[camera]\nposition = {}\nlook_at = {}\nfov = 45.0\n\
             [materials.table]\ntype = \"diffuse\"\nalbedo = 0.75\n\
             [materials.copper]\ntype = \"conductor\"\npreset = \"copper\"\n\
             [[objects]]\ntype = \"quad\"\ncenter = {}\nu = {}\nv = {}\nmaterial = \"table\"\n\
             [[objects]]\ntype = \"ring\"\nbase = {}\naxis = [0.0, 0.0, 1.0]\n\
             inner_radius = {:?}\nouter_radius = {:?}\nheight = {:?}\nmaterial = \"copper\"\n\
             [[lights]]\ntype = \"directional\"\n\
             direction = [0.9743700647852352, 0.0, -0.224951054343865]\nirradiance = 3.0\n",
            p([-0.2, -2.3, 3.0]),
            p([0.15, 0.05, 0.0]),
            p([0.0; 3]),
            p([4.0, 0.0, 0.0]),
            p([0.0, 4.0, 0.0]),
            p([0.0; 3]),
            s,
            1.06 * s,
            0.35 * s,
        );
        Scene::from_toml_str(&text, "scaled.toml", std::path::Path::new(".")).unwrap()
    };
    let opts = small();
    let unit = run(&scene_at(0), &opts, &mut NoEdit);
    for k in [-90, -60, 30, 43] {
        let scaled = run(&scene_at(k), &opts, &mut NoEdit);
        assert!(scaled == unit, "scaled by 2^{k}");
    }
}

/// The editor hands back photons the estimate cannot use: a flux that is negative or
/// infinite in a channel drops the photon like a non-finite position, counted as dropped
/// (a flux of −1 rendered negative radiance).
#[test]
fn photons_with_negative_or_infinite_flux_are_dropped() {
    let scene = Scene::builtin("sphere").unwrap();
    let opts = small();
    let mut drop_all = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        groups
            .iter_mut()
            .flat_map(|g| &mut g.photons)
            .for_each(|p| p.dropped = true);
        Ok(())
    };
    let direct = render(&scene, &opts, &mut drop_all, &mut |_| {}).unwrap();
    for bad in [[-1.0, 0.5, 0.5], [0.5, f64::INFINITY, 0.5], [f64::NAN; 3]] {
        let mut set = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
            groups
                .iter_mut()
                .flat_map(|g| &mut g.photons)
                .for_each(|p| p.flux = bad);
            Ok(())
        };
        let out = render(&scene, &opts, &mut set, &mut |_| {}).unwrap();
        assert_eq!(out.frames, direct.frames, "{bad:?}");
        let s = &out.stats[0];
        assert_eq!(s.dropped_photons, s.caustic_photons, "{bad:?}");
    }
}

/// One photon an editor moves far away no longer costs the others their precision: the
/// grid stored positions in f32 around the middle of all photons, and a photon at 10¹²
/// moved the mean radiance by 6 %. Now such a photon, which no visible point can gather,
/// is left out, and the image is exactly the one without it.
#[test]
fn a_photon_moved_far_away_changes_nothing() {
    let scene = Scene::builtin("sphere").unwrap();
    let opts = small();
    let mut far = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        groups[0].photons[0].position = [1e12, -3e11, 0.0];
        Ok(())
    };
    let mut gone = |_: &EditContext<'_>, groups: &mut [PhotonGroup]| -> Result<(), EditError> {
        groups[0].photons[0].dropped = true;
        Ok(())
    };
    assert_eq!(run(&scene, &opts, &mut far), run(&scene, &opts, &mut gone));
}

/// `Renderer::begin_frame` checks `t` as `RenderOptions::validate` checks `times`: a NaN
/// `t` reached the editor.
#[test]
fn begin_frame_refuses_a_non_finite_t() {
    let scene = Scene::builtin("ring").unwrap();
    let mut r = Renderer::new(&scene, small()).unwrap();
    for t in [f64::NAN, f64::INFINITY] {
        let e = r.begin_frame(1, t).unwrap_err();
        assert_eq!(e.to_string(), "render option t must be finite");
    }
    let mut seen = Vec::new();
    let mut record = |ctx: &EditContext<'_>, _: &mut [PhotonGroup]| -> Result<(), EditError> {
        seen.push((ctx.frame, ctx.t));
        Ok(())
    };
    r.iterate(&mut record).unwrap();
    r.begin_frame(2, 0.25).unwrap();
    r.iterate(&mut record).unwrap();
    assert_eq!(seen, vec![(0, 0.0), (2, 0.25)]);
}

/// A background is an emitted radiance, checked as in a scene file (a NaN, negative or
/// infinite one rendered NaN, negative or infinite pixels).
#[test]
fn a_bad_background_is_refused() {
    for bg in [
        [f64::NAN, 0.0, 0.0],
        [-1.0; 3],
        [f64::INFINITY; 3],
        [1e300; 3],
    ] {
        let e = Scene::builtin("sphere")
            .unwrap()
            .with_background(bg)
            .unwrap_err();
        assert!(matches!(e, SppmError::Invalid { .. }), "{e:?}");
        assert!(
            e.to_string().starts_with("scene: background must be"),
            "{e}"
        );
    }
    let s = Scene::builtin("sphere")
        .unwrap()
        .with_background([0.25; 3])
        .unwrap();
    assert_eq!(s.background(), [0.25; 3]);
}
