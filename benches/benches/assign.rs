//! Subset assignment and LAP of DESIGN.md §5, from a ring (nephroid) caustic onto a rotated
//! cardioid caustic (the inputs of `caustic bench runtime`).
//!
//! ```text
//! cargo bench -p caustic-benches --bench assign
//! python3 benches/peers/assign.py      # scipy and POT on the same sizes, same session
//! ```
//!
//! Budgets: `greedy` n = 300 ≤ 20 ms and n = 1000 ≤ 1 s; `lap` n = 2000 ≤ 0.5 s. Alg. 1
//! (`paper_greedy`) runs at n ≤ 1000: its O(n³) sweeps took 1.4 s at n = 1000 and 38 s at
//! n = 2000 (`caustic bench runtime --sizes 1000,2000 --reps 1 --max-paper-n 2000`, one run
//! each, 2026-12-22), too long for ten samples. EMD and Sinkhorn are in the `ot` bench.

use caustic_assign::{Assigner, Greedy, Lap, PaperGreedy};
use caustic_benches::{ring_caustic, rotated_cardioid};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

const SIZES: [usize; 4] = [100, 300, 1000, 2000];

fn inputs(n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let a = ring_caustic(n, 1);
    (a, rotated_cardioid(n, 2))
}

fn assign(c: &mut Criterion) {
    let mut g = c.benchmark_group("assign");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(2));
    for n in SIZES {
        let (a, b) = inputs(n);
        g.bench_with_input(BenchmarkId::new("lap", n), &n, |bch, _| {
            bch.iter(|| Lap::new().assign(black_box(&a), black_box(&b)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("greedy", n), &n, |bch, _| {
            bch.iter(|| Greedy::new().assign(black_box(&a), black_box(&b)).unwrap())
        });
        if n <= 1000 {
            g.bench_with_input(BenchmarkId::new("paper_greedy", n), &n, |bch, _| {
                bch.iter(|| {
                    PaperGreedy::new()
                        .assign(black_box(&a), black_box(&b))
                        .unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, assign);
criterion_main!(benches);
