//! The spline's input limits (audit D2, D5): too many centers, centers spread too little, and
//! evaluation points too far away are typed errors; inside the limits every value is finite.

mod common;

use caustic_rbf::{
    MAX_CENTERS, MAX_EVAL_DISTANCE, MIN_CENTER_SPREAD, RbfError, ThinPlateSpline, Tps,
};
use common::uniform;
use proptest::prelude::*;

fn values(n: usize) -> Vec<[f64; 2]> {
    uniform(n, 99, [0.5, 0.5], 0.5)
}

#[test]
fn centers_spread_below_the_minimum_are_rejected() {
    // the audit's inputs/tc_tiny.npy: centers in the unit box scaled by 1e-200 fitted fine but
    // evaluated to NaN everywhere off the centers
    let c: Vec<[f64; 2]> = uniform(30, 3, [0.5, 0.5], 0.5)
        .iter()
        .map(|p| [p[0] * 1e-200, p[1] * 1e-200])
        .collect();
    let e = ThinPlateSpline::fit(&c, &values(30)).unwrap_err();
    assert!(
        matches!(e, RbfError::TinyExtent(s) if s > 0.0 && s < 1e-199),
        "{e}"
    );
    assert!(e.to_string().starts_with("the centers span only 9."), "{e}");
    assert!(
        e.to_string().contains("e-201, below the supported 1e-100"),
        "{e}"
    );
    // just above the minimum: accepted, weights and polynomial in input units are finite
    let s = 2.0 * MIN_CENTER_SPREAD;
    let c: Vec<[f64; 2]> = uniform(30, 3, [0.0, 0.0], 1.0)
        .iter()
        .map(|p| [p[0] * s, p[1] * s])
        .collect();
    let y = ThinPlateSpline::fit(&c, &values(30)).unwrap();
    assert!(y.weights().iter().flatten().all(|w| w.is_finite()));
    let p = y.evaluate_point(c[4]).unwrap();
    let v = values(30)[4];
    assert!(
        (p[0] - v[0]).abs() < 1e-9 && (p[1] - v[1]).abs() < 1e-9,
        "{p:?}"
    );
}

#[test]
fn evaluation_points_too_far_away_are_rejected() {
    let c = uniform(30, 4, [0.5, 0.5], 0.5);
    let y = ThinPlateSpline::fit(&c, &values(30)).unwrap();
    // the audit's inputs/tx_huge.npy: points near 1e300 evaluated to NaN
    let mut x = uniform(10, 5, [0.5, 0.5], 0.5);
    x[3] = [2.5e297, 9.8e299];
    let mut out = vec![[7.0; 2]; 10];
    let e = y.evaluate_into(&x, &mut out).unwrap_err();
    assert_eq!(
        e,
        RbfError::TooFar {
            index: 3,
            x: 2.5e297,
            y: 9.8e299
        }
    );
    assert_eq!(
        e.to_string(),
        "evaluation point 3 (2.5e297, 9.8e299) is more than 1e100 times the centers' extent away from them: the spline overflows there"
    );
    assert!(out.iter().all(|v| *v == [7.0; 2]), "nothing written");
    // even where (x − m)/s itself overflows
    assert!(matches!(
        y.evaluate_point([f64::MAX, -f64::MAX]).unwrap_err(),
        RbfError::TooFar { index: 0, .. }
    ));
    // the frame's scale of these centers is 0.5: 0.49e100 units away is inside, and finite
    let p = y.evaluate_point([0.5 + 0.49e100, 0.5]).unwrap();
    assert!(p[0].is_finite() && p[1].is_finite(), "{p:?}");
    assert!(y.evaluate_point([0.5, 0.5 + 0.51e100]).is_err());
}

#[test]
fn too_many_centers_are_rejected_before_allocating() {
    let n = MAX_CENTERS + 1;
    let c = uniform(n, 6, [0.0, 0.0], 1.0);
    let e = Tps::new().fit(&c, &c).unwrap_err();
    assert_eq!(
        e,
        RbfError::TooManyCenters {
            n,
            max: MAX_CENTERS
        }
    );
    assert_eq!(
        e.to_string(),
        "16385 centers need a dense 16391 × 16391 system (2.149 GB); at most 16384 centers are supported"
    );
}

#[test]
fn huge_values_never_evaluate_to_nan() {
    // values near f64::MAX: the fit or the evaluation fails, or the value is finite
    let c = uniform(20, 7, [0.0, 0.0], 1.0);
    let v: Vec<[f64; 2]> = uniform(20, 8, [0.0, 0.0], 1.0)
        .iter()
        .map(|p| [p[0] * 1e300, p[1] * 1e305])
        .collect();
    if let Ok(y) = ThinPlateSpline::fit(&c, &v) {
        for d in [1.0, 1e10, 1e50, 1e99] {
            match y.evaluate_point([d, -d]) {
                Ok(p) => assert!(p[0].is_finite() && p[1].is_finite()),
                Err(e) => assert!(matches!(e, RbfError::Overflow { index: 0, .. }), "{e}"),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Over the accepted range (center spread 1e-100 … 1e150, an offset of up to 1e6 spreads,
    /// values up to 1e80, points up to MAX_EVAL_DISTANCE frame units away) every value is
    /// finite.
    #[test]
    fn outputs_are_finite_over_the_accepted_range(
        spread_exp in -99.0f64..150.0,
        offset in -1e6f64..1e6,
        value_exp in -80.0f64..80.0,
        reach_exp in 0.0f64..99.9,
        angle in 0.0f64..std::f64::consts::TAU,
        n in 6usize..40,
        seed in any::<u64>(),
    ) {
        let spread = 10f64.powf(spread_exp);
        let center = [offset * spread, -0.5 * offset * spread];
        let c = uniform(n, seed, center, 0.5 * spread);
        let vm = 10f64.powf(value_exp);
        let v: Vec<[f64; 2]> = uniform(n, seed ^ 1, [0.0, 0.0], vm);
        let y = match Tps::new().fit(&c, &v) {
            Ok(y) => y,
            // random centers can be nearly degenerate for small n: those errors are fine
            Err(e) => {
                prop_assert!(matches!(e, RbfError::Singular { .. } | RbfError::OnConic { .. } | RbfError::Collinear { .. }), "{e}");
                return Ok(());
            }
        };
        // the frame's scale is at least the box's half side, so this stays within 1e100 units
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &c {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let half = 0.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let reach = 10f64.powf(reach_exp) * half;
        let x: Vec<[f64; 2]> = (0..8)
            .map(|k| {
                let t = angle + k as f64 * 0.7;
                let r = reach * (k + 1) as f64 / 8.0;
                [center[0] + r * t.cos(), center[1] + r * t.sin()]
            })
            .chain(c.iter().copied())
            .collect();
        let out = y.evaluate(&x);
        prop_assert!(out.is_ok(), "{:?}", out.err());
        let out = out.unwrap();
        prop_assert!(out.iter().flatten().all(|v| v.is_finite()), "{out:?}");
        prop_assert!(MAX_EVAL_DISTANCE >= 1e100);
    }
}

// λ/s² used to overflow to ∞ for a finite λ near f64::MAX and centers spanning less than 2,
// and the fit failed as Singular { rcond: 0 }; in the limit the spline is the least-squares
// quadratic, as it already is (to rounding) for a λ just below the overflow.
#[test]
fn huge_finite_smoothing_fits_the_least_squares_quadratic() {
    let c: Vec<[f64; 2]> = uniform(16, 5, [0.0, 0.0], 0.2);
    let v = values(16);
    let reference = Tps::new().smoothing(1e306).fit(&c, &v).unwrap();
    let probe = uniform(50, 6, [0.0, 0.0], 0.3);
    let want = reference.evaluate(&probe).unwrap();
    for lambda in [1e308, f64::MAX, 1e307] {
        let y = Tps::new().smoothing(lambda).fit(&c, &v).unwrap();
        assert_eq!(y.smoothing(), lambda);
        assert!(y.weights().iter().flatten().all(|w| w.abs() < 1e-300));
        for (got, want) in y.evaluate(&probe).unwrap().iter().zip(&want) {
            for d in 0..2 {
                assert!(
                    (got[d] - want[d]).abs() < 1e-12,
                    "{lambda}: {got:?} vs {want:?}"
                );
            }
        }
    }
}
