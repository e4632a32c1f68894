//! The CLI audit's findings on `blend`, `render` and `demo` (D6–D8, D10–D12): output folders
//! written all or nothing, without stale frames of an earlier run; bad counts, exposures and
//! scales rejected; errors that name the input they are about, in short numbers.

mod common;
use common::*;

use std::path::Path;
use std::process::Output;

use common::write_points_with as write_points;
/// A failed run with exactly one line on stderr; returns it.
fn one_line_failure(out: &Output, what: &str) -> String {
    let err = stderr(out);
    assert!(!out.status.success(), "{what}: succeeded\n{err}");
    assert_eq!(out.status.code(), Some(1), "{what}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    err.trim_end().to_string()
}

/// The sorted names in a folder.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A folder with a 300-photon arc `c.npy` and a drawn letter `s.png`.
fn blend_dir(name: &str) -> std::path::PathBuf {
    let d = tempdir("audit_out", name);
    write_points(&d.join("c.npy"), &c_shape(300), None);
    let t = caustic(
        &["target", "--text", "S", "--size", "48x48", "--out", "s.png"],
        &d,
    );
    assert!(t.status.success(), "{}", stderr(&t));
    d
}

fn blend(d: &Path, frames: &str, out: &str) -> Output {
    caustic(
        &[
            "blend", "--source", "c.npy", "--target", "s.png", "--subset", "40", "--size", "24x24",
            "--frames", frames, "--out", out,
        ],
        d,
    )
}

/// A quick unedited render of the copper ring.
fn render(d: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        "--scene",
        "builtin:ring",
        "--size",
        "16x16",
        "--photons",
        "2000",
        "--iterations",
        "1",
    ];
    args.extend_from_slice(extra);
    caustic(&args, d)
}

/// No staging folder (`.caustic-partial-…`) is left in `d` or in its subfolders.
fn no_staging_left(d: &Path) {
    let mut left: Vec<String> = names(d)
        .into_iter()
        .filter(|n| n.contains("caustic-partial"))
        .collect();
    for n in names(d) {
        if d.join(&n).is_dir() {
            left.extend(
                names(&d.join(&n))
                    .into_iter()
                    .filter(|m| m.contains("caustic-partial")),
            );
        }
    }
    assert!(left.is_empty(), "staging folders left: {left:?}");
}

#[test]
fn blend_that_fails_midway_writes_no_frame() {
    let d = blend_dir("blend_partial");
    std::fs::create_dir_all(d.join("b/frame_001.png")).unwrap();
    let out = blend(&d, "3", "b");
    let err = one_line_failure(&out, "blocked frame_001.png");
    assert!(err.contains("b/frame_001.png"), "{err}");
    assert_eq!(err.matches("frame_001.png").count(), 1, "path twice: {err}");
    assert!(!err.contains("b: b/"), "{err}");
    // nothing of the failed run: only the blocking folder
    assert_eq!(names(&d.join("b")), ["frame_001.png"]);
    no_staging_left(&d);
}

#[test]
fn blend_into_a_used_folder_replaces_the_earlier_run() {
    let d = blend_dir("blend_stale");
    let first = blend(&d, "5", "b");
    assert!(first.status.success(), "{}", stderr(&first));
    assert!(d.join("b/frame_004.npy").exists());
    // files that are not blend's outputs stay
    std::fs::write(d.join("b/notes.txt"), "mine").unwrap();
    std::fs::write(d.join("b/frame_007.exr"), "render's name, not blend's").unwrap();
    std::fs::create_dir(d.join("b/frame_009.png")).unwrap();
    // the staging folder of a killed run (no process has this id: above Linux's pid_max)
    std::fs::create_dir_all(d.join("b/.caustic-partial-999999999-0")).unwrap();
    std::fs::write(d.join("b/.caustic-partial-999999999-0/frame_000.png"), "x").unwrap();
    // names like ours but not ours (we write exactly three digits)
    std::fs::write(d.join("b/frame_0001.png"), "mine").unwrap();
    std::fs::write(d.join("b/frame_1234.npy"), "mine").unwrap();
    let second = blend(&d, "2", "b");
    assert!(second.status.success(), "{}", stderr(&second));
    assert_eq!(
        names(&d.join("b")),
        [
            "animation.gif",
            "frame_000.npy",
            "frame_000.png",
            "frame_0001.png",
            "frame_001.npy",
            "frame_001.png",
            "frame_007.exr",
            "frame_009.png",
            "frame_1234.npy",
            "notes.txt",
        ]
    );
    no_staging_left(&d);
    // a run that fails after its output folder was made leaves no folder behind
    write_points(&d.join("same.npy"), &[[1.0, 1.0]; 50], None);
    let out = caustic(
        &[
            "blend", "--source", "same.npy", "--target", "s.png", "--size", "24x24", "--out",
            "fresh",
        ],
        &d,
    );
    one_line_failure(&out, "coincident source");
    assert!(!d.join("fresh").exists());
}

#[test]
fn render_that_fails_midway_writes_no_frame() {
    let d = tempdir("audit_out", "render_partial");
    std::fs::create_dir_all(d.join("r/frame_001.exr")).unwrap();
    let out = render(&d, &["--frames", "3", "--out", "r"]);
    let err = one_line_failure(&out, "blocked frame_001.exr");
    assert!(err.contains("r/frame_001.exr"), "{err}");
    assert_eq!(err.matches("frame_001.exr").count(), 1, "path twice: {err}");
    assert_eq!(names(&d.join("r")), ["frame_001.exr"]);
    no_staging_left(&d);
}

#[test]
fn render_into_a_used_folder_replaces_the_earlier_run() {
    let d = tempdir("audit_out", "render_stale");
    let first = render(&d, &["--frames", "3", "--out", "r"]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert!(d.join("r/animation.gif").exists());
    std::fs::write(d.join("r/frame_000.npy"), "blend's name, not render's").unwrap();
    let second = render(&d, &["--out", "r"]);
    assert!(second.status.success(), "{}", stderr(&second));
    // one frame, no GIF (the 3-frame one would not match it), blend's file kept
    assert_eq!(
        names(&d.join("r")),
        ["frame_000.exr", "frame_000.npy", "frame_000.png"]
    );
    no_staging_left(&d);
}

#[test]
fn render_rejects_no_photons_and_bad_exposures() {
    let d = tempdir("audit_out", "render_values");
    let err = one_line_failure(
        &caustic(
            &[
                "render",
                "--scene",
                "builtin:ring",
                "--size",
                "16x16",
                "--photons",
                "0",
                "--out",
                "r",
            ],
            &d,
        ),
        "photons 0",
    );
    assert!(err.contains("--photons 0"), "{err}");
    std::fs::write(
        d.join("ph0.toml"),
        "[camera]\nposition = [0, -4, 2]\nlook_at = [0, 0, 0]\nfov = 40\n\n[render]\nwidth = 16\nheight = 16\nphotons = 0\n",
    )
    .unwrap();
    let err = one_line_failure(
        &caustic(&["render", "--scene", "ph0.toml", "--out", "r"], &d),
        "scene photons = 0",
    );
    assert!(
        err.contains("ph0.toml:9:") && err.contains("photons must be >= 1"),
        "{err}"
    );
    for e in ["nan", "inf", "-inf", "1e300", "64.5", "-100"] {
        let err = one_line_failure(&render(&d, &["--exposure", e, "--out", "r"]), e);
        assert!(
            err.contains("--exposure") && err.contains("[-64, 64]"),
            "{err}"
        );
        assert!(err.len() < 80, "{err}");
    }
    assert!(!d.join("r").exists());
    // a small negative exposure in exponent form is valid
    let ok = render(&d, &["--exposure", "-1e-3", "--out", "r"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    assert!(d.join("r/frame_000.png").exists());
}

#[test]
fn frame_counts_are_bounded() {
    let d = blend_dir("frame_caps");
    let err = one_line_failure(&blend(&d, "1000000", "b"), "blend 1e6 frames");
    assert!(
        err.contains("--frames: 1000000 frames") && err.contains("1000"),
        "{err}"
    );
    let err = one_line_failure(
        &render(&d, &["--frames", "5000", "--out", "r"]),
        "render 5000 frames",
    );
    assert!(err.contains("--frames: 5000 frames"), "{err}");
    let err = one_line_failure(
        &caustic(
            &[
                "render",
                "--scene",
                "builtin:ring",
                "--size",
                "16384x16384",
                "--frames",
                "2",
                "--out",
                "r",
            ],
            &d,
        ),
        "render 2 frames of 16384²",
    );
    assert!(err.contains("2 frames of 16384x16384"), "{err}");
    // the default five frames count too
    let err = one_line_failure(
        &caustic(
            &[
                "blend",
                "--source",
                "c.npy",
                "--target",
                "s.png",
                "--size",
                "16384x16384",
                "--out",
                "b",
            ],
            &d,
        ),
        "blend 5 frames of 16384²",
    );
    assert!(err.contains("5 frames of 16384x16384"), "{err}");
    assert!(!d.join("b").exists() && !d.join("r").exists());
}

#[test]
fn blend_names_the_source_file_and_the_real_cause() {
    let d = blend_dir("blame");
    let arc = c_shape(300);
    write_points(&d.join("allsame.npy"), &vec![[1.0, 1.0]; 50], None);
    let tiny: Vec<[f64; 2]> = arc.iter().map(|p| [p[0] * 1e-300, p[1] * 1e-300]).collect();
    write_points(&d.join("tiny.npy"), &tiny, None);
    let mut big = arc.clone();
    big[5] = [1e308, -1e308];
    write_points(&d.join("big308.npy"), &big, None);
    let line: Vec<[f64; 2]> = (0..100)
        .map(|i| [i as f64 * 0.01, 0.5 * i as f64 * 0.01 + 0.1])
        .collect();
    write_points(&d.join("collinear.npy"), &line, None);
    let mut flux = vec![1.0; 300];
    flux[2] = -1.0;
    write_points(&d.join("negw.npy"), &arc, Some(&flux));
    let run = |src: &str, tgt: &str| {
        caustic(
            &[
                "blend", "--source", src, "--target", tgt, "--size", "24x24", "--frames", "2",
                "--out", "b",
            ],
            &d,
        )
    };
    let cases = [
        ("allsame.npy", "s.png", "allsame.npy: ", "coincide"),
        ("tiny.npy", "s.png", "tiny.npy: ", "underflow"),
        ("big308.npy", "s.png", "big308.npy: ", "overflow"),
        ("collinear.npy", "s.png", "collinear.npy: ", "one line"),
        ("negw.npy", "s.png", "negw.npy: ", "flux -1"),
        // the same problems in a point target name the target
        ("c.npy", "big308.npy", "big308.npy: ", "overflow"),
        ("c.npy", "allsame.npy", "allsame.npy: ", "coincide"),
    ];
    for (src, tgt, file, cause) in cases {
        let err = one_line_failure(&run(src, tgt), src);
        assert!(
            err.starts_with(&format!("caustic: {file}")),
            "{src} → {tgt}: {err}"
        );
        assert!(err.contains(cause), "{src} → {tgt}: {err}");
        assert!(!err.contains("iteration photons"), "{err}");
        assert!(!err.contains("centers"), "{err}");
        assert!(err.len() < 200, "{err}");
    }
    assert!(!d.join("b").exists());
}

#[test]
fn numeric_flags_reach_their_range_checks_and_print_short_numbers() {
    let d = blend_dir("flags");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "blend", "--source", "c.npy", "--target", "s.png", "--size", "24x24", "--out", "b",
        ];
        a.extend_from_slice(extra);
        caustic(&a, &d)
    };
    let cases: [(&[&str], &str); 7] = [
        (&["--w", "1e300"], "--w 1e300 is outside [0, 1]"),
        (&["--beta", "1e300"], "--beta 1e300 is outside [0, 1]"),
        (&["--beta", "-1e-5"], "--beta -1e-5 is outside [0, 1]"),
        (&["--times", "-0.1,1"], "--times: -0.1 is outside [0, 1]"),
        (&["--times", "0,1e300"], "--times: 1e300 is outside [0, 1]"),
        (&["--frames", "-1"], "--frames"),
        (&["--seed", "-1"], "--seed"),
    ];
    for (extra, want) in cases {
        let out = run(extra);
        let err = stderr(&out);
        assert!(!out.status.success(), "{extra:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!err.contains("unexpected argument"), "{extra:?}: {err}");
        assert!(err.len() < 160, "{extra:?}: {err}");
    }
    let r = |extra: &[&str]| {
        let mut a = vec!["--target", "shape:heart", "--frames", "2", "--out", "r"];
        a.extend_from_slice(extra);
        render(&d, &a)
    };
    for (v, want) in [
        ("1e300", "--target-scale 1e300 is outside"),
        ("1e-300", "--target-scale 1e-300 is outside"),
        ("-1", "--target-scale -1 is outside"),
    ] {
        let err = one_line_failure(&r(&["--target-scale", v]), v);
        assert!(err.contains(want), "{err}");
        assert!(!err.contains("Affine2"), "{err}");
    }
    let err = one_line_failure(&r(&["--w", "-1e300"]), "--w");
    assert!(err.contains("--w -1e300 is outside"), "{err}");
}

#[test]
fn scene_file_problems_name_the_file_without_line_zero() {
    let d = tempdir("audit_out", "scenes");
    let err = one_line_failure(
        &caustic(&["render", "--scene", "missing.toml", "--out", "r"], &d),
        "missing scene",
    );
    assert!(
        err.starts_with("caustic: missing.toml: cannot read"),
        "{err}"
    );
    assert!(!err.contains(":0:"), "{err}");
    let err = one_line_failure(
        &caustic(&["render", "--scene", "", "--out", "r"], &d),
        "empty --scene",
    );
    assert!(err.contains("--scene") && !err.contains(":0:"), "{err}");
    std::fs::write(
        d.join("bigint.toml"),
        "[camera]\nposition = [0, -4, 99999999999999999999]\nlook_at = [0, 0, 0]\nfov = 40\n",
    )
    .unwrap();
    let err = one_line_failure(
        &caustic(&["render", "--scene", "bigint.toml", "--out", "r"], &d),
        "big integer",
    );
    assert!(
        err.contains("bigint.toml:2:") && err.contains("out of range"),
        "{err}"
    );
    assert!(!err.contains("not integer"), "{err}");
    assert!(!d.join("r").exists());
}

#[test]
fn empty_scenes_and_unused_targets_are_warned_about() {
    let d = tempdir("audit_out", "warnings");
    std::fs::write(
        d.join("empty.toml"),
        "[camera]\nposition = [0, -4, 2]\nlook_at = [0, 0, 0]\nfov = 40\n\n[render]\nwidth = 8\nheight = 8\nphotons = 100\niterations = 1\n\n[[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nirradiance = 1.0\n",
    )
    .unwrap();
    let out = caustic(&["render", "--scene", "empty.toml", "--out", "r"], &d);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.lines()
            .any(|l| l.starts_with("caustic: warning: empty.toml:") && l.contains("no objects")),
        "{err}"
    );
    let out = caustic(
        &[
            "render",
            "--scene",
            "builtin:ring",
            "--size",
            "16x16",
            "--photons",
            "6000",
            "--iterations",
            "1",
            "--target",
            "shape:heart",
            "--target",
            "shape:star",
            "--frames",
            "2",
            "--out",
            "r2",
        ],
        &d,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.lines()
            .any(|l| l.contains("warning: --target shape:star") && l.contains("not used")),
        "{err}"
    );
    assert!(!err.contains("--target shape:heart"), "{err}");
}

/// A point-set blend works at every scale the up-front checks accept, with the same
/// structure metrics: spade's coordinate range (about 1e-43 to 1e75) and the squares of
/// second moments in the 3σ alignment (overflowing above ~1e77) once broke it.
#[test]
fn point_set_blends_do_not_depend_on_the_scale() {
    let d = blend_dir("scales");
    let arc = c_shape(120);
    let other: Vec<[f64; 2]> = c_shape(120).iter().map(|p| [p[1], -p[0]]).collect();
    let metrics = |s: f64| {
        let (a, b) = (format!("a_{s:e}.npy"), format!("b_{s:e}.npy"));
        let scaled = |v: &[[f64; 2]]| v.iter().map(|p| [p[0] * s, p[1] * s]).collect::<Vec<_>>();
        write_points(&d.join(&a), &scaled(&arc), None);
        write_points(&d.join(&b), &scaled(&other), None);
        let out = caustic(
            &[
                "blend", "--source", &a, "--target", &b, "--subset", "30", "--size", "24x24",
                "--times", "0.5", "--out", "o", "--json",
            ],
            &d,
        );
        assert!(out.status.success(), "scale {s:e}: {}", stderr(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let f = &v["frames"][0];
        (
            f["knn_preservation"].as_f64().unwrap(),
            f["tearing"].as_f64().unwrap(),
        )
    };
    let unit = metrics(1.0);
    for s in [1e-45, 1e-140, 1e76, 1e100, 1e149] {
        let m = metrics(s);
        assert!(
            (m.0 - unit.0).abs() < 1e-9 && (m.1 - unit.1).abs() < 1e-9,
            "scale {s:e}: {m:?} against {unit:?}"
        );
    }
}

/// `--size` beyond 16384 names the real cause; `assign`/`refine --seed -1` get the range
/// message of the other commands' seeds.
#[test]
fn sizes_and_seeds_say_what_is_wrong() {
    let d = blend_dir("size_seed");
    let out = caustic(
        &[
            "blend", "--source", "c.npy", "--target", "s.png", "--size", "16385x16", "--out", "o",
        ],
        &d,
    );
    let err = one_line_failure(&out, "--size 16385x16");
    assert!(err.contains("at most 16384"), "{err}");
    for cmd in [
        vec![
            "assign", "--source", "c.npy", "--target", "c.npy", "--seed", "-1",
        ],
        vec![
            "refine", "--from", "c.npy", "--to", "c.npy", "--seed", "-1", "--out", "h.npy",
        ],
    ] {
        let out = caustic(&cmd, &d);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("--seed") && err.contains("non-negative whole number"),
            "{err}"
        );
    }
}
