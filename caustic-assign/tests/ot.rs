//! Optimal-transport baselines: `Emd` (network simplex, LAP) and `Sinkhorn`.
//!
//! Oracles: brute force over all permutations (m ≤ 7), integer weights replicated into an
//! assignment problem, the LAP, north-west-corner and independent couplings, and POT
//! fixtures written by `caustic-assign/fixtures/make_ot_fixtures.py`.

use caustic_assign::lap::solve_dense;
use caustic_assign::{
    AssignError, Assigner, Emd, EmdAlgorithm, EnergyParams, PlanEntry, Point, Side, Sinkhorn,
    Transport, TransportPlan, energy,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn dist(p: Point, q: Point) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

fn random_points(n: usize, rng: &mut ChaCha8Rng) -> Vec<Point> {
    (0..n)
        .map(|_| [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)])
        .collect()
}

fn random_weights(n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let w: Vec<f64> = (0..n).map(|_| rng.random_range(0.1..2.0)).collect();
    let s: f64 = w.iter().sum();
    w.iter().map(|x| x / s).collect()
}

/// Scale `b` so that both totals agree to rounding.
fn balance(a: &[f64], b: &mut [f64]) {
    let (sa, sb): (f64, f64) = (a.iter().sum(), b.iter().sum());
    b.iter_mut().for_each(|x| *x *= sa / sb);
}

fn uniform(n: usize) -> Vec<f64> {
    vec![1.0 / n as f64; n]
}

fn sums(plan: &[PlanEntry], m: usize, n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut r, mut c) = (vec![0.0; m], vec![0.0; n]);
    for e in plan {
        r[e.i] += e.mass;
        c[e.j] += e.mass;
    }
    (r, c)
}

fn max_dev(s: &[f64], w: &[f64]) -> f64 {
    s.iter()
        .zip(w)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn l1_dev(s: &[f64], w: &[f64]) -> f64 {
    s.iter().zip(w).map(|(x, y)| (x - y).abs()).sum()
}

fn plan_cost(plan: &[PlanEntry], a: &[Point], b: &[Point]) -> f64 {
    plan.iter().map(|e| e.mass * dist(a[e.i], b[e.j])).sum()
}

/// Cost of the north-west-corner plan (a feasible vertex).
fn north_west_cost(a: &[Point], wa: &[f64], b: &[Point], wb: &[f64]) -> f64 {
    let (mut ra, mut rb) = (wa.to_vec(), wb.to_vec());
    let (mut i, mut j, mut cost) = (0, 0, 0.0);
    while i < a.len() && j < b.len() {
        let t = ra[i].min(rb[j]);
        cost += t * dist(a[i], b[j]);
        ra[i] -= t;
        rb[j] -= t;
        if ra[i] <= rb[j] {
            i += 1;
        } else {
            j += 1;
        }
    }
    cost
}

/// Cost of the independent coupling a ⊗ b / total.
fn product_cost(a: &[Point], wa: &[f64], b: &[Point], wb: &[f64]) -> f64 {
    let total: f64 = wa.iter().sum();
    let mut c = 0.0;
    for (p, x) in a.iter().zip(wa) {
        for (q, y) in b.iter().zip(wb) {
            c += x * y / total * dist(*p, *q);
        }
    }
    c
}

/// Minimum of Σ_i c(i, σ(i)) over all permutations (Heap's algorithm).
fn brute_force_min(m: usize, c: impl Fn(usize, usize) -> f64) -> f64 {
    let mut p: Vec<usize> = (0..m).collect();
    let mut best = f64::INFINITY;
    let mut stack = vec![0usize; m];
    let eval = |p: &[usize]| (0..m).map(|i| c(i, p[i])).sum::<f64>();
    best = best.min(eval(&p));
    let mut k = 1;
    while k < m {
        if stack[k] < k {
            if k % 2 == 0 {
                p.swap(0, k);
            } else {
                p.swap(stack[k], k);
            }
            best = best.min(eval(&p));
            stack[k] += 1;
            k = 1;
        } else {
            stack[k] = 0;
            k += 1;
        }
    }
    best
}

fn all_permutations(m: usize) -> Vec<Vec<usize>> {
    if m == 0 {
        return vec![vec![]];
    }
    let mut out = Vec::new();
    for p in all_permutations(m - 1) {
        for k in 0..=p.len() {
            let mut q = p.clone();
            q.insert(k, m - 1);
            out.push(q);
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Bad input: one test each.

fn pts() -> Vec<Point> {
    vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
}

fn transports() -> Vec<(&'static str, Box<dyn Transport>)> {
    vec![
        ("emd", Box::new(Emd::new())),
        ("sinkhorn", Box::new(Sinkhorn::new())),
    ]
}

fn assigners() -> Vec<Box<dyn Assigner>> {
    vec![Box::new(Emd::new()), Box::new(Sinkhorn::new())]
}

#[test]
fn empty_source_is_an_error() {
    let w = uniform(3);
    for (name, t) in transports() {
        let e = t.transport(&[], &[], &pts(), &w).unwrap_err();
        assert_eq!(e, AssignError::Empty(Side::Source), "{name}");
    }
    for a in assigners() {
        assert_eq!(
            a.assign(&[], &pts()).unwrap_err(),
            AssignError::Empty(Side::Source)
        );
    }
}

#[test]
fn empty_target_is_an_error() {
    let w = uniform(3);
    for (name, t) in transports() {
        let e = t.transport(&pts(), &w, &[], &[]).unwrap_err();
        assert_eq!(e, AssignError::Empty(Side::Target), "{name}");
    }
    for a in assigners() {
        assert_eq!(
            a.assign(&pts(), &[]).unwrap_err(),
            AssignError::Empty(Side::Target)
        );
    }
}

#[test]
fn size_mismatch_is_an_error_for_a_bijection() {
    let b = vec![[0.0, 0.0], [1.0, 1.0]];
    for a in assigners() {
        assert_eq!(
            a.assign(&pts(), &b).unwrap_err(),
            AssignError::SizeMismatch {
                source_len: 3,
                target_len: 2
            }
        );
    }
    // transport between different sizes is fine
    for (_, t) in transports() {
        assert!(t.transport(&pts(), &uniform(3), &b, &uniform(2)).is_ok());
    }
}

#[test]
fn nan_coordinate_is_an_error() {
    let mut bad = pts();
    bad[1][1] = f64::NAN;
    let w = uniform(3);
    for (name, t) in transports() {
        match t.transport(&bad, &w, &pts(), &w).unwrap_err() {
            AssignError::NonFinite {
                side: Side::Source,
                index: 1,
                ..
            } => {}
            e => panic!("{name}: {e:?}"),
        }
    }
    for a in assigners() {
        assert!(matches!(
            a.assign(&pts(), &bad).unwrap_err(),
            AssignError::NonFinite {
                side: Side::Target,
                index: 1,
                ..
            }
        ));
    }
}

#[test]
fn infinite_coordinate_is_an_error() {
    let mut bad = pts();
    bad[2][0] = f64::INFINITY;
    let w = uniform(3);
    for (name, t) in transports() {
        assert!(
            matches!(
                t.transport(&pts(), &w, &bad, &w).unwrap_err(),
                AssignError::NonFinite {
                    side: Side::Target,
                    index: 2,
                    ..
                }
            ),
            "{name}"
        );
    }
}

#[test]
fn negative_weight_is_an_error() {
    let w = uniform(3);
    let bad = vec![0.5, -0.1, 0.6];
    for (name, t) in transports() {
        assert_eq!(
            t.transport(&pts(), &bad, &pts(), &w).unwrap_err(),
            AssignError::BadWeight {
                side: Side::Source,
                index: 1,
                value: -0.1
            },
            "{name}"
        );
    }
}

#[test]
fn nan_weight_is_an_error() {
    let w = uniform(3);
    let bad = vec![0.5, 0.5, f64::NAN];
    for (name, t) in transports() {
        assert!(
            matches!(
                t.transport(&pts(), &w, &pts(), &bad).unwrap_err(),
                AssignError::BadWeight {
                    side: Side::Target,
                    index: 2,
                    ..
                }
            ),
            "{name}"
        );
    }
}

#[test]
fn infinite_weight_is_an_error() {
    let w = uniform(3);
    let bad = vec![f64::INFINITY, 0.5, 0.5];
    for (name, t) in transports() {
        assert!(
            matches!(
                t.transport(&pts(), &bad, &pts(), &w).unwrap_err(),
                AssignError::BadWeight {
                    side: Side::Source,
                    index: 0,
                    ..
                }
            ),
            "{name}"
        );
    }
}

#[test]
fn zero_total_weight_is_an_error() {
    let w = uniform(3);
    let zero = vec![0.0; 3];
    for (name, t) in transports() {
        assert_eq!(
            t.transport(&pts(), &w, &pts(), &zero).unwrap_err(),
            AssignError::BadWeight {
                side: Side::Target,
                index: 3,
                value: 0.0
            },
            "{name}"
        );
    }
}

#[test]
fn wrong_weight_count_is_an_error() {
    let w = uniform(3);
    for (name, t) in transports() {
        assert_eq!(
            t.transport(&pts(), &[0.5, 0.5], &pts(), &w).unwrap_err(),
            AssignError::WeightCount {
                side: Side::Source,
                points: 3,
                weights: 2
            },
            "{name}"
        );
    }
}

#[test]
fn unbalanced_mass_is_an_error() {
    let w = uniform(3);
    let heavy = vec![0.5, 0.5, 0.5];
    for (name, t) in transports() {
        assert!(
            matches!(
                t.transport(&pts(), &w, &pts(), &heavy).unwrap_err(),
                AssignError::UnbalancedMass { .. }
            ),
            "{name}"
        );
    }
    // a difference of a few ulps is accepted
    let w2 = vec![1.0 / 3.0 + 1e-16, 1.0 / 3.0, 1.0 / 3.0];
    assert!(Emd::new().transport(&pts(), &w, &pts(), &w2).is_ok());
}

#[test]
fn bad_regularization_is_an_error() {
    let w = uniform(3);
    for eps in [0.0, -1e-2, f64::NAN, f64::INFINITY] {
        let s = Sinkhorn::new().reg(eps);
        match s.transport(&pts(), &w, &pts(), &w).unwrap_err() {
            AssignError::BadRegularization(x) => assert!(x == eps || (x.is_nan() && eps.is_nan())),
            e => panic!("{e:?}"),
        }
        assert!(matches!(
            s.assign(&pts(), &pts()).unwrap_err(),
            AssignError::BadRegularization(_)
        ));
    }
}

#[test]
fn beta_out_of_range_is_an_error() {
    assert_eq!(
        Emd::new().beta(1.5).assign(&pts(), &pts()).unwrap_err(),
        AssignError::BetaOutOfRange(1.5)
    );
    assert_eq!(
        Sinkhorn::new()
            .beta(-0.1)
            .assign(&pts(), &pts())
            .unwrap_err(),
        AssignError::BetaOutOfRange(-0.1)
    );
}

// ---------------------------------------------------------------------------------------------
// EMD against brute force and other solvers.

#[test]
fn emd_assignment_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for m in 1..=7 {
        for _ in 0..4 {
            let (a, b) = (random_points(m, &mut rng), random_points(m, &mut rng));
            let best = brute_force_min(m, |i, j| dist(a[i], b[j])) / m as f64;
            for alg in [EmdAlgorithm::NetworkSimplex, EmdAlgorithm::Lap] {
                let r = Emd::new().algorithm(alg).assign(&a, &b).unwrap();
                let c = r.info.cost.unwrap();
                assert!((c - best).abs() <= 1e-12 * best.max(1.0), "{alg:?} m {m}");
                let t = Emd::new()
                    .algorithm(alg)
                    .transport(&a, &uniform(m), &b, &uniform(m));
                assert!((t.unwrap().cost - best).abs() <= 1e-12 * best.max(1.0));
            }
        }
    }
}

#[test]
fn weighted_emd_matches_replicated_brute_force() {
    // Integer weights: the transport problem equals the assignment problem between the
    // sets with point i repeated w_i times (the plan polytope has integral vertices).
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..25 {
        let total = rng.random_range(2..=7usize);
        let split = |rng: &mut ChaCha8Rng| {
            let k = rng.random_range(1..=total);
            let mut w = vec![1usize; k];
            for _ in k..total {
                w[rng.random_range(0..k)] += 1;
            }
            w
        };
        let (wa, wb) = (split(&mut rng), split(&mut rng));
        let (a, b) = (
            random_points(wa.len(), &mut rng),
            random_points(wb.len(), &mut rng),
        );
        let rep = |p: &[Point], w: &[usize]| -> Vec<Point> {
            p.iter()
                .zip(w)
                .flat_map(|(q, &k)| std::iter::repeat_n(*q, k))
                .collect()
        };
        let (ra, rb) = (rep(&a, &wa), rep(&b, &wb));
        let best = brute_force_min(total, |i, j| dist(ra[i], rb[j]));
        let fa: Vec<f64> = wa.iter().map(|&x| x as f64).collect();
        let fb: Vec<f64> = wb.iter().map(|&x| x as f64).collect();
        let plan = Emd::new().transport(&a, &fa, &b, &fb).unwrap();
        assert!(
            (plan.cost - best).abs() <= 1e-12 * best.max(1.0),
            "{wa:?} {wb:?}"
        );
        assert!(plan.marginal_error <= 1e-12);
    }
}

#[test]
fn network_simplex_and_lap_agree_on_caustic_like_sets() {
    let a = caustic_like(150, 3);
    let b: Vec<Point> = caustic_like(150, 4)
        .iter()
        .map(|p| [p[1] * 0.8 + 0.1, -p[0]])
        .collect();
    let ns = Emd::new().assign(&a, &b).unwrap();
    let c: Vec<f64> = a
        .iter()
        .flat_map(|p| b.iter().map(move |q| dist(*p, *q)))
        .collect();
    let lap = solve_dense(&c, 150).unwrap();
    let ns_l = ns.info.displacement;
    assert!(
        (ns_l - lap.cost).abs() <= 1e-12 * lap.cost,
        "{ns_l} vs {}",
        lap.cost
    );
    assert!((ns.info.cost.unwrap() - lap.cost / 150.0).abs() <= 1e-14);
}

/// A small caustic-like set: photons of a ring caustic (as `caustic_benches::ring_caustic`).
fn caustic_like(n: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let y0: f64 = rng.random_range(-1.0..1.0);
            let x0 = (1.0 - y0 * y0).sqrt();
            let (nx, ny) = (-x0, -y0);
            let (rx, ry) = (1.0 - 2.0 * nx * nx, -2.0 * nx * ny);
            let s = rng.random_range(0.0..1.0) * 2.0 * nx.abs();
            [x0 + s * rx, y0 + s * ry]
        })
        .collect()
}

#[test]
fn emd_assign_reports_its_permutation() {
    let a = caustic_like(40, 5);
    let b = caustic_like(40, 6);
    let r = Emd::new().beta(0.3).assign(&a, &b).unwrap();
    caustic_assign::validate_perm(&r.perm, 40).unwrap();
    let plan = r.plan.as_ref().unwrap();
    assert_eq!(plan.len(), 40);
    assert!(
        plan.iter()
            .all(|e| e.mass == 1.0 / 40.0 && r.perm[e.i] == e.j)
    );
    let e = energy(&a, &b, &r.perm, EnergyParams::new(0.3)).unwrap();
    assert_eq!(r.info.energy, e.energy);
    assert_eq!(r.info.method, "emd");
    assert_eq!(r.info.beta, 0.3);
    assert!((r.info.cost.unwrap() - e.displacement / 40.0).abs() < 1e-14);
}

#[test]
fn zero_weights_carry_no_mass() {
    let a = vec![[0.0, 0.0], [5.0, 5.0], [1.0, 0.0]];
    let b = vec![[0.0, 1.0], [1.0, 1.0]];
    let wa = vec![0.5, 0.0, 0.5];
    let wb = vec![0.5, 0.5];
    let e = Emd::new().transport(&a, &wa, &b, &wb).unwrap();
    assert!(e.entries.iter().all(|x| x.i != 1));
    assert!((e.cost - 1.0).abs() < 1e-12);
    let s = Sinkhorn::new()
        .reg(0.05)
        .transport(&a, &wa, &b, &wb)
        .unwrap();
    assert!(s.entries.iter().all(|x| x.i != 1));
    assert!(s.marginal_error < 1e-9);
}

#[test]
fn huge_and_tiny_coordinates_scale_exactly() {
    let a = caustic_like(30, 7);
    let b = caustic_like(20, 8);
    let (wa, wb) = (uniform(30), uniform(20));
    let base = Emd::new().transport(&a, &wa, &b, &wb).unwrap().cost;
    // 1e140 > 2⁴⁰⁰ still takes the exact power-of-two rescaling (and stays below the
    // accepted MAX_COORDINATE = 1e150)
    for s in [1e140, 1e-250] {
        let sc = |p: &[Point]| -> Vec<Point> { p.iter().map(|q| [q[0] * s, q[1] * s]).collect() };
        let c = Emd::new()
            .transport(&sc(&a), &wa, &sc(&b), &wb)
            .unwrap()
            .cost;
        assert!(((c / s) - base).abs() <= 1e-12 * base, "scale {s}: {c}");
    }
}

// ---------------------------------------------------------------------------------------------
// Invariants.

fn problem() -> impl Strategy<Value = (Vec<Point>, Vec<f64>, Vec<Point>, Vec<f64>)> {
    (1usize..30, 1usize..30, any::<u64>()).prop_map(|(m, n, seed)| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (a, b) = (random_points(m, &mut rng), random_points(n, &mut rng));
        let wa = random_weights(m, &mut rng);
        let mut wb = random_weights(n, &mut rng);
        balance(&wa, &mut wb);
        (a, wa, b, wb)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn emd_is_feasible_and_beats_other_plans((a, wa, b, wb) in problem()) {
        let p = Emd::new().transport(&a, &wa, &b, &wb).unwrap();
        let (r, c) = sums(&p.entries, a.len(), b.len());
        prop_assert!(max_dev(&r, &wa) <= 1e-12 && max_dev(&c, &wb) <= 1e-12);
        prop_assert!(p.marginal_error <= 1e-12);
        prop_assert!(p.entries.iter().all(|e| e.mass > 0.0));
        // a vertex: at most m + n − 1 positive entries
        prop_assert!(p.entries.len() < a.len() + b.len());
        prop_assert!((p.cost - plan_cost(&p.entries, &a, &b)).abs() <= 1e-14);
        let slack = 1e-12 * p.cost.max(1e-3);
        prop_assert!(p.cost <= north_west_cost(&a, &wa, &b, &wb) + slack);
        prop_assert!(p.cost <= product_cost(&a, &wa, &b, &wb) + slack);
    }

    #[test]
    fn uniform_emd_is_the_lap_permutation(m in 1usize..40, seed in any::<u64>()) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (a, b) = (random_points(m, &mut rng), random_points(m, &mut rng));
        let p = Emd::new().transport(&a, &uniform(m), &b, &uniform(m)).unwrap();
        prop_assert_eq!(p.entries.len(), m);
        let perm: Vec<usize> = p.entries.iter().map(|e| e.j).collect();
        caustic_assign::validate_perm(&perm, m).unwrap();
        let c: Vec<f64> = a.iter().flat_map(|x| b.iter().map(move |y| dist(*x, *y))).collect();
        let lap = solve_dense(&c, m).unwrap().cost / m as f64;
        prop_assert!((p.cost - lap).abs() <= 1e-12 * lap.max(1e-3));
    }

    #[test]
    fn sinkhorn_is_feasible_and_above_emd((a, wa, b, wb) in problem(), k in 0usize..3) {
        let eps = [0.3, 0.05, 0.01][k];
        let p = Sinkhorn::new().reg(eps).transport(&a, &wa, &b, &wb).unwrap();
        let (r, c) = sums(&p.entries, a.len(), b.len());
        // the documented bound: L1 violation ≤ (tol + threshold) · total
        let l1 = l1_dev(&r, &wa) + l1_dev(&c, &wb);
        prop_assert!(l1 <= 1e-9 + 1e-12 + 1e-15, "l1 {}", l1);
        // the reported error sums the plan in another order (per row block, then across
        // blocks) than `sums` does: allow the rounding of that, a few ulps of the total 1
        prop_assert!(
            p.marginal_error <= l1 + 8.0 * f64::EPSILON,
            "reported {} vs recomputed l1 {}",
            p.marginal_error,
            l1
        );
        let emd = Emd::new().transport(&a, &wa, &b, &wb).unwrap().cost;
        // P is feasible up to its violation, which can save at most l1 · max C (max C ≤ √2)
        prop_assert!(p.cost >= emd - 2f64.sqrt() * l1 - 1e-15);
        // entropic bound: ⟨C, P_ε⟩ − W ≤ ε (H(P_ε) − H(P*)) ≤ ε ln(m n)
        prop_assert!(p.cost - emd <= eps * ((a.len() * b.len()) as f64).ln() + 1e-9);
    }
}

#[test]
fn sinkhorn_cost_decreases_to_emd() {
    let a = caustic_like(60, 9);
    let b: Vec<Point> = caustic_like(45, 10)
        .iter()
        .map(|p| [-p[0] * 0.9, p[1] + 0.05])
        .collect();
    let (wa, wb) = (uniform(60), uniform(45));
    let emd = Emd::new().transport(&a, &wa, &b, &wb).unwrap().cost;
    let mut prev = f64::INFINITY;
    for eps in [1.0, 0.3, 0.1, 0.03, 0.01, 3e-3, 1e-3] {
        let c = Sinkhorn::new()
            .reg(eps)
            .transport(&a, &wa, &b, &wb)
            .unwrap()
            .cost;
        assert!(c >= emd - 1e-9, "eps {eps}: {c} < {emd}");
        // the linear cost of the entropic plan is non-decreasing in ε
        assert!(c <= prev + 1e-9, "eps {eps}: {c} > {prev}");
        assert!(c - emd <= eps * (60.0f64 * 45.0).ln());
        prev = c;
    }
    assert!(prev - emd < 2e-3, "at ε = 1e-3 the gap is {}", prev - emd);
}

#[test]
fn sinkhorn_is_stable_from_one_to_a_thousandth() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    // unit-box data, one far cluster (rows whose naive kernel e^{−C/ε} underflows)
    let mut a = random_points(80, &mut rng);
    let b = random_points(70, &mut rng);
    for p in a.iter_mut().take(10) {
        *p = [p[0] * 0.05, p[1] * 0.05];
    }
    let mut wa = random_weights(80, &mut rng);
    wa[3] = 1e-9;
    let mut wb = random_weights(70, &mut rng);
    balance(&wa, &mut wb);
    for eps in [1.0, 0.1, 0.01, 1e-3] {
        let p = Sinkhorn::new()
            .reg(eps)
            .max_iterations(100_000)
            .transport(&a, &wa, &b, &wb)
            .unwrap();
        assert!(p.cost.is_finite() && p.entries.iter().all(|e| e.mass.is_finite()));
        let (r, c) = sums(&p.entries, 80, 70);
        // no row or column underflowed to zero
        for (x, w) in r.iter().zip(&wa).chain(c.iter().zip(&wb)) {
            assert!(
                (x - w).abs() <= 1e-6 * w + 1e-12,
                "eps {eps}: sum {x} for weight {w}"
            );
        }
        assert!(
            l1_dev(&r, &wa) + l1_dev(&c, &wb) <= 1e-9 + 1e-12,
            "eps {eps}"
        );
        assert!(p.iterations < 100_000, "eps {eps} did not converge");
    }
}

#[test]
fn sinkhorn_handles_a_far_outlier_column() {
    // A target far from every source: its kernel column is far below every row's maximum
    // (e^−350 at ε = 1e-2, e^−3500 at ε = 1e-3) and must be rescaled or recomputed.
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let a = random_points(30, &mut rng);
    let mut b = random_points(29, &mut rng);
    b.push([4.0, 4.0]);
    let (wa, wb) = (uniform(30), uniform(30));
    let emd = Emd::new().transport(&a, &wa, &b, &wb).unwrap().cost;
    // ε = 1e-2 converges to the default tolerance
    let p = Sinkhorn::new()
        .reg(1e-2)
        .transport(&a, &wa, &b, &wb)
        .unwrap();
    let (r, c) = sums(&p.entries, 30, 30);
    assert!(l1_dev(&r, &wa) + l1_dev(&c, &wb) <= 1e-9 + 1e-12);
    assert!(p.cost >= emd - 1e-8 && p.cost - emd <= 1e-2 * 900f64.ln());
    // ε = 1e-3 (the column is recomputed): Sinkhorn contracts slowly on this problem, but the
    // column carries its mass and what is reported is what the plan does
    let p = Sinkhorn::new()
        .reg(1e-3)
        .max_iterations(3000)
        .transport(&a, &wa, &b, &wb)
        .unwrap();
    let (r, c) = sums(&p.entries, 30, 30);
    assert!(p.entries.iter().all(|e| e.mass.is_finite()) && p.cost.is_finite());
    assert!(
        (c[29] - wb[29]).abs() <= 1e-3 * wb[29],
        "outlier column {}",
        c[29]
    );
    assert!((p.marginal_error - max_dev(&r, &wa).max(max_dev(&c, &wb))).abs() <= 1e-15);
}

#[test]
fn sinkhorn_rounds_to_the_best_permutation_of_its_plan() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    for m in 2..=6 {
        let (a, b) = (random_points(m, &mut rng), random_points(m, &mut rng));
        let s = Sinkhorn::new().reg(0.2).threshold(0.0);
        let r = s.assign(&a, &b).unwrap();
        let plan = r.plan.as_ref().unwrap();
        let mut p = vec![0.0; m * m];
        for e in plan {
            p[e.i * m + e.j] = e.mass;
        }
        let score = |q: &[usize]| (0..m).map(|i| p[i * m + q[i]]).sum::<f64>();
        let best = all_permutations(m)
            .iter()
            .map(|q| score(q))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(score(&r.perm) >= best - 1e-15, "m {m}");
        // info.cost is the entropic plan's cost, not the permutation's
        assert!((r.info.cost.unwrap() - plan_cost(plan, &a, &b)).abs() < 1e-14);
        let t = s.transport(&a, &uniform(m), &b, &uniform(m)).unwrap();
        assert_eq!(&t.entries, plan);
    }
}

#[test]
fn sinkhorn_stopping_rule_is_honoured() {
    let a = caustic_like(50, 15);
    let b = caustic_like(50, 16);
    let w = uniform(50);
    let loose = Sinkhorn::new()
        .reg(0.01)
        .tol(1e-4)
        .transport(&a, &w, &b, &w)
        .unwrap();
    let tight = Sinkhorn::new()
        .reg(0.01)
        .tol(1e-12)
        .transport(&a, &w, &b, &w)
        .unwrap();
    assert!(loose.iterations < tight.iterations);
    assert!(tight.marginal_error <= 1e-12);
    let capped = Sinkhorn::new()
        .reg(0.01)
        .tol(0.0)
        .max_iterations(7)
        .transport(&a, &w, &b, &w)
        .unwrap();
    assert_eq!(capped.iterations, 7);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let a = caustic_like(300, 17);
    let b: Vec<Point> = caustic_like(257, 18)
        .iter()
        .map(|p| [p[1], p[0] * 0.7])
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let wa = random_weights(300, &mut rng);
    let mut wb = random_weights(257, &mut rng);
    balance(&wa, &mut wb);
    let run = |threads: usize| -> (TransportPlan, TransportPlan) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            (
                Emd::new().transport(&a, &wa, &b, &wb).unwrap(),
                Sinkhorn::new()
                    .reg(0.02)
                    .transport(&a, &wa, &b, &wb)
                    .unwrap(),
            )
        })
    };
    let (e1, s1) = run(1);
    let (e3, s3) = run(3);
    assert_eq!(e1.entries, e3.entries);
    assert_eq!(e1.cost.to_bits(), e3.cost.to_bits());
    assert_eq!(s1.entries, s3.entries);
    assert_eq!(s1.cost.to_bits(), s3.cost.to_bits());
    assert_eq!(s1.iterations, s3.iterations);
}

// ---------------------------------------------------------------------------------------------
// POT fixtures.

struct Case {
    name: String,
    a: Vec<Point>,
    b: Vec<Point>,
    wa: Vec<f64>,
    wb: Vec<f64>,
    reg: f64,
    cost: f64,
    plan: Vec<Vec<f64>>,
}

fn load(file: &str) -> Vec<Case> {
    let path = format!("{}/tests/fixtures/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    let vec = |x: &serde_json::Value| x.as_array().unwrap().iter().map(f).collect::<Vec<_>>();
    let points = |x: &serde_json::Value| {
        x.as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let p = vec(p);
                [p[0], p[1]]
            })
            .collect::<Vec<Point>>()
    };
    v.as_array()
        .unwrap()
        .iter()
        .map(|c| Case {
            name: c["name"].as_str().unwrap().to_string(),
            a: points(&c["source"]),
            b: points(&c["target"]),
            wa: vec(&c["source_weights"]),
            wb: vec(&c["target_weights"]),
            reg: c.get("reg").map(f).unwrap_or(0.0),
            cost: f(&c["cost"]),
            plan: c["plan"].as_array().unwrap().iter().map(vec).collect(),
        })
        .collect()
}

#[test]
fn emd_matches_pot() {
    let cases = load("ot_emd.json");
    assert_eq!(cases.len(), 5);
    for c in cases {
        for alg in [EmdAlgorithm::NetworkSimplex, EmdAlgorithm::Lap] {
            let p = Emd::new()
                .algorithm(alg)
                .transport(&c.a, &c.wa, &c.b, &c.wb)
                .unwrap();
            let rel = (p.cost - c.cost).abs() / c.cost;
            assert!(
                rel <= 1e-9,
                "{}: {} vs POT {} ({rel:e})",
                c.name,
                p.cost,
                c.cost
            );
            assert!(p.marginal_error <= 1e-12, "{}", c.name);
        }
        // POT's plan is optimal too: same cost under our cost evaluation
        let pot_cost: f64 = (0..c.a.len())
            .flat_map(|i| (0..c.b.len()).map(move |j| (i, j)))
            .map(|(i, j)| c.plan[i][j] * dist(c.a[i], c.b[j]))
            .sum();
        assert!((pot_cost - c.cost).abs() <= 1e-12, "{}", c.name);
    }
}

#[test]
fn sinkhorn_matches_pot() {
    let cases = load("ot_sinkhorn.json");
    assert_eq!(cases.len(), 15);
    for c in cases {
        let p = Sinkhorn::new()
            .reg(c.reg)
            .tol(1e-13)
            .threshold(0.0)
            .transport(&c.a, &c.wa, &c.b, &c.wb)
            .unwrap();
        let mut ours = vec![vec![0.0; c.b.len()]; c.a.len()];
        for e in &p.entries {
            ours[e.i][e.j] = e.mass;
        }
        // Both solvers stop within 1e-13 of the marginals (POT: stopThr 1e-14 on the L2
        // column violation; the fixture plans' L1 violations are ≤ 4e-14). The entropic plan
        // depends on the marginals with a Lipschitz constant of order 1 / (1 − λ₂), λ₂ the
        // Sinkhorn contraction (≤ 0.99 here), so plans agree to ~1e-11 at worst; measured
        // differences are ≤ 1e-14 (entries) and ≤ 2e-14 (relative cost). We allow 1e-12.
        let mut worst = 0.0f64;
        for (r, s) in ours.iter().zip(&c.plan) {
            for (x, y) in r.iter().zip(s) {
                worst = worst.max((x - y).abs());
            }
        }
        assert!(
            worst <= 1e-12,
            "{} ε {}: plan differs by {worst:e}",
            c.name,
            c.reg
        );
        let rel = (p.cost - c.cost).abs() / c.cost;
        assert!(
            rel <= 1e-12,
            "{} ε {}: cost {} vs POT {}",
            c.name,
            c.reg,
            p.cost,
            c.cost
        );
    }
}
