//! Regression tests of the CLI audit (/tmp/cli-audit/report.md) for `assign`, `energy`,
//! `tps`, `refine` and `bench`: D2 (dense sizes), D3 (hangs), D4 (overflowing coordinates),
//! D5 (NaN splines), D10 (long numbers) and D11 (negative numbers in exponent form).

mod common;
use common::*;

use std::path::Path;

fn scaled(p: &[[f64; 2]], s: f64) -> Vec<[f64; 2]> {
    p.iter().map(|q| [q[0] * s, q[1] * s]).collect()
}
/// The run failed with `code`, one line on stderr containing every one of `names`, nothing
/// on stdout and no file `out` (relative to `d`).
fn fails(d: &Path, args: &[&str], out: &str, code: i32, names: &[&str]) -> String {
    let _ = std::fs::remove_file(d.join(out));
    let o = caustic(args, d);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(err.starts_with("caustic: "), "{err}");
    for n in names {
        assert!(err.contains(n), "{args:?}: '{err}' does not contain '{n}'");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "{args:?} printed on stdout");
    assert!(!d.join(out).exists(), "{args:?} left an output file");
    err
}

/// No run of `k` or more digits in `s` (the `{}` of a huge f64 spells out hundreds).
fn no_long_digit_runs(s: &str, k: usize) -> bool {
    let mut run = 0;
    for c in s.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run >= k {
            return false;
        }
    }
    true
}

const METHODS: [&str; 5] = ["greedy", "paper-greedy", "lap", "emd", "sinkhorn"];

#[test]
fn coordinates_whose_squares_overflow_are_rejected_naming_the_file() {
    let d = tempdir("audit_assign", "overflow");
    let good = halton_unit(10, 0);
    write_points(&d.join("good.npy"), &good);
    // the audit's hang_src.npy: greedy and lap never finished on it
    let mut hang = halton_unit(10, 50);
    hang[0] = [1e308, -1e308];
    write_points(&d.join("hang.npy"), &hang);
    // all1e200.npy: exit 0 with E = inf and a 200-digit L
    write_points(&d.join("big.npy"), &scaled(&halton_unit(10, 50), 1e200));
    for method in METHODS {
        let run = |src: &str, tgt: &str, names: &[&str]| {
            fails(
                &d,
                &[
                    "assign", "--source", src, "--target", tgt, "--method", method, "--out",
                    "p.npy",
                ],
                "p.npy",
                1,
                names,
            )
        };
        run(
            "hang.npy",
            "good.npy",
            &["hang.npy: point 0 = (1e308, -1e308) has a coordinate of magnitude above 1e150"],
        );
        let err = run(
            "good.npy",
            "big.npy",
            &["big.npy: point 0 = (", "e199, ", "above 1e150"],
        );
        // sinkhorn said "cost entry (0, 0) is NaN: costs must be finite"
        assert!(!err.contains("cost entry"), "{err}");
    }
    let perm: Vec<f64> = (0..10).map(|i| i as f64).collect();
    write_f64(&d.join("id.npy"), &[10], &perm);
    fails(
        &d,
        &[
            "energy", "--source", "good.npy", "--target", "big.npy", "--perm", "id.npy", "--json",
        ],
        "none",
        1,
        &["big.npy: point 0 = (", "above 1e150"],
    );
}

#[test]
fn sets_too_large_for_dense_matrices_are_rejected_naming_the_file() {
    let d = tempdir("audit_assign", "dense");
    let m = caustic_assign::MAX_DENSE_POINTS + 1;
    write_points(&d.join("a.npy"), &halton_unit(m, 0));
    write_points(&d.join("b.npy"), &halton_unit(m, 7));
    for method in METHODS {
        fails(
            &d,
            &[
                "assign", "--source", "a.npy", "--target", "b.npy", "--method", method, "--out",
                "p.npy",
            ],
            "p.npy",
            1,
            &[
                "a.npy: has 16385 points: ",
                method,
                "at most 16384 points are supported",
            ],
        );
    }
    // a transport between different sizes: the product of the sizes counts
    write_points(&d.join("c.npy"), &halton_unit(m + 300, 9));
    for method in ["emd", "sinkhorn"] {
        fails(
            &d,
            &[
                "assign", "--source", "a.npy", "--target", "c.npy", "--method", method, "--out",
                "p.npy",
            ],
            "p.npy",
            1,
            &[
                "c.npy: 16385 source × 16685 target points are too many for",
                method,
            ],
        );
    }
    // the spline's dense (n+6)² solve: faer panicked with an AllocError at 300000 centers
    write_points(&d.join("x.npy"), &halton_unit(10, 3));
    fails(
        &d,
        &[
            "tps",
            "--centers",
            "a.npy",
            "--values",
            "b.npy",
            "--eval",
            "x.npy",
            "--out",
            "y.npy",
        ],
        "y.npy",
        1,
        &[
            "a.npy: has 16385 centers",
            "at most 16384 centers are supported",
        ],
    );
}

#[test]
fn tps_never_writes_nan_for_tiny_centers_or_far_points() {
    let d = tempdir("audit_assign", "tps");
    let c = halton_unit(30, 0);
    let v: Vec<[f64; 2]> = c
        .iter()
        .map(|p| [p[0] + 0.1 * p[1], p[1] - 0.05 * p[0]])
        .collect();
    write_points(&d.join("c.npy"), &c);
    write_points(&d.join("v.npy"), &v);
    write_points(&d.join("x.npy"), &halton_unit(100, 40));
    // tc_tiny.npy: centers scaled by 1e-200 gave 200 of 200 values NaN with exit 0
    write_points(&d.join("tiny.npy"), &scaled(&c, 1e-200));
    fails(
        &d,
        &[
            "tps",
            "--centers",
            "tiny.npy",
            "--values",
            "v.npy",
            "--eval",
            "x.npy",
            "--out",
            "y.npy",
        ],
        "y.npy",
        1,
        &[
            "tiny.npy: the centers span only ",
            "below the supported 1e-100",
        ],
    );
    // tx_huge.npy: evaluation points near 1e300
    write_points(&d.join("far.npy"), &scaled(&halton_unit(100, 40), 1e300));
    fails(
        &d,
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "v.npy",
            "--eval",
            "far.npy",
            "--out",
            "y.npy",
        ],
        "y.npy",
        1,
        &[
            "far.npy: point 0 = (",
            "e299, ",
            "is too far from the centers",
        ],
    );
    // inside the limits the output is finite
    let mut near = halton_unit(100, 40);
    near[7] = [1e90, -1e90];
    write_points(&d.join("near.npy"), &near);
    let o = caustic(
        &[
            "tps",
            "--centers",
            "c.npy",
            "--values",
            "v.npy",
            "--eval",
            "near.npy",
            "--out",
            "y.npy",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (shape, y) = read_f64(&d.join("y.npy"));
    assert_eq!(shape, vec![100, 2]);
    assert!(y.iter().all(|v| v.is_finite()), "{y:?}");
}

#[test]
fn bench_rejects_sizes_below_the_minimum_and_zero_reps_and_writes_nothing() {
    let d = tempdir("audit_assign", "bench");
    // --sizes 1 printed NaN%, wrote recovery.json with nulls and hung drawing the plot
    for sizes in ["1", "50,3", "0"] {
        let err = fails(
            &d,
            &[
                "bench", "recovery", "--sizes", sizes, "--seeds", "1", "--betas", "4e-4", "--out",
                "bn",
            ],
            "bn",
            1,
            &["--sizes ", "recovery needs at least 4 points"],
        );
        assert!(!err.contains("NaN"), "{err}");
    }
    fails(
        &d,
        &[
            "bench", "recovery", "--sizes", "20000", "--seeds", "1", "--out", "bn",
        ],
        "bn",
        1,
        &["--sizes 20000", "at most 16384"],
    );
    fails(
        &d,
        &[
            "bench", "runtime", "--sizes", "10", "--reps", "0", "--out", "bn",
        ],
        "bn",
        1,
        &["--reps must be at least 1"],
    );
    // the smallest accepted size runs to the end and writes both files
    let o = caustic(
        &[
            "bench", "recovery", "--sizes", "4", "--seeds", "1", "--betas", "4e-4", "--out", "ok",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("ok/recovery.json").is_file() && d.join("ok/recovery.png").is_file());
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("ok/recovery.json")).unwrap()).unwrap();
    for row in v["rows"].as_array().unwrap() {
        assert!(row["mean_score"].is_f64(), "{row}");
    }
}

#[test]
fn negative_numbers_in_exponent_form_reach_the_range_checks() {
    let d = tempdir("audit_assign", "flags");
    write_points(&d.join("a.npy"), &halton_unit(10, 0));
    write_points(&d.join("b.npy"), &halton_unit(10, 20));
    let perm: Vec<f64> = (0..10).map(|i| i as f64).collect();
    write_f64(&d.join("id.npy"), &[10], &perm);
    let assign = |extra: &[&str], names: &[&str]| {
        let mut args = vec![
            "assign", "--source", "a.npy", "--target", "b.npy", "--out", "p.npy",
        ];
        args.extend_from_slice(extra);
        fails(&d, &args, "p.npy", 1, names);
    };
    // "unexpected argument '-1' found" before
    assign(&["--beta", "-1e-5"], &["--beta -1e-5 is outside [0, 1]"]);
    assign(&["--beta", "-inf"], &["--beta -inf is outside [0, 1]"]);
    // 301 digits before
    assign(&["--beta", "1e300"], &["--beta 1e300 is outside [0, 1]"]);
    assign(
        &["--method", "sinkhorn", "--reg", "-1e-3"],
        &["--reg -0.001 must be positive and finite"],
    );
    fails(
        &d,
        &[
            "energy", "--source", "a.npy", "--target", "b.npy", "--perm", "id.npy", "--beta",
            "-1e-5",
        ],
        "none",
        1,
        &["--beta -1e-5 is outside [0, 1]"],
    );
    // an invalid integer is clap's message about the flag, not "unexpected argument"
    let err = fails(
        &d,
        &[
            "assign", "--source", "a.npy", "--target", "b.npy", "--seed", "-1", "--out", "p.npy",
        ],
        "p.npy",
        2,
        &["--seed"],
    );
    assert!(!err.contains("unexpected argument"), "{err}");
    let err = fails(
        &d,
        &[
            "refine", "--from", "a.npy", "--to", "b.npy", "--seed", "-1", "--out", "p.npy",
        ],
        "p.npy",
        2,
        &["--seed"],
    );
    assert!(!err.contains("unexpected argument"), "{err}");
    // tps
    write_points(&d.join("c.npy"), &halton_unit(30, 0));
    write_points(&d.join("v.npy"), &halton_unit(30, 5));
    let tps = [
        "tps",
        "--centers",
        "c.npy",
        "--values",
        "v.npy",
        "--eval",
        "a.npy",
        "--out",
        "y.npy",
    ];
    let mut args = tps.to_vec();
    args.extend(["--smoothing", "-1e-3"]);
    fails(
        &d,
        &args,
        "y.npy",
        1,
        &["--smoothing -0.001 must be finite and non-negative"],
    );
    // λ = 1e-300 was printed as 0.000…0001 (300 digits)
    let mut args = tps.to_vec();
    args.extend(["--smoothing", "1e-300"]);
    let o = caustic(&args, &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("λ = 1e-300,"), "{}", stderr(&o));
    // bench
    fails(
        &d,
        &[
            "bench", "recovery", "--sizes", "10", "--betas", "-4e-4", "--out", "bn",
        ],
        "bn",
        1,
        &["--betas -0.0004 is outside [0, 1]"],
    );
    fails(
        &d,
        &[
            "bench", "recovery", "--sizes", "10", "--betas", "1e300", "--out", "bn",
        ],
        "bn",
        1,
        &["--betas 1e300 is outside [0, 1]"],
    );
}

#[test]
fn human_output_of_large_valid_coordinates_stays_short() {
    let d = tempdir("audit_assign", "human");
    // x50_1e20.npy printed E = 13627879672122863616.000000 (S = 666846042910153768960.000000 …)
    write_points(&d.join("a.npy"), &scaled(&halton_unit(20, 0), 1e20));
    write_points(&d.join("b.npy"), &scaled(&halton_unit(20, 30), 1e20));
    for method in METHODS {
        let o = caustic(
            &[
                "assign", "--source", "a.npy", "--target", "b.npy", "--method", method,
            ],
            &d,
        );
        let err = stderr(&o);
        assert!(o.status.success(), "{method}: {err}");
        assert!(
            err.contains("e19") || err.contains("e20"),
            "{method}: {err}"
        );
        assert!(no_long_digit_runs(&err, 16), "{method}: {err}");
    }
    let o = caustic(
        &[
            "assign", "--source", "a.npy", "--target", "b.npy", "--out", "p.npy",
        ],
        &d,
    );
    assert!(o.status.success());
    let o = caustic(
        &[
            "energy", "--source", "a.npy", "--target", "b.npy", "--perm", "p.npy",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(no_long_digit_runs(&stderr(&o), 16), "{}", stderr(&o));
    // refine at 1e140 printed a 150-digit displacement
    write_points(&d.join("i.npy"), &scaled(&halton_unit(20, 0), 1e140));
    write_points(&d.join("t.npy"), &scaled(&halton_unit(20, 30), 1e140));
    let o = caustic(
        &[
            "refine", "--from", "i.npy", "--to", "t.npy", "--out", "h.npy",
        ],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("e140"), "{}", stderr(&o));
    assert!(no_long_digit_runs(&stderr(&o), 16), "{}", stderr(&o));
}
