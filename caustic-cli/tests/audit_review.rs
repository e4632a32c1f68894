//! The second CLI audit's findings (2026-12-22): a `--json` object that cannot be written is
//! an error, not a panic; a failed run removes every folder it created; CSV headers that
//! misname the columns are refused; Sinkhorn warns when it stops unconverged; point sets too
//! small to square are refused; errors name the flag or the file kind.

mod common;
use common::*;

use std::path::Path;
use std::process::{Command, Output, Stdio};

/// A failed run with exactly one line on stderr and no panic; returns it.
fn one_line_failure(out: &Output, what: &str) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "{what}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    err.trim_end().to_string()
}

/// 50 source and 50 target points, `a.npy` and `b.npy`, and the identity `p.npy`.
fn pair_dir(name: &str) -> std::path::PathBuf {
    let d = tempdir("audit_review", name);
    write_points(&d.join("a.npy"), &c_shape(50));
    write_points(&d.join("b.npy"), &halton_unit(50, 7));
    let perm: Vec<String> = (0..50).map(|i| i.to_string()).collect();
    std::fs::write(d.join("p.csv"), perm.join("\n")).unwrap();
    d
}

#[test]
fn a_json_object_that_cannot_be_written_is_one_line_not_a_panic() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        return; // Linux only
    }
    let d = pair_dir("json_full");
    let out = Command::new(env!("CARGO_BIN_EXE_caustic"))
        .args(["energy", "--source", "a.npy", "--target", "b.npy"])
        .args(["--perm", "p.csv", "--json"])
        .current_dir(&d)
        .stdout(Stdio::from(std::fs::File::create(full).unwrap()))
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let last = err.trim_end().lines().last().unwrap_or_default();
    assert!(
        last.starts_with("caustic: standard output: cannot write the JSON"),
        "{err}"
    );
}

#[test]
fn a_failed_blend_removes_every_folder_it_created() {
    let d = tempdir("audit_review", "created_parents");
    write_points(&d.join("one.npy"), &[[1.0, 1.0]; 50]);
    let t = caustic(
        &["target", "--text", "S", "--size", "32x32", "--out", "s.png"],
        &d,
    );
    assert!(t.status.success(), "{}", stderr(&t));
    let out = caustic(
        &[
            "blend", "--source", "one.npy", "--target", "s.png", "--size", "16x16", "--out",
            "new/a/b",
        ],
        &d,
    );
    let err = one_line_failure(&out, "coincident source");
    assert!(err.contains("all points coincide"), "{err}");
    assert!(!d.join("new").exists(), "the run left new/ behind");
    // a folder that was there before stays, with what it held
    std::fs::create_dir_all(d.join("kept")).unwrap();
    std::fs::write(d.join("kept/mine.txt"), "x").unwrap();
    let out = caustic(
        &[
            "blend", "--source", "one.npy", "--target", "s.png", "--size", "16x16", "--out",
            "kept/a/b",
        ],
        &d,
    );
    one_line_failure(&out, "coincident source, kept/");
    assert!(d.join("kept/mine.txt").exists());
    assert!(!d.join("kept/a").exists(), "the run left kept/a behind");
}

#[test]
fn csv_headers_that_misname_the_columns_are_refused() {
    let d = pair_dir("csv_headers");
    let rows: String = c_shape(50)
        .iter()
        .enumerate()
        .map(|(i, p)| format!("{i},{},{}\n", p[0], p[1]))
        .collect();
    // pandas' default to_csv: an unnamed index column first
    std::fs::write(d.join("pandas.csv"), format!(",x,y\n{rows}")).unwrap();
    let energy = |src: &str| {
        caustic(
            &[
                "energy", "--source", src, "--target", "b.npy", "--perm", "p.csv",
            ],
            &d,
        )
    };
    let err = one_line_failure(&energy("pandas.csv"), "pandas header");
    assert!(
        err.contains("pandas.csv: line 1: the header ',x,y' does not name the columns")
            && err.contains("index=False"),
        "{err}"
    );
    let xy: String = c_shape(50)
        .iter()
        .map(|p| format!("{},{}\n", p[1], p[0]))
        .collect();
    std::fs::write(d.join("yx.csv"), format!("y,x\n{xy}")).unwrap();
    let err = one_line_failure(&energy("yx.csv"), "swapped header");
    assert!(err.contains("the header 'y,x'"), "{err}");
    // names in their places, or other labels, are read by position as before
    let plain: String = c_shape(50)
        .iter()
        .map(|p| format!("{},{}\n", p[0], p[1]))
        .collect();
    let mut energies = Vec::new();
    for (name, header) in [("xy.csv", "x,y"), ("labels.csv", "px,py"), ("none.csv", "")] {
        let head = if header.is_empty() {
            String::new()
        } else {
            format!("{header}\n")
        };
        std::fs::write(d.join(name), format!("{head}{plain}")).unwrap();
        let out = caustic(
            &[
                "energy", "--source", name, "--target", "b.npy", "--perm", "p.csv", "--json",
            ],
            &d,
        );
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        energies.push(json(&out)["energy"].as_f64().unwrap());
    }
    assert!(energies.iter().all(|&e| e == energies[0]), "{energies:?}");
}

#[test]
fn sinkhorn_warns_when_it_stops_unconverged() {
    let d = tempdir("audit_review", "sinkhorn");
    write_points(&d.join("a.npy"), &c_shape(20));
    write_points(&d.join("b.npy"), &halton_unit(25, 3));
    let run = |reg: &str| {
        caustic(
            &[
                "assign", "--source", "a.npy", "--target", "b.npy", "--method", "sinkhorn",
                "--reg", reg, "--json",
            ],
            &d,
        )
    };
    let slow = run("1e-6");
    assert!(slow.status.success(), "{}", stderr(&slow));
    let err = stderr(&slow);
    assert!(
        err.contains("sinkhorn: warning: not converged in 10000 iterations (marginal error"),
        "{err}"
    );
    assert!(json(&slow)["marginal_error"].as_f64().unwrap() > 1e-9);
    let fine = run("1e-1");
    assert!(fine.status.success(), "{}", stderr(&fine));
    assert!(!stderr(&fine).contains("warning"), "{}", stderr(&fine));
    // a bijection between equal sets: the plan behind the rounded permutation is reported too
    write_points(&d.join("b20.npy"), &halton_unit(20, 3));
    let bij = |method: &str, reg: &str| {
        caustic(
            &[
                "assign", "--source", "a.npy", "--target", "b20.npy", "--method", method, "--reg",
                reg, "--json",
            ],
            &d,
        )
    };
    let slow = bij("sinkhorn", "1e-6");
    assert!(slow.status.success(), "{}", stderr(&slow));
    assert!(
        stderr(&slow).contains("not converged in 10000 iterations (marginal error"),
        "{}",
        stderr(&slow)
    );
    assert!(json(&slow)["marginal_error"].as_f64().unwrap() > 1e-9);
    let emd = json(&bij("emd", "1e-2"));
    assert_eq!(emd["marginal_error"].as_f64(), Some(0.0));
    assert!(json(&bij("lap", "1e-2")).get("marginal_error").is_none());
}

#[test]
fn point_sets_too_small_to_square_are_refused() {
    let d = pair_dir("tiny");
    let tiny: Vec<[f64; 2]> = c_shape(50)
        .iter()
        .map(|p| [p[0] * 1e-170, p[1] * 1e-170])
        .collect();
    write_points(&d.join("tiny.npy"), &tiny);
    for args in [
        &[
            "energy", "--source", "tiny.npy", "--target", "b.npy", "--perm", "p.csv",
        ][..],
        &["assign", "--source", "b.npy", "--target", "tiny.npy"][..],
    ] {
        let err = one_line_failure(&caustic(args, &d), args[0]);
        assert!(
            err.contains("tiny.npy: the points span only") && err.contains("underflow"),
            "{err}"
        );
    }
    // all at one point is a valid (if degenerate) set
    write_points(&d.join("one.npy"), &[[0.5, 0.5]; 50]);
    let out = caustic(
        &[
            "energy", "--source", "one.npy", "--target", "b.npy", "--perm", "p.csv",
        ],
        &d,
    );
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn blend_errors_name_the_flag_and_the_kinds_of_input() {
    let d = tempdir("audit_review", "blend_words");
    write_points(&d.join("c.npy"), &c_shape(200));
    let t = caustic(
        &["target", "--text", "S", "--size", "32x32", "--out", "s.png"],
        &d,
    );
    assert!(t.status.success(), "{}", stderr(&t));
    std::fs::copy(d.join("s.png"), d.join("s.bmp")).unwrap();
    let blend = |extra: &[&str]| {
        let mut args = vec![
            "blend", "--source", "c.npy", "--size", "16x16", "--out", "o",
        ];
        args.extend_from_slice(extra);
        caustic(&args, &d)
    };
    let err = one_line_failure(&blend(&["--target", "s.png", "--subset", "3"]), "subset");
    assert!(err.contains("--subset 3 is invalid: at least 6"), "{err}");
    let err = one_line_failure(&blend(&["--target", "s.bmp"]), "bmp");
    assert!(
        err.contains("s.bmp: unknown format '.bmp'") && err.contains("PNG, JPEG or EXR image"),
        "{err}"
    );
    assert!(!d.join("o").exists());
}

/// A quick render of the ring scene file, with `extra` flags.
fn render_ring(d: &Path, scene: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        "--scene",
        scene,
        "--size",
        "16x16",
        "--photons",
        "3000",
        "--iterations",
        "1",
    ];
    args.extend_from_slice(extra);
    caustic(&args, d)
}

#[test]
fn render_takes_the_scenes_seed_unless_told_otherwise() {
    let d = tempdir("audit_review", "scene_seed");
    let ring = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../caustic-sppm/scenes/ring.toml"
    );
    let text = std::fs::read_to_string(ring).unwrap();
    assert!(!text.contains("seed"), "ring.toml sets a seed already");
    let seeded = text.replacen("[render]", "[render]\nseed = 7", 1);
    assert_ne!(seeded, text, "ring.toml has no [render] table");
    std::fs::write(d.join("ring.toml"), &text).unwrap();
    std::fs::write(d.join("ring7.toml"), &seeded).unwrap();
    let png = |out: &str| std::fs::read(d.join(out).join("frame_000.png")).unwrap();
    for (scene, extra, out) in [
        ("ring.toml", &[][..], "plain"),
        ("ring7.toml", &[][..], "scene7"),
        ("ring.toml", &["--seed", "7"][..], "flag7"),
        ("ring7.toml", &["--seed", "0"][..], "flag0"),
    ] {
        let mut args = extra.to_vec();
        args.extend(["--out", out]);
        let o = render_ring(&d, scene, &args);
        assert!(o.status.success(), "{scene} {extra:?}: {}", stderr(&o));
    }
    assert_eq!(
        png("scene7"),
        png("flag7"),
        "the scene's seed 7 is --seed 7"
    );
    assert_eq!(png("flag0"), png("plain"), "--seed overrides the scene's");
    assert_ne!(png("scene7"), png("plain"), "the seed changes the render");
}

#[test]
fn render_targets_and_counts_get_plain_words() {
    let d = tempdir("audit_review", "render_words");
    let err = one_line_failure(
        &render_ring(
            &d,
            "builtin:ring",
            &["--target", "missing.png", "--out", "o"],
        ),
        "missing target",
    );
    assert_eq!(err.matches("missing.png").count(), 1, "{err}");
    assert!(
        err.starts_with("caustic: missing.png: cannot read the file: "),
        "{err}"
    );
    let err = one_line_failure(
        &render_ring(&d, "builtin:ring", &["--target", "", "--out", "o"]),
        "empty target",
    );
    assert!(err.contains("--target is empty"), "{err}");
    for flag in ["--frames", "--iterations"] {
        let o = caustic(
            &["render", "--scene", "builtin:ring", flag, "0", "--out", "o"],
            &d,
        );
        let err = one_line_failure(&o, flag);
        assert!(err.contains(&format!("{flag} 0: at least 1")), "{err}");
    }
    assert!(!d.join("o").exists());
    // one frame is t = 0: the target would not show, and the run says so
    let o = render_ring(
        &d,
        "builtin:ring",
        &["--frames", "1", "--target", "shape:star", "--out", "one"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: --frames 1 renders t = 0 only"),
        "{}",
        stderr(&o)
    );
    // too few photons for a caustic to be blended: the warning names the threshold
    let o = caustic(
        &[
            "render",
            "--scene",
            "builtin:ring",
            "--size",
            "16x16",
            "--photons",
            "50",
            "--iterations",
            "1",
            "--frames",
            "2",
            "--target",
            "shape:star",
            "--out",
            "few",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("0 caustics of at least 64 photons an iteration"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_negative_size_reaches_the_size_check() {
    let d = tempdir("audit_review", "negative_size");
    write_points(&d.join("c.npy"), &c_shape(100));
    for args in [
        &[
            "render",
            "--scene",
            "builtin:ring",
            "--size",
            "-64x64",
            "--out",
            "o",
        ][..],
        &[
            "blend", "--source", "c.npy", "--target", "c.npy", "--size", "-64x64", "--out", "o",
        ][..],
    ] {
        let err = one_line_failure(&caustic(args, &d), args[0]);
        assert!(
            err.contains("--size '-64x64' is not WxH with positive sides"),
            "{err}"
        );
    }
}
