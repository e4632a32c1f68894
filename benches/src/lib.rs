//! Shared inputs for the criterion benches and the paper-reproduction benchmarks.
//!
//! The point sets are "caustic-like": photons of parallel light reflected once inside a
//! circular mirror (the nephroid caustic of a ring, paper Fig. 10), deposited along the
//! reflected rays. Their density is singular along the caustic curve and has a cusp at R/2,
//! which is the structure the assignment must preserve.
//!
//! ```
//! let a = caustic_benches::ring_caustic(500, 1);
//! assert_eq!(a.len(), 500);
//! assert!(a.iter().all(|p| p[0].abs() <= 1.0 && p[1].abs() <= 1.0));
//! ```

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` photons of the nephroid caustic of a unit ring lit by parallel light along +x,
/// deposited uniformly along each reflected chord; coordinates in [−1, 1]².
pub fn ring_caustic(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let y0: f64 = rng.random_range(-1.0..1.0);
            let x0 = (1.0 - y0 * y0).sqrt();
            // inward normal at the hit point (x0, y0) of the unit circle
            let (nx, ny) = (-x0, -y0);
            let dn = nx; // d = (1, 0)
            let (rx, ry) = (1.0 - 2.0 * dn * nx, -2.0 * dn * ny);
            let chord = 2.0 * dn.abs();
            let s = rng.random_range(0.0..1.0) * chord;
            [x0 + s * rx, y0 + s * ry]
        })
        .collect()
}

/// `n` photons of the cardioid caustic of a unit ring lit by a point light on its rim at
/// (−1, 0), deposited uniformly along each reflected chord; coordinates in [−1, 1]².
pub fn cardioid_caustic(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            // direction from the light at angle φ from +x, |φ| < π/2
            let phi: f64 = rng.random_range(-1.5..1.5);
            let (dx, dy) = (phi.cos(), phi.sin());
            // the chord from (−1, 0) along d hits the circle at t = 2 dx
            let t = 2.0 * dx;
            let (hx, hy) = (-1.0 + t * dx, t * dy);
            let (nx, ny) = (-hx, -hy);
            let dn = dx * nx + dy * ny;
            let (rx, ry) = (dx - 2.0 * dn * nx, dy - 2.0 * dn * ny);
            let chord = 2.0 * dn.abs();
            let s = rng.random_range(0.0..1.0) * chord;
            [hx + s * rx, hy + s * ry]
        })
        .collect()
}

/// `b` plus uniform noise of half-width 0.5/√m, listed in a random order: the refinement
/// bench's "I close to B" input.
pub fn jittered(b: &[[f64; 2]], seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let h = 0.5 / (b.len() as f64).sqrt();
    let mut out: Vec<[f64; 2]> = b
        .iter()
        .map(|p| {
            [
                p[0] + rng.random_range(-h..h),
                p[1] + rng.random_range(-h..h),
            ]
        })
        .collect();
    for i in (1..out.len()).rev() {
        out.swap(i, rng.random_range(0..=i));
    }
    out
}

/// Positive weights in [0.5, 1.5), normalized to sum 1.
pub fn weights(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..1.5)).collect();
    let s: f64 = w.iter().sum();
    w.iter().map(|x| x / s).collect()
}

/// The assign bench's target: a cardioid caustic rotated and squeezed,
/// (x, y) ↦ (0.9 y, −0.8 x).
pub fn rotated_cardioid(n: usize, seed: u64) -> Vec<[f64; 2]> {
    cardioid_caustic(n, seed)
        .iter()
        .map(|p| [0.9 * p[1], -0.8 * p[0]])
        .collect()
}

/// The median of `v` (the upper one for an even count), the figure the examples print.
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Row-major float64 rows (k, `cols`) as a `.npy` file (format 1.0, little-endian), so the
/// Python peers can load the benches' exact inputs.
pub fn write_npy(path: &std::path::Path, data: &[f64], cols: usize) -> std::io::Result<()> {
    let rows = data.len() / cols.max(1);
    let shape = if cols == 1 {
        format!("({rows},)")
    } else {
        format!("({rows}, {cols})")
    };
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
    // magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + 8 * data.len());
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in data {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, bytes)
}

/// A 64-bit FNV-1a fingerprint of a matching, so that a speed change can be checked to leave
/// a large result (too large for the brute-force oracles) unchanged.
pub fn fingerprint(perm: &[usize]) -> u64 {
    perm.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &j| {
        (h ^ j as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A uniformly random permutation of 0..n (Fisher–Yates), seeded.
pub fn random_permutation(n: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = rng.random_range(0..=i);
        p.swap(i, j);
    }
    p
}

/// The paper's assignment benchmarks (§8.5 Fig. 12 and §8.6 Fig. 13), shared by
/// `caustic bench` and the tests.
pub mod paper {
    use caustic_assign::{Assigner, EnergyParams, Greedy, PaperGreedy, energy};

    /// A method of the recovery benchmark.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum RecoveryMethod {
        /// `caustic_assign::Greedy` with its defaults.
        Greedy,
        /// `Greedy` without its LAP start, which alone recovers a permuted copy exactly
        /// (the displacement optimum of B = σ(A) is σ itself): shows the structure search.
        GreedyNoLapStart,
        /// `Greedy` from the identity (no LAP start, no relaxation starts): the centrality
        /// start alone also recovers a permuted copy, since the distance sums of B are those
        /// of A permuted; this variant shows Frank–Wolfe and the swap search on their own.
        GreedyIdentityStart,
        /// The paper's Alg. 1.
        PaperGreedy,
    }

    impl RecoveryMethod {
        /// Name in reports.
        pub fn name(self) -> &'static str {
            match self {
                RecoveryMethod::Greedy => "greedy",
                RecoveryMethod::GreedyNoLapStart => "greedy (no LAP start)",
                RecoveryMethod::GreedyIdentityStart => "greedy (identity start)",
                RecoveryMethod::PaperGreedy => "paper-greedy",
            }
        }

        fn assigner(self, beta: f64, seed: u64) -> Box<dyn Assigner> {
            match self {
                RecoveryMethod::Greedy => Box::new(Greedy::new().beta(beta).seed(seed)),
                RecoveryMethod::GreedyNoLapStart => {
                    Box::new(Greedy::new().beta(beta).seed(seed).lap_start(false))
                }
                RecoveryMethod::GreedyIdentityStart => Box::new(
                    Greedy::new()
                        .beta(beta)
                        .seed(seed)
                        .lap_start(false)
                        .barycenter_start(false),
                ),
                RecoveryMethod::PaperGreedy => Box::new(PaperGreedy::new().beta(beta)),
            }
        }
    }

    /// Scores of one method at one (n, β) over all seeds.
    #[derive(Debug, Clone, PartialEq)]
    pub struct RecoveryRow {
        /// Number of points.
        pub n: usize,
        /// β.
        pub beta: f64,
        /// Method name.
        pub method: &'static str,
        /// 1 − E(σ)/E(random) per seed.
        pub scores: Vec<f64>,
        /// Mean of `scores`.
        pub mean: f64,
        /// Smallest of `scores`.
        pub min: f64,
        /// Mean seconds per assignment.
        pub mean_seconds: f64,
    }

    /// Mean energy of `k` seeded random permutations (the score's lower reference).
    fn random_energy(
        a: &[[f64; 2]],
        b: &[[f64; 2]],
        params: EnergyParams,
        seed: u64,
        k: usize,
    ) -> f64 {
        (0..k)
            .map(|r| {
                let p = crate::random_permutation(a.len(), seed ^ (0x9E37_79B9 + r as u64));
                energy(a, b, &p, params)
                    .map(|e| e.energy)
                    .unwrap_or(f64::NAN)
            })
            .sum::<f64>()
            / k as f64
    }

    /// The permutation-recovery benchmark of §8.5: sample a caustic (`ring_caustic`),
    /// permute it, recover the permutation; score = 1 − E(σ)/E(random), where E(random) is
    /// the mean energy of 5 random permutations. Seeds 0..seeds.
    pub fn recovery(
        sizes: &[usize],
        betas: &[f64],
        seeds: u64,
        methods: &[RecoveryMethod],
    ) -> Vec<RecoveryRow> {
        let mut rows = Vec::new();
        for &n in sizes {
            for &beta in betas {
                let params = EnergyParams::new(beta);
                let mut per_method: Vec<(Vec<f64>, f64)> = vec![(Vec::new(), 0.0); methods.len()];
                for seed in 0..seeds {
                    let a = crate::ring_caustic(n, seed);
                    let truth = crate::random_permutation(n, seed + 7919);
                    let mut b = vec![[0.0; 2]; n];
                    for (i, &j) in truth.iter().enumerate() {
                        b[j] = a[i];
                    }
                    let e_rand = random_energy(&a, &b, params, seed, 5);
                    for (k, m) in methods.iter().enumerate() {
                        let r = m
                            .assigner(beta, seed)
                            .assign(&a, &b)
                            .expect("valid instance");
                        per_method[k].0.push(1.0 - r.info.energy / e_rand);
                        per_method[k].1 += r.info.seconds;
                    }
                }
                for (m, (scores, secs)) in methods.iter().zip(per_method) {
                    let mean = scores.iter().sum::<f64>() / scores.len().max(1) as f64;
                    let min = scores.iter().copied().fold(f64::INFINITY, f64::min);
                    rows.push(RecoveryRow {
                        n,
                        beta,
                        method: m.name(),
                        scores,
                        mean,
                        min,
                        mean_seconds: secs / seeds.max(1) as f64,
                    });
                }
            }
        }
        rows
    }

    /// Runtime of one method at one n (Fig. 13).
    #[derive(Debug, Clone, PartialEq)]
    pub struct RuntimeRow {
        /// Number of points.
        pub n: usize,
        /// Method name.
        pub method: &'static str,
        /// Median seconds over the repetitions.
        pub median_seconds: f64,
        /// All measured seconds.
        pub seconds: Vec<f64>,
        /// Energy reached (the same every repetition: the methods are deterministic).
        pub energy: f64,
    }

    /// Seconds of the subset assignment vs n for the default optimizer and Alg. 1 (paper
    /// Fig. 13): a ring caustic assigned to a rotated, rescaled cardioid caustic, β = 4·10⁻⁴.
    /// Alg. 1 is skipped above `max_paper_n` (its O(n³) sweeps took 0.24 s at n = 500, 1.4 s
    /// at 1000 and 38 s at 2000 here, one run each, 2026-12-22).
    pub fn runtime(sizes: &[usize], reps: usize, max_paper_n: usize) -> Vec<RuntimeRow> {
        let mut rows = Vec::new();
        for &n in sizes {
            let a = crate::ring_caustic(n, 1);
            let b: Vec<[f64; 2]> = crate::cardioid_caustic(n, 2)
                .iter()
                .map(|p| [0.9 * p[1], -0.8 * p[0]])
                .collect();
            let mut methods: Vec<(&'static str, Box<dyn Assigner>)> =
                vec![("greedy", Box::new(Greedy::new()))];
            if n <= max_paper_n {
                methods.push(("paper-greedy", Box::new(PaperGreedy::new())));
            }
            for (name, m) in methods {
                let mut secs = Vec::new();
                let mut e = f64::NAN;
                for _ in 0..reps.max(1) {
                    let r = m.assign(&a, &b).expect("valid instance");
                    secs.push(r.info.seconds);
                    e = r.info.energy;
                }
                let mut sorted = secs.clone();
                sorted.sort_by(f64::total_cmp);
                rows.push(RuntimeRow {
                    n,
                    method: name,
                    median_seconds: sorted[sorted.len() / 2],
                    seconds: secs,
                    energy: e,
                });
            }
        }
        rows
    }
}
