//! End-to-end tests of `caustic tps`, `refine`, `sample` and `target`: outputs numpy can read
//! that equal the library called directly, and one-line errors with no output for every bad
//! input.

mod common;
use common::*;

use std::path::Path;
use std::process::Output;

use caustic_rbf::Tps;
use caustic_refine::{Bidirectional, FarthestClosest, InverseCdf, RandomPermutation, Refiner};
use caustic_target::{
    Canvas, Distribution2D, Frame, LoadOptions, LumaImage, Sampler, Shape, srgb_to_linear,
};

fn write_csv(path: &Path, points: &[[f64; 2]]) {
    // `{}` prints the shortest representation that parses back to the same f64
    let body: Vec<String> = points
        .iter()
        .map(|p| format!("{},{}", p[0], p[1]))
        .collect();
    std::fs::write(path, format!("x,y\n{}\n", body.join("\n"))).unwrap();
}

/// (dtype descriptor, shape, raw npy bytes) of a written array.
fn npy_header(path: &Path) -> (String, Vec<u64>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let dtype = match npy.dtype() {
        npyz::DType::Plain(t) => t.to_string(),
        other => panic!("unexpected dtype {other:?}"),
    };
    (dtype, npy.shape().to_vec())
}

fn pairs(flat: &[f64]) -> Vec<[f64; 2]> {
    flat.chunks(2).map(|p| [p[0], p[1]]).collect()
}

fn ok(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Distinct, well-spread points in [−1, 1]² (Halton bases 2 and 3).
fn halton(n: usize, offset: usize) -> Vec<[f64; 2]> {
    halton_unit(n, offset)
        .into_iter()
        .map(|[x, y]| [2.0 * x - 1.0, 2.0 * y - 1.0])
        .collect()
}

fn quadratic(p: [f64; 2]) -> [f64; 2] {
    let [x, y] = p;
    [
        0.3 + 1.1 * x - 0.4 * y + 0.7 * x * x - 0.2 * x * y + 0.5 * y * y,
        -1.0 + 0.2 * x + 0.9 * y - 0.3 * x * x + 0.8 * x * y - 0.6 * y * y,
    ]
}

/// A gray 8-bit PNG.
fn write_gray_png(path: &Path, w: u32, h: u32, pixels: &[u8]) {
    image::GrayImage::from_raw(w, h, pixels.to_vec())
        .unwrap()
        .save(path)
        .unwrap();
}

// ------------------------------------------------------------------------------- tps

#[test]
fn tps_reproduces_a_quadratic_and_equals_the_library() {
    let d = tempdir("issue3", "tps");
    let centers = halton(40, 0);
    let values: Vec<[f64; 2]> = centers.iter().map(|&c| quadratic(c)).collect();
    let eval = halton(300, 1000);
    write_points(&d.join("c.npy"), &centers);
    write_csv(&d.join("v.csv"), &values); // values as CSV
    write_points(&d.join("x.npy"), &eval);
    let out = caustic(
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "v.csv",
            "--eval",
            "x.npy",
            "--out",
            "y.npy",
            "--json",
        ],
        &d,
    );
    ok(&out, "tps");
    let v = json(&out);
    assert_eq!(v["method"], "tps");
    assert_eq!(v["m"], 40);
    assert_eq!(v["k"], 300);
    assert_eq!(v["smoothing"], 0.0);
    for key in [
        "fit_seconds",
        "eval_seconds",
        "seconds",
        "residual",
        "rcond",
    ] {
        assert!(v[key].as_f64().is_some(), "missing {key}");
    }
    assert!(v["rcond"].as_f64().unwrap() > 0.0);
    assert_eq!(
        npy_header(&d.join("y.npy")),
        ("<f8".to_string(), vec![300, 2])
    );
    let (_, y) = read_f64(&d.join("y.npy"));
    let y = pairs(&y);
    // a quadratic lies in the spline's polynomial part, so it is reproduced everywhere
    for (p, q) in eval.iter().zip(&y) {
        let e = quadratic(*p);
        assert!(
            (e[0] - q[0]).abs() < 1e-9 && (e[1] - q[1]).abs() < 1e-9,
            "{p:?}: {q:?} vs {e:?}"
        );
    }
    // bit for bit what the library gives
    let lib = Tps::new().fit(&centers, &values).unwrap();
    assert_eq!(y, lib.evaluate(&eval).unwrap());

    // smoothing is passed through
    let wiggly: Vec<[f64; 2]> = centers
        .iter()
        .map(|c| [(3.0 * c[0]).sin(), (2.0 * c[1]).cos() * c[0]])
        .collect();
    write_points(&d.join("w.npy"), &wiggly);
    let out = caustic(
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "w.npy",
            "--eval",
            "c.npy",
            "--out",
            "ys.npy",
            "--smoothing",
            "0.05",
            "--json",
        ],
        &d,
    );
    ok(&out, "tps --smoothing");
    assert_eq!(json(&out)["smoothing"], 0.05);
    let (shape, ys) = read_f64(&d.join("ys.npy"));
    assert_eq!(shape, vec![40, 2]);
    let lib = Tps::new().smoothing(0.05).fit(&centers, &wiggly).unwrap();
    assert_eq!(pairs(&ys), lib.evaluate(&centers).unwrap());
    // smoothed: no longer interpolating the centers
    assert!(
        pairs(&ys)
            .iter()
            .zip(&wiggly)
            .any(|(a, b)| (a[0] - b[0]).abs() > 1e-6)
    );
}

// ---------------------------------------------------------------------------- refine

#[test]
fn refine_writes_permutations_and_plans_equal_to_the_library() {
    let d = tempdir("issue3", "refine");
    let b = halton(300, 0);
    // I: B jittered and reversed
    let i: Vec<[f64; 2]> = b
        .iter()
        .rev()
        .enumerate()
        .map(|(k, p)| [p[0] + 0.003 * (k % 7) as f64, p[1] - 0.002 * (k % 5) as f64])
        .collect();
    write_points(&d.join("i.npy"), &i);
    write_csv(&d.join("b.csv"), &b);
    let bijective: [(&str, Box<dyn Refiner>); 3] = [
        ("farthest-closest", Box::new(FarthestClosest::new())),
        ("random", Box::new(RandomPermutation::new().seed(5))),
        ("inverse-cdf", Box::new(InverseCdf::new())),
    ];
    for (method, lib) in bijective {
        let out = caustic(
            &[
                "refine", "--from", "i.npy", "--to", "b.csv", "--method", method, "--seed", "5",
                "--out", "h.npy", "--json",
            ],
            &d,
        );
        ok(&out, method);
        let v = json(&out);
        assert_eq!(v["method"], method);
        assert_eq!(v["m"], 300);
        assert!(v["seconds"].as_f64().is_some());
        assert_eq!(npy_header(&d.join("h.npy")), ("<i8".to_string(), vec![300]));
        let (_, h) = read_i64(&d.join("h.npy"));
        let mut sorted = h.clone();
        sorted.sort();
        assert_eq!(
            sorted,
            (0..300).collect::<Vec<i64>>(),
            "{method}: not a permutation"
        );
        let r = lib.refine(&i, &b).unwrap();
        let expect: Vec<i64> = r.perm().unwrap().iter().map(|&j| j as i64).collect();
        assert_eq!(h, expect, "{method}");
        assert!((v["displacement"].as_f64().unwrap() - r.info.displacement).abs() < 1e-12);
    }
    // farthest-closest sends every jittered point back to its own sample
    let (_, h) = {
        let out = caustic(
            &[
                "refine", "--from", "i.npy", "--to", "b.csv", "--out", "h.npy",
            ],
            &d,
        );
        ok(&out, "default method");
        read_i64(&d.join("h.npy"))
    };
    assert!(h.iter().enumerate().all(|(k, &j)| j as usize == 299 - k));
    // another seed gives another random permutation
    let out = caustic(
        &[
            "refine", "--from", "i.npy", "--to", "b.csv", "--method", "random", "--seed", "6",
            "--out", "h6.npy",
        ],
        &d,
    );
    ok(&out, "random seed 6");
    let expect: Vec<i64> = RandomPermutation::new()
        .seed(6)
        .refine(&i, &b)
        .unwrap()
        .perm()
        .unwrap()
        .iter()
        .map(|&j| j as i64)
        .collect();
    assert_eq!(read_i64(&d.join("h6.npy")).1, expect);

    // bidirectional: a (k, 3) plan, sizes may differ
    let small = halton(200, 7);
    write_points(&d.join("small.npy"), &small);
    let out = caustic(
        &[
            "refine",
            "--from",
            "i.npy",
            "--to",
            "small.npy",
            "--method",
            "bidirectional",
            "--out",
            "plan.npy",
            "--json",
        ],
        &d,
    );
    ok(&out, "bidirectional");
    let v = json(&out);
    assert_eq!(v["method"], "bidirectional");
    let (dtype, shape) = npy_header(&d.join("plan.npy"));
    assert_eq!(dtype, "<f8");
    assert_eq!(shape.len(), 2);
    assert_eq!(shape[1], 3);
    let (_, plan) = read_f64(&d.join("plan.npy"));
    let lib = Bidirectional::new().refine(&i, &small).unwrap().plan();
    let expect: Vec<f64> = lib
        .iter()
        .flat_map(|e| [e.i as f64, e.j as f64, e.weight])
        .collect();
    assert_eq!(plan, expect);
    assert_eq!(v["entries"], lib.len());
    // each i's weights sum to 1
    let mut out_weight = vec![0.0; 300];
    for r in plan.chunks(3) {
        out_weight[r[0] as usize] += r[2];
    }
    assert!(out_weight.iter().all(|w| (w - 1.0).abs() < 1e-12));
}

// ---------------------------------------------------------------------------- sample

#[test]
fn sample_one_bright_pixel_follows_both_frame_conventions() {
    let d = tempdir("issue3", "sample-pixel");
    // 7×5, only pixel (x = 4, y = 1) lit
    let (w, h, px, py) = (7u32, 5u32, 4usize, 1usize);
    let mut pixels = vec![0u8; (w * h) as usize];
    pixels[py * w as usize + px] = 200;
    write_gray_png(&d.join("t.png"), w, h, &pixels);
    for stratified in [false, true] {
        let mut args = vec![
            "sample", "--image", "t.png", "--count", "500", "--frame", "pixel", "--out", "b.npy",
            "--json",
        ];
        if stratified {
            args.push("--stratified");
        }
        let out = caustic(&args, &d);
        ok(&out, "sample pixel");
        let v = json(&out);
        assert_eq!(v["method"], "sample");
        assert_eq!(v["m"], 500);
        assert_eq!(v["width"], 7);
        assert_eq!(v["height"], 5);
        assert_eq!(v["frame"], "pixel");
        assert_eq!(v["stratified"], stratified);
        assert!(v["seconds"].as_f64().is_some());
        assert_eq!(
            npy_header(&d.join("b.npy")),
            ("<f8".to_string(), vec![500, 2])
        );
        let pts = pairs(&read_f64(&d.join("b.npy")).1);
        // pixel frame: x right, y down, pixel (i, j) covers [i, i+1) × [j, j+1)
        for p in &pts {
            assert!(
                (4.0..5.0).contains(&p[0]) && (1.0..2.0).contains(&p[1]),
                "{p:?} outside pixel (4, 1)"
            );
        }
        let distinct: std::collections::HashSet<[u64; 2]> = pts
            .iter()
            .map(|p| [p[0].to_bits(), p[1].to_bits()])
            .collect();
        assert_eq!(distinct.len(), 500, "duplicate samples");
    }
    // unit frame (default): centered, y up, longer side (7 px) spans [−1, 1]
    let out = caustic(
        &[
            "sample", "--image", "t.png", "--count", "500", "--out", "u.npy", "--json",
        ],
        &d,
    );
    ok(&out, "sample unit");
    assert_eq!(json(&out)["frame"], "unit");
    let s = 2.0 / 7.0;
    let (x0, x1) = ((px as f64 - 3.5) * s, (px as f64 + 1.0 - 3.5) * s);
    let (y0, y1) = ((2.5 - (py as f64 + 1.0)) * s, (2.5 - py as f64) * s);
    let pts = pairs(&read_f64(&d.join("u.npy")).1);
    for p in &pts {
        assert!(
            p[0] >= x0 - 1e-12 && p[0] <= x1 + 1e-12 && p[1] >= y0 - 1e-12 && p[1] <= y1 + 1e-12,
            "{p:?} outside [{x0}, {x1}] × [{y0}, {y1}]"
        );
    }
    // the lit pixel is above the center row (y up) and right of the center column
    assert!(pts.iter().all(|p| p[0] > 0.0 && p[1] > 0.0));
}

#[test]
fn sample_equals_the_library_and_honours_linear_seed_and_frame() {
    let d = tempdir("issue3", "sample-lib");
    // left column 128, right column 255: sRGB decoding changes the split
    let (w, h) = (2u32, 3u32);
    let pixels: Vec<u8> = (0..6).map(|k| if k % 2 == 0 { 128 } else { 255 }).collect();
    write_gray_png(&d.join("t.png"), w, h, &pixels);
    let n = 20_000usize;
    let mut fractions = Vec::new();
    for linear in [false, true] {
        for (frame, fname) in [(Frame::Unit, "unit"), (Frame::Pixel, "pixel")] {
            let mut args = vec![
                "sample", "--image", "t.png", "--count", "20000", "--seed", "9", "--frame", fname,
                "--out", "b.npy",
            ];
            if linear {
                args.push("--linear");
            }
            let out = caustic(&args, &d);
            ok(&out, "sample");
            let pts = pairs(&read_f64(&d.join("b.npy")).1);
            let img = LumaImage::load(d.join("t.png"), &LoadOptions::new().linear(linear)).unwrap();
            let dist = Distribution2D::new(&img).frame(frame);
            let lib = Sampler::new(n).seed(9).sample(&dist).unwrap();
            assert_eq!(pts, lib, "linear {linear}, frame {fname}");
            let [[xmin, ymin], [xmax, ymax]] = dist.bounds();
            assert!(
                pts.iter()
                    .all(|p| p[0] >= xmin && p[0] <= xmax && p[1] >= ymin && p[1] <= ymax)
            );
            if frame == Frame::Pixel {
                let left = pts.iter().filter(|p| p[0] < 1.0).count() as f64 / n as f64;
                fractions.push(left);
            }
        }
    }
    // share of the 128 column: decoded 0.216 : 1, linear 0.502 : 1
    let dec = srgb_to_linear(128.0 / 255.0);
    let expect = [dec / (dec + 1.0), (128.0 / 255.0) / (128.0 / 255.0 + 1.0)];
    for (f, e) in fractions.iter().zip(expect) {
        assert!((f - e).abs() < 0.015, "left share {f}, expected {e}");
    }
    // a different seed gives different samples; the same seed the same bytes
    let run = |seed: &str, out: &str| {
        let o = caustic(
            &[
                "sample", "--image", "t.png", "--count", "100", "--seed", seed, "--out", out,
            ],
            &d,
        );
        ok(&o, "sample seed");
        std::fs::read(d.join(out)).unwrap()
    };
    assert_eq!(run("1", "s1.npy"), run("1", "s1b.npy"));
    assert_ne!(run("1", "s1.npy"), run("2", "s2.npy"));
}

// ---------------------------------------------------------------------------- target

#[test]
fn target_writes_a_png_of_the_canvas_that_sample_reads() {
    let d = tempdir("issue3", "target");
    let out = caustic(
        &[
            "target",
            "--shape",
            "heart",
            "--size",
            "64x48",
            "--out",
            "heart.png",
        ],
        &d,
    );
    ok(&out, "target --shape");
    let png = image::open(d.join("heart.png")).unwrap();
    assert_eq!((png.width(), png.height()), (64, 48));
    let gray = png.to_luma16();
    assert!(gray.pixels().any(|p| p.0[0] > 0), "black PNG");
    let expect = Canvas::new(64, 48).shape(Shape::Heart).unwrap().to_srgb16();
    assert_eq!(gray.into_raw(), expect);

    // text, default size and name
    let out = caustic(&["target", "--text", "Hi!"], &d);
    ok(&out, "target --text");
    let png = image::open(d.join("target.png")).unwrap();
    assert_eq!((png.width(), png.height()), (512, 512));
    let gray = png.to_luma16();
    let lit = gray.pixels().filter(|p| p.0[0] > 0).count();
    assert!(lit > 1000 && lit < 512 * 512 / 2, "{lit} lit pixels");
    assert_eq!(
        gray.into_raw(),
        Canvas::new(512, 512).text("Hi!").unwrap().to_srgb16()
    );

    for shape in ["star", "ring"] {
        let out = caustic(
            &[
                "target", "--shape", shape, "--size", "40x30", "--out", "s.png",
            ],
            &d,
        );
        ok(&out, shape);
        let png = image::open(d.join("s.png")).unwrap();
        assert_eq!((png.width(), png.height()), (40, 30));
    }
    // the ring's center is dark, its band lit
    let ring = image::open(d.join("s.png")).unwrap().to_luma16();
    assert_eq!(ring.get_pixel(20, 15).0[0], 0);
    // and `caustic sample` reads a drawn target
    let out = caustic(
        &[
            "sample",
            "--image",
            "heart.png",
            "--count",
            "50",
            "--out",
            "b.npy",
        ],
        &d,
    );
    ok(&out, "sample of a drawn target");
    assert_eq!(read_f64(&d.join("b.npy")).0, vec![50, 2]);
}

// ------------------------------------------------------------------------ bad inputs

/// Run a failing command: exit status `code`, a single stderr line naming `names`, and
/// neither `out` nor a temporary file left in `d`.
fn fails(d: &Path, args: &[&str], out: &str, code: i32, names: &str) {
    let _ = std::fs::remove_file(d.join(out));
    let o = caustic(args, d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(err.starts_with("caustic: "), "{err}");
    assert!(
        err.contains(names),
        "{args:?}: '{err}' does not name '{names}'"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "{args:?} printed on stdout");
    assert!(!d.join(out).exists(), "{args:?} left an output file");
    let leftovers: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{args:?} left {leftovers:?}");
}

/// Bad point-set files shared by tps and refine.
fn write_bad_point_sets(d: &Path) {
    let mut nan = halton(20, 0);
    nan[7][1] = f64::NAN;
    write_points(&d.join("nan.npy"), &nan);
    let mut inf = halton(20, 0);
    inf[3][0] = f64::NEG_INFINITY;
    write_points(&d.join("inf.npy"), &inf);
    write_f64(&d.join("empty.npy"), &[0, 2], &[]);
    write_f64(&d.join("cols4.npy"), &[5, 4], &[0.5; 20]);
    write_f64(&d.join("cols1.npy"), &[5, 1], &[0.5; 5]);
    write_f64(&d.join("flat.npy"), &[10], &[0.5; 10]);
    std::fs::write(d.join("garbage.npy"), b"this is not numpy").unwrap();
    std::fs::write(d.join("cell.csv"), "x,y\n1,2\n3,oops\n").unwrap();
    std::fs::write(d.join("ragged.csv"), "1,2\n3,4,5\n").unwrap();
    std::fs::write(d.join("points.dat"), "1,2\n").unwrap();
    std::fs::create_dir_all(d.join("dir.npy")).unwrap(); // exists but cannot be read
}

#[test]
fn tps_bad_inputs_are_one_line_and_write_nothing() {
    let d = tempdir("issue3", "tps-bad");
    write_bad_point_sets(&d);
    let c = halton(20, 0);
    write_points(&d.join("c.npy"), &c);
    write_points(
        &d.join("v.npy"),
        &c.iter().map(|&p| quadratic(p)).collect::<Vec<_>>(),
    );
    write_points(&d.join("v19.npy"), &c[..19]);
    write_points(&d.join("v5.npy"), &c[..5]);
    write_points(&d.join("x.npy"), &halton(30, 50));
    let mut dup = c.clone();
    dup[12] = dup[4];
    write_points(&d.join("dup.npy"), &dup);
    write_points(&d.join("five.npy"), &c[..5]);
    let line: Vec<[f64; 2]> = (0..20).map(|k| [k as f64, 2.0 * k as f64 - 1.0]).collect();
    write_points(&d.join("line.npy"), &line);
    let conic: Vec<[f64; 2]> = (0..20)
        .map(|k| {
            let t = k as f64 * 0.3;
            [2.0 * t.cos() + 1.0, t.sin()]
        })
        .collect();
    write_points(&d.join("conic.npy"), &conic);
    let with_w: Vec<f64> = c.iter().flat_map(|p| [p[0], p[1], 1.0]).collect();
    write_f64(&d.join("c3.npy"), &[20, 3], &with_w);

    let tps = |cc: &str, v: &str, x: &str, names: &str| {
        fails(
            &d,
            &[
                "tps",
                "--centers",
                cc,
                "--values",
                v,
                "--eval",
                x,
                "--out",
                "out.npy",
            ],
            "out.npy",
            1,
            names,
        );
    };
    for bad in [
        "nan.npy",
        "inf.npy",
        "empty.npy",
        "cols4.npy",
        "cols1.npy",
        "flat.npy",
        "garbage.npy",
        "cell.csv",
        "ragged.csv",
        "points.dat",
        "dir.npy",
        "missing.npy",
    ] {
        tps(bad, "v.npy", "x.npy", bad);
        tps("c.npy", bad, "x.npy", bad);
        tps("c.npy", "v.npy", bad, bad);
    }
    // a weight column is not a coordinate: centers and values take exactly 2 columns
    tps("c3.npy", "v.npy", "x.npy", "c3.npy");
    tps("c.npy", "c3.npy", "x.npy", "c3.npy");
    // size mismatch names the values and the centers
    tps("c.npy", "v19.npy", "x.npy", "v19.npy");
    tps("c.npy", "v19.npy", "x.npy", "c.npy");
    // degenerate centers
    tps(
        "dup.npy",
        "v.npy",
        "x.npy",
        "dup.npy: centers 4 and 12 coincide",
    );
    tps("five.npy", "v5.npy", "x.npy", "five.npy: 5 centers");
    tps(
        "line.npy",
        "v.npy",
        "x.npy",
        "line.npy: all centers lie on one line",
    );
    tps(
        "conic.npy",
        "v.npy",
        "x.npy",
        "conic.npy: all centers lie on one conic",
    );
    // a huge extent is named in a few digits, not three hundred
    let mut huge = c.clone();
    huge[3] = [2e300, 0.5];
    write_points(&d.join("huge.npy"), &huge);
    tps(
        "huge.npy",
        "v.npy",
        "x.npy",
        "huge.npy: the centers span 2.000e300, too large",
    );
    // flags and outputs
    let flagged = |s: &str, names: &str| {
        fails(
            &d,
            &[
                "tps",
                "--centers",
                "c.npy",
                "--values",
                "v.npy",
                "--eval",
                "x.npy",
                "--out",
                "out.npy",
                "--smoothing",
                s,
            ],
            "out.npy",
            1,
            names,
        );
    };
    flagged("-1", "--smoothing");
    flagged("nan", "--smoothing");
    flagged("inf", "--smoothing");
    fails(
        &d,
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "v.npy",
            "--eval",
            "x.npy",
            "--out",
            "out.npy",
            "--smoothing",
            "abc",
        ],
        "out.npy",
        2,
        "--smoothing",
    );
    fails(
        &d,
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "v.npy",
            "--eval",
            "x.npy",
            "--out",
            "nodir/out.npy",
        ],
        "out.npy",
        1,
        "nodir",
    );
    fails(
        &d,
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "v.npy",
            "--out",
            "out.npy",
        ],
        "out.npy",
        2,
        "--eval",
    );
}

#[test]
fn refine_bad_inputs_are_one_line_and_write_nothing() {
    let d = tempdir("issue3", "refine-bad");
    write_bad_point_sets(&d);
    write_points(&d.join("i.npy"), &halton(20, 0));
    write_points(&d.join("b.npy"), &halton(20, 100));
    write_points(&d.join("b19.npy"), &halton(19, 100));
    let mut far = halton(20, 100);
    far[2][1] = 1e200;
    write_points(&d.join("far.npy"), &far);

    let refine = |from: &str, to: &str, method: &str, names: &str| {
        fails(
            &d,
            &[
                "refine", "--from", from, "--to", to, "--method", method, "--out", "out.npy",
            ],
            "out.npy",
            1,
            names,
        );
    };
    for bad in [
        "nan.npy",
        "inf.npy",
        "empty.npy",
        "cols4.npy",
        "cols1.npy",
        "flat.npy",
        "garbage.npy",
        "cell.csv",
        "ragged.csv",
        "points.dat",
        "dir.npy",
        "missing.npy",
        "far.npy",
    ] {
        refine(bad, "b.npy", "farthest-closest", bad);
        refine("i.npy", bad, "bidirectional", bad);
    }
    // the coordinate is printed as 1e200, not as 201 digits
    refine(
        "far.npy",
        "b.npy",
        "farthest-closest",
        "far.npy: point 2 = (",
    );
    refine(
        "far.npy",
        "b.npy",
        "farthest-closest",
        ", 1e200) has a coordinate of magnitude above 1e150",
    );
    for method in ["farthest-closest", "random", "inverse-cdf"] {
        // names both files, the `--to` one first
        refine(
            "i.npy",
            "b19.npy",
            method,
            "b19.npy: has 19 points but i.npy has 20",
        );
    }
    fails(
        &d,
        &[
            "refine",
            "--from",
            "i.npy",
            "--to",
            "b.npy",
            "--method",
            "hungarian",
            "--out",
            "out.npy",
        ],
        "out.npy",
        2,
        "hungarian",
    );
    fails(
        &d,
        &[
            "refine", "--from", "i.npy", "--to", "b.npy", "--seed", "-3", "--out", "out.npy",
        ],
        "out.npy",
        2,
        "--seed",
    );
    fails(
        &d,
        &[
            "refine",
            "--from",
            "i.npy",
            "--to",
            "b.npy",
            "--out",
            "nodir/out.npy",
        ],
        "out.npy",
        1,
        "nodir",
    );
    fails(
        &d,
        &["refine", "--from", "i.npy", "--out", "out.npy"],
        "out.npy",
        2,
        "--to",
    );
}

#[test]
fn sample_bad_inputs_are_one_line_and_write_nothing() {
    let d = tempdir("issue3", "sample-bad");
    write_gray_png(&d.join("ok.png"), 4, 4, &[255; 16]);
    write_gray_png(&d.join("black.png"), 8, 6, &[0; 48]);
    std::fs::write(d.join("garbage.png"), b"not an image at all").unwrap();
    let good = std::fs::read(d.join("ok.png")).unwrap();
    std::fs::write(d.join("truncated.png"), &good[..good.len() / 2]).unwrap();
    exr::prelude::write_rgb_file(d.join("nan.exr"), 4, 3, |x, y| {
        if (x, y) == (2, 1) {
            (f32::NAN, 0.5, 0.5)
        } else {
            (1.0f32, 1.0, 1.0)
        }
    })
    .unwrap();
    exr::prelude::write_rgb_file(d.join("zero.exr"), 4, 3, |_, _| (0.0f32, 0.0, 0.0)).unwrap();
    std::fs::create_dir_all(d.join("dir.png")).unwrap();

    let sample = |image: &str, names: &str| {
        fails(
            &d,
            &[
                "sample", "--image", image, "--count", "10", "--out", "out.npy",
            ],
            "out.npy",
            1,
            names,
        );
    };
    sample("missing.png", "missing.png: cannot read");
    sample("dir.png", "dir.png: cannot read");
    sample(
        "garbage.png",
        "garbage.png: not a PNG, JPEG or OpenEXR image",
    );
    sample("truncated.png", "truncated.png: cannot decode");
    sample("black.png", "black.png: every pixel is zero");
    sample("zero.exr", "zero.exr: every pixel is zero");
    sample("nan.exr", "nan.exr: pixel (2, 1) is NaN");
    let flagged = |extra: &[&str], code: i32, names: &str| {
        let mut args = vec!["sample", "--image", "ok.png", "--out", "out.npy"];
        args.extend_from_slice(extra);
        fails(&d, &args, "out.npy", code, names);
    };
    flagged(&["--count", "0"], 1, "--count");
    flagged(&["--count", "-5"], 2, "--count");
    flagged(&["--count", "many"], 2, "--count");
    flagged(&[], 2, "--count");
    flagged(&["--count", "5", "--frame", "polar"], 2, "polar");
    fails(
        &d,
        &[
            "sample",
            "--image",
            "ok.png",
            "--count",
            "5",
            "--out",
            "nodir/out.npy",
        ],
        "out.npy",
        1,
        "nodir",
    );
}

#[test]
fn target_bad_inputs_are_one_line_and_write_nothing() {
    let d = tempdir("issue3", "target-bad");
    let target = |extra: &[&str], code: i32, names: &str| {
        let mut args = vec!["target", "--out", "out.png"];
        args.extend_from_slice(extra);
        fails(&d, &args, "out.png", code, names);
    };
    target(&["--text", ""], 1, "--text");
    target(&["--text", "  \n "], 1, "--text");
    target(&["--text", "\u{4E2D}"], 1, "--text: the font has no glyph");
    for size in [
        "0x10", "10x0", "abc", "10x", "x10", "-4x4", "20000x10", "3.5x2",
    ] {
        target(&["--shape", "star", "--size", size], 2, "--size");
    }
    target(&["--shape", "blob"], 2, "blob");
    target(&[], 2, "--text");
    target(&["--text", "A", "--shape", "ring"], 2, "--shape");
    // not a .png name, missing directory: refused before drawing
    fails(
        &d,
        &["target", "--shape", "heart", "--out", "out.jpg"],
        "out.jpg",
        1,
        "out.jpg",
    );
    fails(
        &d,
        &["target", "--shape", "heart", "--out", "nodir/out.png"],
        "out.png",
        1,
        "nodir",
    );
    // the default output name is not written on failure either
    fails(&d, &["target", "--text", ""], "target.png", 1, "--text");
}
