//! Spline evaluation timing for A/B runs: `rbf_eval [RUNS]` evaluates the rbf bench's 100k
//! points against its 300 centers RUNS times (default 41) and prints the median and minimum
//! milliseconds, plus a checksum of the output bits (equal checksums: equal results).

use caustic_benches::ring_caustic;
use caustic_rbf::ThinPlateSpline;
use std::time::Instant;

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .map_or(41, |a| a.parse().expect("RUNS is a count"));
    let centers = ring_caustic(300, 1);
    let values = ring_caustic(300, 2);
    let points = ring_caustic(100_000, 3);
    let y = ThinPlateSpline::fit(&centers, &values).expect("the bench centers fit");
    let mut out = vec![[0.0; 2]; points.len()];
    let mut ms = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = Instant::now();
        y.evaluate_into(&points, &mut out).expect("finite values");
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    let sum = out.iter().flatten().fold(0u64, |h, v| {
        h.rotate_left(5) ^ v.to_bits().wrapping_mul(0x9e37_79b9_7f4a_7c15)
    });
    println!(
        "median {:.2} ms  min {:.2} ms  checksum {sum:016x}",
        ms[runs / 2],
        ms[0]
    );
}
