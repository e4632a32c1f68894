//! Regression tests for the CLI audit (/tmp/cli-audit/report.md) of the input and output
//! layer: image headers that declare more pixels than they hold (D1), alpha-only EXR,
//! the sample-count cap (D2), CSV diagnostics (D9), `.npy` header and dtype messages, inputs
//! that are not files, long numbers and `.csv` outputs (D12), exit status without a
//! subcommand, hyphen values of numeric flags (D11) and text too long for its canvas.

mod common;
use common::*;

use std::path::Path;
use std::process::Output;

/// 50 points of a fixed pseudo-random set in [0, 1)².
fn points(seed: u64) -> Vec<[f64; 2]> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..50).map(|_| [next(), next()]).collect()
}

/// The CSV body `x,y` a line, `{}` (shortest round trip) numbers.
fn csv_rows(pts: &[[f64; 2]], sep: &str, quote: bool) -> String {
    let q = if quote { "\"" } else { "" };
    pts.iter()
        .map(|p| format!("{q}{}{q}{sep}{q}{}{q}\n", p[0], p[1]))
        .collect()
}

/// A failed run: status `code`, one stderr line starting `caustic: ` and containing every
/// one of `names`, nothing on stdout, no panic.
fn one_line(o: &Output, code: i32, names: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    assert!(err.starts_with("caustic: "), "{err}");
    for n in names {
        assert!(err.contains(n), "'{err}' does not say '{n}'");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "printed on stdout");
    err
}

fn succeeded(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// An uncompressed scan-line EXR of float channels written byte by byte, whose data window
/// may declare more pixels than it holds (as /tmp/cli-audit/make_inputs.py writes them).
/// `pixels[y][x][c]` is channel `names[c]`; the names must be sorted.
fn raw_exr(pixels: &[Vec<Vec<f32>>], names: &[&str], declared: Option<[i32; 4]>) -> Vec<u8> {
    let (h, w) = (pixels.len(), pixels[0].len());
    let attr = |name: &str, ty: &str, data: &[u8]| {
        let mut v = Vec::new();
        v.extend_from_slice(name.as_bytes());
        v.push(0);
        v.extend_from_slice(ty.as_bytes());
        v.push(0);
        v.extend_from_slice(&(data.len() as i32).to_le_bytes());
        v.extend_from_slice(data);
        v
    };
    let mut chl = Vec::new();
    for n in names {
        chl.extend_from_slice(n.as_bytes());
        chl.push(0);
        chl.extend_from_slice(&2i32.to_le_bytes()); // FLOAT
        chl.extend_from_slice(&[0, 0, 0, 0]); // pLinear + reserved
        chl.extend_from_slice(&1i32.to_le_bytes());
        chl.extend_from_slice(&1i32.to_le_bytes());
    }
    chl.push(0);
    let dw = declared.unwrap_or([0, 0, w as i32 - 1, h as i32 - 1]);
    let box2i: Vec<u8> = dw.iter().flat_map(|v| v.to_le_bytes()).collect();
    let mut out = vec![0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0];
    out.extend(attr("channels", "chlist", &chl));
    out.extend(attr("compression", "compression", &[0]));
    out.extend(attr("dataWindow", "box2i", &box2i));
    out.extend(attr("displayWindow", "box2i", &box2i));
    out.extend(attr("lineOrder", "lineOrder", &[0]));
    out.extend(attr("pixelAspectRatio", "float", &1f32.to_le_bytes()));
    out.extend(attr("screenWindowCenter", "v2f", &[0; 8]));
    out.extend(attr("screenWindowWidth", "float", &1f32.to_le_bytes()));
    out.push(0);
    let mut pos = out.len() + 8 * h;
    let (mut offsets, mut blocks) = (Vec::new(), Vec::new());
    for (y, row) in pixels.iter().enumerate() {
        let mut d = Vec::new();
        for c in 0..names.len() {
            for px in row {
                d.extend_from_slice(&px[c].to_le_bytes());
            }
        }
        offsets.extend_from_slice(&(pos as u64).to_le_bytes());
        blocks.extend_from_slice(&(y as i32).to_le_bytes());
        blocks.extend_from_slice(&(d.len() as i32).to_le_bytes());
        blocks.extend_from_slice(&d);
        pos += 8 + d.len();
    }
    out.extend(offsets);
    out.extend(blocks);
    out
}

// ------------------------------------------------------------------------------ images

#[test]
fn exr_declaring_a_huge_data_window_is_one_line_not_an_abort() {
    let d = tempdir("audit_io", "bigdecl");
    let disk: Vec<Vec<Vec<f32>>> = (0..32)
        .map(|y: i32| {
            (0..32)
                .map(|x: i32| vec![f32::from(u8::from((x - 16).pow(2) + (y - 16).pow(2) < 100)); 3])
                .collect()
        })
        .collect();
    let bytes = raw_exr(&disk, &["B", "G", "R"], Some([0, 0, 99_999, 99_999]));
    std::fs::write(d.join("bigdecl.exr"), bytes).unwrap();
    let o = caustic(
        &[
            "sample",
            "--image",
            "bigdecl.exr",
            "--count",
            "10",
            "--out",
            "s.npy",
        ],
        &d,
    );
    one_line(&o, 1, &["bigdecl.exr: ", "declares 100000×100000 pixels"]);
    assert!(!d.join("s.npy").exists());
}

#[test]
fn an_alpha_only_exr_is_read_as_its_alpha_not_squared() {
    let d = tempdir("audit_io", "alpha");
    let px = vec![vec![vec![0.5f32], vec![1.0]]];
    std::fs::write(d.join("a.exr"), raw_exr(&px, &["A"], None)).unwrap();
    std::fs::write(d.join("y.exr"), raw_exr(&px, &["Y"], None)).unwrap();
    let share = |image: &str| {
        let o = caustic(
            &[
                "sample",
                "--image",
                image,
                "--count",
                "20000",
                "--frame",
                "pixel",
                "--stratified",
                "--out",
                "s.npy",
            ],
            &d,
        );
        succeeded(&o);
        let (_, s) = read_f64(&d.join("s.npy"));
        let right = s.chunks(2).filter(|p| p[0] > 1.0).count();
        right as f64 / (s.len() / 2) as f64
    };
    // pixel values 0.5 and 1.0: the brighter holds 2/3 of the light (A² would give 0.8)
    let (a, y) = (share("a.exr"), share("y.exr"));
    assert!((a - 2.0 / 3.0).abs() < 0.01, "A: {a}");
    assert!((a - y).abs() < 1e-12, "A {a} vs Y {y}");
}

// ----------------------------------------------------------------------- sample counts

#[test]
fn sample_counts_above_the_cap_are_refused_before_any_work() {
    let d = tempdir("audit_io", "count");
    image::GrayImage::from_raw(2, 2, vec![255; 4])
        .unwrap()
        .save(d.join("ok.png"))
        .unwrap();
    let cap = caustic_target::MAX_SAMPLES.to_string();
    let over = (caustic_target::MAX_SAMPLES + 1).to_string();
    for count in ["4294967295", over.as_str()] {
        let o = caustic(
            &[
                "sample", "--image", "ok.png", "--count", count, "--out", "s.npy",
            ],
            &d,
        );
        one_line(&o, 1, &[&format!("--count {count} is too large"), &cap]);
        assert!(!d.join("s.npy").exists());
    }
}

// --------------------------------------------------------------------------------- CSV

fn assign_src(d: &Path, src: &str) -> Output {
    caustic(&["assign", "--source", src, "--target", "y.npy"], d)
}

#[test]
fn csv_formats_are_read_or_diagnosed_with_file_lines() {
    let d = tempdir("audit_io", "csv");
    let x = points(1);
    write_points(&d.join("x.npy"), &x);
    write_points(&d.join("y.npy"), &points(2));
    let plain = csv_rows(&x, ",", false);
    std::fs::write(
        d.join("semicolon.csv"),
        format!("x;y\n{}", csv_rows(&x, ";", false)),
    )
    .unwrap();
    std::fs::write(d.join("semi_nohdr.csv"), csv_rows(&x, ";", false)).unwrap();
    std::fs::write(
        d.join("quoted.csv"),
        format!("\"x\",\"y\"\n{}", csv_rows(&x, ",", true)),
    )
    .unwrap();
    std::fs::write(d.join("bom.csv"), format!("\u{feff}{plain}")).unwrap();
    std::fs::write(d.join("nan.csv"), format!("x,y\n{plain}nan,0.5\n")).unwrap();
    std::fs::write(d.join("two_headers.csv"), format!("x,y\nx,y\n{plain}")).unwrap();
    std::fs::write(
        d.join("mid_words.csv"),
        format!("{plain}# note\nfoo,bar\n{plain}"),
    )
    .unwrap();
    std::fs::write(d.join("ragged.csv"), "x,y\n1,2\n\n3,4,5\n").unwrap();
    std::fs::write(d.join("cr.csv"), plain.replace('\n', "\r")).unwrap();
    let o = assign_src(&d, "cr.csv");
    one_line(&o, 1, &["cr.csv: line 1:", "bare carriage return"]);

    let o = assign_src(&d, "semicolon.csv");
    one_line(
        &o,
        1,
        &[
            "semicolon.csv: line 2:",
            "expected comma- or whitespace-separated numbers, found ';'",
        ],
    );
    let o = assign_src(&d, "semi_nohdr.csv");
    one_line(&o, 1, &["semi_nohdr.csv: line 1:", "found ';'"]);
    // quoted cells and a byte-order mark are read: the same result as the .npy
    let reference = caustic(
        &["assign", "--source", "x.npy", "--target", "y.npy", "--json"],
        &d,
    );
    succeeded(&reference);
    let energy = |o: &Output| json(o)["energy"].as_f64().unwrap();
    for src in ["quoted.csv", "bom.csv"] {
        let o = caustic(
            &["assign", "--source", src, "--target", "y.npy", "--json"],
            &d,
        );
        succeeded(&o);
        assert_eq!(energy(&o), energy(&reference), "{src}");
    }
    // 1-based file lines and columns, as parse errors use
    let o = assign_src(&d, "nan.csv");
    one_line(&o, 1, &["nan.csv: line 52, column 1 is NaN"]);
    // only the first line may be a header
    let o = assign_src(&d, "two_headers.csv");
    one_line(
        &o,
        1,
        &[
            "two_headers.csv: line 2, column 1: 'x' is not a number",
            "header",
        ],
    );
    let o = assign_src(&d, "mid_words.csv");
    one_line(
        &o,
        1,
        &["mid_words.csv: line 52, column 1: 'foo' is not a number"],
    );
    // a decimal comma with semicolons between numbers
    std::fs::write(d.join("euro.csv"), "x;y\n0,1;0,2\n").unwrap();
    let o = assign_src(&d, "euro.csv");
    one_line(
        &o,
        1,
        &[
            "euro.csv: line 2, column 2: '1;0' is not a number",
            ". as the decimal point",
        ],
    );
    let o = assign_src(&d, "ragged.csv");
    one_line(&o, 1, &["ragged.csv: line 4 has 3 columns, line 2 has 2"]);
    std::fs::write(d.join("short.csv"), "1,2\n3\n").unwrap();
    let o = assign_src(&d, "short.csv");
    one_line(&o, 1, &["short.csv: line 2 has 1 column, line 1 has 2"]);
}

// --------------------------------------------------------------------------------- npy

/// A version-1 `.npy` file with the given header dict and raw data.
fn raw_npy(dict: &str, data: &[u8]) -> Vec<u8> {
    let mut hd = dict.to_string();
    while !(10 + hd.len() + 1).is_multiple_of(64) {
        hd.push(' ');
    }
    hd.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(hd.len() as u16).to_le_bytes());
    out.extend_from_slice(hd.as_bytes());
    out.extend_from_slice(data);
    out
}

#[test]
fn npy_headers_dtypes_and_non_files_get_plain_messages() {
    let d = tempdir("audit_io", "npy");
    write_points(&d.join("y.npy"), &points(2));
    let data: Vec<u8> = points(1)
        .as_flattened()
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let f8 =
        |shape: &str| format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
    std::fs::write(
        d.join("overflow.npy"),
        raw_npy(&f8("(9223372036854775808, 2)"), &data),
    )
    .unwrap();
    std::fs::write(
        d.join("wrap.npy"),
        raw_npy(&f8("(4611686018427387904, 4)"), &data),
    )
    .unwrap();
    std::fs::write(
        d.join("long.npy"),
        raw_npy(&f8("(1000000000000, 2)"), &data),
    )
    .unwrap();
    let ld = "{'descr': '<f16', 'fortran_order': False, 'shape': (50, 2), }";
    std::fs::write(d.join("f16l.npy"), raw_npy(ld, &[0; 1600])).unwrap();
    let half = "{'descr': '<f2', 'fortran_order': False, 'shape': (50, 2), }";
    std::fs::write(d.join("half.npy"), raw_npy(half, &[0; 200])).unwrap();
    std::fs::write(d.join("garbage.npy"), raw_npy("{garbage: 1 ((", &data)).unwrap();
    std::fs::create_dir_all(d.join("dir.npy")).unwrap();
    std::fs::create_dir_all(d.join("plain_dir")).unwrap();

    let o = assign_src(&d, "overflow.npy");
    one_line(
        &o,
        1,
        &["overflow.npy: the header's shape (9223372036854775808, 2) is impossibly large"],
    );
    let o = assign_src(&d, "wrap.npy");
    one_line(&o, 1, &["wrap.npy: the header's shape", "impossibly large"]);
    let o = assign_src(&d, "long.npy");
    one_line(
        &o,
        1,
        &["long.npy: the header's shape (1000000000000, 2) needs 16000000000000 bytes"],
    );
    let o = assign_src(&d, "f16l.npy");
    one_line(
        &o,
        1,
        &["f16l.npy: dtype float128/longdouble ('<f16') is not supported"],
    );
    let o = assign_src(&d, "half.npy");
    one_line(&o, 1, &["half.npy: dtype float16 ('<f2') is not supported"]);
    let o = assign_src(&d, "garbage.npy");
    let err = one_line(
        &o,
        1,
        &["garbage.npy: not a valid .npy file: its header is not"],
    );
    assert!(
        !err.contains("-->") && !err.contains('^') && !err.contains('|'),
        "{err}"
    );
    for dir in ["dir.npy", "plain_dir"] {
        let o = assign_src(&d, dir);
        one_line(&o, 1, &[&format!("{dir}: is a directory")]);
    }
    if Path::new("/dev/null").exists() {
        let o = assign_src(&d, "/dev/null");
        one_line(&o, 1, &["/dev/null: is not a regular file"]);
    }
    std::fs::write(d.join("noext"), "1,2\n").unwrap();
    let o = assign_src(&d, "noext");
    one_line(&o, 1, &["noext: has no extension"]);
}

#[test]
fn permutation_entries_print_short_numbers() {
    let d = tempdir("audit_io", "perm");
    write_points(&d.join("x.npy"), &points(1));
    write_points(&d.join("y.npy"), &points(2));
    let mut p: Vec<f64> = (0..50).map(f64::from).collect();
    p[3] = 1e300;
    write_f64(&d.join("p.npy"), &[50], &p);
    std::fs::write(d.join("p.csv"), "0\n1\n\n1e300\n").unwrap();
    let energy = |perm: &str| {
        caustic(
            &[
                "energy", "--source", "x.npy", "--target", "y.npy", "--perm", perm,
            ],
            &d,
        )
    };
    let err = one_line(
        &energy("p.npy"),
        1,
        &["p.npy: entry 3 is 1e300, not an index"],
    );
    assert!(err.len() < 200, "{err}");
    one_line(
        &energy("p.csv"),
        1,
        &["p.csv: line 4 is 1e300, not an index"],
    );
}

// ------------------------------------------------------------------------------ outputs

#[test]
fn csv_outputs_are_csv_and_read_back_other_extensions_are_refused() {
    let d = tempdir("audit_io", "out");
    write_points(&d.join("x.npy"), &points(1));
    write_points(&d.join("y.npy"), &points(2));
    let o = caustic(
        &[
            "assign", "--source", "x.npy", "--target", "y.npy", "--out", "p.npy",
        ],
        &d,
    );
    succeeded(&o);
    let o = caustic(
        &[
            "assign", "--source", "x.npy", "--target", "y.npy", "--out", "p.csv",
        ],
        &d,
    );
    succeeded(&o);
    let (_, npy) = read_i64(&d.join("p.npy"));
    let csv: Vec<i64> = std::fs::read_to_string(d.join("p.csv"))
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(csv, npy);
    // the tool reads its own CSV output back
    let o = caustic(
        &[
            "energy", "--source", "x.npy", "--target", "y.npy", "--perm", "p.csv", "--json",
        ],
        &d,
    );
    succeeded(&o);

    // sample to CSV: x,y rows that equal the .npy output exactly
    image::GrayImage::from_raw(2, 2, vec![255, 10, 40, 200])
        .unwrap()
        .save(d.join("t.png"))
        .unwrap();
    for out in ["s.npy", "s.csv"] {
        let o = caustic(
            &["sample", "--image", "t.png", "--count", "300", "--out", out],
            &d,
        );
        succeeded(&o);
    }
    let (shape, npy) = read_f64(&d.join("s.npy"));
    assert_eq!(shape, [300, 2]);
    let csv: Vec<f64> = std::fs::read_to_string(d.join("s.csv"))
        .unwrap()
        .lines()
        .flat_map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(csv, npy);
    let o = caustic(
        &["assign", "--source", "s.csv", "--target", "s.npy", "--json"],
        &d,
    );
    succeeded(&o);

    // a name that would not read back is refused before any work
    for out in ["p.dat", "p"] {
        let o = caustic(
            &[
                "assign", "--source", "x.npy", "--target", "y.npy", "--out", out,
            ],
            &d,
        );
        one_line(&o, 1, &[&format!("{out}: "), ".npy"]);
        assert!(!d.join(out).exists());
    }
}

// ----------------------------------------------------------------------- command line

#[test]
fn a_missing_subcommand_is_a_usage_error() {
    let d = std::env::temp_dir();
    for args in [&[][..], &["bench"][..]] {
        let o = caustic(args, &d);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(o.stdout.is_empty(), "{args:?}: help goes to stderr");
        assert!(String::from_utf8_lossy(&o.stderr).contains("Usage"));
    }
    for args in [
        &["--help"][..],
        &["--version"][..],
        &["bench", "--help"][..],
    ] {
        let o = caustic(args, &d);
        assert_eq!(o.status.code(), Some(0), "{args:?}");
        assert!(!o.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn negative_numbers_reach_the_range_check() {
    let d = tempdir("audit_io", "hyphen");
    image::GrayImage::from_raw(2, 2, vec![255; 4])
        .unwrap()
        .save(d.join("ok.png"))
        .unwrap();
    let sample = |extra: &[&str]| {
        let mut args = vec!["sample", "--image", "ok.png", "--out", "s.npy"];
        args.extend_from_slice(extra);
        caustic(&args, &d)
    };
    for (args, flag) in [
        (&["--count", "5", "--seed", "-1"][..], "--seed"),
        (&["--count", "5", "--seed", "-1e3"][..], "--seed"),
        (&["--count", "-1e3"][..], "--count"),
        (&["--count", "-1"][..], "--count"),
    ] {
        let err = one_line(&sample(args), 2, &[flag, "must be a whole number from"]);
        assert!(!err.contains("unexpected argument"), "{err}");
    }
    assert!(!d.join("s.npy").exists());
}

#[test]
fn text_too_long_for_the_canvas_says_so() {
    let d = tempdir("audit_io", "text");
    let text = "W".repeat(5000);
    let o = caustic(
        &[
            "target", "--text", &text, "--size", "64x64", "--out", "t.png",
        ],
        &d,
    );
    let err = one_line(&o, 1, &["--text", "too long for a 64×64 canvas"]);
    assert!(!err.contains("every pixel is zero"), "{err}");
    assert!(!d.join("t.png").exists());
}

/// Whole numbers written with an exponent (`1e3`) are counts too; fractions are not.
#[test]
fn counts_may_use_exponent_form() {
    let d = tempdir("audit_io", "exp_count");
    let t = caustic(
        &[
            "target", "--shape", "heart", "--size", "32x32", "--out", "h.png",
        ],
        &d,
    );
    succeeded(&t);
    let o = caustic(
        &[
            "sample", "--image", "h.png", "--count", "1e3", "--out", "s.npy",
        ],
        &d,
    );
    succeeded(&o);
    assert_eq!(read_f64(&d.join("s.npy")).0, vec![1000, 2]);
    let o = caustic(
        &[
            "sample", "--image", "h.png", "--count", "2.5", "--out", "t.npy",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(!d.join("t.npy").exists());
}
