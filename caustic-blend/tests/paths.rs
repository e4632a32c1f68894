//! Paths (paper Eq. 1–2): the natural cubic spline against scipy's CubicSpline, its defining
//! properties, the linear fallback, and arc lengths against scipy's quad and a dense polyline.

use caustic_blend::{Path, linear};
use proptest::prelude::*;

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("fixtures/spline.json")).unwrap()
}

fn pt(v: &serde_json::Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

#[test]
fn spline_matches_scipy_natural_cubic_spline() {
    let f = fixture();
    let cases = f["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 40);
    for c in cases {
        let p = Path::new(pt(&c["a"]), pt(&c["y"]), pt(&c["g"]));
        for (t, q) in c["t"]
            .as_array()
            .unwrap()
            .iter()
            .zip(c["q"].as_array().unwrap())
        {
            let (t, q) = (t.as_f64().unwrap(), pt(q));
            let got = p.spline(t);
            let err = (got[0] - q[0]).hypot(got[1] - q[1]);
            assert!(err < 1e-12, "t = {t}: {got:?} vs scipy {q:?}");
        }
    }
}

#[test]
fn arc_length_matches_scipy_quad() {
    let f = fixture();
    for c in f["cases"].as_array().unwrap() {
        let p = Path::new(pt(&c["a"]), pt(&c["y"]), pt(&c["g"]));
        let (w, t) = (c["w"].as_f64().unwrap(), c["t_len"].as_f64().unwrap());
        let want = c["length"].as_f64().unwrap();
        let got = p.length(t, w);
        assert!(
            (got - want).abs() <= 1e-9 * want.max(1e-3),
            "length {got} vs scipy {want} (w = {w}, t = {t})"
        );
    }
}

/// The oracle: a polyline through 20 000 points of the path.
fn polyline_length(p: &Path, t: f64, w: f64) -> f64 {
    let n = 20_000;
    let mut prev = p.at(0.0, w);
    let mut total = 0.0;
    for k in 1..=n {
        let q = p.at(t * k as f64 / n as f64, w);
        total += (q[0] - prev[0]).hypot(q[1] - prev[1]);
        prev = q;
    }
    total
}

#[test]
fn arc_length_matches_a_dense_polyline() {
    let cases = [
        ([0.0, 0.0], [1.0, 1.0], [2.0, 0.0]),
        ([0.0, 0.0], [0.9, 0.05], [1.0, 0.0]),
        ([-1.0, 0.3], [0.2, -0.8], [0.5, 0.9]),
    ];
    for (a, y, g) in cases {
        let p = Path::new(a, y, g);
        for w in [0.0, 0.3, 0.5, 1.0] {
            for t in [0.2, 0.55, 1.0] {
                let (got, want) = (p.length(t, w), polyline_length(&p, t, w));
                assert!(
                    (got - want).abs() < 1e-6 * want,
                    "{got} vs {want} (w {w}, t {t})"
                );
            }
        }
    }
}

#[test]
fn spline_interpolates_its_control_points_at_chordal_parameters() {
    let (a, y, g) = ([0.1, -0.2], [0.7, 0.4], [-0.3, 0.9]);
    let p = Path::new(a, y, g);
    let d1 = (y[0] - a[0]).hypot(y[1] - a[1]);
    let t1 = d1 / p.chord_length();
    let q = p.spline(t1);
    assert!((q[0] - y[0]).abs() < 1e-14 && (q[1] - y[1]).abs() < 1e-14);
    assert_eq!(p.spline(0.0), a);
    let end = p.spline(1.0);
    assert!((end[0] - g[0]).abs() < 1e-15 && (end[1] - g[1]).abs() < 1e-15);
}

#[test]
fn spline_has_natural_ends_and_is_c2_at_the_knot() {
    let p = Path::new([0.0, 0.0], [1.0, 2.0], [3.0, 1.0]);
    let t1 = 5f64.sqrt() / p.chord_length();
    let h = 1e-4;
    let second = |t: f64| {
        let (a, b, c) = (p.spline(t - h), p.spline(t), p.spline(t + h));
        [
            (a[0] - 2.0 * b[0] + c[0]) / (h * h),
            (a[1] - 2.0 * b[1] + c[1]) / (h * h),
        ]
    };
    // natural boundary: S'' = 0 at both ends (one-sided: S'' is linear on each piece)
    let s0 = second(h);
    let s1 = second(1.0 - h);
    let scale = second(t1);
    assert!(
        scale[0].abs() + scale[1].abs() > 1.0,
        "the knot has curvature"
    );
    for s in [s0, s1] {
        assert!(s[0].abs() < 1e-2 * scale[0].abs().max(1.0) + 2e-3);
        assert!(s[1].abs() < 1e-2 * scale[1].abs().max(1.0) + 2e-3);
    }
    // C¹ at the knot: one-sided velocities agree
    let (l, r) = (p.velocity(t1 - 1e-12, 1.0), p.velocity(t1 + 1e-12, 1.0));
    assert!((l[0] - r[0]).abs() < 1e-8 && (l[1] - r[1]).abs() < 1e-8);
    // velocity is the derivative of the position
    for t in [0.1, 0.5, 0.9] {
        let (a, b) = (p.at(t - 1e-6, 0.4), p.at(t + 1e-6, 0.4));
        let v = p.velocity(t, 0.4);
        assert!(((b[0] - a[0]) / 2e-6 - v[0]).abs() < 1e-5);
        assert!(((b[1] - a[1]) / 2e-6 - v[1]).abs() < 1e-5);
    }
}

#[test]
fn coincident_control_points_fall_back_to_the_line() {
    for (a, y, g) in [
        ([0.0, 0.0], [0.0, 0.0], [1.0, 2.0]),
        ([0.0, 0.0], [1.0, 2.0], [1.0, 2.0]),
        ([0.5, 0.5], [0.5, 0.5], [0.5, 0.5]),
        ([0.0, 0.0], [1e-300, 0.0], [1.0, 0.0]),
    ] {
        let p = Path::new(a, y, g);
        assert!(p.is_linear(), "{a:?} {y:?} {g:?}");
        for t in [0.0, 0.3, 1.0] {
            assert_eq!(p.at(t, 0.7), linear(a, g, t));
            assert!(p.at(t, 0.7).iter().all(|v| v.is_finite()));
        }
    }
    assert!(!Path::new([0.0, 0.0], [1.0, 0.1], [2.0, 0.0]).is_linear());
}

#[test]
fn w_zero_is_linear_and_w_one_is_the_spline() {
    let p = Path::new([0.0, 0.0], [1.0, 1.5], [2.0, 0.0]);
    for t in [0.1, 0.4, 0.8] {
        assert_eq!(p.at(t, 0.0), linear([0.0, 0.0], [2.0, 0.0], t));
        assert_eq!(p.at(t, 1.0), p.spline(t));
        let (l, s, m) = (p.at(t, 0.0), p.spline(t), p.at(t, 0.25));
        assert!((m[1] - (0.75 * l[1] + 0.25 * s[1])).abs() < 1e-15);
        // the linear path's length is the chord's share, exactly (no quadrature)
        assert_eq!(p.length(t, 0.0), t * 2.0);
    }
}

/// t = 0 is the source and t = 1 the target bit for bit whatever w, although the blend
/// (1 − w)·p + w·q of two equal points rounds; 0 < t < 1 is that blend, unchanged.
#[test]
fn the_ends_are_exact_for_every_w() {
    let p = Path::new([0.1, 0.2], [1.0, 1.0], [2.0, 0.0]);
    let (v, w) = (0.7, 0.3);
    assert_ne!(v * 0.1 + w * 0.1, 0.1); // what the blend alone gives
    assert_eq!(p.at(0.0, w), [0.1, 0.2]);
    assert_eq!(p.at(1.0, w), [2.0, 0.0]);
    for k in 0..200 {
        let a = [0.1 + k as f64 * 0.0137, -0.3 - k as f64 * 0.0071];
        let g = [a[1] * 3.1, a[0] * 0.7];
        let p = Path::new(a, [a[0] + 0.5, a[1] - 0.2], g);
        for w in [0.1, 0.3, 0.5, 0.7, 0.9, 1.0] {
            assert_eq!(p.at(0.0, w), a, "{k} {w}");
            assert_eq!(p.at(1.0, w), g, "{k} {w}");
            for t in [1e-300, 0.25, 0.5, 1.0 - f64::EPSILON] {
                let (l, q) = (linear(a, g, t), p.spline(t));
                let want = [(1.0 - w) * l[0] + w * q[0], (1.0 - w) * l[1] + w * q[1]];
                assert_eq!(p.at(t, w), want);
            }
        }
    }
}

proptest! {
    #[test]
    fn ends_are_the_control_points(
        a in prop::array::uniform2(-10.0f64..10.0),
        y in prop::array::uniform2(-10.0f64..10.0),
        g in prop::array::uniform2(-10.0f64..10.0),
        w in 0.0f64..=1.0,
    ) {
        let p = Path::new(a, y, g);
        // exactly (DESIGN §2)
        prop_assert_eq!(p.at(0.0, w), a);
        prop_assert_eq!(p.at(1.0, w), g);
        // the path never leaves a generous hull of its control points (no blow-up)
        let span = (0..2).map(|d| a[d].max(y[d]).max(g[d]) - a[d].min(y[d]).min(g[d])).fold(0.0, f64::max);
        for k in 0..=10 {
            let q = p.at(k as f64 / 10.0, w);
            for d in 0..2 {
                prop_assert!(q[d] >= a[d].min(y[d]).min(g[d]) - span - 1e-9);
                prop_assert!(q[d] <= a[d].max(y[d]).max(g[d]) + span + 1e-9);
            }
        }
    }

    #[test]
    fn length_is_monotone_and_bounded_below_by_the_chord(
        a in prop::array::uniform2(-1.0f64..1.0),
        y in prop::array::uniform2(-1.0f64..1.0),
        g in prop::array::uniform2(-1.0f64..1.0),
        w in 0.0f64..=1.0,
        t in 0.05f64..=1.0,
    ) {
        let p = Path::new(a, y, g);
        let (l1, l2) = (p.length(t * 0.5, w), p.length(t, w));
        prop_assert!(l1 <= l2 + 1e-12);
        let e = p.at(t, w);
        let chord = (e[0] - a[0]).hypot(e[1] - a[1]);
        prop_assert!(l2 >= chord * (1.0 - 1e-9) - 1e-12);
    }
}
