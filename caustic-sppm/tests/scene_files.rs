//! The TOML scene format: the shipped files load, every malformed field is a typed error
//! naming the file, the line and the field; OBJ and PLY meshes.

#![allow(clippy::needless_range_loop)] // index loops over RGB channels read best

use caustic_project::RayCast;
use caustic_sppm::{BUILTIN_SCENES, NoEdit, RenderOptions, Scene, SppmError, TriangleMesh, render};

const DIR: &str = env!("CARGO_MANIFEST_DIR");

const BASE: &str = r#"[camera]
position = [0.0, -3.0, 2.0]
look_at = [0.0, 0.0, 0.0]
fov = 40.0

[render]
width = 64
height = 48

[materials.table]
type = "diffuse"
albedo = 0.8

[materials.glass]
type = "dielectric"
ior = 1.5

[[objects]]
type = "quad"
center = [0.0, 0.0, 0.0]
u = [2.0, 0.0, 0.0]
v = [0.0, 2.0, 0.0]
material = "table"

[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.5]
radius = 0.5
material = "glass"

[[lights]]
type = "point"
position = [1.0, 1.0, 3.0]
intensity = 5.0
"#;

fn parse(text: &str) -> Result<Scene, SppmError> {
    Scene::from_toml_str(text, "bad.toml", DIR)
}

/// Replaces `from` (which must occur once) in the base scene and returns the error message.
fn err_with(from: &str, to: &str) -> String {
    assert_eq!(BASE.matches(from).count(), 1, "{from}");
    let text = BASE.replacen(from, to, 1);
    match parse(&text) {
        Ok(_) => panic!("{to:?} was accepted"),
        Err(e) => {
            assert!(matches!(e, SppmError::Scene { .. }), "{e:?}");
            e.to_string()
        }
    }
}

/// Appends a table to the base scene and returns the error message.
fn err_append(extra: &str) -> String {
    match parse(&format!("{BASE}\n{extra}")) {
        Ok(_) => panic!("{extra:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).expect(needle) + 1
}

#[test]
fn base_scene_parses() {
    let s = parse(BASE).unwrap();
    assert_eq!(s.objects().len(), 2);
    assert_eq!(s.render_options().width, 64);
    assert_eq!(s.lights().len(), 1);
}

#[test]
fn the_documented_message_format() {
    let e = err_with("ior = 1.5", "ior = -1.0");
    let line = line_of(BASE, "ior = 1.5");
    assert_eq!(
        e,
        format!("bad.toml:{line}: material \"glass\": ior must be > 0")
    );
}

/// One test row per malformed field: (replace, with, the line's marker, message part).
#[test]
fn every_malformed_field_names_file_line_and_field() {
    let cases: &[(&str, &str, &str)] = &[
        ("fov = 40.0", "fov = 200.0", "fov must be in (0, 180)"),
        (
            "fov = 40.0",
            "fov = \"wide\"",
            "fov must be a number, not string",
        ),
        (
            "look_at = [0.0, 0.0, 0.0]",
            "look_at = [0.0, -3.0, 2.0]",
            "look_at must differ from position",
        ),
        (
            "look_at = [0.0, 0.0, 0.0]",
            "look_at = [0.0, 0.0]",
            "look_at must be an array of 3 numbers",
        ),
        (
            "width = 64",
            "width = 0",
            "render: width must be in 1..=16384",
        ),
        (
            "width = 64",
            "width = -3",
            "width must be a non-negative integer",
        ),
        (
            "height = 48",
            "height = 4.5",
            "height must be an integer, not float",
        ),
        (
            "height = 48",
            "height = 48\nbackground = 1e40",
            "render: background must be at most 1e30 per channel",
        ),
        (
            "albedo = 0.8",
            "albedo = 1.5",
            "material \"table\": albedo must be in [0, 1]",
        ),
        (
            "albedo = 0.8",
            "albedo = [0.8, 0.8]",
            "albedo must be a number or an array of 3 numbers",
        ),
        (
            "type = \"diffuse\"",
            "type = \"velvet\"",
            "type \"velvet\" is unknown",
        ),
        (
            "ior = 1.5",
            "ior = 1.5\nabsorption = [-1.0, 0.0, 0.0]",
            "absorption must be >= 0",
        ),
        (
            "radius = 0.5",
            "radius = 0.0",
            "object 1 (sphere): radius must be > 0",
        ),
        (
            "center = [0.0, 0.0, 0.5]",
            "center = [0.0, nan, 0.5]",
            "object 1 (sphere): center must be finite",
        ),
        (
            "v = [0.0, 2.0, 0.0]",
            "v = [4.0, 0.0, 0.0]",
            "object 0 (quad): v must not be parallel to u",
        ),
        // geometry outside [1e-30, 1e30] (a sphere of radius 1e200 once vanished silently)
        (
            "radius = 0.5",
            "radius = 1e200",
            "object 1 (sphere): radius must be at most 1e30",
        ),
        (
            "radius = 0.5",
            "radius = 1e-40",
            "object 1 (sphere): radius must be at least 1e-30",
        ),
        (
            "center = [0.0, 0.0, 0.5]",
            "center = [0.0, 0.0, 1e200]",
            "object 1 (sphere): center must have coordinates of magnitude at most 1e30",
        ),
        (
            "v = [0.0, 2.0, 0.0]",
            "v = [0.0, 2e-31, 0.0]",
            "object 0 (quad): v must have a length of at least 1e-30",
        ),
        (
            "u = [2.0, 0.0, 0.0]",
            "u = [3e200, 0.0, 0.0]",
            "object 0 (quad): u must have coordinates of magnitude at most 1e30",
        ),
        (
            "look_at = [0.0, 0.0, 0.0]",
            "look_at = [0.0, 0.0, -3e40]",
            "look_at must have coordinates of magnitude at most 1e30",
        ),
        (
            "position = [1.0, 1.0, 3.0]",
            "position = [1.0, 1e31, 3.0]",
            "light 0 (point): position must have coordinates of magnitude at most 1e30",
        ),
        (
            "type = \"sphere\"",
            "type = \"torus\"",
            "type \"torus\" is unknown",
        ),
        (
            "material = \"glass\"",
            "material = \"crystal\"",
            "material \"crystal\" is not defined",
        ),
        (
            "material = \"glass\"",
            "material = \"glass\"\ncolour = 3",
            "unknown field colour",
        ),
        (
            "intensity = 5.0",
            "intensity = -5.0",
            "light 0 (point): intensity must be >= 0",
        ),
        (
            "intensity = 5.0",
            "intensity = 1e308",
            "light 0 (point): intensity must be at most 1e30",
        ),
        (
            "type = \"point\"",
            "type = \"laser\"",
            "type \"laser\" is unknown",
        ),
        (
            "position = [1.0, 1.0, 3.0]",
            "",
            "light 0 (point): missing field position",
        ),
    ];
    for (from, to, want) in cases {
        let e = err_with(from, to);
        assert!(e.starts_with("bad.toml:"), "{e}");
        assert!(e.contains(want), "{from} → {to}: {e}");
        // the line is the offending key's line (or its table's for a missing key)
        let text = BASE.replacen(from, to, 1);
        let line: usize = e.split(':').nth(1).unwrap().parse().unwrap();
        let first = to.lines().last().unwrap_or("");
        let key = first.split('=').next().unwrap().trim();
        if !key.is_empty() && !want.contains("missing") && !want.contains("unknown field") {
            assert!(
                text.lines().nth(line - 1).unwrap().contains(key),
                "{e}: line {line} of {text}"
            );
        }
    }
}

#[test]
fn malformed_objects_and_lights_appended() {
    let cases: &[(&str, &str)] = &[
        (
            "[[objects]]\ntype = \"ring\"\nbase = [0.0, 0.0, 0.0]\ninner_radius = 1.0\nouter_radius = 0.5\nheight = 0.3\nmaterial = \"table\"",
            "object 2 (ring): outer_radius must be > inner_radius",
        ),
        (
            "[[objects]]\ntype = \"cylinder\"\nbase = [0.0, 0.0, 0.0]\nradius = 1.0\nheight = 0.0\nmaterial = \"table\"",
            "object 2 (cylinder): height must be > 0",
        ),
        (
            "[[objects]]\ntype = \"disk\"\ncenter = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"table\"",
            "object 2 (disk): normal must be a non-zero vector",
        ),
        (
            "[[objects]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nmaterial = \"table\"",
            "object 2 (plane): missing field normal",
        ),
        (
            "[[objects]]\ntype = \"tumbler\"\nbase = [0.0, 0.0, 0.0]\nradius = 0.3\nheight = 1.0\nwall = 0.5\nbottom = 0.1\nmaterial = \"glass\"",
            "object 2 (tumbler): wall must be < radius",
        ),
        (
            "[[objects]]\ntype = \"revolution\"\nprofile = [[0.0, 0.0], [0.3]]\nmaterial = \"glass\"",
            "profile must be an array of [r, z] pairs",
        ),
        (
            "[[objects]]\ntype = \"revolution\"\nprofile = [[-1.0, 0.0], [0.3, 1.0]]\nmaterial = \"glass\"",
            "profile point 0 must be finite with r >= 0",
        ),
        (
            "[[objects]]\ntype = \"mesh\"\nfile = \"meshes/missing.obj\"\nmaterial = \"glass\"",
            "file \"meshes/missing.obj\": cannot be opened: No such file or directory",
        ),
        (
            "[[objects]]\ntype = \"mesh\"\nfile = \"meshes/prism.obj\"\nscale = 0.0\nmaterial = \"glass\"",
            "scale must be finite and non-zero",
        ),
        (
            "[[objects]]\ntype = \"mesh\"\nfile = \"meshes/prism.stl\"\nmaterial = \"glass\"",
            "unknown mesh format",
        ),
        (
            "[[objects]]\ntype = \"mesh\"\nfile = \"scenes/meshes/prism.obj\"\nscale = 1e40\nmaterial = \"glass\"",
            "object 2 (mesh): scale must have magnitudes in [1e-30, 1e30]",
        ),
        (
            "[[objects]]\ntype = \"mesh\"\nfile = \"scenes/meshes/prism.obj\"\ntranslate = [nan, 0.0, 0.0]\nmaterial = \"glass\"",
            "object 2 (mesh): translate must be finite",
        ),
        (
            "[[objects]]\ntype = \"mesh\"\nfile = \"scenes/meshes/prism.obj\"\nscale = 1e30\ntranslate = [1e30, 0.0, 0.0]\nmaterial = \"glass\"",
            "after scale, rotate and translate, vertex 2 has a coordinate of magnitude above 1e30",
        ),
        (
            "[[objects]]\ntype = \"revolution\"\nbase = [0.0, 0.0, 1e31]\nprofile = [[0.0, 0.0], [0.3, 1.0]]\nmaterial = \"glass\"",
            "object 2 (revolution): base must have coordinates of magnitude at most 1e30",
        ),
        (
            "[materials.m]\ntype = \"conductor\"\npreset = \"brass\"",
            "preset \"brass\" is unknown",
        ),
        (
            "[materials.m]\ntype = \"conductor\"\neta = [0.0, 1.0, 1.0]\nk = 1.0",
            "material \"m\": eta must be > 0",
        ),
        (
            "[materials.m]\ntype = \"conductor\"\neta = 1.0\nk = 1e80",
            "material \"m\": k must be at most 1e6 per channel",
        ),
        (
            "[materials.m]\ntype = \"mirror\"\nreflectance = 2.0",
            "reflectance must be in [0, 1]",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 2.0]\ndirection = [0.0, 0.0, -1.0]\ncone = 100.0\nintensity = 1.0",
            "light 1 (spot): cone must be in (0, 90]",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 2.0]\ndirection = [0.0, 0.0, -1.0]\ncone = 10.0\nfalloff = 20.0\nintensity = 1.0",
            "falloff must be in [0, cone]",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 2.0]\ndirection = [0.0, 0.0, -1.0]\nlook_at = [0.0, 0.0, 0.0]\ncone = 10.0\nintensity = 1.0",
            "give direction or look_at, not both",
        ),
        (
            "[[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\nirradiance = 1.0\nbeam_center = [0.0, 0.0, 1.0]",
            "missing field beam_radius",
        ),
        (
            "[[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, 0.0]\nirradiance = 1.0",
            "light 1 (directional): direction must be a non-zero vector",
        ),
        (
            "[[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\nirradiance = 1.0\nbeam_center = [0.0, 0.0, 1.0]\nbeam_radius = 1e-35",
            "light 1 (directional): beam_radius must be at least 1e-30",
        ),
        (
            "[[lights]]\ntype = \"quad\"\ncenter = [0.0, 0.0, 2.0]\nu = [1.0, 0.0, 0.0]\nv = [2.0, 0.0, 0.0]\nradiance = 1.0",
            "light 1 (quad): v must not be parallel to u",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, 2.0]\nlook_at = [0.0, 0.0, 1e31]\ncone = 10.0\nintensity = 1.0",
            "light 1 (spot): look_at must have coordinates of magnitude at most 1e30",
        ),
        ("[extra]\nx = 1", "unknown field extra"),
    ];
    for (extra, want) in cases {
        let e = err_append(extra);
        assert!(e.starts_with("bad.toml:"), "{e}");
        assert!(e.contains(want), "{extra}: {e}");
        // the reported line lies inside the appended table
        let line: usize = e.split(':').nth(1).unwrap().parse().unwrap();
        let first = BASE.lines().count() + 2;
        assert!(
            line >= first && line < first + extra.lines().count(),
            "{e}: line {line}, table from {first}"
        );
    }
}

/// A spot light aimed by `look_at` from one end of the coordinate range to the other is
/// accepted: only the direction is kept (their difference, 1.8e30, is no coordinate).
#[test]
fn a_spot_light_may_look_across_the_whole_range() {
    let text = format!(
        "{BASE}\n[[lights]]\ntype = \"spot\"\nposition = [0.0, 0.0, -9e29]\n\
         look_at = [0.0, 0.0, 9e29]\ncone = 10.0\nintensity = 1.0"
    );
    parse(&text).unwrap();
}

/// An unreadable scene file is named without a line number (there is no line 0).
#[test]
fn an_unreadable_scene_file_is_named_without_a_line() {
    let e = Scene::from_file(format!("{DIR}/scenes/missing.toml")).unwrap_err();
    assert!(matches!(e, SppmError::Unreadable { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.ends_with("missing.toml: cannot read the scene: No such file or directory (os error 2)"),
        "{m}"
    );
    let e = Scene::from_file(format!("{DIR}/scenes"))
        .unwrap_err()
        .to_string();
    assert!(
        !e.contains(":0:") && e.contains("cannot read the scene"),
        "{e}"
    );
}

#[test]
fn syntax_errors_and_missing_tables() {
    let e = err_with("fov = 40.0", "fov = = 40.0");
    assert!(
        e.starts_with(&format!(
            "bad.toml:{}: TOML syntax",
            line_of(BASE, "fov = 40.0")
        )),
        "{e}"
    );
    let no_lights: String = BASE.split("[[lights]]").next().unwrap().to_string();
    assert!(
        parse(&no_lights)
            .unwrap_err()
            .to_string()
            .contains("no [[lights]]")
    );
    let no_camera = BASE.replace("[camera]", "[kamera]");
    assert!(
        parse(&no_camera)
            .unwrap_err()
            .to_string()
            .contains("missing table [camera]")
    );
    let e = Scene::from_file(format!("{DIR}/scenes/none.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("none.toml") && e.contains("cannot read"), "{e}");
    let e = Scene::builtin("teapot").unwrap_err().to_string();
    assert!(e.contains("teapot") && e.contains("ring"), "{e}");
}

/// A broken mesh file: the message names the scene line, the mesh file and its own line.
#[test]
fn broken_mesh_names_both_files() {
    let dir = std::env::temp_dir().join(format!("caustic-sppm-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("bad.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n",
    )
    .unwrap();
    let text =
        format!("{BASE}\n[[objects]]\ntype = \"mesh\"\nfile = \"bad.ply\"\nmaterial = \"glass\"\n");
    let e = Scene::from_toml_str(&text, "bad.toml", &dir)
        .unwrap_err()
        .to_string();
    let line = line_of(&text, "bad.ply");
    assert_eq!(
        e,
        format!("bad.toml:{line}: object 2 (mesh): file \"bad.ply\": line 11: bad number \"x\"")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The shipped scene files load, and each built-in scene's file renders like the built-in.
#[test]
fn shipped_scenes_load_and_match_the_builtins() {
    for f in ["ring", "sphere", "glass", "prism"] {
        let s =
            Scene::from_file(format!("{DIR}/scenes/{f}.toml")).unwrap_or_else(|e| panic!("{e}"));
        assert!(!s.objects().is_empty());
    }
    let opts = RenderOptions::new()
        .size(24, 24)
        .iterations(1)
        .photons(5_000);
    for name in BUILTIN_SCENES {
        let b = Scene::builtin(name).unwrap();
        let f = Scene::from_file(format!("{DIR}/scenes/{name}.toml")).unwrap();
        assert_eq!(b.render_options(), f.render_options(), "{name}");
        let ib = &render(&b, &opts, &mut NoEdit, &mut |_| {}).unwrap().frames[0];
        let iff = &render(&f, &opts, &mut NoEdit, &mut |_| {}).unwrap().frames[0];
        let diff: f64 = ib
            .pixels
            .iter()
            .zip(&iff.pixels)
            .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs() as f64).sum::<f64>())
            .sum();
        let total: f64 = ib
            .pixels
            .iter()
            .map(|a| a.iter().map(|v| *v as f64).sum::<f64>())
            .sum();
        assert!(diff <= 1e-6 * total, "{name}: {diff} of {total}");
        assert!(Scene::load(name).is_ok());
    }
}

/// Brute-force Möller–Trumbore over every triangle: the oracle of the BVH.
fn brute_force(m: &TriangleMesh, o: [f64; 3], d: [f64; 3]) -> Option<f64> {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut best: Option<f64> = None;
    for t in m.indices() {
        let [a, b, c] = t.map(|i| m.positions()[i as usize]);
        let (e1, e2) = (sub(b, a), sub(c, a));
        let p = cross(d, e2);
        let det = dot(e1, p);
        if det.abs() < 1e-300 {
            continue;
        }
        let tv = sub(o, a);
        let u = dot(tv, p) / det;
        let q = cross(tv, e1);
        let v = dot(d, q) / det;
        let tt = dot(e2, q) / det;
        if (0.0..=1.0).contains(&u)
            && v >= 0.0
            && u + v <= 1.0
            && tt > 0.0
            && best.is_none_or(|bb| tt < bb)
        {
            best = Some(tt);
        }
    }
    best
}

#[test]
fn obj_and_ply_meshes_load_and_agree_with_brute_force() {
    let obj = TriangleMesh::load(format!("{DIR}/scenes/meshes/prism.obj")).unwrap();
    let ply = TriangleMesh::load(format!("{DIR}/scenes/meshes/prism.ply")).unwrap();
    assert_eq!(obj.indices().len(), 8);
    assert_eq!(
        ply.indices().len(),
        8,
        "two triangles and three quads fanned"
    );
    assert_eq!(obj.bounds(), ply.bounds());
    // a denser mesh for the BVH: a revolved vase
    let profile: Vec<[f64; 2]> = (0..=40)
        .map(|i| {
            let z = i as f64 / 40.0;
            [0.3 + 0.15 * (6.0 * z).sin(), z]
        })
        .collect();
    let vase = TriangleMesh::revolve(&profile, 64).unwrap();
    for (m, scale) in [(&obj, 1.0), (&ply, 1.0), (&vase, 0.5)] {
        for k in 0..2000 {
            let a = k as f64 * 0.7548;
            let o = [2.0 * a.cos(), 2.0 * a.sin(), 0.5 + 1.5 * (1.3 * a).sin()];
            let t = [
                scale * 0.4 * (2.1 * a).cos(),
                scale * 0.4 * (1.7 * a).sin(),
                0.45 + 0.4 * (0.9 * a).cos(),
            ];
            let l = ((t[0] - o[0]).powi(2) + (t[1] - o[1]).powi(2) + (t[2] - o[2]).powi(2)).sqrt();
            let d = [(t[0] - o[0]) / l, (t[1] - o[1]) / l, (t[2] - o[2]) / l];
            let got = m.cast(o, d, 0.0).map(|h| h.t);
            let want = brute_force(m, o, d);
            match (got, want) {
                (Some(g), Some(w)) => assert!((g - w).abs() < 1e-9, "{g} {w}"),
                (None, None) => {}
                other => panic!("ray {k}: {other:?}"),
            }
        }
    }
    // missing and unparsable files are typed errors naming the file
    let e = TriangleMesh::load(format!("{DIR}/scenes/meshes/none.obj")).unwrap_err();
    assert!(
        matches!(e, SppmError::Mesh { .. }) && e.to_string().contains("none.obj"),
        "{e}"
    );
}

/// The scene is a RayCast for back projection: nearest hit over all objects.
#[test]
fn scene_is_a_raycast() {
    let s = Scene::builtin("sphere").unwrap();
    let h = s.cast([0.0, 0.0, 3.0], [0.0, 0.0, -1.0], 0.0).unwrap();
    assert!((h.point[2] - 1.0).abs() < 1e-12 && (h.normal[2] - 1.0).abs() < 1e-12);
    let h = s.cast([1.0, 1.0, 3.0], [0.0, 0.0, -1.0], 0.0).unwrap();
    assert!(h.point[2].abs() < 1e-12);
    assert!(s.cast([0.0, 0.0, 3.0], [0.0, 0.0, 1.0], 0.0).is_none());
    let dynamic: &dyn RayCast = &s;
    assert!(
        dynamic
            .cast([0.0, 0.0, 3.0], [0.0, 0.0, -1.0], 2.5)
            .is_some()
    );
}

/// From inside the tumbler (where ō of its caustic lies), rays down through its thick bottom
/// reach the table under it, in the built-in scene and in its file: the glass stands just
/// above the table's plane. (Standing in that plane, base and table coincided, and rays that
/// met the base first skipped the table: 1383 of 12,346 photons dropped in the blend test.)
#[test]
fn the_table_under_the_tumbler_is_a_receiver() {
    let file = Scene::from_file(format!("{DIR}/scenes/glass.toml")).unwrap();
    for scene in [Scene::builtin("glass").unwrap(), file] {
        let from = [0.1, 0.03, 0.36];
        // points on the table under the bottom (the glass's outer radius is 0.35)
        let under = (0..10).flat_map(|r| {
            (0..12).map(move |a| {
                let (rho, phi) = (0.03 * r as f64, std::f64::consts::TAU * a as f64 / 12.0);
                [rho * phi.cos(), rho * phi.sin()]
            })
        });
        for [x, y] in under {
            let d = [x - from[0], y - from[1], -from[2]];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|c| c / n);
            let hit = scene.receivers().cast(from, d, 1e-9);
            let h = hit.unwrap_or_else(|| panic!("({x}, {y}) under the glass: missed"));
            assert!(h.point[2].abs() < 1e-9, "({x}, {y}): {h:?}");
            assert!((h.point[0] - x).abs() < 1e-9 && (h.point[1] - y).abs() < 1e-9);
        }
    }
}

#[test]
fn receivers_pass_through_specular_objects() {
    use caustic_project::RayCast;
    let scene = Scene::builtin("sphere").unwrap();
    // from above the glass ball, straight down: the scene stops on the ball's top (z = 1),
    // its receivers on the table beneath (z = 0)
    let ball = scene.cast([0.0, 0.0, 2.0], [0.0, 0.0, -1.0], 1e-9).unwrap();
    assert!((ball.point[2] - 1.0).abs() < 1e-9, "{ball:?}");
    let table = scene
        .receivers()
        .cast([0.0, 0.0, 2.0], [0.0, 0.0, -1.0], 1e-9)
        .unwrap();
    assert!(table.point[2].abs() < 1e-9, "{table:?}");
    assert!((table.t - 2.0).abs() < 1e-9);
    // from inside the ball (where ō of its caustic lies), the same
    let inside = scene
        .receivers()
        .cast([0.1, 0.0, 0.3], [0.0, 0.0, -1.0], 1e-9)
        .unwrap();
    assert!(inside.point[2].abs() < 1e-9, "{inside:?}");
    // and a ray that leaves through the glass into the void hits nothing
    assert!(
        scene
            .receivers()
            .cast([0.0, 0.0, 0.5], [0.0, 0.0, 1.0], 1e-9)
            .is_none()
    );
}

/// Coinciding surfaces are reported: a glass standing exactly on the table (the shipped
/// `glass` scene as it was), a mirror or a glass ring lying exactly on it; not an opaque
/// copper ring standing on it, nor anything lifted off the table, nor the shipped scenes.
#[test]
fn coincident_surfaces_are_reported() {
    for name in BUILTIN_SCENES {
        let s = Scene::builtin(name).unwrap();
        assert_eq!(s.coincident_surfaces(), Vec::<String>::new(), "{name}");
    }
    for f in ["ring", "sphere", "glass", "prism"] {
        let s = Scene::from_file(format!("{DIR}/scenes/{f}.toml")).unwrap();
        assert_eq!(s.coincident_surfaces(), Vec::<String>::new(), "{f}");
    }
    let glass = std::fs::read_to_string(format!("{DIR}/scenes/glass.toml")).unwrap();
    let lifted = "base = [0.0, 0.0, 0.001]";
    assert_eq!(glass.matches(lifted).count(), 1);
    let on_table = parse(&glass.replace(lifted, "base = [0.0, 0.0, 0.0]")).unwrap();
    let w = on_table.coincident_surfaces();
    assert_eq!(w.len(), 1, "{w:?}");
    for part in [
        "object 1 (tumbler \"tumbler\")",
        "object 0 (quad \"table\")",
        "0.001",
    ] {
        assert!(w[0].contains(part), "{part}: {}", w[0]);
    }
    let extra = |z: f64, what: &str| {
        let obj = match what {
            "mirror" => format!(
                "[materials.mirror]\ntype = \"conductor\"\npreset = \"silver\"\n\n[[objects]]\n\
                 type = \"disk\"\ncenter = [0.5, 0.5, {z}]\nnormal = [0.0, 0.0, 1.0]\n\
                 radius = 0.3\nmaterial = \"mirror\""
            ),
            ring => format!(
                "[materials.copper]\ntype = \"conductor\"\npreset = \"copper\"\n\n[[objects]]\n\
                 type = \"ring\"\nbase = [0.5, 0.5, {z}]\naxis = [0.0, 0.0, 1.0]\n\
                 inner_radius = 0.3\nouter_radius = 0.35\nheight = 0.2\nmaterial = \"{ring}\""
            ),
        };
        parse(&format!("{BASE}\n{obj}"))
            .unwrap()
            .coincident_surfaces()
            .len()
    };
    assert_eq!(extra(0.0, "mirror"), 1);
    assert_eq!(extra(0.0, "glass"), 1);
    assert_eq!(extra(0.0, "copper"), 0);
    assert_eq!(extra(1e-3, "mirror"), 0);
    assert_eq!(extra(1e-3, "glass"), 0);
}

/// The full scene of the crate docs parses (every object and light kind in it), renders,
/// and has no coinciding surfaces: its revolution and mesh once stood exactly on the table
/// and drew two warnings.
#[test]
fn the_documented_example_scene_parses_without_warnings() {
    let docs = include_str!("../src/lib.rs");
    let start = docs.find("//! ```toml\n").expect("a TOML example") + "//! ```toml\n".len();
    let len = docs[start..].find("//! ```\n").expect("its end");
    let text: String = docs[start..start + len]
        .lines()
        .map(|l| {
            l.strip_prefix("//!")
                .unwrap_or(l)
                .strip_prefix(' ')
                .unwrap_or("")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    // its mesh path is relative to the shipped scenes
    let s = Scene::from_toml_str(&text, "example.toml", format!("{DIR}/scenes"))
        .unwrap_or_else(|e| panic!("{e}"));
    let kinds: Vec<&str> = s.objects().iter().map(|o| o.shape.kind()).collect();
    assert_eq!(
        kinds,
        [
            "quad",
            "plane",
            "sphere",
            "ring",
            "cylinder",
            "disk",
            "tumbler",
            "revolution",
            "mesh"
        ]
    );
    assert_eq!(s.lights().len(), 4);
    assert_eq!(s.coincident_surfaces(), Vec::<String>::new());
    // a revolution standing on the table is named as one, not as a mesh
    let on_table = text.replace("base = [-1.0, 1.0, 0.001]", "base = [-1.0, 1.0, 0.0]");
    let w = Scene::from_toml_str(&on_table, "example.toml", format!("{DIR}/scenes"))
        .unwrap()
        .coincident_surfaces();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("object 7 (revolution \"object 7\")"),
        "{}",
        w[0]
    );
    let opts = RenderOptions::new()
        .size(16, 12)
        .iterations(1)
        .photons(2_000);
    let img = &render(&s, &opts, &mut NoEdit, &mut |_| {}).unwrap().frames[0];
    assert!(img.mean()[0] > 0.0);
}
