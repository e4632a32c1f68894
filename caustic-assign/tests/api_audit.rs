//! The API audit's findings in the assignment layer: the dense LAP at sizes whose square
//! overflows (A1) and at costs whose range does (A2), the public auctions on bad input (A3),
//! Sinkhorn's non-convergence behind the `Assigner` interface (A4) and unchecked swap
//! indices (A5).

use caustic_assign::lap::{auction, auction_warm, solve_dense, solve_dense_jv, solve_dense_warm};
use caustic_assign::{
    AssignError, Assigner, Emd, EnergyParams, Greedy, Lap, PaperGreedy, Point, Sinkhorn, SwapEnergy,
};

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

fn points(m: usize, seed: u64) -> Vec<Point> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut r = || (xorshift(&mut s) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
    (0..m).map(|_| [r(), r()]).collect()
}

/// All permutations of 0..n.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![vec![]];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for k in 0..n {
            let mut q = p.clone();
            q.insert(k, n - 1);
            out.push(q);
        }
    }
    out
}

fn is_permutation(p: &[usize], n: usize) -> bool {
    let mut seen = vec![false; n];
    p.len() == n
        && p.iter()
            .all(|&j| j < n && !std::mem::replace(&mut seen[j], true))
}

#[cfg(target_pointer_width = "64")]
#[test]
fn a1_sizes_whose_square_overflows_are_errors_not_aborts() {
    // n² = 2⁶⁴ wrapped to 0, so the empty slice passed and n-sized buffers were allocated
    let n = 1usize << 32;
    let mismatch = |r: Result<_, AssignError>| matches!(r, Err(AssignError::SizeMismatch { source_len, .. }) if source_len == n);
    assert!(mismatch(solve_dense(&[], n).map(|_| ())));
    assert!(mismatch(solve_dense_jv(&[], n).map(|_| ())));
    assert!(mismatch(solve_dense_warm(&[], n, &[]).map(|_| ())));
    assert!(mismatch(auction(&[], n, 1.0, 1e-6, 4.0).map(|_| ())));
    assert!(mismatch(
        auction_warm(&[], n, vec![], 1.0, 1e-6, 4.0).map(|_| ())
    ));
}

#[test]
fn a2_costs_whose_range_overflows_are_solved_exactly() {
    // the audit's cases: hi − lo = ∞ gave ε = ∞ and JV from ∞ prices
    let s = solve_dense(&[1e308, -1e308, 0.0, 0.0], 2).unwrap();
    assert_eq!((s.row_to_col, s.cost), (vec![1, 0], -1e308));
    let s = solve_dense(&[1e308, 1e308, -1e308, 1e308], 2).unwrap();
    assert_eq!((s.row_to_col, s.cost), (vec![1, 0], 0.0));
    assert!(s.col_potential.iter().all(|v| v.is_finite()));

    // brute force, on costs k·u with |k| ≤ 15, whose sums are exact in units of u: u = 2¹⁰²⁰
    // (ranges up to 30·u ≈ 1.6·f64::MAX, the scaled JV) and 2¹⁰¹² (up to 1.3e306, just
    // below the auction's limit); half of them with 1 in 4 costs near 0
    let mut seed = 5u64;
    for trial in 0..800 {
        let unit = 2f64.powi(if trial < 400 { 1020 } else { 1012 });
        let n = 1 + trial % 6;
        let k: Vec<i64> = (0..n * n)
            .map(|_| (xorshift(&mut seed) % 31) as i64 - 15)
            .collect();
        let small = trial % 2 == 1;
        let c: Vec<f64> = k
            .iter()
            .map(|&k| {
                if small && k % 4 == 0 {
                    k as f64 * 0.25
                } else {
                    k as f64 * unit
                }
            })
            .collect();
        // in units of 2¹⁰²⁰ the small costs are 0 but for ties, which either side breaks
        let units = |p: &[usize]| -> f64 { (0..n).map(|i| c[i * n + p[i]] / unit).sum() };
        let best = permutations(n)
            .iter()
            .map(|p| units(p))
            .fold(f64::INFINITY, f64::min);
        let s = solve_dense(&c, n).unwrap();
        assert!(is_permutation(&s.row_to_col, n), "trial {trial}");
        let got = units(&s.row_to_col);
        assert!(
            got <= best + 1e-300,
            "trial {trial}: {got} against {best}, {k:?}"
        );
    }
}

#[test]
fn a3_public_auctions_reject_bad_input() {
    let c = [1.0, 2.0, 3.0, 0.0];
    // NaN prices never returned; a short price vector and a short matrix panicked
    assert!(matches!(
        auction_warm(&c, 2, vec![f64::NAN, 0.0], 1.0, 1e-6, 4.0),
        Err(AssignError::NonFinitePrice { col: 0, .. })
    ));
    assert!(matches!(
        auction_warm(&c, 2, vec![0.0, f64::INFINITY], 1.0, 1e-6, 4.0),
        Err(AssignError::NonFinitePrice { col: 1, .. })
    ));
    assert!(matches!(
        auction_warm(&c, 2, vec![0.0], 1.0, 1e-6, 4.0),
        Err(AssignError::SizeMismatch {
            source_len: 2,
            target_len: 1
        })
    ));
    assert!(matches!(
        auction(&[1.0, 2.0, 3.0], 2, 1.0, 1e-6, 4.0),
        Err(AssignError::SizeMismatch { .. })
    ));
    assert!(matches!(
        auction(&[], 0, 1.0, 1e-6, 4.0),
        Err(AssignError::Empty(_))
    ));
    // ±∞ costs returned ∞ prices and an arbitrary permutation
    for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        assert!(matches!(
            auction(&[bad, 1.0, 1.0, 0.0], 2, 1.0, 1e-6, 4.0),
            Err(AssignError::NonFiniteCost { row: 0, col: 0, .. })
        ));
    }
    let name = |r: Result<(Vec<usize>, Vec<f64>), AssignError>| match r {
        Err(AssignError::BadAuctionParameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    for e in [f64::NAN, 0.0, -1.0, f64::INFINITY] {
        assert_eq!(name(auction(&c, 2, e, 1e-6, 4.0)), "eps_start");
        assert_eq!(name(auction(&c, 2, 1.0, e, 4.0)), "eps_end");
    }
    for f in [f64::NAN, 1.0, 0.5, f64::INFINITY] {
        assert_eq!(name(auction(&c, 2, 1.0, 1e-6, f)), "factor");
    }
    // prices that would overflow to ∞ (and then bid forever)
    assert_eq!(name(auction(&c, 2, 1e308, 1e-6, 4.0)), "price bound");
    assert_eq!(
        name(auction(&[1e308, -1e308, 0.0, 0.0], 2, 1.0, 1e-6, 4.0)),
        "price bound"
    );
    assert_eq!(
        name(auction_warm(&c, 2, vec![1.7e308, 0.0], 1.0, 1e-6, 4.0)),
        "price bound"
    );
    // valid, if odd, schedules still run: a huge first ε, a factor below the floor of 1.5
    for (e0, f) in [(1e300, 4.0), (1.0, 1.1)] {
        let (p, prices) = auction(&c, 2, e0, 1e-9, f).unwrap();
        assert!(is_permutation(&p, 2) && prices.iter().all(|x| x.is_finite()));
    }
    let (p, _) = auction(&c, 2, 1.0, 1e-9, 4.0).unwrap();
    assert_eq!(p, vec![0, 1]);
}

#[test]
fn a4_sinkhorn_as_an_assigner_reports_its_marginal_error() {
    let (a, b) = (points(60, 1), points(60, 2));
    let max_dev = |r: &caustic_assign::Assignment| {
        let m = a.len();
        let (mut rows, mut cols) = (vec![0.0; m], vec![0.0; m]);
        for e in r.plan.as_ref().unwrap() {
            rows[e.i] += e.mass;
            cols[e.j] += e.mass;
        }
        rows.iter()
            .chain(&cols)
            .map(|x| (x - 1.0 / m as f64).abs())
            .fold(0.0, f64::max)
    };
    // ε = 10⁻⁶ on the unit box, and coordinates ×10¹⁵⁰ (legal) at the default ε: plans of
    // total mass about 1.8 behind a permutation that looked like any other
    let huge =
        |p: &[Point]| -> Vec<Point> { p.iter().map(|q| [q[0] * 1e150, q[1] * 1e150]).collect() };
    for (s, a, b) in [
        (Sinkhorn::new().reg(1e-6), a.clone(), b.clone()),
        (Sinkhorn::new(), huge(&a), huge(&b)),
    ] {
        let r = s.assign(&a, &b).unwrap();
        let err = r.info.marginal_error.unwrap();
        assert!(err > 1e-3, "{err}");
        assert!(
            (err - max_dev(&r)).abs() <= 1e-12,
            "{err} against {}",
            max_dev(&r)
        );
    }
    let r = Sinkhorn::new().reg(0.1).assign(&a, &b).unwrap();
    assert!(r.info.marginal_error.unwrap() < 1e-9);
    assert!((r.info.marginal_error.unwrap() - max_dev(&r)).abs() <= 1e-15);
    assert_eq!(
        Emd::new().assign(&a, &b).unwrap().info.marginal_error,
        Some(0.0)
    );
    let permutation_methods: [Box<dyn Assigner>; 3] = [
        Box::new(Greedy::new()),
        Box::new(PaperGreedy::new()),
        Box::new(Lap::new()),
    ];
    for m in permutation_methods {
        assert_eq!(m.assign(&a, &b).unwrap().info.marginal_error, None);
    }
}

#[test]
fn a5_swap_indices_out_of_range_are_errors() {
    let a = points(4, 1);
    let mut s = SwapEnergy::new(&a, &a, &[0, 1, 2, 3], EnergyParams::default()).unwrap();
    let out = |index| AssignError::IndexOutOfRange { index, len: 4 };
    // a slice index panic before
    assert_eq!(s.swap_delta(0, 7), Err(out(7)));
    assert_eq!(s.swap_delta_terms(9, 0), Err(out(9)));
    assert_eq!(s.apply_swap(4, 4), Err(out(4)));
    assert_eq!(s.apply_swap(1, 5), Err(out(5)));
    assert_eq!(s.perm(), &[0, 1, 2, 3]);
    let d = s.swap_delta(1, 3).unwrap();
    let e = s.energy();
    s.apply_swap(1, 3).unwrap();
    assert_eq!(s.perm(), &[0, 3, 2, 1]);
    assert!((s.energy() - (e + d)).abs() < 1e-12);
}
