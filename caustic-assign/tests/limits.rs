//! The input limits of every method: coordinates above `MAX_COORDINATE` (whose squared
//! distances overflow, audit D3a/D4), sets spanning less than `MIN_EXTENT` (whose squared
//! distances underflow) and sets too large for dense matrices (`MAX_DENSE_POINTS`,
//! audit D2) are typed errors, raised before anything large is allocated.

use caustic_assign::{
    AssignError, Assigner, Emd, EnergyParams, Greedy, Lap, MAX_COORDINATE, MAX_DENSE_POINTS,
    MIN_EXTENT, PaperGreedy, Point, Side, Sinkhorn, SwapEnergy, Transport, energy,
};

fn grid(m: usize) -> Vec<Point> {
    (0..m)
        .map(|i| {
            [
                (i % 7) as f64 * 0.13 + 0.01 * i as f64,
                (i / 7) as f64 * 0.11,
            ]
        })
        .collect()
}

fn methods() -> Vec<Box<dyn Assigner>> {
    vec![
        Box::new(Greedy::new()),
        Box::new(PaperGreedy::new()),
        Box::new(Lap::new()),
        Box::new(Emd::new()),
        Box::new(Sinkhorn::new()),
    ]
}

fn uniform(m: usize) -> Vec<f64> {
    vec![1.0 / m as f64; m]
}

#[test]
fn sets_too_small_to_square_are_rejected_by_every_method() {
    let good = grid(10);
    // S was 0 at this scale (1e-170² underflows), with no error
    let tiny: Vec<Point> = grid(10)
        .iter()
        .map(|p| [p[0] * 1e-170, p[1] * 1e-170])
        .collect();
    let id: Vec<usize> = (0..10).collect();
    for method in methods() {
        let name = method.name();
        let e = method.assign(&tiny, &good).unwrap_err();
        assert!(
            matches!(e, AssignError::TinyExtent { side: Side::Source, extent } if extent < MIN_EXTENT),
            "{name}: {e}"
        );
        let e = method.assign(&good, &tiny).unwrap_err();
        assert!(
            matches!(
                e,
                AssignError::TinyExtent {
                    side: Side::Target,
                    ..
                }
            ),
            "{name}: {e}"
        );
    }
    let e = energy(&tiny, &good, &id, EnergyParams::default()).unwrap_err();
    assert!(matches!(e, AssignError::TinyExtent { .. }), "{e}");
    // just above the limit, and all at one point (no extent at all), are accepted
    let small: Vec<Point> = grid(10)
        .iter()
        .map(|p| [p[0] * 1e-149, p[1] * 1e-149])
        .collect();
    let one = vec![[0.25, -0.5]; 10];
    for set in [&small, &one] {
        assert!(energy(set, &good, &id, EnergyParams::default()).is_ok());
        assert!(Lap::new().assign(set, &good).is_ok());
    }
}

#[test]
fn coordinates_above_the_limit_are_rejected_by_every_method() {
    let good = grid(10);
    // point 0 at ±1e308 made greedy and lap hang; 1e200 gave E = inf
    for (bad_value, index) in [(1e308, 0usize), (-1e200, 3), (1.0000001e150, 9)] {
        let mut bad = grid(10);
        bad[index] = [0.5, bad_value];
        for method in methods() {
            let name = method.name();
            let e = method.assign(&bad, &good).unwrap_err();
            assert_eq!(
                e,
                AssignError::OutOfRange {
                    side: Side::Source,
                    index,
                    x: 0.5,
                    y: bad_value
                },
                "{name}"
            );
            let e = method.assign(&good, &bad).unwrap_err();
            assert!(
                matches!(e, AssignError::OutOfRange { side: Side::Target, index: i, .. } if i == index),
                "{name}: {e}"
            );
        }
        let id: Vec<usize> = (0..10).collect();
        let e = energy(&bad, &good, &id, EnergyParams::default()).unwrap_err();
        assert!(
            matches!(
                e,
                AssignError::OutOfRange {
                    side: Side::Source,
                    ..
                }
            ),
            "{e}"
        );
        let e = SwapEnergy::new(&good, &bad, &id, EnergyParams::default()).unwrap_err();
        assert!(
            matches!(
                e,
                AssignError::OutOfRange {
                    side: Side::Target,
                    ..
                }
            ),
            "{e}"
        );
        // transport too (sinkhorn reported "cost entry (0, 0) is NaN" here)
        for t in [&Emd::new() as &dyn Transport, &Sinkhorn::new()] {
            let e = t
                .transport(&bad, &uniform(10), &grid(4), &uniform(4))
                .unwrap_err();
            assert!(
                matches!(
                    e,
                    AssignError::OutOfRange {
                        side: Side::Source,
                        ..
                    }
                ),
                "{e}"
            );
        }
    }
    // the message names side, index and value in a few characters
    let mut bad = grid(10);
    bad[0] = [1e308, -1e308];
    let msg = Greedy::new().assign(&bad, &good).unwrap_err().to_string();
    assert_eq!(
        msg,
        "source point 0 has a coordinate of magnitude above 1e150 (1e308, -1e308): squared distances would overflow"
    );
}

#[test]
fn coordinates_at_the_limit_give_finite_energies() {
    let s = MAX_COORDINATE / 2.0;
    let a: Vec<Point> = grid(12).iter().map(|p| [p[0] * s, -p[1] * s]).collect();
    let b: Vec<Point> = grid(12)
        .iter()
        .rev()
        .map(|p| [-p[1] * s, p[0] * s])
        .collect();
    for method in methods() {
        let r = method.assign(&a, &b).unwrap();
        let i = &r.info;
        assert!(
            i.energy.is_finite() && i.structure.is_finite() && i.displacement.is_finite(),
            "{}: {i:?}",
            method.name()
        );
    }
}

#[test]
fn sets_too_large_for_dense_matrices_are_rejected_before_allocating() {
    let m = MAX_DENSE_POINTS + 1;
    let a = grid(m);
    for method in methods() {
        let name = method.name();
        let e = method.assign(&a, &a).unwrap_err();
        assert_eq!(
            e,
            AssignError::TooLarge {
                method: name,
                rows: m,
                cols: m,
                max: MAX_DENSE_POINTS
            },
            "{name}"
        );
    }
    let msg = Lap::new().assign(&a, &a).unwrap_err().to_string();
    assert_eq!(
        msg,
        "lap needs dense 16385 × 16385 matrices (2.148 GB each); at most 16384 × 16384 is supported"
    );
    let id: Vec<usize> = (0..m).collect();
    let e = SwapEnergy::new(&a, &a, &id, EnergyParams::default()).unwrap_err();
    assert!(matches!(e, AssignError::TooLarge { .. }), "{e}");
    // transport between sets of different sizes: the product counts
    let (big, small) = (grid(300_000), grid(1000));
    for t in [&Emd::new() as &dyn Transport, &Sinkhorn::new()] {
        let e = t
            .transport(&big, &vec![1.0; 300_000], &small, &vec![300.0; 1000])
            .unwrap_err();
        assert!(
            matches!(
                e,
                AssignError::TooLarge {
                    rows: 300_000,
                    cols: 1000,
                    ..
                }
            ),
            "{e}"
        );
    }
}
