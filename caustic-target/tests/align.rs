//! Alignment: means, 3σ intervals, rotation, user affine, the fit into [−1, 1]², transforms
//! that map back, and bad inputs.

use caustic_target::{Affine2, Align, Side, Spread, TargetError};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// An anisotropic Gaussian-ish cloud: center c, std devs (sx, sy), rotated by `angle`.
fn cloud(n: usize, c: [f64; 2], sx: f64, sy: f64, angle: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (s, co) = angle.sin_cos();
    (0..n)
        .map(|_| {
            // sum of uniforms: cheap, bounded, roughly normal
            let g = |rng: &mut ChaCha8Rng| {
                (0..4).map(|_| rng.random_range(-1.0..1.0)).sum::<f64>() * 0.866
            };
            let (x, y) = (g(&mut rng) * sx, g(&mut rng) * sy);
            [c[0] + co * x - s * y, c[1] + s * x + co * y]
        })
        .collect()
}

fn in_unit_box(points: &[[f64; 2]]) -> bool {
    points
        .iter()
        .all(|p| p[0].abs() <= 1.0 && p[1].abs() <= 1.0)
}

fn max_abs(points: &[[f64; 2]]) -> f64 {
    points
        .iter()
        .flat_map(|p| [p[0].abs(), p[1].abs()])
        .fold(0.0, f64::max)
}

/// The principal-axis angle of a set, in (−π/2, π/2].
fn principal_angle(points: &[[f64; 2]]) -> f64 {
    let m = points.len() as f64;
    let c = points
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / m, a[1] + p[1] / m]);
    let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        xx += dx * dx;
        xy += dx * dy;
        yy += dy * dy;
    }
    0.5 * (2.0 * xy).atan2(xx - yy)
}

fn angle_diff(a: f64, b: f64) -> f64 {
    // axes are defined up to π
    let d = (a - b).rem_euclid(std::f64::consts::PI);
    d.min(std::f64::consts::PI - d)
}

#[test]
fn means_and_three_sigma_match_and_everything_lands_in_the_unit_box() {
    let a = cloud(3000, [40.0, -7.0], 3.0, 1.0, 0.4, 1);
    let b = cloud(2000, [0.3, 0.1], 0.05, 0.2, -1.0, 2);
    let al = Align::new().angle(0.7).align(&a, &b).unwrap();
    let sa = Spread::of(&al.source, Side::Source).unwrap();
    let sb = Spread::of(&al.target, Side::Target).unwrap();
    // in the common frame the target's mean is the source's and its σ too (so are 3σ)
    assert!((sa.mean[0] - sb.mean[0]).abs() < 1e-12 && (sa.mean[1] - sb.mean[1]).abs() < 1e-12);
    assert!(
        (3.0 * sa.sigma - 3.0 * sb.sigma).abs() < 1e-12,
        "{} vs {}",
        sa.sigma,
        sb.sigma
    );
    assert!(in_unit_box(&al.source) && in_unit_box(&al.target));
    // the longer side of the joint box spans [−1, 1] exactly
    let all: Vec<[f64; 2]> = al.source.iter().chain(&al.target).copied().collect();
    assert!((max_abs(&all) - 1.0).abs() < 1e-12);
    let (lo, hi) = all
        .iter()
        .fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        });
    assert!(
        (lo[0] + hi[0]).abs() < 1e-12 && (lo[1] + hi[1]).abs() < 1e-12,
        "box not centered"
    );
    // the spreads reported are of the inputs
    assert_eq!(al.source_spread, Spread::of(&a, Side::Source).unwrap());
    assert_eq!(al.target_spread, Spread::of(&b, Side::Target).unwrap());
}

#[test]
fn spread_is_the_principal_standard_deviation() {
    // points (±2, 0) and (0, ±1): covariance diag(2, 0.5), σ = √2
    let s = Spread::of(
        &[[2.0, 0.0], [-2.0, 0.0], [0.0, 1.0], [0.0, -1.0]],
        Side::Target,
    )
    .unwrap();
    assert_eq!(s.mean, [0.0, 0.0]);
    assert!((s.sigma - 2f64.sqrt()).abs() < 1e-15);
    // rotation-invariant
    let r = Affine2::rotate(0.9);
    let rotated: Vec<_> = [[2.0, 0.0], [-2.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
        .map(|p| r.apply(p))
        .to_vec();
    let t = Spread::of(&rotated, Side::Target).unwrap();
    assert!((t.sigma - 2f64.sqrt()).abs() < 1e-14);
}

// Squared deviations used to overflow (σ = 0 or NaN → 0) above ~1e154 and underflow below
// ~1e-162, and the coordinate sum made the mean ∞ near 1e308.
#[test]
fn spread_is_right_at_every_finite_scale() {
    let unit = cloud(500, [3.0, -1.0], 2.0, 0.5, 0.3, 7);
    let s1 = Spread::of(&unit, Side::Source).unwrap();
    for k in [-1060, -1000, -700, -401, 401, 600, 900, 1018] {
        let f = |v: f64| v * 2f64.powi(k / 2) * 2f64.powi(k - k / 2);
        let pts: Vec<[f64; 2]> = unit.iter().map(|p| [f(p[0]), f(p[1])]).collect();
        let s = Spread::of(&pts, Side::Source).unwrap();
        // below ~2^-1022 the points themselves are subnormal and lose bits
        let tol = if k < -1000 { 1e-3 } else { 1e-14 };
        assert!((s.sigma / f(s1.sigma) - 1.0).abs() < tol, "2^{k}: {s:?}");
        for d in 0..2 {
            assert!(
                (s.mean[d] / f(s1.mean[d]) - 1.0).abs() < tol,
                "2^{k}: {s:?}"
            );
        }
    }
    // A mean near f64::MAX and a spread along the small axis only.
    let s = Spread::of(&[[1e308, 0.0], [1e308, 1.0]], Side::Source).unwrap();
    assert_eq!(
        s,
        Spread {
            mean: [1e308, 0.5],
            sigma: 0.5
        }
    );
    let s = Spread::of(
        &[[f64::MAX, -f64::MAX], [-f64::MAX, -f64::MAX]],
        Side::Target,
    );
    assert_eq!(
        s.unwrap(),
        Spread {
            mean: [0.0, -f64::MAX],
            sigma: f64::MAX
        }
    );
    // σ itself beyond f64::MAX is an error, not ∞.
    assert_eq!(
        Spread::of(
            &[[f64::MAX, f64::MAX], [-f64::MAX, -f64::MAX]],
            Side::Target
        ),
        Err(TargetError::SpreadOverflow(Side::Target))
    );
    // det M over- or underflowing used to count as singular.
    for f in [1e200, 1e-200, 1e300] {
        let inv = Affine2::new([[f, 2.0 * f], [0.5 * f, -f]], [f, 0.0])
            .inverse()
            .unwrap();
        let want = [[0.5 / f, 1.0 / f], [0.25 / f, -0.5 / f]];
        for (r, w) in inv.matrix.iter().flatten().zip(want.iter().flatten()) {
            assert!((r / w - 1.0).abs() < 1e-15, "{f}: {inv:?}");
        }
    }
    assert_eq!(Affine2::scale(1e-310).inverse(), None); // 1e310 overflows
    assert_eq!(
        Affine2::new([[1e200, 1e200], [1e200, 1e200]], [0.0; 2]).inverse(),
        None
    );
    // Alignment of a well-spread 1e200-scale source used to be DegenerateSpread.
    let big: Vec<[f64; 2]> = unit.iter().map(|p| [p[0] * 1e200, p[1] * 1e200]).collect();
    let b = cloud(300, [0.0, 0.0], 1.0, 1.0, 0.0, 8);
    let al = Align::new().align(&big, &b).unwrap();
    assert!(in_unit_box(&al.source) && in_unit_box(&al.target));
    let (sa, sb) = (
        Spread::of(&al.source, Side::Source).unwrap(),
        Spread::of(&al.target, Side::Target).unwrap(),
    );
    assert!((sa.sigma / sb.sigma - 1.0).abs() < 1e-12, "{sa:?} {sb:?}");
    // A box wider than f64::MAX still maps into [−1, 1]².
    let wide = [[-1e308, 0.0], [1e308, 0.0], [0.0, 1e308], [0.0, -1e308]];
    let al = Align::new().align(&wide, &wide).unwrap();
    assert!(in_unit_box(&al.source) && (al.source[1][0] - 1.0).abs() < 1e-15);
}

#[test]
fn the_target_is_rotated_by_the_user_angle() {
    let a = cloud(4000, [1.0, 2.0], 1.0, 1.0, 0.0, 3);
    let b = cloud(4000, [5.0, 5.0], 2.0, 0.3, 0.25, 4);
    let before = principal_angle(&b);
    for angle in [0.0, 0.5, -1.2, 3.0] {
        let al = Align::new().angle(angle).align(&a, &b).unwrap();
        let after = principal_angle(&al.target);
        assert!(
            angle_diff(after, before + angle) < 1e-9,
            "angle {angle}: {before} → {after}"
        );
    }
}

#[test]
fn transforms_are_the_documented_composition_and_map_back() {
    let a = cloud(500, [-3.0, 8.0], 0.5, 2.0, 1.0, 5);
    let b = cloud(700, [100.0, 50.0], 10.0, 10.0, 0.0, 6);
    let user = Affine2::new([[1.2, 0.3], [0.0, 0.8]], [0.1, -0.2]);
    let angle = 0.3;
    let al = Align::new()
        .angle(angle)
        .affine(user)
        .align(&a, &b)
        .unwrap();
    let (sa, sb) = (al.source_spread, al.target_spread);
    let k = sa.sigma / sb.sigma;
    let n = al.source_transform;
    // N is a uniform scale plus translation
    assert_eq!(n.matrix[0][1], 0.0);
    assert_eq!(n.matrix[0][0], n.matrix[1][1]);
    let (s, c) = f64::sin_cos(angle);
    for (i, p) in b.iter().enumerate() {
        // step 1–3: x = k R (p − μ_B); step 4: μ_A + U x
        let d = [p[0] - sb.mean[0], p[1] - sb.mean[1]];
        let x = [k * (c * d[0] - s * d[1]), k * (s * d[0] + c * d[1])];
        let ux = user.apply(x);
        let want = n.apply([sa.mean[0] + ux[0], sa.mean[1] + ux[1]]);
        let got = al.target[i];
        assert!(
            (got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12,
            "{i}"
        );
        let via = al.target_transform.apply(*p);
        assert!((via[0] - got[0]).abs() < 1e-12 && (via[1] - got[1]).abs() < 1e-12);
        let back = al.target_transform.inverse().unwrap().apply(got);
        assert!((back[0] - p[0]).abs() < 1e-9 && (back[1] - p[1]).abs() < 1e-9);
    }
    let inv = n.inverse().unwrap();
    for (p, q) in a.iter().zip(&al.source) {
        let back = inv.apply(*q);
        assert!((back[0] - p[0]).abs() < 1e-12 && (back[1] - p[1]).abs() < 1e-12);
    }
    assert!(in_unit_box(&al.source) && in_unit_box(&al.target));
}

#[test]
fn affine_algebra() {
    let f = Affine2::new([[2.0, 1.0], [-1.0, 3.0]], [0.5, -4.0]);
    let g = Affine2::rotate(0.4).then(&Affine2::translate([1.0, 1.0]));
    let p = [0.3, -0.7];
    let fg = f.then(&g);
    let direct = g.apply(f.apply(p));
    assert!(
        (fg.apply(p)[0] - direct[0]).abs() < 1e-14 && (fg.apply(p)[1] - direct[1]).abs() < 1e-14
    );
    let id = f.then(&f.inverse().unwrap());
    for (r, row) in id.matrix.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            assert!((v - if r == c { 1.0 } else { 0.0 }).abs() < 1e-14);
        }
    }
    assert!(id.translation.iter().all(|t| t.abs() < 1e-14));
    assert_eq!(Affine2::default(), Affine2::IDENTITY);
    assert!((f.determinant() - 7.0).abs() < 1e-15);
    assert!(
        Affine2::new([[1.0, 2.0], [2.0, 4.0]], [0.0, 0.0])
            .inverse()
            .is_none()
    );
    assert!(
        Affine2::new([[f64::NAN, 0.0], [0.0, 1.0]], [0.0, 0.0])
            .inverse()
            .is_none()
    );
    assert_eq!(
        Affine2::scale(2.0).apply_all(&[[1.0, 2.0]]),
        vec![[2.0, 4.0]]
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn alignment_invariants_hold_for_random_sets(
        seed in any::<u64>(), angle in -4.0f64..4.0,
        cx in -50.0f64..50.0, cy in -50.0f64..50.0, sx in 0.01f64..20.0, sy in 0.01f64..20.0,
    ) {
        let a = cloud(200, [cx, cy], sx, sy, seed as f64, seed);
        let b = cloud(300, [cy, cx], sy, sx * 0.5 + 0.01, -(seed as f64), seed ^ 1);
        let al = Align::new().angle(angle).align(&a, &b).unwrap();
        prop_assert!(in_unit_box(&al.source) && in_unit_box(&al.target));
        let all: Vec<[f64; 2]> = al.source.iter().chain(&al.target).copied().collect();
        prop_assert!((max_abs(&all) - 1.0).abs() < 1e-9);
        let sa = Spread::of(&al.source, Side::Source).unwrap();
        let sb = Spread::of(&al.target, Side::Target).unwrap();
        prop_assert!((sa.mean[0] - sb.mean[0]).abs() < 1e-9 && (sa.mean[1] - sb.mean[1]).abs() < 1e-9);
        prop_assert!((sa.sigma - sb.sigma).abs() < 1e-9 * sa.sigma.max(1.0));
    }
}

#[test]
fn bad_alignment_inputs_are_errors() {
    let a = cloud(10, [0.0, 0.0], 1.0, 1.0, 0.0, 1);
    let al = Align::new();
    assert_eq!(
        al.align(&[], &a),
        Err(TargetError::EmptyPoints(Side::Source))
    );
    assert_eq!(
        al.align(&a, &[]),
        Err(TargetError::EmptyPoints(Side::Target))
    );
    let mut bad = a.clone();
    bad[3] = [1.0, f64::NAN];
    assert!(matches!(
        al.align(&a, &bad),
        Err(TargetError::NonFinitePoint {
            side: Side::Target,
            index: 3,
            ..
        })
    ));
    assert!(matches!(
        al.align(&bad, &a),
        Err(TargetError::NonFinitePoint {
            side: Side::Source,
            index: 3,
            ..
        })
    ));
    let same = vec![[2.0, 2.0]; 5];
    assert_eq!(
        al.align(&a, &same),
        Err(TargetError::DegenerateSpread(Side::Target))
    );
    assert_eq!(
        al.align(&same, &a),
        Err(TargetError::DegenerateSpread(Side::Source))
    );
    assert!(matches!(
        Align::new().angle(f64::NAN).align(&a, &a),
        Err(TargetError::BadParameter { name: "angle", .. })
    ));
    let singular = Affine2::new([[1.0, 1.0], [1.0, 1.0]], [0.0, 0.0]);
    assert!(matches!(
        Align::new().affine(singular).align(&a, &a),
        Err(TargetError::BadAffine(_))
    ));
    let infinite = Affine2::new([[1.0, 0.0], [0.0, 1.0]], [f64::INFINITY, 0.0]);
    assert!(matches!(
        Align::new().affine(infinite).align(&a, &a),
        Err(TargetError::BadAffine(_))
    ));
}
