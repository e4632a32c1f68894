//! Farthest-closest refinement on the refine bench's `noise` inputs (benches/benches/refine.rs):
//! B = a ring caustic of m photons, I = B jittered by a quarter of the mean spacing and
//! shuffled. Prints the median and minimum wall time over the runs, a fingerprint of the
//! result and the run's counters.
//!
//! `cargo run --release -p caustic-benches --example fcp_noise [m] [runs]`

use caustic_benches::{fingerprint, jittered, ring_caustic};
use caustic_refine::FarthestClosest;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let m: usize = args.get(1).map_or(100_000, |s| s.parse().expect("m"));
    let runs: usize = args.get(2).map_or(21, |s| s.parse().expect("runs"));
    let b = ring_caustic(m, 1);
    let i = jittered(&b, 2);
    let fcp = FarthestClosest::new();
    let mut ms = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        let t = std::time::Instant::now();
        let (perm, st) = fcp.matching(&i, &b).expect("valid input");
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some((fingerprint(&perm), st));
    }
    ms.sort_by(f64::total_cmp);
    let (h, st) = last.expect("at least one run");
    println!(
        "m {m}: median {:.2} ms, min {:.2} ms over {runs} runs; result {h:016x}; {st:?}",
        ms[runs / 2],
        ms[0],
    );
}
