//! One suite run against every `Refiner`: bad inputs, output invariants, determinism.

mod common;

use caustic_refine::{
    Bidirectional, FarthestClosest, InverseCdf, MAX_GRID, Matching, RandomPermutation, RefineError,
    Refiner, Side, by_name,
};
use common::*;

fn all() -> Vec<Box<dyn Refiner + Send + Sync>> {
    vec![
        Box::new(FarthestClosest::new()),
        Box::new(RandomPermutation::new().seed(9)),
        Box::new(InverseCdf::new()),
        Box::new(InverseCdf::new().grid(17, 5)),
        Box::new(Bidirectional::new()),
    ]
}

/// Every output invariant that holds for the method's kind.
fn check_output(r: &dyn Refiner, from: &[[f64; 2]], to: &[[f64; 2]]) {
    let out = r.refine(from, to).unwrap();
    assert_eq!(out.info.method, r.name());
    assert_eq!((out.info.m, out.info.n), (from.len(), to.len()));
    assert!(out.info.seconds >= 0.0 && out.info.displacement.is_finite());
    let plan = out.plan();
    // plan rows are sorted, every i and every j is covered, weights are shares
    assert!(plan.windows(2).all(|w| (w[0].i, w[0].j) < (w[1].i, w[1].j)));
    let (mut out_w, mut in_w) = (vec![0.0; from.len()], vec![0.0; to.len()]);
    for e in &plan {
        assert!(
            e.weight > 0.0 && e.weight <= 1.0 && e.target_weight > 0.0 && e.target_weight <= 1.0
        );
        out_w[e.i] += e.weight;
        in_w[e.j] += e.target_weight;
    }
    for w in out_w.iter().chain(&in_w) {
        assert!((w - 1.0).abs() < 1e-12, "a share sums to {w}");
    }
    match &out.matching {
        Matching::Bijection(p) => {
            assert!(r.is_bijective());
            assert!(is_bijection(p, to.len()), "{} is not a bijection", r.name());
            assert_eq!(out.perm().unwrap(), p.as_slice());
        }
        Matching::Plan(_) => {
            assert!(!r.is_bijective());
            assert!(out.perm().is_none());
        }
    }
}

#[test]
fn outputs_are_valid_on_varied_inputs() {
    let b = caustic_like(1500, 1);
    type Case = (&'static str, Vec<[f64; 2]>, Vec<[f64; 2]>);
    let cases: Vec<Case> = vec![
        ("near", jitter(&b, 0.01, 2), b.clone()),
        ("resample", caustic_like(1500, 3), b.clone()),
        (
            "far",
            uniform(800, 4)
                .iter()
                .map(|p| [p[0] + 50.0, p[1] - 20.0])
                .collect(),
            uniform(800, 5),
        ),
        ("identical", vec![[0.5, 0.5]; 600], vec![[0.5, 0.5]; 600]),
        ("one point", vec![[1.0, 2.0]], vec![[-3.0, 0.0]]),
        (
            "collinear",
            (0..300).map(|k| [k as f64, 0.0]).collect(),
            (0..300).map(|k| [0.0, k as f64]).collect(),
        ),
        (
            "grid ties",
            (0..400)
                .map(|k| [(k % 20) as f64, (k / 20) as f64])
                .collect(),
            (0..400)
                .map(|k| [(k % 20) as f64 + 0.5, (k / 20) as f64 + 0.5])
                .collect(),
        ),
    ];
    for r in all() {
        for (name, from, to) in &cases {
            eprintln!("{} on {name}", r.name());
            check_output(r.as_ref(), from, to);
        }
    }
    // the non-bijective method also takes sets of different sizes
    check_output(&Bidirectional::new(), &uniform(300, 6), &uniform(1000, 7));
    check_output(&Bidirectional::new(), &uniform(1000, 8), &uniform(300, 9));
}

#[test]
fn same_input_same_output_on_any_thread_count() {
    let b = caustic_like(30_000, 11);
    let i = caustic_like(30_000, 12);
    for r in all() {
        let reference = r.refine(&i, &b).unwrap().matching;
        for threads in [1, 2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let m = pool.install(|| r.refine(&i, &b).unwrap().matching);
            assert!(
                same_bits(&m, &reference),
                "{} differs with {threads} threads",
                r.name()
            );
        }
    }
}

fn same_bits(a: &Matching, b: &Matching) -> bool {
    match (a, b) {
        (Matching::Bijection(x), Matching::Bijection(y)) => x == y,
        (Matching::Plan(x), Matching::Plan(y)) => {
            x.len() == y.len()
                && x.iter().zip(y).all(|(p, q)| {
                    (p.i, p.j, p.weight.to_bits(), p.target_weight.to_bits())
                        == (q.i, q.j, q.weight.to_bits(), q.target_weight.to_bits())
                })
        }
        _ => false,
    }
}

#[test]
fn empty_sets_are_rejected() {
    let p = vec![[0.0, 0.0]; 3];
    for r in all() {
        assert_eq!(
            r.refine(&[], &p).unwrap_err(),
            RefineError::Empty(Side::From),
            "{}",
            r.name()
        );
        assert_eq!(
            r.refine(&p, &[]).unwrap_err(),
            RefineError::Empty(Side::To),
            "{}",
            r.name()
        );
    }
}

#[test]
fn non_finite_coordinates_are_rejected() {
    let good = vec![[0.0, 0.0], [1.0, 1.0], [2.0, 0.5]];
    for r in all() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut from = good.clone();
            from[1][1] = bad;
            match r.refine(&from, &good).unwrap_err() {
                RefineError::NonFinite {
                    side: Side::From,
                    index: 1,
                    ..
                } => {}
                e => panic!("{}: {e:?}", r.name()),
            }
            let mut to = good.clone();
            to[2][0] = bad;
            match r.refine(&good, &to).unwrap_err() {
                RefineError::NonFinite {
                    side: Side::To,
                    index: 2,
                    ..
                } => {}
                e => panic!("{}: {e:?}", r.name()),
            }
        }
    }
}

#[test]
fn overflowing_coordinates_are_rejected() {
    let good = vec![[0.0, 0.0], [1.0, 1.0]];
    let huge = vec![[0.0, 0.0], [1e151, 1.0]];
    for r in all() {
        assert!(matches!(
            r.refine(&huge, &good),
            Err(RefineError::OutOfRange {
                side: Side::From,
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            r.refine(&good, &huge),
            Err(RefineError::OutOfRange {
                side: Side::To,
                index: 1,
                ..
            })
        ));
    }
}

#[test]
fn size_mismatch_is_rejected_by_bijective_methods() {
    let (a, b) = (uniform(5, 1), uniform(6, 2));
    for r in all() {
        let got = r.refine(&a, &b);
        if r.is_bijective() {
            assert_eq!(
                got.unwrap_err(),
                RefineError::SizeMismatch {
                    from_len: 5,
                    to_len: 6
                },
                "{}",
                r.name()
            );
        } else {
            assert!(got.is_ok());
        }
    }
}

#[test]
fn grid_size_zero_is_rejected() {
    let p = uniform(10, 3);
    for (nx, ny) in [(0, 10), (10, 0), (0, 0)] {
        let r = InverseCdf::new().grid(nx, ny);
        assert_eq!(
            r.refine(&p, &p).unwrap_err(),
            RefineError::GridSize { nx, ny }
        );
        assert_eq!(
            r.resample(&p, &p).unwrap_err(),
            RefineError::GridSize { nx, ny }
        );
        assert_eq!(r.xi(&p, &p).unwrap_err(), RefineError::GridSize { nx, ny });
    }
}

// Cells are indexed with u32: a larger side used to wrap cell indices and give points off by
// up to the whole box instead of an error.
#[cfg(target_pointer_width = "64")]
#[test]
fn grid_size_above_max_is_rejected() {
    let (a, b) = (uniform(200, 1), uniform(200, 2));
    for (nx, ny) in [
        (MAX_GRID + 1, 5),
        (5, MAX_GRID + 1),
        ((1 << 32) + 5, (1 << 32) + 5),
    ] {
        let r = InverseCdf::new().grid(nx, ny);
        assert_eq!(
            r.resample(&a, &b).unwrap_err(),
            RefineError::GridSize { nx, ny }
        );
        assert_eq!(
            r.refine(&a, &b).unwrap_err(),
            RefineError::GridSize { nx, ny }
        );
    }
    // The largest accepted side still gives the fine-grid answer.
    let max = InverseCdf::new()
        .grid(MAX_GRID, MAX_GRID)
        .resample(&a, &b)
        .unwrap();
    let fine = InverseCdf::new()
        .grid(1 << 20, 1 << 20)
        .resample(&a, &b)
        .unwrap();
    let diff = max
        .iter()
        .zip(&fine)
        .map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs()))
        .fold(0.0f64, f64::max);
    assert!(diff < 1e-5, "{diff}");
}

#[test]
fn methods_by_name() {
    for r in all() {
        assert_eq!(by_name(r.name()).unwrap().name(), r.name());
    }
    assert_eq!(
        by_name("lap").err(),
        Some(RefineError::UnknownMethod("lap".into()))
    );
    // every error names its problem in one line
    let e = by_name("x").err().unwrap().to_string();
    assert!(e.contains("unknown refinement method") && !e.contains('\n'));
}
