//! `caustic blend` end to end: frames numpy can read, metrics, bad input.

mod common;
use common::*;

use std::path::Path;

use common::write_points_with as write_points;

#[test]
fn blends_points_into_a_drawn_letter() {
    let d = tempdir("blend", "ok");
    write_points(&d.join("c.npy"), &c_shape(1500), None);
    let t = caustic(
        &["target", "--text", "S", "--size", "96x96", "--out", "s.png"],
        &d,
    );
    assert!(t.status.success());
    let out = caustic(
        &[
            "blend", "--source", "c.npy", "--target", "s.png", "--subset", "60", "--size", "64x64",
            "--times", "0,0.5,1", "--out", "frames", "--json",
        ],
        &d,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let frames = v["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    assert_eq!(frames[0]["knn_preservation"], 1.0);
    assert_eq!(frames[0]["tearing"], 0.0);
    assert!(frames[2]["mean_path_length"].as_f64().unwrap() > 0.0);
    for key in ["assign", "fit", "sample", "evaluate", "refine"] {
        assert!(v["timings"][key].as_f64().is_some(), "{key}");
    }
    for k in 0..3 {
        let png = image::open(d.join(format!("frames/frame_{k:03}.png"))).unwrap();
        assert_eq!((png.width(), png.height()), (64, 64));
        let bytes = std::fs::read(d.join(format!("frames/frame_{k:03}.npy"))).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[1500, 4]);
        let rows = npy.into_vec::<f64>().unwrap();
        // source order, unit total flux (uniform photons), t = 0 is the source
        let flux: f64 = rows.chunks(4).map(|r| r[2]).sum();
        assert!((flux - 1.0).abs() < 1e-9);
        if k == 0 {
            let c = c_shape(1500);
            assert!(
                rows.chunks(4)
                    .zip(&c)
                    .all(|(r, p)| r[0] == p[0] && r[1] == p[1])
            );
        }
    }
    assert!(d.join("frames/animation.gif").exists());
}

#[test]
fn the_subset_optimizer_can_be_the_papers_alg1() {
    let d = tempdir("blend", "optimizer");
    write_points(&d.join("c.npy"), &c_shape(800), None);
    let t = caustic(
        &["target", "--text", "S", "--size", "64x64", "--out", "s.png"],
        &d,
    );
    assert!(t.status.success());
    let run = |opt: Option<&str>, out: &str| {
        let mut args = vec![
            "blend", "--source", "c.npy", "--target", "s.png", "--subset", "60", "--size", "32x32",
            "--frames", "2", "--json", "--out", out,
        ];
        if let Some(o) = opt {
            args.extend(["--optimizer", o]);
        }
        let o = caustic(&args, &d);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    assert_eq!(run(None, "a")["optimizer"], "greedy");
    assert_eq!(run(Some("paper-greedy"), "b")["optimizer"], "paper-greedy");
    // the baselines assign no subsets
    let o = caustic(
        &[
            "blend", "--source", "c.npy", "--target", "s.png", "--method", "lap", "--size",
            "32x32", "--frames", "2", "--json", "--out", "c",
        ],
        &d,
    );
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["optimizer"].is_null());
    // an unknown one: one line, exit 2, nothing written
    let bad = caustic(
        &[
            "blend",
            "--source",
            "c.npy",
            "--target",
            "s.png",
            "--optimizer",
            "faq",
            "--out",
            "e",
        ],
        &d,
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("'faq'"));
    assert!(!d.join("e").exists());
}

#[test]
fn a_subset_larger_than_the_source_is_all_of_it_and_says_so() {
    let d = tempdir("blend", "subset");
    // 40 photons on 20 distinct positions: --subset 100 uses all 20.
    let c: Vec<[f64; 2]> = c_shape(20).into_iter().flat_map(|p| [p, p]).collect();
    write_points(&d.join("c.npy"), &c, None);
    let t = caustic(
        &[
            "target", "--shape", "ring", "--size", "64x64", "--out", "r.png",
        ],
        &d,
    );
    assert!(t.status.success());
    let args = [
        "blend", "--source", "c.npy", "--target", "r.png", "--size", "32x32", "--frames", "2",
        "--out", "frames", "--json",
    ];
    let out = caustic(&[&args[..], &["--subset", "100"]].concat(), &d);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["subset"], 20);
    assert!(
        err.contains("--subset 100 is more than the source's 20 distinct positions"),
        "{err}"
    );
    // no note when the subset fits
    std::fs::remove_dir_all(d.join("frames")).unwrap();
    let out = caustic(&[&args[..], &["--subset", "12"]].concat(), &d);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["subset"], 12);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("note:"));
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
    assert!(!d.join("frames").exists(), "{args:?} wrote frames");
}

#[test]
fn bad_blend_inputs_are_one_line_and_write_nothing() {
    let d = tempdir("blend", "bad");
    write_points(&d.join("c.npy"), &c_shape(300), None);
    let mut bad = c_shape(300);
    bad[3][1] = f64::NAN;
    write_points(&d.join("nan.npy"), &bad, None);
    write_points(
        &d.join("negflux.npy"),
        &c_shape(300),
        Some(&vec![-1.0; 300]),
    );
    let black = image::GrayImage::new(16, 16);
    black.save(d.join("black.png")).unwrap();
    std::fs::write(d.join("junk.png"), b"not a png").unwrap();
    let base = |src: &str, tgt: &str| -> Vec<String> {
        [
            "blend", "--source", src, "--target", tgt, "--out", "frames", "--size", "32x32",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let run = |mut a: Vec<String>, extra: &[&str], names: &str| {
        a.extend(extra.iter().map(|s| s.to_string()));
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        fails(&d, &refs, names);
    };
    run(base("nan.npy", "c.npy"), &[], "nan.npy");
    run(base("c.npy", "black.png"), &[], "black.png");
    run(base("c.npy", "junk.png"), &[], "junk.png");
    run(base("missing.npy", "c.npy"), &[], "missing.npy");
    run(base("negflux.npy", "c.npy"), &[], "negflux.npy");
    run(base("c.npy", "c.npy"), &["--times", "0,1.5"], "--times");
    run(base("c.npy", "c.npy"), &["--beta", "2"], "--beta");
    run(base("c.npy", "c.npy"), &["--w", "-0.5"], "--w");
    run(
        base("c.npy", "c.npy"),
        &["--method", "hungarian"],
        "hungarian",
    );
    run(base("c.npy", "c.npy"), &["--size", "0x10"], "--size");
    run(base("c.npy", "c.npy"), &["--frames", "1"], "--frames");
}
