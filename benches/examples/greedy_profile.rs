//! Where `greedy`'s time goes on the bench's inputs: each stage switched on in turn, median
//! of 9 runs, with the energy reached.
//!
//! `cargo run --release -p caustic-benches --example greedy_profile [N [VARIANT [RUNS]]]`
//! (one run of one variant suits `valgrind --tool=cachegrind`, with `RAYON_NUM_THREADS=1`)

use caustic_assign::{Assigner, Greedy, PaperGreedy};
use caustic_benches::{cardioid_caustic, median, ring_caustic};
use std::time::Instant;

fn main() {
    let n: usize = std::env::args().nth(1).map_or(300, |s| s.parse().unwrap());
    let a = ring_caustic(n, 1);
    let b: Vec<[f64; 2]> = cardioid_caustic(n, 2)
        .iter()
        .map(|p| [0.9 * p[1], -0.8 * p[0]])
        .collect();
    let variants: Vec<(&str, Box<dyn Assigner>)> = vec![
        ("default", Box::new(Greedy::new())),
        ("rounds 0", Box::new(Greedy::new().rounds(0))),
        (
            "rounds 0, no lap start",
            Box::new(Greedy::new().rounds(0).lap_start(false)),
        ),
        ("rounds 1", Box::new(Greedy::new().rounds(1))),
        (
            "rounds 0, fw 1",
            Box::new(Greedy::new().rounds(0).max_fw_steps(1)),
        ),
        (
            "rounds 0, fw 3",
            Box::new(Greedy::new().rounds(0).max_fw_steps(3)),
        ),
        (
            "rounds 0, fw 6",
            Box::new(Greedy::new().rounds(0).max_fw_steps(6)),
        ),
        (
            "rounds 0, fw_tol 1e-2",
            Box::new(Greedy::new().rounds(0).fw_tol(1e-2)),
        ),
        (
            "rounds 2, fw 3",
            Box::new(Greedy::new().rounds(2).max_fw_steps(3)),
        ),
        (
            "rounds 4, fw 3",
            Box::new(Greedy::new().rounds(4).max_fw_steps(3)),
        ),
        ("paper-greedy", Box::new(PaperGreedy::new())),
    ];
    let only = std::env::args().nth(2).filter(|o| o != "all");
    let runs: usize = std::env::args().nth(3).map_or(9, |s| s.parse().unwrap());
    for (name, alg) in variants {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let mut t = vec![];
        let mut e = 0.0;
        for _ in 0..runs {
            let s = Instant::now();
            let r = alg.assign(&a, &b).unwrap();
            t.push(s.elapsed().as_secs_f64() * 1e3);
            e = r.info.energy;
        }
        println!(
            "n={n} {name:<28} median {:8.2} ms  energy {e:.6}",
            median(t)
        );
    }
}
