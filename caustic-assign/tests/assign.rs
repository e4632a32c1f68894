//! Integration tests of the assignment layer: references (scipy, POT), brute force, invariants
//! and every bad input.

use caustic_assign::{
    AssignError, Assigner, EnergyParams, Greedy, Lap, Norm, PaperGreedy, Point, Side, SwapEnergy,
    energy, lap::solve_dense,
};
use proptest::prelude::*;
use serde_json::Value;

fn caustic(n: usize, seed: u64) -> Vec<Point> {
    // parallel light reflected inside a unit ring, deposited along the reflected chords
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let y0 = 2.0 * next() - 1.0;
            let x0 = (1.0 - y0 * y0).sqrt();
            let (nx, ny) = (-x0, -y0);
            let (rx, ry) = (1.0 - 2.0 * nx * nx, -2.0 * nx * ny);
            let t = next() * 2.0 * nx.abs();
            [x0 + t * rx, y0 + t * ry]
        })
        .collect()
}

fn points(v: &Value) -> Vec<Point> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

fn perm(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

fn fixture() -> Value {
    let text = include_str!("fixtures/qap_reference.json");
    serde_json::from_str(text).unwrap()
}

/// All permutations of 0..m (Heap's algorithm).
fn all_perms(m: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut a: Vec<usize> = (0..m).collect();
    let mut c = vec![0; m];
    out.push(a.clone());
    let mut i = 0;
    while i < m {
        if c[i] < i {
            if i % 2 == 0 {
                a.swap(0, i);
            } else {
                a.swap(c[i], i);
            }
            out.push(a.clone());
            c[i] += 1;
            i = 0;
        } else {
            c[i] = 0;
            i += 1;
        }
    }
    out
}

#[test]
fn lap_matches_scipy_linear_sum_assignment() {
    for case in fixture()["cases"].as_array().unwrap() {
        let (a, b) = (points(&case["source"]), points(&case["target"]));
        let ours = Lap::new().assign(&a, &b).unwrap();
        let scipy_cost = case["lsa_cost"].as_f64().unwrap();
        let cost = ours.info.cost.unwrap();
        assert!(
            (cost - scipy_cost).abs() <= 1e-9 * scipy_cost,
            "m = {}: ours {cost} scipy {scipy_cost}",
            case["m"]
        );
        // the reported cost is the displacement of the returned permutation
        assert!((ours.info.displacement - cost).abs() < 1e-9 * cost);
    }
}

#[test]
fn greedy_beats_paper_greedy_pot_fgw_and_scipy_faq_on_every_fixture() {
    for case in fixture()["cases"].as_array().unwrap() {
        let (a, b) = (points(&case["source"]), points(&case["target"]));
        for e in case["energies"].as_array().unwrap() {
            let beta = e["beta"].as_f64().unwrap();
            let norm: Norm = e["norm"].as_str().unwrap().parse().unwrap();
            let params = EnergyParams::new(beta).norm(norm);
            let ours = Greedy::new().beta(beta).norm(norm).assign(&a, &b).unwrap();
            let paper = PaperGreedy::new()
                .beta(beta)
                .norm(norm)
                .assign(&a, &b)
                .unwrap();
            let fgw = energy(&a, &b, &perm(&e["fgw_perm"]), params)
                .unwrap()
                .energy;
            let faq = energy(&a, &b, &perm(&e["faq_perm"]), params)
                .unwrap()
                .energy;
            // our energy of their permutation agrees with numpy's
            let fgw_py = e["fgw_energy"].as_f64().unwrap();
            assert!((fgw - fgw_py).abs() <= 1e-9 * fgw_py.abs().max(1e-300));
            let tag = format!("m = {} β = {beta} {norm}", case["m"]);
            let tol = 1e-12 * ours.info.energy.abs();
            assert!(
                ours.info.energy <= paper.info.energy + tol,
                "{tag}: ours {} paper {}",
                ours.info.energy,
                paper.info.energy
            );
            assert!(
                ours.info.energy <= fgw + tol,
                "{tag}: ours {} FGW {fgw}",
                ours.info.energy
            );
            assert!(
                ours.info.energy <= faq + tol,
                "{tag}: ours {} FAQ {faq}",
                ours.info.energy
            );
        }
    }
}

#[test]
fn brute_force_on_tiny_sets() {
    let mut greedy_optimal = 0;
    let mut total = 0;
    for seed in 0..24u64 {
        let m = 4 + (seed as usize % 5); // 4..=8
        let a = caustic(m, seed);
        let b: Vec<Point> = caustic(m, seed + 1000)
            .iter()
            .map(|p| [p[1], -p[0]])
            .collect();
        let perms = all_perms(m);
        let c: Vec<f64> = a
            .iter()
            .flat_map(|p| b.iter().map(move |q| (p[0] - q[0]).hypot(p[1] - q[1])))
            .collect();
        let best_l = perms
            .iter()
            .map(|s| (0..m).map(|i| c[i * m + s[i]]).sum::<f64>())
            .fold(f64::INFINITY, f64::min);
        let lap = solve_dense(&c, m).unwrap();
        assert!(
            (lap.cost - best_l).abs() < 1e-12,
            "seed {seed}: LAP {} brute {best_l}",
            lap.cost
        );
        for norm in [Norm::Frobenius, Norm::Squared] {
            let params = EnergyParams::new(4e-3).norm(norm);
            let best_e = perms
                .iter()
                .map(|s| energy(&a, &b, s, params).unwrap().energy)
                .fold(f64::INFINITY, f64::min);
            let g = Greedy::new().beta(4e-3).norm(norm).assign(&a, &b).unwrap();
            let p = PaperGreedy::new()
                .beta(4e-3)
                .norm(norm)
                .assign(&a, &b)
                .unwrap();
            assert!(g.info.energy >= best_e - 1e-12);
            assert!(p.info.energy >= best_e - 1e-12);
            assert!(g.info.energy <= p.info.energy + 1e-12, "seed {seed} {norm}");
            total += 1;
            if g.info.energy <= best_e + 1e-12 {
                greedy_optimal += 1;
            }
        }
    }
    // the default optimizer finds the global optimum on nearly every tiny instance
    assert!(
        greedy_optimal * 10 >= total * 9,
        "optimal on {greedy_optimal} of {total}"
    );
}

#[test]
fn greedy_is_deterministic_and_thread_count_invariant() {
    let a = caustic(200, 1);
    let b: Vec<Point> = caustic(200, 2)
        .iter()
        .map(|p| [0.7 * p[1], -p[0]])
        .collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| Greedy::new().seed(5).rounds(4).assign(&a, &b).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.perm, two.perm);
    assert_eq!(one.info.energy.to_bits(), two.info.energy.to_bits());
    assert_eq!(run(2).perm, two.perm);
}

#[test]
fn greedy_and_lap_are_invariant_under_power_of_two_scaling() {
    // Scaling every coordinate by 2^k scales every f64 quantity exactly, and the
    // single-precision parts (greedy's Frank–Wolfe products, lap's early auction phases) work in
    // power-of-two units of their own: the same permutation and E·2^k at any scale (from
    // 2^±70 on, f32 products and costs would under- or overflow unscaled).
    let a = caustic(120, 7);
    let b: Vec<Point> = caustic(120, 8)
        .iter()
        .map(|p| [0.8 * p[1], -p[0]])
        .collect();
    let scaled = |p: &[Point], k: i32| -> Vec<Point> {
        let s = 2f64.powi(k);
        p.iter().map(|q| [q[0] * s, q[1] * s]).collect()
    };
    let base = Greedy::new().assign(&a, &b).unwrap();
    let lap = Lap::new().assign(&a, &b).unwrap();
    for k in [-200, -130, -70, -20, 20, 70, 130, 200] {
        let (sa, sb) = (scaled(&a, k), scaled(&b, k));
        let g = Greedy::new().assign(&sa, &sb).unwrap();
        assert_eq!(g.perm, base.perm, "greedy, 2^{k}");
        assert_eq!(
            g.info.energy,
            base.info.energy * 2f64.powi(k),
            "greedy E, 2^{k}"
        );
        assert_eq!(
            Lap::new().assign(&sa, &sb).unwrap().perm,
            lap.perm,
            "lap, 2^{k}"
        );
    }
}

#[test]
fn recovers_a_permuted_copy_exactly() {
    let a = caustic(300, 3);
    let truth = {
        let mut p: Vec<usize> = (0..300).collect();
        p.reverse();
        p.rotate_left(17);
        p
    };
    let mut b = vec![[0.0, 0.0]; 300];
    for (i, &j) in truth.iter().enumerate() {
        b[j] = a[i];
    }
    let g = Greedy::new().beta(4e-3).assign(&a, &b).unwrap();
    assert_eq!(g.perm, truth);
    assert_eq!(g.info.energy, 0.0);
}

#[test]
fn one_point_and_two_points() {
    let a = [[0.0, 0.0]];
    for m in [
        &Greedy::new() as &dyn Assigner,
        &PaperGreedy::new(),
        &Lap::new(),
    ] {
        assert_eq!(m.assign(&a, &[[1.0, 1.0]]).unwrap().perm, vec![0]);
    }
    let a = [[0.0, 0.0], [1.0, 0.0]];
    let b = [[1.1, 0.0], [0.1, 0.0]];
    let g = Greedy::new().beta(0.5).assign(&a, &b).unwrap();
    assert_eq!(g.perm, vec![1, 0]);
}

// ---------------------------------------------------------------- bad input

fn methods() -> Vec<Box<dyn Assigner>> {
    vec![
        Box::new(Greedy::new()),
        Box::new(PaperGreedy::new()),
        Box::new(Lap::new()),
    ]
}

#[test]
fn empty_sets_are_rejected() {
    for m in methods() {
        assert_eq!(
            m.assign(&[], &[[0.0, 0.0]]),
            Err(AssignError::Empty(Side::Source))
        );
        assert_eq!(
            m.assign(&[[0.0, 0.0]], &[]),
            Err(AssignError::Empty(Side::Target))
        );
    }
}

#[test]
fn size_mismatch_is_rejected() {
    for m in methods() {
        let e = m
            .assign(&[[0.0, 0.0], [1.0, 1.0]], &[[0.0, 0.0]])
            .unwrap_err();
        assert_eq!(
            e,
            AssignError::SizeMismatch {
                source_len: 2,
                target_len: 1
            }
        );
        assert!(e.to_string().contains("2 points") && e.to_string().contains("1"));
    }
}

#[test]
fn non_finite_coordinates_are_rejected() {
    for m in methods() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = m
                .assign(&[[0.0, 0.0], [bad, 1.0]], &[[0.0, 0.0], [1.0, 1.0]])
                .unwrap_err();
            assert!(
                matches!(
                    e,
                    AssignError::NonFinite {
                        side: Side::Source,
                        index: 1,
                        ..
                    }
                ),
                "{e}"
            );
            let e = m
                .assign(&[[0.0, 0.0], [1.0, 1.0]], &[[0.0, bad], [1.0, 1.0]])
                .unwrap_err();
            assert!(
                matches!(
                    e,
                    AssignError::NonFinite {
                        side: Side::Target,
                        index: 0,
                        ..
                    }
                ),
                "{e}"
            );
        }
    }
}

#[test]
fn beta_outside_unit_interval_is_rejected() {
    let a = [[0.0, 0.0], [1.0, 0.0]];
    for beta in [-0.1, 1.5, f64::NAN, f64::INFINITY] {
        let ms: Vec<Box<dyn Assigner>> = vec![
            Box::new(Greedy::new().beta(beta)),
            Box::new(PaperGreedy::new().beta(beta)),
            Box::new(Lap::new().beta(beta)),
        ];
        for m in ms {
            let e = m.assign(&a, &a).unwrap_err();
            assert!(
                matches!(e, AssignError::BetaOutOfRange(_)),
                "{}: {e}",
                m.name()
            );
        }
        assert!(energy(&a, &a, &[0, 1], EnergyParams::new(beta)).is_err());
    }
    // the ends are allowed
    for beta in [0.0, 1.0] {
        assert!(Greedy::new().beta(beta).assign(&a, &a).is_ok());
    }
}

#[test]
fn invalid_permutations_are_rejected_by_energy() {
    let a = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let p = EnergyParams::default();
    for bad in [vec![0, 1], vec![0, 1, 1], vec![0, 1, 3]] {
        let e = energy(&a, &a, &bad, p).unwrap_err();
        assert!(matches!(e, AssignError::InvalidPermutation(_)), "{e}");
    }
    assert!(SwapEnergy::new(&a, &a, &[2, 2, 0], p).is_err());
}

#[test]
fn lap_rejects_bad_matrices() {
    assert!(solve_dense(&[], 0).is_err());
    assert!(solve_dense(&[1.0, 2.0, 3.0], 2).is_err());
    assert!(solve_dense(&[1.0, f64::NAN, 3.0, 4.0], 2).is_err());
}

// ---------------------------------------------------------------- properties

fn point_set(max: usize) -> impl Strategy<Value = (Vec<Point>, Vec<Point>)> {
    (2..max).prop_flat_map(|m| {
        let pts = proptest::collection::vec(proptest::array::uniform2(-1.0f64..1.0), m);
        (pts.clone(), pts)
    })
}

fn is_bijection(p: &[usize]) -> bool {
    let mut seen = vec![false; p.len()];
    p.iter()
        .all(|&j| j < seen.len() && !std::mem::replace(&mut seen[j], true))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn every_method_returns_a_bijection_with_its_true_energy((a, b) in point_set(40), beta in 0.0f64..1.0) {
        let params = EnergyParams::new(beta);
        let ms: Vec<Box<dyn Assigner>> = vec![
            Box::new(Greedy::new().beta(beta)),
            Box::new(PaperGreedy::new().beta(beta)),
            Box::new(Lap::new().beta(beta)),
        ];
        for m in ms {
            let r = m.assign(&a, &b).unwrap();
            prop_assert!(is_bijection(&r.perm));
            let e = energy(&a, &b, &r.perm, params).unwrap();
            prop_assert!((e.energy - r.info.energy).abs() <= 1e-12 * e.energy.max(1.0));
            prop_assert_eq!(r.info.m, a.len());
        }
    }

    #[test]
    fn incremental_energy_equals_full_recomputation(
        (a, b) in point_set(30),
        swaps in proptest::collection::vec((0usize..1000, 0usize..1000), 1..60),
        beta in 0.0f64..1.0,
        squared in any::<bool>(),
    ) {
        let m = a.len();
        let norm = if squared { Norm::Squared } else { Norm::Frobenius };
        let params = EnergyParams::new(beta).norm(norm);
        let mut s = SwapEnergy::new(&a, &b, &(0..m).collect::<Vec<_>>(), params).unwrap();
        for (r, t) in swaps {
            let (r, t) = (r % m, t % m);
            let predicted = s.energy() + s.swap_delta(r, t).unwrap();
            s.apply_swap(r, t).unwrap();
            let full = energy(&a, &b, s.perm(), params).unwrap();
            prop_assert!((s.energy() - full.energy).abs() <= 1e-9 * full.energy.max(1e-3));
            prop_assert!((predicted - full.energy).abs() <= 1e-9 * full.energy.max(1e-3));
        }
    }

    #[test]
    fn default_is_at_most_paper_greedy_and_its_lap_start((a, b) in point_set(36), beta in 0.0f64..0.05) {
        let params = EnergyParams::new(beta);
        let g = Greedy::new().beta(beta).assign(&a, &b).unwrap();
        let p = PaperGreedy::new().beta(beta).assign(&a, &b).unwrap();
        let lap = Lap::new().assign(&a, &b).unwrap();
        let e_lap = energy(&a, &b, &lap.perm, params).unwrap().energy;
        let tol = 1e-12 * g.info.energy.max(1e-300);
        prop_assert!(g.info.energy <= p.info.energy + tol, "greedy {} paper {}", g.info.energy, p.info.energy);
        prop_assert!(g.info.energy <= e_lap + tol);
    }

    #[test]
    fn paper_greedy_never_ends_above_the_identity((a, b) in point_set(30), beta in 0.0f64..1.0) {
        let params = EnergyParams::new(beta);
        let id: Vec<usize> = (0..a.len()).collect();
        let start = energy(&a, &b, &id, params).unwrap().energy;
        let p = PaperGreedy::new().beta(beta).assign(&a, &b).unwrap();
        prop_assert!(p.info.energy <= start + 1e-12 * start.max(1e-300));
    }

    #[test]
    fn lap_is_at_most_any_permutation_tried((a, b) in point_set(40), seed in any::<u64>()) {
        let m = a.len();
        let lap = Lap::new().assign(&a, &b).unwrap();
        let l = lap.info.cost.unwrap();
        let mut p: Vec<usize> = (0..m).collect();
        let mut s = seed | 1;
        for _ in 0..20 {
            for i in (1..m).rev() {
                s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                p.swap(i, (s % (i as u64 + 1)) as usize);
            }
            let other = energy(&a, &b, &p, EnergyParams::new(1.0)).unwrap().displacement;
            prop_assert!(l <= other + 1e-12 * other);
        }
        let g = Greedy::new().assign(&a, &b).unwrap();
        prop_assert!(l <= g.info.displacement + 1e-12 * g.info.displacement);
    }
}
