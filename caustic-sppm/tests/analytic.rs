//! Analytic checks of the renderer (DESIGN.md §6 "Renderer"): furnace tests, flux
//! conservation, the mirror ring's cusp at R/2, the ball lens focus at nR/(2(n−1)).

#![allow(clippy::needless_range_loop)] // index loops over RGB channels read best

use caustic_project::RayCast;
use caustic_sppm::{
    Beam, Camera, Light, Material, NoEdit, Object, RenderOptions, Scene, Shape, TriangleMesh,
    render, trace_caustics,
};
use std::f64::consts::PI;
use std::sync::Arc;

fn diffuse(a: f64) -> Material {
    Material::diffuse(a)
}

/// A white plane under a directional light: every pixel is albedo·E·cos θ/π (direct light is
/// exact ray casting, so this holds to rounding).
#[test]
fn furnace_plane_under_directional_light() {
    let theta = 35f64.to_radians();
    let scene = Scene::new(
        Camera {
            position: [0.0, -2.0, 3.0],
            look_at: [0.0, 0.0, 0.0],
            up: [0.0, 0.0, 1.0],
            fov_deg: 30.0,
        },
        vec![Object::new(
            "plane",
            Shape::Plane {
                point: [0.0; 3],
                normal: [0.0, 0.0, 1.0],
            },
            diffuse(0.9),
        )],
        vec![Light::Directional {
            direction: [theta.sin(), 0.0, -theta.cos()],
            irradiance: [2.0, 1.0, 0.5],
            beam: None,
        }],
    )
    .unwrap();
    let opts = RenderOptions::new()
        .size(24, 24)
        .iterations(2)
        .photons(1000);
    let img = &render(&scene, &opts, &mut NoEdit, &mut |_| {})
        .unwrap()
        .frames[0];
    for p in &img.pixels {
        for (k, e) in [2.0, 1.0, 0.5].iter().enumerate() {
            let want = 0.9 * e * theta.cos() / PI;
            assert!((p[k] as f64 - want).abs() < 1e-5 * want, "{p:?} vs {want}");
        }
    }
}

/// A 45° perfect mirror turns a downward directional light onto a vertical diffuse wall that
/// no light reaches directly: the wall's radiance, made entirely of caustic photons through
/// the 1/(πr²) kernel, is albedo·E/π.
#[test]
fn furnace_mirror_caustic_on_a_wall() {
    let scene = Scene::new(
        Camera {
            position: [0.6, -2.5, 1.0],
            look_at: [2.0, 0.0, 1.0],
            up: [0.0, 0.0, 1.0],
            fov_deg: 8.0,
        },
        vec![
            Object::new(
                "mirror",
                Shape::Quad {
                    center: [0.0, 0.0, 1.0],
                    u: [0.0, 0.6, 0.0],
                    v: [-0.6, 0.0, 0.6],
                },
                Material::Mirror {
                    reflectance: [1.0; 3],
                },
            ),
            Object::new(
                "wall",
                Shape::Quad {
                    center: [2.0, 0.0, 1.0],
                    u: [0.0, 3.0, 0.0],
                    v: [0.0, 0.0, 3.0],
                },
                diffuse(0.7),
            ),
        ],
        vec![Light::Directional {
            direction: [0.0, 0.0, -1.0],
            irradiance: [1.5; 3],
            beam: None,
        }],
    )
    .unwrap();
    let opts = RenderOptions::new()
        .size(16, 16)
        .iterations(4)
        .photons(200_000);
    let out = render(&scene, &opts, &mut NoEdit, &mut |_| {}).unwrap();
    let img = &out.frames[0];
    let want = 0.7 * 1.5 / PI;
    // the central pixels see the middle of the lit square on the wall
    let mut sum = 0.0;
    let mut n = 0;
    for y in 4..12 {
        for x in 4..12 {
            let v = img.get(x, y)[1] as f64;
            assert!(
                (v - want).abs() < 0.08 * want,
                "pixel ({x}, {y}) = {v}, want {want}"
            );
            sum += v;
            n += 1;
        }
    }
    let mean = sum / n as f64;
    assert!((mean - want).abs() < 0.02 * want, "mean {mean} want {want}");
    assert!(out.stats[0].caustic_photons > 700_000);
}

/// A point light at the centre of a closed diffuse sphere of albedo a: with indirect photons
/// the radiance of the wall is a/π · E/(1 − a) (all bounces), E = I/R².
#[test]
fn furnace_closed_sphere_with_indirect_photons() {
    let a = 0.5;
    let scene = Scene::new(
        Camera {
            position: [0.0, 0.0, 0.3],
            look_at: [1.0, 0.2, 0.0],
            up: [0.0, 0.0, 1.0],
            fov_deg: 60.0,
        },
        vec![Object::new(
            "sphere",
            Shape::Sphere {
                center: [0.0; 3],
                radius: 1.0,
            },
            diffuse(a),
        )],
        vec![Light::Point {
            position: [0.0; 3],
            intensity: [1.0; 3],
        }],
    )
    .unwrap();
    let opts = RenderOptions::new()
        .size(12, 12)
        .iterations(4)
        .photons(0)
        .indirect_photons(200_000)
        .radius(0.15);
    let out = render(&scene, &opts, &mut NoEdit, &mut |_| {}).unwrap();
    let want = a / PI / (1.0 - a);
    let mean = out.frames[0].mean()[0];
    assert!((mean - want).abs() < 0.03 * want, "mean {mean} want {want}");
    // without indirect photons only the direct part a/π · E remains
    let direct = render(
        &scene,
        &opts.clone().indirect_photons(0),
        &mut NoEdit,
        &mut |_| {},
    )
    .unwrap();
    let d = direct.frames[0].mean()[0];
    assert!((d - a / PI).abs() < 1e-6, "{d}");
}

fn receiver(r: f64) -> Object {
    Object::new(
        "receiver",
        Shape::Sphere {
            center: [0.0; 3],
            radius: r,
        },
        diffuse(0.5),
    )
}

fn cam() -> Camera {
    Camera {
        position: [0.0, -1.0, 0.0],
        look_at: [0.0; 3],
        up: [0.0, 0.0, 1.0],
        fov_deg: 40.0,
    }
}

/// A point light inside a glass ball inside a large receiver: every photon leaves the ball
/// after at least one refraction and lands on the receiver, so the caustic flux is the
/// emitted power 4πI (less the paths cut at max_depth, ~0.04¹⁶).
#[test]
fn flux_conservation_light_inside_glass_ball() {
    let scene = Scene::new(
        cam(),
        vec![
            receiver(5.0),
            Object::new(
                "ball",
                Shape::Sphere {
                    center: [0.1, 0.0, 0.0],
                    radius: 0.5,
                },
                Material::glass(1.5),
            ),
        ],
        vec![Light::Point {
            position: [0.0; 3],
            intensity: [1.0, 2.0, 3.0],
        }],
    )
    .unwrap();
    let traced = trace_caustics(&scene, 100_000, 3, 0, 16);
    let mut total = [0.0; 3];
    let mut n = 0;
    for g in &traced.groups {
        assert_eq!((g.source.light, g.source.object), (0, 1));
        for p in &g.photons {
            for k in 0..3 {
                total[k] += p.flux[k];
            }
            n += 1;
        }
    }
    assert_eq!(n, 100_000);
    for (k, i) in [1.0, 2.0, 3.0].iter().enumerate() {
        let power = 4.0 * PI * i;
        assert!(
            (total[k] - power).abs() < 1e-9 * power,
            "{} vs {power}",
            total[k]
        );
    }
}

/// A point light outside a glass prism mesh, inside a large receiver: photons are aimed at
/// the prism's bounding sphere, and the caustic flux must equal I·Ω(prism), where the solid
/// angle Ω is estimated independently by casting uniformly distributed directions.
#[test]
fn flux_conservation_aimed_emission_through_a_mesh() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/meshes/prism.obj");
    let prism = Arc::new(TriangleMesh::load(dir).unwrap());
    let light = [0.3, -2.0, 0.6];
    let scene = Scene::new(
        cam(),
        vec![
            receiver(20.0),
            Object::new("prism", Shape::Mesh(prism.clone()), Material::glass(1.5)),
        ],
        vec![Light::Point {
            position: light,
            intensity: [1.0; 3],
        }],
    )
    .unwrap();
    let traced = trace_caustics(&scene, 400_000, 5, 0, 32);
    let total: f64 = traced
        .groups
        .iter()
        .flat_map(|g| &g.photons)
        .map(|p| p.flux[0])
        .sum();
    // independent solid angle: uniform directions over the sphere (a golden-spiral lattice)
    let m = 400_000;
    let mut hits = 0usize;
    for i in 0..m {
        let z = 1.0 - (2.0 * i as f64 + 1.0) / m as f64;
        let s = (1.0 - z * z).sqrt();
        let phi = i as f64 * PI * (3.0 - 5f64.sqrt());
        if prism
            .cast(light, [s * phi.cos(), s * phi.sin(), z], 0.0)
            .is_some()
        {
            hits += 1;
        }
    }
    let omega = 4.0 * PI * hits as f64 / m as f64;
    assert!(omega > 0.05);
    assert!(
        (total - omega).abs() < 0.02 * omega,
        "caustic flux {total} vs I·Ω = {omega}"
    );
}

/// Parallel light grazing a mirror ring: the reflected rays' envelope (the nephroid) has its
/// cusp at R/2 from the centre, where the caustic photons on the table are densest along the
/// axis of the light.
#[test]
fn mirror_ring_cusp_at_half_radius() {
    let eps = 5f64.to_radians();
    let r = 1.0;
    // the light over the near rim reaches the far wall at heights that land it from the wall
    // out past the centre: height = 1.5 R tan ε
    let h = 1.5 * r * eps.tan();
    let scene = Scene::new(
        cam(),
        vec![
            Object::new(
                "table",
                Shape::Quad {
                    center: [0.0; 3],
                    u: [3.0, 0.0, 0.0],
                    v: [0.0, 3.0, 0.0],
                },
                diffuse(0.8),
            ),
            Object::new(
                "ring",
                Shape::Ring {
                    base: [0.0; 3],
                    axis: [0.0, 0.0, 1.0],
                    inner_radius: r,
                    outer_radius: 1.02 * r,
                    height: h,
                },
                Material::Mirror {
                    reflectance: [1.0; 3],
                },
            ),
        ],
        vec![Light::Directional {
            direction: [eps.cos(), 0.0, -eps.sin()],
            irradiance: [1.0; 3],
            beam: None,
        }],
    )
    .unwrap();
    let traced = trace_caustics(&scene, 1_500_000, 11, 0, 4);
    let bins = 40;
    let mut hist = vec![0.0; bins];
    for g in &traced.groups {
        for p in &g.photons {
            let [x, y, z] = p.position;
            assert!(z.abs() < 1e-9);
            if y.abs() < 0.02 && x > 0.0 && x < r {
                hist[((x / r * bins as f64) as usize).min(bins - 1)] += p.flux[0];
            }
        }
    }
    let peak = (0..bins)
        .max_by(|&a, &b| hist[a].total_cmp(&hist[b]))
        .unwrap();
    let x_peak = (peak as f64 + 0.5) / bins as f64 * r;
    assert!(
        (x_peak - 0.5 * r).abs() < 0.04 * r,
        "densest at x = {x_peak}, histogram {hist:?}"
    );
    // a cusp, not a broad bump: the peak bin is well above the bins around it
    let side = (hist[peak.saturating_sub(6)] + hist[(peak + 6).min(bins - 1)]) / 2.0;
    assert!(hist[peak] > 2.0 * side, "{hist:?}");
}

/// A collimated paraxial beam through a glass ball focuses nR/(2(n−1)) from its centre: the
/// spot of caustic photons on a screen is smallest at that distance.
#[test]
fn ball_lens_focus() {
    for n in [1.5, 1.8] {
        let radius = 1.0;
        let focus = n * radius / (2.0 * (n - 1.0));
        let mut best = (f64::INFINITY, 0.0);
        let mut d = focus - 0.2;
        while d <= focus + 0.2 + 1e-9 {
            let scene = Scene::new(
                cam(),
                vec![
                    Object::new(
                        "ball",
                        Shape::Sphere {
                            center: [0.0; 3],
                            radius,
                        },
                        Material::glass(n),
                    ),
                    Object::new(
                        "screen",
                        Shape::Quad {
                            center: [0.0, 0.0, -d],
                            u: [0.5, 0.0, 0.0],
                            v: [0.0, 0.5, 0.0],
                        },
                        diffuse(0.8),
                    ),
                ],
                vec![Light::Directional {
                    direction: [0.0, 0.0, -1.0],
                    irradiance: [1.0; 3],
                    beam: Some(Beam {
                        center: [0.0, 0.0, 2.0],
                        radius: 0.05 * radius,
                    }),
                }],
            )
            .unwrap();
            let traced = trace_caustics(&scene, 20_000, 1, 0, 8);
            let pts: Vec<[f64; 3]> = traced
                .groups
                .iter()
                .flat_map(|g| &g.photons)
                .map(|p| p.position)
                .collect();
            assert!(pts.len() > 15_000, "{}", pts.len());
            // the median radius: photons reflected inside the ball scatter far and would
            // dominate a mean
            let mut rad: Vec<f64> = pts.iter().map(|p| p[0].hypot(p[1])).collect();
            rad.sort_by(f64::total_cmp);
            let median = rad[rad.len() / 2];
            if median < best.0 {
                best = (median, d);
            }
            d += 0.01;
        }
        assert!(
            (best.1 - focus).abs() < 0.02,
            "n = {n}: smallest spot at {} (median radius {}), paraxial focus {focus}",
            best.1,
            best.0
        );
    }
}

/// A directional beam wider than the specular objects caustics them like an unbounded
/// directional light: the same caustic photons, bit for bit (its photon origins were spread
/// over the whole beam, and a ball under a beam of radius 10 got 241 of 100 000).
#[test]
fn a_wide_beam_wastes_no_photons() {
    let scene = |beam: Option<Beam>| {
        Scene::new(
            cam(),
            vec![
                Object::new(
                    "ball",
                    Shape::Sphere {
                        center: [0.0, 0.0, 0.5],
                        radius: 0.5,
                    },
                    Material::glass(1.5),
                ),
                Object::new(
                    "table",
                    Shape::Quad {
                        center: [0.0; 3],
                        u: [3.0, 0.0, 0.0],
                        v: [0.0, 3.0, 0.0],
                    },
                    diffuse(0.8),
                ),
            ],
            vec![Light::Directional {
                direction: [0.3, 0.0, -1.0],
                irradiance: [1.0; 3],
                beam,
            }],
        )
        .unwrap()
    };
    let unbounded = trace_caustics(&scene(None), 100_000, 0, 0, 16);
    for radius in [10.0, 1e30] {
        let wide = Beam {
            center: [0.0, 0.0, 0.5],
            radius,
        };
        let traced = trace_caustics(&scene(Some(wide)), 100_000, 0, 0, 16);
        assert_eq!(traced.groups, unbounded.groups, "radius {radius}");
    }
    let n: usize = unbounded.groups.iter().map(|g| g.photons.len()).sum();
    assert!(n > 50_000, "{n}");
}
