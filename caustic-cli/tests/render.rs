//! `caustic render` end to end: outputs, t = 0 equals the unedited render, bad scenes.

mod common;
use common::*;

use std::path::Path;

const SMALL: [&str; 6] = ["--size", "48x36", "--iterations", "2", "--photons", "20000"];

#[test]
fn blended_render_writes_frames_and_t0_equals_the_plain_render() {
    let d = tempdir("render", "blend");
    let mut plain = vec![
        "render",
        "--scene",
        "builtin:ring",
        "--out",
        "plain",
        "--json",
    ];
    plain.extend(SMALL);
    let p = caustic(&plain, &d);
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    let mut blended = vec![
        "render",
        "--scene",
        "builtin:ring",
        "--target",
        "shape:heart",
        "--target-scale",
        "0.4",
        "--frames",
        "3",
        "--subset",
        "60",
        "--out",
        "blend",
        "--json",
    ];
    blended.extend(SMALL);
    let b = caustic(&blended, &d);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let v: serde_json::Value = serde_json::from_slice(&b.stdout).unwrap();
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    for f in frames {
        for key in [
            "photons_emitted",
            "caustic_photons",
            "seconds_tracing",
            "seconds_editing",
            "seconds_splatting",
            "photons_per_second",
        ] {
            assert!(f.get(key).is_some(), "missing {key}");
        }
    }
    assert_eq!(v["blended_caustics"].as_array().unwrap().len(), 1);
    for k in 0..3 {
        for ext in ["png", "exr"] {
            assert!(d.join(format!("blend/frame_{k:03}.{ext}")).exists());
        }
    }
    assert!(d.join("blend/animation.gif").exists());
    // t = 0: the editor leaves every photon as traced, so the frame is the plain render
    let a = std::fs::read(d.join("plain/frame_000.exr")).unwrap();
    let z = std::fs::read(d.join("blend/frame_000.exr")).unwrap();
    assert_eq!(a, z, "t = 0 differs from the unedited render");
    // t = 1 differs (the caustic became a heart)
    let one = std::fs::read(d.join("blend/frame_002.exr")).unwrap();
    assert_ne!(a, one);
    // same seed, same bytes
    let again = caustic(
        &blended
            .iter()
            .map(|s| if *s == "blend" { "again" } else { s })
            .collect::<Vec<_>>(),
        &d,
    );
    assert!(again.status.success());
    assert_eq!(
        std::fs::read(d.join("again/frame_002.exr")).unwrap(),
        one,
        "the same seed gave different bytes"
    );
}

fn fails(d: &Path, args: &[&str], names: &str) {
    let out = caustic(args, d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(
        err.contains(names),
        "{args:?}: '{err}' does not name '{names}'"
    );
    assert!(!d.join("out").exists(), "{args:?} wrote output");
}

#[test]
fn bad_scenes_and_targets_are_one_line() {
    let d = tempdir("render", "bad");
    std::fs::write(
        d.join("bad.toml"),
        "[camera]\nposition = [0.0, -3.0, 2.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n\n[materials.glass]\ntype = \"dielectric\"\nior = -1.5\n",
    )
    .unwrap();
    std::fs::write(d.join("junk.png"), b"nope").unwrap();
    let r = |scene: &str, extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["render", "--scene", scene, "--out", "out"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        v.extend(SMALL.iter().map(|s| s.to_string()));
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |a: Vec<String>, names: &str| {
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        fails(&d, &refs, names);
    };
    run(r("bad.toml", &[]), "bad.toml:8");
    run(r("missing.toml", &[]), "missing.toml");
    run(r("builtin:teapot", &[]), "teapot");
    run(r("builtin:ring", &["--target", "junk.png"]), "junk.png");
    run(r("builtin:ring", &["--target", "shape:blob"]), "blob");
    run(
        r(
            "builtin:ring",
            &["--target", "shape:heart", "--target-scale", "0"],
        ),
        "--target-scale",
    );
    run(r("builtin:ring", &["--size", "10"]), "--size");
}

/// A glass standing exactly on the table renders, with one warning line naming the file,
/// both objects and the fix; the shipped scene (lifted off the table) warns about nothing.
#[test]
fn coinciding_surfaces_are_warned_about() {
    let d = tempdir("render", "coincide");
    let shipped = format!(
        "{}/../caustic-sppm/scenes/glass.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&shipped).unwrap();
    let on_table = text.replace("base = [0.0, 0.0, 0.001]", "base = [0.0, 0.0, 0.0]");
    assert_ne!(on_table, text);
    std::fs::write(d.join("on_table.toml"), on_table).unwrap();
    for (scene, warnings) in [("on_table.toml", 1), (shipped.as_str(), 0)] {
        let mut args = vec!["render", "--scene", scene, "--out", "out"];
        args.extend(["--size", "24x24", "--iterations", "1", "--photons", "2000"]);
        let out = caustic(&args, &d);
        assert!(out.status.success(), "{scene}");
        let err = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
        assert_eq!(lines.len(), warnings, "{scene}: {err}");
        for l in lines {
            assert!(l.starts_with("caustic: warning: on_table.toml: "), "{l}");
            assert!(l.contains("\"tumbler\"") && l.contains("\"table\"") && l.contains("0.001"));
        }
    }
}
